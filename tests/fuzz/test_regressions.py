"""Every hole the fuzzing of issue 18 found, as its reproducer: the exit code and the message's key path.

Numbered as the items of the issue; each test builds the reproducer from a bundled case (the
replaced text is asserted to be there, so a changed case fails loudly instead of testing nothing).
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.io

from tests.conftest import CASES, ROOT

DATA = CASES / "data"
LEAKED_WARNING = re.compile(r"^\S+\.py:\d+: \w*Warning: ")  # how Python prints a warning


def edited(name: str, *pairs: tuple[str, str]) -> str:
    """A bundled case's text with each (old, new) replaced once; old must be in it."""
    text = (CASES / name).read_text(encoding="utf-8")
    for old, new in pairs:
        assert old in text, f"{name} no longer contains {old!r}"
        text = text.replace(old, new, 1)
    return text


@pytest.fixture
def case_dir(tmp_path):
    """A case folder whose data/ is the bundled data (cases name their files relative to it)."""
    (tmp_path / "data").symlink_to(DATA, target_is_directory=True)
    return tmp_path


def write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text, encoding="utf-8")
    return path


def line_of(text: str, fragment: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), start=1) if fragment in line)


def expect_problem(result, path: Path, line: int, key: str, fragment: str) -> str:
    """Exit 2 and a ``FILE:LINE: key: message`` line containing ``fragment``; no traceback."""
    assert result.exit_code == 2, (result.exit_code, result.output)
    prefix = f"{path}:{line}: {key}: "
    lines = [entry for entry in result.stderr.splitlines() if entry.startswith(prefix)]
    assert lines, f"no line starting {prefix!r} in:\n{result.stderr}"
    assert fragment in lines[0], lines[0]
    assert "Traceback" not in result.output and "internal error" not in result.stderr
    return lines[0]


def expect_error(result, code: int, *fragments: str) -> str:
    """Exit ``code`` with one ``mechsim: error:`` (or click ``Error:``) message holding the fragments."""
    assert result.exit_code == code, (result.exit_code, result.output)
    assert "Traceback" not in result.output and "internal error" not in result.stderr, result.stderr
    leaked = [line for line in result.stderr.splitlines() if LEAKED_WARNING.match(line)]
    assert not leaked, result.stderr  # no raw RuntimeWarning lines (item 14)
    for fragment in fragments:
        assert fragment in result.stderr, f"{fragment!r} not in:\n{result.stderr}"
    return result.stderr


# ------------------------------------------------------------------ 1. crashes on input validate accepted
def test_1_null_inertia_is_a_validation_error(cli, case_dir):
    text = edited("sicomat_2ms.yaml", ("{name: rotor, inertia: 1.2e-3 kg*m^2}", "{name: rotor, inertia: null}"))
    path = write(case_dir, "null.yaml", text)
    expect_problem(cli("validate", path), path, line_of(text, "inertia: null"), "model.bodies[0].inertia", "must not be null")
    for command in ("modal", "simulate", "frequency", "run"):
        expect_problem(cli(command, path), path, line_of(text, "inertia: null"), "model.bodies[0].inertia", "must not be null")
    expect_problem(cli("reduce", path, "--method", "balanced", "--order", "2"), path, line_of(text, "inertia: null"),
                   "model.bodies[0].inertia", "must not be null")


def test_1_radius_of_1e308_m_is_named(cli, case_dir):
    text = edited("sicomat_2ms.yaml", ("radius: 30 mm}", "radius: 1.0e+308}"))
    path = write(case_dir, "radius.yaml", text)
    expect_problem(cli("modal", path), path, line_of(text, "1.0e+308"), "model.transmissions[2].radius",
                   "outside the magnitudes mechsim computes with")


def test_1_overflowing_products_are_named(cli, write_case):
    # each value is within the bounds, their products are not: a chain of transmissions, a stiff ratio
    text = """\
        model:
          type: lumped
          bodies:
            - {name: a, inertia: 1.0}
            - {name: b, inertia: 1.0}
            - {name: c, inertia: 1.0}
            - {name: d, mass: 1.0}
          transmissions:
            - {driver: a, driven: b, gear_ratio: 1.0e-50}
            - {driver: b, driven: c, gear_ratio: 1.0e-51}
          couplings:
            - {between: [ground, a], stiffness: 1.0e3}
            - {between: [c, d], stiffness: 1.0e59, ratio: [1.0e60, 1.0]}
          inputs: [{name: T, torque_on: a}]
          outputs: [{name: x, position_of: d}]
        """
    path = write_case(text)
    result = cli("validate", path)
    expect_problem(result, path, 9, "model.transmissions[0]", "from 'a' to 'c' multiply to a kinematic factor of 1e+101")
    path = write_case(text.replace("gear_ratio: 1.0e-51", "gear_ratio: 1.0"), "two.yaml")
    expect_problem(cli("validate", path), path, 13, "model.couplings[1].stiffness", "beyond what mechsim computes with")


# ------------------------------------------------------------------ 2. variable step, empty t_eval grid
def test_2_open_loop_emps_pulses_simulates(cli, case_dir):
    """Without control, emps_pulses runs open loop in the reference solver; its last piece after
    an event has no output instant left (solve_ivp's t_eval then empty), which crashed."""
    text = edited("emps_pulses.yaml", ("control:\n  type: cascade\n  sample_time: 0.001 s\n"
                                       "  position: {measured: position, gain: 160.18, resolution: 5.0e-8 m}\n"
                                       "  speed: {from_position: fir2, structure: P, kp: 243.45}\n", ""))
    path = write(case_dir, "open_loop.yaml", text)
    result = cli("simulate", path, "--json")
    assert result.exit_code == 0, result.stderr
    run = json.loads(result.stdout)["runs"][0]
    assert run["simulated_time_s"] == pytest.approx(24.84, abs=1e-6) and run["events"] > 0


def test_2_reference_solver_with_a_constant_jacobian(cli, case_dir):
    """LSODA was handed the plant's constant Jacobian as an array, which SciPy tests for truth."""
    text = edited("sicomat_5m4s_axis.yaml", ("duration: 1.0 s", "duration: 0.06 s\n    solver: {method: variable}"))
    path = write(case_dir, "variable.yaml", text)
    result = cli("simulate", path, "--json")
    assert result.exit_code == 0, result.stderr
    assert "LSODA" in json.loads(result.stdout)["runs"][0]["method"]


# ------------------------------------------------------------------ 3. no damping, a single rigid body
def test_3_reduce_and_frequency_of_a_frictionless_single_body(cli, case_dir):
    text = edited("emps_can.yaml", ("  friction:\n    - {body: load, viscous: 203.5034 N*s/m, coulomb: 20.3935 N}\n", ""))
    path = write(case_dir, "frictionless.yaml", text)
    expect_error(cli("reduce", path, "--method", "balanced", "--order", "1"), 2, "--method", "no damping")
    expect_error(cli("reduce", path, "--method", "modal", "--order", "1"), 2, "--order", "single mode")
    expect_error(cli("reduce", path, "--method", "lumping", "--fmax", "10"), 2, "--method", "single degree of freedom")
    result = cli("frequency", path, "--json", "--loop", "speed")
    assert result.exit_code == 0, result.stderr
    margins = json.loads(result.stdout)["loops"]["speed"]
    # P speed loop on a free mass: |kp g / (m s)| = 1 at w = kp g / m (the 1 kHz hold changes it little)
    assert margins["crossover_rad_s"] == pytest.approx(243.45 * 35.15065188248547 / 95.1089, rel=0.01)


def test_3_reduction_in_a_case_file_is_checked_before_it_runs(cli, write_case):
    path = write_case("""\
        model:
          type: lumped
          bodies: [{name: m1, mass: 1.0}, {name: m2, mass: 1.0}]
          couplings:
            - {between: [ground, m1], stiffness: 1.0e4}
            - {between: [m1, m2], stiffness: 1.0e4}
          inputs: [{name: F, force_on: m1}]
          outputs: [{name: x2, position_of: m2}]
        analyses:
          reduce:
            - {method: balanced, order: 2}
        """)
    result = cli("run", path, "-o", path.parent / "out", "--no-pdf")
    expect_problem(result, path, 11, "analyses.reduce[0].method", "no damping")


# ------------------------------------------------------------------ 4. output paths
@pytest.fixture
def a_file(tmp_path) -> Path:
    path = tmp_path / "afile"
    path.write_text("I am a file")
    return path


@pytest.mark.parametrize("where, reason", [("/sys/mechsim_x.csv", "permission denied"),
                                           ("/proc/mechsim_x.csv", "/proc takes no new files"),
                                           ("afile/x.csv", "afile is a file, not a folder")])
def test_4_modal_csv_to_an_unusable_path(cli, tmp_path, a_file, where, reason):
    target = tmp_path / where if not where.startswith("/") else where
    result = cli("modal", CASES / "sicomat_2ms.yaml", "--csv", target)
    expect_error(result, 2, f"mechsim: error: cannot write {target}: ", reason)


def test_4_run_into_unusable_folders(cli, tmp_path, a_file):
    expect_error(cli("run", CASES / "sicomat_2ms.yaml", "-o", "/sys/mechsim_out", "--no-pdf"), 2,
                 "cannot write /sys/mechsim_out: permission denied")
    expect_error(cli("run", CASES / "sicomat_2ms.yaml", "-o", a_file / "sub", "--no-pdf"), 2,
                 f"cannot write {a_file / 'sub'}: {a_file} is a file, not a folder")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_4_run_into_a_read_only_folder(cli, tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        expect_error(cli("run", CASES / "sicomat_2ms.yaml", "-o", folder / "out", "--no-pdf"), 2, "permission denied")
    finally:
        folder.chmod(0o755)


def test_4_simulate_reduce_and_tune_outputs(cli, tmp_path, a_file):
    expect_error(cli("simulate", CASES / "emps.yaml", "-o", "/sys/mechsim.csv"), 2, "cannot write /sys/mechsim.csv")
    expect_error(cli("reduce", CASES / "sicomat_5m4s.yaml", "--method", "balanced", "--order", "6", "-o", a_file / "r.npz"), 2,
                 f"{a_file} is a file, not a folder")
    expect_error(cli("tune", CASES / "sicomat_5m4s_axis.yaml", "-o", a_file / "t.yaml"), 2, f"{a_file} is a file, not a folder")


def test_4_batch_checks_its_outputs_before_running(cli, tmp_path, a_file):
    result = cli("batch", CASES / "sicomat_2ms.yaml", "-o", "/sys/mechsim_batch")
    expect_error(result, 2, "cannot write /sys/mechsim_batch/summary.json: permission denied")
    assert "[1/1]" not in result.stderr  # refused before the cases ran
    result = cli("batch", CASES / "sicomat_2ms.yaml", "-o", tmp_path / "b", "--junit", a_file / "junit.xml")
    expect_error(result, 2, f"{a_file} is a file, not a folder")


# ------------------------------------------------------------------ 5. truncated logs, coverage
def _truncated_blf(folder: Path) -> Path:
    path = folder / "trunc.blf"
    path.write_bytes((DATA / "emps_reencoded_from_measurements.blf").read_bytes()[:363773])
    return path


def test_5_truncated_blf_is_an_error(cli, case_dir):
    _truncated_blf(case_dir)
    text = edited("emps_can.yaml", ("file: data/emps_reencoded_from_measurements.blf", "file: trunc.blf"))
    path = write(case_dir, "trunc.yaml", text)
    line = expect_problem(cli("validate", path), path, line_of(text, "file: trunc.blf"), "measurement.file",
                          "the log is truncated")
    assert "496164 bytes and 49682 objects" in line and "363773 bytes (73.3 %)" in line and "allow_truncated" in line
    expect_error(cli("run", path, "-o", case_dir / "out", "--no-pdf"), 2, "trunc.blf: the BLF header announces 496164 bytes")


def test_5_truncated_blf_allowed_fails_acceptance_on_its_coverage(cli, case_dir):
    import can

    blf = _truncated_blf(case_dir)
    text = edited("emps_can.yaml", ("file: data/emps_reencoded_from_measurements.blf",
                                    "file: trunc.blf\n  allow_truncated: true"))
    path = write(case_dir, "trunc.yaml", text)
    result = cli("run", path, "-o", case_dir / "out", "--no-pdf")
    assert result.exit_code == 1, result.stderr
    assert "measurement: overlap_fraction" in result.stderr and "FAILED" in result.stderr
    summary = json.loads((case_dir / "out" / "summary.json").read_text())
    # the span the cut file holds, read with python-can directly: its EMPS_FEEDBACK frames
    stamps = [m.timestamp for m in can.BLFReader(str(blf)) if m.arbitration_id == 0x181]
    held = stamps[-1] - stamps[0]
    assert summary["coverage"]["overlap"] == pytest.approx(held / 24.84, rel=1e-6)
    assert summary["coverage"]["passed"] is False and summary["status"] == "failed"
    assert any("73.3 %" in note for note in summary["analyses"]["compare"]["notes"])
    html = (case_dir / "out" / "report.html").read_text()
    assert "Coverage: compared" in html and "the log is truncated" in html


def test_5_a_cut_record_cannot_pass_acceptance(case_dir):
    """A .mat record cut to 60 % (formats that cannot tell): the comparison fails on coverage even
    where the error metrics on what is left pass, and says so."""
    import mechsim

    data = scipy.io.loadmat(DATA / "DATA_EMPS.mat")
    keep = int(0.6 * data["t"].size)
    scipy.io.savemat(case_dir / "cut.mat", {k: np.asarray(data[k]).ravel()[:keep] for k in ("t", "qm", "qg", "vir")})
    text = edited("emps.yaml", ("  file: data/DATA_EMPS.mat\n  time: t\n", "  file: cut.mat\n  time: t\n"))
    comparison = mechsim.compare(write(case_dir, "cut.yaml", text))
    assert comparison.passed is False
    assert all(c.passed for s in comparison.signals.values() for c in s.checks)  # the metrics alone would pass
    assert [c.metric for c in comparison.failures()] == ["overlap_fraction"]
    t = np.asarray(data["t"]).ravel()
    assert comparison.coverage.overlap == pytest.approx((t[keep - 1] - t[0]) / 24.84, rel=1e-9)
    assert comparison.coverage.samples == keep


# ------------------------------------------------------------------ 6. non-finite after scale
def test_6_a_value_that_overflows_its_scale_is_bad_data(cli, case_dir):
    data = {k: np.asarray(v).ravel() for k, v in scipy.io.loadmat(DATA / "DATA_EMPS.mat").items() if not k.startswith("__")}
    data["vir"] = data["vir"].copy()
    data["vir"][5000] = 1e308
    scipy.io.savemat(case_dir / "huge.mat", data)
    text = edited("emps.yaml", ("  file: data/DATA_EMPS.mat\n  time: t\n", "  file: huge.mat\n  time: t\n"))
    path = write(case_dir, "huge.yaml", text)
    expect_error(cli("run", path, "-o", case_dir / "out", "--no-pdf"), 2, "huge.mat: signal 'force' (vir): sample 5001 is 1e+308",
                 "scale 35.1507")


# ------------------------------------------------------------------ 7. case names
@pytest.mark.parametrize("name, fragment", [("../../escaped_by_name", "must be a plain folder name"),
                                            ("/tmp/absolute", "must be a plain folder name"),
                                            ('""', "must not be empty"), ("..", "is not a folder name"),
                                            (".", "is not a folder name")])
def test_7_case_name_is_one_file_name_component(cli, case_dir, name, fragment):
    text = edited("sicomat_2ms.yaml", ("name: sicomat_2ms", f"name: {name}"))
    path = write(case_dir, "named.yaml", text)
    expect_problem(cli("validate", path), path, line_of(text, f"name: {name}"), "name", fragment)
    assert not (case_dir / "output").exists()


def test_7_a_name_from_the_file_name_is_checked_too(cli, case_dir):
    text = edited("sicomat_2ms.yaml", ("name: sicomat_2ms\n", ""))
    path = write(case_dir, "...yaml", text)  # stem '..'
    result = cli("validate", path)
    assert result.exit_code == 2 and "the case name taken from the file name is '..'" in result.stderr


# ------------------------------------------------------------------ 8. staging folders of killed runs
def _dead_pid() -> int:
    process = subprocess.Popen([sys.executable, "-c", "pass"])
    process.wait()
    return process.pid


def test_8_stale_staging_folders_are_cleaned_on_the_next_run(cli, tmp_path):
    target = tmp_path / "out"
    dead = _dead_pid()
    stale = [tmp_path / f".out.tmp-{dead}-abcd1234", tmp_path / ".out.tmp-k2j4h5g6", tmp_path / f".out.old-{dead}"]
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        live = tmp_path / f".out.tmp-{sleeper.pid}-zzzz9999"  # a run still writing: kept
        other = tmp_path / f".other.tmp-{dead}-abcd1234"  # another target's: not ours to touch
        for folder in stale + [live, other]:
            folder.mkdir()
            (folder / "summary.json").write_text("{}")
        result = cli("run", CASES / "sicomat_2ms.yaml", "-o", target, "--no-pdf")
        assert result.exit_code == 0, result.stderr
        assert not any(folder.exists() for folder in stale)
        assert live.is_dir() and other.is_dir() and (target / "report.html").is_file()
        assert sorted(p.name for p in tmp_path.iterdir()) == sorted([".other.tmp-" + other.name.split("-", 1)[1], live.name, "out"])
    finally:
        sleeper.kill()
        sleeper.wait()


def test_8_a_killed_run_leaves_what_the_next_run_cleans(tmp_path):
    """SIGKILL while the report is written (the staging folder exists), then a normal run."""
    target = tmp_path / "out"
    command = [sys.executable, "-m", "mechsim", "-q", "run", str(CASES / "sicomat_2ms.yaml"), "-o", str(target), "--no-pdf"]
    process = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    import time

    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and process.poll() is None:
        if any(p.name.startswith(".out.tmp-") for p in tmp_path.iterdir()):
            process.kill()
            break
        time.sleep(0.005)
    process.wait()
    if not any(p.name.startswith(".out.tmp-") for p in tmp_path.iterdir()):
        pytest.skip("the run finished before it could be killed while staging")
    rerun = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    assert [p.name for p in tmp_path.iterdir()] == ["out"]


# ------------------------------------------------------------------ 9. batch file permissions
def test_9_batch_outputs_have_the_umask_permissions(tmp_path):
    broken = tmp_path / "broken.yaml"
    broken.write_text("model: {type: lumped, bodies: [{name: a, mass: -1}]}\n")
    out = tmp_path / "out"
    previous = os.umask(0o022)
    try:
        result = subprocess.run([sys.executable, "-m", "mechsim", "batch", str(broken), "-o", str(out), "--junit",
                                 str(out / "junit.xml"), "--no-pdf"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    finally:
        os.umask(previous)
    assert result.returncode == 2, result.stderr
    for name in ("index.html", "junit.xml", "summary.json"):
        assert stat.S_IMODE((out / name).stat().st_mode) == 0o644, name


# ------------------------------------------------------------------ 10. measurement paths
def test_10_data_outside_the_case_folder_is_read_and_named(cli, tmp_path):
    folder = tmp_path / "case"
    folder.mkdir()
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    shutil.copy(DATA / "DATA_EMPS.mat", elsewhere / "record.mat")
    text = (edited("emps.yaml", ("  file: data/DATA_EMPS.mat\n  time: t\n", "  file: ../elsewhere/record.mat\n  time: t\n"),
                   ("    name: estimation\n", "    name: estimation\n    duration: 2 s\n"))
            .replace("file: data/DATA_EMPS.mat", f"file: {DATA / 'DATA_EMPS.mat'}"))
    path = write(folder, "outside.yaml", text)
    result = cli("run", path, "-o", folder / "out", "--no-pdf")
    assert result.exit_code in (0, 1), result.stderr
    summary = json.loads((folder / "out" / "summary.json").read_text())
    resolved = str((elsewhere / "record.mat").resolve())
    assert summary["analyses"]["compare"]["resolved_file"] == resolved
    assert f"measurement read from {resolved}, outside the case&#39;s folder" in (folder / "out" / "report.html").read_text()


@pytest.mark.parametrize("target, fragment", [("/dev/zero", "is a device, not a data file"), (".", "is a folder, not a data file")])
def test_10_devices_and_folders_are_refused(cli, case_dir, target, fragment):
    resolved = target if target.startswith("/") else str(case_dir / target)
    text = edited("emps.yaml", ("  file: data/DATA_EMPS.mat\n  time: t\n", f"  file: {resolved}\n  time: t\n"))
    path = write(case_dir, "device.yaml", text)
    expect_problem(cli("validate", path), path, line_of(text, f"file: {resolved}"), "measurement.file", fragment)


# ------------------------------------------------------------------ 11. dimensions in every context
def test_11_a_coupling_to_ground_in_kilograms(cli, write_case):
    path = write_case("""\
        model:
          type: lumped
          bodies: [{name: m1, mass: 1.0}]
          couplings: [{between: [ground, m1], stiffness: 1e6 kg}]
          inputs: [{name: F, force_on: m1}]
        """)
    expect_problem(cli("validate", path), path, 4, "model.couplings[0].stiffness", "expected N/m")


def test_11_actuator_constants_and_signals(cli, case_dir):
    text = edited("sicomat_5m4s_axis.yaml", ("torque_constant: 120 N/A", "torque_constant: 0.5 V"),
                  ("distance: 0.1 m", "distance: 100 kg"))
    path = write(case_dir, "units.yaml", text)
    result = cli("validate", path)
    expect_problem(result, path, line_of(text, "torque_constant: 0.5 V"), "actuator.torque_constant", "expected N/A")
    expect_problem(result, path, line_of(text, "distance: 100 kg"), "analyses.simulate.reference.distance",
                   "expected m (the signal is the position set-point, in m)")


def test_11_gains_limits_and_losses(cli, case_dir):
    text = edited("bldc_linear_actuator.yaml", ("{driver: rotor, driven: screw, gear_ratio: 1, loss: 0.04 N*m}",
                                                "{driver: rotor, driven: screw, gear_ratio: 1, loss: 0.04 N*m*s}"))
    path = write(case_dir, "loss.yaml", text)
    expect_problem(cli("validate", path), path, line_of(text, "loss: 0.04 N*m*s"), "model.transmissions[1].loss",
                   "expected N*m (a loss on 'rotor''s coordinate)")


# ------------------------------------------------------------------ 12. the measurement file at validation
def test_12_validate_reads_the_measurement_header(cli, case_dir):
    text = edited("emps.yaml", ("position: {source: qm, unit: m}", "position: {source: qm, unit: N*m}"),
                  ("force: {source: vir,", "force: {source: vir_missing,"))
    path = write(case_dir, "mapping.yaml", text)
    result = cli("validate", path)
    expect_problem(result, path, line_of(text, "unit: N*m}"), "measurement.signals.position.unit",
                   "measured in N*m (in the case), but 'position' is simulated in m")
    expect_problem(result, path, line_of(text, "vir_missing"), "measurement.signals.force.source",
                   "data/DATA_EMPS.mat has no variable 'vir_missing' (variables: gtau, kp, kv, qg, qm, t, vir)")


def test_12_can_signals_and_csv_units_at_validation(cli, case_dir):
    text = edited("emps_can.yaml", ("{source: EMPS_COMMAND.vir,", "{source: EMPS_COMMAND.virx,"))
    path = write(case_dir, "can.yaml", text)
    expect_problem(cli("validate", path), path, line_of(text, "EMPS_COMMAND.virx"), "measurement.signals.force.source",
                   "data/emps_drive.dbc has no signal 'EMPS_COMMAND.virx'")
    (case_dir / "record.csv").write_text("time [s],position [N],vir [V]\n0,1,2\n0.001,1,2\n")
    text = (edited("emps.yaml", ("  file: data/DATA_EMPS.mat\n  time: t\n", "  file: record.csv\n"))
            .replace("{source: qm, unit: m}", "{source: position}"))
    path = write(case_dir, "csv.yaml", text)
    expect_problem(cli("validate", path), path, line_of(text, "position: {source: position}"),
                   "measurement.signals.position.source", "measured in N (by the column header of record.csv)")


# ------------------------------------------------------------------ 13. CSV messages
def _emps_csv(text_rows) -> str:
    return "time [s],position [m],vir [V]\n" + "".join(text_rows)


@pytest.fixture
def read_csv(tmp_path):
    from mechsim.io.measurements import Source, read_measurement

    def read(text: bytes | str, **options):
        path = tmp_path / "m.csv"
        path.write_bytes(text if isinstance(text, bytes) else text.encode())
        return read_measurement(path, [Source("position", "position")], **options)

    return read


def test_13_csv_messages_say_what_to_do(read_csv):
    from mechsim.errors import DataError

    rows = ["0.000;0.5;1\n", "0.001;0.6;1\n"]
    with pytest.raises(DataError, match=r"m.csv:2: time column is not a number at row 1 \('0,000'\); the file writes "
                                        r"decimal commas: set measurement.decimal: ','"):
        read_csv("time [s];position [m];vir [V]\n" + "".join(r.replace(".", ",") for r in rows))
    with pytest.raises(DataError, match=r"m.csv:2: row 1 has 6 comma-separated fields, the header 3: decimal commas "
                                        r"between comma separators cannot be told apart"):
        read_csv(_emps_csv(["0,000,0,5,1,0\n", "0,001,0,6,1,0\n"]), decimal=",")
    with pytest.raises(DataError, match=r"m.csv: the file is empty"):
        read_csv("")
    with pytest.raises(DataError, match=r"m.csv:1: the file has a header but no data rows"):
        read_csv("time [s],position [m]\n")
    measured = read_csv(b"\xef\xbb\xbf" + _emps_csv(["0.000,0.5,1\n", "0.001,0.6,1\n"]).encode())  # Excel's BOM
    np.testing.assert_allclose(measured.signals["position"], [0.5, 0.6], rtol=0, atol=0)


# ------------------------------------------------------------------ 14. exit codes and messages
def test_14_an_order_above_the_model_is_bad_input(cli):
    result = cli("reduce", CASES / "sicomat_5m4s.yaml", "--method", "balanced", "--order", "20")
    expect_error(result, 2, "Invalid value for --order: order 20 is not below the model's 10 states")


def test_14_validate_does_not_speak_of_results(cli, write_case):
    path = write_case("model: {type: lumped, bodies: [{name: a, mass: -1}]}\n")
    result = cli("validate", path)
    assert result.exit_code == 2 and "no results were written" not in result.stderr
    assert "no results were written" in cli("modal", path).stderr


def test_14_lumping_says_what_to_do(cli, write_case):
    path = write_case("""\
        model:
          type: lumped
          bodies: [{name: m1, mass: 10.0}, {name: m2, mass: 0.001}, {name: m3, mass: 10.0}]
          couplings:
            - {between: [ground, m1], stiffness: 1.0e6, damping: 10}
            - {between: [m1, m2], stiffness: 1.0e6, damping: 1}
            - {between: [m2, m3], stiffness: 1.0e6, damping: 1}
          inputs: [{name: F, force_on: m1}]
          outputs: [{name: x2, position_of: m2}]
        """)
    expect_error(cli("reduce", path, "--method", "lumping", "--fmax", "100"), 3, "lumping dropped m2 (7118 Hz",
                 "raise fmax above that frequency to keep it, or merge it")


def test_14_numerical_failures_in_the_users_terms(cli, case_dir):
    """Found by the fuzzing: damping of 3e32 N*s/m overflows the tuning's matrix exponentials;
    it printed SciPy's RuntimeWarning lines and 'Array must not contain infs or NaNs'."""
    text = edited("aew_radar_scanner.yaml", ("kind: linear, stiffness: 5.0e6 N/m, damping: 300 N*s/m}\n"
                                             "    - {name: strut_upper", "kind: linear, stiffness: 5.0e6 N/m, damping: 300 N*s/m}\n"
                                             "    - {name: strut_upper"))
    text = text.replace("{name: strut_upper, between: [strut, elevation], ratio: [1.0, 0.3], kind: linear, stiffness: 5.0e6 N/m, "
                        "damping: 300 N*s/m}", "{name: strut_upper, between: [strut, elevation], ratio: [1.0, 0.3], kind: linear, "
                        "stiffness: 5.0e6 N/m, damping: 3e+32 N*s/m}")
    assert "3e+32" in text
    path = write(case_dir, "stiff.yaml", text)
    result = cli("tune", path)
    if result.exit_code == 0:
        pytest.fail("the tuning of a 3e32 N*m*s/rad damper came out: check it is flagged")
    stderr = expect_error(result, 3, "tune analysis failed: a number overflowed", "check its values and units")
    assert "infs or NaNs" not in stderr


def test_14_a_run_that_does_not_fit_in_memory_is_refused_at_once(cli, case_dir):
    text = edited("sicomat_5m4s_axis.yaml", ("duration: 1.0 s", "duration: 1.0e+9 s"))
    path = write(case_dir, "long.yaml", text)
    expect_error(cli("simulate", path), 3, "simulate trapezoid: 1e+09 s in steps of 0.000125 s is 8e+12 samples",
                 "shorten duration, or record less often with output_step")


def test_14_a_plant_too_stiff_for_rk4_is_refused_with_what_to_do(cli, case_dir):
    """Found by the fuzzing: a strut ratio of 100 makes the radar scanner's fastest mode 157 kHz;
    at its 1 kHz controller RK4 needs 3282 sub-steps a sample, which ran for minutes in silence."""
    text = edited("aew_radar_scanner.yaml", ("between: [crescent, strut], ratio: [0.3, 1.0]", "between: [crescent, strut], ratio: [0.3, 100.0]"))
    path = write(case_dir, "stiff_strut.yaml", text)
    stderr = expect_error(cli("simulate", path), 3, "needs ", " RK4 sub-steps per 0.001 s sample", "set solver.substeps to run it anyway")
    rate = float(re.search(r"fastest mode \(([0-9.e+]+) rad/s", stderr).group(1))
    substeps = int(re.search(r"needs (\d+) RK4 sub-steps", stderr).group(1))
    # the fastest eigenvalue of the plant, independently: numpy on the plant's state matrix with its
    # actuator (the gear mesh engaged), against the message's 4 digits; the sub-step rule |lambda| h_sub <= 0.3
    import mechsim
    from mechsim.pipeline import simulation_setup

    case = mechsim.load_case(path)
    plant = simulation_setup(case, mechsim.build_system(case), case.analyses.simulate)[0]
    fastest = float(np.max(np.abs(np.linalg.eigvals(plant.a))))
    assert rate == pytest.approx(fastest, rel=1e-3)
    assert abs(substeps - math.ceil(0.001 * fastest / 0.3)) <= 1


# ------------------------------------------------------------------ found by the 3,000-input campaign
def test_loops_and_reduction_of_a_stewart_platform_on_drives_say_why_not(cli):
    """Input case:110 of the campaign (seed 20261215) -- and the bundled stewart_bldc as it is:
    tune, frequency and reduce crashed with "'DrivenStewart' object has no attribute 'linear'"
    (main refuses the loops at the case's analyses; reduce crashed still)."""
    path = CASES / "stewart_bldc.yaml"
    line = line_of(path.read_text(encoding="utf-8"), "analyses:")
    for command in ("tune", "frequency"):
        expect_problem(cli(command, path), path, line, "analyses", "the loops of a stewart model's drives are not analysed yet")
    for method, size in (("modal", ("--order", "1")), ("balanced", ("--order", "2")), ("lumping", ("--fmax", "100"))):
        expect_error(cli("reduce", path, "--method", method, *size), 3, "a platform on drive trains has no stiffness of its own",
                     "give legs.stiffness")


@pytest.mark.skipif(not __import__("importlib.util").util.find_spec("asammdf"), reason="MDF4 needs asammdf")
@pytest.mark.parametrize("index", [8, 28])
def test_a_damaged_mdf4_file_is_refused_without_asammdfs_traceback(tmp_path, index):
    """Inputs measurement:8 and :28 of the campaign: an MDF4 file spliced so that asammdf's open
    fails half-way; the half-built object's finalizer printed "Exception ignored in MDF4.__del__"
    with a traceback beside the clean message, when it was collected."""
    import gc

    from mechsim.errors import DataError
    from mechsim.io.measurements import read_header

    from .corpus import measurement_input

    item = measurement_input(20261215, index, tmp_path)
    assert item.base == "mdf_channels" and "splice" in item.mutation
    path = tmp_path / "damaged.mf4"
    path.write_bytes(item.data)
    unraisable = []
    previous, sys.unraisablehook = sys.unraisablehook, unraisable.append
    try:
        with pytest.raises(DataError, match=r"damaged.mf4: damaged or not an MDF4 file \(asammdf: "):
            read_header(path)
        gc.collect()
    finally:
        sys.unraisablehook = previous
    assert unraisable == [], [f"{u.exc_type.__name__}: {u.exc_value} in {u.object!r}" for u in unraisable]


def test_a_tied_parameter_beside_a_path_that_does_not_resolve(cli, case_dir):
    """Input case:691 of the campaign: the estimation run's offset disturbance renamed, so the
    identified path names no item; validate crashed on the tied path's unit check (PathError)."""
    text = edited("emps_identify.yaml", ("        - {input: offset, signal: {type: constant, value: 0 N}}",
                                         "        - {input: shift, signal: {type: constant, value: 0 N}}"))
    path = write(case_dir, "untied.yaml", text)
    result = cli("validate", path)
    expect_problem(result, path, line_of(text, 'path: "analyses.simulate[estimation].disturbances[offset]'),
                   "analyses.identify.parameters[3].path", "has no item labelled 'offset'")
    expect_problem(result, path, line_of(text, "input: shift"), "analyses.simulate[0].disturbances[0].input", "not a model input")


def test_a_simulation_that_goes_non_finite_is_an_analysis_failure(cli, case_dir):
    """Input case:1175 of the campaign: base joint 6 of the Stewart platform moved to -1e-9 rad
    (near joint 1's circle position); HHT ran on with NaN states from t = 3.71 s to the end, exit
    0, and only the report's drawing failed ("Axis limits cannot be NaN or Inf", exit 3 as an
    internal error). The run itself fails now, at the first non-finite sample."""
    text = edited("stewart_platform.yaml", ("230 deg, 250 deg]", "230 deg, -1.0e-09]"), ("duration: 12.5 s", "duration: 4 s"))
    path = write(case_dir, "nan.yaml", text)
    stderr = expect_error(cli("simulate", path, "--json"), 3, "table2: the solution is not finite from t = 3.71 s on (platform:",
                          "check the model's values and units")
    assert "internal error" not in stderr


def test_modal_and_reduce_of_a_wheel_rail_contact_case_say_why_not(cli):
    """Inputs case:1229, 1271, 1334, 1354, 1376 of the campaign -- and the bundled rail_contact
    cases as they are: modal and reduce crashed ("'RailContactModel' object has no attribute
    'linearize'"); a contact geometry has no dynamics."""
    for stem in ("rail_contact_s1002_uic60", "rail_contact_en15302_e1"):
        path = CASES / f"{stem}.yaml"
        line = line_of(path.read_text(encoding="utf-8"), "type: rail_contact")
        expect_problem(cli("modal", path), path, line, "model.type", "not a rail_contact model")
        for method, size in (("modal", ("--order", "1")), ("balanced", ("--order", "2")), ("lumping", ("--fmax", "100"))):
            expect_error(cli("reduce", path, "--method", method, *size), 2, "Invalid value for --method: the model has no dynamics")


def test_leg_drives_too_stiff_for_rk4_are_refused_at_once(cli, case_dir):
    """Input case:1928 of the campaign: a winding of 2.5e-13 H makes each leg drive's fastest mode
    4.8e11 rad/s; the six drives' RK4 at every HHT step ran past the campaign's limit (a hang).
    Refused before the run starts, like the sampled solver's rule (MAX_AUTO_SUBSTEPS)."""
    text = edited("stewart_bldc.yaml", ("phase_inductance: 0.25 mH", "phase_inductance: 2.5e-10 mH"))
    path = write(case_dir, "stiff_drive.yaml", text)
    expect_error(cli("simulate", path, "--json"), 3, "a leg drive's fastest mode (4.8e+11 rad/s", "RK4 sub-steps per 0.0005 s HHT step",
                 "check the drive's values and units")
