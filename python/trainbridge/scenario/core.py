"""Scenario files: one TOML file describes a whole analysis.

:func:`load_scenario` reads and validates a file (structure and types by the pydantic schema of
:mod:`trainbridge.scenario.schema`, then the rules that involve several keys, then the bridge,
train and track are built once so that errors that only show in the model — a mechanism, a track
line that leaves the mesh, an unknown train — are reported at load time with the file and key).
Every problem is a :class:`ScenarioError` ``"<file>: <key path>: <problem>; expected <what>"``.

:class:`Scenario` builds the objects of the analysis and runs one case per speed (and per train,
for a scenario that sweeps several trains).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np
from pydantic import ValidationError

from trainbridge import library as _library
from trainbridge._files import file_problem as _file_problem
from trainbridge._speed import kmh_to_ms
from trainbridge.bridge import Bridge, Newmark
from trainbridge.errors import InputError, SolverError, TrainbridgeError
from trainbridge.scenario import external_bridges, schema
from trainbridge.scenario.errors import ScenarioError, from_validation_error, read_toml
from trainbridge.scenario.model_file import apply_damping, load_model_file, section_from_spec

KMH = 1.0 / 3.6  # m/s per km/h
RESULT_SUFFIX = {"netcdf": ".nc", "npz": ".npz"}
N_SUMMARY_MODES = 6
BYTES_PER_VALUE = 8  # float64 histories
MEMORY_FORMULA = ("result = n_samples x 8 B x (23 n_w + 1 + 18 n_r + 3 n_q + 2 n_f n_c); peak = result + "
                  "n_samples x 8 B x (39 n_w + 8 h n_w) (n_w wheelsets, n_r record nodes, n_q vehicle DOFs, "
                  "n_f floor points, n_c car bodies, h IQN-ILS history)")


@dataclass(frozen=True)
class OutputSettings:
    """[output] resolved: results ``format`` ("netcdf"|"npz") and its file ``suffix``; ``directory``
    (None: the caller decides, e.g. ``<scenario name>_results`` in the working directory; a path
    given in the file is resolved against the scenario's directory); ``record_nodes`` the user's
    nodes, recorded first; ``record`` the nodes recorded after them: ``"deck"`` (every deck
    track-line node, the default the deck checks need), ``"none"`` or a tuple of nodes;
    ``floor_points`` (k, 2) [m]; how results files are written: ``channels`` (the history groups,
    None: all), ``precision``, ``compress`` (:attr:`save_options`, for ``Result.save``); what a
    sweep writes as results files: ``histories`` ("governing" | "all" | "none") and
    ``history_speeds`` [m/s] (``[output] history_speeds_kmh``)."""

    format: str
    suffix: str
    directory: Path | None
    record_nodes: tuple[int, ...]
    floor_points: tuple[tuple[float, float], ...]
    record: str | tuple[int, ...] = "deck"
    channels: tuple[str, ...] | None = None
    precision: str = "float64"
    compress: bool = False
    histories: str = "governing"
    history_speeds: tuple[float, ...] = ()

    @property
    def history_speeds_kmh(self) -> tuple[float, ...]:
        """``history_speeds`` in km/h, as the scenario gives them."""
        return tuple(v / KMH for v in self.history_speeds)

    @property
    def save_options(self) -> dict[str, Any]:
        """The keyword arguments of ``Result.save`` these settings ask for."""
        return {"compress": self.compress, "channels": None if self.channels is None else list(self.channels),
                "precision": self.precision}


@dataclass(frozen=True)
class Case:
    """One run of a sweep: a speed [m/s], a train name (None: the scenario's only train) and the
    seed of its irregularity sample (None: a smooth track or a measured profile).
    ``label`` is for people ("hslm_a1 300.00 km/h", "300.00 km/h seed 7" when the scenario has
    several samples); ``file_stem`` names its results file (zero-padded km/h, so that files sort
    by speed: "hslm_a1-v0300.00kmh"; "v0300.00kmh-seed7" when the seed is named)."""

    speed: float
    train: str | None
    label: str
    seed: int | None = None
    #: the seed is part of the label and the file name (the scenario has several samples)
    seed_in_name: bool = field(default=False, repr=False, compare=False)

    @property
    def file_stem(self) -> str:
        head = safe_file_name(self.train) + "-" if self.train else ""
        tail = f"-seed{self.seed}" if self.seed_in_name else ""
        return f"{head}v{self.speed / KMH:07.2f}kmh{tail}"


def meeting_case_name(point: float | None) -> str:
    """The case name of several trains meeting at ``point`` [m] (None: no meeting point)."""
    return "trains" if point is None else f"meeting at {point:g} m"


def safe_file_name(name: str) -> str:
    """``name`` with every character but letters, digits and ``-_.`` replaced by ``_``, a leading
    ``-`` or ``.`` too, at most 200 bytes of UTF-8 (the one rule, :func:`trainbridge._files.safe_file_name`)."""
    from trainbridge._files import safe_file_name as rule

    return rule(name)


class Scenario:
    """A validated scenario. Build it with :func:`load_scenario`.

    Attributes: ``name``, ``path`` (absolute), ``text`` (the file as read), ``spec`` (the validated
    schema), ``speeds`` (m/s), ``train_names`` (the trains of a multi-train sweep, else one entry),
    ``seeds`` (the irregularity samples' seeds, ``[None]`` for a smooth track or a measured
    profile), ``cases`` (trains x speeds x seeds), ``output`` (:class:`OutputSettings`).
    """

    def __init__(self, path: Path, text: str, spec: schema.ScenarioSpec):
        self.path = path
        self.text = text
        self.spec = spec
        self.name = spec.name or path.stem
        self.directory = path.parent
        self._bridge: Any = None  # a Bridge, or the BridgeSubsystem of an external kind
        self._model_spec: schema.ModelFileSpec | None = None
        self._external: external_bridges.ExternalBridge | None = None
        self._deck_cache = None
        self.bridge_kind = external_bridges.bridge_kind(spec.bridge)
        self._trains: dict[str | None, Any] = {}
        self._tracks: dict[tuple, Any] = {}  # (seed, period or None for the shortest one) -> sample
        self._measured = None
        self._input_sha256: dict[str, str] | None = None  # the files it reads, hashed on demand
        self.speeds = _speeds(path, spec.analysis)
        self.train_names: list[str | None] = list(spec.train.library) if spec.train.library else [None]
        # several trains ([[trains]], docs/meeting.md): the cases are the meeting points, named
        self._library_names = list(self.train_names)
        self.meeting_points: list[float | None] = [None]
        if spec.trains:
            self.meeting_points = [float(x) for x in spec.meeting.points_m] if spec.meeting else [None]
            self.train_names = [meeting_case_name(x) for x in self.meeting_points]
        self.seeds: list[int | None] = _seeds(spec.track)
        self.output = _output(path, spec.output)

    # ------------------------------------------------------------------ cases
    @property
    def cases(self) -> list[Case]:
        """Every (train, speed, seed) of the scenario, train by train, then speed by speed."""
        return self.cases_at(self.speeds)

    def cases_at(self, speeds) -> list[Case]:
        """Every (train, speed, seed) for the given speeds [m/s] (e.g. a sweep's --speeds): trains x
        speeds x seeds, train by train, then speed by speed (the samples of a speed together)."""
        several = len(self.train_names) > 1
        samples = len(self.seeds) > 1
        return [Case(float(v), train if several else None,
                     f"{train + ' ' if several else ''}{v / KMH:.2f} km/h" + (f" seed {seed}" if samples else ""),
                     seed, samples)
                for train in self.train_names for v in speeds for seed in self.seeds]

    def _error(self, key: str, problem: str, expected: str = "") -> ScenarioError:
        return ScenarioError(self.path, key, problem, expected)

    def load_effect_sections(self, bridge) -> list:
        """The ``sections=`` of :func:`trainbridge.simulate` from ``[output] sections`` and
        ``load_effects`` (track lines counted from 1 in the file), checked on ``bridge``."""
        from trainbridge.load_effects import check_sections

        out = self.spec.output
        sections: list = []
        for k, item in enumerate(out.sections, start=1):
            if isinstance(item, dict) and "track_line" in item:
                line = item["track_line"]
                if isinstance(line, bool) or not isinstance(line, int) or line < 1:
                    raise self._error("output.sections", f"entry {k}: track_line {line!r}", "a track line from 1")
                item = {**item, "track_line": line - 1}
            sections.append(item)
        if out.load_effects:
            sections += ["midspans", "supports", "reactions"]
        if not sections:
            return []
        if not isinstance(bridge, Bridge):
            raise self._error("output.sections", "load effects need our own FE model (a girder, a model file or "
                              "bridge.matrices with beam elements); this bridge is solved by another program",
                              "no sections for this bridge")
        try:
            check_sections(bridge, sections)
        except InputError as err:
            raise self._error("output.sections", str(err).replace("load effects: ", ""),
                              "abscissae [m] on the track line, presets midspans, supports, reactions, abutments, "
                              "or tables {x, label, track_line}") from None
        return sections

    # ------------------------------------------------------------------ bridge
    def build_bridge(self):
        """The bridge (built once per Scenario and reused: its factorisations serve every speed): a
        :class:`trainbridge.Bridge` for a parametric girder, a model file and imported matrices, the
        :class:`trainbridge.BridgeSubsystem` of a modal table, an OpenSees model or a batch program."""
        if self._bridge is None:
            self._bridge = self._make_bridge()
        return self._bridge

    @property
    def own_bridge(self) -> bool:
        """True when the bridge is our own FE model (girder, model file, imported matrices): the
        quasi-static pass, analysis.modes and the coupled method need it."""
        return self.bridge_kind in ("girder", "model", "matrices")

    def external_bridge(self) -> external_bridges.ExternalBridge | None:
        """What the scenario built for an external [bridge] kind (None for a girder or a model file)."""
        self.build_bridge()
        return self._external

    def _make_bridge(self):
        spec = self.spec.bridge
        if self.bridge_kind in schema.EXTERNAL_KINDS:
            self._external = external_bridges.build(self.path, spec, spec.name or self.name)
            return self._external.subsystem
        if spec.model is not None:
            model_path = self._resolve(spec.model)
            if _file_problem(model_path):  # missing, or a FIFO, a device, a directory
                raise self._error("bridge.model", f"the bridge model file {str(model_path)!r} "
                                  f"{_file_problem(model_path)}",
                                  "a TOML model file (relative paths start at the scenario's directory)")
            try:
                bridge, self._model_spec = load_model_file(model_path)
            except ScenarioError as err:
                raise ScenarioError(err.file, err.key, err.problem, err.expected,
                                    more=[f"(in the bridge model file given by {self.path}: bridge.model)"]) from None
            if spec.name:
                bridge.name = spec.name
            return bridge
        section = section_from_spec(spec.section, "deck")
        try:
            bridge = Bridge.girder(
                spec.spans, elements_per_span=spec.elements_per_span or 16, section=section,
                continuous=bool(spec.continuous),
                bearing_stiffness=spec.bearing_stiffness.model_dump(exclude_none=True) if spec.bearing_stiffness else None,
                pier_stiffness=spec.pier_stiffness.model_dump(exclude_none=True) if spec.pier_stiffness else None,
                track_eccentricity=spec.track_eccentricity or 0.0, track_height=spec.track_height or 0.0,
                half_gauge=spec.half_gauge if spec.half_gauge is not None else 0.75,
                name=spec.name or self.name)
        except InputError as err:
            raise self._error("bridge", str(err), "a buildable girder") from None
        for k, extra in enumerate(spec.additional_tracks or ()):
            first = bridge.track_lines[0]
            bridge.add_track_line(first.nodes, start_abscissa=first.start_abscissa, eccentricity=extra.eccentricity,
                                  height=first.height if extra.height is None else extra.height,
                                  half_gauge=first.half_gauge if extra.half_gauge is None else extra.half_gauge,
                                  name=extra.name or f"track {k + 2}")
        bridge.lumped_mass = bool(spec.lumped_mass)
        apply_damping(bridge, spec.damping, self.path, "bridge.damping")
        try:
            bridge.model  # noqa: B018 - assemble now: a mechanism is reported at load time
        except (InputError, SolverError) as err:
            raise self._error("bridge", str(err), "a supported girder") from None
        return bridge

    def spans(self) -> list[list[float]]:
        """Deck spans [x_start, x_end] along the track abscissa ([] if unknown)."""
        if self.spec.bridge.model is not None:
            self.build_bridge()
            return [list(map(float, s)) for s in self._model_spec.spans]
        if self.bridge_kind in schema.EXTERNAL_KINDS:  # given in the file, else the deck description's
            given = self.external_bridge().spans
            if given is not None:
                return given
            deck = self._deck()
            return [list(map(float, s)) for s in (deck.spans or ())] if deck is not None else []
        edges = np.concatenate([[0.0], np.cumsum(self.spec.bridge.spans)])
        return [[float(a), float(b)] for a, b in zip(edges[:-1], edges[1:])]

    def deck_nodes(self) -> list[int]:
        """Every track-line node, line by line, without repeats."""
        bridge = self.build_bridge()
        # our own Bridge (also from matrices) numbers its nodes by index; a subsystem by its labels
        lines = bridge.track_lines if isinstance(bridge, Bridge) else self.external_bridge().track_lines
        return list(dict.fromkeys(int(n) for line in lines for n in line.nodes))

    def record_nodes(self) -> list[int]:
        """The nodes a run records: the user's ``record_nodes``, then those of ``[output] record``
        not among them (default "deck": every deck track-line node; "none": no other)."""
        user = list(self.output.record_nodes)
        record = self.output.record
        chosen = self.deck_nodes() if record == "deck" else [] if record == "none" else list(record)
        if self.bridge_kind == "matrices":  # given by the other program's labels, recorded by index
            bridge = self.build_bridge()
            user = [bridge.node_index(n) for n in user]
            if not isinstance(record, str):
                chosen = [bridge.node_index(n) for n in chosen]
        return user + [n for n in chosen if n not in user]

    # ------------------------------------------------------------------ train
    def build_train(self, name: str | None = None):
        """The train of the scenario (``name``: one of ``train_names`` for a multi-train sweep)."""
        if self.spec.trains and (name is None or name in self.train_names):
            return self.run_trains()[0]  # train 1 stands for the case where one Train is asked for
        if name is not None and name not in self.train_names:
            raise self._error("train.library", f"the scenario has no train {name!r}",
                              f"one of {', '.join(str(n) for n in self.train_names)}")
        if name is None:
            name = self.train_names[0]
        if name not in self._trains:
            self._trains[name] = self._make_train(name)
        return self._trains[name]

    def run_trains(self) -> list:
        """The Train of every [[trains]] table, in their order (built once)."""
        if "_run_trains" not in self.__dict__:
            trains = []
            for k, entry in enumerate(self.spec.trains or ()):
                name = entry.train
                if name is not None and name not in self._library_names:
                    raise self._error(f"trains[{k}].train", f"the [train] table has no train {name!r}",
                                      "one of [train] library: " + ", ".join(str(n) for n in self._library_names))
                key = name if name is not None else self._library_names[0]
                if key not in self._trains:
                    self._trains[key] = self._make_train(key)
                trains.append(self._trains[key])
            self._run_trains = trains
        return self._run_trains

    def train_runs(self, speed: float) -> list:
        """The :class:`trainbridge.TrainRun` of every [[trains]] table for a case at ``speed`` [m/s]
        (the speed of a table that gives none); ``track_line`` counted from 1 in the file."""
        from trainbridge.crossing import TrainRun

        runs = []
        for k, (entry, train) in enumerate(zip(self.spec.trains, self.run_trains())):
            if entry.speed is not None and entry.speed_kmh is not None:
                raise self._error(f"trains[{k}]", "both speed and speed_kmh are given", "one of them")
            own = entry.speed if entry.speed is not None else (
                None if entry.speed_kmh is None else kmh_to_ms(entry.speed_kmh))
            runs.append(TrainRun(train, float(speed if own is None else own), track_line=entry.track_line - 1,
                                 direction=entry.direction, name=entry.name or train.name))
        return runs

    def _make_train(self, library_name: str | None):
        from trainbridge.train import Train
        from trainbridge.vehicle import Vehicle

        spec = self.spec.train
        try:
            if spec.library:
                train = Train.from_library(library_name)  # the name was checked with the rules
            elif spec.formation:
                vehicles = []
                for k, vname in enumerate(spec.formation):
                    if vname not in _library.vehicle_names():
                        raise self._error(f"train.formation[{k}]", f"unknown vehicle {vname!r}",
                                          f"a library vehicle: {', '.join(_library.vehicle_names())}")
                    vehicles.append(Vehicle.from_library(vname))
                try:
                    train = Train(vehicles, spec.positions, name=spec.name or "formation")
                except InputError as err:
                    raise self._error("train.positions", str(err),
                                      "positions of vehicles that do not overlap") from None
            else:
                path = self._resolve(spec.file)
                if _file_problem(path):  # missing, or a FIFO, a device, a directory
                    raise self._error("train.file", f"the train file {str(path)!r} {_file_problem(path)}",
                                      "a TOML train file (relative paths start at the scenario's directory)")
                if _is_axle_table(spec.file):
                    try:
                        return Train.from_table(path, name=spec.name, sheet=spec.sheet)
                    except InputError as err:
                        raise self._error("train.file", str(err), "a table of axle positions and loads "
                                          "(docs/trains.md)") from None
                try:
                    train = Train.from_file(path, spec.train)
                except InputError as err:
                    raise self._error("train.file", str(err), "a train file in the library's layout "
                                      "(trainbridge.library)") from None
        except ScenarioError:
            raise
        except InputError as err:
            raise self._error("train", str(err), "a valid train") from None
        if spec.moving_forces and any(v.kind != "moving_forces" for v in train.vehicles):
            train = train.as_moving_forces()
        if spec.name and not spec.library:
            train.name = spec.name
        return train

    # ------------------------------------------------------------------ track
    def build_track(self, speed: float | None = None, seed: int | None = None):
        """The irregularity profile (None for a smooth track) of sample ``seed`` (default the
        first of :attr:`seeds`). A generated sample starts at the same abscissa for every speed
        and covers the approach, the bridge, the train and the run-out at ``speed`` or the
        scenario's fastest speed, whichever is higher. It is one object per seed, reused by every
        speed whose run fits in it: the series does not repeat within its harmonic period (at
        least 1024 harmonics, 2.1 km for a 2-80 m band), so the profile extends over that whole
        period, and a faster run (e.g. given on the command line) gets the same sample. Only a run
        longer than the period needs a longer period, hence another sample of that seed."""
        return self._with_closed_forms(self._random_track(speed, seed))

    def _random_track(self, speed, seed):
        """The measured profile or the spectrum sample (None: neither)."""
        spec = self.spec.track
        seed = self._check_seed(seed)
        if _measured(spec):
            if self._measured is None:
                from trainbridge.irregularity import read_measured_profile

                path = self._resolve(spec.profile)
                if _file_problem(path):  # missing, or a FIFO, a device, a directory
                    raise self._error("track.profile", f"the profile file {str(path)!r} {_file_problem(path)}",
                                      "a CSV file (relative paths start at the scenario's directory)")
                kwargs: dict[str, Any] = {"units": spec.units}
                if spec.dx is not None:
                    kwargs["dx"] = spec.dx
                if spec.band is not None:
                    kwargs["band"] = _band(self.path, spec.band)
                if spec.components is not None:  # the others are absent from the file on purpose: zero
                    kwargs["zero_channels"] = [c for c in ("vertical", "cross_level", "alignment", "gauge")
                                               if c not in spec.components]
                try:
                    self._measured = read_measured_profile(path, **kwargs)
                except InputError as err:
                    text = str(err).replace("(list deliberately absent channels in 'zero_channels')",
                                            "(list the components the file holds in track.components)")
                    raise self._error("track.profile", text, "a valid measured profile") from None
            return self._measured
        name = _spectrum_name(self.path, spec)
        if name is None:
            return None
        speed = max(self.speeds) if speed is None else max(float(speed), max(self.speeds))
        x_start, x_end = self._track_extent(speed)
        # The sample generate_profile draws for this run's length: the same series for every
        # length up to its default period (the shortest), else one whose period is the length.
        track = self._tracks.get((seed, None))
        if track is None:  # drawn for the scenario's own fastest run, whatever is asked first
            track = self._tracks[(seed, None)] = self._make_track(name, seed, *self._track_extent(max(self.speeds)))
        if track.x_end < x_end:
            key = (seed, round(x_end - x_start, 6))
            if key not in self._tracks:
                self._tracks[key] = self._make_track(name, seed, x_start, x_end)
            track = self._tracks[key]
        return track

    def closed_form_profiles(self) -> list:
        """The track's closed-form parts: the [track.profile] polyline and the [[track.defects]]
        (trainbridge.irregularity.PiecewiseLinearProfile, DippedWeld, RailJoint), checked."""
        if self.__dict__.get("_closed_forms") is None:
            self._closed_forms = _closed_form_profiles(self.path, self.spec.track)
        return self._closed_forms

    def _with_closed_forms(self, track):
        """``track`` plus the closed-form parts (one sum per random track, kept)."""
        parts = self.closed_form_profiles()
        if not parts:
            return track
        sums = self.__dict__.setdefault("_track_sums", {})
        key = id(track)
        if key not in sums:
            from trainbridge.irregularity import CompositeProfile

            sums[key] = (track, CompositeProfile(([track] if track is not None else []) + parts)
                         if track is not None or len(parts) > 1 else parts[0])
        return sums[key][1]

    def _check_seed(self, seed) -> int | None:
        """``seed`` as given to run/build_track: None -> the first of :attr:`seeds`."""
        if seed is None:
            return self.seeds[0]
        if self.seeds == [None]:
            raise self._error("track.seed", f"seed {seed!r} given, but the track has no spectrum sample "
                              f"({'a measured profile' if _measured(self.spec.track) else 'smooth'})",
                              "no seed (seed=None)")
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise self._error("track.seed", f"seed {seed!r} is not an integer >= 0", "an integer seed >= 0")
        return int(seed)

    def _track_extent(self, speed: float) -> tuple[float, float]:
        """The abscissae [m] a sample must cover for a run at ``speed`` (the same start for every speed)."""
        s0, s1 = self._track_line_extent()
        train_length = max(self.build_train(n).length for n in self.train_names)
        margin = 5.0  # m beyond the wheels' extreme positions
        if self.spec.trains:
            return self._trains_track_extent(speed, margin)
        return (s0 - self.spec.analysis.approach - train_length - margin,
                s1 + train_length + speed * self.spec.analysis.tail + margin)

    def _trains_track_extent(self, speed: float, margin: float) -> tuple[float, float]:
        """A bound of the abscissae every [[trains]] run reaches, whatever the meeting point and at
        every speed of the scenario up to ``speed``: a train starts at most r (line + approach)
        further back than the approach (r the ratio of the fastest to the slowest speed) and runs on
        until the slowest has left; so the same sample serves every case."""
        bridge = self.build_bridge()
        extents = [bridge.model.track_line_extent(k) if isinstance(bridge, Bridge) else bridge.track_line_extent(k)
                   for k in range(len(bridge.track_lines) if isinstance(bridge, Bridge) else bridge.n_track_lines)]
        s0, s1 = min(e[0] for e in extents), max(e[1] for e in extents)
        own = [e.speed if e.speed is not None else kmh_to_ms(e.speed_kmh) for e in self.spec.trains
               if e.speed is not None or e.speed_kmh is not None]
        speeds = own + ([float(speed), *self.speeds] if len(own) < len(self.spec.trains) else [])
        ratio = max(speeds) / min(speeds)
        a = self.spec.analysis
        length = max(t.length for t in self.run_trains())
        back = ratio * (s1 - s0 + a.approach) + a.approach + length + margin
        ahead = ratio * (back + s1 - s0 + length) + max(speeds) * a.tail + margin
        reach = max(back, ahead)
        return (s0 - reach, s1 + reach)

    def _make_track(self, name: str, seed: int, x_start: float, x_end: float):
        from trainbridge.irregularity import HarmonicProfile, generate_profile, spectrum_set

        spec = self.spec.track
        spectra = spectrum_set(name)
        if spec.components is not None:
            spectra = spectra.without(*[c for c in ("vertical", "cross_level", "alignment", "gauge")
                                        if c not in spec.components])
        band = None if spec.band is None else _band(self.path, spec.band)
        try:
            track = generate_profile(spectra, length=x_end - x_start, dx=spec.dx if spec.dx is not None else 0.25,
                                     band=band, seed=seed, x_start=x_start)
        except InputError as err:
            key = "track.dx" if "'dx'" in str(err) else ("track.band" if "band" in str(err) else "track")
            raise self._error(key, str(err), "a track sample the spectra and the grid can give") from None
        if track.period > track.length:  # the series is the same sample over its whole period
            track = HarmonicProfile(track.harmonics, track.x_start, track.x_start + track.period, track.dx,
                                    band=track.band, spectra=track.spectra, source=track.source, period=track.period)
        return track

    def _track_line_extent(self) -> tuple[float, float]:
        bridge = self.build_bridge()
        if isinstance(bridge, Bridge):
            return tuple(map(float, bridge.model.track_line_extent(0)))
        return bridge.track_line_extent(0)

    # ------------------------------------------------------------------ analysis
    def time_step(self, speed: float) -> float:
        """dt [s] at ``speed`` [m/s]: the given dt, or min(max_dt, max_travel / speed) (default rule
        0.05 m of travel per step and at most 1 ms, as trainbridge.simulate)."""
        a = self.spec.analysis
        if a.dt is not None:
            return float(a.dt)
        from trainbridge.subsystems import default_time_step

        rule = a.time_step or schema.TimeStepRule()
        return default_time_step(speed, rule.max_dt, rule.max_travel)

    def newmark(self) -> Newmark:
        n = self.spec.analysis.newmark
        if n.beta is None and n.gamma is None:
            return Newmark.hht(n.alpha) if n.alpha != 0.0 else Newmark()
        return Newmark(beta=n.beta if n.beta is not None else 0.25, gamma=n.gamma if n.gamma is not None else 0.5,
                       alpha=n.alpha)

    def isi_options(self):
        from trainbridge.isi import ISIOptions

        o = self.spec.analysis.isi
        values = o.model_dump(exclude={"aitken_bounds"})
        if o.aitken_bounds is not None:
            values["aitken_bounds"] = tuple(o.aitken_bounds)
        return ISIOptions(**values)

    def n_samples(self, speed: float, train: str | None = None) -> int:
        """Time samples of a run at ``speed``, as trainbridge.simulate lays out its grid (the front
        ``approach`` before the bridge, until the last axle has left plus ``tail``)."""
        from trainbridge.isi import plan_run

        a = self.spec.analysis
        if self.spec.trains:
            return self._trains_plan(speed, train).n_samples
        return plan_run(self.build_bridge(), self.build_train(train), speed, self.time_step(speed),
                        approach=a.approach, tail=a.tail).n_samples

    def meeting_point(self, train: str | None) -> float | None:
        """The meeting point [m] of the case named ``train`` (None: the first case's)."""
        if train is None:
            return self.meeting_points[0]
        return self.meeting_points[self.train_names.index(train)]

    def _trains_plan(self, speed: float, train: str | None):
        from trainbridge.crossing import plan_trains
        from trainbridge.subsystems import as_bridge_subsystem

        a = self.spec.analysis
        runs = self.train_runs(speed)
        try:
            return plan_trains(as_bridge_subsystem(self.build_bridge()), runs,
                               [np.asarray(r.train.axle_positions, dtype=float) for r in runs],
                               self.time_step(max(r.speed for r in runs)),
                               approach=a.approach, tail=a.tail, meeting_point=self.meeting_point(train))
        except InputError as err:
            raise self._error("meeting" if "meeting" in str(err) else "trains", str(err),
                              "trains on the bridge's track lines") from None

    def method(self, train: str | None = None) -> str:
        """The solver a run of ``train`` uses: analysis.method when it is "isi" or "coupled", else
        ("auto", the default) the one measured faster for the case (one thread per case as in a
        sweep, both solvers interleaved in one process, load average 9-11 on 2 cores; see
        bench/python/bench_interaction_sweep.py and bench/README.md):

        - "coupled" for our own FE bridge (a girder, a model file, bridge.matrices) crossed by
          vehicles with DOFs: one coupled run against the ISI's 4 to 9 bridge and vehicle passes
          (ICE3 over 3 x 32 m, 250 and 350 km/h: 0.58-0.93x the ISI's time; the Biggs sprung
          mass: 0.15-0.19x);
        - "isi" otherwise: moving forces (their ISI is exact after one bridge pass: 0.56-0.65x the
          coupled solver's time on the HSLM 15 m example), analysis.modes or
          analysis.isi.moving_masses (options of the iteration), an external bridge (the coupled
          solver needs our own FE model in every step)."""
        chosen = self.spec.analysis.method
        if chosen != "auto":
            return chosen
        a = self.spec.analysis
        if not self.own_bridge or a.modes is not None or a.isi.moving_masses:
            return "isi"
        if self.spec.trains:
            return "isi"  # the coupled solver runs one train on one line
        if all(v.kind == "moving_forces" for v in self.build_train(train).vehicles):
            return "isi"
        return "coupled"

    # ------------------------------------------------------------------ motion
    def motion(self, speed: float, bridge=None, train=None):
        """The :class:`trainbridge.motion.ConstantAcceleration` of a case at initial ``speed`` [m/s]
        under ``[analysis] acceleration`` (and ``final_speed_kmh``), or None at constant speed."""
        a = self.spec.analysis
        if a.acceleration is None or a.acceleration == 0:
            if a.final_speed_kmh is not None or a.longitudinal_force != "ignore":
                key = "final_speed_kmh" if a.final_speed_kmh is not None else "longitudinal_force"
                raise self._error(f"analysis.{key}", "given without analysis.acceleration",
                                  "analysis.acceleration (m/s^2, not 0) with it, or leave it out")
            return None
        if self.spec.trains:
            raise self._error("analysis.acceleration", "a changing speed is not available with [[trains]] tables",
                              "constant speeds for several trains (or one train without [[trains]])")
        from trainbridge.motion import ConstantAcceleration

        final = None if a.final_speed_kmh is None else kmh_to_ms(a.final_speed_kmh)
        try:
            return ConstantAcceleration(speed, float(a.acceleration), final_speed=final)
        except InputError as err:
            key = "final_speed_kmh" if "final_speed" in str(err) else "acceleration"
            raise self._error(f"analysis.{key}", str(err).replace("ConstantAcceleration: ", ""),
                              "a final speed the acceleration reaches from each case's speed") from None

    def _motion_distance(self, bridge, train) -> float:
        """The front's travel [m] until the last wheelset leaves track line 1."""
        from trainbridge.subsystems import as_bridge_subsystem

        s0, s1 = as_bridge_subsystem(bridge).track_line_extent(0)
        return float(self.spec.analysis.approach + (s1 - s0) + np.max(train.axle_positions))

    # ------------------------------------------------------------------ run
    def run(self, speed: float, progress: Callable | None = None, train: str | None = None,
            threads: int | None = None, seed: int | None = None, *, allow_large: bool = False):
        """One crossing at ``speed`` [m/s] (of ``train``, for a multi-train scenario; default its
        first train) over irregularity sample ``seed`` (default the first of :attr:`seeds`) by
        trainbridge.simulate; returns a Result with the deck nodes recorded, the quasi-static pass
        (``static_node_displacement``) and the scenario's metadata (with the ``seed`` and the
        ``method`` used). ``progress(pass_number, force_residual, deck_residual)`` is passed on to
        simulate; ``threads`` overrides analysis.threads (e.g. 1 per worker of a parallel sweep).
        A case whose memory estimate exceeds the limit is refused before anything is allocated
        (:meth:`check_memory`) unless ``allow_large``."""
        from trainbridge import isi

        if isinstance(speed, bool) or not isinstance(speed, (int, float)) or not (math.isfinite(speed) and speed > 0):
            raise self._error("analysis.speed", f"run speed {speed!r} is not a positive number", "a speed in m/s")
        speed = float(speed)
        seed = self._check_seed(seed)
        if not allow_large:
            self.check_memory([speed], [train] if train is not None else self.train_names[:1])
        bridge = self.build_bridge()
        if self.bridge_kind == "batch":  # each case in a directory of its own (sweeps run cases in parallel)
            bridge = self._external.subsystem_for_case(Case(speed, train, "", seed, len(self.seeds) > 1).file_stem)
        train_obj = self.build_train(train)
        track = self.build_track(speed, seed)
        record = self.record_nodes()
        a = self.spec.analysis
        method = self.method(train)
        kwargs: dict[str, Any] = dict(
            track=track, dt=self.time_step(speed), method=method, options=self.isi_options(),
            newmark=self.newmark(), approach=a.approach, tail=a.tail, record_nodes=record,
            irregularity_ramp=self.spec.track.ramp if self.spec.track is not None else None,
            floor_points=np.asarray(self.output.floor_points, dtype=float) if self.output.floor_points else None,
            threads=a.threads if threads is None else int(threads), modes=a.modes, progress=progress)
        sections = self.load_effect_sections(bridge)
        if sections:
            kwargs["sections"] = sections
        motion = self.motion(speed, bridge, train_obj)
        if motion is not None:  # a train that accelerates or brakes from the case's speed
            top = motion.max_speed(float(motion.time_at(self._motion_distance(bridge, train_obj))) + a.tail)
            kwargs.update(dt=self.time_step(top), track=self.build_track(top, seed),
                          longitudinal_force=a.longitudinal_force)
        try:
            if motion is not None:
                result = isi.simulate(bridge, train_obj, None, motion=motion, **kwargs)
            elif self.spec.trains:
                runs = self.train_runs(speed)
                kwargs["dt"] = self.time_step(max(r.speed for r in runs))  # the fastest train's travel per step
                result = isi.simulate(bridge, runs, None, meeting_point=self.meeting_point(train), **kwargs)
            else:
                result = isi.simulate(bridge, train_obj, speed, **kwargs)
        except ScenarioError:
            raise
        except InputError as err:
            text = str(err)
            where = "track" if text.startswith("track") else (
                "trains" if self.spec.trains and ("train " in text or "TrainRun" in text) else "analysis")
            raise self._error(where, text, "inputs the simulation accepts") from None
        if isinstance(bridge, Bridge):
            # the quasi-static pass: the same wheel loads at the same positions, applied statically
            result.static_node_displacement = self._static_pass(bridge, train_obj, result, record)
        # else (modal table, OpenSees, batch): no static solve of the other program's structure, so
        # static_node_displacement stays None and the dynamic amplification is not evaluated
        result.metadata.update(self.metadata(speed, train, record, seed=seed, method=method))
        result.metadata["track_maintenance"] = self.spec.checks.track_maintenance
        if not isinstance(bridge, Bridge):
            result.metadata["bridge_subsystem"] = self._subsystem_info()
            result.metadata["static_pass"] = (
                f"not computed: the bridge is a {external_bridges.KIND_NAMES[self.bridge_kind].split(' (')[0]}, "
                f"solved by its own program, and the quasi-static pass needs our own FE model (a girder, a model "
                f"file or bridge.matrices)")
        return result

    #: time steps per block of the kept quasi-static pass (:meth:`_static_pass`), and the grids kept
    STATIC_BLOCK = 4096
    STATIC_GRIDS_KEPT = 4

    def _static_pass(self, bridge: Bridge, train, result, record: list[int]) -> np.ndarray:
        """The quasi-static pass of ``result``: the record nodes' displacements under the static
        wheel loads at every step's positions. It depends on the speed only through the travel per
        step h = speed x dt, the same for every speed at a fixed travel per step (0.05 m above
        180 km/h), so it is computed on the positions front + n h - offsets in blocks of
        :attr:`STATIC_BLOCK` steps at fixed n, kept, and each run takes its first steps: every
        block is a function of its own positions alone (the same bits whatever ran before, as a
        resumed sweep needs). A run whose positions are not on that grid to 1 nm (a step of its
        own) is solved as it is."""
        positions = result.wheelset_position
        n_samples = positions.shape[0]
        static = result.static_forces
        lines = (result.metadata or {}).get("wheelset_track_line")
        if lines is not None:  # several trains: each wheelset on its own line, no common grid
            forces = np.broadcast_to(static[None, :, :], positions.shape + (4,))
            return bridge.run_static_loads(positions, forces, track_line=np.asarray(lines, dtype=np.int32),
                                           record_nodes=record)
        h = float(f"{result.speed * result.dt:.13e}")
        offsets = positions[0, 0] - positions[0]
        front = float(positions[0, 0] + offsets[0])
        grid = front + h * np.arange(n_samples)[:, None] - offsets[None, :]
        if np.abs(grid - positions).max() > 1e-9:  # pragma: no cover - positions off their own grid
            forces = np.broadcast_to(static[None, :, :], positions.shape + (4,))
            return bridge.run_static_loads(positions, forces, track_line=0, record_nodes=record)
        key = (id(bridge), id(train), h, front, tuple(np.round(offsets, 12)), tuple(record))
        kept = self.__dict__.setdefault("_static_blocks", {})
        blocks = kept.pop(key, {})
        kept[key] = blocks  # the most recent last; a few grids kept (a block of 33 nodes is 6.5 MB)
        while len(kept) > self.STATIC_GRIDS_KEPT:
            del kept[next(iter(kept))]
        out = np.empty((n_samples, len(record), 6))
        for b in range(-(-n_samples // self.STATIC_BLOCK)):
            if b not in blocks:
                n = b * self.STATIC_BLOCK + np.arange(self.STATIC_BLOCK)
                where = front + h * n[:, None] - offsets[None, :]
                forces = np.broadcast_to(static[None, :, :], where.shape + (4,))
                blocks[b] = bridge.run_static_loads(where, forces, track_line=0, record_nodes=record)
            first = b * self.STATIC_BLOCK
            rows = min(self.STATIC_BLOCK, n_samples - first)
            out[first:first + rows] = blocks[b][:rows]
        return out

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
            "analysis": {"method": self.method(), "method_given": a.method, "modes": a.modes, "n_speeds": len(self.speeds),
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
        if _measured(spec):
            return {"kind": "measured", "profile": str(self._resolve(spec.profile))}
        name = _spectrum_name(self.path, spec)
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
                     f"{a['n_speeds']} speed(s) {min(speeds) / KMH:g}-{max(speeds) / KMH:g} km/h, {a['n_cases']} case(s)")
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
        lines.append(f"checks: {ch['code']}" + (f", line speed {ch['line_speed'] / KMH:g} km/h" if ch["line_speed"] else "")
                     + (", limits " + ", ".join(f"{k}={v:g}" for k, v in ch["limits"].items()) if ch["limits"] else ""))
        return "\n".join(lines)

    # ------------------------------------------------------------------ helpers
    def input_files(self) -> dict[str, Path]:
        """The files the scenario reads besides itself, by key: ``bridge.model``, ``train.file``,
        ``track.profile`` (those given), and the files of an external bridge (``bridge.matrices.path``,
        ``bridge.modes.path``, ``bridge.opensees.script``, ``bridge.batch.nodes``, ...)."""
        given = {"bridge.model": self.spec.bridge.model, "train.file": self.spec.train.file,
                 "track.profile": self.spec.track.profile if _measured(self.spec.track) else None}
        files = {key: self._resolve(value) for key, value in given.items() if value is not None}
        external = self.external_bridge()
        if external is not None:  # the files of an external bridge kind, by their keys
            for key, path in external.files.items():
                if path.is_dir():  # a matrix or modal-table directory: the files in it
                    files.update({f"{key}/{f.name}": f for f in sorted(path.iterdir()) if f.is_file()})
                else:
                    files[key] = path
        return files

    def _resolve(self, relative: str) -> Path:
        p = Path(relative).expanduser()
        return p if p.is_absolute() else (self.directory / p)

    def input_sha256(self) -> dict[str, str]:
        """key -> SHA-256 of each file of :meth:`input_files`, hashed on the first call (for a
        scenario built from a sweep's text, the hashes it was verified against) and kept."""
        if self._input_sha256 is None:
            self._input_sha256 = {key: _sha256_of(path) for key, path in self.input_files().items()}
            self._input_stats = {key: _stat_of(path) for key, path in self.input_files().items()}
        return dict(self._input_sha256)

    def verify_inputs(self, expected: dict[str, str]) -> None:
        """A ScenarioError naming the file unless every file the scenario reads has the content
        ``expected`` gives (key -> SHA-256, as :meth:`input_sha256`), a file missing or added
        included. A file unchanged (size, modification time, inode) since it was last verified is
        not read again, so that a check before every case costs a few ``stat`` calls."""
        files = self.input_files()
        stats = getattr(self, "_input_stats", None) or {}
        known = self._input_sha256 or {}
        for key in sorted(set(files) | set(expected)):
            path = files.get(key)
            if path is None or key not in expected:
                where = f"{str(path)!r} is read but" if path is not None else "the file was given but is"
                raise self._error(key, f"{where} not among the files the sweep started from",
                                  "the scenario's files as they were when the sweep started (run the sweep again)")
            stat = _stat_of(path)
            if stat is not None and stats.get(key) == stat and known.get(key) == expected[key]:
                continue
            digest = _sha256_of(path)
            if digest != expected[key]:
                raise self._error(key, f"the file {str(path)!r} changed since the sweep started (its SHA-256 "
                                  f"is now {digest[:12]}..., the sweep's {expected[key][:12]}...); not used",
                                  "the file's content the sweep started from (run the sweep again)")
            known[key], stats[key] = digest, stat
        self._input_sha256, self._input_stats = dict(known), stats

    def __repr__(self) -> str:
        return f"Scenario({self.name!r}, {len(self.cases)} case(s), {self.path})"


# ------------------------------------------------------------------------------- subsystems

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
        lines.append("  mass per length: " + ", ".join(f"{k} {v / 1e3:.3f} t/m" for k, v in b["mass_per_length"].items()))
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


# ---------------------------------------------------------------------------------- validation
def _speeds(path: Path, a: schema.AnalysisSpec) -> list[float]:
    given = [k for k in schema.SPEED_KEYS if getattr(a, k) is not None]
    if not given:
        raise ScenarioError(path, "analysis.speed", "missing value",
                            "one of analysis.speed, speeds or speed_range (m/s or with a unit) or speed_kmh, "
                            "speeds_kmh or speed_range_kmh (km/h)")
    if len(given) > 1:
        raise ScenarioError(path, f"analysis.{given[1]}", f"given together with analysis.{given[0]}",
                            "exactly one way of giving the speeds")
    key = given[0]
    value = getattr(a, key)
    convert = kmh_to_ms if key.endswith("_kmh") else float  # the conversion of the command line
    if key.startswith("speed_range"):
        start, stop, step = value.start, value.stop, value.step
        if stop < start:
            raise ScenarioError(path, f"analysis.{key}.stop", f"stop {stop:g} is below start {start:g}",
                                "stop >= start")
        count = (stop - start) / step * (1 + 1e-12) + 1e-9
        if not count < 10000:
            raise ScenarioError(path, f"analysis.{key}.step", f"the range gives {count:.3g} speeds",
                                "at most 10000 speeds")
        n = int(math.floor(count)) + 1
        return [convert(start + k * step) for k in range(n)]
    values = [convert(v) for v in (value if isinstance(value, list) else [value])]
    stems = [f"{v / KMH:07.2f}" for v in values]  # as Case.file_stem: one results file per speed
    for k, stem in enumerate(stems):
        if stem in stems[:k]:
            raise ScenarioError(path, f"analysis.{key}[{k}]", f"{values[k] / KMH:g} km/h is listed twice (as "
                                f"analysis.{key}[{stems.index(stem)}], to 0.01 km/h)", "distinct speeds")
    return values


def _seed_list(seeds: list[int]) -> str:
    """'7-31' for consecutive seeds, else the first ones listed."""
    if seeds == list(range(seeds[0], seeds[0] + len(seeds))):
        return f"{seeds[0]}-{seeds[-1]}"
    return ", ".join(map(str, seeds[:5])) + (", ..." if len(seeds) > 5 else "")


def _is_axle_table(file: str | None) -> bool:
    """True when [train] file names a table of axle positions and loads (by its suffix)."""
    from trainbridge.train_table import EXCEL_SUFFIXES, TEXT_SUFFIXES

    return file is not None and Path(file).suffix.lower() in EXCEL_SUFFIXES + TEXT_SUFFIXES


def _measured(track: schema.TrackSpec) -> bool:
    """True when track.profile names a measured profile file (not a [track.profile] table)."""
    return isinstance(track.profile, str)


def _closed_form_profiles(path: Path, track: schema.TrackSpec) -> list:
    """The [track.profile] table and the [[track.defects]] as profiles; errors name the key."""
    from trainbridge.irregularity import DEFECT_KINDS, PiecewiseLinearProfile

    parts = []
    if track.profile is not None and not _measured(track):
        p = track.profile
        source = f"piecewise linear through {len(p.points)} points ({p.rail} rails)"
        try:
            parts.append(PiecewiseLinearProfile(p.points, rounding=p.rounding, radius=p.radius, rail=p.rail,
                                                source=source))
        except InputError as err:
            raise ScenarioError(path, "track.profile", str(err).replace(f"{source}: ", ""),
                                "points with x increasing, and a rounding or radius that fits between the kinks"
                                ) from None
    for k, d in enumerate(track.defects):
        key = f"track.defects[{k}]"
        extra = {name: getattr(d, name) for name in ("shape", "rounding", "short_depth", "short_length")
                 if getattr(d, name) is not None}
        if d.kind == "dipped_weld" and extra:
            raise ScenarioError(path, f"{key}.{next(iter(extra))}", "only for kind = \"rail_joint\"",
                                "x, depth, length and rail for a dipped weld")
        try:
            parts.append(DEFECT_KINDS[d.kind](d.x, d.depth, d.length, d.rail, **extra))
        except InputError as err:
            raise ScenarioError(path, key, str(err), "a defect with a valid shape") from None
    return parts


def _seeds(track: schema.TrackSpec) -> list[int | None]:
    """The seeds of the scenario's irregularity samples (checked by _check_rules): ``seeds``, or
    ``seed, seed + 1, ...`` (``samples`` of them, default 1); ``[None]`` without a spectrum."""
    if _measured(track) or track.spectrum is None or track.spectrum == "none":
        return [None]
    if track.seeds is not None:
        return [int(s) for s in track.seeds]
    return [int(track.seed) + k for k in range(track.samples or 1)]


def _output(path: Path, o: schema.OutputSpec) -> OutputSettings:
    directory = None
    if o.directory is not None:
        d = Path(o.directory).expanduser()
        directory = d if d.is_absolute() else path.parent / d
    for key, values in (("record", [] if isinstance(o.record, str) else o.record), ("channels", o.channels or [])):
        for k, value in enumerate(values):
            if value in values[:k]:
                raise ScenarioError(path, f"output.{key}[{k}]", f"{value!r} is listed twice (as output.{key}"
                                    f"[{values.index(value)}])", "distinct entries")
    stems = [f"{v:07.2f}" for v in o.history_speeds_kmh]  # the resolution of the case file names
    for k, stem in enumerate(stems):
        if stem in stems[:k]:
            raise ScenarioError(path, f"output.history_speeds_kmh[{k}]", f"{o.history_speeds_kmh[k]:g} km/h is "
                                f"listed twice (to 0.01 km/h)", "distinct speeds")
    return OutputSettings(format=o.format, suffix=RESULT_SUFFIX[o.format], directory=directory,
                          record_nodes=tuple(o.record_nodes), floor_points=tuple(tuple(p) for p in o.floor_points),
                          record=o.record if isinstance(o.record, str) else tuple(o.record),
                          channels=None if o.channels is None else tuple(o.channels), precision=o.precision,
                          compress=o.compress, histories=o.histories,
                          history_speeds=tuple(kmh_to_ms(v) for v in o.history_speeds_kmh))


def _band(path: Path, band: Any) -> Any:
    from trainbridge.irregularity import NAMED_BANDS, resolve_band
    from trainbridge.scenario import units as u

    if isinstance(band, str):
        if band not in NAMED_BANDS:
            raise ScenarioError(path, "track.band", f"unknown band {band!r}",
                                f"[lambda_min, lambda_max] in m or one of {', '.join(NAMED_BANDS)}")
        return band
    if not isinstance(band, list) or len(band) != 2:
        raise ScenarioError(path, "track.band", f"got {band!r}", "[lambda_min, lambda_max] wavelengths in m "
                            "(numbers or strings with a unit) or a band name")
    out = []
    for k, item in enumerate(band):
        if isinstance(item, bool) or not isinstance(item, (int, float, str)):
            raise ScenarioError(path, f"track.band[{k}]", f"got {item!r}", "a wavelength (m or with a unit)")
        try:
            value = u.parse_quantity(item, u.LENGTH) if isinstance(item, str) else float(item)
        except ValueError as err:
            problem, _, expected = str(err).partition("; expected ")
            raise ScenarioError(path, f"track.band[{k}]", problem, expected) from None
        if not (math.isfinite(value) and value > 0):
            raise ScenarioError(path, f"track.band[{k}]", f"{item!r} is not a positive finite wavelength",
                                "a wavelength > 0")
        out.append(value)
    try:
        return resolve_band(tuple(out))
    except InputError as err:
        raise ScenarioError(path, "track.band", str(err), "lambda_min < lambda_max") from None


def _spectrum_name(path: Path, spec: schema.TrackSpec) -> str | None:
    from trainbridge.irregularity import SPECTRUM_NAMES

    if spec.spectrum is None or spec.spectrum == "none":
        return None
    name = spec.spectrum
    cls = spec.track_class
    if cls is not None:
        if isinstance(cls, bool) or not isinstance(cls, (int, str)):
            raise ScenarioError(path, "track.class", f"got {cls!r}", "'low' or 'high' (German) or an integer 1-6 "
                                "(FRA)")
        name = f"{name}_{cls}"
    if name not in SPECTRUM_NAMES:
        families = {n.rsplit("_", 1)[0] for n in SPECTRUM_NAMES}
        key = "track.class" if cls is not None and spec.spectrum in families else "track.spectrum"
        raise ScenarioError(path, key, f"unknown spectrum set {name!r}",
                            f"one of {', '.join(SPECTRUM_NAMES)} (or spectrum 'german' with class 'low'/'high', "
                            f"'fra' with class 1-6, or 'none')")
    return name


def _check_rules(path: Path, spec: schema.ScenarioSpec) -> None:
    """Rules across keys, with the key path of the offending value."""
    b = spec.bridge
    external_bridges.check_bridge_rules(path, b)
    kind = external_bridges.bridge_kind(b)
    if kind in schema.EXTERNAL_KINDS:
        a = spec.analysis
        if kind != "matrices" and a.modes is not None:
            raise ScenarioError(path, "analysis.modes", f"not with bridge.{kind} (the bridge is solved as it is)",
                                "no analysis.modes (modal superposition of our own FE model: bridge.matrices, a "
                                "girder or a model file)")
        if kind != "matrices" and a.method == "coupled":
            raise ScenarioError(path, "analysis.method", f"'coupled' with bridge.{kind}: the coupled solver needs our "
                                "own FE bridge in every step", "method = 'isi' (or bridge.matrices, a girder or a "
                                "model file)")
        if kind in ("opensees", "batch") and a.isi.moving_masses:
            raise ScenarioError(path, "analysis.isi.moving_masses", f"not supported by bridge.{kind}",
                                "moving_masses = false")
    elif b.model is not None:
        for key in schema.PARAMETRIC_KEYS:
            if getattr(b, key) is not None:
                raise ScenarioError(path, f"bridge.{key}", "not allowed together with bridge.model",
                                    "either a model file or the parametric girder keys")
    else:
        if b.spans is None:
            raise ScenarioError(path, "bridge.spans", "missing value",
                                "a list of span lengths (or bridge.model = a model file, or one of bridge.matrices, "
                                "modes, opensees, batch)")
        if b.section is None:
            raise ScenarioError(path, "bridge.section", "missing value", "a [bridge.section] table")
        s = b.section
        if (s.G is None) == (s.nu is None):
            raise ScenarioError(path, "bridge.section.nu" if s.nu is not None else "bridge.section.G",
                                "give exactly one of G and nu" if s.nu is not None else "missing value",
                                "the shear modulus G or Poisson's ratio nu")
    if spec.meeting is not None and not spec.trains:
        raise ScenarioError(path, "meeting", "a meeting point without [[trains]]",
                            "two or more [[trains]] tables, each with its track_line and direction")
    for k, entry in enumerate(spec.trains or ()):
        if entry.speed is not None and entry.speed_kmh is not None:
            raise ScenarioError(path, f"trains[{k}].speed_kmh", "given together with speed", "one of them")
        if entry.train is not None and entry.train not in (t_lib := (spec.train.library or [])):
            raise ScenarioError(path, f"trains[{k}].train", f"{entry.train!r} is not a train of the [train] table",
                                "one of [train] library: " + (", ".join(t_lib) or "(none: leave train out)"))
    if spec.trains and spec.analysis.method == "coupled":
        raise ScenarioError(path, "analysis.method", "'coupled' with [[trains]]: the coupled solver runs one train "
                            "on one track line", "method = 'isi' or 'auto' (all trains through the ISI)")
    ramp = spec.track.ramp if spec.track is not None else None
    if ramp is not None and ramp > spec.analysis.approach:
        raise ScenarioError(path, "track.ramp", f"{ramp:g} m is longer than analysis.approach = "
                            f"{spec.analysis.approach:g} m", "a fade-in that ends before the train reaches the bridge")
    t = spec.train
    ways = [k for k in ("library", "formation", "file") if getattr(t, k) is not None]
    if not ways:
        raise ScenarioError(path, "train.library", "missing value",
                            "one of train.library (a library train or a list), train.formation (library vehicles) "
                            "or train.file (a train file)")
    if len(ways) > 1:
        raise ScenarioError(path, f"train.{ways[1]}", f"given together with train.{ways[0]}",
                            "exactly one of library, formation, file")
    if t.positions is not None and t.formation is None:
        raise ScenarioError(path, "train.positions", "only with train.formation", "no positions here")
    if t.positions is not None and len(t.positions) != len(t.formation):
        raise ScenarioError(path, "train.positions", f"{len(t.positions)} positions for {len(t.formation)} vehicles",
                            "one position per vehicle")
    if t.train is not None and t.file is None:
        raise ScenarioError(path, "train.train", "only with train.file", "no train name here")
    if t.train is not None and _is_axle_table(t.file):
        raise ScenarioError(path, "train.train", "not with an axle table (one train per table)",
                            "train.name to name it")
    if t.sheet is not None and not (t.file is not None and Path(t.file).suffix.lower() in (".xlsx", ".xlsm")):
        raise ScenarioError(path, "train.sheet", "only with an Excel axle table (train.file = \"....xlsx\")",
                            "no sheet here")
    if t.library:
        names = _library.train_names()
        for k, name in enumerate(t.library):
            if name not in names:
                raise ScenarioError(path, f"train.library[{k}]" if len(t.library) > 1 else "train.library",
                                    f"unknown train {name!r}", f"a library train: {', '.join(names)}")
        if len(set(t.library)) != len(t.library):
            raise ScenarioError(path, "train.library", "a train is listed twice", "distinct train names")
    tr = spec.track
    if _measured(tr):
        for key in ("spectrum", "track_class", "seed", "samples", "seeds"):
            if getattr(tr, key) is not None:
                name = "class" if key == "track_class" else key
                raise ScenarioError(path, f"track.{name}", "not allowed with track.profile (a measured profile)",
                                    "either a measured profile or a spectrum sample")
    elif tr.spectrum is not None and tr.spectrum != "none":
        _spectrum_name(path, tr)
        if tr.seeds is not None:
            for key in ("seed", "samples"):
                if getattr(tr, key) is not None:
                    raise ScenarioError(path, f"track.{key}", "given together with track.seeds",
                                        "either seeds = [...] or seed (and samples)")
            for k, value in enumerate(tr.seeds):
                if value in tr.seeds[:k]:
                    raise ScenarioError(path, f"track.seeds[{k}]", f"seed {value} is listed twice (as "
                                        f"track.seeds[{tr.seeds.index(value)}])", "distinct seeds")
        elif tr.seed is None:
            raise ScenarioError(path, "track.seed", "missing value",
                                "an integer seed, so that the sample can be reproduced (or seeds = [...])")
        if tr.band is not None:
            _band(path, tr.band)
    else:
        for key in ("track_class", "seed", "samples", "seeds", "band", "dx", "components", "units"):
            if getattr(tr, key) is not None:
                name = "class" if key == "track_class" else key
                raise ScenarioError(path, f"track.{name}", "given without track.spectrum or track.profile",
                                    "a spectrum (with class, band, seed, samples, dx) or a measured profile")
    if tr.units is not None and not _measured(tr):
        raise ScenarioError(path, "track.units", "only with track.profile", "no units here")
    _closed_form_profiles(path, tr)  # the polyline and the defects: their errors name the key
    a = spec.analysis
    if a.dt is not None and a.time_step is not None:
        raise ScenarioError(path, "analysis.time_step", "given together with analysis.dt",
                            "either a fixed dt or a rule")
    n = a.newmark
    beta = n.beta if n.beta is not None else ((1 - n.alpha) ** 2 / 4 if n.gamma is None else 0.25)
    gamma = n.gamma if n.gamma is not None else (0.5 - n.alpha if n.beta is None else 0.5)
    if n.alpha != 0.0 and (n.beta is None) != (n.gamma is None):
        raise ScenarioError(path, "analysis.newmark", "HHT alpha with only one of beta, gamma",
                            "alpha alone (the HHT set) or alpha with both beta and gamma")
    if beta < (gamma + 0.5) ** 2 / 4 - 1e-12:
        raise ScenarioError(path, "analysis.newmark.beta", f"beta = {beta:g} with gamma = {gamma:g} is only "
                            "conditionally stable", f"beta >= (gamma + 1/2)^2/4 = {(gamma + 0.5) ** 2 / 4:g}")
    if a.method == "coupled" and a.modes is not None:
        raise ScenarioError(path, "analysis.modes", "the coupled method solves the full FE bridge",
                            "no modes with method = 'coupled'")
    if a.isi.aitken_bounds is not None and not a.isi.aitken_bounds[0] < a.isi.aitken_bounds[1]:
        raise ScenarioError(path, "analysis.isi.aitken_bounds", f"{a.isi.aitken_bounds} does not increase",
                            "[low, high] with 0 < low < high")
    c = spec.checks
    if c.line_speed is not None and c.line_speed_kmh is not None:
        raise ScenarioError(path, "checks.line_speed_kmh", "given together with checks.line_speed",
                            "one line speed")


def _listed_nodes(output: OutputSettings):
    """(key, position, node) of every node [output] names: record_nodes and a record list."""
    yield from (("record_nodes", k, node) for k, node in enumerate(output.record_nodes))
    if not isinstance(output.record, str):
        yield from (("record", k, node) for k, node in enumerate(output.record))


def _check_built(scenario: Scenario) -> None:
    """Build the bridge, the trains and the track once, so that their errors show at load time."""
    bridge = scenario.build_bridge()
    external = scenario.external_bridge()
    if external is None:
        n = bridge.n_nodes
        for key, k, node in _listed_nodes(scenario.output):
            if node >= n:
                raise scenario._error(f"output.{key}[{k}]", f"node {node} does not exist",
                                      f"a node index in [0, {n})")
    else:
        # a subsystem returns the histories of its deck nodes (and the nodes it was told of) only
        known = frozenset(int(n) for n in bridge.node_labels) if scenario.bridge_kind == "matrices" else (
            external.node_labels if scenario.bridge_kind == "modes" else frozenset(scenario.deck_nodes()))
        for key, k, node in _listed_nodes(scenario.output):
            if node not in known:
                raise scenario._error(f"output.{key}[{k}]", f"node {node} is not a node of the "
                                      f"{scenario.bridge_kind} bridge", "a deck node label "
                                      f"({', '.join(map(str, sorted(known)[:5]))}, ...)")
    modes = scenario.spec.analysis.modes
    if modes is not None and modes >= bridge.n_dofs:
        raise scenario._error("analysis.modes", f"{modes} modes for {bridge.n_dofs} free DOFs",
                              f"fewer modes than free DOFs (< {bridge.n_dofs})")
    for name in scenario.train_names:
        scenario.build_train(name)
    track = scenario.build_track()
    if _measured(scenario.spec.track):
        _check_profile_covers_the_run(scenario, bridge, scenario._random_track(None, None))


def _check_profile_covers_the_run(scenario: Scenario, bridge: Bridge, track) -> None:
    """A measured profile must cover every wheel position of every case (as simulate lays out the
    run: the front starts ``approach`` before the bridge; the run ends ``tail`` after the last axle
    has left); checked at the fastest speed, whose run-out reaches furthest."""
    from trainbridge.isi import plan_run

    v = max(scenario.speeds)
    a = scenario.spec.analysis
    for name in scenario.train_names:
        plan = plan_run(bridge, scenario.build_train(name), v, scenario.time_step(v), approach=a.approach, tail=a.tail)
        start, end = float(plan.positions.min()), float(plan.positions.max())
        if start < track.x_start - 1e-9 or end > track.x_end + 1e-9:
            raise scenario._error(
                "track.profile", f"the profile covers {track.x_start:g} to {track.x_end:g} m but the wheels run over "
                f"{start:g} to {end:g} m at {v / KMH:g} km/h (approach, bridge, train length, run-out)",
                "a profile over the whole run (or a shorter analysis.approach / analysis.tail)")


def _sha256_of(path: Path) -> str:
    import hashlib

    with open(path, "rb") as handle:
        return hashlib.file_digest(handle, "sha256").hexdigest()


def _stat_of(path: Path):
    try:
        info = path.stat()
    except OSError:
        return None
    return (info.st_size, info.st_mtime_ns, info.st_ino, info.st_dev)


def load_scenario_text(text: str, path, input_sha256: dict[str, str] | None = None) -> Scenario:
    """The scenario of ``text``, the exact text of the scenario file ``path`` as it was read and
    hashed (a sweep ships it to its workers): ``path`` itself is not read, its relative files are
    resolved against its directory. ``input_sha256`` (key -> SHA-256, as
    :meth:`Scenario.input_sha256`): the contents the files it reads must have, verified once the
    scenario is built and before it is used; a file that differs is a :class:`ScenarioError`
    naming it, never used silently."""
    import tomllib

    from trainbridge.scenario.errors import toml_syntax_error

    path = Path(path).expanduser().resolve()
    try:
        document = tomllib.loads(text)
    except ValueError as err:  # TOMLDecodeError, or an integer of more digits than Python converts
        raise toml_syntax_error(path, err) from None
    scenario = _scenario_of(path, text, document)
    if input_sha256 is not None:
        scenario.verify_inputs(input_sha256)
    return scenario


def load_scenario(path) -> Scenario:
    """Read, validate and check a scenario file; every problem is a :class:`ScenarioError`."""
    path = Path(path).expanduser().resolve()
    text, document = read_toml(path, "scenario file")
    return _scenario_of(path, text, document)


def _scenario_of(path: Path, text: str, document) -> Scenario:
    try:
        spec = schema.ScenarioSpec.model_validate(document)
    except ValidationError as err:
        raise from_validation_error(path, err, schema.ScenarioSpec) from None
    _check_rules(path, spec)
    scenario = Scenario(path, text, spec)
    try:
        _check_built(scenario)
    except ScenarioError:
        raise
    except TrainbridgeError as err:  # anything the library finds that the rules above missed
        raise ScenarioError(path, "(model)", str(err), "a scenario the library accepts") from None
    except (ArithmeticError, RuntimeError, np.linalg.LinAlgError) as err:
        # numerical failure while assembling or analysing an extreme (but in-range) model
        raise ScenarioError(path, "(model)", f"the model cannot be analysed ({type(err).__name__}: {err})",
                            "section, mass and stiffness values of a realistic structure") from None
    try:  # the files' hashes as near as can be to when they were read (a sweep records and ships them)
        scenario.input_sha256()
    except OSError:
        scenario._input_sha256 = None  # hashed when asked (the error then names the file)
    return scenario


__all__ = ["Case", "OutputSettings", "Scenario", "load_scenario", "load_scenario_text"]
