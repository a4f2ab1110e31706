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
from tolerances import ROUND_OFF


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
    """Pass band: 0.5, 0.99 and 1.0 f_c pass with gain in [1 - 0.1 %, 1] (the stated pass band,
    whose lower bound the design reaches at f_c; 1e-8 either side for the least-squares fit).
    Transition: 1.25 f_c lies between the stop gain and 1. Stop band: 1.5, 2 and 4 f_c at most
    1e-3 (-60 dB), the stated attenuation (1e-6 for the fit)."""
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
        assert np.max(np.abs(mine - reference)) <= ROUND_OFF * np.max(np.abs(x))
        if dt == 1e-2:
            assert np.array_equal(mine, x) and sos.shape[0] == 0


# ---------------------------------------------------------------------------------- "modes up to f3"
SPAN, F1, MASS, ZETA = 15.0, 4.0, 15e3, 0.02  # f3 = 9 f1 = 36 Hz > 30 Hz and > 1.5 f1: f3 is the cut-off


def _span_15m(elements=20):
    """A 15 m simply supported girder of 15 t/m tuned to f1 = 4 Hz (EI = (2 f1 L²/π)² m), Rayleigh
    damping of 2 % at f1 and f2 = 4 f1 (the reference fits the same two pairs)."""
    E = 3.45e10
    EI = (F1 * 2 * SPAN**2 / math.pi) ** 2 * MASS
    section = tb.Section(E=E, nu=0.2, A=MASS / 2500.0, Iy=EI / E, Iz=20 * EI / E, J=EI / E, rho=2500.0,
                         polar_inertia=2500.0 * 21 * EI / E)
    return tb.Bridge.girder([SPAN], elements, section, damping=((F1, ZETA), (4 * F1, ZETA))), EI


def _modes_up_to_f3(EI, train, speed, x, entry_times, t):
    """Frýba's modal closed form of the moving-force series on the simply supported beam, summed
    over the modes with f <= f_c only (n = 1, 2, 3), **unfiltered**: the EN 1990 A2.4.4.2.1
    definition. Upward acceleration [m/s²] (n_t, n_x); the girder's Rayleigh damping (2 % at f1
    and f2 = 4 f1 of the continuous beam)."""
    from tests.references.analytic import Rayleigh, moving_force_response
    from trainbridge.bridge import rayleigh_coefficients
    from trainbridge.subsystems import as_vehicle_subsystem

    a_m, a_k = rayleigh_coefficients(F1, ZETA, 4 * F1, ZETA)
    loads = np.asarray(as_vehicle_subsystem(train).static_forces, dtype=float)[:, :2].sum(axis=1)  # downward
    w = np.zeros((x.size, t.size))
    for load, t_in in zip(loads, entry_times):
        tau = t - t_in
        w += np.where(tau >= 0, moving_force_response(SPAN, EI, MASS, float(load), speed, x, tau,
                                                      damping=Rayleigh(a_m, a_k), n_modes=3,
                                                      output="acceleration"), 0.0)
    return -w.T  # w is downward


@pytest.mark.slow  # 8 s in the full suite on the loaded 2-core machine (load ~7)
@pytest.mark.parametrize("kmh", [140.0, 300.0])
def test_fe_path_and_kernel_against_the_modes_up_to_f3(kmh):
    """HSLM-A1 (EN 1991-2 Annex E) at 140 and 300 km/h over the 15 m span whose cut-off is
    f3 = 36 Hz: the peak filtered deck acceleration of the FE path (trainbridge.simulate, moving
    forces, dt = 0.25 ms, 20 elements) and of the modal kernel (its default modes, up to 2 f_c, and
    the modes up to f_c only: the natural modal form) against the modes up to f3
    (_modes_up_to_f3), unfiltered (the EN definition) and through the check's filter (the filter
    itself is verified on sines above).

    Tolerances, from what was measured:
    - kernel with the modes up to f_c against the filtered reference, 1e-3: it shares the FE
      mesh, whose first three frequencies are within 1e-5 of the beam's, and is exact in time;
      measured 1e-5.
    - FE path and default kernel against the filtered reference, 5e-3: the modes above f_c,
      whose resonant part the filter removes but whose quasi-static part below f_c stays (f4 =
      64 Hz here); measured +0.09 % (140 km/h) and -0.30 % (300 km/h) for the FE path. Its time
      step is not what is measured: 0.125 ms instead of 0.25 ms moved it by 0.007 % and 0.009 %;
      nor the mesh: 40 elements instead of 20 by 0.003 % (220 km/h).
    - against the unfiltered reference, those plus what any low-pass at f_c takes from the kept
      modes: their forced response above f_c (each axle entering and leaving), measured by the
      filtered reference itself: -0.007 % (140 km/h), -0.44 % (300 km/h).
    The half-power Butterworth this filter replaces reads 0.87 % and 1.22 % low there (asserted
    below 0.2 % low, and farther from the reference than the new filter).
    """
    from trainbridge.indices import deck as deck_indices
    from trainbridge.indices._common import zero_phase_lowpass
    from trainbridge.moving_force import moving_force_sweep

    speed, dt = kmh / 3.6, 2.5e-4
    bridge, EI = _span_15m()
    train = tb.Train.hslm_a(1)
    deck = bridge.deck_description()
    record = list(deck.nodes)
    result = tb.simulate(bridge, train, speed, dt=dt, record_nodes=record)
    result.metadata["bridge_info"] = deck.to_metadata(record)
    cutoff = float(deck_indices.deck_acceleration_cutoff(result))
    assert cutoff == pytest.approx(9 * F1, rel=1e-4)  # f3 of the beam (the FE mesh: within 1e-5)
    x = np.asarray(deck.x, dtype=float)
    x0 = float(x.min())
    position = np.asarray(result.wheelset_position, dtype=float)
    entry = np.array([np.interp(x0, position[:, k], result.time) for k in range(position.shape[1])])
    history = _modes_up_to_f3(EI, train, speed, x - x0, entry, result.time)
    reference = float(np.max(np.abs(history)))
    filtered_reference = float(np.max(np.abs(deck_acceleration_lowpass(history, dt, cutoff))))
    above_cutoff = abs(filtered_reference / reference - 1)  # the kept modes' content above f_c
    new = float(np.max(np.abs(deck_indices.deck_acceleration(result))))
    raw = np.asarray(result.node_acceleration)[:, deck_indices.deck_node_columns(result), 2]
    old = float(np.max(np.abs(zero_phase_lowpass(raw, dt, cutoff))))
    kernel = float(moving_force_sweep(bridge, {"A1": train}, [speed], dt=dt)["deck_acceleration"][0, 0])
    frequencies = bridge.modes(8).frequencies
    up_to_cutoff = int(np.sum(frequencies <= cutoff * (1 + 1e-9)))
    assert up_to_cutoff == 6  # 3 vertical, 2 torsional, 1 lateral (the last three not loaded)
    natural = moving_force_sweep(bridge, {"A1": train}, [speed], dt=dt, n_modes=up_to_cutoff)
    assert float(natural["deck_acceleration"][0, 0]) == pytest.approx(filtered_reference, rel=1e-3)
    assert kernel == pytest.approx(filtered_reference, rel=5e-3)
    assert new == pytest.approx(filtered_reference, rel=5e-3)
    assert kernel == pytest.approx(reference, rel=5e-3 + above_cutoff)
    assert new == pytest.approx(reference, rel=5e-3 + above_cutoff)
    assert old / reference - 1 < -2e-3  # the mode at f3 passed at 1/sqrt(2): low
    assert abs(new / reference - 1) < abs(old / reference - 1)
