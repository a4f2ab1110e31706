"""The check of a sweep: its envelope against the limits (``check_sweep`` of a sweep directory or
an envelope file, ``check_envelope`` of an envelope Dataset)."""

from __future__ import annotations

import json
import math
from pathlib import Path

from trainbridge.errors import InputError
from trainbridge.sweep.envelope import build_envelope, load_envelope
from trainbridge.sweep.manifest import MANIFEST


def check_sweep(path: Path, code=None, limits=None):
    """Check the envelope of a sweep directory (or an envelope file) against the limits.

    ``code`` and ``limits`` (the names of :data:`trainbridge.indices.LIMIT_NAMES`, as for one
    result) other than the sweep's own rebuild the envelope from the case files."""
    path = Path(path)
    envelope = load_envelope(path)
    if limits or (code is not None and code != envelope.attrs.get("code")):
        directory = path if path.is_dir() else path.parent
        manifest_path = directory / MANIFEST
        if not manifest_path.exists():
            raise InputError(f"{path}: checking with another code or limits rebuilds the envelope from the cases; "
                             f"give the sweep directory (with its {MANIFEST})")
        manifest = json.loads(manifest_path.read_text())
        train = None if path.is_dir() else envelope.attrs.get("train")  # envelope-<train>.nc: that train's
        envelope, per_train = build_envelope(directory, manifest, None, code, limits)
        if envelope is None:
            raise InputError(f"{directory}: no finished case in {MANIFEST}")
        if train is not None and train in per_train:
            envelope = per_train[train]
    return check_envelope(envelope)


def check_envelope(envelope):
    """A CheckReport of a sweep envelope: each index's maximum over the speeds up to the maximum
    design speed 1.2 x line speed (EN 1991-2 6.4.6.2(1)) when the line speed is known (a sweep
    that stops short of it leaves the checks unevaluated), else over all the speeds."""
    import numpy as np

    from trainbridge.indices import CheckReport
    from trainbridge.indices.checks import MOVING_FORCES_REASON, _row
    from trainbridge.indices.sweep import VEHICLE_PEAKS

    names = [str(v) for v in envelope.data_vars]
    not_applicable = {}
    if int(envelope.attrs.get("moving_forces", 0)):
        not_applicable = {n: MOVING_FORCES_REASON for n in names if n in VEHICLE_PEAKS}
        names = [n for n in names if n not in VEHICLE_PEAKS]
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
            skipped[key] = (f"{len(labels)} case(s) {what}: {', '.join(labels[:8])}" + (" ..." if len(labels) > 8 else ""))
    for name in names:
        var = envelope[name]
        limit = float(var.attrs.get("limit", math.nan))
        values = np.asarray(var.values, dtype=float)[keep]
        checked = var.attrs.get("checked")
        if checked is None:  # an envelope written before the attribute: the variables with a limit
            checked = np.isfinite(limit)
        if int(checked) and not np.isfinite(values).any():
            skipped[name] = "no case of the sweep gives it (e.g. no floor points, moving forces or no deck records)"
            continue
        if int(checked) and not np.isfinite(limit):
            skipped[name] = {"deck_twist": "its limit depends on the line speed (EN 1990 A2.4.4.2.2): give "
                                           "[checks] line_speed_kmh in the scenario",
                             "deck_displacement": "its limit L/n needs the spans, which the results lack"}.get(
                name, "its limit cannot be computed from the results")
            continue
        if not np.isfinite(limit) or not np.isfinite(values).any():
            continue
        k = int(np.nanargmax(values))
        value = float(values[k])
        used[name] = limit
        governing = var.attrs.get("governing_train")
        where = f"at {speeds[keep][k] * 3.6:g} km/h ({span_text})"
        if governing is not None and len(np.atleast_1d(governing)) == len(speeds):
            where += f", train {np.atleast_1d(governing)[keep][k]}"
        # In the envelope contact_loss is the 0/1 flag with limit 0, so "<=" holds for every row.
        rows.append(_row(name, name.replace("_", " "), value, limit, str(var.attrs.get("unit", "")),
                         str(var.attrs.get("standard", "")), where))
    return CheckReport(rows=rows, code=str(envelope.attrs.get("code", "EN")), limits=used, skipped=skipped,
                       not_applicable=not_applicable)


__all__ = ["check_sweep", "check_envelope"]
