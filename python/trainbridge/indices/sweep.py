"""Peak values of one run and their envelope over a speed sweep.

:func:`peaks` gives the peak of every index of one :class:`trainbridge.Result` under the names of
the issue 6 contract; :func:`sweep_envelope` stacks them over the runs of a sweep into an
``xarray.Dataset`` on the dimension ``speed`` [m/s] (coordinate ``speed_kmh`` too), each variable
with its ``limit``, ``unit`` and ``standard`` attributes, the resonance speeds ``v_i = f0·D/i``
and the speed margin 0.2 of EN 1991-2 6.4.6.2(1) (speeds up to 1.2 × the maximum line speed).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from trainbridge.errors import InputError
from trainbridge.indices import checks, comfort, deck, safety
from trainbridge.indices._common import deck_of, train_info

#: EN 1991-2 6.4.6.2(1): the speeds analysed reach 1.2 × the maximum line speed.
SPEED_MARGIN = 0.2

#: Peak name -> (unit, what it is and the standard it refers to).
PEAKS: dict[str, tuple[str, str]] = {
    "deck_acceleration": ("m/s2", "EN 1990 A2.4.4.2.1, filtered to max(30 Hz, 1.5 f1, f3)"),
    "deck_displacement": ("m", "max downward deflection; EN 1990 A2.4.4.2.3 L/600 (under LM71)"),
    "deck_twist": ("m", "twist over 3 m; EN 1990 A2.4.4.2.2 (under LM71)"),
    "dynamic_amplification": ("-", "max dynamic / max static deflection (EN 1991-2 6.4.6.5)"),
    "derailment_factor": ("-", "Q/P = Y/Q (TB 10621, EN 14363), unfiltered"),
    "wheel_unloading": ("-", "dP/P (TB 10621, GB 5599-85; EN 14363 dQ/Q0), unfiltered"),
    "wheelset_lateral_force": ("N", "H = H_left + H_right (Prud'homme, EN 14363 SumY), unfiltered"),
    "prudhomme_utilisation": ("-", "|H| / (alpha (10 kN + P0/3)), alpha = 1"),
    "car_body_acceleration_vertical": ("m/s2", "EN 1990 A2.4.4.3 b_v; TB 10621"),
    "car_body_acceleration_lateral": ("m/s2", "TB 10621"),
    "sperling_vertical": ("-", "Sperling Wz (GB 5599-85)"),
    "sperling_lateral": ("-", "Sperling Wz (GB 5599-85)"),
    "iso2631_vertical": ("m/s2", "ISO 2631-1 Wk weighted rms"),
    "iso2631_lateral": ("m/s2", "ISO 2631-1 Wd weighted rms"),
    "contact_loss": ("-", "1 if any wheel load P <= 0 on the bridge"),
}


#: The standards of :data:`PEAKS` that differ under the TB 10621 limit set.
_TB_STANDARDS = {
    "deck_acceleration": "TB 10621-2014 (0.35 g ballasted / 0.50 g ballastless), filtered to max(30 Hz, 1.5 f1, f3)",
    "deck_displacement": "max downward deflection; TB 10621-2014 L/1600-L/1900 (defined statically)",
}

#: The limit name (checks.LIMIT_NAMES) of each peak a code's set can check.
_LIMIT_OF = {"deck_displacement": "deck_deflection_ratio", "wheelset_lateral_force": "prudhomme_alpha",
             "prudhomme_utilisation": "prudhomme_alpha", "contact_loss": "prudhomme_alpha"}

#: Peaks of the vehicles (running safety, comfort): not applicable to a train of moving forces.
VEHICLE_PEAKS = tuple(name for name in PEAKS if _LIMIT_OF.get(name, name) in checks.VEHICLE_CHECKS)


def _standard(name: str, code: str) -> str:
    return (_TB_STANDARDS.get(name) if code == "TB10621" else None) or PEAKS[name][1]


def _vehicles_max(per_vehicle) -> float:
    values = [np.nanmax(np.abs(a)) for a in per_vehicle if a is not None and np.any(~np.isnan(a))]
    return float(max(values)) if values else math.nan


def _nanmax(a) -> float:
    a = np.asarray(a, dtype=float)
    return float(np.nanmax(a)) if a.size and np.any(~np.isnan(a)) else math.nan


def peaks(result) -> dict[str, float]:
    """Peak of every index of ``result`` (NaN where the result lacks the input: no record nodes,
    no floor points, no static pass, no metadata). Deck quantities over the whole run; safety
    while each wheelset is on the bridge; comfort while each vehicle is (see the index modules).
    ``deck_displacement`` is the largest downward deflection over the deck nodes;
    ``deck_twist`` the largest |twist| over 3 m; ``dynamic_amplification`` the largest over the
    spans; ``contact_loss`` 1.0 if any wheel load is <= 0 on the bridge, else 0.0."""
    def attempt(func):
        try:
            return func()
        except InputError:
            return math.nan

    return {
        "deck_acceleration": attempt(lambda: _nanmax(np.abs(deck.deck_acceleration(result)))),
        "deck_displacement": attempt(lambda: _nanmax(deck.deck_displacement(result))),
        "deck_twist": attempt(lambda: _nanmax(np.abs(deck.deck_twist(result)[0]))),
        "dynamic_amplification": attempt(lambda: max(e["amplification"] for e in deck.dynamic_amplification(result))),
        "derailment_factor": attempt(lambda: _nanmax(safety.derailment_factor(result))),
        "wheel_unloading": attempt(lambda: _nanmax(safety.wheel_unloading(result))),
        "wheelset_lateral_force": attempt(lambda: _nanmax(np.abs(safety.wheelset_lateral_force(result)))),
        "prudhomme_utilisation": attempt(lambda: _nanmax(safety.prudhomme_utilisation(result))),
        "car_body_acceleration_vertical": attempt(
            lambda: _vehicles_max(comfort.car_body_acceleration(result, "vertical"))),
        "car_body_acceleration_lateral": attempt(
            lambda: _vehicles_max(comfort.car_body_acceleration(result, "lateral"))),
        "sperling_vertical": attempt(lambda: _vehicles_max(comfort.sperling(result, "vertical"))),
        "sperling_lateral": attempt(lambda: _vehicles_max(comfort.sperling(result, "lateral"))),
        "iso2631_vertical": attempt(lambda: _vehicles_max(comfort.iso2631_rms(result, "vertical"))),
        "iso2631_lateral": attempt(lambda: _vehicles_max(comfort.iso2631_rms(result, "lateral"))),
        "contact_loss": attempt(lambda: _nanmax(safety.contact_loss(result))),
    }


def _limits_for(result, code: str, limits: dict | None, line_speed) -> dict[str, float]:
    """Limit of every peak for the envelope's attributes (NaN where the code sets none or the
    result lacks what the limit depends on)."""
    limit_set = checks.thresholds(code, limits)
    out = {name: math.nan for name in PEAKS}

    def attempt(name, func):
        try:
            out[name] = float(func())
        except InputError:
            pass

    if "deck_acceleration" in limit_set:
        value = limit_set["deck_acceleration"]
        attempt("deck_acceleration", lambda: value if value is not None else deck.deck_acceleration_limit(result, code))
    if "deck_deflection_ratio" in limit_set:
        ratio = limit_set["deck_deflection_ratio"]
        lengths = [b - a for a, b in deck.spans(result)]
        if lengths:
            out["deck_displacement"] = min(length / ratio if ratio is not None else deck.deflection_limit(length, code)
                                           for length in lengths)
    if "deck_twist" in limit_set:
        value = limit_set["deck_twist"]
        if value is not None:
            out["deck_twist"] = value
        elif line_speed is not None:
            out["deck_twist"] = deck.twist_limit(line_speed)
    for name in ("derailment_factor", "wheel_unloading", "car_body_acceleration_vertical",
                 "car_body_acceleration_lateral", "sperling_vertical", "sperling_lateral", "iso2631_vertical",
                 "iso2631_lateral", "dynamic_amplification"):
        if limit_set.get(name) is not None:
            out[name] = limit_set[name]
    alpha = limit_set.get("prudhomme_alpha")
    if alpha is not None:
        out["prudhomme_utilisation"] = 1.0
        attempt("wheelset_lateral_force", lambda: np.min(safety.wheelset_lateral_limit(result, alpha)))
    out["contact_loss"] = 0.0
    return out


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
    checked = checks.thresholds(code, merged)
    data_vars = {}
    for name, (unit, _) in PEAKS.items():
        # checked: 1 if the code's set (with the overrides) checks this peak, so that a check of the
        # envelope reports it as not evaluated when the runs or the limit lack what it needs
        data_vars[name] = xr.DataArray(np.array([float(row.get(name, math.nan)) for row in table], dtype=float),
                                       dims=("speed",), attrs={"limit": limit_values[name], "unit": unit,
                                                               "standard": _standard(name, code),
                                                               "checked": int(_LIMIT_OF.get(name, name) in checked)})
    first_deck = deck_of(first)
    f0 = _first_vertical_frequency(first_deck)
    coach = train_info(first).get("coach_length")
    resonances = deck.resonance_speeds(f0, float(coach), n_resonances) if f0 and coach else []
    attrs = {"resonance_speeds": resonances, "resonance_orders": list(range(1, len(resonances) + 1)),
             "speed_margin": SPEED_MARGIN, "code": code,
             "resonance_frequency": float(f0) if f0 else math.nan,
             "coach_length": float(coach) if coach else math.nan,
             "bridge": str(first_deck.name or ""), "train": str(train_info(first).get("name", "")),
             "moving_forces": int(checks.is_moving_force_run(first))}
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
    return {name: _nanmax(envelope[name].values[keep]) for name in PEAKS}


__all__ = ["PEAKS", "SPEED_MARGIN", "VEHICLE_PEAKS", "design_values", "envelope_from_peaks", "peaks", "sweep_envelope"]
