"""The bridges a scenario takes from other programs: ``[bridge]`` with ``matrices``, ``modes``,
``opensees`` or ``batch`` (docs/scenario.md, docs/external-bridges.md).

Each kind is built here from its validated table: the files are resolved against the scenario's
directory and read by the package's own readers, and every error a reader or a constructor raises
is re-labelled with the key path of the value that caused it
(``box.toml: bridge.matrices.dof_map: <the reader's message>``). What the scenario keeps of a
built bridge is an :class:`ExternalBridge`: the subsystem (our own :class:`trainbridge.Bridge` for
imported matrices, a :class:`trainbridge.BridgeSubsystem` otherwise), its track lines, the node
labels it knows, and the files it was read from.
"""

from __future__ import annotations

import shlex
import sys
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any, Callable

import numpy as np

from trainbridge._files import file_problem
from trainbridge.bridge import TrackLine
from trainbridge.errors import InputError, SolverError
from trainbridge.scenario import schema
from trainbridge.scenario.errors import ScenarioError

#: What each kind of [bridge] is, for summaries and messages.
KIND_NAMES = {
    "girder": "parametric girder (trainbridge.Bridge.girder)",
    "model": "bridge model file (trainbridge.scenario.model_file)",
    "matrices": "imported matrices (trainbridge.interop.load_bridge: our own FE bridge)",
    "modes": "modal table (trainbridge.ModalBridge: modal superposition)",
    "opensees": "live OpenSeesPy model (trainbridge.external.OpenSeesBridge)",
    "batch": "batch program, one job per pass (trainbridge.external.BatchBridge)",
}
TRACK_LINE_FIELDS = {f.name for f in fields(TrackLine)}
ONE_KIND = ("exactly one bridge kind: a parametric girder (spans with a [bridge.section]), model, matrices, modes, "
            "opensees or batch")


@dataclass
class ExternalBridge:
    """A bridge of an external kind as the scenario built it: ``kind`` (a key of
    :data:`KIND_NAMES`), ``subsystem`` (a Bridge for ``matrices``, else a BridgeSubsystem),
    ``track_lines`` (node labels), ``node_labels`` (every node a record node may name), ``files``
    (key path -> file read) and ``spans`` ([[s_start, s_end], ...] given in the scenario, or None)."""

    kind: str
    subsystem: Any
    track_lines: tuple[TrackLine, ...]
    node_labels: frozenset[int]
    files: dict[str, Path] = field(default_factory=dict)
    spans: list[list[float]] | None = None
    for_work_dir: Callable[[Path], Any] | None = None  # batch: the same bridge working in another directory
    work_dir: Path | None = None

    def subsystem_for_case(self, case_stem: str):
        """The subsystem of one case: a batch bridge works in ``<work_dir>/<case_stem>/`` so that
        the cases of a sweep (several processes) never share a pass directory; the others as built."""
        if self.for_work_dir is None:
            return self.subsystem
        return self.for_work_dir(self.work_dir / case_stem)


def bridge_kind(bridge: schema.BridgeSpec) -> str:
    """The kind of a validated [bridge] table (its rules checked): girder, model or an external kind."""
    for kind in ("model",) + schema.EXTERNAL_KINDS:
        if getattr(bridge, kind) is not None:
            return kind
    return "girder"


def check_bridge_rules(path: Path, b: schema.BridgeSpec) -> None:
    """The [bridge] rules across keys: one kind; only name, track_type, rail_spacing and spans
    beside an external kind; the exclusive keys inside each kind's table."""
    given = [k for k in ("model",) + schema.EXTERNAL_KINDS if getattr(b, k) is not None]
    if len(given) > 1:
        raise ScenarioError(path, f"bridge.{given[1]}", f"given together with bridge.{given[0]}", ONE_KIND)
    spans = b.spans or []
    pairs = [k for k, s in enumerate(spans) if isinstance(s, tuple)]
    if not given or given[0] == "model":
        if pairs:
            raise ScenarioError(path, f"bridge.spans[{pairs[0]}]", f"the pair {list(spans[pairs[0]])} in a "
                                f"{'model file scenario' if given else 'parametric girder'}",
                                "span lengths (m); [s_start, s_end] pairs are for the external bridge kinds")
        return
    kind = given[0]
    for key in schema.PARAMETRIC_KEYS:
        if key != "spans" and getattr(b, key) is not None:
            raise ScenarioError(path, f"bridge.{key}", f"not allowed together with bridge.{kind}",
                                f"only name, track_type, rail_spacing and spans beside bridge.{kind} (the "
                                f"{KIND_NAMES[kind].split(' (')[0]} is the whole structure)")
    if pairs and len(pairs) != len(spans):
        k = next(k for k in range(len(spans)) if k not in pairs)
        raise ScenarioError(path, f"bridge.spans[{k}]", "a length in a list of [s_start, s_end] pairs",
                            "all span lengths or all [s_start, s_end] pairs")
    for k in range(1, len(pairs)):
        if spans[k][0] < spans[k - 1][1] - 1e-9:  # 1 nm: below any span a deck check could tell apart
            raise ScenarioError(path, f"bridge.spans[{k}]", f"{list(spans[k])} overlaps {list(spans[k - 1])}",
                                "spans in the direction of travel, each starting where or after the last one ends")
    if kind == "matrices":
        m = b.matrices
        split = [r for r in ("K", "M", "C") if getattr(m, r) is not None]
        if m.path is not None and split:
            raise ScenarioError(path, f"bridge.matrices.{split[0]}", "given together with bridge.matrices.path",
                                "either path (a directory or a .nc file) or the files K, M (and C)")
        if m.path is None:
            for role in ("K", "M"):
                if getattr(m, role) is None:
                    raise ScenarioError(path, f"bridge.matrices.{role if split else 'path'}", "missing value",
                                        "path (a directory of matrix files or a .nc file), or K and M (files)")
        if m.track_lines is not None and m.track_lines_file is not None:
            raise ScenarioError(path, "bridge.matrices.track_lines_file", "given together with "
                                "bridge.matrices.track_lines", "track lines as tables or as a CSV file, not both")


# ------------------------------------------------------------------------------------ building
class _Context:
    """The scenario file, its directory and the key prefix of the kind being built."""

    def __init__(self, path: Path, kind: str):
        self.path = path
        self.kind = kind
        self.files: dict[str, Path] = {}

    def key(self, sub: str) -> str:
        return f"bridge.{self.kind}" + (f".{sub}" if sub and not sub.startswith("[") else sub)

    def error(self, sub: str, problem: str, expected: str = "") -> ScenarioError:
        return ScenarioError(self.path, self.key(sub), problem, expected)

    def file(self, sub: str, value: str, what: str, directory: bool = False) -> Path:
        """The path of ``value`` (relative to the scenario's directory), which must exist."""
        p = Path(value).expanduser()
        p = (p if p.is_absolute() else self.path.parent / p).resolve()
        if directory and not p.exists() or not directory and file_problem(p):  # a FIFO or a device too
            problem = "does not exist" if directory else file_problem(p)
            raise self.error(sub, f"{str(p)!r} {problem}", f"{what} (relative paths start at the scenario's "
                                                           f"directory)")
        self.files[self.key(sub)] = p
        return p

    def relabel(self, err: Exception, keys: dict[str, str], default: str, expected: str) -> ScenarioError:
        """A reader's error as the error of the key its context names: the file it is about
        (``file``: the key of that file, or of the directory that holds it) or the parameter
        (``key``: a parameter name of ``keys``). An error raised without either goes to the key
        whose file or fragment its message names first (``keys``: path, parameter name or
        message fragment -> key), else to ``default``."""
        text = str(err)
        context = getattr(err, "context", {})
        sub = _key_of_file(context.get("file"), keys)
        if sub is None and context.get("key") in keys:
            sub = keys[context["key"]]
        if sub is None:  # no context to read
            sub = next((k for fragment, k in keys.items() if fragment and fragment in text), default)
        return self.error(sub, text, expected)


def _key_of_file(file, keys: dict[str, str]) -> str | None:
    """The key of ``keys`` (path -> key) whose path is ``file`` or a directory holding it, the
    first in the order of ``keys``; None without a file or a path that holds it."""
    if file is None:
        return None
    path = Path(file).resolve()
    for given, sub in keys.items():
        folder = Path(given)
        if folder.is_absolute() and (path == folder or folder in path.parents):
            return sub
    return None


def _track_lines(specs, known: frozenset[int] | None, ctx: _Context, sub: str = "track_lines") -> tuple[TrackLine, ...]:
    lines = []
    for k, line in enumerate(specs):
        if known is not None:
            for j, node in enumerate(line.nodes):
                if node not in known:
                    raise ctx.error(f"{sub}[{k}].nodes[{j}]", f"node {node} is not a node of the bridge "
                                    f"({len(known)} nodes, labels {min(known)} ... {max(known)})",
                                    "the label of a node the files define")
        values = dict(nodes=tuple(int(n) for n in line.nodes), start_abscissa=line.start_abscissa,
                      eccentricity=line.eccentricity, height=line.height, half_gauge=line.half_gauge, name=line.name)
        if "interpolation" in TRACK_LINE_FIELDS:
            values["interpolation"] = line.interpolation
        elif line.interpolation != "hermite":
            raise ctx.error(f"{sub}[{k}].interpolation", "this version interpolates track lines as beams only",
                            "'hermite'")
        lines.append(TrackLine(**values))
    return tuple(lines)


def _one_interpolation(ctx: _Context, specs) -> str:
    """The one interpolation of a program's track lines (its constructor takes one for all)."""
    kinds = {line.interpolation for line in specs}
    if len(kinds) > 1:
        k = next(k for k, line in enumerate(specs) if line.interpolation != specs[0].interpolation)
        raise ctx.error(f"track_lines[{k}].interpolation", f"{specs[k].interpolation!r} beside "
                        f"{specs[0].interpolation!r} on track_lines[0]", "one interpolation for all the track lines")
    return kinds.pop()


def span_pairs(spans, start: float) -> list[list[float]] | None:
    """bridge.spans as [[s_start, s_end], ...]: pairs as given, lengths laid end to end from ``start``."""
    if not spans:
        return None
    if isinstance(spans[0], tuple):
        return [[float(a), float(b)] for a, b in spans]
    edges = start + np.concatenate([[0.0], np.cumsum(np.asarray(spans, dtype=float))])
    return [[float(a), float(b)] for a, b in zip(edges[:-1], edges[1:])]


def build(path: Path, spec: schema.BridgeSpec, name: str) -> ExternalBridge:
    """The bridge of an external kind of the (rule-checked) [bridge] table ``spec``."""
    kind = bridge_kind(spec)
    ctx = _Context(path, kind)
    builder: Callable = {"matrices": _matrices, "modes": _modes, "opensees": _opensees, "batch": _batch}[kind]
    built = builder(ctx, getattr(spec, kind), spec, name)
    built.files = ctx.files
    return built


def _matrices(ctx: _Context, m: schema.MatricesSpec, spec: schema.BridgeSpec, name: str) -> ExternalBridge:
    from trainbridge.interop import UNIT_SYSTEMS, read_matrices
    from trainbridge.interop.bridges import load_bridge
    from trainbridge.interop.tables import read_nodes_csv, read_track_lines_csv
    from trainbridge.scenario.model_file import apply_damping

    if m.path is not None:
        source: Any = ctx.file("path", m.path, "a directory of matrix files or a .nc file", directory=True)
        keys = {str(source): "path"}
    else:
        source = {role: ctx.file(role, getattr(m, role), f"the {role} matrix file")
                  for role in ("K", "M", "C") if getattr(m, role) is not None}
        keys = {str(p): role for role, p in source.items()}
    dof_map = None if m.dof_map is None else ctx.file("dof_map", m.dof_map, "a DOF-map file")
    if dof_map is not None:
        keys = {str(dof_map): "dof_map", **keys}  # first: a DOF-map message names the K file as well
    default = "path" if m.path is not None else "K"
    try:
        matrix_set = read_matrices(source, m.format, dof_map, units=m.units)
    except InputError as err:
        text = str(err)
        # files of another format than the one named are not found (or not recognised) at all
        if m.dof_map is not None and "carry their own DOF map" in text:
            raise ctx.error("dof_map", text, "no dof_map with files that carry their own") from None
        if m.format is not None and any(s in text for s in ("no matrix files found", "a directory; the NetCDF",
                                                             "is missing")):
            where = source if m.path is not None else Path(next(iter(source.values()))).parent
            raise ctx.error("format", f"no {m.format} matrix files found in {where} ({text})",
                            "the format of the files (or no format key: detected)") from None
        raise ctx.relabel(err, keys, default, "matrix files in the format docs/external-bridges.md describes") from None
    labels, coordinates = matrix_set.node_labels, matrix_set.coordinates
    if m.nodes is not None:
        nodes_file = ctx.file("nodes", m.nodes, "a CSV node,x,y,z")
        try:
            labels, coordinates = read_nodes_csv(nodes_file)
            coordinates = coordinates * UNIT_SYSTEMS[m.units][1]  # the nodes are in the matrices' units
        except InputError as err:
            raise ctx.error("nodes", str(err), "a CSV node,x,y,z (m)") from None
    if coordinates is None:
        raise ctx.error("nodes", f"no nodes: {matrix_set.source} has no nodes.csv beside it",
                        "nodes = a CSV node,x,y,z (m)")
    known = frozenset(int(n) for n in np.asarray(labels).tolist())
    for e, (node, _) in enumerate(np.asarray(matrix_set.dofs).tolist()):
        if int(node) not in known:
            raise ctx.error("nodes" if m.nodes is not None else default,
                            f"equation {e + 1} is at node {node}, which the nodes do not list",
                            "a coordinate row for every node of the DOF map")
    if m.track_lines is not None:
        lines = _track_lines(m.track_lines, known, ctx)
    elif m.track_lines_file is not None:
        csv_file = ctx.file("track_lines_file", m.track_lines_file, "a track_lines.csv")
        try:
            lines = read_track_lines_csv(csv_file)
        except InputError as err:
            raise ctx.error("track_lines_file", str(err), "a track_lines.csv (docs/external-bridges.md)") from None
        _check_line_nodes(ctx, "track_lines_file", lines, known)
    else:
        lines = tuple(matrix_set.track_lines)
        if not lines:
            raise ctx.error("track_lines", f"missing value: {matrix_set.source} has no track_lines.csv beside it",
                            "[[bridge.matrices.track_lines]] tables or track_lines_file")
        _check_line_nodes(ctx, default, lines, known)
    equation_nodes = {int(n) for n in np.asarray(matrix_set.dofs)[:, 0].tolist()}
    fixed = []
    for k, item in enumerate(m.fixed):
        if item.node not in equation_nodes:
            raise ctx.error(f"fixed[{k}].node", f"node {item.node} has no equation in the matrices",
                            "a node of the DOF map")
        fixed += [(int(item.node), schema.ALL_DOFS.index(d)) for d in item.dofs]
    if m.damping is not None and matrix_set.C is not None:
        raise ctx.error("damping", f"the files hold a damping matrix C ({matrix_set.source}), which damping would "
                        "replace", "no damping key with a C file (or matrices without C)")
    try:
        bridge = load_bridge(matrix_set, nodes=(labels, coordinates), track_lines=list(lines), fixed=fixed, name=name)
    except InputError as err:
        raise ctx.relabel(err, {"fixed": "fixed", "track_lines": "track_lines", "track line": "track_lines"}, default,
                          "matrices of a linear structure with its nodes and track lines") from None
    apply_damping(bridge, m.damping, ctx.path, ctx.key("damping"))
    try:
        bridge.model  # noqa: B018 - assemble now: a mechanism is reported at load time, with the key
    except (InputError, SolverError) as err:
        raise ctx.error("", str(err), "a supported structure (the exporting program's supports in K)") from None
    spans = span_pairs(spec.spans, lines[0].start_abscissa)
    return ExternalBridge("matrices", bridge, lines, known, spans=spans)


def _check_line_nodes(ctx: _Context, sub: str, lines, known: frozenset[int]) -> None:
    for k, line in enumerate(lines):
        missing = [n for n in line.nodes if int(n) not in known]
        if missing:
            raise ctx.error(sub, f"track line {line.name or k} names node {missing[0]}, which the nodes do not list",
                            "track lines along nodes the files define")


def _modes(ctx: _Context, m: schema.ModesSpec, spec: schema.BridgeSpec, name: str) -> ExternalBridge:
    from trainbridge.interop.modal_table import read_modes
    from trainbridge.modal_bridge import ModalBridge

    table_path = ctx.file("path", m.path, "a modal table (a CSV directory or a NetCDF file)", directory=True)
    try:
        table = read_modes(table_path)
    except InputError as err:
        raise ctx.error("path", str(err), "a modal table as docs/external-bridges.md describes") from None
    if table.node_labels.dtype.kind not in "iu":
        raise ctx.error("path", f"{table.source}: the node labels are text ({table.node_labels[0]!r}, ...)",
                        "integer node labels (scenario track lines and record nodes name nodes by integers)")
    if m.n_modes is not None:
        if m.n_modes > table.n_modes:
            raise ctx.error("n_modes", f"{m.n_modes} modes but the table holds {table.n_modes}",
                            f"at most {table.n_modes}")
        table = table.lowest(m.n_modes)
    if m.damping is not None:
        table = replace(table, damping=np.full(table.n_modes, float(m.damping)))
    known = frozenset(int(n) for n in table.node_labels.tolist())
    lines = _track_lines(m.track_lines, known, ctx)
    spans = span_pairs(spec.spans, lines[0].start_abscissa)
    try:
        bridge = ModalBridge.from_table(table, track_lines=list(lines), name=name, spans=spans)
    except InputError as err:
        raise ctx.relabel(err, {"track_lines": "track_lines", "track line": "track_lines"}, "path",
                          "a modal table on its track lines") from None
    return ExternalBridge("modes", bridge, lines, known, spans=spans)


def _opensees(ctx: _Context, o: schema.OpenSeesSpec, spec: schema.BridgeSpec, name: str) -> ExternalBridge:
    script = ctx.file("script", o.script, "an OpenSeesPy script")
    lines = _track_lines(o.track_lines, None, ctx)
    try:
        from trainbridge.external import OpenSeesBridge

        bridge = OpenSeesBridge(str(script), list(lines), name=name,
                                interpolation=_one_interpolation(ctx, o.track_lines),
                                system=o.system, constraints=o.constraints)
    except InputError as err:
        raise _opensees_error(ctx, err, lines) from None
    except SolverError as err:
        raise ctx.error("script", str(err), "a model OpenSees can analyse") from None
    known = frozenset(int(n) for line in lines for n in line.nodes)
    spans = span_pairs(spec.spans, lines[0].start_abscissa)
    return ExternalBridge("opensees", bridge, lines, known, spans=spans)


def _opensees_error(ctx: _Context, err: InputError, lines) -> ScenarioError:
    """OpenSeesBridge's errors at the key they come from: a deck node the script does not define
    (or without 6 DOFs) at its place in the track lines; anything else at the script."""
    text = str(err)
    node = err.context.get("node")
    if node is not None:
        for k, line in enumerate(lines):
            if node in line.nodes:
                return ctx.error(f"track_lines[{k}].nodes[{list(line.nodes).index(node)}]", text,
                                 "the tag of a node the script defines, with 6 DOFs")
    if err.context.get("extra") == "opensees":
        return ctx.error("", text, "OpenSeesPy installed (pip install 'trainbridge[opensees]')")
    return ctx.error("script", text, "a script that builds the model (3D, 6 DOFs per deck node)")


def _batch(ctx: _Context, b: schema.BatchSpec, spec: schema.BridgeSpec, name: str) -> ExternalBridge:
    from trainbridge.external import BatchBridge
    from trainbridge.interop.tables import read_nodes_csv

    nodes_file = ctx.file("nodes", b.nodes, "a CSV node,x,y,z")
    try:
        labels, coordinates = read_nodes_csv(nodes_file)
    except InputError as err:
        raise ctx.error("nodes", str(err), "a CSV node,x,y,z (m)") from None
    known = frozenset(int(n) for n in labels.tolist())
    lines = _track_lines(b.track_lines, known, ctx)
    work_dir = Path(b.work_dir).expanduser()
    work_dir = work_dir if work_dir.is_absolute() else ctx.path.parent / work_dir
    values = {"scenario_dir": str(ctx.path.parent), "python": sys.executable, "exchange": b.exchange}
    if isinstance(b.command, str):
        command: Any = b.command
        for key, value in values.items():  # quoted: the string is run by /bin/sh
            command = command.replace("{" + key + "}", shlex.quote(value))
    else:
        command = list(b.command)
        for key, value in values.items():
            command = [arg.replace("{" + key + "}", value) for arg in command]
    spans = span_pairs(spec.spans, lines[0].start_abscissa)
    interpolation = _one_interpolation(ctx, b.track_lines)

    def make(directory: Path):
        return BatchBridge(command, node_labels=labels.tolist(), coordinates=coordinates, track_lines=list(lines),
                           work_dir=directory, timeout=b.timeout, name=name, interpolation=interpolation,
                           env={"TRAINBRIDGE_EXCHANGE": b.exchange}, spans=spans,
                           frequencies=None if b.frequencies is None else sorted(b.frequencies))

    try:
        bridge = make(work_dir)
    except InputError as err:
        raise ctx.relabel(err, {"command": "command", "timeout": "timeout", "coordinates": "nodes",
                                "node_labels": "nodes", "track_lines": "track_lines", "node label": "nodes",
                                "track line": "track_lines"}, "", "a batch bridge") from None
    except OSError as err:
        raise ctx.error("work_dir", f"cannot create {str(work_dir)!r}: {err.strerror or err}",
                        "a directory the run can write") from None
    return ExternalBridge("batch", bridge, lines, known, spans=spans, for_work_dir=make, work_dir=work_dir)


__all__ = ["ExternalBridge", "KIND_NAMES", "bridge_kind", "build", "check_bridge_rules", "span_pairs"]
