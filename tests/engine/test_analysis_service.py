"""Stored run -> versioned results -> verdicts, on PostgreSQL and SQLite.

A rate sweep of the virtual gyro (simulate, default industrial analogue part, seeded) is
ingested through the run service, analysed by ``analyze_run_service`` and judged by
``judge_dut_service``; every expected verdict follows from the simulator's known truth
against the limit set here, with the margin stated.
"""

from __future__ import annotations

from datetime import UTC, date, datetime, timedelta
from pathlib import Path

import numpy as np
import pytest
from sqlalchemy.orm import Session

from gyroqual.domain.analysis.judging import (
    chosen_runs,
    dut_verdict,
    judge_dut_service,
    lot_summary_service,
)
from gyroqual.domain.analysis.schemas import DutVerdictOut, LotSummaryOut, ResultOut, VerdictOut
from gyroqual.domain.analysis.service import analyze_run_service
from gyroqual.domain.errors import NotFound
from gyroqual.domain.figures.service import figures_for_run, series_from_json
from gyroqual.domain.runs.service import ingest_run
from gyroqual.persistence.models import DatasheetLimit, Dut, GyroModel, Lot, Run
from gyroqual.persistence.repositories import results as results_repo
from gyroqual.persistence.repositories import verdicts as verdicts_repo
from gyroqual.settings import Settings
from gyroqual.simulate.procedures import simulate

SWEEP = simulate("rate_sweep", seed=7, dut="SN-0001")


def _csv(tmp: Path, run: object, name: str) -> Path:
    ch = run.channels  # type: ignore[attr-defined]
    cols = list(ch)
    data = np.column_stack([ch[c] for c in cols])
    path = tmp / name
    np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.17g")
    return path


def _bench(session: Session, lim_3: tuple[float, float]) -> tuple[GyroModel, Dut, Lot]:
    model = GyroModel(part_number="SIM-A", manufacturer="Virtual", iec_category=2, output_kind="V")
    session.add(model)
    session.flush()
    lot = Lot(model_id=model.id, lot_code="L-SIM", size=2)
    session.add(lot)
    session.flush()
    dut = Dut(model_id=model.id, lot_id=lot.id, serial_number="SN-0001")
    lin_truth = SWEEP.truth["linearity_error_max"]["value"]
    d = date(2025, 1, 1)
    session.add_all(
        [
            dut,
            DatasheetLimit(
                model_id=model.id, item_code="4.4.2", typ=0.0066, unit="V/(deg/s)", effective_from=d
            ),
            DatasheetLimit(
                model_id=model.id,
                item_code="4.4.3",
                min=lim_3[0],
                max=lim_3[1],
                unit="%",
                effective_from=d,
            ),
            # linearity limit at twice the true worst error: passes whatever the noise
            DatasheetLimit(
                model_id=model.id,
                item_code="4.4.6",
                max=2 * lin_truth,
                unit="%",
                definition="pct_full_scale",
                effective_from=d,
            ),
            # a Table 2 statement: no verdict is asked of it
            DatasheetLimit(
                model_id=model.id, item_code="4.2.8", max=2000, unit="deg/s", effective_from=d
            ),
        ]
    )
    session.flush()
    return model, dut, lot


def _ingest(session: Session, settings: Settings, tmp_path: Path, run: object, name: str) -> Run:
    created, _ = ingest_run(
        session=session,
        settings=settings,
        upload_path=_csv(tmp_path, run, name),
        filename=name,
        meta=run.meta,  # type: ignore[attr-defined]
    )
    return created


def test_truth_of_the_sweep() -> None:
    # aBASE 0.0067 against aTYP 0.0066 V/(deg/s): (0.0067 - 0.0066) / 0.0066 = +1.52 %; the
    # cubic nonlinearity steepens the fitted slope to +1.72 %. The tests below judge it
    # against +/-1 % (fail) and +/-2.5 % (pass); the measured slope is within 0.1 % of the
    # noise-free one (0.0017 percentage points), far inside both margins.
    v = SWEEP.truth["initial_scale_factor_variation"]["value"]
    assert 1.6 < v < 1.8


def test_analyze_store_version_and_judge(
    session: Session, settings: Settings, tmp_path: Path
) -> None:
    _, dut, lot = _bench(session, (-1.0, 1.0))  # +1.72 % is outside +/-1 %: 4.4.3 fails
    run = _ingest(session, settings, tmp_path, SWEEP, "sweep.csv")
    out = analyze_run_service(session=session, run_id=run.id)
    assert (out.status, out.version, out.reused) == ("analyzed", 1, False), out.error
    assert run.status == "analyzed"
    rows = results_repo.current_for_run(session, run_id=run.id)
    keys = {r.key for r in rows}
    assert {"scale_factor", "linearity_error_max", "initial_scale_factor_variation"} <= keys
    sf = next(r for r in rows if r.key == "scale_factor")
    # noise on 11 step means of 800 samples: the slope is within 0.1 % of the noise-free fit
    assert sf.value == pytest.approx(SWEEP.truth["scale_factor"]["value"], rel=1e-3)
    assert sf.inputs["conversion_scale_factor_source"] == "meta"
    assert [s.name for s in results_repo.current_series(session, run_id=run.id)] == ["sweep"]

    # idempotent: the same algorithm version leaves one result set
    again = analyze_run_service(session=session, run_id=run.id)
    assert again.reused and again.version == 1
    assert len(results_repo.history_for_run(session, run_id=run.id)) == len(rows)
    # forced re-analysis adds version 2 and supersedes version 1
    forced = analyze_run_service(session=session, run_id=run.id, force=True)
    assert forced.version == 2 and not forced.reused
    hist = results_repo.history_for_run(session, run_id=run.id)
    assert len(hist) == 2 * len(rows)
    assert all(r.superseded_at is not None for r in hist if r.version == 1)
    assert {r.version for r in results_repo.current_for_run(session, run_id=run.id)} == {2}

    # results of an older algorithm version are re-analysed without force: version 3
    for r in results_repo.current_for_run(session, run_id=run.id):
        r.algorithm_version = "0.9"
    session.flush()
    newer = analyze_run_service(session=session, run_id=run.id)
    assert (newer.version, newer.reused) == (3, False)

    verdict = judge_dut_service(session=session, dut_id=dut.id)
    by_item = {v.item: v for v in verdict.items}
    assert set(by_item) == {"4.4.2", "4.4.3", "4.4.6"}  # 4.2.8 is a datasheet statement
    assert by_item["4.4.3"].verdict == "fail"
    assert by_item["4.4.6"].verdict == "pass"
    assert by_item["4.4.2"].verdict == "pass" and "no acceptance limit" in by_item["4.4.2"].reason
    assert verdict.verdict == "fail"
    # mandatory for category 2 and not measured by a sweep: bias, band, temperature items
    assert any("4.4.10" in r for r in verdict.reasons)
    stored = {v.item: v for v in verdicts_repo.current_for_dut(session, dut_id=dut.id)}
    assert stored["4.4.3"].verdict == "fail" and stored["4.4.3"].limit_version == 1
    judged = results_repo.get(session, stored["4.4.3"].result_id or 0)
    assert judged is not None and judged.version == 3  # the verdict names the version it used
    # re-judging unchanged data adds no verdict row
    judge_dut_service(session=session, dut_id=dut.id)
    assert len(verdicts_repo.history_for_item(session, dut_id=dut.id, item="4.4.3")) == 1
    # the guarded rule is a different judgement: a new row, the old one superseded
    judge_dut_service(session=session, dut_id=dut.id, rule="guarded")
    hist3 = verdicts_repo.history_for_item(session, dut_id=dut.id, item="4.4.3")
    assert len(hist3) == 2 and hist3[0].superseded_at is not None
    assert hist3[1].decision_rule == "guarded"

    figs = figures_for_run(session=session, run_id=run.id)
    assert list(figs) == ["sweep"]
    roles = [t["meta"]["role"] for t in figs["sweep"]["data"]]
    # the model's 4.4.6 limit as +/- lines on the residual panel, the judged value marked
    assert roles == ["points", "fit", "cw", "ccw", "residuals", "limit", "limit", "value"]
    # the 11 step means of the sweep, and the fitted slope of version 2 in the legend
    assert len(figs["sweep"]["data"][0]["x"]) == 11
    sf2 = next(
        r for r in results_repo.current_for_run(session, run_id=run.id) if r.key == "scale_factor"
    )
    assert f"{sf2.value:.6g}" in figs["sweep"]["data"][1]["name"]

    summary = lot_summary_service(session=session, lot_id=lot.id)
    assert (summary.n_duts, summary.n_fail, summary.final_yield) == (1, 1, 0.0)
    # the API shapes read the domain objects and rows as they are
    out_summary = LotSummaryOut.model_validate(summary)
    assert out_summary.items["4.4.3"].worst_dut == dut.id
    out_verdict = DutVerdictOut.model_validate(verdict)
    assert out_verdict.verdict == "fail" and {i.item for i in out_verdict.items} == set(by_item)
    assert VerdictOut.model_validate(stored["4.4.3"]).limit_version == 1
    assert ResultOut.model_validate(sf2).version == 3
    st = summary.items["4.4.3"]
    assert st.n == 1 and st.mean == pytest.approx(by_item["4.4.3"].value)


def test_limit_change_rejudges(session: Session, settings: Settings, tmp_path: Path) -> None:
    model, dut, _ = _bench(session, (-1.0, 1.0))
    run = _ingest(session, settings, tmp_path, SWEEP, "sweep.csv")
    analyze_run_service(session=session, run_id=run.id)
    assert dut_verdict(session=session, dut_id=dut.id).verdict == "fail"
    judge_dut_service(session=session, dut_id=dut.id)
    # the vendor widens 4.4.3 to +/-2.5 % (version 2): +1.72 % now passes
    old = next(
        lim for lim in session.query(DatasheetLimit).filter_by(model_id=model.id, item_code="4.4.3")
    )
    old.superseded_at = datetime.now(UTC) - timedelta(seconds=1)
    session.add(
        DatasheetLimit(
            model_id=model.id,
            item_code="4.4.3",
            min=-2.5,
            max=2.5,
            unit="%",
            version=2,
            effective_from=date(2026, 1, 1),
        )
    )
    session.flush()
    v = judge_dut_service(session=session, dut_id=dut.id)
    assert {i.item: i.verdict for i in v.items}["4.4.3"] == "pass"
    (cur,) = [r for r in verdicts_repo.current_for_dut(session, dut_id=dut.id) if r.item == "4.4.3"]
    assert cur.limit_version == 2


def test_retest_latest_attempt_and_first_pass_yield(
    session: Session, settings: Settings, tmp_path: Path
) -> None:
    _, dut, lot = _bench(session, (-2.5, 2.5))
    # attempt 1: aBASE 0.0068, (0.0068 - 0.0066) / 0.0066 = +3.0 % (+3.2 % with the cubic term)
    # fails +/-2.5 %; attempt 2 (the retest, +1.72 %) passes
    from dataclasses import replace

    from gyroqual.simulate.model import GyroParams

    bad = simulate(
        "rate_sweep",
        seed=8,
        dut="SN-0001",
        params=replace(GyroParams(), scale_factor_out_per_dps=0.0068),
    )
    assert bad.truth["initial_scale_factor_variation"]["value"] > 2.5
    r1 = _ingest(session, settings, tmp_path, bad, "a1.csv")
    retest = dict(SWEEP.meta, attempt_reason="table encoder re-seated")
    r2, _ = ingest_run(
        session=session,
        settings=settings,
        upload_path=_csv(tmp_path, SWEEP, "a2.csv"),
        filename="a2.csv",
        meta=retest,
    )
    assert (r1.attempt, r2.attempt) == (1, 2)
    for r in (r1, r2):
        assert analyze_run_service(session=session, run_id=r.id).status == "analyzed"
    assert [r.id for r in chosen_runs([r1, r2])] == [r2.id]
    assert [r.id for r in chosen_runs([r1, r2], "first")] == [r1.id]
    latest = {i.item: i.verdict for i in judge_dut_service(session=session, dut_id=dut.id).items}
    first = {
        i.item: i.verdict
        for i in dut_verdict(session=session, dut_id=dut.id, attempts="first").items
    }
    assert (latest["4.4.3"], first["4.4.3"]) == ("pass", "fail")
    # the DUT stays incomplete (mandatory category-2 items not measured) on both attempts;
    # earlier attempts stay stored
    assert len(results_repo.current_for_run(session, run_id=r1.id)) > 0
    s = lot_summary_service(session=session, lot_id=lot.id)
    assert s.n_duts == 1 and s.first_pass_yield == 0.0


def test_failed_analysis_is_stored_not_raised(
    session: Session, settings: Settings, tmp_path: Path
) -> None:
    _bench(session, (-1.0, 1.0))
    run = _ingest(session, settings, tmp_path, SWEEP, "sweep.csv")
    # conditions the analysis rejects (a negative settle time, Conditions.__post_init__)
    run.conditions = {**run.conditions, "settle_time_s": -1.0}
    session.flush()
    out = analyze_run_service(session=session, run_id=run.id)
    assert out.status == "failed" and "settle_time_s" in (out.error or "")
    assert run.status == "failed" and "settle_time_s" in (run.error_message or "")
    assert results_repo.current_for_run(session, run_id=run.id) == []
    with pytest.raises(NotFound):
        analyze_run_service(session=session, run_id=10**9)
    with pytest.raises(NotFound):
        figures_for_run(session=session, run_id=10**9)


def test_series_json_round_trip() -> None:
    series = {"name": "x", "columns": {"a": [1.0, None]}, "units": {"a": "s"}, "meta": {}}
    s = series_from_json(series)
    assert np.isnan(s.columns["a"][1]) and s.to_json() == series


def test_static_run_noise_verdicts_and_allan_figure(
    session: Session, settings: Settings, tmp_path: Path
) -> None:
    # 60 s warm-up then 600 s at 100 Hz of the default virtual gyro: N = 0.15 deg/sqrt(h),
    # one-sided noise density sqrt(2) N / 60 = 0.0035355 (deg/s)/sqrt(Hz) (5.4.5.1, standard notes 5;
    # the simulator's truth with its filter is 0.003585)
    model, dut, _ = _bench(session, (-1.0, 1.0))
    d = date(2025, 1, 1)
    session.add_all(
        [
            DatasheetLimit(
                model_id=model.id,
                item_code="4.4.20",
                max=0.2,
                unit="deg/sqrt(h)",
                definition="allan_tau1",
                effective_from=d,
            ),
            DatasheetLimit(
                model_id=model.id,
                item_code="4.4.18",
                max=4.0,
                unit="(mdeg/s)/sqrt(Hz)",
                definition="noise_density",
                effective_from=d,
            ),
            DatasheetLimit(
                model_id=model.id,
                item_code="4.4.21",
                max=10.0,
                unit="deg/h",
                definition="allan_min_over_0664",
                effective_from=d,
            ),
        ]
    )
    session.flush()
    static = simulate("static", seed=11, dut="SN-0001", warmup_s=60.0, data_length_s=600.0)
    assert static.truth["arw"]["value"][""] == 0.15
    run = _ingest(session, settings, tmp_path, static, "static.csv")
    out = analyze_run_service(session=session, run_id=run.id)
    assert out.status == "analyzed", out.error
    v = {i.item: i for i in judge_dut_service(session=session, dut_id=dut.id).items}
    # ARW: the IEC reading (not the model fit) within 10 % of 0.15 on 600 s, below 0.2
    assert v["4.4.20"].verdict == "pass" and v["4.4.20"].result_qualifier is None
    assert v["4.4.20"].value == pytest.approx(0.15, rel=0.1)
    # density 0.003585 (deg/s)/sqrt(Hz) = 3.585 (mdeg/s)/sqrt(Hz) < 4.0
    assert v["4.4.18"].verdict == "pass" and v["4.4.18"].result_key == "noise_density"
    assert v["4.4.18"].value == pytest.approx(3.585, rel=0.05)
    # bias instability: whatever the record supports, the verdict carries the result's state
    bi = next(
        r
        for r in results_repo.current_for_run(session, run_id=run.id)
        if r.key == "bias_instability" and r.qualifier == ""
    )
    if bi.status == "inconclusive":
        assert v["4.4.21"].verdict == "inconclusive" and (bi.reason or "") in v["4.4.21"].reason
    else:
        assert v["4.4.21"].verdict == ("pass" if (bi.value or 0) <= 10.0 else "fail")
    figs = figures_for_run(session=session, run_id=run.id)
    assert set(figs) == {"allan", "psd"}
    allan = figs["allan"]
    assert allan["layout"]["xaxis"]["type"] == "log" and allan["layout"]["yaxis"]["type"] == "log"
    text = " | ".join(a["text"] for a in allan["layout"]["annotations"])
    assert f"N = {v['4.4.20'].value:.4g} deg/sqrt(h)" in text
    roles = [t["meta"]["role"] for t in allan["data"]]
    assert "confidence_band" in roles and roles.count("limit") == 2
