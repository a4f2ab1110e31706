"""Vehicle models: matrices and frequencies against independent derivations and published values,
static loads, parameter validation, the library sets."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

import trainbridge as tb
from trainbridge import InputError
from trainbridge.library import vehicle_names, vehicle_spec
from tolerances import ROUND_OFF

G = 9.81


def lateral_table(p):
    """Lateral block [Yc Uc Wc | Yt1 Ut1 Wt1 | Yt2 Ut2 Wt2] with wheelsets held, from the table of
    docs/method.md §2.3 in its frame (y right, z down) converted by t = -1 for Y and W, +1 for U."""
    k1x, k1y, k1z, k2x, k2y, k2z = (p[k] for k in ("k1x", "k1y", "k1z", "k2x", "k2y", "k2z"))
    h1, h2, h3, b1, b2, lc, lt = (p[k] for k in ("h1", "h2", "h3", "b1", "b2", "l_c", "l_t"))
    idx = {"Yc": 0, "Uc": 1, "Wc": 2}
    for j in (1, 2):
        idx.update({f"Yt{j}": 3 * j, f"Ut{j}": 3 * j + 1, f"Wt{j}": 3 * j + 2})
    sign = {"Y": -1, "U": 1, "W": -1}
    K = np.zeros((9, 9))

    def put(a, b, v):
        i, k = idx[a], idx[b]
        s = sign[a[0]] * sign[b[0]]
        K[i, k] += s * v
        if i != k:
            K[k, i] += s * v

    put("Yc", "Yc", 4 * k2y)
    put("Yc", "Uc", -4 * k2y * h1)
    put("Uc", "Uc", 4 * (k2z * b2**2 + k2y * h1**2))
    put("Wc", "Wc", 4 * (k2y * lc**2 + k2x * b2**2))
    for j, a in ((1, lc), (2, -lc)):
        put("Yc", f"Yt{j}", -2 * k2y)
        put("Yc", f"Ut{j}", -2 * k2y * h2)
        put("Uc", f"Yt{j}", 2 * k2y * h1)
        put("Uc", f"Ut{j}", 2 * (k2y * h1 * h2 - k2z * b2**2))
        put("Wc", f"Yt{j}", -2 * k2y * a)
        put("Wc", f"Ut{j}", -2 * k2y * h2 * a)
        put("Wc", f"Wt{j}", -2 * k2x * b2**2)
        put(f"Yt{j}", f"Yt{j}", 2 * k2y + 4 * k1y)
        put(f"Yt{j}", f"Ut{j}", 2 * k2y * h2 - 4 * k1y * h3)
        put(f"Ut{j}", f"Ut{j}", 2 * k2y * h2**2 + 2 * k2z * b2**2 + 4 * k1y * h3**2 + 4 * k1z * b1**2)
        put(f"Wt{j}", f"Wt{j}", 4 * k1y * lt**2 + 4 * k1x * b1**2 + 2 * k2x * b2**2)
    M = np.diag([p["m_c"], p["J_cx"], p["J_cz"]] + [p["m_t"], p["J_tx"], p["J_tz"]] * 2)
    return M, K


def freqs(K, M):
    return np.sqrt(np.clip(scipy.linalg.eigh(K, M, eigvals_only=True), 0, None)) / (2 * math.pi)


def test_ice3_trailer_vertical_frequencies_match_independent_model_and_published_values(vertical_half_car):
    """R3 (Hindawi S&V 2014, 304219, Table 1, quoted in docs/method.md §2.3): car-body bounce 0.75 Hz,
    pitch 0.84 Hz, bogie bounce 6.00 Hz, bogie pitch 7.10 Hz.  Printed to 2 decimals: 0.006 Hz."""
    veh = tb.Vehicle.from_library("ice3_trailer")
    p = veh.parameters
    M, K, _ = vertical_half_car(p)
    f_ref = freqs(K, M)
    idx = [veh.dof_labels.index(lab) for lab in
           ("car_body.Z", "car_body.V", "bogie_1.Z", "bogie_1.V", "bogie_2.Z", "bogie_2.V")]
    f_model = freqs(veh.K[np.ix_(idx, idx)], veh.M[np.ix_(idx, idx)])
    np.testing.assert_allclose(f_model, f_ref, rtol=ROUND_OFF)  # same physics, round-off only
    np.testing.assert_allclose(f_ref, [0.75, 0.84, 6.00, 6.00, 7.10, 7.10], atol=0.006)


def test_ice3_lateral_modes_match_hand_derived_model_and_method_values():
    """Lateral/roll/yaw block with the wheelsets held, against the table of docs/method.md §2.3 and its
    printed modes for the R2 trailer with k1x = 1e7, k2x = 2.8e5 N/m: sway-roll 0.40 and 0.94 Hz,
    yaw 0.87, bogie roll 6.9, bogie lateral 14.9, bogie yaw 28.7 Hz (printed precision)."""
    veh = tb.Vehicle.from_library("ice3_trailer")
    p = veh.parameters
    M, K = lateral_table(p)
    f_ref = freqs(K, M)
    labels = ["car_body.Y", "car_body.U", "car_body.W"] + [f"bogie_{j}.{c}" for j in (1, 2) for c in "YUW"]
    idx = [veh.dof_labels.index(lab) for lab in labels]
    np.testing.assert_allclose(freqs(veh.K[np.ix_(idx, idx)], veh.M[np.ix_(idx, idx)]), f_ref, rtol=ROUND_OFF)
    # the full rigid-track set (vertical + lateral) contains every printed value
    f_all = veh.natural_frequencies()
    for target, tol in ((0.40, 0.006), (0.94, 0.006), (0.87, 0.006), (6.9, 0.06), (14.9, 0.06), (28.7, 0.06)):
        assert np.min(np.abs(f_all - target)) <= tol, (target, f_all)
    # the vertical/pitch and lateral/roll/yaw blocks decouple exactly (docs/method.md §2.3)
    vert = [i for i, lab in enumerate(veh.dof_labels) if lab[-1] in "ZV"]
    lat = [i for i, lab in enumerate(veh.dof_labels) if lab[-1] in "YUW"]
    assert np.all(veh.K[np.ix_(vert, lat)] == 0) and np.all(veh.C[np.ix_(vert, lat)] == 0)


def test_mode_table_names_the_car_body_modes():
    table = tb.Vehicle.from_library("ice3_trailer").mode_table()
    dominant = {lab for f, lab in table if f < 1.0}
    assert {"car_body.Z", "car_body.V", "car_body.W"} <= dominant


def test_free_wheelsets_leave_one_lateral_rigid_body_mode():
    """With the suspension only, the lateral position of the whole car is held by the wheel-rail
    contact alone (creep damping): one zero-frequency mode."""
    f = tb.Vehicle.from_library("ice3_motor").natural_frequencies("free")
    assert f[0] == 0.0 and f[1] > 0.05


def test_dof_labels_and_matrix_shapes_follow_the_conventions():
    veh = tb.Vehicle.from_library("ice3_motor")
    assert veh.n_dofs == 19 and veh.M.shape == veh.C.shape == veh.K.shape == (19, 19)
    assert veh.dof_labels[:5] == ["car_body.Y", "car_body.Z", "car_body.U", "car_body.V", "car_body.W"]
    assert veh.dof_labels[5:10] == [f"bogie_1.{c}" for c in "YZUVW"]
    assert veh.dof_labels[15:] == [f"wheelset_{i}.Y" for i in range(1, 5)]
    np.testing.assert_array_equal(veh.K, veh.K.T)
    yaw = veh.with_parameters(wheelset_yaw=True, f11=1e7, conicity=0.1)
    assert yaw.n_dofs == 23 and yaw.dof_labels[15:17] == ["wheelset_1.Y", "wheelset_1.W"]
    planar = veh.with_parameters(lateral=False)
    assert planar.dof_labels == [f"{b}.{c}" for b in ("car_body", "bogie_1", "bogie_2") for c in "ZV"]
    six = tb.Vehicle.six_axle_car(**{**veh.parameters, "lateral": True})
    assert six.n_dofs == 21 and six.n_wheelsets == 6


def test_static_loads_and_offsets_of_the_ice3_motor_car():
    veh = tb.Vehicle.from_library("ice3_motor")
    p = veh.parameters
    axle = (p["m_c"] / 4 + p["m_t"] / 2 + p["m_w"]) * G
    np.testing.assert_allclose(veh.static_wheel_loads, axle / 2, rtol=ROUND_OFF)
    np.testing.assert_allclose(veh.axle_loads.sum(), veh.mass * G, rtol=ROUND_OFF)
    np.testing.assert_allclose(veh.wheelset_offsets, [2.45, 4.95, 19.825, 22.325], atol=ROUND_OFF)
    assert veh.length == 24.775 and veh.b0 == 0.75 and veh.wheel_radius == 0.46


def test_asymmetric_end_car_places_its_axles_from_the_front_overhang():
    veh = tb.Vehicle.from_library("ave_s103_end_front")
    np.testing.assert_allclose(veh.wheelset_offsets, [3.51, 6.01, 20.885, 23.385], atol=ROUND_OFF)
    rear = tb.Vehicle.from_library("ave_s103_end_rear")
    np.testing.assert_allclose(rear.length - rear.wheelset_offsets[::-1], veh.wheelset_offsets, atol=ROUND_OFF)


def test_other_vehicle_kinds():
    sm = tb.Vehicle.sprung_masses(offsets=[0.0, 3.0], sprung_mass=5750.0, stiffness=1595e3, unsprung_mass=500.0)
    assert sm.n_dofs == 2 and sm.dof_labels == ["mass_1.Z", "mass_2.Z"]
    np.testing.assert_allclose(sm.axle_loads, (5750 + 500) * G)
    np.testing.assert_allclose(sm.natural_frequencies(), math.sqrt(1595e3 / 5750) / (2 * math.pi))
    half = tb.Vehicle.two_axle_car(m_c=20000.0, J_cy=1.5e5, k=2e6, c=2e4, m_w=1500.0, l=4.0, length=12.0)
    assert half.dof_labels == ["car_body.Z", "car_body.V"]
    np.testing.assert_allclose(half.natural_frequencies(),
                               np.sort([math.sqrt(4e6 / 2e4), math.sqrt(2 * 2e6 * 16 / 1.5e5)]) / (2 * np.pi))
    mf = tb.Vehicle.moving_forces(offsets=[0, 2.5], axle_loads=[150e3, 160e3])
    assert mf.n_dofs == 0 and mf.M.shape == (0, 0) and mf.natural_frequencies().size == 0
    np.testing.assert_allclose(mf.static_wheel_loads, [[75e3, 75e3], [80e3, 80e3]])
    as_forces = tb.Vehicle.from_library("ice3_trailer").as_moving_forces()
    np.testing.assert_allclose(as_forces.axle_loads, tb.Vehicle.from_library("ice3_trailer").axle_loads)
    ws = tb.Vehicle.single_wheelset(m_w=1800.0, J_wx=1100.0, J_wz=1100.0, f11=1e7, f22=1e7, conicity=0.2)
    assert ws.dof_labels == ["wheelset_1.Y", "wheelset_1.W"]


def test_every_library_vehicle_builds_with_sources():
    for name in vehicle_names():
        spec = vehicle_spec(name)
        veh = tb.Vehicle.from_library(name)
        assert veh.sources and veh.description, name
        assert veh.n_wheelsets == 4 and np.all(veh.static_wheel_loads > 0), name
        if not spec.parameters.get("lateral", True):
            assert "lateral" in spec.assumed, f"{name}: planar model must say why"


@pytest.mark.parametrize(
    ("change", "fragments"),
    [
        ({"m_c": -48000.0}, ["ice3_motor", "m_c", "-48000"]),
        ({"k2z": 0.0}, ["ice3_motor", "k2z", "0"]),
        ({"l_t": 9.0}, ["ice3_motor", "overlap", "l_t=9"]),
        ({"length": 10.0}, ["ice3_motor", "do not fit", "length=10"]),
        ({"f22": 0.0}, ["ice3_motor", "f22"]),
        ({"k1zz": 1.0}, ["ice3_motor", "unknown parameter", "k1zz"]),
        ({"k1z": "stiff"}, ["ice3_motor", "k1z", "'stiff'"]),
        ({"lateral": 1}, ["ice3_motor", "lateral", "true or false"]),
        ({"wheelset_yaw": True}, ["ice3_motor", "missing", "f11", "conicity"]),
    ],
)
def test_bad_parameters_raise_input_error_naming_vehicle_parameter_and_value(change, fragments):
    with pytest.raises(InputError) as err:
        tb.Vehicle.from_library("ice3_motor").with_parameters(**change)
    for frag in fragments:
        assert frag in str(err.value), (frag, str(err.value))


def test_missing_parameter_is_named():
    p = tb.Vehicle.from_library("ice3_trailer").parameters
    del p["k1y"]
    with pytest.raises(InputError, match="missing parameter.*k1y"):
        tb.Vehicle.four_axle_car(name="mine", **p)


def test_zero_stiffness_leaving_a_free_dof_is_reported():
    """k1y = 0 with k1x = 0 leaves car body and bogies laterally free of the wheelsets."""
    with pytest.raises(InputError, match=r"k1y must be > 0"):
        tb.Vehicle.from_library("ice3_trailer").with_parameters(k1y=0.0)
    with pytest.raises(InputError, match="free mechanism"):
        tb.Vehicle.single_wheelset(m_w=1800.0, J_wx=1100.0, J_wz=1100.0, f11=0.0, f22=1e7, conicity=0.0)


def test_speed_terms_add_creep_damping_two_f_over_v():
    veh = tb.Vehicle.from_library("ice3_trailer")
    _, C, K = veh.matrices(50.0)
    i = veh.dof_labels.index("wheelset_2.Y")
    assert C[i, i] - veh.C[i, i] == pytest.approx(2 * 1e7 / 50.0)
    np.testing.assert_array_equal(K, veh.K)
    with pytest.raises(InputError, match="speed must be > 0"):
        veh.matrices(0.0)
