"""Bridge-deck indices: EN 1990 A2 deck acceleration, deflection, twist, dynamic amplification and
resonance speeds.

The deck is a :class:`trainbridge.deck.DeckDescription`: the one a scenario run stores in
``Result.metadata["bridge_info"]`` (``deck_nodes``, indices into
``Result.record_nodes`` of the track-line nodes in x order, ``record_node_x``,
``record_node_span``, ``spans``, ``frequencies``/``mode_kinds``, ``span_frequencies`` per simply
supported span, ``record_node_track_offsets``, ``track_type``, ``rail_spacing``), read by
``DeckDescription.from_metadata``, or the one given as ``deck=`` (e.g. a bridge subsystem's own).
Without ``deck_nodes`` every record node is taken as a deck node. Node displacements and accelerations are
``(n_samples, n_record, 6)`` in the DOF order ``ux, uy, uz, rx, ry, rz`` with ``uz`` + up
(docs/conventions.md), so the downward deflection is ``−uz``.

References: EN 1990:2002/A1:2005 Annex A2 (A2.4.4.2.1 deck acceleration, A2.4.4.2.2 twist,
A2.4.4.2.3 vertical deformation), EN 1991-2:2003 6.4.4–6.4.6 (dynamic analysis, resonance speeds,
dynamic factors Φ), TB 10621-2014 (Chinese high-speed railway design code).
"""

from __future__ import annotations

import math

import numpy as np

from trainbridge.errors import InputError
from trainbridge.deck import DeckDescription, en1990_cutoff_frequency, member_frequencies
from trainbridge.indices._common import G, deck_acceleration_lowpass, deck_of, spans

#: EN 1990 A2.4.4.2.1(4): peak deck acceleration limits [m/s²] by track type.
EN_DECK_ACCELERATION = {"ballasted": 3.5, "ballastless": 5.0}
#: TB 10621-2014: peak deck acceleration limits [m/s²] by track type (0.35 g, 0.50 g).
TB_DECK_ACCELERATION = {"ballasted": 0.35 * G, "ballastless": 0.50 * G}
#: EN 1990 A2.4.4.2.3: maximum vertical deflection L/600 (under LM71 × Φ; see deflection_limit).
EN_DEFLECTION_RATIO = 600.0


# ---------------------------------------------------------------------- deck nodes
def deck_node_columns(result, deck: DeckDescription | None = None) -> np.ndarray:
    """Column indices into the record nodes of the deck (track-line) nodes, in the order of the
    deck description (x order for a description read from the metadata)."""
    return deck_of(result, deck).columns(result.record_nodes)


def _recorded(result, deck: DeckDescription) -> np.ndarray:
    """Indices into ``deck.nodes`` of the recorded deck nodes, in the order of deck_node_columns."""
    return deck.recorded(result.record_nodes)


def _require(result, name: str, what: str) -> np.ndarray:
    """The record-node history ``name`` of ``result`` as floats; InputError when the results file
    did not keep the deck histories or no bridge node was recorded."""
    missing = getattr(result, "missing_history", None)
    reason = missing("deck") if missing is not None else None
    if reason is not None:
        raise InputError(f"{what}: {reason}")
    array = getattr(result, name, None)
    if array is None or np.size(array) == 0:
        raise InputError(f"{what}: the result has no recorded bridge nodes (none were recorded; the scenario "
                         f"key [output] record = \"deck\" records the deck nodes)")
    return np.asarray(array, dtype=float)


def track_type(result, deck: DeckDescription | None = None) -> str:
    """The deck's track type (``"ballasted"`` when the description does not say)."""
    return deck_of(result, deck).track_type or "ballasted"


# ---------------------------------------------------------------------- acceleration
def deck_acceleration_cutoff(result, deck: DeckDescription | None = None) -> float:
    """The EN 1990 A2.4.4.2.1 cut-off [Hz] of :func:`en1990_cutoff_frequency` for the deck's
    frequencies and mode kinds (InputError if they are not known)."""
    d = deck_of(result, deck)
    if not d.frequencies:
        raise InputError("deck acceleration: give cutoff= or store bridge_info.frequencies in the result metadata "
                         "(EN 1990 A2.4.4.2.1 limit max(30 Hz, 1.5 f1, f3))")
    return en1990_cutoff_frequency(d.frequencies, d.mode_kinds)


def deck_acceleration_cutoffs(result, deck: DeckDescription | None = None) -> np.ndarray:
    """The EN 1990 A2.4.4.2.1 cut-off [Hz] per deck node (the columns of :func:`deck_node_columns`).

    The rule max(30 Hz, 1.5 f1, f3) is that of the member: for a chain of simply supported spans
    each span is one, so a node on a span with its own vertical frequencies (``span_frequencies``,
    at least three) gets that span's cut-off; the other nodes (and every node of a deck without
    per-span frequencies: old files, continuous girders, model files) get
    :func:`deck_acceleration_cutoff`.
    """
    d = deck_of(result, deck)
    index = _recorded(result, d)
    out = np.full(index.size, math.nan)
    if d.span_frequencies is not None and d.node_span is not None:
        for j, k in enumerate(index):
            key = d.node_span[k]
            if 0 <= key < len(d.span_frequencies) and member_frequencies(d.span_frequencies[key]).size >= 3:
                out[j] = en1990_cutoff_frequency(member_frequencies(d.span_frequencies[key]))
    if np.isnan(out).any():
        out[np.isnan(out)] = deck_acceleration_cutoff(result, d)
    return out


def deck_acceleration(result, cutoff: float | None = None, deck: DeckDescription | None = None) -> np.ndarray:
    """Vertical deck acceleration [m/s²] at the deck nodes, ``(n_samples, n_deck)``, low-pass
    filtered to the EN 1990 A2.4.4.2.1 frequency limit.

    ``cutoff`` [Hz] defaults to the cut-off of each node's member (:func:`deck_acceleration_cutoffs`:
    a simply supported span's own max(30 Hz, 1.5 f1, f3) from metadata ``span_frequencies``, else
    :func:`en1990_cutoff_frequency` of the metadata frequencies and mode kinds). The EN rule keeps the modes up to
    that frequency; a direct FE integration contains all modes, so the record is filtered by
    :func:`trainbridge.indices._common.deck_acceleration_lowpass`: a Chebyshev type II low-pass
    whose pass-band edge is the cut-off, run forward and backward (zero phase, so that the peak is
    not shifted or reduced by phase distortion). Every frequency up to the cut-off passes at full
    amplitude within 0.1 % (the mode at the cut-off too: f3 on a short span), those from 1.5 ×
    the cut-off at most at 1e-3 (-60 dB); between the two is the transition band
    (docs/conventions.md, "Deck-acceleration filter").
    Without frequencies in the metadata and no ``cutoff``, an InputError says so.

    Where: at the track centre, the vertical acceleration ``üz + e·r̈x`` of the deck at the
    eccentricity e (+ left, metadata ``record_node_track_offsets``) of the track line through the
    node (a roll rx lifts a point at +y by ``y·rx``, docs/conventions.md): the ballast whose stability
    EN 1990 A2.4.4.2.1 protects lies there, and on an eccentric track the torsional part is not
    small (3 × 32 m example: 0.83 against 0.53 m/s² at the box axis). With several track lines
    through a node, at each instant the one with the larger magnitude (the response is linear in
    e, so the extreme tracks bound the others). Results without the key (older files): the beam
    axis (e = 0).
    """
    acc = _require(result, "node_acceleration", "deck_acceleration")
    d = deck_of(result, deck)
    cols = deck_node_columns(result, d)
    cutoffs = np.full(cols.size, float(cutoff)) if cutoff is not None else deck_acceleration_cutoffs(result, d)
    vertical = np.empty((acc.shape[0], cols.size))
    roll = np.empty((acc.shape[0], cols.size))
    for value in np.unique(cutoffs):
        same = cutoffs == value
        vertical[:, same] = deck_acceleration_lowpass(acc[:, cols[same], 2], result.dt, float(value), axis=0)
        roll[:, same] = deck_acceleration_lowpass(acc[:, cols[same], 3], result.dt, float(value), axis=0)
    if d.track_offsets is None:
        return vertical
    offsets = [d.track_offsets[k] for k in _recorded(result, d)]
    low = np.array([min(row, default=0.0) for row in offsets])
    high = np.array([max(row, default=0.0) for row in offsets])
    at_low, at_high = vertical + low * roll, vertical + high * roll
    return np.where(np.abs(at_high) >= np.abs(at_low), at_high, at_low)


def deck_acceleration_limit(result, code: str = "EN", deck: DeckDescription | None = None) -> float:
    """Peak deck acceleration limit [m/s²] for the result's track type (metadata ``track_type``,
    default ballasted): EN 1990 A2.4.4.2.1 3.5 (ballasted) / 5.0 (direct fastened);
    TB 10621-2014 0.35 g / 0.50 g."""
    table = {"EN": EN_DECK_ACCELERATION, "TB10621": TB_DECK_ACCELERATION}.get(code)
    if table is None:
        raise InputError(f"code: expected 'EN' or 'TB10621', got {code!r}")
    return table[track_type(result, deck)]


# ---------------------------------------------------------------------- deflection
def deck_displacement(result, deck: DeckDescription | None = None) -> np.ndarray:
    """Downward deck displacement [m] (``−uz``) at the deck nodes, ``(n_samples, n_deck)``."""
    disp = _require(result, "node_displacement", "deck_displacement")
    return -disp[:, deck_node_columns(result, deck), 2]


def deflection_limit(span_length: float, code: str = "EN") -> float:
    """Deflection limit [m] of a span of length L [m].

    EN 1990 A2.4.4.2.3: L/600 — defined for the **static** deflection under LM71 (× Φ, × α); in
    a dynamic check of a real train this limit is applied to the peak dynamic deflection of that
    train, a quantity of another kind (a real train usually loads far less than LM71·Φ), so a
    pass here is not the EN verification, and the EN check needs the LM71 case.
    TB 10621-2014 (as summarised, low confidence): L/1600 for L <= 40 m, L/1900 for
    40 < L <= 80 m, L/1500 beyond (simply supported girders, 350 km/h; defined under the static
    ZK live load with its dynamic factor).
    """
    if not (span_length > 0):
        raise InputError(f"deflection_limit: span length must be > 0 m, got {span_length!r}")
    if code == "EN":
        return span_length / EN_DEFLECTION_RATIO
    if code == "TB10621":
        ratio = 1600.0 if span_length <= 40.0 else (1900.0 if span_length <= 80.0 else 1500.0)
        return span_length / ratio
    raise InputError(f"code: expected 'EN' or 'TB10621', got {code!r}")


def span_groups(result, deck: DeckDescription | None = None) -> dict[int, np.ndarray]:
    """Deck node columns (into the record nodes) per span index, from the deck nodes' spans.

    With the spans known, deck nodes outside every span (span -1, e.g. on an approach) are left
    out; when the spans or the nodes' span indices are unknown, or no deck node lies on a span,
    every deck node forms one group with key -1.
    """
    d = deck_of(result, deck)
    cols = deck_node_columns(result, d)
    bounds = d.spans or ()
    groups: dict[int, list[int]] = {}
    if d.node_span is not None and bounds:
        for col, k in zip(cols, _recorded(result, d)):
            key = d.node_span[k]
            if key >= len(bounds):
                raise InputError(f"result metadata: record_node_span has span {key} but bridge_info.spans has "
                                 f"{len(bounds)}")
            if key >= 0:
                groups.setdefault(key, []).append(int(col))
    if not groups:
        groups = {-1: [int(c) for c in cols]}
    return {key: np.asarray(groups[key], dtype=int) for key in sorted(groups)}


def span_deflections(result, deck: DeckDescription | None = None) -> list[dict]:
    """Peak downward deflection per span: a list of ``{"span", "length", "deflection", "node",
    "time"}`` (``node``: the record node, ``time`` [s]) over the deck nodes of each span
    (metadata ``record_node_span``); one entry for the whole deck when spans are unknown
    (``span`` -1, ``length`` NaN)."""
    disp = _require(result, "node_displacement", "deck_displacement")
    d = deck_of(result, deck)
    bounds = spans(result, d)
    out = []
    for key, cols in span_groups(result, d).items():
        sub = -disp[:, cols, 2]
        k, m = np.unravel_index(int(np.argmax(sub)), sub.shape)
        length = bounds[key][1] - bounds[key][0] if key >= 0 else math.nan
        out.append({"span": key, "length": length, "deflection": float(sub[k, m]),
                    "node": int(result.record_nodes[cols[m]]), "time": float(result.time[k])})
    return out


# ---------------------------------------------------------------------- twist
def twist_limit(speed: float) -> float:
    """EN 1990 A2.4.4.2.2 deck twist limit [m per 3 m] for the line speed ``speed`` [m/s]:
    4.5 mm for V <= 120 km/h, 3.0 mm for 120 < V <= 200 km/h, 1.5 mm above."""
    kmh = 3.6 * float(speed)
    if kmh <= 120.0 + 1e-9:
        return 4.5e-3
    if kmh <= 200.0 + 1e-9:
        return 3.0e-3
    return 1.5e-3


def highest_train_speed(result) -> float:
    """The highest speed [m/s] a train of ``result`` runs at, the speed whose class sets the twist
    limit when no line speed is given (EN 1990 A2.4.4.2.2 (1): the limit tightens with the speed,
    so the fastest train governs): the largest of the run's ``speed`` (train 1's), its speed
    history (:attr:`~trainbridge.results.Result.speeds`: a train that changes speed) and, for a run
    of several trains (``metadata["trains"]``), each train's ``highest_speed`` (its largest speed
    over the run) or constant ``speed``. Values that are not finite numbers are left out (a crafted
    file: the run's speed remains)."""
    candidates = [float(result.speed)]
    try:
        history = np.asarray(result.speeds, dtype=float)
    except (TypeError, ValueError):  # a speed history a crafted file made unreadable
        history = np.empty(0)
    candidates.extend(np.abs(history[np.isfinite(history)]).tolist())
    metadata = result.metadata if isinstance(result.metadata, dict) else {}
    trains = metadata.get("trains")
    for train in trains if isinstance(trains, list) else ():
        for key in ("highest_speed", "speed"):
            value = train.get(key) if isinstance(train, dict) else None
            if isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value):
                candidates.append(abs(float(value)))
    return max(candidates)


def deck_twist(result, base: float = 3.0, rail_spacing: float | None = None,
               deck: DeckDescription | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Deck twist over ``base`` = 3 m [m]: ``t(x) = s (θ(x + base) − θ(x))``, the change of the
    deck's cross-level over the base, with θ the deck roll (node ``rx``) and s the rail spacing
    (``rail_spacing`` or metadata ``rail_spacing``, default 1.435 m). Returns
    ``(twist (n_samples, m), x_start (m,))``.

    θ is interpolated linearly between deck nodes, which is exact for the beam elements (their
    torsion shape functions are linear). t is then piecewise linear in x, so its extremes over
    the deck lie where x or x + base is a node: those are the evaluation points ``x_start``
    (kept where both ends are on the deck). At a joint between simply supported spans (two
    nodes at one x) the roll of either may be taken; they agree when both ends are fork-supported
    (roll fixed), as in ``Bridge.girder``. EN 1990 A2.4.4.2.2 defines t under LM71 (× Φ, × α,
    with centrifugal forces); here it is the twist of the dynamic response to the real train,
    deck only (no track-geometry twist), so it complements but does not replace the EN check.
    """
    if not (base > 0):
        raise InputError(f"deck_twist: base must be > 0 m, got {base!r}")
    disp = _require(result, "node_displacement", "deck_twist")
    d = deck_of(result, deck)
    if d.coordinates is None:
        raise InputError("deck_twist: the result metadata has no bridge_info.record_node_x (deck node positions)")
    given = rail_spacing if rail_spacing is not None else d.rail_spacing
    s = float(given) if given is not None else 1.435
    if not (s > 0):
        raise InputError(f"deck_twist: rail spacing must be > 0 m, got {s!r}")
    cols = deck_node_columns(result, d)
    x = d.x[_recorded(result, d)]
    order = np.argsort(x, kind="stable")
    x, theta = x[order], disp[:, cols[order], 3]
    lo, hi = x[0], x[-1]
    if hi - lo < base:
        raise InputError(f"deck_twist: the recorded deck ({hi - lo:g} m) is shorter than the base {base:g} m")
    starts = np.unique(np.concatenate([x, x - base]))
    starts = starts[(starts >= lo - 1e-9) & (starts + base <= hi + 1e-9)]
    return s * (_interpolate(theta, x, starts + base) - _interpolate(theta, x, starts)), starts


def _interpolate(values: np.ndarray, x: np.ndarray, at: np.ndarray) -> np.ndarray:
    """``np.interp(at, x, row)`` for every row of ``values`` (n_samples, n_nodes) at once: each
    point ``at[j]`` lies in the node interval [x[i], x[i+1]] found once for all samples, and every
    sample's value there is ``(1 - w) v[i] + w v[i+1]`` (a matrix of two non-zeros per row, applied
    by two gathers). ``x`` ascending; at a joint (two nodes at one x) the later node's value is
    taken, as np.interp does; points outside [x[0], x[-1]] take the end values."""
    at = np.clip(at, x[0], x[-1])
    left = np.clip(np.searchsorted(x, at, side="right") - 1, 0, x.size - 2)
    width = x[left + 1] - x[left]
    weight = np.divide(at - x[left], width, out=np.zeros_like(at), where=width > 0)
    return values[:, left] * (1.0 - weight) + values[:, left + 1] * weight


# ---------------------------------------------------------------------- dynamic amplification
def dynamic_amplification(result, deck: DeckDescription | None = None) -> list[dict]:
    """Dynamic amplification per span: max dynamic / max static downward deflection over the deck
    nodes of the span, with the static deflection from ``Result.static_node_displacement`` (the
    quasi-static pass of the same wheel loads at the same positions, Bridge.run_static_loads).

    Returns ``{"span", "amplification", "dynamic", "static"}`` per span (one entry, span -1, when
    spans are unknown). This is the ratio 1 + φ of EN 1991-2 6.4.6.5 for the real train; an
    amplification above Φ2/Φ3 (:func:`phi_dynamic_factor`) means the dynamic analysis governs.
    """
    dyn = _require(result, "node_displacement", "dynamic_amplification")
    static = getattr(result, "static_node_displacement", None)
    if static is None:
        why = ((getattr(result, "metadata", None) or {}).get("static_pass") or "").strip()  # e.g. an external bridge
        raise InputError("dynamic_amplification: the result has no static_node_displacement (quasi-static pass)"
                         + (f": {why}" if why else ""))
    static = np.asarray(static, dtype=float)
    if static.shape != dyn.shape:
        raise InputError(f"dynamic_amplification: static_node_displacement {static.shape} and node_displacement "
                         f"{dyn.shape} differ")
    out = []
    for key, cols in span_groups(result, deck).items():
        w_dyn = float(np.max(-dyn[:, cols, 2]))
        w_static = float(np.max(-static[:, cols, 2]))
        if w_static <= 0:
            raise InputError(f"dynamic_amplification: span {key + 1}: the static pass has no downward deflection")
        out.append({"span": key, "amplification": w_dyn / w_static, "dynamic": w_dyn, "static": w_static})
    return out


def phi_dynamic_factor(determinant_length: float, track: str = "well maintained") -> float:
    """EN 1991-2 6.4.5.2 dynamic factor Φ for a determinant length L_Φ [m]:
    Φ2 = 1.44/(√L_Φ − 0.2) + 0.82 in [1.00, 1.67] (carefully maintained track) or
    Φ3 = 2.16/(√L_Φ − 0.2) + 0.73 in [1.00, 2.00] (standard maintenance)."""
    if not (determinant_length > 0.04):
        raise InputError(f"phi_dynamic_factor: determinant length must be > 0.04 m, got {determinant_length!r}")
    root = math.sqrt(determinant_length) - 0.2
    if track == "well maintained":
        return float(min(max(1.44 / root + 0.82, 1.0), 1.67))
    if track == "standard":
        return float(min(max(2.16 / root + 0.73, 1.0), 2.0))
    raise InputError(f"phi_dynamic_factor: track must be 'well maintained' or 'standard', got {track!r}")


def resonance_speeds(f0: float, length: float, n: int = 4) -> list[float]:
    """Resonance speeds ``v_i = f0 · length / i`` [m/s], i = 1 … n (EN 1991-2 6.4.4: excitation of
    a mode of frequency f0 [Hz] by regularly spaced axle groups at spacing ``length`` [m], e.g. the
    coach length D)."""
    if not (f0 > 0 and length > 0):
        raise InputError(f"resonance_speeds: f0 and length must be > 0, got f0={f0!r}, length={length!r}")
    if not (isinstance(n, (int, np.integer)) and n >= 1):
        raise InputError(f"resonance_speeds: n must be a positive integer, got {n!r}")
    return [float(f0) * float(length) / i for i in range(1, int(n) + 1)]


__all__ = ["EN_DECK_ACCELERATION", "EN_DEFLECTION_RATIO", "TB_DECK_ACCELERATION", "deck_acceleration",
           "deck_acceleration_cutoff", "deck_acceleration_cutoffs", "deck_acceleration_limit", "deck_displacement",
           "deck_node_columns",
           "deck_twist", "deflection_limit", "dynamic_amplification", "en1990_cutoff_frequency", "highest_train_speed",
           "member_frequencies",
           "phi_dynamic_factor", "resonance_speeds", "span_deflections", "span_groups", "track_type", "twist_limit"]
