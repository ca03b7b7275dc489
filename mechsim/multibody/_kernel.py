r"""Compiled core of the multibody engine: constraint primitives, forces, residual, HHT loop.

Everything here works on flat arrays (:class:`Tables`) assembled by :mod:`mechsim.multibody.system`;
nothing here knows names. Conventions (documented for the public API in the package docstring):

* Coordinates per body ``b``: ``q[7b:7b+3] = r`` (centre of mass, global), ``q[7b+3:7b+7] = p``
  (Euler parameters). The orientation used everywhere is ``A(p / |p|)``, so every Jacobian below
  is the exact derivative also off the unit sphere; ``p.p = 1`` is one more constraint per body.
* A virtual rotation ``delta pi`` (global) of a body relates to ``delta p`` by
  ``delta pi = Ep delta p`` with ``Ep = 2 E(p/|p|) / |p|``; the angular velocity is
  ``omega = Ep pdot`` and, on the constraint manifold, the angular acceleration ``Ep pddot``.
  Primitives give their Jacobians with respect to ``(r_i, pi_i, r_j, pi_j)`` (12 numbers a row);
  the assembly multiplies the rotation blocks by ``Ep``.
* Equations of motion (Haug 1989, eq. 11.1.x, with Euler parameters):
  ``M(q) qdd + Phi_q^T lambda = Q(q, v, t)``, the rotational block of ``M`` being
  ``Ep^T J_global Ep`` (``= 4 G^T J' G``) and the gyroscopic torque ``-omega x (J omega)`` in Q.
  The generalised constraint force is ``-Phi_q^T lambda``.

Primitive constraints (Haug's catalogue; ``P = r + A s`` a body point, ``d = P_j - P_i``):

========  ====  =======================================================================
kind      rows  equation
========  ====  =======================================================================
SPHERE    3     ``P_j - P_i = 0``
DOT1      1     ``a_i . a_j - c = 0``
DOT2      1     ``a_i . d - c(t) = 0``  (a translational joint coordinate when driven)
ANGLE     1     ``wrap(atan2(f_j . g_i, f_j . f_i) - c(t)) = 0`` (a rotation about ``a_i``)
========  ====  =======================================================================
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from ..solvers._jit import jit

SPHERE = 0
DOT1 = 1
DOT2 = 2
ANGLE = 3
ROWS = {SPHERE: 3, DOT1: 1, DOT2: 1, ANGLE: 1}

Tables = namedtuple(
    "Tables",
    [
        "mass", "jbody", "gravity",
        # constraint primitives: kind, body i, body j, slot bodies, local vectors, first row, target, signal
        "pk", "pi", "pj", "pb", "pv", "prow", "ppar", "psig",
        # joint coordinates (DOT2 / ANGLE primitives that are not constraints)
        "ck", "ci", "cj", "cb", "cv", "cpar",
        # point-to-point spring-dampers: bodies, local points, (k, c, L0, preload)
        "tb", "tp", "tpar",
        # bushings: bodies, local points, local frames, (kt[3], ct[3], kr[3], cr[3])
        "bb", "bp", "bf", "bpar",
        # applied forces: body, local point, constant global force, signal indices (or -1)
        "fb", "fp", "fval", "fsig",
        # applied torques: body, constant global torque, signal indices
        "qb", "qval", "qsig",
        # joint-coordinate forces: coordinate, input index, force signal, k, c, reference signal
        "jc", "jin", "jfs", "jk", "jd", "jrs",
    ],
)


# ----------------------------------------------------------------------------------------------
# small vector helpers (no allocation)

@jit
def _cross(a, b, out):
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@jit
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@jit
def _matvec(m, x, out):
    for r in range(3):
        out[r] = m[r, 0] * x[0] + m[r, 1] * x[1] + m[r, 2] * x[2]


# ----------------------------------------------------------------------------------------------
# body kinematics

@jit
def kinematics(q, v, nb, R, V, A, W, Ep):
    """Positions, velocities, rotation matrices, angular velocities and ``Ep`` of every body.

    Index ``nb`` of R, V, A, W is the ground (zero, identity); it is never written here."""
    for b in range(nb):
        o = 7 * b
        R[b, 0] = q[o]
        R[b, 1] = q[o + 1]
        R[b, 2] = q[o + 2]
        V[b, 0] = v[o]
        V[b, 1] = v[o + 1]
        V[b, 2] = v[o + 2]
        n = math.sqrt(q[o + 3] ** 2 + q[o + 4] ** 2 + q[o + 5] ** 2 + q[o + 6] ** 2)
        e0 = q[o + 3] / n
        e1 = q[o + 4] / n
        e2 = q[o + 5] / n
        e3 = q[o + 6] / n
        a = A[b]
        a[0, 0] = e0 * e0 + e1 * e1 - e2 * e2 - e3 * e3
        a[1, 1] = e0 * e0 - e1 * e1 + e2 * e2 - e3 * e3
        a[2, 2] = e0 * e0 - e1 * e1 - e2 * e2 + e3 * e3
        a[0, 1] = 2 * (e1 * e2 - e0 * e3)
        a[1, 0] = 2 * (e1 * e2 + e0 * e3)
        a[0, 2] = 2 * (e1 * e3 + e0 * e2)
        a[2, 0] = 2 * (e1 * e3 - e0 * e2)
        a[1, 2] = 2 * (e2 * e3 - e0 * e1)
        a[2, 1] = 2 * (e2 * e3 + e0 * e1)
        s = 2.0 / n
        ep = Ep[b]
        # E(p) = [-e, skew(e) + e0 I]
        ep[0, 0] = -e1 * s
        ep[1, 0] = -e2 * s
        ep[2, 0] = -e3 * s
        ep[0, 1] = e0 * s
        ep[0, 2] = -e3 * s
        ep[0, 3] = e2 * s
        ep[1, 1] = e3 * s
        ep[1, 2] = e0 * s
        ep[1, 3] = -e1 * s
        ep[2, 1] = -e2 * s
        ep[2, 2] = e1 * s
        ep[2, 3] = e0 * s
        for r in range(3):
            W[b, r] = ep[r, 0] * v[o + 3] + ep[r, 1] * v[o + 4] + ep[r, 2] * v[o + 5] + ep[r, 3] * v[o + 6]


@jit
def global_vectors(pb, pv, A, GV):
    """``GV[k, s] = A[pb[k, s]] @ pv[k, s]``: the primitives' vectors in the global frame."""
    for k in range(pb.shape[0]):
        for s in range(4):
            b = pb[k, s]
            x = pv[k, s, 0]
            y = pv[k, s, 1]
            z = pv[k, s, 2]
            for r in range(3):
                GV[k, s, r] = A[b, r, 0] * x + A[b, r, 1] * y + A[b, r, 2] * z


@jit
def _c3(ax, ay, az, bx, by, bz):
    return ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx


@jit
def _ww3(wx, wy, wz, sx, sy, sz):
    """w x (w x s) = w (w.s) - s (w.w)."""
    ws = wx * sx + wy * sy + wz * sz
    ww = wx * wx + wy * wy + wz * wz
    return wx * ws - sx * ww, wy * ws - sy * ww, wz * ws - sz * ww


# ----------------------------------------------------------------------------------------------
# primitive constraints

@jit
def primitive(kind, bi, bj, GV, k, R, V, W, target, rate, accel, phi, jac, gam, row, want_gam):
    """Value ``phi[row:]``, Jacobian rows ``jac[row:, 0:12]`` (``0:3 r_i, 3:6 pi_i, 6:9 r_j,
    9:12 pi_j``) and, if ``want_gam``, the acceleration right-hand side ``gam[row:]``
    (``Phi_q qdd = gamma``) of primitive ``k`` with global vectors ``GV[k]``; ``target, rate,
    accel`` its prescribed value and derivatives. Scalar code (no array views: ~10x faster)."""
    wix = W[bi, 0]
    wiy = W[bi, 1]
    wiz = W[bi, 2]
    wjx = W[bj, 0]
    wjy = W[bj, 1]
    wjz = W[bj, 2]
    if kind == SPHERE:
        six = GV[k, 0, 0]
        siy = GV[k, 0, 1]
        siz = GV[k, 0, 2]
        sjx = GV[k, 1, 0]
        sjy = GV[k, 1, 1]
        sjz = GV[k, 1, 2]
        phi[row] = R[bj, 0] + sjx - R[bi, 0] - six
        phi[row + 1] = R[bj, 1] + sjy - R[bi, 1] - siy
        phi[row + 2] = R[bj, 2] + sjz - R[bi, 2] - siz
        for r in range(3):
            for c in range(12):
                jac[row + r, c] = 0.0
            jac[row + r, r] = -1.0
            jac[row + r, 6 + r] = 1.0
        # d/d pi_i of (-A_i s_i) = skew(si); d/d pi_j of (A_j s_j) = -skew(sj)
        jac[row, 4] = -siz
        jac[row, 5] = siy
        jac[row + 1, 3] = siz
        jac[row + 1, 5] = -six
        jac[row + 2, 3] = -siy
        jac[row + 2, 4] = six
        jac[row, 10] = sjz
        jac[row, 11] = -sjy
        jac[row + 1, 9] = -sjz
        jac[row + 1, 11] = sjx
        jac[row + 2, 9] = sjy
        jac[row + 2, 10] = -sjx
        if want_gam:
            ajx, ajy, ajz = _ww3(wjx, wjy, wjz, sjx, sjy, sjz)
            aix, aiy, aiz = _ww3(wix, wiy, wiz, six, siy, siz)
            gam[row] = -(ajx - aix)
            gam[row + 1] = -(ajy - aiy)
            gam[row + 2] = -(ajz - aiz)
        return
    for c in range(12):
        jac[row, c] = 0.0
    if kind == DOT1:
        aix = GV[k, 0, 0]
        aiy = GV[k, 0, 1]
        aiz = GV[k, 0, 2]
        ajx = GV[k, 1, 0]
        ajy = GV[k, 1, 1]
        ajz = GV[k, 1, 2]
        phi[row] = aix * ajx + aiy * ajy + aiz * ajz - target
        cx, cy, cz = _c3(aix, aiy, aiz, ajx, ajy, ajz)
        jac[row, 3] = cx
        jac[row, 4] = cy
        jac[row, 5] = cz
        jac[row, 9] = -cx
        jac[row, 10] = -cy
        jac[row, 11] = -cz
        if want_gam:
            px, py, pz = _ww3(wix, wiy, wiz, aix, aiy, aiz)
            qx, qy, qz = _ww3(wjx, wjy, wjz, ajx, ajy, ajz)
            ux, uy, uz = _c3(wix, wiy, wiz, aix, aiy, aiz)
            vx, vy, vz = _c3(wjx, wjy, wjz, ajx, ajy, ajz)
            gam[row] = -(ajx * px + ajy * py + ajz * pz + aix * qx + aiy * qy + aiz * qz
                         + 2.0 * (ux * vx + uy * vy + uz * vz))
        return
    if kind == DOT2:
        ax = GV[k, 0, 0]
        ay = GV[k, 0, 1]
        az = GV[k, 0, 2]
        six = GV[k, 1, 0]
        siy = GV[k, 1, 1]
        siz = GV[k, 1, 2]
        sjx = GV[k, 2, 0]
        sjy = GV[k, 2, 1]
        sjz = GV[k, 2, 2]
        dx = R[bj, 0] + sjx - R[bi, 0] - six
        dy = R[bj, 1] + sjy - R[bi, 1] - siy
        dz = R[bj, 2] + sjz - R[bi, 2] - siz
        phi[row] = ax * dx + ay * dy + az * dz - target
        px, py, pz = _c3(ax, ay, az, dx + six, dy + siy, dz + siz)
        qx, qy, qz = _c3(sjx, sjy, sjz, ax, ay, az)
        jac[row, 0] = -ax
        jac[row, 1] = -ay
        jac[row, 2] = -az
        jac[row, 3] = px
        jac[row, 4] = py
        jac[row, 5] = pz
        jac[row, 6] = ax
        jac[row, 7] = ay
        jac[row, 8] = az
        jac[row, 9] = qx
        jac[row, 10] = qy
        jac[row, 11] = qz
        if want_gam:
            # d' = Vj + wj x sj - Vi - wi x si; d''(vel) = wj x (wj x sj) - wi x (wi x si)
            ux, uy, uz = _c3(wjx, wjy, wjz, sjx, sjy, sjz)
            vx, vy, vz = _c3(wix, wiy, wiz, six, siy, siz)
            ddx = V[bj, 0] + ux - V[bi, 0] - vx
            ddy = V[bj, 1] + uy - V[bi, 1] - vy
            ddz = V[bj, 2] + uz - V[bi, 2] - vz
            ux, uy, uz = _ww3(wjx, wjy, wjz, sjx, sjy, sjz)
            vx, vy, vz = _ww3(wix, wiy, wiz, six, siy, siz)
            d2x = ux - vx
            d2y = uy - vy
            d2z = uz - vz
            a2x, a2y, a2z = _ww3(wix, wiy, wiz, ax, ay, az)
            a1x, a1y, a1z = _c3(wix, wiy, wiz, ax, ay, az)
            gam[row] = -(a2x * dx + a2y * dy + a2z * dz + 2.0 * (a1x * ddx + a1y * ddy + a1z * ddz)
                         + ax * d2x + ay * d2y + az * d2z) + accel
        return
    # ANGLE: f_i, g_i on body i, f_j on body j; theta = atan2(f_j.g_i, f_j.f_i)
    fix = GV[k, 0, 0]
    fiy = GV[k, 0, 1]
    fiz = GV[k, 0, 2]
    gix = GV[k, 1, 0]
    giy = GV[k, 1, 1]
    giz = GV[k, 1, 2]
    fjx = GV[k, 2, 0]
    fjy = GV[k, 2, 1]
    fjz = GV[k, 2, 2]
    x = fjx * fix + fjy * fiy + fjz * fiz
    y = fjx * gix + fjy * giy + fjz * giz
    rho2 = x * x + y * y
    e = math.atan2(y, x) - target
    phi[row] = e - 2.0 * math.pi * math.floor((e + math.pi) / (2.0 * math.pi))
    # delta x = dpi_j.(fj x fi) + dpi_i.(fi x fj); delta y = dpi_j.(fj x gi) + dpi_i.(gi x fj)
    px, py, pz = _c3(fjx, fjy, fjz, fix, fiy, fiz)
    qx, qy, qz = _c3(fjx, fjy, fjz, gix, giy, giz)
    gjx = (x * qx - y * px) / rho2
    gjy = (x * qy - y * py) / rho2
    gjz = (x * qz - y * pz) / rho2
    jac[row, 9] = gjx
    jac[row, 10] = gjy
    jac[row, 11] = gjz
    jac[row, 3] = -gjx
    jac[row, 4] = -gjy
    jac[row, 5] = -gjz
    if want_gam:
        f1x, f1y, f1z = _c3(wjx, wjy, wjz, fjx, fjy, fjz)  # fj'
        i1x, i1y, i1z = _c3(wix, wiy, wiz, fix, fiy, fiz)  # fi'
        g1x, g1y, g1z = _c3(wix, wiy, wiz, gix, giy, giz)  # gi'
        xd = f1x * fix + f1y * fiy + f1z * fiz + fjx * i1x + fjy * i1y + fjz * i1z
        yd = f1x * gix + f1y * giy + f1z * giz + fjx * g1x + fjy * g1y + fjz * g1z
        xdd = 2.0 * (f1x * i1x + f1y * i1y + f1z * i1z)
        ydd = 2.0 * (f1x * g1x + f1y * g1y + f1z * g1z)
        cx, cy, cz = _ww3(wjx, wjy, wjz, fjx, fjy, fjz)
        xdd += cx * fix + cy * fiy + cz * fiz
        ydd += cx * gix + cy * giy + cz * giz
        cx, cy, cz = _ww3(wix, wiy, wiz, fix, fiy, fiz)
        xdd += fjx * cx + fjy * cy + fjz * cz
        cx, cy, cz = _ww3(wix, wiy, wiz, gix, giy, giz)
        ydd += fjx * cx + fjy * cy + fjz * cz
        thd = (x * yd - y * xd) / rho2
        vel = (x * ydd - y * xdd) / rho2 - 2.0 * thd * (x * xd + y * yd) / rho2
        gam[row] = -vel + accel


@jit
def coordinate_value(kind, bi, bj, GV, k, R):
    """Value of a joint coordinate primitive (DOT2: translation; ANGLE: atan2 angle)."""
    if kind == DOT2:
        s = 0.0
        for r in range(3):
            s += GV[k, 0, r] * (R[bj, r] + GV[k, 2, r] - R[bi, r] - GV[k, 1, r])
        return s
    x = 0.0
    y = 0.0
    for r in range(3):
        x += GV[k, 2, r] * GV[k, 0, r]
        y += GV[k, 2, r] * GV[k, 1, r]
    return math.atan2(y, x)


# ----------------------------------------------------------------------------------------------
# assembled constraints

@jit
def constraints(T, R, V, W, GV, sig, phi, jac, gam, want_gam):
    """Every joint primitive: ``phi[m_joint]``, ``jac[m_joint, 12]``, ``gam[m_joint]``."""
    for k in range(T.pk.shape[0]):
        s = T.psig[k]
        target = T.ppar[k]
        rate = 0.0
        accel = 0.0
        if s >= 0:
            target += sig[s, 0]
            rate = sig[s, 1]
            accel = sig[s, 2]
        primitive(T.pk[k], T.pi[k], T.pj[k], GV, k, R, V, W, target, rate, accel, phi, jac, gam, T.prow[k], want_gam)


@jit
def constraint_rate(T, V, W, sig, jac, phit):
    """``-Phi_t`` of every joint row: the prescribed rates of driven primitives (zero elsewhere)."""
    phit[:] = 0.0
    for k in range(T.pk.shape[0]):
        s = T.psig[k]
        if s >= 0:
            phit[T.prow[k]] = sig[s, 1]


@jit
def add_constraint_forces(T, nb, jac, lam, wrench):
    """``wrench[b] += Phi_(r, pi)^T lambda`` (force, torque) of the joint rows."""
    for k in range(T.pk.shape[0]):
        row = T.prow[k]
        bi = T.pi[k]
        bj = T.pj[k]
        n = 3 if T.pk[k] == SPHERE else 1
        for rr in range(n):
            l = lam[row + rr]
            if bi < nb:
                for c in range(6):
                    wrench[bi, c] += jac[row + rr, c] * l
            if bj < nb:
                for c in range(6):
                    wrench[bj, c] += jac[row + rr, 6 + c] * l


# ----------------------------------------------------------------------------------------------
# applied forces

@jit
def _add_point_force(wrench, nb, b, f, arm, sign, tmp):
    if b >= nb:
        return
    _cross(arm, f, tmp)
    for r in range(3):
        wrench[b, r] += sign * f[r]
        wrench[b, 3 + r] += sign * tmp[r]


@jit
def coordinate_state(T, c, R, V, W, CGV, grad, cbuf):
    """Value, rate and gradient (``grad[0, :12]``, as a primitive row) of joint coordinate ``c``."""
    primitive(T.ck[c], T.ci[c], T.cj[c], CGV, c, R, V, W, 0.0, 0.0, 0.0, cbuf, grad, cbuf, 0, False)
    value = coordinate_value(T.ck[c], T.ci[c], T.cj[c], CGV, c, R)
    bi = T.ci[c]
    bj = T.cj[c]
    rate = 0.0
    for r in range(3):
        rate += grad[0, r] * V[bi, r] + grad[0, 3 + r] * W[bi, r] + grad[0, 6 + r] * V[bj, r] + grad[0, 9 + r] * W[bj, r]
    return value, rate


@jit
def _inertia_times(T, A, b, x, y, z):
    """``A J' A^T (x, y, z)``: the global inertia tensor of body b times a vector."""
    lx = A[b, 0, 0] * x + A[b, 1, 0] * y + A[b, 2, 0] * z
    ly = A[b, 0, 1] * x + A[b, 1, 1] * y + A[b, 2, 1] * z
    lz = A[b, 0, 2] * x + A[b, 1, 2] * y + A[b, 2, 2] * z
    hx = T.jbody[b, 0, 0] * lx + T.jbody[b, 0, 1] * ly + T.jbody[b, 0, 2] * lz
    hy = T.jbody[b, 1, 0] * lx + T.jbody[b, 1, 1] * ly + T.jbody[b, 1, 2] * lz
    hz = T.jbody[b, 2, 0] * lx + T.jbody[b, 2, 1] * ly + T.jbody[b, 2, 2] * lz
    return (A[b, 0, 0] * hx + A[b, 0, 1] * hy + A[b, 0, 2] * hz,
            A[b, 1, 0] * hx + A[b, 1, 1] * hy + A[b, 1, 2] * hz,
            A[b, 2, 0] * hx + A[b, 2, 1] * hy + A[b, 2, 2] * hz)


@jit
def applied_forces(T, nb, R, V, A, W, CGV, sig, u, wrench, jforce, tmp, grad, cbuf):
    """``wrench[b] = (F, tau)``: every applied force and torque on body b (global, torque about
    the centre of mass), gravity and the gyroscopic torque ``-omega x (J omega)`` included.
    ``jforce[i]`` receives the force of joint-coordinate element i (for the outputs)."""
    f = tmp[7]
    arm = tmp[8]
    c1 = tmp[9]
    c2 = tmp[10]
    gx = T.gravity[0]
    gy = T.gravity[1]
    gz = T.gravity[2]
    for b in range(nb):
        m = T.mass[b]
        wrench[b, 0] = m * gx
        wrench[b, 1] = m * gy
        wrench[b, 2] = m * gz
        # J_global omega = A J' A^T omega; gyroscopic torque -omega x (J omega)
        wx = W[b, 0]
        wy = W[b, 1]
        wz = W[b, 2]
        if wx == 0.0 and wy == 0.0 and wz == 0.0:
            wrench[b, 3] = 0.0
            wrench[b, 4] = 0.0
            wrench[b, 5] = 0.0
            continue
        gx_, gy_, gz_ = _inertia_times(T, A, b, wx, wy, wz)
        cx, cy, cz = _c3(wx, wy, wz, gx_, gy_, gz_)
        wrench[b, 3] = -cx
        wrench[b, 4] = -cy
        wrench[b, 5] = -cz
    # point-to-point spring-dampers (tension positive: pulls the points together)
    for k in range(T.tb.shape[0]):
        bi = T.tb[k, 0]
        bj = T.tb[k, 1]
        _matvec(A[bi], T.tp[k, 0], arm)
        _matvec(A[bj], T.tp[k, 1], c1)
        length2 = 0.0
        for r in range(3):
            f[r] = R[bj, r] + c1[r] - R[bi, r] - arm[r]
            length2 += f[r] * f[r]
        length = math.sqrt(length2)
        _cross(W[bj], c1, c2)
        ldot = 0.0
        for r in range(3):
            f[r] /= length
            ldot += f[r] * (V[bj, r] + c2[r] - V[bi, r])
        _cross(W[bi], arm, c2)
        for r in range(3):
            ldot -= f[r] * c2[r]
        tension = T.tpar[k, 0] * (length - T.tpar[k, 2]) + T.tpar[k, 1] * ldot + T.tpar[k, 3]
        for r in range(3):
            f[r] *= tension
        _add_point_force(wrench, nb, bi, f, arm, 1.0, c2)
        _add_point_force(wrench, nb, bj, f, c1, -1.0, c2)
    # bushings: force and torque on j from the deflection of frame j relative to frame i, in frame i
    for k in range(T.bb.shape[0]):
        _bushing(T, k, nb, R, V, A, W, wrench, tmp)
    # applied forces (global direction) at body points
    for k in range(T.fb.shape[0]):
        b = T.fb[k]
        _matvec(A[b], T.fp[k], arm)
        for r in range(3):
            f[r] = T.fval[k, r]
            if T.fsig[k, r] >= 0:
                f[r] += sig[T.fsig[k, r], 0]
        _add_point_force(wrench, nb, b, f, arm, 1.0, c2)
    for k in range(T.qb.shape[0]):
        b = T.qb[k]
        for r in range(3):
            t = T.qval[k, r]
            if T.qsig[k, r] >= 0:
                t += sig[T.qsig[k, r], 0]
            wrench[b, 3 + r] += t
    # forces along joint coordinates: generalised force force * grad(q_joint)
    for k in range(T.jc.shape[0]):
        c = T.jc[k]
        value, rate = coordinate_state(T, c, R, V, W, CGV, grad, cbuf)
        force = 0.0
        if T.jin[k] >= 0:
            force += u[T.jin[k]]
        if T.jfs[k] >= 0:
            force += sig[T.jfs[k], 0]
        if T.jk[k] != 0.0 or T.jd[k] != 0.0:
            ref = 0.0
            refd = 0.0
            if T.jrs[k] >= 0:
                ref = sig[T.jrs[k], 0]
                refd = sig[T.jrs[k], 1]
            force -= T.jk[k] * (value - ref) + T.jd[k] * (rate - refd)
        jforce[k] = force
        bi = T.ci[c]
        bj = T.cj[c]
        if bi < nb:
            for r in range(6):
                wrench[bi, r] += force * grad[0, r]
        if bj < nb:
            for r in range(6):
                wrench[bj, r] += force * grad[0, 6 + r]


@jit
def _bushing(T, k, nb, R, V, A, W, wrench, tmp):
    """Linear 6-component bushing (ADAMS BUSHING): frame i (on body i) and frame j (on body j),
    initially coincident. Translational deflection ``x = Ci^T (P_j - P_i)``, rotational
    deflection the rotation vector of ``Ci^T Cj`` (exact for any angle; the elastic law is linear
    in it), rates from the relative velocities in frame i. Force and torque on j:
    ``F = -Ci (kt x + ct xdot)``, ``tau = -Ci (kr theta + cr thetadot)``; on i the opposite force,
    and the torque that keeps the moment balance, ``-tau - (P_j - P_i) x F``."""
    bi = T.bb[k, 0]
    bj = T.bb[k, 1]
    si = tmp[0]
    sj = tmp[1]
    d = tmp[2]
    dd = tmp[3]
    c1 = tmp[4]
    f = tmp[5]
    tau = tmp[11]
    _matvec(A[bi], T.bp[k, 0], si)
    _matvec(A[bj], T.bp[k, 1], sj)
    ci = np.empty((3, 3))
    cj = np.empty((3, 3))
    for r in range(3):
        for c in range(3):
            ci[r, c] = A[bi, r, 0] * T.bf[k, 0, 0, c] + A[bi, r, 1] * T.bf[k, 0, 1, c] + A[bi, r, 2] * T.bf[k, 0, 2, c]
            cj[r, c] = A[bj, r, 0] * T.bf[k, 1, 0, c] + A[bj, r, 1] * T.bf[k, 1, 1, c] + A[bj, r, 2] * T.bf[k, 1, 2, c]
    _cross(W[bj], sj, c1)
    for r in range(3):
        d[r] = R[bj, r] + sj[r] - R[bi, r] - si[r]
        dd[r] = V[bj, r] + c1[r] - V[bi, r]
    _cross(W[bi], si, c1)
    for r in range(3):
        dd[r] -= c1[r]
    # relative velocity seen in frame i: d/dt (Ci^T d) = Ci^T (dd - wi x d)
    _cross(W[bi], d, c1)
    x = np.empty(3)
    xd = np.empty(3)
    for r in range(3):
        x[r] = ci[0, r] * d[0] + ci[1, r] * d[1] + ci[2, r] * d[2]
        xd[r] = ci[0, r] * (dd[0] - c1[0]) + ci[1, r] * (dd[1] - c1[1]) + ci[2, r] * (dd[2] - c1[2])
    # relative rotation Q = Ci^T Cj, rotation vector by the quaternion of Q
    q = np.empty((3, 3))
    for r in range(3):
        for c in range(3):
            q[r, c] = ci[0, r] * cj[0, c] + ci[1, r] * cj[1, c] + ci[2, r] * cj[2, c]
    tr = q[0, 0] + q[1, 1] + q[2, 2]
    w0 = 0.5 * math.sqrt(max(1.0 + tr, 0.0))
    vx = 0.5 * (q[2, 1] - q[1, 2])
    vy = 0.5 * (q[0, 2] - q[2, 0])
    vz = 0.5 * (q[1, 0] - q[0, 1])
    sn = math.sqrt(vx * vx + vy * vy + vz * vz)  # = sin(angle)
    angle = math.atan2(sn, 2.0 * w0 * w0 - 1.0 + 0.0) if sn > 0.0 else 0.0
    scale = angle / sn if sn > 1e-12 else 1.0
    th = np.empty(3)
    th[0] = vx * scale
    th[1] = vy * scale
    th[2] = vz * scale
    thd = np.empty(3)
    for r in range(3):
        wr = W[bj, r] - W[bi, r]
        c1[r] = wr
    for r in range(3):
        thd[r] = ci[0, r] * c1[0] + ci[1, r] * c1[1] + ci[2, r] * c1[2]
    p = T.bpar[k]
    loc = np.empty(3)
    for r in range(3):
        loc[r] = -(p[r] * x[r] + p[3 + r] * xd[r])
    _matvec(ci, loc, f)
    for r in range(3):
        loc[r] = -(p[6 + r] * th[r] + p[9 + r] * thd[r])
    _matvec(ci, loc, tau)
    # on j: force f at P_j, torque tau
    if bj < nb:
        _cross(sj, f, c1)
        for r in range(3):
            wrench[bj, r] += f[r]
            wrench[bj, 3 + r] += tau[r] + c1[r]
    if bi < nb:
        # on i: -f at P_i, torque -tau - d x f
        _cross(d, f, c1)
        for r in range(3):
            c1[r] = -tau[r] - c1[r]
        _cross(si, f, dd)
        for r in range(3):
            wrench[bi, r] -= f[r]
            wrench[bi, 3 + r] += c1[r] - dd[r]


# ----------------------------------------------------------------------------------------------
# generalised quantities in Euler-parameter coordinates

@jit
def to_generalised(nb, q, lam_norm, Ep, wrench, out, sign):
    """``out += sign * [F; Ep^T tau]`` per body, plus ``2 p lambda_norm`` (normalisation rows)."""
    for b in range(nb):
        o = 7 * b
        out[o] += sign * wrench[b, 0]
        out[o + 1] += sign * wrench[b, 1]
        out[o + 2] += sign * wrench[b, 2]
        tx = wrench[b, 3]
        ty = wrench[b, 4]
        tz = wrench[b, 5]
        ln = lam_norm[b]
        for c in range(4):
            out[o + 3 + c] += sign * (Ep[b, 0, c] * tx + Ep[b, 1, c] * ty + Ep[b, 2, c] * tz) + 2.0 * q[o + 3 + c] * ln


@jit
def _global_inertia(T, A, b, jg):
    """``jg = A J' A^T`` of body b."""
    for r in range(3):
        for c in range(3):
            s = 0.0
            for k in range(3):
                ark = A[b, r, k]
                if ark == 0.0:
                    continue
                for l in range(3):
                    s += ark * T.jbody[b, k, l] * A[b, c, l]
            jg[r, c] = s


@jit
def mass_times(T, nb, A, Ep, acc, out, scale):
    """``out += scale * M(q) acc`` (block-diagonal: ``m I`` and ``Ep^T J_global Ep``)."""
    for b in range(nb):
        o = 7 * b
        m = T.mass[b] * scale
        out[o] += m * acc[o]
        out[o + 1] += m * acc[o + 1]
        out[o + 2] += m * acc[o + 2]
        # alpha = Ep acc_p; J alpha = A J' A^T alpha
        ax = Ep[b, 0, 0] * acc[o + 3] + Ep[b, 0, 1] * acc[o + 4] + Ep[b, 0, 2] * acc[o + 5] + Ep[b, 0, 3] * acc[o + 6]
        ay = Ep[b, 1, 0] * acc[o + 3] + Ep[b, 1, 1] * acc[o + 4] + Ep[b, 1, 2] * acc[o + 5] + Ep[b, 1, 3] * acc[o + 6]
        az = Ep[b, 2, 0] * acc[o + 3] + Ep[b, 2, 1] * acc[o + 4] + Ep[b, 2, 2] * acc[o + 5] + Ep[b, 2, 3] * acc[o + 6]
        gx, gy, gz = _inertia_times(T, A, b, ax, ay, az)
        for c in range(4):
            out[o + 3 + c] += scale * (Ep[b, 0, c] * gx + Ep[b, 1, c] * gy + Ep[b, 2, c] * gz)


@jit
def mass_matrix(T, nb, A, Ep, out, scale):
    """``out[block] += scale * M`` into a dense matrix whose first 7 nb rows are the coordinates."""
    jg = np.empty((3, 3))
    for b in range(nb):
        o = 7 * b
        for r in range(3):
            out[o + r, o + r] += scale * T.mass[b]
        _global_inertia(T, A, b, jg)
        for r in range(4):
            for c in range(4):
                s = 0.0
                for k in range(3):
                    for l in range(3):
                        s += Ep[b, k, r] * jg[k, l] * Ep[b, l, c]
                out[o + 3 + r, o + 3 + c] += scale * s


@jit
def jacobian_rows(T, nb, Ep, jac, cq):
    """``cq[row, 0:7]`` / ``cq[row, 7:14]``: the joint rows' Jacobian in the Euler-parameter
    coordinates of body i / body j (rotation blocks times ``Ep``)."""
    for k in range(T.pk.shape[0]):
        row = T.prow[k]
        n = 3 if T.pk[k] == SPHERE else 1
        for rr in range(n):
            r = row + rr
            for side in range(2):
                b = T.pi[k] if side == 0 else T.pj[k]
                base = 6 * side
                out = 7 * side
                if b >= nb:
                    for c in range(7):
                        cq[r, out + c] = 0.0
                    continue
                cq[r, out] = jac[r, base]
                cq[r, out + 1] = jac[r, base + 1]
                cq[r, out + 2] = jac[r, base + 2]
                for c in range(4):
                    cq[r, out + 3 + c] = (jac[r, base + 3] * Ep[b, 0, c] + jac[r, base + 4] * Ep[b, 1, c]
                                          + jac[r, base + 5] * Ep[b, 2, c])


@jit
def jacobian_matrix(T, nb, q, Ep, jac, out, row0, col0):
    """Dense ``Phi_q`` (joint rows, then one normalisation row per body) into
    ``out[row0:, col0:]`` (coordinates in columns)."""
    mj = jac.shape[0]
    cq = np.empty((mj, 14))
    jacobian_rows(T, nb, Ep, jac, cq)
    for k in range(T.pk.shape[0]):
        row = T.prow[k]
        n = 3 if T.pk[k] == SPHERE else 1
        for rr in range(n):
            for side in range(2):
                b = T.pi[k] if side == 0 else T.pj[k]
                if b >= nb:
                    continue
                for c in range(7):
                    out[row0 + row + rr, col0 + 7 * b + c] += cq[row + rr, 7 * side + c]
    for b in range(nb):
        o = 7 * b
        for c in range(4):
            out[row0 + mj + b, col0 + o + 3 + c] += 2.0 * q[o + 3 + c]


# ----------------------------------------------------------------------------------------------
# the workspace: every scratch array of one system, allocated once

Work = namedtuple("Work", ["R", "V", "A", "W", "Ep", "GV", "CGV", "phi", "jac", "gam", "wrench", "jforce", "tmp",
                           "grad", "cbuf"])


def joint_row_count(T: Tables) -> int:
    return int(T.prow[-1] + ROWS[int(T.pk[-1])]) if T.pk.shape[0] else 0


def workspace(T: Tables) -> Work:
    nb = T.mass.shape[0]
    mj = joint_row_count(T)
    A = np.zeros((nb + 1, 3, 3))
    A[nb] = np.eye(3)
    return Work(
        R=np.zeros((nb + 1, 3)), V=np.zeros((nb + 1, 3)), A=A, W=np.zeros((nb + 1, 3)), Ep=np.zeros((nb, 3, 4)),
        GV=np.zeros((T.pk.shape[0], 4, 3)), CGV=np.zeros((T.ck.shape[0], 4, 3)),
        phi=np.zeros(mj), jac=np.zeros((mj, 12)), gam=np.zeros(mj), wrench=np.zeros((nb, 6)),
        jforce=np.zeros(T.jc.shape[0]), tmp=np.zeros((12, 3)), grad=np.zeros((1, 12)), cbuf=np.zeros(1),
    )


@jit
def evaluate(T, w, q, v, sig, u, want_gam):
    """Kinematics, constraints (value, Jacobian, gamma if asked) and applied wrenches at (q, v)."""
    nb = T.mass.shape[0]
    kinematics(q, v, nb, w.R, w.V, w.A, w.W, w.Ep)
    global_vectors(T.pb, T.pv, w.A, w.GV)
    global_vectors(T.cb, T.cv, w.A, w.CGV)
    constraints(T, w.R, w.V, w.W, w.GV, sig, w.phi, w.jac, w.gam, want_gam)
    applied_forces(T, nb, w.R, w.V, w.A, w.W, w.CGV, sig, u, w.wrench, w.jforce, w.tmp, w.grad, w.cbuf)


@jit
def force_residual(T, w, q, lam, out):
    """``out = Phi_q^T lambda - Q`` in Euler-parameter coordinates (after :func:`evaluate`)."""
    nb = T.mass.shape[0]
    mj = w.phi.shape[0]
    out[:] = 0.0
    # -Q: applied wrenches with a minus sign, then + constraint forces
    for b in range(nb):
        for c in range(6):
            w.wrench[b, c] = -w.wrench[b, c]
    add_constraint_forces(T, nb, w.jac, lam, w.wrench)
    to_generalised(nb, q, lam[mj:], w.Ep, w.wrench, out, 1.0)


@jit
def all_constraints(T, w, q, out):
    """Joint constraint values, then ``p.p - 1`` per body (after :func:`evaluate`)."""
    nb = T.mass.shape[0]
    mj = w.phi.shape[0]
    for r in range(mj):
        out[r] = w.phi[r]
    for b in range(nb):
        o = 7 * b + 3
        out[mj + b] = q[o] ** 2 + q[o + 1] ** 2 + q[o + 2] ** 2 + q[o + 3] ** 2 - 1.0


@jit
def all_gamma(T, w, v, out):
    """Acceleration right-hand side of every constraint (normalisation: ``-2 pdot.pdot``)."""
    nb = T.mass.shape[0]
    mj = w.phi.shape[0]
    for r in range(mj):
        out[r] = w.gam[r]
    for b in range(nb):
        o = 7 * b + 3
        out[mj + b] = -2.0 * (v[o] ** 2 + v[o + 1] ** 2 + v[o + 2] ** 2 + v[o + 3] ** 2)


@jit
def saddle_matrix(T, w, q, out, mass_scale):
    """``[[mass_scale M, Phi_q^T], [Phi_q, 0]]`` (after :func:`evaluate`), into ``out``."""
    nb = T.mass.shape[0]
    n = 7 * nb
    out[:, :] = 0.0
    mass_matrix(T, nb, w.A, w.Ep, out, mass_scale)
    jacobian_matrix(T, nb, q, w.Ep, w.jac, out, n, 0)
    m = out.shape[0] - n
    for r in range(m):
        for c in range(n):
            out[c, n + r] = out[n + r, c]


# ----------------------------------------------------------------------------------------------
# dense LU with partial pivoting (no BLAS: its threads fight over the shared cores here)

@jit
def lu_factor(a, piv):
    """In place; returns False when a pivot is zero."""
    n = a.shape[0]
    for k in range(n):
        p = k
        best = abs(a[k, k])
        for i in range(k + 1, n):
            if abs(a[i, k]) > best:
                best = abs(a[i, k])
                p = i
        piv[k] = p
        if best == 0.0:
            return False
        if p != k:
            for j in range(n):
                t = a[k, j]
                a[k, j] = a[p, j]
                a[p, j] = t
        inv = 1.0 / a[k, k]
        for i in range(k + 1, n):
            a[i, k] *= inv
        for i in range(k + 1, n):
            f = a[i, k]
            if f != 0.0:
                for j in range(k + 1, n):
                    a[i, j] -= f * a[k, j]
    return True


@jit
def lu_solve(lu, piv, b):
    """Solve in place with the factors of :func:`lu_factor`."""
    n = lu.shape[0]
    for k in range(n):
        p = piv[k]
        if p != k:
            t = b[k]
            b[k] = b[p]
            b[p] = t
    for i in range(n):
        s = b[i]
        for j in range(i):
            s -= lu[i, j] * b[j]
        b[i] = s
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= lu[i, j] * b[j]
        b[i] = s / lu[i, i]


# ----------------------------------------------------------------------------------------------
# the Newton solve: Schur complement on the joint multipliers, or dense

Solver = namedtuple("Solver", ["mode", "dense", "dpiv", "kb", "cq", "schur", "spiv", "rows_i", "rows_j", "ya", "yn",
                               "rhs", "work", "status"])


def solver(T: Tables, mode: int) -> Solver:
    """Storage of the iteration-matrix factors. ``mode`` 0: dense LU of the whole
    ``(n + m)``-square matrix (needed when force derivatives couple bodies); 1: the mass matrix is
    block-diagonal, so per body the 8x8 block ``[[M_b, N_b^T], [N_b, 0]]`` (``N_b`` the
    normalisation row) is inverted and the joint multipliers solve the Schur complement
    ``S = C K C^T`` (``m_joint``-square)."""
    nb = T.mass.shape[0]
    n = 7 * nb
    mj = joint_row_count(T)
    m = mj + nb
    rows_i = np.full(mj, nb, np.int64)
    rows_j = np.full(mj, nb, np.int64)
    for k in range(T.pk.shape[0]):
        for rr in range(ROWS[int(T.pk[k])]):
            rows_i[T.prow[k] + rr] = T.pi[k]
            rows_j[T.prow[k] + rr] = T.pj[k]
    size = n + m if mode == 0 else 1
    return Solver(mode=np.array([mode]), dense=np.zeros((size, size)), dpiv=np.zeros(size, np.int64),
                  kb=np.zeros((nb, 8, 8)), cq=np.zeros((mj, 14)), schur=np.zeros((mj, mj)),
                  spiv=np.zeros(mj, np.int64), rows_i=rows_i, rows_j=rows_j, ya=np.zeros(n), yn=np.zeros(nb),
                  rhs=np.zeros(max(mj, 1)), work=np.zeros(n + m), status=np.zeros(1))


@jit
def _invert_small(a, out):
    """``out = a^-1`` by Gauss-Jordan with partial pivoting (8x8 blocks)."""
    n = a.shape[0]
    m = a.copy()
    for r in range(n):
        for c in range(n):
            out[r, c] = 1.0 if r == c else 0.0
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(m[i, k]) > abs(m[p, k]):
                p = i
        if m[p, k] == 0.0:
            return False
        if p != k:
            for j in range(n):
                t = m[k, j]
                m[k, j] = m[p, j]
                m[p, j] = t
                t = out[k, j]
                out[k, j] = out[p, j]
                out[p, j] = t
        inv = 1.0 / m[k, k]
        for j in range(n):
            m[k, j] *= inv
            out[k, j] *= inv
        for i in range(n):
            if i != k:
                f = m[i, k]
                if f != 0.0:
                    for j in range(n):
                        m[i, j] -= f * m[k, j]
                        out[i, j] -= f * out[k, j]
    return True


@jit
def factor_schur(T, w, q, sv, mass_scale):
    """Block inverses and the factored Schur complement at the current evaluation."""
    nb = T.mass.shape[0]
    mj = w.phi.shape[0]
    jg = np.empty((3, 3))
    blk = np.zeros((8, 8))
    for b in range(nb):
        blk[:, :] = 0.0
        m = T.mass[b] * mass_scale
        blk[0, 0] = m
        blk[1, 1] = m
        blk[2, 2] = m
        _global_inertia(T, w.A, b, jg)
        for r in range(4):
            for c in range(4):
                s = 0.0
                for k in range(3):
                    for l in range(3):
                        s += w.Ep[b, k, r] * jg[k, l] * w.Ep[b, l, c]
                blk[3 + r, 3 + c] = mass_scale * s
            blk[7, 3 + r] = 2.0 * q[7 * b + 3 + r]
            blk[3 + r, 7] = 2.0 * q[7 * b + 3 + r]
        if not _invert_small(blk, sv.kb[b]):
            return False
    jacobian_rows(T, nb, w.Ep, w.jac, sv.cq)
    # S = sum_b C_b K_b^aa C_b^T over the rows that touch body b
    S = sv.schur
    S[:, :] = 0.0
    g = np.empty(7)
    for r in range(mj):
        for side_r in range(2):
            b = sv.rows_i[r] if side_r == 0 else sv.rows_j[r]
            if b >= nb:
                continue
            # g = K_b^aa C_rb^T
            for i in range(7):
                s = 0.0
                for j in range(7):
                    s += sv.kb[b, i, j] * sv.cq[r, 7 * side_r + j]
                g[i] = s
            for c in range(mj):
                if sv.rows_i[c] == b:
                    side_c = 0
                elif sv.rows_j[c] == b:
                    side_c = 1
                else:
                    continue
                s = 0.0
                for i in range(7):
                    s += sv.cq[c, 7 * side_c + i] * g[i]
                S[c, r] += s
    if mj == 0:
        return True
    return lu_factor(S, sv.spiv)


@jit
def solve_schur(T, sv, res, cres, scale_c, dx):
    """``dx = -[[M, C^T], [C, 0]]^-1 [res; cres * scale_c]`` with the factors of
    :func:`factor_schur` (C: joint rows, then one normalisation row per body)."""
    nb = T.mass.shape[0]
    n = 7 * nb
    mj = sv.cq.shape[0]
    ya = sv.ya
    yn = sv.yn
    # y_b = K_b [-res_b; -c_norm_b]
    for b in range(nb):
        o = 7 * b
        cn = -cres[mj + b] * scale_c
        for i in range(8):
            s = sv.kb[b, i, 7] * cn
            for j in range(7):
                s -= sv.kb[b, i, j] * res[o + j]
            if i < 7:
                ya[o + i] = s
            else:
                yn[b] = s
    # S dlam = c_J + C ya  (the joint rows of -[C dx = -c]: C (ya - K C^T dlam) = -c)
    rhs = sv.rhs
    for r in range(mj):
        s = cres[r] * scale_c
        bi = sv.rows_i[r]
        bj = sv.rows_j[r]
        if bi < nb:
            for j in range(7):
                s += sv.cq[r, j] * ya[7 * bi + j]
        if bj < nb:
            for j in range(7):
                s += sv.cq[r, 7 + j] * ya[7 * bj + j]
        rhs[r] = s
    if mj:
        lu_solve(sv.schur, sv.spiv, rhs)
    for r in range(mj):
        dx[n + r] = rhs[r]
    # back: dx_b = y_b - K_b [C_b^T dlam; 0]
    ct = sv.work
    for i in range(n):
        ct[i] = 0.0
    for r in range(mj):
        l = rhs[r]
        bi = sv.rows_i[r]
        bj = sv.rows_j[r]
        if bi < nb:
            for j in range(7):
                ct[7 * bi + j] += sv.cq[r, j] * l
        if bj < nb:
            for j in range(7):
                ct[7 * bj + j] += sv.cq[r, 7 + j] * l
    for b in range(nb):
        o = 7 * b
        for i in range(8):
            s = 0.0
            for j in range(7):
                s += sv.kb[b, i, j] * ct[o + j]
            if i < 7:
                dx[o + i] = ya[o + i] - s
            else:
                dx[n + mj + b] = yn[b] - s


# ----------------------------------------------------------------------------------------------
# HHT-alpha

@jit
def hht_residual(T, w, q, v, qdd, lam, sig, u, res, cres):
    """Residual of the equations of motion at step n+1 at the current iterate:
    ``res = M(q) qdd + Phi_q^T lambda - Q(q, v, t)``, ``cres = Phi(q, t)`` (unscaled)."""
    evaluate(T, w, q, v, sig, u, False)
    force_residual(T, w, q, lam, res)
    nb = T.mass.shape[0]
    mass_times(T, nb, w.A, w.Ep, qdd, res, 1.0)
    all_constraints(T, w, q, cres)


@jit
def hht_factor(T, w, sv, q, v, qdd, lam, sig, u, alpha, beta, gamma, h, stiffness):
    """Factor the iteration matrix of the scaled Newton step at (q, v, qdd, lambda):

    ``[[M + (1+alpha) (beta h^2 dR/dq + gamma h dR/dv), Phi_q^T], [Phi_q, 0]]``
    (R the residual of :func:`hht_residual`; the constraint rows scaled by
    ``1 / ((1+alpha) beta h^2)``). With ``stiffness`` (dense mode) ``dR/dq`` and ``dR/dv`` --
    applied forces, the constraint forces' geometric stiffness, the derivative of ``M qdd`` --
    are forward differences; otherwise they are left out (Negrut et al.'s approximate matrix:
    convergence a little slower, the converged solution the same). Returns False if singular."""
    nb = T.mass.shape[0]
    n = 7 * nb
    evaluate(T, w, q, v, sig, u, False)
    if sv.mode[0] == 1:
        return factor_schur(T, w, q, sv, 1.0)
    mat = sv.dense
    saddle_matrix(T, w, q, mat, 1.0)
    if stiffness:
        mj = w.phi.shape[0]
        cres = np.empty(mj + nb)
        base = np.empty(n)
        pert = np.empty(n)
        hht_residual(T, w, q, v, qdd, lam, sig, u, base, cres)
        qp = q.copy()
        vp = v.copy()
        cq = (1.0 + alpha) * beta * h * h
        cv = (1.0 + alpha) * gamma * h
        for c in range(n):
            step = 1e-7 * max(1.0, abs(q[c]))
            qp[c] = q[c] + step
            hht_residual(T, w, qp, v, qdd, lam, sig, u, pert, cres)
            qp[c] = q[c]
            for r in range(n):
                mat[r, c] += cq * (pert[r] - base[r]) / step
            step = 1e-7 * max(1.0, abs(v[c]))
            vp[c] = v[c] + step
            hht_residual(T, w, q, vp, qdd, lam, sig, u, pert, cres)
            vp[c] = v[c]
            for r in range(n):
                mat[r, c] += cv * (pert[r] - base[r]) / step
    return lu_factor(mat, sv.dpiv)


@jit
def hht_solve(T, sv, res, cres, scale_c, dx):
    if sv.mode[0] == 1:
        solve_schur(T, sv, res, cres, scale_c, dx)
        return
    n = res.shape[0]
    for i in range(n):
        dx[i] = -res[i]
    for i in range(cres.shape[0]):
        dx[n + i] = -cres[i] * scale_c
    lu_solve(sv.dense, sv.dpiv, dx)


@jit
def project_velocities(T, w, sv, q, v, sig, scale_c, vres, dx, cqv):
    """``v <- v + dv`` with ``[[M, C^T], [C, 0]] [dv; mu] = [0; nu - C v]`` (C and nu at the
    current evaluation; the factored matrix of the last factorisation), twice."""
    nb = T.mass.shape[0]
    n = 7 * nb
    mj = w.phi.shape[0]
    jacobian_rows(T, nb, w.Ep, w.jac, cqv)
    zero = np.zeros(n)
    for sweep in range(2):
        for r in range(mj):
            s = 0.0
            bi = sv.rows_i[r]
            bj = sv.rows_j[r]
            if bi < nb:
                for j in range(7):
                    s += cqv[r, j] * v[7 * bi + j]
            if bj < nb:
                for j in range(7):
                    s += cqv[r, 7 + j] * v[7 * bj + j]
            vres[r] = s
        for k in range(T.pk.shape[0]):
            si = T.psig[k]
            if si >= 0:
                vres[T.prow[k]] -= sig[si, 1]
        for b in range(nb):
            o = 7 * b + 3
            vres[mj + b] = 2.0 * (q[o] * v[o] + q[o + 1] * v[o + 1] + q[o + 2] * v[o + 2] + q[o + 3] * v[o + 3])
        # the solve scales the constraint rows by scale_c: divide it out
        for r in range(mj + nb):
            vres[r] /= scale_c
        hht_solve(T, sv, zero, vres, scale_c, dx)
        for i in range(n):
            v[i] += dx[i]


@jit
def hht_run(T, w, sv, times, sigs, u, alpha, q, v, acc, qdd, lam, qdd_prev, lprev, hprev, h_fact, stiffness,
            ftol, ctol, max_iter, refactor_iter, project, hist_q, hist_v, hist_a, hist_l, hist_jf, stats):
    """Advance HHT-alpha over the time grid ``times`` (``times[0]`` = current t).

    The state ``q, v``, the algorithmic acceleration ``acc`` (``a``), the true acceleration
    ``qdd`` and the multipliers ``lam`` are updated in place; ``qdd_prev, lprev, hprev[0]`` (the
    step before) feed the predictor ``qdd^0 = qdd_n + (h / h_prev)(qdd_n - qdd_{n-1})`` (linear
    extrapolation: one Newton correction fewer than ``qdd^0 = qdd_n`` on smooth motions). Per step
    (generalized-alpha with ``alpha_m = 0``, ``alpha_f = -alpha``, i.e. HHT):

    ``a_{n+1} = (1 + alpha) qdd_{n+1} - alpha qdd_n``, Newmark with ``a``, and
    ``M(q_{n+1}) qdd_{n+1} + Phi_q^T lambda_{n+1} = Q_{n+1}``, ``Phi(q_{n+1}, t_{n+1}) = 0``
    solved for ``(qdd, lambda)_{n+1}`` by (modified) Newton.

    The factors ``sv``, valid for step ``h_fact[0]``, are rebuilt when the step changes, after a
    step that needed more than ``refactor_iter`` corrections, and when Newton fails (then the
    step is retried once with the fresh matrix). With ``project`` the velocities are then
    projected onto the velocity constraints ``Phi_q v = nu`` in the metric of the iteration
    matrix's mass block (two back-substitutions with the factors held). History rows: q, v,
    qdd, lambda per step.

    ``stats = [steps, corrections, refactorisations, max |Phi|, status, t_fail, residual]``
    (status 0 ok, 1 Newton failed, 2 singular iteration matrix). Returns the steps completed.
    """
    nb = T.mass.shape[0]
    n = 7 * nb
    m = lam.shape[0]
    gamma = 0.5 - alpha
    beta = 0.25 * (1.0 - alpha) ** 2
    res = np.empty(n)
    cres = np.empty(m)
    dx = np.empty(n + m)
    qn = q.copy()
    vn = v.copy()
    an = acc.copy()
    qddn = qdd.copy()
    ln = lam.copy()
    qpred = np.empty(n)
    vpred = np.empty(n)
    cqv = np.empty((w.phi.shape[0], 14))
    nsteps = times.shape[0] - 1
    rmax = 0.0
    cmax = 0.0
    for k in range(nsteps):
        h = times[k + 1] - times[k]
        sig = sigs[k + 1]
        for i in range(n):
            qn[i] = q[i]
            vn[i] = v[i]
            an[i] = acc[i]
            qddn[i] = qdd[i]
        for i in range(m):
            ln[i] = lam[i]
        # the parts of the Newmark formulas known at step n (a_{n+1} = (1+alpha) qdd - alpha qdd_n)
        for i in range(n):
            qpred[i] = qn[i] + h * vn[i] + h * h * (0.5 - beta) * an[i] - h * h * beta * alpha * qddn[i]
            vpred[i] = vn[i] + h * (1.0 - gamma) * an[i] - h * gamma * alpha * qddn[i]
        if abs(h - h_fact[0]) > 1e-12 * abs(h) or not (h_fact[0] == h_fact[0]):
            if not hht_factor(T, w, sv, q, v, qdd, lam, sig, u, alpha, beta, gamma, h, stiffness):
                stats[4] = 2.0
                stats[5] = times[k + 1]
                return k
            h_fact[0] = h
            stats[2] += 1
        ratio = h / hprev[0] if hprev[0] > 0.0 else 0.0
        cqdd_q = (1.0 + alpha) * beta * h * h
        cqdd_v = (1.0 + alpha) * gamma * h
        scale_c = 1.0 / cqdd_q
        attempt = 0
        converged = False
        while attempt < 2 and not converged:
            if attempt == 1:
                ratio = 0.0
            for i in range(n):
                qdd[i] = qddn[i] + ratio * (qddn[i] - qdd_prev[i])
                q[i] = qpred[i] + cqdd_q * qdd[i]
                v[i] = vpred[i] + cqdd_v * qdd[i]
            for i in range(m):
                lam[i] = ln[i] + ratio * (ln[i] - lprev[i])
            it = 0
            while True:
                hht_residual(T, w, q, v, qdd, lam, sig, u, res, cres)
                rmax = 0.0
                for i in range(n):
                    rmax = max(rmax, abs(res[i]))
                cmax = 0.0
                for i in range(m):
                    cmax = max(cmax, abs(cres[i]))
                if rmax <= ftol and cmax <= ctol:
                    converged = True
                    break
                if it >= max_iter:
                    break
                hht_solve(T, sv, res, cres, scale_c, dx)
                for i in range(n):
                    qdd[i] += dx[i]
                    q[i] = qpred[i] + cqdd_q * qdd[i]
                    v[i] = vpred[i] + cqdd_v * qdd[i]
                for i in range(m):
                    lam[i] += dx[n + i]
                it += 1
                stats[1] += 1
            if converged and it <= refactor_iter:
                break
            # slow or failed: rebuild the matrix at the current iterate (retry the step if failed)
            if not hht_factor(T, w, sv, q, v, qdd, lam, sig, u, alpha, beta, gamma, h, stiffness):
                stats[4] = 2.0
                stats[5] = times[k + 1]
                return k
            h_fact[0] = h
            stats[2] += 1
            if converged:
                # keep the workspace evaluated at the accepted iterate (joint forces for the history)
                hht_residual(T, w, q, v, qdd, lam, sig, u, res, cres)
                break
            attempt += 1
        if not converged:
            stats[4] = 1.0
            stats[5] = times[k + 1]
            stats[6] = max(rmax / ftol, cmax / ctol)
            for i in range(n):
                q[i] = qn[i]
                v[i] = vn[i]
                acc[i] = an[i]
                qdd[i] = qddn[i]
            for i in range(m):
                lam[i] = ln[i]
            return k
        if project:
            project_velocities(T, w, sv, q, v, sig, scale_c, cres, dx, cqv)
        for i in range(n):
            acc[i] = (1.0 + alpha) * qdd[i] - alpha * qddn[i]
            qdd_prev[i] = qddn[i]
        for i in range(m):
            lprev[i] = ln[i]
        hprev[0] = h
        stats[0] += 1
        stats[3] = max(stats[3], cmax)
        for i in range(n):
            hist_q[k, i] = q[i]
            hist_v[k, i] = v[i]
            hist_a[k, i] = qdd[i]
        for i in range(m):
            hist_l[k, i] = lam[i]
        for i in range(w.jforce.shape[0]):
            hist_jf[k, i] = w.jforce[i]
    return nsteps


# ----------------------------------------------------------------------------------------------
# outputs along a history

@jit
def outputs(T, w, hq, hv, ha, sigs, u, hl, joint_prims, joint_body, joint_point, joint_frame, body_out, joint_out,
            coord_out):
    """The signals of a state history, one time series per row (contiguous in time).

    ``body_out[b, :, k]``: x, y, z, vx, vy, vz, rx, ry, rz (fixed-axis XYZ, not unwrapped),
    ax, ay, az, wx, wy, wz, dwx, dwy, dwz of body b at step k (global).
    ``joint_out[J, :, k]``: the reaction force and moment (about the joint point) of joint J on its
    second body, global (0:6), and in the joint frame fixed in that body (6:12);
    the reaction is ``-Phi_(r2, pi2)^T lambda_J`` over the joint's primitives
    ``joint_prims[J] = (first, last)``; ``joint_body[J]`` is the second body (``nb``: ground),
    ``joint_point[J]`` the joint point and ``joint_frame[J]`` the joint frame in its frame.
    ``coord_out[c, k]``: joint coordinate c (angles in (-pi, pi])."""
    nb = T.mass.shape[0]
    for k in range(hq.shape[0]):
        evaluate(T, w, hq[k], hv[k], sigs[k], u, False)
        for b in range(nb):
            o = 7 * b
            for c in range(3):
                body_out[b, c, k] = hq[k, o + c]
                body_out[b, 3 + c, k] = hv[k, o + c]
                body_out[b, 9 + c, k] = ha[k, o + c]
                body_out[b, 12 + c, k] = w.W[b, c]
                body_out[b, 15 + c, k] = (w.Ep[b, c, 0] * ha[k, o + 3] + w.Ep[b, c, 1] * ha[k, o + 4]
                                          + w.Ep[b, c, 2] * ha[k, o + 5] + w.Ep[b, c, 3] * ha[k, o + 6])
            a20 = w.A[b, 2, 0]
            if a20 > 1.0:
                a20 = 1.0
            elif a20 < -1.0:
                a20 = -1.0
            body_out[b, 6, k] = math.atan2(w.A[b, 2, 1], w.A[b, 2, 2])
            body_out[b, 7, k] = math.asin(-a20)
            body_out[b, 8, k] = math.atan2(w.A[b, 1, 0], w.A[b, 0, 0])
        for J in range(joint_prims.shape[0]):
            b = joint_body[J]
            fx = 0.0
            fy = 0.0
            fz = 0.0
            tx = 0.0
            ty = 0.0
            tz = 0.0
            for kk in range(joint_prims[J, 0], joint_prims[J, 1]):
                row = T.prow[kk]
                nrow = 3 if T.pk[kk] == SPHERE else 1
                base = 6 if T.pj[kk] == b else 0
                for rr in range(nrow):
                    l = hl[k, row + rr]
                    fx -= w.jac[row + rr, base] * l
                    fy -= w.jac[row + rr, base + 1] * l
                    fz -= w.jac[row + rr, base + 2] * l
                    tx -= w.jac[row + rr, base + 3] * l
                    ty -= w.jac[row + rr, base + 4] * l
                    tz -= w.jac[row + rr, base + 5] * l
            ax = w.A[b, 0, 0] * joint_point[J, 0] + w.A[b, 0, 1] * joint_point[J, 1] + w.A[b, 0, 2] * joint_point[J, 2]
            ay = w.A[b, 1, 0] * joint_point[J, 0] + w.A[b, 1, 1] * joint_point[J, 1] + w.A[b, 1, 2] * joint_point[J, 2]
            az = w.A[b, 2, 0] * joint_point[J, 0] + w.A[b, 2, 1] * joint_point[J, 1] + w.A[b, 2, 2] * joint_point[J, 2]
            mx, my, mz = _c3(ax, ay, az, fx, fy, fz)
            mx = tx - mx
            my = ty - my
            mz = tz - mz
            joint_out[J, 0, k] = fx
            joint_out[J, 1, k] = fy
            joint_out[J, 2, k] = fz
            joint_out[J, 3, k] = mx
            joint_out[J, 4, k] = my
            joint_out[J, 5, k] = mz
            for c in range(3):
                # joint axis c in the global frame: A_b @ joint_frame[J][:, c]
                ex = w.A[b, 0, 0] * joint_frame[J, 0, c] + w.A[b, 0, 1] * joint_frame[J, 1, c] + w.A[b, 0, 2] * joint_frame[J, 2, c]
                ey = w.A[b, 1, 0] * joint_frame[J, 0, c] + w.A[b, 1, 1] * joint_frame[J, 1, c] + w.A[b, 1, 2] * joint_frame[J, 2, c]
                ez = w.A[b, 2, 0] * joint_frame[J, 0, c] + w.A[b, 2, 1] * joint_frame[J, 1, c] + w.A[b, 2, 2] * joint_frame[J, 2, c]
                joint_out[J, 6 + c, k] = ex * fx + ey * fy + ez * fz
                joint_out[J, 9 + c, k] = ex * mx + ey * my + ez * mz
        for c in range(T.ck.shape[0]):
            coord_out[c, k] = coordinate_value(T.ck[c], T.ci[c], T.cj[c], w.CGV, c, w.R)


# ----------------------------------------------------------------------------------------------
# index-1 accelerations (the reference path and the consistent outputs)

@jit
def accelerations(T, w, sv, q, v, sig, u, nu, kp, kd, a_out, lam_out):
    """Solve ``[[M, Phi_q^T], [Phi_q, 0]] [a; lambda] = [Q; gamma - kd (Phi_q v - nu) - kp Phi]``
    at (q, v): the index-1 equations with Baumgarte's stabilisation terms (zero on the constraint
    manifold, so the exact solution is unchanged). ``nu`` = ``-Phi_t`` per row (m). Returns False
    if the matrix is singular."""
    nb = T.mass.shape[0]
    n = 7 * nb
    mj = w.phi.shape[0]
    m = mj + nb
    evaluate(T, w, q, v, sig, u, True)
    if not factor_schur(T, w, q, sv, 1.0):
        return False
    negq = np.empty(n)
    force_residual(T, w, q, np.zeros(m), negq)  # = -Q
    phi = np.empty(m)
    all_constraints(T, w, q, phi)
    gam = np.empty(m)
    all_gamma(T, w, v, gam)
    # Phi_q v per row (joint rows from the 14-column rows, normalisation 2 p.pdot)
    rhs_c = np.empty(m)
    for r in range(mj):
        s = 0.0
        bi = sv.rows_i[r]
        bj = sv.rows_j[r]
        if bi < nb:
            for j in range(7):
                s += sv.cq[r, j] * v[7 * bi + j]
        if bj < nb:
            for j in range(7):
                s += sv.cq[r, 7 + j] * v[7 * bj + j]
        rhs_c[r] = gam[r] - kd * (s - nu[r]) - kp * phi[r]
    for b in range(nb):
        o = 7 * b + 3
        s = 2.0 * (q[o] * v[o] + q[o + 1] * v[o + 1] + q[o + 2] * v[o + 2] + q[o + 3] * v[o + 3])
        rhs_c[mj + b] = gam[mj + b] - kd * s - kp * phi[mj + b]
    # solve_schur gives dx = -H^-1 [res; c]: with res = -Q and c = -rhs_c, dx = H^-1 [Q; rhs_c]
    for r in range(m):
        rhs_c[r] = -rhs_c[r]
    dx = np.empty(n + m)
    solve_schur(T, sv, negq, rhs_c, 1.0, dx)
    for i in range(n):
        a_out[i] = dx[i]
    for i in range(m):
        lam_out[i] = dx[n + i]
    return True
