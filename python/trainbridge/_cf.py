"""CF conventions for the NetCDF files the package writes: the ``Conventions`` attribute and units
strings that UDUNITS-2 (what CF names) and pint (the package's own unit library) both parse.

Units are written as products of powers with ``^`` (``m s^-2``, ``rad s^-1``, ``N m``; ``1`` for a
dimensionless number): UDUNITS-2 reads that form, and so does pint, which reads CF's shorter
``m s-2`` as "m s minus 2". :func:`cf_unit` turns the spellings of older files and of the index
registry (``m/s2``, ``-``) into that form; :func:`parse_unit` reads either with pint.
"""

from __future__ import annotations

import re

#: The CF version the files follow (global attribute ``Conventions``).
CF_CONVENTIONS = "CF-1.10"

#: Spellings of earlier files and of the index registry -> the form both parsers read.
_SPELLINGS = {"-": "1", "": "1", "m/s": "m s^-1", "m/s2": "m s^-2", "rad/s": "rad s^-1", "rad/s2": "rad s^-2",
              "km/h": "km h^-1", "Nm": "N m", "N·m": "N m"}
#: Coordinates of the sweep datasets and their units.
_COORDINATE_UNITS = {"speed": "m s^-1", "speed_kmh": "km h^-1"}


def cf_unit(text) -> str:
    """The units string of ``text`` that UDUNITS-2 and pint both parse (``"m/s2"`` -> ``"m s^-2"``,
    ``"-"`` -> ``"1"``); a string already of that form is returned unchanged."""
    text = str(text).strip()
    if text in _SPELLINGS:
        return _SPELLINGS[text]
    match = re.fullmatch(r"([A-Za-z]+)/([A-Za-z]+)([23]?)", text)  # e.g. "m/s2", "kN/m"
    if match:
        num, den, power = match.groups()
        return f"{num} {den}^-{power or 1}"
    return text


def parse_unit(text):
    """The pint unit of a units string (either spelling); a ``pint`` error when it does not parse."""
    from trainbridge.scenario.units import registry  # the package's one pint registry

    unit = cf_unit(text)
    return registry().Unit("dimensionless" if unit == "1" else unit)


def annotate(ds):
    """Give an :class:`xarray.Dataset` of the sweep (peaks, envelope) the CF attributes, in place,
    and return it: ``Conventions``; on every numeric variable one ``units`` (from its ``unit``
    attribute, kept for older readers, or the known coordinates; ``1`` for a count or ratio
    without one). String variables (status, governing train) get none: CF units are for numbers."""
    ds.attrs["Conventions"] = CF_CONVENTIONS
    for name, var in ds.variables.items():
        if var.dtype.kind not in "fiu" or "units" in var.attrs:
            continue
        if "unit" in var.attrs:
            var.attrs["units"] = cf_unit(var.attrs["unit"])
        else:
            var.attrs["units"] = _COORDINATE_UNITS.get(str(name), "1")
    return ds


__all__ = ["CF_CONVENTIONS", "annotate", "cf_unit", "parse_unit"]
