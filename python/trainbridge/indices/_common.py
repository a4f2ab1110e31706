"""Helpers shared by the index modules: evaluation windows, zero-phase filtering, sliding means
and the metadata a run stores in ``Result.metadata`` (``bridge_info``: the deck description of
:class:`trainbridge.deck.DeckDescription`; ``train_info``; ``checks``)."""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from trainbridge.deck import DeckDescription
from trainbridge.errors import InputError

G = 9.81  # m/s², as in docs/conventions.md


def deck_of(result, deck: DeckDescription | None = None) -> DeckDescription:
    """The deck of ``result``: ``deck`` when given (e.g. a bridge subsystem's own
    :class:`~trainbridge.deck.DeckDescription`), else the one its metadata stores
    (``DeckDescription.from_metadata`` with the result's record nodes; InputError naming the key
    of anything malformed)."""
    if deck is not None:
        if not isinstance(deck, DeckDescription):
            raise InputError(f"deck: expected a trainbridge.deck.DeckDescription, got {type(deck).__name__}")
        return deck
    return DeckDescription.from_metadata(getattr(result, "metadata", None),
                                         list(getattr(result, "record_nodes", None) or []))


def store_deck_description(result, subsystem) -> None:
    """Store the deck description of the bridge ``subsystem`` a run used in
    ``result.metadata["bridge_info"]`` (for its record nodes), so that a result made through the
    Python API is checked as fully as a scenario's: spans, node positions, frequencies. Left as it
    is when the metadata has one already, or when the subsystem cannot describe its deck (the
    checks then say what is missing)."""
    metadata = result.metadata if isinstance(result.metadata, dict) else None
    if metadata is None or metadata.get("bridge_info"):
        return
    describe = getattr(subsystem, "deck", None)
    try:
        description = describe() if describe is not None else None
    except InputError:
        return
    if isinstance(description, DeckDescription):
        metadata["bridge_info"] = description.to_metadata(list(result.record_nodes or []))


def train_info(result) -> dict[str, Any]:
    info = (result.metadata or {}).get("train_info") or {}
    if not isinstance(info, dict):
        raise InputError(f"result metadata: train_info must be a dict, got {type(info).__name__}")
    return info


def spans(result, deck: DeckDescription | None = None) -> list[tuple[float, float]]:
    """Deck spans [(x_start, x_end), ...] along the track abscissa from the metadata ([] if unknown)."""
    return list(deck_of(result, deck).spans or ())


def bridge_extent(result, deck: DeckDescription | None = None) -> tuple[float, float] | None:
    """(first span start, last span end) or None when the metadata does not give the spans."""
    s = spans(result, deck)
    if not s:
        return None
    return min(a for a, _ in s), max(b for _, b in s)


def wheelset_window(result, window="bridge") -> tuple[np.ndarray, str]:
    """Mask (n_samples, n_wheelsets) of the samples to evaluate, and a description of it.

    ``window``: ``"bridge"`` (default: while the wheelset is on the deck, from the metadata
    spans; the whole run when they are unknown, said in the description), ``"all"`` (the whole
    run), or ``(x_start, x_end)`` on the track abscissa.
    """
    position = np.asarray(result.wheelset_position, dtype=float)
    if isinstance(window, str):
        if window == "all":
            return np.ones(position.shape, bool), "whole run"
        if window != "bridge":
            raise InputError(f"window: expected 'bridge', 'all' or (x_start, x_end), got {window!r}")
        extent = bridge_extent(result)
        if extent is None:
            return np.ones(position.shape, bool), "whole run (the result does not give the bridge's spans)"
        x0, x1 = extent
        return (position >= x0) & (position <= x1), f"on the bridge (x in [{x0:g}, {x1:g}] m)"
    try:
        x0, x1 = (float(v) for v in window)
    except (TypeError, ValueError):
        raise InputError(f"window: expected 'bridge', 'all' or (x_start, x_end), got {window!r}") from None
    if not x1 > x0:
        raise InputError(f"window: expected x_end > x_start, got {window!r}")
    return (position >= x0) & (position <= x1), f"x in [{x0:g}, {x1:g}] m"


def vehicle_window(result, vehicle: int, window="bridge") -> tuple[np.ndarray, str]:
    """Samples (n_samples,) during which any wheelset of ``vehicle`` is inside the window."""
    mask, text = wheelset_window(result, window)
    own = np.asarray(result.wheelset_vehicle) == vehicle
    if not own.any():
        return np.ones(mask.shape[0], bool), "whole run (vehicle has no wheelset)"
    return mask[:, own].any(axis=1), text


def zero_phase_lowpass(signal, dt: float, cutoff: float, order: int = 4, axis: int = 0) -> np.ndarray:
    """Butterworth low-pass run forward and backward (``scipy.signal.sosfiltfilt``).

    Zero phase, so a peak keeps its time; the magnitude is the square of the single pass, and the
    single pass's corner is placed so that the **combined** gain is 1/√2 (half power) at
    ``cutoff``: ``f_design = cutoff · (√2 − 1)^(−1/(2·order))`` (1.116 × cutoff for order 4).
    Frequencies at or above Nyquist: returned unfiltered (nothing to remove).
    """
    x = np.asarray(signal, dtype=float)
    if not (math.isfinite(cutoff) and cutoff > 0):
        raise InputError(f"low-pass cut-off must be a positive frequency [Hz], got {cutoff!r}")
    nyquist = 0.5 / dt
    design = cutoff * (math.sqrt(2.0) - 1.0) ** (-1.0 / (2 * order))
    if design >= 0.99 * nyquist:
        return x.copy()
    import scipy.signal  # here, not at import: scipy.signal costs start-up

    sos = scipy.signal.butter(order, design, btype="low", fs=1.0 / dt, output="sos")
    n = x.shape[axis]
    padlen = min(3 * (2 * len(sos) + 1), n - 1)  # sosfiltfilt's default, shortened for short records
    if padlen < 1:
        return x.copy()
    return scipy.signal.sosfiltfilt(sos, x, axis=axis, padlen=padlen)


#: The deck-acceleration filter (EN 1990 A2.4.4.2.1: the modes up to the cut-off f_c count).
#: Pass band [0, f_c]: gain (forward and backward combined) in [1 - 1e-3, 1], falling monotonically,
#: so every mode up to the cut-off passes at full amplitude within 0.1 %; stop band from 1.5 f_c:
#: gain <= 1e-3 (-60 dB); transition (f_c, 1.5 f_c). See docs/conventions.md,
#: "Deck-acceleration filter", for the measurements behind the choice.
DECK_FILTER_PASS_RIPPLE = 1e-3
DECK_FILTER_STOP_RATIO = 1.5
DECK_FILTER_STOP_GAIN = 1e-3


@functools.lru_cache(maxsize=256)
def _deck_filter_design(cutoff: float, dt: float):
    import scipy.signal  # here, not at import: scipy.signal costs start-up; the design is cached

    fs = 1.0 / dt
    # forward and backward square the single pass: its droop and attenuation are half the dB
    droop_db = -10.0 * math.log10(1.0 - DECK_FILTER_PASS_RIPPLE)
    stop_db = -10.0 * math.log10(DECK_FILTER_STOP_GAIN)
    order, stop_edge = scipy.signal.cheb2ord(cutoff, DECK_FILTER_STOP_RATIO * cutoff, droop_db, stop_db, fs=fs)
    sos = scipy.signal.cheby2(order, stop_db, stop_edge, btype="low", fs=fs, output="sos")
    return sos, scipy.signal.sosfilt_zi(sos), max(1, int(math.ceil(fs / cutoff)))


def deck_filter_design(cutoff: float, dt: float):
    """``(sos, zi, padlen)`` of the deck-acceleration filter at ``cutoff`` [Hz] for samples ``dt``
    [s] apart, or None where it leaves the record unchanged.

    A Chebyshev type II (inverse Chebyshev) low-pass: maximally flat and monotone in the pass band,
    equiripple in the stop band, of the lowest order whose gain run forward and backward stays
    within :data:`DECK_FILTER_PASS_RIPPLE` of 1 up to the cut-off and below
    :data:`DECK_FILTER_STOP_GAIN` from :data:`DECK_FILTER_STOP_RATIO` × the cut-off
    (``scipy.signal.cheb2ord``/``cheby2``: order 7-8, four second-order sections, at the usual
    ratios of cut-off to sampling rate), with the sections' steady-state initial conditions
    (``sosfilt_zi``); ``padlen`` one period of the cut-off, the length of the odd extension at
    each end. Cached per (cutoff, dt): the design costs ``import scipy.signal`` and a few ms, a
    sweep asks for the same one many times. None when the stop band does not begin below Nyquist
    (fewer than 3 samples per period of the cut-off): every frequency the record holds is then in
    the pass or the transition band.
    """
    cutoff, dt = float(cutoff), float(dt)
    if not (math.isfinite(cutoff) and cutoff > 0):
        raise InputError(f"deck-acceleration filter: cut-off must be a positive frequency [Hz], got {cutoff!r}")
    if not (math.isfinite(dt) and dt > 0):
        raise InputError(f"deck-acceleration filter: dt must be a positive time step [s], got {dt!r}")
    if DECK_FILTER_STOP_RATIO * cutoff >= 0.5 / dt:
        return None
    sos, zi, padlen = _deck_filter_design(cutoff, dt)
    return sos.copy(), zi.copy(), padlen  # copies: the cached design stays as designed


def deck_acceleration_lowpass(signal, dt: float, cutoff: float, axis: int = 0) -> np.ndarray:
    """The deck-acceleration filter (:func:`deck_filter_design`) run forward and backward along
    ``axis`` (``scipy.signal.sosfiltfilt``, odd extension of ``padlen`` samples, shortened for short
    records): zero phase, so a peak keeps its time; every frequency up to ``cutoff`` passes within
    0.1 %, those from 1.5 × ``cutoff`` at most at 1e-3. The modal kernel
    (:mod:`trainbridge.moving_force`) applies the same sections in C++."""
    x = np.asarray(signal, dtype=float)
    design = deck_filter_design(cutoff, dt)
    n = x.shape[axis] if x.ndim else 0
    if design is None or n < 2:
        return x.copy()
    import scipy.signal

    sos, _, padlen = design
    return scipy.signal.sosfiltfilt(sos, x, axis=axis, padlen=min(padlen, n - 1))


def sliding_mean(signal, samples: int, axis: int = 0) -> np.ndarray:
    """Centred running mean over ``samples`` (made odd) samples; the ends use the shorter window
    that fits (no padding values are invented)."""
    x = np.asarray(signal, dtype=float)
    n = max(1, int(samples))
    if n % 2 == 0:
        n += 1
    if n == 1:
        return x.copy()
    half = n // 2
    x = np.moveaxis(x, axis, 0)
    c = np.concatenate([np.zeros((1,) + x.shape[1:]), np.cumsum(x, axis=0)])
    idx = np.arange(x.shape[0])
    lo = np.clip(idx - half, 0, x.shape[0])
    hi = np.clip(idx + half + 1, 0, x.shape[0])
    shape = (-1,) + (1,) * (x.ndim - 1)
    out = (c[hi] - c[lo]) / (hi - lo).reshape(shape)
    return np.moveaxis(out, 0, axis)


def masked(values: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """``values`` with NaN where ``mask`` (broadcast on the leading axes) is False."""
    out = np.array(values, dtype=float, copy=True)
    m = mask.reshape(mask.shape + (1,) * (out.ndim - mask.ndim))
    return np.where(m, out, np.nan)


def nanmax_where(values: np.ndarray) -> tuple[float, tuple[int, ...] | None]:
    """Maximum ignoring NaN and its index; (nan, None) when nothing is finite."""
    v = np.asarray(values, dtype=float)
    if v.size == 0 or not np.any(~np.isnan(v)):
        return math.nan, None
    flat = int(np.nanargmax(v))
    return float(v.flat[flat]), tuple(int(i) for i in np.unravel_index(flat, v.shape))
