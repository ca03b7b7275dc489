"""Case file format v1: the typed, frozen description of a system and what to do with it.

Every quantity is held in SI. Each key is declared once here, with its documentation; the key
reference in ``cases/README.md`` is generated from these classes (``mechsim schema``) and a test
keeps the two identical.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from .fields import spec

GROUND = "ground"


# --------------------------------------------------------------------------- lumped mechanics
@dataclass(frozen=True, kw_only=True)
class BodySpec:
    """A rigid body: translational (``mass``) or rotational (``inertia``)."""

    __exactly_one__ = (("mass", "inertia"),)
    __example__ = "{name: rotor, inertia: \"43.7e-6 kg*m^2\"}"

    name: str = spec("Unique name of the body; 'ground' is reserved for the fixed frame.")
    mass: float | None = spec(
        "Mass of a translating body [kg].", dimension="mass", default=None, minimum=0.0, exclusive=True
    )
    inertia: float | None = spec(
        "Moment of inertia of a rotating body about its axis [kg*m^2].",
        dimension="inertia",
        default=None,
        minimum=0.0,
        exclusive=True,
    )


@dataclass(frozen=True, kw_only=True)
class CouplingSpec:
    """A compliant connection (spring + material damper) between two bodies or a body and ground.

    The elongation is ``ratio[0]*q(a) - ratio[1]*q(b)`` for ``between: [a, b]``; a compliant
    transmission (belt, gear mesh, screw) is a coupling whose ratio converts the coordinates.
    """

    __example__ = "{between: [rotor, m1], stiffness: 2.0e7, damping: 5.0, ratio: [0.000796, 1.0]}"

    name: str | None = spec("Name used in tables and reductions.", default=None, default_doc="k_<a>_<b>")
    between: tuple[str, str] = spec("The two bodies connected (either may be 'ground').")
    stiffness: float = spec(
        "Spring stiffness on the elongation [N/m, or N*m/rad for a torsional elongation].",
        default=0.0,
        quantity=True,
        minimum=0.0,
    )
    damping: float = spec(
        "Material damping on the elongation rate [N*s/m, or N*m*s/rad].", default=0.0, quantity=True, minimum=0.0
    )
    ratio: tuple[float, float] = spec(
        "Kinematic factors [ra, rb] of the elongation ra*q(a) - rb*q(b) (e.g. a pinion radius in m/rad).",
        default=(1.0, 1.0),
        quantity=True,
    )
    kind: Literal["linear", "torsional"] | None = spec(
        "Whether the elongation is a length or an angle.",
        default=None,
        default_doc="kind of the second body (of the first if the second is ground)",
    )
    backlash: float = spec(
        "Total dead-zone width of the elongation: inside it the coupling transmits nothing [m or rad].",
        default=0.0,
        quantity=True,
        minimum=0.0,
    )


@dataclass(frozen=True, kw_only=True)
class TransmissionSpec:
    """A rigid transmission: the driven body moves as ``factor * q(driver)`` and is merged into
    the driver's degree of freedom, so its inertia is reflected (``factor**2`` times)."""

    __exactly_one__ = (("gear_ratio", "radius", "pitch", "factor"),)
    __example__ = "{driver: motor, driven: screw_nut, pitch: \"5 mm\"}"

    name: str | None = spec("Name used in tables.", default=None, default_doc="<driver>_<driven>")
    driver: str = spec("Body whose coordinate the driven body follows.")
    driven: str = spec("Body merged into the driver's degree of freedom.")
    gear_ratio: float | None = spec(
        "Gear or belt ratio n between two rotating bodies: theta_driven = theta_driver / n.",
        default=None,
        quantity=True,
    )
    radius: float | None = spec(
        "Pulley, drum or pinion radius between a rotating and a translating body: x = R*theta [m].",
        dimension="length",
        default=None,
        minimum=0.0,
        exclusive=True,
    )
    pitch: float | None = spec(
        "Ball-screw lead between a rotating screw and a translating nut: x = pitch*theta/(2*pi) [m].",
        dimension="length",
        default=None,
        minimum=0.0,
        exclusive=True,
    )
    factor: float | None = spec(
        "Any other kinematic factor: q_driven = factor * q_driver (SI units of the two coordinates).",
        default=None,
        quantity=True,
    )
    loss: float = spec(
        "Constant loss (Coulomb) force or torque of the transmission, acting on the driver's "
        "coordinate against its motion, e.g. a ball screw's loss torque [N*m or N].",
        default=0.0,
        quantity=True,
        minimum=0.0,
    )


@dataclass(frozen=True, kw_only=True)
class FrictionSpec:
    """Friction of a body against ground or between two bodies (on their relative velocity)."""

    __exactly_one__ = (("body", "between"),)
    __example__ = "{body: m1, viscous: 3.0}"

    body: str | None = spec("Body rubbing on ground.", default=None)
    between: tuple[str, str] | None = spec(
        "Two bodies rubbing on each other; the friction acts on their relative velocity.", default=None
    )
    viscous: float = spec(
        "Viscous friction coefficient [N*s/m or N*m*s/rad].", default=0.0, quantity=True, minimum=0.0
    )
    coulomb: float = spec(
        "Coulomb (sliding) friction force or torque [N or N*m].", default=0.0, quantity=True, minimum=0.0
    )
    static: float | None = spec(
        "Static (breakaway) friction, at least the Coulomb value: a body at rest stays put until the "
        "other forces exceed it [N or N*m].",
        default=None,
        quantity=True,
        minimum=0.0,
        default_doc="equal to coulomb",
    )


@dataclass(frozen=True, kw_only=True)
class DamperSpec:
    """Non-linear (velocity-power) damping ``F = -coefficient * |v|^exponent * sign(v)``, e.g. air drag."""

    __exactly_one__ = (("body", "between"),)
    __example__ = "{body: aerial, coefficient: 0.8, exponent: 2.0}"

    body: str | None = spec("Body damped against ground.", default=None)
    between: tuple[str, str] | None = spec("Two bodies damped on their relative velocity.", default=None)
    coefficient: float = spec("Coefficient c [N/(m/s)^a or N*m/(rad/s)^a].", minimum=0.0)
    exponent: float = spec("Velocity exponent a (1 is viscous; air drag is about 2 to 2.5).", minimum=0.0, exclusive=True)


@dataclass(frozen=True, kw_only=True)
class EndStopSpec:
    """Travel limits of a body: a one-sided contact spring and damper outside [min, max]."""

    __example__ = "{body: elevation, min: \"-10 deg\", max: \"30 deg\", stiffness: 1.0e6}"

    body: str = spec("Body whose coordinate is limited.")
    min: float | None = spec("Lower end of travel [m or rad].", default=None, quantity=True)
    max: float | None = spec("Upper end of travel [m or rad].", default=None, quantity=True)
    stiffness: float = spec("Contact stiffness of the stop [N/m or N*m/rad].", quantity=True, minimum=0.0, exclusive=True)
    damping: float = spec("Contact damping of the stop [N*s/m or N*m*s/rad].", default=0.0, quantity=True, minimum=0.0)


@dataclass(frozen=True, kw_only=True)
class InputSpec:
    """A force or torque input of the model."""

    __exactly_one__ = (("force_on", "torque_on", "force_between", "torque_between"),)
    __example__ = "{name: F, force_on: m1}"

    name: str = spec("Input name.")
    force_on: str | None = spec("Body the force acts on (translating body).", default=None)
    torque_on: str | None = spec("Body the torque acts on (rotating body).", default=None)
    force_between: tuple[str, str] | None = spec(
        "Actuator between [a, b]: the force acts on b, its reaction on a.", default=None
    )
    torque_between: tuple[str, str] | None = spec(
        "Torque actuator between [a, b] (stator a, rotor b).", default=None
    )


@dataclass(frozen=True, kw_only=True)
class OutputSpec:
    """A measured quantity of the model."""

    __exactly_one__ = (("position_of", "velocity_of", "acceleration_of"),)
    __example__ = "{name: x1, position_of: m1}"

    name: str = spec("Output name.")
    position_of: str | None = spec("Position (or angle) of a body.", default=None)
    velocity_of: str | None = spec("Velocity of a body.", default=None)
    acceleration_of: str | None = spec("Acceleration of a body.", default=None)


@dataclass(frozen=True, kw_only=True)
class LumpedModelSpec:
    """Lumped mass-spring drive train (SICOMAT): M*q'' + D*q' + K*q = B*u."""

    type: Literal["lumped"] = spec("Model kind.")
    bodies: tuple[BodySpec, ...] = spec("Rigid bodies (at least one).")
    couplings: tuple[CouplingSpec, ...] = spec("Springs and dampers.", default=())
    transmissions: tuple[TransmissionSpec, ...] = spec("Rigid transmissions merging bodies.", default=())
    friction: tuple[FrictionSpec, ...] = spec("Viscous and Coulomb friction.", default=())
    dampers: tuple[DamperSpec, ...] = spec("Non-linear velocity-power dampers.", default=())
    end_stops: tuple[EndStopSpec, ...] = spec("Travel limits (end stops).", default=())
    inputs: tuple[InputSpec, ...] = spec("Force and torque inputs.", default=())
    outputs: tuple[OutputSpec, ...] = spec("Outputs (positions, velocities, accelerations).", default=())


@dataclass(frozen=True, kw_only=True)
class StateSpaceModelSpec:
    """A linear model from another tool: ``E x' = A x + B u, y = C x + D u`` read from a .mat or
    .npz file (integer-typed matrices, e.g. uint8, are cast to float64)."""

    __example__ = "{type: state_space, file: data/build.mat}"

    type: Literal["state_space"] = spec("Model kind.")
    file: str = spec("Data file (.mat or .npz), relative to the case file.")
    a: str = spec("Name of the A matrix in the file.", default="A")
    b: str = spec("Name of the B matrix.", default="B")
    c: str = spec("Name of the C matrix.", default="C")
    d: str | None = spec("Name of the D matrix (zero if absent from the file).", default="D")
    e: str | None = spec("Name of the descriptor matrix E (identity if absent).", default="E")
    inputs: tuple[str, ...] | None = spec("Input names.", default=None, default_doc="u1, u2, ...")
    outputs: tuple[str, ...] | None = spec("Output names.", default=None, default_doc="y1, y2, ...")


@dataclass(frozen=True, kw_only=True)
class SecondOrderModelSpec:
    """A structural model as finite-element codes export it: ``M q'' + D q' + K q = B u``,
    ``y = C q + Cv q'``, read from a .mat or .npz file (dense or sparse matrices)."""

    __example__ = "{type: second_order, file: data/LF10.mat}"

    type: Literal["second_order"] = spec("Model kind.")
    file: str = spec("Data file (.mat or .npz), relative to the case file.")
    mass: str = spec("Name of the mass matrix M in the file.", default="M")
    damping: str | None = spec("Name of the damping matrix D (zero if absent and no rayleigh is given).", default="D")
    stiffness: str = spec("Name of the stiffness matrix K.", default="K")
    input: str = spec("Name of the input matrix B (degrees of freedom x inputs).", default="B")
    output: str = spec("Name of the position output matrix C (outputs x degrees of freedom).", default="C")
    output_velocity: str | None = spec("Name of a velocity output matrix Cv (same rows as C).", default=None, default_doc="none")
    rayleigh: tuple[float, float] | None = spec("Rayleigh damping D = alpha*M + beta*K as [alpha, beta] ([1/s], [s]); "
                                                "the file must then hold no matrix named by damping (set damping: null).",
                                                default=None)
    dof_kind: Literal["linear", "torsional"] = spec("Kind of every degree of freedom (m or rad).", default="linear")
    inputs: tuple[str, ...] | None = spec("Input names.", default=None, default_doc="u1, u2, ...")
    outputs: tuple[str, ...] | None = spec("Output names.", default=None, default_doc="y1, y2, ...")


# --------------------------------------------------------------------------- 3-D multibody
_VECTOR_ZERO = (0.0, 0.0, 0.0)


@dataclass(frozen=True, kw_only=True)
class RigidBodySpec:
    """A rigid body of a 3-D multibody model: mass, inertia about its centre of mass, and the pose
    and velocity of its centre of mass at t = 0 (global coordinates)."""

    __example__ = "{name: link1, mass: 1 kg, inertia: [1, 1, 1], position: [0.5, 0, 0]}"

    name: str = spec("Unique name of the body; 'ground' is the fixed frame.")
    mass: float = spec("Mass [kg].", dimension="mass", minimum=0.0, exclusive=True)
    inertia: tuple[float | tuple[float, float, float], ...] = spec(
        "Inertia tensor about the centre of mass in the body frame: three principal values, or the three "
        "rows of the full symmetric 3x3 matrix [kg*m^2].", dimension="inertia")
    position: tuple[float, float, float] = spec("Centre of mass at t = 0, global [m].", dimension="length", default=_VECTOR_ZERO)
    orientation: tuple[float, float, float] = spec(
        "Fixed-axis X-Y-Z angles (rx, ry, rz) of the body frame at t = 0, A = Rz(rz) Ry(ry) Rx(rx) [rad].",
        dimension="angle", default=_VECTOR_ZERO)
    velocity: tuple[float, float, float] = spec(
        "Velocity of the centre of mass at t = 0, global; projected onto the joints' velocity constraints [m/s].",
        dimension="velocity", default=_VECTOR_ZERO)
    angular_velocity: tuple[float, float, float] = spec(
        "Angular velocity at t = 0, global; projected onto the joints' velocity constraints [rad/s].",
        dimension="angular_velocity", default=_VECTOR_ZERO)


@dataclass(frozen=True, kw_only=True)
class JointSpec:
    """A joint between two bodies (either may be 'ground'), its point and axis in global coordinates
    at t = 0. Reactions are reported on the second body. Joint coordinates (translation along the
    axis, rotation of the second body about it) are zero at t = 0."""

    __example__ = "{name: shoulder, type: revolute, between: [ground, link1], at: [0, 0, 0], axis: [0, 0, 1]}"

    name: str = spec("Unique name of the joint (signals <name>:Fx ...).")
    type: Literal["spherical", "universal", "revolute", "prismatic", "cylindrical", "fixed"] = spec(
        "spherical: a common point (3 equations); universal: a spherical joint whose cross axes stay "
        "perpendicular (4); revolute: a hinge about the axis (5); prismatic: sliding along the axis, "
        "relative rotation locked (5); cylindrical: sliding along and turning about the axis (4); "
        "fixed: rigid (6).")
    between: tuple[str, str] = spec("The two bodies joined, [first, second]; the reaction acts on the second.")
    at: tuple[float, float, float] = spec("Joint point, global at t = 0 [m].", dimension="length")
    axis: tuple[float, float, float] | None = spec(
        "Joint axis, global at t = 0 (revolute, prismatic, cylindrical, and optionally fixed: the joint frame's "
        "third axis) [direction, any length].", default=None)
    axes: tuple[tuple[float, float, float], tuple[float, float, float]] | None = spec(
        "Universal joint: the cross axes [fixed in the first body, fixed in the second], perpendicular at t = 0.",
        default=None)
    reference: tuple[float, float, float] | None = spec(
        "A direction perpendicular to the axis that fixes the joint frame's first axis (reactions in the joint frame).",
        default=None, default_doc="chosen from the axis")


@dataclass(frozen=True, kw_only=True)
class DriverSpec:
    """A driving constraint: a joint coordinate follows a signal (relative to its value at t = 0, so the
    signal must start at 0). Its force is the signal <joint>:drive."""

    __example__ = "{joint: elbow, position: {type: sine, amplitude: 10 deg, frequency: 0.5 Hz}}"

    joint: str = spec("A revolute, prismatic or cylindrical joint.")
    position: SignalSpec = spec("Prescribed coordinate [m for a translation, rad for a rotation].")
    coordinate: Literal["translation", "rotation"] | None = spec(
        "Which coordinate of a cylindrical joint.", default=None, default_doc="the joint's only (or first: translation) coordinate")


@dataclass(frozen=True, kw_only=True)
class SpringDamperSpec:
    """A 3-D spring-damper between a point on each of two bodies (global at t = 0): tension
    T = stiffness (L - length) + damping dL/dt + preload pulls the points together."""

    type: Literal["spring_damper"] = spec("Force element kind.")
    name: str = spec("Unique name (signals <name>:force, <name>:length).")
    between: tuple[str, str] = spec("The two bodies (either may be 'ground').")
    points: tuple[tuple[float, float, float], tuple[float, float, float]] = spec(
        "The attachment points on the first and the second body, global at t = 0 [m].", dimension="length")
    stiffness: float = spec("Stiffness [N/m].", dimension="linear_stiffness", default=0.0, minimum=0.0)
    damping: float = spec("Damping [N*s/m].", dimension="linear_damping", default=0.0, minimum=0.0)
    length: float | None = spec("Free length [m].", dimension="length", default=None, minimum=0.0,
                                default_doc="the distance of the points at t = 0")
    preload: float = spec("Tension added at every length [N].", dimension="force", default=0.0)


@dataclass(frozen=True, kw_only=True)
class BushingSpec:
    """A linear six-component bushing at a point between two bodies: diagonal stiffness and damping
    along and about the global axes at t = 0 (a frame fixed in the first body); no deflection at t = 0."""

    type: Literal["bushing"] = spec("Force element kind.")
    name: str = spec("Unique name.")
    between: tuple[str, str] = spec("The two bodies (either may be 'ground').")
    at: tuple[float, float, float] = spec("Bushing point, global at t = 0 [m].", dimension="length")
    stiffness: tuple[float, float, float] = spec("Translational stiffness x, y, z [N/m].", dimension="linear_stiffness",
                                                 default=_VECTOR_ZERO, minimum=0.0)
    damping: tuple[float, float, float] = spec("Translational damping [N*s/m].", dimension="linear_damping",
                                               default=_VECTOR_ZERO, minimum=0.0)
    rotational_stiffness: tuple[float, float, float] = spec("Rotational stiffness [N*m/rad].",
                                                            dimension="torsional_stiffness", default=_VECTOR_ZERO, minimum=0.0)
    rotational_damping: tuple[float, float, float] = spec("Rotational damping [N*m*s/rad].", dimension="torsional_damping",
                                                          default=_VECTOR_ZERO, minimum=0.0)


@dataclass(frozen=True, kw_only=True)
class AppliedForceSpec:
    """A constant force (global direction) at a point of a body."""

    type: Literal["force"] = spec("Force element kind.")
    name: str = spec("Unique name.")
    body: str = spec("The body it acts on.")
    force: tuple[float, float, float] = spec("Force, global components [N].", dimension="force")
    at: tuple[float, float, float] | None = spec("Point of application, global at t = 0 [m].", dimension="length",
                                                 default=None, default_doc="the centre of mass")


@dataclass(frozen=True, kw_only=True)
class AppliedTorqueSpec:
    """A constant torque (global components) on a body."""

    type: Literal["torque"] = spec("Force element kind.")
    name: str = spec("Unique name.")
    body: str = spec("The body it acts on.")
    torque: tuple[float, float, float] = spec("Torque, global components [N*m].", dimension="torque")


@dataclass(frozen=True, kw_only=True)
class JointForceSpec:
    """A force (translation) or torque (rotation) along a joint coordinate, on the joint's second
    body and against its first: constant, a spring-damper on the coordinate, or a model input that
    analyses.simulate.disturbances drive (and that linear models take as their input)."""

    __example__ = "{type: joint_force, name: motor, joint: shoulder, input: true}"

    type: Literal["joint_force"] = spec("Force element kind.")
    name: str = spec("Unique name (signal <name>:force; the input's name).")
    joint: str = spec("A revolute, prismatic or cylindrical joint.")
    coordinate: Literal["translation", "rotation"] | None = spec(
        "Which coordinate of a cylindrical joint.", default=None, default_doc="the joint's first coordinate")
    value: float = spec("Constant force or torque [N or N*m].", default=0.0, quantity=True)
    stiffness: float = spec("Spring on the coordinate, -stiffness * q [N/m or N*m/rad].", default=0.0, quantity=True, minimum=0.0)
    damping: float = spec("Damper on the coordinate rate [N*s/m or N*m*s/rad].", default=0.0, quantity=True, minimum=0.0)
    input: bool = spec("Also a model input of this name (force added to value).", default=False)


ForceElementSpec = SpringDamperSpec | BushingSpec | AppliedForceSpec | AppliedTorqueSpec | JointForceSpec


@dataclass(frozen=True, kw_only=True)
class LinearizationSpec:
    """Where modal analysis and reduction linearise a multibody model: minimal coordinates (the null
    space of the constraint Jacobian) with the geometric stiffness of the constraint forces."""

    about: Literal["equilibrium", "initial"] = spec(
        "equilibrium: the static equilibrium under gravity found by Newton from the initial configuration; "
        "initial: the initial configuration itself (then it must be in equilibrium for symmetric K).",
        default="equilibrium")
    independent: tuple[str, ...] | None = spec(
        "Independent coordinates <body>:x|y|z|phix|phiy|phiz (as many as the degrees of freedom).", default=None,
        default_doc="chosen by QR with column pivoting of the constraint Jacobian; a Stewart platform: its pose")


@dataclass(frozen=True, kw_only=True)
class MultibodyModelSpec:
    """3-D rigid multibody system: bodies in absolute coordinates (centre of mass and Euler
    parameters), joints, driving constraints and force elements; the index-3 DAE is integrated by
    HHT-alpha (Negrut et al. 2007) and joint reactions come from the Lagrange multipliers."""

    __example__ = "{type: multibody, gravity: [0, -10, 0], bodies: [...], joints: [...]}"

    type: Literal["multibody"] = spec("Model kind.")
    gravity: tuple[float, float, float] = spec("Gravitational acceleration, global [m/s^2].", dimension="acceleration",
                                               default=(0.0, 0.0, -9.81))
    bodies: tuple[RigidBodySpec, ...] = spec("Rigid bodies (at least one).")
    joints: tuple[JointSpec, ...] = spec("Joints.", default=())
    drivers: tuple[DriverSpec, ...] = spec("Driving constraints on joint coordinates.", default=())
    forces: tuple[ForceElementSpec, ...] = spec("Force elements.", default=())
    linearization: LinearizationSpec = spec("Linearisation for modal analysis and reduction.",
                                            default_factory=LinearizationSpec)


# --------------------------------------------------------------------------- the Stewart platform
@dataclass(frozen=True, kw_only=True)
class StewartBaseSpec:
    """The six base joint points: on a circle around the `up` axis (radius and angles) in the plane
    through the origin, or given explicitly."""

    __exactly_one__ = (("radius", "points"),)
    __example__ = "{radius: 0.27 m, angles: [-10 deg, 10 deg, 110 deg, 130 deg, 230 deg, 250 deg]}"

    radius: float | None = spec("Radius of the joint circle [m].", dimension="length", default=None, minimum=0.0, exclusive=True)
    angles: tuple[float, ...] | None = spec(
        "Six angles, counter-clockwise about `up` from the first horizontal axis (x for up = z or y, y for "
        "up = x): for up = y a point is (r cos a, 0, -r sin a) [rad].", dimension="angle", default=None)
    points: tuple[tuple[float, float, float], ...] | None = spec("Six joint points, global [m].", dimension="length", default=None)


@dataclass(frozen=True, kw_only=True)
class StewartPlatformSpec:
    """The moving platform: its six joint points (a circle around its centre of mass, or explicit
    points in its frame), mass, inertia and initial pose. Its centre of mass is its frame origin."""

    __exactly_one__ = (("radius", "points"),)
    __example__ = "{radius: 0.15 m, angles: [...], mass: 1.79 kg, inertia: [0.0101, 0.0201, 0.0101], height: 0.3565 m}"

    radius: float | None = spec("Radius of the platform's joint circle [m].", dimension="length", default=None,
                                minimum=0.0, exclusive=True)
    angles: tuple[float, ...] | None = spec("Six angles, as for the base [rad].", dimension="angle", default=None)
    points: tuple[tuple[float, float, float], ...] | None = spec(
        "Six joint points in the platform frame, relative to its centre of mass [m].", dimension="length", default=None)
    mass: float = spec("Mass [kg].", dimension="mass", minimum=0.0, exclusive=True)
    inertia: tuple[float | tuple[float, float, float], ...] = spec(
        "Inertia about the centre of mass in the platform frame: three principal values or three rows of 3x3 [kg*m^2].",
        dimension="inertia")
    height: float | None = spec(
        "Height of the platform's joint plane (its centre of mass) above the base joint plane at t = 0, along `up` [m].",
        dimension="length", default=None)
    position: tuple[float, float, float] | None = spec("Centre of mass at t = 0, global (instead of height) [m].",
                                                       dimension="length", default=None)
    orientation: tuple[float, float, float] = spec("Fixed-axis X-Y-Z angles of the platform at t = 0 [rad].",
                                                   dimension="angle", default=_VECTOR_ZERO, default_doc="level")


@dataclass(frozen=True, kw_only=True)
class LegPartSpec:
    """One body of a leg, its centre of mass at its middle on the leg axis: a uniform solid cylinder
    (mass, radius, length) or mass, length and principal inertias."""

    __exactly_one__ = (("radius", "inertia"),)
    __example__ = "{mass: 0.3 kg, radius: 15 mm, length: 0.25 m}"

    mass: float = spec("Mass [kg].", dimension="mass", minimum=0.0, exclusive=True)
    length: float = spec("Length along the leg (its centre of mass is at half of it from its joint) [m].",
                         dimension="length", minimum=0.0, exclusive=True)
    radius: float | None = spec("Radius of the uniform cylinder [m].", dimension="length", default=None, minimum=0.0,
                                exclusive=True)
    inertia: tuple[float, float, float] | None = spec(
        "Principal inertias (transverse, transverse, axial) about the centre of mass [kg*m^2].",
        dimension="inertia", default=None, minimum=0.0)


@dataclass(frozen=True, kw_only=True)
class StewartLegsSpec:
    """The six legs, alike: a lower body at the base and an upper body at the platform joined by a
    prismatic joint along the leg."""

    lower: LegPartSpec = spec("The body at the base (joints lower1..6).")
    upper: LegPartSpec = spec("The body at the platform (joints upper1..6).")
    stiffness: float | None = spec(
        "Compliant legs: a spring along each prismatic joint pulls the stroke towards the drive's (instead of a "
        "driving constraint); needed for modal analysis [N/m].", dimension="linear_stiffness", default=None,
        minimum=0.0, exclusive=True, default_doc="rigid legs")
    damping: float = spec("Damper beside the leg spring [N*s/m].", dimension="linear_damping", default=0.0, minimum=0.0)


@dataclass(frozen=True, kw_only=True)
class PoseSpec:
    """Platform pose signals added to the initial pose; a component left out stays at its initial value."""

    x: SignalSpec | None = spec("Centre of mass x [m].", default=None)
    y: SignalSpec | None = spec("Centre of mass y [m].", default=None)
    z: SignalSpec | None = spec("Centre of mass z [m].", default=None)
    rx: SignalSpec | None = spec("Fixed-axis angle about x [rad].", default=None)
    ry: SignalSpec | None = spec("Fixed-axis angle about y [rad].", default=None)
    rz: SignalSpec | None = spec("Fixed-axis angle about z [rad].", default=None)


@dataclass(frozen=True, kw_only=True)
class PoseDriveSpec:
    """A platform pose trajectory; inverse kinematics turns it into the six leg strokes."""

    __example__ = "{pose: {y: {type: sine, amplitude: 10 mm, frequency: 0.5 Hz}, rx: {type: sine, amplitude: 2 deg, frequency: 0.25 Hz}}}"

    pose: PoseSpec = spec("The pose signals.")


@dataclass(frozen=True, kw_only=True)
class LegDriveSpec:
    """A drive train in every leg (seed 000's BLDC motor on a ball screw): the case's `actuator`
    section is each leg's motor (its input is motor_torque), the `control` section each leg's
    cascade, measuring the outputs stroke [m], stroke_rate [m/s] and motor_speed [rad/s]; the
    legs follow `drive` as the cascade's position set-point. The screw is rigid: the stroke is
    pitch / (2 pi) times the motor angle."""

    __example__ = "{rotor_inertia: 61.7e-6 kg*m^2, pitch: 5 mm, loss_torque: 0.04 N*m}"

    rotor_inertia: float = spec("Inertia of motor rotor, clutch and screw about the screw axis [kg*m^2].",
                                dimension="inertia", minimum=0.0, exclusive=True)
    pitch: float = spec("Lead of the ball screw: stroke per revolution [m].", dimension="length", minimum=0.0, exclusive=True)
    loss_torque: float = spec("Coulomb loss torque of the screw, against the motor's motion (stuck below it) [N*m].",
                              dimension="torque", default=0.0, minimum=0.0)
    viscous: float = spec("Viscous friction on the stroke [N*s/m].", dimension="linear_damping", default=0.0, minimum=0.0)


@dataclass(frozen=True, kw_only=True)
class StewartModelSpec:
    """6-6 Stewart platform (seed 002) as a 3-D multibody model: the platform and two bodies per leg
    (13 bodies), joints lower1..6 at the base, prismatic leg1..6, spherical upper1..6 at the platform;
    the legs follow `drive` by driving constraints, compliant legs or a drive train per leg."""

    __example__ = "{type: stewart, up: y, base: {...}, platform: {...}, legs: {...}, drive: [...]}"

    type: Literal["stewart"] = spec("Model kind.")
    gravity: tuple[float, float, float] | None = spec("Gravitational acceleration, global [m/s^2].",
                                                      dimension="acceleration", default=None,
                                                      default_doc="9.81 m/s^2 against `up`")
    up: Literal["x", "y", "z"] = spec("Axis the joint circles lie around (the seed's frame is y up).", default="z")
    base: StewartBaseSpec = spec("Base joint points.")
    platform: StewartPlatformSpec = spec("The platform.")
    legs: StewartLegsSpec = spec("The legs.")
    base_joint: Literal["spherical", "universal"] = spec(
        "Joints at the base; universal joints also lock each leg's spin about its own axis.", default="spherical")
    drive: tuple[SignalSpec, ...] | PoseDriveSpec | None = spec(
        "Six leg strokes added to the initial leg lengths (leg 1..6) [m], or a platform pose trajectory "
        "{pose: ...}.", default=None, default_doc="legs held at their initial lengths")
    actuators: LegDriveSpec | None = spec("A drive train in every leg, closed-loop on `drive`.", default=None,
                                          default_doc="the legs follow `drive` exactly")
    linearization: LinearizationSpec = spec("Linearisation for modal analysis and reduction.",
                                            default_factory=LinearizationSpec)

# --------------------------------------------------------------------------- wheel/rail contact geometry
@dataclass(frozen=True, kw_only=True)
class RailProfileFileSpec:
    """A wheel or rail profile read from a point file: SIMPACK's point format (.prw wheel, .prr
    rail) or a CSV/DAT table of lateral and vertical coordinates, one point per line."""

    __example__ = "{file: data/rail/MBench_S1002_v3.prw}"

    file: str = spec("Profile file, relative to the case file.")
    format: Literal["auto", "simpack", "table"] = spec(
        "simpack: the SIMPACK point format (its spline block's shift, bound, mirror and unit keys applied); table: "
        "two numeric columns; auto: simpack for .prw and .prr, table otherwise.", default="auto")
    columns: tuple[str, str] = spec("Table: the lateral and vertical columns, by header name or 0-based index.",
                                    default=("0", "1"))
    length_unit: Literal["mm", "m", "cm", "um", "in"] = spec("Table: unit of the coordinates.", default="mm")
    y_axis: Literal["outward", "inward"] = spec("Table: direction of the file's lateral axis (outward: towards the "
                                                "field side; a wheel's flange at negative y).", default="outward")
    z_axis: Literal["down", "up"] = spec("Table: direction of the file's vertical axis (the EN 15302 / UIC 519 "
                                         "tables: up).", default="down")
    inclination: str = spec("Rail only: the cant already drawn into the data, as a slope ('1/40', '1:40' or 0.025); "
                            "the track turns the rail by the difference to its own inclination.", default="0")
    smoothing: float = spec("Cut-off wavelength of the smoothing spline (features shorter than this are halved or "
                            "more; 0 interpolates the points) [m].", dimension="length", default=0.0, minimum=0.0)


@dataclass(frozen=True, kw_only=True)
class RailContactModelSpec:
    """A wheelset on a track for contact geometry alone (no dynamics): the wheel and rail profiles,
    both sides alike, placed by gauge, rail inclination and flange-back spacing. A case that gives
    a rolling-radius-difference table in ``contact.delta_r_table`` leaves out the profiles."""

    __example__ = "{type: rail_contact, wheel: S1002, rail: UIC60, inclination: 1/40}"

    type: Literal["rail_contact"] = spec("Model kind.")
    wheel: str | RailProfileFileSpec | None = spec(
        "Wheel profile: the built-in S1002 (EN 13715), or a profile file.", default=None,
        default_doc="required unless contact.delta_r_table is given")
    rail: str | RailProfileFileSpec | None = spec(
        "Rail profile: the built-in UIC60 (60E1, EN 13674-1; also written 60E1), or a profile file.", default=None,
        default_doc="required unless contact.delta_r_table is given")
    inclination: str | None = spec("Rail inclination towards the track centre as a slope: '1/40', '1:40', 0.025, "
                                   "or 0 for upright rails.", default=None,
                                   default_doc="required with profiles (unless every analyses.contact_geometry entry "
                                               "gives its own)")
    gauge: float = spec("Track gauge between the gauge points [m].", dimension="length", default=1.435,
                        minimum=1.0, maximum=2.0, exclusive=True)
    gauge_height: float = spec("Depth of the gauge point below the top of the rail [m].", dimension="length",
                               default=0.014, minimum=0.0, maximum=0.05)
    rail_origin: float | None = spec("Instead of the gauge: the rail profile's origin at this distance from the "
                                     "track centre, at the top-of-rail height (profiles in a frame of their own, as "
                                     "the EN 15302 benchmark's) [m].", dimension="length", default=None, minimum=0.0,
                                     exclusive=True)
    flange_back_spacing: float = spec("Distance between the backs of the two flanges [m].", dimension="length",
                                      default=1.360, minimum=1.0, maximum=2.0, exclusive=True)
    flange_back_position: float = spec("Lateral coordinate of the flange back in the wheel profile (S1002: 70 mm "
                                       "inside the tape circle) [m].", dimension="length", default=-0.070)
    nominal_radius: float = spec("Nominal rolling radius r0 of both wheels at the tape circle [m].",
                                 dimension="length", default=0.46, minimum=0.2, maximum=0.8, exclusive=True)


@dataclass(frozen=True, kw_only=True)
class DeltaRColumnsSpec:
    """Which columns of a rolling-radius-difference table hold y and delta r."""

    y: str = spec("Lateral displacement of the wheelset (to the left): header name or 0-based index.", default="y")
    delta_r: str = spec("Rolling-radius difference r_left - r_right: header name or 0-based index.", default="delta_r")


@dataclass(frozen=True, kw_only=True)
class ContactSpec:
    """Contact geometry given as data instead of computed from profiles."""

    __example__ = "{delta_r_table: data/rail/en15302_E1_delta_r.csv, columns: {y: y_mm, delta_r: delta_r_mm}}"

    delta_r_table: str = spec("Rolling-radius-difference table delta r(y) (CSV/DAT, comment lines #, % or !), "
                              "relative to the case file; straight lines between its rows.")
    columns: DeltaRColumnsSpec = spec("The table's columns.", default_factory=DeltaRColumnsSpec)
    length_unit: Literal["mm", "m"] = spec("Unit of y and delta r in the file.", default="mm")


@dataclass(frozen=True, kw_only=True)
class ConicityReferenceColumnsSpec:
    """Which columns of a reference conicity table hold what (header names or 0-based indices)."""

    amplitude: str = spec("Amplitude A.", default="0")
    tan_gamma_e: str = spec("Reference equivalent conicity.", default="1")
    upper: str | None = spec("Upper limit of the tolerance band (null: no band).", default="2")
    lower: str | None = spec("Lower limit of the tolerance band (null: no band).", default="3")


@dataclass(frozen=True, kw_only=True)
class ConicityReferenceSpec:
    """Someone else's equivalent conicity vs amplitude (e.g. the EN 15302 benchmark with its
    tolerance band), compared at its own amplitudes."""

    __example__ = "{file: data/rail/en15302_ben_E1.dat}"

    file: str = spec("Reference table (whitespace or comma separated), relative to the case file.")
    columns: ConicityReferenceColumnsSpec = spec("The table's columns.", default_factory=ConicityReferenceColumnsSpec)
    amplitude_unit: Literal["mm", "m"] = spec("Unit of the amplitudes in the file.", default="mm")


@dataclass(frozen=True, kw_only=True)
class ContactGeometrySpec:
    """Wheel/rail contact geometry of the case's wheelset: rolling-radius difference, contact
    angles, roll coefficient and contact points vs lateral displacement (rigid contact, yaw-free
    wheelset), equivalent conicity vs amplitude (EN 15302) and Klingel's wavelength."""

    __example__ = "{name: inclination_1_40, inclination: 1/40, amplitudes: [1 mm, 2 mm, 3 mm]}"

    name: str | None = spec("Entry name (tables and report).", default=None,
                            default_doc="contact (one entry), contact1, contact2, ... (a list)")
    inclination: str | None = spec("Profiles: rail inclination of this entry, replacing model.inclination.",
                                   default=None, default_doc="model.inclination")
    gauge: float | None = spec("Profiles: track gauge of this entry, replacing model.gauge [m].", dimension="length",
                               default=None, minimum=1.0, maximum=2.0, exclusive=True, default_doc="model.gauge")
    lateral_range: tuple[float, float] = spec("Profiles: lateral displacements tabulated, [least, greatest] [m].",
                                              dimension="length", default=(-0.010, 0.010))
    lateral_step: float = spec("Profiles: step of the tabulated lateral displacements (jumps of the contact point are "
                               "refined to 0.1 um) [m].", dimension="length", default=1.0e-4, minimum=0.0,
                               exclusive=True)
    roll: Literal["solved", "level"] = spec("Profiles: wheelset roll solved for rigid contact on both wheels, or held "
                                            "level (the EN 15302 Annex E tables were computed level).", default="solved")
    contact_points_at: tuple[float, ...] = spec("Profiles: lateral displacements whose contact points are listed and "
                                                "drawn [m].", dimension="length",
                                                default=(0.0, 0.002, 0.004, 0.006, 0.008))
    amplitudes: tuple[float, ...] | None = spec("Amplitudes A (half the peak-to-peak lateral motion) of the equivalent "
                                                "conicity [m].", dimension="length", default=None, minimum=0.0,
                                                exclusive=True, default_doc="0.5 mm to 6 mm in 0.5 mm steps")
    method: Literal["klingel", "harmonic"] = spec(
        "klingel: EN 15302 Annex B (the wavelength of the non-linear kinematic motion); harmonic: the first harmonic "
        "of delta r over a cycle (describing function).", default="klingel")
    reference: ConicityReferenceSpec | None = spec("Reference conicity with its tolerance band, compared at its "
                                                   "amplitudes.", default=None)


# the built-in model kinds (the key reference documents them); mechsim.models.register adds kinds
# to this union at run time (mechsim.case.registry)
ModelSpec = (LumpedModelSpec | StateSpaceModelSpec | SecondOrderModelSpec | MultibodyModelSpec | StewartModelSpec
             | RailContactModelSpec)


# --------------------------------------------------------------------------- actuators
@dataclass(frozen=True, kw_only=True)
class ForceSourceSpec:
    """An ideal drive: the command times ``gain`` is the force or torque on the model input,
    optionally through a first-order lag (a current loop reduced to its time constant)."""

    __example__ = "{type: force_source, input: F, gain: 35.15, max_command: 10}"

    type: Literal["force_source"] = spec("Actuator kind.")
    input: str = spec("Model input (force or torque) the actuator drives.")
    gain: float = spec("Force or torque per unit of command (e.g. a drive gain in N/V).", default=1.0, quantity=True)
    time_constant: float = spec("First-order lag from command to force [s]; 0 for none.", dimension="time", default=0.0, minimum=0.0)
    max_command: float | None = spec("Command saturation, symmetric [command units].", default=None, quantity=True, minimum=0.0, exclusive=True)
    command_unit: str = spec("Unit of the command, for tables and plots (e.g. V).", default="1")


@dataclass(frozen=True, kw_only=True)
class SynchronousMotorSpec:
    """A synchronous (or linear synchronous) motor with its field-oriented current loop reduced to a
    first-order lag from current set-point to torque (SICOMAT II.D). The command is the current
    set-point; it is limited by ``max_current`` and, at speed, by the voltage left after the
    back-EMF: |i| <= (supply_voltage - back_emf_constant*|w|) / resistance in the motoring direction."""

    __example__ = "{type: synchronous, input: motor_force, torque_constant: 120, current_time_constant: 0.4 ms, max_current: 30}"

    type: Literal["synchronous"] = spec("Actuator kind.")
    input: str = spec("Model input (force or torque) the motor drives.")
    torque_constant: float = spec("Torque (or force) per ampere, k_t [N*m/A or N/A].", quantity=True, minimum=0.0, exclusive=True)
    current_time_constant: float = spec("Time constant of the closed current loop [s].", dimension="time", minimum=0.0)
    max_current: float = spec("Current set-point limit (peak) [A].", dimension="current", minimum=0.0, exclusive=True)
    supply_voltage: float | None = spec("DC-bus voltage available to the current loop [V].", dimension="voltage", default=None, minimum=0.0, exclusive=True, default_doc="no voltage limit")
    resistance: float = spec("Winding resistance per phase (for the voltage limit) [ohm].", dimension="resistance", default=0.0, minimum=0.0)
    back_emf_constant: float | None = spec("Back-EMF constant k_e [V*s/rad or V*s/m].", default=None, quantity=True, minimum=0.0, default_doc="torque_constant (SI)")


@dataclass(frozen=True, kw_only=True)
class DcMotorSpec:
    """A DC motor: L di/dt = u - R i - k_e w, torque k_t i. The command is the armature voltage
    (from the speed loop, or from a current loop when the control has one)."""

    __example__ = "{type: dc_motor, input: T, resistance: 1.2, inductance: 2 mH, torque_constant: 0.05, supply_voltage: 24}"

    type: Literal["dc_motor"] = spec("Actuator kind.")
    input: str = spec("Model input (torque) the motor drives.")
    resistance: float = spec("Armature resistance R [ohm].", dimension="resistance", minimum=0.0, exclusive=True)
    inductance: float = spec("Armature inductance L [H].", dimension="inductance", minimum=0.0, exclusive=True)
    torque_constant: float = spec("Torque constant k_t [N*m/A].", quantity=True, minimum=0.0, exclusive=True)
    back_emf_constant: float | None = spec("Back-EMF constant k_e [V*s/rad].", default=None, quantity=True, minimum=0.0, default_doc="torque_constant")
    supply_voltage: float = spec("Supply voltage: the voltage command saturates at +-supply [V].", dimension="voltage", minimum=0.0, exclusive=True)
    max_current: float | None = spec("Current limit of the drive (applies to a current loop's set-point) [A].", dimension="current", default=None, minimum=0.0, exclusive=True)


@dataclass(frozen=True, kw_only=True)
class BldcMotorSpec:
    """A PM brushless DC motor with six-step commutation (seed 000, Hetmanczyk et al.).

    ``constant_current``: the equivalent DC motor U_d = 2 R I + 2 K_fp w, T_e = 2 K_fp I.
    ``modified``: adds the commutation slope of the mechanical characteristic,
    w = w_i / (1 + k_ch T_e) with k_ch = m p L / (8 pi K_fp^2)."""

    __example__ = "{type: bldc, input: T, phase_resistance: 0.12, phase_inductance: 0.25 mH, phase_constant: 26 mV*s/rad, pole_pairs: 4, supply_voltage: 24}"

    type: Literal["bldc"] = spec("Actuator kind.")
    input: str = spec("Model input (torque) the motor drives.")
    phase_resistance: float = spec("Phase resistance R [ohm].", dimension="resistance", minimum=0.0, exclusive=True)
    phase_inductance: float = spec("Phase inductance L [H].", dimension="inductance", minimum=0.0, exclusive=True)
    phase_constant: float = spec("Phase excitation coefficient K_fp of the flat EMF section [V*s/rad].", dimension="torque_constant", minimum=0.0, exclusive=True)
    pole_pairs: int = spec("Pole pairs p.", minimum=1)
    phases: int = spec("Number of phases m.", default=3, minimum=1)
    supply_voltage: float = spec("DC supply U_DC; the PWM voltage command saturates at +-U_DC [V].", dimension="voltage", minimum=0.0, exclusive=True)
    model: Literal["constant_current", "modified"] = spec("Which motor model to simulate.", default="modified")
    max_current: float | None = spec("Current limit of the drive (applies to a current loop's set-point) [A].", dimension="current", default=None, minimum=0.0, exclusive=True)


ActuatorSpec = ForceSourceSpec | SynchronousMotorSpec | DcMotorSpec | BldcMotorSpec


# --------------------------------------------------------------------------- control
@dataclass(frozen=True, kw_only=True)
class PositionLoopSpec:
    """Outer P position loop: v_set = gain*(r - y) + velocity_feedforward * dr/dt."""

    measured: str = spec("Model output used as position feedback.")
    gain: float = spec(
        "Position loop gain K_v: speed set-point per position error [1/s when position and speed are "
        "measured on the same coordinate; include the transmission ratio otherwise].",
        quantity=True, minimum=0.0, exclusive=True)
    velocity_feedforward: float = spec("Velocity feed-forward factor (0 to 1).", default=0.0, minimum=0.0)
    acceleration_feedforward: float = spec("Acceleration feed-forward added to the command [command per m/s^2 or per rad/s^2].", default=0.0, quantity=True)
    max_velocity: float | None = spec("Speed set-point limit [m/s or rad/s].", default=None, quantity=True, minimum=0.0, exclusive=True)
    sample_time: float | None = spec("Period of this loop [s].", dimension="time", default=None, minimum=0.0, exclusive=True, default_doc="control.sample_time")
    resolution: float | None = spec("Encoder quantization of the position measurement [m or rad per count].", default=None, quantity=True, minimum=0.0, exclusive=True, default_doc="not quantized")


@dataclass(frozen=True, kw_only=True)
class SpeedLoopSpec:
    """Speed loop: PI (u = kp e + kp/ti integral e), IP (u = kp/ti integral e - kp y) or P."""

    __exactly_one__ = (("measured", "from_position"),)

    measured: str | None = spec("Model output used as speed feedback.", default=None)
    from_position: Literal["backward", "fir2"] | None = spec(
        "Derive the speed from the (quantized) position measurement instead: 'backward' "
        "(q_k - q_k-1)/T, 'fir2' the two-tap FIR filter then a difference, (q_k - q_k-2)/(2T).",
        default=None,
    )
    structure: Literal["PI", "IP", "P"] = spec("Controller structure.", default="PI")
    kp: float = spec("Proportional gain [command units per m/s or rad/s].", quantity=True, minimum=0.0, exclusive=True)
    ti: float | None = spec("Integral time constant [s] (PI and IP).", dimension="time", default=None, minimum=0.0, exclusive=True)
    anti_windup: Literal["clamping", "none"] = spec("Anti-windup: stop integrating while the command saturates.", default="clamping")
    sample_time: float | None = spec("Period of this loop [s].", dimension="time", default=None, minimum=0.0, exclusive=True, default_doc="control.sample_time")


@dataclass(frozen=True, kw_only=True)
class CurrentLoopSpec:
    """PI current loop of a DC or BLDC motor: the speed loop's command becomes a current set-point."""

    kp: float = spec("Proportional gain [V/A].", quantity=True, minimum=0.0, exclusive=True)
    ti: float = spec("Integral time constant [s].", dimension="time", minimum=0.0, exclusive=True)
    sample_time: float | None = spec("Period of this loop [s].", dimension="time", default=None, minimum=0.0, exclusive=True, default_doc="control.sample_time")


@dataclass(frozen=True, kw_only=True)
class ControlSpec:
    """CNC cascade control (SICOMAT II.E): P position -> PI/IP/P speed -> (current) -> actuator."""

    type: Literal["cascade"] = spec("Controller kind.")
    sample_time: float | None = spec("Controller period; omit for a continuous controller [s].", dimension="time", default=None, minimum=0.0, exclusive=True, default_doc="continuous")
    delay: int = spec("Computation delay of the command, in samples of the fastest loop.", default=0, minimum=0)
    position: PositionLoopSpec | None = spec("Position loop (omit for speed control).", default=None)
    speed: SpeedLoopSpec = spec("Speed loop.")
    current: CurrentLoopSpec | None = spec("Current loop (DC and BLDC motors only).", default=None)


# --------------------------------------------------------------------------- signals
@dataclass(frozen=True, kw_only=True)
class ConstantSignal:
    """A constant ``value`` for the whole run."""

    type: Literal["constant"] = spec("Signal kind.")
    value: float = spec("Value [SI of the target].", quantity=True)


@dataclass(frozen=True, kw_only=True)
class StepSignal:
    """``value`` from ``time`` on (``initial`` before)."""

    type: Literal["step"] = spec("Signal kind.")
    value: float = spec("Final value [SI of the target].", quantity=True)
    initial: float = spec("Value before the step.", default=0.0, quantity=True)
    time: float = spec("Step time [s].", dimension="time", default=0.0)


@dataclass(frozen=True, kw_only=True)
class RampSignal:
    """``slope * (t - time)`` from ``time`` on, limited to ``final`` if given."""

    type: Literal["ramp"] = spec("Signal kind.")
    slope: float = spec("Slope [SI of the target per s].", quantity=True)
    time: float = spec("Start time [s].", dimension="time", default=0.0)
    final: float | None = spec("Value at which the ramp stops.", default=None, quantity=True)


@dataclass(frozen=True, kw_only=True)
class TrapezoidSignal:
    """Point-to-point move with a trapezoidal velocity profile (bang-bang acceleration)."""

    type: Literal["trapezoid"] = spec("Signal kind.")
    distance: float = spec("Travel [m or rad] (negative moves backwards).", quantity=True)
    max_velocity: float = spec("Velocity limit [m/s or rad/s].", quantity=True, minimum=0.0, exclusive=True)
    max_acceleration: float = spec("Acceleration limit [m/s^2 or rad/s^2].", quantity=True, minimum=0.0, exclusive=True)
    time: float = spec("Start time [s].", dimension="time", default=0.0)
    start: float = spec("Start position.", default=0.0, quantity=True)


@dataclass(frozen=True, kw_only=True)
class JerkLimitedSignal:
    """Point-to-point move with limited velocity, acceleration and jerk (seven segments)."""

    type: Literal["jerk_limited"] = spec("Signal kind.")
    distance: float = spec("Travel [m or rad].", quantity=True)
    max_velocity: float = spec("Velocity limit.", quantity=True, minimum=0.0, exclusive=True)
    max_acceleration: float = spec("Acceleration limit.", quantity=True, minimum=0.0, exclusive=True)
    max_jerk: float = spec("Jerk limit.", quantity=True, minimum=0.0, exclusive=True)
    time: float = spec("Start time [s].", dimension="time", default=0.0)
    start: float = spec("Start position.", default=0.0, quantity=True)


@dataclass(frozen=True, kw_only=True)
class SineSignal:
    """``offset + amplitude * sin(2 pi frequency (t - time) + phase)`` from ``time`` on."""

    type: Literal["sine"] = spec("Signal kind.")
    amplitude: float = spec("Amplitude.", quantity=True)
    frequency: float = spec("Frequency [Hz].", dimension="frequency", minimum=0.0, exclusive=True)
    phase: float = spec("Phase [rad].", dimension="angle", default=0.0)
    offset: float = spec("Offset.", default=0.0, quantity=True)
    time: float = spec("Start time [s].", dimension="time", default=0.0)


@dataclass(frozen=True, kw_only=True)
class ChirpSignal:
    """Swept sine from ``f0`` to ``f1`` over ``duration`` (linear or logarithmic sweep)."""

    type: Literal["chirp"] = spec("Signal kind.")
    amplitude: float = spec("Amplitude.", quantity=True)
    f0: float = spec("Start frequency [Hz].", dimension="frequency", minimum=0.0, exclusive=True)
    f1: float = spec("End frequency [Hz].", dimension="frequency", minimum=0.0, exclusive=True)
    duration: float = spec("Sweep duration [s].", dimension="time", minimum=0.0, exclusive=True)
    method: Literal["linear", "logarithmic"] = spec("Sweep law.", default="linear")
    time: float = spec("Start time [s].", dimension="time", default=0.0)
    periods: int = spec("Sweeps repeated back to back: a periodic chirp (with a boxcar window one sweep long, an FRF "
                        "estimate free of leakage).", default=1, minimum=1)


@dataclass(frozen=True, kw_only=True)
class TableSignal:
    """A column of a data file (CSV, .mat or .npz), against a time column, times ``scale`` plus ``offset``."""

    __example__ = "{type: table, file: data/DATA_EMPS.mat, time: t, value: qg}"

    type: Literal["table"] = spec("Signal kind.")
    file: str = spec("Data file, relative to the case file.")
    time: str = spec("Name of the time column [s].")
    value: str = spec("Name of the value column.")
    scale: float = spec("Factor applied to the values.", default=1.0)
    offset: float = spec("Added after scaling.", default=0.0)
    interpolation: Literal["linear", "previous"] = spec("Between samples: linear, or hold the previous value.", default="linear")


SignalSpec = ConstantSignal | StepSignal | RampSignal | TrapezoidSignal | JerkLimitedSignal | SineSignal | ChirpSignal | TableSignal


@dataclass(frozen=True, kw_only=True)
class DisturbanceSpec:
    """An extra signal: a force on a model input, or an offset added to the controller's command."""

    __exactly_one__ = (("input", "command"),)

    input: str | None = spec("Model input (not the actuator's) driven by the signal.", default=None)
    command: bool | None = spec("Add the signal to the controller command, before saturation (e.g. test pulses injected in the drive).", default=None)
    signal: SignalSpec = spec("The signal.")


@dataclass(frozen=True, kw_only=True)
class InitialStateSpec:
    """Initial positions and velocities of bodies (others start at rest at 0)."""

    position: dict[str, float] = spec("Body name -> initial position [m or rad] (other model kinds: state name -> value).", default_factory=dict, quantity=True)
    velocity: dict[str, float] = spec("Body name -> initial velocity [m/s or rad/s] (other model kinds: state name -> value).", default_factory=dict, quantity=True)


@dataclass(frozen=True, kw_only=True)
class SolverSpec:
    """Time integration. 'auto' propagates piecewise-linear models exactly (zero-order hold) between
    samples, each mode's maps built when the run first enters it, and uses RK4 with event location
    for models with smooth non-linear elements; 'rk4' always sub-steps; 'variable' is the
    reference solver: a SciPy variable-step integrator restarted at every mode event (between the
    samples of a sampled controller; the only one for continuous controllers and open loop).
    Multibody and Stewart models: 'auto' and 'hht' are HHT-alpha on the index-3 DAE with fixed
    ``step``; 'variable' is their reference path (index 1 with Baumgarte stabilisation, SciPy's
    ``variable_method`` at ``rtol``/``atol``)."""

    method: Literal["auto", "zoh", "rk4", "variable", "hht"] = spec("Integration method.", default="auto")
    substeps: int | None = spec("RK4 sub-steps per sample.", default=None, minimum=1, default_doc="from the fastest eigenvalue (omega*h <= 0.3)")
    rtol: float = spec("Relative tolerance (variable-step solver).", default=1e-8, minimum=0.0, exclusive=True)
    atol: float = spec("Absolute tolerance (variable-step solver).", default=1e-12, minimum=0.0, exclusive=True)
    variable_method: Literal["LSODA", "RK45", "DOP853", "Radau", "BDF"] = spec("SciPy method for 'variable'.", default="LSODA")
    alpha: float = spec("HHT-alpha numerical damping (0: none, the trapezoidal rule; -1/3: most).", default=-0.1,
                        minimum=-1.0 / 3.0, maximum=0.0)
    step: float | None = spec("HHT time step [s].", dimension="time", default=None, minimum=0.0, exclusive=True,
                              default_doc="1 ms; with leg drives the controller's fastest period")


@dataclass(frozen=True, kw_only=True)
class SimulateSpec:
    """A time-domain simulation run."""

    name: str | None = spec("Run name (signal tables, report).", default=None, default_doc="run<i>")
    duration: float | None = spec("Simulated time [s].", dimension="time", default=None, minimum=0.0, exclusive=True, default_doc="length of a table reference")
    reference: SignalSpec | None = spec("Set-point of the outermost loop (position, else speed); without control, the actuator command.", default=None)
    disturbances: tuple[DisturbanceSpec, ...] = spec("Extra input signals.", default=())
    initial: InitialStateSpec = spec("Initial state.", default_factory=InitialStateSpec)
    solver: SolverSpec = spec("Solver options.", default_factory=SolverSpec)
    output_step: float | None = spec("Recording interval [s].", dimension="time", default=None, minimum=0.0, exclusive=True, default_doc="every controller sample")
    motor_model: Literal["constant_current", "modified"] | None = spec("Override the BLDC motor model for this run.", default=None)


def simulation_runs(simulate: SimulateSpec | tuple[SimulateSpec, ...] | None) -> tuple[tuple[str, SimulateSpec], ...]:
    """The runs of an ``analyses.simulate`` section with their names: a run's own ``name``, else
    ``run`` for a single run and ``run1``, ``run2``, ... in a list (the one naming rule)."""
    if simulate is None:
        return ()
    runs = simulate if isinstance(simulate, tuple) else (simulate,)
    listed = isinstance(simulate, tuple) and len(runs) > 1
    return tuple((run.name or (f"run{i + 1}" if listed else "run"), run) for i, run in enumerate(runs))


@dataclass(frozen=True, kw_only=True)
class TorqueSpeedSpec:
    """Static torque-speed characteristic of the case's motor at given supply voltages."""

    voltages: tuple[float, ...] = spec("Supply voltages [V].", dimension="voltage", minimum=0.0, exclusive=True)
    max_torque: float | None = spec("Torque range of the curves [N*m].", default=None, quantity=True, minimum=0.0, exclusive=True, default_doc="stall torque at the highest voltage")
    points: int = spec("Points per curve.", default=60, minimum=2)


# --------------------------------------------------------------------------- analyses
from .rail_vehicle import CriticalSpeedSpec, CurvingSpec  # noqa: E402  (the rail vehicle's analysis, with its model kind)


@dataclass(frozen=True, kw_only=True)
class ModalSpec:
    """Modal analysis: undamped modes from K*phi = omega^2*M*phi, damped modes from the state matrix."""

    modes: int | None = spec(
        "Number of lowest modes to compute.",
        default=None,
        minimum=1,
        default_doc="all modes up to 300 degrees of freedom, the lowest 20 above",
    )
    damped: bool = spec("Also compute damped natural frequencies and damping ratios.", default=True)


@dataclass(frozen=True, kw_only=True)
class ReduceSpec:
    """A model reduction (SICOMAT III.C) with its measured error."""

    __exactly_one__ = (("order", "tol", "fmax", "merge"),)
    __example__ = "{method: balanced, order: 6}"

    method: Literal["balanced", "balanced-dc", "modal", "lumping"] = spec(
        "balanced: balanced truncation; balanced-dc: singular perturbation (DC matched); modal: "
        "eigenmode truncation with static correction; lumping: merge stiffly joined bodies."
    )
    order: int | None = spec("Order (states) of the reduced model; modal: number of modes kept.", default=None, minimum=1)
    tol: float | None = spec("Balanced methods: drop states whose Hankel singular value is below tol * the largest.", default=None, minimum=0.0, exclusive=True)
    fmax: float | None = spec("Modal: keep modes up to this frequency; lumping: couplings stiffer than this may be made rigid [Hz].", dimension="frequency", default=None, minimum=0.0, exclusive=True)
    merge: tuple[tuple[str, ...], ...] | None = spec("Lumping: explicit groups of bodies to merge, e.g. [[structure, secondary]].", default=None)


@dataclass(frozen=True, kw_only=True)
class FrequencySpec:
    """Open- and closed-loop frequency responses, margins and steps of the cascade loops."""

    loops: tuple[Literal["speed", "position"], ...] = spec("Loops to analyse (speed loop with the position loop open).", default=("speed", "position"))


@dataclass(frozen=True, kw_only=True)
class TuneSpec:
    """Controller tuning by SICOMAT's frequency approach or the CNC makers' time approach."""

    method: Literal["frequency", "time"] = spec("Frequency approach (margins at bandwidths from the first flexible mode) or time approach (step overshoots).", default="frequency")
    c_speed: float = spec("Speed bandwidth = 2 pi f_mech / c_speed.", default=4.0, minimum=0.0, exclusive=True)
    c_position: float = spec("Position bandwidth = 2 pi f_mech / c_position.", default=16.0, minimum=0.0, exclusive=True)
    phase_margin_speed: float = spec("Speed-loop phase margin at its bandwidth [rad; write e.g. '45 deg'].", dimension="angle", default=math.radians(45.0), minimum=0.0, exclusive=True, default_doc="45 deg")
    phase_margin_position: float = spec("Least acceptable position-loop phase margin [rad].", dimension="angle", default=math.radians(60.0), minimum=0.0, default_doc="60 deg")
    gain_margin_db: float = spec("Least acceptable gain margin of both loops [dB].", default=6.0, minimum=0.0)
    speed_overshoot: float = spec("Time approach: speed step overshoot for kp (fraction, '10 %').", dimension="dimensionless", default=0.10, minimum=0.0, exclusive=True)
    integral_overshoot: tuple[float, float] = spec("Time approach: overshoot window for ti (fractions).", dimension="dimensionless", default=(0.20, 0.40))
    position_overshoot: float = spec("Time approach: position step overshoot for the position gain (fraction).", dimension="dimensionless", default=0.02, minimum=0.0, exclusive=True)
    min_phase_margin: float = spec("Time approach: least phase margin of both loops' results [rad]; a gain found for an overshoot is lowered until it holds (with gain_margin_db).", dimension="angle", default=math.radians(30.0), minimum=0.0, default_doc="30 deg")


@dataclass(frozen=True, kw_only=True)
class KinematicsSpec:
    """Kinematics of a Stewart platform: the leg lengths of a pose (inverse), the pose of leg
    lengths by damped Newton from the initial pose (forward), and optionally all real poses of
    those leg lengths (monodromy and homotopy continuation on the 40 complex solutions)."""

    __exactly_one__ = (("position", "lengths"),)
    __example__ = "{lengths: [1.0, 0.645275, 1.086284, 1.503439, 1.281933, 0.771071], all: true}"

    position: tuple[float, float, float] | None = spec("Pose: the platform's centre of mass [m].", dimension="length",
                                                       default=None)
    orientation: tuple[float, float, float] | None = spec("Pose: fixed-axis X-Y-Z angles [rad].", dimension="angle",
                                                          default=None, default_doc="the initial orientation")
    lengths: tuple[float, ...] | None = spec("Six leg lengths, base joint point to platform joint point [m].",
                                             dimension="length", default=None, minimum=0.0, exclusive=True)
    all: bool = spec("Also every real forward solution of the leg lengths.", default=False)


# --------------------------------------------------------------------------- parameter studies
@dataclass(frozen=True, kw_only=True)
class SweepParameterSpec:
    """One axis of a sweep grid: the values a case path takes (the grid is every combination)."""

    __exactly_one__ = (("values", "range"),)
    __example__ = '{range: ["2 kg", "20 kg"], count: 10, spacing: log}'

    values: tuple[float, ...] | None = spec("The values [SI of the key, or with its unit: '2e5 N/m'].", default=None,
                                            quantity=True)
    range: tuple[float, float] | None = spec("First and last value of an evenly spaced axis (both included).",
                                             default=None, quantity=True)
    count: int | None = spec("Values of a range.", default=None, minimum=2)
    spacing: Literal["linear", "log"] = spec("Range spacing: even steps, or even ratios (log).", default="linear")


@dataclass(frozen=True, kw_only=True)
class DistributionSpec:
    """A Monte Carlo distribution of one case value."""

    __exactly_one__ = (("normal", "uniform"),)
    __example__ = "{uniform: [0.9, 1.1], relative: true}"

    normal: tuple[float, float] | None = spec("Mean and standard deviation of a normal distribution.", default=None,
                                              quantity=True)
    uniform: tuple[float, float] | None = spec("Lower and upper bound of a uniform distribution.", default=None,
                                               quantity=True)
    relative: bool = spec("The numbers are factors on the case's own value (bare numbers: uniform [0.9, 1.1] is "
                          "+-10 %).", default=False)


@dataclass(frozen=True, kw_only=True)
class MonteCarloSpec:
    """Random points: each case path drawn from its distribution (numpy's PCG64, one stream per path
    from the seed and the path's text, so a path's draws do not depend on the other paths)."""

    __example__ = "{samples: 500, seed: 1, distributions: {model.bodies[load].mass: {normal: [10.8 kg, 0.5 kg]}}}"

    samples: int = spec("Number of points.", minimum=1)
    seed: int = spec("Seed of the random generator (the same seed draws the same points).", minimum=0)
    distributions: dict[str, DistributionSpec] = spec("Case path -> its distribution.")


@dataclass(frozen=True, kw_only=True)
class SensitivitySpec:
    """Global sensitivity indices of each output over uniform bounds of some case paths, by SALib
    (Herman & Usher 2017): Morris elementary effects (mu*, sigma, Campolongo et al. 2007) or Sobol
    first-order and total indices (S1, ST: Saltelli 2002/2010 estimators on a scrambled Sobol
    sequence). The points are SALib's samples, run as any sweep's points (same table, resume)."""

    __example__ = ("{method: sobol, samples: 64, seed: 1, bounds: {model.bodies[load].mass: [5 kg, 20 kg], "
                   "model.couplings[k_load].stiffness: [5e6 N/m, 2e7 N/m]}}")

    method: Literal["morris", "sobol"] = spec("Screening (morris) or variance-based (sobol) indices.")
    samples: int = spec("Morris: trajectories (points: samples x (paths + 1)); sobol: base samples, a power of 2 "
                        "(points: samples x (paths + 2)).", minimum=2)
    seed: int = spec("Seed of the sampler and of the bootstrap confidence intervals (the same seed, the same "
                     "points and indices).", minimum=0)
    bounds: dict[str, tuple[float, float]] = spec("Case path -> [lower, upper] of its uniform range [SI of the key, "
                                                  "or with its unit: '5 kg'].", quantity=True)
    levels: int | None = spec("Morris grid levels (an even number; default 4).", default=None, minimum=2)


@dataclass(frozen=True, kw_only=True)
class SweepSpec:
    """A parameter study (`mechsim sweep`): the case run at many points, each with some values
    replaced (case paths, as in identify) and validated, on Dask workers; one row per point."""

    __exactly_one__ = (("parameters", "monte_carlo", "sensitivity"),)
    __example__ = ("{parameters: {model.couplings[k_load].stiffness: {values: [1e7, 2e7]}}, analyses: [modal], "
                   "outputs: {f1: modal.first_flexible.frequency_hz}}")

    parameters: dict[str, SweepParameterSpec] | None = spec("Grid: case path -> its values.", default=None)
    monte_carlo: MonteCarloSpec | None = spec("Random points instead of a grid.", default=None)
    sensitivity: SensitivitySpec | None = spec("Sensitivity indices (SALib morris/sobol) instead of a grid.", default=None)
    analyses: tuple[Literal["kinematics", "modal", "reduce", "frequency", "tune", "simulate", "torque_speed",
                            "contact_geometry", "critical_speed"], ...] = spec(
        "Analyses run at every point, with the case's settings of each (or their defaults); compare and identify "
        "are not among them (one measured experiment).")
    outputs: dict[str, str] = spec("Column name -> result path of a number: modal.first_flexible.frequency_hz, "
                                   "modal.modes[2].damping_ratio, frequency.speed.phase_margin_deg, "
                                   "frequency.position.step.overshoot_percent, simulate.run.signals[x:load].peak.")


@dataclass(frozen=True, kw_only=True)
class AnalysesSpec:
    """What `mechsim run` does with the case."""

    modal: ModalSpec | None = spec("Modal analysis.", default=None)
    reduce: tuple[ReduceSpec, ...] | None = spec("Model reductions, each reported with its error.", default=None)
    frequency: FrequencySpec | None = spec("Frequency analysis of the control loops.", default=None)
    tune: TuneSpec | None = spec("Controller tuning.", default=None)
    simulate: SimulateSpec | tuple[SimulateSpec, ...] | None = spec("Time-domain simulation run(s).", default=None)
    torque_speed: TorqueSpeedSpec | None = spec("Static torque-speed curves of the motor.", default=None)
    identify: IdentifySpec | None = spec("Physical parameters from the measurement (`mechsim identify`).", default=None)
    kinematics: KinematicsSpec | None = spec("Stewart platform kinematics.", default=None)
    contact_geometry: ContactGeometrySpec | tuple[ContactGeometrySpec, ...] | None = spec(
        "Wheel/rail contact geometry and equivalent conicity (`mechsim rail-contact`).", default=None)
    critical_speed: CriticalSpeedSpec | None = spec("Hunting stability of a rail vehicle: eigenvalues vs speed, "
                                                    "critical speeds (`mechsim critical-speed`).", default=None)
    curving: CurvingSpec | None = spec("Rail vehicle curving runs: displacements, Y/Q, wear numbers.", default=None)
    sweep: SweepSpec | None = spec("Parameter study run by `mechsim sweep` (`mechsim run` leaves it out).", default=None)


# --------------------------------------------------------------------------- measurement
@dataclass(frozen=True, kw_only=True)
class FilterSpec:
    """Zero-phase Butterworth low-pass (forward and backward, as the EMPS paper filters qm)."""

    order: int = spec("Filter order (the zero-phase filter has twice this).", default=4, minimum=1, maximum=12)
    cutoff: float = spec("Cut-off frequency [Hz].", dimension="frequency", minimum=0.0, exclusive=True)


@dataclass(frozen=True, kw_only=True)
class MeasuredSignalSpec:
    """Where a compared signal is in the measurement file and how it becomes SI:
    ``(raw * scale + offset) [unit]``, then optionally filtered and differentiated."""

    __example__ = "{source: EMPS_FEEDBACK.position, unit: mm}"

    source: str = spec("Column or variable (CSV, .mat, .npz), 'MESSAGE.signal' (CAN with a database), "
                       "'PDO.entry' (CAN with a PDO mapping) or channel name (MDF4).")
    unit: str | None = spec("Unit of the raw values after scale and offset (e.g. mm, V, rpm).", default=None,
                            default_doc="from the file (CSV header, MDF channel) or the simulated signal's SI unit")
    scale: float = spec("Factor applied to the raw values.", default=1.0)
    offset: float = spec("Added after scaling.", default=0.0)
    filter: FilterSpec | None = spec("Zero-phase low-pass filter applied before differentiation.", default=None)
    derive: Literal["none", "velocity", "acceleration"] = spec(
        "Differentiate the source once (velocity) or twice (acceleration) by central differences.", default="none")


@dataclass(frozen=True, kw_only=True)
class PdoEntrySpec:
    """One mapped object of a CANopen PDO, in mapping order (packed little-endian, CiA 301)."""

    name: str = spec("Entry name, used as 'PDO.entry' in signal sources.")
    bits: int = spec("Mapped length in bits.", minimum=1, maximum=64)
    signed: bool = spec("Two's complement integer.", default=False)
    scale: float = spec("Physical value per count.", default=1.0)
    object: int | None = spec("Object dictionary index, e.g. 0x6064 (documentation and tables).", default=None, minimum=0, maximum=0xFFFF)
    subindex: int = spec("Object sub-index.", default=0, minimum=0, maximum=255)


@dataclass(frozen=True, kw_only=True)
class PdoSpec:
    """A transmit PDO of a CANopen drive, for CAN logs without a database."""

    name: str = spec("PDO name, used as 'PDO.entry' in signal sources.")
    cob_id: int = spec("COB-ID of the PDO, e.g. 0x181.", minimum=1, maximum=0x7FF)
    entries: tuple[PdoEntrySpec, ...] = spec("Mapped objects in order.")


@dataclass(frozen=True, kw_only=True)
class TriggerSpec:
    """Align by a trigger: the first crossing of ``level`` by a measured signal is put at ``at``."""

    signal: str = spec("Measured signal (a key of measurement.signals).")
    level: float = spec("Trigger level [SI of the signal].", quantity=True)
    edge: Literal["rising", "falling", "either"] = spec("Crossing direction.", default="rising")
    at: float = spec("Simulation time of the trigger [s].", dimension="time", default=0.0)


@dataclass(frozen=True, kw_only=True)
class MeasurementSpec:
    """Measured data compared with a simulation run (one table of named signals in SI)."""

    __example__ = "{file: data/DATA_EMPS.mat, signals: {position: {source: qm}}}"

    file: str = spec("Measurement file relative to the case (.csv .txt .mat .npz, CAN logs .asc .blf .trc .log "
                     "and python-can .csv with a database, .mf4).")
    dbc: str | None = spec("CAN database (DBC, KCD, ARXML, SYM) for CAN logs.", default=None)
    pdo: tuple[PdoSpec, ...] = spec("CANopen PDO mapping, for CAN logs without a database.", default=())
    time: str | None = spec("Time column or variable [s unless its header gives a unit].", default=None, default_doc="time, t or Time")
    separator: str | None = spec("CSV field separator.", default=None, default_doc="detected")
    decimal: str = spec("CSV decimal mark.", default=".")
    allow_gaps: bool = spec("Interpolate over missing values (else a gap is an error).", default=False)
    allow_truncated: bool = spec("Compare what a truncated log holds (a BLF whose header announces more than the file "
                                 "has), with a note in the report naming the fraction read; else a truncated log is an error.",
                                 default=False)
    min_overlap: float = spec("Least fraction of the simulated span (within window) the measurement must cover for "
                              "acceptance ('95 %' or 0.95).", dimension="dimensionless", default=0.95, minimum=0.0,
                              maximum=1.0)
    base_signal: str | None = spec("CAN: signal whose message frames give the common time base.", default=None, default_doc="the first signal")
    merge: Literal["previous", "linear", "nearest"] = spec(
        "CAN: how other messages' values are put on that time base: the last value received, linear between frames, "
        "or the nearest frame.", default="previous")
    time_offset: float = spec("Shift of the measurement: sample at file time t (from its first row) is compared at t + time_offset [s].",
                              dimension="time", default=0.0)
    align: Literal["none", "xcorr"] = spec("Estimate the time offset by cross-correlation (added to time_offset).", default="none")
    align_signal: str | None = spec("Signal used by align: xcorr.", default=None, default_doc="the first signal")
    max_shift: float = spec("Largest offset align: xcorr may find [s].", dimension="time", default=1.0, minimum=0.0, exclusive=True)
    trigger: TriggerSpec | None = spec("Align on a trigger crossing instead of align/time_offset.", default=None)
    run: str | None = spec("Simulation run compared.", default=None, default_doc="the only (or first) run")
    window: tuple[float, float] | None = spec("Compare only within [start, end] of simulation time [s].", dimension="time", default=None)
    grid: Literal["measured", "simulated"] = spec("Common time base: the measured samples, or the simulated ones.", default="measured")
    signals: dict[str, MeasuredSignalSpec] = spec("Simulated signal name -> where it is in the measurement.")


@dataclass(frozen=True, kw_only=True)
class TubeSpec:
    """Tolerance tube around the measured signal (csv-compare / FMPy style): the band spans the
    measured values within +-time of each instant, widened by +-value."""

    __exactly_one__ = (("value", "relative_value"),)

    time: float = spec("Half width in time [s].", dimension="time", minimum=0.0)
    value: float | None = spec("Half width in value [SI of the signal].", default=None, quantity=True, minimum=0.0)
    relative_value: float | None = spec("Half width in value as a fraction of the measured range.", dimension="dimensionless", default=None, minimum=0.0)
    max_outside: float = spec("Largest acceptable fraction of simulated samples outside the tube.", dimension="dimensionless", default=0.0, minimum=0.0, maximum=1.0)


@dataclass(frozen=True, kw_only=True)
class AcceptanceSpec:
    """Pass/fail limits of one compared signal (errors as fractions: '0.0138 %' or 1.38e-4)."""

    __example__ = "{max_relative_error: 0.0138 %}"

    max_relative_error: float | None = spec("‖y − y_sim‖ / ‖y‖ (EMPS paper eq. 11).", dimension="dimensionless", default=None, minimum=0.0)
    max_rmse: float | None = spec("Root-mean-square error [SI of the signal].", default=None, quantity=True, minimum=0.0)
    max_nrmse: float | None = spec("RMSE / measured range (max - min).", dimension="dimensionless", default=None, minimum=0.0)
    max_abs_error: float | None = spec("Largest absolute error [SI of the signal].", default=None, quantity=True, minimum=0.0)
    min_fit_percent: float | None = spec("Least fit 100·(1 − ‖y − y_sim‖ / ‖y − mean(y)‖) [%, a number].", default=None, maximum=100.0)
    min_correlation: float | None = spec("Least Pearson correlation of measured and simulated.", default=None, minimum=-1.0, maximum=1.0)
    tube: TubeSpec | None = spec("Tolerance tube.", default=None)


# --------------------------------------------------------------------------- identification
@dataclass(frozen=True, kw_only=True)
class UnknownSpec:
    """An unknown of the identification: a value of the case, named by its path."""

    __example__ = "{path: model.bodies[load].mass, initial: 90 kg, bounds: [10 kg, 300 kg]}"

    path: str = spec("Case path of the value, a list item by index or label: model.bodies[load].mass, "
                     "model.friction[0].viscous, model.couplings[k_load].stiffness, "
                     "analyses.simulate[estimation].disturbances[offset].signal.value.")
    initial: float | None = spec("Start value of the output-error and FRF fits [SI of the value, or with a unit].",
                                 default=None, quantity=True, default_doc="the value in the case")
    bounds: tuple[float, float] | None = spec("Least and greatest value the fits may take [SI of the value]; an IDIM-LS "
                                              "estimate outside them is flagged.", default=None, quantity=True,
                                              default_doc="the key's own limits (a mass above 0)")
    tied: tuple[str, ...] = spec("Other case paths that take the same value (the offset of the validation run).", default=())


@dataclass(frozen=True, kw_only=True)
class IdentifyProcessingSpec:
    """From measured positions to the inverse model's samples (EMPS paper, section 3): zero-phase
    low-pass, central differences, edge samples dropped, parallel filtering and decimation."""

    __example__ = "{filter: {order: 4, cutoff: 100 Hz}, skip_start: 49, decimate: 10}"

    filter: FilterSpec | None = spec("Zero-phase Butterworth low-pass of the positions before differentiation.", default=None)
    skip_start: int = spec("Samples dropped at the start, after filtering and differentiation.", default=0, minimum=0)
    skip_end: int = spec("Samples dropped at the end.", default=0, minimum=0)
    decimate: int = spec("Parallel filtering and decimation: each column of the observation matrix and the measured forces "
                         "pass the decimation filter (Chebyshev I, order 8, zero phase, cut-off 0.8 times the new "
                         "Nyquist frequency; SciPy's or MATLAB's decimate, see convention) and one sample in this many is "
                         "kept (1: none).", default=1, minimum=1)
    min_speed: float | None = spec("Drop the samples (after decimation) where a friction contact slides slower than this "
                                   "[m/s or rad/s]: at rest and at reversals friction is not the sign law of the model.",
                                   default=None, quantity=True, minimum=0.0, exclusive=True, default_doc="keep every sample")
    time_base: Literal["recorded", "uniform"] = spec(
        "Differentiate on the recorded time stamps, or on the record's mean step (t_end - t_0)/(n - 1): for a record "
        "sampled by a fixed clock whose stamps are rounded or jitter (the EMPS record's t wanders by 2e-5 of a step; a CAN "
        "capture's are arrival times). Steps more than 1 % from the mean are an error.", default="recorded")
    convention: Literal["scipy", "matlab"] = spec(
        "Edges of the zero-phase filters and the samples decimation keeps: scipy (sosfiltfilt, scipy.signal.decimate: "
        "samples 0, r, 2r, ...) or matlab (MATLAB's filtfilt and decimate: transfer functions, an odd extension of 3 times "
        "the filter order, the kept samples ending on the last one), to reproduce results computed in MATLAB, such as the "
        "EMPS paper's.", default="scipy")


@dataclass(frozen=True, kw_only=True)
class OutputErrorSpec:
    """Output error (DIDIM, Gautier et al. 2013): the simulation of the estimation run against the
    measurement, minimised by scipy.optimize.least_squares with finite-difference sensitivities of
    the simulation."""

    start: Literal["idim-ls", "initial"] = spec("Start from the IDIM-LS estimates (every degree of freedom's position "
                                                "measured) or from the initial values.", default="idim-ls")
    max_evaluations: int = spec("Largest number of simulations (sensitivities included).", default=60, minimum=2)
    step: float = spec("Relative finite-difference step of the sensitivities (larger than the effect of the "
                       "encoder quantization on the simulation).", default=1e-3, minimum=0.0, exclusive=True)
    tolerance: float = spec("Stop when the relative change of the cost or of the parameters is below this.", default=1e-5,
                            minimum=0.0, exclusive=True)


@dataclass(frozen=True, kw_only=True)
class FrfSpec:
    """Frequency-response fit: Welch's H1 estimate with its coherence, then the linear model's
    response fitted to it (the complex error weighted by the inverse standard deviation of H1,
    from the coherence and the number of averaged segments)."""

    __example__ = "{input: motor_force, output: sensor_velocity, segment: 1 s, window: boxcar, overlap: 0}"

    input: str = spec("Measured input: a key of measurement.signals named as a model input (force or torque).")
    output: str = spec("Measured output: a key of measurement.signals named as a model output.")
    segment: float = spec("Welch segment length [s]: the frequency resolution is 1/segment.", dimension="time",
                          minimum=0.0, exclusive=True)
    overlap: float = spec("Overlap of the segments (fraction).", dimension="dimensionless", default=0.5, minimum=0.0,
                          maximum=0.95)
    window: Literal["hann", "boxcar"] = spec("Segment window: hann, or boxcar for a periodic excitation of period segment.",
                                             default="hann")
    band: tuple[float, float] | None = spec("Frequency band of the fit [Hz].", dimension="frequency", default=None,
                                            default_doc="1/segment to 0.4 times the sample rate")
    min_coherence: float = spec("Bins of lower coherence are left out of the fit.", dimension="dimensionless", default=0.5,
                                minimum=0.0, maximum=1.0)
    skip: float = spec("Seconds dropped at the start of the record (the transient of the excitation).", dimension="time",
                       default=0.0, minimum=0.0)


@dataclass(frozen=True, kw_only=True)
class IdentifyValidationSpec:
    """A second record the estimates are checked on (cross-validation)."""

    measurement: MeasurementSpec = spec("The validation record, with the same signal names as the case's measurement; its "
                                        "run is the simulation run of that experiment (its disturbances and, for output "
                                        "error, its simulation).")


@dataclass(frozen=True, kw_only=True)
class IdentifySpec:
    """Physical parameters from the measurement: IDIM-LS, output error (DIDIM) or an FRF fit."""

    method: Literal["idim-ls", "output-error", "frf"] = spec(
        "idim-ls: inverse dynamic model and least squares; output-error: the simulation of the experiment fitted to the "
        "measurement; frf: the linear model's frequency response fitted to the measured one.", default="idim-ls")
    parameters: tuple[UnknownSpec, ...] = spec("The unknowns.")
    signals: tuple[str, ...] | None = spec(
        "Measured signals used (keys of measurement.signals): IDIM-LS takes positions (named as position outputs) and "
        "forces (named as model inputs); output error compares these with the simulation.", default=None,
        default_doc="IDIM-LS: the measured position outputs and model inputs; output error: the measured model inputs")
    processing: IdentifyProcessingSpec = spec("IDIM-LS data processing.", default_factory=IdentifyProcessingSpec)
    weighting: Literal["ordinary", "weighted"] = spec(
        "IDIM-LS: ordinary least squares, or each degree of freedom's equations divided by the standard deviation of its "
        "ordinary residual.", default="ordinary")
    friction: Literal["symmetric", "asymmetric"] = spec(
        "IDIM-LS: one viscous and Coulomb coefficient per friction, or one each for positive and negative velocity "
        "(EMPS paper eq. 12; reported as PATH+ and PATH-, not written back).", default="symmetric")
    output_error: OutputErrorSpec = spec("Output-error settings.", default_factory=OutputErrorSpec)
    frf: FrfSpec | None = spec("FRF settings (method frf).", default=None)
    validation: IdentifyValidationSpec | None = spec("A separate record to validate the estimates on.", default=None)


# --------------------------------------------------------------------------- the case
@dataclass(frozen=True, kw_only=True)
class CaseSpec:
    """A mechsim case file (format v1)."""

    version: Literal[1] = spec("Case file format version.", default=1)
    name: str | None = spec("Case name (output folder and report title).", default=None, default_doc="file stem")
    description: str = spec("Free text: where the numbers come from, what was chosen.", default="")
    model: ModelSpec = spec("The mechanical system.")
    actuator: ActuatorSpec | None = spec("Motor or drive feeding one model input.", default=None)
    control: ControlSpec | None = spec("Controller closing the loop around the actuator.", default=None)
    analyses: AnalysesSpec = spec("Analyses run by `mechsim run`.", default_factory=AnalysesSpec)
    measurement: MeasurementSpec | None = spec("Measured data compared with a simulation run.", default=None)
    acceptance: dict[str, AcceptanceSpec] = spec("Compared signal name -> pass/fail limits.", default_factory=dict)
    contact: ContactSpec | None = spec("Wheel/rail contact data (a rail_contact model without profiles).", default=None)
