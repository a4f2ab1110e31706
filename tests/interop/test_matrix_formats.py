"""Matrix formats of other FE programs (trainbridge.interop): readers, writers, bad input.

References (docs/external-bridges.md, "Matrix formats", lists them with the layouts):
- Matrix Market: Boisvert, Pozo, Remington, "The Matrix Market Exchange Formats: Initial Design",
  NIST IR 5935 (1996); the independent writer is scipy.io.mmwrite.
- Harwell-Boeing: Duff, Grimes, Lewis, "User's Guide for the Harwell-Boeing Sparse Matrix
  Collection (Release I)", CERFACS TR/PA/92/86 (1992), section 2 (header cards, RSA = lower
  triangle by columns); the independent RUA writer is scipy.io.hb_write.
- ANSYS mapping file: Mechanical APDL Command Reference, HBMAT (equation, node, DOF label).
- Abaqus: Abaqus Analysis User's Guide, "Generating structural matrices"; Keywords Reference,
  *MATRIX OUTPUT (node-DOF form: row node, row dof, column node, column dof, value; lower triangle).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import scipy.io
import scipy.sparse as sparse

import trainbridge as tb
from trainbridge.errors import InputError
from trainbridge.interop import (FORMATS, MatrixSet, bridge_matrix_set, export_bridge, load_bridge, read_matrices,
                                 write_matrices)
from tolerances import ROUND_OFF

# Round trips are exact: every writer prints 17 significant digits (Matrix Market the shortest
# round-trip form), which identify an IEEE 754 double uniquely (IEEE 754-2008, 5.12.2), and the
# readers only mirror one triangle. The bound asserted is therefore below one unit in the last
# place of each entry (2.2e-16 relative); any rounding in a writer would show as >= 1 ulp.
ROUND_TRIP_RTOL = 2.0e-16

# The known 4 x 4 symmetric positive definite matrix of the hand-made files.
A4 = np.array([[4.0, -1.0, 0.0, 0.5],
               [-1.0, 4.0, -1.0, 0.0],
               [0.0, -1.0, 4.0, -1.0],
               [0.5, 0.0, -1.0, 3.0]])
DOFS4 = np.array([[101, 0], [101, 2], [102, 2], [102, 4]])  # ux, uz of node 101; uz, ry of node 102


def box_girder() -> tb.Bridge:
    """3 x 32 m box girders (trainbridge.samples, the bridge of examples/scenarios/box_girder_ice3.toml),
    16 elements per span, 2 % in every mode up to the cut-off."""
    return tb.samples.box_girder_3x32(16, damping=0.02)


@pytest.fixture(scope="module")
def girder():
    return box_girder()


def _assert_same_matrix(actual, expected, what):
    actual, expected = sparse.csr_matrix(actual), sparse.csr_matrix(expected)
    assert actual.shape == expected.shape, what
    difference = abs(actual - expected)
    bound = ROUND_TRIP_RTOL * abs(expected)
    assert (difference > bound).nnz == 0, f"{what}: max difference {difference.max()}"


# ------------------------------------------------------------------------ round trips
@pytest.mark.parametrize("format", FORMATS)
def test_round_trip_of_the_box_girder(girder, tmp_path, format):
    """Our own 3 x 32 m box girder exported and read back: K, M, C identical (17 significant digits,
    see ROUND_TRIP_RTOL), the DOF map, the nodes and the track line unchanged; and the DOF map is
    the model's own (6 node + component -> free DOF, docs/conventions.md)."""
    target = tmp_path / ("bridge.nc" if format == "netcdf" else "bridge")
    export_bridge(girder, target, format)
    back = read_matrices(target)
    for role, matrix in (("K", girder.stiffness_matrix()), ("M", girder.mass_matrix()),
                         ("C", girder.damping_matrix())):
        _assert_same_matrix(getattr(back, role), matrix, f"{format} {role}")
    free = np.asarray(girder.model.dof_map)
    np.testing.assert_array_equal(free[6 * back.dofs[:, 0] + back.dofs[:, 1]], np.arange(girder.n_dofs))
    np.testing.assert_array_equal(back.coordinates, girder.node_coordinates)
    assert back.track_lines == tuple(girder.track_lines)


# ------------------------------------------------------------- independent writers
def _spd(n: int, seed: int) -> sparse.csr_matrix:
    rng = np.random.default_rng(seed)
    a = sparse.random(n, n, density=0.3, random_state=rng)
    return sparse.csr_matrix(a + a.T + sparse.identity(n) * n)


@pytest.mark.parametrize("symmetry", ["symmetric", "general"])
def test_matrix_market_against_scipy_mmwrite(tmp_path, symmetry):
    """Files written by scipy.io.mmwrite (NIST IR 5935 layout) read back to the matrices written,
    with the DOF map of a CSV that uses every accepted DOF spelling."""
    k, m = _spd(6, 1), _spd(6, 2)
    scipy.io.mmwrite(tmp_path / "K.mtx", k, symmetry=symmetry)
    scipy.io.mmwrite(tmp_path / "M.mtx", m, symmetry=symmetry)
    (tmp_path / "map.csv").write_text("equation,node,dof\n1,5,ux\n2,5,2\n3,5,UZ\n4,5,ROTX\n6,6,rz\n5,6,ry\n")
    back = read_matrices({"K": tmp_path / "K.mtx", "M": tmp_path / "M.mtx"}, dof_map=tmp_path / "map.csv")
    # mmwrite prints the shortest round-trip form (scipy docs), so the values come back exactly
    _assert_same_matrix(back.K, k, "K")
    _assert_same_matrix(back.M, m, "M")
    np.testing.assert_array_equal(back.dofs, [[5, 0], [5, 1], [5, 2], [5, 3], [6, 4], [6, 5]])
    assert back.C is None


def _rsa_file(type_code: str = "RSA", values: list[str] | None = None, drop_last: int = 0) -> str:
    """The lower triangle of A4 in the Harwell-Boeing layout, typed from the specification
    (Duff, Grimes & Lewis 1992, section 2): cards 1-4 with their fixed columns, then the column
    pointers (10I4), row indices (8I3) and values (3D20.12, Fortran D exponents)."""
    values = values or ["  0.400000000000D+01 -0.100000000000D+01  0.500000000000D+00",
                        "  0.400000000000D+01 -0.100000000000D+01  0.400000000000D+01",
                        " -0.100000000000D+01  0.300000000000D+01"]
    lines = ["4x4 SPD test matrix".ljust(72) + "SPD4".ljust(8),
             f"{5:14d}{1:14d}{1:14d}{3:14d}{0:14d}",
             f"{type_code:<3}{'':11}{4:14d}{4:14d}{8:14d}{0:14d}",
             f"{'(10I4)':<16}{'(8I3)':<16}{'(3D20.12)':<20}{'':<20}",
             "   1   4   6   8   9",
             "  1  2  4  2  3  3  4  4"] + values
    return "\n".join(lines[:len(lines) - drop_last]) + "\n"


MAPPING4 = " Matrix Eqn   Node   DOF\n          1      101    UX\n          2      101    UZ\n" \
           "          3      102    UZ\n          4      102  ROTY\n"


def test_harwell_boeing_hand_made_rsa(tmp_path):
    """A hand-made RSA file (lower triangle, D exponents) and an ANSYS mapping file give A4 and its DOFs."""
    (tmp_path / "K.rsa").write_text(_rsa_file())
    (tmp_path / "M.rsa").write_text(_rsa_file())
    (tmp_path / "K.mapping").write_text(MAPPING4)
    back = read_matrices(tmp_path)
    np.testing.assert_array_equal(back.K.toarray(), A4)  # 12 decimals typed exactly: equal
    np.testing.assert_array_equal(back.dofs, DOFS4)


def test_harwell_boeing_scale_factor_without_exponents(tmp_path):
    """Fortran input rule (ISO/IEC 1539-1:2010, 10.8.5 "P editing"): with a scale factor kP a field
    without an exponent is divided by 10**k, one with an exponent is not. The values of A4 typed
    ten times too large in (1P,3F20.10), one of them with an exponent, read back as A4."""
    values = ["       40.0000000000      -10.0000000000        5.0000000000",
              "       40.0000000000      -10.0000000000      0.40000000E+01",
              "      -10.0000000000       30.0000000000"]
    text = _rsa_file(values=values).replace("(3D20.12)".ljust(20), "(1P,3F20.10)".ljust(20))
    (tmp_path / "K.rsa").write_text(text)
    (tmp_path / "M.rsa").write_text(_rsa_file())
    (tmp_path / "K.mapping").write_text(MAPPING4)
    # 40.0 / 10 and the like are exact in binary to within one rounding: 1 ulp
    np.testing.assert_allclose(read_matrices(tmp_path).K.toarray(), A4, rtol=2.3e-16, atol=0)


def test_harwell_boeing_rua_from_scipy_hb_write(tmp_path):
    """An RUA file of scipy.io.hb_write (an independent writer of the same specification) reads back
    to its matrix; hb_write prints E-format values with enough digits for 1e-15 relative."""
    k, m = _spd(5, 3), _spd(5, 4)
    scipy.io.hb_write(tmp_path / "K.rua", sparse.csc_matrix(k))
    scipy.io.hb_write(tmp_path / "M.rua", sparse.csc_matrix(m))
    (tmp_path / "K.mapping").write_text("\n".join(f"{e + 1} 3 {d}" for e, d in
                                                  enumerate(["UX", "UY", "UZ", "ROTX", "ROTY"])) + "\n")
    back = read_matrices(tmp_path, format="harwell_boeing")
    # hb_write's ExpFormat keeps 16 significant digits (scipy _fortran_format_parser): <= 1e-15 relative
    np.testing.assert_allclose(back.K.toarray(), k.toarray(), rtol=1e-15, atol=0)
    np.testing.assert_allclose(back.M.toarray(), m.toarray(), rtol=1e-15, atol=0)


ABAQUS4 = """** typed in the test: lower triangle, node-DOF form
7, 2, 7, 2, 4.0
7, 3, 7, 2, -1.0
9, 3, 7, 2, 0.5
7, 3, 7, 3, 4.
9, 2, 7, 3, -1.0
9, 2, 9, 2, 4.0E+00
9, 3, 9, 2, -1.0
9, 3, 9, 3, 3.0
"""


@pytest.mark.parametrize("variant", ["lower", "other_triangle_order", "full"])
def test_abaqus_typed_file(tmp_path, variant):
    """An Abaqus node-DOF file typed here gives A4 over the equations (7, uy), (7, uz), (9, uy),
    (9, uz) (sorted by node, then DOF); a triangle in another equation order, or the full matrix,
    give the same."""
    text = ABAQUS4
    if variant == "other_triangle_order":
        text = text.replace("9, 3, 7, 2, 0.5", "7, 2, 9, 3, 0.5")
    elif variant == "full":
        text += "7, 2, 7, 3, -1.0\n7, 2, 9, 3, 0.5\n7, 3, 9, 2, -1.0\n9, 2, 9, 3, -1.0\n"
    (tmp_path / "job_STIF1.mtx").write_text(text)
    (tmp_path / "job_MASS1.mtx").write_text(ABAQUS4)
    back = read_matrices(tmp_path)
    np.testing.assert_array_equal(back.K.toarray(), A4)
    np.testing.assert_array_equal(back.M.toarray(), A4)
    np.testing.assert_array_equal(back.dofs, [[7, 1], [7, 2], [9, 1], [9, 2]])


def test_own_csv_typed_full_matrix(tmp_path):
    """Our own CSV layout typed by hand with the full matrix (both triangles) gives A4."""
    rows, cols = np.nonzero(A4)
    (tmp_path / "K.csv").write_text("row,col,value\n" + "".join(f"{r + 1},{c + 1},{A4[r, c]}\n"
                                                                for r, c in zip(rows, cols)))
    (tmp_path / "M.csv").write_text("row,col,value\n1,1,2.0\n2,2,2.0\n3,3,2.0\n4,4,1.0\n")
    (tmp_path / "dofs.csv").write_text("equation,node,dof\n1,101,ux\n2,101,uz\n3,102,uz\n4,102,ry\n")
    back = read_matrices(tmp_path)
    np.testing.assert_array_equal(back.K.toarray(), A4)
    np.testing.assert_array_equal(back.M.diagonal(), [2.0, 2.0, 2.0, 1.0])
    np.testing.assert_array_equal(back.dofs, DOFS4)


# --------------------------------------------------------------------- end to end
def _first_of_each_kind(bridge, n=12):
    modes = bridge.modes(n)
    return {kind: modes.frequencies[modes.kinds.index(kind)] for kind in ("vertical", "lateral", "torsional")}


@pytest.mark.parametrize("format", ["harwell_boeing", "netcdf"])
def test_imported_girder_has_the_original_frequencies(girder, tmp_path, format):
    """The box girder exported and imported back by Bridge.from_matrices has the original's first
    vertical, lateral and torsional frequencies (second method: the own FE model)."""
    target = tmp_path / ("g.nc" if format == "netcdf" else "g")
    export_bridge(girder, target, format)
    imported = load_bridge(target)
    original, back = _first_of_each_kind(girder), _first_of_each_kind(imported)
    for kind in original:
        # the matrices are identical, so only the eigensolver's convergence (1e-10 relative in
        # Spectra's default) separates the two
        assert back[kind] == pytest.approx(original[kind], rel=1e-9), kind


def test_relabelled_and_permuted_equations(girder, tmp_path):
    """The girder's equations written in a shuffled order with the other program's node labels
    (1000 + our number), as an FE program numbers them: the imported bridge still has the
    original's frequencies, and exporting it again gives the labels and matrices back."""
    original = bridge_matrix_set(girder)
    order = np.random.default_rng(10).permutation(original.n_equations)
    labels = original.node_labels + 1000
    shuffled = MatrixSet(K=original.K[order][:, order], M=original.M[order][:, order],
                         C=original.C[order][:, order], dofs=original.dofs[order] + [1000, 0],
                         node_labels=labels, coordinates=original.coordinates,
                         track_lines=[replace(line, nodes=tuple(n + 1000 for n in line.nodes))
                                      for line in original.track_lines], source="shuffled")
    write_matrices(shuffled, tmp_path / "shuffled", "matrix_market")
    imported = load_bridge(tmp_path / "shuffled")
    expected, back = _first_of_each_kind(girder), _first_of_each_kind(imported)
    for kind in expected:
        # the permutation changes only the elimination order: round-off of the eigensolver
        assert back[kind] == pytest.approx(expected[kind], rel=1e-9), kind
    again = bridge_matrix_set(imported)
    assert set(map(tuple, again.dofs)) == set(map(tuple, shuffled.dofs))
    assert again.track_lines[0].nodes == shuffled.track_lines[0].nodes


def test_load_bridge_refuses_what_it_cannot_use(girder, tmp_path):
    export_bridge(girder, tmp_path / "g", "csv")
    with pytest.raises(InputError, match=r"hold a damping matrix C; damping=0.02 would replace it"):
        load_bridge(tmp_path / "g", damping=0.02)
    (tmp_path / "g" / "nodes.csv").unlink()
    with pytest.raises(InputError, match=r"no nodes; give nodes="):
        load_bridge(tmp_path / "g")


def test_isi_on_the_imported_girder_reproduces_the_original(girder, tmp_path):
    """An ISI run of two ICE3 cars (examples/isi_box_girder.py set-up, 1.6 ms steps) on the imported
    girder gives the original's deck deflection and wheel forces to 1e-9 of the peaks."""
    export_bridge(girder, tmp_path / "g", "matrix_market")
    imported = load_bridge(tmp_path / "g")
    full = tb.Train.from_library("ice3_8car")
    train = tb.Train(list(full.vehicles[:2]), full.positions[:2])
    track = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=500.0, dx=0.25,
                                band=(2.0, 80.0), seed=2013, x_start=-200.0)
    runs = [tb.simulate(bridge, train, 300 / 3.6, track=track, dt=1.6e-3, approach=30.0, tail=0.2,
                        record_nodes=[8, 25, 42]) for bridge in (girder, imported)]
    original, back = runs
    # identical matrices and identical loads: the two runs differ only by the order of floating
    # point operations in the factorisation (round-off, ~1e-13 of the peaks)
    w0 = np.abs(original.node_displacement[:, :, 2]).max()
    np.testing.assert_allclose(back.node_displacement[:, :, 2], original.node_displacement[:, :, 2],
                               rtol=0, atol=1e-9 * w0)
    p0 = np.abs(original.forces).max()
    np.testing.assert_allclose(back.forces, original.forces, rtol=0, atol=1e-9 * p0)


# ---------------------------------------------------------------------- bad input
def _valid_mm(directory, n=4):
    scipy.io.mmwrite(directory / "K.mtx", sparse.coo_matrix(A4[:n, :n]), symmetry="symmetric")
    scipy.io.mmwrite(directory / "M.mtx", sparse.coo_matrix(A4[:n, :n]), symmetry="symmetric")
    (directory / "dofs.csv").write_text("equation,node,dof\n1,101,ux\n2,101,uz\n3,102,uz\n4,102,ry\n")


def _mtx(directory, name, body, header="%%MatrixMarket matrix coordinate real general"):
    (directory / name).write_text(header + "\n" + body)


def _expect(match, reader, path_fragment):
    with pytest.raises(InputError, match=match) as info:
        reader()
    assert path_fragment in str(info.value), str(info.value)
    return str(info.value)


def test_missing_file(tmp_path):
    _expect("no such file", lambda: read_matrices({"K": tmp_path / "K.mtx", "M": tmp_path / "M.mtx"}), "K.mtx")
    _expect("no such file", lambda: read_matrices(tmp_path / "nothing.nc"), "nothing.nc")


def test_mass_of_other_size_than_stiffness(tmp_path):
    _valid_mm(tmp_path)
    scipy.io.mmwrite(tmp_path / "M.mtx", sparse.coo_matrix(A4[:3, :3]), symmetry="symmetric")
    _expect(r"M has 3 equations but K .* has 4", lambda: read_matrices(tmp_path), "M.mtx")


@pytest.mark.parametrize("rows, match", [
    ("1,101,ux\n2,101,uz\n3,102,uz\n", r"DOF map has 3 equations but K .* has 4"),
    ("1,101,ux\n2,101,uz\n2,102,uz\n3,102,ry\n", r"line 4: equation 2 repeats line 3 \(equation 4 is missing\)"),
    ("1,101,ux\n2,101,uz\n3,102,uz\n5,102,ry\n", r"line 5: equation 5 out of range 1..4 .*equation 4 is missing"),
    ("1,101,ux\n2,101,uz\n3,102,uz\n4,102,warp\n", r"line 5: unknown DOF 'warp'"),
    ("1,101,ux\n2,101,uz\n3,102,uz\n4,101,1\n", r"node 101 ux is equation 1 and again equation 4"),
    ("1,101,ux\n2,101,uz\n3,10x,uz\n4,102,ry\n", r"line 4: node '10x' is not an integer"),
])
def test_bad_dof_map(tmp_path, rows, match):
    _valid_mm(tmp_path)
    (tmp_path / "dofs.csv").write_text("equation,node,dof\n" + rows)
    _expect(match, lambda: read_matrices(tmp_path), str(tmp_path))


def test_bad_ansys_mapping(tmp_path):
    (tmp_path / "K.rsa").write_text(_rsa_file())
    (tmp_path / "M.rsa").write_text(_rsa_file())
    (tmp_path / "K.mapping").write_text(MAPPING4.replace("ROTY", "TEMP"))
    _expect(r"line 5: unknown DOF 'TEMP'", lambda: read_matrices(tmp_path), "K.mapping")
    (tmp_path / "K.mapping").write_text(MAPPING4.replace("          3      102    UZ\n", ""))
    _expect(r"line 4: equation 4 out of range 1..3 .*\(equation 3 is missing\)", lambda: read_matrices(tmp_path),
            "K.mapping")
    (tmp_path / "K.mapping").write_text(MAPPING4.replace("          4      102  ROTY\n", ""))
    _expect(r"DOF map has 3 equations but K .* has 4", lambda: read_matrices(tmp_path), "K.mapping")


@pytest.mark.parametrize("body, header, match", [
    ("4 4 1\n1 1 abc\n", None, r"line 3: '1 1 abc'; expected 'row column value'"),
    ("4 4 2\n1 1 1.0\n", None, r"1 entries after the size line, which says 2"),
    ("4 4 1\n1 1 8.8E\x003\n", None, r"line 3: '1 1 8.8E\\x003'; expected"),  # scipy crashes on a NUL
    ("4 4 1\n1 1 8.8Ea3\n", None, r"line 3: '1 1 8.8Ea3'"),  # scipy reads 8.8
    ("4 4 1\n5 1 1.0\n", None, r"entry \(5, 1\) is outside the 4 x 4 matrix"),
    ("4 4 1\n1 1 1.0 2.0\n", "%%MatrixMarket matrix coordinate complex general", r"line 1: the matrix is complex"),
    ("4 4 1\n1 1\n", "%%MatrixMarket matrix coordinate pattern general", r"pattern-only"),
    ("4 4 1\n1 2 1.0\n", None, r"not symmetric: entry \(row 1, column 2\) = 1.0 but \(row 2, column 1\) = 0.0"),
    ("4 4 4\n1 1 1.0\n2 2 nan\n3 3 1.0\n4 4 1.0\n", None, r"entry \(row 2, column 2\) is nan"),
    ("4 4 1\n1 1 1.0\n", "%%MatrixMarket matrix coordinate real skew-symmetric", r"symmetry 'skew-symmetric'"),
])
def test_bad_matrix_market(tmp_path, body, header, match):
    _valid_mm(tmp_path)
    _mtx(tmp_path, "K.mtx", body, header or "%%MatrixMarket matrix coordinate real general")
    _expect(match, lambda: read_matrices(tmp_path), "K.mtx")


@pytest.mark.parametrize("change, match", [
    (dict(type_code="CSA"), r"line 3: matrix type 'CSA' \(complex\) is not supported"),
    (dict(type_code="PSA"), r"'PSA' \(pattern-only\) is not supported"),
    (dict(type_code="RSE"), r"'RSE' is not supported; expected one of RSA, RUA"),
    (dict(type_code="RZA"), r"'RZA' is not supported"),
    (dict(drop_last=1), r"the file ends at line 8, in the values \(lines 7..9 by the header\)"),
    (dict(values=["  0.400000000000D+01 -0.100000000000D+01  0.5000000000ab+00",
                  "  0.400000000000D+01 -0.100000000000D+01  0.400000000000D+01",
                  " -0.100000000000D+01  0.300000000000D+01"]), r"line 7: values field 3 '0.5000000000AB\+00'"),
    (dict(values=["  0.400000000000D+01 -0.100000000000D+01                 NaN",
                  "  0.400000000000D+01 -0.100000000000D+01  0.400000000000D+01",
                  " -0.100000000000D+01  0.300000000000D+01"]), r"value nan \(entry 3\)"),
    (dict(type_code="RUA"), r"RUA, stored unsymmetric\): not symmetric: entry \(row 1, column 2\) = 0.0 but "
                               r"\(row 2, column 1\) = -1.0"),
])
def test_bad_harwell_boeing(tmp_path, change, match):
    (tmp_path / "K.rsa").write_text(_rsa_file(**change))
    (tmp_path / "M.rsa").write_text(_rsa_file())
    (tmp_path / "K.mapping").write_text(MAPPING4)
    _expect(match, lambda: read_matrices(tmp_path), "K.rsa")


def test_harwell_boeing_rsa_with_an_entry_above_the_diagonal(tmp_path):
    text = _rsa_file().replace("  1  2  4  2  3  3  4  4", "  1  2  4  1  3  3  4  4")
    (tmp_path / "K.rsa").write_text(text)
    (tmp_path / "M.rsa").write_text(_rsa_file())
    (tmp_path / "K.mapping").write_text(MAPPING4)
    _expect(r"RSA entry 4 \(row 1, column 2\) lies above the diagonal", lambda: read_matrices(tmp_path), "K.rsa")


@pytest.mark.parametrize("old, new, match", [
    ("9, 3, 9, 3, 3.0\n", "9, 3, 9\n", r"line 9: 3 fields, expected 5 .*truncated"),
    ("9, 2, 9, 2, 4.0E+00", "9, 2, 9, 2, four", r"line 7: value 'four' is not a number"),
    ("9, 2, 9, 2, 4.0E+00", "9, 2, 9, 2, nan", r"line 7: value 'nan'; expected a finite number"),
    ("9, 2, 9, 2, 4.0E+00", "9, 7, 9, 7, 4.0", r"line 7: DOF 7; expected 1..6"),
    ("9, 2, 9, 2, 4.0E+00", "9, 2, 9, 2, 4.0\n9, 2, 9, 2, 1.0", r"line 8 .* repeats the entry of line 7"),
    ("9, 3, 9, 3, 3.0\n", "9, 3, 9, 3, 3.0\n7, 3, 7, 2, -1.0\n7, 2, 7, 3, -1.5\n",
     r"line 10 .*repeats the entry of line 3"),
])
def test_bad_abaqus(tmp_path, old, new, match):
    (tmp_path / "job_STIF1.mtx").write_text(ABAQUS4.replace(old, new))
    (tmp_path / "job_MASS1.mtx").write_text(ABAQUS4)
    _expect(match, lambda: read_matrices(tmp_path), "job_STIF1.mtx")


def test_abaqus_full_matrix_that_is_not_symmetric(tmp_path):
    full = ABAQUS4 + "7, 2, 7, 3, -1.5\n7, 2, 9, 3, 0.5\n7, 3, 9, 2, -1.0\n9, 2, 9, 3, -1.0\n"
    (tmp_path / "job_STIF1.mtx").write_text(full)
    (tmp_path / "job_MASS1.mtx").write_text(ABAQUS4 + "7, 2, 7, 3, -1.0\n")  # one pair in both orders only
    _expect(r"not symmetric: entry \(row 1, column 2\) = -1.5 but \(row 2, column 1\) = -1.0",
            lambda: read_matrices(tmp_path), "job_STIF1.mtx")
    (tmp_path / "job_STIF1.mtx").write_text(ABAQUS4)
    _expect(r"has no mirror entry", lambda: read_matrices(tmp_path), "job_MASS1.mtx")


@pytest.mark.parametrize("text, match", [
    ("row,col,value\n1,1,4.0\n2,2,4.0\n3,3,4.0\n4,4\n", r"line 5: fewer than 3 fields .*truncated"),
    ("row,col,value\n1,1,4.0\n2,2,x\n3,3,4.0\n4,4,3.0\n", r"line 3: value 'x' is not a number"),
    ("row,col,value\n1,1,4.0\n2,2,nan\n3,3,4.0\n4,4,3.0\n", r"line 3 \(row 2, column 2\): value nan"),
    ("row,col,value\n1,1,4.0\n2,2,4.0\n3,3,4.0\n5,5,3.0\n", r"line 5: row 5 out of range; the DOF map has 4"),
    ("row,col,value\n1,1,4.0\n2,1,1.0\n1,2,1.5\n3,3,1.0\n4,4,1.0\n", r"not symmetric: entry \(row 1, column 2\)"),
])
def test_bad_own_csv(tmp_path, text, match):
    (tmp_path / "K.csv").write_text(text)
    (tmp_path / "M.csv").write_text("row,col,value\n1,1,2.0\n2,2,2.0\n3,3,2.0\n4,4,1.0\n")
    (tmp_path / "dofs.csv").write_text("equation,node,dof\n1,101,ux\n2,101,uz\n3,102,uz\n4,102,ry\n")
    _expect(match, lambda: read_matrices(tmp_path), "K.csv")


def test_bad_nodes_and_track_lines(tmp_path):
    _valid_mm(tmp_path)
    (tmp_path / "nodes.csv").write_text("node,x,y,z\n101,0,0,0\n102,nan,0,0\n")
    _expect(r"line 3: x is nan", lambda: read_matrices(tmp_path), "nodes.csv")
    (tmp_path / "nodes.csv").write_text("node,x,y,z\n101,0,0,0\n")
    _expect(r"names node 102, which is not among the 1 nodes", lambda: read_matrices(tmp_path), str(tmp_path))
    (tmp_path / "nodes.csv").write_text("node,x,y,z\n101,0,0,0\n102,1,0,0\n")
    (tmp_path / "track_lines.csv").write_text("name,nodes,interpolation\nt,101 102,cubic\n")
    _expect(r"line 2: interpolation 'cubic'", lambda: read_matrices(tmp_path), "track_lines.csv")


def test_bad_netcdf(girder, tmp_path):
    path = export_bridge(girder, tmp_path / "g.nc", "netcdf")["netcdf"]
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    _expect(r"not a readable NetCDF4/HDF5 file", lambda: read_matrices(path), "g.nc")


def test_undetectable_and_unknown_format(tmp_path):
    (tmp_path / "K.txt").write_text("hello\n")
    (tmp_path / "M.txt").write_text("hello\n")
    _expect(r"cannot tell the matrix format", lambda: read_matrices([tmp_path / "K.txt", tmp_path / "M.txt"]), "K.txt")
    with pytest.raises(InputError, match=r"format 'nastran': expected one of"):
        read_matrices(tmp_path, format="nastran")


def test_matrix_set_checks_its_own_sizes():
    with pytest.raises(InputError, match=r"the DOF map has 3 equations but the matrices have 4"):
        MatrixSet(K=A4, M=A4, dofs=DOFS4[:3])
    with pytest.raises(InputError, match=r"complex matrix"):
        MatrixSet(K=A4 * 1j, M=A4, dofs=DOFS4)
    with pytest.raises(InputError, match=r"entry \(row 1, column 1\) is inf"):
        MatrixSet(K=A4, M=np.where(A4 == 4.0, math.inf, A4), dofs=DOFS4)


def test_writers_take_a_matrix_set_only(tmp_path, girder):
    with pytest.raises(InputError, match="expected a MatrixSet"):
        write_matrices(girder, tmp_path, "csv")
    assert bridge_matrix_set(girder).n_equations == girder.n_dofs


def test_matrices_in_n_mm_t_are_converted_to_si(girder, tmp_path):
    """Matrices and nodes written in N-mm-t (N, mm, tonne, s: a consistent system in which ANSYS and
    Abaqus models are often built) read back with units="N-mm-t" give the SI model: the girder
    converted by hand to N-mm-t (K on translation pairs in N/mm = 1e-3 N/m, mixed pairs in N,
    rotation pairs in N mm = 1e-3 N m; M in t, t mm, t mm^2; coordinates in mm) is imported with
    the original's matrices to round-off (the factors are powers of ten: a few ulp) and so its first
    vertical frequency is the simply supported closed form of the original (Euler-Bernoulli,
    f1 = pi / (2 L^2) sqrt(EI / mu), mu = rho A + ballast; 1e-4: the 16-element mesh error)."""
    from trainbridge.interop import UNIT_SYSTEMS, write_matrices

    si = bridge_matrix_set(girder)
    rotation = si.dofs[:, 1] >= 3
    to_force = sparse.diags(np.where(rotation, 1e3, 1.0))  # N m -> N mm; N -> N
    to_length = sparse.diags(np.where(rotation, 1.0, 1e-3))  # mm -> m on the displacement side
    mm = MatrixSet(K=to_force @ si.K @ to_length, M=to_force @ si.M @ to_length,
                   C=None if si.C is None else to_force @ si.C @ to_length, dofs=si.dofs, node_labels=si.node_labels,
                   coordinates=si.coordinates * 1e3, track_lines=si.track_lines, source="girder in N-mm-t")
    write_matrices(mm, tmp_path / "mm", "matrix_market")
    back = read_matrices(tmp_path / "mm", units="N-mm-t")
    for role in ("K", "M"):
        scale = abs(getattr(si, role)).max()
        assert abs(getattr(back, role) - getattr(si, role)).max() <= 1e-14 * scale, role
    np.testing.assert_allclose(back.coordinates, si.coordinates, rtol=0, atol=ROUND_OFF)
    imported = load_bridge(tmp_path / "mm", units="N-mm-t")
    mu = 2500.0 * 8.8889 + 12_000.0
    f1 = math.pi / (2 * 32.0**2) * math.sqrt(34.5e9 * 10.947 / mu)
    assert imported.frequencies(1)[0] == pytest.approx(f1, rel=1e-4)
    assert set(UNIT_SYSTEMS) >= {"SI", "N-mm-t", "kN-m-t"}
    with pytest.raises(InputError, match=r"mm: unit system 'N-cm-g' unknown; expected one of SI, N-mm-t"):
        read_matrices(tmp_path / "mm", units="N-cm-g")
