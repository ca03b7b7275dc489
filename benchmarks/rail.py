"""Rail vehicle speed (issue 14): the Manchester benchmark vehicle 1 on a curve, and the linear
critical-speed analysis, side by side with the obvious alternatives in one process.

    python benchmarks/rail.py [--repeat 3] [--duration 60]

1. The full vehicle (car body, two bogies, four wheelsets; 46 states) for ``--duration`` s (60)
   at 30 m/s onto R = 1200 m with 40/1435 cant through a 50 m transition, contact from the
   S1002/UIC60 1:40 table, Shen-Hedrick-Elkins creep, mu = 0.2: the compiled fixed-step RK4 at
   h = 0.5 ms. The step is the accuracy's: the largest wheelset lateral difference against
   h = 0.25 ms over the first 10 s is printed (it must stay far below the 0.1 mm scale of the
   results). Best wall time of ``--repeat`` runs, real-time factor (target >= 50).
2. The same right-hand side (compiled, called per evaluation from Python) integrated by SciPy's
   RK45 (rtol 1e-6, atol 1e-9) over 2 s: its real-time factor and the ratio to 1.
3. Online contact search in the vehicle loop (target >= 5x real time) is NOT available: the
   vehicle reads its contact from tables only (printed as not measured).
4. The linear critical-speed analysis over 100 speeds (10 to 150 m/s): wall time (target <= 5 s).

The machine is shared (2 cores, other engineers' jobs): wall times vary; best of the repeats.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from mechsim.rail.conicity import equivalent_conicity  # noqa: E402
from mechsim.rail.manchester import manchester_vehicle1  # noqa: E402
from mechsim.rail.stability import linear_stability  # noqa: E402
from mechsim.rail.tables import read_contact_table, table_columns  # noqa: E402
from mechsim.rail.vehicle import TableContact, curve_track  # noqa: E402


def vehicle():
    table = read_contact_table(ROOT / "cases" / "data" / "rail" / "s1002_uic60_140_table.csv",
                               {c: c for c in table_columns()}, length_unit="m", reference_load=54546.0525)
    contact = TableContact(table)
    track = curve_track(radius=1200.0, cant=40 / 1435, transition=50.0, straight=30.0, length=1e6)
    return manchester_vehicle1(contact, friction=0.2).at_speed(30.0, track=track), contact


def best(function, repeat):
    """Best wall time of ``repeat`` runs, the process CPU time of that run, the result."""
    times = []
    result = None
    for _ in range(repeat):
        start, cpu = time.perf_counter(), time.process_time()
        result = function()
        times.append((time.perf_counter() - start, time.process_time() - cpu))
    wall, cpu = min(times)
    return wall, cpu, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--duration", type=float, default=60.0)
    args = parser.parse_args()
    v, contact = vehicle()
    x0 = v.rest_state()
    v.simulate(x0, 0.01, 5e-4)  # load the compiled kernels
    print(f"vehicle: {len(v.states)} states, {v.n_dof} degrees of freedom, {len(v.wheelset_names)} wheelsets")

    # 1. compiled RK4 with tables
    wall, cpu, (t, x, _) = best(lambda: v.simulate(x0, args.duration, 5e-4, 20), args.repeat)
    print(f"1. compiled RK4, h = 0.5 ms, {args.duration:g} s on the curve: best {wall:.3f} s wall "
          f"-> {args.duration / wall:.1f}x real time (target >= 50x); that run's CPU time {cpu:.3f} s "
          f"-> {args.duration / cpu:.1f}x on an unloaded core")
    cols = [v.coordinate(w, "y") for w in v.wheelset_names]
    _, xa, _ = v.simulate(x0, 10.0, 5e-4, 20)
    _, xb, _ = v.simulate(x0, 10.0, 2.5e-4, 40)
    print(f"   step check: largest wheelset lateral difference h = 0.5 ms vs 0.25 ms over 10 s: "
          f"{np.abs(xa[:, cols] - xb[:, cols]).max() * 1e6:.3g} um (lateral displacements up to "
          f"{np.abs(xb[:, cols]).max() * 1e3:.3g} mm)")
    compiled_rate = args.duration / wall

    # 2. SciPy RK45 on the same right-hand side
    from scipy.integrate import solve_ivp

    span = 2.0
    start, cpu0 = time.perf_counter(), time.process_time()
    sol = solve_ivp(lambda tt, xx: v.rhs(tt, xx), (0.0, span), x0, method="RK45", rtol=1e-6, atol=1e-9)
    scipy_wall, scipy_cpu = time.perf_counter() - start, time.process_time() - cpu0
    print(f"2. SciPy RK45 (rtol 1e-6) on the same right-hand side, {span:g} s: {scipy_wall:.3f} s wall "
          f"({scipy_cpu:.3f} s CPU), {sol.nfev} evaluations -> {span / scipy_wall:.2f}x real time; "
          f"compiled RK4 / SciPy speed ratio {compiled_rate / (span / scipy_wall):.1f} (CPU: "
          f"{(args.duration / cpu) / (span / scipy_cpu):.1f})")
    print("3. online contact search in the vehicle loop: NOT AVAILABLE (the vehicle reads tables only); not measured")

    # 4. linear critical speed, 100 speeds
    table = contact.table
    lam = equivalent_conicity(table.grid, table.column("delta_r"), [3e-3]).tan_gamma_e[0]
    straight = v.at_speed(30.0, track=None)
    wall_cs, cpu_cs, result = best(lambda: linear_stability(straight, np.linspace(10.0, 150.0, 100), contact.linear(3e-3, lam)),
                           args.repeat)
    print(f"4. linear critical speed, 100 speeds: best {wall_cs:.3f} s wall, {cpu_cs:.3f} s CPU (target <= 5 s); "
          f"critical speed {result.critical_speed:.2f} m/s, hunting {result.hunting_frequency:.3f} Hz")


if __name__ == "__main__":
    main()
