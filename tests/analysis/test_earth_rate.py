"""Earth-rate component along the input axis (5.3.3.1 (24) with its erratum, standard notes 4)."""

from __future__ import annotations

import math

import pytest
from numpy.testing import assert_allclose

from gyroqual.analysis._earth_rate import OMEGA_E_DPS, earth_rate_component

# Tolerance: the values below are closed-form; 1e-12 relative covers float rounding only.
RTOL = 1e-12


def test_omega_in_deg_per_s_and_deg_per_h() -> None:
    # 7.292115e-5 rad/s * 180/pi = 4.178074e-3 deg/s = 15.0411 deg/h (guide 5.3).
    assert_allclose(OMEGA_E_DPS, 4.178074e-3, rtol=1e-6)
    assert_allclose(OMEGA_E_DPS * 3600, 15.0411, rtol=1e-5)


def test_up_at_45_deg() -> None:
    # Guide: up = OMEGA sin(lat); 4.178074e-3 * sin(45 deg) = 4.178074e-3 * 0.7071068 = 2.954346e-3.
    er = earth_rate_component(latitude_deg=45.0, input_axis="up")
    assert_allclose(er.value_dps, 2.954346e-3, rtol=1e-6)
    assert "sin(lat)" in er.formula
    # The printed (24) gives 4.178e-3 cos(45) = 2.954293e-3: at 45 deg the two agree to 2e-5.
    assert_allclose(er.standard_value_dps, 4.178e-3 * math.cos(math.radians(45)), rtol=RTOL)


def test_down_is_the_negative_of_up() -> None:
    up = earth_rate_component(latitude_deg=35.0, input_axis="up")
    down = earth_rate_component(latitude_deg=35.0, input_axis="down")
    assert_allclose(down.value_dps, -up.value_dps, rtol=RTOL)


def test_vertical_axis_at_the_pole_and_equator() -> None:
    # At the north pole the whole rate is vertical: OMEGA; at the equator none of it.
    assert_allclose(
        earth_rate_component(latitude_deg=90.0, input_axis="up").value_dps, OMEGA_E_DPS, rtol=RTOL
    )
    assert abs(earth_rate_component(latitude_deg=0.0, input_axis="up").value_dps) < 1e-18
    # The printed formula would give the full rate at the equator, which is the erratum.
    assert_allclose(
        earth_rate_component(latitude_deg=0.0, input_axis="up").standard_value_dps,
        4.178e-3,
        rtol=RTOL,
    )


def test_horizontal_north_east_south() -> None:
    # Horizontal along azimuth az: OMEGA cos(lat) cos(az). At lat 60 deg cos(lat) = 0.5:
    # north: 0.5 * 4.178074e-3 = 2.089037e-3; east (az 90): 0; south (az 180): -2.089037e-3.
    north = earth_rate_component(latitude_deg=60.0, input_axis="horizontal", azimuth_deg=0.0)
    east = earth_rate_component(latitude_deg=60.0, input_axis="horizontal", azimuth_deg=90.0)
    south = earth_rate_component(latitude_deg=60.0, input_axis="horizontal", azimuth_deg=180.0)
    assert_allclose(north.value_dps, 2.089037e-3, rtol=1e-6)
    assert abs(east.value_dps) < 1e-18
    assert_allclose(south.value_dps, -2.089037e-3, rtol=1e-6)
    # The printed formula: 4.178e-3 sin(60) cos(0) = 3.61825e-3.
    assert_allclose(north.standard_value_dps, 3.61825e-3, rtol=1e-5)
    inputs = north.as_inputs()
    assert inputs["azimuth_deg"] == 0.0 and "cos(lat)*cos(az)" in inputs["earth_rate_formula"]


def test_bad_inputs_name_the_parameter() -> None:
    with pytest.raises(ValueError, match="latitude_deg"):
        earth_rate_component(latitude_deg=91.0, input_axis="up")
    with pytest.raises(ValueError, match="latitude_deg"):
        earth_rate_component(latitude_deg=float("nan"), input_axis="up")
    with pytest.raises(ValueError, match="azimuth_deg"):
        earth_rate_component(latitude_deg=10.0, input_axis="horizontal")
    with pytest.raises(ValueError, match="input_axis"):
        earth_rate_component(latitude_deg=10.0, input_axis="sideways")  # type: ignore[arg-type]
