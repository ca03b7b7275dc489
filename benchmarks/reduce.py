"""Balanced truncation speed and accuracy: mechsim against python-control's balred (slycot AB09AD) and
pyMOR's BTReductor (where installed), side by side in one process.

    python benchmarks/reduce.py [--n 500] [--order 20] [--repeat 3] [--skip-benchmarks]

1. A damped chain of n masses (2n states) reduced to ``--order``: mechsim on the second-order model
   (modal-coordinate Gramians), mechsim on the *same system read from a .npz state-space file* (the
   dense path every imported model takes), balred on the same A, B, C. Target (issue 17): the dense
   path at <= 0.5x balred at equal error.
2. The LF10 and heat-cont benchmarks (tests/data) at orders 2, 5, 10: time and true error of
   mechsim and balred (AB09AD without scaling, as python-control calls it) and AB09AD with scaling.
3. A sparse 10,000-DOF second-order chain (``--sparse``) reduced to 20 modes by modal truncation.

Every reduced model's H-infinity error is measured by the same routine against the full model as
given (mechsim.reduction.base.error_norms: direct solves of M, D, K or A, B, C; a verified fast
sweep for the 1000-state chain). Times are the best of ``--repeat`` runs.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
import warnings
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the mechsim CLI runs; same for every method here

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from modal import best_of, chain  # noqa: E402  (the same damped chain as benchmarks/modal.py)

from mechsim.io.models import read_second_order, read_state_space  # noqa: E402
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
    return StateSpaceModel(a, b, c, d, tuple(f"x{i}" for i in range(a.shape[0])),
                           tuple(f"u{i}" for i in range(b.shape[1])), tuple(f"y{i}" for i in range(c.shape[0])))


def balred(model: StateSpaceModel, order: int):
    import control

    system = control.ss(model.a, model.b, model.c, model.d)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        red = control.balred(system, order)
    return as_model(red.A, red.B, red.C, red.D)


def chain_rows(args) -> None:
    model = damped_chain(args.n)
    full = model.to_state_space()
    blocks, _ = modal_form(model)  # exact modal form of the full model: the fast sweep of every error below
    print(f"damped chain: {args.n} masses, {full.order} states, reduce to order {args.order}; best of {args.repeat}")
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "chain.npz"
        np.savez(path, A=full.a, B=full.b, C=full.c, D=full.d)
        a, b, c, d, _ = read_state_space(path)
        imported = as_model(a, b, c, d)
    rows = []
    t_modal, red = best_of(args.repeat, lambda: BalancedTruncation(model).reduce(order=args.order))
    rows.append(("mechsim, second-order model (modal coordinates)", t_modal, red))
    t_dense, red = best_of(args.repeat, lambda: BalancedTruncation(imported).reduce(order=args.order))
    rows.append(("mechsim, the same system from a .npz file (dense)", t_dense, red))
    t_balred = None
    try:
        import slycot  # noqa: F401

        t_balred, red = best_of(args.repeat, lambda: balred(imported, args.order))
        rows.append(("python-control balred (slycot AB09AD)", t_balred, red))
    except ImportError:
        print("  python-control balred: slycot not installed, skipped")
    try:
        from pymor.models.iosys import LTIModel
        from pymor.reductors.bt import BTReductor

        fom = LTIModel.from_matrices(full.a, full.b, full.c, full.d)
        elapsed, rom = best_of(1, lambda: BTReductor(fom).reduce(args.order))
        a, b, c, d, _ = rom.to_matrices()
        rows.append(("pyMOR BTReductor (default Lyapunov solver)", elapsed, as_model(a, b, c, d if d is not None else np.zeros((1, 1)))))
    except ImportError:
        print("  pyMOR: not installed, skipped")
    reductor = BalancedTruncation(imported)
    print(f"  a-priori bound 2*sum(tail HSV) = {reductor.error_bounds()[args.order]:.4e}; "
          f"lower bound sigma_(r+1) = {reductor.hsv[args.order]:.4e}")
    print(f"  {'method':<52} {'time [s]':>9} {'/ balred':>9} {'H-inf error':>12}")
    for label, elapsed, red in rows:
        try:
            error = error_norms(model, red, poles=blocks.poles(), fast=blocks.response)["hinf_error"]
        except Exception as exc:  # an unstable reduced model has no finite error
            error = float("nan")
            label += f" ({type(exc).__name__})"
        ratio = f"{elapsed / t_balred:9.2f}" if t_balred else f"{'-':>9}"
        print(f"  {label:<52} {elapsed:9.3f} {ratio} {error:12.4e}")
    if t_balred:
        verdict = "reached" if t_dense <= 0.5 * t_balred else "NOT reached"
        print(f"  dense path / balred = {t_dense / t_balred:.2f} (target <= 0.5: {verdict})")


def benchmark_rows(args) -> None:
    data = ROOT / "tests" / "data"
    for name in ("LF10", "heat-cont"):
        path = data / f"{name}.mat"
        if name == "LF10":
            mass, damping, stiffness, b, cq, _, _ = read_second_order(path)
            n = mass.shape[0]
            z = np.zeros_like(cq)
            model = SecondOrderModel(mass, damping, stiffness, b, cq, z, z, tuple(f"q{i}" for i in range(n)), ("linear",) * n, ("u1",), ("y1",))
            first = model.to_state_space()
        else:
            a, b, c, d, _ = read_state_space(path)
            model = first = as_model(a, b, c, d)
        print(f"{name}: {first.order} states")
        print(f"  {'order':>5} {'mechsim [s]':>11} {'error':>11} {'balred [s]':>10} {'error':>11} {'AB09AD+scaling':>14} {'error':>11}")
        for order in (2, 5, 10):
            t_ms, red = best_of(args.repeat, lambda: BalancedTruncation(model).reduce(order=order))
            e_ms = error_norms(model, red)["hinf_error"]
            cells = [f"{order:>5} {t_ms:11.3f} {e_ms:11.3e}"]
            try:
                from slycot import ab09ad

                t_b, red_b = best_of(args.repeat, lambda: balred(first, order))
                cells.append(f"{t_b:10.3f} {error_norms(model, red_b)['hinf_error']:11.3e}")
                nstate, m, p = first.order, first.b.shape[1], first.c.shape[0]

                def scaled():
                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        nr, ar, br, cr, _ = ab09ad("C", "B", "S", nstate, m, p, first.a.copy(), first.b.copy(), first.c.copy(), nr=order, tol=0.0)
                    return as_model(ar[:nr, :nr], br[:nr], cr[:, :nr], np.zeros((p, m)))

                t_s, red_s = best_of(args.repeat, scaled)
                cells.append(f"{t_s:14.3f} {error_norms(model, red_s)['hinf_error']:11.3e}")
            except ImportError:
                cells.append("slycot not installed")
            print("  " + " ".join(cells))


def sparse_rows(args) -> None:
    """A sparse second-order chain of --sparse masses (one damper at the tip: damping not proportional),
    grounded and free (a rigid-body mode), to 20 modes by modal truncation, error measured against the
    full sparse model. Target (issue 17, welcome): 10,000 DOF in <= 60 s."""
    import scipy.sparse as sp

    from mechsim.reduction.modal import modal_truncation_second_order

    n, k, m = args.sparse, 1e4, 0.5
    for grounded in (True, False):
        main = np.full(n, 2 * k)
        main[-1] = k
        if not grounded:
            main[0] = k
        stiffness = sp.diags([main, -k * np.ones(n - 1), -k * np.ones(n - 1)], [0, 1, -1], format="csr")
        damping = 1e-4 * stiffness + sp.csr_matrix(([5.0], ([n - 1], [n - 1])), shape=(n, n))
        b = np.zeros((n, 1))
        b[-1] = 1.0
        c = np.zeros((1, n))
        c[0, n // 2] = 1.0
        z = np.zeros_like(c)
        model = SecondOrderModel(sp.identity(n, format="csr") * m, damping, stiffness, b, c, z, z,
                                 tuple(f"m{i}" for i in range(n)), ("linear",) * n, ("F",), ("x",))
        start = time.perf_counter()
        result = modal_truncation_second_order(model, order=20)
        elapsed = time.perf_counter() - start
        verdict = "reached" if elapsed <= 60 else "NOT reached"
        print(f"sparse {'grounded' if grounded else 'free'} chain, {n} DOF -> 20 modes (modal truncation, second-order form): "
              f"{elapsed:.1f} s including the error sweep (target <= 60 s: {verdict}); H-inf error {result.hinf_error:.3e} "
              f"(relative {result.hinf_error_relative:.2e}), static error {result.dc_gain_error:.2e}")
    print("  (balanced truncation of sparse models: no low-rank Gramian solver; refused above 4000 states)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=500, help="masses (states = 2n)")
    parser.add_argument("--order", type=int, default=20)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--skip-benchmarks", action="store_true", help="skip the LF10 / heat-cont rows")
    parser.add_argument("--sparse", type=int, default=10000, help="masses of the sparse chain rows (0: skip them)")
    args = parser.parse_args()
    chain_rows(args)
    if not args.skip_benchmarks:
        benchmark_rows(args)
    if args.sparse:
        sparse_rows(args)


if __name__ == "__main__":
    main()
