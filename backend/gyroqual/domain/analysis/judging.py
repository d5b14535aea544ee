"""Judge a DUT's stored results against its model's datasheet limits and keep the verdicts.

Verdicts and retests: the results judged are the current versions of the
latest valid attempt of each measurement (runs grouped by kind, plan measurement and the
temperature / supply level of a multi-level measurement; the highest attempt that ended
``analyzed``) made at TBASE / VBASE (:func:`off_base` runs feed the DUT-level results
only), plus the DUT-level results; earlier attempts stay
stored and visible. Each current datasheet limit of an item with a measuring method in
clause 5 is judged with :func:`gyroqual.domain.verdicts.judge_item`; items of Tables 2 and 3
and 4.4.1 are datasheet statements and get no verdict. The DUT verdict follows
:func:`gyroqual.domain.verdicts.judge_dut`. A verdict row is added only when it differs
from the current one (another result version, limit version, rule or outcome), the old row
being stamped superseded, so re-judging unchanged data adds nothing. Never commits.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass, replace
from datetime import UTC, datetime
from typing import Literal

from sqlalchemy.orm import Session

from gyroqual.analysis.results import Result
from gyroqual.domain.catalogue.items import get_item
from gyroqual.domain.errors import NotFound
from gyroqual.domain.lifecycle import RunStatus
from gyroqual.domain.overrides.service import active_by_item, apply_overrides
from gyroqual.domain.runs.measurement import MeasurementKey, measurement_key_of
from gyroqual.domain.statistics import (
    DutOutcome,
    ItemLimits,
    ItemStatistics,
    LotSummary,
    lot_summary,
)
from gyroqual.domain.verdicts import (
    DecisionRule,
    DutVerdict,
    DutVerdictValue,
    ItemVerdict,
    Limit,
    LimitError,
    judge_dut,
    judge_item,
)
from gyroqual.persistence.models import (
    DatasheetLimit,
    Dut,
    GyroModel,
    ResultRow,
    Run,
    VerdictOverride,
    VerdictRow,
)
from gyroqual.persistence.repositories import datasheet_limits as limits_repo
from gyroqual.persistence.repositories import duts as duts_repo
from gyroqual.persistence.repositories import gyro_models as models_repo
from gyroqual.persistence.repositories import results as results_repo
from gyroqual.persistence.repositories import runs as runs_repo
from gyroqual.persistence.repositories import verdicts as verdicts_repo

Attempts = Literal["latest", "first"]


def limit_of(row: DatasheetLimit) -> Limit:
    """The plain values of a datasheet limit row."""
    return Limit(
        item_code=row.item_code,
        unit=row.unit,
        min=row.min,
        typ=row.typ,
        max=row.max,
        definition=row.definition,
        warning_band_pct=row.warning_band_pct,
        limit_id=row.id,
        version=row.version,
    )


def result_of(row: ResultRow) -> Result:
    """The analysis ``Result`` of a stored row."""
    return Result(
        key=row.key,
        item=row.item,
        clause=row.clause,
        value=row.value,
        unit=row.unit,  # type: ignore[arg-type]
        uncertainty=row.uncertainty,
        inputs=row.inputs or {},
        status=row.status,  # type: ignore[arg-type]
        reason=row.reason,
        qualifier=row.qualifier or None,
    )


def measurement_key(run: Run) -> MeasurementKey:
    """The measurement a run is an attempt of (:func:`measurement_key_of`)."""
    return measurement_key_of(run.kind, run.plan_measurement_id, run.conditions)


#: A run is at the reference conditions TBASE / VBASE (Tables 5, 7, 8) unless its stated
#: chamber temperature or supply differs from them by more than these.
BASE_T_TOLERANCE_DEGC = 1.0
BASE_V_TOLERANCE_FRAC = 0.01


def off_base(run: Run) -> bool:
    """True for a run made away from TBASE / VBASE (``ambient_temp_degc`` or
    ``nominal_supply_v`` stated and different): a sweep of the multi-level items 4.4.4 /
    4.4.5, whose results are inputs of DUT-level results, not judged themselves."""
    cond = run.conditions or {}
    t, tb = cond.get("ambient_temp_degc"), cond.get("t_base_degc")
    v, vb = cond.get("nominal_supply_v"), cond.get("v_base_v")
    if t is not None and tb is not None and abs(float(t) - float(tb)) > BASE_T_TOLERANCE_DEGC:
        return True
    return bool(
        v is not None
        and vb is not None
        and abs(float(v) - float(vb)) > BASE_V_TOLERANCE_FRAC * float(vb)
    )


def chosen_runs(runs: Sequence[Run], attempts: Attempts = "latest") -> list[Run]:
    """Per measurement (:func:`measurement_key`) the latest (or first) analysed attempt."""
    groups: dict[MeasurementKey, list[Run]] = {}
    for r in runs:
        if r.status == RunStatus.ANALYZED:
            groups.setdefault(measurement_key(r), []).append(r)
    pick = max if attempts == "latest" else min
    return [pick(g, key=lambda r: (r.attempt, r.id)) for g in groups.values()]


@dataclass(frozen=True)
class _Context:
    dut: Dut
    model: GyroModel
    limits: Sequence[DatasheetLimit]
    runs: Sequence[Run]


def _context(session: Session, dut_id: int, runs: Sequence[Run] | None = None) -> _Context:
    dut = duts_repo.get(session, dut_id)
    if dut is None:
        raise NotFound(f"DUT {dut_id} not found", field="dut_id")
    model = models_repo.get(session, dut.model_id)
    if model is None:
        raise NotFound(f"DUT {dut_id}: model {dut.model_id} not found", field="dut_id")
    limits = limits_repo.list_for_model(session, model_id=model.id)
    if runs is None:
        runs, _ = runs_repo.list_runs(session, dut_id=dut.id, limit=100_000)
    return _Context(dut, model, limits, runs)


def result_run_ids(row: ResultRow) -> tuple[int, ...]:
    """The runs a result comes from: its run, or the sources of a DUT-level result."""
    if row.run_id is not None:
        return (row.run_id,)
    sources = (row.inputs or {}).get("sources") or []
    return tuple(sorted({int(s["run_id"]) for s in sources if s.get("run_id")}))


def item_verdicts(
    session: Session,
    ctx: _Context,
    *,
    rule: DecisionRule,
    attempts: Attempts = "latest",
    campaign_id: int | None = None,
) -> tuple[list[ItemVerdict], list[ResultRow]]:
    """The item verdicts of a DUT and the result rows they index (``result_index``); with
    ``campaign_id`` judged on that campaign's runs only (its latest valid attempts) and the
    DUT-level results that use one of them."""
    current = results_repo.current_for_dut(session, dut_id=ctx.dut.id)
    ctx, current = _in_campaign(ctx, current, campaign_id)
    return judge_results(ctx, current, rule=rule, attempts=attempts)


def _in_campaign(
    ctx: _Context, current: Sequence[ResultRow], campaign_id: int | None
) -> tuple[_Context, Sequence[ResultRow]]:
    """``ctx`` and ``current`` (a DUT's current results) narrowed to campaign
    ``campaign_id``: its runs, their results and the DUT-level results that use one of them
    (unchanged for None)."""
    if campaign_id is None:
        return ctx, current
    ctx = replace(ctx, runs=[r for r in ctx.runs if r.campaign_id == campaign_id])
    mine = {r.id for r in ctx.runs}
    return ctx, [r for r in current if set(result_run_ids(r)) & mine]


def judge_results(
    ctx: _Context,
    current: Sequence[ResultRow],
    *,
    rule: DecisionRule,
    attempts: Attempts = "latest",
) -> tuple[list[ItemVerdict], list[ResultRow]]:
    """:func:`item_verdicts` over the DUT's current result rows, already read."""
    run_ids = {r.id for r in chosen_runs(ctx.runs, attempts) if not off_base(r)}
    rows = [r for r in current if r.run_id is None or r.run_id in run_ids]
    results = [result_of(r) for r in rows]
    out: list[ItemVerdict] = []
    for lim_row in ctx.limits:
        item = get_item(lim_row.item_code)
        if item is None or not item.measurable:
            continue
        lim = limit_of(lim_row)
        try:
            out.append(judge_item(lim, results, rule=rule))
        except LimitError as exc:
            out.append(
                ItemVerdict(
                    item=lim.item_code,
                    verdict="inconclusive",
                    reason=f"the limit cannot be used: {exc}",
                    decision_rule=rule,
                    limit_id=lim.limit_id,
                    limit_version=lim.version,
                    definition=lim.definition,
                )
            )
    return out, rows


def effective_verdicts(session: Session, dut_id: int, ivs: list[ItemVerdict]) -> list[ItemVerdict]:
    """The item verdicts with the DUT's active verdict overrides applied (the computed
    verdict kept beside: ``computed_verdict``)."""
    active = active_by_item(session=session, dut_ids=[dut_id])
    return apply_overrides(ivs, {item: o for (_, item), o in active.items()})


def _same(row: VerdictRow, v: ItemVerdict, result_id: int | None) -> bool:
    return (
        row.result_id == result_id
        and row.limit_id == v.limit_id
        and row.limit_version == v.limit_version
        and row.verdict == v.verdict
        and row.decision_rule == v.decision_rule
        and row.reason == v.reason
    )


def judge_dut_service(
    *,
    session: Session,
    dut_id: int,
    rule: DecisionRule = "simple",
    now: datetime | None = None,
    runs: Sequence[Run] | None = None,
    results: Sequence[ResultRow] | None = None,
) -> DutVerdict:
    """Judge DUT ``dut_id`` (latest valid attempts), store changed verdicts, return the DUT
    verdict (see module doc). ``runs`` and ``results``: the DUT's runs and current results,
    read already in this transaction.

    Raises
    ------
    NotFound
        No such DUT (or its model).
    """
    ctx = _context(session, dut_id, runs)
    if results is None:
        ivs, rows = item_verdicts(session, ctx, rule=rule)
    else:
        ivs, rows = judge_results(ctx, results, rule=rule)
    at = now or datetime.now(UTC)
    current = {v.item: v for v in verdicts_repo.current_for_dut(session, dut_id=dut_id)}
    new_rows: list[VerdictRow] = []
    stale: list[int] = []
    judged_items = set()
    for v in ivs:
        judged_items.add(v.item)
        result_id = rows[v.result_index].id if v.result_index is not None else None
        old = current.get(v.item)
        if old is not None and _same(old, v, result_id):
            continue
        if old is not None:
            stale.append(old.id)
        assert v.limit_id is not None and v.limit_version is not None
        new_rows.append(
            VerdictRow(
                dut_id=dut_id,
                item=v.item,
                result_id=result_id,
                limit_id=v.limit_id,
                limit_version=v.limit_version,
                verdict=v.verdict,
                reason=v.reason,
                decision_rule=v.decision_rule,
                value=v.value,
                unit=v.unit,
                expanded_uncertainty=v.expanded_uncertainty,
            )
        )
    stale += [row.id for item, row in current.items() if item not in judged_items]
    verdicts_repo.supersede(session, ids=stale, at=at)
    verdicts_repo.add_all(session, new_rows)
    return judge_dut(
        category=ctx.model.iec_category, output_kind=ctx.model.output_kind, item_verdicts=ivs
    )


def dut_verdict(
    *, session: Session, dut_id: int, rule: DecisionRule = "simple", attempts: Attempts = "latest"
) -> DutVerdict:
    """The DUT verdict computed from stored results, storing nothing (``first`` attempts
    give the first-pass verdict of the yield)."""
    return dut_verdict_with_results(session=session, dut_id=dut_id, rule=rule, attempts=attempts)[0]


def dut_verdict_with_results(
    *, session: Session, dut_id: int, rule: DecisionRule = "simple", attempts: Attempts = "latest"
) -> tuple[DutVerdict, dict[str, int]]:
    """:func:`dut_verdict` and, per judged item, the id of the result row it was decided on
    (its run and result version), for a page that links each verdict to its source.

    On the latest attempts active verdict overrides apply (the effective verdict); on the
    ``first`` attempts they do not: an overridden fail was not a first-pass pass."""
    ctx = _context(session, dut_id)
    ivs, rows = item_verdicts(session, ctx, rule=rule, attempts=attempts)
    if attempts == "latest":  # a first-pass verdict is the computed one (no override)
        ivs = effective_verdicts(session, dut_id, ivs)
    result_ids = {v.item: rows[v.result_index].id for v in ivs if v.result_index is not None}
    verdict = judge_dut(
        category=ctx.model.iec_category, output_kind=ctx.model.output_kind, item_verdicts=ivs
    )
    return verdict, result_ids


def _contexts(session: Session, duts: Sequence[Dut]) -> list[tuple[_Context, Sequence[ResultRow]]]:
    """Each DUT's judging context and current result rows, read in a few queries for all of
    them (runs, results, and each model's limits once), not per DUT: a lot of hundreds of
    DUTs costs the same handful of queries as a lot of two."""
    dut_ids = [d.id for d in duts]
    runs: dict[int, list[Run]] = {}
    for run in runs_repo.for_duts(session, dut_ids=dut_ids):
        runs.setdefault(run.dut_id, []).append(run)
    results: dict[int, list[ResultRow]] = {}
    for row in results_repo.current_for_duts(session, dut_ids=dut_ids):
        results.setdefault(row.dut_id, []).append(row)
    models: dict[int, tuple[GyroModel, Sequence[DatasheetLimit]] | None] = {}
    out: list[tuple[_Context, Sequence[ResultRow]]] = []
    for dut in duts:
        if dut.model_id not in models:
            model = models_repo.get(session, dut.model_id)
            models[dut.model_id] = (
                None
                if model is None
                else (model, limits_repo.list_for_model(session, model_id=model.id))
            )
        entry = models[dut.model_id]
        if entry is None:
            continue
        model, limits = entry
        out.append((_Context(dut, model, limits, runs.get(dut.id, [])), results.get(dut.id, [])))
    return out


def verdict_over_items(verdicts: Sequence[ItemVerdict]) -> DutVerdictValue:
    """The verdict of a DUT over some of its items (a campaign's): ``fail`` when one fails,
    ``incomplete`` when one is not decided (not measured, inconclusive) or there is none,
    else ``pass`` (a marginal verdict passes, as in :func:`judge_dut`)."""
    states = {v.verdict for v in verdicts}
    if "fail" in states:
        return "fail"
    if not states or states - {"pass", "marginal"}:
        return "incomplete"
    return "pass"


def lot_summary_service(
    *,
    session: Session,
    lot_id: int,
    rule: DecisionRule = "simple",
    items: Collection[str] | None = None,
    campaign_id: int | None = None,
) -> LotSummary:
    """Counts, first-pass and final yield and item statistics of a lot (golden excluded),
    computed from the stored results of its DUTs (read for the whole lot at once); with
    ``items`` and ``campaign_id`` (a campaign's) only those items judged on that campaign's
    runs, each DUT counted by :func:`verdict_over_items` of them. Counts and final yield take
    the effective verdicts (active overrides applied); first-pass yield the computed
    first-attempt ones; item statistics the measured values whatever the verdict."""
    duts, _ = duts_repo.list_all(session, lot_id=lot_id, limit=100_000)
    outcomes: list[DutOutcome] = []
    values: dict[str, list[tuple[int, float]]] = {}
    limits: dict[str, ItemLimits] = {}
    active: dict[int, dict[str, VerdictOverride]] = {}
    for (dut_id, item), o in active_by_item(session=session, dut_ids=[d.id for d in duts]).items():
        active.setdefault(dut_id, {})[item] = o

    def judged(
        ctx: _Context, current: Sequence[ResultRow], attempts: Attempts
    ) -> list[ItemVerdict]:
        ivs, _ = judge_results(ctx, current, rule=rule, attempts=attempts)
        return [v for v in ivs if items is None or v.item in items]

    def verdict_of(ctx: _Context, ivs: list[ItemVerdict]) -> DutVerdictValue:
        if items is not None:
            return verdict_over_items(ivs)
        return judge_dut(
            category=ctx.model.iec_category, output_kind=ctx.model.output_kind, item_verdicts=ivs
        ).verdict

    for ctx, current in _contexts(session, duts):
        ctx, current = _in_campaign(ctx, current, campaign_id)
        ivs = judged(ctx, current, "latest")
        effective = apply_overrides(ivs, active.get(ctx.dut.id, {}))
        final = verdict_of(ctx, effective)
        first: DutVerdictValue | None = None
        if any(r.attempt > 1 for r in ctx.runs):
            first = verdict_of(ctx, judged(ctx, current, "first"))
        elif effective != ivs:
            # first pass is what the engine computed: an overridden fail was no first-pass pass
            first = verdict_of(ctx, ivs)
        outcomes.append(DutOutcome(ctx.dut.id, final, first, golden=bool(ctx.dut.golden)))
        for v in ivs:
            if v.value is not None and v.verdict in ("pass", "marginal", "fail"):
                values.setdefault(v.item, []).append((ctx.dut.id, v.value))
                limits.setdefault(v.item, ItemLimits(v.lower, v.upper, v.unit or ""))
    return lot_summary(outcomes, values, limits)


def first_pass_verdicts(
    *, session: Session, dut_ids: Sequence[int], rule: DecisionRule = "simple"
) -> dict[int, DutVerdictValue]:
    """The first-pass verdict (first analysed attempts) of several DUTs, reading their runs,
    results and limits in a few queries for all of them (not per DUT)."""
    out: dict[int, DutVerdictValue] = {}
    for ctx, current in _contexts(session, duts_repo.get_many(session, dut_ids)):
        ivs, _ = judge_results(ctx, current, rule=rule, attempts="first")
        out[ctx.dut.id] = judge_dut(
            category=ctx.model.iec_category, output_kind=ctx.model.output_kind, item_verdicts=ivs
        ).verdict
    return out


def item_trend_service(
    *, session: Session, model_id: int, item: str, rule: DecisionRule = "simple"
) -> list[tuple[int, ItemStatistics]]:
    """One item's statistics in every lot of a model (one item compared across
    the lots of the same model), oldest lot first; lots where the item has no value are left out."""
    duts, _ = duts_repo.list_all(session, model_id=model_id, limit=100_000)
    out = []
    for lot_id in sorted({d.lot_id for d in duts if d.lot_id is not None}):
        st = lot_summary_service(session=session, lot_id=lot_id, rule=rule).items.get(item)
        if st is not None and st.n:
            out.append((lot_id, st))
    return out


def judged_dut(
    *, session: Session, dut_id: int, rule: DecisionRule = "simple", campaign_id: int | None = None
) -> tuple[DutVerdict, list[ResultRow]]:
    """The DUT verdict from stored results (storing nothing; active verdict overrides applied,
    the computed verdict beside) and the result rows it judged (each item verdict's
    ``result_index`` indexes them): what a report prints per DUT; with ``campaign_id`` judged
    on that campaign's runs only (:func:`item_verdicts`)."""
    ctx = _context(session, dut_id)
    ivs, rows = item_verdicts(session, ctx, rule=rule, campaign_id=campaign_id)
    verdict = judge_dut(
        category=ctx.model.iec_category,
        output_kind=ctx.model.output_kind,
        item_verdicts=effective_verdicts(session, dut_id, ivs),
    )
    return verdict, rows
