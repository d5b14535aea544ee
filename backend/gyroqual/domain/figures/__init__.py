"""Plotly figure JSON for the browser and the reports, built from analysis series."""

from gyroqual.domain.figures.builders import (
    BI_FACTOR,
    Figure,
    allan_figure,
    allan_overlay_figure,
    bias_temperature_figure,
    bode_figure,
    psd_figure,
    scale_factor_figure,
    series_figure,
    tilt_figure,
)

__all__ = [
    "BI_FACTOR",
    "Figure",
    "allan_figure",
    "allan_overlay_figure",
    "bias_temperature_figure",
    "bode_figure",
    "psd_figure",
    "scale_factor_figure",
    "series_figure",
    "tilt_figure",
]
