"""``gyroqual generated``: the README settings table is what ``Settings`` says, and ``--check``
fails on a stale generated file without touching it (``make lint`` runs it)."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

from gyroqual.cli import generated
from gyroqual.settings import Settings

REPO = Path(__file__).resolve().parents[2]


def test_readme_settings_table_is_fresh() -> None:
    readme = (REPO / "README.md").read_text()
    assert generated.readme_with_settings(readme) == readme


def test_one_row_per_setting_with_its_default_and_description() -> None:
    rows = generated.settings_table().splitlines()[2:]
    assert len(rows) == len(Settings.model_fields)
    # lease_s = 60.0 s, shown as the integer a user types; booleans as the environment spells them
    assert any(r.startswith("| `GYROQUAL_LEASE_S` | `60` | ") for r in rows)
    assert any(r.startswith("| `GYROQUAL_COOKIE_SECURE` | `false` | ") for r in rows)
    # a default that is not a literal says how it is found
    assert "| `GYROQUAL_MAX_DECOMPRESSED_BYTES` | the upload limit | " in generated.settings_table()
    description = Settings.model_fields["heartbeat_s"].description
    assert f"| `GYROQUAL_HEARTBEAT_S` | `15` | {description} |" in rows


def test_check_fails_on_a_stale_table_and_rewrite_repairs_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    fresh = (REPO / "README.md").read_text()
    row = next(line for line in fresh.splitlines() if line.startswith("| `GYROQUAL_LEASE_S`"))
    stale = fresh.replace(row, "| `GYROQUAL_LEASE_S` | `30` | an outdated meaning |")
    readme = tmp_path / "README.md"
    readme.write_text(stale)
    monkeypatch.setattr(generated, "REPO", tmp_path)
    monkeypatch.setattr(generated, "TARGETS", {readme: generated.readme_with_settings})

    assert generated._generated(argparse.Namespace(check=True)) == 1
    err = capsys.readouterr().err
    assert "stale: README.md" in err and "an outdated meaning" in err
    assert readme.read_text() == stale  # --check changes nothing

    assert generated._generated(argparse.Namespace(check=False)) == 0
    assert readme.read_text() == fresh  # only the table changed, back to what Settings says
    assert generated._generated(argparse.Namespace(check=True)) == 0


def test_a_setting_without_description_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    field = Settings.model_fields["lease_s"]
    monkeypatch.setattr(field, "description", None)
    with pytest.raises(ValueError, match=r"Settings\.lease_s has no description"):
        generated.settings_table()
