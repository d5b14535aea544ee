"""Round trips on the virtual test bench: simulate a run, analyse it, compare with truth.

For every run kind, the analysis of a simulated run recovers every result key of the
bench's truth within the tolerance that ``tolerances.py`` states and justifies from the
noise model and the record layout. Two paths: directly (``simulate`` then ``analyze_run``)
and through the command line (``gyroqual simulate`` writes run.csv, meta.json, truth.json;
``gyroqual analyze`` reads them with the REST parser and prints JSON).
"""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from gyroqual.analysis.procedures import analyze_run
from gyroqual.cli import main
from gyroqual.cli.analyze import result_json
from gyroqual.runfiles.meta import RunMeta
from gyroqual.simulate.model import GyroParams
from gyroqual.simulate.procedures import KINDS, simulate

_spec = importlib.util.spec_from_file_location(
    "simulate_tolerances", Path(__file__).with_name("tolerances.py")
)
assert _spec is not None and _spec.loader is not None
tolerances = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tolerances)

#: A digital gyro: output in LSB (100 LSB/(deg/s), 1 LSB steps), not ratiometric, no offset.
DIGITAL = {
    "output_unit": "LSB",
    "scale_factor_out_per_dps": 101.0,
    "nominal_scale_factor_out_per_dps": 100.0,
    "zero_rate_output_out": 0.0,
    "output_lsb_out": 1.0,
    "ratiometric": False,
}
#: Keys the default (category 2) gyro's 30 min static record cannot resolve: its angle
#: quantisation (Q = 2e-5 deg) is below the Allan deviation of one sample and its rate random
#: walk (K = 2 deg/h/sqrt(h)) would cross the flicker floor only at tau ~ 4e4 s. They are
#: recovered by ``test_static_noise_terms`` from a gyro where both are visible.
UNRESOLVED_DEFAULT_STATIC = frozenset({"quantization_noise", "rate_random_walk"})
#: The default gyro's Allan minimum lies at tau* = sqrt(3) N / K = 470 s, beyond the 120 s
#: (record/10) that its 20 min record resolves: the curve may still be falling at the longest
#: tau, and the 5.4.5.3 reading must then be inconclusive with that reason (checked), or else
#: within its tolerance.
MAY_BE_INCONCLUSIVE_STATIC = frozenset(
    {"bias_instability", "bias_instability_allan_minimum[raw_minimum]"}
)


def compare(
    results: list[dict[str, Any]],
    truth: dict[str, dict[str, Any]],
    params: GyroParams,
    conditions: dict[str, Any],
    info: dict[str, Any],
    *,
    skip: frozenset[str] = frozenset(),
    may_be_inconclusive: frozenset[str] = frozenset(),
) -> list[str]:
    """Check every result that has a truth; returns the (key, qualifier) pairs checked."""
    checked = []
    by_key: dict[str, list[dict[str, Any]]] = {}
    for r in results:
        by_key.setdefault(r["key"], []).append(r)
    for key, t in truth.items():
        if key in skip:
            continue
        assert key in by_key, f"the analysis gives no {key!r}; it gives {sorted(by_key)}"
        values = t["value"] if isinstance(t["value"], dict) else None
        for r in by_key[key]:
            q = r.get("qualifier")
            if values is not None:
                if (q or "") not in values:
                    continue
                expected = values[q or ""]
            else:
                expected = t["value"]
            assert r["unit"] == t["unit"], f"{key}: unit {r['unit']} but truth in {t['unit']}"
            label = f"{key}[{q}]" if q else key
            if r["status"] != "ok":
                assert label in may_be_inconclusive, f"{label} is inconclusive: {r.get('reason')}"
                assert r.get("reason"), f"{label}: inconclusive without a reason"
                checked.append(label)
                continue
            tol, why = tolerances.tolerance(key, q, expected, r, params, conditions, info)
            err = r["value"] - expected
            assert abs(err) <= tol, (
                f"{label} = {r['value']:.6g} {r['unit']}, truth {expected:.6g}: error "
                f"{err:.3g} exceeds {tol:.3g} ({why})"
            )
            checked.append(label)
        if values is not None:
            missing = set(values) - {(r.get("qualifier") or "") for r in by_key[key]}
            assert not missing, f"{key}: no result with qualifier(s) {sorted(missing)}"
    return checked


def _direct(
    kind: str,
    seed: int,
    params: GyroParams,
    *,
    skip: frozenset[str] = frozenset(),
    may_be_inconclusive: frozenset[str] = frozenset(),
    **options: Any,
) -> list[str]:
    run = simulate(kind, seed=seed, params=params, **options)
    meta = RunMeta.model_validate(run.meta)
    analysis = analyze_run(kind, run.channels, conditions=meta.conditions, device=meta.to_device())
    assert analysis.kind == kind and analysis.algorithm_version
    results = [result_json(r) for r in analysis.results]
    info = {**run.info, "sample_rate_hz": run.sample_rate_hz}
    checked = compare(
        results,
        run.truth,
        params,
        run.meta["conditions"],
        info,
        skip=skip,
        may_be_inconclusive=may_be_inconclusive,
    )
    assert checked, f"{kind}: nothing compared"
    return checked


@pytest.mark.parametrize("kind", KINDS)
def test_round_trip_direct_analogue(kind: str) -> None:
    """Default analogue, ratiometric category-2 gyro (V output), seed 11."""
    skip = UNRESOLVED_DEFAULT_STATIC if kind == "static" else frozenset()
    inc = MAY_BE_INCONCLUSIVE_STATIC if kind == "static" else frozenset()
    checked = _direct(kind, 11, GyroParams(), skip=skip, may_be_inconclusive=inc)
    expected_keys = set(simulate(kind, seed=11).truth) - skip
    assert {c.split("[")[0] for c in checked} == expected_keys


@pytest.mark.parametrize("kind", [k for k in KINDS if k != "supply_steps"])
def test_round_trip_direct_digital(kind: str) -> None:
    """A digital gyro (LSB output, 1 LSB quantisation, not ratiometric), seed 12."""
    skip = UNRESOLVED_DEFAULT_STATIC if kind == "static" else frozenset()
    inc = MAY_BE_INCONCLUSIVE_STATIC if kind == "static" else frozenset()
    _direct(kind, 12, GyroParams.from_dict(DIGITAL), skip=skip, may_be_inconclusive=inc)


def test_supply_steps_digital_is_inconclusive_by_design() -> None:
    """4.4.13 is for analogue output only: a LSB gyro's supply-steps run says so."""
    run = simulate("supply_steps", seed=12, params=GyroParams.from_dict(DIGITAL))
    meta = RunMeta.model_validate(run.meta)
    res = analyze_run(
        "supply_steps", run.channels, conditions=meta.conditions, device=meta.to_device()
    ).result("bias_ratiometric_error")
    assert res.status == "inconclusive" and "analogue" in (res.reason or "")


def test_tilt_orthogonal() -> None:
    """Orthogonal set-up (5.3.4.5.3): the table tilts about the input axis, no Earth error."""
    checked = _direct("tilt", 13, GyroParams(), orientation="orthogonal")
    assert checked == ["g_sensitivity_orthogonal"]


def test_frequency_response_chirp() -> None:
    """A logarithmic chirp 1 Hz .. 2 fn (H1 = Pxy/Pxx) gives the same band and gain peak."""
    checked = _direct("frequency_response", 15, GyroParams(), excitation="chirp")
    assert set(checked) == {"bandwidth_3db", "bandwidth_90deg", "gain_peak", "gain_peak_frequency"}


def test_static_noise_terms() -> None:
    """Q and K recovered from a gyro where both show within a 1 h record.

    Q = 1e-4 deg: 3 Q^2 / tau^2 is half of N^2 / tau at tau = dt = 0.01 s; K = 60
    deg/h/sqrt(h) crosses the flicker floor (0.664 B) at tau = 3 (0.664 B)^2 / K^2 = 48 s.
    """
    params = GyroParams(quantization_noise_deg=1e-4, rate_random_walk_deg_per_h_per_sqrt_h=60.0)
    checked = _direct("static", 14, params, data_length_s=3600.0)
    assert {"quantization_noise", "rate_random_walk", "arw[model_fit]"} <= set(checked)


# --------------------------------------------------------------------------- CLI round trip


@pytest.mark.parametrize("kind", KINDS)
def test_round_trip_cli(kind: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """gyroqual simulate -> run.csv, meta.json, truth.json -> gyroqual analyze -> JSON."""
    out = tmp_path / kind
    assert main(["simulate", kind, "--seed", "21", "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["analyze", str(out / "run.csv"), "--meta", str(out / "meta.json")]) == 0
    printed = capsys.readouterr().out
    obj = json.loads(printed)
    assert obj["kind"] == kind
    assert isinstance(obj["series"], dict)
    for r in obj["results"]:
        assert {"key", "item", "clause", "value", "unit", "inputs", "status"} <= set(r)
    truth = json.loads((out / "truth.json").read_text())
    meta = json.loads((out / "meta.json").read_text())
    info = {**truth["info"], "sample_rate_hz": truth["sample_rate_hz"]}
    skip = UNRESOLVED_DEFAULT_STATIC if kind == "static" else frozenset()
    inc = MAY_BE_INCONCLUSIVE_STATIC if kind == "static" else frozenset()
    checked = compare(
        obj["results"],
        truth["results"],
        GyroParams(),
        meta["conditions"],
        info,
        skip=skip,
        may_be_inconclusive=inc,
    )
    assert checked


def test_cli_params_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--params overrides the gyro: a cross-axis coupling of 3 % comes back as 3 %."""
    params = tmp_path / "p.json"
    params.write_text(json.dumps({"cross_axis_kx": 0.03}))
    out = tmp_path / "run"
    assert (
        main(["simulate", "cross_axis", "--seed", "1", "--out", str(out), "--params", str(params)])
        == 0
    )
    capsys.readouterr()
    assert main(["analyze", str(out / "run.csv"), "--meta", str(out / "meta.json")]) == 0
    obj = json.loads(capsys.readouterr().out)
    kx = next(r for r in obj["results"] if r["key"] == "cross_axis_kx")
    # 3 % of the model, tolerance as in tolerances.py (4 sigma of (y+ - y-)/(2 a w))
    tol, _ = tolerances.tolerance(
        "cross_axis_kx",
        None,
        3.0,
        kx,
        GyroParams(),
        {"input_rate_dps": 100.0, "settle_time_s": 1.0},
        {},
    )
    assert abs(kx["value"] - 3.0) <= tol


def test_cli_rate_sweep_points_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A points file (one row per step: rate, out, vdd; no t) gives the sweep results."""
    run = simulate("rate_sweep", seed=5)
    t, rate, out = run.channels["t"], run.channels["rate"], run.channels["out"]
    settle = run.meta["conditions"]["settle_time_s"]
    rows = []
    for x in run.meta["conditions"]["rates_dps"]:
        on = np.flatnonzero(rate == x)
        keep = on[t[on] >= t[on[0]] + settle]
        vdd = float(run.channels["vdd"][keep].mean())
        rows.append(f"{x!r},{float(out[keep].mean())!r},{vdd!r}")
    points = tmp_path / "points.csv"
    points.write_text("# step means of a simulated sweep\nrate,out,vdd\n" + "\n".join(rows) + "\n")
    meta = tmp_path / "meta.json"
    meta.write_text(json.dumps(run.meta))
    assert main(["analyze", str(points), "--meta", str(meta)]) == 0
    obj = json.loads(capsys.readouterr().out)
    sf = next(r for r in obj["results"] if r["key"] == "scale_factor")
    assert sf["inputs"]["layout"].startswith("points")
    truth = run.truth["scale_factor"]["value"]
    tol, why = tolerances.tolerance(
        "scale_factor", None, truth, sf, GyroParams(), run.meta["conditions"], {}
    )
    assert abs(sf["value"] - truth) <= tol, why


# --------------------------------------------------------------------------- CLI bad input


def test_cli_unknown_kind(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", "spin", "--seed", "1", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "unknown run kind 'spin'" in err and len(err.splitlines()) == 1


def test_cli_unknown_param(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    params = tmp_path / "p.json"
    params.write_text(json.dumps({"arw": 0.1}))
    assert (
        main(["simulate", "static", "--seed", "1", "--out", str(tmp_path), "--params", str(params)])
        == 2
    )
    err = capsys.readouterr().err
    assert "unknown gyro parameter(s) ['arw']" in err


def test_cli_bad_meta_field(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    assert main(["simulate", "cross_axis", "--seed", "1", "--out", str(out)]) == 0
    capsys.readouterr()
    meta = json.loads((out / "meta.json").read_text())
    meta["conditions"]["latitude_deg"] = 123.0
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(meta))
    assert main(["analyze", str(out / "run.csv"), "--meta", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert "conditions" in err and "latitude_deg" in err and len(err.splitlines()) == 1


def test_cli_missing_column(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    assert main(["simulate", "thermal", "--seed", "1", "--out", str(out)]) == 0
    capsys.readouterr()
    lines = (out / "run.csv").read_text().splitlines()
    header = lines[1].split(",")
    i = header.index("temp")
    cut = [",".join(c for j, c in enumerate(line.split(",")) if j != i) for line in lines[1:]]
    (out / "cut.csv").write_text("\n".join(cut) + "\n")
    assert main(["analyze", str(out / "cut.csv"), "--meta", str(out / "meta.json")]) == 2
    err = capsys.readouterr().err
    assert "temp" in err and "cut.csv" in err


def test_cli_scale_factor_never_guessed(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """V output without a scale factor: cross-axis needs it, the CLI exits 2 naming it."""
    out = tmp_path / "run"
    assert main(["simulate", "cross_axis", "--seed", "1", "--out", str(out)]) == 0
    capsys.readouterr()
    meta = json.loads((out / "meta.json").read_text())
    meta["scale_factor"] = None
    (out / "m.json").write_text(json.dumps(meta))
    assert main(["analyze", str(out / "run.csv"), "--meta", str(out / "m.json")]) == 2
    assert "scale_factor" in capsys.readouterr().err


def test_analyze_run_bad_input() -> None:
    run = simulate("tilt", seed=1)
    meta = RunMeta.model_validate(run.meta)
    with pytest.raises(ValueError, match="unknown run kind 'spin'"):
        analyze_run("spin", run.channels, conditions=meta.conditions, device=meta.to_device())
    channels = {k: v for k, v in run.channels.items() if k != "tilt"}
    with pytest.raises(ValueError, match="needs the channel 'tilt'"):
        analyze_run("tilt", channels, conditions=meta.conditions, device=meta.to_device())
    channels = {k: v for k, v in run.channels.items() if k != "t"}
    with pytest.raises(ValueError, match="needs the channel 't'"):
        analyze_run("tilt", channels, conditions=meta.conditions, device=meta.to_device())


# --------------------------------------------------------------------------- the bench itself


def test_seeded_and_reproducible() -> None:
    a = simulate("power_cycles", seed=7)
    b = simulate("power_cycles", seed=7)
    c = simulate("power_cycles", seed=8)
    for name in a.channels:
        np.testing.assert_array_equal(a.channels[name], b.channels[name])
    assert a.truth == b.truth
    assert not np.array_equal(a.channels["out"], c.channels["out"])


def test_csv_holds_the_exact_values(tmp_path: Path) -> None:
    """run.csv written by the CLI parses back to the simulated float64 values bit for bit."""
    from gyroqual.runfiles.parser import parse_run_file

    assert main(["simulate", "cross_axis", "--seed", "3", "--out", str(tmp_path)]) == 0
    parsed = parse_run_file(tmp_path / "run.csv", kind="cross_axis")
    run = simulate("cross_axis", seed=3)
    for name, values in run.channels.items():
        np.testing.assert_array_equal(parsed.channels[name], values)


def test_unknown_option() -> None:
    with pytest.raises(ValueError, match="unknown option"):
        simulate("static", seed=1, warmup=3)


@pytest.mark.parametrize("kind", KINDS)
def test_channels_and_meta_follow_the_contract(kind: str) -> None:
    from gyroqual.runfiles.kinds import KINDS as SPECS
    from gyroqual.runfiles.kinds import RunKind

    run = simulate(kind, seed=1)
    spec = SPECS[RunKind(kind)]
    assert set(spec.required) <= set(run.channels) <= set(spec.required) | set(spec.optional)
    sizes = {v.size for v in run.channels.values()}
    assert len(sizes) == 1
    meta = RunMeta.model_validate(run.meta)
    assert meta.kind.value == kind
    json.dumps(run.truth)  # JSON-ready


def test_expected_rms_of_interval_means_white_noise() -> None:
    """White noise only: E[(1/s) sum (y_j - ybar)^2] = (N^2 / r) (s - 1) / s (hand result).

    The mean of white noise (two-sided PSD N^2) over r seconds has variance N^2 / r, and the
    population variance of s independent values has expectation (s - 1)/s of theirs.
    """
    from gyroqual.simulate.procedures import expected_rms_of_interval_means

    p = GyroParams(
        bias_instability_deg_per_h=0.0,
        rate_random_walk_deg_per_h_per_sqrt_h=0.0,
        quantization_noise_deg=0.0,
    )
    n = p.arw_dps_per_sqrt_hz
    r, s = 1.0, 30
    expected = math.sqrt(n**2 / r * (s - 1) / s)
    # the integral stops at fs/2 = 50 Hz: the sinc^2 tail beyond holds 1/(pi^2 r fs/2) = 0.2 %
    np.testing.assert_allclose(expected_rms_of_interval_means(p, r, s, 100.0), expected, rtol=3e-3)


def test_response_truth_against_the_second_order_formulas() -> None:
    """Continuous second order: peak 1/(2 zeta sqrt(1 - zeta^2)) at fn sqrt(1 - 2 zeta^2).

    With fn = 80 Hz, zeta = 0.4: 1/(0.8 * 0.9165) = 1.3639 = 2.696 dB at 65.97 Hz; the phase
    is -90 deg at fn exactly (the bilinear transform is prewarped there). Sampling at 2 kHz
    warps the other frequencies by (fs/pi) tan(pi f / fs) / f - 1 < 0.3 %.
    """
    from gyroqual.simulate.model import response_truth

    rt = response_truth(GyroParams(), 2000.0)
    zeta, fn = 0.4, 80.0
    assert rt.bandwidth_90deg_hz == pytest.approx(fn, rel=1e-9)
    assert rt.gain_peak_db == pytest.approx(
        20 * math.log10(1 / (2 * zeta * math.sqrt(1 - zeta**2))), abs=0.01
    )
    assert rt.gain_peak_frequency_hz == pytest.approx(fn * math.sqrt(1 - 2 * zeta**2), rel=3e-3)


def test_resolution_truth_hand_case() -> None:
    """Quantum 0.05 deg/s, base 1.0 (a cell centre): d moves the rate by 0.05 round(d/0.05).

    d = 0.005, 0.01, 0.02 -> no change (fail); 0.03 -> 0.05 (167 %), 0.05 -> 100 %,
    0.1 -> 100 %: the smallest increment above which all qualify is 0.03.
    """
    from gyroqual.simulate.procedures import resolution_truth

    assert resolution_truth(0.05, 1.0, [0.005, 0.01, 0.02, 0.03, 0.05, 0.1]) == 0.03


def test_thermal_profile() -> None:
    """TBASE -> TMAX -> TBASE -> TMIN -> TBASE in steps of 20 degC (5.3.4.4 e)."""
    from gyroqual.simulate.procedures import thermal_profile

    assert thermal_profile(25, 85, -35, 20) == [
        25,
        45,
        65,
        85,
        65,
        45,
        25,
        5,
        -15,
        -35,
        -15,
        5,
        25,
    ]


def test_cli_options_and_dut(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """--dut and --option reach the driver: an orthogonal tilt run for DUT A-7."""
    out = tmp_path / "tilt"
    argv = ["simulate", "tilt", "--seed", "2", "--out", str(out), "--dut", "A-7"]
    assert main([*argv, "--option", "orientation=orthogonal", "--option", "step_s=20"]) == 0
    meta = json.loads((out / "meta.json").read_text())
    assert meta["dut"] == "A-7"
    assert meta["conditions"]["gravity_orientation"] == "orthogonal"
    truth = json.loads((out / "truth.json").read_text())
    assert set(truth["results"]) == {"g_sensitivity_orthogonal"}
    assert main([*argv, "--option", "speed=3"]) == 2
    assert "unknown option(s) ['speed']" in capsys.readouterr().err


def test_cli_gzip_and_parquet_give_the_csv_results(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The same run as CSV, gzip CSV and Parquet analyses to identical results."""
    import gzip

    import pyarrow as pa
    import pyarrow.parquet as pq

    out = tmp_path / "run"
    assert main(["simulate", "cross_axis", "--seed", "9", "--out", str(out)]) == 0
    capsys.readouterr()
    csv_path = out / "run.csv"
    (out / "run.csv.gz").write_bytes(gzip.compress(csv_path.read_bytes()))
    run = simulate("cross_axis", seed=9)
    axis = pa.array(["xyz"[int(v)] for v in run.channels["axis"]])
    table = pa.table(
        {
            "t": run.channels["t"],
            "rate": run.channels["rate"],
            "axis": axis,
            "out": run.channels["out"],
        }
    )
    pq.write_table(table, out / "run.parquet")
    values = []
    for name in ("run.csv", "run.csv.gz", "run.parquet"):
        assert main(["analyze", str(out / name), "--meta", str(out / "meta.json")]) == 0
        obj = json.loads(capsys.readouterr().out)
        values.append({(r["key"], r.get("qualifier")): r["value"] for r in obj["results"]})
    assert values[0] == values[1] == values[2]
    assert values[0][("cross_axis_kx", None)] is not None
