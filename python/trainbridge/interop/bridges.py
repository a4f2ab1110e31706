"""A bridge from exported matrices, and our own bridge's matrices for another program.

:func:`load_bridge` reads a :class:`MatrixSet` (any format of :func:`read_matrices`) with its nodes
and track lines and builds the bridge by ``Bridge.from_matrices``; :func:`export_bridge` writes our
own model's free-DOF K, M, C with the DOF map, the nodes and the track lines, so that the two
directions are the inverse of each other.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from trainbridge.errors import InputError
from trainbridge.interop.formats import read_matrices, write_matrices
from trainbridge.interop.matrices import MatrixSet, unit_scales
from trainbridge.interop.tables import read_nodes_csv, read_track_lines_csv


def load_bridge(path_or_paths, format: str | None = None, dof_map=None, *, nodes=None, track_lines=None,
                fixed=(), damping=None, name: str | None = None, units: str = "SI"):
    """A :class:`trainbridge.Bridge` from matrices another FE program exported.

    ``path_or_paths``, ``format``, ``dof_map``: as :func:`read_matrices` (or a :class:`MatrixSet`).
    ``nodes``: a CSV ``node,x,y,z`` or ``(labels, coordinates)``; by default the ``nodes.csv`` beside
    the matrices. ``track_lines``: a CSV (``track_lines.csv`` layout) or a list of
    :class:`trainbridge.bridge.TrackLine` with node labels; by default the ones beside the matrices.
    ``fixed`` ((label, component) pairs still to eliminate) and ``damping`` (None, a ratio or two
    (frequency, ratio) pairs; only where the files hold no C) go to ``Bridge.from_matrices``.
    ``units``: the consistent unit system of the matrices and of the node coordinates
    (:data:`trainbridge.interop.matrices.UNIT_SYSTEMS`, e.g. ``"N-mm-t"``), converted to SI; track
    lines are in SI (m).
    """
    from trainbridge.bridge import Bridge

    if not hasattr(Bridge, "from_matrices"):
        raise InputError("load_bridge needs Bridge.from_matrices (trainbridge.bridge_import), which this "
                         "installation lacks")
    if isinstance(path_or_paths, MatrixSet):
        matrix_set = path_or_paths.in_si(units)
    else:
        matrix_set = read_matrices(path_or_paths, format, dof_map, units=units)
    labels, coordinates = matrix_set.node_labels, matrix_set.coordinates
    if nodes is not None:
        labels, coordinates = read_nodes_csv(nodes) if isinstance(nodes, (str, Path)) else nodes
        coordinates = np.asarray(coordinates, dtype=float) * unit_scales(units, str(nodes))[1]
    if coordinates is None:
        raise InputError(f"{matrix_set.source}: no nodes; give nodes= (a CSV node,x,y,z) or put nodes.csv beside "
                         f"the matrices")
    lines = matrix_set.track_lines
    if track_lines is not None:
        lines = read_track_lines_csv(track_lines) if isinstance(track_lines, (str, Path)) else tuple(track_lines)
    if not lines:
        raise InputError(f"{matrix_set.source}: no track lines; give track_lines= or put track_lines.csv beside "
                         f"the matrices")
    if matrix_set.C is not None and damping is not None:
        raise InputError(f"{matrix_set.source}: the files hold a damping matrix C; damping={damping!r} would "
                         f"replace it; give one or the other")
    return Bridge.from_matrices(matrix_set.K, matrix_set.M, matrix_set.C, dofs=matrix_set.dofs,
                                nodes=np.asarray(coordinates, dtype=float), track_lines=list(lines),
                                node_labels=np.asarray(labels), fixed=fixed, damping=damping,
                                name=name or Path(str(matrix_set.source)).stem or "imported")


def bridge_matrix_set(bridge) -> MatrixSet:
    """Our own bridge's free-DOF K, M, C (C only where the bridge is damped) with the DOF map, the
    nodes (labels: ``bridge.node_labels``, our node numbers for a bridge built here) and the track
    lines (nodes by label)."""
    coordinates = np.asarray(bridge.node_coordinates, dtype=float)
    labels = np.asarray(bridge.node_labels if hasattr(bridge, "node_labels") else np.arange(len(coordinates)))
    if hasattr(bridge, "equation_map"):
        dofs = np.asarray(bridge.equation_map(), dtype=np.int64)
    else:
        free = np.asarray(bridge.model.dof_map)  # 6 node + component -> free DOF, -1 where fixed
        dofs = np.empty((int(bridge.model.n_free), 2), dtype=np.int64)
        numbered = np.flatnonzero(free >= 0)
        dofs[free[numbered]] = np.column_stack([labels[numbered // 6], numbered % 6])
    lines = tuple(replace(line, nodes=tuple(int(n) for n in labels[list(line.nodes)])) for line in bridge.track_lines)
    damping = bridge.damping_matrix()
    return MatrixSet(K=bridge.stiffness_matrix(), M=bridge.mass_matrix(), C=damping if damping.nnz else None,
                     dofs=dofs, node_labels=labels, coordinates=coordinates, track_lines=lines,
                     source=bridge.name or "bridge")


def export_bridge(bridge, path, format: str) -> dict:
    """Write our own bridge's free-DOF K, M, C, DOF map, nodes and track lines (see
    :func:`write_matrices` for ``path`` and ``format``); returns ``{role: path}``."""
    return write_matrices(bridge_matrix_set(bridge), path, format)
