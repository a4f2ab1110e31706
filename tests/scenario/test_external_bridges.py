"""Scenario files naming a bridge of another program: [bridge] matrices, modes, opensees, batch
(docs/scenario.md "Bridges from other programs", docs/external-bridges.md).

Verification: the bundled data files are our own box girder exported (the generator is re-run
here and its output compared byte for byte), so the modal-table scenario must reproduce
``analysis.modes = 12`` on the parametric girder they came from, to round-off; the derived spans
are the girder's 3 x 32 m. The end-to-end runs through the command are in
tests/cli/test_cli_external.py. Every bad input names its key path.
"""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest

import trainbridge as tb
from scenario.external_scenarios import KINDS, SCENARIOS, copy_examples, data_module, parametric, variant
from trainbridge.scenario import ScenarioError, load_scenario


@pytest.fixture(scope="module")
def examples(tmp_path_factory):
    return copy_examples(tmp_path_factory.mktemp("external"))


def _import_ready() -> bool:
    try:
        import trainbridge.bridge_import  # noqa: F401
    except ImportError:
        return False
    return hasattr(tb.Bridge, "from_matrices")


needs_import = pytest.mark.skipif(not _import_ready(), reason="trainbridge.bridge_import (Bridge.from_matrices, "
                                                               "DeckGeometry) is not in this tree yet")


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
def _edit(examples, kind, old, new, name="broken.toml"):
    return variant(examples[kind], old, new, name)


BROKEN = {
    # name: (kind, old text, new text, key path, fragment of the message)
    "two_kinds": ("matrices", 'matrices = { path = "box_girder_matrices", format = "matrix_market" }',
                  'matrices = { path = "box_girder_matrices" }\nmodes = { path = "box_girder_modes", track_lines = '
                  '[{ nodes = [0, 1] }] }', "bridge.modes", "given together with bridge.matrices"),
    "girder_key_beside_matrices": ("matrices", 'track_type = "ballasted"', 'track_type = "ballasted"\nelements_per_span = 4',
                                   "bridge.elements_per_span", "not allowed together with bridge.matrices"),
    "missing_matrix_directory": ("matrices", 'path = "box_girder_matrices"', 'path = "no_such_dir"',
                                 "bridge.matrices.path", "does not exist"),
    "wrong_format": ("matrices", 'format = "matrix_market"', 'format = "harwell_boeing"',
                     "bridge.matrices.format", "no harwell_boeing matrix files found"),
    "unknown_format": ("matrices", 'format = "matrix_market"', 'format = "nastran"',
                       "bridge.matrices.format", "one of"),
    "bad_dof_map": ("matrices", 'format = "matrix_market"', 'format = "matrix_market", dof_map = "bad_dofs.csv"',
                    "bridge.matrices.dof_map", "unknown DOF 'TEMP'"),
    "short_dof_map": ("matrices", 'format = "matrix_market"', 'format = "matrix_market", dof_map = "short_dofs.csv"',
                      "bridge.matrices.dof_map", "expected one DOF-map row per equation"),
    "damping_beside_C": ("matrices", 'format = "matrix_market"', 'format = "matrix_market", damping = 0.02',
                         "bridge.matrices.damping", "hold a damping matrix C"),
    "fixed_unknown_node": ("matrices", 'format = "matrix_market"',
                           'format = "matrix_market", fixed = [{ node = 77, dofs = "all" }]',
                           "bridge.matrices.fixed[0].node", "node 77 has no equation"),
    "matrices_track_node_unknown": ("matrices", 'format = "matrix_market"',
                                    'format = "matrix_market", track_lines = [{ nodes = [0, 1, 99] }]',
                                    "bridge.matrices.track_lines[0].nodes[2]", "node 99 is not a node"),
    "missing_modal_table": ("modes", 'path = "box_girder_modes"', 'path = "modes_nowhere"', "bridge.modes.path",
                            "does not exist"),
    "modes_unknown_node": ("modes", "nodes = [0, 1, 2,", "nodes = [0, 1, 2, 500,",
                           "bridge.modes.track_lines[0].nodes[3]", "node 500 is not a node"),
    "too_many_modes": ("modes", 'path = "box_girder_modes"', 'path = "box_girder_modes"\nn_modes = 40',
                       "bridge.modes.n_modes", "40 modes but the table holds 12"),
    "bad_unit_eccentricity": ("modes", 'eccentricity = "2.5 m"', 'eccentricity = "2.5 kg"',
                              "bridge.modes.track_lines[0].eccentricity", "is a mass; expected a length"),
    "pairs_and_lengths": ("modes", 'spans = [["0 m", "32 m"], ["32 m", "64 m"], ["64 m", "96 m"]]',
                          'spans = [["0 m", "32 m"], "32 m"]', "bridge.spans[1]", "a length in a list of"),
    "overlapping_spans": ("modes", '["32 m", "64 m"]', '["30 m", "64 m"]', "bridge.spans[1]", "overlaps"),
    "modes_with_analysis_modes": ("modes", 'method = "isi"', 'method = "isi"\nmodes = 4', "analysis.modes",
                                  "not with bridge.modes"),
    "coupled_with_modes": ("modes", 'method = "isi"', 'method = "coupled"', "analysis.method",
                           "'coupled' with bridge.modes"),
    "missing_script": ("opensees", "box_girder_model.py", "no_such_model.py", "bridge.opensees.script",
                       "does not exist"),
    "unknown_node_tag": ("opensees", "nodes = [100, 101, 102,", "nodes = [100, 101, 999,",
                         "bridge.opensees.track_lines[0].nodes[2]", "names node 999"),
    "record_node_off_the_deck": ("opensees", "record_nodes = [108, 208, 308]", "record_nodes = [108, 208, 3080]",
                                 "output.record_nodes[2]", "node 3080 is not a node"),
    "missing_batch_nodes": ("batch", 'nodes = "box_girder_batch_nodes.csv"', 'nodes = "nodes_nowhere.csv"',
                            "bridge.batch.nodes", "does not exist"),
    "batch_track_node_unknown": ("batch", "nodes = [100, 101, 102,", "nodes = [100, 101, 1020,",
                                 "bridge.batch.track_lines[0].nodes[2]", "node 1020 is not a node"),
    "batch_bad_timeout_unit": ("batch", 'timeout = "10 min"', 'timeout = "10 kg"', "bridge.batch.timeout",
                               "is a mass; expected a time"),
    "batch_empty_command": ("batch", 'command = ["{python}"', 'command = "  "\nxcommand = ["{python}"',
                            "bridge.batch.command", "empty command"),
}


def broken_scenario(examples, name):
    """The broken scenario ``name`` of :data:`BROKEN` (with its broken data file) beside the examples."""
    kind, old, new, key, fragment = BROKEN[name]
    directory = examples[kind].parent
    if name == "bad_dof_map":
        text = (directory / "box_girder_matrices" / "dofs.csv").read_text()
        (directory / "bad_dofs.csv").write_text(text.replace("\n4,1,uy\n", "\n4,1,TEMP\n", 1))
        assert "TEMP" in (directory / "bad_dofs.csv").read_text()
    if name == "short_dof_map":
        lines = (directory / "box_girder_matrices" / "dofs.csv").read_text().splitlines(True)
        (directory / "short_dofs.csv").write_text("".join(lines[:-1]))
    if name == "batch_empty_command":
        new = new.replace("xcommand", "# xcommand")
    return _edit(examples, kind, old, new, f"{name}.toml"), key, fragment


@pytest.mark.parametrize("name", sorted(BROKEN))
def test_broken_external_bridge_names_its_key(examples, name):
    """Each broken file is one ScenarioError naming the file, the key path and the problem (the
    readers' own messages re-labelled with the key that named the file)."""
    kind = BROKEN[name][0]
    if kind in ("opensees", "batch"):
        pytest.importorskip("openseespy.opensees")
    if name == "record_node_off_the_deck" and not _import_ready():
        pytest.skip("needs the built OpenSees deck")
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
    from trainbridge.interop import FORMATS
    from trainbridge.scenario import schema

    assert schema.MATRIX_FORMATS == FORMATS
    opensees = pytest.importorskip("trainbridge.external.opensees")
    assert schema.OPENSEES_SYSTEMS == opensees.SYSTEMS


# ------------------------------------------------------------------------------ loading
@needs_import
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


@needs_import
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


@needs_import
def test_modal_table_run_equals_analysis_modes_on_the_girder(examples):
    """The modal-table scenario and ``analysis.modes = 12`` on the parametric girder it was
    exported from are the same modal superposition (the same 12 modes, to 17 digits, the same
    Rayleigh ratio per mode): every peak agrees to 1e-9 of the peak (round-off of the two modal
    paths, summed over ~9000 steps, is ~1e-12), and the subsystem run has no static pass, so its
    dynamic amplification is not evaluated, with the reason."""
    modal = load_scenario(examples["modes"])
    own = load_scenario(parametric(examples["modes"].parent, modes=12, name="box_girder_16_modes"))
    ours, theirs = own.run(own.speeds[0]), modal.run(modal.speeds[0])
    assert theirs.static_node_displacement is None
    a, b = tb.peaks(ours), tb.peaks(theirs)
    for key in a:
        if key == "dynamic_amplification":
            assert math.isnan(b[key]) and not math.isnan(a[key])
            continue
        assert b[key] == pytest.approx(a[key], rel=1e-9, abs=1e-15), key
    report = tb.check_result(theirs)
    reason = next(v for k, v in report.skipped.items() if "amplification" in k)
    assert "not computed: the bridge is a modal table" in reason
