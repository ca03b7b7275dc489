"""Time-domain simulation of a drive train with its actuator and (sampled or continuous) controller.

``simulate(plant, controller, ...)`` returns a :class:`SimulationResult` with named, unit-bearing
signals. Sampled controllers run in the compiled sampled-data loop of :mod:`._kernel` (exact
zero-order-hold propagation of piecewise-linear plants, RK4 with event location otherwise);
continuous controllers and open-loop runs use a SciPy variable-step solver restarted at every
mode event (stick/slip, contact).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ..errors import AnalysisError, ModelError
from ..models.controller import CascadeController
from ..models.plant import COULOMB, KIND_NAMES, MODE_NAMES, PIECEWISE_LINEAR, Plant, derivatives
from ..models.trajectory import Constant
from ._discrete import (ElementArrays, element_arrays, guard_rows_none, kernel_rows, mode_tables, padded_width,
                        zoh_tables_none)

ZOH_MAX_MODES = 729
OMEGA_H = 0.3  # RK4 sub-step from the fastest eigenvalue: |lambda| * h_sub <= 0.3


@dataclass(frozen=True, eq=False)
class Signal:
    name: str
    unit: str
    values: np.ndarray
    description: str = ""


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Named signals on a common time base (python-control ``TimeResponseData`` in spirit).

    ``result["x:load"]`` is an array; ``result.signals`` keeps units and descriptions;
    ``to_pandas()`` gives one column ``"name [unit]"`` per signal.
    """

    name: str
    time: np.ndarray
    signals: dict[str, Signal]
    simulated_time_s: float
    wall_time_s: float
    steps: int
    events: int
    method: str
    sample_time: float | None
    substeps: int | None
    notes: tuple[str, ...] = field(default=())
    jit_time_s: float = 0.0  # one-time load/compile of the compiled kernel, not in wall_time_s
    # wall_time_s covers setup (signals, exact-hold tables) and integration; naming the results
    # (body positions, accelerations, element forces, the time axis) is timed apart
    postprocessing_time_s: float = 0.0
    # the part of wall_time_s spent integrating (the compiled loop, or the variable-step solver);
    # the rest is setup, which does not grow with the duration
    integration_time_s: float = 0.0

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.signals[name].values
        except KeyError:
            raise KeyError(f"no signal {name!r}; signals: {', '.join(self.signals)}") from None

    def __contains__(self, name: str) -> bool:
        return name in self.signals

    @property
    def real_time_factor(self) -> float:
        return self.simulated_time_s / self.wall_time_s if self.wall_time_s > 0 else math.inf

    def unit(self, name: str) -> str:
        return self.signals[name].unit

    def to_pandas(self):
        import pandas as pd

        data = {"time [s]": self.time}
        for signal in self.signals.values():
            data[f"{signal.name} [{signal.unit}]"] = signal.values
        return pd.DataFrame(data).set_index("time [s]")

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "signals": [{"name": s.name, "unit": s.unit, "description": s.description} for s in self.signals.values()],
            "simulated_time_s": self.simulated_time_s,
            "wall_time_s": self.wall_time_s,
            "real_time_factor": self.real_time_factor,
            "jit_time_s": self.jit_time_s,
            "postprocessing_time_s": self.postprocessing_time_s,
            "integration_time_s": self.integration_time_s,
            "steps": self.steps,
            "events": self.events,
            "method": self.method,
            "sample_time_s": self.sample_time,
            "substeps": self.substeps,
            "final": {s.name: float(s.values[-1]) for s in self.signals.values() if s.values.size},
            "notes": list(self.notes),
        }


@dataclass(frozen=True)
class SolverOptions:
    method: str = "auto"  # auto | zoh | rk4 | variable
    substeps: int | None = None
    rtol: float = 1e-8
    atol: float = 1e-12
    variable_method: str = "LSODA"


def initial_modes(plant: Plant, x0: np.ndarray, w0: np.ndarray, elements: ElementArrays | None = None) -> np.ndarray:
    """Modes consistent with the initial state (a contact at rest sticks if it can);
    ``elements``: :func:`element_arrays` of the plant, if at hand. (The sampled loop does the
    same itself, :func:`._kernel.initial_modes_of`, at tick 0.)"""
    from . import _kernel

    e = element_arrays(plant) if elements is None else elements
    mode = np.zeros(len(plant.elements), dtype=np.int64)
    _kernel.initial_modes_of(np.array(x0, dtype=float), np.asarray(w0, float), mode, np.ascontiguousarray(plant.a),
                             np.ascontiguousarray(plant.b), e.kind, e.pos, e.vel, e.inj, e.par)
    return mode


EVENT_LEVELS = 20  # exact event location to h / 2^20 (0.1 ns at 8 kHz)
EXACT_EVENT_MAX_MODES = 243


def _fastest_rate(plant: Plant) -> float:
    """Largest |eigenvalue| over the modes where every contact is closed (stiffest case)."""
    closed = tuple(1 if e.kind in PIECEWISE_LINEAR else 0 for e in plant.elements)  # contacts closed, friction sliding
    a_m, _, _ = plant.affine(closed)
    rate = float(np.max(np.abs(np.linalg.eigvals(a_m)))) if a_m.size else 0.0
    # smooth elements: their local stiffness is not in A; viscous-like terms are bounded by this
    return max(rate, 1e-12)


def _sampled(signal, h: float, count: int) -> np.ndarray:
    """(count, 3): value, rate and acceleration of a signal at t_k = k h. Piecewise-polynomial
    signals (moves) are evaluated in one compiled pass, others by their own ``sample``."""
    pieces = getattr(signal, "pieces", None)
    if pieces is not None:
        from . import _tables

        return _tables.sample_pieces(pieces(), h, count)
    return np.column_stack(signal.sample(np.arange(count) * h))


def _signals_on(h: float, count: int, reference, disturbances, plant: Plant):
    """Reference (count, 3), disturbance inputs (count, n_d) and command offset (count, or 1 when
    there is none) on the ticks."""
    ref = _sampled(reference, h, count)
    dist = np.zeros((count, len(plant.disturbance_names)))
    commanded = any(target == "command" for target, _ in disturbances)
    offset = np.zeros(count if commanded else 1)  # the kernel reads a single zero when there is none
    for target, signal in disturbances:
        values = _sampled(signal, h, count)[:, 0]
        if target == "command":
            offset += values
        else:
            if target not in plant.disturbance_names:
                raise ModelError(f"disturbance input {target!r} is not a free model input; free inputs: {', '.join(plant.disturbance_names) or 'none'}")
            dist[:, plant.disturbance_names.index(target)] += values
    return np.ascontiguousarray(ref), np.ascontiguousarray(dist), np.ascontiguousarray(offset)


def _controller_params(controller: CascadeController | None, plant: Plant, h: float, use_zoh: bool, nsub: int,
                       rec_every: int, n_total: int):
    from . import _kernel as k

    # filled as lists (a numpy item assignment costs ~5x a list's), converted once at the end
    ip = [0] * k.N_INT_PARAMS
    fp = [0.0] * k.N_FLOAT_PARAMS
    rows = np.zeros((4, plant.order))
    actuator = plant.actuator
    fp[k.F_H] = h
    ip[k.I_USE_ZOH] = 1 if use_zoh else 0
    ip[k.I_NSUB] = nsub
    ip[k.I_REC_EVERY] = rec_every
    ip[k.I_N_TOTAL] = n_total
    fp[k.F_CMD_MAX] = actuator.max_command if actuator is not None and actuator.max_command is not None else np.inf
    fp[k.F_VMAX] = np.inf
    fp[k.F_IMAX] = np.inf
    ip[k.I_N_POS] = ip[k.I_N_SPD] = ip[k.I_N_CUR] = 1
    if actuator is not None and actuator.kind == "synchronous" and actuator.voltage_limit is not None:
        ip[k.I_LIMIT_KIND] = 2
        fp[k.F_U], fp[k.F_R], fp[k.F_KE] = actuator.voltage_limit, actuator.resistance, actuator.back_emf
    rows[2] = plant.current_row
    rows[3] = plant.speed_row
    if controller is None:
        return np.array(ip, dtype=np.int64), np.array(fp), rows
    ip[k.I_CONTROL] = 1
    ip[k.I_DELAY] = controller.delay
    if controller.position is not None:
        p = controller.position
        ip[k.I_HAS_POS] = 1
        ip[k.I_N_POS] = controller.ticks(p.period)
        fp[k.F_KV], fp[k.F_KFFV], fp[k.F_KFFA] = p.gain, p.velocity_feedforward, p.acceleration_feedforward
        fp[k.F_VMAX] = p.max_velocity if p.max_velocity is not None else np.inf
        fp[k.F_RES] = p.resolution or 0.0
        rows[0] = p.row
    v = controller.speed
    ip[k.I_N_SPD] = controller.ticks(v.period)
    ip[k.I_SPEED_MODE] = {None: 0, "backward": 1, "fir2": 2}[v.from_position]
    ip[k.I_STRUCT] = {"P": 0, "PI": 1, "IP": 2}[v.structure]
    ip[k.I_AW] = 1 if v.anti_windup else 0
    speed_period = (v.period if v.period is not None else h)
    fp[k.F_T_SPD] = speed_period
    fp[k.F_KP] = v.kp
    fp[k.F_KI_STEP] = v.kp * speed_period / v.ti if v.ti else 0.0
    rows[1] = v.row
    if controller.current is not None:
        c = controller.current
        ip[k.I_HAS_CUR] = 1
        ip[k.I_N_CUR] = controller.ticks(c.period)
        current_period = c.period if c.period is not None else h
        fp[k.F_KPC], fp[k.F_KIC_STEP] = c.kp, c.kp * current_period / c.ti
        fp[k.F_IMAX] = c.max_current if c.max_current is not None else np.inf
    return np.array(ip, dtype=np.int64), np.array(fp), rows


def simulate(
    plant: Plant,
    controller: CascadeController | None,
    *,
    duration: float,
    reference=None,
    disturbances: tuple = (),
    x0: np.ndarray | None = None,
    solver: SolverOptions = SolverOptions(),
    output_step: float | None = None,
    name: str = "run",
    progress: Callable[[float], None] | None = None,
) -> SimulationResult:
    """Simulate ``duration`` seconds.

    Parameters
    ----------
    plant : Plant
        From :func:`mechsim.models.plant.build_plant`.
    controller : CascadeController or None
        Sampled (``sample_time`` set), continuous, or None for an open-loop run in which the
        reference drives the actuator command (or nothing, without an actuator).
    reference : signal, optional
        Set-point of the outermost loop (see :mod:`mechsim.models.trajectory`).
    disturbances : tuple of (target, signal)
        ``target`` is a free model input name, or ``"command"`` for an offset added to the command.
    x0 : ndarray, optional
        Initial plant state (default: at rest at zero).
    solver : SolverOptions
    output_step : float, optional
        Recording interval; a multiple of the controller period (default: every sample).
    progress : callable, optional
        Called with the fraction done, only for runs expected to take more than about 2 s.

    Returns
    -------
    SimulationResult
    """
    if duration <= 0:
        raise AnalysisError("simulation duration must be positive")
    reference = reference if reference is not None else Constant(0.0)
    x0 = np.zeros(plant.order) if x0 is None else np.asarray(x0, dtype=float)
    if x0.shape != (plant.order,):
        raise AnalysisError(f"initial state must have {plant.order} entries")
    sampled = controller is not None and not controller.continuous
    if solver.method == "variable" or not sampled:
        if solver.method in ("zoh", "rk4") and not sampled:
            if output_step is None:
                raise AnalysisError(f"method {solver.method!r} without a sampled controller needs output_step (the hold period)")
            return _simulate_sampled(plant, None, duration, reference, disturbances, x0, solver, output_step, output_step, name, progress)
        if solver.method == "variable" and sampled:
            raise AnalysisError("method 'variable' needs a continuous controller; this one is sampled (the sampled loop is exact between samples)")
        return _simulate_variable(plant, controller, duration, reference, disturbances, x0, solver, output_step, name)
    return _simulate_sampled(plant, controller, duration, reference, disturbances, x0, solver, controller.base_period, output_step, name, progress)


def _simulate_sampled(plant, controller, duration, reference, disturbances, x0, solver, h, output_step, name, progress):
    from . import _kernel as k

    jit_seconds = k.ensure_loaded()
    start = time.perf_counter()
    n_total = int(round(duration / h))
    if n_total < 1:
        raise AnalysisError(f"duration {duration:g} s is shorter than one sample ({h:g} s)")
    rec_every = 1 if output_step is None else max(1, int(round(output_step / h)))
    ref, dist, offset = _signals_on(h, n_total + 1, reference, disturbances, plant)
    method = solver.method
    pwl = plant.smooth
    if method == "zoh" and not pwl:
        raise AnalysisError("method 'zoh' needs a piecewise-linear plant; this one has smooth non-linear elements (use rk4 or auto)")
    elements = element_arrays(plant)
    use_zoh = method in ("auto", "zoh") and pwl and elements.mode_count <= ZOH_MAX_MODES
    if method == "zoh" and not use_zoh:
        raise AnalysisError(f"too many mode combinations ({elements.mode_count}) for exact propagation; use rk4")
    exact_events = use_zoh and elements.mode_count <= EXACT_EVENT_MAX_MODES and len(plant.elements) > 0
    if solver.substeps:
        nsub = solver.substeps
    elif use_zoh and (exact_events or not plant.elements):
        nsub = 1  # not used: the exact path never sub-steps
    else:
        nsub = max(2, int(math.ceil(h * _fastest_rate(plant) / OMEGA_H)))
    a = np.ascontiguousarray(plant.a)
    b = np.ascontiguousarray(plant.b)
    kind, pos, vel, inj, par, radix = elements.kind, elements.pos, elements.vel, elements.inj, elements.par, elements.radix
    levels = EVENT_LEVELS if exact_events else 0
    n, n_w = plant.order, b.shape[1]
    if use_zoh:
        tables, guards = mode_tables(plant, h, levels, elements)
    else:  # RK4 every sample: the kernel reads no tables
        tables, guards = zoh_tables_none(plant), guard_rows_none()
    ip, fp, rows = _controller_params(controller, plant, h, use_zoh, nsub, rec_every, n_total)
    ip[k.I_LEVELS] = levels
    ip[k.I_EXACT_EVENTS] = 1 if exact_events else 0
    mode = np.zeros(len(plant.elements), dtype=np.int64)  # run_loop sets the initial modes at tick 0
    delay = controller.delay if controller else 0
    # [x, w] and zeros up to padded_width (the kernel's layout), the next state, the controller's
    # state and its delay line
    xw, xn, cs, dbuf = k.working_arrays(padded_width(n + n_w), delay)
    xw[:n] = x0
    if controller is not None and controller.speed.from_position is not None:
        # position history consistent with the initial velocity, so the derived speed starts right
        y0 = float(rows[1] @ x0)
        v0 = float(plant.position_to_velocity(rows[1]) @ x0)
        period = fp[k.F_T_SPD]
        cs_y1, cs_y2 = y0 - v0 * period, y0 - 2 * v0 * period
    else:
        cs_y1 = cs_y2 = 0.0
    cs[k.S_Y1], cs[k.S_Y2] = cs_y1, cs_y2
    n_rec = n_total // rec_every + 1
    xw_rec = np.empty((n_rec, n + n_w))  # [x, w] of every recorded tick (0, R, 2R, .. n_total): all rows written
    m_rec = np.zeros((n_rec, len(plant.elements)), dtype=np.int64)
    c_rec = np.empty((n_rec, k.N_INTERNAL))
    stats = np.zeros(2, dtype=np.int64)  # [samples where chattering friction was held at its limit, exact-path samples]
    (rows_i, rows_v, rows_n), (el_i, el_v, el_n) = kernel_rows(rows, elements)
    args = (xw, xn, mode, cs, dbuf, ip, fp, rows_i, rows_v, rows_n, ref, dist, offset, a, b, kind, pos, vel, inj, par,
            el_i, el_v, el_n, radix, tables.phi, tables.gamma, tables.affine, tables.hold, tables.step_t,
            tables.step_c, guards.count, guards.hold, guards.sign,
            guards.thr, guards.c0, guards.idx, guards.val, guards.nnz, xw_rec, m_rec, c_rec, stats)
    events = 0
    tick = 0
    chunk = n_total + 1
    kernel_start = time.perf_counter()
    if progress is not None and n_total > 20000:
        chunk = 20000
    while tick <= n_total:
        stop = min(tick + chunk, n_total + 1)
        count, status, where = k.run_loop(tick, stop, *args)
        events += count
        if status == 1:
            raise AnalysisError(f"{name}: more than 1000 mode events within one sample at t = {where * h:.6g} s (chattering); "
                                "check friction and contact parameters")
        if status == 2:
            raise AnalysisError(f"{name}: the state became infinite or NaN at t = {where * h:.6g} s (unstable loop?)")
        tick = stop
        if progress is not None and chunk <= n_total:
            elapsed = time.perf_counter() - kernel_start
            fraction = min(1.0, tick / (n_total + 1))
            if elapsed / max(fraction, 1e-9) > 2.0:
                progress(fraction)
    integration_seconds = time.perf_counter() - kernel_start
    if use_zoh:
        method_name = "exact zero-order hold (matrix exponential per mode)"
        if exact_events:
            method_name += f", events located on the exact solution to h/2^{levels}"
        elif plant.elements:
            method_name += f", RK4 ({nsub} sub-steps) with event bisection at mode changes"
    else:
        method_name = f"RK4, {nsub} sub-steps per sample, event location by bisection"
    def time_grid():  # the recorded ticks; computed with the signals, after the clock
        return np.arange(0, n_total + 1, rec_every) * h

    notes = []
    if stats[0]:
        notes.append(f"in {int(stats[0])} sample(s) a friction contact chattered at its breakaway force (stiff parts "
                     "vibrating while the force hovers at the limit); it was held stuck at the limit for the rest of "
                     "those samples")
    result = _assemble(plant, controller, name, time_grid, xw_rec[:, :n], xw_rec[:, n:], m_rec, ref[::rec_every, :2], c_rec, duration, notes=notes,
                       steps=n_total, events=events, method=method_name, sample_time=h,
                       substeps=nsub if (not use_zoh or (plant.elements and not exact_events)) else None, start=start,
                       jit_seconds=jit_seconds, integration_seconds=integration_seconds)
    return result


def _assemble(plant: Plant, controller, name, t, x_rec, w_rec, m_rec, r_rec, c_rec, duration, *, steps, events, method,
              sample_time, substeps, start, notes=(), jit_seconds=0.0, integration_seconds=0.0):
    """Named signals from the records: states, inputs, modes, reference (value, rate) ``r_rec``
    and the controller internals ``c_rec`` (columns :data:`._kernel.INTERNAL_NAMES`), at the
    instants ``t`` (an array, or a function giving it: the time axis is part of naming)."""
    integrated = time.perf_counter()
    t = t() if callable(t) else t
    f_rec, phi_rec = derivatives(plant, x_rec, w_rec, m_rec)
    signals: dict[str, Signal] = {}

    def add(key: str, unit: str, values, description: str = "") -> None:
        signals[key] = Signal(key, unit, np.asarray(values, dtype=float), description)

    system = plant.system
    topology = system.topology
    n = plant.n_dof
    q, v, acc = x_rec[:, :n], x_rec[:, n: 2 * n], f_rec[:, n: 2 * n]
    for body in topology.body_names:
        dof, factor = topology.dof_of_body[body], topology.factor_of_body[body]
        unit = "m" if topology.body_kinds[body] == "linear" else "rad"
        add(f"x:{body}", unit, factor * q[:, dof], f"position of {body}")
        add(f"v:{body}", f"{unit}/s", factor * v[:, dof], f"velocity of {body}")
        add(f"a:{body}", f"{unit}/s^2", factor * acc[:, dof], f"acceleration of {body}")
    linear = system.linear
    if linear.output_names:  # all outputs in three products, not three per output
        outputs = q @ linear.output_position.T + v @ linear.output_velocity.T + acc @ linear.output_acceleration.T
        for i, output in enumerate(linear.output_names):
            add(output, linear.output_units[i], outputs[:, i], "model output")
    actuator = plant.actuator
    force_unit = None
    if actuator is not None:
        idx = linear.input_names.index(plant.actuator_input)
        force_unit = linear.input_units[idx]
        add(plant.actuator_input, force_unit, x_rec @ plant.force_row + plant.force_command * w_rec[:, 0], "actuator force/torque on the model input")
        if actuator.kind in ("dc_motor", "bldc"):
            add("motor_current", "A", x_rec @ plant.current_row, "motor (torque-producing) current")
            add("motor_voltage", "V", w_rec[:, 0], "voltage applied to the motor")
        else:
            add(actuator.command_name, actuator.command_unit, w_rec[:, 0], "command applied to the actuator")
        add("actuator_speed", "rad/s" if force_unit == "N*m" else "m/s", x_rec @ plant.speed_row, "velocity conjugate to the actuator input")
    for col, disturbance in enumerate(plant.disturbance_names, start=1):
        add(disturbance, linear.input_units[linear.input_names.index(disturbance)], w_rec[:, col], "disturbance input")
    for j, element in enumerate(plant.elements):
        add(f"{element.name}:force", "N or N*m", phi_rec[:, j], f"{KIND_NAMES[element.kind]} force")
        if element.kind in MODE_NAMES:
            add(f"{element.name}:mode", "code", m_rec[:, j], "mode code: " + ", ".join(f"{c}={n_}" for c, n_ in enumerate(MODE_NAMES[element.kind])))
    if controller is not None:
        def output_unit(name: str) -> str:
            return linear.output_units[linear.output_names.index(name)]

        speed_unit = output_unit(controller.speed.output)
        if controller.speed.from_position is not None:
            speed_unit += "/s"
        if controller.position is not None:
            position_unit = output_unit(controller.position.output)
            add("position_reference", position_unit, r_rec[:, 0], "position set-point")
            add("position_reference_rate", f"{position_unit}/s", r_rec[:, 1], "set-point velocity")
            add("position_measured", position_unit, c_rec[:, 0], "position feedback (quantized)")
            add("position_error", position_unit, r_rec[:, 0] - c_rec[:, 0], "set-point minus feedback")
        else:
            add("speed_reference", speed_unit, r_rec[:, 0], "speed set-point")
        add("speed_setpoint", speed_unit, c_rec[:, 1] if controller.position is not None else r_rec[:, 0], "speed loop set-point")
        add("speed_measured", speed_unit, c_rec[:, 2], "speed feedback")
        if controller.speed.structure != "P":
            add("speed_integrator", actuator.command_unit if controller.current is None else "A", c_rec[:, 3], "speed loop integral term")
        add("command_unsaturated", actuator.command_unit, c_rec[:, 4], "controller output before saturation")
        if controller.current is not None:
            add("current_setpoint", "A", c_rec[:, 5], "current loop set-point")
    else:
        add("reference", "", r_rec[:, 0], "open-loop command signal")
    wall = integrated - start
    return SimulationResult(name=name, time=np.asarray(t, float), signals=signals, simulated_time_s=float(duration),
                            wall_time_s=wall, steps=int(steps), events=int(events), method=method,
                            sample_time=sample_time, substeps=substeps, notes=tuple(notes), jit_time_s=jit_seconds,
                            postprocessing_time_s=time.perf_counter() - integrated, integration_time_s=integration_seconds)


# ------------------------------------------------------------------ continuous / open loop
def _simulate_variable(plant, controller, duration, reference, disturbances, x0, solver, output_step, name):
    """SciPy variable-step integration, restarted at each mode event (continuous controller or none)."""
    from scipy.integrate import solve_ivp

    from . import _kernel as k

    jit_seconds = k.ensure_loaded("variable")
    start = time.perf_counter()
    n = plant.order
    elements = element_arrays(plant)
    kind, pos, vel, inj, par = elements.kind, elements.pos, elements.vel, elements.inj, elements.par
    a = np.ascontiguousarray(plant.a)
    b = np.ascontiguousarray(plant.b)
    actuator = plant.actuator
    if controller is not None:
        if controller.position is not None and controller.position.resolution:
            raise AnalysisError("encoder quantization needs a sampled controller (control.sample_time)")
        if controller.speed.from_position is not None:
            raise AnalysisError("speed from position differences needs a sampled controller (control.sample_time)")
    n_ctrl = 2 if controller is not None else 0
    step = output_step or duration / 2000
    grid = np.linspace(0.0, duration, int(round(duration / step)) + 1)
    cmd_max = actuator.max_command if actuator is not None and actuator.max_command is not None else np.inf

    def inputs(t: float):
        tt = np.array([t])
        r = [c[0] for c in reference.sample(tt)]
        d = np.zeros(len(plant.disturbance_names))
        off = 0.0
        for target, signal in disturbances:
            value = signal.sample(tt)[0][0]
            if target == "command":
                off += value
            elif target in plant.disturbance_names:
                d[plant.disturbance_names.index(target)] += value
            else:
                raise ModelError(f"disturbance input {target!r} is not a free model input")
        return r, d, off

    def limits(x):
        if actuator is not None and actuator.kind == "synchronous" and actuator.voltage_limit is not None:
            from ..models.controller import speed_dependent_limits

            return speed_dependent_limits(actuator, float(plant.speed_row @ x))
        return -cmd_max, cmd_max

    def law(t: float, z: np.ndarray):
        """(command, d(integrators)/dt, internals) of the continuous controller at state z."""
        x = z[:n]
        r, d, off = inputs(t)
        lo, hi = limits(x)
        internals = np.zeros(2 + k.N_INTERNAL)  # reference, its rate, then the kernel's internals
        internals[0], internals[1] = r[0], r[1]
        dz = np.zeros(n_ctrl)
        if controller is None:
            u = r[0] + off
            internals[6] = u
            cmd = min(max(u, lo), hi)
            return cmd, d, dz, internals
        p, v, c = controller.position, controller.speed, controller.current
        vm = float(v.row @ x)
        if p is not None:
            y = float(p.row @ x)
            vset = p.gain * (r[0] - y) + p.velocity_feedforward * r[1]
            if p.max_velocity is not None:
                vset = min(max(vset, -p.max_velocity), p.max_velocity)
            internals[2] = y
        else:
            vset = r[0]
        e = vset - vm
        integ = z[n]
        u = v.kp * e + integ if v.structure == "PI" else (integ - v.kp * vm if v.structure == "IP" else v.kp * e)
        if p is not None:
            u += p.acceleration_feedforward * r[2]
        internals[3], internals[4], internals[5] = vset, vm, integ
        if c is not None:
            i_max = c.max_current if c.max_current is not None else np.inf
            iset = min(max(u, -i_max), i_max)
            if v.ti and not (v.anti_windup and ((u > i_max and e > 0) or (u < -i_max and e < 0))):
                dz[0] = v.kp / v.ti * e
            ei = iset - float(c.row @ x)
            uv = c.kp * ei + z[n + 1] + off
            if not ((uv > hi and ei > 0) or (uv < lo and ei < 0)):
                dz[1] = c.kp / c.ti * ei
            internals[7] = iset
            u_out = uv
        else:
            u_out = u + off
            if v.ti and not (v.anti_windup and ((u_out > hi and e > 0) or (u_out < lo and e < 0))):
                dz[0] = v.kp / v.ti * e
        internals[6] = u_out
        cmd = min(max(u_out, lo), hi)
        return cmd, d, dz, internals

    f = np.empty(n)
    phireq = np.empty(max(len(plant.elements), 1))
    z0 = np.concatenate((x0, np.zeros(n_ctrl)))
    command0, d0, _, _ = law(0.0, z0)
    mode = initial_modes(plant, x0, np.concatenate(([command0], d0)))  # with the inputs at t = 0

    def rhs(t, z):
        cmd, d, dz, _ = law(t, z)
        w = np.concatenate(([cmd], d))
        out = np.empty(n + n_ctrl)
        k.rhs(np.ascontiguousarray(z[:n]), w, mode, a, b, kind, pos, vel, inj, par, f, phireq)
        out[:n] = f
        out[n:] = dz
        return out

    def make_guard(j: int):
        element = plant.elements[j]

        def guard(t, z):
            x = z[:n]
            code = mode[j]
            s = float(element.pos @ x)
            r = float(element.vel @ x)
            p = par[j]
            if element.kind == COULOMB:
                if code == 1:
                    return r
                if code == 2:
                    return -r
                cmd, d, _, _ = law(t, z)
                k.rhs(np.ascontiguousarray(x), np.concatenate(([cmd], d)), mode, a, b, kind, pos, vel, inj, par, f, phireq)
                return p[1] - abs(phireq[j])
            if element.kind == 1:  # backlash
                return (p[2] - abs(s)) if code == 0 else (s - p[2] if code == 1 else -s - p[2])
            if element.kind == 2:  # end stop
                return min(p[3] - s, s - p[2]) if code == 0 else (s - p[3] if code == 1 else p[2] - s)
            return 1.0

        guard.terminal = True
        guard.direction = -1
        return guard

    guard_elements = [j for j, e in enumerate(plant.elements) if e.kind in PIECEWISE_LINEAR]
    guards = [make_guard(j) for j in guard_elements]
    z = np.concatenate((x0, np.zeros(n_ctrl)))
    t = 0.0
    times, states, modes_out = [], [], []
    events = 0
    steps = 0
    stalls = 0
    solver_start = time.perf_counter()
    while t < duration:
        remaining = grid[grid > t] if times else grid[grid >= t]
        sol = solve_ivp(rhs, (t, duration), z, method=solver.variable_method, t_eval=remaining, events=guards or None,
                        rtol=solver.rtol, atol=solver.atol, max_step=step)
        if not sol.success:
            raise AnalysisError(f"{name}: {solver.variable_method} failed at t = {sol.t[-1] if sol.t.size else t:.6g} s: {sol.message}")
        steps += int(sol.nfev)
        if sol.t.size:
            times.append(sol.t)
            states.append(sol.y.T)
            modes_out.append(np.repeat(mode[None, :], sol.t.size, axis=0))
        if sol.status == 1:  # an event: switch modes there and restart
            hit = [ev for ev in sol.t_events if ev.size]
            t_event = min(ev[0] for ev in hit)
            z_event = None
            for ev_t, ev_y in zip(sol.t_events, sol.y_events):
                if ev_t.size and ev_t[0] == t_event:
                    z_event = ev_y[0].copy()
            if t_event - t < 1e-12 * max(duration, 1.0):
                stalls += 1
                if stalls > 100:
                    raise AnalysisError(f"{name}: mode events repeat without time advancing at t = {t:.6g} s (chattering)")
            else:
                stalls = 0
            x_event = np.ascontiguousarray(z_event[:n])
            cmd, d, _, _ = law(t_event, z_event)
            crossed = np.zeros(max(len(mode), 1), dtype=np.int64)
            for g, ev_t in zip(guard_elements, sol.t_events):
                if ev_t.size and ev_t[0] == t_event:
                    crossed[g] = 1
            k.switch_modes(x_event, np.concatenate(([cmd], d)), mode, crossed, a, b, kind, pos, vel, inj, par, f, phireq)
            z_event[:n] = x_event
            z, t = z_event, t_event
            events += 1
        else:
            t = duration
    t_all = np.concatenate(times)
    z_all = np.vstack(states)
    m_all = np.vstack(modes_out).astype(np.int64)
    keep = np.concatenate(([True], np.diff(t_all) > 0))
    t_all, z_all, m_all = t_all[keep], z_all[keep], m_all[keep]
    x_rec = np.ascontiguousarray(z_all[:, :n])
    w_rec = np.zeros((len(t_all), b.shape[1]))
    c_rec = np.zeros((len(t_all), 2 + k.N_INTERNAL))
    integration_seconds = time.perf_counter() - solver_start
    for i, (ti, zi) in enumerate(zip(t_all, z_all)):
        cmd, d, _, internals = law(ti, zi)
        w_rec[i, 0] = cmd
        w_rec[i, 1:] = d
        c_rec[i] = internals
    method = f"variable-step {solver.variable_method} (rtol {solver.rtol:g}, atol {solver.atol:g}), restarted at mode events"
    return _assemble(plant, controller, name, t_all, x_rec, w_rec, m_all, c_rec[:, :2], c_rec[:, 2:], duration, steps=steps,
                     events=events, method=method, sample_time=None, substeps=None, start=start, jit_seconds=jit_seconds,
                     integration_seconds=integration_seconds)


@dataclass(frozen=True, eq=False)
class SimulationSet:
    """The runs of a case's ``simulate`` analysis, by name."""

    runs: dict[str, SimulationResult]

    def to_dict(self) -> dict:
        return {name: run.to_dict() for name, run in self.runs.items()}

    def tables(self) -> dict:
        return {f"simulate_{name}": run.to_pandas() for name, run in self.runs.items()}
