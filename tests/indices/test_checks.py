"""check_result on a small real run, its rows recomputed by hand from the same arrays."""

import copy
import json

import numpy as np
import pytest

from trainbridge import InputError
from trainbridge.indices import LIMIT_NAMES, check_result, deck_acceleration
from trainbridge.indices.checks import display_unit
from tolerances import ROUND_OFF


def hand_values(r):
    """The indices recomputed directly from the result's arrays with numpy (definitions of
    docs/verification.md §5c and EN 1990 A2), not through trainbridge.indices."""
    on = (r.wheelset_position >= 0.0) & (r.wheelset_position <= 24.0)  # bridge_info.spans [[0, 24]]
    f = r.forces
    q_over_p = np.abs(f[:, :, 2:4]) / f[:, :, 0:2]
    p_mean = 0.5 * (r.static_forces[:, 0] + r.static_forces[:, 1])
    unloading = (p_mean[None, :, None] - f[:, :, 0:2]) / p_mean[None, :, None]
    h = np.abs(f[:, :, 2] + f[:, :, 3])
    prud = 10e3 + (r.static_forces[:, 0] + r.static_forces[:, 1]) / 3
    vehicle_on = on.any(axis=1)  # one vehicle: all wheelsets are its own
    return {
        "derailment_factor": q_over_p[on].max(),
        "wheel_unloading": unloading[on].max(),
        "prudhomme_utilisation": (h / prud[None, :])[on].max(),
        "deck_deflection": (-r.node_displacement[:, :, 2]).max(),
        "car_body_vertical": np.abs(r.vehicles[0].floor_accelerations[vehicle_on, :, 1]).max(),
    }


def test_report_rows_by_hand_with_one_failing_and_one_passing_override(small_run):
    """Override the derailment-factor limit to half its hand-computed value (must FAIL with
    utilisation 2) and the wheel-unloading limit to twice its value (must PASS with utilisation
    0.5); the other EN rows against their hand values and EN limits (L/600 of the 24 m span,
    EN 14363 / Prud'homme α = 1, b_v 1.0 m/s², 3.5 m/s² ballasted, twist 1.5 mm above 200 km/h)."""
    hand = hand_values(small_run)
    rep = check_result(small_run, limits={"derailment_factor": 0.5 * hand["derailment_factor"],
                                          "wheel_unloading": 2.0 * hand["wheel_unloading"]})
    assert rep.code == "EN" and not rep.skipped
    names = [r.name for r in rep.rows]
    assert names == ["deck_acceleration", "deck_displacement", "deck_twist", "derailment_factor", "wheel_unloading",
                     "wheelset_lateral_force", "contact_loss", "car_body_acceleration_vertical"]
    q = rep["derailment_factor"]
    assert q.value == pytest.approx(hand["derailment_factor"], rel=ROUND_OFF)
    assert q.utilisation == pytest.approx(2.0, rel=ROUND_OFF) and not q.passed
    u = rep["wheel_unloading"]
    assert u.value == pytest.approx(hand["wheel_unloading"], rel=ROUND_OFF)
    assert u.utilisation == pytest.approx(0.5, rel=ROUND_OFF) and u.passed
    d = rep["deck_displacement"]
    assert (d.value, d.limit) == pytest.approx((hand["deck_deflection"], 24.0 / 600))
    assert rep["wheelset_lateral_force"].utilisation == pytest.approx(hand["prudhomme_utilisation"], rel=ROUND_OFF)
    assert rep["car_body_acceleration_vertical"].value == pytest.approx(hand["car_body_vertical"], rel=ROUND_OFF)
    assert rep["car_body_acceleration_vertical"].limit == 1.0
    assert rep["contact_loss"].value == pytest.approx(hand["wheel_unloading"], rel=ROUND_OFF)
    assert rep["contact_loss"].passed  # no wheel load reaches zero
    a = rep["deck_acceleration"]
    assert a.limit == 3.5 and a.value == pytest.approx(np.abs(deck_acceleration(small_run)).max(), rel=ROUND_OFF)
    assert rep["deck_twist"].limit == 1.5e-3
    assert not rep.passed
    for row in rep.rows:
        assert row.utilisation == pytest.approx(row.value / row.limit, rel=ROUND_OFF)
        assert row.passed == (row.value <= row.limit if row.name != "contact_loss" else row.value < row.limit)


def test_table_is_aligned_and_says_pass_or_fail(small_run):
    """Every row of the table has its value, limit and verdict in the header's columns."""
    hand = hand_values(small_run)
    rep = check_result(small_run, limits={"derailment_factor": 0.5 * hand["derailment_factor"]})
    lines = rep.table().splitlines()
    header = next(line for line in lines if line.startswith("check "))
    body = [line for line in lines if line.split()[0] in {r.name for r in rep.rows}]
    assert len(body) == len(rep.rows)
    col_result = header.index("result")
    col_limit_end = header.index("limit") + len("limit")
    for line, row in zip(body, rep.rows):
        assert line[col_result:col_result + 4] == ("PASS" if row.passed else "FAIL")
        unit, factor = display_unit(row.name, row.unit)  # deflection and twist shown in mm, SI in the rows
        assert line[:col_limit_end].rstrip().endswith(f"{row.limit * factor:.4g}")
        assert (unit == "mm") == (row.name in ("deck_displacement", "deck_twist"))
    assert lines[-1].startswith("overall: FAIL (8 checks, 1 failed")
    json.dumps(rep.as_dict())  # JSON-able


def test_metadata_selects_code_and_limits_and_arguments_override(small_run):
    """metadata["checks"] gives code TB10621, a limit and the line speed; arguments override."""
    r = copy.deepcopy(small_run)
    r.metadata["checks"] = {"code": "TB10621", "limits": {"car_body_acceleration_lateral": 0.05},
                            "line_speed": 150 / 3.6}
    rep = check_result(r)
    assert rep.code == "TB10621"
    assert rep["deck_acceleration"].limit == pytest.approx(0.35 * 9.81)
    assert rep["deck_displacement"].limit == pytest.approx(24.0 / 1600)
    assert rep["car_body_acceleration_lateral"].limit == 0.05
    assert {"sperling_vertical", "sperling_lateral"} <= {row.name for row in rep.rows}
    assert "deck_twist" not in {row.name for row in rep.rows}  # not documented for TB 10621
    rep_en = check_result(r, code="EN", limits={"car_body_acceleration_lateral": 0.5})
    assert rep_en.code == "EN" and rep_en["car_body_acceleration_lateral"].limit == 0.5
    # the line speed sets the twist class: 150 km/h -> 3.0 mm
    assert rep_en["deck_twist"].limit == 3.0e-3 and "line speed 150 km/h" in rep_en["deck_twist"].where


def test_unknown_limit_and_code_are_named(small_run):
    with pytest.raises(InputError) as err:
        check_result(small_run, limits={"deck_acceleraton": 3.0})
    assert "'deck_acceleraton'" in str(err.value) and "deck_acceleration" in str(err.value)
    for name in LIMIT_NAMES:
        assert name in str(err.value)
    with pytest.raises(InputError, match="unknown code 'UIC'"):
        check_result(small_run, code="UIC")
    with pytest.raises(InputError, match="positive number"):
        check_result(small_run, limits={"wheel_unloading": -1.0})


def test_missing_inputs_are_listed_and_fail_the_report(small_run):
    """Without floor points the car-body check cannot run: it is listed as not evaluated with the
    reason, and the report does not pass even if every evaluated row does."""
    r = copy.deepcopy(small_run)
    r.vehicles[0].floor_accelerations = None
    rep = check_result(r)
    assert "car_body_acceleration_vertical" in rep.skipped
    assert "floor" in rep.skipped["car_body_acceleration_vertical"]
    assert all(row.passed for row in rep.rows) and not rep.passed
    assert "NOT EVALUATED" in rep.table() and "INCOMPLETE" in rep.table()


def test_dynamic_amplification_check_when_a_limit_is_given(small_run):
    """The amplification has no code limit; given one (e.g. EN 1991-2 Φ2), it is checked against
    the hand ratio max(−uz dynamic)/max(−uz static) over the span's deck nodes."""
    rep = check_result(small_run, limits={"dynamic_amplification": 1.1264})
    row = rep["dynamic_amplification"]
    hand = (-small_run.node_displacement[:, :, 2]).max() / (-small_run.static_node_displacement[:, :, 2]).max()
    assert row.value == pytest.approx(hand, rel=ROUND_OFF)
    assert row.passed == (hand <= 1.1264)


def test_en14363_processing_option(small_run):
    """safety_processing='EN14363': the derailment row is the peak of the 20 Hz low-passed,
    2 m sliding-mean Y/Q (safety.derailment_factor with those options) and the row says so; the
    contact-loss row stays unfiltered."""
    from trainbridge.indices import derailment_factor
    raw = check_result(small_run)
    en = check_result(small_run, safety_processing="EN14363")
    expected = np.nanmax(derailment_factor(small_run, lowpass=20.0, sliding_mean_length=2.0))
    assert en["derailment_factor"].value == pytest.approx(expected, rel=ROUND_OFF)
    assert en["derailment_factor"].value != raw["derailment_factor"].value
    assert "EN 14363 processing" in en["derailment_factor"].standard
    assert en["contact_loss"].value == raw["contact_loss"].value
    with pytest.raises(InputError, match="safety_processing"):
        check_result(small_run, safety_processing="UIC518")
