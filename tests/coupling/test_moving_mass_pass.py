"""Verification of the moving-mass bridge pass (trainbridge.coupled.run_bridge_with_moving_masses)."""

import numpy as np
import pytest
from scipy import integrate

import trainbridge as tb
from trainbridge.coupled import (run_bridge_with_moving_masses, run_coupled, train_contact_mass,
                                 wheelset_contact_mass)
from references.analytic import biggs_sprung_mass_case

from coupling.coupling_models import biggs_beam, box_girder_3x32, sine_irregularity
from tolerances import ROUND_OFF

G = 9.81
MID = 20  # midspan node of the 40-element Biggs beam


def moving_mass_modal_reference(L, EI, mu, m, v, n_modes=20, g=G, n_out=4001):
    """Independent monolithic reference: a mass m rolling at speed v over a simply supported
    Euler-Bernoulli beam in permanent contact (Frýba 1972, ch. 9 "moving mass"; Stanišić & Hardin,
    J. Franklin Inst. 287 (1969) 115-123), in sine modes w = sum q_n sin(n pi x/L), w down.  The
    contact force on the beam is f = m g - m d²w(vt, t)/dt² with
    d²w/dt² = sum [phi q'' + 2 v phi' q' + v² phi'' q], so that
    [(mu L/2) I + m phi phi^T] q'' = phi (m g - m (2 v phi'^T q' + v² phi''^T q)) - (mu L/2) omega² q.
    Integrated by scipy DOP853 (rtol 1e-10) from rest over the crossing 0 <= t <= L/v.
    Returns (t, midspan deflection, contact force)."""
    n = np.arange(1, n_modes + 1)
    k = n * np.pi / L
    omega2 = k**4 * EI / mu
    mm = mu * L / 2

    def parts(t, y):
        q, qd = y[:n_modes], y[n_modes:]
        x = v * t
        phi, dphi, ddphi = np.sin(k * x), k * np.cos(k * x), -k**2 * np.sin(k * x)
        A = mm * np.eye(n_modes) + m * np.outer(phi, phi)
        conv = 2 * v * dphi @ qd + v * v * ddphi @ q
        qdd = np.linalg.solve(A, phi * (m * g - m * conv) - mm * omega2 * q)
        w_acc = phi @ qdd + conv
        return qdd, m * g - m * w_acc

    def rhs(t, y):
        return np.concatenate([y[n_modes:], parts(t, y)[0]])

    t = np.linspace(0, L / v, n_out)
    sol = integrate.solve_ivp(rhs, (0, L / v), np.zeros(2 * n_modes), method="DOP853", rtol=1e-10, atol=1e-14,
                              t_eval=t, max_step=L / v / 2000)
    assert sol.success
    w_mid = np.sin(k * L / 2) @ sol.y[:n_modes]
    force = np.array([parts(tt, sol.y[:, i])[1] for i, tt in enumerate(t)])
    return t, w_mid, force


def _mass_matrix(m, J, b0):
    """Contact mass of a wheelset of mass m and roll inertia J following the deck (conventions:
    P_left + P_right = ... + m z'', b0 (P_left - P_right) = ... + J theta'')."""
    M = np.zeros((4, 3))
    M[0, 0] = M[1, 0] = m / 2
    M[0, 1], M[1, 1] = J / (2 * b0), -J / (2 * b0)
    return M


@pytest.mark.slow  # 121 s in the full suite on the loaded 2-core machine (load ~7)
def test_single_moving_mass_matches_monolithic_modal_ode():
    """A 11.5 t mass (0.2 of the beam mass) crossing the Biggs beam at 100 km/h against the
    independent modal ODE above (20 modes).  Midspan deflection history within 0.5 % of its peak:
    the differences are the FE discretisation (40 cubic elements) and Newmark's period error at
    dt = T1/420 (~2e-5); measured 2e-4.  The contact force contains the deck acceleration under the
    mass, whose content above ~100 Hz depends on the mode / element cut-off and on dt (undamped
    Newmark keeps it), as every acceleration does (docs/verification.md, tolerances): it is compared
    as a 10 ms moving average, within 1 % of m g (measured 0.54 %, 0.23 % at dt/2).  The
    moving-force answer differs by > 2 % from the reference, so the check does see the inertia."""
    case = biggs_sprung_mass_case()
    L, EI, mu, v = case["L"], case["EI"], case["mu"], case["v"]
    m = 0.2 * mu * L
    t_ref, w_ref, f_ref = moving_mass_modal_reference(L, EI, mu, m, v)
    bridge = biggs_beam()
    dt = 5e-4
    n = int(round(L / v / dt))
    t = np.arange(n + 1) * dt
    position = (v * t)[:, None]
    forces = np.zeros((n + 1, 1, 4))
    forces[:, 0, :2] = m * G / 2
    out = run_bridge_with_moving_masses(bridge, dt, position, forces, speed=np.full_like(position, v),
                                        contact_mass=_mass_matrix(m, 0.0, 0.75), record_nodes=[MID])
    w = -out.node_displacement[:, 0, 2]
    w_ref_t = np.interp(t, t_ref, w_ref)
    assert np.max(np.abs(w - w_ref_t)) < 0.005 * np.max(w_ref)
    P = out.total_forces[:, 0, 0] + out.total_forces[:, 0, 1]
    window = np.ones(20) / 20  # 10 ms
    P_avg = np.convolve(P, window, "valid")
    ref_avg = np.convolve(np.interp(t, t_ref, f_ref), window, "valid")
    assert np.max(np.abs(P_avg - ref_avg)) < 0.01 * m * G
    plain = bridge.run_moving_loads(dt, position, forces, speed=np.full_like(position, v), record_nodes=[MID],
                                    check_dt=False)
    assert np.max(np.abs(-plain.node_displacement[:, 0, 2] - w_ref_t)) > 0.02 * np.max(w_ref)


def test_zero_masses_give_the_plain_bridge_pass():
    """No contact matrices (or zero ones): exactly Bridge.run_moving_loads (same step code, no
    coupling work), so equality to rounding."""
    bridge = box_girder_3x32(6)
    dt, n, nc = 2e-3, 400, 3
    t = np.arange(n + 1) * dt
    position = -2.0 + 60.0 * t[:, None] - np.array([0.0, 2.5, 17.0])[None, :]
    rng = np.random.default_rng(3)
    forces = np.empty((n + 1, nc, 4))
    forces[..., :2] = 7e4 + 5e3 * rng.standard_normal((n + 1, nc, 2))
    forces[..., 2:] = 2e3 * rng.standard_normal((n + 1, nc, 2))
    speed = np.full_like(position, 60.0)
    ref = bridge.run_moving_loads(dt, position, forces, speed=speed, record_nodes=[5, 12], check_dt=False)
    for mass in (None, np.zeros((4, 3))):
        out = run_bridge_with_moving_masses(bridge, dt, position, forces, speed=speed, contact_mass=mass,
                                            record_nodes=[5, 12], check_dt=False)
        np.testing.assert_allclose(out.node_displacement, ref.node_displacement, rtol=0, atol=1e-15)
        np.testing.assert_allclose(out.contact_motion, ref.contact_motion, rtol=0,
                                   atol=1e-13 * np.abs(ref.contact_motion).max())
        np.testing.assert_array_equal(out.total_forces, forces)


@pytest.mark.parametrize("newmark", [tb.Newmark(), tb.Newmark.hht(-0.05)], ids=["newmark", "hht"])
def test_moving_masses_equal_coupled_rigid_contact_wheelsets(newmark):
    """Two wheelsets (mass and roll inertia following the rail, no suspension, no creep) on the
    eccentric-track box girder: the coupled solver with these 'vehicles' and the moving-mass pass
    with their static loads and contact masses solve the same discrete equations, so they agree
    to rounding (1e-9 of the response), vertical and roll."""
    bridge = box_girder_3x32(8)
    wheelset = tb.Vehicle.single_wheelset(m_w=2400.0, J_wx=1200.0, f22=0.0, k_y=1e6, axle_load=1.2e5,
                                          wheelset_yaw=False, name="rigid wheelset")
    train = tb.Train([wheelset, wheelset], positions=[0.0, 2.5])
    speed, dt = 250 / 3.6, 1e-3
    n = int((96.0 + 5.0) / speed / dt)
    irr = np.zeros((n + 1, 2, 9))
    coupled = run_coupled(bridge, train, speed, dt, irr, -1.0, newmark=newmark, record_nodes=[14])
    position = -1.0 + speed * (np.arange(n + 1) * dt)[:, None] - train.axle_positions[None, :]
    static = np.zeros((n + 1, 2, 4))
    static[:, :, :2] = wheelset.static_wheel_loads[0]
    mass = train_contact_mass(train, speed, dt, newmark)
    np.testing.assert_allclose(mass[0], _mass_matrix(2400.0, 1200.0, wheelset.b0), rtol=ROUND_OFF)
    out = run_bridge_with_moving_masses(bridge, dt, position, static, speed=np.full_like(position, speed),
                                        contact_mass=mass, record_nodes=[14], newmark=newmark)
    scale = np.abs(coupled["node_displacement"]).max()
    np.testing.assert_allclose(out.node_displacement, coupled["node_displacement"], rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(out.total_forces, coupled["forces"], rtol=0,
                               atol=1e-9 * np.abs(coupled["forces"] - static).max())
    assert np.abs(coupled["contact_motion"][:, :, 5]).max() > 0  # the roll inertia is exercised


def test_isi_moving_mass_split_reproduces_the_coupled_deck_motion():
    """The ISI moving-mass option (docs/method.md §6 item 2): the vehicles send their forces WITHOUT the
    wheelset inertia on the deck acceleration, the bridge pass carries that inertia.  At the coupled
    solution this bridge pass must return the coupled deck motion (fixed point), to rounding
    (1e-7 of the response, as in the fixed-point test of the coupled solver)."""
    bridge = box_girder_3x32()
    train = tb.Train([tb.Vehicle.from_library("ice3_motor"), tb.Vehicle.from_library("ice3_trailer")])
    speed, dt, front0 = 280 / 3.6, 2e-3, -5.0
    n = int(np.ceil((96.0 - front0 + train.axle_positions.max() + 5.0) / speed / dt))
    irr = sine_irregularity(train, speed, dt, n, front0)
    c = run_coupled(bridge, train, speed, dt, irr, front0, check_dt=False)  # an identity on one grid
    mass = train_contact_mass(train, speed, dt)
    deck_acc = c["contact_motion"][:, :, 2::3]  # z'', theta'', y'' of the deck
    forces_wo = c["forces"] - np.einsum("wfc,nwc->nwf", mass, deck_acc)
    position = front0 + speed * (np.arange(n + 1) * dt)[:, None] - train.axle_positions[None, :]
    out = run_bridge_with_moving_masses(bridge, dt, position, forces_wo, speed=np.full_like(position, speed),
                                        contact_mass=mass, check_dt=False)
    scale = np.abs(c["contact_motion"]).max(axis=(0, 1))
    np.testing.assert_array_less(np.abs(out.contact_motion - c["contact_motion"]).max(axis=(0, 1)), 1e-7 * scale)
    np.testing.assert_allclose(out.total_forces, c["forces"], rtol=0,
                               atol=1e-7 * np.abs(c["forces"] - c["forces"][0]).max())


def test_wheelset_contact_mass_of_a_car():
    """For the ICE3 trailer (docs/method.md §3.1: m_w = 2400 kg, J_wx = 1100 kg m²) every wheelset's
    contact mass is the rigid-wheelset map (conventions.md: wheel forces with m_w z'', J_wx theta'')."""
    car = tb.Vehicle.from_library("ice3_trailer")
    M = wheelset_contact_mass(car, 80.0, 1e-3)
    assert M.shape == (4, 4, 3)
    p = car.parameters
    for w in range(4):
        np.testing.assert_allclose(M[w], _mass_matrix(p["m_w"], p["J_wx"], car.b0), rtol=ROUND_OFF, atol=1e-9)


def test_bad_contact_matrix_shape():
    bridge = box_girder_3x32(4)
    position = np.zeros((5, 2))
    forces = np.zeros((5, 2, 4))
    with pytest.raises(tb.InputError, match=r"contact_mass: expected shape \(2, 4, 3\) or \(4, 3\), got \(3, 4, 3\)"):
        run_bridge_with_moving_masses(bridge, 1e-3, position, forces, contact_mass=np.zeros((3, 4, 3)))
    with pytest.raises(tb.InputError, match=r"forces: expected shape \(5, 2, 4\)"):
        run_bridge_with_moving_masses(bridge, 1e-3, position, np.zeros((5, 2, 3)))
    with pytest.raises(tb.InputError, match="contact_damping: expected finite"):
        run_bridge_with_moving_masses(bridge, 1e-3, position, forces, contact_damping=np.full((4, 3), np.nan))


def test_reactions_balance_the_quasi_static_contact_load():
    """At a crawl (2 m/s on the 25 m Biggs beam, load frequency 0.04 Hz vs f1 = 4.8 Hz) inertia is
    negligible: the vertical support reactions balance the contact load m g (statics).  The
    dynamic part at this speed is below 1e-3 of m g (quasi-static amplification 1 + (v/2 f1 L)^2),
    so 0.2 % is a safe bound that a missing or doubled load would violate.  10 % damping lets the
    free vibration from the load's sudden entry decay (it would otherwise stay at ~1 %)."""
    bridge = biggs_beam(20, damping=0.1)
    m, v, dt = 5000.0, 2.0, 5e-3
    n = int(round(25.0 / v / dt))
    position = (v * (np.arange(n + 1) * dt))[:, None]
    forces = np.zeros((n + 1, 1, 4))
    forces[:, 0, :2] = m * G / 2
    supports = [0, 20]
    out = run_bridge_with_moving_masses(bridge, dt, position, forces, speed=np.full_like(position, v),
                                        contact_mass=_mass_matrix(m, 0.0, 0.75), reaction_nodes=supports,
                                        check_dt=False)  # quasi-static: the modes need not be resolved
    assert out.reactions.shape == (n + 1, 2, 6)
    vertical = out.reactions[:, :, 2].sum(axis=1)
    inner = slice(n // 5, n)  # after 2.5 s: the entry transient has decayed by exp(-0.1 * 2 pi * 4.8 * 2.5)
    np.testing.assert_allclose(vertical[inner], m * G, rtol=2e-3)


def test_element_cache_is_kept_across_passes_without_changing_results():
    """The ISI calls the moving-mass pass once per iteration: the element solves are kept with the
    bridge integrator (filled once) and a later pass gives bit-identical results; a fresh cache
    (another cap, so another cache) gives the same results too (the same arithmetic)."""
    import trainbridge.coupled as cp

    bridge = box_girder_3x32(6)
    dt, n = 1e-3, 1100  # both wheelsets cross all 96 m
    position = -1.0 + 90.0 * (np.arange(n + 1) * dt)[:, None] - np.array([0.0, 2.5])[None, :]
    forces = np.zeros((n + 1, 2, 4))
    forces[..., :2] = 6e4
    mass = _mass_matrix(2400.0, 1200.0, 0.75)
    kw = dict(speed=np.full_like(position, 90.0), contact_mass=mass, record_nodes=[9], check_dt=False)
    first = run_bridge_with_moving_masses(bridge, dt, position, forces, **kw)
    caches = cp._CACHES[bridge.integrator(dt)]
    filled = {key: c.cached_nodes for key, c in caches.items()}
    assert list(filled.values()) == [21]  # every node of the 3 x 6 track (7 per span) visited once
    second = run_bridge_with_moving_masses(bridge, dt, position, forces, **kw)
    assert {key: c.cached_nodes for key, c in caches.items()} == filled
    np.testing.assert_array_equal(second.node_displacement, first.node_displacement)
    np.testing.assert_array_equal(second.total_forces, first.total_forces)
    fresh = run_bridge_with_moving_masses(bridge, dt, position, forces, cache_bytes=cp.DEFAULT_CACHE_BYTES - 8, **kw)
    np.testing.assert_array_equal(fresh.node_displacement, first.node_displacement)
