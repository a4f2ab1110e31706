"""DeckGeometry: the deck of a bridge solved elsewhere, verified against an own FE pass.

The reference is a second method inside the project: a Newmark pass of the own FE girder
(``Bridge.run_moving_loads``) reports the deck motion under every contact itself; the same pass's
recorded node histories, handed to ``DeckGeometry.contact_motion`` as another program's output
would be, must give that motion back. The nodal loads are checked against the loads the pass
applies (``contact_load_triplets``) and against statics: they sum to the wheel loads, and their
moments about the track axis to ``Mx = -(e + b0) P_left - (e - b0) P_right - h (H_left + H_right)``
(docs/conventions.md).
"""

import numpy as np
import pytest

from trainbridge import _core
from trainbridge.bridge import TrackLine
from trainbridge.bridge_import import DeckGeometry
from trainbridge.errors import InputError

from import_cases import ECCENTRICITY, HALF_GAUGE, HEIGHT, LABEL_OFFSET, box_girder, moving_wheelsets
from tolerances import ROUND_OFF

def deck_of(bridge):
    line = bridge.track_lines[0]
    nodes = np.array(sorted(set(line.nodes)))
    labels = nodes + LABEL_OFFSET
    track = TrackLine(tuple(np.asarray(line.nodes) + LABEL_OFFSET), line.start_abscissa, line.eccentricity,
                      line.height, line.half_gauge, "track")
    return nodes, DeckGeometry(labels, bridge.node_coordinates[nodes], [track], name="girder deck")


def test_contact_motion_from_node_histories_equals_the_pass():
    """Every track node's u, v, a of an FE pass through DeckGeometry.contact_motion gives the pass's
    own contact motion. Both evaluate N(s) q with its convective terms in the same order, so they
    agree to round-off: 1e-12 of each channel's peak."""
    bridge = box_girder()
    nodes, deck = deck_of(bridge)
    dt = 2e-3
    position, speed, forces = moving_wheelsets(dt)
    response = bridge.run_moving_loads(dt, position, forces, speed=speed, record_nodes=nodes.tolist(),
                                       record_velocity=True, check_dt=False)
    motion = deck.contact_motion(position, speed, None, 0, response.node_displacement, response.node_velocity,
                                 response.node_acceleration)
    assert motion.shape == response.contact_motion.shape
    peak = np.abs(response.contact_motion).max(axis=(0, 1))
    assert np.all(peak > 0)
    np.testing.assert_allclose(motion, response.contact_motion, rtol=0, atol=ROUND_OFF * peak.max())
    for channel in range(9):
        assert np.abs(motion[..., channel] - response.contact_motion[..., channel]).max() <= ROUND_OFF * peak[channel]
    # off the bridge (the second wheelset before it arrives) the deck is rigid
    assert np.all(motion[position[:, 1] < 0, 1] == 0.0)


def test_nodal_loads_are_the_loads_the_pass_applies_and_balance_the_wheel_forces():
    """nodal_loads equals contact_load_triplets of the own girder on its free DOFs, loads beyond them
    only on DOFs the girder holds fixed, and the loads are in equilibrium with the wheel forces:
    sum of uz = -(P_left + P_right), sum of rx = Mx of conventions.md (round-off: 1e-9 of 1e5 N)."""
    bridge = box_girder()
    nodes, deck = deck_of(bridge)
    dt = 2e-3
    position, _, forces = moving_wheelsets(dt)
    loads = deck.nodal_loads(dt, position, forces, track_line=0)
    ns = position.shape[0]
    assert loads.values.shape == (ns, loads.node_labels.size) and loads.components.shape == loads.node_labels.shape
    model = bridge.model
    dofs, samples, values = _core.bridge.contact_load_triplets(
        model=model, track_line=np.zeros(2, np.int32), position=position, forces=forces, longitudinal=None)
    reference = np.zeros((ns, model.n_free))
    np.add.at(reference, (samples, dofs), values)
    free = np.asarray(model.dof_map)[6 * (loads.node_labels - LABEL_OFFSET) + loads.components]
    np.testing.assert_array_equal(loads.values[:, free >= 0], reference[:, free[free >= 0]])
    loaded = np.unique(dofs)
    assert set(loaded) == set(free[free >= 0])  # the same loaded free DOFs, each once
    assert np.all(free[free < 0] == -1)  # the rest are girder supports
    on = (position >= 0) & (position <= 96.0)
    total_p = ((forces[..., 0] + forces[..., 1]) * on).sum(axis=1)
    mx = ((-(ECCENTRICITY + HALF_GAUGE) * forces[..., 0] - (ECCENTRICITY - HALF_GAUGE) * forces[..., 1]
           - HEIGHT * (forces[..., 2] + forces[..., 3])) * on).sum(axis=1)
    np.testing.assert_allclose(loads.values[:, loads.components == 2].sum(axis=1), -total_p, rtol=0, atol=1e-4)
    np.testing.assert_allclose(loads.values[:, loads.components == 3].sum(axis=1), mx, rtol=0, atol=1e-4)
    lateral = ((forces[..., 2] + forces[..., 3]) * on).sum(axis=1)
    np.testing.assert_allclose(loads.values[:, loads.components == 1].sum(axis=1), lateral, rtol=0, atol=1e-4)
    np.testing.assert_allclose(loads.time, np.arange(ns) * dt)


def test_linear_deck_without_rotations_reproduces_a_linear_field_and_lever_rule():
    """A deck whose nodes carry translations only (a shell mesh's deck line), interpolation="linear":
    a vertical field linear in x gives z = that field, z' its slope (exact: 1e-15), and a load P at
    xi splits P (1 - xi), P xi onto the two nodes (lever rule)."""
    x = np.array([0.0, 4.0, 10.0, 13.0])
    deck = DeckGeometry([7, 3, 11, 5], np.column_stack([x, np.zeros(4), np.zeros(4)]),
                        [TrackLine((7, 3, 11, 5), start_abscissa=0.0, interpolation="linear")])
    u = np.zeros((1, 4, 6))
    u[0, :, 2] = 1e-3 + 2e-4 * x
    u[0, :, 4] = 5.0  # a rotation the linear rule must not read
    s = np.array([[0.0, 2.5, 6.1, 12.9]])
    motion = deck.contact_motion(s, 10.0, None, 0, u, np.zeros_like(u), np.zeros_like(u))
    np.testing.assert_allclose(motion[0, :, 0], 1e-3 + 2e-4 * s[0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(motion[0, :, 1], 10.0 * 2e-4, rtol=0, atol=1e-15)
    loads = deck.nodal_loads(1e-3, [[6.1]], [[[40e3, 40e3, 0.0, 0.0]]])
    xi = (6.1 - 4.0) / 6.0
    vertical = loads.components == 2
    assert loads.node_labels[vertical].tolist() == [3, 11]
    np.testing.assert_allclose(loads.values[0, vertical], [-80e3 * (1 - xi), -80e3 * xi], rtol=1e-14)


def test_bad_deck_input_is_named():
    xyz = np.column_stack([np.arange(3.0), np.zeros(3), np.zeros(3)])
    with pytest.raises(InputError, match="label 4 appears more than once"):
        DeckGeometry([4, 4, 5], xyz, [TrackLine((4, 5))])
    with pytest.raises(InputError, match=r"track line 0: node 9 \(position 1\) is not a node"):
        DeckGeometry([4, 6, 5], xyz, [TrackLine((4, 9))])
    with pytest.raises(InputError, match="interpolation must be one of"):
        TrackLine((4, 5), interpolation="cubic")
    deck = DeckGeometry([4, 6, 5], xyz, [TrackLine((4, 6, 5))])
    with pytest.raises(InputError, match=r"u: expected shape \(2, 3, 6\)"):
        deck.contact_motion(np.zeros((2, 1)), 1.0, None, 0, np.zeros((2, 2, 6)), np.zeros((2, 3, 6)),
                            np.zeros((2, 3, 6)))
    with pytest.raises(InputError, match="track_line: indices must be integers in"):
        deck.nodal_loads(1e-3, np.zeros((2, 1)), np.zeros((2, 1, 4)), track_line=1)
    with pytest.raises(InputError, match="forces: expected shape"):
        deck.nodal_loads(1e-3, np.zeros((2, 1)), np.zeros((2, 4)))


def test_skeleton_runs_a_modal_pass_of_imported_modes():
    """DeckGeometry.model carries imported mode shapes (over its 6 n DOFs) through the modal
    integrator: the girder's own 12 modes, restricted to the deck nodes, give the girder's own
    modal pass (the same modal equations and the same interpolation: round-off, 1e-12 of the peak)."""
    bridge = box_girder()
    nodes, deck = deck_of(bridge)
    modes = bridge.modes(12)
    dof_map = np.asarray(bridge.model.dof_map).reshape(-1, 6)[nodes].ravel()  # deck node order, ux..rz
    shapes = np.zeros((deck.model.n_free, 12))
    shapes[dof_map >= 0] = modes.shapes[dof_map[dof_map >= 0]]
    omega = 2 * np.pi * modes.frequencies
    am, ak = bridge.rayleigh_coefficients
    zeta = am / (2 * omega) + ak * omega / 2
    dt = 2e-3
    position, speed, forces = moving_wheelsets(dt)
    own = bridge.run_moving_loads(dt, position, forces, speed=speed, modes=modes, check_dt=False)
    integrator = _core.bridge.ModalBridgeIntegrator(
        model=deck.model, omega_squared=omega**2, shapes=np.asfortranarray(shapes), damping_ratio=zeta, dt=dt,
        beta=0.25, gamma=0.5, alpha=0.0)
    out = integrator.run_pass(track_line=np.zeros(2, np.int32), position=position, speed=speed, acceleration=None,
                              forces=forces, record_nodes=[], record_velocity=False, reaction_nodes=[],
                              moving_masses=None, longitudinal=None)
    peak = np.abs(own.contact_motion).max()
    np.testing.assert_allclose(out["contact_motion"], own.contact_motion, rtol=0, atol=ROUND_OFF * peak)
