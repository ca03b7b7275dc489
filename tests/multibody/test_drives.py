"""The Stewart platform on six BLDC ball-screw drives (cases/stewart_bldc.yaml), checked against
invariants: the energy balance of motors and mechanics, the leg forces against the prescribed-motion
platform's (the difference is the leg-space inertia times the tracking error's acceleration), the
drive's current limit, and the stroke pieces the legs are driven with."""

from __future__ import annotations

import numpy as np
import pytest

import mechsim
from mechsim.multibody.drives import StrokePieces
from mechsim.multibody.hht import HHT
from mechsim.multibody.rotation import matrix_from_xyz
from tests.conftest import CASES

BLDC = (CASES / "stewart_bldc.yaml").read_text()
R_EQ, L_EQ, ROTOR = 2 * 0.12, 2 * 0.25e-3, 61.7e-6  # the two conducting phases in series; rotor+clutch+screw


def _case(duration="2 s", step="0.5 ms", output="1 ms", **replace):
    text = BLDC.replace("duration: 2 s", f"duration: {duration}").replace("step: 0.5 ms}", f"step: {step}}}")
    text = text.replace("output_step: 1 ms", f"output_step: {output}")
    for old, new in replace.items():
        assert old in text
        text = text.replace(old, new)
    return mechsim.case_from_text(text)


@pytest.fixture(scope="module")
def short_run():
    """0.6 s with every HHT step recorded (the energy integrals need every held voltage)."""
    case = _case(duration="0.6 s", output="0.5 ms")
    return case, mechsim.build_system(case), mechsim.simulate(case).runs["heave_roll"]


def test_the_drives_add_their_signals_with_units(short_run):
    _, _, run = short_run
    for i in range(1, 7):
        for name, unit in ((f"leg{i}:motor_current", "A"), (f"leg{i}:motor_torque", "N*m"), (f"leg{i}:motor_speed", "rad/s"),
                           (f"leg{i}:motor_voltage", "V"), (f"leg{i}:position_error", "m"), (f"leg{i}:force", "N"),
                           (f"leg{i}:length", "m"), (f"upper{i}:Fy", "N")):
            assert run.unit(name) == unit, name
    # the drive's stroke is the leg's: the leg length minus its initial length (rigid screw)
    for i in range(1, 7):
        np.testing.assert_allclose(run[f"leg{i}:stroke"], run[f"leg{i}:length"] - run[f"leg{i}:length"][0], atol=1e-12)
        # torque = 2 K_fp i
        np.testing.assert_allclose(run[f"leg{i}:motor_torque"], 0.052 * run[f"leg{i}:motor_current"], rtol=1e-12)


def test_the_tracking_error_is_the_inverse_kinematics_stroke_minus_the_legs_extension(short_run):
    # set-point: the pose trajectory's strokes by inverse kinematics; stroke: the leg's length change
    _, system, run = short_run
    for i in range(1, 7):
        assert run.unit(f"leg{i}:tracking_error") == "m"
        setpoint = system.strokes[i - 1].sample(run.time)[0]
        extension = run[f"leg{i}:length"] - run[f"leg{i}:length"][0]
        np.testing.assert_allclose(run[f"leg{i}:tracking_error"], setpoint - extension, atol=1e-12)
        # position_error is the position loop's own (against its feedback held over 5 ms): larger by the sawtooth
        assert np.max(np.abs(run[f"leg{i}:position_error"])) > np.max(np.abs(run[f"leg{i}:tracking_error"]))


def _energy_terms(case, system, run, start: int = 1):
    """The energy flows from record ``start`` on: the first controller sample, where the voltage jumps
    from 0 and the current rises through a curve the trapezoidal rule on the records cannot follow,
    is left out."""
    t = run.time[start:]
    dt = np.diff(t)

    def trapezoid(y):
        return float(np.sum(0.5 * (y[1:] + y[:-1]) * dt))

    terms = dict(electrical=0.0, joule=0.0, commutation=0.0, loss=0.0, stored=0.0, to_legs=0.0)
    for i in range(1, 7):
        def signal(name):
            return run[f"leg{i}:{name}"][start:]

        u, current, speed = signal("motor_voltage"), signal("motor_current"), signal("v:rotor")
        terms["electrical"] += float(np.sum(u[:-1] * 0.5 * (current[1:] + current[:-1]) * dt))  # voltage held per step
        terms["joule"] += trapezoid(R_EQ * current**2)
        # the modified model's commutation drop: L di/dt gets -L k_q |w| i, a voltage L k_q |w| i
        terms["commutation"] += trapezoid(-L_EQ * signal("bldc_commutation:force") * current)
        terms["loss"] += trapezoid(-signal("loss_rotor_nut:force") * speed)
        terms["stored"] += 0.5 * L_EQ * (current[-1]**2 - current[0]**2) + 0.5 * ROTOR * (speed[-1]**2 - speed[0]**2)
        terms["to_legs"] += trapezoid(signal("drive") * signal("stroke_rate"))
    model = system.model
    tables = model.tables

    def mechanical(k):
        total = 0.0
        for b, body in enumerate(model.body_names):
            v = np.array([run[f"{body}:v{a}"][k] for a in "xyz"])
            w = np.array([run[f"{body}:w{a}"][k] for a in "xyz"])
            x = np.array([run[f"{body}:{a}"][k] for a in "xyz"])
            rotation = matrix_from_xyz([run[f"{body}:r{a}"][k] for a in "xyz"])
            total += (0.5 * tables.mass[b] * v @ v + 0.5 * w @ rotation @ tables.jbody[b] @ rotation.T @ w
                      - tables.mass[b] * x @ tables.gravity)
        return total

    terms["platform"] = mechanical(-1) - mechanical(start)
    return terms


def test_energy_in_equals_losses_stored_energy_and_the_platforms_energy(short_run):
    # electrical energy in = Joule + commutation + screw loss + stored (inductance, rotor) + work on the legs,
    # and the work on the legs = the change of the platform's kinetic and potential energy
    case, system, run = short_run
    terms = _energy_terms(case, system, run)
    balance = terms["electrical"] - terms["joule"] - terms["commutation"] - terms["loss"] - terms["stored"] - terms["to_legs"]
    assert terms["electrical"] > 1.0 and terms["to_legs"] != 0.0
    # residual: the trapezoidal integrals of the 0.5 ms records (second order: see the slow test); measured 1.6e-5
    assert abs(balance) <= 1e-4 * terms["electrical"]
    assert abs(terms["to_legs"] - terms["platform"]) <= 1e-3 * abs(terms["to_legs"])


@pytest.mark.slow
def test_the_energy_balance_closes_at_second_order_in_the_step():
    residuals = []
    for step, per_sample in (("0.5 ms", 1), ("0.25 ms", 2)):
        case = _case(duration="0.4 s", step=step, output=step)
        system = mechsim.build_system(case)
        # from the end of the first controller sample (the voltage's jump from 0)
        terms = _energy_terms(case, system, mechsim.simulate(case).runs["heave_roll"], start=per_sample)
        residuals.append((terms["electrical"] - terms["joule"] - terms["commutation"] - terms["loss"] - terms["stored"]
                          - terms["platform"]) / terms["electrical"])
    assert abs(residuals[1]) <= 2e-5
    assert abs(residuals[0] / residuals[1]) >= 3.0  # 4 for second order


def test_leg_forces_differ_from_the_prescribed_motions_by_the_tracking_errors_inertia(short_run):
    # the platform along the same pose trajectory with rigidly prescribed strokes (driving constraints)
    case, system, run = short_run
    model = system.platform.system(system.strokes).assemble()
    sim = HHT(model, step=0.5e-3, alpha=-0.1)
    sim.advance(run.time[-1])
    prescribed = system.platform.signals(sim.result())
    np.testing.assert_allclose(prescribed.time, run.time, atol=1e-12)
    rows = np.array([model.driver_rows[f"leg{i}"][0] for i in range(1, 7)])
    coupled = np.column_stack([run[f"leg{i}:drive"] for i in range(1, 7)])
    ideal = np.column_stack([prescribed[f"leg{i}:drive"] for i in range(1, 7)])
    # the tracking error's acceleration: the drives' stroke accelerations minus the set-points'
    error_acceleration = (np.column_stack([run[f"leg{i}:a:nut"] for i in range(1, 7)])
                          - np.column_stack([s.sample(run.time)[2] for s in system.strokes]))
    explained = np.zeros_like(coupled)
    for k in range(0, run.time.size, 4):
        e = model.evaluate(prescribed.q[k], prescribed.v[k], run.time[k])
        rhs = np.concatenate([e["forces"], e["gamma"]])
        base = np.linalg.solve(e["saddle"], rhs)
        mass = np.zeros((6, 6))  # leg-space mass: driving force per unit stroke acceleration
        for j, row in enumerate(rows):
            unit = rhs.copy()
            unit[model.n + row] += 1.0
            mass[:, j] = -(np.linalg.solve(e["saddle"], unit) - base)[model.n + rows]
        explained[k] = mass @ error_acceleration[k]
    picked = np.arange(0, run.time.size, 4)
    difference = (coupled - ideal)[picked]
    residual = difference - explained[picked]
    assert np.max(np.abs(difference)) > 0.05  # the tracking error is felt
    assert np.sqrt(np.mean(residual**2)) <= 0.02 * np.sqrt(np.mean(difference**2))
    assert np.max(np.abs(residual)) <= 0.02 * np.max(np.abs(difference))


def test_currents_stay_within_the_drive_limit(bundled_result):
    run = bundled_result("stewart_bldc").simulate.runs["heave_roll"]
    peak = max(np.max(np.abs(run[f"leg{i}:motor_current"])) for i in range(1, 7))
    assert 1.0 < peak <= 12.0
    assert any(note.startswith(f"largest motor current {peak:.4g} A") and "EXCEEDED" not in note for note in run.notes)
    # tracking: within 0.2 mm of the inverse-kinematics strokes over the whole run, and the run's note
    # states that largest error (the figure plots the same signal)
    errors = [np.max(np.abs(run[f"leg{i}:tracking_error"])) for i in range(1, 7)]
    assert max(errors) < 2e-4
    leg = int(np.argmax(errors)) + 1
    assert f"largest tracking error (stroke set-point minus stroke) {max(errors):.3g} m (leg {leg})" in run.notes
    # the case's description: both peaks are in the first 20 ms (the drives start at zero current)
    assert run.time[np.argmax(np.abs(run[f"leg{leg}:tracking_error"]))] < 0.02
    current_leg = max(range(1, 7), key=lambda i: np.max(np.abs(run[f"leg{i}:motor_current"])))
    assert run.time[np.argmax(np.abs(run[f"leg{current_leg}:motor_current"]))] < 0.02
    assert "10.4 A" in BLDC and "0.15 mm" in BLDC and f"{peak:.3g}" == "10.4" and f"{max(errors) * 1e3:.2g}" == "0.15"


def test_a_binding_current_limit_holds_the_set_point_and_is_flagged_when_the_current_overshoots():
    run = mechsim.simulate(_case(duration="0.3 s", **{"max_current: 12 A": "max_current: 4 A"})).runs["heave_roll"]
    setpoint = max(np.max(np.abs(run[f"leg{i}:current_setpoint"])) for i in range(1, 7))
    current = max(np.max(np.abs(run[f"leg{i}:motor_current"])) for i in range(1, 7))
    assert setpoint == pytest.approx(4.0, rel=1e-12)
    assert current <= 4.0 * 1.02  # the current loop overshoots its limited set-point a little
    flagged = [note for note in run.notes if note.startswith("largest motor current")]
    assert flagged and (("EXCEEDED" in flagged[0]) == (current > 4.0))


def test_stroke_pieces_are_quintics_through_their_end_conditions():
    piece = StrokePieces()
    piece.set(0.3, 0.3005, (1e-3, 2e-2, -0.5), (1.01e-3, 1.9e-2, 0.7))
    for t, want in ((0.3, (1e-3, 2e-2, -0.5)), (0.3005, (1.01e-3, 1.9e-2, 0.7))):
        value, rate, acceleration = (float(x[0]) for x in piece.sample(np.array([t])))
        np.testing.assert_allclose([value, rate, acceleration], want, rtol=1e-9, atol=1e-15)
        np.testing.assert_allclose(piece.at(t), want, rtol=1e-9, atol=1e-15)
    # the rate is the derivative of the value, the acceleration that of the rate (central differences)
    t = np.linspace(0.3, 0.3005, 11)[1:-1]
    h = 1e-8
    value, rate, acceleration = piece.sample(t)
    np.testing.assert_allclose(rate, (piece.sample(t + h)[0] - piece.sample(t - h)[0]) / (2 * h), rtol=1e-6)
    np.testing.assert_allclose(acceleration, (piece.sample(t + h)[1] - piece.sample(t - h)[1]) / (2 * h), rtol=1e-5)
