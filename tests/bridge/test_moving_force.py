"""Moving constant forces on simply supported girders vs Frýba's closed form (L. Frýba, Vibration of
Solids and Structures under Moving Loads, 3rd ed., 1999, ch. 1),
eccentric and lateral forces vs the torsion and lateral-bending closed forms, and reactions."""


import numpy as np
import pytest

import trainbridge as tb
from references.analytic import (
    Rayleigh,
    moving_force_response,
    moving_torque_response,
    simply_supported_bending_frequencies,
)

# docs/verification.md §1 (peer baseline): L = 32 m, EI = 3.45e10·10.947 N m², μ = 3.4e4 kg/m, P = 1.5e5 N.
L, E, IY, MU, P = 32.0, 3.45e10, 10.947, 3.4e4, 1.5e5
SECTION = tb.Section(E=E, nu=0.2, A=MU / 2500.0, Iy=IY, Iz=8 * IY, J=2 * IY, rho=2500.0, name="beam")
F1 = simply_supported_bending_frequencies(L, E * IY, MU, 2)


def girder(n_elements=40, **kwargs):
    return tb.Bridge.girder([L], n_elements, SECTION, **kwargs)


def midspan_node(bridge, n_elements=40):
    return n_elements // 2  # girder() numbers the span's nodes 0..n from x = 0


def test_peer_baseline_peak_with_rayleigh_damping():
    """docs/verification.md §1 (peer baseline): 300 km/h, Rayleigh 2 % at the analytic modes 1 and 2,
    dt = 1e-3 s, 884
    steps: the modal closed form's peak midspan deflection is 0.338563 mm (0.338554 mm sampled on
    the dt grid). A 40-element FE beam with Newmark average acceleration reached +0.002 % in the
    peers' runs; we hold 0.02 % (10x that, still 25x tighter than the issue's 0.5 %).
    The note prints α = 0.9629 s⁻¹, but 2 % at the analytic modes 1 and 2 is α = 1.028 s⁻¹ (β =
    2.49e-4 s agrees); the closed form reproduces 0.338554 mm on the grid with α = 1.028 and
    0.338871 mm with 0.9629, so the printed α is a typo and the ratio definition is used."""
    bridge = girder()
    bridge.set_rayleigh_damping((F1[0], 0.02), (F1[1], 0.02))
    am, ak = bridge.rayleigh_coefficients
    assert am == pytest.approx(1.028, rel=1e-3) and ak == pytest.approx(2.49e-4, rel=2e-3)
    r = bridge.run_moving_forces([P], [0.0], speed=300 / 3.6, dt=1e-3, duration=883e-3, record_nodes=[20])
    assert len(r.time) == 884
    peak = -r.node_displacement[:, 0, 2].min()
    assert peak == pytest.approx(0.338563e-3, rel=2e-4)


@pytest.mark.parametrize("alpha", [0.1, 0.25, 0.5, 1.0])
@pytest.mark.parametrize("zeta", [0.0, 0.02])
def test_moving_force_daf_matches_fryba(alpha, zeta):
    """DAF = peak midspan deflection / (PL³/48EI) vs Frýba's modal series for speed parameters
    α = v/(2 f1 L) from 0.1 to 1 (within 0.5 % with ≥ 20 elements and dt ≤ T1/200). Both are
    evaluated on the same time grid, so peak sampling does not enter;
    Rayleigh damping gives the reference the same per-mode ratios as the model. The whole history
    must agree too: max |w_FE − w_ref| ≤ 0.5 % of the peak."""
    v = alpha * 2 * F1[0] * L
    bridge = girder()
    if zeta:
        bridge.set_rayleigh_damping((F1[0], zeta), (F1[1], zeta))
    am, ak = bridge.rayleigh_coefficients
    dt = 1.0 / (200 * F1[0])
    duration = L / v + 2.0 / F1[0]
    r = bridge.run_moving_forces([P], [0.0], speed=v, dt=dt, duration=duration, record_nodes=[20])
    w_fe = -r.node_displacement[:, 0, 2]
    w_ref = moving_force_response(L, E * IY, MU, P, v, L / 2, r.time, damping=Rayleigh(am, ak))
    static = P * L**3 / (48 * E * IY)
    daf_fe, daf_ref = w_fe.max() / static, w_ref.max() / static
    assert daf_fe == pytest.approx(daf_ref, rel=5e-3)
    assert np.max(np.abs(w_fe - w_ref)) <= 5e-3 * w_ref.max()


def test_train_of_forces_superposes():
    """Linearity: two forces 10 m apart give the sum of the two single-force closed forms
    (Frýba's series shifted in time by 10/v), to the same 0.5 % of the peak."""
    v = 250 / 3.6
    bridge = girder()
    r = bridge.run_moving_forces([P, 0.5 * P], [0.0, 10.0], speed=v, dt=5e-4, duration=(L + 10) / v + 0.3,
                                 record_nodes=[20])
    t = r.time
    w_ref = (moving_force_response(L, E * IY, MU, P, v, L / 2, t) +
             moving_force_response(L, E * IY, MU, 0.5 * P, v, L / 2, t - 10.0 / v))
    w_fe = -r.node_displacement[:, 0, 2]
    assert np.max(np.abs(w_fe - w_ref)) <= 5e-3 * w_ref.max()


def test_eccentric_force_twists_the_girder_as_the_torsion_closed_form():
    """A vertical force at eccentricity e = 2.5 m (a double-track deck's track eccentricity) is a moving
    torque Mx = −e P (conventions.md) on a fork-supported beam: twist vs the modal closed form for
    a moving torque (torsion-shaft frequencies, Blevins 1979; the same kernel as Frýba's). The twist series
    converges like n⁻² near the load, so the peak is compared within 1 %; the vertical rail motion
    under the load is z = w + e θ (rigid offset), compared with the two closed forms within 1 % of
    its peak. Under the load itself the linear twist element cannot follow the kink of the exact
    twist inside an element: the interpolation error is at most T h/(4GJ), i.e. h/L = 2.5 % of the
    peak twist, 1.25 % at 80 elements, hence 2 % for the roll channel at the contact."""
    e, v = 2.5, 300 / 3.6
    bridge = girder(n_elements=80, track_eccentricity=e)
    sec = SECTION
    dt = 5e-4
    r = bridge.run_moving_forces([P], [0.0], speed=v, dt=dt, duration=L / v + 0.2, record_nodes=[40])
    theta_fe = r.node_displacement[:, 0, 3]
    theta_ref = moving_torque_response(L, sec.G * sec.J, sec.polar_inertia_per_length, -e * P, v, L / 2, r.time)
    k = np.argmax(np.abs(theta_ref))
    assert np.max(np.abs(theta_fe)) == pytest.approx(np.max(np.abs(theta_ref)), rel=1e-2)
    assert np.sign(theta_fe[k]) == np.sign(theta_ref[k]) == -1.0  # load on the left side rolls to the left-down
    # deck vertical motion at the moving contact (track centre): w + e·θ, Z up
    on = r.time < L / v
    x = v * r.time[on]
    w_ref = np.array([moving_force_response(L, E * IY, MU, P, v, xi, ti) for xi, ti in zip(x, r.time[on])])
    th_ref = np.array([moving_torque_response(L, sec.G * sec.J, sec.polar_inertia_per_length, -e * P, v, xi, ti)
                       for xi, ti in zip(x, r.time[on])])
    z_ref = -w_ref + e * th_ref
    z_fe = r.contact("z")[on, 0]
    assert np.max(np.abs(z_fe - z_ref)) <= 1e-2 * np.max(np.abs(z_ref))
    np.testing.assert_allclose(r.contact("roll")[on, 0], th_ref, atol=2e-2 * np.max(np.abs(th_ref)))


def test_lateral_force_bends_the_girder_laterally():
    """A lateral wheel force H (+Y) at rail-head height 0 bends the girder about its vertical axis:
    lateral displacement vs Frýba's series (1999, ch. 1) with EI_z, within 0.5 % of the
    peak; the vertical response stays zero (the planes decouple for a symmetric section)."""
    v = 200 / 3.6
    bridge = girder()
    ns = int((L / v + 0.2) / 5e-4) + 1
    t = np.arange(ns) * 5e-4
    position = (v * t)[:, None]
    forces = np.zeros((ns, 1, 4))
    forces[:, 0, 2] = forces[:, 0, 3] = 0.5 * P
    r = bridge.run_moving_loads(5e-4, position, forces, speed=np.full_like(position, v), record_nodes=[20])
    y_fe = r.node_displacement[:, 0, 1]
    y_ref = moving_force_response(L, E * SECTION.Iz, MU, P, v, L / 2, t)
    assert np.max(np.abs(y_fe - y_ref)) <= 5e-3 * y_ref.max()
    assert np.max(np.abs(r.node_displacement[:, 0, 2])) < 1e-9 * y_ref.max()


def test_reactions_carry_the_load_at_low_speed():
    """Quasi-static crossing (α ≈ 0.01): the bearing reactions (force of the support on the girder,
    +Z) are the static lever rule R_left = P(1 − x/L), R_right = P x/L, within 2 % of P (the
    dynamic part at α = 0.01 is below 1 % of the static response, Frýba 1972 ch. 1)."""
    v = 0.01 * 2 * F1[0] * L
    bridge = girder(n_elements=20)
    dt = 2e-3
    r = bridge.run_moving_forces([P], [0.0], speed=v, dt=dt, duration=L / v, reaction_nodes=[0, 20], check_dt=False)
    x = v * r.time
    np.testing.assert_allclose(r.reactions[:, 0, 2], P * (1 - x / L), atol=0.02 * P)
    np.testing.assert_allclose(r.reactions[:, 1, 2], P * x / L, atol=0.02 * P)


def test_deck_velocity_includes_the_convective_term():
    """The reported deck velocity/acceleration under a moving contact are total time derivatives
    (N q̇ + V N′ q, N q̈ + 2V N′ q̇ + V² N″ q: the chain rule along the moving contact). Checked against central
    differences of the reported displacement history, an independent O(dt²) estimate: within 0.5 % of the
    peak for the velocity and 3 % for the acceleration at dt = T1/1000. The entry of the force
    excites the high modes, whose Newmark acceleration is not the second difference of the
    displacement, so Rayleigh damping (2 %) removes them and the first tenth of the crossing is
    left out of the acceleration check; the curvature jumps of the cubic interpolant at element
    ends are what the 3 % covers."""
    v = 360 / 3.6
    bridge = girder(n_elements=40)
    bridge.set_rayleigh_damping((F1[0], 0.02), (F1[1], 0.02))
    dt = 1.0 / (1000 * F1[0])
    r = bridge.run_moving_forces([P], [0.0], speed=v, dt=dt, duration=L / v)
    z, zd, zdd = (r.contact(c)[:, 0] for c in ("z", "z_dot", "z_ddot"))
    inner = slice(2, -2)
    fd_v = np.gradient(z, dt)
    fd_a = np.gradient(fd_v, dt)
    assert np.max(np.abs(zd[inner] - fd_v[inner])) <= 5e-3 * np.max(np.abs(zd))
    # without the convective term the velocity would be off by V·w' ~ its own size
    assert np.max(np.abs(zd[inner])) > 0.5 * np.max(np.abs(fd_v))
    late = slice(len(z) // 10, -5)
    assert np.max(np.abs(zdd[late] - fd_a[late])) <= 3e-2 * np.max(np.abs(zdd[late]))
