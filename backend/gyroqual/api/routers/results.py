"""Results and verdicts: a run's and a DUT's versioned results, a
re-analysis that adds a version, and a DUT's verdict with the limit version and decision rule.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from fastapi import APIRouter, Query, status
from pydantic import BaseModel, Field
from sqlalchemy import select

from gyroqual.api.access import router_access
from gyroqual.api.deps import SessionDep, SettingsDep
from gyroqual.api.paging import IdPath
from gyroqual.domain.analysis.judging import dut_verdict_with_results
from gyroqual.domain.analysis.schemas import (
    DutVerdictOut,
    ResultOut,
    VerdictOut,
    VerdictOverrideOut,
)
from gyroqual.domain.audit import because
from gyroqual.domain.auth.roles import OPERATOR
from gyroqual.domain.errors import NotFound
from gyroqual.domain.jobs import request_reanalysis
from gyroqual.domain.lifecycle import STATUS_CHOICES
from gyroqual.domain.overrides.service import lapsed_by_item, list_overrides
from gyroqual.domain.runs.schemas import RunOut
from gyroqual.persistence.models import Dut, ResultRow
from gyroqual.persistence.repositories import results as results_repo
from gyroqual.persistence.repositories import runs as runs_repo
from gyroqual.persistence.repositories import verdicts as verdicts_repo

router = APIRouter(tags=["results"], dependencies=[router_access(write=OPERATOR)])


class RunResultsOut(BaseModel):
    run_id: int
    status: str = Field(description=STATUS_CHOICES)
    progress: float | None
    error_message: str | None
    error_id: str | None
    results: list[ResultOut]


class ReanalyzeIn(BaseModel):
    reason: str | None = Field(
        default=None, min_length=1, max_length=2000, pattern=r"\S", description="why again"
    )


class ReanalyzeOut(RunOut):
    """The run, queued for re-analysis (status ``queued``)."""

    reason: str | None = Field(default=None, description="why again, as given")
    supersedes_version: int | None = Field(
        default=None,
        description="the current result version the re-analysis will supersede (None: none yet)",
    )
    run_url: str = Field(default="", description="poll it for status and progress")


class DutVerdictsOut(BaseModel):
    dut_id: int
    decision_rule: str = Field(description="simple or guarded acceptance (ISO 14253-1)")
    dut: DutVerdictOut
    verdicts: list[VerdictOut] = Field(description="stored verdicts: result and limit versions")
    overrides: list[VerdictOverrideOut] = Field(
        default_factory=list,
        description="every verdict override of the DUT (active, lapsed, withdrawn), oldest first",
    )


def _run_or_404(session: SessionDep, run_id: int) -> Any:
    run = runs_repo.get(session, run_id)
    if run is None:
        raise NotFound(f"run {run_id} not found", field="run_id")
    return run


def _dut_or_404(session: SessionDep, dut_id: int) -> Dut:
    dut = session.get(Dut, dut_id)
    if dut is None:
        raise NotFound(f"DUT {dut_id} not found", field="dut_id")
    return dut


def _run_results(run: Any, rows: Sequence[ResultRow]) -> dict[str, Any]:
    """The fields of :class:`RunResultsOut`: the run's analysis status and its result rows."""
    return {
        "run_id": run.id,
        "status": run.status,
        "progress": run.progress,
        "error_message": run.error_message,
        "error_id": run.error_id,
        "results": [ResultOut.model_validate(r) for r in rows],
    }


@router.get("/runs/{run_id}/results", operation_id="get_run_results")
def get_run_results(
    session: SessionDep,
    run_id: IdPath,
    all_versions: bool = Query(default=False, description="superseded versions too"),
) -> RunResultsOut:
    """The run's current result set (or every version), with the run's analysis status."""
    run = _run_or_404(session, run_id)
    rows = (
        results_repo.history_for_run(session, run_id=run_id)
        if all_versions
        else results_repo.current_for_run(session, run_id=run_id)
    )
    return RunResultsOut(**_run_results(run, rows))


@router.post(
    "/runs/{run_id}/reanalyze",
    operation_id="reanalyze_run",
    status_code=status.HTTP_202_ACCEPTED,
    responses={409: {"description": "the run is being analysed"}},
)
def reanalyze_run(
    session: SessionDep,
    run_id: IdPath,
    body: ReanalyzeIn | None = None,
) -> ReanalyzeOut:
    """Queue the run for analysis again (202): it moves queued, analyzing, analyzed (poll
    ``GET /runs/{id}``, ``progress`` 0..1); the new result version supersedes
    ``supersedes_version`` and the DUT is re-judged. The reason is kept in the new results'
    inputs (``reanalysis_reason``) and on the audit entries of the rows it writes."""
    reason = body.reason.strip() if body is not None and body.reason else None
    with because(session, reason):  # the request's audit entry (run queued) carries it too
        run, current = request_reanalysis(session=session, run_id=run_id, reason=reason)
    return ReanalyzeOut.model_validate(run).model_copy(
        update={
            "reason": reason,
            "supersedes_version": current or None,
            "run_url": f"/api/v1/runs/{run.id}",
        }
    )


@router.get("/duts/{dut_id}/results", operation_id="get_dut_results")
def get_dut_results(
    session: SessionDep,
    dut_id: IdPath,
    all_versions: bool = Query(default=False, description="superseded versions too"),
) -> list[ResultOut]:
    """The DUT's current results (of its runs and DUT-level ones), or every version."""
    _dut_or_404(session, dut_id)
    if all_versions:
        stmt = (
            select(ResultRow)
            .where(ResultRow.dut_id == dut_id)
            .order_by(ResultRow.run_id, ResultRow.version, ResultRow.key, ResultRow.qualifier)
        )
        rows = session.scalars(stmt).all()
    else:
        rows = results_repo.current_for_dut(session, dut_id=dut_id)
    return [ResultOut.model_validate(r) for r in rows]


@router.get("/duts/{dut_id}/verdicts", operation_id="get_dut_verdicts")
def get_dut_verdicts(
    session: SessionDep,
    settings: SettingsDep,
    dut_id: IdPath,
    all_versions: bool = Query(
        default=False, description="superseded verdict rows too (e.g. before a limit change)"
    ),
) -> DutVerdictsOut:
    """The DUT's disposition (pass, fail or incomplete, with reasons) and per-item verdicts
    under the configured decision rule, with the stored verdict rows (limit versions). An
    item with an active override carries the override's verdict (the effective one) and the
    computed verdict beside it (``computed_verdict``, ``override_id``); the disposition
    follows the effective verdicts."""
    _dut_or_404(session, dut_id)
    rows = (
        verdicts_repo.history_for_dut(session, dut_id=dut_id)
        if all_versions
        else verdicts_repo.current_for_dut(session, dut_id=dut_id)
    )
    verdict, result_ids = dut_verdict_with_results(
        session=session, dut_id=dut_id, rule=settings.decision_rule
    )
    dut = DutVerdictOut.model_validate(verdict)
    overrides = list_overrides(session=session, dut_id=dut_id)
    lapsed = lapsed_by_item(overrides)
    for item in dut.items:
        item.result_id = result_ids.get(item.item)
        gone = lapsed.get((dut_id, item.item))
        item.lapsed_override_id = gone.id if gone is not None else None
    return DutVerdictsOut(
        dut_id=dut_id,
        decision_rule=settings.decision_rule,
        dut=dut,
        verdicts=[VerdictOut.model_validate(v) for v in rows],
        overrides=[VerdictOverrideOut.of(o) for o in overrides],
    )
