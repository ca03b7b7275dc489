"""The measurement file types mechsim reads, by suffix (no imports: the case checks use these)."""

TABLE_SUFFIXES = (".csv", ".txt", ".mat", ".npz")
CAN_LOG_SUFFIXES = (".asc", ".blf", ".trc", ".log")  # always CAN: decoded with a database or PDO mapping
CAN_SUFFIXES = CAN_LOG_SUFFIXES + (".mf4",)  # .mf4 holds CAN frames or measurement channels
MEASUREMENT_SUFFIXES = TABLE_SUFFIXES + CAN_SUFFIXES


def file_problem(path, missing: str = "file not found") -> str | None:
    """Why ``path`` cannot be read as a data file (missing, a folder, a device or pipe), or None.

    A measurement, table or model file may live anywhere (an absolute path, ``..`` out of the
    case's folder), but it must be a regular file: reading ``/dev/zero`` or a FIFO never ends.
    """
    import os
    import stat

    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return f"{missing}: {path}"
    except NotADirectoryError:
        return f"{missing}: {path} (a part of the path is a file, not a folder)"
    except PermissionError:
        return f"cannot read {path}: permission denied"
    except OSError as exc:
        return f"cannot read {path}: {exc.strerror or exc}"
    if stat.S_ISDIR(mode):
        return f"{path} is a folder, not a data file"
    if not stat.S_ISREG(mode):
        kind = "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else "a pipe or socket"
        return f"{path} is {kind}, not a data file"
    return None
