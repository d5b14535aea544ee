"""Who is acting in a unit of work: set by authentication, read by the audit trail.

The web layer's authentication puts the signed-in user or station token on the request's
session with :func:`act_as`; Celery tasks, CLI commands and the demo act as :data:`SYSTEM`
unless they say otherwise. The audit trail records :func:`actor_of` for every change.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from sqlalchemy.orm import Session

ActorKind = Literal["user", "token", "system"]


@dataclass(frozen=True)
class Actor:
    kind: ActorKind
    id: int | None
    name: str
    role: str | None = None


SYSTEM = Actor("system", None, "system")


def act_as(session: Session, actor: Actor) -> None:
    """Record ``actor`` as the one acting in ``session``'s unit of work."""
    session.info["actor"] = actor


def actor_of(session: Session) -> Actor:
    actor = session.info.get("actor", SYSTEM)
    assert isinstance(actor, Actor)
    return actor
