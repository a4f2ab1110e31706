"""The rules of a scenario file that involve several keys (the schema checks each key alone)."""

from __future__ import annotations

from pathlib import Path

from trainbridge import library as _library
from trainbridge.scenario import external_bridges, schema
from trainbridge.scenario.errors import ScenarioError
from trainbridge.scenario.settings import (band_of, exactly_one, is_axle_table, is_measured, spectrum_name,
                                           track_closed_forms)

def check_rules(path: Path, spec: schema.ScenarioSpec) -> None:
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
    exactly_one(path, "train", t, ("library", "formation", "file"),
                "one of train.library (a library train or a list), train.formation (library vehicles) "
                "or train.file (a train file)", "exactly one of library, formation, file")
    if t.positions is not None and t.formation is None:
        raise ScenarioError(path, "train.positions", "only with train.formation", "no positions here")
    if t.positions is not None and len(t.positions) != len(t.formation):
        raise ScenarioError(path, "train.positions", f"{len(t.positions)} positions for {len(t.formation)} vehicles",
                            "one position per vehicle")
    if t.train is not None and t.file is None:
        raise ScenarioError(path, "train.train", "only with train.file", "no train name here")
    if t.train is not None and is_axle_table(t.file):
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
    if is_measured(tr):
        for key in ("spectrum", "track_class", "seed", "samples", "seeds"):
            if getattr(tr, key) is not None:
                name = "class" if key == "track_class" else key
                raise ScenarioError(path, f"track.{name}", "not allowed with track.profile (a measured profile)",
                                    "either a measured profile or a spectrum sample")
    elif tr.spectrum is not None and tr.spectrum != "none":
        spectrum_name(path, tr)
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
            band_of(path, tr.band)
    else:
        for key in ("track_class", "seed", "samples", "seeds", "band", "dx", "components", "units"):
            if getattr(tr, key) is not None:
                name = "class" if key == "track_class" else key
                raise ScenarioError(path, f"track.{name}", "given without track.spectrum or track.profile",
                                    "a spectrum (with class, band, seed, samples, dx) or a measured profile")
    if tr.units is not None and not is_measured(tr):
        raise ScenarioError(path, "track.units", "only with track.profile", "no units here")
    track_closed_forms(path, tr)  # the polyline and the defects: their errors name the key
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
