"""Load effects: bending moments, shear forces, torsional moments and support reactions per time step.

Every value is taken from **element end forces**: for the beam element at a section,

    F_e(t) = K_e u_e(t) + C_e u̇_e(t) + M_e ü_e(t) − f_e(t)

with the element's own stiffness, damping and consistent mass (assembled by the same C++ code as
the bridge) on the recorded nodal states of its two nodes, minus the element's share ``f_e`` of the
wheel loads lying on it (distributed onto its nodes exactly as in the pass: the transpose of the
deck interpolation). For a Hermite beam element the end forces so obtained are the exact internal
forces at its ends; the curvature of the interpolated deflection is not used.

Sections (``docs/conventions.md``, "Load effects", has the signs):

- a number ``x`` [m]: the section at track abscissa ``x`` of track line 1 (index 0), **snapped to the
  nearest node** of the line; the cut is taken just beyond that node in the direction of travel
  (the element that starts at the node; at the line's last node, the element that ends there);
- a dict ``{"x": ..., "track_line": k, "label": "..."}`` (``track_line`` 0-based as in the API);
- a preset name: ``"midspans"`` (the node nearest the middle of every span), ``"supports"`` (every
  intermediate support, as a section), ``"reactions"`` (the reaction of every support node) or
  ``"abutments"`` (the reactions of the first and last supports).

A support is a node of the track line with a fixed DOF or a spring (bearing); its reaction is the
force the support exerts on the deck node, ``R = Σ_e F_e + m ü`` over the elements at the node and
its point masses (the nodal equilibrium), in the global frame.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from trainbridge import _core
from trainbridge._bridge_types import core_section
from trainbridge.errors import InputError

COMPONENTS = ("bending_moment", "shear_force", "torsional_moment")
UNITS = {"bending_moment": "N m", "shear_force": "N", "torsional_moment": "N m", "axial_force": "N"}
#: the fourth component of a run that carried longitudinal forces (traction or braking): local Fx on
#: the part beyond the cut (+ compression), at a support the reaction's Fx (+ in +X)
AXIAL = "axial_force"
PRESETS = ("midspans", "supports", "reactions", "abutments")
KINDS = ("section", "support")


@dataclass
class LoadEffects:
    """Load-effect histories at chosen sections and supports.

    ``sections``: one dict per column: ``label``, ``x`` [m] (track abscissa of the node), ``node``
    (node index), ``element`` (the element whose end forces give it), ``kind`` ("section" or
    "support"), ``track_line`` (0-based). ``values`` (n_samples, n_sections, 3): for a section
    (bending moment [N m], shear force [N], torsional moment [N m]) in the element's local axes; for a
    support the reaction's (moment about global Y [N m], vertical force along global Z [N] (+ up: the
    bearing pushes the deck up), moment about global X [N m]). ``static_values`` (same shape, or
    None): the same effects of the static wheel loads at the same positions (the quasi-static pass:
    no inertia, no damping), for the dynamic enhancement.
    """

    sections: list[dict]
    values: np.ndarray
    static_values: np.ndarray | None = None
    components: tuple[str, ...] = COMPONENTS
    units: dict = field(default_factory=lambda: dict(UNITS))

    @property
    def labels(self) -> list[str]:
        return [s["label"] for s in self.sections]

    def effect(self, label: str, component: str) -> np.ndarray:
        """The history (n_samples,) of one component at the section called ``label``."""
        labels = self.labels
        if label not in labels:
            raise InputError(f"load effects: no section {label!r}; expected one of {labels}")
        if component not in self.components:
            raise InputError(f"load effects: unknown component {component!r}; expected one of {self.components}")
        return self.values[:, labels.index(label), self.components.index(component)]

    def peaks(self, static: bool = False) -> np.ndarray:
        """max |value| over time, (n_sections, n_components), of the dynamic (or static) histories."""
        values = self.static_values if static else self.values
        if values is None:
            raise InputError("load effects: no static (quasi-static) histories were computed")
        if values.shape[0] == 0:
            return np.zeros(values.shape[1:])
        return np.max(np.abs(values), axis=0)

    def dynamic_enhancement(self, rel_floor: float = 1e-9) -> np.ndarray:
        """φ'_dyn = max|dynamic| / max|static| − 1 per (section, component) (EN 1991-2 6.4.6.5(3)).

        NaN where the static effect is zero (below ``rel_floor`` times the largest static peak of the
        same component), e.g. the moment at a pinned support or the torsion of a centred track."""
        dyn, sta = self.peaks(), self.peaks(static=True)
        floor = rel_floor * np.max(sta, axis=0, keepdims=True, initial=0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where((sta > floor) & (sta > 0), dyn / sta - 1.0, np.nan)


# ------------------------------------------------------------------------------ sections
def _line_abscissae(bridge, line: int) -> tuple[list[int], np.ndarray]:
    tl = bridge.track_lines[line]
    nodes = list(tl.nodes)
    xyz = bridge.node_coordinates[nodes]
    steps = np.linalg.norm(np.diff(xyz, axis=0), axis=1)
    return nodes, tl.start_abscissa + np.concatenate([[0.0], np.cumsum(steps)])


def _element_table(bridge) -> tuple[np.ndarray, dict]:
    if bridge.is_imported or bridge.n_elements == 0:
        raise InputError(f"load effects: bridge {bridge.name!r} has no beam elements of its own (a model from "
                         f"Bridge.from_matrices); section forces need the element matrices")
    elements = _elements(bridge)
    pairs = {}
    for e, (i, j, _sec) in enumerate(elements):
        pairs.setdefault((int(i), int(j)), e)
    return elements, pairs


def _elements(bridge) -> np.ndarray:
    """(n_elements, 3) int: the end nodes i, j and the section index of each beam element."""
    return np.column_stack([bridge.element_nodes, bridge.element_sections])


def _supports(bridge) -> set[int]:
    nodes = {int(n) for n, _c in bridge.fixed_dofs}
    for i, j, *_rest in bridge.springs:
        nodes.add(int(i))
        if j >= 0:
            nodes.add(int(j))
    return nodes


def _check_line(bridge, line, what: str) -> int:
    n = len(bridge.track_lines)
    if isinstance(line, bool) or not isinstance(line, (int, np.integer)) or not 0 <= line < n:
        raise InputError(f"{what}: track_line must be an integer in [0, {n}), got {line!r}")
    return int(line)


class _Resolver:
    def __init__(self, bridge):
        self.bridge = bridge
        self.elements, self.pairs = _element_table(bridge)
        self.supports = _supports(bridge)

    def support_abscissae(self, line: int):
        """(abscissa, [support nodes there]) along the line, in order, coincident nodes grouped."""
        nodes, s = _line_abscissae(self.bridge, line)
        groups: list[tuple[float, list[int]]] = []
        for n, x in zip(nodes, s):
            if n in self.supports:
                if groups and abs(groups[-1][0] - x) <= 1e-9 * max(1.0, abs(x)):
                    groups[-1][1].append(n)
                else:
                    groups.append((float(x), [n]))
        return groups

    def cut(self, line: int, k: int) -> tuple[int, int, int]:
        """(element, end 0|1 of the element at the node, sign) for the cut just beyond chain node k."""
        nodes, _s = _line_abscissae(self.bridge, line)
        n = nodes[k]
        if k + 1 < len(nodes):
            nxt = nodes[k + 1]
            if (n, nxt) in self.pairs:
                return self.pairs[(n, nxt)], 0, +1
            if (nxt, n) in self.pairs:
                return self.pairs[(nxt, n)], 1, +1
        if k > 0:
            prv = nodes[k - 1]
            if (prv, n) in self.pairs:
                return self.pairs[(prv, n)], 1, -1
            if (n, prv) in self.pairs:
                return self.pairs[(n, prv)], 0, -1
        raise InputError(f"load effects: node {n} of track line {line + 1} joins no beam element along the line")

    def section(self, x: float, line: int, label: str | None) -> dict:
        nodes, s = _line_abscissae(self.bridge, line)
        if not (s[0] - 1e-9 <= x <= s[-1] + 1e-9):
            raise InputError(f"load effects: section x = {x:g} m lies outside track line {line + 1} "
                             f"[{s[0]:g}, {s[-1]:g}] m")
        k = int(np.argmin(np.abs(s - x)))
        e, end, sign = self.cut(line, k)
        return {"label": label or f"x = {s[k]:g} m", "x": float(s[k]), "node": int(nodes[k]), "element": int(e),
                "end": end, "sign": sign, "kind": "section", "track_line": line}

    def reaction(self, node: int, x: float, line: int, label: str) -> dict:
        return {"label": label, "x": float(x), "node": int(node), "element": -1, "end": -1, "sign": 1,
                "kind": "support", "track_line": line}

    def preset(self, name: str, line: int) -> list[dict]:
        groups = self.support_abscissae(line)
        if name in ("midspans", "supports") and len(groups) < 2:
            raise InputError(f"load effects: preset {name!r} needs at least two supports along track line "
                             f"{line + 1}; found {len(groups)}")
        if name == "midspans":
            return [self.section(0.5 * (a[0] + b[0]), line, f"span {k + 1} midspan")
                    for k, (a, b) in enumerate(zip(groups[:-1], groups[1:]))]
        if name == "supports":
            out = []
            for k, (x, _nodes) in enumerate(groups[1:-1]):
                out.append(self.section(x, line, f"support {k + 2}"))
            return out
        chosen = groups if name == "reactions" else ([groups[0], groups[-1]] if len(groups) > 1 else groups)
        out = []
        for x, nodes in chosen:
            k = [g[0] for g in groups].index(x) + 1
            for n in nodes:
                suffix = f", node {n}" if len(nodes) > 1 else ""
                out.append(self.reaction(n, x, line, f"support {k} reaction{suffix}"))
        return out


def resolve_sections(bridge, sections) -> list[dict]:
    """The section dicts (see :class:`LoadEffects`) of a ``sections=`` specification (module docstring)."""
    if sections is None:
        return []
    if isinstance(sections, (str, int, float, dict)) and not isinstance(sections, bool):
        sections = [sections]
    try:
        items = list(sections)
    except TypeError:
        raise InputError(f"sections: expected a list of abscissae [m], dicts or preset names {PRESETS}, "
                         f"got {sections!r}") from None
    resolver = _Resolver(bridge)
    out: list[dict] = []
    for n, item in enumerate(items, start=1):
        where = f"sections entry {n}"
        if isinstance(item, str):
            if item not in PRESETS:
                raise InputError(f"{where}: unknown preset {item!r}; expected one of {', '.join(PRESETS)}")
            out.extend(resolver.preset(item, 0))
        elif isinstance(item, dict):
            unknown = set(item) - {"x", "track_line", "label", "preset"}
            if unknown:
                raise InputError(f"{where}: unknown keys {sorted(unknown)}; expected x, track_line, label, preset")
            line = _check_line(bridge, item.get("track_line", 0), where)
            if "preset" in item:
                if item["preset"] not in PRESETS:
                    raise InputError(f"{where}: unknown preset {item['preset']!r}; expected one of {PRESETS}")
                out.extend(resolver.preset(item["preset"], line))
                continue
            x = item.get("x")
            if isinstance(x, bool) or not isinstance(x, (int, float, np.integer, np.floating)) or not math.isfinite(x):
                raise InputError(f"{where}: x must be a finite track abscissa [m], got {x!r}")
            label = item.get("label")
            if label is not None and not isinstance(label, str):
                raise InputError(f"{where}: label must be a string, got {label!r}")
            out.append(resolver.section(float(x), line, label))
        elif isinstance(item, (int, float, np.integer, np.floating)) and not isinstance(item, bool) \
                and math.isfinite(item):
            out.append(resolver.section(float(item), 0, None))
        else:
            raise InputError(f"{where}: expected an abscissa [m], a dict or a preset name {PRESETS}, got {item!r}")
    labels = [s["label"] for s in out]
    seen = set()
    for k, s in enumerate(out):  # the same node asked twice under one label: keep both, tell them apart
        if labels.count(s["label"]) > 1 and s["label"] in seen:
            s["label"] = f"{s['label']} ({k + 1})"
        seen.add(s["label"])
    return out


def needed_nodes(bridge, sections: list[dict]) -> list[int]:
    """Every node whose states the load effects of ``sections`` read (record them in the pass)."""
    elements = _elements(bridge)
    nodes: set[int] = set()
    for s in sections:
        if s["kind"] == "section":
            nodes.update(int(n) for n in elements[s["element"], :2])
        else:
            for e in _elements_at(elements, s["node"]):
                nodes.update(int(n) for n in elements[e, :2])
    return sorted(nodes)


def _elements_at(elements: np.ndarray, node: int) -> np.ndarray:
    return np.flatnonzero((elements[:, 0] == node) | (elements[:, 1] == node))


# ------------------------------------------------------------------------------ element matrices
class _Element:
    """One beam element as its own C++ model (its 12 DOFs all free, global frame), for K_e, M_e, and the
    share f_e of the wheel loads on it, distributed exactly as in a pass."""

    def __init__(self, bridge, e: int):
        elements = _elements(bridge)
        ups = bridge.element_up
        i, j, sec = (int(v) for v in elements[e])
        self.nodes = (i, j)
        xyz = bridge.node_coordinates[[i, j]]
        lines, self.line_map, self.extent = [], {}, {}
        for k, tl in enumerate(bridge.track_lines):
            chain, s = _line_abscissae(bridge, k)
            for a in range(len(chain) - 1):
                if {chain[a], chain[a + 1]} == {i, j}:
                    spec = _core.bridge.TrackLineSpec()
                    spec.nodes = [0, 1] if chain[a] == i else [1, 0]
                    spec.start_abscissa = float(s[a])
                    spec.eccentricity, spec.height, spec.half_gauge = tl.eccentricity, tl.height, tl.half_gauge
                    spec.interpolation, spec.name = tl.interpolation, tl.name
                    self.line_map[k] = len(lines)
                    self.extent[k] = (float(s[a]), float(s[a + 1]))
                    lines.append(spec)
                    break
        if not lines:  # the model needs a track line; one that no wheel uses
            spec = _core.bridge.TrackLineSpec()
            spec.nodes, spec.start_abscissa = [0, 1], 0.0
            lines.append(spec)
        self.model = _core.bridge.BridgeModel(
            nodes=np.ascontiguousarray(xyz), sections=[core_section(bridge.sections[sec])],
            elements=np.array([[0, 1, 0]], dtype=np.int32), element_up=np.ascontiguousarray(ups[[e]]),
            springs=[], masses=[], fixed=np.zeros((0, 2), dtype=np.int32), track_lines=lines,
            rayleigh_mass=0.0, rayleigh_stiffness=0.0, lumped_mass=bridge.lumped_mass, imported_stiffness=None,
            imported_mass=None, imported_damping=None, node_labels=None)
        self.K = np.asarray(self.model.stiffness.toarray())
        self.M = np.asarray(self.model.mass.toarray())
        self.rotation = _local_axes(xyz, ups[e])

    def loads(self, position: np.ndarray, forces: np.ndarray, lines: np.ndarray, longitudinal=None) -> np.ndarray:
        """f_e (n_samples, 12): the element's share of the wheel loads (and of the longitudinal forces
        (n_samples, n_wheelsets) or None), wheels on [s_start, s_end)."""
        ns, nw = position.shape
        out = np.zeros((ns, 12))
        if not self.extent:
            return out
        mini_line = np.zeros(nw, dtype=np.int32)
        on = np.zeros((ns, nw), dtype=bool)
        for k, (a, b) in self.extent.items():
            mine = lines == k
            mini_line[mine] = self.line_map[k]
            lo, hi = min(a, b), max(a, b)
            on |= mine[None, :] & (position >= lo) & (position < hi)
        if not on.any():
            return out
        masked = np.where(on[:, :, None], forces, 0.0)
        along = None if longitudinal is None else np.ascontiguousarray(np.where(on, longitudinal, 0.0))
        dofs, samples, values = _core.bridge.contact_load_triplets(
            model=self.model, track_line=mini_line, position=np.ascontiguousarray(position),
            forces=np.ascontiguousarray(masked), longitudinal=along)
        np.add.at(out, (np.asarray(samples), np.asarray(dofs)), np.asarray(values))
        return out


def _local_axes(xyz: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Rows (x, y, z) of the element frame (docs/conventions.md: z the up vector's part normal to x)."""
    ex = xyz[1] - xyz[0]
    ex = ex / np.linalg.norm(ex)
    up = np.asarray(up, dtype=float)
    if not np.any(up):
        up = np.array([0.0, 0.0, 1.0]) if abs(ex[2]) < 0.999999 else np.array([0.0, 1.0, 0.0])
    ez = up - (up @ ex) * ex
    ez = ez / np.linalg.norm(ez)
    return np.vstack([ex, np.cross(ez, ex), ez])


# ------------------------------------------------------------------------------ evaluation
def compute(bridge, sections: list[dict], *, nodes, displacement, velocity=None, acceleration=None,
            position=None, forces=None, track_line=0, rayleigh=None, longitudinal=None,
            axial: bool = False) -> np.ndarray:
    """Load effects (n_samples, n_sections, 3) from nodal states.

    ``nodes``: the node indices of the histories ``displacement``/``velocity``/``acceleration``
    (n_samples, len(nodes), 6) (fixed DOFs zero); None for velocity/acceleration leaves damping /
    inertia out (a static state). ``position`` (n_samples, n_wheelsets), ``forces`` (n_samples,
    n_wheelsets, 4) or (n_wheelsets, 4) and ``track_line`` (one or per wheelset): the wheel loads whose
    share on an element is subtracted. ``rayleigh`` (a_m, a_k): the element damping C_e = a_m M_e +
    a_k K_e (default: the bridge's Rayleigh coefficients). ``longitudinal`` (n_samples, n_wheelsets):
    the longitudinal forces on the rails, their share subtracted too; ``axial``: a fourth component,
    :data:`AXIAL` (local Fx on the part beyond the cut, + compression; at a support the reaction Fx).
    """
    u = np.asarray(displacement, dtype=float)
    ns = u.shape[0]
    column = {int(n): k for k, n in enumerate(nodes)}
    a_m, a_k = bridge.rayleigh_coefficients if rayleigh is None else rayleigh
    if position is not None:
        position = np.asarray(position, dtype=float)
        forces = np.asarray(forces, dtype=float)
        if forces.ndim == 2:
            forces = np.broadcast_to(forces, (ns,) + forces.shape)
        lines = np.broadcast_to(np.asarray(track_line, dtype=np.int32), (position.shape[1],))
    elements = _elements(bridge)
    cache: dict[int, tuple[_Element, np.ndarray]] = {}

    def states(e: int) -> tuple[np.ndarray, np.ndarray]:
        """(element, end forces on the element (n_samples, 12), global frame)."""
        if e not in cache:
            el = _Element(bridge, e)
            try:
                idx = [column[n] for n in el.nodes]
            except KeyError as err:
                raise InputError(f"load effects: node {err.args[0]} was not recorded") from None
            ue = u[:, idx, :].reshape(ns, 12)
            f = ue @ el.K.T
            if velocity is not None and (a_m or a_k):
                ve = np.asarray(velocity)[:, idx, :].reshape(ns, 12)
                f += ve @ (a_m * el.M + a_k * el.K).T
            if acceleration is not None:
                f += np.asarray(acceleration)[:, idx, :].reshape(ns, 12) @ el.M.T
            if position is not None:
                f -= el.loads(position, forces, lines, longitudinal)
            cache[e] = (el, f)
        return cache[e]

    point_mass: dict[int, np.ndarray] = {}
    for node, m, ri in bridge.point_masses:
        point_mass.setdefault(node, np.zeros(6))
        point_mass[node] += np.concatenate([[m, m, m], ri])
    out = np.zeros((ns, len(sections), 4 if axial else 3))
    for c, s in enumerate(sections):
        if s["kind"] == "section":
            el, f = states(s["element"])
            end = f[:, 6 * s["end"]:6 * s["end"] + 6]
            R = el.rotation
            force, moment = end[:, :3] @ R.T, end[:, 3:] @ R.T  # local (x, y, z) components
            sign = s["sign"]
            out[:, c, 0] = sign * moment[:, 1]
            out[:, c, 1] = sign * force[:, 2]
            out[:, c, 2] = sign * moment[:, 0]
            if axial:
                out[:, c, 3] = sign * force[:, 0]
        else:
            node = s["node"]
            total = np.zeros((ns, 6))
            for e in _elements_at(elements, node):
                _el, f = states(int(e))
                end = 0 if elements[e, 0] == node else 1
                total += f[:, 6 * end:6 * end + 6]
            if node in point_mass and acceleration is not None and node in column:
                total += np.asarray(acceleration)[:, column[node], :] * point_mass[node]
            out[:, c, 0] = total[:, 4]
            out[:, c, 1] = total[:, 2]
            out[:, c, 2] = total[:, 3]
            if axial:
                out[:, c, 3] = total[:, 0]
    return out


def public_sections(sections: list[dict]) -> list[dict]:
    """The section dicts without the internal cut data (end, sign)."""
    return [{k: v for k, v in s.items() if k not in ("end", "sign")} for s in sections]


def _modal_residual(bridge, n_modes: int, nodes, position, forces, track_line) -> np.ndarray:
    """(n_samples, len(nodes), 6): K⁻¹ f(t) − Φ Ω⁻² Φᵀ f(t) at ``nodes``, the quasi-static response of
    the modes a modal pass leaves out. Without it the end forces of a truncated modal field do not
    equilibrate the wheel loads on the element (10 modes of a 20 m span: reactions 67 % of P off)."""
    import scipy.sparse as sparse

    forces = np.asarray(forces, dtype=float)
    ns, nw = position.shape
    lines = np.ascontiguousarray(np.broadcast_to(np.asarray(track_line, dtype=np.int32), (nw,)))
    static = bridge.run_static_loads(position, forces, track_line=lines, record_nodes=nodes)
    modes = bridge.modes(n_modes)
    model = bridge.model
    dofs, samples, values = _core.bridge.contact_load_triplets(
        model=model, track_line=lines, position=np.ascontiguousarray(position),
        forces=np.ascontiguousarray(np.broadcast_to(forces, (ns, nw, 4))), longitudinal=None)
    load = sparse.csr_matrix((values, (samples, dofs)), shape=(ns, model.n_free))
    omega2 = (2 * np.pi * np.asarray(modes.frequencies)) ** 2
    shapes = np.asarray(modes.shapes)
    modal_static = np.asarray(load @ shapes) / omega2  # (ns, m)
    free = np.asarray(model.dof_map)[6 * np.asarray(nodes)[:, None] + np.arange(6)]
    at_nodes = np.zeros((shapes.shape[1], len(nodes), 6))
    held = free >= 0
    at_nodes[:, held] = shapes[free[held], :].T
    return static - np.einsum("tm,mnc->tnc", modal_static, at_nodes)


def from_pass(bridge, sections, *, dt: float, position, forces, static_forces=None, track_line=0, newmark=None,
              modes=None, longitudinal=None) -> LoadEffects:
    """Load effects of one bridge pass under the wheel forces ``forces`` (n_samples, n_wheelsets, 4) at
    ``position`` (n_samples, n_wheelsets): the pass is run (FE, or ``modes`` modes) recording the
    nodes the sections need with their velocities; with ``static_forces`` (n_wheelsets, 4) the
    quasi-static effects of those loads at the same positions are computed too. ``longitudinal``
    (n_samples, n_wheelsets) or None: the longitudinal forces on the rails (traction, braking) the
    pass carries too; the effects then have the fourth component :data:`AXIAL` (the static pass
    holds the wheel loads only: its axial effects are those of no longitudinal force)."""
    resolved = check_sections(bridge, sections)
    nodes = needed_nodes(bridge, resolved)
    position = np.asarray(position, dtype=float)
    extra = {} if longitudinal is None else {"longitudinal": longitudinal}
    axial = longitudinal is not None
    if axial and modes is not None:
        raise InputError("load effects: a modal pass (modes=...) with longitudinal forces has no static "
                         "correction of its left-out modes for them (the mode-acceleration method here takes the "
                         "wheel loads only); compute the load effects on the FE path (modes=None)")
    response = bridge.run_moving_loads(dt, position, forces, track_line=track_line, record_nodes=nodes,
                                       record_velocity=True, newmark=newmark, check_dt=False, modes=modes, **extra)
    displacement = response.node_displacement
    if modes is not None:  # the static response of the modes left out (mode-acceleration method)
        displacement = displacement + _modal_residual(bridge, int(modes), nodes, position, forces, track_line)
    values = compute(bridge, resolved, nodes=nodes, displacement=displacement,
                     velocity=response.node_velocity, acceleration=response.node_acceleration,
                     position=position, forces=forces, track_line=track_line, axial=axial, **extra)
    static = None
    if static_forces is not None:
        u_static = bridge.run_static_loads(position, static_forces, track_line=track_line, record_nodes=nodes)
        static = compute(bridge, resolved, nodes=nodes, displacement=u_static, position=position,
                         forces=static_forces, track_line=track_line, axial=axial)
    if axial:
        components = COMPONENTS + (AXIAL,)
        return LoadEffects(sections=public_sections(resolved), values=values, static_values=static,
                           components=components, units={c: UNITS[c] for c in components})
    return LoadEffects(sections=public_sections(resolved), values=values, static_values=static)


# ------------------------------------------------------------------------------ storage
SECTION_FIELDS = (("x", float), ("node", int), ("element", int), ("kind", str), ("track_line", int))


def labelled(effects: LoadEffects, cast=None) -> tuple[dict, dict]:
    """The (coords, variables) of :meth:`Result.to_dataset` for ``effects``: dimensions ``section``
    (its labels, with ``section_x``, ``section_node``, ``section_element``, ``section_kind``,
    ``section_track_line``) and ``load_effect_component``; variables ``load_effect`` and, when
    computed, ``static_load_effect`` (time, section, load_effect_component)."""
    cast = cast or (lambda value, name: value)
    sections = effects.sections
    coords = {
        "section": ("section", np.array([s["label"] for s in sections], dtype=str),
                    {"long_name": "load-effect section or support (docs/conventions.md, Load effects)"}),
        "section_x": ("section", np.array([s["x"] for s in sections], dtype=np.float64),
                      {"units": "m", "long_name": "track abscissa of the section's node"}),
        "section_node": ("section", np.array([s["node"] for s in sections], dtype=np.int64),
                         {"long_name": "bridge node index of the section (0-based)"}),
        "section_element": ("section", np.array([s["element"] for s in sections], dtype=np.int64),
                            {"long_name": "beam element whose end forces give the section (-1: a support)"}),
        "section_kind": ("section", np.array([s["kind"] for s in sections], dtype=str),
                         {"long_name": "section (internal forces) or support (reaction)"}),
        "section_track_line": ("section", np.array([s["track_line"] for s in sections], dtype=np.int64),
                               {"long_name": "track line of the section (0-based)"}),
        "load_effect_component": ("load_effect_component", np.array(effects.components, dtype=str),
                                  {"long_name": "load-effect component; at a support: reaction My, Fz, Mx"}),
    }
    units = [effects.units[c] for c in effects.components]
    dims = ("time", "section", "load_effect_component")
    variables = {"load_effect": (dims, cast(effects.values, "load_effect"), {
        "units_by_load_effect_component": units,
        "long_name": "load effects from element end forces (sagging moment +, V = dM/dx; reactions + up)"})}
    if effects.static_values is not None:
        variables["static_load_effect"] = (dims, cast(effects.static_values, "static_load_effect"), {
            "units_by_load_effect_component": units,
            "long_name": "load effects of the static wheel loads at the same positions (quasi-static pass)"})
    return coords, variables


def from_labelled(read, source: str, n_samples: int) -> LoadEffects | None:
    """The :class:`LoadEffects` of a stored result; ``read(name)`` gives a stored variable's values or
    None. None when the result holds none; an InputError naming ``source`` when they are malformed."""
    values = read("load_effect")
    if values is None:
        return None
    try:
        values = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise InputError(f"{source}: variable load_effect is not numeric") from None
    labels = read("section")
    components = read("load_effect_component")
    if labels is None or components is None:
        raise InputError(f"{source}: variable load_effect without its coordinates section / load_effect_component")
    labels, components = [str(v) for v in np.asarray(labels)], tuple(str(v) for v in np.asarray(components))
    if values.shape != (n_samples, len(labels), len(components)):
        raise InputError(f"{source}: variable load_effect has shape {values.shape}; expected "
                         f"({n_samples}, {len(labels)}, {len(components)}) (time, section, load_effect_component)")
    sections = [{"label": label} for label in labels]
    for key, kind in SECTION_FIELDS:
        column = read(f"section_{key}")
        if column is None or np.asarray(column).shape != (len(labels),):
            raise InputError(f"{source}: coordinate section_{key} missing or of the wrong length")
        for s, v in zip(sections, np.asarray(column)):
            try:
                s[key] = kind(v)
            except (TypeError, ValueError):
                raise InputError(f"{source}: coordinate section_{key} holds {v!r}; "
                                 f"expected a {kind.__name__}") from None
    static = read("static_load_effect")
    if static is not None:
        try:
            static = np.asarray(static, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError(f"{source}: variable static_load_effect is not numeric") from None
        if static.shape != values.shape:
            raise InputError(f"{source}: variable static_load_effect has shape {static.shape}; expected {values.shape}")
    return LoadEffects(sections=sections, values=values, static_values=static, components=components,
                       units={c: UNITS.get(c, "") for c in components})


# ------------------------------------------------------------------------------ results
def _own_bridge(bridge):
    """(Bridge, modes, newmark) of our own Bridge or of its FE / modal subsystem."""
    from trainbridge.bridge import Bridge

    if isinstance(bridge, Bridge):
        return bridge, None, None
    inner = getattr(bridge, "bridge", None)
    if isinstance(inner, Bridge):
        return inner, getattr(bridge, "n_modes", None), getattr(bridge, "newmark", None)
    raise InputError(f"load effects: the bridge {getattr(bridge, 'name', bridge)!r} is solved elsewhere (a "
                     f"{type(bridge).__name__}); section forces need our own trainbridge.Bridge and its elements")


def for_result(bridge, result, sections, *, track_line=None, modes=None, newmark=None) -> LoadEffects:
    """The load effects of a simulated crossing: the bridge pass under the result's converged wheel
    forces at the result's wheelset positions (the bridge is linear: the run's last bridge pass up
    to the coupling iteration's tolerance, exactly that of the converged forces), recording the
    nodes the sections need, and the quasi-static pass of the static wheel loads at the same
    positions.

    ``bridge``: the :class:`~trainbridge.Bridge` of the run (or its FE / modal subsystem, whose mode
    count and Newmark parameters are then used); ``track_line``: one line or one per wheelset
    (default: ``result.metadata["wheelset_track_line"]``, else line 0); ``modes``/``newmark``: as
    the run's (default: FE, average acceleration)."""
    own, sub_modes, sub_newmark = _own_bridge(bridge)
    modes = sub_modes if modes is None else modes
    newmark = sub_newmark if newmark is None else newmark
    result.require_history("wheel_forces", "load effects")
    if track_line is None:
        track_line = result.metadata.get("wheelset_track_line", result.metadata.get("track_line", 0))
    return from_pass(own, sections, dt=result.dt, position=result.wheelset_position, forces=result.forces,
                     static_forces=result.static_forces, track_line=np.asarray(track_line, dtype=np.int32),
                     newmark=newmark, modes=modes, longitudinal=getattr(result, "longitudinal_forces", None))


def check_sections(bridge, sections) -> list[dict]:
    """InputError before a run when ``sections`` cannot be evaluated on ``bridge``."""
    own, _modes, _newmark = _own_bridge(bridge)
    resolved = resolve_sections(own, sections)
    if not resolved:
        raise InputError("sections: an empty list; give abscissae [m], dicts or presets "
                         f"({', '.join(PRESETS)}), or leave sections out")
    return resolved


def attach_to_result(bridge, result, sections, *, track_line=0, modes=None, newmark=None):
    """``result`` with ``result.load_effects`` of ``sections`` (:func:`for_result`); returns it."""
    lines = result.metadata.get("wheelset_track_line")
    result.load_effects = for_result(bridge, result, sections, track_line=track_line if lines is None else lines,
                                     modes=modes, newmark=newmark)
    result.metadata["load_effect_sections"] = [s["label"] for s in result.load_effects.sections]
    return result
