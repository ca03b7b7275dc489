r"""Kinematics of the 6-6 Stewart-Gough platform: inverse, forward (damped Newton), all forward solutions.

Geometry: base joint points ``B_i`` (global), platform joint points ``p_i`` (platform frame,
relative to the platform's reference point). A pose is the platform's position ``r`` and
rotation matrix ``A``; leg ``i`` is the vector ``l_i = r + A p_i - B_i`` and its length
``L_i = |l_i|`` (El-Badawy & Youssef 2013, section 2; the convention of fkSGP,
``leg_i = R x_i + t - X_i``).

Inverse kinematics and the leg Jacobian: with the platform twist ``(v, omega)`` (velocity of the
reference point and angular velocity, global), ``dL/dt = J [v; omega]``, row ``i`` of ``J`` being
``[u_i^T, ((A p_i) x u_i)^T]`` with ``u_i = l_i / L_i``. A large condition number of ``J`` means
a near-singular configuration (the platform gains a degree of freedom).

Forward kinematics: damped Newton-Raphson (Levenberg-Marquardt) on ``L(pose) - L_target`` from a
starting pose, updating the rotation multiplicatively, ``A <- exp(skew(dphi)) A``.

All forward solutions (:func:`all_forward_solutions`): the leg equations in Study parameters
``z = (e, g)`` (Wampler 1996, *Forward displacement analysis of general six-in-parallel SPS
(Stewart) platform manipulators using soma coordinates*, Mech. Mach. Theory 31(3)):
``A = R(e) / (e.e)``, ``r = 2 (g e*)_vec / (e.e)``, and leg ``i`` multiplied by ``e.e`` becomes a
quadratic form,

.. math::

    (|p_i|^2 + |B_i|^2 - L_i^2)\, e\cdot e + 4\, g\cdot g + 4\, (e\, p_i)\cdot g
      - 2\, (e\, p_i\, e^*)\cdot B_i - 4\, (g\, e^*)\cdot B_i = 0

(quaternion products, 4-vector dot products), plus the Study quadric ``e.g = 0`` and a random
linear normalisation. A general 6-6 platform has 40 complex solutions (Raghavan 1993; Husty
1996). They are found by *monodromy* (the method of HomotopyContinuation.jl): from one solution
of a random complex parameter point (a random complex pose and the leg lengths it has), loops in
the complex leg-length space permute the solutions and reveal new ones until 40 are known (or
loops stop finding any). A parameter homotopy then carries the 40 to the requested leg lengths;
the real endpoints are polished by Newton on the leg lengths.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..errors import ModelError
from ._kernel import jit
from .rotation import matrix_from_xyz, rotation_vector_matrix, xyz_from_matrix


class SingularConfigurationWarning(UserWarning):
    """The leg Jacobian of a Stewart platform pose is (nearly) singular."""


@dataclass(frozen=True, eq=False)
class StewartGeometry:
    """Joint points of a 6-6 Stewart-Gough platform.

    Attributes
    ----------
    base : (6, 3) ndarray
        Base joint points ``B_i``, global [m].
    platform : (6, 3) ndarray
        Platform joint points ``p_i`` in the platform frame, relative to its reference point
        (the centre of mass in the multibody model) [m].
    """

    base: np.ndarray
    platform: np.ndarray

    def __post_init__(self) -> None:
        for name in ("base", "platform"):
            array = np.array(getattr(self, name), dtype=float)
            if array.shape != (6, 3) or not np.all(np.isfinite(array)):
                raise ModelError(f"Stewart {name} points must be 6 x 3 finite numbers, got shape {array.shape}")
            array.setflags(write=False)
            object.__setattr__(self, name, array)


def _rotation(orientation) -> np.ndarray:
    orientation = np.asarray(orientation, dtype=float)
    if orientation.shape == (3, 3):
        return orientation
    if orientation.shape == (3,):
        return matrix_from_xyz(orientation)
    raise ModelError(f"orientation must be fixed-axis XYZ angles (3) or a rotation matrix (3x3), got shape {orientation.shape}")


@dataclass(frozen=True, eq=False)
class InverseKinematics:
    """Leg lengths of a pose.

    Attributes
    ----------
    lengths : (6,) ndarray  [m]
    unit_vectors : (6, 3) ndarray
        ``u_i``, from the base point to the platform point.
    jacobian : (6, 6) ndarray
        ``dL/dt = jacobian @ [v; omega]`` (global twist of the platform reference point).
    condition : float
        2-norm condition number of the Jacobian (columns in m and rad: the rotation columns are
        scaled by the mean platform radius so that the number does not depend on units).
    singular : bool
        ``condition > threshold``; a :class:`SingularConfigurationWarning` is issued then.
    """

    lengths: np.ndarray
    unit_vectors: np.ndarray
    jacobian: np.ndarray
    condition: float
    singular: bool

    def to_dict(self) -> dict:
        return {"lengths": self.lengths.tolist(), "jacobian_condition": self.condition, "singular": self.singular}


def inverse_kinematics(geometry: StewartGeometry, position, orientation, *, singular_threshold: float = 1e4) -> InverseKinematics:
    """Leg lengths, unit vectors, Jacobian and its condition number at a pose.

    Parameters
    ----------
    geometry : StewartGeometry
    position : sequence of 3
        Platform reference point, global [m].
    orientation : sequence of 3 or 3x3
        Fixed-axis X-Y-Z angles [rad] or the rotation matrix.
    singular_threshold : float
        Condition number above which the pose is reported singular (and a warning issued).

    Examples
    --------
    >>> import numpy as np
    >>> def ring(radius, degrees):
    ...     a = np.radians(degrees)
    ...     return radius * np.column_stack([np.cos(a), np.sin(a), np.zeros(6)])
    >>> geo = StewartGeometry(base=ring(1.0, [-10, 10, 110, 130, 230, 250]),   # joints in pairs: not singular
    ...                       platform=ring(0.5, [-50, 50, 70, 170, 190, 290]))
    >>> ik = inverse_kinematics(geo, [0, 0, 1.0], [0, 0, 0])
    >>> bool(np.allclose(ik.lengths, ik.lengths[0]))
    True
    """
    r = np.asarray(position, dtype=float)
    a = _rotation(orientation)
    arms = geometry.platform @ a.T
    legs = r + arms - geometry.base
    lengths = np.linalg.norm(legs, axis=1)
    if np.any(lengths == 0):
        raise ModelError("a leg has zero length at this pose")
    u = legs / lengths[:, None]
    jac = np.hstack([u, np.cross(arms, u)])
    scale = max(np.mean(np.linalg.norm(geometry.platform, axis=1)), 1e-12)
    scaled = jac.copy()
    scaled[:, 3:] /= scale
    sv = np.linalg.svd(scaled, compute_uv=False)
    condition = float(sv[0] / sv[-1]) if sv[-1] > 0 else math.inf
    singular = condition > singular_threshold
    if singular:
        warnings.warn(f"Stewart platform pose is near a singularity: leg Jacobian condition number {condition:.3g} "
                      f"(threshold {singular_threshold:g})", SingularConfigurationWarning, stacklevel=2)
    return InverseKinematics(lengths, u, jac, condition, singular)


@dataclass(frozen=True, eq=False)
class ForwardKinematics:
    """A pose found from leg lengths.

    Attributes
    ----------
    position : (3,) ndarray  [m]
    rotation : (3, 3) ndarray
    orientation : (3,) ndarray
        Fixed-axis X-Y-Z angles [rad].
    iterations : int
    residual : float
        ``max |L_i(pose) - L_i|`` [m].
    converged : bool
        ``residual <= tolerance``.
    """

    position: np.ndarray
    rotation: np.ndarray
    orientation: np.ndarray
    iterations: int
    residual: float
    converged: bool

    def to_dict(self) -> dict:
        return {"position": self.position.tolist(), "orientation": self.orientation.tolist(),
                "iterations": self.iterations, "residual": self.residual, "converged": self.converged}


def _lengths_and_jacobian(geometry, r, a):
    arms = geometry.platform @ a.T
    legs = r + arms - geometry.base
    lengths = np.linalg.norm(legs, axis=1)
    u = legs / lengths[:, None]
    return lengths, np.hstack([u, np.cross(arms, u)])


def forward_kinematics(geometry: StewartGeometry, lengths, position, orientation, *, tolerance: float = 1e-12,
                       max_iterations: int = 100) -> ForwardKinematics:
    """The pose with the given leg lengths nearest (by Newton's path) to a starting pose.

    Damped Newton-Raphson (Levenberg-Marquardt): ``(J^T J + mu I) delta = -J^T (L - L_target)``
    with ``mu`` lowered after a step that reduces the residual and raised otherwise;
    ``r += delta_v``, ``A <- exp(skew(delta_omega)) A``.

    Parameters
    ----------
    geometry : StewartGeometry
    lengths : sequence of 6
        Target leg lengths [m].
    position, orientation
        Starting pose (fixed-axis XYZ angles or a rotation matrix).
    tolerance : float
        Converged when ``max |L - L_target| <= tolerance`` [m].
    """
    target = np.asarray(lengths, dtype=float).reshape(6)
    r = np.array(position, dtype=float)
    a = _rotation(orientation).copy()
    current, jac = _lengths_and_jacobian(geometry, r, a)
    error = current - target
    cost = float(error @ error)
    mu = 1e-6 * float(np.trace(jac.T @ jac)) / 6
    iterations = 0
    while iterations < max_iterations and np.max(np.abs(error)) > tolerance:
        iterations += 1
        gram = jac.T @ jac
        step = np.linalg.solve(gram + mu * np.eye(6), -jac.T @ error)
        r_new = r + step[:3]
        a_new = rotation_vector_matrix(step[3:]) @ a
        new, jac_new = _lengths_and_jacobian(geometry, r_new, a_new)
        new_error = new - target
        new_cost = float(new_error @ new_error)
        if new_cost < cost:
            r, a, error, jac, cost = r_new, a_new, new_error, jac_new, new_cost
            mu = max(mu / 10, 1e-300)
        else:
            mu *= 10
            if mu > 1e20:
                break
    residual = float(np.max(np.abs(error)))
    # re-orthonormalise the rotation (accumulated products) and report
    u_, _, vt = np.linalg.svd(a)
    a = u_ @ vt
    return ForwardKinematics(r, a, xyz_from_matrix(a), iterations, residual, residual <= tolerance)


# ----------------------------------------------------------------------------------------------
# all forward solutions

def _qmul(a, b):
    """Quaternion product of 4-vectors (complex allowed)."""
    a0, av = a[0], a[1:]
    b0, bv = b[0], b[1:]
    return np.concatenate([[a0 * b0 - av @ bv], a0 * bv + b0 * av + np.cross(av, bv)])


def _conj(a):
    return np.concatenate([[a[0]], -a[1:]])


def _leg_form(p, base):
    """The quadratic form (8x8, symmetric) of ``4 g.g + 4 (e p).g - 2 (e p e*).B - 4 (g e*).B +
    (|p|^2 + |B|^2) e.e`` in ``z = (e, g)``, by polarisation of the exact quadratic."""
    pq = np.concatenate([[0.0], p])
    bq = np.concatenate([[0.0], base])

    def form(z):
        e, g = z[:4], z[4:]
        return ((p @ p + base @ base) * (e @ e) + 4 * (g @ g) + 4 * (_qmul(e, pq) @ g)
                - 2 * (_qmul(_qmul(e, pq), _conj(e)) @ bq) - 4 * (_qmul(g, _conj(e)) @ bq))

    eye = np.eye(8)
    q = np.zeros((8, 8))
    for i in range(8):
        q[i, i] = form(eye[i])
    for i in range(8):
        for j in range(i + 1, 8):
            q[i, j] = q[j, i] = 0.5 * (form(eye[i] + eye[j]) - q[i, i] - q[j, j])
    return q


@jit
def _system(Q, D, S, c, P, z, f, jac):
    """F(z; P) and its Jacobian: 6 legs, the Study quadric, the normalisation."""
    dz = D @ z
    ee = z @ dz
    for i in range(6):
        qz = Q[i] @ z
        f[i] = z @ qz - P[i] * ee
        for k in range(8):
            jac[i, k] = 2.0 * (qz[k] - P[i] * dz[k])
    sz = S @ z
    f[6] = z @ sz
    f[7] = c @ z - 1.0
    for k in range(8):
        jac[6, k] = 2.0 * sz[k]
        jac[7, k] = c[k]
    return ee


@jit
def _tangent(Q, D, S, c, P, dP, z, f, jac):
    ee = _system(Q, D, S, c, P, z, f, jac)
    rhs = np.zeros(8, dtype=np.complex128)
    for i in range(6):
        rhs[i] = dP[i] * ee
    return np.linalg.solve(jac, rhs)


@jit
def _track(Q, D, S, c, P0, P1, z0):
    """Track the solution ``z0`` of F(z; P0) = 0 along ``P(s) = P0 + s (P1 - P0)``, s: 0 -> 1.

    RK4 predictor on ``dz/ds = J^-1 (dP/ds . e.e)``, Newton corrector (at most 3 corrections,
    contracting, the first at most 1e-2 |z|: a guard against path jumping), step doubling and
    halving. Returns ``(z, status)``: 0 ok, 1 step underflow, 2 diverged, 3 too many steps."""
    dP = P1 - P0
    z = z0.copy()
    f = np.empty(8, dtype=np.complex128)
    jac = np.empty((8, 8), dtype=np.complex128)
    s = 0.0
    ds = 0.02
    steps = 0
    while s < 1.0:
        steps += 1
        if steps > 20000:
            return z, 3
        if ds < 1e-13:
            return z, 1
        h = min(ds, 1.0 - s)
        k1 = _tangent(Q, D, S, c, P0 + s * dP, dP, z, f, jac)
        k2 = _tangent(Q, D, S, c, P0 + (s + h / 2) * dP, dP, z + h / 2 * k1, f, jac)
        k3 = _tangent(Q, D, S, c, P0 + (s + h / 2) * dP, dP, z + h / 2 * k2, f, jac)
        k4 = _tangent(Q, D, S, c, P0 + (s + h) * dP, dP, z + h * k3, f, jac)
        zp = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        P = P0 + (s + h) * dP
        scale = 1.0 + np.sqrt(np.sum(np.abs(zp) ** 2))
        ok = False
        last = 1e300
        for it in range(4):
            _system(Q, D, S, c, P, zp, f, jac)
            delta = np.linalg.solve(jac, -f)
            size = np.sqrt(np.sum(np.abs(delta) ** 2))
            if (it == 0 and size > 1e-2 * scale) or size > 0.5 * last:
                break
            zp = zp + delta
            last = size
            if size <= 1e-11 * scale:
                ok = True
                break
        if not ok:
            ds = h / 2
            continue
        z = zp
        s = s + h
        if scale > 1e10:
            return z, 2
        if it <= 1:
            ds = min(2 * h, 0.1)
    # polish at the end point
    for it in range(3):
        _system(Q, D, S, c, P1, z, f, jac)
        z = z + np.linalg.solve(jac, -f)
    return z, 0


@dataclass(frozen=True, eq=False)
class ForwardSolutions:
    """Every real forward solution found.

    Attributes
    ----------
    solutions : tuple of ForwardKinematics
        Real poses, each polished by Newton (``residual`` = its largest leg-length error).
    complex_solutions : int
        Solutions of the complexified problem found (40 for a general 6-6 platform).
    complete : bool
        True when all ``expected`` complex solutions were found (then every real one is in
        ``solutions``); False means the monodromy loops stopped finding new ones first.
    loops : int
        Monodromy loops run.
    failed_paths : int
        Paths that did not reach their end (step underflow or divergence).
    wall_time_s : float
    """

    solutions: tuple[ForwardKinematics, ...]
    complex_solutions: int
    complete: bool
    loops: int
    failed_paths: int
    wall_time_s: float
    notes: tuple[str, ...] = field(default=())

    def to_dict(self) -> dict:
        return {"solutions": [{"position": s.position.tolist(), "orientation": s.orientation.tolist(),
                               "residual": s.residual} for s in self.solutions],
                "complex_solutions": self.complex_solutions, "complete": self.complete, "loops": self.loops,
                "failed_paths": self.failed_paths, "wall_time_s": self.wall_time_s, "notes": list(self.notes)}


def _distinct(z, known, tol=1e-6):
    for other in known:
        if np.linalg.norm(z - other) <= tol * (1 + np.linalg.norm(z)):
            return False
    return True


def all_forward_solutions(geometry: StewartGeometry, lengths, *, expected: int = 40, seed: int = 0,
                          max_loops: int = 60, stall_loops: int = 8, tolerance: float = 1e-12) -> ForwardSolutions:
    """All real poses with the given leg lengths (see the module docstring for the method).

    Parameters
    ----------
    geometry : StewartGeometry
    lengths : sequence of 6
        Leg lengths [m].
    expected : int
        Number of complex solutions of the geometry (40 for a general 6-6 platform); the
        monodromy stops when it has found this many.
    seed : int
        Of the random complex start point and loops (results do not depend on it when complete).
    max_loops, stall_loops : int
        Give up after this many loops in total, or in a row without a new solution.
    tolerance : float
        Newton polish of each real solution: leg-length residual [m].

    Returns
    -------
    ForwardSolutions
    """
    start = time.perf_counter()
    target = np.asarray(lengths, dtype=float).reshape(6)
    if np.any(target <= 0):
        raise ModelError("leg lengths must be > 0")
    scale = float(np.max(np.abs(np.vstack([geometry.base, geometry.platform]))) or 1.0)
    base = geometry.base / scale
    plat = geometry.platform / scale
    Q = np.array([_leg_form(plat[i], base[i]) for i in range(6)]).astype(np.complex128)
    D = np.diag([1.0, 1, 1, 1, 0, 0, 0, 0]).astype(np.complex128)
    S = np.zeros((8, 8), dtype=np.complex128)
    S[:4, 4:] = 0.5 * np.eye(4)
    S[4:, :4] = 0.5 * np.eye(4)
    rng = np.random.default_rng(seed)

    def crandn(*shape):
        return rng.standard_normal(shape) + 1j * rng.standard_normal(shape)

    c = crandn(8)
    e = crandn(4)
    g = crandn(4)
    g = g - (e @ g) / (e @ e) * e
    z0 = np.concatenate([e, g])
    z0 = z0 / (c @ z0)
    ee = z0[:4] @ z0[:4]
    P0 = np.array([z0 @ Q[i] @ z0 / ee for i in range(6)])
    typical = float(np.mean(np.abs(P0)))
    known = [z0]
    failed = 0
    loops = 0
    stall = 0
    notes = []
    while len(known) < expected and loops < max_loops and stall < stall_loops:
        loops += 1
        P1 = typical * crandn(6)
        P2 = typical * crandn(6)
        before = len(known)
        for z in list(known):
            z1, st1 = _track(Q, D, S, c, P0, P1, z)
            if st1:
                failed += 1
                continue
            z2, st2 = _track(Q, D, S, c, P1, P2, z1)
            if st2:
                failed += 1
                continue
            z3, st3 = _track(Q, D, S, c, P2, P0, z2)
            if st3:
                failed += 1
                continue
            if _distinct(z3, known):
                known.append(z3)
                if len(known) >= expected:
                    break
        stall = 0 if len(known) > before else stall + 1
    complete = len(known) >= expected
    if not complete:
        notes.append(f"monodromy found {len(known)} of the {expected} complex solutions of a general 6-6 platform "
                     f"in {loops} loops, the last {stall} without a new one: a special geometry (planar, "
                     "symmetric) may have fewer, otherwise real solutions may be missing")
    # parameter homotopy to the target leg lengths (squared, in scaled units)
    P_target = ((target / scale) ** 2).astype(np.complex128)
    reals: list[ForwardKinematics] = []
    for z in known:
        zt, status = _track(Q, D, S, c, P0, P_target, z)
        if status:
            failed += 1
            continue
        k = int(np.argmax(np.abs(zt[:4])))
        w = zt / zt[k]
        if np.max(np.abs(w.imag)) > 1e-6 * np.max(np.abs(w)):
            continue
        w = w.real
        ew, gw = w[:4], w[4:]
        norm2 = ew @ ew
        rot = _quaternion_matrix(ew / np.sqrt(norm2))
        pos = 2 * _qmul(gw, _conj(ew))[1:] / norm2 * scale
        polished = forward_kinematics(geometry, target, pos, rot, tolerance=tolerance)
        if not polished.converged:
            notes.append(f"a real endpoint did not polish below {tolerance:g} m (residual {polished.residual:.3g} m)")
            continue
        if all(np.linalg.norm(polished.position - s.position) + np.linalg.norm(polished.rotation - s.rotation) > 1e-7
               for s in reals):
            reals.append(polished)
    if failed:
        notes.append(f"{failed} path(s) failed to reach their end")
    return ForwardSolutions(tuple(reals), len(known), complete, loops, failed, time.perf_counter() - start, tuple(notes))


def _quaternion_matrix(p):
    e0, e1, e2, e3 = p
    return np.array([
        [e0 * e0 + e1 * e1 - e2 * e2 - e3 * e3, 2 * (e1 * e2 - e0 * e3), 2 * (e1 * e3 + e0 * e2)],
        [2 * (e1 * e2 + e0 * e3), e0 * e0 - e1 * e1 + e2 * e2 - e3 * e3, 2 * (e2 * e3 - e0 * e1)],
        [2 * (e1 * e3 - e0 * e2), 2 * (e2 * e3 + e0 * e1), e0 * e0 - e1 * e1 - e2 * e2 + e3 * e3],
    ])


__all__ = ["StewartGeometry", "InverseKinematics", "ForwardKinematics", "ForwardSolutions", "inverse_kinematics",
           "forward_kinematics", "all_forward_solutions", "SingularConfigurationWarning"]
