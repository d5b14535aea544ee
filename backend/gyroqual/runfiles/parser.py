"""Read a run file (CSV, gzip-compressed CSV or Parquet) into canonical float64 channels.

The one reader of station files: the REST upload and the ``gyroqual analyze`` CLI both use it.
See ``docs/run-files.md`` for the contract. Decisions taken here:

- CSV: comma, semicolon or tab separated (detected from the header line, or the profile),
  decimal point or decimal comma (detected from the first data lines when the delimiter is
  not a comma). ``#`` comment lines and blank lines before the header are skipped; inside the
  data, blank lines and ``#`` lines are skipped too, unless a ``#`` line holds as many fields
  as the header (it would read as data: rejected, with its line number).
- Unknown columns are rejected by name (a typo such as ``temperatur`` would otherwise drop
  data silently); an import profile can rename them or list them under ``ignore``. The raw
  bytes are kept verbatim anyway, so nothing in the file is lost.
- Every canonical column present is kept, also when the kind does not list it.
- Validation is vectorised per block (finite values, ``t`` strictly increasing, ``power`` in
  {0, 1}, ``axis`` in x/y/z). Only on error is the file scanned line by line, to name the
  first bad row as a text editor numbers it (1-based line of the file; for Parquet the 1-based
  data row).
- Arrow arrays become numpy arrays through their data buffers, not ``to_numpy()``: pyarrow's
  conversions import pandas when it is installed (some 55 MB in a server that never uses it);
  ``pyarrow.parquet`` and ``pyarrow.compute`` are imported only for the files that need them.
- Fast path: the pieces after the first of a plain numeric CSV (no ``axis`` column) are
  parsed by polars (about 1.7x less CPU than pyarrow's reader). It only ever answers with
  values that pyarrow would give too: a piece that polars rejects, that holds an empty cell,
  a lone CR (a line break to pyarrow, a cell character to polars), a ``.`` in a decimal-comma
  file (polars takes both marks), or that fails a check (NaN, time step, power) is parsed
  again by pyarrow, so every error is found and located as without the fast path. polars is
  imported on the first such piece, not with the server.
"""

from __future__ import annotations

import functools
import gzip
import io
import itertools
import os
import threading
import zlib
from collections import deque
from collections.abc import Iterator, Mapping
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any, BinaryIO, Literal, Protocol

import numpy as np
import pyarrow as pa
import pyarrow.csv as pacsv

from gyroqual.runfiles.kinds import AXIS_CODES, COLUMNS, KINDS, RunKind
from gyroqual.runfiles.profile import ImportProfile

if TYPE_CHECKING:
    import pyarrow.parquet as pq

RunFormat = Literal["csv", "csv.gz", "parquet"]

#: Rows per Parquet batch; bytes per CSV piece parsed on the pool, and pieces in flight.
PARQUET_BATCH_ROWS = 1 << 20
CSV_CHUNK_BYTES = 2 << 20
CSV_PIECES_AHEAD = 4
#: Parse the pieces after the first with polars where it gives pyarrow's values (see above).
CSV_FAST_PATH = True
_POOL: ThreadPoolExecutor | None = None
_POOL_LOCK = threading.Lock()
#: glibc's heap, not pyarrow's mimalloc pool (which keeps the pieces' freed pages resident).
_ARROW_POOL = pa.system_memory_pool()


def _csv_pool() -> ThreadPoolExecutor:
    """One process-wide pool for CSV pieces (pyarrow parses without holding the GIL)."""
    global _POOL
    with _POOL_LOCK:
        if _POOL is None:
            _POOL = ThreadPoolExecutor(
                max_workers=max(2, min(8, os.cpu_count() or 2)), thread_name_prefix="csv"
            )
        return _POOL


def _read_csv_piece(
    chunk: pa.Buffer,
    read: pacsv.ReadOptions,
    parse: pacsv.ParseOptions,
    convert: pacsv.ConvertOptions,
) -> pa.Table:
    return pacsv.read_csv(
        pa.BufferReader(chunk),
        read_options=read,
        parse_options=parse,
        convert_options=convert,
        memory_pool=_ARROW_POOL,
    )


@functools.cache
def _polars() -> ModuleType | None:
    """polars, imported on first use (some 50 MB of RSS); None when it is not installed."""
    try:
        import polars
    except ImportError:
        return None
    return polars


_SNIFF_LINES = 20


def _axis_values() -> pa.Array:
    """The axis letters as an Arrow string array, in code order (built from buffers)."""
    letters = sorted(AXIS_CODES, key=AXIS_CODES.__getitem__)
    offsets = np.cumsum([0, *(len(s) for s in letters)], dtype=np.int32)
    data = "".join(letters).encode()
    return pa.Array.from_buffers(
        pa.string(), len(letters), [None, pa.py_buffer(offsets), pa.py_buffer(data)]
    )


def _numpy(arr: pa.Array) -> np.ndarray:
    """A float64 numpy view (or copy, for other numeric types) of a null-free Arrow array."""
    if arr.type != pa.float64():
        arr = arr.cast(pa.float64())
    return np.frombuffer(arr.buffers()[1], dtype=np.float64, count=len(arr), offset=8 * arr.offset)


def _first_null(arr: pa.Array) -> int:
    """The index of the first null of an Arrow array that has nulls."""
    bits = np.frombuffer(arr.buffers()[0], dtype=np.uint8)
    valid = np.unpackbits(bits, bitorder="little")[arr.offset : arr.offset + len(arr)]
    return int(np.flatnonzero(valid == 0)[0])


class RunFileError(ValueError):
    """A run file that cannot be read; names the file and, where known, the row and column.

    ``row`` is the 1-based line number of the file as a text editor shows it (CSV), or the
    1-based data row (Parquet).
    """

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        row: int | None = None,
        column: str | None = None,
    ) -> None:
        self.message = message
        self.file = file
        self.row = row
        self.column = column
        super().__init__(self.__str__())

    def __str__(self) -> str:
        where = []
        if self.file:
            where.append(f"file {self.file!r}")
        if self.row is not None:
            where.append(f"row {self.row}")
        if self.column is not None:
            where.append(f"column {self.column!r}")
        return f"{self.message} ({', '.join(where)})" if where else self.message


@dataclass(frozen=True)
class ParsedRun:
    """A whole run file in memory.

    Attributes
    ----------
    channels
        Canonical column name -> float64 array (``axis`` as :data:`kinds.AXIS_CODES`).
    n_rows
        Number of data rows.
    format
        ``csv``, ``csv.gz`` or ``parquet``.
    columns
        Canonical names in file order.
    source_columns
        The kept columns' names as written in the file.
    delimiter, decimal
        As detected or given (``None`` for Parquet).
    """

    channels: dict[str, np.ndarray]
    n_rows: int
    format: RunFormat
    columns: tuple[str, ...]
    source_columns: tuple[str, ...]
    delimiter: str | None = None
    decimal: str | None = None


class RunFileTooLarge(RunFileError):
    """The file's data, decompressed, pass ``limit_bytes`` (a gzip or Parquet bomb).

    Reading stops at the limit: a file that expands past it is refused without being read
    whole (docs/run-files.md "Size limits").
    """

    def __init__(self, message: str, *, file: str | None = None, limit_bytes: int) -> None:
        self.limit_bytes = limit_bytes
        super().__init__(message, file=file)


class _LimitedReader(io.RawIOBase):
    """Reads ``inner`` (decompressed bytes) and raises :class:`RunFileTooLarge` once more
    than ``limit_bytes`` came out of it."""

    def __init__(self, inner: BinaryIO, limit_bytes: int, name: str) -> None:
        self._inner = inner
        self._limit = limit_bytes
        self._name = name
        self._count = 0

    def readable(self) -> bool:
        return True

    def readinto(self, buffer: Any) -> int:
        view = memoryview(buffer).cast("B")
        # one byte past the limit is enough to know the data pass it
        want = min(len(view), self._limit + 1 - self._count)
        if want <= 0:
            want = 1
        data = self._inner.read(want)
        n = len(data)
        view[:n] = data
        self._count += n
        if self._count > self._limit:
            raise RunFileTooLarge(
                f"the decompressed data pass the limit of {self._limit} bytes "
                "(max_decompressed_bytes)",
                file=self._name,
                limit_bytes=self._limit,
            )
        return n

    def close(self) -> None:
        try:
            self._inner.close()
        finally:
            super().close()


class GrowingFile(Protocol):
    """A file still being written (an upload streaming in), read while it grows.

    ``follow()`` opens a binary reader from its start that waits for bytes not written yet
    and ends at the last one; ``wait()`` blocks until the file is complete. Both raise
    ``OSError`` when the upload is broken off.
    """

    def follow(self) -> BinaryIO: ...

    def wait(self) -> object: ...


class _OwningGzipFile(gzip.GzipFile):
    """A gzip reader that also closes the file object it decompresses."""

    def __init__(self, raw: BinaryIO) -> None:
        super().__init__(fileobj=raw, mode="rb")
        self._raw = raw

    def close(self) -> None:
        try:
            super().close()
        finally:
            self._raw.close()


def detect_format(
    path: Path, filename: str | None = None, *, growing: GrowingFile | None = None
) -> RunFormat:
    """The format from the file's magic bytes (gzip ``1f 8b``, Parquet ``PAR1``)."""
    name = filename or path.name
    try:
        with growing.follow() if growing is not None else open(path, "rb") as fh:
            head = fh.read(4)
    except OSError as exc:
        raise RunFileError(f"cannot open the file: {exc.strerror}", file=name) from None
    if not head:
        raise RunFileError("the file is empty", file=name)
    if head[:2] == b"\x1f\x8b":
        return "csv.gz"
    if head == b"PAR1":
        return "parquet"
    if name.lower().endswith((".parquet", ".pq")):
        raise RunFileError(
            "not a Parquet file (the 'PAR1' magic bytes are missing)", file=name, row=None
        )
    if name.lower().endswith(".gz"):
        raise RunFileError("not a gzip file (the gzip magic bytes are missing)", file=name)
    return "csv"


class _LocalError(Exception):
    """A bad value at the 0-based row ``index`` of one batch (located in the file later)."""

    def __init__(self, message: str, index: int, column: str) -> None:
        super().__init__(message)
        self.message = message
        self.index = index
        self.column = column


@dataclass(frozen=True)
class _Converted:
    """A batch converted on the pool: its rows and its channels (or its first error)."""

    num_rows: int
    result: dict[str, np.ndarray] | _LocalError


class RunFileReader:
    """Streams a run file block by block as validated canonical float64 channels.

    Create with :func:`open_run_file`. ``columns``, ``format``, ``delimiter`` and
    ``decimal`` are known on creation (the header is read then); :meth:`batches` yields
    ``{canonical name: float64 array}`` per block and raises :class:`RunFileError` on the
    first bad value. ``n_rows`` is final once the iteration ended.
    """

    def __init__(
        self,
        path: Path,
        *,
        kind: RunKind | str,
        profile: ImportProfile | None = None,
        filename: str | None = None,
        growing: GrowingFile | None = None,
        max_data_bytes: int | None = None,
    ) -> None:
        self.path = Path(path)
        self.name = filename or self.path.name
        self._growing = growing
        self.max_data_bytes = max_data_bytes
        try:
            self.kind = RunKind(kind)
        except ValueError:
            raise RunFileError(
                f"unknown run kind {kind!r}; kinds are {', '.join(k.value for k in RunKind)}",
                file=self.name,
            ) from None
        self.profile = profile or ImportProfile()
        self.format: RunFormat = detect_format(self.path, filename, growing=growing)
        self.delimiter: str | None = None
        self.decimal: str | None = None
        self.header_line: int | None = None
        self.n_rows = 0
        self._parquet: pq.ParquetFile | None = None
        source = self._open_parquet() if self.format == "parquet" else self._sniff_csv()
        self.source_names: tuple[str, ...] = source
        self._map_columns(source)

    # -- header ------------------------------------------------------------------------

    def _open_parquet(self) -> tuple[str, ...]:
        import pyarrow.parquet as pq

        if self._growing is not None:
            self._growing.wait()  # the footer comes last
        try:
            self._parquet = pq.ParquetFile(self.path)
        except (pa.ArrowException, OSError) as exc:
            raise RunFileError(f"not a valid Parquet file: {exc}", file=self.name) from None
        if self.max_data_bytes is not None:
            meta = self._parquet.metadata
            declared = sum(
                meta.row_group(i).column(j).total_uncompressed_size
                for i in range(meta.num_row_groups)
                for j in range(meta.num_columns)
            )
            if declared > self.max_data_bytes:
                raise self._too_large(f"the Parquet pages hold {declared} bytes uncompressed")
        return tuple(self._parquet.schema_arrow.names)

    def _too_large(self, what: str) -> RunFileTooLarge:
        assert self.max_data_bytes is not None
        return RunFileTooLarge(
            f"{what}; the limit is {self.max_data_bytes} bytes (max_decompressed_bytes)",
            file=self.name,
            limit_bytes=self.max_data_bytes,
        )

    def _binary(self) -> BinaryIO:
        """The file's (decompressed) bytes from the start; follows a growing upload."""
        raw = self._growing.follow() if self._growing is not None else open(self.path, "rb")  # noqa: SIM115
        if self.format == "csv.gz":
            gz: BinaryIO = _OwningGzipFile(raw)  # type: ignore[assignment]
            if self.max_data_bytes is None:
                return gz
            limited = _LimitedReader(gz, self.max_data_bytes, self.name)
            return io.BufferedReader(limited, buffer_size=1 << 16)  # type: ignore[return-value]
        return raw

    def _text(self) -> io.TextIOBase:
        return io.TextIOWrapper(
            self._binary(), encoding="utf-8-sig", errors="replace", newline=None
        )

    def _sniff_csv(self) -> tuple[str, ...]:
        pre = 0
        header: str | None = None
        sample: list[str] = []
        try:
            with self._text() as fh:
                for line in fh:
                    text = line.rstrip("\n")
                    if header is None:
                        if not text.strip() or text.lstrip().startswith("#"):
                            pre += 1
                            continue
                        header = text
                        continue
                    if text.strip() and not text.lstrip().startswith("#"):
                        sample.append(text)
                        if len(sample) >= _SNIFF_LINES:
                            break
        except (EOFError, gzip.BadGzipFile, zlib.error) as exc:
            raise RunFileError(f"truncated or corrupt gzip data: {exc}", file=self.name) from None
        if header is None:
            raise RunFileError(
                "the file is empty (no header line, only comments or blank lines)", file=self.name
            )
        if not sample:
            raise RunFileError(
                "the file has a header but no data rows", file=self.name, row=pre + 1
            )
        self.header_line = pre + 1
        delimiter = self.profile.delimiter or _detect_delimiter(header)
        decimal = self.profile.decimal
        if decimal is None:
            decimal = "," if delimiter != "," and any("," in s for s in sample) else "."
        if delimiter == decimal:
            raise RunFileError(
                f"delimiter and decimal mark are both {delimiter!r}", file=self.name, row=pre + 1
            )
        self.delimiter, self.decimal = delimiter, decimal
        names = tuple(_clean_cell(c) for c in header.split(delimiter))
        for i, n in enumerate(names):
            if not n:
                raise RunFileError(
                    f"header column {i + 1} has no name", file=self.name, row=self.header_line
                )
        return names

    def _map_columns(self, source: tuple[str, ...]) -> None:
        prof = self.profile
        kept: list[tuple[str, str]] = []  # (source, canonical)
        seen: dict[str, str] = {}
        for name in source:
            if name in prof.ignore:
                continue
            canonical = prof.renames.get(name, name)
            if canonical not in COLUMNS:
                raise RunFileError(
                    f"unknown column {name!r}: the canonical columns are "
                    f"{', '.join(COLUMNS)}; rename or ignore it with an import profile",
                    file=self.name,
                    row=self.header_line,
                    column=name,
                )
            if canonical in seen:
                raise RunFileError(
                    f"columns {seen[canonical]!r} and {name!r} both give {canonical!r}",
                    file=self.name,
                    row=self.header_line,
                    column=name,
                )
            seen[canonical] = name
            kept.append((name, canonical))
        spec = KINDS[self.kind]
        missing = [c for c in spec.required if c not in seen]
        if missing:
            raise RunFileError(
                f"missing required column {missing[0]!r}: kind {self.kind.value} "
                f"({spec.clause}) requires {', '.join(spec.required)}",
                file=self.name,
                row=self.header_line,
                column=missing[0],
            )
        self._kept = kept
        self.columns: tuple[str, ...] = tuple(c for _, c in kept)
        self.source_columns: tuple[str, ...] = tuple(s for s, _ in kept)

    # -- data --------------------------------------------------------------------------

    def batches(self) -> Iterator[dict[str, np.ndarray]]:
        """Validated blocks of canonical float64 channels, in file order."""
        self.n_rows = 0
        self._last_t: float | None = None
        raw: Iterator[pa.RecordBatch | _Converted] = (
            self._parquet_batches() if self.format == "parquet" else self._csv_batches()
        )
        for batch in raw:
            if batch.num_rows == 0:
                continue
            yield self._convert(batch)
            self.n_rows += batch.num_rows
        if self.n_rows == 0:
            raise RunFileError("the file has no data rows", file=self.name)

    def _parquet_batches(self) -> Iterator[pa.RecordBatch]:
        assert self._parquet is not None
        schema = self._parquet.schema_arrow
        for source, canonical in self._kept:
            typ = schema.field(source).type
            if canonical == "axis":
                ok = pa.types.is_string(typ) or pa.types.is_large_string(typ)
                if pa.types.is_dictionary(typ):
                    ok = pa.types.is_string(typ.value_type)
                want = "text (x, y or z)"
            else:
                ok = pa.types.is_floating(typ) or pa.types.is_integer(typ)
                want = "a number (float or integer)"
            if not ok:
                raise RunFileError(
                    f"wrong Parquet schema: column {source!r} has type {typ}, expected {want}",
                    file=self.name,
                    column=source,
                )
        decoded = 0
        try:
            for batch in self._parquet.iter_batches(
                batch_size=PARQUET_BATCH_ROWS, columns=list(self.source_columns)
            ):
                # the footer's sizes are the writer's word: count what the pages decode to
                decoded += batch.nbytes
                if self.max_data_bytes is not None and decoded > self.max_data_bytes:
                    raise self._too_large(f"the Parquet data decode to at least {decoded} bytes")
                yield batch
        except (pa.ArrowException, OSError) as exc:
            raise RunFileError(f"corrupt Parquet data: {exc}", file=self.name) from None

    def _csv_options(
        self, *, skip_rows: int, block_size: int, use_threads: bool
    ) -> tuple[pacsv.ReadOptions, pacsv.ParseOptions, pacsv.ConvertOptions]:
        assert self.delimiter and self.decimal
        types = {s: (pa.string() if c == "axis" else pa.float64()) for s, c in self._kept}
        read = pacsv.ReadOptions(
            skip_rows=skip_rows,
            column_names=list(self.source_names),
            block_size=block_size,
            use_threads=use_threads,
        )

        def on_invalid_row(row: Any) -> str:
            return "skip" if row.text.lstrip().startswith("#") else "error"

        parse = pacsv.ParseOptions(delimiter=self.delimiter, invalid_row_handler=on_invalid_row)
        convert = pacsv.ConvertOptions(
            column_types=types,
            include_columns=list(self.source_columns),
            null_values=[],
            strings_can_be_null=False,
            quoted_strings_can_be_null=False,
            decimal_point=self.decimal,
        )
        return read, parse, convert

    def _csv_batches(self) -> Iterator[_Converted]:
        assert self.header_line is not None
        try:
            yield from self._csv_batches_parallel()
        except (pa.ArrowInvalid, pa.ArrowException, OSError, EOFError, zlib.error) as exc:
            located = self._locate_cell_error()
            if located is not None:
                raise located from None
            raise RunFileError(f"cannot read the CSV data: {exc}", file=self.name) from None

    def _raw_chunks(self) -> Iterator[bytes]:
        """The (decompressed) file in pieces of about CSV_CHUNK_BYTES cut after a newline.

        The first piece holds at least the header and the lines before it. A file whose
        lines end in a lone CR has no newline to cut at and comes as one piece.
        """
        assert self.header_line is not None
        carry = b""
        need_lines = self.header_line
        with self._binary() as fh:
            while True:
                data = fh.read(CSV_CHUNK_BYTES)
                if not data:
                    break
                cut = data.rfind(b"\n") + 1
                if cut == 0 or (
                    need_lines and carry.count(b"\n") + data.count(b"\n", 0, cut) < need_lines
                ):
                    carry += data
                    continue
                need_lines = 0
                piece = b"".join((carry, memoryview(data)[:cut]))  # one copy
                carry = data[cut:]
                yield piece
        if carry:
            yield carry

    def _csv_batches_parallel(self) -> Iterator[_Converted]:
        """Parse pieces of the file on a thread pool, in order, a few pieces ahead.

        pyarrow's streaming CSV reader parses one block at a time; its table reader is
        parallel but holds the whole file. Cutting the file at newlines (values hold no
        newlines: pyarrow's own default) and parsing each piece as a small table on a pool
        gives the table reader's speed with bounded memory. A file of one piece (most station
        files) is parsed in the calling thread: no hand-off to the pool and back.
        """
        assert self.header_line is not None
        chunks = self._raw_chunks()
        head = list(itertools.islice(chunks, 2))
        if len(head) == 1:
            read, parse, convert = self._csv_options(
                skip_rows=self.header_line, block_size=len(head[0]) + 1, use_threads=False
            )
            yield from self._piece(head[0], read, parse, convert)
            return
        pool = _csv_pool()
        pending: deque[Future[list[_Converted]]] = deque()
        first = True
        fast = CSV_FAST_PATH and all(c != "axis" for _, c in self._kept)
        try:
            for chunk in itertools.chain(head, chunks):
                read, parse, convert = self._csv_options(
                    skip_rows=self.header_line if first else 0,
                    block_size=len(chunk) + 1,
                    use_threads=False,
                )
                # the first piece holds the header lines: pyarrow skips them as they were read
                pending.append(
                    pool.submit(self._piece, chunk, read, parse, convert, fast and not first)
                )
                first = False
                while len(pending) > CSV_PIECES_AHEAD or (pending and pending[0].done()):
                    yield from pending.popleft().result()
            while pending:
                yield from pending.popleft().result()
        finally:
            for f in pending:
                f.cancel()

    def _piece(
        self,
        chunk: bytes,
        read: pacsv.ReadOptions,
        parse: pacsv.ParseOptions,
        convert: pacsv.ConvertOptions,
        fast: bool = False,
    ) -> list[_Converted]:
        """Parse and check one CSV piece (on the pool); stops at the first bad batch."""
        if fast:
            converted = self._fast_piece(chunk)
            if converted is not None:
                return [converted]
        table = _read_csv_piece(pa.py_buffer(chunk), read, parse, convert)
        out: list[_Converted] = []
        for batch in table.to_batches():
            try:
                out.append(_Converted(batch.num_rows, self._convert_local(batch)))
            except _LocalError as exc:
                out.append(_Converted(batch.num_rows, exc))
                break
        return out

    def _fast_piece(self, chunk: bytes) -> _Converted | None:
        """One piece (no header lines) parsed and checked by polars; None where pyarrow
        must parse it: polars failed or could differ, or a check failed (pyarrow then finds
        the same bad value, and its error, from the same values)."""
        pl = _polars()
        if pl is None or not chunk:
            return None
        if b"\r" in chunk and chunk.count(b"\r") != chunk.count(b"\r\n"):
            return None  # a lone CR ends a line for pyarrow, not for polars
        comma = self.decimal == ","
        if comma and b"." in chunk:
            return None  # polars reads '1.5' in a decimal-comma file; pyarrow rejects it
        kept = dict(self._kept)
        try:
            frame = pl.read_csv(
                chunk,
                has_header=False,
                separator=self.delimiter or ",",
                schema={s: (pl.Float64 if s in kept else pl.String) for s in self.source_names},
                columns=[self.source_names.index(s) for s in self.source_columns],
                decimal_comma=comma,
                infer_schema=False,
            )
        except Exception:  # any polars refusal: pyarrow reads the piece and names the error
            return None
        columns: dict[str, np.ndarray] = {}
        for source in self.source_columns:
            series = frame.get_column(source)
            if series.null_count():
                return None
            columns[source] = series.to_numpy()
        try:
            return _Converted(frame.height, self._check(columns))
        except _LocalError:
            return None

    def _convert(self, batch: pa.RecordBatch | _Converted) -> dict[str, np.ndarray]:
        """A batch's checked channels; errors located at the batch's rows in the file."""
        offset = self.n_rows
        result: dict[str, np.ndarray] | _LocalError
        if isinstance(batch, _Converted):
            result = batch.result
        else:
            try:
                result = self._convert_local(batch)
            except _LocalError as exc:
                result = exc
        if isinstance(result, _LocalError):
            raise self._row_error(result.message, offset + result.index, result.column)
        t = result.get("t")
        if t is not None and len(t):
            source = self.source_columns[self.columns.index("t")]
            if self._last_t is not None and not t[0] > self._last_t:
                raise self._row_error(
                    f"time not strictly increasing: {float(t[0])!r} after {self._last_t!r}",
                    offset,
                    source,
                )
            self._last_t = float(t[-1])
        return result

    def _convert_local(self, batch: pa.RecordBatch) -> dict[str, np.ndarray]:
        """Convert and check one batch on its own (thread-safe: reads only settings).

        Raises ``_LocalError`` with the 0-based row within the batch; the time step from
        the previous batch is checked by :meth:`_convert`.
        """
        columns: dict[str, np.ndarray] = {}
        for source, canonical in self._kept:
            arr = batch.column(source)
            if arr.null_count:
                raise _LocalError("empty value (null)", _first_null(arr), source)
            if canonical == "axis":
                import pyarrow.compute as pc

                codes = pc.index_in(pc.utf8_lower(pc.utf8_trim_whitespace(arr)), _axis_values())
                if codes.null_count:
                    k = _first_null(codes)
                    raise _LocalError(f"axis value {arr[k].as_py()!r} is not x, y or z", k, source)
                columns[source] = _numpy(codes)
            else:
                columns[source] = _numpy(arr)
        return self._check(columns)

    def _check(self, columns: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Scale, offset and check a batch's float64 columns (by source name, null-free).

        Raises ``_LocalError`` with the 0-based row within the batch.
        """
        out: dict[str, np.ndarray] = {}
        for source, canonical in self._kept:
            values = columns[source]
            if canonical != "axis":
                scale = self.profile.scale.get(canonical)
                shift = self.profile.offset.get(canonical)
                if scale is not None:
                    values = values * scale
                if shift is not None:
                    values = values + shift
                finite = np.isfinite(values)
                if not finite.all():
                    k = int(np.flatnonzero(~finite)[0])
                    what = "NaN" if np.isnan(values[k]) else "infinite value"
                    raise _LocalError(f"{what} in column {source!r}", k, source)
                if canonical == "power":
                    ok = (values == 0.0) | (values == 1.0)
                    if not ok.all():
                        k = int(np.flatnonzero(~ok)[0])
                        raise _LocalError(
                            f"power must be 0 or 1, got {float(values[k])!r}", k, source
                        )
                if canonical == "t":
                    bad = np.diff(values) <= 0
                    if bad.any():
                        k = int(np.flatnonzero(bad)[0])
                        raise _LocalError(
                            f"time not strictly increasing: {float(values[k + 1])!r} after "
                            f"{float(values[k])!r}",
                            k + 1,
                            source,
                        )
            out[canonical] = values
        return out

    # -- error location (slow path, only when something is wrong) -----------------------

    def _row_error(self, message: str, data_index: int, column: str) -> RunFileError:
        """An error at the 0-based data row ``data_index``, located as a file row number."""
        if self.format == "parquet":
            return RunFileError(message, file=self.name, row=data_index + 1, column=column)
        row = None
        for k, line_no, _fields in self._data_lines():
            if k == data_index:
                row = line_no
                break
        return RunFileError(message, file=self.name, row=row, column=column)

    def _data_lines(self) -> Iterator[tuple[int, int, list[str]]]:
        """(data index, file line number, fields) of each data row the CSV reader keeps."""
        assert self.header_line is not None and self.delimiter
        k = 0
        with self._text() as fh:
            for line_no, line in enumerate(fh, start=1):
                if line_no <= self.header_line:
                    continue
                text = line.rstrip("\n")
                if not text:
                    continue
                fields = text.split(self.delimiter)
                if text.lstrip().startswith("#") and len(fields) != len(self.source_names):
                    continue
                yield k, line_no, fields
                k += 1

    def _locate_cell_error(self) -> RunFileError | None:
        """The first row whose field count or cell the CSV reader rejected."""
        n = len(self.source_names)
        index = {s: self.source_names.index(s) for s in self.source_columns}
        try:
            for _k, line_no, fields in self._data_lines():
                if len(fields) != n:
                    return RunFileError(
                        f"row has {len(fields)} fields, the header has {n}",
                        file=self.name,
                        row=line_no,
                    )
                if fields[0].lstrip().startswith("#"):
                    return RunFileError(
                        "a '#' comment line inside the data has as many fields as the header; "
                        "put comments before the header or drop the delimiters from them",
                        file=self.name,
                        row=line_no,
                    )
                for source, canonical in self._kept:
                    cell = _clean_cell(fields[index[source]])
                    if canonical == "axis":
                        continue
                    if not cell:
                        return RunFileError(
                            "empty cell", file=self.name, row=line_no, column=source
                        )
                    if not _is_number(cell, self.decimal or "."):
                        return RunFileError(
                            f"non-numeric cell {cell!r}"
                            + (" (decimal mark is ',')" if self.decimal == "," else ""),
                            file=self.name,
                            row=line_no,
                            column=source,
                        )
        except (EOFError, gzip.BadGzipFile, zlib.error) as exc:
            return RunFileError(f"truncated or corrupt gzip data: {exc}", file=self.name)
        return None


def _detect_delimiter(header: str) -> str:
    counts = {d: header.count(d) for d in (";", "\t")}
    best = max(counts, key=counts.__getitem__)
    return best if counts[best] > 0 else ","


def _clean_cell(cell: str) -> str:
    cell = cell.strip()
    if len(cell) >= 2 and cell[0] == cell[-1] == '"':
        cell = cell[1:-1].strip()
    return cell


def _is_number(cell: str, decimal: str) -> bool:
    other = "," if decimal == "." else "."
    if other in cell:
        return False
    try:
        float(cell.replace(decimal, ".") if decimal == "," else cell)
    except ValueError:
        return False
    return True


def open_run_file(
    path: str | Path,
    *,
    kind: RunKind | str,
    profile: ImportProfile | None = None,
    filename: str | None = None,
    growing: GrowingFile | None = None,
    max_data_bytes: int | None = None,
) -> RunFileReader:
    """Open a run file for streaming; reads and checks the header (columns, kind) now.

    ``growing`` reads ``path`` while it is still being written (an upload streaming in):
    parsing then keeps pace with the transfer, and Parquet waits for the whole file.
    ``max_data_bytes`` bounds the decompressed gzip bytes and the Parquet pages'
    uncompressed (declared and decoded) size; None: unbounded.

    Raises
    ------
    RunFileTooLarge
        The decompressed data pass ``max_data_bytes`` (reading stops there).
    RunFileError
        Empty file, unknown or missing columns, wrong Parquet schema, corrupt gzip.
    """
    return RunFileReader(
        Path(path),
        kind=kind,
        profile=profile,
        filename=filename,
        growing=growing,
        max_data_bytes=max_data_bytes,
    )


def parse_run_file(
    path: str | Path,
    *,
    kind: RunKind | str,
    profile: ImportProfile | None = None,
    filename: str | None = None,
) -> ParsedRun:
    """Read a whole run file into canonical float64 channels.

    Parameters
    ----------
    path
        The file (CSV, gzip-compressed CSV or Parquet; detected from its magic bytes).
    kind
        Run kind; its required columns (``runfiles.kinds.KINDS``) must be present.
    profile
        Import profile: renames, scale and offset per column, delimiter, decimal mark.
    filename
        Name used in error messages (the uploaded file's name); defaults to the path's.

    Returns
    -------
    ParsedRun
        Channels in canonical names (units of ``runfiles.kinds.COLUMNS``), ``axis`` as
        float codes.

    Raises
    ------
    RunFileError
        Naming file, row (1-based line of the file for CSV) and column of the first problem.
    """
    reader = open_run_file(path, kind=kind, profile=profile, filename=filename)
    parts: dict[str, list[np.ndarray]] = {c: [] for c in reader.columns}
    for block in reader.batches():
        for name, values in block.items():
            parts[name].append(values)
    channels = {
        name: np.concatenate(chunks) if len(chunks) > 1 else np.array(chunks[0], dtype=np.float64)
        for name, chunks in parts.items()
    }
    return ParsedRun(
        channels=channels,
        n_rows=reader.n_rows,
        format=reader.format,
        columns=reader.columns,
        source_columns=reader.source_columns,
        delimiter=reader.delimiter,
        decimal=reader.decimal,
    )
