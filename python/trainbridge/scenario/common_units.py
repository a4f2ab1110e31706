"""The units scenario files use most, without pint.

Parsing ``"300 km/h"`` through pint costs a process about 1–3 s (pint's import, which imports dask
when it is installed, and its registry of several thousand definitions), more than reading and
validating a whole scenario. The units below are looked up in a table instead; any other unit
goes to pint as before. Each entry's factor and dimension are checked against pint's own
(``tests/scenario/test_common_units.py``), so the table can only agree with pint or fail a test.
"""

from __future__ import annotations

import re

# Dimensions in pint's form (base dimension -> exponent), as in trainbridge.scenario.units.
_L, _M, _T = "[length]", "[mass]", "[time]"


def _dim(**exponents: int) -> dict[str, int]:
    names = {"length": _L, "mass": _M, "time": _T}
    return {names[k]: v for k, v in exponents.items() if v}


# unit as written (normalised by _normalise) -> (factor to SI, dimension)
_TABLE: dict[str, tuple[float, dict[str, int]]] = {
    # length, area, second moment of area
    "m": (1.0, _dim(length=1)), "mm": (1e-3, _dim(length=1)), "cm": (1e-2, _dim(length=1)),
    "km": (1e3, _dim(length=1)),
    "m^2": (1.0, _dim(length=2)), "mm^2": (1e-6, _dim(length=2)), "cm^2": (1e-4, _dim(length=2)),
    "m^4": (1.0, _dim(length=4)), "mm^4": (1e-12, _dim(length=4)), "cm^4": (1e-8, _dim(length=4)),
    # time, frequency, speed, acceleration
    "s": (1.0, _dim(time=1)), "ms": (1e-3, _dim(time=1)), "min": (60.0, _dim(time=1)), "h": (3600.0, _dim(time=1)),
    "Hz": (1.0, _dim(time=-1)),
    "m/s": (1.0, _dim(length=1, time=-1)), "km/h": (1000.0 / 3600.0, _dim(length=1, time=-1)),
    "m/s^2": (1.0, _dim(length=1, time=-2)),
    # mass, density, mass per length, rotary inertia (per length)
    "kg": (1.0, _dim(mass=1)), "t": (1e3, _dim(mass=1)), "g": (1e-3, _dim(mass=1)),
    "kg/m^3": (1.0, _dim(mass=1, length=-3)), "t/m^3": (1e3, _dim(mass=1, length=-3)),
    "kg/m": (1.0, _dim(mass=1, length=-1)), "t/m": (1e3, _dim(mass=1, length=-1)),
    "kg m^2/m": (1.0, _dim(mass=1, length=1)), "t m^2/m": (1e3, _dim(mass=1, length=1)),
    "kg m^2": (1.0, _dim(mass=1, length=2)), "t m^2": (1e3, _dim(mass=1, length=2)),
    # force, pressure and moduli
    "N": (1.0, _dim(mass=1, length=1, time=-2)), "kN": (1e3, _dim(mass=1, length=1, time=-2)),
    "MN": (1e6, _dim(mass=1, length=1, time=-2)),
    "Pa": (1.0, _dim(mass=1, length=-1, time=-2)), "kPa": (1e3, _dim(mass=1, length=-1, time=-2)),
    "MPa": (1e6, _dim(mass=1, length=-1, time=-2)), "GPa": (1e9, _dim(mass=1, length=-1, time=-2)),
    "N/m^2": (1.0, _dim(mass=1, length=-1, time=-2)), "kN/m^2": (1e3, _dim(mass=1, length=-1, time=-2)),
    "N/mm^2": (1e6, _dim(mass=1, length=-1, time=-2)),
    # stiffness and damping, translational and rotational
    "N/m": (1.0, _dim(mass=1, time=-2)), "kN/m": (1e3, _dim(mass=1, time=-2)), "MN/m": (1e6, _dim(mass=1, time=-2)),
    "GN/m": (1e9, _dim(mass=1, time=-2)), "N/mm": (1e3, _dim(mass=1, time=-2)), "kN/mm": (1e6, _dim(mass=1, time=-2)),
    "N m/rad": (1.0, _dim(mass=1, length=2, time=-2)), "kN m/rad": (1e3, _dim(mass=1, length=2, time=-2)),
    "MN m/rad": (1e6, _dim(mass=1, length=2, time=-2)),
    "N s/m": (1.0, _dim(mass=1, time=-1)), "kN s/m": (1e3, _dim(mass=1, time=-1)),
    "N m s/rad": (1.0, _dim(mass=1, length=2, time=-1)), "kN m s/rad": (1e3, _dim(mass=1, length=2, time=-1)),
}

_SPACES = re.compile(r"\s+")


def _normalise(unit_text: str) -> str:
    """One spelling per unit: products by single spaces (``·``, ``*`` or blanks), powers by ``^``,
    no blanks around ``/``."""
    text = unit_text.replace("·", " ").replace("**", "^").replace("*", " ").replace("²", "^2").replace("³", "^3")
    text = _SPACES.sub(" ", text).strip()
    return text.replace(" /", "/").replace("/ ", "/")


def lookup(unit_text: str) -> tuple[float, dict[str, int]] | None:
    """(factor to SI, dimension) of a unit in the table, or None (then ask pint)."""
    return _TABLE.get(_normalise(unit_text))


def table() -> dict[str, tuple[float, dict[str, int]]]:
    """A copy of the table (for the test against pint)."""
    return {k: (f, dict(d)) for k, (f, d) in _TABLE.items()}


__all__ = ["lookup", "table"]
