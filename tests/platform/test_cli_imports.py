"""The command line imports only what the command given uses (``gyroqual.cli.COMMANDS``).

Each check runs in a fresh interpreter and counts the modules it loaded: no timing here (the
seconds are in ``make bench``, benchmarks/bench_cli.py).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import pytest

from gyroqual.cli import COMMANDS, build_parser, main

#: Packages that ``gyroqual analyze --help`` must not load: the web stack, the database, the
#: task queue, the report and figure libraries, and the analysis core's own dependencies.
HEAVY = (
    "fastapi",
    "starlette",
    "uvicorn",
    "sqlalchemy",
    "alembic",
    "psycopg",
    "celery",
    "redis",
    "matplotlib",
    "reportlab",
    "plotly",
    "numpy",
    "scipy",
    "numba",
    "pyarrow",
    "polars",
    "pydantic",
)

_PROBE = """
import json, sys
from gyroqual.cli import main
try:
    main(sys.argv[1:])
except SystemExit:
    pass
print(json.dumps(sorted(sys.modules)), file=sys.stderr)
"""


def _loaded_modules(*argv: str) -> set[str]:
    proc = subprocess.run(
        [sys.executable, "-c", _PROBE, *argv],
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    )
    return set(json.loads(proc.stderr.strip().splitlines()[-1]))


def _loaded_packages(*argv: str) -> set[str]:
    return {m.split(".")[0] for m in _loaded_modules(*argv)}


@pytest.mark.parametrize("argv", [("analyze", "--help"), ("simulate", "--help")])
def test_subcommand_help_loads_no_heavy_package(argv: tuple[str, ...]) -> None:
    loaded = _loaded_packages(*argv)
    assert "gyroqual" in loaded
    if argv[0] == "analyze":
        assert not loaded & set(HEAVY), sorted(loaded & set(HEAVY))
        # beyond the standard library: gyroqual and the interpreter's own start-up hooks only
        third_party = {
            m
            for m in loaded - set(sys.stdlib_module_names)
            if m not in {"gyroqual", "__main__"} and not m.startswith("_")
        }
        assert third_party == set(), sorted(third_party)
    else:  # the simulator needs numpy, never the web stack
        web = {"fastapi", "starlette", "sqlalchemy", "celery", "reportlab", "plotly"}
        assert not loaded & web, sorted(loaded & web)


def test_command_table_matches_what_the_modules_register() -> None:
    full = build_parser()
    actions = [a for a in full._actions if isinstance(a, argparse._SubParsersAction)]
    assert set(actions[0].choices) == set(COMMANDS)
    for command in COMMANDS:  # each command alone is found with its own module
        alone = build_parser(command)
        sub = next(a for a in alone._actions if isinstance(a, argparse._SubParsersAction))
        assert command in sub.choices


def test_analyze_of_a_static_run_loads_only_what_it_uses(tmp_path: Path) -> None:
    """A static run needs the parser, bias and noise (scipy.optimize and scipy.special): not
    scipy.stats (the chi-squared quantile comes from scipy.special) nor scipy.signal (only the
    frequency response uses it), and nothing of the web stack."""
    out = tmp_path / "static"
    argv = ["simulate", "static", "--seed", "5", "--out", str(out)]
    assert main([*argv, "--option", "warmup_s=60", "--option", "data_length_s=600"]) == 0
    loaded = _loaded_modules("analyze", str(out / "run.csv"), "--meta", str(out / "meta.json"))
    assert {"gyroqual.analysis.noise", "gyroqual.analysis.bias"} <= loaded
    unused = {
        "scipy.stats",
        "scipy.signal",
        "gyroqual.analysis.frequency_response",
        "fastapi",
        "starlette",
        "sqlalchemy",
        "celery",
        "redis",
        "matplotlib",
        "reportlab",
        "plotly",
    }
    assert not loaded & unused, sorted(loaded & unused)
