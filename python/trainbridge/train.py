"""Trains: sequences of vehicles with their positions, and the parallel train pass.

Positions are measured from the front of the train, rearwards: vehicle ``k`` has its leading end
``positions[k]`` behind the train front, so its axle ``w`` runs at track abscissa
``x_front(t) - positions[k] - vehicle.wheelset_offsets[w]``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from trainbridge import _core
from trainbridge import library as _library
from trainbridge.errors import InputError
from trainbridge.bridge import Newmark
from trainbridge.vehicle import Vehicle, VehicleResponse, excitation_on_rigid_track

_OVERLAP_TOL = 1e-9  # m: positions typed as sums of lengths may round


def hslm_a_axle_positions(N: int, D: float, d: float) -> np.ndarray:
    """Axle positions (m from the first axle) of an HSLM-A train of EN 1991-2 (Table 6.3,
    Figure 6.12): ``N`` intermediate coaches of length ``D``, bogie axle
    spacing ``d``."""
    if int(N) != N or N < 1 or not (D > 0 and d > 0):
        raise InputError(f"HSLM-A needs integer N >= 1, D > 0, d > 0; got N={N}, D={D}, d={d}")
    front = [0.0, 3.0, 14.0, 17.0, 20.525, 20.525 + d]
    for j in range(1, int(N) + 2):
        centre = 18.7625 + D * j
        front += [centre - d / 2, centre + d / 2]
    total = 2 * 18.7625 + D * (int(N) + 2)
    rear = [total - x for x in reversed(front[:6])]
    return np.asarray(front + rear)


class Train:
    """A sequence of vehicles and their positions (leading end behind the train front, m).

    ``positions`` defaults to the vehicles coupled end to end.  Vehicles may repeat (the same
    :class:`~trainbridge.Vehicle` object several times): they then share one integrator.
    """

    def __init__(self, vehicles: Sequence[Vehicle], positions: Sequence[float] | None = None, *,
                 name: str = "train", description: str = ""):
        vehicles = tuple(vehicles)
        if not vehicles:
            raise InputError(f"train '{name}': needs at least one vehicle")
        for k, v in enumerate(vehicles):
            if not isinstance(v, Vehicle):
                raise InputError(f"train '{name}': vehicle {k + 1} is a {type(v).__name__}, not a trainbridge.Vehicle")
        lengths = np.array([v.length for v in vehicles])
        if positions is None:
            positions = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
        positions = np.asarray(positions, dtype=float)
        if positions.shape != (len(vehicles),) or not np.all(np.isfinite(positions)):
            raise InputError(f"train '{name}': positions must be {len(vehicles)} finite numbers, got {positions!r}")
        if positions[0] < 0:
            raise InputError(f"train '{name}': position of vehicle 1 ('{vehicles[0].name}') must be >= 0, "
                             f"got {positions[0]}")
        for k in range(len(vehicles) - 1):
            gap = positions[k + 1] - (positions[k] + lengths[k])
            if gap < -_OVERLAP_TOL:
                raise InputError(
                    f"train '{name}': vehicle {k + 1} ('{vehicles[k].name}', at {positions[k]:.6g} m, "
                    f"{lengths[k]:.6g} m long) and vehicle {k + 2} ('{vehicles[k + 1].name}', at "
                    f"{positions[k + 1]:.6g} m) overlap by {-gap:.6g} m")
        self.name = name
        self.description = description
        self._vehicles = vehicles
        self._positions = positions
        self._positions.flags.writeable = False

    # --- construction ----------------------------------------------------------------------
    @classmethod
    def from_library(cls, name: str) -> Train:
        """A library train: ``"ice3_8car"``, ``"ice3_16car"``, ``"ave_s103_8car"``,
        ``"hslm_a1"`` … ``"hslm_a10"``; see :func:`trainbridge.library.train_names`."""
        return cls._from_spec(_library.train_spec(name), {})

    @classmethod
    def from_file(cls, path, name: str | None = None) -> Train:
        """A train defined in a TOML file; its vehicles are defined in the same file or are
        library vehicles (layout: :mod:`trainbridge.library`)."""
        vehicles, trains = _library.read_file(path)
        return cls._from_spec(_library.file_entry(path, trains, name, "train"), vehicles)

    @classmethod
    def from_table(cls, path, name: str | None = None, *, sheet: str | None = None) -> Train:
        """A train of moving forces from a CSV or Excel table of axle positions (from the front, m)
        and loads (unit in the header: N, kN, MN or t), optionally with a vehicle column; ``name``
        defaults to the file's stem, ``sheet`` picks an Excel sheet (default the first). Layout
        and errors: :mod:`trainbridge.train_table` and ``docs/trains.md``."""
        from trainbridge.train_table import train_from_table

        return train_from_table(path, name=name, sheet=sheet)

    @classmethod
    def _from_spec(cls, spec: _library.TrainSpec, local: dict[str, _library.VehicleSpec]) -> Train:
        if spec.kind == "hslm_a":
            return cls.hslm_a(name=spec.name, **spec.data)
        if spec.kind != "formation":
            raise InputError(f"{spec.file}: trains.{spec.name}: unknown kind '{spec.kind}' "
                             f"(expected a formation or 'hslm_a')")
        built: dict[str, Vehicle] = {}
        for vname in dict.fromkeys(spec.vehicles):
            if vname in local:
                built[vname] = Vehicle.from_spec(local[vname])
            else:
                try:
                    built[vname] = Vehicle.from_library(vname)
                except InputError:
                    raise InputError(f"{spec.file}: trains.{spec.name}: vehicle '{vname}' is neither defined in "
                                     f"the file nor a library vehicle") from None
        return cls([built[v] for v in spec.vehicles], spec.positions, name=spec.name, description=spec.description)

    @classmethod
    def hslm_a(cls, number: int | None = None, *, N: int | None = None, D: float | None = None,
               d: float | None = None, P: float | None = None, name: str | None = None) -> Train:
        """HSLM-A train ``number`` (1…10) of EN 1991-2, or one with explicit ``N, D, d, P`` (P in N
        per axle), as one moving-force vehicle."""
        if number is not None:
            spec = _library.train_spec(f"hslm_a{int(number)}")
            return cls._from_spec(spec, {})
        if None in (N, D, d, P):
            raise InputError("Train.hslm_a needs a train number or all of N, D, d, P")
        x = hslm_a_axle_positions(N, D, d)
        name = name or f"HSLM-A (N={N}, D={D}, d={d})"
        vehicle = Vehicle.moving_forces(name=name, offsets=x.tolist(), axle_loads=[float(P)] * x.size,
                                        length=float(x[-1]))
        return cls([vehicle], name=name, description="EN 1991-2 HSLM-A moving forces")

    def _map_vehicles(self, fn, name: str) -> Train:
        """The same formation with ``fn(vehicle)`` for each distinct vehicle (repeats stay shared)."""
        new: dict[int, Vehicle] = {}
        for v in self._vehicles:
            if id(v) not in new:
                new[id(v)] = fn(v)
        return Train([new[id(v)] for v in self._vehicles], self._positions, name=name, description=self.description)

    def with_vehicle_parameters(self, **changes) -> Train:
        """The same formation with parameters changed in every vehicle (e.g. ``c2z=6e4``)."""
        return self._map_vehicles(lambda v: v.with_parameters(**changes), self.name)

    def as_moving_forces(self) -> Train:
        """The same axle loads and positions as constant moving forces."""
        return self._map_vehicles(Vehicle.as_moving_forces, f"{self.name} (moving forces)")

    # --- description -------------------------------------------------------------------------
    @property
    def vehicles(self) -> tuple[Vehicle, ...]:
        return self._vehicles

    @property
    def positions(self) -> np.ndarray:
        """Leading end of each vehicle behind the train front (m)."""
        return self._positions

    @property
    def n_vehicles(self) -> int:
        return len(self._vehicles)

    def __len__(self) -> int:
        return len(self._vehicles)

    def __iter__(self):
        return iter(self._vehicles)

    def __getitem__(self, k: int) -> Vehicle:
        return self._vehicles[k]

    @property
    def length(self) -> float:
        """Train length from the front to the rear end of the last vehicle (m)."""
        return float(max(p + v.length for p, v in zip(self._positions, self._vehicles)))

    def wheelset_positions(self) -> list[np.ndarray]:
        """Per vehicle, its axle positions behind the train front (m)."""
        return [p + v.wheelset_offsets for p, v in zip(self._positions, self._vehicles)]

    @property
    def axle_positions(self) -> np.ndarray:
        """All axle positions behind the train front (m), front to rear."""
        return np.concatenate(self.wheelset_positions())

    @property
    def n_axles(self) -> int:
        return int(sum(v.n_wheelsets for v in self._vehicles))

    @property
    def axle_loads(self) -> np.ndarray:
        """Static axle loads (N), in the order of :attr:`axle_positions`."""
        return np.concatenate([v.axle_loads for v in self._vehicles])

    @property
    def mass(self) -> float:
        return float(sum(v.mass for v in self._vehicles))

    @property
    def weight(self) -> float:
        """Sum of the static axle loads (N)."""
        return float(self.axle_loads.sum())

    def __repr__(self) -> str:
        return (f"Train({self.name!r}, {self.n_vehicles} vehicles, {self.n_axles} axles, "
                f"{self.length:.3f} m, {self.weight / 1e3:.1f} kN)")

    # --- excitation and passes ----------------------------------------------------------------
    def rigid_track_excitations(self, speed: float, dt: float, n_steps: int, *, profile=None,
                                x_front: float = 0.0) -> list[np.ndarray]:
        """Per vehicle, its excitation on a rigid track with irregularity ``profile`` (see
        :meth:`Vehicle.rigid_track_excitation`), the train front at ``x_front + speed t``."""
        return [excitation_on_rigid_track(v.wheelset_offsets, v.b0, speed, dt, n_steps, profile, x_front - p)
                for p, v in zip(self._positions, self._vehicles)]

    def run(self, excitations: Sequence, speed: float, dt: float, *, newmark: Newmark | None = None,
            threads: int = 0, initial: str = "static", initial_states: Sequence | None = None,
            keep_dofs: bool = True, floor_points=None, rail_yaw: Sequence | None = None,
            check_wheel_loads: bool = True) -> list[VehicleResponse]:
        """One pass of every vehicle over its excitation (a list, one array per vehicle, shapes as
        :meth:`Vehicle.run`), integrated in parallel over vehicles with ``threads`` threads
        (0: all cores, 1: serial); results are identical whatever the thread count.

        ``initial_states``: per vehicle ``(u0, v0)`` (sets ``initial="given"``), e.g. the end
        state of a previous time window.  ``floor_points`` apply to every vehicle with a car body.
        """
        n = self.n_vehicles
        if len(excitations) != n:
            raise InputError(f"train '{self.name}': {len(excitations)} excitations for {n} vehicles")
        if int(threads) != threads or threads < 0:
            raise InputError(f"train '{self.name}': threads must be an integer >= 0, got {threads!r}")
        ex = [v.check_excitation(e) for v, e in zip(self._vehicles, excitations)]
        steps = {e.shape[0] for e in ex}
        if len(steps) != 1:
            raise InputError(f"train '{self.name}': the excitations have different numbers of steps {sorted(steps)}")
        integrators = [v.integrator(speed, dt, newmark) for v in self._vehicles]
        if initial_states is not None:
            if len(initial_states) != n:
                raise InputError(f"train '{self.name}': {len(initial_states)} initial states for {n} vehicles")
            initial = "given"
            u0 = [np.asarray(s[0], float) for s in initial_states]
            v0 = [np.asarray(s[1], float) for s in initial_states]
        else:
            u0 = v0 = [None] * n
        yaw = [None] * n if rail_yaw is None else [None if y is None else np.ascontiguousarray(y, float)
                                                   for y in rail_yaw]
        if len(yaw) != n:
            raise InputError(f"train '{self.name}': {len(yaw)} rail_yaw arrays for {n} vehicles")
        fp = None if floor_points is None else np.ascontiguousarray(np.atleast_2d(floor_points), dtype=float)
        labels = [f"vehicle {k + 1} ('{v.name}') of train '{self.name}'" for k, v in enumerate(self._vehicles)]
        outs = _core.vehicle.run_train(
            integrators=integrators, excitations=ex, rail_yaw=yaw, labels=labels, initial=initial, u0=u0, v0=v0,
            keep_dofs=keep_dofs, floor_points=fp, check_wheel_loads=check_wheel_loads, n_threads=int(threads))
        return [VehicleResponse.from_core(v, float(speed), float(dt), o, fp if v.has_car_body else None)
                for v, o in zip(self._vehicles, outs)]


__all__ = ["Train", "hslm_a_axle_positions"]
