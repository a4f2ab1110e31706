"""A train from a table of axle positions and loads (CSV or Excel), as engineers paste them.

The table (``docs/trains.md``, "A train from a table"):

* a **header row**, then one row per axle, front to rear. Rows before the header that are not
  numbers (a title, a note) are skipped, and so are blank rows and lines starting with ``#``;
* columns, recognised by their header (case does not matter):

  - axle position from the front of the train: ``position``, ``x``, ``distance``, ``abscissa``
    (also ``axle position``); unit ``m`` (default) or ``mm``/``cm``;
  - axle load: ``load``, ``axle load``, ``force``, ``P``; the unit is **required** — ``N``,
    ``kN``, ``MN``, or ``t`` (an axle mass in tonnes, times g = 9.81 m/s² as everywhere in the
    package, ``docs/conventions.md``);
  - optionally the vehicle: ``vehicle``, ``car``, ``coach``, ``wagon`` (any label; the rows of one
    vehicle are consecutive), and an axle number column (``axle``, ``no``, ``#``), which is ignored;

  the unit is written after the name in brackets, ``load [kN]``, ``load (kN)``, ``load in kN``,
  ``load/kN`` or ``load kN``;
* separators: comma, semicolon or tab (detected). With a semicolon or tab separator a decimal
  comma is read as a decimal point (``3,5`` = 3.5), as European spreadsheets export it.
* Excel (``.xlsx``, ``.xlsm``; needs the ``excel`` extra, openpyxl): the first sheet or ``sheet=``.

The train is a sequence of moving-force vehicles (one per vehicle label, else one for the whole
train): vehicle k starts at its first axle, its offsets are measured from there, and its length is
its axle span, so that the train front is the position 0 of the table and the first axle may stand
behind it (an overhang).

Every bad row is an :class:`~trainbridge.errors.InputError` naming the file, the row (counted from
1 as the spreadsheet shows it) and the column: a value that is not a number, a negative or zero
load, a negative position, positions not increasing or repeated, an empty cell; and an empty
sheet, a missing header, column or unit.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from trainbridge.errors import InputError

G = 9.81  # m/s², as in docs/conventions.md (the weight of an axle mass given in tonnes)

LENGTH_UNITS = {"m": 1.0, "cm": 1e-2, "mm": 1e-3}
LOAD_UNITS = {"n": 1.0, "kn": 1e3, "mn": 1e6, "t": 1e3 * G}
EXCEL_SUFFIXES = (".xlsx", ".xlsm")
TEXT_SUFFIXES = (".csv", ".txt", ".tsv")  # what a scenario's [train] file reads as a table

_ROLES = {
    "position": ("position", "axle position", "x", "distance", "abscissa", "pos", "axle distance"),
    "load": ("load", "axle load", "force", "p", "axle force", "weight", "axle weight"),
    "vehicle": ("vehicle", "car", "coach", "wagon", "vehicle number", "vehicle no", "car number", "car no"),
    "axle": ("axle", "axle number", "axle no", "no", "number", "#", "n", "nr"),
}
_UNIT_PATTERNS = (
    re.compile(r"^(?P<name>.*?)\s*[\[(](?P<unit>[^\])]*)[\])]\s*$"),  # load [kN], load (kN)
    re.compile(r"^(?P<name>.*?)\s+in\s+(?P<unit>\S+)$", re.IGNORECASE),  # load in kN
    re.compile(r"^(?P<name>.*?)\s*/\s*(?P<unit>\S+)$"),  # load/kN
)


@dataclass(frozen=True)
class AxleTable:
    """What a table holds: axle ``positions`` from the front (m), ``loads`` (N), ``vehicles`` (a
    label per axle, or None), ``rows`` (the table row of each axle, from 1) and ``source`` (the file)."""

    positions: np.ndarray
    loads: np.ndarray
    vehicles: list[str] | None
    rows: list[int]
    source: str


def _column_label(index: int, excel: bool) -> str:
    if not excel:
        return f"column {index + 1}"
    letters, n = "", index + 1
    while n:
        n, r = divmod(n - 1, 26)
        letters = chr(65 + r) + letters
    return f"column {letters}"


def _split_header(cell: str) -> tuple[str, str | None]:
    text = " ".join(str(cell).split())
    for pattern in _UNIT_PATTERNS:
        m = pattern.match(text)
        if m and m.group("name"):
            return m.group("name").strip().lower(), m.group("unit").strip()
    lowered = text.lower()
    for role_names in (_ROLES["position"], _ROLES["load"]):  # "load kN": a known name and a unit
        for name in role_names:
            if lowered.startswith(name + " "):
                rest = text[len(name):].strip()
                if rest.lower() in LENGTH_UNITS or rest.lower() in LOAD_UNITS:
                    return name, rest
    return lowered, None


def _is_number_text(cell, decimal_comma: bool) -> bool:
    return _number(cell, decimal_comma) is not None


def _number(cell, decimal_comma: bool) -> float | None:
    if isinstance(cell, bool):
        return None
    if isinstance(cell, (int, float)):
        return float(cell)
    text = str(cell).strip().replace("\u2212", "-")
    if decimal_comma:
        text = text.replace(",", ".")
    try:
        return float(text)
    except ValueError:
        return None


def _blank(cell) -> bool:
    return cell is None or (isinstance(cell, str) and not cell.strip())


# ---------------------------------------------------------------------------------------------
# reading cells
# ---------------------------------------------------------------------------------------------
def _read_text(path: Path) -> tuple[list[tuple[int, list]], bool]:
    try:
        raw = path.read_bytes()
    except OSError as err:
        raise InputError(f"{path}: cannot read the train table ({err.strerror or err})") from None
    for encoding in ("utf-8-sig", "cp1252"):
        try:
            text = raw.decode(encoding)
            break
        except UnicodeDecodeError:
            continue
    lines = text.splitlines()
    content = [ln for ln in lines if ln.strip() and not ln.lstrip().startswith("#")]
    if not content:
        raise InputError(f"{path}: the train table is empty (expected a header row such as "
                         "'position [m]; load [kN]' and one row per axle)")
    # a semicolon or a tab in the first lines wins over commas (which are then decimal commas)
    head = content[:20]
    delimiter = ";" if any(";" in ln for ln in head) else ("\t" if any("\t" in ln for ln in head) else ",")
    decimal_comma = delimiter != ","
    rows = []
    for number, line in enumerate(lines, start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        fields = next(csv.reader([line], delimiter=delimiter))
        while fields and not fields[-1].strip():
            fields.pop()
        rows.append((number, [f.strip() for f in fields]))
    return rows, decimal_comma


def _read_excel(path: Path, sheet) -> list[tuple[int, list]]:
    try:
        import openpyxl
    except ImportError:  # pragma: no cover - the excel extra is part of the test extra
        raise InputError(f"{path}: reading Excel needs openpyxl (pip install 'trainbridge[excel]')") from None
    try:
        book = openpyxl.load_workbook(path, read_only=True, data_only=True)
    except Exception as err:  # openpyxl raises zipfile, KeyError, InvalidFileException … for a bad file
        raise InputError(f"{path}: not a readable Excel workbook ({type(err).__name__}: {err})") from None
    try:
        if sheet is None:
            ws = book.worksheets[0]
        elif sheet in book.sheetnames:
            ws = book[sheet]
        else:
            raise InputError(f"{path}: no sheet {sheet!r}; the workbook has {', '.join(book.sheetnames)}")
        rows = []
        for number, values in enumerate(ws.iter_rows(values_only=True), start=1):
            cells = list(values)
            while cells and _blank(cells[-1]):
                cells.pop()
            if not cells:
                continue
            if isinstance(cells[0], str) and cells[0].lstrip().startswith("#"):
                continue
            rows.append((number, cells))
    finally:
        book.close()
    return rows


# ---------------------------------------------------------------------------------------------
# the table
# ---------------------------------------------------------------------------------------------
def read_axle_table(path, *, sheet: str | None = None) -> AxleTable:
    """The axles of a CSV or Excel table (layout: the module docstring)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: the train table does not exist or is not a file")
    excel = path.suffix.lower() in EXCEL_SUFFIXES
    if excel:
        rows, decimal_comma = _read_excel(path, sheet), False
    else:
        if sheet is not None:
            raise InputError(f"{path}: 'sheet' is only for Excel workbooks ({', '.join(EXCEL_SUFFIXES)})")
        rows, decimal_comma = _read_text(path)
    where = str(path)
    if not rows:
        raise InputError(f"{where}: the train table is empty (expected a header row such as "
                         "'position [m], load [kN]' and one row per axle)")
    # the header: the first row naming a position and a load column; rows before it (a title, a
    # note) are skipped, but an axle row (a number first) before any header is an error
    first_data, columns = None, None
    for k, (number, cells) in enumerate(rows):
        if cells and _is_number_text(cells[0], decimal_comma):
            raise InputError(f"{where}: row {number}: an axle row before any header; expected a header row such "
                             "as 'position [m], load [kN]' first (the header states the units)")
        names = [_split_header(str(c))[0] for c in cells if not _blank(c)]
        if any(n in _ROLES["position"] for n in names) and any(n in _ROLES["load"] for n in names):
            first_data = k + 1
            break
    if first_data is None:
        raise InputError(f"{where}: no header row naming the axle position and the axle load (expected e.g. "
                         "'position [m], load [kN]')")
    header_row, header = rows[first_data - 1]
    columns = _columns(where, header_row, header, excel)
    data = rows[first_data:]
    positions, loads, vehicles, numbers = [], [], [], []
    pos_col, pos_scale = columns["position"]
    load_col, load_scale = columns["load"]
    veh_col = columns.get("vehicle", (None, None))[0]
    for number, cells in data:
        def cell(index, what):
            label = f"{_column_label(index, excel)} ({header[index]!s})"
            value = cells[index] if index < len(cells) else None
            if _blank(value):
                raise InputError(f"{where}: row {number}, {label}: empty cell (expected {what})")
            return value, label

        if all(_blank(c) for c in cells):
            continue
        # a value under no header (a thousands separator that split a number, a shifted row) would
        # otherwise be dropped silently
        stray = next((k for k, c in enumerate(cells) if not _blank(c) and (k >= len(header) or _blank(header[k]))),
                     None)
        if stray is not None:
            raise InputError(f"{where}: row {number}, {_column_label(stray, excel)}: {cells[stray]!r} under no header "
                             f"(the header, row {header_row}, names {sum(not _blank(h) for h in header)} column(s)); "
                             "a thousands separator or a shifted row?")
        raw, label = cell(pos_col, "the axle position")
        x = _number(raw, decimal_comma)
        if x is None or not math.isfinite(x):
            raise InputError(f"{where}: row {number}, {label}: {raw!r} is not a number (expected the axle position)")
        x *= pos_scale
        if x < 0:
            raise InputError(f"{where}: row {number}, {label}: negative position {raw!s} (positions are measured "
                             "rearwards from the front of the train, >= 0)")
        if positions:
            if x == positions[-1]:
                raise InputError(f"{where}: row {number}, {label}: duplicate position {raw!s} (the same as row "
                                 f"{numbers[-1]})")
            if x < positions[-1]:
                raise InputError(f"{where}: row {number}, {label}: position {raw!s} is not after the previous "
                                 f"axle's (row {numbers[-1]}); list the axles front to rear, positions increasing")
        raw, label = cell(load_col, "the axle load")
        p = _number(raw, decimal_comma)
        if p is None or not math.isfinite(p):
            raise InputError(f"{where}: row {number}, {label}: {raw!r} is not a number (expected the axle load)")
        if p < 0:
            raise InputError(f"{where}: row {number}, {label}: negative axle load {raw!s} (loads act downwards "
                             "and are given > 0)")
        if p == 0:
            raise InputError(f"{where}: row {number}, {label}: zero axle load (an axle carries a load > 0)")
        if veh_col is not None:
            raw, label = cell(veh_col, "the vehicle")
            v = _number(raw, False)
            vehicles.append(f"{v:g}" if v is not None else str(raw).strip())
        positions.append(x)
        loads.append(p * load_scale)
        numbers.append(number)
    if not positions:
        raise InputError(f"{where}: no axle rows under the header (row {header_row})")
    if veh_col is not None:
        seen: dict[str, int] = {}
        for k, v in enumerate(vehicles):
            if v in seen and vehicles[k - 1] != v:
                label = f"{_column_label(veh_col, excel)} ({header[veh_col]!s})"
                raise InputError(f"{where}: row {numbers[k]}, {label}: vehicle {v!r} again after another vehicle "
                                 f"(its first axle is on row {seen[v]}); a vehicle's axles are consecutive rows")
            seen.setdefault(v, numbers[k])
    return AxleTable(np.asarray(positions), np.asarray(loads), vehicles if veh_col is not None else None,
                     numbers, where)


def _columns(where: str, row: int, header: list, excel: bool) -> dict[str, tuple[int, float]]:
    found: dict[str, tuple[int, float]] = {}
    for index, cell in enumerate(header):
        if _blank(cell):
            continue
        label = f"row {row}, {_column_label(index, excel)} ({cell!s})"
        name, unit = _split_header(str(cell))
        role = next((r for r, names in _ROLES.items() if name in names), None)
        if role is None:
            raise InputError(f"{where}: {label}: unknown column {str(cell)!r}; expected the axle position "
                             "('position [m]'), the axle load ('load [kN]'), optionally 'vehicle' and 'axle'")
        if role in found:
            raise InputError(f"{where}: {label}: a second {role} column (the first is "
                             f"{_column_label(found[role][0], excel)})")
        scale = 1.0
        if role == "position":
            if unit is not None and unit.lower() not in LENGTH_UNITS:
                raise InputError(f"{where}: {label}: unknown length unit {unit!r}; expected m, cm or mm")
            scale = LENGTH_UNITS[(unit or "m").lower()]
        elif role == "load":
            if unit is None:
                raise InputError(f"{where}: {label}: the load column has no unit; write it in the header, e.g. "
                                 "'load [kN]' (N, kN, MN, or t for tonnes times g = 9.81 m/s²)")
            if unit.lower() not in LOAD_UNITS:
                raise InputError(f"{where}: {label}: unknown load unit {unit!r}; expected N, kN, MN or t")
            scale = LOAD_UNITS[unit.lower()]
        found[role] = (index, scale)
    for role, text in (("position", "'position [m]'"), ("load", "'load [kN]'")):
        if role not in found:
            raise InputError(f"{where}: row {row}: the header has no axle {role} column (expected e.g. {text})")
    found.pop("axle", None)
    return found


def train_from_table(path, *, name: str | None = None, sheet: str | None = None):
    """A :class:`~trainbridge.Train` of moving forces from an axle table (see the module docstring);
    ``name`` defaults to the file's stem."""
    from trainbridge.train import Train
    from trainbridge.vehicle import Vehicle

    table = read_axle_table(path, sheet=sheet)
    name = Path(path).stem if name is None else str(name)
    labels = table.vehicles or [None] * table.positions.size
    groups: list[tuple[str | None, list[int]]] = []
    for k, label in enumerate(labels):
        if groups and groups[-1][0] == label:
            groups[-1][1].append(k)
        else:
            groups.append((label, [k]))
    vehicles, starts = [], []
    for number, (label, axles) in enumerate(groups, start=1):
        x = table.positions[axles]
        title = f"{name} vehicle {label}" if label is not None else name
        vehicles.append(Vehicle.moving_forces(name=title, offsets=(x - x[0]).tolist(),
                                              axle_loads=table.loads[axles].tolist(), length=float(x[-1] - x[0])))
        starts.append(float(x[0]))
    return Train(vehicles, starts, name=name, description=f"axle table {table.source}")


__all__ = ["AxleTable", "LENGTH_UNITS", "LOAD_UNITS", "read_axle_table", "train_from_table"]
