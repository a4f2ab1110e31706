"""The parts a scenario builds: the bridge (a girder, a model file or an external kind), the
trains, the irregularity profile, the files it reads and their hashes; and the check, at load
time, that they build (a mechanism, a node that does not exist, a profile too short)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from trainbridge import library as _library
from trainbridge._files import file_problem as _file_problem
from trainbridge._speed import kmh_to_ms
from trainbridge.bridge import Bridge
from trainbridge.errors import InputError, SolverError
from trainbridge.scenario import external_bridges, schema
from trainbridge.scenario.errors import ScenarioError
from trainbridge.scenario.model_file import apply_damping, load_model_file, section_from_spec
from trainbridge.scenario.settings import (KMH, OutputSettings, band_of, is_axle_table, is_measured, spectrum_name,
                                           track_closed_forms)


class ScenarioParts:
    """The building part of :class:`trainbridge.scenario.Scenario` (bridge, trains, track, files)."""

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
                bearing_stiffness=(spec.bearing_stiffness.model_dump(exclude_none=True) if spec.bearing_stiffness
                                   else None),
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
                if is_axle_table(spec.file):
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
        if is_measured(spec):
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
                    kwargs["band"] = band_of(self.path, spec.band)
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
        name = spectrum_name(self.path, spec)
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
            self._closed_forms = track_closed_forms(self.path, self.spec.track)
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
                              f"({'a measured profile' if is_measured(self.spec.track) else 'smooth'})",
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
        band = None if spec.band is None else band_of(self.path, spec.band)
        try:
            track = generate_profile(spectra, length=x_end - x_start, dx=spec.dx if spec.dx is not None else 0.25,
                                     band=band, seed=seed, x_start=x_start)
        except InputError as err:
            key = {"dx": "track.dx", "band": "track.band"}.get(err.context.get("key"), "track")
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

    # ------------------------------------------------------------------ helpers
    def input_files(self) -> dict[str, Path]:
        """The files the scenario reads besides itself, by key: ``bridge.model``, ``train.file``,
        ``track.profile`` (those given), and the files of an external bridge (``bridge.matrices.path``,
        ``bridge.modes.path``, ``bridge.opensees.script``, ``bridge.batch.nodes``, ...)."""
        given = {"bridge.model": self.spec.bridge.model, "train.file": self.spec.train.file,
                 "track.profile": self.spec.track.profile if is_measured(self.spec.track) else None}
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

    # ------------------------------------------------------------------ checks at load time
    def _check_built(self) -> None:
        """Build the bridge, the trains and the track once, so that their errors show at load time."""
        bridge = self.build_bridge()
        external = self.external_bridge()
        if external is None:
            n = bridge.n_nodes
            for key, k, node in _listed_nodes(self.output):
                if node >= n:
                    raise self._error(f"output.{key}[{k}]", f"node {node} does not exist",
                                          f"a node index in [0, {n})")
        else:
            # a subsystem returns the histories of its deck nodes (and the nodes it was told of) only
            known = frozenset(int(n) for n in bridge.node_labels) if self.bridge_kind == "matrices" else (
                external.node_labels if self.bridge_kind == "modes" else frozenset(self.deck_nodes()))
            for key, k, node in _listed_nodes(self.output):
                if node not in known:
                    raise self._error(f"output.{key}[{k}]", f"node {node} is not a node of the "
                                          f"{self.bridge_kind} bridge", "a deck node label "
                                          f"({', '.join(map(str, sorted(known)[:5]))}, ...)")
        modes = self.spec.analysis.modes
        if modes is not None and modes >= bridge.n_dofs:
            raise self._error("analysis.modes", f"{modes} modes for {bridge.n_dofs} free DOFs",
                                  f"fewer modes than free DOFs (< {bridge.n_dofs})")
        for name in self.train_names:
            self.build_train(name)
        self.build_track()
        if is_measured(self.spec.track):
            self._check_profile_covers_the_run(bridge, self._random_track(None, None))

    def _check_profile_covers_the_run(self, bridge: Bridge, track) -> None:
        """A measured profile must cover every wheel position of every case (as simulate lays out the
        run: the front starts ``approach`` before the bridge; the run ends ``tail`` after the last axle
        has left); checked at the fastest speed, whose run-out reaches furthest."""
        from trainbridge.isi import plan_run

        v = max(self.speeds)
        a = self.spec.analysis
        for name in self.train_names:
            plan = plan_run(bridge, self.build_train(name), v, self.time_step(v), approach=a.approach, tail=a.tail)
            start, end = float(plan.positions.min()), float(plan.positions.max())
            if start < track.x_start - 1e-9 or end > track.x_end + 1e-9:
                raise self._error(
                    "track.profile",
                    f"the profile covers {track.x_start:g} to {track.x_end:g} m but the wheels run over "
                    f"{start:g} to {end:g} m at {v / KMH:g} km/h (approach, bridge, train length, run-out)",
                    "a profile over the whole run (or a shorter analysis.approach / analysis.tail)")


def _listed_nodes(output: OutputSettings):
    """(key, position, node) of every node [output] names: record_nodes and a record list."""
    yield from (("record_nodes", k, node) for k, node in enumerate(output.record_nodes))
    if not isinstance(output.record, str):
        yield from (("record", k, node) for k, node in enumerate(output.record))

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
