"""One bridge pass of the live OpenSees girder against our own FE bridge on the same model, and
the reset between passes (docs/external-bridges.md, "OpenSees")."""

import numpy as np
import pytest
from opensees_helpers import opensees_bridge, own_girder

from trainbridge.subsystems import BridgeLoad, FEBridge, RunPlan
from tolerances import ROUND_OFF

ELEMENTS = 8  # per span


def crossing(bridge, dt=1e-3, record_nodes=()):
    """Two wheelsets (P_left 80 kN, P_right 60 kN, H 5 kN on each rail) at 300 km/h over the three
    spans: vertical bending, torsion (eccentric track and unequal rails) and lateral bending."""
    plan = RunPlan.for_crossing(bridge.track_line_extent(0), [0.0, 2.5], 300 / 3.6, dt, approach=2.0, tail=0.3)
    forces = np.zeros((plan.n_samples, 2, 4))
    forces[..., :] = (8e4, 6e4, 5e3, 5e3)
    return BridgeLoad.build(plan.dt, plan.positions, forces, speed=np.full(plan.positions.shape, plan.speed),
                            record_nodes=record_nodes, label="test pass")


@pytest.fixture(scope="module")
def twin(girder_model):
    """The companion-element variant: the exact twin of Bridge.girder (test_opensees_model.py)."""
    bridge = opensees_bridge(girder_model, ELEMENTS, torsional_inertia="companion")
    yield bridge
    bridge.close()


def test_pass_equals_our_fe_bridge(twin, girder_model):
    """The same discrete model (same element matrices, K, M, C equal to 1e-12; Newmark average
    acceleration on the same grid; the same Hermite deck interpolation and consistent nodal loads),
    solved by OpenSees and by our CHOLMOD integrator: every deck channel under the wheels and the
    record nodes' histories agree to 1e-8 of the channel's peak (rounding of two solvers over
    ~1500 steps; any modelling or sign difference would show at 1e-2 or more)."""
    load = crossing(twin, record_nodes=(104, 204))
    ours = FEBridge(own_girder(girder_model, ELEMENTS))
    own_load = BridgeLoad.build(load.dt, load.position, load.forces, speed=load.speed, record_nodes=(4, 13))
    theirs, reference = twin.run_pass(load), ours.run_pass(own_load)
    for k, channel in enumerate(reference.CHANNELS):
        peak = np.abs(reference.contact_motion[:, :, k]).max()
        assert peak > 0, channel
        assert np.abs(theirs.contact_motion[:, :, k] - reference.contact_motion[:, :, k]).max() <= 1e-8 * peak, channel
    for key in ("node_displacement", "node_acceleration"):
        ref = getattr(reference, key)
        assert np.abs(getattr(theirs, key) - ref).max() <= 1e-8 * np.abs(ref).max(), key


def test_pass_equals_imported_matrices(twin):
    """OpenSees' pass equals our integration of the K, M, C OpenSees itself prints (export_matrices
    -> load_bridge -> Bridge.from_matrices): the second method inside the project on the very same
    matrices; 1e-8 of each channel's peak as above."""
    from trainbridge.interop.bridges import load_bridge

    imported = FEBridge(load_bridge(twin.export_matrices()))
    load = crossing(twin)
    theirs, reference = twin.run_pass(load), imported.run_pass(load)
    for k, channel in enumerate(reference.CHANNELS):
        peak = np.abs(reference.contact_motion[:, :, k]).max()
        assert np.abs(theirs.contact_motion[:, :, k] - reference.contact_motion[:, :, k]).max() <= 1e-8 * peak, channel


def test_reset_returns_the_domain_to_rest(girder_model):
    """After a pass every node is at rest at t = 0 (removed patterns and series, wipeAnalysis,
    setTime(0), reset), and the same pass again gives the same histories bit for bit: nothing of
    the first pass is left in the domain (a lingering load or state would change the second)."""
    bridge = opensees_bridge(girder_model, 4)
    try:
        load = crossing(bridge, dt=2e-3, record_nodes=(102,))
        first = bridge.run_pass(load)
        assert bridge.at_rest()
        half = BridgeLoad.build(load.dt, load.position, 0.5 * load.forces, speed=load.speed, record_nodes=(102,))
        second = bridge.run_pass(half)
        again = bridge.run_pass(load)
        assert np.array_equal(first.contact_motion, again.contact_motion)
        assert np.array_equal(first.node_displacement, again.node_displacement)
        # linear: half the load, half the response (1e-12: rounding)
        np.testing.assert_allclose(second.contact_motion, 0.5 * first.contact_motion, rtol=0,
                                   atol=ROUND_OFF * np.abs(first.contact_motion).max())
    finally:
        bridge.close()
