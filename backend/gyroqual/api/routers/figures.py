"""Plotly figure JSON built server-side: per run, per DUT, lot Allan overlay.

The figure service (plotly, pandas) is imported on a figure's first request, not with the app:
a web process that only ingests runs stays small.
"""

from __future__ import annotations

from types import ModuleType
from typing import Any

from fastapi import APIRouter
from pydantic import BaseModel, Field

from gyroqual.api.access import router_access
from gyroqual.api.deps import SessionDep
from gyroqual.api.paging import IdPath
from gyroqual.domain.analysis.judging import chosen_runs
from gyroqual.domain.errors import NotFound
from gyroqual.domain.lots.lookup import existing_lot
from gyroqual.persistence.models import Dut
from gyroqual.persistence.repositories import runs as runs_repo

router = APIRouter(tags=["figures"], dependencies=[router_access(write=())])

Figure = dict[str, Any]


def _figures() -> ModuleType:
    from gyroqual.domain.figures import service

    return service


class RunFiguresOut(BaseModel):
    run_id: int
    kind: str
    attempt: int
    figures: dict[str, Figure] = Field(description="plotly figure JSON by series name")


@router.get("/runs/{run_id}/figures", operation_id="get_run_figures")
def get_run_figures(session: SessionDep, run_id: IdPath) -> RunFiguresOut:
    """The figures of the run's current analysis (empty before it is analysed)."""
    run = runs_repo.get(session, run_id)
    if run is None:
        raise NotFound(f"run {run_id} not found", field="run_id")
    return RunFiguresOut(
        run_id=run.id,
        kind=run.kind,
        attempt=run.attempt,
        figures=_figures().figures_for_run(session=session, run_id=run_id),
    )


@router.get("/duts/{dut_id}/figures", operation_id="get_dut_figures")
def get_dut_figures(session: SessionDep, dut_id: IdPath) -> list[RunFiguresOut]:
    """The figures of the DUT's runs the verdict uses (latest valid attempt of each
    measurement), in run order."""
    if session.get(Dut, dut_id) is None:
        raise NotFound(f"DUT {dut_id} not found", field="dut_id")
    runs, _ = runs_repo.list_runs(session, dut_id=dut_id, limit=100_000)
    return [
        RunFiguresOut(
            run_id=r.id,
            kind=r.kind,
            attempt=r.attempt,
            figures=_figures().figures_for_run(session=session, run_id=r.id),
        )
        for r in sorted(chosen_runs(runs), key=lambda r: r.id)
    ]


@router.get("/lots/{lot_id}/figures/allan", operation_id="get_lot_allan_figure")
def get_lot_allan_figure(session: SessionDep, lot_id: IdPath) -> Figure:
    """The lot overlay of Allan deviation curves with the model's limit lines."""
    existing_lot(session, lot_id)
    fig = _figures().lot_allan_overlay(session=session, lot_id=lot_id)
    if fig is None:
        raise NotFound(f"lot {lot_id}: no DUT has an analysed static run", field="lot_id")
    return fig
