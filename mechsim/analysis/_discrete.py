"""Tables of the sampled-data engine: exact zero-order-hold maps and guard rows of every mode.

Pure functions of a :class:`~mechsim.models.plant.Plant` and the sample period; no I/O. The
layouts are the ones :func:`mechsim.analysis._kernel.run_loop` reads.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..models.plant import BACKLASH, COULOMB, END_STOP, Plant

# A stuck contact breaks away when the holding force exceeds the static friction by this factor
# (used by the kernel too; defined here so that building tables does not import numba).
HOLD_MARGIN = 1.0 + 1e-9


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
    step_t: np.ndarray  # (modes, n + n_w, n)
    step_c: np.ndarray  # (modes, n)


def zoh_tables(plant: Plant, h: float, levels: int) -> ZohTables:
    """Every mode's exact hold maps: ``[Phi, Gamma, gamma] = expm([[A, B, e], [0, 0, 0]] tau)``.

    Modes with the same ``(A, B)`` (a Coulomb contact sliding either way: only the friction
    force, the affine term, differs) share one matrix exponential with one affine column each.
    The levels are squared up in compiled code from two direct exponentials (the finest level
    and the middle one); the whole sample is a third (:func:`mechsim.analysis._kernel.expm_top`).
    """
    from . import _kernel

    n = plant.order
    n_w = plant.b.shape[1]
    modes = plant.all_modes()
    count = len(modes)
    hold = np.zeros((count, len(plant.elements), n + n_w + 1))
    affines = {vector: plant.affine(vector) for vector in modes}
    groups: dict[bytes, list[tuple[int, ...]]] = {}
    for vector, (a_m, b_m, _) in affines.items():
        groups.setdefault(a_m.tobytes() + b_m.tobytes(), []).append(vector)
        hold[plant.mode_index(vector)] = plant.holding_rows(vector, affines)
    width = max(len(members) for members in groups.values())
    size = n + n_w + width
    aug = np.zeros((len(groups), size, size))
    column = np.zeros(count, dtype=np.int64)
    group_of = np.zeros(count, dtype=np.int64)
    for g, members in enumerate(groups.values()):
        a_m, b_m, _ = affines[members[0]]
        aug[g, :n, :n] = a_m
        aug[g, :n, n: n + n_w] = b_m
        for c, vector in enumerate(members):
            m = plant.mode_index(vector)
            aug[g, :n, n + n_w + c] = affines[vector][2]
            column[m], group_of[m] = n + n_w + c, g
    phi = np.empty((count, levels + 1, n, n))
    gamma = np.empty((count, levels + 1, n, n_w))
    affine = np.empty((count, levels + 1, n))
    # Each squaring doubles the rounding already there (20 of them left 2.4e-11 in Phi over the 5M4S
    # whole sample), so three chains: the finest levels up from the finest, the middle ones up from
    # a direct exponential half way, and the whole sample, used every tick, on its own (~2e-14).
    middle = levels // 2
    for first, last in ((0, middle - 1), (middle, levels - 1), (levels, levels)):
        if first > last:
            continue
        power = _kernel.expm_top(aug * (h / 2.0 ** (levels - first)), n)
        _kernel.square_up(power, first, last, group_of, column, n, n_w, phi, gamma, affine)
    step_t = np.ascontiguousarray(np.concatenate([phi[:, -1], gamma[:, -1]], axis=2).transpose(0, 2, 1))
    step_c = np.ascontiguousarray(affine[:, -1])
    return ZohTables(phi, gamma, affine, hold, step_t, step_c)


def zoh_tables_none(plant: Plant) -> ZohTables:
    """Placeholders of the right shapes for a plant integrated with RK4 every sample (the
    kernel reads no table then)."""
    n, n_w, n_el = plant.order, plant.b.shape[1], len(plant.elements)
    return ZohTables(np.zeros((1, 1, n, n)), np.zeros((1, 1, n, n_w)), np.zeros((1, 1, n)),
                     np.zeros((1, n_el, n + n_w + 1)), np.zeros((1, n + n_w, n)), np.zeros((1, n)))


def _terms(row) -> list[tuple[int, float]]:
    """(index, value) of the non-zeros of a row, in increasing index (plain Python: the rows here
    are few and short, and numpy calls cost more than they save; measured 80 -> 10 us)."""
    return [(i, v) for i, v in enumerate(row) if v != 0.0]


def sparse_rows(rows: np.ndarray):
    """(indices, values, counts) of the non-zeros of each row, for O(non-zeros) dot products."""
    entries = [_terms(row) for row in rows.tolist()]
    width = max([1] + [len(row) for row in entries])
    idx = np.zeros((len(entries), width), dtype=np.int64)
    val = np.zeros((len(entries), width))
    for j, row in enumerate(entries):
        for p, (i, v) in enumerate(row):
            idx[j, p], val[j, p] = i, v
    return idx, val, np.array([len(row) for row in entries], dtype=np.int64)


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


def guard_rows(plant: Plant, params: np.ndarray, hold: np.ndarray) -> GuardRows:
    """Guard rows of every mode (``params``: the kernel's element parameters, infinities
    replaced by +-1e300; ``hold``: :attr:`ZohTables.hold`).

    The terms are the non-zeros of the element rows in increasing index, summed from the same
    start value as the kernel's own tests, so both round identically.
    """
    n_w = plant.b.shape[1]
    per_mode = []
    rows_of = [(_terms(list(e.pos) + [0.0] * n_w), _terms(list(e.vel) + [0.0] * n_w)) for e in plant.elements]
    for vector in plant.all_modes():
        m = plant.mode_index(vector)
        holding, geometric = [], []
        for j, element in enumerate(plant.elements):
            code = vector[j]
            pos, vel = rows_of[j]
            if element.kind == COULOMB:
                if code == 0:
                    row = hold[m, j].tolist()
                    holding.append((_terms(row[:-1]), row[-1], 0, params[j, 1] * HOLD_MARGIN))
                else:  # sliding +: violated when the rate turns negative; sliding -: positive
                    geometric.append((vel, 0.0, -1 if code == 1 else 1, 0.0))
            elif element.kind == BACKLASH:
                half = params[j, 2]
                geometric.append({0: (pos, 0.0, 0, half), 1: (pos, 0.0, -1, -half), 2: (pos, 0.0, 1, -half)}[code])
            elif element.kind == END_STOP:
                lower, upper = params[j, 2], params[j, 3]
                if code == 0:
                    geometric += [(pos, 0.0, 1, upper), (pos, 0.0, -1, -lower)]
                else:
                    geometric.append((pos, 0.0, -1, -upper) if code == 1 else (pos, 0.0, 1, lower))
        per_mode.append((m, len(holding), holding + geometric))
    count = len(per_mode)
    n_rows = max(1, max(len(rows) for _, _, rows in per_mode))
    width = max([1] + [len(row) for _, _, rows in per_mode for row, _, _, _ in rows])
    shape = (count, n_rows)
    n_count, n_hold, sign, thr, c0, nnz = [0] * count, [0] * count, np.zeros(shape, np.int64), np.zeros(shape), \
        np.zeros(shape), np.zeros(shape, np.int64)
    idx, val = np.zeros(shape + (width,), np.int64), np.zeros(shape + (width,))
    for m, holds, rows in per_mode:
        n_count[m], n_hold[m] = len(rows), holds
        for g, (row, start, row_sign, row_thr) in enumerate(rows):
            c0[m, g], sign[m, g], thr[m, g], nnz[m, g] = start, row_sign, row_thr, len(row)
            for p, (i, v) in enumerate(row):
                idx[m, g, p], val[m, g, p] = i, v
    return GuardRows(np.array(n_count, np.int64), np.array(n_hold, np.int64), sign, thr, c0, idx, val, nnz)


def guard_rows_none() -> GuardRows:
    """No guard rows (the RK4 path tests the elements itself)."""
    z = np.zeros((1, 1), np.int64)
    return GuardRows(np.zeros(1, np.int64), np.zeros(1, np.int64), z, np.zeros((1, 1)), np.zeros((1, 1)),
                     np.zeros((1, 1, 1), np.int64), np.zeros((1, 1, 1)), z.copy())
