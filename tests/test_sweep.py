"""mechsim sweep: plans, validation, result paths, and sweeps on real Dask clusters checked point by
point against the same point run alone; the 5M4S first mode against numpy's eigenvalues of M, K
written out here, and against the lumped formula f = sqrt(k / (m_structure + m_secondary)) / 2 pi."""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from mechsim import case_from_text, load_case
from mechsim.case.paths import set_values
from mechsim.errors import CaseError
from mechsim.pipeline import run_case
from mechsim.sweep import OutputPathError, plan_sweep, result_value, run_sweep

from .conftest import CASES, ROOT

AXIS = (CASES / "sicomat_5m4s_axis.yaml").read_text(encoding="utf-8").split("\nanalyses:")[0]
# the 5M4S bodies and couplings (sicomat_5m4s_axis.yaml), for the independent eigenvalue check
MASSES = {"structure": 3667.0, "secondary": 232.0, "primary": 92.35, "sensor": 27.2, "load": 10.8}
SPRINGS = [("ground", "structure", 1.0e9), ("structure", "secondary", 1.0e12), ("primary", "sensor", 3.8e8),
           ("primary", "load", 1.0e7)]


def axis_case(sweep: str, tmp_path: Path | None = None, name: str = "sweep_test"):
    text = AXIS.replace("name: sicomat_5m4s_axis", f"name: {name}") + "\nanalyses:\n  sweep:\n" + "\n".join(
        "    " + line for line in sweep.strip("\n").splitlines()) + "\n"
    if tmp_path is None:
        return case_from_text(text)
    path = tmp_path / f"{name}.yaml"
    path.write_text(text, encoding="utf-8")
    return path


GRID = """
parameters:
  model.couplings[k_structure].stiffness: {values: ["5e8 N/m", "1e9 N/m", "2e9 N/m"]}
  model.bodies[load].mass: {range: ["5 kg", "20 kg"], count: 2, spacing: log}
analyses: [modal]
outputs:
  f1: modal.first_flexible.frequency_hz
  zeta1: modal.first_flexible.damping_ratio
  f3: modal.modes[3].frequency_hz
"""


def numpy_first_flexible_hz(masses: dict, springs: list) -> float:
    """The lowest non-zero undamped frequency of K x = w^2 M x, from numpy's eigenvalues of M^-1 K."""
    names = list(masses)
    m = np.diag([masses[n] for n in names])
    k = np.zeros((len(names), len(names)))
    for a, b, stiffness in springs:
        for x, y in ((a, b), (b, a)):
            if x != "ground":
                i = names.index(x)
                k[i, i] += stiffness
                if y != "ground":
                    k[i, names.index(y)] -= stiffness
    w2 = np.sort(np.linalg.eigvals(np.linalg.solve(m, k)).real)
    flexible = w2[w2 > 1e-6 * w2.max()]
    return math.sqrt(flexible[0]) / (2 * math.pi)


@pytest.fixture(scope="module")
def threads_client():
    """An in-process Dask cluster (threads): real scheduling, cheap to start, monkeypatching reaches the tasks."""
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            yield client


def test_grid_points_in_order_with_log_spacing():
    plan = plan_sweep(axis_case(GRID.replace("count: 2", "count: 3")))
    assert plan.kind == "grid" and plan.units == ("N/m", "kg")
    assert len(plan.points) == 9
    np.testing.assert_allclose([p[1] for p in plan.points[:3]], [5.0, 10.0, 20.0], rtol=1e-15)  # geometric: sqrt(5*20)
    assert [p[0] for p in plan.points[::3]] == [5e8, 1e9, 2e9]  # the first parameter varies slowest
    assert plan.case.analyses.sweep is None and plan.case.analyses.modal is not None


def test_monte_carlo_is_seeded_and_relative():
    text = """
monte_carlo:
  samples: 400
  seed: 7
  distributions:
    model.bodies[load].mass: {uniform: [0.9, 1.1], relative: true}
    model.couplings[k_load].stiffness: {normal: [1.0e7 N/m, 1.0e5 N/m]}
analyses: [modal]
outputs: {f1: modal.first_flexible.frequency_hz}
"""
    one, two = plan_sweep(axis_case(text)), plan_sweep(axis_case(text))
    assert one.points == two.points and one.digest == two.digest
    other = plan_sweep(axis_case(text.replace("seed: 7", "seed: 8")))
    assert other.points != one.points
    mass = np.array([p[0] for p in one.points])
    stiffness = np.array([p[1] for p in one.points])
    assert mass.min() >= 0.9 * 10.8 and mass.max() <= 1.1 * 10.8
    assert abs(mass.mean() / 10.8 - 1.0) < 0.01  # uniform on [0.9, 1.1]: sd of the mean 0.058/sqrt(400) = 0.003
    assert abs(stiffness.mean() - 1e7) < 4 * 1e5 / 20 and abs(stiffness.std() / 1e5 - 1) < 0.15
    # one stream per path: dropping the mass distribution leaves the stiffness draws as they were
    alone = plan_sweep(axis_case(text.replace("    model.bodies[load].mass: {uniform: [0.9, 1.1], relative: true}\n", "")))
    assert [p[0] for p in alone.points] == list(stiffness)


@pytest.mark.parametrize("sweep, where, words", [
    ("sensitivity: {method: sobol, samples: 48, seed: 1, bounds: {'model.bodies[load].mass': [5 kg, 20 kg]}}\n"
     "analyses: [modal]\noutputs: {f1: modal.first_flexible.frequency_hz}",
     "analyses.sweep.sensitivity.samples", "a power of 2"),
    ("sensitivity: {method: sobol, samples: 64, seed: 1, bounds: {'model.bodies[load].mass': [5 N, 20 N]}}\n"
     "analyses: [modal]\noutputs: {f1: modal.first_flexible.frequency_hz}",
     "analyses.sweep.sensitivity.bounds.model.bodies[load].mass[1]", "expected kg"),
    ("sensitivity: {method: morris, samples: 8, seed: 1, bounds: {'model.bodies[load].mass': [20 kg, 5 kg]}}\n"
     "analyses: [modal]\noutputs: {f1: modal.first_flexible.frequency_hz}",
     "analyses.sweep.sensitivity.bounds.model.bodies[load].mass", "lower < upper"),
    ("sensitivity: {method: morris, samples: 8, seed: 1, levels: 5, bounds: {'model.bodies[load].mass': [5 kg, 20 kg]}}\n"
     "analyses: [modal]\noutputs: {f1: modal.first_flexible.frequency_hz}",
     "analyses.sweep.sensitivity.levels", "must be even"),
    ("sensitivity: {method: sobol, samples: 8, seed: 1, levels: 4, bounds: {'model.bodies[load].mass': [5 kg, 20 kg]}}\n"
     "analyses: [modal]\noutputs: {f1: modal.first_flexible.frequency_hz}",
     "analyses.sweep.sensitivity.levels", "a Morris setting"),
    ("sensitivity: {method: morris, samples: 8, seed: 1, bounds: {'model.bodies[lod].mass': [5 kg, 20 kg]}}\n"
     "analyses: [modal]\noutputs: {f1: modal.first_flexible.frequency_hz}",
     "analyses.sweep.sensitivity.bounds.model.bodies[lod].mass", "no item labelled 'lod'"),
    ("sensitivity: {method: morris, samples: 8, bounds: {'model.bodies[load].mass': [5 kg, 20 kg]}}\n"
     "analyses: [modal]\noutputs: {f1: modal.first_flexible.frequency_hz}",
     "analyses.sweep.sensitivity", "missing required key 'seed'"),
    ("parameters:\n  model.bodies[lod].mass: {values: [1.0]}\nanalyses: [modal]\noutputs: {f1: modal.first_flexible.frequency_hz}",
     "analyses.sweep.parameters.model.bodies[lod].mass", "no item labelled 'lod'"),
    ("parameters:\n  model.bodies[load].mass: {values: [1 N]}\nanalyses: [modal]\noutputs: {f1: modal.first_flexible.frequency_hz}",
     "analyses.sweep.parameters.model.bodies[load].mass.values[0]", "expected kg"),
    ("parameters:\n  model.bodies[load].mass: {range: [1, 2]}\nanalyses: [modal]\noutputs: {f1: modal.first_flexible.frequency_hz}",
     "analyses.sweep.parameters.model.bodies[load].mass", "needs a count"),
    ("parameters:\n  model.bodies[load].mass: {values: [1.0]}\nanalyses: [modal]\noutputs: {pm: frequency.speed.phase_margin_deg}",
     "analyses.sweep.outputs.pm", "not an analysis the points run"),
    ("parameters:\n  model.bodies[load].mass: {values: [1.0]}\nanalyses: [modal]\noutputs: {status: modal.first_flexible.frequency_hz}",
     "analyses.sweep.outputs.status", "a column of the sweep table"),
])
def test_sweep_section_errors_name_their_key(sweep, where, words):
    with pytest.raises(CaseError) as raised:
        axis_case(sweep)
    assert any(p.path == where and words in p.message for p in raised.value.problems), raised.value


def test_result_paths_on_the_result_objects():
    case = axis_case(GRID)
    plan = plan_sweep(case)
    result = run_case(plan.case, only=("modal",)).results
    modal = result["modal"]
    assert result_value(result, "modal.first_flexible.frequency_hz") == modal.first_flexible().frequency_hz
    assert result_value(result, "modal.modes[2].damping_ratio") == modal.modes[2].damping_ratio
    assert result_value(result, "modal.rigid_body_modes") == 1.0
    with pytest.raises(OutputPathError, match="no 'frequency'; keys there: .*frequency_hz"):
        result_value(result, "modal.first_flexible.frequency")
    with pytest.raises(OutputPathError, match=r"has 5 item\(s\)"):
        result_value(result, "modal.modes[5].frequency_hz")
    with pytest.raises(OutputPathError, match="not a number"):
        result_value(result, "modal.first_flexible.shape")


def single(plan, index: int) -> dict:
    """A point run alone in this process: the substituted case through run_case."""
    point = set_values(plan.case, plan.values(index))
    results = run_case(point, only=plan.analyses).results
    return {name: result_value(results, path) for name, path in plan.outputs.items()}


def test_sweep_equals_single_runs_and_f1_follows_sqrt_k(tmp_path, threads_client):
    plan = plan_sweep(axis_case(GRID))
    result = run_sweep(plan, tmp_path / "out", client=threads_client)
    table = pd.read_parquet(result.table_path)
    assert list(table["point"]) == list(range(6)) and set(table["status"]) == {"ok"} and result.exit_code == 0
    for index in range(6):
        alone = single(plan, index)
        row = table.iloc[index]
        for name, value in alone.items():
            assert row[name] == value, (index, name)  # bitwise
    # the first mode against numpy on M, K written out here, at two points
    for index in (0, 5):
        k, m_load = plan.points[index]
        springs = [(a, b, k if (a, b) == ("ground", "structure") else s) for a, b, s in SPRINGS]
        expected = numpy_first_flexible_hz({**MASSES, "load": m_load}, springs)
        np.testing.assert_allclose(table["f1"].iloc[index], expected, rtol=1e-9)
        # lumped: structure and secondary (1e12 N/m between them) on k
        np.testing.assert_allclose(table["f1"].iloc[index], math.sqrt(k / (3667 + 232)) / (2 * math.pi), rtol=2e-3)
    f1 = table["f1"].to_numpy()
    np.testing.assert_allclose(f1[4] / f1[0], 2.0, rtol=1e-3)  # k x 4 -> f1 x 2


def test_a_raising_point_and_an_invalid_point_are_recorded(tmp_path, threads_client, monkeypatch):
    from mechsim import pipeline

    modal = pipeline.ANALYSES["modal"]

    def flaky(case, system, spec, earlier):
        if case.spec.model.bodies[4].mass == 20.0:  # a numerical failure: the pipeline's AnalysisError
            raise ZeroDivisionError("a division in a point")
        if case.spec.model.bodies[4].mass == 10.0 and case.spec.model.couplings[0].stiffness == 2e9:
            raise LookupError("a bug in a point")  # anything else: the point crashed
        return modal(case, system, spec, earlier)

    monkeypatch.setitem(pipeline.ANALYSES, "modal", flaky)
    plan = plan_sweep(axis_case(GRID.replace('{range: ["5 kg", "20 kg"], count: 2, spacing: log}',
                                             '{values: [-1 kg, 10 kg, 20 kg]}')))
    result = run_sweep(plan, tmp_path / "out", client=threads_client)
    table = result.table
    assert len(table) == 9 and list(table["point"]) == list(range(9))
    status = dict(zip(table["point"], table["status"]))
    assert [status[i] for i in range(9)] == ["bad input", "ok", "failed"] * 2 + ["bad input", "crashed", "failed"]
    bad = table.iloc[0]["message"]
    assert "model.bodies[load].mass = -1" in bad and "model.bodies[4].mass: must be greater than 0" in bad
    assert table.iloc[2]["message"] == "modal: modal analysis failed: a division in a point"
    assert table.iloc[7]["message"].startswith("LookupError: a bug in a point (test_sweep.py:")
    assert math.isnan(table.iloc[2]["f1"]) and table.iloc[1]["f1"] > 0
    assert result.exit_code == 3 and result.counts == {"ok": 2, "failed": 3, "bad input": 3, "crashed": 1}
    # the report: a heat map per output, the seven points that did not succeed with their messages
    from mechsim.report.render import write_sweep_report

    write_sweep_report(result, tmp_path / "report.html")
    html = (tmp_path / "report.html").read_text(encoding="utf-8")
    section = html[html.index('<section id="sweep">'):]
    assert section.count("<svg") == 3 and "over the grid" in section
    failed = section[section.index("Points that did not succeed"):]
    assert failed.count("<tr>") == 1 + 7 and "a bug in a point" in failed and "must be greater than 0, got -1" in failed


def test_resume_runs_exactly_the_missing_points(tmp_path, threads_client):
    plan = plan_sweep(axis_case(GRID))
    out = tmp_path / "out"
    first = run_sweep(plan, out, client=threads_client, chunk_rows=1)
    parts = sorted((out / "chunks").glob("part-*.parquet"))
    assert len(parts) == 6
    kept = pd.concat([pd.read_parquet(p) for p in parts[:2]])
    for part in parts[2:]:  # as if interrupted after two chunks
        part.unlink()
    (out / "sweep.parquet").unlink()
    again = run_sweep(plan, out, client=threads_client, resume=True)
    assert len(kept) == 2 and again.run_points == tuple(sorted(set(range(6)) - set(kept["point"])))
    table = pd.read_parquet(again.table_path)
    assert list(table["point"]) == list(range(6))
    merged = table.set_index("point")
    for row in kept.itertuples(index=False):
        assert merged.loc[row.point, "wall_time_s"] == row.wall_time_s  # the kept rows were not run again
    pd.testing.assert_frame_equal(table.drop(columns="wall_time_s"), first.table.drop(columns="wall_time_s"))
    # another sweep in that folder is not resumed
    other = plan_sweep(axis_case(GRID.replace('"5e8 N/m", ', "")))
    with pytest.raises(Exception, match="holds another sweep"):
        run_sweep(other, out, client=threads_client, resume=True)


def test_monte_carlo_sweep_report_quantiles(tmp_path, threads_client):
    plan = plan_sweep(axis_case("""
monte_carlo:
  samples: 12
  seed: 3
  distributions:
    model.couplings[k_structure].stiffness: {uniform: [0.8, 1.2], relative: true}
analyses: [modal]
outputs: {f1: modal.first_flexible.frequency_hz}
"""))
    result = run_sweep(plan, tmp_path / "out", client=threads_client)
    assert result.exit_code == 0 and len(result.table) == 12
    k = result.table["model.couplings[k_structure].stiffness"].to_numpy()
    np.testing.assert_allclose(result.table["f1"], np.sqrt(k / 3899.0) / (2 * math.pi), rtol=2e-3)
    statistics = result.to_dict()["statistics"]["f1"]
    assert statistics["count"] == 12
    assert statistics["quantiles"]["50%"] == float(np.quantile(result.table["f1"], 0.5))
    from mechsim.report.render import write_sweep_report

    write_sweep_report(result, tmp_path / "report.html")
    html = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert "distribution over the points" in html and f"50 %: {statistics['quantiles']['50%']:.5g}" in html


def test_a_scheduler_that_is_not_an_address_is_bad_input():
    from mechsim.sweep import SweepError, connect

    with pytest.raises(SweepError, match="give local or an address such as tcp://HOST:8786") as raised:
        connect("10.0.0.5:8786", None)
    assert raised.value.exit_code == 2


# ------------------------------------------------------------------------------------ real processes
FREQUENCY_GRID = """
parameters:
  model.couplings[k_structure].stiffness: {range: ["5e8 N/m", "2e9 N/m"], count: 8, spacing: log}
  model.bodies[load].mass: {values: ["8 kg", "16 kg"]}
analyses: [modal, frequency]
outputs:
  f1: modal.first_flexible.frequency_hz
  pm_speed: frequency.speed.phase_margin_deg
  gm_speed: frequency.speed.gain_margin_db
"""


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait(predicate, timeout: float, what: str):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return
        time.sleep(0.2)
    raise AssertionError(f"timed out waiting for {what}")


class Lines:
    """The stderr lines of a child, read as they come (a thread), to act on its progress."""

    def __init__(self, stream):
        import threading

        self.lines: list[str] = []
        self.stream = stream
        self.thread = threading.Thread(target=lambda: self.lines.extend(iter(stream.readline, "")), daemon=True)
        self.thread.start()

    def done(self) -> int:
        """Points the child reported finished so far."""
        import re

        counts = [int(m.group(1)) for line in list(self.lines) for m in [re.search(r"sweep: \[(\d+)/\d+\]", line)] if m]
        return max(counts, default=0)

    def text(self) -> str:
        self.thread.join(timeout=60)
        self.stream.close()
        return "".join(self.lines)


def _check_against_single_runs(plan, table):
    assert list(table["point"]) == list(range(len(plan.points))) and set(table["status"]) == {"ok"}
    for index in (0, len(plan.points) - 1):  # the ends of the grid: every value of both axes
        for name, value in single(plan, index).items():
            assert table.iloc[index][name] == value, (index, name)


@pytest.mark.slow
def test_cli_sigint_then_resume(tmp_path):
    """`mechsim sweep` on a LocalCluster of two processes, interrupted with SIGINT after its first
    chunk; --resume runs the points that are missing and keeps the others."""
    case = axis_case(FREQUENCY_GRID, tmp_path)
    out = tmp_path / "out"
    command = [sys.executable, "-m", "mechsim", "sweep", str(case), "-o", str(out), "--workers", "2", "--no-report"]
    child = subprocess.Popen(command, env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    progress = Lines(child.stderr)
    _wait(lambda: progress.done() > 0, 240, "the first point")
    child.send_signal(signal.SIGINT)
    child.wait(timeout=120)
    stderr = progress.text()
    assert child.returncode == 130, stderr
    kept = pd.concat([pd.read_parquet(p) for p in sorted((out / "chunks").glob("part-*.parquet"))])
    assert 0 < len(kept) < 16, stderr  # every point finished before the interruption was written
    resumed = subprocess.run(command + ["--resume", "--json"], env=_env(), capture_output=True, text=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr
    document = json.loads(resumed.stdout)
    assert document["points"] == 16 and document["failed"] == 0 and Path(document["table"]) == out / "sweep.parquet"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ran"] == 16 - len(kept)
    table = pd.read_parquet(out / "sweep.parquet")
    merged = table.set_index("point")
    for row in kept.itertuples(index=False):
        assert merged.loc[row.point, "wall_time_s"] == row.wall_time_s
    _check_against_single_runs(plan_sweep(load_case(case)), table)


@pytest.mark.slow
def test_scheduler_and_workers_as_processes_one_killed(tmp_path):
    """A `dask scheduler` and two `dask worker` processes on 127.0.0.1; one worker is killed
    (SIGKILL) mid-sweep: its points are run again on the other, no point is lost, the numbers are
    those of the points run alone."""
    dask = Path(sys.executable).with_name("dask")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    logs = tmp_path / "logs"
    logs.mkdir()
    started, files = [], []

    def log(name: str):
        files.append(open(logs / name, "w"))
        return files[-1]

    try:
        started.append(subprocess.Popen([str(dask), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                         "--dashboard-address", ":0"], env=_env(),
                                        stdout=subprocess.DEVNULL, stderr=log("scheduler.log")))
        for n in range(2):
            started.append(subprocess.Popen([str(dask), "worker", address, "--nthreads", "1", "--no-nanny",
                                             "--name", f"w{n}"], env=_env(), stdout=subprocess.DEVNULL,
                                            stderr=log(f"worker{n}.log")))
        case = axis_case(FREQUENCY_GRID, tmp_path)
        out = tmp_path / "out"
        sweep = subprocess.Popen([sys.executable, "-m", "mechsim", "sweep", str(case), "-o", str(out), "--scheduler",
                                  address, "--workers", "2", "--no-report", "--json"], env=_env(),
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        progress = Lines(sweep.stderr)
        _wait(lambda: progress.done() > 0, 240, "the first point")
        assert sweep.poll() is None and progress.done() < 16  # mid-sweep
        started[2].kill()  # one worker dies
        assert started[2].wait(timeout=30) == -signal.SIGKILL
        stdout = sweep.stdout.read()
        sweep.stdout.close()
        sweep.wait(timeout=600)
        stderr = progress.text()
        assert sweep.returncode == 0, stderr
        document = json.loads(stdout)
        assert document["points"] == 16 and document["failed"] == 0
        table = pd.read_parquet(document["table"])
        _check_against_single_runs(plan_sweep(load_case(case)), table)
        summary = json.loads((out / "summary.json").read_text())
        assert summary["workers"] == 2
    finally:
        for process in reversed(started):
            if process.poll() is None:
                process.terminate()
                try:
                    process.wait(timeout=20)
                except subprocess.TimeoutExpired:
                    process.kill()
                    process.wait()
        for handle in files:
            handle.close()


@pytest.mark.slow
def test_batch_on_a_dask_local_cluster(tmp_path):
    """`mechsim batch --scheduler local`: the cases' `mechsim run` children started by Dask workers,
    outcomes in the order of the files, the exit code of the most severe."""
    good = tmp_path / "modes.yaml"
    good.write_text((CASES / "sicomat_5m4s.yaml").read_text(encoding="utf-8").split("\n  reduce:")[0] + "\n")
    bad = tmp_path / "broken.yaml"
    bad.write_text("model: {type: lumped, bodies: [{name: a, mass: -1}]}\n")
    out = tmp_path / "out"
    result = subprocess.run([sys.executable, "-m", "mechsim", "batch", str(good), str(bad), "-o", str(out), "--jobs", "2",
                             "--no-pdf", "--scheduler", "local"], env=_env(), capture_output=True, text=True, timeout=600)
    assert result.returncode == 2, result.stderr
    assert "on 2 Dask worker(s) (local)" in result.stderr and "[2/2]" in result.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert [(Path(c["file"]).name, c["status"]) for c in summary["cases"]] == [("modes.yaml", "passed"), ("broken.yaml", "bad input")]
    assert (out / "modes" / "report.html").is_file() and 'href="modes/report.html"' in (out / "index.html").read_text()


@pytest.mark.slow
def test_critical_speed_against_conicity_equals_single_runs_and_falls(tmp_path, threads_client):
    """The bundled rail sweep: every point equal to the critical-speed analysis run alone with that
    conicity (bitwise); the critical speed falls monotonically as the conicity grows and the hunting
    frequency rises; a single suspended wheelset's closed form (v_crit ~ 1/sqrt(conicity)) bounds
    how steeply it may fall: a bogie vehicle's critical speed falls less steeply than that."""
    plan = plan_sweep(load_case(CASES / "sweep_rail_conicity.yaml"))
    result = run_sweep(plan, tmp_path / "out", client=threads_client)
    table = pd.read_parquet(result.table_path)
    assert set(table["status"]) == {"ok"} and len(table) == 8
    for index in (0, 7):
        alone = single(plan, index)
        assert table["v_crit"].iloc[index] == alone["v_crit"] and table["f_hunt"].iloc[index] == alone["f_hunt"]
    conicity = table["analyses.critical_speed.conicity"].to_numpy()
    np.testing.assert_allclose(conicity[[0, -1]], [0.05, 0.4], rtol=1e-12)
    v, f = table["v_crit"].to_numpy(), table["f_hunt"].to_numpy()
    assert np.all(np.diff(v) < 0) and np.all(np.diff(f) > 0)
    slope = np.polyfit(np.log(conicity), np.log(v), 1)[0]
    assert -0.5 < slope < 0


# ------------------------------------------------------------------------------------ sensitivity
def ishigami(x: np.ndarray, a: float = 7.0, b: float = 0.1) -> np.ndarray:
    return np.sin(x[:, 0]) + a * np.sin(x[:, 1]) ** 2 + b * x[:, 2] ** 4 * np.sin(x[:, 0])


def ishigami_indices(a: float = 7.0, b: float = 0.1) -> tuple[list, list]:
    """Closed-form S1 and ST of the Ishigami function on [-pi, pi]^3 (Ishigami & Homma 1990;
    Sobol' & Levitan 1999): V1 = (1 + b pi^4 / 5)^2 / 2, V2 = a^2 / 8, V13 = 8 b^2 pi^8 / 225."""
    pi = math.pi
    v = a * a / 8 + b * pi ** 4 / 5 + b * b * pi ** 8 / 18 + 0.5
    v1, v2, v13 = 0.5 * (1 + b * pi ** 4 / 5) ** 2, a * a / 8, 8 * b * b * pi ** 8 / 225
    return [v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v]


def test_sobol_indices_of_the_ishigami_function_against_the_closed_form():
    from mechsim.case.schema import SensitivitySpec
    from mechsim.sweep import sensitivity_indices, sensitivity_samples

    spec = SensitivitySpec(method="sobol", samples=1024, seed=1, bounds={f"x{i}": (-math.pi, math.pi) for i in range(3)})
    x = sensitivity_samples(spec)
    assert x.shape == (1024 * 5, 3)
    found = sensitivity_indices(spec, x, ishigami(x))
    s1, st = ishigami_indices()
    for i, path in enumerate(found):
        # 1024 base samples: the estimators' error is about 0.01-0.02 (seeds 1-3 stay within 0.025)
        np.testing.assert_allclose(found[path]["S1"], s1[i], atol=0.03)
        np.testing.assert_allclose(found[path]["ST"], st[i], atol=0.03)
        # and the closed form lies inside the 95 % bootstrap interval SALib reports
        assert abs(found[path]["S1"] - s1[i]) <= found[path]["S1_conf"]
        assert abs(found[path]["ST"] - st[i]) <= found[path]["ST_conf"]


def test_morris_effects_of_a_linear_function_are_its_slopes_times_the_ranges():
    """f = 2 x0 - 0.5 x1 + 0 x2: every elementary effect is the slope times the range (SALib's
    effects are per unit of the scaled [0, 1] axis), so mu* = |slope| (hi - lo), sigma = 0."""
    from mechsim.case.schema import SensitivitySpec
    from mechsim.sweep import sensitivity_indices, sensitivity_samples

    spec = SensitivitySpec(method="morris", samples=10, seed=4, bounds={"x0": (1.0, 3.0), "x1": (0.0, 10.0), "x2": (-1.0, 1.0)})
    x = sensitivity_samples(spec)
    assert x.shape == (10 * 4, 3)
    found = sensitivity_indices(spec, x, 2.0 * x[:, 0] - 0.5 * x[:, 1])
    np.testing.assert_allclose([found[p]["mu_star"] for p in found], [4.0, 5.0, 0.0], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose([found[p]["mu"] for p in found], [4.0, -5.0, 0.0], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose([found[p]["sigma"] for p in found], [0.0, 0.0, 0.0], atol=1e-12)


SENSITIVITY = """
sensitivity:
  method: morris
  samples: 4
  seed: 11
  bounds:
    model.couplings[k_structure].stiffness: [5e8 N/m, 2e9 N/m]
    model.bodies[load].mass: [5 kg, 20 kg]
analyses: [modal]
outputs: {f1: modal.first_flexible.frequency_hz}
"""


def test_sensitivity_plan_is_seeded():
    one, two = plan_sweep(axis_case(SENSITIVITY)), plan_sweep(axis_case(SENSITIVITY))
    assert one.kind == "sensitivity" and one.units == ("N/m", "kg") and len(one.points) == 4 * 3
    assert one.points == two.points and one.digest == two.digest
    other = plan_sweep(axis_case(SENSITIVITY.replace("seed: 11", "seed: 12")))
    assert other.points != one.points and other.digest != one.digest
    k = np.array([p[0] for p in one.points])
    assert k.min() >= 5e8 and k.max() <= 2e9


def test_morris_sweep_of_the_first_mode_against_the_lumped_formula(tmp_path, threads_client):
    """The points run as a sweep; mu* of f1 against the effects of f1 = sqrt(k / (m_structure +
    m_secondary)) / 2 pi at the same points (rtol 2e-3 as the lumped formula's own error); the
    load mass (10.8 kg under 3899 kg) has an effect three orders smaller."""
    plan = plan_sweep(axis_case(SENSITIVITY))
    result = run_sweep(plan, tmp_path / "out", client=threads_client)
    assert set(result.table["status"]) == {"ok"}
    found = result.sensitivity["f1"]["indices"]
    k = np.array([p[0] for p in plan.points])
    lumped = np.sqrt(k / (3667.0 + 232.0)) / (2 * math.pi)
    effects = []
    for start in range(0, len(k), 3):  # a trajectory: 3 points, each step moves one path by the Morris step
        for j in range(start, start + 2):
            if k[j + 1] != k[j]:
                step = (k[j + 1] - k[j]) / (2e9 - 5e8)  # on the [0, 1] axis: +-levels/(2(levels-1)) = +-2/3
                np.testing.assert_allclose(abs(step), 2 / 3, rtol=1e-12)
                effects.append((lumped[j + 1] - lumped[j]) / step)
    assert len(effects) == 4
    np.testing.assert_allclose(found["model.couplings[k_structure].stiffness"]["mu_star"], np.mean(np.abs(effects)), rtol=2e-3)
    assert found["model.bodies[load].mass"]["mu_star"] < 1e-3 * found["model.couplings[k_structure].stiffness"]["mu_star"]
    document = result.to_dict()["sensitivity"]
    assert document["method"] == "morris" and document["outputs"]["f1"]["indices"] == found
    json.dumps(document)
    from mechsim.report.render import write_sweep_report

    write_sweep_report(result, tmp_path / "report.html")
    html = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert "Sensitivity indices (morris)" in html and "morris indices with their bootstrap intervals" in html
    section = html[html.index("Sensitivity indices (morris)"):]
    assert "<svg" in section and "no indices" not in section


def test_a_failed_point_leaves_no_indices(tmp_path, threads_client, monkeypatch):
    from mechsim import pipeline

    modal = pipeline.ANALYSES["modal"]
    plan = plan_sweep(axis_case(SENSITIVITY))
    doomed = plan.points[5][1]

    def flaky(case, system, spec, earlier):
        if case.spec.model.bodies[4].mass == doomed:
            raise ZeroDivisionError("a division in a point")
        return modal(case, system, spec, earlier)

    monkeypatch.setitem(pipeline.ANALYSES, "modal", flaky)
    result = run_sweep(plan, tmp_path / "out", client=threads_client)
    bad = int((result.table["status"] != "ok").sum())
    assert bad >= 1
    found = result.sensitivity["f1"]
    assert found["indices"] is None and f"{bad} of 12 point(s) did not succeed" in found["note"]
    from mechsim.report.render import write_sweep_report

    write_sweep_report(result, tmp_path / "report.html")
    html = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert "no indices" in html and "the estimators need every point" in html


def lumped_sobol(k: tuple[float, float], m: tuple[float, float], m_other: float) -> tuple[float, float]:
    """Closed-form first-order indices of f = sqrt(k) / sqrt(m + m_other) / 2 pi for independent
    k ~ U(k), m ~ U(m): f = g(k) h(m), V_k = Var g (E h)^2, V_m = Var h (E g)^2,
    V = E g^2 E h^2 - (E g E h)^2 (the constant 1 / 2 pi cancels); with two factors the total
    index of one is 1 - S1 of the other. Returns (S1 of k, S1 of m)."""
    (a, b), (c, d) = k, m
    eg = 2 / 3 * (b ** 1.5 - a ** 1.5) / (b - a)
    eg2 = (a + b) / 2
    eh = 2 * (math.sqrt(d + m_other) - math.sqrt(c + m_other)) / (d - c)
    eh2 = math.log((d + m_other) / (c + m_other)) / (d - c)
    v = eg2 * eh2 - (eg * eh) ** 2
    return (eg2 - eg ** 2) * eh ** 2 / v, (eh2 - eh ** 2) * eg ** 2 / v


@pytest.mark.slow
def test_sobol_sweep_of_the_first_mode_against_the_closed_form(tmp_path, threads_client):
    """A Sobol sweep of the 5M4S first mode over the structure's stiffness and mass: S1 of each
    against the closed form of the lumped f1 = sqrt(k / (m_structure + m_secondary)) / 2 pi."""
    text = SENSITIVITY.replace("method: morris", "method: sobol").replace("samples: 4", "samples: 256").replace(
        "model.bodies[load].mass: [5 kg, 20 kg]", "model.bodies[structure].mass: [2500 kg, 5000 kg]")
    plan = plan_sweep(axis_case(text))
    assert len(plan.points) == 256 * 4
    result = run_sweep(plan, tmp_path / "out", client=threads_client)
    assert set(result.table["status"]) == {"ok"}
    found = result.sensitivity["f1"]["indices"]
    s_k, s_m = lumped_sobol((5e8, 2e9), (2500.0, 5000.0), 232.0)
    got = found["model.couplings[k_structure].stiffness"], found["model.bodies[structure].mass"]
    np.testing.assert_allclose([got[0]["S1"], got[1]["S1"]], [s_k, s_m], atol=0.03)
    np.testing.assert_allclose([got[0]["ST"], got[1]["ST"]], [1 - s_m, 1 - s_k], atol=0.03)
    print("sobol f1:", [(g["S1"], g["S1_conf"], g["ST"], g["ST_conf"]) for g in got], "closed form:", s_k, s_m)


def test_a_resumed_sensitivity_sweep_runs_only_the_missing_points(tmp_path, threads_client):
    plan = plan_sweep(axis_case(SENSITIVITY))
    first = run_sweep(plan, tmp_path / "out", client=threads_client, chunk_rows=4, chunk_seconds=600.0)
    parts = sorted((tmp_path / "out" / "chunks").glob("part-*.parquet"))
    assert len(parts) == 3  # 12 rows in chunks of 4
    lost = set(int(p) for p in pd.read_parquet(parts[-1])["point"])
    parts[-1].unlink()
    again = run_sweep(plan, tmp_path / "out", client=threads_client, resume=True)
    assert set(again.run_points) == lost and len(again.table) == 12
    assert again.sensitivity == first.sensitivity  # the same numbers at every point, so the same indices


@pytest.mark.slow
def test_sensitivity_report_prints_inside_the_page(tmp_path, threads_client):
    """The sensitivity section (indices tables with long case paths, the bar charts) laid out by
    WeasyPrint: no box past the content area, every figure in the document."""
    from mechsim.pipeline import CaseResult
    from mechsim.report.render import build_figures, layout_pdf, render_html

    from .test_report_layout import boxes_outside, figure_images

    text = SENSITIVITY.replace("samples: 4", "samples: 2").replace(
        "    model.bodies[load].mass: [5 kg, 20 kg]\n",
        "    model.bodies[load].mass: [5 kg, 20 kg]\n    model.bodies[structure].mass: [3000 kg, 4000 kg]\n"
        "    model.couplings[k_sensor].stiffness: [3e8 N/m, 4.5e8 N/m]\n"
        "    model.couplings[k_load].stiffness: [8e6 N/m, 1.2e7 N/m]\n").replace(
        "outputs: {f1: modal.first_flexible.frequency_hz}",
        "outputs: {f1: modal.first_flexible.frequency_hz, f3: 'modal.modes[3].frequency_hz'}")
    plan = plan_sweep(axis_case(text))
    assert len(plan.points) == 2 * 6
    result = run_sweep(plan, tmp_path / "out", client=threads_client)
    assert all(v["indices"] is not None for v in result.sensitivity.values())
    case_result = CaseResult(case=plan.case, system=None, results={"sweep": result})
    figures = build_figures(case_result)
    assert sorted(figures) == ["sweep_f1", "sweep_f3"]
    document = layout_pdf(render_html(case_result, figures))
    assert boxes_outside(document) == []
    assert figure_images(document) == 2
