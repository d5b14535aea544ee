"""Device facts of a run (``device_for_run``): aTYP (4.4.2) for an output in deg/s.

A part whose output is already in deg/s (STIM300) has the nominal scale factor 1
(deg/s)/(deg/s), stated as such by its 4.4.2 limit or implied; without it the initial scale
factor variation (4.4.3, 5.1.3.2 (3)) and the symmetry error (4.4.8) of a station's run that
carries no device facts would be inconclusive. Checked: 4.4.3 = (aBASE - aTYP) / aTYP
(3) with the aTYP used, and, with aTYP = 1, the simulator's truth (+0.377 % for this sweep,
within 0.02 % of sweep noise).
"""

from __future__ import annotations

from datetime import date
from pathlib import Path

import pytest
from sqlalchemy.orm import Session

from gyroqual.cli.simulate import write_run_csv
from gyroqual.domain.analysis.service import analyze_run_service, device_for_run
from gyroqual.domain.runs.service import ingest_run
from gyroqual.persistence.models import DatasheetLimit, Dut, GyroModel
from gyroqual.persistence.repositories import results as results_repo
from gyroqual.settings import Settings
from gyroqual.simulate.model import GyroParams
from gyroqual.simulate.procedures import simulate

DPS_PART = GyroParams(
    output_unit="dps",
    scale_factor_out_per_dps=1.0017,
    nominal_scale_factor_out_per_dps=1.0,
    zero_rate_output_out=0.0,
    ratiometric=False,  # a digital output in deg/s does not follow the supply
)


@pytest.mark.parametrize("stated", [None, 1.0, 1.001])
def test_dps_output_takes_a_typ_from_the_limit_or_one(
    session: Session, settings: Settings, tmp_path: Path, stated: float | None
) -> None:
    model = GyroModel(
        part_number="SIM-DPS", manufacturer="Virtual", iec_category=3, output_kind="dps"
    )
    session.add(model)
    session.flush()
    dut = Dut(model_id=model.id, serial_number="DPS-1")
    session.add(dut)
    if stated is not None:
        session.add(
            DatasheetLimit(
                model_id=model.id,
                item_code="4.4.2",
                typ=stated,
                unit="(deg/s)/(deg/s)",
                effective_from=date(2025, 1, 1),
            )
        )
    session.flush()
    sim = simulate("rate_sweep", seed=11, dut="DPS-1", params=DPS_PART)
    meta = {k: v for k, v in sim.meta.items() if k != "device"}  # a station sends none
    path = tmp_path / "dps_sweep.csv"
    write_run_csv(sim, path)
    run, _ = ingest_run(
        session=session, settings=settings, upload_path=path, filename=path.name, meta=meta
    )
    a_typ = 1.0 if stated is None else stated
    device = device_for_run(session, run=run, dut=dut, model=model)
    assert device.nominal_scale_factor == a_typ
    assert (device.scale_factor, device.scale_factor_source) == (None, None)  # 1 by definition

    assert analyze_run_service(session=session, run_id=run.id).status == "analyzed"
    rows = {r.key: r for r in results_repo.current_for_run(session, run_id=run.id)}
    isv = rows["initial_scale_factor_variation"]
    assert isv.status == "ok" and rows["symmetry_error"].status == "ok"
    a_base = float(rows["scale_factor"].value or 0.0)
    assert isv.value == pytest.approx((a_base - a_typ) / a_typ * 100.0, rel=1e-9)
    if stated is None:  # the simulator's truth, within the sweep's noise
        truth = sim.truth["initial_scale_factor_variation"]["value"]
        assert isv.value == pytest.approx(truth, abs=0.02)
