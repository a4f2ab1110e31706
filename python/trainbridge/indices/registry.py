"""The index registry: one object per index, read by every place that shows or checks it.

Each :class:`Index` holds its name (the check row, the peak, the envelope variable), the quantity
it is, its SI unit (and the unit a person reads it in), what it is evaluated on, the standard's
text and default limit per code, the name of its limit in ``[checks.limits]`` / ``--limit``, and
how it is evaluated (:meth:`Index.evaluate`, giving the value, the limit that applies there and
where it occurs). :func:`trainbridge.indices.check_result`, :func:`trainbridge.indices.peaks`,
the sweep envelope and the check of a sweep all go through it, so a value, a limit or a name
cannot differ between them.

Numbering in the texts follows ``docs/conventions.md`` (counts from 1: "span 1", "wheelset 1",
"vehicle 1"); bridge node numbers are the model's own node numbers, as the user gives them in
``record_nodes``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import numpy as np

from trainbridge.errors import InputError
from trainbridge.indices import comfort, deck, safety
from trainbridge.indices import load_effects as load_effect_indices
from trainbridge.indices._common import nanmax_where, wheelset_window

CODES = ("EN", "TB10621")

#: What a person is told to give when a result lacks floor accelerations.
FLOOR_POINTS_HINT = ("give floor points: [output] floor_points in the scenario, or "
                     "trainbridge.simulate(..., floor_points=[[x, y], ...]) in Python")
#: ... and when it lacks the deck description (spans, node positions, frequencies).
DECK_HINT = ("run it from a scenario, or with trainbridge.simulate, which store the deck description "
             "(result.metadata['bridge_info'])")

MOVING_FORCES_REASON = ("the train runs as moving forces: its wheel loads are the static loads and it has no car "
                        "body, so running safety and comfort are not assessed by this run")


@dataclass(frozen=True)
class Evaluation:
    """An index evaluated on one result: ``value`` [SI], the ``limit`` [SI] that applies where the
    value occurs (NaN where no limit applies), and ``where`` (text for people). ``limit_base``:
    for limits that scale with their parameter (Prud'homme α), the limit at parameter 1. ``x``
    [m, track abscissa] and ``time`` [s]: where and when ``value`` itself occurs, which for an
    index whose limit depends on the place is the governing place (the span of the largest L/n
    utilisation, the wheelset of the largest Prud'homme utilisation), not that of the largest
    value elsewhere; NaN where it has no place or time (an rms over the crossing, a ratio of
    peaks). The sweep's ``<index>_x`` / ``<index>_time`` are these."""

    value: float
    limit: float
    where: str
    limit_base: float = math.nan
    x: float = math.nan
    time: float = math.nan


@dataclass(frozen=True)
class Index:
    """One index. ``defaults[code]`` is the default of its limit parameter under that code (None:
    computed from the result, e.g. by track type or span length); a code absent from ``defaults``
    does not check the index unless a limit is given. ``limit_name`` is the parameter's name in
    ``[checks.limits]`` and ``--limit`` (None: not overridable); ``limit_unit`` its unit and
    ``limit_meaning`` what the number is, ``limit_text`` the description of the ``[checks.limits]``
    key (docs/scenario.md is made from it). ``needs``: ``"vehicle"`` (not applicable to moving
    forces), ``"car_body"`` (not applicable to vehicle models without a car body: sprung masses,
    single wheelsets), ``"lateral"`` (not applicable to planar vehicle models). ``strict``: passes only when
    value < limit (contact loss at dP/P = 1). ``aliases``: former names, still accepted.
    ``display``: (unit, factor) of the check table (values stay SI in the API and JSON).
    ``reference_limit(result, parameter, ctx)``: the limit from the metadata and static loads
    alone (:meth:`limit_for`), for limits that are not the parameter itself."""

    name: str
    quantity: str
    unit: str
    evaluated_on: str
    standards: Mapping[str, str]
    defaults: Mapping[str, float | None]
    evaluator: Callable[..., Evaluation] = field(repr=False, compare=False)
    limit_name: str | None = None
    limit_unit: str = "-"
    limit_meaning: str = "limit"
    limit_text: str = ""
    needs: frozenset = frozenset()
    strict: bool = False
    aliases: tuple[str, ...] = ()
    display: tuple[str, float] | None = None
    reference_limit: Callable[..., float] | None = field(default=None, repr=False, compare=False)
    #: ``resolves(result)``: the highest frequency [Hz] the index reads from the histories (the
    #: deck acceleration's low-pass cut-off); the result's time step must resolve it with
    #: :data:`STEPS_PER_PERIOD` steps per period, else the index is not evaluated (None: no requirement)
    resolves: Callable[..., float] | None = field(default=None, repr=False, compare=False)
    #: for an index whose limit can differ between the cases of a sweep (the governing span or
    #: wheelset, the twist class of the highest train speed): ``case_limits(stored, speeds, own, asked)`` gives the
    #: per-case limits [SI] under the asked check settings ``asked`` (code, limits, line speed of
    #: checks.run_settings) from the limits the cases stored under their own ``own``, or None for
    #: the reference limit of every case; None here: one limit for the whole sweep
    case_limits: Callable[..., np.ndarray | None] | None = field(default=None, repr=False, compare=False)
    #: what its limit needs when a sweep's results cannot give it (the check of a sweep says so)
    limit_needs: str = ""
    #: informative: its row compares the value with the limit and says which governs, but never
    #: fails a check (the EN 1991-2 6.4.6.5(3) comparison of the dynamic factor with Phi)
    advisory: bool = False

    def resolution_problem(self, result) -> str | None:
        """Why ``result``'s time step cannot resolve what this index reads, naming the step it
        needs (None: it can, or the index has no requirement)."""
        if self.resolves is None:
            return None
        time = np.asarray(getattr(result, "time", ()), dtype=float)
        if time.size < 2:
            return None
        dt = float(np.max(np.diff(time)))
        frequency = float(self.resolves(result))
        if not (math.isfinite(frequency) and frequency > 0 and math.isfinite(dt)):
            return None
        needed = 1.0 / (STEPS_PER_PERIOD * frequency)
        if dt <= needed * (1 + 1e-9):
            return None
        return (f"the time step {dt * 1e3:.3g} ms cannot resolve the {frequency:.3g} Hz it is filtered to: "
                f"{self.name} needs dt <= {needed * 1e3:.3g} ms ({STEPS_PER_PERIOD} steps per period of the "
                f"cut-off, 1 / ({STEPS_PER_PERIOD} x {frequency:.3g} Hz)); run it again with that step")

    def standard(self, code: str, processing: str = "raw") -> str:
        text = self.standards.get(code) or self.standards.get("EN") or next(iter(self.standards.values()), "")
        if processing == "EN14363":
            text = text.replace("unfiltered", "EN 14363 processing (20 Hz, 2 m mean)")
        return text

    def evaluate(self, result, code: str = "EN", parameter: float | None = None, *, line_speed: float | None = None,
                 processing: str = "raw") -> Evaluation:
        """Evaluate on ``result``; ``parameter`` the limit parameter (None: the code's default,
        or computed from the result). InputError when the result lacks what it needs."""
        if parameter is None:
            parameter = self.defaults.get(code)
        problem = self.resolution_problem(result)
        if problem is not None:  # a value the step cannot resolve is not a value: not evaluated
            raise InputError(problem)
        ctx = {"code": code, "line_speed": line_speed, "processing": processing,
               "has_limit": self.checked_by(code, self._override(parameter))}
        return self.evaluator(result, parameter, ctx)

    def limit_for(self, result, code: str = "EN", parameter: float | None = None, *,
                  line_speed: float | None = None) -> float:
        """The limit from ``result``'s metadata and static loads alone, without its histories (the
        reference of a sweep): the code's number, or the lowest over the places it depends on (the
        spans' L/n, the wheelsets' Prud'homme limits; each case's own limit at its governing place
        is :meth:`evaluate`'s). NaN where the code sets none or the result lacks what it needs."""
        if parameter is None:
            parameter = self.defaults.get(code)
        if not self.checked_by(code, self._override(parameter)):
            return math.nan
        if self.reference_limit is None:
            return math.nan if parameter is None else float(parameter)
        try:
            return float(self.reference_limit(result, parameter, {"code": code, "line_speed": line_speed}))
        except InputError:
            return math.nan

    def _override(self, parameter: float | None) -> dict[str, float]:
        """The limit set that gives ``parameter`` to this index (empty: none given, or the index
        has no overridable limit, whose checking then follows its code alone)."""
        return {} if parameter is None or self.limit_name is None else {self.limit_name: parameter}

    def checked_by(self, code: str, limits: Mapping[str, Any] | None = None) -> bool:
        """True when the limit set of ``code`` with the overrides ``limits`` checks this index."""
        return code in self.defaults or bool(self.limit_name and limits and self.limit_name in limits)

    def applicable(self, result) -> str | None:
        """None when ``result``'s model can produce this index, else the reason it cannot."""
        if "vehicle" in self.needs and is_moving_force_run(result):
            return MOVING_FORCES_REASON
        if "car_body" in self.needs:
            bodiless = vehicles_without_car_body(result)
            if bodiless:
                return (f"no vehicle model has a car body ({', '.join(bodiless)}), so there are no car-body "
                        "accelerations to assess")
        if "load_effects" in self.needs and getattr(result, "load_effects", None) is None:
            return load_effect_indices.NO_LOAD_EFFECTS
        if "lateral" in self.needs:
            planar = planar_vehicles(result)
            if planar:
                return (f"the vehicle models are planar ({', '.join(planar)}: no lateral DOF), so they produce "
                        "no lateral wheel force or car-body motion")
        return None


def is_moving_force_run(result) -> bool:
    """True when every vehicle of ``result`` is a set of moving forces (no vehicle DOF)."""
    vehicles = getattr(result, "vehicles", None) or []
    return bool(vehicles) and all(len(v.dof_labels) == 0 for v in vehicles)


def _lateral(labels) -> bool:
    return any(str(label).rsplit(".", 1)[-1] in ("Y", "rail_Y") for label in labels)


def vehicles_without_car_body(result) -> list[str]:
    """Names of the vehicles when **no** vehicle of ``result`` has a car body (no ``car_body.*``
    DOF and no floor accelerations: sprung masses, single wheelsets, moving forces), else []."""
    vehicles = getattr(result, "vehicles", None) or []
    if not vehicles or any(any(str(label).startswith("car_body.") for label in v.dof_labels)
                           or v.floor_accelerations is not None for v in vehicles):
        return []
    return list(dict.fromkeys(str(v.name) for v in vehicles))


def planar_vehicles(result) -> list[str]:
    """Names of the vehicles when **every** vehicle of ``result`` is a planar model (no lateral
    DOF ``*.Y`` and no lateral wheel force in the run), else []. Moving forces count as planar."""
    vehicles = getattr(result, "vehicles", None) or []
    if not vehicles or any(_lateral(v.dof_labels) for v in vehicles):
        return []
    forces = getattr(result, "forces", None)
    forces = np.asarray(forces, dtype=float) if forces is not None else np.zeros((0, 0, 4))
    if forces.ndim == 3 and forces.size and np.any(forces[:, :, 2:4] != 0.0):  # lateral forces under other labels
        return []
    names = []
    for v in vehicles:
        if v.name not in names:
            names.append(str(v.name))
    return names


# ---------------------------------------------------------------------- where, in words
def _node_text(result, column: int) -> str:
    node = int(result.record_nodes[column])
    x = _record_x(result, column)
    return f"node {node}" + (f" (x={x:.2f} m)" if math.isfinite(x) else "")


def _record_x(result, column: int) -> float:
    info = (getattr(result, "metadata", None) or {}).get("bridge_info") or {}
    xs: Any = info.get("record_node_x")
    try:
        return float(xs[column])
    except (TypeError, IndexError, ValueError):
        return math.nan


def wheel_text(result, index, wheel_axis: bool = True) -> str:
    """'wheelset 3 (vehicle 1) left wheel, t=…, x=…' for a peak at ``index`` (sample, wheelset[,
    wheel]); numbers count from 1 (docs/conventions.md)."""
    k, w = index[0], index[1]
    side = f" {'left' if index[2] == 0 else 'right'} wheel" if wheel_axis and len(index) > 2 else ""
    x = float(result.wheelset_position[k, w])
    _, window = wheelset_window(result)
    who = f"wheelset {w + 1} (vehicle {int(result.wheelset_vehicle[w]) + 1}){side}"
    several = _train_of_wheelset(result, int(w), int(index[2]) if wheel_axis and len(index) > 2 else None)
    return f"{several or who}, t={result.time[k]:.3f} s, x={x:.2f} m; {window}"


def _train_of_wheelset(result, w: int, wheel: int | None) -> str | None:
    """'wheelset 2 (vehicle 1) right wheel of train 2 ('ICE 3', track line 2)' for a run of several
    trains (docs/meeting.md): the wheelset and vehicle counted within their train, the wheel on the
    train's own side (a train in -X has its left wheel on the bridge's right rail); None otherwise."""
    meta: Any = getattr(result, "metadata", None) or {}
    trains, of_wheelset, of_vehicle = meta.get("trains"), meta.get("wheelset_train"), meta.get("vehicle_train")
    try:
        t = int(of_wheelset[w])
        run = trains[t]
        first_w = list(of_wheelset).index(t)
        first_v = list(of_vehicle).index(t)
        direction = int(run.get("direction", 1))
        line = int(run.get("track_line", 0))
        name = str(run.get("name", ""))
    except (TypeError, IndexError, ValueError, KeyError, AttributeError):
        return None
    side = ""
    if wheel is not None:
        own = wheel if direction > 0 else 1 - wheel
        side = f" {'left' if own == 0 else 'right'} wheel"
    return (f"wheelset {w - first_w + 1} (vehicle {int(result.wheelset_vehicle[w]) - first_v + 1}){side} of train "
            f"{t + 1} ({name!r}, track line {line + 1})")


def _peak(values, what: str):
    value, idx = nanmax_where(values)
    if idx is None:
        raise InputError(f"{what}: no finite value to check")
    return value, idx


def _line_speed(result, line_speed) -> tuple[float, str]:
    """The speed of the twist limit's class: the line speed, else the highest speed a train of the
    run reaches (:func:`~trainbridge.indices.deck.highest_train_speed`: meeting trains, a train
    that changes speed), which is the run speed for one train at constant speed."""
    if line_speed is not None:
        return float(line_speed), f"line speed {3.6 * float(line_speed):g} km/h"
    highest = deck.highest_train_speed(result)
    if highest > float(result.speed):
        return highest, f"highest train speed {3.6 * highest:g} km/h (no line speed given)"
    return float(result.speed), f"run speed {3.6 * result.speed:g} km/h (no line speed given)"


def _deck_needs(err: InputError) -> InputError:
    """The deck functions' messages name metadata keys; say what the user can do."""
    text = str(err)
    if "bridge_info" in text or "record_node" in text:
        return InputError(f"{text.split(':')[0]}: the result does not describe the deck (its spans, node positions "
                          f"and frequencies); {DECK_HINT}")
    return err


# ---------------------------------------------------------------------- evaluators
#: steps per period of the highest frequency an index reads (the deck acceleration's cut-off):
#: sampled at 10 points per period a sine's peak is missed by at most 1 - cos(pi / 10) = 4.9 %,
#: and the average-acceleration Newmark period error (pi^2 / 12) (dt / T)^2 is 0.8 %; at fewer
#: steps the peak is neither resolved nor bounded (0.455 m/s2 at dt = 0.1 s where 1 ms gives 0.233
#: on a 7.3 Hz bridge)
STEPS_PER_PERIOD = 10


def _deck_acceleration_cutoff(result) -> float:
    """The highest low-pass cut-off over the deck nodes [Hz] (NaN when the result lacks the deck)."""
    try:
        return float(np.nanmax(deck.deck_acceleration_cutoffs(result)))
    except (InputError, ValueError):
        return math.nan


def _deck_acceleration(result, limit, ctx) -> Evaluation:
    try:
        acc = np.abs(deck.deck_acceleration(result))
        cutoff_all = deck.deck_acceleration_cutoffs(result)
    except InputError as err:
        raise _deck_needs(err) from None
    value, (k, j) = _peak(acc, "deck acceleration")
    if limit is None:
        limit = deck.deck_acceleration_limit(result, ctx["code"])
    column = int(deck.deck_node_columns(result)[j])
    return Evaluation(value, float(limit), f"{_node_text(result, column)}, t={result.time[k]:.3f} s; low-pass "
                                           f"{cutoff_all[j]:.3g} Hz (max(30 Hz, 1.5 f1, f3)); track "
                                           f"{deck.track_type(result)}", x=_record_x(result, column),
                      time=float(result.time[k]))


def _deck_displacement(result, ratio, ctx) -> Evaluation:
    try:
        entries = deck.span_deflections(result)
    except InputError as err:
        raise _deck_needs(err) from None
    known = [e for e in entries if e["span"] >= 0]
    if not known:  # the value without a limit: the spans are unknown
        top = max(entries, key=lambda e: e["deflection"])
        if ctx["has_limit"]:
            raise InputError("deck_displacement: its limit L/n needs the span lengths, which the result does not "
                             f"give; {DECK_HINT}")
        column = list(result.record_nodes).index(top["node"])
        return Evaluation(top["deflection"], math.nan, f"{_node_text(result, column)}, t={top['time']:.3f} s",
                          x=_record_x(result, column), time=top["time"])
    best: tuple[float, dict, float] | None = None
    for entry in known:
        length = entry["length"]
        limit = length / ratio if ratio is not None else deck.deflection_limit(length, ctx["code"])
        util = entry["deflection"] / limit
        if best is None or util > best[0]:
            best = (util, entry, limit)
    assert best is not None  # known is not empty
    _, entry, limit = best
    column = list(result.record_nodes).index(entry["node"])
    return Evaluation(entry["deflection"], limit,
                      f"span {entry['span'] + 1} (L={entry['length']:g} m, limit L/{entry['length'] / limit:.0f}), "
                      f"{_node_text(result, column)}, t={entry['time']:.3f} s", limit_base=entry["length"],
                      x=_record_x(result, column), time=entry["time"])


def _deck_twist(result, limit, ctx) -> Evaluation:
    try:
        twist, starts = deck.deck_twist(result)
    except InputError as err:
        raise _deck_needs(err) from None
    value, (k, j) = _peak(np.abs(twist), "deck twist")
    speed, speed_text = _line_speed(result, ctx["line_speed"])
    if limit is None:
        limit = deck.twist_limit(speed) if ctx["has_limit"] else math.nan
    return Evaluation(value, float(limit),
                      f"x={starts[j]:.2f}..{starts[j] + 3.0:.2f} m, t={result.time[k]:.3f} s; {speed_text}",
                      x=float(starts[j]), time=float(result.time[k]))


def _dynamic_amplification(result, limit, ctx) -> Evaluation:
    entries = deck.dynamic_amplification(result)
    top = max(entries, key=lambda e: e["amplification"])
    span = f"span {top['span'] + 1}" if top["span"] >= 0 else "whole deck"
    spans = deck.spans(result)
    middle = 0.5 * sum(spans[top["span"]]) if 0 <= top["span"] < len(spans) else math.nan  # a ratio of peaks
    return Evaluation(top["amplification"], math.nan if limit is None else float(limit),
                      f"{span}: dynamic {top['dynamic'] * 1e3:.4g} mm / static {top['static'] * 1e3:.4g} mm", x=middle)


def _safety_options(ctx, sliding: bool = False) -> dict:
    """Keyword options of the safety indices for the processing; ``sliding`` for the indices
    EN 14363 takes as 2 m means (Y/Q and ΣY)."""
    if ctx["processing"] != "EN14363":
        return {}
    opts = {"lowpass": safety.EN14363_CUTOFF}
    if sliding:
        opts["sliding_mean_length"] = safety.EN14363_SLIDING_LENGTH
    return opts


def _derailment(result, limit, ctx) -> Evaluation:
    values = safety.derailment_factor(result, **_safety_options(ctx, sliding=True))
    value, idx = _peak(values, "derailment_factor (no wheelset inside the evaluation window)")
    return Evaluation(value, math.nan if limit is None else float(limit), wheel_text(result, idx), **_at(result, idx))


def _unloading(result, limit, ctx) -> Evaluation:
    values = safety.wheel_unloading(result, **_safety_options(ctx))
    value, idx = _peak(values, "wheel_unloading (no wheelset inside the evaluation window)")
    return Evaluation(value, math.nan if limit is None else float(limit), wheel_text(result, idx), **_at(result, idx))


def _contact(result, limit, ctx) -> Evaluation:
    # unfiltered whatever the processing: a lift-off is a lift-off; dP/P = 1 is P = 0
    value, idx = _peak(safety.wheel_unloading(result), "contact_loss (no wheelset inside the evaluation window)")
    return Evaluation(value, 1.0, wheel_text(result, idx), **_at(result, idx))


def _lateral_force(result, alpha, ctx) -> Evaluation:
    opts = _safety_options(ctx, sliding=True)
    alpha = 1.0 if alpha is None else float(alpha)
    util = safety.prudhomme_utilisation(result, alpha=alpha, **opts)
    _, idx = _peak(util, "wheelset_lateral_force (no wheelset inside the evaluation window)")
    h = safety.wheelset_lateral_force(result, **opts)
    base = float(safety.wheelset_lateral_limit(result, 1.0)[idx[1]])
    where = wheel_text(result, idx, wheel_axis=False) + f"; alpha={alpha:g}"
    return Evaluation(abs(float(h[idx])), alpha * base, where, limit_base=base, **_at(result, idx))


def _prudhomme_utilisation(result, limit, ctx) -> Evaluation:
    util = safety.prudhomme_utilisation(result, **_safety_options(ctx, sliding=True))
    value, idx = _peak(util, "prudhomme_utilisation (no wheelset inside the evaluation window)")
    return Evaluation(value, math.nan, wheel_text(result, idx, wheel_axis=False) + "; alpha=1", **_at(result, idx))


def _at(result, idx) -> dict:
    """x [m] and time [s] of a wheel or wheelset peak at ``idx`` (sample, wheelset[, wheel])."""
    k, w = idx[0], idx[1]
    return {"x": float(result.wheelset_position[k, w]), "time": float(result.time[k])}


def _vehicle_peak(result, per_vehicle: list) -> tuple[float, str, dict]:
    """Largest |value| over vehicles and floor points of per-vehicle arrays ((n_samples, k) or (k,)),
    where it is in words, and its place (x of the vehicle's first wheelset) and time."""
    best, where = -math.inf, ""
    place: dict[str, float] = {}
    for v, arr in enumerate(per_vehicle):
        if arr is None:
            continue
        a = np.abs(arr)
        value, idx = nanmax_where(a)
        if idx is None or not value > best:
            continue
        best = value
        vh = result.vehicles[v]
        point = idx[-1]
        xy = vh.floor_points[point] if vh.floor_points is not None else (math.nan, math.nan)
        when = f", t={result.time[idx[0]]:.3f} s" if a.ndim == 2 else ""
        where = f"vehicle {v + 1} ({vh.name}), floor point {point + 1} (x={xy[0]:g}, y={xy[1]:g} m){when}"
        place = {}
        first = np.flatnonzero(np.asarray(result.wheelset_vehicle) == v)
        if a.ndim == 2 and first.size:
            place = {"x": float(result.wheelset_position[idx[0], first[0]]), "time": float(result.time[idx[0]])}
    if best == -math.inf:
        raise InputError(f"no vehicle has floor accelerations; {FLOOR_POINTS_HINT}")
    return best, where, place


def _comfort(name, direction, func) -> Callable:
    def run(result, limit, ctx) -> Evaluation:
        value, where, place = _vehicle_peak(result, func(result, direction))
        if name == "car_body_acceleration_vertical":
            where += f"; EN 1990 level: {comfort.en1990_comfort_level(value)}"
        elif name.startswith("sperling"):
            where += f"; grade {comfort.sperling_grade(value)}"
        return Evaluation(value, math.nan if limit is None else float(limit), where, **place)
    return run


# ---------------------------------------------------------------------- limits without the histories
def _deck_acceleration_limit(result, parameter, ctx) -> float:
    return float(parameter) if parameter is not None else deck.deck_acceleration_limit(result, ctx["code"])


def _deflection_limit(result, ratio, ctx) -> float:
    lengths = [b - a for a, b in deck.spans(result)]
    if not lengths:
        return math.nan
    return min(length / ratio if ratio is not None else deck.deflection_limit(length, ctx["code"])
               for length in lengths)


def _twist_limit(result, parameter, ctx) -> float:
    if parameter is not None:
        return float(parameter)
    return deck.twist_limit(_line_speed(result, ctx["line_speed"])[0])


def _prudhomme_limit(result, alpha, ctx) -> float:
    base = safety.wheelset_lateral_limit(result, 1.0)
    return (1.0 if alpha is None else float(alpha)) * float(np.min(base)) if base.size else math.nan


# ---------------------------------------------------------------------- limits per case of a sweep
def _reference_case_limits(stored, speeds, own, asked) -> None:
    """The deflection: every case takes the reference limit (the spans are the sweep's)."""
    return None


def _twist_case_limits(stored, speeds, own, asked) -> np.ndarray:
    """The twist limit of the line speed, or the one given, else of each case's speed class: that
    of the highest speed a train of the case reaches (another train of a meeting, a train that
    changes speed), which the limit the case stored encodes when its own settings gave neither a
    line speed nor a limit (the class depends on the speed only); the case's speed otherwise."""
    if "deck_twist" not in asked["limits"]:
        return np.full(len(stored), math.nan)
    value, line = asked["limits"]["deck_twist"], asked["line_speed"]
    if value is not None:
        return np.full(len(stored), float(value))
    if line is not None:
        return np.full(len(stored), deck.twist_limit(line))
    own_class = own["line_speed"] is None and own["limits"].get("deck_twist") is None
    return np.array([limit if own_class and math.isfinite(limit) else deck.twist_limit(v)
                     for limit, v in zip(stored, speeds)])


def _prudhomme_case_limits(stored, speeds, own, asked) -> np.ndarray | None:
    """Each case's Prud'homme limit (its governing wheelset's) scaled to the asked alpha."""
    if not (np.isfinite(stored).all() and own["limits"].get("prudhomme_alpha")):
        return None
    new = asked["limits"].get("prudhomme_alpha")
    if new is None:
        return np.full(len(stored), math.nan)
    return stored * float(new) / float(own["limits"]["prudhomme_alpha"])


# ---------------------------------------------------------------------- the registry
def _dynamic_enhancement(component: str) -> Callable:
    def evaluate(result, limit, ctx) -> Evaluation:
        value, where, x = load_effect_indices.enhancement(result, component)
        return Evaluation(value, math.nan if limit is None else float(limit), where, x=x)
    return evaluate


def _dynamic_factor(result, limit, ctx) -> Evaluation:
    row = load_effect_indices.governing(result)
    name = row["Phi_name"]
    limit = row["Phi"] if limit is None else float(limit)
    verdict = ("the dynamic analysis governs" if row["factor"] > limit else f"{name} x LM71 governs")
    where = (f"{row['section']}, {row['component'].replace('_', ' ')}: phi'_dyn {row['phi_dyn']:.4f} + "
             f"phi''/2 {row['phi_second'] / 2:.4f} (L_phi {row['length']:g} m, n0 {row['n0']:.3g} Hz); "
             f"{name} {row['Phi']:.4f}: {verdict}")
    return Evaluation(row["factor"], limit, where, limit_base=row["Phi"])


def _dynamic_factor_limit(result, parameter, ctx) -> float:
    return float(parameter) if parameter is not None else load_effect_indices.phi_limit(result)


_LOADS = frozenset({"load_effects"})
_VEH = frozenset({"vehicle"})
_LAT = frozenset({"vehicle", "lateral"})
_BODY = frozenset({"vehicle", "car_body"})
_BODY_LAT = frozenset({"vehicle", "car_body", "lateral"})

INDICES: tuple[Index, ...] = (
    Index("deck_acceleration", "peak deck vertical acceleration", "m/s2", "deck nodes, at the track centre",
          {"EN": "EN 1990 A2.4.4.2.1 (3.5 ballasted / 5 direct fastened), modes up to f_c = max(30 Hz, 1.5 f1, f3): "
                "zero-phase Chebyshev II low-pass, pass band 0..f_c within 0.1 %, stop band from 1.5 f_c at -60 dB",
           "TB10621": "TB 10621-2014 (0.35 g ballasted / 0.50 g ballastless), modes up to f_c = max(30 Hz, 1.5 f1, "
                      "f3): zero-phase Chebyshev II low-pass, pass band 0..f_c within 0.1 %, stop band from 1.5 f_c at "
                      "-60 dB"},
          {"EN": None, "TB10621": None}, _deck_acceleration, limit_name="deck_acceleration", limit_unit="m/s2",
          limit_meaning="limit [m/s2]", limit_text="peak deck vertical acceleration limit (m/s^2)",
          reference_limit=_deck_acceleration_limit, resolves=_deck_acceleration_cutoff),
    Index("deck_displacement", "peak deck deflection", "m", "deck nodes, per span",
          {"EN": "EN 1990 A2.4.4.2.3 L/600 (defined under LM71; here the real train, dynamic)",
           "TB10621": "TB 10621-2014 L/1600-L/1900 (defined statically; here dynamic)"},
          {"EN": deck.EN_DEFLECTION_RATIO, "TB10621": None}, _deck_displacement, limit_name="deck_deflection_ratio",
          limit_meaning="n of the limit L/n", limit_text="n of the limit L/n", aliases=("deck_deflection",),
          display=("mm", 1e3),
          reference_limit=_deflection_limit, case_limits=_reference_case_limits,
          limit_needs="its limit L/n needs the span lengths, which the results lack"),
    Index("deck_twist", "deck twist over 3 m", "m", "deck nodes, over a 3 m base",
          {"EN": "EN 1990 A2.4.4.2.2 (defined under LM71; here the real train, dynamic)"},
          {"EN": None}, _deck_twist, limit_name="deck_twist", limit_unit="m", limit_meaning="limit [m per 3 m]",
          limit_text="twist limit over 3 m (m)",
          display=("mm", 1e3), reference_limit=_twist_limit, case_limits=_twist_case_limits,
          limit_needs="its limit depends on the line speed (EN 1990 A2.4.4.2.2): give [checks] line_speed_kmh in "
                      "the scenario"),
    Index("dynamic_amplification", "dynamic amplification", "-", "deck nodes, per span",
          {"EN": "EN 1991-2 6.4.6.5 (max dynamic / max static deflection)"}, {}, _dynamic_amplification,
          limit_name="dynamic_amplification", limit_meaning="limit, e.g. EN 1991-2 Phi_2",
          limit_text="dynamic / static deflection limit (e.g. EN 1991-2 Phi_2)"),
    Index("derailment_factor", "derailment factor Q/P = Y/Q", "-", "wheels, on the bridge",
          {"EN": "EN 14363 Y/Q (R >= 250 m); unfiltered", "TB10621": "TB 10621-2014 Q/P; unfiltered"},
          {"EN": 0.8, "TB10621": 0.8}, _derailment, limit_name="derailment_factor", limit_text="Q/P = Y/Q limit",
          needs=_LAT),
    Index("wheel_unloading", "wheel unloading dP/P", "-", "wheels, on the bridge",
          {"EN": "EN 14363 dQ/Q0; unfiltered", "TB10621": "TB 10621-2014 dP/P; unfiltered"},
          {"EN": 0.6, "TB10621": 0.6}, _unloading, limit_name="wheel_unloading", limit_text="dP/P limit", needs=_VEH),
    Index("wheelset_lateral_force", "wheelset lateral force H", "N", "wheelsets, on the bridge",
          {"EN": "Prud'homme / EN 14363 (SumY)lim = alpha (10 kN + P0/3); unfiltered",
           "TB10621": "TB 10621-2014 (Prud'homme 10 kN + P0/3); unfiltered"},
          {"EN": 1.0, "TB10621": 1.0}, _lateral_force, limit_name="prudhomme_alpha",
          limit_meaning="alpha of alpha (10 kN + P0/3)",
          limit_text="alpha of alpha (10 kN + P0/3)", needs=_LAT, reference_limit=_prudhomme_limit,
          case_limits=_prudhomme_case_limits),
    Index("contact_loss", "wheel unloading at contact loss dP/P", "-", "wheels, on the bridge",
          {"EN": "wheel load P > 0 (dP/P < 1); unfiltered always"}, {"EN": 1.0, "TB10621": 1.0}, _contact,
          needs=_VEH, strict=True),
    Index("car_body_acceleration_vertical", "car-body vertical acceleration", "m/s2", "car-body floor points",
          {"EN": "EN 1990 A2.4.4.3 b_v (1.0 very good / 1.3 good / 2.0 acceptable)",
           "TB10621": "TB 10621-2014 car-body vertical 1.3 m/s2"}, {"EN": 1.0, "TB10621": 1.3},
          _comfort("car_body_acceleration_vertical", "vertical", comfort.car_body_acceleration),
          limit_name="car_body_acceleration_vertical", limit_unit="m/s2", limit_meaning="limit [m/s2]", needs=_BODY,
          limit_text="car-body vertical acceleration limit (m/s^2)"),
    Index("car_body_acceleration_lateral", "car-body lateral acceleration", "m/s2", "car-body floor points",
          {"TB10621": "TB 10621-2014 car-body lateral 1.0 m/s2"}, {"TB10621": 1.0},
          _comfort("car_body_acceleration_lateral", "lateral", comfort.car_body_acceleration),
          limit_name="car_body_acceleration_lateral", limit_unit="m/s2", limit_meaning="limit [m/s2]", needs=_BODY_LAT,
          limit_text="car-body lateral acceleration limit (m/s^2)"),
    Index("sperling_vertical", "Sperling index Wz, vertical", "-", "car-body floor points",
          {"TB10621": "GB 5599-85 Sperling (2.5 excellent / 2.75 good / 3.0 acceptable)"}, {"TB10621": 2.75},
          _comfort("sperling_vertical", "vertical", comfort.sperling), limit_name="sperling_vertical", needs=_BODY,
          limit_text="Sperling index Wz limit, vertical"),
    Index("sperling_lateral", "Sperling index Wz, lateral", "-", "car-body floor points",
          {"TB10621": "GB 5599-85 Sperling (2.5 excellent / 2.75 good / 3.0 acceptable)"}, {"TB10621": 2.75},
          _comfort("sperling_lateral", "lateral", comfort.sperling), limit_name="sperling_lateral", needs=_BODY_LAT,
          limit_text="Sperling index Wz limit, lateral"),
    Index("iso2631_vertical", "ISO 2631-1 Wk weighted rms, vertical", "m/s2", "car-body floor points",
          {"EN": "ISO 2631-1 Wk weighted rms"}, {}, _comfort("iso2631_vertical", "vertical", comfort.iso2631_rms),
          limit_name="iso2631_vertical", limit_unit="m/s2", limit_meaning="limit [m/s2]", needs=_BODY,
          limit_text="ISO 2631-1 Wk weighted rms limit, vertical (m/s^2)"),
    Index("iso2631_lateral", "ISO 2631-1 Wd weighted rms, lateral", "m/s2", "car-body floor points",
          {"EN": "ISO 2631-1 Wd weighted rms"}, {}, _comfort("iso2631_lateral", "lateral", comfort.iso2631_rms),
          limit_name="iso2631_lateral", limit_unit="m/s2", limit_meaning="limit [m/s2]", needs=_BODY_LAT,
          limit_text="ISO 2631-1 Wd weighted rms limit, lateral (m/s^2)"),
    Index("prudhomme_utilisation", "Prud'homme utilisation abs(H) / (10 kN + P0/3)", "-", "wheelsets, on the bridge",
          {"EN": "|H| / (alpha (10 kN + P0/3)), alpha = 1; reported, checked as wheelset_lateral_force"}, {},
          _prudhomme_utilisation, needs=_LAT),
    *(Index(f"dynamic_enhancement_{c}", f"dynamic enhancement phi'_dyn of the {c.replace('_', ' ')}", "-",
            "load-effect sections and supports",
            {"EN": "EN 1991-2 6.4.6.5(3): max |dynamic| / max |static| - 1, static = the same train quasi-statically"},
            {}, _dynamic_enhancement(c), needs=_LOADS) for c in ("bending_moment", "shear_force", "torsional_moment")),
    Index("dynamic_factor", "dynamic factor 1 + phi'_dyn + phi''/2 of the load effects", "-",
          "load-effect sections and supports",
          {"EN": "EN 1991-2 6.4.6.5(3) against Phi2 (6.4.5.2, carefully maintained track; Phi3: track_maintenance = "
                 "standard), phi'' of Annex C; above Phi the dynamic analysis governs"},
          {"EN": None}, _dynamic_factor, limit_name="dynamic_factor", limit_meaning="limit (default Phi of L_phi)",
          limit_text="limit of 1 + phi'_dyn + phi''/2 of the load effects (default: EN 1991-2 Phi2 / Phi3)",
          needs=_LOADS, reference_limit=_dynamic_factor_limit, advisory=True),
)

#: name -> Index, the aliases included.
BY_NAME: dict[str, Index] = {i.name: i for i in INDICES}
BY_NAME.update({alias: i for i in INDICES for alias in i.aliases})
#: limit name -> Index.
BY_LIMIT: dict[str, Index] = {i.limit_name: i for i in INDICES if i.limit_name}


def index(name: str) -> Index:
    """The index called ``name`` (or one of its former names)."""
    try:
        return BY_NAME[name]
    except KeyError:
        raise InputError(f"unknown index {name!r}; expected one of {[i.name for i in INDICES]}") from None


def limit_dimension(idx: Index) -> dict[str, int]:
    """The physical dimension of ``idx``'s limit parameter (trainbridge.scenario.units form: an
    acceleration, a length, or dimensionless), from its ``limit_unit``."""
    from trainbridge.scenario.units import ACCELERATION, DIMENSIONLESS, LENGTH

    return {"m/s2": ACCELERATION, "m": LENGTH}.get(idx.limit_unit, DIMENSIONLESS)


def parse_limit(name: str, value) -> float:
    """A limit override given as a number (SI) or a string with a unit like the scenario takes
    (``"3.5 m/s2"``, ``"1.5 mm"``, ``"600"``), checked to be positive; InputError naming the
    limit, the expected unit and the valid names."""
    idx = BY_LIMIT.get(name)
    if idx is None:
        raise InputError(f"checks limits: unknown limit {name!r}; valid names are {sorted(BY_LIMIT)}")
    if isinstance(value, str):
        import re

        from trainbridge.scenario.units import parse_quantity

        dimension = limit_dimension(idx)
        text = re.sub(r"([A-Za-z])([23])\b", r"\1^\2", value.strip())  # m/s2 -> m/s^2, as people write it
        try:
            value = parse_quantity(text, dimension)
        except ValueError as err:
            raise InputError(f"checks limits: {name}: {err} ({idx.limit_meaning})") from None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
        raise InputError(f"checks limits: {name}: expected a positive number ({idx.limit_meaning}), got {value!r}")
    return float(value)


def parse_limit_option(item: str) -> tuple[str, float]:
    """``NAME=VALUE`` of a ``--limit`` option: the limit name and its SI value, the value a number
    in SI or with a unit (``deck_acceleration=3.5m/s2``, ``deck_twist=1.5mm``); InputError naming
    the option otherwise."""
    name, sep, value = str(item).partition("=")
    if not sep or not name.strip() or not value.strip():
        raise InputError(f"--limit {item!r}: expected NAME=VALUE, e.g. deck_acceleration=3.5m/s2 (names: "
                         f"{', '.join(sorted(BY_LIMIT))})")
    text = value.strip()
    try:
        number: float | str = float(text)
    except ValueError:
        number = text
    try:
        return name.strip(), parse_limit(name.strip(), number)
    except InputError as err:
        raise InputError(f"--limit {item!r}: {str(err).removeprefix('checks limits: ')}") from None


__all__ = ["BY_LIMIT", "BY_NAME", "CODES", "DECK_HINT", "Evaluation", "FLOOR_POINTS_HINT", "INDICES", "Index",
           "MOVING_FORCES_REASON", "index", "is_moving_force_run", "limit_dimension", "parse_limit",
           "parse_limit_option",
           "vehicles_without_car_body", "planar_vehicles", "wheel_text"]
