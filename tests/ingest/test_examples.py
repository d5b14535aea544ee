"""docs/examples: one small file per run kind that parses as that kind, with a valid meta."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from gyroqual.runfiles.kinds import KINDS, RunKind
from gyroqual.runfiles.meta import RunMeta
from gyroqual.runfiles.parser import parse_run_file

EXAMPLES = Path(__file__).resolve().parents[2] / "docs" / "examples"


@pytest.mark.parametrize("kind", [k.value for k in RunKind])
def test_example_parses_as_its_kind(kind: str) -> None:
    path = EXAMPLES / f"{kind}.csv"
    # small files; the static record holds 4 h at 1 Hz (5.4.5.2 asks for at least 1 h, and
    # its noise readings need the hours: docs/standard-notes.md section 5.1)
    assert path.stat().st_size < (200_000 if kind == "static" else 50_000)
    run = parse_run_file(path, kind=kind)
    assert set(KINDS[RunKind(kind)].required) <= set(run.columns)
    assert run.n_rows >= 100
    meta = RunMeta.model_validate(json.loads((EXAMPLES / f"{kind}.meta.json").read_text()))
    assert meta.kind == kind


def test_every_example_file_is_for_a_kind() -> None:
    kinds = {k.value for k in RunKind}
    assert {p.stem for p in EXAMPLES.glob("*.csv")} == kinds
