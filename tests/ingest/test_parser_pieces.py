"""The CSV is parsed in pieces cut at newlines on a pool: pieces must not change the result.

Each file is parsed with tiny pieces (a few lines each) and compared with the values written.
"""

from __future__ import annotations

import gzip
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from gyroqual.runfiles.parser import RunFileError, parse_run_file

N = 300
T = np.arange(N) * 0.5
OUT = np.arange(N) * -1.25


@pytest.fixture(autouse=True)
def tiny_pieces(monkeypatch: pytest.MonkeyPatch) -> None:
    import gyroqual.runfiles.parser as parser

    monkeypatch.setattr(parser, "CSV_CHUNK_BYTES", 50)


def _rows(sep: str = ",", dec: str = ".") -> list[str]:
    rows = [f"{float(t)!r}{sep}{float(o)!r}" for t, o in zip(T, OUT, strict=True)]
    return [r.replace(".", dec) for r in rows] if dec != "." else rows


def _check(path: Path) -> None:
    run = parse_run_file(path, kind="static")
    assert run.n_rows == N
    assert_array_equal(run.channels["t"], T)
    assert_array_equal(run.channels["out"], OUT)


def test_header_after_many_comment_lines(tmp_path: Path) -> None:
    text = "".join(f"# comment line {i} of the station export\n" for i in range(40))
    path = tmp_path / "c.csv"
    path.write_text(text + "t,out\n" + "\n".join(_rows()) + "\n")
    _check(path)


def test_comments_and_blank_lines_inside_the_data(tmp_path: Path) -> None:
    rows = _rows()
    for k in range(len(rows) - 1, 0, -37):
        rows.insert(k, "# table paused")
        rows.insert(k, "")
    path = tmp_path / "d.csv"
    path.write_text("t,out\n" + "\n".join(rows) + "\n")
    _check(path)


def test_crlf_gzip_and_decimal_comma(tmp_path: Path) -> None:
    path = tmp_path / "g.csv.gz"
    body = "t;out\r\n" + "\r\n".join(_rows(";", ",")) + "\r\n"
    path.write_bytes(gzip.compress(body.encode()))
    _check(path)


def test_lone_cr_line_ends_and_no_final_newline(tmp_path: Path) -> None:
    path = tmp_path / "cr.csv"
    path.write_bytes(("t,out\r" + "\r".join(_rows())).encode())
    _check(path)


def test_error_row_is_a_file_line_across_pieces(tmp_path: Path) -> None:
    rows = _rows()
    rows[250] = "125.0,oops"
    path = tmp_path / "e.csv"
    path.write_text("# x\nt,out\n" + "\n".join(rows) + "\n")
    with pytest.raises(RunFileError) as info:
        parse_run_file(path, kind="static")
    # line 1 comment, line 2 header, data row k on line k + 3
    assert (info.value.row, info.value.column) == (253, "out")
