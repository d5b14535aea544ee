"""DUT-level characteristics from several runs, and the per-run pipeline (issue 4 "Work flow").

:func:`compute_dut_service` computes the characteristics that need several runs of one DUT:
the scale factor variation with temperature and its coefficient (IEC 62047-20 5.1.3.3 (4),
5.1.3.4 (6)) from rate sweeps at several temperatures at VBASE, the ratiometric error
for scale factor (5.1.3.5 (7)) from rate sweeps at several supply voltages at TBASE, and
the linear g sensitivity (5.3.3.8) from the parallel and orthogonal tilt runs. The
sweeps used are the latest valid attempts; each sweep's temperature and supply are the means
of its ``temp`` and ``vdd`` channels (else its conditions). The results are stored DUT-level
(``run_id`` NULL), versioned; ``inputs`` name the source results (id and version), and an
unchanged source set adds nothing.

:func:`process_run` is the one function a task calls for an accepted run: analyse it, and
when it is a rate sweep (a new measured scale factor) re-analyse the DUT's runs that
converted their output with another scale factor; after a sweep or a tilt run recompute the
DUT-level results; then re-judge the DUT. Nothing here commits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import UTC, datetime
from typing import Any

import numpy as np
from sqlalchemy.orm import Session

from gyroqual.analysis.bias import combine_g_sensitivity
from gyroqual.analysis.procedures import ALGORITHM_VERSION
from gyroqual.analysis.results import Result
from gyroqual.analysis.scale_factor import scale_factor_over_temperature, scale_factor_ratiometric
from gyroqual.domain.analysis.judging import chosen_runs, judge_dut_service, result_of
from gyroqual.domain.analysis.service import (
    AnalyzeOutcome,
    PreparedAnalysis,
    analyze_run_service,
    jsonable,
    measured_scale_factor,
)
from gyroqual.domain.errors import NotFound
from gyroqual.domain.runs.data import read_channel
from gyroqual.domain.verdicts import DecisionRule, DutVerdict
from gyroqual.persistence.models import ResultRow, Run
from gyroqual.persistence.repositories import duts as duts_repo
from gyroqual.persistence.repositories import results as results_repo
from gyroqual.persistence.repositories import runs as runs_repo

#: A sweep is "at VBASE" / "at TBASE" within these tolerances (5.1.4: the chamber and the
#: supply hold their set points; the measured means scatter around them).
V_TOLERANCE_FRAC = 0.01
T_TOLERANCE_DEGC = 1.0


@dataclass(frozen=True)
class SweepPoint:
    """One rate sweep's scale factor with the temperature and supply it was measured at."""

    run_id: int
    result_id: int
    result_version: int
    scale_factor: float
    unit: str
    temp_degc: float | None
    supply_v: float | None
    t_base_degc: float | None
    v_base_v: float | None
    normalised: bool
    """True when the sweep normalised the output ratiometrically (18)(19)."""


def _mean(session: Session, run_id: int, name: str) -> float | None:
    values = read_channel(session, run_id, name)
    values = values[np.isfinite(values)]
    return float(values.mean()) if values.size else None


def sweep_points(session: Session, *, dut_id: int) -> list[SweepPoint]:
    """The scale factor of each latest valid rate-sweep attempt of a DUT."""
    runs, _ = runs_repo.list_runs(session, dut_id=dut_id, kind="rate_sweep", limit=100_000)
    out = []
    for run in sorted(chosen_runs(runs), key=lambda r: r.id):
        sf = next(
            (
                r
                for r in results_repo.current_for_run(session, run_id=run.id)
                if r.key == "scale_factor" and r.status == "ok" and r.value is not None
            ),
            None,
        )
        if sf is None or sf.value is None:
            continue
        cond: dict[str, Any] = run.conditions or {}
        temp = _mean(session, run.id, "temp")
        if temp is None:
            temp = cond.get("ambient_temp_degc", cond.get("t_base_degc"))
        supply = _mean(session, run.id, "vdd")
        if supply is None:
            supply = cond.get("nominal_supply_v", cond.get("v_base_v"))
        norm = str((sf.inputs or {}).get("ratiometric_normalisation", "")).startswith("y = yRAW")
        out.append(
            SweepPoint(
                run_id=run.id,
                result_id=sf.id,
                result_version=sf.version,
                scale_factor=float(sf.value),
                unit=sf.unit,
                temp_degc=None if temp is None else float(temp),
                supply_v=None if supply is None else float(supply),
                t_base_degc=cond.get("t_base_degc"),
                v_base_v=cond.get("v_base_v"),
                normalised=norm,
            )
        )
    return out


def _near(value: float | None, ref: float | None, tol: float) -> bool:
    return value is not None and ref is not None and abs(value - ref) <= tol


def dut_level_results(points: list[SweepPoint]) -> tuple[list[Result], list[SweepPoint]]:
    """The multi-run results computable from ``points`` and the points they used."""
    if not points:
        return [], []
    t_base = next((p.t_base_degc for p in points if p.t_base_degc is not None), 25.0)
    v_base = next((p.v_base_v for p in points if p.v_base_v is not None), None)

    def at_v_base(p: SweepPoint) -> bool:
        return (
            v_base is None
            or p.supply_v is None
            or _near(p.supply_v, v_base, v_base * V_TOLERANCE_FRAC)
        )

    def at_t_base(p: SweepPoint) -> bool:
        return p.temp_degc is None or _near(p.temp_degc, t_base, T_TOLERANCE_DEGC)

    base = [p for p in points if at_v_base(p) and at_t_base(p)]
    if not base:
        return [], []
    a_base_pt = min(base, key=lambda p: abs((p.temp_degc or t_base) - t_base))
    out: list[Result] = []
    used: dict[int, SweepPoint] = {}
    over_t = [p for p in points if at_v_base(p) and p.temp_degc is not None]
    temps = sorted({round(p.temp_degc or 0.0, 1) for p in over_t})
    if len(temps) >= 2:
        out.extend(
            scale_factor_over_temperature(
                temperatures_degc=[p.temp_degc or 0.0 for p in over_t],
                scale_factors=[p.scale_factor for p in over_t],
                a_base=a_base_pt.scale_factor,
                t_base_degc=t_base,
            )
        )
        used.update({p.run_id: p for p in over_t})
    over_v = [p for p in points if at_t_base(p) and p.supply_v is not None]
    volts = sorted({round(p.supply_v or 0.0, 3) for p in over_v})
    if len(volts) >= 2 and v_base is not None:
        raw = [
            # (18): a normalised sweep measured a_norm = a_raw VBASE / V; (7) needs a_raw
            p.scale_factor * (p.supply_v or v_base) / v_base if p.normalised else p.scale_factor
            for p in over_v
        ]
        out.extend(
            scale_factor_ratiometric(
                voltages_v=[p.supply_v or v_base for p in over_v],
                scale_factors=raw,
                a_base=a_base_pt.scale_factor,
                v_base_v=v_base,
            )
        )
        used.update({p.run_id: p for p in over_v})
    if out:
        used[a_base_pt.run_id] = a_base_pt
    return out, sorted(used.values(), key=lambda p: p.run_id)


def g_sensitivity(session: Session, *, dut_id: int) -> tuple[Result | None, list[dict[str, int]]]:
    """``g_sensitivity`` (4.4.16, 5.3.3.8) from the DUT's latest parallel and orthogonal
    tilt runs (``bias.combine_g_sensitivity``: the greater magnitude; inconclusive, with the
    other as a lower bound, when one orientation is missing); None without any tilt result."""
    runs, _ = runs_repo.list_runs(session, dut_id=dut_id, kind="tilt", limit=100_000)
    found: dict[str, ResultRow] = {}
    for run in sorted(chosen_runs(runs), key=lambda r: r.id):
        for r in results_repo.current_for_run(session, run_id=run.id):
            if r.key in ("g_sensitivity_parallel", "g_sensitivity_orthogonal"):
                found[r.key] = r
    if not found:
        return None, []
    par, orth = found.get("g_sensitivity_parallel"), found.get("g_sensitivity_orthogonal")
    res = combine_g_sensitivity(
        parallel=None if par is None else result_of(par),
        orthogonal=None if orth is None else result_of(orth),
    )
    srcs = [
        {"run_id": int(r.run_id or 0), "result_id": r.id, "version": r.version}
        for r in found.values()
    ]
    return res, srcs


def compute_dut_service(
    *, session: Session, dut_id: int, now: datetime | None = None
) -> list[ResultRow]:
    """Compute and store the DUT-level results (see module doc); the current rows.

    Raises
    ------
    NotFound
        No such DUT.
    """
    if duts_repo.get(session, dut_id) is None:
        raise NotFound(f"DUT {dut_id} not found", field="dut_id")
    results, used = dut_level_results(sweep_points(session, dut_id=dut_id))
    sources = [
        {"run_id": p.run_id, "result_id": p.result_id, "version": p.result_version} for p in used
    ]
    g, g_sources = g_sensitivity(session, dut_id=dut_id)
    if g is not None:
        results.append(g)
        sources += g_sources
    current = list(results_repo.current_for_dut(session, dut_id=dut_id, dut_level_only=True))
    if (
        current
        and all((r.inputs or {}).get("sources") == sources for r in current)
        and all(r.algorithm_version == ALGORITHM_VERSION for r in current)
        and {r.key for r in current} == {r.key for r in results}
    ):
        return current
    if not results and not current:
        return []
    at = now or datetime.now(UTC)
    results_repo.supersede(session, ids=[r.id for r in current], at=at)
    version = results_repo.max_version(session, dut_id=dut_id, run_id=None) + 1
    rows = [
        ResultRow(
            dut_id=dut_id,
            run_id=None,
            key=r.key,
            item=r.item,
            clause=r.clause,
            qualifier=r.qualifier or "",
            value=None if r.value is None or not math.isfinite(r.value) else float(r.value),
            unit=r.unit,
            uncertainty=r.uncertainty,
            status=r.status,
            reason=r.reason,
            inputs=jsonable({**dict(r.inputs), "sources": sources}),
            algorithm_version=ALGORITHM_VERSION,
            version=version,
        )
        for r in results
    ]
    return list(results_repo.add_all(session, rows))


@dataclass(frozen=True)
class ProcessOutcome:
    """What :func:`process_run` did for one accepted run."""

    run: AnalyzeOutcome
    reanalysed: tuple[int, ...]
    dut_results: int
    dut_verdict: DutVerdict | None


def _stale_conversions(session: Session, *, dut_id: int, exclude: int) -> list[Run]:
    """Runs of the DUT whose results converted output with a scale factor other than the
    DUT's current measured one (source ``datasheet``, or ``measured`` with another value)."""
    runs, _ = runs_repo.list_runs(session, dut_id=dut_id, limit=100_000)
    stale = []
    for run in runs:
        if run.id == exclude or run.status != "analyzed" or run.output_unit == "dps":
            continue
        if run.scale_factor:  # the station stated the scale factor: it is used as given
            continue
        sf = measured_scale_factor(session, dut_id=dut_id, output_unit=run.output_unit)
        if sf is None:
            continue
        for r in results_repo.current_for_run(session, run_id=run.id):
            src = (r.inputs or {}).get("conversion_scale_factor_source")
            used = (r.inputs or {}).get("conversion_scale_factor")
            if src == "datasheet" or (src == "measured" and used != sf):
                stale.append(run)
                break
    return stale


def process_run(
    *,
    session: Session,
    run_id: int,
    rule: DecisionRule = "simple",
    force: bool = False,
    now: datetime | None = None,
    reason: str | None = None,
    prepared: PreparedAnalysis | None = None,
) -> ProcessOutcome:
    """Analyse an accepted run (``prepared``: its analysis computed already; ``reason``: a
    re-analysis's), update what depends on it and re-judge its DUT."""
    outcome = analyze_run_service(
        session=session, run_id=run_id, force=force, now=now, reason=reason, prepared=prepared
    )
    run = runs_repo.get(session, run_id)
    assert run is not None
    reanalysed: list[int] = []
    n_dut = 0
    if outcome.status == "analyzed" and run.kind == "rate_sweep":
        for other in _stale_conversions(session, dut_id=run.dut_id, exclude=run.id):
            analyze_run_service(session=session, run_id=other.id, force=True, now=now)
            reanalysed.append(other.id)
    if outcome.status == "analyzed" and run.kind in ("rate_sweep", "tilt"):
        n_dut = len(compute_dut_service(session=session, dut_id=run.dut_id, now=now))
    verdict = judge_dut_service(session=session, dut_id=run.dut_id, rule=rule, now=now)
    return ProcessOutcome(outcome, tuple(reanalysed), n_dut, verdict)
