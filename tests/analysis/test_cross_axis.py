"""Cross axis sensitivity (IEC 62047-20 5.2.5) with a known leak, computed by hand."""

from __future__ import annotations

import json

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gyroqual.analysis.conditions import Conditions, Device
from gyroqual.analysis.cross_axis import AXIS_X, AXIS_Y, AXIS_Z, analyze_cross_axis

# Exact arithmetic on a few numbers: floating-point rounding only.
RTOL = 1e-10

# The device: LSB output, a = 2 LSB/(deg/s), zero-rate output (bias) 10 LSB.
# A leak Kx = +2 % turns 100 deg/s about x into 2 deg/s on the detection axis:
#   out = 10 + 2 * 2 = 14 LSB; w_x = (14 - 10)/2 = 2 deg/s; Kx = 2/100 = 2 %.
# Ky = -1 %: out = 10 + 2 * (-1) = 8 LSB about y at 100 deg/s.
LSB = Device(output_unit="LSB")
WIGGLE = np.array([99.0, 99.0, 0.5, -0.5, 0.5, -0.5])  # 2 settling samples, then +/-0.5


def record(steps: list[tuple[float, float, float]]) -> dict[str, np.ndarray]:
    """Steps (axis, rate, out) of 6 samples at dt = 0.5 s; 1 s settling is dropped."""
    ax = np.repeat([s[0] for s in steps], 6)
    rate = np.repeat([s[1] for s in steps], 6)
    out = np.repeat([s[2] for s in steps], 6) + np.tile(WIGGLE, len(steps))
    return {"axis": ax, "rate_dps": rate, "out": out, "t_s": np.arange(ax.size) * 0.5}


SETTLE = Conditions(settle_time_s=1.0)


def test_known_leak_with_rest_step() -> None:
    # Each mounting has its rest step; both at 10 LSB here (a remount step: see below).
    rec = record(
        [(AXIS_X, 0.0, 10.0), (AXIS_X, 100.0, 14.0), (AXIS_Y, 0.0, 10.0), (AXIS_Y, 100.0, 8.0)]
    )
    res = analyze_cross_axis(**rec, conditions=SETTLE, device=LSB, scale_factor=2.0)
    r = {x.key: x for x in res.results}
    assert_allclose(r["cross_axis_kx"].value, 2.0, rtol=RTOL)
    assert_allclose(r["cross_axis_ky"].value, -1.0, rtol=RTOL)
    assert_allclose(r["cross_axis_max"].value, 2.0, rtol=RTOL)
    assert r["cross_axis_max"].inputs["axis"] == "x"
    assert (r["cross_axis_kx"].item, r["cross_axis_kx"].clause, r["cross_axis_kx"].unit) == (
        "4.4.9",
        "5.2",
        "%",
    )
    assert_allclose(r["cross_axis_kx"].inputs["bias"], 10.0, rtol=RTOL)
    # Uncertainty: each step mean of 4 samples +/-0.5 has s = sqrt(4 * 0.25 / 3) = sqrt(1/3),
    # standard error sem = sqrt(1/3)/2. One rate: u(K) = sqrt(sem^2 + u_bias^2) / (a w) with
    # u_bias = sem (one rest step) -> sqrt(2) * sem / 200 * 100 %.
    sem = np.sqrt(1 / 3) / 2
    assert_allclose(r["cross_axis_kx"].uncertainty, np.sqrt(2) * sem / 2, rtol=1e-9)
    s = res.series["cross_axis"]
    assert_allclose(s.columns["rate_equiv_dps"], [0.0, 2.0, 0.0, -1.0], atol=1e-12)
    json.dumps(s.to_json())
    for x in res.results:
        json.dumps(dict(x.inputs))


def test_each_mounting_uses_its_own_zero_rate_output() -> None:
    # 5.2.5: the DUT is switched off and remounted between the x and y measurements, and its
    # zero-rate output steps from 10 LSB (x mounting) to 13 LSB (y mounting), a bias
    # repeatability step (5.3.3.4). Leaks as above: about x at 100 deg/s 10 + 4 = 14 LSB,
    # about y 13 - 2 = 11 LSB. With each mounting's own rest: Kx = (14 - 10)/2/100 = 2 %,
    # Ky = (11 - 13)/2/100 = -1 %. One bias averaged over both rests (11.5 LSB) would give
    # Kx = 1.25 % and Ky = -0.25 %.
    rec = record(
        [(AXIS_X, 0.0, 10.0), (AXIS_X, 100.0, 14.0), (AXIS_Y, 0.0, 13.0), (AXIS_Y, 100.0, 11.0)]
    )
    res = analyze_cross_axis(**rec, conditions=SETTLE, device=LSB, scale_factor=2.0)
    r = {x.key: x for x in res.results}
    assert_allclose(r["cross_axis_kx"].value, 2.0, rtol=RTOL)
    assert_allclose(r["cross_axis_ky"].value, -1.0, rtol=RTOL)
    assert_allclose(r["cross_axis_kx"].inputs["bias"], 10.0, rtol=RTOL)
    assert_allclose(r["cross_axis_ky"].inputs["bias"], 13.0, rtol=RTOL)
    assert "y mounting's own 1 zero-rate step" in r["cross_axis_ky"].inputs["bias_source"]
    assert_allclose(r["cross_axis_max"].inputs["bias"], 10.0, rtol=RTOL)
    assert_allclose(
        res.series["cross_axis"].columns["rate_equiv_dps"], [0.0, 2.0, 0.0, -1.0], atol=1e-12
    )


def test_an_axis_without_its_own_rest_step() -> None:
    # Rest only on the x mounting. About y one rate (+100 deg/s): its bias does not cancel
    # and the x mounting's zero-rate output is not the y mounting's: inconclusive. With
    # +100 and -100 about y (11 and 15 LSB, leak -1 % around 13 LSB) the bias cancels:
    # Ky = (100 (11 - b) - 100 (15 - b)) / (2 * 2e4) * 100 = -400/40000 * 100 = -1 %.
    one = record([(AXIS_X, 0.0, 10.0), (AXIS_X, 100.0, 14.0), (AXIS_Y, 100.0, 11.0)])
    r = {
        x.key: x
        for x in analyze_cross_axis(**one, conditions=SETTLE, device=LSB, scale_factor=2.0).results
    }
    assert r["cross_axis_kx"].status == "ok"
    ky = r["cross_axis_ky"]
    assert ky.status == "inconclusive" and ky.value is None
    assert "no zero-rate step about the y axis" in (ky.reason or "")
    assert r["cross_axis_max"].status == "inconclusive"
    pair = record(
        [(AXIS_X, 0.0, 10.0), (AXIS_X, 100.0, 14.0), (AXIS_Y, 100.0, 11.0), (AXIS_Y, -100.0, 15.0)]
    )
    r = {
        x.key: x
        for x in analyze_cross_axis(**pair, conditions=SETTLE, device=LSB, scale_factor=2.0).results
    }
    assert_allclose(r["cross_axis_ky"].value, -1.0, rtol=RTOL)
    assert "cancels" in r["cross_axis_ky"].inputs["bias_source"]


def test_plus_minus_pair_cancels_a_bias_error() -> None:
    # No rest step; bias argument 11 LSB is 1 LSB off. About x: +100 -> 14, -100 -> 6 LSB.
    # K = (100 * (14 - 11) + (-100) * (6 - 11)) / (2 * (100^2 + 100^2)) * 100
    #   = (300 + 500) / 40000 * 100 = 2 %: the bias error cancels.
    rec = record([(AXIS_X, 100.0, 14.0), (AXIS_X, -100.0, 6.0), (AXIS_Y, 100.0, 9.0)])
    res = analyze_cross_axis(**rec, conditions=SETTLE, device=LSB, scale_factor=2.0, bias=11.0)
    r = {x.key: x for x in res.results}
    assert_allclose(r["cross_axis_kx"].value, 2.0, rtol=RTOL)
    # About y, one rate: (9 - 11) / 2 / 100 * 100 = -1 % (the bias error shows here).
    assert_allclose(r["cross_axis_ky"].value, -1.0, rtol=RTOL)
    assert "argument" in r["cross_axis_kx"].inputs["bias_source"]


def test_points_file_and_dps_output() -> None:
    # One row per step, output in deg/s (a = 1): rest 0.5 deg/s; about x 200 deg/s gives
    # 0.5 + 3 -> Kx = 3/200 = 1.5 %; about y 200 deg/s gives 0.5 - 1 -> Ky = -0.5 %.
    # z rows are ignored. No step scatter: no uncertainty.
    res = analyze_cross_axis(
        rate_dps=[0.0, 200.0, 0.0, 200.0, 50.0],
        out=[0.5, 3.5, 0.5, -0.5, 49.0],
        axis=[AXIS_X, AXIS_X, AXIS_Y, AXIS_Y, AXIS_Z],
        conditions=Conditions(),
        device=Device(),
    )
    r = {x.key: x for x in res.results}
    assert_allclose([r["cross_axis_kx"].value, r["cross_axis_ky"].value], [1.5, -0.5], rtol=RTOL)
    assert r["cross_axis_kx"].uncertainty is None
    assert r["cross_axis_kx"].inputs["scale_factor_source"].startswith("unity")


def test_one_axis_only_is_inconclusive_for_the_other() -> None:
    res = analyze_cross_axis(
        rate_dps=[0.0, 100.0],
        out=[10.0, 14.0],
        axis=[AXIS_X, AXIS_X],
        conditions=Conditions(),
        device=LSB,
        scale_factor=2.0,
    )
    r = {x.key: x for x in res.results}
    assert r["cross_axis_kx"].status == "ok"
    assert r["cross_axis_ky"].status == "inconclusive" and "y axis" in r["cross_axis_ky"].reason
    assert r["cross_axis_max"].status == "inconclusive"


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({}, "scale_factor is required"),
        ({"scale_factor": 2.0, "out": [14.0, 8.0]}, "bias is required"),
        ({"scale_factor": 2.0, "axis": [0.0, 3.0]}, "axis codes must be 0"),
        ({"scale_factor": 2.0, "axis": [0.0]}, "axis has 1 samples"),
        ({"scale_factor": 2.0, "out": [np.nan, 1.0]}, "out must be finite; sample 0"),
        ({"scale_factor": 0.0}, "scale_factor must be finite and non-zero"),
    ],
)
def test_bad_input(kwargs, match) -> None:
    args = {"rate_dps": [100.0, 100.0], "out": [14.0, 8.0], "axis": [0.0, 1.0], **kwargs}
    if "bias is" not in match:
        args["rate_dps"] = [0.0, 100.0]
    with pytest.raises(ValueError, match=match):
        analyze_cross_axis(**args, conditions=Conditions(), device=LSB)
