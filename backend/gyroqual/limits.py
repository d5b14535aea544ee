"""Bounds on what a request may carry: ids within the database's integer range, and lengths
of free text. One definition for the REST schemas, the run ``meta`` and the routers
(README "Input limits").

Ids are 32-bit INTEGER keys on PostgreSQL: a larger number is refused as bad input (422
naming the field) instead of reaching the database as an out-of-range parameter. Text is
stored in VARCHAR/TEXT columns; PostgreSQL text cannot hold a NUL character, so no field
takes one.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

#: Largest row id (PostgreSQL INTEGER).
MAX_ID = 2_147_483_647
DbId = Annotated[int, Field(ge=1, le=MAX_ID)]

#: No NUL character (PostgreSQL text cannot hold one).
NO_NUL = r"^[^\x00]*$"

#: Longest code or serial number (lot code, DUT serial, campaign code, part number).
CODE_MAX = 100
#: Longest name (station, profile, plan, label, full name).
NAME_MAX = 200
#: Longest reason (an attempt's, a deletion's, a disposition's, an override's).
REASON_MAX = 4000
#: Longest note (a model's, a run's, a campaign's).
NOTES_MAX = 10_000

#: Most entries of a list or mapping in a request (equipment of a run, an import profile's
#: renames or ignored columns).
MAX_ITEMS = 100

Code = Annotated[str, Field(max_length=CODE_MAX, pattern=NO_NUL)]
Name = Annotated[str, Field(max_length=NAME_MAX, pattern=NO_NUL)]
Reason = Annotated[str, Field(max_length=REASON_MAX, pattern=NO_NUL)]
Notes = Annotated[str, Field(max_length=NOTES_MAX, pattern=NO_NUL)]
