"""Errors carry structured context (``err.context``: file, key, step, time ...) besides their
message, so that a handler reads what went wrong instead of parsing the text (docs/conventions.md,
"Errors and their context"). The expected values are the inputs each case gives."""

import pickle

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.errors import (ConvergenceError, InputError, NoSpaceError, SolverError, SubsystemError,
                                TrainbridgeError)
from trainbridge.scenario import ScenarioError, load_scenario_text


def test_context_comes_from_keywords_and_leaves_the_message_as_it_is():
    err = InputError("track: dx too coarse", key="dx", file="a.toml", row=None)
    assert str(err) == "track: dx too coarse"
    assert err.context == {"key": "dx", "file": "a.toml"}  # None means "not known": left out
    assert TrainbridgeError("plain").context == {}
    assert err.with_context(row=3) is err and err.context["row"] == 3


@pytest.mark.parametrize("err", [
    InputError("bad value", key="bridge.spans"),
    NoSpaceError("disk full", "/tmp/out", file="/tmp/out/case.nc"),
    ConvergenceError("no convergence", history=[1.0, 0.5], step=12),
    SubsystemError("pass failed", "bridge", "ISI pass 3", cause=SolverError("NaN", step=7, time=0.0035)),
    ScenarioError("/x/s.toml", "analysis.dt", "negative", "a time step > 0", more=["(in the model file)"], row=2),
])
def test_context_and_attributes_cross_process_boundaries(err):
    """A sweep worker's error reaches the parent through pickle with its message, class and context."""
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is type(err) and str(back) == str(err) and back.context == err.context
    for name in ("directory", "history", "subsystem", "label", "key", "expected"):
        assert getattr(back, name, None) == getattr(err, name, None)


def test_a_subsystem_error_has_the_context_of_the_error_inside_the_pass():
    inner = SolverError("bridge pass: the response became non-finite at step 7", step=7, time=0.0035)
    outer = SubsystemError("bridge subsystem 'b', ISI pass 1: the pass failed", "b", "ISI pass 1", cause=inner)
    assert outer.context == {"step": 7, "time": 0.0035}


SCENARIO = """
[bridge]
spans = [15.0]
[bridge.section]
E = 3.5e10
nu = 0.2
A = 6.8
Iy = 0.409
Iz = 36.3
J = 1.2
rho = 2500.0
polar_inertia = 9.2e4
[bridge.damping]
ratio = 0.02
[train]
library = "hslm_a1"
[analysis]
speed_kmh = 300
speeds_kmh = [300, 310]
"""


def test_a_scenario_error_names_file_and_key_in_its_context(tmp_path):
    path = tmp_path / "two_speed_keys.toml"
    with pytest.raises(ScenarioError) as caught:
        load_scenario_text(SCENARIO, path)
    err = caught.value
    assert err.context["file"] == str(path) and err.context["key"] == "analysis.speeds_kmh"
    assert str(err).startswith(f"{path}: analysis.speeds_kmh: given together with analysis.speed_kmh")


@pytest.mark.parametrize("kwargs, key", [
    (dict(length=100.0, dx=5.0, band=(2.0, 50.0)), "dx"),  # dx must be below lambda_min / 2 = 1 m
    (dict(length=100.0, dx=-0.25, band=(2.0, 50.0)), "dx"),
    (dict(length=100.0, dx=0.25, band=(50.0, 2.0)), "band"),  # lambda_min above lambda_max
])
def test_a_track_sample_error_names_its_parameter(kwargs, key):
    with pytest.raises(InputError) as caught:
        tb.irregularity.generate_profile("german_low", seed=1, **kwargs)
    assert caught.value.context["key"] == key


@pytest.mark.parametrize("args, kwargs, key", [
    ((20.0, 1.5), dict(final_speed=10.0), "final_speed"),  # accelerating to a lower speed
    ((20.0, -1.0), dict(final_speed=30.0), "final_speed"),  # braking to a higher one
    ((20.0, 50.0), {}, "acceleration"),  # beyond any train
    ((-5.0, 1.0), {}, "initial_speed"),
])
def test_a_motion_error_names_its_parameter(args, kwargs, key):
    from trainbridge.motion import ConstantAcceleration

    with pytest.raises(InputError) as caught:
        ConstantAcceleration(*args, **kwargs)
    assert caught.value.context["key"] == key


def test_a_failed_sweep_case_records_the_context_as_json():
    """The manifest (JSON) keeps the context of a failed case's error: numpy numbers as numbers,
    anything else as its text."""
    import json

    from trainbridge.errors import json_context

    err = SolverError("bridge pass: non-finite", step=np.int64(64), time=np.float64(0.064), file=None,
                      where=("a", 1))
    record = json_context(err)
    assert record == {"step": 64, "time": 0.064, "where": "('a', 1)"}
    assert json.loads(json.dumps(record)) == record
    assert json_context(ValueError("not ours")) == {}


def test_a_pass_that_blows_up_says_at_which_step_and_time():
    """The compiled core's bridge pass reports the step and time of a non-finite response in the
    error's context (the bindings' translation), the same numbers as its message. A load of
    1e300 N on a girder of 1e-10 kg/m overflows the accelerations at once (1e300 / 1e-9 kg > the
    largest double), so the first check, at step 0, finds it."""
    section = tb.Section(E=1e10, A=1e-8, Iy=1e-8, Iz=1e-8, J=1e-8, rho=1e-2, nu=0.2, polar_inertia=1e-6)
    bridge = tb.Bridge.girder([10.0], 4, section)
    dt = 1e-3
    position = np.full((3, 1), 5.0)
    forces = np.zeros((3, 1, 4))
    forces[:, :, :2] = 1e300
    with pytest.raises(SolverError) as caught:
        bridge.run_moving_loads(dt, position, forces, speed=0.0, check_dt=False)
    err = caught.value
    assert "non-finite at step" in str(err)
    step = err.context["step"]
    assert f"at step {step} (t = {step * dt:g} s)" in str(err)
    assert err.context["time"] == pytest.approx(step * dt, rel=1e-12)  # the same product as the message's
