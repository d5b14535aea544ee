"""Uploads parsed while they stream in (uploads stream to disk, and the upload path's
speed): the meta part first starts the ingestion at the file's first byte; the file part
first is ingested after the body, as before. Both give the same run for the same bytes.
"""

from __future__ import annotations

import hashlib
import json
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gyroqual.persistence.rawstore import RawStore, UploadAborted

STATIC_CSV = b"t,out,temp\n0.0,0.1,25.0\n0.001,-0.25,25.125\n0.002,0.3333333333333333,25.25\n"
BOUNDARY = "gq-test-boundary"


def multipart(*parts: tuple[str, bytes]) -> bytes:
    """A multipart/form-data body with the parts in the given order."""
    out = b""
    for name, content in parts:
        filename = '; filename="run.csv"' if name == "file" else ""
        out += (
            (
                f'--{BOUNDARY}\r\nContent-Disposition: form-data; name="{name}"{filename}\r\n\r\n'
            ).encode()
            + content
            + b"\r\n"
        )
    return out + f"--{BOUNDARY}--\r\n".encode()


def post_raw(client: Any, body: bytes) -> Any:
    return client.post(
        "/api/v1/runs",
        content=body,
        headers={"content-type": f"multipart/form-data; boundary={BOUNDARY}"},
    )


def test_file_before_meta_then_meta_first_is_the_same_run(
    bench: Any, client: Any, counts: Any
) -> None:
    meta = json.dumps({"dut": bench.dut.serial_number, "kind": "static"}).encode()
    first = post_raw(client, multipart(("file", STATIC_CSV), ("meta", meta)))
    assert first.status_code == 201, first.text
    assert first.json()["sha256"] == hashlib.sha256(STATIC_CSV).hexdigest()
    assert first.json()["n_samples"] == 3
    again = post_raw(client, multipart(("meta", meta), ("file", STATIC_CSV)))  # streamed
    assert again.status_code == 200, again.text
    assert again.json()["id"] == first.json()["id"]
    assert counts() == (1, 3)


def test_streamed_upload_stores_every_value_and_the_digest(
    bench: Any, upload: Any, client: Any
) -> None:
    # 200 000 rows (about 5 MB): several parser pieces, read while the body arrives
    t = np.arange(200_000) / 1000.0
    out = np.round(np.sin(t), 9)
    content = (
        b"t,out\n"
        + "".join(f"{a!r},{b!r}\n" for a, b in zip(t.tolist(), out.tolist(), strict=True)).encode()
    )
    r = upload(content, {"dut": bench.dut.serial_number, "kind": "static"})
    assert r.status_code == 201, r.text
    body = r.json()
    assert body["sha256"] == hashlib.sha256(content).hexdigest()
    assert body["n_samples"] == 200_000
    got = client.get(f"/api/v1/runs/{body['id']}/file")
    assert got.content == content


def test_streamed_bad_row_late_in_a_large_file_names_it_and_stores_nothing(
    bench: Any, upload: Any, counts: Any, stored_files: Any
) -> None:
    rows = [f"{i / 1000!r},0.5" for i in range(150_000)]
    rows[120_000] = "120.0,abc"  # file line 120 002 (header is line 1)
    content = ("t,out\n" + "\n".join(rows) + "\n").encode()
    r = upload(content, {"dut": bench.dut.serial_number, "kind": "static"})
    assert r.status_code == 422, r.text
    problem = r.json()
    assert (problem["row"], problem["column"]) == (120_002, "out")
    assert "non-numeric cell 'abc'" in problem["detail"]
    assert counts() == (0, 0)
    assert stored_files() == []


def test_follower_reads_the_bytes_as_they_are_written(tmp_path: Path) -> None:
    pieces = [bytes([i]) * (70_000 + i) for i in range(20)]
    inc = RawStore(tmp_path).incoming()

    def write() -> None:
        for p in pieces:
            inc.write(p)
            time.sleep(0.002)
        inc.close()

    writer = threading.Thread(target=write)
    with inc.follow() as fh:
        writer.start()
        got = fh.read()
    writer.join()
    whole = b"".join(pieces)
    assert got == whole
    assert inc.wait() == (hashlib.sha256(whole).hexdigest(), len(whole))
    inc.discard()


def test_follower_and_wait_raise_when_the_upload_is_broken_off(tmp_path: Path) -> None:
    inc = RawStore(tmp_path).incoming()
    inc.write(b"t,out\n0.0,1.0\n")
    fh = inc.follow()
    assert fh.read(6) == b"t,out\n"
    breaker = threading.Timer(0.05, inc.discard)
    breaker.start()
    with pytest.raises(UploadAborted):
        fh.read()  # waits for more, then the upload is broken off
    with pytest.raises(UploadAborted):
        inc.wait()
    fh.close()
    breaker.join()  # discard() wakes the reader before it deletes the file
    assert not inc.path.exists()
