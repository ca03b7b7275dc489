r"""Balanced truncation and singular-perturbation approximation (square-root method, SciPy + numba).

Moore 1981; Tombs & Postlethwaite 1987 (square root); Liu & Anderson 1989 (singular
perturbation); Hammarling 1982 (Cholesky factors of the Gramians). The steps, on the model as
given (``A, B, C, D`` or ``E, A, ...``, or M, D, K through its first-order form):

1. *scale* the states by powers of two (:func:`~.gramians.balance`, SLICOT TB01ID's rule; exact,
   so the scaled model is the same model);
2. one real Schur form ``A = Z T Z^T``; poles with ``Re(s) >= -tol * max|s|`` (rigid-body
   modes) are reordered to the end and split off (additive decomposition, Safonov-Chiang-Limebeer
   style: ``T11 X - X T22 = -T12`` removes the coupling), so ``G = G_stable + G_marginal``; poles
   with ``|s| <= tol * max|s|`` are set to exactly 0 (a rigid-body mode computed as +1.5e-9 rad/s
   would make the reduced model unstable);
3. the *Cholesky factors* ``P = Lp Lp^T``, ``Q = Lq Lq^T`` of the stable part's Gramians directly
   from ``T11`` (:func:`~.gramians.cholesky_factor`, residual-checked) -- never a Gramian formed
   in full and factored afterwards, which loses the small Hankel singular values;
4. ``Lq^T Lp = U S V^T`` gives the Hankel singular values S and the projections
   ``T_R = Lp V_r S_r^-1/2``, ``T_L = Lq U_r S_r^-1/2``; the reduced model is the projection of
   the *scaled original* matrices (not of T) onto these bases, mapped back through Z;
5. the marginal part is appended exactly.

The numerically minimal order is the number of Hankel singular values above
``n * eps * sigma_1`` (SLICOT AB09AD's rule); a larger order is refused with that order named.
Bounds for the stable part: ``sigma_{r+1} <= ||G - G_r||_inf <= 2 (sigma_{r+1} + ... + sigma_n)``;
a measured error outside them is reported as a warning.
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import AnalysisError
from ..models.linear import SecondOrderModel, StateSpaceModel
from .base import ReductionOrderError, ReductionResult, bound_warnings, error_norms, first_order, hinf_norm, rigid_body_part
from .gramians import balance, cholesky_factor

MARGINAL_TOLERANCE = 1e-9  # Re(s) >= -tol * max|s| counts as marginal: kept exactly; |s| <= tol * max|s| is s = 0
# modal-coordinate Gramians (proportional damping) only from this size on: they pay off in speed there, while
# on small models the dense path is as fast and more accurate (LF10: 1.8e-15 against 1.3e-14 at order 10)
STRUCTURED_MIN_DOF = 100
# relative |G_schur - G| above which the reduced model projects the original matrices: the Schur form's own
# model error would otherwise be inherited (LF10: 1.3e-9 of |G|); below it the Schur form is projected, which
# keeps the rounding of factors and projection consistent (heat-cont, order 18: 1.3e-15 against 4.4e-13)
SCHUR_DISCREPANCY = 1e-11


def _quasi_triangular_eigenvalues(t: np.ndarray) -> np.ndarray:
    """Eigenvalues of a real Schur form, one per diagonal position, from its 1x1 and 2x2 blocks."""
    n = t.shape[0]
    values = np.empty(n, dtype=complex)
    i = 0
    while i < n:
        if i + 1 < n and t[i + 1, i] != 0.0:
            a, b, c, d = t[i, i], t[i, i + 1], t[i + 1, i], t[i + 1, i + 1]
            mean, disc = (a + d) / 2, ((a - d) / 2) ** 2 + b * c
            root = np.sqrt(complex(disc))
            values[i], values[i + 1] = mean + root, mean - root
            i += 2
        else:
            values[i] = t[i, i]
            i += 1
    return values


def _block_select(t: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """trsen's selection: both rows of a 2x2 block selected together."""
    select = mask.copy()
    n = t.shape[0]
    for i in range(n - 1):
        if t[i + 1, i] != 0.0:
            select[i] = select[i + 1] = mask[i] or mask[i + 1]
    return select


def _snap_zero_poles(t22: np.ndarray, scale: float) -> tuple[np.ndarray, int]:
    """The marginal Schur block with every pole within ``tol * scale`` of 0 made exactly 0."""
    t22 = t22.copy()
    values = _quasi_triangular_eigenvalues(t22)
    n = t22.shape[0]
    snapped = 0
    i = 0
    while i < n:
        size = 2 if i + 1 < n and t22[i + 1, i] != 0.0 else 1
        if np.all(np.abs(values[i: i + size]) <= MARGINAL_TOLERANCE * scale):
            for k in range(i, i + size):
                t22[k, k] = 0.0
            if size == 2:  # a pair +-j*eps at the origin: a double integrator [[0, b], [0, 0]]
                t22[i + 1, i] = 0.0
            snapped += size
        i += size
    return t22, snapped


class _Decomposition:
    """The scaled explicit model, its ordered Schur form and the stable/marginal split.

    ``right`` (n x s) and ``left`` (n x s) map stable Schur coordinates to and from the scaled
    coordinates: ``x_scaled = right @ x_stable + ...`` and ``x_stable = left.T @ x_scaled``.
    """

    def __init__(self, model: StateSpaceModel):
        import scipy.linalg

        self.model = model
        a, b, c = model.a, model.b, model.c
        n = model.order
        self.scale = balance(a, b, c) if n else np.ones(0)
        d = self.scale
        self.a = a * d[None, :] / d[:, None]
        self.b = b / d[:, None]
        self.c = c * d[None, :]
        self.snapped = 0
        if n == 0:
            self.t11, self.b1, self.c1 = np.zeros((0, 0)), np.zeros((0, b.shape[1])), np.zeros((c.shape[0], 0))
            self.z1 = self.left = np.zeros((0, 0))
            self.marginal = None
            self.poles = np.zeros(0, dtype=complex)
            return
        t, z = scipy.linalg.schur(self.a, output="real")
        eig = _quasi_triangular_eigenvalues(t)
        pole_scale = max(float(np.max(np.abs(eig))), 1e-300)
        stable_mask = eig.real < -MARGINAL_TOLERANCE * pole_scale
        sdim = int(np.sum(stable_mask))
        if 0 < sdim < n:
            select = _block_select(t, stable_mask)
            t, z, *rest = scipy.linalg.lapack.dtrsen(select.astype(np.int32), t, z, job="N")
            if rest[-1] != 0:
                raise AnalysisError("reordering the Schur form failed (LAPACK trsen)")
            eig = _quasi_triangular_eigenvalues(t)
        zb, cz = z.T @ self.b, self.c @ z
        self.marginal = None
        if sdim == n:
            self.t11, self.b1, self.c1 = t, zb, cz
            self.z1 = self.left = z
            self.poles = eig
            return
        if sdim == 0:
            raise AnalysisError("the model has no stable part to reduce (every pole is marginal or unstable)")
        t11, t12, t22 = t[:sdim, :sdim], t[:sdim, sdim:], t[sdim:, sdim:]
        x = scipy.linalg.solve_sylvester(t11, -t22, -t12)
        if not np.all(np.isfinite(x)) or np.max(np.abs(x)) > 1e12 * max(1.0, np.max(np.abs(t12))):
            raise AnalysisError("stable and marginal poles are too close to separate the model")
        t22, self.snapped = _snap_zero_poles(t22, pole_scale)
        self.t11, self.b1, self.c1 = t11, zb[:sdim] - x @ zb[sdim:], cz[:, :sdim]
        self.z1 = z[:, :sdim]
        self.left = z @ np.vstack([np.eye(sdim), -x.T])
        b2 = zb[sdim:]
        c2 = cz[:, :sdim] @ x + cz[:, sdim:]
        # marginal part in the user's (unscaled) coordinates' units: states are Schur coordinates
        k = n - sdim
        self.marginal = StateSpaceModel(t22, b2, c2, np.zeros_like(model.d), tuple(f"marginal{i + 1}" for i in range(k)),
                                        model.input_names, model.output_names)
        eig = eig.copy()
        marginal_eig = _quasi_triangular_eigenvalues(t22)
        eig[sdim:] = marginal_eig
        self.poles = eig

    def stable_model(self) -> StateSpaceModel:
        """The stable part in its Schur coordinates (for presentation and norms, not for errors)."""
        m = self.model
        return StateSpaceModel(self.t11, self.b1, self.c1, m.d, tuple(f"s{i + 1}" for i in range(self.t11.shape[0])),
                               m.input_names, m.output_names)

    def schur_discrepancy(self) -> float:
        """``max |G_schur - G| / max |G|`` at three frequencies spanning the poles: how well the Schur
        form (T11 and its split-off marginal part) represents the scaled original, G by direct solves."""
        from .base import DirectResponse, _sigma_max

        if self.t11.shape[0] == 0:
            return 0.0
        magnitude = np.abs(self.poles[np.abs(self.poles) > 0])
        omega = np.array([magnitude.min(), np.sqrt(magnitude.min() * magnitude.max()), magnitude.max()])
        m = self.model
        schur = DirectResponse(StateSpaceModel(self.t11, self.b1, self.c1, m.d, tuple(f"s{i}" for i in range(self.t11.shape[0])),
                                               m.input_names, m.output_names))(omega)
        if self.marginal is not None:
            schur = schur + DirectResponse(self.marginal)(omega)
        scaled = StateSpaceModel(self.a, self.b, self.c, m.d, m.state_names, m.input_names, m.output_names)
        direct = DirectResponse(scaled)(omega)
        return float(np.max(_sigma_max(schur - direct)) / max(np.max(_sigma_max(direct)), 1e-300))

    def project(self, t_r: np.ndarray, t_l: np.ndarray, *, original: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(W^T A V, W^T B, C V)`` with ``V = Z1 T_R``, ``W = left T_L`` of the scaled original (``original``)
        or ``T_L^T T11 T_R`` of the Schur form the factors were computed from (consistent rounding: the better
        choice unless the Schur form itself misrepresents the model, as on LF10)."""
        if not original:
            return t_l.T @ self.t11 @ t_r, t_l.T @ self.b1, self.c1 @ t_r
        v = self.z1 @ t_r
        w = self.left @ t_l
        return w.T @ (self.a @ v), w.T @ self.b, self.c @ v


def split_marginal(model: StateSpaceModel) -> tuple[StateSpaceModel, StateSpaceModel | None]:
    """(stable part, marginal/unstable part or None) with G = G_stable + G_marginal.

    The stable part (in Schur coordinates of the scaled model) carries the feed-through D; the
    marginal part has D = 0 and its poles within ``tol * max|s|`` of zero set to exactly 0.
    """
    parts = _Decomposition(model.explicit())
    return parts.stable_model(), parts.marginal


def combine(stable: StateSpaceModel, marginal: StateSpaceModel | None, full: StateSpaceModel, prefix: str) -> StateSpaceModel:
    """Block-diagonal sum of a reduced stable part and the exact marginal part, with names."""
    names = tuple(f"{prefix}{i + 1}" for i in range(stable.order))
    if marginal is None or marginal.order == 0:
        return StateSpaceModel(stable.a, stable.b, stable.c, stable.d, names, full.input_names, full.output_names)
    r, k = stable.order, marginal.order
    a = np.zeros((r + k, r + k))
    a[:r, :r], a[r:, r:] = stable.a, marginal.a
    return StateSpaceModel(a, np.vstack([stable.b, marginal.b]), np.hstack([stable.c, marginal.c]), stable.d + marginal.d,
                           names + marginal.state_names, full.input_names, full.output_names)


def observability_factor(t: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Lower triangular Lq with ``Lq Lq^T = Q``, ``T^T Q + Q T + C^T C = 0``.

    With the flip J: ``J T^T J`` is upper quasi-triangular and ``Q = J Ũ Ũ^T J`` for the
    controllability factor Ũ of ``(J T^T J, J C^T)``; ``Lq = J Ũ J``.
    """
    flipped = np.ascontiguousarray(t[::-1, ::-1].T)
    u = cholesky_factor(flipped, np.ascontiguousarray(c.T[::-1]))
    return np.ascontiguousarray(u[::-1, ::-1])


def minimal_order(hsv: np.ndarray, n: int) -> int:
    """Number of Hankel singular values above ``n * eps * sigma_1`` (the rest are round-off)."""
    if hsv.size == 0:
        return 0
    return int(np.sum(hsv > n * np.finfo(float).eps * hsv[0]))


class BalancedTruncation:
    """Square-root balanced truncation; ``dc=True`` gives the singular perturbation variant.

    A first-order lag 1/(s + 1) in series with a faster one 0.1/(s + 10): the order-1 model keeps
    the slow pole, and its error lies between the tail Hankel singular value and twice it.

    >>> import numpy as np
    >>> from mechsim.models.linear import StateSpaceModel
    >>> full = StateSpaceModel(np.array([[-1.0, 0.0], [0.0, -10.0]]), np.array([[1.0], [1.0]]),
    ...                        np.array([[1.0, 0.1]]), np.zeros((1, 1)), ("x1", "x2"), ("u",), ("y",))
    >>> reductor = BalancedTruncation(full)
    >>> reduced = reductor.reduce(order=1)
    >>> reduced.order
    1
    """

    def __init__(self, full: StateSpaceModel | SecondOrderModel, *, dc: bool = False, rigid_body_modes: int | None = None):
        """``full`` as a state-space model, or as a second-order model: then, with proportional
        damping, the Gramians are built in modal coordinates (see :mod:`.modal_form`)."""
        from .base import LARGE_MODEL, model_order

        self.dc = dc
        self.original = full
        start = time.perf_counter()
        if model_order(full) > LARGE_MODEL:
            raise AnalysisError(
                f"balanced truncation of a {model_order(full)}-state model needs a dense Schur form and n x n Gramian factors "
                f"(not done above {LARGE_MODEL} states: a sparse low-rank Gramian solver is not implemented); reduce it "
                "with method modal, which works on the sparse M, D, K and keeps the second-order structure")
        structured = None
        if isinstance(full, SecondOrderModel) and full.n_dof >= STRUCTURED_MIN_DOF:
            from .modal_form import modal_form

            structured = modal_form(full, rigid_body_modes=rigid_body_modes)
        self.full = first_order(full)
        self.stable_structured = None
        if structured is not None:
            blocks, marginal = structured
            stable = blocks.dense()
            t = stable.a  # block diagonal with 2x2 blocks: a quasi-triangular matrix as it stands
            try:
                lp, lq = cholesky_factor(t, stable.b), observability_factor(t, stable.c)
            except AnalysisError:  # e.g. a heavily overdamped mode: its 2x2 Gramian is numerically singular
                structured = None
        if structured is not None:
            self.stable_structured, self.marginal, self.stable, self.lp, self.lq = blocks, marginal, stable, lp, lq
            self.parts = None
            self.poles = np.concatenate([blocks.poles(), self.marginal.poles() if self.marginal is not None else []])
            self.structure = ("modal coordinates of M, D, K (proportional damping): Cholesky factors of the Gramians "
                              "by Hammarling's method on the block-diagonal state matrix")
        else:
            self.parts = _Decomposition(self.full)
            self.marginal = self.parts.marginal
            self.stable = self.parts.stable_model()
            self.lp = cholesky_factor(self.parts.t11, self.parts.b1)
            self.lq = observability_factor(self.parts.t11, self.parts.c1)
            self.poles = self.parts.poles
            discrepancy = self.parts.schur_discrepancy()
            self.project_original = discrepancy > SCHUR_DISCREPANCY
            self.structure = ("states scaled by powers of two (exact), one ordered real Schur form, Cholesky factors of "
                              "both Gramians by Hammarling's method (residual-checked); the reduced model projects "
                              + (f"the scaled original matrices (the Schur form misrepresents G by {discrepancy:.1e} of |G|)"
                                 if self.project_original else
                                 f"the Schur form (it represents G to {discrepancy:.1e} of |G|)"))
        # rigid-body modes of a second-order model: their s = 0 part straight from M, D, K (exact residue)
        self.rigid = rigid_body_part(full, rigid_body_modes) if isinstance(full, SecondOrderModel) else None
        if self.rigid is not None and self.marginal is not None and self.marginal.order == self.rigid.marginal.order \
                and not np.any(self.marginal.a):
            self.marginal = self.rigid.marginal
        elif self.rigid is not None:
            self.rigid = None
        u, s, vt = np.linalg.svd(self.lq.T @ self.lp)
        self.u, self.hsv, self.v = u, s, vt.T
        self.minimal = minimal_order(self.hsv, self.stable.order)
        self.setup_time = time.perf_counter() - start

    @property
    def kept_marginal_states(self) -> int:
        return 0 if self.marginal is None else self.marginal.order

    @property
    def minimal_order(self) -> int:
        """Numerically minimal order of the whole model (stable part plus the marginal states)."""
        return self.minimal + self.kept_marginal_states

    def error_bounds(self) -> np.ndarray:
        """a-priori bound 2 * sum_{i > r} sigma_i of the stable part, for r = 0 .. n_stable."""
        tail = np.concatenate([np.cumsum(self.hsv[::-1])[::-1], [0.0]])
        return 2 * tail

    def stable_order(self, order: int | None = None, tol: float | None = None) -> int:
        if (order is None) == (tol is None):
            raise AnalysisError("give exactly one of order or tol")
        n_marginal = self.kept_marginal_states
        if order is not None:
            if order < n_marginal:
                raise ReductionOrderError(f"order {order} is below the {n_marginal} marginal (rigid-body) states, which are always kept",
                                          minimal_order=self.minimal_order)
            r = order - n_marginal
            if r > self.minimal:
                tail = self.hsv[self.minimal] if self.minimal < self.hsv.size else 0.0
                raise ReductionOrderError(
                    f"order {order} exceeds the numerically minimal order {self.minimal_order} of the model: the Hankel "
                    f"singular values from sigma_{self.minimal + 1} = {tail:.3g} on are below n*eps*sigma_1 = "
                    f"{self.stable.order * np.finfo(float).eps * self.hsv[0]:.3g} (round-off); ask for at most {self.minimal_order}",
                    minimal_order=self.minimal_order)
        else:
            r = min(int(np.sum(self.hsv > tol * self.hsv[0])) if self.hsv.size else 0, self.minimal)
        return r

    def _bases(self, r: int) -> tuple[np.ndarray, np.ndarray]:
        scale = 1.0 / np.sqrt(self.hsv[:r])
        return self.lp @ self.v[:, :r] * scale, self.lq @ self.u[:, :r] * scale

    def _project(self, r: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        t_r, t_l = self._bases(r)
        if self.parts is not None:
            return self.parts.project(t_r, t_l, original=self.project_original)
        s = self.stable
        return t_l.T @ s.a @ t_r, t_l.T @ s.b, s.c @ t_r

    def reduce(self, order: int | None = None, tol: float | None = None) -> StateSpaceModel:
        r = self.stable_order(order, tol)
        stable = self.stable
        if r == 0:
            reduced = StateSpaceModel(np.zeros((0, 0)), np.zeros((0, stable.b.shape[1])), np.zeros((stable.c.shape[0], 0)),
                                      stable.d if not self.dc else self._static(), (), stable.input_names, stable.output_names)
            return combine(reduced, self.marginal, self.full, "balanced")
        if not self.dc:
            a, b, c = self._project(r)
            reduced = StateSpaceModel(a, b, c, stable.d, tuple(f"b{i}" for i in range(r)), stable.input_names, stable.output_names)
        else:
            reduced = self._singular_perturbation(r)
        return combine(reduced, self.marginal, self.full, "balanced")

    def _static(self) -> np.ndarray:
        s = self.stable
        return s.d - s.c @ np.linalg.solve(s.a, s.b)

    def _singular_perturbation(self, r: int) -> StateSpaceModel:
        """Balanced realization of the minimal part, the fast states residualised (DC matched)."""
        minimal = self.minimal
        s = self.stable
        a, b, c = self._project(minimal)
        a11, a12, a21, a22 = a[:r, :r], a[:r, r:], a[r:, :r], a[r:, r:]
        b1, b2, c1, c2 = b[:r], b[r:], c[:, :r], c[:, r:]
        if minimal == r:
            return StateSpaceModel(a11, b1, c1, s.d, tuple(f"b{i}" for i in range(r)), s.input_names, s.output_names)
        x = np.linalg.solve(a22, np.hstack([a21, b2]))
        x_a, x_b = x[:, :r], x[:, r:]
        return StateSpaceModel(a11 - a12 @ x_a, b1 - a12 @ x_b, c1 - c2 @ x_a, s.d - c2 @ x_b,
                               tuple(f"b{i}" for i in range(r)), s.input_names, s.output_names)

    def fast_response(self):
        """A fast evaluation of the full model for the error sweep of a large model (verified by direct solves)."""
        from .base import Responder

        if self.stable_structured is not None:
            blocks, marginal = self.stable_structured, self.marginal
            if marginal is None:
                return blocks.response
            g_m = Responder(marginal)
            return lambda omega: blocks.response(omega) + g_m(omega)
        return Responder(self.full)

    def stable_parts(self, reduced: StateSpaceModel, r: int):
        """:class:`~.base.StableParts` of the full and a reduced model, or None without marginal poles."""
        from .base import DirectResponse, evaluator, stable_parts

        if self.marginal is None:
            return None
        if self.stable_structured is not None:
            full, full_static = self.stable_structured.response, self.stable_structured.static_gain()
        else:
            full, full_static = evaluator(self.stable), DirectResponse(self.stable).static_gain()
        return stable_parts(self.original, reduced, r, full, self.poles[np.abs(self.poles) > 0], full_static, self.rigid)

    def stable_norm(self) -> float:
        """``||G_stable||_inf`` (the scale the relative error refers to)."""
        from .base import Responder

        stable = self.stable_structured if self.stable_structured is not None else self.stable
        response = stable.response if hasattr(stable, "response") else Responder(stable)
        return hinf_norm(response, self.poles[np.abs(self.poles) > 0] if self.marginal is not None else self.poles).value


def balanced_reduction(full: StateSpaceModel | SecondOrderModel, *, order: int | None = None, tol: float | None = None,
                       dc: bool = False, rigid_body_modes: int | None = None) -> ReductionResult:
    """Reduce and measure: Hankel singular values, bounds, H-infinity and DC errors against ``full``."""
    start = time.perf_counter()
    reductor = BalancedTruncation(full, dc=dc, rigid_body_modes=rigid_body_modes)
    reduced = reductor.reduce(order=order, tol=tol)
    r = reductor.stable_order(order, tol)
    k = reductor.kept_marginal_states
    reference = reductor.stable_norm()
    errors = error_norms(full, reduced, poles=reductor.poles, fast=reductor.fast_response(),
                         stable_parts=reductor.stable_parts(reduced, r), reference_norm=reference)
    bound = float(reductor.error_bounds()[r])
    notes = [f"Gramians: {reductor.structure}",
             f"numerically minimal order {reductor.minimal_order} (Hankel singular values above n*eps*sigma_1)"]
    if k:
        snapped = reductor.parts.snapped if reductor.parts is not None else k
        notes.append(f"{k} marginal/unstable state(s) (rigid-body modes) split off and kept exactly ({snapped} with its pole "
                     "at exactly s = 0); the bounds refer to the stable part, the errors to the whole model")
    lower = float(reductor.hsv[r]) if r < reductor.hsv.size else 0.0
    warnings = bound_warnings(errors["hinf_error"], lower, bound, reference) + errors["warnings"]
    return ReductionResult(
        method="balanced-dc" if dc else "balanced",
        full=reductor.full,
        reduced=reduced,
        full_order=reductor.full.order,
        order=reduced.order,
        hinf_error=errors["hinf_error"],
        hinf_error_relative=errors["hinf_error_relative"],
        hinf_error_frequency_hz=errors["hinf_error_frequency_hz"],
        dc_gain_error=errors["dc_gain_error"],
        kept_marginal_states=k,
        hankel_singular_values=reductor.hsv.copy(),
        cut=r,
        error_bound=bound,
        lower_bound=lower,
        minimal_order=reductor.minimal_order,
        notes=tuple(notes),
        warnings=warnings,
        wall_time_s=time.perf_counter() - start,
        norm_method=errors["norm_method"],
        original=full,
    )
