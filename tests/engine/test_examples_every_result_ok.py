"""Every docs/examples run file gives every result of its kind with status ``ok``, through the
command line (``gyroqual analyze`` in a subprocess) and through the REST API (upload, the real
analysis, results), with the same result keys both ways.

The examples carry in their meta the device facts their results need (docs/run-files.md,
Meta ``device``): aTYP for the rate sweep's (3) and (17), the measurement range for the rate
hold's FullScale of (10), the nominal bias for the static run's (25); the static record is 4 h
at 1 Hz with quantisation, white, flicker and random-walk noise, so that it resolves each
noise reading (docs/standard-notes.md section 5.1). The values of the thermal and cross-axis
examples are checked against their construction in ``test_examples_thermal_cross_axis``;
here a few constructed values of the others, each with its hand calculation.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from typing import Any

import pytest
from sqlalchemy.orm import Session
from tests.engine._examples import EXAMPLES, add_example_dut, analysed_via_api

from gyroqual.cli.analyze import run_analyze
from gyroqual.runfiles.kinds import RunKind

KINDS = [k.value for k in RunKind]

#: (kind, key, qualifier) -> (value, allowed error) from the examples' construction
#: (docs/examples/make_examples.py):
#: - frequency response: second order, 80 Hz, damping 0.4: phase -90 deg at exactly 80 Hz (a
#:   step there); -3 dB at 80 sqrt(z2 + sqrt(z2^2 + 1)) = 110 Hz, z2 = 1 - 2 * 0.4^2, read
#:   between the 100 and 120 Hz steps (within 2 Hz); gain peak at the 66 Hz step,
#:   |H| = 1.364 (+2.70 dB) over |H(10 Hz)| = 1.0105 (+0.09 dB): +2.61 dB (within 0.1 dB);
#: - static: the simulated Q = 0.0014 deg, N = 0.003 * 60 = 0.18 deg/sqrt(h),
#:   B = 6e-4 * 3600 = 2.16 deg/h, K = 1e-4 * 216000 = 21.6 deg/h/sqrt(h), read by the model
#:   fit of one 4 h record: within 4 of its stated standard uncertainties.
EXPECTED: dict[tuple[str, str, str | None], tuple[float, float]] = {
    ("frequency_response", "bandwidth_90deg", None): (80.0, 0.5),
    ("frequency_response", "bandwidth_3db", None): (
        80.0 * math.sqrt(0.68 + math.sqrt(0.68**2 + 1.0)),
        2.0,
    ),
    ("frequency_response", "gain_peak", None): (2.61, 0.1),
    ("frequency_response", "gain_peak_frequency", None): (66.0, 0.5),
    ("resolution", "resolution", None): (0.01, 1e-12),
}
#: Static model-fit truths, checked within 4 standard uncertainties of each result.
STATIC_FIT_TRUTH: dict[tuple[str, str | None], float] = {
    ("quantization_noise", None): 0.0014,
    ("arw", "model_fit"): 0.18,
    ("bias_instability", "model_fit"): 2.16,
    ("rate_random_walk", None): 21.6,
}


def _check(kind: str, results: list[dict[str, Any]]) -> None:
    assert results, f"{kind}: no results"
    for r in results:
        label = f"{kind} {r['key']}[{r.get('qualifier')}]"
        assert r["status"] == "ok", f"{label}: {r.get('reason')}"
        assert r["value"] is not None, label
        want = EXPECTED.get((kind, r["key"], r.get("qualifier") or None))
        if want is not None:
            assert abs(r["value"] - want[0]) <= want[1], (label, r["value"], want)
        truth = STATIC_FIT_TRUTH.get((r["key"], r.get("qualifier") or None))
        if kind == "static" and truth is not None:
            assert r["uncertainty"] and abs(r["value"] - truth) <= 4 * r["uncertainty"], (
                label,
                r["value"],
                r["uncertainty"],
            )


def _cli(kind: str) -> dict[str, Any]:
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "gyroqual",
            "analyze",
            str(EXAMPLES / f"{kind}.csv"),
            "--meta",
            str(EXAMPLES / f"{kind}.meta.json"),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    return dict(json.loads(proc.stdout))


@pytest.mark.parametrize("kind", KINDS)
def test_example_through_the_cli_subprocess(kind: str) -> None:
    out = _cli(kind)
    assert out["kind"] == kind
    _check(kind, out["results"])


def test_every_example_through_the_api(session: Session, client: Any, analyse_now: Any) -> None:
    add_example_dut(session, "EX-ALL", "L-EX-ALL")
    for kind in KINDS:
        body = analysed_via_api(client, kind, analyse_now)
        _check(kind, body["results"])
        # the same results (key, qualifier) as the command line gives for the file
        cli = run_analyze(EXAMPLES / f"{kind}.csv", EXAMPLES / f"{kind}.meta.json")["results"]
        assert {(x["key"], x.get("qualifier") or None) for x in body["results"]} == {
            (x["key"], x.get("qualifier") or None) for x in cli
        }, kind
