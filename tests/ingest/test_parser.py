"""The run-file parser on real files written to a tmp dir (CSV, gzip CSV, Parquet).

Expected values are the numbers written into each file; row numbers are counted by hand from
the file text (1-based lines, as a text editor shows them).
"""

from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from numpy.testing import assert_array_equal

from gyroqual.runfiles.kinds import AXIS_CODES
from gyroqual.runfiles.parser import RunFileError, open_run_file, parse_run_file
from gyroqual.runfiles.profile import ImportProfile


def write(tmp_path: Path, text: str, name: str = "run.csv") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def error_of(path: Path, kind: str = "static", **kw: object) -> RunFileError:
    with pytest.raises(RunFileError) as info:
        parse_run_file(path, kind=kind, **kw)  # type: ignore[arg-type]
    return info.value


def test_comma_csv_with_comments_reads_exact_values(tmp_path: Path) -> None:
    path = write(
        tmp_path, "# station 4\n# logger v2\n\nt,out,temp\n0.0,1.25,25.5\n0.001,-2e-3,25.6\n"
    )
    run = parse_run_file(path, kind="static")
    assert run.format == "csv" and run.n_rows == 2
    assert run.columns == ("t", "out", "temp")
    assert (run.delimiter, run.decimal) == (",", ".")
    # float64 parse of the decimal text is exact to the nearest double, as float() gives.
    assert_array_equal(run.channels["t"], [0.0, 0.001])
    assert_array_equal(run.channels["out"], [1.25, -0.002])
    assert_array_equal(run.channels["temp"], [25.5, 25.6])
    assert all(a.dtype == np.float64 for a in run.channels.values())


def test_semicolon_decimal_comma_detected(tmp_path: Path) -> None:
    path = write(tmp_path, "t;out\n0,5;1,25\n1,5;-3,5\n")
    run = parse_run_file(path, kind="static")
    assert (run.delimiter, run.decimal) == (";", ",")
    assert_array_equal(run.channels["t"], [0.5, 1.5])
    assert_array_equal(run.channels["out"], [1.25, -3.5])


def test_tab_separated_with_bom_and_crlf(tmp_path: Path) -> None:
    path = tmp_path / "run.csv"
    path.write_bytes("\ufefft\tout\r\n0\t1\r\n1\t2\r\n".encode())
    run = parse_run_file(path, kind="static")
    assert run.delimiter == "\t"
    assert_array_equal(run.channels["out"], [1.0, 2.0])


def test_interior_comment_and_blank_lines_are_skipped(tmp_path: Path) -> None:
    path = write(tmp_path, "t,out\n0,1\n\n# step 2\n1,2\n# end\n")
    run = parse_run_file(path, kind="static")
    assert_array_equal(run.channels["out"], [1.0, 2.0])


def test_gzip_csv_equals_plain(tmp_path: Path) -> None:
    text = "t,out,rate\n0,0.5,10\n1,0.6,20\n2,0.7,30\n"
    plain = parse_run_file(write(tmp_path, text), kind="rate_hold")
    gz = tmp_path / "run.csv.gz"
    gz.write_bytes(gzip.compress(text.encode()))
    packed = parse_run_file(gz, kind="rate_hold")
    assert packed.format == "csv.gz"
    for name in ("t", "out", "rate"):
        assert_array_equal(packed.channels[name], plain.channels[name])


def test_parquet_with_axis_text(tmp_path: Path) -> None:
    path = tmp_path / "run.parquet"
    table = pa.table(
        {
            "out": pa.array([0.1, 0.2, 0.3]),
            "rate": pa.array([100, 100, -100], type=pa.int32()),
            "axis": pa.array(["x", "Y", "z"]),
        }
    )
    pq.write_table(table, path)
    run = parse_run_file(path, kind="cross_axis")
    assert run.format == "parquet"
    assert_array_equal(run.channels["rate"], [100.0, 100.0, -100.0])
    assert_array_equal(run.channels["axis"], [AXIS_CODES["x"], AXIS_CODES["y"], AXIS_CODES["z"]])


def test_csv_axis_codes(tmp_path: Path) -> None:
    path = write(tmp_path, "out,rate,axis\n0.1,100,x\n0.2,100, y\n0.3,100,z\n")
    run = parse_run_file(path, kind="cross_axis")
    assert_array_equal(run.channels["axis"], [0.0, 1.0, 2.0])


def test_profile_renames_scale_offset(tmp_path: Path) -> None:
    path = write(tmp_path, "Zeit;Signal;T_zehntel;Kommentar\n0;1,5;255;a\n1;2,5;260;b\n")
    profile = ImportProfile(
        name="station-7",
        delimiter=";",
        decimal=",",
        renames={"Zeit": "t", "Signal": "out", "T_zehntel": "temp"},
        scale={"temp": 0.1},
        offset={"out": -0.5},
        ignore=("Kommentar",),
    )
    run = parse_run_file(path, kind="thermal", profile=profile)
    assert run.columns == ("t", "out", "temp")
    assert run.source_columns == ("Zeit", "Signal", "T_zehntel")
    # out: 1.5 - 0.5 = 1.0, 2.5 - 0.5 = 2.0; temp: 255 * 0.1 = 25.5, 260 * 0.1 = 26.0
    assert_array_equal(run.channels["out"], [1.0, 2.0])
    np.testing.assert_allclose(run.channels["temp"], [25.5, 26.0], rtol=1e-15)  # one rounding


def test_streaming_blocks_cover_every_row(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import gyroqual.runfiles.parser as parser

    monkeypatch.setattr(parser, "CSV_CHUNK_BYTES", 64)  # force many pieces
    n = 500
    lines = "".join(f"{i * 0.01:.2f},{i}\n" for i in range(n))
    path = write(tmp_path, "t,out\n" + lines)
    reader = open_run_file(path, kind="static")
    blocks = list(reader.batches())
    assert len(blocks) > 5
    out = np.concatenate([b["out"] for b in blocks])
    assert_array_equal(out, np.arange(n, dtype=float))
    assert reader.n_rows == n
    # a time step back across a block boundary is still found, with its line number
    bad = write(tmp_path, "t,out\n" + lines + "4.00,1\n", "bad.csv")
    err = error_of(bad)
    assert err.row == n + 2 and err.column == "t"  # header + n rows, then the bad line


# ---- errors: message names file, row, column ------------------------------------------


def test_non_numeric_cell(tmp_path: Path) -> None:
    path = write(tmp_path, "# c\nt,out\n0,1\n1,abc\n")
    err = error_of(path, filename="station.csv")
    assert (err.file, err.row, err.column) == ("station.csv", 4, "out")
    assert "non-numeric cell 'abc'" in str(err) and "station.csv" in str(err)


def test_dot_in_decimal_comma_file_is_rejected(tmp_path: Path) -> None:
    path = write(tmp_path, "t;out\n0;1,5\n1;2.5\n")
    err = error_of(path)
    assert (err.row, err.column) == (3, "out")
    assert "non-numeric cell '2.5'" in err.message


def test_empty_cell(tmp_path: Path) -> None:
    err = error_of(write(tmp_path, "t,out\n0,1\n1,\n"))
    assert (err.row, err.column, err.message) == (3, "out", "empty cell")


@pytest.mark.parametrize(("cell", "word"), [("nan", "NaN"), ("inf", "infinite"), ("-Inf", "inf")])
def test_nan_and_inf(tmp_path: Path, cell: str, word: str) -> None:
    err = error_of(write(tmp_path, f"t,out\n0,1\n\n1,{cell}\n"))
    assert (err.row, err.column) == (4, "out")  # line 3 is blank
    assert word in err.message


def test_time_not_increasing(tmp_path: Path) -> None:
    err = error_of(write(tmp_path, "t,out\n0,1\n1,2\n1,3\n"))
    assert (err.row, err.column) == (4, "t")
    assert "not strictly increasing: 1.0 after 1.0" in err.message


def test_missing_required_column(tmp_path: Path) -> None:
    err = error_of(write(tmp_path, "t,out\n0,1\n"), kind="rate_hold")
    assert (err.row, err.column) == (1, "rate")
    assert "missing required column 'rate'" in err.message and "5.1.4.2" in err.message


def test_unknown_column_rejected_by_name(tmp_path: Path) -> None:
    err = error_of(write(tmp_path, "t,out,temperatur\n0,1,2\n"))
    assert (err.row, err.column) == (1, "temperatur")
    assert "unknown column 'temperatur'" in err.message


def test_wrong_field_count(tmp_path: Path) -> None:
    err = error_of(write(tmp_path, "t,out\n0,1\n1,2,3\n"))
    assert err.row == 3 and "3 fields, the header has 2" in err.message


def test_comment_looking_like_data(tmp_path: Path) -> None:
    err = error_of(write(tmp_path, "t,out\n0,1\n# a, b\n2,3\n"))
    assert err.row == 3 and "comment line inside the data" in err.message


def test_bad_axis_and_power(tmp_path: Path) -> None:
    err = error_of(write(tmp_path, "out,rate,axis\n1,2,x\n1,2,w\n"), kind="cross_axis")
    assert (err.row, err.column) == (3, "axis") and "'w' is not x, y or z" in err.message
    err = error_of(write(tmp_path, "t,out,power\n0,1,1\n1,1,0.5\n"), kind="power_cycles")
    assert (err.row, err.column) == (3, "power") and "0 or 1" in err.message


def test_empty_file_and_header_only(tmp_path: Path) -> None:
    assert "empty" in error_of(write(tmp_path, "")).message
    assert "empty" in error_of(write(tmp_path, "# only a comment\n\n")).message
    assert "no data rows" in error_of(write(tmp_path, "t,out\n")).message


def test_truncated_gzip(tmp_path: Path) -> None:
    text = "t,out\n" + "".join(f"{i},{i * 0.5}\n" for i in range(20000))
    packed = gzip.compress(text.encode())
    path = tmp_path / "run.csv.gz"
    path.write_bytes(packed[: len(packed) // 2])
    err = error_of(path, filename="run.csv.gz")
    assert "gzip" in err.message and err.file == "run.csv.gz"


def test_wrong_parquet_schema(tmp_path: Path) -> None:
    path = tmp_path / "run.parquet"
    pq.write_table(pa.table({"t": [0.0, 1.0], "out": ["a", "b"]}), path)
    err = error_of(path)
    assert err.column == "out" and "wrong Parquet schema" in err.message
    assert "string" in err.message


def test_parquet_null_and_not_parquet(tmp_path: Path) -> None:
    path = tmp_path / "run.parquet"
    pq.write_table(pa.table({"t": [0.0, 1.0, 2.0], "out": [1.0, None, 3.0]}), path)
    err = error_of(path)
    assert (err.row, err.column) == (2, "out") and "null" in err.message
    fake = write(tmp_path, "t,out\n0,1\n", "fake.parquet")
    assert "not a Parquet file" in error_of(fake).message


def test_unknown_kind(tmp_path: Path) -> None:
    err = error_of(write(tmp_path, "t,out\n0,1\n"), kind="spin")
    assert "unknown run kind 'spin'" in err.message


def test_profile_validation() -> None:
    with pytest.raises(ValueError, match="not a canonical column"):
        ImportProfile(renames={"a": "velocity"})
    with pytest.raises(ValueError, match="cannot be scaled"):
        ImportProfile(scale={"axis": 2.0})
    with pytest.raises(ValueError, match="decimal ','"):
        ImportProfile(delimiter=",", decimal=",")
