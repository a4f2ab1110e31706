"""Structural damping of railway bridges: the EN 1991-2 rule and the damping forms a bridge takes.

EN 1991-2:2003, 6.4.6.3.1:

- Table 6.6, the lower bound of the damping ζ [%] for the dynamic analysis, by bridge type and span
  L [m]:

  ================================== ======================== ==========
  bridge type                        L < 20 m                 L ≥ 20 m
  ================================== ======================== ==========
  steel and composite                0.5 + 0.125 (20 − L)     0.5
  prestressed concrete               1.0 + 0.07 (20 − L)      1.0
  filler beam and reinforced concrete 1.5 + 0.07 (20 − L)     1.5
  ================================== ======================== ==========

- 6.4.6.3.1(3), eq. (6.13): for spans below 30 m the vehicle–bridge interaction (not modelled by
  moving forces) lowers the peak response at resonance; it may be allowed for by adding
  Δζ = (0.0187 L − 0.00064 L²) / (1 − 0.0441 L − 0.0044 L² + 0.000255 L³) [%]. The clause gives
  it for L < 30 m only: at L ≥ 30 m Δζ is 0 here. The formula's numerator changes sign at
  29.22 m, so between there and 30 m it is slightly negative (−0.006 % at most); an additional
  damping cannot remove damping, and Δζ is 0 there too.

Which L: Table 6.6 says "span length". For a chain of simply supported spans this module takes
the span (the longest when they differ: the lowest damping, on the safe side); for a continuous
girder the determinant length L_Φ of EN 1991-2 Table 6.2 case 5.1, k · L_m with L_m the mean span
and k = 1.2, 1.3, 1.4, 1.5 for 2, 3, 4, ≥ 5 spans, but not less than the longest span (again the
lower damping). ``EN1991_2Damping(..., span=L)`` overrides it.

Ratios are fractions (0.02 for 2 %), never percent, in every function of this module.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

from trainbridge.errors import InputError

#: The three rows of EN 1991-2:2003 Table 6.6: (ζ at L ≥ 20 m [%], slope of the L < 20 m line [%/m]).
TABLE_6_6 = {
    "steel_composite": (0.5, 0.125),
    "prestressed_concrete": (1.0, 0.07),
    "reinforced_concrete": (1.5, 0.07),
}
#: Other spellings of the bridge types (the table's own wording included).
_ALIASES = {
    "steel": "steel_composite", "composite": "steel_composite", "steel_and_composite": "steel_composite",
    "steel_composite": "steel_composite",
    "prestressed_concrete": "prestressed_concrete", "prestressed": "prestressed_concrete",
    "reinforced_concrete": "reinforced_concrete", "filler_beam": "reinforced_concrete",
    "filler_beam_and_reinforced_concrete": "reinforced_concrete", "concrete": "reinforced_concrete",
}
BRIDGE_TYPES = tuple(TABLE_6_6)
#: Eq. (6.13) holds for spans below this length [m].
ADDITIONAL_DAMPING_MAX_SPAN = 30.0


def bridge_type_name(bridge_type) -> str:
    """The Table 6.6 row of ``bridge_type`` (aliases accepted, case and separators ignored)."""
    if not isinstance(bridge_type, str):
        raise InputError(f"bridge type: expected one of {BRIDGE_TYPES}, got {bridge_type!r}")
    key = bridge_type.strip().lower().replace("-", "_").replace(" ", "_").replace("&", "and")
    if key not in _ALIASES:
        raise InputError(f"bridge type {bridge_type!r} is not in EN 1991-2 Table 6.6; expected one of "
                         f"{BRIDGE_TYPES} (or steel, composite, prestressed, filler_beam)")
    return _ALIASES[key]


def _span(span, what: str = "span") -> float:
    if not (isinstance(span, numbers.Real) and not isinstance(span, bool) and math.isfinite(span) and span > 0):
        raise InputError(f"EN 1991-2 damping: {what} must be a positive length [m], got {span!r}")
    return float(span)


def lower_bound_damping(bridge_type: str, span: float) -> float:
    """EN 1991-2:2003 Table 6.6: the lower bound of the damping ratio (fraction) of ``bridge_type``
    at span ``span`` [m]."""
    at_20, slope = TABLE_6_6[bridge_type_name(bridge_type)]
    length = _span(span)
    percent = at_20 + slope * (20.0 - length) if length < 20.0 else at_20
    return percent / 100.0


def additional_damping(span: float) -> float:
    """EN 1991-2:2003 6.4.6.3.1(3), eq. (6.13): the additional damping Δζ (fraction) for a span
    ``span`` [m] below 30 m; 0 from 30 m on (the clause covers spans below 30 m only) and where the
    formula turns negative (29.22-30 m)."""
    length = _span(span)
    if length >= ADDITIONAL_DAMPING_MAX_SPAN:
        return 0.0
    percent = (0.0187 * length - 0.00064 * length**2) / (1 - 0.0441 * length - 0.0044 * length**2
                                                          + 0.000255 * length**3)
    return max(percent, 0.0) / 100.0


def en1991_2_damping(bridge_type: str, span: float, additional: bool = False) -> float:
    """The damping ratio (fraction) EN 1991-2 gives a bridge of ``bridge_type`` (a row of Table 6.6:
    ``"steel_composite"``, ``"prestressed_concrete"``, ``"reinforced_concrete"``, or an alias) and
    span ``span`` [m]; ``additional=True`` adds Δζ of eq. (6.13) (spans below 30 m)."""
    if not isinstance(additional, bool):
        raise InputError(f"EN 1991-2 damping: additional must be true or false, got {additional!r}")
    zeta = lower_bound_damping(bridge_type, span)
    return zeta + (additional_damping(span) if additional else 0.0)


def determinant_span(spans, continuous: bool) -> float:
    """The span L [m] this module gives Table 6.6 for a girder of ``spans``: the longest span of a
    chain of simply supported spans; for a continuous girder L_Φ = k L_m of EN 1991-2 Table 6.2
    case 5.1 (k = 1.2, 1.3, 1.4, 1.5 for 2, 3, 4, ≥ 5 spans), not less than the longest span."""
    lengths = [_span(s, "span length") for s in spans]
    if not lengths:
        raise InputError("EN 1991-2 damping: no spans")
    longest = max(lengths)
    if not continuous or len(lengths) == 1:
        return longest
    k = {2: 1.2, 3: 1.3, 4: 1.4}.get(len(lengths), 1.5)
    return max(k * sum(lengths) / len(lengths), longest)


@dataclass(frozen=True)
class EN1991_2Damping:
    """The EN 1991-2 damping rule as a value: ``Bridge.set_modal_damping(EN1991_2Damping(
    "prestressed_concrete", additional=True))`` gives every mode up to the cut-off the ratio of
    :func:`en1991_2_damping` at the bridge's span (:func:`determinant_span`), or at ``span`` [m]
    when given."""

    bridge_type: str
    additional: bool = False
    span: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "bridge_type", bridge_type_name(self.bridge_type))
        if not isinstance(self.additional, bool):
            raise InputError(f"EN 1991-2 damping: additional must be true or false, got {self.additional!r}")
        if self.span is not None:
            object.__setattr__(self, "span", _span(self.span))

    def ratio(self, span: float | None = None) -> float:
        """The ratio (fraction) at ``span`` (the rule's own ``span`` first)."""
        length = self.span if self.span is not None else span
        if length is None:
            raise InputError("EN 1991-2 damping: the span is not known; give EN1991_2Damping(..., span=L)")
        return en1991_2_damping(self.bridge_type, length, self.additional)

    def describe(self, span: float | None = None) -> str:
        length = self.span if self.span is not None else span
        extra = " + Δζ (eq. 6.13)" if self.additional else ""
        at = f", L = {length:g} m" if length is not None else ""
        return f"EN 1991-2 Table 6.6 {self.bridge_type.replace('_', ' ')}{extra}{at}"


@dataclass(frozen=True)
class DampingChoice:
    """A parsed ``damping=`` value: ``kind`` "modal" (``ratio`` a fraction or an
    :class:`EN1991_2Damping`) or "rayleigh" (``ratio`` at the first two vertical modes, or
    ``pairs`` of (frequency [Hz], ratio))."""

    kind: str
    ratio: "float | EN1991_2Damping | None" = None
    pairs: tuple | None = None

    def apply(self, bridge) -> None:
        if self.kind == "modal":
            bridge.set_modal_damping(self.ratio)
        elif self.pairs is not None:
            bridge.set_rayleigh_damping(*self.pairs)
        else:
            bridge.set_rayleigh_damping(ratio=self.ratio)


def _ratio(value, what: str) -> float:
    try:
        ratio = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{what}: expected a damping ratio (fraction, e.g. 0.02), got {value!r}") from None
    if not (math.isfinite(ratio) and 0 <= ratio < 1):
        raise InputError(f"{what}: the damping ratio must lie in [0, 1) (a fraction: 0.02 for 2 %), got {value!r}")
    return ratio


def parse_damping(value, what: str = "damping") -> DampingChoice:
    """A ``damping=`` value of :meth:`trainbridge.Bridge.girder` (and ``from_matrices``):

    - a number ζ, ``"modal:ζ"`` or ``{"modal": ζ}``: ζ in every mode up to the EN cut-off;
    - ``"en1991-2:<type>"`` or ``"en1991-2:<type>+additional"``, or an :class:`EN1991_2Damping`:
      the EN 1991-2 ratio of that type (Table 6.6, + Δζ of eq. 6.13) in every mode up to the cut-off;
    - ``"rayleigh:ζ"``: Rayleigh damping with ζ at the first two vertical modes (the behaviour of
      ``damping=ζ`` before modal damping became the default);
    - two (frequency [Hz], ratio) pairs: Rayleigh damping through them.
    """
    if isinstance(value, DampingChoice):
        return value
    if isinstance(value, EN1991_2Damping):
        return DampingChoice("modal", value)
    if isinstance(value, numbers.Real) and not isinstance(value, bool):
        return DampingChoice("modal", _ratio(value, what))
    if isinstance(value, str):
        head, sep, tail = value.partition(":")
        head = head.strip().lower()
        if sep and head == "modal":
            return DampingChoice("modal", _ratio(tail, what))
        if sep and head == "rayleigh":
            return DampingChoice("rayleigh", _ratio(tail, what))
        if sep and head.replace(" ", "").replace("_", "-") in ("en1991-2", "en1991"):
            kind, plus, extra = tail.partition("+")
            if plus and extra.strip().lower() != "additional":
                raise InputError(f"{what} {value!r}: after '+' only 'additional' (Δζ of EN 1991-2 eq. 6.13)")
            return DampingChoice("modal", EN1991_2Damping(kind.strip(), additional=bool(plus)))
        raise InputError(f"{what}: expected a ratio or two (frequency [Hz], ratio) pairs, got {value!r} (or a "
                         f"text 'modal:0.02', 'rayleigh:0.02', 'en1991-2:prestressed_concrete' (+additional))")
    if isinstance(value, dict) and set(value) == {"modal"}:
        return DampingChoice("modal", _ratio(value["modal"], what))
    if hasattr(value, "__len__") and not isinstance(value, (bytes, dict)) and len(value) == 2:
        return DampingChoice("rayleigh", pairs=tuple(tuple(p) if hasattr(p, "__len__") else p for p in value))
    raise InputError(f"{what}: expected a ratio or two (frequency [Hz], ratio) pairs, got {value!r} (or "
                     f"'modal:ζ', 'rayleigh:ζ', 'en1991-2:<type>', an EN1991_2Damping)")


__all__ = ["ADDITIONAL_DAMPING_MAX_SPAN", "BRIDGE_TYPES", "DampingChoice", "EN1991_2Damping", "TABLE_6_6",
           "additional_damping", "bridge_type_name", "determinant_span", "en1991_2_damping",
           "lower_bound_damping", "parse_damping"]
