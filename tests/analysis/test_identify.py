"""The estimators of mechsim.analysis.identify against closed forms, SciPy's curve_fit and Monte Carlo scatter."""

import math

import numpy as np
import pytest
from scipy import signal
from scipy.optimize import curve_fit

from mechsim.analysis.identify import (decimate, decimation_kept, derivatives, element_modes, estimate_frf, inverse_dynamics,
                                       linear_least_squares, matlab_filtfilt, model_frf, nonlinear_least_squares,
                                       residual_correlation, sample_step)
from mechsim.errors import AnalysisError


def test_doctests_run():
    import doctest

    from mechsim.analysis import identify

    result = doctest.testmod(identify)
    assert result.attempted > 0 and result.failed == 0


def _problem(seed, rows=400, sigma=0.3):
    rng = np.random.default_rng(seed)
    w = np.column_stack([rng.standard_normal(rows), np.sin(np.arange(rows) / 7.0), np.ones(rows)])
    theta = np.array([2.0, -1.5, 0.25])
    return w, theta, w @ theta + sigma * rng.standard_normal(rows)


def test_least_squares_is_the_closed_form_with_its_covariance():
    w, _, y = _problem(1)
    fit = linear_least_squares(w, y, names=("a", "b", "c"))
    normal = np.linalg.solve(w.T @ w, w.T @ y)
    np.testing.assert_allclose(fit.estimate, normal, rtol=1e-12)
    e = y - w @ normal
    sigma2 = e @ e / (w.shape[0] - 3)
    np.testing.assert_allclose(fit.covariance, sigma2 * np.linalg.inv(w.T @ w), rtol=1e-10)
    np.testing.assert_allclose(fit.condition_number, np.linalg.svd(w, compute_uv=False)[[0, -1]] @ [1, 0]
                               / np.linalg.svd(w, compute_uv=False)[-1], rtol=1e-12)


def test_least_squares_standard_deviations_match_the_scatter_of_repeated_experiments():
    """1000 seeded repetitions: the reported std is the std of the estimates (to the 8 % allowed;
    1000 samples resolve about 2 %), and the estimates scatter around the truth."""
    estimates, stds = [], []
    for seed in range(1000):
        w, theta, y = _problem(seed)
        fit = linear_least_squares(w, y, names=("a", "b", "c"))
        estimates.append(fit.estimate)
        stds.append(np.sqrt(np.diag(fit.covariance)))
    estimates = np.array(estimates)
    np.testing.assert_allclose(estimates.std(axis=0, ddof=1), np.mean(stds, axis=0), rtol=0.08)
    assert np.all(np.abs(estimates.mean(axis=0) - theta) < 4 * np.mean(stds, axis=0) / math.sqrt(1000))


def test_weighted_least_squares_recovers_the_noise_of_each_block():
    rng = np.random.default_rng(7)
    rows = 600
    w = np.column_stack([rng.standard_normal(2 * rows), np.ones(2 * rows)])
    blocks = np.repeat([0, 1], rows)
    noise = np.where(blocks == 0, 0.1, 10.0)
    y = w @ [3.0, 1.0] + noise * rng.standard_normal(2 * rows)
    ordinary = linear_least_squares(w, y, names=("a", "b"), blocks=blocks)
    weighted = linear_least_squares(w, y, names=("a", "b"), blocks=blocks, weighted=True)
    np.testing.assert_allclose(1.0 / weighted.weights, [0.1, 10.0], rtol=0.1)  # block standard deviations
    assert np.all(np.diag(weighted.covariance) < 0.05 * np.diag(ordinary.covariance))
    assert np.all(np.abs(weighted.estimate - [3.0, 1.0]) < 4 * np.sqrt(np.diag(weighted.covariance)))


def test_dependent_columns_are_refused_by_name():
    w, _, y = _problem(2)
    w = np.column_stack([w, 2.0 * w[:, 2]])
    with pytest.raises(AnalysisError, match=r"not identifiable .*: (c, d|d, c) act together"):
        linear_least_squares(w, y, names=("a", "b", "c", "d"))


def test_central_differences_have_their_closed_form_transfer():
    """For sin(w t) the central difference gives cos(w t) sin(w h)/h, twice -sin(w t) sin^2(w h)/h^2."""
    h, omega = 1e-3, 2 * np.pi * 40.0
    t = np.arange(2000) * h
    _, v, a = derivatives(t, np.sin(omega * t)[:, None])
    inside = slice(2, -2)
    np.testing.assert_allclose(v[inside, 0], np.cos(omega * t[inside]) * np.sin(omega * h) / h, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(a[inside, 0], -np.sin(omega * t[inside]) * (np.sin(omega * h) / h) ** 2, rtol=1e-7, atol=1e-6)


def test_decimation_keeps_the_pass_band_and_one_sample_in_factor():
    """2 Hz kept with the gain |H|^2 of the documented filter (Chebyshev I, order 8, 0.05 dB, cut-off
    0.8/factor of Nyquist, forward and backward), 300 Hz removed."""
    t = np.arange(5000) * 1e-3
    x = np.sin(2 * np.pi * 2.0 * t) + 0.5 * np.sin(2 * np.pi * 300.0 * t)
    y = decimate(x[:, None], 10)[:, 0]
    assert y.size == 500
    sos = signal.cheby1(8, 0.05, 0.08, output="sos")
    gain = abs(signal.sosfreqz(sos, worN=[2.0], fs=1000.0)[1][0]) ** 2
    np.testing.assert_allclose(y[50:-50], gain * np.sin(2 * np.pi * 2.0 * t[::10])[50:-50], atol=5e-4)


def _matlab_filtfilt_as_documented(b, a, x):
    """MATLAB's filtfilt.m, step by step: nfact = 3 (nfilt - 1) reflected samples at each end
    (2 x(1) - x(nfact+1:-1:2), ...), filter(b, a, y, zi y(1)) forward, then backward, the padding cut."""
    nfact = 3 * (max(len(a), len(b)) - 1)
    y = np.concatenate([2 * x[0] - x[nfact:0:-1], x, 2 * x[-1] - x[-2:-nfact - 2:-1]])
    zi = signal.lfilter_zi(b, a)
    y, _ = signal.lfilter(b, a, y, zi=zi * y[0])
    y = y[::-1]
    y, _ = signal.lfilter(b, a, y, zi=zi * y[0])
    return y[::-1][nfact:-nfact]


def test_matlab_filtfilt_is_matlab_s_algorithm():
    rng = np.random.default_rng(4)
    x = np.cumsum(rng.standard_normal(3000))
    for b, a in (signal.butter(4, 0.2), signal.cheby1(8, 0.05, 0.08)):
        np.testing.assert_allclose(matlab_filtfilt(b, a, x[:, None])[:, 0], _matlab_filtfilt_as_documented(b, a, x),
                                   rtol=1e-9, atol=1e-9 * np.max(np.abs(x)))


@pytest.mark.parametrize("samples, factor", [(24792, 10), (24790, 10), (1001, 7), (500, 3)])
def test_matlab_decimation_keeps_samples_ending_on_the_last(samples, factor):
    """MATLAB's decimate.m: nout = ceil(nd/r), nbeg = r - (r nout - nd), odata = y(nbeg:r:nd), 1-based."""
    nout = -(-samples // factor)
    nbeg = factor - (factor * nout - samples)
    expected = np.arange(nbeg, samples + 1, factor) - 1
    np.testing.assert_array_equal(np.arange(samples)[decimation_kept(samples, factor, "matlab")], expected)
    assert expected[-1] == samples - 1 and expected.size == nout
    np.testing.assert_array_equal(np.arange(samples)[decimation_kept(samples, factor)], np.arange(0, samples, factor))


def test_matlab_decimation_is_its_chebyshev_filter_forward_and_backward():
    """decimate(x, 10) as MATLAB's: cheby1(8, 0.05, 0.8/10) through filtfilt, the kept samples; and
    for a factor too large for order 8 (r = 40) the order MATLAB's loop lowers it to, the first
    whose gain at the cut-off is -0.05 dB to 1e-6 dB."""
    rng = np.random.default_rng(6)
    x = np.cumsum(rng.standard_normal(4000))
    for factor, order in ((10, 8), (40, 6)):
        b, a = signal.cheby1(order, 0.05, 0.8 / factor)
        expected = _matlab_filtfilt_as_documented(b, a, x)[decimation_kept(x.size, factor, "matlab")]
        np.testing.assert_allclose(decimate(x[:, None], factor, "matlab")[:, 0], expected, rtol=1e-9, atol=1e-9 * np.max(np.abs(x)))
        _, h = signal.freqz(*signal.cheby1(order + 1, 0.05, 0.8 / factor), worN=[0.8 / factor * np.pi])
        assert order == 8 or abs(20 * np.log10(abs(h[0])) + 0.05) > 1e-6  # the higher order failed MATLAB's test


def test_uniform_time_base_differentiates_on_the_mean_step():
    """Stamps rounded as the EMPS record's (a jitter of 2e-5 of the 1 ms step): on the recorded
    stamps the acceleration of sin(w t) takes the rounding's noise (0.06 % of its amplitude here); on the mean step it is the
    closed form of the central differences, -sin(w t) sin^2(w h)/h^2."""
    h, omega = 1e-3, 2 * np.pi * 5.0
    k = np.arange(5000)
    stamps = k * h + 2e-8 * np.random.default_rng(8).uniform(-1, 1, k.size)
    x = np.sin(omega * k * h)[:, None]
    mean = sample_step(stamps, "uniform")
    assert mean == pytest.approx(h, rel=1e-8)  # the end stamps' rounding over 4999 steps: at most 8e-9
    _, _, a = derivatives(stamps, x, time_base="uniform")
    inside = slice(2, -2)
    expected = -np.sin(omega * k * h) * (np.sin(omega * h) / mean) ** 2  # samples of sin(w k h), differenced on the mean step
    np.testing.assert_allclose(a[inside, 0], expected[inside], rtol=0, atol=1e-9 * omega**2)
    _, _, recorded = derivatives(stamps, x)
    assert np.max(np.abs(recorded[inside, 0] - expected[inside])) > 2e-4 * omega**2  # measured: 5.7e-4 of the amplitude
    with pytest.raises(AnalysisError, match="time_base uniform: the record's steps differ from their mean"):
        sample_step(np.delete(stamps, 100), "uniform")  # a lost sample


def _mass_on_a_spring(backlash=0.0, coulomb=0.0):
    from mechsim.case import case_from_text
    from mechsim.models.plant import build_plant
    from mechsim.pipeline import build_system

    text = f"""
model:
  type: lumped
  bodies: [{{name: m, mass: 2.0}}]
  couplings: [{{between: [ground, m], stiffness: 100.0, damping: 0.5, backlash: {backlash}}}]
  friction: [{{body: m, viscous: 3.0, coulomb: {coulomb}}}]
  inputs: [{{name: F, force_on: m}}]
"""
    return build_plant(build_system(case_from_text(text)), None, None)


def test_inverse_dynamics_is_the_equation_of_motion():
    """m a + c v + k dz(q) + c_b v [in contact] + F_c sign(v) - F for a mass on a spring with a
    dead zone of 0.02 and Coulomb friction 1.5: closed form at chosen states."""
    plant = _mass_on_a_spring(backlash=0.02, coulomb=1.5)
    q = np.array([0.005, 0.03, -0.04, 0.011, 0.0])
    v = np.array([0.2, -0.1, 0.0, -0.3, 0.0])
    a = np.array([1.0, 2.0, -3.0, 0.5, 0.0])
    u = np.array([[1.0], [0.0], [2.0], [-1.0], [0.0]])
    contact = np.abs(q) > 0.01
    spring = np.where(contact, 100.0 * (q - np.sign(q) * 0.01) + 0.5 * v, 0.0)
    expected = 2.0 * a + 3.0 * v + spring + 1.5 * np.sign(v) - u[:, 0]
    np.testing.assert_allclose(inverse_dynamics(plant, q[:, None], v[:, None], a[:, None], u)[:, 0], expected, rtol=1e-12, atol=1e-12)


def test_element_modes_follow_the_guards():
    plant = _mass_on_a_spring(backlash=0.02, coulomb=1.5)
    friction, gap = plant.elements
    r = np.array([0.3, -0.2, 0.0])
    assert [friction.mode_name(m) for m in element_modes(friction, np.zeros(3), r)] == ["sliding positive", "sliding negative", "stuck"]
    s = np.array([0.0, 0.02, -0.02])
    assert [gap.mode_name(m) for m in element_modes(gap, s, np.zeros(3))] == ["gap", "contact positive", "contact negative"]


def test_model_frf_of_a_single_mass_is_the_closed_form():
    from mechsim.case import case_from_text
    from mechsim.pipeline import build_system

    linear = build_system(case_from_text("""
model:
  type: lumped
  bodies: [{name: m, mass: 2.0}]
  couplings: [{between: [ground, m], stiffness: 800.0, damping: 4.0}]
  inputs: [{name: F, force_on: m}]
  outputs: [{name: x, position_of: m}, {name: v, velocity_of: m}, {name: acc, acceleration_of: m}]
""")).linear
    f = np.array([0.5, 3.0, 3.18, 10.0])
    w = 2 * np.pi * f
    x = 1.0 / (800.0 - 2.0 * w**2 + 4.0j * w)
    np.testing.assert_allclose(model_frf(linear, "F", "x", f), x, rtol=1e-12)
    np.testing.assert_allclose(model_frf(linear, "F", "v", f), 1j * w * x, rtol=1e-12)
    np.testing.assert_allclose(model_frf(linear, "F", "acc", f), -(w**2) * x, rtol=1e-12)


def test_h1_of_a_periodic_excitation_is_the_filter_response():
    """A digital filter driven by a periodic multisine, boxcar windows one period long: H1 is the
    filter's frequency response (scipy.signal.freqz) at every excited bin, coherence 1."""
    fs, period = 1000.0, 1.0
    n = int(fs * period)
    t = np.arange(6 * n) / fs
    rng = np.random.default_rng(3)
    bins = np.arange(1, 200)
    u = sum(np.cos(2 * np.pi * k * t + rng.uniform(0, 2 * np.pi)) for k in bins)
    b, a = signal.butter(2, 50.0 / (fs / 2))
    y = signal.lfilter(b, a, u)
    estimate = estimate_frf(t, u, y, segment=period, overlap=0.0, window="boxcar", skip=period)
    _, expected = signal.freqz(b, a, worN=estimate.frequency_hz[bins], fs=fs)
    np.testing.assert_allclose(estimate.response[bins], expected, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(estimate.coherence[bins], 1.0, atol=1e-9)
    assert estimate.averages == 5


def test_nonlinear_fit_statistics_are_curve_fits():
    """An exponential decay: estimate and covariance as scipy.optimize.curve_fit gives them
    (absolute_sigma False: its covariance is sigma^2 (J^T J)^-1 too)."""
    rng = np.random.default_rng(11)
    x = np.linspace(0.0, 4.0, 300)
    y = 2.5 * np.exp(-1.3 * x) + 0.02 * rng.standard_normal(x.size)

    def model(x, amplitude, rate):
        return amplitude * np.exp(-rate * x)

    fit = nonlinear_least_squares(lambda th: y - model(x, *th), np.array([2.0, 1.0]), np.array([0.0, 0.0]),
                                  np.array([np.inf, np.inf]), names=("amplitude", "rate"), step=None, tolerance=1e-12,
                                  max_evaluations=400)
    popt, pcov = curve_fit(model, x, y, p0=[2.0, 1.0])
    np.testing.assert_allclose(fit.estimate, popt, rtol=1e-6)
    np.testing.assert_allclose(fit.covariance, pcov, rtol=1e-3)
    assert fit.converged


def test_residual_correlation_of_an_ar1_sequence():
    rng = np.random.default_rng(5)
    e = np.zeros(20000)
    for k in range(1, e.size):
        e[k] = 0.8 * e[k - 1] + rng.standard_normal()
    assert residual_correlation(e) == pytest.approx(0.8, abs=0.01)
    assert residual_correlation(rng.standard_normal(20000)) == pytest.approx(0.0, abs=0.02)
