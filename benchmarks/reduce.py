"""Balanced truncation speed: mechsim against python-control's balred (slycot) and pyMOR's
BTReductor (where installed), side by side in one process, on a damped chain of 500 masses
(1000 states) reduced to order 20.

    python benchmarks/reduce.py [--n 500] [--order 20]

Every reduced model's H-infinity error is measured by the same routine (mechsim's pole-aware
sweep with peak refinement), next to the a-priori bound 2*sum(tail HSV). Target (issue 3): the
same error, and at least 2x faster than python-control balred.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the mechsim CLI runs; same for every method here

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from modal import chain  # noqa: E402  (the same damped chain as benchmarks/modal.py)

from mechsim.models.linear import SecondOrderModel, StateSpaceModel  # noqa: E402
from mechsim.reduction.balanced import BalancedTruncation  # noqa: E402
from mechsim.reduction.base import error_norms  # noqa: E402
from mechsim.reduction.modal_form import modal_form  # noqa: E402


def damped_chain(n: int) -> SecondOrderModel:
    base = chain(n)
    b = np.zeros((n, 1))
    b[-1, 0] = 1.0  # force on the free end
    cq = np.zeros((1, n))
    cq[0, 0] = 1.0  # position of the first mass
    z = np.zeros((1, n))
    return SecondOrderModel(base.mass, base.damping, base.stiffness, b, cq, z, z, base.dof_names, base.dof_kinds, ("F",), ("x1",))


def as_model(a, b, c, d) -> StateSpaceModel:
    a, b, c, d = (np.asarray(x, dtype=float) for x in (a, b, c, d))
    return StateSpaceModel(a, b, c, d, tuple(f"x{i}" for i in range(a.shape[0])), ("F",), ("x1",))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=500, help="masses (states = 2n)")
    parser.add_argument("--order", type=int, default=20)
    parser.add_argument("--skip-dense", action="store_true", help="skip mechsim's dense (unstructured) path")
    args = parser.parse_args()
    model = damped_chain(args.n)
    full = model.to_state_space()
    blocks, _ = modal_form(model)  # exact modal form of the full model, to measure every error the same way
    print(f"damped chain: {args.n} masses, {full.order} states, reduce to order {args.order}")
    rows = []

    start = time.perf_counter()
    reductor = BalancedTruncation(model)
    reduced = reductor.reduce(order=args.order)
    t_mechsim = time.perf_counter() - start
    bound = reductor.error_bounds()[args.order]
    rows.append(("mechsim BalancedTruncation (modal coordinates)", t_mechsim, reduced))

    if not args.skip_dense:
        start = time.perf_counter()
        dense = BalancedTruncation(full).reduce(order=args.order)
        rows.append(("mechsim BalancedTruncation (dense Lyapunov)", time.perf_counter() - start, dense))
    try:
        import control
        import slycot  # noqa: F401

        system = control.ss(full.a, full.b, full.c, full.d)
        start = time.perf_counter()
        red = control.balred(system, args.order)
        rows.append(("python-control balred (slycot)", time.perf_counter() - start, as_model(red.A, red.B, red.C, red.D)))
    except ImportError:
        print("  python-control balred: slycot not installed, skipped")
    try:
        from pymor.models.iosys import LTIModel
        from pymor.reductors.bt import BTReductor

        fom = LTIModel.from_matrices(full.a, full.b, full.c, full.d)
        start = time.perf_counter()
        rom = BTReductor(fom).reduce(args.order)
        elapsed = time.perf_counter() - start
        a, b, c, d, _ = rom.to_matrices()
        rows.append(("pyMOR BTReductor (default Lyapunov solver)", elapsed, as_model(a, b, c, d if d is not None else np.zeros((1, 1)))))
    except ImportError:
        print("  pyMOR: not installed, skipped")

    print(f"  a-priori bound 2*sum(tail HSV) = {bound:.4e}; lower bound sigma_(r+1) = {reductor.hsv[args.order]:.4e}")
    print(f"  {'method':<46} {'time [s]':>9} {'x mechsim':>10} {'H-inf error':>12}")
    for label, elapsed, red in rows:
        try:
            error = error_norms(blocks, red)["hinf_error"]
        except Exception as exc:  # an unstable reduced model has no finite error
            error = float("nan")
            label += f" ({type(exc).__name__})"
        print(f"  {label:<46} {elapsed:9.3f} {elapsed / t_mechsim:10.2f} {error:12.4e}")


if __name__ == "__main__":
    main()
