"""The deck's motion for ParaView (trainbridge export --format vtk|xdmf, written with meshio): read
back by meshio, the files give the record nodes at the girder's coordinates (nodes every 2.5 m along
x: two 20 m spans of 8 elements), its beam elements as line cells, and per exported time step the
displacement and acceleration the result holds, bit for bit (binary float64)."""

import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest

from trainbridge.cli import main
from trainbridge.export import export

from .conftest import ELEMENTS_PER_SPAN, SPANS


def expected_lines(run) -> set[tuple[float, float]]:
    """The beam elements as pairs of end abscissae, from the girder's definition."""
    out = set()
    start = 0.0
    for span in SPANS:
        h = span / ELEMENTS_PER_SPAN
        out |= {(round(start + k * h, 9), round(start + (k + 1) * h, 9)) for k in range(ELEMENTS_PER_SPAN)}
        start += span
    return out


def assert_mesh(points, cells, run):
    record_x = run.mesh_nodes[run.record_nodes][:, 0]
    np.testing.assert_array_equal(points, run.mesh_nodes[run.record_nodes])
    lines = {tuple(sorted((round(points[i, 0], 9), round(points[j, 0], 9)))) for i, j in cells}
    assert lines == expected_lines(run) and len(cells) == len(SPANS) * ELEMENTS_PER_SPAN
    assert np.all(points[:, 1] == 0.0) and len(record_x) == len(SPANS) * (ELEMENTS_PER_SPAN + 1)


@pytest.mark.slow  # 20 s in the full suite on the loaded 2-core machine (load ~7)
def test_vtk_series_reads_back(tmp_path, moving_force_file, moving_force_run):
    run = moving_force_run
    every = 9
    written = export(moving_force_file, "vtk", tmp_path / "vtk" / "deck.pvd", every=every)
    index = ET.parse(written[0]).getroot()
    entries = index.find("Collection").findall("DataSet")
    steps = np.arange(0, run.time.size, every)
    assert len(entries) == steps.size == len(written) - 1
    np.testing.assert_array_equal([float(e.get("timestep")) for e in entries], run.time[steps])
    for entry, step in zip(entries[:: max(1, len(entries) // 5)], steps[:: max(1, len(entries) // 5)]):
        mesh = meshio.read(written[0].parent / entry.get("file"))
        assert_mesh(mesh.points, mesh.cells_dict["line"], run)
        np.testing.assert_array_equal(mesh.point_data["displacement"], run.node_displacement[step][:, :3])
        np.testing.assert_array_equal(mesh.point_data["rotation"], run.node_displacement[step][:, 3:])
        np.testing.assert_array_equal(mesh.point_data["acceleration"], run.node_acceleration[step][:, :3])


@pytest.mark.slow  # 5 s in the full suite on the loaded 2-core machine (load ~7)
def test_xdmf_series_reads_back(tmp_path, moving_force_file, moving_force_run, capsys):
    run = moving_force_run
    assert main(["export", str(moving_force_file), "--format", "xdmf", "-o", str(tmp_path / "deck.xdmf"),
                 "--every", "25"]) == 0
    assert (tmp_path / "deck.h5").is_file()
    steps = np.arange(0, run.time.size, 25)
    with meshio.xdmf.TimeSeriesReader(tmp_path / "deck.xdmf") as reader:
        points, cells = reader.read_points_cells()
        assert_mesh(points, cells[0].data, run)
        assert reader.num_steps == steps.size
        for k in (0, steps.size // 2, steps.size - 1):
            t, point_data, _ = reader.read_data(k)
            assert t == run.time[steps[k]]
            np.testing.assert_array_equal(point_data["displacement"], run.node_displacement[steps[k]][:, :3])
            np.testing.assert_array_equal(point_data["acceleration"], run.node_acceleration[steps[k]][:, :3])


def test_vtk_of_a_sweep_or_a_file_without_mesh_is_an_input_error(tmp_path, moving_force_run, sweep_directory, capsys):
    old = moving_force_run.__class__(**{**moving_force_run.__dict__, "mesh_nodes": None, "mesh_elements": None})
    path = old.save(tmp_path / "old.nc")
    assert main(["export", str(path), "--format", "vtk"]) == 2
    assert "holds no bridge mesh" in capsys.readouterr().err
    assert main(["export", str(sweep_directory), "--format", "xdmf"]) == 2
    assert "holds no histories" in capsys.readouterr().err
