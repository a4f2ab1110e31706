"""The result of a train–bridge simulation, and its lossless, atomic results files.

A :class:`Result` holds the common time grid and every history the analysis produced: wheel–rail
forces per wheel, the deck motion and the rail excitation under every wheelset, the recorded
bridge nodes (and, optionally, their displacement under the same loads applied statically), every
vehicle's DOF histories and car-body floor accelerations, and the record of the iteration
(residuals per pass, relaxation factors, pass count, wall times).

Results files
-------------
:meth:`Result.save` picks the format by the suffix:

- ``.nc``, ``.nc4``, ``.h5``: a self-describing, labelled NetCDF4/HDF5 file, the layout of
  :meth:`Result.to_dataset` (written with h5py in NetCDF4's conventions, :mod:`trainbridge._netcdf`,
  at about the cost of copying the arrays; :meth:`Result.load` reads it with h5py too, without
  importing xarray; :func:`read_dataset` with xarray). Any NetCDF4 or HDF5 reader (NetCDF-C's
  ``ncdump`` included) sees the dimensions, coordinates, units and long names; the metadata is
  JSON in the attribute ``metadata``, the scenario text in ``scenario``.
- ``.npz``: NumPy's zip of the same variables as arrays, with their dimensions and attributes (the
  NetCDF file's, JSON-encoded as there) in the JSON array ``header`` (no extra dependency; format
  version 4; :func:`read_dataset` gives the same Dataset as for the NetCDF file). Files of the
  versions before (the ``.npz``'s own header and arrays) still load.

Both formats are written from one layout, :meth:`Result.to_dataset`, and read back through one
reader, :meth:`Result.from_dataset`; what they hold is described once, in
:mod:`trainbridge._result_schema` (every array's dimensions, kind, unit, long name, history group,
whether it may be absent, and how it is stored in parts of one unit each).

The result schema
-----------------
:class:`Result` (and :class:`VehicleHistory`) is a thin typed view over one store, a plain
mapping (the instance's namespace, ``vars(result)``) of every field of the schema
(:data:`~trainbridge._result_schema.FIELDS`, ``VEHICLE_FIELDS``) to its array in the schema's
joined layout (one array a field, of the field's dimensions). Its typed attributes
(``result.forces``, ``result.record_nodes`` ...) are properties made from the table
(``_typed_view``), each returning the stored array itself (no copy) and settable; the constructor
takes them by keyword (required unless the schema makes them optional), and
``dataclasses.replace`` / ``fields`` work as on a dataclass. :meth:`Result.to_dataset` (the CF
layout: parts of one unit each, the coordinates from ``LABELS``) and both files are derived from
the schema and the store; nothing in the class names a field. What is
not an array of the schema is an ordinary attribute beside them: the vehicles (views of their
own), the iteration record, the metadata, the load effects (their own labelled layout,
:mod:`trainbridge.load_effects`), ``speed_history``, ``omitted_histories`` and
``history_precision``. The store is a plain mapping and not an :class:`xarray.Dataset` (which
``to_dataset`` builds on demand): measured in one run, interleaved, 5 repetitions, load 8.6-8.9
on 2 cores, on the two-car run of the results tests (a 2.4 s run), :meth:`Result.assemble` took
0.35-0.63 ms (a dataclass of plain attributes: 0.36-0.56 ms; the rail excitation's sum is most of
it) where building a Dataset of the same arrays took 8-23 ms, and the 227 array reads that
``check_result`` and the sweep's ``case_peaks`` make took 0.15-0.42 ms through the properties
(plain attributes: 0.02-0.19 ms) against 4-7 ms through a Dataset's variables, the two taking
80-140 ms in all. A Result being built or edited may also hold arrays whose sizes do not agree
yet (a Dataset refuses them).

Both keep every array bit for bit (dtype and shape) at the default ``precision="float64"``. Every
file is written atomically: under a hidden temporary name in the same directory
(``.<name>.<pid>.<random>.partial``, which matches no results suffix), flushed to disk with
``fsync`` and renamed over the final name, so a crash never leaves a half-written file under the
final name and an older file there stays intact until the new one is complete. :meth:`Result.load`
recognises the format from the file's first bytes (the HDF5 or zip signature), not from its name,
and turns a truncated, corrupt or foreign file into an :class:`~trainbridge.errors.InputError` that
names the file. What it reads is checked before it is used: a regular file only, no HDF5 external
storage, external links or virtual datasets (:func:`trainbridge._files.check_hdf5`: a results file
never reads another file), every array of the dimensions and kind :data:`RESULT_LAYOUT` gives, the
iteration record and the metadata keys the package reads of their types.

What a file holds (:meth:`Result.save` options, also the scenario's ``[output]`` keys)
--------------------------------------------------------------------------------------
- ``channels``: the history groups of :data:`HISTORY_GROUPS` to keep (default all): ``"deck"``
  (the record nodes' displacement, acceleration and quasi-static displacement: the deck checks),
  ``"wheel_forces"`` (running safety), ``"contact"`` (deck motion and rail excitation under every
  wheelset), ``"vehicles"`` (DOF histories and car-body floor accelerations: comfort),
  ``"iteration"`` (residuals and relaxation factors per pass). Always kept: the time, the speed
  and step, the wheelset positions, the static wheel forces, the record node ids, the vehicles'
  names, DOF labels and floor points, the iteration's scalars and the metadata. A file with fewer
  groups loads as a :class:`Result` whose missing arrays are None and whose ``omitted_histories``
  names the groups; a check that needs one is not evaluated ("the results file holds no ...").
- ``precision="float32"``: the history groups stored as float32 (half the bytes; 7 significant
  digits, far finer than the model's accuracy); the axes, static forces and metadata stay
  float64. The file says so (attribute ``precision``); :meth:`Result.load` gives float64 arrays
  back (holding the float32 values) and ``Result.history_precision`` is then ``"float32"``.
- ``compress=True``: NetCDF variables of 4 KiB or more stored with the shuffle filter, zlib level
  1 and a Fletcher-32 checksum per chunk (HDF5 then reports a damaged chunk on reading instead of
  returning wrong numbers): 0.4-0.7 of the raw size for an order of magnitude more write time
  (:data:`COMPRESSION`; 15x on the bundled ICE3 example, bench/README.md); ``.npz`` deflated. Off by default: an
  uncompressed file costs about what copying its arrays in memory costs (bench/README.md "Writing results").
"""

from __future__ import annotations

import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

# units strings: UDUNITS-2 and pint syntax at once (trainbridge._cf)
from trainbridge._cf import CF_CONVENTIONS, cf_unit
from trainbridge._files import write_atomic
from trainbridge.errors import InputError

from trainbridge._result_schema import (DECK_CHANNELS, FIELDS, FIXED_SIZES, FLOOR_COORDINATES, FLOOR_DIRECTIONS,
                                       FORCE_CHANNELS, LABELS, NODE_COMPONENTS, NODE_PARTS, VEHICLE_FIELDS,
                                       Field, dof_parts, join_parts, part_names, split_variables)

NETCDF_SUFFIXES = (".nc", ".nc4", ".h5")
RESULT_SUFFIXES = NETCDF_SUFFIXES + (".npz",)
FORMAT_NAME = "trainbridge.Result"
#: 1: the npz files before the labelled layout; 2: NetCDF histories of several units in one variable
#: (``units_by_<dim>``); 3: CF layout, one unit a variable (docs/export.md); 4: the ``.npz`` holds
#: the variables and attributes of the NetCDF layout (the NetCDF files as in 3). All still read.
FORMAT_VERSION = 4

#: The history groups a results file may hold (``channels``), with what each holds.
HISTORY_GROUPS = {
    "deck": "displacement, acceleration and quasi-static displacement of the record nodes (the deck checks)",
    "wheel_forces": "wheel-rail forces of every wheelset (running safety)",
    "contact": "deck motion and rail excitation under every wheelset",
    "vehicles": "DOF histories u, v, a and car-body floor accelerations of every vehicle (comfort)",
    "iteration": "residuals and relaxation factors per pass of the coupling iteration",
}
#: The parts of a node history in a results file, one unit each: (name, columns of NODE_COMPONENTS, base unit).
_NODE_PARTS = NODE_PARTS
#: Result attributes of the groups held by the Result itself (the vehicles' arrays are per vehicle).
_GROUP_ARRAYS = {group: tuple(name for name, f in FIELDS.items() if f.group == group)
                 for group in ("deck", "wheel_forces", "contact")}
_VEHICLE_HISTORIES = tuple(key for key, f in VEHICLE_FIELDS.items() if f.group == "vehicles")
#: Storage precisions of the history groups.
PRECISIONS = ("float64", "float32")

#: Encoding of the larger NetCDF variables (``compress=True``; off by default). Measured on a typical
#: run (24 m girder, 8-car ICE3 train at 250 km/h, 17 record nodes, 2 floor points per car, 56 MB
#: of float64 histories; the simulation itself took 1.1 s): with a German low-disturbance track
#: the file is 0.70 of the raw size (smooth track: 0.39) and takes 1.0 s to write against 0.34 s
#: uncompressed, 0.7 s to read against 0.3 s. Shuffle (bytes of equal significance together)
#: gains a few per cent over zlib alone at no cost; level 4 saves 1 % more for 30 % more time,
#: level 9 1 % for 4x the time: the noise in the low bits of the doubles is what limits every
#: level. Fletcher-32 costs about 5 % and turns a damaged chunk into a read error instead of
#: wrong numbers. Variables under 4 KiB stay contiguous and unfiltered (chunking costs more than
#: it saves there). Measured again on the bundled ICE3 example (124 MB of histories, written with
#: h5py, bench/README.md "Writing results"): 0.62 of the size for 15x the uncompressed write time.
COMPRESSION = {"zlib": True, "complevel": 1, "shuffle": True, "fletcher32": True}
_COMPRESS_MIN_BYTES = 4096

_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
_ZIP_SIGNATURE = b"PK\x03\x04"
_NETCDF3_SIGNATURES = (b"CDF\x01", b"CDF\x02", b"CDF\x05")


#: What a results file holds (derived from :data:`trainbridge._result_schema.FIELDS` and
#: ``VEHICLE_FIELDS``, the one schema of both formats): every array of a :class:`Result` with its
#: dimensions (those of :meth:`Result.to_dataset`; ``dof`` and ``floor_point`` are per vehicle)
#: and kind ("f" numbers, "i" integer values). The loaders refuse what does not fit, naming the
#: variable: a result is never read from strings, booleans or arrays of another shape.
RESULT_LAYOUT = {name: (f.dims, f.kind) for name, f in {**FIELDS, **VEHICLE_FIELDS}.items()}
_FIXED_SIZES = FIXED_SIZES


def _check_layout(items, source: str, n_vehicles: int, dof_counts: dict[int, int]) -> None:
    """InputError naming ``source`` and the variable unless every ``(label, key, value, vehicle)``
    (``key`` in :data:`RESULT_LAYOUT`, ``vehicle`` the index of the vehicle an array belongs to or
    None) holds numbers of the layout's dimensions, the shared dimensions of one length."""
    sizes: dict[str, tuple[int, str]] = {f"vehicle_{k}_dof": (n, f"vehicle_{k}_dof") for k, n in dof_counts.items()}
    for label, key, value, vehicle in items:
        if value is None:
            continue
        dims, kind = RESULT_LAYOUT[key]
        arr = value if isinstance(value, np.ndarray) else np.asarray(value)
        if arr.dtype.kind not in "fiu":
            what = {"U": "strings", "S": "strings", "O": "strings or objects", "b": "booleans",
                    "c": "complex numbers"}.get(arr.dtype.kind, f"values of type {arr.dtype}")
            raise InputError(f"{source}: variable {label!r} holds {what}; expected "
                             f"{'integers' if kind == 'i' else 'numbers'}")
        if arr.ndim != len(dims):
            raise InputError(f"{source}: variable {label!r} has shape {arr.shape}; expected {len(dims)} "
                             f"dimension(s) ({', '.join(dims) or 'a scalar'})")
        if (kind == "i" or not dims) and not np.all(np.isfinite(arr)):
            raise InputError(f"{source}: variable {label!r} holds a NaN or infinite value")
        if kind == "i" and arr.dtype.kind == "f" and not np.all(arr == np.round(arr)):
            raise InputError(f"{source}: variable {label!r} holds non-integer values; expected integers")
        for dim, n in zip(dims, arr.shape):
            if vehicle is not None and dim in ("dof", "floor_point"):
                dim = f"vehicle_{vehicle}_{dim}"
            want, where = ((_FIXED_SIZES[dim], "the layout") if dim in _FIXED_SIZES
                           else sizes.setdefault(dim, (n, label)))
            if n != want:
                raise InputError(f"{source}: variable {label!r} has {n} along dimension {dim!r}, where {where} "
                                 f"has {want}")
    n_time = sizes.get("time", (0, ""))[0]
    if n_time < 2:
        raise InputError(f"{source}: variable 'time' holds {n_time} sample(s); expected at least 2")
    for label, key, value, _ in items:
        if key in ("speed", "dt") and not float(np.asarray(value)) > 0:
            raise InputError(f"{source}: variable {label!r} is {float(np.asarray(value))!r}; expected a finite "
                             "value > 0")
        if key == "wheelset_vehicle" and value is not None and np.size(value) and \
                not (np.min(value) >= 0 and (n_vehicles == 0 or np.max(value) < n_vehicles)):
            raise InputError(f"{source}: variable {label!r} names vehicles outside 0 ... {n_vehicles - 1}")


def _check_iteration(record, source: str) -> None:
    """InputError unless ``record`` (a results file's iteration record) is a table of the fields of
    :class:`IterationRecord` with values of their types."""
    if record is None:
        return
    if not isinstance(record, dict):
        raise InputError(f"{source}: the iteration record is {type(record).__name__}; expected a JSON object")
    kinds = {"method": str, "scheme": str, "message": str, "converged": bool, "passes": int}
    for key, value in record.items():
        if key not in IterationRecord.__dataclass_fields__:
            raise InputError(f"{source}: iteration record: unknown key {key!r}")
        want = kinds.get(key)
        if key in _ITERATION_LISTS:
            ok = isinstance(value, (list, tuple)) and all(_is_number(v) for v in value)
        elif want is bool:
            ok = isinstance(value, bool)
        elif want is int:
            ok = isinstance(value, int) and not isinstance(value, bool)
        elif want is str:
            ok = isinstance(value, str)
        else:
            ok = _is_number(value)
        if not ok:
            expected = "a list of numbers" if key in _ITERATION_LISTS else (want or float).__name__
            raise InputError(f"{source}: iteration record: {key} is {type(value).__name__} "
                             f"{str(value)[:40]!r}; expected {expected}")
    missing = [k for k in ("method", "scheme") if k not in record]
    if missing:
        raise InputError(f"{source}: iteration record without {', '.join(missing)}")


#: The metadata keys the package reads back (checks, plots, the sweep), with the JSON types each may have.
_METADATA_TYPES = {"bridge_info": dict, "train_info": dict, "checks": dict, "case": dict, "bridge_subsystem": dict,
                   "train": (str, type(None)), "bridge": (str, type(None)), "method": str, "static_pass": str,
                   "scenario": str, "scenario_path": str, "package_version": str, "seed": (int, type(None)),
                   "front_at_t0": (int, float), "safety_processing": (str, dict, type(None))}
_CHECKS_TYPES = {"code": (str, type(None)), "limits": (dict, type(None)), "line_speed": (int, float, type(None)),
                 "safety_processing": (str, type(None))}


def _check_metadata(metadata, source: str) -> None:
    """InputError naming the key unless the metadata is a table whose keys the package reads have
    their types (``checks`` too: ``code`` a string, ``limits`` a table of numbers or strings)."""
    if not isinstance(metadata, dict):
        raise InputError(f"{source}: metadata is a JSON {type(metadata).__name__}; expected a JSON object")
    for table, types, prefix in ((metadata, _METADATA_TYPES, "metadata"),
                                 (metadata.get("checks") if isinstance(metadata.get("checks"), dict) else {},
                                  _CHECKS_TYPES, "metadata.checks")):
        for key, kind in types.items():
            kinds = kind if isinstance(kind, tuple) else (kind,)
            value = table.get(key)
            if key in table and (not isinstance(value, kinds) or (isinstance(value, bool) and bool not in kinds)):
                raise InputError(f"{source}: {prefix}.{key} is {type(value).__name__} {str(value)[:40]!r}; "
                                 f"expected {' or '.join(k.__name__ for k in kinds)}")
    limits = (metadata.get("checks") or {}).get("limits") or {}
    bad = [k for k, v in limits.items() if not (isinstance(v, (int, float, str)) and not isinstance(v, bool))]
    if bad:
        raise InputError(f"{source}: metadata.checks.limits.{str(bad[0])[:40]}: expected a number or a string "
                         "with a unit")


def _is_number(value) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))


def _column(attribute: str, spec: Field) -> property:
    """The typed attribute of one schema field: the value the view's store (the instance's
    namespace, ``vars(view)``) holds under ``attribute``, returned and set as it is (no copy, no
    conversion), documented from the field (``help(Result.forces)``: long name, dimensions, unit)."""

    def get(self):
        return self.__dict__[attribute]

    def set(self, value) -> None:
        self.__dict__[attribute] = value

    what = spec.long_name.format(k="k", name="its name", axis="x, y, z")  # the placeholders of a vehicle, the mesh
    shape = f" ({', '.join(spec.dims)})" if spec.dims else ""
    unit = f" [{spec.units()}]" if spec.base or spec.order else ""
    return property(get, set, doc=f"{what}{shape}{unit}; None when absent" if spec.optional else f"{what}{shape}{unit}")


def _annotation(spec: Field) -> str:
    kind = "float" if not spec.dims else "list[int]" if spec.listed else "np.ndarray"
    return f"{kind} | None" if spec.optional else kind


def _typed_view(schema: dict[str, Field], *, own_first: bool):
    """Class decorator: a dataclass whose fields are the class's own and one per entry of
    ``schema`` (after the own ones with ``own_first``, else before them, the required ones first),
    the schema's fields being typed attributes (:func:`_column`) of the instance's store. The
    constructor takes every field by keyword as a dataclass does, and ``dataclasses.replace`` /
    ``fields`` / ``vars`` work; a field is required unless the schema says it is optional (None)
    or ``listed`` (an empty list)."""

    def decorate(cls):
        own = dict(cls.__dict__.get("__annotations__", {}))
        columns = {}
        for name, spec in schema.items():
            attribute = spec.attribute or name
            columns[attribute] = _annotation(spec)
            if spec.listed:
                setattr(cls, attribute, field(default_factory=list))
            elif spec.optional:
                setattr(cls, attribute, None)
        required = [a for a, kind in columns.items() if " | None" not in kind and a not in cls.__dict__]
        columns = {a: columns[a] for a in required + [a for a in columns if a not in required]}  # required first
        cls.__annotations__ = {**own, **columns} if own_first else {**columns, **own}
        cls = dataclass(cls)
        for name, spec in schema.items():  # the dataclass keeps the defaults in its __init__
            setattr(cls, spec.attribute or name, _column(spec.attribute or name, spec))
        return cls

    return decorate


@dataclass
class IterationRecord:
    """What the coupling iteration did.

    ``force_residual[k]`` and ``deck_residual[k]`` are the fixed-point residuals of pass k+1: of
    the dynamic wheel forces, and of the deck motion under the wheels it implies (the bridge's
    response to the force residual; docs/subsystems.md "What converged means");
    ``relaxation[k]`` the factor (or the IQN-ILS step norm ratio) applied after it; wall times in
    seconds.
    """

    method: str
    scheme: str
    passes: int = 0
    converged: bool = False
    tolerance: float = 0.0
    force_residual: list[float] = field(default_factory=list)
    deck_residual: list[float] = field(default_factory=list)
    relaxation: list[float] = field(default_factory=list)
    wall_time_vehicles: float = 0.0
    wall_time_bridge: float = 0.0
    wall_time_total: float = 0.0
    message: str = ""

    def as_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


_ITERATION_LISTS = ("force_residual", "deck_residual", "relaxation")
#: Arrays a results file stores in parts of one unit each (:func:`_joined`).
_SPLIT_KEYS = tuple(name for name, spec in FIELDS.items() if spec.split is not None)


@_typed_view(VEHICLE_FIELDS, own_first=True)
class VehicleHistory:
    """DOF histories (n_samples, n_dofs) and floor accelerations (n_samples, k, 2) of one vehicle.

    ``floor_points`` (k, 2): x forward of the car-body CG, y left [m]; ``floor_accelerations``
    ``[..., 0]`` lateral, ``[..., 1]`` vertical [m/s²]. The arrays ``u``, ``v``, ``a``,
    ``floor_points`` and ``floor_accelerations`` (optional, None) are typed attributes made from
    :data:`trainbridge._result_schema.VEHICLE_FIELDS`, held in one store as :class:`Result`'s.
    """

    name: str
    dof_labels: list[str]
    if TYPE_CHECKING:  # the schema's attributes, made at import (_typed_view)
        def __getattr__(self, name: str) -> Any: ...

    def dof(self, label: str) -> np.ndarray:
        """Displacement history of one DOF by label (e.g. ``"car_body.Z"``)."""
        if label not in self.dof_labels:
            raise InputError(f"vehicle {self.name!r}: unknown DOF {label!r}; expected one of {self.dof_labels}")
        return self.u[:, self.dof_labels.index(label)]


_VEHICLE_ARRAYS = tuple(VEHICLE_FIELDS)


@_typed_view(FIELDS, own_first=False)
class Result:
    """Histories of one train crossing at one speed on the time grid ``time`` (n_samples,).

    Wheelsets are numbered from the train front over all vehicles; ``wheelset_vehicle[w]`` tells
    which vehicle wheelset ``w`` belongs to. Channels follow ``docs/conventions.md``:
    ``forces[..., :]`` = (P_left, P_right, H_left, H_right) [N], ``deck_motion`` and
    ``rail_excitation`` = (z, ż, z̈, θ, θ̇, θ̈, y, ẏ, ÿ) [m, rad, and their time derivatives].
    ``node_displacement`` / ``node_acceleration`` (n_samples, n_record, 6) follow
    ``record_nodes`` with components (ux, uy, uz, rx, ry, rz); ``static_node_displacement`` (same
    shape, optional) is the displacement of the record nodes under the same wheel loads applied
    statically at the same positions (the quasi-static pass, for the dynamic amplification);
    ``longitudinal_forces`` (n_samples, n_wheelsets, optional) the longitudinal force of every
    wheelset on the rails along +s [N] that the bridge carried (``longitudinal_force =
    "include"``, docs/variable-speed.md).

    Every array is a typed attribute made from :data:`trainbridge._result_schema.FIELDS` (the
    field's name, or its ``attribute``: ``record_nodes``), returned as it is stored, without a
    copy; the constructor takes them by keyword, required unless the schema makes them optional
    (module docstring, "The result schema").

    A Result read from a file written with fewer history groups (``save(channels=...)``) has None
    for the arrays of the groups named in ``omitted_histories``; ``missing_history(group)`` says
    why a group is absent, and the views (``force``, ``deck``, ``dynamic_forces``) raise an
    InputError naming it. ``history_precision`` is ``"float32"`` when the histories were stored so.
    """

    vehicles: list[VehicleHistory] = field(default_factory=list)
    iteration: IterationRecord | None = None
    metadata: dict[str, Any] = field(default_factory=dict)
    #: history groups (HISTORY_GROUPS) the results file this Result was read from did not hold
    omitted_histories: tuple[str, ...] = ()
    #: precision the histories were stored at ("float32": loaded as float64, holding float32 values)
    history_precision: str = "float64"
    #: trainbridge.load_effects.LoadEffects (sections, values, static_values) or None
    load_effects: Any = None
    #: (n_samples,) the train front's speed [m/s] per sample when it changes (trainbridge.motion;
    #: ``speed`` is then its speed at t = 0), None at constant speed; see :attr:`speeds`
    speed_history: np.ndarray | None = None
    if TYPE_CHECKING:  # the schema's attributes, made at import (_typed_view)
        def __getattr__(self, name: str) -> Any: ...

    @classmethod
    def assemble(cls, setup, forces: np.ndarray, deck: np.ndarray, *, record_nodes, vehicles, iteration,
                 bridge: str, train: str, node_displacement=None, node_acceleration=None,
                 longitudinal_forces=None) -> "Result":
        """The Result of one run of any solver on the time grid and wheelsets of ``setup`` (its
        ``time``, ``speed``, ``dt``, ``positions``, ``wheelset_vehicle``, ``static_forces``,
        ``irregularity`` and ``front0``): the wheel forces and the deck motion under the wheels,
        the rail excitation (deck motion + irregularity), the record nodes' histories (None without
        record nodes), the vehicles' histories, the iteration record and the metadata every run
        carries (bridge and train names, the front's abscissa at t = 0, the package version)."""
        record_nodes = list(record_nodes)
        recorded = bool(record_nodes)
        return cls(time=setup.time, speed=setup.speed, dt=setup.dt, wheelset_position=setup.positions,
                   wheelset_vehicle=setup.wheelset_vehicle, static_forces=setup.static_forces, forces=forces,
                   deck_motion=deck, rail_excitation=setup.irregularity + deck, record_nodes=record_nodes,
                   node_displacement=node_displacement if recorded else None,
                   node_acceleration=node_acceleration if recorded else None, vehicles=vehicles,
                   iteration=iteration, longitudinal_forces=longitudinal_forces,
                   metadata={"bridge": bridge, "train": train, "front_at_t0": setup.front0,
                             "package_version": package_version()})

    @classmethod
    def reference(cls, *, speed: float, dt: float, steps: int, static_forces: np.ndarray, wheelset_vehicle,
                  record_nodes, vehicles, metadata: dict[str, Any]) -> "Result":
        """A Result that carries what a run's reference does without the run: ``steps`` samples
        of ``dt`` at ``speed``, the wheelsets (``wheelset_vehicle``) at abscissa 0 under their
        ``static_forces`` (n_wheelsets, 4) as wheel forces, no deck motion or rail excitation,
        the ``record_nodes`` without histories, the ``vehicles`` and the ``metadata`` (what the
        sweep dataset reads of a case's reference file: its limits and the envelope's attributes)."""
        static_forces = np.asarray(static_forces, dtype=float)
        n = static_forces.shape[0]
        return cls(time=dt * np.arange(steps), speed=float(speed), dt=float(dt),
                   wheelset_position=np.zeros((steps, n)), wheelset_vehicle=np.asarray(wheelset_vehicle),
                   static_forces=static_forces, forces=np.broadcast_to(static_forces, (steps, n, 4)).copy(),
                   deck_motion=np.zeros((steps, n, len(DECK_CHANNELS))),
                   rail_excitation=np.zeros((steps, n, len(DECK_CHANNELS))), record_nodes=list(record_nodes),
                   vehicles=list(vehicles), metadata=metadata)

    @property
    def speeds(self) -> np.ndarray:
        """(n_samples,) the train speed [m/s] at every sample: :attr:`speed_history` when the speed
        changes (also read back from ``metadata["speed_history"]`` of a results file), else
        ``speed`` repeated."""
        if self.speed_history is not None:
            return np.asarray(self.speed_history, dtype=float)
        stored = self.metadata.get("speed_history") if isinstance(self.metadata, dict) else None
        if stored is not None and len(stored) == np.size(self.time):
            return np.asarray(stored, dtype=float)
        return np.full(np.size(self.time), float(self.speed))

    # ------------------------------------------------------------------ views
    @property
    def n_wheelsets(self) -> int:
        if self.forces is not None:
            return int(self.forces.shape[1])
        return int(np.size(self.wheelset_vehicle))

    @property
    def history_groups(self) -> tuple[str, ...]:
        """The history groups this Result holds (all of :data:`HISTORY_GROUPS` but the omitted)."""
        return tuple(g for g in HISTORY_GROUPS if g not in self.omitted_histories)

    def missing_history(self, group: str) -> str | None:
        """None when the Result holds the history group ``group``, else why not (for a check's
        "not evaluated" reason): the results file it was read from did not keep the group."""
        _groups([group])
        if group not in self.omitted_histories:
            return None
        kept = ", ".join(self.history_groups) or "none"
        return f"the results file holds no {group} histories (written with channels = [{kept}])"

    def require_history(self, group: str, what: str) -> None:
        """InputError ``"<what>: the results file holds no <group> histories ..."`` when the
        Result lacks the history group ``group``."""
        reason = self.missing_history(group)
        if reason is not None:
            raise InputError(f"{what}: {reason}")

    def force(self, channel: str) -> np.ndarray:
        """One wheel-force channel for every wheelset, (n_samples, n_wheelsets)."""
        self.require_history("wheel_forces", f"wheel force {channel}")
        return self.forces[:, :, _index(channel, FORCE_CHANNELS)]

    def deck(self, channel: str) -> np.ndarray:
        """One deck-motion channel under every wheelset, (n_samples, n_wheelsets)."""
        self.require_history("contact", f"deck motion {channel}")
        return self.deck_motion[:, :, _index(channel, DECK_CHANNELS)]

    @property
    def dynamic_forces(self) -> np.ndarray:
        """Wheel forces minus their static values."""
        self.require_history("wheel_forces", "dynamic wheel forces")
        return self.forces - self.static_forces[None, :, :]

    def to_dataframe(self, group: str = "deck"):
        """One history group as a long :class:`pandas.DataFrame`, one row per sample and label.

        ``"deck"`` (default): index (time, node, component), columns ``node_displacement``,
        ``node_acceleration`` and, when computed, ``static_node_displacement``;
        ``"wheel_forces"``: index (time, wheelset, wheel_force), column ``forces`` (the
        longitudinal forces, one a wheelset: ``history_frame``);
        ``"contact"``: index (time, wheelset, deck_channel), columns ``deck_motion``,
        ``rail_excitation``. (``to_dataset().to_dataframe()`` would form the product of every
        dimension of the run, and none at all when one is empty, as the DOFs of moving forces.)
        """
        if group not in _GROUP_ARRAYS:
            raise InputError(f"to_dataframe: group {group!r}; expected one of {', '.join(_GROUP_ARRAYS)} "
                             f"(the vehicles' histories: Result.to_dataset(), variables vehicle_<k>_*)")
        self.require_history(group, "to_dataframe")
        names = [n for n in _GROUP_ARRAYS[group] if getattr(self, n) is not None and len(FIELDS[n].dims) == 3]
        if not names:
            raise InputError(f"to_dataframe: the result has no {group} histories (no record nodes)")
        import pandas as pd

        first, second = {"deck": (("node", list(self.record_nodes)), ("component", NODE_COMPONENTS)),
                         "wheel_forces": (("wheelset", range(self.n_wheelsets)), ("wheel_force", FORCE_CHANNELS)),
                         "contact": (("wheelset", range(self.n_wheelsets)), ("deck_channel", DECK_CHANNELS))}[group]
        index = pd.MultiIndex.from_product([self.time, list(first[1]), list(second[1])],
                                           names=["time", first[0], second[0]])
        data = {name: np.asarray(getattr(self, name)).reshape(-1) for name in names}
        if first[0] == "wheelset":  # the vehicle of each wheelset, as the labelled layout's coordinate
            data = {"wheelset_vehicle": np.tile(np.repeat(np.asarray(self.wheelset_vehicle), len(second[1])),
                                                self.time.size), **data}
        return pd.DataFrame(data, index=index)

    def history_frame(self, groups=None, *, layout: str = "wide", every: int = 1):
        """The histories as a :class:`pandas.DataFrame` (:func:`trainbridge.tables.history_frame`):
        ``layout="wide"`` one row per time step (index ``time [s]``, one column per channel, the
        unit in its name: ``"node 8 uz displacement [m]"``), ``"long"`` one row per time step and
        channel with ``unit`` and ``value`` columns. ``groups``: some of
        :data:`trainbridge.tables.FRAME_GROUPS` (None: all the result holds); ``every``: every
        N-th time step. A run of moving forces gives n_samples rows like any other."""
        from trainbridge.tables import history_frame

        return history_frame(self, groups, layout=layout, every=every)

    # ------------------------------------------------------------------ labelled form
    def to_dataset(self, *, channels=None, precision: str = "float64"):
        """The result as a self-describing, labelled :class:`xarray.Dataset`.

        Dimensions: ``time``; ``wheelset`` (with coordinate ``wheelset_vehicle``); ``wheel_force``
        (P_left … H_right); ``deck_channel`` (z … y_ddot); ``node`` (the record node ids);
        ``component`` (ux … rz); ``vehicle`` (coordinate ``vehicle_name``); per vehicle k (0-based,
        as in ``wheelset_vehicle``) ``vehicle_<k>_dof`` (its DOF labels), ``vehicle_<k>_floor_point``,
        with ``floor_direction`` (lateral, vertical) and ``floor_coordinate`` (x, y); and
        ``iteration_pass`` / ``iteration_update`` for the residuals and relaxation factors per
        pass; ``translation`` (ux, uy, uz), ``rotation`` (rx, ry, rz) and per vehicle
        ``vehicle_<k>_translation_dof`` / ``vehicle_<k>_rotation_dof`` for the parts of one unit
        each. The CF conventions (``Conventions = "CF-1.10"``): every variable of real numbers has
        one ``units`` that UDUNITS-2 and pint parse (``m s^-2``) and a ``long_name``, so a history
        whose channels differ in unit is stored in parts (``node_displacement_translation`` /
        ``_rotation``, ``deck_motion_<channel>``, ``vehicle_<k>_u_translation`` / ``_rotation``;
        :meth:`from_dataset` joins them; docs/export.md); the bridge mesh, when known, as
        ``mesh``, ``mesh_node_x/y/z``, ``mesh_element_nodes`` and the record nodes' ``node_x/y/z``.
        Dataset attributes: ``Conventions``, ``format``, ``format_version``, ``trainbridge_version``, ``metadata``
        (JSON), ``iteration`` (JSON of the iteration record's scalars) and, when
        ``metadata["scenario"]`` is a string, ``scenario`` (the scenario text); ``history_groups``
        and ``omitted_histories`` (the groups kept and left out) and ``precision``.

        ``channels``: the history groups to keep (:data:`HISTORY_GROUPS`; None: all the Result
        holds); ``precision``: ``"float64"`` or ``"float32"`` for the history groups (module
        docstring).
        """
        import xarray as xr

        coords, variables, attrs = self._labelled(channels, precision)
        try:
            return xr.Dataset(variables, coords=coords, attrs=attrs)
        except ValueError as err:  # arrays whose shapes disagree with each other or with record_nodes
            raise InputError(f"result: inconsistent array shapes ({err})") from None

    def _labelled(self, channels=None, precision: str = "float64"):
        """The labelled layout of :meth:`to_dataset` as plain (coords, variables, attrs) dicts of
        ``name -> (dims, values, attrs)`` (the NetCDF writer takes them without xarray)."""
        groups = _groups(channels)
        kept = [g for g in groups if g not in self.omitted_histories]
        if precision not in PRECISIONS:
            raise InputError(f"precision: expected one of {', '.join(PRECISIONS)}, got {precision!r}")
        cast = _caster(precision)

        n_vehicles = len(self.vehicles)
        labels = {dim: (dim, np.array(names), {"long_name": long_name}) for dim, (names, long_name) in LABELS.items()}
        coords: dict[str, Any] = {
            "time": ("time", self.time, {"units": "s", "long_name": FIELDS["time"].long_name, "standard_name": "time",
                                         "axis": "T"}),
            "wheelset": ("wheelset", np.arange(self.n_wheelsets),
                         {"long_name": "wheelset number from the train front (0-based, over all vehicles)"}),
            "wheelset_vehicle": ("wheelset", self.wheelset_vehicle,
                                 {"long_name": FIELDS["wheelset_vehicle"].long_name}),
            "wheel_force": labels["wheel_force"], "deck_channel": labels["deck_channel"],
            "node": ("node", np.asarray(list(self.record_nodes), dtype=np.int64),
                     {"long_name": FIELDS["node"].long_name}),
            "component": labels["component"], "translation": labels["translation"], "rotation": labels["rotation"],
            "vehicle": ("vehicle", np.arange(n_vehicles),
                        {"long_name": "vehicle number from the train front (0-based)"}),
            "vehicle_name": ("vehicle", np.array([vh.name for vh in self.vehicles], dtype=str),
                             {"long_name": "vehicle name"}),
            "floor_direction": labels["floor_direction"], "floor_coordinate": labels["floor_coordinate"],
        }
        variables: dict[str, Any] = {}
        for name, spec in FIELDS.items():  # the Result's own arrays but the coordinates and the mesh
            if name in coords or name.startswith("mesh_") or (spec.group is not None and spec.group not in kept):
                continue
            value = getattr(self, spec.attribute or name)
            if value is None:
                continue  # arrays a Result made by hand may lack (e.g. no deck motion): absent, as omitted groups
            if not spec.dims:
                value = np.float64(value)
            variables.update(split_variables(name, spec, value if spec.group is None else cast(value, name)))
        for k, vh in enumerate(self.vehicles):
            dof_dim = f"vehicle_{k}_dof"
            coords[dof_dim] = (dof_dim, np.array(list(vh.dof_labels), dtype=str),
                               {"long_name": f"DOF label of vehicle {k} ({vh.name})"})
            for part, columns in dof_parts(vh.dof_labels).items():
                coords[f"vehicle_{k}_{part}_dof"] = (
                    f"vehicle_{k}_{part}_dof", np.array([vh.dof_labels[d] for d in columns], dtype=str),
                    {"long_name": f"{part} DOF label of vehicle {k} ({vh.name})"})
            for key, spec in VEHICLE_FIELDS.items():
                value = getattr(vh, key)
                if value is None or (spec.group is not None and spec.group not in kept):
                    continue
                if spec.group is not None:
                    value = cast(value, f"vehicle {k} {key.replace('_', ' ')}")
                dims = tuple(f"vehicle_{k}_{d}" if d in ("dof", "floor_point") else d for d in spec.dims)
                variables.update(split_variables(f"vehicle_{k}_{spec.stored or key}", spec, value, dims=dims,
                                                 long_name=spec.long_name.format(k=k, name=vh.name),
                                                 dof_labels=vh.dof_labels))
        self._mesh_variables(coords, variables)
        if self.load_effects is not None:  # section forces and reactions (trainbridge.load_effects)
            from trainbridge.load_effects import labelled as _load_effect_layout

            effect_coords, effect_variables = _load_effect_layout(self.load_effects)
            coords.update(effect_coords)
            variables.update(_by_component(effect_variables, list(self.load_effects.components)))
        attrs: dict[str, Any] = {"Conventions": CF_CONVENTIONS, "format": FORMAT_NAME, "format_version": FORMAT_VERSION,
                                 "trainbridge_version": _package_version(),
                                 "title": _title(self), "history_groups": kept,
                                 "omitted_histories": [g for g in HISTORY_GROUPS if g not in kept],
                                 "precision": "float32" if "float32" in (precision, self.history_precision)
                                 else "float64"}
        metadata = dict(self.metadata)
        if isinstance(metadata.get("scenario"), str):
            attrs["scenario"] = metadata.pop("scenario")
        attrs["metadata"] = _to_json(metadata, "metadata")
        if self.iteration is not None:
            it = self.iteration.as_dict()
            attrs["iteration"] = _to_json({k: v for k, v in it.items() if k not in _ITERATION_LISTS}, "iteration")
        if self.iteration is not None and "iteration" in kept:
            variables["iteration_force_residual"] = (
                ("iteration_pass",), np.asarray(it["force_residual"], dtype=np.float64),
                {"units": "1", "long_name": "relative change of the dynamic wheel forces per ISI pass"})
            variables["iteration_deck_residual"] = (
                ("iteration_pass",), np.asarray(it["deck_residual"], dtype=np.float64),
                {"units": "1", "long_name": "relative change of the deck motion under the wheels per ISI pass"})
            variables["iteration_relaxation"] = (
                ("iteration_update",), np.asarray(it["relaxation"], dtype=np.float64),
                {"units": "1", "long_name": "relaxation factor (IQN-ILS: step norm ratio) after each pass"})
            coords["iteration_pass"] = ("iteration_pass", np.arange(1, len(it["force_residual"]) + 1),
                                        {"long_name": "ISI pass number"})
        # arrays a Result made by hand may lack (e.g. no deck motion) are left out, as absent groups
        variables = {name: v for name, v in variables.items() if v[1] is not None}
        return coords, variables, attrs

    def _mesh_variables(self, coords: dict, variables: dict) -> None:
        """The bridge mesh as a UGRID-like 1-D mesh (``mesh``, ``mesh_node_x/y/z``,
        ``mesh_element_nodes``) and the record nodes' coordinates ``node_x/y/z`` (auxiliary
        coordinates of dimension ``node``), when the Result has a mesh."""
        if self.mesh_nodes is None:
            return
        from trainbridge.mesh import check_mesh

        nodes = np.asarray(self.mesh_nodes, dtype=np.float64)
        elements = (np.zeros((0, 2), np.int64) if self.mesh_elements is None
                    else np.asarray(self.mesh_elements, dtype=np.int64))
        check_mesh(nodes, elements, "result")
        variables["mesh"] = ((), np.int32(0), {
            "cf_role": "mesh_topology", "topology_dimension": 1, "long_name": "bridge beam mesh",
            "node_coordinates": "mesh_node_x mesh_node_y mesh_node_z", "edge_node_connectivity": "mesh_element_nodes",
            "edge_dimension": "mesh_element"})
        for k, axis in enumerate("xyz"):
            variables[f"mesh_node_{axis}"] = ("mesh_node", nodes[:, k], {
                "units": FIELDS["mesh_nodes"].units(), "long_name": FIELDS["mesh_nodes"].long_name.format(axis=axis)})
        variables["mesh_element_nodes"] = (FIELDS["mesh_elements"].dims, elements, {
            "cf_role": "edge_node_connectivity", "start_index": 0, "long_name": FIELDS["mesh_elements"].long_name})
        record = np.asarray(list(self.record_nodes), dtype=np.int64)
        if record.size and record.min() >= 0 and record.max() < len(nodes):
            for k, axis in enumerate("xyz"):
                coords[f"node_{axis}"] = ("node", nodes[record, k],
                                          {"units": "m", "long_name": f"global {axis} of the record node"})

    @classmethod
    def from_dataset(cls, ds, *, source: str = "dataset") -> "Result":
        """The :class:`Result` of a Dataset made by :meth:`to_dataset` (or read from its file).

        ``source`` names the origin (a file path) in error messages.
        """
        if ds.attrs.get("format") != FORMAT_NAME:
            raise InputError(f"{source}: not a trainbridge result (attribute 'format' is "
                             f"{ds.attrs.get('format')!r}, expected {FORMAT_NAME!r})")
        try:
            version = int(ds.attrs.get("format_version", 0))
        except (TypeError, ValueError):
            raise InputError(f"{source}: attribute format_version is {ds.attrs.get('format_version')!r}; "
                             "expected an integer") from None
        if version > FORMAT_VERSION:
            raise InputError(f"{source}: trainbridge result format version {version} is newer than this "
                             f"package reads ({FORMAT_VERSION}); update trainbridge")

        omitted = _name_list(ds.attrs.get("omitted_histories"))
        unknown = [g for g in omitted if g not in HISTORY_GROUPS]
        if unknown:
            raise InputError(f"{source}: attribute omitted_histories names unknown history groups {unknown}")
        precision = str(ds.attrs.get("precision", "float64"))
        if precision not in PRECISIONS:
            raise InputError(f"{source}: attribute precision is {precision!r}; expected one of {PRECISIONS}")

        items = []  # (variable, RESULT_LAYOUT key, values, vehicle) of what is read, checked before it is used

        def array(name: str, optional: bool = False, group: str | None = None, key: str | None = None,
                  vehicle: int | None = None, dof_labels=None):
            joined = None
            if name not in ds.variables and (key in _SPLIT_KEYS or dof_labels is not None):
                joined = _joined(ds, name, source, dof_labels)  # stored in parts of one unit each
            if name not in ds.variables and joined is None:
                if optional or group in omitted:
                    return None
                raise InputError(f"{source}: trainbridge result without the variable {name!r}")
            value = _as_float64(np.asarray(ds[name].values) if joined is None else joined)
            if key is not None:
                items.append((name, key, value, vehicle))
            return value

        def labels(name: str) -> list[str]:
            value = np.asarray(array(name))
            if value.ndim != 1 or value.dtype.kind not in "USO":
                raise InputError(f"{source}: variable {name!r} has shape {value.shape} and type {value.dtype}; "
                                 "expected a list of names")
            return [str(s) for s in value]

        try:
            metadata = json.loads(ds.attrs.get("metadata", "{}"))
            _check_metadata(metadata, source)
            if "scenario" in ds.attrs:
                metadata["scenario"] = str(ds.attrs["scenario"])
            iteration = None
            if "iteration" in ds.attrs:
                scalars = json.loads(ds.attrs["iteration"])
                _check_iteration(scalars, source)
                lists = {}
                for key in _ITERATION_LISTS:
                    values = [] if "iteration" in omitted else np.asarray(array(f"iteration_{key}"))
                    if "iteration" not in omitted and (values.ndim != 1 or values.dtype.kind not in "fiu"):
                        raise InputError(f"{source}: variable 'iteration_{key}' has shape {values.shape} and type "
                                         f"{values.dtype}; expected a list of numbers")
                    lists[key] = [float(v) for v in values]
                iteration = IterationRecord(**scalars, **lists)
        except (json.JSONDecodeError, TypeError) as err:
            raise InputError(f"{source}: unreadable metadata or iteration record ({err})") from None
        vehicles = []
        names = labels("vehicle_name") if "vehicle_name" in ds.variables else []
        for k, name in enumerate(names):
            dof_labels = labels(f"vehicle_{k}_dof")
            kw = {key: array(f"vehicle_{k}_{spec.stored or key}", optional=True, key=key, vehicle=k,
                             dof_labels=dof_labels if spec.split == "dof_part" else None)
                  for key, spec in VEHICLE_FIELDS.items()}
            vehicles.append(VehicleHistory(name, dof_labels, **kw))
        fields = {spec.attribute or name: array(name, optional=spec.optional, group=spec.group, key=name)
                  for name, spec in FIELDS.items() if not name.startswith("mesh_")}
        if all(f"mesh_node_{axis}" in ds.variables for axis in "xyz"):
            axes = [np.asarray(ds[f"mesh_node_{axis}"].values) for axis in "xyz"]
            if any(a.ndim != 1 for a in axes) or len({a.shape for a in axes}) != 1:
                raise InputError(f"{source}: variables mesh_node_x, mesh_node_y, mesh_node_z: expected three 1-D "
                                 f"arrays of one length, got shapes {[a.shape for a in axes]}")
            mesh = np.stack(axes, axis=-1)
            items.append(("mesh_node_x/y/z", "mesh_nodes", mesh, None))
            fields["mesh_nodes"] = _as_float64(mesh)
            fields["mesh_elements"] = array("mesh_element_nodes", optional=True, key="mesh_elements")
        _check_layout(items, source, len(vehicles), {k: len(vh.dof_labels) for k, vh in enumerate(vehicles)})
        if fields.get("mesh_nodes") is not None:
            from trainbridge.mesh import check_mesh

            check_mesh(fields["mesh_nodes"], fields.get("mesh_elements"), source)
            if fields.get("mesh_elements") is not None:
                fields["mesh_elements"] = np.asarray(fields["mesh_elements"], dtype=np.int64)
        fields.update(speed=float(fields["speed"]), dt=float(fields["dt"]),
                      record_nodes=[int(n) for n in fields["record_nodes"]])
        from trainbridge.load_effects import from_labelled as _load_effects_from

        fields["load_effects"] = _load_effects_from(
            lambda name: _load_effect_values(ds, name, source), source, len(fields["time"]))
        return cls(**fields, vehicles=vehicles, iteration=iteration, metadata=metadata,
                   omitted_histories=tuple(omitted), history_precision=precision)

    # ------------------------------------------------------------------ persistence
    #: The arrays of a .npz file of format version 1 to 3, stored under the Result's names.
    _ARRAYS = tuple(name for name, spec in FIELDS.items() if spec.dims and not spec.listed)

    def save(self, path, *, compress: bool = False, channels=None, precision: str = "float64") -> Path:
        """Write the result to ``path``, atomically; the format follows the suffix.

        ``.nc``/``.nc4``/``.h5``: NetCDF4/HDF5 with the labelled layout of :meth:`to_dataset`;
        ``.npz``: NumPy zip with a JSON header. ``channels``: the history groups to keep
        (:data:`HISTORY_GROUPS`; None: all); ``precision``: ``"float64"`` (bit for bit) or
        ``"float32"`` for the history groups; ``compress``: zlib (NetCDF, :data:`COMPRESSION`) or
        deflate (npz), off by default (the module docstring has what each costs). Returns the
        path written.
        """
        path = Path(path)
        suffix = path.suffix.lower()
        if suffix in RESULT_SUFFIXES:
            coords, variables, attrs = self._labelled(channels, precision)
            return _write_labelled_atomic(path, coords, variables, attrs, compress=bool(compress))
        raise InputError(f"{path}: results file suffix {path.suffix!r} unknown; expected one of "
                         f"{', '.join(RESULT_SUFFIXES)}")

    @classmethod
    def load(cls, path) -> "Result":
        """Read a results file written by :meth:`save`, recognising its format by its content.

        Histories stored as float32 come back as float64 arrays (holding the float32 values;
        ``history_precision`` says ``"float32"``); groups the file does not hold are None and
        named in ``omitted_histories``."""
        path = Path(path)
        kind = _sniff(path)
        if kind == "hdf5":
            return cls.from_dataset(_read_stored(path), source=str(path))
        if kind == "zip":
            return cls._load_npz(path)
        if kind == "netcdf3":
            raise InputError(f"{path}: a NetCDF classic (version 3) file, not a trainbridge result; results are "
                             f"NetCDF4/HDF5 ({', '.join(NETCDF_SUFFIXES)}) or .npz")
        raise InputError(f"{path}: not a trainbridge results file (neither NetCDF4/HDF5 nor .npz: the file "
                         f"starts with {kind!r})")

    @classmethod
    def _load_npz(cls, path: Path) -> "Result":
        header, arrays = _read_npz(path)
        if "variables" not in header:  # format version 3 and before: the npz's own layout
            return cls._load_npz_v3(path, header, {name: _as_float64(value) for name, value in arrays.items()})
        return cls.from_dataset(_Stored(_npz_attrs(header, path), arrays), source=str(path))

    @classmethod
    def _load_npz_v3(cls, path: Path, header: dict, arrays: dict) -> "Result":
        """A .npz results file of format version 1 to 3 (a header of its own, arrays by Result name)."""
        omitted = _name_list(header.get("omitted_histories"))
        if any(g not in HISTORY_GROUPS for g in omitted):
            raise InputError(f"{path}: header omitted_histories names unknown history groups {omitted}")
        precision = str(header.get("precision", "float64"))
        if precision not in PRECISIONS:
            raise InputError(f"{path}: header precision is {precision!r}; expected one of {PRECISIONS}")

        for key, kind in (("speed", "a number"), ("dt", "a number"), ("record_nodes", "a list of integers"),
                          ("vehicles", "a list of vehicle tables"), ("metadata", "a JSON object")):
            value = header.get(key)
            ok = {"speed": _is_number, "dt": _is_number,
                  "record_nodes": lambda v: isinstance(v, list) and all(isinstance(n, int) and not isinstance(n, bool)
                                                                        for n in v),
                  "vehicles": lambda v: isinstance(v, list) and all(
                      isinstance(m, dict) and isinstance(m.get("name"), str)
                      and isinstance(m.get("dof_labels"), list) and all(isinstance(d, str) for d in m["dof_labels"])
                      and isinstance(m.get("arrays"), list) and all(a in _VEHICLE_ARRAYS for a in m["arrays"])
                      for m in v),
                  "metadata": lambda v: isinstance(v, dict)}[key](value)
            if not ok:
                raise InputError(f"{path}: header {key} is {type(value).__name__} {str(value)[:40]!r}; expected {kind}")
        _check_iteration(header.get("iteration"), str(path))
        _check_metadata(header.get("metadata"), str(path))
        try:
            items = [(name, name, arrays.get(name), None) for name in cls._ARRAYS]
            items += [("speed", "speed", header["speed"], None), ("dt", "dt", header["dt"], None),
                      ("record_nodes", "node", np.asarray(header["record_nodes"], dtype=np.int64), None)]
            for k, meta in enumerate(header["vehicles"]):
                items += [(f"vehicle{k}_{key}", key, arrays[f"vehicle{k}_{key}"], k) for key in meta["arrays"]]
            _check_layout(items, str(path), len(header["vehicles"]),
                          {k: len(meta["dof_labels"]) for k, meta in enumerate(header["vehicles"])})
            if arrays.get("mesh_nodes") is not None:
                from trainbridge.mesh import check_mesh

                check_mesh(arrays["mesh_nodes"], arrays.get("mesh_elements"), str(path))
            vehicles = []
            for k, meta in enumerate(header["vehicles"]):
                kw = {key: arrays[f"vehicle{k}_{key}"] for key in meta["arrays"]}
                vehicles.append(VehicleHistory(meta["name"], meta["dof_labels"], **kw))
            it = header.get("iteration")
            stored = {name: arrays.get(name) if FIELDS[name].optional or FIELDS[name].group in omitted
                      else arrays[name] for name in cls._ARRAYS}  # a missing array the Result needs: KeyError
            stored["mesh_elements"] = _mesh_elements(stored["mesh_elements"], path)
            return cls(
                **stored, speed=float(header["speed"]), dt=float(header["dt"]), record_nodes=header["record_nodes"],
                vehicles=vehicles, load_effects=_load_effects_of(arrays, path),
                iteration=None if it is None else IterationRecord(**it), metadata=header["metadata"],
                omitted_histories=tuple(omitted), history_precision=precision)
        except (KeyError, TypeError) as err:
            raise InputError(f"{path}: incomplete trainbridge .npz results file (missing {err})") from None


# ---------------------------------------------------------------------------------- datasets
def write_dataset_atomic(ds, path, *, compress: bool = False) -> Path:
    """Write an :class:`xarray.Dataset` to ``path`` (``.nc``, ``.nc4`` or ``.h5``) as NetCDF4/HDF5,
    atomically (temporary file in the same directory, fsync, rename).

    Written with h5py in NetCDF4's layout (:mod:`trainbridge._netcdf`) when every variable holds
    numbers, booleans or strings; otherwise (dates, complex numbers, mixed objects) with xarray's
    ``h5netcdf`` engine. Attribute values NetCDF cannot hold (dicts, None, booleans, nested
    lists) are stored as JSON and listed in the attribute ``json_attributes``; :func:`read_dataset`
    decodes them. The attribute ``trainbridge_version`` is added when missing. With ``compress``,
    variables of 4 KiB or more are compressed (:data:`COMPRESSION`). Returns the path written.
    """
    from trainbridge import _netcdf

    path = Path(path)
    if path.suffix.lower() not in NETCDF_SUFFIXES:
        raise InputError(f"{path}: dataset file suffix {path.suffix!r} unknown; expected one of "
                         f"{', '.join(NETCDF_SUFFIXES)}")
    if all(_netcdf.writable(var.values) for var in ds.variables.values()):
        coords = {name: (var.dims, var.values, var.attrs) for name, var in ds.coords.items()}
        variables = {name: (var.dims, var.values, var.attrs) for name, var in ds.data_vars.items()}
        return _write_labelled_atomic(path, coords, variables, dict(ds.attrs), compress=compress)
    out = ds.copy(deep=False)
    out.attrs = _encode_attrs(ds.attrs)
    out.attrs.setdefault("trainbridge_version", _package_version())
    encoding = {}
    for name, var in out.variables.items():
        var.attrs = _encode_attrs(var.attrs)
        enc: dict[str, Any] = {}
        if var.dtype.kind in "fiu":
            enc["_FillValue"] = None  # no fill values: every stored number is data, kept as it is
            if compress and var.dtype.itemsize * var.size >= _COMPRESS_MIN_BYTES:
                enc.update(COMPRESSION)
        encoding[name] = enc
    return write_atomic(path, lambda tmp: out.to_netcdf(tmp, engine="h5netcdf", encoding=encoding))


def _write_labelled_atomic(path: Path, coords: dict, variables: dict, attrs: dict, *, compress: bool) -> Path:
    """Write the plain labelled layout (``name -> (dims, values, attrs)``; coords as in
    :meth:`Result._labelled`) to ``path``: NetCDF4 with :func:`trainbridge._netcdf.write_netcdf4`,
    or for a ``.npz`` the same variables as arrays and their dimensions and attributes as the
    JSON array ``header`` (:func:`_npz_header`)."""
    from trainbridge import _netcdf

    merged: dict[str, Any] = {}
    for name, (dims, values, var_attrs) in list(coords.items()) + list(variables.items()):
        dims = (dims,) if isinstance(dims, str) else tuple(dims)
        merged[name] = (dims, np.asarray(values), _encode_attrs(dict(var_attrs)))
    _netcdf.dimension_sizes(merged)  # inconsistent shapes: an InputError before any file is made
    extra = tuple(name for name in coords if merged[name][0] != (name,))
    root = _encode_attrs(dict(attrs))
    root.setdefault("trainbridge_version", _package_version())
    need = 0 if compress else sum(v[1].nbytes for v in merged.values() if v[1].dtype.kind in "fiub")
    if path.suffix.lower() == ".npz":
        arrays = {name: values for name, (_, values, _) in merged.items()}
        arrays["header"] = _npz_header(merged, root, tuple(coords))
        return write_atomic(path, lambda tmp: _write_npz(arrays, tmp, compress=compress), need=need)
    return write_atomic(path, lambda tmp: _netcdf.write_netcdf4(tmp, merged, root, coordinates=extra,
                                                                 compress=compress, version=_package_version()),
                        need=need)


def _npz_header(merged: dict, root: dict, coordinates: tuple[str, ...]) -> np.ndarray:
    """The JSON header of a .npz results file (format version 4): ``format``, ``format_version``,
    the root ``attrs``, the names of the ``coordinates`` and every variable's ``dims`` and
    ``attrs`` (attributes encoded as for NetCDF: :func:`_encode_attrs`)."""
    header = {"format": FORMAT_NAME, "format_version": FORMAT_VERSION, "attrs": root, "coordinates": list(coordinates),
              "variables": {name: {"dims": list(dims), "attrs": var_attrs}
                            for name, (dims, _, var_attrs) in merged.items()}}
    return np.frombuffer(_to_json(header, "metadata").encode(), dtype=np.uint8)


def _read_npz(path: Path) -> tuple[dict, dict]:
    """The header (a dict) and the arrays of a trainbridge .npz results file; an InputError naming
    the path when it is truncated, corrupt or not a trainbridge result."""
    try:
        with np.load(path, allow_pickle=False) as data:
            if "header" not in data:
                raise InputError(f"{path}: not a trainbridge result file (a .npz without a header)")
            header = json.loads(bytes(data["header"]).decode())
            if not isinstance(header, dict) or header.get("format") != FORMAT_NAME:
                raise InputError(f"{path}: not a trainbridge result file (unexpected format "
                                 f"{header.get('format') if isinstance(header, dict) else header!r})")
            arrays = {name: data[name] for name in data.files if name != "header"}
    except InputError:
        raise
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile, UnicodeDecodeError) as err:
        raise InputError(f"{path}: corrupt or truncated .npz results file ({type(err).__name__}: {err})") from None
    return header, arrays


def _npz_attrs(header: dict, path: Path, name: str | None = None) -> dict:
    """The decoded attributes of the .npz header's root (``name`` None) or of variable ``name``."""
    where = "header" if name is None else f"header variables.{name}"
    table = header.get("attrs") if name is None else (header.get("variables") or {}).get(name)
    if name is not None:
        table = table.get("attrs") if isinstance(table, dict) else None
    if not isinstance(table, dict):
        raise InputError(f"{path}: {where} attrs is {type(table).__name__}; expected a JSON object")
    return _decode_attrs(table, path)


class _Stored:
    """What :meth:`Result.from_dataset` reads of a Dataset (``attrs``, ``variables``, ``ds[name].values``),
    read straight from a NetCDF4/HDF5 file with h5py: a results file loads without importing
    xarray, in about the time of reading its bytes (bench/README.md "Writing results")."""

    def __init__(self, attrs: dict, arrays: dict):
        self.attrs, self.variables = attrs, arrays

    def __getitem__(self, name: str):
        return _Values(self.variables[name])


@dataclass
class _Values:
    values: Any


def _read_stored(path: Path) -> _Stored:
    """The root attributes (JSON ones decoded) and every variable of a results file; a file whose
    ``format`` is not a trainbridge result has its attributes read only. Damage is an InputError
    naming the path."""
    import h5py

    from trainbridge._netcdf import NOT_A_VARIABLE

    from trainbridge._files import check_hdf5

    arrays: dict[str, Any] = {}
    try:
        with h5py.File(path, "r") as f:
            check_hdf5(f, path)  # no external storage, external links or virtual datasets: no other file read
            attrs = {key: _attribute(value) for key, value in f.attrs.items()}
            if attrs.get("format") == FORMAT_NAME:
                for name, obj in f.items():
                    if not isinstance(obj, h5py.Dataset) or NOT_A_VARIABLE in _attribute(obj.attrs.get("NAME", "")):
                        continue  # groups, and the scales of dimensions without a coordinate variable
                    if h5py.check_string_dtype(obj.dtype) is not None:
                        arrays[name] = np.asarray(obj.asstr()[()], dtype=object)
                    else:
                        value = obj[()]
                        arrays[name] = value.astype(bool) if _attribute(obj.attrs.get("dtype", "")) == "bool" else value
    except InputError:
        raise
    except Exception as err:  # h5py reports damage as OSError, ValueError, KeyError, RuntimeError
        raise InputError(f"{path}: corrupt, truncated or non-NetCDF4 HDF5 file ({type(err).__name__}: {err})") \
            from None
    return _Stored(_decode_attrs(attrs, path), arrays)


def _attribute(value):
    """An HDF5 attribute as Python: bytes decoded, arrays of strings as lists of str, a one-element
    array of numbers as its number (as h5netcdf, which stored numbers so, reads them)."""
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.ndarray) and value.dtype.kind in "OSU":
        return [v.decode("utf-8", "replace") if isinstance(v, bytes) else str(v) for v in value.reshape(-1)]
    if isinstance(value, np.ndarray) and value.size == 1:
        return value.reshape(-1)[0]
    return value


def read_dataset(path):
    """Read a NetCDF4/HDF5 file (or a ``.npz`` results file: the same variables and attributes)
    into memory as an :class:`xarray.Dataset` (file closed on return).

    Nothing is decoded that would change a stored number (no fill-value masking, no time or
    timedelta conversion); attributes listed in ``json_attributes`` are decoded from JSON. A
    missing, truncated, corrupt or non-NetCDF file raises :class:`InputError` naming the path.
    """
    import h5netcdf
    import h5py
    import xarray as xr

    from trainbridge._files import check_hdf5

    path = Path(path)
    kind = _sniff(path, "file")  # a missing file, a FIFO or a device: an InputError
    if kind == "zip":
        return _npz_dataset(path)
    if kind != "hdf5":
        raise InputError(f"{path}: not a NetCDF4/HDF5 file (it starts with {kind!r})")
    try:  # checked and read through one handle: the file checked is the file read
        with h5py.File(path, "r") as f:
            check_hdf5(f, path)  # no external storage, external links or virtual datasets
            store = xr.backends.H5NetCDFStore(h5netcdf.File(f, "r", phony_dims="access"))
            with xr.open_dataset(store, decode_times=False, decode_timedelta=False, mask_and_scale=False,
                                 cache=False) as ds:
                ds = ds.load()
    except InputError:
        raise
    except Exception as err:  # h5py/h5netcdf report damage as OSError, ValueError, KeyError, RuntimeError
        raise InputError(f"{path}: corrupt, truncated or non-NetCDF4 HDF5 file ({type(err).__name__}: {err})") \
            from None
    ds.attrs = _decode_attrs(ds.attrs, path)
    for var in ds.variables.values():
        var.attrs = _decode_attrs(var.attrs, path)
    return ds


def _npz_dataset(path: Path):
    """The :class:`xarray.Dataset` of a .npz results file of format version 4: the variables and
    attributes of the NetCDF file the same Result gives (:func:`_npz_header`)."""
    import xarray as xr

    header, arrays = _read_npz(path)
    described = header.get("variables")
    if not isinstance(described, dict):
        raise InputError(f"{path}: a .npz results file of format version {header.get('version')} (before the "
                         "labelled layout); read it with trainbridge.Result.load")
    coordinates = set(header.get("coordinates") or [])
    coords, variables = {}, {}
    for name, value in arrays.items():
        meta = described.get(name)
        if not isinstance(meta, dict) or not isinstance(meta.get("dims"), list):
            raise InputError(f"{path}: variable {name!r} is not described in the header (its dims and attrs)")
        (coords if name in coordinates else variables)[name] = (tuple(meta["dims"]), value,
                                                                _npz_attrs(header, path, name))
    try:
        return xr.Dataset(variables, coords=coords, attrs=_npz_attrs(header, path))
    except ValueError as err:
        raise InputError(f"{path}: variables of inconsistent shapes ({err})") from None


# ---------------------------------------------------------------------------------- helpers
#: The atomic write of every file the package writes (:func:`trainbridge._files.write_atomic`),
#: under its earlier name.
_write_atomic = write_atomic


def _write_npz(arrays: dict[str, np.ndarray], tmp: Path, compress: bool = False) -> None:
    with open(tmp, "wb") as handle:
        (np.savez_compressed if compress else np.savez)(handle, **arrays)
        handle.flush()


def _groups(channels) -> tuple[str, ...]:
    """The history groups ``channels`` names (None: all), in the order of HISTORY_GROUPS."""
    if channels is None:
        return tuple(HISTORY_GROUPS)
    names = [channels] if isinstance(channels, str) else channels
    try:
        names = list(names)
    except TypeError:
        raise InputError(f"channels: expected a list of history groups ({', '.join(HISTORY_GROUPS)}), "
                         f"got {channels!r}") from None
    unknown = [n for n in names if n not in HISTORY_GROUPS]
    if unknown:
        raise InputError(f"channels: unknown history group(s) {', '.join(map(repr, unknown))}; expected some of "
                         f"{', '.join(HISTORY_GROUPS)}")
    return tuple(g for g in HISTORY_GROUPS if g in names)


def _caster(precision: str) -> Callable[[np.ndarray, str], np.ndarray]:
    """The storage cast of a history for ``precision``: the array itself for float64; for float32 a
    float32 copy, refusing values beyond float32's range (they would become infinities)."""
    if precision == "float64":
        return lambda value, name: value

    def to_float32(value, name):
        if value is None or np.asarray(value).dtype.kind != "f":
            return value
        try:
            with np.errstate(over="raise"):  # a finite value beyond float32's range: an error, in the same pass
                return np.asarray(value).astype(np.float32)
        except FloatingPointError:
            raise InputError(f"precision float32: {name} holds values beyond float32's range (|x| > 3.4e38); "
                             f"write it with precision float64") from None

    return to_float32


def _load_effects_of(arrays: dict, path: Path):
    from trainbridge.load_effects import from_labelled

    return from_labelled(arrays.get, str(path), len(arrays["time"]))


def _as_float64(value: np.ndarray) -> np.ndarray:
    """float32 arrays (histories written with precision float32) as float64; anything else as is."""
    return value.astype(np.float64) if value.dtype == np.float32 else value


def _name_list(value) -> list[str]:
    """An attribute holding a list of names (a list, an array or one string) as a list of str."""
    if value is None:
        return []
    if isinstance(value, (str, bytes)):
        return [value.decode() if isinstance(value, bytes) else value] if value else []
    return [v.decode() if isinstance(v, bytes) else str(v) for v in np.asarray(value).reshape(-1)]


def _sniff(path: Path, what: str = "results file") -> str:
    """'hdf5', 'zip', 'netcdf3', or the first bytes of the file (for the error message)."""
    from trainbridge._files import open_regular  # a FIFO or a device refused, not waited on or read

    try:
        with open_regular(path, what) as handle:
            head = handle.read(8)
    except OSError as err:
        raise InputError(f"{path}: cannot read ({err})") from None
    if head == _HDF5_SIGNATURE:
        return "hdf5"
    if head[:4] == _ZIP_SIGNATURE:
        return "zip"
    if head[:4] in _NETCDF3_SIGNATURES:
        return "netcdf3"
    return repr(head) if head else "nothing (an empty file)"


def package_version() -> str:
    """The package's version (that of its compiled core): what a Result's metadata and every file
    the package writes record as the writer."""
    from trainbridge import _core

    return str(_core.__version__)


_package_version = package_version


def json_default(value):
    """``default=`` for :func:`json.dumps` as the results files use it: NumPy arrays and scalars
    become lists and numbers, paths strings; anything else is a TypeError."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"{type(value).__name__} is not JSON serialisable")


def _to_json(value, what: str) -> str:
    try:
        return json.dumps(value, default=json_default)
    except (TypeError, ValueError) as err:
        raise InputError(f"result {what}: must be JSON-serialisable ({err})") from None


def _netcdf_attr(value) -> bool:
    """Whether NetCDF stores the value as it is (a string, a number or a flat list of one kind)."""
    if isinstance(value, (bool, np.bool_)):
        return False
    if isinstance(value, (str, int, float, np.integer, np.floating)):
        return True
    if isinstance(value, np.ndarray):
        return value.ndim == 1 and value.dtype.kind in "iufU" and value.size > 0
    if isinstance(value, (list, tuple)) and value:
        return (all(isinstance(v, str) for v in value)
                or all(isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))
                       for v in value))
    return False


def _encode_attrs(attrs: dict) -> dict:
    out, encoded = {}, []
    for key, value in attrs.items():
        if key == "json_attributes":
            continue
        if _netcdf_attr(value):
            out[key] = value
        else:
            out[key] = _to_json(value, f"attribute {key!r}")
            encoded.append(key)
    if encoded:
        out["json_attributes"] = encoded
    return out


def _decode_attrs(attrs: dict, path: Path) -> dict:
    names = attrs.get("json_attributes")
    if names is None:
        return dict(attrs)
    if isinstance(names, str):
        names = [names]
    elif isinstance(names, (list, tuple, np.ndarray)):
        names = [str(n) for n in np.asarray(names, dtype=object).reshape(-1)]
    else:
        raise InputError(f"{path}: attribute 'json_attributes' is {type(names).__name__} {str(names)[:40]!r}; "
                         "expected a list of attribute names")
    out = {k: v for k, v in attrs.items() if k != "json_attributes"}
    for key in names:
        try:
            out[key] = json.loads(out[key])
        except (KeyError, TypeError, json.JSONDecodeError) as err:
            raise InputError(f"{path}: attribute {key!r} is not the JSON it is declared to be ({err})") from None
    return out


def _joined(ds, name: str, source: str, dof_labels=None):
    """The array ``name`` of the Result's own layout from a file that stores it in parts of one
    unit each (format 2 and later: ``<name>_translation`` / ``_rotation``, ``<name>_<channel>``,
    ``vehicle_<k>_<key>_translation`` / ``_rotation``); None when the file has none of the parts,
    an InputError naming the variable when it has only some or they disagree in shape."""
    key = name.split("_", 2)[2] if dof_labels is not None else name
    parts = part_names(name, VEHICLE_FIELDS[key] if dof_labels is not None else FIELDS[name])
    present = [p for p in parts if p in ds.variables]
    if not present:
        return None
    if len(present) < len(parts):
        missing = next(p for p in parts if p not in ds.variables)
        raise InputError(f"{source}: trainbridge result with {present[0]!r} but without the variable {missing!r}")
    values = [np.asarray(ds[p].values) for p in parts]
    try:
        return join_parts(values, VEHICLE_FIELDS[key] if dof_labels is not None else FIELDS[name], dof_labels)
    except (ValueError, IndexError) as err:
        raise InputError(f"{source}: variables {', '.join(map(repr, parts))} do not fit together ({err})") from None


def _by_component(variables: dict, components: list[str]) -> dict:
    """Load-effect variables of several units (``units_by_load_effect_component``) as one variable
    per component, ``<name>_<component>`` (time, section) with its one ``units`` (CF)."""
    out = {}
    for name, (dims, values, attrs) in variables.items():
        units = attrs.get("units_by_load_effect_component")
        if units is None or tuple(dims)[-1:] != ("load_effect_component",):
            out[name] = (dims, values, attrs)
            continue
        rest = {k: v for k, v in attrs.items() if k != "units_by_load_effect_component"}
        for c, (component, unit) in enumerate(zip(components, units)):
            out[f"{name}_{component}"] = (tuple(dims)[:-1], np.asarray(values)[..., c], {
                **rest, "units": cf_unit(unit), "long_name": f"{rest.get('long_name', name)}: {component}"})
    return out


def _load_effect_values(ds, name: str, source: str):
    """A stored variable's values for :func:`trainbridge.load_effects.from_labelled`, the load
    effects joined from their per-component variables (:func:`_by_component`); None when absent."""
    if name in ds.variables:
        return ds[name].values
    if name not in ("load_effect", "static_load_effect") or "load_effect_component" not in ds.variables:
        return None
    components = [str(c) for c in np.asarray(ds["load_effect_component"].values)]
    parts = [f"{name}_{c}" for c in components]
    if not all(p in ds.variables for p in parts):
        return None
    try:
        return np.stack([np.asarray(ds[p].values) for p in parts], axis=-1)
    except ValueError as err:
        raise InputError(f"{source}: variables {', '.join(map(repr, parts))} do not fit together ({err})") from None


def _mesh_elements(value, path):
    """A .npz file's mesh element nodes as int64 (None stays None), checked against its nodes by the
    caller's :func:`_check_layout` (shapes) and here (indices)."""
    return None if value is None else np.asarray(value, dtype=np.int64)


def _title(result: Result) -> str:
    meta = result.metadata
    parts = [str(meta.get("train") or "train"), f"at {result.speed * 3.6:.4g} km/h",
             f"over {meta.get('bridge') or 'the bridge'}"]
    return " ".join(parts)


def _index(channel: str, names: tuple[str, ...]) -> int:
    try:
        return names.index(channel)
    except ValueError:
        raise InputError(f"unknown channel {channel!r}; expected one of {names}") from None


__all__ = ["CF_CONVENTIONS", "COMPRESSION", "DECK_CHANNELS", "FLOOR_COORDINATES", "FLOOR_DIRECTIONS", "FORCE_CHANNELS",
           "RESULT_LAYOUT",
           "HISTORY_GROUPS", "IterationRecord", "NODE_COMPONENTS", "PRECISIONS", "RESULT_SUFFIXES", "Result",
           "VehicleHistory", "json_default", "read_dataset", "write_dataset_atomic"]
