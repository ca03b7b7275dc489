"""Rail vehicle (mechsim.rail.vehicle, .stability): closed forms and independent models.

* Klingel: a free conical wheelset's kinematic oscillation has the wavelength 2 pi sqrt(r0 e / lambda);
  simulated here by the vehicle code (time domain, zero crossings).
* A single suspended wheelset (lateral and yaw springs, linear creep, level contact planes): the
  vehicle code's linear critical speed against that of the 4-state model written out here.
* The Manchester vehicle: its parameters against the copied source file; its linear critical speed
  compared with seed 004's 71 m/s (Simulink) / 73 m/s (Adams Rail) -- see test docstring.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from mechsim.rail.manchester import PARAMETERS, manchester_vehicle1
from mechsim.rail.stability import linear_stability, simulate_vehicle
from mechsim.rail.tables import read_contact_table, table_columns
from mechsim.rail.vehicle import ConicalContact, TableContact, single_wheelset

ROOT = Path(__file__).resolve().parents[2]
R0, E = 0.46, 0.75
MASS, YAW_INERTIA = 1813.0, 1120.0
F11, F22 = 8.8e6, 8.4e6
LOAD = 1.0e5  # N on the rails (two wheels)


@pytest.mark.slow
def test_klingel_wavelength_of_a_free_conical_wheelset_simulated():
    """Free wheelset at 5 m/s, lambda = 0.2: the lateral zero crossings give the wavelength
    2 pi sqrt(r0 e / lambda) = 8.2523 m within 0.5 % (creep is stiff at this speed: the motion is
    kinematic; the free wheelset's growth rate does not change the crossing spacing much)."""
    lam = 0.2
    contact = ConicalContact(lam, R0, E, (F11, F22, 0.0, 0.0), LOAD / 2, contact_angle_parameter=0.0,
                             roll_parameter=0.0)
    v = single_wheelset(contact, mass=MASS, yaw_inertia=YAW_INERTIA, speed=5.0, load=LOAD)
    x0 = v.rest_state()
    x0[v.coordinate("wheelset", "y")] = 1e-3
    t, x = simulate_vehicle(v, x0, 4.5, 5e-4, record_every=1)
    y = x[:, v.coordinate("wheelset", "y")]
    k = np.flatnonzero(np.sign(y[1:]) != np.sign(y[:-1]))
    crossings = t[k] - y[k] * (t[k + 1] - t[k]) / (y[k + 1] - y[k])
    wavelength = 2 * np.mean(np.diff(crossings[1:])) * 5.0
    np.testing.assert_allclose(wavelength, 2 * math.pi * math.sqrt(R0 * E / lam), rtol=5e-3)


def _four_state_critical_speed(lam, ky, kpsi):
    """Wickens' suspended wheelset, written out here (no gravitational stiffness, no spin creep,
    no gyroscopic term), states [y, psi, y', psi']:
        m y''   + 2 f22/V y'          - 2 f22 psi + ky y   = 0
        I psi'' + 2 f11 e^2/V psi' + 2 f11 e lam/r0 y + kpsi psi = 0
    """
    def a(v):
        return np.array([[0, 0, 1, 0], [0, 0, 0, 1],
                         [-ky / MASS, 2 * F22 / MASS, -2 * F22 / (MASS * v), 0],
                         [-2 * F11 * E * lam / (R0 * YAW_INERTIA), -kpsi / YAW_INERTIA, 0, -2 * F11 * E * E / (YAW_INERTIA * v)]])

    def growth(v):
        return np.linalg.eigvals(a(v)).real.max()

    speeds = np.linspace(5, 400, 80)
    g = np.array([growth(v) for v in speeds])
    k = int(np.flatnonzero(g >= 0)[0])
    vc = brentq(growth, speeds[k - 1], speeds[k], xtol=1e-8)
    s = np.linalg.eigvals(a(vc))
    return vc, abs(s[np.argmax(s.real)].imag) / (2 * math.pi)


def test_linear_critical_speed_of_a_suspended_wheelset_against_its_4_state_model():
    lam, ky, kpsi = 0.15, 2.0e6, 5.0e6
    contact = ConicalContact(lam, R0, E, (F11, F22, 0.0, 0.0), LOAD / 2, contact_angle_parameter=0.0,
                             roll_parameter=0.0, contact_angle=0.0)
    v = single_wheelset(contact, mass=MASS, yaw_inertia=YAW_INERTIA, lateral_stiffness=ky, yaw_stiffness=kpsi,
                        load=LOAD)
    result = linear_stability(v, np.linspace(5, 400, 80), contact)
    vc, fc = _four_state_critical_speed(lam, ky, kpsi)
    assert 10 < vc < 390  # the check is on a crossing inside the range
    np.testing.assert_allclose(result.critical_speed, vc, rtol=1e-4)
    np.testing.assert_allclose(result.hunting_frequency, fc, rtol=1e-4)


def test_manchester_parameters_are_those_of_the_copied_source():
    source = json.loads((ROOT / "cases" / "data" / "rail" / "manchester_benchmark_vehicle1_params.json").read_text())
    collected = source["vehicle1_passenger"]
    for group, values in PARAMETERS.items():
        if isinstance(values, dict):
            for key, value in values.items():
                assert collected[group][key] == value, (group, key)
        else:
            assert collected[group] == values, group


@pytest.fixture(scope="module")
def manchester_table():
    path = ROOT / "cases" / "data" / "rail" / "s1002_uic60_140_table.csv"
    return TableContact(read_contact_table(path, {c: c for c in table_columns()}, length_unit="m",
                                           reference_load=54546.0525))


def test_manchester_static_loads_and_rest(manchester_table):
    v = manchester_vehicle1(manchester_table)
    total = (32000 + 2 * 2615 + 4 * 1813) * 9.81
    np.testing.assert_allclose(v.static_wheel_loads, total / 4, rtol=1e-9)
    np.testing.assert_allclose(v.rhs(0.0, v.rest_state()), 0.0, atol=1e-6)  # centred: in equilibrium


def test_manchester_linear_critical_speed_against_seed_004(manchester_table):
    """Seed 004: 71 m/s (Simulink) and 73 m/s (Adams Rail), non-linear, on the benchmark's own
    profiles. Here, linearised on S1002/UIC60 1:40 with the EN 15302 equivalent conicity at a
    2 mm amplitude (0.224): 72.5 m/s, within 2 m/s of both; at 3 mm (0.179) it is 80.3 m/s.
    The agreement depends on the amplitude chosen for the conicity (1 mm: 56.5 m/s), so this
    test pins the 2 mm and 3 mm values of this model (regression) and states the comparison."""
    from mechsim.rail.conicity import equivalent_conicity

    t = manchester_table.table
    v = manchester_vehicle1(manchester_table)
    found = {}
    for amplitude in (2e-3, 3e-3):
        lam = equivalent_conicity(t.grid, t.column("delta_r"), [amplitude]).tan_gamma_e[0]
        r = linear_stability(v, np.linspace(40, 120, 9), manchester_table.linear(amplitude, lam))
        found[amplitude] = r.critical_speed
        assert 4.0 < r.hunting_frequency < 8.0
    assert abs(found[2e-3] - 71.0) < 2.5 and abs(found[2e-3] - 73.0) < 2.5
    np.testing.assert_allclose(found[3e-3], 80.25, atol=0.5)


def _bare_wheelset(*elements):
    """A wheelset with no creep and level contact planes (no gravitational stiffness): only the
    given suspension elements act laterally."""
    from mechsim.rail.vehicle import RailVehicle, RigidBodySpec

    contact = ConicalContact(0.1, R0, E, (0.0, 0.0, 0.0, 0.0), LOAD / 2, contact_angle_parameter=0.0,
                             roll_parameter=0.0, contact_angle=0.0)
    body = RigidBodySpec("wheelset", MASS, (YAW_INERTIA, 0.0, YAW_INERTIA), (0.0, 0.0, R0), wheelset=True,
                         payload=LOAD - MASS * 9.81)
    return RailVehicle((body,), tuple(elements), contact, speed=20.0, creep_law="linear")


def test_maxwell_element_eigenvalues_are_those_of_a_mass_on_a_spring_in_series_with_a_damper():
    """m y'' = -k (y - s), c s' = k (y - s): s (m c s^2 + m k s + k c) = 0."""
    from mechsim.rail.vehicle import MaxwellElement

    k, c = 2.0e6, 3.0e4
    v = _bare_wheelset(MaxwellElement("yaw_damper", "ground", "wheelset", (0.0, 0.5, R0), "y", k, c))
    found = np.sort_complex(np.linalg.eigvals(v.linearize().a))
    lateral = np.roots([MASS * c, MASS * k, k * c])
    expected = np.sort_complex(np.concatenate([lateral, [0.0, 0.0, 0.0]]))  # s = 0 and the free yaw
    np.testing.assert_allclose(found, expected, atol=1e-6 * np.abs(lateral).max())


def test_bump_stop_acts_only_beyond_its_clearance():
    from mechsim.rail.vehicle import BumpStop

    v = _bare_wheelset(BumpStop("stop", "ground", "wheelset", (0.0, 0.0, R0), 0.025, 5.0e6))
    x = v.rest_state()
    iy = v.coordinate("wheelset", "y")
    acc = v.n_dof + iy
    for y, force in ((0.02, 0.0), (0.03, -5.0e6 * 0.005), (-0.04, 5.0e6 * 0.015)):
        x[iy] = y
        np.testing.assert_allclose(v.rhs(0.0, x)[acc] * MASS, force, rtol=1e-9, atol=1e-6)
