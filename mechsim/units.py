"""Physical quantities from case files and measurement headers, converted to SI once, at the edge.

A quantity is either a plain number (taken as SI) or a string ``"<number> <unit>"`` such as
``"5 mm"``, ``"52 mN*m/A"``, ``"3000 rpm"`` or ``"43.7 g*cm^2"``. Units are parsed by pint, but
only after an alias table has rewritten engineering spellings pint gets wrong: pint reads
``"Nm"`` as a nonsense inverse mass-length and does not know ``"Ncm"``, ``"gcm2"`` or ``"rev"``.

Angles are dimensionless in SI (and in pint): ``"90 deg"`` is 1.5708 and ``"3000 rpm"`` is
314.16 rad/s. pint is imported on first use only, so a case written in SI units, degrees and rpm
never pays for it.

Examples
--------
>>> round(parse_quantity("52 mN*m/A", "torque_constant").value, 12)  # milli as 1e-3 in binary floating point
0.052
>>> round(parse_quantity("3000 rpm", "angular_velocity").value, 4)
314.1593
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from fractions import Fraction
from functools import lru_cache

# Exponents of (mass, length, time, current, temperature) -- enough for mechatronics.
Dimension = tuple[int, int, int, int, int]

_BASE = ("[mass]", "[length]", "[time]", "[current]", "[temperature]")
_SYMBOLS = ("kg", "m", "s", "A", "K")

#: Named dimensions used by case-file fields. Angles are dimensionless (rad = 1).
DIMENSIONS: dict[str, Dimension] = {
    "dimensionless": (0, 0, 0, 0, 0),
    "angle": (0, 0, 0, 0, 0),
    "mass": (1, 0, 0, 0, 0),
    "inertia": (1, 2, 0, 0, 0),
    "length": (0, 1, 0, 0, 0),
    "inverse_length": (0, -1, 0, 0, 0),
    "time": (0, 0, 1, 0, 0),
    "frequency": (0, 0, -1, 0, 0),
    "angular_velocity": (0, 0, -1, 0, 0),
    "velocity": (0, 1, -1, 0, 0),
    "acceleration": (0, 1, -2, 0, 0),
    "angular_acceleration": (0, 0, -2, 0, 0),
    "force": (1, 1, -2, 0, 0),
    "torque": (1, 2, -2, 0, 0),
    "linear_stiffness": (1, 0, -2, 0, 0),
    "torsional_stiffness": (1, 2, -2, 0, 0),
    "linear_damping": (1, 0, -1, 0, 0),
    "torsional_damping": (1, 2, -1, 0, 0),
    "current": (0, 0, 0, 1, 0),
    "voltage": (1, 2, -3, -1, 0),
    "resistance": (1, 2, -3, -2, 0),
    "inductance": (1, 2, -2, -2, 0),
    "torque_constant": (1, 2, -2, -1, 0),  # N*m/A == V*s/rad
    "force_constant": (1, 1, -2, -1, 0),  # N/A == V*s/m
    "power": (1, 2, -3, 0, 0),
}

#: Units shown to users for each named dimension (error messages, report tables).
DISPLAY_UNITS: dict[str, str] = {
    "dimensionless": "1",
    "angle": "rad",
    "mass": "kg",
    "inertia": "kg*m^2",
    "length": "m",
    "inverse_length": "1/m",
    "time": "s",
    "frequency": "Hz",
    "angular_velocity": "rad/s",
    "velocity": "m/s",
    "acceleration": "m/s^2",
    "angular_acceleration": "rad/s^2",
    "force": "N",
    "torque": "N*m",
    "linear_stiffness": "N/m",
    "torsional_stiffness": "N*m/rad",
    "linear_damping": "N*s/m",
    "torsional_damping": "N*m*s/rad",
    "current": "A",
    "voltage": "V",
    "resistance": "ohm",
    "inductance": "H",
    "torque_constant": "N*m/A",
    "force_constant": "N/A",
    "power": "W",
}

# Engineering spellings -> pint spellings. Applied to whole tokens of the unit expression,
# before a trailing exponent digit is split off ("gcm2" -> "g*cm^2", "mm2" -> "mm^2").
_ALIASES: dict[str, str] = {
    "Nm": "N*m",
    "mNm": "mN*m",
    "kNm": "kN*m",
    "uNm": "uN*m",
    "Ncm": "N*cm",
    "Nmm": "N*mm",
    "Nms": "N*m*s",
    "gcm": "g*cm",
    "kgm": "kg*m",
    "kgcm": "kg*cm",
    "kgmm": "kg*mm",
    "gmm": "g*mm",
    "rev": "revolution",
    "revs": "revolution",
    "Ohm": "ohm",
    "mOhm": "milliohm",
    "kOhm": "kiloohm",
    "Ω": "ohm",
    "mΩ": "milliohm",
    "µ": "u",
    "μ": "u",
    "gn": "g_0",
    "sec": "s",
}

_TOKEN = re.compile(r"[A-Za-zµμΩ°_%][A-Za-zµμΩ°_0-9]*")
_NUMBER = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(.*?)\s*$")


class UnitError(ValueError):
    """A quantity string could not be read or has the wrong dimension."""


@dataclass(frozen=True)
class Quantity:
    """A value in SI base units with its dimension (``None`` when given as a bare number)."""

    value: float
    dimension: Dimension | None


def _rewrite_token(match: re.Match[str]) -> str:
    token = match.group(0)
    if token in _ALIASES:
        return _ALIASES[token]
    split = re.fullmatch(r"([A-Za-zµμΩ]+?)(\d+)", token)
    if split:
        stem, power = split.groups()
        stem = _ALIASES.get(stem, stem)
        return f"{stem}^{power}"
    return token


def normalise_unit(unit: str) -> str:
    """Rewrite engineering spellings into something pint parses correctly.

    >>> normalise_unit("gcm2")
    'g*cm^2'
    >>> normalise_unit("Nm/rad")
    'N*m/rad'
    """
    unit = unit.replace("·", "*").replace("²", "^2").replace("³", "^3")
    # "µNm" and friends: the alias table spells micro as "u"
    unit = unit.replace("µ", "u").replace("μ", "u")
    return _TOKEN.sub(_rewrite_token, unit)


@lru_cache(maxsize=1)
def _registry():
    import pint  # imported on first unit string only: it costs ~0.3 s

    try:
        return pint.UnitRegistry(cache_folder=":auto:")
    except OSError:  # read-only home: fall back to the uncached registry
        return pint.UnitRegistry()


# Coherent SI units (factor exactly 1), the gram, and these with a decimal SI prefix, so products
# and quotients of them need no pint at all: a case written in SI units ("95.1 kg", "203.5 N*s/m",
# "5 mm", "1 ms") loads without importing pint (0.3 s). Every prefixed symbol is checked against
# pint in the tests.
_COHERENT: dict[str, Dimension] = {
    "kg": (1, 0, 0, 0, 0), "m": (0, 1, 0, 0, 0), "s": (0, 0, 1, 0, 0), "A": (0, 0, 0, 1, 0),
    "K": (0, 0, 0, 0, 1), "N": (1, 1, -2, 0, 0), "J": (1, 2, -2, 0, 0), "W": (1, 2, -3, 0, 0),
    "V": (1, 2, -3, -1, 0), "ohm": (1, 2, -3, -2, 0), "H": (1, 2, -2, -2, 0), "Pa": (1, -1, -2, 0, 0),
    "Hz": (0, 0, -1, 0, 0), "rad": (0, 0, 0, 0, 0),
}
_PREFIXES = {"n": -9, "u": -6, "m": -3, "c": -2, "d": -1, "k": 3, "M": 6, "G": 9}
# The angle and time units the bundled cases write ("45 deg", "1800 rpm"), with pint's definitions
# (default_en.txt: degree = pi/180 rad, revolution = 2 pi rad, rpm = revolution/minute, minute =
# 60 s, hour = 60 minute); never prefixed. Without them "45 deg" alone imported pint (0.1-0.3 s,
# and pint imports dask when it is installed) in every command on four of the bundled cases.
_NAMED: dict[str, tuple[float, Dimension]] = {
    "deg": (math.pi / 180.0, (0, 0, 0, 0, 0)), "rev": (2.0 * math.pi, (0, 0, 0, 0, 0)),
    "rpm": (2.0 * math.pi / 60.0, (0, 0, -1, 0, 0)), "min": (60.0, (0, 0, 1, 0, 0)), "h": (3600.0, (0, 0, 1, 0, 0)),
}


def _unprefixed(token: str) -> tuple[int, Dimension] | None:
    """(power of ten, dimension) of a coherent symbol or the gram, else None."""
    if token in _COHERENT:
        return 0, _COHERENT[token]
    return (-3, _COHERENT["kg"]) if token == "g" else None


def _symbol(token: str) -> tuple[int, Dimension] | None:
    """(power of ten, dimension) of one symbol: coherent, the gram, or a prefixed one of these."""
    found = _unprefixed(token)
    if found is None and len(token) > 1 and token[0] in _PREFIXES and token[1:] != "kg":  # no prefix on kg
        base = _unprefixed(token[1:])
        if base is not None:
            found = _PREFIXES[token[0]] + base[0], base[1]
    return found


_SI_EXPRESSION = re.compile(r"^(1/)?[A-Za-z]+(\^-?\d+)?([*/][A-Za-z]+(\^-?\d+)?)*$")


def _si_expression(unit: str) -> tuple[float, Dimension] | None:
    """Factor and dimension of a product/quotient of (prefixed) SI symbols (``N*s/m``, ``mm``,
    ``1/ms``, ``kg*m^2``), of ``deg``, ``rev``, ``rpm``, ``min``, ``h`` (``deg/s``), or of ``%``,
    else None (then pint reads it).

    Left to right as written: ``a/b*c`` is ``(a/b)*c``, which is how pint reads it too. The
    factor is the correctly rounded power of ten, as pint's own arithmetic gives to an ulp.
    """
    text = unit.replace(" ", "").replace("**", "^")
    if text == "%":
        return 0.01, (0, 0, 0, 0, 0)
    if not _SI_EXPRESSION.match(text):
        return None
    total = [0, 0, 0, 0, 0]
    ten = 0
    named = 1.0  # the product of the non-decimal units' factors (deg, rpm, ...)
    for sign, token in re.findall(r"(^1/|[*/]?)([A-Za-z]+(?:\^-?\d+)?)", text):
        symbol, _, power = token.partition("^")
        exponent = int(power) if power else 1
        if sign in ("/", "1/"):
            exponent = -exponent
        if symbol in _NAMED:
            scale, dimension = _NAMED[symbol]
            named *= scale**exponent
        else:
            found = _symbol(symbol)
            if found is None:
                return None
            ten += found[0] * exponent
            dimension = found[1]
        for i, e in enumerate(dimension):
            total[i] += e * exponent
    factor = 1.0 if ten == 0 else float(Fraction(10) ** ten)
    return factor * named, tuple(total)  # type: ignore[return-value]


@lru_cache(maxsize=4096)
def unit_factor(unit: str) -> tuple[float, Dimension]:
    """Scale factor to SI and dimension of a unit expression (``"mm"`` -> ``(0.001, length)``)."""
    unit = unit.strip()
    if unit in ("", "1", "-"):
        return 1.0, DIMENSIONS["dimensionless"]
    known = _si_expression(unit)
    if known is not None:
        return known
    import pint

    text = normalise_unit(unit)
    registry = _registry()
    try:
        quantity = registry.Quantity(1.0, text).to_base_units()
    except (pint.errors.UndefinedUnitError, pint.errors.DefinitionSyntaxError) as exc:
        raise UnitError(f"unknown unit {unit!r} ({exc})") from None
    except Exception as exc:  # pint raises assorted errors for malformed expressions
        raise UnitError(f"cannot read unit {unit!r}: {exc}") from None
    dims = quantity.dimensionality
    unknown = [d for d in dims if d not in _BASE]
    if unknown:
        raise UnitError(f"unit {unit!r} has dimensions mechsim does not use: {', '.join(unknown)}")
    exponents = []
    for base in _BASE:
        exponent = float(dims.get(base, 0))
        if not exponent.is_integer():
            raise UnitError(f"unit {unit!r} has a fractional exponent")
        exponents.append(int(exponent))
    # revolution, degree and radian reduce to a dimensionless magnitude in pint's base units
    return float(quantity.magnitude), tuple(exponents)  # type: ignore[return-value]


def format_dimension(dimension: Dimension) -> str:
    """Human-readable SI unit of a dimension, preferring a named one."""
    for name, dims in DIMENSIONS.items():
        if dims == dimension and name not in ("angle", "angular_velocity", "angular_acceleration"):
            return DISPLAY_UNITS[name]
    parts = [f"{sym}^{exp}" if exp != 1 else sym for sym, exp in zip(_SYMBOLS, dimension) if exp]
    return "*".join(parts) or "1"


def parse_quantity(raw: object, expected: str | Dimension | None = None) -> Quantity:
    """Convert a case-file value to SI.

    Parameters
    ----------
    raw : float, int or str
        A bare number (taken as SI) or ``"<number> <unit>"``.
    expected : str or Dimension, optional
        A key of :data:`DIMENSIONS` or an exponent tuple. A unit of another dimension raises.

    Returns
    -------
    Quantity
        ``value`` in SI base units; ``dimension`` is ``None`` for a bare number.

    Raises
    ------
    UnitError
        Unreadable number or unit, non-finite value, or wrong dimension.
    """
    expected_dims = DIMENSIONS[expected] if isinstance(expected, str) else expected
    if isinstance(raw, bool):
        raise UnitError(f"expected a number, got {raw!r}")
    if isinstance(raw, (int, float)):
        value = float(raw)
        if not math.isfinite(value):
            raise UnitError(f"value must be finite, got {raw!r}")
        return Quantity(value, None)
    if not isinstance(raw, str):
        raise UnitError(f"expected a number or a string such as '5 mm', got {type(raw).__name__}")
    match = _NUMBER.match(raw)
    if not match:
        raise UnitError(f"cannot read {raw!r} as a quantity; write a number and a unit, e.g. '5 mm'")
    number, unit = match.groups()
    value = float(number)
    if not unit:
        return Quantity(value, None)
    factor, dims = unit_factor(unit)
    if expected_dims is not None and dims != expected_dims:
        want = DISPLAY_UNITS.get(expected, format_dimension(expected_dims)) if isinstance(expected, str) else format_dimension(expected_dims)
        raise UnitError(f"{raw!r} has the dimension of {format_dimension(dims)}, expected {want}")
    result = value * factor
    if not math.isfinite(result):
        raise UnitError(f"value must be finite, got {raw!r}")
    return Quantity(result, dims)


def check_dimension(quantity: Quantity, expected: str) -> str | None:
    """Return an error sentence if a parsed quantity's explicit unit does not fit ``expected``."""
    if quantity.dimension is None or quantity.dimension == DIMENSIONS[expected]:
        return None
    return (
        f"has the dimension of {format_dimension(quantity.dimension)}, "
        f"expected {DISPLAY_UNITS[expected]}"
    )
