"""`mechsim run` with a measurement, the PDF/HTML reports, and `mechsim batch` for CI.

Cases here are the bundled EMPS case cut to 3 s (the comparison takes the common time span),
with its data files referenced by absolute path, so each run takes a few seconds. The tests
that start mechsim processes or write PDFs are in the slow tier (MECHSIM_TESTS=all, .ci/run).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from tests.conftest import CASES, ROOT

EPOCH = "1700000000"


def short_emps(limit: str | None = None, duration: str = "3 s") -> str:
    text = (CASES / "emps.yaml").read_text(encoding="utf-8").replace("file: data/", f"file: {CASES}/data/")
    text = text.replace("    name: estimation\n", f"    name: estimation\n    duration: {duration}\n")
    if limit is not None:
        text = text.replace("force: {max_relative_error: 5.85 %}", f"force: {{max_relative_error: {limit}}}")
    return text


def mechsim(*args, env=None, timeout=300) -> subprocess.CompletedProcess:
    environment = dict(os.environ, **(env or {}))
    return subprocess.run([sys.executable, "-m", "mechsim", *map(str, args)], capture_output=True, text=True,
                          cwd=ROOT, env=environment, timeout=timeout)


# ------------------------------------------------------------------ mechsim run
def test_failed_acceptance_is_exit_1_with_the_metric_and_its_limit(cli, tmp_path):
    case = tmp_path / "strict.yaml"
    case.write_text(short_emps(limit="1 %"))
    result = cli("run", case, "-o", tmp_path / "out", "--no-pdf")
    assert result.exit_code == 1
    assert "force: relative_error" in result.stderr and "limit <= 0.01" in result.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["status"] == "failed" and summary["case"] == "emps"
    force = summary["comparison"]["force"]
    assert set(force) >= {"relative_error", "rmse", "nrmse", "max_abs_error", "fit_percent", "passed"}
    assert force["passed"] is False and 0 < force["relative_error"] < 1  # a fraction, not percent
    assert summary["comparison"]["position"]["passed"] is True


@pytest.mark.slow
def test_passing_run_is_exit_0_and_writes_html_and_pdf(cli, tmp_path):
    case = tmp_path / "emps_short.yaml"
    case.write_text(short_emps())
    result = cli("run", case, "-o", tmp_path / "out")
    assert result.exit_code == 0, result.stderr
    out = tmp_path / "out"
    assert {p.name for p in out.iterdir()} >= {"summary.json", "report.html", "report.pdf", "comparison.csv", "comparison_metrics.csv"}
    html = (out / "report.html").read_text()
    # time histories (5 panels: two figures of at most 4), 4 overlays, 1 tube
    assert "Simulation against measurement" in html and html.count("<svg") == 7
    assert "&#34;" not in html.split("</style>")[0]  # CSS is inlined verbatim, not HTML-escaped
    import pypdf

    pdf = pypdf.PdfReader(out / "report.pdf")
    text = "".join(page.extract_text() for page in pdf.pages)
    assert "page 1 of" in text and "Acceptance checks" in text
    assert [item["/Title"] for item in pdf.outline if isinstance(item, dict)][0].startswith("emps")  # bookmarks


@pytest.mark.parametrize("problem, key", [
    ("force: {source: vir, scale: 35.15065188248547, unit: N}", "measurement.signals.force"),
    ("position: {source: qm, unit: m}", "measurement.signals.position"),
])
def test_measured_unit_of_another_dimension_is_bad_input(cli, tmp_path, problem, key):
    wrong = problem.replace("unit: N", "unit: V") if "force" in problem else problem.replace("unit: m", "unit: m/s")
    case = tmp_path / "units.yaml"
    case.write_text(short_emps().replace(problem, wrong))
    result = cli("run", case, "-o", tmp_path / "out", "--no-pdf")
    assert result.exit_code == 2
    assert "units.yaml:" in result.stderr and key in result.stderr and "simulated in" in result.stderr
    assert not (tmp_path / "out").exists()


def test_measurement_problems_are_reported_together(cli, tmp_path):
    text = short_emps().replace("DATA_EMPS.mat\n  time: t", "DATA_EMPS_missing.mat\n  time: t")
    text = text.replace("  force: {max_relative_error: 5.85 %}", "  force: {max_relative_error: 5.85 %}\n  torque: {max_rmse: 1}")
    case = tmp_path / "bad.yaml"
    case.write_text(text)
    result = cli("validate", case)
    assert result.exit_code == 2
    assert "measurement.file: file not found" in result.stderr
    assert "acceptance.torque: 'torque' is not compared" in result.stderr


@pytest.mark.slow
def test_reports_are_byte_identical_with_source_date_epoch(tmp_path):
    """Two processes, same case: the same HTML and PDF bytes. (The radar scanner: modal analysis
    and a simulation with their figures and tables; the measurement report's PDF is checked above.)"""
    case = CASES / "aew_radar_scanner.yaml"
    outputs = []
    for run in ("a", "b"):
        result = mechsim("run", case, "-o", tmp_path / run, env={"SOURCE_DATE_EPOCH": EPOCH})
        assert result.returncode == 0, result.stderr
        outputs.append(tmp_path / run)
    for name in ("report.html", "report.pdf", "summary.json"):
        a, b = ((o / name).read_bytes() for o in outputs)
        if name == "summary.json":  # wall times differ from run to run; everything else must not
            strip = lambda d: {k: v for k, v in json.loads(d).items() if k not in ("wall_time_s", "analyses")}  # noqa: E731
            assert strip(a) == strip(b)
        else:
            assert a == b, f"{name} differs between two runs"
    assert b"2023-11-14" in (outputs[0] / "report.html").read_bytes()  # the date is the epoch's


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.slow
@pytest.mark.skipif(not CHROMIUM and not os.environ.get("MECHSIM_REQUIRE_CHROMIUM"),
                    reason="Debian's chromium is not installed (CI installs it and sets MECHSIM_REQUIRE_CHROMIUM=1)")
def test_html_report_renders_in_headless_chromium(tmp_path):
    """The report opens offline in a real browser: every inline SVG figure lays out with a size,
    and a screenshot is kept under output/ for people to look at."""
    assert CHROMIUM, "MECHSIM_REQUIRE_CHROMIUM is set but chromium is not installed"
    case = tmp_path / "emps_short.yaml"
    case.write_text(short_emps())
    assert mechsim("run", case, "-o", tmp_path / "out", "--no-pdf").returncode == 0
    html = (tmp_path / "out" / "report.html").read_text()
    figures = html.count("<figure>")
    probe = ("<script>window.addEventListener('load', () => { const boxes = [...document.querySelectorAll('figure svg')]"
             ".map(s => s.getBoundingClientRect()); document.title = 'figures:' + boxes.length + ':' +"
             " boxes.filter(b => b.width > 200 && b.height > 100).length; });</script></body>")
    probed = tmp_path / "out" / "probe.html"
    probed.write_text(html.replace("</body>", probe))
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking",
             "--disable-component-update", "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}"]
    dom = subprocess.run([CHROMIUM, *flags, "--dump-dom", probed.as_uri()], capture_output=True, text=True, timeout=120)
    assert f"<title>figures:{figures}:{figures}</title>" in dom.stdout, dom.stderr[-2000:]
    screenshots = ROOT / "output" / "screenshots"
    screenshots.mkdir(parents=True, exist_ok=True)
    shot = screenshots / "emps_report.png"
    shot.unlink(missing_ok=True)
    subprocess.run([CHROMIUM, *flags, "--window-size=1280,4000", "--hide-scrollbars", f"--screenshot={shot}",
                    (tmp_path / "out" / "report.html").as_uri()], capture_output=True, timeout=120)
    assert shot.is_file() and shot.stat().st_size > 50_000  # a blank page is a few kB


# ------------------------------------------------------------------ mechsim batch
@pytest.fixture(scope="module")
def batch_cases(tmp_path_factory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("cases")
    files = {
        "pass": ("emps_pass.yaml", short_emps()),
        "fail": ("emps_fail.yaml", short_emps(limit="1 %")),
        "bad": ("broken.yaml", "model: {type: lumped, bodies: [{name: a, mass: -1}]}\n"),
        # 1000 s of the 8 kHz axis in the reference solver (about 50 ms a sample period): far longer than the
        # batch timeout, in little memory (10^5 s in the compiled solver is refused: its samples would not fit)
        "hang": ("endless.yaml", (CASES / "sicomat_5m4s_axis.yaml").read_text().replace(
            "duration: 1.0 s", "duration: 1000 s\n    solver: {method: variable}")),
    }
    out = {}
    for key, (name, text) in files.items():
        (folder / key).mkdir()
        (folder / key / name).write_text(text)
        out[key] = folder / key / name
    assert "duration: 1000 s" in files["hang"][1]
    return out


def batch(*cases, tmp_path, timeout="120"):
    junit = tmp_path / "junit.xml"
    result = mechsim("batch", *cases, "-o", tmp_path / "out", "--junit", junit, "--jobs", "2", "--timeout", timeout, "--no-pdf")
    return result, junit


@pytest.mark.slow
def test_batch_exit_code_is_the_most_severe_never_a_count(batch_cases, tmp_path):
    result, _ = batch(batch_cases["pass"], tmp_path=tmp_path / "a")
    assert result.returncode == 0, result.stderr
    result, _ = batch(batch_cases["pass"], batch_cases["fail"], tmp_path=tmp_path / "b")
    assert result.returncode == 1
    result, _ = batch(batch_cases["fail"], batch_cases["bad"], tmp_path=tmp_path / "c")
    assert result.returncode == 2


@pytest.mark.slow
def test_batch_reports_every_case_index_and_junit(batch_cases, tmp_path):
    result, junit = batch(batch_cases["pass"], batch_cases["fail"], batch_cases["bad"], tmp_path=tmp_path, timeout="300")
    assert result.returncode == 2
    assert "[3/3]" in result.stderr  # progress on stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    status = {Path(c["file"]).stem: c["status"] for c in summary["cases"]}
    assert status == {"emps_pass": "passed", "emps_fail": "failed", "broken": "bad input"}
    assert summary["exit_code"] == 2 and summary["counts"] == {"passed": 1, "failed": 1, "bad input": 1, "crashed": 0}
    # the passing case's report is there and linked from the index
    index = (tmp_path / "out" / "index.html").read_text()
    assert 'href="emps_pass/report.html"' in index and (tmp_path / "out" / "emps_pass" / "report.html").is_file()
    # JUnit: one test per case and per acceptance check, failures carry metric and threshold
    suite = ET.parse(junit).getroot()
    cases = suite.findall("testcase")
    per_case = [c for c in cases if c.get("classname") == "mechsim.case"]
    checks = [c for c in cases if c.get("classname") != "mechsim.case"]
    # 5 signal checks in each EMPS case and the measurement's coverage of the simulated span
    assert len(per_case) == 3 and len(checks) == 12
    assert sum(c.get("name").endswith("measurement.overlap_fraction") for c in checks) == 2
    assert int(suite.get("tests")) == 15 and int(suite.get("errors")) == 1 and int(suite.get("failures")) == 2
    failed_check = next(c for c in checks if c.find("failure") is not None)
    assert failed_check.get("name") == "emps_fail.force.relative_error"
    assert "relative_error = 0.0" in failed_check.find("failure").get("message")
    assert "limit <= 0.01" in failed_check.find("failure").get("message")
    errors = {c.get("name"): c.find("error") for c in per_case if c.find("error") is not None}
    assert errors["broken"].get("type") == "bad_input" and "must be greater than 0" in errors["broken"].text


@pytest.mark.slow
def test_batch_survives_a_hanging_case(batch_cases, tmp_path):
    """A case that would run for a day is stopped at the timeout and reported as crashed; the
    batch still writes its summary, index and JUnit. (2 s: the other cases are checked above
    without a timeout to wait for; 2 s was too short for the bad case's own start-up on a loaded
    machine, 8 s is not.)"""
    result, junit = batch(batch_cases["hang"], batch_cases["bad"], tmp_path=tmp_path, timeout="8")
    assert result.returncode == 3
    assert "[2/2]" in result.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert {Path(c["file"]).stem: c["status"] for c in summary["cases"]} == {"endless": "crashed", "broken": "bad input"}
    assert summary["exit_code"] == 3 and summary["counts"] == {"passed": 0, "failed": 0, "bad input": 1, "crashed": 1}
    endless = next(c for c in summary["cases"] if c["status"] == "crashed")
    assert "timed out after 8 s" in endless["message"] and endless["wall_time_s"] < 30
    assert "endless" in (tmp_path / "out" / "index.html").read_text()
    suite = ET.parse(junit).getroot()
    errors = {c.get("name"): c.find("error") for c in suite.findall("testcase") if c.find("error") is not None}
    assert errors["endless"].get("type") == "crashed" and errors["broken"].get("type") == "bad_input"


def test_batch_of_nothing_is_bad_input(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    result = mechsim("batch", empty, "-o", tmp_path / "out")
    assert result.returncode == 2 and "no case files" in result.stderr
