"""Running-safety indices on force histories built by hand (docs/verification.md §5c definitions)."""

import math

import numpy as np
import pytest

from trainbridge import InputError, prudhomme_limit
from trainbridge.indices import (contact_loss, derailment_factor, prudhomme_utilisation, wheel_unloading,
                                 wheelset_lateral_force, wheelset_lateral_limit)
from tolerances import ROUND_OFF


def spiked(make):
    """Two wheelsets at 10 m/s, bridge x in [0, 4] m; wheelset 0 is on it for t in [0.5, 0.9] s.
    At t = 0.6 s (on the bridge): P_left 45 kN, P_right 60 kN, H_left = H_right = 9 kN.
    At t = 0.2 s (x = -3 m, off the bridge): P_left 10 kN, H_left = H_right = 30 kN."""
    r = make()
    r.forces[60, 0] = [45e3, 60e3, 9e3, 9e3]
    r.forces[20, 0] = [10e3, 60e3, 30e3, 30e3]
    return r


def test_derailment_factor_by_hand(synthetic):
    """Q/P = |Y|/Q per wheel: 9/45 = 0.2 (left) and 9/60 = 0.15 (right) at t = 0.6 s; the larger
    spike at t = 0.2 s (30/10 = 3) is off the bridge, so it counts only with window='all'."""
    r = spiked(synthetic)
    q = derailment_factor(r)
    assert q.shape == (101, 2, 2)
    assert np.nanmax(q) == pytest.approx(0.2, rel=ROUND_OFF)
    assert q[60, 0, 0] == pytest.approx(0.2, rel=ROUND_OFF) and q[60, 0, 1] == pytest.approx(0.15, rel=ROUND_OFF)
    assert np.isnan(q[20, 0, 0])  # off the bridge
    assert np.nanmax(derailment_factor(r, window="all")) == pytest.approx(3.0, rel=ROUND_OFF)
    # an explicit abscissa window around x = -3 m catches only the off-bridge spike
    assert np.nanmax(derailment_factor(r, window=(-3.5, -2.5))) == pytest.approx(3.0, rel=ROUND_OFF)


def test_wheel_unloading_by_hand(synthetic):
    """ΔP/P̄ = (P̄ − P)/P̄ with P̄ the axle's mean static wheel load 60 kN: (60 − 45)/60 = 0.25 on
    the bridge; (60 − 10)/60 = 0.8333 over the whole run."""
    r = spiked(synthetic)
    assert np.nanmax(wheel_unloading(r)) == pytest.approx(0.25, rel=ROUND_OFF)
    assert np.nanmax(wheel_unloading(r, window="all")) == pytest.approx(50 / 60, rel=ROUND_OFF)
    # unequal static loads: P̄ is their mean, (50 + 70)/2 = 60 kN, so P = 45 kN is still 0.25
    r.static_forces[0, 0:2] = [50e3, 70e3]
    assert wheel_unloading(r)[60, 0, 0] == pytest.approx(0.25, rel=ROUND_OFF)


def test_wheelset_lateral_force_and_prudhomme_by_hand(synthetic):
    """H = H_left + H_right = 18 kN at t = 0.6 s; limit 10 kN + P0/3 with P0 = 120 kN: 50 kN,
    utilisation 0.36 (EN 14363 α = 1); α = 0.85 (freight) gives 42.5 kN."""
    r = spiked(synthetic)
    h = wheelset_lateral_force(r)
    assert np.nanmax(np.abs(h)) == pytest.approx(18e3, rel=ROUND_OFF)
    np.testing.assert_allclose(wheelset_lateral_limit(r), [50e3, 50e3], rtol=ROUND_OFF)
    np.testing.assert_allclose(wheelset_lateral_limit(r, alpha=0.85), [42.5e3, 42.5e3], rtol=ROUND_OFF)
    assert np.nanmax(prudhomme_utilisation(r)) == pytest.approx(0.36, rel=ROUND_OFF)
    # opposite lateral forces on the two wheels cancel in the axle force (conventions.md: both + left)
    r.forces[60, 0, 2:4] = [9e3, -9e3]
    assert np.nanmax(np.abs(wheelset_lateral_force(r))) == 0.0


def test_prudhomme_17_tonne_axle():
    """docs/verification.md §5c: a 17 t axle (166.8 kN) gives 65.6 kN (to the note's 0.1 kN)."""
    assert prudhomme_limit(17e3 * 9.81) == pytest.approx(65.6e3, abs=0.05e3)


def test_sliding_mean_over_two_metres(synthetic):
    """EN 14363 (ΣY)_2m: at 10 m/s and dt = 0.01 s, 2 m are 20 samples, taken as a centred window
    of 21. A 41-sample plateau of 12 kN with a one-sample spike of 30 kN in its middle has a raw
    peak of 30 kN and a 2 m mean peak of (20·12 + 30)/21 kN."""
    r = synthetic()
    r.forces[45:86, 0, 2] = 12e3
    r.forces[65, 0, 2] = 30e3
    raw = wheelset_lateral_force(r, window="all")
    mean = wheelset_lateral_force(r, window="all", sliding_mean_length=2.0)
    assert np.nanmax(raw) == pytest.approx(30e3, rel=ROUND_OFF)
    assert np.nanmax(mean) == pytest.approx((20 * 12e3 + 30e3) / 21, rel=ROUND_OFF)


def test_lowpass_removes_high_frequency_lateral_force(synthetic):
    """EN 14363's 20 Hz filtering: a lateral force 6 kN·sin(2π·2 t) + 6 kN·sin(2π·150 t) at a
    constant 60 kN wheel load has a raw Y/Q peak near 0.2 and a filtered peak 6/60 = 0.1: the
    zero-phase Butterworth passes 2 Hz with gain 1 − 1e-9 and 150 Hz with 1e-7 (half power at
    20 Hz, 8th-order slope); 0.2 % covers the filter's start-up at the record ends."""
    r = synthetic(n_samples=2001, dt=1e-3, x0=0.0, spans=None)
    t = r.time
    lateral = 6e3 * np.sin(2 * np.pi * 2 * t) + 6e3 * np.sin(2 * np.pi * 150 * t)
    r.forces[:, 0, 2] = lateral
    raw = np.nanmax(derailment_factor(r, window="all")[:, 0, 0])
    filtered = derailment_factor(r, window="all", lowpass=20.0)[:, 0, 0]
    assert raw > 0.19
    assert np.nanmax(filtered[200:-200]) == pytest.approx(0.1, rel=2e-3)


def test_contact_loss_flag(synthetic):
    """A wheel load P <= 0 on the bridge: flag 1 there, derailment factor infinite, unloading >= 1."""
    r = synthetic()
    assert np.nanmax(contact_loss(r)) == 0.0
    r.forces[70, 0, 1] = -1e3
    flag = contact_loss(r)
    assert flag[70, 0, 1] == 1.0 and np.nansum(flag) == 1.0
    assert math.isinf(derailment_factor(r)[70, 0, 1])
    assert math.isinf(derailment_factor(r, sliding_mean_length=2.0)[70, 0, 1])
    assert wheel_unloading(r)[70, 0, 1] == pytest.approx(61 / 60, rel=ROUND_OFF)


def test_window_without_spans_is_the_whole_run(synthetic):
    """No bridge_info.spans: the default window falls back to the whole run (said in the check
    report), so the off-bridge spike counts."""
    r = spiked(lambda: synthetic(spans=None))
    assert np.nanmax(derailment_factor(r)) == pytest.approx(3.0, rel=ROUND_OFF)


def test_bad_window_and_alpha(synthetic):
    r = synthetic()
    with pytest.raises(InputError, match="window"):
        derailment_factor(r, window="deck")
    with pytest.raises(InputError, match="x_end > x_start"):
        wheel_unloading(r, window=(3.0, 1.0))
    with pytest.raises(InputError, match="alpha"):
        wheelset_lateral_limit(r, alpha=0.0)
