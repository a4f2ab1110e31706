"""The fade-in of the track irregularities at the start of a run (``simulate(irregularity_ramp=)``).

The vehicles start at rest in static equilibrium on a straight rail; without a fade-in the rail
offsets under the wheels at t = 0 act as a step and kick the wheelsets (tens of kN of lateral
force on German low-disturbance track, decaying over the approach).
"""

import numpy as np
import pytest

import trainbridge as tb
from cases import light_girder
from trainbridge.isi import fade_in
from tolerances import ROUND_OFF


def test_fade_in_keeps_the_triplets_exact_time_derivatives():
    """The faded value, rate and acceleration of r(t) = sin(2π f t) are checked against central
    differences of the faded value (an independent second method): the O(h²) truncation error of
    the differences at h = 1e-5 s is below 1e-6 of the largest rate / acceleration (|r'''| h² / 6
    with |r'''| ~ (2π f + 6/T)³ ~ 1e4, plus rounding 1e-16/h² ~ 1e-6 for the second difference).
    The samples next to t = T are left out of the second difference: the smoothstep is C2, its
    third derivative jumps there by 60/T³, which a central difference smears over ±h."""
    f, duration, h = 3.0, 0.25, 1e-5
    t = np.arange(0.0, 0.4, h)
    ex = np.zeros((t.size, 1, 9))
    w = 2 * np.pi * f
    for c in (0, 3, 6):
        ex[:, 0, c], ex[:, 0, c + 1], ex[:, 0, c + 2] = np.sin(w * t), w * np.cos(w * t), -w * w * np.sin(w * t)
    fade_in(ex, t, duration)
    value = ex[:, 0, 0]
    rate = np.gradient(value, h, edge_order=2)
    acc = (value[2:] - 2 * value[1:-1] + value[:-2]) / h**2
    assert np.max(np.abs(rate[1:-1] - ex[1:-1, 0, 1])) <= 1e-6 * np.abs(ex[:, 0, 1]).max()
    away = np.abs(t[1:-1] - duration) > 2 * h
    assert np.max(np.abs(acc - ex[1:-1, 0, 2])[away]) <= 1e-5 * np.abs(ex[:, 0, 2]).max()
    after = t > duration
    assert np.array_equal(value[after], np.sin(w * t[after]))  # untouched once faded in
    assert value[0] == 0.0 and ex[0, 0, 1] == 0.0 and ex[0, 0, 2] == 0.0


@pytest.fixture(scope="module")
def runs():
    bridge = light_girder(12e3)
    train = tb.Train.from_library("ice3_8car")
    track = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=600.0, dx=0.25,
                                band=(2.0, 80.0), seed=7, x_start=-320.0)
    kw = dict(track=track, approach=30.0, tail=0.2, options=tb.ISIOptions(tolerance=1e-6))
    return (tb.simulate(bridge, train, 250 / 3.6, **kw),
            tb.simulate(bridge, train, 250 / 3.6, irregularity_ramp=0.0, **kw))


@pytest.mark.slow  # 6 s in the full suite on the loaded 2-core machine (load ~7)
def test_vehicles_start_in_equilibrium_with_the_fade_in(runs):
    """At t = 0 the excitation and its rates are zero, so the wheel forces are the static loads
    (to rounding: the vehicles' static equilibrium is solved, 1e-9 of the axle load); without the
    fade-in the same run starts with kN-sized force steps."""
    faded, abrupt = runs
    scale = faded.static_forces[:, :2].max()
    assert np.abs(faded.forces[0] - faded.static_forces).max() <= 1e-9 * scale
    assert np.abs(abrupt.forces[0] - abrupt.static_forces).max() >= 1e-3 * scale


def test_fade_in_ends_before_the_bridge(runs):
    """After the fade-in (20 m at 250 km/h = 0.288 s) the rail irregularity under every wheelset is
    the profile itself, identical to the run without fade-in (rail excitation minus deck motion is
    the irregularity; the two runs' decks differ, so the subtraction leaves rounding of order
    1e-16 of the deck values: 1e-12 of each channel's largest value bounds it)."""
    faded, abrupt = runs
    after = faded.time > 20.0 / (250 / 3.6)
    irr_f = (faded.rail_excitation - faded.deck_motion)[after]
    irr_a = (abrupt.rail_excitation - abrupt.deck_motion)[after]
    scale = np.abs(faded.rail_excitation).max(axis=(0, 1))
    assert np.all(np.abs(irr_f - irr_a) <= ROUND_OFF * scale)


def test_fade_in_longer_than_the_approach_is_refused():
    bridge = light_girder(12e3)
    train = tb.Train.from_library("ice3_8car")
    track = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=600.0, dx=0.25,
                                band=(2.0, 80.0), seed=7, x_start=-320.0)
    with pytest.raises(tb.InputError, match="irregularity_ramp"):
        tb.simulate(bridge, train, 250 / 3.6, track=track, approach=10.0, irregularity_ramp=15.0)
