"""Bridge models: a general 3D frame builder and a parametric girder generator.

A :class:`Bridge` collects nodes, beam elements, springs, masses, supports and track lines; the
immutable C++ model is assembled once, when first needed, and every later change rebuilds it.
Axes, DOF order and signs follow ``docs/conventions.md`` (X along the track, Z up, Y left; node
DOFs ``ux, uy, uz, rx, ry, rz``).

This module is the facade: the value types (:class:`Section`, :class:`TrackLine`,
:class:`Newmark`, :class:`Modes`, :class:`BridgeResponse`) live in :mod:`trainbridge._bridge_types`,
the eigen modes and the modal-damping plan in :mod:`trainbridge._bridge_modes`, the static pass in
:mod:`trainbridge._bridge_static`, the girder generator in :mod:`trainbridge._girder` and the
checks of a pass's arrays in :mod:`trainbridge._bridge_inputs`; import them all from here.
"""

from __future__ import annotations

import math
import warnings
from typing import Iterable, Sequence

import numpy as np

from trainbridge import _core
# the names below that this module does not use itself are imported from here by other modules
from trainbridge._bridge_inputs import checked_coordinates as checked_coordinates
from trainbridge._bridge_inputs import contact_channel_mass, contact_inputs
from trainbridge._bridge_modes import ModalPlan, modal_plan, modes_of, modes_to_cutoff, vertical_frequencies
from trainbridge._bridge_static import checked_static_loads, static_displacements
from trainbridge._bridge_types import SECTION_RANGES as SECTION_RANGES
from trainbridge._bridge_types import SECTION_ZERO_ALLOWED as SECTION_ZERO_ALLOWED
from trainbridge._bridge_types import TRACK_INTERPOLATIONS as TRACK_INTERPOLATIONS
from trainbridge._bridge_types import mode_kinds as mode_kinds
from trainbridge._bridge_types import (DOF_INDEX, DOF_NAMES, BridgeResponse, DampingRow, Modes, Newmark, PointMass,
                                       Section, Spring, TrackLine, core_section, is_real, rayleigh_coefficients)
from trainbridge._girder import build_girder
from trainbridge.errors import InputError, TrainbridgeWarning, warn_caller


class Bridge:
    """A 3D beam-frame bridge model.

    Build it with :meth:`add_node`, :meth:`add_beam`, :meth:`add_spring`, :meth:`add_mass`,
    :meth:`fix`, :meth:`add_track_line` and :meth:`set_modal_damping` or
    :meth:`set_rayleigh_damping`, or generate a girder with :meth:`Bridge.girder`.
    """

    def __init__(self, name: str = ""):
        self.name = name
        self._nodes: list[np.ndarray] = []
        self._sections: list[Section] = []
        self._section_index: dict[int, int] = {}
        self._elements: list[np.ndarray] = []  # rows (i, j, section)
        self._element_up: list[np.ndarray] = []
        self._springs: list[tuple[int, int, np.ndarray, np.ndarray, str]] = []
        self._masses: list[tuple[int, float, np.ndarray]] = []
        self._fixed: set[tuple[int, int]] = set()
        self._track_lines: list[TrackLine] = []
        self._damping: tuple | None = None
        self._modal_plan_cache = None
        self._girder_layout: tuple[tuple[float, ...], bool] | None = None  # (spans, continuous) of girder()
        self.lumped_mass = False
        # set by from_matrices: the other program's matrices (full DOF numbering) and node labels
        self._imported: dict | None = None
        self._node_labels: np.ndarray | None = None
        self._model = None
        self._modes_cache: dict[int, Modes] = {}
        self._integrators: dict[tuple, object] = {}
        self._block_counts: dict[str, tuple[int, int, int]] = {}

    # ------------------------------------------------------------------ building
    # Nodes and elements are kept as a list of appended blocks (one per add_nodes/add_beams call),
    # so that adding is O(block). Their counts are summed incrementally, and the blocks are joined
    # into one on first read of the coordinates: building a girder of N spans stays O(N).
    def _count(self, attribute: str) -> int:
        blocks = getattr(self, attribute)
        key, seen, total = self._block_counts.get(attribute, (id(blocks), 0, 0))
        if key != id(blocks) or seen > len(blocks):  # the list was replaced (Bridge.from_matrices)
            seen, total = 0, 0
        total += sum(len(block) for block in blocks[seen:])
        self._block_counts[attribute] = (id(blocks), len(blocks), total)
        return total

    def _check_editable(self, what: str) -> None:
        if self._imported is not None:
            raise InputError(f"bridge {self.name!r} was imported by Bridge.from_matrices: {what} cannot change "
                             f"it (its structure is the imported matrices); build a new one with from_matrices")

    def _changed(self):
        self._model = None
        self._modal_plan_cache = None
        self._modes_cache.clear()
        self._integrators.clear()

    @property
    def n_nodes(self) -> int:
        return self._count("_nodes")

    @property
    def n_elements(self) -> int:
        return self._count("_elements")

    def add_node(self, x: float, y: float = 0.0, z: float = 0.0) -> int:
        """Add a node at (x, y, z) [m]; returns its index."""
        return int(self.add_nodes([[x, y, z]])[0])

    def add_nodes(self, coordinates) -> np.ndarray:
        """Add many nodes at once from an (n, 3) array; returns their indices."""
        self._check_editable("add_node")
        xyz = checked_coordinates(coordinates, "node coordinates")
        first = self.n_nodes
        self._nodes.append(xyz)
        self._changed()
        return np.arange(first, first + len(xyz))

    def _section_id(self, section: Section) -> int:
        if not isinstance(section, Section):
            raise InputError(f"section: expected a trainbridge.Section, got {type(section).__name__}")
        key = id(section)
        if key not in self._section_index:
            self._section_index[key] = len(self._sections)
            self._sections.append(section)
            note = section.polar_inertia_note
            if note is not None:  # once per section and bridge: the value the model will use
                warn_caller(f"bridge {self.name!r}: {note}")
        return self._section_index[key]

    def add_beam(self, node_i: int, node_j: int, section: Section, up: Sequence[float] | None = None) -> int:
        """Add a beam element from node_i to node_j; ``up`` fixes its local z axis (default global Z)."""
        return int(self.add_beams([[node_i, node_j]], section, up)[0])

    def add_beams(self, connectivity, section: Section, up: Sequence[float] | None = None) -> np.ndarray:
        """Add many elements of one section from an (e, 2) array of node pairs."""
        self._check_editable("add_beam")
        conn = np.asarray(connectivity)
        if conn.ndim != 2 or conn.shape[1] != 2:
            raise InputError(f"beam connectivity: expected shape (e, 2), got {conn.shape}")
        if not np.issubdtype(conn.dtype, np.integer):
            raise InputError(f"beam connectivity: node indices must be integers, got dtype {conn.dtype}")
        n = self.n_nodes
        bad = (conn < 0) | (conn >= n)
        if bad.any():
            row = int(np.argwhere(bad)[0, 0])
            raise InputError(f"beam element {self.n_elements + row}: node index out of range [0, {n}): "
                             f"{conn[row].tolist()}")
        up_vec = np.zeros(3) if up is None else np.asarray(up, dtype=float)
        if up_vec.shape != (3,) or not np.all(np.isfinite(up_vec)):
            raise InputError(f"beam up vector: expected 3 finite numbers, got {up!r}")
        sid = self._section_id(section)
        first = self.n_elements
        self._elements.append(np.column_stack([conn.astype(np.int32), np.full(len(conn), sid, np.int32)]))
        self._element_up.append(np.tile(up_vec, (len(conn), 1)))
        self._changed()
        return np.arange(first, first + len(conn))

    @staticmethod
    def _six(values, what: str) -> np.ndarray:
        if isinstance(values, dict):
            out = np.zeros(6)
            for key, value in values.items():
                if key not in DOF_INDEX:
                    raise InputError(f"{what}: unknown DOF {key!r}; expected one of {DOF_NAMES}")
                out[DOF_INDEX[key]] = value
            values = out
        arr = np.zeros(6) if values is None else np.asarray(values, dtype=float)
        if arr.shape != (6,) or not np.all(np.isfinite(arr)) or np.any(arr < 0):
            raise InputError(f"{what}: expected 6 non-negative finite values (ux..rz) or a dict, got {values!r}")
        return arr

    def add_spring(self, node_i: int, node_j: int | None = None, stiffness=None, damping=None, name: str = "") -> int:
        """Linear spring-dashpot in global axes between two nodes, or to ground (``node_j=None``).

        ``stiffness``/``damping``: six values (ux..rz) or a dict such as ``{"uz": 2e9}``.
        """
        self._check_editable("add_spring")
        self.check_node(node_i, "spring")
        if node_j is not None:
            self.check_node(node_j, "spring")
        k = self._six(stiffness, f"spring {name or len(self._springs)} stiffness")
        c = self._six(damping, f"spring {name or len(self._springs)} damping")
        self._springs.append((int(node_i), -1 if node_j is None else int(node_j), k, c, name))
        self._changed()
        return len(self._springs) - 1

    def add_mass(self, node: int, mass: float, rotary_inertia: Sequence[float] = (0.0, 0.0, 0.0)) -> None:
        """Lumped mass [kg] with rotary inertias about global X, Y, Z [kg m²] at a node."""
        self._check_editable("add_mass")
        self.check_node(node, "point mass")
        ri = np.asarray(rotary_inertia, dtype=float)
        if not (math.isfinite(mass) and mass >= 0) or ri.shape != (3,) or np.any(~np.isfinite(ri)) or np.any(ri < 0):
            raise InputError(f"point mass at node {node}: mass and 3 rotary inertias must be >= 0, "
                             f"got {mass}, {rotary_inertia}")
        self._masses.append((int(node), float(mass), ri))
        self._changed()

    def fix(self, node: int, dofs: str | Iterable[str] = "all") -> None:
        """Fix DOFs of a node: ``"all"``, one name (``"uz"``) or several (``["uy", "uz", "rx"]``)."""
        self._check_editable("fix")
        self.check_node(node, "fix")
        names = DOF_NAMES if dofs == "all" else ([dofs] if isinstance(dofs, str) else list(dofs))
        for name in names:
            if name not in DOF_INDEX:
                raise InputError(f"fix node {node}: unknown DOF {name!r}; expected one of {DOF_NAMES}")
            self._fixed.add((int(node), DOF_INDEX[name]))
        self._changed()

    def add_track_line(self, nodes: Sequence[int], start_abscissa: float | None = None, eccentricity: float = 0.0,
                       height: float = 0.0, half_gauge: float = 0.75, name: str = "",
                       interpolation: str = "hermite") -> int:
        """A rail line along a node chain in the direction of travel.

        ``start_abscissa`` is the track abscissa s of the first node (default: its x coordinate);
        ``eccentricity`` (+ left) and ``height`` (above the beam axis) place the track centre;
        ``half_gauge`` is half the distance between the rails' contact points; ``interpolation``
        as in :class:`TrackLine`.
        """
        self._check_editable("add_track_line")
        nodes = self._checked_nodes(nodes, f"track line {name or len(self._track_lines)}")
        if start_abscissa is None:
            start_abscissa = float(self._coordinates()[nodes[0], 0]) if nodes else 0.0
        for key, value in (("eccentricity", eccentricity), ("height", height), ("start_abscissa", start_abscissa)):
            if not math.isfinite(value):
                raise InputError(f"track line {name!r}: {key} must be finite, got {value}")
        if not (math.isfinite(half_gauge) and half_gauge > 0):
            raise InputError(f"track line {name!r}: half_gauge must be > 0, got {half_gauge}")
        self._track_lines.append(TrackLine(tuple(nodes), float(start_abscissa), float(eccentricity), float(height),
                                           float(half_gauge), name, interpolation))
        self._changed()
        return len(self._track_lines) - 1

    def set_modal_damping(self, ratio, *, max_frequency: float | None = None,
                          above_cutoff: str = "stiffness") -> None:
        """The same damping ratio in every mode up to the cut-off, on the FE and the modal path.

        - ``ratio``: a fraction in [0, 1) (0.02 for 2 %), or the EN 1991-2 rule: an
          :class:`trainbridge.damping.EN1991_2Damping` or ``"en1991-2:<type>"`` (``+additional``
          for Δζ of eq. 6.13); the rule takes the span of :func:`trainbridge.damping.determinant_span`
          of a :meth:`girder` (another bridge: give the rule its ``span``).
        - ``max_frequency`` [Hz]: the last frequency given the ratio; default the EN 1990 A2.4.4.2.1
          cut-off max(30 Hz, 1.5 f1, f3) of the vertical modes, as the deck-acceleration check reads it
          (:func:`trainbridge.indices.deck.en1990_cutoff_frequency`).
        - ``above_cutoff``: ``"stiffness"`` (default) adds a_k K with a_k = 2ζ/ω_c (ω_c the cut-off)
          and gives the modes up to it ζ − a_k ω_i/2 on top, so each of them has ζ exactly and the
          modes above the cut-off ζ ω/ω_c (growing with frequency: the high mesh modes die out, as
          under Rayleigh damping); ``"none"`` leaves the modes above the cut-off undamped.

        The damping matrix is C = C_springs + a_k K + M Φ diag(2 ζ_i ω_i − a_k ω_i²) Φᵀ M with the
        mass-normalised modes Φ up to the cut-off; the FE Newmark step solves it with one sparse
        factorisation and a low-rank (Woodbury) correction. :meth:`damping_table` lists the result.
        """
        from trainbridge.damping import EN1991_2Damping, parse_damping

        if above_cutoff not in ("stiffness", "none"):
            raise InputError(f"modal damping: above_cutoff must be 'stiffness' or 'none', got {above_cutoff!r}")
        if max_frequency is not None and not (is_real(max_frequency) and math.isfinite(max_frequency)
                                              and max_frequency > 0):
            raise InputError(f"modal damping: max_frequency must be a positive frequency [Hz], got {max_frequency!r}")
        if not isinstance(ratio, EN1991_2Damping):
            choice = parse_damping(ratio, "modal damping")
            if choice.kind != "modal":
                raise InputError(f"modal damping: {ratio!r} is Rayleigh damping; use set_rayleigh_damping")
            ratio = choice.ratio
        self._damping = ("modal", ratio, None if max_frequency is None else float(max_frequency), above_cutoff)
        self._changed()

    def set_rayleigh_damping(self, *pairs: tuple[float, float], ratio: float | None = None,
                             mass_coefficient: float | None = None, stiffness_coefficient: float | None = None) -> None:
        """Rayleigh damping C = a_m M + a_k K (mode i gets ζ_i = a_m/(2ω_i) + a_k ω_i/2).

        Give two (frequency [Hz], damping ratio) pairs, or ``ratio=`` alone to put that ratio at the
        first two vertical modes, or the two coefficients directly. Rayleigh damping gives the modes
        between and beyond the two frequencies other ratios (:meth:`damping_table`); for the same
        ratio in every mode use :meth:`set_modal_damping`.
        """
        if mass_coefficient is not None or stiffness_coefficient is not None:
            am, ak = float(mass_coefficient or 0.0), float(stiffness_coefficient or 0.0)
            if am < 0 or ak < 0 or not (math.isfinite(am) and math.isfinite(ak)):
                raise InputError(f"Rayleigh coefficients must be >= 0 and finite, got a_m={am}, a_k={ak}")
            self._damping = ("coefficients", am, ak)
        elif ratio is not None:
            if pairs:
                raise InputError("Rayleigh damping: give either two (frequency, ratio) pairs or ratio=, not both")
            if not (0 <= ratio < 1):
                raise InputError(f"Rayleigh damping ratio must lie in [0, 1), got {ratio}")
            self._damping = ("vertical_modes", float(ratio))
        else:
            if len(pairs) != 2:
                raise InputError(f"Rayleigh damping: expected two (frequency, ratio) pairs, got {len(pairs)}")
            try:
                (f1, z1), (f2, z2) = pairs
                ok = all(is_real(v) and math.isfinite(v) for v in (f1, z1, f2, z2))
            except (TypeError, ValueError):
                ok = False
            if not ok:
                raise InputError(f"Rayleigh damping: expected two (frequency [Hz], ratio) pairs of finite numbers, "
                                 f"got {pairs!r}")
            if not (f1 > 0 and f2 > 0 and f1 != f2) or not (0 <= z1 < 1 and 0 <= z2 < 1):
                raise InputError("Rayleigh damping: need two distinct positive frequencies and ratios in [0, 1), "
                                 f"got {pairs}")
            self._damping = ("coefficients",) + rayleigh_coefficients(f1, z1, f2, z2)
        self._changed()

    def check_node(self, node, what: str = "node") -> None:
        """An :class:`~trainbridge.InputError` naming ``what`` unless ``node`` is a node index of the bridge."""
        if not isinstance(node, (int, np.integer)) or not (0 <= node < self.n_nodes):
            raise InputError(f"{what}: node index must be an integer in [0, {self.n_nodes}), got {node!r}")

    def _checked_nodes(self, nodes, what: str) -> list[int]:
        """Node indices as a list of ints, all checked at once (one pass, whatever their number)."""
        index = np.asarray(list(nodes) if not isinstance(nodes, np.ndarray) else nodes)
        if index.size == 0:
            return []
        integral = np.issubdtype(index.dtype, np.integer) or (
            np.issubdtype(index.dtype, np.floating) and np.all(np.isfinite(index)) and np.all(index == np.round(index)))
        if index.ndim != 1 or not integral:
            raise InputError(f"{what}: node indices must be integers, got {nodes!r}"[:400])
        bad = np.flatnonzero((index < 0) | (index >= self.n_nodes))
        if bad.size:
            raise InputError(f"{what}: node index must be an integer in [0, {self.n_nodes}), "
                             f"got {index[bad[0]].item()!r} (list entry {int(bad[0]) + 1}, counting from 1)")
        return index.astype(np.int64).tolist()

    def _coordinates(self) -> np.ndarray:
        if len(self._nodes) > 1:  # join the blocks once: later reads cost nothing
            self._nodes = [np.concatenate(self._nodes)]
        return self._nodes[0] if self._nodes else np.zeros((0, 3))

    # ------------------------------------------------------------------ model
    def _rayleigh(self) -> tuple[float, float]:
        if self._damping is None:
            return 0.0, 0.0
        if self._damping[0] == "modal":
            return 0.0, self._modal_plan().stiffness_coefficient
        if self._damping[0] == "coefficients":
            return self._damping[1], self._damping[2]
        ratio = self._damping[1]
        vertical = vertical_frequencies(self._build(0.0, 0.0), 24)
        if len(vertical) < 2:
            raise InputError("Rayleigh damping by ratio: fewer than two distinct vertical frequencies among the "
                             "lowest 24 modes; give two (frequency, ratio) pairs instead")
        return rayleigh_coefficients(vertical[0], ratio, vertical[1], ratio)

    def _build(self, rayleigh_mass: float, rayleigh_stiffness: float):
        if not self._elements:
            raise InputError(f"bridge {self.name!r}: no beam elements")
        springs = []
        for i, j, k, c, name in self._springs:
            s = _core.bridge.SpringSpec()
            s.node_i, s.node_j, s.stiffness, s.damping, s.name = i, j, list(k), list(c), name
            springs.append(s)
        masses = []
        for node, m, ri in self._masses:
            p = _core.bridge.PointMassSpec()
            p.node, p.mass, p.rotary_inertia = node, m, list(ri)
            masses.append(p)
        lines = []
        for t in self._track_lines:
            s = _core.bridge.TrackLineSpec()
            s.nodes, s.start_abscissa, s.eccentricity = list(t.nodes), t.start_abscissa, t.eccentricity
            s.height, s.half_gauge, s.name, s.interpolation = t.height, t.half_gauge, t.name, t.interpolation
            lines.append(s)
        fixed = np.array(sorted(self._fixed), dtype=np.int32).reshape(-1, 2)
        imported = self._imported or {}
        return _core.bridge.BridgeModel(
            nodes=self._coordinates(), sections=[core_section(s) for s in self._sections],
            elements=np.concatenate(self._elements), element_up=np.concatenate(self._element_up),
            springs=springs, masses=masses, fixed=fixed, track_lines=lines,
            rayleigh_mass=rayleigh_mass, rayleigh_stiffness=rayleigh_stiffness, lumped_mass=self.lumped_mass,
            imported_stiffness=imported.get("imported_stiffness"), imported_mass=imported.get("imported_mass"),
            imported_damping=imported.get("imported_damping"), node_labels=imported.get("node_labels"))

    @property
    def model(self):
        """The assembled C++ model (built on first use, checked for mechanisms)."""
        if self._model is None:
            am, ak = self._rayleigh()
            model = self._build(am, ak)
            _core.bridge.check_supported(model)
            if self._damping is not None and self._damping[0] == "modal":
                plan = self._modal_plan()
                if plan.coefficients.size:
                    model = model.with_modal_damping(np.asfortranarray(plan.shapes), plan.coefficients)
            self._model = model
        return self._model

    def _modal_plan(self) -> ModalPlan:
        """The modes up to the cut-off and the coefficients of :meth:`set_modal_damping`, computed once
        per model on the undamped one (damping changes neither K nor M, so neither the modes)."""
        if self._modal_plan_cache is None:
            _, rule, max_frequency, above = self._damping
            undamped = self._build(0.0, 0.0)
            _core.bridge.check_supported(undamped)
            plan, modes = modal_plan(undamped, rule, self._damping_ratio_of, max_frequency, above)
            self._modes_cache.setdefault(modes.frequencies.size, modes)  # the same K and M as the damped model
            self._modal_plan_cache = plan
        return self._modal_plan_cache

    def _damping_ratio_of(self, rule) -> float:
        return float(rule) if is_real(rule) else rule.ratio(self._rule_span(rule))

    def _rule_span(self, rule) -> float | None:
        from trainbridge.damping import determinant_span

        if rule.span is not None:
            return rule.span
        if self._girder_layout is None:
            raise InputError(f"bridge {self.name!r}: the EN 1991-2 damping rule needs the span, which only a "
                             f"Bridge.girder knows; give EN1991_2Damping({rule.bridge_type!r}, span=L)")
        return determinant_span(*self._girder_layout)

    def damping_ratios(self, frequencies) -> np.ndarray:
        """The damping ratio the bridge's damping gives a mode of each of ``frequencies`` [Hz]
        (without the dashpots of springs): Rayleigh ζ = a_m/(2ω) + a_k ω/2; modal damping its ratio
        up to the cut-off and, above it, a_k ω/2 (``above_cutoff="stiffness"``) or 0."""
        omega = 2 * math.pi * np.asarray(frequencies, dtype=float)
        am, ak = self._rayleigh()
        zeta = am / (2 * np.maximum(omega, 1e-300)) + ak * omega / 2
        if self._damping is not None and self._damping[0] == "modal":
            plan = self._modal_plan()
            zeta = np.where(omega <= 2 * math.pi * plan.cutoff * (1 + 1e-6), plan.ratio, zeta)
        return zeta

    def damping_table(self, max_frequency: float | None = None) -> list["DampingRow"]:
        """The damping each mode actually gets, up to ``max_frequency`` [Hz] (default: the EN 1990 A2
        cut-off max(30 Hz, 1.5 f1, f3) of the vertical modes; the first 10 modes when it cannot be
        formed): rows (mode number from 1, frequency [Hz], mode kind, damping ratio). The ratio is
        φᵢᵀ C φᵢ / (2 ωᵢ) of the mass-normalised mode: the Rayleigh or modal value of
        :meth:`damping_ratios` plus the share of the springs' dashpots (exact for the first two; the
        diagonal, classical-damping part for dashpots)."""
        if max_frequency is not None and not (is_real(max_frequency) and math.isfinite(max_frequency)
                                              and max_frequency > 0):
            raise InputError(f"damping_table: max_frequency must be a positive frequency [Hz], got {max_frequency!r}")
        n_free = self.model.n_free
        if n_free < 2:
            return []
        dashpots = self.model.discrete_damping
        try:
            modes, cutoff = modes_to_cutoff(self.model, max_frequency, self, shapes=bool(dashpots.nnz))
            keep = modes.frequencies <= cutoff * (1 + 1e-6)
        except InputError:
            modes = self.modes(min(10, n_free - 1))
            keep = np.ones(modes.frequencies.size, dtype=bool)
        freqs = modes.frequencies[keep]
        zeta = self.damping_ratios(freqs)
        if dashpots.nnz:
            shapes = np.asarray(modes.shapes)[:, keep]
            zeta = zeta + np.einsum("ij,ij->j", shapes, dashpots @ shapes) / (4 * math.pi * np.maximum(freqs, 1e-300))
        kinds = np.asarray(modes.kinds)[keep]
        return [DampingRow(i + 1, float(f), str(k), float(z)) for i, (f, k, z) in enumerate(zip(freqs, kinds, zeta))]

    def describe_damping(self) -> str:
        """One line on the damping model, e.g. for ``trainbridge info`` and reports."""
        if self._damping is None:
            return ("no Rayleigh or modal damping; the dashpots (and an imported C) only"
                    if self.model.discrete_damping.nnz else "none (undamped)")
        kind = self._damping[0]
        if kind == "modal":
            plan = self._modal_plan()
            rule = plan.rule
            origin = (rule.describe(self._rule_span(rule)) + ": " if not is_real(rule) else "")
            above = ("stiffness-proportional above it (ζ f/f_c)" if plan.above_cutoff == "stiffness"
                     else "undamped above it")
            return (f"modal: {origin}ζ = {100 * plan.ratio:.3g} % in every mode up to {plan.cutoff:.4g} Hz "
                    f"({plan.frequencies.size} modes), {above}")
        am, ak = self._rayleigh()
        return f"Rayleigh: C = a_m M + a_k K, a_m = {am:.4g} 1/s, a_k = {ak:.4g} s"

    @property
    def rayleigh_coefficients(self) -> tuple[float, float]:
        """(a_m, a_k) in force."""
        return self._rayleigh()

    @property
    def n_dofs(self) -> int:
        """Number of free DOFs."""
        return self.model.n_free

    @property
    def total_mass(self) -> float:
        return self.model.total_mass

    def stiffness_matrix(self):
        """K over the free DOFs (scipy sparse)."""
        return self.model.stiffness

    def mass_matrix(self):
        """Consistent M over the free DOFs (scipy sparse)."""
        return self.model.mass

    def damping_matrix(self):
        """C over the free DOFs (scipy sparse): Rayleigh, dashpots and, with modal damping, its dense
        low-rank part (M Φ) diag(c) (M Φ)ᵀ added (n_free² entries: for small models and exports)."""
        c = self.model.damping
        if self.model.has_modal_damping:
            import scipy.sparse as sp

            scaled = (self.model.mass @ np.asarray(self.model.modal_damping_shapes)) * np.sqrt(
                np.asarray(self.model.modal_damping_coefficients))
            dense = scaled @ scaled.T
            c = sp.csc_matrix(c + 0.5 * (dense + dense.T))  # symmetric to the last bit (files keep one triangle)
        return c

    @property
    def node_labels(self) -> np.ndarray:
        """The node label of every node index: the other program's node numbers for a bridge from
        :meth:`from_matrices`, else the indices themselves."""
        if self._node_labels is not None:
            return self._node_labels.copy()
        return np.arange(self.n_nodes)

    def node_index(self, label: int) -> int:
        """The node index (as in ``record_nodes``, ``reaction_nodes``) of a node label."""
        labels = self.node_labels
        hit = np.flatnonzero(labels == label) if isinstance(label, (int, np.integer)) else []
        if len(hit) != 1:
            raise InputError(f"bridge {self.name!r}: node {label!r} is not a node label of the model")
        return int(hit[0])

    def equation_map(self) -> np.ndarray:
        """``(n_free, 2)`` int64: (node label, component 0..5 = ux..rz) of every free DOF, in the order of
        :meth:`stiffness_matrix`, :meth:`mass_matrix` and :meth:`damping_matrix`.

        With these, our own model exports as another program's equations:
        ``Bridge.from_matrices(b.stiffness_matrix(), b.mass_matrix(), b.damping_matrix(),
        dofs=b.equation_map(), nodes=..., node_labels=b.node_labels, ...)`` rebuilds it (fixed DOFs
        are absent from the equations, hence held at zero).
        """
        dof_map = np.asarray(self.model.dof_map)
        full = np.empty(self.model.n_free, dtype=np.int64)
        free = dof_map >= 0
        full[dof_map[free]] = np.flatnonzero(free)
        return np.column_stack([self.node_labels[full // 6], full % 6]).astype(np.int64)

    def free_dof(self, node: int, dof: str) -> int:
        """Free DOF number of a node's DOF, -1 if it is fixed."""
        self.check_node(node, "free_dof")
        return int(self.model.dof_map[6 * node + DOF_INDEX[dof]])

    def modes(self, n: int) -> Modes:
        """The ``n`` lowest natural modes (frequencies in Hz, type hints in ``kinds``)."""
        if not isinstance(n, (int, np.integer)) or n < 1:
            raise InputError(f"number of modes must be a positive integer, got {n!r}")
        if n >= self.model.n_free:
            raise InputError(f"number of modes must be < the number of free DOFs ({self.model.n_free}), got {n}")
        if n not in self._modes_cache:
            self._modes_cache[n] = modes_of(self.model, n)
        return self._modes_cache[n]

    def frequencies(self, n: int) -> np.ndarray:
        """The ``n`` lowest natural frequencies [Hz]."""
        return self.modes(n).frequencies

    # ------------------------------------------------------------------ time integration
    def integrator(self, dt: float, newmark: Newmark | None = None, solver: str = "cholmod"):
        """The factorised Newmark integrator for this (model, dt, parameters); cached."""
        newmark = newmark or Newmark()
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
            raise InputError(f"time step dt must be a positive number, got {dt!r}")
        key = (float(dt), newmark, solver)
        if key not in self._integrators:
            self._integrators[key] = _core.bridge.BridgeIntegrator(
                model=self.model, dt=float(dt), beta=newmark.beta, gamma=newmark.gamma, alpha=newmark.alpha,
                solver=solver)
        return self._integrators[key]

    def modal_integrator(self, dt: float, modes: "int | Modes", newmark: Newmark | None = None):
        """The modal-superposition integrator with the lowest ``modes`` (a count or a :class:`Modes`).

        Each mode gets the damping ratio that the bridge's damping gives it (:meth:`damping_ratios`:
        Rayleigh ζ = a_m/(2ω) + a_k ω/2, or the modal ratio), so a modal pass with every mode equals
        the FE pass.
        """
        newmark = newmark or Newmark()
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
            raise InputError(f"time step dt must be a positive number, got {dt!r}")
        selected = self.modes(int(modes)) if isinstance(modes, (int, np.integer)) else modes
        if not isinstance(selected, Modes):
            raise InputError(f"modes: expected a number of modes or a Modes object, got {modes!r}")
        key = ("modal", float(dt), newmark, id(selected))
        if key not in self._integrators:
            omega = 2 * math.pi * selected.frequencies
            zeta = rayleigh_modal_damping(self, selected.frequencies)
            self._integrators[key] = (selected, _core.bridge.ModalBridgeIntegrator(
                model=self.model, omega_squared=omega**2, shapes=np.asfortranarray(selected.shapes),
                damping_ratio=zeta, dt=float(dt), beta=newmark.beta, gamma=newmark.gamma, alpha=newmark.alpha))
        return self._integrators[key][1]

    def check_time_step(self, dt: float, max_frequency: float | None = None) -> None:
        """Warn if ``dt`` cannot resolve the modes up to ``max_frequency``.

        By default the EN 1990 A2 (A2.4.4.2.1) cut-off max(30 Hz, 1.5 f1, f3) is used. Average
        acceleration lengthens a period T by about (2π dt/T)²/12; 20 steps per period keep that
        below 1 %.
        """
        if max_frequency is None:
            f = self.frequencies(min(3, self.model.n_free - 1))
            max_frequency = max(30.0, 1.5 * f[0], f[-1])
        if dt > 1.0 / (20.0 * max_frequency):
            warnings.warn(f"time step {dt:g} s resolves frequencies only up to {1 / (20 * dt):.3g} Hz with 20 "
                          f"steps per period; the retained modes reach {max_frequency:.3g} Hz "
                          f"(use dt <= {1 / (20 * max_frequency):.3g} s)", TrainbridgeWarning, stacklevel=2)

    def run_moving_loads(self, dt: float, position, forces, speed=None, acceleration=None, track_line=0,
                         record_nodes: Sequence[int] = (), record_velocity: bool = False,
                         reaction_nodes: Sequence[int] = (), newmark: Newmark | None = None,
                         solver: str = "cholmod", check_dt: bool = True, modes: "int | Modes | None" = None,
                         contact_mass=None, longitudinal=None) -> BridgeResponse:
        """One bridge pass from rest under moving wheelset loads.

        ``position`` (n_samples, n_contacts): track abscissa of every contact at t_n = n dt;
        ``forces`` (n_samples, n_contacts, 4): P_left, P_right, H_left, H_right (conventions.md);
        ``speed``/``acceleration``: ds/dt, d²s/dt² (default: from ``position`` by differences, exact
        for constant speed). Returns deck motion at every contact and the requested node histories
        and support reactions.

        ``modes``: integrate by modal superposition of the lowest modes (a count or a
        :class:`Modes`) instead of the FE system. ``contact_mass`` (n_contacts, 4, 3), modal path
        only: per contact the change of its wheel forces (P_left, P_right, H_left, H_right) per unit
        deck acceleration (z̈, θ̈, ÿ) — inertia that moves with the deck, such as the wheelsets'
        (:func:`trainbridge.coupled.train_contact_mass`) — added to ``forces`` implicitly with its
        convective terms (the ISI moving-mass option); the FE path takes the same argument in
        :func:`trainbridge.coupled.run_bridge_with_moving_masses`.

        ``longitudinal`` (n_samples, n_contacts) or None: the longitudinal force of every contact on
        the rails along +s [N] (traction or braking), applied at the rail head: the track line's
        ``height`` above the beam axis and its ``eccentricity`` make it an axial force with the
        moments about the section's axes (docs/variable-speed.md).
        """
        from trainbridge.motion import longitudinal_input

        position, forces, speed, acceleration, lines = contact_inputs(dt, position, forces, speed, acceleration,
                                                                      track_line)
        ns, nc = position.shape
        longitudinal = longitudinal_input(longitudinal, (ns, nc))
        if check_dt:
            self.check_time_step(dt)
        kwargs = dict(track_line=lines, position=position, speed=speed, acceleration=acceleration, forces=forces,
                      record_nodes=[int(n) for n in record_nodes], record_velocity=record_velocity,
                      reaction_nodes=[int(n) for n in reaction_nodes], longitudinal=longitudinal)
        if modes is not None:
            channel_mass = None
            if contact_mass is not None:
                b0 = np.array([self._track_lines[int(k)].half_gauge for k in lines])
                channel_mass = contact_channel_mass(contact_mass, b0)
            out = self.modal_integrator(dt, modes, newmark).run_pass(moving_masses=channel_mass, **kwargs)
        else:
            if contact_mass is not None:
                raise InputError("contact_mass needs the modal path here (give modes=...); for the FE bridge use "
                                 "trainbridge.coupled.run_bridge_with_moving_masses")
            out = self.integrator(dt, newmark, solver).run_pass(**kwargs)
        rec = bool(record_nodes)
        return BridgeResponse(
            time=np.arange(ns) * dt, contact_motion=out["contact_motion"], record_nodes=list(record_nodes),
            node_displacement=out["node_displacement"] if rec else None,
            node_velocity=out.get("node_velocity") if rec else None,
            node_acceleration=out["node_acceleration"] if rec else None,
            reaction_nodes=list(reaction_nodes), reactions=out["reactions"] if reaction_nodes else None)

    def run_static_loads(self, position, forces, track_line=0, record_nodes: Sequence[int] = ()) -> np.ndarray:
        """Quasi-static pass: the record nodes' displacements under wheel forces held still at each
        row of positions, ``K u = f(x)`` with no inertia or damping.

        ``position`` (n_samples, n_wheelsets): track abscissa of every wheelset per sample;
        ``forces`` (n_wheelsets, 4), or (n_samples, n_wheelsets, 4): P_left, P_right, H_left, H_right
        [N] (conventions.md); ``track_line`` one index or one per wheelset. Returns
        ``(n_samples, n_record, 6)`` displacements (ux..rz) of ``record_nodes``; zero rows where no
        wheel is on the bridge.

        The loads are distributed onto the nodes exactly as in a dynamic pass, and K is factorised
        once; of two exact ways (reciprocity: 6·n_record solves; direct: one solve per loaded
        sample) the cheaper is taken by operation count (:mod:`trainbridge._bridge_static`).

        A 10⁴-DOF model, 5000 positions × 8 wheelsets: 0.4 s with 60 record nodes, about 3 s with
        every one of its 1683 deck nodes recorded.
        """
        position, forces = checked_static_loads(position, forces)
        record = [int(n) for n in record_nodes]
        for n in record:
            self.check_node(n, "run_static_loads record node")
        return static_displacements(self.model, self._stiffness_solver, position, forces, track_line, record)

    def _stiffness_solver(self):
        key = ("static",)
        if key not in self._integrators:  # cleared with the other factors when the model changes
            self._integrators[key] = _core.bridge.StiffnessSolver(model=self.model)
        return self._integrators[key]

    def run_moving_forces(self, axle_loads, axle_offsets, speed: float, dt: float, duration: float | None = None,
                          start: float | None = None, track_line: int = 0, eccentric_split: float = 0.5,
                          **kwargs) -> BridgeResponse:
        """Constant vertical axle loads [N] at fixed offsets behind the first axle, at constant speed.

        The first axle starts at abscissa ``start`` (default: the track line's beginning) and the run
        lasts until the last axle has left plus nothing (``duration`` overrides). Each axle load is
        shared between the rails as ``eccentric_split`` (left share).
        """
        loads = np.atleast_1d(np.asarray(axle_loads, dtype=float))
        offsets = np.atleast_1d(np.asarray(axle_offsets, dtype=float))
        if loads.shape != offsets.shape:
            raise InputError(f"axle_loads and axle_offsets: expected equal lengths, got {loads.shape} and "
                             f"{offsets.shape}")
        if not (np.all(np.isfinite(loads)) and np.all(np.isfinite(offsets))):
            raise InputError(f"axle_loads and axle_offsets: expected finite values, got {loads.tolist()} and "
                             f"{offsets.tolist()}"[:400])
        if not (math.isfinite(speed) and speed > 0):
            raise InputError(f"speed must be > 0 m/s, got {speed}")
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
            raise InputError(f"time step dt must be a positive number, got {dt!r}")
        s0, s1 = self.model.track_line_extent(track_line)
        start = s0 if start is None else start
        if not math.isfinite(start):
            raise InputError(f"start: expected a finite track abscissa [m], got {start!r}")
        if duration is None:
            duration = (s1 - start + offsets.max()) / speed
        if not (math.isfinite(duration) and duration >= 0):
            raise InputError(f"duration: expected a finite time >= 0 [s], got {duration!r}")
        ns = int(math.floor(duration / dt + 1e-9)) + 1
        t = np.arange(ns) * dt
        position = start + speed * t[:, None] - offsets[None, :]
        forces = np.zeros((ns, len(loads), 4))
        forces[:, :, 0] = eccentric_split * loads
        forces[:, :, 1] = (1.0 - eccentric_split) * loads
        return self.run_moving_loads(dt, position, forces, speed=np.full_like(position, speed),
                                     track_line=track_line, **kwargs)

    # ------------------------------------------------------------------ generator
    @classmethod
    def from_matrices(cls, K, M, C=None, *, dofs, nodes, track_lines: Sequence[TrackLine], node_labels=None,
                      fixed: Iterable[tuple[int, int]] = (), damping=None, name: str = "imported") -> "Bridge":
        """A bridge from the global matrices of another FE program.

        - ``K``, ``M``, ``C`` (optional): square scipy.sparse matrices or arrays over the other
          program's ``n_eq`` equations; ``dofs`` ``(n_eq, 2)`` int: (node label, component 0..5 =
          ux..rz, global axes) of each equation; ``nodes`` ``(n, 3)`` coordinates [m] and
          ``node_labels`` ``(n,)`` their labels (default 0..n-1).
        - DOFs no equation names are absent: held at zero. ``fixed``: (label, component) pairs of
          equations to eliminate as supports (their reactions are available); constraints kept in
          the matrices (penalty springs, unit rows) need nothing.
        - ``track_lines``: :class:`TrackLine` objects with nodes by label (consecutive track nodes are
          joined by deck segments, geometry only); ``interpolation="linear"`` for decks without
          rotational DOFs.
        - ``damping``: None (``C`` as given, or undamped), a ratio (that ratio in every mode up to
          the EN cut-off, :meth:`set_modal_damping`), ``"rayleigh:ζ"`` (Rayleigh at the first two
          vertical modes), ``"en1991-2:<type>"`` (with its span: an
          :class:`~trainbridge.damping.EN1991_2Damping` with ``span=``), two (frequency [Hz], ratio)
          pairs, or ``{"mass_coefficient": a_m, "stiffness_coefficient": a_k}``; with both ``C`` and a
          rule, ``C`` is added to the rule's damping (docs/damping.md).

        Every problem is an InputError naming the matrix, row/column and value: shapes vs ``dofs``,
        repeated or unknown (node, component), non-finite or asymmetric entries (beyond 1e-9 of the
        largest), no mass on a deck DOF the wheels load, a stiffness that is not positive definite
        on the free DOFs (a mechanism, named by node label). The bridge then works as any other
        (modes, passes, static loads, simulate, the coupled solver); the builder methods refuse to
        change it. Node indices (``record_nodes``) follow ``nodes``; :attr:`node_labels` and
        :meth:`node_index` translate.
        """
        from trainbridge.bridge_import import bridge_from_matrices

        return bridge_from_matrices(cls, K, M, C, dofs=dofs, nodes=nodes, track_lines=track_lines,
                                    node_labels=node_labels, fixed=fixed, damping=damping, name=name)

    @classmethod
    def girder(cls, spans: Sequence[float], elements_per_span: int = 20, section: Section | None = None,
               continuous: bool = False, bearing_stiffness: dict | None = None,
               pier_stiffness: dict | None = None, track_eccentricity: float = 0.0, track_height: float = 0.0,
               half_gauge: float = 0.75, damping: tuple | float | None = None, name: str = "girder",
               x0: float = 0.0) -> "Bridge":
        """A straight girder along +X: a chain of simply supported spans or one continuous girder.

        - ``spans``: span lengths [m]; ``elements_per_span`` beam elements each.
        - Simply supported (default): every span has its own end nodes; a fixed (pinned) bearing at
          its start and a longitudinally free (roller) bearing at its end; twist (rx) and lateral
          motion are restrained at both bearings (fork supports).
        - ``continuous=True``: one girder over all supports; the first support is pinned, the others
          are rollers.
        - ``bearing_stiffness``: e.g. ``{"uz": 2e9, "uy": 1e9}`` replaces the rigid vertical / lateral
          restraint by springs (and ``"ux"`` the longitudinal one of fixed bearings).
        - ``pier_stiffness``: e.g. ``{"ux": 1e8, "uy": 1e8, "uz": 1e10}``: interior supports stand on a
          pier-top node that is sprung to ground; bearings then join the girder to the pier top
          (with ``bearing_stiffness``, or a default of 1e10 N/m where none is given).
        - One track line along the whole girder at ``track_eccentricity`` (+ left) and
          ``track_height`` above the axis.
        - ``damping``: a ratio ζ: ζ in every mode up to the EN cut-off (:meth:`set_modal_damping`);
          ``"en1991-2:<type>"`` (``+additional``) or an :class:`~trainbridge.damping.EN1991_2Damping`:
          the EN 1991-2 ratio at this girder's span, in every mode up to the cut-off;
          ``"rayleigh:ζ"``: Rayleigh damping with ζ at the first two vertical modes (what a bare ratio
          meant before); two (frequency, ratio) pairs: Rayleigh damping through them
          (:func:`trainbridge.damping.parse_damping`).
        - ``section``: one :class:`Section` for every element. Give its torsional mass inertia
          ``polar_inertia`` (and ``added_polar_inertia`` for ballast and track): when absent it is
          derived as ``rho·(Iy + Iz)`` and the girder warns with the value (see :class:`Section`).

        A value that is not a number, not finite or not positive where a length or a stiffness
        must be is an :class:`~trainbridge.InputError` naming the parameter and the value.
        """
        bridge, bridge._girder_layout = build_girder(
            cls, spans, elements_per_span, section, continuous, bearing_stiffness, pier_stiffness,
            track_eccentricity, track_height, half_gauge, name, x0)
        if damping is not None:
            from trainbridge.damping import parse_damping

            parse_damping(damping, "girder damping").apply(bridge)
        return bridge

    def __repr__(self) -> str:
        return (f"Bridge({self.name!r}, nodes={self.n_nodes}, elements={self.n_elements}, "
                f"track_lines={len(self._track_lines)})")

    # ------------------------------------------------------------------ deck description
    @property
    def track_lines(self) -> tuple[TrackLine, ...]:
        """The track lines, by index (``add_track_line`` returns the index)."""
        return tuple(self._track_lines)

    @property
    def node_coordinates(self) -> np.ndarray:
        """(n_nodes, 3) global node coordinates x, y, z [m], read-only."""
        xyz = self._coordinates().copy()
        xyz.setflags(write=False)
        return xyz

    @property
    def element_nodes(self) -> np.ndarray:
        """(n_elements, 2) node indices of each beam element's ends (i, j), read-only."""
        ends = np.concatenate(self._elements)[:, :2].astype(np.int64) if self._elements else np.zeros((0, 2), np.int64)
        ends.setflags(write=False)
        return ends

    # ------------------------------------------------------------------ what the model holds (read-only)
    @property
    def sections(self) -> tuple[Section, ...]:
        """The sections of the beam elements, in the order first used (:attr:`element_sections`)."""
        return tuple(self._sections)

    @property
    def element_sections(self) -> np.ndarray:
        """(n_elements,) index into :attr:`sections` of each beam element (-1: a deck segment of a
        bridge from :meth:`from_matrices`, geometry only), read-only."""
        index = (np.concatenate(self._elements)[:, 2].astype(np.int64) if self._elements
                 else np.zeros(0, np.int64))
        index.setflags(write=False)
        return index

    @property
    def element_up(self) -> np.ndarray:
        """(n_elements, 3) the ``up`` vector given for each element (zeros: global Z), read-only."""
        up = np.concatenate(self._element_up) if self._element_up else np.zeros((0, 3))
        up.setflags(write=False)
        return up

    @property
    def fixed_dofs(self) -> np.ndarray:
        """(k, 2) int64 (node index, component 0..5 = ux..rz) of every fixed DOF, sorted, read-only."""
        fixed = np.array(sorted(self._fixed), dtype=np.int64).reshape(-1, 2)
        fixed.setflags(write=False)
        return fixed

    @property
    def springs(self) -> tuple[Spring, ...]:
        """The spring-dashpots of :meth:`add_spring`, by index (copies)."""
        return tuple(Spring(i, j, k.copy(), c.copy(), name) for i, j, k, c, name in self._springs)

    @property
    def point_masses(self) -> tuple[PointMass, ...]:
        """The lumped masses of :meth:`add_mass` (copies)."""
        return tuple(PointMass(node, m, ri.copy()) for node, m, ri in self._masses)

    @property
    def is_imported(self) -> bool:
        """True for a bridge from :meth:`from_matrices` (its structure is the imported matrices:
        no beam elements of its own)."""
        return self._imported is not None

    def deck_description(self, spans=None, n_modes: int = 6, track_type: str | None = None,
                         rail_spacing: float | None = None, span_frequencies: bool | None = None):
        """The :class:`trainbridge.deck.DeckDescription` the indices read: spans along the track
        abscissa (``spans`` [[s_start, s_end], ...] as given, or derived from the vertical supports
        along the track lines — ``uz`` fixed, sprung to ground or on a bearing to a node off the
        track — and the joints between decks), the deck nodes with their coordinates, track
        offsets and spans, the lowest ``n_modes`` modes (more, up to the third vertical frequency
        of the EN 1990 A2 cut-off), each simply supported span's own vertical frequencies
        (``span_frequencies``: True, False, or None for a chain of separate decks), ``n_dofs``,
        ``total_mass`` and the scenario facts ``track_type`` and ``rail_spacing`` [m]."""
        from trainbridge.deck import describe_frame_bridge

        uz = DOF_INDEX["uz"]
        grounded = {node for node, dof in self._fixed if dof == uz}
        grounded |= {i for i, j, k, _, _ in self._springs if j < 0 and k[uz] > 0}
        links = [(i, j) for i, j, k, _, _ in self._springs if j >= 0 and k[uz] > 0]
        elements = np.concatenate(self._elements)[:, :2] if self._elements else np.zeros((0, 2), dtype=int)
        return describe_frame_bridge(self, vertical_supports=sorted(grounded), vertical_links=links,
                                     elements=elements, spans=spans, n_modes=n_modes, track_type=track_type,
                                     rail_spacing=rail_spacing, span_frequencies=span_frequencies)


__all__ = ["Bridge", "BridgeResponse", "DOF_NAMES", "Modes", "Newmark", "Section", "TrackLine",
           "rayleigh_coefficients"]


def rayleigh_modal_damping(bridge: Bridge, frequencies) -> np.ndarray:
    """The damping ratio that ``bridge``'s damping gives each mode of ``frequencies`` [Hz]
    (:meth:`Bridge.damping_ratios`: Rayleigh zeta = a_m/(2 omega) + a_k omega/2, or the modal
    ratio), so a modal pass with every mode equals the FE pass. The name is kept from when Rayleigh
    was the only damping."""
    return bridge.damping_ratios(frequencies)
