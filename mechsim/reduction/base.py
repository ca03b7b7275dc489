"""What every reduction returns, and how its error is measured.

The error of a reduced model is measured, never assumed: ``||G - G_r||_inf`` by a frequency
sweep that contains every pole frequency of both models and is refined with a bounded scalar
search around each local maximum of the largest singular value (so a lightly damped resonance
between two grid points is not missed), absolute and relative to ``||G||_inf``, and the static
gain error ``||G(0) - G_r(0)||_2``. Marginal and unstable parts (rigid-body modes) are kept
exactly by every method, so errors are computed on the stable parts, where they are finite.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import AnalysisError
from ..models.linear import StateSpaceModel


class Responder:
    """Fast frequency response of one model: ``G(jw)`` through its eigendecomposition
    (O(n p m) per frequency) when that is well conditioned, else dense solves."""

    def __init__(self, model: StateSpaceModel):
        import scipy.linalg

        model = model.explicit()
        self.model = model
        self.d = np.asarray(model.d, dtype=float)
        self.poles = np.array([], dtype=complex)
        self.modal = False
        if model.order == 0:
            return
        values, vectors = scipy.linalg.eig(model.a)
        self.poles = values
        try:
            cond = np.linalg.cond(vectors)
        except np.linalg.LinAlgError:
            cond = np.inf
        if np.isfinite(cond) and cond < 1e10:
            self.modal = True
            self.values = values
            self.cv = model.c @ vectors
            self.vb = np.linalg.solve(vectors, model.b)
        else:
            self.a = model.a
            self.b = model.b
            self.c = model.c

    def __call__(self, omega: np.ndarray) -> np.ndarray:
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        p, m = self.d.shape
        out = np.empty((len(omega), p, m), dtype=complex)
        if self.model.order == 0:
            out[:] = self.d
            return out
        if self.modal:
            for k, w in enumerate(omega):
                out[k] = (self.cv / (1j * w - self.values)) @ self.vb + self.d
            return out
        eye = np.eye(self.a.shape[0])
        for k, w in enumerate(omega):
            out[k] = self.c @ np.linalg.solve(1j * w * eye - self.a, self.b) + self.d
        return out

    def static_gain(self) -> np.ndarray:
        model = self.model
        if model.order == 0:
            return self.d.copy()
        try:
            return self.d - model.c @ np.linalg.solve(model.a, model.b)
        except np.linalg.LinAlgError:
            raise AnalysisError("the static gain is infinite (a pole at s = 0)") from None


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


def hinf_norm(response, poles, *, extra_poles=()) -> NormEstimate:
    """``max_w sigma_max(G(jw))`` by a pole-aware sweep plus bounded refinement of each local peak.

    ``response(omega) -> (k, p, m)`` complex array; ``poles`` locate the resonances. DC (w = 0) and
    a very high frequency are included.
    """
    from scipy.optimize import minimize_scalar

    grid = frequency_grid(poles, *extra_poles)
    values = _sigma_max(response(grid))
    evaluations = len(grid)
    best_index = int(np.argmax(values))
    best, best_w = float(values[best_index]), float(grid[best_index])
    # refine every local maximum that could beat the current best
    peaks = [i for i in range(len(grid)) if (i == 0 or values[i] >= values[i - 1]) and (i == len(grid) - 1 or values[i] >= values[i + 1])]
    peaks.sort(key=lambda i: -values[i])
    for i in peaks[:12]:
        lo = math.log(grid[max(i - 1, 0)])
        hi = math.log(grid[min(i + 1, len(grid) - 1)])
        if hi <= lo:
            continue
        found = minimize_scalar(lambda u: -_sigma_max(response(np.array([math.exp(u)])))[0], bounds=(lo, hi),
                                method="bounded", options={"xatol": 1e-9})
        evaluations += found.nfev
        if -found.fun > best:
            best, best_w = float(-found.fun), float(math.exp(found.x))
    at_dc = float(_sigma_max(response(np.array([0.0])))[0])
    if at_dc > best:
        best, best_w = at_dc, 0.0
    return NormEstimate(best, best_w, evaluations + 1)


class _Structured:
    """Responder interface over a model that computes its own response (e.g. BlockDiagonal)."""

    def __init__(self, model):
        self.model = model
        self.poles = model.poles()

    def __call__(self, omega):
        return self.model.response(omega)

    def static_gain(self):
        return self.model.static_gain()


def responder(model):
    return _Structured(model) if hasattr(model, "response") else Responder(model)


def error_norms(full_stable, reduced_stable: StateSpaceModel) -> dict:
    """H-infinity error (absolute, relative to the full stable part) and static gain error."""
    g = responder(full_stable)
    g_r = responder(reduced_stable)

    def error(omega):
        return g(omega) - g_r(omega)

    error_norm = hinf_norm(error, g.poles, extra_poles=(g_r.poles,))
    full_norm = hinf_norm(g, g.poles)
    try:
        dc_error = float(np.linalg.norm(g.static_gain() - g_r.static_gain(), 2))
        dc_full = float(np.linalg.norm(g.static_gain(), 2))
    except AnalysisError:
        dc_error = dc_full = math.nan
    return {
        "hinf_error": error_norm.value,
        "hinf_error_frequency_hz": error_norm.frequency / (2 * math.pi),
        "hinf_full": full_norm.value,
        "hinf_error_relative": error_norm.value / full_norm.value if full_norm.value > 0 else math.nan,
        "dc_gain_error": dc_error,
        "dc_gain_error_relative": dc_error / dc_full if dc_full > 0 else math.nan,
        "norm_method": f"pole-aware log sweep with bounded refinement of each peak ({error_norm.evaluations} evaluations)",
    }


@dataclass(frozen=True, eq=False)
class ReductionResult:
    """A reduced model and the evidence of its quality (the report presents this object).

    Errors are measured on the stable parts (see the module docstring); ``error_bound`` is the
    a-priori ``2 * sum(tail Hankel singular values)`` of the balanced methods, ``None`` otherwise.
    """

    method: str
    full: StateSpaceModel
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
    kept_modes: tuple[dict, ...] = ()
    notes: tuple[str, ...] = field(default=())
    wall_time_s: float = 0.0
    norm_method: str = ""
    lumped_case: object = None  # lumping: the reduced LumpedModelSpec
    mode_comparison: tuple[dict, ...] = ()  # lumping: modes of full and lumped model
    label: str = ""
    responses: dict | None = None  # frequency and step responses of both models, for the report

    def to_dict(self) -> dict:
        return {
            "method": self.method,
            "label": self.label or self.method,
            "full_order": self.full_order,
            "order": self.order,
            "hankel_singular_values": None if self.hankel_singular_values is None else [float(v) for v in self.hankel_singular_values],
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
        }

    def to_pandas(self):
        import pandas as pd

        rows = [{"quantity": k, "value": v} for k, v in self.to_dict().items() if isinstance(v, (int, float)) or v is None]
        return pd.DataFrame(rows).set_index("quantity")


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
