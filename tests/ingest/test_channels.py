"""Column-block codec and raw store: exact round trips on real arrays and files."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest

from gyroqual.persistence.channels import (
    BlockWriter,
    decode_block,
    decode_channel,
    encode_block,
    encode_channel,
)
from gyroqual.persistence.rawstore import RawStore


def bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def test_block_round_trip_is_bit_exact() -> None:
    rng = np.random.default_rng(7)
    values = np.concatenate(
        [
            rng.standard_normal(5000) * 1e-3 + 2.5,  # noisy output around a bias
            np.arange(3000) / 1000.0,  # a time base
            np.array([0.0, -0.0, 5e-324, -1.7976931348623157e308, np.pi]),  # edge values
        ]
    )
    back = decode_block(encode_block(values), len(values))
    np.testing.assert_array_equal(bits(back), bits(values))  # also keeps -0.0 and subnormals


def test_smooth_channel_compresses() -> None:
    t = np.arange(1 << 16) / 1000.0
    data = encode_block(t)
    assert len(data) * 10 < t.nbytes  # a time base is highly regular: > 10x smaller


def test_block_writer_cuts_streamed_chunks_into_blocks() -> None:
    rng = np.random.default_rng(3)
    a = rng.standard_normal(2500)
    b = np.arange(2500, dtype=float)
    writer = BlockWriter(("a", "b"), block_values=1000)
    blocks = []
    for start in range(0, 2500, 333):  # chunks that do not line up with blocks
        blocks += list(writer.push({"a": a[start : start + 333], "b": b[start : start + 333]}))
    blocks += list(writer.finish())
    for name, truth in (("a", a), ("b", b)):
        mine = sorted((x for x in blocks if x.channel == name), key=lambda x: x.index)
        assert [x.n_values for x in mine] == [1000, 1000, 500]
        assert [x.vmax for x in mine] == [truth[i : i + 1000].max() for i in (0, 1000, 2000)]
        back = decode_channel([(x.data, x.n_values, x.codec) for x in mine])
        np.testing.assert_array_equal(bits(back), bits(truth))
    assert writer.raw_bytes == 2 * 2500 * 8


def test_encode_channel_and_bad_blocks() -> None:
    v = np.linspace(-1, 1, 10)
    (block,) = encode_channel("out", v)
    with pytest.raises(ValueError, match="expected 11"):
        decode_block(block.data, 11)
    with pytest.raises(ValueError, match="unknown channel codec"):
        decode_block(block.data, 10, codec="lz4")
    with pytest.raises(ValueError, match="magic"):
        decode_block(b"xxxx" + block.data[4:], 10)


def test_rawstore_put_get_atomic(tmp_path: Path) -> None:
    store = RawStore(tmp_path / "data")
    payload = b"t,out\n0,1\n" * 1000
    with store.incoming() as inc:
        inc.write(payload[:100])
        inc.write(payload[100:])
        assert inc.path.parent == store.incoming_dir
        path = store.commit(inc)
    sha = hashlib.sha256(payload).hexdigest()
    assert inc.sha256 == sha and inc.size == len(payload)
    assert store.exists(sha) and store.get(sha) == path and path.read_bytes() == payload
    assert list(store.incoming_dir.iterdir()) == []
    # the same bytes again: the stored file is kept, the temp file removed
    src = tmp_path / "again.csv"
    src.write_bytes(payload)
    assert store.put_file(src) == (sha, path)
    assert list(store.incoming_dir.iterdir()) == []


def test_rawstore_discards_uncommitted(tmp_path: Path) -> None:
    store = RawStore(tmp_path / "data")
    with pytest.raises(RuntimeError), store.incoming() as inc:
        inc.write(b"half")
        raise RuntimeError("client went away")
    assert list(store.incoming_dir.iterdir()) == []
    with pytest.raises(FileNotFoundError):
        store.get("0" * 64)
    with pytest.raises(ValueError, match="64 lowercase hex"):
        store.path("../etc/passwd")
