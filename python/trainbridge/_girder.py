"""The parametric girder of :meth:`trainbridge.bridge.Bridge.girder`: a chain of simply supported
spans or one continuous girder along +X, with its bearings, piers and track line."""

from __future__ import annotations

import math
from typing import Callable, Sequence

import numpy as np

from trainbridge._bridge_types import Section, is_real
from trainbridge.errors import InputError


def build_girder(make: Callable, spans: Sequence[float], elements_per_span: int, section: Section | None,
                 continuous: bool, bearing_stiffness: dict | None, pier_stiffness: dict | None,
                 track_eccentricity: float, track_height: float, half_gauge: float, name: str, x0: float):
    """The girder as :meth:`Bridge.girder` describes it (every argument checked), built on the empty
    bridge ``make(name)``; returns the bridge and its layout (the span lengths, continuous)."""
    raw = np.atleast_1d(np.asarray(spans, dtype=object))
    if spans is None or raw.ndim != 1 or not all(is_real(s) for s in raw):
        raise InputError(f"spans: expected a list of span lengths [m], got {spans!r}")
    spans = [float(s) for s in raw]
    if not spans or any(not (math.isfinite(s) and s > 0) for s in spans):
        raise InputError(f"spans: expected positive lengths [m], got {spans}")
    if isinstance(elements_per_span, bool) or not isinstance(elements_per_span, (int, np.integer)) \
            or elements_per_span < 1:
        raise InputError(f"elements_per_span: expected a positive integer, got {elements_per_span!r}")
    if section is None:
        raise InputError("girder: a section is required")
    for key, value in (("x0", x0), ("track_eccentricity", track_eccentricity), ("track_height", track_height),
                       ("half_gauge", half_gauge)):
        if not (is_real(value) and math.isfinite(value)):
            raise InputError(f"girder {key}: expected a finite number [m], got {value!r}")
    bridge = make(name)
    bearing, pier = {}, {}
    for what, given, out in (("bearing_stiffness", bearing_stiffness, bearing),
                             ("pier_stiffness", pier_stiffness, pier)):
        for key, value in (given or {}).items():
            if not (is_real(value) and math.isfinite(value) and value > 0):
                raise InputError(f"girder {what}[{key!r}]: expected a positive finite stiffness [N/m], got {value!r} "
                                 f"(leave the key out for a rigid restraint)")
            out[key] = float(value)
    for key in list(bearing) + list(pier):
        if key not in ("ux", "uy", "uz"):
            raise InputError(f"bearing/pier stiffness: unknown key {key!r}; expected 'ux', 'uy' or 'uz'")
    ne = int(elements_per_span)
    x = x0
    track_nodes: list[int] = []
    supports: list[tuple[int, float, bool, bool]] = []  # (node, x, longitudinally fixed, interior)
    previous_end = None
    for k, length in enumerate(spans):
        xs = x + length * np.arange(ne + 1) / ne
        if continuous and previous_end is not None:
            ids = np.concatenate([[previous_end], bridge.add_nodes(np.column_stack([xs[1:], 0 * xs[1:], 0 * xs[1:]]))])
        else:
            ids = bridge.add_nodes(np.column_stack([xs, 0 * xs, 0 * xs]))
        bridge.add_beams(np.column_stack([ids[:-1], ids[1:]]), section)
        if continuous:
            if previous_end is None:
                supports.append((int(ids[0]), float(xs[0]), True, False))
            supports.append((int(ids[-1]), float(xs[-1]), False, k < len(spans) - 1))
            track_nodes.extend(ids[1:].tolist() if track_nodes else ids.tolist())
        else:
            supports.append((int(ids[0]), float(xs[0]), True, k > 0))
            supports.append((int(ids[-1]), float(xs[-1]), False, k < len(spans) - 1))
            track_nodes.extend(ids.tolist())
        previous_end = int(ids[-1])
        x += length
    pier_tops: dict[float, int] = {}
    for node, xn, longitudinal, interior in supports:
        restrained = ["uy", "uz"] + (["ux"] if longitudinal else [])
        bridge.fix(node, "rx")  # fork support: no twist at the bearing
        if pier and interior:
            top = pier_tops.get(round(xn, 9))
            if top is None:
                top = bridge.add_node(xn, 0.0, 0.0)
                pier_tops[round(xn, 9)] = top
                bridge.add_spring(top, None, stiffness={k: v for k, v in pier.items()}, name=f"pier at x={xn:g}")
                bridge.fix(top, ["rx", "ry", "rz"] + [d for d in ("ux", "uy", "uz") if d not in pier])
            bridge.add_spring(node, top, stiffness={d: bearing.get(d, 1e10) for d in restrained},
                              name=f"bearing at x={xn:g}")
            continue
        rigid = [d for d in restrained if d not in bearing]
        if rigid:
            bridge.fix(node, rigid)
        sprung = {d: bearing[d] for d in restrained if d in bearing}
        if sprung:
            bridge.add_spring(node, None, stiffness=sprung, name=f"bearing at node {node}")
    bridge.add_track_line(track_nodes, start_abscissa=x0, eccentricity=track_eccentricity, height=track_height,
                          half_gauge=half_gauge, name="track")
    return bridge, (tuple(spans), bool(continuous))
