"""Whole commands against the numerics inside them, side by side (issue 19).

    python benchmarks/cli.py [--repeat 3] [--cases sicomat_5m4s_axis emps ...] [--skip-run] [--skip-chains] [--skip-startup]

1. ``mechsim run CASE --no-pdf`` of every bundled case (a fresh process each time, as a user runs
   it) against its analyses' own wall time (``summary.json`` -> ``wall_time_s``, measured inside
   the same process); then ``mechsim run CASE`` with the PDF. Target: the command without PDF
   takes at most 2x its analyses + 1 s, and the PDF adds at most 3 s.
2. ``mechsim validate`` of generated 2,000- and 20,000-body chains. Target: <= 2 s for 20,000
   bodies; the ratio 20,000/2,000 shows whether the work is linear (about 10) or worse.
3. ``mechsim modal`` of the 2,000-body chain against a bare script that builds the same M and K
   with NumPy and calls ``scipy.linalg.eigh(K, M)`` (every mode, dense), both as whole processes.
   Target: the command takes at most 1.2x the bare script.
4. Start-up: ``mechsim simulate CASE --json`` of short simulations split into what is inside it:
   a bare process importing the libraries the command needs (numpy, SciPy's linalg and io,
   numba, click, PyYAML), the compiled loop loaded from numba's cache (``jit_time_s``), the
   simulation itself (``wall_time_s``), and the rest (mechsim's modules, reading and checking
   the case, building the plant, the JSON). ``--skip-run --skip-chains`` runs this section alone.

Each figure is the best of ``--repeat`` runs (the machine is shared: the best run is the one
least disturbed). The ratios are printed next to their targets; nothing here asserts.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CASES = ROOT / "cases"

BARE_EIGH = textwrap.dedent("""\
    # the obvious alternative to `mechsim modal`: the chain's M and K by hand, every mode by dense eigh
    import sys
    import numpy as np
    import scipy.linalg
    n, seed = int(sys.argv[1]), int(sys.argv[2])
    rng = np.random.default_rng(seed)
    m = rng.uniform(0.5, 2.0, n)
    k = rng.uniform(1e5, 5e5, n)
    K = np.diag(k + np.append(k[1:], 0.0)) - np.diag(k[1:], 1) - np.diag(k[1:], -1)
    w2 = scipy.linalg.eigh(K, np.diag(m), eigvals_only=True)
    print(" ".join(f"{f:.6g}" for f in np.sqrt(w2[:5]) / (2 * np.pi)), "Hz")
""")


def chain_yaml(n: int, seed: int = 1) -> str:
    """A grounded chain ground-k0-m0-k1-m1-...-m(n-1) with random masses and stiffnesses (the
    same numbers as BARE_EIGH draws), one force input and one position output."""
    import numpy as np

    rng = np.random.default_rng(seed)
    m = rng.uniform(0.5, 2.0, n).tolist()
    k = rng.uniform(1e5, 5e5, n).tolist()
    lines = [f"name: chain{n}", "model:", "  type: lumped", "  bodies:"]
    lines += [f"    - {{name: m{i}, mass: {m[i]!r}}}" for i in range(n)]
    lines.append("  couplings:")
    lines.append(f"    - {{between: [ground, m0], stiffness: {k[0]!r}, damping: {1e-4 * k[0]!r}}}")
    lines += [f"    - {{between: [m{i - 1}, m{i}], stiffness: {k[i]!r}, damping: {1e-4 * k[i]!r}}}" for i in range(1, n)]
    lines += ["  inputs:", f"    - {{name: F, force_on: m{n - 1}}}", "  outputs:", f"    - {{name: x, position_of: m{n - 1}}}",
              "analyses:", "  modal: {}", ""]
    return "\n".join(lines)


CPU: dict[tuple, float] = {}  # command -> best CPU seconds (user + system) of its process


def timed(command: list[str], cwd: Path = ROOT, ok=(0, 1)) -> float:
    """Wall seconds of one run of ``command``; its CPU seconds are kept in CPU (best of runs)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(command, cwd=cwd, capture_output=True, text=True)
    elapsed = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode not in ok:
        raise SystemExit(f"{' '.join(map(str, command))} failed ({done.returncode}):\n{done.stderr[-3000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    key = tuple(map(str, command))
    CPU[key] = min(CPU.get(key, float("inf")), cpu)
    return elapsed


def cpu(command: list[str]) -> float:
    return CPU[tuple(map(str, command))]


def mechsim(*args) -> list[str]:
    return [sys.executable, "-m", "mechsim", "-q", *map(str, args)]


def run_cases(stems: list[str], repeat: int, work: Path, pdf: bool) -> None:
    print(f"mechsim run, best of {repeat}: whole command (fresh process) against its analyses (same process);")
    print("wall seconds, and in brackets the command's CPU seconds (user + system), which a loaded machine inflates less")
    print(f"{'case':<22} {'analyses':>9} {'--no-pdf':>17} {'ratio':>6} {'budget':>7}  {'with PDF':>17} {'PDF adds':>9}  verdict")
    for stem in stems:
        out = work / stem
        best, analyses = float("inf"), float("inf")
        command = mechsim("run", CASES / f"{stem}.yaml", "-o", out, "--no-pdf")
        for _ in range(repeat):
            best = min(best, timed(command))
            summary = json.loads((out / "summary.json").read_text())
            analyses = min(analyses, sum(summary["wall_time_s"].values()))
        budget = 2 * analyses + 1.0
        verdict = "ok" if best <= budget else "OVER"
        with_pdf, pdf_cpu = float("nan"), float("nan")
        if pdf:
            command_pdf = mechsim("run", CASES / f"{stem}.yaml", "-o", out)
            with_pdf = min(timed(command_pdf) for _ in range(repeat))
            pdf_cpu = cpu(command_pdf)
            verdict += ", PDF ok" if with_pdf - best <= 3.0 else ", PDF OVER"
        print(f"{stem:<22} {analyses:8.2f}s {best:7.2f}s ({cpu(command):5.2f}s) {best / analyses if analyses else float('inf'):6.2f} "
              f"{budget:6.2f}s  {with_pdf:7.2f}s ({pdf_cpu:5.2f}s) {with_pdf - best:8.2f}s  {verdict}")
    print("  target: --no-pdf <= 2 x analyses + 1 s (budget column); the PDF adds <= 3 s")


def chains(repeat: int, work: Path) -> None:
    files = {}
    for n in (2000, 20000):
        files[n] = work / f"chain{n}.yaml"
        files[n].write_text(chain_yaml(n), encoding="utf-8")
    validate = {n: min(timed(mechsim("validate", path), ok=(0,)) for _ in range(repeat)) for n, path in files.items()}
    noop = min(timed(mechsim("--version"), ok=(0,)) for _ in range(repeat))
    print(f"\nmechsim validate of a generated chain, best of {repeat} (mechsim --version alone: {noop:.2f} s)")
    for n, seconds in validate.items():
        print(f"  {n:>6} bodies: {seconds:6.2f} s wall ({cpu(mechsim('validate', files[n])):5.2f} s CPU)"
              + ("   (target <= 2 s)" if n == 20000 else ""))
    print(f"  ratio 20,000 / 2,000 bodies: {validate[20000] / validate[2000]:.1f} "
          f"(above --version: {(validate[20000] - noop) / max(validate[2000] - noop, 1e-9):.1f}; linear work gives about 10)")

    script = work / "bare_eigh.py"
    script.write_text(BARE_EIGH, encoding="utf-8")
    bare = min(timed([sys.executable, str(script), "2000", "1"], ok=(0,)) for _ in range(repeat))
    modal = min(timed(mechsim("modal", files[2000]), ok=(0,)) for _ in range(repeat))
    print(f"\nmechsim modal of the 2,000-body chain against a bare dense eigh script, best of {repeat}")
    print(f"  bare script (numpy + scipy.linalg.eigh(K, M), every mode): {bare:6.2f} s wall "
          f"({cpu([sys.executable, str(script), '2000', '1']):5.2f} s CPU)")
    print(f"  mechsim modal chain2000.yaml:                              {modal:6.2f} s wall ({cpu(mechsim('modal', files[2000])):5.2f} s CPU)")
    print(f"  ratio mechsim / bare script: {modal / bare:.2f}   (target <= 1.2)")


LIBRARIES = "import numpy, scipy.linalg, scipy.io, numba, click, yaml"  # what mechsim simulate imports of others
STARTUP_CASES = ("emps", "sicomat_5m4s_axis")


def startup(repeat: int) -> None:
    bare = [sys.executable, "-c", LIBRARIES]
    floor = min(timed(bare, ok=(0,)) for _ in range(repeat))
    version = min(timed(mechsim("--version"), ok=(0,)) for _ in range(repeat))
    print(f"\nstart-up of mechsim simulate --json, best of {repeat}; wall seconds (CPU in brackets)")
    print(f"  python -c '{LIBRARIES}': {floor:5.2f} s ({cpu(bare):4.2f} s)   mechsim --version: {version:5.2f} s")
    print(f"  {'case':<20} {'command':>15} {'libraries':>10} {'jit load':>9} {'simulation':>11} {'rest':>6}")
    for stem in STARTUP_CASES:
        command = mechsim("simulate", CASES / f"{stem}.yaml", "--json")
        best, jit, wall = float("inf"), float("inf"), float("inf")
        for _ in range(repeat):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            start = time.perf_counter()
            done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
            elapsed = time.perf_counter() - start
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            if done.returncode != 0:
                raise SystemExit(f"{' '.join(map(str, command))} failed:\n{done.stderr[-3000:]}")
            runs = json.loads(done.stdout)["runs"]
            if elapsed < best:
                best, used = elapsed, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
                jit = sum(r.get("jit_time_s") or 0.0 for r in runs)
                wall = sum(r["wall_time_s"] for r in runs)
        rest = best - floor - jit - wall
        print(f"  {stem:<20} {best:6.2f} s ({used:4.2f}) {floor:8.2f} s {jit:7.2f} s {wall:9.3f} s {rest:5.2f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--cases", nargs="*", default=None, help="case stems (default: every bundled case)")
    parser.add_argument("--skip-run", action="store_true", help="leave out the mechsim run timings")
    parser.add_argument("--skip-pdf", action="store_true", help="time mechsim run without the PDF only")
    parser.add_argument("--skip-chains", action="store_true", help="leave out validate and modal of the chains")
    parser.add_argument("--skip-startup", action="store_true", help="leave out the start-up split of mechsim simulate")
    args = parser.parse_args()
    stems = args.cases or sorted(p.stem for p in CASES.glob("*.yaml"))
    print(f"python {sys.version.split()[0]}, {os.cpu_count()} CPUs, load average {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    with tempfile.TemporaryDirectory(prefix="mechsim-bench-") as folder:
        work = Path(folder)
        # one run first, outside the timings: numba's cache is filled once per machine, not per command
        subprocess.run(mechsim("run", CASES / "sicomat_5m4s_axis.yaml", "-o", work / "warm", "--no-pdf"), cwd=ROOT, capture_output=True)
        if not args.skip_run:
            run_cases(stems, args.repeat, work, pdf=not args.skip_pdf)
        if not args.skip_chains:
            chains(args.repeat, work)
        if not args.skip_startup:
            startup(args.repeat)
    print(f"load average after: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    main()
