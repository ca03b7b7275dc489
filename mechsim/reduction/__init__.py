"""Model reduction: one interface, three methods (SICOMAT III.C), every result measured.

``reduce_system(system, model_spec, spec)`` dispatches a case's ``analyses.reduce`` entry:

* ``balanced`` / ``balanced-dc``: :class:`~.balanced.BalancedTruncation` (``reduce(order=, tol=)``,
  ``error_bounds()``), on modal coordinates when a lumped model has proportional damping;
* ``modal``: eigenmode truncation with static correction (:mod:`.modal`);
* ``lumping``: physical lumping into a smaller lumped case (:mod:`.lumping`).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import AnalysisError
from ..models.linear import SecondOrderModel


def reduce_system(system, model_spec, spec, *, responses: bool = True):
    """Run one reduction; attach frequency and step responses of both models for the report."""
    from .balanced import balanced_reduction
    from .lumping import lumping_reduction
    from .modal import modal_truncation_second_order, modal_truncation_state_space

    linear = getattr(system, "linear", None)
    if linear is None:  # a System without a stored linear model (a Stewart platform on drives): its linearisation, or why not
        linear = system.linearize()
    rigid = getattr(system, "rigid_body_modes", None)
    if spec.method in ("balanced", "balanced-dc"):
        result = balanced_reduction(linear, order=spec.order, tol=spec.tol, dc=spec.method == "balanced-dc", rigid_body_modes=rigid)
        label = f"{spec.method}, " + (f"order {spec.order}" if spec.order is not None else f"tol {spec.tol:g}")
    elif spec.method == "modal":
        if isinstance(linear, SecondOrderModel):
            result = modal_truncation_second_order(linear, order=spec.order, fmax=spec.fmax, rigid_body_modes=rigid)
        else:
            result = modal_truncation_state_space(linear, order=spec.order, fmax=spec.fmax)
        label = "modal, " + (f"{spec.order} modes" if spec.order is not None else f"up to {spec.fmax:g} Hz")
    elif spec.method == "lumping":
        if model_spec.type != "lumped":
            raise AnalysisError("lumping needs a lumped model")
        result = lumping_reduction(model_spec, fmax=spec.fmax, merge=spec.merge)
        label = "lumping, " + (f"fmax {spec.fmax:g} Hz" if spec.fmax is not None else "explicit groups")
    else:  # the schema admits nothing else
        raise AnalysisError(f"unknown reduction method {spec.method!r}")
    result = dataclasses.replace(result, label=label)
    if responses:
        result = dataclasses.replace(result, responses=comparison_responses(result.full, result.reduced, original=result.original))
    return result


def comparison_responses(full, reduced, *, points: int = 400, step_points: int = 1500, original=None):
    """Frequency responses and step responses of a full and a reduced model, for presentation.

    The full model's frequency response comes from ``original`` (the model as given) by direct
    solves when it is small enough, else from the first-order ``full`` through its eigenvectors.
    """
    import scipy.linalg

    from .base import Responder, evaluator, frequency_grid, sweep_poles

    g_red = Responder(reduced)
    full_poles = Responder(full).poles if full is not None else sweep_poles(original)
    grid = frequency_grid(full_poles, points_per_decade=40)
    if grid.size > points * 3:
        grid = np.unique(np.concatenate([np.geomspace(grid[0], grid[-1], points), grid[:: max(1, grid.size // points)]]))
    data = {"omega": grid, "full": evaluator(original if original is not None else full)(grid), "reduced": g_red(grid)}
    if full is not None and full.order <= 400:
        poles = np.concatenate([full_poles, g_red.poles])
        oscillating = np.abs(poles.imag[poles.imag > 0])
        slowest = float(oscillating.min()) if oscillating.size else float(np.min(np.abs(poles[np.abs(poles) > 0]), initial=1.0))
        horizon = 20 * 2 * np.pi / max(slowest, 1e-12)
        dt = horizon / step_points
        t = np.arange(step_points + 1) * dt
        data["time"] = t
        for key, model in (("step_full", full.explicit()), ("step_reduced", reduced.explicit())):
            n, m = model.order, model.b.shape[1]
            if n == 0:
                data[key] = np.broadcast_to(model.d, (len(t),) + model.d.shape).copy()
                continue
            aug = np.zeros((n + m, n + m))
            aug[:n, :n], aug[:n, n:] = model.a, model.b
            big = scipy.linalg.expm(aug * dt)
            phi, gam = big[:n, :n], big[:n, n:]
            x = np.zeros((n, m))  # one unit step per input, all at once
            out = np.empty((len(t), model.c.shape[0], m))
            for k in range(len(t)):
                out[k] = model.c @ x + model.d
                x = phi @ x + gam
            data[key] = out
    return data
