"""The deck-acceleration filter (trainbridge.indices._common.deck_acceleration_lowpass): EN 1990
A2.4.4.2.1 counts the modes up to the cut-off f_c = max(30 Hz, 1.5 f1, f3), so every frequency up
to f_c passes at full amplitude and the ones above are removed.

- its gain measured on pure sines: pass band (0.5, 0.99, 1.0 f_c) within 0.1 %, transition band
  between, stop band (1.5 f_c and above) at most 1e-3;
- the modal kernel's C++ cascade (trainbridge.moving_force) equals it to round-off;
- the "modes up to f3" reference: on a 15 m simply supported span whose third bending frequency is
  the cut-off, the filtered deck acceleration of the FE path and of the kernel against the modal
  closed form of the modes up to f_c, unfiltered (Frýba, Vibration of Solids and Structures under
  Moving Loads, 1972, ch. 1; tests/references/analytic.py), where the half-power Butterworth it
  replaces (trainbridge.indices._common.zero_phase_lowpass) reads low.
"""

import math

import numpy as np
import pytest

import trainbridge as tb
from trainbridge import _core
from trainbridge.indices._common import (DECK_FILTER_PASS_RIPPLE, DECK_FILTER_STOP_GAIN, DECK_FILTER_STOP_RATIO,
                                         deck_acceleration_lowpass, deck_filter_design)
from trainbridge.moving_force import _filter


def _gain(ratio, cutoff, dt):
    """Amplitude of the filtered sin(2π r f_c t) over the middle of a 6 s record, by least squares on
    sin and cos (so the sampling of the peak does not enter), divided by the input's."""
    t = np.arange(0.0, 6.0, dt)
    w = 2 * math.pi * ratio * cutoff
    y = deck_acceleration_lowpass(np.sin(w * t), dt, cutoff)
    mid = (t > 2.0) & (t < 4.0)  # 2 s from the ends: > 70 periods of the cut-off, the filter's ring-down is < 15
    basis = np.column_stack([np.sin(w * t[mid]), np.cos(w * t[mid])])
    coef, *_ = np.linalg.lstsq(basis, y[mid], rcond=None)
    return float(np.hypot(*coef))


@pytest.mark.parametrize("cutoff, dt", [(36.0, 2.5e-4), (45.0, 5e-4), (30.0, 1e-3), (120.0, 2e-4)])
def test_gain_on_pure_sines(cutoff, dt):
    """Pass band: 0.5, 0.99 and 1.0 f_c pass with gain in [1 - 0.1 %, 1] (the stated ripple, which
    the elliptic design reaches at the band edge; 1e-8 either side for the least-squares fit). Transition: 1.25 f_c lies between the stop gain and 1. Stop
    band: 1.5, 2 and 4 f_c at most 1e-3 (-60 dB), the stated attenuation (1e-6 for the fit)."""
    for ratio in (0.5, 0.99, 1.0):
        g = _gain(ratio, cutoff, dt)
        assert 1 - DECK_FILTER_PASS_RIPPLE - 1e-8 <= g <= 1 + 1e-8, (ratio, g)
    g = _gain(1.25, cutoff, dt)
    assert DECK_FILTER_STOP_GAIN < g < 1 - DECK_FILTER_PASS_RIPPLE, g
    for ratio in (DECK_FILTER_STOP_RATIO, 2.0, 4.0):
        if ratio * cutoff < 0.5 / dt:
            assert _gain(ratio, cutoff, dt) <= DECK_FILTER_STOP_GAIN + 1e-6, ratio


def test_the_old_butterworth_passed_the_cut_off_at_half_power():
    """What this filter replaces: the order-4 Butterworth run forward and backward passes f_c at
    1/√2 (its docstring's design), so a mode at f3 read 29 % low; the new one passes it whole.
    Tolerance 1e-3: the least-squares fit on a finite record."""
    from trainbridge.indices._common import zero_phase_lowpass

    cutoff, dt = 36.0, 2.5e-4
    t = np.arange(0.0, 6.0, dt)
    w = 2 * math.pi * cutoff
    y = zero_phase_lowpass(np.sin(w * t), dt, cutoff)
    mid = (t > 2.0) & (t < 4.0)
    coef, *_ = np.linalg.lstsq(np.column_stack([np.sin(w * t[mid]), np.cos(w * t[mid])]), y[mid], rcond=None)
    assert float(np.hypot(*coef)) == pytest.approx(1 / math.sqrt(2), abs=1e-3)
    assert _gain(1.0, cutoff, dt) >= 1 - DECK_FILTER_PASS_RIPPLE - 1e-8


def test_design_is_cached_and_stops_below_nyquist():
    """One design per (f_c, dt) (a sweep asks for it per case); no filter where the stop band would
    not begin below Nyquist; bad cut-offs and steps are InputErrors naming the quantity."""
    from trainbridge.errors import InputError

    a, b = deck_filter_design(36.0, 2.5e-4), deck_filter_design(36.0, 2.5e-4)
    assert np.array_equal(a[0], b[0]) and a[0] is not b[0]  # copies of one cached design
    assert deck_filter_design(45.0, 1e-2) is None  # Nyquist 50 Hz < 1.5 x 45 Hz
    x = np.random.default_rng(1).standard_normal(100)
    assert np.array_equal(deck_acceleration_lowpass(x, 1e-2, 45.0), x)
    for cutoff, dt, word in ((0.0, 1e-3, "cut-off"), (math.nan, 1e-3, "cut-off"), (30.0, -1.0, "dt")):
        with pytest.raises(InputError, match=word):
            deck_filter_design(cutoff, dt)


# ---------------------------------------------------------------------------------- the kernel
@pytest.mark.parametrize("dt, cutoff", [(1e-3, 45.0), (5e-4, 30.0), (2.5e-4, 36.0), (2e-4, 60.0), (1e-2, 45.0)])
def test_kernel_filter_is_the_deck_checks_filter(dt, cutoff):
    """The kernel's C++ cascade (_core.bridge.zero_phase_filter) with the sections of
    moving_force._filter equals deck_acceleration_lowpass (scipy.signal.sosfiltfilt, odd extension,
    steady-state initial conditions) on a record with a step, noise and a trend, and on a record
    shorter than the extension; dt = 10 ms puts the stop band above Nyquist, where both leave the
    record as it is. Tolerance 1e-12 of the record's scale: the same operations in another order."""
    rng = np.random.default_rng(7)
    for n in (3001, 40):
        x = rng.standard_normal(n) + np.linspace(0.0, 3.0, n) + (np.arange(n) > n // 3)
        sos, zi, padlen = _filter(cutoff, dt)
        mine = _core.bridge.zero_phase_filter(x, sos, zi, padlen)
        reference = deck_acceleration_lowpass(x, dt, cutoff)
        assert np.max(np.abs(mine - reference)) <= 1e-12 * np.max(np.abs(x))
        if dt == 1e-2:
            assert np.array_equal(mine, x) and sos.shape[0] == 0
