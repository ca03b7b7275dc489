r"""A multibody system and its assembled model: coordinates, constraints, consistent initial state.

:class:`MultibodySystem` holds the items (plain parameters); :meth:`MultibodySystem.assemble`
checks them and returns a :class:`Model`: the compiled tables, the names of every row and
signal, and the consistent initial state (positions, velocities and accelerations projected
onto the constraints, Lagrange multipliers from the acceleration-level equations).

Equations (Haug 1989, ch. 11; Euler parameters ``p`` per body with ``p.p = 1`` as a constraint):

.. math::

    M(q)\,\ddot q + \Phi_q^T \lambda = Q(q, \dot q, t), \qquad \Phi(q, t) = 0,

with the acceleration-level form ``Phi_q qdd = gamma`` and the velocity level
``Phi_q qd = nu = -Phi_t``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import ModelError
from . import _kernel as K
from .elements import (
    GROUND, AppliedForce, AppliedTorque, Body, Bushing, Cylindrical, Driver, Fixed, Joint, JointForce, Prismatic,
    Revolute, Spherical, SpringDamper, Tolerances, Universal, as_motion,
)
from .rotation import matrix_from_xyz, parameters_from_matrix

_INT = np.int64


@dataclass(frozen=True, eq=False)
class MultibodySystem:
    """Bodies, joints, drivers and force elements under a uniform gravity field.

    Parameters
    ----------
    bodies : sequence of Body
    joints : sequence of Joint
    drivers : sequence of Driver
    forces : sequence of SpringDamper, Bushing, AppliedForce, AppliedTorque, JointForce
    gravity : sequence of 3
        [m/s^2], default ``(0, 0, -9.81)``.
    name : str
    """

    bodies: tuple[Body, ...]
    joints: tuple[Joint, ...] = ()
    drivers: tuple[Driver, ...] = ()
    forces: tuple[Any, ...] = ()
    gravity: Any = (0.0, 0.0, -9.81)
    name: str = "multibody"

    def __post_init__(self) -> None:
        for attr in ("bodies", "joints", "drivers", "forces"):
            object.__setattr__(self, attr, tuple(getattr(self, attr)))
        gravity = np.asarray(self.gravity, dtype=float)
        if gravity.shape != (3,) or not np.all(np.isfinite(gravity)):
            raise ModelError(f"gravity must be three finite numbers, got {self.gravity!r}")
        object.__setattr__(self, "gravity", tuple(float(x) for x in gravity))
        problems = []
        names = [b.name for b in self.bodies]
        for name in sorted({n for n in names if names.count(n) > 1}):
            problems.append(f"body name {name!r} is used {names.count(name)} times")
        if not self.bodies:
            problems.append("a multibody system needs at least one body")
        known = set(names) | {GROUND}
        joint_names = [j.name for j in self.joints]
        for name in sorted({n for n in joint_names if joint_names.count(n) > 1}):
            problems.append(f"joint name {name!r} is used {joint_names.count(name)} times")
        for joint in self.joints:
            for body in (joint.body1, joint.body2):
                if body not in known:
                    problems.append(f"joint {joint.name!r}: unknown body {body!r} (bodies: {', '.join(sorted(known))})")
        joints = {j.name: j for j in self.joints}
        driven = set()
        for driver in self.drivers:
            joint = joints.get(driver.joint)
            if joint is None:
                problems.append(f"driver {driver.name!r}: unknown joint {driver.joint!r}")
                continue
            if not joint.coordinates:
                problems.append(f"driver {driver.name!r}: a {joint.kind} joint has no coordinate to drive "
                                "(drive a revolute, prismatic or cylindrical joint)")
                continue
            coordinate = driver.coordinate or joint.coordinates[0]
            if coordinate not in joint.coordinates:
                problems.append(f"driver {driver.name!r}: joint {joint.name!r} has coordinates "
                                f"{', '.join(joint.coordinates)}, not {coordinate!r}")
            if (joint.name, coordinate) in driven:
                problems.append(f"driver {driver.name!r}: the {coordinate} of joint {joint.name!r} is driven twice")
            driven.add((joint.name, coordinate))
        force_names = [f.name for f in self.forces]
        for name in sorted({n for n in force_names if force_names.count(n) > 1}):
            problems.append(f"force element name {name!r} is used {force_names.count(name)} times")
        for force in self.forces:
            if isinstance(force, (SpringDamper, Bushing)):
                bodies = (force.body1, force.body2)
            elif isinstance(force, (AppliedForce, AppliedTorque)):
                bodies = (force.body,)
            elif isinstance(force, JointForce):
                joint = joints.get(force.joint)
                bodies = ()
                if joint is None:
                    problems.append(f"joint force {force.name!r}: unknown joint {force.joint!r}")
                elif not joint.coordinates or (force.coordinate or joint.coordinates[0]) not in joint.coordinates:
                    problems.append(f"joint force {force.name!r}: joint {joint.name!r} ({joint.kind}) has no "
                                    f"{force.coordinate or 'coordinate'} to act along")
            else:
                problems.append(f"unknown force element {force!r}")
                continue
            for body in bodies:
                if body not in known or (body == GROUND and isinstance(force, (AppliedForce, AppliedTorque))):
                    problems.append(f"{type(force).__name__} {force.name!r}: unknown body {body!r}")
        if problems:
            raise ModelError(f"multibody system {self.name!r}:\n  " + "\n  ".join(problems))

    def assemble(self, tolerances: Tolerances = Tolerances()) -> "Model":
        """Check the initial configuration and return the assembled :class:`Model`.

        Raises
        ------
        ModelError
            When the initial configuration violates a constraint by more than
            ``tolerances.assembly`` (naming the joints and the violation), or when the
            constraint equations are redundant (rank report naming the joints involved).
        """
        return Model(self, tolerances)


@dataclass(frozen=True)
class State:
    """A state of the model: time, coordinates, velocities, accelerations, multipliers.

    ``q`` and its derivatives hold per body ``(x, y, z, e0, e1, e2, e3)``; ``lam`` the joint
    rows, the driver rows and one normalisation row per body (see :attr:`Model.row_owner`).
    """

    t: float
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    lam: np.ndarray


@dataclass(frozen=True)
class _Signal:
    """One sampled scalar signal: a motion (value, rate, acceleration) or a component of a
    callable vector."""

    source: Any
    component: int = -1  # -1: a motion; else the component of a vector callable / 3-tuple

    def sample(self, times: np.ndarray) -> np.ndarray:
        out = np.zeros((times.size, 3))
        if self.component < 0:
            value, rate, acc = self.source.sample(times)
            out[:, 0] = value  # numpy broadcasts a scalar (a constant motion) over the times
            out[:, 1] = rate
            out[:, 2] = acc
        else:
            out[:, 0] = [float(np.asarray(self.source(float(t)), dtype=float).reshape(-1)[self.component]) for t in times]
        return out


class Model:
    """An assembled multibody system (built by :meth:`MultibodySystem.assemble`).

    Attributes
    ----------
    system : MultibodySystem
    n : int
        Number of coordinates (7 per body).
    m : int
        Number of constraint equations (joints, drivers, one normalisation per body).
    row_owner : tuple of str
        What each constraint row belongs to (joint or driver name, or ``"<body>:norm"``).
    input_names : tuple of str
        The external inputs (``JointForce(external=True)``), in the order of ``u``.
    initial : State
        The consistent initial state at t = 0.
    """

    def __init__(self, system: MultibodySystem, tolerances: Tolerances):
        self.system = system
        self.tolerances = tolerances
        self.body_names = tuple(b.name for b in system.bodies)
        self.body_index = {name: i for i, name in enumerate(self.body_names)}
        nb = len(self.body_names)
        self.nb = nb
        self.n = 7 * nb
        self._r0 = np.array([b.position for b in system.bodies], dtype=float)
        self._a0 = np.array([matrix_from_xyz(b.orientation) for b in system.bodies])
        self.joints = {j.name: j for j in system.joints}
        self._build()
        self.initial = self._initial_state()

    # ------------------------------------------------------------------ geometry helpers
    def _index(self, body: str) -> int:
        return self.nb if body == GROUND else self.body_index[body]

    def _local_point(self, body: str, point) -> np.ndarray:
        if body == GROUND:
            return np.asarray(point, dtype=float)
        b = self.body_index[body]
        return self._a0[b].T @ (np.asarray(point, dtype=float) - self._r0[b])

    def _local_dir(self, body: str, direction) -> np.ndarray:
        if body == GROUND:
            return np.asarray(direction, dtype=float)
        return self._a0[self.body_index[body]].T @ np.asarray(direction, dtype=float)

    # ------------------------------------------------------------------ assembly
    def _joint_primitives(self, joint: Joint) -> list[tuple]:
        """(kind, [(body, local vector) x slots]) of a joint's equations, bodies 1 then 2."""
        b1, b2 = joint.body1, joint.body2
        P = joint.point
        frame = joint.frame()
        f, g, a = frame[:, 0], frame[:, 1], frame[:, 2]
        pt1 = (b1, self._local_point(b1, P))
        pt2 = (b2, self._local_point(b2, P))

        def d1(body, v):
            return (body, self._local_dir(body, v))

        sphere = (K.SPHERE, [pt1, pt2])
        if isinstance(joint, Universal):
            return [sphere, (K.DOT1, [d1(b1, joint.axis1), d1(b2, joint.axis2)])]
        if isinstance(joint, Revolute):
            return [sphere, (K.DOT1, [d1(b1, a), d1(b2, f)]), (K.DOT1, [d1(b1, a), d1(b2, g)])]
        if isinstance(joint, (Cylindrical, Prismatic)):
            rows = [(K.DOT1, [d1(b1, a), d1(b2, f)]), (K.DOT1, [d1(b1, a), d1(b2, g)]),
                    (K.DOT2, [d1(b1, f), pt1, pt2]), (K.DOT2, [d1(b1, g), pt1, pt2])]
            if isinstance(joint, Prismatic):
                rows.append((K.DOT1, [d1(b1, f), d1(b2, g)]))
            return rows
        if isinstance(joint, Fixed):
            return [sphere, (K.DOT1, [d1(b1, a), d1(b2, f)]), (K.DOT1, [d1(b1, a), d1(b2, g)]),
                    (K.DOT1, [d1(b1, f), d1(b2, g)])]
        if isinstance(joint, Spherical):
            return [sphere]
        raise ModelError(f"joint {joint.name!r}: unknown joint type {type(joint).__name__}")

    def _coordinate_primitive(self, joint: Joint, coordinate: str) -> tuple:
        frame = joint.frame()
        f, g, a = frame[:, 0], frame[:, 1], frame[:, 2]
        b1, b2 = joint.body1, joint.body2
        if coordinate == "translation":
            return (K.DOT2, [(b1, self._local_dir(b1, a)), (b1, self._local_point(b1, joint.point)),
                             (b2, self._local_point(b2, joint.point))])
        return (K.ANGLE, [(b1, self._local_dir(b1, f)), (b1, self._local_dir(b1, g)), (b2, self._local_dir(b2, f))])

    def _add_signal(self, signal: _Signal) -> int:
        self._signals.append(signal)
        return len(self._signals) - 1

    def _build(self) -> None:
        system = self.system
        self._signals: list[_Signal] = []
        prims: list[tuple] = []  # (kind, slots, target, signal)
        self.row_owner: list[str] = []
        self.joint_rows: dict[str, tuple[int, int]] = {}
        self.driver_rows: dict[str, tuple[int, int]] = {}
        row = 0
        self.joint_primitives: dict[str, tuple[int, int]] = {}
        for joint in system.joints:
            start = row
            first = len(prims)
            for kind, slots in self._joint_primitives(joint):
                prims.append((kind, slots, 0.0, -1, row))
                row += K.ROWS[kind]
            self.joint_rows[joint.name] = (start, row)
            self.joint_primitives[joint.name] = (first, len(prims))
            self.row_owner += [joint.name] * (row - start)
        # joint coordinates (outputs and joint forces): one per (joint, coordinate)
        coords: list[tuple] = []
        self.coordinate_index: dict[tuple[str, str], int] = {}
        for joint in system.joints:
            for coordinate in joint.coordinates:
                self.coordinate_index[(joint.name, coordinate)] = len(coords)
                coords.append(self._coordinate_primitive(joint, coordinate))
        self.driver_coordinate: dict[str, tuple[str, str]] = {}
        for driver in system.drivers:
            joint = self.joints[driver.joint]
            coordinate = driver.coordinate or joint.coordinates[0]
            kind, slots = self._coordinate_primitive(joint, coordinate)
            prims.append((kind, slots, 0.0, self._add_signal(_Signal(driver.motion)), row))
            self.driver_rows[driver.name] = (row, row + 1)
            self.driver_coordinate[driver.name] = (joint.name, coordinate)
            self.row_owner.append(f"{driver.name} (driver)")
            row += 1
        self.mj = row
        self.row_owner += [f"{name}:norm" for name in self.body_names]
        self.row_owner = tuple(self.row_owner)
        self.m = self.mj + self.nb

        def prim_arrays(items):
            count = len(items)
            pk = np.zeros(count, _INT)
            pi = np.zeros(count, _INT)
            pj = np.zeros(count, _INT)
            pb = np.full((count, 4), self.nb, _INT)
            pv = np.zeros((count, 4, 3))
            for k, item in enumerate(items):
                kind, slots = item[0], item[1]
                pk[k] = kind
                for s, (body, vec) in enumerate(slots):
                    pb[k, s] = self._index(body)
                    pv[k, s] = vec
                pi[k] = pb[k, 0]
                pj[k] = pb[k, 1] if kind in (K.SPHERE, K.DOT1) else pb[k, 2]
            return pk, pi, pj, pb, pv

        pk, pi, pj, pb, pv = prim_arrays(prims)
        prow = np.array([p[4] for p in prims], _INT)
        ppar = np.array([p[2] for p in prims], float)
        psig = np.array([p[3] for p in prims], _INT)
        ck, ci, cj, cb, cv = prim_arrays(coords)

        # force elements
        tb, tp, tpar, bb, bp, bf, bpar = [], [], [], [], [], [], []
        fb, fp, fval, fsig, qb, qval, qsig = [], [], [], [], [], [], []
        jc, jin, jfs, jk, jd, jrs = [], [], [], [], [], []
        self.input_names: list[str] = []
        self.spring_index: dict[str, int] = {}
        self.jforce_index: dict[str, int] = {}
        for force in system.forces:
            if isinstance(force, SpringDamper):
                p1 = self._local_point(force.body1, force.point1)
                p2 = self._local_point(force.body2, force.point2)
                length0 = float(np.linalg.norm(np.subtract(force.point2, force.point1)))
                self.spring_index[force.name] = len(tb)
                tb.append((self._index(force.body1), self._index(force.body2)))
                tp.append((p1, p2))
                tpar.append((force.stiffness, force.damping, length0 if force.length is None else force.length,
                             force.preload))
            elif isinstance(force, Bushing):
                bb.append((self._index(force.body1), self._index(force.body2)))
                bp.append((self._local_point(force.body1, force.point), self._local_point(force.body2, force.point)))
                frame = np.array(force.frame)
                bf.append((self._local_frame(force.body1, frame), self._local_frame(force.body2, frame)))
                bpar.append(tuple(force.stiffness) + tuple(force.damping) + tuple(force.rotational_stiffness)
                            + tuple(force.rotational_damping))
            elif isinstance(force, AppliedForce):
                b = self.body_index[force.body]
                point = self._r0[b] if force.point is None else force.point
                fb.append(b)
                fp.append(self._local_point(force.body, point))
                value, signals = self._vector_signals(force.force)
                fval.append(value)
                fsig.append(signals)
            elif isinstance(force, AppliedTorque):
                qb.append(self.body_index[force.body])
                value, signals = self._vector_signals(force.torque)
                qval.append(value)
                qsig.append(signals)
            elif isinstance(force, JointForce):
                joint = self.joints[force.joint]
                coordinate = force.coordinate or joint.coordinates[0]
                self.jforce_index[force.name] = len(jc)
                jc.append(self.coordinate_index[(joint.name, coordinate)])
                if force.external:
                    jin.append(len(self.input_names))
                    self.input_names.append(force.name)
                else:
                    jin.append(-1)
                if callable(force.value):
                    jfs.append(self._add_signal(_Signal(_ScalarCallable(force.value))))
                elif force.value != 0.0:
                    jfs.append(self._add_signal(_Signal(_ConstantMotion(force.value))))
                else:
                    jfs.append(-1)
                jk.append(float(force.stiffness))
                jd.append(float(force.damping))
                jrs.append(-1 if force.reference is None else self._add_signal(_Signal(force.reference)))
        self.input_names = tuple(self.input_names)

        def arr(values, shape, dtype=float):
            return np.array(values, dtype=dtype).reshape(shape)

        nt, nbu, nf, nq, njf = len(tb), len(bb), len(fb), len(qb), len(jc)
        inertia = np.array([b.inertia_matrix for b in system.bodies])
        self.tables = K.Tables(
            mass=np.array([b.mass for b in system.bodies], float), jbody=inertia,
            gravity=np.array(system.gravity, float),
            pk=pk, pi=pi, pj=pj, pb=pb, pv=pv, prow=prow, ppar=ppar, psig=psig,
            ck=ck, ci=ci, cj=cj, cb=cb, cv=cv, cpar=np.zeros(len(coords)),
            tb=arr(tb, (nt, 2), _INT), tp=arr(tp, (nt, 2, 3)), tpar=arr(tpar, (nt, 4)),
            bb=arr(bb, (nbu, 2), _INT), bp=arr(bp, (nbu, 2, 3)), bf=arr(bf, (nbu, 2, 3, 3)), bpar=arr(bpar, (nbu, 12)),
            fb=arr(fb, (nf,), _INT), fp=arr(fp, (nf, 3)), fval=arr(fval, (nf, 3)), fsig=arr(fsig, (nf, 3), _INT),
            qb=arr(qb, (nq,), _INT), qval=arr(qval, (nq, 3)), qsig=arr(qsig, (nq, 3), _INT),
            jc=arr(jc, (njf,), _INT), jin=arr(jin, (njf,), _INT), jfs=arr(jfs, (njf,), _INT),
            jk=arr(jk, (njf,)), jd=arr(jd, (njf,)), jrs=arr(jrs, (njf,), _INT),
        )
        self.work = K.workspace(self.tables)
        self.nsig = len(self._signals)

    def _local_frame(self, body: str, frame: np.ndarray) -> np.ndarray:
        if body == GROUND:
            return frame
        return self._a0[self.body_index[body]].T @ frame

    def _vector_signals(self, value) -> tuple[tuple, tuple]:
        if callable(value):
            return (0.0, 0.0, 0.0), tuple(self._add_signal(_Signal(value, c)) for c in range(3))
        return tuple(value), (-1, -1, -1)

    # ------------------------------------------------------------------ evaluation
    def sample_signals(self, times) -> np.ndarray:
        """``(len(times), nsig, 3)``: value, rate, acceleration of every time signal."""
        times = np.atleast_1d(np.asarray(times, dtype=float))
        out = np.zeros((times.size, max(self.nsig, 1), 3))
        for k, signal in enumerate(self._signals):
            out[:, k, :] = signal.sample(times)
        return out

    def _inputs(self, u) -> np.ndarray:
        if u is None:
            return np.zeros(max(len(self.input_names), 1))
        u = np.asarray(u, dtype=float).reshape(-1)
        if u.size != len(self.input_names):
            raise ModelError(f"expected {len(self.input_names)} inputs ({', '.join(self.input_names)}), got {u.size}")
        return u if u.size else np.zeros(1)

    def evaluate(self, q, v, t: float, u=None, *, gamma: bool = True):
        """Evaluate at (q, v, t) and return a dict with ``phi`` (m), ``jacobian`` (m x n),
        ``gamma`` (m), ``nu`` (m, ``-Phi_t``), ``mass`` (n x n), ``forces`` (n: Q), and the
        workspace arrays (body positions, rotations, angular velocities)."""
        q = np.ascontiguousarray(q, dtype=float)
        v = np.ascontiguousarray(v, dtype=float)
        sig = self.sample_signals([t])[0]
        uu = self._inputs(u)
        w = self.work
        T = self.tables
        K.evaluate(T, w, q, v, sig, uu, gamma)
        phi = np.empty(self.m)
        K.all_constraints(T, w, q, phi)
        gam = np.empty(self.m)
        K.all_gamma(T, w, v, gam)
        nu = np.zeros(self.m)
        if self.mj:
            K.constraint_rate(T, w.V, w.W, sig, w.jac, nu[: self.mj])
        big = np.zeros((self.n + self.m, self.n + self.m))
        K.saddle_matrix(T, w, q, big, 1.0)
        # Q = -(Phi_q^T 0 - Q) from the residual with zero multipliers
        negq = np.empty(self.n)
        K.force_residual(T, w, q, np.zeros(self.m), negq)
        return {
            "phi": phi, "jacobian": big[self.n:, : self.n].copy(), "gamma": gam, "nu": nu,
            "mass": big[: self.n, : self.n].copy(), "saddle": big, "forces": -negq,
            "R": w.R[: self.nb].copy(), "A": w.A[: self.nb].copy(), "W": w.W[: self.nb].copy(),
            "jforce": w.jforce.copy(),
        }

    def solve_accelerations(self, q, v, t: float, u=None) -> tuple[np.ndarray, np.ndarray]:
        """Accelerations and multipliers of the index-1 problem
        ``[[M, Phi_q^T], [Phi_q, 0]] [a; lambda] = [Q; gamma]`` at (q, v, t)."""
        e = self.evaluate(q, v, t, u)
        rhs = np.concatenate([e["forces"], e["gamma"]])
        x = _solve(e["saddle"], rhs, self, "acceleration")
        return x[: self.n], x[self.n:]

    # ------------------------------------------------------------------ initial conditions
    def coordinates_from_poses(self, positions, rotations) -> np.ndarray:
        q = np.zeros(self.n)
        for b in range(self.nb):
            q[7 * b: 7 * b + 3] = positions[b]
            q[7 * b + 3: 7 * b + 7] = parameters_from_matrix(rotations[b])
        return q

    def _initial_state(self) -> State:
        q = self.coordinates_from_poses(self._r0, self._a0)
        v = np.zeros(self.n)
        for b, body in enumerate(self.system.bodies):
            v[7 * b: 7 * b + 3] = body.velocity
            p = q[7 * b + 3: 7 * b + 7]
            e0, e1, e2, e3 = p
            E = np.array([[-e1, e0, -e3, e2], [-e2, e3, e0, -e1], [-e3, -e2, e1, e0]])
            v[7 * b + 3: 7 * b + 7] = 0.5 * E.T @ np.asarray(body.angular_velocity)
        e = self.evaluate(q, v, 0.0)
        self._check_violation(e["phi"])
        self._check_rank(e["jacobian"])
        q = self.project_positions(q, 0.0)
        v = self.project_velocities(q, v, 0.0)
        a, lam = self.solve_accelerations(q, v, 0.0)
        return State(0.0, q, v, a, lam)

    def _check_violation(self, phi: np.ndarray) -> None:
        worst: dict[str, float] = {}
        for row, value in enumerate(phi[: self.mj]):
            if abs(value) > self.tolerances.assembly:
                owner = self.row_owner[row]
                worst[owner] = max(worst.get(owner, 0.0), abs(value))
        if worst:
            lines = [f"{owner}: violated by {value:.3g} (m, or rad / 1 for orientation equations)" for owner, value in worst.items()]
            raise ModelError(f"the initial configuration of {self.system.name!r} violates its constraints by more "
                             f"than the assembly tolerance {self.tolerances.assembly:g}:\n  " + "\n  ".join(lines))

    def _check_rank(self, jac: np.ndarray) -> None:
        if self.m == 0:
            return
        u, s, _ = np.linalg.svd(jac, full_matrices=True)
        tol = max(jac.shape) * np.finfo(float).eps * (s[0] if s.size else 1.0) * 1e3
        rank = int(np.sum(s > tol))
        if rank == self.m:
            return
        null = u[:, rank:]
        weight = np.sqrt(np.sum(null**2, axis=1))
        owners = []
        for row in np.argsort(-weight):
            if weight[row] < 1e-6:
                break
            owner = self.row_owner[row]
            if owner not in owners:
                owners.append(owner)
        raise ModelError(
            f"the constraints of {self.system.name!r} are redundant or singular: the Jacobian has rank {rank} "
            f"for {self.m} equations ({self.m - rank} dependent; {self.n - rank} degrees of freedom would remain); "
            f"the dependent equations involve: {', '.join(owners)}. Replace a joint by one with fewer equations "
            "(e.g. a spherical or universal joint) or remove a driver."
        )

    def project_positions(self, q, t: float, *, iterations: int = 50) -> np.ndarray:
        """Nearest (least-squares) configuration with ``Phi(q, t) = 0`` by Gauss-Newton."""
        q = np.array(q, dtype=float)
        for _ in range(iterations):
            e = self.evaluate(q, np.zeros(self.n), t, gamma=False)
            phi = e["phi"]
            if np.max(np.abs(phi), initial=0.0) <= 1e-14:
                return q
            dq = np.linalg.lstsq(e["jacobian"], -phi, rcond=None)[0]
            q += dq
            if np.max(np.abs(dq)) < 1e-15:
                return q
        e = self.evaluate(q, np.zeros(self.n), t, gamma=False)
        if np.max(np.abs(e["phi"]), initial=0.0) > 1e-10:
            raise ModelError(f"{self.system.name!r}: the constraints cannot be satisfied near the initial "
                             f"configuration (residual {np.max(np.abs(e['phi'])):.3g} after {iterations} iterations)")
        return q

    def project_velocities(self, q, v, t: float) -> np.ndarray:
        """The velocities closest to ``v`` in the kinetic-energy norm with ``Phi_q v = nu``:
        ``[[M, Phi_q^T], [Phi_q, 0]] [v; mu] = [M v_given; nu]``."""
        e = self.evaluate(q, v, t, gamma=False)
        rhs = np.concatenate([e["mass"] @ v, e["nu"]])
        return _solve(e["saddle"], rhs, self, "velocity")[: self.n]

    def force_scale(self, state: State) -> float:
        """A force magnitude of the system (for the Newton tolerance): the largest of the applied
        forces, constraint forces and body weights [N]."""
        e = self.evaluate(state.q, state.v, state.t)
        weights = np.asarray(self.tables.mass) * max(np.linalg.norm(self.tables.gravity), 1.0)
        return float(max(np.max(np.abs(e["forces"])), np.max(np.abs(e["jacobian"].T @ state.lam)), np.max(weights)))


class _ScalarCallable:
    def __init__(self, function):
        self.function = function

    def sample(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        value = np.array([float(self.function(float(x))) for x in t])
        return value, np.zeros_like(value), np.zeros_like(value)


@dataclass(frozen=True)
class _ConstantMotion:
    value: float

    def sample(self, t):
        z = np.zeros(np.shape(t))
        return z + self.value, z, z.copy()


def _solve(matrix: np.ndarray, rhs: np.ndarray, model: Model, what: str) -> np.ndarray:
    try:
        x = np.linalg.solve(matrix, rhs)
    except np.linalg.LinAlgError:
        raise ModelError(f"{model.system.name!r}: the {what}-level equations are singular (a body without "
                         "inertia in a free direction, or redundant constraints)") from None
    if not np.all(np.isfinite(x)):
        raise ModelError(f"{model.system.name!r}: the {what}-level equations have no finite solution")
    return x
