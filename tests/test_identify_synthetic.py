"""SYNTHETIC recovery: each method finds the parameters a two-mass axis and the SICOMAT 5M4S axis
were simulated with -- within 1 % from noise-free data, within its reported 3 standard
deviations from noisy data (seeded). The data are mechsim's own simulations (tests/identify_synthetic.py)."""

import importlib.util
import textwrap

import numpy as np
import pytest

import mechsim
from mechsim.case.paths import set_values
from tests.conftest import CASES
from tests.identify_synthetic import (FIVE_MASS_TRUTH, TWO_MASS_TRUTH, errors, experiment, five_mass, identification_case,
                                      parameters_yaml, two_mass)

NOISY = [pytest.param(False, id="noise-free"), pytest.param(True, id="noisy")]


def _check(result, truth, noisy: bool):
    found = errors(result, truth)
    for path, (relative, sigmas) in found.items():
        if noisy:
            assert abs(sigmas) < 3.0, f"{path}: {100 * relative:.3g} % off, {sigmas:.2f} standard deviations"
        else:
            assert abs(relative) < 0.01, f"{path}: {100 * relative:.3g} % off"
    return found


# ----------------------------------------------------------------------------- two masses
TWO_MASS_RUN = """
- name: experiment
  duration: DURATION
  reference: {type: sine, amplitude: 0.1 m, frequency: 0.5 Hz}
  disturbances: [{command: true, signal: {type: chirp, amplitude: 5, f0: 1 Hz, f1: 60 Hz, duration: DURATION}}]
"""
TWO_MASS_SIGNALS = """
file: record.csv
run: experiment
signals:
  x_motor: {source: x_motor, unit: m}
  x_load: {source: x_load, unit: m}
  force: {source: force, unit: N}
"""
#: the two-mass loop's period: at 10 kHz the central differences miss the chirp's 60 Hz by 0.05 %
#: in acceleration ((2 w h)^2/12; at 5 kHz the motor mass came out 0.1 % high, 1.3 standard deviations)
STEP = "0.1 ms"
#: IDIM-LS processing of the two-mass records (10 kHz): the mode at 18.8 Hz well inside the pass
#: band, the parallel filter's cut-off (200 Hz) at the positions' filter's, so the residual is white
TWO_MASS_PROCESSING = "processing: {filter: {order: 4, cutoff: 200 Hz}, skip_start: 100, skip_end: 100, decimate: 20, min_speed: 0.02}\n"


def _two_mass_record(tmp_path, noisy: bool, duration: str, seed: int):
    run = TWO_MASS_RUN.replace("DURATION", duration)
    noise = {"force": 0.5, "x_motor": 1e-7, "x_load": 1e-7} if noisy else None
    experiment(tmp_path, two_mass(3.0, STEP), run, {"x_motor": "x_motor", "x_load": "x_load", "force": "force"}, noise=noise,
               seed=seed)
    return run


@pytest.mark.parametrize("noisy", NOISY)
def test_idim_ls_recovers_a_two_mass_axis(tmp_path, noisy):
    """Both positions and the motor force measured; the samples where the motor friction is near
    rest are dropped (min_speed): there the Coulomb sign law is not the set-valued friction the
    simulation integrates (measured: with them, the friction estimates are 5 % off)."""
    run = _two_mass_record(tmp_path, noisy, "4 s", seed=15)
    ident = parameters_yaml(TWO_MASS_TRUTH, {k: 1.3 for k in TWO_MASS_TRUTH}) + "\nweighting: weighted\n" + TWO_MASS_PROCESSING
    result = mechsim.identify(identification_case(tmp_path, two_mass(3.0, STEP), run, TWO_MASS_SIGNALS, ident))
    _check(result, TWO_MASS_TRUTH, noisy)


def test_ordinary_least_squares_flags_unequal_residuals(tmp_path):
    """The force noise is in the motor's equations only: ordinary least squares pools them with the
    load's, quiet ones, and its standard deviations come out about sqrt(2) too small (measured over
    8 seeds: the errors scatter 1.2 to 1.65 times the reported standard deviations). It says so."""
    run = _two_mass_record(tmp_path, True, "4 s", seed=15)
    ident = parameters_yaml(TWO_MASS_TRUTH, {k: 1.3 for k in TWO_MASS_TRUTH}) + "\n" + TWO_MASS_PROCESSING
    result = mechsim.identify(identification_case(tmp_path, two_mass(3.0, STEP), run, TWO_MASS_SIGNALS, ident))
    assert any("ordinary least squares pools them" in note for note in result.notes)


@pytest.mark.slow
@pytest.mark.parametrize("noisy", NOISY)
def test_output_error_recovers_a_two_mass_axis(tmp_path, noisy):
    """DIDIM: the simulated motor force against the measured one, from the IDIM-LS estimates."""
    run = _two_mass_record(tmp_path, noisy, "2 s", seed=16)
    ident = ("method: output-error\nsignals: [force]\n" + parameters_yaml(TWO_MASS_TRUTH, {k: 1.2 for k in TWO_MASS_TRUTH}, bounds=True)
             + "\n" + TWO_MASS_PROCESSING)
    result = mechsim.identify(identification_case(tmp_path, two_mass(3.0, STEP), run, TWO_MASS_SIGNALS, ident))
    assert result.options["converged"]
    found = _check(result, TWO_MASS_TRUTH, noisy)
    if not noisy:  # the simulation fitted to itself: exact up to the optimiser's tolerance
        assert max(abs(e) for e, _ in found.values()) < 1e-4


@pytest.mark.parametrize("noisy", NOISY)
def test_frf_fit_recovers_a_two_mass_axis(tmp_path, noisy):
    """The position held, a periodic chirp on the command (20 kHz loop, so the sampled force is
    near the band-limited one the continuous model takes), H1 from the motor force to the motor
    velocity: collocated, so it shows the antiresonance that separates the two masses. Linear model:
    no Coulomb friction in this experiment."""
    model = two_mass(0.0, "50 us")
    run = """
- name: experiment
  duration: 5 s
  output_step: 1 ms
  reference: {type: constant, value: 0 m}
  disturbances: [{command: true, signal: {type: chirp, amplitude: 20, f0: 2 Hz, f1: 200 Hz, duration: 1 s, periods: 5}}]
"""
    noise = {"force": 0.01, "v_motor": 1e-3} if noisy else None
    experiment(tmp_path, model, run, {"force": "force", "v_motor": "v_motor"}, noise=noise, seed=17)
    truth = {k: v for k, v in TWO_MASS_TRUTH.items() if not k.endswith("coulomb")}
    ident = ("method: frf\nfrf: {input: force, output: v_motor, segment: 1 s, overlap: 0, window: boxcar, skip: 1 s, "
             "band: [2 Hz, 150 Hz]}\n" + parameters_yaml(truth, {k: 1.25 for k in truth}))
    signals = "file: record.csv\nrun: experiment\nsignals:\n  force: {source: force, unit: N}\n  v_motor: {source: v_motor, unit: m/s}\n"
    result = mechsim.identify(identification_case(tmp_path, model, run, signals, ident))
    _check(result, truth, noisy)
    (mode,) = result.modes
    np.testing.assert_allclose(mode["frequency_hz"], np.sqrt(2.0e4 * (1 / 2.0 + 1 / 5.0)) / (2 * np.pi), rtol=0.01)
    assert mode["measured_hz"] == pytest.approx(mode["frequency_hz"], abs=1.0)  # 1 Hz bins


# ----------------------------------------------------------------------------- SICOMAT 5M4S
FIVE_MASS_RUN = """
- name: experiment
  duration: DURATION
  reference: {type: trapezoid, distance: DISTANCE, max_velocity: 0.5, max_acceleration: 5.0, time: 0.02 s}
  disturbances: [{command: true, signal: {type: chirp, amplitude: 3, f0: 5 Hz, f1: 300 Hz, duration: DURATION}}]
"""


@pytest.mark.slow
@pytest.mark.parametrize("noisy", NOISY)
def test_idim_ls_recovers_the_5m4s_axis(tmp_path, noisy):
    """Every body's position measured (noise 1 nm when noisy), the motor force (noise 2 N).
    The loop runs at 64 kHz here: the inverse model's central differences miss the load mode
    (160 Hz) by about (2 w h)^2/12 in acceleration -- measured: 3 % on the load branch at the
    axis' 8 kHz, 0.2 % at 32 kHz, 0.05 % at 64 kHz. Weighted least squares: the equations of the
    structure and the secondary (springs of 1e9 and 1e12 N/m on nanometre noise) are far noisier."""
    model = five_mass(True, step="15.625e-6 s")
    run = FIVE_MASS_RUN.replace("DURATION", "1 s").replace("DISTANCE", "0.1 m")
    bodies = ("structure", "secondary", "primary", "sensor", "load")
    noise = {"force": 2.0, **{f"x_{b}": 1e-9 for b in bodies}} if noisy else None
    columns = {f"x_{b}": f"{b}_position" for b in bodies} | {"force": "motor_force"}
    experiment(tmp_path, model, run, columns, noise=noise, seed=18)
    truth = FIVE_MASS_TRUTH | {"model.friction[0].coulomb": 42.0}
    keys = ["model.bodies[primary].mass", "model.bodies[load].mass", "model.couplings[k_load].stiffness",
            "model.couplings[k_load].damping", "model.friction[0].viscous", "model.friction[0].coulomb"]
    ident = (parameters_yaml(truth, {k: 1.2 for k in keys}) + "\nweighting: weighted\n"
             "processing: {filter: {order: 4, cutoff: 800 Hz}, skip_start: 640, skip_end: 640, decimate: 32, min_speed: 0.01}\n"
             f"signals: [{', '.join(f'{b}_position' for b in bodies)}, motor_force]\n")
    signals = "file: record.csv\nrun: experiment\nsignals:\n" + "".join(
        f"  {b}_position: {{source: x_{b}, unit: m}}\n" for b in bodies) + "  motor_force: {source: force, unit: N}\n"
    result = mechsim.identify(identification_case(tmp_path, model, run, signals, ident))
    _check(result, truth, noisy)


@pytest.mark.slow
@pytest.mark.parametrize("noisy", NOISY)
def test_output_error_recovers_the_5m4s_axis(tmp_path, noisy):
    """The closed-loop axis at its 8 kHz: only the motor force and the scale head are measured,
    so the fit starts from the initial values (IDIM-LS would need every body's position)."""
    model = five_mass(False)
    run = FIVE_MASS_RUN.replace("DURATION", "0.4 s").replace("DISTANCE", "0.05 m")
    experiment(tmp_path, model, run, {"x_sensor": "sensor_position", "force": "motor_force"},
               noise={"force": 2.0} if noisy else None, seed=19)
    keys = ["model.bodies[load].mass", "model.couplings[k_load].stiffness", "model.couplings[k_load].damping",
            "model.friction[0].viscous"]
    ident = ("method: output-error\noutput_error: {start: initial, max_evaluations: 200}\nsignals: [motor_force]\n"
             + parameters_yaml(FIVE_MASS_TRUTH, {k: 1.1 for k in keys}, bounds=True))
    signals = ("file: record.csv\nrun: experiment\nsignals:\n  sensor_position: {source: x_sensor, unit: m}\n"
               "  motor_force: {source: force, unit: N}\n")
    result = mechsim.identify(identification_case(tmp_path, model, run, signals, ident))
    assert result.options["converged"]
    _check(result, FIVE_MASS_TRUTH, noisy)


def _generator():
    spec = importlib.util.spec_from_file_location("make_5m4s_chirp_synthetic", CASES / "data" / "make_5m4s_chirp_synthetic.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_frf_fit_recovers_the_5m4s_axis_from_the_bundled_noisy_records(bundled_result):
    """cases/sicomat_5m4s_frf_synthetic.yaml: its records carry 3 % output noise (seeds 15, 16)."""
    result = bundled_result("sicomat_5m4s_frf_synthetic").identify
    _check(result, FIVE_MASS_TRUTH, noisy=True)
    assert result.validation.relative_error < 1.2 * result.relative_error
    fitted = {m["number"]: m for m in result.modes}
    # the load mode and the sensor mode show in the head's response; the structure's does not
    assert fitted[3]["measured_hz"] is not None and fitted[4]["measured_hz"] is not None and fitted[2]["measured_hz"] is None
    np.testing.assert_allclose(fitted[4]["measured_hz"], fitted[4]["frequency_hz"], atol=1.0)


def test_frf_fit_recovers_the_5m4s_axis_from_noise_free_records(tmp_path):
    generator = _generator()
    case = mechsim.load_case(CASES / "sicomat_5m4s_frf_synthetic.yaml")
    files = {}
    for name, (run, seed) in generator.RECORDS.items():
        np.savez(tmp_path / name, **generator.record(case, run, seed, noise={}))
        files[name] = str(tmp_path / name)
    names = list(generator.RECORDS)
    case = set_values(case, {"measurement.file": files[names[0]],
                             "analyses.identify.validation.measurement.file": files[names[1]]})
    result = mechsim.identify(case)
    _check(result, FIVE_MASS_TRUTH, noisy=False)
    assert result.relative_error < 1e-3 and result.validation.relative_error < 1e-3


def test_the_bundled_5m4s_records_are_what_the_generator_makes(tmp_path):
    """The .npz files of the synthetic case are reproducible: the generator's first record, made
    again, has the same samples (the noise seeded)."""
    generator = _generator()
    case = mechsim.load_case(CASES / "sicomat_5m4s_frf_synthetic.yaml")
    name, (run, seed) = next(iter(generator.RECORDS.items()))
    again = generator.record(case, run, seed)
    with np.load(CASES / "data" / name) as stored:
        for key in ("t", "force", "velocity"):
            np.testing.assert_allclose(stored[key], again[key], rtol=1e-12, atol=1e-15)


def test_two_mass_helper_case_is_valid():
    case = mechsim.case_from_text("name: x\n" + textwrap.dedent(two_mass()))
    assert mechsim.build_system(case).linear.n_dof == 2


def test_output_error_recovers_a_backlash_width(tmp_path):
    """A 1 mm dead zone in the belt: not linear in the inverse model (IDIM-LS refuses it), found by
    output error from the motor force alone, with the belt's stiffness and the load's mass."""
    model = two_mass(3.0, "0.2 ms").replace("damping: 15 N*s/m}", "damping: 15 N*s/m, backlash: 1 mm}")
    run = TWO_MASS_RUN.replace("DURATION", "2 s")
    experiment(tmp_path, model, run, {"x_load": "x_load", "force": "force"})
    truth = {"model.couplings[k_belt].backlash": 1e-3, "model.couplings[k_belt].stiffness": 2e4, "model.bodies[load].mass": 5.0}
    ident = ("method: output-error\noutput_error: {start: initial}\nsignals: [force]\n"
             + parameters_yaml(truth, {k: 1.2 for k in truth}, bounds=True))
    signals = "file: record.csv\nrun: experiment\nsignals:\n  x_load: {source: x_load, unit: m}\n  force: {source: force, unit: N}\n"
    result = mechsim.identify(identification_case(tmp_path, model, run, signals, ident))
    assert result[next(iter(truth))].unit == "m"
    found = _check(result, truth, noisy=False)
    assert max(abs(e) for e, _ in found.values()) < 1e-4


SINES = ((2.0, 0.3), (4.5, 1.1), (7.0, 2.0), (13.0, 0.7))  # Hz, rad: a multisine force of 10 N each


@pytest.mark.slow
def test_output_error_open_loop_is_curve_fit_on_scipy_s_simulation(tmp_path):
    """Open loop, against an independent simulator and an independent fit: a grounded
    mass-spring-damper driven by a multisine force, its position computed by scipy.signal.lsim
    (1/(m s^2 + c s + k) at 0.1 ms, the force linear between samples: 2e-6 of it off the sines)
    plus 0.5 % white noise (seeded). Output error on the position, from 10-15 % off, gives
    scipy.optimize.curve_fit's estimates with lsim as the model (to 5 % of their standard
    deviations), its standard deviations (to 2 %: finite-difference sensitivities) and
    correlations (to 0.03), and the truth within 3 of those standard deviations."""
    from scipy import signal
    from scipy.optimize import curve_fit

    m, c, k = 3.0, 12.0, 4.0e3  # kg, N*s/m, N/m: 5.8 Hz, damping ratio 0.055
    fine = np.arange(0.0, 1.0 + 1e-9, 1e-4)
    force = sum(10.0 * np.sin(2 * np.pi * f * fine + phase) for f, phase in SINES)

    def position(_, mass, damping, stiffness):  # lsim's position at the record's 1 ms samples
        return signal.lsim(([1.0], [mass, damping, stiffness]), force, fine)[1][::10]

    x = position(None, m, c, k)
    x = x + 0.005 * np.std(x) * np.random.default_rng(20).standard_normal(x.size)
    np.savetxt(tmp_path / "record.csv", np.column_stack([fine[::10], x]), fmt="%.17g", delimiter=",", header="t,x",
               comments="")
    truth = {"model.bodies[mass].mass": m, "model.couplings[spring].damping": c, "model.couplings[spring].stiffness": k}
    sines = "".join(f"\n      - {{input: F, signal: {{type: sine, amplitude: 10 N, frequency: {f} Hz, phase: {phase}}}}}"
                    for f, phase in SINES)
    case = tmp_path / "open_loop.yaml"
    case.write_text(f"""name: open_loop
description: SYNTHETIC record computed by scipy.signal.lsim (tests)
model:
  type: lumped
  bodies: [{{name: mass, mass: {m!r}}}]
  couplings: [{{name: spring, between: [ground, mass], stiffness: {k!r}, damping: {c!r}}}]
  inputs: [{{name: F, force_on: mass}}]
  outputs: [{{name: x, position_of: mass}}]
analyses:
  simulate:
    duration: 1 s
    output_step: 1 ms
    solver: {{method: variable, rtol: 1.0e-7, atol: 1.0e-13}}  # 1.2e-6 of the position off lsim's
    disturbances:{sines}
  identify:
    method: output-error
    signals: [x]
    output_error: {{start: initial, max_evaluations: 80}}
{textwrap.indent(parameters_yaml(truth, dict(zip(truth, (1.1, 1.15, 0.9))), bounds=True), "    ")}
measurement:
  file: record.csv
  time: t
  signals: {{x: {{source: x, unit: m}}}}
""", encoding="utf-8")
    result = mechsim.identify(mechsim.load_case(case))
    assert result.options["converged"]
    starts = [p.initial for p in result.parameters]
    popt, pcov = curve_fit(position, None, x, p0=starts)
    std = np.sqrt(np.diag(pcov))
    estimates = np.array([result[path].value for path in truth])
    # measured: 0.021, 0.001, 0.020 standard deviations (3.6e-6 of m and k, whose relative std is 1.7e-4): the two
    # simulators differ by 1.2e-6, the fit stops at a relative change of 1e-5
    np.testing.assert_allclose((estimates - popt) / std, 0.0, atol=0.05)
    # the sensitivities by forward differences of the simulation (relative step 1e-3): measured 1.4 % on the standard
    # deviations of m and k (correlated at 0.94, which magnifies the sensitivities' error), 0.05 % on c's
    np.testing.assert_allclose([result[path].std for path in truth], std, rtol=0.02)
    np.testing.assert_allclose(result.correlation, pcov / np.outer(std, std), rtol=0, atol=0.03)
    assert np.all(np.abs(estimates - list(truth.values())) < 3 * std)
    assert result.estimation.initial_relative_error > 0.1
