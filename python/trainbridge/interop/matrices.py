"""The matrices of a linear bridge model as another FE program exports them.

A :class:`MatrixSet` is K, M and optionally C over the other program's equations, with the DOF map
``dofs`` (one row ``(node label, component)`` per equation, component 0..5 = ux, uy, uz, rx, ry, rz
of ``docs/conventions.md``), and optionally the nodes and track lines. Every reader in this package
returns one and every writer takes one. The checks here are shared by all formats: sizes against
each other and against the DOF map, finite values, symmetry (CHOLMOD factorises K and the Newmark
matrix as symmetric), and the one-triangle-or-full rule of coordinate files.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.sparse as sparse

from trainbridge.errors import InputError

DOF_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")
# names the supported programs print for the six structural DOFs: ours, ANSYS (UX..ROTZ), and
# the usual long forms; integers 1..6 are the FE numbering of the same order (Abaqus, most codes)
_DOF_ALIASES = {name: k for k, name in enumerate(DOF_NAMES)}
_DOF_ALIASES.update({f"rot{axis}": k + 3 for k, axis in enumerate("xyz")})
_DOF_ALIASES.update({str(k + 1): k for k in range(6)})

# Pairwise symmetry tolerance |a_ij - a_ji| <= SYMMETRY_RTOL max(|a_ij|, |a_ji|): a symmetric matrix
# printed with >= 10 significant digits rounds both halves alike, so a larger difference is a real
# asymmetry, not a print artefact.
SYMMETRY_RTOL = 1e-9
# ... or below SYMMETRY_ATOL_FACTOR times the largest entry: the round-off left where assembly
# cancelled an entry to (nearly) zero is a few machine epsilons of the entries that cancelled.
SYMMETRY_ATOL_FACTOR = 1e-14

MATRIX_ROLES = ("K", "M", "C")


def dof_component(token, where: str) -> int:
    """The component 0..5 of a DOF written as a name (ux..rz, UX..ROTZ) or as 1..6."""
    key = str(token).strip().lower()
    if key in _DOF_ALIASES:
        return _DOF_ALIASES[key]
    raise InputError(f"{where}: unknown DOF {str(token).strip()!r}; expected one of ux, uy, uz, rx, ry, rz "
                     f"(or UX, UY, UZ, ROTX, ROTY, ROTZ, or 1..6)")


#: Consistent unit systems FE programs write their matrices in: per system, the size of its force
#: and length units in N and m. Time is in seconds and the mass unit is force·s²/length (the tonne
#: in N-mm-t and kN-m-t), so that K, M and C convert alike (:meth:`MatrixSet.in_si`).
UNIT_SYSTEMS: dict[str, tuple[float, float]] = {
    "SI": (1.0, 1.0),                     # N, m, kg, s
    "N-mm-t": (1.0, 1e-3),                # N, mm, t, s (ANSYS, Abaqus users' common choice)
    "kN-m-t": (1e3, 1.0),                 # kN, m, t, s (SOFiSTiK)
    "kN-mm-kt": (1e3, 1e-3),              # kN, mm, 1000 t, s
    "lbf-in-s": (4.4482216152605, 0.0254),   # lbf, in, lbf s²/in
    "kip-in-s": (4448.2216152605, 0.0254),   # kip, in, kip s²/in
    "lbf-ft-slug": (4.4482216152605, 0.3048),  # lbf, ft, slug
}


def unit_scales(units: str, where: str) -> tuple[float, float]:
    """(force [N], length [m]) of one unit of the named system; InputError naming ``where`` if unknown."""
    if not isinstance(units, str) or units not in UNIT_SYSTEMS:
        raise InputError(f"{where}: unit system {units!r} unknown; expected one of {', '.join(UNIT_SYSTEMS)} "
                         f"(consistent systems: force, length, mass = force s^2 / length, time in s)")
    return UNIT_SYSTEMS[units]


@dataclass
class MatrixSet:
    """K, M and optionally C of a linear model, with the equation-to-DOF map.

    - ``K``, ``M``, ``C``: square ``scipy.sparse.csr_matrix`` over the n_eq equations, SI units
      (K in N/m, N/rad, N m/rad by DOF pair; M in kg, kg m, kg m²; C in N s/m ...); C may be None.
    - ``dofs``: ``(n_eq, 2)`` int, row e = (node label, component 0..5) of equation e.
    - ``node_labels`` ``(n,)`` and ``coordinates`` ``(n, 3)`` [m]: the nodes, when known.
    - ``track_lines``: :class:`trainbridge.bridge.TrackLine` objects with node *labels*, when known.
    - ``source``: what the matrices were read from, for messages.
    """

    K: sparse.csr_matrix
    M: sparse.csr_matrix
    C: sparse.csr_matrix | None = None
    dofs: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    node_labels: np.ndarray | None = None
    coordinates: np.ndarray | None = None
    track_lines: tuple = ()
    source: str = "matrix set"

    def __post_init__(self):
        self.K = _as_csr(self.K, f"{self.source}: K")
        self.M = _as_csr(self.M, f"{self.source}: M")
        self.C = None if self.C is None else _as_csr(self.C, f"{self.source}: C")
        n = self.K.shape[0]
        for role in ("M", "C"):
            matrix = getattr(self, role)
            if matrix is not None and matrix.shape != self.K.shape:
                raise InputError(f"{self.source}: {role} is {matrix.shape[0]} x {matrix.shape[1]} but K is "
                                 f"{n} x {n}; expected matrices over the same equations")
        dofs = np.asarray(self.dofs)
        if dofs.ndim != 2 or dofs.shape[1] != 2 or not (dofs.size == 0 or np.issubdtype(dofs.dtype, np.integer)):
            raise InputError(f"{self.source}: dofs: expected an (n_eq, 2) integer array of (node label, component), "
                             f"got shape {dofs.shape} of {dofs.dtype}")
        if len(dofs) != n:
            raise InputError(f"{self.source}: the DOF map has {len(dofs)} equations but the matrices have {n}; "
                             f"expected one DOF-map row per equation")
        bad = np.flatnonzero((dofs[:, 1] < 0) | (dofs[:, 1] > 5))
        if bad.size:
            raise InputError(f"{self.source}: dofs row {bad[0]}: component {dofs[bad[0], 1]} out of range; "
                             f"expected 0..5 (ux..rz)")
        self.dofs = dofs.astype(np.int64)
        _check_unique_dofs(self.dofs, self.source)
        if (self.node_labels is None) != (self.coordinates is None):
            raise InputError(f"{self.source}: give node labels and coordinates together")
        if self.coordinates is not None:
            self.node_labels = np.asarray(self.node_labels, dtype=np.int64).reshape(-1)
            self.coordinates = np.asarray(self.coordinates, dtype=float)
            if self.coordinates.shape != (len(self.node_labels), 3):
                raise InputError(f"{self.source}: {len(self.node_labels)} node labels but coordinates of shape "
                                 f"{self.coordinates.shape}; expected ({len(self.node_labels)}, 3)")
            labels, counts = np.unique(self.node_labels, return_counts=True)
            if np.any(counts > 1):
                raise InputError(f"{self.source}: node label {labels[counts > 1][0]} appears "
                                 f"{counts[counts > 1][0]} times; expected each node once")
            missing = np.setdiff1d(self.dofs[:, 0], self.node_labels)
            if missing.size:
                raise InputError(f"{self.source}: the DOF map names node {missing[0]}, which is not among the "
                                 f"{len(self.node_labels)} nodes")
        self.track_lines = tuple(self.track_lines)

    @property
    def n_equations(self) -> int:
        return self.K.shape[0]

    def in_si(self, units: str) -> "MatrixSet":
        """The same model in SI units, from matrices and node coordinates written in the consistent
        unit system ``units`` (:data:`UNIT_SYSTEMS`); track lines are taken as given (SI).

        With ``Q = S_Q Q'`` the generalised forces (force, or moment = force·length, per equation)
        and ``q = S_q q'`` the generalised displacements (length, or a rotation, unitless), a matrix
        of ``Q' = A q'`` becomes ``A = S_Q A' S_q⁻¹``: ``f_F/f_L`` on translation pairs, ``f_F`` on
        mixed pairs, ``f_F f_L`` on rotation pairs, for K, M and C alike in a consistent system."""
        force, length = unit_scales(units, self.source)
        if (force, length) == (1.0, 1.0):
            return self
        rotation = self.dofs[:, 1] >= 3
        s_q = np.where(rotation, 1.0, length)
        s_f = np.where(rotation, force * length, force)
        scale = sparse.diags(s_f), sparse.diags(1.0 / s_q)
        convert = (lambda a: None if a is None else sparse.csr_matrix(scale[0] @ a @ scale[1]))
        return MatrixSet(K=convert(self.K), M=convert(self.M), C=convert(self.C), dofs=self.dofs,
                         node_labels=self.node_labels,
                         coordinates=None if self.coordinates is None else self.coordinates * length,
                         track_lines=self.track_lines, source=f"{self.source} ({units})")

    def matrices(self) -> dict:
        """``{"K": K, "M": M, "C": C}`` without the missing ones."""
        return {role: m for role, m in (("K", self.K), ("M", self.M), ("C", self.C)) if m is not None}


def _as_csr(matrix, where: str) -> sparse.csr_matrix:
    if not sparse.issparse(matrix):
        matrix = np.asarray(matrix)
        if matrix.ndim != 2:
            raise InputError(f"{where}: expected a square matrix, got shape {matrix.shape}")
    if np.iscomplexobj(matrix.data if sparse.issparse(matrix) else matrix):
        raise InputError(f"{where}: complex matrix; expected real values")
    csr = sparse.csr_matrix(matrix, dtype=float)
    if csr.shape[0] != csr.shape[1]:
        raise InputError(f"{where}: expected a square matrix, got {csr.shape[0]} x {csr.shape[1]}")
    if not np.all(np.isfinite(csr.data)):
        coo = csr.tocoo()
        k = int(np.flatnonzero(~np.isfinite(coo.data))[0])
        raise InputError(f"{where}: entry (row {coo.row[k] + 1}, column {coo.col[k] + 1}) is {coo.data[k]}; "
                         f"expected finite values")
    csr.sum_duplicates()
    return csr


def _check_unique_dofs(dofs: np.ndarray, where: str) -> None:
    _, first, counts = np.unique(dofs, axis=0, return_index=True, return_counts=True)
    if np.any(counts > 1):
        k = int(first[counts > 1][0])
        again = int(np.flatnonzero(np.all(dofs == dofs[k], axis=1))[1])
        raise InputError(f"{where}: node {dofs[k, 0]} {DOF_NAMES[dofs[k, 1]]} is equation {k + 1} and again "
                         f"equation {again + 1}; expected each node DOF once")


def require_symmetric(matrix: sparse.csr_matrix, where: str) -> sparse.csr_matrix:
    """The matrix, symmetrised, after checking that it is symmetric (else an InputError naming the
    worst entry, 1-based, and both values)."""
    matrix = sparse.csr_matrix(matrix)
    difference = (matrix - matrix.T).tocoo()
    if difference.nnz == 0:
        return matrix
    scale = np.maximum(np.abs(np.asarray(matrix[difference.row, difference.col]).ravel()),
                       np.abs(np.asarray(matrix[difference.col, difference.row]).ravel()))
    largest = np.abs(matrix.data).max() if matrix.nnz else 0.0
    excess = np.abs(difference.data) - np.maximum(SYMMETRY_RTOL * scale, SYMMETRY_ATOL_FACTOR * largest)
    if np.any(excess > 0):
        k = int(np.argmax(excess))
        i, j = int(difference.row[k]), int(difference.col[k])
        raise InputError(f"{where}: not symmetric: entry (row {i + 1}, column {j + 1}) = {float(matrix[i, j])!r} but "
                         f"(row {j + 1}, column {i + 1}) = {float(matrix[j, i])!r}; a bridge's K, M and C must be "
                         f"symmetric (a file holding one triangle must say so, e.g. 'symmetric' or RSA)")
    return sparse.csr_matrix((matrix + matrix.T) * 0.5)


def matrix_from_entries(rows, cols, values, n: int, where: str, lines=None) -> sparse.csr_matrix:
    """A symmetric matrix from 0-based coordinate entries that hold either one triangle (in any
    equation order: each off-diagonal pair once) or the full matrix (each pair in both orders).

    ``lines`` (same length) are the file's line numbers of the entries, for messages.
    """
    rows = np.asarray(rows, dtype=np.int64)
    cols = np.asarray(cols, dtype=np.int64)
    values = np.asarray(values, dtype=float)
    lines = np.arange(1, len(rows) + 1) if lines is None else np.asarray(lines)

    def at(k) -> str:
        return f"{place(lines[k])} (row {rows[k] + 1}, column {cols[k] + 1})"

    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        raise InputError(f"{where}: {at(bad[0])}: value {values[bad[0]]}; expected a finite number")
    position = rows * n + cols
    repeat = first_repeat(position)
    if repeat is not None:
        first, second = repeat
        raise InputError(f"{where}: {at(second)} repeats the entry of {place(lines[first])}; expected each "
                         f"matrix entry once")
    off = rows != cols
    pair = np.minimum(rows, cols) * n + np.maximum(rows, cols)
    _, inverse, counts = np.unique(pair[off], return_inverse=True, return_counts=True)
    matrix = sparse.csr_matrix((values, (rows, cols)), shape=(n, n))
    if counts.size == 0 or counts.max() == 1:
        # one triangle: mirror the off-diagonal part
        upper_or_lower = sparse.csr_matrix((values[off], (rows[off], cols[off])), shape=(n, n))
        return sparse.csr_matrix(matrix + upper_or_lower.T)
    if counts.min() == 1:
        lone = np.flatnonzero(off)[np.flatnonzero(counts[inverse] == 1)[0]]
        raise InputError(f"{where}: {at(lone)} has no mirror entry (row {cols[lone] + 1}, column "
                         f"{rows[lone] + 1}) although other entries are stored in both triangles; expected one "
                         f"triangle or the full symmetric matrix")
    return require_symmetric(matrix, where)


def first_repeat(keys: np.ndarray) -> tuple[int, int] | None:
    """(first, second): the indices of the first two equal keys in stable sorted order; None if all differ."""
    order = np.argsort(keys, kind="stable")
    repeated = np.flatnonzero(np.diff(keys[order]) == 0)
    if not repeated.size:
        return None
    return int(order[repeated[0]]), int(order[repeated[0] + 1])


def place(where) -> str:
    """``line N`` for a line number, else the description itself (e.g. ``entry 4`` of a NetCDF variable)."""
    return f"line {where}" if isinstance(where, (int, np.integer)) else str(where)


def lower_triangle(matrix: sparse.spmatrix) -> sparse.coo_matrix:
    """The lower triangle (diagonal included) as COO sorted by column, then row."""
    lower = sparse.tril(sparse.csc_matrix(matrix), format="csc")
    lower.sort_indices()
    return lower.tocoo()


def checked_path(path, what: str) -> Path:
    """``path`` as a Path, or an InputError if it is not an existing regular file (saying what it is)."""
    from trainbridge._files import file_problem

    path = Path(path)
    problem = file_problem(path)
    if problem == "does not exist":
        raise InputError(f"{path}: {what}: no such file")
    if problem is not None:  # a FIFO (would block), a device, a directory
        raise InputError(f"{path}: {what}: {problem}")
    return path


def format_value(value: float) -> str:
    """17 significant digits: enough to write any double so that it reads back exactly (IEEE 754)."""
    return f"{value:.16e}"
