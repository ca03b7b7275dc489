r"""Eigenmode truncation with static correction (SICOMAT III.C, method 1).

Second-order models (lumped drive trains): keep the lowest undamped modes (or those up to
``fmax``) in modal coordinates, ``eta'' + Phi_r^T D Phi_r eta' + Omega_r^2 eta = Phi_r^T B u``,
and add the static response of the truncated flexible modes as a feed-through,

    D_r = D + Cq Phi_t Omega_t^-2 Phi_t^T B,

so the static gain of the flexible part is matched exactly ("cancel the m fastest modes with
matching static gain"). Rigid-body modes are always kept.

First-order models (state space from a file): eigenvalues of A, slowest kept (conjugate pairs
together), the fast ones residualised: ``D_r = D + C_t (-Lambda_t)^-1 B_t``.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..errors import AnalysisError
from ..models.linear import SecondOrderModel, StateSpaceModel
from .base import ReductionResult, compare_parts, error_norms, model_parts


def _choose(frequencies: np.ndarray, rigid: np.ndarray, order: int | None, fmax: float | None) -> np.ndarray:
    if (order is None) == (fmax is None):
        raise AnalysisError("modal truncation: give exactly one of order (number of modes) or fmax")
    if order is not None:
        if order < int(rigid.sum()):
            raise AnalysisError(f"keep at least the {int(rigid.sum())} rigid-body mode(s)")
        keep = np.zeros(len(frequencies), dtype=bool)
        keep[np.argsort(frequencies, kind="stable")[:order]] = True
    else:
        keep = frequencies <= fmax
    return keep | rigid


def _lowest_modes(model: SecondOrderModel, order: int | None, fmax: float | None, rigid_body_modes: int | None):
    """Undamped modes enough to choose from: all of a small model; of a large sparse one the lowest
    ``order`` (+1) or, for fmax, batches of ever more modes until one lies above fmax."""
    from ..analysis.modal import DENSE_LIMIT, modal_analysis

    n = model.n_dof
    if n <= DENSE_LIMIT:
        return modal_analysis(model, modes=n, damped=False, rigid_body_modes=rigid_body_modes)
    count = (order + 1) if order is not None else 20
    while True:
        count = min(count, n - 2)
        result = modal_analysis(model, modes=count, damped=False, rigid_body_modes=rigid_body_modes)
        if order is not None or result.frequencies_hz[-1] > fmax or count >= n - 2:
            return result
        count *= 2


def _flexibility(model: SecondOrderModel, rigid_shapes: np.ndarray) -> np.ndarray:
    """``sum over flexible modes phi phi^T B / omega^2`` (n x m) from one solve with K:
    ``(K + M N N^T M)^-1 B - N N^T B`` for mass-normalised rigid-body shapes N (K^-1 B without them),
    solved as the bordered system [[K, M N], [(M N)^T, -I]] -- sparse when K is."""
    b = np.asarray(model.input_matrix, dtype=float)
    k = rigid_shapes.shape[1]
    mn = model.mass @ rigid_shapes
    stiffness = model.stiffness
    rhs = np.vstack([b, np.zeros((k, b.shape[1]))])
    if hasattr(stiffness, "tocsc"):
        import scipy.sparse as sp
        import scipy.sparse.linalg as spla

        matrix = sp.bmat([[stiffness, sp.csr_matrix(mn)], [sp.csr_matrix(mn.T), -sp.identity(k)]], format="csc") if k else stiffness.tocsc()
        solution = spla.splu(matrix).solve(rhs if k else b)
    else:
        matrix = np.block([[stiffness, mn], [mn.T, -np.eye(k)]]) if k else stiffness
        solution = np.linalg.solve(matrix, rhs if k else b)
    x = solution[: model.n_dof]
    return x - rigid_shapes @ (rigid_shapes.T @ b) if k else x


def modal_truncation_second_order(model: SecondOrderModel, *, order: int | None = None, fmax: float | None = None,
                                  rigid_body_modes: int | None = None) -> ReductionResult:
    """Keep the lowest modes (or those up to fmax) in modal coordinates, second-order form kept,
    with the static deflection of the truncated flexible modes as a feed-through."""
    start = time.perf_counter()
    n = model.n_dof
    modal = _lowest_modes(model, order, fmax, rigid_body_modes)
    phi = np.column_stack([m.shape for m in modal.modes])
    freq = modal.frequencies_hz
    rigid = np.array([m.rigid_body for m in modal.modes])
    keep = _choose(freq, rigid, order, fmax)
    if keep.all() and len(keep) == n:
        raise AnalysisError("modal truncation would keep every mode; ask for fewer modes or a lower fmax")
    omega2 = (2 * np.pi * freq) ** 2
    damping = model.damping
    kept = phi[:, keep]
    names = tuple(f"mode{i + 1}" for i in np.nonzero(keep)[0])
    d_kept = damping @ kept
    reduced_so = SecondOrderModel(
        mass=np.eye(kept.shape[1]),
        damping=kept.T @ d_kept,
        stiffness=np.diag(np.where(rigid[keep], 0.0, omega2[keep])),
        input_matrix=kept.T @ model.input_matrix,
        output_position=model.output_position @ kept,
        output_velocity=model.output_velocity @ kept,
        output_acceleration=model.output_acceleration @ kept,
        dof_names=names,
        dof_kinds=("linear",) * kept.shape[1],
        input_names=model.input_names,
        output_names=model.output_names,
        input_units=model.input_units,
        output_units=model.output_units,
    )
    reduced = reduced_so.to_state_space()
    # static correction: what the truncated (flexible) modes deflect statically -- all flexibility minus the kept
    kept_flexible = keep & ~rigid
    flexibility = _flexibility(model, phi[:, rigid])
    kept_part = phi[:, kept_flexible] @ ((phi[:, kept_flexible].T @ model.input_matrix) / omega2[kept_flexible][:, None])
    correction = model.output_position @ (flexibility - kept_part)
    reduced = StateSpaceModel(reduced.a, reduced.b, reduced.c, reduced.d + correction, reduced.state_names,
                              reduced.input_names, reduced.output_names)
    errors, kept_marginal = measure(model, reduced, rigid_body_modes=int(rigid.sum()))
    kept_modes = tuple({"mode": int(i + 1), "frequency_hz": float(freq[i]), "rigid_body": bool(rigid[i])}
                       for i in np.nonzero(keep)[0])
    notes = [f"kept {int(keep.sum())} of {n} modes (rigid-body modes always kept); static gain of the "
             f"{n - int(keep.sum())} truncated mode(s) added as feed-through (the reduced model in M, D, K form is "
             "the modal one without it)"]
    coupling = d_kept - model.mass @ kept @ (kept.T @ d_kept)
    if np.max(np.abs(coupling), initial=0.0) > 1e-9 * max(np.max(np.abs(d_kept), initial=0.0), 1e-300):
        notes.append("damping is not proportional: the coupling of kept and truncated modes through D is dropped")
    from .base import LARGE_MODEL

    full = model.to_state_space() if 2 * n <= LARGE_MODEL else None
    return ReductionResult(
        method="modal", full=full, reduced=reduced, full_order=2 * n, order=reduced.order,
        hinf_error=errors["hinf_error"], hinf_error_relative=errors["hinf_error_relative"],
        hinf_error_frequency_hz=errors["hinf_error_frequency_hz"], dc_gain_error=errors["dc_gain_error"],
        kept_marginal_states=kept_marginal, kept_modes=kept_modes, notes=tuple(notes), warnings=errors["warnings"],
        wall_time_s=time.perf_counter() - start, norm_method=errors["norm_method"], original=model,
        reduced_second_order=reduced_so,
    )


def measure(full, reduced: StateSpaceModel, *, rigid_body_modes: int | None = None) -> tuple[dict, int]:
    """Errors of a reduced model against the full one as given (stable parts where both have s = 0 poles);
    also the number of marginal states of the full model."""
    full_parts = model_parts(full, rigid_body_modes)
    if full_parts is None:
        return error_norms(full, reduced), 0
    reduced_parts = model_parts(reduced)
    if reduced_parts is None or reduced_parts["marginal_states"] != full_parts["marginal_states"]:
        raise AnalysisError("the reduced model does not keep the full model's poles at s = 0")
    return error_norms(full, reduced, stable_parts=compare_parts(full_parts, reduced_parts)), full_parts["marginal_states"]


def modal_truncation_state_space(model: StateSpaceModel, *, order: int | None = None, fmax: float | None = None) -> ReductionResult:
    """First-order modal truncation; ``order`` counts states (a complex pair is two)."""
    import scipy.linalg

    from .gramians import balance

    start = time.perf_counter()
    full = model.explicit()
    scaling = balance(full.a, full.b, full.c)  # powers of two: the same model, better conditioned eigenvectors
    values, vectors = scipy.linalg.eig(full.a * scaling[None, :] / scaling[:, None])
    if np.linalg.cond(vectors) > 1e10:
        raise AnalysisError("the state matrix is close to defective; eigenmode truncation is ill-conditioned (use balanced)")
    inverse = np.linalg.inv(vectors)
    bt, ct = inverse @ (full.b / scaling[:, None]), (full.c * scaling[None, :]) @ vectors
    magnitude = np.abs(values)
    scale = max(float(magnitude.max()), 1e-300)
    marginal = values.real >= -1e-9 * scale
    order_index = np.lexsort((values.imag, magnitude))
    keep = np.zeros(len(values), dtype=bool)
    if fmax is not None:
        keep = magnitude / (2 * math.pi) <= fmax
    elif order is not None:
        count = 0
        for i in order_index:
            if count >= order:
                break
            keep[i] = True
            count += 1
        # a complex pair is kept or dropped whole
        for i in np.nonzero(keep & (values.imag != 0))[0]:
            partner = np.argmin(np.abs(values - values[i].conj()))
            keep[partner] = True
    else:
        raise AnalysisError("modal truncation: give exactly one of order or fmax")
    keep |= marginal
    if keep.all():
        raise AnalysisError("modal truncation would keep every state")
    cut = ~keep
    # residualise the fast modes: their static contribution becomes a feed-through
    d_r = full.d + np.real(ct[:, cut] @ np.diag(-1.0 / values[cut]) @ bt[cut])
    # real block form of the kept modes (conjugate pairs adjacent, positive imaginary part first)
    kept = list(np.nonzero(keep & (values.imag >= 0))[0])
    kept.sort(key=lambda i: abs(values[i]))
    order_kept, blocks = [], []
    for i in kept:  # each complex pole with its conjugate right after it
        order_kept.append(i)
        if values[i].imag > 0:
            order_kept.append(int(np.argmin(np.abs(values - values[i].conj()))))
            blocks.append(np.array([[0.5, -0.5j], [0.5, 0.5j]]))  # xi = (z1 -+ j z2) / 2: x = 2 Re(v xi)
        else:
            blocks.append(np.array([[1.0 + 0j]]))
    t = scipy.linalg.block_diag(*blocks)
    lam = np.diag(values[order_kept])
    a_r = np.real(np.linalg.solve(t, lam @ t))
    b_r = np.real(np.linalg.solve(t, bt[order_kept]))
    c_r = np.real(ct[:, order_kept] @ t)
    reduced = StateSpaceModel(a_r, b_r, c_r, d_r, tuple(f"mode{i + 1}" for i in range(a_r.shape[0])),
                              full.input_names, full.output_names)
    errors, kept_marginal = measure(model, reduced)
    kept_modes = tuple({"pole": [float(v.real), float(v.imag)], "frequency_hz": float(abs(v) / (2 * math.pi))}
                       for v in values[keep] if v.imag >= 0)
    return ReductionResult(
        method="modal", full=full, reduced=reduced, full_order=full.order, order=reduced.order,
        hinf_error=errors["hinf_error"], hinf_error_relative=errors["hinf_error_relative"],
        hinf_error_frequency_hz=errors["hinf_error_frequency_hz"], dc_gain_error=errors["dc_gain_error"],
        kept_marginal_states=kept_marginal, kept_modes=kept_modes,
        notes=(f"kept {int(keep.sum())} of {len(values)} states; the fast modes residualised into the feed-through",),
        warnings=errors["warnings"], wall_time_s=time.perf_counter() - start, norm_method=errors["norm_method"],
        original=model,
    )
