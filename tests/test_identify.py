"""mechsim identify: the EMPS benchmark's published IDIM-LS results, output error (DIDIM), the CAN
capture, the written-back case, the JSON document, and bad input."""

import json

import numpy as np
import pytest

import mechsim
from mechsim.case import case_from_text, load_case
from mechsim.case.paths import get_value, set_values
from mechsim.errors import AnalysisError, CaseError
from tests.conftest import CASES, ROOT

REFERENCE = json.loads((ROOT / "tests" / "data" / "emps" / "EMPS_reference_values.json").read_text(encoding="utf-8"))
EMPS = CASES / "emps_identify.yaml"
OFFSET = "analyses.simulate[estimation].disturbances[offset].signal.value"
MASS, VISCOUS, COULOMB = "model.bodies[load].mass", "model.friction[load].viscous", "model.friction[load].coulomb"


@pytest.fixture(scope="module")
def emps():
    return mechsim.identify(load_case(EMPS))


def _printed(actual, published, digits: int = 4):
    """``actual`` is ``published`` to every digit the paper prints (half a unit of its last one)."""
    np.testing.assert_allclose(actual, published, rtol=0, atol=0.5 * 10.0 ** -digits * (1 + 1e-9))


def _paper_std(std: float, rows: int, parameters: int) -> float:
    """The paper's script scales (W^T W)^-1 by std(error)^2, normalised by r - 1; mechsim's
    sigma^2 by r - p."""
    return std * np.sqrt((rows - parameters) / (rows - 1))


def test_emps_idim_ls_gives_the_published_estimates_to_every_printed_digit(emps):
    """Janot, Gautier, Brunot (2019), section 3.4: the output of Script_IDIM_LS.m, printed to four
    decimals, reproduced digit for digit with the paper's processing as MATLAB runs it
    (cases/emps_identify.yaml: Butterworth 4 at 100 Hz forward and backward, central differences
    at the 1 ms sample period, 49 samples dropped, decimation by 10; convention matlab: MATLAB's
    filtfilt edges and decimate's kept samples). The paper's offset is ours with the opposite sign
    (ours acts on the load)."""
    published = REFERENCE["IDIM_LS_published"]
    assert emps.samples == 2480 and emps.method == "idim-ls"
    signs = {MASS: 1, VISCOUS: 1, COULOMB: 1, OFFSET: -1}
    for path, key in ((MASS, "M1"), (VISCOUS, "FV1"), (COULOMB, "FC1"), (OFFSET, "OF1")):
        value, std, relative = published[key]
        _printed(signs[path] * emps[path].value, value)
        _printed(_paper_std(emps[path].std, emps.samples, 4), std)
        _printed(emps[path].relative_std_percent * _paper_std(1.0, emps.samples, 4), relative)
    _printed(emps.condition_number, published["cond"])
    _printed(emps.residual_norm, published["error_norm"])
    _printed(emps.relative_error * 100, published["relerr_pct"])
    _printed(float(np.std(emps.estimation.residual, ddof=1)), published["err_std"])
    assert [p.unit for p in emps.parameters] == ["kg", "N*s/m", "N", "N"]


def test_emps_idim_ls_with_scipy_s_filters_is_within_the_issue_s_tolerances():
    """The same processing with SciPy's conventions (sosfiltfilt's and decimate's edges, the first
    sample of ten kept) and the recorded time stamps: within the tolerances of issue 15 -- 0.5 % on
    M and Fc, 1 % on Fv and the offset (measured: Fv 0.18 % low, the offset 0.47 % high); the
    residual is 1 % larger than the paper's (109.83 N against 108.76 N)."""
    case = load_case(EMPS)
    case = set_values(case, {"analyses.identify.processing.convention": "scipy", "analyses.identify.processing.time_base": "recorded"})
    result = mechsim.identify(case)
    published = REFERENCE["IDIM_LS_published"]
    np.testing.assert_allclose(result[MASS].value, published["M1"][0], rtol=0.005)
    np.testing.assert_allclose(result[COULOMB].value, published["FC1"][0], rtol=0.005)
    np.testing.assert_allclose(result[VISCOUS].value, published["FV1"][0], rtol=0.01)
    np.testing.assert_allclose(-result[OFFSET].value, published["OF1"][0], rtol=0.01)
    np.testing.assert_allclose(result.condition_number, published["cond"], rtol=1e-3)
    np.testing.assert_allclose(result.relative_error * 100, published["relerr_pct"], rtol=0.015)
    assert abs(result[VISCOUS].value / published["FV1"][0] - 1) > 1e-3  # the conventions do differ


def test_emps_cross_validation_on_the_pulses_record(emps):
    """The paper's Script_IDIM_LS_CTV on DATA_EMPS_PULSES, every printed digit: relative error
    5.9824 %, cond 26.0217, error norm 169.4876, deviation of the error 3.4039."""
    published = REFERENCE["IDIM_LS_cross_validation_pulses"]
    _printed(emps.validation.relative_error * 100, published["relerr_pct"])
    _printed(emps.validation.condition_number, published["cond"])
    _printed(emps.validation.residual_norm, published["error_norm"])
    _printed(float(np.std(emps.validation.residual, ddof=1)), published["err_std"])


def _without_offset(case):
    """The case with the offset neither unknown nor present: the paper's asymmetric model has none
    (with Fc+ and Fc- it would be their common part)."""
    spec = case.analyses.identify
    unknowns = [{"path": p.path, "bounds": list(p.bounds)} for p in spec.parameters if p.path != OFFSET]
    return set_values(case, {"analyses.identify.parameters": unknowns, OFFSET: 0.0})


def test_emps_asymmetric_friction_gives_the_published_estimates():
    """EMPS paper section 4.2 (Script_IDIM_LS_Asym_Fric): M 95.1540, Fv+ 166.7061, Fc+ 20.1440,
    Fv- 240.4236, Fc- 20.6277, relative error 3.1117 %, cond 26.0197, every printed digit; the
    standard deviations 0.0827, 1.2326, 0.1088, 1.2346, 0.1091 as printed there (with the
    paper's r - 1)."""
    result = mechsim.identify(_without_offset(load_case(EMPS)), friction="asymmetric")
    published = REFERENCE["IDIM_LS_asymmetric_friction"]
    expected = {MASS: (published["M1"], 0.0827), VISCOUS + "+": (published["FV1p"], 1.2326),
                COULOMB + "+": (published["FC1p"], 0.1088), VISCOUS + "-": (published["FV1m"], 1.2346),
                COULOMB + "-": (published["FC1m"], 0.1091)}
    assert set(result.names) == set(expected)
    for path, (value, std) in expected.items():
        _printed(result[path].value, value)
        _printed(_paper_std(result[path].std, result.samples, 5), std)
    _printed(result.relative_error * 100, published["relerr_pct"])
    _printed(result.condition_number, published["cond"])
    assert not any(p.writable for p in result.parameters if p.path.endswith(("+", "-")))


def test_asymmetric_friction_with_an_offset_is_not_identifiable():
    with pytest.raises(AnalysisError, match="not identifiable.*act together"):
        mechsim.identify(load_case(EMPS), friction="asymmetric")


GTAU = 35.15065188248547  # N/V, the drive gain stored in DATA_EMPS.mat
TABLE_SIGNALS = f"""  signals:
    position: {{source: qm, unit: m}}
    force: {{source: vir, scale: {GTAU!r}, unit: N}}
"""
CAN_SIGNALS = f"""  dbc: {CASES / "data" / "emps_drive.dbc"}
  base_signal: position
  merge: nearest
  signals:
    position: {{source: EMPS_FEEDBACK.position}}
    force: {{source: EMPS_COMMAND.vir, scale: {GTAU!r}, unit: N}}
"""


def _emps_case_reading(tmp_path, record, signals: str, time: str = ""):
    """cases/emps_identify.yaml with its estimation record read from another file (data paths
    absolute), written to tmp_path."""
    text = EMPS.read_text(encoding="utf-8").replace("data/", str(CASES / "data") + "/")
    text = text[:text.index("\nmeasurement:")] + f"\nmeasurement:\n  file: {record}\n{time}  run: estimation\n" + signals
    return _write(tmp_path, text, "emps_identify_from_" + record.suffix[1:] + ".yaml")


def _assert_same_estimates(document, emps, rtol):
    for mat, (path, entry) in zip(emps.parameters, document["parameters"].items()):
        assert path == mat.path
        np.testing.assert_allclose(entry["value"], mat.value, rtol=rtol)
        np.testing.assert_allclose(entry["std"], mat.std, rtol=max(rtol, 1e-3))
    np.testing.assert_allclose(document["relative_error"], emps.relative_error, rtol=max(rtol, 1e-3))


def test_the_can_capture_identifies_end_to_end(tmp_path, cli, emps):
    """`mechsim identify --json -o` on the estimation record as the drive's CAN capture (BLF
    decoded with the DBC; position in encoder counts, vir rounded to 1 mV there): the estimates of
    the .mat record to 1e-4 (measured: at most 3.1e-5, the offset's), under a hundredth of their
    standard deviations; the written case reads the capture again and reproduces the fit."""
    path = _emps_case_reading(tmp_path, CASES / "data" / "emps_reencoded_from_measurements.blf", CAN_SIGNALS)
    written = tmp_path / "out" / "emps_identified_from_can.yaml"
    result = cli("identify", path, "--json", "-o", written)
    assert result.exit_code == 0, result.output
    document = json.loads(result.stdout)
    _assert_same_estimates(document, emps, rtol=1e-4)
    for mat, entry in zip(emps.parameters, document["parameters"].values()):
        assert abs(entry["value"] - mat.value) < 0.01 * mat.std
    again = mechsim.identify(load_case(written))
    assert again.estimation.file.endswith(".blf")
    np.testing.assert_allclose(again.estimation.initial_relative_error, document["relative_error"], rtol=1e-8)


def _can_log(tmp_path, suffix: str):
    """The BLF capture's frames written again by python-can's writer of another format."""
    import can

    path = tmp_path / f"emps_capture{suffix}"
    writers = {".asc": can.ASCWriter, ".trc": can.TRCWriter, ".log": can.CanutilsLogWriter, ".csv": can.CSVWriter,
               ".mf4": can.MF4Writer}
    if suffix == ".mf4":
        pytest.importorskip("asammdf", reason="MF4 needs asammdf: pip install 'mechsim[mdf]'")
    with writers[suffix](str(path)) as writer:
        for frame in can.BLFReader(str(CASES / "data" / "emps_reencoded_from_measurements.blf")):
            writer.on_message_received(frame)
    return path


def _table(tmp_path, suffix: str):
    """DATA_EMPS.mat's t, qm and vir in another table format, every digit kept."""
    import scipy.io

    data = {k: np.asarray(v, dtype=float).ravel() for k, v in scipy.io.loadmat(CASES / "data" / "DATA_EMPS.mat").items()
            if k in ("t", "qm", "vir")}
    path = tmp_path / f"emps_record{suffix}"
    if suffix == ".npz":
        np.savez(path, **data)
    elif suffix == ".csv":
        np.savetxt(path, np.column_stack([data["t"], data["qm"], data["vir"]]), fmt="%.17g", delimiter=",",
                   header="t,qm,vir", comments="")
    else:
        asammdf = pytest.importorskip("asammdf", reason="MDF4 needs asammdf: pip install 'mechsim[mdf]'")
        mdf = asammdf.MDF(version="4.10")
        mdf.append([asammdf.Signal(data["qm"], data["t"], name="qm", unit="m"),
                    asammdf.Signal(data["vir"], data["t"], name="vir", unit="V")])
        mdf.save(path, overwrite=True)
    return path


@pytest.mark.slow
@pytest.mark.parametrize("kind, suffix", [("table", ".npz"), ("table", ".csv"), ("table", ".mf4"), ("can", ".asc"),
                                          ("can", ".trc"), ("can", ".log"), ("can", ".csv"), ("can", ".mf4")])
def test_every_measurement_format_gives_the_same_estimates(tmp_path, cli, emps, kind, suffix):
    """The estimation record in every format mechsim reads, through `mechsim identify --json`:
    the tables (NumPy .npz, CSV with 17 digits, MDF4 channels) give the .mat file's estimates
    to 1e-9; the CAN logs (Vector ASC, PCAN TRC, candump -l, python-can CSV, MF4 bus log, each
    holding the BLF capture's frames) give the BLF capture's to 1e-7, which are the .mat file's to
    1e-4 (encoder counts and 1 mV steps)."""
    if kind == "table":
        path = _emps_case_reading(tmp_path, _table(tmp_path, suffix), TABLE_SIGNALS, "  time: t\n" if suffix != ".mf4" else "")
    else:
        path = _emps_case_reading(tmp_path, _can_log(tmp_path, suffix), CAN_SIGNALS)
    result = cli("identify", path, "--json")
    assert result.exit_code == 0, result.output
    document = json.loads(result.stdout)
    if kind == "table":
        _assert_same_estimates(document, emps, rtol=1e-9)
        return
    blf = _emps_case_reading(tmp_path, CASES / "data" / "emps_reencoded_from_measurements.blf", CAN_SIGNALS)
    reference = mechsim.identify(load_case(blf))
    _assert_same_estimates(document, reference, rtol=1e-7)  # the text logs round the stamps (ASC: to 1 us; M moves 7e-9)
    _assert_same_estimates(document, emps, rtol=1e-4)


def test_the_written_case_validates_and_reproduces_the_fit(tmp_path, cli, emps):
    written = tmp_path / "out" / "emps_identified.yaml"
    result = cli("identify", EMPS, "-o", written, "--json")
    assert result.exit_code == 0, result.output
    document = json.loads(result.stdout)
    text = written.read_text(encoding="utf-8")
    assert text.count("#") == EMPS.read_text(encoding="utf-8").count("#")  # comments kept
    case = load_case(written)
    for path, entry in document["parameters"].items():
        np.testing.assert_allclose(get_value(case, path), entry["value"], rtol=1e-9)
    np.testing.assert_allclose(get_value(case, "analyses.simulate[validation].disturbances[offset].signal.value"),
                               document["parameters"][OFFSET]["value"], rtol=1e-9)  # the tied path too
    again = mechsim.identify(case)
    # the identified values, evaluated without estimating anything, give the reported fit
    np.testing.assert_allclose(again.estimation.initial_relative_error, emps.relative_error, rtol=1e-8)
    np.testing.assert_allclose(again.validation.initial_relative_error, emps.validation.relative_error, rtol=1e-8)
    # estimated again from the identified values: the same to the rounding of the decimation filter in MATLAB's
    # transfer-function form (measured: 2.5e-9 on the offset, 2e-7 of its standard deviation)
    np.testing.assert_allclose([p.value for p in again.parameters], [p.value for p in emps.parameters], rtol=1e-8)


def test_the_json_document_is_the_issue_s(cli, emps):
    result = cli("identify", EMPS, "--json")
    assert result.exit_code == 0
    document = json.loads(result.stdout)
    assert set(document) == {"case", "method", "parameters", "condition_number", "relative_error", "validation"}
    assert document["case"] == "emps_identify" and document["method"] == "idim-ls"
    assert list(document["parameters"]) == [MASS, VISCOUS, COULOMB, OFFSET]  # the paths as the case writes them
    for entry in document["parameters"].values():
        assert set(entry) == {"value", "std", "relative_std_percent", "unit"}
    assert set(document["validation"]) == {"relative_error"}
    np.testing.assert_allclose(document["relative_error"], emps.relative_error, rtol=1e-12)
    np.testing.assert_allclose(document["parameters"][MASS]["value"], emps[MASS].value, rtol=1e-12)


def test_the_table_names_each_unknown_with_unit_and_errors(cli):
    result = cli("identify", EMPS)
    assert result.exit_code == 0
    out = result.stdout
    assert "IDIM-LS, 2480 equations, condition number 25.99" in out
    assert "model.bodies[load].mass" in out and " kg" in out
    assert "relative error: estimation 4.083 %" in out and "validation 5.982 %" in out
    # the paper's error norm (108.7569) and deviation of the error (2.1843, with r - 1: 2.186 with r - p)
    assert "residual norm: 108.76 N, standard deviation 2.186 N" in out
    assert "\n      0.00   1.00  -0.90   0.00\n" in out  # the correlation matrix: Fv and Fc at -0.90


@pytest.mark.slow
def test_emps_output_error_improves_the_simulated_force(tmp_path, cli):
    """DIDIM from the IDIM-LS estimates: the closed-loop simulation's force error falls (measured:
    4.5659 % with the IDIM-LS estimates, 4.5613 % after; the paper's Simulink model gives 5.848 %
    with the same estimates, mechsim's simulation of cases/emps.yaml, which holds the published
    values, 4.5660 %). The written case's comparison reproduces the fit."""
    case = load_case(EMPS)
    written = tmp_path / "emps_didim.yaml"
    result = cli("identify", EMPS, "--method", "output-error", "-o", written, "--json")
    assert result.exit_code == 0, result.output
    document = json.loads(result.stdout)
    assert document["method"] == "output-error"
    oe = mechsim.identify(case, method="output-error")
    start = oe.estimation.initial_relative_error
    assert oe.relative_error < start
    # the start is the simulation of the published estimates, as the hand-written case of them gives it
    published = mechsim.compare(load_case(CASES / "emps.yaml")).signals["force"].metrics["relative_error"]
    np.testing.assert_allclose(start, published, rtol=1e-3)
    assert start < REFERENCE["simulation_relerr_pct_DATA_EMPS"]["force"] / 100
    # the pulses record's error rises (measured: 5.2623 % -> 5.2723 %): the refinement is not confirmed, and it says so
    assert oe.validation.relative_error > oe.validation.initial_relative_error
    assert any("not confirmed by the second record" in note for note in oe.notes)
    assert oe.options["converged"] and oe.evaluations <= case.analyses.identify.output_error.max_evaluations
    np.testing.assert_allclose(document["relative_error"], oe.relative_error, rtol=1e-9)
    comparison = mechsim.compare(load_case(written))
    np.testing.assert_allclose(comparison.signals["force"].metrics["relative_error"], oe.relative_error, rtol=1e-6)


# ----------------------------------------------------------------------------- bad input
def _write(tmp_path, text: str, name="case.yaml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _emps_variant(tmp_path, old: str, new: str):
    text = EMPS.read_text(encoding="utf-8").replace("data/", str(CASES / "data") + "/")
    assert old in text
    return _write(tmp_path, text.replace(old, new))


@pytest.mark.parametrize("old, new, message", [
    ('{path: "model.bodies[load].mass", bounds: [1 kg, 1000 kg]}', '{path: "model.bodies[lod].mass"}',
     "analyses.identify.parameters[0].path: model.bodies has no item labelled 'lod'; labels: load"),
    ('{path: "model.bodies[load].mass", bounds: [1 kg, 1000 kg]}', '{path: "model.bodies[load].mass", bounds: [1 N, 1000 N]}',
     "analyses.identify.parameters[0].bounds[0]: has the dimension of N, expected kg"),
    ('{path: "model.bodies[load].mass", bounds: [1 kg, 1000 kg]}', '{path: "model.bodies[load].mass", bounds: [100 kg, 1000 kg]}',
     "the case's value of model.bodies[load].mass (80 kg) is outside the bounds [100, 1000]"),
    ('{path: "model.bodies[load].mass", bounds: [1 kg, 1000 kg]}', '{path: "model.bodies[load].name"}',
     "model.bodies[load].name is 'load': not a number to estimate"),
    ('{path: "model.friction[load].coulomb", bounds: [0, 200 N]}', '{path: "model.bodies[load].mass"}',
     "model.bodies[load].mass is already an unknown"),
    ("    method: idim-ls\n", "    method: frf\n", "method frf needs an frf section"),
    ("    method: idim-ls\n", "    method: idim-ls\n    signals: [position, torque]\n", "'torque' is not one of measurement.signals"),
])
def test_bad_identify_sections_are_located(tmp_path, cli, old, new, message):
    path = _emps_variant(tmp_path, old, new)
    result = cli("identify", path)
    assert result.exit_code == 2
    assert f"{path}:" in result.stderr and message in result.stderr
    assert "Traceback" not in result.stderr


def test_a_non_linear_unknown_is_refused_by_idim_ls(tmp_path):
    """A backlash width enters the inverse model non-linearly: IDIM-LS says so (with the key's line)."""
    from tests.identify_synthetic import two_mass

    model = two_mass(0.0).replace("damping: 15 N*s/m}", "damping: 15 N*s/m, backlash: 1 mm}")
    path = _write(tmp_path, "t,x_motor,x_load,force\n" + "".join(f"{k * 1e-3},{k * 1e-5},0.0,1.0\n" for k in range(400)),
                  "record.csv")
    case = _write(tmp_path, "name: nonlinear\n" + model + f"""analyses:
  simulate: {{duration: 0.4 s}}
  identify:
    parameters: [{{path: "model.couplings[k_belt].backlash"}}]
measurement:
  file: {path}
  signals: {{x_motor: {{source: x_motor}}, x_load: {{source: x_load}}, force: {{source: force}}}}
""")
    with pytest.raises(CaseError, match=r"parameters\[0\].path: the inverse dynamic model is not linear in "
                                        r"model.couplings\[k_belt\].backlash: IDIM-LS cannot estimate it"):
        mechsim.identify(case)


def test_idim_ls_needs_every_degree_of_freedom(tmp_path):
    from tests.identify_synthetic import two_mass

    path = _write(tmp_path, "t,x_motor,force\n" + "".join(f"{k * 1e-3},{k * 1e-6},1.0\n" for k in range(400)), "record.csv")
    case = _write(tmp_path, "name: underdetermined\n" + two_mass(0.0) + f"""analyses:
  simulate: {{duration: 0.4 s}}
  identify:
    parameters: [{{path: "model.bodies[motor].mass"}}]
measurement:
  file: {path}
  signals: {{x_motor: {{source: x_motor}}, force: {{source: force}}}}
""")
    with pytest.raises(CaseError, match="IDIM-LS needs the positions of all 2 degrees of freedom .* use output-error or frf"):
        mechsim.identify(case)


def test_the_report_has_the_identification_section(tmp_path):
    """The case's identification alone (its simulations and comparison, 15 s of the whole case's
    report, run in the full tier's bundled-case tests)."""
    from mechsim.pipeline import run_case, write_outputs

    result = run_case(load_case(EMPS), only=("identify",))
    assert result.identify is result.results["identify"]
    write_outputs(result, tmp_path / "emps_identify")
    html = (tmp_path / "emps_identify" / "report.html").read_text(encoding="utf-8")
    section = html[html.index('<section id="identification">'):]
    assert "model.bodies[load].mass" in section and "4.083" in section and "5.982" in section
    assert section.count("<figure><svg") == section.count("<svg") == 3  # estimation fit, validation fit, correlation map
    assert "['" not in section and "108.76 N" in section and "169.49 N" in section  # residual norms with their unit
    summary = html[html.index('<section id="summary">'):html.index('<section id="case">')]
    assert "95.10894 ± 0.109 kg (0.114 %)" in summary and "relative error 5.982 % (23.34 % with the start values)" in summary
    assert "compares with no measurement" not in summary
    for name in ("identify_parameters", "identify_correlation", "identify_estimation", "identify_validation"):
        assert (tmp_path / "emps_identify" / f"{name}.csv").is_file()
    summary = json.loads((tmp_path / "emps_identify" / "summary.json").read_text(encoding="utf-8"))
    np.testing.assert_allclose(summary["analyses"]["identify"]["parameters"][MASS]["value"], result.identify[MASS].value)
