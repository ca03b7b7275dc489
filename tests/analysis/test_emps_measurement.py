"""The EMPS cases against the EMPS paper's Simulink reference (Janot, Gautier, Brunot 2019).

The paper reports the relative errors (its eq. 11) of its reference simulation; with the same
model mechsim must reach the same or better, and the cases' acceptance limits say so.
"""

from __future__ import annotations

import pytest

from mechsim.case import load_case
from tests.conftest import CASES

PAPER = {  # relative errors of the paper's Simulink reference, as fractions
    "emps": {"position": 0.0138e-2, "velocity": 0.229e-2, "acceleration": 8.60e-2, "force": 5.85e-2},
    "emps_pulses": {"position": 0.0080e-2, "velocity": 0.479e-2, "acceleration": 19.8e-2, "force": 8.94e-2},
}
PAPER["emps_can"] = PAPER["emps"]


@pytest.mark.parametrize("stem", ["emps", "emps_pulses", "emps_can"])
def test_emps_matches_or_beats_the_paper(stem, bundled_result):
    comparison = bundled_result(stem).results["compare"]
    for signal, paper in PAPER[stem].items():
        assert comparison.signals[signal].metrics["relative_error"] <= paper, signal
    assert comparison.passed


@pytest.mark.parametrize("stem", ["emps", "emps_pulses", "emps_can"])
def test_emps_acceptance_limits_are_the_papers_numbers(stem):
    acceptance = load_case(CASES / f"{stem}.yaml").spec.acceptance
    for signal, paper in PAPER[stem].items():
        assert acceptance[signal].max_relative_error == pytest.approx(paper, rel=1e-12)


def test_can_capture_gives_the_numbers_of_the_mat_record(bundled_result):
    """The CAN log carries the record losslessly for position and to 1 mV for vir; only the BLF's
    time stamps (float64 absolute epoch, ~1e-7 s) differ, which the double derivative feels."""
    mat = bundled_result("emps").results["compare"].signals
    can = bundled_result("emps_can").results["compare"].signals
    assert can["position"].metrics["relative_error"] == pytest.approx(mat["position"].metrics["relative_error"], rel=1e-3)
    assert can["velocity"].metrics["relative_error"] == pytest.approx(mat["velocity"].metrics["relative_error"], rel=1e-2)
    assert can["force"].metrics["relative_error"] == pytest.approx(mat["force"].metrics["relative_error"], rel=1e-3)
    assert can["acceleration"].metrics["relative_error"] == pytest.approx(mat["acceleration"].metrics["relative_error"], rel=0.05)


def test_pulses_read_as_newtons_would_fail_the_force_check(bundled_result, tmp_path):
    """The reading the variable name suggests -- pulses_N in newtons on the load -- gives a force
    error several times the paper's (measured: 36 %); the case's reading (volts added to the
    command) 5.3 %."""
    from mechsim.case.load import case_from_text
    from mechsim.pipeline import run_case

    text = (CASES / "emps_pulses.yaml").read_text()
    text = text.replace("- {command: true, signal:", "- {input: pulse, signal:")
    text = text.replace("    - {name: offset, force_on: load}\n", "    - {name: offset, force_on: load}\n    - {name: pulse, force_on: load}\n")
    wrong = run_case(case_from_text(text, "emps_pulses_as_newtons.yaml", path=CASES / "emps_pulses_as_newtons.yaml"))
    error = wrong.results["compare"].signals["force"].metrics["relative_error"]
    assert error > 3 * PAPER["emps_pulses"]["force"]
    assert not wrong.results["compare"].passed
