"""The subsystem boundary of the inter-system iteration (``docs/subsystems.md``).

The bridge and the vehicles are solved separately, each over the whole run, and exchange only
histories at the wheel–rail contacts (Zhang & Xia 2013). This module makes that boundary public:

- :class:`RunPlan`: the time grid of one crossing, used by the iteration, the coupled solver and
  scenarios alike;
- :class:`BridgeLoad` → :class:`BridgeSubsystem` → :class:`~trainbridge.bridge.BridgeResponse`:
  what a bridge pass receives and returns, whoever solves it (our FE or modal bridge, a live
  OpenSees model, a batch job);
- :class:`VehicleSubsystem`: rail excitation under every wheelset in, wheel–rail forces out;
  :class:`TrainSubsystem` is our own :class:`~trainbridge.Train`.

Every pass is checked where it crosses the boundary (:func:`check_bridge_response`,
:func:`check_vehicle_forces`): a wrong shape, a short history, a non-finite value or an exception
inside the pass becomes a :class:`~trainbridge.errors.SubsystemError` naming the subsystem and
the pass, never a converged-looking result.
"""

from __future__ import annotations

import abc
import math
import warnings
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from trainbridge.bridge import Bridge, BridgeResponse, Newmark, contact_inputs
from trainbridge.errors import InputError, SolverError, SubsystemError, TrainbridgeError, TrainbridgeWarning

#: Deck-motion channels per contact, in order (docs/conventions.md).
DECK_CHANNELS = BridgeResponse.CHANNELS
#: Wheel–rail force channels per wheelset, in order (the wheel on the rail).
FORCE_CHANNELS = ("P_left", "P_right", "H_left", "H_right")

DEFAULT_APPROACH = 50.0  # m of rigid track before the bridge: the vehicles settle after the fade-in
DEFAULT_TAIL = 1.0  # s of free vibration after the last axle has left
DEFAULT_IRREGULARITY_RAMP = 20.0  # m: a few wavelengths of the bogie modes, well inside the default approach


def default_time_step(speed: float, max_dt: float = 1e-3, max_travel: float = 0.05) -> float:
    """min(max_dt, max_travel / speed), by default min(1 ms, 0.05 m / speed): 0.05 m of travel per
    step resolves the wheel passing the deck nodes and the short irregularity wavelengths, and 1 ms
    the bridge modes up to the EN cut-off."""
    return float(min(max_dt, max_travel / speed))


# ---------------------------------------------------------------------------------- run plan
@dataclass(frozen=True, eq=False)
class RunPlan:
    """The time grid and train layout of one crossing.

    One train at constant speed (:meth:`for_crossing`): the train front starts ``approach`` metres
    before the track line's start, on rigid track, and the run goes on until the last wheelset has
    left the line plus ``tail`` seconds. Wheelset ``w`` is at
    ``front_at_t0 + speed t_n − wheelset_offsets[w]`` at ``t_n = n dt``.

    Several trains, each on its own track line in its own direction, at its own speed or motion
    (:func:`trainbridge.crossing.plan_trains`): ``position_history``, ``speed_history`` and
    ``acceleration_history`` (n_samples, n_wheelsets) hold every wheelset's track abscissa and its
    rates, signed along the abscissa (a train in −X has decreasing positions and negative speeds);
    ``wheelset_lines`` and ``wheelset_directions`` (n_wheelsets,) its track line and direction
    (+1, −1); ``train_plans`` the plan of each train alone in its own frame (direction +1 along
    its travel: positive speeds, what its vehicles are integrated with) and ``train_slices`` its
    wheelsets in the whole run. ``speed``, ``front_at_t0`` and ``track_line`` are then those of
    train 1. The views :attr:`positions`, :attr:`speeds`, :attr:`accelerations`, :attr:`lines`
    and :attr:`directions` serve both layouts.
    """

    speed: float
    dt: float
    n_samples: int
    front_at_t0: float
    wheelset_offsets: np.ndarray
    track_line: int = 0
    approach: float = DEFAULT_APPROACH
    tail: float = DEFAULT_TAIL
    irregularity_ramp: float = 0.0
    position_history: np.ndarray | None = None
    speed_history: np.ndarray | None = None
    acceleration_history: np.ndarray | None = None
    wheelset_lines: np.ndarray | None = None
    wheelset_directions: np.ndarray | None = None
    train_plans: tuple = ()
    train_slices: tuple = ()
    train_names: tuple = ()

    @classmethod
    def for_crossing(cls, track_extent: tuple[float, float], wheelset_offsets, speed: float, dt: float | None = None,
                     *, approach: float = DEFAULT_APPROACH, tail: float = DEFAULT_TAIL, track_line: int = 0,
                     irregularity_ramp: float | None = None) -> "RunPlan":
        """The plan of a train (wheelset offsets behind its front, m) crossing a track line whose
        abscissa runs over ``track_extent`` = (s_begin, s_end), at ``speed`` [m/s].

        ``dt`` defaults to :func:`default_time_step`; ``irregularity_ramp`` to min(20 m, approach)."""
        if isinstance(speed, bool) or not (isinstance(speed, (int, float, np.floating)) and math.isfinite(speed)
                                           and speed > 0):
            raise InputError(f"speed must be a positive number [m/s], got {speed!r}")
        speed = float(speed)
        if dt is None:
            dt = default_time_step(speed)
        if isinstance(dt, bool) or not (isinstance(dt, (int, float, np.floating)) and math.isfinite(dt) and dt > 0):
            raise InputError(f"dt must be a positive number [s], got {dt!r}")
        if not (isinstance(approach, (int, float)) and math.isfinite(approach) and approach >= 0):
            raise InputError(f"approach must be >= 0 [m], got {approach!r}")
        if not (isinstance(tail, (int, float)) and math.isfinite(tail) and tail >= 0):
            raise InputError(f"tail must be >= 0 [s], got {tail!r}")
        ramp = min(DEFAULT_IRREGULARITY_RAMP, float(approach)) if irregularity_ramp is None else irregularity_ramp
        if not (isinstance(ramp, (int, float)) and math.isfinite(ramp) and 0 <= ramp <= approach):
            raise InputError(f"irregularity_ramp must lie in [0, approach = {approach:g}] m (the fade-in must end "
                             f"before the front wheelset reaches the bridge), got {ramp!r}")
        offsets = np.asarray(wheelset_offsets, dtype=float).reshape(-1)
        if offsets.size == 0 or not np.all(np.isfinite(offsets)):
            raise InputError(f"wheelset_offsets: expected at least one finite offset [m], got {offsets.tolist()}")
        s_begin, s_end = (float(x) for x in track_extent)
        if not (math.isfinite(s_begin) and math.isfinite(s_end) and s_end > s_begin):
            raise InputError(f"track line extent: expected s_begin < s_end, got ({s_begin}, {s_end})")
        front0 = s_begin - float(approach)
        t_exit = (s_end - front0 + float(offsets.max())) / speed
        steps = (t_exit + float(tail)) / float(dt)
        if not steps < 2**31:
            raise InputError(f"the run needs {steps:.3g} time steps (speed {speed:g} m/s, dt {dt:g} s); expected "
                             f"fewer than 2^31: check the speed and the time step")
        n_steps = int(math.ceil(steps - 1e-9))
        offsets.setflags(write=False)
        return cls(speed=speed, dt=float(dt), n_samples=n_steps + 1, front_at_t0=front0, wheelset_offsets=offsets,
                   track_line=int(track_line), approach=float(approach), tail=float(tail),
                   irregularity_ramp=float(ramp))

    @property
    def n_steps(self) -> int:
        return self.n_samples - 1

    @property
    def n_wheelsets(self) -> int:
        return int(self.wheelset_offsets.size)

    @cached_property
    def time(self) -> np.ndarray:
        """(n_samples,) t_n = n dt [s]."""
        t = np.arange(self.n_samples) * self.dt
        t.setflags(write=False)
        return t

    @cached_property
    def positions(self) -> np.ndarray:
        """(n_samples, n_wheelsets) track abscissa of every wheelset [m]."""
        if self.position_history is not None:
            return _read_only(self.position_history)
        p = self.front_at_t0 + self.speed * self.time[:, None] - self.wheelset_offsets[None, :]
        p.setflags(write=False)
        return p

    @cached_property
    def speeds(self) -> np.ndarray:
        """(n_samples, n_wheelsets) ds/dt of every wheelset along its line's abscissa [m/s] (signed)."""
        if self.speed_history is not None:
            return _read_only(self.speed_history)
        return _read_only(np.full((self.n_samples, self.n_wheelsets), self.speed))

    @cached_property
    def accelerations(self) -> np.ndarray:
        """(n_samples, n_wheelsets) d²s/dt² of every wheelset [m/s²] (signed; zero at constant speed)."""
        if self.acceleration_history is not None:
            return _read_only(self.acceleration_history)
        return _read_only(np.zeros((self.n_samples, self.n_wheelsets)))

    @property
    def has_acceleration(self) -> bool:
        """Whether any wheelset's speed changes (the bridge then gets the accelerations)."""
        return self.acceleration_history is not None and bool(np.any(self.acceleration_history != 0))

    @cached_property
    def lines(self) -> np.ndarray:
        """(n_wheelsets,) the track line of every wheelset (0-based)."""
        if self.wheelset_lines is not None:
            return _read_only(np.asarray(self.wheelset_lines, dtype=np.int32))
        return _read_only(np.full(self.n_wheelsets, self.track_line, dtype=np.int32))

    @cached_property
    def directions(self) -> np.ndarray:
        """(n_wheelsets,) +1 for a wheelset travelling in +s, −1 in −s."""
        if self.wheelset_directions is not None:
            return _read_only(np.asarray(self.wheelset_directions, dtype=np.int8))
        return _read_only(np.ones(self.n_wheelsets, dtype=np.int8))

    @property
    def n_trains(self) -> int:
        return max(1, len(self.train_plans))

    def check_profile_covers(self, profile, wheelsets=slice(None), what: str = "track") -> None:
        """InputError unless the irregularity ``profile`` covers every wheel (of ``wheelsets``) over
        the whole run."""
        if profile is None:
            return
        positions = self.positions[:, wheelsets]
        lo, hi = float(positions.min()), float(positions.max())
        x0, x1 = getattr(profile, "x_start", -math.inf), getattr(profile, "x_end", math.inf)
        if lo < x0 - 1e-9 * (1 + abs(lo)) or hi > x1 + 1e-9 * (1 + abs(hi)):
            where = (f"approach {self.approach:g} m before the bridge at {self.front_at_t0 + self.approach:g} m"
                     if not self.train_plans else f"approach {self.approach:g} m before the line or more")
            raise InputError(f"{what}: the irregularity profile covers {x0:g} to {x1:g} m of track abscissa, but "
                             f"the wheels run over {lo:g} to {hi:g} m ({where}, train length, run-out); generate it "
                             f"with x_start <= {lo:g} and an end >= {hi:g} m", subject="track")

    def fade_in(self, excitation: np.ndarray) -> None:
        """Fade the rail excitation in over ``irregularity_ramp`` metres, in place (:func:`fade_in`);
        with several trains each over the first ``irregularity_ramp`` metres its front travels."""
        if self.irregularity_ramp <= 0:
            return
        if not self.train_plans:
            # ramp_duration: irregularity_ramp / speed, or the travel time of a train in motion
            fade_in(excitation, self.time, self.ramp_duration())
            return
        for plan, wheelsets in zip(self.train_plans, self.train_slices):
            part = excitation[:, wheelsets]
            fade_in(part, self.time, plan.ramp_duration())
            excitation[:, wheelsets] = part

    def ramp_duration(self) -> float:
        """The time [s] the train front takes to travel ``irregularity_ramp`` metres."""
        if self.position_history is None:
            return self.irregularity_ramp / self.speed
        travel = self.positions[:, 0] - self.positions[0, 0]
        n = int(np.searchsorted(travel, self.irregularity_ramp))
        if n >= travel.size:
            return float(self.time[-1])
        return float(np.interp(self.irregularity_ramp, travel[max(n - 1, 0):n + 1], self.time[max(n - 1, 0):n + 1]))


def _read_only(a: np.ndarray) -> np.ndarray:
    a = np.asarray(a)
    if a.flags.writeable:
        a = a.view()
        a.setflags(write=False)
    return a


def fade_in(excitation: np.ndarray, t: np.ndarray, duration: float) -> None:
    """Multiply rail excitations (n_samples, n_wheelsets, 9: three (value, rate, acceleration)
    triplets) in place by w(t) = s³(10 − 15 s + 6 s²), s = t/duration (w, w', w'' vanish at both
    ends), keeping the triplets exact time derivatives: (w r)' = w' r + w r',
    (w r)'' = w'' r + 2 w' r' + w r''."""
    n = int(np.searchsorted(t, duration, side="right"))
    if n == 0:
        return
    s = t[:n] / duration
    w = s**3 * (10 - 15 * s + 6 * s**2)
    w1 = 30 * s**2 * (1 - s) ** 2 / duration
    w2 = 60 * s * (1 - s) * (1 - 2 * s) / duration**2
    for c in (0, 3, 6):
        r, r1, r2 = (excitation[:n, :, c + j].copy() for j in range(3))
        excitation[:n, :, c] = w[:, None] * r
        excitation[:n, :, c + 1] = w1[:, None] * r + w[:, None] * r1
        excitation[:n, :, c + 2] = w2[:, None] * r + 2 * w1[:, None] * r1 + w[:, None] * r2


# ---------------------------------------------------------------------------------- bridge side
@dataclass(frozen=True, eq=False)
class BridgeLoad:
    """What a bridge pass receives (docs/subsystems.md).

    ``position``, ``speed``, ``acceleration`` (n_samples, n_contacts): track abscissa [m] and its
    rates of every contact (``acceleration`` None: zero); ``track_line`` (n_contacts,);
    ``forces`` (n_samples, n_contacts, 4) total wheel–rail forces P_left, P_right, H_left, H_right
    [N], the wheel on the rail; ``record_nodes`` in the subsystem's own node numbering;
    ``contact_mass`` (n_contacts, 4, 3), the inertia that moves with the deck (moving-mass option);
    ``longitudinal`` (n_samples, n_contacts) or None: the longitudinal force of every wheelset on
    the rails along +s [N], at the rail head (traction or braking, docs/variable-speed.md; only
    for a subsystem with ``supports_longitudinal_force``).
    """

    dt: float
    position: np.ndarray
    speed: np.ndarray
    acceleration: np.ndarray | None
    track_line: np.ndarray
    forces: np.ndarray
    record_nodes: tuple = ()
    contact_mass: np.ndarray | None = None
    label: str = ""
    longitudinal: np.ndarray | None = None

    @classmethod
    def build(cls, dt: float, position, forces, speed=None, acceleration=None, track_line=0, record_nodes=(),
              contact_mass=None, label: str = "", longitudinal=None) -> "BridgeLoad":
        """Checked, C-contiguous arrays (speed by differences of position when not given)."""
        position, forces, speed, acceleration, lines = contact_inputs(dt, position, forces, speed, acceleration,
                                                                      track_line)
        if contact_mass is not None:
            contact_mass = np.ascontiguousarray(contact_mass, dtype=float)
            if contact_mass.shape != (position.shape[1], 4, 3) or not np.all(np.isfinite(contact_mass)):
                raise InputError(f"contact_mass: expected finite values of shape ({position.shape[1]}, 4, 3), got "
                                 f"{contact_mass.shape}")
        from trainbridge.motion import longitudinal_input

        longitudinal = longitudinal_input(longitudinal, position.shape)
        return cls(float(dt), position, speed, acceleration, lines, forces, tuple(record_nodes), contact_mass, label,
                   longitudinal)

    @property
    def n_samples(self) -> int:
        return int(self.position.shape[0])

    @property
    def n_contacts(self) -> int:
        return int(self.position.shape[1])

    @property
    def time(self) -> np.ndarray:
        return np.arange(self.n_samples) * self.dt


class BridgeSubsystem(abc.ABC):
    """A bridge solved over a whole run per pass (docs/subsystems.md).

    An implementation starts every pass from rest, is linear and causal, answers on the grid of
    the load, and reports the deck motion in the channels and signs of docs/conventions.md.
    """

    name: str = "bridge"
    #: whether :attr:`BridgeLoad.contact_mass` is honoured (the ISI moving-mass option)
    supports_moving_masses: bool = False
    #: whether :attr:`BridgeLoad.longitudinal` is applied (traction and braking on the deck); a run
    #: that has one refuses a subsystem without it
    supports_longitudinal_force: bool = False

    @property
    def n_track_lines(self) -> int:
        return 1

    @abc.abstractmethod
    def track_line_extent(self, line: int) -> tuple[float, float]:
        """(s_begin, s_end) of a track line's abscissa [m]."""

    @abc.abstractmethod
    def half_gauge(self, line: int) -> float:
        """Half the distance between the rails' contact points on a track line [m]."""

    @abc.abstractmethod
    def run_pass(self, load: BridgeLoad) -> BridgeResponse:
        """One pass from rest under ``load``: the deck motion under every contact."""

    def prepare(self, plan: RunPlan) -> None:
        """Called once per run before its passes (factorise, start a program)."""

    def check_time_step(self, dt: float) -> None:
        """Warn (TrainbridgeWarning) if ``dt`` cannot resolve the model's relevant modes."""

    def deck(self):
        """The :class:`trainbridge.deck.DeckDescription` the indices read, or None if unknown."""
        return None

    def close(self) -> None:
        """Release what :meth:`prepare` took (processes, files)."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r})"


class FEBridge(BridgeSubsystem):
    """Our own 3D FE bridge (:class:`~trainbridge.Bridge`, from the builder, a girder generator or
    imported matrices), integrated by Newmark/HHT on one CHOLMOD factor per (model, dt)."""

    supports_moving_masses = True
    supports_longitudinal_force = True

    def __init__(self, bridge: Bridge, newmark: Newmark | None = None, solver: str = "cholmod"):
        if not isinstance(bridge, Bridge):
            raise InputError(f"FEBridge: expected a trainbridge.Bridge, got {type(bridge).__name__}")
        self.bridge = bridge
        self.newmark = newmark or Newmark()
        self.solver = solver

    @property
    def name(self) -> str:  # type: ignore[override]
        return self.bridge.name

    @property
    def n_track_lines(self) -> int:
        return int(self.bridge.model.n_track_lines)

    def track_line_extent(self, line: int) -> tuple[float, float]:
        s0, s1 = self.bridge.model.track_line_extent(int(line))
        return float(s0), float(s1)

    def half_gauge(self, line: int) -> float:
        return float(self.bridge.track_lines[int(line)].half_gauge)

    def check_time_step(self, dt: float) -> None:
        self.bridge.check_time_step(dt)

    def deck(self):
        describe = getattr(self.bridge, "deck_description", None)
        return describe() if describe is not None else None

    def run_pass(self, load: BridgeLoad) -> BridgeResponse:
        kwargs = dict(speed=load.speed, acceleration=load.acceleration, track_line=load.track_line,
                      record_nodes=load.record_nodes, newmark=self.newmark, check_dt=False)
        if load.longitudinal is not None:
            kwargs["longitudinal"] = load.longitudinal
        if load.contact_mass is not None:
            from trainbridge import coupled

            return coupled.run_bridge_with_moving_masses(self.bridge, load.dt, load.position, load.forces,
                                                         contact_mass=load.contact_mass, **kwargs)
        return self.bridge.run_moving_loads(load.dt, load.position, load.forces, solver=self.solver, **kwargs)


def as_bridge_subsystem(bridge, newmark: Newmark | None = None, modes=None) -> BridgeSubsystem:
    """The bridge subsystem of ``bridge``: a :class:`BridgeSubsystem` as it is, or our own
    :class:`~trainbridge.Bridge` as :class:`FEBridge` (``modes`` None) or
    :class:`~trainbridge.ModalBridge` with its lowest ``modes`` modes."""
    if isinstance(bridge, BridgeSubsystem):
        if modes is not None:
            raise InputError(f"modes={modes!r} applies to a trainbridge.Bridge (its lowest modes); the bridge "
                             f"subsystem {bridge.name!r} is given as it is: leave modes out")
        if newmark is not None and hasattr(bridge, "newmark"):
            bridge.newmark = newmark
        return bridge
    if not isinstance(bridge, Bridge):
        raise InputError(f"bridge: expected a trainbridge.Bridge or a trainbridge.BridgeSubsystem, got "
                         f"{type(bridge).__name__}")
    if modes is None:
        return FEBridge(bridge, newmark)
    if isinstance(modes, bool) or not (isinstance(modes, (int, np.integer)) and modes >= 1):
        raise InputError(f"modes must be a positive number of modes, got {modes!r}")
    from trainbridge.modal_bridge import ModalBridge

    return ModalBridge(bridge, int(modes), newmark=newmark)


def check_bridge_response(subsystem: BridgeSubsystem, load: BridgeLoad, response) -> BridgeResponse:
    """The response of a bridge pass, checked at the boundary; SubsystemError otherwise."""
    where = f"bridge subsystem {subsystem.name!r}, {load.label or 'bridge pass'}"
    if not isinstance(response, BridgeResponse):
        raise SubsystemError(f"{where}: run_pass returned {type(response).__name__}, expected a "
                             f"trainbridge.BridgeResponse", subsystem=subsystem.name, label=load.label)
    motion = response.contact_motion
    expected = (load.n_samples, load.n_contacts, len(DECK_CHANNELS))
    if not isinstance(motion, np.ndarray) or motion.dtype.kind not in "fiu":
        raise SubsystemError(f"{where}: contact_motion is {type(motion).__name__}, expected a float array of shape "
                             f"{expected}", subsystem=subsystem.name, label=load.label)
    if motion.shape != expected:
        if motion.ndim == 3 and motion.shape[1:] == expected[1:]:
            problem = (f"contact_motion has {motion.shape[0]} samples, expected {expected[0]} (the grid of the pass: "
                       f"t = 0 … {(expected[0] - 1) * load.dt:g} s by {load.dt:g} s)")
        else:
            problem = f"contact_motion has shape {motion.shape}, expected {expected} (samples, contacts, channels)"
        raise SubsystemError(f"{where}: {problem}", subsystem=subsystem.name, label=load.label)
    if not np.all(np.isfinite(motion)):
        n, c, k = np.argwhere(~np.isfinite(motion))[0]
        raise SubsystemError(f"{where}: contact_motion is not finite ({float(motion[n, c, k])!r}) "
                             f"at t = {n * load.dt:g} s (sample {n}), contact {c}, channel {DECK_CHANNELS[k]}",
                             subsystem=subsystem.name, label=load.label)
    for key in ("node_displacement", "node_acceleration"):
        values = getattr(response, key)
        if not load.record_nodes:
            continue
        shape = (load.n_samples, len(load.record_nodes), 6)
        if values is None or np.shape(values) != shape:
            raise SubsystemError(f"{where}: {key} has shape {None if values is None else np.shape(values)}, expected "
                                 f"{shape} for the record nodes {list(load.record_nodes)}", subsystem=subsystem.name,
                                 label=load.label)
        if not np.all(np.isfinite(values)):
            raise SubsystemError(f"{where}: {key} is not finite", subsystem=subsystem.name, label=load.label)
    if motion.dtype != np.float64 or not motion.flags.c_contiguous:
        response.contact_motion = np.ascontiguousarray(motion, dtype=float)
    return response


def run_bridge_pass(subsystem: BridgeSubsystem, load: BridgeLoad) -> BridgeResponse:
    """``subsystem.run_pass(load)`` checked at the boundary; an exception inside the pass becomes a
    SubsystemError naming the subsystem and the pass (its type kept in the message)."""
    try:
        response = subsystem.run_pass(load)
    except SubsystemError:
        raise
    except (TrainbridgeError, ArithmeticError, ValueError, RuntimeError, OSError, KeyError, IndexError,
            TypeError, AttributeError) as err:
        raise SubsystemError(f"bridge subsystem {subsystem.name!r}, {load.label or 'bridge pass'}: the pass failed: "
                             f"{_describe(err)}", subsystem=subsystem.name, label=load.label,
                             cause=err) from err
    return check_bridge_response(subsystem, load, response)


def _describe(err: BaseException) -> str:
    text = str(err)
    return text if isinstance(err, TrainbridgeError) else f"{type(err).__name__}: {text}"


# ---------------------------------------------------------------------------------- vehicle side
class VehicleSubsystem(abc.ABC):
    """The vehicles of a run, solved over the whole run per pass (docs/subsystems.md).

    A pass receives the rail excitation under every wheelset, ``(n_samples, n_wheelsets, 9)``
    (irregularity plus deck motion: z, ż, z̈, θ, θ̇, θ̈, y, ẏ, ÿ), and returns the wheel–rail forces
    ``(n_samples, n_wheelsets, 4)`` (P_left, P_right, H_left, H_right, the wheel on the rail). The
    vehicles start every pass from the same state (static equilibrium on the rail at t = 0).
    """

    name: str = "vehicles"

    @property
    @abc.abstractmethod
    def wheelset_offsets(self) -> np.ndarray:
        """(n_wheelsets,) offsets behind the train front [m], front to rear."""

    @property
    @abc.abstractmethod
    def static_forces(self) -> np.ndarray:
        """(n_wheelsets, 4) the forces on smooth rigid track [N]."""

    @property
    def half_contact_distance(self) -> float:
        """b0 [m], half the lateral distance of the wheel–rail contact points."""
        return 0.75

    @property
    def n_wheelsets(self) -> int:
        return int(np.asarray(self.wheelset_offsets).size)

    def prepare(self, plan: RunPlan) -> None:
        """Called once per run before its passes."""

    @abc.abstractmethod
    def run_pass(self, excitation: np.ndarray, *, label: str = "", keep: bool = False) -> np.ndarray:
        """Forces (n_samples, n_wheelsets, 4) under the rail ``excitation``; ``keep``: the pass
        whose histories the result reports (:meth:`histories`)."""

    def rigid_track_excitation(self, plan: RunPlan, profile) -> np.ndarray:
        """(n_samples, n_wheelsets, 9) the excitation of the irregularity ``profile`` on rigid track
        (before the fade-in)."""
        from trainbridge.vehicle import excitation_on_rigid_track

        return excitation_on_rigid_track(self.wheelset_offsets, self.half_contact_distance, plan.speed, plan.dt,
                                         plan.n_steps, profile, plan.front_at_t0)

    def longitudinal_forces(self, plan: RunPlan) -> np.ndarray | None:
        """(n_samples, n_wheelsets): the longitudinal force of every wheelset on the rails along +s
        [N] that the bridge is to carry (traction or braking, docs/variable-speed.md), or None (the
        default: none is applied)."""
        return None

    def contact_inertia(self, plan: RunPlan) -> np.ndarray | None:
        """(n_wheelsets, 4, 3) wheel forces per unit rail acceleration (z̈, θ̈, ÿ) — the inertia that
        follows the rail, for the moving-mass option — or None if not known."""
        return None

    def histories(self) -> list:
        """The vehicle histories (:class:`trainbridge.results.VehicleHistory`) of the kept pass."""
        return []

    def describe_wheelset(self, w: int) -> str:
        return f"wheelset {w + 1} of {self.name!r}"

    def wheel_owner(self, w: int, side: int) -> tuple[str, int, int]:
        """Who carries the ``side`` wheel (0 left, 1 right, on the bridge's rails) of wheelset ``w``:
        the vehicle's name for people, the wheelset within it and the wheel on its own side (both
        from 0), as :func:`lift_off_message` names them."""
        return repr(self.name), w, side

    def run_pass_into(self, irregularity: np.ndarray, deck: np.ndarray | None, out: np.ndarray, *, label: str = "",
                      keep: bool = False, sweep: dict | None = None) -> dict | None:
        """The pass the ISI driver calls: forces into ``out`` under ``irregularity + deck`` (deck None:
        a rigid bridge); with ``sweep`` also the sums of its convergence test (:func:`interface_sums`).
        This default checks the forces at the boundary."""
        excitation = irregularity if deck is None else irregularity + deck
        try:
            forces = self.run_pass(excitation, label=label, keep=keep)
        except SubsystemError:
            raise
        except (TrainbridgeError, ArithmeticError, ValueError, RuntimeError, OSError, KeyError, IndexError,
                TypeError, AttributeError) as err:
            raise SubsystemError(f"vehicle subsystem {self.name!r}, {label or 'vehicle pass'}: the pass failed: "
                                 f"{_describe(err)}", subsystem=self.name, label=label, cause=err) from err
        out[...] = check_vehicle_forces(self, excitation.shape[:2], forces, label)
        if sweep is None:
            return None
        return interface_sums(out, deck, sweep)


#: The speed arguments of a train pass at the constant speed.
_CONSTANT_SPEED = {"speeds": None, "accelerations": None, "longitudinal_inertia": False}


def interface_sums(forces: np.ndarray, deck: np.ndarray | None, sweep: dict) -> dict:
    """The sums of the ISI convergence test after a pass, defined once in :mod:`trainbridge._core.isi`
    (one sweep over the whole arrays): per deck channel
    Σ (deck − deck_before)² and Σ deck²; with ``force_input``: the residual ``forces − force_input``
    written into ``sweep["residual"]``, Σ residual², Σ (forces − static)²."""
    from trainbridge import _core

    out: dict[str, Any] = {}
    if deck is not None:
        before = sweep.get("deck_before")
        out["deck_change2"], out["deck_norm2"] = _core.isi.deck_change(
            np.ascontiguousarray(deck, dtype=float),
            None if before is None else np.ascontiguousarray(before, dtype=float))
    else:
        out["deck_change2"] = np.zeros(len(DECK_CHANNELS))
        out["deck_norm2"] = np.zeros(len(DECK_CHANNELS))
    if sweep.get("force_input") is not None:
        forces = np.ascontiguousarray(forces, dtype=float)
        out["residual2"], out["dynamic2"] = _core.isi.force_residual(
            forces, np.ascontiguousarray(sweep["force_input"], dtype=float), forces,
            np.ascontiguousarray(sweep["static_forces"], dtype=float), sweep["residual"])
    return out


def check_vehicle_forces(subsystem: VehicleSubsystem, shape: tuple[int, int], forces, label: str) -> np.ndarray:
    """The forces of a vehicle pass, checked at the boundary; SubsystemError otherwise."""
    where = f"vehicle subsystem {subsystem.name!r}, {label or 'vehicle pass'}"
    expected = (shape[0], shape[1], len(FORCE_CHANNELS))
    arr = np.asarray(forces) if isinstance(forces, np.ndarray) else None
    if arr is None or arr.dtype.kind not in "fiu":
        raise SubsystemError(f"{where}: run_pass returned {type(forces).__name__}, expected a float array of shape "
                             f"{expected}", subsystem=subsystem.name, label=label)
    if arr.shape != expected:
        if arr.ndim == 3 and arr.shape[1:] == expected[1:]:
            problem = f"the forces have {arr.shape[0]} samples, expected {expected[0]}"
        else:
            problem = f"the forces have shape {arr.shape}, expected {expected} (samples, wheelsets, P_L P_R H_L H_R)"
        raise SubsystemError(f"{where}: {problem}", subsystem=subsystem.name, label=label)
    if not np.all(np.isfinite(arr)):
        n, w, k = np.argwhere(~np.isfinite(arr))[0]
        raise SubsystemError(f"{where}: the forces are not finite ({float(arr[n, w, k])!r}) at sample {n}, "
                             f"{subsystem.describe_wheelset(int(w))}, channel {FORCE_CHANNELS[k]}",
                             subsystem=subsystem.name, label=label)
    return arr


def lift_off_message(who: str, wheelset: int, side: int, load: float, time: float, step: int) -> str:
    """The report of a wheel that lifts off: the one text, written by the C++ core
    (``vehicle::lift_off_message``, cpp/src/vehicle/vehicle_step.cpp), that its check raises in the
    coupled solver and the vehicle integrator. ``who`` the vehicle, ``wheelset`` its wheelset (from
    0, reported from 1), ``side`` 0 left / 1 right, ``load`` the wheel load P [N] at ``time`` [s] of
    ``step``."""
    from trainbridge import _core

    return _core.vehicle.lift_off_message(who=who, wheelset=int(wheelset), side=int(side), load=float(load),
                                          time=float(time), step=int(step))


def check_wheel_loads(subsystem: VehicleSubsystem, forces, time) -> None:
    """SolverError (:func:`lift_off_message`, context ``step`` and ``time``) at the first negative
    wheel load P of ``forces`` (n_samples, n_wheelsets, 4) over the times ``time`` [s]: contact
    loss, which the linear contact cannot represent. The first as the C++ check finds it: the
    earliest step, then the first wheelset, the left wheel before the right."""
    loads = np.asarray(forces)[:, :, :2]
    negative = loads < 0.0
    if not negative.any():
        return
    n, w, side = (int(i) for i in np.argwhere(negative)[0])  # C order: step, wheelset, wheel
    who, wheelset, own_side = subsystem.wheel_owner(w, side)
    at = float(np.asarray(time)[n])
    raise SolverError(lift_off_message(who, wheelset, own_side, float(loads[n, w, side]), at, n), step=n, time=at)


class TrainSubsystem(VehicleSubsystem):
    """Our own :class:`~trainbridge.Train`: every vehicle integrated in C++ over the whole run,
    the train's irregularity and deck arrays read in place and the convergence sums taken while
    each vehicle's histories are in cache."""

    def __init__(self, train, newmark: Newmark | None = None, threads: int = 0, floor_points=None, *,
                 longitudinal_force: str = "ignore"):
        from trainbridge.motion import check_longitudinal_force

        self.longitudinal_force = check_longitudinal_force(longitudinal_force)
        if not hasattr(train, "vehicles") or not hasattr(train, "run"):
            raise InputError(f"train: expected a trainbridge.Train or a trainbridge.VehicleSubsystem, got "
                             f"{type(train).__name__}")
        self.train = train
        self.newmark = newmark or Newmark()
        self.threads = int(threads)
        self.floor_points = None if floor_points is None else np.ascontiguousarray(np.atleast_2d(floor_points),
                                                                                   dtype=float)
        offsets = [np.asarray(p + v.wheelset_offsets, dtype=float) for p, v in zip(train.positions, train.vehicles)]
        self._offsets = np.concatenate(offsets)
        self.wheelset_vehicle = np.concatenate([np.full(len(o), k) for k, o in enumerate(offsets)])
        self.vehicle_slices: list[slice] = []
        start = 0
        for o in offsets:
            self.vehicle_slices.append(slice(start, start + len(o)))
            start += len(o)
        static = np.zeros((len(self._offsets), 4))
        static[:, :2] = np.concatenate([v.static_wheel_loads for v in train.vehicles], axis=0)
        self._static = static
        self.labels = [f"vehicle {k + 1} ('{v.name}') of train '{train.name}'" for k, v in enumerate(train.vehicles)]
        self._integrators = None
        self._motion: dict = {}
        self._plan: RunPlan | None = None
        self._kept: list | None = None

    @property
    def name(self) -> str:  # type: ignore[override]
        return str(getattr(self.train, "name", "train"))

    @property
    def wheelset_offsets(self) -> np.ndarray:
        return self._offsets

    @property
    def static_forces(self) -> np.ndarray:
        return self._static

    @property
    def half_contact_distance(self) -> float:
        return float(self.train.vehicles[0].b0)

    def check_half_gauge(self, half_gauge: float) -> None:
        for v in self.train.vehicles:
            if abs(v.b0 / half_gauge - 1) > 0.01:
                warnings.warn(f"vehicle '{v.name}' has contact half-distance b0 = {v.b0:g} m but the track line's "
                              f"half_gauge is {half_gauge:g} m: the roll moment on the deck uses the track's value",
                              TrainbridgeWarning, stacklevel=4)

    def prepare(self, plan: RunPlan) -> None:
        if plan.n_wheelsets != self.n_wheelsets or not np.array_equal(plan.wheelset_offsets, self._offsets):
            raise InputError(f"train {self.name!r}: the run plan has {plan.n_wheelsets} wheelsets, the train "
                             f"{self.n_wheelsets}")
        self._plan = plan
        # A speed that changes (plan.speeds, in the train's own frame: its front's travel speed):
        # the vehicles follow it step by step (trainbridge.motion; docs/variable-speed.md).
        from trainbridge.motion import vehicle_motion

        self._motion = vehicle_motion(plan, self.longitudinal_force == "include")
        reference = plan.speed if not self._motion else float(self._motion["speeds"].max())
        if self._motion:
            for v in self.train.vehicles:
                if getattr(v, "_linearised_speed", None) is not None:
                    raise InputError(f"vehicle '{v.name}' of train {self.name!r}: its matrices hold for one speed "
                                     f"({v._linearised_speed:g} m/s; creep terms 2 f22 / V), but the train's speed "
                                     f"changes during the run")
        self._integrators = [v.integrator(reference, plan.dt, self.newmark) for v in self.train.vehicles]
        self._first = [sl.start for sl in self.vehicle_slices]

    def rigid_track_excitation(self, plan: RunPlan, profile) -> np.ndarray:
        # the whole train at once: a series profile evaluates each grid of wheelset rows once
        from trainbridge.vehicle import train_excitation_on_rigid_track

        b0 = np.concatenate([np.full(sl.stop - sl.start, v.b0) for sl, v in zip(self.vehicle_slices,
                                                                                 self.train.vehicles)])
        return train_excitation_on_rigid_track(plan.front_at_t0 - self._offsets, b0, plan.speed, plan.dt,
                                               plan.n_steps, profile)

    @property
    def wheelset_masses(self) -> np.ndarray:
        """(n_wheelsets,) the mass whose inertia each wheelset takes up at rail level [kg]
        (:func:`trainbridge.motion.wheelset_masses`)."""
        from trainbridge.motion import wheelset_masses

        return np.concatenate([wheelset_masses(v) for v in self.train.vehicles])

    def longitudinal_forces(self, plan: RunPlan) -> np.ndarray | None:
        """With ``longitudinal_force="include"`` and an acceleration: ``-m_w s̈`` per wheelset
        (:attr:`wheelset_masses`, ``plan.accelerations`` signed along the abscissa), else None."""
        if self.longitudinal_force != "include" or not plan.has_acceleration:
            return None
        from trainbridge.motion import longitudinal_forces

        return longitudinal_forces(self.wheelset_masses, plan.accelerations)

    def contact_inertia(self, plan: RunPlan) -> np.ndarray:
        # the columns of F_e on the rail accelerations (z'', roll'', y'') of each wheelset
        inertia = []
        for v in self.train.vehicles:
            f_e = v.speed_terms(plan.speed)["F_e"]
            for w in range(v.n_wheelsets):
                inertia.append(f_e[4 * w:4 * w + 4, [9 * w + 2, 9 * w + 5, 9 * w + 8]])
        return np.array(inertia)

    def describe_wheelset(self, w: int) -> str:
        k = int(self.wheelset_vehicle[w])
        local = w - self.vehicle_slices[k].start
        return f"wheelset {local + 1} of vehicle {k + 1} ('{self.train.vehicles[k].name}')"

    def wheel_owner(self, w: int, side: int) -> tuple[str, int, int]:
        k = int(self.wheelset_vehicle[w])
        return self.labels[k], w - self.vehicle_slices[k].start, side  # the label the C++ check names

    def run_pass(self, excitation: np.ndarray, *, label: str = "", keep: bool = False) -> np.ndarray:
        out = np.empty(excitation.shape[:2] + (4,))
        self.run_pass_into(np.ascontiguousarray(excitation, dtype=float), None, out, label=label, keep=keep)
        return out

    def run_pass_into(self, irregularity, deck, out, *, label="", keep=False, sweep=None):
        from trainbridge import _core

        if self._integrators is None:
            raise InputError(f"train {self.name!r}: prepare(plan) must be called before a pass")
        try:
            # Iterates before convergence are not physical: contact loss is checked on the result.
            outputs = _core.vehicle.run_train_on_track(
                integrators=self._integrators, first_wheelset=self._first, irregularity=irregularity,
                deck=deck, forces=out, labels=self.labels, initial="static", keep_dofs=keep,
                floor_points=self.floor_points if keep else None, check_wheel_loads=False, n_threads=self.threads,
                **{**_CONSTANT_SPEED, **self._motion})
        except SolverError as err:
            raise SolverError(f"{label}: {err}") from None
        if keep:
            self._kept = outputs
        # The convergence sums in one sweep after the pass (measured faster than fusing them into
        # the pass per vehicle: bench/README.md, "ISI convergence sums").
        return None if sweep is None else interface_sums(out, deck, sweep)

    def histories(self) -> list:
        from trainbridge.results import VehicleHistory

        out = []
        for v, o in zip(self.train.vehicles, self._kept or []):
            fp = self.floor_points if (self.floor_points is not None and v.has_car_body) else None
            out.append(VehicleHistory(v.name, list(v.dof_labels), u=o.get("u"), v=o.get("v"), a=o.get("a"),
                                      floor_points=fp, floor_accelerations=o.get("floor_accelerations")))
        return out


def as_vehicle_subsystem(train, newmark: Newmark | None = None, threads: int = 0,
                         floor_points=None) -> VehicleSubsystem:
    """``train`` as a :class:`VehicleSubsystem`: as it is, or our own Train as :class:`TrainSubsystem`."""
    if isinstance(train, VehicleSubsystem):
        return train
    return TrainSubsystem(train, newmark=newmark, threads=threads, floor_points=floor_points)


__all__ = ["BridgeLoad", "BridgeSubsystem", "DECK_CHANNELS", "FEBridge", "FORCE_CHANNELS", "RunPlan",
           "TrainSubsystem", "VehicleSubsystem", "as_bridge_subsystem", "as_vehicle_subsystem",
           "check_bridge_response", "check_vehicle_forces", "check_wheel_loads", "default_time_step", "fade_in",
           "interface_sums", "lift_off_message", "run_bridge_pass"]
