"""Bridge.from_matrices: a bridge from another FE program's global matrices.

Reference: the own FE model of the same girder (Bridge.girder, the 3 x 32 m box girder of
examples/scenarios/box_girder_ice3.toml; its frequencies and passes are verified against closed
forms in test_frequencies.py and test_moving_force.py). Its K, M (and C) over the free DOFs,
exported with Bridge.equation_map and handed back in a shuffled equation order with other node
numbers, as another program would give them, must give the same frequencies and passes.
"""

import numpy as np
import pytest
import scipy.sparse as sparse

from trainbridge.bridge import Bridge, TrackLine
from trainbridge.errors import InputError

from import_cases import LABEL_OFFSET, box_girder, moving_wheelsets
from tolerances import ROUND_OFF


def exported(bridge, seed=7):
    """The girder as another program's equations: shuffled order, node labels from 1000."""
    order = np.random.default_rng(seed).permutation(bridge.n_dofs)
    dofs = bridge.equation_map()[order]
    dofs[:, 0] += LABEL_OFFSET
    K = bridge.stiffness_matrix()[order][:, order]
    M = bridge.mass_matrix()[order][:, order]
    C = bridge.model.discrete_damping[order][:, order]
    line = bridge.track_lines[0]
    track = TrackLine(tuple(np.asarray(line.nodes) + LABEL_OFFSET), line.start_abscissa, line.eccentricity,
                      line.height, line.half_gauge, "track")
    labels = np.arange(bridge.n_nodes) + LABEL_OFFSET
    return dict(K=K, M=M, C=C, dofs=dofs, nodes=bridge.node_coordinates, node_labels=labels, track_lines=[track])


@pytest.fixture(scope="module")
def girder():
    return box_girder()


def test_frequencies_and_rayleigh_damping_are_those_of_the_own_model(girder):
    """Frequencies to 1e-10 relative (the Lanczos tolerance; the matrices are the same numbers), and
    damping=ratio puts the Rayleigh coefficients where the own model puts them (from the same two
    vertical frequencies: 1e-9 relative)."""
    data = exported(girder)
    imported = Bridge.from_matrices(data["K"], data["M"], dofs=data["dofs"], nodes=data["nodes"],
                                    node_labels=data["node_labels"], track_lines=data["track_lines"],
                                    damping="rayleigh:0.02")
    np.testing.assert_allclose(imported.frequencies(10), girder.frequencies(10), rtol=1e-10)
    assert imported.modes(10).kinds == girder.modes(10).kinds
    np.testing.assert_allclose(imported.rayleigh_coefficients, girder.rayleigh_coefficients, rtol=1e-9)
    assert imported.n_dofs == girder.n_dofs
    assert imported.node_labels[5] == 1005 and imported.node_index(1005) == 5
    assert imported.model.track_line_extent(0) == pytest.approx(girder.model.track_line_extent(0), abs=ROUND_OFF)


def test_moving_force_and_static_passes_equal_the_own_model(girder):
    """Newmark pass under two moving wheelsets with C given and Rayleigh coefficients added: deck
    motion and node histories to 1e-9 of their peaks (the two iteration matrices are equal up to the
    summation order, a few ulps, amplified by the factorisation's condition over the steps); the
    quasi-static pass likewise."""
    am, ak = girder.rayleigh_coefficients
    data = exported(girder)
    imported = Bridge.from_matrices(data["K"], data["M"], data["C"], dofs=data["dofs"], nodes=data["nodes"],
                                    node_labels=data["node_labels"], track_lines=data["track_lines"],
                                    damping={"mass_coefficient": am, "stiffness_coefficient": ak})
    dt = 2e-3
    position, speed, forces = moving_wheelsets(dt)
    record = [5, 16]
    own = girder.run_moving_loads(dt, position, forces, speed=speed, record_nodes=record, check_dt=False)
    new = imported.run_moving_loads(dt, position, forces, speed=speed, record_nodes=record, check_dt=False)
    peak = np.abs(own.contact_motion).max(axis=(0, 1))
    assert np.all(peak > 0)
    assert np.all(np.abs(new.contact_motion - own.contact_motion).max(axis=(0, 1)) <= 1e-9 * peak)
    np.testing.assert_allclose(new.node_displacement, own.node_displacement, rtol=0,
                               atol=1e-9 * np.abs(own.node_displacement).max())
    # static solver: the same influence of a wheel held still (1e-9 of the peak, as above)
    static_own = girder.run_static_loads(position[::50], forces[0], record_nodes=record)
    static_new = imported.run_static_loads(position[::50], forces[0], record_nodes=record)
    np.testing.assert_allclose(static_new, static_own, rtol=0, atol=1e-9 * np.abs(static_own).max())


def test_supports_as_fixed_equations_give_the_reactions():
    """A girder exported with its support DOFs as equations (the full matrices, which a program
    that keeps constraints as `fixed` flags hands over), eliminated by `fixed`: the support reactions
    of the own model, to 1e-9 of the peak (same arithmetic up to summation order)."""
    girder = box_girder(elements_per_span=6, damping=None)
    supports = [tuple(int(v) for v in pair) for pair in girder.fixed_dofs]
    free = box_girder(elements_per_span=6, damping=None)
    free._fixed = set()  # the same structure without supports: K, M over every DOF
    free._changed()
    model = free._build(0.0, 0.0)  # singular (no supports): assembled without the mechanism check
    n = girder.n_nodes
    dofs = np.column_stack([np.repeat(np.arange(n), 6), np.tile(np.arange(6), n)])
    line = girder.track_lines[0]
    imported = Bridge.from_matrices(model.stiffness, model.mass, dofs=dofs, nodes=girder.node_coordinates,
                                    track_lines=[TrackLine(line.nodes, 0.0, 2.5, 1.64)], fixed=supports)
    dt = 2e-3
    position, speed, forces = moving_wheelsets(dt)
    own = girder.run_moving_loads(dt, position, forces, speed=speed, reaction_nodes=[0, 6], check_dt=False)
    new = imported.run_moving_loads(dt, position, forces, speed=speed, reaction_nodes=[0, 6], check_dt=False)
    peak = np.abs(own.reactions).max()
    assert peak > 1e5
    np.testing.assert_allclose(new.reactions, own.reactions, rtol=0, atol=1e-9 * peak)


def small_case():
    """Three deck nodes on springs, translations only: a minimal imported model for the bad-input
    cases; equation 3 node + component (labels 10, 20, 30)."""
    nodes = np.array([[0.0, 0, 0], [5.0, 0, 0], [10.0, 0, 0]])
    labels = [10, 20, 30]
    dofs = np.array([[label, comp] for label in labels for comp in (0, 1, 2)])
    n = len(dofs)
    K = sparse.diags(np.full(n, 1e8)) + sparse.diags(np.full(n - 3, -1e7), 3) + sparse.diags(np.full(n - 3, -1e7), -3)
    M = sparse.diags(np.full(n, 1e3))
    lines = [TrackLine((10, 20, 30), interpolation="linear")]
    return dict(K=K.tocsr(), M=M.tocsr(), dofs=dofs, nodes=nodes, node_labels=labels, track_lines=lines)


def test_small_case_builds_and_its_builder_methods_refuse():
    bridge = Bridge.from_matrices(**small_case())
    # each component is a 3-node chain: K = tridiag(-k_c, k, -k_c), M = m I, whose eigenvalues are
    # k - 2 k_c cos(j pi / 4), j = 1..3 (the tridiagonal Toeplitz closed form); the lowest is
    # sqrt((1e8 - 2e7 cos(pi / 4)) / 1e3) / 2 pi, three times (Lanczos tolerance: 1e-9)
    lowest = np.sqrt((1e8 - 2e7 * np.cos(np.pi / 4)) / 1e3) / (2 * np.pi)
    np.testing.assert_allclose(bridge.frequencies(3), lowest, rtol=1e-9)
    with pytest.raises(InputError, match="was imported by Bridge.from_matrices: add_beam cannot change it"):
        bridge.add_beam(0, 1, None)
    with pytest.raises(InputError, match="fix cannot change it"):
        bridge.fix(0, "uz")
    with pytest.raises(InputError, match="node 99 is not a node label"):
        bridge.node_index(99)


def with_(case, **changes):
    out = dict(case)
    out.update(changes)
    return out


@pytest.mark.parametrize("change, message", [
    (lambda c: with_(c, K=c["K"][:-1, :-1]), r"K: expected a square matrix of size 9 .*got shape \(8, 8\)"),
    (lambda c: with_(c, M=np.ones((9, 8))), r"M: expected a square matrix of size 9"),
    (lambda c: with_(c, dofs=np.vstack([c["dofs"][:-1], [[10, 0]]])), r"dofs rows 0 and 8 both name node 10 ux"),
    (lambda c: with_(c, dofs=np.vstack([c["dofs"][:-1], [[77, 0]]])), r"dofs row 8: node 77 is not in node_labels"),
    (lambda c: with_(c, dofs=np.vstack([c["dofs"][:-1], [[30, 6]]])), r"dofs row 8: component must be 0..5"),
    (lambda c: with_(c, K=_set(c["K"], 4, 4, np.nan)), r"K: entry \(row 4, col 4\) \(node 20 uy, node 20 uy\) is not "
                                                       r"finite"),
    (lambda c: with_(c, K=_set(c["K"], 0, 3, -2e7)), r"K is not symmetric: entry \(row 0, col 3\) = -2e\+07 but "
                                                      r"\(row 3, col 0\) = -1e\+07 \(node 10 ux, node 20 ux\)"),
    (lambda c: with_(c, M=_set(c["M"], 5, 5, 0.0)), r"M: missing mass: the diagonal at row 5 \(node 20 uz, a deck "
                                                     r"DOF the wheels load\) is 0"),
    (lambda c: with_(c, K=_set(c["K"], 5, 5, -1e8)), r"K is not positive definite on the free DOFs: .*node 20 uz"),
    (lambda c: with_(c, K=_set(c["K"], 2, 2, 0.0)), r"K is not positive definite .*mechanism.*node 10: uz"),
    (lambda c: with_(c, track_lines=[TrackLine((10, 40))]), r"track line 0: node 40 \(position 1\) is not a node"),
    (lambda c: with_(c, track_lines=[TrackLine((10, 20, 30))]), r"node 10 has no rotational equations, but "
                                                                r"interpolation='hermite' needs"),
    (lambda c: with_(c, fixed=[(20, 5)]), r"fixed row 0: \(20, 5\) is not an equation"),
    (lambda c: with_(c, damping="lots"), r"damping: expected None, a ratio"),
    (lambda c: with_(c, node_labels=[10, 10, 30]), r"label 10 appears more than once"),
])
def test_bad_input_is_named(change, message):
    with pytest.raises(InputError, match=message):
        Bridge.from_matrices(**change(small_case()))


def _set(matrix, row, col, value):
    out = sparse.lil_matrix(matrix)
    out[row, col] = value
    return out.tocsr()


@pytest.mark.parametrize("method", ["isi", "coupled"])
def test_simulate_on_the_imported_bridge_equals_the_own_model(girder, method):
    """One ICE3-type car crossing at 80 m/s, by the inter-system iteration and by the coupled solver:
    the wheel-rail forces and deck motion of the imported girder are those of the own one to 1e-9 of
    their peaks (same matrices up to summation order, as above)."""
    import trainbridge as tb

    am, ak = girder.rayleigh_coefficients
    data = exported(girder)
    imported = Bridge.from_matrices(data["K"], data["M"], dofs=data["dofs"], nodes=data["nodes"],
                                    node_labels=data["node_labels"], track_lines=data["track_lines"],
                                    damping={"mass_coefficient": am, "stiffness_coefficient": ak})
    train = tb.Train(tb.Train.from_library("ice3_8car").vehicles[:1])
    with pytest.warns(tb.TrainbridgeWarning, match="time step"):  # 2 ms resolves 25 Hz: enough to compare
        own = tb.simulate(girder, train, 80.0, dt=2e-3, method=method)
        new = tb.simulate(imported, train, 80.0, dt=2e-3, method=method)
    for key in ("forces", "deck_motion"):
        reference = np.asarray(getattr(own, key))
        assert np.abs(np.asarray(getattr(new, key)) - reference).max() <= 1e-9 * np.abs(reference).max(), key


def test_a_missing_deck_rotation_is_held_at_zero_and_said(girder):
    """An equation the other program left out is held at zero. For a deck rotation that is right
    for a constraint (a clamped node) and wrong for a DOF its elements lack; the Hermite rule
    cannot tell which, so the import says which rotations it holds and how to choose the linear
    rule. Here ry of deck node 1005 is dropped (rows and columns removed)."""
    data = exported(girder)
    keep = ~((data["dofs"][:, 0] == LABEL_OFFSET + 5) & (data["dofs"][:, 1] == 4))
    assert keep.sum() == len(keep) - 1
    for key in ("K", "M", "C"):
        data[key] = data[key][keep][:, keep]
    data["dofs"] = data["dofs"][keep]
    with pytest.warns(UserWarning, match=r"1 deck rotations have no equation .*\(1005 ry\).*interpolation='linear'"):
        Bridge.from_matrices(**data)
