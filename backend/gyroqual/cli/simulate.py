"""``gyroqual simulate KIND --seed N --out DIR [--params P.json]``: a run from the virtual bench.

Writes ``run.csv`` (canonical columns, full float64 precision, ``axis`` as x/y/z),
``meta.json`` (the run's meta, as ``gyroqual analyze --meta`` and ``POST /api/v1/runs``
take it) and ``truth.json`` (the model's value of every result key, in result units).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
from pyarrow import csv as pa_csv

from gyroqual.cli import CliError
from gyroqual.runfiles.kinds import AXIS_NAMES, KINDS, RunKind
from gyroqual.simulate.model import GyroParams
from gyroqual.simulate.procedures import SimulatedRun, simulate

#: Column order of the written run file.
COLUMN_ORDER = ("t", "rate", "axis", "tilt", "temp", "vdd", "power", "ref", "out")


def write_run_csv(run: SimulatedRun, path: Path) -> None:
    """The run's channels as CSV, canonical names, floats in their shortest exact form.

    Written by Arrow's CSV writer (shortest round-trip decimal for every float64, so the
    parser reads back the very same values), ``axis`` as x/y/z, ``power`` as 0/1.
    """
    names = [c for c in COLUMN_ORDER if c in run.channels]
    arrays: list[pa.Array] = []
    for name in names:
        values = run.channels[name]
        if name == "axis":
            arrays.append(pa.array([AXIS_NAMES[float(v)] for v in values], type=pa.string()))
        elif name == "power":
            arrays.append(pa.array(values.astype(np.int8)))
        else:
            arrays.append(pa.array(np.asarray(values, dtype=np.float64)))
    header = (
        f"# gyroqual simulate {run.kind} --seed {run.seed}; "
        f"sample rate {run.sample_rate_hz:g} Hz; out in {run.meta['output_unit']}\n"
    )
    with open(path, "wb") as fh:
        fh.write(header.encode("utf-8"))
        fh.write((",".join(names) + "\n").encode("utf-8"))
        pa_csv.write_csv(
            pa.table(arrays, names=names),
            fh,
            write_options=pa_csv.WriteOptions(include_header=False, quoting_style="none"),
        )


def load_params(path: str | None) -> GyroParams:
    """GyroParams from a JSON object file (defaults for absent names); CliError if bad."""
    if path is None:
        return GyroParams()
    try:
        data: Any = json.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise CliError(f"cannot read --params {path}: {exc.strerror}") from None
    except json.JSONDecodeError as exc:
        raise CliError(f"--params {path}: not JSON ({exc.msg} at line {exc.lineno})") from None
    if not isinstance(data, dict):
        raise CliError(f"--params {path}: expected a JSON object of gyro parameters")
    try:
        return GyroParams.from_dict(data)
    except (TypeError, ValueError) as exc:
        raise CliError(f"--params {path}: {exc}") from None


def parse_options(items: list[str] | None) -> dict[str, Any]:
    """``NAME=VALUE`` procedure options; VALUE is read as JSON when it parses, else text."""
    options: dict[str, Any] = {}
    for item in items or []:
        name, sep, raw = item.partition("=")
        if not sep or not name:
            raise CliError(f"--option {item!r}: expected NAME=VALUE")
        try:
            options[name] = json.loads(raw)
        except json.JSONDecodeError:
            options[name] = raw
    return options


def run_simulate(
    kind: str,
    *,
    seed: int,
    out_dir: str | Path,
    params_path: str | None = None,
    options: dict[str, Any] | None = None,
) -> dict[str, Path]:
    """Simulate ``kind`` and write run.csv, meta.json, truth.json into ``out_dir``.

    ``options`` are keyword options of the kind's driver in ``gyroqual.simulate.procedures``
    (``dut``, step lengths, rates, ``orientation`` of a tilt run, ...).
    """
    try:
        RunKind(kind)
    except ValueError:
        raise CliError(
            f"unknown run kind {kind!r}; kinds are {', '.join(k.value for k in KINDS)}"
        ) from None
    params = load_params(params_path)
    try:
        run = simulate(kind, seed=seed, params=params, **(options or {}))
    except ValueError as exc:
        raise CliError(str(exc)) from None
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CliError(f"cannot create --out {out}: {exc.strerror}") from None
    paths = {"run": out / "run.csv", "meta": out / "meta.json", "truth": out / "truth.json"}
    write_run_csv(run, paths["run"])
    paths["meta"].write_text(json.dumps(run.meta, indent=2) + "\n", encoding="utf-8")
    truth = {
        "kind": run.kind,
        "seed": run.seed,
        "sample_rate_hz": run.sample_rate_hz,
        "results": run.truth,
        "info": run.info,
    }
    paths["truth"].write_text(json.dumps(truth, indent=2) + "\n", encoding="utf-8")
    return paths


def _simulate(args: argparse.Namespace) -> int:
    paths = run_simulate(
        args.kind,
        seed=args.seed,
        out_dir=args.out,
        params_path=args.params,
        options={**parse_options(args.option), **({"dut": args.dut} if args.dut else {})},
    )
    print(" ".join(str(p) for p in paths.values()))
    return 0


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "simulate",
        help="simulate a run of KIND on the virtual bench (run.csv, meta.json, truth.json)",
    )
    p.add_argument("kind", help=f"run kind: {', '.join(k.value for k in KINDS)}")
    p.add_argument("--seed", type=int, required=True, help="random seed (same seed, same run)")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--params", default=None, help="JSON object of gyro parameters (GyroParams)")
    p.add_argument("--dut", default=None, help="DUT serial number written to meta.json")
    p.add_argument(
        "--option",
        action="append",
        metavar="NAME=VALUE",
        help="procedure option (JSON value), e.g. orientation=orthogonal or step_s=20",
    )
    p.set_defaults(func=_simulate)
