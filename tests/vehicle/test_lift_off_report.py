"""One lift-off report: a negative wheel load P is contact loss, which the linear wheel-rail contact
cannot represent, and every solver says so in the words of the C++ check
(``vehicle::check_wheel_loads``, cpp/src/vehicle/vehicle_step.cpp) that the vehicle integrator and
the coupled solver raise; the ISI driver checks its converged forces with the Python form of it
(trainbridge.subsystems.check_wheel_loads), which must give the same text for the same forces."""

from __future__ import annotations

import numpy as np
import pytest

import trainbridge as tb
from trainbridge import SolverError
from trainbridge.subsystems import TrainSubsystem, check_wheel_loads


def test_the_python_report_is_the_cpp_report_word_for_word():
    """The rail under wheelset 4 of car 3 of an ICE 3 accelerates down at 10 g from step 200: the
    C++ check of the vehicle integrator names that wheel; the Python check on the same forces (the
    run again without the C++ check) gives the identical message, and the step and time as context."""
    train = tb.Train.from_library("ice3_8car")
    V, dt = 50.0, 1e-3
    exc = train.rigid_track_excitations(V, dt, 300)
    exc[2][200:, 3, 2] = -100.0
    with pytest.raises(SolverError) as cpp:
        train.run(exc, V, dt)
    runs = train.run(exc, V, dt, check_wheel_loads=False)
    forces = np.concatenate([r.forces for r in runs], axis=1)  # (samples, every wheelset of the train, 4)
    time = np.arange(forces.shape[0]) * dt
    with pytest.raises(SolverError) as python:
        check_wheel_loads(TrainSubsystem(train), forces, time)
    assert str(python.value) == str(cpp.value)
    assert "vehicle 3 ('ice3_trailer') of train 'ice3_8car': " in str(python.value)  # the car, counted from 1
    step, w = python.value.context["step"], TrainSubsystem(train).vehicle_slices[2].start + 3  # car 3, wheelset 4
    assert python.value.context["time"] == time[step] and forces[step, w, :2].min() < 0
    assert np.all(forces[:step, :, :2] >= 0)  # the first step with a negative load, as the C++ check reads a run


def test_no_report_without_a_negative_load():
    train = tb.Train.from_library("ice3_8car")
    forces = np.ones((5, train.n_axles, 4))
    forces[:, :, 2:] = -1.0  # lateral forces of either sign are not a lift-off
    check_wheel_loads(TrainSubsystem(train), forces, np.arange(5) * 1e-3)


def test_isi_and_the_coupled_solver_give_the_one_report(harmonic_track):
    """A 2 t cart on a 5 mm, 2 m wavelength irregularity at 50 m/s (rail acceleration 5e-3 (2 pi 50 /
    2)^2 = 123 m/s2 against g) lifts its wheel off: the ISI driver (the Python check of the converged
    forces) and the coupled solver (the C++ check in its step) give the same message, word for word
    but for the last digits of the load: the two solve the same linear system, the ISI to its
    tolerance 1e-4 on the forces (relative to their dynamic part, about the static 19.6 kN wheel
    load here: 2 N; the load changes by kN per step at 25 Hz, so the step is the same)."""
    import re

    from trainbridge.samples import box_girder_3x32

    bridge = box_girder_3x32(6)
    cart = tb.Vehicle.sprung_masses(offsets=[0.0], sprung_mass=2000.0, stiffness=1e6, unsprung_mass=2000.0,
                                    name="light cart")
    train = tb.Train([cart], name="cart")
    reports, loads = {}, {}
    for method in ("isi", "coupled"):
        with pytest.raises(SolverError) as err:
            tb.simulate(bridge, train, 50.0, track=harmonic_track(2.0, vertical=5e-3), dt=1e-3, method=method)
        load = re.search(r"\(P = (\S+) N\)", str(err.value))
        assert load is not None, str(err.value)
        loads[method] = float(load.group(1))
        reports[method] = str(err.value).replace(load.group(1), "P")
    assert reports["isi"] == reports["coupled"]
    assert loads["isi"] < 0 and abs(loads["isi"] - loads["coupled"]) <= 2.0
    assert reports["isi"].startswith("vehicle 1 ('light cart') of train 'cart': left wheel of wheelset 1 lifts off")
