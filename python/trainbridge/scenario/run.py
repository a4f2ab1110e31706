"""How a scenario runs a case: the time step, Newmark and ISI options, the solver, a changing
speed, the load-effect sections, one crossing (:meth:`ScenarioRun.run`) and its quasi-static pass."""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np

from trainbridge._speed import kmh_to_ms
from trainbridge.bridge import Bridge, Newmark
from trainbridge.errors import InputError
from trainbridge.scenario import external_bridges, schema
from trainbridge.scenario.errors import ScenarioError
from trainbridge.scenario.settings import Case


class ScenarioRun:
    """The running part of :class:`trainbridge.scenario.Scenario`."""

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
            raise self._error("meeting" if err.context.get("key") == "meeting_point" else "trains", str(err),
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
            key = "final_speed_kmh" if err.context.get("key") == "final_speed" else "acceleration"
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
            raise self._error(self._simulation_key(err), str(err), "inputs the simulation accepts") from None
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

    def _simulation_key(self, err: InputError) -> str:
        """The scenario table an InputError of the simulation is about: its ``subject`` context
        (``"track"``: the irregularity profile; ``"train"``: a train run, the [[trains]] tables when
        the scenario has them), else, for an error raised without one, what its message names
        first; "analysis" for the rest."""
        subject = err.context.get("subject")
        if subject is None:
            text = str(err)
            subject = "track" if text.startswith("track") else (
                "train" if "train " in text or "TrainRun" in text else None)
        if subject == "track":
            return "track"
        return "trains" if subject == "train" and self.spec.trains else "analysis"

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
