"""Unit conversions used by the verdicts: each factor checked by a hand calculation."""

from __future__ import annotations

import math

import pytest
from numpy.testing import assert_allclose

from gyroqual.domain.verdicts.units import (
    IncompatibleUnits,
    compatible,
    conversion_factor,
    convert,
)


def test_rate_deg_per_hour_and_second() -> None:
    # 1 h = 3600 s: 36 deg/h = 0.01 deg/s (e.g. a bias instability quoted in deg/h).
    assert_allclose(convert(36.0, "deg/h", "deg/s"), 0.01, rtol=1e-15)
    assert_allclose(convert(0.01, "deg/s", "deg/h"), 36.0, rtol=1e-15)
    # 1 rad/s = 180/pi deg/s
    assert_allclose(convert(1.0, "rad/s", "deg/s"), 57.29577951308232, rtol=1e-15)


def test_arw_equation_29() -> None:
    # IEC 62047-20 (29): 1 deg/sqrt(h) = 60 (deg/h)/sqrt(Hz); 0.08 deg/sqrt(h) = 4.8 (deg/h)/sqrt(Hz)
    assert_allclose(convert(0.08, "deg/sqrt(h)", "(deg/h)/sqrt(Hz)"), 4.8, rtol=1e-14)
    assert_allclose(convert(4.8, "(deg/h)/sqrt(Hz)", "deg/sqrt(h)"), 0.08, rtol=1e-14)


def test_density_to_arw_is_dimensional_only() -> None:
    # 1 (deg/s)/sqrt(Hz) = 1 deg/sqrt(s) = 60 deg/sqrt(h) (sqrt(3600 s/h) = 60).
    # datasheets.md: ADIS16470 0.008 (deg/s)/sqrt(Hz) x 60 = 0.48 deg/sqrt(h), no sqrt(2).
    assert_allclose(convert(0.008, "(deg/s)/sqrt(Hz)", "deg/sqrt(h)"), 0.48, rtol=1e-14)
    assert_allclose(convert(0.48, "deg/sqrt(h)", "(deg/s)/sqrt(Hz)"), 0.008, rtol=1e-14)


def test_rate_random_walk() -> None:
    # 1 deg/h/sqrt(h) = (1/3600 deg/s) / (60 sqrt(s)) = 1/216000 (deg/s)/sqrt(s)
    assert_allclose(convert(216000.0, "deg/h/sqrt(h)", "(deg/s)/sqrt(s)"), 1.0, rtol=1e-14)


def test_ratios_percent_ppm() -> None:
    # STIM300 linearity 20 ppm = 0.002 %; 500 ppm = 0.05 %
    assert_allclose(convert(20.0, "ppm", "%"), 0.002, rtol=1e-14)
    assert_allclose(convert(0.05, "%", "ppm"), 500.0, rtol=1e-14)
    assert_allclose(convert(0.005, "%/degC", "ppm/K"), 50.0, rtol=1e-14)


def test_g_sensitivity_per_m_s2() -> None:
    # SCH16T 0.006 (deg/s)/(m/s^2) x 9.80665 = 0.0588399 (deg/s)/g (datasheets.md: ~0.059)
    assert_allclose(convert(0.006, "(deg/s)/(m/s^2)", "(deg/s)/g"), 0.0588399, rtol=1e-12)
    # 7 deg/h/g = 7/3600 (deg/s)/g
    assert_allclose(convert(7.0, "(deg/h)/g", "(deg/s)/g"), 7.0 / 3600.0, rtol=1e-15)


def test_temperature_coefficient_of_bias() -> None:
    # TDK 0.005 deg/s/degC = 18 (deg/h)/degC
    assert_allclose(convert(0.005, "(deg/s)/degC", "(deg/h)/degC"), 18.0, rtol=1e-14)


def test_identity_and_spacing() -> None:
    assert conversion_factor("deg/s", "deg/s") == 1.0
    assert conversion_factor("  deg/s ", "dps") == 1.0


@pytest.mark.parametrize(
    ("a", "b"),
    [("V", "deg/s"), ("deg/sqrt(h)", "deg/h"), ("%", "deg/s"), ("LSB", "V"), ("furlong", "s")],
)
def test_incompatible_units_raise(a: str, b: str) -> None:
    assert not compatible(a, b)
    with pytest.raises(IncompatibleUnits):
        convert(1.0, a, b)


def test_no_offsets_in_conversions() -> None:
    # pure factors: zero stays zero, sign preserved
    assert convert(0.0, "deg/h", "deg/s") == 0.0
    assert math.copysign(1.0, convert(-3.0, "deg/h", "deg/s")) == -1.0
