"""Natural modes of an assembled bridge model: the eigen solution, the modes up to a cut-off
frequency, the modes of a chain of uncoupled parts, and the plan of the modal damping built on them
(:meth:`trainbridge.bridge.Bridge.set_modal_damping`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from trainbridge import _core
from trainbridge._bridge_types import Modes
from trainbridge.errors import InputError, SolverError

#: Shift-invert point sigma of the Lanczos iteration [rad^2/s^2]: 0 finds the lowest modes of a
#: supported structure (a mechanism is reported by the core's check instead).
EIGEN_SHIFT = 0.0
#: Relative convergence tolerance of the Ritz values (Spectra): 1e-10 leaves frequency errors far
#: below the FE discretisation error of any usable mesh.
EIGEN_TOLERANCE = 1e-10


@dataclass(frozen=True)
class ModalPlan:
    """The modal damping of a bridge: its ratio, cut-off [Hz] and stiffness coefficient a_k, the
    modes up to the cut-off (localised) and the coefficients 2 zeta omega - a_k omega^2 of each."""

    ratio: float
    cutoff: float
    stiffness_coefficient: float
    frequencies: np.ndarray
    shapes: np.ndarray
    coefficients: np.ndarray
    rule: object
    above_cutoff: str


def localised_modes(model, frequencies: np.ndarray, shapes: np.ndarray) -> np.ndarray:
    """``shapes`` (n_free, r) mass-normalised modes, with every group of repeated frequencies turned
    into modes that each live on one connected part of the structure (the simply supported spans
    of a chain), where K and M are block diagonal over those parts.

    The eigen solver returns any basis of a repeated eigenvalue's space, mixing identical spans;
    the restriction of an eigenvector to one part is itself an eigenvector of that eigenvalue (K and
    M have no coupling terms between parts), so an M-orthonormal basis of the restrictions, part by
    part, spans the same space with exact zeros elsewhere. The modal damping it defines is the same
    (the same ratio in a repeated eigenvalue's whole space), but its low-rank factor is block
    sparse: the step then costs Σ n_part r_part instead of n r (C++ stores it sparse). A mode of
    its own frequency only loses its round-off (below 1e-10 of its modal mass) on the other parts."""
    from scipy.sparse.csgraph import connected_components

    pattern = (abs(model.stiffness) + abs(model.mass)).tocsr()
    n_parts, part = connected_components(pattern, directed=False)
    if n_parts < 2:
        return shapes
    mass = model.mass.tocsr()
    out = shapes.copy()
    order = np.argsort(frequencies, kind="stable")
    groups, start = [], 0
    for k in range(1, order.size + 1):  # runs of equal frequencies (relative 1e-6)
        if k == order.size or frequencies[order[k]] > frequencies[order[start]] * (1 + 1e-6):
            groups.append(order[start:k])
            start = k
    for group in groups:  # a single mode too: its round-off on the other parts is dropped
        block = shapes[:, group]
        columns = []
        for p in np.unique(part[np.any(block != 0.0, axis=1)]):
            rows = np.flatnonzero(part == p)
            v = block[rows]
            gram = v.T @ (mass[rows][:, rows] @ v)
            w, q = np.linalg.eigh(0.5 * (gram + gram.T))
            keep = w > 1e-10  # of the group's unit modal masses: below it the part holds round-off only
            local = np.zeros((shapes.shape[0], int(keep.sum())))
            local[rows] = v @ (q[:, keep] / np.sqrt(w[keep]))
            columns.append(local)
        basis = np.concatenate(columns, axis=1) if columns else block
        if basis.shape[1] == group.size:  # else (round-off in a near-repeated group): keep the solver's
            out[:, group] = basis
    return out


def modes_to_cutoff(model, max_frequency: float | None, bridge=None,
                     shapes: bool = True) -> tuple[Modes, float]:
    """The lowest modes of ``model`` past ``max_frequency`` [Hz] (default the EN 1990 A2 cut-off of
    :func:`trainbridge.deck.en1990_cutoff_frequency`, from the vertical modes), and that
    frequency. Modes are computed in growing batches (through ``bridge``'s cache when given)."""
    from trainbridge.deck import en1990_cutoff_frequency

    n_free = model.n_free
    count = min(24, n_free - 1)
    from trainbridge._block_modes import parts_of

    parts = parts_of(model)  # a chain of separate spans: each distinct span solved once
    while True:
        if parts is not None:
            modes = part_modes(parts, model, count, shapes)
        else:
            modes = bridge.modes(count) if bridge is not None else modes_of(model, count)
        f = modes.frequencies
        if max_frequency is not None:
            cutoff = max_frequency
        elif f.size >= 3:
            cutoff = en1990_cutoff_frequency(f, modes.kinds)
        else:  # a model of fewer than 4 free DOFs: every mode it has
            cutoff = float(f[-1])
        if f[-1] > cutoff * (1 + 1e-6) or count >= n_free - 1:
            return modes, float(cutoff)
        count = min(2 * count, n_free - 1)


def part_modes(parts, model, n: int, shapes: bool = True) -> Modes:
    """The lowest ``n`` modes of a model of uncoupled parts (:mod:`trainbridge._block_modes`), as
    the whole-model solver gives them (``shapes=False``: frequencies and kinds only, no shapes);
    refused when their shapes would not fit in memory."""
    from trainbridge._block_modes import columns, dense_shapes, lowest_modes
    from trainbridge._memory import available_memory, size_text

    frequencies, _ = lowest_modes(parts, n)
    need = 8 * model.n_free * frequencies.size
    limit = available_memory()
    if shapes and limit is not None and need > limit // 2:
        raise InputError(f"modes up to the EN cut-off: {frequencies.size}+ modes of {model.n_free} free DOFs need "
                         f"{size_text(need)} of shapes, more than half the memory available ({size_text(limit)}); "
                         f"use Rayleigh damping (damping = {{ rayleigh = 0.02 }}) or give max_frequency")
    energy = np.array([part.energy[k] for _, part, k, _ in columns(parts, n)[1]]).reshape(-1, 6)
    return Modes(frequencies=frequencies, component_energy=energy,
                 shapes=dense_shapes(parts, model.n_free, n) if shapes else np.zeros((0, frequencies.size)))


def modes_of(model, n: int) -> Modes:
    try:
        omega2, shapes, energy = _core.bridge.compute_modes(model=model, n_modes=int(n), shift=EIGEN_SHIFT,
                                                             tolerance=EIGEN_TOLERANCE)
    except RuntimeError as err:
        if isinstance(err, SolverError):
            raise
        # the eigen solver's own failure (e.g. "TridiagEigen: eigen decomposition failed") says nothing
        # of the model: a stiffness or mass spanning more orders of magnitude than it can separate
        raise SolverError(f"the eigen solution of the bridge failed ({err}) for {n} modes of {model.n_free} free "
                          f"DOFs: the stiffnesses or masses span too many orders of magnitude; check the "
                          f"section properties, springs and point masses for a value in the wrong unit") from err
    freqs = np.sqrt(np.maximum(omega2, 0.0)) / (2 * math.pi)
    return Modes(frequencies=freqs, shapes=shapes, component_energy=energy)


def modal_plan(undamped, rule, ratio_of, max_frequency: float | None, above: str) -> tuple[ModalPlan, Modes]:
    """The :class:`ModalPlan` of ``rule`` (a ratio or an EN 1991-2 rule; ``ratio_of(rule)`` its
    ratio) on the undamped model (damping changes neither K nor M, so neither the modes), and the
    modes it computed (the same K and M as the damped model: the bridge keeps them)."""
    modes, cutoff = modes_to_cutoff(undamped, max_frequency)
    ratio = ratio_of(rule)
    omega = 2 * math.pi * modes.frequencies
    kept = modes.frequencies <= cutoff * (1 + 1e-6)  # repeated frequencies of identical spans
    omega_c = 2 * math.pi * cutoff
    a_k = 2 * ratio / omega_c if above == "stiffness" else 0.0
    coefficients = np.maximum(2 * ratio * omega[kept] - a_k * omega[kept] ** 2, 0.0)
    shapes = localised_modes(undamped, modes.frequencies[kept], np.asarray(modes.shapes)[:, kept])
    plan = ModalPlan(ratio=ratio, cutoff=cutoff, stiffness_coefficient=a_k, frequencies=modes.frequencies[kept],
                     shapes=shapes, coefficients=np.ascontiguousarray(coefficients), rule=rule, above_cutoff=above)
    return plan, modes


def vertical_frequencies(undamped, n: int = 24) -> list[float]:
    """The distinct frequencies [Hz] of the vertical modes among the lowest ``n`` of the model
    (repeated frequencies of identical simply supported spans count once)."""
    modes = modes_of(undamped, min(n, undamped.n_free - 1))
    vertical: list[float] = []
    for f, kind in zip(modes.frequencies, modes.kinds):
        if kind == "vertical" and all(abs(f - g) > 1e-6 * g for g in vertical):
            vertical.append(float(f))
    return vertical
