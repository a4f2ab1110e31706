"""Measured track profiles from CSV files, validated, resampled and optionally band-passed.

File format: a text table with one header line (lines starting with ``#`` before it are
comments), comma separated (or ``delimiter``). One position column (``x``, ``position``, ``s`` or
``chainage``) and either the per-rail columns ``z_left, z_right, y_left, y_right`` or the component
columns ``vertical, cross_level, alignment, gauge`` (conventions of ``docs/conventions.md``). Names
are case-insensitive and may carry their unit in brackets, e.g. ``x [m], z_left [mm]``; other
names can be mapped with ``columns``. Units must be stated, in the header or by ``units``.
"""

from __future__ import annotations

import csv
import math
import re
import warnings
from pathlib import Path

import numpy as np

from trainbridge.errors import InputError, TrainbridgeWarning
from trainbridge.irregularity.profile import SampledProfile, components_from_rails
from trainbridge.irregularity.spectra import COMPONENTS, resolve_band, wavelength_band_to_omega

LENGTH_UNITS = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "um": 1e-6, "µm": 1e-6}
"""Units accepted for irregularity values (factor to m)."""
POSITION_UNITS = {"m": 1.0, "km": 1e3}
"""Units accepted for positions (factor to m)."""

EXAMPLE_PROFILE_CSV = Path(__file__).resolve().parent.parent / "data" / "irregularity" / \
    "example_german_low_200m.csv"
"""A small example file in the per-rail format (synthetic: German low spectra, 1–80 m, 200 m
long, 0.25 m spacing, values in mm; its header says how it was made)."""

MAX_PLAUSIBLE_IRREGULARITY_M = 0.25
"""Larger values (m) are rejected as a unit error."""
MIN_PLAUSIBLE_SPACING_M = 1e-3
"""A finer median spacing of the positions (m) is rejected as a unit error."""

_RAILS = ("z_left", "z_right", "y_left", "y_right")
_POSITION_NAMES = ("x", "position", "s", "chainage")
_HEADER = re.compile(r"^\s*(?P<name>[^\[\(]+?)\s*(?:[\[\(]\s*(?P<unit>[^\]\)]*?)\s*[\]\)])?\s*$")


def _unit_factor(unit: str, table: dict, what: str, where: str) -> float:
    key = unit.strip()
    if key not in table:
        raise InputError(f"{where}: unknown {what} unit {_q(unit)}; expected one of {', '.join(table)}")
    return table[key]


def bandpass(values, dx: float, band, axis: int = -1) -> np.ndarray:
    """Keep only wavelengths inside ``band = (λ_min, λ_max)`` (m, or "D1"/"D2"/"D3") of
    uniformly sampled ``values``.

    Ideal (brick-wall) filter in the Fourier domain of the whole-sample symmetric (mirror)
    extension of the data, so that the periodic extension has no jump at the ends; the mean is
    removed. Content commensurate with the mirrored record is filtered exactly. Otherwise the
    slope kinks at the mirror points leak: the error decays only like 1/distance from the ends, and
    within about 2–4 λ_max of them it can reach a few per cent of the signal; leave that margin
    outside the analysed stretch (``x_range``) or use a longer record.
    """
    omega_l, omega_u = wavelength_band_to_omega(band)
    if not (dx > 0 and math.isfinite(dx)):
        raise InputError(f"parameter 'dx' must be finite and > 0 m, got {dx}")
    values = np.asarray(values, dtype=float)
    values = np.moveaxis(values, axis, -1)
    n = values.shape[-1]
    if n < 2:
        raise InputError("bandpass needs at least 2 samples")
    # whole-sample symmetric extension v0 … v(n-1), v(n-2) … v1: period 2(n-1) dx = twice the
    # record length, continuous at both ends
    extended = np.concatenate([values, values[..., -2:0:-1]], axis=-1)
    m = extended.shape[-1]
    coeffs = np.fft.rfft(extended, axis=-1)
    omega = 2.0 * math.pi * np.fft.rfftfreq(m, d=dx)
    coeffs[..., (omega < omega_l) | (omega > omega_u)] = 0.0
    filtered = np.fft.irfft(coeffs, n=m, axis=-1)[..., :n]
    return np.moveaxis(filtered, -1, axis)


def _q(text) -> str:
    """A cell of the file as an error message quotes it: repr-style, control characters escaped,
    at most 40 characters (a file that is not a profile, e.g. /etc/passwd, is not echoed)."""
    from trainbridge._files import quote

    return quote(text, 40)


_NAME_LIKE = re.compile(r"^[\w .,;\-\[\]()/%]{0,40}$")


def _columns(header) -> str:
    """The header cells for a message: the first eight, each quoted and cut; none of them when the
    first line does not look like column names (a file that is not a profile is not echoed)."""
    if not all(_NAME_LIKE.match(h) for h in header):
        return f"{len(header)} column(s) under a first line that is not a header of column names"
    more = f", ... {len(header) - 8} more" if len(header) > 8 else ""
    return "columns [" + ", ".join(_q(h) for h in header[:8]) + more + "]"


def _read_table(path: Path, delimiter: str):
    """Header cells and the data rows with their 1-based line numbers."""
    from trainbridge._files import MAX_TABLE_BYTES, read_text

    # a regular file of at most MAX_TABLE_BYTES, UTF-8 text (no FIFO, device or binary file)
    text = read_text(path, "measured-profile file", MAX_TABLE_BYTES, encoding="utf-8-sig")
    lines = [(i + 1, line) for i, line in enumerate(text.splitlines())
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise InputError(f"{path}: the file has no header line and no data")
    reader = csv.reader([line for _, line in lines], delimiter=delimiter)
    try:
        rows = list(reader)
    except csv.Error as exc:
        raise InputError(f"{path}, line {lines[reader.line_num - 1][0] if reader.line_num else 1}: not a CSV "
                         f"table ({exc})") from None
    header = [cell.strip() for cell in rows[0]]
    data = list(zip((ln for ln, _ in lines[1:]), rows[1:]))
    return header, data


def read_measured_profile(path, units: str | None = None, *, position_units: str | None = None,
                          columns: dict | None = None, dx: float | None = None,
                          x_range: tuple[float, float] | None = None, band=None,
                          degree: int = 5, zero_channels=(), delimiter: str = ",") -> SampledProfile:
    """Read a measured irregularity profile from a CSV file into a :class:`SampledProfile`.

    Parameters
    ----------
    path:
        The CSV file (format in the module docstring).
    units:
        Unit of the irregularity values, one of ``m, mm, cm, um``; required unless every value
        column states its unit in the header. A header unit that contradicts ``units`` is an error.
    position_units:
        ``m`` (default when the header gives none) or ``km``.
    columns:
        Mapping canonical name (``x``, ``z_left`` …, or ``vertical`` …) → column name in the file.
    dx:
        Spacing (m) of the uniform analysis grid; default the median spacing of the file.
    x_range:
        ``(x_start, x_end)`` in m of the grid; default the extent of the file.
    band:
        Optional ``(λ_min, λ_max)`` in m: keep only these wavelengths (:func:`bandpass`). The file
        and the grid must then resolve λ_min (spacing < λ_min/2).
    degree:
        Degree 5 (C⁴) or 3 (C²) of the interpolating spline used to resample and to evaluate.
    zero_channels:
        Channels deliberately absent from the file (e.g. ``("y_left", "y_right")`` for a file of
        vertical data only); they are set to zero instead of raising.

    Checks (each an :class:`InputError` naming the file, the column and the line): missing
    columns or units, unknown units, non-numeric, NaN or infinite cells, unsorted or duplicated
    positions, fewer than 8 rows, values above 0.25 m or a median spacing below 1 mm (a unit
    error), and a spacing that does not resolve ``band``. A gap wider than 1.5 median spacings
    gives a :class:`TrainbridgeWarning`.
    """
    path = Path(path)
    header, data = _read_table(path, delimiter)
    parsed = []
    for cell in header:
        m = _HEADER.match(cell)
        if not m:
            raise InputError(f"{path}: cannot read the column header {_q(cell)}")
        parsed.append((m.group("name").strip().lower(), m.group("unit")))
    names = [p[0] for p in parsed]
    mapping = {k.lower(): v.strip().lower() for k, v in (columns or {}).items()}
    unknown_keys = set(mapping) - {"x", *_RAILS, *COMPONENTS}
    if unknown_keys:
        raise InputError(
            f"parameter 'columns' has unknown key(s) {sorted(unknown_keys)}; expected x, "
            f"{', '.join(_RAILS)} or {', '.join(COMPONENTS)}"
        )
    zero_channels = tuple(zero_channels)
    bad_zero = set(zero_channels) - {*_RAILS, *COMPONENTS}
    if bad_zero:
        raise InputError(f"parameter 'zero_channels' has unknown channel(s) {sorted(bad_zero)}")

    def find(canonical: str, candidates=()) -> int | None:
        wanted = [mapping[canonical]] if canonical in mapping else [canonical, *candidates]
        for w in wanted:
            if w in names:
                return names.index(w)
        return None

    x_col = find("x", _POSITION_NAMES[1:])
    if x_col is None:
        raise InputError(
            f"{path}: missing the position column (expected one of {', '.join(_POSITION_NAMES)}"
            f"{' or ' + repr(mapping['x']) if 'x' in mapping else ''}); found {_columns(header)}"
        )
    rail_cols = {c: find(c) for c in _RAILS}
    comp_cols = {c: find(c) for c in COMPONENTS}
    if any(v is not None for v in rail_cols.values()):
        layout, wanted = "rails", rail_cols
    elif any(v is not None for v in comp_cols.values()):
        layout, wanted = "components", comp_cols
    else:
        raise InputError(
            f"{path}: no irregularity columns found; expected {', '.join(_RAILS)} (per rail) or "
            f"{', '.join(COMPONENTS)} (components); found {_columns(header)}"
        )
    missing = [c for c, i in wanted.items() if i is None and c not in zero_channels]
    if missing:
        raise InputError(
            f"{path}: missing column(s) {', '.join(missing)} for a {layout} file; found columns "
            f"{header} (list deliberately absent channels in 'zero_channels')"
        )

    # -- units --------------------------------------------------------------------------------
    x_unit = parsed[x_col][1]
    if x_unit is not None and position_units is not None and x_unit.strip() != position_units:
        raise InputError(
            f"{path}: column {_q(header[x_col])} is in {_q(x_unit)} but position_units={position_units!r}"
        )
    x_factor = _unit_factor(x_unit or position_units or "m", POSITION_UNITS, "position",
                            f"{path}, column {_q(header[x_col])}")
    factors = {}
    for chan, idx in wanted.items():
        if idx is None:
            continue
        col_unit = parsed[idx][1]
        where = f"{path}, column {_q(header[idx])}"
        if col_unit is not None and units is not None and col_unit.strip() != units:
            raise InputError(f"{where}: the header says {_q(col_unit)} but units={units!r}")
        unit = col_unit if col_unit is not None else units
        if unit is None:
            raise InputError(
                f"{where}: the unit of the values is not given; pass units='mm' (or 'm', …) or "
                f"write it in the header, e.g. '{names[idx]} [mm]'"
            )
        factors[chan] = _unit_factor(unit, LENGTH_UNITS, "length", where)

    # -- values -------------------------------------------------------------------------------
    used = [x_col] + [i for i in wanted.values() if i is not None]
    table = np.empty((len(data), len(header)))
    for r, (line_no, row) in enumerate(data):
        if len(row) < max(used) + 1:
            raise InputError(f"{path}, line {line_no}: expected {len(header)} fields, got {len(row)}")
        for i in used:
            cell = row[i].strip()
            try:
                value = float(cell)
            except ValueError:
                raise InputError(
                    f"{path}, line {line_no}, column {_q(header[i])}: {_q(cell)} is not a number"
                ) from None
            if not math.isfinite(value):
                raise InputError(
                    f"{path}, line {line_no}, column {_q(header[i])}: value is {_q(cell)}; NaN and "
                    f"infinite values are not allowed (fill or cut the gap first)"
                )
            table[r, i] = value
    if len(data) < 8:
        raise InputError(f"{path}: at least 8 data rows are needed, found {len(data)}")
    line_numbers = [ln for ln, _ in data]
    x = table[:, x_col] * x_factor
    step = np.diff(x)
    if np.any(step == 0.0):
        j = int(np.flatnonzero(step == 0.0)[0])
        raise InputError(
            f"{path}, column {_q(header[x_col])}: duplicated position {x[j]:g} m at lines "
            f"{line_numbers[j]} and {line_numbers[j + 1]}"
        )
    if np.any(step < 0.0):
        j = int(np.flatnonzero(step < 0.0)[0])
        raise InputError(
            f"{path}, column {_q(header[x_col])}: positions are not increasing at line "
            f"{line_numbers[j + 1]} ({x[j + 1]:g} m after {x[j]:g} m); sort the file"
        )
    median_step = float(np.median(step))
    if step.max() > 1.5 * median_step:
        j = int(np.argmax(step))
        warnings.warn(
            f"{path}: gap of {step[j]:g} m after line {line_numbers[j]} (median spacing "
            f"{median_step:g} m); the spline bridges it", TrainbridgeWarning, stacklevel=2,
        )

    def channel(name):
        idx = wanted[name]
        return np.zeros_like(x) if idx is None else table[:, idx] * factors[name]

    if layout == "rails":
        comps = components_from_rails(*(channel(c) for c in _RAILS)).as_array()
    else:
        comps = np.stack([channel(c) for c in COMPONENTS])

    # -- plausibility of the units ------------------------------------------------------------
    # Track geometry deviations beyond 0.25 m do not occur on a running line (the worst FRA
    # class-1 track has σ ≈ 60 mm); such values mean the unit is wrong (mm read as m).
    for name, idx in wanted.items():
        if idx is None:
            continue
        peak = float(np.max(np.abs(channel(name))))
        if peak > MAX_PLAUSIBLE_IRREGULARITY_M:
            raise InputError(
                f"{path}, column {_q(header[idx])}: values reach {peak:g} m, implausible for a "
                f"track irregularity (> {MAX_PLAUSIBLE_IRREGULARITY_M} m); check the unit "
                f"(units={units!r}, header unit {parsed[idx][1]!r})"
            )
    if median_step < MIN_PLAUSIBLE_SPACING_M:
        raise InputError(
            f"{path}, column {_q(header[x_col])}: median spacing {median_step:g} m is implausibly "
            f"fine for track geometry (< {MIN_PLAUSIBLE_SPACING_M} m); check position_units "
            f"(positions in km read as m?)"
        )

    # -- resampling and band-pass -------------------------------------------------------------
    n_rows = x.size
    mean_step = (x[-1] - x[0]) / (n_rows - 1)
    # A file on a uniform grid (deviations below 1e-6 of a step: print round-off) is used as is.
    uniform = np.max(np.abs(x - (x[0] + mean_step * np.arange(n_rows)))) <= 1e-6 * mean_step
    if dx is None:
        dx = mean_step if uniform else median_step
    elif isinstance(dx, bool) or not (isinstance(dx, (int, float)) and math.isfinite(dx) and dx > 0):
        raise InputError(f"parameter 'dx' must be finite and > 0 m, got {dx!r}")
    if x_range is None:
        x0, x1 = float(x[0]), float(x[-1])
    else:
        x0, x1 = (float(v) for v in x_range)
        if not (x[0] <= x0 < x1 <= x[-1]):
            raise InputError(
                f"parameter 'x_range' = ({x0}, {x1}) m must lie inside the file's extent "
                f"{x[0]:g}–{x[-1]:g} m ({path})"
            )
    n = int(math.floor((x1 - x0) / dx * (1 + 1e-9)))
    if n < 8:
        raise InputError(f"parameter 'dx' = {dx} m leaves fewer than 8 intervals in {x1 - x0:g} m")
    on_file_grid = uniform and x_range is None and abs(dx - mean_step) <= 1e-9 * mean_step
    grid = x.copy() if on_file_grid else np.minimum(x0 + dx * np.arange(n + 1), x1)
    if band is not None:
        band = resolve_band(band)
        lam_min = band[0]
        if step.max() >= 0.5 * lam_min:
            raise InputError(
                f"{path}: the largest spacing of the positions, {step.max():g} m, does not resolve "
                f"the shortest wavelength {lam_min:g} m of 'band' (needs < {0.5 * lam_min:g} m)"
            )
        if dx >= 0.5 * lam_min:
            raise InputError(
                f"parameter 'dx' = {dx} m does not resolve the shortest wavelength {lam_min:g} m "
                f"of 'band' (needs < {0.5 * lam_min:g} m)"
            )
    if on_file_grid:
        resampled = comps.copy()
    else:
        from scipy import interpolate  # here, not at import: scipy.interpolate costs start-up

        raw = interpolate.make_interp_spline(x, comps.T, k=degree if degree in (3, 5) else 3)
        resampled = raw(grid).T
    if band is not None:
        resampled = bandpass(resampled, dx, band, axis=-1)
    return SampledProfile(grid, resampled, dx=dx, band=band, degree=degree,
                          source=f"measured profile {path.name}")
