"""The bridge by modal superposition, as a bridge subsystem of the inter-system iteration.

:class:`ModalBridge` integrates m mass-normalised modes with the same Newmark / HHT scheme as the
FE path (the C++ ``ModalBridgeIntegrator``), from either

- our own :class:`~trainbridge.Bridge`: its lowest modes, each with the damping ratio its damping
  (modal or Rayleigh) gives (``ModalBridge(bridge, n_modes)``, the path of ``Bridge.run_moving_loads(modes=n)``),
- or modes computed by another FE program at the deck nodes (:meth:`ModalBridge.from_modes`,
  :meth:`ModalBridge.from_file` for the modal tables of ``docs/external-bridges.md``), carried by
  the deck skeleton of :class:`trainbridge.bridge_import.DeckGeometry` (deck nodes and segments,
  no stiffness or mass: the modes are the whole structure).

Both honour the moving-mass option (``BridgeLoad.contact_mass``). Units, axes and signs as in
``docs/conventions.md``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import replace
from pathlib import Path
from typing import Sequence

import numpy as np

from trainbridge import _core
from trainbridge.bridge import Bridge, BridgeResponse, Newmark, contact_channel_mass
from trainbridge.errors import InputError, TrainbridgeWarning, error_context
from trainbridge.interop.modal_table import ModalTable, read_modes
from trainbridge.subsystems import BridgeLoad, BridgeSubsystem, RunPlan

#: Default bound on |φᵢᵀ M φⱼ − δᵢⱼ| of an imported table: a modal mass off by 1 % scales that
#: mode's response by 1 %, the accuracy a bridge check works to; a table printed to 6 significant
#: digits is off by ~1e-5, so only a wrong scaling or a wrong mass matrix trips it.
NORMALISATION_TOLERANCE = 0.01
#: Steps per period that keep the average-acceleration period error below 1 % ((2π/20)²/12 = 0.8 %).
STEPS_PER_PERIOD = 20


def time_step_limit(frequencies) -> tuple[float, float]:
    """(largest dt, frequency it must resolve) for modes of ``frequencies`` [Hz]: the EN 1990 A2
    (A2.4.4.2.1) cut-off max(30 Hz, 1.5 f1, f3), but no higher than the highest retained mode,
    with :data:`STEPS_PER_PERIOD` steps per period."""
    f = np.sort(np.asarray(frequencies, dtype=float))
    cutoff = max(30.0, 1.5 * f[0], f[min(2, f.size - 1)])
    relevant = min(cutoff, float(f[-1]))
    return 1.0 / (STEPS_PER_PERIOD * relevant), relevant


class ModalBridge(BridgeSubsystem):
    """A bridge by modal superposition (docs/subsystems.md).

    ``ModalBridge(bridge, n_modes)``: the lowest ``n_modes`` modes of our own ``bridge``, each with
    the damping ratio the bridge's damping gives it (modal or Rayleigh, docs/damping.md); record
    nodes are the bridge's node numbers. For modes from another program use :meth:`from_modes`,
    :meth:`from_table` or :meth:`from_file`; record nodes are then the table's node labels.
    """

    supports_moving_masses = True
    supports_longitudinal_force = True

    def __init__(self, bridge: Bridge, n_modes: int, *, newmark: Newmark | None = None, name: str | None = None):
        if not isinstance(bridge, Bridge):
            raise InputError(f"ModalBridge: expected a trainbridge.Bridge, got {type(bridge).__name__} (modes of "
                             f"another program: ModalBridge.from_modes or ModalBridge.from_file)")
        if isinstance(n_modes, bool) or not isinstance(n_modes, (int, np.integer)) or n_modes < 1:
            raise InputError(f"ModalBridge: n_modes must be a positive integer, got {n_modes!r}")
        self.bridge = bridge
        self.n_modes = int(n_modes)
        self.newmark = newmark or Newmark()
        self._name = name or f"{bridge.name or 'bridge'}, {self.n_modes} modes"
        self.table: ModalTable | None = None
        self.geometry = None
        self._spans = None
        self._integrators: dict = {}
        bridge.modes(self.n_modes)  # fails here, not in a pass, if the model cannot give them

    # ------------------------------------------------------------------ imported modes
    @classmethod
    def from_modes(cls, frequencies, shapes, damping, *, node_labels, coordinates, track_lines,
                   masses=None, name: str = "modal", newmark: Newmark | None = None, spans=None,
                   mode_numbers=None, kinds=None, normalisation_tolerance: float = NORMALISATION_TOLERANCE,
                   source: str | None = None) -> "ModalBridge":
        """Modes of another FE program at the deck nodes.

        - ``frequencies`` (m,) [Hz]; ``damping`` a ratio or (m,) ratios in [0, 1), or the EN 1991-2
          rule with its span (``EN1991_2Damping(type, span=L)``, ``"en1991-2:<type>"`` needs the
          object form for the span): one ratio for every mode (docs/damping.md);
        - ``shapes`` (m, n_nodes, 6) mass-normalised, ux..rz at ``node_labels`` (n_nodes,) whose
          ``coordinates`` are (n_nodes, 3) [m]; a rotation may be absent (NaN, or shapes with only
          the 3 translations): without ry or rz the deck is interpolated linearly between the
          nodes, without rx it does not roll (a TrainbridgeWarning says which);
        - ``track_lines``: :class:`~trainbridge.bridge.TrackLine` with ``nodes`` given by label;
        - ``masses``: the mass matrix at the nodes ((6n, 6n), DOF 6·node + component in table
          order) or lumped masses (n, 6): if given, φᵢᵀ M φⱼ = δᵢⱼ is checked within
          ``normalisation_tolerance`` (InputError naming the mode and the value);
        - ``spans`` ((s_start, s_end), ...) [m] along the track: what :meth:`deck` reports.
        """
        if isinstance(damping, str) or type(damping).__name__ == "EN1991_2Damping":
            from trainbridge.damping import parse_damping

            choice = parse_damping(damping, f"modal bridge {name!r} damping")
            if choice.kind != "modal":
                raise InputError(f"modal bridge {name!r} damping: {damping!r} is Rayleigh damping, which needs "
                                 f"K and M; give a ratio per mode")
            damping = choice.ratio if isinstance(choice.ratio, float) else choice.ratio.ratio()
        shapes = np.asarray(shapes, dtype=float)
        if shapes.ndim == 3 and shapes.shape[2] == 3:  # translations only: the rotations are absent
            shapes = np.concatenate([shapes, np.full(shapes.shape, np.nan)], axis=2)
        table = ModalTable(np.asarray(frequencies, dtype=float), damping, shapes, np.asarray(node_labels),
                           coordinates, mode_numbers, kinds, source=source or f"modal bridge {name!r}")
        return cls.from_table(table, track_lines=track_lines, masses=masses, name=name, newmark=newmark, spans=spans,
                              normalisation_tolerance=normalisation_tolerance)

    @classmethod
    def from_file(cls, path, *, track_lines, n_modes: int | None = None, masses=None, name: str | None = None,
                  newmark: Newmark | None = None, spans=None,
                  normalisation_tolerance: float = NORMALISATION_TOLERANCE) -> "ModalBridge":
        """The modal table at ``path`` (a CSV directory or a NetCDF file, docs/external-bridges.md),
        its ``n_modes`` lowest modes (default all); other arguments as :meth:`from_modes`."""
        table = read_modes(path)
        return cls.from_table(table.lowest(n_modes), track_lines=track_lines, masses=masses,
                              name=name or f"modal: {Path(path).name}", newmark=newmark, spans=spans,
                              normalisation_tolerance=normalisation_tolerance)

    @classmethod
    def from_table(cls, table: ModalTable, *, track_lines, masses=None, name: str = "modal",
                   newmark: Newmark | None = None, spans=None,
                   normalisation_tolerance: float = NORMALISATION_TOLERANCE) -> "ModalBridge":
        """A :class:`~trainbridge.interop.modal_table.ModalTable` on its deck; arguments as
        :meth:`from_modes`."""
        if not isinstance(table, ModalTable):
            raise InputError(f"from_table: expected a ModalTable, got {type(table).__name__}")
        if masses is not None:
            table.check_mass_normalised(masses, normalisation_tolerance)
        track_lines = list(track_lines) if track_lines is not None else []
        if not track_lines:
            raise InputError(f"{table.source}: give at least one track line (nodes by label)", key="track_lines")
        for k, line in enumerate(track_lines):
            nodes = getattr(line, "nodes", None)
            if nodes is None or len(nodes) < 2:
                raise InputError(f"{table.source}: track line {line.name or k if hasattr(line, 'name') else k}: "
                                 f"expected a trainbridge.bridge.TrackLine of at least 2 nodes, got {line!r}",
                                 key="track_lines")
            with error_context(key="track_lines"):
                table.node_index(list(nodes), what=f"track line {getattr(line, 'name', '') or k}: node")
        interpolation = _interpolation(table)
        if interpolation == "linear":  # the Hermite rule would read rotations the table does not have
            track_lines = [replace(line, interpolation="linear") for line in track_lines]
        if table.node_labels.dtype.kind not in "iu":
            raise InputError(f"{table.source}: node labels must be integers for the deck "
                             f"(got {table.node_labels[0]!r}, ...)")
        from trainbridge.bridge_import import DeckGeometry

        geometry = DeckGeometry(table.node_labels, table.coordinates, track_lines, name=name)
        self = cls.__new__(cls)
        self.bridge = None
        self.table = table
        self.n_modes = table.n_modes
        self.newmark = newmark or Newmark()
        self._name = name
        self.geometry = geometry
        self.interpolation = "linear" if any(line.interpolation == "linear" for line in track_lines) else "hermite"
        self._spans = spans
        self._integrators = {}
        model = geometry.model
        dof_map = np.asarray(model.dof_map)  # 6·node + component → free DOF of the skeleton (all free)
        free = np.zeros((model.n_free, table.n_modes))
        columns = np.nan_to_num(table.shapes, nan=0.0).reshape(table.n_modes, -1).T  # (6n, m), absent = 0
        held = dof_map >= 0
        free[dof_map[held]] = columns[held]
        self._shapes = np.asfortranarray(free)
        return self

    # ------------------------------------------------------------------ the subsystem
    @property
    def name(self) -> str:  # type: ignore[override]
        return self._name

    @property
    def frequencies(self) -> np.ndarray:
        """(m,) natural frequencies of the retained modes [Hz]."""
        return self.bridge.frequencies(self.n_modes) if self.table is None else self.table.frequencies

    @property
    def damping_ratios(self) -> np.ndarray:
        """(m,) damping ratio of every retained mode."""
        if self.table is None:
            from trainbridge.bridge import rayleigh_modal_damping

            return rayleigh_modal_damping(self.bridge, self.frequencies)
        return self.table.damping

    @property
    def _model(self):
        return self.bridge.model if self.table is None else self.geometry.model

    @property
    def n_track_lines(self) -> int:
        return int(self._model.n_track_lines) if self.table is None else int(self.geometry.n_track_lines)

    def _check_line(self, line) -> int:
        if isinstance(line, bool) or not isinstance(line, (int, np.integer)) or not 0 <= line < self.n_track_lines:
            raise InputError(f"bridge subsystem {self.name!r}: track line {line!r} does not exist (it has "
                             f"{self.n_track_lines})")
        return int(line)

    def track_line_extent(self, line: int) -> tuple[float, float]:
        line = self._check_line(line)
        s0, s1 = (self._model if self.table is None else self.geometry).track_line_extent(line)
        return float(s0), float(s1)

    def half_gauge(self, line: int) -> float:
        line = self._check_line(line)
        if self.table is None:
            return float(self.bridge.track_lines[line].half_gauge)
        return float(self.geometry.half_gauge(line))

    def check_time_step(self, dt: float) -> None:
        limit, frequency = time_step_limit(self.frequencies)
        if dt > limit:
            warnings.warn(f"bridge subsystem {self.name!r}: time step {dt:g} s resolves frequencies only up to "
                          f"{1 / (STEPS_PER_PERIOD * dt):.3g} Hz with {STEPS_PER_PERIOD} steps per period; the "
                          f"retained modes reach {frequency:.3g} Hz within the EN 1990 A2 cut-off (use dt <= "
                          f"{limit:.3g} s)", TrainbridgeWarning, stacklevel=2)

    def prepare(self, plan: RunPlan) -> None:
        self._check_line(plan.track_line)
        self._integrator(plan.dt)

    def deck(self):
        """The own bridge's deck description; for imported modes one built from the table and the
        ``spans`` given (None without spans)."""
        if self.table is None:
            describe = getattr(self.bridge, "deck_description", None)
            return describe() if describe is not None else None
        if self._spans is None:
            return None
        from trainbridge.deck import describe_track_lines

        labels = self.table.node_labels
        if labels.dtype.kind not in "iu":
            return None  # the deck description numbers its nodes; text labels cannot be placed there
        lines = self.geometry_track_lines
        nodes = list(dict.fromkeys(int(n) for line in lines for n in line.nodes))
        coordinates = dict(zip(nodes, self.table.coordinates[self.table.node_index(nodes)]))
        # n_dofs stays unknown: the table holds modes, not the model they came from
        return describe_track_lines(lines, coordinates, name=self.name, spans=self._spans,
                                    frequencies=tuple(self.frequencies.tolist()), mode_kinds=self.table.kinds)

    @property
    def geometry_track_lines(self):
        return list(getattr(self.geometry, "track_lines", ()))

    def _integrator(self, dt: float):
        if not (isinstance(dt, (int, float, np.floating)) and math.isfinite(dt) and dt > 0):
            raise InputError(f"bridge subsystem {self.name!r}: time step dt must be a positive number, got {dt!r}")
        if self.table is None:
            return self.bridge.modal_integrator(float(dt), self.n_modes, self.newmark)
        key = (float(dt), self.newmark)
        if key not in self._integrators:
            omega = 2 * math.pi * self.table.frequencies
            p = self.newmark
            self._integrators[key] = _core.bridge.ModalBridgeIntegrator(
                model=self.geometry.model, omega_squared=omega**2, shapes=self._shapes,
                damping_ratio=np.ascontiguousarray(self.table.damping), dt=float(dt), beta=p.beta, gamma=p.gamma,
                alpha=p.alpha)
        return self._integrators[key]

    def run_pass(self, load: BridgeLoad) -> BridgeResponse:
        where = f"bridge subsystem {self.name!r}, {load.label or 'bridge pass'}"
        for line in np.unique(load.track_line):
            if not 0 <= line < self.n_track_lines:
                raise InputError(f"{where}: track line {int(line)} does not exist (it has {self.n_track_lines})")
        if self.table is None:
            for n in load.record_nodes:
                self.bridge.check_node(n, f"{where}: record node")
            return self.bridge.run_moving_loads(
                load.dt, load.position, load.forces, speed=load.speed, acceleration=load.acceleration,
                track_line=load.track_line, record_nodes=load.record_nodes, newmark=self.newmark, check_dt=False,
                modes=self.n_modes, contact_mass=load.contact_mass, longitudinal=load.longitudinal)
        record = self.table.node_index(list(load.record_nodes), what=f"{where}: record node").tolist()
        channel_mass = None
        if load.contact_mass is not None:
            b0 = np.array([self.half_gauge(int(k)) for k in load.track_line])
            channel_mass = contact_channel_mass(load.contact_mass, b0)
        out = self._integrator(load.dt).run_pass(
            track_line=np.ascontiguousarray(load.track_line, dtype=np.int32),
            position=np.ascontiguousarray(load.position, dtype=float),
            speed=np.ascontiguousarray(load.speed, dtype=float),
            acceleration=None if load.acceleration is None else np.ascontiguousarray(load.acceleration, dtype=float),
            forces=np.ascontiguousarray(load.forces, dtype=float), record_nodes=record, record_velocity=False,
            reaction_nodes=[], moving_masses=channel_mass, longitudinal=load.longitudinal)
        rec = bool(record)
        return BridgeResponse(time=load.time, contact_motion=out["contact_motion"],
                              record_nodes=list(load.record_nodes),
                              node_displacement=out["node_displacement"] if rec else None,
                              node_velocity=out.get("node_velocity") if rec else None,
                              node_acceleration=out["node_acceleration"] if rec else None)

    def run_moving_loads(self, dt: float, position, forces, speed=None, acceleration=None, track_line=0,
                         record_nodes: Sequence = (), contact_mass=None, label: str = "") -> BridgeResponse:
        """One pass from its arrays (as :meth:`trainbridge.Bridge.run_moving_loads`): a convenience
        for :meth:`run_pass` of a :class:`~trainbridge.subsystems.BridgeLoad`."""
        return self.run_pass(BridgeLoad.build(dt, position, forces, speed=speed, acceleration=acceleration,
                                              track_line=track_line, record_nodes=record_nodes,
                                              contact_mass=contact_mass, label=label))


def _interpolation(table: ModalTable) -> str:
    """'hermite' with every rotation, 'linear' (with a warning) without ry or rz."""
    absent = table.absent_rotations
    if "rx" in absent:
        warnings.warn(f"{table.source}: the shapes have no rx (torsion) at some nodes: taken as zero there, so the "
                      f"deck does not roll with those modes and an eccentric track sees no torsion",
                      TrainbridgeWarning, stacklevel=4)
    if "ry" in absent or "rz" in absent:
        missing = [r for r in ("ry", "rz") if r in absent]
        warnings.warn(f"{table.source}: the shapes have no {' or '.join(missing)} (bending slopes) at some nodes: the "
                      f"deck is interpolated linearly between the nodes (track lines' 'linear' rule); refine the "
                      f"deck nodes where the wheels need its curvature", TrainbridgeWarning, stacklevel=4)
        return "linear"
    return "hermite"


__all__ = ["ModalBridge", "NORMALISATION_TOLERANCE", "time_step_limit"]
