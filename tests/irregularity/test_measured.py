"""Measured profiles from CSV: units, layouts, validation, resampling and band-pass.

References: hand-made files with known closed-form content; the band-pass is checked on cosines
commensurate with the mirrored record, for which the ideal filter is exact.
"""

import numpy as np
import pytest

from trainbridge.errors import InputError, TrainbridgeWarning
from trainbridge import irregularity as ir


def write_csv(path, header, columns, comment="# synthetic test file\n"):
    rows = np.column_stack(columns)
    lines = [",".join(header)] + [",".join(f"{v:.17g}" for v in row) for row in rows]
    path.write_text(comment + "\n".join(lines) + "\n")
    return path


def rail_signals(x):
    """Smooth per-rail test content (m): z_left, z_right, y_left, y_right."""
    return (2e-3 * np.sin(2 * np.pi * x / 17), -1e-3 * np.cos(2 * np.pi * x / 23),
            1.5e-3 * np.sin(2 * np.pi * x / 31 + 1), 0.5e-3 * np.cos(2 * np.pi * x / 11))


def test_per_rail_file_in_mm(tmp_path):
    """Header units '[mm]' are converted to m (×1e-3); on the file's own grid the profile returns
    the file values exactly (interpolating spline at its knots; 1e-15 m round-off)."""
    x = np.arange(0, 200.25, 0.25)
    zl, zr, yl, yr = rail_signals(x)
    f = write_csv(tmp_path / "track.csv", ["x [m]", "z_left [mm]", "z_right [mm]", "y_left [mm]",
                                           "y_right [mm]"], [x, 1e3 * zl, 1e3 * zr, 1e3 * yl, 1e3 * yr])
    p = ir.read_measured_profile(f)
    assert p.dx == pytest.approx(0.25) and p.x_start == 0.0 and p.x_end == pytest.approx(200.0)
    rails = p.evaluate(x)
    for got, want in zip(rails.as_array(), (zl, zr, yl, yr)):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-15)
    comps = p.evaluate_components(x)
    np.testing.assert_allclose(comps.cross_level, zl - zr, rtol=0, atol=1e-15)  # conventions.md


def test_component_file_units_argument_and_km_positions(tmp_path):
    """Component layout with units given as arguments ('m', positions in km): the rails follow
    z_left = v + c/2 etc. (docs/conventions.md)."""
    x = np.arange(0, 100.5, 0.5)
    v, c, a, g = 1e-3 * np.sin(x / 7), 4e-4 * np.cos(x / 5), 1e-3 * np.cos(x / 9), 2e-4 * np.sin(x / 3)
    f = write_csv(tmp_path / "comp.csv", ["position", "vertical", "cross_level", "alignment", "gauge"],
                  [x / 1000, v, c, a, g])
    p = ir.read_measured_profile(f, units="m", position_units="km")
    assert p.x_end == pytest.approx(100.0)
    rails = p.evaluate(x[1:-1])
    np.testing.assert_allclose(rails.z_left, (v + c / 2)[1:-1], rtol=0, atol=1e-15)
    np.testing.assert_allclose(rails.y_right, (a - g / 2)[1:-1], rtol=0, atol=1e-15)


def test_column_mapping_and_zero_channels(tmp_path):
    """Custom column names via 'columns'; channels declared absent become zero."""
    x = np.arange(0, 50.25, 0.25)
    zl, zr, _, _ = rail_signals(x)
    f = write_csv(tmp_path / "vert.csv", ["chainage", "L", "R"], [x, 1e3 * zl, 1e3 * zr])
    p = ir.read_measured_profile(f, units="mm", columns={"z_left": "L", "z_right": "R"},
                                 zero_channels=("y_left", "y_right"))
    np.testing.assert_allclose(p.evaluate(x).z_right, zr, rtol=0, atol=1e-15)
    assert np.all(p.evaluate(x).y_left == 0.0)


def test_non_uniform_file_is_resampled(tmp_path):
    """Irregular positions (spacing 0.2–0.3 m) resampled onto dx = 0.1 m: the quintic spline error
    on a λ = 17 m sine is below (k h_max)^6 a (interpolation bound of test_profile) at the grid."""
    rng = np.random.default_rng(2)
    x = np.concatenate([[0.0], np.cumsum(rng.uniform(0.2, 0.3, 800))])
    zl, zr, yl, yr = rail_signals(x)
    f = write_csv(tmp_path / "irregular.csv", ["x", "z_left", "z_right", "y_left", "y_right"],
                  [x, zl, zr, yl, yr])
    p = ir.read_measured_profile(f, units="m", dx=0.1)
    grid = p.grid()
    np.testing.assert_allclose(np.diff(grid), 0.1, rtol=1e-9)
    inner = (grid > 10) & (grid < x[-1] - 10)
    k, a = 2 * np.pi / 17, 2e-3
    err = np.abs(p.evaluate(grid[inner]).z_left - a * np.sin(k * grid[inner]))
    assert err.max() < (k * 0.3) ** 6 * a


def test_bandpass_exact_on_commensurate_cosines(tmp_path):
    """On a record of length L, cosines cos(mπ(x−x0)/L) have an even extension that is smooth
    and 2L-periodic, so the ideal band-pass of bandpass() must keep those inside the band and
    remove those outside (and the mean) to round-off (1e-14 m: FFT of 2·10⁴ points and the spline solve,
    ~1e-12 of the 1e-2 m content). Band 2–50 m; kept: λ = 2L/m of 10 m and 40 m; removed: 0.8 m (short),
    125 m (long) and a constant."""
    dx, length = 0.1, 1000.0
    x = np.arange(0, length + dx / 2, dx)
    wave = lambda lam: np.cos(2 * np.pi * x / lam)  # λ = 2L/m with m = 2L/λ integer
    inside = 2e-3 * wave(10.0) + 1e-3 * wave(40.0)
    outside = 3e-3 * wave(125.0) + 5e-4 * wave(0.8) + 4e-3
    f = write_csv(tmp_path / "band.csv", ["x [m]", "vertical [m]", "cross_level [m]",
                                          "alignment [m]", "gauge [m]"],
                  [x, inside + outside, 0 * x, outside, 0 * x])
    p = ir.read_measured_profile(f, band=(2.0, 50.0))
    comps = p.evaluate_components(x)
    np.testing.assert_allclose(comps.vertical, inside, rtol=0, atol=1e-14)
    np.testing.assert_allclose(comps.alignment, 0.0, rtol=0, atol=1e-14)
    assert p.band == (2.0, 50.0)


def test_gap_in_positions_warns(tmp_path):
    """A gap of more than 1.5× the median spacing is reported (TrainbridgeWarning)."""
    x = np.concatenate([np.arange(0, 20, 0.25), np.arange(25, 45, 0.25)])
    f = write_csv(tmp_path / "gap.csv", ["x", "vertical [mm]", "cross_level [mm]", "alignment [mm]",
                                         "gauge [mm]"], [x] + [np.sin(x)] * 4)
    with pytest.warns(TrainbridgeWarning, match="gap of 5.25 m"):
        ir.read_measured_profile(f)


RAIL_HEADER = ["x [m]", "z_left [mm]", "z_right [mm]", "y_left [mm]", "y_right [mm]"]


def make_rows(n=20):
    x = np.arange(n) * 0.25
    return [x] + [np.sin(x + i) for i in range(4)]


def test_bad_files(tmp_path):
    """Missing columns, missing or wrong units, unsorted or duplicated positions, NaN, text, too
    few rows, a coarse file for the band, and a bad x_range: InputError naming the file and the
    column (or line / parameter) and what was expected."""
    cases = []
    cols = make_rows()
    cases.append(("missing.csv", RAIL_HEADER[:4], cols[:4], {}, ["missing.csv", "y_right", "missing"]))
    cases.append(("nox.csv", ["pos", *RAIL_HEADER[1:]], cols, {}, ["nox.csv", "position column"]))
    cases.append(("none.csv", ["x", "a", "b"], cols[:3], {}, ["none.csv", "no irregularity columns"]))
    cases.append(("nounit.csv", ["x", "z_left", "z_right", "y_left", "y_right"], cols, {},
                  ["nounit.csv", "z_left", "unit", "not given"]))
    cases.append(("inch.csv", ["x", "z_left [in]", "z_right [in]", "y_left [in]", "y_right [in]"],
                  cols, {}, ["inch.csv", "z_left", "unknown length unit 'in'"]))
    cases.append(("clash.csv", RAIL_HEADER, cols, {"units": "m"}, ["clash.csv", "'mm'", "units='m'"]))
    cases.append(("xunit.csv", ["x [ft]", *RAIL_HEADER[1:]], cols, {}, ["xunit.csv", "position unit 'ft'"]))
    unsorted = [c.copy() for c in cols]
    unsorted[0][[5, 6]] = unsorted[0][[6, 5]]
    cases.append(("unsorted.csv", RAIL_HEADER, unsorted, {}, ["unsorted.csv", "not increasing", "line 9"]))
    dup = [c.copy() for c in cols]
    dup[0][7] = dup[0][6]
    cases.append(("dup.csv", RAIL_HEADER, dup, {}, ["dup.csv", "duplicated position 1.5", "lines 9 and 10"]))
    nan = [c.copy() for c in cols]
    nan[3][4] = np.nan
    cases.append(("nan.csv", RAIL_HEADER, nan, {}, ["nan.csv", "line 7", "y_left", "NaN"]))
    short = [c[:5] for c in cols]
    cases.append(("short.csv", RAIL_HEADER, short, {}, ["short.csv", "at least 8"]))
    cases.append(("coarse.csv", RAIL_HEADER, cols, {"band": (0.4, 50.0)},
                  ["coarse.csv", "spacing", "shortest wavelength 0.4"]))
    cases.append(("range.csv", RAIL_HEADER, cols, {"x_range": (-1.0, 3.0)}, ["x_range", "range.csv"]))
    big = [cols[0]] + [1e3 * c for c in cols[1:]]  # mm-sized numbers declared as m
    cases.append(("wrongunit.csv", ["x", "z_left", "z_right", "y_left", "y_right"], big,
                  {"units": "m"}, ["wrongunit.csv", "z_left", "implausible", "check the unit"]))
    km = [cols[0] / 1000] + cols[1:]  # positions in km declared as m
    cases.append(("km.csv", RAIL_HEADER, km, {}, ["km.csv", "spacing", "position_units"]))
    cases.append(("key.csv", RAIL_HEADER, cols, {"columns": {"zl": "z_left"}}, ["columns", "zl"]))
    for name, header, columns, kwargs, words in cases:
        f = write_csv(tmp_path / name, header, columns)
        with pytest.raises(InputError) as info:
            ir.read_measured_profile(f, **kwargs)
        for w in words:
            assert w in str(info.value), (name, w, str(info.value))


def test_text_value_and_missing_file(tmp_path):
    """A non-numeric cell names file, line and column; a missing file names the path."""
    f = tmp_path / "text.csv"
    rows = "\n".join(f"{i * 0.25},1,2,3,{'abc' if i == 3 else 4}" for i in range(10))
    f.write_text(",".join(RAIL_HEADER) + "\n" + rows + "\n")
    with pytest.raises(InputError, match=r"text.csv, line 5, column 'y_right \[mm\]': 'abc'"):
        ir.read_measured_profile(f)
    with pytest.raises(InputError, match="nothere.csv"):
        ir.read_measured_profile(tmp_path / "nothere.csv")


def test_bandpass_bad_band():
    with pytest.raises(InputError, match="band"):
        ir.bandpass(np.zeros(10), 0.25, (50.0, 2.0))


def test_shipped_example_file():
    """The shipped example file reads in the per-rail format (mm in the header) and holds the
    sample its header names: regenerating it with that seed reproduces the values to the file's
    rounding (1e-6 mm, i.e. 5e-10 m). A data-integrity check of the shipped file."""
    p = ir.read_measured_profile(ir.EXAMPLE_PROFILE_CSV)
    assert p.x_start == 0.0 and p.x_end == pytest.approx(200.0) and p.dx == pytest.approx(0.25)
    ref = ir.generate_profile("german_low", 200.0, 0.25, (1.0, 80.0), seed=2026)
    x = p.grid()
    np.testing.assert_allclose(p.evaluate(x).as_array(), ref.evaluate(x).as_array(), rtol=0,
                               atol=5e-10 + 1e-15)


def test_named_band_d1():
    """EN 13848-1 band D1 = 3–25 m by name: same result as the explicit pair, and a cosine of
    λ = 2L/m = 40 m (outside D1, commensurate with the record) is removed exactly."""
    dx, length = 0.25, 400.0
    x = np.arange(0, length + dx / 2, dx)
    signal_in, signal_out = 1e-3 * np.cos(2 * np.pi * x / 10), 2e-3 * np.cos(2 * np.pi * x / 40)
    by_name = ir.bandpass(signal_in + signal_out, dx, "D1")
    np.testing.assert_array_equal(by_name, ir.bandpass(signal_in + signal_out, dx, (3.0, 25.0)))
    np.testing.assert_allclose(by_name, signal_in, rtol=0, atol=1e-15)
    with pytest.raises(InputError, match="unknown wavelength band 'D4'"):
        ir.bandpass(signal_in, dx, "D4")
