"""Margins against closed forms and python-control; the sampled loop against a hand-built one;
SICOMAT's 5M4S tuning targets; tuned overshoot confirmed by the time-domain engine."""

import dataclasses
import json
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from mechsim import api
from mechsim.analysis.frequency import Cascade, frequency_analysis, margins, step_info
from mechsim.analysis.modal import modal_analysis
from mechsim.analysis.simulate import simulate
from mechsim.analysis.tune import TuneOptions, tune
from mechsim.case import case_from_text, load_case
from mechsim.errors import AnalysisError
from mechsim.control.cascade import build_controller
from mechsim.models.trajectory import Step
from mechsim.pipeline import build_system, control_setup
from tests.conftest import CASES

AXIS = CASES / "sicomat_5m4s_axis.yaml"


def test_first_order_plant_with_pure_delay():
    """L = K e^{-s tau}/(T s + 1): w_c = sqrt(K^2 - 1)/T, PM = pi - atan(w_c T) - w_c tau, DM = PM/w_c."""
    k, t, tau = 4.0, 0.5, 0.05

    def loop(w):
        return k / (1j * w * t + 1)

    grid = np.geomspace(1e-3, 1e3, 4000)
    m = margins(loop, grid, delay=tau)
    wc = math.sqrt(k * k - 1) / t
    pm = math.pi - math.atan(wc * t) - wc * tau
    assert m.crossover_rad_s == pytest.approx(wc, rel=1e-9)
    assert m.phase_margin_deg == pytest.approx(math.degrees(pm), abs=1e-7)
    assert m.delay_margin_s == pytest.approx(pm / wc, rel=1e-9)
    w180 = brentq(lambda w: math.atan(w * t) + w * tau - math.pi, 1.0, 1e3)
    assert m.gain_margin_db == pytest.approx(-20 * math.log10(k / math.hypot(w180 * t, 1)), abs=1e-7)


def test_double_integrator_with_pi_and_lead_agrees_with_python_control():
    import control

    k, ti, wz, wp = 40.0, 2.0, 3.0, 30.0
    s = control.tf("s")
    loop = k * (1 + 1 / (ti * s)) * (1 + s / wz) / (1 + s / wp) / s**2
    gm, pm, _, wpc, wgc, _ = control.stability_margins(loop)

    def response(w):
        return np.array([complex(loop(1j * x)) for x in np.atleast_1d(w)])

    m = margins(response, np.geomspace(1e-3, 1e4, 5000))
    assert m.phase_margin_deg == pytest.approx(pm, abs=1e-6)
    assert m.crossover_rad_s == pytest.approx(wgc, rel=1e-7)
    if np.isfinite(gm):
        assert m.gain_margin_db == pytest.approx(20 * math.log10(gm), abs=1e-6)
        assert m.phase_crossover_rad_s == pytest.approx(wpc, rel=1e-7)


def _continuous(case):
    """The 5M4S axis with a continuous controller (no sampling, no delay)."""
    control = dataclasses.replace(case.spec.control, sample_time=None, delay=0)
    control = dataclasses.replace(control, position=dataclasses.replace(control.position, resolution=None))
    return dataclasses.replace(case, spec=dataclasses.replace(case.spec, control=control))


def test_continuous_loop_margins_match_python_control():
    import control

    case = _continuous(load_case(AXIS))
    plant, controller = control_setup(case, build_system(case))
    cascade = Cascade(plant, controller)
    for loop in ("speed", "position"):
        open_loop = cascade.system(loop, "open")
        gm, pm, _, wpc, wgc, _ = control.stability_margins(control.ss(open_loop.a, open_loop.b, open_loop.c, open_loop.d))
        ours = frequency_analysis(plant, controller).loops[loop].margins
        # python-control finds margins from a polynomial form of the loop: for these 14-16 state
        # loops with a 1e12 N/m spring that is good to ~1e-5 relative, hence the tolerances; its own
        # frequency response confirms our crossover to round-off
        sys_ = control.ss(open_loop.a, open_loop.b, open_loop.c, open_loop.d)
        assert abs(complex(sys_(1j * ours.crossover_rad_s))) == pytest.approx(1.0, abs=1e-9)
        assert ours.phase_margin_deg == pytest.approx(pm, abs=0.02)
        assert ours.crossover_rad_s == pytest.approx(wgc, rel=1e-4)
        if np.isfinite(gm):
            # at our -180 deg crossing python-control's own response has phase -180 deg and our gain
            # margin; its polynomial-based crossing frequency is off by ~1 % here (phase 179.8 deg)
            at = complex(sys_(1j * ours.phase_crossover_rad_s))
            assert abs(abs(math.degrees(np.angle(at))) - 180.0) < 1e-4
            assert -20 * math.log10(abs(at)) == pytest.approx(ours.gain_margin_db, abs=1e-6)
            # python-control's polynomial margin moves with its backend: 25.86 dB when slycot (test extra,
            # for the reduction references) does the state-space -> polynomial conversion, 26.17 dB (= ours) without;
            # its own frequency response (above) confirms ours to 1e-6 dB
            assert ours.gain_margin_db == pytest.approx(20 * math.log10(gm), abs=0.5)


def test_sampled_speed_loop_equals_hand_built_transfer_function():
    """L(z) = kp (1 + T/(ti (z - 1))) z^-1 P_zoh(z), P from python-control's c2d (zoh)."""
    import control

    case = load_case(AXIS)
    plant, controller = control_setup(case, build_system(case))
    cascade = Cascade(plant, controller)
    h, kp, ti = controller.sample_time, controller.speed.kp, controller.speed.ti
    plant_c = control.ss(cascade.a, cascade.b[:, None], controller.speed.row[None, :], [[0.0]])
    plant_d = control.c2d(plant_c, h, method="zoh")
    omega = np.array([10.0, 126.0, 500.0, 3000.0, 20000.0])
    z = np.exp(1j * omega * h)
    p = np.array([complex(plant_d(zz)) for zz in z])
    expected = kp * (1 + h / (ti * (z - 1))) * z**-1 * p
    ours = cascade.system("speed", "open").siso(omega)
    np.testing.assert_allclose(ours, expected, rtol=1e-8)


def test_step_info_semantics():
    t = np.linspace(0, 10, 10001)
    zeta, wn = 0.3, 2.0
    wd = wn * math.sqrt(1 - zeta**2)
    y = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t))
    info = step_info(t, y, 1.0)
    assert info.overshoot_percent == pytest.approx(100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)), rel=1e-4)
    assert info.peak_time_s == pytest.approx(math.pi / wd, abs=2e-3)


@pytest.fixture(scope="module")
def tuned_axis():
    case = load_case(AXIS)
    system = build_system(case)
    plant, controller = control_setup(case, system)
    modal = modal_analysis(system.linear, rigid_body_modes=system.rigid_body_modes, damped=False)
    return case, plant, controller, tune(plant, controller, modal)


def test_5m4s_frequency_tuning_reaches_sicomat_targets(tuned_axis):
    """SICOMAT IV: first mode near 80 Hz, speed 45 deg at 2 pi f/4 (obtained 126 rad/s), position at 2 pi f/16."""
    _, _, _, result = tuned_axis
    f = result.mechanical_frequency_hz
    assert 75 < f < 85
    speed, position = result.optimised.speed, result.optimised.position
    assert speed.phase_margin_deg == pytest.approx(45.0, abs=1.0)
    assert speed.crossover_rad_s == pytest.approx(2 * math.pi * f / 4, rel=0.02)
    assert speed.gain_margin_db >= 6.0
    assert position.crossover_rad_s == pytest.approx(2 * math.pi * f / 16, rel=0.05)
    assert position.gain_margin_db >= 6.0 and position.phase_margin_deg >= 60.0
    assert result.initial is not None and result.iterations > 0


def test_tuned_overshoot_is_what_the_engine_simulates(tuned_axis):
    """The predicted speed-step overshoot of the tuned loop against the time-domain engine
    (speed loop alone, Coulomb friction off so the loop is the linear one the tuning saw)."""
    case, _, controller, result = tuned_axis
    predicted = result.optimised.speed.overshoot_percent
    text = AXIS.read_text().replace(", coulomb: 42 N}", "}")
    linear_case = case_from_text(text, str(AXIS), path=AXIS)
    system = build_system(linear_case)
    plant, _ = control_setup(linear_case, system)
    gains = result.optimised.gains
    speed_only = dataclasses.replace(linear_case.spec.control, position=None)
    speed_only = dataclasses.replace(speed_only, speed=dataclasses.replace(speed_only.speed, kp=gains.kp, ti=gains.ti))
    ctrl = build_controller(speed_only, plant)
    run = simulate(plant, ctrl, duration=0.15, reference=Step(0.01, time=0.0))
    v = run["sensor_velocity"]
    overshoot = 100 * (v.max() - 0.01) / 0.01
    assert overshoot == pytest.approx(predicted, abs=2.0)


@pytest.mark.slow
def test_time_approach_records_iterations_and_hits_its_targets():
    case = load_case(AXIS)
    system = build_system(case)
    plant, controller = control_setup(case, system)
    modal = modal_analysis(system.linear, rigid_body_modes=system.rigid_body_modes, damped=False)
    result = tune(plant, controller, modal, TuneOptions(method="time"))
    assert result.iterations == len(result.history) > 5
    stages = {h.stage for h in result.history}
    assert {"speed kp (ti large)", "speed ti", "position kv"} <= stages
    assert 20.0 <= result.optimised.speed.overshoot_percent <= 40.0
    assert result.optimised.position.overshoot_percent == pytest.approx(2.0, abs=0.3)


def test_infeasible_request_says_what_failed():
    """Conflicting requirements (a bandwidth at the resonance with 70 deg): the best compromise
    comes back with every requirement it misses and the gains reached (issue 17: not an error)."""
    case = load_case(AXIS)
    system = build_system(case)
    plant, controller = control_setup(case, system)
    modal = modal_analysis(system.linear, rigid_body_modes=system.rigid_body_modes, damped=False)
    result = tune(plant, controller, modal, TuneOptions(c_speed=1.05, phase_margin_speed_deg=70.0))
    assert not result.feasible
    assert any(("margin" in f or "crossover" in f) for f in result.unmet)
    assert any(n.startswith("requirements not met by the best compromise found (kp = ") for n in result.notes)


def test_cli_tune_json_and_write_back(cli, tmp_path):
    target = tmp_path / "tuned.yaml"
    result = cli("tune", AXIS, "--json", "-o", target)
    assert result.exit_code == 0, result.stderr
    document = json.loads(result.stdout)
    assert {"kp", "ti", "phase_margin_deg", "crossover_rad_s", "gain_margin_db"} <= set(document["speed_loop"])
    assert {"kv", "phase_margin_deg", "crossover_rad_s", "gain_margin_db"} <= set(document["position_loop"])
    assert isinstance(document["iterations"], int) and "speed_loop" in document["initial"]
    written = load_case(target)
    assert written.spec.control.speed.kp == pytest.approx(document["speed_loop"]["kp"], rel=1e-5)
    assert written.spec.control.speed.ti == pytest.approx(document["speed_loop"]["ti"], rel=1e-5)
    assert written.spec.control.position.gain == pytest.approx(document["position_loop"]["kv"], rel=1e-5)
    assert "# SICOMAT 5M4S axis in closed loop" in target.read_text()  # comments kept


def test_cli_frequency_json(cli):
    result = cli("frequency", AXIS, "--loop", "speed", "--json")
    assert result.exit_code == 0, result.stderr
    loops = json.loads(result.stdout)["loops"]
    assert set(loops) == {"speed"} and loops["speed"]["stable"] is True


def test_infeasible_tuning_prints_the_compromise_and_exits_1(cli, write_case):
    text = AXIS.read_text().replace("tune: {method: frequency, c_speed: 4,", "tune: {method: frequency, c_speed: 1.05,")
    text = text.replace("phase_margin_speed: 45 deg", "phase_margin_speed: 70 deg")
    path = write_case(text, "axis.yaml")
    result = cli("tune", path)
    assert result.exit_code == 1  # like a failed check: the compromise is printed, the requirements it misses fail
    assert "tuning requirement not met" in result.stderr and "Traceback" not in result.stderr
    assert "tuned" in result.stdout


def test_speed_loop_with_a_speed_from_position_matches_python_control():
    """EMPS's P speed loop on a speed derived from the quantized position by the two-tap FIR
    difference, (q_k - q_k-2) / (2T): margins against python-control on the same discrete loop,
    L(z) = kv gtau ZOH[1 / (s (M s + Fv))](z) (1 - z^-2) / (2 T), built independently here.
    (The speed loop used to read a zero position once the position loop was opened.)"""
    import control

    result = api.frequency_analysis(CASES / "emps.yaml", loops=("speed",))
    loop = result.loops["speed"]
    M, Fv, gtau, kv, T = 95.1089, 203.5034, 35.15065188248547, 243.45, 1e-3
    position = control.c2d(control.tf([1.0], [M, Fv, 0.0]), T, "zoh")
    fir = control.tf([1.0, 0.0, -1.0], [2 * T, 0.0, 0.0], T)
    gm, pm, wg, wc = control.margin(kv * gtau * position * fir)
    np.testing.assert_allclose(loop.margins.phase_margin_deg, pm, rtol=1e-6)
    np.testing.assert_allclose(loop.margins.crossover_rad_s, wc, rtol=1e-6)
    np.testing.assert_allclose(loop.margins.gain_margin_db, 20 * np.log10(gm), rtol=1e-6)
