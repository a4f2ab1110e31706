"""Trains from a table of axle positions and loads (CSV, Excel): round trips through library trains
and every kind of bad row.

References: the axle positions and loads of the library trains, HSLM-A1 of EN 1991-2:2003
Table E.4 / Figure 6.12 (N = 18, D = 18 m, d = 2 m, P = 170 kN) and the ICE 3 formation of the
package's train library; the moving-force deck response of the library train (the modal kernel),
which the table train must reproduce to round-off.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.errors import InputError
from trainbridge.moving_force import moving_force_history
from trainbridge.train_table import read_axle_table
from tolerances import ROUND_OFF


def write_csv(path, header, rows, sep=",", decimal=".", preamble=()):
    lines = list(preamble) + [sep.join(header)]
    for row in rows:
        lines.append(sep.join(repr(float(v)).replace(".", decimal) if isinstance(v, float) else str(v)
                              for v in row))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def library_rows(train, with_vehicles=False):
    rows = []
    for k, (start, v) in enumerate(zip(train.positions, train.vehicles), start=1):
        for x, p in zip(start + v.wheelset_offsets, v.axle_loads):
            rows.append(([k] if with_vehicles else []) + [float(x), float(p) / 1e3])
    return rows


# ---------------------------------------------------------------------------------------------
# round trips
# ---------------------------------------------------------------------------------------------
def test_hslm_a1_table_gives_the_library_axles(tmp_path):
    """HSLM-A1, 50 axles of 170 kN (EN 1991-2 Table E.4): written in kN and read back."""
    lib = tb.Train.from_library("hslm_a1")
    path = write_csv(tmp_path / "hslm_a1.csv", ["position [m]", "load [kN]"], library_rows(lib))
    train = tb.Train.from_table(path)
    assert train.name == "hslm_a1" and train.n_axles == 50
    np.testing.assert_array_equal(train.axle_positions, lib.axle_positions)  # repr of floats: exact
    np.testing.assert_allclose(train.axle_loads, 170e3, rtol=1e-15)  # kN * 1e3: one rounding
    assert train.axle_positions[-1] == pytest.approx(lib.axle_positions[-1])
    assert train.length == pytest.approx(lib.axle_positions[-1])


def test_ice3_with_vehicles_semicolons_and_decimal_commas(tmp_path):
    """ICE 3 (8 cars) as a European spreadsheet exports it: semicolons, decimal commas, a title row
    and a vehicle column; the table train has the library's axles, one vehicle per car."""
    lib = tb.Train.from_library("ice3_8car")
    path = write_csv(tmp_path / "ice3.csv", ["Car", "Axle position [m]", "Axle load (kN)"],
                     library_rows(lib, with_vehicles=True), sep=";", decimal=",",
                     preamble=["ICE 3, 8 cars; pasted from the operator's sheet"])
    train = tb.Train.from_table(path, name="ICE 3 table")
    assert train.name == "ICE 3 table" and train.n_vehicles == 8
    np.testing.assert_allclose(train.axle_positions, lib.axle_positions, rtol=0, atol=ROUND_OFF)  # round-off
    np.testing.assert_allclose(train.axle_loads, lib.axle_loads, rtol=1e-15)
    np.testing.assert_allclose(train.positions, lib.positions + [v.wheelset_offsets[0] for v in lib.vehicles],
                               rtol=0, atol=ROUND_OFF)


def test_table_train_moving_force_response_equals_the_library_trains(tmp_path):
    """The modal moving-force kernel on a 20 m span (f1 = 5 Hz) at 250 km/h: the deck histories of
    the table train equal those of the library train as moving forces to round-off (1e-9 of the
    peak: the same loads at positions equal to 1e-12 m, summed in another order)."""
    lib = tb.Train.from_library("ice3_8car").as_moving_forces()
    path = write_csv(tmp_path / "ice3.csv", ["vehicle", "position [m]", "load [kN]"],
                     library_rows(lib, with_vehicles=True))
    table = tb.Train.from_table(path)
    L, mass, f1, E = 20.0, 15e3, 5.0, 3.45e10
    EI = (f1 * 2 * L**2 / math.pi) ** 2 * mass
    section = tb.Section(E=E, nu=0.2, A=mass / 2500.0, Iy=EI / E, Iz=20 * EI / E, J=EI / E, rho=2500.0,
                         polar_inertia=2500.0 * 21 * EI / E)
    bridge = tb.Bridge.girder([L], 16, section)  # undamped: the comparison needs no damping
    v = 250 / 3.6
    a = moving_force_history(bridge, lib, v, approach=0.0, tail=0.2)
    b = moving_force_history(bridge, table, v, approach=0.0, tail=0.2)
    for name in ("deck_displacement", "deck_acceleration"):
        peak = float(np.max(np.abs(a[name].values)))
        assert peak > 0
        np.testing.assert_allclose(b[name].values, a[name].values, rtol=0, atol=1e-9 * peak)


def test_units_tonnes_newtons_millimetres_and_tabs(tmp_path):
    """t = an axle mass times g = 9.81 m/s² (docs/conventions.md); positions in mm; tab separated."""
    path = write_csv(tmp_path / "t.txt", ["x [mm]", "P [t]", "axle"], [[0, 17, 1], [3000, 17.5, 2]], sep="\t")
    t = read_axle_table(path)
    np.testing.assert_allclose(t.positions, [0.0, 3.0], rtol=1e-15)
    np.testing.assert_allclose(t.loads, [17e3 * 9.81, 17.5e3 * 9.81], rtol=1e-15)
    path = write_csv(tmp_path / "n.csv", ["position in m", "force/N"], [[1.5, 1.0e5]])
    train = tb.Train.from_table(path)
    assert train.axle_positions.tolist() == [1.5] and train.axle_loads.tolist() == [1.0e5]
    assert train.positions.tolist() == [1.5]  # the first axle stands 1.5 m behind the front


def test_excel_sheet_round_trip(tmp_path):
    """An .xlsx sheet (openpyxl, the excel extra) with a title row and numbers as numbers."""
    openpyxl = pytest.importorskip("openpyxl")
    lib = tb.Train.from_library("hslm_a1")
    book = openpyxl.Workbook()
    sheet = book.active
    sheet.title = "axles"
    sheet.append(["HSLM-A1 from EN 1991-2"])
    sheet.append(["Axle", "Position [m]", "Load [kN]"])
    for k, (x, p) in enumerate(zip(lib.axle_positions, lib.axle_loads), start=1):
        sheet.append([k, float(x), float(p) / 1e3])
    other = book.create_sheet("notes")
    other.append(["nothing here"])
    path = tmp_path / "hslm.xlsx"
    book.save(path)
    train = tb.Train.from_table(path)
    np.testing.assert_array_equal(train.axle_positions, lib.axle_positions)
    np.testing.assert_allclose(train.axle_loads, lib.axle_loads, rtol=1e-15)
    with pytest.raises(InputError, match=r"hslm.xlsx: row 1: the header has no axle position|no header row"):
        tb.Train.from_table(path, sheet="notes")
    with pytest.raises(InputError, match="no sheet 'axels'"):
        tb.Train.from_table(path, sheet="axels")


# ---------------------------------------------------------------------------------------------
# bad rows: file, row (from 1) and column named
# ---------------------------------------------------------------------------------------------
BAD_CSV = [
    # (body, message) — the header is row 1
    ("position [m],load [kN]\n0,170\nthree,170\n", r"row 3, column 1 \(position \[m\]\): 'three' is not a number"),
    ("position [m],load [kN]\n0,170\n3,heavy\n", r"row 3, column 2 \(load \[kN\]\): 'heavy' is not a number"),
    ("position [m],load [kN]\n0,170\n3,-170\n", r"row 3, column 2 \(load \[kN\]\): negative axle load -170"),
    ("position [m],load [kN]\n0,170\n3,0\n", r"row 3, column 2 \(load \[kN\]\): zero axle load"),
    ("position [m],load [kN]\n-1,170\n", r"row 2, column 1 \(position \[m\]\): negative position -1"),
    ("position [m],load [kN]\n0,170\n5,170\n3,170\n", r"row 4, column 1 \(position \[m\]\): position 3 is not after"),
    ("position [m],load [kN]\n0,170\n3,170\n3,170\n", r"row 4, column 1 \(position \[m\]\): duplicate position 3 "
                                                      r"\(the same as row 3\)"),
    ("position [m],load [kN]\n0,170\n3,\n", r"row 3, column 2 \(load \[kN\]\): empty cell"),
    ("position [m],load [kN]\n0,nan\n", r"row 2, column 2 \(load \[kN\]\): 'nan' is not a number"),
    ("", r"the train table is empty"),
    ("\n# only a comment\n\n", r"the train table is empty"),
    ("position [m],load [kN]\n", r"no axle rows under the header \(row 1\)"),
    ("0,170\n3,170\n", r"row 1: an axle row before any header"),
    ("position [m],load\n0,170\n", r"row 1, column 2 \(load\): the load column has no unit"),
    ("position [m],load [lbf]\n0,170\n", r"row 1, column 2 \(load \[lbf\]\): unknown load unit 'lbf'"),
    ("position [ft],load [kN]\n0,170\n", r"row 1, column 1 \(position \[ft\]\): unknown length unit 'ft'"),
    ("position [m],load [kN],speed\n0,170,3\n", r"row 1, column 3 \(speed\): unknown column 'speed'"),
    ("position [m],load [kN],x [m]\n0,170,3\n", r"row 1, column 3 \(x \[m\]\): a second position column"),
    ("title\nsomething else\n", r"no header row naming the axle position and the axle load"),
    ("vehicle,position [m],load [kN]\n1,0,170\n2,3,170\n1,6,170\n",
     r"row 4, column 1 \(vehicle\): vehicle '1' again after another vehicle \(its first axle is on row 2\)"),
    ("vehicle,position [m],load [kN]\n1,0,170\n,3,170\n", r"row 3, column 1 \(vehicle\): empty cell"),
    ("position [m],load [kN]\n0,170\n3,1,700\n", r"row 3, column 3: '700' under no header"),
]


@pytest.mark.parametrize("body, message", BAD_CSV)
def test_every_bad_row_names_file_row_and_column(tmp_path, body, message):
    path = tmp_path / "axles.csv"
    path.write_text(body, encoding="utf-8")
    with pytest.raises(InputError, match=message) as err:
        tb.Train.from_table(path)
    assert str(path) in str(err.value)


def test_excel_bad_row_names_the_column_letter(tmp_path):
    openpyxl = pytest.importorskip("openpyxl")
    book = openpyxl.Workbook()
    sheet = book.active
    sheet.append(["position [m]", "load [kN]"])
    sheet.append([0.0, 170.0])
    sheet.append([3.0, "170 kN"])
    path = tmp_path / "bad.xlsx"
    book.save(path)
    with pytest.raises(InputError, match=r"bad.xlsx: row 3, column B \(load \[kN\]\): '170 kN' is not a number"):
        tb.Train.from_table(path)


def test_missing_file_and_a_file_that_is_not_a_workbook(tmp_path):
    with pytest.raises(InputError, match="does not exist"):
        tb.Train.from_table(tmp_path / "none.csv")
    fake = tmp_path / "fake.xlsx"
    fake.write_text("position [m],load [kN]\n0,170\n")
    with pytest.raises(InputError, match="fake.xlsx: not a readable Excel workbook"):
        tb.Train.from_table(fake)
    with pytest.raises(InputError, match="'sheet' is only for Excel"):
        tb.Train.from_table(write_csv(tmp_path / "a.csv", ["x [m]", "P [kN]"], [[0, 1]]), sheet="axles")
