r"""The 6-6 Stewart platform as a multibody system (El-Badawy & Youssef 2013, seed 002).

13 rigid bodies: the platform and, per leg ``i``, a lower body ``leg<i>_lower`` at the base and an
upper body ``leg<i>_upper`` at the platform, centres of mass at their middles on the leg axis,
joined by a prismatic joint ``leg<i>`` along the leg; joint ``lower<i>`` (spherical, or universal)
between the ground and the lower body at the base point, joint ``upper<i>`` (spherical) between the
upper body and the **platform** (so its reaction is the force on the platform). With prescribed
strokes the legs carry driving constraints (the seed's 66 kinematic + 6 driving constraints on
78 coordinates; mechsim adds one Euler-parameter normalisation per body).

Joint circles: a point at angle ``theta`` on a circle of radius ``r`` around the ``up`` axis is
``r (cos theta e1 + sin theta (up x e1))`` with ``e1`` the first horizontal axis (x for
``up = z`` and ``up = y``, y for ``up = x``): for ``up = y`` that is ``(r cos theta, h, -r sin theta)``
-- counter-clockwise about ``up``. The base circle lies in the plane through the origin, the
platform circle ``height`` above it at the initial pose (platform level unless an orientation is
given). The platform's centre of mass is its frame origin, the centre of its joint circle.

Signals added to those of every multibody simulation (:meth:`StewartPlatform.signals`):
``leg<i>:length`` [m] (base joint point to platform joint point), ``leg<i>:force`` [N] (axial force
of the actuator: the driving constraint's force, or the leg spring's, or the external input;
**positive in tension**).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..errors import ModelError
from .elements import Body, Driver, JointForce, Prismatic, Spherical, Universal, as_motion
from .kinematics import StewartGeometry, inverse_kinematics
from .results import MultibodyResult, Signal
from .rotation import matrix_from_parameters, matrix_from_xyz, xyz_rate_matrix
from .system import MultibodySystem

_AXES = {"x": np.array([1.0, 0, 0]), "y": np.array([0, 1.0, 0]), "z": np.array([0, 0, 1.0])}
_FIRST = {"z": "x", "y": "x", "x": "y"}


def circle_points(radius: float, angles, up: str = "z", height: float = 0.0) -> np.ndarray:
    """Six points on a circle around ``up`` (angles [rad], counter-clockwise from the first
    horizontal axis), ``height`` along ``up``."""
    if up not in _AXES:
        raise ModelError(f"up must be one of x, y, z, got {up!r}")
    angles = np.asarray(angles, dtype=float)
    if angles.shape != (6,):
        raise ModelError(f"six joint angles are needed, got {angles.size}")
    e1 = _AXES[_FIRST[up]]
    e2 = np.cross(_AXES[up], e1)
    return radius * (np.cos(angles)[:, None] * e1 + np.sin(angles)[:, None] * e2) + height * _AXES[up]


@dataclass(frozen=True)
class LegPart:
    """One body of a leg: mass [kg] and either a uniform solid cylinder (``radius``, ``length``
    [m]) or ``inertia`` (transverse, transverse, axial principal values about its centre of mass
    [kg m^2])."""

    mass: float
    radius: float | None = None
    length: float | None = None
    inertia: Any = None

    def principal(self) -> tuple[float, float]:
        """(transverse, axial) principal inertia [kg m^2]."""
        if self.inertia is not None:
            values = np.asarray(self.inertia, dtype=float).reshape(-1)
            if values.shape != (3,) or abs(values[0] - values[1]) > 1e-12 * max(abs(values[0]), 1e-300):
                raise ModelError("leg inertia must be (transverse, transverse, axial) with equal transverse values")
            return float(values[0]), float(values[2])
        if self.radius is None or self.length is None:
            raise ModelError("a leg part needs radius and length (uniform cylinder) or inertia")
        return (self.mass * (3 * self.radius**2 + self.length**2) / 12, self.mass * self.radius**2 / 2)


@dataclass(frozen=True)
class PoseMotion:
    """A platform pose trajectory: six motions (``.sample(t) -> (value, rate, acceleration)``)
    added to the initial pose: ``x, y, z`` [m] of the centre of mass and the fixed-axis X-Y-Z
    angles ``rx, ry, rz`` [rad]. ``None`` holds a component."""

    x: Any = None
    y: Any = None
    z: Any = None
    rx: Any = None
    ry: Any = None
    rz: Any = None

    def sample(self, t):
        """``(pose, rate, acceleration)``, each ``(len(t), 6)``."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = np.zeros((3, t.size, 6))
        for k, name in enumerate(("x", "y", "z", "rx", "ry", "rz")):
            motion = getattr(self, name)
            if motion is not None:
                value, rate, acc = as_motion(motion).sample(t)
                out[0, :, k] = value
                out[1, :, k] = rate
                out[2, :, k] = acc
        return out[0], out[1], out[2]


class _LegStroke:
    """Stroke of leg i from a pose trajectory by inverse kinematics (value, rate, acceleration):
    ``L = |l|``, ``dL = u.(v + w x s)``, ``ddL = u.(a + dw x s + w x (w x s)) + (|dl|^2 - dL^2)/L``
    with ``s = A p_i`` and ``w``, ``dw`` from the fixed-axis angle rates."""

    def __init__(self, platform: "StewartPlatform", pose: PoseMotion, leg: int):
        self.platform = platform
        self.pose = pose
        self.leg = leg
        self.length0 = platform.initial_lengths()[leg]

    def sample(self, t):
        value, rate, acc = self.pose.sample(t)
        p = self.platform
        base = p.geometry.base[self.leg]
        local = p.geometry.platform[self.leg]
        r = np.asarray(p.position) + value[:, :3]
        ang = np.asarray(p.orientation, dtype=float) + value[:, 3:]
        cx, sx = np.cos(ang[:, 0]), np.sin(ang[:, 0])
        cy, sy = np.cos(ang[:, 1]), np.sin(ang[:, 1])
        cz, sz = np.cos(ang[:, 2]), np.sin(ang[:, 2])
        # A = Rz Ry Rx, row by row, for every instant
        a = np.empty((ang.shape[0], 3, 3))
        a[:, 0] = np.column_stack([cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx])
        a[:, 1] = np.column_stack([sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx])
        a[:, 2] = np.column_stack([-sy, cy * sx, cy * cx])
        # the columns of T (omega = T d(rx, ry, rz)/dt): ex = Rz Ry e_x, ey = Rz e_y, ez = e_z
        zero = np.zeros_like(cz)
        ex = np.column_stack([cz * cy, sz * cy, -sy])
        ey = np.column_stack([-sz, cz, zero])
        ez = np.column_stack([zero, zero, zero + 1.0])
        w = ex * rate[:, 3:4] + ey * rate[:, 4:5] + ez * rate[:, 5:6]
        # d/dt of the columns of T: ex' = (rz' ez + ry' ey) x ex, ey' = rz' ez x ey
        ex_dot = np.cross(rate[:, 5:6] * ez + rate[:, 4:5] * ey, ex)
        ey_dot = np.cross(rate[:, 5:6] * ez, ey)
        dw = ex * acc[:, 3:4] + ey * acc[:, 4:5] + ez * acc[:, 5:6] + rate[:, 3:4] * ex_dot + rate[:, 4:5] * ey_dot
        s = a @ local
        leg = r + s - base
        length = np.linalg.norm(leg, axis=1)
        u = leg / length[:, None]
        dl = rate[:, :3] + np.cross(w, s)
        ldot = np.einsum("ki,ki->k", u, dl)
        ddl = acc[:, :3] + np.cross(dw, s) + np.cross(w, np.cross(w, s))
        lddot = np.einsum("ki,ki->k", u, ddl) + (np.einsum("ki,ki->k", dl, dl) - ldot**2) / length
        return length - self.length0, ldot, lddot


@dataclass(frozen=True, eq=False)
class StewartPlatform:
    """A 6-6 Stewart platform with two-body legs.

    Parameters
    ----------
    geometry : StewartGeometry
        Base points (global) and platform points (platform frame, about its centre of mass).
    platform_mass : float
        [kg]
    platform_inertia : sequence of 3 or 3x3
        About the centre of mass, platform frame [kg m^2].
    position : sequence of 3
        Platform centre of mass at t = 0 [m].
    orientation : sequence of 3
        Platform fixed-axis X-Y-Z angles at t = 0 [rad].
    lower, upper : LegPart
        The leg bodies (lower at the base).
    base_joint : {"spherical", "universal"}
        Universal joints lock each leg's spin about its own axis.
    leg_stiffness, leg_damping : float, optional
        Compliant legs: instead of a driving constraint, a spring-damper along each prismatic
        joint pulls the stroke towards the prescribed one (``JointForce`` named ``leg<i>_spring``).
    actuators : bool
        Add an external force input ``leg<i>_actuator`` along each leg (positive extending),
        for coupling drive trains; then strokes may be None.
    gravity : sequence of 3
    up : {"x", "y", "z"}
        Only used by :meth:`from_circles`; kept for the record.
    """

    geometry: StewartGeometry
    platform_mass: float
    platform_inertia: Any
    position: Any
    orientation: Any = (0.0, 0.0, 0.0)
    lower: LegPart = LegPart(0.3, 0.015, 0.25)
    upper: LegPart = LegPart(0.2, 0.010, 0.25)
    base_joint: str = "spherical"
    leg_stiffness: float | None = None
    leg_damping: float = 0.0
    actuators: bool = False
    gravity: Any = (0.0, 0.0, -9.81)
    up: str = "z"
    name: str = "stewart"

    def __post_init__(self) -> None:
        if self.base_joint not in ("spherical", "universal"):
            raise ModelError(f"base_joint must be 'spherical' or 'universal', got {self.base_joint!r}")
        if self.up not in _AXES:
            raise ModelError(f"up must be one of x, y, z, got {self.up!r}")
        object.__setattr__(self, "position", tuple(float(x) for x in np.asarray(self.position, dtype=float).reshape(3)))
        object.__setattr__(self, "orientation", tuple(float(x) for x in np.asarray(self.orientation, dtype=float).reshape(3)))

    @classmethod
    def from_circles(cls, *, base_radius: float, base_angles, platform_radius: float, platform_angles,
                     height: float, up: str = "z", gravity=None, position=None, orientation=(0.0, 0.0, 0.0),
                     **parameters) -> "StewartPlatform":
        """The shorthand of the case file: joint circles (angles [rad]) around ``up``; the
        platform joint plane ``height`` above the base joint plane; gravity ``-9.81`` along
        ``up`` unless given."""
        base = circle_points(base_radius, base_angles, up)
        plat = circle_points(platform_radius, platform_angles, up)
        if position is None:
            position = height * _AXES[up]
        if gravity is None:
            gravity = -9.81 * _AXES[up]
        return cls(geometry=StewartGeometry(base, plat), position=position, orientation=orientation,
                   gravity=gravity, up=up, **parameters)

    # ------------------------------------------------------------------ geometry
    @property
    def rotation(self) -> np.ndarray:
        return matrix_from_xyz(self.orientation)

    def platform_points(self) -> np.ndarray:
        """Platform joint points, global at t = 0."""
        return np.asarray(self.position) + self.geometry.platform @ self.rotation.T

    def initial_lengths(self) -> np.ndarray:
        return np.linalg.norm(self.platform_points() - self.geometry.base, axis=1)

    def strokes_from_pose(self, pose: PoseMotion) -> tuple:
        """Six leg strokes (relative to the initial lengths) that make the platform follow a
        pose trajectory, by inverse kinematics."""
        inverse_kinematics(self.geometry, self.position, self.orientation)  # warns at a singular initial pose
        return tuple(_LegStroke(self, pose, i) for i in range(6))

    # ------------------------------------------------------------------ the multibody system
    def system(self, strokes=None) -> MultibodySystem:
        """The multibody system.

        Parameters
        ----------
        strokes : sequence of 6 motions, PoseMotion, or None
            Leg strokes added to the initial lengths (``.sample(t) -> (value, rate,
            acceleration)`` or callables), or a platform pose trajectory turned into strokes by
            inverse kinematics. None: legs free (or held by their springs / actuators).
        """
        if isinstance(strokes, PoseMotion):
            strokes = self.strokes_from_pose(strokes)
        if strokes is not None:
            strokes = tuple(strokes)
            if len(strokes) != 6:
                raise ModelError(f"six leg strokes are needed, got {len(strokes)}")
        top = self.platform_points()
        base = self.geometry.base
        lengths = self.initial_lengths()
        bodies = [Body("platform", self.platform_mass, self.platform_inertia, position=self.position,
                       orientation=self.orientation)]
        joints, drivers, forces = [], [], []
        up = _AXES[self.up]
        for i in range(6):
            k = i + 1
            u = (top[i] - base[i]) / lengths[i]
            for part, name, centre in ((self.lower, f"leg{k}_lower", base[i] + u * (self.lower.length or 0.0) / 2),
                                       (self.upper, f"leg{k}_upper", top[i] - u * (self.upper.length or 0.0) / 2)):
                if part.length is None:
                    raise ModelError(f"{name}: a leg part needs its length (the centre of mass is at its middle)")
                transverse, axial = part.principal()
                inertia = transverse * (np.eye(3) - np.outer(u, u)) + axial * np.outer(u, u)
                bodies.append(Body(name, part.mass, inertia, position=centre))
            if self.base_joint == "universal":
                axis1 = np.cross(up, u)
                if np.linalg.norm(axis1) < 1e-6:
                    axis1 = np.cross(_AXES[_FIRST[self.up]], u)
                axis1 /= np.linalg.norm(axis1)
                axis2 = np.cross(u, axis1)
                joints.append(Universal(f"lower{k}", "ground", f"leg{k}_lower", base[i], axis1=axis1, axis2=axis2))
            else:
                joints.append(Spherical(f"lower{k}", "ground", f"leg{k}_lower", base[i]))
            joints.append(Prismatic(f"leg{k}", f"leg{k}_lower", f"leg{k}_upper", 0.5 * (base[i] + top[i]), axis=u))
            joints.append(Spherical(f"upper{k}", f"leg{k}_upper", "platform", top[i]))
            stroke = None if strokes is None else strokes[i]
            if self.leg_stiffness is not None:
                forces.append(JointForce(f"leg{k}_spring", f"leg{k}", stiffness=self.leg_stiffness,
                                         damping=self.leg_damping, reference=stroke))
            elif stroke is not None:
                drivers.append(Driver(f"leg{k}", stroke))
            if self.actuators:
                forces.append(JointForce(f"leg{k}_actuator", f"leg{k}", external=True))
        return MultibodySystem(bodies=bodies, joints=joints, drivers=drivers, forces=forces, gravity=self.gravity,
                               name=self.name)

    def signals(self, result: MultibodyResult) -> MultibodyResult:
        """``result`` with ``leg<i>:length`` and ``leg<i>:force`` (tension positive) added."""
        signals = dict(result.signals)
        x = np.column_stack([result["platform:x"], result["platform:y"], result["platform:z"]])
        rot = matrix_from_parameters(result.q[:, 3:7])  # the platform is body 0
        for i in range(6):
            k = i + 1
            top = x + rot @ self.geometry.platform[i]
            length = np.linalg.norm(top - self.geometry.base[i], axis=1)
            signals[f"leg{k}:length"] = Signal(f"leg{k}:length", "m", length,
                                               f"length of leg {k}, base joint point to platform joint point")
            extension = np.zeros_like(length)
            for name in (f"leg{k}:drive", f"leg{k}_spring:force", f"leg{k}_actuator:force"):
                if name in signals:
                    extension = extension + signals[name].values
            signals[f"leg{k}:force"] = Signal(f"leg{k}:force", "N", -extension,
                                              f"axial actuator force of leg {k} (driver, spring and actuator input), positive in tension")
        return replace(result, signals=signals)


def seed_platform(**overrides) -> StewartPlatform:
    """The seed's platform as far as it is legible (El-Badawy & Youssef 2013, appendix):
    Y up, base radius 0.27 m, platform mass 1.79 kg. Chosen where the seed is illegible: joint
    plane height 0.3565 m; platform radius 0.15 m; base angles -10, 10, 110, 130, 230, 250 deg and
    platform angles -49.5, 49.5, 70.5, 169.5, 190.5, 289.5 deg (70.5 deg is the seed's alpha_2, the
    one legible angle; three-fold symmetric); platform inertia of a uniform 0.15 m disc (m r^2/4,
    m r^2/2, m r^2/4); legs as in the issue's example (lower 0.3 kg, 15 mm, 0.25 m; upper 0.2 kg,
    10 mm, 0.25 m). Under Table 2's strokes the largest rotation is 0.62 rad about Y, not the
    seed's "about 1 rad" (its Fig. 3): the chosen geometry does not reproduce that figure."""
    mass = 1.79
    radius = 0.15
    parameters = dict(
        base_radius=0.27, base_angles=np.radians([-10, 10, 110, 130, 230, 250]),
        platform_radius=radius, platform_angles=np.radians([-49.5, 49.5, 70.5, 169.5, 190.5, 289.5]),
        height=0.3565, up="y", platform_mass=mass,
        platform_inertia=(mass * radius**2 / 4, mass * radius**2 / 2, mass * radius**2 / 4),
        name="stewart_seed",
    )
    parameters.update(overrides)
    return StewartPlatform.from_circles(**parameters)


def seed_strokes():
    """Table 2 of the seed: leg strokes ``0.02 sin t, -0.06 sin t, 0.02 sin t, -0.02 sin t,
    0.08 sin t, -0.02 sin t`` [m] (1/(2 pi) Hz)."""
    from ..models.trajectory import Sine

    return tuple(Sine(amplitude=a, frequency=1 / (2 * math.pi)) for a in (0.02, -0.06, 0.02, -0.02, 0.08, -0.02))
