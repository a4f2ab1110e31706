"""What the external bridges share: the deck geometry of the user's model (node labels,
coordinates, track lines by node label) and the assembly of a pass's response from the deck
node histories the external program computed.

The interpolation from deck nodes to the moving contacts, and its transpose (the consistent
nodal loads of the wheel forces), are :class:`trainbridge.bridge_import.DeckGeometry`'s: the same
shape functions as our own beam, so an external model and its imported matrices see identical
loads (docs/external-bridges.md).
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Sequence

import numpy as np

from trainbridge.bridge import DOF_NAMES, BridgeResponse, TrackLine
from trainbridge.errors import InputError
from trainbridge.subsystems import BridgeLoad, BridgeSubsystem


def check_track_lines(track_lines, where: str) -> list[TrackLine]:
    """The user's track lines as a list of :class:`~trainbridge.bridge.TrackLine` (nodes by label)."""
    if isinstance(track_lines, TrackLine):
        track_lines = [track_lines]
    lines = list(track_lines or [])
    if not lines:
        raise InputError(f"{where}: track_lines: expected at least one trainbridge.bridge.TrackLine, got none")
    for k, line in enumerate(lines):
        if not isinstance(line, TrackLine):
            raise InputError(f"{where}: track_lines[{k}]: expected a trainbridge.bridge.TrackLine, got "
                             f"{type(line).__name__}")
        if len(line.nodes) < 2:
            raise InputError(f"{where}: track_lines[{k}]: expected at least 2 nodes, got {len(line.nodes)}")
        if not (math.isfinite(line.half_gauge) and line.half_gauge > 0):
            raise InputError(f"{where}: track_lines[{k}]: half_gauge must be > 0 [m], got {line.half_gauge}")
    return lines


def deck_node_labels(track_lines: Sequence[TrackLine]) -> list:
    """Every node of the track lines once, in order of first appearance."""
    return list(dict.fromkeys(n for line in track_lines for n in line.nodes))


class ExternalDeckBridge(BridgeSubsystem):
    """Base of the bridges solved by another program: the deck geometry and the response assembly.

    Subclasses call :meth:`_make_geometry` with the deck nodes and their coordinates, and build
    each pass's :class:`~trainbridge.bridge.BridgeResponse` by :meth:`response` from the deck node
    histories their program computed."""

    deck_labels: list = []

    def _make_geometry(self, labels, coordinates, track_lines, interpolation: str | None):
        if interpolation is not None:
            if interpolation not in ("hermite", "linear"):
                raise InputError(f"bridge subsystem {self.name!r}: interpolation {interpolation!r} unknown; expected "
                                 f"'hermite' or 'linear'")
            track_lines = [replace(line, interpolation=interpolation) for line in track_lines]
        from trainbridge.bridge_import import DeckGeometry

        self.deck_labels = list(labels)
        self.deck_coordinates = np.asarray(coordinates, dtype=float).reshape(-1, 3)
        self.track_lines = list(track_lines)
        self._deck_index = {label: k for k, label in enumerate(self.deck_labels)}
        #: the deck nodes' interpolation and consistent loads (trainbridge.bridge_import.DeckGeometry)
        self.geometry = DeckGeometry(node_labels=self.deck_labels, coordinates=self.deck_coordinates,
                                     track_lines=self.track_lines, name=self.name)

    @property
    def n_track_lines(self) -> int:
        return int(self.geometry.n_track_lines)

    def track_line_extent(self, line: int) -> tuple[float, float]:
        s0, s1 = self.geometry.track_line_extent(int(line))
        return float(s0), float(s1)

    def half_gauge(self, line: int) -> float:
        return float(self.geometry.half_gauge(int(line)))

    def describe_deck(self, supported=(), spans=None, frequencies=None):
        """A :class:`trainbridge.deck.DeckDescription` of the deck from its track lines and
        coordinates; ``supported``: deck nodes held vertically (the span ends), ``spans`` as given."""
        from trainbridge.deck import describe_track_lines

        # the integer labels (OpenSees tags, an FE program's node numbers) are the record nodes' ids
        coordinates = {int(n): xyz for n, xyz in zip(self.deck_labels, self.deck_coordinates)}
        return describe_track_lines(self.track_lines, coordinates, name=self.name, spans=spans,
                                    supported=[int(n) for n in supported if n in coordinates], frequencies=frequencies)

    def nodal_loads(self, load: BridgeLoad):
        """The consistent nodal loads of the pass (DeckGeometry.nodal_loads), all-zero columns dropped."""
        loads = self.geometry.nodal_loads(load.dt, load.position, load.forces, load.track_line)
        labels, components = np.asarray(loads.node_labels), np.asarray(loads.components)
        values = np.asarray(loads.values, dtype=float)
        keep = np.any(values != 0.0, axis=0)
        return labels[keep], components[keep].astype(int), values[:, keep]

    def response(self, load: BridgeLoad, histories: dict[str, np.ndarray], extra: dict | None = None) -> BridgeResponse:
        """The BridgeResponse of a pass from the deck node histories (n_samples, n_deck, 6) each
        (keys displacement, velocity, acceleration, deck nodes in ``deck_labels`` order) and the
        record nodes' (``extra``: label -> (u, v, a) rows (n_samples, 6), for nodes off the deck)."""
        u, v, a = (histories[k] for k in ("displacement", "velocity", "acceleration"))
        motion = self.geometry.contact_motion(load.position, load.speed, load.acceleration, load.track_line, u, v, a)
        record = list(load.record_nodes)
        out = BridgeResponse(time=load.time, contact_motion=np.ascontiguousarray(motion, dtype=float),
                             record_nodes=record)
        if record:
            rows = {"displacement": [], "velocity": [], "acceleration": []}
            for label in record:
                if label in self._deck_index:
                    k = self._deck_index[label]
                    for key, arr in zip(rows, (u, v, a)):
                        rows[key].append(arr[:, k])
                elif extra is not None and label in extra:
                    for key, arr in zip(rows, extra[label]):
                        rows[key].append(arr)
                else:
                    raise InputError(f"bridge subsystem {self.name!r}, {load.label or 'bridge pass'}: record node "
                                     f"{label!r} is neither a deck node nor a node this subsystem records")
            out.node_displacement, out.node_velocity, out.node_acceleration = (
                np.stack(rows[key], axis=1) for key in ("displacement", "velocity", "acceleration"))
        return out


def load_column_names(labels, components) -> list[str]:
    """``<node>:<dof>`` per loaded column (docs/external-bridges.md, "Batch programs")."""
    return [f"{label}:{DOF_NAMES[int(c)]}" for label, c in zip(labels, components)]
