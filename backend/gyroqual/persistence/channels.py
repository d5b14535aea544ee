"""Column-block codec: parsed channels stored as compressed blocks of float64 values.

A channel of a run is cut into blocks of :data:`BLOCK_VALUES` values (2**18, 2 MiB raw: an
upload holds a few blocks per channel while it streams, and a block that fits the CPU caches
shuffles and compresses faster; blocks of 2**20 written before still read).
Each block is byte-shuffled (byte 0 of every value, then byte 1, ...: the sign/exponent and
high mantissa bytes of neighbouring samples are alike, so they compress far better side by
side) and each of the 8 byte planes is stored raw (low mantissa bytes of noisy samples are
incompressible) or compressed, chosen from a 64 KiB sample of the plane. Decoding gives back
exactly the same float64 bits.

Codecs (the ``codec`` column of ``run_channels`` names the one a block was written with):

- ``shuffle8-lz4`` (written now): planes raw or LZ4 frame (pyarrow's codec). About 12x
  faster to encode than zlib-1 on gyro records for some 10 % more bytes; ingestion speed is
  what limits an upload.
- ``shuffle8-zlib1`` (still read): planes raw, zlib level 1, or zlib-1 with the run-length
  strategy.

Block layout: 4 magic bytes, 8 plane headers, the 8 plane payloads. Plane header (little
endian): ``GQB2`` (lz4) method u8, payload length u32, plane length u32 (the number of
values, checked on decoding); ``GQB1`` (zlib) method u8, payload length u32.
"""

from __future__ import annotations

import struct
import zlib
from collections.abc import Iterator, Mapping
from concurrent.futures import Executor, Future
from dataclasses import dataclass

import numpy as np
import pyarrow as pa

BLOCK_VALUES = 1 << 18
#: A last block of at most this many values is encoded in the caller's thread.
_INLINE_VALUES = 1 << 15
CODEC = "shuffle8-lz4"
CODEC_ZLIB = "shuffle8-zlib1"
_LEVEL = 1
_SAMPLE = 1 << 16
_MAGIC = {CODEC: b"GQB2", CODEC_ZLIB: b"GQB1"}
_PLANE = struct.Struct("<BI")  # GQB1: method, payload length
_PLANE2 = struct.Struct("<BII")  # GQB2: method, payload length, plane length
_RAW, _ZLIB, _RLE, _LZ4 = 0, 1, 2, 3
_LZ4_CODEC = pa.Codec("lz4")
#: glibc's heap rather than pyarrow's mimalloc pool, which keeps freed pages resident
#: (server peak memory < 3x the arrays; the planes' buffers are freed at once).
_ARROW_POOL = pa.system_memory_pool()


def _deflate(data: bytes, strategy: int) -> bytes:
    c = zlib.compressobj(_LEVEL, zlib.DEFLATED, 15, 8, strategy)
    return c.compress(data) + c.flush()


def _plane_method(plane: bytes) -> int:
    """Pick raw / zlib / zlib-RLE for one byte plane from a 64 KiB sample of it."""
    sample = plane[:_SAMPLE]
    if not sample:
        return _RAW
    ratio = len(zlib.compress(sample, _LEVEL)) / len(sample)
    if ratio > 0.95:  # noise bytes: zlib would spend time and gain nothing
        return _RAW
    if ratio < 0.3:  # structured (exponent, a time base): LZ matches pay
        return _ZLIB
    return _RLE  # entropy-coded with run lengths only: about 3x faster than full LZ


def _lz4_plane(plane: bytes) -> tuple[int, bytes]:
    """Raw or LZ4 for one plane: LZ4 unless a 64 KiB sample of it gains under 5 %."""
    sample = plane[:_SAMPLE]
    if not sample:
        return _RAW, plane
    if len(_LZ4_CODEC.compress(sample, asbytes=True, memory_pool=_ARROW_POOL)) > 0.95 * len(sample):
        return _RAW, plane
    packed = _LZ4_CODEC.compress(plane, asbytes=True, memory_pool=_ARROW_POOL)
    return (_LZ4, packed) if len(packed) < len(plane) else (_RAW, plane)


def encode_block(values: np.ndarray, codec: str = CODEC) -> bytes:
    """Byte-shuffle a 1-D float64 array and compress each byte plane (little-endian)."""
    if codec not in _MAGIC:
        raise ValueError(f"unknown channel codec {codec!r}")
    arr = np.ascontiguousarray(values, dtype="<f8")
    if arr.ndim != 1:
        raise ValueError(f"values must be 1-D, got shape {arr.shape}")
    planes = arr.view(np.uint8).reshape(-1, 8).T.copy()
    header = [_MAGIC[codec]]
    payload = []
    for plane in planes:
        raw = plane.tobytes()
        if codec == CODEC:
            method, packed = _lz4_plane(raw)
            header.append(_PLANE2.pack(method, len(packed), len(raw)))
            payload.append(packed)
            continue
        else:
            method = _plane_method(raw)
            if method == _ZLIB:
                raw = _deflate(raw, zlib.Z_DEFAULT_STRATEGY)
            elif method == _RLE:
                raw = _deflate(raw, zlib.Z_RLE)
        header.append(_PLANE.pack(method, len(raw)))
        payload.append(raw)
    return b"".join(header + payload)


def decode_block(data: bytes, n_values: int, codec: str = CODEC) -> np.ndarray:
    """The float64 values of one block written by :func:`encode_block`."""
    if codec not in _MAGIC:
        raise ValueError(f"unknown channel codec {codec!r}")
    magic = _MAGIC[codec]
    if data[: len(magic)] != magic:
        raise ValueError("not a channel block (bad magic bytes)")
    out = np.empty((8, n_values), dtype=np.uint8)
    plane = _PLANE2 if codec == CODEC else _PLANE
    pos = len(magic) + 8 * plane.size
    for i in range(8):
        fields = plane.unpack_from(data, len(magic) + i * plane.size)
        method, length = fields[0], fields[1]
        if codec == CODEC and fields[2] != n_values:
            raise ValueError(f"byte plane {i} holds {fields[2]} bytes, expected {n_values}")
        chunk = data[pos : pos + length]
        pos += length
        if method == _RAW:
            raw = chunk
        elif method == _LZ4:
            try:
                raw = _LZ4_CODEC.decompress(
                    chunk, decompressed_size=n_values, asbytes=True, memory_pool=_ARROW_POOL
                )
            except (pa.ArrowException, OSError, ValueError):
                raise ValueError(
                    f"byte plane {i} does not decompress to the {n_values} bytes expected"
                ) from None
        else:
            raw = zlib.decompress(chunk)
        if len(raw) != n_values:
            raise ValueError(f"byte plane {i} holds {len(raw)} bytes, expected {n_values}")
        out[i] = np.frombuffer(raw, dtype=np.uint8)
    return out.T.copy().view("<f8").reshape(n_values).astype(np.float64, copy=False)


@dataclass(frozen=True)
class EncodedBlock:
    """One stored block: ``index`` counts blocks of a channel from 0."""

    channel: str
    index: int
    n_values: int
    vmin: float
    vmax: float
    data: bytes
    codec: str = CODEC


class BlockWriter:
    """Cuts streamed channel chunks into full blocks and encodes each as soon as it is full.

    Memory held: at most one block (2 MiB) per channel besides the caller's chunk.
    """

    def __init__(self, channels: tuple[str, ...], block_values: int = BLOCK_VALUES) -> None:
        if block_values <= 0:
            raise ValueError("block_values must be > 0")
        self.block_values = block_values
        self._buf = {c: np.empty(block_values, dtype=np.float64) for c in channels}
        self._fill = dict.fromkeys(channels, 0)
        self._index = dict.fromkeys(channels, 0)
        self.raw_bytes = 0
        self.stored_bytes = 0

    def push(self, chunk: Mapping[str, np.ndarray]) -> Iterator[EncodedBlock]:
        """Add a chunk (same length for every channel); yields the blocks it completed."""
        for name, values in chunk.items():
            buf = self._buf[name]
            pos = 0
            while pos < len(values):
                fill = self._fill[name]
                take = min(self.block_values - fill, len(values) - pos)
                buf[fill : fill + take] = values[pos : pos + take]
                self._fill[name] = fill + take
                pos += take
                if self._fill[name] == self.block_values:
                    yield self._emit(name)

    def finish(self) -> Iterator[EncodedBlock]:
        """The last, partly filled blocks."""
        for name, fill in self._fill.items():
            if fill:
                yield self._emit(name)

    def _emit(self, name: str) -> EncodedBlock:
        n = self._fill[name]
        values = self._buf[name][:n]
        data = encode_block(values)
        block = EncodedBlock(
            channel=name,
            index=self._index[name],
            n_values=n,
            vmin=float(values.min()),
            vmax=float(values.max()),
            data=data,
        )
        self._index[name] += 1
        self._fill[name] = 0
        self.raw_bytes += 8 * n
        self.stored_bytes += len(data)
        return block


def _encode(name: str, index: int, values: np.ndarray) -> EncodedBlock:
    return EncodedBlock(
        channel=name,
        index=index,
        n_values=len(values),
        vmin=float(values.min()),
        vmax=float(values.max()),
        data=encode_block(values),
    )


class ParallelBlockWriter:
    """Like :class:`BlockWriter`, but each full block is encoded on ``executor``.

    zlib and the byte shuffle release the GIL, so blocks compress on other cores while the
    caller parses the next chunk. Chunks are copied into a per-channel block buffer at once
    (the caller's chunk can be freed); a full buffer is handed to the encoder and a new one
    started. :meth:`push` and :meth:`finish` return futures in block order per channel; the
    caller bounds memory by waiting for the oldest ones.
    """

    def __init__(
        self, channels: tuple[str, ...], executor: Executor, block_values: int = BLOCK_VALUES
    ) -> None:
        if block_values <= 0:
            raise ValueError("block_values must be > 0")
        self.block_values = block_values
        self._executor = executor
        self._buf: dict[str, np.ndarray | None] = dict.fromkeys(channels)
        self._fill = dict.fromkeys(channels, 0)
        self._index = dict.fromkeys(channels, 0)

    def push(self, chunk: Mapping[str, np.ndarray]) -> list[Future[EncodedBlock]]:
        """Add a chunk; returns the futures of the blocks it completed."""
        out: list[Future[EncodedBlock]] = []
        for name, values in chunk.items():
            pos = 0
            while pos < len(values):
                buf = self._buf[name]
                if buf is None:
                    buf = self._buf[name] = np.empty(self.block_values, dtype=np.float64)
                fill = self._fill[name]
                take = min(self.block_values - fill, len(values) - pos)
                buf[fill : fill + take] = values[pos : pos + take]
                self._fill[name] = fill + take
                pos += take
                if self._fill[name] == self.block_values:
                    out.append(self._emit(name))
        return out

    def finish(self) -> list[Future[EncodedBlock]]:
        """The futures of the last, partly filled blocks; a small one is encoded here at once
        (a short run's blocks would cost more in hand-offs to the executor than to encode)."""
        return [
            self._emit(name, inline=fill <= _INLINE_VALUES)
            for name, fill in self._fill.items()
            if fill
        ]

    def _emit(self, name: str, inline: bool = False) -> Future[EncodedBlock]:
        buf = self._buf[name]
        assert buf is not None
        values = buf[: self._fill[name]]
        self._buf[name] = None
        self._fill[name] = 0
        index = self._index[name]
        self._index[name] += 1
        if not inline:
            return self._executor.submit(_encode, name, index, values)
        done: Future[EncodedBlock] = Future()
        done.set_result(_encode(name, index, values))
        return done


def encode_channel(
    name: str, values: np.ndarray, block_values: int = BLOCK_VALUES
) -> list[EncodedBlock]:
    """Every block of one whole channel."""
    writer = BlockWriter((name,), block_values)
    blocks = list(writer.push({name: values}))
    blocks.extend(writer.finish())
    return blocks


def decode_channel(blocks: list[tuple[bytes, int, str]]) -> np.ndarray:
    """Concatenate decoded blocks given in order as (data, n_values, codec)."""
    if not blocks:
        return np.empty(0, dtype=np.float64)
    out = np.empty(sum(n for _, n, _ in blocks), dtype=np.float64)
    pos = 0
    for data, n, codec in blocks:
        out[pos : pos + n] = decode_block(data, n, codec)
        pos += n
    return out
