"""Rail vehicles and their whole-run pass over a prescribed rail excitation.

A :class:`Vehicle` is an immutable linear multibody model (car body, bogies, wheelsets on
spring-dashpot suspensions; wheelset vertical and roll follow the rail) built from a parameter
set, a library name or a file.  :meth:`Vehicle.run` integrates it over a whole run, given the
rail excitation at every wheelset, and returns the wheel-rail forces (a :class:`VehicleResponse`):
one vehicle pass of the inter-system iteration.

Axes, signs and DOF order: ``docs/conventions.md`` (X forward, Y left, Z up; per body Y, Z, U, V,
W; per wheelset force channels P_left, P_right, H_left, H_right, the wheel on the rail, P positive
down).  Rail excitation per wheelset and step, 9 channels::

    [z, dz/dt, d2z/dt2, theta, dtheta/dt, d2theta/dt2, y, dy/dt, d2y/dt2]

track-centre vertical (+ up), track roll (+ lifts the left rail) and track-centre lateral at the
rail head (+ left), with their total time derivatives (irregularity + deck motion, convective
terms included).  The model is described in ``docs/conventions.md`` ("Vehicle model").
"""

from __future__ import annotations

import inspect
import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from trainbridge import _core
from trainbridge import library as _library
from trainbridge.bridge import Newmark
from trainbridge.errors import InputError, TrainbridgeWarning

_cv = _core.vehicle

#: Factories and their parameter structs.
VEHICLE_KINDS: dict[str, tuple[type, Callable]] = {
    "four_axle_car": (_cv.CarParameters, _cv.four_axle_car),
    "six_axle_car": (_cv.CarParameters, _cv.six_axle_car),
    "sprung_masses": (_cv.SprungMassParameters, _cv.sprung_masses),
    "two_axle_car": (_cv.TwoAxleCarParameters, _cv.two_axle_car),
    "moving_forces": (_cv.MovingForceParameters, _cv.moving_forces),
    "single_wheelset": (_cv.WheelsetParameters, _cv.single_wheelset),
}

_CAR_REQUIRED = ("m_c", "J_cy", "m_t", "J_ty", "m_w", "k1z", "c1z", "k2z", "c2z", "l_c", "l_t", "length")
_CAR_LATERAL = ("J_cx", "J_cz", "J_tx", "J_tz", "J_wx", "k1y", "c1y", "k2y", "c2y", "b1", "b2", "h1", "h2", "h3",
                "f22")
_YAW = ("J_wz", "f11", "conicity")
_REQUIRED: dict[str, tuple[str, ...]] = {
    "four_axle_car": _CAR_REQUIRED,
    "six_axle_car": _CAR_REQUIRED,
    "sprung_masses": ("offsets", "sprung_mass", "stiffness"),
    "two_axle_car": ("m_c", "J_cy", "k", "l", "length"),
    "moving_forces": ("offsets", "axle_loads"),
    "single_wheelset": ("m_w", "J_wx", "f22"),
}
_LIST_FIELDS = {"offsets", "sprung_mass", "stiffness", "damping", "unsprung_mass", "axle_loads"}
_BOOL_FIELDS = {"lateral", "wheelset_yaw"}

#: Names of the excitation channels (last axis of an excitation array).
EXCITATION_CHANNELS = ("z", "dz", "ddz", "theta", "dtheta", "ddtheta", "y", "dy", "ddy")
#: Names of the wheel-rail force channels (last axis of VehicleResponse.forces).
FORCE_CHANNELS = ("P_left", "P_right", "H_left", "H_right")


def _fields(struct_type) -> list[str]:
    probe = struct_type()
    return sorted(a for a in dir(probe) if not a.startswith("_"))


def _build_struct(kind: str, name: str, parameters: Mapping[str, Any]):
    """Fill the C++ parameter struct of ``kind``; type errors name vehicle, parameter and value."""
    if kind == "matrices":
        raise InputError(f"vehicle '{name}': kind 'matrices' has no parameter set (a vehicle file cannot hold "
                         f"matrices); build it with Vehicle.from_matrices(M, C, K, wheelsets=...)")
    if kind not in VEHICLE_KINDS:
        raise InputError(f"vehicle '{name}': unknown kind '{kind}'; expected one of {sorted(VEHICLE_KINDS)}")
    struct_type, _ = VEHICLE_KINDS[kind]
    valid = set(_fields(struct_type)) - {"name"}
    unknown = set(parameters) - valid
    if unknown:
        raise InputError(f"vehicle '{name}': unknown parameter(s) {sorted(unknown)} for kind '{kind}'; "
                         f"valid: {', '.join(sorted(valid))}")
    required = list(_REQUIRED[kind])
    if kind in ("four_axle_car", "six_axle_car"):
        if parameters.get("lateral", True):
            required += _CAR_LATERAL
        if parameters.get("wheelset_yaw", False):
            required += _YAW
    if kind == "single_wheelset" and parameters.get("wheelset_yaw", True):
        required += _YAW
    missing = [k for k in required if k not in parameters]
    if missing:
        raise InputError(f"vehicle '{name}': missing parameter(s) {', '.join(missing)} (kind '{kind}')")
    p = struct_type()
    p.name = name
    n_axles = None
    if "offsets" in parameters:
        n_axles = len(np.atleast_1d(parameters["offsets"]))
    for key, value in parameters.items():
        if key in _BOOL_FIELDS:
            if not isinstance(value, (bool, np.bool_)):
                raise InputError(f"vehicle '{name}': parameter '{key}' must be true or false, got {value!r}")
            setattr(p, key, bool(value))
        elif key in _LIST_FIELDS:
            arr = np.atleast_1d(np.asarray(value, dtype=object))
            if arr.ndim != 1 or not all(_is_number(v) for v in arr):
                raise InputError(f"vehicle '{name}': parameter '{key}' must be a number or a list of numbers, "
                                 f"got {value!r}")
            arr = arr.astype(float)
            if key != "offsets" and arr.size == 1 and n_axles:
                arr = np.full(n_axles, arr[0])
            setattr(p, key, arr.tolist())
        else:
            if not _is_number(value):
                raise InputError(f"vehicle '{name}': parameter '{key}' must be a number, got {value!r}")
            setattr(p, key, float(value))
    if kind == "sprung_masses":
        for key in ("damping", "unsprung_mass"):
            if key not in parameters:
                setattr(p, key, [0.0] * (n_axles or 0))
    return p


def _is_number(v) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))


def _struct_dict(p) -> dict[str, Any]:
    out = {}
    for key in _fields(type(p)):
        if key == "name":
            continue
        value = getattr(p, key)
        out[key] = list(value) if isinstance(value, list) else value
    return out


def _kind_constructor(kind: str, default_name: str, doc: str):
    """The classmethod ``Vehicle.<kind>(name=default_name, **parameters)``: the vehicle of factory
    ``kind`` from keyword parameters, one definition for every named constructor."""

    def constructor(cls, name: str = default_name, **parameters) -> Vehicle:
        return cls(kind, parameters, name=name)

    constructor.__name__, constructor.__qualname__ = kind, f"Vehicle.{kind}"
    constructor.__doc__ = inspect.cleandoc(doc)
    return classmethod(constructor)


class Vehicle:
    """An immutable rail vehicle model.

    Build one with a factory (:meth:`four_axle_car`, :meth:`six_axle_car`, :meth:`two_axle_car`,
    :meth:`sprung_masses`, :meth:`moving_forces`, :meth:`single_wheelset`), from a parameter set
    (:meth:`from_parameters`), from the library (:meth:`from_library`), from a TOML file
    (:meth:`from_file`) or from the matrices of a multibody program (:meth:`from_matrices`).
    Parameters are SI and per suspension unit (per axle box, per side of a
    bogie); the symbols are those of ``docs/conventions.md`` ("Vehicle model").
    """

    def __init__(self, kind: str, parameters: Mapping[str, Any], *, name: str | None = None,
                 description: str = "", sources: Sequence[str] = (), assumed: Mapping[str, str] | None = None):
        name = kind if name is None else str(name)
        struct = _build_struct(kind, name, dict(parameters))
        self._kind = kind
        self._model = VEHICLE_KINDS[kind][1](struct)
        self._parameters = _struct_dict(struct)
        self._given = dict(parameters)
        self.description = description
        self.sources = tuple(sources)
        self.assumed = dict(assumed or {})
        self._integrators: dict[tuple, _cv.VehicleIntegrator] = {}

    # --- construction ----------------------------------------------------------------------
    @classmethod
    def from_parameters(cls, kind: str, parameters: Mapping[str, Any], name: str | None = None) -> Vehicle:
        """A vehicle of factory ``kind`` (see :data:`VEHICLE_KINDS`) from a parameter mapping."""
        return cls(kind, parameters, name=name)

    four_axle_car = _kind_constructor("four_axle_car", "four_axle_car", """
        Car body on two 2-axle bogies: 19 DOFs (car body, bogies Y Z U V W; wheelsets Y).

        ``lateral=False`` gives the 6-DOF vertical-plane model; ``wheelset_yaw=True`` adds a yaw
        DOF per wheelset with longitudinal creep ``f11`` and ``conicity``.
        """)
    six_axle_car = _kind_constructor("six_axle_car", "six_axle_car",
                                     "Car body on two 3-axle bogies (axles at +l_t, 0, -l_t): 21 DOFs.")
    two_axle_car = _kind_constructor("two_axle_car", "two_axle_car",
                                     "Half car: a body with bounce and pitch on two axles (vertical plane).")
    sprung_masses = _kind_constructor("sprung_masses", "sprung_masses", """
        One sprung mass on a spring-dashpot per axle over a rail-following unsprung mass.

        Scalars broadcast over the axles given by ``offsets``; one axle is the classical moving
        sprung mass (quarter car).
        """)
    moving_forces = _kind_constructor("moving_forces", "moving_forces",
                                      "Constant axle loads at fixed offsets: no DOF, no dynamics.")
    single_wheelset = _kind_constructor("single_wheelset", "wheelset",
                                        "One wheelset (lateral and yaw DOFs) held to a rigid frame moving with "
                                        "the vehicle.")

    @classmethod
    def from_spec(cls, spec: _library.VehicleSpec) -> Vehicle:
        """A vehicle from a file entry; errors are prefixed with the file and the key."""
        try:
            return cls(spec.kind, spec.parameters, name=spec.name, description=spec.description,
                       sources=spec.sources, assumed=spec.assumed)
        except InputError as exc:
            raise InputError(f"{spec.file}: vehicles.{spec.name}: {exc}") from None

    @classmethod
    def from_library(cls, name: str) -> Vehicle:
        """A library vehicle, e.g. ``"ice3_motor"``; see :func:`trainbridge.library.vehicle_names`."""
        return cls.from_spec(_library.vehicle_spec(name))

    @classmethod
    def from_file(cls, path, name: str | None = None) -> Vehicle:
        """A vehicle defined in a TOML file (layout as in :mod:`trainbridge.library`)."""
        vehicles, _ = _library.read_file(path)
        return cls.from_spec(_library.file_entry(path, vehicles, name, "vehicle"))

    @classmethod
    def from_matrices(cls, M, C, K, *, wheelsets: Sequence[Mapping[str, Any]], dof_labels: Sequence[str] | None = None,
                      static_wheel_loads=None, gravity: float = 9.81, half_contact_distance: float = 0.75,
                      wheel_radius: float = 0.46, car_body=None, floor_height: float = 0.0,
                      length: float | None = None, name: str = "vehicle", speed: float | None = None) -> Vehicle:
        """A vehicle (kind ``"matrices"``) from the linear matrices a multibody program exports.

        ``M, C, K`` ``(n, n)`` [SI] hold every DOF, the rail-following ones included; ``C`` and
        ``K`` may hold linearised creep terms (``2 f22 / V``…), which makes them valid at the one
        speed they were linearised for.  ``wheelsets``: per wheelset, front to rear, a dict
        ``{"offset": m behind the leading end, "z": dof, "roll": dof or None, "y": dof or None}``
        (a dof is an index or a label): ``z`` (required) is the wheelset's vertical DOF at the
        track centre, ``roll`` its roll, ``y`` a lateral DOF at the contact points; each follows
        the rail (excitation channels z, theta, y) and is eliminated, and the wheel forces are its
        reactions (``docs/conventions.md``, "Vehicles from matrices").  ``static_wheel_loads``
        ``(n_wheelsets, 2)`` [P_left, P_right] (N), or ``None``: from ``gravity`` acting on the
        mass that a uniform rise of the rail lifts.  ``car_body``: the car-body DOFs for floor
        accelerations, a dict with keys among ``"Y", "Z", "U", "V", "W"`` (or a sequence of five,
        ``None`` where absent), or ``None``.  ``length`` defaults to the first axle's overhang
        repeated behind the last.  The mass coupling of an independent DOF to a rail-following one
        must be zero (the wheel forces have no acceleration map).  ``speed`` [m/s]: the speed the
        creep terms in ``C``, ``K`` were linearised at; the vehicle then refuses to run at any other
        speed (a run at another speed would be silently wrong); ``None``: the matrices hold no
        speed-dependent terms and serve every speed.
        """
        who = f"vehicle '{name}' (from matrices)"
        if speed is not None and not (_is_number(speed) and math.isfinite(speed) and speed > 0):
            raise InputError(f"{who}: speed: expected the positive speed [m/s] the matrices were linearised at, or "
                             f"None, got {speed!r}")
        mats = []
        for key, value in (("M", M), ("C", C), ("K", K)):
            try:
                a = np.array(value, dtype=float)
            except (TypeError, ValueError):
                raise InputError(f"{who}: {key} must be a numeric (n, n) array, got {type(value).__name__}") from None
            if a.ndim != 2:
                raise InputError(f"{who}: {key}: expected a 2-D (n, n) array, got shape {a.shape}")
            mats.append(np.ascontiguousarray(a))
        n = mats[0].shape[0]
        if dof_labels is None:
            labels = [f"dof_{i}" for i in range(n)]
        else:
            labels = [str(lab) for lab in dof_labels]
            if len(labels) != n:
                raise InputError(f"{who}: dof_labels: expected {n} labels (rows of M), got {len(labels)}")
        index_of = {lab: i for i, lab in enumerate(labels)}

        def dof(value, where: str, optional: bool) -> int:
            if value is None:
                if optional:
                    return -1
                raise InputError(f"{who}: {where}: required (a DOF index or label)")
            if isinstance(value, str):
                if value not in index_of:
                    raise InputError(f"{who}: {where}: no DOF labelled '{value}'; labels: {', '.join(labels)}")
                return index_of[value]
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
                raise InputError(f"{who}: {where}: expected a DOF index or label, got {value!r}")
            if not 0 <= int(value) < n:
                raise InputError(f"{who}: {where}: DOF {int(value)} out of range: expected 0 .. {n - 1}")
            return int(value)

        if isinstance(wheelsets, Mapping) or not isinstance(wheelsets, Sequence) or len(wheelsets) == 0:
            raise InputError(f"{who}: wheelsets: expected a non-empty list of dicts "
                             f"{{'offset', 'z', 'roll', 'y'}}, got {wheelsets!r}")
        offsets, z, roll, y = [], [], [], []
        for w, ws in enumerate(wheelsets):
            where = f"wheelsets[{w}]"
            if not isinstance(ws, Mapping):
                raise InputError(f"{who}: {where}: expected a dict with keys offset, z, roll, y; got {ws!r}")
            unknown = set(ws) - {"offset", "z", "roll", "y"}
            if unknown:
                raise InputError(f"{who}: {where}: unknown key(s) {sorted(unknown)}; expected offset, z, roll, y")
            if "offset" not in ws or not _is_number(ws["offset"]) or not math.isfinite(ws["offset"]):
                raise InputError(f"{who}: {where}.offset: expected a finite number [m], got {ws.get('offset')!r}")
            offsets.append(float(ws["offset"]))
            z.append(dof(ws.get("z"), f"{where}.z", optional=False))
            roll.append(dof(ws.get("roll"), f"{where}.roll", optional=True))
            y.append(dof(ws.get("y"), f"{where}.y", optional=True))
        components = ("Y", "Z", "U", "V", "W")
        if car_body is None:
            body = [-1] * 5
        elif isinstance(car_body, Mapping):
            unknown = set(car_body) - set(components)
            if unknown:
                raise InputError(f"{who}: car_body: unknown key(s) {sorted(unknown)}; expected among Y, Z, U, V, W")
            body = [dof(car_body.get(c), f"car_body.{c}", optional=True) for c in components]
        else:
            if isinstance(car_body, str) or len(car_body) != 5:
                raise InputError(f"{who}: car_body: expected a dict or 5 DOFs (Y, Z, U, V, W), got {car_body!r}")
            body = [dof(v, f"car_body.{c}", optional=True) for c, v in zip(components, car_body)]
        loads = None
        if static_wheel_loads is not None:
            loads = np.array(static_wheel_loads, dtype=float)
            if loads.shape != (len(offsets), 2):
                raise InputError(f"{who}: static_wheel_loads: expected shape ({len(offsets)}, 2) "
                                 f"(n_wheelsets x [P_left, P_right]), got {loads.shape}")
            if not np.all(np.isfinite(loads)) or np.any(loads < 0):
                w, side = np.argwhere(~(loads >= 0))[0]
                raise InputError(f"{who}: static_wheel_loads[{w}, {side}]: expected a finite load >= 0 N, "
                                 f"got {loads[w, side]}")
        for key, value in (("gravity", gravity), ("half_contact_distance", half_contact_distance),
                           ("wheel_radius", wheel_radius), ("floor_height", floor_height)):
            if not _is_number(value):
                raise InputError(f"{who}: {key}: expected a number, got {value!r}")
        if length is None:
            length = max(offsets) + min(offsets)
        elif not _is_number(length):
            raise InputError(f"{who}: length: expected a number [m], got {length!r}")
        model = _cv.vehicle_from_matrices(
            name=str(name), M=mats[0], C=mats[1], K=mats[2], dof_labels=labels, offsets=offsets, z=z, roll=roll, y=y,
            static_wheel_loads=loads, gravity=float(gravity), half_contact_distance=float(half_contact_distance),
            wheel_radius=float(wheel_radius), length=float(length), car_body=body, floor_height=float(floor_height))
        self = cls.__new__(cls)
        self._kind = "matrices"
        self._model = model
        self._parameters = {}
        self._given = {}
        self.description = "from matrices"
        self.sources = ()
        self.assumed = {}
        self._integrators = {}
        self._linearised_speed = None if speed is None else float(speed)
        return self

    def _check_speed(self, speed: float) -> None:
        valid = getattr(self, "_linearised_speed", None)
        if valid is not None and abs(float(speed) / valid - 1.0) > 1e-9:
            raise InputError(f"vehicle '{self.name}': its matrices were linearised at {valid:g} m/s "
                             f"({valid * 3.6:g} km/h; creep terms 2 f22 / V) and cannot run at {float(speed):g} m/s; "
                             f"export them at this speed")

    def full_matrices(self, speed: float = 0.0) -> dict[str, Any]:
        """The matrices before the rail-following DOFs are eliminated, as :meth:`from_matrices`
        takes them: a dict with ``M, C, K`` ``(n, n)``, ``dof_labels``, ``wheelsets`` (the
        argument of :meth:`from_matrices`, DOFs as indices), ``car_body`` (dict) and ``speed``.
        A model with wheel-rail creep has its creep damping ``2 f22 / V`` at ``speed`` (> 0) in
        ``C``, acting against a massless rail-lateral DOF ``<wheelset>.rail_Y`` per wheelset."""
        f = self._model.full_matrices(float(speed))
        offsets = self.wheelset_offsets
        wheelsets = [{"offset": float(offsets[w]), "z": int(d[0]), "roll": None if d[1] < 0 else int(d[1]),
                      "y": None if d[2] < 0 else int(d[2])} for w, d in enumerate(f["rail_dofs"])]
        car_body = {c: int(i) for c, i in zip(("Y", "Z", "U", "V", "W"), f["car_body"]) if i >= 0}
        return {"M": f["M"], "C": f["C"], "K": f["K"], "dof_labels": list(f["dof_labels"]), "wheelsets": wheelsets,
                "car_body": car_body or None, "speed": f["speed"]}

    def with_parameters(self, name: str | None = None, **changes) -> Vehicle:
        """A copy with some parameters changed (e.g. damping for a sensitivity study)."""
        if self._kind == "matrices":
            raise InputError(f"vehicle '{self.name}' was built from matrices (kind 'matrices'): it has no parameters "
                             f"to change; build a new one with Vehicle.from_matrices")
        params = dict(self._given)
        params.update(changes)
        return Vehicle(self._kind, params, name=self.name if name is None else name,
                       description=self.description, sources=self.sources, assumed=self.assumed)

    def as_moving_forces(self) -> Vehicle:
        """The same axle loads and positions as constant moving forces."""
        return Vehicle("moving_forces", {
            "offsets": self.wheelset_offsets.tolist(), "axle_loads": self.axle_loads.tolist(),
            "length": self.length, "b0": self.b0, "r0": self.wheel_radius,
        }, name=f"{self.name} (moving forces)", description=self.description, sources=self.sources)

    # --- description -------------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self._model.name

    @property
    def kind(self) -> str:
        return self._kind

    @property
    def parameters(self) -> dict[str, Any]:
        """Every parameter of the model (given or default); empty for a vehicle from matrices."""
        return dict(self._parameters)

    @property
    def model(self) -> _cv.VehicleModel:
        """The compiled model (private API of the core)."""
        return self._model

    @property
    def n_dofs(self) -> int:
        return self._model.n_dofs

    @property
    def dof_labels(self) -> list[str]:
        """Labels ``"<body>.<component>"`` of the independent DOFs, e.g. ``"bogie_1.U"``."""
        return list(self._model.dof_labels)

    @property
    def M(self) -> np.ndarray:  # noqa: N802
        """Mass matrix of the independent DOFs, (n_dofs, n_dofs)."""
        return self._model.M

    @property
    def C(self) -> np.ndarray:  # noqa: N802
        """Suspension damping matrix (without creep), (n_dofs, n_dofs)."""
        return self._model.C

    @property
    def K(self) -> np.ndarray:  # noqa: N802
        """Suspension stiffness matrix (without creep), (n_dofs, n_dofs)."""
        return self._model.K

    @property
    def n_wheelsets(self) -> int:
        return self._model.n_wheelsets

    @property
    def wheelset_offsets(self) -> np.ndarray:
        """Axle positions behind the vehicle's leading end (m), front to rear: axle w runs at
        ``x_vehicle(t) - offset_w``."""
        return np.asarray(self._model.wheelset_offsets)

    @property
    def static_wheel_loads(self) -> np.ndarray:
        """Static wheel loads ``(n_wheelsets, 2)`` [P_left, P_right] (N)."""
        return np.asarray(self._model.static_wheel_loads)

    @property
    def axle_loads(self) -> np.ndarray:
        """Static axle loads (N), front to rear."""
        return self.static_wheel_loads.sum(axis=1)

    @property
    def b0(self) -> float:
        """Half distance between the wheel-rail contact points (m)."""
        return self._model.half_contact_distance

    @property
    def wheel_radius(self) -> float:
        return self._model.wheel_radius

    @property
    def length(self) -> float:
        """Coupler-to-coupler length (m)."""
        return self._model.length

    @property
    def mass(self) -> float:
        """Total mass (kg), including the mass equivalent of moving forces."""
        return self._model.total_mass

    @property
    def bodies(self) -> list[dict]:
        """Rigid bodies: name, mass, inertia, offset (behind the front), height above the rail."""
        return self._model.bodies

    @property
    def has_car_body(self) -> bool:
        return self._model.has_car_body

    def __repr__(self) -> str:
        return (f"Vehicle({self.name!r}, kind={self.kind!r}, {self.n_dofs} DOFs, {self.n_wheelsets} wheelsets, "
                f"{self.mass / 1000:.1f} t, {self.length:.3f} m)")

    # --- matrices and modes -------------------------------------------------------------------
    def matrices(self, speed: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(M, C, K)`` at ``speed`` (m/s), with the creep damping and creep stiffness terms."""
        t = self._model.speed_terms(float(speed))
        return self.M, t["C"], t["K"]

    def speed_terms(self, speed: float) -> dict[str, np.ndarray]:
        """All speed-dependent maps (see ``_core.vehicle.VehicleModel.speed_terms``):
        the forcing is ``X @ e + X_yaw @ psi`` with ``e`` the excitation of a step flattened to
        ``9 n_wheelsets``; wheel forces are ``P0 + F_u u + F_v v + F_e e + F_yaw psi``."""
        self._check_speed(speed)
        return self._model.speed_terms(float(speed))

    def _sprung_indices(self, wheelsets: str) -> np.ndarray:
        if wheelsets not in ("fixed", "free"):
            raise InputError(f"wheelsets must be 'fixed' or 'free', got {wheelsets!r}")
        keep = [i for i, lab in enumerate(self.dof_labels) if wheelsets == "free" or not lab.startswith("wheelset")]
        return np.asarray(keep, dtype=int)

    def modes(self, wheelsets: str = "fixed") -> tuple[np.ndarray, np.ndarray]:
        """Undamped modes on rigid track: ``(frequencies_hz, shapes)``.

        ``wheelsets="fixed"`` holds the wheelset lateral (and yaw) DOFs, the stiff-creep limit
        used for published vehicle frequencies; ``"free"`` keeps them with the suspension only
        (a car without gravitational stiffness then has a 0 Hz lateral rigid-body mode).
        ``shapes`` is ``(n_dofs, n_modes)``, mass-normalised, zero on held DOFs.
        """
        keep = self._sprung_indices(wheelsets)
        shapes = np.zeros((self.n_dofs, keep.size))
        if keep.size == 0:
            return np.zeros(0), shapes
        K, M = self.K[np.ix_(keep, keep)], self.M[np.ix_(keep, keep)]
        import scipy.linalg  # here, not at import: scipy.linalg costs start-up

        # A K from matrices may be unsymmetric (linearised creep): the modes of its symmetric part.
        with np.errstate(over="ignore", invalid="ignore"):
            sym = 0.5 * K + 0.5 * K.T
        if not (np.all(np.isfinite(sym)) and np.all(np.isfinite(M))):  # e.g. a parameter of 1e308
            raise InputError(f"vehicle {self.name!r}: its stiffness or mass matrix holds values beyond floating "
                             "point; check the parameters (and their units)")
        try:
            lam, vec = scipy.linalg.eigh(sym, M)
        except (ValueError, np.linalg.LinAlgError) as err:
            raise InputError(f"vehicle {self.name!r}: its mass and stiffness matrices have no modes ({err}); check "
                             "the parameters (masses > 0, stiffnesses >= 0)") from None
        lam = np.where(lam < 1e-9 * max(lam.max(), 1.0), 0.0, lam)
        shapes[keep, :] = vec
        return np.sqrt(lam) / (2.0 * math.pi), shapes

    def natural_frequencies(self, wheelsets: str = "fixed") -> np.ndarray:
        """Natural frequencies (Hz) on rigid track, ascending; see :meth:`modes`."""
        return self.modes(wheelsets)[0]

    def mode_table(self, wheelsets: str = "fixed") -> list[tuple[float, str]]:
        """``(frequency_hz, dominant DOF label)`` per mode, by kinetic-energy share."""
        f, shapes = self.modes(wheelsets)
        energy = shapes * (self.M @ shapes)  # M is full for a vehicle from matrices
        return [(float(fi), self.dof_labels[int(np.argmax(energy[:, k]))]) for k, fi in enumerate(f)]

    # --- linear stability ---------------------------------------------------------------------
    def eigenvalues(self, speed: float) -> np.ndarray:
        """Eigenvalues (1/s) of the first-order system on rigid, perfect track at ``speed``,
        sorted by decreasing real part; a positive real part is an unstable (hunting) mode."""
        M, C, K = self.matrices(speed)
        n = self.n_dofs
        if n == 0:
            return np.zeros(0, complex)
        import scipy.linalg  # here, not at import: scipy.linalg costs start-up

        A = np.block([[np.zeros((n, n)), np.eye(n)], [-scipy.linalg.solve(M, K), -scipy.linalg.solve(M, C)]])
        lam = np.linalg.eigvals(A)
        return lam[np.argsort(-lam.real)]

    def critical_speed(self, max_speed: float, *, tol: float = 0.01) -> float | None:
        """Lowest speed (m/s) up to ``max_speed`` at which a rigid-track mode becomes unstable
        (linear hunting), to ``tol`` m/s, or ``None`` if stable throughout.  Only models with a
        wheelset yaw DOF can lose stability (without it the contact is pure damping)."""
        def unstable(v: float) -> bool:
            lam = self.eigenvalues(v)
            return lam.size > 0 and lam[0].real > 1e-9 * max(1.0, np.abs(lam).max())

        grid = np.linspace(max_speed / 100.0, max_speed, 100)
        for k, v in enumerate(grid):
            if unstable(v):
                lo, hi = (grid[k - 1] if k else 0.0), v
                while hi - lo > tol:
                    mid = 0.5 * (lo + hi)
                    lo, hi = (lo, mid) if unstable(mid) else (mid, hi)
                return float(hi)
        return None

    # --- integration --------------------------------------------------------------------------
    def integrator(self, speed: float, dt: float, newmark: Newmark | None = None) -> _cv.VehicleIntegrator:
        """The (cached) integrator for ``speed`` and ``dt``: speed terms built and the Newmark
        matrix factorised once, reused by every pass (ISI iterations)."""
        self._check_speed(speed)
        nm = newmark or Newmark()
        key = (float(speed), float(dt), nm.beta, nm.gamma, nm.alpha)
        integ = self._integrators.get(key)
        if integ is None:
            integ = _cv.VehicleIntegrator(self._model, key[0], key[1], nm.beta, nm.gamma, nm.alpha)
            self._integrators[key] = integ
            self._warn_coarse_step(dt)
        return integ

    def _warn_coarse_step(self, dt: float) -> None:
        f = self.natural_frequencies("fixed")
        if f.size and dt * f.max() > 0.1:
            warnings.warn(f"vehicle '{self.name}': dt = {dt:g} s resolves its highest rigid-track mode "
                          f"({f.max():.1f} Hz) with fewer than 10 steps per period", TrainbridgeWarning,
                          stacklevel=3)

    def check_excitation(self, excitation) -> np.ndarray:
        """The excitation as a C-ordered float64 array ``(n_steps+1, n_wheelsets, 9)`` (no copy
        when it already is one); an :class:`InputError` names the vehicle and the shape."""
        e = np.ascontiguousarray(excitation, dtype=np.float64)
        if e.ndim != 3 or e.shape[1:] != (self.n_wheelsets, 9) or e.shape[0] < 1:
            raise InputError(f"vehicle '{self.name}': excitation must have shape (n_steps+1, {self.n_wheelsets}, 9), "
                             f"got {np.shape(excitation)}")
        return e

    def run(self, excitation, speed: float | None, dt: float, *, newmark: Newmark | None = None,
            initial: str = "static", u0=None, v0=None, keep_dofs: bool = True, floor_points=None,
            rail_yaw=None, check_wheel_loads: bool = True, speeds=None, accelerations=None,
            longitudinal_force: str = "ignore") -> VehicleResponse:
        """One whole-run pass over ``excitation`` ``(n_steps+1, n_wheelsets, 9)``.

        ``initial``: ``"static"`` (equilibrium with the initial rail position, quasi-static
        velocity), ``"rest"`` (zero dynamic DOFs) or ``"given"`` (``u0``, ``v0``).
        ``floor_points``: ``(k, 2)`` car-body floor points (x forward of the car-body CG, y left,
        m) whose lateral and vertical accelerations are returned.  ``rail_yaw``:
        ``(n_steps+1, n_wheelsets)`` rail yaw angle for models with wheelset yaw (default: the
        lateral rail velocity over the speed, exact on a laterally fixed track).  A negative wheel
        load raises :class:`~trainbridge.SolverError` unless ``check_wheel_loads=False``.

        A speed that changes: ``speeds`` [m/s] and ``accelerations`` [m/s²] ``(n_steps+1,)`` along
        the direction of travel (``speed`` then may be None); the creep terms (∝ 1/V) follow the
        speed step by step, and the excitation must hold the rail's total time derivatives at that
        speed (:func:`trainbridge.crossing.excitation_along`). ``longitudinal_force="include"``
        adds the pitch moments −m h a of the bodies (:func:`trainbridge.motion.check_longitudinal_force`).
        """
        from trainbridge.motion import check_longitudinal_force

        e = self.check_excitation(excitation)
        include = check_longitudinal_force(longitudinal_force) == "include"
        motion: dict = {"speeds": None, "accelerations": None, "longitudinal_inertia": False}  # constant speed
        if speeds is not None or accelerations is not None:
            motion = self._motion_arrays(speeds, accelerations, e.shape[0], include)
            if speed is None:
                speed = float(motion["speeds"].max()) or 1.0
        elif speed is None:
            raise InputError(f"vehicle '{self.name}': run needs a speed or speeds")
        integ = self.integrator(speed, dt, newmark)
        fp = None if floor_points is None else np.ascontiguousarray(np.atleast_2d(floor_points), dtype=float)
        yaw = None if rail_yaw is None else np.ascontiguousarray(rail_yaw, dtype=float)
        out = integ.run(excitation=e, rail_yaw=yaw, initial=initial,
                        u0=None if u0 is None else np.asarray(u0, float),
                        v0=None if v0 is None else np.asarray(v0, float),
                        keep_dofs=keep_dofs, floor_points=fp, check_wheel_loads=check_wheel_loads,
                        label=f"vehicle '{self.name}'", **motion)
        return VehicleResponse.from_core(self, float(speed), float(dt), out, fp)

    def _motion_arrays(self, speeds, accelerations, n_samples: int, include: bool) -> dict:
        who = f"vehicle '{self.name}'"
        if speeds is None:
            raise InputError(f"{who}: accelerations need speeds (a constant speed has no acceleration)")
        if getattr(self, "_linearised_speed", None) is not None:
            raise InputError(f"{who}: its matrices hold for one speed ({self._linearised_speed:g} m/s); it cannot "
                             f"run at a speed that changes")
        out = {}
        for key, value in (("speeds", speeds), ("accelerations", accelerations)):
            if value is None:
                continue
            arr = np.ascontiguousarray(value, dtype=float)
            if arr.shape != (n_samples,) or not np.all(np.isfinite(arr)):
                raise InputError(f"{who}: {key} must be {n_samples} finite values (one per sample), got shape "
                                 f"{arr.shape}")
            out[key] = arr
        if np.any(out["speeds"] < 0):
            raise InputError(f"{who}: speeds must be >= 0 (along the direction of travel)")
        if "accelerations" not in out:
            out["accelerations"] = np.zeros(n_samples)
        out["longitudinal_inertia"] = include
        return out

    # --- excitation on rigid track ------------------------------------------------------------
    def rigid_track_excitation(self, speed: float, dt: float, n_steps: int, *, profile=None,
                               x_front: float = 0.0) -> np.ndarray:
        """Rail excitation ``(n_steps+1, n_wheelsets, 9)`` of this vehicle on a rigid track.

        ``profile`` is a track irregularity with ``evaluate_components(x, derivative)`` returning
        ``(vertical, cross_level, alignment, gauge)`` (e.g. a
        :class:`trainbridge.irregularity.TrackProfile`), or ``None`` for a perfect track.
        ``x_front`` is the abscissa of the vehicle's leading end at t = 0.  The cross-level angle
        is ``cross_level / (2 b0)``; velocities are ``V r'``, accelerations ``V² r''``.
        """
        return excitation_on_rigid_track(self.wheelset_offsets, self.b0, speed, dt, n_steps, profile, x_front)


def excitation_on_rigid_track(offsets, b0: float, speed: float, dt: float, n_steps: int, profile=None,
                              x_front: float = 0.0) -> np.ndarray:
    """Excitation of axles at ``offsets`` behind a front at ``x_front + speed t`` (see
    :meth:`Vehicle.rigid_track_excitation`)."""
    offsets = np.asarray(offsets, dtype=float)
    if not (speed >= 0 and dt > 0 and int(n_steps) >= 0):
        raise InputError(f"need speed >= 0, dt > 0, n_steps >= 0; got {speed}, {dt}, {n_steps}")
    t = dt * np.arange(int(n_steps) + 1)
    e = np.zeros((t.size, offsets.size, 9))
    if profile is None:
        return e
    # (n_wheelsets, n_steps+1): uniformly spaced along the last axis (fast path of series profiles)
    x = x_front - offsets[:, None] + speed * t[None, :]
    for d, scale in ((0, 1.0), (1, speed), (2, speed**2)):
        comp = profile.evaluate_components(x, d)
        e[:, :, 0 + d] = scale * np.asarray(comp.vertical).T
        e[:, :, 3 + d] = scale * np.asarray(comp.cross_level).T / (2.0 * b0)
        e[:, :, 6 + d] = scale * np.asarray(comp.alignment).T
    return e


def train_excitation_on_rigid_track(starts, b0, speed: float, dt: float, n_steps: int, profile=None) -> np.ndarray:
    """Excitation ``(n_steps+1, n_wheelsets, 9)`` of a whole train on a rigid track: wheelset w at
    ``starts[w] + speed t_n`` (m, t_n = n dt) with contact half-distance ``b0[w]`` (m), channels as
    :meth:`Vehicle.rigid_track_excitation`. A profile with ``on_grid`` (every
    :class:`trainbridge.irregularity.TrackProfile`) is evaluated along the wheelsets' rows at
    once, a series profile on grids it keeps for later runs (the wheelsets whose positions differ
    by whole steps share one, and so do the runs of every speed at the same travel per step);
    another object by ``evaluate_components``."""
    starts = np.asarray(starts, dtype=float).reshape(-1)
    b0 = np.broadcast_to(np.asarray(b0, dtype=float), starts.shape)
    if not (speed >= 0 and dt > 0 and int(n_steps) >= 0):
        raise InputError(f"need speed >= 0, dt > 0, n_steps >= 0; got {speed}, {dt}, {n_steps}")
    count = int(n_steps) + 1
    if profile is None:
        return np.zeros((count, starts.size, 9))
    if not hasattr(profile, "on_grid") or speed == 0:
        return np.concatenate([excitation_on_rigid_track([0.0], b, speed, dt, n_steps, profile, x)
                               for x, b in zip(starts, b0)], axis=1)
    e = profile.on_grid(starts, speed * dt, count, 3)  # vertical, cross-level, alignment (gauge excites nothing)
    e[:, :, 1::3] *= speed
    e[:, :, 2::3] *= speed * speed
    e[:, :, 3:6] /= 2.0 * b0[None, :, None]
    return e


@dataclass(frozen=True)
class VehicleResponse:
    """Result of a vehicle pass.

    ``forces`` ``(n_steps+1, n_wheelsets, 4)`` [P_left, P_right, H_left, H_right] (N), the
    wheels on the rails (P + down, H + left); ``u, v, a`` ``(n_steps+1, n_dofs)`` DOF histories
    (``None`` without ``keep_dofs``); ``floor_accelerations`` ``(n_steps+1, k, 2)`` [lateral,
    vertical] (m/s²) at ``floor_points``.
    """

    vehicle: Vehicle
    speed: float
    dt: float
    forces: np.ndarray
    u: np.ndarray | None
    v: np.ndarray | None
    a: np.ndarray | None
    floor_accelerations: np.ndarray | None
    floor_points: np.ndarray | None

    @classmethod
    def from_core(cls, vehicle, speed, dt, out: dict, floor_points) -> VehicleResponse:
        """The response of ``vehicle`` from the compiled core's pass output ``out`` (for the
        vehicle and train passes; users get it from :meth:`Vehicle.run_pass`)."""
        return cls(vehicle, speed, dt, out["forces"], out.get("u"), out.get("v"), out.get("a"),
                   out.get("floor_accelerations"), floor_points)

    @property
    def n_steps(self) -> int:
        return self.forces.shape[0] - 1

    @property
    def time(self) -> np.ndarray:
        return self.dt * np.arange(self.n_steps + 1)

    @property
    def wheel_loads(self) -> np.ndarray:
        """Vertical wheel forces P ``(n_steps+1, n_wheelsets, 2)`` [left, right] (N)."""
        return self.forces[:, :, 0:2]

    @property
    def lateral_forces(self) -> np.ndarray:
        """Lateral wheel forces H ``(n_steps+1, n_wheelsets, 2)`` [left, right] (N)."""
        return self.forces[:, :, 2:4]

    def dof(self, label: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Displacement, velocity and acceleration history of one DOF, e.g. ``"car_body.Z"``."""
        if self.u is None:
            raise InputError("the DOF histories were not kept (keep_dofs=False)")
        labels = self.vehicle.dof_labels
        if label not in labels:
            raise InputError(f"vehicle '{self.vehicle.name}' has no DOF '{label}'; DOFs: {', '.join(labels)}")
        i = labels.index(label)
        return self.u[:, i], self.v[:, i], self.a[:, i]

    # --- running-safety indices (TB 10621, EN 14363), the formulas of the index registry ----------
    # (trainbridge.indices.safety, imported on call: the vehicle model does not load the indices)
    def wheel_unloading(self) -> np.ndarray:
        """Wheel-load reduction rate ``(P_static - P) / P_static`` per wheel ``(n_steps+1, n_ws, 2)``
        against each wheel's own static load (limit 0.6, TB 10621 / EN 14363); the check's
        ``wheel_unloading`` uses the axle's mean static load, the same for a symmetric vehicle."""
        from trainbridge.indices.safety import unloading_ratio

        return unloading_ratio(self.wheel_loads, self.vehicle.static_wheel_loads[None, :, :])

    def derailment_coefficient(self) -> np.ndarray:
        """Lateral over vertical wheel force ``|H| / P`` per wheel ``(n_steps+1, n_ws, 2)``
        (Q/P in Chinese notation, Y/Q in European; limit 0.8); infinite where ``P <= 0``, as the
        check's ``derailment_factor``."""
        from trainbridge.indices.safety import lateral_over_vertical

        return lateral_over_vertical(self.lateral_forces, self.wheel_loads)

    def wheelset_lateral_force(self) -> np.ndarray:
        """Wheelset lateral force ``H_left + H_right`` ``(n_steps+1, n_ws)`` (N), to compare with
        :func:`prudhomme_limit`."""
        from trainbridge.indices.safety import axle_lateral_force

        return axle_lateral_force(self.lateral_forces)


def prudhomme_limit(static_axle_load, alpha: float = 1.0):
    """Prud'homme / EN 14363 limit of the wheelset lateral force ``alpha (10 kN + P0 / 3)`` (N) for
    a static axle load ``P0`` (N); alpha = 1 for passenger stock, 0.85 for freight."""
    return alpha * (10e3 + np.asarray(static_axle_load, dtype=float) / 3.0)


__all__ = [
    "EXCITATION_CHANNELS",
    "FORCE_CHANNELS",
    "VEHICLE_KINDS",
    "Vehicle",
    "VehicleResponse",
    "excitation_on_rigid_track",
    "train_excitation_on_rigid_track",
    "prudhomme_limit",
]
