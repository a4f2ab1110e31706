"""The deck description of the own FE bridge (Bridge.deck_description) against closed-form facts,
and its results-file layout (DeckDescription.to_metadata / from_metadata).

References:
- span ends and node spans of Bridge.girder chains follow from the span lengths and the mesh
  (elements_per_span equal elements per span, node k of span j at x = x_j + k L_j / N);
- simply supported Euler–Bernoulli beam: f_n = n² π / (2 L²) √(EI / m) (Clough & Penzien,
  *Dynamics of Structures*, 2nd ed., 1993, §18-3; Blevins, *Formulas for Natural Frequency and
  Mode Shape*, 1979, Table 8-1);
- two equal continuous spans on three simple supports: λ_n L = π (antisymmetric, each span
  pinned-pinned) and 3.9266 (symmetric, each span clamped at the middle support and pinned at
  the end), f = λ² / (2π) √(EI / m) (Blevins 1979, Table 8-1, clamped-pinned; the two-span beam
  reduces to it by symmetry);
- FE discretisation error: cubic Hermite elements with consistent mass overestimate f_n (they
  are a Rayleigh–Ritz approximation) by the leading term (k h)⁴ / 1440, k = nπ/L, h = L/N (the
  standard dispersion result of the consistent-mass beam element; checked here by its N⁻⁴
  convergence on two meshes).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.deck import DeckDescription
from trainbridge.errors import InputError
from trainbridge.indices import deck as deck_indices
from tolerances import ROUND_OFF

E = 3.5e10  # Pa
IY = 3.0  # m^4, vertical bending
MU = 12_000.0  # kg/m
ELEMENTS = 16
EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "scenarios"


def section() -> tb.Section:
    """All mass as superimposed dead load (rho = 0), so the bending elements carry no rotary
    inertia that the Euler–Bernoulli closed form leaves out; lateral bending 10 x stiffer than
    vertical so that the lowest modes are vertical."""
    return tb.Section(E=E, nu=0.2, A=6.0, Iy=IY, Iz=10 * IY, J=5.0, rho=0.0, added_mass=MU,
                      added_polar_inertia=3e4)


def simply_supported(length: float, n: int) -> float:
    return n * n * math.pi / (2 * length**2) * math.sqrt(E * IY / MU)


def hermite_error(length: float, n: int, elements: int = ELEMENTS) -> float:
    """Leading relative frequency error of consistent-mass Hermite beam elements, (k h)^4/1440."""
    return (n * math.pi / elements) ** 4 / 1440.0


def vertical(deck: DeckDescription) -> list[float]:
    return [f for f, k in zip(deck.frequencies, deck.mode_kinds) if k == "vertical"]


def assert_fe_frequency(value: float, exact: float, length: float, n: int) -> None:
    """Above the exact value (Rayleigh–Ritz) by at most 1.2 x the leading error term (the next
    terms, of order (k h)^6, add under 10 % of it for n h / L <= 3/16)."""
    error = value / exact - 1.0
    assert 0.0 < error <= 1.2 * hermite_error(length, n), (value, exact, error, hermite_error(length, n))


@pytest.fixture(scope="module")
def equal_chain():
    bridge = tb.Bridge.girder([20.0, 20.0, 20.0], ELEMENTS, section(), name="3 x 20 m")
    return bridge, bridge.deck_description()


def test_equal_simply_supported_spans(equal_chain):
    """3 x 20 m simply supported: spans end at 0, 20, 40, 60 m; the 17 nodes of span j (its own end
    nodes included: the joint node takes the span of its segment) have span j; each span's own
    vertical frequencies are f1, 4 f1, 9 f1 of the closed form, and the whole-bridge modes repeat
    f1 three times (identical spans)."""
    bridge, deck = equal_chain
    assert deck.spans == ((0.0, 20.0), (20.0, 40.0), (40.0, 60.0))
    assert deck.nodes == tuple(range(3 * (ELEMENTS + 1)))
    assert deck.node_span == tuple(np.repeat([0, 1, 2], ELEMENTS + 1).tolist())
    expected_x = np.concatenate([20.0 * j + 20.0 * np.arange(ELEMENTS + 1) / ELEMENTS for j in range(3)])
    np.testing.assert_allclose(deck.coordinates[:, 0], expected_x, rtol=0, atol=ROUND_OFF)  # exact mesh positions
    assert deck.track_offsets == ((0.0,),) * len(deck.nodes)
    assert deck.span_frequencies is not None and len(deck.span_frequencies) == 3
    for own in deck.span_frequencies:
        for n in (1, 2, 3):
            assert_fe_frequency(own[n - 1], simply_supported(20.0, n), 20.0, n)
    assert_fe_frequency(vertical(deck)[0], simply_supported(20.0, 1), 20.0, 1)
    np.testing.assert_allclose(vertical(deck)[:3], vertical(deck)[0], rtol=1e-6)  # one f1 per identical span
    # the cut-off needs three distinct vertical frequencies: 9 f1 must be among the modes reported
    assert deck_indices.member_frequencies(vertical(deck)).size >= 3
    assert deck.n_dofs == bridge.n_dofs and deck.total_mass == pytest.approx(MU * 60.0, rel=ROUND_OFF)


def test_the_frequency_error_falls_as_the_fourth_power_of_the_element_size():
    """The justification of the tolerance above: halving the elements (8 -> 16 per span) divides
    the error of f3 by 16 within 10 % (the (k h)^6 term at 8 elements)."""
    errors = []
    for elements in (8, 16):
        deck = tb.Bridge.girder([20.0], elements, section()).deck_description()
        errors.append(vertical(deck)[2] / simply_supported(20.0, 3) - 1.0)
    assert errors[0] / errors[1] == pytest.approx(16.0, rel=0.1)


def test_unequal_simply_supported_spans():
    """10 + 12 + 10 m: span ends 0, 10, 22, 32 m; each span's own f1..f3 against the closed form
    of its own length (the 12 m span lower by (10/12)^2)."""
    deck = tb.Bridge.girder([10.0, 12.0, 10.0], ELEMENTS, section()).deck_description()
    assert deck.spans == ((0.0, 10.0), (10.0, 22.0), (22.0, 32.0))
    assert deck.node_span == tuple(np.repeat([0, 1, 2], ELEMENTS + 1).tolist())
    for length, own in zip((10.0, 12.0, 10.0), deck.span_frequencies):
        for n in (1, 2, 3):
            assert_fe_frequency(own[n - 1], simply_supported(length, n), length, n)


def test_continuous_girder():
    """Two continuous 20 m spans: spans end at 0, 20, 40 m; the node over the middle support takes
    the span of the segment after it; no per-span frequencies (one deck, not separate members);
    the first two vertical frequencies are those of λL = π and 3.9266."""
    deck = tb.Bridge.girder([20.0, 20.0], ELEMENTS, section(), continuous=True).deck_description()
    assert deck.spans == ((0.0, 20.0), (20.0, 40.0))
    assert deck.node_span == (0,) * ELEMENTS + (1,) * (ELEMENTS + 1)
    assert deck.span_frequencies is None
    f = vertical(deck)
    assert_fe_frequency(f[0], simply_supported(20.0, 1), 20.0, 1)
    clamped_pinned = 3.926602**2 / (2 * math.pi * 20.0**2) * math.sqrt(E * IY / MU)
    # Blevins' λL to 7 digits (relative 1e-7 on λ²) plus the mesh error of a mode between n = 1 and 2
    assert f[1] / clamped_pinned - 1 == pytest.approx(0.0, abs=hermite_error(20.0, 2))


@pytest.mark.parametrize("options", [
    dict(spans=[20.0, 20.0, 25.0]),
    dict(spans=[20.0, 25.0], continuous=True),
    dict(spans=[20.0, 20.0], bearing_stiffness={"uz": 2e9, "uy": 1e9}),
    dict(spans=[20.0, 20.0], pier_stiffness={"ux": 1e8, "uy": 1e8, "uz": 1e10}),
    dict(spans=[20.0, 25.0, 20.0], continuous=True, pier_stiffness={"ux": 1e8, "uy": 1e8, "uz": 1e10}),
    dict(spans=[15.0, 15.0], x0=-7.5),
], ids=["simply-supported", "continuous", "bearing-springs", "piers", "continuous-on-piers", "shifted"])
def test_derived_spans_equal_the_given_ones(options):
    """Spans derived from the supports (uz fixed, sprung to ground, or on a bearing to a pier top)
    and the joints equal the spans the girder was built with, and so does every other fact."""
    lengths = options["spans"]
    bridge = tb.Bridge.girder(section=section(), elements_per_span=8, **options)
    edges = options.get("x0", 0.0) + np.concatenate([[0.0], np.cumsum(lengths)])
    given = [[a, b] for a, b in zip(edges[:-1], edges[1:])]
    derived = bridge.deck_description()
    np.testing.assert_allclose(np.asarray(derived.spans), given, rtol=0, atol=1e-9)  # sums of element lengths
    record = list(range(bridge.n_nodes))
    assert derived.to_metadata(record) == bridge.deck_description(spans=given).to_metadata(record)
    chain = not options.get("continuous", False) and len(lengths) > 1
    assert (derived.span_frequencies is not None) == chain


def test_track_offsets_follow_the_track_eccentricity():
    deck = tb.Bridge.girder([20.0], 8, section(), track_eccentricity=2.2).deck_description()
    assert deck.track_offsets == ((2.2,),) * 9


# ---------------------------------------------------------------------------------- metadata layout
def test_metadata_round_trip_with_a_pier_top_recorded():
    """to_metadata -> from_metadata -> to_metadata gives the same JSON-able dict; the pier top
    (off the deck) is placed at its x, span -1, no track; the description read back has the
    recorded deck nodes in x order with the producer's x, spans and offsets."""
    bridge = tb.Bridge.girder([20.0, 20.0], 8, section(), pier_stiffness={"ux": 1e8, "uy": 1e8, "uz": 1e10})
    deck = bridge.deck_description(track_type="ballastless", rail_spacing=1.5)
    pier_top = deck.other_nodes[0]
    record = [pier_top, 12] + [n for n in deck.nodes if n != 12][::-1]
    info = deck.to_metadata(record)
    assert json.loads(json.dumps(info)) == info
    assert info["record_node_x"][0] == 20.0 and info["record_node_span"][0] == -1
    assert info["record_node_track_offsets"][0] == [] and 0 not in info["deck_nodes"]
    xs = [info["record_node_x"][k] for k in info["deck_nodes"]]
    assert xs == sorted(xs) and len(xs) == len(deck.nodes)
    back = DeckDescription.from_metadata({"bridge_info": info}, record)
    assert back.to_metadata(record) == info
    order = [deck.nodes.index(n) for n in back.nodes]
    np.testing.assert_array_equal(back.coordinates[:, 0], deck.coordinates[order, 0])
    assert back.node_span == tuple(deck.node_span[k] for k in order)
    assert back.spans == deck.spans and back.span_frequencies == deck.span_frequencies
    assert (back.track_type, back.rail_spacing, back.n_dofs) == ("ballastless", 1.5, bridge.n_dofs)
    assert np.isnan(back.coordinates[:, 1:]).all()  # a results file stores x only


def test_the_scenario_stores_the_bridge_description():
    """Scenario.bridge_info is the bridge's description in the metadata layout (the scenario's
    spans, track type and rail spacing)."""
    from trainbridge.scenario import load_scenario

    scenario = load_scenario(EXAMPLES / "box_girder_ice3.toml")
    bridge, spec = scenario.build_bridge(), scenario.spec.bridge
    record = scenario.record_nodes()
    expected = bridge.deck_description(track_type=spec.track_type, rail_spacing=float(spec.rail_spacing))
    assert scenario.bridge_info(record) == expected.to_metadata(record)


def test_indices_accept_a_description_instead_of_the_metadata(equal_chain):
    """deck= gives the indices the same facts as the stored metadata: the per-span EN 1990 A2
    cut-offs max(30 Hz, 1.5 f1, f3) = f3 of each 20 m span."""
    bridge, deck = equal_chain
    record = list(deck.nodes)
    stored = SimpleNamespace(metadata={"bridge_info": deck.to_metadata(record)}, record_nodes=record)
    bare = SimpleNamespace(metadata={}, record_nodes=record)
    from_metadata = deck_indices.deck_acceleration_cutoffs(stored)
    np.testing.assert_array_equal(deck_indices.deck_acceleration_cutoffs(bare, deck=deck), from_metadata)
    f3 = simply_supported(20.0, 3)
    assert from_metadata == pytest.approx(np.full(len(record), f3), rel=1.2 * hermite_error(20.0, 3))
    assert deck_indices.span_groups(bare, deck=deck).keys() == {0, 1, 2}


# ---------------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("info, record, message", [
    ({"record_node_x": [0.0, 1.0]}, [5, 6, 7], "bridge_info.record_node_x: expected 3 values (one per record node), "
                                              "got shape (2,)"),
    ({"deck_nodes": [0, 3]}, [5, 6, 7], "bridge_info.deck_nodes: indices must lie in [0, 3)"),
    ({"deck_nodes": ["a"]}, [5], "bridge_info.deck_nodes: expected a list of integer indices"),
    ({"spans": [[10.0, 0.0]]}, [], "bridge_info.spans[0]: expected [x_start, x_end] with x_end > x_start"),
    ({"spans": [[0.0, 10.0]], "span_frequencies": [[1.0], [2.0]]}, [],
     "bridge_info.span_frequencies: expected one list per span (1), got 2"),
    ({"track_type": "slab"}, [], "bridge_info.track_type: expected 'ballasted' or 'ballastless', got 'slab'"),
    ({"record_node_span": [0.5]}, [1], "bridge_info.record_node_span: expected integers"),
    ({"record_node_track_offsets": [[0.0]]}, [1, 2], "bridge_info.record_node_track_offsets: expected 2 lists"),
    ({"frequencies": ["x"]}, [], "bridge_info.frequencies: expected a list of numbers"),
])
def test_malformed_metadata_is_an_input_error_naming_the_key(info, record, message):
    with pytest.raises(InputError, match="result metadata: " + message.replace("[", r"\[").replace("(", r"\(")
                       .replace(")", r"\)").replace("]", r"\]")):
        DeckDescription.from_metadata({"bridge_info": info}, record)


def test_bridge_info_that_is_not_a_dict():
    with pytest.raises(InputError, match="bridge_info must be a dict, got list"):
        DeckDescription.from_metadata({"bridge_info": [1, 2]})


def test_inconsistent_descriptions_are_refused():
    with pytest.raises(InputError, match=r"coordinates: expected shape \(2, 3\) \(one row per nodes\), got \(2, 2\)"):
        DeckDescription(name="b", nodes=(1, 2), coordinates=np.zeros((2, 2)))
    with pytest.raises(InputError, match="node_span: expected 2 values"):
        DeckDescription(nodes=(1, 2), node_span=(0,))
    with pytest.raises(InputError, match=r"spans\[0\]: expected \[s_start, s_end\] with s_end > s_start"):
        DeckDescription(spans=((5.0, 5.0),))
    deck = DeckDescription(name="b", nodes=(1,), coordinates=np.zeros((1, 3)))
    with pytest.raises(InputError, match="record node 9 is neither a deck node nor among other_nodes"):
        deck.to_metadata([1, 9])


def test_modes_requested_must_be_a_positive_count(equal_chain):
    bridge, _ = equal_chain
    with pytest.raises(InputError, match="n_modes must be a positive integer, got 0"):
        bridge.deck_description(n_modes=0)


def test_a_model_known_by_its_geometry_only_gets_the_same_deck():
    """An external model (nodes labelled from 100, coordinates as a mapping, the supports listed by
    node) described by describe_track_lines: the same spans, node spans and offsets as the own
    girder of that geometry (two simply supported 20 m spans with a joint at 20 m)."""
    from trainbridge.bridge import TrackLine
    from trainbridge.deck import describe_track_lines

    own = tb.Bridge.girder([20.0, 20.0], 4, section(), track_eccentricity=-1.0).deck_description()
    labels = [100 + n for n in own.nodes]
    coordinates = dict(zip(labels, own.coordinates.tolist()))
    supports = [labels[0], labels[4], labels[5], labels[9]]  # the bearings at both ends of both spans
    line = TrackLine(nodes=tuple(labels), start_abscissa=0.0, eccentricity=-1.0)
    external = describe_track_lines([line], coordinates, name="external", supported=supports)
    assert external.spans == own.spans == ((0.0, 20.0), (20.0, 40.0))
    assert external.node_span == own.node_span and external.track_offsets == own.track_offsets
    # without the supports only the joint is known: one boundary, no span (the indices then treat
    # the deck as one group and the whole run as the window, as for a file without spans)
    no_supports = describe_track_lines([line], coordinates)
    assert no_supports.spans == () and set(no_supports.node_span) == {-1}
    with pytest.raises(InputError, match="node 100 has no coordinates"):
        describe_track_lines([line], {101: (0.0, 0.0, 0.0)})
