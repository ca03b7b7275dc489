r"""The continuous plant of a simulation: drive train + actuator, linear part plus element forces.

    x' = A x + B w + sum_j inj_j * phi_j(x, mode_j),     w = [c, d_1 .. d_m]

``x = [q, q', x_actuator]``, ``c`` the actuator command (held by the zero-order hold), ``d`` the
other model inputs (disturbance forces). Each element ``j`` (:mod:`mechsim.models.elements`) reads
``s = pos_j @ x`` and ``r = vel_j @ x`` and returns a generalised force ``phi_j`` that enters
through ``inj_j``.

Within one mode vector every piecewise-linear element is affine in the state, so the plant is
affine, ``x' = A_m x + B_m w + e_m`` (:meth:`Plant.affine`), and a zero-order-hold step is exact.
A held element (a stuck friction contact) keeps its rate at zero: the dynamics are projected,
``x' = P f`` with ``P = I - G (R G)^-1 R`` (G the held injections, R their rate rows), and its
force is whatever holds it, ``phi_req = -(R G)^-1 R f``, until ``|phi_req|`` exceeds its limit.
A plant with smooth elements (velocity-power damping, the modified BLDC's commutation drop) is
integrated with RK4 or the reference solver.

:class:`Plant` implements the :class:`~mechsim.models.system.System` protocol.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from .drivetrain import LumpedSystem
from .elements import (HOLD_MARGIN, Backlash, CommutationDrop, CoulombFriction, Element, EndStop, PowerDamper,
                       Quantity, element_tables, mode_key)
from .linear import StateSpaceModel
from .motor import ActuatorModel
from .system import SignalInfo

FORCE_UNIT = {"linear": "N", "torsional": "N*m"}


@dataclass(frozen=True, eq=False)
class Plant:
    """Continuous plant with named states; see the module docstring for the equations."""

    a: np.ndarray
    b: np.ndarray  # (n, 1 + n_d): column 0 the actuator command, then the disturbance inputs
    state_names: tuple[str, ...]
    state_units: tuple[str, ...]
    disturbance_names: tuple[str, ...]
    elements: tuple[Element, ...]
    actuator: ActuatorModel | None
    actuator_input: str | None
    force_row: np.ndarray  # actuator force/torque = force_row @ x + force_command * c
    force_command: float
    speed_row: np.ndarray  # velocity conjugate to the actuator's input
    current_row: np.ndarray  # motor current (DC/BLDC), zeros otherwise
    system: LumpedSystem
    n_dof: int

    # ------------------------------------------------------------------ System protocol
    @property
    def order(self) -> int:
        return len(self.state_names)

    @property
    def states(self) -> tuple[SignalInfo, ...]:
        return tuple(SignalInfo(n, u) for n, u in zip(self.state_names, self.state_units))

    @property
    def inputs(self) -> tuple[SignalInfo, ...]:
        linear = self.system.linear
        command = (SignalInfo(self.actuator.command_name, self.actuator.command_unit, "actuator command")
                   if self.actuator is not None else SignalInfo("command", "", "no actuator: unused"))
        return (command,) + tuple(SignalInfo(d, linear.input_units[linear.input_names.index(d)], "disturbance input")
                                  for d in self.disturbance_names)

    @property
    def outputs(self) -> tuple[SignalInfo, ...]:
        linear = self.system.linear
        return tuple(SignalInfo(n, u, "model output") for n, u in zip(linear.output_names, linear.output_units))

    @property
    def rigid_body_modes(self) -> int | None:
        return self.system.rigid_body_modes

    def rhs(self, t: float, x: np.ndarray, u: np.ndarray, modes=()) -> np.ndarray:
        f, _ = self.derivatives(np.asarray(x, float)[None, :], np.asarray(u, float)[None, :], np.asarray(modes)[None, :])
        return f[0]

    def output(self, t: float, x: np.ndarray, u: np.ndarray, modes=()) -> np.ndarray:
        return self.model_outputs(np.asarray(x, float)[None, :], np.asarray(u, float)[None, :], np.asarray(modes)[None, :])[0]

    # ------------------------------------------------------------------ rows
    @functools.cached_property
    def element_tables(self):
        """The elements as arrays (:func:`~mechsim.models.elements.element_tables`), derived once."""
        return element_tables(self.elements, self.order)

    @functools.cached_property
    def mode_table_caches(self) -> dict:
        """The exact hold maps built so far by the sampled solver, per (sample period, levels):
        derived data of this immutable plant, so a second simulation reuses them."""
        return {}

    @property
    def piecewise_linear(self) -> bool:
        """True when every element is piecewise linear (exact zero-order hold possible)."""
        return all(e.piecewise_linear for e in self.elements)

    def output_row(self, name: str) -> np.ndarray:
        """Row of a named model output in plant coordinates (positions and velocities only)."""
        linear = self.system.linear
        try:
            i = linear.output_names.index(name)
        except ValueError:
            raise ModelError(f"unknown model output {name!r}; outputs are: {', '.join(linear.output_names) or 'none'}") from None
        if np.any(linear.output_acceleration[i]):
            raise ModelError(f"output {name!r} is an acceleration; feedback needs a position or a velocity")
        row = np.zeros(self.order)
        n = self.n_dof
        row[:n] = linear.output_position[i]
        row[n: 2 * n] = linear.output_velocity[i]
        return row

    def is_position_row(self, row: np.ndarray) -> bool:
        return bool(np.any(row[: self.n_dof]))

    def position_to_velocity(self, row: np.ndarray) -> np.ndarray:
        """The velocity row that is the time derivative of a position row (mechanics only)."""
        n = self.n_dof
        out = np.zeros(self.order)
        out[n: 2 * n] = row[:n]
        return out

    # ------------------------------------------------------------------ modes
    def mode_key(self, modes) -> int:
        return mode_key(modes, self.elements)

    def linear_modes(self) -> np.ndarray:
        """The mode vector linear analyses take (backlash engaged, friction sliding, stops free)."""
        return np.array([e.linear_mode for e in self.elements], dtype=np.int64)

    def _unconstrained(self, modes) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[int]]:
        """(A_u, B_u, e_u, held): the affine dynamics with every piecewise-linear element's force of
        its mode, held elements contributing nothing yet."""
        a = np.array(self.a, dtype=float)
        b = np.array(self.b, dtype=float)
        e = np.zeros(self.order)
        held = []
        for element, mode in zip(self.elements, modes):
            if not element.piecewise_linear:
                continue
            affine = element.affine(int(mode))
            if affine is None:
                held.append(element)
                continue
            if affine.position or affine.rate:
                a += np.outer(element.inj, affine.position * element.pos + affine.rate * element.vel)
            if affine.constant:
                # only where the force enters: a stop that is not there rests at infinity, and inf * 0 is NaN
                where = element.inj != 0.0
                e[where] += element.inj[where] * affine.constant
        return a, b, e, held

    @staticmethod
    def _holding(held: list[Element], matrix: np.ndarray) -> np.ndarray:
        """``lambda = (R G)^-1 R matrix``: the holding forces' rows for the held elements."""
        g = np.column_stack([h.inj for h in held])
        r = np.vstack([h.vel for h in held])
        try:
            return np.linalg.solve(r @ g, r @ matrix)
        except np.linalg.LinAlgError:
            raise ModelError("two friction contacts lock the same motion; merge them into one") from None

    def affine(self, modes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(A_m, B_m, e_m)`` of a mode vector (smooth elements ignored), with held elements'
        projection applied."""
        a, b, e, held = self._unconstrained(modes)
        if held:
            lam = self._holding(held, np.hstack([a, b, e[:, None]]))
            g = np.column_stack([h.inj for h in held])
            aff = np.hstack([a, b, e[:, None]]) - g @ lam
            n, n_w = self.order, b.shape[1]
            return aff[:, :n], aff[:, n: n + n_w], aff[:, -1]
        return a, b, e

    def jacobian(self, modes) -> np.ndarray | None:
        """d(x')/dx in a mode vector: ``A_m`` of a piecewise-linear plant (None with smooth elements)."""
        return self.affine(modes)[0] if self.piecewise_linear else None

    def holding_rows(self, modes) -> np.ndarray:
        """Rows ``L`` with the holding force of each held element ``phi_req_j = -L[j] @ [x, w, 1]``
        in this mode (zeros for the other elements)."""
        rows = np.zeros((len(self.elements), self.order + self.b.shape[1] + 1))
        a, b, e, held = self._unconstrained(modes)
        if held:
            lam = self._holding(held, np.hstack([a, b, e[:, None]]))
            for position, element in enumerate(held):
                rows[self.elements.index(element)] = lam[position]
        return rows

    def derivatives(self, x: np.ndarray, w: np.ndarray, modes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """State derivatives and element forces at many instants at once (vectorised).

        ``x`` (k, n), ``w`` (k, n_w), ``modes`` (k, n_el). Held elements get their holding force
        and the projected derivative.
        """
        f = x @ self.a.T + w @ self.b.T
        forces = np.zeros((x.shape[0], len(self.elements)))
        held = np.zeros((x.shape[0], len(self.elements)), dtype=bool)
        for j, element in enumerate(self.elements):
            forces[:, j] = element.force(x @ element.pos, x @ element.vel, modes[:, j])
            held[:, j] = _held_of(element, modes[:, j])
            f += forces[:, j, None] * element.inj[None, :]
        count = held.sum(axis=1)
        for j in np.nonzero(held.any(axis=0))[0]:
            # rows where this element is the only one held: lambda = (vel @ f) / (vel @ inj), whole arrays
            single = held[:, j] & (count == 1)
            e = self.elements[j]
            lam = np.where(single, (f @ e.vel) / (e.vel @ e.inj), 0.0)
            f -= lam[:, None] * e.inj[None, :]
            forces[:, j] = np.where(single, -lam, forces[:, j])
        for row in np.nonzero(count > 1)[0]:
            idx = np.nonzero(held[row])[0]
            g = np.column_stack([self.elements[j].inj for j in idx])
            r = np.vstack([self.elements[j].vel for j in idx])
            lam = np.linalg.solve(r @ g, r @ f[row])
            f[row] -= g @ lam
            forces[row, idx] = -lam
        return f, forces

    def guard_excess(self, x: np.ndarray, u: np.ndarray, modes) -> np.ndarray:
        """For each element, how far its most violated guard is crossed (> 0: crossed)."""
        x = np.asarray(x, float)
        out = np.full(len(self.elements), -np.inf)
        holding = None
        for j, (element, mode) in enumerate(zip(self.elements, modes)):
            for guard in element.guards(int(mode)):
                if guard.quantity == Quantity.HOLDING:
                    if holding is None:
                        _, holding = self.derivatives(x[None, :], np.asarray(u, float)[None, :], np.asarray(modes)[None, :])
                    q = holding[0, j]
                else:
                    q = element.pos @ x if guard.quantity == Quantity.POSITION else element.vel @ x
                out[j] = max(out[j], float(guard.excess(q)))
        return out

    def initial_modes(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Modes consistent with a state (a contact at rest is held if it can be)."""
        modes = np.array([e.initial_mode(float(e.pos @ x), float(e.vel @ x)) for e in self.elements], dtype=np.int64)
        modes, _ = self.settle(x, u, modes, np.zeros(len(self.elements), dtype=bool))
        return modes

    def settle(self, x: np.ndarray, u: np.ndarray, modes, crossed, keep_held=()) -> tuple[np.ndarray, np.ndarray]:
        """New modes after the elements marked in ``crossed`` crossed a guard (each enters the
        target of its most crossed guard), then held elements whose holding force exceeds the
        limit slip the way it pushes; an element held anew has its rate set to exactly zero. Works
        whether ``x`` lies just before or just after the crossing. Elements in ``keep_held`` (a
        solver's chattering contacts) are held whatever their holding force."""
        x = np.array(x, dtype=float)
        old = np.asarray(modes, dtype=np.int64)
        new = old.copy()
        holding = None
        for j, element in enumerate(self.elements):
            if j in keep_held:
                new[j] = next(m for m in element.Mode if element.held(int(m)))
            elif crossed[j] and element.piecewise_linear and element.held(int(old[j])):
                # its holding force reached the limit: it slips (a variable-step solver stops at the
                # crossing itself, where the force equals the limit to rounding, not beyond it)
                if holding is None:
                    _, holding = self.derivatives(x[None, :], np.asarray(u, float)[None, :], old[None, :])
                new[j] = element.slip(holding[0, j])
            elif crossed[j]:
                guards = element.guards(int(old[j]))
                excess = [g.excess(element.pos @ x if g.quantity == Quantity.POSITION else element.vel @ x)
                          if g.quantity != Quantity.HOLDING else 0.0 for g in guards]
                new[j] = guards[int(np.argmax(excess))].target
        for _ in range(len(self.elements) + 1):
            _, forces = self.derivatives(x[None, :], np.asarray(u, float)[None, :], new[None, :])
            slipped = False
            for j, element in enumerate(self.elements):
                if (j not in keep_held and element.piecewise_linear and element.held(int(new[j]))
                        and abs(forces[0, j]) > element.holding_limit * HOLD_MARGIN):
                    new[j] = element.slip(forces[0, j])
                    slipped = True
            if not slipped:
                break
        for j, element in enumerate(self.elements):
            if element.piecewise_linear and element.held(int(new[j])) and not element.held(int(old[j])):
                x -= element.inj * ((element.vel @ x) / (element.vel @ element.inj))
        return new, x

    def linearize(self, x0=None, u0=None) -> StateSpaceModel:
        """(A, B) at the linear modes (:meth:`linear_modes`; constant forces dropped), outputs the
        model outputs (positions and velocities)."""
        a, b, _ = self.affine(self.linear_modes())
        linear = self.system.linear
        n = self.n_dof
        p = len(linear.output_names)
        c = np.zeros((p, self.order))
        c[:, :n], c[:, n: 2 * n] = linear.output_position, linear.output_velocity
        # accelerations are rows of the derivative: Ca q'' = Ca (A x + B u)[velocity rows]
        c += linear.output_acceleration @ a[n: 2 * n]
        d = linear.output_acceleration @ b[n: 2 * n]
        return StateSpaceModel(a, b, c, d, self.state_names,
                               tuple(s.name for s in self.inputs), linear.output_names, state_units=self.state_units,
                               input_units=tuple(s.unit for s in self.inputs), output_units=linear.output_units)

    # ------------------------------------------------------------------ named signals
    def model_outputs(self, x: np.ndarray, w: np.ndarray, modes: np.ndarray, derivative: np.ndarray | None = None) -> np.ndarray:
        linear = self.system.linear
        n = self.n_dof
        if derivative is None:
            derivative, _ = self.derivatives(x, w, modes)
        return (x[:, :n] @ linear.output_position.T + x[:, n: 2 * n] @ linear.output_velocity.T
                + derivative[:, n: 2 * n] @ linear.output_acceleration.T)

    def signals(self, t: np.ndarray, x: np.ndarray, w: np.ndarray, modes: np.ndarray) -> list:
        """(name, unit, values, description) of bodies, outputs, actuator, inputs and elements."""
        f, phi = self.derivatives(x, w, modes)
        out = []
        topology = self.system.topology
        n = self.n_dof
        q, v, acc = x[:, :n], x[:, n: 2 * n], f[:, n: 2 * n]
        for body in topology.body_names:
            dof, factor = topology.dof_of_body[body], topology.factor_of_body[body]
            unit = "m" if topology.body_kinds[body] == "linear" else "rad"
            out += [(f"x:{body}", unit, factor * q[:, dof], f"position of {body}"),
                    (f"v:{body}", f"{unit}/s", factor * v[:, dof], f"velocity of {body}"),
                    (f"a:{body}", f"{unit}/s^2", factor * acc[:, dof], f"acceleration of {body}")]
        linear = self.system.linear
        if linear.output_names:
            outputs = self.model_outputs(x, w, modes, f)
            out += [(name, linear.output_units[i], outputs[:, i], "model output") for i, name in enumerate(linear.output_names)]
        actuator = self.actuator
        if actuator is not None:
            force_unit = linear.input_units[linear.input_names.index(self.actuator_input)]
            out.append((self.actuator_input, force_unit, x @ self.force_row + self.force_command * w[:, 0],
                        "actuator force/torque on the model input"))
            if actuator.kind in ("dc_motor", "bldc"):
                out += [("motor_current", "A", x @ self.current_row, "motor (torque-producing) current"),
                        ("motor_voltage", "V", w[:, 0], "voltage applied to the motor")]
            else:
                out.append((actuator.command_name, actuator.command_unit, w[:, 0], "command applied to the actuator"))
            out.append(("actuator_speed", "rad/s" if force_unit == "N*m" else "m/s", x @ self.speed_row,
                        "velocity conjugate to the actuator input"))
        for col, disturbance in enumerate(self.disturbance_names, start=1):
            out.append((disturbance, linear.input_units[linear.input_names.index(disturbance)], w[:, col], "disturbance input"))
        for j, element in enumerate(self.elements):
            out.append((f"{element.name}:force", element.unit, phi[:, j], f"{element.kind} force"))
            if element.piecewise_linear:
                names = ", ".join(f"{int(m)}={element.mode_name(m)}" for m in element.Mode)
                out.append((f"{element.name}:mode", "code", modes[:, j], f"mode code: {names}"))
        return out


def _held_of(element: Element, modes: np.ndarray) -> np.ndarray:
    """Where an element is held, over an array of its modes."""
    held_modes = [int(m) for m in element.Mode if element.held(int(m))]
    return np.isin(modes, held_modes) if held_modes else np.zeros(modes.shape, dtype=bool)


def build_plant(system: LumpedSystem, actuator: ActuatorModel | None, actuator_input: str | None) -> Plant:
    """Assemble the simulation plant of a drive train and its actuator.

    Backlash couplings leave the linear part (their spring acts only in contact); Coulomb
    friction, end stops and velocity-power dampers become elements; the actuator adds its state
    and drives its model input, every other model input becomes a disturbance input.
    """
    linear = system.linear
    n = linear.n_dof
    mass = _dense(linear.mass)
    stiffness = _dense(linear.stiffness).copy()
    damping = _dense(linear.damping).copy()
    for element in system.backlash:
        g = element.direction
        stiffness -= element.stiffness * np.outer(g, g)
        damping -= element.damping * np.outer(g, g)
    try:
        m_inv = np.linalg.inv(mass)
    except np.linalg.LinAlgError:
        raise ModelError("mass matrix is singular") from None
    has_state = actuator is not None and actuator.has_state
    order = 2 * n + (1 if has_state else 0)
    a = np.zeros((order, order))
    a[:n, n: 2 * n] = np.eye(n)
    a[n: 2 * n, :n] = -m_inv @ stiffness
    a[n: 2 * n, n: 2 * n] = -m_inv @ damping

    input_names = list(linear.input_names)
    if actuator is not None:
        if actuator_input not in input_names:
            raise ModelError(f"actuator input {actuator_input!r} is not a model input ({', '.join(input_names) or 'none'})")
        act_index = input_names.index(actuator_input)
        disturbances = [name for name in input_names if name != actuator_input]
    else:
        act_index = None
        disturbances = list(input_names)
    b = np.zeros((order, 1 + len(disturbances)))
    for col, name in enumerate(disturbances, start=1):
        b[n: 2 * n, col] = m_inv @ linear.input_matrix[:, input_names.index(name)]

    speed_row = np.zeros(order)
    force_row = np.zeros(order)
    current_row = np.zeros(order)
    force_command = 0.0
    state_names = [f"x:{d}" for d in linear.dof_names] + [f"v:{d}" for d in linear.dof_names]
    state_units = list(linear.dof_units) + [f"{u}/s" for u in linear.dof_units]
    if actuator is not None:
        g_act = linear.input_matrix[:, act_index]
        speed_row[n: 2 * n] = g_act  # power-conjugate velocity of the driven input
        inj = np.zeros(order)
        inj[n: 2 * n] = m_inv @ g_act
        if has_state:
            i = 2 * n
            state_names.append(actuator.state_name)
            state_units.append(actuator.state_unit)
            a[i, i] = actuator.self_gain
            a[i, :] += actuator.speed_gain * speed_row
            b[i, 0] = actuator.command_gain
            a[:, i] += inj * actuator.output_state
            force_row[i] = actuator.output_state
            if actuator.kind in ("dc_motor", "bldc"):
                current_row[i] = 1.0
        if actuator.output_command:
            b[:, 0] += inj * actuator.output_command
            force_command = actuator.output_command

    def rows(direction: np.ndarray) -> dict:
        pos = np.zeros(order)
        vel = np.zeros(order)
        inj = np.zeros(order)
        pos[:n] = direction
        vel[n: 2 * n] = direction
        inj[n: 2 * n] = m_inv @ direction
        return {"pos": pos, "vel": vel, "inj": inj}

    topology = system.topology
    kinds = topology.body_kinds
    elements: list[Element] = []
    for friction in system.coulomb:
        static = friction.static if friction.static is not None else friction.force
        elements.append(CoulombFriction(friction.name, unit=FORCE_UNIT[friction.kind], sliding=friction.force,
                                        static=static, **rows(friction.direction)))
    for element in system.backlash:
        elements.append(Backlash(element.name, unit=FORCE_UNIT[element.kind], stiffness=element.stiffness,
                                 damping=element.damping, gap=element.gap, **rows(element.direction)))
    spec = system.spec
    for stop in spec.end_stops:
        elements.append(EndStop(f"end_stop_{stop.body}", unit=FORCE_UNIT[kinds[stop.body]], stiffness=stop.stiffness,
                                damping=stop.damping, lower=stop.min if stop.min is not None else -np.inf,
                                upper=stop.max if stop.max is not None else np.inf, **rows(topology.body_vector(stop.body))))
    for damper in spec.dampers:
        pair = (damper.body, "ground") if damper.body is not None else damper.between
        direction = topology.body_vector(pair[0]) - topology.body_vector(pair[1])
        name = "damper_" + "_".join(p for p in pair if p != "ground")
        elements.append(PowerDamper(name, unit=FORCE_UNIT[kinds[pair[0]]], coefficient=damper.coefficient,
                                    exponent=damper.exponent, **rows(direction)))
    if actuator is not None and actuator.commutation_coefficient:
        inj = np.zeros(order)
        inj[2 * n] = 1.0
        elements.append(CommutationDrop("bldc_commutation", current_row.copy(), speed_row.copy(), inj, "A/s",
                                        coefficient=actuator.commutation_coefficient))
    return Plant(
        a=a,
        b=b,
        state_names=tuple(state_names),
        state_units=tuple(state_units),
        disturbance_names=tuple(disturbances),
        elements=tuple(elements),
        actuator=actuator,
        actuator_input=actuator_input,
        force_row=force_row,
        force_command=force_command,
        speed_row=speed_row,
        current_row=current_row,
        system=system,
        n_dof=n,
    )


def _dense(matrix) -> np.ndarray:
    return matrix.toarray() if hasattr(matrix, "toarray") else np.asarray(matrix)


def initial_state(plant: Plant, positions: dict[str, float], velocities: dict[str, float]) -> np.ndarray:
    """Plant state from body positions/velocities (bodies merged by a rigid transmission must agree)."""
    topology = plant.system.topology
    n = plant.n_dof
    x = np.zeros(plant.order)
    for values, offset, what in ((positions, 0, "position"), (velocities, n, "velocity")):
        set_by: dict[int, tuple[str, float]] = {}
        for body, value in values.items():
            if body not in topology.dof_of_body:
                raise ModelError(f"initial {what}: unknown body {body!r}")
            dof = topology.dof_of_body[body]
            q = value / topology.factor_of_body[body]
            if dof in set_by and not np.isclose(set_by[dof][1], q, rtol=1e-9, atol=1e-15):
                raise ModelError(f"initial {what}s of {set_by[dof][0]!r} and {body!r} disagree: they move together")
            set_by[dof] = (body, q)
            x[offset + dof] = q
    return x
