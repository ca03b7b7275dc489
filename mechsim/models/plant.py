r"""The continuous plant of a simulation: mechanics + actuator, linear part plus element forces.

    x' = A x + B w + sum_j inj_j * phi_j(x, mode_j),     w = [c, d_1 .. d_m]

``x = [q, q', x_actuator]``, ``c`` the actuator command (held by the zero-order hold), ``d`` the
other model inputs (disturbance forces). Each element ``j`` reads a position-like quantity
``s = pos_j @ x`` and a rate ``r = vel_j @ x`` and returns a generalised force ``phi_j`` that
enters through ``inj_j`` (``M^-1 g`` in the velocity rows).

Piecewise-linear elements have discrete modes, and within a mode the plant is affine, so a
zero-order-hold step is exact:

* Coulomb friction: sliding +1 (phi = -F_c), sliding -1 (phi = +F_c), stuck (0). Stuck means the
  relative velocity is held at zero: the dynamics are projected, ``x' = P f`` with
  ``P = I - G (R G)^-1 R`` (G the stuck injections, R their rate rows), and the friction is
  whatever holds the contact, ``phi_req = -(R G)^-1 R f``, until ``|phi_req|`` exceeds the static
  friction. This is the set-valued Coulomb law: no chattering, no drift at zero velocity.
* Backlash (a coupling with a dead zone of total width b): gap (phi = 0) or contact on either
  side, phi = -k (s -+ b/2) - c r.
* End stop: free, or in contact with the upper / lower stop (one-sided spring-damper).

Smooth elements (velocity-power damping, the modified BLDC's commutation drop) are not
piecewise linear; a plant that has them is integrated with RK4.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from .drivetrain import LumpedSystem
from .motor import ActuatorModel

COULOMB, BACKLASH, END_STOP, POWER_DAMPER, COMMUTATION = 0, 1, 2, 3, 4
PIECEWISE_LINEAR = (COULOMB, BACKLASH, END_STOP)
# mode codes: Coulomb 0 stuck, 1 sliding +, 2 sliding -; backlash 0 gap, 1 contact +, 2 contact -;
# end stop 0 free, 1 at max, 2 at min
MODE_NAMES = {
    COULOMB: ("stuck", "sliding+", "sliding-"),
    BACKLASH: ("gap", "contact+", "contact-"),
    END_STOP: ("free", "at max", "at min"),
}
KIND_NAMES = {COULOMB: "coulomb", BACKLASH: "backlash", END_STOP: "end_stop", POWER_DAMPER: "power_damper", COMMUTATION: "commutation"}


@dataclass(frozen=True, eq=False)
class Element:
    """One non-linear element in plant coordinates; ``params`` depend on ``kind``:

    Coulomb (F_c, F_s, -, -), backlash (k, c, b/2, -), end stop (k, c, min, max),
    power damper (c, a, -, -), commutation (coefficient, -, -, -).
    """

    kind: int
    name: str
    pos: np.ndarray
    vel: np.ndarray
    inj: np.ndarray
    params: tuple[float, float, float, float]

    @property
    def piecewise_linear(self) -> bool:
        return self.kind in PIECEWISE_LINEAR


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

    def __post_init__(self) -> None:
        # The elements as arrays, one row each (the simulator's layout), derived here once so that
        # every simulation of this plant does not rebuild them; replace() derives them again.
        count, n = len(self.elements), len(self.state_names)
        derived = {
            "element_kind": np.array([e.kind for e in self.elements], dtype=np.int64),
            "element_pos": np.array([e.pos for e in self.elements], dtype=float).reshape(count, n),
            "element_vel": np.array([e.vel for e in self.elements], dtype=float).reshape(count, n),
            "element_inj": np.array([e.inj for e in self.elements], dtype=float).reshape(count, n),
            # an end stop open on one side has an infinite limit: +-1e300 keeps arithmetic on it finite
            "element_params": np.clip(np.array([e.params for e in self.elements], dtype=float).reshape(count, 4), -1e300, 1e300),
            "element_radix": self._radix(),
        }
        for name, value in derived.items():  # writable: numba compiles readonly arrays as other types
            object.__setattr__(self, name, value)

    @property
    def order(self) -> int:
        return len(self.state_names)

    @property
    def smooth(self) -> bool:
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

    def position_to_velocity(self, row: np.ndarray) -> np.ndarray:
        """The velocity row that is the time derivative of a position row (mechanics only)."""
        n = self.n_dof
        out = np.zeros(self.order)
        out[n: 2 * n] = row[:n]
        return out

    # --------------------------------------------------------------- modes
    def piecewise_elements(self) -> list[int]:
        return [j for j, e in enumerate(self.elements) if e.piecewise_linear]

    def mode_count(self) -> int:
        return 3 ** len(self.piecewise_elements())

    def affine(self, modes: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(A_m, B_m, e_m)`` of a full mode vector (one code per element, smooth elements ignored),
        with the projection of stuck Coulomb contacts applied."""
        a = np.array(self.a, dtype=float)
        b = np.array(self.b, dtype=float)
        e = np.zeros(self.order)
        stuck = []
        for j, element in enumerate(self.elements):
            code = modes[j]
            if element.kind == COULOMB:
                if code == 0:
                    stuck.append(j)
                else:
                    e += element.inj * (-element.params[0] if code == 1 else element.params[0])
            elif element.kind == BACKLASH and code != 0:
                k, c, half_gap, _ = element.params
                a -= np.outer(element.inj, k * element.pos + c * element.vel)
                e += element.inj * (k * half_gap if code == 1 else -k * half_gap)
            elif element.kind == END_STOP and code != 0:
                k, c, lower, upper = element.params
                a -= np.outer(element.inj, k * element.pos + c * element.vel)
                rest = upper if code == 1 else lower
                if np.isfinite(rest):
                    e += element.inj * k * rest
                else:  # in contact with a stop that is not there: a mode never entered
                    e = np.full(self.order, np.nan)
        if stuck:
            g = np.column_stack([self.elements[j].inj for j in stuck])
            r = np.vstack([self.elements[j].vel for j in stuck])
            rg = r @ g
            try:
                projector = np.eye(self.order) - g @ np.linalg.solve(rg, r)
            except np.linalg.LinAlgError:
                raise ModelError("two friction contacts lock the same motion; merge them into one") from None
            a, b, e = projector @ a, projector @ b, projector @ e
        return a, b, e

    def holding_rows(self, modes: tuple[int, ...]) -> np.ndarray:
        """Rows ``L`` with the holding force of each stuck Coulomb contact
        ``phi_req_j = -L[j] @ [x, w, 1]`` in this mode (zeros for the other elements).

        With f the unprojected derivative, ``lambda = (R G)^-1 R f`` (see the module docstring).
        """
        unstuck = tuple(1 if (e.kind == COULOMB and modes[j] == 0) else modes[j] for j, e in enumerate(self.elements))
        stuck = [j for j, e in enumerate(self.elements) if e.kind == COULOMB and modes[j] == 0]
        rows = np.zeros((len(self.elements), self.order + self.b.shape[1] + 1))
        if not stuck:
            return rows
        a, b, e = self.affine(unstuck)
        # affine(unstuck) added the sliding force of each stuck contact; a stuck contact has none
        for j in stuck:
            e = e + self.elements[j].inj * self.elements[j].params[0]
        g = np.column_stack([self.elements[j].inj for j in stuck])
        r = np.vstack([self.elements[j].vel for j in stuck])
        lam = np.linalg.solve(r @ g, r @ np.hstack([a, b, e[:, None]]))
        for position, j in enumerate(stuck):
            rows[j] = lam[position]
        return rows

    def all_modes(self) -> list[tuple[int, ...]]:
        """Every mode vector (3^k for k piecewise-linear elements); smooth elements carry code 0."""
        pwl = self.piecewise_elements()
        modes = []
        for combo in itertools.product(range(3), repeat=len(pwl)):
            vector = [0] * len(self.elements)
            for j, code in zip(pwl, combo):
                vector[j] = code
            modes.append(tuple(vector))
        return modes

    def mode_index(self, modes) -> int:
        """Position of a mode vector in :meth:`all_modes` (mixed radix 3 over piecewise elements)."""
        index = 0
        for j in self.piecewise_elements():
            index = index * 3 + int(modes[j])
        return index

    def radix(self) -> np.ndarray:
        """Weight of each element's code in :meth:`mode_index` (0 for smooth elements)."""
        return self.element_radix.copy()

    def _radix(self) -> np.ndarray:
        pwl = self.piecewise_elements()
        weights = np.zeros(len(self.elements), dtype=np.int64)
        for position, j in enumerate(pwl):
            weights[j] = 3 ** (len(pwl) - 1 - position)
        return weights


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

    elements: list[Element] = []

    def mech(direction: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        pos = np.zeros(order)
        vel = np.zeros(order)
        inj = np.zeros(order)
        pos[:n] = direction
        vel[n: 2 * n] = direction
        inj[n: 2 * n] = m_inv @ direction
        return pos, vel, inj

    spec = system.spec
    for friction in system.coulomb:
        static = friction.static if friction.static is not None else friction.force
        elements.append(Element(COULOMB, friction.name, *mech(friction.direction), (friction.force, static, 0.0, 0.0)))
    for element in system.backlash:
        elements.append(Element(BACKLASH, element.name, *mech(element.direction),
                                (element.stiffness, element.damping, element.gap / 2, 0.0)))
    topology = system.topology
    for stop in spec.end_stops:
        direction = topology.body_vector(stop.body)
        lower = stop.min if stop.min is not None else -np.inf
        upper = stop.max if stop.max is not None else np.inf
        elements.append(Element(END_STOP, f"end_stop_{stop.body}", *mech(direction), (stop.stiffness, stop.damping, lower, upper)))
    for damper in spec.dampers:
        pair = (damper.body, "ground") if damper.body is not None else damper.between
        direction = topology.body_vector(pair[0]) - topology.body_vector(pair[1])
        name = "damper_" + "_".join(p for p in pair if p != "ground")
        elements.append(Element(POWER_DAMPER, name, *mech(direction), (damper.coefficient, damper.exponent, 0.0, 0.0)))
    if actuator is not None and actuator.commutation_coefficient:
        inj = np.zeros(order)
        inj[2 * n] = 1.0
        elements.append(Element(COMMUTATION, "bldc_commutation", current_row.copy(), speed_row.copy(), inj,
                                (actuator.commutation_coefficient, 0.0, 0.0, 0.0)))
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


def element_force(element: Element, codes: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``phi`` of an element at states ``x`` (k, n) in modes ``codes`` (k,); stuck Coulomb gives 0
    (its force is the holding force, found with the projection in :func:`derivatives`)."""
    p = element.params
    codes = np.broadcast_to(codes, x.shape[:1])
    if element.kind == COULOMB:  # depends on the mode only
        return np.where(codes == 1, -p[0], np.where(codes == 2, p[0], 0.0))
    s = x @ element.pos
    r = x @ element.vel
    if element.kind == BACKLASH:
        return np.select([codes == 1, codes == 2], [-(p[0] * (s - p[2]) + p[1] * r), -(p[0] * (s + p[2]) + p[1] * r)], 0.0)
    if element.kind == END_STOP:
        return np.select([codes == 1, codes == 2], [-(p[0] * (s - p[3]) + p[1] * r), -(p[0] * (s - p[2]) + p[1] * r)], 0.0)
    if element.kind == POWER_DAMPER:
        return -p[0] * np.abs(r) ** p[1] * np.sign(r)
    if element.kind == COMMUTATION:
        return -p[0] * np.abs(r) * s
    raise ModelError(f"unknown element kind {element.kind}")


def derivatives(plant: Plant, x: np.ndarray, w: np.ndarray, modes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """State derivatives and element forces at many samples at once (vectorised).

    ``x`` (k, n), ``w`` (k, n_w), ``modes`` (k, n_el). Stuck contacts get their holding force
    and the projected derivative, as in the simulation kernel.
    """
    f = x @ plant.a.T
    for j in range(w.shape[1]):  # column by column: a (k, 1) @ (1, n) matmul is 6x slower than this
        f += w[:, j, None] * plant.b[:, j]
    forces = np.zeros((x.shape[0], len(plant.elements)))
    coulomb = [j for j, e in enumerate(plant.elements) if e.kind == COULOMB]
    for j, element in enumerate(plant.elements):
        forces[:, j] = element_force(element, modes[:, j], x)
        f += forces[:, j, None] * element.inj[None, :]
    if coulomb:
        stuck = modes[:, coulomb] == 0
        count = stuck.sum(axis=1)
        for position, j in enumerate(coulomb):
            single = stuck[:, position] & (count == 1)
            if np.any(single):  # whole-array operations, lam = 0 elsewhere: no row gathering and scattering
                e = plant.elements[j]
                lam = np.where(single, (f @ e.vel) / (e.vel @ e.inj), 0.0)
                f -= lam[:, None] * e.inj[None, :]
                forces[:, j] = np.where(single, -lam, forces[:, j])
        for row in np.nonzero(count > 1)[0]:
            idx = [j for position, j in enumerate(coulomb) if stuck[row, position]]
            g = np.column_stack([plant.elements[j].inj for j in idx])
            r = np.vstack([plant.elements[j].vel for j in idx])
            lam = np.linalg.solve(r @ g, r @ f[row])
            f[row] -= g @ lam
            forces[row, idx] = -lam
    return f, forces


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
