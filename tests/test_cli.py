"""The command line: version, help with examples, JSON output, run outputs."""

import json

import pytest

from tests.conftest import CASES


def test_version(cli):
    from mechsim import __version__

    result = cli("--version")
    assert result.exit_code == 0
    assert __version__ in result.stdout


@pytest.mark.parametrize("command", ["validate", "modal", "run", "schema", "simulate"])
def test_every_command_has_help_with_examples(cli, command):
    result = cli(command, "--help")
    assert result.exit_code == 0
    assert "Examples:" in result.stdout
    assert f"mechsim {command}" in result.stdout


def test_modal_json_is_one_document_with_the_fixed_keys(cli):
    result = cli("modal", CASES / "sicomat_5m4s.yaml", "--json")
    assert result.exit_code == 0, result.stderr
    document = json.loads(result.stdout)
    assert document["case"] == "sicomat_5m4s"
    mode = document["modes"][1]
    assert set(mode) >= {"number", "frequency_hz", "damping_ratio", "rigid_body", "participation", "shape"}
    assert document["modes"][0]["rigid_body"] is True
    assert document["modes"][0]["damping_ratio"] is None
    assert set(mode["participation"]) == {"structure", "secondary", "primary", "sensor", "load"}


def test_modal_table_and_csv(cli, tmp_path):
    csv = tmp_path / "modes.csv"
    result = cli("modal", CASES / "sicomat_5m4s.yaml", "--modes", "3", "--csv", csv)
    assert result.exit_code == 0, result.stderr
    assert "rigid body" in result.stdout
    assert "80.6" in result.stdout
    import pandas as pd

    table = pd.read_csv(csv, index_col=0)
    assert len(table) == 3
    assert table["frequency [Hz]"].iloc[1] == pytest.approx(80.60, abs=0.01)


def test_run_writes_summary_tables_and_report(cli, tmp_path):
    out = tmp_path / "5m4s"
    result = cli("run", CASES / "sicomat_5m4s.yaml", "-o", out)
    assert result.exit_code == 0, result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["case"] == "sicomat_5m4s"
    assert summary["status"] == "passed"
    assert "modal" in summary["analyses"]
    html = (out / "report.html").read_text()
    assert "<svg" in html and "Modal analysis" in html and "80.601" in html
    assert (out / "modal.csv").is_file()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no staging leftovers


def test_run_replaces_previous_output_whole(cli, tmp_path):
    out = tmp_path / "o"
    out.mkdir()
    (out / "stale.txt").write_text("old")
    result = cli("run", CASES / "sicomat_2ms.yaml", "-o", out)
    assert result.exit_code == 0, result.stderr
    assert not (out / "stale.txt").exists()
    assert (out / "report.html").exists()


def test_unknown_command_is_a_usage_error(cli):
    result = cli("frobnicate")
    assert result.exit_code == 2


def test_python_dash_m(tmp_path):
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-m", "mechsim", "--version"], capture_output=True, text=True)
    assert done.returncode == 0 and "mechsim" in done.stdout


def test_the_console_command_exits_with_its_code_its_whole_output_and_its_atexit_handlers(tmp_path):
    """The console entry point leaves without the interpreter's finalization (mechsim/cli:
    MechsimGroup.main); what a user sees must be the same: the exit code, every byte written,
    and what atexit handlers do (here one writing a file)."""
    import subprocess
    import sys

    from tests.conftest import ROOT

    done = subprocess.run([sys.executable, "-m", "mechsim", "simulate", CASES / "emps.yaml", "--json"], capture_output=True,
                          text=True, cwd=ROOT, timeout=300)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["runs"][0]["steps"] == 24840  # the whole document arrived
    bad = tmp_path / "bad.yaml"
    bad.write_text("model: {type: lumped, bodies: [{name: a, mass: -1}]}\n")
    marker = tmp_path / "atexit.txt"
    code = ("import atexit, pathlib, sys; from mechsim.cli import main; "
            f"atexit.register(lambda: pathlib.Path({str(marker)!r}).write_text('ran')); sys.argv = ['mechsim', 'validate', {str(bad)!r}]; main()")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert done.returncode == 2 and f"{bad}:1: model.bodies[0].mass: " in done.stderr, done.stderr
    assert marker.read_text() == "ran"


def test_simulate_json_has_the_fixed_keys(cli):
    result = cli("simulate", CASES / "emps.yaml", "--json")
    assert result.exit_code == 0, result.stderr
    document = json.loads(result.stdout)
    assert {"signals", "simulated_time_s", "wall_time_s", "steps"} <= set(document)
    assert document["simulated_time_s"] == pytest.approx(24.84)
    assert "position" in document["signals"]
    assert document["steps"] == 24840


def test_simulate_writes_csv_with_units(cli, tmp_path):
    target = tmp_path / "emps.csv"
    result = cli("simulate", CASES / "emps.yaml", "-o", target)
    assert result.exit_code == 0, result.stderr
    import pandas as pd

    frame = pd.read_csv(target, index_col=0)
    assert frame.index.name == "time [s]"
    assert "position [m]" in frame.columns and "force [N]" in frame.columns
    assert len(frame) == 24841


def test_simulate_several_runs_write_one_file_each(cli, tmp_path):
    target = tmp_path / "bldc.csv"
    result = cli("simulate", CASES / "bldc_linear_actuator.yaml", "-o", target)
    assert result.exit_code == 0, result.stderr
    assert (tmp_path / "bldc_constant_current.csv").is_file() and (tmp_path / "bldc_modified.csv").is_file()


def test_simulate_without_simulate_section_is_bad_input(cli):
    result = cli("simulate", CASES / "sicomat_5m4s.yaml")
    assert result.exit_code == 2
    assert "no analyses.simulate section" in result.stderr


def test_simulate_unknown_run(cli):
    result = cli("simulate", CASES / "bldc_linear_actuator.yaml", "--run", "nope")
    assert result.exit_code == 2
    assert "constant_current, modified" in result.stderr
