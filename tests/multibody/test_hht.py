"""HHT-alpha on the double pendulum and simple bodies: external values, independent formulations,
convergence order, energy, constraints, pieces and inputs."""

from __future__ import annotations

import numpy as np
import pytest

from mechsim.errors import AnalysisError, ModelError
from mechsim.multibody import (
    HHT, Body, JointForce, MultibodySystem, Prismatic, Revolute, Spherical, reference_simulation, simulate,
)

from .conftest import double_pendulum, double_pendulum_ode, energy


@pytest.fixture(scope="module")
def pendulum():
    return double_pendulum().assemble()


def test_double_pendulum_matches_chrono_validation_values(pendulum):
    # refdata/multibody/chrono_hht_algorithm_notes.md: Chrono's test case (alpha = 0, h = 2e-4 s,
    # t = 1 s) and the high-accuracy reference given there for link 2's centre of mass (6 digits)
    sim = HHT(pendulum, step=2e-4, alpha=-0.1)
    sim.advance(1.0)
    r = sim.result()
    actual = [r[name][-1] for name in ("link2:x", "link2:y", "link2:vx", "link2:vy")]
    np.testing.assert_allclose(actual, [-0.569764, -1.290547, -3.511984, 1.029854], atol=2e-6)


def test_double_pendulum_matches_its_minimal_coordinate_equations(pendulum):
    # Lagrange's equations in the two angles, written out independently of mechsim
    t = np.linspace(0, 1, 11)
    x, y, vx, vy = double_pendulum_ode(1.0, t)
    r = simulate(pendulum, 1.0, step=1e-4, alpha=-0.05)
    idx = np.searchsorted(r.time, t - 1e-12)
    for name, ref in (("link2:x", x), ("link2:y", y), ("link2:vx", vx), ("link2:vy", vy)):
        np.testing.assert_allclose(r[name][idx], ref, atol=1e-6, err_msg=name)


@pytest.mark.parametrize("alpha", [-0.05, -0.3])
def test_second_order_convergence_double_pendulum(pendulum, alpha):
    reference = reference_simulation(pendulum, 0.5, t_eval=np.array([0.25, 0.5]))
    errors = {}
    for step in (2e-3, 1e-3, 5e-4):
        r = simulate(pendulum, 0.5, step=step, alpha=alpha)
        idx = np.searchsorted(r.time, reference.time - 1e-12)
        errors[step] = {name: np.max(np.abs(r[name][idx] - reference[name]))
                        for name in ("link2:x", "link2:vy", "link2:ay", "elbow:Fx")}
    for name in errors[2e-3]:
        ratios = [errors[2e-3][name] / errors[1e-3][name], errors[1e-3][name] / errors[5e-4][name]]
        np.testing.assert_allclose(ratios, 4.0, rtol=0.1, err_msg=f"{name}: error ratios {ratios}")


def test_hht_against_reference_path_within_1e6(pendulum):
    reference = reference_simulation(pendulum, 1.0, t_eval=np.linspace(0, 1, 21))
    r = simulate(pendulum, 1.0, step=1e-4, alpha=-0.1)
    idx = np.searchsorted(r.time, reference.time - 1e-12)
    for name in ("link1:x", "link2:y", "link2:vx", "link2:rz", "elbow:Fx", "elbow:Fy", "shoulder:Fy", "elbow:q"):
        scale = np.max(np.abs(reference[name]))
        assert np.max(np.abs(r[name][idx] - reference[name])) <= 1e-6 * scale, name


def test_constraint_residual_below_1e10_at_every_step(pendulum):
    sim = HHT(pendulum, step=1e-3, alpha=-0.1)
    sim.advance(2.0)
    assert sim.stats["max_constraint_residual"] <= 1e-10
    r = sim.result()
    # independent check from the outputs: the elbow stays at link1's tip and link2's end
    tip1 = np.column_stack([r["link1:x"], r["link1:y"]]) + 0.5 * np.column_stack([np.cos(r["link1:rz"]), np.sin(r["link1:rz"])])
    base2 = np.column_stack([r["link2:x"], r["link2:y"]]) - 0.5 * np.column_stack([np.cos(r["link2:rz"]), np.sin(r["link2:rz"])])
    np.testing.assert_allclose(tip1, base2, atol=1e-10)
    np.testing.assert_allclose(np.hypot(r["link1:x"], r["link1:y"]), 0.5, atol=1e-10)


def test_energy_drift_alpha_zero_double_pendulum(pendulum):
    sim = HHT(pendulum, step=2.5e-4, alpha=0.0)
    sim.advance(10.0)
    r = sim.result()
    e = energy(pendulum, r)
    kinetic_peak = np.max(e - _potential(pendulum, r))
    assert kinetic_peak > 10.0  # a large swing (it starts horizontal at rest)
    assert np.max(np.abs(e - e[0])) <= 1e-6 * kinetic_peak


def _potential(model, r):
    return sum(-model.tables.mass[b] * (np.column_stack([r[f"{n}:{a}"] for a in "xyz"]) @ model.tables.gravity)
               for b, n in enumerate(model.body_names))


def test_energy_drift_alpha_zero_free_top():
    top = MultibodySystem(bodies=[Body("top", 1.0, [1, 2, 3], angular_velocity=[1, 0.2, 3])], gravity=[0, 0, 0]).assemble()
    r = simulate(top, 10.0, step=1e-3, alpha=0.0)
    e = energy(top, r)
    assert np.max(np.abs(e - e[0])) <= 1e-6 * e[0]


def _classical_hht(omega, h, alpha, x0, steps):
    """Hilber, Hughes & Taylor (1977) on x'' + omega^2 x = 0, written out: the state
    (x, h v, h^2 a) advances by the amplification matrix of the three formulas
    a_{n+1} = -omega^2 ((1 + alpha) x_{n+1} - alpha x_n) and Newmark's x and v updates."""
    gamma, beta = 0.5 - alpha, 0.25 * (1 - alpha) ** 2
    w2 = (omega * h) ** 2
    # unknowns (x1, hv1, h2a1):  x1 - beta h2a1 = x + hv + (1/2 - beta) h2a
    #                            hv1 - gamma h2a1 = hv + (1 - gamma) h2a
    #                            h2a1 + w2 (1 + alpha) x1 = w2 alpha x
    lhs = np.array([[1, 0, -beta], [0, 1, -gamma], [w2 * (1 + alpha), 0, 1]])
    rhs = np.array([[1, 1, 0.5 - beta], [0, 1, 1 - gamma], [w2 * alpha, 0, 0]])
    amplification = np.linalg.solve(lhs, rhs)
    state = np.array([x0, 0.0, -w2 * x0])
    out = [x0]
    for _ in range(steps):
        state = amplification @ state
        out.append(state[0])
    return np.array(out), np.max(np.abs(np.linalg.eigvals(amplification)))


@pytest.mark.slow
def test_energy_alpha_zero_elastic_pendulum_dense_path():
    # a body on a spring (3-D elastic pendulum, sqrt(k/m) = 20 rad/s): the spring's derivatives go
    # into the iteration matrix (dense LU path), alpha = 0 with the velocity projection; the
    # trapezoidal rule's energy error is O((omega h)^2): 6e-5 at h = 1 ms, below 1e-6 at 0.1 ms
    from mechsim.multibody import SpringDamper

    model = MultibodySystem(bodies=[Body("bob", 0.5, [0.01, 0.02, 0.03], position=[0.3, 0.1, -1.0],
                                         angular_velocity=[0.5, -1.0, 2.0], velocity=[0.4, 0, 0])],
                            forces=[SpringDamper("spring", "ground", "bob", [0, 0, 0], [0.3, 0.1, -0.95], stiffness=200.0,
                                                 length=0.8)],
                            gravity=[0, 0, -9.81]).assemble()
    sim = HHT(model, step=1e-4, alpha=0.0)
    assert sim.linear_solver == "dense" and sim.project_velocities
    sim.advance(10.0)
    r = sim.result()
    spring = 0.5 * 200.0 * (r["spring:length"] - 0.8) ** 2
    e = energy(model, r) + spring
    kinetic = e - spring - _potential(model, r)
    assert np.max(np.abs(e - e[0])) <= 1e-6 * np.max(kinetic)
    assert sim.stats["max_constraint_residual"] <= 1e-10


@pytest.mark.parametrize("alpha", [-1 / 3, -0.1, -0.05])
def test_numerical_damping_is_hilbers(alpha):
    # a 1 kg slider on a 1e8 N/m joint spring, h = 10 ms: omega h = 100, far beyond the
    # resolved range, where HHT damps by its spectral radius (1 + alpha) / (1 - alpha) a step
    from mechsim.models.trajectory import Constant

    model = MultibodySystem(bodies=[Body("b", 1.0, [1, 1, 1])],
                            joints=[Prismatic("p", "ground", "b", [0, 0, 0], axis=[1, 0, 0])],
                            forces=[JointForce("k", "p", stiffness=1e8, reference=Constant(-1e-3))],
                            gravity=[0, 0, 0]).assemble()
    r = simulate(model, 0.3, step=1e-2, alpha=alpha)
    expected, radius = _classical_hht(1e4, 1e-2, alpha, 1e-3, 30)
    np.testing.assert_allclose(r["b:x"] + 1e-3, expected, rtol=0, atol=1e-9)
    assert abs(expected[-1]) < 1e-3 * radius ** 30 * 10
    _, limit = _classical_hht(1e9, 1e-2, alpha, 1e-3, 0)
    np.testing.assert_allclose(limit, (1 + alpha) / (1 - alpha), rtol=1e-4)


def test_advance_in_pieces_equals_one_run():
    # a simple pendulum (regular motion: the chaotic double pendulum would amplify the last-bit
    # differences of the two time grids)
    model = MultibodySystem(bodies=[Body("bob", 1.0, [0.01, 0.01, 0.01], position=[1, 0, 0])],
                            joints=[Revolute("pin", "ground", "bob", [0, 0, 0], axis=[0, 0, 1])],
                            gravity=[0, -9.81, 0]).assemble()
    whole = simulate(model, 0.5, step=1e-3, alpha=-0.1)
    sim = HHT(model, step=1e-3, alpha=-0.1)
    for k in range(1, 11):
        sim.advance(0.05 * k)
    pieces = sim.result()
    np.testing.assert_allclose(pieces.time, whole.time, rtol=0, atol=1e-15)
    np.testing.assert_allclose(pieces.q, whole.q, rtol=0, atol=1e-11)
    # the multipliers agree to the Newton tolerance (1e-10 of the force scale, ~10 N here)
    np.testing.assert_allclose(pieces["pin:Fx"], whole["pin:Fx"], rtol=0, atol=1e-7)
    assert pieces.stats["restarts"] == 0


def test_external_input_held_over_each_piece():
    # a 2 kg slider on a frictionless horizontal prismatic joint, pushed by an input force that
    # the caller changes between pieces: x(t) follows the piecewise-constant force exactly
    slider = MultibodySystem(
        bodies=[Body("slider", 2.0, [0.1, 0.1, 0.1])],
        joints=[Prismatic("rail", "ground", "slider", [0, 0, 0], axis=[1, 0, 0])],
        forces=[JointForce("push", "rail", external=True)], gravity=[0, 0, -9.81]).assemble()
    sim = HHT(slider, step=1e-3, alpha=-0.1)
    x = v = 0.0
    for k, force in enumerate([4.0, -2.0, 1.0]):
        sim.set_input("push", force)
        sim.advance(0.1 * (k + 1))
        x, v = x + v * 0.1 + 0.5 * force / 2.0 * 0.1**2, v + force / 2.0 * 0.1
        np.testing.assert_allclose(sim.state.q[0], x, atol=1e-12)
    r = sim.result()
    np.testing.assert_allclose(r["rail:q"][-1], x, atol=1e-12)
    # the rail carries the weight: vertical reaction on the slider = m g
    np.testing.assert_allclose(r["rail:Fz"], 2.0 * 9.81, rtol=1e-9)
    assert r["push:input"][50] == 4.0 and r["push:input"][150] == -2.0
    with pytest.raises(ModelError, match="no external input 'pull'"):
        sim.set_input("pull", 1.0)


def test_driven_revolute_follows_its_motion_and_reports_the_driving_torque():
    from mechsim.models.trajectory import Sine
    from mechsim.multibody import Driver

    # a rod (m, length 1) on a horizontal axis driven at theta(t) = 0.3 sin(2 pi t):
    # torque = (J_pivot) theta'' + m g (L/2) cos(theta) about the pivot
    rod = MultibodySystem(bodies=[Body("rod", 2.0, [0.001, 2.0 / 12, 2.0 / 12], position=[0.5, 0, 0])],
                          joints=[Revolute("pivot", "ground", "rod", [0, 0, 0], axis=[0, 0, 1])],
                          drivers=[Driver("pivot", Sine(0.3, 1.0))], gravity=[0, -9.81, 0]).assemble()
    r = simulate(rod, 1.0, step=1e-3, alpha=-0.1)
    theta, _, acc = Sine(0.3, 1.0).sample(r.time)
    np.testing.assert_allclose(r["pivot:q"], theta, atol=1e-12)
    j_pivot = 2.0 / 12 + 2.0 * 0.25
    expected = j_pivot * acc + 2.0 * 9.81 * 0.5 * np.cos(theta)
    np.testing.assert_allclose(r["pivot:drive"], expected, atol=2e-5 * np.max(np.abs(expected)))


def test_newton_failure_is_an_error_naming_the_time():
    # a stiff spring with a huge step and one Newton correction allowed: must fail loudly
    from mechsim.multibody import SpringDamper

    model = MultibodySystem(bodies=[Body("m", 1.0, [1, 1, 1], position=[1, 0, 0])],
                            joints=[Spherical("s", "ground", "m", [0, 0, 0])],
                            forces=[SpringDamper("k", "ground", "m", [0, 1, 0], [1, 0, 0], stiffness=1e9, length=0.5)],
                            gravity=[0, 0, 0]).assemble()
    sim = HHT(model, step=0.05, alpha=-0.1, max_iterations=1)
    with pytest.raises(AnalysisError, match=r"did not converge in the step ending at t = "):
        sim.advance(1.0)


def test_bad_integrator_parameters():
    model = double_pendulum().assemble()
    with pytest.raises(ModelError, match=r"alpha must be in \[-1/3, 0\]"):
        HHT(model, step=1e-3, alpha=-0.5)
    with pytest.raises(ModelError, match="step must be > 0"):
        HHT(model, step=0.0)
