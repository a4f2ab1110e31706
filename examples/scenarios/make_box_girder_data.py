"""Write the data files of the bundled external-bridge scenarios from our own box girder:

    python examples/scenarios/make_box_girder_data.py

The girder is that of box_girder_ice3.toml with 16 elements per span (the mesh of the OpenSees
example, examples/external/box_girder_model.py). Written here:

- ``box_girder_matrices/``: its free-DOF K, M, C (Matrix Market, 17 significant digits) with the
  DOF map, nodes and track line (``trainbridge.interop.export_bridge``), read by
  box_girder_imported.toml;
- ``box_girder_modes/``: its lowest ``N_MODES`` modes, mass-normalised, at the deck nodes, each with
  its Rayleigh damping ratio (``trainbridge.interop.modal_table.export_modes``), read by
  box_girder_modal.toml;
- ``box_girder_batch_nodes.csv``: the node tags and coordinates of the OpenSeesPy model of
  examples/external/box_girder_model.py (the program of box_girder_batch.toml), as its batch job
  numbers them (100 k + j: span k = 1..3, node j = 0..16).

tests/scenario/test_external_bridges.py checks that the committed files are what this writes.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ELEMENTS_PER_SPAN = 16
N_MODES = 21  # up to the third vertical frequency 45.9 Hz of the 32 m spans: the EN 1990 A2 cut-off
#              max(30 Hz, 1.5 f1, f3) of the deck acceleration is then known from the table alone


def parametric_text(elements_per_span: int = ELEMENTS_PER_SPAN) -> str:
    """box_girder_ice3.toml with ``elements_per_span`` elements per span."""
    text = (HERE / "box_girder_ice3.toml").read_text(encoding="utf-8")
    return text.replace("elements_per_span = 10", f"elements_per_span = {elements_per_span}")


def box_girder(elements_per_span: int = ELEMENTS_PER_SPAN):
    """Our own Bridge of box_girder_ice3.toml's [bridge] with ``elements_per_span``."""
    from trainbridge.scenario import load_scenario

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "box_girder.toml"
        path.write_text(parametric_text(elements_per_span), encoding="utf-8")
        return load_scenario(path).build_bridge()


def write(directory: Path = HERE) -> list[Path]:
    from trainbridge.interop import export_bridge
    from trainbridge.interop.modal_table import export_modes

    bridge = box_girder()
    written = list(export_bridge(bridge, directory / "box_girder_matrices", "matrix_market").values())
    export_modes(bridge, N_MODES, directory / "box_girder_modes")
    written += sorted((directory / "box_girder_modes").iterdir())
    return written + [write_opensees_nodes(directory / "box_girder_batch_nodes.csv")]


def write_opensees_nodes(path: Path) -> Path:
    """node,x,y,z of the OpenSees box girder's deck (its tags; x from the spans, y = z = 0)."""
    from trainbridge.interop.tables import write_nodes_csv

    spans, n = (32.0, 32.0, 32.0), ELEMENTS_PER_SPAN
    tags, xyz, x0 = [], [], 0.0
    for k, length in enumerate(spans):
        for j in range(n + 1):
            tags.append(100 * (k + 1) + j)
            xyz.append((x0 + length * j / n, 0.0, 0.0))
        x0 += length
    return write_nodes_csv(path, tags, xyz)


if __name__ == "__main__":
    for p in write(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE):
        print(p)
