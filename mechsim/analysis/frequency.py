r"""Frequency analysis of the cascade loops (SICOMAT II.E, III.B): margins, bandwidths, steps.

The loops are analysed exactly as the controller runs them. For a sampled controller the
continuous plant (mechanics with the current-loop lag; backlash engaged, Coulomb friction left
out) is discretised with a zero-order hold, ``Phi = e^{A T}``, and the controller is the same
difference equations as in the simulation kernel (forward-Euler PI/IP, n samples of computation
delay, FIR speed estimate). The whole sampled loop is one linear discrete-time system; every
transfer function is evaluated on the unit circle, ``z = e^{j w T}``, up to the Nyquist
frequency -- no Pade approximation of the delay, no continuous approximation of the hold.

The closed loops are not assembled by hand: the controller's own tick
(:func:`mechsim.control.cascade.cascade_tick`, the one every solver runs, without its limits and
quantization) is probed with unit vectors to obtain the state-space matrices, and the loop is
broken at the speed controller's output (speed loop) or at the speed set-point (position loop) by
injecting that signal from outside. A continuous controller gives the continuous loop the same
way from the law (:func:`~mechsim.control.cascade.cascade_law`) and the integrators' rates.

Margins follow python-control's ``stability_margins`` conventions: phase margin at the gain
crossover (the smallest if there are several), gain margin at the -180 deg crossing (the
smallest), delay margin = phase margin [rad] / crossover frequency.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..control.cascade import CascadeController, SpeedStructure
from ..errors import AnalysisError
from ..models.plant import Plant


@dataclass(frozen=True, eq=False)
class LinearSystem:
    """``x+ = A x + B u`` (or ``x' = ...`` when ``dt`` is None), ``y = C x + D u``; SISO or MIMO."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    dt: float | None

    def _modal(self):
        """Eigendecomposition, once: (values, C V, V^-1 B) or None if V is ill-conditioned."""
        cached = self.__dict__.get("_modal_cache")
        if cached is None:
            values, vectors = np.linalg.eig(self.a)
            if np.linalg.cond(vectors) < 1e10:
                cached = (values, self.c @ vectors, np.linalg.solve(vectors, self.b))
            else:
                cached = False
            object.__setattr__(self, "_modal_cache", cached)
        return cached or None

    def response(self, omega) -> np.ndarray:
        """Frequency response at ``omega`` [rad/s], shape (len(omega), p, m)."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        n = self.a.shape[0]
        if self.dt is None:
            points = 1j * omega
        else:
            points = np.exp(1j * omega * self.dt)
        out = np.empty((len(omega), self.c.shape[0], self.b.shape[1]), dtype=complex)
        if n == 0:
            out[:] = self.d
            return out
        modal = self._modal()
        if modal is not None:
            values, cv, vb = modal
            # (p, n) * 1/(z - lambda) (k, n) -> (k, p, m)
            out[:] = np.einsum("pn,kn,nm->kpm", cv, 1.0 / (points[:, None] - values[None, :]), vb) + self.d
            return out
        eye = np.eye(n)
        for k, z in enumerate(points):
            out[k] = self.c @ np.linalg.solve(z * eye - self.a, self.b) + self.d
        return out

    def siso(self, omega) -> np.ndarray:
        return self.response(omega)[:, 0, 0]

    def poles(self) -> np.ndarray:
        return np.linalg.eigvals(self.a) if self.a.size else np.array([])

    def stable(self, outputs=None) -> bool:
        """Whether every pole seen by the chosen outputs (all by default) is stable.

        A pole the outputs cannot see -- e.g. the position of a floating axis under speed
        control, an integrator outside the loop -- does not make the loop unstable.
        """
        if self.a.size == 0:
            return True
        values, vectors = np.linalg.eig(self.a)
        c = self.c if outputs is None else self.c[list(outputs)]
        seen = np.linalg.norm(c @ vectors, axis=0) > 1e-9 * np.linalg.norm(c) * np.linalg.norm(vectors, axis=0)
        values = values[seen]
        if values.size == 0:
            return True
        return bool(np.max(np.abs(values)) < 1 - 1e-12) if self.dt is not None else bool(np.max(values.real) < 0)

    def step(self, samples: int, span: float | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Unit-step response of the first input: (time, outputs (k, p))."""
        if self.dt is not None:
            x = np.zeros(self.a.shape[0])
            out = np.empty((samples + 1, self.c.shape[0]))
            u = np.ones(self.b.shape[1])[:1]
            b = self.b[:, :1]
            for k in range(samples + 1):
                out[k] = self.c @ x + self.d[:, :1] @ u
                x = self.a @ x + b @ u
            return np.arange(samples + 1) * self.dt, out
        import scipy.linalg

        dt = span / samples
        n = self.a.shape[0]
        aug = np.zeros((n + 1, n + 1))
        aug[:n, :n], aug[:n, n] = self.a, self.b[:, 0]
        big = scipy.linalg.expm(aug * dt)
        phi, gam = big[:n, :n], big[:n, n]
        x = np.zeros(n)
        out = np.empty((samples + 1, self.c.shape[0]))
        for k in range(samples + 1):
            out[k] = self.c @ x + self.d[:, 0]
            x = phi @ x + gam
        return np.arange(samples + 1) * dt, out


@dataclass(frozen=True)
class Gains:
    """The tunable numbers of a cascade (None where the loop does not exist)."""

    kp: float
    ti: float | None
    kv: float | None
    structure: str  # "P", "PI" or "IP"


def gains_of(controller: CascadeController) -> Gains:
    return Gains(controller.speed.kp, controller.speed.ti, controller.position.gain if controller.position else None,
                 controller.speed.structure.name)


def with_gains(controller: CascadeController, gains: Gains) -> CascadeController:
    speed = replace(controller.speed, kp=gains.kp, ti=gains.ti if gains.structure != "P" else None,
                    structure=SpeedStructure[gains.structure])
    position = controller.position
    if position is not None and gains.kv is not None:
        position = replace(position, gain=gains.kv)
    return replace(controller, speed=speed, position=position)


def linear_plant(plant: Plant) -> tuple[np.ndarray, np.ndarray]:
    """(A, b) of the plant linearised for loop analysis (each element in its linear mode:
    backlash engaged, Coulomb friction and smooth forces left out; b: the command)."""
    model = plant.linearize()
    return np.asarray(model.a), np.asarray(model.b[:, 0])


class Cascade:
    """The linear cascade loop of a case: plant + controller, sampled or continuous."""

    def __init__(self, plant: Plant, controller: CascadeController):
        if controller is None:
            raise AnalysisError("frequency analysis needs a control section")
        self.plant = plant
        self.controller = controller
        c = controller
        periods = {p for p in (c.position.period if c.position else None, c.speed.period,
                               c.current.period if c.current else None) if p is not None}
        if len(periods) > 1:
            raise AnalysisError("frequency analysis needs all loops at one rate (this controller is multi-rate)")
        self.dt = c.sample_time
        self.a, self.b = linear_plant(plant)
        if self.dt is not None:
            import scipy.linalg

            n = self.a.shape[0]
            aug = np.zeros((n + 1, n + 1))
            aug[:n, :n], aug[:n, n] = self.a, self.b
            big = scipy.linalg.expm(aug * self.dt)
            self.phi, self.gamma = big[:n, :n], big[:n, n]

    # ---------------------------------------------------------------- state layout
    def _layout(self, controller: CascadeController):
        n = self.plant.order
        sampled = self.dt is not None
        sizes = {"x": n, "delay": controller.delay if sampled else 0, "i": 1, "ic": 1 if controller.current else 0,
                 "fir": 2 if (sampled and controller.speed.from_position) else 0}
        offsets, total = {}, 0
        for key, size in sizes.items():
            offsets[key] = (total, total + size)
            total += size
        return offsets, total

    def _tick(self, controller: CascadeController, params, z: np.ndarray, r: float, inject: float, break_at: str | None):
        """The controller's tick (or law, when continuous) and the plant, linear, on the loop state
        z -> (z_next, or z' when continuous; outputs [position, speed, command, loop return]); the
        loop return is what flows back to the break point (its negative is the open-loop response)."""
        from ..control.cascade import STATE, cascade_law, cascade_tick

        offsets, total = self._layout(controller)
        x = z[offsets["x"][0]: offsets["x"][1]]
        state = np.zeros(1, STATE).view(np.recarray)
        st = state[0]
        st.speed_integrator = z[offsets["i"][0]]
        if controller.current is not None:
            st.current_integrator = z[offsets["ic"][0]]
        if offsets["fir"][1] > offsets["fir"][0]:
            st.previous_position, st.position_before = z[offsets["fir"][0]], z[offsets["fir"][0] + 1]
        delay_line = np.array(z[offsets["delay"][0]: offsets["delay"][1]])
        rows = controller.rows
        inject_setpoint = inject if break_at == "position" else math.nan
        inject_output = inject if break_at == "speed" else math.nan
        measured = (float(rows[0] @ x), float(rows[1] @ x), float(rows[2] @ x))
        z_next = np.zeros(total)
        if self.dt is not None:
            applied = cascade_tick(params[0], st, delay_line, 0, *measured, -math.inf, math.inf, r, 0.0, 0.0, 0.0,
                                   inject_setpoint, inject_output)
            z_next[offsets["x"][0]: offsets["x"][1]] = self.phi @ x + self.gamma * applied
            z_next[offsets["delay"][0]: offsets["delay"][1]] = delay_line
            if offsets["fir"][1] > offsets["fir"][0]:
                z_next[offsets["fir"][0]], z_next[offsets["fir"][0] + 1] = st.previous_position, st.position_before
            z_next[offsets["i"][0]] = st.speed_integrator
            if controller.current is not None:
                z_next[offsets["ic"][0]] = st.current_integrator
        else:
            applied = cascade_law(params[0], st, *measured, -math.inf, math.inf, r, 0.0, 0.0, 0.0, True, True, True,
                                  inject_setpoint, inject_output)
            z_next[offsets["x"][0]: offsets["x"][1]] = self.a @ x + self.b * applied
            z_next[offsets["i"][0]] = st.speed_rate
            if controller.current is not None:
                z_next[offsets["ic"][0]] = st.current_rate
        ret = st.position_output if break_at == "position" else (st.speed_output if break_at == "speed" else 0.0)
        return z_next, np.array([measured[0], st.speed_measured, st.command, ret])

    def system(self, loop: str, kind: str, gains: Gains | None = None) -> LinearSystem:
        """``kind`` 'open' (loop broken at its point, input injected, output = -return) or 'closed'
        (reference of that loop to [position, speed, command])."""
        controller = with_gains(self.controller, gains) if gains is not None else self.controller
        if loop == "position" and controller.position is None:
            raise AnalysisError("the case has no position loop")
        if loop == "speed" and controller.position is not None:
            controller = replace(controller, position=None)  # the speed loop on its own, position loop open
        controller = controller.linearised()
        params = controller.parameters()
        _, total = self._layout(controller)
        break_at = loop if kind == "open" else None

        def probe(z, r, w):
            return self._tick(controller, params, z, r, w, break_at)

        a = np.zeros((total, total))
        c = np.zeros((4, total))
        for j in range(total):
            unit = np.zeros(total)
            unit[j] = 1.0
            a[:, j], c[:, j] = probe(unit, 0.0, 0.0)
        zero = np.zeros(total)
        if kind == "open":
            b_col, d_col = probe(zero, 0.0, 1.0)
            return LinearSystem(a, b_col[:, None], -c[3:4], -d_col[3:4, None], self.dt)
        b_col, d_col = probe(zero, 1.0, 0.0)
        return LinearSystem(a, b_col[:, None], c[:3], d_col[:3, None], self.dt)


# ------------------------------------------------------------------------------------ margins
@dataclass(frozen=True)
class Crossover:
    """One gain crossover |L(jw)| = 1 of a loop.

    ``phase_margin_deg`` in [-180, 180): the phase above -180 deg, wrapped (python-control's
    convention; negative: a phase lead that large puts this crossover on -1). ``delay_margin_s``:
    the extra delay that turns this crossover's phase down onto -180 deg (mod 360), always >= 0 --
    a lightly damped resonance that crosses 0 dB with its phase near +90 deg has a negative
    wrapped margin but needs 270 deg of lag to be destabilised.
    """

    frequency_rad_s: float
    phase_margin_deg: float
    delay_margin_s: float

    def to_dict(self) -> dict:
        return {"frequency_rad_s": self.frequency_rad_s, "phase_margin_deg": self.phase_margin_deg,
                "delay_margin_s": self.delay_margin_s}


@dataclass(frozen=True)
class Margins:
    """Stability margins of a loop gain.

    ``phase_margin_deg`` [deg] at ``crossover_rad_s`` [rad/s]: of the crossover with the smallest
    |phase margin|, and ``gain_margin_db`` [dB] at ``phase_crossover_rad_s`` [rad/s]: of the -180 deg
    crossing with the gain margin closest to 0 dB (python-control's ``stability_margins``);
    ``delay_margin_s`` [s]: the smallest delay that destabilises, over every crossover;
    ``crossovers``: each gain crossover with its own margins, in increasing frequency.
    """

    phase_margin_deg: float | None
    crossover_rad_s: float | None
    gain_margin_db: float | None
    phase_crossover_rad_s: float | None
    delay_margin_s: float | None
    crossovers: tuple[Crossover, ...] = ()

    def nearest(self, frequency_rad_s: float) -> Crossover | None:
        """The crossover closest to a frequency (in log)."""
        if not self.crossovers:
            return None
        return min(self.crossovers, key=lambda c: abs(math.log(c.frequency_rad_s / frequency_rad_s)))

    def to_dict(self) -> dict:
        return {
            "phase_margin_deg": self.phase_margin_deg,
            "crossover_rad_s": self.crossover_rad_s,
            "crossover_hz": None if self.crossover_rad_s is None else self.crossover_rad_s / (2 * math.pi),
            "gain_margin_db": self.gain_margin_db,
            "phase_crossover_rad_s": self.phase_crossover_rad_s,
            "delay_margin_s": self.delay_margin_s,
            "crossovers": [c.to_dict() for c in self.crossovers],
        }


def _refine(f, lo: float, hi: float, iterations: int = 60) -> float:
    """Root of f on [lo, hi] (log-bisection), f(lo) and f(hi) of opposite signs."""
    flo = f(lo)
    for _ in range(iterations):
        mid = math.sqrt(lo * hi)
        fm = f(mid)
        if (fm > 0) == (flo > 0):
            lo, flo = mid, fm
        else:
            hi = mid
        if hi / lo - 1 < 1e-13:
            break
    return math.sqrt(lo * hi)


def margins(response, omega: np.ndarray, *, delay: float = 0.0) -> Margins:
    """Margins of a loop gain ``L(jw) * exp(-j w delay)`` given as ``response(omega) -> complex``.

    ``omega`` is the search grid (must resolve the crossings' order; each crossing is refined).
    """
    def loop(w):
        value = response(np.atleast_1d(w))
        return value * np.exp(-1j * np.atleast_1d(w) * delay)

    values = loop(omega)
    magnitude = np.abs(values)
    crossovers = []
    above = magnitude > 1
    for k in np.nonzero(above[:-1] != above[1:])[0]:
        w = _refine(lambda x: abs(loop(x)[0]) - 1.0, omega[k], omega[k + 1])
        pm = (math.degrees(np.angle(loop(w)[0])) % 360.0) - 180.0  # [-180, 180)
        crossovers.append(Crossover(w, pm, math.radians(pm % 360.0) / w))
    imag = values.imag
    phase_crossings = []
    for k in np.nonzero(np.sign(imag[:-1]) != np.sign(imag[1:]))[0]:
        if imag[k] == 0 and imag[k + 1] == 0:
            continue
        w = _refine(lambda x: loop(x)[0].imag, omega[k], omega[k + 1])
        value = loop(w)[0]
        if value.real < 0:
            phase_crossings.append((-20 * math.log10(abs(value)), w))
    headline = min(crossovers, key=lambda c: abs(c.phase_margin_deg)) if crossovers else None
    gm, wg = min(phase_crossings, key=lambda c: abs(c[0])) if phase_crossings else (None, None)
    dm = min(c.delay_margin_s for c in crossovers) if crossovers else None
    return Margins(headline.phase_margin_deg if headline else None, headline.frequency_rad_s if headline else None,
                   gm, wg, dm, tuple(crossovers))


@dataclass(frozen=True)
class StepInfo:
    """Characteristics of a closed loop's unit step response (python-control ``step_info``
    semantics): ``rise_time_s`` [s] from 10 % to 90 % of ``steady_state``, ``settling_time_s`` [s]
    into a 2 % band, ``overshoot_percent`` [%] over the final value, ``peak`` (in the loop's output
    unit) at ``peak_time_s`` [s]. An unstable loop has no step response: ``unstable`` is True and
    every value None. A value that the response does not reach (it never rises to 90 %, never
    settles) is None."""

    rise_time_s: float | None = None
    settling_time_s: float | None = None
    overshoot_percent: float | None = None
    peak: float | None = None
    peak_time_s: float | None = None
    steady_state: float | None = None
    unstable: bool = False

    def to_dict(self) -> dict:
        return {"rise_time_s": self.rise_time_s, "settling_time_s": self.settling_time_s,
                "overshoot_percent": self.overshoot_percent, "peak": self.peak, "peak_time_s": self.peak_time_s,
                "steady_state": self.steady_state, "unstable": self.unstable}


def step_info(t: np.ndarray, y: np.ndarray, final: float | None = None, settling: float = 0.02,
              rise=(0.1, 0.9)) -> StepInfo:
    """Rise time, settling time, overshoot, peak of a step response ``y`` at times ``t`` [s]
    (python-control ``step_info`` semantics); ``final``: the steady-state value (default: the
    last sample); ``settling``: the settling band as a fraction of it; ``rise``: the rise-time
    fractions."""
    final = float(y[-1]) if final is None else final
    if final == 0 or not np.isfinite(final):
        return StepInfo(peak=float(np.max(np.abs(y))), peak_time_s=float(t[int(np.argmax(np.abs(y)))]), steady_state=final)
    sign = 1.0 if final > 0 else -1.0
    ys = sign * y
    fs = abs(final)
    try:
        t_lo = t[np.nonzero(ys >= rise[0] * fs)[0][0]]
        t_hi = t[np.nonzero(ys >= rise[1] * fs)[0][0]]
        rise_time = float(t_hi - t_lo)
    except IndexError:
        rise_time = None
    outside = np.nonzero(np.abs(ys - fs) > settling * fs)[0]
    settling_time = float(t[outside[-1] + 1]) if outside.size and outside[-1] + 1 < len(t) else (0.0 if not outside.size else None)
    peak_index = int(np.argmax(ys))
    overshoot = max(0.0, (ys[peak_index] - fs) / fs * 100.0)
    return StepInfo(rise_time, settling_time, float(overshoot), float(y[peak_index]), float(t[peak_index]), float(final))


# ------------------------------------------------------------------------------------ analysis
@dataclass(frozen=True, eq=False)
class LoopAnalysis:
    """One loop of a cascade on the complete model: the open- and closed-loop frequency responses
    at ``omega`` [rad/s] (complex, output per reference in the loop's ``unit``), the margins, the
    closed loop's -3 dB ``bandwidth_rad_s`` [rad/s] and resonance peak [dB] at ``resonance_rad_s``
    [rad/s], whether the closed loop is stable, and its step response (``step_time`` [s],
    ``step_response``, NaN for an unstable loop) with its characteristics ``step``."""

    name: str
    omega: np.ndarray
    open_loop: np.ndarray
    closed_loop: np.ndarray
    margins: Margins
    bandwidth_rad_s: float | None
    resonance_peak_db: float
    resonance_rad_s: float
    stable: bool
    step_time: np.ndarray
    step_response: np.ndarray
    step: StepInfo
    unit: str

    def to_dict(self) -> dict:
        return {"loop": self.name, "stable": self.stable, **self.margins.to_dict(),
                "bandwidth_rad_s": self.bandwidth_rad_s,
                "bandwidth_hz": None if self.bandwidth_rad_s is None else self.bandwidth_rad_s / (2 * math.pi),
                "resonance_peak_db": self.resonance_peak_db, "resonance_rad_s": self.resonance_rad_s, "step": self.step.to_dict()}


@dataclass(frozen=True, eq=False)
class FrequencyResult:
    """Frequency analysis of a cascade: each loop's :class:`LoopAnalysis` by name ("speed",
    "position"), the controller's ``sample_time`` [s] (None: continuous), how the loops were
    formed (``method``), the gains analysed and notes on what the numbers mean."""

    loops: dict[str, LoopAnalysis]
    sample_time: float | None
    method: str
    gains: Gains
    notes: tuple[str, ...] = field(default=())

    def to_dict(self) -> dict:
        return {"sample_time_s": self.sample_time, "method": self.method,
                "gains": {"kp": self.gains.kp, "ti": self.gains.ti, "kv": self.gains.kv, "structure": self.gains.structure},
                "loops": {name: loop.to_dict() for name, loop in self.loops.items()}, "notes": list(self.notes)}

    def to_pandas(self):
        import pandas as pd

        return pd.DataFrame([{k: v for k, v in loop.to_dict().items() if k != "step"} | {f"step {k}": v for k, v in loop.step.to_dict().items()}
                             for loop in self.loops.values()]).set_index("loop")


def analysis_grid(cascade: Cascade, points: int = 2500) -> np.ndarray:
    """Log grid from well below the slowest to the Nyquist frequency (or far above the fastest pole)."""
    poles = np.linalg.eigvals(cascade.a)
    magnitude = np.abs(poles)
    magnitude = magnitude[magnitude > 1e-8 * magnitude.max()] if magnitude.size else np.array([])
    if not magnitude.size:  # every plant pole at s = 0 (free masses, no friction, no actuator lag)
        if cascade.dt is None:
            raise AnalysisError("the plant's poles are all at s = 0 (free bodies without friction or actuator lag) and the "
                                "controller is continuous, so the loops have no frequency scale to analyse them on; give "
                                "the actuator a time_constant, the model friction, or the controller a sample_time")
        magnitude = np.array([math.pi / cascade.dt * 1e-6])  # the sample rate sets the scale
    low = max(magnitude.min() / 1000, 1e-4)
    high = math.pi / cascade.dt * (1 - 1e-9) if cascade.dt is not None else magnitude.max() * 100
    grid = np.geomspace(low, high, points)
    # resonances: add points across each lightly damped pole below the top
    extra = []
    for s in poles:
        if s.imag > 0 and abs(s) < high:
            zeta = max(-s.real / abs(s), 1e-6)
            extra.append(abs(s.imag) + zeta * abs(s) * np.linspace(-5, 5, 41))
    if extra:
        grid = np.unique(np.concatenate([grid] + extra))
        grid = grid[(grid > 0) & (grid <= high)]
    return grid


def loop_analysis(cascade: Cascade, loop: str, gains: Gains | None = None, *, grid: np.ndarray | None = None,
                  step_samples: int | None = None) -> LoopAnalysis:
    grid = analysis_grid(cascade) if grid is None else grid
    open_system = cascade.system(loop, "open", gains)
    closed_system = cascade.system(loop, "closed", gains)
    open_values = open_system.siso(grid)
    output = 0 if loop == "position" else 1
    closed_values = closed_system.response(grid)[:, output, 0]
    m = margins(open_system.siso, grid)
    dc = abs(closed_system.response(np.array([grid[0] * 1e-3]))[0, output, 0])
    magnitude = np.abs(closed_values)
    below = np.nonzero(magnitude < dc / math.sqrt(2))[0]
    bandwidth = None
    if below.size and below[0] > 0:
        k = below[0]
        bandwidth = _refine(lambda w: abs(closed_system.response(np.array([w]))[0, output, 0]) - dc / math.sqrt(2),
                            grid[k - 1], grid[k])
    peak = int(np.argmax(magnitude))
    stable = closed_system.stable(outputs=[output, 2])
    # step: long enough to settle at the crossover's pace
    wc = m.crossover_rad_s or (bandwidth or 1.0)
    span = 40 * 2 * math.pi / wc
    if cascade.dt is not None:
        samples = step_samples or int(min(max(span / cascade.dt, 200), 200000))
    else:
        samples = step_samples or 4000
    if stable:
        t, y = closed_system.step(samples) if cascade.dt is not None else closed_system.step(samples, span)
        response = y[:, output]
    else:  # an unstable loop has no step response to show: it diverges
        t = np.arange(samples + 1) * (cascade.dt if cascade.dt is not None else span / samples)
        response = np.full(t.shape, np.nan)
    # static gain just above DC: a pole at z = 1 that the output cannot see (a floating axis's
    # position under speed control) would make the value at exactly DC 0/0
    final = float(closed_system.response(np.array([grid[0] * 1e-3]))[0, output, 0].real) if stable else None
    info = step_info(t, response, final) if stable else StepInfo(unstable=True)
    unit = cascade.plant.system.linear.output_units[cascade.plant.system.linear.output_names.index(
        cascade.controller.position.output if loop == "position" else cascade.controller.speed.output)]
    if loop == "speed" and cascade.controller.speed.from_position:
        unit += "/s"
    return LoopAnalysis(loop, grid, open_values, closed_values, m, bandwidth, 20 * math.log10(magnitude[peak] / dc) if dc > 0 else math.nan,
                        float(grid[peak]), stable, t, response, info, unit)


def frequency_analysis(plant: Plant, controller: CascadeController, loops=("speed", "position"), gains: Gains | None = None) -> FrequencyResult:
    """Open- and closed-loop responses, margins, bandwidths and steps of the cascade loops."""
    cascade = Cascade(plant, controller)
    names = [name for name in loops if name != "position" or controller.position is not None]
    grid = analysis_grid(cascade)
    results = {name: loop_analysis(cascade, name, gains, grid=grid) for name in names}
    method = ("sampled loop evaluated exactly on the unit circle z = exp(jwT) (ZOH plant, "
              f"{controller.delay} sample(s) of delay), up to the Nyquist frequency {math.pi / cascade.dt:.6g} rad/s"
              if cascade.dt is not None else "continuous loop, s = jw")
    notes = ["Coulomb friction and smooth non-linearities are left out of the linear loops; backlash counts as engaged"]
    return FrequencyResult(results, cascade.dt, method, gains or gains_of(controller), tuple(notes))
