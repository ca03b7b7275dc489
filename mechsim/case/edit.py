"""Edit values in a case file's text in place, keeping its comments and layout.

Used to write tuned gains back: each key is found by the line the loader recorded for it (or its
parent's line) and only that value is replaced.
"""

from __future__ import annotations

import re

from ..errors import ReportError


def _format(value: float) -> str:
    return f"{value:.6g}"


def set_values(text: str, case, values: dict[str, float]) -> str:
    """``values``: dotted key path -> number, e.g. ``{"control.speed.kp": 102.2}``."""
    lines = text.splitlines(keepends=True)
    for path, value in values.items():
        parent, _, key = path.rpartition(".")
        line_no = case.locations.get(path)
        pattern = re.compile(rf"(?<![\w-])({re.escape(key)}\s*:\s*)([^,}}\n#]+?)(\s*(?:[,}}#]|$))")
        if line_no:
            index = line_no - 1
            new, count = pattern.subn(lambda m: m.group(1) + _format(value) + m.group(3), lines[index], count=1)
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
            lines[index] = line[:position].rstrip() + f", {key}: {_format(value)}" + line[position:]
        else:
            indent = len(line) - len(line.lstrip()) + 2
            lines.insert(index + 1, " " * indent + f"{key}: {_format(value)}\n")
    return "".join(lines)
