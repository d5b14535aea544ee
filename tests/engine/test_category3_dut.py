"""Every Table 4 item mandatory for category 3 gets a result, a verdict
and a figure, for one simulated category 3 DUT whose runs are stored and processed.

The virtual gyro (default industrial analogue part, V output, ratiometric) runs every
procedure of clause 5; sweeps at -40 and 85 degC and at 4.5 and 5.5 V give the multi-run
items 4.4.4 and 4.4.5; tilts parallel and orthogonal give 4.4.16. Limits are set around the
simulator's truth (printed in the simulator's truth dicts) with wide margins, so each item
whose record supports it passes; items the record cannot decide are inconclusive, with a
reason, and never "not measured".
"""

from __future__ import annotations

from dataclasses import replace
from datetime import date
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from sqlalchemy.orm import Session

from gyroqual.cli.simulate import write_run_csv
from gyroqual.domain.analysis.dut import process_run
from gyroqual.domain.catalogue.items import mandatory_items
from gyroqual.domain.figures.service import figures_for_run
from gyroqual.domain.runs.service import ingest_run
from gyroqual.persistence.models import DatasheetLimit, Dut, GyroModel, ResultRow
from gyroqual.persistence.repositories import results as results_repo
from gyroqual.persistence.repositories import verdicts as verdicts_repo
from gyroqual.settings import Settings
from gyroqual.simulate.model import GyroParams
from gyroqual.simulate.procedures import simulate

SERIAL = "SN-C3"
A0 = GyroParams().scale_factor_out_per_dps
TC = GyroParams().sf_tempco_per_degc

# item: (min, typ, max, unit, definition); truth of the default part in the comments
LIMITS: dict[str, tuple[float | None, float | None, float | None, str, str | None]] = {
    "4.4.2": (None, 0.0066, None, "V/(deg/s)", None),  # aTYP
    "4.4.3": (-5.0, None, 5.0, "%", None),  # +1.72 %
    "4.4.4": (-5.0, None, 5.0, "%", "variation_pct"),  # -1.3 .. +1.2 %
    "4.4.5": (None, None, 1.0, "%", None),  # ~0 % (raw output proportional to V)
    "4.4.7": (None, 0.01, None, "%", None),  # 0.0005 %, typ only
    "4.4.8": (None, 0.5, None, "%", None),  # 0.31 %, typ only
    "4.4.9": (None, None, 5.0, "%", None),  # 1.2 %
    "4.4.10": (None, 2.5, None, "V", None),  # 2.5016 V, typ only
    "4.4.11": (-1.0, None, 1.0, "deg/s", None),  # 0.245 deg/s
    "4.4.12": (-2.0, None, 2.0, "deg/s", "variation"),  # -0.11 .. 0.42 deg/s
    "4.4.13": (None, None, 0.5, "V", None),  # 0.0055 V
    "4.4.14": (-1.0, None, 1.0, "deg/s", None),  # +/-0.047 deg/s
    "4.4.15": (None, None, 1.0, "deg/s", None),  # 0.03 deg/s
    "4.4.16": (None, None, 1.0, "(deg/s)/g", None),  # 0.02 (deg/s)/g
    "4.4.17": (None, None, 2.0, "deg/s", None),  # 0.07 deg/s
    "4.4.18": (None, None, 0.1, "deg/s", "in_band_rms"),  # 0.025 deg/s
    "4.4.19": (None, None, 0.2, "deg/s", None),  # 0.025 deg/s
    "4.4.20": (None, None, 0.5, "deg/sqrt(h)", "allan_tau1"),  # 0.15
    "4.4.21": (None, None, 60.0, "deg/h", "allan_min_over_0664"),  # 6.1 deg/h
    "4.4.22": (None, None, 2.0, "s", None),  # 0.215 s
    "4.4.23": (10.0, None, None, "Hz", "bandwidth_3db"),  # 109 Hz
    "4.4.25": (None, None, 1.0, "deg/s", None),  # 0.03 deg/s
}


def limit_rows(model_id: int) -> list[DatasheetLimit]:
    """The datasheet rows of :data:`LIMITS` for ``model_id`` (the worker test and the engine
    bench seed the same part)."""
    return [
        DatasheetLimit(
            model_id=model_id,
            item_code=code,
            min=lo,
            typ=typ,
            max=hi,
            unit=unit,
            definition=definition,
            effective_from=date(2025, 1, 1),
        )
        for code, (lo, typ, hi, unit, definition) in LIMITS.items()
    ]


def _sweep(temp: float | None = None, volts: float | None = None, seed: int = 1) -> Any:
    p = GyroParams()
    if temp is not None:
        p = replace(p, scale_factor_out_per_dps=A0 * (1 + TC * (temp - 25.0)))
    run = simulate("rate_sweep", seed=seed, dut=SERIAL, params=p)
    if temp is not None:
        run.channels["temp"] = np.full_like(run.channels["temp"], temp)
        run.meta["conditions"]["ambient_temp_degc"] = temp
    if volts is not None:
        # a ratiometric part's raw output is proportional to its supply (18)
        run.channels["out"] = run.channels["out"] * volts / p.v_base_v
        run.channels["vdd"] = np.full_like(run.channels["vdd"], volts)
        run.meta["conditions"]["nominal_supply_v"] = volts
    return run


def _runs() -> list[Any]:
    o = {"dut": SERIAL}
    return [
        _sweep(seed=1),
        _sweep(temp=-40.0, seed=2),
        _sweep(temp=85.0, seed=3),
        _sweep(volts=4.5, seed=4),
        _sweep(volts=5.5, seed=5),
        simulate("rate_hold", seed=6, **o),
        simulate("cross_axis", seed=7, **o),
        simulate("static", seed=8, warmup_s=60.0, data_length_s=600.0, **o),
        simulate("power_cycles", seed=9, **o),
        simulate("power_on", seed=10, **o),
        simulate("thermal", seed=11, **o),
        simulate("supply_steps", seed=12, **o),
        simulate("tilt", seed=13, orientation="parallel", **o),
        simulate("tilt", seed=14, orientation="orthogonal", **o),
        simulate("frequency_response", seed=15, **o),
        simulate("resolution", seed=16, **o),
    ]


#: Items whose plot draws the datasheet limit in the plot's unit (linearity band, Bode limit
#: frequency, thermal band, repeatability and drift bands, start-up time, resolution,
#: cross-axis and g-sensitivity limits, ARW at tau = 1 s, bias instability).
DRAWN_LIMITS = frozenset(
    {"4.4.6", "4.4.9", "4.4.12", "4.4.14", "4.4.16", "4.4.17", "4.4.20", "4.4.21", "4.4.22"}
    | {"4.4.23", "4.4.25"}
)


@pytest.mark.slow
@pytest.mark.parametrize("db_backend", ["postgres"], indirect=True, scope="session")
def test_category3_dut_every_mandatory_item(
    db_backend: str, session: Session, settings: Settings, tmp_path: Path
) -> None:
    model = GyroModel(part_number="SIM-C3", manufacturer="Virtual", iec_category=3, output_kind="V")
    session.add(model)
    session.flush()
    dut = Dut(model_id=model.id, serial_number=SERIAL)
    session.add(dut)
    session.add_all(limit_rows(model.id))
    session.flush()
    run_ids = []
    for i, sim in enumerate(_runs()):
        path = tmp_path / f"{i:02d}_{sim.kind}.csv"
        write_run_csv(sim, path)  # the CLI's writer: axis as x/y/z, full precision
        run, created = ingest_run(
            session=session, settings=settings, upload_path=path, filename=path.name, meta=sim.meta
        )
        assert created
        out = process_run(session=session, run_id=run.id)
        assert out.run.status == "analyzed", (sim.kind, out.run.error)
        run_ids.append(run.id)
    final = out.dut_verdict
    assert final is not None

    mandatory = [i.code for i in mandatory_items(3, "V") if i.measurable]
    assert set(mandatory) == set(LIMITS)  # the limit set covers them all
    verdicts = {v.item: v for v in verdicts_repo.current_for_dut(session, dut_id=dut.id)}
    rows: dict[int, ResultRow] = {
        r.id: r for r in results_repo.current_for_dut(session, dut_id=dut.id)
    }
    figures = {rid: figures_for_run(session=session, run_id=rid) for rid in run_ids}
    for code in mandatory:
        v = verdicts.get(code)
        assert v is not None, f"{code}: no verdict"
        assert v.verdict != "not_measured", (code, v.reason)
        assert v.result_id in rows, (code, v.reason)
        res = rows[v.result_id]
        # a figure of the run behind the result (DUT-level results: of each source run)
        sources = [res.run_id] if res.run_id else [s["run_id"] for s in res.inputs["sources"]]
        assert all(figures[s] for s in sources), (code, sources)
        if code in DRAWN_LIMITS:
            # the plot that backs the verdict draws the item's limit and marks the value
            roles = {
                (t.get("meta") or {}).get("role")
                for s in sources
                for fig in figures[s].values()
                for t in fig["data"]
                if (t.get("meta") or {}).get("item") == code
            }
            assert "limit" in roles, (code, roles)
        if v.verdict == "inconclusive":
            assert v.reason, code
        else:
            assert v.verdict == "pass", (code, v.verdict, v.reason)
    # items defined at TBASE / VBASE are judged on the base sweep, not the -40/85 degC or
    # 4.5/5.5 V sweeps (those feed 4.4.4 and 4.4.5)
    for code in ("4.4.3", "4.4.8"):
        assert rows[verdicts[code].result_id or 0].run_id == run_ids[0], code
    # the record-length-limited items are the only ones allowed to be inconclusive
    undecided = {c for c in mandatory if verdicts[c].verdict == "inconclusive"}
    assert undecided <= {"4.4.21"}, {c: verdicts[c].reason for c in undecided}
    assert final.verdict == ("pass" if not undecided else "incomplete"), final.reasons
