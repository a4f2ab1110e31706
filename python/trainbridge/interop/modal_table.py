"""Modal tables: natural frequencies, damping ratios and mode shapes at the deck nodes, exchanged
with other FE programs (layout in ``docs/external-bridges.md``, section "Modal tables").

Two layouts hold the same :class:`ModalTable`:

- CSV, a directory of three files: ``frequencies.csv`` (``mode,frequency_hz,damping_ratio[,kind]``),
  ``shapes.csv`` (``mode,node,ux,uy,uz[,rx,ry,rz]``, one row per mode and node) and ``nodes.csv``
  (``node,x,y,z``);
- NetCDF4/HDF5 (``.nc``, ``.nc4``, ``.h5``), one file with the dimensions ``mode``, ``node`` and
  ``component``.

Shapes are mass-normalised (φᵢᵀ M φⱼ = δᵢⱼ), in the global axes and DOF order of
``docs/conventions.md`` (ux, uy, uz [m], rx, ry, rz [rad] per unit modal coordinate). An absent
rotation (an empty cell, NaN, or a missing column) is allowed: the deck is then interpolated
linearly between the nodes (see :class:`trainbridge.ModalBridge`).
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from trainbridge.bridge import DOF_NAMES
from trainbridge.errors import InputError
from trainbridge.interop.tables import csv_lines

FREQUENCIES_FILE, SHAPES_FILE, NODES_FILE = "frequencies.csv", "shapes.csv", "nodes.csv"
NETCDF_SUFFIXES = (".nc", ".nc4", ".h5")
ROTATIONS = DOF_NAMES[3:]


@dataclass(frozen=True, eq=False)
class ModalTable:
    """Modes of a bridge at its deck nodes.

    ``frequencies`` (m,) [Hz] > 0; ``damping`` (m,) ratios in [0, 1); ``shapes`` (m, n, 6)
    mass-normalised, components ux..rz, NaN where a rotation is absent; ``node_labels`` (n,) the
    nodes' labels in the other program (int or str, unique); ``coordinates`` (n, 3) [m];
    ``mode_numbers`` (m,) the modes' numbers in the other program; ``kinds`` optional hints
    ("vertical", "lateral", "torsional", ...); ``source`` where the table came from (for messages).
    """

    frequencies: np.ndarray
    damping: np.ndarray
    shapes: np.ndarray
    node_labels: np.ndarray
    coordinates: np.ndarray
    mode_numbers: np.ndarray | None = None
    kinds: tuple[str, ...] | None = None
    source: str = "modal table"

    def __post_init__(self):
        where = self.source
        f = np.asarray(self.frequencies, dtype=float).reshape(-1)
        m = f.size
        if m == 0:
            raise InputError(f"{where}: no modes")
        numbers = np.arange(1, m + 1) if self.mode_numbers is None else np.asarray(self.mode_numbers).reshape(-1)
        if numbers.shape != (m,):
            raise InputError(f"{where}: mode_numbers: expected {m}, got {numbers.size}")
        damping = np.broadcast_to(np.asarray(self.damping, dtype=float), (m,)).copy() \
            if np.ndim(self.damping) == 0 else np.asarray(self.damping, dtype=float).reshape(-1)
        if damping.shape != (m,):
            raise InputError(f"{where}: damping: expected a ratio or {m} ratios, got {damping.size}")
        labels = np.asarray(self.node_labels)
        if labels.ndim != 1 or labels.size == 0:
            raise InputError(f"{where}: node_labels: expected a non-empty list of labels, got shape {labels.shape}")
        n = labels.size
        shapes = np.asarray(self.shapes, dtype=float)
        if shapes.shape != (m, n, 6):
            raise InputError(f"{where}: shapes: expected shape ({m}, {n}, 6) (modes, nodes, ux..rz), got "
                             f"{shapes.shape}")
        xyz = np.asarray(self.coordinates, dtype=float)
        if xyz.shape != (n, 3):
            raise InputError(f"{where}: coordinates: expected shape ({n}, 3), got {xyz.shape}")
        for k in range(m):
            if not (math.isfinite(f[k]) and f[k] > 0):
                raise InputError(f"{where}: mode {numbers[k]}: frequency_hz must be a positive finite number, "
                                 f"got {float(f[k])!r}")
            if not (0.0 <= damping[k] < 1.0):
                raise InputError(f"{where}: mode {numbers[k]}: damping_ratio must lie in [0, 1), "
                                 f"got {float(damping[k])!r}")
        unique, first, counts = np.unique(numbers, return_index=True, return_counts=True)
        if (counts > 1).any():
            raise InputError(f"{where}: mode {unique[counts > 1][0]} is given more than once")
        unique, counts = np.unique(labels, return_counts=True)
        if (counts > 1).any():
            raise InputError(f"{where}: node {_show(unique[counts > 1][0])} is given more than once")
        bad = ~np.isfinite(xyz)
        if bad.any():
            i = int(np.argwhere(bad)[0, 0])
            raise InputError(f"{where}: node {_show(labels[i])}: coordinates must be finite, got {xyz[i].tolist()}")
        # translations must be there; a rotation may be absent (NaN) but never infinite
        bad = np.concatenate([~np.isfinite(shapes[:, :, :3]), np.isinf(shapes[:, :, 3:])], axis=2)
        if bad.any():
            k, i, c = np.argwhere(bad)[0]
            raise InputError(f"{where}: mode {numbers[k]}, node {_show(labels[i])}: {DOF_NAMES[c]} must be finite, got "
                             f"{float(shapes[k, i, c])!r}")
        for name, value in (("frequencies", f), ("damping", damping), ("shapes", shapes), ("node_labels", labels),
                            ("coordinates", xyz), ("mode_numbers", numbers)):
            value = np.array(value)
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        if self.kinds is not None:
            kinds = tuple(str(k) for k in self.kinds)
            if len(kinds) != m:
                raise InputError(f"{where}: kinds: expected {m}, got {len(kinds)}")
            object.__setattr__(self, "kinds", kinds)

    @property
    def n_modes(self) -> int:
        return int(self.frequencies.size)

    @property
    def n_nodes(self) -> int:
        return int(self.node_labels.size)

    @property
    def absent_rotations(self) -> tuple[str, ...]:
        """The rotations (of rx, ry, rz) that are absent (NaN) at some node of some mode."""
        missing = np.isnan(self.shapes[:, :, 3:]).any(axis=(0, 1))
        return tuple(name for name, gone in zip(ROTATIONS, missing) if gone)

    def lowest(self, n_modes: int | None) -> "ModalTable":
        """The table of the ``n_modes`` lowest modes (all for None), ordered by frequency."""
        if n_modes is None:
            n_modes = self.n_modes
        if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)) or not 1 <= n_modes <= self.n_modes:
            raise InputError(f"{self.source}: n_modes must be an integer in [1, {self.n_modes}] (the modes in the "
                             f"table), got {n_modes!r}")
        order = np.argsort(self.frequencies, kind="stable")[:int(n_modes)]
        return ModalTable(self.frequencies[order], self.damping[order], self.shapes[order], self.node_labels,
                          self.coordinates, self.mode_numbers[order],
                          None if self.kinds is None else tuple(self.kinds[k] for k in order), self.source)

    def select(self, mode_numbers: Sequence[int]) -> "ModalTable":
        """The table of the modes numbered ``mode_numbers`` (e.g. only the vertical ones), in that
        order."""
        position = {int(k): j for j, k in enumerate(self.mode_numbers)}
        missing = [k for k in mode_numbers if int(k) not in position]
        if missing or not len(mode_numbers):
            raise InputError(f"{self.source}: select: mode(s) {missing or '[]'} not in the table (modes "
                             f"{self.mode_numbers.tolist()})")
        order = np.array([position[int(k)] for k in mode_numbers])
        return ModalTable(self.frequencies[order], self.damping[order], self.shapes[order], self.node_labels,
                          self.coordinates, self.mode_numbers[order],
                          None if self.kinds is None else tuple(self.kinds[k] for k in order), self.source)

    def node_index(self, labels: Sequence, what: str = "node") -> np.ndarray:
        """Positions of node ``labels`` in the table; InputError naming a label that is not there."""
        lookup = {_label_key(label): k for k, label in enumerate(self.node_labels.tolist())}
        out = np.empty(len(labels), dtype=np.int64)
        for j, label in enumerate(labels):
            k = lookup.get(_label_key(label))
            if k is None:
                raise InputError(f"{self.source}: {what} {label!r} is not a node of the modal table "
                                 f"({self.n_nodes} nodes, e.g. {self.node_labels[:3].tolist()})")
            out[j] = k
        return out

    def modal_mass_products(self, masses) -> np.ndarray:
        """(m, m) φᵢᵀ M φⱼ with ``masses`` the mass matrix at the table's nodes ((6n, 6n), DOF
        6·node + component in table order, dense or scipy sparse) or lumped masses (n, 6); absent
        rotations count as zero."""
        phi = np.nan_to_num(self.shapes, nan=0.0).reshape(self.n_modes, -1)  # (m, 6n)
        n6 = 6 * self.n_nodes
        if hasattr(masses, "tocsr"):
            if masses.shape != (n6, n6):
                raise InputError(f"{self.source}: masses: expected a ({n6}, {n6}) matrix (6 DOFs at each of the "
                                 f"{self.n_nodes} nodes) or lumped masses ({self.n_nodes}, 6), got {masses.shape}")
            return phi @ np.asarray(masses.tocsr() @ phi.T)
        mass = np.asarray(masses, dtype=float)
        if mass.shape == (self.n_nodes, 6):
            weighted = phi * mass.reshape(-1)[None, :]
        elif mass.shape == (n6, n6):
            weighted = phi @ mass
        else:
            raise InputError(f"{self.source}: masses: expected a ({n6}, {n6}) matrix (6 DOFs at each of the "
                             f"{self.n_nodes} nodes) or lumped masses ({self.n_nodes}, 6), got {mass.shape}")
        if not np.all(np.isfinite(mass)):
            raise InputError(f"{self.source}: masses must be finite")
        return weighted @ phi.T

    def check_mass_normalised(self, masses, tolerance: float = 0.01) -> None:
        """InputError naming the first mode (or pair) whose φᵢᵀ M φⱼ is off δᵢⱼ by more than
        ``tolerance``."""
        products = self.modal_mass_products(masses)
        off = np.abs(products - np.eye(self.n_modes))
        if off.max() <= tolerance:
            return
        diagonal = np.flatnonzero(np.diag(off) > tolerance)  # the first mode off, then the first pair
        i, j = (diagonal[0], diagonal[0]) if diagonal.size else np.argwhere(off > tolerance)[0]
        a, b = self.mode_numbers[i], self.mode_numbers[j]
        if i == j:
            value = products[i, i]
            hint = f" (scale the shape by {1 / math.sqrt(value):.6g} if the masses are right)" if value > 0 else ""
            raise InputError(f"{self.source}: mode {a} is not mass-normalised: φᵀ M φ = {value:.6g}, expected 1 "
                             f"within {tolerance:g}{hint}")
        raise InputError(f"{self.source}: modes {a} and {b} are not mass-orthogonal: φᵀ M φ = {products[i, j]:.6g}, "
                         f"expected 0 within {tolerance:g}")


def _show(label) -> str:
    """A label as the user wrote it: 7 or 'P7' (not np.int64(7))."""
    return repr(label.item() if isinstance(label, np.generic) else label)


def _label_key(label):
    """Labels compare as integers when they are integers (7, np.int64(7), "7"), else as text."""
    if isinstance(label, (int, np.integer)) and not isinstance(label, bool):
        return int(label)
    text = str(label).strip()
    try:
        return int(text)
    except ValueError:
        return text


def _labels(values: list[str]) -> np.ndarray:
    keys = [_label_key(v) for v in values]
    if all(isinstance(k, int) for k in keys):
        return np.array(keys, dtype=np.int64)
    return np.array([str(v).strip() for v in values])


# ---------------------------------------------------------------------------------- reading
def read_modes(path) -> ModalTable:
    """A :class:`ModalTable` from a NetCDF file (``.nc``, ``.nc4``, ``.h5``) or a CSV directory
    (``frequencies.csv``, ``shapes.csv``, ``nodes.csv``); InputError naming the file, the row and
    the value of anything wrong."""
    path = Path(path)
    if path.suffix.lower() in NETCDF_SUFFIXES:
        return _read_netcdf(path)
    if path.is_dir():
        return _read_csv_directory(path)
    if path.name in (FREQUENCIES_FILE, SHAPES_FILE, NODES_FILE) and path.is_file():
        return _read_csv_directory(path.parent)
    raise InputError(f"{path}: not a modal table: expected a directory holding {FREQUENCIES_FILE}, {SHAPES_FILE} "
                     f"and {NODES_FILE}, or a NetCDF file ({', '.join(NETCDF_SUFFIXES)})")


class _CsvTable:
    """The columns of one CSV file as text, with the file's line number of every row."""

    def __init__(self, path: Path, required: Sequence[str], optional: Sequence[str] = ()):
        self.path = path
        if not path.exists():
            raise InputError(f"{path}: no such file (a modal table directory holds {FREQUENCIES_FILE}, "
                             f"{SHAPES_FILE} and {NODES_FILE})")
        lines = csv_lines(path, "modal table", str(path), encoding="utf-8-sig")
        if not lines:
            raise InputError(f"{path}: empty file; expected a header row {','.join(required)}")
        header_line, header = lines[0]
        self.header = [h.strip().lower() for h in header]
        missing = [c for c in required if c not in self.header]
        if missing:
            raise InputError(f"{path}, row {header_line}: header {header}: missing column(s) {missing}; expected "
                             f"{','.join(required)}" + (f"[,{','.join(optional)}]" if optional else ""))
        repeated = sorted({h for h in self.header if self.header.count(h) > 1})
        if repeated:
            raise InputError(f"{path}, row {header_line}: column(s) {repeated} given twice")
        width = len(self.header)
        for line, row in lines[1:]:
            if len(row) != width:
                raise InputError(f"{path}, row {line}: expected {width} values ({','.join(self.header)}), got "
                                 f"{len(row)}")
        self.lines = np.array([line for line, _ in lines[1:]], dtype=np.int64)
        self.rows = [row for _, row in lines[1:]]
        if not self.rows:
            raise InputError(f"{path}: no data rows after the header")

    def has(self, column: str) -> bool:
        return column in self.header

    def text(self, column: str) -> list[str]:
        k = self.header.index(column)
        return [row[k].strip() for row in self.rows]

    def floats(self, column: str, allow_empty: bool = False) -> np.ndarray:
        """A column as floats: an empty cell is NaN where allowed, an error otherwise."""
        out = np.empty(len(self.rows))
        for j, cell in enumerate(self.text(column)):
            if cell == "" and allow_empty:
                out[j] = np.nan
                continue
            try:
                out[j] = float(cell)
            except ValueError:
                raise InputError(f"{self.path}, row {self.lines[j]}: {column} = {cell!r} is not a number") from None
            if not allow_empty and not math.isfinite(out[j]):
                raise InputError(f"{self.path}, row {self.lines[j]}: {column} = {cell!r}: expected a finite number")
        return out

    def integers(self, column: str) -> np.ndarray:
        out = np.empty(len(self.rows), dtype=np.int64)
        for j, cell in enumerate(self.text(column)):
            try:
                out[j] = int(cell)
            except ValueError:
                raise InputError(f"{self.path}, row {self.lines[j]}: {column} = {cell!r}: expected an integer mode "
                                 f"number") from None
        return out

    def first_repeat(self, keys: list) -> tuple[int, int] | None:
        """(row of the first occurrence, row of the repeat) of the first repeated key, or None."""
        seen: dict = {}
        for j, key in enumerate(keys):
            if key in seen:
                return int(self.lines[seen[key]]), int(self.lines[j])
            seen[key] = j
        return None


def _read_csv_directory(directory: Path) -> ModalTable:
    freq = _CsvTable(directory / FREQUENCIES_FILE, ("mode", "frequency_hz", "damping_ratio"), ("kind",))
    modes = freq.integers("mode")
    repeat = freq.first_repeat(modes.tolist())
    if repeat:
        raise InputError(f"{freq.path}, row {repeat[1]}: mode {modes[freq.lines.tolist().index(repeat[1])]} is "
                         f"given again (first in row {repeat[0]})")
    frequencies = freq.floats("frequency_hz")
    damping = freq.floats("damping_ratio")
    for j in range(modes.size):
        if not frequencies[j] > 0:
            raise InputError(f"{freq.path}, row {freq.lines[j]}: mode {modes[j]}: "
                             f"frequency_hz = {float(frequencies[j])!r}: expected a positive frequency [Hz]")
        if not 0 <= damping[j] < 1:
            raise InputError(f"{freq.path}, row {freq.lines[j]}: mode {modes[j]}: "
                             f"damping_ratio = {float(damping[j])!r}: expected a ratio in [0, 1)")
    kinds = tuple(freq.text("kind")) if freq.has("kind") else None

    nodes = _CsvTable(directory / NODES_FILE, ("node", "x", "y", "z"))
    node_text = nodes.text("node")
    labels = _labels(node_text)
    repeat = nodes.first_repeat([_label_key(v) for v in node_text])
    if repeat:
        raise InputError(f"{nodes.path}, row {repeat[1]}: node {node_text[nodes.lines.tolist().index(repeat[1])]!r} "
                         f"is given again (first in row {repeat[0]})")
    xyz = np.column_stack([nodes.floats(c) for c in ("x", "y", "z")])

    shapes_csv = _CsvTable(directory / SHAPES_FILE, ("mode", "node", "ux", "uy", "uz"), ROTATIONS)
    shape_modes = shapes_csv.integers("mode")
    shape_nodes = [_label_key(v) for v in shapes_csv.text("node")]
    values = np.column_stack([shapes_csv.floats(c) if c in ("ux", "uy", "uz")
                              else (shapes_csv.floats(c, allow_empty=True) if shapes_csv.has(c)
                                    else np.full(len(shape_nodes), np.nan)) for c in DOF_NAMES])
    inf = np.isinf(values)
    if inf.any():
        j, c = np.argwhere(inf)[0]
        raise InputError(f"{shapes_csv.path}, row {shapes_csv.lines[j]}: {DOF_NAMES[c]} = {float(values[j, c])!r}: "
                         f"expected a finite number (or an empty cell for an absent rotation)")
    mode_position = {int(k): j for j, k in enumerate(modes)}
    node_position = {_label_key(v): j for j, v in enumerate(labels.tolist())}
    shapes = np.full((modes.size, labels.size, 6), np.nan)
    filled = np.zeros((modes.size, labels.size), dtype=np.int64)  # line number + 1 of the row that set it
    for j in range(len(shape_nodes)):
        line = int(shapes_csv.lines[j])
        k = mode_position.get(int(shape_modes[j]))
        if k is None:
            raise InputError(f"{shapes_csv.path}, row {line}: mode {shape_modes[j]} is not in {freq.path.name}")
        i = node_position.get(shape_nodes[j])
        if i is None:
            raise InputError(f"{shapes_csv.path}, row {line}: node {shape_nodes[j]!r} is not in {nodes.path.name}")
        if filled[k, i]:
            raise InputError(f"{shapes_csv.path}, row {line}: mode {shape_modes[j]}, node {shape_nodes[j]!r} is "
                             f"given again (first in row {filled[k, i]})")
        filled[k, i] = line
        shapes[k, i] = values[j]
    if not filled.all():
        k, i = np.argwhere(filled == 0)[0]
        count = int((filled[k] == 0).sum())
        raise InputError(f"{shapes_csv.path}: mode {modes[k]} has no shape at node {_show(labels[i])} of "
                         f"{nodes.path.name}" + (f" (and at {count - 1} more nodes)" if count > 1 else "")
                         + ("" if filled[k].any() else f": mode {modes[k]} is missing from {shapes_csv.path.name}"))
    return ModalTable(frequencies, damping, shapes, labels, xyz, modes, kinds, source=str(directory))


def _read_netcdf(path: Path) -> ModalTable:
    from trainbridge.results import read_dataset

    ds = read_dataset(path)
    for name, dims in (("frequency_hz", ("mode",)), ("damping_ratio", ("mode",)),
                       ("shape", ("mode", "node", "component")), ("x", ("node",)), ("y", ("node",)),
                       ("z", ("node",))):
        if name not in ds.variables:
            raise InputError(f"{path}: variable {name!r} missing; a modal table holds frequency_hz(mode), "
                             f"damping_ratio(mode), shape(mode, node, component) and x, y, z(node)")
        if ds[name].dims != dims:
            raise InputError(f"{path}: variable {name!r} has dimensions {ds[name].dims}, expected {dims}")
    components = [str(c) for c in ds["component"].values] if "component" in ds.coords else []
    unknown = [c for c in components if c not in DOF_NAMES]
    if unknown or len(set(components)) != len(components) or not {"ux", "uy", "uz"} <= set(components):
        raise InputError(f"{path}: coordinate 'component' = {components}: expected distinct names of "
                         f"{list(DOF_NAMES)} including ux, uy, uz")
    n_modes, n_nodes = ds.sizes["mode"], ds.sizes["node"]
    numbers = np.asarray(ds["mode"].values) if "mode" in ds.coords else np.arange(1, n_modes + 1)
    labels = _labels(list(np.asarray(ds["node"].values).tolist())) if "node" in ds.coords \
        else np.arange(n_nodes)
    raw = np.asarray(ds["shape"].values, dtype=float)
    shapes = np.full((n_modes, n_nodes, 6), np.nan)
    for j, c in enumerate(components):
        shapes[:, :, DOF_NAMES.index(c)] = raw[:, :, j]
    frequencies = np.asarray(ds["frequency_hz"].values, dtype=float)
    damping = np.asarray(ds["damping_ratio"].values, dtype=float)
    for k in range(n_modes):
        if not (math.isfinite(frequencies[k]) and frequencies[k] > 0):
            raise InputError(f"{path}: frequency_hz[mode={numbers[k]}] (index {k}) = {float(frequencies[k])!r}: "
                             f"expected a positive finite frequency [Hz]")
        if not 0 <= damping[k] < 1:
            raise InputError(f"{path}: damping_ratio[mode={numbers[k]}] (index {k}) = {float(damping[k])!r}: "
                             f"expected a ratio in [0, 1)")
    kinds = tuple(str(v) for v in ds["kind"].values) if "kind" in ds.variables else None
    xyz = np.column_stack([np.asarray(ds[c].values, dtype=float) for c in ("x", "y", "z")])
    return ModalTable(frequencies, damping, shapes, labels, xyz, numbers, kinds, source=str(path))


# ---------------------------------------------------------------------------------- writing
def write_modes(table: ModalTable, path) -> Path:
    """Write ``table`` to a NetCDF file (``.nc``, ``.nc4``, ``.h5``) or, for any other path, a CSV
    directory (created if needed). Numbers are written exactly (17 significant digits); an absent
    rotation is an empty cell / NaN. Returns the path."""
    path = Path(path)
    if path.suffix.lower() in NETCDF_SUFFIXES:
        return _write_netcdf(table, path)
    if path.exists() and not path.is_dir():
        raise InputError(f"{path}: exists and is not a directory; a CSV modal table is a directory (or give a "
                         f"{'/'.join(NETCDF_SUFFIXES)} file name)")
    path.mkdir(parents=True, exist_ok=True)
    labels = [str(v) for v in table.node_labels.tolist()]

    def number(x: float) -> str:
        return "" if math.isnan(x) else repr(float(x))

    kind = table.kinds is not None
    rows = [["mode", "frequency_hz", "damping_ratio"] + (["kind"] if kind else [])]
    for k in range(table.n_modes):
        rows.append([str(table.mode_numbers[k]), number(table.frequencies[k]), number(table.damping[k])]
                    + ([table.kinds[k]] if kind else []))
    _write_csv(path / FREQUENCIES_FILE, rows)
    rows = [["node", "x", "y", "z"]] + [[labels[i]] + [number(v) for v in table.coordinates[i]]
                                         for i in range(table.n_nodes)]
    _write_csv(path / NODES_FILE, rows)
    rows = [["mode", "node", *DOF_NAMES]]
    for k in range(table.n_modes):
        mode = str(table.mode_numbers[k])
        rows.extend([mode, labels[i]] + [number(v) for v in table.shapes[k, i]] for i in range(table.n_nodes))
    _write_csv(path / SHAPES_FILE, rows)
    return path


def _write_csv(path: Path, rows: list[list[str]]) -> None:
    # beside the final name, then renamed: a reader never sees half a file
    tmp = path.with_name(f".{path.name}.{os.getpid()}.partial")
    with open(tmp, "w", newline="", encoding="utf-8") as handle:
        csv.writer(handle, lineterminator="\n").writerows(rows)
    os.replace(tmp, path)


def _write_netcdf(table: ModalTable, path: Path) -> Path:
    import xarray as xr

    from trainbridge.results import write_dataset_atomic

    labels = table.node_labels
    ds = xr.Dataset(
        {"frequency_hz": ("mode", table.frequencies, {"units": "Hz", "long_name": "natural frequency"}),
         "damping_ratio": ("mode", table.damping, {"units": "1", "long_name": "modal damping ratio"}),
         "shape": (("mode", "node", "component"), table.shapes,
                   {"long_name": "mass-normalised mode shape (m or rad per unit modal coordinate, NaN: absent)"}),
         "x": ("node", table.coordinates[:, 0], {"units": "m"}),
         "y": ("node", table.coordinates[:, 1], {"units": "m"}),
         "z": ("node", table.coordinates[:, 2], {"units": "m"})},
        coords={"mode": table.mode_numbers, "node": labels if labels.dtype.kind in "iu" else labels.astype(str),
                "component": list(DOF_NAMES)},
        attrs={"title": "trainbridge modal table", "conventions": "docs/conventions.md, docs/external-bridges.md"})
    if table.kinds is not None:
        ds["kind"] = ("mode", np.array(table.kinds, dtype=str))
    return write_dataset_atomic(ds, path)


# ---------------------------------------------------------------------------------- export
def bridge_table(bridge, n_modes: int, nodes: Sequence[int] | None = None) -> ModalTable:
    """The table of ``bridge``'s lowest ``n_modes`` modes at ``nodes`` (default: every track-line
    node, in track order): mass-normalised shapes (zero at fixed DOFs), each mode's Rayleigh
    damping ratio, node labels = our node numbers."""
    from trainbridge.bridge import rayleigh_modal_damping

    if nodes is None:
        nodes = list(dict.fromkeys(n for line in bridge.track_lines for n in line.nodes))
    nodes = [int(n) for n in nodes]
    for n in nodes:
        bridge.check_node(n, "export_modes node")
    modes = bridge.modes(n_modes)
    model = bridge.model
    free = np.asarray(model.dof_map)[6 * np.asarray(nodes)[:, None] + np.arange(6)]  # (k, 6), -1 fixed
    shapes = np.zeros((modes.frequencies.size, len(nodes), 6))
    held = free >= 0
    shapes[:, held] = np.asarray(modes.shapes)[free[held]].T
    return ModalTable(modes.frequencies, rayleigh_modal_damping(bridge, modes.frequencies), shapes,
                      np.asarray(nodes, dtype=np.int64), bridge.node_coordinates[nodes], np.arange(1, n_modes + 1),
                      tuple(modes.kinds), source=f"bridge {bridge.name!r}")


def export_modes(bridge, n_modes: int, path, nodes: Sequence[int] | None = None) -> ModalTable:
    """Write the modal table of our own ``bridge`` (:func:`bridge_table`) to ``path`` (NetCDF
    file or CSV directory, as :func:`write_modes`); returns the table."""
    table = bridge_table(bridge, n_modes, nodes)
    write_modes(table, path)
    return table


def nodal_mass_matrix(bridge, nodes: Sequence[int]):
    """The mass matrix of ``bridge`` at ``nodes`` (6 DOFs each, table order, zero at fixed DOFs),
    scipy sparse: what :meth:`ModalTable.check_mass_normalised` takes. Exact for the normalisation
    of an exported table when ``nodes`` hold every mass of the model."""
    import scipy.sparse as sparse

    free = np.asarray(bridge.model.dof_map)[6 * np.asarray(nodes, dtype=np.int64)[:, None] + np.arange(6)].reshape(-1)
    held = np.flatnonzero(free >= 0)
    select = sparse.csr_matrix((np.ones(held.size), (held, free[held])), shape=(free.size, bridge.model.n_free))
    return (select @ bridge.mass_matrix() @ select.T).tocsr()


__all__ = ["ModalTable", "bridge_table", "export_modes", "nodal_mass_matrix", "read_modes", "write_modes"]
