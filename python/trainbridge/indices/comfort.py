"""Ride-comfort indices from the car-body floor accelerations of a :class:`trainbridge.Result`.

``VehicleHistory.floor_accelerations`` is ``(n_samples, k, 2)``: per floor point the **lateral**
(channel 0, + left) and **vertical** (channel 1, + up) acceleration [m/s²] (trainbridge.vehicle,
VehicleResponse; floor points are ``VehicleHistory.floor_points``, x forward of the car-body CG,
y left). Indices per vehicle come as lists over the vehicles, ``None`` for a vehicle without floor
points.

References (the published standards; the formulas and constants as used here):

- Sperling ride index Wz (Sperling; GB 5599-85 form ``W = 7.08 (A³ F(f)/f)^0.1`` with A in g,
  equivalently ``0.896 (a³ F(f)/f)^0.1`` with a in cm/s², used here), band form
  ``W = (Σ W_i¹⁰)^(1/10)``.
- ISO 2631-1:1997 frequency weightings W_k (vertical) and W_d (horizontal), EN 12299:2009 W_b
  (vertical, railway), as products of the analogue filters of ISO 2631-1 Annex A.
- EN 1990:2002 Annex A2, A2.4.4.3: car-body vertical acceleration b_v levels of comfort 1.0
  (very good), 1.3 (good), 2.0 m/s² (acceptable); TB 10621-2014: car-body vertical 1.3 m/s²,
  lateral 1.0 m/s².
"""

from __future__ import annotations

import math

import numpy as np

from trainbridge.errors import InputError
from trainbridge.indices._common import vehicle_window, zero_phase_lowpass

DIRECTIONS = {"lateral": 0, "vertical": 1}

#: EN 1990 A2.4.4.3 (Table A2.9): car-body vertical acceleration b_v per level of comfort [m/s²].
EN1990_COMFORT_LEVELS = (("very good", 1.0), ("good", 1.3), ("acceptable", 2.0))

#: Sperling grades for passenger cars (GB 5599-85, used by TB 10621): upper bounds of W.
SPERLING_GRADES_PASSENGER = (("excellent", 2.5), ("good", 2.75), ("acceptable", 3.0))
#: Sperling grades for locomotives (GB 5599-85).
SPERLING_GRADES_LOCOMOTIVE = (("excellent", 2.75), ("good", 3.10), ("acceptable", 3.45))

#: Frequency band [Hz] over which the Sperling index is summed by default. The weighting F(f) is
#: defined from 0.5 Hz; the upper end (40 Hz) covers the car-body and bogie frequencies (above
#: 26 Hz F = 1 in both directions, so content there counts fully).
SPERLING_BAND = (0.5, 40.0)

# ISO 2631-1:1997 Annex A (Table A.2) / EN 12299:2009 filter parameters:
# (f3, f4, Q4, f5, Q5, f6, Q6, gain); f5 = None: no upward step.
_WEIGHTINGS = {
    "Wk": (12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0),
    "Wd": (2.0, 2.0, 0.63, None, None, None, None, 1.0),
    "Wb": (16.0, 16.0, 0.63, 2.5, 0.8, 4.0, 0.8, 1.024),
}
_BAND_LIMITING = (0.4, 100.0)  # high-pass f1 and low-pass f2 [Hz], Q1 = Q2 = 1/√2


def _check_direction(direction: str) -> int:
    if direction not in DIRECTIONS:
        raise InputError(f"direction: expected 'vertical' or 'lateral', got {direction!r}")
    return DIRECTIONS[direction]


def _signal(acceleration, dt: float, what: str) -> np.ndarray:
    x = np.asarray(acceleration, dtype=float)
    if x.ndim != 1 or x.size < 4:
        raise InputError(f"{what}: expected a 1-D acceleration history of at least 4 samples, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise InputError(f"{what}: the acceleration history has non-finite values")
    if not (math.isfinite(dt) and dt > 0):
        raise InputError(f"{what}: time step dt must be > 0, got {dt!r}")
    return x


def _per_vehicle(result, direction: str, window, evaluate) -> list:
    """``evaluate(a, mask)`` per vehicle on its floor accelerations in ``direction``
    ((n_samples, k)) and its window mask (n_samples,); None for a vehicle without floor points."""
    channel = _check_direction(direction)
    out = []
    for k, vh in enumerate(result.vehicles):
        if vh.floor_accelerations is None or np.size(vh.floor_accelerations) == 0:
            out.append(None)
            continue
        mask, _ = vehicle_window(result, k, window)
        out.append(evaluate(np.asarray(vh.floor_accelerations, dtype=float)[:, :, channel], mask))
    return out


# ---------------------------------------------------------------------- car-body accelerations
def car_body_acceleration(result, direction: str = "vertical", window="bridge",
                          lowpass: float | None = None) -> list[np.ndarray | None]:
    """Car-body floor acceleration [m/s²] per vehicle, ``(n_samples, k)`` with NaN outside the
    vehicle's window (default: while any of its wheelsets is on the bridge; ``"all"``: whole run).

    ``lowpass`` [Hz]: zero-phase Butterworth filtering first (half power at the cut-off). Neither
    EN 1990 A2.4.4.3 nor TB 10621-2014 prescribes a filter, so
    the default is none: the peaks include all the content the model resolves.
    """
    def evaluate(a, mask):
        if lowpass is not None:
            a = zero_phase_lowpass(a, result.dt, float(lowpass), axis=0)
        return np.where(mask[:, None], a, np.nan)

    return _per_vehicle(result, direction, window, evaluate)


def en1990_comfort_level(vertical_acceleration: float) -> str:
    """EN 1990 A2.4.4.3 level of comfort of a peak car-body vertical acceleration b_v [m/s²]:
    'very good' (<= 1.0), 'good' (<= 1.3), 'acceptable' (<= 2.0), else 'not acceptable'."""
    for name, limit in EN1990_COMFORT_LEVELS:
        if abs(vertical_acceleration) <= limit:
            return name
    return "not acceptable"


# ---------------------------------------------------------------------- Sperling
def sperling_weighting(frequency, direction: str = "vertical") -> np.ndarray:
    """Sperling frequency-weighting factor F(f) (Sperling; the GB 5599-85 table).

    Vertical: 0.325 f² (0.5–5.9 Hz), 400/f² (5.9–20 Hz), 1 (> 20 Hz); lateral: 0.8 f² (0.5–5.4 Hz),
    650/f² (5.4–26 Hz), 1 (> 26 Hz). Below 0.5 Hz the weighting is not defined: NaN.
    """
    _check_direction(direction)
    f = np.asarray(frequency, dtype=float)
    if direction == "vertical":
        knee, low, high, top = 5.9, 0.325, 400.0, 20.0
    else:
        knee, low, high, top = 5.4, 0.8, 650.0, 26.0
    with np.errstate(divide="ignore"):
        value = np.where(f <= knee, low * f**2, np.where(f <= top, high / f**2, 1.0))
    return np.where(f < 0.5, np.nan, value)


def sperling_harmonic(amplitude, frequency, direction: str = "vertical"):
    """Sperling index of one harmonic of acceleration amplitude ``amplitude`` [m/s²] at
    ``frequency`` [Hz]: ``W = 0.896 (a³ F(f)/f)^(1/10)`` with a in cm/s² (Sperling; GB 5599-85)."""
    a_cm = 100.0 * np.abs(np.asarray(amplitude, dtype=float))
    f = np.asarray(frequency, dtype=float)
    return 0.896 * (a_cm**3 * sperling_weighting(f, direction) / f) ** 0.1


def sperling_index(acceleration, dt: float, direction: str = "vertical", band=SPERLING_BAND) -> float:
    """Sperling ride index Wz of an acceleration history [m/s²] sampled at ``dt`` [s], in the band
    form ``W = (Σ_i W_i¹⁰)^(1/10) = 0.896 (Σ_i a_i³ F(f_i)/f_i)^(1/10)`` (a in cm/s²).

    How the bands i are formed (the standard does not fix it): the mean-removed record is
    Hann-windowed and Fourier transformed; the one-sided power spectrum, normalised so that it
    sums to the mean square (Parseval with the window's power), is split into bands at its local
    minima, so that each spectral line with its window leakage is one band. A band's amplitude is
    ``a_i = √(2 E_i)`` from its energy E_i and its frequency is the power-weighted mean frequency.
    Only frequencies inside ``band`` [Hz] count. For one harmonic this gives the single-harmonic
    formula exactly when it sits on a frequency bin (the Hann lobe of three bins is one band) and
    off a bin within 0.2 % on long records but up to a few per cent on short ones (a 1 Hz tone
    on a 1.39 s on-bridge window: +2.5 %, because the band's power-weighted frequency moves);
    for broadband signals the result depends on the spectral resolution 1/T and on how the
    spectrum is banded (here between its local minima, which gives more than a line-by-line sum:
    lateral 2.31 against 2.02 on a 1.39 s ICE3 window), as the band form does in any
    implementation.
    """
    x = _signal(acceleration, dt, "sperling_index")
    lo, hi = (float(v) for v in band)
    if not (0.5 <= lo < hi):
        raise InputError(f"sperling band: expected 0.5 <= f_low < f_high [Hz], got {band!r}")
    n = x.size
    import scipy.signal  # here, not at import: scipy.signal costs start-up

    window = scipy.signal.get_window("hann", n)  # periodic Hann: exact three-bin lobe for bin-centred lines
    spectrum = np.fft.rfft((x - x.mean()) * window)
    power = 2.0 * np.abs(spectrum) ** 2 / (n * np.sum(window**2))
    power[0] *= 0.5
    if n % 2 == 0:
        power[-1] *= 0.5
    freq = np.fft.rfftfreq(n, dt)
    inside = (freq >= lo) & (freq <= hi)
    p, f = power[inside], freq[inside]
    if p.size == 0:
        raise InputError(f"sperling_index: no frequency bin inside {band} Hz (record of {n * dt:g} s at dt={dt:g} s)")
    # band boundaries after every local minimum
    minima = np.nonzero((p[1:-1] < p[:-2]) & (p[1:-1] <= p[2:]))[0] + 1
    edges = np.concatenate([[0], minima + 1, [p.size]])
    total = 0.0
    for a, b in zip(edges[:-1], edges[1:]):
        energy = p[a:b].sum()
        if energy <= 0:
            continue
        fc = float(np.sum(f[a:b] * p[a:b]) / energy)
        amp_cm = 100.0 * math.sqrt(2.0 * energy)
        total += amp_cm**3 * float(sperling_weighting(fc, direction)) / fc
    return 0.896 * total**0.1 if total > 0 else 0.0


def sperling_grade(index: float, vehicle: str = "passenger") -> str:
    """GB 5599-85 grade of a Sperling index: 'excellent', 'good', 'acceptable' or 'not acceptable'
    (passenger cars < 2.5 / 2.75 / 3.0; locomotives < 2.75 / 3.10 / 3.45)."""
    grades = {"passenger": SPERLING_GRADES_PASSENGER, "locomotive": SPERLING_GRADES_LOCOMOTIVE}.get(vehicle)
    if grades is None:
        raise InputError(f"sperling_grade: vehicle must be 'passenger' or 'locomotive', got {vehicle!r}")
    for name, bound in grades:
        if index < bound:
            return name
    return "not acceptable"


def sperling(result, direction: str = "vertical", window="bridge", band=SPERLING_BAND) -> list[np.ndarray | None]:
    """Sperling index per vehicle and floor point, ``(k,)`` arrays (``None`` without floor points),
    of the floor accelerations inside each vehicle's window (see :func:`car_body_acceleration`).

    On a short bridge the default window is short (a 24 m deck at 300 km/h: about 0.6 s, a
    frequency resolution of 1.7 Hz); ``window="all"`` uses the whole run, approach included."""
    return _per_vehicle(result, direction, window, lambda a, mask: np.array(
        [sperling_index(a[mask, j], result.dt, direction, band) for j in range(a.shape[1])]))


# ---------------------------------------------------------------------- ISO 2631 / EN 12299 weightings
def weighting_response(frequency, weighting: str) -> np.ndarray:
    """Complex frequency response of an ISO 2631-1 / EN 12299 weighting at ``frequency`` [Hz].

    ``weighting``: ``"Wk"`` (ISO 2631-1 vertical), ``"Wd"`` (ISO 2631-1 / EN 12299 horizontal) or
    ``"Wb"`` (EN 12299 vertical, gain 1.024). The product of the band-limiting high-pass
    (0.4 Hz) and low-pass (100 Hz) Butterworth pairs, the acceleration–velocity transition
    ``(1 + s/ω3)/(1 + s/(Q4 ω4) + s²/ω4²)`` and, for W_k and W_b, the upward step
    ``(s² + ω5 s/Q5 + ω5²)/(s² + ω6 s/Q6 + ω6²)`` (ISO 2631-1 Annex A; not scaled by ω6²/ω5²).
    """
    if weighting not in _WEIGHTINGS:
        raise InputError(f"weighting: expected one of {sorted(_WEIGHTINGS)}, got {weighting!r}")
    f3, f4, q4, f5, q5, f6, q6, gain = _WEIGHTINGS[weighting]
    s = 2j * np.pi * np.asarray(frequency, dtype=float)
    w1, w2 = (2 * np.pi * f for f in _BAND_LIMITING)
    w3, w4 = 2 * np.pi * f3, 2 * np.pi * f4
    q = 1.0 / math.sqrt(2.0)
    h = s**2 / (s**2 + w1 * s / q + w1**2)
    h = h * w2**2 / (s**2 + w2 * s / q + w2**2)
    h = h * (1 + s / w3) / (1 + s / (q4 * w4) + s**2 / w4**2)
    if f5 is not None:
        w5, w6 = 2 * np.pi * f5, 2 * np.pi * f6
        h = h * (s**2 + w5 * s / q5 + w5**2) / (s**2 + w6 * s / q6 + w6**2)
    return gain * h


def weighted_acceleration(acceleration, dt: float, weighting: str) -> np.ndarray:
    """The frequency-weighted acceleration history [m/s²].

    Applied in the frequency domain: the record's FFT times the analogue response
    :func:`weighting_response` at each bin, transformed back. The record is thus treated as one
    period of a periodic signal: exact for periodic content (a sinusoid with a whole number of
    cycles gives exactly |W(f)|·A); for a transient record the filter's response to the jump from
    the record's end back to its start is spread over the record (the same order as a causal
    filter's start-up transient, which this avoids). The weightings have no DC gain, so the mean
    is removed exactly.
    """
    x = _signal(acceleration, dt, "weighted_acceleration")
    freq = np.fft.rfftfreq(x.size, dt)
    return np.fft.irfft(np.fft.rfft(x) * weighting_response(freq, weighting), n=x.size)


def weighted_rms(acceleration, dt: float, weighting: str) -> float:
    """Frequency-weighted rms acceleration a_w [m/s²] over the whole record (ISO 2631-1 6.4.2,
    basic evaluation method), weighting as in :func:`weighted_acceleration`."""
    y = weighted_acceleration(acceleration, dt, weighting)
    return float(np.sqrt(np.mean(y**2)))


def iso2631_rms(result, direction: str = "vertical", window="bridge") -> list[np.ndarray | None]:
    """ISO 2631-1 weighted rms [m/s²] per vehicle and floor point (``(k,)`` arrays): W_k on the
    vertical, W_d on the lateral floor acceleration, over each vehicle's window."""
    weighting = "Wk" if _check_direction(direction) == DIRECTIONS["vertical"] else "Wd"
    return _per_vehicle(result, direction, window, lambda a, mask: np.array(
        [weighted_rms(a[mask, j], result.dt, weighting) for j in range(a.shape[1])]))


def comfort_index_nmv(lateral, vertical, dt: float, longitudinal=None, block: float = 5.0) -> dict[str, float]:
    """EN 12299 simplified mean comfort index
    ``N_MV = 6 √((a_XP95^Wd)² + (a_YP95^Wd)² + (a_ZP95^Wb)²)`` of floor accelerations [m/s²].

    Each direction is weighted over the whole record (:func:`weighted_acceleration`; W_d
    horizontal, W_b vertical), cut into consecutive non-overlapping blocks of ``block`` = 5 s, the
    rms of each block taken, and the 95th percentile of the block rms values used (linear
    interpolation between order statistics). EN 12299 evaluates a 5-minute test zone (60 blocks);
    a bridge crossing gives only a few blocks, so the percentile is then nearly the largest block
    value: the returned ``"blocks"`` says how many were used. The model has no longitudinal
    car-body DOF: without ``longitudinal`` the X term is 0 and N_MV is a lower bound of the full
    index. Scale: < 1 very comfortable, 1–2 comfortable, 2–4 medium, 4–5 uncomfortable, > 5 very
    uncomfortable.
    """
    y = _signal(lateral, dt, "comfort_index_nmv lateral")
    z = _signal(vertical, dt, "comfort_index_nmv vertical")
    x = None if longitudinal is None else _signal(longitudinal, dt, "comfort_index_nmv longitudinal")
    if y.size != z.size or (x is not None and x.size != y.size):
        raise InputError("comfort_index_nmv: the acceleration histories must have the same length")
    per_block = int(round(block / dt))
    n_blocks = y.size // per_block if per_block > 0 else 0
    if n_blocks < 1:
        raise InputError(f"comfort_index_nmv: the record ({y.size * dt:g} s) is shorter than one {block:g} s block")

    def p95(signal, weighting):
        w = weighted_acceleration(signal, dt, weighting)[: n_blocks * per_block].reshape(n_blocks, per_block)
        return float(np.percentile(np.sqrt(np.mean(w**2, axis=1)), 95))

    a_y, a_z = p95(y, "Wd"), p95(z, "Wb")
    a_x = 0.0 if x is None else p95(x, "Wd")
    return {"N_MV": 6.0 * math.sqrt(a_x**2 + a_y**2 + a_z**2), "a_XP95": a_x, "a_YP95": a_y, "a_ZP95": a_z,
            "blocks": float(n_blocks)}


__all__ = ["DIRECTIONS", "EN1990_COMFORT_LEVELS", "SPERLING_BAND", "SPERLING_GRADES_LOCOMOTIVE",
           "SPERLING_GRADES_PASSENGER", "car_body_acceleration", "comfort_index_nmv", "en1990_comfort_level",
           "iso2631_rms", "sperling", "sperling_grade", "sperling_harmonic", "sperling_index", "sperling_weighting",
           "weighted_acceleration", "weighted_rms", "weighting_response"]
