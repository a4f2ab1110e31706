"""Helpers of the external-bridge scenario tests (tests/scenario/test_external_bridges.py,
tests/cli/test_cli_external.py): the bundled box_girder_*.toml scenarios copied with their data
into a temporary directory, and the parametric girder they were exported from. These are the
models under test, not references."""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "examples" / "scenarios"
EXTERNAL = ROOT / "examples" / "external"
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
    batch job named by absolute path, the batch runs kept in ``directory``); kind -> scenario path."""
    for name in DATA:
        source = SCENARIOS / name
        (shutil.copytree if source.is_dir() else shutil.copy)(source, directory / name)
    out = {}
    for kind, name in KINDS.items():
        text = (SCENARIOS / name).read_text(encoding="utf-8")
        text = text.replace('"../external/box_girder_model.py"', f'"{EXTERNAL / "box_girder_model.py"}"')
        text = text.replace('"{scenario_dir}/../external/opensees_batch_job.py"', f'"{EXTERNAL / "opensees_batch_job.py"}"')
        (directory / name).write_text(text, encoding="utf-8")
        out[kind] = directory / name
    return out


def parametric(directory: Path, *, modes: int | None = None, moving_forces: bool = False, name="box_girder_16") -> Path:
    """box_girder_ice3.toml with the 16 elements per span the data were exported from, at the
    examples' one speed (300 km/h) and record nodes (the mid-spans 8, 25, 42)."""
    text = data_module().parametric_text()
    text = text.replace("speeds_kmh = [250, 300, 350]", "speeds_kmh = [300]")
    text = text.replace("record_nodes = [5, 16, 27]", "record_nodes = [8, 25, 42]")
    text = text.replace('name = "box_girder_ice3"', f'name = "{name}"')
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
