"""Hankel singular values of the MOR benchmarks in 60-digit arithmetic (writes mor_hsv_mpmath.json).

    python tests/data/make_mor_reference.py        (needs mpmath; about 15 minutes on one core)

An independent route to the Hankel singular values, sharing nothing with mechsim's (or SLICOT's)
Schur-form square-root method: A = V diag(lambda) V^-1 by mpmath's eigensolver at 60 digits, the
Gramians in eigen-coordinates from their closed form

    P~_ij = -(b~ b~^H)_ij / (lambda_i + conj(lambda_j)),   b~ = V^-1 B   (Q~ likewise with c~ = C V),

and sigma_i = sqrt(eig(P~ Q~)). Second-order models (LF10) enter in the first-order form
A = E^-1 [[0, I], [-K, -D]], B = E^-1 [0; B], C = [C, 0] with E = diag(I, M), inverted at 60 digits.
Run again with 110 digits, the LF10 values did not change in any printed digit.
"""

from __future__ import annotations

import json
from pathlib import Path

import mpmath as mp
import numpy as np
import scipy.io

HERE = Path(__file__).resolve().parent
FILES = {"LF10": HERE / "LF10.mat", "build": HERE / "build.mat", "heat-cont": HERE / "heat-cont.mat",
         "CDplayer": HERE.parent.parent / "cases" / "data" / "CDplayer.mat"}


def first_order(path: Path):
    data = scipy.io.loadmat(path)

    def get(key):
        value = data[key]
        return np.asarray(value.toarray() if hasattr(value, "toarray") else value, dtype=float)

    if "A" in data:
        return mp.matrix(get("A").tolist()), mp.matrix(get("B").tolist()), mp.matrix(get("C").tolist())
    m, d, k, b, c = (get(key) for key in "MDKBC")
    n = m.shape[0]
    a = np.block([[np.zeros((n, n)), np.eye(n)], [-k, -d]])
    e = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), m]])
    e_inv = mp.inverse(mp.matrix(e.tolist()))
    return (e_inv * mp.matrix(a.tolist()), e_inv * mp.matrix(np.vstack([np.zeros_like(b), b]).tolist()),
            mp.matrix(np.hstack([c, np.zeros_like(c)]).tolist()))


def hankel_singular_values(a, b, c) -> list[float]:
    values, vectors = mp.eig(a)
    n = len(values)
    bt, ct = mp.inverse(vectors) * b, c * vectors
    bb, cc = bt * bt.H, ct.H * ct
    p, q = mp.matrix(n, n), mp.matrix(n, n)
    for i in range(n):
        for j in range(n):
            p[i, j] = -bb[i, j] / (values[i] + mp.conj(values[j]))
            q[i, j] = -cc[i, j] / (mp.conj(values[i]) + values[j])
    squares = mp.eig(p * q, left=False, right=False)
    return sorted((float(mp.sqrt(abs(mp.re(x)))) for x in squares), reverse=True)


def main() -> None:
    mp.mp.dps = 60
    out = {"source": "tests/data/make_mor_reference.py (mpmath, 60 digits)", "hankel_singular_values": {}}
    for name, path in FILES.items():
        out["hankel_singular_values"][name] = hankel_singular_values(*first_order(path))
        print(name, out["hankel_singular_values"][name][:5])
    (HERE / "mor_hsv_mpmath.json").write_text(json.dumps(out, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
