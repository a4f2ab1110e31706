"""Moving-force sweeps of a linear bridge by modal superposition at the physical limit.

:func:`moving_force_sweep` gives, for every train of a sweep at every speed, the deck peaks that
:func:`trainbridge.indices.peaks` gives for a moving-force run of the time-stepping path
(``trainbridge.simulate`` with the train as moving forces): ``deck_displacement``,
``deck_acceleration``, ``deck_twist`` and ``dynamic_amplification``, each with where
(``<name>_x`` [m]) and when (``<name>_time`` [s]) it occurs, from one call of the C++ kernel
(``_core.bridge.moving_force_cases``) for all axles, trains and speeds.

How it computes the same quantities:

- **Modes**: those of the bridge (our own :class:`~trainbridge.Bridge`: its FE modes, each with
  the damping ratio its Rayleigh damping gives it, so that the modal and the FE path solve the
  same classically damped equations; a :class:`~trainbridge.ModalBridge`: its modes), by default
  every mode up to :data:`CUT_OFF_MARGIN` × the EN 1990 A2.4.4.2.1 cut-off max(30 Hz, 1.5 f1, f3)
  of the deck-acceleration check (:func:`trainbridge.indices.deck.deck_acceleration_cutoffs`, the
  check's own definition, per span for a chain of simply supported spans; the largest of them
  here): the check's filter stops the modes above 1.5 × the cut-off, but their quasi-static
  response to the passing loads lies below it and reaches the filtered record of the
  time-stepping path (:data:`CUT_OFF_MARGIN` for the measurement). Modes the loads
  cannot excite (no motion of the loaded deck channels along the track line: lateral and
  torsional modes of a centred track under vertical loads) are left out: their response is zero.
- **Time**: every mode by the exact discrete propagator for a load piecewise linear in time
  between the samples (Nigam & Jennings 1969; Chopra, Dynamics of Structures, section 5.2), on the
  time grid of :func:`trainbridge.plan_run` (same approach, tail, ``dt`` default
  :func:`trainbridge.subsystems.default_time_step`): no period error, so ``dt`` only sets where the
  load and the peaks are sampled.
- **Load**: each axle's wheel forces (the train's static wheel loads, as the moving-force
  vehicle gives them) on the deck channels, times the mode's deck motion at the contact as the FE
  path interpolates it (``interpolate_contact``: Hermite or linear rule of the track line), so the
  kernel and the FE path see the same load.
- **Deck acceleration**: as :func:`trainbridge.indices.deck.deck_acceleration`: vertical
  acceleration at the track centre of the deck nodes, ``üz + e·r̈x`` at the extreme track
  eccentricities, low-pass filtered at each node's cut-off by the check's zero-phase filter
  (:func:`trainbridge.indices._common.deck_acceleration_lowpass`: Chebyshev II, pass band up to
  the cut-off within 0.1 %, -60 dB from 1.5 × it; docs/conventions.md). The kernel applies that
  filter (the same second-order sections of
  :func:`~trainbridge.indices._common.deck_filter_design`, initial conditions and padding, in
  C++) to the **modal** accelerations: the filter is linear and time-invariant
  in its action on a record, so filtering the modal records and combining them at the nodes is
  exactly filtering the node records.
- **Deck displacement** and **twist**: :func:`~trainbridge.indices.deck.deck_displacement` and
  :func:`~trainbridge.indices.deck.deck_twist` evaluated on the mode shapes (both are linear in
  the node displacements), giving read-out rows applied to the modal coordinates, plus, for our
  own FE bridge, the quasi-static response of the modes left out (the mode-acceleration method:
  the static read-out of the current loads by the FE stiffness minus its part in the modes kept),
  without which a twist read on the torsional modes below the cut-off misses 6 % (the static
  twist converges like 1/n² in the modes).
- **Dynamic amplification**: per span, the largest dynamic over the largest static downward
  deflection (:func:`~trainbridge.indices.deck.dynamic_amplification`); the static one by
  :meth:`trainbridge.Bridge.run_static_loads` (the quasi-static pass of the FE path) on a grid of
  train positions as fine as the finest of the sweep's samples, once per train (the static
  response does not depend on speed). NaN for imported modes (no static model).

Histories of one crossing (node records of deflection and filtered acceleration):
:func:`moving_force_history`.

Measured against the FE path (tests/modal/test_moving_force_kernel.py, bench/README.md): peaks
within 0.4 % on centred tracks, at resonance too. One known gap: on an eccentric track at
resonance the filtered acceleration read 1.4 % low (2 × 20 m, track 1.5 m off the axis,
324 km/h; 1.3 % with the modes up to 3 × the cut-off): the torsional modes above the cut-off
margin answer each axle passing a point almost statically, with accelerations below the cut-off
that the check's filter does not remove. Against the EN definition (the modes up to the cut-off,
tests/indices/test_acceleration_filter.py) the kernel with those modes only is exact to 2e-5.

Units SI, axes and signs as in ``docs/conventions.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Callable, Mapping

import numpy as np

from trainbridge.errors import InputError

#: Modes are kept up to this multiple of the EN 1990 A2 cut-off. The check's filter
#: (:func:`trainbridge.indices._common.deck_acceleration_lowpass`) stops a mode's resonant
#: response from 1.5 × the cut-off, but a mode above it still follows the passing loads
#: quasi-statically, below the cut-off, and that part reaches the filtered record of the
#: time-stepping path. Measured against the FE path (HSLM-A1, the kernel's peaks over the FE's,
#: same mesh; tests/indices/test_acceleration_filter.py, tests/modal/test_moving_force_kernel.py):
#: modes up to 1, 1.5, 2, 3 × the cut-off read the filtered acceleration on a 15 m span
#: (f1 = 4 Hz, 160 km/h) -0.56, -0.56, -0.12, -0.25 %; on 2 × 20 m spans (f1 = 5 Hz, 180 km/h)
#: -0.35 % up to 2, -0.06 % at 3; with the track 1.5 m off the axis (300 km/h) the twist -1.04 %
#: with the modes up to the cut-off, +0.02 % up to 1.5 and 2. Modes up to 2 × the cut-off: as
#: close as 3 × on these cases with fewer modes. The modes up to the cut-off alone are the EN
#: definition itself (the kernel with them equals the modal closed form to 2e-5, filtered the
#: same way); the displacement and the twist add the static response of the modes left out.
CUT_OFF_MARGIN = 2.0
#: A mode is left out when its motion on the loaded deck channels along the track is below this
#: fraction of the largest mode's: a mode that cannot be loaded has zero response.
UNLOADED_MODE = 1e-9

PEAK_NAMES = ("deck_acceleration", "deck_displacement", "deck_twist", "dynamic_amplification")
UNITS = {"deck_acceleration": "m/s^2", "deck_displacement": "m", "deck_twist": "m", "dynamic_amplification": "1"}


# ---------------------------------------------------------------------------------- the bridge
@dataclass
class _Modal:
    """What the kernel needs of the bridge: the model carrying the track lines, the modes, the deck
    description, and our own FE bridge for the static pass (None for imported modes)."""

    model: object
    frequencies: np.ndarray
    shapes: np.ndarray  # (n_free, m)
    damping: np.ndarray
    deck: object
    static_bridge: object | None
    half_gauge: float
    name: str


def _bridge_modes(bridge, n_modes, deck, track_line: int) -> tuple[_Modal, float, np.ndarray]:
    """The bridge's modes up to the cut-off (or ``n_modes``), its deck, the largest cut-off and the
    per-node cut-offs."""
    from trainbridge.bridge import Bridge, rayleigh_modal_damping
    from trainbridge.modal_bridge import ModalBridge

    if isinstance(bridge, ModalBridge) and bridge.table is None:
        own, n_modes = bridge.bridge, (bridge.n_modes if n_modes is None else n_modes)
    elif isinstance(bridge, (Bridge, ModalBridge)):
        own = bridge if isinstance(bridge, Bridge) else None
    else:
        raise InputError(f"moving_force_sweep: bridge: expected a trainbridge.Bridge or a trainbridge.ModalBridge, got "
                         f"{type(bridge).__name__}")
    if n_modes is not None and (isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer))
                                or n_modes < 1):
        raise InputError(f"moving_force_sweep: n_modes: expected a positive integer or None, got {n_modes!r}")
    if own is not None:
        if deck is None:
            deck = own.deck_description()
        n_lines = len(own.track_lines)
    else:
        if deck is None:
            deck = bridge.deck()
        if deck is None:
            raise InputError(f"moving_force_sweep: the modal bridge {bridge.name!r} has no deck description: give "
                             f"spans= to ModalBridge.from_modes/from_file, or deck=")
        n_lines = bridge.n_track_lines
    if isinstance(track_line, bool) or not (isinstance(track_line, (int, np.integer)) and 0 <= track_line < n_lines):
        raise InputError(f"moving_force_sweep: track_line: expected an index in [0, {n_lines}), got {track_line!r}")
    cutoffs = _node_cutoffs(deck)
    cutoff = float(np.max(cutoffs))
    highest = CUT_OFF_MARGIN * cutoff
    if own is not None:
        count = n_modes if n_modes is not None else _modes_below(own, highest)
        modes = own.modes(int(count))
        frequencies = np.asarray(modes.frequencies, dtype=float)
        modal = _Modal(own.model, frequencies, np.asarray(modes.shapes, dtype=float),
                       rayleigh_modal_damping(own, frequencies), deck, own,
                       float(own.track_lines[track_line].half_gauge),
                       own.name or "bridge")
    else:
        frequencies = np.asarray(bridge.frequencies, dtype=float)
        keep = np.argsort(frequencies, kind="stable")
        if n_modes is None:
            keep = keep[frequencies[keep] <= highest * (1 + 1e-12)]
        else:
            if n_modes > frequencies.size:
                raise InputError(f"moving_force_sweep: n_modes: expected at most {frequencies.size} (the table's "
                                 f"modes), got {n_modes}")
            keep = keep[:n_modes]
        modal = _Modal(bridge.geometry.model, frequencies[keep], np.asarray(bridge._shapes)[:, keep],
                       np.asarray(bridge.damping_ratios, dtype=float)[keep], deck, None,
                       float(bridge.half_gauge(track_line)), bridge.name)
    if modal.frequencies.size == 0:
        raise InputError(f"moving_force_sweep: no mode of {modal.name!r} lies below {highest:.4g} Hz "
                         f"({CUT_OFF_MARGIN:g} x the EN 1990 A2 cut-off {cutoff:.4g} Hz)")
    if np.any(modal.frequencies <= 0):
        raise InputError(f"moving_force_sweep: the modes of {modal.name!r} include a rigid-body mode (frequency "
                         f"{modal.frequencies.min():.3g} Hz): a moving-force response needs a supported structure")
    if np.any((modal.damping < 0) | (modal.damping >= 1)):
        k = int(np.argmax((modal.damping < 0) | (modal.damping >= 1)))
        raise InputError(f"moving_force_sweep: mode {k + 1} ({modal.frequencies[k]:.4g} Hz) has damping ratio "
                         f"{modal.damping[k]:.4g}; the exact propagator takes ratios in [0, 1)")
    return modal, cutoff, cutoffs


def _deck_view(deck, node_displacement=None):
    """A stand-in for a result recording every deck node, so that the index functions of
    :mod:`trainbridge.indices.deck` read this deck (their one definition of each quantity)."""
    return SimpleNamespace(record_nodes=list(deck.nodes), node_displacement=node_displacement, metadata=None,
                           static_node_displacement=None)


def _node_cutoffs(deck) -> np.ndarray:
    from trainbridge.indices.deck import deck_acceleration_cutoffs

    return deck_acceleration_cutoffs(_deck_view(deck), deck)


def _modes_below(bridge, cutoff: float) -> int:
    """How many of the bridge's lowest modes lie at or below ``cutoff`` [Hz] (computed in growing
    batches)."""
    n_free = bridge.model.n_free
    count = min(24, n_free - 1)
    while True:
        f = bridge.frequencies(count)
        if f[-1] > cutoff or count >= n_free - 1:
            return max(1, int(np.sum(f <= cutoff * (1 + 1e-12))))
        count = min(2 * count, n_free - 1)


def _node_shapes(modal: _Modal, nodes) -> np.ndarray:
    """(m, n_nodes, 6) mode shapes at ``nodes`` (ux..rz; zero where a DOF is fixed)."""
    dof_map = np.asarray(modal.model.dof_map)
    free = dof_map[6 * np.asarray(nodes, dtype=int)[:, None] + np.arange(6)]  # (n, 6)
    out = np.zeros((modal.shapes.shape[1], free.shape[0], 6))
    held = free >= 0
    out[:, held] = modal.shapes[free[held], :].T
    return out


# ---------------------------------------------------------------------------------- read-out rows
def _readout(modal: _Modal, cutoffs: np.ndarray, dt: float, rail_spacing):
    """The kernel's read-out rows (on the modal coordinates) of the deck indices, and where each
    row is: displacement rows and their span groups, acceleration rows with their filter, twist
    rows, and the filters (sos, zi, padlen) for this ``dt``."""
    from trainbridge.indices.deck import deck_displacement, deck_twist, span_groups

    deck = modal.deck
    shapes6 = _node_shapes(modal, deck.nodes)  # (m, n_deck, 6): the modes as "samples"
    view = _deck_view(deck, shapes6)
    x = np.asarray(deck.x, dtype=float) if deck.coordinates is not None else np.full(len(deck.nodes), math.nan)
    disp_rows = np.ascontiguousarray(deck_displacement(view, deck).T)  # (n_deck, m)
    groups = span_groups(view, deck)
    group_of = np.full(len(deck.nodes), -1, dtype=int)
    span_keys = []
    for g, (key, cols) in enumerate(groups.items()):
        group_of[cols] = g
        span_keys.append(key)
    off = group_of < 0  # deck nodes outside every span: their own group (in the deflection, not in the ratio)
    n_groups = len(span_keys) + int(off.any())
    group_of[off] = n_groups - 1
    # acceleration: üz + e r̈x at the extreme eccentricities of the track lines through each node
    vertical, roll = shapes6[:, :, 2].T, shapes6[:, :, 3].T
    if deck.track_offsets is None:
        low = high = np.zeros(len(deck.nodes))
    else:
        low = np.array([min(row, default=0.0) for row in deck.track_offsets])
        high = np.array([max(row, default=0.0) for row in deck.track_offsets])
    values = np.unique(cutoffs)
    filters = [_filter(float(c), dt) for c in values]
    filter_of = np.searchsorted(values, cutoffs)
    acc_rows = [vertical + low[:, None] * roll]
    acc_node = [np.arange(len(deck.nodes))]
    acc_filter = [filter_of]
    if np.any(high != low):
        acc_rows.append(vertical + high[:, None] * roll)
        acc_node.append(np.arange(len(deck.nodes)))
        acc_filter.append(filter_of)
    try:
        twist, starts = deck_twist(view, rail_spacing=rail_spacing, deck=deck)
        twist_rows = np.ascontiguousarray(twist.T)
    except InputError:  # no coordinates, or a deck shorter than the base: not applicable
        twist_rows, starts = np.zeros((0, shapes6.shape[0])), np.zeros(0)
    # Entries 1e-12 below the largest deflection entry are rounding of the eigen solution (the roll
    # of a bending mode): zero, so that a twist the loads cannot cause reads as exactly 0.
    floor = 1e-12 * np.max(np.abs(disp_rows), initial=0.0)
    acceleration = np.concatenate(acc_rows)
    for array in (disp_rows, acceleration, twist_rows):
        array[np.abs(array) < floor] = 0.0
    return SimpleNamespace(
        displacement=disp_rows, group=group_of, n_groups=n_groups, span_keys=span_keys, x=x,
        acceleration=np.ascontiguousarray(acceleration), acceleration_node=np.concatenate(acc_node),
        acceleration_filter=np.concatenate(acc_filter), filters=filters, twist=twist_rows, twist_x=starts)


def _influence(modal: _Modal, rows, rail_spacing):
    """The FE model's exact static read-outs and the modal part of them, for the mode-acceleration
    form of the displacement and twist read-outs: returns ``(psi_d, rho_d, rho_t)``, ``psi_d`` the
    influence vectors K⁻¹ L_r of the downward deflection of every deck node (the quasi-static
    pass), ``rho`` = K⁻¹ L − Φ Ω⁻² Φᵀ L the static response of the modes left out, per
    displacement and twist row (L_r: the row's functional of the free DOFs; the twist's from
    :func:`~trainbridge.indices.deck.deck_twist` on a unit roll at each deck node). None without
    our own FE model (imported modes: the plain modal sum)."""
    from trainbridge import _core
    from trainbridge.indices.deck import deck_twist

    if modal.static_bridge is None:
        return None, None, None
    model, deck = modal.model, modal.deck
    n_free, nodes = model.n_free, np.asarray(deck.nodes, dtype=int)
    dof_map = np.asarray(model.dof_map)
    uz, rx = dof_map[6 * nodes + 2], dof_map[6 * nodes + 3]
    held = uz >= 0
    functional = np.zeros((n_free, nodes.size + rows.twist.shape[0]))
    functional[uz[held], np.flatnonzero(held)] = -1.0  # downward deflection = -uz
    if rows.twist.shape[0]:
        unit = np.zeros((nodes.size, nodes.size, 6))
        unit[np.arange(nodes.size), np.arange(nodes.size), 3] = 1.0
        weights, _ = deck_twist(_deck_view(deck, unit), rail_spacing=rail_spacing, deck=deck)  # (n_deck, n_t)
        rolled = rx >= 0
        functional[rx[rolled], nodes.size:] = weights[rolled]
    psi = _core.bridge.StiffnessSolver(model=model).solve(np.asfortranarray(functional))
    omega2 = (2 * math.pi * modal.frequencies) ** 2
    rho = psi - modal.shapes @ ((modal.shapes.T @ functional) / omega2[:, None])
    return psi[:, :nodes.size], rho[:, :nodes.size], rho[:, nodes.size:]


def _filter(cutoff: float, dt: float):
    """(sos, zi, padlen) of the deck-acceleration filter at ``cutoff`` [Hz] for samples ``dt``
    apart, :func:`trainbridge.indices._common.deck_filter_design` (no sections where it leaves the
    record unfiltered); tests/indices/test_acceleration_filter.py holds the kernel's C++ cascade
    equal to :func:`~trainbridge.indices._common.deck_acceleration_lowpass`."""
    from trainbridge.indices._common import deck_filter_design

    design = deck_filter_design(cutoff, dt)
    if design is None:
        return (np.zeros((0, 6)), np.zeros((0, 2)), 0)
    sos, zi, padlen = design
    return (np.ascontiguousarray(sos), np.ascontiguousarray(zi), int(padlen))


def _channel_motion(modal: _Modal, shapes: np.ndarray, channel_loads: np.ndarray, track_line: int) -> np.ndarray:
    """Per column of ``shapes`` (n_free, k) a measure of its motion on the loaded deck channels at
    the track line's nodes (vertical: uz, ry over the deck length, rx at the track eccentricity;
    roll: rx at the half gauge; lateral: uy, rz, rx at the track height)."""
    lines = getattr(modal.static_bridge, "track_lines", None)
    line = lines[track_line] if lines is not None else None
    nodes = list(line.nodes) if line is not None else list(modal.deck.nodes)
    dof_map = np.asarray(modal.model.dof_map)
    free = dof_map[6 * np.asarray(nodes, dtype=int)[:, None] + np.arange(6)]
    s = np.zeros((shapes.shape[1], free.shape[0], 6))
    held = free >= 0
    s[:, held] = np.abs(shapes[free[held], :]).T
    e = abs(getattr(line, "eccentricity", 0.0) or 0.0) if line is not None else 0.0
    h = abs(getattr(line, "height", 0.0) or 0.0) if line is not None else 0.0
    span = float(np.ptp(modal.deck.x)) if modal.deck.coordinates is not None and len(nodes) > 1 else 1.0
    used = np.any(channel_loads != 0.0, axis=0)  # vertical, roll, lateral
    measure = np.zeros(s.shape[0])
    if used[0]:
        measure += np.max(s[:, :, 2] + span * s[:, :, 4] + e * s[:, :, 3], axis=1)
    if used[1]:
        measure += np.max(modal.half_gauge * s[:, :, 3], axis=1)
    if used[2]:
        measure += np.max(s[:, :, 1] + span * s[:, :, 5] + h * s[:, :, 3], axis=1)
    return measure


def _loaded_modes(modal: _Modal, channel_loads: np.ndarray, track_line: int) -> np.ndarray:
    """Indices of the modes the axle loads can excite: motion on a loaded deck channel at the
    track line's nodes above :data:`UNLOADED_MODE` of the largest mode's."""
    measure = _channel_motion(modal, modal.shapes, channel_loads, track_line)
    if not np.any(measure > 0):
        return np.arange(measure.size)
    return np.flatnonzero(measure > UNLOADED_MODE * measure.max())


# ---------------------------------------------------------------------------------- the sweep
def _check_trains(trains) -> dict:
    from trainbridge.train import Train

    if not isinstance(trains, Mapping) or not trains:
        raise InputError(f"moving_force_sweep: trains: expected a non-empty mapping name -> trainbridge.Train, got "
                         f"{type(trains).__name__}")
    for name, train in trains.items():
        if not isinstance(train, Train):
            raise InputError(f"moving_force_sweep: trains[{name!r}]: expected a trainbridge.Train, got "
                             f"{type(train).__name__}")
    return dict(trains)


def _check_speeds(speeds) -> np.ndarray:
    v = np.asarray(speeds, dtype=float).reshape(-1) if np.ndim(speeds) <= 1 else None
    if v is None:
        raise InputError(f"moving_force_sweep: speeds: expected a 1-D sequence [m/s], got shape {np.shape(speeds)}")
    if v.size == 0:
        raise InputError("moving_force_sweep: speeds: expected at least 1 speed, got 0")
    bad = ~(np.isfinite(v) & (v > 0))
    if bad.any():
        raise InputError(f"moving_force_sweep: speeds[{int(np.argmax(bad))}]: expected a positive speed [m/s], got "
                         f"{v[bad][0]!r}")
    return v


def _time_steps(dt, speeds: np.ndarray) -> np.ndarray:
    from trainbridge.subsystems import default_time_step

    if dt is None:
        return np.array([default_time_step(float(v)) for v in speeds])
    if callable(dt):
        steps = np.array([float(dt(float(v))) for v in speeds])
    else:
        steps = np.asarray(dt, dtype=float).reshape(-1)
        if steps.size == 1:
            steps = np.full(speeds.size, steps[0])
        elif steps.size != speeds.size:
            raise InputError(f"moving_force_sweep: dt: expected 1 or {speeds.size} values (one per speed), got "
                             f"{steps.size}")
    bad = ~(np.isfinite(steps) & (steps > 0))
    if bad.any():
        raise InputError(f"moving_force_sweep: dt[{int(np.argmax(bad))}]: expected a positive time step [s], got "
                         f"{steps[bad][0]!r}")
    return steps


def _axle_channels(train, half_gauge: float) -> tuple[np.ndarray, np.ndarray]:
    """(offsets (n,), channel loads (n, 3)) of the train's axles: the static wheel forces
    (P_left, P_right, H_left, H_right) of the moving-force vehicle on the deck channels as the
    contact distribution takes them: f_z = -(P_L + P_R), f_roll = -b0 (P_L - P_R), f_y = H_L + H_R."""
    from trainbridge.subsystems import as_vehicle_subsystem

    vehicles = as_vehicle_subsystem(train)
    order = np.argsort(np.asarray(vehicles.wheelset_offsets, dtype=float), kind="stable")  # the kernel's order
    forces = np.asarray(vehicles.static_forces, dtype=float)[order]
    channels = np.column_stack([-(forces[:, 0] + forces[:, 1]), -half_gauge * (forces[:, 0] - forces[:, 1]),
                                forces[:, 2] + forces[:, 3]])
    return np.asarray(vehicles.wheelset_offsets, dtype=float)[order], channels


def moving_force_sweep(bridge, trains: Mapping, speeds, *, n_modes: int | None = None,
                       dt: float | Callable[[float], float] | None = None, approach: float | None = None,
                       tail: float | None = None, track_line: int = 0, deck=None, rail_spacing: float | None = None,
                       threads: int = 1):
    """Peaks of the deck under every train of ``trains`` (name → :class:`~trainbridge.Train`, run
    as moving forces) at every speed of ``speeds`` [m/s], by the modal kernel (module docstring).

    - ``bridge``: our own :class:`~trainbridge.Bridge` or a :class:`~trainbridge.ModalBridge`
      (imported modes: it needs a deck description, i.e. ``spans``, or ``deck=``);
    - ``n_modes``: the lowest modes to superpose (default: every mode up to :data:`CUT_OFF_MARGIN` ×
      the EN 1990 A2 cut-off);
    - ``dt`` [s]: one value, one per speed, or a rule ``dt(speed)``; default the time-stepping
      path's :func:`~trainbridge.subsystems.default_time_step`;
    - ``approach`` [m], ``tail`` [s], ``track_line``: the run as :func:`trainbridge.plan_run` lays it out;
    - ``deck``: the :class:`~trainbridge.deck.DeckDescription` the peaks are read on (default the
      bridge's own; a scenario passes its own, with its spans, track type and rail spacing);
    - ``rail_spacing`` [m] for the twist (default the deck's, else 1.435 m); ``threads``: workers.

    Returns an :class:`xarray.Dataset` on dims ``(train, speed)`` with ``deck_acceleration``
    [m/s²], ``deck_displacement`` [m], ``deck_twist`` [m per 3 m], ``dynamic_amplification``,
    each with ``<name>_x`` [m] and ``<name>_time`` [s]; attributes ``n_modes`` (modes solved, the
    unloaded ones left out), ``n_modes_below_cut_off`` (of those), ``cut_off_frequency`` [Hz] (the
    largest of the deck's) and ``frequencies`` [Hz] of the modes solved. A peak a model cannot
    give (no twist without deck coordinates, no amplification without a static model) is NaN.
    """
    return _sweep(bridge, trains, speeds, n_modes=n_modes, dt=dt, approach=approach, tail=tail,
                  track_line=track_line, deck=deck, rail_spacing=rail_spacing, threads=threads)[0]


def moving_force_history(bridge, train, speed: float, *, name: str | None = None, **options):
    """The deck histories of one crossing (``train`` at ``speed`` [m/s]) by the same kernel, as an
    :class:`xarray.Dataset` on dims ``(time, node)``: ``deck_displacement`` [m] (downward),
    ``deck_acceleration`` [m/s²] (filtered as the check reads it, at the track eccentricity of the
    larger magnitude), with the node coordinates ``x`` and the peaks of :func:`moving_force_sweep`
    as attributes. ``options`` as :func:`moving_force_sweep`."""
    import xarray as xr

    label = name or getattr(train, "name", None) or "train"
    peaks, extra = _sweep(bridge, {label: train}, [speed], histories=True, **options)
    rows, q, acc, time = extra
    disp = q @ rows.displacement.T
    by_row = np.stack([acc[f] @ rows.acceleration[r] for r, f in enumerate(rows.acceleration_filter)], axis=1)
    n_nodes = rows.displacement.shape[0]
    acceleration = np.zeros((time.size, n_nodes))
    for r, node in enumerate(rows.acceleration_node):
        take = np.abs(by_row[:, r]) >= np.abs(acceleration[:, node])
        acceleration[take, node] = by_row[take, r]
    ds = xr.Dataset({"deck_displacement": (("time", "node"), disp, {"unit": "m"}),
                     "deck_acceleration": (("time", "node"), acceleration, {"unit": "m/s^2"})},
                    coords={"time": time, "node": list(peaks.attrs["deck_nodes"]), "x": ("node", rows.x)})
    ds.attrs.update({k: v for k, v in peaks.attrs.items()})
    for key in PEAK_NAMES:
        ds.attrs[key] = float(peaks[key].values.reshape(-1)[0])
    return ds


def _sweep(bridge, trains, speeds, *, n_modes=None, dt=None, approach=None, tail=None, track_line=0, deck=None,
           rail_spacing=None, threads=1, histories=False):
    import xarray as xr

    from trainbridge import _core
    from trainbridge.subsystems import DEFAULT_APPROACH, DEFAULT_TAIL, RunPlan

    trains = _check_trains(trains)
    speeds = _check_speeds(speeds)
    steps = _time_steps(dt, speeds)
    approach = DEFAULT_APPROACH if approach is None else approach
    tail = DEFAULT_TAIL if tail is None else tail
    if isinstance(threads, bool) or not (isinstance(threads, (int, np.integer)) and threads >= 1):
        raise InputError(f"moving_force_sweep: threads: expected an integer >= 1, got {threads!r}")
    modal, cutoff, cutoffs = _bridge_modes(bridge, n_modes, deck, track_line)
    axles = [_axle_channels(t, modal.half_gauge) for t in trains.values()]
    loads = np.concatenate([c for _, c in axles])
    keep = _loaded_modes(modal, loads, track_line)
    modal.frequencies, modal.shapes, modal.damping = (modal.frequencies[keep], modal.shapes[:, keep],
                                                      modal.damping[keep])
    n_below = int(np.sum(modal.frequencies <= cutoff * (1 + 1e-12)))
    extent = modal.model.track_line_extent(int(track_line))
    names = list(trains)
    nt, nv = len(names), speeds.size
    plans = [[RunPlan.for_crossing(extent, offsets, float(v), float(h), approach=approach, tail=tail,
                                   track_line=int(track_line), irregularity_ramp=0.0)
              for v, h in zip(speeds, steps)] for offsets, _ in axles]
    train_first = np.concatenate([[0], np.cumsum([o.size for o, _ in axles])]).astype(np.int64)
    offsets = np.concatenate([o for o, _ in axles])
    omega = 2 * math.pi * modal.frequencies
    out = {key: np.full((nt, nv), math.nan) for key in ("acceleration", "twist")}
    rows_by_dt = {}
    spacing_of_rails = rail_spacing if rail_spacing is not None else modal.deck.rail_spacing
    index = {}
    groups = None
    extra = None
    for h in np.unique(steps):  # the filter depends on dt: one kernel call per distinct step
        sel = np.flatnonzero(steps == h)
        if groups is None:  # the read-out rows do not depend on dt: once
            rows = _readout(modal, cutoffs, float(h), spacing_of_rails)
        else:
            rows = SimpleNamespace(**{**vars(groups), "filters": [_filter(float(c), float(h))
                                                                  for c in np.unique(cutoffs)]})
        rows_by_dt[float(h)] = rows
        if groups is None:
            groups = rows
            psi, rho_d, rho_t = _influence(modal, rows, spacing_of_rails)
            if rho_t is not None and rho_t.shape[1]:
                # the loads cannot twist the deck through the modes left out either (a centred track):
                # leave the rounding of the solve out, so that the twist reads exactly 0
                twist_motion = _channel_motion(modal, rho_t, loads, int(track_line)).max()
                if twist_motion <= UNLOADED_MODE * _channel_motion(modal, psi, loads, int(track_line)).max():
                    rho_t = None
            for key in ("displacement",):
                out[key] = np.full((nt, nv, rows.n_groups), math.nan)
                out[key + "_row"] = np.full((nt, nv, rows.n_groups), -1, dtype=np.int64)
                out[key + "_sample"] = np.full((nt, nv, rows.n_groups), -1, dtype=np.int64)
            for key in ("acceleration", "twist"):
                out[key + "_row"] = np.full((nt, nv), -1, dtype=np.int64)
                out[key + "_sample"] = np.full((nt, nv), -1, dtype=np.int64)
        n_samples = np.array([[plans[k][j].n_samples for j in sel] for k in range(nt)], dtype=np.int64).reshape(-1)
        result = _core.bridge.moving_force_cases(
            model=modal.model, track_line=int(track_line), shapes=np.asfortranarray(modal.shapes), omega=omega,
            zeta=np.ascontiguousarray(modal.damping), displacement_rows=rows.displacement,
            displacement_group=rows.group.tolist(), n_groups=rows.n_groups, acceleration_rows=rows.acceleration,
            acceleration_filter=rows.acceleration_filter.tolist(), filters=rows.filters, twist_rows=rows.twist,
            train_first=train_first.tolist(), axle_offset=offsets.tolist(), axle_channel=np.ascontiguousarray(loads),
            speed=speeds[sel].tolist(), dt=[float(h)] * sel.size,
            front_at_t0=[plans[0][j].front_at_t0 for j in sel], n_samples=n_samples.tolist(),
            history_cases=list(range(nt * sel.size)) if histories else [], threads=int(threads),
            displacement_residual=None if rho_d is None else np.asfortranarray(rho_d),
            twist_residual=None if rho_t is None or not rho_t.shape[1] else np.asfortranarray(rho_t),
            acceleration_group=rows.group[rows.acceleration_node].tolist())
        for key, value in result.items():
            if key in out:
                out[key][:, sel] = value
        if histories:
            extra = (rows, result["modal_displacement"][0], result["modal_acceleration"][0],
                     plans[0][sel[0]].time)
        index[float(h)] = sel
    # where and when
    x = groups.x
    time_of = np.array([[plans[k][j].dt for j in range(nv)] for k in range(nt)])
    disp = out["displacement"]
    with np.errstate(invalid="ignore"):
        g_best = np.nanargmax(np.where(np.isnan(disp), -np.inf, disp), axis=2)
    take = lambda a: np.take_along_axis(a, g_best[..., None], axis=2)[..., 0]  # noqa: E731
    d_peak, d_row, d_sample = take(disp), take(out["displacement_row"]), take(out["displacement_sample"])
    coords = {"train": names, "speed": speeds}
    data = {}

    def put(name, value, row, sample, xs):
        ok = row >= 0
        data[name] = (("train", "speed"), np.where(ok, value, math.nan), {"unit": UNITS[name]})
        data[name + "_x"] = (("train", "speed"), np.where(ok, xs[np.maximum(row, 0)] if xs.size else math.nan,
                                                         math.nan), {"unit": "m"})
        data[name + "_time"] = (("train", "speed"), np.where(ok, sample * time_of, math.nan), {"unit": "s"})

    put("deck_displacement", d_peak, d_row, d_sample, x)
    put("deck_acceleration", out["acceleration"], out["acceleration_row"], out["acceleration_sample"],
        x[groups.acceleration_node])
    put("deck_twist", out["twist"], out["twist_row"], out["twist_sample"], np.asarray(groups.twist_x, dtype=float))
    # dynamic amplification per span: largest dynamic over largest static deflection
    amp = np.full((nt, nv), math.nan)
    amp_row = np.full((nt, nv), -1, dtype=np.int64)
    amp_sample = np.zeros((nt, nv), dtype=np.int64)
    n_spans = len(groups.span_keys)
    if modal.static_bridge is not None and n_spans:
        static = _static_peaks(modal, groups, psi, train_first, offsets, loads, plans, int(track_line))
        for k in range(nt):
            ratio = disp[k, :, :n_spans] / static[k][None, :]
            best = np.nanargmax(np.where(np.isnan(ratio), -np.inf, ratio), axis=1)
            amp[k] = ratio[np.arange(nv), best]
            amp_row[k] = out["displacement_row"][k, np.arange(nv), best]
            amp_sample[k] = out["displacement_sample"][k, np.arange(nv), best]
    put("dynamic_amplification", amp, amp_row, amp_sample, x)
    ds = xr.Dataset(data, coords=coords)
    ds["speed"].attrs["unit"] = "m/s"
    ds.attrs.update({"n_modes": int(modal.frequencies.size), "n_modes_below_cut_off": int(n_below),
                     "cut_off_frequency": cutoff, "frequencies": modal.frequencies.tolist(),
                     "method": "modal moving-force kernel (exact propagator)", "bridge": modal.name,
                     "deck_nodes": list(modal.deck.nodes), "track_line": int(track_line)})
    return ds, extra


def _static_peaks(modal: _Modal, rows, influence, train_first, offsets, loads, plans, track_line: int) -> np.ndarray:
    """(n_trains, n_span_groups) largest static downward deflection of each train's static wheel
    loads over the deck nodes of each span: the FE path's quasi-static pass (``K u = f``, loads
    distributed as in a pass) by reciprocity, u_r = ψ_r · f with the influence vectors ψ_r = K⁻¹ e_r
    of the deck nodes' uz, on a grid of train positions spaced as the finest samples of the sweep
    (the static response does not depend on speed; the peak of a grid as fine as the time-stepping
    path's samples differs from that path's sampled peak by the curvature of the influence line
    over half a spacing, below 1e-4 relative at 0.1 m on a 20 m span)."""
    from trainbridge import _core

    model = modal.model
    s0, s1 = model.track_line_extent(track_line)
    n_trains = len(train_first) - 1
    spacing = [min(p.speed * p.dt for p in plans[k]) for k in range(n_trains)]
    first = [float(offsets[train_first[k]]) for k in range(n_trains)]
    last = [float(offsets[train_first[k + 1] - 1]) for k in range(n_trains)]
    starts = [s0 + first[k] for k in range(n_trains)]
    counts = [int(math.ceil((s1 + last[k] - starts[k]) / spacing[k])) + 1 for k in range(n_trains)]
    peak, _, _ = _core.bridge.static_influence_peaks(
        model=model, track_line=int(track_line), influence=np.asfortranarray(influence), group=rows.group.tolist(),
        n_groups=rows.n_groups, train_first=list(map(int, train_first)), axle_offset=offsets.tolist(),
        axle_channel=np.ascontiguousarray(loads), front_start=starts, spacing=spacing, n_positions=counts)
    return peak[:, :len(rows.span_keys)]


__all__ = ["CUT_OFF_MARGIN", "PEAK_NAMES", "moving_force_history", "moving_force_sweep"]
