"""Modal tables (docs/external-bridges.md, "Modal tables"): lossless round trips, the
normalisation of exported modes against the model's own mass matrix, and every bad input."""

import shutil
import warnings

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.bridge import TrackLine
from trainbridge.interop.modal_table import (ModalTable, bridge_table, nodal_mass_matrix, read_modes,
                                             write_modes)
from trainbridge.modal_bridge import ModalBridge

from modal.conftest import small_girder
from tolerances import ROUND_OFF


def test_csv_and_netcdf_round_trips_are_exact(box_girder, box_table_dir, tmp_path):
    """The files keep every number bit for bit (17 significant digits in CSV, float64 in NetCDF):
    read back equals the table computed from the model, in both layouts."""
    table = bridge_table(box_girder, 10)
    for path in (box_table_dir, tmp_path / "modes.nc"):
        if path.suffix == ".nc":
            write_modes(table, path)
        back = read_modes(path)
        for key in ("frequencies", "damping", "shapes", "coordinates", "node_labels", "mode_numbers"):
            np.testing.assert_array_equal(getattr(back, key), getattr(table, key), err_msg=key)
        assert back.kinds == table.kinds
        assert back.absent_rotations == ()


def test_exported_modes_are_mass_normalised_and_damped_as_the_model(box_girder, box_table_dir):
    """Second method inside the project: φᵢᵀ M φⱼ with the model's own consistent mass matrix
    (every node of the girder is a track node, so the exported nodes hold all its mass) is the
    identity to rounding (1e-12: products of 3 x 10 x 6 DOFs in float64); the frequencies are those
    of Bridge.frequencies and each ratio is the Rayleigh rule ζ = a_m/(2ω) + a_k ω/2 evaluated here
    from the model's coefficients (2 % at the first vertical mode, 5.10 Hz)."""
    table = read_modes(box_table_dir)
    mass = nodal_mass_matrix(box_girder, table.node_labels)
    np.testing.assert_allclose(table.modal_mass_products(mass), np.eye(10), rtol=0, atol=ROUND_OFF)
    np.testing.assert_array_equal(table.frequencies, box_girder.frequencies(10))
    am, ak = box_girder.rayleigh_coefficients
    omega = 2 * np.pi * table.frequencies
    np.testing.assert_allclose(table.damping, am / (2 * omega) + ak * omega / 2, rtol=1e-14)
    assert table.damping[0] == pytest.approx(0.02, rel=1e-9)
    table.check_mass_normalised(mass)  # passes


def test_a_table_scaled_by_1_1_is_caught(box_girder, box_table_dir):
    """Shapes 1.1 times too large give φᵀ M φ = 1.21, 21 % off the 1 % tolerance: the error names
    the first mode and the value, from the table and from ModalBridge.from_table alike."""
    table = read_modes(box_table_dir)
    mass = nodal_mass_matrix(box_girder, table.node_labels)
    scaled = ModalTable(table.frequencies, table.damping, 1.1 * table.shapes, table.node_labels, table.coordinates,
                        table.mode_numbers, table.kinds, source="scaled table")
    with pytest.raises(tb.InputError, match=r"scaled table: mode 1 is not mass-normalised: φᵀ M φ = 1\.21,"):
        scaled.check_mass_normalised(mass)
    line = TrackLine(nodes=tuple(table.node_labels.tolist()), eccentricity=2.5, height=1.64)
    with pytest.raises(tb.InputError, match=r"mode 1 is not mass-normalised: φᵀ M φ = 1\.21"):
        ModalBridge.from_table(scaled, track_lines=[line], masses=mass)
    lumped = np.zeros((table.n_nodes, 6))
    with pytest.raises(tb.InputError, match=r"mode 1 is not mass-normalised: φᵀ M φ = 0,"):
        scaled.check_mass_normalised(lumped)
    with pytest.raises(tb.InputError, match=r"masses: expected a \(198, 198\) matrix .* or lumped masses \(33, 6\), "
                                            r"got \(3, 6\)"):
        table.check_mass_normalised(np.ones((3, 6)))


def test_unsorted_modes_are_read_without_complaint(small_table_dir, tmp_path):
    """Modes listed in any order are fine: the same table, and `lowest` orders by frequency."""
    path = _copy(small_table_dir, tmp_path)
    lines = (path / "frequencies.csv").read_text().splitlines()
    (path / "frequencies.csv").write_text("\n".join([lines[0]] + lines[:0:-1]) + "\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        table = read_modes(path)
    original = read_modes(small_table_dir)
    assert table.mode_numbers.tolist() == [3, 2, 1]
    np.testing.assert_array_equal(table.shapes[::-1], original.shapes)
    np.testing.assert_array_equal(table.lowest(2).frequencies, original.frequencies[:2])


def test_absent_rotations(small_table_dir, tmp_path):
    """Without rotation columns the rotations are absent (NaN), and so are empty cells."""
    path = _copy(small_table_dir, tmp_path)
    _edit(path / "shapes.csv", lambda rows: [r[:5] for r in rows])
    assert read_modes(path).absent_rotations == ("rx", "ry", "rz")
    path = _copy(small_table_dir, tmp_path / "b")
    _edit(path / "shapes.csv", lambda rows: [r[:6] + ["", r[7]] if k else r for k, r in enumerate(rows)])
    table = read_modes(path)
    assert table.absent_rotations == ("ry",)
    assert np.isnan(table.shapes[:, :, 4]).all() and np.isfinite(table.shapes[:, :, [0, 1, 2, 3, 5]]).all()


def _copy(source, target):
    target = target / "modes"
    shutil.copytree(source, target)
    return target


def _edit(path, change):
    rows = [line.split(",") for line in path.read_text().splitlines()]
    path.write_text("\n".join(",".join(r) for r in change(rows)) + "\n")


def _set(row_index, column, value):
    def change(rows):
        k = rows[0].index(column)
        rows[row_index][k] = value
        return rows
    return change


# (file, edit of its rows, message): rows[0] is the header (file row 1), rows[j] is file row j + 1.
BAD_CSV = [
    ("frequencies.csv", _set(2, "frequency_hz", "0"), r"frequencies.csv, row 3: mode 2: frequency_hz = 0\.0: "
                                                      r"expected a positive frequency"),
    ("frequencies.csv", _set(1, "frequency_hz", "-4.5"), r"frequencies.csv, row 2: mode 1: frequency_hz = -4\.5"),
    ("frequencies.csv", _set(1, "frequency_hz", "inf"), r"frequencies.csv, row 2: frequency_hz = 'inf': expected a "
                                                        r"finite number"),
    ("frequencies.csv", _set(3, "damping_ratio", "1.0"), r"frequencies.csv, row 4: mode 3: damping_ratio = 1\.0: "
                                                         r"expected a ratio in \[0, 1\)"),
    ("frequencies.csv", _set(1, "damping_ratio", "-0.01"), r"row 2: mode 1: damping_ratio = -0\.01"),
    ("frequencies.csv", _set(2, "mode", "1"), r"frequencies.csv, row 3: mode 1 is given again \(first in row 2\)"),
    ("frequencies.csv", _set(2, "frequency_hz", "fast"), r"frequencies.csv, row 3: frequency_hz = 'fast' is not a "
                                                         r"number"),
    ("frequencies.csv", lambda rows: rows[:3], r"shapes.csv, row \d+: mode 3 is not in frequencies.csv"),
    ("frequencies.csv", lambda rows: [r[1:] for r in rows], r"frequencies.csv, row 1: header .* missing column\(s\) "
                                                             r"\['mode'\]"),
    ("frequencies.csv", lambda rows: rows[:2] + [rows[2][:2]] + rows[3:], r"frequencies.csv, row 3: expected 4 "
                                                                           r"values"),
    ("shapes.csv", lambda rows: [r for r in rows if r[0] != "2"], r"shapes.csv: mode 2 has no shape at node 0 of "
                                                                  r"nodes.csv \(and at 4 more nodes\): mode 2 is "
                                                                  r"missing from shapes.csv"),
    ("shapes.csv", lambda rows: rows[:-1], r"shapes.csv: mode 3 has no shape at node 4 of nodes.csv$"),
    ("shapes.csv", lambda rows: rows + [rows[3]], r"shapes.csv, row 17: mode 1, node 2 is given again \(first in row "
                                                  r"4\)"),
    ("shapes.csv", _set(4, "node", "99"), r"shapes.csv, row 5: node 99 is not in nodes.csv"),
    ("shapes.csv", _set(4, "uz", "nan"), r"shapes.csv, row 5: uz = 'nan': expected a finite number"),
    ("shapes.csv", _set(4, "uz", ""), r"shapes.csv, row 5: uz = '' is not a number"),
    ("shapes.csv", _set(6, "rx", "-inf"), r"shapes.csv, row 7: rx = -inf: expected a finite number \(or an empty "
                                          r"cell for an absent rotation\)"),
    ("nodes.csv", _set(3, "node", "1"), r"nodes.csv, row 4: node '1' is given again \(first in row 3\)"),
    ("nodes.csv", _set(3, "x", "nan"), r"nodes.csv, row 4: x = 'nan': expected a finite number"),
    ("nodes.csv", lambda rows: rows[:-1], r"shapes.csv, row \d+: node 4 is not in nodes.csv"),
]


@pytest.mark.parametrize("name, change, message", BAD_CSV, ids=[f"{b[0]}-{k}" for k, b in enumerate(BAD_CSV)])
def test_bad_csv_tables(small_table_dir, tmp_path, name, change, message):
    path = _copy(small_table_dir, tmp_path)
    _edit(path / name, change)
    with pytest.raises(tb.InputError, match=message) as err:
        read_modes(path)
    assert str(path) in str(err.value)  # the message names the file


def test_missing_files_and_paths(small_table_dir, tmp_path):
    with pytest.raises(tb.InputError, match=r"not a modal table: expected a directory holding frequencies.csv"):
        read_modes(tmp_path / "nothing.txt")
    path = _copy(small_table_dir, tmp_path)
    (path / "nodes.csv").unlink()
    with pytest.raises(tb.InputError, match=r"nodes.csv: no such file"):
        read_modes(path)
    with pytest.raises(tb.InputError, match=r"no such file"):
        read_modes(tmp_path / "absent.nc")


def test_bad_netcdf_tables(small_table_dir, tmp_path):
    """The same checks on the NetCDF layout: the message names the file, the variable and the mode."""
    import xarray as xr

    good = tmp_path / "good.nc"
    write_modes(read_modes(small_table_dir), good)
    ds = tb.read_dataset(good)
    cases = [
        (lambda d: d.assign(frequency_hz=d.frequency_hz * [1, -1, 1]),
         r"frequency_hz\[mode=2\] \(index 1\) = -\d.*: expected a positive finite frequency"),
        (lambda d: d.assign(damping_ratio=d.damping_ratio + 1),
         r"damping_ratio\[mode=1\] \(index 0\) = 1\.02: expected a ratio in \[0, 1\)"),
        (lambda d: d.drop_vars("shape"), r"variable 'shape' missing"),
        (lambda d: d.assign(x=("mode", d.frequency_hz.values)), r"variable 'x' has dimensions \('mode',\), expected "
                                                                r"\('node',\)"),
        (lambda d: d.assign_coords(node=[0, 1, 2, 2, 4]), r"node 2 is given more than once"),
        (lambda d: d.assign_coords(mode=[1, 1, 3]), r"mode 1 is given more than once"),
        (lambda d: d.assign(shape=d["shape"].where(d.node != 3)), r"mode 1, node 3: ux must be finite, got nan"),
        (lambda d: d.assign_coords(component=["ux", "uy", "uz", "rx", "ry", "ux"]), r"coordinate 'component'"),
    ]
    for k, (change, message) in enumerate(cases):
        path = tmp_path / f"bad{k}.nc"
        tb.write_dataset_atomic(change(ds.copy()), path)
        with pytest.raises(tb.InputError, match=message) as err:
            read_modes(path)
        assert str(path) in str(err.value), k
    assert isinstance(ds, xr.Dataset)


def test_track_line_node_missing_from_the_table(small_table_dir):
    """A track line through a node the table does not have: the error names the table, the line and
    the node (before any deck is built)."""
    table = read_modes(small_table_dir)
    line = TrackLine(nodes=(0, 1, 2, 7), eccentricity=1.0, name="track 1")
    with pytest.raises(tb.InputError, match=r"modes: track line track 1: node 7 is not a node of the modal table "
                                            r"\(5 nodes"):
        ModalBridge.from_table(table, track_lines=[line])
    with pytest.raises(tb.InputError, match=r"give at least one track line"):
        ModalBridge.from_table(table, track_lines=[])


def test_bad_arrays_for_from_modes():
    """from_modes checks its arrays the same way (no file: the message names the modal bridge)."""
    shapes = np.zeros((2, 3, 6))
    kwargs = dict(node_labels=[1, 2, 3], coordinates=np.zeros((3, 3)), track_lines=[TrackLine(nodes=(1, 2, 3))],
                  name="mine")
    with pytest.raises(tb.InputError, match=r"modal bridge 'mine': shapes: expected shape \(2, 4, 6\)"):
        ModalBridge.from_modes([1.0, 2.0], shapes, 0.02, **dict(kwargs, node_labels=[1, 2, 3, 4]))
    with pytest.raises(tb.InputError, match=r"modal bridge 'mine': mode 2: frequency_hz must be a positive"):
        ModalBridge.from_modes([1.0, np.nan], shapes, 0.02, **kwargs)
    with pytest.raises(tb.InputError, match=r"modal bridge 'mine': damping: expected a ratio or 2 ratios, got 3"):
        ModalBridge.from_modes([1.0, 2.0], shapes, [0.1, 0.1, 0.1], **kwargs)
    with pytest.raises(tb.InputError, match=r"mode 1: damping_ratio must lie in \[0, 1\), got 1\.5"):
        ModalBridge.from_modes([1.0, 2.0], shapes, [1.5, 0.1], **kwargs)
    with pytest.raises(tb.InputError, match=r"node 2 is given more than once"):
        ModalBridge.from_modes([1.0, 2.0], shapes, 0.02, **dict(kwargs, node_labels=[1, 2, 2]))


def test_export_rejects_unknown_nodes(tmp_path):
    with pytest.raises(tb.InputError, match=r"export_modes node: node index must be an integer in \[0, 5\)"):
        bridge_table(small_girder(), 2, nodes=[0, 9])
