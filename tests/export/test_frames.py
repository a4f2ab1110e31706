"""Tables as pandas DataFrames (trainbridge.tables, Result.history_frame, CheckReport.to_dataframe):
each column holds exactly the result's array it names (a conversion: the reference is the array
itself), with the unit the conventions give it (docs/conventions.md: SI, m s^-2 for accelerations),
one row per time step whatever the vehicles (a moving-force run has vehicles without DOFs, where
``Result.to_dataset().to_dataframe()`` gave 0 rows)."""

import math

import numpy as np
import pytest

from trainbridge.errors import InputError
from trainbridge.indices import check_result, peaks
from trainbridge.tables import FRAME_GROUPS, checks_frame, history_frame, peaks_frame


def test_history_frame_of_a_moving_force_run_has_one_row_per_time_step(moving_force_run):
    run = moving_force_run
    frame = run.history_frame()
    assert len(frame) == run.time.size and frame.index.name == "time [s]"
    np.testing.assert_array_equal(frame.index.to_numpy(), run.time)
    assert all(vh.dof_labels == [] for vh in run.vehicles)  # the empty dimension of the old 0-row frame
    for k, node in enumerate(run.record_nodes):
        np.testing.assert_array_equal(frame[f"node {node} uz displacement [m]"], run.node_displacement[:, k, 2])
        np.testing.assert_array_equal(frame[f"node {node} uz acceleration [m s^-2]"], run.node_acceleration[:, k, 2])
        np.testing.assert_array_equal(frame[f"node {node} ry displacement [rad]"], run.node_displacement[:, k, 4])
    w = run.n_wheelsets - 1
    np.testing.assert_array_equal(frame[f"wheelset {w + 1} P_left wheel-rail force [N]"], run.forces[:, w, 0])
    np.testing.assert_array_equal(frame[f"wheelset {w + 1} x position [m]"], run.wheelset_position[:, w])
    assert frame.attrs["units"]["wheelset 1 z_ddot deck motion [m s^-2]"] == "m s^-2"


def test_history_frame_holds_every_history_of_a_vehicle_run(vehicle_run):
    """Column count from the array shapes; the vehicles' DOF and floor histories by label."""
    run = vehicle_run
    frame = history_frame(run)
    k, w = len(run.record_nodes), run.n_wheelsets
    vehicle_columns = sum(3 * len(vh.dof_labels) + 2 * vh.floor_accelerations.shape[1] for vh in run.vehicles)
    assert frame.shape == (run.time.size, w + 3 * 6 * k + 4 * w + 2 * 9 * w + vehicle_columns)
    vh = run.vehicles[1]
    d = vh.dof_labels.index("car_body.Z")
    np.testing.assert_array_equal(frame["vehicle 2 car_body.Z DOF acceleration [m s^-2]"], vh.a[:, d])
    np.testing.assert_array_equal(frame["vehicle 2 vertical floor point 2 acceleration [m s^-2]"],
                                  vh.floor_accelerations[:, 1, 1])
    rotation = next(label for label in vh.dof_labels if label.endswith(".V"))
    assert f"vehicle 2 {rotation} DOF velocity [rad s^-1]" in frame.columns


def test_long_layout_one_row_per_step_and_channel(moving_force_run):
    run = moving_force_run
    wide = history_frame(run, "deck")
    long = history_frame(run, "deck", layout="long")
    assert len(long) == run.time.size * wide.shape[1]
    node = run.record_nodes[3]
    rows = long[(long["item"] == f"node {node}") & (long["component"] == "uz") & (long["quantity"] == "displacement")]
    np.testing.assert_array_equal(rows["time [s]"], run.time)
    np.testing.assert_array_equal(rows["value"], run.node_displacement[:, 3, 2])
    assert set(rows["unit"]) == {"m"}


def test_every_nth_step_and_bad_arguments(moving_force_run):
    frame = moving_force_run.history_frame("wheel_forces", every=7)
    np.testing.assert_array_equal(frame.index.to_numpy(), moving_force_run.time[::7])
    np.testing.assert_array_equal(frame["wheelset 1 P_right wheel-rail force [N]"], moving_force_run.forces[::7, 0, 1])
    for kwargs, words in (({"every": 0}, "every"), ({"layout": "tall"}, "layout"), ({"groups": "speed"}, "speed")):
        with pytest.raises(InputError, match=words):
            history_frame(moving_force_run, **kwargs)
    assert "load_effects" in FRAME_GROUPS


def test_checks_frame_is_the_report(moving_force_run):
    """One row per check with the report's numbers, then the not-applicable (vehicle indices of
    moving forces) and not-evaluated checks with their reasons."""
    report = check_result(moving_force_run)
    frame = report.to_dataframe()
    assert frame.attrs == {"code": report.code, "verdict": report.verdict}
    rows = frame.iloc[:len(report.rows)]
    for (_, row), check in zip(rows.iterrows(), report.rows):
        assert (row["check"], row["value"], row["limit"], row["utilisation"]) == \
            (check.name, check.value, check.limit, check.utilisation)
        assert row["result"] == ("PASS" if check.passed else "FAIL")
    rest = frame.iloc[len(report.rows):]
    assert dict(zip(rest["check"], rest["where"])) == {**report.not_applicable, **report.skipped}
    assert set(rest["result"]) <= {"N/A", "NOT EVALUATED"} and "derailment_factor" in report.not_applicable
    assert "m/s2" not in set(frame["unit"])  # the registry's m/s2 as the files spell it
    assert checks_frame(report).equals(frame)


def test_peaks_frame_is_every_index(moving_force_run):
    frame = peaks_frame(moving_force_run)
    values = peaks(moving_force_run)
    assert list(frame["index"]) == [n for n in values if not n.endswith("_limit")]
    for _, row in frame.iterrows():
        want = values[row["index"]]
        assert (math.isnan(want) and math.isnan(row["value"])) or row["value"] == want
    deck = frame.set_index("index").loc["deck_acceleration"]
    assert deck["unit"] == "m s^-2" and deck["time [s]"] >= 0 and math.isfinite(deck["x [m]"])


def test_history_frame_carries_the_load_effects(load_effect_run):
    effects = load_effect_run.load_effects
    frame = load_effect_run.history_frame("load_effects")
    assert frame.shape == (load_effect_run.time.size, 2 * len(effects.sections) * len(effects.components))
    label = effects.sections[0]["label"]
    np.testing.assert_array_equal(frame[f"{label} bending moment [N m]"], effects.values[:, 0, 0])
    np.testing.assert_array_equal(frame[f"{label} quasi-static shear force [N]"], effects.static_values[:, 0, 1])

