"""Edit values in a case file's text in place, keeping its comments and layout.

Used to write tuned gains back: each key is found by the line the loader recorded for it (or its
parent's line) and only that value is replaced.
"""

from __future__ import annotations

import json
import re

from ..errors import ReportError


def _format(value, digits: int = 6) -> str:
    if isinstance(value, str):
        return value if re.fullmatch(r"[\w./-]+", value) else json.dumps(value)
    return f"{value:.{digits}g}"


def set_values(text: str, case, values: dict[str, float | str], *, digits: int = 6) -> str:
    """``values``: dotted key path -> number (written with ``digits`` significant digits) or
    text, e.g. ``{"control.speed.kp": 102.2}``."""
    lines = text.splitlines(keepends=True)
    for path, value in values.items():
        parent, _, key = path.rpartition(".")
        line_no = case.locations.get(path)
        pattern = re.compile(rf"(?<![\w-])({re.escape(key)}\s*:\s*)([^,}}\n#]+?)(\s*(?:[,}}#]|$))")
        if line_no:
            index = line_no - 1
            new, count = pattern.subn(lambda m: m.group(1) + _format(value, digits) + m.group(3), lines[index], count=1)
            if count != 1:
                raise ReportError(f"cannot find {key!r} on line {line_no} of the case to replace it")
            lines[index] = new
            continue
        parent_line = case.locations.get(parent)
        if not parent_line:
            raise ReportError(f"cannot place {path!r}: its section is not in the case file")
        index = parent_line - 1
        line = lines[index]
        if "{" in line and "}" in line:
            position = line.rindex("}")
            lines[index] = line[:position].rstrip() + f", {key}: {_format(value, digits)}" + line[position:]
        else:
            indent = len(line) - len(line.lstrip()) + 2
            lines.insert(index + 1, " " * indent + f"{key}: {_format(value, digits)}\n")
    return "".join(lines)


def relocated(text: str, case, folder) -> str:
    """The case text with every relative data-file path (``file``, ``dbc`` keys) rewritten to be
    relative to ``folder``, for a copy of the case written there."""
    import os
    from pathlib import Path

    from .paths import walk

    folder = Path(folder).resolve()
    values = {}
    for path, value in walk(case.spec):
        if path.rpartition(".")[2] in ("file", "dbc") and isinstance(value, str) and not Path(value).expanduser().is_absolute():
            moved = Path(os.path.relpath(case.resolve(value).resolve(), folder)).as_posix()
            if moved != value:
                values[path] = moved
    return set_values(text, case, values) if values else text
