"""Embedded mode (SQLite, analyses on the server's background thread) under overlapping
writes: 8 writers x 20 writes each (uploads with one shared station token and with a token
of their own, model creates, lot report requests, logins) against a real uvicorn while the
accepted runs are analysed. SQLite has one writer at a time; every write transaction takes
the write lock up front and waits for it (README "When something fails"), so no write fails
because another one is writing: 0 errors, and every accepted upload ends analysed.
"""

from __future__ import annotations

import threading
from collections import Counter
from collections.abc import Callable
from pathlib import Path
from types import SimpleNamespace

WRITERS = 8
WRITES = 20
#: Each writer's 20 writes, in order: 12 uploads (every other one with the shared token),
#: 4 model creates, 3 logins, 1 lot report request.
PLAN = ["upload"] * 12 + ["model"] * 4 + ["login"] * 3 + ["report"]


def test_eight_writers_twenty_writes_no_error(
    sqlite_app_url: str, tmp_path: Path, wait_for: Callable[..., None], harness: SimpleNamespace
) -> None:
    h = harness
    API, TEST_PASSWORD = h.API, h.PASSWORD
    api_server, run_file, server_env = h.api_server, h.run_file, h.server_env
    signed_in, upload_form, with_token = h.signed_in, h.upload_form, h.with_token
    assert len(PLAN) == WRITES
    seeded = h.seed(sqlite_app_url, tokens=WRITERS + 1)
    shared, own = seeded.tokens[0], seeded.tokens[1:]
    files = {
        (w, k): run_file(tmp_path, seeded.serials[(w + k) % len(seeded.serials)], 1000 * w + k)
        for w in range(WRITERS)
        for k in range(PLAN.count("upload"))
    }
    env = server_env(sqlite_app_url, tmp_path / "data")
    errors: list[str] = []
    outcomes: Counter[str] = Counter()
    accepted: list[int] = []
    reports: list[int] = []
    lock = threading.Lock()

    def writer(w: int, base: str) -> None:
        engineer = signed_in(base, f"eng{w}", TEST_PASSWORD)
        stations = {"shared": with_token(base, shared), "own": with_token(base, own[w])}
        k = 0
        for j, what in enumerate(PLAN):
            if what == "upload":
                client = stations["shared" if k % 2 == 0 else "own"]
                content, meta = files[(w, k)]
                r = client.post(f"{API}/runs", **upload_form(content, meta))
                k += 1
                ok = r.status_code == 201
            elif what == "model":
                body = {
                    "part_number": f"W{w}-{j}",
                    "manufacturer": "Load",
                    "iec_category": 2,
                    "output_kind": "V",
                }
                r = engineer.post(f"{API}/models", json=body)
                ok = r.status_code == 201
            elif what == "login":
                again = signed_in(base, f"op{w}", TEST_PASSWORD)  # raises on an error
                r = again.get(f"{API}/auth/me")
                again.close()
                ok = r.status_code == 200
            else:
                r = engineer.post(f"{API}/lots/{seeded.lot_id}/reports")
                ok = r.status_code == 202
            with lock:
                outcomes[f"{what} {r.status_code}"] += 1
                if not ok:
                    errors.append(f"writer {w} {what}: {r.status_code} {r.text[:300]}")
                elif what == "upload":
                    accepted.append(int(r.json()["id"]))
                elif what == "report":
                    reports.append(int(r.json()["id"]))
        for c in (engineer, *stations.values()):
            c.close()

    with api_server(env, tmp_path / "api.log") as base:
        threads = [threading.Thread(target=writer, args=(w, base)) for w in range(WRITERS)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=240)
        assert not any(t.is_alive() for t in threads), "a writer did not finish in 240 s"
        log = (tmp_path / "api.log").read_text(errors="replace")
        assert errors == [], (errors[:10], dict(outcomes), log[-3000:])
        assert len(accepted) == WRITERS * PLAN.count("upload") == 96
        # every accepted upload is stored and ends analysed (none left behind, none failed)
        assert seeded.count_runs() == len(accepted)
        wait_for(
            lambda: all(s in ("analyzed", "failed") for s in seeded.statuses().values()),
            240,
            "every run to be analysed",
        )
        statuses = seeded.statuses()
        assert set(statuses) == set(accepted)
        failed_runs = {i: seeded.error_of(i) for i, st in statuses.items() if st != "analyzed"}
        assert failed_runs == {}, log[-3000:]
        admin = signed_in(base, "admin", TEST_PASSWORD)
        wait_for(
            lambda: all(
                admin.get(f"{API}/reports/{i}").json()["status"] in ("ready", "failed")
                for i in reports
            ),
            240,
            "every report to be generated",
        )
        failed = [i for i in reports if admin.get(f"{API}/reports/{i}").json()["status"] != "ready"]
        assert failed == [], log[-3000:]
        assert "database is locked" not in log
