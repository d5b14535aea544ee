"""The Allan tau grid of a static run (docs/run-files.md, ``conditions.tau_grid``): chosen in
the meta, replaced by ``gyroqual analyze --tau-grid``, refused by name when unknown."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

from gyroqual.cli import main
from gyroqual.runfiles.meta import RunMeta

EXAMPLES = Path(__file__).resolve().parents[2] / "docs" / "examples"


def _taus(capsys: pytest.CaptureFixture[str], *extra: str) -> tuple[np.ndarray, str]:
    argv = ["analyze", str(EXAMPLES / "static.csv"), "--meta", str(EXAMPLES / "static.meta.json")]
    assert main([*argv, *extra]) == 0
    allan = json.loads(capsys.readouterr().out)["series"]["allan"]
    return np.asarray(allan["columns"]["tau_s"]), allan["meta"]["tau_grid"]


def test_cli_tau_grid_replaces_the_default(capsys: pytest.CaptureFixture[str]) -> None:
    # the static example: 14 400 samples at 1 Hz, so every grid runs to m <= 14 399 // 3 = 4799
    tau, grid = _taus(capsys)
    assert grid == "octave+decade"
    octave = 2.0 ** np.arange(13)  # 1 .. 4096 s
    assert set(octave) <= set(tau.tolist()) and {1.0, 13.0, 20.0, 32.0, 50.0} <= set(tau)
    tau, grid = _taus(capsys, "--tau-grid", "octave")
    assert grid == "octave" and tau.tolist() == octave.tolist()
    tau, grid = _taus(capsys, "--tau-grid", "decade")
    assert grid == "decade" and 64.0 not in tau and 63.0 in tau  # 10^1.8 = 63.1


def test_unknown_tau_grid_is_refused_naming_the_field() -> None:
    meta = json.loads((EXAMPLES / "static.meta.json").read_text())
    meta["conditions"]["tau_grid"] = "third-octave"
    with pytest.raises(ValidationError) as err:
        RunMeta.model_validate(meta)
    assert err.value.errors()[0]["loc"][:2] == ("conditions", "tau_grid")
    meta["conditions"]["tau_grid"] = "octave"
    assert RunMeta.model_validate(meta).conditions.tau_grid == "octave"
