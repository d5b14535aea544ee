"""DUT-level characteristics from several rate sweeps (IEC 62047-20 5.1.3.3 to 5.1.3.5)."""

from __future__ import annotations

import math
from dataclasses import replace
from datetime import date
from pathlib import Path

import numpy as np
import pytest
from sqlalchemy.orm import Session, sessionmaker

from gyroqual.analysis.results import Result, RunAnalysis
from gyroqual.cli.simulate import write_run_csv
from gyroqual.domain import lifecycle
from gyroqual.domain.analysis.dut import (
    SweepPoint,
    compute_dut_service,
    dut_level_results,
    process_run,
)
from gyroqual.domain.analysis.judging import off_base
from gyroqual.domain.analysis.service import _check_unique
from gyroqual.domain.lifecycle import RunStatus
from gyroqual.domain.runs.service import ingest_run
from gyroqual.persistence.models import DatasheetLimit, Dut, GyroModel, Run
from gyroqual.persistence.repositories import results as results_repo
from gyroqual.settings import Settings
from gyroqual.simulate.model import GyroParams
from gyroqual.simulate.procedures import simulate

A0 = 0.0067  # V/(deg/s) at TBASE 25 degC, VBASE 5 V
TC = -2e-4  # per degC


def _pt(run_id: int, a: float, t: float, v: float, normalised: bool = False) -> SweepPoint:
    return SweepPoint(run_id, 100 + run_id, 1, a, "V/(deg/s)", t, v, 25.0, 5.0, normalised)


def _by_key(results):  # type: ignore[no-untyped-def]
    return {r.key: r for r in results}


def test_over_temperature_by_hand() -> None:
    # aT = A0 (1 + TC (T - 25)): at -40 degC +1.3 %, at 85 degC -1.2 %; slope A0 TC per degC,
    # / A0 * 100 = -0.02 %/degC (5.1.3.3 (4), 5.1.3.4 (6))
    pts = [_pt(i, A0 * (1 + TC * (t - 25)), t, 5.0) for i, t in enumerate((-40.0, 25.0, 85.0))]
    res, used = dut_level_results(pts)
    r = _by_key(res)
    assert r["scale_factor_temp_variation_min"].value == pytest.approx(-1.2, rel=1e-12)
    assert r["scale_factor_temp_variation_max"].value == pytest.approx(1.3, rel=1e-12)
    assert r["scale_factor_temp_coefficient"].value == pytest.approx(-0.02, rel=1e-12)
    assert "scale_factor_ratiometric_error" not in r  # one supply level only
    assert [p.run_id for p in used] == [0, 1, 2]


def test_ratiometric_by_hand() -> None:
    # raw aV = A0 V / VBASE except at 5.5 V, 0.1 % high: e = 0.1 % x 1.1 = 0.11 % (5.1.3.5 (7))
    volts = (4.5, 5.0, 5.5)
    raw = [A0 * v / 5.0 * (1.001 if v == 5.5 else 1.0) for v in volts]
    res, _ = dut_level_results(
        [_pt(i, a, 25.0, v) for i, (a, v) in enumerate(zip(raw, volts, strict=True))]
    )
    assert _by_key(res)["scale_factor_ratiometric_error"].value == pytest.approx(0.11, rel=1e-9)
    # the same sweeps normalised by (18) y = yRAW VBASE / V measured a_norm = a_raw 5 / V:
    # the raw scale factor is recovered before (7)
    norm = [
        _pt(i, a * 5.0 / v, 25.0, v, True) for i, (a, v) in enumerate(zip(raw, volts, strict=True))
    ]
    res, _ = dut_level_results(norm)
    assert _by_key(res)["scale_factor_ratiometric_error"].value == pytest.approx(0.11, rel=1e-9)


def test_off_base_runs() -> None:
    base = {"t_base_degc": 25.0, "v_base_v": 5.0}
    assert not off_base(Run(conditions=base))
    assert not off_base(Run(conditions={**base, "ambient_temp_degc": 25.5}))  # within 1 degC
    assert off_base(Run(conditions={**base, "ambient_temp_degc": 85.0}))
    assert not off_base(Run(conditions={**base, "nominal_supply_v": 5.04}))  # within 1 %
    assert off_base(Run(conditions={**base, "nominal_supply_v": 4.5}))
    assert not off_base(Run(conditions={"ambient_temp_degc": 85.0}))  # no TBASE stated


def test_nothing_without_a_base_sweep() -> None:
    assert dut_level_results([_pt(1, A0, 85.0, 5.0)]) == ([], [])
    assert dut_level_results([]) == ([], [])


def _sweep_at(temp: float, seed: int):  # type: ignore[no-untyped-def]
    p = replace(GyroParams(), scale_factor_out_per_dps=A0 * (1 + TC * (temp - 25.0)))
    run = simulate("rate_sweep", seed=seed, dut="SN-T", params=p)
    run.channels["temp"] = np.full_like(run.channels["temp"], temp)
    run.meta["conditions"]["ambient_temp_degc"] = temp
    return run


def _over_temperature_duts(session: Session, part_number: str, *serials: str) -> dict[str, Dut]:
    """A category 2 V-output model whose only limit is 4.4.4 +/-1.5 % (the sweeps of
    :func:`_sweep_at` vary by -1.2 .. +1.3 %, +/- slope noise ~0.01 %) and DUTs of it."""
    model = GyroModel(
        part_number=part_number, manufacturer="Virtual", iec_category=2, output_kind="V"
    )
    session.add(model)
    session.flush()
    duts = {s: Dut(model_id=model.id, serial_number=s) for s in serials}
    session.add_all(
        [
            *duts.values(),
            DatasheetLimit(
                model_id=model.id,
                item_code="4.4.4",
                min=-1.5,
                max=1.5,
                unit="%",
                definition="variation_pct",
                effective_from=date(2025, 1, 1),
            ),
        ]
    )
    session.flush()
    return duts


def test_process_runs_over_temperature(
    session: Session, settings: Settings, tmp_path: Path
) -> None:
    dut = _over_temperature_duts(session, "SIM-T", "SN-T")["SN-T"]
    outcomes = []
    for i, temp in enumerate((25.0, -40.0, 85.0)):
        path = tmp_path / f"sweep_{i}.csv"
        sim = _sweep_at(temp, seed=20 + i)
        cols = list(sim.channels)
        np.savetxt(
            path,
            np.column_stack([sim.channels[c] for c in cols]),
            delimiter=",",
            header=",".join(cols),
            comments="",
            fmt="%.17g",
        )
        run, _ = ingest_run(
            session=session, settings=settings, upload_path=path, filename=path.name, meta=sim.meta
        )
        outcomes.append(process_run(session=session, run_id=run.id))
    assert all(o.run.status == "analyzed" for o in outcomes)
    # after the second sweep there are two temperatures: the DUT-level results appear
    assert outcomes[0].dut_results == 0 and outcomes[2].dut_results == 3
    rows = {
        r.key: r for r in results_repo.current_for_dut(session, dut_id=dut.id, dut_level_only=True)
    }
    # the fitted slopes share the cubic nonlinearity's contribution, so the ratio differs from
    # A0 TC (T - 25) by about 0.3 %; slope noise adds ~1e-4 relative
    assert rows["scale_factor_temp_variation_min"].value == pytest.approx(-1.2, abs=0.02)
    assert rows["scale_factor_temp_variation_max"].value == pytest.approx(1.3, abs=0.02)
    assert rows["scale_factor_temp_coefficient"].value == pytest.approx(-0.02, abs=0.0005)
    assert len(rows["scale_factor_temp_coefficient"].inputs["sources"]) == 3
    # 4.4.4 carries the sweeps' step-noise slope uncertainties through (4): each source
    # sweep's scale_factor states its slope_u_step_noise, and the variation at T (not the
    # aBASE sweep) has u^2 = (100 / aBASE)^2 (u(aT)^2 + (aT / aBASE)^2 u(aBASE)^2)
    sweeps = {
        r.run_id: r
        for r in results_repo.current_for_dut(session, dut_id=dut.id)
        if r.key == "scale_factor" and r.run_id is not None
    }
    base, *others = [sweeps[o.run.run_id] for o in outcomes]
    u0 = base.inputs["slope_u_step_noise"]
    for side in ("min", "max"):
        r = rows[f"scale_factor_temp_variation_{side}"]
        assert r.uncertainty is not None and r.uncertainty > 0, side
        assert (
            r.inputs["coverage_factor_k"] == 2.0 and "step noise" in r.inputs["uncertainty_method"]
        )
        expected = [
            100.0
            / abs(base.value)
            * math.hypot(s.inputs["slope_u_step_noise"], s.value / base.value * u0)
            for s in others
        ]
        assert min(abs(r.uncertainty - e) for e in expected) <= 1e-12 * r.uncertainty, side
    version = rows["scale_factor_temp_coefficient"].version
    # idempotent: unchanged sources add no version
    compute_dut_service(session=session, dut_id=dut.id)
    again = results_repo.current_for_dut(session, dut_id=dut.id, dut_level_only=True)
    assert {r.version for r in again} == {version}
    v = {i.item: i for i in outcomes[-1].dut_verdict.items}  # type: ignore[union-attr]
    assert v["4.4.4"].verdict == "pass"
    assert v["4.4.4"].result_key in (
        "scale_factor_temp_variation_min",
        "scale_factor_temp_variation_max",
    )


def test_duplicate_results_are_refused() -> None:
    r = Result("arw", "4.4.20", "5.4.5.2", 0.1, "deg/sqrt(h)")
    _check_unique(RunAnalysis("static", (r, replace(r, qualifier="model_fit")), {}, "1"))
    with pytest.raises(ValueError, match="two results 'arw' without a qualifier"):
        _check_unique(RunAnalysis("static", (r, r), {}, "1"))


def test_new_measured_scale_factor_reanalyses_conversions(
    session: Session, settings: Settings, tmp_path: Path
) -> None:
    # a V-output part whose station states no scale factor: the static run is converted with
    # the datasheet aTYP 0.0066 V/(deg/s) until the DUT's own sweep measures aBASE
    model = GyroModel(part_number="SIM-S", manufacturer="Virtual", iec_category=2, output_kind="V")
    session.add(model)
    session.flush()
    dut = Dut(model_id=model.id, serial_number="SN-S")
    session.add_all(
        [
            dut,
            DatasheetLimit(
                model_id=model.id,
                item_code="4.4.2",
                typ=0.0066,
                unit="V/(deg/s)",
                effective_from=date(2025, 1, 1),
            ),
        ]
    )
    session.flush()

    def ingest(sim, name):  # type: ignore[no-untyped-def]
        meta = {k: v for k, v in sim.meta.items() if k != "scale_factor"}
        path = tmp_path / name
        write_run_csv(sim, path)
        run, _ = ingest_run(
            session=session, settings=settings, upload_path=path, filename=name, meta=meta
        )
        return run

    static = ingest(
        simulate("static", seed=31, dut="SN-S", warmup_s=10.0, data_length_s=120.0), "s.csv"
    )
    assert process_run(session=session, run_id=static.id).run.status == "analyzed"

    def bias_row():  # type: ignore[no-untyped-def]
        return next(
            r
            for r in results_repo.current_for_run(session, run_id=static.id)
            if r.key == "initial_bias_variation"
        )

    before = bias_row()
    assert before.inputs["conversion_scale_factor_source"] == "datasheet"
    assert before.inputs["conversion_scale_factor"] == 0.0066
    sweep = ingest(simulate("rate_sweep", seed=32, dut="SN-S"), "w.csv")
    out = process_run(session=session, run_id=sweep.id)
    assert out.reanalysed == (static.id,)
    after = bias_row()
    a = after.inputs["conversion_scale_factor"]
    assert after.inputs["conversion_scale_factor_source"] == "measured"
    assert a == pytest.approx(0.0067135, rel=1e-3)  # the sweep's aBASE (simulator truth)
    assert after.version == before.version + 1
    # the same output converted with the other scale factor: (25) in deg/s scales by
    # 0.0066 / a (a 1.7 % change, 0.004 deg/s here; the Earth-rate term of (24) is the only
    # part not scaled, and it is below 1e-4 deg/s of difference)
    assert (after.value or 0) == pytest.approx((before.value or 0) * 0.0066 / a, abs=1e-4)
    # processing the sweep again finds nothing stale
    assert process_run(session=session, run_id=sweep.id).reanalysed == ()


def test_deferred_dut_step_gives_the_same_results_once(
    session: Session, settings: Settings, tmp_path: Path
) -> None:
    """The analysis task's ``defer_dut``: while another run of the DUT is queued or being
    analysed, a run's unit of work stores its own results only; the last one computes the
    DUT-level results and judges once. DUT A gets its three sweeps (25, -40, 85 degC) queued
    together, as a lot's upload queues them; DUT B, same files, gets them one at a time (no
    deferral). Both end with the same DUT-level results and verdicts, A's in one version."""
    from sqlalchemy import select

    from gyroqual.persistence.models import ResultRow, VerdictRow

    duts = _over_temperature_duts(session, "SIM-D", "SN-DA", "SN-DB")

    def ingest(serial: str, i: int, temp: float) -> Run:
        sim = _sweep_at(temp, seed=40 + i)
        sim.meta["dut"] = serial
        path = tmp_path / f"{serial}_{i}.csv"
        write_run_csv(sim, path)
        run, _ = ingest_run(
            session=session, settings=settings, upload_path=path, filename=path.name, meta=sim.meta
        )
        return run

    temps = (25.0, -40.0, 85.0)
    a_runs = [ingest("SN-DA", i, t) for i, t in enumerate(temps)]
    for run in a_runs:
        lifecycle.transition(run, RunStatus.QUEUED)  # what the upload does (analyze on accept)
    session.flush()
    a_out = []
    for run in a_runs:
        lifecycle.transition(run, RunStatus.ANALYZING)  # what the task's claim does
        session.flush()
        a_out.append(process_run(session=session, run_id=run.id, defer_dut=True))
    b_out = [
        process_run(session=session, run_id=ingest("SN-DB", i, t).id, defer_dut=True)
        for i, t in enumerate(temps)
    ]
    assert [o.deferred for o in a_out] == [True, True, False]
    assert [o.dut_verdict is None for o in a_out] == [True, True, False]
    assert [o.deferred for o in b_out] == [False, False, False]  # nothing else was pending
    assert a_out[-1].dut_results == b_out[-1].dut_results == 3

    def dut_level(dut: Dut) -> list[ResultRow]:
        return list(
            session.scalars(
                select(ResultRow).where(ResultRow.dut_id == dut.id, ResultRow.run_id.is_(None))
            )
        )

    def verdicts(dut: Dut) -> list[VerdictRow]:
        return list(session.scalars(select(VerdictRow).where(VerdictRow.dut_id == dut.id)))

    a_rows, b_rows = dut_level(duts["SN-DA"]), dut_level(duts["SN-DB"])
    # A: computed once (one version, nothing superseded); B: after the 2nd and the 3rd sweep
    assert {(r.version, r.superseded_at) for r in a_rows} == {(1, None)}
    assert {r.version for r in b_rows} == {1, 2}
    b_current = {r.key: r for r in b_rows if r.superseded_at is None}
    assert {r.key: r.value for r in a_rows} == {k: r.value for k, r in b_current.items()}
    # A judged once: one verdict row an item, never superseded; the same verdicts as B's
    a_v, b_v = verdicts(duts["SN-DA"]), verdicts(duts["SN-DB"])
    assert all(v.superseded_at is None for v in a_v) and len(a_v) == len({v.item for v in a_v})
    b_now = [v for v in b_v if v.superseded_at is None]
    assert sorted((v.item, v.verdict, v.value) for v in a_v) == sorted(
        (v.item, v.verdict, v.value) for v in b_now
    )
    assert {v.item: v.verdict for v in a_v}["4.4.4"] == "pass"


def test_a_failed_run_judges_the_dut_its_batch_left_to_it(
    session: Session,
    session_factory: sessionmaker[Session],
    settings: Settings,
    tmp_path: Path,
) -> None:
    """Sweep A is stored while sweep B is queued, so A leaves the DUT step to B; B then ends
    failed outside ``process_run`` (an unexpected error, ``mark_failed``): the task's
    ``settle_after_failure`` judges the DUT, which would otherwise keep no verdict."""
    from sqlalchemy import select

    from gyroqual.domain import jobs
    from gyroqual.persistence.models import VerdictRow

    dut = _over_temperature_duts(session, "SIM-F", "SN-F")["SN-F"]
    runs = []
    for i, temp in enumerate((25.0, -40.0)):
        sim = _sweep_at(temp, seed=60 + i)
        sim.meta["dut"] = "SN-F"
        path = tmp_path / f"f_{i}.csv"
        write_run_csv(sim, path)
        run, _ = ingest_run(
            session=session, settings=settings, upload_path=path, filename=path.name, meta=sim.meta
        )
        runs.append(run)
    a, b = runs
    lifecycle.transition(a, RunStatus.ANALYZING)
    lifecycle.transition(b, RunStatus.QUEUED)
    session.flush()
    assert process_run(session=session, run_id=a.id, defer_dut=True).deferred

    def verdicts() -> list[VerdictRow]:
        return list(session.scalars(select(VerdictRow).where(VerdictRow.dut_id == dut.id)))

    assert verdicts() == []
    session.commit()  # a savepoint of the test's transaction: the factory's sessions see it
    jobs.mark_failed(session_factory, b.id, "RuntimeError: boom", jobs.new_error_id())
    jobs.settle_after_failure(session_factory, b.id, settings)
    judged = {v.item: v.verdict for v in verdicts()}
    # one temperature only (B failed): 4.4.4 has no DUT-level value to judge
    assert judged == {"4.4.4": "not_measured"}, judged
