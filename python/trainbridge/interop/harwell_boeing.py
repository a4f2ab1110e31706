"""Harwell-Boeing files (ANSYS ``HBMAT``) with the ANSYS equation-to-node/DOF mapping file.

Format: I. S. Duff, R. G. Grimes, J. G. Lewis, *User's Guide for the Harwell-Boeing Sparse Matrix
Collection (Release I)*, CERFACS TR/PA/92/86 (1992), section 2 and appendix A. A file is fixed-width
Fortran text:

- line 1: title (A72), key (A8);
- line 2: TOTCRD, PTRCRD, INDCRD, VALCRD, RHSCRD (5I14): the number of lines of the whole data
  part, of the column pointers, of the row indices, of the values and of right-hand sides;
- line 3: MXTYPE (A3: R real / C complex / P pattern; S symmetric / U unsymmetric / H, Z, R;
  A assembled / E elemental), 11 blanks, NROW, NCOL, NNZERO, NELTVL (4I14);
- line 4: PTRFMT (A16), INDFMT (A16), VALFMT (A20), RHSFMT (A20): Fortran formats such as
  ``(10I8)`` and ``(1P,4E20.12)``;
- line 5 only when RHSCRD > 0 (right-hand sides are skipped here);
- then NCOL + 1 column pointers, NNZERO row indices (1-based, column by column) and NNZERO values.
  A symmetric (``RSA``) file holds the lower triangle only.

ANSYS writes K, M or C of a model this way with ``HBMAT, Fname, Ext, , ASCII, STIFF|MASS|DAMP,
NO, YES`` (Mechanical APDL Command Reference, ``HBMAT``), and with ``Mapping = YES`` a file
``Fname.mapping`` of lines ``equation node dof-label`` (labels UX, UY, UZ, ROTX, ROTY, ROTZ) under
a header line. Readers here accept real ``RSA`` and ``RUA`` files (an RUA one must be symmetric).
scipy.io.hb_read reads RUA only and splits fields on blanks, so this module reads the fixed-width
layout itself (numpy does the number conversion).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import scipy.sparse as sparse

from trainbridge._files import open_text
from trainbridge.errors import InputError
from trainbridge.interop.matrices import checked_path, dof_component, lower_triangle, require_symmetric
from trainbridge.interop.tables import dofs_from_equations

SUPPORTED_TYPES = ("RSA", "RUA")
_FORMAT = re.compile(r"^\(\s*(?:(?P<scale>[+-]?\d+)P\s*,?\s*)?(?P<repeat>\d*)\s*(?P<kind>ES|EN|I|E|D|F|G)"
                     r"(?P<width>\d+)(?:\.\d+)?(?:E\d+)?\s*\)$", re.IGNORECASE)


class _FortranFormat:
    """A repeated fixed-width edit descriptor such as ``(1P,4E20.12)``: fields per line and width."""

    def __init__(self, text: str, where: str):
        match = _FORMAT.match(text.strip())
        if not match:
            raise InputError(f"{where}: Fortran format {text.strip()!r} is not of the form (nIw), (nEw.d), "
                             f"(nDw.d), (nFw.d) or (kP,nEw.d)")
        self.kind = match["kind"].upper()
        self.repeat = int(match["repeat"] or 1)
        self.width = int(match["width"])
        self.scale = int(match["scale"] or 0)
        self.text = text.strip()


def _fields(lines: list[str], fmt: _FortranFormat, count: int, first_line: int, path: Path, what: str):
    """``count`` values of consecutive fixed-width lines, as float (or int for an I format)."""
    width = fmt.width
    padded = "".join(line.rstrip("\r\n").ljust(fmt.repeat * width)[:fmt.repeat * width] for line in lines)
    cells = np.frombuffer(padded.encode("ascii", errors="replace"), dtype=f"S{width}")
    filled = np.flatnonzero(np.char.strip(cells) != b"")
    if filled.size < count:
        raise InputError(f"{path}: {what}: expected {count} values in lines {first_line}.."
                         f"{first_line + len(lines) - 1}, found {filled.size}; is the file truncated?")
    slots = filled[:count]
    values = np.char.upper(np.char.strip(cells[slots]))
    try:
        if fmt.kind == "I":
            return values.astype(np.int64)
        numbers = np.char.replace(values, b"D", b"E").astype(float)
    except ValueError:
        for slot, cell in zip(slots, values):
            try:
                int(cell) if fmt.kind == "I" else float(cell.replace(b"D", b"E"))
            except ValueError:
                raise InputError(f"{path}: line {first_line + slot // fmt.repeat}: {what} field "
                                 f"{slot % fmt.repeat + 1} {cell.decode(errors='replace')!r} is not "
                                 f"{'an integer' if fmt.kind == 'I' else 'a number'} in format {fmt.text}") from None
        raise
    if fmt.scale:
        # Fortran input with a kP scale factor divides by 10**k only where the field has no exponent
        plain = (np.char.find(values, b"E") < 0) & (np.char.find(values, b"D") < 0)
        numbers = np.where(plain, numbers / 10.0**fmt.scale, numbers)
    return numbers


def _header_int(line: str, start: int, stop: int, path: Path, number: int, name: str) -> int:
    text = line[start:stop].strip()
    try:
        return int(text) if text else 0
    except ValueError:
        raise InputError(f"{path}: line {number}: {name} (columns {start + 1}-{stop}) {text!r} is not an "
                         f"integer") from None


def read_matrix(path) -> sparse.csr_matrix:
    """The symmetric matrix of a real RSA or RUA Harwell-Boeing file."""
    path = checked_path(path, "Harwell-Boeing matrix")
    with open_text(path, "Harwell-Boeing file", encoding="ascii", errors="replace") as handle:  # regular only
        lines = handle.readlines()
    if len(lines) < 4:
        raise InputError(f"{path}: {len(lines)} lines; a Harwell-Boeing file has 4 header lines and data; "
                         f"is it truncated?")
    card2, card3, card4 = lines[1], lines[2], lines[3]
    counts = {name: _header_int(card2, 14 * k, 14 * (k + 1), path, 2, name)
              for k, name in enumerate(("TOTCRD", "PTRCRD", "INDCRD", "VALCRD", "RHSCRD"))}
    mxtype = card3[:3].upper()
    if mxtype not in SUPPORTED_TYPES:
        meaning = {"C": "complex", "P": "pattern-only"}.get(mxtype[:1], "")
        raise InputError(f"{path}: line 3: matrix type {mxtype!r}" + (f" ({meaning})" if meaning else "")
                         + f" is not supported; expected one of {', '.join(SUPPORTED_TYPES)} (real symmetric "
                         f"or unsymmetric, assembled)")
    nrow, ncol, nnz = (_header_int(card3, 14 + 14 * k, 28 + 14 * k, path, 3, name)
                       for k, name in enumerate(("NROW", "NCOL", "NNZERO")))
    if nrow != ncol:
        raise InputError(f"{path}: line 3: the matrix is {nrow} x {ncol}; expected a square matrix")
    ptr_fmt = _FortranFormat(card4[0:16], f"{path}: line 4, PTRFMT")
    ind_fmt = _FortranFormat(card4[16:32], f"{path}: line 4, INDFMT")
    val_fmt = _FortranFormat(card4[32:52], f"{path}: line 4, VALFMT")
    first = 5 + (1 if counts["RHSCRD"] > 0 else 0)  # 1-based line number of the first pointer line
    blocks = {}
    for name, key, fmt, count in (("column pointers", "PTRCRD", ptr_fmt, ncol + 1),
                                  ("row indices", "INDCRD", ind_fmt, nnz),
                                  ("values", "VALCRD", val_fmt, nnz)):
        n_lines = counts[key]
        needed = math.ceil(count / fmt.repeat)
        if n_lines < needed:
            raise InputError(f"{path}: line 2: {key} = {n_lines} lines cannot hold {count} {name} in format "
                             f"{fmt.text}; expected {needed}")
        chunk = lines[first - 1:first - 1 + n_lines]
        if len(chunk) < n_lines:
            raise InputError(f"{path}: the file ends at line {len(lines)}, in the {name} (lines {first}.."
                             f"{first + n_lines - 1} by the header); is it truncated?")
        blocks[name] = _fields(chunk, fmt, count, first, path, name)
        first += n_lines
    pointers, indices, values = blocks["column pointers"], blocks["row indices"], blocks["values"]
    if pointers[0] != 1 or pointers[-1] != nnz + 1 or np.any(np.diff(pointers) < 0):
        raise InputError(f"{path}: column pointers must rise from 1 to NNZERO + 1 = {nnz + 1}, got "
                         f"{pointers[0]} .. {pointers[-1]}")
    bad = np.flatnonzero((indices < 1) | (indices > nrow))
    if bad.size:
        raise InputError(f"{path}: row index {indices[bad[0]]} (entry {bad[0] + 1}) out of range 1..{nrow}")
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise InputError(f"{path}: value {values[bad[0]]} (entry {bad[0] + 1}); expected finite numbers")
    matrix = sparse.csc_matrix((values, indices - 1, pointers - 1), shape=(nrow, ncol))
    if mxtype == "RUA":
        return require_symmetric(sparse.csr_matrix(matrix), f"{path} (RUA, stored unsymmetric)")
    columns = np.repeat(np.arange(ncol), np.diff(pointers))
    upper = np.flatnonzero(indices - 1 < columns)
    if upper.size:
        k = upper[0]
        raise InputError(f"{path}: RSA entry {k + 1} (row {indices[k]}, column {columns[k] + 1}) lies above the "
                         f"diagonal; a symmetric Harwell-Boeing file holds the lower triangle")
    strictly_lower = sparse.tril(matrix, k=-1)
    return sparse.csr_matrix(matrix + strictly_lower.T)


def _int_format(largest: int) -> tuple[str, int, int]:
    width = len(str(largest)) + 1
    repeat = 80 // width
    return f"({repeat}I{width})", repeat, width


def _lines(values, repeat: int, render) -> list[str]:
    return ["".join(render(v) for v in values[k:k + repeat]) + "\n" for k in range(0, len(values), repeat)]


def write_matrix(path, matrix, title: str = "trainbridge", key: str = "") -> Path:
    """A symmetric matrix as a real ``RSA`` file (lower triangle), values as ``(1P,3E25.16)``: 17
    significant digits, so that every double reads back exactly."""
    path = Path(path)
    lower = sparse.csc_matrix(lower_triangle(matrix))
    lower.sort_indices()
    n = lower.shape[0]
    pointers, indices, values = lower.indptr + 1, lower.indices + 1, lower.data
    ptr_fmt, ptr_repeat, ptr_width = _int_format(int(pointers.max()))
    ind_fmt, ind_repeat, ind_width = _int_format(int(indices.max()) if indices.size else 1)
    val_repeat, val_width = 3, 25
    ptr_lines = _lines(pointers, ptr_repeat, lambda v: f"{v:{ptr_width}d}")
    ind_lines = _lines(indices, ind_repeat, lambda v: f"{v:{ind_width}d}")
    val_lines = _lines(values, val_repeat, lambda v: f"{v:{val_width}.16E}")
    total = len(ptr_lines) + len(ind_lines) + len(val_lines)
    header = [f"{title[:72]:<72}{key[:8]:<8}\n",
              f"{total:14d}{len(ptr_lines):14d}{len(ind_lines):14d}{len(val_lines):14d}{0:14d}\n",
              f"{'RSA':<14}{n:14d}{n:14d}{lower.nnz:14d}{0:14d}\n",
              f"{ptr_fmt:<16}{ind_fmt:<16}{'(1P,3E25.16)':<20}{'':<20}\n"]
    with open(path, "w", encoding="ascii") as handle:
        handle.writelines(header + ptr_lines + ind_lines + val_lines)
    return path


_ANSYS_LABELS = ("UX", "UY", "UZ", "ROTX", "ROTY", "ROTZ")


def read_mapping(path) -> np.ndarray:
    """The (n_eq, 2) DOF map of an ANSYS ``.mapping`` file: lines ``equation node dof-label`` after
    any header lines (lines whose first word is not a number)."""
    path = checked_path(path, "ANSYS mapping file")
    equations, node_dofs, numbers = [], [], []
    with open_text(path, "Harwell-Boeing file", encoding="ascii", errors="replace") as handle:  # regular only
        for number, line in enumerate(handle, start=1):
            words = line.replace(",", " ").split()
            if not words or not words[0].lstrip("+-").isdigit():
                if equations and words:
                    raise InputError(f"{path}: line {number}: {line.strip()!r}; expected 'equation node dof'")
                continue
            if len(words) != 3:
                raise InputError(f"{path}: line {number}: {len(words)} fields, expected 3 (equation node dof)")
            where = f"{path}: line {number}"
            if not words[1].lstrip("+-").isdigit():
                raise InputError(f"{where}: node {words[1]!r} is not an integer")
            equations.append(int(words[0]))
            node_dofs.append((int(words[1]), dof_component(words[2], where)))
            numbers.append(number)
    if not equations:
        raise InputError(f"{path}: no 'equation node dof' lines")
    return dofs_from_equations(np.array(equations), np.array(node_dofs), str(path), numbers)


def write_mapping(path, dofs: np.ndarray) -> Path:
    """An ANSYS-style ``.mapping`` file for the DOF map."""
    path = Path(path)
    with open(path, "w", encoding="ascii") as handle:
        handle.write(" Matrix Eqn   Node   DOF\n")
        handle.writelines(f"{k + 1:11d} {int(node):8d}  {_ANSYS_LABELS[int(c)]}\n" for k, (node, c) in enumerate(dofs))
    return path
