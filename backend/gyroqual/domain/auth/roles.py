"""The roles of the access model and what each may change.

- admin: users, station tokens, settings (and, so that one account can run a lab, everything
  the other roles may do);
- engineer: models, limits, lots, DUTs, stations, equipment, plans, campaigns;
- operator: upload runs, re-analyse;
- reviewer: review and sign lot dispositions;
- auditor: read everything, export reports, read the audit trail; changes nothing.

Every signed-in role reads everything.
"""

from __future__ import annotations

from typing import Literal

from gyroqual.persistence.models import ROLES

Role = Literal["admin", "engineer", "operator", "reviewer", "auditor"]

ADMIN: Role = "admin"
ENGINEER: Role = "engineer"
OPERATOR: Role = "operator"
REVIEWER: Role = "reviewer"
AUDITOR: Role = "auditor"

#: Every role, in the order of the access table.
ALL_ROLES: tuple[Role, ...] = ROLES  # type: ignore[assignment]


def roles(*named: Role) -> frozenset[Role]:
    """The roles ``named`` plus admin, who may do whatever any role may change."""
    return frozenset((ADMIN, *named))


#: Who may read (every signed-in role, the auditor included).
SIGNED_IN: frozenset[Role] = frozenset(ALL_ROLES)
