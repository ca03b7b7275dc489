"""Lumped drive train (SICOMAT): bodies, couplings, rigid transmissions, friction -> M, D, K.

Every body has its own coordinate ``p_b`` (m or rad). A rigid transmission ties the driven body
to its driver, ``p_driven = factor * p_driver``; chains of transmissions collapse into one
degree of freedom ``q`` per tree, with ``p = T q``. Energies written on the body coordinates then
give the reduced matrices without hand-computing anything:

    M = T^T M_b T    (reflected inertia: J_driven * factor^2 appears on the driver)
    K = T^T K_b T,   D = T^T D_b T,   B = T^T B_b

A coupling between bodies a and b with ratio (ra, rb) stores the energy ``k/2 (ra p_a - rb p_b)^2``;
SICOMAT's 2MS example (eqs. 4-9 of the paper) is exactly such a coupling with ratio
(1/n_belt, 1/R_pinion) between the motor group and the load group.

Builders own physics; they do no I/O. The topology (names, references, merged degrees of freedom)
is checked where the case is loaded (:mod:`mechsim.case.topology`); :func:`build_lumped` raises
:class:`ModelError` with the same problems when given a model that was never checked.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..case.schema import GROUND, LumpedModelSpec
from ..case.topology import Topology, coupling_kind, count_floating, resolve_topology
from ..errors import ModelError
from . import register
from .linear import UNIT_OF_KIND, SecondOrderModel

SPARSE_ABOVE = 300  # degrees of freedom above which M, D, K are built as scipy.sparse matrices


class _Accumulator:
    """Collects matrix entries as triplets; becomes a dense or a sparse matrix at the end."""

    def __init__(self, n: int):
        self.n = n
        self.rows: list[int] = []
        self.cols: list[int] = []
        self.values: list[float] = []

    def add(self, i: int, j: int, value: float) -> None:
        self.rows.append(i)
        self.cols.append(j)
        self.values.append(value)

    def add_outer(self, g: dict[int, float], scale: float) -> None:
        """Add ``scale * g g^T`` (energy scale/2 (g @ q)^2)."""
        if scale == 0:
            return
        for i, gi in g.items():
            for j, gj in g.items():
                self.add(i, j, scale * gi * gj)

    def matrix(self, sparse: bool):
        if sparse:
            import scipy.sparse as sp

            return sp.csr_matrix((self.values, (self.rows, self.cols)), shape=(self.n, self.n))
        out = np.zeros((self.n, self.n))
        np.add.at(out, (np.array(self.rows, dtype=int), np.array(self.cols, dtype=int)), np.array(self.values, dtype=float))
        return out


@dataclass(frozen=True, eq=False)
class CoulombElement:
    """Coulomb friction ``-force * sign(g @ v)`` acting through ``g`` (a row of relative velocity)."""

    name: str
    direction: np.ndarray  # (n_dof,) relative velocity = direction @ v
    force: float
    static: float | None = None  # breakaway force; None: equal to ``force``
    kind: str = "linear"  # of the relative motion: "linear" (force in N) or "torsional" (N*m)


@dataclass(frozen=True, eq=False)
class BacklashElement:
    """A coupling with a dead zone of total width ``gap`` on its elongation ``direction @ q``."""

    name: str
    direction: np.ndarray
    stiffness: float
    damping: float
    gap: float
    kind: str = "linear"  # of the elongation: "linear" (force in N) or "torsional" (N*m)


@dataclass(frozen=True, eq=False)
class LumpedSystem:
    """A built drive train: the linear second-order model plus what makes it non-linear.

    ``linear`` treats backlash couplings as engaged springs and ignores Coulomb friction; the
    simulation plant (:func:`mechsim.models.plant.build_plant`, with the actuator) adds ``coulomb``
    and ``backlash`` back as elements through their direction vectors. As a System it offers its
    named signals and :meth:`linearize`; it is simulated through that plant.
    """

    spec: LumpedModelSpec
    topology: Topology
    linear: SecondOrderModel
    coulomb: tuple[CoulombElement, ...]
    backlash: tuple[BacklashElement, ...]
    rigid_body_modes: int

    @property
    def body_kinds(self) -> dict[str, str]:
        return self.topology.body_kinds

    def body_position_matrix(self) -> np.ndarray:
        """``T``: body coordinates from degrees of freedom."""
        return self.topology.transform

    @property
    def states(self):
        from .system import SignalInfo

        units = self.linear.dof_units
        return (tuple(SignalInfo(f"x:{d}", u, f"position of {d}") for d, u in zip(self.linear.dof_names, units))
                + tuple(SignalInfo(f"v:{d}", f"{u}/s", f"velocity of {d}") for d, u in zip(self.linear.dof_names, units)))

    @property
    def inputs(self):
        from .system import SignalInfo

        return tuple(SignalInfo(n, u, "model input") for n, u in zip(self.linear.input_names, self.linear.input_units))

    @property
    def outputs(self):
        from .system import SignalInfo

        return tuple(SignalInfo(n, u, "model output") for n, u in zip(self.linear.output_names, self.linear.output_units))

    def linearize(self, x0=None, u0=None) -> SecondOrderModel:
        """The linear model ``M q'' + D q' + K q = B u`` (backlash engaged, Coulomb friction out)."""
        return self.linear


@register("lumped")
def build_lumped(spec: LumpedModelSpec) -> LumpedSystem:
    """Build the drive train of a lumped case.

    Returns
    -------
    LumpedSystem
        ``linear`` holds M, D, K (SI), the input map and output maps on the merged degrees of freedom.

    Raises
    ------
    ModelError
        Unknown bodies, impossible transmissions, bodies connected to nothing (the case loader
        reports the same problems with file lines before this is ever reached).
    """
    topology, issues = resolve_topology(spec)
    if topology is None:
        raise ModelError("; ".join(f"{p}: {m}" for p, m in issues))
    n = len(topology.dof_names)

    def relative(pair: tuple[str, str], ratio: tuple[float, float] = (1.0, 1.0)) -> dict[int, float]:
        """Sparse row g (degree of freedom -> factor) with ``g @ q = ratio[0]*p_a - ratio[1]*p_b``."""
        g: dict[int, float] = {}
        for body, sign, r in ((pair[0], 1.0, ratio[0]), (pair[1], -1.0, ratio[1])):
            if body != GROUND:
                dof = topology.dof_of_body[body]
                g[dof] = g.get(dof, 0.0) + sign * r * topology.factor_of_body[body]
        return g

    def dense(g: dict[int, float]) -> np.ndarray:
        row = np.zeros(n)
        for dof, value in g.items():
            row[dof] = value
        return row

    mass = _Accumulator(n)
    stiffness = _Accumulator(n)
    damping = _Accumulator(n)
    for body in spec.bodies:
        value = body.mass if body.mass is not None else body.inertia
        dof = topology.dof_of_body[body.name]
        mass.add(dof, dof, value * topology.factor_of_body[body.name] ** 2)  # reflected inertia
    backlash = []
    for c in spec.couplings:
        g = relative(c.between, c.ratio)
        stiffness.add_outer(g, c.stiffness)
        damping.add_outer(g, c.damping)
        if c.backlash > 0:
            backlash.append(BacklashElement(c.name or f"k_{c.between[0]}_{c.between[1]}", dense(g), c.stiffness, c.damping,
                                            c.backlash, coupling_kind(c, topology.body_kinds)))
    coulomb = []
    for f in spec.friction:
        pair = (f.body, GROUND) if f.body is not None else f.between
        g = relative(pair)
        damping.add_outer(g, f.viscous)
        if f.coulomb > 0 or (f.static or 0) > 0:
            coulomb.append(CoulombElement("friction_" + "_".join(p for p in pair if p != GROUND), dense(g), f.coulomb,
                                          max(f.static, f.coulomb) if f.static is not None else None,
                                          topology.body_kinds[next(p for p in pair if p != GROUND)]))
    for t in spec.transmissions:
        if t.loss > 0:
            coulomb.append(CoulombElement(f"loss_{t.name or t.driver + '_' + t.driven}", dense(relative((t.driver, GROUND))), t.loss,
                                          kind=topology.body_kinds[t.driver]))
    input_matrix = np.zeros((n, len(spec.inputs)))
    input_units = []
    for j, u in enumerate(spec.inputs):
        if u.force_on is not None or u.torque_on is not None:
            body = u.force_on or u.torque_on
            input_matrix[topology.dof_of_body[body], j] = topology.factor_of_body[body]
        else:
            a, b = u.force_between or u.torque_between
            input_matrix[:, j] = -dense(relative((a, b)))  # +1 on b, -1 on a: acts on b, reaction on a
        input_units.append("N" if (u.force_on or u.force_between) is not None else "N*m")
    rows = {"position_of": [], "velocity_of": [], "acceleration_of": []}
    output_units = []
    for y in spec.outputs:
        for key in rows:
            body = getattr(y, key)
            rows[key].append(topology.body_vector(body) if body is not None else np.zeros(n))
            if body is not None:
                unit = UNIT_OF_KIND[topology.body_kinds[body]]
                output_units.append({"position_of": unit, "velocity_of": f"{unit}/s", "acceleration_of": f"{unit}/s^2"}[key])
    p = len(spec.outputs)

    def stack(key: str) -> np.ndarray:
        return np.array(rows[key]).reshape(p, n)

    sparse = n > SPARSE_ABOVE
    matrices = {name: accumulator.matrix(sparse) for name, accumulator in (("mass", mass), ("damping", damping),
                                                                          ("stiffness", stiffness))}
    for name, matrix in matrices.items():  # the case checks keep this from happening; a spec built in code may not
        if not np.all(np.isfinite(matrix.data if sparse else matrix)):
            raise ModelError(f"the {name} matrix has entries that overflow a double; check the magnitudes and units of the model")
    linear = SecondOrderModel(
        mass=matrices["mass"],
        damping=matrices["damping"],
        stiffness=matrices["stiffness"],
        input_matrix=input_matrix,
        output_position=stack("position_of"),
        output_velocity=stack("velocity_of"),
        output_acceleration=stack("acceleration_of"),
        dof_names=topology.dof_names,
        dof_kinds=topology.dof_kinds,
        input_names=tuple(u.name for u in spec.inputs),
        output_names=tuple(y.name for y in spec.outputs),
        input_units=tuple(input_units),
        output_units=tuple(output_units),
    )
    return LumpedSystem(
        spec=spec,
        topology=topology,
        linear=linear,
        coulomb=tuple(coulomb),
        backlash=tuple(backlash),
        rigid_body_modes=count_floating(spec, topology),
    )
