"""The train library: vehicle parameter sets and formations shipped as TOML files.

Files live in ``trainbridge/data/trains/``; each may define vehicles and trains::

    [vehicles.<name>]
    kind = "four_axle_car"          # a factory of trainbridge.vehicle (see VEHICLE_KINDS)
    description = "..."
    sources = ["..."]
    [vehicles.<name>.parameters]    # SI values, names as in trainbridge.Vehicle
    m_c = 48000.0
    [vehicles.<name>.assumed]       # parameter = "what was assumed and why"

    [trains.<name>]
    description = "..."
    vehicles = ["<vehicle>", ...]   # front to rear
    positions = [0.0, 24.775, ...]  # optional: leading end of each vehicle behind the train front

    [trains.<name>]                 # generated formations
    kind = "hslm_a"                 # EN 1991-2 HSLM-A: N, D, d, P

A user file has the same layout; its vehicles may also name library vehicles.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any, TypeVar

from trainbridge.errors import InputError

DATA_DIR = Path(__file__).parent / "data" / "trains"


@dataclass(frozen=True)
class VehicleSpec:
    """A named vehicle parameter set as read from a file."""

    name: str
    kind: str
    parameters: dict[str, Any]
    description: str = ""
    sources: tuple[str, ...] = ()
    assumed: dict[str, str] = field(default_factory=dict)
    file: str = ""


@dataclass(frozen=True)
class TrainSpec:
    """A named formation as read from a file: vehicle names (or a generator kind and its data)."""

    name: str
    vehicles: tuple[str, ...] = ()
    positions: tuple[float, ...] | None = None
    kind: str = "formation"
    data: dict[str, Any] = field(default_factory=dict)
    description: str = ""
    file: str = ""


_VEHICLE_KEYS = {"kind", "description", "sources", "parameters", "assumed"}
_TRAIN_KEYS = {"kind", "description", "vehicles", "positions", "sources"}


def _table(obj, where: str) -> dict:
    if not isinstance(obj, dict):
        raise InputError(f"{where} must be a table, got {type(obj).__name__}")
    return obj


def _check_texts(entry: dict, where: str) -> None:
    """``kind`` and ``description`` strings, ``sources`` a list of strings, ``assumed`` a table of
    strings, where a file gives them."""
    for key in ("kind", "description"):
        if key in entry and not isinstance(entry[key], str):
            raise InputError(f"{where}.{key}: got {_short(entry[key])}; expected a string")
    sources = entry.get("sources", [])
    if not (isinstance(sources, list) and all(isinstance(v, str) for v in sources)):
        raise InputError(f"{where}.sources: got {_short(entry['sources'])}; expected a list of strings")
    assumed = entry.get("assumed", {})
    if isinstance(assumed, dict) and not all(isinstance(v, str) for v in assumed.values()):
        raise InputError(f"{where}.assumed: expected a table of strings (parameter = \"why\")")


def read_file(path) -> tuple[dict[str, VehicleSpec], dict[str, TrainSpec]]:
    """Vehicles and trains defined in one TOML file; errors name the file and the key."""
    from trainbridge._files import MAX_TEXT_BYTES, file_problem, read_text

    path = Path(path)
    if file_problem(path) == "does not exist":
        raise InputError(f"train file {path} does not exist")
    text = read_text(path, "train file", MAX_TEXT_BYTES)  # a regular UTF-8 file: no FIFO, device or binary
    try:
        doc = tomllib.loads(text)
    except ValueError as exc:  # TOMLDecodeError, or an integer of more digits than Python converts
        raise InputError(f"train file {path}: not valid TOML: {exc}") from None
    unknown = set(doc) - {"vehicles", "trains"}
    if unknown:
        raise InputError(f"{path}: unknown top-level table(s) {sorted(unknown)}; expected 'vehicles' and/or 'trains'")
    vehicles: dict[str, VehicleSpec] = {}
    for name, entry in _table(doc.get("vehicles", {}), f"{path}: [vehicles]").items():
        where = f"{path}: vehicles.{name}"
        entry = _table(entry, where)
        extra = set(entry) - _VEHICLE_KEYS
        if extra:
            raise InputError(f"{where}: unknown key(s) {sorted(extra)}; expected {sorted(_VEHICLE_KEYS)}")
        if "kind" not in entry or "parameters" not in entry:
            raise InputError(f"{where}: needs 'kind' and a [vehicles.{name}.parameters] table")
        _check_texts(entry, where)
        vehicles[name] = VehicleSpec(
            name=name,
            kind=str(entry["kind"]),
            parameters=dict(_table(entry["parameters"], f"{where}.parameters")),
            description=str(entry.get("description", "")),
            sources=tuple(str(s) for s in entry.get("sources", ())),
            assumed={str(k): str(v) for k, v in _table(entry.get("assumed", {}), f"{where}.assumed").items()},
            file=str(path),
        )
    trains: dict[str, TrainSpec] = {}
    for name, entry in _table(doc.get("trains", {}), f"{path}: [trains]").items():
        where = f"{path}: trains.{name}"
        entry = dict(_table(entry, where))
        _check_texts(entry, where)
        kind = str(entry.pop("kind", "formation"))
        description = str(entry.pop("description", ""))
        entry.pop("sources", None)
        if kind == "formation":
            extra = set(entry) - _TRAIN_KEYS
            if extra:
                raise InputError(f"{where}: unknown key(s) {sorted(extra)}; expected {sorted(_TRAIN_KEYS)}")
            names = entry.get("vehicles")
            if not isinstance(names, list) or not names or not all(isinstance(v, str) for v in names):
                raise InputError(f"{where}: 'vehicles' must be a non-empty list of vehicle names")
            positions = entry.get("positions")
            if positions is not None:
                if not isinstance(positions, list) or len(positions) != len(names) or not all(
                        isinstance(p, (int, float)) and not isinstance(p, bool) for p in positions):
                    raise InputError(f"{where}: 'positions' must list one number per vehicle ({len(names)}), got "
                                     f"{_short(positions)}")
                positions = tuple(float(p) for p in positions)
            trains[name] = TrainSpec(name, tuple(names), positions, description=description, file=str(path))
        elif kind == "hslm_a":
            trains[name] = TrainSpec(name, kind=kind, data=_hslm_a_data(entry, where), description=description,
                                     file=str(path))
        else:
            trains[name] = TrainSpec(name, kind=kind, data=entry, description=description, file=str(path))
    return vehicles, trains


#: The keys of a generated HSLM-A train (``kind = "hslm_a"``): EN 1991-2 Table 6.3's N (coaches),
#: D (coach length, m), d (bogie axle spacing, m) and P (axle load, N).
_HSLM_A_KEYS = {"N": "an integer >= 1", "D": "a length > 0 [m]", "d": "a length > 0 [m]", "P": "a force > 0 [N]"}


_Spec = TypeVar("_Spec", "VehicleSpec", "TrainSpec")


def file_entry(path, entries: dict[str, _Spec], name: str | None, what: str) -> _Spec:
    """The entry ``name`` of the ``entries`` (vehicles or trains, ``what`` in the singular) that
    :func:`read_file` read from ``path``; with no ``name`` the file's only one."""
    if name is None:
        if len(entries) != 1:
            raise InputError(f"{path}: defines {len(entries)} {what}s ({', '.join(entries) or 'none'}); pass name=")
        name = next(iter(entries))
    if name not in entries:
        raise InputError(f"{path}: no {what} '{name}'; defined: {', '.join(entries) or 'none'}")
    return entries[name]


def _hslm_a_data(entry: dict, where: str) -> dict:
    """The N, D, d, P of an hslm_a train table, each of its type and > 0; errors name the key."""
    extra = sorted(set(entry) - set(_HSLM_A_KEYS))
    if extra:
        raise InputError(f"{where}: unknown key(s) {extra} for kind 'hslm_a'; expected {sorted(_HSLM_A_KEYS)}")
    missing = [k for k in _HSLM_A_KEYS if k not in entry]
    if missing:
        raise InputError(f"{where}: kind 'hslm_a' needs {', '.join(missing)} ({', '.join(_HSLM_A_KEYS)})")
    for key, expected in _HSLM_A_KEYS.items():
        value = entry[key]
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        if not number or (key == "N" and not isinstance(value, int)) or not (0 < value < float("inf")):
            raise InputError(f"{where}.{key}: got {_short(value)}; expected {expected}")
    return dict(entry)


def _short(value, limit: int = 60) -> str:
    """``repr`` of a value from a file (control characters escaped), cut at ``limit`` characters."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


@lru_cache(maxsize=1)
def _library() -> tuple[dict[str, VehicleSpec], dict[str, TrainSpec]]:
    vehicles: dict[str, VehicleSpec] = {}
    trains: dict[str, TrainSpec] = {}
    for path in sorted(DATA_DIR.glob("*.toml")):
        v, t = read_file(path)
        for name in set(v) & set(vehicles):
            raise InputError(f"library vehicle '{name}' defined twice ({vehicles[name].file}, {path})")
        for name in set(t) & set(trains):
            raise InputError(f"library train '{name}' defined twice ({trains[name].file}, {path})")
        vehicles.update(v)
        trains.update(t)
    return vehicles, trains


def vehicle_names() -> list[str]:
    """Names of the library vehicles."""
    return sorted(_library()[0])


def train_names() -> list[str]:
    """Names of the library trains."""
    return sorted(_library()[1])


def vehicle_spec(name: str) -> VehicleSpec:
    """The library vehicle called ``name``."""
    vehicles = _library()[0]
    if name not in vehicles:
        raise InputError(f"no library vehicle '{name}'; available: {', '.join(sorted(vehicles))}")
    return vehicles[name]


def train_spec(name: str) -> TrainSpec:
    """The library train called ``name``."""
    trains = _library()[1]
    if name not in trains:
        raise InputError(f"no library train '{name}'; available: {', '.join(sorted(trains))}")
    return trains[name]


__all__ = [
    "DATA_DIR",
    "TrainSpec",
    "VehicleSpec",
    "file_entry",
    "read_file",
    "train_names",
    "train_spec",
    "vehicle_names",
    "vehicle_spec",
]
