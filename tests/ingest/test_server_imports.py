"""The web process stays small until it analyses (server peak memory < 3x the arrays).

scipy and numba (the analysis core), plotly (figures), matplotlib and reportlab (PDF reports)
and pandas (which pyarrow's ``to_numpy`` imports when it is installed) cost some 250 MB of RSS
together; building the app and parsing a run file must import none of them. Checked in a fresh
interpreter, since the test session itself has imported everything.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

EXAMPLES = Path(__file__).resolve().parents[2] / "docs" / "examples"
HEAVY = ("scipy", "numba", "plotly", "pandas", "matplotlib", "reportlab")

_PROBE = """
import json, sys
from gyroqual.api.app import create_app
from gyroqual.runfiles.parser import parse_run_file
from gyroqual.settings import Settings

create_app(Settings(mode="embedded", database_url="sqlite:///{db}", data_dir="{data}"))
after_app = sorted(m for m in {heavy} if m in sys.modules)
for path, kind in {files}:
    parse_run_file(path, kind=kind)
after_parse = sorted(m for m in {heavy} if m in sys.modules)
print(json.dumps([after_app, after_parse]))
"""


def test_app_and_parser_import_no_analysis_stack(tmp_path: Path) -> None:
    files = [
        (str(EXAMPLES / "static.csv"), "static"),
        (str(EXAMPLES / "cross_axis.csv"), "cross_axis"),  # the axis column: pyarrow.compute
    ]
    code = _PROBE.format(db=tmp_path / "probe.db", data=tmp_path / "data", heavy=HEAVY, files=files)
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    after_app, after_parse = json.loads(out.stdout.strip().splitlines()[-1])
    assert after_app == [], f"create_app imported {after_app}"
    assert after_parse == [], f"parsing a run file imported {after_parse}"
