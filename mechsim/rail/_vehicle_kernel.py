"""Compiled right-hand side of :class:`mechsim.rail.vehicle.RailVehicle` and its RK4 loop.

Scalar code (numba when installed). Per wheelset: the creepages of both contacts from the
wheelset's rigid motion, the normal forces from its vertical and roll balance, Kalker's linear
creep forces with the coefficients scaled to the normal force, the Shen-Hedrick-Elkins
saturation. Frames: track frame ``x`` forward, ``y`` left, ``z`` up; each contact has the normal
``n`` of the force on the wheel, ``n = (0, -sin g, cos g)`` left and ``(0, sin g, cos g)`` right,
and Kalker's right-handed contact frame ``(e_x, t, n)`` with ``t = n x e_x``: ``(0, cos g, sin g)``
on the left, ``(0, cos g, -sin g)`` on the right (both lean to the left, so ``T_y`` is the force
along it).

Track (curving): curvature ``kappa(s)`` (1/m, positive: curving to the left) and cant ``c(s)``
(rad, the roll of the track plane, positive lifting the left rail) are piecewise linear in the
distance ``s``; body ``b`` at ``x_b`` ahead of the vehicle centre is at ``s = V t + x_b``. In
the frame that follows the track each body feels per unit mass ``f_y = -g sin c - V^2 kappa cos c``,
``f_z = -g cos c + V^2 kappa sin c`` (gravity and the frame's centripetal acceleration; the
straight-track weight is carried by the static state) and the yaw moment ``-I_z V^2 kappa'``;
the contact points move with the frame (forward speed ``V (1 - kappa y)``, yaw rate
``psi' + V kappa``).

Contact row (``CONTACT_COLUMNS``): z (relative to y = 0), roll, dz/dy, droll/dy, rolling radius,
contact angle, contact point y (track frame), contact point z (relative to the axle height at
y = 0) for left and right, then f11, f22, f23, f33 left and right at the reference load.
"""

from __future__ import annotations

import math

import numpy as np

from ..solvers._jit import jit

CONTACT_COLUMNS = 20
# per wheel: normal force, lateral (Y) and vertical (Q) force of the rail on the wheel (track
# frame), creep forces along e_x and t, creepages xi and eta, wear number T gamma
OUT_FIELDS = ("normal_force", "lateral_force", "vertical_force", "creep_longitudinal", "creep_lateral",
              "creepage_longitudinal", "creepage_lateral", "wear_number")
N_SIDE = len(OUT_FIELDS)
N_OUT = 2 * N_SIDE
GRAVITY = 9.81


@jit
def cone_row(y, lam, r0, e, eps, sig, gamma0, f, row):
    """Contact row of conical wheels on knife-edge rails (see ConicalContact)."""
    roll = sig / e * y
    rl, rr = r0 + lam * y, r0 - lam * y
    cp, sp = math.cos(roll), math.sin(roll)
    row[0] = 0.0
    row[1] = roll
    row[2] = 0.0
    row[3] = sig / e
    row[4] = rl
    row[5] = rr
    row[6] = gamma0 + eps / e * y
    row[7] = gamma0 - eps / e * y
    row[8] = y + e * cp + rl * sp
    row[9] = y - e * cp + rr * sp
    row[10] = e * sp - rl * cp
    row[11] = -e * sp - rr * cp
    for k in range(4):
        row[12 + k] = f[k]
        row[16 + k] = f[k]


@jit
def table_row(grid, values, y, row):
    """Linear interpolation of the contact table (rows at ``grid``), ends held."""
    n = grid.shape[0]
    if y <= grid[0]:
        lo, w = 0, 0.0
    elif y >= grid[n - 1]:
        lo, w = n - 2, 1.0
    else:
        lo, hi = 0, n - 1
        while hi - lo > 1:
            mid = (lo + hi) >> 1
            if grid[mid] <= y:
                lo = mid
            else:
                hi = mid
        w = (y - grid[lo]) / (grid[lo + 1] - grid[lo])
    for j in range(values.shape[1]):
        row[j] = values[lo, j] + w * (values[lo + 1, j] - values[lo, j])


@jit
def track_at(track, s):
    """(curvature, its slope d kappa/ds, cant) at distance ``s`` of a (n, 3) table of rows
    (s, kappa, cant), linear between rows, ends held; an empty table is straight track."""
    n = track.shape[0]
    if n == 0:
        return 0.0, 0.0, 0.0
    if s <= track[0, 0]:
        return track[0, 1], 0.0, track[0, 2]
    if s >= track[n - 1, 0]:
        return track[n - 1, 1], 0.0, track[n - 1, 2]
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if track[mid, 0] <= s:
            lo = mid
        else:
            hi = mid
    ds = track[lo + 1, 0] - track[lo, 0]
    w = (s - track[lo, 0]) / ds
    slope = (track[lo + 1, 1] - track[lo, 1]) / ds
    return track[lo, 1] + w * (track[lo + 1, 1] - track[lo, 1]), slope, track[lo, 2] + w * (track[lo + 1, 2] - track[lo, 2])


@jit
def wheelset_forces(speed, kappa, r0, spin_inertia, weight, side_force, n_ref, mu, saturate, y, psi, yd, psid,
                    cv, susp_z, susp_roll, out):
    """Lateral force and yaw moment of both contacts on the wheelset; ``out`` gets per side the
    OUT_FIELDS. ``weight``: the load the rails carry besides the suspension (m f_z, N, down
    positive); ``side_force`` is not used here (added by the caller)."""
    z, roll, dz, droll = cv[0], cv[1], cv[2], cv[3]
    omega_roll = speed / r0
    cphi, sphi = math.cos(roll), math.sin(roll)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    wx = -omega_roll * spsi * cphi + droll * yd
    wy = omega_roll * cpsi * cphi
    wz = omega_roll * sphi + psid + speed * kappa
    vx, vy, vz = speed * (1.0 - kappa * y), yd, dz * yd
    gyro_roll = spin_inertia * omega_roll * psid
    arm = np.empty((2, 3))
    nrm = np.empty((2, 2))
    tng = np.empty((2, 2))
    crp = np.empty((2, 3))
    for s in range(2):
        sign = 1.0 if s == 0 else -1.0
        sg, cg = math.sin(cv[6 + s]), math.cos(cv[6 + s])
        ny, nz = -sign * sg, cg
        ty, tz = cg, sign * sg
        arm_y0 = cv[8 + s] - y
        ax, ay, az = -spsi * arm_y0, cpsi * arm_y0, cv[10 + s] - z
        rx = vx + wy * az - wz * ay
        ry = vy + wz * ax - wx * az
        rz = vz + wx * ay - wy * ax
        arm[s, 0], arm[s, 1], arm[s, 2] = ax, ay, az
        nrm[s, 0], nrm[s, 1] = ny, nz
        tng[s, 0], tng[s, 1] = ty, tz
        crp[s, 0] = rx / speed
        crp[s, 1] = (ry * ty + rz * tz) / speed
        crp[s, 2] = (wy * ny + wz * nz) / speed
    tx = np.zeros(2)
    tl = np.zeros(2)
    ms = np.zeros(2)
    normal = np.zeros(2)
    a11 = nrm[0, 1]
    a12 = nrm[1, 1]
    a21 = arm[0, 1] * nrm[0, 1] - arm[0, 2] * nrm[0, 0]
    a22 = arm[1, 1] * nrm[1, 1] - arm[1, 2] * nrm[1, 0]
    det = a11 * a22 - a12 * a21
    for _ in range(2):  # normal forces with the creep forces of the previous pass
        b1 = weight - susp_z
        b2 = -susp_roll - gyro_roll
        for s in range(2):
            cy_, cz_ = tl[s] * tng[s, 0], tl[s] * tng[s, 1]
            b1 -= cz_
            b2 -= arm[s, 1] * cz_ - arm[s, 2] * cy_  # the spin moment about n has no x component
        normal[0] = (b1 * a22 - a12 * b2) / det
        normal[1] = (a11 * b2 - a21 * b1) / det
        for s in range(2):
            n_s = normal[s] if normal[s] > 0.0 else 0.0
            q = (n_s / n_ref) ** (1.0 / 3.0)
            f11 = cv[12 + 4 * s] * q * q
            f22 = cv[13 + 4 * s] * q * q
            f23 = cv[14 + 4 * s] * q * q * q
            f33 = cv[15 + 4 * s] * q * q * q * q
            xi, eta, spin = crp[s, 0], crp[s, 1], crp[s, 2]
            t_x = -f11 * xi
            t_y = -f22 * eta - f23 * spin
            m_z = f23 * eta - f33 * spin
            if saturate:
                limit = mu * n_s
                total = math.sqrt(t_x * t_x + t_y * t_y)
                if limit <= 0.0:
                    scale = 0.0
                elif total > 0.0:
                    u = total / limit
                    scale = 1.0 - u / 3.0 + u * u / 27.0 if u < 3.0 else 1.0 / u
                else:
                    scale = 1.0
                t_x *= scale
                t_y *= scale
                m_z *= scale
            tx[s] = t_x
            tl[s] = t_y
            ms[s] = m_z
    fy_total = 0.0
    mz_total = 0.0
    for s in range(2):
        ny, nz = nrm[s, 0], nrm[s, 1]
        ty, tz = tng[s, 0], tng[s, 1]
        fy = normal[s] * ny + tl[s] * ty
        fz = normal[s] * nz + tl[s] * tz
        fy_total += fy
        mz_total += arm[s, 0] * fy - arm[s, 1] * tx[s] + ms[s] * nz
        k = N_SIDE * s
        out[k] = normal[s]
        out[k + 1] = fy
        out[k + 2] = fz
        out[k + 3] = tx[s]
        out[k + 4] = tl[s]
        out[k + 5] = crp[s, 0]
        out[k + 6] = crp[s, 1]
        out[k + 7] = -(tx[s] * crp[s, 0] + tl[s] * crp[s, 1] + ms[s] * crp[s, 2])
    mz_total -= spin_inertia * omega_roll * droll * yd
    return fy_total, mz_total


@jit
def vehicle_rhs(t, x, dx, outputs, speed, saturate, mu, body_index, kmat, cmat, f0, minv, body_x, body_mass, body_izz,
                wheelsets, wheel_mass, spin_inertia, r0, n_ref, contact_kind, cone, grid, values, maxwell_rows,
                maxwell_k, maxwell_c, bump_rows, bump_gap, bump_k, track):
    """``dx = f(t, x)`` of the whole vehicle (module notes); ``outputs`` gets N_OUT per wheelset.

    The suspension acts on the extended coordinates ``e = [q, (z, roll) of each wheelset]``:
    ``kmat``, ``cmat``, ``f0`` are the suspension's stiffness, damping and static forces in them;
    ``body_index[b]`` holds the indices in ``e`` of body ``b``'s y, z and yaw (-1: none)."""
    nw = wheelsets.shape[0]
    n = minv.shape[0]
    ne = n + 2 * nw
    e = np.empty(ne)
    ed = np.empty(ne)
    for j in range(n):
        e[j] = x[j]
        ed[j] = x[n + j]
    rows = np.empty((nw, CONTACT_COLUMNS))
    for i in range(nw):
        y = x[wheelsets[i, 0]]
        if contact_kind == 0:
            cone_row(y, cone[0], cone[1], cone[2], cone[3], cone[4], cone[5], cone[6:10], rows[i])
        else:
            table_row(grid, values, y, rows[i])
        yd = x[n + wheelsets[i, 0]]
        e[n + 2 * i] = rows[i, 0]
        e[n + 2 * i + 1] = rows[i, 1]
        ed[n + 2 * i] = rows[i, 2] * yd
        ed[n + 2 * i + 1] = rows[i, 3] * yd
    force = f0 - kmat @ e - cmat @ ed
    for k in range(maxwell_k.shape[0]):
        d = 0.0
        for j in range(ne):
            d += maxwell_rows[k, j] * e[j]
        f = maxwell_k[k] * (d - x[2 * n + k])
        dx[2 * n + k] = f / maxwell_c[k]
        for j in range(ne):
            force[j] -= f * maxwell_rows[k, j]
    for k in range(bump_k.shape[0]):
        d = 0.0
        for j in range(ne):
            d += bump_rows[k, j] * e[j]
        excess = abs(d) - bump_gap[k]
        if excess > 0.0:
            f = bump_k[k] * excess * (1.0 if d > 0 else -1.0)
            for j in range(ne):
                force[j] -= f * bump_rows[k, j]
    # track: body forces of the curve and cant (per body, at its own place along the track)
    nb = body_mass.shape[0]
    kappa_b = np.zeros(nb)
    if track.shape[0] > 0:
        for b in range(nb):
            kappa, slope, cant = track_at(track, speed * t + body_x[b])
            kappa_b[b] = kappa
            fy = -GRAVITY * math.sin(cant) - speed * speed * kappa * math.cos(cant)
            fz = -GRAVITY * math.cos(cant) + speed * speed * kappa * math.sin(cant) + GRAVITY
            if body_index[b, 0] >= 0:
                force[body_index[b, 0]] += body_mass[b] * fy
            if body_index[b, 1] >= 0:
                force[body_index[b, 1]] += body_mass[b] * fz
            if body_index[b, 2] >= 0:
                force[body_index[b, 2]] -= body_izz[b] * speed * speed * slope
    for i in range(nw):
        jy, jpsi, b = wheelsets[i, 0], wheelsets[i, 1], wheelsets[i, 2]
        fy, mz = wheelset_forces(speed, kappa_b[b], r0, spin_inertia[i], wheel_mass[i] * GRAVITY, 0.0, n_ref, mu,
                                 saturate, x[jy], x[jpsi], x[n + jy], x[n + jpsi], rows[i], force[n + 2 * i],
                                 force[n + 2 * i + 1], outputs[i * N_OUT:(i + 1) * N_OUT])
        force[jy] += fy
        force[jpsi] += mz
    for j in range(n):
        dx[j] = x[n + j]
        dx[n + j] = minv[j] * force[j]


@jit
def rk4_loop(x0, steps, dt, every, rec_x, rec_out, speed, saturate, mu, body_index, kmat, cmat, f0, minv, body_x, body_mass,
             body_izz, wheelsets, wheel_mass, spin_inertia, r0, n_ref, contact_kind, cone, grid, values, maxwell_rows,
             maxwell_k, maxwell_c, bump_rows, bump_gap, bump_k, track):
    """Classical RK4 over ``steps`` steps of ``dt``; every ``every`` steps the state and the
    outputs are written to the next row of ``rec_x``, ``rec_out`` (row 0: the start). Returns
    the number of rows written (fewer when the state stopped being finite)."""
    m = x0.shape[0]
    x = x0.copy()
    k1 = np.empty(m)
    k2 = np.empty(m)
    k3 = np.empty(m)
    k4 = np.empty(m)
    tmp = np.empty(m)
    out = np.empty(rec_out.shape[1])
    vehicle_rhs(0.0, x, k1, out, speed, saturate, mu, body_index, kmat, cmat, f0, minv, body_x, body_mass, body_izz,
                wheelsets, wheel_mass, spin_inertia, r0, n_ref, contact_kind, cone, grid, values, maxwell_rows,
                maxwell_k, maxwell_c, bump_rows, bump_gap, bump_k, track)
    rec_x[0] = x
    rec_out[0] = out
    row = 1
    for step in range(1, steps + 1):
        t = (step - 1) * dt
        vehicle_rhs(t, x, k1, out, speed, saturate, mu, body_index, kmat, cmat, f0, minv, body_x, body_mass, body_izz,
                    wheelsets, wheel_mass, spin_inertia, r0, n_ref, contact_kind, cone, grid, values, maxwell_rows,
                    maxwell_k, maxwell_c, bump_rows, bump_gap, bump_k, track)
        for i in range(m):
            tmp[i] = x[i] + 0.5 * dt * k1[i]
        vehicle_rhs(t + 0.5 * dt, tmp, k2, out, speed, saturate, mu, body_index, kmat, cmat, f0, minv, body_x, body_mass,
                    body_izz, wheelsets, wheel_mass, spin_inertia, r0, n_ref, contact_kind, cone, grid, values,
                    maxwell_rows, maxwell_k, maxwell_c, bump_rows, bump_gap, bump_k, track)
        for i in range(m):
            tmp[i] = x[i] + 0.5 * dt * k2[i]
        vehicle_rhs(t + 0.5 * dt, tmp, k3, out, speed, saturate, mu, body_index, kmat, cmat, f0, minv, body_x, body_mass,
                    body_izz, wheelsets, wheel_mass, spin_inertia, r0, n_ref, contact_kind, cone, grid, values,
                    maxwell_rows, maxwell_k, maxwell_c, bump_rows, bump_gap, bump_k, track)
        for i in range(m):
            tmp[i] = x[i] + dt * k3[i]
        vehicle_rhs(t + dt, tmp, k4, out, speed, saturate, mu, body_index, kmat, cmat, f0, minv, body_x, body_mass, body_izz,
                    wheelsets, wheel_mass, spin_inertia, r0, n_ref, contact_kind, cone, grid, values, maxwell_rows,
                    maxwell_k, maxwell_c, bump_rows, bump_gap, bump_k, track)
        finite = True
        for i in range(m):
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            if not math.isfinite(x[i]):
                finite = False
        if not finite:
            return row
        if step % every == 0:
            vehicle_rhs(t + dt, x, k1, out, speed, saturate, mu, body_index, kmat, cmat, f0, minv, body_x, body_mass,
                        body_izz, wheelsets, wheel_mass, spin_inertia, r0, n_ref, contact_kind, cone, grid, values,
                        maxwell_rows, maxwell_k, maxwell_c, bump_rows, bump_gap, bump_k, track)
            rec_x[row] = x
            rec_out[row] = out
            row += 1
    return row
