"""The docs/examples run files through the REST API (docs/run-files.md): one DUT to upload
them to, and the upload, analysis and results round trip of one example."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from sqlalchemy.orm import Session

from gyroqual.persistence.models import Dut, GyroModel, Lot

EXAMPLES = Path(__file__).resolve().parents[2] / "docs" / "examples"
API = "/api/v1"


def add_example_dut(session: Session, part_number: str, lot_code: str) -> None:
    """A category 3 deg/s model with a lot of one DUT, SN-0001 (the examples' serial)."""
    model = GyroModel(
        part_number=part_number, manufacturer="Docs", iec_category=3, output_kind="dps"
    )
    session.add(model)
    session.flush()
    lot = Lot(model_id=model.id, lot_code=lot_code, size=1)
    session.add(lot)
    session.flush()
    session.add(Dut(model_id=model.id, lot_id=lot.id, serial_number="SN-0001"))
    session.commit()


def analysed_via_api(
    client: Any, kind: str, drain: Callable[[], object] = lambda: None
) -> dict[str, Any]:
    """Uploads the example of ``kind``, asks for its analysis, calls ``drain`` (runs the
    queued jobs where the test's app does not analyse at once) and returns the results
    answer, asserted analysed."""
    csv = EXAMPLES / f"{kind}.csv"
    r = client.post(
        f"{API}/runs",
        files={"file": (csv.name, csv.read_bytes(), "text/csv")},
        data={"meta": (EXAMPLES / f"{kind}.meta.json").read_text()},
    )
    assert r.status_code == 201, r.text
    run = int(r.json()["id"])
    go = client.post(f"{API}/runs/{run}/reanalyze", json={"reason": "docs example"})
    assert go.status_code == 202, go.text
    drain()
    body: dict[str, Any] = client.get(f"{API}/runs/{run}/results").json()
    assert body["status"] == "analyzed", body
    return body
