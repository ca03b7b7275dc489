"""Modal analysis: mechsim against bare SciPy/NumPy on a 2000-DOF damped chain, in one process.

    python benchmarks/modal.py [--n 2000] [--repeat 3] [--free-chain 301 20000 100000]

Prints the time of each method, the ratio mechsim / alternative and the largest frequency
difference. Targets (issue 2): all undamped modes within 1.5x of a bare scipy.linalg.eigh(K, M);
the lowest 20 damped modes in under 1 s.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import scipy.linalg

from mechsim.analysis.modal import modal_analysis
from mechsim.models.linear import SecondOrderModel
from _timing import best_of  # noqa: E402


def chain(n: int, seed: int = 1) -> SecondOrderModel:
    """Fixed-free chain of n masses with random masses/stiffnesses and material damping."""
    rng = np.random.default_rng(seed)
    m = rng.uniform(0.5, 2.0, n)
    k = rng.uniform(1e5, 5e5, n)
    c = 1e-4 * k  # stiffness-proportional material damping
    stiffness = np.zeros((n, n))
    damping = np.zeros((n, n))
    for i in range(n):
        stiffness[i, i] += k[i]
        damping[i, i] += c[i]
        if i + 1 < n:
            stiffness[i, i] += k[i + 1]
            damping[i, i] += c[i + 1]
            stiffness[i, i + 1] = stiffness[i + 1, i] = -k[i + 1]
            damping[i, i + 1] = damping[i + 1, i] = -c[i + 1]
    z = np.zeros((0, n))
    return SecondOrderModel(np.diag(m), damping, stiffness, np.zeros((n, 0)), z, z, z,
                            tuple(f"m{i}" for i in range(n)), ("linear",) * n)


def free_chain(n: int, k: float = 1e4, m: float = 0.5, damper: float = 2.0) -> SecondOrderModel:
    """Free-free chain of n equal masses, scipy.sparse M, D, K, one damper in the first spring (damping not
    proportional: the damped modes take the shift-invert path) -- a rigid-body mode at s = 0."""
    import scipy.sparse as sp

    main = np.full(n, 2 * k)
    main[0] = main[-1] = k
    stiffness = sp.diags([main, -k * np.ones(n - 1), -k * np.ones(n - 1)], [0, 1, -1], format="csr")
    damping = sp.csr_matrix(([damper, -damper, -damper, damper], ([0, 0, 1, 1], [0, 1, 0, 1])), shape=(n, n))
    z = np.zeros((0, n))
    return SecondOrderModel(sp.identity(n, format="csr") * m, damping, stiffness, np.zeros((n, 0)), z, z, z,
                            tuple(f"m{i}" for i in range(n)), ("linear",) * n)


def free_chain_row(n: int, repeat: int) -> None:
    k, m = 1e4, 0.5
    model = free_chain(n, k, m)
    elapsed, result = best_of(repeat, lambda: modal_analysis(model, modes=20))
    j = np.arange(1, 20)
    expected = 2 * np.sqrt(k / m) * np.sin(j * np.pi / (2 * n)) / (2 * np.pi)  # closed form of the free chain
    error = np.max(np.abs(result.frequencies_hz[1:] / expected - 1))
    print(f"free sparse chain of {n} masses (rigid-body mode), lowest 20 modes, damped: mechsim {elapsed:8.2f} s   "
          f"rigid-body modes {result.rigid_body_modes}   max rel. difference to the closed form {error:.1e}")
    print(f"  damped: {result.damped_method}")



def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=2000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--skip-dense-eig", action="store_true", help="skip numpy.linalg.eig of the 2n x 2n matrix (about a minute at n=2000)")
    parser.add_argument("--free-chain", type=int, nargs="*", default=(), metavar="N",
                        help="also time free sparse chains of these sizes (e.g. 301 20000 100000) against the closed form")
    args = parser.parse_args()
    for size in args.free_chain:
        free_chain_row(size, 1 if size > 20000 else args.repeat)
    model = chain(args.n)
    print(f"chain of {args.n} degrees of freedom, best of {args.repeat}")

    t_ref, (w_ref, _) = best_of(args.repeat, lambda: scipy.linalg.eigh(model.stiffness, model.mass))
    t_ms, result = best_of(args.repeat, lambda: modal_analysis(model, modes=args.n, damped=False))
    f_ref = np.sqrt(w_ref) / (2 * np.pi)
    diff = np.max(np.abs(result.frequencies_hz - f_ref) / f_ref)
    print(f"undamped, all modes: scipy.linalg.eigh(K, M) {t_ref:8.3f} s   mechsim {t_ms:8.3f} s   "
          f"ratio mechsim/eigh {t_ms / t_ref:5.2f}  (target <= 1.5)   max rel. freq. difference {diff:.1e}")
    print(f"  mechsim method: {result.undamped_method}")

    t_low, low = best_of(args.repeat, lambda: modal_analysis(model, modes=20, damped=True))
    print(f"damped, lowest 20 modes: mechsim {t_low:8.3f} s  (target < 1 s)   method: {low.damped_method}")
    if not args.skip_dense_eig:
        n = args.n
        a = np.block([[np.zeros((n, n)), np.eye(n)], [-model.stiffness / np.diag(model.mass)[:, None],
                                                     -model.damping / np.diag(model.mass)[:, None]]])
        start = time.perf_counter()
        values = np.linalg.eigvals(a)
        t_eig = time.perf_counter() - start
        upper = np.sort_complex(values[values.imag > 0])
        upper = upper[np.argsort(np.abs(upper))][:20]
        ours = np.array([m.natural_frequency_hz for m in low.modes]) * 2 * np.pi
        zeta_ours = np.array([m.damping_ratio for m in low.modes])
        zeta_ref = -upper.real / np.abs(upper)
        print(f"  numpy.linalg.eigvals(A) of the {2 * n}x{2 * n} state matrix {t_eig:8.2f} s   "
              f"ratio numpy/mechsim {t_eig / t_low:6.1f}x   max rel. |s| difference "
              f"{np.max(np.abs(ours - np.abs(upper)) / np.abs(upper)):.1e}, damping ratio {np.max(np.abs(zeta_ours - zeta_ref) / zeta_ref):.1e}")


if __name__ == "__main__":
    main()
