"""Trains: library formations, HSLM-A geometry (EN 1991-2), user files and their errors."""

from __future__ import annotations

import numpy as np
import pytest

import trainbridge as tb
from trainbridge import InputError
from trainbridge.train import hslm_a_axle_positions

G = 9.81

# docs/verification.md §3a (EN 1991-2 Table 6.3): N, D, d, P [kN], axles, first-to-last axle [m]
HSLM = {
    1: (18, 18, 2.0, 170, 50, 397.525), 2: (17, 19, 3.5, 200, 48, 398.525), 3: (16, 20, 2.0, 180, 46, 397.525),
    4: (15, 21, 3.0, 190, 44, 394.525), 5: (14, 22, 2.0, 170, 42, 389.525), 6: (13, 23, 2.0, 180, 40, 382.525),
    7: (13, 24, 2.0, 190, 40, 397.525), 8: (12, 25, 2.5, 190, 38, 387.525), 9: (11, 26, 2.0, 210, 36, 375.525),
    10: (11, 27, 2.0, 210, 36, 388.525),
}


@pytest.mark.parametrize("number", sorted(HSLM))
def test_hslm_a_trains_match_en_1991_2_table(number):
    N, D, d, P, n_axles, total = HSLM[number]
    train = tb.Train.from_library(f"hslm_a{number}")
    x = train.axle_positions
    assert train.n_axles == n_axles == 2 * N + 14
    assert x[-1] - x[0] == pytest.approx(total, abs=1e-9)
    np.testing.assert_allclose(train.axle_loads, P * 1e3)
    gaps = np.diff(x)
    np.testing.assert_allclose(gaps[:4], [3.0, 11.0, 3.0, 3.525])  # power car, gap to the end coach
    np.testing.assert_allclose(gaps[-4:], [3.525, 3.0, 11.0, 3.0])  # mirrored at the rear
    np.testing.assert_allclose(gaps[4:-4:2], d)  # every bogie has its axles d apart
    # articulated bogie centres at 18.7625 + D j
    centres = 0.5 * (x[6:-6:2] + x[7:-6:2])
    np.testing.assert_allclose(centres, 18.7625 + D * np.arange(1, N + 2), atol=1e-9)
    assert tb.Train.hslm_a(number).n_axles == n_axles


def test_hslm_generator_rejects_bad_data():
    with pytest.raises(InputError, match="HSLM-A needs"):
        hslm_a_axle_positions(0, 18.0, 2.0)
    with pytest.raises(InputError, match="needs a train number"):
        tb.Train.hslm_a(N=10, D=18.0)


def test_ice3_formations():
    t8 = tb.Train.from_library("ice3_8car")
    t16 = tb.Train.from_library("ice3_16car")
    assert [v.name for v in t8] == ["ice3_motor"] + ["ice3_trailer"] * 6 + ["ice3_motor"]
    assert t8.n_vehicles == 8 and t16.n_vehicles == 16 and t8.n_axles == 32
    assert t8.length == pytest.approx(8 * 24.775) and t16.length == pytest.approx(16 * 24.775)
    np.testing.assert_allclose(t8.positions, 24.775 * np.arange(8))
    np.testing.assert_allclose(t8.axle_positions[:5], [2.45, 4.95, 19.825, 22.325, 24.775 + 2.45])
    assert t8.weight == pytest.approx(t8.mass * G) and t8.mass == pytest.approx(2 * 64000 + 6 * 58400)
    assert t8[1] is t8[6], "repeated vehicle types share one Vehicle (and its integrators)"
    forces = t8.as_moving_forces()
    np.testing.assert_allclose(forces.axle_positions, t8.axle_positions)
    np.testing.assert_allclose(forces.axle_loads, t8.axle_loads)
    damped = t8.with_vehicle_parameters(c1z=5e4, c2z=6e4)
    assert damped[0].parameters["c2z"] == 6e4 and damped[1] is damped[2]


def test_ave_s103_formation_has_its_longer_end_cars():
    t = tb.Train.from_library("ave_s103_8car")
    assert t.length == pytest.approx(2 * 25.835 + 6 * 24.775)
    assert t.axle_positions[0] == pytest.approx(3.51)


def test_overlapping_vehicles_are_rejected_naming_both():
    car = tb.Vehicle.from_library("ice3_trailer")
    with pytest.raises(InputError) as err:
        tb.Train([car, car, car], [0.0, 24.775, 40.0], name="bad")
    msg = str(err.value)
    for frag in ("bad", "vehicle 2", "vehicle 3", "ice3_trailer", "overlap by 9.55"):
        assert frag in msg, (frag, msg)
    with pytest.raises(InputError, match="positions must be 2 finite numbers"):
        tb.Train([car, car], [0.0])
    with pytest.raises(InputError, match="not a trainbridge.Vehicle"):
        tb.Train([car, "ice3_motor"])
    gap = tb.Train([car, car], [0.0, 30.0])  # a gap is allowed
    assert gap.length == pytest.approx(54.775)


def test_user_file_with_own_and_library_vehicles(tmp_path):
    path = tmp_path / "my_train.toml"
    path.write_text('''
[vehicles.wagon]
kind = "two_axle_car"
description = "my freight wagon"
sources = ["measured"]
[vehicles.wagon.parameters]
m_c = 20000.0
J_cy = 1.5e5
k = 2.0e6
c = 2.0e4
m_w = 1500.0
l = 4.0
length = 12.0
[vehicles.wagon.assumed]
c = "guess"

[trains.mixed]
description = "loco and wagons"
vehicles = ["ice3_motor", "wagon", "wagon"]
''')
    train = tb.Train.from_file(path)
    assert [v.name for v in train] == ["ice3_motor", "wagon", "wagon"]
    assert train.length == pytest.approx(24.775 + 24.0)
    wagon = tb.Vehicle.from_file(path)
    assert wagon.assumed == {"c": "guess"} and wagon.sources == ("measured",)
    res = train.run(train.rigid_track_excitations(30.0, 2e-3, 20), 30.0, 2e-3)
    assert [r.forces.shape[1] for r in res] == [4, 2, 2]


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("[trains.t]\nvehicles = ['nonesuch']\n", "vehicle 'nonesuch' is neither defined"),
        ("[vehicles.v]\nkind = 'four_axle_car'\n", "needs 'kind' and a [vehicles.v.parameters]"),
        ("[vehicles.v]\nkind = 'tram'\n[vehicles.v.parameters]\nm = 1.0\n[trains.t]\nvehicles = ['v']\n",
         "unknown kind 'tram'"),
        ("[vehicles.v]\nkind = 'moving_forces'\nweight = 3\n[vehicles.v.parameters]\n", "unknown key(s) ['weight']"),
        ("[trains.t]\nvehicles = ['ice3_motor']\npositions = [0.0, 1.0]\n", "one number per vehicle"),
        ("[train.t]\nvehicles = []\n", "unknown top-level table"),
        ("[trains.t\n", "not valid TOML"),
    ],
)
def test_bad_user_files_name_the_file_and_key(tmp_path, text, fragment):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(InputError) as err:
        tb.Train.from_file(path)
    assert fragment in str(err.value) and "bad.toml" in str(err.value), str(err.value)


def test_unknown_library_names_list_what_exists():
    with pytest.raises(InputError, match="no library train 'ice4'.*ice3_8car"):
        tb.Train.from_library("ice4")
    with pytest.raises(InputError, match="no library vehicle 'x'.*ice3_motor"):
        tb.Vehicle.from_library("x")
