"""Raw run files kept verbatim, content-addressed by SHA-256 under ``Settings.data_dir``.

Layout: ``<data_dir>/raw/<sha[:2]>/<sha>``; uploads are first written to
``<data_dir>/incoming/`` (same file system) while hashing, then moved into place with an
atomic rename, so a reader never sees a half-written file. An upload can be read while it is
still being written (:meth:`Incoming.follow`), so that parsing runs alongside the transfer.
"""

from __future__ import annotations

import hashlib
import io
import os
import re
import tempfile
import threading
from pathlib import Path
from types import TracebackType
from typing import BinaryIO

_SHA = re.compile(r"^[0-9a-f]{64}$")
CHUNK_BYTES = 1 << 20


class UploadAborted(OSError):
    """The upload being followed ended before its last byte (client gone, limit, bad body)."""


class Incoming:
    """A temp file being written; hashes and counts as it goes.

    Use as a context manager: leaving it without :meth:`RawStore.commit` deletes the file.
    Other threads may read it while it grows (:meth:`follow`) and wait for its end
    (:meth:`wait`); :meth:`close` ends it, :meth:`abort` or :meth:`discard` breaks it off.
    """

    def __init__(self, store: RawStore) -> None:
        store.incoming_dir.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(dir=store.incoming_dir, prefix="upload-")
        self.path = Path(name)
        # unbuffered: a byte counted in ``size`` is in the file, visible to a follower
        self._fh = os.fdopen(fd, "wb", buffering=0)
        self._hash = hashlib.sha256()
        self.size = 0
        self.committed = False
        self._ended = threading.Condition()
        self._state = "writing"  # then "done" or "aborted"

    def write(self, data: bytes) -> None:
        self._hash.update(data)
        view = memoryview(data)
        while view:
            view = view[self._fh.write(view) or 0 :]
        with self._ended:
            self.size += len(data)
            self._ended.notify_all()

    def close(self) -> None:
        """The last byte is written (unless it was aborted before)."""
        if not self._fh.closed:
            self._fh.close()
        self._end("done")

    def abort(self) -> None:
        """Break the upload off: followers and :meth:`wait` raise :class:`UploadAborted`."""
        self._end("aborted")

    def _end(self, state: str) -> None:
        with self._ended:
            if self._state == "writing":
                self._state = state
            self._ended.notify_all()

    def is_complete(self) -> bool:
        """Every byte is written (:meth:`wait` would not block)."""
        with self._ended:
            return self._state == "done"

    def wait(self) -> tuple[str, int]:
        """Block until the upload is complete; its (SHA-256, size)."""
        with self._ended:
            self._ended.wait_for(lambda: self._state != "writing")
            if self._state == "aborted":
                raise UploadAborted("the upload was broken off")
        return self.sha256, self.size

    def follow(self) -> BinaryIO:
        """A binary reader of the file from its start that waits for bytes not written yet;
        it ends at the upload's last byte and raises :class:`UploadAborted` if it is broken off."""
        return io.BufferedReader(_Follower(self), buffer_size=CHUNK_BYTES)  # type: ignore[return-value]

    def _wait_beyond(self, pos: int) -> bool:
        """Wait until more than ``pos`` bytes are written (True) or the upload ended there."""
        with self._ended:
            self._ended.wait_for(lambda: self.size > pos or self._state != "writing")
            if self._state == "aborted":
                raise UploadAborted("the upload was broken off")
            return self.size > pos

    @property
    def sha256(self) -> str:
        return self._hash.hexdigest()

    def discard(self) -> None:
        self.abort()
        self.close()
        self.path.unlink(missing_ok=True)

    def __enter__(self) -> Incoming:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if not self.committed:
            self.discard()


class _Follower(io.RawIOBase):
    """Raw reader of a growing :class:`Incoming` (see :meth:`Incoming.follow`)."""

    def __init__(self, incoming: Incoming) -> None:
        self._incoming = incoming
        self._fh = open(incoming.path, "rb", buffering=0)  # noqa: SIM115 (closed by close())
        self._pos = 0

    def readable(self) -> bool:
        return True

    def readinto(self, buffer: memoryview) -> int:  # type: ignore[override]
        if not self._incoming._wait_beyond(self._pos):
            return 0
        n = self._fh.readinto(buffer) or 0
        self._pos += n
        return n

    def close(self) -> None:
        self._fh.close()
        super().close()


class RawStore:
    """Content-addressed store of raw files."""

    def __init__(self, data_dir: Path) -> None:
        self.root = Path(data_dir)
        self.raw_dir = self.root / "raw"
        self.incoming_dir = self.root / "incoming"

    def path(self, sha256: str) -> Path:
        if not _SHA.match(sha256):
            raise ValueError(f"sha256 must be 64 lowercase hex digits, got {sha256!r}")
        return self.raw_dir / sha256[:2] / sha256

    def exists(self, sha256: str) -> bool:
        return self.path(sha256).is_file()

    def incoming(self) -> Incoming:
        """A new temp file to stream an upload into."""
        return Incoming(self)

    def commit(self, incoming: Incoming) -> Path:
        """Move a finished upload into place (atomic rename); a file already there is kept."""
        incoming.close()
        target = self.path(incoming.sha256)
        if target.exists():
            incoming.discard()
        else:
            target.parent.mkdir(parents=True, exist_ok=True)
            os.replace(incoming.path, target)
        incoming.committed = True
        return target

    def put_file(self, source: Path) -> tuple[str, Path]:
        """Copy a file into the store by streaming it; returns (sha256, stored path)."""
        with self.incoming() as inc, open(source, "rb") as fh:
            while chunk := fh.read(CHUNK_BYTES):
                inc.write(chunk)
            return inc.sha256, self.commit(inc)

    def get(self, sha256: str) -> Path:
        """Path of a stored file; FileNotFoundError when it is not there."""
        p = self.path(sha256)
        if not p.is_file():
            raise FileNotFoundError(f"raw file {sha256} is not in {self.raw_dir}")
        return p

    def delete(self, sha256: str) -> None:
        self.path(sha256).unlink(missing_ok=True)
