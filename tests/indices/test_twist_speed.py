"""The deck-twist limit's speed class for a run of several trains or of a train that changes
speed: that of the highest speed any train runs at (EN 1990 A2.4.4.2.2 (1), Table A2.7: the limit
tightens with the speed, 4.5 mm per 3 m up to 120 km/h, 3.0 mm up to 200 km/h, 1.5 mm above; the
values docs/scenario.md [checks] cites), unless a line speed is given.

The limits are the standard's numbers, compared exactly (a table look-up, no arithmetic)."""

import math
import warnings

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.crossing import TrainRun
from trainbridge.indices.registry import BY_NAME
from trainbridge.motion import ConstantAcceleration

#: EN 1990 A2 Table A2.7, deck twist over 3 m [m]: V <= 120 km/h, 120 < V <= 200 km/h, V > 200 km/h
TWIST_UP_TO_120, TWIST_UP_TO_200, TWIST_ABOVE_200 = 4.5e-3, 3.0e-3, 1.5e-3
KMH = 1 / 3.6
DT = 5e-3  # the limit does not depend on the step; a coarse one keeps the runs short


@pytest.fixture(scope="module")
def double_track():
    """A 20 m simply supported box girder with two track lines 4.6 m apart (a meeting deck)."""
    section = tb.Section(E=3.4e10, nu=0.2, A=8.0, Iy=6.0, Iz=40.0, J=8.0, rho=2500.0, polar_inertia=2500.0 * 46.0,
                         name="box")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        bridge = tb.Bridge.girder([20.0], 8, section, track_eccentricity=2.3, track_height=1.5, name="double track")
        bridge.set_rayleigh_damping(ratio=0.02)
        bridge.add_track_line(bridge.track_lines[0].nodes, eccentricity=-2.3, height=1.5, half_gauge=0.75,
                              name="track 2")
    return bridge


@pytest.fixture(scope="module")
def short_train():
    return tb.Train.hslm_a(N=3, D=18.0, d=2.0, P=170e3)  # three coaches of moving forces: a short crossing


def _run(bridge, train, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        return tb.simulate(bridge, train, dt=DT, record_nodes=[int(n) for n in bridge.track_lines[0].nodes],
                           **kwargs)


def _limits(result, line_speed=None):
    """The twist limit of the check (its Evaluation) and of the sweep's reference (limit_for)."""
    index = BY_NAME["deck_twist"]
    return index.evaluate(result, "EN", line_speed=line_speed).limit, index.limit_for(result, "EN",
                                                                                      line_speed=line_speed)


@pytest.mark.parametrize("order", [(100.0, 250.0), (250.0, 100.0)])
def test_meeting_trains_take_the_class_of_the_faster(double_track, short_train, order):
    """Trains at 100 and 250 km/h on the two tracks: the > 200 km/h limit, whichever is train 1
    (``result.speed`` is train 1's); a line speed of 160 km/h still sets its own class."""
    runs = [TrainRun(short_train, order[0] * KMH, track_line=0, direction=+1),
            TrainRun(short_train, order[1] * KMH, track_line=1, direction=-1)]
    both = _run(double_track, runs, speed=None, meeting_point=10.0)
    assert both.speed == pytest.approx(order[0] * KMH)  # train 1's: not what sets the class
    assert _limits(both) == (TWIST_ABOVE_200, TWIST_ABOVE_200)
    assert _limits(both, line_speed=160 * KMH) == (TWIST_UP_TO_200, TWIST_UP_TO_200)


def test_a_braking_train_takes_the_class_of_its_highest_speed(double_track, short_train):
    """A train braking from 250 to 150 km/h on the deck: the > 200 km/h class, not that of the
    speed it ends at; and a braking train meeting a train at 100 km/h (train 1) does the same."""
    braking = ConstantAcceleration(250 * KMH, -8.0, final_speed=150 * KMH)  # 150 km/h after 3.5 s, 190 m
    alone = _run(double_track, short_train, speed=None, motion=braking)
    assert alone.speeds.max() == pytest.approx(250 * KMH) and alone.speeds.min() == pytest.approx(150 * KMH)
    assert _limits(alone) == (TWIST_ABOVE_200, TWIST_ABOVE_200)
    runs = [TrainRun(short_train, 100 * KMH, track_line=0, direction=+1),
            TrainRun(short_train, motion=braking, track_line=1, direction=-1)]
    meeting = _run(double_track, runs, speed=None, meeting_point=10.0)
    assert meeting.metadata["trains"][1]["speed"] is None  # a train with a motion has no one speed
    assert _limits(meeting) == (TWIST_ABOVE_200, TWIST_ABOVE_200)


def test_one_train_at_constant_speed_keeps_its_own_class(double_track, short_train):
    """The rule changes nothing for one train at one speed: 150 km/h is in the 120..200 km/h class."""
    assert _limits(_run(double_track, short_train, speed=150 * KMH)) == (TWIST_UP_TO_200, TWIST_UP_TO_200)


def test_the_sweep_per_case_limit_keeps_each_case_class(double_track, short_train):
    """A sweep's per-case twist limit recomputed for other checks (here another limit of another
    index, which leaves the twist at its default): each case keeps the class of its own highest
    train speed, which its stored limit encodes, not the class of the case's speed (train 1's)."""
    index = BY_NAME["deck_twist"]
    own = {"code": "EN", "limits": {"deck_twist": None}, "line_speed": None}
    asked = {"code": "EN", "limits": {"deck_twist": None, "deck_acceleration": 5.0}, "line_speed": None}
    speeds = np.array([100.0, 150.0, 250.0]) * KMH  # train 1's speed per case
    stored = np.array([TWIST_ABOVE_200, TWIST_ABOVE_200, TWIST_ABOVE_200])  # a train 2 at 250 km/h in each case
    np.testing.assert_array_equal(index.case_limits(stored, speeds, own, asked), stored)
    missing = np.array([math.nan, TWIST_ABOVE_200, math.nan])  # no stored limit: the case speed's class
    np.testing.assert_array_equal(index.case_limits(missing, speeds, own, asked),
                                  [TWIST_UP_TO_120, TWIST_ABOVE_200, TWIST_ABOVE_200])
    line = dict(asked, line_speed=160 * KMH)  # a line speed sets the class of every case
    np.testing.assert_array_equal(index.case_limits(stored, speeds, own, line), [TWIST_UP_TO_200] * 3)
    given = dict(asked, limits={"deck_twist": 2e-3})
    np.testing.assert_array_equal(index.case_limits(stored, speeds, own, given), [2e-3] * 3)
