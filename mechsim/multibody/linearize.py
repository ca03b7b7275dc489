r"""Linearisation of a constrained multibody model into minimal coordinates, and static equilibrium.

Coordinates of the linearisation: per body the small displacement ``delta r`` of the centre of
mass and the small rotation ``delta phi`` about the global axes (``A = exp(skew(delta phi)) A_0``),
``6 nb`` in all -- dof names ``<body>:x|y|z`` [m] and ``<body>:phix|phiy|phiz`` [rad]. The joint
and driver constraints linearise to ``C delta = 0``; coordinate partitioning (Wehage & Haug 1982)
picks ``f`` independent coordinates ``delta_I`` (given, or by QR with column pivoting of ``C``) and
``delta = N delta_I`` with ``N_I = I``, ``N_D = -C_D^-1 C_I`` (a basis of the null space of ``C``).

With ``g(delta, v) = Q - C^T lambda`` the generalised forces (applied, gravity, springs, dampers
and the constraint forces of the fixed multipliers ``lambda`` of the configuration), the minimal
model is

.. math::

    N^T M N\, \ddot x + N^T D N\, \dot x + N^T K N\, x = N^T B\, u, \qquad
    K = -\frac{\partial g}{\partial \delta}, \quad D = -\frac{\partial g}{\partial v}, \quad
    B = \frac{\partial g}{\partial u},

``M = blockdiag(m I, J_global)``. ``K`` holds the **geometric stiffness** of the constraint forces
(``lambda^T`` times the curvature of the constraints: a hanging pendulum's gravity stiffness, the
load-dependent stiffness of the Stewart legs) besides the elastic stiffness; at an equilibrium
it is the Hessian of the potential energy on the constraint manifold. The derivatives are
central differences (step 1e-6 m / rad) of the exact generalised forces; the rotation part is
``J_l(delta phi)^T tau`` with ``J_l`` the left Jacobian of SO(3), so ``K`` is exact to O(step^2).

The result is a :class:`mechsim.models.linear.SecondOrderModel` (named dofs, inputs -- the
model's external inputs -- and outputs with units: ``<body>:x|y|z|rx|ry|rz``, ``<body>:vx|vy|vz|wx|wy|wz``,
``<joint>:q``), so modal analysis, reduction and frequency analysis work on it unchanged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import AnalysisError, ModelError
from ..models.linear import SecondOrderModel
from . import _kernel as K
from .elements import Cylindrical, Prismatic, Revolute
from .rotation import matrix_from_parameters, skew, xyz_from_matrix, xyz_rate_matrix
from .system import Model

_AXES = ("x", "y", "z", "phix", "phiy", "phiz")


@dataclass(frozen=True, eq=False)
class Linearisation:
    """A linearised multibody model.

    Attributes
    ----------
    model : SecondOrderModel
        In the independent coordinates ``dof_names``.
    q : ndarray
        The configuration (Euler-parameter coordinates).
    multipliers : ndarray
        The multipliers whose constraint forces are in the stiffness.
    basis : (6 nb, f) ndarray
        ``N``: body displacements and small rotations per independent coordinate.
    independent : tuple of str
    residual : float
        Largest generalised force out of balance at the configuration [N or N m]: 0 (to the
        tolerance) at an equilibrium; otherwise the configuration accelerates and the model
        describes the motion about it only locally.
    equilibrium : bool
        ``residual`` is within the tolerance.
    iterations : int
        Newton iterations of the equilibrium search (0 when not searched).
    asymmetry : float
        ``max |K - K^T| / max |K|`` of the minimal stiffness before symmetrisation: a
        conservative system at an equilibrium has a symmetric ``K``, and the central differences
        leave ~1e-8; below ``1e-6`` ``K`` (and ``D``) are replaced by their symmetric parts,
        above it they are kept as they are (non-conservative forces, or no equilibrium).
    """

    model: SecondOrderModel
    q: np.ndarray
    multipliers: np.ndarray
    basis: np.ndarray
    independent: tuple[str, ...]
    residual: float
    equilibrium: bool
    iterations: int
    asymmetry: float = 0.0

    def frequencies_hz(self) -> np.ndarray:
        """Undamped natural frequencies [Hz] (``K phi = omega^2 M phi``; negative omega^2 --
        an unstable configuration -- give negative values)."""
        import scipy.linalg

        w2 = scipy.linalg.eigvals(self.model.stiffness, self.model.mass).real
        w2 = np.sort(w2)
        return np.sign(w2) * np.sqrt(np.abs(w2)) / (2 * np.pi)


def _left_jacobian(phi: np.ndarray) -> np.ndarray:
    angle = np.linalg.norm(phi)
    k = skew(phi)
    if angle < 1e-6:
        return np.eye(3) + 0.5 * k + k @ k / 6
    return np.eye(3) + (1 - np.cos(angle)) / angle**2 * k + (angle - np.sin(angle)) / angle**3 * k @ k


def _qmul(a, b):
    return np.concatenate([[a[0] * b[0] - a[1:] @ b[1:]], a[0] * b[1:] + b[0] * a[1:] + np.cross(a[1:], b[1:])])


class _Evaluator:
    """Generalised forces and constraints of a model in the (delta r, delta phi) coordinates."""

    def __init__(self, model: Model, t: float, inputs):
        self.model = model
        self.t = t
        self.sig = model.sample_signals([t])[0]
        self.u = model._inputs(inputs)
        self.nb = model.nb

    def coordinates(self, q0: np.ndarray, delta: np.ndarray) -> np.ndarray:
        q = q0.copy()
        for b in range(self.nb):
            o = 7 * b
            q[o: o + 3] += delta[6 * b: 6 * b + 3]
            phi = delta[6 * b + 3: 6 * b + 6]
            angle = np.linalg.norm(phi)
            if angle > 0:
                dq = np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * phi / angle])
                q[o + 3: o + 7] = _qmul(dq, q0[o + 3: o + 7])
        return q

    def velocities(self, q: np.ndarray, twist: np.ndarray) -> np.ndarray:
        v = np.zeros(7 * self.nb)
        for b in range(self.nb):
            e0, e1, e2, e3 = q[7 * b + 3: 7 * b + 7] / np.linalg.norm(q[7 * b + 3: 7 * b + 7])
            E = np.array([[-e1, e0, -e3, e2], [-e2, e3, e0, -e1], [-e3, -e2, e1, e0]])
            v[7 * b: 7 * b + 3] = twist[6 * b: 6 * b + 3]
            v[7 * b + 3: 7 * b + 7] = 0.5 * E.T @ twist[6 * b + 3: 6 * b + 6]
        return v

    def forces(self, q, v, lam, u=None, delta=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(g, C, phi): generalised forces ``Q - C^T lambda`` (6 nb; rotation part ``J_l^T tau``
        when ``delta`` is the rotation parameter), the joint Jacobian (m_joint x 6 nb) and the
        joint constraint values."""
        model = self.model
        T, w = model.tables, model.work
        uu = self.u if u is None else u
        K.evaluate(T, w, np.ascontiguousarray(q), np.ascontiguousarray(v), self.sig, uu, False)
        wrench = w.wrench.copy()
        if model.mj:
            K.add_constraint_forces(T, self.nb, w.jac, -lam[: model.mj], wrench)
        g = wrench.reshape(-1).copy()
        if delta is not None:
            for b in range(self.nb):
                phi = delta[6 * b + 3: 6 * b + 6]
                g[6 * b + 3: 6 * b + 6] = _left_jacobian(phi).T @ g[6 * b + 3: 6 * b + 6]
        C = np.zeros((model.mj, 6 * self.nb))
        for k in range(T.pk.shape[0]):
            row = T.prow[k]
            for rr in range(K.ROWS[int(T.pk[k])]):
                for side, b in ((0, T.pi[k]), (1, T.pj[k])):
                    if b < self.nb:
                        C[row + rr, 6 * b: 6 * b + 6] += w.jac[row + rr, 6 * side: 6 * side + 6]
        return g, C, w.phi.copy()

    def mass(self, q) -> np.ndarray:
        M = np.zeros((6 * self.nb, 6 * self.nb))
        rot = matrix_from_parameters(q.reshape(self.nb, 7)[:, 3:])
        for b in range(self.nb):
            M[6 * b: 6 * b + 3, 6 * b: 6 * b + 3] = self.model.tables.mass[b] * np.eye(3)
            M[6 * b + 3: 6 * b + 6, 6 * b + 3: 6 * b + 6] = rot[b] @ self.model.tables.jbody[b] @ rot[b].T
        return M

    def tangent(self, q0, lam, step) -> np.ndarray:
        """``dg/d delta`` at delta = 0 (central differences), v = 0."""
        n = 6 * self.nb
        out = np.zeros((n, n))
        zero_v = np.zeros(7 * self.nb)
        for c in range(n):
            d = np.zeros(n)
            d[c] = step
            gp = self.forces(self.coordinates(q0, d), zero_v, lam, delta=d)[0]
            gm = self.forces(self.coordinates(q0, -d), zero_v, lam, delta=-d)[0]
            out[:, c] = (gp - gm) / (2 * step)
        return out

    def velocity_tangent(self, q0, lam, step) -> np.ndarray:
        n = 6 * self.nb
        out = np.zeros((n, n))
        for c in range(n):
            d = np.zeros(n)
            d[c] = step
            gp = self.forces(q0, self.velocities(q0, d), lam)[0]
            gm = self.forces(q0, self.velocities(q0, -d), lam)[0]
            out[:, c] = (gp - gm) / (2 * step)
        return out


def dof_names(model: Model) -> tuple[str, ...]:
    """Names of the 6 nb linearisation coordinates: ``<body>:x|y|z|phix|phiy|phiz``."""
    return tuple(f"{body}:{axis}" for body in model.body_names for axis in _AXES)


def static_equilibrium(model: Model, q=None, *, t: float = 0.0, inputs=None, tolerance: float = 1e-9,
                       max_iterations: int = 50, step: float = 1e-6) -> tuple[np.ndarray, np.ndarray, int, float]:
    """The configuration where the generalised forces balance, by Newton from ``q``.

    Solves ``Q(q) - Phi_q^T lambda = 0``, ``Phi(q, t) = 0`` for the configuration and the
    multipliers (tangent by central differences, minimum-norm steps, so zero-stiffness
    directions -- a leg spinning about its own axis -- stay where they are).

    Returns
    -------
    q, lam, iterations, residual
        ``residual``: largest remaining generalised force [N or N m].

    Raises
    ------
    AnalysisError
        If it does not converge to ``tolerance`` times the force scale.
    """
    ev = _Evaluator(model, t, inputs)
    q = np.array(model.initial.q if q is None else q, dtype=float)
    nb, mj = model.nb, model.mj
    lam = np.zeros(model.m)
    _, lam = model.solve_accelerations(q, np.zeros(model.n), t, inputs)
    scale = max(float(np.max(model.tables.mass)) * max(np.linalg.norm(model.tables.gravity), 1.0), 1e-12)
    zero_v = np.zeros(7 * nb)
    residual = np.inf
    for iteration in range(1, max_iterations + 1):
        g, C, phi = ev.forces(q, zero_v, lam)
        residual = float(np.max(np.abs(g)))
        if residual <= tolerance * scale and np.max(np.abs(phi), initial=0.0) <= 1e-12:
            return q, lam, iteration - 1, residual
        tangent = ev.tangent(q, lam, step)
        n = 6 * nb
        big = np.zeros((n + mj, n + mj))
        big[:n, :n] = tangent
        big[:n, n:] = -C.T
        big[n:, :n] = C
        rhs = -np.concatenate([g, phi])
        dx = np.linalg.lstsq(big, rhs, rcond=1e-12)[0]
        q = ev.coordinates(q, dx[:n])
        lam = lam.copy()
        lam[:mj] += dx[n:]
    raise AnalysisError(f"static equilibrium of {model.system.name!r} not found in {max_iterations} iterations "
                        f"(largest force out of balance {residual:.3g})")


def linearize(model: Model, q=None, *, t: float = 0.0, inputs=None, equilibrium: bool = False, independent=None,
              step: float = 1e-6, tolerance: float = 1e-9) -> Linearisation:
    """Linearise about a configuration (default: the model's initial one) or, with
    ``equilibrium=True``, about the static equilibrium found from it.

    Parameters
    ----------
    model : Model
    q : ndarray, optional
        Configuration (Euler-parameter coordinates); velocities are zero.
    t : float
        Time of the drivers and time-dependent forces [s].
    inputs : sequence, optional
        External inputs held at the configuration.
    equilibrium : bool
        Search the static equilibrium first (:func:`static_equilibrium`).
    independent : sequence of str, optional
        Independent coordinates among :func:`dof_names` (e.g. ``platform:x ... platform:phiz``);
        default: chosen by QR with column pivoting of the constraint Jacobian.
    step : float
        Central-difference step [m, rad, m/s, rad/s].
    tolerance : float
        Equilibrium tolerance, relative to the largest body weight.

    Returns
    -------
    Linearisation
    """
    iterations = 0
    ev = _Evaluator(model, t, inputs)
    if equilibrium:
        q, lam, iterations, _ = static_equilibrium(model, q, t=t, inputs=inputs, tolerance=tolerance, step=step)
    else:
        q = np.array(model.initial.q if q is None else q, dtype=float)
        _, lam = model.solve_accelerations(q, np.zeros(model.n), t, inputs)
    nb, mj = model.nb, model.mj
    n = 6 * nb
    zero_v = np.zeros(7 * nb)
    g, C, phi = ev.forces(q, zero_v, lam)
    residual = float(np.max(np.abs(g))) if g.size else 0.0
    scale = max(float(np.max(model.tables.mass)) * max(np.linalg.norm(model.tables.gravity), 1.0), 1e-12)
    names = dof_names(model)
    # partition
    if independent is None:
        import scipy.linalg

        if mj:
            _, r, perm = scipy.linalg.qr(C, pivoting=True, mode="economic")
            diag = np.abs(np.diag(r))
            rank = int(np.sum(diag > 1e-10 * max(diag[0], 1e-300)))
            dependent = np.sort(perm[:rank])
        else:
            dependent = np.array([], dtype=int)
        free = np.array(sorted(set(range(n)) - set(dependent.tolist())), dtype=int)
    else:
        lookup = {name: i for i, name in enumerate(names)}
        unknown = [name for name in independent if name not in lookup]
        if unknown:
            raise ModelError(f"unknown independent coordinate(s) {', '.join(unknown)}; coordinates are "
                             "<body>:x|y|z|phix|phiy|phiz")
        free = np.array([lookup[name] for name in independent], dtype=int)
        dependent = np.array(sorted(set(range(n)) - set(free.tolist())), dtype=int)
    C_D = C[:, dependent]
    C_I = C[:, free]
    if C_D.shape[0] != C_D.shape[1] or (C_D.size and np.linalg.matrix_rank(C_D) < C_D.shape[0]):
        raise ModelError(f"the independent coordinates {', '.join(names[i] for i in free)} do not determine the "
                         f"others: {C_D.shape[0]} constraint equations for {C_D.shape[1]} dependent coordinates "
                         f"(rank {np.linalg.matrix_rank(C_D) if C_D.size else 0}); the system has "
                         f"{n - np.linalg.matrix_rank(C) if mj else n} degrees of freedom")
    basis = np.zeros((n, free.size))
    basis[free, np.arange(free.size)] = 1.0
    if dependent.size:
        basis[dependent] = -np.linalg.solve(C_D, C_I)
    mass = basis.T @ ev.mass(q) @ basis
    stiffness = -basis.T @ ev.tangent(q, lam, step) @ basis
    damping = -basis.T @ ev.velocity_tangent(q, lam, step) @ basis
    # inputs: the generalised force of a unit external input
    m_in = len(model.input_names)
    b_full = np.zeros((n, m_in))
    for i in range(m_in):
        unit = np.zeros(m_in)
        unit[i] = 1.0
        g1 = ev.forces(q, zero_v, lam, u=unit)[0]
        g0 = ev.forces(q, zero_v, lam, u=np.zeros(m_in))[0]
        b_full[:, i] = g1 - g0
    input_matrix = basis.T @ b_full
    input_units = tuple(_input_unit(model, name) for name in model.input_names)
    # outputs
    out_names, out_units, rows_q, rows_v = [], [], [], []
    rot = matrix_from_parameters(q.reshape(nb, 7)[:, 3:])
    for b, body in enumerate(model.body_names):
        angles = xyz_from_matrix(rot[b])
        to_angles = np.linalg.inv(xyz_rate_matrix(angles))
        for c, axis in enumerate("xyz"):
            row = np.zeros(n)
            row[6 * b + c] = 1.0
            out_names.append(f"{body}:{axis}")
            out_units.append("m")
            rows_q.append(row)
            rows_v.append(np.zeros(n))
        for c, axis in enumerate("xyz"):
            row = np.zeros(n)
            row[6 * b + 3: 6 * b + 6] = to_angles[c]
            out_names.append(f"{body}:r{axis}")
            out_units.append("rad")
            rows_q.append(row)
            rows_v.append(np.zeros(n))
        for c, axis in enumerate("xyz"):
            row = np.zeros(n)
            row[6 * b + c] = 1.0
            out_names.append(f"{body}:v{axis}")
            out_units.append("m/s")
            rows_q.append(np.zeros(n))
            rows_v.append(row)
        for c, axis in enumerate("xyz"):
            row = np.zeros(n)
            row[6 * b + 3 + c] = 1.0
            out_names.append(f"{body}:w{axis}")
            out_units.append("rad/s")
            rows_q.append(np.zeros(n))
            rows_v.append(row)
    T, w = model.tables, model.work
    K.evaluate(T, w, np.ascontiguousarray(q), zero_v, ev.sig, ev.u, False)
    for joint in model.system.joints:
        if not isinstance(joint, (Revolute, Prismatic, Cylindrical)):
            continue
        coordinate = "rotation" if isinstance(joint, Revolute) else "translation"
        c = model.coordinate_index[(joint.name, coordinate)]
        K.coordinate_state(T, c, w.R, w.V, w.W, w.CGV, w.grad, w.cbuf)
        row = np.zeros(n)
        for side, b in ((0, int(T.ci[c])), (1, int(T.cj[c]))):
            if b < nb:
                row[6 * b: 6 * b + 6] += w.grad[0, 6 * side: 6 * side + 6]
        out_names.append(f"{joint.name}:q")
        out_units.append("rad" if coordinate == "rotation" else "m")
        rows_q.append(row)
        rows_v.append(np.zeros(n))
    rows_q = np.array(rows_q).reshape(-1, n) @ basis
    rows_v = np.array(rows_v).reshape(-1, n) @ basis
    kinds = tuple("linear" if names[i].rsplit(":", 1)[1] in ("x", "y", "z") else "torsional" for i in free)
    asymmetry = _asymmetry(stiffness)
    if asymmetry <= 1e-6:
        stiffness = 0.5 * (stiffness + stiffness.T)
    if _asymmetry(damping) <= 1e-6:
        damping = 0.5 * (damping + damping.T)
    second_order = SecondOrderModel(
        mass=0.5 * (mass + mass.T), damping=damping, stiffness=stiffness, input_matrix=input_matrix,
        output_position=rows_q, output_velocity=rows_v, output_acceleration=np.zeros_like(rows_q),
        dof_names=tuple(names[i] for i in free), dof_kinds=kinds, input_names=tuple(model.input_names),
        output_names=tuple(out_names), input_units=input_units, output_units=tuple(out_units),
    )
    return Linearisation(second_order, q, lam, basis, tuple(names[i] for i in free), residual,
                         residual <= tolerance * scale, iterations, asymmetry)


def _asymmetry(matrix: np.ndarray) -> float:
    scale = np.max(np.abs(matrix)) if matrix.size else 0.0
    return float(np.max(np.abs(matrix - matrix.T)) / scale) if scale > 0 else 0.0


def _input_unit(model: Model, name: str) -> str:
    force = next(f for f in model.system.forces if f.name == name)
    coordinate = force.coordinate or model.joints[force.joint].coordinates[0]
    return "N" if coordinate == "translation" else "N*m"


__all__ = ["Linearisation", "linearize", "static_equilibrium", "dof_names"]
