"""Equivalent conicity: the EN 15302 benchmark E1-E9 and Klingel's wavelength."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from mechsim.rail.conicity import equivalent_conicity, kinematic_oscillation, klingel_wavelength
from mechsim.rail.geometry import WheelsetTrack, rigid_equilibrium
from mechsim.rail.profiles import TrackGeometry, WheelsetGeometry, read_profile_table
from mechsim.rail.tables import compute_contact_table

EN = Path(__file__).resolve().parents[1] / "data" / "rail" / "en15302"

# lateral grids of the Delta r tables (mm), per the source's Select.java
GRIDS = {1: (-6.8, 6.8), 2: (-6.8, 6.8), 3: (-6.8, 6.8), 4: (-7.1, 7.1), 5: (-6.8, 6.8), 6: (-6.9, 6.8),
         7: (-6.8, 6.7), 8: (-7.1, 7.0), 9: (-6.8, 6.8)}
# EN 15302 Annex E: wheels (ours left, right: the source's right, left) and tape-circle radii (mm)
CASES = {1: ("A", "A", 460, 460), 2: ("B", "B", 460, 460), 3: ("H", "H", 460, 460), 4: ("I", "I", 460, 460),
         5: ("A", "A", 460, 459), 6: ("B", "B", 460, 459), 7: ("H", "H", 460, 459), 8: ("I", "I", 460, 459),
         9: ("A", "B", 460, 460)}


def delta_r_table(case: int) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = GRIDS[case]
    y = np.linspace(lo, hi, int(round((hi - lo) / 0.1)) + 1) * 1e-3
    dr = np.loadtxt(EN / f"dr_ce_E{case}.dat") * 1e-3
    assert len(dr) == len(y)
    return y, dr


def benchmark(case: int):
    """Amplitudes (m), reference tan(gamma_e), and the tolerance band's lower and upper limits."""
    ben = np.loadtxt(EN / f"ben_E{case}.dat")
    amplitude, reference, upper, lower = ben[:, 0] * 1e-3, ben[:, 1], ben[:, 2], ben[:, 3]
    # the file's limits are EN 15302 Annex F's +-min(0.05, 0.5 tan(gamma_e)) to their 3 decimals
    # (E4 at tan(gamma_e) = 0: [0, 0.01])
    band = np.minimum(0.05, 0.5 * reference)
    nonzero = reference > 0
    np.testing.assert_allclose(upper[nonzero], (reference + band)[nonzero], atol=1.5e-3)
    np.testing.assert_allclose(lower, reference - band, atol=1.5e-3)
    return amplitude, reference, (lower - 1e-12, upper + 1e-12)


def inside(values, band):
    return (values >= band[0]) & (values <= band[1])


@pytest.mark.parametrize("case", sorted(CASES))
def test_en15302_from_the_delta_r_tables(case):
    """EN 15302 Annex B (Klingel wavelength of the non-linear kinematic motion) from the standard's
    Delta r functions: inside the tolerance band at every amplitude the table covers (1 mm up to
    5.1 .. 7.0 mm); the largest deviation is 0.006 (E5), most are below 0.001."""
    y, dr = delta_r_table(case)
    amplitude, reference, band = benchmark(case)
    r = equivalent_conicity(y, dr, amplitude, method="klingel")
    ok = np.isfinite(r.tan_gamma_e)
    assert ok.sum() >= 40 and amplitude[ok].max() >= 5.05e-3
    assert np.all(inside(r.tan_gamma_e, band)[ok])
    assert np.max(np.abs(r.tan_gamma_e[ok] - reference[ok])) < 0.0065


# harmonic linearisation leaves the band where Delta r jumps (onset of flange-root contact)
HARMONIC_OUTSIDE = {2: [3.0], 3: [2.6, 2.7, 2.8], 4: [1.8, 1.9, 2.0, 2.1], 8: [2.6, 2.7]}


@pytest.mark.parametrize("case", sorted(CASES))
def test_en15302_harmonic_linearisation(case):
    """The describing function (first harmonic of Delta r over one cycle) is not the standard's
    method: it stays in the band except at the amplitudes where the oscillation just reaches a
    jump of Delta r (E2, E3, E4, E8: up to 2.4 x the band there)."""
    y, dr = delta_r_table(case)
    amplitude, reference, band = benchmark(case)
    r = equivalent_conicity(y, dr, amplitude, method="harmonic")
    ok = np.isfinite(r.tan_gamma_e)
    outside = np.round(amplitude[ok & ~inside(r.tan_gamma_e, band)] * 1e3, 1).tolist()
    assert outside == HARMONIC_OUTSIDE.get(case, [])


@pytest.fixture(scope="module")
def uic519_profiles():
    wheels = {n: read_profile_table(EN / "profiles" / f"RUIC519{n}.dat", "wheel", z_axis="up") for n in "ABHI"}
    rail = read_profile_table(EN / "profiles" / "SUIC519A.dat", "rail", z_axis="up")
    return wheels, rail


def _pair(case, profiles):
    wheels, rail = profiles
    left, right, r_left, r_right = CASES[case]
    # the profile files share one lateral frame: rail x = 0 under the tape circle, 750 mm from the centre
    return WheelsetTrack(wheels[left], wheels[right], rail, rail, TrackGeometry(1.435, 0.014, 0.0, rail_origin=0.75),
                         WheelsetGeometry(r_left * 1e-3, 1.360, -0.070, radius_right=r_right * 1e-3))


@pytest.mark.parametrize("case", sorted(CASES))
def test_delta_r_from_the_uic519_profiles(case, uic519_profiles):
    """Delta r computed from the benchmark's profiles with a level wheelset (EN 15302 Annex E's Delta r
    tables are reproduced only without wheelset roll: with the roll solved the flange contact comes
    0.2..0.4 mm of lateral shift earlier) agrees with the standard's tables within 0.1 mm for
    |y| <= 5.5 mm. H wheel (E3, E7): Delta r jumps to the flange root at y = 2.4958 mm, 4 um before
    the tables' grid point 2.5 mm, where the table is still on the tread."""
    pair = _pair(case, uic519_profiles)
    y, ref = delta_r_table(case)
    inner = np.abs(y) <= 5.5e-3 + 1e-12
    ours = np.array([rigid_equilibrium(pair, v, roll=0.0).rolling_radius_difference for v in y[inner]])
    diff = np.abs(ours - ref[inner])
    if CASES[case][0] == "H":
        jump = np.isclose(np.abs(y[inner]), 2.5e-3)
        assert np.all(diff[jump] > 2e-3)  # the jump itself: on different sides of it
        lo, hi = 2.49e-3, 2.50e-3
        for _ in range(30):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if rigid_equilibrium(pair, mid, roll=0.0).rolling_radius_difference < 1.5e-3 else (lo, mid)
        assert lo == pytest.approx(2.4958e-3, abs=2e-7)
        diff = diff[~jump]
    assert diff.max() < 0.1e-3
    assert np.median(diff) < 0.025e-3


@pytest.mark.parametrize("case", sorted(CASES))
def test_en15302_conicity_from_the_uic519_profiles(case, uic519_profiles):
    """The standard's acceptance test of a calculation system: tan(gamma_e) from our own Delta r
    (level wheelset, sampled every 0.1 mm from -8 to 8 mm as the standard's tables are) inside the
    tolerance band at every amplitude 1..7.5 mm. Not reached for E3 at 2.5, 2.6, 2.7 and 6.7 mm:
    the H wheel's two jumps (tread to flange root, root to flange) come at y = 2.4958 and
    6.6989 mm, just before the grid points 2.5 and 6.7 mm at which the standard's table is still
    on the earlier branch, so the sampled jump moves 0.1 mm."""
    pair = _pair(case, uic519_profiles)
    y = np.round(np.arange(-80, 81) * 0.1, 10) * 1e-3
    dr = np.array([rigid_equilibrium(pair, v, roll=0.0).rolling_radius_difference for v in y])
    amplitude, reference, band = benchmark(case)
    r = equivalent_conicity(y, dr, amplitude, method="klingel")
    ok = np.isfinite(r.tan_gamma_e)
    assert ok.sum() >= 65
    outside = np.round(amplitude[ok & ~inside(r.tan_gamma_e, band)] * 1e3, 1).tolist()
    assert outside == ([2.5, 2.6, 2.7, 6.7] if case == 3 else [])
    if case == 3:
        table = compute_contact_table(pair, np.arange(6.65e-3, 6.751e-3, 0.05e-3), roll=0.0, reference_load=5e4)
        jumps = table.grid[np.flatnonzero(np.abs(np.diff(table.column("delta_r"))) > 1e-3)]
        assert jumps[0] == pytest.approx(6.69893e-3, abs=2e-7)


def test_cone_gives_its_conicity_by_both_methods():
    y = np.linspace(-0.012, 0.012, 241)
    for method in ("harmonic", "klingel"):
        r = equivalent_conicity(y, 2 * 0.15 * y, [0.5e-3, 3e-3, 6e-3], method=method)
        np.testing.assert_allclose(r.tan_gamma_e, 0.15, rtol=1e-9)
        np.testing.assert_allclose(r.centres, 0.0, atol=1e-12)
    off = equivalent_conicity(y, 2 * 0.15 * y + 1e-3, [3e-3], method="klingel")  # 1 mm radius offset
    assert off.tan_gamma_e[0] == pytest.approx(0.15) and off.centres[0] == pytest.approx(-1e-3 / 0.3)
    # amplitude 0: the limit, half the slope at the zero of Delta r; small amplitudes approach it
    cubic = 2 * 0.1 * y + 400.0 * y**3
    r = equivalent_conicity(y, cubic, [0.0, 0.05e-3], method="harmonic")
    assert r.tan_gamma_e[0] == pytest.approx(0.1 + 200 * 1e-4**2, rel=1e-6)  # slope of the 0.1 mm piece
    assert r.tan_gamma_e[1] == pytest.approx(r.tan_gamma_e[0], rel=1e-3)
    with pytest.raises(ValueError, match=">= 0"):
        equivalent_conicity(y, cubic, [-1e-3])


def test_klingel_wavelength_of_the_free_conical_wheelset():
    """Integrate the kinematic equations y' = psi, psi' = -lambda y / (e r0) of a free conical wheelset
    and measure the wavelength between zero crossings: Klingel's 2 pi sqrt(r0 e / lambda)."""
    e, r0 = 0.75, 0.46
    for conicity in (0.05, 0.2, 0.4):
        sol = kinematic_oscillation(lambda v, c=conicity: 2 * c * v, 3e-3, 200.0, half_contact_distance=e,
                                    nominal_radius=r0)
        x = np.linspace(0, 200.0, 400001)
        yv = sol.sol(x)[0]
        k = np.flatnonzero(np.sign(yv[:-1]) != np.sign(yv[1:]))
        crossings = x[k] - yv[k] * (x[k + 1] - x[k]) / (yv[k + 1] - yv[k])
        measured = 2 * np.mean(np.diff(crossings))
        assert measured == pytest.approx(klingel_wavelength(conicity, e, r0), rel=1e-6)
        assert np.max(np.abs(yv)) == pytest.approx(3e-3, rel=1e-8)


@pytest.mark.slow
def test_klingel_method_equals_the_wavelength_of_the_nonlinear_motion():
    """For the non-linear E1 Delta r the EN 15302 quadrature agrees with the wavelength of the
    integrated kinematic motion (zero crossings) at 3 mm amplitude."""
    y, dr = delta_r_table(1)
    e, r0 = 0.75, 0.46
    r = equivalent_conicity(y, dr, [3e-3], method="klingel", half_contact_distance=e, nominal_radius=r0)
    sol = kinematic_oscillation(lambda v: float(np.interp(v, y, dr)), 3e-3, 120.0, half_contact_distance=e,
                                nominal_radius=r0, max_step=0.05)
    x = np.linspace(0, 120.0, 240001)
    yv = sol.sol(x)[0]
    k = np.flatnonzero(np.sign(yv[:-1]) != np.sign(yv[1:]))
    crossings = x[k] - yv[k] * (x[k + 1] - x[k]) / (yv[k + 1] - yv[k])
    assert 2 * np.mean(np.diff(crossings)) == pytest.approx(r.wavelengths[0], rel=2e-4)
    assert 4 * math.pi**2 * e * r0 / r.wavelengths[0] ** 2 == pytest.approx(r.tan_gamma_e[0])
