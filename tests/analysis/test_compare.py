"""Comparison metrics, alignment and tolerance tube against closed-form answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mechsim.analysis.compare import (Limits, Preparation, Tube, compare, metrics, prepare, trigger_time, tube_bounds,
                                      xcorr_offset)
from mechsim.errors import AnalysisError


def test_metrics_of_a_scaled_sine():
    """s = 0.9 y with y a whole number of sine periods: ‖e‖/‖y‖ = 0.1, RMSE = 0.1/sqrt(2),
    range 2, fit 90 % (mean 0), correlation 1, max error 0.1."""
    t = np.linspace(0, 1, 10001)[:-1]
    y = np.sin(2 * np.pi * 5 * t)
    m = metrics(y, 0.9 * y)
    assert m["relative_error"] == pytest.approx(0.1, rel=1e-12)
    assert m["rmse"] == pytest.approx(0.1 / math.sqrt(2), rel=1e-9)
    assert m["nrmse"] == pytest.approx(0.1 / math.sqrt(2) / 2, rel=1e-6)
    assert m["fit_percent"] == pytest.approx(90.0, rel=1e-9)
    assert m["correlation"] == pytest.approx(1.0, abs=1e-12)
    assert m["max_abs_error"] == pytest.approx(0.1, rel=1e-6)


def test_metrics_of_an_offset_and_of_a_constant():
    y = np.array([1.0, 2.0, 3.0, 4.0])
    m = metrics(y, y + 0.5)
    assert m["rmse"] == 0.5 and m["max_abs_error"] == 0.5
    assert m["relative_error"] == pytest.approx(0.5 * 2 / math.sqrt(30))
    assert m["correlation"] == pytest.approx(1.0)
    flat = metrics(np.ones(5), np.ones(5))
    assert math.isnan(flat["nrmse"]) and math.isnan(flat["fit_percent"]) and math.isnan(flat["correlation"])


def test_central_differences_after_filtering_are_exact_for_a_parabola():
    """np.gradient's central differences are exact for a quadratic inside; 2 t and 2."""
    t = np.arange(0, 1, 1e-3)
    q = t**2
    v = prepare(t, q, Preparation(derive="velocity"))
    a = prepare(t, q, Preparation(derive="acceleration"))
    np.testing.assert_allclose(v[1:-1], 2 * t[1:-1], atol=1e-12)
    np.testing.assert_allclose(a[2:-2], 2.0, atol=1e-9)


def test_zero_phase_filter_has_no_lag_and_passes_low_frequencies():
    t = np.arange(0, 2, 1e-3)
    slow = np.sin(2 * np.pi * 2 * t)
    noisy = slow + 0.1 * np.sin(2 * np.pi * 300 * t)
    filtered = prepare(t, noisy, Preparation(4, 50.0))
    inner = slice(200, -200)
    np.testing.assert_allclose(filtered[inner], slow[inner], atol=2e-3)  # 2 Hz: gain 1, phase 0; 300 Hz gone
    with pytest.raises(AnalysisError, match="Nyquist"):
        prepare(t, noisy, Preparation(4, 600.0))


def test_xcorr_recovers_a_known_delay():
    """The measurement is the simulation 37.3 ms late: the offset that lines them up is -37.3 ms."""
    t = np.arange(0, 4, 1e-3)
    chirp = lambda x: np.sin(2 * np.pi * (0.5 + 2.0 * x) * x) * (x > 0.2)  # noqa: E731
    simulated = chirp(t)
    measured = chirp(t - 0.0373)
    offset = xcorr_offset(t, measured, t, simulated, max_shift=0.2)
    assert offset == pytest.approx(-0.0373, abs=2e-4)


def test_xcorr_refuses_an_offset_at_the_search_limit():
    t = np.arange(0, 4, 1e-3)
    simulated = np.sin(2 * np.pi * 0.7 * t) * (t > 0.5)
    with pytest.raises(AnalysisError, match="search limit"):
        xcorr_offset(t, np.roll(simulated, 300), t, simulated, max_shift=0.1)


def test_trigger_crossing_is_interpolated():
    t = np.array([0.0, 1.0, 2.0, 3.0])
    y = np.array([0.0, 0.0, 4.0, 4.0])
    assert trigger_time(t, y, 1.0, "rising") == pytest.approx(1.25)
    assert trigger_time(t, y[::-1], 1.0, "falling") == pytest.approx(1.75)
    with pytest.raises(AnalysisError, match="never crosses"):
        trigger_time(t, y, 9.0)


def test_tube_accepts_a_small_delay_and_counts_what_falls_outside():
    """A unit step at 0.5 s, simulated 1.5 ms late (so 1 from 0.502 s on), 1 kHz. Half width
    2 ms: every band reaches back to a 0 before the step, all inside. Half width 1 ms: at
    0.501 s the band spans measured samples 0.500-0.502 s, all 1, while the simulation is still
    0 -- that one sample is outside, no other."""
    t = np.round(np.arange(0, 1, 1e-3), 9)
    y = (t >= 0.5).astype(float)
    s = (t >= 0.5015).astype(float)
    lower, upper = tube_bounds(t, y, 0.002, 0.01)
    assert np.all((s >= lower) & (s <= upper))
    lower, upper = tube_bounds(t, y, 0.001, 0.01)
    outside = (s < lower) | (s > upper)
    np.testing.assert_array_equal(t[outside], [0.501])


def test_compare_shifts_windows_and_checks():
    t = np.arange(0, 2, 1e-3)
    simulated = np.sin(2 * np.pi * t)
    measured = simulated + 0.01
    result = compare(t, {"x": (measured, "m")}, t, {"x": (simulated, "m")}, window=(0.5, 1.5),
                     acceptance={"x": Limits(max_rmse=0.02, min_fit_percent=99.5, tube=Tube(0.0, value=0.005))})
    signal = result.signals["x"]
    assert result.window == pytest.approx((0.5, 1.5))
    assert signal.time.size == 1001
    assert signal.metrics["rmse"] == pytest.approx(0.01)
    checks = {c.metric: c for c in signal.checks}
    assert checks["rmse"].passed and not checks["fit_percent"].passed  # fit = 100(1 - 0.01/0.707) = 98.6 %
    assert checks["tube_outside_fraction"].value == 1.0 and not checks["tube_outside_fraction"].passed
    assert not result.passed and len(result.failures()) == 2
    assert "limit >= 99.5" in result.failures()[0].message or "limit >= 99.5" in result.failures()[1].message


def test_compare_without_overlap_is_an_error():
    t = np.arange(0, 1, 1e-3)
    with pytest.raises(AnalysisError, match="no common time span"):
        compare(t, {"x": (t, "m")}, t, {"x": (t, "m")}, time_offset=5.0)


def test_simulated_grid_interpolates_the_measurement():
    tm = np.arange(0, 1, 1e-3)
    ts = np.arange(0, 1, 1e-4)
    result = compare(tm, {"x": (2 * tm, "m")}, ts, {"x": (2 * ts, "m")}, grid="simulated")
    signal = result.signals["x"]
    assert signal.time.size == ts[ts <= tm[-1] + 1e-12].size
    assert signal.metrics["max_abs_error"] < 1e-12  # linear data, linear interpolation
