"""Small request helpers shared by the API tests (not a test module)."""

from __future__ import annotations

from typing import Any

from sqlalchemy import func, select
from sqlalchemy.orm import Session, sessionmaker

BMI088 = {
    "part_number": "BMI088",
    "manufacturer": "Bosch Sensortec",
    "iec_category": 1,
    "output_kind": "LSB",
}


def count(factory: sessionmaker[Session], table: type) -> int:
    with factory() as s:
        return int(s.scalar(select(func.count()).select_from(table)) or 0)


def post(client: Any, url: str, body: Any) -> dict[str, Any]:
    r = client.post(url, json=body)
    assert r.status_code == 201, r.text
    return r.json()  # type: ignore[no-any-return]


def problem(r: Any, status: int) -> dict[str, Any]:
    """The problem+json body of an error answer with ``status``."""
    assert r.status_code == status, r.text
    assert r.headers["content-type"].startswith("application/problem+json")
    return r.json()  # type: ignore[no-any-return]
