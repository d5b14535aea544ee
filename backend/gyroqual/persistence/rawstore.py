"""Raw run files kept verbatim, content-addressed by SHA-256 under ``Settings.data_dir``.

Layout: ``<data_dir>/raw/<sha[:2]>/<sha>``; uploads are first written to
``<data_dir>/incoming/`` (same file system) while hashing, then moved into place with an
atomic rename, so a reader never sees a half-written file.
"""

from __future__ import annotations

import hashlib
import os
import re
import tempfile
from pathlib import Path
from types import TracebackType

_SHA = re.compile(r"^[0-9a-f]{64}$")
CHUNK_BYTES = 1 << 20


class Incoming:
    """A temp file being written; hashes and counts as it goes.

    Use as a context manager: leaving it without :meth:`RawStore.commit` deletes the file.
    """

    def __init__(self, store: RawStore) -> None:
        store.incoming_dir.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(dir=store.incoming_dir, prefix="upload-")
        self.path = Path(name)
        self._fh = os.fdopen(fd, "wb")
        self._hash = hashlib.sha256()
        self.size = 0
        self.committed = False

    def write(self, data: bytes) -> None:
        self._hash.update(data)
        self._fh.write(data)
        self.size += len(data)

    def close(self) -> None:
        if not self._fh.closed:
            self._fh.close()

    @property
    def sha256(self) -> str:
        return self._hash.hexdigest()

    def discard(self) -> None:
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
