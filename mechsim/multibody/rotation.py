r"""Orientation: Euler parameters (unit quaternions), rotation matrices, fixed-axis X-Y-Z angles.

Euler parameters ``p = (e0, e1, e2, e3)``, ``e = (e1, e2, e3)``, ``|p| = 1`` (Haug 1989, ch. 6;
Nikravesh 1988, ch. 6):

.. math::

    A(p) = (e_0^2 - e^T e) I + 2 e e^T + 2 e_0 \tilde e, \qquad
    E(p) = [-e,\ \tilde e + e_0 I], \qquad G(p) = [-e,\ -\tilde e + e_0 I],

so that ``A = E G^T``, the angular velocity in the global frame is ``omega = 2 E pdot`` and in the
body frame ``omega' = 2 G pdot``; ``pdot = E^T omega / 2``. ``A`` maps body-frame vectors to the
global frame (``x = A x'``).

Fixed-axis X-Y-Z angles ``(rx, ry, rz)``: a rotation first about the fixed (global) X axis by
``rx``, then about the fixed Y axis by ``ry``, then about the fixed Z axis by ``rz``, i.e.
``A = Rz(rz) Ry(ry) Rx(rx)`` -- the orientation matrix of the Stewart-platform seed
(El-Badawy & Youssef 2013, section 2.2). ``ry`` lies in ``[-pi/2, pi/2]``; the angles are
singular (gimbal lock) at ``ry = +-pi/2``, which is why mechsim integrates Euler parameters and
only *reports* angles.
"""

from __future__ import annotations

import numpy as np


def skew(v) -> np.ndarray:
    """The cross-product matrix ``skew(v) @ w == np.cross(v, w)``."""
    x, y, z = np.asarray(v, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def matrix_from_parameters(p) -> np.ndarray:
    """Rotation matrix ``A(p / |p|)`` of Euler parameters ``p`` (shape ``(4,)`` or ``(..., 4)``)."""
    p = np.asarray(p, dtype=float)
    p = p / np.linalg.norm(p, axis=-1, keepdims=True)
    e0, e1, e2, e3 = np.moveaxis(p, -1, 0)
    a = np.empty(p.shape[:-1] + (3, 3))
    a[..., 0, 0] = e0 * e0 + e1 * e1 - e2 * e2 - e3 * e3
    a[..., 1, 1] = e0 * e0 - e1 * e1 + e2 * e2 - e3 * e3
    a[..., 2, 2] = e0 * e0 - e1 * e1 - e2 * e2 + e3 * e3
    a[..., 0, 1] = 2 * (e1 * e2 - e0 * e3)
    a[..., 1, 0] = 2 * (e1 * e2 + e0 * e3)
    a[..., 0, 2] = 2 * (e1 * e3 + e0 * e2)
    a[..., 2, 0] = 2 * (e1 * e3 - e0 * e2)
    a[..., 1, 2] = 2 * (e2 * e3 - e0 * e1)
    a[..., 2, 1] = 2 * (e2 * e3 + e0 * e1)
    return a


def parameters_from_matrix(a) -> np.ndarray:
    """Euler parameters of a rotation matrix (Shepperd's method, the branch with the largest
    pivot, so it is accurate for every rotation); ``e0 >= 0``."""
    a = np.asarray(a, dtype=float)
    trace = a[0, 0] + a[1, 1] + a[2, 2]
    pivots = np.array([trace, a[0, 0], a[1, 1], a[2, 2]])
    k = int(np.argmax(pivots))
    if k == 0:
        e0 = 0.5 * np.sqrt(1.0 + trace)
        p = np.array([e0, (a[2, 1] - a[1, 2]) / (4 * e0), (a[0, 2] - a[2, 0]) / (4 * e0), (a[1, 0] - a[0, 1]) / (4 * e0)])
    elif k == 1:
        e1 = 0.5 * np.sqrt(1.0 + 2 * a[0, 0] - trace)
        p = np.array([(a[2, 1] - a[1, 2]) / (4 * e1), e1, (a[0, 1] + a[1, 0]) / (4 * e1), (a[0, 2] + a[2, 0]) / (4 * e1)])
    elif k == 2:
        e2 = 0.5 * np.sqrt(1.0 + 2 * a[1, 1] - trace)
        p = np.array([(a[0, 2] - a[2, 0]) / (4 * e2), (a[0, 1] + a[1, 0]) / (4 * e2), e2, (a[1, 2] + a[2, 1]) / (4 * e2)])
    else:
        e3 = 0.5 * np.sqrt(1.0 + 2 * a[2, 2] - trace)
        p = np.array([(a[1, 0] - a[0, 1]) / (4 * e3), (a[0, 2] + a[2, 0]) / (4 * e3), (a[1, 2] + a[2, 1]) / (4 * e3), e3])
    if p[0] < 0:
        p = -p
    return p / np.linalg.norm(p)


def _rx(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _ry(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rz(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def matrix_from_xyz(angles) -> np.ndarray:
    """``A = Rz(rz) Ry(ry) Rx(rx)`` of fixed-axis X-Y-Z angles ``(rx, ry, rz)`` [rad]."""
    rx, ry, rz = (float(x) for x in angles)
    return _rz(rz) @ _ry(ry) @ _rx(rx)


def xyz_from_matrix(a) -> np.ndarray:
    """Fixed-axis X-Y-Z angles ``(rx, ry, rz)`` [rad] of rotation matrices ``(..., 3, 3)``.

    ``ry = asin(-A[2, 0])`` in ``[-pi/2, pi/2]``; ``rx = atan2(A[2, 1], A[2, 2])``,
    ``rz = atan2(A[1, 0], A[0, 0])`` in ``(-pi, pi]``.
    """
    a = np.asarray(a, dtype=float)
    ry = np.arcsin(np.clip(-a[..., 2, 0], -1.0, 1.0))
    rx = np.arctan2(a[..., 2, 1], a[..., 2, 2])
    rz = np.arctan2(a[..., 1, 0], a[..., 0, 0])
    return np.stack([rx, ry, rz], axis=-1)


def xyz_rate_matrix(angles) -> np.ndarray:
    """``T`` with ``omega = T @ d(rx, ry, rz)/dt`` (global angular velocity) for ``A = Rz Ry Rx``."""
    rx, ry, rz = (float(x) for x in angles)
    ez = np.array([0.0, 0.0, 1.0])
    ey = _rz(rz) @ np.array([0.0, 1.0, 0.0])
    ex = _rz(rz) @ _ry(ry) @ np.array([1.0, 0.0, 0.0])
    return np.column_stack([ex, ey, ez])


def rotation_vector_matrix(phi) -> np.ndarray:
    """``exp(skew(phi))``: rotation by ``|phi|`` about ``phi / |phi|`` (Rodrigues)."""
    phi = np.asarray(phi, dtype=float)
    angle = np.linalg.norm(phi)
    k = skew(phi)
    if angle < 1e-8:
        return np.eye(3) + k + 0.5 * k @ k
    return np.eye(3) + np.sin(angle) / angle * k + (1 - np.cos(angle)) / angle**2 * k @ k


def rotation_vector(a) -> np.ndarray:
    """``phi`` with ``exp(skew(phi)) = a`` and ``|phi| <= pi`` (the logarithm of SO(3))."""
    p = parameters_from_matrix(a)
    s = np.linalg.norm(p[1:])
    if s < 1e-12:
        return 2.0 * p[1:]
    angle = 2.0 * np.arctan2(s, p[0])
    return angle * p[1:] / s


def orthonormal_frame(axis, hint=None) -> np.ndarray:
    """A right-handed frame ``[f, g, a]`` (columns) with ``a = axis / |axis|``.

    ``f`` is ``hint`` made perpendicular to ``a`` when given, else the global axis least aligned
    with ``a`` made perpendicular; ``g = a x f``.
    """
    a = np.asarray(axis, dtype=float)
    norm = np.linalg.norm(a)
    if not np.isfinite(norm) or norm == 0:
        raise ValueError(f"axis {list(a)} has no direction")
    a = a / norm
    if hint is None:
        hint = np.eye(3)[int(np.argmin(np.abs(a)))]
    f = np.asarray(hint, dtype=float) - np.dot(hint, a) * a
    if np.linalg.norm(f) < 1e-9:
        raise ValueError(f"reference direction {list(hint)} is parallel to the axis {list(a)}")
    f = f / np.linalg.norm(f)
    return np.column_stack([f, np.cross(a, f), a])
