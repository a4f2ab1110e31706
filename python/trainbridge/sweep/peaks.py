"""The peaks of one case for the sweep dataset: each index's value and where [m, track abscissa]
and when [s] it occurs, both from the one evaluation of the index registry
(:func:`trainbridge.indices.sweep.peaks_and_places`: the value is :attr:`Evaluation.value
<trainbridge.indices.registry.Evaluation>`, the place and time its ``x`` and ``time``).

The place is that of the value that is stored, which is the governing one of the check: for the
deck deflection the node and time of the span with the largest L/n utilisation (not the largest
deflection over all spans, when the spans differ in length), for the wheelset lateral force the
wheelset of the largest Prud'homme utilisation (not the largest force, when the axle loads
differ), and under EN 14363 processing the place of the processed value. A wheel or car-body
quantity is located at the abscissa of its wheelset (of the vehicle's first wheelset) at that
time. Indices without a time history (Sperling, ISO 2631 rms over the crossing, the dynamic
amplification and enhancement, ratios of peaks) have NaN time; a value of 0 (a record that never
moves) has no place.
"""

from __future__ import annotations

import math


def case_peaks(result) -> dict[str, tuple[float, float, float]]:
    """name -> (value, x [m], time [s]) of every value of :func:`trainbridge.indices.peaks` (the
    ``<name>_limit`` entries have NaN x and time; NaN where the result lacks the input, or where
    the index has no place or time)."""
    from trainbridge.indices.sweep import peaks_and_places

    values, places = peaks_and_places(result)
    out = {}
    for name, value in values.items():
        value = float(value)
        _, x, t = places.get(name, (value, math.nan, math.nan))
        if not (math.isfinite(value) and value != 0.0):  # a zero record has no place
            x, t = math.nan, math.nan
        out[name] = (value, float(x), float(t))
    return out


__all__ = ["case_peaks"]
