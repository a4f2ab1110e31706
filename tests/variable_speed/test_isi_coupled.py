"""A creep-damped 3D car braking over a girder: the ISI converges to the coupled solver's solution
(the coupled solver is the discrete fixed point the ISI iterates to: Zhang & Xia 2013, the ISI
changes the solution procedure, not the discrete solution), with and without the longitudinal
load transfer, on the same irregular track."""

import warnings
from pathlib import Path

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.isi import ISIOptions
from trainbridge.motion import ConstantAcceleration
from trainbridge.scenario import load_scenario

DATA = Path(__file__).parent / "data"


@pytest.mark.parametrize("longitudinal_force", ["ignore", "include"])
def test_isi_reaches_the_coupled_solution(longitudinal_force):
    s = load_scenario(DATA / "braking.toml")
    bridge, train = s.build_bridge(), s.build_train()
    track = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=200.0, dx=0.25,
                                band=(2.0, 80.0), seed=3, x_start=-50.0)
    kw = dict(motion=ConstantAcceleration(200 / 3.6, -1.2), longitudinal_force=longitudinal_force, track=track,
              dt=1e-3, approach=10.0, tail=0.2, record_nodes=s.record_nodes())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        isi = tb.simulate(bridge, train, None, method="isi", options=ISIOptions(tolerance=1e-9), **kw)
        coupled = tb.simulate(bridge, train, None, method="coupled", **kw)
    assert isi.iteration.converged
    # ISI tolerance 1e-9 on the force residual: the histories agree to 1e-6 of their dynamic range
    dyn = coupled.forces - coupled.static_forces[None]
    assert np.max(np.abs(isi.forces - coupled.forces)) <= 1e-6 * np.max(np.abs(dyn))
    w = coupled.node_displacement[:, :, 2]
    assert np.max(np.abs(isi.node_displacement[:, :, 2] - w)) <= 1e-6 * np.max(np.abs(w))
    np.testing.assert_array_equal(isi.speeds, coupled.speeds)
    # lateral creep forces exist (the 1/V terms are at work) and the load transfer shows when included
    assert np.max(np.abs(coupled.forces[:, :, 2:])) > 100.0
    front_minus_rear = (coupled.forces[:, 0, :2].sum(axis=1) - coupled.forces[:, -1, :2].sum(axis=1)).mean()
    static_diff = coupled.static_forces[0, :2].sum() - coupled.static_forces[-1, :2].sum()
    shift = front_minus_rear - static_diff
    assert (shift > 1e3) if longitudinal_force == "include" else (abs(shift) < 1e3)
