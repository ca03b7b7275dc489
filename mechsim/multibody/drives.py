r"""The Stewart platform driven by six drive trains: a motor on a rigid ball screw in every leg,
each under its own cascade controller, tracking leg strokes from inverse kinematics.

Each leg's drive is a lumped drive train (:class:`~mechsim.models.plant.Plant`: the motor's
rotor with the inertia of rotor, clutch and screw, the screw's Coulomb loss torque, viscous
friction on the stroke, and the actuator's state -- the motor current of a DC or BLDC motor,
from :mod:`mechsim.models.motor`) whose nut is the leg's stroke, ``s = pitch/(2 pi) * theta``; the
leg pushes back on the nut with the force the screw exerts on the leg. Its cascade is the case's
``control`` section built against that plant (:func:`mechsim.control.cascade.build_controller`)
and ticks through :func:`~mechsim.control.cascade.cascade_tick` at its own periods, six times per
tick, one state record per leg.

Coupling (per HHT step ``h``, a divisor of the controller's base period; the motor voltage is
held over each controller sample):

1. each drive is integrated over ``[t_n, t_n + h]`` with the voltage held and the leg force
   extrapolated to the middle of the step, ``F* = F_n + (F_n - F_(n-1))/2``, by the sampled
   solver's RK4 with located stick/slip events of the loss torque
   (:func:`mechsim.solvers._loop.advance_rk4`);
2. the six strokes over the step -- the quintic with the drive's stroke, stroke rate and stroke
   acceleration at both ends, so the prescribed motion is twice continuously differentiable --
   drive the legs' prismatic joints of the multibody model (driving constraints);
3. HHT advances the DAE one step; at its end the index-1 equations at ``(q, v)_(n+1)`` with the
   drives' stroke accelerations give the accelerations and multipliers: the driving
   constraints' multipliers are the screw forces ``F_(n+1)`` (``leg<i>:drive``, the force on each
   upper leg body along the leg), and every reported reaction balances the bodies' inertia at the
   drives' accelerations exactly. (HHT's own multipliers follow the prescribed *positions* only;
   the drives' accelerations kink at every step -- the motor current ramps under a held voltage
   -- and HHT's accelerations ring at the step frequency: measured on ``stewart_bldc.yaml``,
   0.1 N rms on 5 N leg forces, where the index-1 forces minus the prescribed-motion forces are
   the leg-space inertia times the tracking error's acceleration to 0.7 %.)

The screw force enters the heavy side and the motion the light side: the motor's reflected
inertia ``J (2 pi / pitch)^2`` (~100 kg on a 5 mm screw) dwarfs the platform's mass seen by one
leg (~1 kg), and with that ratio ``epsilon`` a partitioned step is stable (the lag of the force
is amplified by ~``epsilon`` per step); the other way round -- the screw force as an external
input of the multibody model with the reflected inertia computed from last step's acceleration
-- amplifies it by ``1/epsilon`` and diverges at once. The extrapolated force makes the
coupling error second order in ``h``; ``tests/multibody/test_drives.py`` measures it (energy
balance of motors and mechanics, screw forces against the prescribed-motion model).
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import dataclass

import numpy as np

from ..errors import AnalysisError, ModelError
from .protocol import MultibodyDAE, _advance, _record_every, _refuse
from ..models.system import ModeFree
from .system import State


class StrokePieces:
    """A leg stroke prescribed one step at a time: on ``[t0, t1]`` the quintic with given
    (value, rate, acceleration) at both ends; before the first piece, held at 0.

    The HHT integrator samples a driver's motion over the span of each ``advance`` call, so a
    piece set before the call is the motion it integrates."""

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        self.t0 = 0.0
        self.coefficients = np.zeros(6)

    def set(self, t0: float, t1: float, start, end) -> None:
        """Quintic Hermite from ``start = (s, v, a)`` at t0 to ``end`` at t1."""
        h = t1 - t0
        s0, v0, a0 = start
        s1, v1, a1 = end
        c0, c1, c2 = s0, v0, a0 / 2
        # the remaining three from the end conditions, in tau = t - t0
        d0 = s1 - (c0 + c1 * h + c2 * h * h)
        d1 = v1 - (c1 + 2 * c2 * h)
        d2 = a1 - 2 * c2
        c3 = (10 * d0 - 4 * d1 * h + d2 * h * h / 2) / h**3
        c4 = (-15 * d0 + 7 * d1 * h - d2 * h * h) / h**4
        c5 = (6 * d0 - 3 * d1 * h + d2 * h * h / 2) / h**5
        self.t0 = t0
        self.coefficients = np.array([c0, c1, c2, c3, c4, c5])

    def at(self, t: float) -> tuple[float, float, float]:
        """(value, rate, acceleration) at one instant."""
        tau = t - self.t0
        c0, c1, c2, c3, c4, c5 = self.coefficients.tolist()
        return (c0 + tau * (c1 + tau * (c2 + tau * (c3 + tau * (c4 + tau * c5)))),
                c1 + tau * (2 * c2 + tau * (3 * c3 + tau * (4 * c4 + tau * 5 * c5))),
                2 * c2 + tau * (6 * c3 + tau * (12 * c4 + tau * 20 * c5)))

    def sample(self, t):
        tau = np.atleast_1d(np.asarray(t, dtype=float)) - self.t0
        c = self.coefficients
        value = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))))
        rate = c[1] + tau * (2 * c[2] + tau * (3 * c[3] + tau * (4 * c[4] + tau * 5 * c[5])))
        acceleration = 2 * c[2] + tau * (6 * c[3] + tau * (12 * c[4] + tau * 20 * c[5]))
        return value, rate, acceleration


@dataclass(frozen=True, eq=False)
class DrivenStewart(ModeFree):
    """The System of a Stewart platform with a drive train in every leg (see the module docstring).

    Parameters
    ----------
    platform : StewartPlatform
        Rigid legs (no leg springs, no external inputs).
    plant : Plant
        One leg's drive train and motor; inputs ``[command, leg_force]``, outputs include
        ``stroke`` and ``stroke_rate``.
    controller : CascadeController
        One leg's cascade (built against ``plant``).
    strokes : tuple of 6 motions, or None
        The stroke set-points (``.sample(t) -> (value, rate, acceleration)``) from inverse
        kinematics; None holds the initial lengths.
    """

    platform: object
    plant: object
    controller: object
    strokes: tuple | None = None

    rigid_body_modes = None

    # ------------------------------------------------------------------ structure
    @functools.cached_property
    def pieces(self) -> tuple[StrokePieces, ...]:
        return tuple(StrokePieces() for _ in range(6))

    @functools.cached_property
    def mechanics(self) -> MultibodyDAE:
        """The multibody model whose legs follow the drives' strokes (driving constraints)."""
        return MultibodyDAE(self.platform.system(self.pieces), platform=self.platform)

    @property
    def name(self) -> str:
        return self.platform.name

    @property
    def model(self):
        """The assembled multibody model (legs on driving constraints)."""
        return self.mechanics.model

    @functools.cached_property
    def _leg_rows(self) -> tuple[np.ndarray, np.ndarray]:
        """(stroke row, stroke-rate row) of the plant state."""
        return self.plant.output_row("stroke"), self.plant.output_row("stroke_rate")

    @functools.cached_property
    def states(self):
        from ..models.system import SignalInfo

        out = list(self.mechanics.states)
        for i in range(1, 7):
            out += [SignalInfo(f"leg{i}:{s.name}", s.unit, f"drive of leg {i}: {s.description}") for s in self.plant.states]
        return tuple(out)

    inputs = ()

    @property
    def outputs(self):
        return ()

    @property
    def sample_time(self) -> float | None:
        return self.controller.base_period

    def rhs(self, t, x, u, modes=()):
        raise AnalysisError(f"{self.name}: the driven platform is integrated by its own coupling of drives and "
                            "multibody DAE (integrate); it has no explicit right-hand side")

    def output(self, t, x, u, modes=()):
        return np.zeros(0)

    def linearize(self, x0=None, u0=None):
        raise AnalysisError(f"{self.name}: a platform on drive trains has no stiffness of its own (the drives hold it "
                            "through their controllers); give legs.stiffness and no actuators for modal analysis "
                            "and reduction")

    @property
    def linear(self):
        """No linear model (what reduction reads): :meth:`linearize`'s error."""
        return self.linearize()

    # ------------------------------------------------------------------ signals
    @functools.cached_property
    def _units(self) -> dict[str, str]:
        return {s.name: s.unit for s in self.plant.outputs}

    def _drive_signals(self, leg: int, t, x, w, modes, internals, reference) -> list:
        prefix = f"leg{leg}:"
        out = [(prefix + n, u, v, f"drive of leg {leg}: {d}") for n, u, v, d in self.plant.signals(t, x, w, modes)]
        command_unit = self.plant.inputs[0].unit
        out += [(prefix + n, u, v, f"drive of leg {leg}: {d}")
                for n, u, v, d in self.controller.signals(internals, reference, self._units, command_unit)]
        # position_error is against the position loop's held feedback (a sawtooth at its sample rate); the
        # tracking error is against the stroke itself, at each record
        out.append((prefix + "tracking_error", self._units["stroke"], reference[:, 0] - x @ self._leg_rows[0],
                    f"drive of leg {leg}: stroke set-point minus stroke"))
        return out

    @functools.cached_property
    def _sizes(self) -> tuple[int, int, int, int]:
        from ..control.cascade import INTERNALS

        return len(self.plant.states), self.plant.b.shape[1], len(self.plant.elements), len(INTERNALS)

    @functools.cached_property
    def catalog(self) -> tuple[tuple[str, str, str], ...]:
        n_x, n_w, n_m, n_i = self._sizes
        names = list(self.mechanics.catalog)
        for leg in range(1, 7):
            for n, u, _, d in self._drive_signals(leg, np.zeros(1), np.zeros((1, n_x)), np.zeros((1, n_w)),
                                                  np.zeros((1, n_m), dtype=np.int64), np.zeros((1, n_i)), np.zeros((1, 3))):
                names.append((n, u, d))
        return tuple(names)

    def signals(self, t, x, w, modes) -> list:
        """Records: the multibody signals, then per leg the drive's states, internals and reference."""
        n_x, n_w, n_m, n_i = self._sizes
        n_mech = len(self.mechanics.catalog)
        out = self.mechanics.signals(t, x[:, :n_mech], None, None)
        drives = x[:, n_mech:]
        for i in range(6):
            xs = drives[:, i * n_x: (i + 1) * n_x]
            internals = drives[:, 6 * n_x + i * n_i: 6 * n_x + (i + 1) * n_i]
            reference = drives[:, 6 * (n_x + n_i) + 3 * i: 6 * (n_x + n_i) + 3 * (i + 1)]
            out += self._drive_signals(i + 1, t, xs, w[:, i * n_w: (i + 1) * n_w], modes[:, i * n_m: (i + 1) * n_m],
                                       internals, reference)
        return out

    # ------------------------------------------------------------------ the coupled run
    def integrate(self, controller, *, duration: float, reference=None, disturbances=(), x0=None, solver=None,
                  output_step: float | None = None, name: str = "run", progress=None):
        """Drives and multibody DAE together (see the module docstring); returns Records."""
        from ..control.cascade import INTERNALS, cascade_tick, record_internals
        from ..control.limits import command_limits, limits_record
        from ..solvers import _loop
        from ..solvers.records import Records
        from ..solvers.sampled import MAX_AUTO_SUBSTEPS, OMEGA_H, fastest_rate
        from .hht import HHT

        _refuse(controller, reference, x0, self.name)
        if disturbances:
            raise AnalysisError(f"{self.name}: the driven platform takes no disturbance inputs")
        method = getattr(solver, "method", "auto")
        if method not in ("auto", "hht"):
            raise AnalysisError(f"{self.name}: the drives are coupled to HHT steps; solver method {method!r} is not "
                                "available for a platform on drive trains (use hht)")
        base = self.controller.base_period
        if base is None:
            raise ModelError("the leg drives need a sampled controller (control.sample_time)")
        step = getattr(solver, "step", None) or base
        per_tick = int(round(base / step))
        if per_tick < 1 or abs(base / step - per_tick) > 1e-6 * per_tick:
            raise AnalysisError(f"the HHT step {step:g} s must divide the controller's base period {base:g} s")
        n_steps = int(round(duration / step))
        if n_steps < 1 or abs(duration / step - n_steps) > 1e-6 * n_steps:
            raise AnalysisError(f"duration {duration:g} s must be a whole number of HHT steps of {step:g} s")
        every = _record_every(output_step, step) if output_step is not None else per_tick
        start_wall = time.perf_counter()

        plant, cascade = self.plant, self.controller
        pa = _loop.PlantArrays(np.ascontiguousarray(plant.a, dtype=float), np.ascontiguousarray(plant.b, dtype=float))
        el = plant.element_tables
        n_x, n_w, n_m, n_i = self._sizes
        count = n_m
        rate = fastest_rate(plant)
        substeps = max(2, int(math.ceil(step * rate / OMEGA_H)))
        if 6 * substeps * n_steps > MAX_AUTO_SUBSTEPS:  # found by the fuzzing: a 2.5e-13 H winding ran for hours in silence
            raise AnalysisError(
                f"{name}: a leg drive's fastest mode ({rate:.4g} rad/s, {rate / (2 * math.pi):.4g} Hz) needs {substeps} RK4 "
                f"sub-steps per {step:g} s HHT step, {6 * substeps * n_steps:.3g} in all for the six drives: the drive is stiff "
                "for an explicit method at this step (hours of computing); check the drive's values and units (its inductance, "
                "resistance, inertias and ratios)")
        stroke_row, rate_row = self._leg_rows
        n_dof = plant.n_dof
        params = cascade.parameters()
        p = params[0]
        lim = limits_record(plant.actuator)[0]
        rows = np.ascontiguousarray(cascade.rows, dtype=float)
        speed_row = np.ascontiguousarray(plant.speed_row, dtype=float)
        n_ticks = n_steps // per_tick + 1
        tick_times = np.arange(n_ticks + 1) * base
        refs = np.zeros((6, tick_times.size, 3))
        if self.strokes is not None:
            for i, motion in enumerate(self.strokes):
                refs[i] = np.column_stack(motion.sample(tick_times))

        model = self.mechanics.model
        if model.nsig != 6 or any(model._signals[i].source is not self.pieces[i] for i in range(6)):
            raise ModelError(f"{self.name}: the platform's only time signals must be the six leg strokes")
        driver_rows = np.array([model.driver_rows[f"leg{i}"][0] for i in range(1, 7)])
        xs = np.zeros((6, n_x))
        ws = np.zeros((6, n_w))
        modes = np.zeros((6, count), dtype=np.int64)
        locked = np.zeros((6, count), dtype=np.int64)
        status = np.zeros((6, _loop.STATUS_SIZE), dtype=np.int64)
        f = np.empty(n_x)
        holding = np.empty(max(count, 1))
        mask = np.zeros(max(count, 1), dtype=np.int64)
        states = [cascade.initial_state(xs[i]) for i in range(6)]
        delays = [np.zeros(cascade.delay) for _ in range(6)]
        commands = np.zeros(6)

        def leg_motion(i: int) -> tuple[float, float, float]:
            _loop.rhs(xs[i], ws[i], modes[i], locked[i], pa, el, f, holding)
            return float(stroke_row @ xs[i]), float(rate_row @ xs[i]), float(stroke_row[:n_dof] @ f[n_dof: 2 * n_dof])

        def tick(j: int) -> None:
            for i in range(6):
                x = xs[i]
                lo, hi = command_limits(lim, float(speed_row @ x))
                commands[i] = cascade_tick(p, states[i][0], delays[i], j, float(rows[0] @ x), float(rows[1] @ x),
                                           float(rows[2] @ x), lo, hi, refs[i, j, 0], refs[i, j, 1], refs[i, j, 2], 0.0,
                                           math.nan, math.nan)

        def settle_inputs(i: int) -> int:
            """A held element that cannot hold the new inputs slips now (as the sampled solver does)."""
            if count and _loop.violations_now(xs[i], ws[i], modes[i], locked[i], pa, el, f, holding, mask):
                _loop.settle(xs[i], ws[i], modes[i], locked[i], mask, pa, el, f, holding)
                return 1
            return 0

        # t = 0: the drives at rest, the controllers' first command, the screw forces consistent
        # with the drives' accelerations (a fixed point: the drives barely feel the platform)
        tick(0)
        init = model.initial
        forces = np.array([init.lam[r] for r in driver_rows])
        for i in range(6):
            ws[i, 0], ws[i, 1] = commands[i], forces[i]
            modes[i] = plant.initial_modes(xs[i], ws[i])
        ends = [leg_motion(i) for i in range(6)]
        for piece in self.pieces:
            piece.reset()
        for _ in range(4):
            for i in range(6):
                ws[i, 1] = forces[i]
                ends[i] = leg_motion(i)
                acc = ends[i][2]  # constant acceleration over the first step until it is integrated
                self.pieces[i].set(0.0, step, (0.0, 0.0, acc), (0.5 * acc * step * step, acc * step, acc))
            a, lam = model.solve_accelerations(init.q, init.v, 0.0)
            forces = np.array([lam[r] for r in driver_rows])
        sim = HHT(model, step=step, alpha=getattr(solver, "alpha", -0.1), state=State(0.0, init.q, init.v, a, lam))
        previous = forces.copy()
        # the consistent accelerations and multipliers at every step (own workspace: HHT keeps its own)
        from . import _kernel as K

        tables = model.tables
        work, index1 = K.workspace(tables), K.solver(tables, 1)
        no_inputs, no_rates = np.zeros(1), np.zeros(model.m)
        hist_q, hist_v = np.empty((n_steps + 1, model.n)), np.empty((n_steps + 1, model.n))
        hist_a, hist_l = np.empty((n_steps + 1, model.n)), np.empty((n_steps + 1, model.m))
        hist_s = np.empty((n_steps + 1,) + model.sample_signals([0.0]).shape[1:])
        hist_q[0], hist_v[0], hist_a[0], hist_l[0] = init.q, init.v, a, lam
        hist_s[0] = model.sample_signals([0.0])[0]

        n_rec = n_steps // every + 1
        rec_x = np.zeros((n_rec, 6 * (n_x + n_i + 3)))
        rec_w = np.zeros((n_rec, 6 * n_w))
        rec_m = np.zeros((n_rec, 6 * count), dtype=np.int64)
        events = 0

        def record(k: int, j: int) -> None:
            row = k // every
            for i in range(6):
                rec_x[row, i * n_x: (i + 1) * n_x] = xs[i]
                record_internals(states[i][0], rec_x[row, 6 * n_x + i * n_i: 6 * n_x + (i + 1) * n_i])
                rec_x[row, 6 * (n_x + n_i) + 3 * i: 6 * (n_x + n_i) + 3 * (i + 1)] = refs[i, j]
                rec_w[row, i * n_w: (i + 1) * n_w] = ws[i]
                rec_m[row, i * count: (i + 1) * count] = modes[i]

        started = time.perf_counter()
        for k in range(n_steps):
            t = k * step
            j = k // per_tick
            if k % per_tick == 0 and k:
                tick(j)
            extrapolated = forces + 0.5 * (forces - previous)
            for i in range(6):
                ws[i, 0], ws[i, 1] = commands[i], extrapolated[i]
                events += settle_inputs(i)
            if k % every == 0:
                record(k, j)
            for i in range(6):
                begin = ends[i]
                status[i, _loop.W_EVENTS] = 0
                if _loop.advance_rk4(xs[i], ws[i], modes[i], locked[i], step, substeps, pa, el, status[i]) != _loop.DONE:
                    raise AnalysisError(f"{name}: the loss torque of leg {i + 1} chatters at t = {t:.6g} s")
                events += int(status[i, _loop.W_EVENTS])
                ends[i] = leg_motion(i)
                self.pieces[i].set(t, t + step, begin, ends[i])
            state = sim.advance(t + step)
            sig = np.array([piece.at(t + step) for piece in self.pieces])  # the model's signals: the six strokes
            if not K.accelerations(tables, work, index1, state.q, state.v, sig, no_inputs, no_rates, 0.0, 0.0,
                                   hist_a[k + 1], hist_l[k + 1]):
                raise AnalysisError(f"{name}: the platform's equations are singular at t = {t + step:.6g} s")
            hist_q[k + 1], hist_v[k + 1], hist_s[k + 1] = state.q, state.v, sig
            previous, forces = forces, hist_l[k + 1][driver_rows]
            if progress is not None and k % 2000 == 0 and k:
                elapsed = time.perf_counter() - started
                if elapsed / (k / n_steps) > 2.0:
                    progress(k / n_steps)
        if n_steps % every == 0:
            for i in range(6):
                ws[i, 1] = forces[i]
            record(n_steps, min(n_steps // per_tick, n_ticks - 1))
        integration = time.perf_counter() - start_wall
        stats = sim.stats
        keep = np.arange(0, n_steps + 1, every)
        times = keep * step
        from .results import build_result

        result = build_result(model, name, "", times, hist_q[keep], hist_v[keep], hist_a[keep], hist_l[keep],
                              np.zeros((keep.size, model.tables.jc.shape[0])), hist_s[keep], np.zeros((keep.size, 0)), stats)
        mech = self.mechanics._records(self.mechanics._decorate(result), np.arange(keep.size))
        notes = [f"largest constraint residual of an accepted HHT step {stats['max_constraint_residual']:.2g}",
                 f"drives coupled at every HHT step ({step:g} s): each drive's RK4 ({substeps} sub-steps) with the screw "
                 "force extrapolated to mid-step, the strokes prescribed to the legs as quintics"]
        notes += self._drive_notes(rec_x[: keep.size], n_x, n_i)
        described = (f"HHT-alpha (alpha {sim.alpha:g}, h {step:g} s) on the platform, coupled to six drive trains "
                     f"(RK4, stick/slip events located) under sampled cascades ({base:g} s)")
        return Records(time=result.time, x=np.hstack([mech, rec_x[: keep.size]]), w=rec_w[: keep.size],
                       modes=rec_m[: keep.size], internals=np.zeros((keep.size, 0)), reference=np.zeros((keep.size, 3)),
                       steps=n_steps, events=events, method=described, integration_seconds=integration, notes=tuple(notes))

    def _drive_notes(self, drives: np.ndarray, n_x: int, n_i: int) -> list[str]:
        """The run's largest motor current against the drive's limit and its largest tracking error."""
        currents = np.column_stack([drives[:, i * n_x: (i + 1) * n_x] @ self.plant.current_row for i in range(6)])
        stroke_row = self._leg_rows[0]
        measured = np.column_stack([drives[:, i * n_x: (i + 1) * n_x] @ stroke_row for i in range(6)])
        reference = np.column_stack([drives[:, 6 * (n_x + n_i) + 3 * i] for i in range(6)])
        notes = []
        if np.any(self.plant.current_row):
            leg = int(np.argmax(np.max(np.abs(currents), axis=0)))
            peak = float(np.max(np.abs(currents[:, leg])))
            limit = self.plant.actuator.max_current
            text = f"largest motor current {peak:.4g} A (leg {leg + 1})"
            if limit is not None:
                text += f", drive limit {limit:g} A" + (": EXCEEDED" if peak > limit * (1 + 1e-9) else "")
            notes.append(text)
        error = np.abs(reference - measured)
        leg = int(np.argmax(np.max(error, axis=0)))
        notes.append(f"largest tracking error (stroke set-point minus stroke) {float(np.max(error[:, leg])):.3g} m (leg {leg + 1})")
        return notes


__all__ = ["DrivenStewart", "StrokePieces"]
