"""Second-order models from files (``model: {type: second_order}``) and model files checked at load."""

import math
import shutil

import numpy as np
import pytest
import scipy.io
import scipy.linalg
import scipy.sparse as sp

from mechsim.analysis.modal import modal_analysis
from mechsim.case import load_case
from mechsim.errors import CaseError
from mechsim.pipeline import build_system
from mechsim.reduction import reduce_system
from mechsim.case.schema import ReduceSpec
from tests.conftest import CASES, ROOT


def two_mass(tmp_path, name="model.npz", **extra):
    """ground-k1-m1-k2-m2 (k1 = 3e5, k2 = 1e5, m1 = 2, m2 = 0.5) with a force on m2, m1's position out."""
    mass = np.diag([2.0, 0.5])
    stiffness = np.array([[4e5, -1e5], [-1e5, 1e5]])
    arrays = {"M": mass, "K": stiffness, "B": np.array([[0.0], [1.0]]), "C": np.array([[1.0, 0.0]])}
    arrays.update(extra)
    arrays = {k: v for k, v in arrays.items() if v is not None}
    np.savez(tmp_path / name, **arrays)
    return tmp_path / name


def test_lf10_is_read_sparse_and_its_modes_match_scipy():
    system = build_system(load_case(CASES / "lf10.yaml"))
    linear = system.linear
    assert sp.issparse(linear.mass) and sp.issparse(linear.stiffness) and sp.issparse(linear.damping)
    data = scipy.io.loadmat(CASES / "data" / "LF10.mat")
    omega2 = scipy.linalg.eigh(data["K"].toarray(), data["M"].toarray(), eigvals_only=True)
    result = modal_analysis(linear, damped=False)
    np.testing.assert_allclose((2 * math.pi * result.frequencies_hz) ** 2, omega2, rtol=1e-10)
    assert linear.input_names == ("force",) and linear.output_names == ("displacement",)


def test_rayleigh_damping_from_the_case(tmp_path, write_case):
    """D = alpha M + beta K: zeta_i = alpha / (2 w_i) + beta w_i / 2."""
    two_mass(tmp_path)
    path = write_case("model: {type: second_order, file: model.npz, damping: null, rayleigh: [2.0, 1.0e-4]}\n")
    system = build_system(load_case(path))
    result = modal_analysis(system.linear)
    omega = 2 * math.pi * result.frequencies_hz
    np.testing.assert_allclose([m.damping_ratio for m in result.modes], 2.0 / (2 * omega) + 1e-4 * omega / 2, rtol=1e-10)


def test_variable_names_are_configurable(tmp_path, write_case):
    np.savez(tmp_path / "fe.npz", Mass=np.eye(2), Stiff=np.array([[2.0, -1.0], [-1.0, 1.0]]), Load=np.array([[0.0], [1.0]]),
             Sensor=np.array([[0.0, 1.0]]), Damp=0.01 * np.eye(2))
    path = write_case("model: {type: second_order, file: fe.npz, mass: Mass, stiffness: Stiff, damping: Damp, input: Load, "
                      "output: Sensor}\n")
    linear = build_system(load_case(path)).linear
    np.testing.assert_allclose(linear.damping, 0.01 * np.eye(2))
    # static gain K^-1 B seen at the second mass
    np.testing.assert_allclose(linear.output_position @ np.linalg.solve(linear.stiffness, linear.input_matrix), [[2.0]])


@pytest.mark.parametrize("change, message", [
    ({"K": None}, "no matrix 'K'"),
    ({"B": np.zeros((3, 1))}, "B must have 2 rows"),
    ({"C": np.zeros((1, 3))}, "C must have 2 columns"),
    ({"K": np.eye(3)}, "K must be 2x2 like M"),
    ({"D": np.eye(3)}, "D must be 2x2 like M"),
])
def test_validate_names_the_file_and_the_variable(change, message, tmp_path, write_case, cli):
    data = two_mass(tmp_path, **change)
    path = write_case("model:\n  type: second_order\n  file: model.npz\n")
    result = cli("validate", path)
    assert result.exit_code == 2
    assert f"{path}:3: model.file: {data}: {message}" in result.stderr


def test_rayleigh_with_a_damping_matrix_in_the_file_is_ambiguous(tmp_path, write_case, cli):
    two_mass(tmp_path, D=np.eye(2))
    path = write_case("model: {type: second_order, file: model.npz, rayleigh: [1, 0]}\n")
    result = cli("validate", path)
    assert result.exit_code == 2 and "set damping: null to use rayleigh" in result.stderr


def test_state_space_file_without_a_is_caught_by_validate(tmp_path, write_case, cli):
    """Issue 17: such a file validated 'ok' and failed at run time."""
    np.savez(tmp_path / "ss.npz", B=np.ones((2, 1)), C=np.ones((1, 2)))
    path = write_case("model:\n  type: state_space\n  file: ss.npz\n")
    result = cli("validate", path)
    assert result.exit_code == 2
    assert f"{path}:3: model.file: {tmp_path / 'ss.npz'}: no matrix 'A' (variables: B, C)" in result.stderr


def test_state_space_size_mismatch_is_caught_by_validate(tmp_path, write_case, cli):
    shutil.copy(ROOT / "tests" / "data" / "build.mat", tmp_path / "build.mat")
    path = write_case("model: {type: state_space, file: build.mat, b: C, c: B}\n")
    result = cli("validate", path)
    assert result.exit_code == 2
    assert "C must have 48 rows (the order of A), is 1x48 (transposed?)" in result.stderr


def test_model_load_errors_keep_the_line_at_run_time(tmp_path, write_case):
    two_mass(tmp_path)
    path = write_case("model: {type: second_order, file: model.npz}\n")
    (tmp_path / "model.npz").write_bytes(b"not a zip file")
    with pytest.raises(CaseError, match="model.file"):
        build_system(load_case(path))


def test_modal_truncation_keeps_the_second_order_structure():
    system = build_system(load_case(CASES / "lf10.yaml"))
    result = reduce_system(system, None, ReduceSpec(method="modal", order=4), responses=False)
    reduced = result.reduced_second_order
    assert reduced is not None and reduced.n_dof == 4
    full = modal_analysis(system.linear, damped=False).frequencies_hz[:4]
    np.testing.assert_allclose(modal_analysis(reduced, damped=False).frequencies_hz, full, rtol=1e-10)
    # the static correction makes the static gain exact: K^-1 B of the file's matrices
    linear = system.linear
    static = linear.output_position @ np.linalg.solve(linear.stiffness.toarray(), linear.input_matrix)
    np.testing.assert_allclose(result.reduced.dc_gain(), static, rtol=1e-9)
    assert result.dc_gain_error <= 1e-9 * abs(static[0, 0])


def test_balanced_reduction_of_a_second_order_case_runs_through_the_cli(cli, tmp_path):
    target = tmp_path / "lf10_5.npz"
    result = cli("reduce", CASES / "lf10.yaml", "--method", "balanced", "--order", "5", "-o", target)
    assert result.exit_code == 0, result.stderr
    with np.load(target) as data:
        assert data["A"].shape == (5, 5) and np.all(np.linalg.eigvals(data["A"]).real < 0)
