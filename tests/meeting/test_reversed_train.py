"""A train running in −X is the mirror of the same train running in +X (the frame mapping).

Reference: symmetry. Rotating the whole system by 180° about the vertical axis through midspan
maps a train on line +e running in +X onto the same train on line −e running in −X, its left
rail onto the bridge's right one, and the irregularity of line +e at s onto that of line −e at
2 x_m − s with the cross-level and alignment turned; the simply supported girder with fork
supports is invariant. So the reversed run must give the same vertical deck motion, the twist
and lateral motion negated, P_left and P_right exchanged and H turned (docs/conventions.md
"Trains running in −X"). A wrong frame mapping (a vehicle fed the bridge's lateral channels
unchanged, or its forces put back on the wrong rails) breaks these equalities."""

import warnings

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.crossing import TrainRun, excitation_to_vehicle_frame, forces_to_bridge_frame
from trainbridge.irregularity.profile import SampledProfile

from .conftest import SPAN, midspan_node

TOLERANCE = 1e-7  # ISI tolerance: both runs converge to it, so they agree to a few times it


def _mirrored_profiles():
    """Line 0's profile (smooth harmonics, mm amplitudes, 6-31 m wavelengths) and its mirror for
    line 1 about midspan (cross-level and alignment turned: the rails exchange sides)."""
    x_m = SPAN / 2
    x = x_m + 0.25 * np.arange(-1000, 1001)  # symmetric about midspan, covering both approaches
    u = x - x_m
    vertical = 2e-3 * np.sin(2 * np.pi * u / 31.0 + 0.3) + 1e-3 * np.sin(2 * np.pi * u / 9.0 + 1.1)
    cross = 1.5e-3 * np.sin(2 * np.pi * u / 13.0 + 0.7)
    alignment = 2e-3 * np.sin(2 * np.pi * u / 23.0 + 2.0) + 8e-4 * np.sin(2 * np.pi * u / 6.0)
    gauge = np.zeros_like(x)
    line0 = SampledProfile.from_components(x, vertical, cross, alignment, gauge)
    line1 = SampledProfile.from_components(x, vertical[::-1], -cross[::-1], -alignment[::-1], gauge)
    return {0: line0, 1: line1}


@pytest.fixture(scope="module")
def runs(deck):
    train = tb.Train([tb.Vehicle.from_library("ice3_trailer")], name="ICE 3 trailer")
    options = tb.ISIOptions(tolerance=TOLERANCE)
    node = midspan_node(deck)
    kwargs = dict(track=_mirrored_profiles(), dt=2e-3, options=options, record_nodes=[node], floor_points=[[0.0, 0.0]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        forward = tb.simulate(deck, [TrainRun(train, 60.0, track_line=0, direction=+1)], None, **kwargs)
        reverse = tb.simulate(deck, [TrainRun(train, 60.0, track_line=1, direction=-1)], None, **kwargs)
    return forward, reverse


def test_the_reversed_run_mirrors_the_forward_one(runs):
    forward, reverse = runs
    assert forward.time.size == reverse.time.size
    # the positions mirror about midspan
    np.testing.assert_allclose(reverse.wheelset_position, SPAN - forward.wheelset_position, atol=1e-9)
    dyn_f = forward.forces - forward.static_forces
    dyn_r = reverse.forces - reverse.static_forces
    scale = np.max(np.abs(dyn_f), axis=(0, 1))
    assert np.all(scale > 100.0)  # N: every channel has a dynamic part (lateral too)
    # P_left <-> P_right, H_left <-> -H_right: the wheel forces in the bridge axes
    mirrored = forces_to_bridge_frame(dyn_r)
    # a few ISI tolerances of the dynamic forces (each run converged to TOLERANCE on its own)
    assert np.max(np.abs(mirrored - dyn_f), axis=(0, 1)) == pytest.approx(np.zeros(4), abs=1e-4 * scale.max())
    # the deck under the wheels: z equal, theta and y opposite
    d_f, d_r = forward.deck_motion, reverse.deck_motion
    deck_scale = np.max(np.abs(d_f), axis=(0, 1))
    assert np.all(np.abs(excitation_to_vehicle_frame(d_r) - d_f) <= 1e-4 * deck_scale + 1e-300)
    # midspan: uz equal, uy and rx opposite
    u_f, u_r = forward.node_displacement[:, 0], reverse.node_displacement[:, 0]
    for c, sign in ((2, 1.0), (1, -1.0), (3, -1.0)):
        assert np.max(np.abs(sign * u_r[:, c] - u_f[:, c])) <= 1e-4 * np.max(np.abs(u_f[:, c]))
    # peaks as the checks read them
    assert np.max(np.abs(reverse.node_acceleration[:, 0, 2])) == pytest.approx(
        np.max(np.abs(forward.node_acceleration[:, 0, 2])), rel=1e-4)


def test_the_car_body_moves_alike_in_its_own_frame(runs):
    """The vehicle histories are in the train's own frame (x forward, y to its left): the reversed
    train's car body rolls and sways as the forward one's."""
    forward, reverse = runs
    for hf, hr in zip(forward.vehicles, reverse.vehicles):
        scale = np.max(np.abs(hf.u), axis=0)
        assert np.max(np.abs(hf.u - hr.u) / np.maximum(scale, 1e-12)) < 1e-3
        fa, ra = hf.floor_accelerations, hr.floor_accelerations
        assert np.max(np.abs(fa - ra)) <= 1e-3 * np.max(np.abs(fa))


def test_a_wrong_mapping_is_detected(runs):
    """The check above can fail: the forces put back without exchanging the rails differ."""
    forward, reverse = runs
    dyn_f = forward.forces - forward.static_forces
    dyn_r = reverse.forces - reverse.static_forces
    assert np.max(np.abs(dyn_r - dyn_f)) > 0.1 * np.max(np.abs(dyn_f))
