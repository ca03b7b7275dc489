"""Identification on the EMPS record: mechsim's IDIM-LS against a plain SciPy script doing the same
least squares, and mechsim's output error (DIDIM), side by side in one process.

    python benchmarks/identify.py [--repeat 5] [--skip-output-error]

The plain script is the EMPS paper's Script_IDIM_LS.m in SciPy: the .mat file read, qm filtered
(4th-order Butterworth at 100 Hz, forward and backward, MATLAB's filtfilt edges), central
differences at the mean step, 49 samples dropped, the columns [qdd, qd, sign(qd), 1] and the
force decimated by 10 (MATLAB's decimate: Chebyshev I through filtfilt, the samples ending on the
last), lstsq, the standard deviations and cond(W). mechsim builds the same equations from the case
(cases/emps_identify.yaml): every column from the drive train's inverse model, evaluated through
the case paths and proved linear, plus the validation record.

Printed: the best wall time of each, their ratio, and the largest relative difference of the
estimates. "Analysis time" is mechsim's IDIM-LS with both records already read (the files read
once, as the plain script's loadmat is timed separately); the whole `mechsim.identify` call is
shown too. Targets (issue 15): IDIM-LS analysis <= 0.5 s, output error <= 20 s.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the mechsim CLI runs

import numpy as np  # noqa: E402
import scipy.io  # noqa: E402
from scipy import signal  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import mechsim  # noqa: E402
from mechsim.case.checks import headers_read_once  # noqa: E402
from mechsim.identification import idim_ls, records  # noqa: E402
from _timing import best_of  # noqa: E402

CASE = ROOT / "cases" / "emps_identify.yaml"
DATA = ROOT / "cases" / "data" / "DATA_EMPS.mat"


def read_record():
    record = scipy.io.loadmat(str(DATA))
    return {key: np.asarray(record[key], dtype=float).ravel() for key in ("t", "qm", "vir", "gtau")}


def plain_idim_ls(record) -> np.ndarray:
    """The paper's script in SciPy, with MATLAB's filtfilt edges (3 (n - 1) samples) and
    decimate's kept samples (ending on the last), as the case asks: (estimates, std, cond)."""
    b, a = signal.butter(4, 100.0 / 500.0)
    q = signal.filtfilt(b, a, record["qm"], padlen=12)
    step = (record["t"][-1] - record["t"][0]) / (record["t"].size - 1)
    dq = np.gradient(q, step)
    ddq = np.gradient(dq, step)
    w = np.column_stack([ddq, dq, np.sign(dq), np.ones_like(q)])[49:]
    y = record["gtau"][0] * record["vir"][49:]
    bd, ad = signal.cheby1(8, 0.05, 0.08)
    first = 10 - (10 * -(-y.size // 10) - y.size) - 1
    wd = signal.filtfilt(bd, ad, w, axis=0, padlen=24)[first::10]
    yd = signal.filtfilt(bd, ad, y, padlen=24)[first::10]
    theta, *_ = np.linalg.lstsq(wd, yd, rcond=None)
    e = yd - wd @ theta
    std = np.sqrt(e @ e / (yd.size - 4) * np.diag(np.linalg.inv(wd.T @ wd)))
    return np.array([theta, std]), np.linalg.cond(wd)



def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--skip-output-error", action="store_true", help="skip the output-error run (~10 s)")
    args = parser.parse_args()
    case = mechsim.load_case(CASE)
    spec = case.analyses.identify
    mechsim.identify(case)  # warm up: imports, first use of SciPy's filters
    print(f"EMPS estimation record, 24841 samples; best of {args.repeat}")

    t_read_plain, record = best_of(args.repeat, read_record)
    t_plain, (plain, plain_cond) = best_of(args.repeat, lambda: plain_idim_ls(record))
    t_read, (estimation, validation) = best_of(args.repeat, lambda: records(case, spec))
    t_reread, _ = best_of(args.repeat, lambda: idim_ls(case, spec, estimation=estimation, validation=None))
    with headers_read_once():  # as mechsim.identify runs it
        t_analysis, result = best_of(args.repeat, lambda: idim_ls(case, spec, estimation=estimation, validation=None))
    with headers_read_once():
        t_both, both = best_of(args.repeat, lambda: idim_ls(case, spec, estimation=estimation, validation=validation))
    t_call, _ = best_of(args.repeat, lambda: mechsim.identify(case))
    ours = np.array([[p.value for p in result.parameters], [p.std for p in result.parameters]])
    ours[0, 3] = -ours[0, 3]  # mechsim's offset acts on the load: the paper's with the opposite sign
    difference = np.max(np.abs(ours - plain) / np.abs(plain), axis=1)
    print(f"plain SciPy script: read {t_read_plain:7.3f} s   IDIM-LS {t_plain:7.3f} s")
    print(f"mechsim:            read {t_read:7.3f} s   IDIM-LS {t_analysis:7.3f} s (analysis time, target <= 0.5 s: "
          f"{'met' if t_analysis <= 0.5 else 'NOT MET'})   ratio mechsim/plain {t_analysis / t_plain:5.1f}")
    print(f"  the same, each substituted case's check reading the .mat headers again (no headers_read_once) {t_reread:7.3f} s: "
          f"the cache saves {100 * (1 - t_analysis / t_reread):.0f} % of the analysis")
    print(f"  with the validation record {t_both:7.3f} s;  the whole mechsim.identify call (files read, case checked) {t_call:7.3f} s")
    print(f"  largest relative difference: estimates {difference[0]:.1e}, standard deviations {difference[1]:.1e}, "
          f"cond(W) {abs(result.condition_number / plain_cond - 1):.1e}")
    print(f"  M = {result.parameters[0].value:.4f} kg, Fv = {result.parameters[1].value:.4f} N*s/m, "
          f"Fc = {result.parameters[2].value:.4f} N, offset = {-result.parameters[3].value:.4f} N (paper's sign), "
          f"relative error {100 * result.relative_error:.4f} %, validation {100 * both.validation.relative_error:.4f} %")
    if not args.skip_output_error:
        start = time.perf_counter()
        oe = mechsim.identify(case, method="output-error")
        t_oe = time.perf_counter() - start
        print(f"output error (DIDIM from IDIM-LS): {t_oe:7.2f} s, {oe.evaluations} simulations "
              f"({t_oe / oe.evaluations:.3f} s each; target <= 20 s: {'met' if t_oe <= 20 else 'NOT MET'})")
        print(f"  simulated force relative error {100 * oe.estimation.initial_relative_error:.4f} % with the IDIM-LS "
              f"estimates, {100 * oe.relative_error:.4f} % after; validation {100 * oe.validation.initial_relative_error:.4f} % "
              f"-> {100 * oe.validation.relative_error:.4f} %")


if __name__ == "__main__":
    main()
