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

    @property
    def max_modes(self) -> int:
        return self.n if self.n <= DENSE_BLOCK else self.n - 1

    def solve(self, k: int) -> None:
        """The lowest ``k`` modes (at most :attr:`max_modes`), kept if at least as many are."""
        k = int(min(k, self.max_modes))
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
        from trainbridge.bridge import mode_kinds

        return mode_kinds(self.energy)


#: Models of fewer free DOFs are solved whole: the whole-model solve is fast there, and their
#: frequencies stay those of one solver.
SPLIT_ABOVE_DOFS = 20_000
_CACHE: dict[int, tuple] = {}  # id(model) -> (model, parts): the last few models split


def parts_of(model) -> list[Part] | None:
    """:func:`split_parts` of a built bridge model (``Bridge.model``), kept for the last few models;
    None below :data:`SPLIT_ABOVE_DOFS` free DOFs, for one structure, or when a part has a
    zero-energy mode (the whole-model solver, which handles mechanisms, then reports it)."""
    if model.n_free < SPLIT_ABOVE_DOFS:
        return None
    kept = _CACHE.get(id(model))
    if kept is not None and kept[0] is model:
        return kept[1]
    try:
        parts = split_parts(model)
        if parts is not None:
            for part in parts:
                part.solve(1)
    except (ArithmeticError, RuntimeError, ValueError):
        parts = None
    while len(_CACHE) >= 4:
        _CACHE.pop(next(iter(_CACHE)))
    _CACHE[id(model)] = (model, parts)
    return parts


def split_parts(model) -> list[Part] | None:
    """The distinct uncoupled parts of a built bridge model (``Bridge.model``: K, M and the
    dashpots over the free DOFs), or None when it is one structure or has no free DOFs."""
    import scipy.sparse
    from scipy.sparse.csgraph import connected_components

    K = scipy.sparse.csr_matrix(model.stiffness)
    M = scipy.sparse.csr_matrix(model.mass)
    n = K.shape[0]
    if n == 0:
        return None
    pattern = abs(K) + abs(M)
    dashpots = getattr(model, "discrete_damping", None)
    if dashpots is not None and dashpots.nnz:  # a dashpot joining two parts joins them
        pattern = pattern + abs(scipy.sparse.csr_matrix(dashpots))
    n_parts, label = connected_components(pattern.tocsr(), directed=False)
    if n_parts < 2:
        return None
    dof_map = np.asarray(model.dof_map).reshape(-1)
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
    # each part only as far as the model's n-th frequency: a part whose computed modes all lie
    # below it (and that has more) may hold more of the lowest n
    for part in parts:
        part.solve(min(n, 12))
    while True:
        f = np.sort(np.concatenate([np.repeat(part.frequencies, len(part.instances)) for part in parts]))
        bound = f[n - 1] if f.size >= n else np.inf
        short = [part for part in parts if part.frequencies[-1] < bound and part.frequencies.size < part.max_modes]
        if not short:
            break
        for part in short:
            part.solve(min(2 * part.frequencies.size, n))
    frequencies, listed = columns(parts, n)
    kinds = {id(part): part.kinds for part in parts}
    return frequencies, [kinds[id(part)][k] for _, part, k, _ in listed]


def columns(parts: list[Part], n: int) -> tuple[np.ndarray, list]:
    """The model's lowest ``n`` modes among those the parts have solved, in the order of the
    whole-model solver: their frequencies and (frequency, part, mode, occurrence DOFs) each."""
    listed = sorted(((f, part, k, dofs) for part in parts for k, f in enumerate(part.frequencies)
                     for dofs in part.instances), key=lambda c: c[0])[:n]
    return np.array([c[0] for c in listed]), listed


def dense_shapes(parts: list[Part], n_free: int, n: int) -> np.ndarray:
    """(n_free, n) mass-normalised shapes of the model's lowest ``n`` modes (those of
    :func:`lowest_modes`, in its order), each part's shape placed at its occurrence's DOFs."""
    listed = columns(parts, n)[1]
    out = np.zeros((n_free, len(listed)))
    for j, (_, part, k, dofs) in enumerate(listed):
        out[dofs, j] = part.shapes[:, k]
    return out


__all__ = ["Part", "parts_of", "split_parts", "lowest_modes", "columns", "dense_shapes", "SPLIT_ABOVE_DOFS"]
