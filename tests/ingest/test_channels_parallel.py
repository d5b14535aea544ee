"""ParallelBlockWriter gives the same blocks as BlockWriter, encoded on worker threads."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np

from gyroqual.persistence.channels import BlockWriter, ParallelBlockWriter, decode_channel


def test_parallel_writer_matches_serial_writer() -> None:
    rng = np.random.default_rng(7)
    a = rng.standard_normal(2500)
    b = np.arange(2500, dtype=float) * 0.001
    serial = BlockWriter(("a", "b"), block_values=1000)
    want = []
    with ThreadPoolExecutor(2) as pool:
        parallel = ParallelBlockWriter(("a", "b"), pool, block_values=1000)
        futures = []
        for start in range(0, 2500, 333):  # chunks that do not line up with blocks
            chunk = {"a": a[start : start + 333], "b": b[start : start + 333]}
            want += list(serial.push(chunk))
            futures += parallel.push(chunk)
        want += list(serial.finish())
        futures += parallel.finish()
        got = [f.result() for f in futures]
    key = lambda x: (x.channel, x.index)  # noqa: E731
    assert sorted(got, key=key) == sorted(want, key=key)  # same bytes, counts, min and max
    for name, truth in (("a", a), ("b", b)):
        mine = sorted((x for x in got if x.channel == name), key=lambda x: x.index)
        assert [x.n_values for x in mine] == [1000, 1000, 500]
        back = decode_channel([(x.data, x.n_values, x.codec) for x in mine])
        assert back.tobytes() == truth.tobytes()
