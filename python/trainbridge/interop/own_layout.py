"""trainbridge's own matrix layout: a directory of CSV files, or one NetCDF4 file.

Both hold the same tables (columns and units in ``docs/external-bridges.md``, "Matrix formats"):
K, M and optionally C in coordinate form (1-based ``row, col, value``, one triangle or the full
matrix), the DOF map (``equation, node, dof``), the nodes (``label, x, y, z``) and optionally the
track lines. The NetCDF file is written and read with xarray on the h5netcdf engine.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import scipy.sparse as sparse

from trainbridge._files import open_text
from trainbridge.errors import InputError
from trainbridge.interop.matrices import (DOF_NAMES, MatrixSet, checked_path, format_value, lower_triangle,
                                          matrix_from_entries)
from trainbridge.interop.tables import (dofs_from_equations, make_track_line, read_dof_map_csv, read_nodes_csv,
                                        read_track_lines_csv, write_dof_map_csv, write_nodes_csv,
                                        write_track_lines_csv)

CSV_FILES = {"K": "K.csv", "M": "M.csv", "C": "C.csv", "dofs": "dofs.csv", "nodes": "nodes.csv",
             "track_lines": "track_lines.csv"}
UNITS = {"K": "N/m, N/rad, N m/rad (by DOF pair)", "M": "kg, kg m, kg m^2 (by DOF pair)",
         "C": "N s/m, N s/rad, N m s/rad (by DOF pair)"}
LAYOUT = "trainbridge matrices 1"


# ---------------------------------------------------------------------------------------- CSV
def read_triplets_csv(path, n_equations: int) -> sparse.csr_matrix:
    """A symmetric matrix from a CSV ``row,col,value`` (1-based, over ``n_equations`` equations)."""
    path = checked_path(path, "matrix CSV")
    try:
        with open_text(path, "matrix table", newline="", encoding="utf-8") as handle:  # a regular file only
            rows = [(k + 1, row) for k, row in enumerate(csv.reader(handle)) if row and any(c.strip() for c in row)]
    except UnicodeDecodeError as err:  # binary content
        raise InputError(f"{path}: byte {err.start + 1} is not UTF-8 text; expected a CSV text file") from None
    except csv.Error as err:  # e.g. a NUL byte
        raise InputError(f"{path}: not a CSV text file ({err})") from None
    if not rows or [c.strip().lower() for c in rows[0][1][:3]] != ["row", "col", "value"]:
        raise InputError(f"{path}: line 1: expected the header row,col,value")
    body = rows[1:]
    if not body:
        raise InputError(f"{path}: no matrix entries")
    short = [number for number, row in body if len(row) < 3]
    if short:
        raise InputError(f"{path}: line {short[0]}: fewer than 3 fields (row,col,value); is the file truncated?")
    lines = np.array([number for number, _ in body])
    table = np.array([row[:3] for _, row in body])
    numbers = []
    for column, name, kind in ((0, "row", np.int64), (1, "col", np.int64), (2, "value", float)):
        try:
            numbers.append(np.char.strip(table[:, column]).astype(kind))
        except ValueError:
            for k, cell in enumerate(table[:, column]):
                try:
                    kind(cell.strip())
                except ValueError:
                    raise InputError(f"{path}: line {lines[k]}: {name} {cell.strip()!r} is not "
                                     f"{'an integer' if kind is np.int64 else 'a number'}") from None
            raise
    row, col, value = numbers
    for name, index in (("row", row), ("col", col)):
        bad = np.flatnonzero((index < 1) | (index > n_equations))
        if bad.size:
            raise InputError(f"{path}: line {lines[bad[0]]}: {name} {index[bad[0]]} out of range; the DOF map has "
                             f"{n_equations} equations (1-based)")
    return matrix_from_entries(row - 1, col - 1, value, n_equations, str(path), lines)


def write_triplets_csv(path, matrix) -> Path:
    """The lower triangle as ``row,col,value`` (1-based, 17 significant digits)."""
    path = Path(path)
    lower = lower_triangle(matrix)
    with open(path, "w", newline="", encoding="utf-8") as handle:
        handle.write("row,col,value\n")
        handle.writelines(f"{r + 1},{c + 1},{format_value(v)}\n"
                          for r, c, v in zip(lower.row.tolist(), lower.col.tolist(), lower.data.tolist()))
    return path


def read_csv_directory(directory) -> MatrixSet:
    directory = Path(directory)
    dofs = read_dof_map_csv(directory / CSV_FILES["dofs"])
    matrices = {role: read_triplets_csv(directory / CSV_FILES[role], len(dofs))
                for role in ("K", "M", "C") if role != "C" or (directory / CSV_FILES["C"]).is_file()}
    return MatrixSet(**matrices, dofs=dofs, **companions(directory), source=str(directory))


def companions(directory: Path) -> dict:
    """Nodes and track lines of our own CSV files in ``directory``, where they exist."""
    extra = {}
    if (directory / CSV_FILES["nodes"]).is_file():
        extra["node_labels"], extra["coordinates"] = read_nodes_csv(directory / CSV_FILES["nodes"])
    if (directory / CSV_FILES["track_lines"]).is_file():
        extra["track_lines"] = read_track_lines_csv(directory / CSV_FILES["track_lines"])
    return extra


def write_companions(directory: Path, matrix_set: MatrixSet) -> dict:
    written = {}
    if matrix_set.coordinates is not None:
        written["nodes"] = write_nodes_csv(directory / CSV_FILES["nodes"], matrix_set.node_labels,
                                           matrix_set.coordinates)
    if matrix_set.track_lines:
        written["track_lines"] = write_track_lines_csv(directory / CSV_FILES["track_lines"], matrix_set.track_lines)
    return written


def write_csv_directory(matrix_set: MatrixSet, directory) -> dict:
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    written = {role: write_triplets_csv(directory / CSV_FILES[role], m) for role, m in matrix_set.matrices().items()}
    written["dofs"] = write_dof_map_csv(directory / CSV_FILES["dofs"], matrix_set.dofs)
    written.update(write_companions(directory, matrix_set))
    return written


# ------------------------------------------------------------------------------------- NetCDF
def write_netcdf(matrix_set: MatrixSet, path) -> Path:
    import xarray as xr  # here, not at import: xarray costs start-up

    path = Path(path)
    data = {
        "dof_node": (("equation",), matrix_set.dofs[:, 0], {"long_name": "node label of each equation"}),
        "dof": (("equation",), (matrix_set.dofs[:, 1] + 1).astype(np.int8),
                {"long_name": "node DOF of each equation", "flag_values": np.arange(1, 7, dtype=np.int8),
                 "flag_meanings": " ".join(DOF_NAMES)}),
    }
    for role, matrix in matrix_set.matrices().items():
        lower = lower_triangle(matrix)
        dim = f"{role}_entry"
        data[f"{role}_row"] = ((dim,), lower.row + 1,
                               {"long_name": f"1-based row (equation) of {role}, lower triangle"})
        data[f"{role}_col"] = ((dim,), lower.col + 1, {"long_name": f"1-based column (equation) of {role}"})
        data[f"{role}_value"] = ((dim,), lower.data, {"units": UNITS[role]})
    if matrix_set.coordinates is not None:
        data["node_label"] = (("node",), matrix_set.node_labels)
        data["node_coordinates"] = (("node", "axis"), matrix_set.coordinates, {"units": "m"})
    lines = matrix_set.track_lines
    if lines:
        width = max(len(line.nodes) for line in lines)
        nodes = np.zeros((len(lines), width), dtype=np.int64)
        for k, line in enumerate(lines):
            nodes[k, :len(line.nodes)] = line.nodes
        data["track_line_nodes"] = (("track_line", "track_line_node"), nodes,
                                    {"long_name": "node labels in the direction of travel; the first "
                                                  "track_line_node_count are used"})
        data["track_line_node_count"] = (("track_line",), np.array([len(line.nodes) for line in lines]))
        data["track_line_name"] = (("track_line",), np.array([line.name for line in lines], dtype=object))
        data["track_line_interpolation"] = (("track_line",), np.array(
            [getattr(line, "interpolation", "hermite") for line in lines], dtype=object))
        for key in ("start_abscissa", "eccentricity", "height", "half_gauge"):
            data[f"track_line_{key}"] = (("track_line",), np.array([getattr(line, key) for line in lines]),
                                         {"units": "m"})
    coords = {"equation": np.arange(1, matrix_set.n_equations + 1)}
    if matrix_set.coordinates is not None:
        coords["axis"] = ["x", "y", "z"]
    dataset = xr.Dataset(data, coords=coords, attrs={"layout": LAYOUT, "source": matrix_set.source})
    dataset.to_netcdf(path, engine="h5netcdf")
    return path


def _variable(dataset, name: str, path: Path) -> np.ndarray:
    if name not in dataset.variables:
        raise InputError(f"{path}: variable {name!r} is missing; expected the layout of docs/external-bridges.md")
    return dataset[name].values


def read_netcdf(path) -> MatrixSet:
    import xarray as xr  # here, not at import: xarray costs start-up

    path = checked_path(path, "NetCDF matrices")
    try:
        dataset = xr.load_dataset(path, engine="h5netcdf")
    except (OSError, ValueError) as error:
        raise InputError(f"{path}: not a readable NetCDF4/HDF5 file ({error}); is it truncated?") from None
    equations = _variable(dataset, "equation", path)
    node_dofs = np.column_stack([_variable(dataset, "dof_node", path), _variable(dataset, "dof", path)])
    bad = np.flatnonzero((node_dofs[:, 1] < 1) | (node_dofs[:, 1] > 6))
    if bad.size:
        raise InputError(f"{path}: dof[{bad[0]}] = {node_dofs[bad[0], 1]}; expected 1..6 (ux..rz)")
    node_dofs[:, 1] -= 1
    dofs = dofs_from_equations(equations, node_dofs, f"{path}: equation", lines=[f"index {k}" for k in
                                                                                  range(len(equations))])
    n = len(dofs)
    matrices = {}
    for role in ("K", "M", "C"):
        if role == "C" and "C_value" not in dataset.variables:
            continue
        rows, cols, values = (_variable(dataset, f"{role}_{part}", path) for part in ("row", "col", "value"))
        if not np.issubdtype(values.dtype, np.floating):
            raise InputError(f"{path}: {role}_value is of type {values.dtype}; expected real numbers")
        for name, index in ((f"{role}_row", rows), (f"{role}_col", cols)):
            out = np.flatnonzero((index < 1) | (index > n))
            if out.size:
                raise InputError(f"{path}: {name}[{out[0]}] = {index[out[0]]} out of range; the DOF map has {n} "
                                 f"equations (1-based)")
        matrices[role] = matrix_from_entries(rows - 1, cols - 1, values, n, f"{path}: {role}",
                                             lines=[f"entry {k}" for k in range(len(rows))])
    extra = {}
    if "node_label" in dataset.variables:
        extra["node_labels"] = _variable(dataset, "node_label", path)
        extra["coordinates"] = _variable(dataset, "node_coordinates", path)
    if "track_line_nodes" in dataset.variables:
        nodes, counts = _variable(dataset, "track_line_nodes", path), _variable(dataset, "track_line_node_count", path)
        values = {key: _variable(dataset, f"track_line_{key}", path) for key in
                  ("name", "interpolation", "start_abscissa", "eccentricity", "height", "half_gauge")}
        texts = ("name", "interpolation")
        extra["track_lines"] = tuple(
            make_track_line(nodes[k, :counts[k]], where=f"{path}: track line {k}",
                            **{key: str(v[k]) if key in texts else float(v[k]) for key, v in values.items()})
            for k in range(len(counts)))
    return MatrixSet(**matrices, dofs=dofs, **extra, source=str(path))
