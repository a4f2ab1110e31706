"""What a scenario file sets, resolved: the speeds, the irregularity samples' seeds, the
[output] settings, the track band and spectrum, the closed-form track parts, and the cases a
sweep runs (:class:`Case`). Every problem is a :class:`ScenarioError` naming the key."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from trainbridge._speed import kmh_to_ms
from trainbridge.errors import InputError
from trainbridge.scenario import schema
from trainbridge.scenario.errors import ScenarioError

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

def exactly_one(path: Path, table: str, spec, keys, expected: str, expected_one: str) -> str:
    """The one of ``keys`` that the [``table``] ``spec`` gives; a ScenarioError when none is given
    (at the first key, ``expected``) or several are (at the second given, ``expected_one``)."""
    given = [k for k in keys if getattr(spec, k) is not None]
    if not given:
        raise ScenarioError(path, f"{table}.{keys[0]}", "missing value", expected)
    if len(given) > 1:
        raise ScenarioError(path, f"{table}.{given[1]}", f"given together with {table}.{given[0]}", expected_one)
    return given[0]


def speeds_of(path: Path, a: schema.AnalysisSpec) -> list[float]:
    key = exactly_one(path, "analysis", a, schema.SPEED_KEYS,
                      "one of analysis.speed, speeds or speed_range (m/s or with a unit) or speed_kmh, "
                      "speeds_kmh or speed_range_kmh (km/h)", "exactly one way of giving the speeds")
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

def seeds_of(track: schema.TrackSpec) -> list[int | None]:
    """The seeds of the scenario's irregularity samples (checked by check_rules): ``seeds``, or
    ``seed, seed + 1, ...`` (``samples`` of them, default 1); ``[None]`` without a spectrum."""
    if is_measured(track) or track.spectrum is None or track.spectrum == "none":
        return [None]
    if track.seeds is not None:
        return [int(s) for s in track.seeds]
    return [int(track.seed) + k for k in range(track.samples or 1)]

def output_settings(path: Path, o: schema.OutputSpec) -> OutputSettings:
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

def band_of(path: Path, band: Any) -> Any:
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

def spectrum_name(path: Path, spec: schema.TrackSpec) -> str | None:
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

def is_measured(track: schema.TrackSpec) -> bool:
    """True when track.profile names a measured profile file (not a [track.profile] table)."""
    return isinstance(track.profile, str)

def is_axle_table(file: str | None) -> bool:
    """True when [train] file names a table of axle positions and loads (by its suffix)."""
    from trainbridge.train_table import EXCEL_SUFFIXES, TEXT_SUFFIXES

    return file is not None and Path(file).suffix.lower() in EXCEL_SUFFIXES + TEXT_SUFFIXES

def track_closed_forms(path: Path, track: schema.TrackSpec) -> list:
    """The [track.profile] table and the [[track.defects]] as profiles; errors name the key."""
    from trainbridge.irregularity import DEFECT_KINDS, PiecewiseLinearProfile

    parts = []
    if track.profile is not None and not is_measured(track):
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
