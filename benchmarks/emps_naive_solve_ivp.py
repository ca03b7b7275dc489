"""The obvious alternative for EMPS: the 1 kHz PD loop written by hand around scipy's solve_ivp,
integrating the plant sample by sample. Used by benchmarks/simulate.py (timed as a whole script,
start-up included, and in-process for the numbers).

    python benchmarks/emps_naive_solve_ivp.py [--json]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import scipy.io
from scipy.integrate import solve_ivp

DATA = Path(__file__).resolve().parent.parent / "cases" / "data" / "DATA_EMPS.mat"
M, FV, FC, OFFSET = 95.1089, 203.5034, 20.3935, -3.1648
GTAU, KP, KV, VMAX, DT, RES = 35.15065188248547, 160.18, 243.45, 10.0, 1e-3, 5e-8


def run(qg: np.ndarray, q0: float, v0: float) -> tuple[np.ndarray, np.ndarray]:
    q = np.empty(len(qg))
    force = np.empty(len(qg))
    state = np.array([q0, v0])
    y1, y2 = q0 - v0 * DT, q0 - 2 * v0 * DT
    for k in range(len(qg)):
        q[k] = state[0]
        yq = np.floor(state[0] / RES + 0.5) * RES
        qd = (yq - y2) / (2 * DT)
        y2, y1 = y1, yq
        v = min(max(KP * KV * (qg[k] - yq) - KV * qd, -VMAX), VMAX)
        force[k] = GTAU * v
        if k + 1 < len(qg):
            tau = force[k]
            sol = solve_ivp(lambda t, x: [x[1], (tau - FV * x[1] - FC * np.sign(x[1]) - OFFSET) / M],
                            (0.0, DT), state)  # solve_ivp defaults: RK45, rtol 1e-3, atol 1e-6
            state = sol.y[:, -1]
    return q, force


def main() -> None:
    data = scipy.io.loadmat(DATA)
    qg, qm = data["qg"].ravel(), data["qm"].ravel()
    start = time.perf_counter()
    q, force = run(qg, qm[0], (qm[1] - qm[0]) / DT)
    wall = time.perf_counter() - start
    rel = np.linalg.norm(q - qm) / np.linalg.norm(qm)
    if "--json" in sys.argv:
        import json

        print(json.dumps({"wall_time_s": wall, "position_relative_error": rel}))
    else:
        print(f"naive solve_ivp EMPS: {wall:.2f} s for {len(qg)} samples, position relative error {100 * rel:.4f} %")


if __name__ == "__main__":
    main()
