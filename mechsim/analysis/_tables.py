"""Compiled builders of the sampled-data engine's inputs (see :mod:`mechsim.analysis._discrete`).

Every mode's affine dynamics, holding forces, exact zero-order-hold maps and guard rows
(:func:`mode_tables`, one call), the sparse controller and element rows (:func:`kernel_rows`) and
piecewise-polynomial references on the tick grid (:func:`sample_pieces`). The readable definition
of the mode algebra is :meth:`mechsim.models.plant.Plant.affine` /
:meth:`~mechsim.models.plant.Plant.holding_rows`; the builders here compute the same (tested to
1e-12) because building them with numpy calls on 11 x 11 matrices cost ~0.5 ms per simulation,
more than half the 5M4S axis loop itself.

A mode index m is the mixed-radix number of the element codes: code_j = (m // radix_j) % 3 for
a piecewise-linear element (radix_j > 0), 0 for a smooth one (:meth:`Plant.radix`).
"""

from __future__ import annotations

import math

import numpy as np

from ..models.plant import BACKLASH, COULOMB, END_STOP
from ._discrete import HOLD_MARGIN
from ._jit import jit

SINGULAR_CONTACTS = 1  # status: two stuck contacts lock the same motion


@jit
def _solve_in_place(mat, rhs, count):
    """Solve ``mat[:count, :count] X = rhs[:count]`` by Gaussian elimination with partial
    pivoting; X overwrites rhs. False when the matrix is singular."""
    width = rhs.shape[1]
    scale = 0.0
    for i in range(count):
        for j in range(count):
            scale = max(scale, abs(mat[i, j]))
    for col in range(count):
        pivot = col
        for i in range(col + 1, count):
            if abs(mat[i, col]) > abs(mat[pivot, col]):
                pivot = i
        if abs(mat[pivot, col]) <= 1e-13 * scale:
            return False
        if pivot != col:
            for j in range(count):
                mat[col, j], mat[pivot, j] = mat[pivot, j], mat[col, j]
            for j in range(width):
                rhs[col, j], rhs[pivot, j] = rhs[pivot, j], rhs[col, j]
        for i in range(col + 1, count):
            factor = mat[i, col] / mat[col, col]
            for j in range(col, count):
                mat[i, j] -= factor * mat[col, j]
            for j in range(width):
                rhs[i, j] -= factor * rhs[col, j]
    for col in range(count - 1, -1, -1):
        for j in range(width):
            total = rhs[col, j]
            for p in range(col + 1, count):
                total -= mat[col, p] * rhs[p, j]
            rhs[col, j] = total / mat[col, col]
    return True


@jit
def mode_affines(a, b, el_kind, el_pos, el_vel, el_inj, el_par, radix, count):
    """``[A_m, B_m, e_m]`` of every mode (count, n, n + n_w + 1), the holding rows of its stuck
    Coulomb contacts (count, elements, n + n_w + 1: ``phi_req_j = -row @ [x, w, 1]``), a key per
    mode that is equal for modes with the same (A_m, B_m), and a status (0, or SINGULAR_CONTACTS).

    Per mode: the unprojected dynamics f = A_u x + B_u w + e_u (contacts closed, sliding friction
    added, stuck friction left out), then for the stuck contacts (injections G, rate rows R)
    lambda = (R G)^-1 R [A_u B_u e_u] (the holding rows) and the projection
    [A_m B_m e_m] = [A_u B_u e_u] - G lambda, which keeps R x' = 0. A mode in contact with an
    end stop that has no limit on that side cannot be entered; its e_m is NaN (and so are its
    affine maps), which touches no other mode: columns of the exponential do not mix."""
    n = a.shape[0]
    n_w = b.shape[1]
    n_q = n + n_w
    n_el = el_kind.shape[0]
    aff = np.empty((count, n, n_q + 1))
    hold = np.zeros((count, n_el, n_q + 1))
    key = np.zeros(count, dtype=np.int64)
    stuck = np.empty(max(n_el, 1), dtype=np.int64)
    rg = np.empty((max(n_el, 1), max(n_el, 1)))
    lam = np.empty((max(n_el, 1), n_q + 1))
    for m in range(count):
        for i in range(n):
            for q in range(n):
                aff[m, i, q] = a[i, q]
            for q in range(n_w):
                aff[m, i, n + q] = b[i, q]
            aff[m, i, n_q] = 0.0
        n_stuck = 0
        bits = 0
        for j in range(n_el):
            kind = el_kind[j]
            code = (m // radix[j]) % 3 if radix[j] > 0 else 0
            if kind == COULOMB:
                if code == 0:
                    stuck[n_stuck] = j
                    n_stuck += 1
                    bits |= 1 << j
                else:
                    force = -el_par[j, 0] if code == 1 else el_par[j, 0]
                    for i in range(n):
                        aff[m, i, n_q] += el_inj[j, i] * force
            elif (kind == BACKLASH or kind == END_STOP) and code != 0:
                bits |= 1 << j
                k = el_par[j, 0]
                c = el_par[j, 1]
                if kind == BACKLASH:
                    rest = el_par[j, 2] if code == 1 else -el_par[j, 2]
                else:
                    rest = el_par[j, 3] if code == 1 else el_par[j, 2]
                for i in range(n):
                    g = el_inj[j, i]
                    if g != 0.0:
                        for q in range(n):
                            aff[m, i, q] -= g * (k * el_pos[j, q] + c * el_vel[j, q])
                        aff[m, i, n_q] += g * (k * rest)
                if abs(rest) >= 1e300:  # in contact with a stop that is not there: never entered
                    for i in range(n):
                        aff[m, i, n_q] = np.nan
        key[m] = bits
        if n_stuck == 0:
            continue
        for p in range(n_stuck):
            for r in range(n_stuck):
                total = 0.0
                for i in range(n):
                    total += el_vel[stuck[p], i] * el_inj[stuck[r], i]
                rg[p, r] = total
            for q in range(n_q + 1):
                total = 0.0
                for i in range(n):
                    total += el_vel[stuck[p], i] * aff[m, i, q]
                lam[p, q] = total
        if not _solve_in_place(rg, lam, n_stuck):
            return aff, hold, key, SINGULAR_CONTACTS
        for p in range(n_stuck):
            j = stuck[p]
            for q in range(n_q + 1):
                hold[m, j, q] = lam[p, q]
            for i in range(n):
                g = el_inj[j, i]
                if g != 0.0:
                    for q in range(n_q + 1):
                        aff[m, i, q] -= g * lam[p, q]
    return aff, hold, key, 0


@jit
def zoh_maps(aff, key, n, h, levels, padded, rows):
    """Exact hold maps of every mode over ``h / 2^(levels - l)``, l = 0 .. levels:
    (phi, gamma, affine, step_t, step_c) as in :class:`mechsim.analysis._discrete.ZohTables`;
    ``step_t`` is (modes, padded, rows) and ``step_c`` (modes, rows) (:func:`mechsim.analysis._discrete.padded_width`,
    :func:`~mechsim.analysis._discrete.padded_rows`), zero beyond n + n_w rows and n columns.

    Modes with the same key (same A_m, B_m: only the affine term differs, e.g. a contact sliding
    either way) share one exponential of ``[[A, B, E], [0, 0, 0]] tau`` with one column of E each.
    Two chains of squarings, from direct exponentials at the finest level and half way: each
    squaring doubles the rounding already there (one chain of 20 left 2.4e-11 in Phi over the
    5M4S sample); with at most levels - levels // 2 squarings the error stays at ~1e-14."""
    count = aff.shape[0]
    n_q = aff.shape[2] - 1
    n_w = n_q - n
    group_of = np.empty(count, dtype=np.int64)
    column = np.empty(count, dtype=np.int64)
    group_key = np.empty(count, dtype=np.int64)
    leader = np.empty(count, dtype=np.int64)
    members = np.zeros(count, dtype=np.int64)
    n_groups = 0
    for m in range(count):
        g = -1
        for candidate in range(n_groups):
            if group_key[candidate] == key[m]:
                g = candidate
                break
        if g < 0:
            g = n_groups
            group_key[g] = key[m]
            leader[g] = m
            n_groups += 1
        group_of[m] = g
        column[m] = n_q + members[g]
        members[g] += 1
    width = 1
    for g in range(n_groups):
        width = max(width, members[g])
    size = (n_q + width + 3) // 4 * 4  # zero columns up to a multiple of 4: whole vectors in the products
    generator = np.zeros((n_groups, size, size))
    for g in range(n_groups):
        for i in range(n):
            for q in range(n_q):
                generator[g, i, q] = aff[leader[g], i, q]
    for m in range(count):
        for i in range(n):
            generator[group_of[m], i, column[m]] = aff[m, i, n_q]
    phi = np.empty((count, levels + 1, n, n))
    gamma = np.empty((count, levels + 1, n, n_w))
    affine = np.empty((count, levels + 1, n))
    scaling = np.empty((n_groups, n))  # balancing of each A, the same for every tau
    a = np.empty((n, n))
    for g in range(n_groups):
        for i in range(n):
            for q in range(n):
                a[i, q] = generator[g, i, q]
        scaling[g] = _balance(a, n)
    middle = levels // 2
    for chain in range(2):
        first = 0 if chain == 0 else middle
        last = middle - 1 if chain == 0 else levels
        if first > last:
            continue
        power = expm_top(generator, n, h / 2.0 ** (levels - first), scaling)
        square_up(power, first, last, group_of, column, n, n_w, phi, gamma, affine)
    step_t = np.zeros((count, padded, rows))
    step_c = np.zeros((count, rows))
    for m in range(count):
        for i in range(n):
            for q in range(n):
                step_t[m, q, i] = phi[m, levels, i, q]
            for q in range(n_w):
                step_t[m, n + q, i] = gamma[m, levels, i, q]
            step_c[m, i] = affine[m, levels, i]
    return phi, gamma, affine, step_t, step_c


@jit
def mode_tables(a, b, el_kind, el_pos, el_vel, el_inj, el_par, radix, count, h, levels, padded, rows):
    """Everything the exact path reads, in one call (one numba load and one dispatch instead of
    three): :func:`mode_affines`, :func:`zoh_maps`, :func:`guard_tables`. Returns (phi, gamma,
    affine, hold, step_t, step_c, the eight guard arrays, status); with status
    SINGULAR_CONTACTS the tables are of zeros, not to be used."""
    n = a.shape[0]
    aff, hold, key, status = mode_affines(a, b, el_kind, el_pos, el_vel, el_inj, el_par, radix, count)
    if status != 0:
        aff[:] = 0.0
    phi, gamma, affine, step_t, step_c = zoh_maps(aff, key, n, h, levels, padded, rows)
    rows, holds, sign, thr, c0, idx, val, nnz = guard_tables(el_kind, el_pos, el_vel, el_par, radix, count, hold,
                                                             b.shape[1])
    return phi, gamma, affine, hold, step_t, step_c, rows, holds, sign, thr, c0, idx, val, nnz, status


@jit
def _square_top(top, nxt, n, size):
    """``top <- top[:, :n] @ top + [0, top[:, n:]]``: the square of ``[[top], [0, I]]``, top rows only."""
    for i in range(n):
        for q in range(size):
            nxt[i, q] = top[i, q] if q >= n else 0.0
    _accumulate_top(top, top, nxt, n, size)
    for i in range(n):
        for q in range(size):
            top[i, q] = nxt[i, q]


@jit
def _product_top(left, right, out, n, size):
    """``out <- left[:, :n] @ right``: the top rows of a product whose right factor has zero rows below n."""
    for i in range(n):
        for q in range(size):
            out[i, q] = 0.0
    _accumulate_top(left, right, out, n, size)


@jit
def _accumulate_top(left, right, out, n, size):
    """``out += left[:, :n] @ right[:n]``, two rows of out at a time: each row of right is loaded
    once for both (0.88 -> 0.61 us for the 11 x 16 top rows of the 5M4S axis), the sum over p in
    the same order as one row at a time."""
    i = 0
    while i + 1 < n:
        for p in range(n):
            c0 = left[i, p]
            c1 = left[i + 1, p]
            for q in range(size):
                r = right[p, q]
                out[i, q] += c0 * r
                out[i + 1, q] += c1 * r
        i += 2
    if i < n:
        for p in range(n):
            c0 = left[i, p]
            for q in range(size):
                out[i, q] += c0 * right[p, q]


@jit
def square_up(power, first, last, group_of, column, n, n_w, phi, gamma, affine):
    """Fill the hold maps of levels first .. last from ``power[g] = expm(M_g tau_first)``.

    ``M_g = [[A, B, E], [0, 0, 0]]``, so its exponential is ``[[Phi, Gamma, G], [0, I, 0]]`` and a
    square only needs the top block rows: ``Phi^2``, ``Phi Gamma + Gamma``, ``Phi G + G``. Mode m
    reads group ``group_of[m]`` and its affine column ``column[m]``. ``power`` holds the top rows
    (groups, n, size) and is squared in place."""
    n_groups = power.shape[0]
    size = power.shape[2]
    nxt = np.empty((n, size))
    for level in range(first, last + 1):
        for m in range(group_of.shape[0]):
            g = group_of[m]
            c = column[m]
            for i in range(n):
                for q in range(n):
                    phi[m, level, i, q] = power[g, i, q]
                for q in range(n_w):
                    gamma[m, level, i, q] = power[g, i, n + q]
                affine[m, level, i] = power[g, i, c]
        if level == last:
            break
        for g in range(n_groups):
            _square_top(power[g], nxt, n, size)


@jit
def _balance(a, n):
    """Powers of two d with D^-1 A D balanced (Parlett-Reinsch); exact, it only moves exponents."""
    d = np.ones(n)
    for _sweep in range(100):
        done = True
        for i in range(n):
            c = 0.0
            r = 0.0
            for j in range(n):
                if j != i:
                    c += abs(a[j, i])
                    r += abs(a[i, j])
            if c == 0.0 or r == 0.0:
                continue
            f = 1.0
            total = c + r
            while c < r / 2.0:
                f *= 2.0
                c *= 4.0
            while c > r * 2.0:
                f /= 2.0
                c /= 4.0
            if (c + r) / f < 0.95 * total:
                done = False
                for j in range(n):
                    a[i, j] /= f
                    a[j, i] *= f
                d[i] *= f
        if done:
            break
    return d


@jit
def expm_top(generators, n, tau, scaling):
    """Top n rows of ``expm(X tau)`` for each ``X = [[A, B, E], [0, 0, 0]]`` in ``generators``
    (groups, size, size; rows below n zero): (groups, n, size). The rows below are ``[0, I]``.

    Balancing, scaling and squaring with a Taylor series: A is balanced by the powers of two
    ``scaling[g]`` (:func:`_balance`, an exact similarity), the balanced X tau divided by 2^s so
    that its 1-norm is at most 1/2, the series taken to a degree K (a multiple of 4) past which the
    term bound ``|X|^(K+1) / (K+1)!`` is below 1e-17 and evaluated by Paterson-Stockmeyer, then
    squared s times, all on the n non-zero rows. Balancing matters: the stiff springs
    of the 5M4S axis give |X tau|_1 = 8e5 over one 8 kHz sample, 10 once balanced (5 squarings
    instead of 21, each adding its rounding). Agrees with scipy.linalg.expm to ~1e-15 relative."""
    n_groups = generators.shape[0]
    size = generators.shape[2]
    out = np.empty((n_groups, n, size))
    x = np.empty((n, size))
    x2 = np.empty((n, size))
    x3 = np.empty((n, size))
    x4 = np.empty((n, size))
    nxt = np.empty((n, size))
    top = np.empty((n, size))
    for g in range(n_groups):
        d = scaling[g]
        # balanced X tau: D^-1 X D tau, the input columns unscaled
        for i in range(n):
            for q in range(size):
                x[i, q] = generators[g, i, q] * tau * (d[q] if q < n else 1.0) / d[i]
        norm = 0.0
        for q in range(size):
            column = 0.0
            for i in range(n):
                column += abs(x[i, q])
            if np.isfinite(column):  # a NaN affine column (a mode never entered) stays in its column
                norm = max(norm, column)
        squarings = 0
        while norm > 0.5:
            norm /= 2.0
            squarings += 1
        scale = 1.0
        for _ in range(squarings):
            scale *= 0.5
        terms = 1
        bound = norm
        while bound > 1e-17 and terms < 40:
            terms += 1
            bound *= norm / terms
        blocks = (terms + 3) // 4  # degree rounded up to 4 * blocks: more terms only add accuracy
        # top rows of exp(X / 2^s) ~ sum_k X^k / k!, k <= 4 * blocks, by Paterson-Stockmeyer:
        # X^2, X^3, X^4, then Horner in X^4 over blocks B_j = sum_i X^i / (4j + i)!, i < 4
        # (3 + blocks - 1 products instead of 4 * blocks - 1 for the plain series: 6 against 15
        # at degree 16). Every factor on the right has zero rows below n, so a product's top rows
        # are left[:, :n] @ right and the identity parts of the left factor never meet a
        # non-zero row; the identity only adds 1/k! on the diagonal of the top-left block.
        for i in range(n):
            for q in range(size):
                x[i, q] *= scale
        _product_top(x, x, x2, n, size)
        _product_top(x2, x, x3, n, size)
        _product_top(x3, x, x4, n, size)
        coefficient = 1.0 / math.gamma(4 * blocks + 1.0)
        for i in range(n):
            for q in range(size):
                top[i, q] = coefficient * x4[i, q]
        for j in range(blocks - 1, -1, -1):
            if j < blocks - 1:
                _product_top(top, x4, nxt, n, size)
                for i in range(n):
                    for q in range(size):
                        top[i, q] = nxt[i, q]
            c0 = 1.0 / math.gamma(4 * j + 1.0)
            c1 = 1.0 / math.gamma(4 * j + 2.0)
            c2 = 1.0 / math.gamma(4 * j + 3.0)
            c3 = 1.0 / math.gamma(4 * j + 4.0)
            for i in range(n):
                for q in range(size):
                    top[i, q] += c1 * x[i, q] + c2 * x2[i, q] + c3 * x3[i, q]
                top[i, i] += c0
        for _ in range(squarings):
            _square_top(top, nxt, n, size)
        for i in range(n):
            for q in range(size):
                out[g, i, q] = top[i, q] * d[i] / (d[q] if q < n else 1.0)
    return out


@jit
def guard_tables(el_kind, el_pos, el_vel, el_par, radix, count, hold, n_w):
    """Guard rows of every mode, laid out as :class:`mechsim.analysis._discrete.GuardRows`:
    (count, hold, sign, thr, c0, idx, val, nnz).

    Per mode the holding rows of its stuck contacts come first (element order), then the
    geometric ones (element order). The terms of a row are its non-zeros in increasing index,
    summed from the same start value as the kernel's element tests, so both round identically."""
    n = el_pos.shape[1]
    n_q = n + n_w
    n_el = el_kind.shape[0]
    n_rows = max(1, 2 * n_el)
    rows = np.zeros(count, dtype=np.int64)
    holds = np.zeros(count, dtype=np.int64)
    sign = np.zeros((count, n_rows), dtype=np.int64)
    thr = np.zeros((count, n_rows))
    c0 = np.zeros((count, n_rows))
    idx = np.zeros((count, n_rows, max(n_q, 1)), dtype=np.int64)
    val = np.zeros((count, n_rows, max(n_q, 1)))
    nnz = np.zeros((count, n_rows), dtype=np.int64)
    for m in range(count):
        g = 0
        for j in range(n_el):
            code = (m // radix[j]) % 3 if radix[j] > 0 else 0
            if el_kind[j] == COULOMB and code == 0:
                p = 0
                for i in range(n_q):
                    if hold[m, j, i] != 0.0:
                        idx[m, g, p] = i
                        val[m, g, p] = hold[m, j, i]
                        p += 1
                nnz[m, g] = p
                c0[m, g] = hold[m, j, n_q]
                sign[m, g] = 0
                thr[m, g] = el_par[j, 1] * HOLD_MARGIN
                g += 1
        holds[m] = g
        for j in range(n_el):
            kind = el_kind[j]
            code = (m // radix[j]) % 3 if radix[j] > 0 else 0
            if kind == COULOMB:
                if code == 0:
                    continue
                # sliding +: violated when the rate turns negative; sliding -: positive
                g = _geometric_row(el_vel, j, n, m, g, -1 if code == 1 else 1, 0.0, sign, thr, idx, val, nnz)
            elif kind == BACKLASH:
                half = el_par[j, 2]
                if code == 0:
                    g = _geometric_row(el_pos, j, n, m, g, 0, half, sign, thr, idx, val, nnz)
                elif code == 1:
                    g = _geometric_row(el_pos, j, n, m, g, -1, -half, sign, thr, idx, val, nnz)
                else:
                    g = _geometric_row(el_pos, j, n, m, g, 1, -half, sign, thr, idx, val, nnz)
            elif kind == END_STOP:
                lower = el_par[j, 2]
                upper = el_par[j, 3]
                if code == 0:
                    g = _geometric_row(el_pos, j, n, m, g, 1, upper, sign, thr, idx, val, nnz)
                    g = _geometric_row(el_pos, j, n, m, g, -1, -lower, sign, thr, idx, val, nnz)
                elif code == 1:
                    g = _geometric_row(el_pos, j, n, m, g, -1, -upper, sign, thr, idx, val, nnz)
                else:
                    g = _geometric_row(el_pos, j, n, m, g, 1, lower, sign, thr, idx, val, nnz)
        rows[m] = g
    return rows, holds, sign, thr, c0, idx, val, nnz


@jit
def _geometric_row(vectors, j, n, m, g, row_sign, row_thr, sign, thr, idx, val, nnz):
    """Row g of mode m: ``row_sign * (vectors[j] @ x) > row_thr`` is a violation. Returns g + 1."""
    p = 0
    for i in range(n):
        if vectors[j, i] != 0.0:
            idx[m, g, p] = i
            val[m, g, p] = vectors[j, i]
            p += 1
    nnz[m, g] = p
    sign[m, g] = row_sign
    thr[m, g] = row_thr
    return g + 1


@jit
def sample_pieces(pieces, h, count):
    """(value, rate, acceleration) at t_k = k h, k = 0 .. count-1, of a signal given as polynomial
    pieces ``(t0, p0, v0, a0, jerk)`` (:meth:`mechsim.models.trajectory.PiecewiseJerk.pieces`):
    (count, 3). The same operations in the same order as ``PiecewiseJerk.sample``, so the values
    are identical (tested); one pass over the grid, piece by piece, instead of ~40 numpy passes."""
    out = np.empty((count, 3))
    rows = pieces.shape[0]
    k = 0
    for piece in range(rows):
        # ticks of this piece: from here while t_k is before the next piece's start
        stop = k
        if piece + 1 < rows:
            start_next = pieces[piece + 1, 0]
            while stop < count and stop * h < start_next:
                stop += 1
        else:
            stop = count
        p0 = pieces[piece, 1]
        if piece == 0:  # the rest before the start
            for i in range(k, stop):
                out[i, 0] = p0
                out[i, 1] = 0.0
                out[i, 2] = 0.0
            k = stop
            continue
        t0 = pieces[piece, 0]
        v0 = pieces[piece, 2]
        a0 = pieces[piece, 3]
        jerk = pieces[piece, 4]
        half_a0 = a0 / 2
        if jerk == 0.0:
            for i in range(k, stop):
                tau = i * h - t0
                out[i, 0] = p0 + tau * (v0 + tau * half_a0)
                out[i, 1] = v0 + tau * a0
                out[i, 2] = a0
        else:
            for i in range(k, stop):
                tau = i * h - t0
                out[i, 0] = p0 + tau * (v0 + tau * (half_a0 + tau * jerk / 6))
                out[i, 1] = v0 + tau * (a0 + tau * jerk / 2)
                out[i, 2] = a0 + jerk * tau
        k = stop
    return out


@jit
def sparse_rows(rows):
    """(indices, values, counts) of the non-zeros of each row, in increasing index."""
    count, n = rows.shape
    width = 1
    for j in range(count):
        nnz = 0
        for i in range(n):
            if rows[j, i] != 0.0:
                nnz += 1
        width = max(width, nnz)
    idx = np.zeros((count, width), dtype=np.int64)
    val = np.zeros((count, width))
    counts = np.zeros(count, dtype=np.int64)
    for j in range(count):
        p = 0
        for i in range(n):
            if rows[j, i] != 0.0:
                idx[j, p] = i
                val[j, p] = rows[j, i]
                p += 1
        counts[j] = p
    return idx, val, counts


@jit
def kernel_rows(control_rows, el_pos, el_vel):
    """:func:`sparse_rows` of the control rows, then of the element rows pos_0, vel_0, pos_1, ..:
    (control idx, val, counts, element idx, val, counts)."""
    n_el, n = el_pos.shape
    rows = np.empty((2 * n_el, n))
    for j in range(n_el):
        for i in range(n):
            rows[2 * j, i] = el_pos[j, i]
            rows[2 * j + 1, i] = el_vel[j, i]
    c_idx, c_val, c_nnz = sparse_rows(control_rows)
    e_idx, e_val, e_nnz = sparse_rows(rows)
    return c_idx, c_val, c_nnz, e_idx, e_val, e_nnz


def warm_up() -> None:
    """Load every builder from numba's cache (or compile it), before any simulation clock starts."""
    n, n_w, n_el = 2, 1, 1
    a = np.zeros((n, n))
    b = np.zeros((n, n_w))
    kind = np.zeros(n_el, dtype=np.int64)
    vec = np.zeros((n_el, n))
    par = np.ones((n_el, 4))
    radix = np.ones(n_el, dtype=np.int64)
    mode_tables(a, b, kind, vec, vec, vec, par, radix, 3, 1.0, 2, 4, 4)
    sample_pieces(np.zeros((2, 5)), 1.0, 3)
    kernel_rows(np.zeros((4, 2)), vec, vec)
