"""Assembly, joint equations, force elements and bad input."""

from __future__ import annotations

import numpy as np
import pytest

from mechsim.errors import ModelError
from mechsim.models.trajectory import Sine
from mechsim.multibody import (
    AppliedForce, AppliedTorque, Body, Bushing, Cylindrical, Driver, Fixed, JointForce, MultibodySystem, Prismatic,
    Revolute, Spherical, SpringDamper, Universal, linearize, simulate, static_equilibrium,
)
from mechsim.multibody.rotation import (
    matrix_from_parameters, matrix_from_xyz, parameters_from_matrix, rotation_vector, rotation_vector_matrix, xyz_from_matrix,
)


def test_rotation_conversions_round_trip():
    rng = np.random.default_rng(0)
    for _ in range(50):
        angles = rng.uniform([-3, -1.5, -3], [3, 1.5, 3])
        a = matrix_from_xyz(angles)
        np.testing.assert_allclose(a @ a.T, np.eye(3), atol=1e-15)
        np.testing.assert_allclose(xyz_from_matrix(a), angles, atol=1e-12)
        np.testing.assert_allclose(matrix_from_parameters(parameters_from_matrix(a)), a, atol=1e-14)
        np.testing.assert_allclose(rotation_vector_matrix(rotation_vector(a)), a, atol=1e-12)
    # fixed-axis X-Y-Z: first about global x, then global y, then global z
    np.testing.assert_allclose(matrix_from_xyz([0.3, 0, 0]) @ [0, 1, 0], [0, np.cos(0.3), np.sin(0.3)], atol=1e-15)
    r = matrix_from_xyz([np.pi / 2, np.pi / 2, 0])
    np.testing.assert_allclose(r @ [0, 1, 0], [1, 0, 0], atol=1e-15)  # y -> z (about x), then z -> x (about y)


def _mechanism(joint, moving_position=(0.3, 0.1, 0.2)):
    return MultibodySystem(bodies=[Body("a", 1.0, [0.1, 0.2, 0.3], position=[0.1, 0.0, 0.0], orientation=[0.2, -0.1, 0.4]),
                                   Body("b", 2.0, [0.3, 0.2, 0.25], position=moving_position, orientation=[-0.3, 0.2, 0.1])],
                           joints=[Spherical("base", "ground", "a", [0, 0, 0]), joint], gravity=[0, 0, -9.81])


JOINTS = {
    "spherical": Spherical("j", "a", "b", [0.2, 0.05, 0.1]),
    "universal": Universal("j", "a", "b", [0.2, 0.05, 0.1], axis1=[1, 0, 0], axis2=[0, 0.6, 0.8]),
    "revolute": Revolute("j", "a", "b", [0.2, 0.05, 0.1], axis=[0.2, 0.3, 0.9]),
    "prismatic": Prismatic("j", "a", "b", [0.2, 0.05, 0.1], axis=[0.2, 0.3, 0.9]),
    "cylindrical": Cylindrical("j", "a", "b", [0.2, 0.05, 0.1], axis=[0.2, 0.3, 0.9]),
    "fixed": Fixed("j", "a", "b", [0.2, 0.05, 0.1], axis=[0.2, 0.3, 0.9]),
}
FREEDOMS = {"spherical": 3, "universal": 2, "revolute": 1, "prismatic": 1, "cylindrical": 2, "fixed": 0}


def _random_state(model, rng):
    """A configuration off the constraints, velocities with p.pdot = 0."""
    q = model.initial.q + rng.normal(0, 0.05, model.n)
    v = rng.normal(0, 1.0, model.n)
    for b in range(model.nb):
        p = q[7 * b + 3: 7 * b + 7] / np.linalg.norm(q[7 * b + 3: 7 * b + 7])
        q[7 * b + 3: 7 * b + 7] = p
        v[7 * b + 3: 7 * b + 7] -= p * (p @ v[7 * b + 3: 7 * b + 7])
    return q, v


@pytest.mark.parametrize("kind", sorted(JOINTS))
def test_constraint_jacobian_and_gamma_against_finite_differences(kind):
    model = _mechanism(JOINTS[kind]).assemble()
    rng = np.random.default_rng(5)
    q, v = _random_state(model, rng)
    e = model.evaluate(q, v, 0.0)
    eps = 1e-6
    jac_fd = np.zeros_like(e["jacobian"])
    for c in range(model.n):
        dq = np.zeros(model.n)
        dq[c] = eps
        jac_fd[:, c] = (model.evaluate(q + dq, v, 0.0)["phi"] - model.evaluate(q - dq, v, 0.0)["phi"]) / (2 * eps)
    np.testing.assert_allclose(e["jacobian"], jac_fd, atol=1e-8)
    # gamma = -d^2/ds^2 Phi(q + s v) (the path has qdd = 0; |p| = 1 and p.pdot = 0 at s = 0)
    h = 1e-4
    second = (model.evaluate(q + h * v, v, 0.0)["phi"] - 2 * e["phi"] + model.evaluate(q - h * v, v, 0.0)["phi"]) / h**2
    np.testing.assert_allclose(e["gamma"][: model.mj], -second[: model.mj], atol=1e-5)


@pytest.mark.parametrize("kind", sorted(JOINTS))
def test_each_joint_removes_its_degrees_of_freedom(kind):
    lin = linearize(_mechanism(JOINTS[kind]).assemble())
    assert lin.model.n_dof == 3 + FREEDOMS[kind]


def test_driven_coordinates_angle_and_translation():
    joint = Cylindrical("j", "a", "b", [0.2, 0.05, 0.1], axis=[0.2, 0.3, 0.9])
    base = _mechanism(joint)
    system = MultibodySystem(bodies=base.bodies, joints=base.joints, gravity=base.gravity,
                             drivers=[Driver("j", Sine(0.05, 1.0)), Driver("j", Sine(0.4, 0.5), coordinate="rotation", name="turn")])
    model = system.assemble()
    r = simulate(model, 1.0, step=1e-3, alpha=-0.1)
    np.testing.assert_allclose(r["j:q"], Sine(0.05, 1.0).sample(r.time)[0], atol=1e-12)
    np.testing.assert_allclose(r["j:angle"], Sine(0.4, 0.5).sample(r.time)[0], atol=1e-12)
    assert "turn:drive" in r and r.unit("turn:drive") == "N*m" and r.unit("j:drive") == "N"


def test_reaction_sign_and_joint_frame():
    # a 3 kg body hanging from a revolute joint below the ground: the reaction on the body
    # (second body) is +m g upwards; in the joint frame (axis = global x, f = global y) it
    # appears on the joint frame's axes accordingly
    model = MultibodySystem(bodies=[Body("m", 3.0, [0.1, 0.1, 0.1], position=[0, 0, -0.5])],
                            joints=[Revolute("hinge", "ground", "m", [0, 0, 0], axis=[1, 0, 0], reference=[0, 1, 0])],
                            gravity=[0, 0, -9.81]).assemble()
    r = simulate(model, 0.1, step=1e-3, alpha=-0.1)
    np.testing.assert_allclose(r["hinge:Fz"], 3 * 9.81, rtol=1e-10)
    np.testing.assert_allclose(r["hinge:Fx"], 0, atol=1e-12)
    np.testing.assert_allclose(r["hinge:Mx"], 0, atol=1e-12)
    # joint frame (f, g, a) = (y, z, x): the vertical reaction is along g = v
    np.testing.assert_allclose(r["hinge:Fv"], 3 * 9.81, rtol=1e-10)
    np.testing.assert_allclose(r.reaction("hinge", "joint")[:, 1], 3 * 9.81, rtol=1e-10)


def test_spring_damper_static_deflection():
    # 2 kg on a vertical prismatic guide hanging from a 1000 N/m spring: deflection m g / k
    model = MultibodySystem(bodies=[Body("m", 2.0, [0.1, 0.1, 0.1], position=[0, 0, -1.0])],
                            joints=[Prismatic("guide", "ground", "m", [0, 0, -1.0], axis=[0, 0, 1])],
                            forces=[SpringDamper("spring", "ground", "m", [0, 0, 0], [0, 0, -1.0], stiffness=1000.0,
                                                 damping=5.0)],
                            gravity=[0, 0, -9.81]).assemble()
    q, lam, _, residual = static_equilibrium(model)
    np.testing.assert_allclose(q[2], -1.0 - 2 * 9.81 / 1000, atol=1e-12)
    # dynamics: damped oscillation about it, natural frequency sqrt(k/m) with damping 5 N s/m
    r = simulate(model, 20.0, step=1e-3, alpha=-0.05)
    np.testing.assert_allclose(r["m:z"][-1], -1.0 - 2 * 9.81 / 1000, atol=1e-6)
    np.testing.assert_allclose(r["spring:force"][-1], 2 * 9.81, rtol=1e-5)
    lin = linearize(model, equilibrium=True)
    from mechsim.analysis.modal import modal_analysis

    mode = modal_analysis(lin.model).modes[0]
    np.testing.assert_allclose(mode.frequency_hz, np.sqrt(1000 / 2.0) / (2 * np.pi), rtol=1e-7)
    np.testing.assert_allclose(mode.damping_ratio, 5.0 / (2 * np.sqrt(1000 * 2.0)), rtol=1e-6)


def test_bushing_holds_a_body_like_its_stiffness():
    # a bushing between the ground and a 1 kg body: static sag m g / kz, torque from an applied
    # moment theta = T / k_rot
    model = MultibodySystem(bodies=[Body("m", 1.0, [0.01, 0.01, 0.01])],
                            forces=[Bushing("mount", "ground", "m", [0, 0, 0], stiffness=[1e4, 1e4, 2e4],
                                            rotational_stiffness=[50, 50, 50], damping=[10, 10, 10],
                                            rotational_damping=[0.1, 0.1, 0.1]),
                                    AppliedTorque("twist", "m", [0, 0, 0.5])],
                            gravity=[0, 0, -9.81]).assemble()
    q, _, _, _ = static_equilibrium(model)
    np.testing.assert_allclose(q[2], -9.81 / 2e4, rtol=1e-9)
    angles = xyz_from_matrix(matrix_from_parameters(q[3:7]))
    np.testing.assert_allclose(angles, [0, 0, 0.5 / 50], rtol=1e-9, atol=1e-14)


def test_applied_force_callable_of_time():
    # a free 2 kg body pushed by F(t) = (3 t, 0, 0): x = t^3 / 4 (no gravity)
    model = MultibodySystem(bodies=[Body("m", 2.0, [0.1, 0.1, 0.1])],
                            forces=[AppliedForce("push", "m", lambda t: (3 * t, 0.0, 0.0))], gravity=[0, 0, 0]).assemble()
    r = simulate(model, 1.0, step=1e-3, alpha=-0.1)
    np.testing.assert_allclose(r["m:x"], r.time**3 / 4, atol=1e-9)


def test_driver_start_must_match():
    # joints given by one global point and axis hold at t = 0 by construction; a driver whose
    # motion does not start at the joint's coordinate (0) is a violated constraint, named
    base = _mechanism(Revolute("j", "a", "b", [0.2, 0.05, 0.1], axis=[0, 0, 1]))
    system = MultibodySystem(bodies=base.bodies, joints=base.joints, drivers=[Driver("j", Sine(0.1, 1.0, offset=0.2))])
    with pytest.raises(ModelError, match=r"j \(driver\): violated by 0\.2"):
        system.assemble()


def test_redundant_constraints_are_reported_with_their_joints():
    # two revolute joints with the same axis on one body: 10 equations for 5 independent ones
    system = MultibodySystem(bodies=[Body("door", 5.0, [1, 1, 1], position=[0.5, 0, 1])],
                             joints=[Revolute("upper_hinge", "ground", "door", [0, 0, 2], axis=[0, 0, 1]),
                                     Revolute("lower_hinge", "ground", "door", [0, 0, 0], axis=[0, 0, 1])])
    with pytest.raises(ModelError, match=r"rank 6 for 11 equations.*upper_hinge.*lower_hinge|rank 6 for 11 equations.*lower_hinge.*upper_hinge"):
        system.assemble()


def test_bad_input_is_named():
    with pytest.raises(ModelError, match="mass must be > 0"):
        Body("b", 0.0, [1, 1, 1])
    with pytest.raises(ModelError, match="positive definite"):
        Body("b", 1.0, [1, -1, 1])
    with pytest.raises(ModelError, match="triangle inequality"):
        Body("b", 1.0, [1, 1, 3])
    with pytest.raises(ModelError, match="'ground' is reserved|not 'ground'"):
        Body("ground", 1.0, [1, 1, 1])
    with pytest.raises(ModelError, match="axis1 and axis2 must be perpendicular"):
        Universal("u", "a", "b", [0, 0, 0], axis1=[1, 0, 0], axis2=[1, 1, 0])
    body = Body("b", 1.0, [1, 1, 1])
    with pytest.raises(ModelError, match="unknown body 'c'"):
        MultibodySystem(bodies=[body], joints=[Spherical("s", "ground", "c", [0, 0, 0])])
    with pytest.raises(ModelError, match="spherical joint has no coordinate to drive"):
        MultibodySystem(bodies=[body], joints=[Spherical("s", "ground", "b", [0, 0, 0])], drivers=[Driver("s", Sine(1, 1))])
    with pytest.raises(ModelError, match="body name 'b' is used 2 times"):
        MultibodySystem(bodies=[body, body])
    with pytest.raises(ModelError, match="unknown joint 'x'"):
        MultibodySystem(bodies=[body], forces=[JointForce("f", "x")])


def test_initial_velocities_are_projected_in_the_kinetic_energy_metric():
    # a body (m = 2 kg, J_z = 0.5 kg m^2) on a hinge at the origin, its centre at (1, 0, 0), given
    # v = (0.7, 1.5, 0) and no spin: the one admissible motion is theta' about z with v = (0, theta', 0),
    # w = (0, 0, theta'); the closest in kinetic energy minimises m (0.7^2 + (theta' - 1.5)^2) + J theta'^2:
    # theta' = m 1.5 / (m + J) = 1.2 rad/s
    model = MultibodySystem(bodies=[Body("bob", 2.0, [0.3, 0.3, 0.5], position=[1, 0, 0], velocity=[0.7, 1.5, 0])],
                            joints=[Revolute("pin", "ground", "bob", [0, 0, 0], axis=[0, 0, 1])],
                            gravity=[0, 0, 0]).assemble()
    r = simulate(model, 0.01, step=1e-3, alpha=-0.1)
    np.testing.assert_allclose([r["bob:vx"][0], r["bob:vy"][0], r["bob:wz"][0]], [0.0, 1.2, 1.2], atol=1e-12)
    # no gravity, no force: it turns at that rate (the centre stays on the unit circle)
    np.testing.assert_allclose(r["pin:q"], 1.2 * r.time, atol=1e-10)
    # the angles are described as fixed-axis X-Y-Z angles (the issue asks the description to say so)
    assert "fixed-axis X-Y-Z" in r.signals["bob:rz"].description
