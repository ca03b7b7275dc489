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
