"""mechsim sweep on the 5M4S axis: per-point overhead, 2 workers against 1, and a shell loop of
`mechsim run` over edited case files, side by side in one process.

    python benchmarks/sweep.py [--points 200] [--files 10] [--repeat 1]

The sweep: the case of cases/sicomat_5m4s_axis.yaml on a grid of k_structure (points/10 values,
log 5e8..2e9 N/m) x the load mass (10 values, log 5..20 kg), each point running modal and
frequency (the sweep's outputs: f1 and the speed loop's margins).

Printed, each the best of --repeat:

* analyses alone: run_case(modal, frequency) on every point's case, built beforehand, in this
  process -- what the points cost without a sweep;
* substitution: set_values for every point (the validated case of a point, without analyses);
* the sweep on a LocalCluster of 1 and of 2 worker processes, warmed up first (each worker has run
  a point, so imports and numba's cache are loaded, as in any sweep longer than a few points);
  the per-point overhead of the sweep is its wall time less the time its points spent inside
  run_point (their wall_time_s), over the points, plus the substitution; and, less exactly on a
  loaded machine, the sweep's wall time less the analyses alone;
* the same with modal only (an analysis of a few ms, where the overhead is most of the point);
* a shell loop: `mechsim run FILE -o DIR --no-pdf` over --files edited copies of the case (the
  grid's first points written into the YAML text), one process each, extrapolated to --points.

Targets (issue 16): overhead <= 20 ms a point; 2 workers >= 1.8x the throughput of 1 on this 2-core
machine; >= 10x faster than the shell loop.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the mechsim CLI runs

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import mechsim  # noqa: E402
from mechsim.case.paths import set_values  # noqa: E402
from mechsim.pipeline import run_case  # noqa: E402
from mechsim.sweep import plan_sweep, run_point, run_sweep  # noqa: E402
from _timing import best_of as best  # noqa: E402

AXIS = (ROOT / "cases" / "sicomat_5m4s_axis.yaml").read_text(encoding="utf-8").split("\nanalyses:")[0]


def sweep_text(points: int, analyses: str) -> str:
    count = max(1, points // 10)
    return AXIS + f"""
analyses:
  modal: {{}}
  frequency: {{}}
  sweep:
    parameters:
      model.couplings[k_structure].stiffness: {{range: ["5e8 N/m", "2e9 N/m"], count: {count}, spacing: log}}
      model.bodies[load].mass: {{range: ["5 kg", "20 kg"], count: 10, spacing: log}}
    analyses: [{analyses}]
    outputs:
      f1: modal.first_flexible.frequency_hz
""" + ("""      pm_speed: frequency.speed.phase_margin_deg
      gm_speed: frequency.speed.gain_margin_db
""" if "frequency" in analyses else "")



def warm_client(workers: int, plan):
    from dask.distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                           silence_logs=40)
    client = Client(cluster)
    # one point on each worker: imports, compiled code and caches loaded before the timing
    names = list(client.scheduler_info()["workers"])
    futures = [client.submit(run_point, plan.case, plan.parameters, plan.analyses, plan.outputs, 0, plan.points[0],
                             workers=[name], pure=False, allow_other_workers=False) for name in names]
    client.gather(futures)
    return client, cluster


def timed_sweep(plan, workers: int, repeat: int, folder: Path) -> tuple[float, float]:
    """(best wall time of the sweep, time its points spent inside run_point in that run)."""
    client, cluster = warm_client(workers, plan)
    try:
        runs = []
        for i in range(repeat):
            start = time.perf_counter()
            result = run_sweep(plan, folder / f"w{workers}-{i}", client=client)
            wall = time.perf_counter() - start
            assert result.exit_code == 0, result.failed
            runs.append((wall, float(result.table["wall_time_s"].sum())))
        return min(runs)
    finally:
        client.close()
        cluster.close()


def shell_loop(case_text: str, plan, files: int, folder: Path) -> float:
    """`mechsim run` on `files` edited copies of the case, one after another."""
    folder.mkdir(parents=True, exist_ok=True)
    base = case_text.split("\n  sweep:")[0] + "\n"
    paths = []
    for index in range(files):
        k, mass = plan.points[index]
        text = base.replace("stiffness: 1.0e9 N/m", f"stiffness: {k!r} N/m", 1).replace("mass: 10.8 kg", f"mass: {mass!r} kg", 1)
        assert text != base
        path = folder / f"point{index}.yaml"
        path.write_text(text, encoding="utf-8")
        paths.append(path)
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    start = time.perf_counter()
    for index, path in enumerate(paths):
        subprocess.run([sys.executable, "-m", "mechsim", "run", str(path), "-o", str(folder / f"out{index}"), "--no-pdf"],
                       check=True, env=env, capture_output=True)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--points", type=int, default=200)
    parser.add_argument("--files", type=int, default=10, help="edited files for the shell loop (extrapolated)")
    parser.add_argument("--repeat", type=int, default=1)
    parser.add_argument("--skip-modal-only", action="store_true")
    args = parser.parse_args()
    folder = Path(tempfile.mkdtemp(prefix="mechsim-bench-sweep-"))
    try:
        text = sweep_text(args.points, "modal, frequency")
        plan = plan_sweep(mechsim.case_from_text(text))
        n = len(plan.points)
        print(f"mechsim sweep benchmark: {n} points of modal + frequency on the 5M4S axis "
              f"(OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}, {os.cpu_count()} CPUs)")
        run_case(set_values(plan.case, plan.values(0)), only=plan.analyses)  # warm this process too
        t_subst, cases = best(args.repeat, lambda: [set_values(plan.case, plan.values(i)) for i in range(n)])
        t_analyses, _ = best(args.repeat, lambda: [run_case(c, only=plan.analyses) for c in cases])
        print(f"  analyses alone (in process)      {t_analyses:8.2f} s   {1e3 * t_analyses / n:8.2f} ms/point")
        print(f"  substitution + validation        {t_subst:8.3f} s   {1e3 * t_subst / n:8.2f} ms/point")
        wall1, inside1 = timed_sweep(plan, 1, args.repeat, folder)
        wall2, inside2 = timed_sweep(plan, 2, args.repeat, folder)
        dask1 = (wall1 - inside1) / n
        print(f"  sweep, 1 worker                  {wall1:8.2f} s   {1e3 * wall1 / n:8.2f} ms/point "
              f"(points inside run_point {inside1:.2f} s)")
        print(f"  sweep, 2 workers                 {wall2:8.2f} s   {1e3 * wall2 / n:8.2f} ms/point "
              f"(points inside run_point {inside2:.2f} s)")
        print(f"  overhead a point (1 worker): outside run_point {1e3 * dask1:.2f} ms + substitution "
              f"{1e3 * t_subst / n:.2f} ms = {1e3 * (dask1 + t_subst / n):.2f} ms (target <= 20 ms); "
              f"sweep - analyses alone: {1e3 * (wall1 - t_analyses) / n:.2f} ms")
        print(f"  throughput 2 workers / 1 worker: {wall1 / wall2:.2f}x (target >= 1.8x)")
        if not args.skip_modal_only:
            modal_plan = plan_sweep(mechsim.case_from_text(sweep_text(args.points, "modal")))
            modal_cases = [set_values(modal_plan.case, modal_plan.values(i)) for i in range(n)]
            t_modal, _ = best(args.repeat, lambda: [run_case(c, only=("modal",)) for c in modal_cases])
            wall_m, inside_m = timed_sweep(modal_plan, 1, args.repeat, folder)
            print(f"  modal only: analyses alone {1e3 * t_modal / n:.2f} ms/point, sweep (1 worker) "
                  f"{1e3 * wall_m / n:.2f} ms/point, outside run_point {1e3 * (wall_m - inside_m) / n:.2f} ms/point")
        t_shell = shell_loop(text, plan, args.files, folder / "shell")
        per_file = t_shell / args.files
        print(f"  shell loop of mechsim run        {t_shell:8.2f} s for {args.files} files = {per_file:.2f} s/file; "
              f"{n} files extrapolated: {per_file * n:.0f} s")
        print(f"  sweep (2 workers) against the shell loop: {per_file * n / wall2:.1f}x faster (target >= 10x); "
              f"1 worker: {per_file * n / wall1:.1f}x")
    finally:
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
