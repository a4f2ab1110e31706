"""Fully coupled train–bridge solver and the moving-mass bridge pass.

:func:`run_coupled` advances the vehicles and the bridge **together** in every time step, on the
same grid, with the same models and the same Newmark/HHT parameters as the inter-system iteration
(ISI, :mod:`trainbridge.isi`).  It needs no iteration: each vehicle's Newmark step makes its
wheel–rail forces affine in its rail excitation, ``F = F_c + G e`` with
``G = (1+α)(β dt² F_u + γ dt F_v) S_v⁻¹ X + F_e`` constant per (vehicle, speed, dt); the deck part
of ``e`` is affine in the bridge acceleration through the Newmark relations and the interpolation
rows, and the bridge step is solved with a rank-3-per-wheelset Woodbury correction on the one
factor of the bridge's Newmark matrix (no refactorisation).  Its result is the discrete fixed
point the ISI converges to, which makes it the reference for ISI convergence tests.

:func:`run_bridge_with_moving_masses` is a bridge pass (as :meth:`Bridge.run_moving_loads`) in
which each contact also carries forces linear in the deck motion at the contact — for the ISI
"moving mass" remedy of the added-mass effect (Causin, Gerbeau & Nobile, CMAME 194, 2005) the
wheelset inertia moves with the deck on the bridge side:
``F = forces + contact_mass d'' + contact_damping d' + contact_stiffness d`` with
``d = (z, θ, y)`` at the contact.

Sign conventions (docs/conventions.md): forces per wheelset ``[P_left, P_right, H_left, H_right]``,
the wheel on the rail, P positive down; deck channels per contact
``[z, z', z'', θ, θ', θ'', y, y', y'']`` with total time derivatives, z up.  A wheelset of mass m
and roll inertia J following the deck has ``contact_mass = [[m/2, J/(2 b0), 0], [m/2, −J/(2 b0), 0],
[0, 0, 0], [0, 0, 0]]``: an upward deck acceleration raises its wheel loads
(:func:`wheelset_contact_mass` takes it from a vehicle model).
"""

from __future__ import annotations

import math
import time as _time
import weakref
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from trainbridge import _core
from trainbridge.bridge import Bridge, BridgeResponse, Newmark, contact_inputs
from trainbridge.errors import InputError

_cc = _core.coupling

#: Default cap of the solve cache (S⁻¹ at the 6 DOFs of each track node visited, rows at the track nodes) [bytes].
DEFAULT_CACHE_BYTES: int = int(_cc.default_cache_bytes)


# Element solves per bridge integrator (one factor of S), kept while the integrator lives: the
# bridge passes of an iteration then fill the cache once.  Keyed weakly, so that a changed bridge
# (new integrator) drops them.
_CACHES: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _element_cache(integrator, track_lines, cache_bytes: int):
    per_integrator = _CACHES.setdefault(integrator, {})
    key = (tuple(sorted({int(x) for x in np.ravel(track_lines)})), int(cache_bytes))
    cache = per_integrator.get(key)
    if cache is None:
        cache = _cc.ElementSolveCache(bridge=integrator, track_lines=list(key[0]), cache_bytes=key[1])
        per_integrator[key] = cache
    return cache


def _vehicle_labels(train) -> list[str]:
    """The vehicles' names in the C++ messages, as the vehicle integrator's (Train.run) and the ISI
    driver's: one lift-off report whatever the solver."""
    return [f"vehicle {k + 1} ('{v.name}') of train '{train.name}'" for k, v in enumerate(train.vehicles)]


def _positions(train, start_positions, speed: float, dt: float, n_samples: int) -> np.ndarray:
    """(n_samples, n_wheelsets) abscissae: from the train front at t = 0 (scalar), from each
    wheelset's start (n_wheelsets,), or given whole (n_samples, n_wheelsets)."""
    n = train.n_axles
    s = np.asarray(start_positions, dtype=float)
    t = np.arange(n_samples) * dt
    if s.ndim == 0:
        # as trainbridge.isi builds its grid: front + speed t, each axle its offset behind
        pos = float(s) + speed * t[:, None] - train.axle_positions[None, :]
    elif s.shape == (n,):
        pos = s[None, :] + speed * t[:, None]
    elif s.shape == (n_samples, n):
        pos = s
    else:
        raise InputError(f"start_positions: expected a scalar (train front), shape ({n},) (one per wheelset) or "
                         f"({n_samples}, {n}) (whole history), got shape {s.shape}")
    if not np.all(np.isfinite(pos)):
        raise InputError("start_positions: expected finite abscissae [m], got non-finite values")
    return np.ascontiguousarray(pos)


def run_coupled(bridge: Bridge, train, speed: float, dt: float, irregularity_excitation, start_positions,
                newmark: Newmark | None = None, track_line: int = 0, record_nodes: Sequence[int] = (), *,
                initial: str = "static", record_velocity: bool = False, keep_dofs: bool = True,
                reaction_nodes: Sequence[int] = (), cache_bytes: int | None = None,
                check_wheel_loads: bool = True, check_dt: bool = True, speeds=None, accelerations=None,
                longitudinal_force: str = "ignore") -> dict:
    """One fully coupled run, vehicles and bridge solved together in every step.

    - ``bridge``: a :class:`~trainbridge.Bridge`, at rest at t = 0;
    - ``train``: a :class:`~trainbridge.Train`; wheelsets are numbered front to rear over the train
      (the order of :attr:`Train.axle_positions`);
    - ``speed`` [m/s], ``dt`` [s]: constant speed and the common time step;
    - ``irregularity_excitation``: ``(n_steps+1, n_wheelsets, 9)``, the rail excitation of the track
      itself at every wheelset (e.g. ``np.concatenate(train.rigid_track_excitations(...), axis=1)``);
      the deck motion is added where a wheelset is on the bridge, off it the track is rigid;
    - ``start_positions``: a scalar, the abscissa of the train front at t = 0 (wheelset w at
      ``front + speed t - train.axle_positions[w]``, the grid of :func:`trainbridge.isi.simulate`),
      or ``(n_wheelsets,)``, each wheelset's abscissa at t = 0 (``start[w] + speed t``), or the
      whole history ``(n_steps+1, n_wheelsets)`` (it must advance by ``speed dt`` per step) [m];
    - ``newmark``: parameters of both subsystems (default average acceleration);
    - ``track_line``: the track line the train runs on; ``record_nodes``: bridge nodes to record;
    - ``initial``: ``"static"`` (vehicles in static equilibrium with the rail position of t = 0,
      as the ISI vehicle pass starts) or ``"rest"``;
    - ``reaction_nodes``: support reactions at these nodes, ``reactions`` ``(n_samples, n, 6)``,
      from one bridge pass (:meth:`Bridge.run_moving_loads`) under the coupled forces — the same
      bridge response to rounding, with the reactions defined exactly as there;
    - ``cache_bytes``: cap of the element-solve cache (default :data:`DEFAULT_CACHE_BYTES`); beyond
      it a contact costs 3 extra solves per step.  The cache (6 solves per track node visited, rows
      at the track nodes' DOFs) is kept with the bridge's integrator and reused by later runs.

    Returns a dict of numpy arrays: ``forces`` ``(n_samples, n_wheelsets, 4)``;
    ``contact_motion`` ``(n_samples, n_wheelsets, 9)`` (deck part only, as the ISI bridge pass);
    ``vehicle_u``, ``vehicle_v``, ``vehicle_a``: lists (per vehicle) of ``(n_samples, n_dofs)``
    when ``keep_dofs``; ``node_displacement``, ``node_acceleration`` (and ``node_velocity`` with
    ``record_velocity``) ``(n_samples, n_record, 6)``; ``timing``: wall times [s] of
    ``vehicles``, ``bridge_step``, ``coupling``, ``outputs``, ``total``; ``cached_nodes``,
    ``fallback_solves``.

    A negative wheel load raises :class:`~trainbridge.SolverError` naming vehicle, wheel and time
    (unless ``check_wheel_loads=False``).  ``check_dt``: warn as :meth:`Bridge.check_time_step`
    if ``dt`` cannot resolve the bridge's modes.

    A speed that changes (docs/variable-speed.md): ``speeds`` and ``accelerations`` [m/s, m/s²]
    ``(n_samples, n_wheelsets)`` (or ``(n_samples,)`` for every wheelset), the rates of the whole
    ``start_positions`` history (``speed`` is then ignored and may be None); each vehicle follows
    the speed of its first wheelset, its creep terms (∝ 1/V) rebuilt every step, and the deck
    kinematics at every contact take both. ``longitudinal_force="include"``: the bodies' pitch
    moments −m h a (:func:`trainbridge.motion.check_longitudinal_force`), and every wheelset's
    longitudinal force ``−m_w s̈`` on the deck at the rail head (:func:`trainbridge.motion.wheelset_masses`,
    a known load of each step), returned as ``longitudinal`` ``(n_samples, n_wheelsets)``.
    """
    from trainbridge.motion import check_longitudinal_force

    include = check_longitudinal_force(longitudinal_force) == "include"
    variable = speeds is not None or accelerations is not None
    if variable:
        if speeds is None:
            raise InputError("accelerations: need speeds (a constant speed has no acceleration)")
        n_ws_ = getattr(train, "n_axles", None)
        n_s = np.shape(start_positions)[0] if np.ndim(start_positions) == 2 else None
        if n_s is None:
            raise InputError("speeds: a speed that changes needs the whole position history as start_positions "
                             "(n_samples, n_wheelsets)")
        spd = np.ascontiguousarray(np.broadcast_to(np.asarray(speeds, dtype=float).reshape(n_s, -1), (n_s, n_ws_)))
        acc = (np.zeros((n_s, n_ws_)) if accelerations is None else
               np.ascontiguousarray(np.broadcast_to(np.asarray(accelerations, dtype=float).reshape(n_s, -1),
                                                    (n_s, n_ws_))))
        if not (np.all(np.isfinite(spd)) and np.all(np.isfinite(acc))):
            raise InputError("speeds, accelerations: expected finite values")
        if speed is None:
            speed = float(np.abs(spd).max()) or 1.0
    if not isinstance(bridge, Bridge):
        raise InputError(f"bridge: expected a trainbridge.Bridge, got {type(bridge).__name__}")
    if not hasattr(train, "vehicles") or not hasattr(train, "axle_positions"):
        raise InputError(f"train: expected a trainbridge.Train, got {type(train).__name__}")
    if not (isinstance(speed, (int, float)) and math.isfinite(speed) and speed > 0):
        raise InputError(f"speed: expected a positive number [m/s], got {speed!r}")
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise InputError(f"dt: expected a positive number [s], got {dt!r}")
    n_ws = train.n_axles
    irr = np.ascontiguousarray(irregularity_excitation, dtype=float)
    if irr.ndim != 3 or irr.shape[1:] != (n_ws, 9):
        raise InputError(f"irregularity_excitation: expected shape (n_steps+1, {n_ws}, 9), got {irr.shape}")
    if irr.shape[0] < 1:
        raise InputError("irregularity_excitation: expected at least 1 time sample, got 0")
    if initial not in ("static", "rest"):
        raise InputError(f"initial: expected 'static' or 'rest', got {initial!r}")
    n_lines = bridge.model.n_track_lines
    if not (isinstance(track_line, (int, np.integer)) and 0 <= track_line < n_lines):
        raise InputError(f"track_line: expected an index in [0, {n_lines}), got {track_line!r}")
    position = _positions(train, start_positions, float(speed), float(dt), irr.shape[0])
    newmark = newmark or Newmark()
    cache = DEFAULT_CACHE_BYTES if cache_bytes is None else int(cache_bytes)
    if cache < 0:
        raise InputError(f"cache_bytes: expected >= 0, got {cache_bytes!r}")
    if check_dt:
        bridge.check_time_step(float(dt))
    if variable:
        for v in train.vehicles:
            if getattr(v, "_linearised_speed", None) is not None:
                raise InputError(f"vehicle '{v.name}': its matrices hold for one speed ({v._linearised_speed:g} m/s); "
                                 f"it cannot run at a speed that changes")
    integrators = [v.integrator(float(speed), float(dt), newmark) for v in train.vehicles]
    lines = np.full(n_ws, int(track_line), dtype=np.int32)
    integ = bridge.integrator(float(dt), newmark)
    longitudinal = None
    if include and variable and np.any(acc != 0):
        from trainbridge.motion import longitudinal_forces, wheelset_masses

        longitudinal = longitudinal_forces(np.concatenate([wheelset_masses(v) for v in train.vehicles]), acc)
    out = _cc.run_coupled(bridge=integ, vehicles=integrators,
                          labels=_vehicle_labels(train), position=position, track_line=lines, irregularity=irr,
                          initial=initial, record_nodes=[int(n) for n in record_nodes],
                          record_velocity=bool(record_velocity), keep_dofs=bool(keep_dofs), cache_bytes=cache,
                          cache=_element_cache(integ, lines, cache), check_wheel_loads=bool(check_wheel_loads),
                          speed=spd if variable else None, acceleration=acc if variable else None,
                          longitudinal_inertia=bool(include) if variable else False, longitudinal=longitudinal)
    if list(reaction_nodes):
        out["reactions"] = bridge.run_moving_loads(
            float(dt), position, out["forces"], speed=spd if variable else np.full_like(position, float(speed)),
            acceleration=acc if variable else None, track_line=int(track_line),
            reaction_nodes=[int(n) for n in reaction_nodes], newmark=newmark, check_dt=False,
            longitudinal=longitudinal).reactions
    if longitudinal is not None:
        out["longitudinal"] = longitudinal
    return out


def wheelset_contact_mass(vehicle, speed: float, dt: float, newmark: Newmark | None = None) -> np.ndarray:
    """``(n_wheelsets, 4, 3)``: per wheelset of ``vehicle`` the change of its wheel forces per unit
    deck acceleration ``(z'', θ'', y'')`` at its own contact — the wheelset inertia (mass and roll
    inertia following the rail), read from the vehicle's force map ``F_e``.  The contact mass of
    :func:`run_bridge_with_moving_masses` for the ISI moving-mass option."""
    return _cc.wheelset_contact_mass(vehicle=vehicle.integrator(float(speed), float(dt), newmark))


def train_contact_mass(train, speed: float, dt: float, newmark: Newmark | None = None) -> np.ndarray:
    """``(n_wheelsets, 4, 3)``: :func:`wheelset_contact_mass` of every vehicle, front to rear."""
    return np.concatenate([wheelset_contact_mass(v, speed, dt, newmark) for v in train.vehicles], axis=0)


@dataclass
class MovingMassResponse(BridgeResponse):
    """A :class:`~trainbridge.BridgeResponse` plus ``total_forces`` ``(n_samples, n_contacts, 4)``:
    the given forces plus those of the contact masses, dampers and springs, and ``timing`` [s]."""

    total_forces: np.ndarray | None = None
    timing: dict | None = None


def _contact_matrix(value, nc: int, what: str):
    if value is None:
        return None
    m = np.asarray(value, dtype=float)
    if m.shape == (4, 3):
        m = np.broadcast_to(m, (nc, 4, 3))
    if m.shape != (nc, 4, 3):
        raise InputError(f"{what}: expected shape ({nc}, 4, 3) or (4, 3), got {m.shape}")
    if not np.all(np.isfinite(m)):
        raise InputError(f"{what}: expected finite values")
    return np.ascontiguousarray(m)


def run_bridge_with_moving_masses(bridge: Bridge, dt: float, position, forces, speed=None, contact_mass=None, *,
                                  contact_damping=None, contact_stiffness=None, acceleration=None, track_line=0,
                                  record_nodes: Sequence[int] = (), record_velocity: bool = False,
                                  reaction_nodes: Sequence[int] = (), newmark: Newmark | None = None,
                                  cache_bytes: int | None = None, check_dt: bool = True,
                                  longitudinal=None) -> MovingMassResponse:
    """A bridge pass from rest under moving contacts that carry masses (dampers, springs) moving
    with the deck, solved implicitly per step on the one bridge factor.

    Arguments as :meth:`Bridge.run_moving_loads`: ``position`` ``(n_samples, n_contacts)`` track
    abscissa, ``forces`` ``(n_samples, n_contacts, 4)`` the forces that do not depend on the deck
    motion, ``speed``/``acceleration`` ``ds/dt, d²s/dt²`` (default: from ``position`` by
    differences / zero).  ``contact_mass``, ``contact_damping``, ``contact_stiffness``:
    ``(n_contacts, 4, 3)`` or one ``(4, 3)`` for all, mapping ``(z, θ, y)'' , ', ⁰`` at the contact
    to the force channels; the contact carries ``forces + M d'' + C d' + K d``.  With all three
    None this is exactly :meth:`Bridge.run_moving_loads`.  ``reaction_nodes``: support reactions
    from one plain pass under ``total_forces`` (the same bridge response to rounding, reactions
    defined exactly as in :meth:`Bridge.run_moving_loads`).  ``check_dt``: warn as
    :meth:`Bridge.check_time_step` if ``dt`` cannot resolve the bridge's modes.  ``longitudinal``:
    as in :meth:`Bridge.run_moving_loads` (a known load: it does not depend on the deck motion).
    """
    from trainbridge.motion import longitudinal_input

    if not isinstance(bridge, Bridge):
        raise InputError(f"bridge: expected a trainbridge.Bridge, got {type(bridge).__name__}")
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise InputError(f"dt: expected a positive number [s], got {dt!r}")
    position, forces, speed, acceleration, lines = contact_inputs(dt, position, forces, speed, acceleration, track_line)
    ns, nc = position.shape
    longitudinal = longitudinal_input(longitudinal, (ns, nc))
    cache = DEFAULT_CACHE_BYTES if cache_bytes is None else int(cache_bytes)
    if cache < 0:
        raise InputError(f"cache_bytes: expected >= 0, got {cache_bytes!r}")
    if check_dt:
        bridge.check_time_step(dt)
    integ = bridge.integrator(float(dt), newmark)
    out = _cc.run_moving_mass_pass(
        bridge=integ, track_line=lines, position=position, speed=speed,
        acceleration=acceleration, forces=forces, contact_mass=_contact_matrix(contact_mass, nc, "contact_mass"),
        contact_damping=_contact_matrix(contact_damping, nc, "contact_damping"),
        contact_stiffness=_contact_matrix(contact_stiffness, nc, "contact_stiffness"),
        record_nodes=[int(n) for n in record_nodes], record_velocity=bool(record_velocity), cache_bytes=cache,
        cache=_element_cache(integ, lines, cache), longitudinal=longitudinal)
    rec = bool(record_nodes)
    reactions = None
    if list(reaction_nodes):
        reactions = bridge.run_moving_loads(dt, position, out["total_forces"], speed=speed, acceleration=acceleration,
                                            track_line=track_line, reaction_nodes=[int(n) for n in reaction_nodes],
                                            newmark=newmark, check_dt=False, longitudinal=longitudinal).reactions
    return MovingMassResponse(
        time=np.arange(ns) * dt, contact_motion=out["contact_motion"], record_nodes=list(record_nodes),
        node_displacement=out["node_displacement"] if rec else None,
        node_velocity=out.get("node_velocity") if rec else None,
        node_acceleration=out["node_acceleration"] if rec else None,
        reaction_nodes=list(reaction_nodes), reactions=reactions,
        total_forces=out["total_forces"], timing=dict(out["timing"]))


def _floor_accelerations(train, accelerations, floor_points) -> list:
    """Per vehicle (floor points, (n_samples, k, 2) [lateral, vertical] accelerations) of the car
    body's floor points, or None without a car body: the coupled run's own DOF accelerations
    through the map a vehicle pass applies (``VehicleModel.floor_acceleration_map``), so that they
    are defined as in the ISI result without a second vehicle pass."""
    points = np.ascontiguousarray(np.atleast_2d(floor_points), dtype=float)
    out = []
    for vehicle, a in zip(train.vehicles, accelerations):
        if not vehicle.has_car_body:
            out.append(None)
            continue
        floor_map = vehicle._model.floor_acceleration_map(points)  # (2 k, n_dofs)
        values = np.asarray(a) @ floor_map.T
        out.append((points, np.ascontiguousarray(values.reshape(values.shape[0], points.shape[0], 2))))
    return out


def simulate_coupled(setup, record_nodes, floor_points, t_start):
    """The ``method="coupled"`` branch of :func:`trainbridge.isi.simulate`: one coupled run on the
    run plan of the ISI (``setup`` from ``isi._prepare``: our own FE bridge and train), returned as a
    :class:`~trainbridge.results.Result` with ``iteration.method == "coupled"`` (no passes)."""
    from trainbridge.results import IterationRecord, Result, VehicleHistory

    s = setup
    bridge, train = s.bridge.bridge, s.vehicles.train
    out = run_coupled(bridge, train, s.speed, s.dt, s.irregularity, s.positions, newmark=s.newmark,
                      track_line=s.track_line, record_nodes=record_nodes, keep_dofs=True, check_dt=False,
                      **getattr(s, "motion", {}))
    deck = out["contact_motion"]
    fp_list = [None] * len(train.vehicles)
    if floor_points is not None:
        fp_list = _floor_accelerations(train, out["vehicle_a"], floor_points)
    vehicles = []
    for k, v in enumerate(train.vehicles):
        fp = fp_list[k]
        vehicles.append(VehicleHistory(v.name, list(v.dof_labels), u=out["vehicle_u"][k], v=out["vehicle_v"][k],
                                       a=out["vehicle_a"][k], floor_points=None if fp is None else fp[0],
                                       floor_accelerations=None if fp is None else fp[1]))
    timing = out["timing"]
    record = IterationRecord(method="coupled", scheme="none", passes=0, converged=True, tolerance=0.0,
                             wall_time_vehicles=timing["vehicles"],
                             wall_time_bridge=timing["bridge_step"] + timing["coupling"],
                             wall_time_total=_time.perf_counter() - t_start,
                             message=f"coupled solver: {timing['coupling']:.3g} s of interface coupling, "
                                     f"{out['cached_nodes']} nodes of cached solves")
    return Result.assemble(s, out["forces"], deck, record_nodes=record_nodes, vehicles=vehicles, iteration=record,
                           bridge=bridge.name, train=getattr(train, "name", ""),
                           node_displacement=out.get("node_displacement"),
                           node_acceleration=out.get("node_acceleration"),
                           longitudinal_forces=out.get("longitudinal"))


class _MotionSetup:
    """What :func:`simulate_coupled` reads of an ISI set-up, for one train that changes speed."""

    def __init__(self, bridge, run, track, dt, newmark, approach, tail, floor_points, irregularity_ramp,
                 longitudinal_force):
        from trainbridge.crossing import TrainsSubsystem, excitation_along, plan_trains
        from trainbridge.subsystems import as_bridge_subsystem

        if run.direction != 1:
            raise InputError("method='coupled' with a motion runs the train in +X (direction +1)")
        self.newmark = newmark or Newmark()
        self.bridge = as_bridge_subsystem(bridge, newmark=self.newmark)
        self.vehicles = TrainsSubsystem([run], newmark=self.newmark, floor_points=floor_points,
                                        longitudinal_force=longitudinal_force).trains[0]
        self.plan = plan_trains(self.bridge, [run], [self.vehicles.wheelset_offsets], dt, approach=approach,
                                tail=tail, irregularity_ramp=irregularity_ramp).train_plans[0]
        self.plan.check_profile_covers(track)
        sub = self.vehicles
        b0 = np.concatenate([np.full(sl.stop - sl.start, v.b0)
                             for sl, v in zip(sub.vehicle_slices, sub.train.vehicles)])
        self.irregularity = np.ascontiguousarray(excitation_along(self.plan.positions, self.plan.speeds,
                                                                  self.plan.accelerations, b0, track))
        self.plan.fade_in(self.irregularity)
        self.speed = float(np.max(self.plan.speeds))  # the integrators' reference speed (any > 0)
        self.dt, self.time, self.positions = self.plan.dt, self.plan.time, np.ascontiguousarray(self.plan.positions)
        self.track_line, self.front0 = int(run.track_line), float(self.plan.front_at_t0)
        self.wheelset_vehicle = self.vehicles.wheelset_vehicle
        self.static_forces = self.vehicles.static_forces
        self.motion = dict(speeds=np.ascontiguousarray(self.plan.speeds), accelerations=np.ascontiguousarray(
            self.plan.accelerations), longitudinal_force=longitudinal_force)


def simulate_coupled_motion(bridge, run, track, dt, *, newmark=None, approach, tail, record_nodes=(),
                            floor_points=None, irregularity_ramp=None, longitudinal_force="ignore"):
    """The ``method="coupled"`` run of one train that changes speed (``run``: a
    :class:`~trainbridge.TrainRun` with a motion): the plan of :func:`trainbridge.crossing.plan_trains`
    (as the ISI of the same run), the vehicles stepped at the speed of every sample."""
    t_start = _time.perf_counter()
    setup = _MotionSetup(bridge, run, track, dt, newmark, approach, tail, floor_points, irregularity_ramp,
                         longitudinal_force)
    bridge.check_time_step(setup.dt)
    result = simulate_coupled(setup, record_nodes, floor_points, t_start)
    result.speed = float(np.max(setup.plan.speeds[:, 0]))
    return result


__all__ = ["DEFAULT_CACHE_BYTES", "simulate_coupled_motion", "MovingMassResponse", "run_bridge_with_moving_masses",
           "run_coupled", "simulate_coupled", "train_contact_mass", "wheelset_contact_mass"]
