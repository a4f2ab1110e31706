"""Helpers of the external-bridge scenario tests (tests/scenario/test_external_bridges.py,
tests/cli/test_cli_external.py): the bundled box_girder_*.toml scenarios copied with their data
into a temporary directory, and the parametric girder they were exported from. These are the
models under test, not references."""

from __future__ import annotations

import importlib.util
import re
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "examples" / "scenarios"
DATA = ("box_girder_matrices", "box_girder_modes", "box_girder_batch_nodes.csv")
KINDS = {"matrices": "box_girder_imported.toml", "modes": "box_girder_modal.toml",
         "opensees": "box_girder_opensees.toml", "batch": "box_girder_batch.toml"}


def data_module():
    """examples/scenarios/make_box_girder_data.py as a module."""
    spec = importlib.util.spec_from_file_location("make_box_girder_data", SCENARIOS / "make_box_girder_data.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def copy_examples(directory: Path) -> dict[str, Path]:
    """The four external-bridge scenarios and their data in ``directory`` (the OpenSees script and
    the batch job named by their absolute paths, the batch runs kept in ``directory``); kind ->
    scenario path."""
    for name in DATA:
        source = SCENARIOS / name
        (shutil.copytree if source.is_dir() else shutil.copy)(source, directory / name)
    out = {}
    for kind, name in KINDS.items():
        text = (SCENARIOS / name).read_text(encoding="utf-8")
        for script in ("box_girder_opensees_model.py", "{scenario_dir}/box_girder_batch_job.py"):  # they stay put
            text = text.replace(f'"{script}"', f'"{SCENARIOS / Path(script).name}"')
        (directory / name).write_text(text, encoding="utf-8")
        out[kind] = directory / name
    return out


def _replace_line(text: str, pattern: str, line: str) -> str:
    """``text`` with the one line matching ``pattern`` replaced by ``line`` (an error if none does)."""
    new, n = re.subn(rf"^{pattern}$", line.replace("\\", "\\\\"), text, count=1, flags=re.MULTILINE)
    if n != 1:
        raise AssertionError(f"no line matching {pattern!r} in box_girder_ice3.toml's parametric text")
    return new


def parametric(directory: Path, *, modes: int | None = None, moving_forces: bool = False, name="box_girder_16") -> Path:
    """box_girder_ice3.toml with the 16 elements per span the data were exported from, at the
    examples' one speed (300 km/h) and record nodes (the mid-spans 8, 25, 42)."""
    text = data_module().parametric_text()
    # Each edit must find its line: a silently missed one (the example's speed list once gained a
    # comment) runs the parametric girder at another speed than the example it is compared with.
    text = _replace_line(text, r"speeds_kmh = \[[^\]]*\].*", "speeds_kmh = [300]")
    text = _replace_line(text, r"record_nodes = \[[^\]]*\].*", "record_nodes = [8, 25, 42]")
    text = _replace_line(text, r'name = "box_girder_ice3"', f'name = "{name}"')
    if modes is not None:
        text = text.replace('method = "isi"', f'method = "isi"\nmodes = {modes}')
    if moving_forces:
        text = text.replace('library = "ice3_8car"', 'library = "ice3_8car"\nmoving_forces = true')
    path = directory / f"{name}.toml"
    path.write_text(text, encoding="utf-8")
    return path


def variant(path: Path, old: str, new: str, name: str) -> Path:
    """A copy of the scenario ``path`` (same directory) with ``old`` replaced by ``new``."""
    text = path.read_text(encoding="utf-8")
    assert old in text, (path.name, old)
    out = path.with_name(name)
    out.write_text(text.replace(old, new).replace(f'name = "{path.stem}"', f'name = "{Path(name).stem}"'),
                   encoding="utf-8")
    return out


# ------------------------------------------------------------------ broken scenarios
def _edit(examples, kind, old, new, name="broken.toml"):
    return variant(examples[kind], old, new, name)


BROKEN = {
    # name: (kind, old text, new text, key path, fragment of the message)
    "two_kinds": ("matrices", 'matrices = { path = "box_girder_matrices", format = "matrix_market" }',
                  'matrices = { path = "box_girder_matrices" }\nmodes = { path = "box_girder_modes", track_lines = '
                  '[{ nodes = [0, 1] }] }', "bridge.modes", "given together with bridge.matrices"),
    "girder_key_beside_matrices": ("matrices", 'track_type = "ballasted"',
                                   'track_type = "ballasted"\nelements_per_span = 4', "bridge.elements_per_span",
                                   "not allowed together with bridge.matrices"),
    "missing_matrix_directory": ("matrices", 'path = "box_girder_matrices"', 'path = "no_such_dir"',
                                 "bridge.matrices.path", "does not exist"),
    "wrong_format": ("matrices", 'format = "matrix_market"', 'format = "harwell_boeing"',
                     "bridge.matrices.format", "no harwell_boeing matrix files found"),
    "unknown_format": ("matrices", 'format = "matrix_market"', 'format = "nastran"',
                       "bridge.matrices.format", "one of"),
    "unknown_unit_system": ("matrices", 'format = "matrix_market"', 'format = "matrix_market", units = "N-cm-g"',
                            "bridge.matrices.units", "one of"),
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
                       "bridge.modes.n_modes", "40 modes but the table holds 21"),
    "bad_unit_eccentricity": ("modes", 'eccentricity = "2.5 m"', 'eccentricity = "2.5 kg"',
                              "bridge.modes.track_lines[0].eccentricity", "is a mass; expected a length"),
    "pairs_and_lengths": ("modes", 'spans = [["0 m", "32 m"], ["32 m", "64 m"], ["64 m", "96 m"]]',
                          'spans = [["0 m", "32 m"], "32 m"]', "bridge.spans[1]", "a length in a list of"),
    "overlapping_spans": ("modes", '["32 m", "64 m"]', '["30 m", "64 m"]', "bridge.spans[1]", "overlaps"),
    "modes_with_analysis_modes": ("modes", 'method = "isi"', 'method = "isi"\nmodes = 4', "analysis.modes",
                                  "not with bridge.modes"),
    "coupled_with_modes": ("modes", 'method = "isi"', 'method = "coupled"', "analysis.method",
                           "'coupled' with bridge.modes"),
    "missing_script": ("opensees", 'box_girder_opensees_model.py"', 'no_such_model.py"', "bridge.opensees.script",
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
    """The broken scenario ``name`` of :data:`BROKEN` (with its broken data file) beside the examples
    (``examples``: kind -> scenario path, as :func:`copy_examples` gives); (path, key path, fragment)."""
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
