"""Builders of the 3-D multibody model kinds: a case's ``model: {type: multibody}`` or
``model: {type: stewart}`` section becomes a System (:mod:`mechsim.multibody.protocol`,
:mod:`mechsim.multibody.drives`).

Both kinds are registered here with their case schema and checks
(:mod:`mechsim.case.multibody`). The builders take the validated section; prescribed motions
that are tables arrive through ``signal(spec, key)`` (the pipeline reads their files), and a
Stewart platform with drive trains takes the case's ``actuator`` and ``control`` sections,
which describe the motor and the cascade of every leg. Problems only the assembled model shows
(a redundant joint, a configuration the drivers cannot reach) are raised as
:class:`CaseModelError` with the key path they belong to.
"""

from __future__ import annotations

import math

from ..case.multibody import check_multibody_case, check_stewart_case, leg_drive_model
from ..case.schema import MultibodyModelSpec, PoseDriveSpec, StewartModelSpec
from ..errors import ModelError
from . import register


class CaseModelError(ModelError):
    """A model that cannot be built, with the case keys it comes from: ``key_problems`` is a
    list of (key path, message); the pipeline turns them into FILE:LINE problems."""

    def __init__(self, problems: list[tuple[str, str]]):
        self.key_problems = list(problems)
        super().__init__("; ".join(f"{path}: {message}" for path, message in self.key_problems))


def _signal(loader, spec, key: str):
    from .trajectory import from_spec

    return loader(spec, key) if loader is not None else from_spec(spec)


def _inertia(values):
    return [list(row) for row in values] if isinstance(values[0], tuple) else list(values)


def _at(key: str, build):
    """Run ``build()``; a ModelError of the library becomes a problem at ``key``."""
    try:
        return build()
    except CaseModelError:
        raise
    except ModelError as error:
        raise CaseModelError([(key, str(error))]) from None


def _assembled(system, key: str):
    """Assemble now, so that a configuration the joints or drivers cannot have is a case problem."""
    _at(key, lambda: system.model)
    return system


@register("multibody", spec=MultibodyModelSpec, check=check_multibody_case)
def build_multibody(spec: MultibodyModelSpec, *, signal=None, actuator=None, control=None):
    """The :class:`~mechsim.multibody.protocol.MultibodyDAE` of a ``multibody`` section."""
    from ..multibody import (AppliedForce, AppliedTorque, Body, Bushing, Cylindrical, Driver, Fixed, JointForce,
                             MultibodySystem, Prismatic, Revolute, Spherical, SpringDamper, Universal)
    from ..multibody.protocol import MultibodyDAE

    bodies = [_at(f"model.bodies[{i}]", lambda b=b: Body(b.name, b.mass, _inertia(b.inertia), position=b.position,
                                                        orientation=b.orientation, velocity=b.velocity,
                                                        angular_velocity=b.angular_velocity))
              for i, b in enumerate(spec.bodies)]
    classes = {"revolute": Revolute, "prismatic": Prismatic, "cylindrical": Cylindrical, "fixed": Fixed}

    def joint(j):
        first, second = j.between
        if j.type == "spherical":
            return Spherical(j.name, first, second, j.at)
        if j.type == "universal":
            return Universal(j.name, first, second, j.at, axis1=j.axes[0], axis2=j.axes[1])
        return classes[j.type](j.name, first, second, j.at, axis=j.axis or (0.0, 0.0, 1.0), reference=j.reference)

    joints = [_at(f"model.joints[{i}]", lambda j=j: joint(j)) for i, j in enumerate(spec.joints)]
    drivers = [_at(f"model.drivers[{i}]", lambda d=d, i=i: Driver(d.joint, _signal(signal, d.position, f"model.drivers[{i}].position"),
                                                                 coordinate=d.coordinate))
               for i, d in enumerate(spec.drivers)]

    def force(f):
        if f.type == "spring_damper":
            return SpringDamper(f.name, f.between[0], f.between[1], f.points[0], f.points[1], f.stiffness, f.damping,
                                f.length, f.preload)
        if f.type == "bushing":
            return Bushing(f.name, f.between[0], f.between[1], f.at, f.stiffness, f.damping, f.rotational_stiffness,
                           f.rotational_damping)
        if f.type == "force":
            return AppliedForce(f.name, f.body, f.force, point=f.at)
        if f.type == "torque":
            return AppliedTorque(f.name, f.body, f.torque)
        return JointForce(f.name, f.joint, value=f.value, external=f.input, coordinate=f.coordinate,
                          stiffness=f.stiffness, damping=f.damping)

    forces = [_at(f"model.forces[{i}]", lambda f=f: force(f)) for i, f in enumerate(spec.forces)]
    system = _at("model", lambda: MultibodySystem(bodies=bodies, joints=joints, drivers=drivers, forces=forces,
                                                  gravity=spec.gravity, name="multibody"))
    return _assembled(MultibodyDAE(system, linearize_about=spec.linearization.about,
                                   independent=spec.linearization.independent), "model.joints")


def stewart_platform(spec: StewartModelSpec, *, compliant_inputs: bool = True):
    """The :class:`~mechsim.multibody.stewart.StewartPlatform` of a ``stewart`` section."""
    import numpy as np

    from ..multibody.kinematics import StewartGeometry
    from ..multibody.stewart import _AXES, LegPart, StewartPlatform, circle_points

    def points(part, key: str):
        if part.points is not None:
            return np.array(part.points, dtype=float)
        return _at(key, lambda: circle_points(part.radius, part.angles, spec.up))

    base = points(spec.base, "model.base")
    plat = points(spec.platform, "model.platform")
    up = _AXES[spec.up]
    position = spec.platform.position if spec.platform.position is not None else spec.platform.height * up
    gravity = spec.gravity if spec.gravity is not None else -9.81 * up

    def part(p):
        return LegPart(p.mass, p.radius, p.length, None if p.inertia is None else list(p.inertia))

    compliant = spec.legs.stiffness is not None
    return _at("model", lambda: StewartPlatform(
        geometry=StewartGeometry(base, plat), platform_mass=spec.platform.mass, platform_inertia=_inertia(spec.platform.inertia),
        position=position, orientation=spec.platform.orientation, lower=part(spec.legs.lower), upper=part(spec.legs.upper),
        base_joint=spec.base_joint, leg_stiffness=spec.legs.stiffness, leg_damping=spec.legs.damping,
        actuators=compliant and compliant_inputs, gravity=gravity, up=spec.up, name="stewart"))


def _strokes(spec: StewartModelSpec, platform, signal):
    """The six stroke motions of ``drive`` (None when there is none)."""
    from ..multibody.stewart import PoseMotion

    drive = spec.drive
    if drive is None:
        return None
    if isinstance(drive, PoseDriveSpec):
        pose = PoseMotion(**{name: _signal(signal, getattr(drive.pose, name), f"model.drive.pose.{name}")
                             for name in ("x", "y", "z", "rx", "ry", "rz") if getattr(drive.pose, name) is not None})
        return _at("model.drive", lambda: platform.strokes_from_pose(pose))
    return tuple(_signal(signal, s, f"model.drive[{i}]") for i, s in enumerate(drive))


@register("stewart", spec=StewartModelSpec, check=check_stewart_case, accepts_actuator=True)
def build_stewart(spec: StewartModelSpec, *, signal=None, actuator=None, control=None):
    """The System of a ``stewart`` section: a :class:`~mechsim.multibody.protocol.MultibodyDAE`
    (legs following ``drive`` by driving constraints, or compliant legs with their springs), or
    with ``actuators`` a :class:`~mechsim.multibody.drives.DrivenStewart`."""
    from ..multibody.protocol import MultibodyDAE
    from .trajectory import Constant

    platform = stewart_platform(spec)
    strokes = _strokes(spec, platform, signal)
    if spec.actuators is not None:
        return _assembled(build_leg_drives(spec, platform, strokes, actuator, control), "model")
    if strokes is None and spec.legs.stiffness is None:
        strokes = tuple(Constant(0.0) for _ in range(6))  # rigid legs held at their initial lengths
    # the platform's pose is the natural set of independent coordinates (the legs follow it)
    independent = spec.linearization.independent or tuple(f"platform:{a}" for a in ("x", "y", "z", "phix", "phiy", "phiz"))
    return _assembled(MultibodyDAE(platform.system(strokes), platform=platform, linearize_about=spec.linearization.about,
                                   independent=independent), "model")


def build_leg_drives(spec: StewartModelSpec, platform, strokes, actuator, control):
    """Six drive trains (the case's ``actuator`` on the ball screw of ``model.actuators``) under
    six cascades (the case's ``control``), on the platform with rigid legs."""
    from ..control.cascade import build_controller
    from ..multibody.drives import DrivenStewart
    from .drivetrain import build_lumped
    from .motor import actuator_model
    from .plant import build_plant

    if actuator is None or control is None:
        raise CaseModelError([("model.actuators", "the leg drives need the actuator and control sections")])
    lumped = build_lumped(leg_drive_model(spec.actuators))
    plant = _at("actuator", lambda: build_plant(lumped, actuator_model(actuator, force_unit="N*m"), "motor_torque"))
    cascade = _at("control", lambda: build_controller(control, plant))
    if not math.isfinite(cascade.base_period or math.nan):
        raise CaseModelError([("control.sample_time", "the leg drives need a sampled controller")])
    return DrivenStewart(platform=platform, plant=plant, controller=cascade, strokes=strokes)


__all__ = ["build_multibody", "build_stewart", "stewart_platform", "CaseModelError"]
