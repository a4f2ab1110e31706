"""Matrix Market ``.mtx`` files with a DOF-map CSV.

Format: R. F. Boisvert, R. Pozo, K. A. Remington, *The Matrix Market Exchange Formats: Initial
Design*, NIST Interagency Report 5935 (1996): a ``%%MatrixMarket matrix coordinate real
general|symmetric`` header, ``rows cols entries``, then 1-based ``row col value`` lines; a
symmetric file holds one triangle. This is what ANSYS APDL Math writes with
``*EXPORT, ..., MMF`` (Mechanical APDL Command Reference, ``*EXPORT``) and what any code writes
through ``scipy.io.mmwrite``. scipy.io (fast_matrix_market) does the parsing. Matrix Market
carries no DOF information, so the equations are described by our CSV ``equation,node,dof``
(``trainbridge.interop.tables``).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import scipy.sparse as sparse

from trainbridge.errors import InputError
from trainbridge.interop.matrices import checked_path, require_symmetric

_ACCEPTED_FIELDS = ("real", "integer", "double")


def read_matrix(path) -> sparse.csr_matrix:
    """One symmetric real matrix of a Matrix Market file (a general one is checked for symmetry)."""
    import scipy.io  # here, not at import: scipy.io costs start-up

    path = checked_path(path, "Matrix Market matrix")
    try:
        rows, cols, _, layout, value_field, symmetry = scipy.io.mminfo(str(path))
    except (ValueError, OSError, IndexError) as error:
        raise InputError(f"{path}: not a Matrix Market file ({error}); expected a header "
                         f"'%%MatrixMarket matrix coordinate real symmetric'") from None
    if value_field not in _ACCEPTED_FIELDS:
        what = "pattern-only (no values)" if value_field == "pattern" else value_field
        raise InputError(f"{path}: line 1: the matrix is {what}; expected 'real' values")
    if symmetry not in ("general", "symmetric"):
        raise InputError(f"{path}: line 1: symmetry {symmetry!r}; expected 'general' or 'symmetric'")
    if rows != cols:
        raise InputError(f"{path}: the matrix is {rows} x {cols}; expected a square matrix")
    _check_text(path, int(rows), int(cols))  # fast_matrix_market crashes on a NUL, skips junk in a number
    try:
        matrix = scipy.io.mmread(str(path))
    except (ValueError, OSError, IndexError) as error:
        raise InputError(f"{path}: {error}") from None
    matrix = sparse.coo_matrix(matrix, dtype=float)
    bad = np.flatnonzero(~np.isfinite(matrix.data))
    if bad.size:
        k = bad[0]
        raise InputError(f"{path}: entry (row {matrix.row[k] + 1}, column {matrix.col[k] + 1}) is "
                         f"{matrix.data[k]}; expected finite values")
    matrix = sparse.csr_matrix(matrix)
    return matrix if symmetry == "symmetric" else require_symmetric(matrix, f"{path} (stored as general)")


_NUMBER = rb"[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eEdD][+-]?\d+)?|(?i:nan|inf|infinity))"
# rows, columns and counts of at most 18 digits (an int64; more is no matrix anyone writes)
_ENTRY = re.compile(rb"[ \t]*[+-]?\d{1,18}[ \t]+[+-]?\d{1,18}(?:[ \t]+" + _NUMBER + rb")?[ \t]*\r?")
_SIZE = re.compile(rb"[ \t]*\d{1,18}[ \t]+\d{1,18}[ \t]+\d{1,18}[ \t]*\r?")


def _check_text(path: Path, rows: int, cols: int) -> None:
    """Every line after the banner and comments: the size line, then ``row col value`` lines (of
    plain decimal numbers, rows and columns within the size), no other byte. scipy's parser
    (fast_matrix_market 1.x) crashes the process on a NUL byte and reads '8.8E\\x013' or '8.8Ea3'
    as 8.8, so the text is checked before it parses it."""
    lines = path.read_bytes().split(b"\n")
    k = 0
    while k < len(lines) and (lines[k].startswith(b"%") or not lines[k].strip()):
        k += 1
    if k == len(lines) or not _SIZE.fullmatch(lines[k]):
        shown = repr(lines[k][:60].decode("utf-8", "replace")) if k < len(lines) else "the end of the file"
        raise InputError(f"{path}: line {k + 1}: {shown}; expected the size line 'rows columns entries'")
    entries = int(lines[k].split()[2])
    count = 0
    for number, line in enumerate(lines[k + 1:], start=k + 2):
        if not line.strip():
            continue
        if not _ENTRY.fullmatch(line):
            shown = repr(line[:60].decode("utf-8", "replace"))
            raise InputError(f"{path}: line {number}: {shown}; expected 'row column value' (decimal numbers)")
        row, col = (int(v) for v in line.split()[:2])
        if not (1 <= row <= rows and 1 <= col <= cols):
            raise InputError(f"{path}: line {number}: entry ({row}, {col}) is outside the {rows} x {cols} matrix; "
                             "expected 1-based rows and columns within the size line")
        count += 1
    if count != entries:
        raise InputError(f"{path}: {count} entries after the size line, which says {entries}; expected as many "
                         "entry lines as it says")


def write_matrix(path, matrix) -> Path:
    """A symmetric matrix as ``coordinate real symmetric`` (the lower triangle), every value to the
    shortest string that reads back to the same double (fast_matrix_market's default)."""
    import scipy.io  # here, not at import: scipy.io costs start-up

    path = Path(path)
    scipy.io.mmwrite(str(path), sparse.coo_matrix(sparse.tril(matrix)), symmetry="symmetric")
    return path
