"""Drive-train builder: reflected inertia, couplings with ratios, inputs and outputs."""

import math

import numpy as np
import pytest

from mechsim.case import case_from_text, load_case
from mechsim.errors import CaseError
from mechsim.models.drivetrain import build_lumped
from tests.conftest import CASES


def build(text):
    return build_lumped(case_from_text(text).model)


def test_sicomat_2ms_equivalent_masses_match_paper_equations():
    """SICOMAT eqs. (6), (7): J_eq and M_2eq follow from the elements, not typed in."""
    system = build_lumped(load_case(CASES / "sicomat_2ms.yaml").model)
    j_m, j_am, j_pm, m_c, r_pm = 1.2e-3, 1.0e-4, 2.0e-4, 0.5, 0.030
    j_pc, j_apig, j_pig, r_pig, m_cre, m_load = 8.0e-4, 1.0e-4, 5.0e-4, 0.040, 8.0, 150.0
    j_eq = j_m + j_am + j_pm + m_c * r_pm**2
    m_2eq = m_cre + m_load + (j_pig + j_apig + j_pc) / r_pig**2
    np.testing.assert_allclose(np.diag(system.linear.mass), [j_eq, m_2eq], rtol=1e-12)
    assert system.linear.dof_names == ("rotor", "load")
    # eq. (9): K = k_eq * [[1/n^2, -1/(n R)], [-1/(n R), 1/R^2]] with n = R_pc/R_pm = 2
    n, k = 2.0, 1.5e3
    expected = k * np.array([[1 / n**2, -1 / (n * r_pig)], [-1 / (n * r_pig), 1 / r_pig**2]])
    np.testing.assert_allclose(system.linear.stiffness, expected, rtol=1e-12)


def test_ball_screw_reflects_mass_as_inertia():
    """J_o = m (p/2pi)^2 + J_c (seed 000, matching block eq. 1)."""
    text = """
    model:
      type: lumped
      bodies:
        - {name: motor, inertia: 43.7e-6}
        - {name: nut, mass: 3.0}
      transmissions:
        - {driver: motor, driven: nut, pitch: 5 mm}
      inputs:
        - {name: T, torque_on: motor}
      outputs:
        - {name: x, position_of: nut}
    """
    system = build(text)
    lead = 0.005 / (2 * math.pi)
    np.testing.assert_allclose(system.linear.mass, [[43.7e-6 + 3.0 * lead**2]], rtol=1e-12)
    np.testing.assert_allclose(system.linear.output_position, [[lead]], rtol=1e-12)


def test_geared_two_inertia_frequency():
    """Motor J1 with gear n onto a gearwheel J2, shaft k to load J3: w^2 = k (1/J3 + 1/(n^2 J1 + J2))."""
    j1, j2, j3, n, k = 2e-3, 1e-3, 0.5, 10.0, 4e3
    text = f"""
    model:
      type: lumped
      bodies:
        - {{name: motor, inertia: {j1}}}
        - {{name: wheel, inertia: {j2}}}
        - {{name: load, inertia: {j3}}}
      transmissions:
        - {{driver: motor, driven: wheel, gear_ratio: {n}}}
      couplings:
        - {{between: [wheel, load], stiffness: {k}}}
    """
    from mechsim.analysis.modal import modal_analysis

    system = build(text)
    np.testing.assert_allclose(system.linear.mass[0, 0], j1 + j2 / n**2, rtol=1e-12)
    result = modal_analysis(system.linear, rigid_body_modes=system.rigid_body_modes)
    omega = math.sqrt(k * (1 / j3 + 1 / (n**2 * j1 + j2)))
    assert result.modes[0].rigid_body
    np.testing.assert_allclose(result.modes[1].frequency_hz * 2 * math.pi, omega, rtol=1e-10)


def test_force_between_acts_on_second_with_reaction_on_first():
    text = """
    model:
      type: lumped
      bodies: [{name: a, mass: 1.0}, {name: b, mass: 1.0}]
      couplings: [{between: [a, b], stiffness: 1.0}]
      inputs: [{name: F, force_between: [a, b]}]
    """
    np.testing.assert_array_equal(build(text).linear.input_matrix, [[-1.0], [1.0]])


def test_acceleration_output_in_state_space():
    text = """
    model:
      type: lumped
      bodies: [{name: a, mass: 2.0}]
      couplings: [{between: [ground, a], stiffness: 8.0, damping: 1.0}]
      inputs: [{name: F, force_on: a}]
      outputs: [{name: acc, acceleration_of: a}]
    """
    ss = build(text).linear.to_state_space()
    # a = (F - 8 x - 1 v) / 2
    np.testing.assert_allclose(ss.c, [[-4.0, -0.5]])
    np.testing.assert_allclose(ss.d, [[0.5]])
    assert ss.state_names == ("x:a", "v:a")


def test_floating_chain_counts_rigid_body_mode():
    text = """
    model:
      type: lumped
      bodies: [{name: a, mass: 1.0}, {name: b, mass: 1.0}]
      couplings: [{between: [a, b], stiffness: 1.0}]
    """
    assert build(text).rigid_body_modes == 1


def test_gear_ratio_needs_rotating_bodies():
    text = """
    model:
      type: lumped
      bodies: [{name: a, mass: 1.0}, {name: b, mass: 1.0}]
      transmissions: [{driver: a, driven: b, gear_ratio: 2}]
      inputs: [{name: F, force_on: a}]
    """
    with pytest.raises(CaseError, match="gear_ratio joins two rotating bodies"):
        case_from_text(text)


def test_transmission_loop_is_rejected():
    text = """
    model:
      type: lumped
      bodies: [{name: a, inertia: 1.0}, {name: b, inertia: 1.0}]
      transmissions: [{driver: a, driven: b, gear_ratio: 2}, {driver: b, driven: a, gear_ratio: 2}]
      inputs: [{name: T, torque_on: a}]
    """
    with pytest.raises(CaseError, match="loop"):
        case_from_text(text)


def test_state_space_matches_design_equations():
    system = build_lumped(load_case(CASES / "sicomat_5m4s.yaml").model)
    lin = system.linear
    ss = lin.to_state_space()
    n = lin.n_dof
    minv = np.linalg.inv(lin.mass)
    np.testing.assert_allclose(ss.a[n:, :n], -minv @ lin.stiffness, rtol=1e-12)
    np.testing.assert_allclose(ss.a[n:, n:], -minv @ lin.damping, rtol=1e-12)
    np.testing.assert_allclose(ss.b[n:], minv @ lin.input_matrix, rtol=1e-12)
    np.testing.assert_array_equal(ss.a[:n, n:], np.eye(n))


def test_to_control_keeps_names():
    system = build_lumped(load_case(CASES / "sicomat_5m4s.yaml").model)
    sys_ = system.linear.to_state_space().to_control()
    assert list(sys_.input_labels) == ["motor_force"]
    assert "x:structure" in sys_.state_labels
