"""Unit strings to SI, engineering spellings, dimension checks."""

import math

import pytest

from mechsim.units import UnitError, normalise_unit, parse_quantity


@pytest.mark.parametrize(
    "text, dimension, si",
    [
        ("5 mm", "length", 0.005),
        ("52 mN*m/A", "torque_constant", 0.052),
        ("26 mV*s/rad", "torque_constant", 0.026),
        ("3000 rpm", "angular_velocity", 3000 * 2 * math.pi / 60),
        ("43.7 g*cm^2", "inertia", 43.7e-7),
        ("43.7 gcm2", "inertia", 43.7e-7),
        ("1.9 Nm", "torque", 1.9),
        ("190 Ncm", "torque", 1.9),
        ("40 mNm", "torque", 0.04),
        ("0.25 mH", "inductance", 0.25e-3),
        ("120 mOhm", "resistance", 0.12),
        ("90 deg", "angle", math.pi / 2),
        ("5 mm/rev", "length", 0.005 / (2 * math.pi)),
        ("1e-6 kg*m^2", "inertia", 1e-6),
        ("2.0e7 N/m", "linear_stiffness", 2e7),
        ("1.5e3 N*m/rad", "torsional_stiffness", 1.5e3),
    ],
)
def test_engineering_units_to_si(text, dimension, si):
    quantity = parse_quantity(text, dimension)
    assert quantity.value == pytest.approx(si, rel=1e-12)


def test_bare_number_is_si_without_dimension():
    q = parse_quantity(2.5, "mass")
    assert (q.value, q.dimension) == (2.5, None)


def test_wrong_dimension_names_both():
    with pytest.raises(UnitError, match=r"dimension of m.*expected kg"):
        parse_quantity("5 mm", "mass")


def test_unknown_unit():
    with pytest.raises(UnitError, match="unknown unit"):
        parse_quantity("5 furlongz", "length")


def test_not_a_quantity():
    with pytest.raises(UnitError):
        parse_quantity("heavy", "mass")
    with pytest.raises(UnitError):
        parse_quantity(True, "mass")


def test_nm_is_newton_metre_not_nonsense():
    assert normalise_unit("Nm") == "N*m"
    assert normalise_unit("kgm2") == "kg*m^2"


def _pint_factor(unit: str):
    """pint's own reading (the registry mechsim uses), as (factor, exponents of kg, m, s, A, K)."""
    from mechsim.units import _registry

    quantity = _registry().Quantity(1.0, unit).to_base_units()
    dims = quantity.dimensionality
    return quantity.magnitude, tuple(int(dims.get(b, 0)) for b in ("[mass]", "[length]", "[time]", "[current]", "[temperature]"))


def test_prefixed_si_symbols_read_without_pint_agree_with_pint():
    """The pint-free reading of every prefixed SI symbol, of deg, rev, rpm, min and h (and a few
    expressions of them) gives pint's factor to 1e-15 and pint's dimension; a case in such units
    does not import pint."""
    from mechsim.units import _COHERENT, _PREFIXES, _si_expression

    symbols = [prefix + symbol for prefix in _PREFIXES for symbol in [*_COHERENT, "g"] if symbol != "kg"]
    expressions = ["%", "1/s", "1/ms", "N*s/m", "mN*m/A", "g*cm^2", "mm^2", "N/mm", "kN*m/rad", "uV*s/rad", "m/s^2",
                   "deg", "rev", "rpm", "min", "h", "deg/s", "deg/s^2", "N*m/deg", "rev/min", "mm/rev", "1/min", "km/h"]
    checked = 0
    for unit in symbols + expressions:
        fast = _si_expression(unit)
        assert fast is not None, unit
        if unit == "%":
            assert fast == (0.01, (0, 0, 0, 0, 0))
            continue
        factor, dimension = _pint_factor(normalise_unit(unit))  # mechsim's spellings (rev) as pint reads them
        assert fast[1] == dimension, unit
        assert abs(fast[0] - factor) <= 1e-15 * abs(factor), (unit, fast[0], factor)
        checked += 1
    assert checked == len(symbols) + len(expressions) - 1
    # spellings pint must read (aliases, non-SI units, brackets) are not taken by the fast path
    for unit in ("Nm", "mNm", "V/(m/s)", "mm2", "kgm", "mdeg", "krpm", "hr", "degC", "turn"):
        assert _si_expression(unit) is None, unit


def test_si_case_loads_without_pint():
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    code = ("import sys; from mechsim import load_case; load_case('cases/emps.yaml'); load_case('cases/sicomat_5m4s_axis.yaml'); "
            "print('pint' in sys.modules)")  # the axis case writes its phase margins in deg
    out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
