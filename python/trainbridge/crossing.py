"""Several trains on several track lines: meeting trains (``docs/meeting.md``).

- :class:`TrainRun`: one train on its own track line, in its own direction (+1: increasing track
  abscissa, −1: decreasing), at its own constant speed or motion, from its own start;
- :func:`plan_trains`: the :class:`~trainbridge.subsystems.RunPlan` of several runs on one time
  grid, with the start positions set by a meeting point (the abscissa where the train fronts are
  side by side) where one is given;
- :class:`TrainsSubsystem`: the trains as one :class:`~trainbridge.subsystems.VehicleSubsystem`
  of the inter-system iteration, each vehicle integrated in its own frame (a train in −X is
  turned by 180° about Z: its lateral and roll channels change sign against the bridge axes,
  ``docs/conventions.md`` "Trains running in −X");
- :func:`meeting_sweep`: the same trains meeting at each of several points, the peaks per point.

``trainbridge.simulate(bridge, [TrainRun(...), ...], None, ...)`` runs several trains.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from trainbridge.errors import InputError
from trainbridge.subsystems import (
    DEFAULT_APPROACH,
    DEFAULT_IRREGULARITY_RAMP,
    DEFAULT_TAIL,
    RunPlan,
    TrainSubsystem,
    VehicleSubsystem,
    default_time_step,
    interface_sums,
)

#: Longest run [s] searched for a train in motion to leave its line (a train that stops never does).
MAX_RUN_TIME = 3600.0

# The vehicle frame of a train in −X is the bridge frame turned by 180° about Z: x' = −X, y' = −Y,
# z' = Z. Per contact the deck channels (z, θ, y triplets) map by z' = z, θ' = −θ, y' = −y ...
_EXCITATION_SIGN = np.array([1.0, 1.0, 1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0])
# ... and the wheel forces by swapping the rails (the vehicle's left rail is the bridge's right
# one) and turning the lateral force: P_L = P'_R, P_R = P'_L, H_L = −H'_R, H_R = −H'_L (an involution:
# the same map takes bridge-frame forces into the vehicle frame).
_FORCE_MAP = np.array([[0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, -1.0], [0.0, 0.0, -1.0, 0.0]])
_FORCE_ORDER = np.array([1, 0, 3, 2])
_FORCE_SIGN = np.array([1.0, 1.0, -1.0, -1.0])
_RAIL_ACCELERATION_SIGN = np.array([1.0, -1.0, -1.0])  # (z̈, θ̈, ÿ) of the moving-mass option


def excitation_to_vehicle_frame(excitation: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """(…, 9) rail excitation (z, ż, z̈, θ, θ̇, θ̈, y, ẏ, ÿ) in the bridge axes → in the frame of
    a train running in −X (and back: the map is its own inverse): θ and y change sign."""
    return np.multiply(excitation, _EXCITATION_SIGN, out=out)


def forces_to_bridge_frame(forces: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """(…, 4) wheel forces (P_left, P_right, H_left, H_right) of a train running in −X, in its own
    frame → in the bridge axes (and back: the map is its own inverse)."""
    return np.multiply(forces[..., _FORCE_ORDER], _FORCE_SIGN, out=out)


# ---------------------------------------------------------------------------------- train runs
@dataclass(frozen=True)
class TrainRun:
    """One train of a run with several trains.

    - ``train``: a :class:`~trainbridge.Train` (our own vehicles);
    - ``speed`` [m/s] (constant, > 0, along the direction of travel) or ``motion``: an object with
      vectorised ``position(t)``, ``speed(t)``, ``acceleration(t)`` of the train front along its
      direction of travel, ``position(0) = 0`` (:mod:`trainbridge.motion`); exactly one of them;
    - ``track_line``: the bridge's track line it runs on (0-based; messages count from 1);
    - ``direction``: +1 in the direction of increasing track abscissa, −1 against it;
    - ``front_at_t0``: the track abscissa [m] of the train front at t = 0; default ``approach``
      metres before the line's start in the direction of travel (for −1: after its end), or as a
      meeting point sets it (:func:`plan_trains`).
    """

    train: Any
    speed: float | None = None
    motion: Any = None
    track_line: int = 0
    direction: int = +1
    front_at_t0: float | None = None
    name: str | None = None

    def __post_init__(self):
        if self.train is None or not hasattr(self.train, "vehicles"):
            raise InputError(f"TrainRun: train must be a trainbridge.Train, got {type(self.train).__name__}",
                             subject="train")
        if (self.speed is None) == (self.motion is None):
            raise InputError(f"TrainRun {self.label!r}: give exactly one of speed [m/s] and motion", subject="train")
        if self.speed is not None and (isinstance(self.speed, bool)
                                       or not isinstance(self.speed, (int, float, np.floating))
                                       or not (math.isfinite(self.speed) and self.speed > 0)):
            raise InputError(f"TrainRun {self.label!r}: speed must be a positive number [m/s], got {self.speed!r}",
                             subject="train")
        if self.motion is not None and not all(callable(getattr(self.motion, k, None))
                                               for k in ("position", "speed", "acceleration")):
            raise InputError(f"TrainRun {self.label!r}: motion must have position(t), speed(t) and acceleration(t) "
                             f"(trainbridge.motion), got {type(self.motion).__name__}", subject="train")
        if self.direction not in (1, -1) or isinstance(self.direction, bool):
            raise InputError(f"TrainRun {self.label!r}: direction must be +1 (increasing track abscissa) or -1, got "
                             f"{self.direction!r}", subject="train")
        if isinstance(self.track_line, bool) or not isinstance(self.track_line, (int, np.integer)) \
                or self.track_line < 0:
            raise InputError(f"TrainRun {self.label!r}: track_line must be a track line index >= 0, got "
                             f"{self.track_line!r}", subject="train")
        if self.front_at_t0 is not None and (isinstance(self.front_at_t0, bool) or not isinstance(
                self.front_at_t0, (int, float, np.floating)) or not math.isfinite(self.front_at_t0)):
            raise InputError(f"TrainRun {self.label!r}: front_at_t0 must be a finite track abscissa [m], got "
                             f"{self.front_at_t0!r}", subject="train")

    @property
    def label(self) -> str:
        return str(self.name or getattr(self.train, "name", "train"))

    # the front's travel along its direction, and its rates, at times t
    def travel(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return self.speed * t if self.motion is None else np.asarray(self.motion.position(t), dtype=float)

    def travel_speed(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return np.full_like(t, self.speed) if self.motion is None else np.asarray(self.motion.speed(t), dtype=float)

    def travel_acceleration(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return np.zeros_like(t) if self.motion is None else np.asarray(self.motion.acceleration(t), dtype=float)

    def time_to_travel(self, distance: float, what: str) -> float:
        """The first time [s] at which the front has travelled ``distance`` metres."""
        if distance <= 0:
            return 0.0
        if self.motion is None:
            return distance / self.speed
        exact = getattr(self.motion, "time_at", None)  # trainbridge.motion: the closed-form inverse
        if callable(exact):
            t = float(np.asarray(exact(float(distance))).reshape(-1)[0])
            if not (math.isfinite(t) and t <= MAX_RUN_TIME):
                raise InputError(f"train {self.label!r}: its motion does not travel the {distance:g} m to {what} "
                                 f"within {MAX_RUN_TIME:g} s (does it stop?)", subject="train")
            return t
        t_end = 1.0
        while float(self.travel(t_end)) < distance:
            t_end *= 2.0
            if t_end > MAX_RUN_TIME:
                raise InputError(f"train {self.label!r}: its motion does not travel the {distance:g} m to {what} "
                                 f"within {MAX_RUN_TIME:g} s (does it stop?)", subject="train")
        t = np.linspace(0.0, t_end, 20001)
        s = self.travel(t)
        n = int(np.argmax(s >= distance))
        if n == 0:
            return 0.0
        return float(np.interp(distance, s[n - 1:n + 1], t[n - 1:n + 1]))

    def top_speed(self, t_end: float) -> float:
        if self.motion is None:
            return float(self.speed)
        if callable(getattr(self.motion, "max_speed", None)):
            return float(self.motion.max_speed(float(t_end)))
        return float(np.max(np.abs(self.travel_speed(np.linspace(0.0, t_end, 2001)))))


def _as_runs(trains) -> list[TrainRun]:
    if isinstance(trains, TrainRun):
        trains = [trains]
    runs = list(trains)
    if not runs:
        raise InputError("trains: expected at least one TrainRun", subject="train")
    for k, run in enumerate(runs):
        if not isinstance(run, TrainRun):
            raise InputError(f"trains[{k}] (train {k + 1}): expected a trainbridge.TrainRun, got {type(run).__name__}",
                             subject="train")
    return runs


# ---------------------------------------------------------------------------------- the plan
def plan_trains(bridge_sub, runs: Sequence[TrainRun], offsets: Sequence[np.ndarray], dt: float | None = None, *,
                approach: float = DEFAULT_APPROACH, tail: float = DEFAULT_TAIL,
                irregularity_ramp: float | None = None, meeting_point: float | None = None) -> RunPlan:
    """The plan of several trains (``offsets[i]``: train i's wheelset offsets behind its front) on
    ``bridge_sub`` (a :class:`~trainbridge.subsystems.BridgeSubsystem`).

    Every train without ``front_at_t0`` starts ``approach`` metres before its line in its
    direction of travel. ``meeting_point`` [m of track abscissa]: the fronts of all trains are side
    by side at this abscissa at one instant (two trains in opposite directions meet there); the
    train that would get there first starts further back, so that every train still starts at
    least ``approach`` metres before its line. The run goes on until every train has left its line
    plus ``tail`` seconds."""
    runs = _as_runs(runs)
    for key, value in (("approach", approach), ("tail", tail)):
        if isinstance(value, bool) or not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise InputError(f"{key} must be a number >= 0, got {value!r}")
    ramp = min(DEFAULT_IRREGULARITY_RAMP, float(approach)) if irregularity_ramp is None else irregularity_ramp
    if isinstance(ramp, bool) or not (isinstance(ramp, (int, float)) and math.isfinite(ramp) and 0 <= ramp <= approach):
        raise InputError(f"irregularity_ramp must lie in [0, approach = {approach:g}] m (the fade-in must end before "
                         f"a train reaches the bridge), got {ramp!r}")
    n_lines = bridge_sub.n_track_lines
    extents = []
    for k, run in enumerate(runs):
        if run.track_line >= n_lines:
            raise InputError(f"train {k + 1} ({run.label!r}): track_line {run.track_line} does not exist; the bridge "
                             f"has {n_lines} track line(s), indices 0 to {n_lines - 1}", subject="train")
        s0, s1 = (float(x) for x in bridge_sub.track_line_extent(int(run.track_line)))
        # the line in the train's own travel coordinate u = direction * s, increasing
        extents.append((s0, s1) if run.direction > 0 else (-s1, -s0))
    if meeting_point is not None:
        if isinstance(meeting_point, bool) or not (isinstance(meeting_point, (int, float, np.floating))
                                                   and math.isfinite(meeting_point)):
            raise InputError(f"meeting_point must be a finite track abscissa [m], got {meeting_point!r}",
                             key="meeting_point")
        given = [k + 1 for k, run in enumerate(runs) if run.front_at_t0 is not None]
        if given:
            raise InputError(f"meeting_point sets the start positions; train(s) {given} also give front_at_t0: "
                             f"leave one of them out", key="meeting_point")
        for k, run in enumerate(runs):
            s0, s1 = bridge_sub.track_line_extent(int(run.track_line))
            if not s0 <= meeting_point <= s1:
                raise InputError(f"meeting_point {meeting_point:g} m lies off track line {run.track_line + 1} of train "
                                 f"{k + 1} ({run.label!r}), which runs from {s0:g} to {s1:g} m", key="meeting_point")
        # the latest train to arrive from its default start sets the meeting instant
        try:
            reach = [run.time_to_travel(run.direction * meeting_point - (u0 - approach), "the meeting point")
                     for run, (u0, _) in zip(runs, extents)]
        except InputError as err:  # a train that never gets there
            raise err.with_context(key="meeting_point")
        t_meet = max(reach)
        fronts_u = [run.direction * meeting_point - float(run.travel(t_meet)) for run in runs]
    else:
        fronts_u = [u0 - approach if run.front_at_t0 is None else run.direction * float(run.front_at_t0)
                    for run, (u0, _) in zip(runs, extents)]
    offsets = [np.asarray(o, dtype=float).reshape(-1) for o in offsets]
    t_exit = max(run.time_to_travel(u1 - f + float(o.max()), "leave its track line")
                 for run, (_, u1), f, o in zip(runs, extents, fronts_u, offsets))
    if dt is None:
        dt = default_time_step(max(run.top_speed(t_exit + tail) for run in runs))
    if isinstance(dt, bool) or not (isinstance(dt, (int, float, np.floating)) and math.isfinite(dt) and dt > 0):
        raise InputError(f"dt must be a positive number [s], got {dt!r}")
    steps = (t_exit + float(tail)) / float(dt)
    if not steps < 2**31:
        raise InputError(f"the run needs {steps:.3g} time steps (dt {dt:g} s); expected fewer than 2^31")
    n_samples = int(math.ceil(steps - 1e-9)) + 1
    t = np.arange(n_samples) * float(dt)
    train_plans, slices, pos, spd, acc, lines, dirs = [], [], [], [], [], [], []
    start = 0
    for run, f, o in zip(runs, fronts_u, offsets):
        u = f + run.travel(t)[:, None] - o[None, :]
        v = np.broadcast_to(run.travel_speed(t)[:, None], u.shape)
        a = np.broadcast_to(run.travel_acceleration(t)[:, None], u.shape)
        constant = run.motion is None
        own = RunPlan(speed=float(run.speed if constant else run.travel_speed(0.0)), dt=float(dt), n_samples=n_samples,
                      front_at_t0=float(f), wheelset_offsets=_frozen(o), track_line=int(run.track_line),
                      approach=float(approach), tail=float(tail), irregularity_ramp=float(ramp),
                      position_history=None if constant else _frozen(u),
                      speed_history=None if constant else _frozen(v), acceleration_history=None if constant else
                      _frozen(a))
        train_plans.append(own)
        slices.append(slice(start, start + o.size))
        start += o.size
        pos.append(run.direction * u)
        spd.append(run.direction * v)
        acc.append(run.direction * a)
        lines.append(np.full(o.size, run.track_line, dtype=np.int32))
        dirs.append(np.full(o.size, run.direction, dtype=np.int8))
    first = runs[0]
    return RunPlan(speed=float(train_plans[0].speed), dt=float(dt), n_samples=n_samples,
                   front_at_t0=float(first.direction * fronts_u[0]), wheelset_offsets=_frozen(np.concatenate(offsets)),
                   track_line=int(first.track_line), approach=float(approach), tail=float(tail),
                   irregularity_ramp=float(ramp), position_history=_frozen(np.concatenate(pos, axis=1)),
                   speed_history=_frozen(np.concatenate(spd, axis=1)),
                   acceleration_history=_frozen(np.concatenate(acc, axis=1)),
                   wheelset_lines=_frozen(np.concatenate(lines)), wheelset_directions=_frozen(np.concatenate(dirs)),
                   train_plans=tuple(train_plans), train_slices=tuple(slices),
                   train_names=tuple(run.label for run in runs))


def _frozen(a) -> np.ndarray:
    a = np.ascontiguousarray(a)
    a.setflags(write=False)
    return a


# ---------------------------------------------------------------------------------- the vehicles
def excitation_along(positions, speeds, accelerations, b0, profile) -> np.ndarray:
    """(n_samples, n_wheelsets, 9) rail excitation in the bridge axes of wheelsets at track
    abscissae ``positions`` moving at ``speeds`` with ``accelerations`` (signed, n_samples ×
    n_wheelsets) over the irregularity ``profile``: each component r and its time derivatives
    ṙ = r′ ṡ, r̈ = r″ ṡ² + r′ s̈ (the cross-level as an angle, over 2 ``b0``)."""
    positions = np.asarray(positions, dtype=float)
    e = np.zeros(positions.shape + (9,))
    if profile is None:
        return e
    x = np.ascontiguousarray(positions.T)  # (n_wheelsets, n_samples): rows along the run
    comps = [profile.evaluate_components(x, d) for d in range(3)]
    s1, s2 = np.asarray(speeds, dtype=float), np.asarray(accelerations, dtype=float)
    b0 = np.broadcast_to(np.asarray(b0, dtype=float), positions.shape[1:])[None, :]
    for c, (name, scale) in enumerate((("vertical", 1.0), ("cross_level", None), ("alignment", 1.0))):
        r0, r1, r2 = (np.asarray(getattr(comp, name), dtype=float).T for comp in comps)
        factor = 1.0 / (2.0 * b0) if scale is None else 1.0
        e[:, :, 3 * c] = factor * r0
        e[:, :, 3 * c + 1] = factor * r1 * s1
        e[:, :, 3 * c + 2] = factor * (r2 * s1 * s1 + r1 * s2)
    return e


class TrainsSubsystem(VehicleSubsystem):
    """Several of our own trains as one vehicle subsystem: wheelsets numbered train after train
    (front to rear in each), every train integrated alone in its own frame over its own run plan.

    A pass maps the rail excitation of a train running in −X into its frame (θ, y change sign)
    and its wheel forces back (the rails swapped, H turned), so that the bridge sees every force in
    its own axes (``docs/conventions.md``)."""

    def __init__(self, runs: Sequence[TrainRun], newmark=None, threads: int = 0, floor_points=None, *,
                 longitudinal_force: str = "ignore"):
        self.runs = _as_runs(runs)
        # longitudinal_force: see trainbridge.motion.check_longitudinal_force (trains that change
        # speed); passed on only when asked for, so that the default needs nothing of the vehicles
        extra = {} if longitudinal_force == "ignore" else {"longitudinal_force": longitudinal_force}
        self.trains = [TrainSubsystem(run.train, newmark=newmark, threads=threads, floor_points=floor_points, **extra)
                       for run in self.runs]
        self.slices: list[slice] = []
        start = 0
        for sub in self.trains:
            self.slices.append(slice(start, start + sub.n_wheelsets))
            start += sub.n_wheelsets
        self._offsets = np.concatenate([sub.wheelset_offsets for sub in self.trains])
        self.directions = np.concatenate([np.full(sub.n_wheelsets, run.direction) for run, sub in
                                          zip(self.runs, self.trains)])
        first_vehicle = np.cumsum([0] + [len(sub.train.vehicles) for sub in self.trains])
        self.wheelset_vehicle = np.concatenate([sub.wheelset_vehicle + first for sub, first in
                                                zip(self.trains, first_vehicle)])
        self.wheelset_train = np.concatenate([np.full(sub.n_wheelsets, k) for k, sub in enumerate(self.trains)])
        self.vehicle_train = np.concatenate([np.full(len(sub.train.vehicles), k) for k, sub in enumerate(self.trains)])
        static = []
        for run, sub in zip(self.runs, self.trains):
            static.append(sub.static_forces if run.direction > 0 else forces_to_bridge_frame(sub.static_forces))
        self._static = np.ascontiguousarray(np.concatenate(static, axis=0))
        self._plan: RunPlan | None = None

    @property
    def name(self) -> str:  # type: ignore[override]
        return " + ".join(run.label for run in self.runs)

    # The same stored offsets and static forces as one train's subsystem.
    wheelset_offsets = TrainSubsystem.wheelset_offsets
    static_forces = TrainSubsystem.static_forces

    @property
    def half_contact_distance(self) -> float:
        return self.trains[0].half_contact_distance

    def check_half_gauges(self, half_gauge_of_line) -> None:
        for run, sub in zip(self.runs, self.trains):
            sub.check_half_gauge(float(half_gauge_of_line(int(run.track_line))))

    def prepare(self, plan: RunPlan) -> None:
        if len(plan.train_plans) != len(self.trains):
            raise InputError(f"trains: the run plan has {len(plan.train_plans)} trains, the subsystem "
                             f"{len(self.trains)}")
        for sub, own in zip(self.trains, plan.train_plans):
            sub.prepare(own)
        self._plan = plan

    def rigid_track_excitation(self, plan: RunPlan, profile) -> np.ndarray:
        """In the bridge axes; ``profile`` one profile for every line, or a sequence (one per train)."""
        profiles = profile if isinstance(profile, (list, tuple)) else [profile] * len(self.trains)
        out = np.zeros((plan.n_samples, self.n_wheelsets, 9))
        for sub, run, own, sl, prof in zip(self.trains, self.runs, plan.train_plans, self.slices, profiles):
            if prof is None:
                continue
            if run.direction > 0 and own.position_history is None:
                out[:, sl] = sub.rigid_track_excitation(own, prof)  # the series fast path
                continue
            b0 = np.concatenate([np.full(s.stop - s.start, v.b0) for s, v in zip(sub.vehicle_slices,
                                                                                   sub.train.vehicles)])
            out[:, sl] = excitation_along(plan.positions[:, sl], plan.speeds[:, sl], plan.accelerations[:, sl], b0,
                                          prof)
        return out

    def longitudinal_forces(self, plan: RunPlan) -> np.ndarray | None:
        """Every train's :meth:`TrainSubsystem.longitudinal_forces` in the bridge frame (the
        plan's accelerations signed along the abscissa), zero for a train that has none; None
        when no train has one."""
        from trainbridge.motion import longitudinal_forces

        parts = []
        for sub, own, sl in zip(self.trains, plan.train_plans, self.slices):
            own_forces = sub.longitudinal_forces(own)
            parts.append(None if own_forces is None else
                         longitudinal_forces(sub.wheelset_masses, plan.accelerations[:, sl]))
        if all(p is None for p in parts):
            return None
        return np.ascontiguousarray(np.concatenate(
            [np.zeros((plan.n_samples, sub.n_wheelsets)) if p is None else p for p, sub in zip(parts, self.trains)],
            axis=1))

    def contact_inertia(self, plan: RunPlan) -> np.ndarray:
        parts = []
        for sub, run, own in zip(self.trains, self.runs, plan.train_plans):
            inertia = sub.contact_inertia(own)
            if run.direction < 0:  # M_bridge = T_F M_vehicle T_a
                inertia = np.einsum("ij,wjk,k->wik", _FORCE_MAP, inertia, _RAIL_ACCELERATION_SIGN)
            parts.append(inertia)
        return np.concatenate(parts, axis=0)

    def describe_wheelset(self, w: int) -> str:
        k = int(self.wheelset_train[w])
        run = self.runs[k]
        return (f"{self.trains[k].describe_wheelset(w - self.slices[k].start)} of train {k + 1} ({run.label!r}, "
                f"track line {run.track_line + 1})")

    def wheel_owner(self, w: int, side: int) -> tuple[str, int, int]:
        k = int(self.wheelset_train[w])
        run = self.runs[k]
        own = side if run.direction > 0 else 1 - side  # a train in -X has its left wheel on the bridge's right rail
        who, wheelset, own = self.trains[k].wheel_owner(w - self.slices[k].start, own)
        return f"{who} (train {k + 1}, track line {run.track_line + 1})", wheelset, own

    def run_pass(self, excitation: np.ndarray, *, label: str = "", keep: bool = False) -> np.ndarray:
        out = np.empty(excitation.shape[:2] + (4,))
        self.run_pass_into(np.ascontiguousarray(excitation, dtype=float), None, out, label=label, keep=keep)
        return out

    def run_pass_into(self, irregularity, deck, out, *, label="", keep=False, sweep=None):
        for k, (sub, run, sl) in enumerate(zip(self.trains, self.runs, self.slices)):
            excitation = irregularity[:, sl] if deck is None else irregularity[:, sl] + deck[:, sl]
            if run.direction < 0:
                excitation = excitation_to_vehicle_frame(excitation)
            excitation = np.ascontiguousarray(excitation)
            forces = np.empty(excitation.shape[:2] + (4,))
            sub.run_pass_into(excitation, None, forces, label=f"{label}, train {k + 1}" if label else f"train {k + 1}",
                              keep=keep)
            out[:, sl] = forces if run.direction > 0 else forces_to_bridge_frame(forces)
        return None if sweep is None else interface_sums(out, deck, sweep)

    def histories(self) -> list:
        return [h for sub in self.trains for h in sub.histories()]


# ---------------------------------------------------------------------------------- the sweep
@dataclass
class MeetingSweep:
    """The peaks of the same trains meeting at each of ``points`` [m of track abscissa].

    ``peaks[name]`` (n_points,): for every record node ``n`` (numbered as given) the largest
    ``|uz|``, ``|uy|``, ``|rx|`` (``displacement_z_node<n>``, ``displacement_y_node<n>``,
    ``rotation_x_node<n>``) and accelerations ``|az|``, ``|ay|`` (``acceleration_z_node<n>``,
    ``acceleration_y_node<n>``); over all record nodes the torsion and lateral response
    ``deck_rotation_x_max`` [rad], ``deck_displacement_y_max`` [m], ``deck_acceleration_y_max``
    [m/s²]; over every wheelset the smallest wheel load ``wheel_load_min`` [N] and the largest
    |H_left + H_right| ``wheelset_lateral_force_max`` [N]; and the peak of every index of the
    checks (:func:`trainbridge.indices.peaks`: ``deck_acceleration``, ``deck_displacement``,
    ``deck_twist``, ..., NaN where not evaluated). ``results`` holds the Results when kept."""

    points: np.ndarray
    peaks: dict[str, np.ndarray]
    record_nodes: list[int] = field(default_factory=list)
    results: list = field(default_factory=list)

    def worst(self, name: str, *, smallest: bool = False) -> tuple[float, float]:
        """(meeting point, value) of the largest (``smallest``: the smallest) peak ``name``."""
        if name not in self.peaks:
            raise InputError(f"meeting sweep: no peak {name!r}; expected one of {sorted(self.peaks)}")
        values = self.peaks[name]
        k = int(np.nanargmin(values) if smallest else np.nanargmax(values))
        return float(self.points[k]), float(values[k])


def result_peaks(result) -> dict[str, float]:
    """The peaks :class:`MeetingSweep` reports, of one Result."""
    out: dict[str, float] = {}
    for j, node in enumerate(result.record_nodes):
        if result.node_displacement is not None:
            for name, c in (("displacement_z", 2), ("displacement_y", 1), ("rotation_x", 3)):
                out[f"{name}_node{node}"] = float(np.max(np.abs(result.node_displacement[:, j, c])))
        if result.node_acceleration is not None:
            for name, c in (("acceleration_z", 2), ("acceleration_y", 1)):
                out[f"{name}_node{node}"] = float(np.max(np.abs(result.node_acceleration[:, j, c])))
    if result.record_nodes and result.node_displacement is not None:
        out["deck_rotation_x_max"] = float(np.max(np.abs(result.node_displacement[:, :, 3])))
        out["deck_displacement_y_max"] = float(np.max(np.abs(result.node_displacement[:, :, 1])))
    if result.record_nodes and result.node_acceleration is not None:
        out["deck_acceleration_y_max"] = float(np.max(np.abs(result.node_acceleration[:, :, 1])))
    if result.forces is not None:
        out["wheel_load_min"] = float(np.min(result.forces[:, :, :2]))
        out["wheelset_lateral_force_max"] = float(np.max(np.abs(result.forces[:, :, 2] + result.forces[:, :, 3])))
    from trainbridge.indices import peaks

    for name, value in peaks(result).items():
        out.setdefault(name, value)
    return out


def meeting_sweep(bridge, trains: Sequence[TrainRun], points, *, keep_results: bool = False, progress=None,
                  **simulate_options) -> MeetingSweep:
    """The trains (:class:`TrainRun`, without ``front_at_t0``) meeting at each of ``points``
    [m of track abscissa] (:func:`plan_trains`), one :func:`trainbridge.simulate` per point with
    ``simulate_options`` (``track``, ``dt``, ``record_nodes``, ``modes``, ``options``, ...); the
    peaks per point (:class:`MeetingSweep`), whose largest :meth:`MeetingSweep.worst` finds.
    ``progress(k, point)`` is called before point k (from 1)."""
    from trainbridge.isi import simulate

    runs = _as_runs(trains)
    pts = np.atleast_1d(np.asarray(points, dtype=float)).reshape(-1)
    if pts.size == 0 or not np.all(np.isfinite(pts)):
        raise InputError(f"meeting points: expected one or more finite track abscissae [m], got {points!r}")
    if "meeting_point" in simulate_options:
        raise InputError("meeting_sweep: the meeting points are given as points; leave meeting_point out")
    rows: list[dict[str, float]] = []
    kept = []
    for k, x in enumerate(pts):
        if progress is not None:
            progress(k + 1, float(x))
        result = simulate(bridge, runs, None, meeting_point=float(x), **simulate_options)
        rows.append(result_peaks(result))
        if keep_results:
            kept.append(result)
    names = sorted(set().union(*rows))
    peaks = {n: np.array([row.get(n, math.nan) for row in rows]) for n in names}
    return MeetingSweep(points=pts, peaks=peaks, record_nodes=list(simulate_options.get("record_nodes", ())),
                        results=kept)


__all__ = ["MeetingSweep", "TrainRun", "TrainsSubsystem", "excitation_along", "excitation_to_vehicle_frame",
           "forces_to_bridge_frame", "meeting_sweep", "plan_trains", "result_peaks"]
