"""Deck indices: the EN 1990 A2 rules, the filter, twist, deflection and amplification by hand."""

import math

import numpy as np
import pytest

from trainbridge import InputError
from trainbridge.indices import (deck_acceleration, deck_twist, deflection_limit, dynamic_amplification,
                                 en1990_cutoff_frequency, phi_dynamic_factor, resonance_speeds, span_deflections,
                                 twist_limit)
from trainbridge.indices._common import zero_phase_lowpass
from tolerances import ROUND_OFF


def test_en1990_cutoff_rule():
    """EN 1990 A2.4.4.2.1(4): max(30 Hz, 1.5 f1, f3), f3 the third mode. With mode kinds the
    vertical modes are used: lateral modes at 2 and 4 Hz do not make the 'third mode' 6 Hz."""
    assert en1990_cutoff_frequency([3.0, 12.0, 27.0, 48.0]) == 30.0
    assert en1990_cutoff_frequency([25.0, 60.0, 90.0]) == 90.0  # f3 governs
    assert en1990_cutoff_frequency([25.0, 30.0, 31.0]) == 37.5  # 1.5 f1 governs
    kinds = ["lateral", "vertical", "lateral", "torsional", "vertical", "vertical"]
    assert en1990_cutoff_frequency([2.0, 5.0, 4.0, 6.0, 20.0, 45.0], kinds) == 45.0
    assert en1990_cutoff_frequency([2.0, 5.0, 4.0, 6.0, 20.0, 45.0]) == 30.0  # literally the third of all modes
    with pytest.raises(InputError, match="third mode"):
        en1990_cutoff_frequency([3.0, 12.0])


def test_zero_phase_filter_gain_and_phase():
    """The deck filter is a zero-phase Butterworth whose combined (forward–backward) gain is 1/√2
    at the cut-off: |H|² of an order-4 Butterworth with corner 1.116 f_c is 1/(1 + (f/1.116 f_c)^8),
    i.e. 0.7071 at f_c, 0.99994 at f_c/3 and 3.6e-4 at 3 f_c. Checked on steady sinusoids (the
    middle of a 4 s record, away from the ends): amplitude ratio within 0.2 % (the sampled
    sinusoid's peak and edge transients), and no phase shift (the filtered signal is the gain
    times the input, sample by sample)."""
    dt, fc = 1e-3, 30.0
    t = np.arange(4000) * dt
    mid = slice(1000, 3000)
    for f, gain in ((fc, 1 / math.sqrt(2)), (fc / 3, 1 / math.sqrt(1 + (1 / 3 / 1.11631) ** 8))):
        x = np.sin(2 * np.pi * f * t + 0.2)
        y = zero_phase_lowpass(x, dt, fc)
        assert np.max(np.abs(y[mid])) == pytest.approx(gain, rel=2e-3)
        np.testing.assert_allclose(y[mid], gain * x[mid], atol=2e-3)
    y = zero_phase_lowpass(np.sin(2 * np.pi * 3 * fc * t), dt, fc)
    assert np.max(np.abs(y[mid])) < 1e-3


def deck_result(make, acc=None, disp=None, x=None, spans=((0.0, 12.0),), node_span=None, frequencies=None):
    r = make(n_samples=(acc if acc is not None else disp).shape[0], spans=spans)
    n = (acc if acc is not None else disp).shape[1]
    r.record_nodes = list(range(100, 100 + n))
    r.node_acceleration = acc
    r.node_displacement = disp
    info = r.metadata.setdefault("bridge_info", {})
    if x is not None:
        info["record_node_x"] = list(x)
    if node_span is not None:
        info["record_node_span"] = list(node_span)
    if frequencies is not None:
        info["frequencies"] = list(frequencies)
    info["deck_nodes"] = list(range(n))
    return r


def test_deck_acceleration_is_filtered_to_the_en_limit(synthetic):
    """A deck node accelerating as 2 m/s²·sin(2π·4 t) + 3 m/s²·sin(2π·200 t): with f1 = 4 Hz,
    f3 = 18 Hz the EN limit is 30 Hz, so the filtered peak is the 4 Hz part, 2 m/s² (gain
    1 − 1e-9 at 4 Hz; 200 Hz is cut to 1e-7 of itself), within 0.2 %; the raw peak is near 5."""
    dt = 1e-3
    t = np.arange(3001) * dt
    acc = np.zeros((t.size, 1, 6))
    acc[:, 0, 2] = 2.0 * np.sin(2 * np.pi * 4 * t) + 3.0 * np.sin(2 * np.pi * 200 * t)
    r = deck_result(lambda **kw: synthetic(dt=dt, **kw), acc=acc, frequencies=[4.0, 16.0, 18.0])
    filtered = deck_acceleration(r)
    assert np.max(np.abs(acc[:, 0, 2])) > 4.5
    assert np.max(np.abs(filtered[500:-500])) == pytest.approx(2.0, rel=2e-3)
    with pytest.raises(InputError, match="frequencies"):
        deck_acceleration(deck_result(lambda **kw: synthetic(dt=dt, **kw), acc=acc))


def test_twist_of_a_linear_roll_field(synthetic):
    """θ(x, t) = κ x g(t) along a 12 m deck with nodes every 1.5 m: the twist over 3 m is
    s κ 3 g(t) everywhere (s = 1.435 m), exactly; with a plateau θ = κ min(x, 4.5) g(t) the
    largest twist is still s κ 3 g (windows inside the ramp) and windows starting at 4.5 m or
    beyond have none."""
    n_t = 11
    g = np.linspace(0.0, 1.0, n_t)
    x = np.arange(9) * 1.5
    kappa = 1e-4
    disp = np.zeros((n_t, x.size, 6))
    disp[:, :, 3] = kappa * x[None, :] * g[:, None]
    r = deck_result(synthetic, disp=disp, x=x)
    r.time = np.arange(n_t) * 0.01
    twist, starts = deck_twist(r)
    np.testing.assert_allclose(twist, 1.435 * kappa * 3.0 * np.broadcast_to(g[:, None], twist.shape), rtol=ROUND_OFF,
                               atol=1e-18)
    assert starts.min() == 0.0 and starts.max() == pytest.approx(9.0)
    disp[:, :, 3] = kappa * np.minimum(x, 4.5)[None, :] * g[:, None]
    twist, starts = deck_twist(r)
    assert np.max(np.abs(twist)) == pytest.approx(1.435 * kappa * 3.0, rel=ROUND_OFF)
    assert np.all(twist[:, starts >= 4.5] == 0.0)
    with pytest.raises(InputError, match="shorter than the base"):
        deck_twist(r, base=20.0)


def test_twist_limits_by_speed():
    """EN 1990 A2.4.4.2.2: 4.5 mm (V <= 120 km/h), 3.0 mm (120 < V <= 200), 1.5 mm (V > 200)."""
    assert [twist_limit(v / 3.6) for v in (100, 120, 121, 200, 201, 350)] == [4.5e-3, 4.5e-3, 3e-3, 3e-3, 1.5e-3,
                                                                           1.5e-3]


def test_deflection_limits():
    """EN 1990 A2.4.4.2.3 L/600; TB 10621 L/1600 (L <= 40 m), L/1900 (40–80 m), L/1500 (> 80 m)."""
    assert deflection_limit(24.0) == pytest.approx(0.04)
    assert deflection_limit(24.0, "TB10621") == pytest.approx(24 / 1600)
    assert deflection_limit(50.0, "TB10621") == pytest.approx(50 / 1900)
    assert deflection_limit(100.0, "TB10621") == pytest.approx(100 / 1500)


def test_span_deflections_and_amplification_by_hand(synthetic):
    """Two spans (0–12 m, 12–30 m), two deck nodes each, and one deck node on no span (an
    approach node, span -1, left out). Downward peaks: span 0 3 mm (node 101 at t = 0.02 s),
    span 1 5 mm; static pass peaks 2.5 and 4 mm, so the amplification is 1.2 and 1.25 per span."""
    disp = np.zeros((5, 5, 6))
    disp[2, 1, 2] = -3e-3
    disp[3, 0, 2] = -1e-3
    disp[1, 3, 2] = -5e-3
    disp[4, 2, 2] = +2e-3  # upward: not a deflection
    disp[2, 4, 2] = -9e-3  # off the spans
    r = deck_result(synthetic, disp=disp, x=[4, 8, 16, 24, 33], spans=((0.0, 12.0), (12.0, 30.0)),
                    node_span=[0, 0, 1, 1, -1])
    entries = span_deflections(r)
    assert [(e["span"], e["length"], e["node"]) for e in entries] == [(0, 12.0, 101), (1, 18.0, 103)]
    assert [e["deflection"] for e in entries] == pytest.approx([3e-3, 5e-3])
    assert entries[0]["time"] == pytest.approx(0.02)
    static = np.zeros_like(disp)
    static[:, 1, 2] = -2.5e-3
    static[:, 3, 2] = -4e-3
    r.static_node_displacement = static
    amp = dynamic_amplification(r)
    assert [a["amplification"] for a in amp] == pytest.approx([1.2, 1.25])


def test_resonance_speeds_and_phi():
    """v_i = f0 d / i (EN 1991-2 6.4.4); Φ2 = 1.44/(√L − 0.2) + 0.82 bounded to [1, 1.67]
    (EN 1991-2 6.4.5.2): 1.1264 at L = 24 m, 1.67 at L = 1 m; Φ3 at 24 m: 2.16/4.699 + 0.73."""
    assert resonance_speeds(3.0, 25.0) == pytest.approx([75.0, 37.5, 25.0, 18.75])
    assert resonance_speeds(3.0, 25.0, n=2) == pytest.approx([75.0, 37.5])
    assert phi_dynamic_factor(24.0) == pytest.approx(1.44 / (math.sqrt(24) - 0.2) + 0.82)
    assert phi_dynamic_factor(24.0) == pytest.approx(1.1264, abs=1e-4)
    assert phi_dynamic_factor(1.0) == 1.67
    assert phi_dynamic_factor(24.0, "standard") == pytest.approx(2.16 / (math.sqrt(24) - 0.2) + 0.73)
    with pytest.raises(InputError):
        resonance_speeds(0.0, 25.0)
