"""What a person reads: numbering from 1 (docs/conventions.md "Numbering"), not applicable is not a
pass, results made through the Python API checked as fully as a scenario's, messages that name
what the user can set, the 100-column table, limits with units."""

from __future__ import annotations

import math

import numpy as np
import pytest

import trainbridge as tb
from trainbridge import InputError
from trainbridge.indices import check_result, peaks, sweep_envelope, thresholds
from trainbridge.indices.checks import TABLE_WIDTH
from trainbridge.results import Result, VehicleHistory
from trainbridge.sweep.check import check_envelope
from tolerances import ROUND_OFF



# ------------------------------------------------------------------------------ numbering
def test_wheelsets_and_vehicles_count_from_one(synthetic):
    """Three wheelsets of two vehicles; the derailment-factor peak put by hand on the first
    wheelset, then on the last: the messages name "wheelset 1 (vehicle 1)" and "wheelset 3
    (vehicle 2)" (the arrays stay 0-based: wheelset index 0 and 2)."""
    r = synthetic(n_wheelsets=3, spacing=1.0, spans=((-100.0, 100.0),))
    r.wheelset_vehicle = np.array([0, 0, 1])
    r.forces[50, 0, 2] = 0.5 * r.forces[50, 0, 0]  # Y/Q = 0.5 on wheelset index 0, left wheel
    row = check_result(r)["derailment_factor"]
    assert row.value == pytest.approx(0.5) and row.where.startswith("wheelset 1 (vehicle 1) left wheel")
    r.forces[60, 2, 3] = 0.7 * r.forces[60, 2, 1]  # Y/Q = 0.7 on wheelset index 2, right wheel
    row = check_result(r)["derailment_factor"]
    assert row.value == pytest.approx(0.7) and row.where.startswith("wheelset 3 (vehicle 2) right wheel")


@pytest.fixture(scope="module")
def two_span_run():
    """One ICE3 trailer over 2 x 12 m simply supported spans through trainbridge.simulate (the
    Python API, no scenario), deck nodes recorded on the **second** span only, two floor points."""
    section = tb.Section(E=3.45e10, nu=0.2, A=4.0, Iy=3.0, Iz=30.0, J=6.0, rho=2500.0, polar_inertia=82500.0)
    bridge = tb.Bridge.girder([12.0, 12.0], elements_per_span=6, section=section, damping=0.02)
    train = tb.Train([tb.Vehicle.from_library("ice3_trailer")])
    profile = tb.generate_profile("german_low", 200.0, 0.1, band=(2.0, 80.0), seed=5, x_start=-80.0)
    second_span = list(range(7, 14))  # girder nodes numbered span by span, 7 per span
    # dt: 10 steps per period of the deck acceleration's cut-off (f3 = 317 Hz of a 12 m span), else not evaluated
    return tb.simulate(bridge, train, 200 / 3.6, track=profile, dt=0.3e-3, approach=10.0, tail=0.2,
                       record_nodes=second_span, floor_points=[[0.0, 0.0], [8.0, 1.0]])


def test_span_numbers_count_from_one(two_span_run):
    """Deck nodes on the second span only: its deflection row names "span 2" (L = 12 m), the
    span from 12 to 24 m — the second span in the bridge's own order."""
    row = check_result(two_span_run)["deck_displacement"]
    assert row.where.startswith("span 2 (L=12 m, limit L/600)")
    assert two_span_run.metadata["bridge_info"]["spans"] == [[0.0, 12.0], [12.0, 24.0]]


# ------------------------------------------------------------------------ Python API results
def test_a_simulate_result_is_checked_as_fully_as_a_scenario_result(two_span_run, tmp_path):
    """simulate + save + load: every EN check is evaluated (the deck description travels with the
    result), and the safety indices are taken on the bridge (x in [0, 24] m), not over the
    approach."""
    path = tmp_path / "run.npz"
    two_span_run.save(path)
    rep = check_result(Result.load(path))
    # the load-effect check needs sections, which this run did not ask for: not applicable
    assert rep.skipped == {} and set(rep.not_applicable) == {"dynamic_factor"}
    assert len(rep.rows) == 8
    for name in ("derailment_factor", "wheel_unloading", "wheelset_lateral_force", "contact_loss"):
        x = float(rep[name].where.split("x=")[1].split(" m")[0])
        assert 0.0 <= x <= 24.0, (name, rep[name].where)


def test_missing_inputs_name_the_scenario_key_and_the_python_argument(synthetic):
    """No floor points and no deck description: the reasons name `[output] floor_points` and
    `floor_points=` (the car body), and how to get the deck described — no internal key names."""
    r = synthetic(spans=None)
    r.vehicles = [VehicleHistory("car", ["car_body.Y", "car_body.Z"])]
    rep = check_result(r)
    car = rep.skipped["car_body_acceleration_vertical"]
    assert "[output] floor_points" in car and "floor_points=" in car
    for reason in rep.skipped.values():
        assert "bridge_info." not in reason and "record_node_x" not in reason, reason


# ------------------------------------------------------------------------- not applicable
def _planar(synthetic):
    r = synthetic(n_wheelsets=2, spans=((-100.0, 100.0),))
    r.vehicles = [VehicleHistory("pioneer_motor", ["car_body.Z", "car_body.V"])]
    return r


def test_planar_vehicles_report_lateral_indices_as_not_applicable(synthetic):
    """A vertical-plane vehicle (no lateral DOF, no lateral force): derailment factor and wheelset
    lateral force are not applicable in the check (no row, no PASS; the table says N/A) and NaN in
    the peaks and the envelope (attr status), never 0; the vertical wheel unloading is checked."""
    r = _planar(synthetic)
    rep = check_result(r)
    assert {"derailment_factor", "wheelset_lateral_force"} <= set(rep.not_applicable)
    assert "derailment_factor" not in {row.name for row in rep.rows}
    assert "wheel_unloading" in {row.name for row in rep.rows}
    lines = {line.split()[0]: line for line in rep.table().splitlines() if line.strip()}
    assert lines["derailment_factor"].rstrip().endswith("N/A")
    p = peaks(r)
    assert math.isnan(p["derailment_factor"]) and math.isnan(p["wheelset_lateral_force"])
    assert p["wheel_unloading"] == 0.0
    env = sweep_envelope([r])
    assert env["derailment_factor"].attrs["status"] == "not applicable"
    sweep = check_envelope(env)
    assert set(sweep.not_applicable) == set(rep.not_applicable) & set(sweep.not_applicable)
    assert "derailment_factor" in sweep.not_applicable and "derailment_factor" not in {x.name for x in sweep.rows}


def test_a_lateral_model_with_no_lateral_force_still_passes(synthetic):
    """A vehicle with lateral DOFs on a smooth straight track: a lateral force of 0 is a result
    (PASS), not a missing model."""
    r = synthetic(n_wheelsets=2, spans=((-100.0, 100.0),))
    r.vehicles = [VehicleHistory("ice3_trailer", ["car_body.Y", "car_body.Z"])]
    rep = check_result(r)
    assert rep["derailment_factor"].value == 0.0 and rep["derailment_factor"].passed
    assert "derailment_factor" not in rep.not_applicable


# --------------------------------------------------------------------------- table, limits
def test_the_table_fits_100_columns_and_shows_deflections_in_mm(two_span_run):
    """Every line of the table is at most 100 characters; the deflection row reads in mm while the
    report keeps SI (m) for the API and JSON."""
    rep = check_result(two_span_run)
    text = rep.table()
    assert TABLE_WIDTH == 100 and max(len(line) for line in text.splitlines()) <= 100
    row = rep["deck_displacement"]
    line = next(line for line in text.splitlines() if line.startswith("deck_displacement"))
    assert f"{row.value * 1e3:.4g}" in line and " mm " in line and row.unit == "m"
    assert rep.as_dict()["rows"][1]["unit"] == "m"


def test_limits_accept_units_like_the_scenario():
    """"3.5m/s2", "1.5 mm", "600" (a ratio) parse to SI; a wrong dimension or an unknown name is an
    InputError naming the limit."""
    t = thresholds("EN", {"deck_acceleration": "3.5m/s2", "deck_twist": "1.5 mm", "deck_deflection_ratio": "600"})
    assert (t["deck_acceleration"], t["deck_twist"], t["deck_deflection_ratio"]) == (3.5, 1.5e-3, 600.0)
    given = thresholds("EN", {"deck_acceleration": "350 cm/s^2"})
    assert given["deck_acceleration"] == pytest.approx(3.5, rel=ROUND_OFF)
    with pytest.raises(InputError, match="deck_acceleration.*acceleration"):
        thresholds("EN", {"deck_acceleration": "3.5 mm"})
    with pytest.raises(InputError, match="unknown limit 'deck_deflection'"):
        thresholds("EN", {"deck_deflection": 600})


def test_the_limit_option_takes_units():
    """`--limit NAME=VALUE` (trainbridge check) through the same parser: units as the scenario
    takes them, a bare number in SI, and a one-line InputError naming the option."""
    from trainbridge.indices.registry import parse_limit_option

    assert parse_limit_option("deck_acceleration=3.5m/s2") == ("deck_acceleration", 3.5)
    assert parse_limit_option("deck_twist=1.5mm") == ("deck_twist", pytest.approx(1.5e-3, rel=ROUND_OFF))
    assert parse_limit_option("prudhomme_alpha=0.85") == ("prudhomme_alpha", 0.85)
    for bad in ("deck_acceleration", "deck_acceleration=", "deck_acceleration=3.5mm", "nope=1"):
        with pytest.raises(InputError, match=f"--limit '{bad}'"):
            parse_limit_option(bad)


def test_a_vehicle_without_car_body_has_no_car_body_check(synthetic):
    """A sprung mass (the Biggs vehicle: one DOF ``mass_1.Z``): the car-body checks are not
    applicable (it has no car body, so no floor points can be given), not NOT EVALUATED asking for
    floor points; with the lateral indices N/A as well, the wheel unloading and contact loss decide."""
    r = synthetic(n_wheelsets=1, spans=((-100.0, 100.0),))
    r.vehicles = [VehicleHistory("biggs_sprung_mass", ["mass_1.Z"])]
    rep = check_result(r)
    assert "car_body_acceleration_vertical" in rep.not_applicable
    assert set(rep.skipped) == {"deck_acceleration", "deck_displacement", "deck_twist"}  # the synthetic has no deck
    assert "no vehicle model has a car body" in rep.not_applicable["car_body_acceleration_vertical"]
    assert {row.name for row in rep.rows} == {"wheel_unloading", "contact_loss"}
