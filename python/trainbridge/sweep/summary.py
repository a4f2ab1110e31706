"""The per-speed summary of a sweep a person reads: at each speed the governing value of each check
(the maximum over the trains and samples, in the unit of the check table), its limit and the train
that governs; as a text table and as CSV (``summary.csv`` in the sweep directory).

Only the checked indices that some case gives appear (moving forces: the deck checks). With
irregularity samples the characteristic value over the samples (its rule in the CSV header)
follows each value.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

SUMMARY_CSV = "summary.csv"


def summary_display(name: str, unit: str) -> tuple[str, float]:
    """(unit, factor) of the check table for ``name`` (SI when the registry gives none)."""
    try:
        from trainbridge.indices.registry import BY_NAME

        shown = BY_NAME[name].display
    except (ImportError, KeyError, AttributeError):
        shown = None
    return (shown[0], float(shown[1])) if shown else (unit, 1.0)


def summary_columns(envelope) -> list[str]:
    """The checked indices of ``envelope`` that some speed gives (not those not applicable)."""
    names = []
    for name, var in envelope.data_vars.items():
        name = str(name)
        if "checked" not in var.attrs or var.dtype.kind not in "fi" or var.dims != ("speed",):
            continue
        if not int(var.attrs.get("checked", 0)) or str(var.attrs.get("status", "")) == "not applicable":
            continue
        if np.isfinite(np.asarray(var.values, dtype=float)).any():
            names.append(name)
    return names


def envelope_limits(envelope, name: str) -> np.ndarray:
    if f"{name}_limit" in envelope.data_vars:
        return np.asarray(envelope[f"{name}_limit"].values, dtype=float)
    return np.full(envelope.sizes["speed"], float(envelope[name].attrs.get("limit", math.nan)))


def governing_trains(envelope, name: str) -> list[str]:
    if f"{name}_governing_train" in envelope.data_vars:
        return [str(t) for t in envelope[f"{name}_governing_train"].values]
    trains = envelope[name].attrs.get("governing_train")
    if trains is not None and len(np.atleast_1d(trains)) == envelope.sizes["speed"]:
        return [str(t) for t in np.atleast_1d(trains)]
    return [str(envelope.attrs.get("train", ""))] * envelope.sizes["speed"]


def _samples(envelope) -> int:
    return int(envelope.attrs.get("samples", 1) or 1)


def summary_rows(envelope) -> tuple[list[str], list[list]]:
    """(header, rows) of the summary: speed [km/h], then per check its value, limit and governing
    train (and the characteristic value over samples when there are several), display units."""
    speeds = 3.6 * np.asarray(envelope["speed"].values, dtype=float)
    names = summary_columns(envelope)
    several = _samples(envelope) > 1
    header = ["speed [km/h]"]
    columns = []
    for name in names:
        unit, factor = summary_display(name, str(envelope[name].attrs.get("unit", "")))
        header += [f"{name} [{unit}]", f"{name} limit [{unit}]", f"{name} governing train"]
        parts = [np.asarray(envelope[name].values, dtype=float) * factor, envelope_limits(envelope, name) * factor,
                 governing_trains(envelope, name)]
        if several and f"{name}_characteristic" in envelope.data_vars:
            header.append(f"{name} characteristic [{unit}]")
            parts.append(np.asarray(envelope[f"{name}_characteristic"].values, dtype=float) * factor)
        columns.append(parts)
    rows = []
    for k, v in enumerate(speeds):
        row = [round(float(v), 9)]  # km/h from m/s: 120.00000000000001 is 120
        for parts in columns:
            row += [p[k] for p in parts]
        rows.append(row)
    return header, rows


def write_summary_csv(envelope, path) -> Path:
    """The summary as CSV (numbers in full precision, NaN empty); written atomically."""
    import os

    header, rows = summary_rows(envelope)
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        for row in rows:
            writer.writerow(["" if isinstance(x, float) and not math.isfinite(x) else
                             (repr(float(x)) if isinstance(x, (float, np.floating)) else x) for x in row])
    os.replace(tmp, path)
    return path


def summary_table(envelope, width: int = 100) -> str:
    """The summary as text: one line per speed, each check as ``value (train)`` in the unit of the
    check table; the limits in the header; a governing train equal to the line above is ``"``."""
    speeds = 3.6 * np.asarray(envelope["speed"].values, dtype=float)
    names = summary_columns(envelope)
    if not names:
        return "(no checked index is given by the cases of this sweep)"
    cells, heads = [], []
    for name in names:
        unit, factor = summary_display(name, str(envelope[name].attrs.get("unit", "")))
        values = np.asarray(envelope[name].values, dtype=float) * factor
        limits = envelope_limits(envelope, name) * factor
        finite = limits[np.isfinite(limits)]
        limit = (f"<= {np.min(finite):.4g}" + ("*" if np.ptp(finite) > 0 else "")) if finite.size else "no limit"
        heads.append((name.replace("_", " "), f"[{unit}] {limit}"))
        trains = governing_trains(envelope, name)
        column = []
        for k in range(len(speeds)):
            text = "-" if not math.isfinite(values[k]) else f"{values[k]:.4g}"
            train = trains[k] if math.isfinite(values[k]) else ""
            column.append((text, train))
        cells.append(column)
    several_trains = len({t for column in cells for _, t in column if t}) > 1
    blocks = []
    for head, column in zip(heads, cells):
        texts = [f"{v} {t}".rstrip() if several_trains else v for v, t in column]
        size = max(len(head[0]), len(head[1]), *(len(t) for t in texts))
        blocks.append((head, texts, size))
    lines = [f"{'':>8}  " + "  ".join(f"{h[0]:<{s}}" for h, _, s in blocks),
             f"{'km/h':>8}  " + "  ".join(f"{h[1]:<{s}}" for h, _, s in blocks)]
    for k, v in enumerate(speeds):
        lines.append(f"{v:8.2f}  " + "  ".join(f"{texts[k]:<{s}}" for _, texts, s in blocks))
    note = []
    if any(h[1].endswith("*") for h, _, _ in blocks):
        note.append("* the limit differs between cases (span, wheelset or speed class); the lowest is shown")
    if several_trains:
        note.append("the train after each value is the one that governs at that speed")
    return "\n".join([line.rstrip() for line in lines] + note)


__all__ = ["SUMMARY_CSV", "summary_columns", "summary_rows", "summary_table", "write_summary_csv"]
