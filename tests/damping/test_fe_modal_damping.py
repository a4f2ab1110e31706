"""Modal damping on the FE path (Bridge.set_modal_damping; the Newmark step with the low-rank
Woodbury solve) against independent references:

- the free decay of a mode (initial displacement = that mode shape) has the logarithmic decrement
  δ = 2πζ/√(1−ζ²) of its ratio (Chopra, Dynamics of Structures, 4th ed., eq. 2.2.12);
- the moving-force response equals Frýba's modal closed form of the simply supported
  Euler–Bernoulli beam (L. Frýba, Vibration of Solids and Structures under Moving Loads, 3rd ed.,
  1999, ch. 1; tests/references/analytic.py) with each mode given the ratio the model gives it;
- one Newmark step equals a dense textbook Newmark step (Chopra Table 5.4.2 in acceleration form)
  on C written out here from the definition C = C_springs + a_k K + M Φ diag(2ζω − a_k ω²) Φᵀ M.
"""

import math

import numpy as np
import pytest

import trainbridge as tb
from references.analytic import moving_force_response, simply_supported_bending_frequencies
from tolerances import ROUND_OFF

L, MU, F1_TARGET = 15.0, 15e3, 5.0
E = 3.45e10
EI = (F1_TARGET * 2 * L**2 / math.pi) ** 2 * MU
SECTION = tb.Section(E=E, nu=0.2, A=MU / 2500.0, Iy=EI / E, Iz=20 * EI / E, J=EI / E, rho=2500.0,
                     polar_inertia=2e4, name="deck")
F_VERTICAL = simply_supported_bending_frequencies(L, EI, MU, 4)  # 5, 20, 45, 80 Hz
CUTOFF = max(30.0, 1.5 * F_VERTICAL[0], F_VERTICAL[2])  # EN 1990 A2.4.4.2.1: 45 Hz


def girder(damping, elements=30):
    return tb.Bridge.girder([L], elements, SECTION, damping=damping)


def vertical_modes(bridge, n=12):
    modes = bridge.modes(n)
    return [i for i, k in enumerate(modes.kinds) if k == "vertical"], modes


def free_decay(bridge, shape, frequency, cycles=8, steps_per_period=200):
    """The modal coordinate φᵀ M u(t) of a free vibration from u = φ, v = 0 (a = −ω²φ, the
    consistent acceleration of a mode)."""
    dt = 1.0 / (frequency * steps_per_period)
    integ = bridge.integrator(dt)
    omega = 2 * math.pi * frequency
    integ.set_state(shape, np.zeros_like(shape), -omega**2 * shape)
    zero = np.zeros_like(shape)
    m = bridge.mass_matrix()
    mshape = m @ shape
    history = [float(mshape @ shape)]
    for _ in range(cycles * steps_per_period):
        integ.step(zero, zero)
        history.append(float(mshape @ integ.u))
    return np.asarray(history), dt


def decrement(q):
    """Mean logarithmic decrement over the peaks of q (peaks located by a parabola through the
    three samples around each maximum, so sampling does not enter)."""
    k = np.flatnonzero((q[1:-1] > q[:-2]) & (q[1:-1] >= q[2:])) + 1
    a, b, c = q[k - 1], q[k], q[k + 1]
    peaks = b - (a - c) ** 2 / (8 * (a - 2 * b + c))
    peaks = np.concatenate([[q[0]], peaks])  # the start is a maximum (released at rest)
    return math.log(peaks[0] / peaks[-1]) / (peaks.size - 1)


def ratio_from_decrement(delta):
    return delta / math.sqrt(4 * math.pi**2 + delta**2)  # inverse of δ = 2πζ/√(1−ζ²)


@pytest.mark.parametrize("zeta", [0.02, 0.05])
def test_free_decay_of_each_mode_has_the_given_ratio(zeta):
    """Vertical modes 1-3 (5, 20 and 45 Hz; mode 3 sits at the 45 Hz cut-off) and the first
    torsional mode decay with δ = 2πζ/√(1−ζ²) of the one ratio ζ; mode 4 (80 Hz, above the
    cut-off) with ζ·f/f_c (the stiffness-proportional part, above_cutoff="stiffness").
    Tolerance 0.3 % of ζ: average-acceleration Newmark at 200 steps per period changes the decay per
    cycle by O((ω dt)²/12) = 8e-5, peak location by a parabola adds less than 1e-4 over 8 cycles."""
    bridge = girder(zeta)
    vertical, modes = vertical_modes(bridge)
    torsional = [i for i, k in enumerate(modes.kinds) if k == "torsional"][:1]
    assert np.allclose(modes.frequencies[vertical[:4]], F_VERTICAL, rtol=2e-3)  # FE vs beam theory
    for i in vertical[:4] + torsional:
        f = modes.frequencies[i]
        expected = zeta if f <= CUTOFF * (1 + 1e-3) else zeta * f / CUTOFF
        q, _ = free_decay(bridge, modes.shapes[:, i].copy(), f)
        delta = decrement(q)
        assert delta == pytest.approx(2 * math.pi * expected / math.sqrt(1 - expected**2), rel=3e-3), (i, f)
        assert ratio_from_decrement(delta) == pytest.approx(expected, rel=3e-3), (i, f)


def test_modes_stay_uncoupled():
    """Modal damping is classical: a free vibration in mode 1 puts nothing into the other modes
    (their coordinates stay below 1e-9 of mode 1's start: round-off of the solves)."""
    bridge = girder(0.02)
    vertical, modes = vertical_modes(bridge)
    shape = modes.shapes[:, vertical[0]].copy()
    dt = 1.0 / (modes.frequencies[vertical[0]] * 100)
    integ = bridge.integrator(dt)
    integ.set_state(shape, 0 * shape, -(2 * math.pi * modes.frequencies[vertical[0]]) ** 2 * shape)
    mphi = bridge.mass_matrix() @ modes.shapes
    zero = 0 * shape
    worst = 0.0
    for _ in range(300):
        integ.step(zero, zero)
        q = modes.shapes.T @ (bridge.mass_matrix() @ integ.u)
        worst = max(worst, float(np.max(np.abs(np.delete(q, vertical[0])))))
    assert worst < 1e-9
    assert mphi.shape[0] == bridge.n_dofs


def test_rayleigh_free_decay_gives_its_formula():
    """The old default: Rayleigh 2 % at vertical modes 1 and 2 gives mode 3 (45 Hz) the ratio
    a_m/(2ω) + a_k ω/2 (3.78 % here, by the formula written out), which its free decay shows
    (tolerance as above); damping_table reports the same."""
    bridge = girder("rayleigh:0.02")
    vertical, modes = vertical_modes(bridge)
    am, ak = bridge.rayleigh_coefficients
    i = vertical[2]
    omega = 2 * math.pi * modes.frequencies[i]
    expected = am / (2 * omega) + ak * omega / 2
    # 2 % at 5 and 20 Hz: ζ(45 Hz) = 0.02 (5·20/(45·25) + 45/25) = 3.778 % (the beam's frequencies;
    # the FE ones are within 2e-3, hence the tolerance)
    assert expected == pytest.approx(0.02 * (5 * 20 / (45 * 25) + 45 / 25), rel=3e-3)
    q, _ = free_decay(bridge, modes.shapes[:, i].copy(), modes.frequencies[i])
    assert ratio_from_decrement(decrement(q)) == pytest.approx(expected, rel=3e-3)
    table = {row.mode: row for row in bridge.damping_table()}
    assert table[i + 1].ratio == pytest.approx(expected, rel=ROUND_OFF)


def test_moving_force_matches_fryba_modal_series():
    """A 100 kN force at 60 m/s over the 15 m span: midspan deflection and acceleration of the FE
    girder with 2 % modal damping against Frýba's modal closed form whose mode n has ζ_n = 2 % up
    to the 45 Hz cut-off and 2 %·f_n/f_c above it (what the model gives, stated in
    set_modal_damping), 60 modes. Deflection within 1e-4 of the peak (measured 4e-6): 30 Hermite
    elements (mode 1 frequency within 1e-7) and dt = 1e-4 s (Newmark period error (ω dt)²/12 =
    4e-5 at mode 3); acceleration within 1 % of its peak (measured 0.2 %): the mesh and dt resolve
    the modes above ~300 Hz less well, and those carry a little of a moving force's acceleration."""
    P, v, dt = 1e5, 60.0, 1e-4
    bridge = girder(0.02, elements=30)
    r = bridge.run_moving_forces([P], [0.0], speed=v, dt=dt, duration=0.5, record_nodes=[15])
    w_fe = -r.node_displacement[:, 0, 2]
    a_fe = -r.node_acceleration[:, 0, 2]
    f_n = simply_supported_bending_frequencies(L, EI, MU, 60)
    zeta_n = np.where(f_n <= CUTOFF * (1 + 1e-6), 0.02, 0.02 * f_n / CUTOFF)
    w_ref = moving_force_response(L, EI, MU, P, v, L / 2, r.time, damping=zeta_n, n_modes=60)
    assert np.max(np.abs(w_fe - w_ref)) < 1e-4 * np.max(np.abs(w_ref))
    a_ref = moving_force_response(L, EI, MU, P, v, L / 2, r.time, damping=zeta_n, n_modes=60,
                                  output="acceleration")
    assert np.max(np.abs(a_fe - a_ref)) < 1e-2 * np.max(np.abs(a_ref))


def dense_newmark_step(M, C, K, u, v, a, f_next, dt, beta=0.25, gamma=0.5):
    """Textbook Newmark (Chopra Table 5.4.2) in acceleration form, dense."""
    up = u + dt * v + dt**2 * (0.5 - beta) * a
    vp = v + dt * (1 - gamma) * a
    a1 = np.linalg.solve(M + gamma * dt * C + beta * dt**2 * K, f_next - C @ vp - K @ up)
    return up + beta * dt**2 * a1, vp + gamma * dt * a1, a1


def small_bridge(damping):
    if damping == "modal_chain":  # two identical separate spans: repeated frequencies, localised modes
        bridge = tb.Bridge.girder([L, L], 4, SECTION)
        bridge.set_modal_damping(0.03)
        return bridge
    bridge = tb.Bridge.girder([L], 6, SECTION, bearing_stiffness={"uz": 5e9})
    for node in (0, 6):  # dashpots at the bearings: C_springs
        bridge.add_spring(node, None, stiffness={"uy": 1e8}, damping={"uz": 2e6, "uy": 1e5})
    if damping == "modal":
        bridge.set_modal_damping(0.03)
    else:
        bridge.set_rayleigh_damping((5.0, 0.02), (40.0, 0.03))
    return bridge


@pytest.mark.parametrize("damping", ["modal", "modal_chain", "rayleigh"])
def test_step_matches_dense_newmark(damping):
    """50 steps under a random load from a random state against dense Newmark on
    C = C_springs + a_m M + a_k K (+ M Φ diag(2ζω − a_k ω²) Φᵀ M with the modes up to the cut-off,
    formed here from Bridge.modes, for modal damping). Both solve the same equations, so they agree
    to round-off of the solves: 1e-9 of the largest value. With Rayleigh's a_m > 0 and dashpots
    this also checks the dashpot term of the fused step (it once lacked the factor 1/s_m). On two
    identical spans the reference takes the eigen solver's modes as they come (mixing the spans in
    each repeated pair; C does not depend on the basis of a repeated frequency's space), the model
    its modes localised span by span, held sparse."""
    bridge = small_bridge(damping)
    K = bridge.stiffness_matrix().toarray()
    M = bridge.mass_matrix().toarray()
    am, ak = bridge.rayleigh_coefficients
    C = bridge.model.discrete_damping.toarray() + am * M + ak * K
    if damping != "rayleigh":
        modes = bridge.modes(bridge.n_dofs - 1)
        omega = 2 * math.pi * modes.frequencies
        kept = modes.frequencies <= bridge._modal_plan().cutoff * (1 + 1e-6)
        phi = modes.shapes[:, kept]
        C += M @ phi @ np.diag(2 * 0.03 * omega[kept] - ak * omega[kept] ** 2) @ phi.T @ M
        assert ak == pytest.approx(2 * 0.03 / (2 * math.pi * bridge._modal_plan().cutoff))
        if damping == "modal_chain":
            assert np.sum(np.isclose(modes.frequencies[kept], modes.frequencies[kept][0], rtol=1e-9)) == 2
        assert np.allclose(bridge.damping_matrix().toarray(), C, rtol=0, atol=1e-9 * np.abs(C).max())
    rng = np.random.default_rng(7)
    n = K.shape[0]
    dt = 2e-3
    u, v = 1e-4 * rng.standard_normal(n), 1e-3 * rng.standard_normal(n)
    f = 1e4 * rng.standard_normal(n)
    a = np.linalg.solve(M, f - C @ v - K @ u)
    integ = bridge.integrator(dt)
    if damping != "rayleigh":
        assert integ.modal_damping_rank == int(np.sum(kept))
        if damping == "modal_chain":
            assert integ.modal_damping_sparse
    integ.set_state(u, v, a)
    for _ in range(50):
        integ.step(f, f)
        u, v, a = dense_newmark_step(M, C, K, u, v, a, f, dt)
    for mine, ref in ((integ.u, u), (integ.v, v), (integ.a, a)):
        assert np.max(np.abs(mine - ref)) < 1e-9 * np.max(np.abs(ref))


def test_solver_is_the_full_iteration_matrix():
    """integrator.solve (what the coupled solver's contact columns use) solves with the whole
    S = M + γ dt C + β dt² K, modal part included (dense check, round-off)."""
    bridge = small_bridge("modal")
    dt = 2e-3
    integ = bridge.integrator(dt)
    S = (bridge.mass_matrix() + 0.5 * dt * bridge.damping_matrix() + 0.25 * dt**2 * bridge.stiffness_matrix()).toarray()
    b = np.random.default_rng(3).standard_normal(S.shape[0])
    assert np.allclose(S @ integ.solve(b), b, rtol=0, atol=1e-10 * np.abs(b).max())


def test_isi_equals_the_coupled_solver_with_modal_damping():
    """The two FE paths that step the bridge with vehicles: converged ISI (its bridge passes) and
    the fully coupled solver (its trial steps and S⁻¹ contact columns, both through the Woodbury
    solve) give the same discrete solution on two 20 m spans with 2 % modal damping (localised,
    sparse), two ICE3-type cars at 250 km/h on a German low-disturbance track: 1e-6 of the peaks,
    the tolerance of tests/isi/test_isi_vs_coupled.py (ISI iterated to 1e-8)."""
    bridge = tb.Bridge.girder([20.0, 20.0], 10, SECTION, damping=0.02, track_eccentricity=1.0)
    train = tb.Train(tb.Train.from_library("ice3_8car").vehicles[:2])
    track = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=300.0, dx=0.25, band=(2.0, 80.0),
                                seed=3, x_start=-150.0)
    kw = dict(track=track, approach=20.0, tail=0.3, record_nodes=[5, 16], dt=1e-3)
    isi = tb.simulate(bridge, train, 250 / 3.6, options=tb.ISIOptions(tolerance=1e-8), **kw)
    coupled = tb.simulate(bridge, train, 250 / 3.6, method="coupled", **kw)
    assert isi.iteration.converged
    assert bridge.integrator(1e-3).modal_damping_sparse
    for name in ("forces", "deck_motion", "node_displacement", "node_acceleration"):
        a, b = getattr(isi, name), getattr(coupled, name)
        assert np.abs(a - b).max() <= 1e-6 * np.abs(b).max(), name
