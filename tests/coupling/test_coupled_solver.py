"""Verification of the fully coupled train–bridge solver (trainbridge.coupled.run_coupled)."""

import threading
import time

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.coupled import run_coupled
from references.analytic import sprung_mass_on_beam_reference

from coupling.coupling_models import box_girder_3x32, sine_irregularity
from tolerances import ROUND_OFF

MID = 20  # midspan node of the 40-element Biggs beam


def _biggs_run(biggs, dt, newmark=None):
    case, bridge, train = biggs
    n = int(round(case["L"] / case["v"] / dt))
    return run_coupled(bridge, train, case["v"], dt, np.zeros((n + 1, 1, 9)), 0.0, newmark=newmark,
                       record_nodes=[MID])


def test_biggs_sprung_mass_peaks_match_validation_case(biggs):
    """Biggs (1964) / Yang & Yau (1997) sprung mass, docs/verification.md §2a (COMPUTED there with a
    20-mode monolithic ODE): peak midspan deflection 2.4073 mm, peak sprung-mass acceleration
    0.1480 m/s².  Tolerances are the note's own: 1 % on deflection, 3 % on the acceleration."""
    out = _biggs_run(biggs, 5e-4)  # T1 = 0.209 s: 420 steps per period, Newmark period error ~ 2e-5
    w_peak = float(np.max(-out["node_displacement"][:, 0, 2]))  # uz is up, the note's w is down
    a_peak = float(np.max(np.abs(out["vehicle_a"][0][:, 0])))
    assert w_peak == pytest.approx(2.4073e-3, rel=0.01)
    assert a_peak == pytest.approx(0.1480, rel=0.03)


@pytest.mark.slow  # 41 s in the full suite on the loaded 2-core machine (load ~7)
def test_biggs_history_matches_monolithic_modal_ode(biggs):
    """Against the independent monolithic modal ODE of tests/references/analytic.py (20 modes,
    DOP853 at rtol 1e-10): the whole midspan-deflection history within 0.5 % of its peak and the
    sprung-mass displacement within 1 % of its peak.  The difference is the FE discretisation (40
    cubic elements vs 20 sine modes) and Newmark's period error (~2e-5 at dt = T1/420); both far
    below 0.5 %, which still rejects e.g. the 1-mode answer (1 % lower peak) or a lag of 2 steps."""
    case, _, _ = biggs
    dt = 5e-4
    out = _biggs_run(biggs, dt)
    ref = sprung_mass_on_beam_reference(**case, n_modes=20)
    t = dt * np.arange(out["forces"].shape[0])
    w_ref = np.interp(t, ref.t, ref.w_mid)
    w = -out["node_displacement"][:, 0, 2]
    assert np.max(np.abs(w - w_ref)) < 0.005 * np.max(np.abs(w_ref))
    z_ref = np.interp(t, ref.t, ref.z)  # sprung mass, down positive from static equilibrium
    z = -out["vehicle_u"][0][:, 0]
    assert np.max(np.abs(z - z_ref)) < 0.01 * np.max(np.abs(z_ref))
    # The contact force too (the force the beam carries): within 1 % of the static load.
    P = out["forces"][:, 0, 0] + out["forces"][:, 0, 1]
    f_ref = np.interp(t, ref.t, ref.contact_force)
    assert np.max(np.abs(P - f_ref)) < 0.01 * case["m_v"] * 9.81


def test_moving_force_limit_equals_plain_bridge_pass(biggs):
    """A moving-force 'vehicle' has no dynamics (forces independent of the deck motion): the coupled
    run must be the plain bridge pass (Bridge.run_moving_loads) to rounding."""
    case, bridge, train = biggs
    forces_train = train.as_moving_forces()
    dt = 1e-3
    n = int(round(case["L"] / case["v"] / dt)) + 50  # and some free vibration after exit
    out = run_coupled(bridge, forces_train, case["v"], dt, np.zeros((n + 1, 1, 9)), 0.0, record_nodes=[MID])
    t = np.arange(n + 1) * dt
    position = (0.0 + case["v"] * t)[:, None]  # the grid run_coupled builds from a front at 0
    ref = bridge.run_moving_loads(dt, position, out["forces"], speed=np.full_like(position, case["v"]),
                                  record_nodes=[MID], check_dt=False)
    np.testing.assert_allclose(out["forces"][:, 0, :2].sum(axis=1), case["m_v"] * 9.81, rtol=ROUND_OFF)
    # rounding of two identical algorithms: at most a few ulps of the largest value
    np.testing.assert_allclose(out["node_displacement"], ref.node_displacement, rtol=0, atol=1e-14)
    np.testing.assert_allclose(out["contact_motion"], ref.contact_motion, rtol=0,
                               atol=ROUND_OFF * np.abs(ref.contact_motion).max())


@pytest.mark.parametrize("newmark", [tb.Newmark(), tb.Newmark.hht(-0.1)], ids=["newmark", "hht"])
def test_coupled_run_is_the_fixed_point_of_the_isi_passes(newmark):
    """The coupled solution is the ISI fixed point (docs/method.md §1.6: ISI changes the procedure, not
    the discrete solution): a bridge pass under the coupled forces reproduces the coupled deck
    motion, and a vehicle pass over irregularity + that deck motion reproduces the coupled forces.
    3 x 32 m box girder with an eccentric track, two ICE3 cars with lateral dynamics, a smooth 3-D
    irregularity, the train starting off the bridge and leaving it.  Tolerance: the coupled step and
    the passes are the same discrete equations solved in a different order; 1e-7 of the dynamic
    range allows the rounding of cond(S) ~ 1e6 factorisations, while one lagged step of coupling
    (the error of a partitioned scheme) changes forces by ~1e-2."""
    bridge = box_girder_3x32()
    train = tb.Train([tb.Vehicle.from_library("ice3_motor"), tb.Vehicle.from_library("ice3_trailer")])
    speed, dt = 300 / 3.6, 2e-3
    front0 = -5.0
    n = int(np.ceil((96.0 - front0 + train.axle_positions.max() + 5.0) / speed / dt))
    irr = sine_irregularity(train, speed, dt, n, front0)
    out = run_coupled(bridge, train, speed, dt, irr, front0, newmark=newmark, check_dt=False)  # same-grid identity
    positions = front0 + speed * (np.arange(n + 1) * dt)[:, None] - train.axle_positions[None, :]
    deck = bridge.run_moving_loads(dt, positions, out["forces"], speed=np.full_like(positions, speed),
                                   newmark=newmark, check_dt=False).contact_motion
    scale = np.abs(out["contact_motion"]).max(axis=(0, 1))
    assert np.all(scale[[0, 3, 6]] > 0)  # vertical, roll and lateral deck motion all present
    np.testing.assert_array_less(np.abs(deck - out["contact_motion"]).max(axis=(0, 1)), 1e-7 * scale + 1e-300)
    ex = []
    for k, sl in enumerate(_slices(train)):
        ex.append(np.ascontiguousarray(irr[:, sl] + out["contact_motion"][:, sl]))
    responses = train.run(ex, speed, dt, newmark=newmark, threads=1)
    forces = np.concatenate([r.forces for r in responses], axis=1)
    dynamic = out["forces"] - out["forces"][0:1]
    np.testing.assert_allclose(forces, out["forces"], rtol=0, atol=1e-7 * np.abs(dynamic).max())
    for k, r in enumerate(responses):
        np.testing.assert_allclose(r.u, out["vehicle_u"][k], rtol=0, atol=1e-7 * np.abs(r.u).max())
    # The deck motion must really feed back: without it the forces differ far beyond the tolerance.
    rigid = np.concatenate([r.forces for r in train.run([np.ascontiguousarray(irr[:, sl]) for sl in _slices(train)],
                                                        speed, dt, newmark=newmark, threads=1)], axis=1)
    assert np.abs(rigid - out["forces"]).max() > 1e3 * 1e-7 * np.abs(dynamic).max()


def _slices(train):
    start, out = 0, []
    for v in train.vehicles:
        out.append(slice(start, start + v.n_wheelsets))
        start += v.n_wheelsets
    return out


def test_element_cache_and_per_step_fallback_agree():
    """The element-solve cache and its fallback (3 solves per contact and step, cache_bytes=0) are
    two evaluations of the same S^-1 columns: equal to rounding (1e-9 relative)."""
    bridge = box_girder_3x32(6)
    train = tb.Train([tb.Vehicle.from_library("ice3_trailer")])
    speed, dt = 250 / 3.6, 2e-3
    n = 700
    irr = sine_irregularity(train, speed, dt, n, -2.0)
    a = run_coupled(bridge, train, speed, dt, irr, -2.0, record_nodes=[10], check_dt=False)
    b = run_coupled(bridge, train, speed, dt, irr, -2.0, record_nodes=[10], cache_bytes=0, check_dt=False)
    assert a["cached_nodes"] > 0 and a["fallback_solves"] == 0
    assert b["cached_nodes"] == 0 and b["fallback_solves"] > 0
    np.testing.assert_allclose(b["forces"], a["forces"], rtol=0, atol=1e-9 * np.abs(a["forces"]).max())
    np.testing.assert_allclose(b["node_displacement"], a["node_displacement"], rtol=0,
                               atol=1e-9 * np.abs(a["node_displacement"]).max())


@pytest.mark.parametrize("initial", ["static", "rest"])
def test_vehicles_start_as_the_isi_vehicle_pass(initial):
    """Initial state: on rigid track (train still before the bridge) the coupled vehicles must follow
    exactly the ISI vehicle pass (static equilibrium with the rail position of t = 0, or rest),
    to rounding."""
    bridge = box_girder_3x32(6)
    train = tb.Train([tb.Vehicle.from_library("ice3_trailer")])
    speed, dt, n = 200 / 3.6, 1e-3, 150
    front0 = -40.0  # stays off the bridge for the whole run
    irr = sine_irregularity(train, speed, dt, n, front0)
    out = run_coupled(bridge, train, speed, dt, irr, front0, initial=initial)
    assert np.all(out["contact_motion"] == 0.0)
    ref = train.run([irr], speed, dt, threads=1, initial=initial)[0]
    np.testing.assert_allclose(out["forces"], ref.forces, rtol=ROUND_OFF, atol=1e-9)
    np.testing.assert_allclose(out["vehicle_u"][0], ref.u, rtol=0, atol=ROUND_OFF * np.abs(ref.u).max())


def test_contact_loss_names_vehicle_wheel_and_time():
    """A negative wheel load is contact loss, which the linear contact cannot represent: SolverError
    with vehicle, wheel and time.  A 300 m/s² downward rail acceleration under a 2 t unsprung mass
    carrying 2 x 2 t x g lifts the wheel off."""
    bridge = box_girder_3x32(6)
    vehicle = tb.Vehicle.sprung_masses(offsets=[0.0], sprung_mass=2000.0, stiffness=1e6, unsprung_mass=2000.0,
                                       name="light cart")
    train = tb.Train([vehicle])
    dt, n = 1e-3, 100
    irr = np.zeros((n + 1, 1, 9))
    irr[60, 0, 2] = -300.0
    with pytest.raises(tb.SolverError, match=r"vehicle 1 \('light cart'\).*wheel of wheelset 1.*t = 0\.06"):
        run_coupled(bridge, train, 50.0, dt, irr, 10.0)
    out = run_coupled(bridge, train, 50.0, dt, irr, 10.0, check_wheel_loads=False)
    assert out["forces"][60, 0, :2].min() < 0


def test_bad_input_names_the_parameter():
    bridge = box_girder_3x32(4)
    train = tb.Train([tb.Vehicle.from_library("ice3_trailer")])
    ok = np.zeros((11, 4, 9))
    with pytest.raises(tb.InputError,
                       match=r"irregularity_excitation: expected shape \(n_steps\+1, 4, 9\), got \(11, 3, 9\)"):
        run_coupled(bridge, train, 50.0, 1e-3, np.zeros((11, 3, 9)), 0.0)
    with pytest.raises(tb.InputError, match=r"start_positions: expected .*\(4,\).*got shape \(3,\)"):
        run_coupled(bridge, train, 50.0, 1e-3, ok, np.zeros(3))
    with pytest.raises(tb.InputError, match="speed"):
        run_coupled(bridge, train, -1.0, 1e-3, ok, 0.0)
    with pytest.raises(tb.InputError, match="track_line"):
        run_coupled(bridge, train, 50.0, 1e-3, ok, 0.0, track_line=3)
    bad = ok.copy()
    bad[5, 2, 1] = np.nan
    with pytest.raises(tb.InputError, match="not finite at step 5, wheelset 3"):
        run_coupled(bridge, train, 50.0, 1e-3, bad, 0.0)
    with pytest.raises(tb.InputError, match="record_nodes"):
        run_coupled(bridge, train, 50.0, 1e-3, ok, 0.0, record_nodes=[10_000])


def test_the_binding_releases_the_gil():
    """While a coupled run works in a thread, Python code keeps running in the main thread."""
    bridge = box_girder_3x32(10)
    train = tb.Train([tb.Vehicle.from_library("ice3_trailer")] * 2)
    speed, dt, n = 300 / 3.6, 2e-4, 8000
    irr = np.zeros((n + 1, train.n_axles, 9))
    done = threading.Event()
    worker = threading.Thread(target=lambda: (run_coupled(bridge, train, speed, dt, irr, 0.0), done.set()))
    ticks = 0
    t0 = time.perf_counter()
    worker.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    elapsed = time.perf_counter() - t0
    assert elapsed > 0.05  # the run must be long enough for the check to mean something
    assert ticks > 0.3 * elapsed / 0.001  # a held GIL would stall the loop until the run ends


def test_simulate_method_coupled_equals_converged_isi(biggs):
    """trainbridge.isi.simulate(method="coupled") (served by trainbridge.coupled.simulate_coupled)
    is the discrete fixed point of simulate(method="isi") on the same grid (docs/method.md §1.6): with
    the ISI converged to 1e-9 both agree to 1e-6 of the dynamic force and of the peak deflection
    (the ISI residual, amplified by at most the loop gain, stays far below that)."""
    from trainbridge.isi import ISIOptions, simulate

    case, bridge, train = biggs
    kw = dict(dt=5e-4, approach=2.0, tail=0.2, record_nodes=[MID])
    coupled = simulate(bridge, train, case["v"], method="coupled", **kw)
    isi = simulate(bridge, train, case["v"], method="isi", options=ISIOptions(tolerance=1e-9, max_passes=40), **kw)
    assert coupled.iteration.method == "coupled" and coupled.iteration.converged
    assert coupled.forces.shape == isi.forces.shape and coupled.vehicles[0].u.shape == isi.vehicles[0].u.shape
    dyn = np.abs(isi.forces - isi.static_forces[None]).max()
    np.testing.assert_allclose(coupled.forces, isi.forces, rtol=0, atol=1e-6 * dyn)
    np.testing.assert_allclose(coupled.node_displacement, isi.node_displacement, rtol=0,
                               atol=1e-6 * np.abs(isi.node_displacement).max())
    diff = np.abs(coupled.rail_excitation - isi.rail_excitation).max(axis=(0, 1))
    np.testing.assert_array_less(diff, 1e-6 * np.abs(isi.rail_excitation).max(axis=(0, 1)) + 1e-300)


def test_simulate_coupled_car_with_floor_points_equals_converged_isi():
    """simulate(method="coupled") for an ICE3 trailer with lateral dynamics on the eccentric-track
    3 x 32 m girder and a 3-D irregularity, against the ISI converged to 1e-10 on the same grid
    (docs/method.md §1.6): forces and car-body floor accelerations agree to 1e-6 of their dynamic range
    (ISI residual times its loop gain), the floor accelerations being defined by the same vehicle
    pass in both."""
    from trainbridge.isi import ISIOptions, simulate

    class Track:  # a smooth made-up profile over the whole run (the models' sine irregularity)
        x_start, x_end = -1e4, 1e4

        def evaluate_components(self, x, d):
            from types import SimpleNamespace

            def wave(amp, lam, phase):
                k = 2 * np.pi / lam
                return amp * k**d * np.sin(k * x + phase + d * np.pi / 2)
            return SimpleNamespace(vertical=wave(2e-3, 31.0, 0.3), cross_level=wave(3e-3, 17.0, 1.1),
                                   alignment=wave(2.5e-3, 12.0, 2.0))

    bridge = box_girder_3x32(6)
    train = tb.Train([tb.Vehicle.from_library("ice3_trailer")])
    kw = dict(dt=1.5e-3, approach=5.0, tail=0.1, floor_points=[[0.0, 0.0], [8.0, 1.2]], record_nodes=[9])
    speed = 250 / 3.6
    coupled = simulate(bridge, train, speed, Track(), method="coupled", **kw)
    isi = simulate(bridge, train, speed, Track(), method="isi", options=ISIOptions(tolerance=1e-10, max_passes=60),
                   **kw)
    dyn = np.abs(isi.forces - isi.static_forces[None]).max()
    np.testing.assert_allclose(coupled.forces, isi.forces, rtol=0, atol=1e-6 * dyn)
    fa, fi = coupled.vehicles[0].floor_accelerations, isi.vehicles[0].floor_accelerations
    assert fa is not None and fa.shape == fi.shape
    np.testing.assert_allclose(fa, fi, rtol=0, atol=1e-6 * np.abs(fi).max())
