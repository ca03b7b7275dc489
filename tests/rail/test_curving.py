"""Curving of the rail vehicle: closed forms and Newton.

* A conical wheelset's pure-rolling offset in a curve, y = r0 e / (lambda R) (Wickens 2003, sec.
  5.2): the equilibrium of the vehicle code's right-hand side on a constant curve.
* The Manchester vehicle in steady curving: the rail forces on all wheels carry the lateral force
  the curve asks of the whole vehicle, sum Y = M (V^2/R cos c - g sin c) (Newton).
"""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import fsolve

from mechsim.rail.curving import curving_run
from mechsim.rail.manchester import manchester_vehicle1
from mechsim.rail.tables import read_contact_table, table_columns
from mechsim.rail.vehicle import ConicalContact, TableContact, Track, single_wheelset

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("lam, radius", [(0.2, 1000.0), (0.1, 3000.0)])
def test_pure_rolling_offset_of_a_conical_wheelset_in_a_curve(lam, radius):
    contact = ConicalContact(lam, 0.46, 0.75, (8.8e6, 8.4e6, 0.0, 0.0), 5e4, contact_angle_parameter=0.0,
                             roll_parameter=0.0, contact_angle=0.0)
    free = single_wheelset(contact, mass=1813, yaw_inertia=1120, speed=2.0, load=1e5)
    v = free.at_speed(2.0, track=Track(np.array([[-1e9, 1 / radius, 0.0], [1e9, 1 / radius, 0.0]])))

    def accelerations(q):
        x = np.concatenate([q, np.zeros(2)])
        return v.rhs(0.0, x)[2:] * np.array([1.0, 1e-3])

    y, psi = fsolve(accelerations, [1e-3, 0.0], xtol=1e-13)
    assert np.max(np.abs(accelerations([y, psi]))) < 1e-9
    # outwards: to the right (negative y) in a left curve
    np.testing.assert_allclose(y, -0.46 * 0.75 / (lam * radius), rtol=2e-3)


@pytest.mark.slow
def test_manchester_steady_curving_lateral_force_balance():
    """R = 1200 m, cant 40/1435, 30 m/s, rails 1:40, mu = 0.2: sum Y within 1 % of Newton's
    M (V^2/R cos c - g sin c) = 21.19 kN, wheelsets displaced outwards, Y/Q small."""
    table = read_contact_table(ROOT / "cases" / "data" / "rail" / "s1002_uic60_140_table.csv",
                               {c: c for c in table_columns()}, length_unit="m", reference_load=54546.0525)
    v = manchester_vehicle1(TableContact(table), friction=0.2)
    run = curving_run(v, name="r1200", radius=1200.0, cant=40 / 1435, speed=30.0, transition=50.0)
    total = 32000 + 2 * 2615 + 4 * 1813
    c = 40 / 1435
    demand = total * (30.0**2 / 1200.0 * math.cos(c) - 9.81 * math.sin(c))
    np.testing.assert_allclose(run.steady["sum_y_expected_n"], demand, rtol=1e-12)
    np.testing.assert_allclose(run.steady["sum_y_n"], demand, rtol=1e-2)
    assert all(y < 0 for y in run.steady["wheelset_lateral_m"])  # a left curve: outwards is to the right
    assert run.steady["max_y_over_q"] < 0.8
    assert not run.notes
