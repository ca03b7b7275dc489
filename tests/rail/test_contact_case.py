"""The contact-geometry case layer: ``model: {type: rail_contact}``, ``analyses.contact_geometry``,
``mechsim rail-contact``. The numbers must be the library's on the same inputs (this layer only
wires); the EN 15302 benchmark through a case must stay inside the standard's band; bad input is
exit 2 with its key."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import numpy as np
import pytest

from mechsim.case import load_case
from tests.conftest import CASES
from tests.rail.test_conicity import CASES as EN_CASES
from tests.rail.test_conicity import EN, benchmark, delta_r_table

S1002_CASE = """\
name: s1002_small
model: {{type: rail_contact, wheel: S1002, rail: UIC60, inclination: {inclination}}}
analyses:
  contact_geometry:
    lateral_range: [-7 mm, 7 mm]
    lateral_step: 0.25 mm
    contact_points_at: [0 mm, 3 mm, 6 mm]
    amplitudes: [1 mm, 2 mm, 3 mm]
"""


def _write(tmp_path: Path, text: str, name: str = "case.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def test_bundled_cases_validate():
    for stem in ("rail_contact_s1002_uic60", "rail_contact_en15302_e1"):
        case = load_case(CASES / f"{stem}.yaml")
        assert case.model.type == "rail_contact"
    s1002 = load_case(CASES / "rail_contact_s1002_uic60.yaml")
    assert [e.inclination for e in s1002.analyses.contact_geometry] == ["1/40", "1/20"]


def test_cli_json_of_a_table_case_is_the_library_conicity(cli):
    """The bundled EN 15302 E1 case: exactly the four keys; delta r is the file's, tan(gamma_e) is
    equivalent_conicity's on it; a table has no contact points."""
    from mechsim.rail import equivalent_conicity

    result = cli("rail-contact", CASES / "rail_contact_en15302_e1.yaml", "--json")
    assert result.exit_code == 0, result.stderr
    doc = json.loads(result.stdout)
    assert set(doc) == {"case", "conicity", "delta_r", "contact_points"} and doc["contact_points"] == []
    data = np.loadtxt(CASES / "data" / "rail" / "en15302_E1_delta_r.csv", delimiter=",", comments="#", skiprows=4)
    y, dr = data[:, 0] * 1e-3, data[:, 1] * 1e-3  # the same inputs: the case's file, in m
    np.testing.assert_allclose(np.array(doc["delta_r"]["y_mm"]) * 1e-3, y, rtol=1e-15, atol=0)
    np.testing.assert_allclose(np.array(doc["delta_r"]["delta_r_mm"]) * 1e-3, dr, rtol=1e-15, atol=0)
    amplitudes = np.arange(1, 7) * 1e-3
    np.testing.assert_allclose(doc["conicity"]["amplitudes_mm"], amplitudes * 1e3)
    np.testing.assert_allclose(doc["conicity"]["tan_gamma_e"], equivalent_conicity(y, dr, amplitudes, method="klingel").tan_gamma_e,
                               rtol=1e-12)


@pytest.mark.slow
def test_cli_json_has_the_keys_and_the_library_numbers(cli, tmp_path):
    """``rail-contact --json`` prints exactly case, conicity, delta_r, contact_points; each number
    is what mechsim.rail gives for the same pair, grid and amplitudes (the case layer computes
    nothing of its own). Also invariants of a symmetric pair: Delta r is odd in y, and the
    contact points at y = 0 are mirror images."""
    from mechsim.rail import (TrackGeometry, WheelsetGeometry, WheelsetTrack, compute_contact_table,
                              equivalent_conicity, rigid_equilibrium, s1002_wheel, uic60_rail)

    path = _write(tmp_path, S1002_CASE.format(inclination="1/40"))
    result = cli("rail-contact", path, "--json")
    assert result.exit_code == 0, result.stderr
    doc = json.loads(result.stdout)
    assert set(doc) == {"case", "conicity", "delta_r", "contact_points"}
    assert set(doc["conicity"]) == {"amplitudes_mm", "tan_gamma_e"} and set(doc["delta_r"]) == {"y_mm", "delta_r_mm"}
    assert doc["case"] == "s1002_small"

    pair = WheelsetTrack.symmetric(s1002_wheel(), uic60_rail(), TrackGeometry(1.435, 0.014, 1 / 40),
                                   WheelsetGeometry(0.46, 1.360, -0.070))
    grid = np.round(np.arange(-28, 29) * 0.25e-3, 12)
    table = compute_contact_table(pair, grid, reference_load=50e3)
    np.testing.assert_allclose(np.array(doc["delta_r"]["y_mm"]) * 1e-3, table.grid, rtol=0, atol=1e-15)
    np.testing.assert_allclose(np.array(doc["delta_r"]["delta_r_mm"]) * 1e-3, table.column("delta_r"), rtol=1e-12, atol=1e-16)
    con = equivalent_conicity(table.grid, table.column("delta_r"), [1e-3, 2e-3, 3e-3], method="klingel",
                              half_contact_distance=0.75, nominal_radius=0.46)
    assert doc["conicity"]["amplitudes_mm"] == pytest.approx([1.0, 2.0, 3.0])
    np.testing.assert_allclose(doc["conicity"]["tan_gamma_e"], con.tan_gamma_e, rtol=1e-12)
    expected = []
    for y in (0.0, 3e-3, 6e-3):
        state = rigid_equilibrium(pair, y)
        expected += sorted(((p.side, p.wheel_lateral, p.rail_lateral, p.rolling_radius, p.contact_angle, p.gap)
                            for p in state.points), key=lambda t: (t[0] != "left", t[5]))
    got = [(p["side"], p["wheel_lateral_mm"] * 1e-3, p["rail_lateral_mm"] * 1e-3, p["rolling_radius_mm"] * 1e-3,
            p["contact_angle_rad"], p["gap_mm"] * 1e-3) for p in doc["contact_points"]]
    assert [g[0] for g in got] == [e[0] for e in expected]
    np.testing.assert_allclose([g[1:5] for g in got], [e[1:5] for e in expected], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose([g[5] for g in got], [max(e[5], 0.0) for e in expected], atol=1e-12)
    # invariants of the symmetric pair (not the library against itself)
    dr = np.array(doc["delta_r"]["delta_r_mm"])
    y = np.array(doc["delta_r"]["y_mm"])
    on_grid = np.isin(np.round(y, 9), np.round(grid * 1e3, 9))
    # to 20 nm: each side's contact point is refined by Brent to 1e-8 m on the wheel (found: 4.5 nm)
    np.testing.assert_allclose(dr[on_grid], -dr[on_grid][::-1], rtol=0, atol=2e-5)
    at_zero = [p for p in doc["contact_points"] if p["y_mm"] == 0 and p["touching"]]
    assert len(at_zero) == 2 and at_zero[0]["wheel_lateral_mm"] == pytest.approx(at_zero[1]["wheel_lateral_mm"], abs=1e-9)
    assert all(p["gap_mm"] == 0 for p in doc["contact_points"] if p["touching"])


def test_bundled_en15302_case_is_inside_the_standard_band(bundled_result):
    """cases/rail_contact_en15302_e1.yaml: tan(gamma_e) of the standard's E1 Delta r table at every
    reference amplitude the table covers (1.0 .. 6.7 mm: 58 of 66) inside EN 15302 Annex F's band,
    the file's own limits with nothing added; the table's data are the refdata's unchanged."""
    lo, hi = -6.8, 6.8
    data = np.loadtxt(CASES / "data" / "rail" / "en15302_E1_delta_r.csv", delimiter=",", comments="#", skiprows=4)
    np.testing.assert_array_equal(data[:, 1], np.loadtxt(EN / "dr_ce_E1.dat"))
    np.testing.assert_allclose(data[:, 0], np.linspace(lo, hi, 137), atol=1e-12)
    np.testing.assert_array_equal(np.loadtxt(CASES / "data" / "rail" / "en15302_ben_E1.dat"), np.loadtxt(EN / "ben_E1.dat"))
    result = bundled_result("rail_contact_en15302_e1")
    check = result.results["contact_geometry"].entries["E1"].reference
    amplitude, reference, _ = benchmark(1)
    np.testing.assert_allclose(check.amplitudes, amplitude)
    np.testing.assert_allclose(check.reference, reference)
    assert check.evaluated.sum() == 58
    assert check.inside[check.evaluated].all()
    assert check.largest_deviation < 1e-3


@pytest.mark.parametrize("case", sorted(EN_CASES))
def test_en15302_through_a_case(case, tmp_path):
    """Every EN 15302 Annex E case E1-E9, driven through a case file (a y/Delta r CSV and the
    reference file): inside the standard's tolerance band at every amplitude the Delta r table
    covers. The library's Annex B method reaches the band for all nine (tests/rail/test_conicity.py);
    the harmonic linearisation would not (E2, E3, E4, E8 near the jumps of Delta r)."""
    y, dr = delta_r_table(case)
    table = tmp_path / "dr.csv"
    table.write_text("y,dr\n" + "".join(f"{a * 1e3:.1f},{b * 1e3:.5f}\n" for a, b in zip(y, dr)))
    path = _write(tmp_path, f"""\
        name: en15302_E{case}
        model: {{type: rail_contact}}
        contact: {{delta_r_table: dr.csv, columns: {{y: y, delta_r: dr}}}}
        analyses:
          contact_geometry:
            reference: {{file: {EN / f"ben_E{case}.dat"}}}
        """)
    from mechsim import api

    check = api.rail_contact(path).entries["contact"].reference
    assert check.evaluated.sum() >= 40 and check.amplitudes[check.evaluated].max() >= 5.05e-3
    assert check.inside[check.evaluated].all(), check.amplitudes[check.evaluated & ~check.inside]


def _shifted_case(tmp_path: Path) -> Path:
    ben = np.loadtxt(EN / "ben_E1.dat")
    ben[:, 1:] += 0.1
    np.savetxt(tmp_path / "ben.dat", ben, fmt="%.3f")
    y, dr = delta_r_table(1)
    (tmp_path / "dr.csv").write_text("y,delta_r\n" + "".join(f"{a * 1e3:.1f},{b * 1e3:.5f}\n" for a, b in zip(y, dr)))
    path = _write(tmp_path, """\
        name: shifted
        model: {type: rail_contact}
        contact: {delta_r_table: dr.csv}
        analyses: {contact_geometry: {reference: {file: ben.dat}}}
        """)
    return path


def test_a_missed_band_is_a_failure(tmp_path):
    """The reference check can fail: E1 against a reference raised by 0.1 is outside the band at
    every amplitude compared, and the run's summary says so."""
    from mechsim import api
    from mechsim.pipeline import summary

    result = api.run_case(_shifted_case(tmp_path))
    check = result.results["contact_geometry"].entries["contact"].reference
    assert check.evaluated.sum() == 58 and not check.inside.any()
    document = summary(result)
    assert document["status"] == "failed" and "outside the tolerance band" in document["failures"][0]


@pytest.mark.slow
def test_a_missed_band_fails_the_run(cli, tmp_path):
    """`mechsim run` exits 1 on a missed band and names it."""
    path = _shifted_case(tmp_path)
    result = cli("run", path, "-o", tmp_path / "out", "--no-pdf")
    assert result.exit_code == 1
    assert "outside the tolerance band" in result.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["status"] == "failed"


def _loop_profile(path: Path) -> int:
    """An S1002 point table (mm) with a small loop at y = 20 mm; returns the loop's first line."""
    from mechsim.rail.profiles import s1002_wheel

    points = s1002_wheel().points * 1e3  # the built-in's points: dense at the flange back, then 0.05 mm
    points = np.vstack([points[:40], points[40::5]])
    lines = ["# y z (mm)"]
    loop_line = 0
    for a, b in points:
        lines.append(f"{a:.3f} {b:.5f}")
        if abs(a - 20.0) < 1e-6:
            loop_line = len(lines)
            lines += [f"{a + 1.0:.3f} {b + 0.5:.5f}", f"{a + 1.0:.3f} {b - 0.5:.5f}", f"{a + 0.5:.3f} {b + 0.5:.5f}"]
    path.write_text("\n".join(lines) + "\n")
    return loop_line


@pytest.mark.parametrize("problem", ["missing_file", "missing_column", "profile_loop", "unknown_profile", "bad_slope"])
def test_bad_input_is_exit_2_with_its_key(problem, cli, tmp_path):
    if problem == "missing_file":
        text, want = "model: {type: rail_contact}\ncontact: {delta_r_table: nowhere.csv}\n", (
            "contact.delta_r_table", "delta r table not found")
    elif problem == "missing_column":
        (tmp_path / "dr.csv").write_text("y_mm,delta_r_mm\n-1,-0.1\n0,0\n1,0.1\n")
        text, want = ("model: {type: rail_contact}\ncontact: {delta_r_table: dr.csv, columns: {y: y, delta_r: delta_r_mm}}\n",
                      ("contact.columns.y", "no column 'y'", "y_mm, delta_r_mm"))
    elif problem == "profile_loop":
        line = _loop_profile(tmp_path / "wheel.dat")
        text, want = ("model: {type: rail_contact, wheel: {file: wheel.dat}, rail: UIC60, inclination: 1/40}\n",
                      ("model.wheel.file", f"wheel.dat:{line}:", "crosses itself"))
    elif problem == "unknown_profile":
        text, want = "model: {type: rail_contact, wheel: S1003, rail: UIC60, inclination: 1/40}\n", (
            "model.wheel", "not a built-in wheel profile")
    else:
        text, want = "model: {type: rail_contact, wheel: S1002, rail: UIC60, inclination: 1/4}\n", (
            "model.inclination", "not a rail inclination")
    path = _write(tmp_path, "name: bad\n" + text)
    for command in (("validate", path), ("rail-contact", path, "--json")):
        result = cli(*command)
        assert result.exit_code == 2, (command, result.stdout, result.stderr)
        assert "Traceback" not in result.stderr
        for piece in want:
            assert piece in result.stderr, (piece, result.stderr)
        assert f"{path}:" in result.stderr  # FILE:LINE of the case
        assert result.stdout == ""


def test_keys_that_need_profiles_are_refused_with_a_table(tmp_path):
    from mechsim.errors import CaseError

    (tmp_path / "dr.csv").write_text("y,delta_r\n-1,-0.1\n0,0\n1,0.1\n")
    path = _write(tmp_path, """\
        model: {type: rail_contact, wheel: S1002, inclination: 1/40}
        contact: {delta_r_table: dr.csv}
        analyses: {contact_geometry: {roll: level}, modal: {}}
        """)
    with pytest.raises(CaseError) as info:
        load_case(path)
    text = str(info.value)
    for key in ("model.wheel", "model.inclination", "analyses.contact_geometry.roll", "analyses.modal"):
        assert f": {key}: " in text, (key, text)


def test_contact_geometry_needs_a_rail_contact_model():
    from mechsim.case import case_from_text
    from mechsim.errors import CaseError

    with pytest.raises(CaseError, match="analyses.contact_geometry: contact geometry is of a wheel/rail pair"):
        case_from_text("model: {type: lumped, bodies: [{name: m, mass: 1}]}\nanalyses: {contact_geometry: {}}\n")


@pytest.mark.slow
def test_bundled_s1002_case_report(bundled_result, bundled_report):
    """The bundled S1002/UIC60 case: both inclinations run, the report has the section, its three
    figures per entry and the numbers of the result objects; and the flange contact at 1:40
    comes at y = 6.2 .. 6.3 mm (contact angle above 1 rad), as the delta r jump there shows."""
    result = bundled_result("rail_contact_s1002_uic60").results["contact_geometry"]
    assert list(result.entries) == ["inclination_1_40", "inclination_1_20"]
    steep = result.entries["inclination_1_40"]
    jump = steep.y[np.flatnonzero(steep.contact_angle[0] > 1.0)[0]]
    assert 6.2e-3 < jump < 6.3e-3
    figures, html = bundled_report("rail_contact_s1002_uic60")
    assert 'id="contact-geometry"' in html
    for entry in result.entries:
        for name in ("profiles", "delta_r", "conicity"):
            assert len(figures[f"contact_{entry}_{name}"]) == 1
        assert f"{result.entries[entry].tan_gamma_e_3mm:.4g}" in html
