"""Compiled wheel/rail forces of one wheelset of :class:`mechsim.rail.vehicle.RailVehicle`.

Scalar code (numba when installed): the creepages of both contacts from the wheelset's rigid
motion, the normal forces from its vertical and roll balance, Kalker's linear creep forces with
the coefficients scaled to the normal force, the Shen-Hedrick-Elkins saturation. Frames: track
frame ``x`` forward, ``y`` left, ``z`` up; each contact has the normal ``n`` of the force on the
wheel, ``n = (0, -sin g, cos g)`` left and ``(0, sin g, cos g)`` right, and Kalker's
right-handed contact frame ``(e_x, t, n)`` with ``t = n x e_x``: ``(0, cos g, sin g)`` on the left,
``(0, cos g, -sin g)`` on the right (both lean to the left, so ``T_y`` is the force along it).
"""

from __future__ import annotations

import math

from ..solvers._jit import jit

# entries of the output row of one wheelset
OUT_FIELDS = ("normal_force", "lateral_force", "creep_longitudinal", "creep_lateral", "creepage_longitudinal",
              "creepage_lateral")
N_OUT = 2 * len(OUT_FIELDS)


@jit
def wheelset_forces(speed, r0, spin_inertia, weight, n_ref, mu, saturate, y, psi, yd, psid, z, roll, dz, droll,
                    radius, angle, point_y, point_z, f, susp_z, susp_roll, out):
    """Lateral force and yaw moment of both contacts on the wheelset (returned); ``out`` gets
    per side (left, right): normal force, track-frame lateral force of the rail on the wheel,
    creep forces along ``e_x`` and ``t``, creepages ``xi`` and ``eta``."""
    omega_roll = speed / r0
    cphi, sphi = math.cos(roll), math.sin(roll)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    # angular velocity: rolling about the axle, roll and yaw rates
    wx = -omega_roll * spsi * cphi + droll * yd
    wy = omega_roll * cpsi * cphi
    wz = omega_roll * sphi + psid
    vx, vy, vz = speed, yd, dz * yd
    gyro_roll = spin_inertia * omega_roll * psid
    fy_total = 0.0
    mz_total = 0.0
    # per side: arm (ax, ay, az), normal (0, ny, nz), tangent (0, ty, tz), creepages
    arm = [(0.0, 0.0, 0.0), (0.0, 0.0, 0.0)]
    nrm = [(0.0, 0.0), (0.0, 0.0)]
    tng = [(0.0, 0.0), (0.0, 0.0)]
    crp = [(0.0, 0.0, 0.0), (0.0, 0.0, 0.0)]
    for s in range(2):
        sign = 1.0 if s == 0 else -1.0
        sg, cg = math.sin(angle[s]), math.cos(angle[s])
        ny, nz = -sign * sg, cg
        ty, tz = cg, sign * sg
        arm_y0 = point_y[s] - y
        ax, ay, az = -spsi * arm_y0, cpsi * arm_y0, point_z[s] - z
        # slip velocity of the wheel point: v + w x arm
        rx = vx + wy * az - wz * ay
        ry = vy + wz * ax - wx * az
        rz = vz + wx * ay - wy * ax
        xi = rx / speed
        eta = (ry * ty + rz * tz) / speed
        spin = (wy * ny + wz * nz) / speed
        arm[s] = (ax, ay, az)
        nrm[s] = (ny, nz)
        tng[s] = (ty, tz)
        crp[s] = (xi, eta, spin)
    tx = [0.0, 0.0]
    tl = [0.0, 0.0]
    ms = [0.0, 0.0]
    normal = [0.0, 0.0]
    for _ in range(2):  # normal forces with the creep forces of the previous pass
        # vertical balance and roll balance about the axle centre
        b1 = weight - susp_z
        b2 = -susp_roll - gyro_roll
        a11 = nrm[0][1]
        a12 = nrm[1][1]
        a21 = arm[0][1] * nrm[0][1] - arm[0][2] * nrm[0][0]
        a22 = arm[1][1] * nrm[1][1] - arm[1][2] * nrm[1][0]
        for s in range(2):
            ax, ay, az = arm[s]
            cy_, cz_ = tl[s] * tng[s][0], tl[s] * tng[s][1]
            b1 -= cz_
            b2 -= ay * cz_ - az * cy_  # the spin moment about n has no x component
        det = a11 * a22 - a12 * a21
        normal[0] = (b1 * a22 - a12 * b2) / det
        normal[1] = (a11 * b2 - a21 * b1) / det
        for s in range(2):
            n_s = normal[s] if normal[s] > 0.0 else 0.0
            q = (n_s / n_ref) ** (1.0 / 3.0)
            f11 = f[s, 0] * q * q
            f22 = f[s, 1] * q * q
            f23 = f[s, 2] * q * q * q
            f33 = f[s, 3] * q * q * q * q
            xi, eta, spin = crp[s]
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
    for s in range(2):
        ax, ay, az = arm[s]
        ny, nz = nrm[s]
        ty, tz = tng[s]
        fx = tx[s]
        fy = normal[s] * ny + tl[s] * ty
        fz = normal[s] * nz + tl[s] * tz
        fy_total += fy
        mz_total += ax * fy - ay * fx + ms[s] * nz
        k = 6 * s
        out[k] = normal[s]
        out[k + 1] = fy
        out[k + 2] = tx[s]
        out[k + 3] = tl[s]
        out[k + 4] = crp[s][0]
        out[k + 5] = crp[s][1]
    mz_total -= spin_inertia * omega_roll * droll * yd
    return fy_total, mz_total
