"""``gyroqual generated``: the files generated from the code, checked (``--check``) or rewritten.

Three files are copies of what the code says, and ``make lint`` fails when one is stale:

- ``docs/access.md``: who may call each route (:func:`gyroqual.api.access.access_table`);
- ``frontend/src/api/schema.ts``: the TypeScript types of the OpenAPI document, made by the
  frontend's ``openapi-typescript`` (needs ``frontend/node_modules``);
- the table of README "Settings": one row per field of :class:`gyroqual.settings.Settings`,
  its default and its ``description`` (a field whose default is not a literal says how it
  is found in ``json_schema_extra["default_doc"]``).
"""

from __future__ import annotations

import argparse
import difflib
import json
import subprocess
import sys
import tempfile
from collections.abc import Callable
from enum import Enum
from functools import cache
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[3]
README = REPO / "README.md"
ACCESS_MD = REPO / "docs" / "access.md"
SCHEMA_TS = REPO / "frontend" / "src" / "api" / "schema.ts"
SETTINGS_HEADER = "| Variable | Default | Meaning |"


def _default_text(name: str, field: Any) -> str:
    extra = field.json_schema_extra
    if isinstance(extra, dict) and "default_doc" in extra:
        return str(extra["default_doc"])
    value = field.get_default(call_default_factory=True)
    if value is None or value == {} or value == []:
        raise ValueError(f"Settings.{name}: a default of {value!r} needs default_doc")
    if isinstance(value, bool):
        text = "true" if value else "false"
    elif isinstance(value, float) and value.is_integer():
        text = str(int(value))
    elif isinstance(value, Enum):
        text = str(value.value)
    else:
        text = str(value)
    return f"`{text}`"


def settings_table() -> str:
    """The README settings table, in the order of the fields of ``Settings``."""
    from gyroqual.settings import Settings

    prefix = str(Settings.model_config.get("env_prefix", ""))
    lines = [SETTINGS_HEADER, "|---|---|---|"]
    for name, field in Settings.model_fields.items():
        if not field.description:
            raise ValueError(f"Settings.{name} has no description")
        meaning = " ".join(field.description.split())
        lines.append(f"| `{prefix}{name.upper()}` | {_default_text(name, field)} | {meaning} |")
    return "\n".join(lines) + "\n"


def readme_with_settings(readme: str) -> str:
    """``readme`` with its settings table replaced by :func:`settings_table`."""
    lines = readme.splitlines(keepends=True)
    try:
        start = next(i for i, line in enumerate(lines) if line.rstrip("\n") == SETTINGS_HEADER)
    except StopIteration:
        raise ValueError(f"README.md: no settings table (a line {SETTINGS_HEADER!r})") from None
    end = start
    while end < len(lines) and lines[end].startswith("|"):
        end += 1
    return "".join(lines[:start]) + settings_table() + "".join(lines[end:])


@cache
def _app() -> Any:
    """One app for the access table and the OpenAPI document (built once: a few seconds)."""
    from gyroqual.api.app import create_app
    from gyroqual.settings import Settings

    return create_app(Settings(database_url="sqlite://"), frontend_dist=None)


def access_md() -> str:
    from gyroqual.api.access import access_table

    return access_table(_app().routes)


def schema_ts() -> str:
    """``schema.ts`` as ``npm run gen:api`` writes it (openapi-typescript of the OpenAPI)."""
    frontend = SCHEMA_TS.parents[2]
    if not (frontend / "node_modules" / ".bin" / "openapi-typescript").exists():
        raise RuntimeError("frontend/node_modules is missing: run `make frontend` (npm ci)")
    with tempfile.TemporaryDirectory() as tmp:
        spec, out = Path(tmp) / "openapi.json", Path(tmp) / "schema.ts"
        spec.write_text(json.dumps(_app().openapi(), indent=1))
        subprocess.run(
            ["npx", "--no-install", "openapi-typescript", str(spec), "-o", str(out)],
            cwd=frontend,
            check=True,
            capture_output=True,
        )
        return out.read_text()


#: Generated file -> a function of (its current text) giving what it should be.
TARGETS: dict[Path, Callable[[str], str]] = {
    README: readme_with_settings,
    ACCESS_MD: lambda _text: access_md(),
    SCHEMA_TS: lambda _text: schema_ts(),
}


def _generated(args: argparse.Namespace) -> int:
    stale = []
    for path, make in TARGETS.items():
        current = path.read_text() if path.exists() else ""
        expected = make(current)
        if current == expected:
            continue
        rel = path.relative_to(REPO)
        if args.check:
            stale.append(rel)
            diff = difflib.unified_diff(
                current.splitlines(keepends=True),
                expected.splitlines(keepends=True),
                f"{rel} (in the repository)",
                f"{rel} (generated)",
                n=1,
            )
            sys.stderr.writelines(list(diff)[:40])
        else:
            path.write_text(expected)
            print(f"wrote {rel}")
    if stale:
        names = ", ".join(str(p) for p in stale)
        print(f"stale: {names}; run `gyroqual generated` to rewrite", file=sys.stderr)
        return 1
    return 0


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "generated",
        help="rewrite docs/access.md, frontend/src/api/schema.ts and the README settings table",
    )
    p.add_argument("--check", action="store_true", help="change nothing; exit 1 if one is stale")
    p.set_defaults(func=_generated)
