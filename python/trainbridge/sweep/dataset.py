"""The sweep dataset ``sweep.nc``: every case's peaks on the dimensions (train, speed, sample),
where and when they occur, each case's status, the statistics over the samples, and the envelope
over samples and trains with the train that governs at each speed.

It is built from the manifest alone (the peaks each case stored when it finished, in strict JSON,
which round-trips every float exactly) and from one reference file per train (the metadata and
the static loads that give the limits and the envelope's attributes), so that a sweep killed and
resumed gives the same dataset, bit for bit, as one that ran through.

Variables of ``sweep.nc``:

- ``<index>`` (train, speed, sample): the case's peak (NaN where the case failed or the model
  cannot produce the index), attributes ``unit``, ``standard``, ``limit``, ``checked``;
  ``<index>_x`` [m, track abscissa] and ``<index>_time`` [s]: where and when it occurs;
  ``<index>_limit`` for the indices whose limit differs between cases.
- ``status`` (train, speed, sample): "done", "not converged", "failed" or "not run";
  ``passes`` (coupling passes, -1 unknown) and ``method`` (e.g. "isi", "coupled", "modal").
- ``<index>_mean``, ``<index>_std``, ``<index>_characteristic`` (train, speed): over the samples
  (:mod:`trainbridge.sweep.statistics`; attribute ``rule``).
- ``<index>_envelope`` (speed): the maximum over trains and samples, ``<index>_governing_train``
  (speed) the train it comes from ("" where no case gives it).

The envelope ``envelope.nc`` (dimension speed) keeps the variables it had (the maximum over the
trains and samples, attributes ``limit``, ``unit``, ``standard``, ``checked``, ``governing_train``)
and gains ``<index>_mean``, ``<index>_std``, ``<index>_characteristic`` (those of the train whose
characteristic value is the largest at that speed) and ``<index>_governing_train``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from trainbridge.errors import InputError
from trainbridge.scenario.settings import safe_file_name

SWEEP_DATASET = "sweep.nc"
NO_SEED = -1  # the seed coordinate of a deterministic sample (smooth track, measured profile)
STATUSES = ("done", "not converged", "failed", "not run")


def reference_path(directory: Path, train: str | None) -> Path:
    """The reference file of ``train``'s cases in a sweep directory."""
    # npz: a reference is small and read at every build of the dataset; NumPy's zip reads and writes
    # it in milliseconds, where a NetCDF file costs tens of them
    return Path(directory) / (f".reference-{safe_file_name(train)}.npz" if train else ".reference.npz")


def _speed_key(speed: float) -> str:
    return f"{float(speed) * 3.6:07.2f}"  # the resolution of the case file names


def _seed_value(seed) -> int:
    return NO_SEED if seed is None else int(seed)


class _Cases:
    """The manifest's cases (of ``stems``, or all) laid out on (train, speed, sample)."""

    def __init__(self, directory: Path, manifest: dict, stems=None):
        self.directory = Path(directory)
        cases = manifest.get("cases", {})
        stems = sorted(cases) if stems is None else [s for s in stems if s in cases]
        self.entries = {s: cases[s] for s in stems if isinstance(cases[s], dict)}
        order = [t for t in manifest.get("trains", []) if t is not None]
        present = {e.get("train") for e in self.entries.values()}
        self.trains = ([t for t in order if t in present]
                       + sorted(t for t in present if t is not None and t not in order))
        if None in present:
            self.trains = [None] + self.trains
        speeds: dict[str, float] = {}
        for e in self.entries.values():
            v = float(e.get("speed", math.nan))
            key = _speed_key(v)
            speeds[key] = min(v, speeds.get(key, v))
        self.speeds = np.array(sorted(speeds.values()), dtype=float)
        self.speed_index = {_speed_key(v): k for k, v in enumerate(self.speeds)}
        seeds = sorted({_seed_value(e.get("seed")) for e in self.entries.values()})
        self.seeds = np.array(seeds or [NO_SEED], dtype=np.int64)
        self.seed_index = {s: k for k, s in enumerate(self.seeds.tolist())}
        self.deterministic = bool(self.seeds.tolist() == [NO_SEED])

    def position(self, entry) -> tuple[int, int, int]:
        return (self.trains.index(entry.get("train")), self.speed_index[_speed_key(entry["speed"])],
                self.seed_index[_seed_value(entry.get("seed"))])

    @property
    def shape(self) -> tuple[int, int, int]:
        return len(self.trains), len(self.speeds), len(self.seeds)


def _record(directory: Path, entry: dict) -> dict:
    """The peaks record of a finished case: the manifest's, or computed from its results file for
    a case from before the manifest held peaks."""
    if entry.get("peaks") is not None:
        return entry
    from trainbridge.results import Result
    from trainbridge.sweep.cases import case_record

    path = directory / str(entry.get("file", ""))
    if not entry.get("file") or not path.is_file():
        return {"peaks": {}, "where": {}}
    return case_record(Result.load(path))


def load_reference(directory: Path, manifest: dict, train: str | None):
    """The reference Result of ``train``'s cases: its reference file, else any of its results files."""
    from trainbridge.results import Result

    path = reference_path(directory, train)
    if path.is_file():
        return Result.load(path)
    for stem in sorted(manifest.get("cases", {})):
        entry = manifest["cases"][stem]
        if entry.get("train") == train and entry.get("status") == "done" and entry.get("file"):
            candidate = Path(directory) / str(entry["file"])
            if candidate.is_file():
                return Result.load(candidate)
    return None


def build_sweep(directory: Path, manifest: dict, cases=None, code=None, limits=None, rule=None,
                references: dict | None = None):
    """(dataset, envelope, {train: envelope}) of the finished cases of the manifest (of ``cases``,
    or all); (None, None, {}) when no case finished. ``code``/``limits``: other than the cases'
    own (a check with other limits). ``rule``: the characteristic value's rule."""
    import xarray as xr

    from trainbridge.indices import PEAKS
    from trainbridge.indices.sweep import envelope_from_peaks
    from trainbridge.sweep import statistics
    from trainbridge.sweep.envelope import mark_incomplete, combine_envelopes

    directory = Path(directory)
    grid = _Cases(directory, manifest, None if cases is None else [c.file_stem for c in cases])
    n_train, n_speed, n_sample = grid.shape
    done = {s: e for s, e in grid.entries.items() if e.get("status") == "done"}
    if not done:
        return None, None, {}
    records = {s: _record(directory, e) for s, e in done.items()}
    names = list(PEAKS)
    extra = sorted({k for r in records.values() for k in r.get("peaks", {}) if k not in PEAKS})  # e.g. <name>_limit
    values = {n: np.full(grid.shape, np.nan) for n in names + extra}
    where_x = {n: np.full(grid.shape, np.nan) for n in names}
    where_t = {n: np.full(grid.shape, np.nan) for n in names}
    status = np.full(grid.shape, "not run", dtype=object)
    passes = np.full(grid.shape, -1, dtype=np.int64)
    method = np.full(grid.shape, "", dtype=object)
    for stem, entry in grid.entries.items():
        i = grid.position(entry)
        state = entry.get("status")
        if state == "failed":
            status[i] = "failed"
            continue
        if state != "done":
            continue
        status[i] = "not converged" if entry.get("converged") is False else "done"
        passes[i] = int(entry.get("passes", -1)) if entry.get("passes") is not None else -1
        method[i] = str(entry.get("method", ""))
        record = records[stem]
        for name, value in record.get("peaks", {}).items():
            if name in values:
                values[name][i] = float(value)
        for name, pair in (record.get("where") or {}).items():
            if name in where_x and isinstance(pair, (list, tuple)) and len(pair) == 2:
                where_x[name][i] = math.nan if pair[0] is None else float(pair[0])
                where_t[name][i] = math.nan if pair[1] is None else float(pair[1])

    # per train: the envelope over the samples (the sample of the largest value, with its own limit)
    per_train = {}
    labels = []
    for k, train in enumerate(grid.trains):
        reference = references.get(train) if references else None
        reference = reference if reference is not None else load_reference(directory, manifest, train)
        if reference is None:
            raise InputError(f"{directory}: no reference results for train {train or '(the scenario train)'} "
                             "(its .reference file and its results files are missing); run the sweep again")
        labels.append(str(train) if train is not None else str((reference.metadata or {}).get(
            "train_info", {}).get("name", "") or "train"))
        finished = np.isin(status[k], ("done", "not converged"))  # (speed, sample)
        keep = np.flatnonzero(finished.any(axis=1))
        columns = {}
        for name in names:
            v = values[name][k]
            masked = np.where(finished & np.isfinite(v), v, -np.inf)
            j = np.argmax(masked, axis=1)  # the sample of the largest value at each speed
            found = np.isfinite(masked[np.arange(n_speed), j])
            columns[name] = (np.where(found, v[np.arange(n_speed), j], np.nan), j, found)
        rows = []
        for s in keep:
            row = {}
            for name, (best, j, found) in columns.items():
                if found[s]:
                    row[name] = float(best[s])
                    if f"{name}_limit" in values:
                        row[f"{name}_limit"] = float(values[f"{name}_limit"][k, s, j[s]])
            rows.append(row)
        speeds = grid.speeds[keep]
        env = envelope_from_peaks(speeds, rows, reference, code=code, limits=limits)
        per_train[train] = env

    rule_text = statistics.rule_text(rule)
    stats = {}
    for name in names:
        mean, std, characteristic = statistics.sample_statistics(values[name], rule, deterministic=grid.deterministic)
        stats[name] = (mean, std, characteristic)
    for k, train in enumerate(grid.trains):
        env = per_train[train]
        at = np.array([grid.speed_index[_speed_key(v)] for v in env["speed"].values], dtype=int)
        added = {}
        for name in names:
            if name not in env.data_vars:
                continue
            unit = str(env[name].attrs.get("unit", ""))
            for what, array in zip(("mean", "std", "characteristic"), stats[name]):
                added[f"{name}_{what}"] = ("speed", array[k, at], _stat_attrs(name, what, unit, rule_text))
        env = per_train[train] = env.assign(added)  # one merge (a variable at a time costs one each)
        env.attrs["train"] = labels[k] if train is not None else env.attrs.get("train", labels[k])
    if list(per_train) == [None]:
        envelope = per_train[None]
        mark_incomplete(envelope, manifest, cases, None)
        envelope = envelope.assign({f"{name}_governing_train": (
            "speed", np.where(np.isfinite(envelope[name].values), labels[0], "").astype(object), _governing_attrs(name))
            for name in names if name in envelope.data_vars})
        per_train[None] = envelope
    else:
        for train, env in per_train.items():
            mark_incomplete(env, manifest, cases, train)
        envelope = combine_envelopes(per_train)
        from trainbridge.sweep.envelope import _ALL

        mark_incomplete(envelope, manifest, cases, _ALL)
    envelope.attrs["characteristic_rule"] = rule_text
    envelope.attrs["samples"] = int(n_sample)

    # the dataset on (train, speed, sample)
    coords = {"train": ("train", np.array(labels, dtype=object)), "speed": ("speed", grid.speeds),
              "speed_kmh": ("speed", 3.6 * grid.speeds), "sample": ("sample", np.arange(n_sample, dtype=np.int64)),
              "seed": ("sample", grid.seeds)}
    data = {}
    env_at = np.array([grid.speed_index[_speed_key(v)] for v in envelope["speed"].values], dtype=int)
    for name in names:
        attrs = {key: envelope[name].attrs[key] for key in ("unit", "standard", "limit", "checked", "status",
                                                             "not_applicable", "quantity", "evaluated_on")
                 if name in envelope.data_vars and key in envelope[name].attrs}
        data[name] = (("train", "speed", "sample"), values[name], attrs)
        data[f"{name}_x"] = (("train", "speed", "sample"), where_x[name],
                             {"unit": "m", "long_name": f"track abscissa where {name} occurs"})
        data[f"{name}_time"] = (("train", "speed", "sample"), where_t[name],
                                {"unit": "s", "long_name": f"time at which {name} occurs"})
        if f"{name}_limit" in values:
            data[f"{name}_limit"] = (("train", "speed", "sample"), values[f"{name}_limit"],
                                     {"unit": attrs.get("unit", ""), "long_name": f"limit of {name} in the case"})
        unit = str(attrs.get("unit", ""))
        for what, array in zip(("mean", "std", "characteristic"), stats[name]):
            data[f"{name}_{what}"] = (("train", "speed"), array, _stat_attrs(name, what, unit, rule_text))
        if name in envelope.data_vars:
            full = np.full(n_speed, np.nan)
            full[env_at] = envelope[name].values
            data[f"{name}_envelope"] = ("speed", full, {"unit": unit, "long_name": f"{name}: maximum over trains "
                                                        "and samples"})
            governing = np.full(n_speed, "", dtype=object)
            governing[env_at] = envelope[f"{name}_governing_train"].values
            data[f"{name}_governing_train"] = ("speed", governing, _governing_attrs(name))
    data["status"] = (("train", "speed", "sample"), status, {"long_name": "state of the case",
                                                            "values": list(STATUSES)})
    data["passes"] = (("train", "speed", "sample"), passes, {"long_name": "coupling passes (-1: unknown)"})
    data["method"] = (("train", "speed", "sample"), method, {"long_name": "solution method of the case"})
    attrs = {key: value for key, value in envelope.attrs.items()}
    attrs.update(format="trainbridge.sweep", characteristic_rule=rule_text, samples=int(n_sample))
    dataset = xr.Dataset(data, coords=coords, attrs=attrs)
    return dataset, envelope, per_train


def _stat_attrs(name: str, what: str, unit: str, rule_text: str) -> dict:
    text = {"mean": "mean over the irregularity samples", "std": "sample standard deviation (n - 1) over the "
            "irregularity samples", "characteristic": f"characteristic value over the samples: {rule_text}"}[what]
    attrs = {"unit": unit, "long_name": f"{name}: {text}", "statistic": what, "of": name}
    if what == "characteristic":
        attrs["rule"] = rule_text
    return attrs


def _governing_attrs(name: str) -> dict:
    return {"long_name": f"the train whose case gives the envelope of {name} at this speed", "of": name}


__all__ = ["SWEEP_DATASET", "build_sweep", "load_reference", "reference_path"]
