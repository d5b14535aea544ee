"""docs/access.md is generated from the code, and every route answers as it says.

Every operation of the OpenAPI schema is called with no credentials, with a station token and
signed in as each role; a "no" cell must be answered 401 or 403, a "yes" cell anything else
(404 for the ids that do not exist, 422 for the empty bodies: the point is that the request
got past access control).
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from fastapi import FastAPI

from gyroqual.api.access import access_table
from gyroqual.domain.auth.roles import ALL_ROLES

REPO = Path(__file__).resolve().parents[2]
ACCESS_MD = REPO / "docs" / "access.md"
WHO = ("anonymous", "station token", *ALL_ROLES)


def _table() -> dict[tuple[str, str], dict[str, bool]]:
    rows = {}
    for line in ACCESS_MD.read_text().splitlines():
        m = re.match(r"^\| (\w+) \| `([^`]+)` \| (.*) \|$", line)
        if m:
            cells = [c.strip() == "yes" for c in m.group(3).split("|")]
            rows[(m.group(1), m.group(2))] = dict(zip(WHO, cells, strict=True))
    return rows


def test_access_md_is_up_to_date(app: FastAPI) -> None:
    expected = access_table(app.routes)
    assert ACCESS_MD.read_text() == expected, (
        "docs/access.md is stale: run `gyroqual access-table > docs/access.md`"
    )


def test_access_table_command_prints_the_table() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "gyroqual", "access-table"],
        capture_output=True,
        text=True,
        check=True,
        cwd=REPO,
    ).stdout
    assert out == ACCESS_MD.read_text()


def _fill(path: str) -> str:
    # ids that do not exist (so an allowed call changes nothing), names that do not either
    return re.sub(
        r"\{[^}]+\}",
        lambda m: "no-such" if m.group(0) in ("{name}", "{item_code}") else "999999",
        path,
    )


@pytest.mark.parametrize("db_backend", ["sqlite"], indirect=True)
def test_every_route_answers_as_the_access_table_says(
    app: FastAPI, client: Any, client_as: Any
) -> None:
    table = _table()
    schema = client.get("/api/v1/openapi.json").json()
    operations = [
        (method.upper(), path)
        for path, item in schema["paths"].items()
        for method in item
        if method in ("get", "post", "put", "patch", "delete")
    ]
    assert set(operations) == set(table), "the table and the OpenAPI schema list other routes"
    token = client.post("/api/v1/tokens", json={"name": "walker"}).json()["token"]
    clients = {"anonymous": client_as(None), "station token": client_as(None)}
    clients["station token"].headers["Authorization"] = f"Bearer {token}"
    for role in ALL_ROLES:
        clients[role] = client_as(role)
    # logout ends the session: walk it last
    operations.sort(key=lambda op: op[1] == "/api/v1/auth/logout")
    wrong = []
    for method, path in operations:
        for who, c in clients.items():
            body = None if method in ("GET", "DELETE") else {}
            r = c.request(method, _fill(path), json=body)
            denied = r.status_code in (401, 403)
            if denied == table[(method, path)][who]:
                wrong.append(f"{method} {path} as {who}: {r.status_code} {r.text[:120]}")
    assert not wrong, "\n".join(wrong)
