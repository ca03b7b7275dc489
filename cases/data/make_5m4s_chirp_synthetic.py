"""SYNTHETIC data of cases/sicomat_5m4s_frf_synthetic.yaml: mechsim simulates that case's two
experiments and seeded noise is added to the logged signals.

    python cases/data/make_5m4s_chirp_synthetic.py      # writes the two .npz files beside this script

The experiments are the case's runs ``estimation`` and ``validation``: the position held at 0
while a periodic linear chirp (10 Hz to 1.5 kHz in 1 s, five periods; 5 A and 8 A) is added to
the current set-point. Each record holds, at 4 kHz, ``t`` [s], the motor ``force`` [N] and the
scale head's ``velocity`` [m/s], with Gaussian noise of 0.1 % and 3 % of their RMS (seeds 15 and
16). Running it again gives the same arrays.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
CASE = HERE.parent / "sicomat_5m4s_frf_synthetic.yaml"
RECORDS = {  # file -> (run, seed)
    "sicomat_5m4s_chirp_synthetic.npz": ("estimation", 15),
    "sicomat_5m4s_chirp_synthetic_validation.npz": ("validation", 16),
}
DURATION, LOG_STEP = 5.0, 250e-6  # s
NOISE = {"force": 1e-3, "velocity": 3e-2}  # fraction of each signal's RMS


def record(case, run: str, seed: int, noise: dict[str, float] = NOISE) -> dict[str, np.ndarray]:
    """One record: ``t``, and ``force`` and ``velocity`` of ``case``'s run plus noise of ``noise``
    times each signal's RMS."""
    from mechsim import simulate

    result = simulate(case, run=run).runs[run]
    log = np.arange(int(round(DURATION / LOG_STEP)) + 1) * LOG_STEP
    signals = {"force": np.interp(log, result.time, result["motor_force"]),
               "velocity": np.interp(log, result.time, result["sensor_velocity"])}
    rng = np.random.default_rng(seed)
    noisy = {key: value + noise.get(key, 0.0) * np.sqrt(np.mean(value**2)) * rng.standard_normal(value.size)
             for key, value in signals.items()}
    return {"t": log, **noisy}


def main() -> int:
    sys.path.insert(0, str(HERE.parent.parent))
    from mechsim import load_case

    for name in RECORDS:  # the case names these files: they must exist for it to load
        if not (HERE / name).is_file():
            np.savez_compressed(HERE / name, t=np.array([0.0, 1.0]), force=np.zeros(2), velocity=np.zeros(2))
    case = load_case(CASE)
    for name, (run, seed) in RECORDS.items():
        arrays = record(case, run, seed)
        np.savez_compressed(HERE / name, **arrays)
        print(f"{name}: {arrays['t'].size} samples, force RMS {np.sqrt(np.mean(arrays['force']**2)):.4g} N, "
              f"velocity RMS {np.sqrt(np.mean(arrays['velocity']**2)):.4g} m/s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
