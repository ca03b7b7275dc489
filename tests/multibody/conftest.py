"""Shared systems of the multibody tests: the double pendulum of Chrono's HHT validation and the seed's platform."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mechsim.multibody import Body, MultibodySystem, Revolute
from mechsim.multibody.rotation import matrix_from_parameters
from mechsim.multibody.stewart import seed_platform, seed_strokes


def double_pendulum(gravity=(0.0, -10.0, 0.0)) -> MultibodySystem:
    """Chrono's validation case (refdata/multibody/chrono_hht_algorithm_notes.md): two unit links
    (m = l = J = 1), horizontal along +x at rest, revolute joints at (0, 0, 0) and (1, 0, 0)."""
    return MultibodySystem(
        bodies=[Body("link1", 1.0, [1, 1, 1], position=[0.5, 0, 0]), Body("link2", 1.0, [1, 1, 1], position=[1.5, 0, 0])],
        joints=[Revolute("shoulder", "ground", "link1", [0, 0, 0], axis=[0, 0, 1]),
                Revolute("elbow", "link1", "link2", [1, 0, 0], axis=[0, 0, 1])],
        gravity=gravity, name="double_pendulum")


def double_pendulum_ode(t_end, t_eval, g=10.0):
    """The same pendulum in its two absolute angles (Lagrange's equations written out by hand,
    solved by solve_ivp): an independent formulation. Returns x, y, vx, vy of link 2's centre."""
    from scipy.integrate import solve_ivp

    m1 = m2 = l1 = 1.0
    c1 = c2 = 0.5
    i1 = i2 = 1.0

    def rhs(t, y):
        t1, t2, w1, w2 = y
        s, c = math.sin(t1 - t2), math.cos(t1 - t2)
        mass = np.array([[m1 * c1**2 + i1 + m2 * l1**2, m2 * l1 * c2 * c], [m2 * l1 * c2 * c, m2 * c2**2 + i2]])
        force = -np.array([m2 * l1 * c2 * s * w2**2 + g * (m1 * c1 + m2 * l1) * math.cos(t1),
                           -m2 * l1 * c2 * s * w1**2 + g * m2 * c2 * math.cos(t2)])
        return [w1, w2, *np.linalg.solve(mass, force)]

    sol = solve_ivp(rhs, (0, t_end), [0, 0, 0, 0], method="DOP853", rtol=1e-12, atol=1e-13, t_eval=t_eval)
    t1, t2, w1, w2 = sol.y
    x = l1 * np.cos(t1) + c2 * np.cos(t2)
    y = l1 * np.sin(t1) + c2 * np.sin(t2)
    vx = -l1 * np.sin(t1) * w1 - c2 * np.sin(t2) * w2
    vy = l1 * np.cos(t1) * w1 + c2 * np.cos(t2) * w2
    return x, y, vx, vy


def energy(model, result) -> np.ndarray:
    """Kinetic plus gravitational potential energy along a result [J]."""
    T = model.tables
    total = np.zeros(result.time.size)
    for b, name in enumerate(model.body_names):
        v = np.column_stack([result[f"{name}:v{a}"] for a in "xyz"])
        w = np.column_stack([result[f"{name}:w{a}"] for a in "xyz"])
        x = np.column_stack([result[f"{name}:{a}"] for a in "xyz"])
        rot = matrix_from_parameters(result.q[:, 7 * b + 3: 7 * b + 7])
        jw = np.einsum("kij,jl,kml,km->ki", rot, T.jbody[b], rot, w)
        total += 0.5 * T.mass[b] * np.sum(v * v, axis=1) + 0.5 * np.sum(w * jw, axis=1) - T.mass[b] * x @ T.gravity
    return total


@pytest.fixture(scope="session")
def platform():
    return seed_platform()


@pytest.fixture(scope="session")
def platform_model(platform):
    return platform.system(seed_strokes()).assemble()
