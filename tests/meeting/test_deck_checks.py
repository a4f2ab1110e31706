"""The deck checks of a meeting run read the whole deck with both trains, and the meeting sweep.

References: superposition (Clough & Penzien, Dynamics of Structures, 1993, §1-5) for the deck
displacement and twist of the meeting, evaluated here in numpy from the two single-train runs
(EN 1990 A2.4.4.2.2: twist t = s (θ(x + 3 m) − θ(x)) over the deck); symmetry for the sweep:
meetings at x_m − a and x_m + a of equal trains at equal speeds on the symmetric deck are images
of each other under the rotation by 180° about the vertical axis at midspan, so their peaks agree,
and the meeting at midspan leaves no twist at the midspan node."""

import warnings

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.crossing import TrainRun, meeting_sweep

from .conftest import SPAN, midspan_node

DT = 2e-3


@pytest.fixture(scope="module")
def nodes(deck):
    return [int(n) for n in deck.track_lines[0].nodes]


def _quiet(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        return fn(*args, **kwargs)


@pytest.mark.slow  # 7 s in the full suite on the loaded 2-core machine (load ~7)
def test_deck_checks_see_both_trains(deck, hslm, nodes):
    runs = [TrainRun(hslm, 80.0, track_line=0, direction=+1), TrainRun(hslm, 70.0, track_line=1, direction=-1)]
    both = _quiet(tb.simulate, deck, runs, None, dt=DT, meeting_point=9.0, record_nodes=nodes)
    starts = [t["front_at_t0"] for t in both.metadata["trains"]]
    alone = [_quiet(tb.simulate, deck, [TrainRun(hslm, r.speed, track_line=r.track_line, direction=r.direction,
                                                 front_at_t0=x0)], None, dt=DT, record_nodes=nodes, tail=2.0)
             for r, x0 in zip(runs, starts)]
    n = both.time.size
    total = sum(r.node_displacement[:n] for r in alone)
    got = tb.peaks(both)
    assert got["deck_displacement"] == pytest.approx(np.max(np.abs(total[:, :, 2])), rel=1e-9)
    x = np.array([deck.node_coordinates[deck.node_index(k)][0] for k in nodes])
    theta = total[:, :, 3]
    spacing = 1.435  # the checks' default rail spacing (indices.deck.deck_twist)
    # nodes every 2 m: the 3 m twist base ends half-way between nodes (rx linear in between)
    starts_x = np.unique(np.concatenate([x, x - 3.0]))
    starts_x = starts_x[(starts_x >= 0) & (starts_x + 3.0 <= SPAN + 1e-9)]
    twist = spacing * np.stack([np.interp(s + 3.0, x, row) - np.interp(s, x, row) for row in theta for s in starts_x])
    assert got["deck_twist"] == pytest.approx(np.max(np.abs(twist)), rel=1e-9)
    # a check that read one train only would give that train's deflection alone
    for r in alone:
        assert got["deck_displacement"] > 1.05 * tb.peaks(r)["deck_displacement"]


def test_meeting_sweep_is_symmetric_about_midspan(deck, hslm, nodes):
    mid = midspan_node(deck)
    runs = [TrainRun(hslm, 75.0, track_line=0, direction=+1), TrainRun(hslm, 75.0, track_line=1, direction=-1)]
    points = [SPAN / 2 - 4.0, SPAN / 2, SPAN / 2 + 4.0]
    sweep = _quiet(meeting_sweep, deck, runs, points, dt=DT, record_nodes=nodes)
    assert sweep.points.tolist() == points
    for name in ("displacement_z_node%d" % mid, "rotation_x_node%d" % mid, "deck_twist", "deck_displacement",
                 "deck_rotation_x_max"):
        low, _, high = sweep.peaks[name]
        assert low == pytest.approx(high, rel=1e-7), name  # mirror images: round-off of the mirrored runs
    rx = sweep.peaks["rotation_x_node%d" % mid]
    assert rx[1] < 1e-10 * rx[0]  # the symmetric meeting leaves the midspan untwisted
    assert sweep.worst("rotation_x_node%d" % mid)[0] != SPAN / 2
    assert sweep.worst("rotation_x_node%d" % mid, smallest=True)[0] == SPAN / 2
    with pytest.raises(tb.InputError, match="no peak 'nope'"):
        sweep.worst("nope")


def test_meeting_sweep_bad_points(deck, hslm):
    runs = [TrainRun(hslm, 75.0, track_line=0, direction=+1), TrainRun(hslm, 75.0, track_line=1, direction=-1)]
    with pytest.raises(tb.InputError, match="meeting points"):
        meeting_sweep(deck, runs, [])
    with pytest.raises(tb.InputError, match="meeting_point 30 m lies off track line 1"):
        meeting_sweep(deck, runs, [30.0])


def test_check_messages_name_the_train_and_its_line(deck, hslm):
    """Wheelsets and vehicles are counted from 1 within their train; the wheel is named on the
    train's own side (a train in -X has its left wheel on the bridge's right rail: force channel
    P_right, index 1)."""
    from trainbridge.indices.registry import wheel_text

    runs = [TrainRun(hslm, 80.0, track_line=0, direction=+1), TrainRun(hslm, 70.0, track_line=1, direction=-1)]
    both = _quiet(tb.simulate, deck, runs, None, dt=DT, meeting_point=9.0)
    n = hslm.n_axles
    assert wheel_text(both, (10, n + 1, 1)).startswith("wheelset 2 (vehicle 1) left wheel of train 2 ('hslm_a1', "
                                                       "track line 2), t=0.020 s")
    assert wheel_text(both, (10, 4, 0)).startswith("wheelset 5 (vehicle 1) left wheel of train 1 ('hslm_a1', "
                                                   "track line 1)")
