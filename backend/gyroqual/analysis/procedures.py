"""One entry point for every run kind of IEC 62047-20 clause 5: :func:`analyze_run`.

Dispatches a run's canonical channels (``t``, ``out``, ``rate``, ``temp``, ``vdd``, ``tilt``,
``axis``, ``power``, ``ref``; units fixed by the run-file contract) to the family entry
point of its kind and returns one :class:`~gyroqual.analysis.results.RunAnalysis`:

=====================  ====================================================  ===========
kind                   family entry point(s)                                 clause
=====================  ====================================================  ===========
rate_sweep             scale_factor.analyze_rate_sweep                       5.1.4.1
rate_hold              scale_factor.analyze_rate_hold                        5.1.4.2
cross_axis             cross_axis.analyze_cross_axis                         5.2.5
static                 bias.analyze_static_bias + noise.analyze_noise        5.3.4.1, 5.4.5
power_cycles           bias.analyze_power_cycles                             5.3.4.2
power_on               bias.analyze_power_on                                 5.3.4.3
thermal                bias.analyze_thermal                                  5.3.4.4
supply_steps           bias.analyze_supply_steps                             5.3.4.4 f
tilt                   bias.analyze_tilt                                     5.3.4.5
frequency_response     frequency_response.analyze_frequency_response         5.5.5
resolution             resolution.analyze_resolution                         5.6.4
=====================  ====================================================  ===========

For ``static`` the noise family gets the record after ``conditions.warmup_time_s`` (for
``data_length_s`` when stated) on the tau grid ``conditions.tau_grid`` (default
``"octave+decade"``), converted to deg/s with
:func:`~gyroqual.analysis.scale_factor.conversion_scale_factor` (never guessed: a V or LSB
output without a scale factor raises ``ValueError``).

Pure: numpy arrays and frozen dataclasses in, a frozen dataclass out.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from gyroqual.analysis import bias, cross_axis, noise, resolution, scale_factor
from gyroqual.analysis.conditions import Conditions, Device
from gyroqual.analysis.kinds import KINDS
from gyroqual.analysis.results import Progress, Result, RunAnalysis, Series, part, report

#: Version of the analysis algorithms as a whole; stored with every result set. Raised
#: whenever a change can move a stored number or status (1.1: thermal plateaus from the
#: recorded temperature, cross-axis per-mounting bias, the octave+decade Allan tau grid,
#: noise readings the record does not resolve are inconclusive, uncertainties of the
#: judged items that had none).
ALGORITHM_VERSION = "1.1"

#: The run kinds, named after the standard's procedures (the run-file contract), in the
#: order of the registry :data:`gyroqual.analysis.kinds.KINDS`.
RUN_KINDS: tuple[str, ...] = tuple(kind.value for kind in KINDS)

#: Channels each kind cannot do without: the registry's required columns but ``t``, which
#: ``conditions.sample_rate_hz`` may replace (:data:`NEEDS_TIME`).
REQUIRED: dict[str, tuple[str, ...]] = {
    kind.value: tuple(c for c in spec.required if c != "t") for kind, spec in KINDS.items()
}
#: Share of a static run's analysis time taken by its bias family (5.3.4.1), the rest being
#: the noise family (5.4.5); measured on 1 h at 200 Hz. Only the progress reports use it.
STATIC_BIAS_SHARE = 0.5

#: Kinds whose analysis needs a time axis: those whose files require ``t`` (which
#: ``conditions.sample_rate_hz`` may replace here).
NEEDS_TIME = frozenset(kind.value for kind, spec in KINDS.items() if "t" in spec.required)


def _channel(channels: Mapping[str, np.ndarray], name: str, kind: str) -> np.ndarray:
    if name not in channels:
        raise ValueError(f"a {kind} run needs the channel {name!r}; it has {sorted(channels)}")
    return np.asarray(channels[name], dtype=float)


def _time(
    channels: Mapping[str, np.ndarray], conditions: Conditions, kind: str, n: int
) -> np.ndarray | None:
    if "t" in channels:
        return np.asarray(channels["t"], dtype=float)
    if conditions.sample_rate_hz is not None:
        return np.arange(n, dtype=float) / conditions.sample_rate_hz
    if kind in NEEDS_TIME:
        raise ValueError(
            f"a {kind} run needs the channel 't' (or conditions.sample_rate_hz); "
            f"it has {sorted(channels)}"
        )
    return None


def static_noise_window(t_s: np.ndarray, conditions: Conditions) -> tuple[slice, dict[str, Any]]:
    """The samples of a static record the noise family analyses (5.4.5.2: after warm-up)."""
    warmup = float(conditions.warmup_time_s or 0.0)
    lo = int(np.searchsorted(t_s, t_s[0] + warmup - 1e-9, side="left"))
    hi = t_s.size
    if conditions.data_length_s is not None:
        hi = int(np.searchsorted(t_s, t_s[0] + warmup + conditions.data_length_s, side="left"))
    return slice(lo, hi), {
        "noise_window_s": [float(t_s[lo] - t_s[0]), float(t_s[hi - 1] - t_s[0])]
        if hi > lo
        else None,
        "noise_samples": hi - lo,
        "noise_window": "after warmup_time_s, for data_length_s when stated (5.4.5.2)",
    }


def _static(
    ch: Mapping[str, np.ndarray],
    t: np.ndarray,
    conditions: Conditions,
    device: Device,
    progress: Progress | None = None,
) -> tuple[list[Result], dict[str, Series]]:
    out = _channel(ch, "out", "static")
    b = bias.analyze_static_bias(t_s=t, out=out, conditions=conditions, device=device)
    report(progress, STATIC_BIAS_SHARE)
    a, a_src = scale_factor.conversion_scale_factor(device, None, None)
    window, w_inputs = static_noise_window(t, conditions)
    seg_t = t[window]
    if seg_t.size < 3:
        raise ValueError(
            f"static: {seg_t.size} sample(s) after warmup_time_s; the noise analysis needs more"
        )
    dt = float(np.median(np.diff(seg_t)))
    n = noise.analyze_noise(
        out[window] / a,
        dt_s=dt,
        frequency_band_hz=device.frequency_band_hz,
        arw_tau_range_s=conditions.arw_tau_range_s,
        bias_instability_tau_range_s=conditions.bias_instability_tau_range_s,
        taus=conditions.tau_grid or noise.DEFAULT_TAU_GRID,
        progress=part(progress, STATIC_BIAS_SHARE, 1.0),
    )
    extra = {**w_inputs, "conversion_scale_factor": a, "conversion_source": a_src}
    noise_results = [replace(r, inputs={**r.inputs, **extra}) for r in n.results]
    return [*b.results, *noise_results], {**b.series, **n.series}


def _dispatch(
    kind: str,
    ch: Mapping[str, np.ndarray],
    conditions: Conditions,
    device: Device,
    progress: Progress | None,
) -> tuple[list[Result], dict[str, Series]]:
    out = _channel(ch, "out", kind)
    t = _time(ch, conditions, kind, out.size)
    vdd = ch.get("vdd")
    tt = t if t is not None else np.empty(0)  # kinds in NEEDS_TIME always have t here

    def rated(analyze: Callable[..., Any]) -> Callable[[], Any]:
        """A family fed the applied rate, with the time axis and supply when present."""
        return lambda: analyze(
            rate_dps=_channel(ch, "rate", kind),
            out=out,
            t_s=t,
            vdd_v=vdd,
            conditions=conditions,
            device=device,
        )

    def timed(analyze: Callable[..., Any], arg: str, channel: str) -> Callable[[], Any]:
        """A family fed the time axis and one required channel ``channel`` as ``arg``."""
        return lambda: analyze(
            t_s=tt,
            out=out,
            conditions=conditions,
            device=device,
            **{arg: _channel(ch, channel, kind)},
        )

    calls: dict[str, Callable[[], Any]] = {
        "rate_sweep": rated(scale_factor.analyze_rate_sweep),
        "rate_hold": rated(scale_factor.analyze_rate_hold),
        "cross_axis": lambda: cross_axis.analyze_cross_axis(
            rate_dps=_channel(ch, "rate", kind),
            out=out,
            axis=_channel(ch, "axis", kind),
            t_s=t,
            vdd_v=vdd,
            conditions=conditions,
            device=device,
        ),
        "power_cycles": timed(bias.analyze_power_cycles, "power", "power"),
        "power_on": lambda: bias.analyze_power_on(
            t_s=tt,
            out=out,
            conditions=conditions,
            device=device,
            power=_channel(ch, "power", kind) if "power" in ch else None,
        ),
        "thermal": timed(bias.analyze_thermal, "temp_degc", "temp"),
        "supply_steps": timed(bias.analyze_supply_steps, "vdd_v", "vdd"),
        "tilt": timed(bias.analyze_tilt, "tilt_deg", "tilt"),
        "frequency_response": timed(_frequency_response, "ref_dps", "ref"),
        "resolution": rated(resolution.analyze_resolution),
    }
    if kind == "static":
        assert t is not None
        return _static(ch, t, conditions, device, progress)
    family = calls[kind]()
    return list(family.results), dict(family.series)


def _frequency_response(**kwargs: Any) -> Any:
    """frequency_response.analyze_frequency_response, imported on first use (scipy.signal is
    the slowest import of the analysis core and only this kind needs it)."""
    from gyroqual.analysis import frequency_response

    return frequency_response.analyze_frequency_response(**kwargs)


def analyze_run(
    kind: str,
    channels: Mapping[str, np.ndarray],
    *,
    conditions: Conditions,
    device: Device,
    progress: Progress | None = None,
) -> RunAnalysis:
    """Every result of one run of ``kind`` (IEC 62047-20 clause 5, see the module table).

    Parameters
    ----------
    kind : run kind (``rate_sweep`` ... ``resolution``).
    channels : canonical channel name -> 1-D float array in the contract's units (``out``
        in ``device.output_unit``; ``axis`` as codes x = 0, y = 1, z = 2).
    conditions : the run's specified conditions (Tables 5 to 8).
    device : device facts (output unit, scale factor for conversion, datasheet values).
    progress : optional callback of the fraction done (0..1): a static run reports after
        its bias family and per block of Allan taus; every kind reports 1.0 at the end.

    Returns
    -------
    RunAnalysis with the family's results and series and :data:`ALGORITHM_VERSION`.

    Raises
    ------
    ValueError naming an unknown kind, a missing channel, or what the family rejects.
    """
    if kind not in REQUIRED:
        raise ValueError(f"unknown run kind {kind!r}; known: {', '.join(RUN_KINDS)}")
    for name in REQUIRED[kind]:
        _channel(channels, name, kind)
    results, series = _dispatch(kind, channels, conditions, device, progress)
    report(progress, 1.0)
    return RunAnalysis(
        kind=kind, results=tuple(results), series=series, algorithm_version=ALGORITHM_VERSION
    )
