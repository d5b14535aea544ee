"""The CSV is parsed in pieces cut at newlines on a pool: pieces must not change the result.

Each file is parsed with tiny pieces (a few lines each) and compared with the values written.
The pieces after the first go to the polars fast path: with it on and off, the channels must
be bit-identical and every error the same text, row and column.
"""

from __future__ import annotations

import gzip
import random
from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest
from numpy.testing import assert_array_equal

import gyroqual.runfiles.parser as parser
from gyroqual.runfiles.parser import RunFileError, open_run_file, parse_run_file
from gyroqual.runfiles.profile import ImportProfile

N = 300
T = np.arange(N) * 0.5
OUT = np.arange(N) * -1.25


@pytest.fixture(autouse=True)
def tiny_pieces(monkeypatch: pytest.MonkeyPatch) -> None:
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


# ---- the polars fast path gives what pyarrow gives ------------------------------------


def _both(path: Path, monkeypatch: pytest.MonkeyPatch, **kw: object) -> tuple[object, object, int]:
    """(fast path result, pyarrow-only result, pieces the fast path answered); a result is
    a ParsedRun or the RunFileError raised."""
    answered = 0
    fast_piece = parser.RunFileReader._fast_piece

    def counting(self: parser.RunFileReader, chunk: bytes) -> object:
        nonlocal answered
        got = fast_piece(self, chunk)
        answered += got is not None
        return got

    def run() -> object:
        try:
            return parse_run_file(path, kind=kw.pop("kind", "static"), **dict(kw))  # type: ignore[arg-type]
        except RunFileError as exc:
            return exc

    monkeypatch.setattr(parser.RunFileReader, "_fast_piece", counting)
    fast = run()
    monkeypatch.setattr(parser, "CSV_FAST_PATH", False)
    slow = run()
    monkeypatch.setattr(parser, "CSV_FAST_PATH", True)
    return fast, slow, answered


def _same(fast: object, slow: object) -> None:
    if isinstance(slow, RunFileError):
        assert isinstance(fast, RunFileError), f"fast path accepted what pyarrow rejects: {slow}"
        assert (str(fast), fast.row, fast.column) == (str(slow), slow.row, slow.column)
        return
    assert not isinstance(fast, RunFileError), f"fast path rejected a good file: {fast}"
    assert fast.n_rows == slow.n_rows  # type: ignore[attr-defined]
    assert fast.columns == slow.columns  # type: ignore[attr-defined]
    for name, values in slow.channels.items():  # type: ignore[attr-defined]
        assert_array_equal(fast.channels[name].view(np.int64), values.view(np.int64))  # type: ignore[attr-defined]


def _write(tmp_path: Path, body: str, name: str = "f.csv") -> Path:
    path = tmp_path / name
    path.write_bytes(body.encode())
    return path


def test_plain_file_goes_through_the_fast_path(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = _write(tmp_path, "t,out\n" + "\n".join(_rows()) + "\n")
    fast, slow, answered = _both(path, monkeypatch)
    _same(fast, slow)
    assert answered > 10  # 200 rows of ~12 bytes in 80-byte pieces
    assert_array_equal(fast.channels["t"], T)  # type: ignore[attr-defined]
    assert_array_equal(fast.channels["out"], OUT)  # type: ignore[attr-defined]


def test_seventeen_digit_floats_round_trip(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(7)
    out = rng.standard_normal(N) * 10.0 ** rng.integers(-300, 300, N)
    body = "t,out\n" + "".join(f"{float(t)!r},{o:.17g}\n" for t, o in zip(T, out, strict=True))
    fast, slow, answered = _both(_write(tmp_path, body), monkeypatch)
    _same(fast, slow)
    assert answered > 10
    assert_array_equal(fast.channels["out"], out)  # type: ignore[attr-defined]  # repr round trip


def _variants() -> dict[str, str]:
    lines = _rows()
    semi = _rows(";", ",")
    t = repr(float(T[150]))  # a row with a good time, so only its other cell is in question

    def with_row(k: int, text: str, rows: list[str] | None = None) -> str:
        rows = list(rows or lines)
        rows[k] = text
        return "t,out\n" + "\n".join(rows) + "\n"

    comments = list(lines)
    for k in range(len(comments) - 1, 0, -23):
        comments.insert(k, "# table paused")
        comments.insert(k, "")
    return {
        "semicolon decimal comma": "t;out\n" + "\n".join(semi) + "\n",
        "dot in a decimal-comma file": "t;out\n"
        + "\n".join([*semi[:150], t.replace(".", ",") + ";2.5"])
        + "\n",
        "comments and blank lines": "# c\nt,out\n" + "\n".join(comments) + "\n",
        "comment with as many fields": with_row(120, "# paused,here"),
        "crlf": "t,out\r\n" + "\r\n".join(lines) + "\r\n",
        "lone cr inside": with_row(99, lines[99] + "\r" + lines[100]).replace(
            lines[100] + "\n", "", 1
        ),
        "quoted numbers": "t,out\n"
        + "\n".join(f'"{r.split(",")[0]}",{r.split(",")[1]}' for r in lines)
        + "\n",
        "empty cell": with_row(150, f"{t},"),
        "empty quoted cell": with_row(150, f'{t},""'),
        "nan": with_row(150, f"{t},nan"),
        "inf": with_row(150, f"{t},-inf"),
        "non-numeric": with_row(150, f"{t},oops"),
        "non-numeric in the last row": with_row(N - 1, f"{float(T[-1])!r},oops"),
        "too many fields": with_row(150, f"{t},1,2"),
        "too few fields": with_row(150, t),
        "blank-looking row": with_row(150, "   "),
        "time step back": with_row(150, "1.0,2.0"),
        "time repeated": with_row(150, lines[149]),
        "trailing space": with_row(150, f"{t} ,2.0"),
        "leading plus": with_row(150, f"+{t},2.0"),
        "trailing blank lines": "t,out\n" + "\n".join(lines) + "\n\n\n",
        "no final newline": "t,out\n" + "\n".join(lines),
        "tab separated": "t\tout\n" + "\n".join(r.replace(",", "\t") for r in lines) + "\n",
    }


@pytest.mark.parametrize("case", sorted(_variants()))
def test_fast_path_and_pyarrow_agree(
    case: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    fast, slow, _ = _both(_write(tmp_path, _variants()[case]), monkeypatch)
    _same(fast, slow)


def test_gzip_and_profile_with_an_ignored_text_column(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    body = "Zeit;Signal;Kommentar;T\n" + "".join(
        f"{i};{i * 0.5:.1f};note {i};{250 + i % 7}\n".replace(".", ",") for i in range(N)
    )
    path = tmp_path / "p.csv.gz"
    path.write_bytes(gzip.compress(body.encode()))
    profile = ImportProfile(
        name="st", renames={"Zeit": "t", "Signal": "out", "T": "temp"},
        scale={"temp": 0.1}, offset={"out": -0.5}, ignore=("Kommentar",),
    )  # fmt: skip
    fast, slow, answered = _both(path, monkeypatch, kind="thermal", profile=profile)
    _same(fast, slow)
    assert answered > 10
    assert_array_equal(fast.channels["out"], np.arange(N) * 0.5 - 0.5)  # type: ignore[attr-defined]


def test_power_column_checked_on_the_fast_path(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    rows = [f"{i * 0.5},{i % 2},{i}" for i in range(N)]
    rows[170] = "85.0,2,170"
    fast, slow, _ = _both(
        _write(tmp_path, "t,power,out\n" + "\n".join(rows) + "\n"), monkeypatch, kind="power_cycles"
    )
    _same(fast, slow)
    assert isinstance(fast, RunFileError) and (fast.row, fast.column) == (172, "power")


_ALPHABET = ["0", "1", "5", "9", ".", ",", ";", "e", "E", "+", "-", " ", "\t", '"', "#", "\n",
             "\r", "n", "a", "i", "f", "x", "_"]  # fmt: skip


def test_fuzz_fast_piece_never_accepts_what_pyarrow_rejects(tmp_path: Path) -> None:
    """Random pieces: whenever the fast path answers, pyarrow reads the same values."""
    rng = random.Random(20261218)
    for sep, dec in ((",", "."), (";", ","), (";", "."), ("\t", ".")):
        header = f"t{sep}out{sep}temp\n"
        reader = open_run_file(_write(tmp_path, header + f"0{sep}1{sep}2\n"), kind="static")
        assert reader.delimiter == sep
        reader.decimal = dec
        options = reader._csv_options(skip_rows=0, block_size=1 << 16, use_threads=False)
        accepted = 0
        for _ in range(600):
            cells = [
                "".join(rng.choice(_ALPHABET) for _ in range(rng.randint(0, 4)))
                if rng.random() < 0.15
                else repr(rng.uniform(-1e3, 1e3)).replace(".", dec)
                for _ in range(3 * rng.randint(1, 4))
            ]
            rows = [sep.join(cells[k : k + 3]) for k in range(0, len(cells), 3)]
            chunk = ("\n".join(rows) + "\n").encode()
            got = reader._fast_piece(chunk)
            if got is None:
                continue
            accepted += 1
            try:
                want = reader._piece(chunk, *options)
            except pa.ArrowException as exc:
                raise AssertionError(f"fast path read {chunk!r}, pyarrow says {exc}") from None
            assert len(want) == 1 and not isinstance(want[0].result, Exception), chunk
            assert want[0].num_rows == got.num_rows, chunk
            for name, values in want[0].result.items():  # type: ignore[union-attr]
                assert_array_equal(got.result[name].view(np.int64), values.view(np.int64))  # type: ignore[index]
        assert accepted > 100  # most random pieces are plain numbers: the path is exercised
