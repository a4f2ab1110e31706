"""The bridge's mesh as a results file stores it: node coordinates and beam-element connectivity.

A run stores the mesh of the bridge it used (:func:`store_mesh`, called by
:func:`trainbridge.simulate`) in ``Result.mesh_nodes`` ((n_nodes, 3) global x, y, z [m], rows in
the bridge's node order, so that a record node id indexes them) and ``Result.mesh_elements``
((n_elements, 2) 0-based node indices of each beam element's ends). The results file carries them
as a UGRID-like 1-D mesh (``mesh`` with ``cf_role = "mesh_topology"``, ``mesh_node_x/y/z``,
``mesh_element_nodes``) and the record nodes' own coordinates ``node_x/y/z``, so that a NetCDF
reader, ParaView (``trainbridge export --format vtk``) or a script places every history without
the model. A bridge whose geometry is not known (an external program's model without node
coordinates) stores none.
"""

from __future__ import annotations

import numpy as np

from trainbridge.errors import InputError


def bridge_mesh(subsystem) -> tuple[np.ndarray, np.ndarray] | None:
    """``(node coordinates (n, 3) [m], element end nodes (m, 2))`` of a bridge or bridge subsystem
    (:class:`~trainbridge.Bridge`, or a subsystem wrapping one as ``.bridge``), None when it has no
    node coordinates to give."""
    from trainbridge.bridge import Bridge

    bridge = subsystem if isinstance(subsystem, Bridge) else getattr(subsystem, "bridge", None)
    if not isinstance(bridge, Bridge) or bridge.n_nodes == 0:
        return None
    nodes = np.array(bridge.node_coordinates, dtype=np.float64)
    elements = np.array(bridge.element_nodes, dtype=np.int64).reshape(-1, 2)
    return nodes, elements


def store_mesh(result, subsystem) -> None:
    """Set ``result.mesh_nodes`` / ``result.mesh_elements`` from the bridge ``subsystem`` a run
    used, unless the result has a mesh already or the subsystem gives none."""
    if getattr(result, "mesh_nodes", None) is not None:
        return
    mesh = bridge_mesh(subsystem)
    if mesh is not None:
        result.mesh_nodes, result.mesh_elements = mesh


def check_mesh(nodes, elements, source: str) -> None:
    """InputError naming ``source`` unless ``nodes`` is (n, 3) finite numbers and ``elements``
    (m, 2) integers indexing them."""
    nodes = np.asarray(nodes)
    if nodes.ndim != 2 or nodes.shape[1] != 3 or nodes.dtype.kind not in "fiu" or not np.all(np.isfinite(nodes)):
        raise InputError(f"{source}: mesh node coordinates: expected (n, 3) finite numbers, got shape {nodes.shape} "
                         f"of {nodes.dtype}")
    if elements is None:
        return
    elements = np.asarray(elements)
    if elements.ndim != 2 or elements.shape[1] != 2 or elements.dtype.kind not in "iu":
        raise InputError(f"{source}: mesh element nodes: expected (m, 2) integers, got shape {elements.shape} "
                         f"of {elements.dtype}")
    if elements.size and not (elements.min() >= 0 and elements.max() < len(nodes)):
        raise InputError(f"{source}: mesh element nodes: node indices outside 0 ... {len(nodes) - 1}")


__all__ = ["bridge_mesh", "check_mesh", "store_mesh"]
