"""Multi-run characteristics from several simulated runs of one DUT (IEC 62047-20 5.1.3.3 to
5.1.3.5, 5.3.3.8): scale factor over temperature and its coefficient, the ratiometric error
for scale factor, and the linear g sensitivity from the parallel and orthogonal tilt runs.

Hand truth from the model (``gyroqual.simulate.model``): the output is
``Z r_b(V) + a r_a(V) (k_T k_dir (x + c3 x^3) + bias...)`` with ``k_T = 1 + tc (T - TBASE)``
multiplying every rate term, so the sweep slope at T is exactly ``aBASE k_T`` and
(aT - aBASE) / aBASE = tc (T - TBASE) (4); the coefficient (6) is tc in %/degC. A
ratiometric part's raw slope at V is ``aBASE (V / VBASE)(1 + e_a (V - VBASE))``, so (7) gives
(V / VBASE) e_a (V - VBASE).
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np

from gyroqual.analysis.bias import combine_g_sensitivity
from gyroqual.analysis.procedures import analyze_run
from gyroqual.analysis.scale_factor import scale_factor_over_temperature, scale_factor_ratiometric
from gyroqual.runfiles.meta import RunMeta
from gyroqual.simulate.model import GyroParams
from gyroqual.simulate.procedures import simulate

_spec = importlib.util.spec_from_file_location(
    "simulate_tolerances_multi", Path(__file__).with_name("tolerances.py")
)
assert _spec is not None and _spec.loader is not None
tolerances = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tolerances)

P = GyroParams()
RATES = np.array([-300, -210, -120, -60, -15, 0, 15, 60, 120, 210, 300], dtype=float)


def _slope_sigma_rel() -> float:
    """One sigma of a sweep's relative slope error, bounded coherently (tolerances.py)."""
    s_m = tolerances.diff_sigma(P, 8.0)  # deg/s, 8 s steady part of each step
    return s_m * float(np.sum(np.abs(RATES - RATES.mean())) / np.sum((RATES - RATES.mean()) ** 2))


def _sweep_slope(seed: int, *, drop_vdd: bool = False, **options: float) -> float:
    run = simulate("rate_sweep", seed=seed, **options)
    meta = RunMeta.model_validate(run.meta)
    channels = {k: v for k, v in run.channels.items() if not (drop_vdd and k == "vdd")}
    res = analyze_run(
        "rate_sweep", channels, conditions=meta.conditions, device=meta.to_device()
    ).result("scale_factor")
    assert res.value is not None
    return res.value


def test_scale_factor_over_temperature() -> None:
    temps = [-35.0, -5.0, 25.0, 55.0, 85.0]  # m = 4, as the standard prefers
    slopes = [_sweep_slope(40 + i, temp_degc=t) for i, t in enumerate(temps)]
    a_base = slopes[2]
    results = {
        r.key: r
        for r in scale_factor_over_temperature(
            temperatures_degc=temps, scale_factors=slopes, a_base=a_base, t_base_degc=25.0
        )
    }
    tc = P.sf_tempco_per_degc
    var = [tc * (t - 25.0) * 100 for t in temps if t != 25.0]
    # two slopes, each within 4 sigma (relative), in %
    tol = 4 * math.sqrt(2) * _slope_sigma_rel() * 100
    assert abs(results["scale_factor_temp_variation_min"].value - min(var)) <= tol
    assert abs(results["scale_factor_temp_variation_max"].value - max(var)) <= tol
    # LS slope over T: one point off by tol moves it by at most tol * sum|T - Tbar| / Sxx
    t = np.array(temps)
    gain = float(np.sum(np.abs(t - t.mean())) / np.sum((t - t.mean()) ** 2))
    assert abs(results["scale_factor_temp_coefficient"].value - tc * 100) <= tol * gain


def test_scale_factor_ratiometric_error() -> None:
    volts = [4.5, 5.0, 5.5]  # p = 2
    raw = [_sweep_slope(50 + i, drop_vdd=True, supply_v=v) for i, v in enumerate(volts)]
    (res,) = scale_factor_ratiometric(
        voltages_v=volts, scale_factors=raw, a_base=raw[1], v_base_v=5.0
    )
    e = [v / 5.0 * P.sf_supply_error_per_v * (v - 5.0) * 100 for v in volts]
    expected = max(abs(x) for x in e)  # 5.5 V: 1.1 * 0.002 * 0.5 = 0.11 %
    assert expected == abs(e[2])
    tol = 4 * math.sqrt(2) * _slope_sigma_rel() * 100
    assert res.key == "scale_factor_ratiometric_error"
    assert abs(res.value - expected) <= tol


def test_g_sensitivity_from_both_tilt_runs() -> None:
    """g_sensitivity = the larger of |Out,gp| and |Out,gv| (5.3.3.8): here the parallel one."""
    found = {}
    for orientation, seed in (("parallel", 60), ("orthogonal", 61)):
        run = simulate("tilt", seed=seed, orientation=orientation)
        meta = RunMeta.model_validate(run.meta)
        analysis = analyze_run(
            "tilt", run.channels, conditions=meta.conditions, device=meta.to_device()
        )
        found[orientation] = (analysis.result(f"g_sensitivity_{orientation}"), run)
    combined = combine_g_sensitivity(
        parallel=found["parallel"][0], orthogonal=found["orthogonal"][0]
    )
    run = found["parallel"][1]
    truth = max(abs(P.g_sensitivity_parallel_dps_per_g), abs(P.g_sensitivity_orthogonal_dps_per_g))
    tol, why = tolerances.tolerance(
        "g_sensitivity_parallel",
        None,
        truth,
        {},
        P,
        run.meta["conditions"],
        run.info,
    )
    assert combined.status == "ok" and combined.inputs["used"] == "parallel"
    assert abs(combined.value - truth) <= tol, why
