"""Scenario files naming a bridge of another program: [bridge] matrices, modes, opensees, batch
(docs/scenario.md "Bridges from other programs", docs/external-bridges.md).

Verification: the bundled data files are our own box girder exported (the generator is re-run
here and its output compared byte for byte), so the modal-table scenario must reproduce
``analysis.modes = 21`` on the parametric girder they came from, to round-off; the derived spans
are the girder's 3 x 32 m. The end-to-end runs through the command are in
tests/cli/test_cli_external.py. Every bad input names its key path.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import trainbridge as tb
from scenario.external_scenarios import (BROKEN, SCENARIOS, broken_scenario, copy_examples, data_module,
                                         parametric, variant)
from trainbridge.scenario import ScenarioError, load_scenario
from tolerances import ROUND_OFF


@pytest.fixture(scope="module")
def examples(tmp_path_factory):
    return copy_examples(tmp_path_factory.mktemp("external"))




# ------------------------------------------------------------------------------ provenance
def test_bundled_data_are_what_the_generator_writes(tmp_path):
    """The committed matrices, modal table and node list are exactly what
    examples/scenarios/make_box_girder_data.py writes from box_girder_ice3.toml's girder at 16
    elements per span (byte for byte: the writers print 17 significant digits), so the scenarios
    that read them are the parametric girder by construction."""
    written = data_module().write(tmp_path)
    assert len(written) == 10
    for path in written:
        committed = SCENARIOS / path.relative_to(tmp_path)
        assert committed.read_bytes() == path.read_bytes(), committed


# ------------------------------------------------------------------------------ bad input
@pytest.mark.parametrize("name", sorted(BROKEN))
def test_broken_external_bridge_names_its_key(examples, name):
    """Each broken file is one ScenarioError naming the file, the key path and the problem (the
    readers' own messages re-labelled with the key that named the file)."""
    path, key, fragment = broken_scenario(examples, name)
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    err = info.value
    assert err.key == key, str(err)
    assert fragment in str(err), str(err)
    assert str(err).startswith(f"{path}: {key}: ")


def test_pairs_are_refused_for_a_parametric_girder(tmp_path):
    """[s_start, s_end] pairs are for the external kinds; a girder is laid out from lengths."""
    path = variant(parametric(tmp_path), 'spans = ["32 m", "32 m", "32 m"]', 'spans = ["32 m", [32, 64]]', "pairs.toml")
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.key == "bridge.spans[1]" and "span lengths" in str(info.value)


def test_existing_span_messages_are_unchanged(tmp_path):
    """A span length keeps the messages of every quantity key (the corpus expects them)."""
    path = variant(parametric(tmp_path), 'spans = ["32 m", "32 m", "32 m"]', 'spans = ["32 m", 32, -5.0]', "neg.toml")
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert str(info.value).endswith("bridge.spans[2]: -5.0 is out of range; expected a value >= 0.001 m")


def test_schema_lists_match_the_library():
    """The schema's literal lists are the library's (copied to keep the schema free of imports)."""
    from trainbridge.interop import FORMATS, UNIT_SYSTEMS
    from trainbridge.scenario import schema

    assert schema.MATRIX_FORMATS == FORMATS
    assert schema.MATRIX_UNIT_SYSTEMS == tuple(UNIT_SYSTEMS)
    from trainbridge.external import opensees
    assert schema.OPENSEES_SYSTEMS == opensees.SYSTEMS


# ------------------------------------------------------------------------------ loading
def test_imported_matrices_load_as_our_own_bridge(examples):
    """The imported scenario is our own FE bridge: the DOF count of the 16-element girder
    (51 nodes x 6 - 21 restraints = 285, as box_girder_ice3.toml's hand count with 17 nodes per
    span), the spans derived from the supports in K (3 x 32 m), and the frequencies of the
    parametric girder to 1e-9 (the same K and M to the last bit, one eigen-solver)."""
    scenario = load_scenario(examples["matrices"])
    assert isinstance(scenario.build_bridge(), tb.Bridge) and scenario.own_bridge
    summary = scenario.summary()
    assert summary["bridge"]["kind"] == "matrices"
    assert summary["bridge"]["n_dofs"] == 51 * 6 - 21
    np.testing.assert_allclose(scenario.spans(), [[0, 32], [32, 64], [64, 96]], atol=1e-9)
    own = load_scenario(parametric(examples["matrices"].parent))
    np.testing.assert_allclose(summary["bridge"]["frequencies"], own.summary()["bridge"]["frequencies"], rtol=1e-9)
    assert any(k.startswith("bridge.matrices.path/") for k in scenario.input_files())


def test_modal_table_loads_with_its_frequencies(examples):
    """The modal scenario tells the table's frequencies (the girder's own, 5.096 Hz first: the
    Euler-Bernoulli closed form pi/(2 L^2) sqrt(EI/m) = 5.10 Hz of a 32 m span), its given spans
    and its deck nodes; info says what it is and which files it read."""
    scenario = load_scenario(examples["modes"])
    table = tb.interop.modal_table.read_modes(SCENARIOS / "box_girder_modes")
    summary = scenario.summary()["bridge"]
    np.testing.assert_allclose(summary["frequencies"], np.sort(table.frequencies)[:6], rtol=1e-15)
    ei, m = 34.5e9 * 10.947, 2500 * 8.8889 + 12000
    assert summary["frequencies"][0] == pytest.approx(math.pi / (2 * 32.0**2) * math.sqrt(ei / m), rel=2e-3)
    assert scenario.spans() == [[0.0, 32.0], [32.0, 64.0], [64.0, 96.0]]
    assert scenario.deck_nodes() == list(range(51))
    text = scenario.summary_text()
    assert "modal table" in text and "bridge.modes.path" in text


@pytest.mark.slow
def test_modal_table_run_equals_analysis_modes_on_the_girder(examples):
    """The modal-table scenario and ``analysis.modes = 21`` on the parametric girder it was
    exported from are the same modal superposition (the same 21 modes, to 17 digits, the same
    Rayleigh ratio per mode): every peak agrees to 1e-9 of the peak (round-off of the two modal
    paths, summed over ~9000 steps, is ~1e-12), and the subsystem run has no static pass, so its
    dynamic amplification is not evaluated, with the reason."""
    modal = load_scenario(examples["modes"])
    own = load_scenario(parametric(examples["modes"].parent, modes=21, name="box_girder_16_modes"))
    ours, theirs = own.run(own.speeds[0]), modal.run(modal.speeds[0])
    assert theirs.static_node_displacement is None
    a, b = tb.peaks(ours), tb.peaks(theirs)
    for key in a:
        if key == "dynamic_amplification":
            assert math.isnan(b[key]) and not math.isnan(a[key])
            continue
        assert b[key] == pytest.approx(a[key], rel=1e-9, abs=1e-15, nan_ok=True), key  # NaN: not applicable in both
    # EN checks the amplification only against a given limit (e.g. Phi_2 of EN 1991-2)
    report = tb.check_result(theirs, limits={"dynamic_amplification": 1.5})
    reason = next(v for k, v in report.skipped.items() if "amplification" in k)
    assert "not computed: the bridge is a modal table" in reason


def test_imported_labels_name_the_record_nodes(examples, tmp_path):
    """Matrices whose node labels are not our indices (the girder's nodes renumbered 1000 + k, as
    another program numbers them): output.record_nodes names nodes by label, the run records them by
    index, and the first one is where the label says (node 1008: the first mid-span, x = 16 m =
    half of the 32 m span); a label the files do not have is refused with its key."""
    import dataclasses

    from trainbridge.interop import read_matrices, write_matrices

    matrices = read_matrices(SCENARIOS / "box_girder_matrices")
    shift = 1000
    renumbered = dataclasses.replace(
        matrices, dofs=matrices.dofs + [shift, 0], node_labels=matrices.node_labels + shift,
        track_lines=tuple(dataclasses.replace(t, nodes=tuple(n + shift for n in t.nodes))
                          for t in matrices.track_lines))
    write_matrices(renumbered, tmp_path / "renumbered", "csv")
    path = variant(examples["matrices"], 'matrices = { path = "box_girder_matrices", format = "matrix_market" }',
                   f'matrices = {{ path = "{tmp_path / "renumbered"}" }}', "renumbered.toml")
    path = variant(path, "record_nodes = [8, 25, 42]", "record_nodes = [1008, 1025, 1042]", "renumbered.toml")
    scenario = load_scenario(path)
    record = scenario.record_nodes()
    assert record[:3] == [8, 25, 42]
    assert scenario.bridge_info(record)["record_node_x"][0] == pytest.approx(16.0, abs=ROUND_OFF)
    bad = variant(path, "record_nodes = [1008, 1025, 1042]", "record_nodes = [1008, 8]", "renumbered_bad.toml")
    with pytest.raises(ScenarioError) as info:
        load_scenario(bad)
    assert info.value.key == "output.record_nodes[1]"
