"""Progress callbacks of the analysis core: the
sequence a static run reports, and that reporting changes no number."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_array_equal

from gyroqual.analysis import noise
from gyroqual.analysis.conditions import Device
from gyroqual.analysis.procedures import STATIC_BIAS_SHARE, analyze_run
from gyroqual.runfiles.meta import conditions_adapter
from gyroqual.simulate.procedures import simulate


def test_static_run_reports_steps_then_one() -> None:
    sim = simulate("static", seed=5, warmup_s=10.0, data_length_s=600.0, sample_rate_hz=100.0)
    cond = conditions_adapter.validate_python(sim.meta["conditions"])
    dev = Device(output_unit="dps", scale_factor=None)
    seen: list[float] = []
    with_cb = analyze_run("static", sim.channels, conditions=cond, device=dev, progress=seen.append)
    plain = analyze_run("static", sim.channels, conditions=cond, device=dev)
    assert seen[-1] == 1.0
    assert np.all(np.diff(seen) >= 0), seen
    # the bias family first, then the blocks of Allan taus and the noise identification
    assert seen[0] == STATIC_BIAS_SHARE
    inner = [p for p in seen if 0.0 < p < 1.0]
    assert len(inner) >= noise.ALLAN_PROGRESS_BLOCKS, seen
    assert [(r.key, r.qualifier, r.value) for r in with_cb.results] == [
        (r.key, r.qualifier, r.value) for r in plain.results
    ]


def test_allan_in_blocks_equals_one_pass() -> None:
    rng = np.random.default_rng(3)
    y = rng.normal(0.0, 0.01, 50_000)
    seen: list[float] = []
    a = noise.overlapping_adev(y, 0.01, "decade", progress=seen.append)
    b = noise.overlapping_adev(y, 0.01, "decade")
    assert_array_equal(a.adev, b.adev)  # the same sums, block by block
    assert_array_equal(a.edf, b.edf)
    assert seen[-1] == 1.0 and len(seen) == noise.ALLAN_PROGRESS_BLOCKS + a.m.size + 1
    assert np.all(np.diff(seen) >= 0)


def test_short_kinds_report_only_the_end() -> None:
    sim = simulate("rate_sweep", seed=1)
    cond = conditions_adapter.validate_python(sim.meta["conditions"])
    dev = Device(output_unit=sim.meta["output_unit"], scale_factor=None)
    seen: list[float] = []
    analyze_run("rate_sweep", sim.channels, conditions=cond, device=dev, progress=seen.append)
    assert seen == [1.0]
