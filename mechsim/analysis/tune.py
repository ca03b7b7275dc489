r"""Controller tuning of the cascade (SICOMAT III.B): frequency approach and time approach.

Frequency approach (III.B.1-2):

1. The bandwidths follow from the first flexible mode ``f`` of the mechanics:
   ``w_speed = 2 pi f / c_v`` and ``w_pos = 2 pi f / c_p`` (SICOMAT: c_v = 4, c_p = 16).
2. Initial tuning on the rigid model -- the axis as one rigid body along the actuator,
   ``v = K F / s`` with ``K = sum_r (c phi_r)(phi_r^T g)`` over its rigid-body modes -- for a PI:
   ``L = kp (1 + 1/(ti s)) K / s`` has phase ``-90 - atan(1/(w ti))`` and a phase margin ``phi`` at
   ``w`` for ``ti = tan(phi) / w`` and ``kp = w / (K sqrt(1 + 1/(w ti)^2))``. Then the position
   gain that puts the position loop's crossover at ``w_pos`` on the rigid closed speed loop.
3. Optimisation on the complete model (flexible mechanics, current loop, sampling, delay,
   measurement location; the exact sampled loop of :mod:`.frequency`): Nelder-Mead on
   (log kp, log ti) for the phase margin at the wanted crossover; if the gain margin is below the
   requirement (SICOMAT: "too small gain margin may be obtained in spite of a good phase
   margin"), again with the gain margin as a constraint, starting from that result.
   The position gain is then the one that puts the crossover of the complete position loop at
   ``w_pos``; its phase and gain margins are checked.

Time approach (III.B.3): the procedure of CNC makers, by simulated steps of the sampled loop:
integral action pushed to low frequency (large ti), kp for the target speed overshoot, then ti
for the overshoot window, then the position gain for the target position overshoot.

A requirement that cannot be met ends with :class:`AnalysisError` saying which and what was
reached, never with a silently poor result.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import AnalysisError
from ..control.cascade import CascadeController
from ..models.plant import Plant
from .frequency import Cascade, Gains, analysis_grid, gains_of, loop_analysis, margins


@dataclass(frozen=True)
class TuneOptions:
    method: str = "frequency"
    c_speed: float = 4.0
    c_position: float = 16.0
    phase_margin_speed_deg: float = 45.0
    phase_margin_position_deg: float = 60.0
    gain_margin_db: float = 6.0
    speed_overshoot: float = 0.10
    integral_overshoot: tuple[float, float] = (0.20, 0.40)
    position_overshoot: float = 0.02
    min_phase_margin_deg: float = 30.0  # time approach: least phase margin of both loops' results


@dataclass(frozen=True)
class LoopSummary:
    """What gains achieve on one loop of the complete model: ``phase_margin_deg`` [deg] at
    ``crossover_rad_s`` [rad/s] (the crossover a tuning designs, else python-control's headline),
    ``gain_margin_db`` [dB], ``delay_margin_s`` [s] over every crossover, the number of
    ``crossovers``, the closed loop's ``bandwidth_rad_s`` [rad/s], stability and step
    ``overshoot_percent`` [%] and ``rise_time_s`` [s] (None where the loop has none)."""

    phase_margin_deg: float | None
    crossover_rad_s: float | None
    gain_margin_db: float | None
    delay_margin_s: float | None
    crossovers: int
    bandwidth_rad_s: float | None
    stable: bool
    overshoot_percent: float | None
    rise_time_s: float | None

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True, eq=False)
class Tuning:
    """Gains with what they achieve on the complete model: the speed loop's and (with a position
    loop) the position loop's :class:`LoopSummary`, and the loops' analyses for the report."""

    gains: Gains
    speed: LoopSummary
    position: LoopSummary | None
    loops: dict = field(default_factory=dict, compare=False, repr=False)  # LoopAnalysis per loop, for the report

    def to_dict(self) -> dict:
        speed = {"kp": self.gains.kp, "ti": self.gains.ti, "structure": self.gains.structure, **self.speed.to_dict()}
        out = {"speed_loop": speed}
        if self.position is not None:
            out["position_loop"] = {"kv": self.gains.kv, **self.position.to_dict()}
        return out


@dataclass(frozen=True)
class FrequencyTargets:
    """What the frequency approach aims at: the crossovers [rad/s] from the first flexible mode
    (w = 2 pi f / c), the speed loop's phase margin [deg] at its crossover, the least position
    phase margin [deg] and gain margin [dB], the divisors c, and the rigid model's speed gain
    K (v = K F / s) the start values come from."""

    speed_crossover_rad_s: float
    position_crossover_rad_s: float | None
    speed_phase_margin_deg: float
    position_phase_margin_deg_min: float
    gain_margin_db_min: float
    c_speed: float
    c_position: float
    rigid_speed_gain: float

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class TimeTargets:
    """What the time approach aims at: step overshoots as fractions (speed, the window of the
    integral action, position) and the least phase margin [deg] and gain margin [dB] of both loops."""

    speed_overshoot: float
    integral_overshoot: tuple[float, float]
    position_overshoot: float
    phase_margin_deg_min: float
    gain_margin_db_min: float

    def to_dict(self) -> dict:
        out = dataclasses.asdict(self)
        out["integral_overshoot"] = list(self.integral_overshoot)
        return out


@dataclass(frozen=True)
class TuningStep:
    """One recorded evaluation of a tuning: its ``stage``, the gains tried and what they gave on
    the loop tuned at that stage (margins [deg, rad/s, dB] or step overshoot [%] and rise time [s];
    None where the stage does not look at it)."""

    stage: str
    kp: float
    ti: float | None
    kv: float | None = None
    stable: bool | None = None
    phase_margin_deg: float | None = None
    crossover_rad_s: float | None = None
    gain_margin_db: float | None = None
    overshoot_percent: float | None = None
    rise_time_s: float | None = None

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


@dataclass(frozen=True, eq=False)
class TuneResult:
    """A tuning: the gains it found (``optimised``) with what they achieve on the complete sampled
    loop, the starting point, and every requirement the gains do not meet (``unmet``: empty when
    the tuning is feasible; otherwise ``optimised`` is the best compromise found)."""

    method: str
    mechanical_frequency_hz: float | None
    targets: FrequencyTargets | TimeTargets
    initial: Tuning | None
    optimised: Tuning
    iterations: int
    history: tuple[TuningStep, ...] = ()
    notes: tuple[str, ...] = field(default=())
    unmet: tuple[str, ...] = field(default=())

    @property
    def feasible(self) -> bool:
        return not self.unmet

    def to_dict(self) -> dict:
        document = {"method": self.method, "mechanical_frequency_hz": self.mechanical_frequency_hz,
                    "targets": self.targets.to_dict(), **self.optimised.to_dict(),
                    "initial": self.initial.to_dict() if self.initial is not None else None,
                    "iterations": self.iterations, "history": [step.to_dict() for step in self.history], "notes": list(self.notes),
                    "feasible": self.feasible, "unmet": list(self.unmet)}
        return document

    def to_pandas(self):
        import pandas as pd

        rows = []
        for label, tuning in (("initial", self.initial), ("optimised", self.optimised)):
            if tuning is None:
                continue
            row = {"tuning": label, "kp": tuning.gains.kp, "ti [s]": tuning.gains.ti, "kv [1/s]": tuning.gains.kv}
            for loop, values in (("speed", tuning.speed), ("position", tuning.position)):
                if values is not None:
                    for key in ("phase_margin_deg", "crossover_rad_s", "gain_margin_db", "overshoot_percent"):
                        row[f"{loop} {key}"] = getattr(values, key)
            rows.append(row)
        return pd.DataFrame(rows).set_index("tuning")


def _summary(analysis, design_rad_s: float | None = None) -> LoopSummary:
    """A loop's margins; with ``design_rad_s`` the phase margin and crossover are those of the
    crossover nearest that frequency (the one a tuning designs), else python-control's headline."""
    m = analysis.margins
    design = m.nearest(design_rad_s) if design_rad_s is not None else None
    pm, wc = (design.phase_margin_deg, design.frequency_rad_s) if design is not None else (m.phase_margin_deg, m.crossover_rad_s)
    return LoopSummary(pm, wc, m.gain_margin_db, m.delay_margin_s, len(m.crossovers), analysis.bandwidth_rad_s,
                       analysis.stable, analysis.step.overshoot_percent, analysis.step.rise_time_s)


def evaluate(cascade: Cascade, gains: Gains, design: tuple[float, float] | None = None) -> Tuning:
    """What ``gains`` achieve on the complete loop; ``design``: (speed, position) crossovers a
    tuning aimed at [rad/s], whose margins are then the ones summarised."""
    speed = loop_analysis(cascade, "speed", gains)
    position = loop_analysis(cascade, "position", gains) if cascade.controller.position is not None and gains.kv else None
    loops = {"speed": speed} | ({"position": position} if position else {})
    w_speed, w_position = design if design is not None else (None, None)
    return Tuning(gains, _summary(speed, w_speed), _summary(position, w_position) if position else None, loops)


def rigid_gain(plant: Plant, controller: CascadeController, modal) -> tuple[float, float]:
    """(K_speed, K_position): the rigid model's v = K F / s gains from the rigid-body modes.

    F is the actuator command times its static gain (force per command unit).
    """
    actuator = plant.actuator
    if actuator.kind in ("dc_motor", "bldc") and controller.current is None:
        raise AnalysisError("the rigid-model tuning needs a force or current command; this DC motor is voltage driven "
                            "(add a current loop)")
    static = actuator.output_command + (actuator.output_state * actuator.command_gain / -actuator.self_gain if actuator.has_state else 0.0)
    if actuator.kind in ("dc_motor", "bldc"):
        static = actuator.output_state  # a current loop makes the command a current: torque = k_t i
    linear = plant.system.linear
    rigid = [m for m in modal.modes if m.rigid_body]
    if not rigid:
        raise AnalysisError("the frequency approach designs on a rigid model: this axis has no rigid-body mode along the "
                            "actuator (it is held by springs); tune by the time approach")
    g = linear.input_matrix[:, linear.input_names.index(plant.actuator_input)]
    n = plant.n_dof
    speed_row = controller.speed.row[n: 2 * n] if not controller.speed.from_position else controller.speed.row[:n]
    k_speed = sum(float(speed_row @ m.shape) * float(m.shape @ g) for m in rigid) * static
    k_position = k_speed
    if controller.position is not None:
        k_position = sum(float(controller.position.row[:n] @ m.shape) * float(m.shape @ g) for m in rigid) * static
    if k_speed <= 0:
        raise AnalysisError("the measured speed does not move with the actuator's rigid-body motion (K <= 0): check the sign "
                            "of the actuator input and of the measured output")
    return k_speed, k_position


def initial_rigid(k_speed: float, k_position: float, w_speed: float, w_position: float, phase_margin_deg: float,
                  structure: str, has_position: bool) -> tuple[Gains, dict]:
    phi = math.radians(phase_margin_deg)
    if structure == "P":
        ti = None
        kp = w_speed / k_speed
    else:
        ti = math.tan(phi) / w_speed
        kp = w_speed / (k_speed * math.sqrt(1 + 1 / (w_speed * ti) ** 2))
    kv = None
    position = None
    if has_position:
        s = 1j * w_position
        loop = kp * (1 + (1 / (ti * s) if ti else 0)) * k_speed / s
        closed = loop / (1 + loop)
        ratio = k_position / k_speed
        kv = w_position / (abs(closed) * ratio)
        lp = kv * closed * ratio / s
        position = {"phase_margin_deg": 180 + math.degrees(np.angle(lp)), "crossover_rad_s": w_position}
    speed = {"phase_margin_deg": phase_margin_deg, "crossover_rad_s": w_speed}
    return Gains(kp, ti, kv, structure), {"speed": speed, "position": position}


def tune(plant: Plant, controller: CascadeController, modal, options: TuneOptions = TuneOptions()) -> TuneResult:
    """Tune the case's cascade; see the module docstring."""
    if controller is None:
        raise AnalysisError("tuning needs a control section")
    if options.method == "time":
        return _tune_time(plant, controller, modal, options)
    return _tune_frequency(plant, controller, modal, options)


def _speed_margins(cascade: Cascade, grid: np.ndarray, gains: Gains):
    system = cascade.system("speed", "open", gains)
    return margins(system.siso, grid), system


def _tune_frequency(plant, controller, modal, options: TuneOptions) -> TuneResult:
    from scipy.optimize import minimize

    first = modal.first_flexible()
    f_mech = first.frequency_hz
    w_speed = 2 * math.pi * f_mech / options.c_speed
    w_position = 2 * math.pi * f_mech / options.c_position
    structure = controller.speed.structure.name
    if structure == "P" and controller.position is None:
        raise AnalysisError("nothing to tune: a P speed loop without position loop has one gain; set kp for the crossover")
    cascade = Cascade(plant, controller)
    if cascade.dt is not None and w_speed >= math.pi / cascade.dt:
        raise AnalysisError(f"the speed-loop bandwidth {w_speed:.4g} rad/s is above the Nyquist frequency {math.pi / cascade.dt:.4g} rad/s")
    k_speed, k_position = rigid_gain(plant, controller, modal)
    initial_gains, _ = initial_rigid(k_speed, k_position, w_speed, w_position, options.phase_margin_speed_deg, structure,
                                     controller.position is not None)
    grid = analysis_grid(cascade, points=1500)
    target_pm = options.phase_margin_speed_deg
    count = {"n": 0}
    history = []

    def gains_from(x):
        return Gains(math.exp(x[0]), math.exp(x[1]) if structure != "P" else None, initial_gains.kv, structure)

    def objective(x, with_gain_margin: bool):
        count["n"] += 1
        m, system = _speed_margins(cascade, grid, gains_from(x))
        # the design crossover is the one at the wanted bandwidth (a resonance may cross 0 dB too)
        design = m.nearest(w_speed)
        if design is None:
            return 1e6
        value = ((design.phase_margin_deg - target_pm) / 0.25) ** 2 + ((design.frequency_rad_s / w_speed - 1) / 0.005) ** 2
        if with_gain_margin and m.gain_margin_db is not None and m.gain_margin_db < options.gain_margin_db:
            value += ((options.gain_margin_db - m.gain_margin_db) / 0.05) ** 2 * 100
        return value

    x0 = np.log([initial_gains.kp, initial_gains.ti if initial_gains.ti else 1.0])
    if structure == "P":
        raise AnalysisError("the frequency approach tunes PI or IP speed loops (this one is P)")
    first_pass = minimize(objective, x0, args=(False,), method="Nelder-Mead", options={"xatol": 1e-6, "fatol": 1e-6, "maxiter": 400})
    best = first_pass.x
    m_first, _ = _speed_margins(cascade, grid, gains_from(best))
    history.append(_margin_step("phase margin and bandwidth", best, m_first))
    notes = []
    if m_first.gain_margin_db is not None and m_first.gain_margin_db < options.gain_margin_db:
        second = minimize(objective, best, args=(True,), method="Nelder-Mead", options={"xatol": 1e-6, "fatol": 1e-6, "maxiter": 600})
        best = second.x
        m_second, _ = _speed_margins(cascade, grid, gains_from(best))
        history.append(_margin_step("with the gain-margin constraint", best, m_second))
        notes.append(f"the phase-margin tuning left a gain margin of {m_first.gain_margin_db:.2f} dB; re-optimised with the "
                     f"{options.gain_margin_db:g} dB constraint")
    speed_gains = gains_from(best)
    # position loop: crossover at w_pos on the complete model (the loop gain is proportional to kv)
    kv = None
    if controller.position is not None:
        unit = Cascade(plant, controller).system("position", "open", Gains(speed_gains.kp, speed_gains.ti, 1.0, structure))
        kv = 1.0 / abs(unit.siso(np.array([w_position]))[0])
    final_gains = Gains(speed_gains.kp, speed_gains.ti, kv, structure)
    initial = evaluate(cascade, initial_gains, (w_speed, w_position))
    final = evaluate(cascade, final_gains, (w_speed, w_position))
    unmet = _unmet(final, options, w_speed, w_position)
    if unmet:
        notes.append(f"requirements not met by the best compromise found ({_reached(final_gains)}): " + "; ".join(unmet))
    targets = FrequencyTargets(w_speed, w_position, options.phase_margin_speed_deg, options.phase_margin_position_deg,
                               options.gain_margin_db, options.c_speed, options.c_position, k_speed)
    notes.insert(0, f"first flexible mode {f_mech:.5g} Hz (mode {first.number}): w_speed = 2 pi f / {options.c_speed:g}, "
                    f"w_pos = 2 pi f / {options.c_position:g}")
    return TuneResult("frequency", f_mech, targets, initial, final, count["n"], tuple(history), tuple(notes), tuple(unmet))


def _unmet(tuning: Tuning, options: TuneOptions, w_speed: float | None, w_position: float | None) -> list[str]:
    """Every requirement ``tuning`` misses, in words with the value reached (empty: all met).
    ``w_speed``/``w_position`` [rad/s]: the crossovers the frequency approach aims at (its phase
    margins at them); None: the time approach, whose results need ``min_phase_margin_deg`` on both
    loops. Both need the gain margin."""
    failures = []
    frequency = w_speed is not None
    s = tuning.speed
    if not s.stable:
        failures.append("the speed loop is unstable")
    if s.phase_margin_deg is None:
        failures.append("the speed loop has no gain crossover")
    elif frequency:
        if abs(s.phase_margin_deg - options.phase_margin_speed_deg) > 1.0:
            failures.append(f"speed phase margin {s.phase_margin_deg:.2f} deg, wanted {options.phase_margin_speed_deg:g} +- 1 deg")
        if abs(s.crossover_rad_s / w_speed - 1) > 0.02:
            failures.append(f"speed crossover {s.crossover_rad_s:.4g} rad/s, wanted {w_speed:.4g} rad/s +- 2 %")
    elif s.phase_margin_deg < options.min_phase_margin_deg:
        failures.append(f"speed phase margin {s.phase_margin_deg:.2f} deg at {s.crossover_rad_s:.4g} rad/s, "
                        f"needed >= {options.min_phase_margin_deg:g} deg")
    if s.gain_margin_db is not None and s.gain_margin_db < options.gain_margin_db - 1e-6:
        failures.append(f"speed gain margin {s.gain_margin_db:.2f} dB, needed >= {options.gain_margin_db:g} dB")
    p = tuning.position
    if p is not None:
        least = options.phase_margin_position_deg if frequency else options.min_phase_margin_deg
        if not p.stable:
            failures.append("the position loop is unstable")
        elif p.phase_margin_deg is not None and p.phase_margin_deg < least:
            failures.append(f"position phase margin {p.phase_margin_deg:.2f} deg at {p.crossover_rad_s:.4g} rad/s, "
                            f"needed >= {least:g} deg")
        if p.gain_margin_db is not None and p.gain_margin_db < options.gain_margin_db - 1e-6:
            failures.append(f"position gain margin {p.gain_margin_db:.2f} dB, needed >= {options.gain_margin_db:g} dB")
    return failures


def _margin_step(stage: str, x, margins) -> TuningStep:
    """A frequency-approach step: the gains at log-parameters ``x`` and the speed loop's margins."""
    return TuningStep(stage, math.exp(x[0]), math.exp(x[1]), phase_margin_deg=margins.phase_margin_deg,
                      crossover_rad_s=margins.crossover_rad_s, gain_margin_db=margins.gain_margin_db)


def _reached(gains: Gains) -> str:
    return (f"kp = {gains.kp:.5g}, ti = {gains.ti if gains.ti else float('nan'):.5g} s"
            + (f", kv = {gains.kv:.5g}" if gains.kv else ""))


def _tune_time(plant, controller, modal, options: TuneOptions) -> TuneResult:
    """CNC makers' step procedure on the sampled loop (no optimiser: three one-dimensional searches)."""
    cascade = Cascade(plant, controller)
    structure = controller.speed.structure.name if controller.speed.structure.name != "P" else "PI"
    history = []
    f_mech = modal.first_flexible().frequency_hz if any(not m.rigid_body for m in modal.modes) else None
    base = gains_of(controller)
    w_ref = 2 * math.pi * (f_mech or 10.0) / options.c_speed
    ti_large = 100.0 / w_ref

    def speed_step(kp, ti):
        analysis = loop_analysis(cascade, "speed", Gains(kp, ti, base.kv, structure))
        return analysis

    def record(stage, kp, ti, kv, analysis):
        history.append(TuningStep(stage, kp, ti, kv, analysis.stable, overshoot_percent=analysis.step.overshoot_percent,
                                  rise_time_s=analysis.step.rise_time_s))

    def overshoot(analysis) -> float:
        if not analysis.stable:
            return math.inf
        return analysis.step.overshoot_percent / 100.0

    def search(evaluate_at, lo, hi, target, label, increasing=True, rtol=0.02, limit=40):
        """Bisection in log space for overshoot(target) (monotone in the parameter)."""
        value_lo, value_hi = evaluate_at(lo), evaluate_at(hi)
        for _ in range(limit):
            if (value_hi < target) if increasing else (value_lo < target):
                break
            mid = math.sqrt(lo * hi)
            value = evaluate_at(mid)
            if abs(value - target) <= rtol * max(target, 1e-3):
                return mid
            if (value < target) == increasing:
                lo, value_lo = mid, value
            else:
                hi, value_hi = mid, value
            if hi / lo < 1 + 1e-6:
                return mid
        raise AnalysisError(f"time tuning: {label} did not reach the target overshoot {100 * target:.3g} % "
                            f"(between {100 * value_lo:.3g} % and {100 * value_hi:.3g} % for {lo:.4g} .. {hi:.4g})")

    notes = ["steps of the linear sampled loop (ZOH, delay, FIR) at each iteration; Coulomb friction left out"]

    # the margins the result reports are required too: each gain found for an overshoot is moved
    # towards safety until its loop meets them, before the next gain is searched (the overshoot is
    # then smaller than asked, and the note says so)
    def speed_ok(kp_, ti_):
        tuning = evaluate(cascade, Gains(kp_, ti_, None, structure))
        return not [f for f in _unmet(tuning, options, None, None) if f.startswith("speed")]

    # 1. proportional speed gain for the target overshoot, integral action pushed low
    def at_kp(kp):
        analysis = speed_step(kp, ti_large)
        record("speed kp (ti large)", kp, ti_large, None, analysis)
        return overshoot(analysis)

    kp0 = base.kp
    lo, hi = kp0 / 1000, kp0 * 1000
    kp = search(at_kp, lo, hi, options.speed_overshoot, "the speed kp")
    if not speed_ok(kp, ti_large):  # e.g. a resonance crosses 0 dB with too little margin
        lowered = _largest_passing(lambda k: speed_ok(k, ti_large), kp)
        if lowered is not None:
            notes.append(f"speed kp lowered from {kp:.5g} to {lowered:.5g} to meet the speed loop's margins "
                         f"(phase >= {options.min_phase_margin_deg:g} deg, gain >= {options.gain_margin_db:g} dB)")
            kp = lowered
    # 2. integral time for the overshoot window (aim at its middle)
    window = options.integral_overshoot
    target = 0.5 * (window[0] + window[1])

    def at_ti(ti):
        analysis = speed_step(kp, ti)
        record("speed ti", kp, ti, None, analysis)
        return overshoot(analysis)

    ti = search(at_ti, ti_large / 1e5, ti_large, target, "the speed ti", increasing=False, rtol=(window[1] - window[0]) / (2 * target) * 0.5)
    if not speed_ok(kp, ti) and speed_ok(kp, ti_large):  # the integral action costs the margin: slower integral
        raised = _smallest_passing(lambda t: speed_ok(kp, t), ti, ti_large)
        notes.append(f"speed ti raised from {ti:.5g} s to {raised:.5g} s to meet the speed loop's margins")
        ti = raised
    # 3. position gain for the position overshoot
    kv = None
    if controller.position is not None:
        def at_kv(kv_):
            analysis = loop_analysis(cascade, "position", Gains(kp, ti, kv_, structure))
            record("position kv", kp, ti, kv_, analysis)
            return overshoot(analysis)

        def position_ok(kv_):
            tuning = evaluate(cascade, Gains(kp, ti, kv_, structure))
            return not [f for f in _unmet(tuning, options, None, None) if f.startswith("position")]

        kv0 = base.kv or 10.0
        kv = search(at_kv, kv0 / 1000, kv0 * 100, options.position_overshoot, "the position kv", rtol=0.1)
        if not position_ok(kv):
            lowered = _largest_passing(position_ok, kv)
            if lowered is not None:
                notes.append(f"position kv lowered from {kv:.5g} to {lowered:.5g} to meet the position loop's margins")
                kv = lowered
    final = evaluate(cascade, Gains(kp, ti, kv, structure))
    unmet = _unmet(final, options, None, None)
    if unmet:
        notes.append(f"requirements not met by the best compromise found ({_reached(final.gains)}): " + "; ".join(unmet))
    targets = TimeTargets(options.speed_overshoot, tuple(window), options.position_overshoot, options.min_phase_margin_deg,
                          options.gain_margin_db)
    notes = tuple(notes)
    return TuneResult("time", f_mech, targets, evaluate(cascade, base), final, len(history), tuple(history), notes, tuple(unmet))


def _smallest_passing(ok, value: float, limit: float, iterations: int = 30) -> float:
    """The smallest value in [value, limit] for which ``ok`` holds (``ok(limit)`` is known to)."""
    lo, hi = value, limit
    for _ in range(iterations):
        mid = math.sqrt(lo * hi)
        if ok(mid):
            hi = mid
        else:
            lo = mid
        if hi / lo < 1.001:
            break
    return hi


def _largest_passing(ok, value: float, shrink: float = 1000.0, iterations: int = 30) -> float | None:
    """The largest gain in [value / shrink, value] for which ``ok`` holds (log bisection; a
    margin grows as the gain falls), or None when even the smallest fails."""
    lo = value / shrink
    if not ok(lo):
        return None
    hi = value
    for _ in range(iterations):
        mid = math.sqrt(lo * hi)
        if ok(mid):
            lo = mid
        else:
            hi = mid
        if hi / lo < 1.001:
            break
    return lo
