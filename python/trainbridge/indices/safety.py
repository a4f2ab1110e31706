"""Running-safety indices from the wheel–rail forces of a :class:`trainbridge.Result`.

Forces follow ``docs/conventions.md``: per wheelset ``P_left, P_right`` (vertical wheel loads,
+ when the wheel presses on the rail) and ``H_left, H_right`` (lateral, + to the left); the static
loads are ``Result.static_forces``. Every function returns a history on the result's time grid,
NaN outside the evaluation window: by default the samples during which the wheelset is on the
bridge (``Result.metadata["bridge_info"]["spans"]``), ``window="all"`` for the whole run, or an
abscissa range ``(x_start, x_end)``.

Signal processing options follow EN 14363 (2005/2016) as summarised for the UIC 518 / EN 14363
acceptance tests (e.g. the table of assessment quantities in the GENSYS course notes, gensys.se
"Acceptance test according to UIC 518 and EN 14363"): forces low-pass filtered at 20 Hz, the
track-shift force ΣY and the ratio Y/Q as sliding means over 2 m of track. Where this module only
approximates the standard it says so in the function.
"""

from __future__ import annotations

import numpy as np

from trainbridge.errors import InputError
from trainbridge.indices._common import masked, sliding_mean, wheelset_window, zero_phase_lowpass
from trainbridge.vehicle import prudhomme_limit

#: EN 14363 low-pass cut-off of wheel–rail forces [Hz] and sliding-mean length [m].
EN14363_CUTOFF = 20.0
EN14363_SLIDING_LENGTH = 2.0


# ---------------------------------------------------------------------- the formulas, on force arrays
# One definition each, used by the indices below (on a Result) and by VehicleResponse's methods.
def lateral_over_vertical(lateral, vertical) -> np.ndarray:
    """``|H| / P`` per wheel (Q/P = Y/Q) from lateral and vertical wheel forces of one shape [N];
    infinite where ``P <= 0`` (the wheel has lost contact)."""
    vertical = np.asarray(vertical, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(vertical > 0, np.abs(lateral) / np.where(vertical > 0, vertical, 1.0), np.inf)


def unloading_ratio(vertical, static) -> np.ndarray:
    """``(P_static - P) / P_static``: the wheel-load reduction rate of wheel loads ``vertical`` [N]
    against the static loads ``static`` [N] (broadcast); >= 1 where the wheel has lost contact."""
    static = np.asarray(static, dtype=float)
    return (static - np.asarray(vertical, dtype=float)) / static


def axle_lateral_force(lateral) -> np.ndarray:
    """``H_left + H_right`` [N] from lateral wheel forces ``(..., 2)`` [left, right]."""
    lateral = np.asarray(lateral, dtype=float)
    return lateral[..., 0] + lateral[..., 1]


def _processed_forces(result, lowpass: float | None) -> np.ndarray:
    forces = np.asarray(result.forces, dtype=float)
    if lowpass is None:
        return forces
    return zero_phase_lowpass(forces, result.dt, float(lowpass), axis=0)


def _sliding(result, values: np.ndarray, length: float | None) -> np.ndarray:
    if length is None:
        return values
    if not (length > 0):
        raise InputError(f"sliding_mean_length must be > 0 m, got {length!r}")
    if not (result.speed > 0):
        raise InputError(f"a sliding mean over track length needs a positive speed, got {result.speed!r}")
    samples = int(round(length / (result.speed * result.dt)))  # made odd (centred) by sliding_mean
    return sliding_mean(values, samples, axis=0)


def derailment_factor(result, window="bridge", lowpass: float | None = None,
                      sliding_mean_length: float | None = None) -> np.ndarray:
    """Derailment factor per wheel, ``(n_samples, n_wheelsets, 2)`` [left, right].

    Q/P in Chinese notation (GB 5599-85, TB 10621-2014: Q lateral, P vertical wheel force) is the
    same quantity as Y/Q in European notation (EN 14363: Y lateral, Q vertical): the lateral force
    of a wheel over its vertical force, here ``|H| / P`` per wheel. The absolute value is taken
    because the linear contact model has no flange contact (both wheels of an axle carry the same
    lateral creep force, docs/conventions.md); the standard's ratio is that of the flanging wheel's
    guiding force, so this is the conservative reading. A wheel with ``P <= 0`` (contact lost) has
    an infinite factor. Limits: 0.8 (TB 10621-2014; EN 14363 for curve radii >= 250 m).

    Options (EN 14363): ``lowpass=20.0`` filters the forces at that cut-off [Hz] before the ratio
    is formed (zero-phase Butterworth, half power at the cut-off; EN 14363 prescribes the cut-off,
    not the filter phase, so the zero-phase filter is our choice to keep peaks in place);
    ``sliding_mean_length=2.0`` takes the ratio's sliding mean over that length of track [m].
    Approximation: EN 14363 samples the 2 m means every 0.5 m and assesses the 99.85 % percentile
    of a test zone; here every time sample is kept and the maximum is used (conservative).
    """
    f = _processed_forces(result, lowpass)
    ratio = lateral_over_vertical(f[:, :, 2:4], f[:, :, 0:2])
    if sliding_mean_length is not None:
        lost = ~np.isfinite(ratio)
        ratio = _sliding(result, np.where(lost, 0.0, ratio), sliding_mean_length)
        ratio[lost] = np.inf  # a wheel without load stays flagged whatever the mean
    mask, _ = wheelset_window(result, window)
    return masked(ratio, mask)


def wheel_unloading(result, window="bridge", lowpass: float | None = None) -> np.ndarray:
    """Wheel-load reduction rate ΔP/P̄ per wheel, ``(n_samples, n_wheelsets, 2)`` [left, right].

    ``ΔP = P̄ − P`` is the unloading of the wheel and ``P̄ = (P0_left + P0_right)/2`` the mean
    static wheel load of its axle (GB 5599-85 and TB 10621-2014 ΔP/P̄; EN 14363's ΔQ/Q0 is the
    same ratio with Q0 the static wheel load, equal to P̄ for a laterally symmetric vehicle).
    Positive values are unloading; ``>= 1`` means the wheel has lost contact. Limit 0.6
    (TB 10621; EN 14363 twisted-track test ΔQ/Q0). ``lowpass`` [Hz]: zero-phase filtering of the
    wheel loads first (EN 14363 evaluates Q low-pass filtered at 20 Hz).
    """
    f = _processed_forces(result, lowpass)
    static = np.asarray(result.static_forces, dtype=float)
    mean_static = 0.5 * (static[:, 0] + static[:, 1])  # (n_wheelsets,)
    if np.any(mean_static <= 0):
        bad = int(np.argmax(mean_static <= 0))
        raise InputError(f"wheel_unloading: wheelset {bad + 1} has a static wheel load <= 0 ({mean_static[bad]} N)")
    unloading = unloading_ratio(f[:, :, 0:2], mean_static[None, :, None])
    mask, _ = wheelset_window(result, window)
    return masked(unloading, mask)


def wheelset_lateral_force(result, window="bridge", lowpass: float | None = None,
                           sliding_mean_length: float | None = None) -> np.ndarray:
    """Wheelset lateral force ``H = H_left + H_right`` [N], ``(n_samples, n_wheelsets)``.

    The sum of the lateral forces of the axle's two wheels on the rails (the track-shift force ΣY
    of EN 14363, often written ``Y_left − Y_right`` in a convention where each wheel's force is
    counted towards its own flange; with docs/conventions.md both are + to the left, so the axle
    force is the sum). Options as EN 14363 for ΣY: ``lowpass=20.0`` [Hz] and
    ``sliding_mean_length=2.0`` [m] (the (ΣY)_2m value; same approximation as
    :func:`derailment_factor`: every sample kept, maximum instead of the 99.85 % percentile).
    """
    f = _processed_forces(result, lowpass)
    h = axle_lateral_force(f[:, :, 2:4])
    h = _sliding(result, h, sliding_mean_length)
    mask, _ = wheelset_window(result, window)
    return masked(h, mask)


def wheelset_lateral_limit(result, alpha: float = 1.0) -> np.ndarray:
    """Prud'homme limit per wheelset [N]: ``α (10 kN + P0/3)`` with ``P0 = P0_left + P0_right`` the
    static axle load (Prud'homme; TB 10621 with α = 1; EN 14363 (ΣY)_lim with α = 1 for passenger
    stock and locomotives, 0.85 for freight wagons), by :func:`trainbridge.vehicle.prudhomme_limit`."""
    if not (0 < alpha <= 1.5):
        raise InputError(f"prudhomme alpha: expected a factor in (0, 1.5] (1 passenger, 0.85 freight), got {alpha!r}")
    static = np.asarray(result.static_forces, dtype=float)
    return prudhomme_limit(static[:, 0] + static[:, 1], alpha=alpha)


def prudhomme_utilisation(result, alpha: float = 1.0, window="bridge", lowpass: float | None = None,
                          sliding_mean_length: float | None = None) -> np.ndarray:
    """``|H| / (α (10 kN + P0/3))`` per wheelset, ``(n_samples, n_wheelsets)``: the wheelset lateral
    force of :func:`wheelset_lateral_force` over its Prud'homme / EN 14363 limit
    (:func:`wheelset_lateral_limit`); 1 is at the limit."""
    h = wheelset_lateral_force(result, window, lowpass, sliding_mean_length)
    return np.abs(h) / wheelset_lateral_limit(result, alpha)[None, :]


def contact_loss(result, window="bridge") -> np.ndarray:
    """Contact-loss flag per wheel, ``(n_samples, n_wheelsets, 2)``: 1.0 where the wheel load
    ``P <= 0`` (the wheel does not press on the rail), 0.0 where it does, NaN outside the window.
    The linear contact model cannot represent the lift-off itself (docs/conventions.md): a flagged run
    has left the model's range and its later forces are not physical."""
    loads = np.asarray(result.forces, dtype=float)[:, :, 0:2]
    mask, _ = wheelset_window(result, window)
    return masked((loads <= 0).astype(float), mask)


__all__ = ["EN14363_CUTOFF", "EN14363_SLIDING_LENGTH", "axle_lateral_force", "contact_loss", "derailment_factor",
           "lateral_over_vertical", "prudhomme_utilisation", "unloading_ratio", "wheel_unloading",
           "wheelset_lateral_force", "wheelset_lateral_limit"]
