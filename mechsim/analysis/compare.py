"""Simulation against measurement: common time base, alignment, error metrics, tolerance tube.

Pure functions on arrays; the measurement has already been read (``mechsim.io.measurements``)
and the simulation run (``mechsim.analysis.simulate``).

Metrics of a measured signal ``y`` and the simulated ``s`` on the common samples (``e = y - s``):

* relative error ``‖e‖ / ‖y‖`` -- the EMPS paper's eq. (11), a fraction (not percent);
* RMSE ``sqrt(mean(e²))`` [unit of the signal]; NRMSE = RMSE / (max y - min y);
* max absolute error ``max |e|`` [unit of the signal];
* fit ``100 (1 - ‖e‖ / ‖y - mean y‖)`` [%] (MATLAB ``compare``'s NRMSE fit);
* Pearson correlation of ``y`` and ``s``;
* tolerance tube (csv-compare / FMPy style): around each measured instant ``t`` the band spans the
  measured values within ``[t - τ, t + τ]``, widened by ``± δ``; the fraction of simulated samples
  outside the band is reported.

Derived measured signals (velocity and acceleration from a measured position) are central
differences after an optional zero-phase Butterworth filter, as in the EMPS paper.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import AnalysisError

METRICS = ("relative_error", "rmse", "nrmse", "max_abs_error", "fit_percent", "correlation")


# --------------------------------------------------------------------------------- preparation
@dataclass(frozen=True)
class Preparation:
    """How a measured signal is turned into the compared one."""

    filter_order: int | None = None
    cutoff_hz: float | None = None
    derive: str = "none"  # none | velocity | acceleration


def _uniform(time: np.ndarray) -> tuple[bool, float]:
    """Whether samples are evenly spaced to within 1 % (logged time stamps jitter: the EMPS
    record's ``t`` wanders by 2e-5 of a step) and the median step."""
    steps = np.diff(time)
    step = float(np.median(steps))
    return bool(np.all(np.abs(steps - step) <= 1e-2 * step)), step


def lowpass_zero_phase(time: np.ndarray, values: np.ndarray, order: int, cutoff_hz: float) -> np.ndarray:
    """Butterworth low-pass run forward and backward (no phase lag); non-uniform samples are
    filtered on a uniform grid at their median step and read back."""
    from scipy import signal

    uniform, step = _uniform(time)
    nyquist = 0.5 / step
    if not 0 < cutoff_hz < nyquist:
        raise AnalysisError(f"filter cut-off {cutoff_hz:g} Hz must lie below the Nyquist frequency {nyquist:g} Hz of the measurement")
    sos = signal.butter(order, cutoff_hz / nyquist, output="sos")
    if uniform:
        grid, samples = time, values
    else:
        grid = np.arange(time[0], time[-1] + 0.5 * step, step)
        samples = np.interp(grid, time, values)
    padding = min(3 * (2 * len(sos) + 1), samples.size - 1)
    if padding < 1:
        raise AnalysisError("too few samples to filter")
    filtered = signal.sosfiltfilt(sos, samples, padlen=padding)
    return filtered if uniform else np.interp(time, grid, filtered)


def prepare(time: np.ndarray, values: np.ndarray, how: Preparation) -> np.ndarray:
    """Filter, then differentiate by central differences (one-sided at the ends)."""
    out = values
    if how.cutoff_hz is not None:
        out = lowpass_zero_phase(time, out, how.filter_order or 4, how.cutoff_hz)
    for _ in range({"none": 0, "velocity": 1, "acceleration": 2}[how.derive]):
        out = np.gradient(out, time)
    return out


# --------------------------------------------------------------------------------- alignment
def xcorr_offset(measured_time: np.ndarray, measured: np.ndarray, simulated_time: np.ndarray, simulated: np.ndarray,
                 max_shift: float) -> float:
    """Time offset d [s] that best lines up the measurement with the simulation: the measured
    sample at t is compared at t + d. Cross-correlation of the mean-removed signals on a uniform
    grid, searched within ±max_shift, refined to a fraction of a sample by a parabola."""
    from scipy import signal

    step = float(np.median(np.diff(measured_time)))
    start, stop = float(simulated_time[0]), float(simulated_time[-1])
    grid = np.arange(start, stop + 0.5 * step, step)
    if grid.size < 8:
        raise AnalysisError("align: the simulation is too short to estimate a time offset")
    s = np.interp(grid, simulated_time, simulated)
    m = np.interp(grid, measured_time, measured, left=np.nan, right=np.nan)
    inside = np.isfinite(m)
    if inside.sum() < 8:
        raise AnalysisError("align: the measurement does not overlap the simulated time span")
    s = s - s.mean()
    m = np.where(inside, m - np.nanmean(m), 0.0)
    if not np.any(s) or not np.any(m):
        raise AnalysisError("align: a constant signal has no time offset to find; choose another align_signal")
    correlation = signal.correlate(s, m, mode="full", method="fft")
    lags = signal.correlation_lags(s.size, m.size, mode="full")
    allowed = np.abs(lags * step) <= max_shift
    candidates = np.nonzero(allowed)[0]
    best = candidates[np.argmax(correlation[candidates])]
    shift = float(lags[best])
    if 0 < best < correlation.size - 1 and allowed[best - 1] and allowed[best + 1]:
        left, centre, right = correlation[best - 1: best + 2]
        curvature = left - 2 * centre + right
        if curvature < 0:
            shift += 0.5 * (left - right) / curvature
    if abs(abs(lags[best] * step) - max_shift) < step:
        raise AnalysisError(f"align: the best offset lies at the search limit ±{max_shift:g} s; raise max_shift or set time_offset")
    return shift * step


def trigger_time(time: np.ndarray, values: np.ndarray, level: float, edge: str = "rising") -> float:
    """Time of the first crossing of ``level`` (linear between samples)."""
    above = values >= level
    if edge == "rising":
        hits = np.nonzero(~above[:-1] & above[1:])[0]
    elif edge == "falling":
        hits = np.nonzero(above[:-1] & ~above[1:])[0]
    else:
        hits = np.nonzero(above[:-1] != above[1:])[0]
    if hits.size == 0:
        raise AnalysisError(f"trigger: the signal never crosses {level:g} ({edge}); its range is "
                            f"[{np.min(values):g}, {np.max(values):g}]")
    i = int(hits[0])
    a, b = values[i], values[i + 1]
    fraction = 0.0 if b == a else (level - a) / (b - a)
    return float(time[i] + fraction * (time[i + 1] - time[i]))


# --------------------------------------------------------------------------------- metrics
def metrics(measured: np.ndarray, simulated: np.ndarray) -> dict[str, float]:
    """The error metrics of the module docstring (nan where undefined, e.g. a constant signal)."""
    error = measured - simulated
    norm_y = float(np.linalg.norm(measured))
    norm_e = float(np.linalg.norm(error))
    spread = float(np.max(measured) - np.min(measured))
    deviation = float(np.linalg.norm(measured - measured.mean()))
    rmse = float(np.sqrt(np.mean(error**2)))
    with np.errstate(invalid="ignore", divide="ignore"):
        sy, ss = float(np.std(measured)), float(np.std(simulated))
        correlation = float(np.mean((measured - measured.mean()) * (simulated - simulated.mean())) / (sy * ss)) if sy > 0 and ss > 0 else math.nan
    return {
        "relative_error": norm_e / norm_y if norm_y > 0 else math.nan,
        "rmse": rmse,
        "nrmse": rmse / spread if spread > 0 else math.nan,
        "max_abs_error": float(np.max(np.abs(error))),
        "fit_percent": 100.0 * (1.0 - norm_e / deviation) if deviation > 0 else math.nan,
        "correlation": correlation,
    }


def _range_extreme(values: np.ndarray, lo: np.ndarray, hi: np.ndarray, reduce) -> np.ndarray:
    """reduce(values[lo[i]:hi[i]]) for every i, by a sparse table (O(n log n))."""
    levels = [values]
    width = 1
    while 2 * width <= values.size:
        previous = levels[-1]
        levels.append(reduce(previous[:-width], previous[width:]))
        width *= 2
    length = hi - lo
    k = np.floor(np.log2(np.maximum(length, 1))).astype(int)
    out = np.empty(lo.size)
    for level in np.unique(k):
        rows = np.nonzero(k == level)[0]
        table = levels[level]
        out[rows] = reduce(table[lo[rows]], table[hi[rows] - (1 << level)])
    return out


def tube_bounds(time: np.ndarray, measured: np.ndarray, half_time: float, half_value: float) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper edge of the tolerance tube at each sample."""
    lo = np.searchsorted(time, time - half_time - 1e-12 * max(1.0, abs(time[-1])), side="left")
    hi = np.searchsorted(time, time + half_time + 1e-12 * max(1.0, abs(time[-1])), side="right")
    lower = _range_extreme(measured, lo, hi, np.minimum) - half_value
    upper = _range_extreme(measured, lo, hi, np.maximum) + half_value
    return lower, upper


# --------------------------------------------------------------------------------- acceptance
@dataclass(frozen=True)
class Tube:
    time: float  # half width [s]
    value: float | None = None  # half width [signal unit]
    relative_value: float | None = None  # half width / measured range
    max_outside: float = 0.0


@dataclass(frozen=True)
class Limits:
    """Acceptance limits of one signal (None: not checked)."""

    max_relative_error: float | None = None
    max_rmse: float | None = None
    max_nrmse: float | None = None
    max_abs_error: float | None = None
    min_fit_percent: float | None = None
    min_correlation: float | None = None
    tube: Tube | None = None


@dataclass(frozen=True)
class Check:
    """One acceptance check: ``metric`` compared with ``limit``."""

    signal: str
    metric: str
    value: float
    limit: float
    upper: bool  # True: value must be <= limit; False: >= limit

    @property
    def passed(self) -> bool:
        if not math.isfinite(self.value):
            return False
        return self.value <= self.limit if self.upper else self.value >= self.limit

    @property
    def message(self) -> str:
        relation = "<=" if self.upper else ">="
        verdict = "passed" if self.passed else "FAILED"
        return f"{self.signal}: {self.metric} = {self.value:.6g} (limit {relation} {self.limit:.6g}) {verdict}"

    def to_dict(self) -> dict:
        return {"metric": self.metric, "value": self.value, "limit": self.limit,
                "relation": "<=" if self.upper else ">=", "passed": self.passed}


def _checks(name: str, values: dict[str, float], limits: Limits | None) -> tuple[Check, ...]:
    if limits is None:
        return ()
    out = []
    for metric, key, upper in (("relative_error", "max_relative_error", True), ("rmse", "max_rmse", True),
                               ("nrmse", "max_nrmse", True), ("max_abs_error", "max_abs_error", True),
                               ("fit_percent", "min_fit_percent", False), ("correlation", "min_correlation", False)):
        limit = getattr(limits, key)
        if limit is not None:
            out.append(Check(name, metric, values[metric], limit, upper))
    if limits.tube is not None:
        out.append(Check(name, "tube_outside_fraction", values["tube_outside_fraction"], limits.tube.max_outside, True))
    return tuple(out)


# --------------------------------------------------------------------------------- result
MIN_OVERLAP = 0.95  # default least fraction of the simulated span the measurement must cover


@dataclass(frozen=True)
class Coverage:
    """How much of the simulation the measurement covers: the compared span (measured, after the
    time offset, within the simulation and the window) against the simulated span (within the
    window). Acceptance fails below ``min_overlap``, whatever the error metrics say: errors on a
    fraction of the run say nothing about the rest.

    Attributes
    ----------
    compared : tuple of float
        Start and end of the compared span [s of simulation time].
    reference : tuple of float
        The span the measurement should cover: the simulated span, within the window [s].
    measured : tuple of float
        The measurement's own span after the time offset [s].
    samples : int
        Samples compared (on the common time base).
    overlap : float
        (compared end - start) / (reference end - start), a fraction.
    min_overlap : float
        The acceptance threshold (a fraction).
    """

    compared: tuple[float, float]
    reference: tuple[float, float]
    measured: tuple[float, float]
    samples: int
    overlap: float
    min_overlap: float = MIN_OVERLAP

    @property
    def check(self) -> Check:
        return Check("measurement", "overlap_fraction", self.overlap, self.min_overlap, False)

    @property
    def passed(self) -> bool:
        return self.check.passed

    @property
    def sentence(self) -> str:
        span = self.reference[1] - self.reference[0]
        return (f"compared {self.compared[1] - self.compared[0]:.6g} s ({self.compared[0]:.6g} s to {self.compared[1]:.6g} s, "
                f"{self.samples} samples) of the {span:.6g} s simulated ({self.reference[0]:.6g} s to {self.reference[1]:.6g} s): "
                f"{100 * self.overlap:.4g} % covered by the measurement (acceptance needs at least {100 * self.min_overlap:.4g} %)")

    def to_dict(self) -> dict:
        return {"compared_s": list(self.compared), "reference_s": list(self.reference), "measured_s": list(self.measured),
                "samples": self.samples, "overlap": self.overlap, "min_overlap": self.min_overlap, "passed": self.passed}


@dataclass(frozen=True, eq=False)
class SignalComparison:
    """One signal on the common time base, its metrics and its acceptance checks."""

    name: str
    unit: str
    time: np.ndarray
    measured: np.ndarray
    simulated: np.ndarray
    metrics: dict[str, float]
    checks: tuple[Check, ...] = ()
    tube_lower: np.ndarray | None = None
    tube_upper: np.ndarray | None = None

    @property
    def residual(self) -> np.ndarray:
        return self.measured - self.simulated

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    @property
    def checked(self) -> bool:
        return bool(self.checks)

    def to_dict(self) -> dict:
        out = {key: self.metrics[key] for key in METRICS}
        if "tube_outside_fraction" in self.metrics:
            out["tube_outside_fraction"] = self.metrics["tube_outside_fraction"]
        out.update({"unit": self.unit, "samples": int(self.time.size), "passed": self.passed, "checked": self.checked,
                    "checks": [c.to_dict() for c in self.checks]})
        return out


@dataclass(frozen=True, eq=False)
class ComparisonResult:
    """Every compared signal of one measurement against one simulation run."""

    run: str
    file: str
    time_offset: float  # s, applied to the measurement (measured t is compared at t + offset)
    offset_method: str  # given | xcorr | trigger
    window: tuple[float, float]  # compared span of simulation time [s]
    signals: dict[str, SignalComparison]
    notes: tuple[str, ...] = field(default=())
    coverage: Coverage | None = None  # None: built by hand without one
    resolved_file: str | None = None  # where the measurement was read, when outside the case's folder

    @property
    def checks(self) -> tuple[Check, ...]:
        """Every acceptance check: each signal's, then the measurement's coverage of the run."""
        own = (self.coverage.check,) if self.coverage is not None else ()
        return tuple(c for s in self.signals.values() for c in s.checks) + own

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def failures(self) -> tuple[Check, ...]:
        return tuple(c for c in self.checks if not c.passed)

    def to_dict(self) -> dict:
        return {"run": self.run, "file": self.file, "resolved_file": self.resolved_file, "time_offset_s": self.time_offset,
                "offset_method": self.offset_method, "window_s": list(self.window), "passed": self.passed,
                "coverage": self.coverage.to_dict() if self.coverage is not None else None, "notes": list(self.notes),
                "signals": {name: s.to_dict() for name, s in self.signals.items()}}

    def summary_table(self):
        """Metrics per signal, one row each (fractions, not percent; fit in %)."""
        import pandas as pd

        rows = []
        for s in self.signals.values():
            row = {"signal": s.name, "unit": s.unit}
            row.update(s.metrics)
            row["passed"] = s.passed if s.checked else None
            rows.append(row)
        return pd.DataFrame(rows).set_index("signal")

    def to_pandas(self):
        """Measured, simulated and residual of every signal on the common time base."""
        import pandas as pd

        first = next(iter(self.signals.values()))
        data = {"time [s]": first.time}  # one grid per comparison: every signal has these times
        for s in self.signals.values():
            data[f"{s.name} measured [{s.unit}]"] = s.measured
            data[f"{s.name} simulated [{s.unit}]"] = s.simulated
            data[f"{s.name} residual [{s.unit}]"] = s.residual
        return pd.DataFrame(data).set_index("time [s]")

    def tables(self) -> dict:
        return {"comparison": self.to_pandas(), "comparison_metrics": self.summary_table()}


def compare(measured_time: np.ndarray, measured: dict[str, tuple[np.ndarray, str]], simulated_time: np.ndarray,
            simulated: dict[str, tuple[np.ndarray, str]], *, run: str = "run", file: str = "", time_offset: float = 0.0,
            align: str = "none", align_signal: str | None = None, max_shift: float = 1.0,
            trigger: tuple[str, float, str, float] | None = None, window: tuple[float, float] | None = None,
            grid: str = "measured", acceptance: dict[str, Limits] | None = None,
            min_overlap: float = MIN_OVERLAP) -> ComparisonResult:
    """Compare measured signals (already prepared, in SI on ``measured_time`` from 0) with the
    simulated signals of the same names.

    ``trigger`` is (signal, level, edge, at): the first crossing is moved to simulation time ``at``.
    ``min_overlap``: the least fraction of the simulated span (within the window) the measurement
    must cover for the comparison to pass (:class:`Coverage`).
    """
    acceptance = acceptance or {}
    names = list(measured)
    notes = []
    offset, method = float(time_offset), "given"
    if trigger is not None:
        name, level, edge, at = trigger
        offset, method = at - trigger_time(measured_time, measured[name][0], level, edge), "trigger"
    elif align == "xcorr":
        name = align_signal or names[0]
        offset += xcorr_offset(measured_time + offset, measured[name][0], simulated_time, simulated[name][0], max_shift)
        method = "xcorr"
    t_meas = measured_time + offset
    start = max(t_meas[0], simulated_time[0])
    stop = min(t_meas[-1], simulated_time[-1])
    if window is not None:
        start, stop = max(start, window[0]), min(stop, window[1])
    tolerance = 1e-9 * max(1.0, abs(stop))
    base = t_meas if grid == "measured" else simulated_time
    keep = (base >= start - tolerance) & (base <= stop + tolerance)
    time = base[keep]
    if time.size < 2:
        raise AnalysisError(f"the measurement (from {t_meas[0]:g} s to {t_meas[-1]:g} s after the offset) and the simulation "
                            f"({simulated_time[0]:g} s to {simulated_time[-1]:g} s) have no common time span" +
                            (f" in the window [{window[0]:g}, {window[1]:g}] s" if window else ""))
    dropped = int(base.size - time.size)
    if dropped:
        notes.append(f"{dropped} {grid} sample(s) outside the common time span not compared")
    results = {}
    for name in names:
        y, unit = measured[name]
        s, sim_unit = simulated[name]
        if grid == "measured":
            y_common, s_common = y[keep], np.interp(time, simulated_time, s)
        else:
            y_common, s_common = np.interp(time, t_meas, y), s[keep]
        values = metrics(y_common, s_common)
        limits = acceptance.get(name)
        lower = upper = None
        if limits is not None and limits.tube is not None:
            tube = limits.tube
            spread = float(np.max(y_common) - np.min(y_common))
            half_value = tube.value if tube.value is not None else (tube.relative_value or 0.0) * spread
            lower, upper = tube_bounds(time, y_common, tube.time, half_value)
            values["tube_outside_fraction"] = float(np.mean((s_common < lower) | (s_common > upper)))
        results[name] = SignalComparison(name, sim_unit or unit, time, y_common, s_common, values,
                                         _checks(name, values, limits), lower, upper)
    reference = (float(simulated_time[0]), float(simulated_time[-1]))
    if window is not None:
        reference = (max(reference[0], window[0]), min(reference[1], window[1]))
    length = reference[1] - reference[0]
    overlap = float(min(1.0, max(0.0, (stop - start) / length))) if length > 0 else 1.0
    coverage = Coverage((float(start), float(stop)), reference, (float(t_meas[0]), float(t_meas[-1])), int(time.size), overlap,
                        min_overlap)
    if not coverage.passed:
        notes.append("the measurement covers too little of the simulation: " + coverage.sentence)
    return ComparisonResult(run, file, offset, method, (float(time[0]), float(time[-1])), results, tuple(notes), coverage)
