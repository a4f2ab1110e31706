"""Natural modes of a structure made of uncoupled parts, each distinct part solved once.

A chain of simply supported spans is one model but many structures: no stiffness or mass term
joins two spans, so K and M are block diagonal and every mode lives in one span. The lowest modes
of the whole model are then the union of each part's lowest modes, and identical parts (the 200
equal spans of a long viaduct) have identical modes. Solving the whole model instead asks an
eigen solver for hundreds of modes clustered at a few frequencies (200 copies of f1, then of f2, …),
which on 10^6 DOFs does not finish in minutes; solving each distinct part takes milliseconds.

The parts are the connected components of the pattern of |K| + |M| over the free DOFs; two parts
are the same when their blocks have the same pattern and values equal to 1e-10 relative (the
element lengths of equal spans differ in the last digits of their coordinates).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Relative tolerance under which two blocks are one part repeated.
SAME_BLOCK = 1e-10
#: Blocks up to this size are solved densely.
DENSE_BLOCK = 400


@dataclass
class Part:
    """One distinct block: its modes and where it occurs (``instances``: the free-DOF indices,
    sorted, of every occurrence; local DOF i of the block is ``instances[k][i]``)."""

    K: object
    M: object
    component: np.ndarray  # (n,) DOF component 0..5 (ux..rz) of each local DOF
    instances: list
    frequencies: np.ndarray | None = None  # [Hz], ascending
    shapes: np.ndarray | None = None  # (n, k) mass-normalised
    energy: np.ndarray | None = None  # (k, 6) kinetic-energy share per DOF component

    @property
    def n(self) -> int:
        return self.K.shape[0]

    def solve(self, k: int) -> None:
        """The lowest ``k`` modes (at most n − 1, or n when dense), kept if at least as many are."""
        k = int(min(k, self.n if self.n <= DENSE_BLOCK else self.n - 1))
        if self.frequencies is not None and self.frequencies.size >= k:
            return
        if self.n <= DENSE_BLOCK:
            import scipy.linalg

            omega2, shapes = scipy.linalg.eigh(self.K.toarray(), self.M.toarray(), subset_by_index=[0, k - 1])
        else:
            import scipy.sparse.linalg

            omega2, shapes = scipy.sparse.linalg.eigsh(self.K.tocsc(), k=k, M=self.M.tocsc(), sigma=0.0, which="LM")
            order = np.argsort(omega2)
            omega2, shapes = omega2[order], shapes[:, order]
        if not np.all(np.isfinite(omega2)) or omega2.min() < -1e-9 * max(1.0, abs(omega2).max()):
            raise ArithmeticError("a block with a zero-energy or non-finite mode")
        self.frequencies = np.sqrt(np.maximum(omega2, 0.0)) / (2 * np.pi)
        self.shapes = shapes
        e = np.abs(shapes * (self.M @ shapes))
        energy = np.zeros((shapes.shape[1], 6))
        for c in range(6):
            energy[:, c] = e[self.component == c].sum(axis=0)
        self.energy = energy / np.maximum(energy.sum(axis=1, keepdims=True), np.finfo(float).tiny)

    @property
    def kinds(self) -> list[str]:
        e = self.energy
        groups = np.stack([e[:, 0], e[:, 1] + e[:, 5], e[:, 2] + e[:, 4], e[:, 3]], axis=1)
        names = np.array(["longitudinal", "lateral", "vertical", "torsional"])
        return list(names[np.argmax(groups, axis=1)])


def split_parts(bridge) -> list[Part] | None:
    """The distinct uncoupled parts of ``bridge`` (a :class:`trainbridge.Bridge`), or None when the
    model is one structure (nothing to gain) or has no free DOFs."""
    import scipy.sparse
    from scipy.sparse.csgraph import connected_components

    K = scipy.sparse.csr_matrix(bridge.stiffness_matrix())
    M = scipy.sparse.csr_matrix(bridge.mass_matrix())
    n = K.shape[0]
    if n == 0:
        return None
    pattern = (abs(K) + abs(M)).tocsr()
    n_parts, label = connected_components(pattern, directed=False)
    if n_parts < 2:
        return None
    dof_map = np.asarray(bridge.model.dof_map).reshape(-1)
    component = np.zeros(n, dtype=int)
    free = dof_map >= 0
    component[dof_map[free]] = np.nonzero(free)[0] % 6
    order = np.argsort(label, kind="stable")
    bounds = np.searchsorted(label[order], np.arange(n_parts + 1))
    parts: list[Part] = []
    by_shape: dict[tuple, list[Part]] = {}
    for p in range(n_parts):
        dofs = order[bounds[p]:bounds[p + 1]]  # sorted within the part (stable sort of sorted indices)
        Kb, Mb = K[dofs][:, dofs].tocsr(), M[dofs][:, dofs].tocsr()
        Kb.sort_indices()
        Mb.sort_indices()
        key = (dofs.size, Kb.nnz, Mb.nnz, tuple(component[dofs[:12]]))
        for part in by_shape.get(key, []):
            if _same(part.K, Kb) and _same(part.M, Mb) and np.array_equal(part.component, component[dofs]):
                part.instances.append(dofs)
                break
        else:
            part = Part(K=Kb, M=Mb, component=component[dofs], instances=[dofs])
            by_shape.setdefault(key, []).append(part)
            parts.append(part)
    return parts


def _same(a, b) -> bool:
    if not (np.array_equal(a.indptr, b.indptr) and np.array_equal(a.indices, b.indices)):
        return False
    scale = max(float(np.abs(a.data).max(initial=0.0)), float(np.abs(b.data).max(initial=0.0)))
    return bool(np.all(np.abs(a.data - b.data) <= SAME_BLOCK * scale))


def lowest_modes(parts: list[Part], n: int) -> tuple[np.ndarray, list[str]]:
    """Frequencies [Hz] and kinds of the lowest ``n`` modes of the whole model (each part's modes
    counted once per occurrence), exactly what a solve of the whole model gives."""
    for part in parts:
        part.solve(n)
    f = np.concatenate([np.repeat(part.frequencies, len(part.instances)) for part in parts])
    kinds = [k for part in parts for k in np.repeat(part.kinds, len(part.instances)).tolist()]
    order = np.argsort(f, kind="stable")[:n]
    return f[order], [kinds[i] for i in order]


__all__ = ["Part", "split_parts", "lowest_modes"]
