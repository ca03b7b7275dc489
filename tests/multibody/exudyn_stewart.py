"""The same Stewart platform built in Exudyn (an independent engine), for the tests and the benchmark.

Built from a :class:`mechsim.multibody.stewart.StewartPlatform` and its six sine strokes: 13 rigid
bodies with Euler-parameter nodes, spherical joints at both ends of every leg, a generic joint
along each leg with all six axes constrained and the stroke as the offset of its first axis
(the driving constraint on the prismatic coordinate). Exudyn integrates with its generalized-alpha
solver (index 3) at the same step; its reactions come from sensors on the joints.

Only needs ``exudyn`` (the ``test`` extra); nothing in mechsim imports this.
"""

from __future__ import annotations

import math

import numpy as np


def build(platform, amplitudes, *, frequency=1 / (2 * math.pi), step=1e-3, end_time=10.0, spectral_radius=0.8,
          tolerance=1e-10):
    """(SystemContainer, mbs, simulation settings, sensors) of the platform with leg strokes
    ``amplitudes[i] * sin(2 pi frequency t)``; with compliant legs (``platform.leg_stiffness``)
    ``amplitudes`` are the constant stroke offsets the leg springs pull towards."""
    import exudyn as exu
    from exudyn.utilities import (MarkerBodyPosition, ObjectConnectorDistance, ObjectConnectorSpringDamper, ObjectGround,
                                   RigidBodyInertia, SensorBody, SensorObject)

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    ground = mbs.AddObject(ObjectGround())
    from mechsim.models.trajectory import Constant, Sine
    from mechsim.multibody.results import angular_velocities

    # bodies and joints as mechsim describes them; the consistent initial velocities from
    # mechsim's projection (Exudyn starts from the velocities it is given)
    compliant = platform.leg_stiffness is not None
    if compliant:
        system = platform.system(tuple(Constant(a) for a in amplitudes))
    else:
        system = platform.system(tuple(Sine(a, frequency) for a in amplitudes))
    initial = system.assemble().initial
    gravity = list(system.gravity)
    bodies = {}
    for b, body in enumerate(system.bodies):
        q = initial.q[7 * b: 7 * b + 7]
        v = initial.v[7 * b: 7 * b + 7]
        inertia = RigidBodyInertia(mass=body.mass, inertiaTensor=np.array(body.inertia))
        bodies[body.name] = mbs.CreateRigidBody(
            name=body.name, referencePosition=list(body.position), referenceRotationMatrix=np.eye(3), inertia=inertia,
            gravity=gravity, initialVelocity=list(v[:3]), initialAngularVelocity=list(angular_velocities(q[3:], v[3:])),
            nodeType=exu.NodeType.RotationEulerParameters)
    bodies["ground"] = ground
    omega = 2 * math.pi * frequency
    sensors = {}
    drives = []
    for joint in system.joints:
        pair = [bodies[joint.body1], bodies[joint.body2]]
        if joint.kind == "spherical":
            number = mbs.CreateSphericalJoint(name=joint.name, itemNumbers=pair, position=list(joint.point),
                                              useGlobalFrame=True, show=False)
        elif joint.kind == "prismatic":
            # the prismatic joint, and the stroke as a distance constraint between the base point
            # (on the lower body) and the platform point (on the upper body), set before each step
            # (Exudyn passes the step's end time). A generic joint with an offset user function
            # would be the direct way, but this Exudyn version applies a generic joint's offset
            # along the global axes whatever its frame (checked on a one-body model).
            number = mbs.CreatePrismaticJoint(name=joint.name, itemNumbers=pair, position=list(joint.point),
                                              axis=list(joint.axis), useGlobalFrame=True, show=False)
            leg = int(joint.name[3:]) - 1
            named = {body.name: body for body in system.bodies}
            lower, upper = named[joint.body1], named[joint.body2]
            base = platform.geometry.base[leg]
            top = platform.platform_points()[leg]
            m0 = mbs.AddMarker(MarkerBodyPosition(bodyNumber=pair[0], localPosition=list(base - np.array(lower.position))))
            m1 = mbs.AddMarker(MarkerBodyPosition(bodyNumber=pair[1], localPosition=list(top - np.array(upper.position))))
            length = float(np.linalg.norm(top - base))
            if compliant:
                # the leg spring along the prismatic coordinate: the two points stay on the leg axis, so
                # their distance is the initial length plus the stroke
                distance = mbs.AddObject(ObjectConnectorSpringDamper(
                    markerNumbers=[m0, m1], referenceLength=length + float(amplitudes[leg]),
                    stiffness=platform.leg_stiffness, damping=platform.leg_damping))
            else:
                distance = mbs.AddObject(ObjectConnectorDistance(markerNumbers=[m0, m1], distance=length))
                drives.append((distance, length, float(amplitudes[leg])))
            sensors[f"{joint.name}:drive"] = mbs.AddSensor(SensorObject(objectNumber=distance, storeInternal=True,
                                                                        outputVariableType=exu.OutputVariableType.Force))
        else:
            raise ValueError(f"joint kind {joint.kind} not built here")
        kind = exu.OutputVariableType.Force if joint.kind == "spherical" else exu.OutputVariableType.ForceLocal
        sensors[joint.name] = mbs.AddSensor(SensorObject(objectNumber=number, storeInternal=True,
                                                         outputVariableType=kind))
    sensors["platform:position"] = mbs.AddSensor(SensorBody(bodyNumber=bodies["platform"], storeInternal=True,
                                                                outputVariableType=exu.OutputVariableType.Position))
    sensors["platform:rotation"] = mbs.AddSensor(SensorBody(bodyNumber=bodies["platform"], storeInternal=True,
                                                                outputVariableType=exu.OutputVariableType.RotationMatrix))
    sensors["platform:angular_velocity"] = mbs.AddSensor(SensorBody(
        bodyNumber=bodies["platform"], storeInternal=True, outputVariableType=exu.OutputVariableType.AngularVelocity))

    def prestep(mbs, t):
        for number, length, amplitude in drives:
            mbs.SetObjectParameter(number, "distance", length + amplitude * math.sin(omega * t))
        return True

    mbs.SetPreStepUserFunction(prestep)
    mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.timeIntegration.numberOfSteps = int(round(end_time / step))
    settings.timeIntegration.endTime = end_time
    settings.timeIntegration.verboseMode = 0
    settings.timeIntegration.newton.relativeTolerance = tolerance
    settings.timeIntegration.newton.absoluteTolerance = tolerance
    settings.timeIntegration.generalizedAlpha.spectralRadius = spectral_radius
    settings.solution.file.write = False
    settings.solution.sensors.writePeriod = step
    settings.show.statistics = False
    settings.show.computationTime = False
    settings.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    return SC, mbs, settings, sensors


def _leg_axis(system, body):
    for joint in system.joints:
        if joint.kind == "prismatic" and body in (joint.body1, joint.body2):
            return np.array(joint.axis)
    raise ValueError(f"no prismatic joint on {body}")


def run(platform, amplitudes, **options):
    """Solve and return ``(time, {sensor: values})``."""
    SC, mbs, settings, sensors = build(platform, amplitudes, **options)
    mbs.SolveDynamic(settings)
    out = {}
    time = None
    for name, sensor in sensors.items():
        data = mbs.GetSensorStoredData(sensor)
        time = data[:, 0]
        out[name] = data[:, 1:]
    return time, out
