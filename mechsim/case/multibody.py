"""Cross-field checks of the 3-D multibody model kinds (``multibody`` and ``stewart``): names and
references, axes, inertias that a body can have, the units of prescribed motions, and which
analyses and run settings such a model takes. Every problem carries its key path.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

from ..units import check_dimension
from .fields import Context
from .schema import GROUND, CaseSpec, LegDriveSpec, LumpedModelSpec, simulation_runs

_COORDINATES = {"revolute": ("rotation",), "prismatic": ("translation",), "cylindrical": ("translation", "rotation")}
_AXIS_JOINTS = ("revolute", "prismatic", "cylindrical", "fixed")
# signal keys that carry the coordinate's own dimension, its rate and its acceleration
_SIGNAL_KEYS = {"value": 0, "initial": 0, "final": 0, "distance": 0, "start": 0, "amplitude": 0, "offset": 0,
                "slope": 1, "max_velocity": 1, "max_acceleration": 2}
_DIMENSIONS = {"translation": ("length", "velocity", "acceleration"),
               "rotation": ("angle", "angular_velocity", "angular_acceleration")}


def _norm(vector) -> float:
    return math.sqrt(sum(float(x) * float(x) for x in vector))


def inertia_problem(values) -> str | None:
    """Why a given inertia (3 principal values or 3 rows of 3) is no rigid body's, or None."""
    import numpy as np

    if all(not isinstance(v, tuple) for v in values):
        if len(values) != 3:
            return f"give 3 principal values or 3 rows of 3, got {len(values)} numbers"
        matrix = np.diag(values)
    elif all(isinstance(v, tuple) for v in values) and len(values) == 3:
        matrix = np.array(values, dtype=float)
    else:
        return "give 3 principal values or 3 rows of 3 numbers (not a mix)"
    if np.max(np.abs(matrix - matrix.T)) > 1e-12 * max(1.0, float(np.max(np.abs(matrix)))):
        return "the inertia matrix is not symmetric"
    eig = np.linalg.eigvalsh(matrix)
    if eig[0] <= 0:
        return f"the inertia must be positive definite (principal values {', '.join(f'{e:.4g}' for e in eig)} kg*m^2)"
    if eig[0] + eig[1] < eig[2] * (1 - 1e-9):
        return (f"principal values {', '.join(f'{e:.4g}' for e in eig)} kg*m^2 violate the triangle inequality "
                "(the two smaller must add up to at least the largest): no mass distribution has them")
    return None


def _direction(ctx: Context, path: str, vector) -> None:
    if vector is not None and _norm(vector) == 0.0:
        ctx.error(path, "a direction must not be the zero vector")


def _check_signal_units(ctx: Context, path: str, signal, coordinate: str) -> None:
    """Quantities of a prescribed motion against the coordinate's dimension (m or rad)."""
    if signal is None:
        return
    for f in dataclasses.fields(signal):
        order = _SIGNAL_KEYS.get(f.name)
        given = ctx.given_dimensions.get(f"{path}.{f.name}")
        if order is None or given is None:
            continue
        problem = check_dimension(given, _DIMENSIONS[coordinate][order])
        if problem:
            ctx.error(f"{path}.{f.name}", f"{problem} (a {coordinate} is in {'m' if coordinate == 'translation' else 'rad'})")


def _check_starts_at_zero(ctx: Context, path: str, signal, what: str) -> None:
    """A prescribed coordinate is relative to t = 0: it must start at 0 (tables are read later)."""
    import numpy as np

    from ..models.trajectory import from_spec

    if signal is None or signal.type == "table":
        return
    value = float(from_spec(signal).sample(np.zeros(1))[0][0])
    if abs(value) > 1e-9:
        ctx.error(path, f"{what} is relative to its value at t = 0, so the signal must start at 0; it starts at {value:g}")


def _check_table_file(ctx: Context, path: str, signal, base_dir: Path | None) -> None:
    if signal is None or signal.type != "table" or base_dir is None:
        return
    target = Path(signal.file).expanduser()
    target = target if target.is_absolute() else base_dir / target
    if not target.is_file():
        ctx.error(f"{path}.file", f"data file not found: {target}")


def _unique(ctx: Context, items, key: str, what: str) -> None:
    seen: dict[str, int] = {}
    for i, item in enumerate(items):
        name = item.name
        if name in seen:
            ctx.error(f"{key}[{i}].name", f"{what} name {name!r} is used twice (first at {key}[{seen[name]}])")
        seen.setdefault(name, i)
        if ":" in name or not name.strip():
            ctx.error(f"{key}[{i}].name", f"a {what} name must be non-empty and without ':' (signals are <name>:<quantity>)")


def _check_runs(spec: CaseSpec, ctx: Context, inputs: set[str], kind: str, base_dir: Path | None) -> None:
    """What a simulation run of a multibody model may say."""
    runs = spec.analyses.simulate
    listed = isinstance(runs, tuple)
    for index, (_, run) in enumerate(simulation_runs(runs)):
        prefix = f"analyses.simulate[{index}]" if listed else "analyses.simulate"
        if run.reference is not None:
            where = "model.drive" if kind == "stewart" else "model.drivers"
            ctx.error(f"{prefix}.reference", f"a {kind} model has no controller reference; prescribe the motion in {where}")
        if run.initial.position or run.initial.velocity:
            ctx.error(f"{prefix}.initial", f"a {kind} model starts from its assembled initial configuration; give the "
                                           "bodies' positions and velocities in the model section")
        if run.solver.method in ("zoh", "rk4"):
            ctx.error(f"{prefix}.solver.method", f"{run.solver.method!r} integrates lumped plants; a {kind} model takes "
                                                 "hht (or auto) or variable (the reference path)")
        if run.motor_model is not None and kind == "stewart":
            ctx.error(f"{prefix}.motor_model", "choose the motor model of the leg drives with actuator.model")
        for j, d in enumerate(run.disturbances):
            key = f"{prefix}.disturbances[{j}]"
            if d.command:
                ctx.error(f"{key}.command", f"a {kind} model has no controller command to disturb")
            elif d.input is not None and d.input not in inputs:
                ctx.error(f"{key}.input", f"{d.input!r} is not an input of this model; inputs: "
                                          f"{', '.join(sorted(inputs)) or 'none (a joint_force with input: true is one)'}")


def _check_linear_analyses(spec: CaseSpec, ctx: Context, inputs: set[str], why_not: str | None) -> None:
    analyses = spec.analyses
    for key in ("frequency", "tune"):
        if getattr(analyses, key) is not None and spec.actuator is not None and spec.control is not None:
            ctx.error(f"analyses.{key}", "the loops of a multibody model's drives are not analysed yet (frequency and tuning "
                                         "work on lumped drive trains)")
    for key in ("modal", "reduce"):
        if getattr(analyses, key) is not None and why_not is not None:
            ctx.error(f"analyses.{key}", why_not)
    if analyses.reduce and not inputs and why_not is None:
        ctx.error("analyses.reduce", "a reduction compares input-output responses; the model has no inputs (add a "
                                     "joint_force with input: true)")


def _check_independent(ctx: Context, spec, bodies: set[str], key: str) -> None:
    for i, name in enumerate(spec.independent or ()):
        body, _, axis = name.rpartition(":")
        if body not in bodies or axis not in ("x", "y", "z", "phix", "phiy", "phiz"):
            ctx.error(f"{key}.independent[{i}]", f"{name!r} is not a coordinate <body>:x|y|z|phix|phiy|phiz of a body "
                                                 f"({', '.join(sorted(bodies))})")


# ----------------------------------------------------------------------------------------------
def check_multibody_case(spec: CaseSpec, ctx: Context, base_dir: Path | None) -> None:
    """Every problem of a case with ``model: {type: multibody}``."""
    model = spec.model
    _unique(ctx, model.bodies, "model.bodies", "body")
    bodies = {b.name for b in model.bodies}
    for i, body in enumerate(model.bodies):
        if body.name == GROUND:
            ctx.error(f"model.bodies[{i}].name", "'ground' is the fixed frame, not a body")
        problem = inertia_problem(body.inertia)
        if problem:
            ctx.error(f"model.bodies[{i}].inertia", problem)
    if not model.bodies:
        ctx.error("model.bodies", "a multibody model needs at least one body")
    known = bodies | {GROUND}
    _unique(ctx, model.joints, "model.joints", "joint")
    joints = {}
    for i, joint in enumerate(model.joints):
        key = f"model.joints[{i}]"
        joints[joint.name] = joint
        for side, body in enumerate(joint.between):
            if body not in known:
                ctx.error(f"{key}.between[{side}]", f"unknown body {body!r}; bodies: {', '.join(sorted(known))}")
        if joint.between[0] == joint.between[1]:
            ctx.error(f"{key}.between", f"a joint joins two different bodies, not {joint.between[0]!r} to itself")
        if joint.type in ("revolute", "prismatic", "cylindrical") and joint.axis is None:
            ctx.error(key, f"a {joint.type} joint needs its axis")
        if joint.type not in _AXIS_JOINTS and joint.axis is not None:
            ctx.error(f"{key}.axis", f"a {joint.type} joint has no axis" + ("; give axes" if joint.type == "universal" else ""))
        if joint.type == "universal":
            if joint.axes is None:
                ctx.error(key, "a universal joint needs axes: [axis fixed in the first body, axis fixed in the second]")
            else:
                for side, axis in enumerate(joint.axes):
                    _direction(ctx, f"{key}.axes[{side}]", axis)
                a, b = joint.axes
                if _norm(a) and _norm(b) and abs(sum(x * y for x, y in zip(a, b))) > 1e-9 * _norm(a) * _norm(b):
                    ctx.error(f"{key}.axes", "the two cross axes of a universal joint must be perpendicular")
        elif joint.axes is not None:
            ctx.error(f"{key}.axes", f"axes are the cross axes of a universal joint; a {joint.type} joint takes axis")
        _direction(ctx, f"{key}.axis", joint.axis)
        _direction(ctx, f"{key}.reference", joint.reference)
        if joint.reference is not None:
            if joint.axis is None:
                ctx.error(f"{key}.reference", "reference fixes the joint frame about its axis; give axis too")
            elif _norm(joint.axis) and _norm(joint.reference):
                cos = sum(x * y for x, y in zip(joint.axis, joint.reference)) / (_norm(joint.axis) * _norm(joint.reference))
                if abs(cos) > 1 - 1e-9:
                    ctx.error(f"{key}.reference", "reference must not be parallel to the axis")
    driven: dict[tuple[str, str], int] = {}
    for i, driver in enumerate(model.drivers):
        key = f"model.drivers[{i}]"
        joint = joints.get(driver.joint)
        if joint is None:
            ctx.error(f"{key}.joint", f"unknown joint {driver.joint!r}; joints: {', '.join(sorted(joints)) or 'none'}")
            continue
        coordinates = _COORDINATES.get(joint.type, ())
        if not coordinates:
            ctx.error(f"{key}.joint", f"a {joint.type} joint has no coordinate to drive (drive a revolute, prismatic or "
                                      "cylindrical joint)")
            continue
        coordinate = driver.coordinate or coordinates[0]
        if coordinate not in coordinates:
            ctx.error(f"{key}.coordinate", f"a {joint.type} joint has the coordinate(s) {', '.join(coordinates)}")
            continue
        if (joint.name, coordinate) in driven:
            ctx.error(key, f"the {coordinate} of joint {joint.name!r} is already driven by model.drivers[{driven[(joint.name, coordinate)]}]")
        driven[(joint.name, coordinate)] = i
        _check_signal_units(ctx, f"{key}.position", driver.position, coordinate)
        _check_starts_at_zero(ctx, f"{key}.position", driver.position, f"the {coordinate} of joint {joint.name!r}")
        _check_table_file(ctx, f"{key}.position", driver.position, base_dir)
    _unique(ctx, model.forces, "model.forces", "force element")
    inputs = set()
    for i, force in enumerate(model.forces):
        key = f"model.forces[{i}]"
        if force.type in ("spring_damper", "bushing"):
            for side, body in enumerate(force.between):
                if body not in known:
                    ctx.error(f"{key}.between[{side}]", f"unknown body {body!r}; bodies: {', '.join(sorted(known))}")
            if force.between[0] == force.between[1]:
                ctx.error(f"{key}.between", "a force element acts between two different bodies")
            if force.type == "spring_damper" and force.points[0] == force.points[1]:
                ctx.error(f"{key}.points", "the two points coincide: the direction of the force is undefined")
        elif force.type in ("force", "torque"):
            if force.body not in bodies:
                ctx.error(f"{key}.body", f"unknown body {force.body!r}; bodies: {', '.join(sorted(bodies))}")
        else:  # joint_force
            joint = joints.get(force.joint)
            if joint is None:
                ctx.error(f"{key}.joint", f"unknown joint {force.joint!r}; joints: {', '.join(sorted(joints)) or 'none'}")
                continue
            coordinates = _COORDINATES.get(joint.type, ())
            if not coordinates:
                ctx.error(f"{key}.joint", f"a {joint.type} joint has no coordinate to act along")
                continue
            coordinate = force.coordinate or coordinates[0]
            if coordinate not in coordinates:
                ctx.error(f"{key}.coordinate", f"a {joint.type} joint has the coordinate(s) {', '.join(coordinates)}")
                continue
            linear = coordinate == "translation"
            for name, dims in (("value", ("force", "torque")), ("stiffness", ("linear_stiffness", "torsional_stiffness")),
                               ("damping", ("linear_damping", "torsional_damping"))):
                given = ctx.given_dimensions.get(f"{key}.{name}")
                problem = check_dimension(given, dims[0 if linear else 1]) if given is not None else None
                if problem:
                    ctx.error(f"{key}.{name}", f"{problem} (along the {coordinate} of joint {joint.name!r})")
            if force.input:
                inputs.add(force.name)
    _check_independent(ctx, model.linearization, bodies, "model.linearization")
    _check_runs(spec, ctx, inputs, "multibody", base_dir)
    _check_linear_analyses(spec, ctx, inputs, None)


# ----------------------------------------------------------------------------------------------
def leg_drive_model(drive: LegDriveSpec) -> LumpedModelSpec:
    """One leg's drive train as a lumped model: the rotor (inertia of rotor, clutch and screw)
    drives the nut -- the leg's stroke -- through the ball screw with its loss torque; inputs
    ``motor_torque`` (on the rotor) and ``leg_force`` (the leg on the nut), outputs ``stroke``,
    ``stroke_rate`` and ``motor_speed``. The nut has no mass of its own: it moves with the
    upper leg body, which the multibody model carries."""
    from .schema import BodySpec, FrictionSpec, InputSpec, OutputSpec, TransmissionSpec

    friction = (FrictionSpec(body="nut", viscous=drive.viscous),) if drive.viscous > 0 else ()
    return LumpedModelSpec(
        type="lumped",
        bodies=(BodySpec(name="rotor", inertia=drive.rotor_inertia), BodySpec(name="nut", mass=0.0)),
        transmissions=(TransmissionSpec(driver="rotor", driven="nut", pitch=drive.pitch, loss=drive.loss_torque),),
        friction=friction,
        inputs=(InputSpec(name="motor_torque", torque_on="rotor"), InputSpec(name="leg_force", force_on="nut")),
        outputs=(OutputSpec(name="stroke", position_of="nut"), OutputSpec(name="stroke_rate", velocity_of="nut"),
                 OutputSpec(name="motor_speed", velocity_of="rotor")),
    )


def _check_points(ctx: Context, key: str, part) -> None:
    if part.radius is not None:
        if part.angles is None:
            ctx.error(key, "a joint circle needs its six angles")
        elif len(part.angles) != 6:
            ctx.error(f"{key}.angles", f"a 6-6 platform has six joint angles, got {len(part.angles)}")
    elif part.angles is not None:
        ctx.error(f"{key}.angles", "angles place points on the circle of radius; give radius (or points instead)")
    if part.points is not None and len(part.points) != 6:
        ctx.error(f"{key}.points", f"a 6-6 platform has six joint points, got {len(part.points)}")


def check_stewart_case(spec: CaseSpec, ctx: Context, base_dir: Path | None) -> None:
    """Every problem of a case with ``model: {type: stewart}``."""
    from .checks import check_lumped_case

    model = spec.model
    _check_points(ctx, "model.base", model.base)
    _check_points(ctx, "model.platform", model.platform)
    platform = model.platform
    problem = inertia_problem(platform.inertia)
    if problem:
        ctx.error("model.platform.inertia", problem)
    if (platform.height is None) == (platform.position is None):
        ctx.error("model.platform", "give the initial pose by height (level above the base) or by position, one of them")
    for side in ("lower", "upper"):
        part = getattr(model.legs, side)
        if part.inertia is not None:
            transverse = part.inertia[0]
            if abs(part.inertia[1] - transverse) > 1e-12 * max(abs(transverse), 1e-300):
                ctx.error(f"model.legs.{side}.inertia", "a leg body is symmetric about its axis: give (transverse, "
                                                       "transverse, axial) with equal transverse values")
            elif inertia_problem(part.inertia):
                ctx.error(f"model.legs.{side}.inertia", inertia_problem(part.inertia))
    drive = model.drive
    if isinstance(drive, tuple):
        if len(drive) != 6:
            ctx.error("model.drive", f"give six leg strokes (leg 1..6), got {len(drive)}")
        for i, signal in enumerate(drive):
            _check_signal_units(ctx, f"model.drive[{i}]", signal, "translation")
            _check_starts_at_zero(ctx, f"model.drive[{i}]", signal, f"the stroke of leg {i + 1}")
            _check_table_file(ctx, f"model.drive[{i}]", signal, base_dir)
    elif drive is not None:
        given = [name for name in ("x", "y", "z", "rx", "ry", "rz") if getattr(drive.pose, name) is not None]
        if not given:
            ctx.error("model.drive.pose", "give at least one of x, y, z, rx, ry, rz")
        for name in given:
            coordinate = "translation" if name in ("x", "y", "z") else "rotation"
            _check_signal_units(ctx, f"model.drive.pose.{name}", getattr(drive.pose, name), coordinate)
            _check_table_file(ctx, f"model.drive.pose.{name}", getattr(drive.pose, name), base_dir)
    inputs = {f"leg{i}_actuator" for i in range(1, 7)} if model.legs.stiffness is not None else set()
    if model.actuators is not None:
        if model.legs.stiffness is not None:
            ctx.error("model.legs.stiffness", "compliant legs and drive trains together are not supported: the drives "
                                              "move rigid legs (leave out stiffness, or the actuators)")
        for key in ("actuator", "control"):
            if getattr(spec, key) is None:
                ctx.error(key, f"model.actuators puts a drive in every leg: add the {key} section (each leg's "
                               f"{'motor' if key == 'actuator' else 'cascade'})")
        if spec.actuator is not None and spec.actuator.input != "motor_torque":
            ctx.error("actuator.input", f"each leg's motor drives the input motor_torque of its drive train, not "
                                        f"{spec.actuator.input!r}")
        elif spec.actuator is not None:
            # the leg drive is a lumped drive train: its actuator and cascade are checked as such
            check_lumped_case(dataclasses.replace(spec, model=leg_drive_model(model.actuators)), ctx, base_dir)
        if spec.control is not None and spec.control.sample_time is None:
            ctx.error("control.sample_time", "the leg drives are coupled to the multibody model at the controller's "
                                             "samples: give control.sample_time")
    else:
        for key in ("actuator", "control"):
            if getattr(spec, key) is not None:
                ctx.error(key, f"the {key} section drives the legs through model.actuators (a drive train per leg); "
                               "add it, or leave this section out")
    kinematics = spec.analyses.kinematics
    if kinematics is not None:
        if kinematics.lengths is not None and len(kinematics.lengths) != 6:
            ctx.error("analyses.kinematics.lengths", f"give six leg lengths, got {len(kinematics.lengths)}")
        if kinematics.orientation is not None and kinematics.position is None:
            ctx.error("analyses.kinematics.orientation", "an orientation belongs to a pose: give the position too")
    bodies = {"platform"} | {f"leg{i}_{part}" for i in range(1, 7) for part in ("lower", "upper")}
    _check_independent(ctx, model.linearization, bodies, "model.linearization")
    _check_runs(spec, ctx, inputs, "stewart", base_dir)
    why_not = None
    if model.actuators is not None:
        why_not = ("a platform on drive trains has no stiffness of its own to linearise (its controllers hold it); "
                   "modal analysis needs compliant legs (legs.stiffness) without actuators")
    elif model.legs.stiffness is None:
        why_not = ("rigid legs following prescribed strokes leave the platform no degree of freedom; give "
                   "legs.stiffness for modal analysis and reduction")
    _check_linear_analyses(spec, ctx, inputs, why_not)


__all__ = ["check_multibody_case", "check_stewart_case", "inertia_problem", "leg_drive_model"]
