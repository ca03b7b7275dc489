"""Set-point and disturbance signals: value, first and second time derivative on a time grid.

Each signal is a frozen dataclass with ``sample(t) -> (value, rate, acceleration)`` (arrays);
derivatives feed the velocity and acceleration feed-forward of the position loop. A table signal
holds its samples; reading the file is the job of :mod:`mechsim.io`, not of this module.
"""

from __future__ import annotations

import functools

import math
from dataclasses import dataclass

import numpy as np

from ..case import schema as s
from ..errors import ModelError

Triple = tuple[np.ndarray, np.ndarray, np.ndarray]


@dataclass(frozen=True)
class Constant:
    value: float = 0.0

    def sample(self, t: np.ndarray) -> Triple:
        z = np.zeros_like(t, dtype=float)
        return z + self.value, z, z.copy()


@dataclass(frozen=True)
class Step:
    value: float
    initial: float = 0.0
    time: float = 0.0

    def sample(self, t: np.ndarray) -> Triple:
        z = np.zeros_like(t, dtype=float)
        return np.where(t >= self.time, self.value, self.initial).astype(float), z, z.copy()


@dataclass(frozen=True)
class Ramp:
    slope: float
    time: float = 0.0
    final: float | None = None

    def sample(self, t: np.ndarray) -> Triple:
        tau = np.clip(t - self.time, 0.0, None)
        value = self.slope * tau
        rate = np.where(t >= self.time, self.slope, 0.0)
        if self.final is not None:
            reached = np.abs(value) >= abs(self.final)
            value = np.where(reached, self.final, value)
            rate = np.where(reached, 0.0, rate)
        return value, rate, np.zeros_like(value)


@dataclass(frozen=True)
class PiecewiseJerk:
    """Motion made of segments of constant jerk, each starting from a given acceleration.

    ``segments`` holds ``(duration, start_acceleration, jerk)``; positions and velocities are
    continuous across segments. Trapezoidal (jerk 0, acceleration jumps) and seven-segment
    jerk-limited moves are both written this way.
    """

    segments: tuple[tuple[float, float, float], ...]
    time: float = 0.0
    start: float = 0.0

    @property
    def duration(self) -> float:
        return sum(d for d, _, _ in self.segments)

    def _boundaries(self):
        p, v = self.start, 0.0
        rows = []
        t0 = self.time
        for duration, a, j in self.segments:
            rows.append((t0, p, v, a, j))
            p += v * duration + a * duration**2 / 2 + j * duration**3 / 6
            v += a * duration + j * duration**2 / 2
            t0 += duration
        return rows, (t0, p)

    def pieces(self) -> np.ndarray:
        """The move as polynomial pieces, one row ``(t0, p0, v0, a0, jerk)`` each, in increasing t0:
        from t0 on (to the next row's t0) the value is ``p0 + v0 tau + a0 tau^2 / 2 + jerk tau^3 / 6``,
        ``tau = t - t0``. The first row is the rest before the start (its tau is taken as 0), the
        last the rest after the end. Samplers of long grids (the simulator) evaluate these.
        Computed once per move (the move is immutable); do not modify the array."""
        return self._pieces

    @functools.cached_property
    def _pieces(self) -> np.ndarray:
        rows, (t_end, p_end) = self._boundaries()
        if not rows:
            return np.array([(self.time - 1e300, self.start, 0.0, 0.0, 0.0)])
        # before the start and after the end the move is at rest: two extra constant segments
        return np.array([(self.time - 1e300, self.start, 0.0, 0.0, 0.0)] + rows + [(t_end, p_end, 0.0, 0.0, 0.0)])

    def sample(self, t: np.ndarray) -> Triple:
        t = np.asarray(t, dtype=float)
        if not self.segments:
            z = np.zeros_like(t)
            return z + self.start, z, z.copy()
        table = self.pieces()
        if t.ndim == 1 and t.size > 1 and t[0] <= t[-1] and np.all(t[1:] >= t[:-1]):
            return self._sample_sorted(t, table)
        index = np.searchsorted(table[:, 0], t, side="right") - 1
        t0, p0, v0, a0, j = table[index].T
        tau = t - t0
        tau = np.where(index == 0, 0.0, tau)
        value = p0 + tau * (v0 + tau * (a0 / 2 + tau * j / 6))
        rate = v0 + tau * (a0 + tau * j / 2)
        acc = a0 + j * tau
        return value, rate, acc

    @staticmethod
    def _sample_sorted(t: np.ndarray, table: np.ndarray) -> Triple:
        """The same polynomials on an increasing grid, one slice per segment: the usual case (a
        simulation grid), ~5x faster than gathering segment coefficients for every sample."""
        value, rate, acc = np.empty_like(t), np.empty_like(t), np.empty_like(t)
        edges = np.searchsorted(t, table[1:, 0], side="left")
        starts = np.concatenate([[0], edges])
        stops = np.concatenate([edges, [t.size]])
        for i, (t0, p0, v0, a0, j) in enumerate(table.tolist()):
            lo, hi = starts[i], stops[i]
            if lo >= hi:
                continue
            if i == 0:
                value[lo:hi], rate[lo:hi], acc[lo:hi] = p0, 0.0, 0.0
                continue
            tau = t[lo:hi] - t0
            if j == 0.0:
                value[lo:hi] = p0 + tau * (v0 + tau * (a0 / 2))
                rate[lo:hi] = v0 + tau * a0
                acc[lo:hi] = a0
            else:
                value[lo:hi] = p0 + tau * (v0 + tau * (a0 / 2 + tau * j / 6))
                rate[lo:hi] = v0 + tau * (a0 + tau * j / 2)
                acc[lo:hi] = a0 + j * tau
        return value, rate, acc


def trapezoid(distance: float, max_velocity: float, max_acceleration: float, time: float = 0.0, start: float = 0.0) -> PiecewiseJerk:
    """Bang-bang acceleration move; triangular when the distance is too short to reach ``max_velocity``."""
    sign = 1.0 if distance >= 0 else -1.0
    d = abs(distance)
    if d == 0:
        return PiecewiseJerk((), time, start)
    v = min(max_velocity, math.sqrt(d * max_acceleration))
    t_acc = v / max_acceleration
    t_cruise = (d - v * t_acc) / v
    a = sign * max_acceleration
    return PiecewiseJerk(((t_acc, a, 0.0), (max(t_cruise, 0.0), 0.0, 0.0), (t_acc, -a, 0.0)), time, start)


def jerk_limited(distance: float, max_velocity: float, max_acceleration: float, max_jerk: float,
                 time: float = 0.0, start: float = 0.0) -> PiecewiseJerk:
    """Seven-segment S-curve move; peak velocity and acceleration reduced when the move is short."""
    sign = 1.0 if distance >= 0 else -1.0
    d = abs(distance)
    if d == 0:
        return PiecewiseJerk((), time, start)

    def accel_phase(v_peak: float) -> tuple[float, float, float]:
        """(jerk time, constant-acceleration time, peak acceleration) to reach v_peak from rest."""
        if v_peak * max_jerk >= max_acceleration**2:
            t_j = max_acceleration / max_jerk
            return t_j, v_peak / max_acceleration - t_j, max_acceleration
        t_j = math.sqrt(v_peak / max_jerk)
        return t_j, 0.0, max_jerk * t_j

    def accel_distance(v_peak: float) -> float:
        t_j, t_a, _ = accel_phase(v_peak)
        return v_peak * (2 * t_j + t_a) / 2  # symmetric S: mean velocity v_peak/2

    v_peak = max_velocity
    if 2 * accel_distance(v_peak) > d:
        lo, hi = 0.0, max_velocity
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if 2 * accel_distance(mid) > d:
                hi = mid
            else:
                lo = mid
        v_peak = lo
    t_j, t_a, a_peak = accel_phase(v_peak)
    t_v = max(0.0, (d - 2 * accel_distance(v_peak)) / v_peak) if v_peak > 0 else 0.0
    j = sign * max_jerk
    a = sign * a_peak
    segments = (
        (t_j, 0.0, j), (t_a, a, 0.0), (t_j, a, -j),
        (t_v, 0.0, 0.0),
        (t_j, 0.0, -j), (t_a, -a, 0.0), (t_j, -a, j),
    )
    return PiecewiseJerk(segments, time, start)


@dataclass(frozen=True)
class Sine:
    amplitude: float
    frequency: float
    phase: float = 0.0
    offset: float = 0.0
    time: float = 0.0

    def sample(self, t: np.ndarray) -> Triple:
        w = 2 * math.pi * self.frequency
        on = t >= self.time
        arg = w * (t - self.time) + self.phase
        value = np.where(on, self.offset + self.amplitude * np.sin(arg), self.offset + self.amplitude * math.sin(self.phase))
        rate = np.where(on, self.amplitude * w * np.cos(arg), 0.0)
        acc = np.where(on, -self.amplitude * w * w * np.sin(arg), 0.0)
        return value, rate, acc


@dataclass(frozen=True)
class Chirp:
    amplitude: float
    f0: float
    f1: float
    duration: float
    method: str = "linear"
    time: float = 0.0
    periods: int = 1  # sweeps repeated back to back

    def sample(self, t: np.ndarray) -> Triple:
        span = self.periods * self.duration
        tau = np.clip(t - self.time, 0.0, span)
        if self.periods > 1:
            tau = np.where(tau < span, np.mod(tau, self.duration), self.duration)
        on = (t >= self.time) & (t <= self.time + span)
        if self.method == "linear":
            k = (self.f1 - self.f0) / self.duration
            phase = 2 * math.pi * (self.f0 * tau + k * tau**2 / 2)
            freq = self.f0 + k * tau
            dfreq = np.full_like(tau, k)
        else:
            ratio = self.f1 / self.f0
            beta = math.log(ratio) / self.duration
            phase = 2 * math.pi * self.f0 * (np.exp(beta * tau) - 1) / beta
            freq = self.f0 * np.exp(beta * tau)
            dfreq = beta * freq
        w = 2 * math.pi * freq
        value = np.where(on, self.amplitude * np.sin(phase), 0.0)
        rate = np.where(on, self.amplitude * w * np.cos(phase), 0.0)
        acc = np.where(on, self.amplitude * (2 * math.pi * dfreq * np.cos(phase) - w * w * np.sin(phase)), 0.0)
        return value, rate, acc


@dataclass(frozen=True, eq=False)
class Table:
    """Samples of a signal; derivatives by central differences of the table (for feed-forward)."""

    times: np.ndarray
    values: np.ndarray
    interpolation: str = "linear"

    def __post_init__(self) -> None:
        if self.times.ndim != 1 or self.times.shape != self.values.shape or len(self.times) < 2:
            raise ModelError("a table signal needs at least two samples of time and value")
        if np.any(np.diff(self.times) <= 0):
            raise ModelError("table time column must increase strictly")
        rate = np.gradient(self.values, self.times)
        object.__setattr__(self, "_rate", rate)  # derivatives once, not on every sample() call
        object.__setattr__(self, "_acceleration", np.gradient(rate, self.times))

    def sample(self, t: np.ndarray) -> Triple:
        if self.interpolation == "previous":
            index = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, len(self.times) - 1)
            value = self.values[index]
        else:
            value = np.interp(t, self.times, self.values)
        return value.astype(float), np.interp(t, self.times, self._rate), np.interp(t, self.times, self._acceleration)


def from_spec(spec, table: tuple[np.ndarray, np.ndarray] | None = None):
    """The signal a case describes. A ``table`` signal needs its (times, values), read by io."""
    if spec is None:
        return Constant(0.0)
    if isinstance(spec, s.ConstantSignal):
        return Constant(spec.value)
    if isinstance(spec, s.StepSignal):
        return Step(spec.value, spec.initial, spec.time)
    if isinstance(spec, s.RampSignal):
        return Ramp(spec.slope, spec.time, spec.final)
    if isinstance(spec, s.TrapezoidSignal):
        return trapezoid(spec.distance, spec.max_velocity, spec.max_acceleration, spec.time, spec.start)
    if isinstance(spec, s.JerkLimitedSignal):
        return jerk_limited(spec.distance, spec.max_velocity, spec.max_acceleration, spec.max_jerk, spec.time, spec.start)
    if isinstance(spec, s.SineSignal):
        return Sine(spec.amplitude, spec.frequency, spec.phase, spec.offset, spec.time)
    if isinstance(spec, s.ChirpSignal):
        return Chirp(spec.amplitude, spec.f0, spec.f1, spec.duration, spec.method, spec.time, spec.periods)
    if isinstance(spec, s.TableSignal):
        if table is None:
            raise ModelError(f"table signal from {spec.file} was not loaded")
        times, values = table
        return Table(np.asarray(times, float), np.asarray(values, float) * spec.scale + spec.offset, spec.interpolation)
    raise ModelError(f"unknown signal {type(spec).__name__}")


def end_time(signal) -> float | None:
    """When a signal stops changing (tables: their last sample), if it has an end."""
    if isinstance(signal, Table):
        return float(signal.times[-1])
    if isinstance(signal, PiecewiseJerk):
        return signal.time + signal.duration
    return None
