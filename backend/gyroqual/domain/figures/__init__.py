"""Plotly figure JSON for the browser and the reports, built from analysis series (one
purpose-built figure per series, each drawing the datasheet limits of the items it backs)."""

from gyroqual.domain.figures.builders import (
    BI_FACTOR,
    Figure,
    allan_figure,
    allan_overlay_figure,
    bias_temperature_figure,
    bode_figure,
    cross_axis_figure,
    power_cycles_figure,
    power_on_figure,
    psd_figure,
    rate_hold_figure,
    rate_hold_trace_figure,
    resolution_figure,
    scale_factor_figure,
    supply_steps_figure,
    tilt_figure,
)

__all__ = [
    "BI_FACTOR",
    "Figure",
    "allan_figure",
    "allan_overlay_figure",
    "bias_temperature_figure",
    "bode_figure",
    "cross_axis_figure",
    "power_cycles_figure",
    "power_on_figure",
    "psd_figure",
    "rate_hold_figure",
    "rate_hold_trace_figure",
    "resolution_figure",
    "scale_factor_figure",
    "supply_steps_figure",
    "tilt_figure",
]
