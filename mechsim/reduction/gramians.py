r"""Gramian factors computed directly: diagonal balancing, then Hammarling's method on a Schur form.

For a stable ``x' = A x + B u, y = C x`` the controllability and observability Gramians solve

    A P + P A^T + B B^T = 0,        A^T Q + Q A + C^T C = 0.

Forming P in full and factoring it afterwards loses every eigenvalue below ``eps * ||P||`` and,
with them, the small Hankel singular values; on a badly scaled finite-element model (LF10,
``||A|| ~ 1e13``) it loses them from sigma_3 on. Here:

1. :func:`balance` scales the states by powers of two (exact in floating point, so the model is
   *the same* model) to even out the row and column norms of ``[[A, B], [C, 0]]``, as SLICOT's
   TB01ID does before AB09AD;
2. :func:`cholesky_factor` computes the upper triangular ``U`` with ``P = U U^T`` directly from
   the real Schur form ``T`` of A and the transformed B, one diagonal block (1x1 or 2x2) at a
   time from the bottom (Hammarling 1982, IMA J. Numer. Anal. 2, 303-323; SLICOT SB03OT), so
   ``P`` is never formed;
3. every factor is checked by the residual of its Lyapunov equation; a residual above
   :data:`RESIDUAL_LIMIT` is an error, never a silent result.

The recursion, for ``T = [[T11, T12], [0, T22]]`` (T22 the last 1x1 or 2x2 block),
``U = [[U11, U12], [0, U22]]`` and ``B = [B1; B2]``:

    T22 P22 + P22 T22^T = -B2 B2^T,  P22 = U22 U22^T                 (1x1: u22 = |b2| / sqrt(-2 t22))
    Y = U22^-1 B2,  S = U22^-1 T22 U22
    T11 U12 + U12 S^T = -B1 Y^T - T12 U22                             (block back substitution)
    then the same problem for (T11, B1 - U12 Y), of one or two rows fewer.
"""

from __future__ import annotations

import numpy as np

from ..solvers._jit import jit
from ..errors import AnalysisError

RESIDUAL_LIMIT = 1e-8  # relative residual of a Lyapunov equation above which a factor is refused
BLOCK_CONDITION = 1e-3  # real 2x2 step accepted while cond(U22) <= 1e3; else the complex Schur form is used


def balance(a: np.ndarray, b: np.ndarray, c: np.ndarray, *, sweeps: int = 40) -> np.ndarray:
    """Scaling ``d`` (powers of two) with ``A_b = D^-1 A D, B_b = D^-1 B, C_b = C D``, D = diag(d).

    Osborne/Parlett-Reinsch iteration on the 1-norms of the rows and columns of A (diagonal
    excluded), with B's row and C's column counted as SLICOT TB01ID counts them. Powers of two
    make the scaled model exactly the same transfer function.
    """
    return _balance(np.ascontiguousarray(a, dtype=float), np.ascontiguousarray(b, dtype=float),
                    np.ascontiguousarray(c, dtype=float), sweeps)


@jit
def _balance(a, b, c, sweeps):
    n = a.shape[0]
    d = np.ones(n)
    col = np.zeros(n)
    row = np.zeros(n)
    for i in range(n):
        for j in range(n):
            if i != j:
                row[i] += abs(a[i, j])
                col[j] += abs(a[i, j])
        for j in range(b.shape[1]):
            row[i] += abs(b[i, j])
    for j in range(n):
        for i in range(c.shape[0]):
            col[j] += abs(c[i, j])
    # current scaled values are a[i, j] * d[j] / d[i]: keep the sums of the scaled matrix
    for _ in range(sweeps):
        changed = False
        for i in range(n):
            ci, ri = col[i], row[i]
            if ci == 0.0 or ri == 0.0:
                continue
            f = 1.0
            g = ri / 2.0
            s = ci + ri
            while ci < g and f < 1e150 and d[i] * f < 1e150:
                f *= 2.0
                ci *= 2.0
                ri /= 2.0
                g = ri / 2.0
            g = ri * 2.0
            while ci >= g and f > 1e-150 and d[i] * f > 1e-150:
                f /= 2.0
                ci /= 2.0
                ri *= 2.0
                g = ri * 2.0
            if ci + ri >= 0.95 * s or f == 1.0:
                continue
            changed = True
            d[i] *= f
            # column i of the scaled A (and C) times f, row i (and B) divided by f: update sums
            for k in range(n):
                if k != i:
                    value = abs(a[k, i]) * d[i] / d[k]
                    row[k] += value - value / f  # a[k, i] was value / f before
                    value = abs(a[i, k]) * d[k] / d[i]
                    col[k] += value - value * f
            col[i] = ci
            row[i] = ri
        if not changed:
            break
    return d


def cholesky_factor(t: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Upper triangular U with ``U U^T = P``, ``T P + P T^T + B B^T = 0``; T in real Schur form.

    Raises AnalysisError if T has an eigenvalue with ``Re >= 0`` or the residual check fails.
    """
    t = np.ascontiguousarray(t, dtype=float)
    b = np.ascontiguousarray(b, dtype=float)
    if t.shape[0] == 0:
        return np.zeros((0, 0))
    block_diagonal = not np.any(np.triu(t, 2)) and not np.any(np.diag(t, 1)[np.diag(t, -1) == 0])
    u, info = _hammarling(t, b, block_diagonal)
    if info < 0:
        # a 2x2 block whose real step would be ill-conditioned: every block 1x1 in the complex Schur form
        u, info = _complex_factor(t, b)
    if info > 0:
        raise AnalysisError("Lyapunov equation: the model has a pole with Re(s) >= 0 in its stable part")
    check_residual(t, u, b)
    return u


def _complex_factor(t: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, int]:
    """Real upper triangular U with ``U U^T = P`` through the complex Schur form (all blocks 1x1).

    Each 2x2 block of T is triangularised by a unitary 2x2 rotation G (``T = G Tc G^H`` with Tc
    upper triangular), Hammarling's 1x1 recursion runs on (Tc, G^H B) in complex arithmetic, and
    the real P = (G Uc)(G Uc)^H = Re(G Uc) Re(G Uc)^T + Im(G Uc) Im(G Uc)^T is refactored by a
    QR decomposition of ``[Re(G Uc)^T; Im(G Uc)^T]`` (backward stable).
    """
    import scipy.linalg

    n = t.shape[0]
    tc = t.astype(complex)
    rotations = []
    for m in range(n - 1, 0, -1):
        if t[m, m - 1] == 0.0:
            continue
        block = tc[m - 1: m + 1, m - 1: m + 1]
        mu = np.linalg.eigvals(block) - block[1, 1]
        r = np.hypot(abs(mu[0]), abs(block[1, 0]))
        c, s = mu[0] / r, block[1, 0] / r
        g = np.array([[np.conj(c), s], [-s, c]])  # G^H of the docstring: tc <- g tc g^H
        tc[m - 1: m + 1, m - 1:] = g @ tc[m - 1: m + 1, m - 1:]
        tc[: m + 1, m - 1: m + 1] = tc[: m + 1, m - 1: m + 1] @ g.conj().T
        tc[m, m - 1] = 0.0
        rotations.append((m, g))
    bc = b.astype(complex)
    for m, g in rotations:
        bc[m - 1: m + 1] = g @ bc[m - 1: m + 1]
    tc = np.triu(tc)
    ur, ui, info = _hammarling_complex(np.ascontiguousarray(tc.real), np.ascontiguousarray(tc.imag),
                                       np.ascontiguousarray(bc.real), np.ascontiguousarray(bc.imag))
    if info:
        return np.zeros((n, n)), info
    f = ur + 1j * ui
    for m, g in reversed(rotations):
        f[m - 1: m + 1] = g.conj().T @ f[m - 1: m + 1]
    # QR of W^T J with W = [Re F, Im F] (J the flip): J P J = R^T R, so U = J R^T J is upper triangular
    r = scipy.linalg.qr(np.vstack([f.real.T, f.imag.T])[:, ::-1], mode="r", check_finite=False)[0][:n]
    return np.ascontiguousarray(r.T[::-1, ::-1]), 0


@jit
def _hammarling_complex(tr, ti, br, bi):
    """Hammarling's recursion on an upper triangular complex T (real and imaginary parts apart)."""
    n, m = br.shape
    ur = np.zeros((n, n))
    ui = np.zeros((n, n))
    wr = br.copy()
    wi = bi.copy()
    xr = np.empty(n)
    xi = np.empty(n)
    yr = np.empty(m)
    yi = np.empty(m)
    for k in range(n - 1, -1, -1):
        tre, tim = tr[k, k], ti[k, k]
        if tre >= 0.0:
            return ur, ui, 1
        nb2 = 0.0
        for j in range(m):
            nb2 += wr[k, j] * wr[k, j] + wi[k, j] * wi[k, j]
        if nb2 == 0.0:
            continue
        v = np.sqrt(nb2 / (-2.0 * tre))
        if v == 0.0:  # underflow: nothing left to factor in this row
            continue
        ur[k, k] = v
        for j in range(m):  # y = conj(w_k) / u22
            yr[j] = wr[k, j] / v
            yi[j] = -wi[k, j] / v
        for i in range(k):  # rhs = -(B1 y + t12 u22)
            ar = -tr[i, k] * v
            ai = -ti[i, k] * v
            for j in range(m):
                ar -= wr[i, j] * yr[j] - wi[i, j] * yi[j]
                ai -= wr[i, j] * yi[j] + wi[i, j] * yr[j]
            xr[i] = ar
            xi[i] = ai
        for i in range(k - 1, -1, -1):  # (T11 + conj(t22) I) x = rhs
            ar = xr[i]
            ai = xi[i]
            for q in range(i + 1, k):
                ar -= tr[i, q] * xr[q] - ti[i, q] * xi[q]
                ai -= tr[i, q] * xi[q] + ti[i, q] * xr[q]
            dr = tr[i, i] + tre
            di = ti[i, i] - tim
            den = dr * dr + di * di
            xr[i] = (ar * dr + ai * di) / den
            xi[i] = (ai * dr - ar * di) / den
        for i in range(k):  # U12 = x; B1 <- B1 - x y^H
            ur[i, k] = xr[i]
            ui[i, k] = xi[i]
            for j in range(m):
                wr[i, j] -= xr[i] * yr[j] + xi[i] * yi[j]
                wi[i, j] -= xi[i] * yr[j] - xr[i] * yi[j]
    return ur, ui, 0


def check_residual(t: np.ndarray, u: np.ndarray, b: np.ndarray) -> float:
    """Relative residual ``||T P + P T^T + B B^T||_F / (2 ||T||_F ||P||_F + ||B B^T||_F)``; raises above the limit."""
    p = u @ u.T
    tp = t @ p
    bb = b @ b.T
    residual = np.linalg.norm(tp + tp.T + bb)
    scale = 2 * np.linalg.norm(t) * np.linalg.norm(p) + np.linalg.norm(bb)
    relative = float(residual / scale) if scale > 0 else 0.0
    if not relative <= RESIDUAL_LIMIT:
        raise AnalysisError(f"Lyapunov equation solved with relative residual {relative:.2e} (limit {RESIDUAL_LIMIT:g})")
    return relative


@jit
def _small_solve(m, r, size):
    """Solve m[:size, :size] x = r[:size] in place (partial pivoting); returns False if singular."""
    for k in range(size):
        p = k
        for i in range(k + 1, size):
            if abs(m[i, k]) > abs(m[p, k]):
                p = i
        if m[p, k] == 0.0:
            return False
        if p != k:
            for j in range(size):
                m[k, j], m[p, j] = m[p, j], m[k, j]
            r[k], r[p] = r[p], r[k]
        for i in range(k + 1, size):
            f = m[i, k] / m[k, k]
            for j in range(k, size):
                m[i, j] -= f * m[k, j]
            r[i] -= f * r[k]
    for k in range(size - 1, -1, -1):
        s = r[k]
        for j in range(k + 1, size):
            s -= m[k, j] * r[j]
        r[k] = s / m[k, k]
    return True


@jit
def _hammarling(t, b, block_diagonal):
    """The real recursion; ``block_diagonal``: T has no coupling between its blocks (modal form), so
    the back substitution needs no sums over the rows below (O(n^2) instead of O(n^3))."""
    n, m = b.shape
    u = np.zeros((n, n))
    w = b.copy()
    xt = np.zeros((2, n))  # U12 transposed (q rows): contiguous rows for the dot products
    y = np.zeros((2, m))
    s_mat = np.zeros((2, 2))
    u22 = np.zeros((2, 2))
    small = np.zeros((4, 4))
    rhs = np.zeros(4)
    e = n
    while e > 0:
        s = e - 1
        if s > 0 and t[s, s - 1] != 0.0:
            s -= 1
        q = e - s
        # ---- the last block: U22 and Y = U22^-1 B2, S = U22^-1 T22 U22
        if q == 1:
            tau = t[s, s]
            if tau >= 0.0:
                return u, 1
            nb2 = 0.0
            for j in range(m):
                nb2 += w[s, j] * w[s, j]
            if nb2 == 0.0:
                e = s
                continue
            v = np.sqrt(nb2 / (-2.0 * tau))
            if v == 0.0:  # underflow: nothing left to factor in this row
                e = s
                continue
            u[s, s] = v
            for j in range(m):
                y[0, j] = w[s, j] / v
            s_mat[0, 0] = tau
        else:
            t11, t12, t21, t22 = t[s, s], t[s, s + 1], t[s + 1, s], t[s + 1, s + 1]
            if t11 + t22 >= 0.0:
                return u, 1
            r11 = 0.0
            r12 = 0.0
            r22 = 0.0
            for j in range(m):
                r11 += w[s, j] * w[s, j]
                r12 += w[s, j] * w[s + 1, j]
                r22 += w[s + 1, j] * w[s + 1, j]
            if r11 == 0.0 and r22 == 0.0:
                e = s
                continue
            # T22 P + P T22^T = -R for symmetric P = [[p11, p12], [p12, p22]]
            small[0, 0], small[0, 1], small[0, 2] = 2.0 * t11, 2.0 * t12, 0.0
            small[1, 0], small[1, 1], small[1, 2] = t21, t11 + t22, t12
            small[2, 0], small[2, 1], small[2, 2] = 0.0, 2.0 * t21, 2.0 * t22
            rhs[0], rhs[1], rhs[2] = -r11, -r12, -r22
            if not _small_solve(small, rhs, 3):
                return u, 1
            p11, p12, p22 = rhs[0], rhs[1], rhs[2]
            if p22 <= 0.0:
                return u, -1
            # upper Cholesky: U22 U22^T = P22; an ill-conditioned U22 (a nearly real pair, or a pair
            # nearly uncontrollable in one direction) would amplify round-off through U22^-1: refuse
            b22 = np.sqrt(p22)
            b12 = p12 / b22
            det = p11 * p22 - p12 * p12
            if det <= 0.0:
                return u, -1
            b11 = np.sqrt(det) / b22
            if min(b11, b22) < BLOCK_CONDITION * max(b11, b22, abs(b12)):
                return u, -1
            u22[0, 0], u22[0, 1], u22[1, 0], u22[1, 1] = b11, b12, 0.0, b22
            u[s, s], u[s, s + 1], u[s + 1, s + 1] = b11, b12, b22
            # Y = U22^-1 B2
            for j in range(m):
                y1 = w[s + 1, j] / b22
                y[1, j] = y1
                y[0, j] = (w[s, j] - b12 * y1) / b11
            # S = U22^-1 T22 U22
            m00 = t11 * b11
            m01 = t11 * b12 + t12 * b22
            m10 = t21 * b11
            m11 = t21 * b12 + t22 * b22
            s_mat[1, 0] = m10 / b22
            s_mat[1, 1] = m11 / b22
            s_mat[0, 0] = (m00 - b12 * s_mat[1, 0]) / b11
            s_mat[0, 1] = (m01 - b12 * s_mat[1, 1]) / b11
        # ---- U12 from T11 X + X S^T = F, F = -B1 Y^T - T12 U22, rows 0..s-1, by block back substitution
        i = s
        while i > 0:
            j0 = i - 1
            if j0 > 0 and t[j0, j0 - 1] != 0.0:
                j0 -= 1
            p = i - j0
            for a in range(p):
                row = j0 + a
                for c in range(q):
                    f = 0.0
                    for j in range(m):
                        f -= w[row, j] * y[c, j]
                    for k in range(q):  # -T12 U22 (U22 upper triangular)
                        if k <= c:
                            f -= t[row, s + k] * (u22[k, c] if q == 2 else u[s, s])
                    if not block_diagonal:
                        for k in range(i, s):
                            f -= t[row, k] * xt[c, k]
                    rhs[a * q + c] = f
            size = p * q
            for r in range(size):
                for cc in range(size):
                    small[r, cc] = 0.0
            for a in range(p):
                for c in range(q):
                    r = a * q + c
                    for bb in range(p):
                        small[r, bb * q + c] += t[j0 + a, j0 + bb]
                    for dd in range(q):
                        small[r, a * q + dd] += s_mat[c, dd]
            if not _small_solve(small, rhs, size):
                return u, 1
            for a in range(p):
                for c in range(q):
                    xt[c, j0 + a] = rhs[a * q + c]
            i = j0
        # ---- store U12, update B1 <- B1 - U12 Y
        for c in range(q):
            for row in range(s):
                u[row, s + c] = xt[c, row]
        for row in range(s):
            for j in range(m):
                acc = 0.0
                for c in range(q):
                    acc += xt[c, row] * y[c, j]
                w[row, j] -= acc
        e = s
    return u, 0
