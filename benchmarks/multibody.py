"""Multibody speed: the seed's Stewart platform in mechsim and in Exudyn, side by side in one process,
and all forward-kinematics solutions of Dietmaier's platform.

    python benchmarks/multibody.py [--repeat 3] [--skip-python]

1. The seed's platform (13 bodies, 6 legs driven by Table 2's strokes) for 10 s at h = 1 ms with
   every joint reaction recorded: mechsim's HHT (alpha = -0.1) and Exudyn's generalized-alpha
   (spectral radius 0.818, the same numerical damping), both index 3, Newton tolerance 1e-10,
   Euler-parameter nodes. Prints the best wall time of ``--repeat`` runs and the process CPU
   time of that run (the machine is shared: wall times vary with the load), the ratio
   mechsim / Exudyn, mechsim's real-time factor, and the largest differences of the platform
   trajectory and of the upper joint reactions between the two engines (they must be computing
   the same thing). Targets (issue 13): ratio <= 0.5 and real-time factor >= 10.
2. The same mechsim run with the dense LU of the whole iteration matrix instead of the Schur
   complement on the joint multipliers (the complexity the Schur path adds must pay).
3. Without numba (``NUMBA_DISABLE_JIT=1``, in a subprocess, 0.05 s simulated): the per-step cost
   of the same kernel as plain Python (skip with ``--skip-python``).
4. ``all_forward_solutions`` on Dietmaier's platform: time and number of real solutions (target
   <= 30 s, 40 solutions).
5. The whole commands, each in a fresh process (interpreter start, imports, case loading, model
   assembly, loading the compiled kernels, integration, naming the signals, printing), beside the
   in-process ``mechsim.simulate`` of the same case and its integration alone:
   ``mechsim simulate cases/stewart_platform.yaml`` (the seed's Table 2, 12.5 s at 1 ms),
   ``mechsim simulate cases/stewart_bldc.yaml`` (six drives coupled at every 0.5 ms step) and
   ``mechsim kinematics cases/stewart_dietmaier.yaml --all`` (target <= 30 s).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # same BLAS setting as the mechsim CLI, for everyone

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from mechsim.multibody.hht import HHT  # noqa: E402
from mechsim.multibody.kinematics import StewartGeometry, all_forward_solutions  # noqa: E402
from mechsim.multibody.stewart import seed_platform, seed_strokes  # noqa: E402

AMPLITUDES = (0.02, -0.06, 0.02, -0.02, 0.08, -0.02)
ALPHA = -0.1
STEP = 1e-3
DURATION = 10.0


def timed(function, repeat):
    best = None
    for _ in range(repeat):
        wall, cpu = time.perf_counter(), time.process_time()
        value = function()
        wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
        if best is None or wall < best[0]:
            best = (wall, cpu, value)
    return best


def run_mechsim(model, platform, linear_solver="auto", duration=DURATION):
    sim = HHT(model, step=STEP, alpha=ALPHA, linear_solver=linear_solver)
    sim.advance(duration)
    return platform.signals(sim.result())


def run_exudyn(platform):
    from tests.multibody import exudyn_stewart

    rho = (1 + ALPHA) / (1 - ALPHA)
    return exudyn_stewart.run(platform, AMPLITUDES, step=STEP, end_time=DURATION, spectral_radius=rho, tolerance=1e-10)


def python_step_cost() -> float:
    """Seconds per step of the kernel as plain Python (subprocess with NUMBA_DISABLE_JIT=1)."""
    code = (
        "import time, sys; sys.path.insert(0, %r)\n"
        "from mechsim.multibody.hht import HHT\n"
        "from mechsim.multibody.stewart import seed_platform, seed_strokes\n"
        "p = seed_platform(); m = p.system(seed_strokes()).assemble()\n"
        "sim = HHT(m, step=1e-3, alpha=-0.1); t = time.perf_counter(); sim.advance(0.05)\n"
        "print((time.perf_counter() - t) / 50)\n" % str(ROOT)
    )
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--skip-python", action="store_true")
    args = parser.parse_args()

    platform = seed_platform()
    t0 = time.perf_counter()
    model = platform.system(seed_strokes()).assemble()
    assemble = time.perf_counter() - t0
    run_mechsim(model, platform, duration=0.01)  # compile / load the numba cache outside the timing
    run_mechsim(model, platform, linear_solver="dense", duration=0.01)
    wall_m, cpu_m, result = timed(lambda: run_mechsim(model, platform), args.repeat)

    try:
        import exudyn  # noqa: F401
    except ImportError:
        print("exudyn is not installed (pip install exudyn): no side-by-side comparison")
        wall_e = None
    else:
        wall_e, cpu_e, (et, eout) = timed(lambda: run_exudyn(platform), args.repeat)

    print(f"Stewart platform (seed), {DURATION:g} s at h = {STEP * 1e3:g} ms, reactions recorded; "
          f"mechsim assembly {assemble * 1e3:.0f} ms (not in the times)")
    print(f"  mechsim HHT alpha={ALPHA:g}      wall {wall_m:6.3f} s  cpu {cpu_m:6.3f} s  "
          f"real-time factor {DURATION / wall_m:6.1f}  ({result.stats['corrections'] / result.stats['steps']:.2f} "
          f"Newton corrections/step, {result.stats['refactorisations']} factorisations)")
    if wall_e is not None:
        print(f"  Exudyn generalized-alpha      wall {wall_e:6.3f} s  cpu {cpu_e:6.3f} s")
        print(f"  ratio mechsim / Exudyn        wall {wall_m / wall_e:6.3f}    cpu {cpu_m / cpu_e:6.3f}   (target <= 0.5)")
        pos = np.column_stack([result[f"platform:{a}"] for a in "xyz"])
        dpos = np.max(np.abs(pos - eout["platform:position"]))
        forces = np.stack([np.column_stack([result[f"upper{i}:F{a}"] for a in "xyz"]) for i in range(1, 7)])
        # Exudyn's spherical-joint force acts on its first body (the leg): the opposite of mechsim's
        exu_forces = -np.stack([eout[f"upper{i}"] for i in range(1, 7)])
        settled = et >= 0.5  # both start from the same consistent state; compare after 0.5 s
        dforce = np.max(np.abs(forces[:, settled] - exu_forces[:, settled])) / np.max(np.abs(forces))
        print(f"  agreement: platform position {dpos:.2e} m (fixed by the strokes: kinematics); upper joint reactions "
              f"{dforce:.2e} of the peak (t >= 0.5 s; the dynamic check)")
    wall_d, cpu_d, _ = timed(lambda: run_mechsim(model, platform, linear_solver="dense"), args.repeat)
    print(f"  mechsim, dense LU instead of the Schur complement: wall {wall_d:6.3f} s  cpu {cpu_d:6.3f} s "
          f"(Schur path {cpu_d / cpu_m:.2f}x faster by cpu)")
    if not args.skip_python:
        per_step = python_step_cost()
        print(f"  mechsim kernel as plain Python (NUMBA_DISABLE_JIT=1): {per_step * 1e3:.1f} ms a step, "
              f"{per_step * DURATION / STEP / wall_m:.0f}x the compiled run")

    data = json.loads((ROOT / "tests" / "data" / "stewart" / "dietmaier_40real_fkSGP.json").read_text())
    geometry = StewartGeometry(np.array(data["X_base"]), np.array(data["x_platform"]))
    all_forward_solutions(geometry, data["leg_lengths"])  # compile
    wall_k, cpu_k, sols = timed(lambda: all_forward_solutions(geometry, data["leg_lengths"]), args.repeat)
    print(f"all forward solutions, Dietmaier's platform: {len(sols.solutions)} real of {sols.complex_solutions} "
          f"complex, largest leg residual {max(s.residual for s in sols.solutions):.1e} m, wall {wall_k:.2f} s "
          f"cpu {cpu_k:.2f} s (target <= 30 s, 40 solutions)")
    commands(args.repeat)


def command(*args: str) -> tuple[float, float]:
    """(wall, cpu) seconds of a mechsim command in a fresh process (cpu: the child's user + system)."""
    import resource

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "mechsim", *args], check=True, capture_output=True, cwd=ROOT)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def commands(repeat: int) -> None:
    import mechsim

    for case_file in ("cases/stewart_platform.yaml", "cases/stewart_bldc.yaml"):
        case = mechsim.load_case(ROOT / case_file)
        mechsim.simulate(case)  # load the compiled kernels once
        wall_i, cpu_i, runs = timed(lambda: mechsim.simulate(case), repeat)
        run = next(iter(runs.runs.values()))
        best = min((command("simulate", case_file) for _ in range(repeat)), key=lambda pair: pair[0])
        print(f"mechsim simulate {case_file} ({run.simulated_time_s:g} s simulated, {run.steps} steps):")
        print(f"  whole command       wall {best[0]:6.3f} s  cpu {best[1]:6.3f} s")
        print(f"  in process          wall {wall_i:6.3f} s  cpu {cpu_i:6.3f} s  (of it integrating {run.integration_time_s:.3f} s, "
              f"naming signals {run.postprocessing_time_s:.3f} s); real-time factor {run.simulated_time_s / wall_i:.1f}")
        print(f"  the command's overhead over the in-process run: {best[0] - wall_i:.2f} s wall "
              f"(interpreter, imports, case loading, assembly, compiled-code loading)")
    best = min((command("kinematics", "cases/stewart_dietmaier.yaml", "--all", "--json") for _ in range(repeat)),
               key=lambda pair: pair[0])
    print(f"mechsim kinematics cases/stewart_dietmaier.yaml --all: wall {best[0]:.2f} s cpu {best[1]:.2f} s (target <= 30 s)")


if __name__ == "__main__":
    main()
