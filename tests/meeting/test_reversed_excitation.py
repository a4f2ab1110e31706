"""The rail excitation of a train in −X: every rate is the time derivative of its value.

Reference: the chain rule checked against central differences of the value history itself
(second order: error ≈ h² r‴/6 with h the travel per step), independent of the closed-form rates
the layout computes (ṙ = r′ ṡ, r̈ = r″ ṡ² + r′ s̈ with ṡ < 0), and the mirror of the forward run:
the reversed train at s(t) reads the profile where the forward train reads it at the mirrored
time, so the values agree and the first rates change sign."""

import numpy as np

import trainbridge as tb
from trainbridge.crossing import TrainRun, TrainsSubsystem, plan_trains
from trainbridge.irregularity.profile import SampledProfile
from tolerances import ROUND_OFF

DT = 1e-3
SPEED = 50.0


def _profile():
    x = np.arange(-200.0, 300.0 + 1e-9, 0.25)
    vertical = 2e-3 * np.sin(2 * np.pi * x / 31.0) + 1e-3 * np.sin(2 * np.pi * x / 11.0 + 0.4)
    cross = 1.5e-3 * np.sin(2 * np.pi * x / 17.0 + 0.7)
    alignment = 2e-3 * np.sin(2 * np.pi * x / 23.0 + 2.0)
    return SampledProfile.from_components(x, vertical, cross, alignment, np.zeros_like(x))


def test_rates_are_the_time_derivatives_of_the_values(deck):
    train = tb.Train([tb.Vehicle.from_library("ice3_trailer")])
    runs = [TrainRun(train, SPEED, track_line=1, direction=-1)]
    vehicles = TrainsSubsystem(runs)
    plan = plan_trains(tb.FEBridge(deck), runs, [vehicles.trains[0].wheelset_offsets], DT)
    e = vehicles.rigid_track_excitation(plan, _profile())
    assert np.all(plan.speeds < 0)
    for c in (0, 3, 6):
        value, rate, acc = e[:, :, c], e[:, :, c + 1], e[:, :, c + 2]
        d1 = (value[2:] - value[:-2]) / (2 * DT)
        d2 = (value[2:] - 2 * value[1:-1] + value[:-2]) / DT**2
        # h = 5 cm of travel per step against wavelengths >= 11 m: (2 pi h / 11 m)^2 / 6 = 1.4e-5
        # relative, and the spline of the sampled profile (0.25 m) holds its third derivative to
        # a few per cent: 1e-3 of the peak rate is a safe bound that a sign error (2x) cannot meet
        assert np.max(np.abs(d1 - rate[1:-1])) < 1e-3 * np.max(np.abs(rate))
        assert np.max(np.abs(d2 - acc[1:-1])) < 1e-2 * np.max(np.abs(acc))
        assert np.max(np.abs(rate)) > 0


def test_the_same_train_in_plus_x_reads_the_profile_through_the_fast_path(deck):
    """The general path (evaluate_components and the chain rule) against the series/grid fast
    path of a train in +X at constant speed: two evaluations of the same excitation."""
    from trainbridge.crossing import excitation_along

    train = tb.Train([tb.Vehicle.from_library("ice3_trailer")])
    runs = [TrainRun(train, SPEED, track_line=0, direction=+1)]
    vehicles = TrainsSubsystem(runs)
    plan = plan_trains(tb.FEBridge(deck), runs, [vehicles.trains[0].wheelset_offsets], DT)
    profile = _profile()
    fast = vehicles.rigid_track_excitation(plan, profile)
    b0 = train.vehicles[0].b0
    general = excitation_along(plan.positions, plan.speeds, plan.accelerations, b0, profile)
    np.testing.assert_allclose(general, fast, rtol=0, atol=ROUND_OFF * np.max(np.abs(fast)) + 1e-15)
