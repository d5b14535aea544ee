"""Gyro models and datasheet limits (IEC 62047-20 clause 4, Tables 2 to 4).

Limits are versioned, never overwritten: :func:`version_limit` stamps the current row's
``superseded_at`` and adds ``version + 1``. A new limit (version or first one) re-judges the
model's DUTs outside frozen lots (``domain.analysis.rejudging``) under the decision rule the
caller passes, in the same unit of work.
"""

from __future__ import annotations

from collections.abc import Sequence
from datetime import UTC, date, datetime

from sqlalchemy.orm import Session

from gyroqual.analysis.results import UNITS
from gyroqual.domain.analysis.rejudging import rejudge_open_lots
from gyroqual.domain.audit import because
from gyroqual.domain.catalogue import definitions, get_item, mandatory_items
from gyroqual.domain.catalogue.items import IecItem
from gyroqual.domain.errors import Conflict, InvalidInput, NotFound
from gyroqual.domain.models.schemas import GyroModelCreate, LimitCreate, LimitValues, LimitVersion
from gyroqual.domain.verdicts import DecisionRule
from gyroqual.persistence.models import DatasheetLimit, GyroModel
from gyroqual.persistence.repositories import datasheet_limits as limits_repo
from gyroqual.persistence.repositories import gyro_models as models_repo

#: Units a limit may be stated in: the result vocabulary plus the datasheet units of
#: Tables 2 and 3 and the common vendor forms of noise items.
LIMIT_UNITS: tuple[str, ...] = (
    *UNITS,
    "degC",
    "m/s^2",
    "g",
    "deg/s^2",
    "A",
    "mA",
    "Vpp",
    "ppm",
    "%FS",
    "(deg/s)/sqrt(Hz)",
    "(deg/h)/sqrt(Hz)",
    "ms",
    "-",
)


def create_model(*, session: Session, data: GyroModelCreate) -> GyroModel:
    """Add a gyro model; manufacturer + part number are unique."""
    if models_repo.find(session, manufacturer=data.manufacturer, part_number=data.part_number):
        raise Conflict(
            f"model {data.manufacturer} {data.part_number} exists already",
            field="part_number",
        )
    return models_repo.add(session, GyroModel(**data.model_dump()))


def get_model(*, session: Session, model_id: int) -> GyroModel:
    model = models_repo.get(session, model_id)
    if model is None:
        raise NotFound(f"gyro model {model_id} not found", field="model_id")
    return model


def list_models(
    *, session: Session, category: int | None = None, limit: int = 50, offset: int = 0
) -> tuple[Sequence[GyroModel], int]:
    """A page of models, optionally of one IEC category (Table 1), and the total."""
    return models_repo.list_all(session, category=category, limit=limit, offset=offset)


def _item(code: str) -> IecItem:
    item = get_item(code)
    if item is None:
        raise InvalidInput(f"item_code {code!r} is not an IEC 62047-20 item", field="item_code")
    return item


def _check_values(item: IecItem, values: LimitValues) -> None:
    if values.min is None and values.typ is None and values.max is None:
        raise InvalidInput(
            f"limit for {item.code}: give at least one of min, typ, max", field="min"
        )
    if values.min is not None and values.max is not None and values.min > values.max:
        raise InvalidInput(
            f"limit for {item.code}: min {values.min} is greater than max {values.max}",
            field="min",
        )
    if values.unit not in LIMIT_UNITS:
        raise InvalidInput(
            f"unit {values.unit!r} is not a known limit unit; use one of {', '.join(LIMIT_UNITS)}",
            field="unit",
        )
    vocab = [d.definition for d in definitions(item.code)]
    if vocab and values.definition not in vocab:
        raise InvalidInput(
            f"definition for {item.code} must be one of {', '.join(vocab)}, got {values.definition!r}",
            field="definition",
        )
    if not vocab and values.definition is not None:
        raise InvalidInput(
            f"item {item.code} has no definition vocabulary; leave definition empty",
            field="definition",
        )


def unused_columns(limit: DatasheetLimit) -> list[str]:
    """Columns the limit fills that the catalogue says its item does not use (spec)."""
    item = get_item(limit.item_code)
    spec = item.spec if item else ()
    return [c for c in ("min", "typ", "max") if getattr(limit, c) is not None and c not in spec]


def _not_future(effective: date) -> date:
    """A limit version applies as soon as it is saved (open lots are re-judged at once), so
    a date after today would claim what the verdicts do not do: refused."""
    if effective > _today():
        raise InvalidInput(
            f"effective_from {effective} is in the future: a limit version applies from the "
            f"moment it is saved (open lots are re-judged now); save it on {effective}",
            field="effective_from",
        )
    return effective


def _today() -> date:
    return datetime.now(UTC).date()


def add_limit(
    *, session: Session, model_id: int, data: LimitCreate, rule: DecisionRule | None = None
) -> DatasheetLimit:
    """Add the first version of a model's limit for one item; Conflict if one exists.
    With ``rule``, the model's open DUTs are re-judged (the demo seed, adding limits before
    any run, passes none)."""
    get_model(session=session, model_id=model_id)
    item = _item(data.item_code)
    _check_values(item, data)
    existing = limits_repo.current(session, model_id=model_id, item_code=item.code)
    if existing is not None:
        raise Conflict(
            f"model {model_id} has a limit for {item.code} already (version {existing.version});"
            " add a new version instead",
            field="item_code",
        )
    values = data.model_dump(exclude={"item_code", "effective_from"})
    limit = DatasheetLimit(
        model_id=model_id,
        item_code=item.code,
        version=1,
        effective_from=_not_future(data.effective_from or _today()),
        **values,
    )
    added = limits_repo.add(session, limit)
    if rule is not None:
        rejudge_open_lots(session=session, model_id=model_id, rule=rule)
    return added


def version_limit(
    *, session: Session, model_id: int, item_code: str, data: LimitVersion, rule: DecisionRule
) -> DatasheetLimit:
    """Supersede the current limit of ``item_code`` with a new version and re-judge the
    model's DUTs outside frozen lots under ``rule``; ``data.reason`` (why) is required and
    recorded on the audit entries of every row this writes."""
    get_model(session=session, model_id=model_id)
    item = _item(item_code)
    _check_values(item, data)
    current = limits_repo.current(session, model_id=model_id, item_code=item.code)
    if current is None:
        raise NotFound(
            f"model {model_id} has no limit for {item.code} to version; add one first",
            field="item_code",
        )
    effective = _not_future(data.effective_from or _today())
    if effective < current.effective_from:
        raise InvalidInput(
            f"effective_from {effective} is before version {current.version}'s "
            f"effective_from {current.effective_from}",
            field="effective_from",
        )
    if not (data.reason and data.reason.strip()):
        raise InvalidInput(
            f"a reason is required to change the limit of {item.code} (version "
            f"{current.version} exists); it is kept in the audit trail",
            field="reason",
        )
    with because(session, data.reason):
        current.superseded_at = datetime.now(UTC)
        session.flush()
        limit = DatasheetLimit(
            model_id=model_id,
            item_code=item.code,
            version=current.version + 1,
            effective_from=effective,
            **data.model_dump(exclude={"effective_from", "reason"}),
        )
        added = limits_repo.add(session, limit)
        rejudge_open_lots(session=session, model_id=model_id, rule=rule)
    return added


def list_limits(
    *, session: Session, model_id: int, history: bool = False
) -> tuple[GyroModel, Sequence[DatasheetLimit], tuple[IecItem, ...]]:
    """The model, its limits and the mandatory items of its category without a current limit."""
    model = get_model(session=session, model_id=model_id)
    rows = limits_repo.list_for_model(session, model_id=model_id, history=history)
    have = {r.item_code for r in rows if r.superseded_at is None}
    missing = tuple(
        i for i in mandatory_items(model.iec_category, model.output_kind) if i.code not in have
    )
    return model, rows, missing


def limit_history(*, session: Session, model_id: int, item_code: str) -> Sequence[DatasheetLimit]:
    """Every version of one item's limit, oldest first; NotFound when there is none."""
    get_model(session=session, model_id=model_id)
    item = _item(item_code)
    rows = limits_repo.versions(session, model_id=model_id, item_code=item.code)
    if not rows:
        raise NotFound(f"model {model_id} has no limit for {item.code}", field="item_code")
    return rows


def current_limit(*, session: Session, model_id: int, item_code: str) -> DatasheetLimit | None:
    """The current limit of one item (the engine compares results with it)."""
    return limits_repo.current(session, model_id=model_id, item_code=item_code)


def current_limits(*, session: Session, model_id: int) -> dict[str, DatasheetLimit]:
    """Every current limit of a model by item code (one query, for judging a DUT)."""
    rows = limits_repo.list_for_model(session, model_id=model_id, history=False)
    return {r.item_code: r for r in rows}


def limit_effective_on(
    *, session: Session, model_id: int, item_code: str, on_date: date
) -> DatasheetLimit | None:
    """The limit version in effect on ``on_date``: the newest with ``effective_from <= on_date``."""
    rows = limits_repo.versions(session, model_id=model_id, item_code=item_code)
    valid = [r for r in rows if r.effective_from <= on_date]
    return max(valid, key=lambda r: r.version) if valid else None
