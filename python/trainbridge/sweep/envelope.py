"""The envelope of a sweep over speeds (``envelope.nc``; per train ``envelope-<train>.nc`` and the
maximum over the trains), built from the peaks the manifest holds, and its loading."""

from __future__ import annotations

from pathlib import Path

from trainbridge.errors import InputError
from trainbridge.scenario.core import safe_file_name

ENVELOPE = "envelope.nc"


def _done_files(directory: Path, manifest: dict, cases=None) -> dict[str | None, list[tuple[Path, dict]]]:
    """The finished cases' files and manifest entries, by train (of ``cases``, or every case of the
    manifest)."""
    stems = list(manifest["cases"]) if cases is None else [c.file_stem for c in cases]
    groups: dict[str | None, list[tuple[Path, dict]]] = {}
    for stem in stems:
        entry = manifest["cases"].get(stem, {})
        if entry.get("status") == "done":
            groups.setdefault(entry.get("train"), []).append((directory / entry["file"], entry))
    return groups


def write_envelope(directory: Path, manifest: dict, cases, code: str | None = None,
                   limits: dict | None = None) -> Path | None:
    """The envelope over the finished cases (of ``cases``, or every case of the manifest), written
    atomically to ``envelope.nc``; for several trains also ``envelope-<train>.nc`` per train, and
    ``envelope.nc`` is the maximum over the trains at each speed (the EN 1991-2 HSLM envelope)."""
    from trainbridge.results import write_dataset_atomic

    combined, envelopes = build_envelope(directory, manifest, cases, code, limits)
    if combined is None:
        return None
    if list(envelopes) != [None]:
        for train, env in envelopes.items():
            write_dataset_atomic(env, directory / f"envelope-{safe_file_name(train)}.nc")
    return write_dataset_atomic(combined, directory / ENVELOPE)


_ALL = object()  # _mark_incomplete: the cases of every train


def build_envelope(directory: Path, manifest: dict, cases=None, code=None, limits=None):
    """(envelope, {train: envelope}) of the finished cases, (None, {}) if none. Attributes
    ``failed_cases`` and ``unconverged_cases`` (labels) list the manifest's cases that failed or
    whose iteration did not converge (``on_failure = "flag"``), which a check must not pass."""
    groups = _done_files(directory, manifest, cases)
    if not groups:
        return None, {}
    envelopes = {train: _envelope_of(entries, code, limits) for train, entries in groups.items()}
    if list(envelopes) == [None]:
        _mark_incomplete(envelopes[None], manifest, cases, None)
        return envelopes[None], envelopes
    for train, env in envelopes.items():
        env.attrs["train"] = train
        _mark_incomplete(env, manifest, cases, train)
    combined = combine_envelopes(envelopes)
    _mark_incomplete(combined, manifest, cases, _ALL)
    return combined, envelopes


def _mark_incomplete(envelope, manifest: dict, cases, train) -> None:
    stems = set(manifest["cases"]) if cases is None else {c.file_stem for c in cases}
    failed, unconverged = [], []
    for stem, entry in sorted(manifest["cases"].items(), key=lambda item: (str(item[1].get("train")),
                                                                            item[1].get("speed", 0.0))):
        if stem not in stems or (train is not _ALL and entry.get("train") != train):
            continue
        label = str(entry.get("label", stem))
        if entry.get("status") == "failed":
            failed.append(label)
        elif entry.get("status") == "done" and entry.get("converged") is False:
            unconverged.append(label)
    for key, labels in (("failed_cases", failed), ("unconverged_cases", unconverged)):
        envelope.attrs.pop(key, None)
        if labels:
            envelope.attrs[key] = labels


def _envelope_of(entries: list[tuple[Path, dict]], code, limits):
    """The envelope from the peaks the workers stored in the manifest (one results file is read,
    for the metadata and the limits), or from the files where a peak row is missing."""
    from trainbridge.indices import envelope_from_peaks, sweep_envelope
    from trainbridge.results import Result

    if all(entry.get("peaks") for _, entry in entries):
        return envelope_from_peaks([entry["speed"] for _, entry in entries], [entry["peaks"] for _, entry in entries],
                                   Result.load(entries[0][0]), code=code, limits=limits)
    return sweep_envelope([path for path, _ in entries], code=code, limits=limits)


def combine_envelopes(envelopes: dict):
    """Maximum over trains at each speed (speeds that some train lacks are taken from the others);
    limits and units from the first train; ``resonance_speeds`` the union; attr ``trains``."""
    import numpy as np
    import xarray as xr

    names = list(envelopes)
    stacked = xr.concat([envelopes[n] for n in names], dim="train", join="outer", combine_attrs="drop_conflicts")
    combined = stacked.max(dim="train", skipna=True, keep_attrs=True)
    first = envelopes[names[0]]
    for var in combined.data_vars:
        combined[var].attrs = dict(first[var].attrs)
        values = stacked[var].values
        governing = np.full(values.shape[1], -1)
        finite = np.isfinite(values).any(axis=0)
        governing[finite] = np.nanargmax(np.where(np.isfinite(values[:, finite]), values[:, finite], -np.inf), axis=0)
        combined[var].attrs["governing_train"] = [names[g] if g >= 0 else "" for g in governing]
    pairs = set()  # (speed, order i of v = f0 D / i); an envelope without orders lists i = 1, 2, ...
    for env in envelopes.values():
        speeds = [float(v) for v in np.atleast_1d(env.attrs.get("resonance_speeds", []))]
        orders = [int(i) for i in np.atleast_1d(env.attrs.get("resonance_orders", range(1, len(speeds) + 1)))]
        pairs.update(zip(speeds, orders))
    pairs = sorted(pairs)
    combined.attrs = dict(first.attrs)
    for key in ("train", "coach_length", "failed_cases", "unconverged_cases"):  # one train's, or set by the caller
        combined.attrs.pop(key, None)
    combined.attrs.update(resonance_speeds=[v for v, _ in pairs], resonance_orders=[i for _, i in pairs],
                          trains=[str(n) for n in names])
    if "speed_kmh" not in combined.coords:
        combined = combined.assign_coords(speed_kmh=("speed", 3.6 * combined["speed"].values))
    return combined


def load_envelope(path: Path):
    from trainbridge.results import read_dataset

    path = Path(path)
    if path.is_dir():
        if not (path / ENVELOPE).exists():
            raise InputError(f"{path}: no {ENVELOPE} in this directory (not a sweep directory, or no case finished)")
        path = path / ENVELOPE
    envelope = read_dataset(path)
    if "speed" not in envelope.dims:
        from trainbridge.results import FORMAT_NAME

        if envelope.attrs.get("format") == FORMAT_NAME:
            raise InputError(f"{path}: the results file of one run, not a sweep envelope; check or plot it as a result")
        raise InputError(f"{path}: a dataset without a speed dimension, not a sweep envelope")
    return envelope


__all__ = ["ENVELOPE", "build_envelope", "combine_envelopes", "load_envelope", "write_envelope"]
