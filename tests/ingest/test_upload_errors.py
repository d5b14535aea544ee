"""Every bad input of docs/run-files.md gets a problem+json error naming file, row and column, and
nothing is stored: no run row, no channel block, no raw or temp file under the data dir.

Row numbers are 1-based lines of the file as a text editor shows them, counted by hand.
"""

from __future__ import annotations

import gzip
import io
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from gyroqual.settings import Settings


def _parquet_with_text_out() -> bytes:
    buf = io.BytesIO()
    pq.write_table(pa.table({"t": pa.array([0.0, 1.0]), "out": pa.array(["1.0", "2.0"])}), buf)
    return buf.getvalue()


GOOD = b"t,out\n0,1\n1,2\n2,3\n"

# (id, file bytes, file name, meta overrides, status, text in detail, file, row, column, field)
CASES: list[tuple[Any, ...]] = [
    (
        "missing_required_column",
        b"# bench 4\nt,temp\n0,25\n1,25\n",
        "run.csv",
        {},
        422,
        "missing required column 'out'",
        "run.csv",
        2,
        "out",
        None,
    ),
    (
        "non_numeric_cell",
        b"t,out\n0,1.5\n1,abc\n",
        "run.csv",
        {},
        422,
        "non-numeric cell 'abc'",
        "run.csv",
        3,
        "out",
        None,
    ),
    (
        "nan",
        b"t,out\n0,1.5\n1,2.5\n2,nan\n",
        "run.csv",
        {},
        422,
        "NaN",
        "run.csv",
        4,
        "out",
        None,
    ),
    (
        "inf",
        b"t,out\n0,1.5\n1,-inf\n",
        "run.csv",
        {},
        422,
        "infinite value",
        "run.csv",
        3,
        "out",
        None,
    ),
    (
        "time_not_increasing",
        b"t,out\n0,1\n1,2\n1,3\n",
        "run.csv",
        {},
        422,
        "time not strictly increasing: 1.0 after 1.0",
        "run.csv",
        4,
        "t",
        None,
    ),
    (
        "empty_file",
        b"",
        "empty.csv",
        {},
        422,
        "the file is empty",
        "empty.csv",
        None,
        None,
        None,
    ),
    (
        "truncated_gzip",
        gzip.compress(b"t,out\n" + b"".join(b"%d,%d.5\n" % (i, i) for i in range(20000)))[:3000],
        "run.csv.gz",
        {},
        422,
        "gzip",
        "run.csv.gz",
        None,
        None,
        None,
    ),
    (
        "wrong_parquet_schema",
        _parquet_with_text_out(),
        "run.parquet",
        {},
        422,
        "wrong Parquet schema: column 'out' has type string",
        "run.parquet",
        None,
        "out",
        None,
    ),
    (
        "unknown_dut",
        GOOD,
        "run.csv",
        {"dut": "SN-9999"},
        422,
        "unknown DUT 'SN-9999'",
        None,
        None,
        None,
        "meta.dut",
    ),
    (
        "unknown_kind",
        GOOD,
        "run.csv",
        {"kind": "spin_test"},
        422,
        "meta.kind",
        None,
        None,
        None,
        "meta.kind",
    ),
    (
        "invalid_conditions",
        GOOD,
        "run.csv",
        {"conditions": {"latitude_deg": 123.0}},
        422,
        "latitude_deg must be within [-90, 90]",
        None,
        None,
        None,
        "meta.conditions",
    ),
    (
        "unknown_condition_field",
        GOOD,
        "run.csv",
        {"conditions": {"latitude": 48.0}},
        422,
        "latitude",
        None,
        None,
        None,
        "meta.conditions.latitude",
    ),
    (
        "unknown_campaign",
        GOOD,
        "run.csv",
        {"campaign": "C-NOPE"},
        422,
        "unknown campaign 'C-NOPE'",
        None,
        None,
        None,
        "meta.campaign",
    ),
    (
        "zero_scale_factor",
        GOOD,
        "run.csv",
        {"output_unit": "V", "scale_factor": 0},
        422,
        "scale_factor must be a finite, non-zero number",
        None,
        None,
        None,
        "meta.scale_factor",
    ),
    (
        "unknown_equipment",
        GOOD,
        "run.csv",
        {"equipment": ["XX-1"]},
        422,
        "unknown equipment 'XX-1'",
        None,
        None,
        None,
        "meta.equipment[0]",
    ),
]


@pytest.mark.parametrize(
    ("content", "filename", "meta_extra", "status", "text", "file", "row", "column", "field"),
    [pytest.param(*c[1:], id=c[0]) for c in CASES],
)
def test_bad_input_names_where_and_stores_nothing(
    bench: Any,
    upload: Any,
    counts: Any,
    stored_files: Any,
    content: bytes,
    filename: str,
    meta_extra: dict[str, Any],
    status: int,
    text: str,
    file: str | None,
    row: int | None,
    column: str | None,
    field: str | None,
) -> None:
    meta = {"dut": bench.dut.serial_number, "kind": "static", **meta_extra}
    resp = upload(content, meta, filename=filename)
    assert resp.status_code == status, resp.text
    assert resp.headers["content-type"].startswith("application/problem+json")
    body = resp.json()
    assert text in body["detail"], body
    assert body.get("file") == file
    assert body.get("row") == row
    assert body.get("column") == column
    if field is not None:
        assert body["field"].startswith(field), body
    if file is not None:
        assert f"file {file!r}" in body["detail"]
    if row is not None:
        assert f"row {row}" in body["detail"]
    assert counts() == (0, 0)
    assert stored_files() == []


def test_oversize_is_413_and_stores_nothing(
    bench: Any, upload: Any, counts: Any, stored_files: Any, settings: Settings
) -> None:
    settings.max_upload_bytes = 1000
    content = b"t,out\n" + b"".join(b"%d,%d.25\n" % (i, i) for i in range(500))
    assert len(content) > 1000
    resp = upload(content, {"dut": bench.dut.serial_number, "kind": "static"}, filename="big.csv")
    assert resp.status_code == 413, resp.text
    body = resp.json()
    assert "1000 bytes" in body["detail"] and body["field"] == "file"
    assert counts() == (0, 0)
    assert stored_files() == []
    # the same limit passes a file just under it
    small = b"t,out\n0,1\n1,2\n"
    ok = upload(small, {"dut": bench.dut.serial_number, "kind": "static"})
    assert ok.status_code == 201, ok.text


def test_invalid_meta_json_and_missing_parts(bench: Any, client: Any, counts: Any) -> None:
    bad = client.post("/api/v1/runs", files={"file": ("run.csv", GOOD)}, data={"meta": "{not json"})
    assert bad.status_code == 422 and bad.json()["field"] == "meta"
    assert "not valid JSON" in bad.json()["detail"]
    no_meta = client.post("/api/v1/runs", files={"file": ("run.csv", GOOD)})
    assert no_meta.status_code == 422 and "'meta'" in no_meta.json()["detail"]
    no_file = client.post("/api/v1/runs", data={"meta": '{"dut": "SN-0001", "kind": "static"}'})
    assert no_file.status_code == 422
    assert counts() == (0, 0)


def test_rejected_upload_leaves_earlier_runs(bench: Any, upload: Any, counts: Any) -> None:
    ok = upload(GOOD, {"dut": bench.dut.serial_number, "kind": "static"})
    assert ok.status_code == 201
    bad = upload(b"t,out\n0,1\n1,x\n", {"dut": bench.dut.serial_number, "kind": "static"})
    assert bad.status_code == 422
    assert counts() == (1, 2)
