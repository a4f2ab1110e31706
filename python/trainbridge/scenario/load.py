"""Scenario files: one TOML file describes a whole analysis.

:func:`load_scenario` reads and validates a file (structure and types by the pydantic schema of
:mod:`trainbridge.scenario.schema`, then the rules that involve several keys
(:mod:`trainbridge.scenario.rules`), then the bridge, train and track are built once so that errors
that only show in the model — a mechanism, a track line that leaves the mesh, an unknown train —
are reported at load time with the file and key). Every problem is a :class:`ScenarioError`
``"<file>: <key path>: <problem>; expected <what>"``.

:class:`Scenario` builds the objects of the analysis (:mod:`trainbridge.scenario.build`), runs
one case per speed, train and seed (:mod:`trainbridge.scenario.run`) and describes itself
(:mod:`trainbridge.scenario.describe`); the settings it reads are resolved by
:mod:`trainbridge.scenario.settings`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from trainbridge.errors import TrainbridgeError
from trainbridge.scenario import external_bridges, schema
from trainbridge.scenario.build import ScenarioParts
from trainbridge.scenario.describe import ScenarioDescription
from trainbridge.scenario.errors import ScenarioError, from_validation_error, read_toml
from trainbridge.scenario.rules import check_rules
from trainbridge.scenario.run import ScenarioRun
from trainbridge.scenario.settings import (KMH, Case, OutputSettings, meeting_case_name, output_settings, seeds_of,
                                           speeds_of)


class Scenario(ScenarioParts, ScenarioRun, ScenarioDescription):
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
        self.speeds = speeds_of(path, spec.analysis)
        self.train_names: list[str | None] = list(spec.train.library) if spec.train.library else [None]
        # several trains ([[trains]], docs/meeting.md): the cases are the meeting points, named
        self._library_names = list(self.train_names)
        self.meeting_points: list[float | None] = [None]
        if spec.trains:
            self.meeting_points = [float(x) for x in spec.meeting.points_m] if spec.meeting else [None]
            self.train_names = [meeting_case_name(x) for x in self.meeting_points]
        self.seeds: list[int | None] = seeds_of(spec.track)
        self.output = output_settings(path, spec.output)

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

    def __repr__(self) -> str:
        return f"Scenario({self.name!r}, {len(self.cases)} case(s), {self.path})"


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
    check_rules(path, spec)
    scenario = Scenario(path, text, spec)
    try:
        scenario._check_built()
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
