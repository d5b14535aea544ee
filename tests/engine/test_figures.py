"""Figures are checked structurally: traces by role, log axes, units in titles, values in text."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gyroqual.analysis.results import Result, Series
from gyroqual.domain.figures import (
    allan_figure,
    allan_overlay_figure,
    bias_temperature_figure,
    bode_figure,
    psd_figure,
    scale_factor_figure,
    series_figure,
    tilt_figure,
)
from gyroqual.domain.verdicts import Limit

N_DSQH = 0.1  # ARW N in deg/sqrt(h): sigma(tau) = N / 60 / sqrt(tau) deg/s (IEC 5.4.5.2)
TAU = np.geomspace(0.01, 1000.0, 21)


def _allan_series(n_dsqh: float = N_DSQH) -> Series:
    sigma = n_dsqh / 60.0 / np.sqrt(TAU)
    floor = 0.3 / 3600.0  # flat part at 0.3 deg/h
    adev = np.sqrt(sigma**2 + floor**2)
    return Series(
        "allan",
        {
            "tau_s": TAU,
            "adev_dps": adev,
            "adev_lower_dps": 0.9 * adev,
            "adev_upper_dps": 1.1 * adev,
        },
        {"tau_s": "s", "adev_dps": "deg/s", "adev_lower_dps": "deg/s", "adev_upper_dps": "deg/s"},
    )


def _roles(fig: dict) -> list[str]:
    return [(t.get("meta") or {}).get("role", "") for t in fig["data"]]


def _trace(fig: dict, role: str) -> dict:
    return next(t for t in fig["data"] if (t.get("meta") or {}).get("role") == role)


def _texts(fig: dict) -> str:
    return " | ".join(a.get("text", "") for a in fig["layout"].get("annotations", []))


def test_allan_figure_log_log_with_fits_and_limits() -> None:
    results = [
        Result("arw", "4.4.20", "5.4.5.2", N_DSQH, "deg/sqrt(h)"),
        Result("bias_instability", "4.4.21", "5.4.5.3", 0.3 / 0.664, "deg/h"),
        Result("bias_instability_allan_minimum", "4.4.21", "5.4.5.3", 0.3, "deg/h"),
        Result("rate_random_walk", "", "IEEE 952 C", 2.0, "deg/h/sqrt(h)"),
    ]
    limits = [
        Limit("4.4.21", "deg/h", max=0.5, definition="allan_min_over_0664", limit_id=4),
        Limit("4.4.20", "deg/sqrt(h)", max=0.15, definition="allan_tau1", limit_id=5),
    ]
    fig = allan_figure(_allan_series(), results, limits)
    json.dumps(fig)  # plain JSON
    assert fig["layout"]["xaxis"]["type"] == "log" and fig["layout"]["yaxis"]["type"] == "log"
    assert "[s]" in fig["layout"]["xaxis"]["title"]["text"]
    assert "[deg/h]" in fig["layout"]["yaxis"]["title"]["text"]
    roles = _roles(fig)
    assert roles.count("fit") == 3 and "confidence_band" in roles and roles.count("limit") == 2
    adev = _trace(fig, "adev")
    # plotted in deg/h: the series at tau = 1 s (index 8: 4 points per decade from 0.01 s) is sqrt(0.1^2/60^2 + (0.3/3600)^2)*3600
    assert adev["x"][8] == pytest.approx(1.0)
    assert adev["y"][8] == pytest.approx(math.hypot(6.0, 0.3), rel=1e-12)
    slopes = {t["meta"]["slope"]: t for t in fig["data"] if t["meta"]["role"] == "fit"}
    # -1/2 line through N: 60 N / sqrt(tau) deg/h; at tau = 4 s that is 3 deg/h for N = 0.1
    arw_line = slopes[-0.5]
    xs, ys = np.array(arw_line["x"]), np.array(arw_line["y"])
    assert_allclose(ys, 6.0 / np.sqrt(xs), rtol=1e-12)
    assert_allclose(slopes[0.0]["y"], 0.3, rtol=1e-12)  # the raw minimum level
    # +1/2 line: K sqrt(tau [h] / 3) = 2 sqrt(3 / 3600 / 3) deg/h at tau = 3 s
    k_line = slopes[0.5]
    assert_allclose(
        np.array(k_line["y"]), 2.0 * np.sqrt(np.array(k_line["x"]) / 10800.0), rtol=1e-12
    )
    text = _texts(fig)
    assert "N = 0.1 deg/sqrt(h)" in text
    assert "B = 0.4518 deg/h" in text and "Allan min = 0.3 deg/h" in text
    assert "K = 2 deg/h/sqrt(h)" in text
    # K is read at the right end of the curve: its label runs leftwards, inside the plot
    (k_label,) = (a for a in fig["layout"]["annotations"] if a["text"].startswith("K = "))
    assert k_label["xanchor"] == "right" and k_label["x"] == pytest.approx(math.log10(1000.0))
    bi_limit = next(t for t in fig["data"] if t["meta"].get("item") == "4.4.21")
    # a limit defined as min / 0.664 is drawn on the curve at 0.5 * 0.664 = 0.332 deg/h
    assert_allclose(bi_limit["y"], 0.5 * math.sqrt(2 * math.log(2) / math.pi), rtol=1e-12)
    assert "0.5 deg/h" in bi_limit["name"]
    arw_limit = next(t for t in fig["data"] if t["meta"].get("item") == "4.4.20")
    assert_allclose(np.array(arw_limit["y"]), 9.0 / np.sqrt(np.array(arw_limit["x"])), rtol=1e-12)


def test_allan_missing_column_names_it() -> None:
    s = Series("allan", {"tau_s": TAU}, {"tau_s": "s"})
    with pytest.raises(ValueError, match="adev_dps"):
        allan_figure(s)


def test_allan_overlay_of_a_lot() -> None:
    curves = [(f"DUT {i}", _allan_series(0.1 + 0.01 * i)) for i in range(3)]
    raw = Limit("4.4.21", "deg/h", max=0.5, definition="allan_min_raw")
    fig = allan_overlay_figure(curves, [raw])
    assert [t["name"] for t in fig["data"][:3]] == ["DUT 0", "DUT 1", "DUT 2"]
    assert fig["layout"]["xaxis"]["type"] == "log"
    assert_allclose(fig["data"][3]["y"], 0.5, rtol=1e-12)  # raw-minimum limit: not scaled
    with pytest.raises(ValueError, match="at least one"):
        allan_overlay_figure([])


def test_bode_figure_markers_and_peak() -> None:
    f = np.geomspace(1.0, 1000.0, 31)
    # second-order response, fn = 100 Hz, zeta = 0.3: gain peak near fn sqrt(1 - 2 zeta^2)
    s = 1j * f / 100.0
    h = 1.0 / (s**2 + 2 * 0.3 * s + 1.0)
    series = Series(
        "bode",
        {"f_hz": f, "gain_db": 20 * np.log10(np.abs(h)), "phase_deg": np.degrees(np.angle(h))},
        {"f_hz": "Hz", "gain_db": "dB", "phase_deg": "deg"},
    )
    results = [
        Result("bandwidth_3db", "4.4.23", "5.5", 148.0, "Hz"),
        Result("bandwidth_90deg", "4.4.23", "5.5", 100.0, "Hz"),
        Result("gain_peak", "4.4.24", "5.5", 4.85, "dB"),
        Result("gain_peak_frequency", "4.4.24", "5.5", 90.6, "Hz"),
    ]
    fig = bode_figure(series, results)
    lay = fig["layout"]
    assert lay["xaxis"]["type"] == "log" and lay["xaxis2"]["type"] == "log"
    assert lay["xaxis2"]["title"]["text"] == "frequency [Hz]"
    assert lay["yaxis"]["title"]["text"] == "gain [dB]"
    assert lay["yaxis2"]["title"]["text"] == "phase [deg]"
    text = _texts(fig)
    assert "-3 dB" in text and "-90 deg" in text
    assert "f-3dB = 148 Hz" in text and "f-90deg = 100 Hz" in text
    ys = sorted(sh["y0"] for sh in lay["shapes"] if sh["type"] == "line" and sh["y0"] == sh["y1"])
    assert ys == [-90.0, -3.0]
    # vertical lines: shapes at the data value, labels at log10 of it (plotly log-axis rules)
    xs = {(sh["xref"], sh["x0"]) for sh in lay["shapes"] if sh.get("x0") == sh.get("x1")}
    assert {("x", 148.0), ("x2", 100.0)} <= xs
    labels = {a["text"]: a["x"] for a in lay["annotations"] if a["text"].startswith("f-")}
    assert labels["f-3dB = 148 Hz"] == pytest.approx(math.log10(148.0))
    peak = _trace(fig, "gain_peak")
    assert peak["x"] == [90.6] and "4.85 dB" in peak["text"][0]
    # the peak's label is an annotation on the gain panel pointing at (90.6 Hz, 4.85 dB),
    # placed below the marker so the top of the panel does not cut it off
    (label,) = (a for a in lay["annotations"] if a["text"].startswith("gain peak"))
    assert label["text"] == "gain peak 4.85 dB at 90.6 Hz"
    assert (label["xref"], label["yref"]) == ("x", "y")
    assert label["x"] == pytest.approx(math.log10(90.6)) and label["y"] == 4.85
    assert label["showarrow"] and label["ay"] > 0
    assert _roles(fig)[:2] == ["gain", "phase"]


def test_scale_factor_figure() -> None:
    x = np.array([-300.0, -200.0, -100.0, 0.0, 100.0, 200.0, 300.0])
    y = 100.0 * x + 5.0 + np.array([0.0, 3.0, -2.0, 0.0, 2.0, -3.0, 0.0])
    fit = 100.0 * x + 5.0
    fs = y[-1] - y[0]
    series = Series(
        "sweep",
        {"rate_dps": x, "out_mean": y, "fit": fit, "linearity_error_pct": (y - fit) / fs * 100},
        {
            "rate_dps": "deg/s",
            "out_mean": "LSB",
            "fit": "LSB",
            "linearity_error_pct": "% of full scale",
        },
        meta={
            "scale_factor": 100.0,
            "offset": 5.0,
            "cw": {"slope": 99.99, "intercept": 5.5},
            "ccw": {"slope": 100.01, "intercept": 4.5},
        },
    )
    # worst residual 3 LSB of FullScale 60000 LSB = 0.005 %
    results = [
        Result("scale_factor", "4.4.2", "5.1.3.1", 100.0, "LSB/(deg/s)"),
        Result("linearity_error_max", "4.4.6", "5.1.3.6", 0.005, "%"),
    ]
    fig = scale_factor_figure(series, results)
    roles = _roles(fig)
    assert roles == ["points", "fit", "cw", "ccw", "residuals"]
    cw = _trace(fig, "cw")
    assert min(cw["x"]) == 0.0 and max(cw["x"]) == 300.0
    assert cw["y"][-1] == pytest.approx(99.99 * 300 + 5.5)
    assert max(abs(v) for v in _trace(fig, "residuals")["y"]) == pytest.approx(0.005)
    assert "0.005 % of full scale" in _texts(fig)
    assert fig["layout"]["yaxis"]["title"]["text"] == "output [LSB]"
    assert fig["layout"]["xaxis2"]["title"]["text"] == "applied rate [deg/s]"
    assert fig["layout"]["yaxis2"]["title"]["text"] == "linearity error<br>[% of full scale]"


def test_bias_temperature_loop() -> None:
    # TBASE 25 -> TMAX 85 -> TBASE -> TMIN -40 -> TBASE; legs 0 start, 1 up, -1 down
    temp = np.array([25.0, 55.0, 85.0, 55.0, 25.0, -7.5, -40.0, -7.5, 25.0])
    leg = np.array([0, 1, 1, -1, -1, -1, 1, 1, 1], dtype=float)
    bias = 0.001 * temp + np.where(leg < 0, 0.002, 0.0)
    series = Series(
        "thermal_loop",
        {"temp_degc": temp, "bias_dps": bias, "u_dps": np.full(9, 1e-4), "leg": leg},
        {
            "temp_degc": "degC",
            "bias_dps": "deg/s",
            "u_dps": "deg/s",
            "leg": "1 up, -1 down, 0 start",
        },
    )
    results = [Result("bias_hysteresis", "4.4.15", "5.3.3.7", 0.002, "deg/s")]
    fig = bias_temperature_figure(series, results)
    assert _roles(fig) == ["up", "down"]
    down = _trace(fig, "down")
    # the down leg starts at the last up point (85 degC) so the loop is drawn closed
    assert down["x"][:2] == [85.0, 55.0]
    # the up leg TBASE -> TMAX and its return from TMIN are two runs: a gap (null) between
    # them, not a line from 85 degC across to -40 degC; the return starts at the last down
    # point so the loop closes there too
    up = _trace(fig, "up")
    assert up["x"] == [25.0, 55.0, 85.0, None, -7.5, -40.0, -7.5, 25.0]
    assert up["y"][3] is None and up["error_y"]["array"][3] is None
    assert up["y"][4] == pytest.approx(0.001 * -7.5 + 0.002)  # a down-leg point (hysteresis)
    assert "hysteresis = 0.002 deg/s" in _texts(fig)
    assert fig["layout"]["xaxis"]["title"]["text"] == "temperature [degC]"
    assert fig["layout"]["yaxis"]["title"]["text"] == "bias [deg/s]"


def test_tilt_figure() -> None:
    gamma = np.radians([-90.0, -45.0, 0.0, 45.0, 90.0])
    alin = np.sin(gamma)
    bias = 0.01 + 0.05 * alin
    series = Series(
        "tilt",
        {"alin_g": alin, "bias_dps": bias, "fit_dps": bias},
        {"alin_g": "g", "bias_dps": "deg/s", "fit_dps": "deg/s"},
    )
    fig = tilt_figure(series, [Result("g_sensitivity", "4.4.16", "5.3.3.8", 0.05, "(deg/s)/g")])
    assert _roles(fig) == ["points", "fit"]
    assert "g_sensitivity = 0.05 (deg/s)/g" in _texts(fig)
    assert "[g]" in fig["layout"]["xaxis"]["title"]["text"]


def test_psd_figure() -> None:
    f = np.linspace(0.0, 100.0, 101)
    psd = np.full_like(f, 1e-6)
    series = Series(
        "psd",
        {"f_hz": f, "psd": psd},
        {"f_hz": "Hz", "psd": "(deg/s)^2/Hz"},
        meta={"band_hz": 50.0},
    )
    results = [Result("in_band_noise", "4.4.18", "5.4.5.1", math.sqrt(1e-6 * 50), "deg/s")]
    fig = psd_figure(series, results)
    assert fig["layout"]["xaxis"]["type"] == "log" and fig["layout"]["yaxis"]["type"] == "log"
    assert len(fig["data"][0]["x"]) == 100  # f = 0 dropped on the log axis
    assert "(deg/s)^2/Hz" in fig["layout"]["yaxis"]["title"]["text"]
    # rms in band = sqrt(1e-6 * 50) = 0.007071
    assert "in_band_noise = 0.007071 deg/s" in _texts(fig) and "band 50 Hz" in _texts(fig)


def test_series_figure_generic() -> None:
    series = Series(
        "power_cycles",
        {"cycle": np.array([1.0, 2.0, 3.0]), "bias_dps": np.array([0.1, 0.12, 0.09])},
        {"cycle": "-", "bias_dps": "deg/s"},
    )
    fig = series_figure(series)
    assert fig["data"][0]["y"] == [0.1, 0.12, 0.09]
    assert fig["layout"]["yaxis"]["title"]["text"] == "bias_dps [deg/s]"
    with pytest.raises(ValueError, match="two columns"):
        series_figure(Series("one", {"a": np.zeros(2)}, {"a": "s"}))


def test_psd_band_from_the_in_band_result() -> None:
    f = np.linspace(1.0, 100.0, 100)
    series = Series(
        "psd",
        {"f_hz": f, "psd_dps2_per_hz": np.full_like(f, 1e-6)},
        {"f_hz": "Hz", "psd_dps2_per_hz": "(deg/s)^2/Hz"},
    )
    r = Result(
        "in_band_noise", "4.4.18", "5.4.5.1", 0.007, "deg/s", inputs={"band_hz": [0.0, 40.0]}
    )
    assert "band 40 Hz" in _texts(psd_figure(series, [r]))


def test_user_text_is_shown_literally_not_as_plotly_markup() -> None:
    """plotly renders a subset of HTML in legends, ticks and titles: a DUT serial
    ``<a href=x>y</a>`` must stay text (entities, which plotly decodes), in the overlay
    legend and the lot distribution's category ticks; the PDF renderer prints it as typed."""
    from gyroqual.domain.figures.builders import item_distribution_figure, label_text
    from gyroqual.domain.figures.static import plain_text, render_png

    serial = "<a href=x>y</a>"
    escaped = "&lt;a href=x&gt;y&lt;/a&gt;"
    assert label_text(serial) == escaped and label_text("R&D $5") == "R&amp;D $5"
    fig = allan_overlay_figure([(serial, _allan_series()), ("SN-2", _allan_series(0.2))])
    assert [t["name"] for t in fig["data"][:2]] == [escaped, "SN-2"]
    assert "<a" not in json.dumps(fig)
    dist = item_distribution_figure("4.4.6", [(serial, 0.1), ("SN-2", 0.2)], unit="deg/h")
    assert dist["data"][0]["x"] == [escaped, "SN-2"]
    assert "<a" not in json.dumps(dist)
    # the PDF side: entities back to characters, a lone '$' no mathtext
    assert plain_text({"text": escaped}) == serial
    assert render_png(fig)[:8] == b"\x89PNG\r\n\x1a\n"
    assert render_png(allan_overlay_figure([("$x$ & <b>", _allan_series())]))[:4] == b"\x89PNG"
