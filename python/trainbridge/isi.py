"""Train–bridge simulation by the inter-system iteration (ISI) of Zhang & Xia (2013).

The vehicles and the bridge are each integrated over the whole run; they exchange the wheel–rail
force histories (vehicles → bridge) and the deck motion under every wheelset (bridge → vehicles)
until the fixed-point residuals of both fall below a tolerance (:mod:`trainbridge.convergence`).
This is a block Gauss–Seidel iteration on whole time histories (waveform relaxation): pass 0 runs
the vehicles on a rigid bridge; every later pass runs the bridge under the current forces and the
vehicles over irregularity + deck motion.

The iteration acts on one field, the dynamic wheel-force histories F (relaxing one interface field
consistently, as partitioned fluid–structure solvers do: Küttler & Wall, Comput. Mech. 43, 2008).
With H(F) = vehicles(bridge(F)), the schemes are

- ``"none"``: F ← H(F) (the paper's plain scheme);
- ``"relaxation"``: F ← F + ω (H(F) − F) with a constant ω;
- ``"aitken"``: the same with Aitken's dynamic ω (Irons & Tuck 1969; Küttler & Wall 2008);
- ``"iqn-ils"``: interface quasi-Newton with an inverse Jacobian from the past passes by least
  squares (Degroote, Bathe & Vierendeels, Comput. Struct. 87, 2009), the standard remedy for the
  added-mass instability of partitioned fluid–structure solvers, here on whole histories.
"""

from __future__ import annotations

import math
import time as _time
import warnings
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from trainbridge import _core
from trainbridge.bridge import Bridge, Newmark
from trainbridge.convergence import DivergenceMonitor, StopTest, deck_norm2, largest_dynamic_force, ratio
from trainbridge.errors import ConvergenceError, InputError, TrainbridgeWarning
from trainbridge.results import IterationRecord, Result
from trainbridge.subsystems import (  # noqa: F401 - fade_in and DEFAULT_IRREGULARITY_RAMP re-exported
    DEFAULT_APPROACH,
    DEFAULT_IRREGULARITY_RAMP,
    DEFAULT_TAIL,
    BridgeLoad,
    BridgeSubsystem,
    RunPlan,
    VehicleSubsystem,
    as_bridge_subsystem,
    as_vehicle_subsystem,
    check_wheel_loads,
    fade_in,
    run_bridge_pass,
)

_core_isi = _core.isi

SCHEMES = ("none", "relaxation", "aitken", "iqn-ils")


@dataclass(frozen=True)
class ISIOptions:
    """Settings of the inter-system iteration.

    - ``tolerance``: on the two fixed-point residuals of the last pass (both must pass;
      :mod:`trainbridge.convergence`, docs/subsystems.md "What converged means"): the force
      residual (what the vehicles return against what the bridge was given, relative to the
      dynamic wheel forces) and the deck residual it implies (the bridge's response to it, bounded
      by the largest bridge gain seen on the iteration's own steps, relative to the deck motion).
    - ``max_passes``: bridge passes at most.
    - ``scheme``: one of ``"none"``, ``"relaxation"``, ``"aitken"``, ``"iqn-ils"``.
    - ``relaxation``: ω of the constant scheme, the first ω of Aitken and of IQN-ILS's first pass.
    - ``aitken_bounds``: Aitken's ω is clipped to these.
    - ``history``: passes kept by IQN-ILS for its least-squares Jacobian (it keeps the outputs and
      residuals of history + 1 passes: 2 (history + 1) force histories of the run in memory).
    - ``initial_guess``: ``"rigid"`` (the paper: vehicles on a rigid bridge), ``"static"`` (deck
      motion under the moving static wheel loads) or a converged :class:`Result` of a neighbouring
      speed (its forces, resampled by wheel position).
    - ``on_failure``: ``"raise"`` a :class:`ConvergenceError`, or ``"flag"`` the result
      (``result.iteration.converged`` is False and a warning is issued).
    - ``divergence_passes``: this many consecutive passes of growing absolute force residual, above
      10^4 times the smallest one, count as divergence; so does a dynamic force level of 100x the static
      wheel loads at any pass (:class:`trainbridge.convergence.DivergenceMonitor`).
    - ``moving_masses``: move the wheelsets' rail-following inertia (mass, roll inertia) to the
      bridge side, where it moves with the deck and enters the bridge step implicitly; the vehicles
      then send their forces without the inertia of the deck acceleration. This removes the lagged
      added mass that makes the plain iteration slow or divergent on light bridges (the added-mass
      effect of partitioned schemes: Causin, Gerbeau & Nobile, CMAME 194, 2005). Needs a bridge
      subsystem that carries moving masses (``supports_moving_masses``: our FE bridge, by the
      moving-mass pass of :mod:`trainbridge.coupled`, and the modal bridge; not OpenSees or batch).
    - ``verify_deck``: when both residuals pass, confirm the deck residual, which the stop test
      can only estimate from the bridge's gain on the iteration's past steps, by one bridge pass
      under the returned forces (no vehicle pass): it measures the bridge's response to the force
      residual exactly. If it is above the tolerance the iteration goes on from that pass (a plain
      step, so the bridge pass is not lost). False trusts the estimate and saves that bridge pass;
      the estimate was measured 5.2x low once (docs/subsystems.md "What converged means").
    """

    tolerance: float = 1e-4
    max_passes: int = 50
    scheme: str = "iqn-ils"
    relaxation: float = 0.5
    aitken_bounds: tuple[float, float] = (0.05, 1.5)
    history: int = 12
    initial_guess: object = "rigid"
    on_failure: str = "raise"
    divergence_passes: int = 4
    moving_masses: bool = False
    verify_deck: bool = True

    def validate(self) -> None:
        if not (isinstance(self.tolerance, (int, float)) and 0 < self.tolerance < 1):
            raise InputError(f"ISI tolerance must lie in (0, 1), got {self.tolerance!r}")
        if not (isinstance(self.max_passes, int) and self.max_passes >= 1):
            raise InputError(f"ISI max_passes must be a positive integer, got {self.max_passes!r}")
        if self.scheme not in SCHEMES:
            raise InputError(f"ISI scheme {self.scheme!r} unknown; expected one of {SCHEMES}")
        if not (0 < self.relaxation <= 2):
            raise InputError(f"ISI relaxation must lie in (0, 2], got {self.relaxation!r}")
        lo, hi = self.aitken_bounds
        if not (0 < lo < hi):
            raise InputError(f"ISI aitken_bounds must satisfy 0 < low < high, got {self.aitken_bounds!r}")
        if not (isinstance(self.history, int) and self.history >= 1):
            raise InputError(f"ISI history must be a positive integer, got {self.history!r}")
        if self.on_failure not in ("raise", "flag"):
            raise InputError(f"ISI on_failure must be 'raise' or 'flag', got {self.on_failure!r}")
        if not isinstance(self.verify_deck, bool):
            raise InputError(f"ISI verify_deck must be True or False, got {self.verify_deck!r}")
        if not (isinstance(self.initial_guess, Result) or self.initial_guess in ("rigid", "static")):
            raise InputError(f"ISI initial_guess must be 'rigid', 'static' or a Result, got {self.initial_guess!r}")


# ---------------------------------------------------------------------------------- schemes
# Each scheme owns the buffers of its iterates (whole-run force histories, tens of MB each): the
# vehicles write the next target into ``output_buffer(x)`` and the residual sweep writes
# ``target - x`` into ``residual_buffer()``; ``update(x, target, residual)`` returns the next
# bridge input, written in place where possible, never into a buffer handed out next.  All
# updates are affine combinations of force histories (coefficients summing to 1), so they act on
# the dynamic forces although the buffers hold the total ones.
def _norm2(a: np.ndarray) -> float:
    flat = a.reshape(-1)
    return float(np.dot(flat, flat))


class _Plain:
    def __init__(self, options: ISIOptions, shape: tuple[int, ...]):
        self.options = options
        self.shape = shape
        self._outputs = [np.empty(shape), np.empty(shape)]
        self._residual = np.empty(shape)

    def output_buffer(self, x: np.ndarray) -> np.ndarray:
        # ping-pong: the next target goes where the current input is not
        return self._outputs[1] if x is self._outputs[0] else self._outputs[0]

    def residual_buffer(self) -> np.ndarray:
        return self._residual

    def update(self, x, target, residual, residual2=None):
        """The next bridge input and the factor recorded; sets ``step2`` = ‖x_next − x‖²
        (``residual2`` = ‖residual‖², formed here if not given)."""
        self.step2 = _norm2(residual) if residual2 is None else residual2
        return target, 1.0


class _Constant(_Plain):
    def __init__(self, options, shape):
        super().__init__(options, shape)
        self._outputs = [np.empty(shape)]

    def output_buffer(self, x):
        return self._outputs[0]

    def _relax(self, x, residual, omega):
        # x + omega r in place (BLAS axpy: no temporary); x is the scheme's own buffer after pass 1
        if x is self._outputs[0] or not x.flags.writeable:
            x = x.copy()
        from scipy.linalg.blas import daxpy  # here, not at import: scipy.linalg costs start-up

        daxpy(residual.reshape(-1), x.reshape(-1), a=omega)
        return x

    def update(self, x, target, residual, residual2=None):
        w = self.options.relaxation
        self.step2 = w * w * (_norm2(residual) if residual2 is None else residual2)
        return self._relax(x, residual, w), w


class _Aitken(_Constant):
    def __init__(self, options, shape):
        super().__init__(options, shape)
        self.omega = options.relaxation
        self._residuals = [self._residual, np.empty(shape)]
        self.previous = None
        self._dr = None

    def residual_buffer(self):
        return self._residuals[1] if self.previous is self._residuals[0] else self._residuals[0]

    def update(self, x, target, residual, residual2=None):
        r = residual.reshape(-1)
        if self.previous is not None:
            prev = self.previous.reshape(-1)
            if self._dr is None:
                self._dr = np.empty_like(r)
            np.subtract(r, prev, out=self._dr)
            denom = float(np.dot(self._dr, self._dr))
            if denom > 0:
                self.omega = float(np.clip(-self.omega * float(np.dot(prev, self._dr)) / denom,
                                           *self.options.aitken_bounds))
        self.previous = residual
        self.step2 = self.omega * self.omega * (float(np.dot(r, r)) if residual2 is None else residual2)
        return self._relax(x, residual, self.omega), self.omega


class _IQNILS(_Constant):
    """Interface quasi-Newton, inverse Jacobian by least squares (Degroote et al. 2009).

    With outputs o_j and residuals r_j of the last passes (V, W their successive differences),
    the next input is o_k + W c with c = argmin ‖V c + r_k‖.  The passes' outputs and residuals
    are kept in two ring buffers of whole histories; their residual Gram matrix G = [r_i · r_j]
    grows by one row per pass (one matrix-vector product over the ring), VᵀV and Vᵀr_k follow
    from G by differences, and o_k + W c = Σ β_j o_j is one more product — no difference
    histories are formed.  VᵀV is scaled to unit diagonal and directions below 1e-5 of its largest
    singular value are dropped (the QR filtering of the method at the same level).
    """

    def __init__(self, options, shape):
        _Plain.__init__(self, options, shape)
        self.capacity = options.history + 1
        size = int(np.prod(shape))
        # np.empty commits no memory until a pass writes a row
        self.outputs = np.empty((self.capacity, size))
        self.residuals = np.empty((self.capacity, size))
        self.gram = np.zeros((self.capacity, self.capacity))
        self.order: list[int] = []  # slots, oldest first
        self.filled = 0
        self._next = 0
        self._x = None

    def _slot(self) -> int:
        return self._next

    def output_buffer(self, x):
        return self.outputs[self._slot()].reshape(self.shape)

    def residual_buffer(self):
        return self.residuals[self._slot()].reshape(self.shape)

    def update(self, x, target, residual, residual2=None):
        slot = self._slot()
        if slot in self.order:
            self.order.remove(slot)
        self.order.append(slot)
        self.filled = max(self.filled, slot + 1)
        self._next = (slot + 1) % self.capacity
        r = self.residuals[slot]
        row = self.residuals[:self.filled] @ r
        self.gram[slot, :self.filled] = row
        self.gram[:self.filled, slot] = row
        if self._x is None:
            self._x = np.empty(self.shape)
        if len(self.order) < 2:
            w = self.options.relaxation
            self.step2 = w * w * float(self.gram[slot, slot])
            np.copyto(self._x, x)
            return self._relax(self._x, residual, w), w
        order = np.array(self.order)
        g = self.gram[np.ix_(order, order)]
        m = len(order)
        d = np.zeros((m, m - 1))  # V = R D: column i = r_{i+1} - r_i
        d[np.arange(m - 1), np.arange(m - 1)] = -1.0
        d[np.arange(1, m), np.arange(m - 1)] = 1.0
        vtv = d.T @ g @ d
        rhs = -(d.T @ g[:, -1])
        scale = 1.0 / np.sqrt(np.maximum(np.diag(vtv), 1e-300))
        c = scale * (np.linalg.pinv(scale[:, None] * vtv * scale[None, :], rcond=1e-10, hermitian=True)
                     @ (scale * rhs))
        beta = d @ c
        beta[-1] += 1.0
        coefficients = np.zeros(self.filled)
        coefficients[order] = beta
        # x_next − x = (x_next − o_k) + r_k with x_next − o_k = Σ β_j o_j − o_k: its norm from the
        # correction's own (combine_rows) and the outputs' products with r_k, without x itself,
        # which the combination overwrites in place
        cross = self.outputs[:self.filled] @ r
        correction_dot_residual = float(coefficients @ cross - cross[slot])
        step2 = _core_isi.combine_rows(self.outputs[:self.filled], coefficients, slot, self._x)
        self.step2 = max(step2 + 2.0 * correction_dot_residual + float(g[-1, -1]), 0.0)
        # the factor recorded: the size of the quasi-Newton correction against the residual
        return self._x, math.sqrt(step2) / max(math.sqrt(max(g[-1, -1], 0.0)), 1e-300)


_SCHEME_CLASSES = {"none": _Plain, "relaxation": _Constant, "aitken": _Aitken, "iqn-ils": _IQNILS}


# ---------------------------------------------------------------------------------- set-up
@dataclass
class _Setup:
    """One run: its plan, the two subsystems and what does not change between passes."""

    plan: RunPlan
    bridge: BridgeSubsystem
    vehicles: VehicleSubsystem
    newmark: Newmark
    irregularity: np.ndarray  # (n_samples, n_wheelsets, 9), faded in
    half_gauge: float

    # the plan's fields under the names the result assembly and the coupled solver read
    @property
    def speed(self) -> float:
        return self.plan.speed

    @property
    def dt(self) -> float:
        return self.plan.dt

    @property
    def n_samples(self) -> int:
        return self.plan.n_samples

    @property
    def time(self) -> np.ndarray:
        return self.plan.time

    @property
    def positions(self) -> np.ndarray:
        return self.plan.positions

    @property
    def front0(self) -> float:
        return self.plan.front_at_t0

    @property
    def track_line(self) -> int:
        return self.plan.track_line

    @property
    def static_forces(self) -> np.ndarray:
        return self.vehicles.static_forces

    @property
    def wheelset_vehicle(self) -> np.ndarray:
        return getattr(self.vehicles, "wheelset_vehicle", np.zeros(self.plan.n_wheelsets, dtype=int))


def plan_run(bridge, train, speed: float, dt: float | None = None, *, approach: float = DEFAULT_APPROACH,
             tail: float = DEFAULT_TAIL, track_line: int = 0, irregularity_ramp: float | None = None) -> RunPlan:
    """The :class:`RunPlan` of ``train`` (a Train or a VehicleSubsystem) crossing ``bridge`` (a
    Bridge or a BridgeSubsystem) on ``track_line`` at ``speed`` [m/s], as :func:`simulate` lays it out."""
    bridge_sub = as_bridge_subsystem(bridge)
    vehicles = as_vehicle_subsystem(train)
    n_lines = bridge_sub.n_track_lines
    if isinstance(track_line, bool) or not (isinstance(track_line, (int, np.integer)) and 0 <= track_line < n_lines):
        raise InputError(f"track_line: expected an index in [0, {n_lines}), got {track_line!r}")
    return RunPlan.for_crossing(bridge_sub.track_line_extent(int(track_line)), vehicles.wheelset_offsets, speed, dt,
                                approach=approach, tail=tail, track_line=int(track_line),
                                irregularity_ramp=irregularity_ramp)


def _prepare(bridge, train, speed, track, dt, newmark, approach, tail, track_line, ramp=None, modes=None,
             threads=0, floor_points=None) -> _Setup:
    newmark = newmark or Newmark()
    bridge_sub = as_bridge_subsystem(bridge, newmark=newmark, modes=modes)
    vehicles = as_vehicle_subsystem(train, newmark=newmark, threads=threads, floor_points=floor_points)
    plan = plan_run(bridge_sub, vehicles, speed, dt, approach=approach, tail=tail, track_line=track_line,
                    irregularity_ramp=ramp)
    if track is not None:
        plan.check_profile_covers(track)
    irregularity = np.ascontiguousarray(vehicles.rigid_track_excitation(plan, track), dtype=float)
    if track is not None:
        plan.fade_in(irregularity)
    half_gauge = float(bridge_sub.half_gauge(plan.track_line))
    check = getattr(vehicles, "check_half_gauge", None)
    if check is not None:
        check(half_gauge)
    return _Setup(plan, bridge_sub, vehicles, newmark, irregularity, half_gauge)


def _resample_forces(guess: Result, setup: _Setup) -> np.ndarray:
    """Forces of a neighbouring run, mapped by wheel position onto this run's time grid."""
    if guess.forces.shape[1] != setup.positions.shape[1]:
        raise InputError(f"initial_guess: the result has {guess.forces.shape[1]} wheelsets, this train "
                         f"{setup.positions.shape[1]}")
    out = np.empty((setup.n_samples, guess.forces.shape[1], 4))
    for w in range(out.shape[1]):
        xp = guess.wheelset_position[:, w]
        order = slice(None, None, -1) if xp.size > 1 and xp[-1] < xp[0] else slice(None)  # a train in -X
        for c in range(4):
            out[:, w, c] = np.interp(setup.positions[:, w], xp[order], guess.forces[order, w, c],
                                     left=setup.static_forces[w, c], right=setup.static_forces[w, c])
    return out


# ---------------------------------------------------------------------------------- passes
class _Passes:
    """The two whole-run subsystem passes, through their interfaces, with their wall times.

    The vehicles read the whole-train irregularity and deck arrays in place and write their forces
    into a whole-train array the caller provides, so that the driver moves no history between the
    passes; each bridge pass is checked at the boundary (:func:`run_bridge_pass`)."""

    def __init__(self, setup: _Setup, record_nodes, moving_masses=False):
        self.s = setup
        self.record_nodes = tuple(record_nodes)
        self.moving_masses = moving_masses
        self.t_vehicles = 0.0
        self.t_bridge = 0.0
        self.last_bridge = None
        plan = setup.plan
        self.inertia_map = None
        if moving_masses:
            if not setup.bridge.supports_moving_masses:
                raise InputError(f"moving_masses: the bridge subsystem {setup.bridge.name!r} cannot carry the "
                                 f"wheelset inertia; use moving_masses=False")
            self.inertia_map = setup.vehicles.contact_inertia(plan)
            if self.inertia_map is None:
                raise InputError(f"moving_masses: the vehicle subsystem {setup.vehicles.name!r} does not give its "
                                 f"rail-following inertia (contact_inertia); use moving_masses=False")
            self.inertia_map = np.ascontiguousarray(self.inertia_map, dtype=float)
        self.lines = np.ascontiguousarray(plan.lines, dtype=np.int32)
        self.speed = np.ascontiguousarray(plan.speeds, dtype=float)
        self.acceleration = np.ascontiguousarray(plan.accelerations, dtype=float) if plan.has_acceleration else None
        # traction or braking on the deck (longitudinal_force="include"), prescribed by the motion
        longitudinal = getattr(setup.vehicles, "longitudinal_forces", None)
        self.longitudinal = None if longitudinal is None else longitudinal(plan)
        if self.longitudinal is not None and not getattr(setup.bridge, "supports_longitudinal_force", False):
            raise InputError(f"longitudinal_force='include': the bridge subsystem {setup.bridge.name!r} does not "
                             f"apply longitudinal forces (supports_longitudinal_force); use longitudinal_force="
                             f"'ignore' or our own trainbridge.Bridge / ModalBridge")
        setup.bridge.prepare(plan)
        setup.vehicles.prepare(plan)

    def vehicles(self, deck: np.ndarray | None, out: np.ndarray, keep: bool = False, label: str = "",
                 sweep: dict | None = None) -> dict | None:
        """Forces of every wheelset over irregularity + ``deck`` (None: rigid bridge), into ``out``;
        with ``sweep`` the sums of the convergence test (:meth:`VehicleSubsystem.run_pass_into`)."""
        t0 = _time.perf_counter()
        sums = self.s.vehicles.run_pass_into(self.s.irregularity, deck, out, label=label, keep=keep, sweep=sweep)
        self.t_vehicles += _time.perf_counter() - t0
        return sums

    def without_deck_inertia(self, forces: np.ndarray, deck: np.ndarray, out: np.ndarray) -> np.ndarray:
        """The forces the bridge gets when it carries the wheelset inertia itself."""
        np.einsum("wij,twj->twi", self.inertia_map, deck[..., 2::3], out=out)
        return np.subtract(forces, out, out=out)

    def bridge(self, forces: np.ndarray, record: bool = False, label: str = "bridge pass") -> np.ndarray:
        s = self.s
        t0 = _time.perf_counter()
        load = BridgeLoad(dt=s.dt, position=s.positions, speed=self.speed, acceleration=self.acceleration,
                          track_line=self.lines,
                          forces=forces, record_nodes=self.record_nodes if record else (),
                          contact_mass=self.inertia_map if self.moving_masses else None, label=label,
                          longitudinal=self.longitudinal)
        out = run_bridge_pass(s.bridge, load)
        self.t_bridge += _time.perf_counter() - t0
        if record:
            self.last_bridge = out
        return out.contact_motion


# ---------------------------------------------------------------------------------- entry point
def simulate(bridge: Bridge | BridgeSubsystem, train, speed: float, track=None, dt: float | None = None,
             method: str = "isi", options: ISIOptions | None = None, *, newmark: Newmark | None = None,
             approach: float = DEFAULT_APPROACH, tail: float = DEFAULT_TAIL, record_nodes: Sequence[int] = (),
             floor_points=None, track_line: int = 0,
             threads: int = 0, modes: int | None = None, progress=None,
             irregularity_ramp: float | None = None, meeting_point: float | None = None, sections=None,
             motion=None, longitudinal_force: str = "ignore") -> Result:
    """Simulate one crossing of ``train`` over ``bridge`` at constant ``speed`` [m/s], or of
    several trains: ``train`` a list of :class:`~trainbridge.TrainRun` (each on its own track
    line, in its own direction, at its own speed or motion) and ``speed`` None.

    - ``bridge``: our own :class:`~trainbridge.Bridge` (FE, or modal with ``modes``), or any
      :class:`~trainbridge.BridgeSubsystem` (imported modes, a live OpenSees model, a batch job);
      ``train``: a :class:`~trainbridge.Train` or any :class:`~trainbridge.VehicleSubsystem`
      (docs/subsystems.md). The driver knows only these two interfaces.

    - ``track``: an irregularity profile (:class:`trainbridge.TrackProfile`) or None (smooth).
    - ``dt``: time step [s]; default min(1 ms, 0.05 m / speed).
    - ``method``: ``"isi"`` (inter-system iteration) or ``"coupled"`` (the fully coupled reference
      solver: both subsystems in every step).
    - ``options``: :class:`ISIOptions` (tolerance, passes, acceleration scheme, initial guess).
    - The train front starts ``approach`` metres before the track line's start, on rigid track, and
      the run goes on until the last axle has left the bridge plus ``tail`` seconds of free
      vibration. ``record_nodes`` are bridge nodes whose displacement/acceleration are kept;
      ``floor_points`` (k, 2) car-body floor points (x forward of the car-body CG, y left).
    - ``modes``: solve the bridge by superposition of its lowest ``modes`` modes instead of the
      full FE system (default: FE).
    - ``irregularity_ramp`` [m]: the irregularities fade in over the first metres every wheelset
      travels (a C2 smoothstep in time, exact derivatives), so that the vehicles, which start at
      rest in static equilibrium on a straight rail, are not kicked by the rail offsets under their
      wheels at t = 0 (a start-up transient of tens of kN of lateral force otherwise). Default
      min(20 m, approach); it must not exceed ``approach`` (the ramp ends before the front wheelset
      reaches the bridge); 0 switches it off.
    - ``progress``: a callable ``progress(pass_number, force_residual, deck_residual)`` called
      after every ISI pass with the residuals just recorded (``method="coupled"``: once at the end,
      ``(0, 0.0, 0.0)``).
    - Several trains (``docs/meeting.md``): ``track`` one profile read by every train on its own
      line, or a mapping track line → profile (each train reads its own line's); ``meeting_point``
      [m of track abscissa] sets the start positions so that the train fronts are side by side
      there at one instant (:func:`trainbridge.crossing.plan_trains`); the run lasts until every
      train has left its line plus ``tail``; ``track_line`` is the TrainRun's. All wheelsets load
      the bridge in one pass, every train is integrated alone in its own frame. ``method="coupled"``
      takes one train (an InputError says so). ``result.metadata`` names each wheelset's train and
      line (``"trains"``, ``"wheelset_train"``, ``"wheelset_track_line"``, ``"wheelset_direction"``).
    - ``sections``: load effects to compute (:mod:`trainbridge.load_effects`: abscissae [m], dicts,
      or presets ``"midspans"``, ``"supports"``, ``"reactions"``, ``"abutments"``) into
      ``result.load_effects``, with the quasi-static effects of the same train for φ'_dyn; needs
      our own :class:`~trainbridge.Bridge`. None (default): none.
    - ``motion``: a train that accelerates or brakes (``docs/variable-speed.md``): a
      :mod:`trainbridge.motion` object (``ConstantAcceleration``, ``SpeedProfile``) in place of
      ``speed`` (give speed=None); a constant motion is the constant-speed run. Through both methods;
      ``result.speed`` is then the front's speed per sample. ``longitudinal_force``: ``"ignore"``
      (default) or ``"include"`` -- the pitch moments −m h a of the bodies transfer load between
      the wheelsets (:func:`trainbridge.motion.check_longitudinal_force`).
    """
    if motion is not None or longitudinal_force != "ignore":
        from trainbridge.motion import check_longitudinal_force

        check_longitudinal_force(longitudinal_force)
    if motion is not None:
        from trainbridge.motion import as_motion

        if _is_several(train):
            raise InputError("motion: with trainbridge.TrainRun every train carries its own motion "
                             "(TrainRun(train, motion=...)); leave simulate's motion out")
        motion = as_motion(speed, motion, where="simulate")
        if motion.is_constant:
            speed, motion = motion.constant_speed, None  # the constant-speed run, unchanged
    if motion is not None:
        from trainbridge.crossing import TrainRun

        if isinstance(train, VehicleSubsystem):
            raise InputError("motion: a train that changes speed needs our own trainbridge.Train (a vehicle "
                             "subsystem solved elsewhere runs at the speed it was set up for)")
        run = TrainRun(train, motion=motion, track_line=track_line)
        if method == "coupled":
            from trainbridge import coupled

            if modes is not None or not isinstance(bridge, Bridge):
                raise InputError("method='coupled' solves both subsystems in every step, so it needs our own FE "
                                 "bridge (a trainbridge.Bridge) without modes")
            if meeting_point is not None:
                raise InputError("meeting_point places several trains: give train as a list of trainbridge.TrainRun")
            result = coupled.simulate_coupled_motion(bridge, run, track, dt, newmark=newmark, approach=approach,
                                                     tail=tail, record_nodes=record_nodes, floor_points=floor_points,
                                                     irregularity_ramp=irregularity_ramp,
                                                     longitudinal_force=longitudinal_force)
            if progress is not None:
                progress(0, 0.0, 0.0)
        else:
            result = simulate(bridge, [run], None, track, dt, method, options, newmark=newmark, approach=approach,
                              tail=tail, record_nodes=record_nodes, floor_points=floor_points, threads=threads,
                              modes=modes, progress=progress, irregularity_ramp=irregularity_ramp,
                              meeting_point=meeting_point, longitudinal_force=longitudinal_force)
        record_motion(result, motion, longitudinal_force)
        if sections is not None:
            from trainbridge.load_effects import attach_to_result, check_sections

            check_sections(bridge, sections)
            result = attach_to_result(bridge, result, sections, track_line=track_line, modes=modes, newmark=newmark)
        return result
    if sections is not None:  # checked before the run; computed from its converged wheel forces after it
        from trainbridge.load_effects import attach_to_result, check_sections

        check_sections(bridge, sections)
        result = simulate(bridge, train, speed, track, dt, method, options, newmark=newmark, approach=approach,
                          tail=tail, record_nodes=record_nodes, floor_points=floor_points, track_line=track_line,
                          threads=threads, modes=modes, progress=progress, irregularity_ramp=irregularity_ramp,
                          meeting_point=meeting_point, longitudinal_force=longitudinal_force)
        return attach_to_result(bridge, result, sections, track_line=track_line, modes=modes, newmark=newmark)
    if _is_several(train):
        return _simulate_trains(bridge, train, speed, track, dt, method, options, newmark=newmark, approach=approach,
                                tail=tail, record_nodes=record_nodes, floor_points=floor_points,
                                track_line=track_line, threads=threads, modes=modes, progress=progress,
                                irregularity_ramp=irregularity_ramp, meeting_point=meeting_point,
                                longitudinal_force=longitudinal_force)
    if meeting_point is not None:
        raise InputError("meeting_point places several trains: give train as a list of trainbridge.TrainRun")
    options = options or ISIOptions()
    options.validate()
    if progress is not None and not callable(progress):
        raise InputError(f"progress must be a callable progress(pass_number, force_residual, deck_residual) or "
                         f"None, got {type(progress).__name__}")
    if method not in ("isi", "coupled"):
        raise InputError(f"method {method!r} unknown; expected 'isi' or 'coupled'")
    if isinstance(threads, bool) or not (isinstance(threads, int) and threads >= 0):
        raise InputError(f"threads must be an integer >= 0 (0: all cores), got {threads!r}")
    if method == "coupled":
        if modes is not None:
            raise InputError(f"modes={modes!r}: the coupled solver integrates the full FE bridge; modal "
                             f"superposition is an option of method='isi'")
        if not isinstance(bridge, Bridge) or isinstance(train, VehicleSubsystem):
            raise InputError("method='coupled' solves both subsystems in every step, so it needs our own FE bridge "
                             "(a trainbridge.Bridge) and our own trainbridge.Train; a bridge or vehicles solved "
                             "elsewhere take part through method='isi'")
    setup = _prepare(bridge, train, speed, track, dt, newmark, approach, tail, track_line, irregularity_ramp,
                     modes=modes, threads=threads, floor_points=floor_points)
    setup.bridge.check_time_step(setup.dt)
    t_start = _time.perf_counter()
    if method == "coupled":
        result = _simulate_coupled(setup, record_nodes, floor_points, t_start)
        if progress is not None:
            progress(0, 0.0, 0.0)
    else:
        try:
            result = _simulate_isi(setup, options, record_nodes, t_start, progress)
        finally:
            setup.bridge.close()
    from trainbridge.indices._common import store_deck_description

    store_deck_description(result, setup.bridge)  # spans, node positions, frequencies: what the checks read
    from trainbridge.mesh import store_mesh

    store_mesh(result, setup.bridge)  # node coordinates and elements: the results file places every history
    return result


def record_motion(result: Result, motion, longitudinal_force: str) -> None:
    """The speed history of a train that changes speed, on its Result: ``speed_history`` (the
    front's speed per sample), ``speed`` its highest speed (> 0, what a results file and the
    checks read as the run's speed), ``metadata`` ``motion`` (its repr), ``speed_history`` (a list:
    kept by the results files) and ``longitudinal_force``."""
    speeds = np.asarray(motion.speed(result.time), dtype=float)
    result.speed_history = speeds
    result.speed = float(speeds.max())
    result.metadata.update({"motion": repr(motion), "speed_history": speeds.tolist(),
                            "longitudinal_force": longitudinal_force})


def _is_several(train) -> bool:
    from trainbridge.crossing import TrainRun

    return isinstance(train, TrainRun) or (isinstance(train, (list, tuple)) and len(train) > 0
                                           and all(isinstance(t, TrainRun) for t in train))


def _simulate_trains(bridge, runs, speed, track, dt, method, options, *, newmark, approach, tail, record_nodes,
                     floor_points, track_line, threads, modes, progress, irregularity_ramp, meeting_point,
                     longitudinal_force="ignore") -> Result:
    """:func:`simulate` of several trains (:class:`~trainbridge.TrainRun`) through the ISI."""
    from trainbridge.crossing import TrainRun, TrainsSubsystem, plan_trains

    runs = [runs] if isinstance(runs, TrainRun) else list(runs)
    if speed is not None:
        raise InputError(f"speed={speed!r}: with a list of trainbridge.TrainRun each train has its own speed or "
                         f"motion; give speed=None")
    if track_line != 0:
        raise InputError(f"track_line={track_line!r}: with a list of trainbridge.TrainRun each train names its own "
                         f"track line (TrainRun(track_line=...)); leave track_line out")
    if method == "coupled":
        raise InputError(f"method='coupled' integrates one train on one track line (its contact layout is one "
                         f"train's wheelsets at one speed); {len(runs)} train(s) given as TrainRun: use method='isi', "
                         f"where all trains load the bridge in one pass and each is integrated alone")
    if method not in ("isi", "auto"):
        raise InputError(f"method {method!r} unknown; expected 'isi' or 'coupled'")
    options = options or ISIOptions()
    options.validate()
    if progress is not None and not callable(progress):
        raise InputError(f"progress must be a callable progress(pass_number, force_residual, deck_residual) or "
                         f"None, got {type(progress).__name__}")
    if isinstance(threads, bool) or not (isinstance(threads, int) and threads >= 0):
        raise InputError(f"threads must be an integer >= 0 (0: all cores), got {threads!r}")
    newmark = newmark or Newmark()
    bridge_sub = as_bridge_subsystem(bridge, newmark=newmark, modes=modes)
    vehicles = TrainsSubsystem(runs, newmark=newmark, threads=threads, floor_points=floor_points,
                               longitudinal_force=longitudinal_force)
    plan = plan_trains(bridge_sub, runs, [sub.wheelset_offsets for sub in vehicles.trains], dt, approach=approach,
                       tail=tail, irregularity_ramp=irregularity_ramp, meeting_point=meeting_point)
    profiles = [_line_profile(track, run.track_line) for run in runs]
    for k, (prof, sl, run) in enumerate(zip(profiles, plan.train_slices, runs)):
        plan.check_profile_covers(prof, sl, what=f"track of train {k + 1} ({run.label!r}, track line "
                                                 f"{run.track_line + 1})")
    irregularity = np.ascontiguousarray(vehicles.rigid_track_excitation(plan, profiles), dtype=float)
    plan.fade_in(irregularity)
    vehicles.check_half_gauges(bridge_sub.half_gauge)
    half_gauge = float(bridge_sub.half_gauge(plan.track_line))
    setup = _Setup(plan, bridge_sub, vehicles, newmark, irregularity, half_gauge)
    setup.bridge.check_time_step(setup.dt)
    t_start = _time.perf_counter()
    try:
        result = _simulate_isi(setup, options, record_nodes, t_start, progress)
    finally:
        setup.bridge.close()
    result.metadata.update({
        "trains": [{"name": run.label, "track_line": int(run.track_line), "direction": int(run.direction),
                    "speed": None if run.speed is None else float(run.speed),
                    "highest_speed": float(np.max(run.travel_speed(result.time))),  # the twist limit's class
                    "front_at_t0": float(run.direction * own.front_at_t0)}
                   for run, own in zip(runs, plan.train_plans)],
        "wheelset_train": vehicles.wheelset_train.tolist(),
        "wheelset_track_line": plan.lines.tolist(),
        "wheelset_direction": plan.directions.tolist(),
        "vehicle_train": vehicles.vehicle_train.tolist(),
        "meeting_point": None if meeting_point is None else float(meeting_point)})
    from trainbridge.indices._common import store_deck_description

    store_deck_description(result, setup.bridge)
    from trainbridge.mesh import store_mesh

    store_mesh(result, setup.bridge)
    return result


def _line_profile(track, line: int):
    """The irregularity profile of track line ``line``: ``track`` one profile for every line, or a
    mapping line → profile (a line it leaves out is smooth)."""
    if track is None or not isinstance(track, dict):
        return track
    for key in track:
        if isinstance(key, bool) or not isinstance(key, (int, np.integer)):
            raise InputError(f"track: a mapping of track line index (int, from 0) to profile; got key {key!r}",
                             subject="track")
    return track.get(line)


def _simulate_isi(setup: _Setup, options: ISIOptions, record_nodes, t_start, progress=None) -> Result:
    passes = _Passes(setup, record_nodes, options.moving_masses)
    record = IterationRecord(method="isi", scheme=options.scheme, tolerance=options.tolerance)
    shape = (setup.n_samples, setup.positions.shape[1], 4)
    scheme = _SCHEME_CLASSES[options.scheme](options, shape)
    static = np.ascontiguousarray(setup.static_forces, dtype=float)
    # With moving masses the vehicles' forces and the iterated field differ: the bridge gets the
    # forces without the wheelset inertia of the deck acceleration, which it then carries itself.
    vehicle_forces = np.empty(shape) if options.moving_masses else None

    # Pass 0: the vehicles on a rigid bridge (or the initial guess). The stop test measures the
    # bridge's gain on the input change of every pass, the first from x_0 = 0 on the rigid bridge
    # (B 0 = 0) or from the static loads the initial-guess deck was computed under.
    guess = options.initial_guess
    deck = None  # the rigid bridge
    if isinstance(guess, Result):
        forces_out = _resample_forces(guess, setup)
    else:
        if guess == "static":
            deck = passes.bridge(np.ascontiguousarray(np.broadcast_to(static, shape)), label="ISI initial guess")
        forces_out = np.empty(shape)
        passes.vehicles(deck, forces_out, label="ISI pass 0")
    if options.moving_masses and deck is not None:
        bridge_in = passes.without_deck_inertia(forces_out, deck, np.empty(shape))
    else:
        bridge_in = forces_out  # a rigid deck has no acceleration
    input_change2 = _input_change2(bridge_in, static if deck is not None else None)
    stop = StopTest(options.tolerance, first_step_is_dynamic=deck is not None)
    n_samples = setup.n_samples
    divergence = DivergenceMonitor(options.divergence_passes, static2=n_samples * float(np.sum(static * static)))
    converged = False
    verified_deck = None
    checks: list[str] = []  # the deck checks made, for the record's message
    for k in range(1, options.max_passes + 1):
        if verified_deck is not None:
            deck_new, verified_deck = verified_deck, None  # the verification pass was this pass's bridge pass
        else:
            deck_new = passes.bridge(bridge_in, record=True, label=f"ISI pass {k}")
        target = scheme.output_buffer(bridge_in)
        residual = scheme.residual_buffer()
        # The residual sums of the vehicle pass (subsystems.interface_sums): deck change against the
        # previous pass, and the fixed-point residual (what the vehicles return against what the
        # bridge was given) where the returned forces are the field.
        sweep = {"deck_before": deck}
        if options.moving_masses:
            forces_new = vehicle_forces
            sums = passes.vehicles(deck_new, forces_new, keep=True, label=f"ISI pass {k}", sweep=sweep)
            passes.without_deck_inertia(forces_new, deck_new, target)
            residual2, dynamic2 = _core_isi.force_residual(target, bridge_in, forces_new, static, residual)
        else:
            forces_new = target
            sweep.update(force_input=bridge_in, residual=residual, static_forces=static)
            sums = passes.vehicles(deck_new, forces_new, keep=True, label=f"ISI pass {k}", sweep=sweep)
            residual2, dynamic2 = sums["residual2"], sums["dynamic2"]
        eps_f, eps_d = stop.residuals(residual2, dynamic2, deck_norm2(sums["deck_change2"], setup.half_gauge),
                                      deck_norm2(sums["deck_norm2"], setup.half_gauge), input_change2)
        if residual2 == 0.0:
            record.message = (f"exact fixed point at pass {k}: the wheel forces do not change with the deck motion "
                              "(moving forces), so the next bridge pass would repeat this one")
        deck, forces_out = deck_new, forces_new
        converged = math.isfinite(eps_f) and stop.converged(eps_f, eps_d)
        if converged and options.verify_deck and residual2 > 0.0:
            # The deck residual B r_k, measured: the bridge under the returned forces (the field).
            kept = passes.last_bridge
            verified_deck = passes.bridge(target, record=True, label=f"ISI pass {k}, deck check")
            change2, norm2 = _deck_sums(verified_deck, deck_new)
            eps_d = ratio(deck_norm2(change2, setup.half_gauge), deck_norm2(norm2, setup.half_gauge))
            converged = stop.converged(eps_f, eps_d)
            checks.append(f"pass {k}: {eps_d:.3g}")
            if converged:
                passes.last_bridge, verified_deck = kept, None
                record.message = ("deck residual measured by a bridge pass under the returned forces after "
                                  + ", ".join(checks) + " (one bridge pass more than vehicle passes)")
        record.force_residual.append(eps_f)
        record.deck_residual.append(eps_d)
        record.passes = k
        if progress is not None:
            progress(k, eps_f, eps_d)
        if converged:
            break
        if not (math.isfinite(residual2) and math.isfinite(dynamic2)):
            record.message = f"the iteration produced non-finite histories at pass {k}"
            break
        why = divergence.check(residual2, dynamic2)
        if why is None and eps_f > 1e3:
            why = f"the force residual is {eps_f:.3g} times the dynamic forces"
        if why is not None:
            record.message = _divergence_message(k, why, record, forces_new, static, setup)
            break
        bridge_in, factor = scheme.update(bridge_in, target, residual, residual2)
        input_change2 = scheme.step2
        if verified_deck is not None:
            # go on from the deck check: its input was the returned forces, a plain step (the
            # schemes' secant data are the passes' outputs and residuals, whatever the inputs were)
            if bridge_in is not target:
                np.copyto(bridge_in, target)
            input_change2 = residual2
            factor = 1.0
        record.relaxation.append(factor)
    else:
        record.message = (f"no convergence in {options.max_passes} passes: last force residual "
                          f"{record.force_residual[-1]:.3g}, deck residual {record.deck_residual[-1]:.3g} "
                          f"(tolerance {options.tolerance:g})")
    record.converged = converged
    record.wall_time_vehicles = passes.t_vehicles
    record.wall_time_bridge = passes.t_bridge
    # a row of the scheme's ring buffer would keep the whole ring alive
    forces_final = forces_out.copy() if forces_out.base is not None else forces_out
    result = _assemble(setup, passes, forces_final, deck, record)
    record.wall_time_total = _time.perf_counter() - t_start  # the driver's output assembly included
    if converged:
        _check_contact(result, setup)
    if not converged:
        hint = _non_convergence_hint(options, setup)
        text = (f"ISI did not converge ({record.message}); residuals per pass: "
                + ", ".join(f"{e:.2e}" for e in record.force_residual) + f". {hint}")
        if options.on_failure == "raise":
            raise ConvergenceError(text, history=record)
        warnings.warn(text, TrainbridgeWarning, stacklevel=3)
    return result


def _deck_sums(deck: np.ndarray, before: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per deck channel Σ (deck − before)² and Σ before²: the deck residual is relative to the deck
    the run returns (``before``), as the estimate it checks."""
    return _core_isi.deck_change(np.ascontiguousarray(before, dtype=float), np.ascontiguousarray(deck, dtype=float))


def _non_convergence_hint(options: ISIOptions, setup: _Setup) -> str:
    """What to try, the option that converges where it applies first."""
    tips = []
    if not options.moving_masses and setup.bridge.supports_moving_masses:
        tips.append("ISIOptions(moving_masses=True), which moves the wheelsets' rail-following mass and roll "
                    "inertia to the bridge side: it removes the lagged added mass that stalls or blows up the "
                    "iteration on light decks and on torsionally light (narrow) ones, where the wheelset roll "
                    "inertia is the added mass")
    if options.scheme != "iqn-ils":
        tips.append("scheme='iqn-ils' (the default)")
    tips.append("a smaller relaxation or a static initial guess")
    return "Try " + "; or ".join(tips) + "."


def _input_change2(first_input: np.ndarray, before: np.ndarray | None) -> float:
    """‖x_1 − x_0‖² of the first bridge input: x_0 = 0 on the rigid bridge, the static loads after
    a static initial guess (``before``, per wheelset)."""
    flat = first_input.reshape(first_input.shape[0], -1)
    if before is None:
        return float(np.einsum("ij,ij->", flat, flat))
    change = flat - before.reshape(1, -1)
    return float(np.einsum("ij,ij->", change, change))


def _divergence_message(k: int, why: str, record: IterationRecord, forces: np.ndarray, static: np.ndarray,
                        setup: _Setup) -> str:
    """The divergence report: the pass, why, the residuals so far, and where the force is largest."""
    n, w, c, value = largest_dynamic_force(forces, static)
    channel = ("P_left", "P_right", "H_left", "H_right")[c]
    return (f"the iteration diverges at pass {k}: {why}; relative force residuals "
            + ", ".join(f"{e:.3g}" for e in record.force_residual[-6:])
            + f"; the largest dynamic wheel force is {value / 1e3:.4g} kN ({channel}, static "
            f"{static[w, c] / 1e3:.4g} kN) on {setup.vehicles.describe_wheelset(w)} at t = {setup.time[n]:.4g} s")


def _check_contact(result: Result, setup: _Setup) -> None:
    """A negative wheel load is contact loss, which the linear contact cannot represent: the one
    report of the C++ check (subsystems.check_wheel_loads), on the converged forces."""
    check_wheel_loads(setup.vehicles, result.forces, setup.time)


def _assemble(setup: _Setup, passes: _Passes, forces, deck, record) -> Result:
    bridge_out = passes.last_bridge  # None: no bridge pass ran (its histories None)
    return Result.assemble(setup, forces, deck, record_nodes=passes.record_nodes, vehicles=setup.vehicles.histories(),
                           iteration=record, bridge=setup.bridge.name, train=setup.vehicles.name,
                           node_displacement=getattr(bridge_out, "node_displacement", None),
                           node_acceleration=getattr(bridge_out, "node_acceleration", None),
                           longitudinal_forces=passes.longitudinal)


def _simulate_coupled(setup: _Setup, record_nodes, floor_points, t_start) -> Result:
    try:
        from trainbridge import coupled
    except ImportError as err:  # pragma: no cover - the module ships with the package
        raise InputError(f"method='coupled' is not available: {err}") from None
    return coupled.simulate_coupled(setup, record_nodes, floor_points, t_start)


__all__ = ["ISIOptions", "SCHEMES", "plan_run", "simulate"]
