"""What every reduction returns, and how its error is measured.

The error of a reduced model is measured, never assumed, and always against **the model as the
user gave it** (its own M, D, K or A, B, C, D, E), never against a Schur, modal or balanced copy:
such a transform is backward stable but moves ``G`` by ``eps * ||A||`` times the condition of the
problem, which on a badly scaled finite-element model (LF10, ``||A|| ~ 1e13``) is 3e-8 at DC --
more than the error of a good reduced model.

* ``||G - G_r||_inf`` by a frequency sweep that contains every pole frequency of both models and
  is refined with a bounded scalar search around each local maximum of the largest singular
  value (so a lightly damped resonance between two grid points is not missed). Small models are
  swept with one linear solve of their own matrices per frequency (:class:`DirectResponse`);
  large ones with a fast evaluation (eigen- or modal coordinates), after which the error at the
  peak found is re-evaluated by a direct solve and that value is reported -- with a warning if
  the two disagree by more than :data:`VERIFY_TOLERANCE`.
* ``||G(0) - G_r(0)||_2`` by direct solves. Where both models have poles at s = 0 (rigid-body
  modes, kept exactly by every method), the static error of the rest, ``lim (G - G_r)(s)`` as
  s -> 0, is extrapolated from two frequencies far below the slowest other pole, and the residue
  mismatch at s = 0 is reported: if it is not at round-off level, the H-infinity error is infinite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import EXIT_BAD_INPUT, AnalysisError
from ..models.linear import SecondOrderModel, StateSpaceModel

DIRECT_LIMIT = 80  # states: up to this size every sweep frequency is a direct solve of the model's matrices
VERIFY_TOLERANCE = 1e-2  # fast and direct evaluation of the error at its peak must agree to 1 %
BOUND_TOLERANCE = 1e-6  # relative slack before a measured error counts as outside its bounds


class ReductionOrderError(AnalysisError):
    """A requested order the model cannot have: above its numerically minimal order (bad input, exit 2)."""

    exit_code = EXIT_BAD_INPUT

    def __init__(self, message: str, *, minimal_order: int):
        self.minimal_order = minimal_order
        super().__init__(message)


def _issparse(matrix) -> bool:
    return hasattr(matrix, "tocsr")


def first_order(model) -> StateSpaceModel:
    """The explicit first-order form ``x' = A x + B u`` of a second-order or descriptor model."""
    if isinstance(model, SecondOrderModel):
        return model.to_state_space()
    return model.explicit()


def model_order(model) -> int:
    """Number of first-order states."""
    return 2 * model.n_dof if isinstance(model, SecondOrderModel) else model.order


class DirectResponse:
    """``G(jw)`` of a model from its own matrices: one linear solve per frequency.

    Second order: ``G(s) = (Cq + s Cv + s^2 Ca) (K + s D + s^2 M)^-1 B``; state space:
    ``G(s) = C (s E - A)^-1 B + D``. Dense matrices are solved in batches of frequencies,
    sparse ones (scipy.sparse M, D, K) with one sparse LU per frequency. No similarity
    transform is applied, so the result carries only the rounding of the solve itself.
    """

    def __init__(self, model):
        self.model = model
        self.second_order = isinstance(model, SecondOrderModel)
        if self.second_order:
            self.states = 2 * model.n_dof
            self.size = model.n_dof
            self.sparse = any(_issparse(x) for x in (model.mass, model.damping, model.stiffness))
            self.b = np.asarray(model.input_matrix, dtype=float)
            self.p, self.m = len(model.output_names), len(model.input_names)
            self.d = np.zeros((self.p, self.m))
        else:
            from .gramians import balance

            self.states = self.size = model.order
            self.sparse = False
            self.p, self.m = model.d.shape
            # states scaled by powers of two (exact: the same model), which keeps the solves accurate
            # on a badly scaled model; with E the same scaling is applied to E
            scale = balance(model.a, model.b, model.c) if model.order else np.ones(0)
            self.scaled = (model.a * scale[None, :] / scale[:, None], model.b / scale[:, None], model.c * scale[None, :],
                           None if model.e is None else model.e * scale[None, :] / scale[:, None])
            self.b, self.d = self.scaled[1], model.d

    def _pencil_terms(self):
        """(constant, s, s^2) coefficients of the matrix to invert and of the output map."""
        model = self.model
        if self.second_order:
            dense = (lambda x: x) if self.sparse else (lambda x: x.toarray() if _issparse(x) else np.asarray(x))
            return (dense(model.stiffness), dense(model.damping), dense(model.mass)), \
                (model.output_position, model.output_velocity, model.output_acceleration)
        a, _, c, e = self.scaled
        return (-a, np.eye(model.order) if e is None else e, None), (c, None, None)

    def __call__(self, omega) -> np.ndarray:
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        out = np.empty((len(omega), self.p, self.m), dtype=complex)
        if self.size == 0:
            out[:] = self.d
            return out
        (k0, k1, k2), (c0, c1, c2) = self._pencil_terms()
        if self.sparse:
            import scipy.sparse as sp
            import scipy.sparse.linalg as spla

            k0, k1, k2 = (sp.csc_matrix(x) for x in (k0, k1, k2))
            for index, w in enumerate(omega):
                s = 1j * w
                x = spla.splu((k0 + s * k1 + (s * s) * k2).tocsc()).solve(self.b.astype(complex))
                out[index] = self._output(x, s, c0, c1, c2)
            return out
        n = self.size
        chunk = max(1, 2**21 // (n * n))
        for start in range(0, len(omega), chunk):
            s = 1j * omega[start: start + chunk, None, None]
            matrix = k0 + s * k1 if k2 is None else k0 + s * k1 + s * s * k2
            x = np.linalg.solve(matrix, np.broadcast_to(self.b, (matrix.shape[0],) + self.b.shape))
            out[start: start + chunk] = self._output(x, s, c0, c1, c2)
        return out

    def _output(self, x, s, c0, c1, c2):
        y = c0 @ x
        if c1 is not None and np.any(c1):
            y = y + s * (c1 @ x)
        if c2 is not None and np.any(c2):
            y = y + (s * s) * (c2 @ x)
        return y + self.d

    def static_gain(self) -> np.ndarray:
        """G(0); raises AnalysisError if the model has a pole at s = 0."""
        import scipy.linalg

        (k0, _, _), (c0, _, _) = self._pencil_terms()
        if self.size == 0:
            return self.d.copy()
        if self.sparse:
            import scipy.sparse as sp
            import scipy.sparse.linalg as spla

            try:
                x = spla.splu(sp.csc_matrix(k0)).solve(self.b)
            except RuntimeError:
                raise AnalysisError("the static gain is infinite (a pole at s = 0)") from None
            return c0 @ x + self.d
        lu, piv = scipy.linalg.lu_factor(k0, check_finite=False)
        pivots = np.abs(np.diag(lu))
        if pivots.min() <= 1e3 * np.finfo(float).eps * max(pivots.max(), 1e-300):
            raise AnalysisError("the static gain is infinite (a pole at s = 0)")
        return c0 @ scipy.linalg.lu_solve((lu, piv), self.b) + self.d


class Responder:
    """Fast frequency response of a first-order model through its eigendecomposition, O(n p m)
    per frequency, on the model scaled by powers of two (exact); dense solves when the
    eigenvectors are ill-conditioned. A fast *estimate*: errors are verified by direct solves."""

    def __init__(self, model: StateSpaceModel):
        import scipy.linalg

        from .gramians import balance

        model = model.explicit()
        self.model = model
        self.d = np.asarray(model.d, dtype=float)
        self.poles = np.array([], dtype=complex)
        self.modal = False
        if model.order == 0:
            return
        scale = balance(model.a, model.b, model.c)
        a = model.a * scale[None, :] / scale[:, None]
        b, c = model.b / scale[:, None], model.c * scale[None, :]
        values, vectors = scipy.linalg.eig(a)
        self.poles = values
        try:
            cond = np.linalg.cond(vectors)
        except np.linalg.LinAlgError:
            cond = np.inf
        if np.isfinite(cond) and cond < 1e10:
            self.modal = True
            self.values = values
            self.cv = c @ vectors
            self.vb = np.linalg.solve(vectors, b)
        else:
            self.a, self.b, self.c = a, b, c

    def __call__(self, omega: np.ndarray) -> np.ndarray:
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        p, m = self.d.shape
        out = np.empty((len(omega), p, m), dtype=complex)
        if self.model.order == 0:
            out[:] = self.d
            return out
        if self.modal:
            for start in range(0, len(omega), 256):
                s = 1j * omega[start: start + 256, None]
                out[start: start + 256] = np.einsum("pk,fk,km->fpm", self.cv, 1.0 / (s - self.values[None, :]), self.vb) + self.d
            return out
        eye = np.eye(self.a.shape[0])
        for k, w in enumerate(omega):
            out[k] = self.c @ np.linalg.solve(1j * w * eye - self.a, self.b) + self.d
        return out

    def static_gain(self) -> np.ndarray:
        return DirectResponse(self.model).static_gain()


def _sigma_max(values: np.ndarray) -> np.ndarray:
    if values.shape[1] == 1 or values.shape[2] == 1:
        return np.sqrt(np.sum(np.abs(values) ** 2, axis=(1, 2)))
    return np.linalg.svd(values, compute_uv=False)[:, 0]


def frequency_grid(*pole_sets: np.ndarray, points_per_decade: int = 60) -> np.ndarray:
    """A log grid spanning every pole frequency, with extra points on each lightly damped pole."""
    poles = np.concatenate([np.asarray(p, dtype=complex) for p in pole_sets]) if pole_sets else np.array([])
    magnitude = np.abs(poles)
    # poles at s = 0 (computed as ~1e-9 either side) would stretch the grid over useless decades
    magnitude = magnitude[magnitude > 1e-8 * magnitude.max()] if magnitude.size else magnitude
    if magnitude.size == 0:
        return np.logspace(-2, 4, 6 * points_per_decade)
    low, high = magnitude.min() / 100, magnitude.max() * 100
    decades = max(1.0, math.log10(high / low))
    grid = [np.logspace(math.log10(low), math.log10(high), int(decades * points_per_decade))]
    for s in poles:
        w = abs(s.imag)
        if w > 0:
            zeta = -s.real / max(abs(s), 1e-300)
            width = max(abs(zeta), 1e-6) * w
            grid.append(w + width * np.linspace(-4, 4, 17))
    grid = np.concatenate(grid)
    return np.unique(grid[grid > 0])


@dataclass(frozen=True)
class NormEstimate:
    value: float
    frequency: float  # rad/s of the peak
    evaluations: int
    candidates: tuple[float, ...] = ()  # rad/s of the highest refined local maxima, best first


def hinf_norm(response, poles, *, extra_poles=(), include_dc: bool = True, peaks: int = 12) -> NormEstimate:
    """``max_w sigma_max(G(jw))`` by a pole-aware sweep plus bounded refinement of each local peak.

    ``response(omega) -> (k, p, m)`` complex array; ``poles`` locate the resonances. DC (w = 0,
    unless ``include_dc`` is false: a pole at s = 0) and a very high frequency are included.
    """
    from scipy.optimize import minimize_scalar

    grid = frequency_grid(poles, *extra_poles)
    values = _sigma_max(response(grid))
    evaluations = len(grid)
    best_index = int(np.argmax(values))
    best, best_w = float(values[best_index]), float(grid[best_index])
    # refine every local maximum that could beat the current best
    local = [i for i in range(len(grid)) if (i == 0 or values[i] >= values[i - 1]) and (i == len(grid) - 1 or values[i] >= values[i + 1])]
    local.sort(key=lambda i: -values[i])
    refined = []
    for i in local[:peaks]:
        lo = math.log(grid[max(i - 1, 0)])
        hi = math.log(grid[min(i + 1, len(grid) - 1)])
        if hi <= lo:
            continue
        found = minimize_scalar(lambda u: -_sigma_max(response(np.array([math.exp(u)])))[0], bounds=(lo, hi),
                                method="bounded", options={"xatol": 1e-9})
        evaluations += found.nfev
        value, w = (float(-found.fun), float(math.exp(found.x))) if -found.fun > values[i] else (float(values[i]), float(grid[i]))
        refined.append((value, w))
        if value > best:
            best, best_w = value, w
    if include_dc:
        at_dc = float(_sigma_max(response(np.array([0.0])))[0])
        evaluations += 1
        if at_dc > best:
            best, best_w = at_dc, 0.0
        refined.append((at_dc, 0.0))
    refined.sort(key=lambda item: -item[0])
    return NormEstimate(best, best_w, evaluations, tuple(w for _, w in refined[:4]))


def model_poles(model) -> np.ndarray:
    """Poles of a second-order or state-space model (dense eigenvalues)."""
    import scipy.linalg

    if isinstance(model, SecondOrderModel):
        return np.linalg.eigvals(model.to_state_space().a)
    if model.e is None:
        return np.linalg.eigvals(model.a)
    values = scipy.linalg.eigvals(model.a, model.e)
    return values[np.isfinite(values)]


def _marginal_count(poles: np.ndarray) -> int:
    scale = float(np.max(np.abs(poles))) if poles.size else 0.0
    return int(np.sum(np.abs(poles) <= 1e-9 * scale)) if scale > 0 else 0


def evaluator(model):
    """The response of a small model by direct solves, of a large one through its eigenvectors."""
    return DirectResponse(model) if direct_is_cheap(model) else Responder(first_order(model))


@dataclass(frozen=True)
class StableParts:
    """The parts of a full and a reduced model without their (common) poles at s = 0.

    A model with rigid-body modes has no finite static gain, and near s = 0 a direct solve of
    ``K + s D + s^2 M`` loses the digits that the difference ``G - G_r`` consists of (its pivot
    for the rigid-body direction is ``s * d`` against entries of ``||K||``). The error sweep then
    runs on the stable parts (split off exactly in the reduced model, by a Schur or modal form in
    the full one); every peak it finds is re-evaluated by direct solves of the whole models.
    """

    full: object  # callable omega -> (k, p, m): stable part of the full model
    reduced: object  # callable: stable part of the reduced model
    full_poles: np.ndarray
    full_static: np.ndarray
    reduced_static: np.ndarray
    residue_mismatch: float | None = None  # |R_full - R_reduced| of the 1/s terms, where known
    residue: float | None = None


def stable_parts(full, reduced: StateSpaceModel, r: int, full_stable, full_poles: np.ndarray, full_static: np.ndarray,
                 rigid: RigidBodyPart | None) -> StableParts:
    """:class:`StableParts` of a full model (its stable part given) and a reduced model whose first r
    states are its stable part; with a :class:`RigidBodyPart`, the full model's static gain without its
    s = 0 poles and its residue come from M, D, K directly (more accurate than any split)."""
    red = StateSpaceModel(reduced.a[:r, :r], reduced.b[:r], reduced.c[:, :r], reduced.d, reduced.state_names[:r],
                          reduced.input_names, reduced.output_names)
    red_marginal = StateSpaceModel(reduced.a[r:, r:], reduced.b[r:], reduced.c[:, r:], np.zeros_like(reduced.d),
                                   reduced.state_names[r:], reduced.input_names, reduced.output_names)
    mismatch = residue = None
    if rigid is not None:
        full_static = rigid.static_rest
        kept = residue_of(red_marginal)
        if kept is not None and kept.shape == rigid.residue.shape:
            mismatch = float(np.linalg.norm(rigid.residue - kept, 2))
            residue = float(np.linalg.norm(rigid.residue, 2))
    g_red = DirectResponse(red)
    return StableParts(full_stable, g_red, full_poles, full_static, g_red.static_gain() if r else red.d.copy(), mismatch, residue)


def model_parts(model, rigid_body_modes: int | None = None) -> dict | None:
    """Stable part and s = 0 data of any model with poles at s = 0 (None without such poles).

    Keys: ``response`` (callable), ``poles`` (non-zero poles), ``static`` (static gain without the
    s = 0 poles), ``residue`` (1/s coefficient, or None for undamped rigid modes) and
    ``marginal_states``. For a second-order model with damped rigid-body modes everything comes
    from M, D, K directly (:class:`RigidBodyPart`: bordered solves, no transform), otherwise from an
    ordered Schur form of the scaled first-order model.
    """
    from .balanced import _Decomposition

    rigid = rigid_body_part(model, rigid_body_modes)
    if rigid is not None and (direct_is_cheap(model) or model_order(model) > LARGE_MODEL):
        return {"response": rigid.stable_response, "poles": sweep_poles(model), "static": rigid.static_rest,
                "residue": rigid.residue, "marginal_states": rigid.marginal.order}
    if model_order(model) > LARGE_MODEL:
        from ..analysis.modal import modal_analysis

        lowest = modal_analysis(model, damped=False, modes=min(model.n_dof, (rigid_body_modes or 0) + 1),
                                rigid_body_modes=rigid_body_modes)
        if not any(mode.rigid_body for mode in lowest.modes):
            return None  # a second-order model without rigid-body modes has no poles at s = 0
        raise AnalysisError(f"a model of {model_order(model)} states whose rigid-body modes have no damping to ground: its "
                            "stable part would need a dense Schur form (not done above "
                            f"{LARGE_MODEL} states)")
    parts = _Decomposition(first_order(model))
    if parts.marginal is None:
        return None
    stable = parts.stable_model()
    return {
        "response": evaluator(stable),
        "poles": parts.poles[np.abs(parts.poles) > 0],
        "static": rigid.static_rest if rigid is not None else DirectResponse(stable).static_gain(),
        "residue": rigid.residue if rigid is not None else residue_of(parts.marginal),
        "marginal_states": parts.marginal.order,
    }


LARGE_MODEL = 4000  # states: above this no dense n x n factorisation (Schur, eig) is attempted


def direct_is_cheap(model) -> bool:
    """Small dense models and sparse second-order ones are swept by direct solves of their own matrices."""
    return model_order(model) <= DIRECT_LIMIT or (isinstance(model, SecondOrderModel) and DirectResponse(model).sparse)


def sweep_poles(model) -> np.ndarray:
    """Pole locations that place the error sweep: all poles of a small model; for a large sparse one the
    lowest damped modes and the extreme frequency (an upper bound of omega from the diagonals)."""
    if model_order(model) <= LARGE_MODEL:
        poles = model_poles(model)
        return poles[np.abs(poles) > 1e-9 * np.max(np.abs(poles))]
    from ..analysis.modal import modal_analysis

    # the lowest undamped modes with their own modal damping c = phi^T D phi: s = -c/2 + j sqrt(w^2 - c^2/4)
    result = modal_analysis(model, modes=min(model.n_dof, 40), damped=False)
    values = []
    for mode in result.modes:
        if mode.rigid_body:
            continue
        w = 2 * np.pi * mode.frequency_hz
        c = float(mode.shape @ (model.damping @ mode.shape))
        values.append(complex(-c / 2, np.sqrt(max(w * w - c * c / 4, 0.0))) if c * c < 4 * w * w else complex(-w, 0.0))
    values = np.array(values, dtype=complex)
    mass, stiffness = model.mass, model.stiffness
    top = float(np.sqrt(2 * np.max(np.abs(stiffness.diagonal()) / np.abs(mass.diagonal()))))
    return np.concatenate([values, [complex(0.0, top)]])


def compare_parts(full: dict, reduced: dict) -> StableParts:
    """:class:`StableParts` from the :func:`model_parts` of a full and a reduced model."""
    mismatch = residue = None
    if full["residue"] is not None and reduced["residue"] is not None and full["residue"].shape == reduced["residue"].shape:
        mismatch = float(np.linalg.norm(full["residue"] - reduced["residue"], 2))
        residue = float(np.linalg.norm(full["residue"], 2))
    return StableParts(full["response"], reduced["response"], full["poles"], full["static"], reduced["static"], mismatch, residue)


class _Memo:
    """A frequency response that remembers its values (the error and the norm sweeps share one grid)."""

    def __init__(self, response):
        self.response = response
        self.cache: dict[float, np.ndarray] = {}

    def __call__(self, omega) -> np.ndarray:
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        missing = np.array([w for w in dict.fromkeys(omega.tolist()) if w not in self.cache])
        if missing.size:
            self.cache.update(zip(missing.tolist(), self.response(missing)))
        return np.array([self.cache[w] for w in omega.tolist()])


def error_norms(full, reduced: StateSpaceModel, *, poles=None, fast=None, stable_parts: StableParts | None = None,
                reference_norm: float | None = None) -> dict:
    """H-infinity and static errors of ``reduced`` against ``full`` exactly as given.

    Parameters
    ----------
    full : SecondOrderModel or StateSpaceModel
        The user's model (with its rigid-body modes, if any: the reduced model keeps them).
    reduced : StateSpaceModel
    poles : array, optional
        Poles of ``full`` (from a Schur or modal form the caller already has): they place the sweep.
    fast : callable, optional
        ``fast(omega) -> (k, p, m)``: a fast evaluation of ``full`` for large models (verified).
    stable_parts : StableParts, optional
        For a full model with poles at s = 0 (see :class:`StableParts`).
    reference_norm : float, optional
        ``||G||_inf`` to relate the error to (of the stable part when ``full`` has poles at s = 0).

    Returns
    -------
    dict with ``hinf_error``, ``hinf_error_frequency_hz``, ``hinf_full``, ``hinf_error_relative``,
    ``dc_gain_error``, ``norm_method`` and ``warnings`` (tuple of str).
    """
    g = DirectResponse(full)
    g_r = DirectResponse(reduced)
    if poles is None:
        poles = model_poles(full) if model_order(full) <= LARGE_MODEL else sweep_poles(full)
    reduced_poles = reduced.poles() if reduced.order else np.array([], dtype=complex)
    warnings = []
    if stable_parts is not None:
        grid_poles = stable_parts.full_poles
        evaluate = _Memo(stable_parts.full)

        def error(omega):
            return evaluate(omega) - stable_parts.reduced(omega)

        verify = True
        how = ("on the stable parts (the s = 0 poles split off); the peaks re-evaluated by direct solves of both "
               "whole models")
    else:
        grid_poles = poles
        direct = g.states <= DIRECT_LIMIT or fast is None
        evaluate = _Memo(g if direct else fast)

        def error(omega):
            return evaluate(omega) - g_r(omega)

        verify = not direct
        how = ("each a direct solve of the full model's own matrices" if direct else
               "on a fast (eigen/modal) evaluation of the full model; the peaks re-evaluated by direct solves")
    estimate = hinf_norm(error, grid_poles, extra_poles=(reduced_poles[np.abs(reduced_poles) > 0],))
    value, frequency = estimate.value, estimate.frequency
    method = f"pole-aware log sweep with bounded refinement of each peak ({estimate.evaluations} evaluations), {how}"
    if verify and frequency > 0:
        # the reported value is a direct one: re-evaluate the peak found by direct solves of both models
        checked = float(_sigma_max(g(np.array([frequency])) - g_r(np.array([frequency])))[0])
        if abs(value - checked) > VERIFY_TOLERANCE * max(checked, value):
            warnings.append(f"the sweep's evaluation gives an error of {value:.4g} at {frequency / (2 * math.pi):.4g} Hz, "
                            f"direct solves of the two models {checked:.4g}: the larger is reported")
        value = max(value, checked)
    elif verify:
        method += "; the largest error is at s = 0 (no direct check there)"
    if reference_norm is None:
        reference_norm = hinf_norm(evaluate, grid_poles).value
    if stable_parts is not None:
        dc_error = float(np.linalg.norm(stable_parts.full_static - stable_parts.reduced_static, 2))
        method += "; static error of the stable parts (a model with poles at s = 0 has no finite static gain)"
        if stable_parts.residue_mismatch is not None and stable_parts.residue:
            method += (f"; the 1/s terms (rigid-body residues) differ by {stable_parts.residue_mismatch:.3g}, "
                       f"{stable_parts.residue_mismatch / stable_parts.residue:.2g} of the residue")
            if stable_parts.residue_mismatch > 1e-6 * stable_parts.residue:
                warnings.append(f"the rigid-body (s = 0) parts of the full and reduced models differ: residue mismatch "
                                f"{stable_parts.residue_mismatch:.3g} against {stable_parts.residue:.3g}, so |G - Gr| grows like "
                                "1/w towards w = 0 and the H-infinity error of the whole model is infinite")
    else:
        try:
            dc_error = float(np.linalg.norm(g.static_gain() - g_r.static_gain(), 2))
        except AnalysisError:
            dc_error = math.nan
            method += "; static gain error not defined (a pole at s = 0)"
    return {
        "hinf_error": value,
        "hinf_error_frequency_hz": frequency / (2 * math.pi),
        "hinf_full": reference_norm,
        "hinf_error_relative": value / reference_norm if reference_norm > 0 else math.nan,
        "dc_gain_error": dc_error,
        "norm_method": method,
        "warnings": tuple(warnings),
    }


@dataclass(frozen=True, eq=False)
class RigidBodyPart:
    """The s = 0 poles of a second-order model whose rigid-body modes are damped to ground.

    With N the rigid-body shapes (``K N = 0``, mass-normalised), ``G(s) = R / s + G0 + O(s)``;
    with ``x = N alpha(s) / s + y(s)`` and ``N^T M y = 0`` the bordered system

        [[K + s D + s^2 M, (D + s M) N], [N^T M, 0]] [y; alpha] = [B; 0]

    is well conditioned as s -> 0 (unlike ``K + s D + s^2 M`` itself), so ``R = Cq N alpha(0)``
    and ``G0 = Cq (y(0) + N alpha'(0)) + Cv N alpha(0)`` follow from two solves with its s = 0
    matrix, and :meth:`stable_response` evaluates ``G(s) - R/s`` from the model's own matrices.
    ``marginal`` realises ``R / s`` exactly: ``xi' = alpha(0) u``, ``y = Cq N xi``.
    """

    model: SecondOrderModel
    shapes: np.ndarray  # N (n x k)
    alpha0: np.ndarray
    marginal: StateSpaceModel
    residue: np.ndarray
    static_rest: np.ndarray  # G0: the static gain of everything but the s = 0 poles

    def _bordered(self, s: complex):
        model, n_shapes = self.model, self.shapes
        k = n_shapes.shape[1]
        mass, damping, stiffness = model.mass, model.damping, model.stiffness
        if _issparse(stiffness):
            k0, k1, k2 = self._sparse_terms()
            return (k0 + s * k1 + (s * s) * k2).tocsc() if s != 0 else k0.tocsc()
        top = (damping + s * mass) @ n_shapes
        bottom = (mass @ n_shapes).T
        return np.block([[stiffness + s * damping + s * s * mass, top], [bottom, np.zeros((k, k))]])

    def _sparse_terms(self):
        """The bordered matrix as K_b + s D_b + s^2 M_b, in the banded order (computed once)."""
        if "terms" not in self.__dict__:
            import scipy.sparse as sp

            model, shapes = self.model, self.shapes
            k = shapes.shape[1]
            mass, damping, stiffness = (sp.csr_matrix(x) for x in (model.mass, model.damping, model.stiffness))
            zero = sp.csr_matrix((k, k))
            order = self._ordering()
            terms = (sp.bmat([[stiffness, sp.csr_matrix(damping @ shapes)], [sp.csr_matrix((mass @ shapes).T), zero]]),
                     sp.bmat([[damping, sp.csr_matrix(mass @ shapes)], [sp.csr_matrix((k, model.n_dof)), zero]]),
                     sp.bmat([[mass, sp.csr_matrix((model.n_dof, k))], [sp.csr_matrix((k, model.n_dof)), zero]]))
            object.__setattr__(self, "terms", tuple(t.tocsr()[order][:, order].tocsc() for t in terms))
        return self.__dict__["terms"]

    def solve(self, s: complex, rhs: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(y, alpha) of the bordered system at s (right-hand side [B; 0] unless given)."""
        model = self.model
        n, k = model.n_dof, self.shapes.shape[1]
        if rhs is None:
            b = np.asarray(model.input_matrix, dtype=float)
            rhs = np.vstack([b, np.zeros((k, b.shape[1]))])
        rhs = rhs.astype(complex if s != 0 else float)
        matrix = self._bordered(s)
        if _issparse(matrix):
            solution = _banded_solve(matrix, rhs, self._ordering())
        else:
            solution = np.linalg.solve(matrix, rhs)
        return solution[:n], solution[n:]

    def _ordering(self) -> np.ndarray:
        """Reverse Cuthill-McKee order of M, D, K with the border last: a fill-reducing order that keeps the
        dense border row and column out of the elimination until the end (SuperLU's COLAMD does not)."""
        if "ordering" not in self.__dict__:
            import scipy.sparse as sp
            from scipy.sparse.csgraph import reverse_cuthill_mckee

            model = self.model
            pattern = sp.csr_matrix(abs(model.stiffness) + abs(model.damping) + abs(model.mass))
            order = reverse_cuthill_mckee(pattern, symmetric_mode=True)
            object.__setattr__(self, "ordering", np.concatenate([order, np.arange(model.n_dof, model.n_dof + self.shapes.shape[1])]))
        return self.__dict__["ordering"]

    def stable_response(self, omega) -> np.ndarray:
        """``G(jw) - R/(jw)`` for every w (the static gain without the s = 0 poles at w = 0)."""
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        model = self.model
        cq, cv, ca = (np.asarray(x) for x in (model.output_position, model.output_velocity, model.output_acceleration))
        out = np.empty((len(omega), cq.shape[0], model.input_matrix.shape[1]), dtype=complex)
        for index, w in enumerate(omega):
            if w == 0:
                out[index] = self.static_rest
                continue
            s = 1j * w
            y, alpha = self.solve(s)
            n_alpha = self.shapes @ alpha
            value = cq @ self.shapes @ (alpha - self.alpha0) / s + cq @ y + cv @ (n_alpha + s * y)
            if np.any(ca):
                value = value + ca @ (s * n_alpha + s * s * y)
            out[index] = value
        return out


def _banded_solve(permuted, rhs: np.ndarray, order: np.ndarray) -> np.ndarray:
    """Solve a bordered sparse system already in its banded order (threshold pivoting, one refinement step)."""
    import scipy.sparse.linalg as spla

    lu = spla.splu(permuted, permc_spec="NATURAL", diag_pivot_thresh=0.1)
    b = rhs[order]
    x = lu.solve(b)
    x = x + lu.solve(b - permuted @ x)
    out = np.empty_like(x)
    out[order] = x
    return out


def rigid_body_part(model, count: int | None) -> RigidBodyPart | None:
    """:class:`RigidBodyPart` of a second-order model, or None (no rigid-body mode, undamped ones, state space)."""
    if not isinstance(model, SecondOrderModel):
        return None
    from ..analysis.modal import modal_analysis

    n = model.n_dof
    try:
        modes = modal_analysis(model, damped=False, modes=min(n, (count or 0) + 1), rigid_body_modes=count)
    except AnalysisError:
        return None
    rigid = [m.shape for m in modes.modes if m.rigid_body]
    if not rigid:
        return None
    shapes = np.column_stack(rigid)
    k = shapes.shape[1]
    ndn = shapes.T @ (model.damping @ shapes)
    if np.linalg.cond(ndn) > 1e12:
        return None  # a rigid-body mode without damping to ground: a double integrator, left to the Schur split
    part = RigidBodyPart(model, shapes, np.zeros((k, 1)), None, None, None)
    try:
        y0, a0 = part.solve(0.0)
        y1, a1 = part.solve(0.0, np.vstack([-(model.damping @ y0 + model.mass @ (shapes @ a0)), np.zeros_like(a0)]))
    except (np.linalg.LinAlgError, RuntimeError):
        return None
    if not (np.all(np.isfinite(a0)) and np.all(np.isfinite(a1)) and np.all(np.isfinite(y1))):
        return None
    cq, cv = np.asarray(model.output_position), np.asarray(model.output_velocity)
    residue = cq @ shapes @ a0
    static_rest = cq @ (y0 + shapes @ a1) + cv @ shapes @ a0
    marginal = StateSpaceModel(np.zeros((k, k)), a0, cq @ shapes, np.zeros_like(residue),
                               tuple(f"rigid{i + 1}" for i in range(k)), model.input_names, model.output_names)
    return RigidBodyPart(model, shapes, a0, marginal, residue, static_rest)


def residue_of(marginal: StateSpaceModel) -> np.ndarray | None:
    """The 1/s coefficient of a marginal part whose state matrix is zero (simple poles at s = 0)."""
    if marginal is None or marginal.order == 0 or np.any(marginal.a):
        return None
    return marginal.c @ marginal.b


@dataclass(frozen=True, eq=False)
class ReductionResult:
    """A reduced model and the evidence of its quality (the report presents this object).

    Errors are measured against the model as given (see the module docstring); ``error_bound``
    is the a-priori ``2 * sum(tail Hankel singular values)`` of the balanced methods, ``None``
    otherwise; ``warnings`` flags every reported number that is not what it claims (an error
    outside its own bounds, a fast evaluation that disagreed with a direct solve).
    """

    method: str
    full: StateSpaceModel | None  # first-order form of the full model (None above LARGE_MODEL states: never formed)
    reduced: StateSpaceModel
    full_order: int
    order: int
    hinf_error: float
    hinf_error_relative: float
    hinf_error_frequency_hz: float
    dc_gain_error: float
    kept_marginal_states: int
    hankel_singular_values: np.ndarray | None = None
    cut: int | None = None  # number of Hankel singular values kept (stable part)
    error_bound: float | None = None
    lower_bound: float | None = None  # sigma_{r+1}: no reduced model of this order can do better
    minimal_order: int | None = None  # numerically minimal order (balanced methods)
    kept_modes: tuple[dict, ...] = ()
    notes: tuple[str, ...] = field(default=())
    warnings: tuple[str, ...] = field(default=())
    wall_time_s: float = 0.0
    norm_method: str = ""
    lumped_case: object = None  # lumping: the reduced LumpedModelSpec
    mode_comparison: tuple[dict, ...] = ()  # lumping: modes of full and lumped model
    label: str = ""
    responses: dict | None = None  # frequency and step responses of both models, for the report
    original: object = None  # the full model as given (SecondOrderModel or StateSpaceModel)
    reduced_second_order: SecondOrderModel | None = None  # modal truncation: the reduced model in M, D, K form

    def to_dict(self) -> dict:
        return {
            "method": self.method,
            "label": self.label or self.method,
            "full_order": self.full_order,
            "order": self.order,
            "hankel_singular_values": None if self.hankel_singular_values is None else [float(v) for v in self.hankel_singular_values],
            "minimal_order": self.minimal_order,
            "error_bound": self.error_bound,
            "lower_bound": self.lower_bound,
            "hinf_error": self.hinf_error,
            "hinf_error_relative": self.hinf_error_relative,
            "hinf_error_frequency_hz": self.hinf_error_frequency_hz,
            "dc_gain_error": self.dc_gain_error,
            "kept_marginal_states": self.kept_marginal_states,
            "kept_modes": list(self.kept_modes),
            "mode_comparison": list(self.mode_comparison),
            "norm_method": self.norm_method,
            "wall_time_s": self.wall_time_s,
            "notes": list(self.notes),
            "warnings": list(self.warnings),
        }

    def to_pandas(self):
        import pandas as pd

        rows = [{"quantity": k, "value": v} for k, v in self.to_dict().items() if isinstance(v, (int, float)) or v is None]
        return pd.DataFrame(rows).set_index("quantity")


def bound_warnings(hinf_error: float, lower: float | None, upper: float | None, scale: float) -> tuple[str, ...]:
    """Warnings for a measured H-infinity error outside ``[lower, upper]`` (the balanced bounds)."""
    out = []
    floor = 1e3 * np.finfo(float).eps * scale  # what evaluating G in double precision can resolve
    if upper is not None and hinf_error > upper * (1 + BOUND_TOLERANCE):
        why = (" (both at the round-off level of evaluating G, ~{:.2g})".format(floor) if hinf_error <= floor else
               f" by {hinf_error - upper:.2g} ({(hinf_error - upper) / scale:.2g} of ||G||inf: round-off in computing the "
               "reduced model, or a wrong Hankel singular value)" if scale > 0 else "")
        out.append(f"the measured H-infinity error {hinf_error:.4g} exceeds its a-priori bound 2*sum(tail HSV) = {upper:.4g}{why}")
    if lower is not None and hinf_error < lower * (1 - BOUND_TOLERANCE):
        out.append(f"the measured H-infinity error {hinf_error:.4g} is below its lower bound sigma_(r+1) = {lower:.4g}: "
                   "the sweep missed the peak or a Hankel singular value is wrong")
    return tuple(out)


@dataclass(frozen=True, eq=False)
class ReductionSet:
    """All reductions a case declares, in order."""

    results: tuple[ReductionResult, ...]

    def to_dict(self) -> dict:
        return {"reductions": [r.to_dict() for r in self.results]}

    def tables(self) -> dict:
        import pandas as pd

        rows = []
        for r in self.results:
            row = {k: v for k, v in r.to_dict().items() if not isinstance(v, (list, dict))}
            rows.append(row)
        return {"reduce": pd.DataFrame(rows)}
