"""Columns of data files (CSV, MATLAB .mat, NumPy .npz) for table signals and models.

Every failure is a :class:`~mechsim.errors.DataError` naming the file, never a raw parser error.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import DataError
from .formats import file_problem


def read_arrays(path: str | Path) -> dict[str, np.ndarray]:
    """All numeric arrays of a .mat or .npz file, or all columns of a CSV file."""
    path = Path(path)
    problem = file_problem(path)
    if problem:
        raise DataError(path, problem.replace(f"{path} ", "").replace(f": {path}", ""))
    suffix = path.suffix.lower()
    try:
        if suffix == ".mat":
            return _read_mat(path)
        if suffix == ".npz":
            # our own handle: np.load leaves its file open when a damaged archive makes it raise
            with open(path, "rb") as handle, np.load(handle, allow_pickle=False) as data:
                return {key: np.asarray(data[key]) for key in data.files}
        if suffix in (".csv", ".txt"):
            import pandas as pd

            frame = pd.read_csv(path, sep=None, engine="python")
            return {str(c).strip(): frame[c].to_numpy() for c in frame.columns}
    except DataError:
        raise
    except Exception as exc:  # OSError, zipfile.BadZipFile, zlib.error, struct.error, ValueError, pandas parser errors ...
        raise DataError(path, f"damaged or not a {_KIND.get(suffix, suffix)} file ({_reason(exc)})") from None
    raise DataError(path, f"unsupported file type {suffix!r} (use .csv, .mat or .npz)")


_KIND = {".mat": "MATLAB .mat", ".npz": "NumPy .npz", ".csv": "CSV", ".txt": "text table"}


def _reason(exc: BaseException) -> str:
    """What the reading library said, labelled as such (an OSError by its text, without the errno)."""
    text = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def _read_mat(path: Path) -> dict[str, np.ndarray]:
    import scipy.io

    try:
        raw = scipy.io.loadmat(str(path), squeeze_me=False)
    except NotImplementedError:
        raise DataError(path, "MATLAB v7.3 (HDF5) files are not supported; save with -v7") from None
    raw = {k: (v.toarray() if hasattr(v, "toarray") else v) for k, v in raw.items()}  # sparse matrices (benchmarks)
    return {key: np.asarray(value) for key, value in raw.items() if not key.startswith("__") and isinstance(value, np.ndarray)}


def column(arrays: dict[str, np.ndarray], name: str, path: str | Path) -> np.ndarray:
    """One 1-D float column; integer-typed data (e.g. uint8) is cast to float64 first."""
    if name not in arrays:
        available = ", ".join(sorted(arrays)) or "none"
        raise DataError(path, f"no column or variable {name!r} (available: {available})")
    values = np.asarray(arrays[name])
    if values.dtype.kind not in "biuf":
        raise DataError(path, f"{name!r} is not numeric (dtype {values.dtype})")
    values = values.astype(np.float64).squeeze()
    if values.ndim != 1:
        raise DataError(path, f"{name!r} must be a vector, has shape {arrays[name].shape}")
    return values


def read_table(path: str | Path, time: str, value: str) -> tuple[np.ndarray, np.ndarray]:
    """(times, values) of a table signal, checked: same length, finite, times increasing."""
    arrays = read_arrays(path)
    t = column(arrays, time, path)
    v = column(arrays, value, path)
    if t.shape != v.shape:
        raise DataError(path, f"columns {time!r} and {value!r} have different lengths ({t.size} and {v.size})")
    if t.size < 2:
        raise DataError(path, "a table needs at least two rows")
    bad = np.nonzero(~np.isfinite(t) | ~np.isfinite(v))[0]
    if bad.size:
        raise DataError(path, f"non-finite value in row {bad[0] + 1} of {time!r}/{value!r}")
    steps = np.diff(t)
    if np.any(steps <= 0):
        row = int(np.nonzero(steps <= 0)[0][0]) + 2
        raise DataError(path, f"time column {time!r} does not increase at row {row}")
    return t, v
