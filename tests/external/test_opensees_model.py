"""The OpenSees box girder (examples/external/box_girder_model.py) against independent references:
the Euler-Bernoulli closed form, our own FE girder, and our import of the matrices OpenSees prints."""

import math

import numpy as np
import pytest
from opensees_helpers import MODEL_SCRIPT, first_of_kind, opensees_bridge, own_girder, track_line

from references.analytic import simply_supported_bending_frequencies
from tolerances import ROUND_OFF


@pytest.fixture(scope="module")
def live(girder_model):
    """The example script itself, run as __main__ by OpenSeesBridge (16 elements per span)."""
    from trainbridge.external import OpenSeesBridge

    bridge = OpenSeesBridge(MODEL_SCRIPT, [track_line(girder_model)], name="box girder")
    yield bridge
    bridge.close()


def test_frequencies_eigen_and_imported_matrices_agree(live, girder_model):
    """The first vertical, lateral and torsional frequencies from ``ops.eigen`` equal those of our
    import of the K and M OpenSees prints (Bridge.from_matrices, our Lanczos) within 0.1 % (the
    brief's bound; the same matrices, so they agree to ~1e-9), and the first vertical and lateral
    ones are the simply supported Euler-Bernoulli closed form (validation-cases of
    tests/references/analytic.py: f_n = n^2 pi / (2 L^2) sqrt(EI / m)) to the 16-element mesh
    error (< 1e-5 for the first mode, as tests/test_examples.py)."""
    from trainbridge.interop.bridges import load_bridge

    eigen = live.frequencies(12)
    imported = load_bridge(live.export_matrices())
    modes = imported.modes(12)
    kinds = modes.kinds
    for kind in ("vertical", "lateral", "torsional"):
        f_import = first_of_kind(modes.frequencies, kinds, kind)
        # eigen does not label modes: the imported model's label picks the matching eigenvalue
        f_eigen = eigen[int(np.argmin(np.abs(eigen - f_import)))]
        assert abs(f_eigen / f_import - 1) < 1e-3, kind
    mu = girder_model.mass_per_length()
    f_vertical = simply_supported_bending_frequencies(32.0, girder_model.E * girder_model.I_VERTICAL, mu, 1)[0]
    f_lateral = simply_supported_bending_frequencies(32.0, girder_model.E * girder_model.I_LATERAL, mu, 1)[0]
    assert math.isclose(first_of_kind(modes.frequencies, kinds, "vertical"), f_vertical, rel_tol=1e-5)
    assert math.isclose(first_of_kind(modes.frequencies, kinds, "lateral"), f_lateral, rel_tol=1e-5)


@pytest.mark.parametrize("torsional_inertia, torsion_difference", [("companion", 1e-9), ("lumped", 3e-3)])
def test_frequencies_against_own_girder(girder_model, torsional_inertia, torsion_difference):
    """OpenSees' elasticBeamColumn with -cMass is our Euler-Bernoulli beam with consistent mass, so
    its vertical and lateral frequencies equal Bridge.girder's on the same mesh to rounding (1e-9).
    Torsion: with the missing polar inertia on the stiffness-free companion element the model is
    the exact twin (1e-9); lumped at the nodes the first torsional frequency is lower, by the
    measured 0.233 % (consistent vs lumped inertia on 16 elements per span, ~ (pi/16)^2/12 = 0.32 %
    at most in the estimate for the element-wise error; bound 0.3 %)."""
    bridge = opensees_bridge(girder_model, torsional_inertia=torsional_inertia)
    try:
        eigen = bridge.frequencies(9)
    finally:
        bridge.close()
    own = own_girder(girder_model).modes(9)  # Rayleigh damping leaves K and M, so the modes, alone
    kinds = own.kinds
    for kind in ("vertical", "lateral"):
        f_own = first_of_kind(own.frequencies, kinds, kind)
        assert abs(eigen[int(np.argmin(np.abs(eigen - f_own)))] / f_own - 1) < 1e-9, kind
    f_own = first_of_kind(own.frequencies, kinds, "torsional")
    f_torsion = eigen[6]  # modes 1-3 vertical, 4-6 lateral, 7-9 torsional in both models
    assert abs(f_torsion / f_own - 1) < torsion_difference
    assert f_torsion <= f_own * (1 + 1e-9)  # lumped inertia lowers, never raises, the frequency


def test_exported_matrices_are_our_girder(girder_model):
    """K, M and C as OpenSees assembles them (printA of GimmeMCK) equal our own Bridge.girder's
    free-DOF matrices entry by entry (the companion variant, which has the same mass pattern):
    relative to the largest entry within 1e-12 for K and C (same element; the companion adds
    ~1e-17 of stiffness) and M. Nodes: OpenSees tag 100 (span + 1) + j is our node 17 span + j."""
    bridge = opensees_bridge(girder_model, torsional_inertia="companion")
    try:
        exported = bridge.export_matrices()
    finally:
        bridge.close()
    own = own_girder(girder_model)
    dof_map = np.asarray(own.model.dof_map)
    tags = exported.dofs[:, 0]
    own_node = 17 * (tags // 100 - 1) + tags % 100
    order = dof_map[6 * own_node + exported.dofs[:, 1]]
    assert np.all(order >= 0) and len(np.unique(order)) == own.n_dofs == exported.n_equations
    for ours, theirs in ((own.stiffness_matrix(), exported.K), (own.mass_matrix(), exported.M),
                         (own.damping_matrix(), exported.C)):
        ours = ours.tocsr()[order][:, order].toarray()
        assert np.abs(theirs.toarray() - ours).max() <= ROUND_OFF * np.abs(ours).max()


def test_deck_description(live, girder_model):
    """deck(): the three 32 m spans between the nodes whose uz the script fixes (the girder's
    geometry: (0, 32), (32, 64), (64, 96) m), every deck node by its OpenSees tag in its span, the
    eccentric track offset, and the modes with their kinds from the model's own matrices: the
    lowest six equal ops.eigen's (to 1e-9: two eigensolvers on one discrete model), the first three
    vertical, and each span's third vertical frequency — the EN 1990 A2 cut-off f3 — is 9 f1
    (Euler-Bernoulli, to the 16-element mesh error of the third mode, 2e-3)."""
    deck = live.deck()
    assert deck.spans == ((0.0, 32.0), (32.0, 64.0), (64.0, 96.0))
    assert deck.nodes == tuple(girder_model.deck_nodes(16))
    assert deck.node_span == tuple(k for k in range(3) for _ in range(17))
    assert all(offsets == (girder_model.TRACK_ECCENTRICITY,) for offsets in deck.track_offsets)
    np.testing.assert_allclose(deck.frequencies[:6], live.frequencies(6), rtol=1e-9)
    assert deck.mode_kinds[:3] == ("vertical",) * 3
    for span in deck.span_frequencies:
        assert span[2] == pytest.approx(9 * span[0], rel=2e-3)


def test_time_step_check(live):
    """check_time_step warns below 20 steps per period of the EN 1990 A2 cut-off max(30 Hz,
    1.5 f1, f3) (the rule of Bridge.check_time_step): 30 Hz here, so 1 ms passes and 2 ms warns."""
    import warnings

    from trainbridge.errors import TrainbridgeWarning

    with warnings.catch_warnings():
        warnings.simplefilter("error", TrainbridgeWarning)
        live.check_time_step(1e-3)
    with pytest.warns(TrainbridgeWarning, match=r"time step 0.002 s resolves frequencies only up to 25 Hz"):
        live.check_time_step(2e-3)
