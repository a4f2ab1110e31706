"""Quantities with units in scenario files (pint), against conversion factors by hand."""

import pytest

from trainbridge.scenario import units as u
from tolerances import ROUND_OFF


@pytest.mark.parametrize("text, dimension, si", [
    ("300 km/h", u.SPEED, 300 / 3.6),
    ("34.5 GPa", u.PRESSURE, 34.5e9),
    ("12 t/m", u.MASS_PER_LENGTH, 12_000.0),
    ("1 ms", u.TIME, 1e-3),
    ("10.947 m^4", u.SECOND_MOMENT, 10.947),
    ("2500 kg/m³", u.DENSITY, 2500.0),
    ("1595 kN/m", u.STIFFNESS, 1.595e6),
    ("3.5 m/s^2", u.ACCELERATION, 3.5),
    ("2 kN·m/rad", u.ROTATIONAL_STIFFNESS, 2000.0),
    ("-2.5 mm", u.LENGTH, -2.5e-3),
    (".5 Hz", u.FREQUENCY, 0.5),
    ("1.2", u.DIMENSIONLESS, 1.2),
])
def test_conversions(text, dimension, si):
    """1 km/h = 1/3.6 m/s, 1 t = 1000 kg, 1 GPa = 1e9 Pa, 1 kN = 1e3 N (SI definitions)."""
    assert u.parse_quantity(text, dimension) == pytest.approx(si, rel=ROUND_OFF)


@pytest.mark.parametrize("text, message", [
    ("32 kg", "'32 kg' is a mass; expected a length"),
    ("32 m/s", "is a speed; expected a length"),
    ("32", "has no unit; expected a length"),
    ("32 furlongz", "unknown unit 'furlongz'"),
    ("thirty m", "is not a number with a unit"),
    ("2**1000 m", "unknown unit"),  # the number is read by float(), never by pint's arithmetic
    ("1e999 m", "is not finite"),
    ("m", "is not a number with a unit"),
    ("1 " + "m" * 80, "is not a number with a unit"),  # overlong strings are refused unparsed
])
def test_bad_quantities_say_what_was_expected(text, message):
    with pytest.raises(ValueError) as info:
        u.parse_quantity(text, u.LENGTH)
    assert message in str(info.value)
