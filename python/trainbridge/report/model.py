"""The model part of a report: spans, masses, the lowest modes and the damping each mode gets.

The facts come from the scenario when the report can rebuild it (the scenario text a results file
or a sweep records, :meth:`trainbridge.scenario.Scenario.summary`, the same as ``trainbridge
info``), else from the run's metadata (``bridge_info``, ``train_info``: a result of the Python API).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

#: The modes listed when the model gives no damping table of its own (``trainbridge info`` shows as many).
N_MODES = 6


def load_recorded_scenario(text: str | None, path: str | None):
    """The scenario of the recorded ``text`` (its relative files resolved beside ``path``), or
    (None, why) when there is no text or it cannot be rebuilt (files moved, another version)."""
    if not text:
        return None, "the run records no scenario (made through the Python API)"
    from trainbridge.scenario.load import load_scenario_text

    try:
        return load_scenario_text(text, path or "scenario.toml"), None
    except Exception as err:  # noqa: BLE001 - any failure leaves the metadata's facts, and says why
        return None, f"the recorded scenario could not be rebuilt here ({type(err).__name__}: {err})"


def damping_rows(bridge, n_modes: int = N_MODES) -> tuple[list[tuple[int, float, str, float]] | None, str]:
    """Rows (mode from 1, frequency [Hz], kind, damping ratio) of the damping ``bridge`` gives
    each mode, and where they come from.

    ``Bridge.damping_table()`` when the bridge has it (the damping the model actually applies);
    else, for our own FE bridge with Rayleigh damping C = a_m M + a_k K, the modal ratio of a
    proportionally damped system, zeta_n = a_m / (2 omega_n) + a_k omega_n / 2 (Chopra, Dynamics
    of Structures, section 11.4, Rayleigh damping), at the lowest ``n_modes`` modes; None for a bridge that
    tells neither (another program's model)."""
    table = getattr(bridge, "damping_table", None)
    if callable(table):
        rows = [(int(m), float(f), str(k), float(z)) for m, f, k, z in table()]
        describe = getattr(bridge, "describe_damping", None)
        model = f"{describe()}; " if callable(describe) else ""
        return rows, f"{model}the ratio the model gives each mode (Bridge.damping_table)"
    from trainbridge.bridge import Bridge

    if not isinstance(bridge, Bridge):
        return None, "not known: the bridge is another program's model"
    n = max(1, min(int(n_modes), bridge.n_dofs - 1))
    modes = bridge.modes(n)
    a_m, a_k = bridge.rayleigh_coefficients
    omega = 2.0 * math.pi * np.asarray(modes.frequencies, dtype=float)
    zeta = a_m / (2.0 * omega) + a_k * omega / 2.0
    rows = [(k + 1, float(f), str(kind), float(z))
            for k, (f, kind, z) in enumerate(zip(modes.frequencies, modes.kinds, zeta))]
    return rows, (f"Rayleigh damping C = a_m M + a_k K, a_m = {a_m:.4g} 1/s, a_k = {a_k:.4g} s: "
                  "zeta_n = a_m/(2 omega_n) + a_k omega_n/2")


def _spans_text(spans) -> str:
    parts = []
    for k, (a, b) in enumerate(spans or [], start=1):
        parts.append(f"span {k}: {float(a):.4g}–{float(b):.4g} m (L = {float(b) - float(a):.4g} m)")
    return "; ".join(parts) or "not known"


def _mass_text(kg) -> str:
    return "not known" if kg is None else f"{float(kg) / 1e3:.4g} t"


def model_facts(scenario, metadata: dict[str, Any]) -> list[tuple[str, str]]:
    """(fact, value) rows of the bridge, the train and the analysis."""
    bridge_info = dict(metadata.get("bridge_info") or {})
    train_info = dict(metadata.get("train_info") or {})
    rows: list[tuple[str, str]] = []
    if scenario is not None:
        summary = scenario.summary()
        b = summary["bridge"]
        rows += [("bridge", f"{b['name']} ({b['kind_description']})"),
                 ("spans", _spans_text(b.get("spans"))),
                 ("nodes / elements / DOFs", " / ".join("–" if v is None else str(v)
                                                         for v in (b.get("n_nodes"), b.get("n_elements"),
                                                                   b.get("n_dofs")))),
                 ("total mass of the bridge", _mass_text(b.get("total_mass")))]
        for name, per_length in (b.get("mass_per_length") or {}).items():
            rows.append((f"mass per length, section {name}", f"{float(per_length) / 1e3:.4g} t/m"))
        rows.append(("track type", str(b.get("track_type"))))
        a = summary["analysis"]
        rows.append(("method", str(a["method"])))
        speeds = sorted(3.6 * float(v) for v in a["speeds"])
        rows.append(("speeds", f"{len(speeds)} from {speeds[0]:.4g} to {speeds[-1]:.4g} km/h" if len(speeds) > 1
                     else f"{speeds[0]:.4g} km/h"))
        for case in a["cases"][:1]:
            rows.append(("time step", f"{float(case['dt']) * 1e3:.4g} ms"))
        track = summary["track"]
        rows.append(("track", track["kind"] + (f" ({track['spectrum']}, seeds {track['seeds']})"
                                               if track["kind"] == "spectrum" else "")))
        trains = summary["trains"]
    else:
        rows += [("bridge", str(bridge_info.get("name", "not known"))),
                 ("spans", _spans_text(bridge_info.get("spans"))),
                 ("DOFs", str(bridge_info.get("n_dofs", "not known"))),
                 ("total mass of the bridge", _mass_text(bridge_info.get("total_mass"))),
                 ("track type", str(bridge_info.get("track_type", "not known")))]
        trains = [train_info] if train_info else []
    for t in trains:
        if not t:
            continue
        text = f"{t.get('n_vehicles', '?')} vehicles"
        if t.get("n_axles") is not None:
            text += f", {t['n_axles']} axles"
        if t.get("mass") is not None:
            text += f", {float(t['mass']) / 1e3:.4g} t"
        loads = t.get("axle_loads") or []
        if loads:
            text += f", axle loads {min(loads) / 1e3:.4g}–{max(loads) / 1e3:.4g} kN"
        rows.append((f"train {t.get('name', '')}".strip(), text))
    return rows


def mode_rows(scenario, metadata: dict[str, Any]) -> tuple[list[list], str]:
    """Rows (mode, frequency [Hz], type, damping ratio [%]) and the damping's source.

    The damping per mode ``trainbridge info`` prints (the scenario summary's ``damping``:
    ``Bridge.damping_table`` up to the EN cut-off, or a modal table's ratios) when the scenario
    has it, else :func:`damping_rows` of its bridge; without a scenario the frequencies and mode
    types the run's metadata records, with the damping not known."""
    if scenario is not None:
        try:
            given = scenario.summary()["bridge"].get("damping")  # what `trainbridge info` prints, when it has it
            if given and given.get("modes"):
                rows = [(int(m["mode"]), float(m["frequency"]), str(m["kind"]), float(m["ratio"]))
                        for m in given["modes"]]
                source = f"{given['model']}; the ratio the model gives each mode (as trainbridge info)"
            else:
                rows, source = damping_rows(scenario.build_bridge())
        except Exception as err:  # noqa: BLE001 - the report says why instead of failing as a whole
            rows, source = None, f"not known ({type(err).__name__}: {err})"
        if rows is not None:
            return [[m, f, kind, 100.0 * z] for m, f, kind, z in rows], source
    else:
        source = "not known: the run records no damping (a result of the Python API)"
    info = metadata.get("bridge_info") or {}
    freqs = list(info.get("frequencies") or [])[:N_MODES]
    kinds = list(info.get("mode_kinds") or [])
    kinds += [""] * (len(freqs) - len(kinds))
    return [[k + 1, float(f), kinds[k], math.nan] for k, f in enumerate(freqs)], source


__all__ = ["N_MODES", "damping_rows", "load_recorded_scenario", "mode_rows", "model_facts"]
