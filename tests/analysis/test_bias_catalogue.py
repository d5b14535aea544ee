"""Bias family against the IEC item catalogue (guide section 2): every result key the family
returns has the item code, clause and unit of its Table 4 row, and every Table 4 result key
of clause 5.3 is produced by some bias entry point."""

from __future__ import annotations

import json

import numpy as np

from gyroqual.analysis.bias import (
    analyze_power_cycles,
    analyze_power_on,
    analyze_static_bias,
    analyze_supply_steps,
    analyze_thermal,
    analyze_tilt,
    combine_g_sensitivity,
)
from gyroqual.analysis.conditions import Conditions, Device
from gyroqual.analysis.results import Result
from gyroqual.domain.catalogue.items import items

#: Table 4 units as the catalogue writes them -> the result unit(s) the family uses.
CATALOGUE_UNITS = {
    "V or LSB": {"V", "LSB", "deg/s"},  # deg/s for a deg/s-output part
    "deg/s": {"deg/s"},
    "deg/s (and (deg/s)/degC)": {"deg/s", "(deg/s)/degC"},
    "V": {"V"},
    "(deg/s)/g": {"(deg/s)/g"},
    "s": {"s"},
}


def all_bias_results() -> list[Result]:
    """One small noise-free run of each kind (shapes of the hand cases in the other files)."""
    t = np.arange(200.0)
    out: list[Result] = []
    dev_v = Device(output_unit="V", scale_factor=0.01, nominal_bias=2.5)
    static = 2.5 + 0.01 * np.full(200, 0.2)
    out += analyze_static_bias(t_s=t, out=static, conditions=Conditions(), device=dev_v).results
    power = np.tile(np.r_[np.ones(40), np.zeros(10)], 4)
    cyc = np.where(power > 0, 2.5 + 0.01 * np.repeat([0.1, 0.2, 0.15, 0.12], 50), 0.0)
    out += analyze_power_cycles(
        t_s=t, out=cyc, power=power, conditions=Conditions(warmup_time_s=5.0), device=dev_v
    ).results
    on = 2.5 + 0.01 * (0.1 + 5 * np.exp(-t / 2.0))
    out += analyze_power_on(
        t_s=t,
        out=on,
        conditions=Conditions(reference_time_s=5.0, reference_output_band_dps=0.5),
        device=dev_v,
    ).results
    temp = np.repeat([25.0, 35.0, 25.0, 15.0, 25.0], 40)
    out += analyze_thermal(
        t_s=t,
        out=2.5 + 0.01 * (0.001 * temp),
        temp_degc=temp,
        conditions=Conditions(t_base_degc=25.0, temp_step_degc=10.0),
        device=dev_v,
    ).results
    vdd = np.repeat([4.5, 5.0, 5.5, 5.0], 50)
    out += analyze_supply_steps(
        t_s=t,
        out=0.5 * vdd + 0.001 * (vdd - 5),
        vdd_v=vdd,
        conditions=Conditions(v_base_v=5.0),
        device=dev_v,
    ).results
    tilt = np.repeat([-90.0, -45.0, 0.0, 45.0, 90.0], 40)
    par, orth = (
        analyze_tilt(
            t_s=t,
            out=2.5 + 0.01 * 0.02 * np.sin(np.radians(tilt)),
            tilt_deg=tilt,
            conditions=Conditions(gravity_orientation=o),
            device=dev_v,
        ).results[0]
        for o in ("parallel", "orthogonal")
    )
    out += [par, orth, combine_g_sensitivity(parallel=par, orthogonal=orth)]
    return out


def test_every_bias_result_matches_its_catalogue_row() -> None:
    results = all_bias_results()
    by_key = {k: item for item in items() for k in item.result_keys}
    for r in results:
        assert r.status == "ok", (r.key, r.reason)
        item = by_key[r.key]
        assert r.item == item.code, r.key
        # The catalogue names the measuring clause of the item; 4.4.12 and 4.4.15 are both
        # measured in 5.3.4.4 and computed as 5.3.3.6 / 5.3.3.7.
        assert r.clause == item.clause, r.key
        assert r.unit in CATALOGUE_UNITS[item.unit], (r.key, r.unit, item.unit)
        json.dumps(r.inputs)
        # Every bias result names the Earth-rate formula it used (or why none).
        assert r.inputs["earth_rate_formula"], r.key
    clause_53 = {k for item in items() if item.clause.startswith("5.3") for k in item.result_keys}
    assert clause_53 == {r.key for r in results}
