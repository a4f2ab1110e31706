"""The quasi-static pass of a bridge, ``K u = f(x)`` under wheel forces held still at each row of
positions (:meth:`trainbridge.bridge.Bridge.run_static_loads`).

The loads are distributed onto the nodes exactly as in a dynamic pass (the C++
``contact_nodal_loads``, the transpose of the deck interpolation), and K is factorised once by
CHOLMOD. Of two exact ways the cheaper is taken, by operation count:

- reciprocity (K symmetric): ``X = K⁻¹ E``, the influence vectors of the recorded free DOFs (one unit
  load each, in blocks of 256), then ``u_rec = F X`` for the sparse load matrix F of all samples:
  6·n_record solves whatever the number of positions, and a sparse–dense product with 12 non-zeros
  per wheel and sample (few record nodes, many positions);
- direct: ``K⁻¹ fᵀ`` for every sample that loads the bridge, in blocks of 256 samples, of which the
  record DOFs are kept (many record nodes, e.g. every deck node).

Either way the solutions take one step of iterative refinement with the assembled stiffness,
``X += K⁻¹ (B − (K + R) X)`` (R the rounding remainder of the assembly, the residual accumulated in
twice the precision, ``BridgeModel.stiffness_residual``): at fine meshes (cond K ~ (L/h)⁴) the
rounding of K's entries alone moves the solution (a 32 m span of 4 000 elements: the midspan
deflection 0.14 % high, 0.0002 % after the step; docs/conventions.md, "The bridge step at fine
meshes"). The step costs a second solve and a residual per block; where it changes nothing the
first block says so (:data:`REFINEMENT_THRESHOLD`) and the others go without it.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from trainbridge import _core
from trainbridge.errors import InputError

#: The first block's refinement, largest |ΔX| relative to largest |X|, below which the other blocks
#: skip it: measured 2e-11 on a 32 m span of 40 elements, 2e-7 of 400 and 1.4e-3 of 4 000. 1e-9 is
#: far below what a static displacement is used to (a few significant digits) and keeps the step
#: wherever the rounding of K reaches the 9th digit.
REFINEMENT_THRESHOLD = 1e-9


def checked_static_loads(position, forces) -> tuple[np.ndarray, np.ndarray]:
    """``position`` (n_samples, n_wheelsets) and ``forces`` broadcast to (n_samples, n_wheelsets, 4),
    finite; an InputError naming the argument otherwise."""
    position = np.asarray(position, dtype=float)
    if position.ndim != 2:
        raise InputError(f"position: expected shape (n_samples, n_wheelsets), got {position.shape}")
    ns, nc = position.shape
    forces = np.asarray(forces, dtype=float)
    if forces.shape == (nc, 4):
        forces = np.broadcast_to(forces, (ns, nc, 4))
    elif forces.shape != (ns, nc, 4):
        raise InputError(f"forces: expected shape ({nc}, 4) or ({ns}, {nc}, 4), got {forces.shape}")
    if not (np.all(np.isfinite(position)) and np.all(np.isfinite(forces))):
        raise InputError("run_static_loads: position and forces must be finite")
    return position, forces


def static_displacements(model, stiffness_solver: Callable[[], object], position: np.ndarray, forces: np.ndarray,
                         track_line, record: list[int]) -> np.ndarray:
    """``(n_samples, n_record, 6)`` displacements of the (checked) ``record`` nodes of ``model``
    under the checked ``position`` and ``forces``; ``stiffness_solver()`` gives the factorised K
    (the bridge keeps it with its other factors)."""
    import scipy.sparse as sparse

    ns, nc = position.shape
    lines = np.ascontiguousarray(np.broadcast_to(np.asarray(track_line, dtype=np.int32), (nc,)))
    n_free = model.n_free
    out = np.zeros((ns, len(record), 6))
    if not record or ns == 0:
        return out
    dofs, samples, values = _core.bridge.contact_load_triplets(
        model=model, track_line=lines, position=np.ascontiguousarray(position),
        forces=np.ascontiguousarray(forces), longitudinal=None)
    # rows = samples: F[k] is the nodal load vector of sample k (duplicates summed)
    load = sparse.csr_matrix((values, (samples, dofs)), shape=(ns, n_free))
    solver = stiffness_solver()
    free = np.asarray(model.dof_map)[6 * np.asarray(record)[:, None] + np.arange(6)]  # (n_record, 6), -1 fixed
    node_idx, comp_idx = np.nonzero(free >= 0)
    record_dofs = free[node_idx, comp_idx]
    loaded = np.unique(samples)
    # operation counts: a solve costs about 4 nnz(K) (the factor of a frame keeps a narrow band)
    solve_cost = 4.0 * model.stiffness.nnz
    reciprocal_cost = record_dofs.size * (solve_cost + 2.0 * values.size)
    direct_cost = loaded.size * (solve_cost + n_free)
    block = 256  # right-hand sides per solve call: n_free x 256 doubles (20 MB at 10^4 DOFs)
    refined_solve = RefinedSolve(model, solver)
    if reciprocal_cost <= direct_cost:
        for first in range(0, record_dofs.size, block):
            cols = slice(first, first + block)
            unit = np.zeros((n_free, record_dofs[cols].size))
            unit[record_dofs[cols], np.arange(unit.shape[1])] = 1.0
            out[:, node_idx[cols], comp_idx[cols]] = np.asarray(load @ refined_solve(unit))
    else:
        for first in range(0, loaded.size, block):
            rows = loaded[first:first + block]
            response = refined_solve(load[rows].T.toarray())  # (n_free, len(rows))
            out[rows[:, None], node_idx[None, :], comp_idx[None, :]] = response[record_dofs].T
    return out


class RefinedSolve:
    """``(K + R)⁻¹ rhs`` for the model's K and its assembly remainder R, block by block: one step of
    iterative refinement on the factor of K, while the first block's step mattered (see the
    module's docstring)."""

    def __init__(self, model, solver):
        self.model, self.solver = model, solver
        self.refine: bool | None = None  # decided by the first block

    def __call__(self, rhs: np.ndarray) -> np.ndarray:
        x = self.solver.solve(rhs)
        if self.refine is False:
            return x
        step = self.solver.solve(self.model.stiffness_residual(b=rhs, x=x))
        if self.refine is None:
            self.refine = bool(np.abs(step).max(initial=0.0) > REFINEMENT_THRESHOLD * np.abs(x).max(initial=0.0))
        return x + step
