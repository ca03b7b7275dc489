"""The 3-D model kinds through case files, the API, the CLI and the report: the issue's key names,
bad input with its file line and key path (exit 2), and the numbers against closed forms and
independent formulations (the library's own checks are in the other files of this folder)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import scipy.linalg

import mechsim
from tests.conftest import CASES
from tests.multibody.conftest import double_pendulum_ode

# the issue's double pendulum, word for word (the commented keys as the issue writes them)
PENDULUM = """\
model:
  type: multibody
  gravity: [0, -10, 0]
  bodies:                              # position/orientation: centre of mass at t = 0, fixed-axis XYZ angles
    - {name: link1, mass: 1 kg, inertia: [1, 1, 1], position: [0.5, 0, 0]}
    - {name: link2, mass: 1 kg, inertia: [1, 1, 1], position: [1.5, 0, 0]}
  joints:                              # point and axis in global coordinates at t = 0
    - {name: shoulder, type: revolute, between: [ground, link1], at: [0, 0, 0], axis: [0, 0, 1]}
    - {name: elbow, type: revolute, between: [link1, link2], at: [1, 0, 0], axis: [0, 0, 1]}
  # forces: [{name, type: spring_damper, between: [a, b], points: [[..], [..]], stiffness, damping, length}]
  # drivers: [{joint: elbow, position: {type: sine, ...}}]
analyses:
  simulate: {duration: 1 s, solver: {method: hht, alpha: 0, step: 0.2 ms}}
"""

# the issue's Stewart shorthand with the seed's values
STEWART = """\
model:
  type: stewart
  gravity: [0, -9.81, 0]
  up: y
  base:     {radius: 0.27 m, angles: [-10 deg, 10 deg, 110 deg, 130 deg, 230 deg, 250 deg]}
  platform: {radius: 0.15 m, angles: [-49.5 deg, 49.5 deg, 70.5 deg, 169.5 deg, 190.5 deg, 289.5 deg], mass: 1.79 kg, inertia: [0.01006875, 0.0201375, 0.01006875], height: 0.3565 m}
  legs:
    lower: {mass: 0.3 kg, radius: 15 mm, length: 0.25 m}
    upper: {mass: 0.2 kg, radius: 10 mm, length: 0.25 m}
analyses:
  simulate: {duration: 0.2 s, output_step: 10 ms}
"""


def _expect(cli, write_case, text, line, key, fragment):
    path = write_case(text)
    result = cli("validate", path)
    assert result.exit_code == 2, result.output
    expected = f"{path}:{line}: {key}: "
    lines = [l for l in result.stderr.splitlines() if l.startswith(expected)]
    assert lines, f"no line starting {expected!r} in:\n{result.stderr}"
    assert fragment in lines[0], lines[0]
    assert "Traceback" not in result.output + result.stderr


# ---------------------------------------------------------------------------------- schema
def test_the_issues_examples_are_valid_cases():
    case = mechsim.case_from_text(PENDULUM)
    assert [b.name for b in case.model.bodies] == ["link1", "link2"]
    assert case.model.joints[1].between == ("link1", "link2") and case.analyses.simulate.solver.alpha == 0.0
    assert case.analyses.simulate.solver.step == pytest.approx(2e-4)
    stewart = mechsim.case_from_text(STEWART)
    assert stewart.model.base.angles[0] == pytest.approx(math.radians(-10))
    assert stewart.model.legs.lower.radius == pytest.approx(0.015)


@pytest.mark.parametrize("old, new, line, key, fragment", [
    ("between: [link1, link2]", "between: [link1, link3]", 9, "model.joints[1].between[1]", "unknown body 'link3'"),
    ("axis: [0, 0, 1]}\n    - {name: elbow", "axis: [0, 0, 0]}\n    - {name: elbow", 8, "model.joints[0].axis",
     "must not be the zero vector"),
    ("type: revolute, between: [link1", "type: universal, between: [link1", 9, "model.joints[1]", "needs axes"),
    ("inertia: [1, 1, 1], position: [1.5", "inertia: [1, 1, 3], position: [1.5", 6, "model.bodies[1].inertia",
     "triangle inequality"),
    ("mass: 1 kg, inertia: [1, 1, 1], position: [0.5", "mass: 1 m, inertia: [1, 1, 1], position: [0.5", 5,
     "model.bodies[0].mass", "dimension"),
    ("  # drivers: [{joint: elbow, position: {type: sine, ...}}]",
     "  drivers: [{joint: elbow, position: {type: sine, amplitude: 10 mm, frequency: 1 Hz}}]", 11,
     "model.drivers[0].position.amplitude", "expected rad"),
    ("  # drivers: [{joint: elbow, position: {type: sine, ...}}]",
     "  drivers: [{joint: elbow, position: {type: sine, amplitude: 0.1, frequency: 1 Hz, phase: 90 deg}}]", 11,
     "model.drivers[0].position", "must start at 0"),
    ("  # drivers: [{joint: elbow, position: {type: sine, ...}}]",
     "  drivers: [{joint: wrist, position: {type: sine, amplitude: 0.1, frequency: 1 Hz}}]", 11,
     "model.drivers[0].joint", "unknown joint 'wrist'"),
    ("  # forces: [{name, type: spring_damper, between: [a, b], points: [[..], [..]], stiffness, damping, length}]",
     "  forces: [{name: s, type: spring_damper, between: [link1, ground], points: [[1, 0, 0], [1, 0, 0]], stiffness: 10 N/m}]",
     10, "model.forces[0].points", "coincide"),
    ("solver: {method: hht", "solver: {method: zoh", 13, "analyses.simulate.solver.method", "hht"),
    ("simulate: {duration: 1 s,", "simulate: {reference: {type: step, value: 1}, duration: 1 s,", 13,
     "analyses.simulate.reference", "model.drivers"),
])
def test_multibody_mistakes_name_their_key(cli, write_case, old, new, line, key, fragment):
    assert old in PENDULUM
    _expect(cli, write_case, PENDULUM.replace(old, new), line, key, fragment)


@pytest.mark.parametrize("old, new, line, key, fragment", [
    ("230 deg, 250 deg]}", "230 deg]}", 5, "model.base.angles", "six joint angles"),
    ("height: 0.3565 m}", "height: 0.3565 m, position: [0, 0.3565, 0]}", 6, "model.platform", "one of them"),
    ("length: 0.25 m}\n    upper", "length: 0.25 m, inertia: [1, 2, 1]}\n    upper", 8, "model.legs.lower",
     "give exactly one of 'radius', 'inertia'"),
    ("analyses:", "actuator: {type: force_source, input: motor_torque}\nanalyses:", 10, "actuator",
     "through model.actuators"),
    ("analyses:\n  simulate", "analyses:\n  modal: {}\n  simulate", 11, "analyses.modal", "legs.stiffness"),
    ("analyses:", "  drive: [{type: sine, amplitude: 10 deg, frequency: 1 Hz}]\nanalyses:", 10, "model.drive",
     "six leg strokes"),
    ("analyses:", "  drive: {pose: {rx: {type: sine, amplitude: 1 cm, frequency: 1 Hz}}}\nanalyses:", 10,
     "model.drive.pose.rx.amplitude", "expected rad"),
    ("analyses:\n  simulate", "analyses:\n  kinematics: {lengths: [0.4, 0.4]}\n  simulate", 11,
     "analyses.kinematics.lengths", "six leg lengths"),
])
def test_stewart_mistakes_name_their_key(cli, write_case, old, new, line, key, fragment):
    assert old in STEWART
    _expect(cli, write_case, STEWART.replace(old, new), line, key, fragment)


DRIVEN = STEWART.replace("analyses:", """\
  actuators: {rotor_inertia: 61.7e-6 kg*m^2, pitch: 5 mm, loss_torque: 0.04 N*m}
actuator: {type: bldc, input: motor_torque, phase_resistance: 0.12 ohm, phase_inductance: 0.25 mH, phase_constant: 26 mV*s/rad, pole_pairs: 4, supply_voltage: 24 V, max_current: 12 A}
control:
  type: cascade
  sample_time: 0.5 ms
  position: {measured: stroke, gain: 12566, sample_time: 5 ms}
  speed: {measured: motor_speed, kp: 0.24, ti: 0.02 s}
  current: {kp: 1.0, ti: 2 ms}
analyses:""")


@pytest.mark.parametrize("old, new, line, key, fragment", [
    ("input: motor_torque,", "input: leg_force,", 11, "actuator.input", "motor_torque"),
    ("measured: stroke,", "measured: length,", 15, "control.position.measured", "is not a model output"),
    ("measured: motor_speed,", "measured: stroke,", 16, "control.speed.measured", "is a position output"),
    ("  sample_time: 0.5 ms\n", "", 12, "control.sample_time", "give control.sample_time"),
])
def test_leg_drive_mistakes_name_their_key(cli, write_case, old, new, line, key, fragment):
    assert old in DRIVEN
    _expect(cli, write_case, DRIVEN.replace(old, new), line, key, fragment)


def test_a_redundant_joint_is_a_case_problem_naming_it(cli, write_case):
    # a second revolute about the same axis between the same bodies: the Jacobian loses rank
    text = PENDULUM.replace("  # forces", "    - {name: twin, type: revolute, between: [ground, link1], at: [0, 0, 0], axis: [0, 0, 1]}\n  # forces")
    path = write_case(text)
    result = cli("simulate", path)
    assert result.exit_code == 2
    assert f"{path}:7: model.joints:" in result.stderr and "redundant" in result.stderr and "twin" in result.stderr
    assert "Traceback" not in result.stderr


# ---------------------------------------------------------------------------------- numbers
def test_double_pendulum_case_follows_lagranges_equations():
    # HHT (alpha = 0, 0.2 ms) through the case against the pendulum's two-angle ODE written out by hand
    run = mechsim.simulate(mechsim.case_from_text(PENDULUM)).runs["run"]
    x, y, vx, vy = double_pendulum_ode(1.0, run.time)
    np.testing.assert_allclose(run["link2:x"], x, atol=2e-6)
    np.testing.assert_allclose(run["link2:y"], y, atol=2e-6)
    np.testing.assert_allclose(run["link2:vy"], vy, atol=2e-5)
    assert run.unit("elbow:Fy") == "N" and run.unit("shoulder:q") == "rad" and run.unit("link1:rz") == "rad"
    for name in ("link1:x", "link1:vx", "link1:rz", "elbow:Fx", "elbow:Mz", "elbow:q"):
        assert name in run.signals


def test_the_reference_path_meets_hht_through_the_case():
    text = PENDULUM.replace("solver: {method: hht, alpha: 0, step: 0.2 ms}",
                            "output_step: 10 ms, solver: {method: variable, variable_method: DOP853, rtol: 1.0e-10, atol: 1.0e-12}")
    reference = mechsim.simulate(mechsim.case_from_text(text)).runs["run"]
    hht = mechsim.simulate(mechsim.case_from_text(PENDULUM.replace("step: 0.2 ms}", "step: 0.2 ms}, output_step: 10 ms"))).runs["run"]
    assert reference.method.startswith("reference")
    np.testing.assert_allclose(hht.time, reference.time, atol=1e-12)
    # positions to 1e-6 of their range; the reactions, an acceleration-level quantity, to 5e-4 of their peak
    # (HHT at 0.2 ms is second order in them: 1.8e-4 measured)
    for name, tolerance in (("link2:x", 1e-6), ("link2:y", 1e-6), ("elbow:Fy", 5e-4), ("shoulder:Fx", 5e-4)):
        scale = np.max(np.abs(reference[name]))
        np.testing.assert_allclose(hht[name], reference[name], atol=tolerance * scale, err_msg=name)


def test_hanging_pendulum_modes_are_those_of_the_linearised_lagrangian():
    text = PENDULUM.replace("position: [0.5, 0, 0]", "position: [0, -0.5, 0]").replace(
        "position: [1.5, 0, 0]", "position: [0, -1.5, 0]").replace("at: [1, 0, 0]", "at: [0, -1, 0]").replace(
        "analyses:\n", "analyses:\n  modal: {}\n")
    modes = mechsim.modal_analysis(mechsim.case_from_text(text))
    # absolute angles, m = l = 1, c = 1/2, J = 1, g = 10: M = [[m c^2 + J + m l^2, m l c], [m l c, m c^2 + J]],
    # K = g [[m c + m l, 0], [0, m c]]
    mass = np.array([[2.25, 0.5], [0.5, 1.25]])
    stiffness = 10.0 * np.diag([1.5, 0.5])
    expected = np.sqrt(scipy.linalg.eigvalsh(stiffness, mass)) / (2 * np.pi)
    np.testing.assert_allclose(modes.frequencies_hz, expected, rtol=1e-6)
    assert modes.rigid_body_modes == 0


def test_a_table_driver_moves_the_joint_as_its_samples_and_needs_the_torque_newton_says(tmp_path, write_case):
    # a rod (2 kg, 1 m, pivot at one end) on a horizontal hinge, its angle prescribed by a CSV table
    # of 0.3 sin(2 pi t) sampled every 1 ms (the HHT step): the angle is the samples', the driving
    # torque J_pivot theta'' + m g (L/2) cos(theta) to the table's second-order accuracy
    t = np.arange(0, 0.5 + 5e-4, 1e-3)
    np.savetxt(tmp_path / "angle.csv", np.column_stack([t, 0.3 * np.sin(2 * np.pi * t)]), delimiter=",",
               header="t,theta", comments="")
    path = write_case("""\
model:
  type: multibody
  gravity: [0, -9.81, 0]
  bodies: [{name: rod, mass: 2 kg, inertia: [0.001, 0.16666666666666666, 0.16666666666666666], position: [0.5, 0, 0]}]
  joints: [{name: pivot, type: revolute, between: [ground, rod], at: [0, 0, 0], axis: [0, 0, 1]}]
  drivers: [{joint: pivot, position: {type: table, file: angle.csv, time: t, value: theta}}]
analyses:
  simulate: {duration: 0.5 s, output_step: 1 ms, solver: {method: hht, alpha: -0.1, step: 1 ms}}
""")
    run = mechsim.simulate(mechsim.load_case(path)).runs["run"]
    theta = 0.3 * np.sin(2 * np.pi * run.time)
    np.testing.assert_allclose(run["pivot:q"], theta, atol=1e-12)
    acceleration = -(2 * np.pi) ** 2 * theta
    expected = (1 / 6 + 2.0 * 0.25) * acceleration + 2.0 * 9.81 * 0.5 * np.cos(theta)
    inner = (run.time > 0.05) & (run.time < 0.45)  # away from the table's one-sided ends
    # HHT's acceleration from the 1 ms samples: O((omega h)^2) = 4e-5 of the inertial term; measured 5.7e-6 of the peak
    np.testing.assert_allclose(run["pivot:drive"][inner], expected[inner], atol=2e-5 * np.max(np.abs(expected)))


def test_the_upright_equilibrium_is_refused_for_modes(write_case, cli):
    path = write_case(PENDULUM.replace("analyses:\n", "analyses:\n  modal: {}\n"))
    result = cli("modal", path)
    assert result.exit_code == 3 and "unstable" in result.stderr


def test_a_torque_input_spins_a_free_rotor_as_newton_says():
    # a rotor on a revolute joint without gravity, a torque step T = 2 N*m: theta = T t^2 / (2 J)
    text = """\
model:
  type: multibody
  gravity: [0, 0, 0]
  bodies: [{name: rotor, mass: 3 kg, inertia: [0.5, 0.5, 0.25]}]
  joints: [{name: bearing, type: revolute, between: [ground, rotor], at: [0, 0, 0], axis: [0, 0, 1]}]
  forces: [{name: motor, type: joint_force, joint: bearing, input: true}]
analyses:
  simulate:
    duration: 1 s
    output_step: 10 ms
    solver: {step: 1 ms}
    disturbances: [{input: motor, signal: {type: step, value: 2 N*m, time: 0.2 s}}]
"""
    run = mechsim.simulate(mechsim.case_from_text(text)).runs["run"]
    tau = np.clip(run.time - 0.2, 0.0, None)
    np.testing.assert_allclose(run["bearing:q"], 2.0 * tau**2 / (2 * 0.25), atol=2e-3 * 2.0 * 0.8**2 / 0.5)
    np.testing.assert_allclose(run["motor:input"], np.where(run.time >= 0.2, 2.0, 0.0))
    # the bearing holds the rotor in place: no reaction force without gravity, the torque about z is the motor's alone
    np.testing.assert_allclose(run["bearing:Fx"], 0.0, atol=1e-9)


def test_stewart_upper_reactions_carry_the_platform_weight():
    # legs held at their initial lengths (no drive): the upper joints are the platform's only joints
    run = mechsim.simulate(mechsim.case_from_text(STEWART)).runs["run"]
    weight = 1.79 * 9.81
    total = sum(run[f"upper{i}:Fy"] for i in range(1, 7))
    np.testing.assert_allclose(total, weight, rtol=1e-9)
    for i in range(1, 7):  # the seed: 2.9 N each, the platform being symmetric
        np.testing.assert_allclose(run[f"upper{i}:Fy"], weight / 6, rtol=1e-6)
        for name, unit in ((f"leg{i}:length", "m"), (f"leg{i}:force", "N"), (f"lower{i}:Fx", "N"), (f"upper{i}:Fz", "N")):
            assert run.unit(name) == unit
    np.testing.assert_allclose(run["platform:y"], 0.3565, atol=1e-12)


def test_stewart_modes_with_massless_compliant_legs_are_those_of_the_leg_stiffness():
    # legs of 1 mg on universal base joints, leg springs k: the platform's modes solve
    # J^T K J phi = omega^2 M_p phi (J the leg Jacobian); gravity off (no geometric stiffness)
    text = STEWART.replace("gravity: [0, -9.81, 0]", "gravity: [0, 0, 0]").replace("mass: 0.3 kg", "mass: 1 mg").replace(
        "mass: 0.2 kg", "mass: 1 mg").replace("legs:\n", "base_joint: universal\n  legs:\n    stiffness: 2.0e6 N/m\n").replace(
        "analyses:\n", "analyses:\n  modal: {}\n")
    case = mechsim.case_from_text(text)
    modes = mechsim.modal_analysis(case)
    platform = mechsim.build_system(case).platform
    from mechsim.multibody.kinematics import inverse_kinematics

    jac = inverse_kinematics(platform.geometry, platform.position, platform.orientation).jacobian
    mass = scipy.linalg.block_diag(1.79 * np.eye(3), np.diag([0.01006875, 0.0201375, 0.01006875]))
    expected = np.sqrt(scipy.linalg.eigvalsh(jac.T @ (2.0e6 * np.eye(6)) @ jac, mass)) / (2 * np.pi)
    platform_modes = [m.frequency_hz for m in modes.modes if not m.rigid_body][:6]
    np.testing.assert_allclose(platform_modes, np.sort(expected), rtol=1e-5)


# ---------------------------------------------------------------------------------- kinematics
def test_kinematics_json_is_the_issues_document(cli):
    result = cli("kinematics", CASES / "stewart_platform.yaml", "--pose", "0.01,0.37,-0.02,0.03,0.05,-0.04", "--json")
    assert result.exit_code == 0, result.stderr
    document = json.loads(result.stdout)
    assert set(document) == {"case", "inverse", "forward"}
    assert set(document["inverse"]) == {"lengths", "jacobian_condition"}
    assert set(document["forward"]) == {"position", "orientation", "iterations", "residual", "converged"}
    # inverse then forward from the case's initial pose: the round trip returns the pose
    np.testing.assert_allclose(document["forward"]["position"], [0.01, 0.37, -0.02], atol=1e-10)
    np.testing.assert_allclose(document["forward"]["orientation"], [0.03, 0.05, -0.04], atol=1e-10)
    assert document["forward"]["converged"] and document["forward"]["residual"] <= 1e-12


def test_kinematics_forward_from_lengths_lands_on_dietmaiers_pose(cli):
    data = json.loads((CASES.parent / "tests" / "data" / "stewart" / "dietmaier_40real_fkSGP.json").read_text())
    lengths = ",".join(repr(x) for x in data["leg_lengths"])
    result = cli("kinematics", CASES / "stewart_dietmaier.yaml", "--lengths", lengths, "--json")
    assert result.exit_code == 0, result.stderr
    forward = json.loads(result.stdout)["forward"]
    np.testing.assert_allclose(forward["position"], data["ground_truth_one_of_40"]["t"], atol=1e-9)


def test_kinematics_bad_input_is_exit_2(cli, write_case):
    assert cli("kinematics", CASES / "stewart_platform.yaml", "--pose", "0,0.37,0").exit_code == 2
    assert cli("kinematics", CASES / "stewart_platform.yaml", "--lengths", "a,b,c,d,e,f").exit_code == 2
    result = cli("kinematics", write_case(PENDULUM), "--pose", "0,0,0,0,0,0")
    assert result.exit_code == 2 and "Stewart" in result.stderr


def test_kinematics_all_finds_dietmaiers_forty_poses(cli):
    result = cli("kinematics", CASES / "stewart_dietmaier.yaml", "--all", "--json")
    assert result.exit_code == 0, result.stderr
    solutions = json.loads(result.stdout)["solutions"]
    assert len(solutions) == 40 and max(s["residual"] for s in solutions) <= 1e-10


@pytest.mark.slow
def test_the_dietmaier_report_sketches_every_real_pose(bundled_result, bundled_report):
    # mechsim run on the case: all 40 real poses; the sketches' legs have the given lengths
    result = bundled_result("stewart_dietmaier")
    kinematics = result.results["kinematics"]
    assert len(kinematics.solutions.solutions) == 40
    data = json.loads((CASES.parent / "tests" / "data" / "stewart" / "dietmaier_40real_fkSGP.json").read_text())
    for pose in kinematics.solutions.solutions:
        base, top = kinematics.joint_points(pose)
        np.testing.assert_allclose(np.linalg.norm(top - base, axis=1), data["leg_lengths"], atol=1e-10)
    figures, html = bundled_report("stewart_dietmaier")
    assert len(figures["kinematics_poses"]) == 1
    assert "the platform at each real forward solution of the leg lengths" in html
    assert html.count("<tr><td class=\"num\">") == 40  # one table row per real pose


# ---------------------------------------------------------------------------------- end to end
def test_run_writes_the_multibody_report(tmp_path, bundled_result):
    result = bundled_result("stewart_platform")
    document = mechsim.write_outputs(result, tmp_path / "out")
    html = (tmp_path / "out" / "report.html").read_text()
    for caption in ("the platform, its legs and the base at four instants", "leg lengths (base joint point",
                    "reactions of the upper spherical joints"):
        assert caption in html
    assert "time histories" not in html  # the generic panels are replaced by the multibody ones
    final = document["analyses"]["simulate"]["table2"]["final"]
    assert "upper1:Fy" in final and "leg6:force" in final


def test_a_leg_force_step_settles_at_the_leg_springs_deflection(bundled_result):
    # statics of compliant legs: a force F on leg 1 is taken by its own spring alone (six legs, six
    # platform coordinates: J^T (K J d - F e1) = 0 gives J d = F/k e1), against the equilibrium under gravity
    from mechsim.multibody.kinematics import inverse_kinematics
    from mechsim.multibody.rotation import matrix_from_parameters

    result = bundled_result("stewart_compliant_legs")
    run = result.simulate.runs["leg1_step"]
    q = result.system.linearisation.q
    settled = inverse_kinematics(result.system.platform.geometry, q[:3], matrix_from_parameters(q[3:7])).lengths
    extension = np.array([run[f"leg{i}:length"][-1] for i in range(1, 7)]) - settled
    expected = np.array([10.0 / 2.0e6, 0, 0, 0, 0, 0])
    # the gravity-loaded joints add a geometric stiffness ~1e-4 of k (measured 8e-5)
    np.testing.assert_allclose(extension, expected, atol=1e-3 * expected[0])
    modes = result.modal
    assert len(modes.modes) == 6 and modes.rigid_body_modes == 0
    assert all(m.dominant(modes.dof_names)[0].startswith("platform:") for m in modes.modes)


def test_modal_reduction_of_the_compliant_platform_keeps_its_static_gain():
    case = mechsim.load_case(CASES / "stewart_compliant_legs.yaml")
    reduced = mechsim.reduce(case, method="modal", order=3, responses=False)
    assert reduced.order == 6 and abs(reduced.dc_gain_error) < 1e-10 and reduced.hinf_error > 0


@pytest.mark.parametrize("stem, args, code, fragment", [
    # rigid legs on prescribed strokes: the only freedoms left are the legs' spins (no stiffness)
    ("stewart_platform", ("modal",), 3, "rigid legs following prescribed strokes leave the platform no degree of freedom"),
    ("stewart_bldc", ("modal",), 3, "a platform on drive trains has no stiffness of its own"),
    ("stewart_bldc", ("reduce", "--method", "modal", "--order", "2"), 3, "a platform on drive trains has no stiffness"),
    ("stewart_bldc", ("frequency",), 2, "the loops of a stewart model's drives are not analysed yet"),
    ("stewart_bldc", ("tune",), 2, "the loops of a stewart model's drives are not analysed yet"),
])
def test_linear_analyses_the_platform_cannot_have_are_refused_by_the_commands(cli, stem, args, code, fragment):
    # the commands add the analysis the case does not list (the case's own checks see only its sections)
    result = cli(args[0], CASES / f"{stem}.yaml", *args[1:])
    assert result.exit_code == code, result.output
    assert fragment in result.stderr and "internal error" not in result.stderr and "Traceback" not in result.stderr


def test_hht_settings_on_a_lumped_case_are_refused(cli, write_case):
    text = """\
model:
  type: lumped
  bodies: [{name: m, mass: 1 kg}]
  couplings: [{between: [ground, m], stiffness: 100}]
  inputs: [{name: F, force_on: m}]
analyses:
  simulate: {duration: 1 s, solver: {method: hht, step: 1 ms}}
"""
    path = write_case(text)
    result = cli("validate", path)
    assert result.exit_code == 2
    assert f"{path}:7: analyses.simulate.solver.method: hht integrates multibody models" in result.stderr
    assert f"{path}:7: analyses.simulate.solver.step: step is a setting of the HHT integrator" in result.stderr


@pytest.mark.slow
def test_the_systems_follow_the_system_protocol(bundled_result):
    from mechsim.models.system import System

    for stem in ("double_pendulum", "stewart_bldc"):
        system = bundled_result(stem).system
        assert isinstance(system, System), stem
        assert hasattr(system, "integrate")


def test_the_outputs_are_the_linear_models(bundled_result):
    system = bundled_result("stewart_compliant_legs").system
    linear = system.linearize()
    assert tuple(s.name for s in system.outputs) == linear.output_names
    assert tuple(s.unit for s in system.outputs) == linear.output_units
    x = system.rest_state()
    y = system.output(0.0, x, np.zeros(len(system.inputs)))
    assert y[[s.name for s in system.outputs].index("platform:y")] == pytest.approx(0.3565, abs=1e-12)


def test_the_index_one_right_hand_side_gives_lagranges_accelerations():
    system = mechsim.build_system(mechsim.case_from_text(PENDULUM))
    x = system.rest_state()
    derivative = system.rhs(0.0, x, None)
    n = system.model.n
    np.testing.assert_array_equal(derivative[:n], x[n:])
    # at rest, horizontal: M theta'' = -g (m c + m l, m c) with the absolute angles' mass matrix
    theta = np.linalg.solve([[2.25, 0.5], [0.5, 1.25]], [-15.0, -5.0])
    link2 = system.model.body_names.index("link2")
    np.testing.assert_allclose(derivative[n + 7 * link2: n + 7 * link2 + 3], [0.0, theta[0] + 0.5 * theta[1], 0.0],
                               atol=1e-12)
