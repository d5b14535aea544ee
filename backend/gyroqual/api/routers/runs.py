"""``/runs``: upload a station's run file with its meta, list, read, download, plot data.

The upload is read from the request stream by a streaming multipart parser straight into a
temp file under ``data_dir`` (hashed while it is written, never held in memory whole), with
``max_upload_bytes`` enforced while streaming. When the ``meta`` part comes before the
``file`` part (as curl -F and httpx send them in that order), the domain service starts at the
file's first byte and parses it while it streams in; otherwise after the body.

No database connection is held while the body streams: the credential check's transaction
is committed first (``release_connection``), the meta's look-ups end theirs before the file
is read, and the run's rows are written in one short transaction after the last byte. A body
that sends nothing for ``upload_stall_timeout_s`` is answered 408 and its temp file removed;
the uploads received at once are capped (``gyroqual.api.uploads``).
"""

from __future__ import annotations

import asyncio
import contextlib
import functools
import queue
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fastapi import APIRouter, Query, Request, Response, status
from fastapi.responses import FileResponse
from python_multipart.multipart import MultipartParser, parse_options_header
from sqlalchemy.orm import Session
from starlette.concurrency import run_in_threadpool

from gyroqual.api.access import allow, router_access, station_token_of
from gyroqual.api.deps import SessionDep, SettingsDep, release_connection
from gyroqual.api.downloads import attachment
from gyroqual.api.paging import IdPath, IdQuery, PageDep
from gyroqual.api.ratelimit import rate_limited
from gyroqual.api.uploads import UploadSlots
from gyroqual.domain.auth.roles import OPERATOR
from gyroqual.domain.errors import InvalidInput, PayloadTooLarge, RequestTimeout
from gyroqual.domain.lifecycle import STATUS_CHOICES, RunStatus
from gyroqual.domain.pagination import Page
from gyroqual.domain.runs import data as data_service
from gyroqual.domain.runs import service
from gyroqual.domain.runs.schemas import ChannelOut, RunData, RunDetail, RunOut
from gyroqual.limits import NO_NUL
from gyroqual.persistence.models import Run, StationToken
from gyroqual.persistence.rawstore import Incoming
from gyroqual.persistence.repositories import runs as runs_repo
from gyroqual.runfiles.kinds import RunKind
from gyroqual.settings import Settings

router = APIRouter(prefix="/runs", tags=["runs"], dependencies=[router_access(write=OPERATOR)])

MAX_META_BYTES = 1 << 20
#: Allowance for the multipart framing and the meta part on top of the file itself.
_FRAMING_BYTES = MAX_META_BYTES + (64 << 10)

MEDIA_TYPES = {
    "csv": "text/csv",
    "csv.gz": "application/gzip",
    "parquet": "application/vnd.apache.parquet",
}

_UPLOAD_BODY: dict[str, Any] = {
    "requestBody": {
        "required": True,
        "content": {
            "multipart/form-data": {
                "schema": {
                    "type": "object",
                    "required": ["file", "meta"],
                    "properties": {
                        "file": {
                            "type": "string",
                            "format": "binary",
                            "description": "the run file: CSV, CSV.gz or Parquet",
                        },
                        "meta": {
                            "type": "string",
                            "maxLength": MAX_META_BYTES,
                            "description": "JSON object: dut, kind, campaign, output_unit, "
                            "scale_factor, conditions, equipment, station, profile, notes, "
                            "attempt_reason (docs/run-files.md)",
                        },
                    },
                }
            }
        },
    }
}


class _DiskWriter:
    """Hashes and writes upload chunks on a thread (both release the GIL), so the event loop
    only reads the socket and splits the multipart body."""

    def __init__(self, incoming: Incoming) -> None:
        self.incoming = incoming
        self.error: BaseException | None = None
        self._queue: queue.Queue[bytes | None] = queue.Queue(maxsize=64)
        self._thread = threading.Thread(target=self._run, name="upload-writer", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while (item := self._queue.get()) is not None:
            if self.error is None:
                try:
                    self.incoming.write(item)
                except BaseException as exc:  # disk full, ...: reported by close()
                    self.error = exc

    def put(self, data: bytes) -> None:
        self._queue.put(data)

    def close(self) -> None:
        """Wait until every chunk is written; re-raise a write error."""
        if self._thread.is_alive():
            self._queue.put(None)
            self._thread.join()
        self.incoming.close()
        if self.error is not None:
            raise self.error


@dataclass
class _Upload:
    incoming: Incoming
    limit: int
    writer: _DiskWriter | None = None
    size: int = 0
    filename: str | None = None
    meta: bytearray = field(default_factory=bytearray)
    seen: set[str] = field(default_factory=set)
    part_name: str | None = None
    error: Exception | None = None


async def receive_upload(
    request: Request,
    settings: Settings,
    on_file: Callable[[_Upload, bytes], None] | None = None,
) -> tuple[_Upload, bytes]:
    """Stream a ``multipart/form-data`` body (parts ``file`` and ``meta``) to disk.

    Raises ``PayloadTooLarge`` as soon as the file passes ``settings.max_upload_bytes``
    (or Content-Length announces more), ``InvalidInput`` for a missing or unknown part.
    The returned temp file is the caller's to move or delete. ``on_file(upload, meta)`` is
    called when the file part starts after a complete meta part; on any error the upload
    is aborted (``Incoming.abort``) before this returns.
    """
    ctype, params = parse_options_header(request.headers.get("content-type", ""))
    boundary = params.get(b"boundary")
    if ctype != b"multipart/form-data" or not boundary:
        raise InvalidInput(
            "the upload must be multipart/form-data with a 'file' and a 'meta' part",
            field="body",
        )
    limit = settings.max_upload_bytes
    length = request.headers.get("content-length")
    if length and length.isdigit() and int(length) > limit + _FRAMING_BYTES:
        raise PayloadTooLarge(
            f"the upload is {int(length)} bytes; the limit is {limit} bytes (max_upload_bytes)",
            field="file",
            limit_bytes=limit,
        )
    up = _Upload(incoming=service.raw_store(settings).incoming(), limit=limit)
    up.writer = _DiskWriter(up.incoming)
    header_field = bytearray()
    header_value = bytearray()
    headers: dict[str, bytes] = {}

    def on_part_begin() -> None:
        headers.clear()
        up.part_name = None

    def on_header_field(data: bytes, start: int, end: int) -> None:
        header_field.extend(data[start:end])

    def on_header_value(data: bytes, start: int, end: int) -> None:
        header_value.extend(data[start:end])

    def on_header_end() -> None:
        headers[header_field.decode("latin-1").lower()] = bytes(header_value)
        header_field.clear()
        header_value.clear()

    def on_headers_finished() -> None:
        _disp, opts = parse_options_header(headers.get("content-disposition", b""))
        name = opts.get(b"name", b"").decode("utf-8", "replace")
        if name not in ("file", "meta"):
            up.error = InvalidInput(
                f"unexpected form field {name!r}: send 'file' and 'meta'", field=name or "body"
            )
            return
        if name in up.seen:
            up.error = InvalidInput(f"form field {name!r} is sent twice", field=name)
            return
        up.seen.add(name)
        up.part_name = name
        if name == "file":
            up.filename = opts.get(b"filename", b"").decode("utf-8", "replace") or "upload"
            if on_file is not None and "meta" in up.seen:
                on_file(up, bytes(up.meta))

    def on_part_data(data: bytes, start: int, end: int) -> None:
        if up.error is not None:
            return
        if up.part_name == "file":
            assert up.writer is not None
            up.writer.put(data[start:end])
            up.size += end - start
            if up.size > up.limit:
                up.error = PayloadTooLarge(
                    f"the file passes the limit of {up.limit} bytes (max_upload_bytes)",
                    file=up.filename,
                    field="file",
                    limit_bytes=up.limit,
                )
        elif up.part_name == "meta":
            up.meta.extend(data[start:end])
            if len(up.meta) > MAX_META_BYTES:
                up.error = PayloadTooLarge(
                    f"meta is larger than {MAX_META_BYTES} bytes", field="meta"
                )

    parser = MultipartParser(
        boundary,
        {
            "on_part_begin": on_part_begin,
            "on_header_field": on_header_field,
            "on_header_value": on_header_value,
            "on_header_end": on_header_end,
            "on_headers_finished": on_headers_finished,
            "on_part_data": on_part_data,
        },
    )
    stall_s = settings.upload_stall_timeout_s
    try:
        chunks = request.stream().__aiter__()
        while True:
            try:
                chunk = await asyncio.wait_for(anext(chunks), stall_s)
            except StopAsyncIteration:
                break
            except TimeoutError:
                raise RequestTimeout(
                    f"the upload sent no bytes for {stall_s:g} s (upload_stall_timeout_s) "
                    f"after {up.size} bytes of the file: nothing was stored",
                    field="body",
                ) from None
            if chunk:
                parser.write(chunk)
            if up.error is not None:
                raise up.error
        parser.finalize()
        await run_in_threadpool(up.writer.close)
        if "file" not in up.seen:
            raise InvalidInput("the upload has no 'file' part", field="file")
        if "meta" not in up.seen:
            raise InvalidInput("the upload has no 'meta' part (JSON)", field="meta")
    except BaseException as exc:
        up.incoming.abort()  # before close(): a follower must not take it for complete
        with contextlib.suppress(Exception):  # the first error is the one to report
            await run_in_threadpool(up.writer.close)
        up.incoming.discard()
        if isinstance(exc, InvalidInput | PayloadTooLarge | RequestTimeout):
            raise
        if isinstance(exc, Exception) and "multipart" in type(exc).__module__:
            raise InvalidInput(f"malformed multipart body: {exc}", field="body") from None
        raise
    return up, bytes(up.meta)


@router.post(
    "",
    operation_id="upload_run",
    status_code=status.HTTP_201_CREATED,
    openapi_extra=_UPLOAD_BODY,
    # operators sign in; test stations send ``Authorization: Bearer <station token>``
    dependencies=[allow(OPERATOR, station_token=True), rate_limited("upload")],
    responses={
        200: {"description": "the same bytes were stored for this DUT and kind already"},
        403: {"description": "the role or the station token may not upload this run"},
        408: {"description": "the body stalled (no bytes for upload_stall_timeout_s)"},
        413: {"description": "the file is larger than max_upload_bytes"},
        429: {
            "description": "too many uploads a minute, or at once, from this client or token "
            "(Retry-After)"
        },
        422: {"description": "bad meta or file; names the file, row and column"},
        503: {
            "description": "the database is unavailable, or this process receives "
            "max_concurrent_uploads already (Retry-After)"
        },
        507: {"description": "the server's storage is full; nothing was stored"},
    },
)
async def upload_run(
    request: Request, response: Response, session: SessionDep, settings: SettingsDep
) -> RunOut:
    """Upload a run file (multipart ``file``) with its ``meta`` JSON.

    201 with the new run; 200 with the existing run when the same bytes were uploaded for the
    same DUT and kind before.
    """
    token = station_token_of(request)
    user = getattr(request.state, "user", None)
    key = f"token:{token.id}" if token else f"user:{user.id if user else request.client}"
    slots: UploadSlots = request.app.state.upload_slots
    with slots.hold(key):
        # the credential check is done: no connection is held while the body streams
        await run_in_threadpool(release_connection, session)
        run, created = await _receive_and_ingest(request, session, settings, token)
    if not created:
        response.status_code = status.HTTP_200_OK
    return RunOut.model_validate(run)


async def _receive_and_ingest(
    request: Request, session: Session, settings: Settings, token: StationToken | None
) -> tuple[Run, bool]:
    """Stream the body to the raw store's incoming area and ingest it (while it streams when
    the meta came first)."""
    streaming: asyncio.Task[tuple[Run, bool]] | None = None

    def ingest(up: _Upload, meta: bytes, *, streamed: bool) -> Any:
        return run_in_threadpool(
            functools.partial(
                service.ingest_run,
                session=session,
                settings=settings,
                upload_path=up.incoming.path,
                filename=up.filename or "upload",
                meta=meta,
                sha256=None if streamed else up.incoming.sha256,
                upload=up.incoming if streamed else None,
                only_station_id=token.station_id if token else None,
                release=functools.partial(release_connection, session) if streamed else None,
            )
        )

    def start(up: _Upload, meta: bytes) -> None:
        nonlocal streaming
        streaming = asyncio.ensure_future(ingest(up, meta, streamed=True))

    try:
        up, meta = await receive_upload(request, settings, on_file=start)
    except BaseException:
        if streaming is not None:  # it stops at the aborted upload; the body's error wins
            with contextlib.suppress(BaseException):
                await streaming
        raise
    if streaming is not None:
        return await streaming
    # the file came before the meta: ingest it now that it is whole
    return await ingest(up, meta, streamed=False)  # type: ignore[no-any-return]


@router.get("", operation_id="list_runs")
def list_runs(
    session: SessionDep,
    paging: PageDep,
    dut: IdQuery = None,
    kind: RunKind | None = None,
    campaign: IdQuery = None,
    status_: str | None = Query(
        default=None,
        alias="status",
        max_length=16,
        pattern=f"^({'|'.join(RunStatus)})$",
        description=STATUS_CHOICES,
    ),
) -> Page[RunOut]:
    rows, total = runs_repo.list_runs(
        session,
        dut_id=dut,
        kind=kind.value if kind else None,
        campaign_id=campaign,
        status=status_,
        limit=paging.limit,
        offset=paging.offset,
    )
    return Page[RunOut](
        items=[RunOut.model_validate(r) for r in rows],
        total=total,
        limit=paging.limit,
        offset=paging.offset,
    )


def _detail(session: Any, run: Run) -> RunDetail:
    out = RunDetail.model_validate(run)
    out.equipment_ids = [e.equipment_id for e in runs_repo.equipment_of(session, run.id)]
    out.channels = [
        ChannelOut(name=c.name, unit=c.unit, n=c.n, min=c.vmin, max=c.vmax)
        for c in runs_repo.channels_of(session, run.id)
    ]
    return out


@router.get("/{run_id}", operation_id="get_run")
def get_run(session: SessionDep, run_id: IdPath) -> RunDetail:
    """A run with its status, flags, equipment and stored channels."""
    return _detail(session, service.get_run(session=session, run_id=run_id))


@router.get(
    "/{run_id}/file",
    operation_id="download_run_file",
    response_class=FileResponse,
    responses={200: {"description": "the original bytes, as uploaded"}},
)
def download_run_file(session: SessionDep, settings: SettingsDep, run_id: IdPath) -> FileResponse:
    """The original file, byte-identical, under its uploaded name (sanitised: its last path
    component, no control characters or quotes; RFC 6266 ``filename*`` plus an ASCII
    ``filename``)."""
    run, path = service.raw_file(session=session, settings=settings, run_id=run_id)
    return FileResponse(
        Path(path),
        media_type=MEDIA_TYPES.get(run.format, "application/octet-stream"),
        headers={"X-Content-SHA256": run.sha256, **attachment(run.filename, default="run-file")},
    )


@router.get("/{run_id}/data", operation_id="get_run_data")
def get_run_data(
    session: SessionDep,
    run_id: IdPath,
    channels: str | None = Query(
        default=None,
        max_length=1000,
        pattern=NO_NUL,
        description="comma-separated channel names (default: all but t)",
    ),
    max_points: int = Query(default=2000, ge=2, le=data_service.MAX_POINTS_LIMIT),
    t0: float | None = Query(default=None, description="window start [s]"),
    t1: float | None = Query(default=None, description="window end [s]"),
) -> RunData:
    """Channels for plotting: a min/max envelope of at most ``max_points`` per channel."""
    names = [c.strip() for c in channels.split(",") if c.strip()] if channels else None
    return data_service.run_data(
        session=session, run_id=run_id, channels=names, max_points=max_points, t0=t0, t1=t1
    )
