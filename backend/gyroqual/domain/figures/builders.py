"""Plotly figure JSON of the measurements of IEC 62047-20 clause 5, built server-side.

Each builder takes the analysis :class:`~gyroqual.analysis.results.Series` of a run, its
results and (where a datasheet limit is drawn) the limit rows, and returns the figure as a
plain JSON-ready dict (``plotly.io.to_json`` then parsed: lists, NaN as null), so the same
figure serves the browser and the reports. Axis titles carry units.

- :func:`allan_figure`: Allan deviation (5.4.5.2, 5.4.5.3, IEEE 952), log-log, confidence
  band, the fitted -1/2 (N), 0 (B) and +1/2 (K) lines annotated with their values, and
  datasheet limit lines (ARW as a -1/2 line, bias instability as a level; a limit defined as
  the Allan minimum / 0.664 is drawn at limit x 0.664 on the curve).
- :func:`bode_figure`: gain and phase (5.5) on log frequency, -3 dB and -90 deg markers,
  the bandwidths and the gain peak.
- :func:`scale_factor_figure`: sweep points, least-squares line (5.1.3.1), CW / CCW lines
  (5.1.3.8) and the linearity residuals (5.1.3.6).
- :func:`bias_temperature_figure`: bias over temperature, up and down legs (5.3.3.6, 5.3.3.7).
- :func:`tilt_figure`: bias over the applied acceleration Alin = g0 sin(gamma) (5.3.3.8).
- :func:`psd_figure`: power spectral density or its square root (5.4.5.1), log-log.
- :func:`allan_overlay_figure`: the Allan curves of a lot on one plot, with limit lines.

Series column names follow the analysis modules (``tau_s``, ``adev_dps``, ``f_hz``,
``gain_db``, ``phase_deg``, ``rate_dps``, ``out_mean``, ``temp_degc``, ``bias_dps``, ...);
a few spellings are accepted for each, and a missing column raises ``ValueError`` naming the
series and the names looked for.

Text from user data (DUT serials in legends and category ticks, series column names) passes
through :func:`label_text`: plotly renders a subset of HTML in every text (``<a href>``,
``<b>``, ``<br>``), so a serial ``<a href=x>y</a>`` would become a link in a legend.
"""

from __future__ import annotations

import base64
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots
from plotly.utils import PlotlyJSONEncoder

from gyroqual.analysis.results import Result, Series
from gyroqual.domain.verdicts.judge import Limit
from gyroqual.domain.verdicts.units import IncompatibleUnits, convert

_LABEL_ESCAPES = str.maketrans({"&": "&amp;", "<": "&lt;", ">": "&gt;"})


def label_text(text: str) -> str:
    """``text`` from user data shown literally by plotly: ``&``, ``<``, ``>`` as entities
    (plotly's label syntax is a subset of HTML; it decodes these entities back)."""
    return text.translate(_LABEL_ESCAPES)


TEMPLATE = "plotly_white"
#: Bias instability B = Allan minimum / 0.664 (IEC 62047-20 5.4.5.3, sqrt(2 ln 2 / pi)).
BI_FACTOR = math.sqrt(2.0 * math.log(2.0) / math.pi)

Figure = dict[str, Any]

_TAU = ("tau_s", "tau")
_ADEV = ("adev_dps", "adev", "adev_deg_s", "sigma_dps")
_LOWER = ("adev_lower_dps", "lower_dps", "adev_lo_dps", "lower", "adev_lower", "ci_lower_dps")
_UPPER = ("adev_upper_dps", "upper_dps", "adev_hi_dps", "upper", "adev_upper", "ci_upper_dps")


def _plain(obj: Any) -> Any:
    """Numbers as plain lists (plotly 6 would write numpy arrays as base64 ``bdata``),
    non-finite values as None, so reports and tests read the figure without plotly.js."""
    if isinstance(obj, np.ndarray):
        return [_plain(v) for v in obj.tolist()]
    if isinstance(obj, dict):
        if "bdata" in obj and "dtype" in obj:
            arr = np.frombuffer(base64.b64decode(obj["bdata"]), dtype=np.dtype(obj["dtype"]))
            if "shape" in obj:
                arr = arr.reshape([int(n) for n in str(obj["shape"]).split(",")])
            return _plain(arr)
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_plain(v) for v in obj]
    if isinstance(obj, float | np.floating):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def _to_json(fig: go.Figure) -> Figure:
    out: Figure = json.loads(json.dumps(_plain(fig.to_plotly_json()), cls=PlotlyJSONEncoder))
    return out


def _col(series: Series, names: Sequence[str], *, required: bool = True) -> tuple[np.ndarray, str]:
    for n in names:
        if n in series.columns:
            return np.asarray(series.columns[n], dtype=float), str(series.units.get(n, ""))
    if required:
        raise ValueError(
            f"series {series.name!r}: no column among {list(names)} (has {sorted(series.columns)})"
        )
    return np.array([]), ""


def _find(results: Iterable[Result], key: str) -> Result | None:
    """The ok result of ``key``; the standard's reading before an alternative one."""
    found = [r for r in results if r.key == key and r.status == "ok" and r.value is not None]
    found.sort(key=lambda r: r.clause.startswith("IEEE") or r.qualifier in ("model_fit", "tangent"))
    return found[0] if found else None


def _in(value: float, unit: str, target: str) -> float | None:
    try:
        return convert(value, unit, target)
    except IncompatibleUnits:
        return None


def _rate_scale(unit: str, target: str = "deg/h") -> tuple[float, str]:
    """Factor taking a series in ``unit`` to ``target`` (deg/h), or (1, unit) if not a rate."""
    f = _in(1.0, unit, target) if unit else None
    return (f, target) if f is not None else (1.0, unit or "?")


def _axis(title: str, unit: str, *, log: bool = False) -> dict[str, Any]:
    d: dict[str, Any] = {"title": {"text": f"{title} [{unit}]" if unit else title}}
    if log:
        d["type"] = "log"
        d["exponentformat"] = "power"
    return d


def _finish(fig: go.Figure, title: str, *, xaxis: dict[str, Any], yaxis: dict[str, Any]) -> Figure:
    """Lay out a one-panel figure (template, title, both axes) and serialise it."""
    fig.update_layout(template=TEMPLATE, title={"text": title}, xaxis=xaxis, yaxis=yaxis)
    return _to_json(fig)


def _note(fig: go.Figure, text: str) -> None:
    """A note in the top right corner of the plot area (paper coordinates)."""
    fig.add_annotation(xref="paper", yref="paper", x=1.0, y=1.0, showarrow=False, text=text)


def _vline_log(fig: go.Figure, x: float, text: str, *, axis: str = "") -> None:
    """A vertical line at ``x`` on a log x axis with its label.

    On log axes plotly places shapes at data values but annotations at log10 of them
    (plotly.js shapes vs annotations; plotly.py #2580/#4012 for ``add_vline``), so the line
    is a shape at ``x`` and the label an annotation at ``log10(x)``.
    """
    fig.add_shape(
        type="line",
        xref=f"x{axis}",
        yref=f"y{axis} domain",
        x0=x,
        x1=x,
        y0=0.0,
        y1=1.0,
        line={"dash": "dot"},
    )
    fig.add_annotation(
        xref=f"x{axis}",
        yref=f"y{axis} domain",
        x=math.log10(x),
        y=1.0,
        text=text,
        showarrow=False,
        yanchor="bottom",
    )


# --- Allan deviation -------------------------------------------------------------------


def _allan_traces(
    fig: go.Figure, series: Series, name: str, *, band: bool, color: str | None = None
) -> tuple[np.ndarray, np.ndarray, str]:
    tau, _ = _col(series, _TAU)
    adev, unit = _col(series, _ADEV)
    f, shown = _rate_scale(unit)
    y = adev * f
    if band:
        lo, _ = _col(series, _LOWER, required=False)
        hi, _ = _col(series, _UPPER, required=False)
        if lo.size and hi.size:
            fig.add_trace(
                go.Scatter(
                    x=np.concatenate([tau, tau[::-1]]),
                    y=np.concatenate([hi * f, (lo * f)[::-1]]),
                    fill="toself",
                    mode="lines",
                    line={"width": 0},
                    fillcolor="rgba(31,119,180,0.2)",
                    name="confidence interval",
                    hoverinfo="skip",
                    meta={"role": "confidence_band"},
                )
            )
    line: dict[str, Any] = {"color": color} if color else {}
    fig.add_trace(
        go.Scatter(x=tau, y=y, mode="lines+markers", name=name, line=line, meta={"role": "adev"})
    )
    return tau, y, shown


def _limit_lines(fig: go.Figure, limits: Sequence[Limit], tau: np.ndarray, unit: str) -> None:
    if tau.size == 0:
        return
    t = np.geomspace(float(np.nanmin(tau)), float(np.nanmax(tau)), 50)
    for lim in limits:
        if lim.max is None:
            continue
        if lim.item_code == "4.4.21":
            level = _in(lim.max, lim.unit, unit)
            if level is None:
                continue
            over = lim.definition in (None, "allan_min_over_0664")
            y_line = level * BI_FACTOR if over else level
            text = f"BI limit {lim.max:g} {lim.unit}" + (
                " (Allan min / 0.664): curve min must stay below" if over else " (raw Allan min)"
            )
            fig.add_trace(
                go.Scatter(
                    x=t,
                    y=np.full_like(t, y_line),
                    mode="lines",
                    line={"dash": "dash", "color": "red"},
                    name=text,
                    meta={"role": "limit", "item": "4.4.21", "limit_id": lim.limit_id},
                )
            )
        elif lim.item_code == "4.4.20" and lim.definition in (None, "allan_tau1"):
            n = _in(lim.max, lim.unit, "deg/sqrt(h)")
            if n is None:
                continue
            # sigma(tau) = N / sqrt(tau): N [deg/sqrt(h)] = 60 sigma(1 s) [deg/s]
            sigma_dps = n / 60.0 / np.sqrt(t)
            fig.add_trace(
                go.Scatter(
                    x=t,
                    y=sigma_dps * convert(1.0, "deg/s", unit),
                    mode="lines",
                    line={"dash": "dash", "color": "darkred"},
                    name=f"ARW limit {lim.max:g} {lim.unit}",
                    meta={"role": "limit", "item": "4.4.20", "limit_id": lim.limit_id},
                )
            )


def allan_figure(
    series: Series,
    results: Sequence[Result] = (),
    limits: Sequence[Limit] = (),
    *,
    title: str = "Allan deviation",
) -> Figure:
    """Allan deviation, log-log, in deg/h over tau in s (5.4.5.2, 5.4.5.3, IEEE 952).

    Fitted lines from the results: ``arw`` N (deg/sqrt(h)): sigma = N / sqrt(tau) (slope
    -1/2, read at tau = 1 s); ``bias_instability_allan_minimum`` (or ``bias_instability`` x
    0.664) as the slope-0 level, annotated with B; ``rate_random_walk`` K (deg/h/sqrt(h)):
    sigma = K sqrt(tau / 3) (slope +1/2, read at tau = 3 s).
    """
    fig = go.Figure()
    tau, y_adev, unit = _allan_traces(fig, series, "ADEV", band=True)
    t = np.geomspace(float(np.nanmin(tau)), float(np.nanmax(tau)), 50) if tau.size else tau
    to_unit = convert(1.0, "deg/s", unit) if unit == "deg/h" else 1.0
    arw = _find(results, "arw")
    if arw is not None and t.size:
        n = _in(float(arw.value or 0.0), arw.unit, "deg/sqrt(h)")
        if n is not None:
            fig.add_trace(
                go.Scatter(
                    x=t,
                    y=n / 60.0 / np.sqrt(t) * to_unit,
                    mode="lines",
                    line={"dash": "dot"},
                    name="slope -1/2 (N)",
                    meta={"role": "fit", "slope": -0.5},
                )
            )
            # the -1/2 line at tau = 1 s: sigma(1 s) = N / 60 deg/s
            fig.add_annotation(
                x=0.0,
                y=math.log10(n / 60.0 * to_unit),
                text=f"N = {n:.4g} deg/sqrt(h)",
                showarrow=True,
            )
    bmin = _find(results, "bias_instability_allan_minimum")
    bi = _find(results, "bias_instability")
    level = None
    if bmin is not None:
        level = _in(float(bmin.value or 0.0), bmin.unit, unit)
    elif bi is not None:
        v = _in(float(bi.value or 0.0), bi.unit, unit)
        level = None if v is None else v * BI_FACTOR
    if level is not None and t.size:
        b_text = []
        if bi is not None:
            b_text.append(f"B = {bi.value:.4g} {bi.unit} (min / 0.664)")
        if bmin is not None:
            b_text.append(f"Allan min = {bmin.value:.4g} {bmin.unit}")
        fig.add_trace(
            go.Scatter(
                x=t,
                y=np.full_like(t, level),
                mode="lines",
                line={"dash": "dot"},
                name="slope 0 (B)",
                meta={"role": "fit", "slope": 0.0},
            )
        )
        finite = np.isfinite(y_adev) & (y_adev > 0)
        x_at = float(tau[finite][np.argmin(y_adev[finite])]) if finite.any() else float(t[0])
        fig.add_annotation(
            x=math.log10(x_at), y=math.log10(level), text="; ".join(b_text), showarrow=True
        )
    rrw = _find(results, "rate_random_walk")
    if rrw is not None and t.size:
        k = _in(float(rrw.value or 0.0), rrw.unit, "deg/h/sqrt(h)")
        if k is not None:
            # sigma [deg/h] = K [deg/h/sqrt(h)] sqrt(tau [h] / 3)
            y_k = k * np.sqrt(t / 3600.0 / 3.0) * (1.0 if unit == "deg/h" else 1.0 / 3600.0)
            fig.add_trace(
                go.Scatter(
                    x=t,
                    y=y_k,
                    mode="lines",
                    line={"dash": "dot"},
                    name="slope +1/2 (K)",
                    meta={"role": "fit", "slope": 0.5},
                )
            )
            fig.add_annotation(
                x=math.log10(float(t[-1])),
                y=math.log10(float(y_k[-1])),
                text=f"K = {k:.4g} deg/h/sqrt(h) (IEEE 952, beyond IEC 62047-20)",
                showarrow=True,
                # at the right end of the curve: the text runs to the left of its arrow
                xanchor="right",
            )
    _limit_lines(fig, limits, tau, unit)
    return _finish(
        fig,
        title,
        xaxis=_axis("averaging time tau", "s", log=True),
        yaxis=_axis("Allan deviation", unit, log=True),
    )


def allan_overlay_figure(
    curves: Sequence[tuple[str, Series]],
    limits: Sequence[Limit] = (),
    *,
    title: str = "Allan deviation of the lot",
) -> Figure:
    """The Allan curves of several DUTs (label, series) on one log-log plot, with limits;
    the labels (DUT serials) shown literally (:func:`label_text`)."""
    if not curves:
        raise ValueError("curves: at least one (label, series) pair is needed")
    fig = go.Figure()
    taus = []
    unit = ""
    for label, s in curves:
        tau, _, unit = _allan_traces(fig, s, label_text(label), band=False)
        taus.append(tau)
    _limit_lines(fig, limits, np.concatenate(taus), unit)
    return _finish(
        fig,
        title,
        xaxis=_axis("averaging time tau", "s", log=True),
        yaxis=_axis("Allan deviation", unit, log=True),
    )


# --- frequency response ------------------------------------------------------------------


def bode_figure(
    series: Series, results: Sequence[Result] = (), *, title: str = "Frequency response"
) -> Figure:
    """Bode gain (dB) and phase (deg) over log frequency (5.5, (30)).

    Markers: -3 dB on the gain, -90 deg on the phase, vertical lines at ``bandwidth_3db``
    and ``bandwidth_90deg``, the gain peak (``gain_peak`` at ``gain_peak_frequency``).
    """
    f, _ = _col(series, ("f_hz", "frequency_hz", "f"))
    gain, _ = _col(series, ("gain_db", "gain"))
    phase, _ = _col(series, ("phase_deg", "phase"))
    fig = make_subplots(rows=2, cols=1, shared_xaxes=True, vertical_spacing=0.08)
    fig.add_trace(
        go.Scatter(x=f, y=gain, mode="lines+markers", name="gain", meta={"role": "gain"}),
        row=1,
        col=1,
    )
    fig.add_trace(
        go.Scatter(x=f, y=phase, mode="lines+markers", name="phase", meta={"role": "phase"}),
        row=2,
        col=1,
    )
    fig.add_hline(y=-3.0, line_dash="dash", annotation_text="-3 dB", row=1, col=1)  # type: ignore[arg-type]
    fig.add_hline(y=-90.0, line_dash="dash", annotation_text="-90 deg", row=2, col=1)  # type: ignore[arg-type]
    for key, label, row in (("bandwidth_3db", "f-3dB", 1), ("bandwidth_90deg", "f-90deg", 2)):
        r = _find(results, key)
        if r is not None and r.value and r.value > 0:
            _vline_log(fig, r.value, f"{label} = {r.value:.4g} Hz", axis="" if row == 1 else "2")
    peak, fpeak = _find(results, "gain_peak"), _find(results, "gain_peak_frequency")
    if peak is not None and fpeak is not None and fpeak.value and fpeak.value > 0:
        peak_text = f"gain peak {peak.value:.3g} dB at {fpeak.value:.4g} Hz"
        fig.add_trace(
            go.Scatter(
                x=[fpeak.value],
                y=[peak.value],
                mode="markers",
                marker={"symbol": "triangle-up", "size": 10},
                text=[peak_text],
                name="gain peak",
                meta={"role": "gain_peak"},
            ),
            row=1,
            col=1,
        )
        # The peak sits at the top of the gain panel, where text above the marker would be
        # cut off: the label hangs below-left of it on an arrow (x at log10 f, log axis).
        fig.add_annotation(
            xref="x",
            yref="y",
            x=math.log10(fpeak.value),
            y=peak.value,
            text=peak_text,
            showarrow=True,
            ax=-60,
            ay=40,
        )
    fig.update_layout(template=TEMPLATE, title={"text": title})
    fig.update_xaxes(type="log", exponentformat="power")
    fig.update_xaxes(title_text="frequency [Hz]", row=2, col=1)
    fig.update_yaxes(title_text="gain [dB]", row=1, col=1)
    fig.update_yaxes(title_text="phase [deg]", row=2, col=1)
    return _to_json(fig)


# --- scale factor ---------------------------------------------------------------------


def scale_factor_figure(
    series: Series, results: Sequence[Result] = (), *, title: str = "Scale factor"
) -> Figure:
    """Sweep points with the least-squares line (5.1.3.1 (1)(2)), the CW and CCW lines
    (5.1.3.8, from ``series.meta['cw'|'ccw']`` slope/intercept) and, below, the linearity
    residuals in % of full scale (5.1.3.6 (8)(9))."""
    x, _ = _col(series, ("rate_dps",))
    y, out_unit = _col(series, ("out_mean", "out"))
    fit, _ = _col(series, ("fit",), required=False)
    lin, lin_unit = _col(series, ("linearity_error_pct",), required=False)
    fig = make_subplots(rows=2, cols=1, shared_xaxes=True, row_heights=[0.65, 0.35])
    fig.add_trace(
        go.Scatter(x=x, y=y, mode="markers", name="step means", meta={"role": "points"}),
        row=1,
        col=1,
    )
    sf = _find(results, "scale_factor")
    meta: Mapping[str, Any] = series.meta or {}
    a = sf.value if sf is not None else meta.get("scale_factor")
    b = meta.get("offset")
    order = np.argsort(x)
    if fit.size:
        name = "least-squares line" + (f" a = {a:.6g} {sf.unit if sf else ''}" if a else "")
        fig.add_trace(
            go.Scatter(x=x[order], y=fit[order], mode="lines", name=name, meta={"role": "fit"}),
            row=1,
            col=1,
        )
    elif a is not None and b is not None:
        fig.add_trace(
            go.Scatter(x=x[order], y=a * x[order] + b, mode="lines", name="least-squares line"),
            row=1,
            col=1,
        )
    for side, sel in (("cw", x > 0), ("ccw", x < 0)):
        sm = meta.get(side)
        if not isinstance(sm, Mapping) or not sel.any():
            continue
        xs = np.sort(np.append(x[sel], 0.0))
        fig.add_trace(
            go.Scatter(
                x=xs,
                y=sm["slope"] * xs + sm["intercept"],
                mode="lines",
                line={"dash": "dash"},
                name=f"{side.upper()} line a = {sm['slope']:.6g}",
                meta={"role": side},
            ),
            row=1,
            col=1,
        )
    if lin.size:
        fig.add_trace(
            go.Scatter(
                x=x, y=lin, mode="lines+markers", name="linearity error", meta={"role": "residuals"}
            ),
            row=2,
            col=1,
        )
    le = _find(results, "linearity_error_max")
    if le is not None:
        fig.add_annotation(
            xref="paper",
            yref="paper",
            x=1.0,
            y=0.28,
            showarrow=False,
            text=f"linearity error max = {le.value:.4g} {le.unit} of full scale",
        )
    fig.update_layout(template=TEMPLATE, title={"text": title})
    fig.update_xaxes(title_text="applied rate [deg/s]", row=2, col=1)
    fig.update_yaxes(title_text=f"output [{out_unit}]", row=1, col=1)
    # two lines: the residual panel is too short for the title on one
    fig.update_yaxes(
        title_text=f"linearity error<br>[{lin_unit or '% of full scale'}]", row=2, col=1
    )
    return _to_json(fig)


# --- bias over temperature, tilt ---------------------------------------------------------


def _loop_segments(idx: np.ndarray) -> np.ndarray:
    """Indices of one leg of the temperature profile as contiguous runs, each run started at
    the point before it (so the loop is drawn closed) and runs separated by -1 (a gap: the up
    leg TBASE-TMAX and its return TMIN-TBASE are not joined by a line across the plot)."""
    out: list[int] = []
    runs = np.split(idx, np.flatnonzero(np.diff(idx) != 1) + 1) if idx.size else []
    for run in runs:
        if out:
            out.append(-1)
        if int(run[0]) > 0:
            out.append(int(run[0]) - 1)
        out.extend(int(i) for i in run)
    return np.array(out, dtype=int)


def _take(col: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """``col[idx]`` with NaN (a line break in plotly) where ``idx`` is -1."""
    return np.where(idx < 0, np.nan, col[np.maximum(idx, 0)])


def bias_temperature_figure(
    series: Series, results: Sequence[Result] = (), *, title: str = "Bias over temperature"
) -> Figure:
    """Bias per temperature plateau along the profile TBASE-TMAX-TBASE-TMIN-TBASE, the up and
    down legs as separate traces (5.3.3.6, 5.3.3.7), with the hysteresis and coefficient."""
    temp, _ = _col(series, ("temp_degc", "level_degc"))
    bias, bunit = _col(series, ("bias_dps", "bias"))
    u, _ = _col(series, ("u_dps", "u"), required=False)
    leg, _ = _col(series, ("leg",), required=False)
    fig = go.Figure()
    groups = (
        (("up", leg >= 0), ("down", leg < 0))
        if leg.size
        else (("profile", np.ones_like(temp, bool)),)
    )
    for name, sel in groups:
        idx = _loop_segments(np.flatnonzero(sel))
        if not idx.size:
            continue
        err = {"type": "data", "array": _take(u, idx)} if u.size else None
        fig.add_trace(
            go.Scatter(
                x=_take(temp, idx),
                y=_take(bias, idx),
                error_y=err,
                mode="lines+markers",
                name=f"{name} leg",
                meta={"role": name},
            )
        )
    notes = []
    for key, label in (("bias_hysteresis", "hysteresis"), ("bias_temp_coefficient", "coefficient")):
        r = _find(results, key)
        if r is not None:
            notes.append(f"{label} = {r.value:.4g} {r.unit}")
    if notes:
        _note(fig, "; ".join(notes))
    return _finish(fig, title, xaxis=_axis("temperature", "degC"), yaxis=_axis("bias", bunit))


def tilt_figure(
    series: Series, results: Sequence[Result] = (), *, title: str = "Tilt response"
) -> Figure:
    """Bias over the applied acceleration Alin = g0 sin(gamma) (5.3.3.8, (28)) with the
    fitted line; the slope is the linear g sensitivity."""
    alin, _ = _col(series, ("alin_g",))
    bias, bunit = _col(series, ("bias_dps", "bias"))
    u, _ = _col(series, ("u_dps",), required=False)
    fit, _ = _col(series, ("fit_dps", "fit"), required=False)
    fig = go.Figure()
    fig.add_trace(
        go.Scatter(
            x=alin,
            y=bias,
            error_y={"type": "data", "array": u} if u.size else None,
            mode="markers",
            name="bias per tilt angle",
            meta={"role": "points"},
        )
    )
    if fit.size:
        o = np.argsort(alin)
        fig.add_trace(
            go.Scatter(
                x=alin[o], y=fit[o], mode="lines", name="least-squares line", meta={"role": "fit"}
            )
        )
    for key in ("g_sensitivity", "g_sensitivity_parallel", "g_sensitivity_orthogonal"):
        r = _find(results, key)
        if r is not None:
            _note(fig, f"{key} = {r.value:.4g} {r.unit}")
            break
    return _finish(
        fig,
        title,
        xaxis=_axis("applied acceleration Alin = g0 sin(gamma)", "g"),
        yaxis=_axis("bias", bunit),
    )


# --- PSD ---------------------------------------------------------------------------------


def psd_figure(
    series: Series, results: Sequence[Result] = (), *, title: str = "Power spectral density"
) -> Figure:
    """One-sided power spectral density (or amplitude density) over frequency, log-log
    (5.4.5.1, Figure 18), with the in-band noise, noise density and band edge annotated."""
    f, _ = _col(series, ("f_hz", "frequency_hz", "f"))
    p, punit = _col(series, ("psd_dps2_per_hz", "psd", "asd_dps_per_rthz", "asd", "density"))
    keep = f > 0
    fig = go.Figure()
    fig.add_trace(go.Scatter(x=f[keep], y=p[keep], mode="lines", name="PSD", meta={"role": "psd"}))
    notes = []
    for key in ("in_band_noise", "noise_density", "broadband_noise"):
        r = _find(results, key)
        if r is not None:
            notes.append(f"{key} = {r.value:.4g} {r.unit}")
    band = (series.meta or {}).get("band_hz")
    ibn = _find(results, "in_band_noise")
    if band is None and ibn is not None:
        # the band the in-band rms was taken over, [f_lo, f_hi] Hz (5.4.5.1)
        edges = (ibn.inputs or {}).get("band_hz")
        if isinstance(edges, list | tuple) and edges:
            band = edges[-1]
    if isinstance(band, int | float) and band > 0:
        _vline_log(fig, float(band), f"band {band:g} Hz")
    if notes:
        _note(fig, "; ".join(notes))
    return _finish(
        fig,
        title,
        xaxis=_axis("frequency", "Hz", log=True),
        yaxis=_axis("one-sided spectral density", punit, log=True),
    )


def series_figure(series: Series, *, title: str | None = None) -> Figure:
    """A plain plot of a series: its first column on x, every other numeric column on y
    (power cycles, power-on drift, supply steps, cross axis, rate hold)."""
    names = list(series.columns)
    if len(names) < 2:
        raise ValueError(f"series {series.name!r}: needs at least two columns, has {names}")
    x_name = names[0]
    x = np.asarray(series.columns[x_name], dtype=float)
    fig = go.Figure()
    for n in names[1:]:
        fig.add_trace(
            go.Scatter(
                x=x,
                y=np.asarray(series.columns[n], dtype=float),
                mode="lines+markers",
                name=label_text(f"{n} [{series.units.get(n, '')}]"),
                meta={"role": n},
            )
        )
    y_unit = str(series.units.get(names[1], ""))
    return _finish(
        fig,
        label_text(title or series.name),
        xaxis=_axis(label_text(x_name), label_text(str(series.units.get(x_name, "")))),
        yaxis=_axis(label_text(names[1]), label_text(y_unit)),
    )


# --- lot distributions ---------------------------------------------------------------------


def item_distribution_figure(
    item: str,
    values: Sequence[tuple[str, float]],
    *,
    unit: str,
    lower: float | None = None,
    upper: float | None = None,
    title: str | None = None,
) -> Figure:
    """The values of one item over a lot's DUTs (label, value in the limit's unit), one point
    per DUT, with the lot mean and the datasheet limits as lines; the labels (DUT serials)
    shown literally (:func:`label_text`)."""
    if not values:
        raise ValueError(f"values: item {item} has no value to draw")
    labels = [label_text(label) for label, _ in values]
    ys = np.array([v for _, v in values], dtype=float)
    fig = go.Figure()
    fig.add_trace(
        go.Scatter(x=labels, y=ys, mode="markers", name=f"{item} per DUT", meta={"role": "points"})
    )
    lines = [("lot mean", float(np.mean(ys)), "dot", "gray")]
    lines += [(f"limit {b:g} {unit}", b, "dash", "red") for b in (lower, upper) if b is not None]
    for name, level, dash, color in lines:
        fig.add_trace(
            go.Scatter(
                x=[labels[0], labels[-1]],
                y=[level, level],
                mode="lines",
                line={"dash": dash, "color": color},
                name=name,
                meta={"role": "mean" if name == "lot mean" else "limit", "item": item},
            )
        )
    return _finish(
        fig,
        title or f"{item} over the lot",
        xaxis=_axis("DUT", ""),
        yaxis=_axis(item, unit),
    )
