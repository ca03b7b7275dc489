"""Tables of the sampled-data engine: exact zero-order-hold maps and guard rows of every mode.

Pure functions of a :class:`~mechsim.models.plant.Plant` and the sample period; no I/O. The
layouts are the ones :func:`mechsim.analysis._kernel.run_loop` reads.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ModelError
from ..models.plant import Plant

# A stuck contact breaks away when the holding force exceeds the static friction by this factor
# (used by the kernel too; defined here so that building tables does not import numba).
HOLD_MARGIN = 1.0 + 1e-9


def padded_width(n_q: int) -> int:
    """Length of the kernel's state-and-input vector [x, w, 0..] for n_q = n + n_w entries: 4, 8
    or 12, else a multiple of 16 (the product over one sample sums columns in those groups)."""
    return (n_q + 3) // 4 * 4 if n_q <= 12 else (n_q + 15) // 16 * 16


def padded_rows(n: int) -> int:
    """Rows of the kernel's one-sample product for n states: n rounded up to a multiple of 4, so
    that it runs over whole vectors of 4 (the extra rows are zero and their results unused)."""
    return (n + 3) // 4 * 4


@dataclass(frozen=True, eq=False)
class ZohTables:
    """Exact zero-order-hold maps of every mode m over ``h / 2^(levels - l)``, ``l = 0 .. levels``.

    ``x(t + tau) = phi[m, l] x + gamma[m, l] w + affine[m, l]``; ``hold[m]`` gives the holding
    force of each stuck Coulomb contact, ``phi_req = -hold[m, j] @ [x, w, 1]``. ``step_t[m]`` is
    ``[phi, gamma]`` over the whole sample, transposed (rows are the columns of the kernel's
    column-form product), ``step_c[m]`` its affine term.
    """

    phi: np.ndarray  # (modes, levels + 1, n, n)
    gamma: np.ndarray  # (modes, levels + 1, n, n_w)
    affine: np.ndarray  # (modes, levels + 1, n)
    hold: np.ndarray  # (modes, elements, n + n_w + 1)
    step_t: np.ndarray  # (modes, padded_width(n + n_w), padded_rows(n)); zero beyond n + n_w rows, n columns
    step_c: np.ndarray  # (modes, padded_rows(n)); zero beyond n


@dataclass(frozen=True, eq=False)
class ElementArrays:
    """The plant's elements as the kernel reads them, one row per element, and the mode numbering
    (:meth:`Plant.radix`, :meth:`Plant.mode_count`)."""

    kind: np.ndarray  # (elements,) int64
    pos: np.ndarray  # (elements, n)
    vel: np.ndarray  # (elements, n)
    inj: np.ndarray  # (elements, n)
    par: np.ndarray  # (elements, 4), infinite parameters (end stops without a limit) as +-1e300
    radix: np.ndarray  # (elements,) int64
    mode_count: int


def element_arrays(plant: Plant) -> ElementArrays:
    """The kernel's view of the plant's elements (arrays derived with the plant, limits clipped)."""
    return ElementArrays(plant.element_kind, plant.element_pos, plant.element_vel, plant.element_inj,
                         plant.element_params, plant.element_radix,
                         plant.mode_count())


def mode_tables(plant: Plant, h: float, levels: int, elements: ElementArrays | None = None) -> tuple[ZohTables, GuardRows]:
    """Every mode's exact hold maps and guard rows, in one compiled call
    (:func:`mechsim.analysis._tables.mode_tables`).

    The hold maps are ``[Phi, Gamma, gamma] = expm([[A, B, e], [0, 0, 0]] tau)`` over
    ``tau = h / 2^(levels - l)``. Modes with the same ``(A, B)`` (a Coulomb contact sliding
    either way: only the friction force, the affine term, differs) share one matrix exponential
    with one affine column each; the levels are squared up from two direct exponentials. The
    guard rows are :class:`GuardRows`. ``elements``: :func:`element_arrays`, if at hand.
    """
    from . import _tables

    e = element_arrays(plant) if elements is None else elements
    width = padded_width(plant.order + plant.b.shape[1])
    out = _tables.mode_tables(plant.a, plant.b, e.kind, e.pos, e.vel, e.inj, e.par, e.radix, e.mode_count, h, levels, width,
                              padded_rows(plant.order))
    if out[-1] == _tables.SINGULAR_CONTACTS:
        raise ModelError("two friction contacts lock the same motion; merge them into one")
    return ZohTables(*out[:6]), GuardRows(*out[6:14])


def zoh_tables_none(plant: Plant) -> ZohTables:
    """Placeholders of the right shapes for a plant integrated with RK4 every sample (the
    kernel reads no table then)."""
    n, n_w, n_el = plant.order, plant.b.shape[1], len(plant.elements)
    return ZohTables(np.zeros((1, 1, n, n)), np.zeros((1, 1, n, n_w)), np.zeros((1, 1, n)),
                     np.zeros((1, n_el, n + n_w + 1)), np.zeros((1, padded_width(n + n_w), padded_rows(n))),
                     np.zeros((1, padded_rows(n))))


def kernel_rows(control_rows: np.ndarray, elements: ElementArrays):
    """The non-zeros of the controller's rows and of the element rows pos_0, vel_0, pos_1, vel_1,
    .. (the kernel's element tests read them), for O(non-zeros) dot products, in one compiled call:
    (control, elements), each (indices, values, counts) (:func:`._tables.sparse_rows`)."""
    from . import _tables

    out = _tables.kernel_rows(np.ascontiguousarray(control_rows, dtype=float), elements.pos, elements.vel)
    return out[:3], out[3:]


@dataclass(frozen=True, eq=False)
class GuardRows:
    """The consistency tests of every mode as rows over ``xw = [x, w]``.

    Row g of mode m computes ``s = c0[m, g] + sum_p v[m, g, p] * xw[i[m, g, p]]`` and is violated
    when ``sign * s > thr`` (sign 0: ``|s| > thr``). The first ``hold[m]`` rows are the holding
    forces of stuck contacts (they depend on the inputs, so they are tested again when the
    inputs jump at a sample instant); ``count[m]`` rows in all.
    """

    count: np.ndarray  # (modes,) int64
    hold: np.ndarray  # (modes,) int64
    sign: np.ndarray  # (modes, rows) int64
    thr: np.ndarray  # (modes, rows)
    c0: np.ndarray  # (modes, rows)
    idx: np.ndarray  # (modes, rows, width) int64
    val: np.ndarray  # (modes, rows, width)
    nnz: np.ndarray  # (modes, rows) int64


def guard_rows_none() -> GuardRows:
    """No guard rows (the RK4 path tests the elements itself)."""
    z = np.zeros((1, 1), np.int64)
    return GuardRows(np.zeros(1, np.int64), np.zeros(1, np.int64), z, np.zeros((1, 1)), np.zeros((1, 1)),
                     np.zeros((1, 1, 1), np.int64), np.zeros((1, 1, 1)), z.copy())
