"""Quantities in scenario files: SI numbers, or strings with a unit parsed by pint.

A value such as ``"300 km/h"`` is split into its number and its unit; the unit is parsed by pint
(one registry per process, created on first use: it holds unit definitions only, no state that a
run depends on), its dimension is compared with the dimension the key expects, and the value is
returned in SI. A bare number is taken as SI already (``docs/conventions.md``).
"""

from __future__ import annotations

import math
import re
from functools import lru_cache

from trainbridge.scenario import common_units

# Dimensions as pint reports them (base dimension -> exponent), with the words used in messages.
LENGTH = {"[length]": 1}
AREA = {"[length]": 2}
SECOND_MOMENT = {"[length]": 4}
MASS = {"[mass]": 1}
TIME = {"[time]": 1}
SPEED = {"[length]": 1, "[time]": -1}
ACCELERATION = {"[length]": 1, "[time]": -2}
FREQUENCY = {"[time]": -1}
PRESSURE = {"[mass]": 1, "[length]": -1, "[time]": -2}
DENSITY = {"[mass]": 1, "[length]": -3}
MASS_PER_LENGTH = {"[mass]": 1, "[length]": -1}
INERTIA_PER_LENGTH = {"[mass]": 1, "[length]": 1}  # kg m^2 per m
ROTARY_INERTIA = {"[mass]": 1, "[length]": 2}
FORCE = {"[mass]": 1, "[length]": 1, "[time]": -2}
STIFFNESS = {"[mass]": 1, "[time]": -2}  # N/m
ROTATIONAL_STIFFNESS = {"[mass]": 1, "[length]": 2, "[time]": -2}  # N m / rad
DAMPING = {"[mass]": 1, "[time]": -1}  # N s/m
ROTATIONAL_DAMPING = {"[mass]": 1, "[length]": 2, "[time]": -1}  # N m s / rad
DIMENSIONLESS: dict[str, int] = {}

_NAMES = [
    (LENGTH, "a length", "m"), (AREA, "an area", "m^2"), (SECOND_MOMENT, "a second moment of area", "m^4"),
    (MASS, "a mass", "kg"), (TIME, "a time", "s"), (SPEED, "a speed", "m/s"),
    (ACCELERATION, "an acceleration", "m/s^2"), (FREQUENCY, "a frequency", "Hz"),
    (PRESSURE, "a pressure or elastic modulus", "Pa"), (DENSITY, "a density", "kg/m^3"),
    (MASS_PER_LENGTH, "a mass per length", "kg/m"), (INERTIA_PER_LENGTH, "a rotary inertia per length", "kg m^2/m"),
    (ROTARY_INERTIA, "a rotary inertia (or a moment)", "kg m^2"), (FORCE, "a force", "N"),
    (STIFFNESS, "a stiffness", "N/m"), (ROTATIONAL_STIFFNESS, "a rotational stiffness (or a moment)", "N m/rad"),
    (DAMPING, "a damping coefficient", "N s/m"), (ROTATIONAL_DAMPING, "a rotational damping coefficient", "N m s/rad"),
    (DIMENSIONLESS, "a plain number", "1"),
]

# A number, then a unit made of the characters units are written with. Anything else (pint's
# full expression language: arithmetic, huge powers) is refused before pint sees it.
_QUANTITY = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*([A-Za-zµμΩ°%_/*^·.()\d\s²³-]*)$")
_MAX_LENGTH = 64


def describe(dimension: dict[str, int]) -> str:
    """'a length', 'a speed', … for a dimension, or its base-dimension formula."""
    for dim, name, _ in _NAMES:
        if dim == dimension:
            return name
    parts = [f"{k}^{v}" if v != 1 else k for k, v in sorted(dimension.items())]
    return "a quantity of dimension " + "·".join(parts)


def si_unit(dimension: dict[str, int]) -> str:
    for dim, _, unit in _NAMES:
        if dim == dimension:
            return unit
    return "SI"


@lru_cache(maxsize=1)
def registry():
    import pint

    return pint.UnitRegistry()


def parse_quantity(text: str, dimension: dict[str, int]) -> float:
    """The SI value of ``text`` (e.g. ``"300 km/h"``), which must have ``dimension``.

    Raises ValueError with a message "'<text>' <problem>; expected <what>".
    """
    want = describe(dimension)
    example = si_unit(dimension)
    match = _QUANTITY.match(text) if len(text) <= _MAX_LENGTH else None
    if match is None:
        raise ValueError(f"{text!r} is not a number with a unit; expected {want} such as '1.5 {example}' "
                         f"or a number in {example}")
    magnitude = float(match.group(1))
    unit_text = match.group(2).strip()
    if not unit_text:
        # a number written as a string: accept only for plain numbers, where no unit is implied
        if dimension == DIMENSIONLESS:
            return magnitude
        raise ValueError(f"{text!r} has no unit; expected {want}: a number (in {example}) or a string with "
                         f"a unit such as '{magnitude:g} {example}'")
    known = common_units.lookup(unit_text)  # the usual units without pint's start-up (checked against pint)
    if known is not None:
        if known[1] != dimension:
            raise ValueError(f"{text!r} is {describe(known[1])}; expected {want}")
        # the one km/h conversion (trainbridge._speed)
        if common_units.lookup(unit_text) == common_units.lookup("km/h"):
            from trainbridge._speed import kmh_to_ms

            return _finite(kmh_to_ms(magnitude), text, want)
        return _finite(magnitude * known[0], text, want)
    try:
        units = registry().parse_units(unit_text.replace("·", "*").replace("²", "^2").replace("³", "^3"))
        quantity = registry().Quantity(magnitude, units)
        dims = {k: int(v) if float(v).is_integer() else float(v) for k, v in dict(quantity.dimensionality).items()}
        if dims != dimension:
            raise ValueError(f"{text!r} is {describe(dims)}; expected {want}")
        value = float(quantity.to_base_units().magnitude)
    except ValueError as err:
        if str(err).startswith(repr(text)):
            raise
        raise ValueError(f"{text!r}: unknown unit {unit_text!r}; expected {want} in a unit such as {example}") from None
    except Exception:  # pint's parser raises many kinds on malformed units
        raise ValueError(f"{text!r}: unknown unit {unit_text!r}; expected {want} in a unit such as {example}") from None
    return _finite(value, text, want)


def _finite(value: float, text: str, want: str) -> float:
    if not math.isfinite(value):
        raise ValueError(f"{text!r} is not finite; expected a finite {want[2:] if want.startswith('a ') else want}")
    return value


__all__ = ["describe", "parse_quantity", "registry", "si_unit"]
