"""Peak values of one run and their envelope over a speed sweep.

:func:`peaks` gives the peak of every index of one :class:`trainbridge.Result` under the names of
the index registry (:mod:`trainbridge.indices.registry`), the values :func:`check_result` checks;
:func:`sweep_envelope` stacks them over the runs of a sweep into an
``xarray.Dataset`` on the dimension ``speed`` [m/s] (coordinate ``speed_kmh`` too), each variable
with its ``limit``, ``unit`` and ``standard`` attributes, the resonance speeds ``v_i = f0·D/i``
and the speed margin 0.2 of EN 1991-2 6.4.6.2(1) (speeds up to 1.2 × the maximum line speed).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from trainbridge.errors import InputError
from trainbridge.indices import checks, deck
from trainbridge.indices._common import deck_of, train_info
from trainbridge.indices.registry import BY_NAME, INDICES, Evaluation, is_moving_force_run

#: EN 1991-2 6.4.6.2(1): the speeds analysed reach 1.2 × the maximum line speed.
SPEED_MARGIN = 0.2

#: Peak name -> (unit, the standard it refers to), from the index registry.
PEAKS: dict[str, tuple[str, str]] = {i.name: (i.unit, i.standard("EN")) for i in INDICES}

#: Indices whose limit can differ between the cases of a sweep (the governing span or wheelset,
#: the run speed's twist class; ``Index.case_limits`` of the registry): :func:`peaks` gives each
#: case's ``<name>_limit`` too, and the envelope keeps it per speed.
CASE_LIMITS = tuple(i.name for i in INDICES if i.case_limits is not None)

#: Peaks of the vehicles (running safety, comfort): not applicable to a train of moving forces.
VEHICLE_PEAKS = tuple(i.name for i in INDICES if "vehicle" in i.needs)


def _standard(name: str, code: str) -> str:
    return BY_NAME[name].standard(code)


def _evaluations(result, code=None, limits=None, line_speed=None) -> dict:
    """name -> Evaluation (None where the result lacks the input or the model cannot produce it)."""
    settings = checks.run_settings(result, code, limits, line_speed)
    out: dict[str, Evaluation | None] = {}
    for idx in INDICES:
        if idx.applicable(result) is not None:
            out[idx.name] = None
            continue
        try:
            out[idx.name] = checks.evaluate(idx, result, settings)
        except InputError:
            out[idx.name] = None
    return out


def peaks(result) -> dict[str, float]:
    """Peak of every index of ``result``: the value :func:`~trainbridge.indices.check_result`
    reports (the same evaluation, under the result's own ``metadata["checks"]``), NaN where the
    result lacks the input (no record nodes, no floor points, no static pass, no deck description)
    or where the model cannot produce the index (vehicle indices of moving forces, lateral indices
    of planar vehicles: not applicable, never 0). For :data:`CASE_LIMITS` also ``<name>_limit``,
    the limit that applies where the value occurs (NaN where none is known)."""
    return _values(_evaluations(result))


def _values(evaluations: dict) -> dict[str, float]:
    """:func:`peaks` of the evaluations of :func:`_evaluations`."""
    out, limits = {}, {}
    for name, evaluation in evaluations.items():
        out[name] = math.nan if evaluation is None else float(evaluation.value)
        if name in CASE_LIMITS:
            limits[f"{name}_limit"] = math.nan if evaluation is None else float(evaluation.limit)
    out.update(limits)
    return out


def _nanmax(a) -> float:
    a = np.asarray(a, dtype=float)
    return float(np.nanmax(a)) if a.size and np.any(~np.isnan(a)) else math.nan


def peak_places(result) -> dict[str, tuple[float, float, float]]:
    """name -> (value, x [m], time [s]) of every index of ``result``: the value of :func:`peaks`
    and where (track abscissa) and when it occurs, from the same evaluation (the governing place
    of the check: for the wheelset lateral force the wheelset of the largest Prud'homme
    utilisation, for the deflection the span of the largest L/n utilisation). NaN where the index
    is not applicable, the result lacks its input, or it has no place or time (rms, ratios)."""
    return _places(_evaluations(result))


def peaks_and_places(result) -> tuple[dict[str, float], dict[str, tuple[float, float, float]]]:
    """:func:`peaks` and :func:`peak_places` of ``result`` from one evaluation of each index (what
    a sweep case stores: the values, the case limits, and where and when each value occurs)."""
    evaluations = _evaluations(result)
    return _values(evaluations), _places(evaluations)


def _places(evaluations: dict) -> dict[str, tuple[float, float, float]]:
    """:func:`peak_places` of the evaluations of :func:`_evaluations`."""
    out = {}
    for name, evaluation in evaluations.items():
        if evaluation is None:
            out[name] = (math.nan, math.nan, math.nan)
        else:
            out[name] = (float(evaluation.value), float(evaluation.x), float(evaluation.time))
    return out


def _limits_for(result, code: str, limits: dict | None, line_speed) -> dict[str, float]:
    """Limit of every peak for the envelope's attributes from ``result``'s metadata and static
    loads (:meth:`~trainbridge.indices.registry.Index.limit_for`; NaN where the code sets none
    or the result lacks what the limit depends on)."""
    settings = checks.run_settings(result, code, limits, line_speed)
    parameters = {i.name: settings["limits"].get(i.limit_name) if i.limit_name else None for i in INDICES}
    return {i.name: i.limit_for(result, settings["code"], parameters[i.name], line_speed=settings["line_speed"])
            for i in INDICES}


def _case_limits(rows, speeds, reference, code, limits, line_speed, name: str, reference_limit: float) -> np.ndarray:
    """Per-case limits of a :data:`CASE_LIMITS` index: the ones the cases stored when the check is
    the cases' own (same code and limits), else recomputed for ``code``/``limits``: the twist class
    of each case's speed (or the line speed), Prud'homme scaled by the new alpha, the deflection
    from ``reference``."""
    own = checks.run_settings(reference)
    asked = checks.run_settings(reference, code, limits, line_speed)
    stored = np.array([float(row.get(f"{name}_limit", math.nan)) for row in rows])
    same = all(own[key] == asked[key] for key in ("code", "limits", "line_speed"))
    if same and np.isfinite(stored).all():
        return stored
    case_limits = BY_NAME[name].case_limits
    assert case_limits is not None  # name is one of CASE_LIMITS
    per_case = case_limits(stored, speeds, own, asked)
    return np.full(len(rows), reference_limit) if per_case is None else per_case


def _first_vertical_frequency(deck) -> float | None:
    freqs = list(deck.frequencies or ())
    kinds = list(deck.mode_kinds or ())
    if kinds and len(kinds) == len(freqs):
        vertical = [f for f, k in zip(freqs, kinds) if k == "vertical"]
        return min(vertical) if vertical else None
    return min(freqs) if freqs else None


def sweep_envelope(results, code: str | None = None, limits: dict | None = None, line_speed: float | None = None,
                   n_resonances: int = 4):
    """The peaks of every run of a speed sweep as an ``xarray.Dataset`` on dimension ``speed``.

    ``results``: Result objects or paths of results files (loaded with ``Result.load``), one per
    speed (distinct speeds; sorted here). ``code``/``limits``/``line_speed`` default to the first
    result's ``metadata["checks"]``. Each variable (a :data:`PEAKS` name) has attributes
    ``limit`` (NaN if none applies), ``unit`` and ``standard``. Dataset attributes:
    ``resonance_speeds`` [m/s], ``f_i·D/i`` for i = 1..n_resonances with f0 the first vertical
    frequency (``bridge_info``) and D the coach length (``train_info.coach_length``), [] when
    either is unknown; ``speed_margin`` 0.2; ``code``; and, with a line speed, ``line_speed`` and
    ``max_design_speed`` = 1.2 × line speed with ``covers_design_speed`` (1 if the sweep reaches
    it; EN 1991-2 6.4.6.2(1)).
    """
    from trainbridge.results import Result

    # One result in memory at a time (a sweep's files can be large); the first is kept as the
    # reference of the metadata and the limits.
    speeds, table, first = [], [], None
    for item in results:
        run = Result.load(item) if isinstance(item, (str, Path)) else item
        speeds.append(float(run.speed))
        table.append(peaks(run))
        first = run if first is None else first
    if first is None:
        raise InputError("sweep_envelope: no results given")
    return envelope_from_peaks(speeds, table, first, code=code, limits=limits, line_speed=line_speed,
                               n_resonances=n_resonances)


def envelope_from_peaks(speeds, table, reference, code: str | None = None, limits: dict | None = None,
                        line_speed: float | None = None, n_resonances: int = 4):
    """The envelope Dataset of :func:`sweep_envelope` from already computed :func:`peaks` rows
    (``table[k]`` at ``speeds[k]`` [m/s]), with ``reference`` one Result of the sweep for the
    metadata and the limits (for sweeps whose peaks were computed where the runs were)."""
    import xarray as xr

    speeds = np.asarray(speeds, dtype=float)
    if len(speeds) != len(table) or not len(speeds):
        raise InputError(f"sweep_envelope: expected one peaks row per speed, got {len(table)} rows for "
                         f"{len(speeds)} speeds")
    if len(np.unique(speeds)) != len(speeds):
        raise InputError(f"sweep_envelope: repeated speeds {sorted(speeds.tolist())} (one result per speed expected)")
    order = np.argsort(speeds)
    speeds = speeds[order]
    table = [table[k] for k in order]
    first = reference
    meta = (first.metadata or {}).get("checks") or {}
    code = code if code is not None else meta.get("code", "EN")
    merged = dict(meta.get("limits") or {})
    merged.update(limits or {})
    line_speed = line_speed if line_speed is not None else meta.get("line_speed")
    limit_values = _limits_for(first, code, merged, line_speed)
    checked = {i.name for i in checks.checked_indices(code, checks.thresholds(code, merged))}
    data_vars = {}
    for idx in INDICES:
        name = idx.name
        # checked: 1 if the code's set (with the overrides) checks this peak, so that a check of the
        # envelope reports it as not evaluated when the runs or the limit lack what it needs
        attrs: dict[str, Any] = {"limit": limit_values[name], "unit": idx.unit, "standard": idx.standard(code),
                 "checked": int(name in checked), "quantity": idx.quantity, "evaluated_on": idx.evaluated_on}
        reason = idx.applicable(first)
        if reason is not None:  # NaN with its status, never 0 (docs/conventions.md)
            attrs.update(status="not applicable", not_applicable=reason)
        values = np.array([float(row.get(name, math.nan)) for row in table], dtype=float)
        if name in CASE_LIMITS:
            per_case = _case_limits(table, speeds, first, code, merged, line_speed, name, limit_values[name])
            if np.isfinite(per_case).any():
                attrs["limit"] = float(np.nanmin(per_case))  # the lowest, for a figure's limit line
            data_vars[f"{name}_limit"] = xr.DataArray(per_case, dims=("speed",), attrs={
                "unit": idx.unit, "long_name": f"limit of {name} where its value occurs, per speed"})
        data_vars[name] = xr.DataArray(values, dims=("speed",), attrs=attrs)
    first_deck = deck_of(first)
    f0 = _first_vertical_frequency(first_deck)
    coach = train_info(first).get("coach_length")
    resonances = deck.resonance_speeds(f0, float(coach), n_resonances) if f0 and coach else []
    attrs = {"resonance_speeds": resonances, "resonance_orders": list(range(1, len(resonances) + 1)),
             "speed_margin": SPEED_MARGIN, "code": code,
             "resonance_frequency": float(f0) if f0 else math.nan,
             "coach_length": float(coach) if coach else math.nan,
             "bridge": str(first_deck.name or ""), "train": str(train_info(first).get("name", "")),
             "moving_forces": int(is_moving_force_run(first))}
    if line_speed is not None:
        attrs["line_speed"] = float(line_speed)
        attrs["max_design_speed"] = (1.0 + SPEED_MARGIN) * float(line_speed)
        attrs["covers_design_speed"] = int(speeds.max() >= attrs["max_design_speed"] * (1 - 1e-9))
    return xr.Dataset(data_vars, coords={"speed": ("speed", speeds), "speed_kmh": ("speed", 3.6 * speeds)},
                      attrs=attrs)


def design_values(envelope, line_speed: float | None = None) -> dict[str, float]:
    """The envelope's maxima over the speeds up to the maximum design speed 1.2 × ``line_speed``
    (EN 1991-2 6.4.6.2(1)); ``line_speed`` defaults to the envelope's attribute. InputError if the
    sweep stops short of that speed (the envelope would not cover it)."""
    line_speed = line_speed if line_speed is not None else envelope.attrs.get("line_speed")
    if line_speed is None:
        raise InputError("design_values: give line_speed (m/s) or build the envelope with one")
    top = (1.0 + float(envelope.attrs.get("speed_margin", SPEED_MARGIN))) * float(line_speed)
    speeds = np.asarray(envelope["speed"].values, dtype=float)
    if speeds.max() < top * (1 - 1e-9):
        raise InputError(f"design_values: the sweep reaches {speeds.max() * 3.6:g} km/h, short of the maximum design "
                         f"speed 1.2 x {float(line_speed) * 3.6:g} = {top * 3.6:g} km/h (EN 1991-2 6.4.6.2)")
    keep = speeds <= top * (1 + 1e-9)
    return {name: _nanmax(envelope[name].values[keep]) for name in PEAKS if name in envelope}


__all__ = ["CASE_LIMITS", "PEAKS", "SPEED_MARGIN", "VEHICLE_PEAKS", "design_values", "envelope_from_peaks",
           "peak_places", "peaks", "peaks_and_places", "sweep_envelope"]
