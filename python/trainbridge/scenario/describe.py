"""What a scenario tells about itself: the metadata a run records, the memory a case needs,
and the summary ``trainbridge info`` prints."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from trainbridge import library as _library
from trainbridge._speed import kmh_to_ms
from trainbridge.bridge import Bridge
from trainbridge.errors import InputError
from trainbridge.scenario import external_bridges
from trainbridge.scenario.model_file import section_from_spec
from trainbridge.scenario.settings import (BYTES_PER_VALUE, KMH, MEMORY_FORMULA, N_SUMMARY_MODES, is_measured,
                                           spectrum_name)


class ScenarioDescription:
    """The describing part of :class:`trainbridge.scenario.Scenario`."""

    # ------------------------------------------------------------------ metadata
    def bridge_info(self, record: list[int] | None = None) -> dict[str, Any]:
        """The run metadata's ``bridge_info`` for the record nodes ``record`` (default
        :meth:`record_nodes`): the bridge's :class:`trainbridge.deck.DeckDescription`
        (``Bridge.deck_description`` with the scenario's spans, track type and rail spacing) in the
        results-file layout. Per-span frequencies for a parametric chain of simply supported spans
        (a model file keeps the whole-bridge EN 1990 A2 cut-off)."""
        record = self.record_nodes() if record is None else record
        return self._deck().to_metadata(record)

    def _deck(self):
        """The DeckDescription of the bridge with the scenario's spans, track type and rail spacing
        (built once): our own Bridge's ``deck_description``; for a subsystem its ``deck()``, or one
        from its track lines and node coordinates (:func:`trainbridge.deck.describe_track_lines`)."""
        if self._deck_cache is not None:
            return self._deck_cache
        bridge = self.build_bridge()
        spec = self.spec.bridge
        facts = {"track_type": spec.track_type, "rail_spacing": float(spec.rail_spacing)}
        if self.bridge_kind in ("girder", "model"):
            spans = self.spans()
            deck = bridge.deck_description(spans=spans, n_modes=N_SUMMARY_MODES, span_frequencies=spec.model is None
                                           and not spec.continuous and len(spans) > 1, **facts)
        elif self.bridge_kind == "matrices":  # spans as given, else derived from the supports in K
            deck = bridge.deck_description(spans=self._external.spans, n_modes=N_SUMMARY_MODES, **facts)
        else:
            deck = self._subsystem_deck(bridge, facts)
        self._deck_cache = deck
        return deck

    def _subsystem_deck(self, bridge, facts: dict):
        from dataclasses import replace

        from trainbridge.deck import describe_track_lines

        external = self._external
        deck = bridge.deck()
        if deck is None or external.spans is not None:
            # the spans given in the scenario, each deck node placed in its span
            known = deck if deck is not None else None
            coordinates = (dict(zip(known.nodes, known.coordinates)) if known is not None and known.coordinates
                           is not None else _deck_coordinates(bridge, external))
            deck = describe_track_lines(external.track_lines, coordinates, name=bridge.name,
                                        spans=external.spans if external.spans is not None else (),
                                        frequencies=None if known is None else known.frequencies,
                                        mode_kinds=None if known is None else known.mode_kinds,
                                        n_dofs=None if known is None else known.n_dofs, **facts)
        if deck.frequencies is None:
            frequencies = _subsystem_frequencies(bridge)
            if frequencies is not None:
                deck = replace(deck, frequencies=tuple(frequencies))
        return replace(deck, **facts)

    def _subsystem_info(self) -> dict[str, Any]:
        """What a run and ``trainbridge info`` say about an external bridge: kind, name, source files."""
        external = self.external_bridge()
        return {"kind": self.bridge_kind, "description": external_bridges.KIND_NAMES[self.bridge_kind],
                "name": self.build_bridge().name, "files": {k: str(v) for k, v in external.files.items()}}

    def train_info(self, name: str | None = None) -> dict[str, Any]:
        return self._train_facts(self.build_train(name), name)

    def _train_facts(self, train, name: str | None = None) -> dict[str, Any]:
        return {"name": train.name, "n_vehicles": int(train.n_vehicles), "n_axles": int(train.n_axles),
                "mass": float(train.mass), "coach_length": self._coach_length(train, name),
                "axle_loads": [float(p) for p in train.axle_loads]}

    def _coach_length(self, train, name: str | None) -> float | None:
        """The regular spacing of the train's coaches [m] for resonance speeds v = f0 d / i: the
        coach length D of an HSLM-A train, else the most common vehicle length (None if 0)."""
        library_name = name or (self.train_names[0] if self.spec.train.library else None)
        if self.spec.trains:  # a meeting case: train 1's library name
            entry = self.spec.trains[0]
            library_name = entry.train or (self._library_names[0] if self.spec.train.library else None)
        if library_name is not None:
            spec = _library.train_spec(library_name)
            if spec.kind == "hslm_a":
                return float(spec.data["D"])
        lengths = [round(float(v.length), 6) for v in train.vehicles]
        common = max(sorted(set(lengths)), key=lengths.count)
        return common if common > 0 else None

    def checks_info(self) -> dict[str, Any]:
        c = self.spec.checks
        line = c.line_speed if c.line_speed is not None else (
            None if c.line_speed_kmh is None else kmh_to_ms(c.line_speed_kmh))
        return {"code": c.code, "limits": c.limits.model_dump(exclude_none=True), "line_speed": line}

    def metadata(self, speed: float, train: str | None = None, record: list[int] | None = None, *,
                 seed: int | None = None, method: str | None = None) -> dict[str, Any]:
        """The metadata a run records: the scenario, the case (speed, train, ``seed`` of the
        irregularity sample, None for a smooth track or a measured profile), the ``method`` used
        ("isi" or "coupled"), the bridge, the train and the checks."""
        seed = self._check_seed(seed)
        return {"scenario": self.text, "scenario_path": str(self.path),
                "case": {"speed": float(speed), "speed_kmh": float(speed) / KMH,
                         "train": self.build_train(train).name, "seed": seed},
                "seed": seed, "method": method or self.method(train),
                "bridge_info": self.bridge_info(record), "train_info": self.train_info(train),
                "checks": self.checks_info()}

    # ------------------------------------------------------------------ summary
    def memory_estimate(self, speed: float, train: str | None = None) -> dict[str, int]:
        """Bytes of one run at ``speed`` (float64 histories of n_samples steps), two numbers:

        - ``result``: what the Result holds (and a results file stores),
          n_samples x 8 B x (23 n_w + 1 + 18 n_r + 3 n_q + 2 n_f n_c): per wheelset its position (1),
          forces (4), deck motion (9) and rail excitation (9); the time; per record node the
          displacement, acceleration and static-pass displacement (6 each); the vehicles' DOF
          histories u, v, a; the floor accelerations (2 per floor point and car body);
        - ``peak``: the result plus the iteration's working set, n_samples x 8 B x (39 n_w + 8 h n_w):
          three copies of deck motion and forces (9 + 4 per wheelset) and, for IQN-ILS, at most
          h = history past passes of forces in and out (4 each per wheelset);
        - ``file``: the histories an uncompressed results file holds with ``[output] channels`` and
          ``precision``: the time and wheelset positions (float64, 1 + n_w) always, and per group
          deck 18 n_r, wheel_forces 4 n_w, contact 18 n_w, vehicles 3 n_q + 2 n_f n_c values a
          step, 4 B each with precision float32.

        n_w wheelsets, n_r record nodes, n_q vehicle DOFs, n_f floor points, n_c cars with a car
        body. The bridge factorisation is not included (it does not grow with the run length).
        """
        trains = self.run_trains() if self.spec.trains else [self.build_train(train)]
        n_w = sum(t.n_axles for t in trains)
        n_r = len(self.record_nodes())
        n_q = sum(v.n_dofs for t in trains for v in t.vehicles)
        n_c = sum(1 for t in trains for v in t.vehicles if v.has_car_body)
        n_f = len(self.output.floor_points)
        options = self.spec.analysis.isi
        h = options.history if options.scheme == "iqn-ils" and self.method(train) == "isi" else 0
        samples = self.n_samples(speed, train) * BYTES_PER_VALUE
        result = samples * (23 * n_w + 1 + 18 * n_r + 3 * n_q + 2 * n_f * n_c)
        groups = {"deck": 18 * n_r, "wheel_forces": 4 * n_w, "contact": 18 * n_w, "vehicles": 3 * n_q + 2 * n_f * n_c}
        kept = self.output.channels if self.output.channels is not None else tuple(groups)
        scale = 0.5 if self.output.precision == "float32" else 1.0
        file = samples * (1 + n_w + scale * sum(groups[g] for g in kept if g in groups))
        return {"result": int(result), "peak": int(result + samples * (39 * n_w + 8 * h * n_w)), "file": int(file)}

    def memory_limit(self) -> tuple[int | None, str]:
        """The bytes a case may take (``[analysis] max_memory``, else the memory available now) and
        where that figure comes from."""
        from trainbridge._memory import available_memory

        given = self.spec.analysis.max_memory
        if given is not None:
            return int(given), "analysis.max_memory"
        return available_memory(), "the memory available now"

    def check_memory(self, speeds=None, trains=None) -> None:
        """Refuse (InputError), before anything is allocated, cases whose ``peak`` estimate of
        :meth:`memory_estimate` (what ``trainbridge info`` prints) exceeds :meth:`memory_limit`:
        the slowest of ``speeds`` [m/s] (default the scenario's) for each of ``trains``."""
        from trainbridge._memory import size_text

        limit, source = self.memory_limit()
        if limit is None:
            return
        slowest = min(self.speeds if speeds is None else speeds)
        for name in (self.train_names if trains is None else trains):
            peak = self.memory_estimate(slowest, name)["peak"]
            if peak > limit:
                raise InputError(
                    f"{self.path}: analysis: one case at {slowest * 3.6:g} km/h needs about {size_text(peak)} "
                    f"(the peak estimate of trainbridge info), more than {size_text(limit)} ({source}); "
                    f"expected a smaller model, a coarser time step or a faster speed, or allow it with "
                    f"[analysis] max_memory = \"...\" or --allow-large")

    def summary(self) -> dict[str, Any]:
        """Model summary: DOFs, masses, the first frequencies with their mode type, time step,
        samples and memory per case (at the slowest and the fastest speed)."""
        trains = [self.train_info(n) for n in self.train_names]
        if self.spec.trains:  # several trains: each [[trains]] table with its line and direction
            trains = [{**self._train_facts(t), "track_line": e.track_line, "direction": e.direction,
                       "speed": None if e.speed is None and e.speed_kmh is None else
                       (e.speed if e.speed is not None else kmh_to_ms(e.speed_kmh))}
                      for e, t in zip(self.spec.trains, self.run_trains())]
        cases = []
        for v in sorted({min(self.speeds), max(self.speeds)}):
            for n in self.train_names:
                memory = self.memory_estimate(v, n)
                cases.append({"speed": v, "speed_kmh": v / KMH,
                              "train": n if self.spec.trains else self.build_train(n).name,
                              "dt": self.time_step(v), "n_samples": self.n_samples(v, n),
                              "result_bytes": memory["result"], "peak_bytes": memory["peak"]})
        a = self.spec.analysis
        return {
            "name": self.name, "path": str(self.path), "description": self.spec.description,
            "bridge": self._bridge_summary(),
            "trains": trains,
            "track": self._track_summary(),
            "analysis": {"method": self.method(), "method_given": a.method, "modes": a.modes,
                         "n_speeds": len(self.speeds),
                         "speeds": list(self.speeds), "n_cases": len(self.cases), "approach": a.approach,
                         "tail": a.tail, "newmark": dataclasses.asdict(self.newmark()), "cases": cases,
                         "memory_formula": MEMORY_FORMULA},
            "output": {"format": self.output.format, "record_nodes": self.record_nodes(),
                       "floor_points": [list(p) for p in self.output.floor_points]},
            "checks": self.checks_info(),
        }

    def _bridge_summary(self) -> dict[str, Any]:
        """The bridge part of :meth:`summary`: what the model is and what it can tell. ``kind`` and
        ``source_files`` always; facts a subsystem does not know (its mass, its elements, the
        frequencies of a batch program) are None or empty."""
        bridge = self.build_bridge()
        info = self.bridge_info()
        spec = self.spec.bridge
        if self.bridge_kind == "model":
            per_length = {name: s.mass_per_length for name, s in
                          ((n, section_from_spec(sp, n)) for n, sp in self._model_spec.sections.items())}
        elif self.bridge_kind == "girder":
            per_length = {"deck": section_from_spec(spec.section, "deck").mass_per_length}
        else:
            per_length = {}
        files = {key: str(path) for key, path in self.input_files().items() if key.startswith("bridge.")}
        own = isinstance(bridge, Bridge)
        return {"kind": self.bridge_kind, "kind_description": external_bridges.KIND_NAMES[self.bridge_kind],
                "source_files": files, "name": bridge.name,
                "n_nodes": bridge.n_nodes if own else len(self.deck_nodes()),
                "n_elements": bridge.n_elements if own else None,
                "n_dofs": info.get("n_dofs"), "total_mass": info.get("total_mass"),
                "mass_per_length": per_length, "spans": info.get("spans", []), "track_type": info["track_type"],
                "frequencies": list(info.get("frequencies", []))[:N_SUMMARY_MODES],
                "mode_kinds": list(info.get("mode_kinds", []))[:N_SUMMARY_MODES],
                "damping": _damping_summary(bridge)}

    def _track_summary(self) -> dict[str, Any]:
        summary = self._random_track_summary()
        parts = self.closed_form_profiles()
        if parts:  # the closed-form parts, as their sources describe them
            summary["closed_forms"] = [p.source for p in parts]
        return summary

    def _random_track_summary(self) -> dict[str, Any]:
        spec = self.spec.track
        if is_measured(spec):
            return {"kind": "measured", "profile": str(self._resolve(spec.profile))}
        name = spectrum_name(self.path, spec)
        if name is None:
            return {"kind": "smooth"}
        track = self._random_track(None, None)
        return {"kind": "spectrum", "spectrum": name, "seed": self.seeds[0], "seeds": list(self.seeds),
                "band": list(track.band), "dx": track.dx,
                "components": list(spec.components or ("vertical", "cross_level", "alignment", "gauge"))}

    def summary_text(self) -> str:
        """The summary as a few readable lines."""
        s = self.summary()
        b = s["bridge"]
        lines = [f"scenario {s['name']} ({s['path']})"]
        if s["description"]:
            lines.append(f"  {s['description']}")
        lines += _bridge_lines(b)
        for t in s["trains"]:
            where = ("" if "track_line" not in t else f", track line {t['track_line']}, direction "
                     f"{t['direction']:+d}, " + ("the case's speed" if t["speed"] is None else
                                               f"{t['speed'] / KMH:.1f} km/h"))
            lines.append(f"train {t['name']}: {t['n_vehicles']} vehicle(s), {t['n_axles']} axles, mass "
                         f"{t['mass'] / 1e3:.1f} t, axle loads {min(t['axle_loads']) / 1e3:.1f}-"
                         f"{max(t['axle_loads']) / 1e3:.1f} kN{where}")
        tr = s["track"]
        if tr["kind"] == "spectrum":
            samples = (f"sample, seed {tr['seed']}" if len(tr["seeds"]) == 1 else
                       f"{len(tr['seeds'])} samples, seeds {_seed_list(tr['seeds'])}")
            lines.append(f"track: {tr['spectrum']} {samples}, band {tr['band'][0]:g}-{tr['band'][1]:g} m, "
                         f"dx {tr['dx']:g} m")
        else:
            smooth = "smooth (no irregularities)" if not tr.get("closed_forms") else "no random irregularities"
            lines.append("track: " + (smooth if tr["kind"] == "smooth" else f"measured profile {tr.get('profile')}"))
        for text in tr.get("closed_forms", []):
            lines.append(f"  + {text}")
        a = s["analysis"]
        speeds = a["speeds"]
        lines.append(f"analysis: {a['method']}{' (auto)' if a['method_given'] == 'auto' else ''}"
                     f"{' with ' + str(a['modes']) + ' modes' if a['modes'] else ''}, "
                     f"{a['n_speeds']} speed(s) {min(speeds) / KMH:g}-{max(speeds) / KMH:g} km/h, "
                     f"{a['n_cases']} case(s)")
        for v in sorted({c["speed"] for c in a["cases"]}):
            group = [c for c in a["cases"] if c["speed"] == v]
            which = group[0]["train"] if len(group) == 1 else f"{len(group)} trains"
            lines.append(f"  at {v / KMH:g} km/h ({which}): dt {max(c['dt'] for c in group) * 1e3:.3g} ms, "
                         f"{max(c['n_samples'] for c in group)} samples, histories "
                         f"{max(c['result_bytes'] for c in group) / 2**20:.1f} MiB, at most "
                         f"{max(c['peak_bytes'] for c in group) / 2**20:.1f} MiB while iterating")
        lines.append(f"  memory: {a['memory_formula']}")
        lines.append(f"output: {s['output']['format']}, {len(s['output']['record_nodes'])} record nodes")
        ch = s["checks"]
        lines.append(f"checks: {ch['code']}"
                     + (f", line speed {ch['line_speed'] / KMH:g} km/h" if ch["line_speed"] else "")
                     + (", limits " + ", ".join(f"{k}={v:g}" for k, v in ch["limits"].items()) if ch["limits"] else ""))
        return "\n".join(lines)


def _span_list(lengths) -> str:
    """``32 m, 3 × 25 m, 32 m``: runs of equal spans counted (a viaduct of 200 spans in one line)."""
    runs: list[list] = []
    for length in lengths:
        if runs and f"{length:g}" == f"{runs[-1][0]:g}":
            runs[-1][1] += 1
        else:
            runs.append([length, 1])
    return ", ".join(f"{length:g} m" if n == 1 else f"{n} × {length:g} m" for length, n in runs)

def _bridge_lines(b: dict[str, Any]) -> list[str]:
    """The bridge lines of the summary text: kind, source files, then what the model can tell."""
    facts = [f"{b['n_nodes']} {'nodes' if b['n_elements'] is not None else 'deck nodes'}"]
    if b["n_elements"] is not None:
        facts.append(f"{b['n_elements']} elements")
    if b["n_dofs"] is not None:
        facts.append(f"{b['n_dofs']} {'modes' if b['kind'] == 'modes' else 'free DOFs'}")
    if b["total_mass"] is not None:
        facts.append(f"total mass {b['total_mass'] / 1e3:.1f} t")
    lines = [f"bridge {b['name']}: {', '.join(facts)}, {b['track_type']} track",
             f"  kind: {b['kind_description']}"]
    lines += [f"  {key}: {path}" for key, path in b["source_files"].items()]
    if b["mass_per_length"]:
        lines.append("  mass per length: "
                     + ", ".join(f"{k} {v / 1e3:.3f} t/m" for k, v in b["mass_per_length"].items()))
    lines.append("  spans: " + (_span_list([x1 - x0 for x0, x1 in b["spans"]]) if b["spans"] else
                                "not known (give bridge.spans for the per-span deck checks)"))
    if b["frequencies"]:
        kinds = b["mode_kinds"] or [""] * len(b["frequencies"])
        lines.append("  lowest modes: " + ", ".join(f"{f:.3f} Hz" + (f" ({k})" if k else "")
                                                    for f, k in zip(b["frequencies"], kinds)))
    else:
        lines.append("  lowest modes: not known (the program gives no frequencies)")
    damping = b.get("damping")
    if damping:
        lines.append(f"  damping: {damping['model']}")
        if damping["modes"]:
            lines.append("  damping per mode: " + _mode_runs(damping["modes"]))
    return lines

def _mode_runs(modes) -> str:
    """``1: 4.778 Hz 2 %, 2-121: 4.779 Hz 2 %``: modes of one printed frequency and ratio (the
    repeated modes of equal spans) in one entry."""
    runs: list[list] = []
    for m in modes:
        text = f"{m['frequency']:.3f} Hz {100 * m['ratio']:.3g} %"
        if runs and runs[-1][2] == text:
            runs[-1][1] = m["mode"]
        else:
            runs.append([m["mode"], m["mode"], text])
    return ", ".join(f"{a}: {t}" if a == b else f"{a}-{b}: {t}" for a, b, t in runs)

def _damping_summary(bridge) -> dict[str, Any] | None:
    """The damping each mode gets up to the EN cut-off (docs/damping.md), for info and reports."""
    if isinstance(bridge, Bridge):
        rows = bridge.damping_table()
        return {"model": bridge.describe_damping(),
                "modes": [{"mode": r.mode, "frequency": r.frequency, "kind": r.kind, "ratio": r.ratio} for r in rows]}
    ratios = getattr(bridge, "damping_ratios", None)
    frequencies = getattr(bridge, "frequencies", None)
    if ratios is None or frequencies is None:
        return None
    from trainbridge.modal_bridge import time_step_limit

    f, z = np.asarray(frequencies, dtype=float), np.asarray(ratios, dtype=float)
    cutoff = time_step_limit(f)[1] if f.size else 0.0
    keep = f <= cutoff * (1 + 1e-6)
    return {"model": "modal table: the ratio of each retained mode",
            "modes": [{"mode": i + 1, "frequency": float(fi), "kind": "", "ratio": float(zi)}
                      for i, (fi, zi) in enumerate(zip(f[keep], z[keep]))]}

def _deck_coordinates(bridge, external) -> dict[int, Any]:
    """node label -> (x, y, z) [m] of an external bridge's deck nodes, as the subsystem knows them."""
    labels = getattr(bridge, "deck_labels", None)
    coordinates = getattr(bridge, "deck_coordinates", None)
    if labels is not None and coordinates is not None:
        return {int(n): xyz for n, xyz in zip(labels, np.asarray(coordinates, dtype=float))}
    table = getattr(bridge, "table", None)
    if table is not None:
        return {int(n): xyz for n, xyz in zip(table.node_labels.tolist(), table.coordinates)}
    raise InputError(f"bridge subsystem {bridge.name!r}: its deck node coordinates are unknown")

def _subsystem_frequencies(bridge, n: int = N_SUMMARY_MODES):
    """The lowest natural frequencies [Hz] a subsystem can give (a modal table's, OpenSees'
    eigen), or None (a batch program cannot tell)."""
    frequencies = getattr(bridge, "frequencies", None)
    if frequencies is None:
        return None
    values = frequencies(n) if callable(frequencies) else frequencies
    return [float(f) for f in np.sort(np.asarray(values, dtype=float))[:n]]

def _seed_list(seeds: list[int]) -> str:
    """'7-31' for consecutive seeds, else the first ones listed."""
    if seeds == list(range(seeds[0], seeds[0] + len(seeds))):
        return f"{seeds[0]}-{seeds[-1]}"
    return ", ".join(map(str, seeds[:5])) + (", ..." if len(seeds) > 5 else "")
