"""Trend and fit logic of the validation suite on synthetic numbers with known answers."""
import math

import numpy as np
import pytest

from groovemorph.validation.trends import (agreement, first_crossing, inverse_period_fit, peak,
                                           rises_returns_reverses, trend, trend_verdict, value_at)


def test_exact_inverse_period_data_fit_A_and_r2_one():
    # kappa = A / (g + w) exactly: the fit through the origin returns A to round-off, R^2 = 1
    g = np.array([1.5, 2.5, 3.5, 4.5, 5.5, 6.5])
    k = 0.12 / (g + 1.0)
    fit = inverse_period_fit(g, 1.0, k)
    assert fit["A"] == pytest.approx(0.12, rel=1e-12), "exact data: A recovered"
    assert fit["r2"] == pytest.approx(1.0, abs=1e-12), "exact data: R^2 = 1"
    assert fit["free"]["a_per_mm"] == pytest.approx(0.0, abs=1e-12), "no offset in exact 1/(g+w) data"


def test_inverse_period_fit_r2_of_constant_data_is_poor():
    # kappa independent of g: a line through the origin in x = 1/(g+w) cannot fit it;
    # SS_tot = 0 -> R^2 undefined (nan), the centred definition of models.cone.fit_A
    fit = inverse_period_fit([1.5, 3.5, 6.5], 1.0, [0.5, 0.5, 0.5])  # exact binary: SS_tot = 0
    assert math.isnan(fit["r2"])
    # linear-in-g data (not 1/(g+w)): R^2 well below 1, known value computed by hand below
    g = np.array([1.5, 3.5, 6.5])
    k = 0.1 - 0.01 * g
    x = 1 / (g + 1)
    A = x @ k / (x @ x)
    r2 = 1 - np.sum((k - A * x) ** 2) / np.sum((k - k.mean()) ** 2)
    fit = inverse_period_fit(g, 1.0, k)
    assert fit["r2"] == pytest.approx(r2, rel=1e-12) and fit["r2"] < 0.95


@pytest.mark.parametrize("values,expect", [([3, 2, 1], "decreasing"), ([1, 2, 3], "increasing"),
                                           ([1, 1, 1], "flat"), ([1, 3, 2], "mixed")])
def test_trend_directions(values, expect):
    assert trend([0.5, 1.0, 1.5], values) == expect


def test_trend_sorts_by_parameter():
    # given in a shuffled order, the direction is still that along increasing params
    assert trend([1.5, 0.5, 1.0], [1.0, 3.0, 2.0]) == "decreasing"


def test_reversed_trend_detected():
    # the paper: curvature grows as the parameter decreases (decreasing with it); data growing
    # with the parameter is "reversed" (a failure), flat or non-monotone data only "differs"
    assert trend_verdict([1.0, 1.5], [0.05, 0.04], "decreasing") == ("match", "decreasing")
    assert trend_verdict([1.0, 1.5], [0.04, 0.05], "decreasing") == ("reversed", "increasing")
    assert trend_verdict([1.0, 1.5, 2.0], [0.04, 0.05, 0.045], "decreasing") == ("differs", "mixed")
    assert trend_verdict([1.0, 1.5], [0.05, 0.05], "decreasing") == ("differs", "flat")


def test_peak_interior_and_value_at():
    t = np.linspace(0, 10, 11)
    v = -(t - 4.0) ** 2 + 16   # peak 16 at t = 4 (exact on the grid)
    p = peak(t, v)
    assert p == {"value": 16.0, "time_s": 4.0, "interior": True}
    assert peak(t, t)["interior"] is False, "a monotone rise has no interior peak"
    assert value_at(t, v, 4.5) == pytest.approx(0.5 * (16 + 15)), "linear interpolation"
    assert math.isnan(value_at(t, v, 11.0))
    assert first_crossing(t, t, 2.5) == pytest.approx(2.5)
    assert math.isnan(first_crossing(t, t, 20.0))


def test_rises_returns_reverses():
    t = np.linspace(0, 1200, 241)
    k = np.where(t <= 600, 0.05 * np.sin(np.pi * t / 600) + 0.01 * t / 600, 0.01 - 0.04 * np.sin(np.pi * (t - 600) / 600))
    m = rises_returns_reverses(t, k, 600.0)
    assert m["rises"] and m["returns"] and m["reverses"]
    assert m["time_of_min_s"] == pytest.approx(900.0), "minimum of the synthetic deswell branch"
    m2 = rises_returns_reverses(t, np.abs(k), 600.0)
    assert not m2["reverses"], "a history that never turns negative does not reverse"


def test_agreement():
    assert agreement(0.07, 0.078, 0.2) == "match"
    assert agreement(0.03, 0.078, 0.2) == "differs"
    assert agreement(float("nan"), 0.078, 0.2) == "differs"


def test_saddle_quadric_recovers_known_curvatures():
    # z = (x^2 - y^2) / (2 R) about (5, 5): principal curvatures +-1/R, K = -1/R^2 (issue 5's saddle)
    from groovemorph.validation.cases_3d import saddle_quadric

    R = 20.0
    g = np.stack(np.meshgrid(np.linspace(0, 5, 11), np.linspace(0, 5, 11)), -1).reshape(-1, 2)
    x, y = g[:, 0] - 5, g[:, 1] - 5
    q = saddle_quadric(np.column_stack([g, 1.0 + (x ** 2 - y ** 2) / (2 * R)]), (5.0, 5.0))
    assert q["k1_per_mm"] == pytest.approx(1 / R, rel=1e-10) and q["k2_per_mm"] == pytest.approx(-1 / R, rel=1e-10)
    assert q["K_per_mm2"] == pytest.approx(-1 / R ** 2, rel=1e-10)
