"""Two trains meeting on a linear bridge under moving forces = the sum of each alone.

Reference: the superposition principle of linear structural dynamics (e.g. Clough & Penzien,
Dynamics of Structures, 2nd ed. 1993, §1-5: a linear system's response to a sum of loads is the
sum of its responses), an independent statement of what the bridge pass with all wheelsets of
both trains must give: the same grid, the same starts, each train alone."""

import warnings

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.crossing import TrainRun

from .conftest import midspan_node

DT = 2e-3  # s; both runs on one grid, so the comparison needs no interpolation


def _runs(hslm, **first):
    return [TrainRun(hslm, 80.0, track_line=0, direction=+1, **first),
            TrainRun(hslm, 70.0, track_line=1, direction=-1)]


@pytest.mark.parametrize("modes", [None, 8])
def test_meeting_equals_the_sum_of_each_train_alone(deck, hslm, modes):
    node = midspan_node(deck)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        both = tb.simulate(deck, _runs(hslm), None, dt=DT, meeting_point=9.0, record_nodes=[node], modes=modes)
        starts = [t["front_at_t0"] for t in both.metadata["trains"]]
        # each alone with a longer tail: its free vibration after it has left goes on in the meeting run
        alone = [tb.simulate(deck, [TrainRun(hslm, speed, track_line=line, direction=d, front_at_t0=x0)], None,
                             dt=DT, record_nodes=[node], modes=modes, tail=2.0)
                 for (speed, line, d), x0 in zip(((80.0, 0, +1), (70.0, 1, -1)), starts)]
    n = both.time.size
    assert all(r.time.size >= n for r in alone)
    for key in ("node_displacement", "node_acceleration"):
        total = sum(getattr(r, key)[:n] for r in alone)
        assert np.max(np.abs(total[:, 0, 2])) > 0
        # round-off: one linear pass against two, the same factor (1e-9 of the peak: 10^6 eps)
        scale = np.max(np.abs(total), axis=(0, 1))
        err = np.max(np.abs(getattr(both, key) - total), axis=(0, 1))
        assert np.all(err <= 1e-9 * np.max(scale)), (key, err, scale)
    # the wheelsets keep their trains' layout: train 1's positions increase, train 2's decrease
    w = np.asarray(both.metadata["wheelset_train"])
    assert np.all(np.diff(both.wheelset_position[:, w == 0], axis=0) > 0)
    assert np.all(np.diff(both.wheelset_position[:, w == 1], axis=0) < 0)
    assert both.metadata["wheelset_track_line"] == [0] * hslm.n_axles + [1] * hslm.n_axles


def test_fronts_meet_at_the_meeting_point(deck, hslm):
    """The meeting point is where the fronts are side by side (docs/meeting.md): at the meeting
    instant both leading wheelsets are at the given abscissa (to the travel of one step)."""
    plan = tb.crossing.plan_trains(tb.FEBridge(deck), _runs(hslm), [hslm.axle_positions] * 2, DT,
                                   meeting_point=9.0)
    s = plan.train_slices
    gap = plan.positions[:, s[0].start] - plan.positions[:, s[1].start]
    k = int(np.argmin(np.abs(gap)))
    assert abs(plan.positions[k, s[0].start] - 9.0) < 80.0 * DT
    assert abs(plan.positions[k, s[1].start] - 9.0) < 80.0 * DT
    # the later train to arrive (70 m/s from 74 m) starts at the approach; the other further back
    assert plan.positions[0, s[1].start] == pytest.approx(24.0 + 50.0)
    assert plan.positions[0, s[0].start] < -50.0
    assert plan.speeds[0, s[1].start] == -70.0
    assert plan.train_plans[1].speed == 70.0  # its vehicles run forwards in their own frame


def test_the_run_ends_when_every_train_has_left_its_line_plus_the_tail(deck, hslm):
    plan = tb.crossing.plan_trains(tb.FEBridge(deck), _runs(hslm), [hslm.axle_positions] * 2, DT,
                                   meeting_point=9.0, tail=1.0)
    on = (plan.positions >= 0.0) & (plan.positions <= 24.0)
    last_on = int(np.nonzero(on.any(axis=1))[0][-1])
    # the last axle leaves between sample last_on and the next, and the end is rounded up to a
    # whole step: t_end - tail lies within two steps after the last sample with an axle on the line
    assert 0.0 <= plan.time[-1] - 1.0 - plan.time[last_on] <= 2 * DT + 1e-12


def test_load_effects_of_a_meeting_are_the_sum_of_each_train_alone(deck, hslm):
    """Bending moment, shear force and torsional moment at midspan (element end forces of the
    linear FE bridge): superposition as above, the quasi-static effects too."""
    pytest.importorskip("trainbridge.load_effects")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        both = tb.simulate(deck, _runs(hslm), None, dt=DT, meeting_point=9.0, sections=["midspans"])
        starts = [t["front_at_t0"] for t in both.metadata["trains"]]
        alone = [tb.simulate(deck, [TrainRun(hslm, speed, track_line=line, direction=d, front_at_t0=x0)], None,
                             dt=DT, tail=2.0, sections=["midspans"])
                 for (speed, line, d), x0 in zip(((80.0, 0, +1), (70.0, 1, -1)), starts)]
    n = both.time.size
    got = both.load_effects.values
    total = sum(r.load_effects.values[:n] for r in alone)
    scale = np.max(np.abs(total), axis=(0, 1))
    components = list(both.load_effects.components)
    assert scale[components.index("bending_moment")] > 0 and scale[components.index("torsional_moment")] > 0
    # round-off, as for the displacements (1e-9 of each component's peak)
    assert np.all(np.max(np.abs(got - total), axis=(0, 1)) <= 1e-9 * scale), components
