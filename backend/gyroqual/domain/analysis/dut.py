"""DUT-level characteristics from several runs, and the per-run pipeline.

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
DUT-level results; then re-judge the DUT (:func:`settle_dut`, one read of the DUT's runs and
results for both). It locks the DUT's row first, so two runs of one DUT are stored and judged
one after the other; the task leaves the DUT step to a run of the DUT still queued or being
analysed (``defer_dut``), which judges the DUT once the batch is through. Nothing here
commits.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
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
from gyroqual.domain.cpu import phase
from gyroqual.domain.errors import NotFound
from gyroqual.domain.lifecycle import RunStatus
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
    scale_factor_u: float | None = None
    """The sweep slope's standard uncertainty (:func:`_slope_u`), same unit."""


#: The run kinds whose results feed :func:`compute_dut_service`.
DUT_LEVEL_KINDS = ("rate_sweep", "tilt")

#: Means of stored channels by run (id, file SHA-256, creation time) and channel: a run's
#: channels never change once stored (a re-upload is another run), so a worker computes each
#: sweep's mean temperature and supply once, not at every DUT-level computation of its DUT.
_MEANS: dict[tuple[int, str, str, str], float | None] = {}
_MEANS_MAX = 4096


def _mean(session: Session, run: Run, name: str) -> float | None:
    key = (run.id, run.sha256, str(run.created_at), name)
    if key in _MEANS:
        return _MEANS[key]
    values = read_channel(session, run.id, name)
    values = values[np.isfinite(values)]
    mean = float(values.mean()) if values.size else None
    if len(_MEANS) >= _MEANS_MAX:
        _MEANS.clear()
    _MEANS[key] = mean
    return mean


@dataclass(frozen=True)
class DutRows:
    """A DUT's runs and current results, read once for a DUT-level computation and judging."""

    runs: Sequence[Run]
    current: Sequence[ResultRow]

    def of_run(self, run_id: int) -> list[ResultRow]:
        """The current result set of one run (as ``results_repo.current_for_run`` orders it)."""
        return [r for r in self.current if r.run_id == run_id]

    def runs_of(self, kind: str) -> list[Run]:
        return [r for r in self.runs if r.kind == kind]


def dut_rows(session: Session, *, dut_id: int) -> DutRows:
    """Every run and current result of a DUT (two queries)."""
    runs = runs_repo.for_duts(session, dut_ids=[dut_id])
    return DutRows(runs, results_repo.current_for_dut(session, dut_id=dut_id))


def sweep_points(session: Session, *, dut_id: int, rows: DutRows | None = None) -> list[SweepPoint]:
    """The scale factor of each latest valid rate-sweep attempt of a DUT (``rows``: its runs
    and current results, read already)."""
    rows = rows or dut_rows(session, dut_id=dut_id)
    out = []
    for run in sorted(chosen_runs(rows.runs_of("rate_sweep")), key=lambda r: r.id):
        sf = next(
            (
                r
                for r in rows.of_run(run.id)
                if r.key == "scale_factor" and r.status == "ok" and r.value is not None
            ),
            None,
        )
        if sf is None or sf.value is None:
            continue
        cond: dict[str, Any] = run.conditions or {}
        temp = _mean(session, run, "temp")
        if temp is None:
            temp = cond.get("ambient_temp_degc", cond.get("t_base_degc"))
        supply = _mean(session, run, "vdd")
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
                scale_factor_u=_slope_u(sf),
                temp_degc=None if temp is None else float(temp),
                supply_v=None if supply is None else float(supply),
                t_base_degc=cond.get("t_base_degc"),
                v_base_v=cond.get("v_base_v"),
                normalised=norm,
            )
        )
    return out


def _slope_u(sf: ResultRow) -> float | None:
    """The sweep slope's uncertainty from its step noise (``slope_u_step_noise``, 5.1.3.1),
    else its OLS standard error: the lack of fit in the latter is the device's nonlinearity,
    common to every sweep of the DUT, which cancels in the ratios of 5.1.3.3 and 5.1.3.5."""
    u = (sf.inputs or {}).get("slope_u_step_noise", sf.uncertainty)
    return None if u is None else float(u)


def _near(value: float | None, ref: float | None, tol: float) -> bool:
    return value is not None and ref is not None and abs(value - ref) <= tol


def _index_of(points: list[SweepPoint], point: SweepPoint) -> int | None:
    return next((i for i, p in enumerate(points) if p.run_id == point.run_id), None)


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
                scale_factor_uncertainties=[p.scale_factor_u for p in over_t],
                a_base_uncertainty=a_base_pt.scale_factor_u,
                a_base_index=_index_of(over_t, a_base_pt),
            )
        )
        used.update({p.run_id: p for p in over_t})
    over_v = [p for p in points if at_t_base(p) and p.supply_v is not None]
    volts = sorted({round(p.supply_v or 0.0, 3) for p in over_v})
    if len(volts) >= 2 and v_base is not None:
        scale = [(p.supply_v or v_base) / v_base if p.normalised else 1.0 for p in over_v]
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
                scale_factor_uncertainties=[
                    None if p.scale_factor_u is None else p.scale_factor_u * k
                    for p, k in zip(over_v, scale, strict=True)
                ],
                a_base_uncertainty=a_base_pt.scale_factor_u,
                a_base_index=_index_of(over_v, a_base_pt),
            )
        )
        used.update({p.run_id: p for p in over_v})
    if out:
        used[a_base_pt.run_id] = a_base_pt
    return out, sorted(used.values(), key=lambda p: p.run_id)


def g_sensitivity(
    session: Session, *, dut_id: int, rows: DutRows | None = None
) -> tuple[Result | None, list[dict[str, int]]]:
    """``g_sensitivity`` (4.4.16, 5.3.3.8) from the DUT's latest parallel and orthogonal
    tilt runs (``bias.combine_g_sensitivity``: the greater magnitude; inconclusive, with the
    other as a lower bound, when one orientation is missing); None without any tilt result."""
    rows = rows or dut_rows(session, dut_id=dut_id)
    found: dict[str, ResultRow] = {}
    for run in sorted(chosen_runs(rows.runs_of("tilt")), key=lambda r: r.id):
        for r in rows.of_run(run.id):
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
    *, session: Session, dut_id: int, now: datetime | None = None, read: DutRows | None = None
) -> list[ResultRow]:
    """Compute and store the DUT-level results (see module doc); the current rows.
    ``read``: the DUT's runs and current results, read already in this transaction.

    Raises
    ------
    NotFound
        No such DUT.
    """
    if duts_repo.get(session, dut_id) is None:
        raise NotFound(f"DUT {dut_id} not found", field="dut_id")
    read = read or dut_rows(session, dut_id=dut_id)
    results, used = dut_level_results(sweep_points(session, dut_id=dut_id, rows=read))
    sources = [
        {"run_id": p.run_id, "result_id": p.result_id, "version": p.result_version} for p in used
    ]
    g, g_sources = g_sensitivity(session, dut_id=dut_id, rows=read)
    if g is not None:
        results.append(g)
        sources += g_sources
    current = [r for r in read.current if r.run_id is None]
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
    deferred: bool = False
    """True when the DUT-level results and verdicts were left to a run of the DUT still
    queued or being analysed (``defer_dut``): its own unit of work updates them."""


def _stale_conversions(session: Session, *, dut_id: int, exclude: int) -> list[Run]:
    """Runs of the DUT whose results converted output with a scale factor other than the
    DUT's current measured one (source ``datasheet``, or ``measured`` with another value)."""
    runs, _ = runs_repo.list_runs(session, dut_id=dut_id, limit=100_000)
    stale = []
    measured: dict[str, float | None] = {}  # by output unit: one lookup each, not one a run
    for run in runs:
        if run.id == exclude or run.status != RunStatus.ANALYZED or run.output_unit == "dps":
            continue
        if run.scale_factor:  # the station stated the scale factor: it is used as given
            continue
        if run.output_unit not in measured:
            measured[run.output_unit] = measured_scale_factor(
                session, dut_id=dut_id, output_unit=run.output_unit
            )
        sf = measured[run.output_unit]
        if sf is None:
            continue
        for r in results_repo.current_for_run(session, run_id=run.id):
            src = (r.inputs or {}).get("conversion_scale_factor_source")
            used = (r.inputs or {}).get("conversion_scale_factor")
            if src == "datasheet" or (src == "measured" and used != sf):
                stale.append(run)
                break
    return stale


def settle_dut(
    *,
    session: Session,
    dut_id: int,
    rule: DecisionRule = "simple",
    now: datetime | None = None,
    compute: bool = True,
    rows: DutRows | None = None,
) -> tuple[int, DutVerdict]:
    """Update the DUT-level results (``compute``) and re-judge DUT ``dut_id``, reading its
    runs and current results once for both (``rows``: read already); the number of current
    DUT-level results and the DUT verdict."""
    rows = rows or dut_rows(session, dut_id=dut_id)
    n_dut = 0
    if compute:
        with phase("dut"):
            before = {r.id for r in rows.current if r.run_id is None}
            dut_level = compute_dut_service(session=session, dut_id=dut_id, now=now, read=rows)
            n_dut = len(dut_level)
            if {r.id for r in dut_level} != before:  # a new version: judge what is current now
                rows = DutRows(rows.runs, results_repo.current_for_dut(session, dut_id=dut_id))
    with phase("judge"):
        verdict = judge_dut_service(
            session=session, dut_id=dut_id, rule=rule, now=now, runs=rows.runs, results=rows.current
        )
    return n_dut, verdict


def settle_dut_if_idle(
    *, session: Session, dut_id: int, rule: DecisionRule = "simple", now: datetime | None = None
) -> DutVerdict | None:
    """:func:`settle_dut` under the DUT's lock, unless a run of the DUT is still queued or
    being analysed (it settles the DUT itself); None then. For a run whose analysis ended
    without :func:`process_run` (an unexpected error, the run marked failed)."""
    duts_repo.lock(session, dut_id)
    if runs_repo.pending_ids(session, dut_id=dut_id):
        return None
    return settle_dut(session=session, dut_id=dut_id, rule=rule, now=now)[1]


def process_run(
    *,
    session: Session,
    run_id: int,
    rule: DecisionRule = "simple",
    force: bool = False,
    now: datetime | None = None,
    reason: str | None = None,
    prepared: PreparedAnalysis | None = None,
    defer_dut: bool = False,
    dut_step: bool = True,
) -> ProcessOutcome:
    """Analyse an accepted run (``prepared``: its analysis computed already; ``reason``: a
    re-analysis's), update what depends on it and re-judge its DUT.

    The DUT's row is locked first (``SELECT ... FOR NO KEY UPDATE``, till the caller's
    commit), so the units of work of two runs of one DUT (two workers) store, compute the
    DUT-level results and judge one after the other, each seeing the other's results. With
    ``defer_dut`` (the analysis task), the DUT-level results and verdicts are left to a run
    of the DUT that is still queued or being analysed: it takes the lock after this one and
    sees this run's results, so a DUT whose runs arrive in a batch is judged once the batch
    is through, not once a run. ``dut_step=False`` leaves the DUT-level results and verdicts
    to the caller, who stores a DUT's runs together (the demo seed) and calls
    :func:`settle_dut` once after the last, so each DUT-level result is computed once."""
    found = runs_repo.get(session, run_id)
    if found is not None:
        duts_repo.lock(session, found.dut_id)
    outcome = analyze_run_service(
        session=session, run_id=run_id, force=force, now=now, reason=reason, prepared=prepared
    )
    run = runs_repo.get(session, run_id)
    assert run is not None
    reanalysed: list[int] = []
    if outcome.status == RunStatus.ANALYZED and run.kind == "rate_sweep":
        with phase("stale"):
            stale = _stale_conversions(session, dut_id=run.dut_id, exclude=run.id)
        for other in stale:
            with phase("reanalyse", scope=True):
                analyze_run_service(session=session, run_id=other.id, force=True, now=now)
            reanalysed.append(other.id)
    if not dut_step or (
        defer_dut and runs_repo.pending_ids(session, dut_id=run.dut_id, exclude=run.id)
    ):
        return ProcessOutcome(outcome, tuple(reanalysed), 0, None, deferred=True)
    # DUT-level inputs are rate sweeps and tilts; with deferral one of them may have been
    # stored by an earlier unit of work that left the DUT to this one
    rows = dut_rows(session, dut_id=run.dut_id)
    compute = (outcome.status == RunStatus.ANALYZED and run.kind in DUT_LEVEL_KINDS) or (
        defer_dut
        and any(
            r.kind in DUT_LEVEL_KINDS and r.status == RunStatus.ANALYZED and r.id != run.id
            for r in rows.runs
        )
    )
    n_dut, verdict = settle_dut(
        session=session, dut_id=run.dut_id, rule=rule, now=now, compute=compute, rows=rows
    )
    return ProcessOutcome(outcome, tuple(reanalysed), n_dut, verdict)
