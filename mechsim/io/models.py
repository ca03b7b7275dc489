"""Linear models from other tools: A, B, C (D, E) matrices in .mat or .npz files."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import DataError
from .tables import read_arrays


def _matrix(arrays: dict, name: str, path: Path) -> np.ndarray:
    value = arrays[name]
    if hasattr(value, "toarray"):  # scipy.sparse from loadmat
        value = value.toarray()
    value = np.asarray(value)
    if value.dtype.kind not in "biuf":
        raise DataError(path, f"matrix {name!r} is not numeric (dtype {value.dtype})")
    value = value.astype(np.float64)  # uint8 B/C in benchmark files: without the cast, -C wraps around
    if value.ndim == 1:
        value = value[:, None]
    if value.ndim != 2:
        raise DataError(path, f"matrix {name!r} must be 2-D, has shape {value.shape}")
    if not np.all(np.isfinite(value)):
        raise DataError(path, f"matrix {name!r} has non-finite entries")
    return value


def read_state_space(path: str | Path, a: str = "A", b: str = "B", c: str = "C", d: str | None = "D", e: str | None = "E"):
    """(A, B, C, D, E) of a state-space file; D zero and E None when absent."""
    path = Path(path)
    arrays = _read(path)
    for name in (a, b, c):
        if name not in arrays:
            raise DataError(path, f"no matrix {name!r} (variables: {', '.join(sorted(arrays)) or 'none'})")
    A, B, C = (_matrix(arrays, name, path) for name in (a, b, c))
    n = A.shape[0]
    if A.shape != (n, n):
        raise DataError(path, f"A must be square, is {A.shape[0]}x{A.shape[1]}")
    if B.shape[0] != n:
        if B.shape[1] == n:
            raise DataError(path, f"B must have {n} rows, is {B.shape[0]}x{B.shape[1]} (transposed?)")
        raise DataError(path, f"B must have {n} rows, is {B.shape[0]}x{B.shape[1]}")
    if C.shape[1] != n:
        raise DataError(path, f"C must have {n} columns, is {C.shape[0]}x{C.shape[1]}")
    D = _matrix(arrays, d, path) if d and d in arrays else np.zeros((C.shape[0], B.shape[1]))
    if D.shape != (C.shape[0], B.shape[1]):
        raise DataError(path, f"D must be {C.shape[0]}x{B.shape[1]}, is {D.shape[0]}x{D.shape[1]}")
    E = _matrix(arrays, e, path) if e and e in arrays else None
    if E is not None and E.shape != (n, n):
        raise DataError(path, f"E must be {n}x{n}")
    return A, B, C, D, E


def _read(path: Path) -> dict:
    return read_arrays(path)
