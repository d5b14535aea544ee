"""Campaign matrix, re-judging after a limit change, and golden-unit trends.

:func:`campaign_matrix` is DUT x plan measurement of a campaign; each cell is one of
``pending`` (no run), ``uploaded`` (received or queued), ``analyzing``, ``pass``, ``fail``,
``error`` (the analysis failed) and, extending the issue's list, ``inconclusive`` (analysed,
nothing failed, but an item the measurement produces could not be decided), with the run
(the latest upload; of the failed one for ``error``), every attempt and the ids of the
current results and verdicts behind the cell, and the items whose effective verdict fails. A measurement of several levels (Table 5
temperatures or supplies, the tilt set-ups) is judged on each level's latest attempt
(``measurement_key``): one level analysing makes the cell ``analyzing``, one waiting makes
it ``uploaded``, one failed analysis ``error``. The items of a cell are the catalogue items its run kind measures
(IEC 62047-20 Table 4, ``items_for_kind``) that have a verdict.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from datetime import datetime
from typing import Literal

from sqlalchemy.orm import Session

from gyroqual.domain.analysis.judging import judge_dut_service, measurement_key
from gyroqual.domain.catalogue.items import items_for_kind
from gyroqual.domain.errors import NotFound
from gyroqual.domain.lifecycle import RunStatus
from gyroqual.domain.runs.measurement import MeasurementKey
from gyroqual.domain.verdicts import DecisionRule, DutVerdict
from gyroqual.persistence.models import Campaign, Run, VerdictRow
from gyroqual.persistence.repositories import campaigns as campaigns_repo
from gyroqual.persistence.repositories import duts as duts_repo
from gyroqual.persistence.repositories import plans as plans_repo
from gyroqual.persistence.repositories import results as results_repo
from gyroqual.persistence.repositories import runs as runs_repo
from gyroqual.persistence.repositories import verdict_overrides as overrides_repo
from gyroqual.persistence.repositories import verdicts as verdicts_repo

CellState = Literal["pending", "uploaded", "analyzing", "pass", "fail", "error", "inconclusive"]
CELL_STATES: tuple[CellState, ...] = (
    "pending",
    "uploaded",
    "analyzing",
    "pass",
    "fail",
    "error",
    "inconclusive",
)


@dataclass(frozen=True)
class MatrixCell:
    """One DUT x plan measurement cell."""

    dut_id: int
    plan_measurement_id: int
    state: CellState
    run_id: int | None = None
    attempts: tuple[int, ...] = ()
    """Run ids of every attempt, oldest first."""
    result_ids: tuple[int, ...] = ()
    verdict_ids: tuple[int, ...] = ()
    items: tuple[str, ...] = ()
    error: str | None = None
    overridden: tuple[str, ...] = ()
    """Items of the cell whose effective verdict is a reviewer's active override."""
    failed: tuple[str, ...] = ()
    """Items of the cell whose effective verdict is fail (what makes a ``fail`` cell fail)."""


@dataclass(frozen=True)
class CampaignMatrix:
    campaign_id: int
    dut_ids: tuple[int, ...]
    plan_measurement_ids: tuple[int, ...]
    cells: tuple[MatrixCell, ...] = field(default_factory=tuple)

    def cell(self, dut_id: int, plan_measurement_id: int) -> MatrixCell:
        for c in self.cells:
            if c.dut_id == dut_id and c.plan_measurement_id == plan_measurement_id:
                return c
        raise KeyError((dut_id, plan_measurement_id))


def _cell(
    dut_id: int,
    pm_id: int,
    kind: str,
    runs: Sequence[Run],
    results: Sequence[tuple[int, int | None]],
    verdicts: Sequence[VerdictRow],
    overrides: Mapping[int, str] | None = None,
) -> MatrixCell:
    """One cell from the DUT's runs, current results ((id, run id)) and current verdicts
    (no query); ``overrides`` maps a verdict id to its active override's verdict, which
    decides the cell in its place (the effective verdict)."""
    overrides = overrides or {}
    mine = sorted((r for r in runs if r.plan_measurement_id == pm_id), key=lambda r: r.id)
    if not mine:
        return MatrixCell(dut_id, pm_id, "pending")
    # A multi-level measurement (Table 5 T1..T(m+1), V1..V(p+1); tilt set-ups) has one run
    # per level: the cell is every level's latest attempt, not only the last upload's.
    levels: dict[MeasurementKey, Run] = {}
    for r in mine:
        key = measurement_key(r)
        if key not in levels or (r.attempt, r.id) > (levels[key].attempt, levels[key].id):
            levels[key] = r
    current = sorted(levels.values(), key=lambda r: r.id)
    statuses = {r.status for r in current}
    base = MatrixCell(
        dut_id, pm_id, "pending", run_id=current[-1].id, attempts=tuple(r.id for r in mine)
    )
    if RunStatus.ANALYZING in statuses:
        return replace(base, state="analyzing")
    if statuses & {RunStatus.RECEIVED, RunStatus.QUEUED}:
        return replace(base, state="uploaded")
    failed = [r for r in current if r.status == RunStatus.FAILED]
    if failed:
        return replace(base, state="error", run_id=failed[-1].id, error=failed[-1].error_message)
    current_ids = {r.id for r in current}
    result_ids = {rid for rid, run_id in results if run_id in current_ids}
    codes = {i.code for i in items_for_kind(kind)}
    judged = [
        v
        for v in verdicts
        if v.item in codes and (v.result_id is None or v.result_id in result_ids)
    ]
    states = {overrides.get(v.id, v.verdict) for v in judged}
    state: CellState
    if "fail" in states:
        state = "fail"
    elif states & {"inconclusive", "not_measured"}:
        state = "inconclusive"
    else:
        state = "pass"
    return replace(
        base,
        state=state,
        result_ids=tuple(sorted(result_ids)),
        verdict_ids=tuple(v.id for v in judged),
        items=tuple(sorted({v.item for v in judged})),
        overridden=tuple(sorted({v.item for v in judged if v.id in overrides})),
        failed=tuple(sorted({v.item for v in judged if overrides.get(v.id, v.verdict) == "fail"})),
    )


def _campaign(session: Session, campaign_id: int) -> Campaign:
    campaign = campaigns_repo.get(session, campaign_id)
    if campaign is None:
        raise NotFound(f"campaign {campaign_id} not found", field="campaign_id")
    return campaign


def matrix_version(*, session: Session, campaign_id: int) -> str:
    """A short token that changes whenever :func:`campaign_matrix` of the campaign can change
    (a run uploaded or changing status, results or verdicts added or superseded, a DUT
    added), read with two aggregate queries instead of building the matrix: the ETag that
    lets a polling page ask "anything new?" cheaply.

    Raises
    ------
    NotFound
        No such campaign.
    """
    campaign = _campaign(session, campaign_id)
    stamp = campaigns_repo.matrix_stamp(session, lot_id=campaign.lot_id, plan_id=campaign.plan_id)
    raw = repr((campaign.id, campaign.lot_id, campaign.plan_id, stamp)).encode()
    return hashlib.blake2b(raw, digest_size=12).hexdigest()


def campaign_matrix(*, session: Session, campaign_id: int) -> CampaignMatrix:
    """DUT x plan measurement of a campaign (see module doc).

    Raises
    ------
    NotFound
        No such campaign (or its plan).
    """
    campaign = _campaign(session, campaign_id)
    plan = plans_repo.get(session, campaign.plan_id)
    if plan is None:
        raise NotFound(f"campaign {campaign_id}: plan {campaign.plan_id} not found")
    duts, _ = duts_repo.list_all(session, lot_id=campaign.lot_id, limit=100_000)
    verdicts: dict[int, list[VerdictRow]] = {d.id: [] for d in duts}
    for v in verdicts_repo.current_for_duts(session, dut_ids=verdicts):
        verdicts[v.dut_id].append(v)
    overrides = {
        o.verdict_id: o.verdict
        for o in overrides_repo.active_for_duts(session, dut_ids=[d.id for d in duts])
    }
    results: dict[int, list[tuple[int, int | None]]] = {d.id: [] for d in duts}
    for result_id, dut_id, run_id in results_repo.current_ids_for_duts(session, dut_ids=results):
        results[dut_id].append((result_id, run_id))
    runs: dict[int, list[Run]] = {d.id: [] for d in duts}
    for run in runs_repo.for_duts(session, dut_ids=runs):
        runs[run.dut_id].append(run)
    cells = [
        _cell(dut.id, pm.id, pm.kind, runs[dut.id], results[dut.id], verdicts[dut.id], overrides)
        for dut in duts
        for pm in plan.measurements
    ]
    return CampaignMatrix(
        campaign_id=campaign.id,
        dut_ids=tuple(d.id for d in duts),
        plan_measurement_ids=tuple(pm.id for pm in plan.measurements),
        cells=tuple(cells),
    )


def rejudge_model(
    *,
    session: Session,
    model_id: int,
    rule: DecisionRule = "simple",
    closed_lot_ids: Iterable[int] = (),
    frozen_dut_ids: Iterable[int] = (),
    now: datetime | None = None,
) -> dict[int, DutVerdict]:
    """Re-judge the DUTs of a model after a datasheet limit change (a new limit version).

    DUTs of the lots in ``closed_lot_ids`` (signed or closed lots) and the DUTs in
    ``frozen_dut_ids`` (signed DUT dispositions; the caller decides) keep their verdicts;
    every other DUT of the model is judged against the current limits and its changed
    verdicts stored. Returns the DUT verdicts by DUT id.
    """
    closed, frozen = set(closed_lot_ids), set(frozen_dut_ids)
    duts, _ = duts_repo.list_all(session, model_id=model_id, limit=100_000)
    return {
        d.id: judge_dut_service(session=session, dut_id=d.id, rule=rule, now=now)
        for d in duts
        if d.lot_id not in closed and d.id not in frozen
    }


@dataclass(frozen=True)
class GoldenPoint:
    """One current result of a golden (reference) unit, for the station check trend."""

    dut_id: int
    run_id: int | None
    station_id: int | None
    created_at: datetime
    value: float
    unit: str


def golden_trend(*, session: Session, model_id: int, key: str) -> list[GoldenPoint]:
    """The ``key`` results (ok, every version not superseded, every attempt) of the model's
    golden units in time order: the trend that checks the station."""
    duts, _ = duts_repo.list_all(session, model_id=model_id, limit=100_000)
    golden = [d.id for d in duts if d.golden]
    runs = {r.id: r for r in runs_repo.for_duts(session, dut_ids=golden)}
    out = []
    for d in duts:
        if not d.golden:
            continue
        for r in results_repo.current_for_dut(session, dut_id=d.id):
            if r.key != key or r.status != "ok" or r.value is None:
                continue
            run = runs.get(r.run_id) if r.run_id is not None else None
            out.append(
                GoldenPoint(
                    dut_id=d.id,
                    run_id=r.run_id,
                    station_id=None if run is None else run.station_id,
                    created_at=run.created_at if run is not None else r.created_at,
                    value=float(r.value),
                    unit=r.unit,
                )
            )
    return sorted(out, key=lambda p: (p.created_at, p.run_id or 0))
