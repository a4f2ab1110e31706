"""Torsion of a symmetric and of an asymmetric meeting on a double-track deck.

Reference: symmetry. Equal trains at equal speeds in opposite directions on lines at +e and −e,
their fronts meeting at midspan, form a load pattern that a rotation by 180° about the vertical
axis through midspan maps onto itself; a simply supported girder with fork supports is symmetric
under that rotation, which turns the rotation about X at midspan into its negative: the twist and
the lateral displacement at midspan are zero at every instant, the vertical one is not (e.g.
Timoshenko & Goodier / any text on symmetric structures under symmetric loads). Each train alone
loads the deck eccentrically and twists it (Frýba, Vibration of solids and structures under
moving loads, 1999, ch. 1: the eccentric moving force excites the torsional modes)."""

import warnings

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.crossing import TrainRun

from .conftest import SPAN, midspan_node

DT = 2e-3


def _run(deck, runs, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        return tb.simulate(deck, runs, None, dt=DT, record_nodes=[midspan_node(deck)], **kwargs)


def test_symmetric_meeting_cancels_the_torsion_at_midspan(deck, hslm):
    both = _run(deck, [TrainRun(hslm, 75.0, track_line=0, direction=+1),
                       TrainRun(hslm, 75.0, track_line=1, direction=-1)], meeting_point=SPAN / 2)
    alone = _run(deck, [TrainRun(hslm, 75.0, track_line=0, direction=+1)])
    twist_alone = np.max(np.abs(alone.node_displacement[:, 0, 3]))
    twist_acc_alone = np.max(np.abs(alone.node_acceleration[:, 0, 3]))
    assert twist_alone > 1e-5  # rad: a clear torsion of one eccentric train (6e-5 rad here)
    # the meeting instant: both fronts at midspan (the plan's own positions)
    fronts = [sl.start for sl in (slice(0, hslm.n_axles), slice(hslm.n_axles, 2 * hslm.n_axles))]
    k = int(np.argmin(np.abs(both.wheelset_position[:, fronts[0]] - SPAN / 2)))
    assert abs(both.wheelset_position[k, fronts[1]] - SPAN / 2) < 75.0 * DT
    # round-off against the single train's torsion (1e-10: the two trains' contributions are equal
    # and opposite sums of the same floating-point operations on mirrored nodes)
    assert abs(both.node_displacement[k, 0, 3]) < 1e-10 * twist_alone
    assert np.max(np.abs(both.node_displacement[:, 0, 3])) < 1e-10 * twist_alone
    assert np.max(np.abs(both.node_acceleration[:, 0, 3])) < 1e-10 * twist_acc_alone
    # while the vertical responses add
    assert np.max(np.abs(both.node_displacement[:, 0, 2])) > 1.5 * np.max(np.abs(alone.node_displacement[:, 0, 2]))


@pytest.mark.parametrize("point, speeds", [(SPAN / 3, (75.0, 75.0)), (SPAN / 2, (75.0, 60.0))])
def test_asymmetric_meeting_twists_the_deck(deck, hslm, point, speeds):
    """Off midspan, or at unequal speeds, the pattern has no symmetry and the deck twists."""
    alone = _run(deck, [TrainRun(hslm, 75.0, track_line=0, direction=+1)])
    both = _run(deck, [TrainRun(hslm, speeds[0], track_line=0, direction=+1),
                       TrainRun(hslm, speeds[1], track_line=1, direction=-1)], meeting_point=point)
    # more than 10 % of one train's twist remains (the symmetric case leaves 1e-10)
    assert np.max(np.abs(both.node_displacement[:, 0, 3])) > 0.1 * np.max(np.abs(alone.node_displacement[:, 0, 3]))


def test_symmetric_meeting_of_vehicles_through_the_isi(deck):
    """The same symmetry with vehicles (ICE 3 trailer cars) interacting with the deck through the
    ISI over mirrored irregular tracks: every pass is symmetric, so the midspan twist and lateral
    displacement stay at round-off of one train's (which a wrong frame mapping for the train in
    −X would break: its vehicle would answer the mirrored excitation unmirrored)."""
    from .test_reversed_train import _mirrored_profiles

    train = tb.Train([tb.Vehicle.from_library("ice3_trailer")], name="ICE 3 trailer")
    kwargs = dict(track=_mirrored_profiles(), options=tb.ISIOptions(tolerance=1e-7))
    both = _run(deck, [TrainRun(train, 60.0, track_line=0, direction=+1),
                       TrainRun(train, 60.0, track_line=1, direction=-1)], meeting_point=SPAN / 2, **kwargs)
    alone = _run(deck, [TrainRun(train, 60.0, track_line=0, direction=+1)], **kwargs)
    assert both.iteration.converged and both.iteration.passes > 1
    for c in (3, 1):  # rx, uy
        one = np.max(np.abs(alone.node_displacement[:, 0, c]))
        assert one > 0
        # 1e-10: round-off of the mirrored passes (measured 1e-14), far below the ISI tolerance
        assert np.max(np.abs(both.node_displacement[:, 0, c])) < 1e-10 * one
