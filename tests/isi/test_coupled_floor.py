"""The coupled solver's car-body floor accelerations come from its own DOF accelerations through the
vehicle model's floor map (no second vehicle pass). Reference: the vehicles' own pass over the
coupled run's rail excitation (irregularity + deck motion), which integrates the same state again
and applies its floor map inside the C++ pass: equal to 1e-12 of the peak (two integrations of one
linear system differ by round-off only; measured 1e-15 on the ICE3 case)."""

from __future__ import annotations

import numpy as np

import trainbridge as tb
from trainbridge.subsystems import TrainSubsystem
from tolerances import ROUND_OFF


def test_coupled_floor_accelerations_equal_a_vehicle_pass_over_the_coupled_excitation():
    section = tb.Section(E=3.45e10, nu=0.2, A=7.0, Iy=8.0, Iz=60.0, J=15.0, rho=2500.0, polar_inertia=1.7e5,
                         added_mass=10e3)
    bridge = tb.Bridge.girder([20.0, 20.0], 8, section, damping=0.02)
    train = tb.Train([tb.Vehicle.from_library("ice3_motor"), tb.Vehicle.from_library("ice3_trailer")])
    track = tb.generate_profile("german_low", length=400.0, dx=0.25, band=(2.0, 80.0), seed=5, x_start=-120.0)
    points = [[8.0, 0.0], [-8.0, 0.5]]
    v = 250 / 3.6
    result = tb.simulate(bridge, train, v, track=track, method="coupled", approach=25.0, tail=0.3,
                         floor_points=points)
    slices = TrainSubsystem(train).vehicle_slices
    excitations = [np.ascontiguousarray(result.rail_excitation[:, sl, :]) for sl in slices]
    reference = train.run(excitations, result.speed, result.dt, keep_dofs=False, floor_points=points,
                          check_wheel_loads=False)
    for history, ref in zip(result.vehicles, reference):
        assert history.floor_accelerations.shape == ref.floor_accelerations.shape == (len(result.time), 2, 2)
        np.testing.assert_array_equal(history.floor_points, np.asarray(points))
        scale = np.abs(ref.floor_accelerations).max()
        assert np.abs(history.floor_accelerations - ref.floor_accelerations).max() <= ROUND_OFF * scale
