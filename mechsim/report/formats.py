"""One number format per quantity, for every table, sentence and figure label of a report.

A mode written ``1.077e+04 Hz`` in one place, ``10775`` in the next and ``10774.5`` in a third
reads as three numbers; so every quantity kind has one formatter here, and the templates and
figures use only these (the Jinja filters of the same names).

=============  =======================================  ===================
quantity       format                                   example
=============  =======================================  ===================
``hz``         5 significant digits, fixed point         80.601, 10775, 0.38745
``seconds``    4 significant digits, fixed point         0.05812, 1.000
``db``         2 decimals                                17.27, -0.00 -> 0.00
``deg``        1 decimal                                 48.2
``percent``    a fraction shown in %, 3 significant      0.0241 -> 2.41
``overshoot``  a step's overshoot in %, 1 decimal        34.5
``num``        5 significant, no trailing zeros          3667, 92.35, 1e+09
=============  =======================================  ===================

Fixed point is used from 1e-4 up to (not including) 1e6; outside that range the number is
written with an exponent (``1.2346e+07``). Missing values (None, NaN) are an en dash.
"""

from __future__ import annotations

import math

MISSING = "–"


def _value(value) -> float | None:
    if value is None or isinstance(value, bool):
        return None
    try:
        number = float(value)
    except (TypeError, ValueError):
        return None
    return None if math.isnan(number) else number


def significant(value, digits: int = 5) -> str:
    """``digits`` significant digits, fixed point in [1e-4, 1e6), else with an exponent."""
    number = _value(value)
    if number is None:
        return MISSING
    if math.isinf(number):
        return "∞" if number > 0 else "−∞"
    if number == 0:
        return "0"
    magnitude = abs(number)
    if not 1e-4 <= magnitude < 1e6:
        return f"{number:.{digits - 1}e}"
    decimals = max(0, digits - 1 - math.floor(math.log10(magnitude)))
    text = f"{number:.{decimals}f}"
    if abs(float(text)) >= 10 ** (digits - decimals):  # rounding added a digit (99999.6 -> 100000)
        text = f"{number:.{max(decimals - 1, 0)}f}"
    return text


def num(value, digits: int = 5) -> str:
    """Parameters, gains and other plain numbers: ``digits`` significant digits without trailing
    zeros (a mass given as 92.35 kg is not shown as 92.350); integers as they are, booleans as
    yes/no, text as it is."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return value
    text = significant(value, digits)
    mantissa, sep, exponent = text.partition("e")
    if "." in mantissa:
        mantissa = mantissa.rstrip("0").rstrip(".")
    return mantissa + sep + exponent


def hz(value) -> str:
    return significant(value, 5)


def seconds(value) -> str:
    return significant(value, 4)


def _fixed(value, decimals: int) -> str:
    number = _value(value)
    if number is None:
        return MISSING
    if math.isinf(number):
        return "∞" if number > 0 else "−∞"
    text = f"{number:.{decimals}f}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text  # no "-0.00"


def db(value) -> str:
    return _fixed(value, 2)


def deg(value) -> str:
    return _fixed(value, 1)


def overshoot(percent_value) -> str:
    """A step's overshoot, already in percent: 1 decimal (1e-10 % of numerical noise reads 0.0)."""
    return _fixed(percent_value, 1)


def percent(fraction, digits: int = 3) -> str:
    """A fraction (0.0241) as a percentage number (2.41); the unit ``%`` is in the heading or after it."""
    number = _value(fraction)
    return MISSING if number is None else significant(100 * number, digits)


def rad_s_to_hz(value) -> float | None:
    """rad/s to Hz for display (the analyses keep rad/s; every frequency in a report is in Hz)."""
    number = _value(value)
    return None if number is None else number / (2 * math.pi)


def plural(count: int, singular: str, plural_form: str | None = None) -> str:
    """``1 degree of freedom``, ``5 degrees of freedom``."""
    return f"{count} {singular if count == 1 else (plural_form or singular + 's')}"


FILTERS = {"num": num, "hz": hz, "seconds": seconds, "db": db, "deg": deg, "percent": percent, "overshoot": overshoot,
           "rad_s_to_hz": rad_s_to_hz, "plural": plural}
