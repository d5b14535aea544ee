"""The report's PDF pages as images (pdftoppm turns the PDF into PNG pages).

The lot of ``test_lot_report``: every page renders (``pdftoppm``, poppler-utils; skipped with
the reason when it is not installed, .ci/run installs it), the pages hold the expected tables
(text extracted from the PDF, page by page) and the figure pages hold their images, drawn in
colour (the plotly traces), while a table-only page is black on white.
"""

from __future__ import annotations

import io
import shutil
import subprocess
from pathlib import Path

import pytest
from sqlalchemy.orm import Session

from gyroqual.domain.reports.pdf import render_pdf
from gyroqual.domain.reports.service import lot_report, report_document

from .test_lot_report import stim_lot  # noqa: F401 - the fixture

HEADINGS = (
    "Datasheet limits (current versions)",
    "Test plan and specified conditions (Tables 5 to 8)",
    "Stations and equipment (Annex A)",
    "Results and verdicts per DUT",
    "Lot statistics",
    "Deviations and flags",
    "Figures",
    "Raw files",
)


def _coloured_fraction(png: Path) -> float:
    """Share of the page's pixels that are clearly coloured (not grey, not white)."""
    import numpy as np
    from PIL import Image

    with Image.open(png) as im:
        px = np.asarray(im.convert("RGB"), dtype=np.int16)
    spread = px.max(axis=2) - px.min(axis=2)
    return float((spread > 60).mean())


@pytest.mark.skipif(shutil.which("pdftoppm") is None, reason="pdftoppm (poppler-utils) missing")
def test_pdf_pages_render_with_tables_and_figures(
    session: Session,
    stim_lot: int,  # noqa: F811
    tmp_path: Path,
) -> None:
    from pypdf import PdfReader

    rep = lot_report(session=session, lot_id=stim_lot, generated_by="tester")
    doc = report_document(rep)
    pdf = tmp_path / "report.pdf"
    pdf.write_bytes(render_pdf(rep, document=doc))
    reader = PdfReader(io.BytesIO(pdf.read_bytes()))
    n_pages = len(reader.pages)
    subprocess.run(
        ["pdftoppm", "-png", "-r", "30", str(pdf), str(tmp_path / "page")],
        check=True,
        timeout=120,
    )
    pngs = sorted(tmp_path.glob("page-*.png"))
    assert len(pngs) == n_pages >= 3
    texts = [" ".join((p.extract_text() or "").split()) for p in reader.pages]
    for heading in HEADINGS:
        assert any(heading in t for t in texts), heading
    for t in texts:  # the report's own SHA-256 in every page footer
        assert doc["sha256"][:16] in t.replace(" ", "")
    with_images = [i for i, p in enumerate(reader.pages) if p.images]
    assert with_images and sum(len(reader.pages[i].images) for i in with_images) >= len(rep.figures)
    # the figure pages are drawn in colour; the first page (scope, tables) is not
    for i in with_images:
        assert _coloured_fraction(pngs[i]) > 0.002, f"page {i + 1} shows no coloured figure"
    assert 0 not in with_images and _coloured_fraction(pngs[0]) < 0.002
