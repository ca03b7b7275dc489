"""Linearisation into minimal coordinates: closed-form modes, geometric stiffness, the interfaces."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from mechsim.analysis.modal import modal_analysis
from mechsim.errors import ModelError
from mechsim.multibody import Body, JointForce, MultibodySystem, Revolute, linearize, static_equilibrium


def _hanging_pendulum(tilt1=0.0, tilt2=0.0):
    """Chrono's double pendulum (unit links), hanging; optionally started tilted."""
    c1, s1, c2, s2 = np.cos(tilt1), np.sin(tilt1), np.cos(tilt2), np.sin(tilt2)
    elbow = np.array([s1, -c1, 0])
    return MultibodySystem(
        bodies=[Body("link1", 1.0, [1, 1, 1], position=0.5 * elbow, orientation=[0, 0, tilt1]),
                Body("link2", 1.0, [1, 1, 1], position=elbow + 0.5 * np.array([s2, -c2, 0]), orientation=[0, 0, tilt2])],
        joints=[Revolute("shoulder", "ground", "link1", [0, 0, 0], axis=[0, 0, 1]),
                Revolute("elbow", "link1", "link2", elbow, axis=[0, 0, 1])],
        forces=[JointForce("elbow_torque", "elbow", external=True)],
        gravity=[0, -10, 0])


def _closed_form_hz():
    # small oscillations in the absolute angles: M = [[I1 + m1 c1^2 + m2 l1^2, m2 l1 c2],
    # [m2 l1 c2, I2 + m2 c2^2]], K = diag((m1 c1 + m2 l1) g, m2 c2 g)
    mass = np.array([[2.25, 0.5], [0.5, 1.25]])
    stiffness = np.diag([15.0, 5.0])
    return np.sqrt(scipy.linalg.eigvalsh(stiffness, mass)) / (2 * np.pi)


def test_hanging_double_pendulum_modes_are_the_closed_form():
    # the whole stiffness here is geometric (gravity acting through the joints' multipliers)
    lin = linearize(_hanging_pendulum().assemble(), equilibrium=True)
    assert lin.equilibrium and lin.model.n_dof == 2
    np.testing.assert_allclose(lin.frequencies_hz(), _closed_form_hz(), rtol=1e-8)
    np.testing.assert_allclose(modal_analysis(lin.model).frequencies_hz, _closed_form_hz(), rtol=1e-8)


def test_equilibrium_search_from_a_tilted_start():
    model = _hanging_pendulum(0.4, -0.3).assemble()
    q, lam, iterations, residual = static_equilibrium(model)
    assert iterations > 0 and residual < 1e-9
    np.testing.assert_allclose(q[[0, 1]], [0, -0.5], atol=1e-10)
    np.testing.assert_allclose(q[[7, 8]], [0, -1.5], atol=1e-10)
    lin = linearize(model, equilibrium=True)
    np.testing.assert_allclose(lin.frequencies_hz(), _closed_form_hz(), rtol=1e-8)


def test_not_at_equilibrium_is_flagged():
    lin = linearize(_hanging_pendulum(0.4, -0.3).assemble())
    assert not lin.equilibrium and lin.residual > 1.0


def test_inputs_outputs_and_state_space():
    lin = linearize(_hanging_pendulum().assemble(), equilibrium=True, independent=["link1:phiz", "link2:phiz"])
    m = lin.model
    assert m.dof_names == ("link1:phiz", "link2:phiz") and m.dof_kinds == ("torsional", "torsional")
    assert m.input_names == ("elbow_torque",) and m.input_units == ("N*m",)
    # a torque at the elbow acts +1 on link 2 and -1 on link 1 (absolute angles)
    np.testing.assert_allclose(m.input_matrix[:, 0], [-1, 1], atol=1e-9)
    out = dict(zip(m.output_names, m.output_position))
    np.testing.assert_allclose(out["elbow:q"], [-1, 1], atol=1e-9)
    np.testing.assert_allclose(out["link2:x"], [1.0, 0.5], atol=1e-9)  # x of link 2's centre: l1 th1 + c2 th2
    assert dict(zip(m.output_names, m.output_units))["link2:rz"] == "rad"
    # static gain of the elbow torque on the elbow angle: from K^-1 B
    ss = m.to_state_space()
    gain = ss.dc_gain()[list(m.output_names).index("elbow:q"), 0]
    expected = np.array([-1, 1]) @ np.linalg.solve(np.diag([15.0, 5.0]), np.array([-1, 1]))
    np.testing.assert_allclose(gain, expected, rtol=1e-7)


def test_bad_independent_coordinates():
    model = _hanging_pendulum().assemble()
    with pytest.raises(ModelError, match="unknown independent coordinate"):
        linearize(model, independent=["link1:theta"])
    with pytest.raises(ModelError, match="do not determine the others"):
        linearize(model, independent=["link1:x", "link1:y"])  # y moves only at second order


def test_reduction_and_tables_work_on_the_linearised_platform():
    # compliant, damped legs: the second-order model goes through the project's balanced
    # reduction unchanged, and a simulation result goes to pandas with named unit columns
    from mechsim.multibody import simulate
    from mechsim.multibody.stewart import seed_platform
    from mechsim.reduction.balanced import balanced_reduction

    platform = seed_platform(base_joint="universal", leg_stiffness=2e6, leg_damping=200.0, actuators=True)
    model = platform.system().assemble()
    lin = linearize(model, equilibrium=True,
                    independent=[f"platform:{a}" for a in ("x", "y", "z", "phix", "phiy", "phiz")])
    assert lin.model.input_names == tuple(f"leg{i}_actuator" for i in range(1, 7))
    full = lin.model.to_state_space()
    assert np.all(full.poles().real < 0)  # damped legs: every mode decays
    result = balanced_reduction(lin.model, order=8)
    assert result.reduced.order == 8 and result.full_order == 12
    # the balanced-truncation guarantee holds on the multibody model
    assert result.hinf_error <= result.error_bound * (1 + 1e-6)
    frame = simulate(model, 0.01, step=1e-3, alpha=-0.1).to_pandas()
    assert "platform:y [m]" in frame.columns and "upper1:Fx [N]" in frame.columns and len(frame) == 11
