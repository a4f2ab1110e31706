"""The small CSV tables that go with exported matrices: the DOF map, the nodes, the track lines.

Their columns and units are documented in ``docs/external-bridges.md`` ("Matrix formats"). Every
file has a header row; columns are found by name, so their order is free and extra columns are
ignored. Equation numbers are 1-based, as the row numbers of the matrix files they describe.
"""

from __future__ import annotations

import csv
import dataclasses
from pathlib import Path

import numpy as np

from trainbridge.bridge import TrackLine
from trainbridge._files import open_text
from trainbridge.errors import InputError
from trainbridge.interop.matrices import DOF_NAMES, checked_path, dof_component, first_repeat, format_value, place

INTERPOLATIONS = ("hermite", "linear")


def csv_lines(path: Path, kind: str, where: str, encoding: str = "utf-8") -> list[tuple[int, list[str]]]:
    """[(line number, fields)] of the rows of a CSV text file that are neither blank nor ``#`` comments;
    ``kind`` names the file for :func:`open_text`, ``where`` starts the error messages."""
    try:
        with open_text(path, kind, newline="", encoding=encoding) as handle:  # a regular file only
            return [(k + 1, row) for k, row in enumerate(csv.reader(handle))
                    if row and any(cell.strip() for cell in row) and not row[0].lstrip().startswith("#")]
    except UnicodeDecodeError as err:  # binary content
        raise InputError(f"{where}: byte {err.start + 1} is not UTF-8 text; expected a CSV text file") from None
    except csv.Error as err:  # e.g. a NUL byte
        raise InputError(f"{where}: not a CSV text file ({err})") from None


def _rows(path: Path, what: str, required: tuple[str, ...], aliases: dict | None = None):
    """(column index by name, [(line number, fields)]) of a CSV file with a header row."""
    path = checked_path(path, what)
    lines = csv_lines(path, "table", f"{path}: {what}")
    if not lines:
        raise InputError(f"{path}: {what}: empty file; expected a header row with {', '.join(required)}")
    header = [cell.strip().lower() for cell in lines[0][1]]
    for alias, name in (aliases or {}).items():
        if alias in header and name not in header:
            header[header.index(alias)] = name
    missing = [name for name in required if name not in header]
    if missing:
        raise InputError(f"{path}: line {lines[0][0]}: {what} header {lines[0][1]} lacks the column(s) "
                         f"{', '.join(missing)}")
    columns = {name: header.index(name) for name in header}
    body = lines[1:]
    for number, row in body:
        if len(row) < len(header):
            raise InputError(f"{path}: line {number}: {len(row)} fields, expected {len(header)} "
                             f"({', '.join(header)}); is the file truncated?")
    return columns, body


def _integer(text: str, where: str, column: str) -> int:
    try:
        return int(text.strip())
    except ValueError:
        raise InputError(f"{where}: {column} {text.strip()!r} is not an integer") from None


def _number(text: str, where: str, column: str) -> float:
    try:
        value = float(text.strip())
    except ValueError:
        raise InputError(f"{where}: {column} {text.strip()!r} is not a number") from None
    if not np.isfinite(value):
        raise InputError(f"{where}: {column} is {value}; expected a finite number")
    return value


def dofs_from_equations(equations: np.ndarray, node_dofs: np.ndarray, where: str, lines=None) -> np.ndarray:
    """The (n_eq, 2) DOF map ordered by equation, after checking that the 1-based equation numbers
    are 1..n each once."""
    equations = np.asarray(equations, dtype=np.int64)
    lines = np.arange(1, len(equations) + 1) if lines is None else np.asarray(lines)
    n = len(equations)
    missing = np.setdiff1d(np.arange(1, n + 1), equations)
    hint = f" (equation {missing[0]} is missing)" if missing.size else ""
    bad = np.flatnonzero((equations < 1) | (equations > n))
    if bad.size:
        raise InputError(f"{where}: {place(lines[bad[0]])}: equation {equations[bad[0]]} out of range 1..{n} for "
                         f"{n} equations (1-based){hint}")
    repeat = first_repeat(equations)
    if repeat is not None:
        first, second = repeat
        raise InputError(f"{where}: {place(lines[second])}: equation {equations[second]} repeats "
                         f"{place(lines[first])}{hint}; expected each equation once")
    dofs = np.empty((n, 2), dtype=np.int64)
    dofs[equations - 1] = node_dofs
    return dofs


def read_dof_map_csv(path) -> np.ndarray:
    """The (n_eq, 2) DOF map of a CSV ``equation,node,dof`` (dof ux..rz, UX..ROTZ or 1..6;
    ``component`` is accepted for ``dof``)."""
    columns, body = _rows(path, "DOF map", ("equation", "node", "dof"), {"component": "dof"})
    equations, node_dofs, lines = [], [], []
    for number, row in body:
        where = f"{path}: line {number}"
        equations.append(_integer(row[columns["equation"]], where, "equation"))
        node_dofs.append((_integer(row[columns["node"]], where, "node"), dof_component(row[columns["dof"]], where)))
        lines.append(number)
    if not body:
        raise InputError(f"{path}: DOF map has no equations")
    return dofs_from_equations(np.array(equations), np.array(node_dofs), str(path), lines)


def write_dof_map_csv(path, dofs: np.ndarray) -> Path:
    path = Path(path)
    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(["equation", "node", "dof"])
        writer.writerows((k + 1, int(node), DOF_NAMES[int(c)]) for k, (node, c) in enumerate(dofs))
    return path


def read_nodes_csv(path) -> tuple[np.ndarray, np.ndarray]:
    """(labels (n,), coordinates (n, 3) [m]) of a CSV ``node,x,y,z`` (``label`` is accepted for ``node``),
    the layout of the modal tables' ``nodes.csv`` too."""
    columns, body = _rows(path, "nodes", ("node", "x", "y", "z"), {"label": "node"})
    labels = np.empty(len(body), dtype=np.int64)
    xyz = np.empty((len(body), 3))
    for k, (number, row) in enumerate(body):
        where = f"{path}: line {number}"
        labels[k] = _integer(row[columns["node"]], where, "node")
        xyz[k] = [_number(row[columns[axis]], where, axis) for axis in "xyz"]
    return labels, xyz


def write_nodes_csv(path, labels, coordinates) -> Path:
    path = Path(path)
    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(["node", "x", "y", "z"])
        writer.writerows([int(label)] + [format_value(v) for v in xyz] for label, xyz in zip(labels, coordinates))
    return path


def make_track_line(nodes, start_abscissa, eccentricity, height, half_gauge, name, interpolation, where: str):
    """A TrackLine with node labels; ``interpolation`` is kept where TrackLine has that field."""
    if interpolation not in INTERPOLATIONS:
        raise InputError(f"{where}: interpolation {interpolation!r}; expected one of {INTERPOLATIONS}")
    if len(nodes) < 2:
        raise InputError(f"{where}: a track line needs at least 2 nodes, got {len(nodes)}")
    if not half_gauge > 0:
        raise InputError(f"{where}: half_gauge must be > 0 m, got {half_gauge}")
    values = dict(nodes=tuple(int(n) for n in nodes), start_abscissa=float(start_abscissa),
                  eccentricity=float(eccentricity), height=float(height), half_gauge=float(half_gauge), name=name)
    if "interpolation" in {f.name for f in dataclasses.fields(TrackLine)}:
        values["interpolation"] = interpolation
    return TrackLine(**values)


_TRACK_COLUMNS = ("name", "start_abscissa", "eccentricity", "height", "half_gauge", "interpolation", "nodes")


def read_track_lines_csv(path) -> tuple:
    """Track lines from a CSV with one row per line: ``name, start_abscissa, eccentricity, height,
    half_gauge, interpolation, nodes`` (lengths in m; ``nodes`` the node labels in the direction
    of travel, separated by spaces)."""
    columns, body = _rows(path, "track lines", ("nodes",))
    lines = []
    for number, row in body:
        where = f"{path}: line {number}"

        def cell(name, default):
            return row[columns[name]].strip() if name in columns and row[columns[name]].strip() else default

        nodes = [_integer(token, where, "nodes") for token in cell("nodes", "").split()]
        numbers = {key: _number(cell(key, default), where, key) for key, default in
                   (("start_abscissa", "0"), ("eccentricity", "0"), ("height", "0"), ("half_gauge", "0.75"))}
        lines.append(make_track_line(nodes, name=cell("name", ""), interpolation=cell("interpolation", "hermite"),
                                     where=where, **numbers))
    return tuple(lines)


def write_track_lines_csv(path, track_lines) -> Path:
    path = Path(path)
    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(_TRACK_COLUMNS)
        for line in track_lines:
            writer.writerow([line.name, format_value(line.start_abscissa), format_value(line.eccentricity),
                             format_value(line.height), format_value(line.half_gauge),
                             getattr(line, "interpolation", "hermite"), " ".join(str(int(n)) for n in line.nodes)])
    return path
