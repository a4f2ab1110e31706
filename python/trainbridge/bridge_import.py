"""Bridges that come from another FE program.

- :class:`DeckGeometry`: the deck nodes and track lines of a bridge solved elsewhere (OpenSees,
  a batch job, imported modes). It distributes wheel forces onto the deck nodes
  (:meth:`DeckGeometry.nodal_loads`) and turns the other program's node histories into the deck
  motion under every contact (:meth:`DeckGeometry.contact_motion`), exactly as an own bridge pass
  does (the C++ ``interpolate_contact`` and its transpose).

Nodes are named by the other program's labels (integers); components are ``0..5 = ux..rz``
(``docs/conventions.md``).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from trainbridge import _core
from trainbridge.bridge import TrackLine, checked_coordinates, contact_inputs
from trainbridge.errors import InputError, SolverError, TrainbridgeWarning


def checked_labels(node_labels, n_nodes: int, what: str = "node_labels") -> np.ndarray:
    """``node_labels`` as a (n_nodes,) int64 array of distinct integers (InputError otherwise)."""
    labels = np.asarray(node_labels)
    if labels.shape != (n_nodes,):
        raise InputError(f"{what}: expected shape ({n_nodes},) (one label per node), got {labels.shape}")
    if n_nodes and not np.issubdtype(labels.dtype, np.integer):
        raise InputError(f"{what}: node labels must be integers, got dtype {labels.dtype}")
    labels = labels.astype(np.int64)
    unique, counts = np.unique(labels, return_counts=True)
    if np.any(counts > 1):
        label = int(unique[np.argmax(counts > 1)])
        rows = np.flatnonzero(labels == label)[:2].tolist()
        raise InputError(f"{what}: label {label} appears more than once (rows {rows[0]} and {rows[1]})")
    return labels



def label_index(labels: np.ndarray) -> dict[int, int]:
    return {int(label): k for k, label in enumerate(labels)}


def track_lines_by_index(track_lines: Sequence[TrackLine], index: dict[int, int], what: str) -> list[TrackLine]:
    """The track lines with their nodes translated from labels to indices (InputError naming an unknown label)."""
    if isinstance(track_lines, TrackLine):
        track_lines = [track_lines]
    out = []
    for k, line in enumerate(track_lines):
        if not isinstance(line, TrackLine):
            raise InputError(f"{what} {k}: expected a trainbridge.bridge.TrackLine, got {type(line).__name__}",
                             key="track_lines")
        label = repr(line.name) if line.name else str(k)
        if len(line.nodes) < 2:
            raise InputError(f"{what} {label}: needs at least 2 nodes, got {len(line.nodes)}", key="track_lines")
        nodes = []
        for position, node in enumerate(line.nodes):
            if int(node) not in index:
                raise InputError(f"{what} {label}: node {node} (position {position}) is not a node of the model",
                                 key="track_lines")
            nodes.append(index[int(node)])
        out.append(TrackLine(tuple(nodes), line.start_abscissa, line.eccentricity, line.height, line.half_gauge,
                             line.name, line.interpolation))
    return out


def core_track_line(line: TrackLine):
    spec = _core.bridge.TrackLineSpec()
    spec.nodes, spec.start_abscissa, spec.eccentricity = list(line.nodes), line.start_abscissa, line.eccentricity
    spec.height, spec.half_gauge, spec.name, spec.interpolation = (line.height, line.half_gauge, line.name,
                                                                    line.interpolation)
    return spec


def deck_segments(track_lines: Sequence[TrackLine], coordinates: np.ndarray) -> np.ndarray:
    """(e, 2) node pairs of the segments between consecutive track nodes (by index), each pair once;
    coincident consecutive nodes (a joint between two decks) get none."""
    pairs = []
    for line in track_lines:
        nodes = np.asarray(line.nodes)
        if nodes.size >= 2:
            pairs.append(np.column_stack([nodes[:-1], nodes[1:]]))
    pairs = np.concatenate(pairs) if pairs else np.zeros((0, 2), dtype=int)
    length = np.linalg.norm(coordinates[pairs[:, 1]] - coordinates[pairs[:, 0]], axis=1)
    scale = 1.0 + np.linalg.norm(coordinates[pairs[:, 0]], axis=1)
    pairs = pairs[length > 1e-9 * scale]  # the C++ model's own test for coincident nodes
    return np.unique(np.sort(pairs, axis=1), axis=0).astype(np.int32)


@dataclass(frozen=True)
class NodalLoads:
    """Consistent nodal load histories of wheel forces on a :class:`DeckGeometry`.

    Column ``k`` is the force [N] or moment [N m] on component ``components[k]`` (0..5 = ux..rz,
    global axes, acting on the node) of node ``node_labels[k]``, at every sample ``t_n = n dt``.
    Only (node, component) pairs that some sample loads are listed, sorted by node then component.
    """

    dt: float
    node_labels: np.ndarray  # (k,) int64
    components: np.ndarray  # (k,) int
    values: np.ndarray  # (n_samples, k)

    @property
    def time(self) -> np.ndarray:
        return np.arange(self.values.shape[0]) * self.dt


class DeckGeometry:
    """The deck of a bridge solved elsewhere: nodes by label, their coordinates and the track lines.

    ``node_labels`` (n,) are the other program's node numbers, ``coordinates`` (n, 3) [m], and
    ``track_lines`` :class:`~trainbridge.bridge.TrackLine` objects whose ``nodes`` are labels (in the
    direction of travel; ``interpolation="linear"`` for decks without rotational DOFs).

    It holds a C++ ``BridgeModel`` skeleton (:attr:`model`): the nodes with all six DOFs free (free
    DOF = 6·index + component, index in :attr:`node_labels` order), deck segments between
    consecutive track nodes, and no stiffness or mass; so it can be given to a modal integrator
    with mode shapes over those 6 n DOFs, and the contact kinematics are those of an own pass.
    """

    def __init__(self, node_labels, coordinates, track_lines: Sequence[TrackLine], name: str = "deck"):
        xyz = checked_coordinates(coordinates, f"deck {name!r} coordinates")
        labels = checked_labels(node_labels, len(xyz), f"deck {name!r} node_labels")
        if len(xyz) < 2:
            raise InputError(f"deck {name!r}: needs at least 2 nodes, got {len(xyz)}")
        self.name = name
        self._labels = labels
        self._coordinates = xyz
        self._index = label_index(labels)
        self._track_lines = tuple(track_lines) if not isinstance(track_lines, TrackLine) else (track_lines,)
        if not self._track_lines:
            raise InputError(f"deck {name!r}: needs at least one track line")
        by_index = track_lines_by_index(self._track_lines, self._index, f"deck {name!r} track line")
        pairs = deck_segments(by_index, xyz)
        elements = np.column_stack([pairs, np.full(len(pairs), -1, np.int32)]).astype(np.int32)
        self._model = _core.bridge.BridgeModel(
            nodes=xyz, sections=[], elements=elements.reshape(-1, 3), element_up=np.zeros((len(pairs), 3)),
            springs=[], masses=[], fixed=np.zeros((0, 2), np.int32), track_lines=[core_track_line(t) for t in by_index],
            rayleigh_mass=0.0, rayleigh_stiffness=0.0, lumped_mass=False, imported_stiffness=None,
            imported_mass=None, imported_damping=None, node_labels=labels.tolist())

    # ------------------------------------------------------------------ description
    @property
    def model(self):
        """The C++ skeleton (all DOFs free, geometry only)."""
        return self._model

    @property
    def node_labels(self) -> np.ndarray:
        return self._labels.copy()

    @property
    def coordinates(self) -> np.ndarray:
        return self._coordinates.copy()

    @property
    def track_lines(self) -> tuple[TrackLine, ...]:
        """The track lines as given (nodes by label)."""
        return self._track_lines

    @property
    def n_nodes(self) -> int:
        return len(self._labels)

    @property
    def n_track_lines(self) -> int:
        return len(self._track_lines)

    def node_index(self, label: int) -> int:
        """Index of a node label in :attr:`node_labels` order."""
        try:
            return self._index[int(label)]
        except (KeyError, TypeError, ValueError):
            raise InputError(f"deck {self.name!r}: node {label!r} is not a deck node") from None

    def _check_line(self, line) -> int:
        if not isinstance(line, (int, np.integer)) or not 0 <= line < self.n_track_lines:
            raise InputError(f"deck {self.name!r}: track line index must be an integer in "
                             f"[0, {self.n_track_lines}), got {line!r}")
        return int(line)

    def track_line_extent(self, line: int = 0) -> tuple[float, float]:
        """(s_begin, s_end) [m] of a track line."""
        return tuple(self._model.track_line_extent(self._check_line(line)))

    def half_gauge(self, line: int = 0) -> float:
        """Half the distance between the rails' contact points of a track line [m]."""
        return float(self._track_lines[self._check_line(line)].half_gauge)

    def _contact_lines(self, track_line, n_contacts: int) -> np.ndarray:
        lines = np.asarray(track_line)
        if lines.ndim > 1 or (lines.ndim == 1 and lines.shape != (n_contacts,)):
            raise InputError(f"track_line: expected one index or shape ({n_contacts},), got {lines.shape}")
        lines = np.broadcast_to(lines, (n_contacts,))
        if n_contacts and (not np.issubdtype(lines.dtype, np.integer) or lines.min() < 0
                           or lines.max() >= self.n_track_lines):
            raise InputError(f"track_line: indices must be integers in [0, {self.n_track_lines}), got {lines.tolist()}")
        return np.ascontiguousarray(lines, dtype=np.int32)

    # ------------------------------------------------------------------ loads and motion
    def nodal_loads(self, dt: float, position, forces, track_line=0) -> NodalLoads:
        """Nodal load histories of wheel forces, distributed as an own bridge pass distributes them.

        ``position`` (n_samples, n_contacts) track abscissae [m] at ``t_n = n dt``; ``forces``
        (n_samples, n_contacts, 4) ``P_left, P_right, H_left, H_right`` [N] (the wheel on the rail,
        docs/conventions.md); ``track_line`` one index or one per contact. A contact off its track line
        loads nothing.
        """
        if not (isinstance(dt, (int, float)) and np.isfinite(dt) and dt > 0):
            raise InputError(f"dt: expected a positive time step [s], got {dt!r}")
        position = np.asarray(position, dtype=float)
        if position.ndim != 2:
            raise InputError(f"position: expected shape (n_samples, n_contacts), got {position.shape}")
        lines = self._contact_lines(track_line, position.shape[1])
        position, forces, _, _, _ = contact_inputs(dt, position, forces, speed=0.0, track_line=lines)
        if not (np.all(np.isfinite(position)) and np.all(np.isfinite(forces))):
            raise InputError("nodal_loads: position and forces must be finite")
        dofs, samples, values = _core.bridge.contact_load_triplets(
            model=self._model, track_line=lines, position=position, forces=forces, longitudinal=None)
        # every DOF is free: the free DOF number is 6 * node + component
        loaded, column = np.unique(dofs, return_inverse=True)
        history = np.zeros((position.shape[0], loaded.size))
        np.add.at(history, (samples, column), values)
        return NodalLoads(dt=float(dt), node_labels=self._labels[loaded // 6], components=(loaded % 6).astype(int),
                          values=history)

    def contact_motion(self, position, speed, acceleration, track_line, u, v, a) -> np.ndarray:
        """Deck motion ``(n_samples, n_contacts, 9)`` under moving contacts from node histories.

        ``u, v, a`` (n_samples, n_nodes, 6): displacement, velocity and acceleration of every deck
        node (in :attr:`node_labels` order, ux..rz) at ``t_n``; ``position``, ``speed`` (and
        ``acceleration``, may be None: zero) (n_samples, n_contacts). The channels are
        ``z, ż, z̈, θ, θ̇, θ̈, y, ẏ, ÿ`` with total time derivatives (convective terms included),
        exactly as an own bridge pass reports them; zero off the track lines.
        """
        position = np.ascontiguousarray(position, dtype=float)
        if position.ndim != 2:
            raise InputError(f"position: expected shape (n_samples, n_contacts), got {position.shape}")
        ns, nc = position.shape
        lines = self._contact_lines(track_line, nc)
        arrays = {}
        for key, value in (("speed", speed), ("acceleration", acceleration)):
            if value is None:
                arrays[key] = None
                continue
            value = np.asarray(value, dtype=float)
            if value.ndim > 2 or value.shape not in ((), (nc,), (ns, nc)):
                raise InputError(f"{key}: expected shape ({ns}, {nc}) or one value, got {value.shape}")
            arrays[key] = np.ascontiguousarray(np.broadcast_to(value, (ns, nc)))
        if arrays["speed"] is None:
            raise InputError("speed: required (ds/dt of every contact, (n_samples, n_contacts))")
        histories = []
        for key, value in (("u", u), ("v", v), ("a", a)):
            value = np.ascontiguousarray(value, dtype=float)
            if value.shape != (ns, self.n_nodes, 6):
                raise InputError(f"{key}: expected shape ({ns}, {self.n_nodes}, 6) (n_samples, n_nodes, ux..rz), "
                                 f"got {value.shape}")
            if not np.all(np.isfinite(value)):
                sample, node, comp = np.argwhere(~np.isfinite(value))[0]
                raise InputError(f"{key}: not finite at sample {sample}, node {self._labels[node]}, component {comp}")
            histories.append(value)
        for key, value in (("position", position), ("speed", arrays["speed"]),
                           ("acceleration", arrays["acceleration"])):
            if value is not None and not np.all(np.isfinite(value)):
                raise InputError(f"{key}: must be finite")
        return _core.bridge.contact_motion_from_histories(
            model=self._model, track_line=lines, position=position, speed=arrays["speed"],
            acceleration=arrays["acceleration"], u=histories[0], v=histories[1], a=histories[2])

    def __repr__(self) -> str:
        return f"DeckGeometry({self.name!r}, nodes={self.n_nodes}, track_lines={self.n_track_lines})"


# ---------------------------------------------------------------------- Bridge.from_matrices
_SYMMETRY_TOLERANCE = 1e-9  # relative to the largest entry: exported matrices carry ~1e-15 noise, an
# asymmetric formulation (a follower load, a typo in a file) is far above it


def _square_sparse(matrix, n_eq: int, what: str):
    import scipy.sparse as sparse

    if matrix is None:
        return None
    if sparse.issparse(matrix):
        a = sparse.csr_matrix(matrix, dtype=float)
    else:
        dense = np.asarray(matrix)
        if dense.dtype == object or not (np.issubdtype(dense.dtype, np.number) or dense.dtype == bool):
            raise InputError(f"{what}: expected a scipy.sparse matrix or a numeric array, got {type(matrix).__name__}")
        a = sparse.csr_matrix(dense.astype(float))
    if a.shape != (n_eq, n_eq):
        raise InputError(f"{what}: expected a square matrix of size {n_eq} (one row per row of dofs), "
                         f"got shape {a.shape}")
    a.sum_duplicates()
    return a


def _equation_name(dofs, eq) -> str:
    from trainbridge.bridge import DOF_NAMES

    return f"node {int(dofs[eq, 0])} {DOF_NAMES[int(dofs[eq, 1])]}"


def _check_matrix(a, what: str, dofs) -> None:
    coo = a.tocoo()
    bad = ~np.isfinite(coo.data)
    if bad.any():
        k = int(np.argmax(bad))
        r, c = int(coo.row[k]), int(coo.col[k])
        raise InputError(f"{what}: entry (row {r}, col {c}) ({_equation_name(dofs, r)}, "
                         f"{_equation_name(dofs, c)}) is not finite: {coo.data[k]}")
    peak = np.abs(coo.data).max() if coo.nnz else 0.0
    diff = (a - a.T).tocoo()
    if diff.nnz and peak > 0:
        k = int(np.argmax(np.abs(diff.data)))
        if abs(diff.data[k]) > _SYMMETRY_TOLERANCE * peak:
            r, c = int(diff.row[k]), int(diff.col[k])
            raise InputError(f"{what} is not symmetric: entry (row {r}, col {c}) = {a[r, c]:.6g} "
                             f"but (row {c}, col {r}) = {a[c, r]:.6g} ({_equation_name(dofs, r)}, "
                             f"{_equation_name(dofs, c)}); the difference is {abs(diff.data[k]) / peak:.2g} "
                             f"of the largest entry, more than "
                             f"{_SYMMETRY_TOLERANCE:g}")


def _damping_rule(bridge, damping) -> None:
    if damping is None:
        return
    if isinstance(damping, dict):
        unknown = set(damping) - {"mass_coefficient", "stiffness_coefficient"}
        if unknown:
            raise InputError(f"damping: unknown keys {sorted(unknown)}; expected 'mass_coefficient' and/or "
                             f"'stiffness_coefficient'")
        bridge.set_rayleigh_damping(mass_coefficient=float(damping.get("mass_coefficient", 0.0)),
                                    stiffness_coefficient=float(damping.get("stiffness_coefficient", 0.0)))
    elif (isinstance(damping, (int, float, np.floating)) and not isinstance(damping, bool)) or \
            (isinstance(damping, str) and ":" in damping) or type(damping).__name__ == "EN1991_2Damping":
        from trainbridge.damping import parse_damping

        parse_damping(damping, "damping").apply(bridge)  # a ratio: the same in every mode up to the cut-off
    else:
        try:
            (f1, z1), (f2, z2) = damping
        except (TypeError, ValueError):
            raise InputError(f"damping: expected None, a ratio, two (frequency, ratio) pairs or a dict of "
                             f"Rayleigh coefficients, got {damping!r}") from None
        bridge.set_rayleigh_damping((float(f1), float(z1)), (float(f2), float(z2)))


def bridge_from_matrices(cls, K, M, C=None, *, dofs, nodes, track_lines, node_labels=None, fixed=(), damping=None,
                         name: str = "imported"):
    """The body of :meth:`trainbridge.Bridge.from_matrices` (see there)."""
    import scipy.sparse as sparse

    from trainbridge.bridge import DOF_NAMES

    xyz = checked_coordinates(nodes, "from_matrices nodes")
    n = len(xyz)
    labels = checked_labels(np.arange(n) if node_labels is None else node_labels, n, "from_matrices node_labels")
    index = label_index(labels)
    dofs = np.asarray(dofs)
    if dofs.ndim != 2 or dofs.shape[1] != 2:
        raise InputError(f"dofs: expected shape (n_eq, 2) (node label, component 0..5), got {dofs.shape}")
    if dofs.size and not np.issubdtype(dofs.dtype, np.integer):
        raise InputError(f"dofs: expected integers (node label, component), got dtype {dofs.dtype}")
    n_eq = len(dofs)
    if n_eq == 0:
        raise InputError("dofs: no equations")
    bad = np.flatnonzero((dofs[:, 1] < 0) | (dofs[:, 1] > 5))
    if bad.size:
        raise InputError(f"dofs row {bad[0]}: component must be 0..5 (ux..rz), got {int(dofs[bad[0], 1])}")
    unknown = [k for k, label in enumerate(dofs[:, 0]) if int(label) not in index]
    if unknown:
        raise InputError(f"dofs row {unknown[0]}: node {int(dofs[unknown[0], 0])} is not in node_labels")
    node_of_eq = np.array([index[int(label)] for label in dofs[:, 0]], dtype=np.int64)
    full_of_eq = 6 * node_of_eq + dofs[:, 1].astype(np.int64)
    unique, counts = np.unique(full_of_eq, return_counts=True)
    if np.any(counts > 1):
        repeated = unique[np.argmax(counts > 1)]
        rows = np.flatnonzero(full_of_eq == repeated)[:2]
        raise InputError(f"dofs rows {rows[0]} and {rows[1]} both name {_equation_name(dofs, rows[0])}")
    matrices = {}
    for key, matrix in (("K", K), ("M", M), ("C", C)):
        a = _square_sparse(matrix, n_eq, key)
        if a is not None:
            _check_matrix(a, key, dofs)
        matrices[key] = a
    if matrices["K"] is None or matrices["M"] is None:
        raise InputError("from_matrices: K and M are required")

    eq_of_full = np.full(6 * n, -1, dtype=np.int64)
    eq_of_full[full_of_eq] = np.arange(n_eq)
    fixed_full = set(np.flatnonzero(eq_of_full < 0).tolist())  # DOFs no equation names: held at zero
    fixed_pairs = np.asarray(list(fixed), dtype=object).reshape(-1, 2) if len(fixed) else np.zeros((0, 2))
    for k, (label, comp) in enumerate(fixed_pairs):
        try:
            full = 6 * index[int(label)] + int(comp)
            ok = 0 <= int(comp) <= 5 and eq_of_full[full] >= 0
        except (KeyError, TypeError, ValueError):
            ok = False
        if not ok:
            raise InputError(f"fixed row {k}: ({label!r}, {comp!r}) is not an equation of the matrices "
                             f"(expected a (node label, component 0..5) pair listed in dofs)", key="fixed")
        fixed_full.add(full)

    by_index = track_lines_by_index(track_lines, index, "from_matrices track line")
    if not by_index:
        raise InputError("from_matrices: needs at least one track line", key="track_lines")
    mass_diagonal = matrices["M"].diagonal()
    held: list[str] = []
    for k, line in enumerate(by_index):
        label = repr(line.name) if line.name else str(k)
        components = (1, 2, 3) + ((4, 5) if line.interpolation == "hermite" else ())
        for node in dict.fromkeys(line.nodes):
            eqs = eq_of_full[6 * node + np.arange(6)]
            if line.interpolation == "hermite" and np.all(eqs[3:] < 0) and np.any(eqs[:3] >= 0):
                raise InputError(f"track line {label}: node {labels[node]} has no rotational equations, but "
                                 f"interpolation='hermite' needs ry and rz at the deck nodes; give the track line "
                                 f"interpolation='linear'", key="track_lines")
            if line.interpolation == "hermite":
                held += [f"{labels[node]} {DOF_NAMES[c]}" for c in (4, 5) if eqs[c] < 0]
            for comp in components:
                eq = eqs[comp]
                if eq >= 0 and 6 * node + comp not in fixed_full and not mass_diagonal[eq] > 0:
                    raise InputError(f"M: missing mass: the diagonal at row {eq} (node {labels[node]} "
                                     f"{DOF_NAMES[comp]}, a deck DOF the wheels load) is {mass_diagonal[eq]:g}, "
                                     f"expected > 0")

    if held:
        # An equation the other program left out is either a constraint (a clamped or guided node:
        # its rotation is zero) or a DOF its element does not have; only the user can tell.
        warnings.warn(f"from_matrices: {len(held)} deck rotations have no equation and are held at zero by the "
                      f"Hermite interpolation of the track lines ({', '.join(held[:6])}"
                      f"{', …' if len(held) > 6 else ''}): right for constrained DOFs; if the other program's "
                      f"elements have no such DOF, give those track lines interpolation='linear'",
                      TrainbridgeWarning, stacklevel=3)

    def to_full(a):
        if a is None:
            return None
        coo = a.tocoo()
        return sparse.csc_matrix((coo.data, (full_of_eq[coo.row], full_of_eq[coo.col])), shape=(6 * n, 6 * n))

    bridge = cls(name)
    bridge._nodes = [xyz]
    pairs = deck_segments(by_index, xyz)
    bridge._elements = [np.column_stack([pairs, np.full(len(pairs), -1, np.int32)]).astype(np.int32)]
    bridge._element_up = [np.zeros((len(pairs), 3))]
    bridge._fixed = {(d // 6, d % 6) for d in fixed_full}
    bridge._track_lines = by_index
    bridge._node_labels = labels
    bridge._imported = {"imported_stiffness": to_full(matrices["K"]), "imported_mass": to_full(matrices["M"]),
                        "imported_damping": to_full(matrices["C"]), "node_labels": labels.tolist()}
    _damping_rule(bridge, damping)
    try:
        bridge.model  # assembles and checks for a mechanism now, not at the first pass
    except SolverError as err:
        raise InputError(f"from_matrices {name!r}: K is not positive definite on the free DOFs: {err}") from err
    return bridge


__all__ = ["DeckGeometry", "NodalLoads"]
