"""Re-judging after a datasheet limit change (every verdict records the
limit version it was judged against, and a limit change re-judges open lots, never signed
ones).

:func:`frozen_scope` is the one rule that says which verdicts stay: a lot is frozen when one
of its campaigns is ``closed`` or when a lot disposition of it is signed, and a single DUT
when a disposition of that DUT is signed (signed and still covering the current
results; re-judging would make it stale). :func:`rejudge_open_lots` re-judges every other
DUT of the model against the current limits: the changed verdicts are stored with the
new limit version and the old rows are stamped superseded (still listed by
``GET /duts/{id}/verdicts?all_versions=true``). Nothing here commits.
"""

from __future__ import annotations

from datetime import datetime

from sqlalchemy.orm import Session

from gyroqual.domain.analysis.matrix import rejudge_model
from gyroqual.domain.dispositions.service import list_dispositions
from gyroqual.domain.verdicts import DecisionRule, DutVerdict
from gyroqual.persistence.repositories import campaigns as campaigns_repo
from gyroqual.persistence.repositories import duts as duts_repo


def frozen_scope(session: Session, *, model_id: int) -> tuple[set[int], set[int]]:
    """The lots, and the single DUTs outside them, of model ``model_id`` whose verdicts a
    limit change must not touch: lots with a closed campaign or a signed lot disposition,
    DUTs with a signed DUT disposition."""
    lots = campaigns_repo.lot_ids_with_status(session, model_id=model_id, status="closed")
    dut_ids: set[int] = set()
    duts, _ = duts_repo.list_all(session, model_id=model_id, limit=100_000)
    for lot_id in sorted({d.lot_id for d in duts if d.lot_id is not None} - lots):
        views = list_dispositions(session=session, lot_id=lot_id)
        signed = [v.disposition for v in views if v.state == "signed"]
        if any(d.dut_id is None for d in signed):
            lots.add(lot_id)
        else:
            dut_ids.update(d.dut_id for d in signed if d.dut_id is not None)
    return lots, dut_ids


def frozen_lot_ids(session: Session, *, model_id: int) -> set[int]:
    """The frozen lots of :func:`frozen_scope`."""
    return frozen_scope(session, model_id=model_id)[0]


def rejudge_open_lots(
    *, session: Session, model_id: int, rule: DecisionRule, now: datetime | None = None
) -> dict[int, DutVerdict]:
    """Re-judge the DUTs of model ``model_id`` outside the frozen lots (see module doc);
    the DUT verdicts by DUT id."""
    lots, dut_ids = frozen_scope(session, model_id=model_id)
    return rejudge_model(
        session=session,
        model_id=model_id,
        rule=rule,
        closed_lot_ids=lots,
        frozen_dut_ids=dut_ids,
        now=now,
    )
