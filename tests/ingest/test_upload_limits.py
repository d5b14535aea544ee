"""Decompressed data count against a limit (docs/run-files.md "Size limits"): a gzip or
Parquet bomb is refused with 413 at the limit, in bounded time, and nothing is stored.

The bombs are ``rate_sweep`` files (columns ``out``, ``rate``; no ``t``, so identical rows
are valid data and compress about 1000:1). Their sizes are counted in the test.
"""

from __future__ import annotations

import gzip
import io
import time
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from gyroqual.settings import Settings

#: The limit these tests run with (1 MiB); the bombs expand to 8 MiB.
LIMIT = 1 << 20
ROW = b"0.01,0.5\n"
ROWS = (8 << 20) // len(ROW)  # 932067 rows of 9 bytes: 8 MiB and a header


@pytest.fixture
def settings(db_url: str, tmp_path: Path) -> Settings:
    return Settings(
        database_url=db_url,
        data_dir=tmp_path / "data",
        mode="embedded",
        analyze_on_accept=False,
        max_decompressed_bytes=LIMIT,
    )


def _bomb(last_row: bytes = b"") -> bytes:
    text = b"out,rate\n" + ROW * ROWS + last_row
    assert len(text) > 8 * LIMIT
    return gzip.compress(text, compresslevel=9)


def _meta(bench: Any) -> dict[str, Any]:
    return {"dut": bench.dut.serial_number, "kind": "rate_sweep"}


@pytest.mark.parametrize("last_row", [b"", b"0.01,oops\n"], ids=["bomb", "bomb_bad_last_row"])
def test_gzip_bomb_is_refused_at_the_limit(
    upload: Any, bench: Any, counts: Any, stored_files: Any, last_row: bytes
) -> None:
    body = _bomb(last_row)
    assert len(body) < 16 * 1024  # a few kB on the wire
    start = time.monotonic()
    r = upload(body, _meta(bench), "bomb.csv.gz")
    elapsed_s = time.monotonic() - start
    assert r.status_code == 413, r.text
    problem = r.json()
    # refused by size, not by the bad row after the limit: reading stopped at the limit
    assert "max_decompressed_bytes" in problem["detail"], problem
    assert problem["field"] == "file" and problem["file"] == "bomb.csv.gz"
    assert problem["limit_bytes"] == LIMIT
    assert elapsed_s < 5.0, f"the refusal took {elapsed_s:.1f} s"
    assert counts() == (0, 0)
    assert stored_files() == []


def test_gzip_under_the_limit_is_stored(upload: Any, bench: Any, counts: Any) -> None:
    rows = (LIMIT // 2) // len(ROW)
    r = upload(gzip.compress(b"out,rate\n" + ROW * rows), _meta(bench), "ok.csv.gz")
    assert r.status_code == 201, r.text
    assert r.json()["n_samples"] == rows


def test_bad_row_within_the_limit_is_still_named(upload: Any, bench: Any) -> None:
    body = gzip.compress(b"out,rate\n" + ROW * 1000 + b"0.01,oops\n")
    r = upload(body, _meta(bench), "bad.csv.gz")
    assert r.status_code == 422, r.text
    # header line 1, 1000 good rows on lines 2..1001, the bad one on line 1002
    assert r.json()["row"] == 1002 and r.json()["column"] == "rate"


def _parquet(n_rows: int) -> bytes:
    zeros = pa.array([0.0] * n_rows, type=pa.float64())
    buf = io.BytesIO()
    pq.write_table(pa.table({"out": zeros, "rate": zeros}), buf, compression="zstd")
    return buf.getvalue()


def test_parquet_bomb_is_refused_by_its_decoded_size(
    upload: Any, bench: Any, counts: Any, stored_files: Any
) -> None:
    # 1 Mi rows x 2 float64 columns decode to 16 MiB; dictionary + RLE pages store a few kB,
    # so the footer's uncompressed sizes do not show it: the decoded batches are counted
    body = _parquet(1 << 20)
    assert len(body) < 64 * 1024
    start = time.monotonic()
    r = upload(body, _meta(bench), "bomb.parquet")
    assert r.status_code == 413, r.text
    assert "max_decompressed_bytes" in r.json()["detail"]
    assert time.monotonic() - start < 5.0
    assert counts() == (0, 0)
    assert stored_files() == []


def test_parquet_under_the_limit_is_stored(upload: Any, bench: Any) -> None:
    # 1000 rows x 2 columns x 8 bytes = 16000 bytes decoded, far under 1 MiB
    r = upload(_parquet(1000), _meta(bench), "ok.parquet")
    assert r.status_code == 201, r.text
    assert r.json()["n_samples"] == 1000


def test_the_decompressed_limit_defaults_to_the_upload_limit() -> None:
    assert Settings(max_upload_bytes=12345).decompressed_limit_bytes == 12345
    assert Settings(max_decompressed_bytes=99).decompressed_limit_bytes == 99


# -- meta ids within the database's range; a range check names the condition -------------

TOO_BIG = [2**31, 2**63, 10**30]  # past PostgreSQL INTEGER (2**31 - 1), BIGINT, anything


@pytest.mark.parametrize("big", TOO_BIG)
@pytest.mark.parametrize(
    ("overrides", "field"),
    [
        (lambda n: {"campaign": n}, "meta.campaign"),
        (lambda n: {"station": n}, "meta.station"),
        (lambda n: {"plan_measurement": n}, "meta.plan_measurement"),
        (lambda n: {"equipment": [1, n]}, "meta.equipment[1]"),
    ],
    ids=["campaign", "station", "plan_measurement", "equipment"],
)
def test_meta_ids_past_the_database_range_are_named(
    upload: Any, bench: Any, counts: Any, big: int, overrides: Any, field: str
) -> None:
    meta = {"dut": bench.dut.serial_number, "kind": "static", **overrides(big)}
    r = upload(b"t,out\n0,1\n1,2\n", meta)
    assert r.status_code == 422, r.text
    assert r.json()["field"] == field
    assert "2147483647" in r.json()["detail"]
    assert counts() == (0, 0)


def test_a_condition_out_of_range_is_named_exactly(upload: Any, bench: Any) -> None:
    # 5.3.3.1: a latitude lies within [-90, 90] degrees
    meta = {"dut": bench.dut.serial_number, "kind": "static", "conditions": {"latitude_deg": 91}}
    r = upload(b"t,out\n0,1\n1,2\n", meta)
    assert r.status_code == 422, r.text
    assert r.json()["field"] == "meta.conditions.latitude_deg"
    assert "within [-90, 90]" in r.json()["detail"]


@pytest.mark.parametrize(
    ("name", "limit"), [("notes", 10_000), ("attempt_reason", 4000), ("dut", 100)]
)
def test_meta_text_past_its_length_limit_is_named(
    upload: Any, bench: Any, counts: Any, name: str, limit: int
) -> None:
    meta = {"dut": bench.dut.serial_number, "kind": "static", name: "x" * (limit + 1)}
    r = upload(b"t,out\n0,1\n1,2\n", meta)
    assert r.status_code == 422, r.text
    assert r.json()["field"] == f"meta.{name}"
    assert counts() == (0, 0)
