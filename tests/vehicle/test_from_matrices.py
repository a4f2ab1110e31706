"""Vehicle.from_matrices: a linear vehicle exported from a multibody program.

References: the native vehicle models (a second method inside the project: the same vehicle
assembled from bodies and suspension units, docs/conventions.md "Vehicle model"), the closed-form
base-excitation transmissibility of a damped SDOF (Chopra, *Dynamics of Structures*, 4th ed.,
§3.6, Eq. 3.6.5), and the fully coupled solver (docs/subsystems.md) for the inter-system iteration.
"""

from __future__ import annotations

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.errors import InputError
import tolerances  # the suite's ROUND_OFF (1e-12); this file's own ROUND_OFF below is 1e-10

# A peak of the dynamic forces rebuilt from the same matrices through another assembly order
# differs by round-off only: O(1e-13) measured; 1e-10 of the peak leaves a wide margin.
ROUND_OFF = 1e-10


def rebuilt(vehicle: tb.Vehicle, speed: float = 0.0, **overrides) -> tb.Vehicle:
    """``vehicle`` exported with Vehicle.full_matrices and rebuilt by Vehicle.from_matrices."""
    f = vehicle.full_matrices(speed)
    kw = dict(wheelsets=f["wheelsets"], dof_labels=f["dof_labels"], car_body=f["car_body"],
              half_contact_distance=vehicle.b0, wheel_radius=vehicle.wheel_radius, length=vehicle.length,
              floor_height=vehicle.model.floor_height, name=f"{vehicle.name} (matrices)")
    kw.update(overrides)
    return tb.Vehicle.from_matrices(f["M"], f["C"], f["K"], **kw)


def random_track(seed: int) -> tb.TrackProfile:
    """A German low-disturbance sample, 2-80 m (the band of the ISI benchmark; 1-2 m wavelengths
    unload the rigidly following wheels at speed, docs/conventions.md)."""
    return tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=400.0, dx=0.25,
                               band=(2.0, 80.0), seed=seed, x_start=-50.0)


def half_car() -> tb.Vehicle:
    return tb.Vehicle.two_axle_car(name="half_car", m_c=3.0e4, J_cy=1.2e6, k=1.2e6, c=2.0e4, m_w=1500.0, l=5.0,
                                   length=14.0)


def test_two_axle_car_pass_over_random_track_equals_the_native_model():
    """A vertical two-axle car (no creep, speed-independent matrices) exported and rebuilt: the
    wheel forces of a whole pass over a random irregularity equal the native model's to
    round-off, and the static wheel loads (from gravity through the vertical rigid-body mode)
    equal the native load path's."""
    native = half_car()
    v = rebuilt(native)
    assert v.kind == "matrices" and v.n_dofs == native.n_dofs and v.dof_labels == native.dof_labels
    np.testing.assert_allclose(v.static_wheel_loads, native.static_wheel_loads, rtol=tolerances.ROUND_OFF)
    assert v.mass == pytest.approx(native.mass, rel=tolerances.ROUND_OFF)  # both = weight / g
    speed, dt, n = 250 / 3.6, 1e-3, 3000
    e = native.rigid_track_excitation(speed, dt, n, profile=random_track(1), x_front=0.0)
    a, b = native.run(e, speed, dt), v.run(e, speed, dt)
    dyn = np.abs(a.forces - a.forces[0]).max()
    assert dyn > 1e3  # the track excited the car
    np.testing.assert_allclose(b.forces, a.forces, rtol=0, atol=ROUND_OFF * np.abs(a.forces).max())
    np.testing.assert_allclose(b.u, a.u, rtol=0, atol=ROUND_OFF * np.abs(a.u).max())


def test_ice3_train_pass_with_creep_folded_at_the_speed_equals_the_native_model():
    """The 3D ICE3 trailer (19 DOFs, lateral creep f22): its full matrices at V hold the creep
    damping 2 f22 / V of each wheelset as a damper at the contact point against a massless
    rail-lateral DOF, so they are valid at that speed only. Rebuilt, a Train pass over a random
    3D irregularity at that V gives the native wheel forces (P and H) and floor accelerations to
    round-off."""
    native = tb.Vehicle.from_library("ice3_trailer")
    speed, dt, n = 300 / 3.6, 1e-3, 2500
    v = rebuilt(native, speed)
    assert v.n_dofs == native.n_dofs and v.has_car_body
    track = random_track(2)
    outs = []
    for veh in (native, v):
        train = tb.Train([veh, veh])
        e = train.rigid_track_excitations(speed, dt, n, profile=track, x_front=60.0)
        outs.append(train.run(e, speed, dt, floor_points=[[0.0, 0.0], [8.0, 1.2]]))
    for a, b in zip(*outs):
        dyn = np.abs(a.forces - a.forces[0]).max(axis=(0, 1))
        assert dyn[2] > 1e3 and dyn[0] > 1e3  # vertical and lateral channels excited
        np.testing.assert_allclose(b.forces, a.forces, rtol=0, atol=ROUND_OFF * np.abs(a.forces).max())
        fa = np.abs(a.floor_accelerations).max()
        np.testing.assert_allclose(b.floor_accelerations, a.floor_accelerations, rtol=0, atol=ROUND_OFF * fa)


def test_exported_creep_matrices_are_speed_specific():
    """The creep damping in the exported C scales as 1/V (2 f22 / V per wheelset, f22 = 1e7 N per
    wheel in data/trains/ice3.toml); a model without creep exports the same matrices at any speed."""
    native = tb.Vehicle.from_library("ice3_trailer")
    c1 = native.full_matrices(50.0)["C"]
    c2 = native.full_matrices(100.0)["C"]
    f = native.full_matrices(50.0)
    i = f["dof_labels"].index("wheelset_1.Y")
    assert c1[i, i] - c2[i, i] == pytest.approx(2 * 1e7 / 50.0 - 2 * 1e7 / 100.0, rel=tolerances.ROUND_OFF)
    with pytest.raises(InputError, match="speed must be > 0"):
        native.full_matrices(0.0)
    np.testing.assert_array_equal(half_car().full_matrices(10.0)["C"], half_car().full_matrices(90.0)["C"])


def test_sprung_mass_from_matrices_reproduces_the_base_excitation_transmissibility():
    """One sprung mass m on a spring k and dashpot c over a massless wheel that follows a
    sinusoidal rail z = a sin(w t): the dynamic wheel load (P_left + P_right - P0) is the force
    transmitted to the mass, m w^2 a TR in steady state, with
    TR = sqrt(1 + (2 zeta r)^2) / sqrt((1 - r^2)^2 + (2 zeta r)^2), r = w / w_n
    (Chopra, Dynamics of Structures, §3.6, Eq. 3.6.5); the static loads are m g / 2 per wheel.

    Tolerance 2e-4: the transient of the static start has decayed as exp(-zeta w_n t) below 1e-5
    in the fitted window; the average-acceleration rule's period error (w dt)^2 / 12 = 3.4e-5 at
    this dt shifts the amplitude by the same order (3.7e-5 measured); the least-squares fit over
    whole periods at the known frequency is exact for a sine. 2e-4 leaves a factor 5."""
    m, k, zeta = 4.0e4, 1.6e6, 0.15
    wn = np.sqrt(k / m)
    c = 2 * zeta * wn * m
    M = np.diag([m, 0.0])
    K = k * np.array([[1.0, -1.0], [-1.0, 1.0]])
    C = c * np.array([[1.0, -1.0], [-1.0, 1.0]])
    v = tb.Vehicle.from_matrices(M, C, K, wheelsets=[{"offset": 5.0, "z": "wheel.Z"}],
                                 dof_labels=["body.Z", "wheel.Z"], length=10.0, name="sdof")
    np.testing.assert_allclose(v.static_wheel_loads, [[m * 9.81 / 2, m * 9.81 / 2]], rtol=tolerances.ROUND_OFF)
    a, r = 1e-3, 1.6
    w = r * wn
    dt = 2e-3
    periods = 40
    t = np.arange(0.0, periods * 2 * np.pi / w, dt)
    e = np.zeros((t.size, 1, 9))
    e[:, 0, 0], e[:, 0, 1], e[:, 0, 2] = a * np.sin(w * t), a * w * np.cos(w * t), -a * w**2 * np.sin(w * t)
    out = v.run(e, speed=50.0, dt=dt)
    dynamic = out.forces[:, 0, 0] + out.forces[:, 0, 1] - m * 9.81
    window = t >= t[-1] - 10 * 2 * np.pi / w  # the last 10 periods
    basis = np.column_stack([np.sin(w * t[window]), np.cos(w * t[window])])
    coef, *_ = np.linalg.lstsq(basis, dynamic[window], rcond=None)
    assert np.exp(-zeta * wn * t[window][0]) < 1e-5  # the transient is gone
    tr = np.sqrt(1 + (2 * zeta * r) ** 2) / np.sqrt((1 - r**2) ** 2 + (2 * zeta * r) ** 2)
    assert np.hypot(*coef) == pytest.approx(m * w**2 * a * tr, rel=2e-4)
    np.testing.assert_array_equal(out.forces[:, 0, 2:], 0.0)  # no lateral DOF: no H


def test_isi_equals_the_coupled_solver_with_a_vehicle_from_matrices():
    """simulate by ISI iterated to 1e-9 with vehicles from matrices (the ICE3 trailer with creep
    at V, and a half car) on a small girder agrees with method="coupled" on the same grid to 1e-6
    of the peaks: the ISI residual amplified by the loop gain (docs/subsystems.md; the tolerance
    of tests/isi/test_isi_vs_coupled.py)."""
    speed = 200 / 3.6
    section = tb.Section(E=3.45e10, nu=0.2, A=8.9, Iy=10.9, Iz=86.0, J=22.6, rho=2500.0, added_mass=12000.0,
                         added_polar_inertia=24000.0)
    bridge = tb.Bridge.girder([24.0], 8, section, track_eccentricity=1.0, track_height=1.5, damping=0.02)
    train = tb.Train([rebuilt(tb.Vehicle.from_library("ice3_trailer"), speed), rebuilt(half_car())])
    track = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=300.0, dx=0.25, band=(2.0, 80.0),
                                seed=4, x_start=-100.0)
    kw = dict(track=track, dt=1.5e-3, approach=10.0, tail=0.1, record_nodes=[4], floor_points=[[0.0, 0.0]])
    isi = tb.simulate(bridge, train, speed, options=tb.ISIOptions(tolerance=1e-9, max_passes=40), **kw)
    coupled = tb.simulate(bridge, train, speed, method="coupled", **kw)
    assert isi.iteration.converged
    for name in ("forces", "deck_motion", "node_displacement"):
        x, y = getattr(isi, name), getattr(coupled, name)
        assert np.abs(x - y).max() <= 1e-6 * np.abs(y).max(), name
    for vi, vc in zip(isi.vehicles, coupled.vehicles):
        assert np.abs(vi.a - vc.a).max() <= 1e-6 * np.abs(vc.a).max()


def test_full_mass_matrix_and_given_static_loads():
    """A full (non-diagonal) M on the independent DOFs is accepted: the half car written in
    coordinates of its two suspension points (front and rear body heights, a congruence
    transformation T^T M T) gives the native wheel forces, and given static wheel loads are used
    as given."""
    native = half_car()
    f = native.full_matrices()
    labels = f["dof_labels"]
    zc, vc = labels.index("car_body.Z"), labels.index("car_body.V")
    l = 5.0
    # [Zc, Vc] = A [z_front, z_rear]: Z = (zf + zr)/2, V (nose down) = (zr - zf) / (2 l)
    T = np.eye(len(labels))
    T[np.ix_([zc, vc], [zc, vc])] = [[0.5, 0.5], [-0.5 / l, 0.5 / l]]
    M, C, K = (T.T @ f[key] @ T for key in ("M", "C", "K"))
    assert abs(M[zc, vc]) > 0  # really a full mass matrix
    loads = native.static_wheel_loads
    v = tb.Vehicle.from_matrices(M, C, K, wheelsets=f["wheelsets"], static_wheel_loads=loads * 1.0,
                                 length=native.length, name="half_car_points")
    np.testing.assert_array_equal(v.static_wheel_loads, loads)
    speed, dt = 200 / 3.6, 1e-3
    e = native.rigid_track_excitation(speed, dt, 2000, profile=random_track(3))
    a, b = native.run(e, speed, dt), v.run(e, speed, dt)
    np.testing.assert_allclose(b.forces, a.forces, rtol=0, atol=ROUND_OFF * np.abs(a.forces).max())


def test_rail_following_lateral_dof_gives_h_from_its_reaction():
    """A wheelset whose lateral DOF follows the rail: H_left = H_right = -R_y / 2 with R_y the
    lateral force of the rail on the vehicle (docs/conventions.md, "Vehicles from matrices"). A
    body of mass m on a lateral spring k over the wheelset, the rail moved laterally by y(t):
    by momentum balance the wheel forces on the rails equal m times the body's acceleration plus
    the wheelset's m_w y'' (Newton's second law of the whole vehicle), with H = -(that) / 2 each."""
    m, k, c, m_w = 2.0e4, 5.0e5, 1.0e4, 1.0e3
    M = np.diag([m, m, m_w, m_w])
    S = np.array([[1.0, -1.0], [-1.0, 1.0]])
    K = np.zeros((4, 4))
    C = np.zeros((4, 4))
    K[np.ix_([0, 2], [0, 2])] = 2e6 * S  # vertical
    K[np.ix_([1, 3], [1, 3])] = k * S  # lateral
    C[np.ix_([1, 3], [1, 3])] = c * S
    v = tb.Vehicle.from_matrices(M, C, K, wheelsets=[{"offset": 1.0, "z": 2, "y": "w.Y"}],
                                 dof_labels=["b.Z", "b.Y", "w.Z", "w.Y"], length=2.0)
    dt, n, w = 1e-3, 3000, 2 * np.pi * 1.3
    t = dt * np.arange(n + 1)
    e = np.zeros((n + 1, 1, 9))
    e[:, 0, 6], e[:, 0, 7], e[:, 0, 8] = 1e-3 * np.sin(w * t), 1e-3 * w * np.cos(w * t), -1e-3 * w**2 * np.sin(w * t)
    out = v.run(e, speed=30.0, dt=dt)
    _, _, body_acc = out.dof("b.Y")
    total = m * body_acc + m_w * e[:, 0, 8]  # lateral force of the rails on the vehicle
    scale = np.abs(total).max()
    assert scale > 10.0
    # exact: the reaction is the discrete equation's residual at the rail DOF (round-off only)
    np.testing.assert_allclose(out.forces[:, 0, 2], -total / 2, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(out.forces[:, 0, 3], -total / 2, rtol=0, atol=1e-9 * scale)


def test_works_as_a_library_vehicle_does():
    """In a Train with library vehicles, Train.run, as_moving_forces; with_parameters says it does
    not apply. (The forces themselves are verified above.)"""
    v = rebuilt(half_car())
    train = tb.Train([v, tb.Vehicle.from_library("ice3_trailer")])
    assert train.n_axles == 6 and train.weight == pytest.approx(v.axle_loads.sum() + train[1].axle_loads.sum())
    mf = v.as_moving_forces()
    np.testing.assert_allclose(mf.axle_loads, v.axle_loads, rtol=tolerances.ROUND_OFF)
    with pytest.raises(InputError, match="built from matrices .* with Vehicle.from_matrices"):
        v.with_parameters(k=1.0)
    np.testing.assert_allclose(v.natural_frequencies(), half_car().natural_frequencies(), rtol=1e-10)
    assert v.full_matrices()["dof_labels"] == half_car().full_matrices()["dof_labels"]


# --- bad input --------------------------------------------------------------------------------


def _good():
    f = half_car().full_matrices()
    return dict(M=f["M"].copy(), C=f["C"].copy(), K=f["K"].copy(), wheelsets=[dict(w) for w in f["wheelsets"]],
                dof_labels=list(f["dof_labels"]), length=14.0, name="bad")


def _error(**changes) -> str:
    kw = _good()
    kw.update(changes)
    M, C, K = kw.pop("M"), kw.pop("C"), kw.pop("K")
    with pytest.raises(InputError) as info:
        tb.Vehicle.from_matrices(M, C, K, **kw)
    return str(info.value)


def test_bad_input_raises_input_errors_naming_the_problem():
    """Each bad input is an InputError that names the vehicle, the item and expected vs got."""
    g = _good()
    tb.Vehicle.from_matrices(g.pop("M"), g.pop("C"), g.pop("K"), **g)  # the good one builds
    assert "C: expected 4 x 4 (the shape of M), got 3 x 3" in _error(C=np.eye(3))
    assert "M must be square: expected 4 x 4, got 4 x 3" in _error(M=np.ones((4, 3)))
    assert "M: expected a 2-D (n, n) array, got shape (4,)" in _error(M=np.ones(4))
    k = _good()["K"]
    k[1, 2] = np.nan
    assert "K[1, 2] is not finite" in _error(K=k)
    m = _good()["M"]
    m[0, 1] = 10.0
    assert "M must be symmetric: M[car_body.Z, car_body.V] = 10" in _error(M=m)
    m = _good()["M"]
    m[0, 1] = m[1, 0] = 1e9  # |coupling| above sqrt(m_c J_cy)
    assert "not positive definite" in _error(M=m)
    m = _good()["M"]
    m[1, 1] = -5.0
    assert "DOF car_body.V has mass or inertia -5" in _error(M=m)
    ws = _good()["wheelsets"]
    ws[1]["z"] = ws[0]["z"]
    assert "DOF wheelset_1.Z is named twice (wheelset 1 z and wheelset 2 z)" in _error(wheelsets=ws)
    assert "DOF label 'a' is given twice" in _error(dof_labels=["a", "a", "b", "c"])
    ws = _good()["wheelsets"]
    ws[0]["roll"] = 9
    assert "wheelsets[0].roll: DOF 9 out of range: expected 0 .. 3" in _error(wheelsets=ws)
    ws[0]["roll"] = "nope"
    assert "wheelsets[0].roll: no DOF labelled 'nope'" in _error(wheelsets=ws)
    assert "wheelsets[0].z: required" in _error(wheelsets=[{"offset": 1.0}])
    assert "unknown key(s) ['x']" in _error(wheelsets=[{"offset": 1.0, "z": 2, "x": 0}])
    assert "dof_labels: expected 4 labels (rows of M), got 2" in _error(dof_labels=["a", "b"])
    assert "static_wheel_loads[1, 0]: expected a finite load >= 0 N, got -1" in _error(
        static_wheel_loads=[[1e4, 1e4], [-1.0, 1e4]])
    assert "static_wheel_loads: expected shape (2, 2)" in _error(static_wheel_loads=[1e4, 1e4])
    # a mechanism: nothing holds the pitch
    k, c = _good()["K"], _good()["C"]
    k[1, :] = k[:, 1] = c[1, :] = c[:, 1] = 0.0
    msg = _error(K=k, C=c)
    assert "a mechanism" in msg and "car_body.V" in msg
    # mass coupling to a rail-following DOF
    m = _good()["M"]
    m[0, 2] = m[2, 0] = 7.5
    assert ("mass coupling between independent DOF car_body.Z and rail-following DOF wheelset_1.Z: expected 0 "
            "(principal axes at the body CGs), got 7.5") in _error(M=m)
    assert "car_body Z DOF wheelset_1.Z follows the rail" in _error(car_body={"Z": "wheelset_1.Z"})
    assert "offset must lie in [0, length=14]" in _error(length=14.0, wheelsets=[{"offset": 20.0, "z": 2},
                                                                                 {"offset": 1.0, "z": 3}])


def test_kind_matrices_has_no_parameter_set():
    """A parameter set (a vehicle file entry) of kind 'matrices' says where matrices come from."""
    with pytest.raises(InputError, match="kind 'matrices' has no parameter set .*Vehicle.from_matrices"):
        tb.Vehicle.from_parameters("matrices", {}, name="x")


def test_matrices_linearised_at_one_speed_refuse_another():
    """Creep damping 2 f22 / V makes exported matrices valid at one speed (Kalker's linear theory);
    given that speed, a run at any other speed is an error instead of a silently wrong answer."""
    native = tb.Vehicle.from_library("ice3_trailer")
    speed = 300 / 3.6
    f = native.full_matrices(speed)
    v = tb.Vehicle.from_matrices(f["M"], f["C"], f["K"], wheelsets=f["wheelsets"], dof_labels=f["dof_labels"],
                                 static_wheel_loads=native.static_wheel_loads, car_body=f["car_body"],
                                 half_contact_distance=native.b0, speed=speed, name="ice3 at 300")
    e = np.zeros((11, v.n_wheelsets, 9))
    v.run(e, speed, 1e-3)  # the speed it was linearised at runs
    with pytest.raises(InputError, match=r"linearised at 83.3333 m/s \(300 km/h.*cannot run at 84.1667 m/s"):
        v.run(e, speed * 1.01, 1e-3)
    with pytest.raises(InputError, match="speed: expected the positive speed"):
        tb.Vehicle.from_matrices(f["M"], f["C"], f["K"], wheelsets=f["wheelsets"], speed=-1.0)
