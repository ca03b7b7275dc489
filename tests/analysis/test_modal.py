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
    """m x'' + c x' + k x = 0: zeta = c / (2 sqrt(k m)), |s| = sqrt(k/m), Im(s) = sqrt(k/m) sqrt(1 - zeta^2)."""
    m, k, c = 3.0, 1.2e4, 24.0
    result = modes_of(chain_case([m], [k], damping=c))
    zeta = c / (2 * math.sqrt(k * m))
    np.testing.assert_allclose(result.modes[0].damping_ratio, zeta, rtol=1e-12)
    np.testing.assert_allclose(result.modes[0].natural_frequency_hz, math.sqrt(k / m) / (2 * math.pi), rtol=1e-12)
    np.testing.assert_allclose(result.modes[0].damped_frequency_hz, math.sqrt(k / m) * math.sqrt(1 - zeta**2) / (2 * math.pi), rtol=1e-12)


def first_order_poles(linear) -> np.ndarray:
    """Poles of [[0, I], [-M^-1 K, -M^-1 D]] by numpy alone (an independent route to the damped modes)."""
    mass, damping, stiffness = (x.toarray() if hasattr(x, "toarray") else np.asarray(x) for x in (linear.mass, linear.damping, linear.stiffness))
    n = mass.shape[0]
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(mass, stiffness), -np.linalg.solve(mass, damping)]])
    return np.linalg.eigvals(a)


def test_5m4s_damped_frequency_is_the_imaginary_part():
    """Issue 17: the column 'damped natural frequency' held |s|/2pi; mode 3 oscillates at Im(s)/2pi = 159.64 Hz."""
    system = build_lumped(load_case(CASES / "sicomat_5m4s.yaml").model)
    result = modal_analysis(system.linear, rigid_body_modes=system.rigid_body_modes)
    poles = first_order_poles(system.linear)
    mode = result.modes[2]
    pole = poles[np.argmin(np.abs(np.abs(poles) - 2 * math.pi * mode.natural_frequency_hz) + (poles.imag < 0))]
    np.testing.assert_allclose(mode.damped_frequency_hz, pole.imag / (2 * math.pi), rtol=1e-9)
    np.testing.assert_allclose(mode.natural_frequency_hz, abs(pole) / (2 * math.pi), rtol=1e-9)
    assert round(mode.damped_frequency_hz, 2) == 159.64 and round(mode.natural_frequency_hz, 2) == 159.80


def test_undamped_modes_have_zero_damping_ratio(cli, write_case):
    text = chain_case([1.0, 2.0, 0.5], [1e5, 2e5, 3e5])
    result = modes_of(text)
    for mode in result.modes:
        assert mode.damping_ratio == 0.0
        assert mode.natural_frequency_hz == mode.damped_frequency_hz == mode.frequency_hz
    printed = cli("modal", write_case(text))
    assert printed.exit_code == 0, printed.stderr
    rows = [line.split() for line in printed.stdout.splitlines() if line.strip()[:1].isdigit()]
    assert [row[4] for row in rows] == ["0", "0", "0"]


def test_overdamped_proportional_modes_of_lf10():
    """Rayleigh damping D = 100 M + 0.01 K: zeta_i = 100 / (2 w_i) + 0.01 w_i / 2 (every mode overdamped)."""
    from mechsim.pipeline import build_system

    system = build_system(load_case(CASES / "lf10.yaml"))
    result = modal_analysis(system.linear)
    omega = 2 * math.pi * result.frequencies_hz
    np.testing.assert_allclose([m.damping_ratio for m in result.modes], 100 / (2 * omega) + 0.01 * omega / 2, rtol=1e-8)
    np.testing.assert_allclose([m.natural_frequency_hz for m in result.modes], result.frequencies_hz, rtol=1e-12)
    assert all(m.damped_frequency_hz == 0.0 for m in result.modes)
    # the damped eigenvalues themselves against numpy's eigenvalues of the first-order form
    poles = np.sort(first_order_poles(system.linear).real)
    np.testing.assert_allclose(np.sort(result.damped_eigenvalues.real), poles, rtol=1e-6)


def free_chain(n: int, k: float, m: float):
    """benchmarks/modal.py's free sparse chain (one damper in the first spring: damping not proportional)."""
    import sys

    from tests.conftest import ROOT

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from modal import free_chain as benchmark_chain

    return benchmark_chain(n, k, m)


@pytest.mark.parametrize("n", [301, 20000])
def test_free_chain_above_300_dof_with_a_rigid_body_mode(n):
    """Issue 17: 'damped eigenproblem failed: Factor is exactly singular' on a free 301-mass chain.
    Closed form: w_j = 2 sqrt(k/m) sin(j pi / (2N)), j = 0 .. N-1 (j = 0: the rigid-body mode)."""
    k, m = 1e4, 0.5
    model = free_chain(n, k, m)
    result = modal_analysis(model, modes=12)
    assert "sparse" in result.undamped_method and "shift-invert" in result.damped_method
    assert result.rigid_body_modes == 1 and result.modes[0].rigid_body and result.modes[0].frequency_hz == 0.0
    j = np.arange(1, 12)
    expected = 2 * math.sqrt(k / m) * np.sin(j * math.pi / (2 * n))
    np.testing.assert_allclose(2 * math.pi * result.frequencies_hz[1:], expected, rtol=1e-7)
    flexible = result.modes[1:]
    assert all(mode.damping_ratio is not None and mode.damping_ratio >= 0 for mode in flexible)
    if n == 301:  # the damped modes against numpy's eigenvalues of the dense 602 x 602 state matrix
        poles = first_order_poles(model)
        upper = poles[poles.imag > 1e-9]
        upper = upper[np.argsort(np.abs(upper))][:11]
        np.testing.assert_allclose([2 * math.pi * mode.natural_frequency_hz for mode in flexible], np.abs(upper), rtol=1e-9)
        np.testing.assert_allclose([2 * math.pi * mode.damped_frequency_hz for mode in flexible], upper.imag, rtol=1e-9)
        np.testing.assert_allclose([mode.damping_ratio for mode in flexible], -upper.real / np.abs(upper), rtol=1e-6, atol=1e-12)
    else:  # light damping: |s| within 1e-6 of the undamped frequency
        np.testing.assert_allclose([mode.natural_frequency_hz for mode in flexible], result.frequencies_hz[1:], rtol=1e-6)


def test_uniform_rigid_mode_participation_is_not_printed_as_zero(cli, write_case):
    n = 301
    path = write_case(chain_case([0.5] * n, [1e4] * (n - 1), grounded=False))
    result = modes_of(chain_case([0.5] * n, [1e4] * (n - 1), grounded=False), modes=3)
    np.testing.assert_allclose(result.modes[0].participation, 1 / n, rtol=1e-8)
    printed = cli("modal", path, "--modes", "3")
    assert printed.exit_code == 0, printed.stderr
    rigid_row = [line for line in printed.stdout.splitlines() if "rigid body" in line][0]
    assert "0.33 %" in rigid_row and " 0 %" not in rigid_row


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
