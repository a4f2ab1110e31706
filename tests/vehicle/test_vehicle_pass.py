"""Whole-run vehicle passes against frequency-domain and analytic references
(docs/verification.md §7b, §7d) and the behaviour of the single and the train passes."""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest

import trainbridge as tb
from trainbridge import InputError, SolverError
from tolerances import ROUND_OFF

G = 9.81


def test_smooth_rigid_track_gives_static_wheel_loads_summing_to_the_train_weight():
    train = tb.Train.from_library("ice3_8car")
    res = train.run(train.rigid_track_excitations(80.0, 1e-3, 400), 80.0, 1e-3)
    total = 0.0
    for veh, r in zip(train, res):
        np.testing.assert_array_equal(r.wheel_loads, np.broadcast_to(veh.static_wheel_loads, r.wheel_loads.shape))
        np.testing.assert_array_equal(r.lateral_forces, 0.0)
        total += r.wheel_loads[-1].sum()
    assert total == pytest.approx(train.mass * G, rel=ROUND_OFF)
    assert total == pytest.approx(train.weight, rel=ROUND_OFF)


def test_harmonic_irregularity_steady_state_matches_the_frequency_response(harmonic_track, frf):
    """Vertical profile, cross-level and alignment at one wavelength, low speed, full 3-D car:
    started on the steady state of the model's own FRF, the pass must stay on it.  Tolerance
    1e-3 of the amplitude: Newmark's period error (w dt)^2/12 = 6e-6 per radian over ~25 rad."""
    veh = tb.Vehicle.from_library("ice3_trailer")
    V, dt, wavelength = 20.0, 1e-3, 15.0
    track = harmonic_track(wavelength, vertical=2e-3, cross_level=1.5e-3, alignment=3e-3, phase=0.4)
    omega = 2 * math.pi * V / wavelength
    U, W = frf(veh, V, omega, track.complex_channels(veh.wheelset_offsets, veh.b0, V))
    n = 3000
    exc = veh.rigid_track_excitation(V, dt, n, profile=track)
    r = veh.run(exc, V, dt, initial="given", u0=U.real, v0=(1j * omega * U).real)
    t = r.time[:, None]
    u_ref = (U[None, :] * np.exp(1j * omega * t)).real
    w_ref = (W[None, :, :] * np.exp(1j * omega * t[:, :, None])).real
    scale_u = np.abs(U).max()
    np.testing.assert_allclose(r.u, u_ref, atol=1e-3 * scale_u)
    dyn = r.forces - np.concatenate([veh.static_wheel_loads, np.zeros((4, 2))], axis=1)[None]
    np.testing.assert_allclose(dyn, w_ref, atol=1e-3 * np.abs(W).max())
    assert np.abs(W[:, 2]).max() > 100.0 and np.abs(W[:, 0] - W[:, 1]).max() > 100.0  # lateral and roll excited


@pytest.mark.parametrize(("dof", "zeros"), [("car_body.Z", (34.75, 11.583333, 6.95, 5.0, 1.666667)),
                                            ("car_body.V", (17.375, 8.6875, 5.791667))])
def test_geometric_filtering_zeros_of_a_two_bogie_car(dof, zeros, vertical_half_car, vertical_half_car_forcing):
    """docs/verification.md §7d for the AVE S-103 (l_c = 8.6875 m, l_b = 1.25 m): car-body bounce
    input ∝ |cos(2π l_c/Λ) cos(2π l_b/Λ)|, pitch input ∝ |sin(2π l_c/Λ)|.  The independent FRF has
    (numerical) zeros there, and the model's frequency response equals it at every wavelength."""
    veh = tb.Vehicle.from_library("ave_s103_intermediate")
    p = veh.parameters
    M, K, C = vertical_half_car(p)
    col = ["car_body.Z", "car_body.V"].index(dof)
    V = 25.0

    def independent(wavelength):
        om = 2 * math.pi * V / wavelength
        z_hat = np.exp(-1j * 2 * math.pi * veh.wheelset_offsets / wavelength)
        return np.linalg.solve(-om**2 * M + 1j * om * C + K, vertical_half_car_forcing(p, om, z_hat))[col]

    def model(wavelength):
        om = 2 * math.pi * V / wavelength
        e = np.zeros((4, 9), complex)
        e[:, 0] = np.exp(-1j * 2 * math.pi * veh.wheelset_offsets / wavelength)
        e[:, 1], e[:, 2] = 1j * om * e[:, 0], -om**2 * e[:, 0]
        t = veh.speed_terms(V)
        U = np.linalg.solve(-om**2 * veh.M + 1j * om * t["C"] + t["K"], t["X"] @ e.reshape(-1))
        return U[veh.dof_labels.index(dof)]

    for lam in np.geomspace(1.5, 80.0, 40):
        assert model(lam) == pytest.approx(independent(lam), rel=1e-9, abs=1e-14)
    for lam in zeros:
        neighbours = min(abs(independent(0.8 * lam)), abs(independent(1.25 * lam)))
        assert abs(independent(lam)) < 1e-4 * neighbours, lam


def test_geometric_filtering_in_the_time_domain(harmonic_track, harmonic_fit, vertical_half_car,
                                                vertical_half_car_forcing):
    """Runs over single-wavelength vertical profiles at and around the first bounce zero
    (Λ = 4 l_c = 34.75 m) and the first pitch zero (Λ = 2 l_c = 17.375 m), from a static start:
    after 30 s (transients decay with ζ ≈ 0.15) the bounce/pitch amplitude at the zero is two orders
    of magnitude below its neighbours, which match the independent FRF within 1 %."""
    veh = tb.Vehicle.from_library("ave_s103_intermediate")
    p = veh.parameters
    M, K, C = vertical_half_car(p)
    V, dt, n = 25.0, 5e-3, 6000
    for col, dof, lam0 in ((0, "car_body.Z", 34.75), (1, "car_body.V", 17.375)):
        amps = {}
        for lam in (0.8 * lam0, lam0, 1.25 * lam0):
            om = 2 * math.pi * V / lam
            r = veh.run(veh.rigid_track_excitation(V, dt, n, profile=harmonic_track(lam, vertical=1e-3)), V, dt)
            tail = slice(n // 2, None)
            amps[lam] = abs(harmonic_fit(r.time[tail], r.dof(dof)[0][tail], om))
            if lam != lam0:
                z_hat = 1e-3 * np.exp(-1j * 2 * math.pi * veh.wheelset_offsets / lam)
                ref = np.linalg.solve(-om**2 * M + 1j * om * C + K, vertical_half_car_forcing(p, om, z_hat))[col]
                assert amps[lam] == pytest.approx(abs(ref), rel=0.01), (dof, lam)
        assert amps[lam0] < 1e-2 * min(amps[0.8 * lam0], amps[1.25 * lam0]), (dof, amps)


def _kinematic_wheelset(f):
    return tb.Vehicle.single_wheelset(m_w=1800.0, J_wx=1100.0, J_wz=1100.0, f11=f, f22=f, conicity=0.2)


@pytest.mark.parametrize(("ratio", "expected"), [(2.0, 4 / 3), (1.5, 1.8), (4.0, 16 / 15)])
def test_wheelset_on_sinusoidal_alignment_tends_to_the_kinematic_closed_form(ratio, expected, harmonic_track,
                                                                           frf, harmonic_fit):
    """docs/verification.md §7b: with infinite creep and no inertia, |y|/A = 1/|1 - (λ_K/Λ)²|,
    λ_K = 2π sqrt(b0 r0 / λ_e) = 8.2523 m.  Stiff creep (1e9 N) and the real inertia leave
    < 1e-3; the time-domain pass from the steady state follows the FRF within 1e-3."""
    V = 300 / 3.6
    lam_k = 2 * math.pi * math.sqrt(0.75 * 0.46 / 0.2)
    wavelength, A = ratio * lam_k, 2e-3
    veh = _kinematic_wheelset(1e9)
    track = harmonic_track(wavelength, alignment=A)
    omega = 2 * math.pi * V / wavelength
    U, _ = frf(veh, V, omega, track.complex_channels(veh.wheelset_offsets, veh.b0, V))
    iy = veh.dof_labels.index("wheelset_1.Y")
    assert abs(U[iy]) / A == pytest.approx(expected, rel=1e-3)
    U_stiffer, _ = frf(_kinematic_wheelset(1e11), V, omega, track.complex_channels(veh.wheelset_offsets, veh.b0, V))
    assert abs(abs(U_stiffer[iy]) / A - expected) < abs(abs(U[iy]) / A - expected) + 1e-12  # converges
    dt = 2e-4
    n = int(round(3 * wavelength / V / dt))
    r = veh.run(veh.rigid_track_excitation(V, dt, n, profile=track), V, dt, initial="given",
                u0=U.real, v0=(1j * omega * U).real)
    assert abs(harmonic_fit(r.time, r.u[:, iy], omega)) / A == pytest.approx(abs(U[iy]) / A, rel=1e-3)


def test_explicit_rail_yaw_equal_to_the_default_gives_the_same_pass(harmonic_track):
    veh = tb.Vehicle.from_library("ice3_trailer").with_parameters(wheelset_yaw=True, f11=1e7, conicity=0.1)
    V, dt = 60.0, 1e-3
    exc = veh.rigid_track_excitation(V, dt, 500, profile=harmonic_track(20.0, alignment=2e-3, vertical=1e-3))
    a = veh.run(exc, V, dt, initial="rest")
    b = veh.run(exc, V, dt, initial="rest", rail_yaw=exc[:, :, 7] / V)
    np.testing.assert_allclose(b.forces, a.forces, rtol=0, atol=1e-9 * np.abs(a.forces).max())
    assert np.abs(a.lateral_forces).max() > 10.0


def test_negative_wheel_load_raises_solver_error_with_vehicle_wheel_and_time():
    train = tb.Train.from_library("ice3_8car")
    V, dt = 50.0, 1e-3
    exc = train.rigid_track_excitations(V, dt, 300)
    exc[2][200:, 3, 2] = -100.0  # the rail under wheelset 4 of car 3 accelerates down at 10 g
    with pytest.raises(SolverError) as err:
        train.run(exc, V, dt)
    msg = str(err.value)
    for frag in ("vehicle 3 ('ice3_trailer')", "ice3_8car", "wheelset 4", "t = 0.2 s", "lifts off"):
        assert frag in msg, (frag, msg)
    res = train.run(exc, V, dt, check_wheel_loads=False)
    assert res[2].wheel_loads[250, 3].min() < 0


def test_bad_excitation_and_settings_raise_input_error():
    veh = tb.Vehicle.from_library("ice3_motor")
    with pytest.raises(InputError, match=r"ice3_motor.*\(n_steps\+1, 4, 9\).*\(10, 4, 8\)"):
        veh.run(np.zeros((10, 4, 8)), 50.0, 1e-3)
    bad = np.zeros((10, 4, 9))
    bad[3, 1, 4] = np.nan
    with pytest.raises(InputError, match="NaN"):
        veh.run(bad, 50.0, 1e-3)
    with pytest.raises(InputError, match="dt must be > 0"):
        veh.run(np.zeros((10, 4, 9)), 50.0, 0.0)
    with pytest.raises(InputError, match="speed must be > 0"):
        veh.run(np.zeros((10, 4, 9)), 0.0, 1e-3)
    with pytest.raises(InputError, match="alpha"):
        veh.run(np.zeros((10, 4, 9)), 50.0, 1e-3, newmark=tb.Newmark(alpha=-0.5))
    train = tb.Train.from_library("ice3_8car")
    exc = train.rigid_track_excitations(50.0, 1e-3, 10)
    with pytest.raises(InputError, match="7 excitations for 8 vehicles"):
        train.run(exc[:7], 50.0, 1e-3)
    exc[5] = exc[5][:5]
    with pytest.raises(InputError, match="different numbers of steps"):
        train.run(exc, 50.0, 1e-3)


def test_coarse_time_step_warns():
    with pytest.warns(tb.TrainbridgeWarning, match="fewer than 10 steps"):
        tb.Vehicle.from_library("ice3_motor").run(np.zeros((5, 4, 9)), 50.0, 0.01)


def test_train_pass_is_identical_in_parallel_and_releases_the_gil(harmonic_track):
    train = tb.Train.from_library("ice3_8car")
    V, dt, n = 80.0, 1e-3, 20000
    exc = train.rigid_track_excitations(V, dt, n, profile=harmonic_track(23.0, vertical=2e-3, alignment=2e-3,
                                                                          cross_level=1e-3))
    serial = train.run(exc, V, dt, threads=1, floor_points=[[0.0, 0.0], [8.0, 1.0]])
    ticks = 0
    done = threading.Event()
    out = {}

    def work():
        out["res"] = train.run(exc, V, dt, threads=2, floor_points=[[0.0, 0.0], [8.0, 1.0]])
        done.set()

    th = threading.Thread(target=work)
    th.start()
    while not done.is_set():
        ticks += 1
    th.join()
    for a, b in zip(serial, out["res"]):
        np.testing.assert_array_equal(a.forces, b.forces)
        np.testing.assert_array_equal(a.u, b.u)
        np.testing.assert_array_equal(a.floor_accelerations, b.floor_accelerations)
    assert serial[0].floor_accelerations.shape == (n + 1, 2, 2)
    assert ticks > 1000, "the main thread did not run while the pass ran: GIL held?"


def test_windowed_run_restarts_from_the_previous_end_state(harmonic_track):
    """Two windows chained through initial_states reproduce one long run."""
    train = tb.Train.from_library("ice3_8car")
    V, dt = 70.0, 1e-3
    exc = train.rigid_track_excitations(V, dt, 1000, profile=harmonic_track(17.0, vertical=1e-3, alignment=1e-3))
    whole = train.run(exc, V, dt)
    first = train.run([e[:501] for e in exc], V, dt)
    second = train.run([e[500:] for e in exc], V, dt,
                       initial_states=[(r.u[-1], r.v[-1]) for r in first])
    for w, b in zip(whole, second):
        np.testing.assert_allclose(b.forces, w.forces[500:], rtol=1e-9, atol=1e-6)


def test_moving_forces_and_sprung_masses_run_through_the_same_interface():
    hslm = tb.Train.from_library("hslm_a1")
    (r,) = hslm.run(hslm.rigid_track_excitations(60.0, 1e-3, 50), 60.0, 1e-3)
    np.testing.assert_array_equal(r.wheel_loads, 85e3)
    assert r.u.shape == (51, 0)
    sm = tb.Vehicle.sprung_masses(offsets=[0.0], sprung_mass=5750.0, stiffness=1595e3)
    out = sm.run(np.zeros((11, 1, 9)), 27.78, 1e-3)
    np.testing.assert_allclose(out.wheel_loads.sum(axis=2), 5750 * G)


def test_running_safety_indices():
    veh = tb.Vehicle.from_library("ice3_trailer")
    exc = veh.rigid_track_excitation(80.0, 1e-3, 2000, profile=None)
    exc[:, :, 7] = 1e-3 * np.sin(np.linspace(0, 20, 2001))[:, None]  # lateral rail velocity
    r = veh.run(exc, 80.0, 1e-3, initial="rest")
    q = r.derailment_coefficient()
    np.testing.assert_allclose(q, np.abs(r.lateral_forces) / r.wheel_loads)
    np.testing.assert_allclose(r.wheelset_lateral_force(), r.forces[:, :, 2] + r.forces[:, :, 3])
    np.testing.assert_allclose(r.wheel_unloading()[0], 0.0, atol=ROUND_OFF)
    # docs/verification.md §5c: a 17 t axle (166.8 kN) gives 65.6 kN
    assert tb.prudhomme_limit(17e3 * G) == pytest.approx(65.6e3, rel=1e-3)


def test_hunting_critical_speed_agrees_with_the_time_domain():
    """The ICE3 set has no yaw dampers: with wheelset yaw and λe = 0.1 it hunts above ~262 km/h.
    Started on the least-damped eigenvector, the pass follows Re(φ e^{λt}) of the eigenvalue
    analysis (decaying below, growing above the critical speed) within 2 % (Newmark phase error
    (ω dt)²/12 per radian over ~60 rad)."""
    assert tb.Vehicle.from_library("ice3_motor").critical_speed(600 / 3.6) is None  # no yaw DOF: pure damping
    veh = tb.Vehicle.from_library("ice3_motor").with_parameters(wheelset_yaw=True, f11=1e7, conicity=0.1)
    vc = veh.critical_speed(600 / 3.6)
    assert 250 / 3.6 < vc < 280 / 3.6
    iy = veh.dof_labels.index("wheelset_1.Y")
    for V, grows in ((0.9 * vc, False), (1.1 * vc, True)):
        M, C, K = veh.matrices(V)
        n = veh.n_dofs
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
        lam, vec = np.linalg.eig(A)
        k = np.argmax(lam.real)
        assert lam[k].real == pytest.approx(veh.eigenvalues(V)[0].real)
        phi = vec[:n, k] * (1e-3 / abs(vec[iy, k]))
        dt, steps = 1e-3, 2000
        r = veh.run(np.zeros((steps + 1, 4, 9)), V, dt, initial="given", u0=phi.real, v0=(lam[k] * phi).real,
                    check_wheel_loads=False)
        ref = (phi[None, :] * np.exp(lam[k] * r.time[:, None])).real
        assert np.abs(r.u - ref).max() <= 0.02 * np.abs(ref).max()
        assert (np.abs(ref[-200:, iy]).max() > 1e-3) == grows


def test_static_start_moves_creep_held_modes_with_the_rail():
    """The 19-DOF car is held laterally by creep damping only (K has a lateral rigid-body mode):
    on a rail drifting sideways at constant velocity the static start carries the whole car along,
    so no lateral force arises at all; 'rest' instead starts with a creep-force transient."""
    veh = tb.Vehicle.from_library("ice3_trailer")
    V, dt, n = 50.0, 1e-3, 1000
    e = np.zeros((n + 1, 4, 9))
    e[:, :, 6] = 0.002 + 0.01 * dt * np.arange(n + 1)[:, None]
    e[:, :, 7] = 0.01
    r = veh.run(e, V, dt)
    assert np.abs(r.lateral_forces).max() < 1e-6 * veh.static_wheel_loads.max()
    np.testing.assert_allclose(r.dof("car_body.Y")[1], 0.01, rtol=1e-9)
    rest = veh.run(e, V, dt, initial="rest")
    assert np.abs(rest.lateral_forces).max() > 100.0
