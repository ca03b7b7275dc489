"""Linear models from other tools: A, B, C (D, E) or M, D, K, B, C matrices in .mat or .npz files.

Finite-element codes export second-order models as sparse matrices (MATLAB ``sparse``, read by
``scipy.io.loadmat`` as scipy.sparse): they stay sparse here, so a large FE model is never
expanded to a dense n x n array on the way in. Integer-typed matrices (uint8 B or C in some
benchmark files) are cast to float64, since ``-C`` of a uint8 array wraps around.

:func:`check_state_space_file` and :func:`check_second_order_file` read only the variable names
and shapes (``scipy.io.whosmat`` for .mat) and report every missing matrix or size mismatch with
the file and the variable named, so ``mechsim validate`` catches them before anything runs.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import DataError
from .tables import read_arrays


def _matrix(arrays: dict, name: str, path: Path, *, sparse: bool = False):
    value = arrays[name]
    if hasattr(value, "tocsr"):  # scipy.sparse from loadmat
        if sparse:
            if value.dtype.kind not in "biuf":
                raise DataError(path, f"matrix {name!r} is not numeric (dtype {value.dtype})")
            value = value.tocsr().astype(np.float64)
            if not np.all(np.isfinite(value.data)):
                raise DataError(path, f"matrix {name!r} has non-finite entries")
            return value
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


def _missing(arrays_or_shapes: dict, names, path: Path) -> None:
    for name in names:
        if name not in arrays_or_shapes:
            raise DataError(path, f"no matrix {name!r} (variables: {', '.join(sorted(arrays_or_shapes)) or 'none'})")


def _state_space_problems(shapes: dict, a: str, b: str, c: str, d: str | None, e: str | None) -> list[str]:
    """Every size problem of (A, B, C, D, E) given their shapes (rows, columns)."""
    problems = []
    n = shapes[a][0]
    if shapes[a] != (n, n):
        return [f"{a} must be square, is {shapes[a][0]}x{shapes[a][1]}"]
    rows, cols = shapes[b]
    if rows != n:
        hint = " (transposed?)" if cols == n else ""
        problems.append(f"{b} must have {n} rows (the order of {a}), is {rows}x{cols}{hint}")
    rows_c, cols_c = shapes[c]
    if cols_c != n:
        hint = " (transposed?)" if rows_c == n else ""
        problems.append(f"{c} must have {n} columns (the order of {a}), is {rows_c}x{cols_c}{hint}")
    if d and d in shapes and not problems and shapes[d] != (rows_c, cols):
        problems.append(f"{d} must be {rows_c}x{cols} (outputs x inputs), is {shapes[d][0]}x{shapes[d][1]}")
    if e and e in shapes and shapes[e] != (n, n):
        problems.append(f"{e} must be {n}x{n} like {a}, is {shapes[e][0]}x{shapes[e][1]}")
    return problems


def read_state_space(path: str | Path, a: str = "A", b: str = "B", c: str = "C", d: str | None = "D", e: str | None = "E"):
    """(A, B, C, D, E) of a state-space file; D zero and E None when absent."""
    path = Path(path)
    arrays = _read(path)
    _missing(arrays, (a, b, c), path)
    matrices = {name: _matrix(arrays, name, path) for name in (a, b, c, d, e) if name and name in arrays}
    problems = _state_space_problems({k: v.shape for k, v in matrices.items()}, a, b, c, d, e)
    if problems:
        raise DataError(path, "; ".join(problems))
    A, B, C = matrices[a], matrices[b], matrices[c]
    D = matrices.get(d) if d else None
    D = np.zeros((C.shape[0], B.shape[1])) if D is None else D
    E = matrices.get(e) if e else None
    return A, B, C, D, E


def read_second_order(path: str | Path, mass: str = "M", damping: str | None = "D", stiffness: str = "K",
                      input_matrix: str = "B", output: str = "C", output_velocity: str | None = None,
                      rayleigh: tuple[float, float] | None = None):
    """(M, D, K, B, Cq, Cv, notes) of a second-order model ``M q'' + D q' + K q = B u, y = Cq q + Cv q'``.

    M, D and K stay scipy.sparse when the file stores them sparse; B, Cq, Cv are dense. ``D`` is
    ``alpha M + beta K`` with ``rayleigh = (alpha, beta)`` (the file must then hold no matrix of the
    ``damping`` name), zero when neither is given. ``Cv`` is zero when not named.
    """
    path = Path(path)
    arrays = _read(path, keep_sparse=True)
    problems = second_order_problems({k: np.shape(v) for k, v in arrays.items()}, mass, damping, stiffness,
                                     input_matrix, output, output_velocity, rayleigh)
    if problems:
        raise DataError(path, "; ".join(problems))
    m = _matrix(arrays, mass, path, sparse=True)
    k = _matrix(arrays, stiffness, path, sparse=True)
    notes = []
    if rayleigh is not None:
        alpha, beta = rayleigh
        d = alpha * m + beta * k
        notes.append(f"Rayleigh damping D = {alpha:g} M + {beta:g} K")
    elif damping and damping in arrays:
        d = _matrix(arrays, damping, path, sparse=True)
    else:
        d = 0.0 * m
        notes.append(f"no damping matrix {damping!r} in the file and no rayleigh: D = 0")
    b = _matrix(arrays, input_matrix, path)
    cq = _matrix(arrays, output, path)
    cv = _matrix(arrays, output_velocity, path) if output_velocity else np.zeros_like(cq)
    return m, d, k, b, cq, cv, tuple(notes)


def second_order_problems(shapes: dict, mass: str, damping: str | None, stiffness: str, input_matrix: str, output: str,
                          output_velocity: str | None, rayleigh) -> list[str]:
    """Every missing matrix and size mismatch of a second-order model, from the variables' shapes."""
    required = [mass, stiffness, input_matrix, output] + ([output_velocity] if output_velocity else [])
    missing = [name for name in required if name not in shapes]
    if missing:
        return [f"no matrix {name!r} (variables: {', '.join(sorted(shapes)) or 'none'})" for name in missing]
    shapes = {name: tuple(shape) + (1,) * (2 - len(shape)) if len(shape) < 2 else tuple(shape) for name, shape in shapes.items()}
    problems = []
    n = shapes[mass][0]
    if shapes[mass] != (n, n):
        return [f"{mass} must be square, is {shapes[mass][0]}x{shapes[mass][1]}"]
    if shapes[stiffness] != (n, n):
        problems.append(f"{stiffness} must be {n}x{n} like {mass}, is {shapes[stiffness][0]}x{shapes[stiffness][1]}")
    if rayleigh is not None and damping and damping in shapes:
        problems.append(f"the file holds a damping matrix {damping!r} and rayleigh is given: set damping: null to use rayleigh")
    elif damping and damping in shapes and shapes[damping] != (n, n):
        problems.append(f"{damping} must be {n}x{n} like {mass}, is {shapes[damping][0]}x{shapes[damping][1]}")
    rows, cols = shapes[input_matrix]
    if rows != n:
        hint = " (transposed?)" if cols == n else ""
        problems.append(f"{input_matrix} must have {n} rows (degrees of freedom of {mass}), is {rows}x{cols}{hint}")
    for name in (output, output_velocity):
        if not name:
            continue
        rows_c, cols_c = shapes[name]
        if cols_c != n:
            hint = " (transposed?)" if rows_c == n else ""
            problems.append(f"{name} must have {n} columns (degrees of freedom of {mass}), is {rows_c}x{cols_c}{hint}")
    if output_velocity and shapes[output_velocity][0] != shapes[output][0]:
        problems.append(f"{output_velocity} must have as many rows (outputs) as {output}: "
                        f"{shapes[output_velocity][0]} against {shapes[output][0]}")
    return problems


def variable_shapes(path: str | Path) -> dict[str, tuple[int, ...]]:
    """Names and shapes of the arrays in a .mat or .npz file, without reading their data where possible."""
    path = Path(path)
    if not path.is_file():
        raise DataError(path, "file not found")
    suffix = path.suffix.lower()
    try:
        if suffix == ".mat":
            import scipy.io

            try:
                return {name: tuple(shape) for name, shape, kind in scipy.io.whosmat(str(path))
                        if kind not in ("char", "cell", "struct")}
            except NotImplementedError:
                raise DataError(path, "MATLAB v7.3 (HDF5) files are not supported; save with -v7") from None
        if suffix == ".npz":
            with open(path, "rb") as handle, np.load(handle, allow_pickle=False) as data:
                return {key: tuple(data[key].shape) for key in data.files}
    except DataError:
        raise
    except Exception as exc:  # zipfile.BadZipFile, ValueError, OSError ...
        raise DataError(path, f"cannot read ({type(exc).__name__}): {exc}") from None
    raise DataError(path, f"a model is read from .mat or .npz, not {suffix!r}")


def check_state_space_file(path: str | Path, a: str = "A", b: str = "B", c: str = "C", d: str | None = "D",
                           e: str | None = "E") -> list[str]:
    """Problems of a state-space file (missing A, B or C; sizes), each naming the file and the variable."""
    try:
        shapes = variable_shapes(path)
    except DataError as error:
        return [str(error)]
    missing = [name for name in (a, b, c) if name not in shapes]
    if missing:
        return [f"{path}: no matrix {name!r} (variables: {', '.join(sorted(shapes)) or 'none'})" for name in missing]
    shapes = {k: tuple(v) + (1,) * (2 - len(v)) if len(v) < 2 else tuple(v) for k, v in shapes.items()}
    return [f"{path}: {problem}" for problem in _state_space_problems(shapes, a, b, c, d, e)]


def check_second_order_file(path: str | Path, mass: str = "M", damping: str | None = "D", stiffness: str = "K",
                            input_matrix: str = "B", output: str = "C", output_velocity: str | None = None,
                            rayleigh=None) -> list[str]:
    """Problems of a second-order model file, each naming the file and the variable."""
    try:
        shapes = variable_shapes(path)
    except DataError as error:
        return [str(error)]
    return [f"{path}: {problem}" for problem in
            second_order_problems(shapes, mass, damping, stiffness, input_matrix, output, output_velocity, rayleigh)]


def _read(path: Path, *, keep_sparse: bool = False) -> dict:
    if keep_sparse and path.suffix.lower() == ".mat":
        import scipy.io

        if not path.is_file():
            raise DataError(path, "file not found")
        try:
            raw = scipy.io.loadmat(str(path), squeeze_me=False)
        except NotImplementedError:
            raise DataError(path, "MATLAB v7.3 (HDF5) files are not supported; save with -v7") from None
        except Exception as exc:
            raise DataError(path, f"cannot read ({type(exc).__name__}): {exc}") from None
        return {key: value for key, value in raw.items() if not key.startswith("__")
                and (isinstance(value, np.ndarray) or hasattr(value, "tocsr"))}
    return read_arrays(path)
