"""A train in motion (trainbridge.motion) in the layout of several trains: the plan's positions,
speeds and accelerations of every wheelset against the closed form of constant acceleration
s(t) = s0 + d (v0 t + a t²/2) (d the direction), and the meeting point found for it."""

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.crossing import TrainRun, plan_trains
from tolerances import ROUND_OFF

motion = pytest.importorskip("trainbridge.motion")

DT = 2e-3


def test_a_braking_train_meets_a_train_at_constant_speed(deck, hslm):
    v0, a = 70.0, -0.8  # m/s, m/s²: braking, never below 50 m/s within the run
    runs = [TrainRun(hslm, motion=motion.ConstantAcceleration(v0, a, final_speed=50.0), track_line=0, direction=+1),
            TrainRun(hslm, 60.0, track_line=1, direction=-1)]
    offsets = np.asarray(hslm.axle_positions, dtype=float)
    plan = plan_trains(tb.FEBridge(deck), runs, [offsets] * 2, DT, meeting_point=12.0)
    s1, s2 = plan.train_slices
    t = plan.time
    t1 = (50.0 - v0) / a  # when the braking ends
    tau = np.minimum(t, t1)
    travel = v0 * tau + 0.5 * a * tau**2 + 50.0 * np.maximum(t - t1, 0.0)
    front0 = plan.positions[0, s1.start]
    # closed form to round-off (1e-9 m: sums of O(100 m) terms)
    np.testing.assert_allclose(plan.positions[:, s1], front0 + travel[:, None] - offsets[None, :], rtol=0, atol=1e-9)
    np.testing.assert_allclose(plan.speeds[:, s1.start], v0 + a * tau, rtol=0, atol=ROUND_OFF)
    np.testing.assert_allclose(plan.accelerations[:, s1.start], np.where(t < t1, a, 0.0), rtol=0, atol=ROUND_OFF)
    assert plan.has_acceleration
    # the vehicles' own plan runs forwards at the motion's speeds
    own = plan.train_plans[0]
    np.testing.assert_allclose(own.speeds[:, 0], v0 + a * tau, rtol=0, atol=ROUND_OFF)
    # the fronts side by side at 12 m at one instant (within a step's travel)
    k = int(np.argmin(np.abs(plan.positions[:, s1.start] - 12.0)))
    assert abs(plan.positions[k, s2.start] - 12.0) < 70.0 * DT
    assert abs(plan.positions[k, s1.start] - 12.0) < 70.0 * DT


def test_a_train_that_stops_before_the_meeting_point_is_an_error(deck, hslm):
    # 20 m/s braking at 5 m/s² stops after 40 m, 62 m before the meeting point would be reached
    stopping = TrainRun(hslm, motion=motion.ConstantAcceleration(20.0, -5.0), track_line=0)
    other = TrainRun(hslm, 60.0, track_line=1, direction=-1)
    with pytest.raises(tb.InputError, match="does not travel the 62 m to the meeting point"):
        plan_trains(tb.FEBridge(deck), [stopping, other], [hslm.axle_positions] * 2, DT, meeting_point=12.0)
    with pytest.raises(tb.InputError, match="to leave its track line"):
        plan_trains(tb.FEBridge(deck), [stopping, other], [hslm.axle_positions] * 2, DT)
