"""Modal analysis against closed forms and invariants."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mechsim.analysis.modal import modal_analysis
from mechsim.case import case_from_text, load_case
from mechsim.models.drivetrain import build_lumped
from tests.conftest import CASES, chain_case


def modes_of(text, **kw):
    system = build_lumped(case_from_text(text).model)
    return modal_analysis(system.linear, rigid_body_modes=system.rigid_body_modes, **kw)


def test_two_mass_closed_form():
    """ground-k1-m1-k2-m2: w^2 roots of m1 m2 w^4 - (m1 k2 + m2 (k1 + k2)) w^2 + k1 k2 = 0."""
    m1, m2, k1, k2 = 2.0, 0.5, 3e5, 1e5
    result = modes_of(chain_case([m1, m2], [k1, k2]))
    a, b, c = m1 * m2, -(m1 * k2 + m2 * (k1 + k2)), k1 * k2
    roots = np.sort([(-b - math.sqrt(b * b - 4 * a * c)) / (2 * a), (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)])
    np.testing.assert_allclose(result.frequencies_hz * 2 * math.pi, np.sqrt(roots), rtol=1e-12)


@pytest.mark.parametrize("n", [1, 5, 40])
def test_fixed_free_uniform_chain(n):
    """w_j = 2 sqrt(k/m) sin((2j-1) pi / (2(2N+1)))."""
    k, m = 4e4, 1.5
    result = modes_of(chain_case([m] * n, [k] * n))
    j = np.arange(1, n + 1)
    expected = 2 * math.sqrt(k / m) * np.sin((2 * j - 1) * math.pi / (2 * (2 * n + 1)))
    np.testing.assert_allclose(result.frequencies_hz * 2 * math.pi, expected, rtol=1e-10)


def test_free_free_chain_has_one_rigid_mode():
    """w_j = 2 sqrt(k/m) sin(j pi / (2N)), j = 0..N-1; j = 0 is the rigid-body mode."""
    n, k, m = 12, 1e3, 0.2
    result = modes_of(chain_case([m] * n, [k] * (n - 1), grounded=False))
    assert [mode.rigid_body for mode in result.modes].count(True) == 1
    assert result.modes[0].rigid_body and result.modes[0].frequency_hz == 0.0
    j = np.arange(1, n)
    expected = 2 * math.sqrt(k / m) * np.sin(j * math.pi / (2 * n))
    np.testing.assert_allclose(result.frequencies_hz[1:] * 2 * math.pi, expected, rtol=1e-10)
    # the rigid-body mode moves every mass alike
    shape = result.modes[0].shape
    np.testing.assert_allclose(shape, shape[0], rtol=1e-10)
    assert result.modes[0].damping_ratio is None


def test_damping_ratio_of_single_oscillator():
    """m x'' + c x' + k x = 0: zeta = c / (2 sqrt(k m))."""
    m, k, c = 3.0, 1.2e4, 24.0
    result = modes_of(chain_case([m], [k], damping=c))
    np.testing.assert_allclose(result.modes[0].damping_ratio, c / (2 * math.sqrt(k * m)), rtol=1e-12)
    np.testing.assert_allclose(result.modes[0].damped_natural_frequency_hz, math.sqrt(k / m) / (2 * math.pi), rtol=1e-12)


def test_participation_sums_to_one_and_points_at_moving_body():
    result = modes_of(chain_case([100.0, 0.01], [1e6, 1e6]))
    for mode in result.modes:
        np.testing.assert_allclose(mode.participation.sum(), 1.0, rtol=1e-12)
    assert result.modes[1].dominant(result.dof_names) == ["m1"]  # the light mass rattles


def test_5m4s_first_flexible_mode_near_80_hz():
    """SICOMAT reports f_meca near 80 Hz for the 5M4S axis (section IV.B)."""
    case = load_case(CASES / "sicomat_5m4s.yaml")
    system = build_lumped(case.model)
    result = modal_analysis(system.linear, rigid_body_modes=system.rigid_body_modes)
    assert result.rigid_body_modes == 1
    first = result.first_flexible()
    assert 75.0 < first.frequency_hz < 85.0
    # and it is the structure (plus the secondary on it) moving on the bed
    assert first.dominant(result.dof_names)[0] == "structure"
    # independent closed form: structure + rigidly attached secondary on k_structure
    assert first.frequency_hz == pytest.approx(math.sqrt(1e9 / (3667 + 232)) / (2 * math.pi), rel=2e-3)


def test_sparse_path_matches_dense_on_a_large_chain():
    n = 400
    rng = np.random.default_rng(3)
    masses = list(rng.uniform(0.5, 2.0, n))
    stiff = list(rng.uniform(1e4, 5e4, n))
    text = chain_case(masses, stiff, damping=2.0)
    sparse = modes_of(text, modes=8)
    dense = modes_of(text, modes=n)
    assert "sparse" in sparse.undamped_method and "shift-invert" in sparse.damped_method
    np.testing.assert_allclose(sparse.frequencies_hz, dense.frequencies_hz[:8], rtol=1e-9)
    np.testing.assert_allclose([m.damping_ratio for m in sparse.modes], [m.damping_ratio for m in dense.modes[:8]], rtol=1e-7)


@settings(max_examples=40, deadline=None)
@given(
    masses=st.lists(st.floats(0.01, 100.0), min_size=2, max_size=25),
    data=st.data(),
    grounded=st.booleans(),
)
def test_random_chains_are_mass_orthonormal_eigenpairs(masses, data, grounded):
    n = len(masses)
    stiff = data.draw(st.lists(st.floats(1.0, 1e7), min_size=n, max_size=n))
    system = build_lumped(case_from_text(chain_case(masses, stiff, grounded=grounded)).model)
    result = modal_analysis(system.linear, rigid_body_modes=system.rigid_body_modes, damped=False)
    phi = np.column_stack([m.shape for m in result.modes])
    mass, stiffness = system.linear.mass, system.linear.stiffness
    np.testing.assert_allclose(phi.T @ mass @ phi, np.eye(n), atol=1e-9)
    omega2 = (2 * math.pi * result.frequencies_hz) ** 2
    scale = np.max(np.diag(stiffness) / np.diag(mass))
    for i, mode in enumerate(result.modes):
        residual = stiffness @ mode.shape - omega2[i] * mass @ mode.shape
        # rigid modes are reported at exactly 0 Hz: their residual is the numerical null-space error
        assert np.linalg.norm(residual) <= 1e-8 * scale * np.linalg.norm(mass @ mode.shape) + 1e-12
    assert result.rigid_body_modes == (0 if grounded else 1)
