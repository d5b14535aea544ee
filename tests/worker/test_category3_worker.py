"""Through the API and a real worker: the simulated runs of one
category 3 DUT are uploaded (``POST /runs``), a Celery worker analyses them, and every Table 4
item mandatory for category 3 has a result, a verdict and a figure in the API's answers.

The runs and the limits (set around the simulator's truth, see the comments there) are those
of tests/engine/test_category3_dut.py, loaded from that file so the two never drift apart.
"""

from __future__ import annotations

import importlib.util
import json
import uuid
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest
from sqlalchemy.orm import Session, sessionmaker

from gyroqual.cli.simulate import write_run_csv
from gyroqual.domain.catalogue.items import mandatory_items
from gyroqual.persistence.models import Dut, GyroModel, Run

API = "/api/v1"
C3 = Path(__file__).resolve().parents[1] / "engine" / "test_category3_dut.py"


def _category3() -> ModuleType:
    spec = importlib.util.spec_from_file_location("_category3_runs", C3)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow
def test_category3_dut_through_the_api_and_a_worker(
    deploy_client: Any,
    workers: Any,
    factory: sessionmaker[Session],
    wait: Callable[..., Any],
    tmp_path: Path,
) -> None:
    c3 = _category3()
    tag = uuid.uuid4().hex[:8]
    serial = f"{c3.SERIAL}-{tag}"  # committed rows: unique within the session's database
    with factory() as s:
        model = GyroModel(
            part_number=f"W-C3-{tag}", manufacturer="Virtual", iec_category=3, output_kind="V"
        )
        s.add(model)
        s.flush()
        dut = Dut(model_id=model.id, serial_number=serial)
        s.add(dut)
        s.add_all(c3.limit_rows(model.id))
        s.commit()
        dut_id = dut.id
    workers.start()
    run_ids = []
    for i, sim in enumerate(c3._runs()):
        path = tmp_path / f"{i:02d}_{sim.kind}.csv"
        write_run_csv(sim, path)
        meta = dict(sim.meta, dut=serial)
        r = deploy_client.post(
            f"{API}/runs",
            files={"file": (path.name, path.read_bytes(), "text/csv")},
            data={"meta": json.dumps(meta)},
        )
        assert r.status_code == 201, r.text
        run_ids.append(r.json()["id"])

    def done() -> bool:
        with factory() as s:
            return all(
                (run := s.get(Run, rid)) is not None and run.status in ("analyzed", "failed")
                for rid in run_ids
            )

    wait(done, 600, "every run analysed", 0.5)
    for rid in run_ids:
        body = deploy_client.get(f"{API}/runs/{rid}").json()
        assert body["status"] == "analyzed", (body["kind"], body["error_message"])

    v = deploy_client.get(f"{API}/duts/{dut_id}/verdicts").json()
    items = {i["item"]: i for i in v["dut"]["items"]}
    stored = {x["item"]: x for x in v["verdicts"]}
    results = {r["id"]: r for r in deploy_client.get(f"{API}/duts/{dut_id}/results").json()}
    figures = {
        f["run_id"]: f["figures"] for f in deploy_client.get(f"{API}/duts/{dut_id}/figures").json()
    }
    for item in (i.code for i in mandatory_items(3, "V") if i.measurable):
        assert item in items and items[item]["verdict"] != "not_measured", (item, items.get(item))
        assert item in stored, item
        res = results[stored[item]["result_id"]]
        sources = (
            [res["run_id"]] if res["run_id"] else [x["run_id"] for x in res["inputs"]["sources"]]
        )
        assert all(figures.get(src) for src in sources), (item, sources)
        if items[item]["verdict"] == "inconclusive":
            assert items[item]["reason"], item
        else:
            assert items[item]["verdict"] == "pass", (item, items[item]["reason"])
