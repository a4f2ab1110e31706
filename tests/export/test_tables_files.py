"""CSV and Excel export (trainbridge export --format csv|xlsx): the files read back by pandas give
the result's arrays (CSV exactly: 17 significant digits give every float64 back to the bit; the
workbook to 1 ulp: openpyxl writes Excel's shortest text), headers carry the units, and bad input is
exit 2 naming the file."""

import numpy as np
import pandas as pd
import pytest

from trainbridge.cli import main
from trainbridge.export import export
from trainbridge.results import read_dataset


@pytest.mark.slow  # 96 s in the full suite on the loaded 2-core machine (load ~7)
def test_csv_round_trip_of_a_results_file(tmp_path, moving_force_file, moving_force_run):
    run = moving_force_run
    written = export(moving_force_file, "csv", tmp_path / "out")
    assert sorted(p.name for p in written) == ["checks.csv", "histories.csv", "peaks.csv"]
    back = pd.read_csv(tmp_path / "out" / "histories.csv", float_precision="round_trip")
    assert len(back) == run.time.size and back.columns[0] == "time [s]"
    np.testing.assert_array_equal(back["time [s]"], run.time)
    for k, node in enumerate(run.record_nodes):
        np.testing.assert_array_equal(back[f"node {node} uz displacement [m]"], run.node_displacement[:, k, 2])
        np.testing.assert_array_equal(back[f"node {node} uz acceleration [m s^-2]"], run.node_acceleration[:, k, 2])
    np.testing.assert_array_equal(back["wheelset 3 P_left wheel-rail force [N]"], run.forces[:, 2, 0])
    checks = pd.read_csv(tmp_path / "out" / "checks.csv", float_precision="round_trip")
    assert {"check", "value", "limit", "unit", "utilisation", "result"} <= set(checks.columns)
    peaks = pd.read_csv(tmp_path / "out" / "peaks.csv", float_precision="round_trip")
    assert "deck_acceleration" in set(peaks["index"])


@pytest.mark.slow  # 524 s in the full suite on the loaded 2-core machine (load ~7)
def test_xlsx_round_trip_one_sheet_per_table(tmp_path, moving_force_file, moving_force_run):
    run = moving_force_run
    (path,) = export(moving_force_file, "xlsx", tmp_path / "girder.xlsx", every=4)
    sheets = pd.read_excel(path, sheet_name=None)
    assert list(sheets) == ["histories", "peaks", "checks"]
    back = sheets["histories"]
    # openpyxl writes a number as text with Excel's precision (0.039599999999999996 -> 0.0396): the
    # same float64 to 1 ulp, so rtol 1e-15 (5 ulp) bounds it and catches any lost digit
    np.testing.assert_allclose(back["time [s]"], run.time[::4], rtol=1e-15, atol=0)
    k = len(run.record_nodes) // 2
    np.testing.assert_allclose(back[f"node {run.record_nodes[k]} uz displacement [m]"],
                               run.node_displacement[::4, k, 2], rtol=1e-15, atol=0)
    assert back.shape == (len(run.time[::4]), len(run.history_frame().columns) + 1)


@pytest.mark.slow  # 17 s in the full suite on the loaded 2-core machine (load ~7)
def test_sweep_tables(tmp_path, sweep_directory):
    envelope = read_dataset(sweep_directory / "envelope.nc")
    written = export(sweep_directory, "csv", tmp_path / "sweep", what=["envelope", "checks"])
    assert sorted(p.name for p in written) == ["checks.csv", "envelope.csv"]
    back = pd.read_csv(tmp_path / "sweep" / "envelope.csv", float_precision="round_trip")
    np.testing.assert_array_equal(back["speed [m s^-1]"], envelope["speed"].values)
    np.testing.assert_array_equal(back["deck_acceleration [m s^-2]"], envelope["deck_acceleration"].values)
    (book,) = export(sweep_directory, "xlsx", tmp_path / "sweep.xlsx")
    sheets = pd.read_excel(book, sheet_name=None)
    assert list(sheets) == ["envelope", "peaks", "checks"]
    dataset = read_dataset(sweep_directory / "sweep.nc")
    n_cases = dataset.sizes["train"] * dataset.sizes["speed"] * dataset.sizes["sample"]
    assert len(sheets["peaks"]) == n_cases * len(set(sheets["peaks"]["index"]))


def test_cli_export_and_its_input_errors(tmp_path, moving_force_file, capsys):
    assert main(["export", str(moving_force_file), "--format", "csv", "-o", str(tmp_path / "cli"),
                 "--what", "peaks"]) == 0
    assert (tmp_path / "cli" / "peaks.csv").is_file() and not (tmp_path / "cli" / "histories.csv").exists()
    bad = tmp_path / "bad.nc"
    bad.write_bytes(b"not a results file at all")
    cases = [([str(bad), "--format", "csv"], str(bad)),
             ([str(tmp_path / "missing.nc"), "--format", "xlsx"], "missing.nc"),
             ([str(moving_force_file), "--format", "csv", "--what", "envelope"], "envelope"),
             ([str(moving_force_file), "--format", "csv", "--every", "0"], "every"),
             ([str(moving_force_file), "--format", "xlsx", "-o", str(tmp_path / "book.csv")], ".xlsx")]
    for args, words in cases:
        capsys.readouterr()
        assert main(["export"] + args) == 2, args
        assert words in capsys.readouterr().err, args
    with pytest.raises(SystemExit) as stop:
        main(["export", str(moving_force_file), "--format", "pdf"])
    assert stop.value.code == 2
