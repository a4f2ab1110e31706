"""The check of a sweep: its envelope against the limits (``check_sweep`` of a sweep directory or
an envelope file, ``check_envelope`` of an envelope Dataset)."""

from __future__ import annotations

import math
from pathlib import Path

from trainbridge.errors import InputError
from trainbridge.indices.registry import BY_NAME
from trainbridge.sweep.envelope import build_envelope, load_envelope
from trainbridge.sweep.manifest import MANIFEST


def check_sweep(path: Path, code=None, limits=None):
    """Check the envelope of a sweep directory (or an envelope file) against the limits.

    ``code`` and ``limits`` (the names of :data:`trainbridge.indices.LIMIT_NAMES`, numbers in SI
    or strings with a unit, as for one result) other than the sweep's own rebuild the envelope
    from the peaks the manifest holds. For a sweep over several trains each row is that of the
    train with the largest utilisation (the combined envelope keeps, per speed, the train of the
    largest value, which under per-train limits is not always the one closest to its limit)."""
    path = Path(path)
    envelope = load_envelope(path)
    per_train: dict = {}
    if limits or (code is not None and code != envelope.attrs.get("code")):
        directory = path if path.is_dir() else path.parent
        manifest_path = directory / MANIFEST
        if not manifest_path.exists():
            raise InputError(f"{path}: checking with another code or limits rebuilds the envelope from the cases; "
                             f"give the sweep directory (with its {MANIFEST})")
        from trainbridge.sweep.manifest import read_manifest

        manifest = read_manifest(manifest_path)  # its structure checked: a crafted file is an InputError
        train = None if path.is_dir() else envelope.attrs.get("train")  # envelope-<train>.nc: that train's
        envelope, per_train = build_envelope(directory, manifest, None, code, limits)
        if envelope is None:
            raise InputError(f"{directory}: no finished case in {MANIFEST}")
        if train is not None and train in per_train:
            return check_envelope(per_train[train])
    elif path.is_dir() and envelope.attrs.get("trains") is not None:
        per_train = _train_envelopes(path, envelope)
    report = check_envelope(envelope)
    if path.is_dir() and list(per_train) not in ([], [None]):
        _governing_train_rows(report, {train: check_envelope(env) for train, env in per_train.items()})
    return report


def _train_envelopes(directory: Path, envelope) -> dict:
    from trainbridge.scenario.settings import safe_file_name

    out = {}
    for train in [str(t) for t in envelope.attrs.get("trains", [])]:
        file = directory / f"envelope-{safe_file_name(train)}.nc"
        if file.exists():
            out[train] = load_envelope(file)
    return out


def _governing_train_rows(report, by_train: dict) -> None:
    """Replace each row of ``report`` by the row of the train with the larger utilisation, if any."""
    for k, row in enumerate(report.rows):
        for train, other in by_train.items():
            candidate = next((r for r in other.rows if r.name == row.name), None)
            if candidate is not None and candidate.utilisation > report.rows[k].utilisation:
                where = candidate.where if f"train {train}" in candidate.where else f"{candidate.where}, train {train}"
                report.rows[k] = type(candidate)(**{**candidate.__dict__, "where": where})
                idx = BY_NAME.get(row.name)
                report.limits[(idx.limit_name if idx is not None else None) or row.name] = candidate.limit


def check_envelope(envelope):
    """A CheckReport of a sweep envelope: each index's governing case over the speeds up to the
    maximum design speed 1.2 x line speed (EN 1991-2 6.4.6.2(1)) when the line speed is known (a
    sweep that stops short of it leaves the checks unevaluated), else over all the speeds.

    The rows are those of :func:`trainbridge.indices.check_result` on the cases, made by the
    same index registry: the same names, quantities, units and pass rules; the governing speed is
    the one of the largest utilisation value/limit, with each case's own limit where it differs
    between cases (``<name>_limit``: the governing span's L/n, the governing wheelset's
    Prud'homme limit, the twist class of the case's highest train speed)."""
    import numpy as np

    from trainbridge.indices import CheckReport
    from trainbridge.indices.checks import check_row, row_of
    from trainbridge.indices.registry import FLOOR_POINTS_HINT, INDICES, MOVING_FORCES_REASON, Evaluation

    not_applicable = {}
    moving_forces = bool(int(envelope.attrs.get("moving_forces", 0)))
    speeds = np.asarray(envelope["speed"].values, dtype=float)
    keep = np.ones(len(speeds), dtype=bool)
    span_text = "all speeds"
    skipped = {}
    line_speed = envelope.attrs.get("line_speed")
    if line_speed is not None and np.isfinite(float(line_speed)):
        top = (1.0 + float(envelope.attrs.get("speed_margin", 0.2))) * float(line_speed)
        keep = speeds <= top * (1 + 1e-9)
        span_text = f"speeds up to 1.2 x {float(line_speed) * 3.6:g} = {top * 3.6:g} km/h"
        if speeds.max() < top * (1 - 1e-9):
            skipped["design_speed"] = (f"the sweep stops at {speeds.max() * 3.6:g} km/h, short of the maximum design "
                                       f"speed {top * 3.6:g} km/h (EN 1991-2 6.4.6.2)")
    rows = []
    used = {}
    for key, what in (("failed_cases", "failed and are not in the envelope"),
                      ("unconverged_cases", "did not converge (their values are not a solution)")):
        labels = [str(x) for x in np.atleast_1d(envelope.attrs.get(key, [])) if str(x)]
        if labels:
            more = " ..." if len(labels) > 8 else ""
            skipped[key] = f"{len(labels)} case(s) {what}: {', '.join(labels[:8])}{more}"
    for idx in INDICES:
        name = idx.name
        if name not in envelope.data_vars:
            continue
        var = envelope[name]
        limit = float(var.attrs.get("limit", math.nan))
        checked = var.attrs.get("checked")
        if checked is None:  # an envelope written before the attribute: the variables with a limit
            checked = np.isfinite(limit) and name != "prudhomme_utilisation"
        if not int(checked):
            continue
        if str(var.attrs.get("status", "")) == "not applicable":
            not_applicable[name] = str(var.attrs.get("not_applicable", "the model cannot produce it"))
            continue
        if moving_forces and "vehicle" in idx.needs:
            not_applicable[name] = MOVING_FORCES_REASON
            continue
        if var.dims != ("speed",):
            raise InputError(f"variable {name!r} lies on {var.dims}: the check reads a sweep envelope (one value per "
                             "speed, envelope.nc) or the sweep directory, not the per-case dataset")
        values = np.asarray(var.values, dtype=float)[keep]
        if f"{name}_limit" in envelope.data_vars:
            limits = np.asarray(envelope[f"{name}_limit"].values, dtype=float)[keep]
        else:
            limits = np.full(values.shape, limit)
        if not np.isfinite(values).any():
            hint = f"; {FLOOR_POINTS_HINT}" if idx.evaluated_on == "car-body floor points" else ""
            skipped[name] = f"no case of the sweep gives it (no deck records, floor points or static pass){hint}"
            continue
        usable = np.isfinite(values) & np.isfinite(limits)
        if not usable.any():
            skipped[name] = idx.limit_needs or "its limit cannot be computed from the results"
            continue
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(limits > 0, values / limits, np.where(values > 0, np.inf, 0.0))  # limit 0: a flag
            utilisation = np.where(usable, ratio, -np.inf)
        k = int(np.argmax(utilisation))
        governing = var.attrs.get("governing_train")
        where = f"at {speeds[keep][k] * 3.6:g} km/h ({span_text})"
        if governing is not None and len(np.atleast_1d(governing)) == len(speeds):
            where += f", train {np.atleast_1d(governing)[keep][k]}"
        used[idx.limit_name or name] = float(limits[k])
        standard = str(var.attrs.get("standard", "")) or idx.standard(str(envelope.attrs.get("code", "EN")))
        if name == "contact_loss" and float(limits[k]) == 0.0:  # an envelope written before: the 0/1 flag, limit 0
            rows.append(check_row(name, idx.quantity, float(values[k]), 0.0, idx.unit, standard, where))
            continue
        rows.append(row_of(idx, Evaluation(float(values[k]), float(limits[k]), where), standard))
    return CheckReport(rows=rows, code=str(envelope.attrs.get("code", "EN")), limits=used, skipped=skipped,
                       not_applicable=not_applicable)


__all__ = ["check_sweep", "check_envelope"]
