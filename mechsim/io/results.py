"""Result writers: JSON that always parses, CSV tables, and folders that appear whole or not at all."""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from ..errors import OutputError


def jsonable(value: Any) -> Any:
    """Plain JSON types: numpy scalars and arrays unwrapped, NaN and infinities become null."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        value = float(value)
        return value if math.isfinite(value) else None
    if isinstance(value, complex):
        return {"re": jsonable(value.real), "im": jsonable(value.imag)}
    if isinstance(value, Path):
        return str(value)
    return value


def dumps(document: Any) -> str:
    return json.dumps(jsonable(document), indent=2, allow_nan=False, ensure_ascii=False) + "\n"


def output_error(path: Path, exc: OSError) -> OutputError:
    """Why an output path cannot be written, as one error naming the path and the reason the
    user can act on (exit 2): a read-only folder, a file in the way of a folder, a folder where
    a file is wanted, a file system that takes no files (/proc), a full disk."""
    import errno

    path = Path(path)
    for ancestor in [path, *path.parents]:
        if ancestor != path and ancestor.exists() and not ancestor.is_dir():
            return OutputError(path, f"{ancestor} is a file, not a folder")
    code = exc.errno
    if isinstance(exc, IsADirectoryError) or (path.is_dir() and code in (errno.EISDIR, errno.EEXIST)):
        return OutputError(path, "it is a folder; give a file name")
    existing = next((a for a in path.parents if a.exists()), None)
    if code in (errno.EACCES, errno.EPERM):
        return OutputError(path, f"permission denied (the folder {existing} is not writable for you)")
    if code == errno.EROFS:
        return OutputError(path, f"{existing} is on a read-only file system")
    if code == errno.ENOSPC:
        return OutputError(path, "no space left on the device")
    if code in (errno.ENOENT, errno.EINVAL, errno.EOPNOTSUPP) and existing is not None:
        return OutputError(path, f"{existing} takes no new files ({exc.strerror})")
    return OutputError(path, exc.strerror or str(exc))


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


CSV_FORMAT = "%.10g"  # ten significant digits in every CSV table mechsim writes


def csv_text(frame) -> str:
    """A DataFrame as CSV text, numbers with ten significant digits (``CSV_FORMAT``), as
    ``frame.to_csv(float_format=CSV_FORMAT)`` writes it.

    A finite numeric table -- every simulation and comparison table -- is formatted by NumPy a row
    at a time (5x faster than pandas' value-by-value formatting: 1.2 s of `mechsim run` of the
    EMPS case went to it); any other table (text or boolean columns, missing values, which pandas
    writes as empty fields) is written by pandas."""
    import io

    import numpy as np

    values = frame.to_numpy()
    index = frame.index.to_numpy()
    fast = (values.dtype.kind in "fiu" and index.dtype.kind in "fiu" and frame.columns.nlevels == 1
            and frame.index.nlevels == 1 and bool(np.isfinite(values).all()) and bool(np.isfinite(index).all()))
    if not fast:
        return frame.to_csv(float_format=CSV_FORMAT, lineterminator="\n")
    buffer = io.StringIO()
    buffer.write(frame.iloc[:0].to_csv(lineterminator="\n"))  # the header, quoted as pandas quotes it
    if len(frame):
        np.savetxt(buffer, np.column_stack([index.astype(float), values.astype(float)]), fmt=CSV_FORMAT,
                   delimiter=",", newline="\n")
    return buffer.getvalue()


def write_text_atomic(path: Path, text: str) -> None:
    """Write a text file (UTF-8) through a temporary sibling and rename it into place."""
    write_bytes_atomic(path, text.encode("utf-8"))


def write_bytes_atomic(path: Path, data: bytes) -> None:
    """Write a file through a temporary sibling and rename it into place, with the permissions
    a plainly created file gets (mkstemp makes 0600); an unusable path is an OutputError."""
    path = Path(path)
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException as exc:
        if tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        if isinstance(exc, OSError):
            raise output_error(path, exc) from None
        raise


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def clean_stale_staging(target: Path) -> list[Path]:
    """Remove the staging (``.NAME.tmp-PID-*``) and replaced (``.NAME.old-PID``) folders that runs
    killed before they finished left beside ``target``; those of live processes are kept. Folders
    without a process id in their name come from mechsim versions before 0.1 named them so."""
    import re

    removed = []
    pattern = re.compile(rf"^\.{re.escape(target.name)}\.(?:tmp|old)-(?:(\d+)(?:-.*)?|[a-z0-9_]{{8}})$")
    try:
        siblings = list(target.parent.iterdir())
    except OSError:
        return removed
    for sibling in siblings:
        match = pattern.match(sibling.name)
        if match is None or not sibling.is_dir() or sibling.is_symlink():
            continue
        pid = match.group(1)
        if pid is not None and (int(pid) == os.getpid() or _alive(int(pid))):
            continue
        shutil.rmtree(sibling, ignore_errors=True)
        removed.append(sibling)
    return removed


@contextlib.contextmanager
def staged_directory(target: Path) -> Iterator[Path]:
    """Yield an empty temporary folder beside ``target``; on success it replaces ``target``.

    A failed or interrupted run leaves ``target`` exactly as it was (old results or nothing).
    """
    target = Path(target)
    try:
        if target.exists() and not target.is_dir():
            raise OutputError(target, "it is a file, not a folder")
        target.parent.mkdir(parents=True, exist_ok=True)
        clean_stale_staging(target)
        staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-{os.getpid()}-", dir=target.parent))
        os.chmod(staging, 0o777 & ~_umask())  # mkdtemp makes 0700; results are for everyone who may read them
    except OSError as exc:
        raise output_error(target, exc) from None
    try:
        yield staging
        if target.exists():
            if not target.is_dir():
                raise OutputError(target, "it is a file, not a folder")
            old = target.with_name(f".{target.name}.old-{os.getpid()}")
            os.replace(target, old)
            os.replace(staging, target)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(staging, target)
    except BaseException as exc:
        shutil.rmtree(staging, ignore_errors=True)
        if isinstance(exc, OSError):
            raise output_error(target, exc) from None
        raise
