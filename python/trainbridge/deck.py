"""The deck description: what the indices and plots need to know about a bridge's deck.

A :class:`DeckDescription` is produced by a bridge subsystem (``Bridge.deck_description`` for the
own FE model; an imported or external model builds one from what it knows) and read by
:mod:`trainbridge.indices` and :mod:`trainbridge.plots`. A run stores it in
``Result.metadata["bridge_info"]`` (:meth:`DeckDescription.to_metadata`, the layout results files
have always had) and the indices read it back with :meth:`DeckDescription.from_metadata`.

Units SI, axes and signs as in ``docs/conventions.md``; spans lie along the track abscissa ``s``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any, Sequence

import numpy as np

from trainbridge.errors import InputError

#: Modes reported by default (the model summary shows these).
N_SUMMARY_MODES = 6
#: Modes computed at most to find the third vertical member frequency of the EN 1990 A2 cut-off.
MAX_CUTOFF_MODES = 48
#: Track types of EN 1990 A2.4.4.2.1 (deck-acceleration limits 3.5 / 5.0 m/s²).
TRACK_TYPES = ("ballasted", "ballastless")
#: Relative tolerance under which two frequencies are one (identical spans repeat each mode).
SAME_FREQUENCY = 1e-6
_PREFIX = "result metadata: bridge_info"


def member_frequencies(frequencies) -> np.ndarray:
    """The distinct frequencies, sorted (relative tolerance 1e-6): identical spans repeat each mode
    of one span (the member of EN 1990 A2.4.4.2.1) once per span at one frequency."""
    f = np.sort(np.asarray(frequencies, dtype=float))
    keep = np.ones(f.size, dtype=bool)
    keep[1:] = f[1:] > f[:-1] * (1 + SAME_FREQUENCY)
    return f[keep]


def en1990_cutoff_frequency(frequencies, kinds=None) -> float:
    """EN 1990 A2.4.4.2.1(4) frequency limit [Hz] for the deck acceleration:
    ``max(30 Hz, 1.5 f1, f3)``, f1 the fundamental and f3 the third mode's frequency.

    ``kinds``: mode type per frequency (Bridge.modes().kinds, metadata ``mode_kinds``). When
    given and at least three distinct frequencies are vertical, f1 and f3 are those of the
    **vertical** modes (the deck acceleration checked is vertical; the third vertical mode gives
    the same or a higher limit than the third of all modes, so no vertical mode the rule keeps is
    filtered out), counted once per frequency (:func:`member_frequencies`: n identical simply
    supported spans give each mode of the member n times); otherwise the rule is read literally
    on all the modes given.
    """
    freq = np.asarray(frequencies, dtype=float)
    if kinds is not None and len(kinds) != freq.size:
        raise InputError(f"en1990_cutoff_frequency: {freq.size} frequencies but {len(kinds)} mode kinds")
    f = np.sort(freq)
    if kinds is not None:
        vertical = member_frequencies(freq[np.asarray(kinds) == "vertical"])
        if vertical.size >= 3:
            f = vertical
    if f.size < 3:
        raise InputError(f"en1990_cutoff_frequency: the rule needs the third mode; got {f.size} frequencies")
    return float(max(30.0, 1.5 * f[0], f[2]))


def _frozen_array(values, shape_tail: tuple[int, ...]) -> np.ndarray:
    array = np.array(values, dtype=float).reshape((-1,) + shape_tail)
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class DeckDescription:
    """The deck of a bridge model as the indices see it. ``None`` marks a fact the producer does
    not know (an older results file, an external model); the indices then apply their documented
    fall-backs.

    Fields:

    - ``name``: the bridge's name.
    - ``spans``: ``((s_start, s_end), ...)`` [m] along the track abscissa, increasing within each
      span; ``()`` when the bridge has none to tell.
    - ``nodes``: the deck (track-line) node ids, line by line in the direction of travel, without
      repeats; for a description read from a results file, the record nodes that are deck nodes.
    - ``coordinates``: ``(n_nodes, 3)`` [m] global x, y, z of ``nodes`` (a results file stores x
      only: y and z are NaN there).
    - ``track_offsets``: per deck node the sorted eccentricities e [m] (+ left, docs/conventions.md) of
      the track lines through it.
    - ``node_span``: per deck node the 0-based index into ``spans`` of the span it belongs to (the
      span holding the midpoint of its track segment), -1 outside every span.
    - ``frequencies`` [Hz] and ``mode_kinds`` (vertical, lateral, torsional, longitudinal) of the
      lowest modes, at least up to the third vertical member frequency where the model has it.
    - ``span_frequencies``: per simply supported span its own vertical frequencies [Hz] (the member
      of EN 1990 A2.4.4.2.1), None for a continuous deck.
    - ``n_dofs``: free DOFs of the model; ``total_mass`` [kg].
    - ``track_type`` (``"ballasted"`` or ``"ballastless"``) and ``rail_spacing`` [m] (distance
      between the rails for the twist): scenario facts, not the structure's.
    - ``other_nodes`` / ``other_coordinates`` ``(m, 3)`` [m]: nodes off the track lines whose
      position is known (piers, ...), so that any recorded node can be placed.
    """

    name: str | None = None
    spans: tuple[tuple[float, float], ...] | None = None
    nodes: tuple[int, ...] = ()
    coordinates: np.ndarray | None = None
    track_offsets: tuple[tuple[float, ...], ...] | None = None
    node_span: tuple[int, ...] | None = None
    frequencies: tuple[float, ...] | None = None
    mode_kinds: tuple[str, ...] | None = None
    span_frequencies: tuple[tuple[float, ...], ...] | None = None
    n_dofs: int | None = None
    total_mass: float | None = None
    track_type: str | None = None
    rail_spacing: float | None = None
    other_nodes: tuple[int, ...] = ()
    other_coordinates: np.ndarray | None = field(default=None)

    def __post_init__(self):
        label = f"deck description {self.name!r}" if self.name else "deck description"
        put = object.__setattr__  # frozen: normalise the given sequences once, here
        put(self, "nodes", tuple(int(n) for n in self.nodes))
        put(self, "other_nodes", tuple(int(n) for n in self.other_nodes))
        n = len(self.nodes)
        if self.spans is not None:
            put(self, "spans", tuple((float(a), float(b)) for a, b in self.spans))
            for k, (a, b) in enumerate(self.spans):
                if not (math.isfinite(a) and math.isfinite(b) and b > a):
                    raise InputError(f"{label}: spans[{k}]: expected [s_start, s_end] with s_end > s_start, "
                                     f"got {[a, b]}")
        for key, count, source in (("coordinates", n, "nodes"), ("other_coordinates", len(self.other_nodes),
                                                                  "other_nodes")):
            value = getattr(self, key)
            if value is None:
                continue
            array = np.array(value, dtype=float)
            if array.shape != (count, 3):
                raise InputError(f"{label}: {key}: expected shape ({count}, 3) (one row per {source}), "
                                 f"got {array.shape}")
            put(self, key, _frozen_array(array, (3,)))
        if self.track_offsets is not None:
            put(self, "track_offsets", tuple(tuple(sorted(float(e) for e in row)) for row in self.track_offsets))
            if len(self.track_offsets) != n:
                raise InputError(f"{label}: track_offsets: expected {n} rows (one per deck node), "
                                 f"got {len(self.track_offsets)}")
        if self.node_span is not None:
            put(self, "node_span", tuple(int(s) for s in self.node_span))
            if len(self.node_span) != n:
                raise InputError(f"{label}: node_span: expected {n} values (one per deck node), "
                                 f"got {len(self.node_span)}")
        if self.frequencies is not None:
            put(self, "frequencies", tuple(float(f) for f in self.frequencies))
        if self.mode_kinds is not None:
            put(self, "mode_kinds", tuple(str(k) for k in self.mode_kinds))
        if self.span_frequencies is not None:
            put(self, "span_frequencies", tuple(tuple(float(f) for f in row) for row in self.span_frequencies))
            if len(self.span_frequencies) != len(self.spans or ()):
                raise InputError(f"{label}: span_frequencies: expected one list per span ({len(self.spans or ())}), "
                                 f"got {len(self.span_frequencies)}")
        if self.track_type is not None and self.track_type not in TRACK_TYPES:
            raise InputError(f"{label}: track_type: expected 'ballasted' or 'ballastless', got {self.track_type!r}")
        for key, kind in (("n_dofs", int), ("total_mass", float), ("rail_spacing", float)):
            if getattr(self, key) is not None:
                put(self, key, kind(getattr(self, key)))

    # ------------------------------------------------------------------ reading
    @property
    def x(self) -> np.ndarray | None:
        """x [m] of the deck nodes, None when the coordinates are unknown."""
        return None if self.coordinates is None else self.coordinates[:, 0]

    def columns(self, record_nodes: Sequence[int]) -> np.ndarray:
        """Indices into ``record_nodes`` of the deck nodes, in the order of ``nodes`` (deck nodes
        that are not recorded are left out; a node recorded twice is taken at its first place)."""
        first: dict[int, int] = {}
        for k, node in enumerate(record_nodes):
            first.setdefault(int(node), k)
        return np.array([first[n] for n in self.nodes if n in first], dtype=int)

    def recorded(self, record_nodes: Sequence[int]) -> np.ndarray:
        """Indices into ``nodes`` of the deck nodes that are recorded, in the order of :meth:`columns`."""
        present = {int(n) for n in record_nodes}
        return np.array([k for k, n in enumerate(self.nodes) if n in present], dtype=int)

    def record_node_x(self, record_nodes: Sequence[int]) -> np.ndarray | None:
        """x [m] of every record node (NaN where the description does not place it); None when no
        coordinates are known at all."""
        if self.coordinates is None and self.other_coordinates is None:
            return None
        known: dict[int, float] = {}
        if self.other_coordinates is not None:
            known.update(zip(self.other_nodes, self.other_coordinates[:, 0].tolist()))
        if self.coordinates is not None:
            known.update(zip(self.nodes, self.coordinates[:, 0].tolist()))
        return np.array([known.get(int(n), math.nan) for n in record_nodes], dtype=float)

    # ------------------------------------------------------------------ results-file layout
    def to_metadata(self, record_nodes: Sequence[int]) -> dict[str, Any]:
        """The ``Result.metadata["bridge_info"]`` dict of a run recording ``record_nodes`` (the
        layout results files have always had; keys of unknown facts are left out):

        ``name``, ``n_dofs``, ``total_mass``, ``frequencies``, ``mode_kinds``, ``spans``,
        ``track_type``, ``rail_spacing``; per record node ``record_node_x``, ``record_node_span``
        (-1 off the deck) and ``record_node_track_offsets`` ([] off the deck); ``deck_nodes``, the
        indices into ``record_nodes`` of the deck nodes in x order; ``span_frequencies``.
        """
        record = [int(n) for n in record_nodes]
        label = f"deck description {self.name!r}" if self.name else "deck description"
        position = {node: k for k, node in reversed(list(enumerate(self.nodes)))}
        info: dict[str, Any] = {}
        for key in ("name", "n_dofs", "total_mass"):
            if getattr(self, key) is not None:
                info[key] = getattr(self, key)
        if self.frequencies is not None:
            info["frequencies"] = list(self.frequencies)
        if self.mode_kinds is not None:
            info["mode_kinds"] = list(self.mode_kinds)
        if self.spans is not None:
            info["spans"] = [[a, b] for a, b in self.spans]
        for key in ("track_type", "rail_spacing"):
            if getattr(self, key) is not None:
                info[key] = getattr(self, key)
        xs = self.record_node_x(record)
        if xs is not None:
            placed = set(self.other_nodes) | (set(self.nodes) if self.coordinates is not None else set())
            unknown = [n for n in record if n not in placed]
            if unknown and self.coordinates is not None:
                raise InputError(f"{label}: record node {unknown[0]} is neither a deck node nor among other_nodes: "
                                 "its x is unknown (give its coordinates in other_nodes / other_coordinates)")
            info["record_node_x"] = [None if math.isnan(x) else float(x) for x in xs]
        if self.node_span is not None:
            info["record_node_span"] = [self.node_span[position[n]] if n in position else -1 for n in record]
        first: dict[int, int] = {}
        for k, n in enumerate(record):
            first.setdefault(n, k)
        cols = [k for k, n in enumerate(record) if n in position and first[n] == k]
        if xs is not None and self.coordinates is not None:
            cols.sort(key=lambda k: (xs[k], k))
        info["deck_nodes"] = cols
        if self.track_offsets is not None:
            info["record_node_track_offsets"] = [list(self.track_offsets[position[n]]) if n in position else []
                                                 for n in record]
        if self.span_frequencies is not None:
            info["span_frequencies"] = [list(row) for row in self.span_frequencies]
        return info

    @classmethod
    def from_metadata(cls, metadata, record_nodes: Sequence[int] | None = None) -> "DeckDescription":
        """The description stored in ``metadata["bridge_info"]`` (``metadata``: a Result's metadata
        dict) of a run recording ``record_nodes`` (default: nodes numbered by their column, as many
        as the per-record-node lists hold). Every malformed entry is an InputError naming the key.

        A file without ``deck_nodes`` takes every record node as a deck node, in record order;
        without per-node lists those facts stay unknown (None).
        """
        info = (metadata or {}).get("bridge_info") if isinstance(metadata, dict) or metadata is None else None
        if metadata is not None and not isinstance(metadata, dict):
            raise InputError(f"result metadata: expected a dict, got {type(metadata).__name__}")
        info = info or {}
        if not isinstance(info, dict):
            raise InputError(f"result metadata: bridge_info must be a dict, got {type(info).__name__}")
        per_node = {key: info.get(key) for key in ("record_node_x", "record_node_span", "record_node_track_offsets")}
        for key, value in per_node.items():
            if value is not None and not isinstance(value, (list, tuple, np.ndarray)):
                raise InputError(f"{_PREFIX}.{key}: expected a list (one value per record node), got {value!r}")
        if record_nodes is None:
            lengths = [len(v) for v in per_node.values() if v is not None]
            cols_given = info.get("deck_nodes")
            n_record = lengths[0] if lengths else (int(np.max(cols_given)) + 1 if cols_given else 0)
            record = list(range(n_record))
        else:
            record = [int(n) for n in record_nodes]
        n_record = len(record)
        cols = _deck_columns(info.get("deck_nodes"), n_record)
        xs = _per_record_node(info, "record_node_x", float, n_record)
        node_span = _per_record_node(info, "record_node_span", int, n_record)
        offsets = _track_offsets(info, n_record)
        in_deck = np.zeros(n_record, dtype=bool)
        in_deck[cols] = True
        other = np.flatnonzero(~in_deck)
        nan = np.full(cols.size, math.nan)
        return cls(
            name=None if info.get("name") is None else str(info["name"]),
            spans=_spans(info), nodes=tuple(record[k] for k in cols),
            coordinates=None if xs is None else np.column_stack([xs[cols], nan, nan]),
            track_offsets=None if offsets is None else tuple(tuple(offsets[k]) for k in cols),
            node_span=None if node_span is None else tuple(node_span[cols].tolist()),
            frequencies=_numbers(info, "frequencies"), mode_kinds=_kinds(info),
            span_frequencies=_read_span_frequencies(info), n_dofs=_scalar(info, "n_dofs", int),
            total_mass=_scalar(info, "total_mass", float), track_type=_track_type(info),
            rail_spacing=_scalar(info, "rail_spacing", float), other_nodes=tuple(record[k] for k in other),
            other_coordinates=None if xs is None else np.column_stack(
                [xs[other], np.full(other.size, math.nan), np.full(other.size, math.nan)]))


# ---------------------------------------------------------------------------------- reading helpers
def _deck_columns(raw, n_record: int) -> np.ndarray:
    if raw is None:
        return np.arange(n_record)
    try:
        cols = np.asarray(raw, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{_PREFIX}.deck_nodes: expected a list of integer indices into record_nodes, "
                         f"got {raw!r}") from None
    if cols.ndim != 1 or not np.all(cols == np.round(cols)):
        raise InputError(f"{_PREFIX}.deck_nodes: expected a list of integer indices into record_nodes, got {raw!r}")
    cols = cols.astype(int)
    if cols.size and (cols.min() < 0 or cols.max() >= n_record):
        raise InputError(f"{_PREFIX}.deck_nodes: indices must lie in [0, {n_record}) "
                         f"(they index record_nodes), got {cols.tolist()}")
    return cols


def _per_record_node(info: dict, key: str, dtype, n_record: int) -> np.ndarray | None:
    """``info[key]`` with one value per record node, or None if absent."""
    raw = info.get(key)
    if raw is None:
        return None
    try:
        # None (an unknown x) reads as NaN; for integers the float round trip checks integrality
        values = np.array([math.nan if v is None else v for v in raw], dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{_PREFIX}.{key}: expected numbers (one per record node), got {raw!r}") from None
    if values.shape != (n_record,):
        raise InputError(f"{_PREFIX}.{key}: expected {n_record} values (one per record node), "
                         f"got shape {values.shape}")
    if dtype is int:
        if not np.all(values == np.round(values)):
            raise InputError(f"{_PREFIX}.{key}: expected integers (one per record node), got {raw!r}")
        return values.astype(int)
    return values


def _track_offsets(info: dict, n_record: int) -> list | None:
    raw = info.get("record_node_track_offsets")
    if raw is None:
        return None
    if len(raw) != n_record:
        raise InputError(f"{_PREFIX}.record_node_track_offsets: expected {n_record} lists (one per record node), "
                         f"got {len(raw)}")
    try:
        return [[float(e) for e in row] for row in raw]
    except (TypeError, ValueError):
        raise InputError(f"{_PREFIX}.record_node_track_offsets: expected lists of eccentricities [m], "
                         f"got {raw!r}") from None


def _spans(info: dict) -> tuple | None:
    raw = info.get("spans")
    if raw is None:
        return None
    out = []
    for k, span in enumerate(raw):
        try:
            ok = len(span) == 2 and float(span[1]) > float(span[0])
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise InputError(f"{_PREFIX}.spans[{k}]: expected [x_start, x_end] with x_end > x_start, got {span!r}")
        out.append((float(span[0]), float(span[1])))
    return tuple(out)


def _numbers(info: dict, key: str) -> tuple | None:
    raw = info.get(key)
    if raw is None:
        return None
    try:
        return tuple(float(v) for v in raw)
    except (TypeError, ValueError):
        raise InputError(f"{_PREFIX}.{key}: expected a list of numbers, got {raw!r}") from None


def _kinds(info: dict) -> tuple | None:
    raw = info.get("mode_kinds")
    if raw is None:
        return None
    if isinstance(raw, str) or not all(isinstance(k, str) for k in raw):
        raise InputError(f"{_PREFIX}.mode_kinds: expected a list of mode types (strings), got {raw!r}")
    return tuple(raw)


def _read_span_frequencies(info: dict) -> tuple | None:
    raw = info.get("span_frequencies")
    if raw is None:
        return None
    bounds = _spans(info) or ()
    if len(raw) != len(bounds):
        raise InputError(f"{_PREFIX}.span_frequencies: expected one list per span ({len(bounds)}), got {len(raw)}")
    try:
        return tuple(tuple(float(f) for f in row) for row in raw)
    except (TypeError, ValueError):
        raise InputError(f"{_PREFIX}.span_frequencies: expected lists of frequencies [Hz], got {raw!r}") from None


def _scalar(info: dict, key: str, kind):
    raw = info.get(key)
    if raw is None:
        return None
    try:
        return kind(raw)
    except (TypeError, ValueError):
        raise InputError(f"{_PREFIX}.{key}: expected a number, got {raw!r}") from None


def _track_type(info: dict) -> str | None:
    kind = info.get("track_type")
    if kind is not None and kind not in TRACK_TYPES:
        raise InputError(f"{_PREFIX}.track_type: expected 'ballasted' or 'ballastless', got {kind!r}")
    return kind


# ---------------------------------------------------------------------------------- the own FE model
def describe_track_lines(track_lines, coordinates, *, name: str | None = None, spans=None, supported=(),
                         frequencies=None, mode_kinds=None, n_dofs: int | None = None,
                         total_mass: float | None = None, track_type: str | None = None,
                         rail_spacing: float | None = None, other_nodes: Sequence[int] = ()) -> DeckDescription:
    """A :class:`DeckDescription` from the geometry of any bridge model (the own FE model, imported
    matrices or modes, an external program): its ``track_lines`` (:class:`trainbridge.bridge.TrackLine`,
    nodes in the direction of travel) and node ``coordinates`` [m] (an ``(n_nodes, 3)`` array indexed
    by node id, or a mapping node -> (x, y, z)).

    The deck nodes are the track-line nodes, line by line without repeats, with the eccentricities
    of the lines through them. ``spans`` [[s_start, s_end], ...] along the track abscissa as given,
    or derived (:func:`derived_spans`) from the ``supported`` nodes (vertically supported) and the
    joints between decks; each deck node's span is the one holding the midpoint of its track segment
    (the next along the line, or the previous at the line's end or a joint), taken on the first
    line through it. ``other_nodes``: nodes off the track whose coordinates are carried too.
    """
    lines = tuple(track_lines)
    nodes = list(dict.fromkeys(int(n) for line in lines for n in line.nodes))
    if spans is None:
        spans = derived_spans(lines, coordinates, {int(n) for n in supported})
    spans = tuple((float(a), float(b)) for a, b in spans)
    span_of: dict[int, int] = {}
    for line in reversed(lines):  # the first line through a node decides
        span_of.update(zip((int(n) for n in line.nodes), _segment_spans(line, coordinates, spans).tolist()))
    on_track = set(nodes)
    other = [int(n) for n in other_nodes if int(n) not in on_track]
    offsets: dict[int, set[float]] = {n: set() for n in nodes}
    for line in lines:
        for n in line.nodes:
            offsets[int(n)].add(float(line.eccentricity))
    return DeckDescription(
        name=name, spans=spans, nodes=tuple(nodes), coordinates=_points(coordinates, nodes),
        track_offsets=tuple(tuple(sorted(offsets[n])) for n in nodes),
        node_span=tuple(span_of[n] for n in nodes), frequencies=frequencies, mode_kinds=mode_kinds, n_dofs=n_dofs,
        total_mass=total_mass, track_type=track_type, rail_spacing=rail_spacing, other_nodes=tuple(other),
        other_coordinates=_points(coordinates, other))


def describe_frame_bridge(bridge, *, vertical_supports: Sequence[int], vertical_links, elements,
                          spans=None, n_modes: int = N_SUMMARY_MODES, track_type: str | None = None,
                          rail_spacing: float | None = None, span_frequencies: bool | None = None) -> DeckDescription:
    """The :class:`DeckDescription` of a :class:`trainbridge.Bridge` (called by
    ``Bridge.deck_description``, which passes what only the model knows):

    - ``vertical_supports``: nodes whose ``uz`` is fixed or sprung to ground;
    - ``vertical_links``: ``(k, 2)`` node pairs joined by a spring with vertical stiffness (a bearing
      joining a deck node to a node off the track lines, e.g. a pier top, supports the deck there);
    - ``elements``: ``(e, 2)`` node pairs of the beam elements (which decks are one structure).

    The geometry as :func:`describe_track_lines`; ``n_modes`` lowest modes, more (doubling, at most
    :data:`MAX_CUTOFF_MODES`) until three distinct vertical frequencies are found for the EN 1990
    A2.4.4.2.1 cut-off max(30 Hz, 1.5 f1, f3). ``span_frequencies``: compute each span's own
    vertical frequencies (True), not (False), or when the spans are separate decks (None: more than
    one span and no beam element joins two of them, a chain of simply supported spans).
    """
    lines = bridge.track_lines
    on_track = {int(n) for line in lines for n in line.nodes}
    supported = {int(n) for n in vertical_supports}
    for i, j in np.asarray(vertical_links, dtype=int).reshape(-1, 2):
        if (i in on_track) != (j in on_track):
            supported.add(int(i) if i in on_track else int(j))
    frequencies, kinds = _cutoff_modes(bridge, n_modes)
    deck = describe_track_lines(
        lines, bridge.node_coordinates, name=bridge.name, spans=spans, supported=supported, frequencies=frequencies,
        mode_kinds=kinds, n_dofs=int(bridge.n_dofs), total_mass=float(bridge.total_mass), track_type=track_type,
        rail_spacing=rail_spacing, other_nodes=sorted(set(range(bridge.n_nodes)) - on_track))
    n_spans = len(deck.spans)
    if span_frequencies is None:
        span_frequencies = n_spans > 1 and _separate_decks(bridge.n_nodes, elements, deck.nodes, deck.node_span,
                                                           n_spans)
    if not span_frequencies:
        return deck
    n_max = min(bridge.n_dofs - 1, max(MAX_CUTOFF_MODES, 16 * n_spans))
    return replace(deck, span_frequencies=_vertical_frequencies_per_span(bridge, deck.nodes, deck.node_span,
                                                                         n_spans, n_max))


def _points(coordinates, nodes: Sequence[int]) -> np.ndarray:
    """(len(nodes), 3) coordinates [m] of ``nodes`` from an array indexed by node id or a mapping."""
    if hasattr(coordinates, "keys"):
        missing = [n for n in nodes if n not in coordinates]
        if missing:
            raise InputError(f"deck description: node {missing[0]} has no coordinates")
        return np.array([coordinates[n] for n in nodes], dtype=float).reshape(-1, 3)
    xyz = np.asarray(coordinates, dtype=float)
    if xyz.ndim != 2 or xyz.shape[1] != 3:
        raise InputError(f"deck description: coordinates: expected shape (n_nodes, 3), got {xyz.shape}")
    index = np.asarray(nodes, dtype=int)
    if index.size and (index.min() < 0 or index.max() >= len(xyz)):
        bad = int(index[(index < 0) | (index >= len(xyz))][0])
        raise InputError(f"deck description: node {bad} is not among the {len(xyz)} nodes with coordinates")
    return xyz[index].reshape(-1, 3)


def track_abscissae(line, coordinates) -> np.ndarray:
    """Track abscissa s [m] of every node of ``line``: its start plus the lengths of the elements
    before it (a joint between decks adds nothing), as the engine lays the line out."""
    xyz = _points(coordinates, line.nodes)
    steps = np.linalg.norm(np.diff(xyz, axis=0), axis=1)
    return line.start_abscissa + np.concatenate([[0.0], np.cumsum(steps)])


def _coincident(xyz: np.ndarray) -> np.ndarray:
    """(n - 1,) consecutive nodes at one place: the engine's joint test |a - b| <= 1e-9 (1 + |a|)."""
    gap = np.linalg.norm(np.diff(xyz, axis=0), axis=1)
    return gap <= 1e-9 * (1.0 + np.linalg.norm(xyz[:-1], axis=1))


def derived_spans(lines, coordinates, supported) -> tuple[tuple[float, float], ...]:
    """Spans between consecutive deck boundaries along the track abscissa: vertically supported
    track nodes and joints between decks, over every track line (lines of one deck share them)."""
    bounds = []
    for line in lines:
        s = track_abscissae(line, coordinates)
        at = np.array([n in supported for n in line.nodes])
        joint = _coincident(_points(coordinates, line.nodes))
        at[:-1] |= joint
        at[1:] |= joint
        bounds.append(s[at])
    s = np.sort(np.concatenate(bounds)) if bounds else np.zeros(0)
    if s.size == 0:
        return ()
    # one boundary per place: the two nodes of a joint (and lines sharing a support) agree to rounding
    distinct = np.concatenate([[True], np.diff(s) > 1e-9 * (1.0 + np.abs(s[1:]))])
    s = s[distinct]
    return tuple((float(a), float(b)) for a, b in zip(s[:-1], s[1:]))


def _segment_spans(line, coordinates, spans) -> np.ndarray:
    """Per node of ``line``, the span holding the midpoint of its track segment: the next one along
    the line, or the previous one at the line's end or a joint between decks; -1 outside the spans."""
    s = track_abscissae(line, coordinates)
    joint = _coincident(_points(coordinates, line.nodes))
    has_next = np.append(~joint, False)
    has_previous = np.insert(~joint, 0, False)
    mid = np.full(s.size, math.nan)
    mid[1:][has_previous[1:]] = 0.5 * (s[1:] + s[:-1])[has_previous[1:]]
    mid[:-1][has_next[:-1]] = 0.5 * (s[:-1] + s[1:])[has_next[:-1]]  # the next segment has priority
    if not spans:
        return np.full(s.size, -1, dtype=int)
    bounds = np.asarray(spans, dtype=float)
    start, end = bounds[:, 0], bounds[:, 1]
    if np.all(start[1:] > start[:-1]) and np.all(start[1:] >= end[:-1]):
        # ordered spans that do not overlap (every derived set): a binary search per node, O(n log m)
        # instead of the (n_nodes, n_spans) table; on a shared end the first span holds it, as below
        k = np.searchsorted(start, mid, side="right") - 1
        previous = np.maximum(k - 1, 0)
        k = np.where((k > 0) & (mid <= end[previous]), previous, k)
        holds = (k >= 0) & (mid <= end[np.maximum(k, 0)])
        return np.where(holds, k, -1)
    inside = (mid[:, None] >= start[None, :]) & (mid[:, None] <= end[None, :])
    return np.where(inside.any(axis=1), np.argmax(inside, axis=1), -1)


def _cutoff_modes(bridge, n_modes: int) -> tuple[tuple[float, ...], tuple[str, ...]]:
    """The lowest ``n_modes`` modes, more until three distinct vertical frequencies (the member's
    f1..f3 of the EN 1990 A2.4.4.2.1 cut-off; identical spans repeat each one) or
    :data:`MAX_CUTOFF_MODES`."""
    if not isinstance(n_modes, (int, np.integer)) or n_modes < 1:
        raise InputError(f"deck description: n_modes must be a positive integer, got {n_modes!r}")
    n_max = min(bridge.n_dofs - 1, max(MAX_CUTOFF_MODES, int(n_modes)))
    n = min(int(n_modes), n_max)
    parts = _parts(bridge)
    if parts is not None:
        from trainbridge._block_modes import lowest_modes

        def modes_of(k):
            return lowest_modes(parts, k)
    else:
        def modes_of(k):
            modes = bridge.modes(k)
            return modes.frequencies, modes.kinds
    frequencies, kinds = modes_of(n)
    while n < n_max and member_frequencies(
            [f for f, k in zip(frequencies, kinds) if k == "vertical"]).size < 3:
        n = min(2 * n, n_max)
        frequencies, kinds = modes_of(n)
    return tuple(float(f) for f in frequencies), tuple(str(k) for k in kinds)


def _parts(bridge):
    """The distinct uncoupled parts of ``bridge`` (:func:`trainbridge._block_modes.parts_of`)."""
    from trainbridge._block_modes import parts_of

    return parts_of(bridge.model)


def _separate_decks(n_nodes: int, elements, nodes, node_span, n_spans: int) -> bool:
    """True when no chain of beam elements joins the deck nodes of two spans (each span its own deck)."""
    import scipy.sparse
    from scipy.sparse.csgraph import connected_components

    pairs = np.asarray(elements, dtype=int).reshape(-1, 2)
    if pairs.size == 0:
        return False  # the structure is not known element by element: no claim
    graph = scipy.sparse.coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n_nodes, n_nodes))
    _, component = connected_components(graph, directed=False)
    owners: dict[int, set[int]] = {}
    for node, span in zip(nodes, node_span):
        if span >= 0:
            owners.setdefault(int(component[node]), set()).add(span)
    spans_seen = set().union(*owners.values()) if owners else set()
    return len(spans_seen) == n_spans and all(len(group) == 1 for group in owners.values())


def _vertical_frequencies_per_span(bridge, nodes, node_span, n_spans: int, n_max: int) -> tuple[tuple[float, ...], ...]:
    """The vertical frequencies [Hz] of each simply supported span (the member of EN 1990
    A2.4.4.2.1 whose deck acceleration is filtered to its own max(30 Hz, 1.5 f1, f3)).

    A vertical mode belongs to the span that holds at least half of its vertical kinetic energy
    ``φ·(M φ)`` over the ``uz``/``ry`` DOFs of the span's deck nodes. Modes of one frequency
    (relative 1e-6; identical spans) are taken together, each span counting the sum of its
    shares: for a group of mass-normalised modes that sum does not depend on how the solver
    mixed them, and each of k identical spans gets one mode's worth. Modes are added until
    each span has three vertical frequencies or ``n_max`` modes are computed.
    """
    dof_map = np.asarray(bridge.model.dof_map).reshape(-1, 6)
    vertical = dof_map[:, [2, 4]].ravel()
    vertical = vertical[vertical >= 0]
    nodes = np.asarray(nodes, dtype=int)
    node_span = np.asarray(node_span, dtype=int)
    span_dofs = []
    for s in range(n_spans):
        dofs = dof_map[nodes[node_span == s]][:, [2, 4]].ravel()
        span_dofs.append(dofs[dofs >= 0])
    parts = _parts(bridge)
    if parts is not None:
        return _part_frequencies_per_span(parts, vertical, span_dofs)
    mass = bridge.mass_matrix()
    n_modes = min(MAX_CUTOFF_MODES, n_max)
    while True:
        modes = bridge.modes(n_modes)
        out: list[list[float]] = [[] for _ in range(n_spans)]
        keep = [j for j, k in enumerate(modes.kinds) if k == "vertical"]
        energy = modes.shapes * (mass @ modes.shapes)  # (n_free, n_modes)
        j = 0
        while j < len(keep):
            group = [keep[j]]
            while j + len(group) < len(keep) and \
                    modes.frequencies[keep[j + len(group)]] <= modes.frequencies[keep[j]] * (1 + SAME_FREQUENCY):
                group.append(keep[j + len(group)])
            j += len(group)
            share = [sum(energy[d, g].sum() / energy[vertical, g].sum() for g in group) for d in span_dofs]
            for s, value in enumerate(share):
                if value >= 0.5:
                    out[s].append(float(modes.frequencies[group[0]]))
        if min(len(f) for f in out) >= 3 or n_modes >= n_max:
            return tuple(tuple(f) for f in out)
        n_modes = min(2 * n_modes, n_max)


def _part_frequencies_per_span(parts, vertical, span_dofs) -> tuple[tuple[float, ...], ...]:
    """:func:`_vertical_frequencies_per_span` on a model of uncoupled parts: every mode lives in
    one occurrence of one part, so a span's share of a mode is taken within that occurrence, by
    the same rule (at least half the vertical kinetic energy, modes of one frequency together);
    each distinct part gets modes until each of its spans has three vertical frequencies."""
    n_spans = len(span_dofs)
    out: list[list[float]] = [[] for _ in range(n_spans)]
    for part in parts:
        # per occurrence: local positions of the part's vertical DOFs and of each span's DOFs in it
        local = []
        for dofs in part.instances:
            spans_here = []
            for s, sd in enumerate(span_dofs):
                pos = np.searchsorted(dofs, sd)
                inside = (pos < dofs.size) & (dofs[np.minimum(pos, dofs.size - 1)] == sd)
                if inside.any():
                    spans_here.append((s, pos[inside]))
            vpos = np.searchsorted(dofs, vertical)
            vin = (vpos < dofs.size) & (dofs[np.minimum(vpos, dofs.size - 1)] == vertical)
            local.append((spans_here, vpos[vin]))
        if not any(spans for spans, _ in local):
            continue
        k = 12
        while True:
            part.solve(k)
            found = _assign_part_modes(part, local)
            enough = all(len(found[i].get(s, ())) >= 3 for i, (spans, _) in enumerate(local) for s, _ in spans)
            limit = part.n if part.n <= 400 else part.n - 1
            if enough or part.frequencies.size >= limit:
                break
            k = min(2 * k, limit)
        for i, (spans, _) in enumerate(local):
            for s, _ in spans:
                out[s].extend(found[i].get(s, ()))
    # what the whole-model rule reports: the span's vertical frequencies among the lowest
    # MAX_CUTOFF_MODES modes of the model, and at least its first three
    from trainbridge._block_modes import lowest_modes

    n_first = min(MAX_CUTOFF_MODES, sum(part.n * len(part.instances) for part in parts) - 1)
    limit = float(lowest_modes(parts, n_first)[0][-1]) * (1 + SAME_FREQUENCY)
    kept = []
    for f in out:
        f = sorted(f)
        kept.append(tuple(x for i, x in enumerate(f) if i < 3 or x <= limit))
    return tuple(kept)


def _assign_part_modes(part, local) -> list[dict[int, list[float]]]:
    keep = [j for j, kind in enumerate(part.kinds) if kind == "vertical"]
    energy = part.shapes * (part.M @ part.shapes)
    f = part.frequencies
    groups = []
    j = 0
    while j < len(keep):
        group = [keep[j]]
        while j + len(group) < len(keep) and f[keep[j + len(group)]] <= f[keep[j]] * (1 + SAME_FREQUENCY):
            group.append(keep[j + len(group)])
        j += len(group)
        groups.append(group)
    found = []
    for spans, vpos in local:
        here: dict[int, list[float]] = {}
        for group in groups:
            total = energy[np.ix_(vpos, group)].sum(axis=0)
            for s, pos in spans:
                share = float(np.sum(energy[np.ix_(pos, group)].sum(axis=0) / total))
                if share >= 0.5:
                    here.setdefault(s, []).append(float(f[group[0]]))
        found.append(here)
    return found


__all__ = ["DeckDescription", "MAX_CUTOFF_MODES", "N_SUMMARY_MODES", "TRACK_TYPES", "derived_spans",
           "describe_frame_bridge", "describe_track_lines", "en1990_cutoff_frequency", "member_frequencies",
           "track_abscissae"]
