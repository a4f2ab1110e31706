"""Load-effect indices: the dynamic enhancement φ'_dyn of each load effect and the EN 1991-2
6.4.6.5(3) comparison of (1 + φ'_dyn + φ''/2) with Φ2 / Φ3 (:mod:`trainbridge.dynamic_factors`).

They read ``Result.load_effects`` (with its quasi-static histories) and the deck description of
the metadata (spans, their first vertical frequencies n0); ``result.metadata["track_maintenance"]``
(``"careful"``, default: Φ2, or ``"standard"``: Φ3) and ``result.metadata["determinant_length"]``
[m] (overrides Lφ) are optional.
"""

from __future__ import annotations

import math

import numpy as np

from trainbridge.errors import InputError

NO_LOAD_EFFECTS = ("the run computed no load effects (give sections: trainbridge.simulate(..., sections=[...]) "
                   "or [output] sections in the scenario)")


def _effects(result, what: str):
    effects = getattr(result, "load_effects", None)
    if effects is None:
        raise InputError(f"{what}: {NO_LOAD_EFFECTS}")
    if effects.static_values is None:
        raise InputError(f"{what}: the load effects have no quasi-static histories")
    return effects


def enhancement(result, component: str) -> tuple[float, str, float]:
    """(largest φ'_dyn of ``component`` over the sections, where, the section's x [m])."""
    effects = _effects(result, f"dynamic_enhancement_{component}")
    k = effects.components.index(component)
    phi = effects.dynamic_enhancement()[:, k]
    if not np.any(np.isfinite(phi)):
        raise InputError(f"dynamic_enhancement_{component}: no section has a static {component.replace('_', ' ')}")
    c = int(np.nanargmax(phi))
    dyn, sta = effects.peaks()[c, k], effects.peaks(static=True)[c, k]
    unit = effects.units.get(component, "")
    where = (f"{effects.sections[c]['label']}: max |dynamic| {dyn:.4g} {unit} / max |static| {sta:.4g} {unit}")
    return float(phi[c]), where, float(effects.sections[c]["x"])


def en1991_rows(result) -> list[dict]:
    """The rows of :func:`trainbridge.dynamic_factors.enhancement_rows` for ``result``."""
    from trainbridge import dynamic_factors as df
    from trainbridge.indices._common import deck_of

    effects = _effects(result, "dynamic_factor")
    deck = deck_of(result)
    spans = list(deck.spans or ())
    metadata = getattr(result, "metadata", None) or {}
    maintenance = metadata.get("track_maintenance", "careful")
    length = metadata.get("determinant_length")
    span_f = None
    if deck.span_frequencies is not None:
        span_f = [row[0] if len(row) else math.nan for row in deck.span_frequencies]
    n0 = None
    if deck.frequencies is not None:
        kinds = list(deck.mode_kinds or ["vertical"] * len(deck.frequencies))
        vertical = [f for f, kind in zip(deck.frequencies, kinds) if kind == "vertical"]
        n0 = vertical[0] if vertical else None
    if span_f is None and n0 is None:
        raise InputError("dynamic_factor: the first vertical frequency n0 is not known (no bridge_info.frequencies)")
    continuous = span_f is None and len(spans) > 1
    return df.enhancement_rows(effects, speed=float(result.speed), spans=spans, span_frequencies=span_f, n0=n0,
                               continuous=continuous, maintenance=maintenance, length=length)


def governing(result) -> dict:
    """The row with the largest (1 + φ'_dyn + φ''/2) / Φ."""
    rows = en1991_rows(result)
    if not rows:
        raise InputError("dynamic_factor: no section has a static load effect")
    return max(rows, key=lambda r: r["factor"] / r["Phi"])


def phi_limit(result) -> float:
    """Φ2 (or Φ3) from the metadata alone (the reference of a sweep): of the determinant length
    given, of a continuous deck's Lφ, or the lowest over simply supported spans (the longest)."""
    from trainbridge import dynamic_factors as df
    from trainbridge.indices._common import deck_of

    deck = deck_of(result)
    metadata = getattr(result, "metadata", None) or {}
    maintenance = metadata.get("track_maintenance", "careful")
    length = metadata.get("determinant_length")
    spans = [abs(b - a) for a, b in (deck.spans or ())]
    if length is not None:
        return df.phi(float(length), maintenance)
    if not spans:
        raise InputError("dynamic_factor: the spans are not known")
    if deck.span_frequencies is None and len(spans) > 1:
        return df.phi(df.determinant_length(spans, continuous=True), maintenance)
    return min(df.phi(s, maintenance) for s in spans)
