r"""Identification of physical parameters from measured data: IDIM-LS, output error, FRF fit.

Pure functions of arrays and systems; the case wiring (unknowns as case paths, the records, the
model evaluations) is :mod:`mechsim.identification`.

**IDIM-LS** (inverse dynamic identification model, least squares; Gautier 1997, the EMPS
benchmark paper of Janot, Gautier and Brunot 2019, section 3). The lumped drive train's inverse
dynamic model is linear in its physical parameters,

.. math::  B u = M \ddot q + D \dot q + K q - \sum_j g_j \varphi_j(g_j^T q, g_j^T \dot q) = W(q, \dot q, \ddot q)\,\theta + \tau_0

(:func:`inverse_dynamics`: :math:`\varphi_j` are the element forces -- Coulomb friction
:math:`-F_c\,\mathrm{sign}(g^T\dot q)`, backlash, end stops, power dampers -- with the same laws the
simulation integrates). Measured positions are low-pass filtered forward and backward (zero
phase), differentiated by central differences, the first and last samples dropped; every column
of :math:`W` and the measured forces then pass the same decimation filter (the paper's "parallel
filtering") and one sample in ``decimate`` is kept (:func:`decimate`). The estimate and its
statistics (:func:`linear_least_squares`):

.. math::  \hat\theta = (W^T W)^{-1} W^T y,\quad \hat\sigma^2 = \frac{\|y - W\hat\theta\|^2}{r - p},\quad
           \Sigma = \hat\sigma^2 (W^T W)^{-1},

standard deviations :math:`\sigma_i = \sqrt{\Sigma_{ii}}`, relative standard deviations
:math:`100\,\sigma_i/|\hat\theta_i|` %, the condition number of :math:`W` (2-norm), the residual norm
and the relative error :math:`\|y - \hat y\|/\|y\|` (the paper's eq. 11, here a fraction).
Weighted least squares divides each degree of freedom's equations by the standard deviation of
their residual (iterated from the ordinary one). (The paper's script scales :math:`(W^T W)^{-1}` by ``std(error)``, which
normalises by :math:`r - 1` instead of :math:`r - p`: 0.06 % smaller on EMPS.)

**Output error** (DIDIM, Gautier, Janot and Vandanjon, IEEE TCST 21(2), 2013): the parameters
minimise :math:`\sum_s \|y_s - \hat y_s(\theta)\|^2 / \|y_s\|^2` where :math:`\hat y_s` is the
closed-loop (or open-loop) simulation of the experiment; :func:`nonlinear_least_squares` runs
``scipy.optimize.least_squares`` (trust region, bounds) with finite-difference sensitivities of
the simulation itself, and gives the same statistics with the sensitivity matrix :math:`J` in place
of :math:`W`.

**FRF fit**: :func:`estimate_frf` gives Welch's H1 estimate :math:`\hat H = S_{uy}/S_{uu}` and the
coherence :math:`\gamma^2 = |S_{uy}|^2/(S_{uu} S_{yy})` (H1 is unbiased for noise on the output; noise
on the measured input biases it low by :math:`S_{nn}/S_{uu}`). :func:`model_frf` is the linear
model's response :math:`C(j\omega)(K + j\omega D - \omega^2 M)^{-1} b`; the fit minimises the complex
error weighted by the inverse standard deviation of :math:`\hat H`, :math:`\sqrt{S_{nn}/(2 n_d S_{uu})}` for :math:`n_d` averaged segments
and the output noise :math:`S_{nn} = S_{yy}(1 - \gamma^2)` averaged over neighbouring bins (Bendat and
Piersol; :func:`frf_weights`), with a floor of 0.1 % of :math:`|\hat H|`. The bins of
one estimate are independent for a periodic excitation analysed with a boxcar window one period
long; with overlapping Hann windows neighbouring bins correlate and the reported standard
deviations are too small.

Every estimator returns numbers in SI; :class:`IdentificationResult` carries them with units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import AnalysisError
from .compare import lowpass_zero_phase

#: cond(W) above this: the parameters are not identifiable from the record
CONDITION_LIMIT = 1.0e10
#: weighted least squares: re-weight from the last residual at most this often (until the
#: weights change by less than 0.1 %)
WEIGHT_ITERATIONS = 20
#: the FRF fit trusts no bin better than this relative standard deviation: the sampled-data and
#: leakage errors of a measured FRF are of this order (noise-free data have a coherence of 1)
FRF_FLOOR = 1.0e-3


# ----------------------------------------------------------------------------- processing
def sample_step(time: np.ndarray, time_base: str = "recorded") -> float:
    """The record's step [s]: the mean, ``(t_end - t_0)/(n - 1)``, for ``time_base`` uniform (the
    record must be evenly sampled to within 1 %), else the median one."""
    steps = np.diff(time)
    if steps.size == 0:
        raise AnalysisError("a record of one sample has no step")
    if time_base != "uniform":
        return float(np.median(steps))
    step = float(time[-1] - time[0]) / steps.size
    worst = float(np.max(np.abs(steps - step)))
    if not step > 0 or worst > 1e-2 * step:
        raise AnalysisError(f"time_base uniform: the record's steps differ from their mean {step:.6g} s by up to "
                            f"{worst:.3g} s (more than 1 %): it was not sampled by one clock, or has gaps")
    return step


def matlab_filtfilt(b: np.ndarray, a: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Forward-backward filtering along axis 0 as MATLAB's ``filtfilt(b, a, x)`` does it: the
    transfer function, an odd extension of ``3 (n - 1)`` samples at each end (``n`` the longer
    of ``b`` and ``a``; SciPy's ``filtfilt`` takes ``3 n``) and the filter started in its steady
    state for the first extended sample."""
    from scipy import signal

    pad = 3 * (max(len(a), len(b)) - 1)
    if values.shape[0] <= pad:
        raise AnalysisError(f"the zero-phase filter needs more than {pad} samples, the record has {values.shape[0]}")
    return signal.filtfilt(b, a, values, axis=0, padtype="odd", padlen=pad)


def derivatives(time: np.ndarray, positions: np.ndarray, filter_order: int | None = None,
                cutoff_hz: float | None = None, *, convention: str = "scipy",
                time_base: str = "recorded") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Filtered positions, velocities and accelerations of each column of ``positions`` [SI].

    The zero-phase Butterworth low-pass (when ``cutoff_hz`` is given) is
    :func:`mechsim.analysis.compare.lowpass_zero_phase` (convention ``scipy``) or
    :func:`matlab_filtfilt` of the transfer function (``matlab``, as the EMPS paper's
    Script_IDIM_LS.m); the derivatives are central differences (``numpy.gradient``, second order
    inside, one-sided at the two ends) on the recorded time stamps, or on the record's mean step
    for ``time_base`` uniform (:func:`sample_step`: a fixed-clock record whose stamps are rounded
    -- the EMPS record's ``t`` wanders by 2e-5 of a step -- would put that rounding into the
    accelerations).
    """
    q = np.array(positions, dtype=float, copy=True)
    spacing = sample_step(time, "uniform") if time_base == "uniform" else time
    if cutoff_hz is not None:
        if convention == "matlab":
            from scipy import signal

            nyquist = 0.5 / sample_step(time, time_base)
            if not 0 < cutoff_hz < nyquist:
                raise AnalysisError(f"filter cut-off {cutoff_hz:g} Hz must lie below the Nyquist frequency {nyquist:g} Hz of the record")
            b, a = signal.butter(filter_order or 4, cutoff_hz / nyquist)
            q = matlab_filtfilt(b, a, q)
        else:
            for j in range(q.shape[1]):
                q[:, j] = lowpass_zero_phase(time, q[:, j], filter_order or 4, cutoff_hz)
    v = np.gradient(q, spacing, axis=0)
    a = np.gradient(v, spacing, axis=0)
    return q, v, a


def decimation_kept(samples: int, factor: int, convention: str = "scipy") -> slice:
    """The samples :func:`decimate` keeps: ``0, r, 2r, ...`` (SciPy), or MATLAB's, which end on
    the last sample: from ``r - (r ceil(n/r) - n) - 1`` (0-based) in steps of ``r``."""
    if factor <= 1:
        return slice(None)
    if convention == "matlab":
        kept = -(-samples // factor)
        return slice(factor - (factor * kept - samples) - 1, samples, factor)
    return slice(0, samples, factor)


def _matlab_decimation_filter(factor: int):
    """MATLAB ``decimate``'s filter: Chebyshev I of order 8, 0.05 dB ripple, cut-off 0.8/r of
    Nyquist, the order lowered until its gain at the cut-off is -0.05 dB to 1e-6 dB."""
    from scipy import signal

    ripple, cutoff = 0.05, 0.8 / factor
    for order in range(8, 0, -1):
        b, a = signal.cheby1(order, ripple, cutoff)
        z = np.exp(-1j * np.pi * cutoff)
        gain_db = 20 * np.log10(abs(np.polyval(b[::-1], z) / np.polyval(a[::-1], z)))
        if np.any(b != 0) and abs(gain_db + ripple) <= 1e-6:
            return b, a
    raise AnalysisError(f"decimate {factor}: no stable Chebyshev filter for so large a factor (MATLAB: decimate in steps)")


def decimate(values: np.ndarray, factor: int, convention: str = "scipy") -> np.ndarray:
    """Parallel filtering and decimation along axis 0. Convention ``scipy``:
    ``scipy.signal.decimate`` (Chebyshev I, order 8, 0.05 dB ripple, cut-off 0.8 of the new
    Nyquist frequency, second-order sections forward and backward), keeping samples 0, factor,
    2*factor, ...; ``matlab``: MATLAB's ``decimate`` (the same filter as a transfer function,
    :func:`matlab_filtfilt`, the kept samples ending on the last one: :func:`decimation_kept`).
    The two differ by the edges and by which samples are kept; on EMPS that moves Fv by 0.2 %.
    The pass band ripples between 1 and -0.1 dB (0.05 dB each way); every column and the forces
    see the same gain, so the estimates do not."""
    if factor <= 1:
        return values
    from scipy import signal

    if values.shape[0] <= 27 * factor:
        raise AnalysisError(f"decimate {factor}: the record has only {values.shape[0]} samples")
    if convention == "matlab":
        b, a = _matlab_decimation_filter(factor)
        return matlab_filtfilt(b, a, values)[decimation_kept(values.shape[0], factor, convention)]
    return signal.decimate(values, factor, axis=0, zero_phase=True)


def element_modes(element, s: np.ndarray, r: np.ndarray) -> np.ndarray:
    """The mode of a piecewise-linear element at each sample of ``(s, r)``, from its guards: the
    first mode that is not held and whose guards hold strictly; else a held mode (its force, the
    unknown holding force, counts as 0 -- a friction at exactly zero velocity, ``sign(0) = 0``);
    else the first mode whose guards hold."""
    from ..models.elements import Quantity

    modes = list(element.Mode)
    chosen = np.full(s.shape, -1, dtype=np.int64)
    loose = np.full(s.shape, -1, dtype=np.int64)
    held = [m for m in modes if element.held(int(m))]
    for mode in modes:
        if element.held(int(mode)):
            continue
        strict = np.ones(s.shape, dtype=bool)
        weak = np.ones(s.shape, dtype=bool)
        for guard in element.guards(int(mode)):
            if guard.quantity == Quantity.HOLDING:
                continue
            excess = guard.excess(s if guard.quantity == Quantity.POSITION else r)
            strict &= excess < 0
            weak &= excess <= 0
        chosen = np.where((chosen < 0) & strict, int(mode), chosen)
        loose = np.where((loose < 0) & weak, int(mode), loose)
    fallback = int(held[0]) if held else -1
    chosen = np.where(chosen < 0, fallback, chosen)
    return np.where(chosen < 0, loose, chosen)


def inverse_dynamics(plant, q: np.ndarray, v: np.ndarray, a: np.ndarray, inputs: np.ndarray) -> np.ndarray:
    r"""Residual of the inverse dynamic model at each sample, ``(samples, dof)`` [N or N*m]:

    .. math::  r = M\ddot q + D\dot q + K q - \sum_j g_j\,\varphi_j - B u

    ``plant`` is the drive train's simulation plant (:func:`mechsim.models.plant.build_plant`):
    M, B and the linear D, K of its drive train (backlash couplings leave K and D, their spring acts
    through the element), and its elements' force laws on ``s = g^T q``, ``r = g^T v``. ``inputs``
    holds every model input ``(samples, n_inputs)`` in the model's order. Zero for a model that
    fits the data exactly.
    """
    system = plant.system
    linear = system.linear
    mass = _dense(linear.mass)
    stiffness = _dense(linear.stiffness).copy()
    damping = _dense(linear.damping).copy()
    for element in system.backlash:
        outer = np.outer(element.direction, element.direction)
        stiffness -= element.stiffness * outer
        damping -= element.damping * outer
    out = a @ mass.T + v @ damping.T + q @ stiffness.T - inputs @ linear.input_matrix.T
    n = linear.n_dof
    for element in plant.elements:
        g = element.pos[:n]
        s, r = q @ g, v @ element.vel[n: 2 * n]
        if element.piecewise_linear:
            phi = element.force(s, r, element_modes(element, s, r))
        else:
            phi = element.law().force(s, r)
        out -= np.outer(phi, g)
    return out


def _dense(matrix) -> np.ndarray:
    return matrix.toarray() if hasattr(matrix, "toarray") else np.asarray(matrix, dtype=float)


# ----------------------------------------------------------------------------- least squares
@dataclass(frozen=True, eq=False)
class LinearFit:
    """An ordinary or weighted least-squares fit ``y ~ W theta``.

    Attributes
    ----------
    estimate : ndarray
        [SI of each parameter].
    covariance : ndarray
        ``sigma^2 (W^T W)^-1`` of the (weighted) equations [products of the parameters' units].
    residual : ndarray
        ``y - W estimate`` of the unweighted equations [unit of y].
    sigma : float
        Standard deviation of the (weighted) residual, ``||e|| / sqrt(r - p)`` [unit of y; 1 when weighted].
    condition_number : float
        2-norm condition number of the (weighted) ``W`` [-].
    weights : ndarray or None
        Weight of each block of rows (1 / its ordinary residual's standard deviation) [1/unit of y].
    """

    estimate: np.ndarray
    covariance: np.ndarray
    residual: np.ndarray
    sigma: float
    condition_number: float
    weights: np.ndarray | None = None


def check_identifiable(w: np.ndarray, names: tuple[str, ...]) -> None:
    """Refuse a fit whose columns are nearly dependent, judged on the columns scaled to unit norm
    (so the units of the parameters do not matter): its condition number above 1e10. (IDIM-LS
    checks its columns before the parallel filtering too: a filter's rounding, 1e-9 of the
    columns for MATLAB's transfer-function form, hides an exact dependence.)"""
    norms = np.linalg.norm(w, axis=0)
    dead = [names[i] for i in np.nonzero(norms == 0)[0]]
    if dead:
        raise AnalysisError(f"{', '.join(dead)} has no effect on the equations of this record: it cannot be estimated from it")
    scaled = w / norms
    singular = np.linalg.svd(scaled, compute_uv=False)
    condition = float(singular[0] / singular[-1]) if singular[-1] > 0 else math.inf
    if condition > CONDITION_LIMIT:
        _, _, vt = np.linalg.svd(scaled, full_matrices=False)
        weak = vt[-1]
        involved = [names[i] for i in np.argsort(-np.abs(weak)) if abs(weak[i]) > 0.1 * np.max(np.abs(weak))]
        raise AnalysisError(f"the parameters are not identifiable from this record (condition number {condition:.3g} with "
                            f"the columns scaled): {', '.join(involved)} act together; fix one of them or excite the "
                            "system differently")


def linear_least_squares(w: np.ndarray, y: np.ndarray, *, names: tuple[str, ...], blocks: np.ndarray | None = None,
                         weighted: bool = False) -> LinearFit:
    """Least squares with its statistics (module docstring). ``blocks`` labels each row with its
    equation group (a degree of freedom); ``weighted`` divides each group by the standard deviation
    of its residual, ``sigma_j^2 = ||e_j||^2 / (r_j - p_j)`` with ``p_j`` the parameters present in
    the group (Gautier's weighted least squares), starting from the ordinary residual and
    re-weighting until the weights settle: one re-weighting is not enough when a group is far
    noisier than the others (their ordinary fit spoils every group's residual).

    >>> import numpy as np
    >>> t = np.arange(6.0)
    >>> e = 0.1 * np.array([1, -2, 1, 1, -2, 1])  # orthogonal to t and to 1
    >>> fit = linear_least_squares(np.column_stack([t, np.ones(6)]), 2.0 * t + 1.0 + e, names=("slope", "intercept"))
    >>> [round(float(x), 6) for x in fit.estimate], round(fit.sigma**2, 6)  # y = 2 t + 1; sigma^2 = |e|^2 / (6 - 2)
    ([2.0, 1.0], 0.03)
    """
    rows, count = w.shape
    if rows <= count:
        raise AnalysisError(f"{rows} equations for {count} parameters: the record is too short")
    check_identifiable(w, names)
    estimate, *_ = np.linalg.lstsq(w, y, rcond=None)
    weights = None
    if weighted and blocks is not None:
        labels = np.unique(blocks)
        index = np.searchsorted(labels, blocks)
        present = [int(np.count_nonzero(np.any(w[blocks == label] != 0.0, axis=0))) for label in labels]
        sizes = np.bincount(index)
        weights = np.ones(labels.size)
        for _ in range(WEIGHT_ITERATIONS):
            residual = y - w @ estimate
            squares = np.bincount(index, weights=residual**2)
            sigmas = np.sqrt(squares / np.maximum(sizes - np.array(present), 1))
            sigmas = np.maximum(sigmas, 1e-12 * max(float(sigmas.max()), 1e-300))
            previous, weights = weights, 1.0 / sigmas
            row_weight = weights[index]
            ww, yw = w * row_weight[:, None], y * row_weight
            estimate, *_ = np.linalg.lstsq(ww, yw, rcond=None)
            if np.allclose(weights / weights[0], previous / previous[0], rtol=1e-3):
                break
    else:
        ww, yw = w, y
    check_identifiable(ww, names)
    condition = float(np.linalg.cond(ww))
    residual_w = yw - ww @ estimate
    sigma2 = float(residual_w @ residual_w) / (rows - count)
    covariance = sigma2 * np.linalg.inv(ww.T @ ww)
    return LinearFit(estimate, covariance, y - w @ estimate, math.sqrt(sigma2), condition, weights)


def residual_correlation(residual: np.ndarray, blocks: np.ndarray | None = None) -> float:
    """Lag-1 autocorrelation of a residual in time order (within each block of rows) [-]."""
    labels = np.zeros(residual.size, dtype=int) if blocks is None else blocks
    products, squares = 0.0, 0.0
    for label in np.unique(labels):
        e = residual[labels == label]
        e = e - e.mean()
        products += float(e[1:] @ e[:-1])
        squares += float(e @ e)
    return products / squares if squares > 0 else 0.0


def correlation_note(rho: float) -> str | None:
    """A warning when the residual is far from white: the standard deviations (which assume white
    residuals) then understate the uncertainty, for an AR(1) residual by ``sqrt((1 + rho)/(1 - rho))``."""
    if rho <= 0.5:
        return None
    factor = math.sqrt((1 + rho) / (1 - rho)) if rho < 1 else math.inf
    return (f"the residual is correlated from sample to sample (lag-1 autocorrelation {rho:.3f}): the standard deviations "
            f"assume a white residual and understate the uncertainty, by about {factor:.3g} times for such a residual")


# ----------------------------------------------------------------------------- output error
@dataclass(frozen=True, eq=False)
class NonlinearFit:
    """A non-linear least-squares fit of a residual function.

    Attributes
    ----------
    estimate : ndarray
        [SI of each parameter].
    covariance : ndarray
        ``sigma^2 (J^T J)^-1`` with J the residual's sensitivities at the estimate.
    jacobian : ndarray
        ``d residual / d theta`` at the estimate [1/SI of each parameter].
    residual : ndarray
        At the estimate [-, the residual function's unit].
    start_residual : ndarray
        At the start values.
    sigma : float
        ``||r|| / sqrt(N - p)``.
    condition_number : float
        Of ``J diag(|estimate|)``, the sensitivities to relative changes of the parameters [-].
    evaluations : int
        Residual evaluations (simulations), the sensitivities included.
    converged : bool
    message : str
        The optimiser's reason to stop.
    """

    estimate: np.ndarray
    covariance: np.ndarray
    jacobian: np.ndarray
    residual: np.ndarray
    start_residual: np.ndarray
    sigma: float
    condition_number: float
    evaluations: int
    converged: bool
    message: str


def nonlinear_least_squares(residual: Callable[[np.ndarray], np.ndarray], start: np.ndarray, lower: np.ndarray,
                            upper: np.ndarray, *, names: tuple[str, ...], step: float = 1e-3, tolerance: float = 1e-6,
                            max_evaluations: int = 60) -> NonlinearFit:
    """Minimise ``||residual(theta)||^2`` within the bounds by ``scipy.optimize.least_squares``
    (trust-region reflective), the parameters scaled by their start values, the sensitivities by
    forward differences of relative size ``step``; the statistics of the module docstring. It stops
    when the cost or the scaled parameters change by less than ``tolerance`` (relative); the
    gradient test is off, since its absolute threshold stops small-residual fits far from their
    minimum (measured: a noise-free 5M4S fit stopped 2 % away)."""
    from scipy.optimize import least_squares

    start = np.asarray(start, dtype=float)
    scale = np.where(np.abs(start) > 0, np.abs(start), 1.0)
    calls = [0]
    first: list[np.ndarray] = []

    def scaled(z: np.ndarray) -> np.ndarray:
        calls[0] += 1
        r = residual(z * scale)
        if not np.all(np.isfinite(r)):
            raise AnalysisError("the residual is not finite at " + ", ".join(f"{n} = {x:.6g}" for n, x in zip(names, z * scale)))
        if not first:
            first.append(r)
        return r

    z0 = start / scale
    lo, hi = lower / scale, upper / scale
    z0 = np.clip(z0, np.nextafter(lo, np.inf), np.nextafter(hi, -np.inf))
    outcome = least_squares(scaled, z0, bounds=(lo, hi), method="trf", x_scale=1.0, diff_step=step, ftol=tolerance,
                            xtol=tolerance, gtol=None, max_nfev=max(2, max_evaluations // (start.size + 1)))
    estimate = outcome.x * scale
    jacobian = outcome.jac / scale[None, :]
    r = outcome.fun
    dof = r.size - start.size
    if dof <= 0:
        raise AnalysisError(f"{r.size} residuals for {start.size} parameters")
    check_identifiable(jacobian, names)
    condition = float(np.linalg.cond(jacobian * np.where(estimate != 0, np.abs(estimate), 1.0)[None, :]))
    sigma2 = float(r @ r) / dof
    covariance = sigma2 * np.linalg.inv(jacobian.T @ jacobian)
    return NonlinearFit(estimate, covariance, jacobian, r, first[0], math.sqrt(sigma2), condition, calls[0],
                        bool(outcome.status > 0), str(outcome.message))


# ----------------------------------------------------------------------------- frequency responses
@dataclass(frozen=True, eq=False)
class FrequencyResponseEstimate:
    """H1 estimate of a measured frequency response.

    Attributes
    ----------
    frequency_hz : ndarray
        [Hz].
    response : ndarray
        ``S_uy / S_uu`` [unit of y per unit of u], complex.
    coherence : ndarray
        [-], 0 to 1.
    averages : int
        Segments averaged.
    segment_s : float
        Segment length [s].
    sample_time_s : float
        [s].
    input_psd, output_psd : ndarray
        Welch power spectral densities ``S_uu`` [unit of u^2/Hz] and ``S_yy`` [unit of y^2/Hz].
    """

    frequency_hz: np.ndarray
    response: np.ndarray
    coherence: np.ndarray
    averages: int
    segment_s: float
    sample_time_s: float
    input_psd: np.ndarray
    output_psd: np.ndarray

    def select(self, mask: np.ndarray) -> FrequencyResponseEstimate:
        """The estimate at the bins of ``mask`` only."""
        return FrequencyResponseEstimate(self.frequency_hz[mask], self.response[mask], self.coherence[mask], self.averages,
                                         self.segment_s, self.sample_time_s, self.input_psd[mask], self.output_psd[mask])


def estimate_frf(time: np.ndarray, u: np.ndarray, y: np.ndarray, *, segment: float, overlap: float = 0.5,
                 window: str = "hann", skip: float = 0.0) -> FrequencyResponseEstimate:
    """Welch's H1 estimate and the coherence of ``u -> y`` (module docstring).

    The record (after dropping ``skip`` seconds) must be evenly sampled to within 1 % (the step
    is the median one); ``segment`` seconds per segment, ``overlap`` their overlap (fraction).
    """
    from scipy import signal

    keep = time >= time[0] + skip
    time, u, y = time[keep], u[keep], y[keep]
    steps = np.diff(time)
    step = float(np.median(steps))
    if np.any(np.abs(steps - step) > 1e-2 * step):
        raise AnalysisError("the FRF estimate needs evenly sampled data (steps vary by more than 1 %)")
    per_segment = int(round(segment / step))
    if per_segment < 8 or per_segment > u.size:
        raise AnalysisError(f"FRF segment of {segment:g} s is {per_segment} samples; the record has {u.size}")
    overlap_samples = int(round(overlap * per_segment))
    averages = 1 + (u.size - per_segment) // max(per_segment - overlap_samples, 1)
    options = dict(fs=1.0 / step, window=window, nperseg=per_segment, noverlap=overlap_samples, detrend=False)
    frequency, s_uu = signal.welch(u, **options)
    _, s_uy = signal.csd(u, y, **options)
    _, s_yy = signal.welch(y, **options)
    valid = s_uu > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        response = np.where(valid, s_uy / np.where(valid, s_uu, 1.0), np.nan)
        coherence = np.where(valid & (s_yy > 0), np.abs(s_uy) ** 2 / (s_uu * np.where(s_yy > 0, s_yy, 1.0)), 0.0)
    return FrequencyResponseEstimate(frequency, response, np.clip(coherence, 0.0, 1.0), averages, per_segment * step, step,
                                     s_uu, s_yy)


def model_frf(linear, input_name: str, output_name: str, frequency_hz: np.ndarray) -> np.ndarray:
    r"""Frequency response of a :class:`~mechsim.models.linear.SecondOrderModel` from one input to
    one output, :math:`(c_p + j\omega c_v - \omega^2 c_a)(K + j\omega D - \omega^2 M)^{-1} b` [SI]."""
    try:
        column = linear.input_matrix[:, linear.input_names.index(input_name)]
        row = linear.output_names.index(output_name)
    except ValueError:
        raise AnalysisError(f"the model has no input {input_name!r} or no output {output_name!r}") from None
    mass, damping, stiffness = _dense(linear.mass), _dense(linear.damping), _dense(linear.stiffness)
    omega = 2 * np.pi * np.asarray(frequency_hz, dtype=float)
    s = 1j * omega
    pencil = stiffness[None] + s[:, None, None] * damping[None] + (s ** 2)[:, None, None] * mass[None]
    try:
        displacement = np.linalg.solve(pencil, np.broadcast_to(column.astype(complex), (omega.size, column.size))[..., None])[..., 0]
    except np.linalg.LinAlgError:
        raise AnalysisError("the model's frequency response is singular at one of the frequencies (a rigid-body mode at 0 Hz?)") from None
    c = (linear.output_position[row][None] + s[:, None] * linear.output_velocity[row][None]
         + (s ** 2)[:, None] * linear.output_acceleration[row][None])
    return np.sum(c * displacement, axis=1)


def frf_weights(estimate: FrequencyResponseEstimate, smoothing: int = 10) -> np.ndarray:
    """``1 / std(H1)`` at each bin [unit of u per unit of y]: ``var = S_nn / (2 n_d S_uu)``
    (Bendat and Piersol) with the output noise spectrum ``S_nn = S_yy (1 - gamma^2)`` averaged
    over ``2 smoothing + 1`` neighbouring bins (noise spectra are smooth; the coherence of a few
    averaged segments is not -- bins weighted by their own coherence gave standard deviations
    several times too small here), plus ``(floor |H1|)^2`` (:data:`FRF_FLOOR`: no bin of a noise-free
    record is trusted beyond it)."""
    noise = estimate.output_psd * (1.0 - np.clip(estimate.coherence, 0.0, 1.0))
    if smoothing > 0 and noise.size > 1:
        kernel = np.ones(2 * smoothing + 1)
        noise = np.convolve(noise, kernel, mode="same") / np.convolve(np.ones(noise.size), kernel, mode="same")
    with np.errstate(divide="ignore", invalid="ignore"):
        variance = noise / (2.0 * estimate.averages * estimate.input_psd) + (FRF_FLOOR * np.abs(estimate.response)) ** 2
    return 1.0 / np.sqrt(variance)


def resonances(frequency_hz: np.ndarray, response: np.ndarray, prominence_db: float = 3.0) -> tuple[float, ...]:
    """Frequencies [Hz] of the peaks of ``|response|`` standing out by ``prominence_db``."""
    from scipy.signal import find_peaks

    magnitude = 20 * np.log10(np.maximum(np.abs(response), 1e-300))
    peaks, _ = find_peaks(magnitude, prominence=prominence_db)
    return tuple(float(frequency_hz[i]) for i in peaks)


# ----------------------------------------------------------------------------- results
@dataclass(frozen=True)
class EstimatedParameter:
    """One estimated parameter.

    Attributes
    ----------
    path : str
        The case path as written in ``analyses.identify.parameters`` (an asymmetric friction's
        coefficients get ``+`` and ``-`` appended).
    value, std : float
        Estimate and its standard deviation [``unit``].
    initial : float
        The value the estimation started from (the case's, or ``initial``) [``unit``].
    lower, upper : float
        Bounds [``unit``]; infinite when open.
    unit : str
        SI unit of the value.
    writable : bool
        The value can be written back into the case (False for the asymmetric coefficients,
        which the case's friction model cannot hold).
    """

    path: str
    value: float
    std: float
    initial: float
    lower: float
    upper: float
    unit: str
    writable: bool = True

    @property
    def relative_std_percent(self) -> float:
        """``100 std / |value|`` [%] (infinite for a zero estimate)."""
        return 100.0 * self.std / abs(self.value) if self.value != 0 else math.inf

    @property
    def within_bounds(self) -> bool:
        return self.lower <= self.value <= self.upper

    def to_dict(self) -> dict:
        return {"value": self.value, "std": self.std, "relative_std_percent": self.relative_std_percent, "unit": self.unit}


@dataclass(frozen=True, eq=False)
class FitRecord:
    """The model with the estimates against one record (the estimation or the validation record).

    Attributes
    ----------
    name : str
        ``estimation`` or ``validation``.
    file : str
        The measurement file.
    axis : ndarray
        Time [s] (IDIM-LS after decimation, output error) or frequency [Hz] (FRF).
    axis_label : str
        ``time [s]`` or ``frequency [Hz]``.
    channels : tuple of str
        What is compared: a generalised force per degree of freedom (IDIM-LS), a simulated signal
        (output error), a frequency response (FRF).
    units : tuple of str
        SI unit of each channel.
    measured, estimated : ndarray
        ``(samples, channels)``; complex for a frequency response.
    relative_error : float
        ``||measured - estimated|| / ||measured||`` over every channel (channels of output error
        each scaled by their measured norm first) [-, a fraction].
    residual_norm : float
        ``||measured - estimated||`` [unit of the channel when there is one, else -].
    condition_number : float or None
        cond(W) of this record (IDIM-LS) [-].
    initial_relative_error : float or None
        The same error with the start values [-].
    """

    name: str
    file: str
    axis: np.ndarray
    axis_label: str
    channels: tuple[str, ...]
    units: tuple[str, ...]
    measured: np.ndarray
    estimated: np.ndarray
    relative_error: float
    residual_norm: float
    condition_number: float | None = None
    initial_relative_error: float | None = None
    coherence: np.ndarray | None = None

    @property
    def residual(self) -> np.ndarray:
        return self.measured - self.estimated

    def to_dict(self) -> dict:
        return {"file": self.file, "channels": list(self.channels), "units": list(self.units),
                "samples": int(self.axis.size), "relative_error": self.relative_error, "residual_norm": self.residual_norm,
                "condition_number": self.condition_number, "initial_relative_error": self.initial_relative_error}

    def to_pandas(self):
        import pandas as pd

        data = {self.axis_label: self.axis}
        for i, (channel, unit) in enumerate(zip(self.channels, self.units)):
            if np.iscomplexobj(self.measured):
                for part, fn in (("magnitude", np.abs), ("phase [rad]", np.angle)):
                    data[f"{channel} measured {part} [{unit}]" if part == "magnitude" else f"{channel} measured {part}"] = fn(self.measured[:, i])
                    data[f"{channel} fitted {part} [{unit}]" if part == "magnitude" else f"{channel} fitted {part}"] = fn(self.estimated[:, i])
            else:
                data[f"{channel} measured [{unit}]"] = self.measured[:, i]
                data[f"{channel} estimated [{unit}]"] = self.estimated[:, i]
                data[f"{channel} residual [{unit}]"] = self.residual[:, i]
        if self.coherence is not None:
            data["coherence [-]"] = self.coherence
        return pd.DataFrame(data).set_index(self.axis_label)


@dataclass(frozen=True, eq=False)
class IdentificationResult:
    """What ``mechsim identify`` found.

    Attributes
    ----------
    method : str
        ``idim-ls``, ``output-error`` or ``frf``.
    parameters : tuple of EstimatedParameter
    covariance : ndarray
        Covariance of the estimates [products of the parameters' SI units].
    condition_number : float
        IDIM-LS: cond(W), the 2-norm condition number of the observation matrix in SI (the EMPS
        paper's); output error and FRF: cond(J diag(|theta|)), of the sensitivities to relative
        changes of the parameters (in SI, J's would depend on the units) [-].
    relative_error : float
        Of the estimation record [-, a fraction]; see :class:`FitRecord`.
    residual_norm, residual_std : float
        ``||e||`` and ``sigma`` of the estimation equations [their unit: N for EMPS' IDIM-LS].
    samples : int
        Equations used (after decimation; for FRF, frequency bins times two).
    estimation : FitRecord
    validation : FitRecord or None
    options : dict
        The settings that produced it (processing, weighting, friction model, ...).
    modes : tuple of dict
        FRF: each fitted mode (``frequency_hz``, ``damping_ratio``) with the nearest measured
        resonance (``measured_hz``).
    evaluations : int
        Model evaluations (simulations for output error).
    notes : tuple of str
        Warnings about the numbers (an estimate outside its bounds, a fit that did not converge).
    """

    method: str
    parameters: tuple[EstimatedParameter, ...]
    covariance: np.ndarray
    condition_number: float
    relative_error: float
    residual_norm: float
    residual_std: float
    samples: int
    estimation: FitRecord
    validation: FitRecord | None = None
    options: dict = field(default_factory=dict)
    modes: tuple[dict, ...] = ()
    evaluations: int = 0
    notes: tuple[str, ...] = ()

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.path for p in self.parameters)

    @property
    def correlation(self) -> np.ndarray:
        """``Sigma_ij / (sigma_i sigma_j)`` [-]."""
        std = np.sqrt(np.diag(self.covariance))
        with np.errstate(invalid="ignore", divide="ignore"):
            return self.covariance / np.outer(std, std)

    def __getitem__(self, path: str) -> EstimatedParameter:
        for p in self.parameters:
            if p.path == path:
                return p
        raise KeyError(f"no parameter {path!r}; parameters: {', '.join(self.names)}")

    def json_document(self, case_name: str) -> dict:
        """The ``mechsim identify --json`` document (issue 15): case, method, parameters by path
        with value, std, relative std [%] and unit, cond, relative error, validation relative error."""
        return {
            "case": case_name,
            "method": self.method,
            "parameters": {p.path: p.to_dict() for p in self.parameters},
            "condition_number": self.condition_number,
            "relative_error": self.relative_error,
            "validation": {"relative_error": self.validation.relative_error if self.validation is not None else None},
        }

    def to_dict(self) -> dict:
        return {
            "method": self.method,
            "parameters": {p.path: {**p.to_dict(), "initial": p.initial, "lower": p.lower, "upper": p.upper,
                                    "within_bounds": p.within_bounds} for p in self.parameters},
            "condition_number": self.condition_number,
            "relative_error": self.relative_error,
            "residual_norm": self.residual_norm,
            "residual_std": self.residual_std,
            "samples": self.samples,
            "correlation": {a: dict(zip(self.names, map(float, row))) for a, row in zip(self.names, self.correlation)},
            "estimation": self.estimation.to_dict(),
            "validation": self.validation.to_dict() if self.validation is not None else None,
            "options": self.options,
            "modes": list(self.modes),
            "evaluations": self.evaluations,
            "notes": list(self.notes),
        }

    def to_pandas(self):
        """The parameter table: one row per parameter, values in SI (the ``unit`` column)."""
        import pandas as pd

        rows = [{"parameter": p.path, "value": p.value, "std": p.std, "relative std [%]": p.relative_std_percent,
                 "unit": p.unit, "initial": p.initial, "lower": p.lower, "upper": p.upper} for p in self.parameters]
        return pd.DataFrame(rows).set_index("parameter")

    def tables(self) -> dict:
        import pandas as pd

        out = {"identify_parameters": self.to_pandas(),
               "identify_correlation": pd.DataFrame(self.correlation, index=list(self.names), columns=list(self.names)),
               "identify_estimation": self.estimation.to_pandas()}
        if self.validation is not None:
            out["identify_validation"] = self.validation.to_pandas()
        return out
