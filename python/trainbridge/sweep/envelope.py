"""The envelope of a sweep over speeds (``envelope.nc``; per train ``envelope-<train>.nc`` and the
maximum over the trains), built with the sweep dataset from the peaks the manifest holds
(:mod:`trainbridge.sweep.dataset`), and its loading."""

from __future__ import annotations

from pathlib import Path

from trainbridge.errors import InputError

ENVELOPE = "envelope.nc"

#: Suffixes of the statistics variables over samples (``<index>_<suffix>``).
STATISTICS = ("mean", "std", "characteristic")


def write_envelope(directory: Path, manifest: dict, cases, code: str | None = None,
                   limits: dict | None = None, rule: str | None = None) -> Path | None:
    """The envelope over the finished cases (of ``cases``, or every case of the manifest), written
    atomically to ``envelope.nc``, with the sweep dataset ``sweep.nc``; for several trains also
    ``envelope-<train>.nc`` per train, and ``envelope.nc`` is the maximum over the trains at each
    speed (the EN 1991-2 HSLM envelope). None when no case finished."""
    paths = write_sweep_files(directory, manifest, cases, code, limits, rule)
    return None if paths is None else paths[1]


def write_sweep_files(directory: Path, manifest: dict, cases=None, code=None, limits=None, rule=None,
                      references=None, attrs=None):
    """Build and write ``sweep.nc``, ``envelope.nc`` (and ``envelope-<train>.nc``); returns
    (dataset path, envelope path, dataset, envelope), or None when no case finished. ``attrs``: more
    dataset attributes (e.g. the solver used)."""
    from trainbridge.results import write_dataset_atomic
    from trainbridge.sweep.dataset import SWEEP_DATASET, build_sweep

    directory = Path(directory)
    dataset, combined, envelopes = build_sweep(directory, manifest, cases, code, limits, rule, references)
    if dataset is None:
        return None
    if attrs:
        dataset.attrs.update(attrs)
        combined.attrs.update(attrs)
    from trainbridge._cf import annotate  # CF: Conventions, one UDUNITS/pint units per numeric variable
    from trainbridge.scenario.settings import safe_file_name

    if list(envelopes) != [None]:
        for train, env in envelopes.items():
            write_dataset_atomic(annotate(env), directory / f"envelope-{safe_file_name(train)}.nc")
    envelope_path = write_dataset_atomic(annotate(combined), directory / ENVELOPE)
    dataset_path = write_dataset_atomic(annotate(dataset), directory / SWEEP_DATASET)
    return dataset_path, envelope_path, dataset, combined


_ALL = object()  # mark_incomplete: the cases of every train


def build_envelope(directory: Path, manifest: dict, cases=None, code=None, limits=None, rule=None):
    """(envelope, {train: envelope}) of the finished cases, (None, {}) if none. Attributes
    ``failed_cases`` and ``unconverged_cases`` (labels) list the manifest's cases that failed or
    whose iteration did not converge (``on_failure = "flag"``), which a check must not pass."""
    from trainbridge.sweep.dataset import build_sweep

    _, combined, envelopes = build_sweep(directory, manifest, cases, code, limits, rule)
    if combined is None:
        return None, {}
    return combined, envelopes


def mark_incomplete(envelope, manifest: dict, cases, train) -> None:
    stems = set(manifest["cases"]) if cases is None else {c.file_stem for c in cases}
    failed, unconverged = [], []
    for stem, entry in sorted(manifest["cases"].items(), key=lambda item: (str(item[1].get("train")),
                                                                            item[1].get("speed", 0.0),
                                                                            str(item[1].get("seed")))):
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


def _governing(values):
    """Index of the train of the largest finite value at each speed (-1 where none)."""
    import numpy as np

    governing = np.full(values.shape[1], -1)
    finite = np.isfinite(values).any(axis=0)
    governing[finite] = np.nanargmax(np.where(np.isfinite(values[:, finite]), values[:, finite], -np.inf), axis=0)
    return governing


def combine_envelopes(envelopes: dict):
    """Maximum over trains at each speed (speeds that some train lacks are taken from the others);
    limits and units from the first train; ``resonance_speeds`` the union; attr ``trains``.

    Each index gets ``<index>_governing_train`` (and the attribute ``governing_train``): the train
    of the largest value at each speed ("" where none); a per-case ``<index>_limit`` is that
    train's; the statistics over samples (``<index>_mean``, ``_std``, ``_characteristic``) are
    those of the train whose characteristic value is the largest."""
    import numpy as np
    import xarray as xr

    names = list(envelopes)
    first = envelopes[names[0]]
    # the trains' envelopes on the union of their speeds (NaN where a train lacks a speed), by numpy:
    # xarray's concat with an outer join costs about a second for ten trains of a hundred variables
    speeds = np.unique(np.concatenate([np.asarray(e["speed"].values, dtype=float) for e in envelopes.values()]))
    where = [np.searchsorted(speeds, np.asarray(e["speed"].values, dtype=float)) for e in envelopes.values()]
    variables = list(dict.fromkeys(str(v) for e in envelopes.values() for v in e.data_vars
                                   if e.variables[v].dims == ("speed",) and e.variables[v].dtype.kind in "fiub"))

    def stacked(var):
        out = np.full((len(names), speeds.size), np.nan)
        for k, env in enumerate(envelopes.values()):
            if var in env.data_vars:
                out[k, where[k]] = np.asarray(env.variables[var].values, dtype=float)
        return out

    def attrs_of(var):
        return dict(next(e.variables[var].attrs for e in envelopes.values() if var in e.data_vars))

    derived = {f"{v}_{s}" for v in variables for s in STATISTICS + ("limit", "governing_train")}
    base = [v for v in variables if v not in derived]
    out = {}
    picked = np.arange(speeds.size)
    for var in base:
        values = stacked(var)
        governing = _governing(values)
        take = np.maximum(governing, 0)
        out[var] = xr.DataArray(np.where(governing >= 0, values[take, picked], np.nan), dims=("speed",),
                                attrs=attrs_of(var))
        trains = np.array([str(names[g]) if g >= 0 else "" for g in governing], dtype=object)
        out[var].attrs["governing_train"] = [str(t) for t in trains]
        out[f"{var}_governing_train"] = xr.DataArray(trains, dims=("speed",), attrs={
            "long_name": f"the train whose case gives the envelope of {var} at this speed", "of": var})
        if f"{var}_limit" in variables:
            limits = stacked(f"{var}_limit")
            out[f"{var}_limit"] = xr.DataArray(np.where(governing >= 0, limits[take, picked], np.nan),
                                               dims=("speed",), attrs=attrs_of(f"{var}_limit"))
        if f"{var}_characteristic" in variables:
            chosen = _governing(stacked(f"{var}_characteristic"))
            for what in STATISTICS:
                column = stacked(f"{var}_{what}")
                out[f"{var}_{what}"] = xr.DataArray(np.where(chosen >= 0, column[np.maximum(chosen, 0), picked],
                                                             np.nan), dims=("speed",),
                                                    attrs=attrs_of(f"{var}_{what}"))
    combined = xr.Dataset(out, coords={"speed": ("speed", speeds, dict(first["speed"].attrs))})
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
    if "max_design_speed" in combined.attrs:  # the union of the trains' speeds
        combined.attrs["covers_design_speed"] = int(float(combined["speed"].max()) >=
                                                    float(combined.attrs["max_design_speed"]) * (1 - 1e-9))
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
    _check_envelope(envelope, path)
    return envelope


def is_envelope(path: Path) -> bool:
    """A sweep envelope file, told by its content (a speed dimension and the speed margin, no
    Result format attribute) whatever its name; by the name ``envelope*`` if it cannot be read.

    The command line and :mod:`trainbridge.export` ask it to choose between a sweep's and a run's
    reading of a file; it imports nothing at module level beyond the errors, so that loading this
    module for the test stays cheap."""
    if not path.is_file():
        return False
    try:
        import h5py

        with h5py.File(path, "r") as handle:
            fmt = handle.attrs.get("format")
            return fmt is None and "speed" in handle and "speed_margin" in handle.attrs
    except Exception:  # not HDF5 (or unreadable): the loaders give the precise error
        return path.name.startswith("envelope") and path.suffix in (".nc", ".nc4", ".h5")


def _check_envelope(envelope, path) -> None:
    """InputError naming the file and the key unless what the checks and figures read of an
    envelope has its type: speeds numbers, the numeric attributes numbers, each index with a limit
    numbers along the speeds."""
    import numpy as np

    def number(value) -> bool:
        return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, (bool, np.bool_))

    if envelope["speed"].dtype.kind not in "fiu":
        raise InputError(f"{path}: variable 'speed' holds {envelope['speed'].dtype}; expected numbers [m/s]")
    for key in ("line_speed", "speed_margin", "max_design_speed"):
        value = envelope.attrs.get(key)
        if value is not None and not number(value):
            raise InputError(f"{path}: attribute {key} is {str(value)[:40]!r}; expected a number")
    resonances = envelope.attrs.get("resonance_speeds", [])
    if not all(number(v) for v in np.atleast_1d(resonances)):
        raise InputError(f"{path}: attribute resonance_speeds: expected numbers")
    from trainbridge.indices.registry import INDICES

    indices = {idx.name for idx in INDICES}
    for name, var in envelope.data_vars.items():
        if name in indices or name.endswith("_limit"):  # an envelope's (speed) or a sweep dataset's dimensions
            if "speed" not in var.dims or not set(var.dims) <= {"speed", "train", "sample"}:
                raise InputError(f"{path}: variable {name!r} lies on {var.dims}; expected ('speed',) in a sweep "
                                 "envelope, or (train, speed, sample) in a sweep dataset")
            checked = var.attrs.get("checked")
            if checked is not None and not (number(checked) or isinstance(checked, (bool, np.bool_))):
                raise InputError(f"{path}: variable {name!r}: attribute checked is {str(checked)[:40]!r}; "
                                 "expected 0 or 1")
        if "limit" in var.attrs or name.endswith("_limit"):
            if var.dtype.kind not in "fiu" or "speed" not in var.dims:
                raise InputError(f"{path}: variable {name!r} holds {var.dtype} on {var.dims}; expected numbers "
                                 "along speed")
            if "limit" in var.attrs and var.attrs["limit"] is not None and not number(var.attrs["limit"]):
                raise InputError(f"{path}: variable {name!r}: attribute limit is {str(var.attrs['limit'])[:40]!r}; "
                                 "expected a number")
            for key in ("unit", "standard", "status"):
                if key in var.attrs and not isinstance(var.attrs[key], str):
                    raise InputError(f"{path}: variable {name!r}: attribute {key} is {str(var.attrs[key])[:40]!r}; "
                                     "expected a string")


__all__ = ["ENVELOPE", "STATISTICS", "build_envelope", "combine_envelopes", "is_envelope", "load_envelope",
           "write_envelope", "write_sweep_files"]
