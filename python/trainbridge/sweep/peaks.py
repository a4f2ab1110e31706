"""The peaks of one case for the sweep dataset: each index's value (by
:func:`trainbridge.indices.peaks`, the one definition of the indices) and where [m, track abscissa]
and when [s] it occurs.

Where and when are read at the extreme of the same array the index reduces (the deck records at
the deck nodes, the wheel forces under each wheelset while it is on the bridge, the car-body
accelerations of each vehicle); they are kept only when that extreme reproduces the index value
(relative 1e-12, i.e. the same sample up to rounding), so that a location is never that of another
quantity. Indices without a time history (Sperling, ISO 2631 rms over the crossing) have NaN time;
the location of a wheel or car-body quantity is the abscissa of its wheelset (of the vehicle's
first wheelset) at that time.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from trainbridge.errors import InputError

#: Agreement between the extreme located here and the index value for the location to be kept.
#: Both reduce the same array, so they agree to rounding (the max of |a| vs the max of a >= 0).
LOCATE_RTOL = 1e-12


def case_peaks(result) -> dict[str, tuple[float, float, float]]:
    """name -> (value, x [m], time [s]) of every index of :func:`trainbridge.indices.peaks`
    (NaN where the result lacks the input, or where the location is not known)."""
    from trainbridge.indices import peaks

    values = peaks(result)
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "All-NaN slice", RuntimeWarning)  # a wheel off the bridge throughout
        where = _locations(result, {n for n, v in values.items() if math.isfinite(v) and v != 0.0})
    out = {}
    for name, value in values.items():
        value = float(value)
        x, t, found = where.get(name, (math.nan, math.nan, math.nan))
        if not (math.isfinite(value) and value != 0.0 and math.isfinite(found)  # a zero record has no place
                and abs(found - value) <= LOCATE_RTOL * abs(value)):
            x, t = math.nan, math.nan
        out[name] = (value, float(x), float(t))
    return out


def _locations(result, wanted) -> dict[str, tuple[float, float, float]]:
    """name -> (x, time, value found) at the extreme of the array the index reduces, for the
    names in ``wanted`` (the others are not evaluated: an index the model cannot give costs
    nothing)."""
    from trainbridge.indices import comfort, deck, safety
    from trainbridge.indices._common import deck_of

    time = np.asarray(result.time, dtype=float)
    out: dict[str, tuple[float, float, float]] = {}

    def attempt(name, func):
        if name not in wanted:
            return
        try:
            located = func()
        except (InputError, ValueError, IndexError):
            return
        if located is not None:
            out[name] = located

    def deck_x():
        d = deck_of(result)
        return np.asarray(d.x, dtype=float)[d.recorded(result.record_nodes)]  # in the order of the deck columns

    def at_nodes(values):  # (n_samples, n_deck) -> at its extreme
        values = np.asarray(values, dtype=float)
        if not values.size or not np.isfinite(values).any():
            return None
        k, m = np.unravel_index(int(np.nanargmax(values)), values.shape)
        return float(deck_x()[m]), float(time[k]), float(values[k, m])

    attempt("deck_acceleration", lambda: at_nodes(np.abs(deck.deck_acceleration(result))))
    attempt("deck_displacement", lambda: at_nodes(deck.deck_displacement(result)))

    def twist():
        values, starts = deck.deck_twist(result)
        values = np.abs(values)
        if not values.size or not np.isfinite(values).any():
            return None
        k, m = np.unravel_index(int(np.nanargmax(values)), values.shape)
        return float(starts[m]), float(time[k]), float(values[k, m])

    attempt("deck_twist", twist)

    def amplification():
        entries = deck.dynamic_amplification(result)
        best = max(entries, key=lambda e: e["amplification"])
        spans = deck_of(result).spans or ()
        span = int(best["span"])
        x = 0.5 * sum(spans[span]) if 0 <= span < len(spans) else math.nan  # the span's mid-point
        return x, math.nan, float(best["amplification"])

    attempt("dynamic_amplification", amplification)

    position = np.asarray(result.wheelset_position, dtype=float)

    def at_wheelsets(values):  # (n_samples, n_wheelsets[, 2]) -> at its extreme
        values = np.asarray(values, dtype=float)
        if values.ndim == 3:
            values = np.nanmax(values, axis=2) if np.isfinite(values).any() else values[..., 0]
        if not values.size or not np.isfinite(values).any():
            return None
        k, w = np.unravel_index(int(np.nanargmax(values)), values.shape)
        return float(position[k, w]), float(time[k]), float(values[k, w])

    attempt("derailment_factor", lambda: at_wheelsets(safety.derailment_factor(result)))
    attempt("wheel_unloading", lambda: at_wheelsets(safety.wheel_unloading(result)))
    attempt("wheelset_lateral_force", lambda: at_wheelsets(np.abs(safety.wheelset_lateral_force(result))))
    attempt("prudhomme_utilisation", lambda: at_wheelsets(safety.prudhomme_utilisation(result)))

    vehicle_of = np.asarray(result.wheelset_vehicle)

    def per_vehicle(arrays):  # list per vehicle of (n_samples[, ...]) or None -> at the extreme
        best = None
        for v, a in enumerate(arrays):
            if a is None:
                continue
            a = np.abs(np.asarray(a, dtype=float))
            if a.ndim > 1:
                flat = a.reshape(a.shape[0], -1)
                a = np.nanmax(flat, axis=1) if np.isfinite(a).any() else flat[:, 0]
            if not a.size or not np.isfinite(a).any():
                continue
            k = int(np.nanargmax(a))
            if best is None or a[k] > best[2]:
                first = np.flatnonzero(vehicle_of == v)
                x = float(position[k, first[0]]) if first.size and a.shape[0] == position.shape[0] else math.nan
                best = (x, float(time[k]) if a.shape[0] == time.shape[0] else math.nan, float(a[k]))
        return best

    for direction in ("vertical", "lateral"):
        attempt(f"car_body_acceleration_{direction}",
                lambda d=direction: per_vehicle(comfort.car_body_acceleration(result, d)))
    return out


__all__ = ["LOCATE_RTOL", "case_peaks"]
