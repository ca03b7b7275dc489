"""Simulation speed: mechsim against python-control and a naive sample-by-sample solve_ivp,
side by side in one process, on the SICOMAT 5M4S closed loop (8 kHz, 1 s) and on EMPS (1 kHz,
25 s), plus the whole `mechsim simulate cases/emps.yaml` command against the naive script.

    python benchmarks/simulate.py [--repeat 20] [--skip-commands]

For each loop: wall time, real-time factor (simulated s per wall s), ratio to mechsim, and the
largest difference of the position from mechsim's. The alternatives get the same plant matrices
and the same discrete controller (P position, PI/P speed, delay, saturation); python-control
runs it as one discrete-time nonlinear system through input_output_response, with the
Coulomb friction held over each sample at its sign from the sample start (it has no events).
Targets (issue 6): real-time factor >= 1000 (5M4S) and >= 2000 (EMPS); the whole command in at
most 1/4 of the naive script's time.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # same BLAS setting as the mechsim CLI, for everyone

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from mechsim import load_case  # noqa: E402
from mechsim.analysis import _kernel  # noqa: E402
from mechsim.analysis.simulate import simulate  # noqa: E402
from mechsim.pipeline import build, simulation_setup  # noqa: E402


class Loop:
    """The discrete controller of a case, written out plainly for the alternatives."""

    def __init__(self, case_path: Path):
        case = load_case(case_path)
        system = build(case)
        run = case.analyses.simulate
        run = run[0] if isinstance(run, tuple) else run
        self.plant, self.controller, self.reference, self.disturbances, self.x0 = simulation_setup(case, system, run)
        self.duration = run.duration or 24.84
        c = self.controller
        self.h = c.base_period
        self.n = int(round(self.duration / self.h))
        t = np.arange(self.n + 1) * self.h
        self.r, self.rd, _ = self.reference.sample(t)
        self.dist = np.zeros((self.n + 1, len(self.plant.disturbance_names)))
        self.offset = np.zeros(self.n + 1)
        for target, signal in self.disturbances:
            values = signal.sample(t)[0]
            if target == "command":
                self.offset += values
            else:
                self.dist[:, self.plant.disturbance_names.index(target)] += values
        self.coulomb = [e for e in self.plant.elements if e.kind == 0]
        limit = self.plant.actuator.max_command
        self.limit = limit if limit is not None else np.inf

    def control(self, k: int, x: np.ndarray, memory: dict) -> float:
        """One controller sample (P position, PI/IP/P speed, clamping anti-windup, saturation)."""
        c = self.controller
        p, v = c.position, c.speed
        y = float(p.row @ x)
        if p.resolution:
            y = np.floor(y / p.resolution + 0.5) * p.resolution
        vset = p.gain * (self.r[k] - y) + p.velocity_feedforward * self.rd[k]
        if v.from_position == "fir2":
            vm = (y - memory["y2"]) / (2 * self.h)
            memory["y2"], memory["y1"] = memory["y1"], y
        else:
            vm = float(v.row @ x)
        e = vset - vm
        u = v.kp * e + memory["i"] + self.offset[k]
        command = min(max(u, -self.limit), self.limit)
        if v.ti and not ((u > self.limit and e > 0) or (u < -self.limit and e < 0)):
            memory["i"] += v.kp * self.h / v.ti * e
        return command

    def start_memory(self) -> dict:
        y0 = float(self.controller.position.row @ self.x0)
        v0 = float(self.plant.position_to_velocity(self.controller.position.row) @ self.x0)
        return {"i": 0.0, "y1": y0 - v0 * self.h, "y2": y0 - 2 * v0 * self.h, "queue": [0.0] * self.controller.delay}

    def friction_force(self, x: np.ndarray) -> np.ndarray:
        return sum(-e.params[0] * np.sign(e.vel @ x) * e.inj for e in self.coulomb) if self.coulomb else np.zeros_like(x)


def time_mechsim(loop: Loop, repeat: int):
    """Best of ``repeat`` simulations in this process (each builds its own hold tables), and the
    median wall time: the first runs of a process are slower (cold caches), later ones scatter."""
    _kernel.ensure_loaded()
    best, result, walls = None, None, []
    for _ in range(repeat):
        run = simulate(loop.plant, loop.controller, duration=loop.duration, reference=loop.reference,
                       disturbances=loop.disturbances, x0=loop.x0)
        walls.append(run.wall_time_s)
        if best is None or run.wall_time_s < best.wall_time_s:
            best = run
        result = run
    position = result[loop.controller.position.output]
    return best.wall_time_s, position, best, float(np.median(walls))


def time_naive_solve_ivp(loop: Loop):
    """solve_ivp over every sample, friction evaluated inside the right-hand side (sign of v)."""
    a, b = loop.plant.a, loop.plant.b
    x = loop.x0.copy()
    memory = loop.start_memory()
    positions = np.empty(loop.n + 1)
    start = time.perf_counter()
    for k in range(loop.n + 1):
        positions[k] = loop.controller.position.row @ x
        command = loop.control(k, x, memory)
        memory["queue"].append(command)
        applied = memory["queue"].pop(0)
        if k == loop.n:
            break
        w = np.concatenate(([applied], loop.dist[k]))
        bw = b @ w
        sol = solve_ivp(lambda _t, z: a @ z + bw + loop.friction_force(z), (0.0, loop.h), x)
        x = sol.y[:, -1]
    return time.perf_counter() - start, positions


def time_python_control(loop: Loop):
    """The same loop as one discrete-time nonlinear system in python-control."""
    import control

    n = loop.plant.order
    n_w = loop.plant.b.shape[1]
    aug = np.zeros((n + n_w, n + n_w))
    aug[:n, :n] = loop.plant.a
    aug[:n, n:] = loop.plant.b
    big = scipy.linalg.expm(aug * loop.h)
    phi, gam = big[:n, :n], big[:n, n:]
    inj = np.stack([e.inj for e in loop.coulomb], axis=1) if loop.coulomb else np.zeros((n, 0))
    # ZOH of a constant force through inj, for friction held over the sample
    aug2 = np.zeros((n + inj.shape[1], n + inj.shape[1]))
    aug2[:n, :n] = loop.plant.a
    aug2[:n, n:] = inj
    gam_f = scipy.linalg.expm(aug2 * loop.h)[:n, n:]
    delay = loop.controller.delay
    position_row = loop.controller.position.row

    # state: plant x, integrator, y1, y2, delayed commands
    def update(t, z, u, params):
        x = z[:n]
        memory = {"i": z[n], "y1": z[n + 1], "y2": z[n + 2], "queue": list(z[n + 3:])}
        k = int(round(t / loop.h))
        command = loop.control(k, x, memory)
        memory["queue"].append(command)
        applied = memory["queue"].pop(0)
        w = np.concatenate(([applied], u[1:]))
        signs = np.array([np.sign(e.vel @ x) for e in loop.coulomb])
        forces = np.array([-e.params[0] for e in loop.coulomb]) * signs if loop.coulomb else np.zeros(0)
        x_next = phi @ x + gam @ w + gam_f @ forces
        return np.concatenate((x_next, [memory["i"], memory["y1"], memory["y2"]], memory["queue"]))

    def output(t, z, u, params):
        return np.array([position_row @ z[:n]])

    memory = loop.start_memory()
    z0 = np.concatenate((loop.x0, [memory["i"], memory["y1"], memory["y2"]], np.zeros(delay)))
    sys_ = control.nlsys(update, output, states=len(z0), inputs=1 + loop.dist.shape[1], outputs=1, dt=loop.h)
    times = np.arange(loop.n + 1) * loop.h
    inputs = np.vstack([loop.r, loop.dist.T])
    start = time.perf_counter()
    response = control.input_output_response(sys_, times, inputs, z0)
    return time.perf_counter() - start, np.asarray(response.outputs).ravel()


def compare(name: str, case: Path, repeat: int, target: float) -> None:
    loop = Loop(case)
    print(f"\n{name}: {loop.duration:g} s at {1 / loop.h:g} Hz ({loop.n} samples), {loop.plant.order} states, "
          f"{len(loop.plant.elements)} non-linear element(s)")
    t_ms, pos_ms, result, median = time_mechsim(loop, repeat)
    scale = np.max(np.abs(pos_ms))
    rows = [("mechsim (exact ZOH, compiled loop)", t_ms, pos_ms)]
    t_ivp, pos_ivp = time_naive_solve_ivp(loop)
    rows.append(("solve_ivp sample by sample (naive)", t_ivp, pos_ivp))
    t_pc, pos_pc = time_python_control(loop)
    rows.append(("python-control input_output_response", t_pc, pos_pc))
    print(f"  {'method':<40} {'wall [s]':>10} {'real-time factor':>17} {'x mechsim':>10} {'max |dx| / max |x|':>20}")
    for label, wall, position in rows:
        diff = np.max(np.abs(position - pos_ms)) / scale
        print(f"  {label:<40} {wall:10.4f} {loop.duration / wall:17.1f} {wall / t_ms:10.1f} {diff:20.2e}")
    print(f"  mechsim: {result.method}; {result.events} events; post-processing (named signals) "
          f"{result.postprocessing_time_s:.4f} s, not in wall time")
    loop_s = result.integration_time_s
    print(f"  mechsim wall time = setup {t_ms - loop_s:.4f} s (reference on the grid, hold tables, guard rows) "
          f"+ compiled loop {loop_s:.4f} s ({loop_s / loop.n * 1e9:.0f} ns a sample; the loop alone runs at "
          f"{loop.duration / loop_s:.0f} x real time)")
    verdict = "met" if loop.duration / t_ms >= target else "NOT met"
    print(f"  target: real-time factor >= {target:g} (whole wall time, best of {repeat} in this process): "
          f"{loop.duration / t_ms:.0f}, {verdict}; median of the {repeat}: {loop.duration / median:.0f}")
    first, first_loop = first_run_in_new_process(case)
    # the kernel's records: [x, w], the controller internals and the element modes of every sample
    per_sample = loop.plant.order + loop.plant.b.shape[1] + _kernel.N_INTERNAL + len(loop.plant.elements)
    records = (loop.n + 1) * per_sample * 8
    print(f"  the one simulation of a new `mechsim simulate {case.relative_to(ROOT)} --json` process (caches cold), "
          f"median of 3: wall time {first:.4f} s (compiled loop {first_loop:.4f} s), real-time factor "
          f"{loop.duration / first:.0f}; writing its {records / 1e6:.1f} MB of records into memory the process "
          f"has not touched yet costs {first_touch_seconds(records) * 1e3:.2f} ms here (page faults), into warm "
          f"memory {warm_write_seconds(records) * 1e3:.2f} ms")


def first_run_in_new_process(case: Path) -> tuple[float, float]:
    """(wall_time_s, integration_time_s) as a user sees them: the only simulation of a fresh command."""
    import json

    runs = []
    for _ in range(3):
        out = subprocess.run([sys.executable, "-m", "mechsim", "-q", "simulate", str(case), "--json"], cwd=ROOT,
                             check=True, capture_output=True, text=True).stdout
        data = json.loads(out)
        runs.append((data["wall_time_s"], sum(run["integration_time_s"] for run in data["runs"])))
    runs.sort()
    return runs[1]


def first_touch_seconds(nbytes: int) -> float:
    """Writing nbytes into freshly mapped memory (every page faults in on first touch), median of 5."""
    import mmap

    times = []
    for _ in range(5):
        region = mmap.mmap(-1, nbytes)
        values = np.frombuffer(region, dtype=np.float64)
        start = time.perf_counter()
        values[:] = 1.0
        times.append(time.perf_counter() - start)
        del values
        region.close()
    return float(np.median(times))


def warm_write_seconds(nbytes: int) -> float:
    values = np.zeros(nbytes // 8)
    times = []
    for _ in range(5):
        start = time.perf_counter()
        values[:] = 1.0
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def time_command(args: list[str], repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run(args, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=20, help="simulations timed per loop (best and median shown)")
    parser.add_argument("--skip-commands", action="store_true", help="skip the whole-command comparison")
    args = parser.parse_args()
    compare("SICOMAT 5M4S axis", ROOT / "cases" / "sicomat_5m4s_axis.yaml", args.repeat, 1000)
    compare("EMPS", ROOT / "cases" / "emps.yaml", args.repeat, 2000)
    if not args.skip_commands:
        mechsim = [sys.executable, "-m", "mechsim", "-q", "simulate", "cases/emps.yaml"]
        naive = [sys.executable, "benchmarks/emps_naive_solve_ivp.py"]
        t_cmd = time_command(mechsim, 3)
        t_naive = time_command(naive, 1)
        print(f"\nwhole command, start-up included: `mechsim simulate cases/emps.yaml` {t_cmd:.2f} s, "
              f"naive solve_ivp script {t_naive:.2f} s, ratio {t_cmd / t_naive:.3f} (target <= 0.25)")


if __name__ == "__main__":
    main()
