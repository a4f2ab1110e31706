"""Abaqus ``*MATRIX GENERATE`` / ``*MATRIX OUTPUT`` matrices in the node-DOF (coordinate) form.

Format: Abaqus Analysis User's Guide, "Generating structural matrices" (``*MATRIX GENERATE,
STIFFNESS, MASS, VISCOUS DAMPING`` with ``*MATRIX OUTPUT, STIFFNESS, MASS, VISCOUS DAMPING,
FORMAT=MATRIX INPUT``), and the Abaqus Keywords Reference, ``*MATRIX OUTPUT``: the text files
``<job>_STIF<n>.mtx``, ``<job>_MASS<n>.mtx``, ``<job>_DMPV<n>.mtx`` hold one entry of the lower
triangle per line, ``row node, row dof, column node, column dof, value``, with the DOFs numbered
1..6 (ux, uy, uz, rx, ry, rz); lines starting with ``*`` are comments. The DOF map is in the
files themselves: the equations are the (node, dof) pairs that occur in any of them, ordered by
node label, then DOF. A file that holds the full matrix (every pair in both orders) is read too.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from trainbridge._files import open_text
from trainbridge.errors import InputError, error_context
from trainbridge.interop.matrices import checked_path, format_value, lower_triangle, matrix_from_entries

# file name part of each matrix in Abaqus' naming <job>_<KIND><step>.mtx
FILE_KINDS = {"K": "STIF", "M": "MASS", "C": "DMPV"}


def read_entries(path) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(row (node, dof 0..5) pairs (m, 2), column pairs (m, 2), values (m,), line numbers (m,))."""
    path = checked_path(path, "Abaqus matrix")
    with open_text(path, "Abaqus matrix file", encoding="utf-8", errors="replace") as handle:  # regular only
        text = handle.read()
    numbers, records = [], []
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("*"):
            continue
        fields = [field.strip() for field in stripped.split(",")]
        if fields[-1] == "":
            fields.pop()
        if len(fields) != 5:
            raise InputError(f"{path}: line {number}: {len(fields)} fields, expected 5 (row node, row dof, "
                             f"column node, column dof, value)" + ("; is the file truncated?" if
                                                                    number == len(text.splitlines()) else ""))
        numbers.append(number)
        records.append(fields)
    if not records:
        raise InputError(f"{path}: no matrix entries (lines 'row node, row dof, column node, column dof, value')")
    table = np.array(records)
    lines = np.array(numbers)
    integers = np.empty((len(table), 4), dtype=np.int64)
    for column, name in enumerate(("row node", "row dof", "column node", "column dof")):
        try:
            integers[:, column] = table[:, column].astype(np.int64)
        except ValueError:
            k = next(k for k, cell in enumerate(table[:, column]) if not cell.lstrip("+-").isdigit())
            raise InputError(f"{path}: line {lines[k]}: {name} {str(table[k, column])!r} is not an integer") from None
    try:
        values = table[:, 4].astype(float)
    except ValueError:
        k = next(k for k, cell in enumerate(table[:, 4]) if not _is_number(cell))
        raise InputError(f"{path}: line {lines[k]}: value {str(table[k, 4])!r} is not a number") from None
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise InputError(f"{path}: line {lines[bad[0]]}: value {str(table[bad[0], 4])!r}; expected a finite number")
    for column in (1, 3):
        bad = np.flatnonzero((integers[:, column] < 1) | (integers[:, column] > 6))
        if bad.size:
            raise InputError(f"{path}: line {lines[bad[0]]}: DOF {integers[bad[0], column]}; expected 1..6 "
                             f"(ux, uy, uz, rx, ry, rz)")
    integers[:, [1, 3]] -= 1
    return integers[:, :2], integers[:, 2:], values, lines


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def read_matrices(paths: dict) -> tuple[dict, np.ndarray]:
    """({role: symmetric csr}, DOF map (n_eq, 2)) of Abaqus files ``{"K": path, "M": path, ...}``."""
    entries = {}
    for role, path in paths.items():
        with error_context(file=str(path)):
            entries[role] = read_entries(path)
    pairs = np.concatenate([np.concatenate([rows, cols]) for rows, cols, _, _ in entries.values()])
    dofs = np.unique(pairs, axis=0)  # sorted by node label, then DOF
    key = dofs[:, 0] * 6 + dofs[:, 1]
    matrices = {}
    for role, (rows, cols, values, lines) in entries.items():
        row_eq = np.searchsorted(key, rows[:, 0] * 6 + rows[:, 1])
        col_eq = np.searchsorted(key, cols[:, 0] * 6 + cols[:, 1])
        with error_context(file=str(paths[role])):
            matrices[role] = matrix_from_entries(row_eq, col_eq, values, len(dofs), str(paths[role]), lines)
    return matrices, dofs


def write_matrix(path, matrix, dofs: np.ndarray) -> Path:
    """The lower triangle, one ``row node, row dof, column node, column dof, value`` line per entry
    (DOFs 1..6, values to 17 significant digits)."""
    path = Path(path)
    lower = lower_triangle(matrix)
    rows, cols = dofs[lower.row], dofs[lower.col]
    with open(path, "w", encoding="utf-8") as handle:
        handle.write("** written by trainbridge: row node, row dof, column node, column dof, value\n")
        handle.writelines(f"{rn}, {rd + 1}, {cn}, {cd + 1}, {format_value(v)}\n"
                          for (rn, rd), (cn, cd), v in zip(rows.tolist(), cols.tolist(), lower.data.tolist()))
    return path


def role_of(path) -> str | None:
    """K, M or C from an Abaqus file name (``..._STIF1.mtx`` ...), None if it says nothing."""
    name = Path(path).name.upper()
    for role, kind in FILE_KINDS.items():
        if f"_{kind}" in name:
            return role
    return None


def is_abaqus_text(path) -> bool:
    """Whether the first data line has the five comma-separated fields of the node-DOF form."""
    with open_text(path, "Abaqus matrix file", encoding="utf-8", errors="replace") as handle:  # regular only
        for line in handle:
            stripped = line.strip()
            if stripped.startswith("%%MatrixMarket"):
                return False
            if stripped and not stripped.startswith("*"):
                return stripped.rstrip(",").count(",") == 4
    return False

