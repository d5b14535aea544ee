"""The shuffle8-lz4 block codec (written now) and shuffle8-zlib1 (still read)."""

from __future__ import annotations

import numpy as np
import pytest

from gyroqual.persistence.channels import CODEC, CODEC_ZLIB, decode_block, encode_block


def _channels() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(11)
    n = 200_000
    return {
        "t": np.round(np.arange(n) / 1000, 3),
        "out": 0.02 + 0.05 * rng.standard_normal(n),
        "temp": np.round(25 + 0.5 * np.sin(np.arange(n) / 1e5), 4),
        "special": np.resize(np.array([0.0, -0.0, 5e-324, 1.7976931348623157e308, -1e-300]), n),
    }


@pytest.mark.parametrize("codec", [CODEC, CODEC_ZLIB])
def test_round_trip_bit_exact(codec: str) -> None:
    for name, values in _channels().items():
        back = decode_block(encode_block(values, codec), len(values), codec)
        assert back.tobytes() == values.tobytes(), name


def test_lz4_compresses_a_time_base_and_keeps_noise_near_raw() -> None:
    ch = _channels()
    assert CODEC == "shuffle8-lz4"
    assert len(encode_block(ch["t"])) * 10 < ch["t"].nbytes
    # white noise: 6 of 8 byte planes are incompressible and stored raw
    assert len(encode_block(ch["out"])) <= ch["out"].nbytes + 4 + 8 * 5


def test_lz4_block_with_wrong_length_or_codec_is_rejected() -> None:
    values = _channels()["t"]
    data = encode_block(values)
    with pytest.raises(ValueError, match="expected"):
        decode_block(data, len(values) + 1)
    with pytest.raises(ValueError, match="bad magic"):
        decode_block(data, len(values), CODEC_ZLIB)
    with pytest.raises(ValueError, match="unknown channel codec"):
        encode_block(values, "lz4")
