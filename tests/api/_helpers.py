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


def sign_disposition(
    client: Any,
    lot_id: int,
    *,
    decision: str,
    reason: str,
    dut_id: int | None = None,
    meaning: str = "approved",
) -> dict[str, Any]:
    """A reviewer's signed disposition of a lot (or of one of its DUTs), password re-entered
    (``tests/conftest.py`` TEST_PASSWORD); asserts it was created."""
    from tests.conftest import TEST_PASSWORD

    body: dict[str, Any] = {
        "decision": decision,
        "reason": reason,
        "meaning": meaning,
        "password": TEST_PASSWORD,
    }
    if dut_id is not None:
        body["dut_id"] = dut_id
    return post(client, f"/api/v1/lots/{lot_id}/dispositions", body)
