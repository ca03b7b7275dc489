"""Margins that never contradict themselves, tunings that meet what they report, and runs that keep
what succeeded -- against python-control and dense independent sweeps."""

import math
import subprocess
import sys

import numpy as np
import pytest

from mechsim import api
from mechsim.analysis.frequency import Cascade, margins
from mechsim.errors import AnalysisError, CaseError
from mechsim.pipeline import build_system, control_setup
from tests.conftest import CASES


def resonant_loop(s):
    """A PI-like loop on a rigid body with a lightly damped resonance above the crossover whose peak
    crosses 0 dB again with its phase far from -180 deg (phase-stabilised)."""
    wr, zeta = 300.0, 0.01
    return 100.0 * (s + 20.0) / (s ** 2 * (s / 2000.0 + 1.0)) * wr ** 2 / (s ** 2 + 2 * zeta * wr * s + wr ** 2)


def test_every_crossover_found_with_its_margin_against_a_dense_sweep():
    grid = np.geomspace(1.0, 1e5, 4000)
    got = margins(lambda w: resonant_loop(1j * w), grid)
    # independent: a dense sweep, crossings by sign change, linear interpolation of the phase
    dense = np.geomspace(1.0, 1e5, 2_000_000)
    values = resonant_loop(1j * dense)
    above = np.abs(values) > 1
    found = np.nonzero(above[:-1] != above[1:])[0]
    assert len(found) == len(got.crossovers) == 3
    for k, crossover in zip(found, got.crossovers):
        w = math.sqrt(dense[k] * dense[k + 1])
        pm = (math.degrees(np.angle(resonant_loop(1j * w))) % 360.0) - 180.0
        np.testing.assert_allclose(crossover.frequency_rad_s, w, rtol=1e-5)
        np.testing.assert_allclose(crossover.phase_margin_deg, pm, atol=1e-3)
        np.testing.assert_allclose(crossover.delay_margin_s, math.radians(pm % 360.0) / w, rtol=1e-4)
    # python-control's choice of the headline: the crossover with the smallest |PM|
    import control

    gm, pm, sm, wg, wc, ws = control.stability_margins(control.tf([100 * 300 ** 2, 100 * 20 * 300 ** 2],
                                                                 np.polymul([1 / 2000, 1, 0, 0], [1, 6, 300 ** 2])))
    np.testing.assert_allclose(got.phase_margin_deg, pm, atol=1e-6)
    np.testing.assert_allclose(got.crossover_rad_s, wc, rtol=1e-6)
    np.testing.assert_allclose(got.gain_margin_db, 20 * math.log10(gm), rtol=1e-6)
    assert got.delay_margin_s == min(c.delay_margin_s for c in got.crossovers) > 0


@pytest.mark.slow
def test_sampled_loop_crossovers_against_python_control():
    """The 5M4S axis's sampled speed loop: python-control evaluates the same discrete state-space
    loop on a dense grid up to Nyquist; every crossover it shows is one of ours, at our frequency
    |L| = 1 and our phase margin."""
    import control

    case = api.load_case(CASES / "sicomat_5m4s_axis.yaml")
    plant, controller = control_setup(case, build_system(case))
    cascade = Cascade(plant, controller)
    loop = cascade.system("speed", "open")
    ours = api.frequency_analysis(case).loops["speed"].margins
    sys_ = control.ss(loop.a, loop.b, loop.c, loop.d, loop.dt)
    dense = np.geomspace(1.0, math.pi / loop.dt * (1 - 1e-9), 400_000)
    values = sys_(np.exp(1j * dense * loop.dt))
    above = np.abs(values) > 1
    found = dense[np.nonzero(above[:-1] != above[1:])[0]]
    assert len(found) == len(ours.crossovers) >= 1
    for w, crossover in zip(found, ours.crossovers):
        np.testing.assert_allclose(crossover.frequency_rad_s, w, rtol=1e-4)
        value = sys_(np.exp(1j * crossover.frequency_rad_s * loop.dt))
        np.testing.assert_allclose(abs(value), 1.0, rtol=1e-9)
        np.testing.assert_allclose(crossover.phase_margin_deg, (math.degrees(np.angle(value)) % 360) - 180, atol=1e-9)


@pytest.mark.slow
def test_time_approach_meets_the_margins_it_reports():
    """5M4S axis: the overshoot procedure alone pushes a resonance through 0 dB (PM -20 deg there,
    GM 5.4 dB); the result must meet the margins it reports (min_phase_margin 30 deg, 6 dB) or say
    it does not."""
    result = api.tune(CASES / "sicomat_5m4s_axis.yaml", method="time")
    speed, position = result.optimised.speed, result.optimised.position
    assert result.feasible, result.unmet
    assert speed.stable and speed.phase_margin_deg >= 30 and speed.gain_margin_db >= 6
    assert position.phase_margin_deg >= 30 and position.gain_margin_db >= 6
    assert 2.0 * 0.9 <= position.overshoot_percent <= 2.0 * 1.1  # the overshoot target still holds
    assert speed.delay_margin_s > 0
    assert any("lowered" in note for note in result.notes)


@pytest.mark.slow
def test_an_ordinary_belt_drive_is_tuned_and_runs_with_its_gains():
    """Motor, 3:1 belt, 20 mm pulley, 2e5 N/m belt, 5 kg: the frequency approach reaches 45 +- 1 deg
    at the SICOMAT bandwidth 2 pi f1 / 4 (it ran ti up to 1e11 s before); the bundled case carries the
    tuned gains and its move tracks with the current within the drive's limit."""
    case = api.load_case(CASES / "belt_drive.yaml")
    result = api.tune(case)
    f1 = api.modal_analysis(case).first_flexible().frequency_hz
    w_speed = 2 * math.pi * f1 / 4
    assert result.feasible, result.unmet
    assert abs(result.optimised.speed.phase_margin_deg - 45.0) <= 1.0
    np.testing.assert_allclose(result.optimised.speed.crossover_rad_s, w_speed, rtol=0.02)
    gains = result.optimised.gains
    control = case.spec.control
    np.testing.assert_allclose([gains.kp, gains.ti, gains.kv], [control.speed.kp, control.speed.ti, control.position.gain], rtol=0.01)
    run = api.simulate(case).runs["move"]
    assert abs(run["position_error"][-1]) < 1e-4  # 0.2 % of the 50 mm move, 0.38 s after it ends
    assert np.max(np.abs(run["motor_current"])) <= 12.0 + 1e-9


CONTROLLED = [p for p in sorted(CASES.glob("*.yaml")) if "control:" in p.read_text()]


@pytest.mark.slow
@pytest.mark.parametrize("path", CONTROLLED, ids=lambda p: p.stem)
@pytest.mark.parametrize("method", ["frequency", "time"])
def test_every_case_through_frequency_and_tune_without_an_internal_error(path, method):
    """Either a result (a feasible tuning, or the best compromise with what it misses) or an
    AnalysisError saying why -- never another exception."""
    case = api.load_case(path)
    if case.model.type in ("stewart", "multibody"):  # no single drive train's loops: the case's error, at its key
        with pytest.raises(CaseError, match="the loops of a stewart model's drives are not analysed yet"):
            api.frequency_analysis(case)
        with pytest.raises(CaseError, match="not analysed yet"):
            api.tune(case, method=method)
        return
    try:
        analysis = api.frequency_analysis(case)
    except AnalysisError:
        analysis = None
    if analysis is not None:
        for loop in analysis.loops.values():
            m = loop.margins
            assert m.delay_margin_s is None or m.delay_margin_s >= 0
            assert not (loop.stable and m.phase_margin_deg is not None and m.delay_margin_s == 0)
    try:
        result = api.tune(case, method=method)
    except AnalysisError as error:
        assert str(error)
        return
    assert result.feasible or result.unmet


def test_run_keeps_what_succeeded_when_an_analysis_fails(tmp_path):
    """A rigid axis cannot be tuned by the frequency approach (no flexible mode): `mechsim run` still
    writes the modal and simulation results, marks the failed analysis and exits 3."""
    case = tmp_path / "rigid.yaml"
    case.write_text("""
model:
  type: lumped
  bodies: [{name: load, mass: 95 kg}]
  friction: [{body: load, viscous: 200 N*s/m}]
  inputs: [{name: force, force_on: load}]
  outputs: [{name: position, position_of: load}, {name: velocity, velocity_of: load}]
actuator: {type: force_source, input: force, gain: 35, max_command: 10}
control:
  type: cascade
  sample_time: 1 ms
  position: {measured: position, gain: 160}
  speed: {measured: velocity, structure: PI, kp: 200, ti: 20 ms}
analyses:
  modal: {}
  tune: {method: frequency}
  simulate: {duration: 0.1 s, reference: {type: step, value: 1 mm}}
""")
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "mechsim", "-q", "run", str(case), "-o", str(out), "--no-pdf"],
                          capture_output=True, text=True)
    assert done.returncode == 3, done.stderr
    assert "tune analysis failed: the model has no flexible mode" in done.stderr
    import json

    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "error" and set(summary["analyses"]) == {"modal", "simulate"}
    assert summary["failed_analyses"] == {"tune": "the model has no flexible mode"}
    assert "Analyses that failed" in (out / "report.html").read_text()
