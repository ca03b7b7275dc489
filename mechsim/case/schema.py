"""Case file format v1: the typed, frozen description of a system and what to do with it.

Every quantity is held in SI. Each key is declared once here, with its documentation; the key
reference in ``cases/README.md`` is generated from these classes (``mechsim schema``) and a test
keeps the two identical.
"""

from __future__ import annotations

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
    inputs: tuple[InputSpec, ...] = spec("Force and torque inputs.", default=())
    outputs: tuple[OutputSpec, ...] = spec("Outputs (positions, velocities, accelerations).", default=())


ModelSpec = LumpedModelSpec


# --------------------------------------------------------------------------- analyses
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
class AnalysesSpec:
    """What `mechsim run` does with the case."""

    modal: ModalSpec | None = spec("Modal analysis.", default=None)


# --------------------------------------------------------------------------- the case
@dataclass(frozen=True, kw_only=True)
class CaseSpec:
    """A mechsim case file (format v1)."""

    version: Literal[1] = spec("Case file format version.", default=1)
    name: str | None = spec("Case name (output folder and report title).", default=None, default_doc="file stem")
    description: str = spec("Free text: where the numbers come from, what was chosen.", default="")
    model: ModelSpec = spec("The mechanical system.")
    analyses: AnalysesSpec = spec("Analyses run by `mechsim run`.", default_factory=AnalysesSpec)
