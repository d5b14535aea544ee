"""The evidence bundle of a lot's qualification report and its offline check.

:func:`build_bundle` writes a zip of ``report.pdf``, ``report.json``, ``report.csv`` (per DUT
x item: value, unit, uncertainty, limit, verdict, clause, algorithm version; from the same
document), every raw run file as uploaded (``raw/<run id>-<filename>``, byte-identical from
the raw store) and ``MANIFEST.sha256`` (``sha256sum`` format) of every other member.

:func:`verify_bundle` checks the manifest, each raw file's SHA-256 against the report JSON,
and recomputes the run-level results from the raw files with
:func:`gyroqual.analysis.procedures.analyze_run` (the run's ``analysis_input`` in the JSON),
comparing every value and uncertainty within :data:`REL_TOLERANCE`. It reads the bundle
only: no database, no network.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import re
import tempfile
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gyroqual.domain.csv_cells import number_cell, text_cell
from gyroqual.persistence.rawstore import RawStore

MANIFEST = "MANIFEST.sha256"
#: The audit chain's head when the bundle was made (``{"entries": n, "head": hash}``):
#: ``gyroqual verify-audit --bundle`` checks the trail still holds it.
AUDIT_HEAD = "audit-head.json"
#: A recomputed number holds when |a - b| <= REL_TOLERANCE * max(|a|, |b|) + ABS_TOLERANCE.
REL_TOLERANCE = 1e-9
ABS_TOLERANCE = 1e-12
#: Members are dated this (zip needs a date; a fixed one keeps the bytes reproducible).
_ZIP_DATE = (1980, 1, 1, 0, 0, 0)
_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")

CSV_COLUMNS = (
    "dut",
    "golden",
    "item",
    "name",
    "clause",
    "value",
    "unit",
    "uncertainty",
    "uncertainty_unit",
    "expanded_uncertainty",
    "lower_limit",
    "upper_limit",
    "verdict",
    "computed_verdict",
    "reason",
    "algorithm_version",
    "result_id",
)


def raw_member(run: Mapping[str, Any]) -> str:
    """The bundle member of a run's raw file: ``raw/<run id>-<safe filename>``."""
    name = _UNSAFE.sub("_", str(run.get("filename") or "")) or "run"
    return f"raw/{run['run_id']}-{name}"


def report_csv(document: Mapping[str, Any]) -> bytes:
    """One row per DUT x judged item of the report JSON (see :data:`CSV_COLUMNS`): the judged
    value in the limit's unit, the result's standard uncertainty in the result's unit, the
    expanded uncertainty the decision rule used (guarded acceptance), the limits, the verdict
    (the effective one: a reviewer's active override, else the computed one) and the computed
    verdict beside it. Text cells are neutralised against formula injection
    (:func:`gyroqual.domain.csv_cells.text_cell`); the number columns (value, uncertainty,
    expanded_uncertainty, lower_limit, upper_limit, result_id) stay numbers."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for d in document["duts"]:
        results = {r["result_id"]: r for r in d["results"]}
        for v in d["verdicts"]:
            r = results.get(v.get("result_id")) or {}
            w.writerow(
                [
                    text_cell(d["serial_number"]),
                    d["golden"],
                    text_cell(v["item"]),
                    text_cell(v["name"]),
                    text_cell(r.get("clause")),
                    number_cell(v["value"]),
                    text_cell(v["unit"]),
                    number_cell(r.get("uncertainty")),
                    text_cell(r.get("unit")) if r.get("uncertainty") is not None else "",
                    number_cell(v["expanded_uncertainty"]),
                    number_cell(v["lower"]),
                    number_cell(v["upper"]),
                    text_cell(v["verdict"]),
                    text_cell(v.get("computed_verdict") or v["verdict"]),
                    text_cell(v["reason"]),
                    text_cell(r.get("algorithm_version")),
                    v.get("result_id") or "",
                ]
            )
    return buf.getvalue().encode("utf-8")


def _info(name: str) -> zipfile.ZipInfo:
    info = zipfile.ZipInfo(name, date_time=_ZIP_DATE)
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = 0o644 << 16
    return info


def _member(zf: zipfile.ZipFile, name: str, data: bytes) -> None:
    zf.writestr(_info(name), data)


def build_bundle(
    out: Path | io.BufferedIOBase | io.BytesIO,
    *,
    document: Mapping[str, Any],
    pdf: bytes,
    store: RawStore,
    audit_head: Mapping[str, Any] | None = None,
) -> None:
    """Write the evidence bundle of ``document`` (its PDF ``pdf``) to ``out`` (see module
    doc); raw files stream from ``store`` in 1 MiB chunks. ``audit_head`` (the audit chain's
    head, :func:`gyroqual.domain.audit.service.chain_head`) is written as
    :data:`AUDIT_HEAD`, listed in the manifest like every member.

    Raises
    ------
    FileNotFoundError
        A raw file of the report is missing from the store.
    """
    sums: list[tuple[str, str]] = []
    with zipfile.ZipFile(out, "w") as zf:
        members = [
            ("report.pdf", pdf),
            ("report.json", json.dumps(document, indent=1).encode("utf-8")),
            ("report.csv", report_csv(document)),
        ]
        if audit_head is not None:
            members.append((AUDIT_HEAD, json.dumps(dict(audit_head), sort_keys=True).encode()))
        for name, data in members:
            _member(zf, name, data)
            sums.append((hashlib.sha256(data).hexdigest(), name))
        for run in document["runs"]:
            name = raw_member(run)
            h = hashlib.sha256()
            with open(store.get(run["sha256"]), "rb") as src, zf.open(_info(name), "w") as dst:
                while chunk := src.read(1 << 20):
                    h.update(chunk)
                    dst.write(chunk)
            sums.append((h.hexdigest(), name))
        _member(zf, MANIFEST, "".join(f"{s}  {n}\n" for s, n in sums).encode("utf-8"))


# --- verification ---------------------------------------------------------------------------


@dataclass
class Verification:
    """What :func:`verify_bundle` found: ``problems`` empty means the report holds."""

    problems: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    n_files: int = 0
    n_runs: int = 0
    n_numbers: int = 0

    @property
    def holds(self) -> bool:
        return not self.problems


def _close(a: float | None, b: float | None) -> bool:
    if a is None or b is None:
        return a is None and b is None
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return abs(a - b) <= REL_TOLERANCE * max(abs(a), abs(b)) + ABS_TOLERANCE


def _finite(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def _member_sha256(zf: zipfile.ZipFile, name: str) -> str:
    h = hashlib.sha256()
    with zf.open(name) as fh:
        while chunk := fh.read(1 << 20):
            h.update(chunk)
    return h.hexdigest()


def _manifest(zf: zipfile.ZipFile, v: Verification) -> None:
    names = set(zf.namelist())
    if MANIFEST not in names:
        v.problems.append(f"{MANIFEST} is missing")
        return
    listed: set[str] = set()
    for line in zf.read(MANIFEST).decode("utf-8").splitlines():
        digest, _, name = line.partition("  ")
        listed.add(name)
        if name not in names:
            v.problems.append(f"{name}: listed in {MANIFEST}, not in the bundle")
            continue
        got = _member_sha256(zf, name)
        v.n_files += 1
        if got != digest:
            v.problems.append(f"{name}: SHA-256 {got} differs from {MANIFEST} {digest}")
    for name in sorted(names - listed - {MANIFEST}):
        v.problems.append(f"{name}: in the bundle, not in {MANIFEST}")


def _document_hash(doc: Mapping[str, Any], v: Verification) -> None:
    from gyroqual.domain.reports.service import canonical_json

    body = {k: x for k, x in doc.items() if k != "sha256"}
    digest = hashlib.sha256(canonical_json(body)).hexdigest()
    if digest != doc.get("sha256"):
        v.problems.append(
            f"report.json: its content hashes to {digest}, the report states {doc.get('sha256')}"
        )


def _recompute_run(zf: zipfile.ZipFile, run: Mapping[str, Any], tmp: Path) -> dict[tuple, Any]:
    from gyroqual.analysis.conditions import Device
    from gyroqual.analysis.procedures import analyze_run
    from gyroqual.runfiles.meta import conditions_adapter
    from gyroqual.runfiles.parser import parse_run_file
    from gyroqual.runfiles.profile import ImportProfile

    spec = run["analysis_input"]
    path = tmp / f"run-{run['run_id']}"
    with zf.open(raw_member(run)) as src, open(path, "wb") as dst:
        while chunk := src.read(1 << 20):
            dst.write(chunk)
    profile = spec.get("profile")
    if profile is not None:
        profile = ImportProfile(**{**profile, "ignore": tuple(profile.get("ignore") or ())})
    parsed = parse_run_file(path, kind=spec["kind"], profile=profile, filename=run["filename"])
    analysis = analyze_run(
        spec["kind"],
        parsed.channels,
        conditions=conditions_adapter.validate_python(spec["conditions"] or {}),
        device=Device(**spec["device"]),
    )
    path.unlink()
    return {(r.key, r.qualifier or ""): r for r in analysis.results}


def verify_bundle(path: Path) -> Verification:
    """Check the evidence bundle at ``path`` offline (see module doc)."""
    from gyroqual.analysis.procedures import ALGORITHM_VERSION

    v = Verification()
    with zipfile.ZipFile(path) as zf:
        _manifest(zf, v)
        try:
            doc = json.loads(zf.read("report.json"))
        except (KeyError, ValueError) as exc:
            v.problems.append(f"report.json: cannot be read ({exc})")
            return v
        _document_hash(doc, v)
        names = set(zf.namelist())
        for run in doc["runs"]:
            member = raw_member(run)
            if member not in names:
                v.problems.append(f"run {run['run_id']}: raw file {member} is not in the bundle")
                continue
            digest = _member_sha256(zf, member)
            if digest != run["sha256"]:
                v.problems.append(
                    f"run {run['run_id']}: raw file {member} has SHA-256 {digest}, "
                    f"the report states {run['sha256']}"
                )
        versions = set(doc.get("software", {}).get("result_algorithm_versions") or [])
        if versions - {ALGORITHM_VERSION}:
            v.notes.append(
                f"the report's results were computed by algorithm version(s) "
                f"{', '.join(sorted(versions))}; the installed one is {ALGORITHM_VERSION}"
            )
        by_run: dict[int, list[tuple[str, Mapping[str, Any]]]] = {}
        for d in doc["duts"]:
            for r in d["results"]:
                if r.get("run_id") is not None:
                    by_run.setdefault(int(r["run_id"]), []).append((d["serial_number"], r))
        runs = {int(r["run_id"]): r for r in doc["runs"]}
        with tempfile.TemporaryDirectory(prefix="gyroqual-verify-") as tmp:
            for run_id, reported in sorted(by_run.items()):
                run = runs.get(run_id)
                if run is None or not run.get("analysis_input"):
                    v.problems.append(f"run {run_id}: the report has no analysis input for it")
                    continue
                if raw_member(run) not in names:
                    continue
                try:
                    again = _recompute_run(zf, run, Path(tmp))
                except Exception as exc:  # any failure of the recomputation is a finding, named
                    v.problems.append(f"run {run_id}: recomputing failed: {exc}")
                    continue
                v.n_runs += 1
                for serial, r in reported:
                    got = again.get((r["key"], r["qualifier"] or ""))
                    what = f"{serial} run {run_id} {r['key']}" + (
                        f" [{r['qualifier']}]" if r["qualifier"] else ""
                    )
                    if got is None:
                        v.problems.append(f"{what}: the recomputation gives no such result")
                        continue
                    for name, mine in (("value", got.value), ("uncertainty", got.uncertainty)):
                        v.n_numbers += 1
                        if not _close(_finite(mine), r[name]):
                            v.problems.append(
                                f"{what} {name}: report {r[name]!r}, recomputed {_finite(mine)!r}"
                            )
    return v
