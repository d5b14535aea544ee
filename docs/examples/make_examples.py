"""Write one small example run file (+ its meta) per run kind into docs/examples/.

A plain numpy model of a rate gyro (scale factor 1.0 output deg/s per deg/s with a small
offset, white noise), driven the way each procedure of IEC 62047-20 clause 5 is run, cut
short so each file stays below 50 KB, and carrying in its meta the device facts its results
need (aTYP, measurement range, nominal bias), so that every result of every example is `ok`.
The static record is the exception in length: 4 h at 1 Hz (5.4.5.2 asks for at least 1 h),
with the four IEEE 952 noise terms the simulator makes (quantisation, white, flicker, random
walk) strong enough that this record resolves each of them. Seeded: re-running writes
identical files.

    .venv/bin/python docs/examples/make_examples.py   (gyroqual installed: its noise generators)
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from gyroqual.simulate.model import (
    angle_quantization_noise,
    flicker_noise,
    random_walk_noise,
    white_noise,
)

HERE = Path(__file__).resolve().parent
RNG = np.random.default_rng(62047)
BIAS_DPS = 0.05
NOISE_DPS = 0.02


def noise(n: int) -> np.ndarray:
    return NOISE_DPS * RNG.standard_normal(n)


def steps(levels: list[float], per_step: int, fs_hz: float) -> tuple[np.ndarray, np.ndarray]:
    level = np.repeat(np.asarray(levels, dtype=float), per_step)
    t = np.arange(len(level)) / fs_hz
    return t, level


def write_csv(name: str, columns: dict[str, np.ndarray], fmt: dict[str, str], comment: str) -> None:
    names = list(columns)
    n = len(columns[names[0]])
    lines = [f"# {comment}", ",".join(names)]
    for i in range(n):
        cells = []
        for c in names:
            v = columns[c][i]
            cells.append(v if isinstance(v, str) else format(float(v), fmt.get(c, ".6f")))
        lines.append(",".join(cells))
    (HERE / f"{name}.csv").write_text("\n".join(lines) + "\n", encoding="utf-8")


def write_meta(name: str, kind: str, conditions: dict[str, object], **extra: object) -> None:
    meta = {"dut": "SN-0001", "kind": kind, "output_unit": "dps", "conditions": conditions}
    meta.update(extra)
    (HERE / f"{name}.meta.json").write_text(json.dumps(meta, indent=2) + "\n", encoding="utf-8")


def main() -> None:
    fs = 10.0
    # 5.1.4.1 rate sweep: CCW to CW steps, 20 samples each
    rates = [-100.0, -50.0, -20.0, -10.0, -5.0, 0.0, 5.0, 10.0, 20.0, 50.0, 100.0]  # n = 5
    t, rate = steps(rates, 20, fs)
    out = BIAS_DPS + 1.001 * rate + 2e-6 * rate**2 + noise(len(t))
    write_csv(
        "rate_sweep",
        {"t": t, "out": out, "rate": rate},
        {"t": ".1f", "rate": ".1f"},
        "rate_sweep (5.1.4.1): stepped rates CCW to CW, 2 s per step at 10 Hz",
    )
    write_meta(
        "rate_sweep",
        "rate_sweep",
        {"rates_dps": rates, "settle_time_s": 0.5, "t_base_degc": 25.0},
        device={"nominal_scale_factor": 1.0},  # aTYP (4.4.2) of (3) and (17)
    )

    # 5.1.4.2 rate hold: two held rates
    t, rate = steps([50.0, -50.0], 200, fs)
    out = BIAS_DPS + 1.001 * rate + noise(len(t))
    write_csv(
        "rate_hold",
        {"t": t, "out": out, "rate": rate},
        {"t": ".1f", "rate": ".1f"},
        "rate_hold (5.1.4.2): held rates for scale factor stability",
    )
    write_meta(
        "rate_hold",
        "rate_hold",
        {"stability_sample_interval_s": 1.0, "stability_samples": 20},
        device={"measurement_range_dps": 300.0},  # FullScale of (10) without a sweep
    )

    # 5.2.5 cross axis: rates about x then y, output of the z input axis
    t, rate = steps([-100.0, 0.0, 100.0, -100.0, 0.0, 100.0], 30, fs)
    axis = np.repeat(np.array(["x", "y"]), 90)
    out = BIAS_DPS + np.where(axis == "x", 0.01, -0.02) * rate + noise(len(t))
    write_csv(
        "cross_axis",
        {"t": t, "out": out, "rate": rate, "axis": axis},
        {"t": ".1f", "rate": ".1f"},
        "cross_axis (5.2.5): rate about the non-detection axes x and y",
    )
    write_meta("cross_axis", "cross_axis", {"settle_time_s": 0.5}, scale_factor=1.0)

    # 5.3.4.1 / 5.4.5 static: zero rate, 4 h at 1 Hz with the IEEE 952 noise terms
    # Q = 0.0014 deg, N = 0.003 deg/sqrt(s) (0.18 deg/sqrt(h)), B = 6e-4 deg/s (2.2 deg/h),
    # K = 1e-4 (deg/s)/sqrt(s) (21.6 deg/h/sqrt(h)); its own generator, so the other examples
    # do not depend on its length
    n = 14_400
    t = np.arange(n, dtype=float)
    rng = np.random.default_rng(1)
    out = (
        BIAS_DPS
        + white_noise(n, 1.0, 0.003, rng)
        + flicker_noise(n, 1.0, 6e-4, rng)
        + random_walk_noise(n, 1.0, 1e-4, rng)
        + angle_quantization_noise(n, 1.0, 0.0014, rng)
    )
    write_csv(
        "static",
        {"t": t, "out": out},
        {"t": ".0f", "out": ".5f"},
        "static (5.3.4.1, 5.4.5): zero input rate, bias and noise, 4 h at 1 Hz",
    )
    write_meta(
        "static",
        "static",
        {
            "data_length_s": float(n),
            "latitude_deg": 48.1,
            "input_axis": "up",
            "azimuth_deg": 0.0,
        },
        device={"nominal_bias": BIAS_DPS},  # Out,typ (4.4.10) of (25), in the output unit
    )

    # 5.3.4.2 power cycles: 5 cycles of 10 s on, 4 s off
    cycles = []
    for _cycle in range(5):
        on = np.ones(100)
        off = np.zeros(40)
        cycles.append(np.concatenate([on, off]))
    power = np.concatenate(cycles)
    t = np.arange(len(power)) / fs
    switch_bias = np.repeat(BIAS_DPS + 0.005 * RNG.standard_normal(5), 140)
    out = np.where(power == 1, switch_bias + noise(len(t)), 0.0)
    write_csv(
        "power_cycles",
        {"t": t, "out": out, "power": power},
        {"t": ".1f", "power": ".0f"},
        "power_cycles (5.3.4.2): bias repeatability over power cycles",
    )
    write_meta("power_cycles", "power_cycles", {"repeats": 5, "warmup_time_s": 1.0})

    # 5.3.4.3 power on: start-up transient then drift
    n = 1200
    t = np.arange(n) / fs
    out = BIAS_DPS + 0.5 * np.exp(-t / 2.0) + 0.0005 * t + noise(n)
    write_csv(
        "power_on",
        {"t": t, "out": out},
        {"t": ".1f"},
        "power_on (5.3.4.3): output from power on, drift and start-up time",
    )
    write_meta("power_on", "power_on", {"reference_time_s": 60.0, "reference_output_band_dps": 0.1})

    # 5.3.4.4 thermal loop: TBASE - TMAX - TBASE - TMIN - TBASE, plateaus
    plateaus = [25.0, 85.0, 25.0, -40.0, 25.0]
    t, temp = steps(plateaus, 200, 1.0)
    out = BIAS_DPS + 0.002 * (temp - 25.0) + noise(len(t))
    write_csv(
        "thermal",
        {"t": t, "out": out, "temp": temp},
        {"t": ".0f", "temp": ".2f"},
        "thermal (5.3.4.4): bias over a temperature loop, 1 Hz",
    )
    write_meta(
        "thermal",
        "thermal",
        {
            "t_base_degc": 25.0,
            "temperatures_degc": plateaus,
            "hold_time_s": 200.0,
            "settle_time_s": 50.0,
        },
    )

    # 5.3.4.4 f supply steps
    # analogue (V) output, as 4.4.13 is for: a ratiometric zero-rate output of VDD / 2 plus a
    # ratiometric error of 4 mV/V, scale factor 6.7 mV/(deg/s)
    volts = [3.0, 3.3, 3.6]
    t, vdd = steps(volts, 200, fs)
    a_v = 0.0067
    out = vdd / 2.0 + 0.004 * (vdd - 3.3) + a_v * (BIAS_DPS + noise(len(t)))
    write_csv(
        "supply_steps",
        {"t": t, "out": out, "vdd": vdd},
        {"t": ".1f", "out": ".7f", "vdd": ".3f"},
        "supply_steps (5.3.4.4 f): bias over supply voltage steps, analogue output in V",
    )
    write_meta(
        "supply_steps",
        "supply_steps",
        {"v_base_v": 3.3, "voltages_v": volts, "settle_time_s": 1.0},
        output_unit="V",
        scale_factor=a_v,
    )

    # 5.3.4.5 tilt: 0..360 deg in 45 deg steps
    angles = [float(a) for a in range(0, 361, 45)]
    t, tilt = steps(angles, 60, fs)
    out = BIAS_DPS + 0.003 * np.sin(np.radians(tilt)) + noise(len(t))
    write_csv(
        "tilt",
        {"t": t, "out": out, "tilt": tilt},
        {"t": ".1f", "tilt": ".1f"},
        "tilt (5.3.4.5): linear g sensitivity over tilt angles",
    )
    write_meta(
        "tilt",
        "tilt",
        {"tilt_step_deg": 45.0, "gravity_orientation": "orthogonal", "settle_time_s": 0.5},
    )

    # 5.5.5 frequency response: stepped sine against a reference rate sensor; a second-order
    # response (natural frequency 80 Hz, damping 0.4: gain peak +2.7 dB at 66 Hz, -90 deg at
    # 80 Hz, -3 dB at 110 Hz), 8 whole periods per step (5.5.4 asks for at least 4; 8 lets
    # the steady-state check compare two halves of 4)
    fs_fr = 1000.0
    freqs = [10.0, 20.0, 40.0, 60.0, 66.0, 80.0, 100.0, 120.0, 150.0, 200.0]
    fn, zeta = 80.0, 0.4
    parts_t, parts_ref, parts_out = [], [], []
    t0 = 0.0
    for f in freqs:
        m = round(8 * fs_fr / f)
        tt = t0 + np.arange(m) / fs_fr
        ref = 10.0 * np.sin(2 * np.pi * f * tt)
        h = 1.0 / complex(1.0 - (f / fn) ** 2, 2.0 * zeta * f / fn)
        parts_t.append(tt)
        parts_ref.append(ref)
        parts_out.append(
            BIAS_DPS + abs(h) * 10.0 * np.sin(2 * np.pi * f * tt + np.angle(h)) + noise(m)
        )
        t0 = tt[-1] + 1 / fs_fr
    write_csv(
        "frequency_response",
        {
            "t": np.concatenate(parts_t),
            "out": np.concatenate(parts_out),
            "ref": np.concatenate(parts_ref),
        },
        {"t": ".3f", "out": ".3f", "ref": ".3f"},
        "frequency_response (5.5.5): stepped sine, output vs reference sensor",
    )
    write_meta(
        "frequency_response",
        "frequency_response",
        {"excitation": "stepped_sine", "frequencies_hz": freqs, "sample_rate_hz": fs_fr},
    )

    # 5.6.4 resolution: small rate increments
    # a quieter bench (white noise 0.005 deg/s) and 25 s per step: the response to the
    # 0.01 deg/s step lies many standard errors from the 50 % threshold, so it is decided
    incs = [0.0, 0.01, 0.02, 0.05, 0.1, 0.2]
    t, rate = steps(incs, 250, fs)
    out = BIAS_DPS + rate + 0.25 * noise(len(t))
    write_csv(
        "resolution",
        {"t": t, "out": out, "rate": rate},
        {"t": ".1f", "rate": ".3f"},
        "resolution (5.6.4): small rate increments",
    )
    write_meta("resolution", "resolution", {"settle_time_s": 1.0, "resolution_filter_s": 1.0})


if __name__ == "__main__":
    main()
