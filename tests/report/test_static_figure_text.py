"""Titles of the figures rendered for the PDF report (the browser's plotly figures
drawn without a display): plotly's HTML line break is a new line, not printed markup."""

from __future__ import annotations

from gyroqual.domain.figures.static import plain_text


def test_plotly_line_break_becomes_a_new_line() -> None:
    # the scale-factor figure's residual axis (domain/figures/builders.py)
    assert plain_text({"text": "linearity error<br>[% of full scale]"}) == (
        "linearity error\n[% of full scale]"
    )
    assert plain_text("a<BR/>b <b>bold</b>") == "a\nb bold"
    assert plain_text(None) == "" and plain_text({"text": None}) == ""
    assert plain_text("rate [deg/s]") == "rate [deg/s]"
