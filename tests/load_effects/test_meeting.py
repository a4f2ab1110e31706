"""Load effects of two trains meeting on a double-track deck (trains on track lines at +e and −e,
in opposite directions): the static reactions balance the wheel loads on the bridge, force and
torque, at every step (statics of the rigid girder: Σ R_z = Σ P, Σ R_Mx = Σ e_w P_w, with the torque
−e P of a centred wheelset on a track at e, docs/conventions.md), to round-off."""

import warnings

import numpy as np

import trainbridge as tb
from trainbridge.crossing import TrainRun

E = 2.3


def test_meeting_reactions_balance_both_trains():
    section = tb.Section(E=3.4e10, nu=0.2, A=8.0, Iy=6.0, Iz=40.0, J=8.0, rho=2500.0, polar_inertia=1.15e5)
    bridge = tb.Bridge.girder([24.0], 12, section, track_eccentricity=E, name="double track")
    bridge.add_track_line(bridge.track_lines[0].nodes, eccentricity=-E, name="track 2")
    train = tb.Train.hslm_a(1)
    runs = [TrainRun(train, 80.0, track_line=0, direction=+1), TrainRun(train, 70.0, track_line=1, direction=-1)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        result = tb.simulate(bridge, runs, None, dt=2e-3, tail=0.0, sections=["reactions", "midspans"])
    eff = result.load_effects
    lines = np.asarray(result.metadata["wheelset_track_line"])
    s = result.wheelset_position
    on = (s >= 0.0) & (s < 24.0)  # a wheel loads the girder on [start, end) of its line
    P = result.static_forces[:, 0] + result.static_forces[:, 1]
    e = np.where(lines == 0, E, -E)
    reactions = eff.static_values[:, :2, :].sum(axis=1)
    scale = P.sum()
    assert np.any(on[:, lines == 0].any(axis=1) & on[:, lines == 1].any(axis=1))  # the trains do meet
    np.testing.assert_allclose(reactions[:, 1], (on * P).sum(axis=1), rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(reactions[:, 2], (on * P * e).sum(axis=1), rtol=0, atol=1e-9 * scale * E)
    assert np.max(np.abs(eff.values[:, 2, 2])) > 0  # the meeting twists the midspan section
