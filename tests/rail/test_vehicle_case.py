"""The rail_vehicle case kind: `mechsim critical-speed --json` (issue 14's document), simulate
runs, and the errors of bad input."""

import json

import numpy as np

from mechsim.rail.manchester import manchester_vehicle1
from mechsim.rail.stability import linear_stability
from mechsim.rail.vehicle import ConicalContact

CONE_CASE = """
version: 1
name: cone
model:
  type: rail_vehicle
  vehicle: manchester_vehicle1
  contact: {conicity: 0.2, creep_coefficients: [8.8e6, 8.4e6, 2.07e4, 27.0], reference_load: 54546 N,
            nominal_radius: 0.46 m, half_distance: 0.75 m}
  speed: 30 m/s
analyses:
  critical_speed: {speeds: [40 m/s, 120 m/s], points: 9}
  simulate: {duration: 0.5 s, initial: {position: {wheelset1.y: 2 mm}}, output_step: 5 ms}
"""


def test_critical_speed_json_document(write_case, cli):
    path = write_case(CONE_CASE)
    result = cli("critical-speed", path, "--json")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert set(doc) == {"case", "linear_critical_speed_m_s", "hunting_frequency_hz", "nonlinear_critical_speed_m_s",
                        "eigenvalues"}
    assert doc["case"] == "cone" and doc["nonlinear_critical_speed_m_s"] is None
    assert set(doc["eigenvalues"][0]) == {"speed_m_s", "real", "imag", "damping_ratio"}
    assert sorted({e["speed_m_s"] for e in doc["eigenvalues"]}) == list(np.linspace(40, 120, 9))
    # the document carries the library's numbers for the same vehicle and cone
    cone = ConicalContact(0.2, 0.46, 0.75, (8.8e6, 8.4e6, 2.07e4, 27.0), 54546.0)
    direct = linear_stability(manchester_vehicle1(cone), np.linspace(40, 120, 9), cone)
    np.testing.assert_allclose(doc["linear_critical_speed_m_s"], direct.critical_speed, rtol=1e-9)
    np.testing.assert_allclose(doc["hunting_frequency_hz"], direct.hunting_frequency, rtol=1e-9)
    for e in doc["eigenvalues"]:
        np.testing.assert_allclose(e["damping_ratio"], -e["real"] / np.hypot(e["real"], e["imag"]), rtol=1e-12)


def test_simulate_runs_a_rail_vehicle(write_case, cli):
    path = write_case(CONE_CASE)
    result = cli("simulate", path, "--json")
    assert result.exit_code == 0, result.output
    assert "wheelset1.y" in result.stdout


def test_bad_rail_input_is_a_case_problem(write_case, cli):
    path = write_case(CONE_CASE.replace("creep_coefficients: [8.8e6, 8.4e6, 2.07e4, 27.0], ", ""))
    result = cli("validate", path)
    assert result.exit_code == 2
    assert "model.contact.creep_coefficients" in result.output and "case.yaml:" in result.output
    path = write_case(CONE_CASE.replace("contact: {conicity: 0.2,", "contact: {table: nowhere.csv, conicity: 0.2,"),
                      "two.yaml")
    result = cli("validate", path)
    assert result.exit_code == 2
