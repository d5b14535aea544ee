"""The least-squares line of IEC 62047-20 5.1.3.1 (1)(2), checked against hand calculations."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from gyroqual.analysis._fit import fit_line

# Tolerance: every expected number below is exact arithmetic on a handful of points, so
# only floating-point rounding (a few ulp of values of order 1) separates them.
RTOL = 1e-12


def test_line_with_one_deviation_by_hand() -> None:
    # x = -2..2, y = 2x + 1 with +0.5 added at x = 2:
    #   sum(x * d) = 2 * 0.5 = 1, sxx = sum(x^2) = 10  -> slope = 2 + 1/10 = 2.1
    #   mean(d) = 0.5 / 5 = 0.1, mean(x) = 0            -> intercept = 1 + 0.1 = 1.1
    #   residuals = d - (0.1 x + 0.1) = [0.1, 0, -0.1, -0.2, 0.2]
    #   SS = 0.01 + 0 + 0.01 + 0.04 + 0.04 = 0.10, dof = 3, s^2 = 0.1/3
    #   slope_se = sqrt(s^2 / sxx) = sqrt(0.1/30); intercept_se = sqrt(s^2 / 5) = sqrt(0.1/15)
    #   SS_tot = sum((y - mean y)^2), y = [-3, -1, 1, 3, 5.5], mean 1.1:
    #   4.1^2 + 2.1^2 + 0.1^2 + 1.9^2 + 4.4^2 = 16.81 + 4.41 + 0.01 + 3.61 + 19.36 = 44.2;
    #   r2 = 1 - 0.1/44.2
    x = np.array([-2.0, -1.0, 0.0, 1.0, 2.0])
    y = 2 * x + 1 + np.array([0.0, 0.0, 0.0, 0.0, 0.5])
    fit = fit_line(x, y)
    assert_allclose([fit.slope, fit.intercept], [2.1, 1.1], rtol=RTOL)
    assert_allclose(fit.residuals, [0.1, 0.0, -0.1, -0.2, 0.2], atol=1e-12)
    assert_allclose(fit.slope_se, np.sqrt(0.1 / 30), rtol=RTOL)
    assert_allclose(fit.intercept_se, np.sqrt(0.1 / 15), rtol=RTOL)
    assert_allclose(fit.r2, 1 - 0.1 / 44.2, rtol=RTOL)
    assert fit.dof == 3
    assert fit.n == 5
    assert_allclose(fit.predict(10.0), 22.1, rtol=RTOL)


def test_two_points_pass_exactly_and_have_no_standard_error() -> None:
    # (0, 1) and (2, 5): slope 2, intercept 1; dof 0 leaves no scatter for a standard error.
    fit = fit_line([0.0, 2.0], [1.0, 5.0])
    assert_allclose([fit.slope, fit.intercept], [2.0, 1.0], rtol=RTOL)
    assert fit.dof == 0
    assert np.isnan(fit.slope_se)
    assert np.isnan(fit.intercept_se)


def test_zero_weight_drops_a_point() -> None:
    # Weight 0 on the outlier at x = 3 leaves the exact line y = 2x + 1 through the rest.
    x = [0.0, 1.0, 2.0, 3.0]
    y = [1.0, 3.0, 5.0, 100.0]
    fit = fit_line(x, y, weights=[1.0, 1.0, 1.0, 0.0])
    assert_allclose([fit.slope, fit.intercept], [2.0, 1.0], rtol=RTOL)
    assert fit.n == 3
    assert fit.dof == 1


def test_weighted_fit_equals_repeated_points() -> None:
    # Weight 2 on a point is the same least-squares problem as that point given twice.
    x = np.array([0.0, 1.0, 2.0, 3.0])
    y = np.array([0.1, 0.9, 2.2, 2.8])
    w = np.array([1.0, 2.0, 1.0, 1.0])
    fw = fit_line(x, y, weights=w)
    fr = fit_line(np.r_[x, 1.0], np.r_[y, 0.9])
    assert_allclose([fw.slope, fw.intercept], [fr.slope, fr.intercept], rtol=RTOL)


@pytest.mark.parametrize(
    ("x", "y", "w", "name"),
    [
        ([], [], None, "x needs at least 2"),
        ([1.0], [1.0], None, "x needs at least 2"),
        ([1.0, 2.0], [1.0], None, "x and y differ"),
        ([1.0, np.nan], [1.0, 2.0], None, "x must be finite; index 1"),
        ([1.0, 2.0], [1.0, np.inf], None, "y must be finite"),
        ([1.0, 1.0, 1.0], [1.0, 2.0, 3.0], None, "x: all points have the same abscissa"),
        ([1.0, 2.0], [1.0, 2.0], [1.0, -1.0], "weights must be >= 0"),
        ([1.0, 2.0], [1.0, 2.0], [1.0], "weights and x differ"),
        ([1.0, 2.0, 3.0], [1.0, 2.0, 3.0], [1.0, 0.0, 0.0], "weights: at least 2"),
    ],
)
def test_bad_input_names_the_parameter(x, y, w, name) -> None:
    with pytest.raises(ValueError, match=name):
        fit_line(x, y, weights=w)
