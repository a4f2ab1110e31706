"""How a train moves along its track: constant speed, constant acceleration, or a speed profile.

A *motion* gives, for times ``t`` [s] (any array shape), the position ``position(t)`` [m] of the
train front along its direction of travel (``position(0) = 0``), its speed ``speed(t)`` [m/s] and its
acceleration ``acceleration(t)`` [m/s^2] (negative: braking). Every wheelset of a train follows the
front at its fixed offset, so one motion describes the whole train.

* :class:`ConstantSpeed` -- ``x = v t`` (what ``simulate(bridge, train, speed)`` has always done).
* :class:`ConstantAcceleration` -- ``x = v0 t + a t^2 / 2`` until the speed reaches ``final_speed``,
  then constant speed. A braking train (``a < 0``) that reaches speed zero stays where it stopped.
* :class:`SpeedProfile` -- the speed piecewise linear between given ``(time, speed)`` points; the
  position is its exact integral (a quadratic on each piece). Past the last point the speed is held.

Before ``t = 0`` every motion runs at its initial speed (acceleration zero), so that a time axis
that starts slightly before zero never extrapolates an acceleration backwards.

:meth:`Motion.time_at` inverts the position (the time the front has travelled a distance, ``inf``
if it never gets there because the train stops), which sizes the duration of a passage.
"""

from __future__ import annotations

import math

import numpy as np

from ._speed import MAX_SPEED
from .errors import InputError

__all__ = ["Motion", "ConstantSpeed", "ConstantAcceleration", "SpeedProfile", "as_motion", "LONGITUDINAL_FORCE",
           "check_longitudinal_force", "vehicle_motion"]

#: the choices of ``longitudinal_force`` (see :func:`check_longitudinal_force`)
LONGITUDINAL_FORCE = ("ignore", "include")

#: a train that accelerates or brakes harder than this [m/s^2] is a unit slip, not a train
#: (emergency braking of high-speed trains is about 1.2-1.5 m/s^2, adhesion limits near 3 m/s^2)
MAX_ACCELERATION = 10.0


def _finite_number(value, name: str) -> float:
    key = name.rpartition(": ")[2]  # the parameter of "ConstantAcceleration: final_speed"
    if isinstance(value, bool):
        raise InputError(f"{name} must be a number, got {value!r}", key=key)
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}", key=key) from None
    if not math.isfinite(number):
        raise InputError(f"{name} must be finite, got {value!r}", key=key)
    return number


def _speed_value(value, name: str, *, allow_zero: bool) -> float:
    speed = _finite_number(value, name)
    if speed < 0.0 or (speed == 0.0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise InputError(f"{name} must be {bound} m/s, got {speed!r}", key=name.rpartition(": ")[2])
    if speed > MAX_SPEED:
        raise InputError(
            f"{name} = {speed!r} m/s is above {MAX_SPEED:g} m/s ({MAX_SPEED * 3.6:g} km/h): "
            f"a speed in km/h given as m/s?", key=name.rpartition(": ")[2]
        )
    return speed


def _times(t) -> np.ndarray:
    times = np.asarray(t, dtype=float)
    if not np.all(np.isfinite(times)):
        raise InputError("motion times must be finite")
    return times


class Motion:
    """Base class: the front's ``position``, ``speed`` and ``acceleration`` at times ``t``."""

    #: the speed at t = 0 [m/s]
    initial_speed: float

    def position(self, t):  # pragma: no cover - abstract
        raise NotImplementedError

    def speed(self, t):  # pragma: no cover - abstract
        raise NotImplementedError

    def acceleration(self, t):  # pragma: no cover - abstract
        raise NotImplementedError

    @property
    def is_constant(self) -> bool:
        """Whether the speed never changes (then :attr:`constant_speed` is it)."""
        return False

    @property
    def constant_speed(self) -> float | None:
        """The speed [m/s] if it never changes, else None."""
        return None

    def time_at(self, distance):
        """The first time [s] at which the front has travelled ``distance`` [m] (>= 0), vectorised;
        ``inf`` where the train stops before it gets there."""
        raise NotImplementedError  # pragma: no cover - abstract

    def max_speed(self, duration: float) -> float:
        """The largest speed [m/s] on [0, duration] (the speed is piecewise linear: at a knot)."""
        raise NotImplementedError  # pragma: no cover - abstract

    def min_speed(self, duration: float) -> float:
        """The smallest speed [m/s] on [0, duration]."""
        raise NotImplementedError  # pragma: no cover - abstract


def _distances(distance) -> np.ndarray:
    d = np.asarray(distance, dtype=float)
    if not np.all(np.isfinite(d)) or np.any(d < 0.0):
        raise InputError("Motion.time_at: distances must be finite and >= 0")
    return d


class ConstantSpeed(Motion):
    """The train runs at ``speed`` [m/s] (> 0) the whole time: ``x = speed * t``."""

    def __init__(self, speed):
        self.speed_value = _speed_value(speed, "ConstantSpeed: speed", allow_zero=False)
        self.initial_speed = self.speed_value

    def __repr__(self):
        return f"ConstantSpeed({self.speed_value!r})"

    def __eq__(self, other):
        return isinstance(other, ConstantSpeed) and other.speed_value == self.speed_value

    __hash__ = None  # type: ignore[assignment]  # mutable-looking value object

    @property
    def is_constant(self) -> bool:
        return True

    @property
    def constant_speed(self) -> float:
        return self.speed_value

    def position(self, t):
        return self.speed_value * _times(t)

    def speed(self, t):
        return np.full(np.shape(_times(t)), self.speed_value)

    def acceleration(self, t):
        return np.zeros(np.shape(_times(t)))

    def time_at(self, distance):
        return _distances(distance) / self.speed_value

    def max_speed(self, duration: float) -> float:
        return self.speed_value

    def min_speed(self, duration: float) -> float:
        return self.speed_value


class ConstantAcceleration(Motion):
    """Constant acceleration ``acceleration`` [m/s^2] from ``initial_speed`` [m/s].

    The speed changes linearly until it reaches ``final_speed`` and stays there. Accelerating
    (``acceleration > 0``): ``final_speed`` is an optional cap above ``initial_speed``. Braking
    (``acceleration < 0``): ``final_speed`` is at most ``initial_speed`` and defaults to 0 -- the
    train stops and stays where it stopped. ``acceleration = 0`` is a constant speed.
    """

    def __init__(self, initial_speed, acceleration, *, final_speed=None):
        name = "ConstantAcceleration"
        a = _finite_number(acceleration, f"{name}: acceleration")
        if abs(a) > MAX_ACCELERATION:
            raise InputError(
                f"{name}: acceleration = {a!r} m/s^2 is beyond +-{MAX_ACCELERATION:g} m/s^2 (no train "
                f"accelerates or brakes that hard; km/h per second given as m/s^2?)", key="acceleration"
            )
        v0 = _speed_value(initial_speed, f"{name}: initial_speed", allow_zero=a > 0.0)
        if final_speed is None:
            vf = 0.0 if a < 0.0 else None
        else:
            vf = _speed_value(final_speed, f"{name}: final_speed", allow_zero=a < 0.0)
            if a > 0.0 and vf <= v0:
                raise InputError(
                    f"{name}: final_speed = {vf!r} m/s must be above initial_speed = {v0!r} m/s when "
                    f"the train accelerates (acceleration = {a!r} m/s^2)", key="final_speed"
                )
            if a < 0.0 and vf >= v0:
                raise InputError(
                    f"{name}: final_speed = {vf!r} m/s must be below initial_speed = {v0!r} m/s when "
                    f"the train brakes (acceleration = {a!r} m/s^2)", key="final_speed"
                )
            if a == 0.0 and vf != v0:
                raise InputError(
                    f"{name}: final_speed = {vf!r} m/s differs from initial_speed = {v0!r} m/s but "
                    f"the acceleration is 0", key="final_speed"
                )
        self.initial_speed = v0
        self.acceleration_value = a
        self.final_speed = vf
        # the time the speed reaches final_speed (inf: never -- no cap, or a = 0)
        self.transition_time = math.inf if (vf is None or a == 0.0) else (vf - v0) / a
        t1 = self.transition_time
        self._transition_position = math.inf if math.isinf(t1) else v0 * t1 + 0.5 * a * t1 * t1

    def __repr__(self):
        tail = "" if self.final_speed is None else f", final_speed={self.final_speed!r}"
        return f"ConstantAcceleration({self.initial_speed!r}, {self.acceleration_value!r}{tail})"

    @property
    def is_constant(self) -> bool:
        return self.acceleration_value == 0.0

    @property
    def constant_speed(self) -> float | None:
        return self.initial_speed if self.is_constant else None

    @property
    def stops(self) -> bool:
        """Whether the train brakes to a standstill (and stays)."""
        return self.acceleration_value < 0.0 and self.final_speed == 0.0

    def _split(self, t):
        times = _times(t)
        # before 0: initial speed; after the transition: final speed; in between: accelerating
        tau = np.clip(times, 0.0, self.transition_time)
        return times, tau

    def position(self, t):
        times, tau = self._split(t)
        v0, a = self.initial_speed, self.acceleration_value
        x = v0 * tau + 0.5 * a * tau * tau
        x = x + v0 * np.minimum(times, 0.0)
        if not math.isinf(self.transition_time):
            x = x + self.final_speed * np.maximum(times - self.transition_time, 0.0)
        return x

    def speed(self, t):
        _, tau = self._split(t)
        return self.initial_speed + self.acceleration_value * tau

    def acceleration(self, t):
        times = _times(t)
        inside = (times >= 0.0) & (times < self.transition_time)
        return np.where(inside, self.acceleration_value, 0.0)

    def time_at(self, distance):
        d = _distances(distance)
        v0, a = self.initial_speed, self.acceleration_value
        x1, t1 = self._transition_position, self.transition_time
        with np.errstate(invalid="ignore", divide="ignore"):
            if a == 0.0:
                inside = d / v0
            else:
                # the smaller positive root of a/2 t^2 + v0 t - d = 0, written without cancellation
                disc = v0 * v0 + 2.0 * a * d
                root = np.sqrt(np.maximum(disc, 0.0))
                inside = np.where(disc >= 0.0, 2.0 * d / np.where(v0 + root > 0.0, v0 + root, np.inf), np.inf)
                inside = np.where((d == 0.0), 0.0, inside)
            if math.isinf(t1):
                return inside
            if self.final_speed == 0.0:
                after = np.full(d.shape, np.inf)
            else:
                after = t1 + (d - x1) / self.final_speed
            return np.where(d <= x1, np.minimum(inside, t1), after)

    def max_speed(self, duration: float) -> float:
        return float(max(self.initial_speed, self.speed(max(duration, 0.0))))

    def min_speed(self, duration: float) -> float:
        return float(min(self.initial_speed, self.speed(max(duration, 0.0))))


class SpeedProfile(Motion):
    """The speed piecewise linear in time through ``(times[i], speeds[i])``.

    ``times`` [s] start at 0 and increase strictly; ``speeds`` [m/s] are >= 0 (a zero speed is a
    stop; the train may start again). Past the last time the speed stays at the last value. The
    position is the exact integral of the speed; the acceleration is constant on each piece (at a
    knot it takes the value of the piece that starts there).
    """

    def __init__(self, times, speeds):
        name = "SpeedProfile"
        try:
            t = np.array(times, dtype=float).reshape(-1)
            v = np.array(speeds, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise InputError(f"{name}: times and speeds must be sequences of numbers") from None
        if t.size == 0 or t.size != v.size:
            raise InputError(
                f"{name}: times and speeds must have the same, non-zero length (got {t.size} and {v.size})"
            )
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
            raise InputError(f"{name}: times and speeds must be finite")
        if t[0] != 0.0:
            raise InputError(f"{name}: times must start at 0 s (got {t[0]!r})")
        if np.any(np.diff(t) <= 0.0):
            i = int(np.flatnonzero(np.diff(t) <= 0.0)[0])
            raise InputError(
                f"{name}: times must increase strictly (times[{i}] = {t[i]!r}, times[{i + 1}] = {t[i + 1]!r})"
            )
        for i, value in enumerate(v):
            _speed_value(value, f"{name}: speeds[{i}]", allow_zero=True)
        if v[0] == 0.0 and (v.size == 1 or np.all(v == 0.0)):
            raise InputError(f"{name}: the train never moves (every speed is 0)")
        slopes = np.diff(v) / np.diff(t)
        if np.any(np.abs(slopes) > MAX_ACCELERATION):
            i = int(np.flatnonzero(np.abs(slopes) > MAX_ACCELERATION)[0])
            raise InputError(
                f"{name}: the speed changes by {slopes[i]!r} m/s^2 between times[{i}] and times[{i + 1}], "
                f"beyond +-{MAX_ACCELERATION:g} m/s^2 (km/h given as m/s?)"
            )
        self.times = t
        self.speeds = v
        self.slopes = slopes
        self.initial_speed = float(v[0])
        # the position at each knot (exact: the trapezoid rule is exact for a linear speed)
        self.knot_positions = np.concatenate(([0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))))

    def __repr__(self):
        return f"SpeedProfile({self.times.tolist()!r}, {self.speeds.tolist()!r})"

    @property
    def is_constant(self) -> bool:
        return bool(np.all(self.speeds == self.speeds[0]))

    @property
    def constant_speed(self) -> float | None:
        return float(self.speeds[0]) if self.is_constant else None

    def _piece(self, times):
        # index of the piece [t_i, t_{i+1}) each time lies in; the last knot opens the held tail
        return np.clip(np.searchsorted(self.times, times, side="right") - 1, 0, self.times.size - 1)

    def _slope(self, i):
        return np.where(i < self.slopes.size, np.concatenate((self.slopes, [0.0]))[i], 0.0)

    def position(self, t):
        times = _times(t)
        i = self._piece(times)
        tau = np.maximum(times - self.times[i], 0.0)
        return (
            self.knot_positions[i]
            + self.speeds[i] * tau
            + 0.5 * self._slope(i) * tau * tau
            + self.initial_speed * np.minimum(times, 0.0)
        )

    def speed(self, t):
        times = _times(t)
        return np.interp(times, self.times, self.speeds)

    def acceleration(self, t):
        times = _times(t)
        i = self._piece(times)
        return np.where(times >= 0.0, self._slope(i), 0.0)

    def time_at(self, distance):
        d = _distances(distance)
        flat = d.reshape(-1)
        # the first piece whose end position reaches d (pieces where the train stands add nothing)
        j = np.searchsorted(self.knot_positions, flat, side="left")
        out = np.empty(flat.shape)
        for k, (dist, idx) in enumerate(zip(flat, j)):
            if dist == 0.0:
                out[k] = 0.0
                continue
            if idx >= self.knot_positions.size:  # past the last knot: the held tail
                v_last = self.speeds[-1]
                out[k] = math.inf if v_last == 0.0 else self.times[-1] + (dist - self.knot_positions[-1]) / v_last
                continue
            i = idx - 1  # the piece [t_i, t_{i+1}] that contains dist
            rest = dist - self.knot_positions[i]
            v, a = self.speeds[i], self.slopes[i]
            if a == 0.0:
                tau = rest / v
            else:
                disc = max(v * v + 2.0 * a * rest, 0.0)
                tau = 2.0 * rest / (v + math.sqrt(disc))
            out[k] = min(self.times[i] + tau, self.times[i + 1])
        return out.reshape(d.shape)

    def max_speed(self, duration: float) -> float:
        inside = self.speeds[self.times <= duration]
        return float(max(inside.max(), self.speed(max(duration, 0.0))))

    def min_speed(self, duration: float) -> float:
        inside = self.speeds[self.times <= duration]
        return float(min(inside.min(), self.speed(max(duration, 0.0))))


def as_motion(speed=None, motion=None, *, where: str = "simulate") -> Motion:
    """One :class:`Motion` from a constant ``speed`` [m/s] or a ``motion`` (exactly one of them)."""
    if motion is not None:
        if speed is not None:
            raise InputError(f"{where}: give either speed or motion, not both")
        if not isinstance(motion, Motion):
            raise InputError(
                f"{where}: motion must be a ConstantSpeed, ConstantAcceleration or SpeedProfile, got {motion!r}"
            )
        return motion
    if speed is None:
        raise InputError(f"{where}: a speed or a motion is needed")
    if isinstance(speed, Motion):
        return speed
    return ConstantSpeed(speed)


def check_longitudinal_force(value, where: str = "longitudinal_force") -> str:
    """``"ignore"`` (default: the train's acceleration changes only its speed) or ``"include"``: the
    inertia -m a of every vehicle body acts at its centre of gravity, height h above the rail head,
    and is taken up by the wheels at rail level; the pitch moment -m h a it leaves on each body
    (the body's suspension carries it) transfers load from the front to the rear wheelsets when
    accelerating (rear to front when braking): m a h / L between two wheelsets L apart under one
    body. Bodies without a pitch DOF (a single sprung mass) transfer nothing. The longitudinal
    force on the rails (the traction or braking force, sum of m a) is applied to the deck at the
    rail head of every wheelset, ``-m_w a`` with :func:`wheelset_masses` (docs/variable-speed.md)."""
    if value not in LONGITUDINAL_FORCE:
        raise InputError(f"{where}: expected one of {', '.join(map(repr, LONGITUDINAL_FORCE))}, got {value!r}")
    return str(value)


def wheelset_masses(vehicle) -> np.ndarray:
    """(n_wheelsets,) the mass whose longitudinal inertia each wheelset of ``vehicle`` takes up at
    rail level [kg]: the vehicle's mass shared as its static axle loads share its weight,
    ``m_w = m P0_w / Σ P0`` (each wheelset its own mass and the part of the bodies above it that
    it carries; equal shares when the vehicle has no static load). The vehicle's bodies have no
    longitudinal DOF: how the horizontal force divides between the wheelsets is not fixed by its
    model (at rail level it enters no pitch moment about rail level), and this split is the one
    its vertical statics give — for a symmetric vehicle (a car on two equal bogies) the equal split."""
    loads = np.asarray(vehicle.static_wheel_loads, dtype=float).sum(axis=1)
    total = float(loads.sum())
    share = loads / total if total > 0 else np.full(loads.shape, 1.0 / max(loads.size, 1))
    return float(vehicle.mass) * share


def longitudinal_forces(masses, accelerations) -> np.ndarray:
    """(n_samples, n_wheelsets) the longitudinal force of every wheelset on the rails along +s
    [N]: ``-m_w s̈`` with ``s̈`` (n_samples, n_wheelsets) its acceleration along the track abscissa
    (signed: a train in −X that brakes has s̈ > 0). A braking train pushes the deck the way it
    runs (docs/conventions.md: the wheel on the rail)."""
    return np.ascontiguousarray(-np.asarray(masses, dtype=float)[None, :] * np.asarray(accelerations, dtype=float))


def longitudinal_input(longitudinal, shape: tuple, where: str = "longitudinal") -> np.ndarray | None:
    """``longitudinal`` (None, or forces along +s of shape ``shape`` = (n_samples, n_contacts)) as a
    C-contiguous float array; an InputError naming ``where`` for a wrong shape or a non-finite value."""
    if longitudinal is None:
        return None
    arr = np.ascontiguousarray(longitudinal, dtype=float)
    if arr.shape != tuple(shape):
        raise InputError(f"{where}: expected the longitudinal forces of shape {tuple(shape)} (n_samples, n_contacts), "
                         f"got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{where}: the longitudinal forces are not finite")
    return arr


def vehicle_motion(plan, longitudinal_inertia: bool = False) -> dict:
    """The keyword arguments of a vehicle pass at the speed of ``plan`` (a
    :class:`trainbridge.subsystems.RunPlan` of one train in its own frame): ``speeds`` and
    ``accelerations`` (n_samples,) of the train front along its travel, ``longitudinal_inertia``;
    ``{}`` when the speed does not change (the constant-speed pass, unchanged)."""
    if getattr(plan, "speed_history", None) is None:
        return {}
    first = np.asarray(plan.speeds[:, 0], dtype=float)
    sign = np.where(first < 0, -1.0, 1.0)
    travel = np.abs(first)
    accel = sign * np.asarray(plan.accelerations[:, 0], dtype=float)
    if not (np.any(travel != travel[0]) or np.any(accel != 0)):
        return {}
    return {"speeds": np.ascontiguousarray(travel), "accelerations": np.ascontiguousarray(accel),
            "longitudinal_inertia": bool(longitudinal_inertia)}
