r"""The items of a multibody system: bodies, joints, drivers and force elements.

Every item is a frozen dataclass of plain physical parameters in SI units. Geometry is given in
**global coordinates at the initial configuration** (t = 0): a joint's point and axis, a force's
point of application. The assembly (:class:`mechsim.multibody.system.MultibodySystem`) turns them
into body-fixed vectors. The body named ``"ground"`` (:data:`GROUND`) is the fixed global frame
and needs no :class:`Body`.

Joint equations (Haug 1989, *Computer-Aided Kinematics and Dynamics of Mechanical Systems*,
sections 9.4-9.6; ``P = r + A s`` a body point, ``d = P_2 - P_1``, ``a`` the joint axis and
``f, g`` two directions perpendicular to it, each fixed in the body named by its index):

=============  ==========  ========================================================================
joint          equations   constraints
=============  ==========  ========================================================================
Spherical      3           ``P_2 - P_1 = 0``
Universal      4           spherical + ``a_1 . a_2' = 0`` (the two cross axes stay perpendicular)
Revolute       5           spherical + ``a_1 . f_2 = 0``, ``a_1 . g_2 = 0``
Cylindrical    4           ``a_1 . f_2 = a_1 . g_2 = 0``, ``f_1 . d = g_1 . d = 0``
Prismatic      5           cylindrical + ``f_1 . g_2 = 0`` (the seed's translational joint)
Fixed          6           spherical + ``a_1 . f_2 = a_1 . g_2 = f_1 . g_2 = 0``
=============  ==========  ========================================================================

Joint coordinates (zero at t = 0): the translation ``a_1 . d`` of prismatic and cylindrical
joints, the rotation ``atan2(f_2 . g_1, f_2 . f_1)`` of body 2 relative to body 1 about ``a``
(right-handed) of revolute and cylindrical joints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..errors import ModelError

GROUND = "ground"


def _vector(value, name: str, owner: str) -> tuple[float, float, float]:
    array = np.asarray(value, dtype=float)
    if array.shape != (3,) or not np.all(np.isfinite(array)):
        raise ModelError(f"{owner}: {name} must be three finite numbers, got {value!r}")
    return tuple(float(x) for x in array)


def _direction(value, name: str, owner: str) -> tuple[float, float, float]:
    vector = np.asarray(_vector(value, name, owner))
    norm = np.linalg.norm(vector)
    if norm == 0:
        raise ModelError(f"{owner}: {name} has no direction (zero vector)")
    return tuple(float(x) for x in vector / norm)


@dataclass(frozen=True)
class Body:
    """A rigid body.

    Parameters
    ----------
    name : str
        Unique; ``"ground"`` is reserved.
    mass : float
        [kg], > 0.
    inertia : sequence of 3 or 3x3
        Inertia tensor about the centre of mass in the body frame [kg m^2]: three principal
        values, or a full symmetric positive-definite 3x3 matrix.
    position : sequence of 3
        Centre of mass at t = 0, global [m].
    orientation : sequence of 3, optional
        Fixed-axis X-Y-Z angles (rx, ry, rz) of the body frame at t = 0 [rad]
        (``A = Rz(rz) Ry(ry) Rx(rx)``); default: aligned with the global frame.
    velocity, angular_velocity : sequence of 3, optional
        Initial velocity of the centre of mass [m/s] and angular velocity, global [rad/s]; they
        are projected onto the velocity constraints before the simulation starts.
    """

    name: str
    mass: float
    inertia: Any
    position: Any = (0.0, 0.0, 0.0)
    orientation: Any = (0.0, 0.0, 0.0)
    velocity: Any = (0.0, 0.0, 0.0)
    angular_velocity: Any = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        owner = f"body {self.name!r}"
        if not self.name or self.name == GROUND or ":" in self.name:
            raise ModelError(f"{owner}: the name must be non-empty, without ':', and not {GROUND!r}")
        if not (math.isfinite(self.mass) and self.mass > 0):
            raise ModelError(f"{owner}: mass must be > 0 kg, got {self.mass!r}")
        inertia = np.asarray(self.inertia, dtype=float)
        if inertia.shape == (3,):
            inertia = np.diag(inertia)
        if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)):
            raise ModelError(f"{owner}: inertia must be 3 principal values or a 3x3 matrix, got {self.inertia!r}")
        if np.max(np.abs(inertia - inertia.T)) > 1e-12 * max(1.0, np.max(np.abs(inertia))):
            raise ModelError(f"{owner}: inertia matrix is not symmetric")
        eig = np.linalg.eigvalsh(inertia)
        if eig[0] <= 0:
            raise ModelError(f"{owner}: inertia must be positive definite (eigenvalues {eig.tolist()} kg m^2)")
        if eig[0] + eig[1] < eig[2] * (1 - 1e-9):
            raise ModelError(f"{owner}: principal inertias {eig.tolist()} violate the triangle inequality "
                             "(no mass distribution has them)")
        object.__setattr__(self, "inertia", tuple(tuple(float(x) for x in row) for row in inertia))
        for name in ("position", "orientation", "velocity", "angular_velocity"):
            object.__setattr__(self, name, _vector(getattr(self, name), name, owner))

    @property
    def inertia_matrix(self) -> np.ndarray:
        return np.array(self.inertia)


# ----------------------------------------------------------------------------------------------
# joints

@dataclass(frozen=True)
class Joint:
    """Base of the joints: a name, the two bodies (the reaction is reported on ``body2``) and
    the joint point, global at t = 0. Subclasses add their axes."""

    name: str
    body1: str
    body2: str
    point: Any

    kind = "joint"
    rows = 0
    coordinates = ()  # "translation" and/or "rotation"

    def __post_init__(self) -> None:
        owner = f"joint {self.name!r}"
        if not self.name or ":" in self.name:
            raise ModelError(f"{owner}: the name must be non-empty and without ':'")
        if self.body1 == self.body2:
            raise ModelError(f"{owner}: body1 and body2 are both {self.body1!r}")
        object.__setattr__(self, "point", _vector(self.point, "point", owner))
        self._check_axes(owner)

    def _check_axes(self, owner: str) -> None:
        pass

    def frame(self) -> np.ndarray:
        """Columns ``f, g, a`` of the joint frame, global at t = 0 (for spherical joints the
        global axes)."""
        return np.eye(3)


@dataclass(frozen=True)
class _AxisJoint(Joint):
    axis: Any = (0.0, 0.0, 1.0)
    reference: Any = None  # a direction that fixes f (perpendicular to the axis); optional

    def _check_axes(self, owner: str) -> None:
        object.__setattr__(self, "axis", _direction(self.axis, "axis", owner))
        if self.reference is not None:
            object.__setattr__(self, "reference", _direction(self.reference, "reference", owner))
        try:
            self.frame()
        except ValueError as exc:
            raise ModelError(f"{owner}: {exc}") from None

    def frame(self) -> np.ndarray:
        from .rotation import orthonormal_frame

        return orthonormal_frame(self.axis, self.reference)


@dataclass(frozen=True)
class Spherical(Joint):
    """Ball joint: the two bodies share the joint point (3 equations)."""

    kind = "spherical"
    rows = 3


@dataclass(frozen=True)
class Universal(Joint):
    """Hooke (cardan) joint: a spherical joint whose cross axes stay perpendicular (4 equations).

    ``axis1`` is fixed in body 1, ``axis2`` in body 2; they must be perpendicular at t = 0.
    The joint frame has ``a = axis1``, ``f = axis2``.
    """

    axis1: Any = (1.0, 0.0, 0.0)
    axis2: Any = (0.0, 1.0, 0.0)
    kind = "universal"
    rows = 4

    def _check_axes(self, owner: str) -> None:
        a1 = _direction(self.axis1, "axis1", owner)
        a2 = _direction(self.axis2, "axis2", owner)
        if abs(np.dot(a1, a2)) > 1e-9:
            raise ModelError(f"{owner}: axis1 and axis2 must be perpendicular (cos = {np.dot(a1, a2):.3g})")
        object.__setattr__(self, "axis1", a1)
        object.__setattr__(self, "axis2", a2)

    def frame(self) -> np.ndarray:
        a = np.array(self.axis1)
        f = np.array(self.axis2)
        return np.column_stack([f, np.cross(a, f), a])


@dataclass(frozen=True)
class Revolute(_AxisJoint):
    """Hinge about ``axis`` through ``point`` (5 equations); coordinate: the rotation angle."""

    kind = "revolute"
    rows = 5
    coordinates = ("rotation",)


@dataclass(frozen=True)
class Prismatic(_AxisJoint):
    """Translational joint: sliding along ``axis``, relative rotation locked (5 equations, the
    seed's 3 rotation + 2 translation constraints); coordinate: the translation."""

    kind = "prismatic"
    rows = 5
    coordinates = ("translation",)


@dataclass(frozen=True)
class Cylindrical(_AxisJoint):
    """Sliding along and turning about ``axis`` (4 equations); coordinates: translation, rotation."""

    kind = "cylindrical"
    rows = 4
    coordinates = ("translation", "rotation")


@dataclass(frozen=True)
class Fixed(_AxisJoint):
    """Rigid connection (6 equations)."""

    kind = "fixed"
    rows = 6


JOINT_TYPES = {cls.kind: cls for cls in (Spherical, Universal, Revolute, Prismatic, Cylindrical, Fixed)}


# ----------------------------------------------------------------------------------------------
# drivers

class _Callable:
    """Adapts ``f(t) -> (value, rate, acceleration)`` to the ``.sample(t)`` interface."""

    def __init__(self, function: Callable):
        self.function = function

    def sample(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        rows = np.array([np.asarray(self.function(float(x)), dtype=float).reshape(3) for x in t])
        return rows[:, 0], rows[:, 1], rows[:, 2]


def as_motion(motion):
    """A motion as an object with ``.sample(t) -> (value, rate, acceleration)``: the
    trajectories of :mod:`mechsim.models.trajectory`, anything with ``sample``, or a callable
    ``f(t) -> (value, rate, acceleration)``."""
    if hasattr(motion, "sample"):
        return motion
    if callable(motion):
        return _Callable(motion)
    raise ModelError(f"a motion must have .sample(t) or be callable f(t) -> (value, rate, acceleration), got {motion!r}")


@dataclass(frozen=True, eq=False)
class Driver:
    """A prescribed joint coordinate: ``q_joint(t) = motion(t)`` (one more constraint).

    Parameters
    ----------
    joint : str
        A revolute, prismatic or cylindrical joint.
    motion
        ``.sample(t) -> (value, rate, acceleration)`` (the trajectories of
        :mod:`mechsim.models.trajectory`) or a callable ``f(t) -> (value, rate, acceleration)``;
        value in m (translation) or rad (rotation), relative to the joint's position at t = 0,
        so ``motion(0)`` must be 0 (within the assembly tolerance).
    coordinate : {"translation", "rotation"}, optional
        Which coordinate of a cylindrical joint; default: the joint's first coordinate.
    name : str, optional
        Default ``"<joint>"``; the driving force is the signal ``<name>:drive``.
    """

    joint: str
    motion: Any
    coordinate: str | None = None
    name: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "motion", as_motion(self.motion))
        if self.name is None:
            object.__setattr__(self, "name", self.joint)


# ----------------------------------------------------------------------------------------------
# force elements

def _force_value(value, owner: str, size: int):
    """A constant (tuple) or a callable of t returning ``size`` numbers."""
    if callable(value):
        return value
    array = np.asarray(value, dtype=float).reshape(-1)
    if array.shape != (size,) or not np.all(np.isfinite(array)):
        raise ModelError(f"{owner}: expected {size} finite numbers or a callable of t, got {value!r}")
    return tuple(float(x) for x in array)


@dataclass(frozen=True, eq=False)
class SpringDamper:
    """Point-to-point (translational) spring-damper between ``point1`` on ``body1`` and
    ``point2`` on ``body2`` (global at t = 0).

    Tension ``T = k (L - L0) + c dL/dt + preload`` pulls the points together; ``L0`` defaults
    to the initial distance. Signals ``<name>:force`` (tension, N) and ``<name>:length`` (m).
    """

    name: str
    body1: str
    body2: str
    point1: Any
    point2: Any
    stiffness: float = 0.0
    damping: float = 0.0
    length: float | None = None
    preload: float = 0.0

    def __post_init__(self) -> None:
        owner = f"spring-damper {self.name!r}"
        object.__setattr__(self, "point1", _vector(self.point1, "point1", owner))
        object.__setattr__(self, "point2", _vector(self.point2, "point2", owner))
        if np.linalg.norm(np.subtract(self.point2, self.point1)) == 0:
            raise ModelError(f"{owner}: the two points coincide (the direction of the force is undefined)")


@dataclass(frozen=True, eq=False)
class Bushing:
    """Linear 6-component bushing at ``point`` between ``body1`` and ``body2``: diagonal
    translational and rotational stiffness and damping in a frame fixed in body 1 (columns of
    ``frame``, global at t = 0; default the global axes). See ``_kernel._bushing``. Deflection
    is zero at t = 0."""

    name: str
    body1: str
    body2: str
    point: Any
    stiffness: Any = (0.0, 0.0, 0.0)
    damping: Any = (0.0, 0.0, 0.0)
    rotational_stiffness: Any = (0.0, 0.0, 0.0)
    rotational_damping: Any = (0.0, 0.0, 0.0)
    frame: Any = None

    def __post_init__(self) -> None:
        owner = f"bushing {self.name!r}"
        object.__setattr__(self, "point", _vector(self.point, "point", owner))
        for name in ("stiffness", "damping", "rotational_stiffness", "rotational_damping"):
            object.__setattr__(self, name, _vector(getattr(self, name), name, owner))
        frame = np.eye(3) if self.frame is None else np.asarray(self.frame, dtype=float)
        if frame.shape != (3, 3) or np.max(np.abs(frame.T @ frame - np.eye(3))) > 1e-9 or np.linalg.det(frame) < 0:
            raise ModelError(f"{owner}: frame must be a 3x3 rotation matrix")
        object.__setattr__(self, "frame", tuple(tuple(float(x) for x in row) for row in frame))


@dataclass(frozen=True, eq=False)
class AppliedForce:
    """A force (global direction) at a body point (global at t = 0; default the centre of
    mass): three numbers [N] or a callable ``f(t) -> (Fx, Fy, Fz)``."""

    name: str
    body: str
    force: Any
    point: Any = None

    def __post_init__(self) -> None:
        owner = f"force {self.name!r}"
        object.__setattr__(self, "force", _force_value(self.force, owner, 3))
        if self.point is not None:
            object.__setattr__(self, "point", _vector(self.point, "point", owner))


@dataclass(frozen=True, eq=False)
class AppliedTorque:
    """A torque (global components) on a body: three numbers [N m] or ``f(t) -> (Tx, Ty, Tz)``."""

    name: str
    body: str
    torque: Any

    def __post_init__(self) -> None:
        object.__setattr__(self, "torque", _force_value(self.torque, f"torque {self.name!r}", 3))


@dataclass(frozen=True, eq=False)
class JointForce:
    """A force (translation, N) or torque (rotation, N m) along a joint coordinate: acts on
    body 2 in the direction of increasing coordinate and on body 1 opposite (virtual work
    ``u * delta q_joint``).

    ``value`` is a constant or a callable of t; with ``external=True`` it is instead an input
    the caller sets between :meth:`~mechsim.multibody.hht.HHT.advance` calls (held constant over
    each piece) -- the coupling point for drive trains; the input is named ``name``.
    ``stiffness``/``damping`` add ``-k (q - q_ref(t)) - c (qdot - qdot_ref(t))`` with
    ``reference`` a motion (default 0): a compliant leg with a moving set-point.
    """

    name: str
    joint: str
    value: Any = 0.0
    external: bool = False
    coordinate: str | None = None
    stiffness: float = 0.0
    damping: float = 0.0
    reference: Any = None

    def __post_init__(self) -> None:
        if not callable(self.value):
            object.__setattr__(self, "value", float(self.value))
        if self.reference is not None:
            object.__setattr__(self, "reference", as_motion(self.reference))
        if self.external and callable(self.value):
            raise ModelError(f"joint force {self.name!r}: an external input has no value function")


FORCE_TYPES = (SpringDamper, Bushing, AppliedForce, AppliedTorque, JointForce)


@dataclass(frozen=True)
class Tolerances:
    """Tolerances of assembly and integration.

    Attributes
    ----------
    assembly : float
        Largest constraint violation of the given initial configuration accepted before it is
        projected onto the constraints [m, or rad/1 for orientation constraints].
    constraint : float
        Newton stops only when every constraint holds to this [m or 1].
    force : float
        ... and when the dynamic residual is below ``force`` times the system's force scale.
    """

    assembly: float = 1e-6
    constraint: float = 1e-11
    force: float = 1e-10
