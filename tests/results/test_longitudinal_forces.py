"""The longitudinal forces of a braking run (``longitudinal_force = "include"``) in the results files.

The forces are the data under test, not a reference: what a file must give back is what the run
held, bit for bit (dtype, shape and bytes) in both formats, at the default precision float64.
"""

import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.motion import ConstantAcceleration
from trainbridge.results import read_dataset
from trainbridge.scenario import load_scenario

BRAKING = Path(__file__).parents[1] / "variable_speed" / "data" / "braking.toml"


@pytest.fixture(scope="module")
def braking():
    """One ICE3 motor car braking at 1.2 m/s² from 200 km/h over a 24 m girder (the case of
    tests/variable_speed/test_deck_longitudinal.py), one record node, the coupled solver."""
    s = load_scenario(BRAKING)
    bridge, train = s.build_bridge(), s.build_train()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        return tb.simulate(bridge, train, None, method="coupled", motion=ConstantAcceleration(200 / 3.6, -1.2),
                           longitudinal_force="include", dt=1e-3, approach=10.0, tail=0.2, record_nodes=[6])


@pytest.mark.parametrize("suffix", [".nc", ".npz"])
@pytest.mark.parametrize("compress", [False, True])
def test_longitudinal_forces_round_trip_bit_for_bit(braking, tmp_path, suffix, compress):
    held = braking.longitudinal_forces
    assert held is not None and held.shape == braking.wheelset_position.shape and np.any(held != 0)
    back = tb.Result.load(braking.save(tmp_path / f"braking{suffix}", compress=compress))
    assert back.longitudinal_forces.dtype == held.dtype and back.longitudinal_forces.shape == held.shape
    assert back.longitudinal_forces.tobytes() == held.tobytes()
    var = read_dataset(tmp_path / f"braking{suffix}")["longitudinal_forces"]
    assert var.dims == ("time", "wheelset") and var.attrs["units"] == "N"


def test_longitudinal_forces_belong_to_the_wheel_force_group(braking, tmp_path):
    """Left out with the wheel forces (``channels``), and absent, not zero, from a run without them."""
    back = tb.Result.load(braking.save(tmp_path / "no_forces.nc", channels=["deck", "contact"]))
    assert back.longitudinal_forces is None and back.forces is None
    kept = tb.Result.load(braking.save(tmp_path / "forces.npz", channels=["wheel_forces"]))
    assert kept.longitudinal_forces.tobytes() == braking.longitudinal_forces.tobytes()
    without = replace(braking, longitudinal_forces=None)
    assert "longitudinal_forces" not in read_dataset(without.save(tmp_path / "without.nc")).variables
    assert tb.Result.load(tmp_path / "without.nc").longitudinal_forces is None
