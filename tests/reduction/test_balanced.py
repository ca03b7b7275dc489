"""Balanced truncation against SLICOT, python-control/MATLAB and the NICONET benchmarks; bounds."""

import json

import numpy as np
import pytest
import scipy.io

from mechsim.case import load_case
from mechsim.models.linear import StateSpaceModel
from mechsim.pipeline import build_system
from mechsim.reduction.balanced import BalancedTruncation, balanced_reduction, split_marginal
from mechsim.reduction.base import Responder
from tests.conftest import CASES, ROOT

DATA = ROOT / "tests" / "data"


def ss(a, b, c, d=None):
    a, b, c = (np.asarray(x, dtype=float) for x in (a, b, c))
    d = np.zeros((c.shape[0], b.shape[1])) if d is None else np.asarray(d, dtype=float)
    return StateSpaceModel(a, b, c, d, tuple(f"x{i}" for i in range(a.shape[0])),
                           tuple(f"u{i}" for i in range(b.shape[1])), tuple(f"y{i}" for i in range(c.shape[0])))


def slicot_ab09ad():
    lines = (DATA / "AB09AD.dat").read_text().splitlines()[2:]
    numbers = [float(x) for line in lines for x in line.split()]
    a = np.array(numbers[:49]).reshape(7, 7)
    b = np.array(numbers[49:63]).reshape(7, 2)
    c = np.array(numbers[63:84]).reshape(3, 7)
    return ss(a, b, c)


def test_slicot_ab09ad_hankel_values_and_order():
    """SLICOT AB09AD example: HSV 2.5139 2.0846 1.9178 0.7666 0.5473 0.0253 0.0246, tol 0.1 -> order 5."""
    model = slicot_ab09ad()
    result = balanced_reduction(model, tol=0.1)
    np.testing.assert_allclose(result.hankel_singular_values, [2.5139, 2.0846, 1.9178, 0.7666, 0.5473, 0.0253, 0.0246], atol=5e-5)
    assert result.order == 5


def test_slicot_ab09ad_poles_and_dc_gain_of_reduced_model():
    """Invariants of AB09AD.res's reduced model (Ar, Br, Cr given to 4 decimals)."""
    ar = [[1.3451, 5.0399, 0, 0, 4.5315], [-4.0214, -3.6604, 0, 0, -0.9056], [0, 0, 0.5124, 1.7910, 0],
          [0, 0, -4.2167, -2.9900, 0], [1.2402, 1.6416, 0, 0, -0.0586]]
    br = [[-0.3857, 0.3857], [-3.1753, 3.1753], [-0.7447, -0.7447], [-3.6872, -3.6872], [1.8197, -1.8197]]
    cr = [[-0.6704, 0.1828, -0.6582, 0.2222, -0.0104], [0.1089, 0.4867, 0, 0, 0.8651], [0.6704, -0.1828, -0.6582, 0.2222, 0.0104]]
    reference = ss(ar, br, cr)
    ours = balanced_reduction(slicot_ab09ad(), order=5).reduced
    np.testing.assert_allclose(np.sort_complex(ours.poles()), np.sort_complex(reference.poles()), atol=2e-3)
    np.testing.assert_allclose(ours.dc_gain(), reference.dc_gain(), atol=2e-3)


def test_slicot_ab09bd_singular_perturbation_feedthrough():
    """AB09BD (SPA): the DC-matched reduced model of order 5 has Dr as in AB09BD.res."""
    result = balanced_reduction(slicot_ab09ad(), order=5, dc=True)
    expected_dr = [[0.0498, -0.0007], [0.0010, -0.0010], [-0.0007, 0.0498]]
    np.testing.assert_allclose(result.reduced.d, expected_dr, atol=6e-5)
    np.testing.assert_allclose(result.reduced.dc_gain(), slicot_ab09ad().dc_gain(), rtol=1e-9, atol=1e-12)


def test_python_control_matlab_hsv_reference():
    reference = json.loads((DATA / "python_control_modelsimp_reference.json").read_text())["python_control_modelsimp_test"]
    case = reference["testHSVD"]
    hsv = BalancedTruncation(ss(case["A"], case["B"], case["C"], case["D"])).hsv
    np.testing.assert_allclose(hsv, case["hsv"], rtol=1e-6)


def test_python_control_matlab_balred_matchdc_and_truncate():
    reference = json.loads((DATA / "python_control_modelsimp_reference.json").read_text())["python_control_modelsimp_test"]
    system = reference["balred_system"]
    model = ss(system["A"], system["B"], system["C"], system["D"])
    for key, dc in (("truncate", False), ("matchdc", True)):
        expected = system[key]
        want = ss(expected["Ar"], expected["Br"], expected["Cr"], expected["Dr"])
        got = balanced_reduction(model, order=2, dc=dc).reduced
        # the reference matrices are printed to 4 significant digits (python-control checks Ar to 2 decimals)
        np.testing.assert_allclose(np.sort_complex(got.poles()), np.sort_complex(want.poles()), rtol=5e-3)
        np.testing.assert_allclose(got.dc_gain(), want.dc_gain(), rtol=5e-3)
        omega = np.logspace(-2, 2, 9)
        np.testing.assert_allclose(Responder(got)(omega), Responder(want)(omega), rtol=5e-3, atol=1e-4)


@pytest.mark.parametrize("name, path", [("build", DATA / "build.mat"), ("CDplayer", CASES / "data" / "CDplayer.mat")])
def test_niconet_benchmarks_leading_hankel_values(name, path):
    """Reference HSVs stored in the benchmark files: leading ten to 1e-8 relative."""
    data = scipy.io.loadmat(path)
    a = data["A"].toarray()
    b = np.asarray(data["B"].toarray() if hasattr(data["B"], "toarray") else data["B"], dtype=float)
    c = np.asarray(data["C"].toarray() if hasattr(data["C"], "toarray") else data["C"], dtype=float)  # uint8 in build.mat
    hsv = BalancedTruncation(ss(a, b, c)).hsv
    reference = data["hsv"].ravel()
    np.testing.assert_allclose(hsv[:10], reference[:10], rtol=1e-8)


@pytest.mark.parametrize("order", [2, 4, 6, 8])
def test_error_between_lower_and_upper_bound(order):
    """sigma_{r+1} <= ||G - G_r||_inf <= 2 sum_{i>r} sigma_i, on the stable CD player part."""
    case = load_case(CASES / "cdplayer.yaml")
    result = balanced_reduction(build_system(case).linear, order=order)
    assert result.lower_bound <= result.hinf_error * (1 + 1e-6)
    assert result.hinf_error <= result.error_bound * (1 + 1e-6)
    dc = balanced_reduction(build_system(case).linear, order=order, dc=True)
    assert dc.hinf_error <= dc.error_bound * (1 + 1e-6)
    assert dc.dc_gain_error <= 1e-9 * np.linalg.norm(build_system(case).linear.dc_gain(), 2)


def test_free_free_drive_train_keeps_rigid_mode_exactly():
    """5M4S has a rigid-body mode: the Lyapunov equations of the whole model have no solution."""
    system = build_system(load_case(CASES / "sicomat_5m4s.yaml"))
    full = system.linear.to_state_space()
    result = balanced_reduction(system.linear, order=6, rigid_body_modes=system.rigid_body_modes)
    assert result.kept_marginal_states == 1
    poles = result.reduced.poles()
    assert np.min(np.abs(poles)) == 0.0  # the s = 0 pole survives exactly (was +1.5e-9 rad/s: unstable)
    assert np.all(poles.real <= 0.0)
    # the marginal part of reduced and full models is the same transfer function (velocity outputs have none)
    _, m_full = split_marginal(full)
    _, m_red = split_marginal(result.reduced)
    omega = np.logspace(-1, 3, 7)
    scale = np.max(np.abs(Responder(m_full)(omega)))
    np.testing.assert_allclose(Responder(m_red)(omega), Responder(m_full)(omega), rtol=1e-8, atol=1e-8 * scale)
    assert result.hinf_error <= result.error_bound * (1 + 1e-6)
    assert result.lower_bound <= result.hinf_error * (1 + 1e-6)


def test_structured_path_matches_dense_path():
    """Modal-coordinate Gramians (proportional damping) agree with dense Lyapunov solves."""
    import sys

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from modal import chain  # the benchmark's damped chain (stiffness-proportional damping)

    from mechsim.models.linear import SecondOrderModel

    n = 120  # the modal-coordinate path is taken from STRUCTURED_MIN_DOF = 100 degrees of freedom on
    m = chain(n)
    b = np.zeros((n, 1))
    b[-1] = 1.0
    cq = np.zeros((1, n))
    cq[0, 0] = 1.0
    model = SecondOrderModel(m.mass, m.damping, m.stiffness, b, cq, np.zeros((1, n)), np.zeros((1, n)), m.dof_names, m.dof_kinds, ("F",), ("x",))
    structured = balanced_reduction(model, order=10)
    dense = balanced_reduction(model.to_state_space(), order=10)
    assert "modal coordinates" in structured.notes[0] and "Schur" in dense.notes[0]
    np.testing.assert_allclose(structured.hankel_singular_values[:12], dense.hankel_singular_values[:12], rtol=1e-7)
    np.testing.assert_allclose(structured.hinf_error, dense.hinf_error, rtol=1e-6)


def test_order_below_marginal_states_is_refused():
    from mechsim.errors import AnalysisError

    system = build_system(load_case(CASES / "sicomat_5m4s.yaml"))
    with pytest.raises(AnalysisError, match="marginal"):
        balanced_reduction(system.linear.to_state_space(), order=0)
