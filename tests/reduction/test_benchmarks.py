"""Balanced truncation on four NICONET/MORwiki benchmarks against numbers computed elsewhere (issue 17).

References, none of them mechsim's code:

* SLICOT AB09AD through slycot (with its TB01ID scaling, ``equil='S'``): Hankel singular values
  and reduced models of the same orders;
* a 60-digit computation of the Hankel singular values (``tests/data/mor_hsv_mpmath.json``, by
  eigendecomposition in mpmath: see ``make_mor_reference.py``);
* an independent H-infinity sweep written here: plain numpy solves of the benchmark's own
  matrices (LF10: ``K + jw D - w^2 M``; the state-space benchmarks, whose A is normal or nearly so,
  through its eigenvectors), a 3000-point grid refined around every local maximum, and, where
  the error is below what double precision resolves in G, 40-digit mpmath solves at the peaks.

LF10 (||A|| = 1.9e13) is the model on which Gramians formed in full lose sigma_3 on and on which
AB09AD without scaling is off by 1.5e-5 at sigma_1 (against the 60-digit values).
"""

import json
import math
import warnings

import numpy as np
import pytest

from mechsim.errors import EXIT_BAD_INPUT
from mechsim.io.models import read_second_order, read_state_space
from mechsim.models.linear import SecondOrderModel, StateSpaceModel
from mechsim.reduction.balanced import BalancedTruncation, balanced_reduction
from mechsim.reduction.base import ReductionOrderError
from tests.conftest import CASES, ROOT

DATA = ROOT / "tests" / "data"
FILES = {"build": DATA / "build.mat", "CDplayer": CASES / "data" / "CDplayer.mat", "heat-cont": DATA / "heat-cont.mat",
         "LF10": DATA / "LF10.mat"}
REFERENCE = json.loads((DATA / "mor_hsv_mpmath.json").read_text())["hankel_singular_values"]
MINIMAL = {"build": 48, "CDplayer": 118, "heat-cont": 18, "LF10": 12}  # HSVs above n*eps*sigma_1, 60-digit values


def names(prefix: str, count: int) -> tuple[str, ...]:
    return tuple(f"{prefix}{i + 1}" for i in range(count))


def load(name: str):
    if name == "LF10":
        m, d, k, b, cq, cv, _ = read_second_order(FILES[name])
        n = m.shape[0]
        return SecondOrderModel(m, d, k, b, cq, cv, np.zeros_like(cq), names("q", n), ("linear",) * n, ("u1",), ("y1",))
    a, b, c, d, _ = read_state_space(FILES[name])
    return StateSpaceModel(a, b, c, d, names("x", a.shape[0]), names("u", b.shape[1]), names("y", c.shape[0]))


def explicit(model) -> StateSpaceModel:
    return model.to_state_space() if isinstance(model, SecondOrderModel) else model


@pytest.fixture(scope="module")
def models():
    return {name: load(name) for name in FILES}


@pytest.fixture(scope="module")
def reductors(models):
    return {name: BalancedTruncation(model) for name, model in models.items()}


def ab09ad(model, order, equil="S"):
    slycot = pytest.importorskip("slycot")
    full = explicit(model)
    n, m, p = full.order, full.b.shape[1], full.c.shape[0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # slycot warns when it lowers the order itself; the tests check the orders
        nr, ar, br, cr, hsv = slycot.ab09ad("C", "B", equil, n, m, p, full.a.copy(), full.b.copy(), full.c.copy(), nr=order, tol=0.0)
    return StateSpaceModel(ar[:nr, :nr], br[:nr], cr[:, :nr], np.zeros((p, m)), names("r", nr), full.input_names,
                           full.output_names), hsv


# ---------------------------------------------------------------- an independent H-infinity sweep
class FullResponse:
    """G(jw) of a benchmark by plain numpy: second order by solves, state space by its eigenvectors."""

    def __init__(self, model):
        self.model = model
        if isinstance(model, SecondOrderModel):
            self.k, self.d, self.m = (x.toarray() for x in (model.stiffness, model.damping, model.mass))
            self.poles = np.linalg.eigvals(model.to_state_space().a)
        else:
            values, vectors = np.linalg.eig(model.a)
            assert np.linalg.cond(vectors) < 1e3  # these benchmarks have (nearly) normal A
            self.values, self.cv, self.vb = values, model.c @ vectors, np.linalg.solve(vectors, model.b)
            self.poles = values

    def __call__(self, w):
        w = np.atleast_1d(w)
        if isinstance(self.model, SecondOrderModel):
            s = 1j * w[:, None, None]
            x = np.linalg.solve(self.k + s * self.d + s * s * self.m, np.broadcast_to(self.model.input_matrix, (len(w),) + self.model.input_matrix.shape))
            return self.model.output_position @ x + s * (self.model.output_velocity @ x)
        return np.einsum("pk,fk,km->fpm", self.cv, 1 / (1j * w[:, None] - self.values), self.vb) + self.model.d


def small_response(model: StateSpaceModel, w):
    w = np.atleast_1d(w)
    s = 1j * w[:, None, None]
    x = np.linalg.solve(s * np.eye(model.order) - model.a, np.broadcast_to(model.b, (len(w),) + model.b.shape))
    return model.c @ x + model.d


def largest_singular_value(values):
    return np.linalg.svd(values, compute_uv=False)[:, 0]


def sweep(full: FullResponse, reduced: StateSpaceModel):
    """(max over w of sigma_max(G - Gr), at w): 3000-point grid, then refined grids around the top peaks."""
    magnitude = np.abs(full.poles)
    grid = np.concatenate([[0.0], np.geomspace(magnitude.min() / 100, magnitude.max() * 100, 3000), np.abs(full.poles.imag)])
    grid = np.unique(grid)

    def error(w):
        return largest_singular_value(full(w) - small_response(reduced, w))

    values = error(grid)
    peaks = [i for i in range(1, len(grid) - 1) if values[i] >= values[i - 1] and values[i] >= values[i + 1]]
    peaks = sorted(peaks, key=lambda i: -values[i])[:6]
    best, best_w = float(values.max()), float(grid[int(np.argmax(values))])
    for i in peaks:
        lo, hi = grid[i - 1], grid[i + 1]
        for _ in range(3):
            local = np.linspace(lo, hi, 201)
            local_values = error(local)
            j = int(np.argmax(local_values))
            if local_values[j] > best:
                best, best_w = float(local_values[j]), float(local[j])
            lo, hi = local[max(j - 1, 0)], local[min(j + 1, 200)]
    return best, best_w


def mp_error(model: SecondOrderModel, reduced: StateSpaceModel, w: float) -> float:
    """|G - Gr|(jw) of a SISO second-order model in 40-digit arithmetic."""
    mp = pytest.importorskip("mpmath")
    mp.mp.dps = 40
    k, d, m = (x.toarray() for x in (model.stiffness, model.damping, model.mass))
    n = m.shape[0]
    s = mp.mpc(0, w)
    pencil = mp.matrix([[mp.mpf(k[i, j]) + s * mp.mpf(d[i, j]) + s * s * mp.mpf(m[i, j]) for j in range(n)] for i in range(n)])
    x = mp.lu_solve(pencil, mp.matrix(model.input_matrix.tolist()))
    g = sum(mp.mpf(model.output_position[0, i]) * x[i] for i in range(n))
    r = reduced.order
    shifted = mp.matrix([[(s if i == j else 0) - mp.mpf(reduced.a[i, j]) for j in range(r)] for i in range(r)])
    xr = mp.lu_solve(shifted, mp.matrix(reduced.b.tolist()))
    gr = sum(mp.mpf(reduced.c[0, i]) * xr[i] for i in range(r)) + mp.mpf(reduced.d[0, 0])
    return float(abs(g - gr))


def true_error(model, reduced: StateSpaceModel) -> tuple[float, float]:
    """(H-infinity error, frequency in rad/s) of ``reduced`` against the benchmark, independently."""
    full = FullResponse(model)
    value, w = sweep(full, reduced)
    scale = float(np.max(largest_singular_value(full(np.geomspace(np.abs(full.poles).min() / 10, np.abs(full.poles).max(), 400)))))
    if value < 1e4 * np.finfo(float).eps * scale and isinstance(model, SecondOrderModel):
        # below what double precision resolves in G: the peak and its neighbours again, at 40 digits
        value = max(mp_error(model, reduced, x) for x in (w, w * 0.9, w * 1.1, 1e-3))
    return value, w


ORDERS = [(name, order) for name in FILES for order in (2, 5, 10, 20) if order <= MINIMAL[name]]


# ---------------------------------------------------------------- Hankel singular values
@pytest.mark.parametrize("name", list(FILES))
def test_hankel_singular_values_against_ab09ad(name, models, reductors):
    """To 1e-6 relative down to sigma / sigma_1 >= 1e-12, against AB09AD with scaling."""
    _, reference = ab09ad(models[name], 1)
    hsv = reductors[name].hsv
    keep = reference >= 1e-12 * reference[0]
    np.testing.assert_allclose(hsv[: keep.sum()], reference[keep], rtol=1e-6)


@pytest.mark.parametrize("name", list(FILES))
def test_hankel_singular_values_against_60_digits(name, reductors):
    reference = np.array(REFERENCE[name])
    hsv = reductors[name].hsv
    keep = reference >= 1e-12 * reference[0]
    np.testing.assert_allclose(hsv[: keep.sum()], reference[keep], rtol=1e-6)


@pytest.mark.parametrize("name", list(FILES))
def test_minimal_order_and_larger_orders_refused(name, reductors):
    reference = np.array(REFERENCE[name])
    n = explicit(load(name)).order
    assert MINIMAL[name] == int(np.sum(reference > n * np.finfo(float).eps * reference[0]))
    assert reductors[name].minimal_order == MINIMAL[name]
    if MINIMAL[name] < n:
        with pytest.raises(ReductionOrderError, match=f"minimal order {MINIMAL[name]} ") as caught:
            reductors[name].reduce(order=MINIMAL[name] + 1)
        assert caught.value.exit_code == EXIT_BAD_INPUT and caught.value.minimal_order == MINIMAL[name]


# ---------------------------------------------------------------- errors of the reduced models
@pytest.fixture(scope="module")
def results(models):
    return {(name, order): balanced_reduction(models[name], order=order) for name, order in ORDERS}


@pytest.fixture(scope="module")
def truths(models, results):
    return {key: true_error(models[key[0]], result.reduced) for key, result in results.items()}


@pytest.mark.parametrize("name, order", ORDERS)
def test_reported_error_equals_an_independent_evaluation(name, order, results, truths):
    result = results[(name, order)]
    value, w = truths[(name, order)]
    assert result.hinf_error == pytest.approx(value, rel=1e-2)
    # the same peak (or, on a plateau, the same value: LF10 and heat-cont reach it at DC)
    if abs(result.hinf_error_frequency_hz * 2 * math.pi - w) > 0.05 * max(w, 1.0):
        assert result.hinf_error == pytest.approx(value, rel=1e-3)


@pytest.mark.parametrize("name, order", ORDERS)
def test_true_error_at_most_twice_ab09ad(name, order, models, truths):
    reference_model, _ = ab09ad(models[name], order)
    reference, _ = true_error(models[name], reference_model)
    assert truths[(name, order)][0] <= 2 * reference


@pytest.mark.parametrize("name, order", ORDERS)
def test_error_outside_its_bounds_is_flagged(name, order, results, truths):
    """sigma_(r+1) <= error <= 2*sum(tail) with the 60-digit HSVs; outside, the result carries a warning."""
    result = results[(name, order)]
    hsv = np.array(REFERENCE[name])
    lower, upper = hsv[order], 2 * hsv[order:].sum()
    value = truths[(name, order)][0]
    assert value >= lower * (1 - 1e-6)
    inside = lower * (1 - 1e-6) <= result.hinf_error <= upper * (1 + 1e-6)
    assert inside or any("bound" in w for w in result.warnings)
    if value > upper * (1 + 1e-6):  # only at round-off level: 1e-12 of ||G||
        assert value - upper < 1e-11 * np.max(np.abs(FullResponse(load(name))(np.array([0.0]))))


def test_heat_cont_orders_up_to_the_minimal_one_keep_their_bound(models):
    """The issue's heat-cont defect: at order 13 the true error exceeded the true a-priori bound."""
    hsv = np.array(REFERENCE["heat-cont"])
    reductor = BalancedTruncation(models["heat-cont"])
    scale = float(np.abs(FullResponse(models["heat-cont"])(np.array([0.0]))).max())
    for order in range(11, 19):
        value, _ = true_error(models["heat-cont"], reductor.reduce(order=order))
        # up to the round-off of the reduced model itself (order 18: bound 1.30e-15, error 1.32e-15)
        assert value <= 2 * hsv[order:].sum() * (1 + 1e-6) + 1e-13 * scale, order
        if order <= 14:
            assert value <= 2 * hsv[order:].sum(), order


def test_lf10_static_error_against_the_model_as_given(models, results):
    """The Schur form alone moved G(0) of LF10 by 3.16e-8; the static error is now that of the reduced model."""
    result = results[("LF10", 5)]
    model = models["LF10"]
    g0 = float((model.output_position @ np.linalg.solve(model.stiffness.toarray(), model.input_matrix))[0, 0])
    reduced_static = float(result.reduced.dc_gain()[0, 0])
    assert result.dc_gain_error == pytest.approx(abs(g0 - reduced_static), rel=1e-3)
    assert result.dc_gain_error < 1e-11


def test_cli_refuses_an_order_above_the_minimal_one(cli):
    result = cli("reduce", CASES / "lf10.yaml", "--method", "balanced", "--order", "20")
    assert result.exit_code == 2
    assert "numerically minimal order 12" in result.stderr and "ask for at most 12" in result.stderr
