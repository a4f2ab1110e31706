"""Bad input of several trains: a clear InputError naming the train (from 1) and the problem."""

import pytest

import trainbridge as tb
from trainbridge.crossing import TrainRun


def test_train_run_checks_its_fields(hslm):
    with pytest.raises(tb.InputError, match="exactly one of speed"):
        TrainRun(hslm)
    with pytest.raises(tb.InputError, match="speed must be a positive number"):
        TrainRun(hslm, -3.0)
    with pytest.raises(tb.InputError, match=r"direction must be \+1"):
        TrainRun(hslm, 50.0, direction=0)
    with pytest.raises(tb.InputError, match=r"direction must be \+1"):
        TrainRun(hslm, 50.0, direction=True)
    with pytest.raises(tb.InputError, match="track_line must be a track line index"):
        TrainRun(hslm, 50.0, track_line=-1)
    with pytest.raises(tb.InputError, match="motion must have position"):
        TrainRun(hslm, motion=object())
    with pytest.raises(tb.InputError, match="train must be a trainbridge.Train"):
        TrainRun("ice", 50.0)


def test_simulate_with_several_trains_says_what_is_wrong(deck, hslm):
    runs = [TrainRun(hslm, 80.0, track_line=0), TrainRun(hslm, 80.0, track_line=1, direction=-1)]
    with pytest.raises(tb.InputError, match="train 2 .*track_line 5 does not exist; the bridge has 2"):
        tb.simulate(deck, [runs[0], TrainRun(hslm, 80.0, track_line=5)], None)
    with pytest.raises(tb.InputError, match="method='coupled' integrates one train"):
        tb.simulate(deck, runs, None, method="coupled")
    with pytest.raises(tb.InputError, match="each train has its own speed"):
        tb.simulate(deck, runs, 80.0)
    with pytest.raises(tb.InputError, match=r"train\(s\) \[1\] also give front_at_t0"):
        tb.simulate(deck, [TrainRun(hslm, 80.0, front_at_t0=-60.0), runs[1]], None, meeting_point=12.0)
    with pytest.raises(tb.InputError, match="meeting_point places several trains"):
        tb.simulate(deck, hslm, 80.0, meeting_point=12.0)
    with pytest.raises(tb.InputError, match="track: a mapping of track line index"):
        tb.simulate(deck, runs, None, track={"line 1": None})


def test_a_profile_too_short_for_one_train_names_it(deck, hslm):
    import numpy as np
    from trainbridge.irregularity.profile import SampledProfile

    x = np.linspace(-100.0, 40.0, 561)
    zero = np.zeros_like(x)
    short = SampledProfile.from_components(x, zero, zero, zero, zero)
    runs = [TrainRun(hslm, 80.0, track_line=0), TrainRun(hslm, 80.0, track_line=1, direction=-1)]
    with pytest.raises(tb.InputError, match=r"track of train 2 \('hslm_a1', track line 2\): the irregularity profile"):
        tb.simulate(deck, runs, None, track={0: None, 1: short})
