"""Every number shown is the number checked: the check of one case and the check of a sweep agree
row by row (names, values, limits, verdicts), and both agree with values recomputed by hand from
the results file's arrays.

The references are the definitions, evaluated here with numpy on the stored histories: the peak
downward deflection −u_z per span against L/600 (EN 1990 A2.4.4.2.3), the wheelset lateral force
|H_left + H_right| against Prud'homme's 10 kN + P0/3 of *that* wheelset (EN 14363 (ΣY)lim, α = 1),
and the unloading (P̄ − P)/P̄ with P̄ the axle's mean static wheel load (EN 14363 ΔQ/Q0).
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

from trainbridge.cli import main
from trainbridge.indices import check_result, sweep_envelope
from trainbridge.indices.registry import INDICES
from trainbridge.results import Result
from trainbridge.sweep.check import check_envelope
from tolerances import ROUND_OFF

#: Two unequal spans (so the deflection limit L/600 differs per span), a motor car and a trailer
#: (so the Prud'homme limit differs per wheelset), a German low-disturbance track sample, floor
#: points: every EN row of the case check is evaluated.
SCENARIO = """
name = "agree"
description = "two unequal spans, motor car + trailer, German low track"

[bridge]
name = "2 spans"
spans = ["16 m", "12 m"]
elements_per_span = 8
track_type = "ballasted"
track_eccentricity = "1.0 m"
damping = 0.02

[bridge.section]
E = "34.5 GPa"
nu = 0.2
A = "4.0 m^2"
Iy = "3.0 m^4"
Iz = "30.0 m^4"
J = "6.0 m^4"
rho = "2500 kg/m^3"
polar_inertia = 82500.0
added_mass = "6 t/m"
added_polar_inertia = 20000.0

[train]
formation = ["ice3_motor", "ice3_trailer"]

[track]
spectrum = "german"
class = "low"
band = ["2 m", "80 m"]
seed = 7
dx = "0.25 m"

[analysis]
speeds_kmh = [250]
approach = "20 m"
tail = "0.2 s"

[analysis.time_step]
max_dt = "0.25 ms"           # the deck-acceleration check needs 10 steps per period of its 250 Hz cut-off (<= 0.4 ms)

[output]
record_nodes = [2, 4, 6, 13, 15]
floor_points = [[8.0, 0.0], [0.0, 1.0]]
format = "netcdf"

[checks]
code = "EN"
"""

EN_ROWS = ["deck_acceleration", "deck_displacement", "deck_twist", "derailment_factor", "wheel_unloading",
           "wheelset_lateral_force", "contact_loss", "car_body_acceleration_vertical"]


def _json(capsys, argv) -> tuple[int, dict]:
    code = main(argv)
    return code, json.loads(capsys.readouterr().out)


@pytest.fixture(scope="module")
def case_and_sweep(tmp_path_factory):
    directory = tmp_path_factory.mktemp("agree")
    scenario = directory / "agree.toml"
    scenario.write_text(SCENARIO)
    assert main(["run", str(scenario), "-o", str(directory / "case.nc"), "-q"]) == 0
    assert main(["sweep", str(scenario), "-o", str(directory / "sweep"), "--workers", "1", "-q"]) in (0, 1)
    return directory


def test_case_check_and_sweep_check_agree_row_by_row(case_and_sweep, capsys):
    """`trainbridge check case.nc` and `trainbridge check <sweep dir>` of the one-speed sweep of the
    same scenario: the same rows in the same order, the same values and limits (to the last bit:
    one evaluation, stored as a float64), the same verdicts and the same exit code."""
    code_case, case = _json(capsys, ["check", str(case_and_sweep / "case.nc"), "--json"])
    code_sweep, sweep = _json(capsys, ["check", str(case_and_sweep / "sweep"), "--json"])
    assert [r["name"] for r in case["rows"]] == EN_ROWS
    assert [r["name"] for r in sweep["rows"]] == EN_ROWS
    for a, b in zip(case["rows"], sweep["rows"]):
        for key in ("name", "quantity", "unit", "value", "limit", "utilisation", "passed", "standard"):
            assert a[key] == b[key], (a["name"], key)
    assert case["skipped"] == sweep["skipped"] == {}
    assert (code_case, case["passed"]) == (code_sweep, sweep["passed"])


def test_the_agreed_rows_are_the_definitions(case_and_sweep):
    """The case check's rows against the definitions evaluated by hand on the results file."""
    r = Result.load(case_and_sweep / "case.nc")
    rep = check_result(r)
    info = r.metadata["bridge_info"]
    spans = info["spans"]
    assert [round(b - a, 9) for a, b in spans] == [16.0, 12.0]
    # deflection: per span, the largest utilisation w / (L/600) decides; value and limit are that span's
    node_span = np.asarray(info["record_node_span"])
    w = -r.node_displacement[:, :, 2]
    per_span = [(w[:, node_span == s].max(), (spans[s][1] - spans[s][0]) / 600.0) for s in (0, 1)]
    value, limit = max(per_span, key=lambda p: p[0] / p[1])
    row = rep["deck_displacement"]
    assert (row.value, row.limit) == pytest.approx((value, limit), rel=ROUND_OFF)
    with pytest.warns(DeprecationWarning, match="now called 'deck_displacement'"):
        assert rep["deck_deflection"] is rep["deck_displacement"]  # the former name still finds the row
    # Prud'homme: utilisation |H| / (10 kN + P0/3) per wheelset decides; that wheelset's limit is shown
    x = r.wheelset_position
    on = (x >= spans[0][0]) & (x <= spans[-1][1])
    h = np.abs(r.forces[:, :, 2] + r.forces[:, :, 3])
    prud = 10e3 + (r.static_forces[:, 0] + r.static_forces[:, 1]) / 3.0
    util = np.where(on, h / prud[None, :], -np.inf)
    k, ws = np.unravel_index(int(np.argmax(util)), util.shape)
    row = rep["wheelset_lateral_force"]
    assert (row.value, row.limit) == pytest.approx((h[k, ws], prud[ws]), rel=ROUND_OFF)
    assert len(set(np.round(prud, 6))) == 2  # motor car and trailer: two limits, the governing one shown
    assert f"wheelset {ws + 1} (vehicle {int(r.wheelset_vehicle[ws]) + 1})" in row.where  # counted from 1
    # contact loss: the largest unfiltered (P_mean - P) / P_mean on the bridge, lost at 1
    mean = 0.5 * (r.static_forces[:, 0] + r.static_forces[:, 1])
    unloading = np.where(on[:, :, None], (mean[None, :, None] - r.forces[:, :, 0:2]) / mean[None, :, None], -np.inf)
    assert rep["contact_loss"].value == pytest.approx(unloading.max(), rel=ROUND_OFF)
    assert rep["contact_loss"].limit == 1.0


def test_sweep_check_takes_each_case_with_its_own_limit(small_sweep):
    """Three speeds (200, 250, 300 km/h) without a line speed: the twist limit is each run's own
    speed class (3.0 mm at 200 km/h, 1.5 mm above; EN 1990 A2.4.4.2.2), so the sweep row is the
    case of the largest utilisation with that case's limit — the row the check of that case gives,
    for every index."""
    runs = [copy.deepcopy(r) for r in small_sweep]
    env = sweep_envelope(runs)
    np.testing.assert_allclose(env["deck_twist_limit"].values, [3.0e-3, 1.5e-3, 1.5e-3], rtol=0)
    sweep = check_envelope(env)
    cases = [check_result(r) for r in runs]
    assert [row.name for row in sweep.rows] == [row.name for row in cases[0].rows]
    for row in sweep.rows:
        governing = max((c[row.name] for c in cases), key=lambda c: c.utilisation)
        assert (row.value, row.limit, row.passed) == (governing.value, governing.limit, governing.passed), row.name


def test_every_registered_index_has_one_name_unit_and_standard():
    """The registry is the one table: unique names (aliases included), an SI unit, a standard
    text for every code that checks it, and limit names unique."""
    names = [i.name for i in INDICES] + [a for i in INDICES for a in i.aliases]
    assert len(names) == len(set(names))
    limit_names = [i.limit_name for i in INDICES if i.limit_name]
    assert len(limit_names) == len(set(limit_names))
    for idx in INDICES:
        assert idx.unit in ("m", "m/s2", "N", "-")
        for code in idx.defaults:
            assert idx.standard(code), (idx.name, code)


def test_conventions_list_every_index_and_the_numbering():
    """docs/conventions.md states the numbering from 1 and lists every index of the registry."""
    text = (Path(__file__).resolve().parents[2] / "docs" / "conventions.md").read_text()
    assert "## Numbering for people" in text and '"span 1" is the first span' in text
    table = text.split("## Indices, limits and checks", 1)[1]
    for idx in INDICES:
        assert f"`{idx.name}`" in table, idx.name


def test_an_envelope_written_before_the_registry_still_checks(small_sweep):
    """An old envelope: contact_loss as the 0/1 flag with limit 0 and no per-case limits; no loss
    (flag 0) passes, a loss (flag 1) fails — not every row a FAIL because 0 < 0 is false."""
    env = sweep_envelope([copy.deepcopy(r) for r in small_sweep])
    env = env.drop_vars([v for v in env.data_vars if str(v).endswith("_limit")])
    env["contact_loss"] = env["contact_loss"] * 0.0
    env["contact_loss"].attrs.update(limit=0.0, checked=1, unit="-")
    assert check_envelope(env)["contact_loss"].passed
    env["contact_loss"].values[1] = 1.0
    row = check_envelope(env)["contact_loss"]
    assert not row.passed and row.value == 1.0


def test_peak_places_are_where_the_checked_value_is(case_and_sweep):
    """indices.sweep.peak_places gives the check's value with its place and time: for the lateral
    force, the abscissa and time of the governing wheelset's sample, read here from the arrays."""
    from trainbridge.indices.sweep import peak_places

    r = Result.load(case_and_sweep / "case.nc")
    places = peak_places(r)
    rep = check_result(r)
    for row in rep.rows:
        assert places[row.name][0] == row.value, row.name
    value, x, t = places["wheelset_lateral_force"]
    k = int(np.argmin(np.abs(r.time - t)))
    w = int(rep["wheelset_lateral_force"].where.split()[1]) - 1  # "wheelset N (vehicle M)", N from 1
    assert (x, t) == (r.wheelset_position[k, w], r.time[k])
    assert abs(r.forces[k, w, 2] + r.forces[k, w, 3]) == pytest.approx(value, rel=ROUND_OFF)


def test_a_sweep_over_trains_is_checked_at_the_largest_utilisation(tmp_path):
    """Two trains of different axle loads at one speed: train A has the larger lateral force
    (20 kN against a Prud'homme limit of 80 kN: 0.25), train B the smaller one nearer its own
    limit (18 kN of 50 kN: 0.36). The combined envelope keeps the larger value (A's); the check
    of the sweep reports B's row, the one closest to its limit, naming the train."""
    import xarray as xr

    from trainbridge.results import write_dataset_atomic
    from trainbridge.sweep.check import check_sweep
    from trainbridge.sweep.envelope import combine_envelopes

    def envelope(train, value, limit):
        attrs = {"limit": limit, "unit": "N", "standard": "Prud'homme", "checked": 1}
        return xr.Dataset({"wheelset_lateral_force": ("speed", [value], attrs),
                           "wheelset_lateral_force_limit": ("speed", [limit], {"unit": "N"})},
                          coords={"speed": ("speed", [250 / 3.6])}, attrs={"code": "EN", "train": train})

    per_train = {"A": envelope("A", 20e3, 80e3), "B": envelope("B", 18e3, 50e3)}
    combined = combine_envelopes(per_train)
    assert float(combined["wheelset_lateral_force"].values[0]) == 20e3  # the larger value, train A's
    for train, env in per_train.items():
        write_dataset_atomic(env, tmp_path / f"envelope-{train}.nc")
    write_dataset_atomic(combined, tmp_path / "envelope.nc")
    row = check_sweep(tmp_path)["wheelset_lateral_force"]
    assert (row.value, row.limit) == (18e3, 50e3) and row.utilisation == pytest.approx(0.36, rel=ROUND_OFF)
    assert "train B" in row.where
