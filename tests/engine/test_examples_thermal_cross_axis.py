"""docs/examples thermal and cross_axis analyse with every result ok, through the command line
(``gyroqual analyze``) and through the REST API (upload, analysis, results).

The thermal example states its loop as ``temperatures_degc`` in time order (TBASE 25, TMAX
85, TMIN -40) and no ``temp_step_degc``; its bias is 0.002 (deg/s)/degC times (T - 25) plus
white noise (``docs/examples/make_examples.py``), so the coefficient is 0.002 and the
sensitivities are 0.002 * (-65) = -0.13 and 0.002 * 60 = +0.12 deg/s. The cross-axis example
has a rest step in each mounting; Kx = +1 %, Ky = -2 % by construction.
"""

from __future__ import annotations

import json
from typing import Any

import pytest
from sqlalchemy.orm import Session
from tests.engine._examples import EXAMPLES, add_example_dut, analysed_via_api

from gyroqual.cli import main

KINDS = ("thermal", "cross_axis")

#: (value, allowed error): the example's construction; the error is at least 4 sigma of its
#: white noise of 0.02 deg/s. Thermal: plateau means of 150 samples (200 s at 1 Hz less 50 s
#: settling), a difference of two 0.02 sqrt(2/150) = 0.0023 deg/s, 4 sigma 0.009; the slope
#: over T = 25, 85, 25, -40, 25 (Sxx = 7820) 0.0016 / sqrt(7820) = 1.8e-5, 4 sigma 7e-5. Cross
#: axis: (y+ - y-) / (2 w) from 25-sample step means (3 s at 10 Hz less 0.5 s) at 100 deg/s,
#: 0.02 sqrt(2/25) / 200 * 100 = 0.0028 %, 4 sigma 0.011 %.
EXPECTED = {
    "bias_temp_coefficient": (0.002, 1e-4),
    "bias_temp_sensitivity_min": (-0.13, 0.01),
    "bias_temp_sensitivity_max": (0.12, 0.01),
    "bias_hysteresis": (0.0, 0.01),
    "cross_axis_kx": (1.0, 0.02),
    "cross_axis_ky": (-2.0, 0.02),
    "cross_axis_max": (2.0, 0.02),
}


def _check(kind: str, results: list[dict[str, Any]]) -> None:
    keys = {r["key"] for r in results}
    assert keys == {k for k in EXPECTED if k.startswith("bias_" if kind == "thermal" else "cross")}
    for r in results:
        assert r["status"] == "ok", f"{kind} {r['key']}: {r.get('reason')}"
        assert r["uncertainty"] is not None and r["uncertainty"] > 0, r["key"]
        value, tol = EXPECTED[r["key"]]
        assert abs(r["value"] - value) <= tol, (r["key"], r["value"])


@pytest.mark.parametrize("kind", KINDS)
def test_example_through_the_cli(kind: str, capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["analyze", str(EXAMPLES / f"{kind}.csv"), "--meta", str(EXAMPLES / f"{kind}.meta.json")]
    assert main(argv) == 0
    _check(kind, json.loads(capsys.readouterr().out)["results"])


def test_examples_through_the_api(session: Session, client: Any, analyse_now: Any) -> None:
    add_example_dut(session, "EX-1", "L-EX")
    for kind in KINDS:
        body = analysed_via_api(client, kind, analyse_now)
        _check(kind, body["results"])
