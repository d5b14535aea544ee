"""Compressed transfers: gzip for the answers a browser waits for (JSON, the bundle's text).

Answers of at least :data:`MINIMUM_SIZE_BYTES` are gzipped when the client accepts gzip
(Starlette's ``GZipMiddleware``; it adds ``Vary: Accept-Encoding`` and leaves partial (206)
answers alone). Downloads that are already compressed or are raw data meant to be saved
byte for byte (PDF, zip, gzip, parquet, opaque bytes) are sent as they are: compressing
them again costs CPU and saves nothing. An answer that already says ``Content-Encoding``
(the precompressed ``.gz`` files of the bundle, ``api.app.mount_frontend``) passes through.
"""

from __future__ import annotations

from fastapi import FastAPI
from starlette.middleware.gzip import DEFAULT_EXCLUDED_CONTENT_TYPES, GZipMiddleware

# Below this an answer fits one packet either way: gzip's header and CPU buy nothing.
MINIMUM_SIZE_BYTES = 1024
# zlib's default level: within a few % of level 9 on JSON at a fraction of the CPU.
COMPRESS_LEVEL = 6
ALREADY_COMPRESSED = (
    *DEFAULT_EXCLUDED_CONTENT_TYPES,
    "application/pdf",
    "application/vnd.apache.parquet",
    "application/octet-stream",
)


def install_compression(app: FastAPI) -> None:
    """Gzip the compressible answers of every route (see the module docstring)."""
    app.add_middleware(
        GZipMiddleware,
        minimum_size=MINIMUM_SIZE_BYTES,
        compresslevel=COMPRESS_LEVEL,
        exclude_content_types=ALREADY_COMPRESSED,
    )
