"""The min/max envelope used by GET /runs/{id}/data, on arrays with known extremes."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from gyroqual.domain.runs.data import envelope_indices


def test_short_input_is_returned_whole() -> None:
    assert envelope_indices(np.arange(5.0), 10).tolist() == [0, 1, 2, 3, 4]


def test_each_bucket_gives_its_min_and_max_in_time_order() -> None:
    # 10 samples, max_points 4 -> 2 buckets of 5: [0..4], [5..9]
    y = np.array([3.0, 9.0, 1.0, 4.0, 5.0, 2.0, 8.0, 7.0, 0.0, 6.0])
    idx = envelope_indices(y, 4)
    # bucket 1: max 9 at 1, min 1 at 2; bucket 2: max 8 at 6, min 0 at 8
    assert idx.tolist() == [1, 2, 6, 8]


def test_short_last_bucket_keeps_its_extremes() -> None:
    # 11 samples, 2 buckets of 6 -> [0..5] and the short [6..10]
    y = np.zeros(11)
    y[10] = -5.0  # the very last sample is the global minimum
    y[7] = 4.0
    idx = envelope_indices(y, 4)
    assert len(idx) == 4 and idx[-1] == 10 and 7 in idx.tolist()
    assert y[idx].min() == -5.0 and y[idx].max() == 4.0


def test_data_route_over_many_blocks_matches_the_in_memory_envelope(
    bench: Any, upload: Any, client: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    import gyroqual.domain.runs.service as service

    monkeypatch.setattr(service, "_BLOCK_VALUES", 700)  # 10 000 samples -> 15 blocks
    n = 10_000
    rng = np.random.default_rng(5)
    t = np.arange(n) * 0.5
    out = rng.standard_normal(n)
    out[6999] = 40.0  # last sample of a block
    out[7000] = -40.0  # first sample of the next
    text = "t,out\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, out, strict=True))
    run = upload(text.encode(), {"dut": bench.dut.serial_number, "kind": "static"}).json()
    for params, (i0, i1) in (
        ({"max_points": 300}, (0, n)),
        ({"max_points": 300, "t0": 1000.2, "t1": 4321.0}, (2001, 8643)),
    ):
        got = client.get(
            f"/api/v1/runs/{run['id']}/data", params={"channels": "out", **params}
        ).json()
        assert (got["i0"], got["i1"], got["decimated"]) == (i0, i1, True)
        want = envelope_indices(out[i0:i1], 300) + i0
        assert got["series"]["out"]["y"] == out[want].tolist()
        assert got["series"]["out"]["x"] == t[want].tolist()
    assert 40.0 in got["series"]["out"]["y"] and -40.0 in got["series"]["out"]["y"]
