"""Self-checks of tests/references/analytic.py against published or independently computed
numbers. Sources:

* VC = docs/verification.md (§1 Frýba moving force, §2a Biggs /
  Yang–Yau sprung mass, §7f beam frequencies);
* PB = docs/verification.md §1 (peer baseline) ("Problem" section: 32 m beam, moving force
  at 300 km/h, Frýba modal series reference);
* MD = docs/method.md §5 (3 x 32 m box girder data).

Every tolerance is stated next to the assertion with its reason.
"""

import numpy as np
import pytest
from scipy import linalg

from references.analytic import (
    GRAVITY,
    Rayleigh,
    axial_frequencies,
    biggs_sprung_mass_case,
    continuous_beam_frequencies,
    find_peak,
    modal_moving_load_series,
    moving_force_daf,
    moving_force_response,
    moving_torque_response,
    newmark_average_acceleration_free_undamped,
    rayleigh_coefficients,
    sdof_free_vibration,
    sdof_harmonic_load,
    sdof_newmark_reference,
    sdof_step_load,
    simply_supported_bending_frequencies,
    sprung_mass_on_beam_reference,
    timoshenko_simply_supported_frequencies,
    torsion_frequencies,
)
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from tolerances import ROUND_OFF

# PB "Problem": L = 32 m, EI = 3.45e10 * 10.947, m = 3.4e4 kg/m, P = 1.5e5 N, 300 km/h.
PB_L, PB_EI, PB_MU, PB_P, PB_V = 32.0, 3.45e10 * 10.947, 3.4e4, 1.5e5, 300.0 / 3.6
# VC §2a Biggs beam: L = 25 m, E = 2.87e9, I = 2.90 m^4, mu = 2303 kg/m, v = 100 km/h.
BG_L, BG_EI, BG_MU, BG_V = 25.0, 2.87e9 * 2.90, 2303.0, 100.0 / 3.6


# ----------------------------------------------------------------------------------------
# Small independent FE helpers used only as cross-checks (not references themselves)
# ----------------------------------------------------------------------------------------


def _fe_bar_frequencies(L, stiffness, inertia, n_el, fixed=("left", "right"), n_modes=4):
    """Linear two-node elements for inertia*u_tt = stiffness*u_xx, consistent mass. Lowest
    n_modes frequencies in Hz (sparse shift-invert Lanczos; the matrices are tridiagonal)."""
    from scipy.sparse import diags
    from scipy.sparse.linalg import eigsh

    h = L / n_el
    main = np.full(n_el + 1, 2.0)
    main[[0, -1]] = 1.0
    K = diags([-np.ones(n_el), main, -np.ones(n_el)], [-1, 0, 1]) * (stiffness / h)
    M = diags([np.ones(n_el), 2 * main, np.ones(n_el)], [-1, 0, 1]) * (inertia * h / 6.0)
    keep = np.ones(n_el + 1, bool)
    if "left" in fixed:
        keep[0] = False
    if "right" in fixed:
        keep[-1] = False
    K, M = K.tocsr()[keep][:, keep], M.tocsr()[keep][:, keep]
    w2 = np.sort(eigsh(K.tocsc(), k=n_modes, M=M.tocsc(), sigma=0.0, which="LM", return_eigenvectors=False))
    return np.sqrt(w2) / (2 * np.pi)


# ----------------------------------------------------------------------------------------
# 1. Frequencies of uniform members
# ----------------------------------------------------------------------------------------


def test_bending_frequency_biggs_beam_matches_note():
    """VC §2a derived values: omega_1 = 30.020 rad/s (f_1 = 4.778 Hz) for the Biggs beam."""
    f = simply_supported_bending_frequencies(BG_L, BG_EI, BG_MU, 3)
    # The note prints 5 significant digits: half a unit in the last digit is 1.7e-5 relative.
    assert 2 * np.pi * f[0] == pytest.approx(30.020, rel=2e-5)
    assert f[0] == pytest.approx(4.778, abs=5e-4)  # printed to 3 decimals
    # n^2 law, exact in floating point up to rounding.
    np.testing.assert_allclose(f / f[0], [1.0, 4.0, 9.0], rtol=1e-14)


def test_bending_frequency_32m_girders():
    """PB: the 32 m problem has f_1 = 5.11 Hz ("f1 = 21.7 Hz, not 5.11").
    MD §5: A*rho = 22.2 t/m with I = 10.947 m^4 gives f_1 ~ 6.3 Hz; 5.12 Hz needs ~34 t/m.
    VC §6: E = 3.45e10, I = 12.744 m^4, mu = 29 720 kg/m gives f_1 ~ 5.9 Hz."""
    f1 = simply_supported_bending_frequencies(PB_L, PB_EI, PB_MU, 1)[0]
    assert f1 == pytest.approx(5.11, abs=0.005)  # printed to 2 decimals
    f1_bare = simply_supported_bending_frequencies(32.0, 3.45e10 * 10.947, 2500 * 8.8889, 1)[0]
    assert f1_bare == pytest.approx(6.3, abs=0.05)  # printed to 1 decimal ("~6.3")
    f1_vc6 = simply_supported_bending_frequencies(32.0, 3.45e10 * 12.744, 29720.0, 1)[0]
    assert f1_vc6 == pytest.approx(5.9, abs=0.05)  # printed to 1 decimal ("~5.9")


def test_torsion_and_axial_frequencies_against_fe_wave_equation():
    """VC §7f torsion formula f_Tn = n/(2L) sqrt(GJ/rho Ip), and the axial bar formulas, against
    an independent linear-element FE of the wave equation (MD §5 girder section values:
    G = E/(2(1+nu)), J = 22.650 m^4, rho Ip = 2500 (10.947 + 86.216) kg m^2/m)."""
    L, G, J = 32.0, 3.45e10 / 2.4, 22.650
    rIp = 2500.0 * (10.947 + 86.216)
    fT = torsion_frequencies(L, G * J, rIp, 4)
    fe = _fe_bar_frequencies(L, G * J, rIp, 800)
    # Linear elements with consistent mass overestimate omega by (k h)^2/24 relative; for mode 4
    # with h = L/800 that is 1.0e-4, so 2e-4 is a fair bound.
    np.testing.assert_allclose(fe, fT, rtol=2e-4)
    assert np.all(fe >= fT)  # consistent mass FE is an upper bound (Rayleigh–Ritz)

    EA, mu = 3.45e10 * 8.8889, 2500 * 8.8889
    ff = axial_frequencies(L, EA, mu, 3, ends="fixed-free")
    np.testing.assert_allclose(_fe_bar_frequencies(L, EA, mu, 800, fixed=("left",), n_modes=3), ff, rtol=2e-4)
    fx = axial_frequencies(L, EA, mu, 3, ends="fixed-fixed")
    np.testing.assert_allclose(_fe_bar_frequencies(L, EA, mu, 800, n_modes=3), fx, rtol=2e-4)


# ----------------------------------------------------------------------------------------
# 4. Moving force (Frýba)
# ----------------------------------------------------------------------------------------


def _fryba_undamped_series(L, EI, mu, P, v, x, t, n_modes):
    """VC §1 Frýba's undamped series (forced phase only), written independently of the kernel:
    w = v0 sum [sin(n Omega1 t) - (alpha/n) sin(omega_n t)] sin(n pi x/L) / [n^2 (n^2 - alpha^2)]."""
    n = np.arange(1, n_modes + 1)[:, None]
    w1 = (np.pi / L) ** 2 * np.sqrt(EI / mu)
    Om1 = np.pi * v / L
    alpha = Om1 / w1
    v0 = 2 * P * L**3 / (np.pi**4 * EI)
    terms = (np.sin(n * Om1 * t) - alpha / n * np.sin(n**2 * w1 * t)) / (n**2 * (n**2 - alpha**2))
    return v0 * np.sum(terms * np.sin(n * np.pi * x / L), axis=0)


def test_peer_baseline_rayleigh_peak():
    """PB: peak midspan deflection 0.338563 mm at t = 0.1585 s, with Rayleigh damping 2 % at the
    analytic modes 1 and 2 (odd modes to n = 199, zeta_n > 1 for n >= 16 handled).

    Note: PB also prints alpha = 0.9629 1/s, beta = 2.49e-4 s. Its beta matches 2 % at modes 1
    and 2, but its alpha does not (that gives 1.0279 1/s); the printed peak is reproduced with
    the coefficients that really give 2 % at modes 1 and 2 (with alpha = 0.9629 the peak is
    0.338880 mm, +0.09 %). See test_peer_baseline_printed_alpha_is_inconsistent."""
    w1 = (np.pi / PB_L) ** 2 * np.sqrt(PB_EI / PB_MU)
    ray = rayleigh_coefficients(w1, 4 * w1, 0.02)
    assert ray.a_k == pytest.approx(2.49e-4, abs=5e-8)  # PB prints beta to 3 digits
    zeta = ray.zeta((np.arange(1, 201) * np.pi / PB_L) ** 2 * np.sqrt(PB_EI / PB_MU))
    assert zeta[14] < 1.0 < zeta[15]  # PB: zeta_n > 1 for n >= 16, so the over-damped path is used

    def w_mid(t):
        return moving_force_response(PB_L, PB_EI, PB_MU, PB_P, PB_V, PB_L / 2, t, damping=ray)

    tp, wp = find_peak(w_mid, 0.0, 0.884, n_grid=8841)
    # PB prints 6 significant digits and states convergence to 1e-7: allow 1.5e-6 mm (half a
    # unit of the last printed digit plus margin).
    assert wp * 1e3 == pytest.approx(0.338563, abs=1.5e-6)
    assert tp == pytest.approx(0.1585, abs=1e-4)  # PB prints the time to 0.1 ms
    # PB: "the same series sampled on the dt grid (dt = 1e-3 s): 0.338554 mm".
    assert w_mid(np.arange(885) * 1e-3).max() * 1e3 == pytest.approx(0.338554, abs=1.5e-6)
    # Static value P L^3 / 48 EI = 0.271135 mm and DAF = 1.249 (PB).
    assert PB_P * PB_L**3 / (48 * PB_EI) * 1e3 == pytest.approx(0.271135, abs=1e-6)
    daf, _ = moving_force_daf(PB_L, PB_EI, PB_MU, PB_V, damping=ray)
    assert daf == pytest.approx(1.249, abs=5e-4)  # printed to 3 decimals


def test_peer_baseline_printed_alpha_is_inconsistent():
    """Documents the PB discrepancy: its printed alpha = 0.9629 does not reproduce its own peak."""
    wp = moving_force_response(PB_L, PB_EI, PB_MU, PB_P, PB_V, PB_L / 2, np.linspace(0.155, 0.162, 701),
                               damping=Rayleigh(0.9629, 2.49e-4)).max()
    assert abs(wp * 1e3 - 0.338563) > 2e-4  # 0.33888 mm: differs in the 4th digit


def test_peer_baseline_modal_2pct_peak():
    """PB: "2 % modal damping on every mode instead of Rayleigh: 0.338634 mm"."""
    _, wp = find_peak(lambda t: moving_force_response(PB_L, PB_EI, PB_MU, PB_P, PB_V, PB_L / 2, t,
                                                      damping=0.02), 0.0, 0.884, n_grid=8841)
    assert wp * 1e3 == pytest.approx(0.338634, abs=1.5e-6)  # 6 printed digits, as above


def test_biggs_moving_force_daf():
    """VC §2a table: "same speed, moving force only, no interaction: DAF 1.0864" (Biggs beam,
    undamped, 100 km/h = 27.777... m/s). The note prints 5 significant digits, so +-5e-5.
    (With the note's rounded 27.78 m/s the DAF is 1.08647, which would round to 1.0865: the note's
    number was evidently computed with v = 100/3.6 exactly.)"""
    daf, tp = moving_force_daf(BG_L, BG_EI, BG_MU, BG_V)
    assert daf == pytest.approx(1.0864, abs=5e-5)
    assert 0.0 < tp < BG_L / BG_V  # at this low speed (alpha = 0.116) the peak is in the forced phase


@pytest.mark.parametrize("alpha", [0.1, 0.5, 1.3])
def test_undamped_matches_fryba_series(alpha):
    """VC §1: for zeta = 0 the modal closed form reduces to Frýba's series. Both are summed over
    the same 60 modes (plain sum, no static correction), so they must agree to rounding (1e-12
    of the peak)."""
    L, EI, mu, P = 20.0, 5e9, 1.2e4, 1e5
    w1 = (np.pi / L) ** 2 * np.sqrt(EI / mu)
    v = alpha * w1 * L / np.pi
    x = np.array([0.3 * L, 0.5 * L, 0.77 * L])
    t = np.linspace(0, L / v, 1001)
    ref = np.array([_fryba_undamped_series(L, EI, mu, P, v, xi, t, 60) for xi in x])
    got = moving_force_response(L, EI, mu, P, v, x, t, damping=0.0, n_modes=60, quasi_static_correction=False)
    np.testing.assert_allclose(got, ref, rtol=0, atol=ROUND_OFF * np.abs(ref).max())


def test_undamped_resonance_limit_exact():
    """VC §1: at alpha = 1 the n = 1 term needs the limit (or zeta = 1e-9). The kernel's exact
    resonant branch must agree with a tiny-damping evaluation to O(zeta) (~1e-8 relative)."""
    L, EI, mu = 20.0, 5e9, 1.2e4
    w1 = (np.pi / L) ** 2 * np.sqrt(EI / mu)
    v = w1 * L / np.pi
    t = np.linspace(0, 2 * L / v, 801)
    a = moving_force_response(L, EI, mu, 1e5, v, L / 2, t, damping=0.0, n_modes=50)
    b = moving_force_response(L, EI, mu, 1e5, v, L / 2, t, damping=1e-9, n_modes=50)
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-7 * np.abs(a).max())


def test_kernel_against_ode_integration_all_damping_regimes():
    """Exactness of the modal kernel for under-, critically and over-damped modes: compare with
    scipy solve_ivp (DOP853, rtol 1e-12) of the modal ODE through entry, exit and free phase.
    The integrator's error at these tolerances is ~1e-10 of the peak, so 1e-8 is safe."""
    from scipy.integrate import solve_ivp

    omega = np.array([10.0, 10.0, 10.0, 10.0, 50.0])
    zeta = np.array([0.0, 0.3, 1.0, 3.0, 1.0 + 1e-9])
    F = np.array([1.0, 2.0, -1.0, 5.0, 3.0])
    Omega = np.array([4.0, 10.0, 7.0, 2.0, 9.0])
    t_exit = 1.3
    t = np.linspace(0, 3.0, 301)
    got = modal_moving_load_series(omega, zeta, F, Omega, t_exit, t)
    got_v = modal_moving_load_series(omega, zeta, F, Omega, t_exit, t, order=1)
    got_a = modal_moving_load_series(omega, zeta, F, Omega, t_exit, t, order=2)
    for i in range(omega.size):
        def rhs(s, y, i=i):
            f = F[i] * np.sin(Omega[i] * s) if s <= t_exit else 0.0
            return [y[1], f - 2 * zeta[i] * omega[i] * y[1] - omega[i] ** 2 * y[0]]

        s1 = solve_ivp(rhs, (0, t_exit), [0, 0], method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)
        s2 = solve_ivp(rhs, (t_exit, 3.0), s1.y[:, -1], method="DOP853", rtol=1e-12, atol=1e-14,
                       dense_output=True)
        ref = np.where(t <= t_exit, s1.sol(np.minimum(t, t_exit)), s2.sol(np.maximum(t, t_exit)))
        scale = np.abs(ref[0]).max()
        np.testing.assert_allclose(got[i], ref[0], rtol=0, atol=1e-8 * scale)
        np.testing.assert_allclose(got_v[i], ref[1], rtol=0, atol=1e-8 * np.abs(ref[1]).max())
        acc_ref = np.array([rhs(s, y)[1] for s, y in zip(t, ref.T)])
        np.testing.assert_allclose(got_a[i], acc_ref, rtol=0, atol=1e-8 * np.abs(acc_ref).max())


def test_moving_force_shapes_and_zero_before_entry():
    """API contract: result shape = shape(x) + shape(t); zero for t < 0; static limit at low speed.
    The quasi-static limit v -> 0: w(L/2) with the load at midspan -> P L^3/(48 EI); at
    alpha = 1e-3 the dynamic part is O(alpha) ~ 1e-3 relative, so 3e-3 is the bound."""
    L, EI, mu, P = 20.0, 5e9, 1.2e4, 1e5
    w1 = (np.pi / L) ** 2 * np.sqrt(EI / mu)
    v = 1e-3 * w1 * L / np.pi
    x = np.linspace(0, L, 5)
    t = np.array([-1.0, 0.5 * L / v])
    w = moving_force_response(L, EI, mu, P, v, x, t, damping=0.05)
    assert w.shape == (5, 2)
    assert np.all(w[:, 0] == 0.0)
    assert w[2, 1] == pytest.approx(P * L**3 / (48 * EI), rel=3e-3)
    assert moving_force_response(L, EI, mu, P, v, L / 2, 0.1).shape == ()


# ----------------------------------------------------------------------------------------
# 5. Moving torque
# ----------------------------------------------------------------------------------------


def test_moving_torque_quasi_static_and_kernel_sharing():
    """A slowly moving torque T at x = a on a fork-supported bar gives the static twist
    theta(x) = T x (L - a) / (GJ L) for x <= a (statics of a bar fixed at both ends).
    v/c = 1e-3 with 2 % damping: the dynamic part was measured at ~2e-5 relative (it does not
    change between 200 and 2000 modes), so 1e-4. Checked at the load point itself, where the
    plain sum is ~2e-3 low at 200 modes and the static-corrected sum is converged."""
    L, GJ, rIp, T = 32.0, 1.4375e10 * 22.65, 2.43e5, 1.5e5 * 2.5
    c = np.sqrt(GJ / rIp)
    v = 1e-3 * c
    for x in (L / 4, L / 2):
        th = moving_torque_response(L, GJ, rIp, T, v, x, 0.5 * L / v, damping=0.02)
        assert th == pytest.approx(T * x * (L / 2) / (GJ * L), rel=1e-4)
    plain = moving_torque_response(L, GJ, rIp, T, v, L / 2, 0.5 * L / v, damping=0.02,
                                   quasi_static_correction=False)
    assert plain == pytest.approx(T * (L / 2) ** 2 / (GJ * L), rel=3e-3)  # n^-2 tail ~ 2e-3
    # Same kernel: mapping omega_n, F_n by hand gives the same numbers to rounding.
    n = np.arange(1, 51)
    om = n * np.pi / L * c
    v2 = 90.0
    t = np.linspace(0, 1.0, 50)
    q = modal_moving_load_series(om, 0.01 * np.ones(50), 2 * T / (rIp * L) * np.ones(50), n * np.pi * v2 / L,
                                 L / v2, t)
    ref = np.sin(n * np.pi * 0.3) @ q
    got = moving_torque_response(L, GJ, rIp, T, v2, 0.3 * L, t, damping=0.01, n_modes=50,
                                 quasi_static_correction=False)
    np.testing.assert_allclose(got, ref, rtol=1e-13, atol=1e-13 * np.abs(ref).max())


def test_quasi_static_correction_is_the_same_series():
    """The mode-acceleration form only rearranges the series: for bending at 200 modes the plain
    and corrected sums differ by the plain sum's n^-4 tail (~1.4e-8 of the peak measured), and
    the corrected sum with 50 modes equals the plain one with 3000 modes to ~1e-9."""
    L, EI, mu, P, v = PB_L, PB_EI, PB_MU, PB_P, PB_V
    x = np.array([5.0, 16.0, 27.0])
    t = np.linspace(-0.05, 0.8, 300)
    a = moving_force_response(L, EI, mu, P, v, x, t, damping=0.02)
    b = moving_force_response(L, EI, mu, P, v, x, t, damping=0.02, quasi_static_correction=False)
    np.testing.assert_allclose(a, b, rtol=0, atol=5e-8 * np.abs(a).max())
    c = moving_force_response(L, EI, mu, P, v, x, t, damping=0.02, n_modes=50)
    d = moving_force_response(L, EI, mu, P, v, x, t, damping=0.02, n_modes=3000, quasi_static_correction=False)
    np.testing.assert_allclose(c, d, rtol=0, atol=1e-9 * np.abs(d).max())


# ----------------------------------------------------------------------------------------
# 2. Timoshenko beam
# ----------------------------------------------------------------------------------------


def test_timoshenko_roots_solve_the_2x2_eigenproblem():
    """Both branches must be the eigenvalues of the 2x2 problem (K - omega^2 M)[W, Psi] = 0 that
    sin/cos mode shapes give (Timoshenko 1921), solved here by scipy.linalg.eigh instead of the
    quadratic formula. Deep steel-like section so shear matters; rounding only: rtol 1e-10."""
    L, E, G, rho, kap = 4.0, 2.1e11, 8.1e10, 7850.0, 5.0 / 6.0
    b, h = 0.3, 0.6
    A, I = b * h, b * h**3 / 12
    f = timoshenko_simply_supported_frequencies(L, E, G, A, I, rho, kap, 8, branch="both")
    for n in range(1, 9):
        k = n * np.pi / L
        kGA = kap * G * A
        K = np.array([[kGA * k**2, -kGA * k], [-kGA * k, E * I * k**2 + kGA]])
        M = np.diag([rho * A, rho * I])
        ref = np.sqrt(linalg.eigh(K, M, eigvals_only=True)) / (2 * np.pi)
        np.testing.assert_allclose(f[n - 1], ref, rtol=1e-10)
    np.testing.assert_array_equal(f[:, 0], timoshenko_simply_supported_frequencies(L, E, G, A, I, rho, kap, 8))


def test_timoshenko_limits():
    """(i) G -> infinity: the Rayleigh beam omega^2 = EI k^4 / (rho A + rho I k^2) (rotary inertia
    only; Rayleigh, Theory of Sound); with G = 1e25 the shear term is 1e-13 relative, so 1e-10.
    (ii) Slender beam: Timoshenko's first-order correction
    omega/omega_EB = 1 - (1/2)(n pi r / L)^2 (1 + E/(kappa G)), r^2 = I/A; the neglected terms are
    O(eps^2) with eps = (n pi r/L)^2 (1 + E/kappa G) <= 3.4e-3 here, so the computed correction
    1 - f/f_EB must equal eps/2 to a relative 3 eps (this checks the first-order shear and
    rotary-inertia coefficients, not just closeness to Euler–Bernoulli)."""
    L, E, rho, kap = 30.0, 3.45e10, 2500.0, 0.6
    A, I = 8.8889, 10.947  # MD §5 32 m box section (any section would do)
    n = np.arange(1, 6)
    k = n * np.pi / L
    f_ray = np.sqrt(E * I * k**4 / (rho * A + rho * I * k**2)) / (2 * np.pi)
    np.testing.assert_allclose(timoshenko_simply_supported_frequencies(L, E, 1e25, A, I, rho, kap, 5), f_ray,
                               rtol=1e-10)
    Ls = 400.0
    G = E / 2.4
    f_eb = simply_supported_bending_frequencies(Ls, E * I, rho * A, 3)
    eps = (np.arange(1, 4) * np.pi * np.sqrt(I / A) / Ls) ** 2 * (1 + E / (kap * G))
    f_t = timoshenko_simply_supported_frequencies(Ls, E, G, A, I, rho, kap, 3)
    np.testing.assert_allclose(1 - f_t / f_eb, eps / 2, rtol=3 * eps.max())


# ----------------------------------------------------------------------------------------
# 3. Continuous beams
# ----------------------------------------------------------------------------------------


def _fe_hermite_continuous(spans, EI, mu, n_el_per_span, n_modes):
    """Independent Hermite-cubic FE (consistent mass) of a continuous beam, w = 0 at supports."""
    nodes = [0.0]
    props = []
    for l, ei, m in zip(spans, EI, mu):
        h = l / n_el_per_span
        for _ in range(n_el_per_span):
            nodes.append(nodes[-1] + h)
            props.append((h, ei, m))
    nn = len(nodes)
    K = np.zeros((2 * nn, 2 * nn))
    M = np.zeros_like(K)
    for e, (h, ei, m) in enumerate(props):
        ke = ei / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                                   [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
        me = m * h / 420 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                                     [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
        d = slice(2 * e, 2 * e + 4)
        K[d, d] += ke
        M[d, d] += me
    support_nodes = np.arange(0, nn, n_el_per_span)
    keep = np.ones(2 * nn, bool)
    keep[2 * support_nodes] = False
    w2 = linalg.eigh(K[np.ix_(keep, keep)], M[np.ix_(keep, keep)], eigvals_only=True,
                     subset_by_index=[0, n_modes - 1])
    return np.sqrt(w2) / (2 * np.pi)


def test_continuous_two_equal_spans():
    """Two equal spans, pinned ends (Blevins, Formulas for Natural Frequency and Mode Shape, and
    the brief): mode 1 is the single-span f_1 (antisymmetric, the middle support acts as a hinge);
    mode 2 is the clamped–pinned span, lambda = beta L = 3.9266 (root of tan x = tanh x), which
    is recomputed here with brentq to full precision. Both to rtol 1e-10 (bisection tolerance
    1e-13; the clamped–pinned root is exact)."""
    L, EI, mu = 32.0, 3.45e10 * 10.947, 3.4e4
    f = continuous_beam_frequencies([L, L], EI, mu, 4)
    f_ss = simply_supported_bending_frequencies(L, EI, mu, 2)
    lam_cp = brentq(lambda x: np.tan(x) - np.tanh(x), 3.5, 4.5)
    assert lam_cp == pytest.approx(3.9266, abs=5e-5)  # the printed 4-decimal value
    f_cp = lam_cp**2 / (2 * np.pi * L**2) * np.sqrt(EI / mu)
    np.testing.assert_allclose(f[:2], [f_ss[0], f_cp], rtol=1e-10)
    assert f[2] == pytest.approx(f_ss[1], rel=1e-10)  # next antisymmetric mode = single-span f_2


def test_continuous_single_span_and_clamped_limits():
    """One span: the n^2 law of simply supported beams (VC §7f), rtol 1e-11 (bisection 1e-13).
    Clamped–clamped span: no rotational DOF remains, only the Wittrick–Williams J0 count, roots
    of cos x cosh x = 1: 4.7300, 7.8532, 10.9956 (Blevins Table 8-1, printed to 4 decimals)."""
    L, EI, mu = 25.0, 8.323e9, 2303.0
    np.testing.assert_allclose(continuous_beam_frequencies([L], EI, mu, 6),
                               simply_supported_bending_frequencies(L, EI, mu, 6), rtol=1e-11)
    f = continuous_beam_frequencies([L], 1.0, 1.0, 3, ends=("clamped", "clamped"))
    lam = np.sqrt(2 * np.pi * f * L**2)
    np.testing.assert_allclose(lam, [4.7300, 7.8532, 10.9956], atol=5e-5)


def test_continuous_three_equal_spans_tabulated():
    """Three equal spans, pinned ends: beta L = 3.142, 3.556, 4.297, 6.283, 6.707, 7.430
    (Blevins, Formulas for Natural Frequency and Mode Shape, 1979, table for beams on equally
    spaced supports; quoted from memory, not checked against the book). The exact values are
    4.29753 and 6.70760, so the third decimal of the remembered table is truncated, not rounded:
    atol 1e-3. The authoritative independent check is the FE comparison below."""
    f = continuous_beam_frequencies([1.0, 1.0, 1.0], 1.0, 1.0, 6)
    lam = np.sqrt(2 * np.pi * f)
    np.testing.assert_allclose(lam, [3.142, 3.556, 4.297, 6.283, 6.707, 7.430], atol=1e-3)


def test_continuous_unequal_spans_against_fe():
    """Unequal spans with different EI and mu per span against an independent Hermite FE with
    40 elements per span: the cubic FE frequency error is O((k h)^4), ~1e-6 for the 6th mode here,
    so rtol 1e-5, and the FE (consistent mass, Rayleigh–Ritz) must lie above the exact values."""
    spans, EI, mu = [20.0, 32.0, 24.0], [1.0e10, 2.0e10, 1.5e10], [1.0e4, 1.5e4, 1.2e4]
    exact = continuous_beam_frequencies(spans, EI, mu, 6)
    fe = _fe_hermite_continuous(spans, EI, mu, 40, 6)
    np.testing.assert_allclose(fe, exact, rtol=1e-5)
    assert np.all(fe >= exact * (1 - 1e-12))


# ----------------------------------------------------------------------------------------
# 6. SDOF
# ----------------------------------------------------------------------------------------


def _ivp_sdof(m, c, k, f, u0, v0, t):
    sol = solve_ivp(lambda s, y: [y[1], (f(s) - c * y[1] - k * y[0]) / m], (0, t[-1]), [u0, v0],
                    method="DOP853", rtol=1e-12, atol=1e-15, t_eval=t)
    return sol.y


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.7])
def test_sdof_closed_forms_against_ode(zeta):
    """Chopra's closed forms (free, step, harmonic from rest) against solve_ivp DOP853 at
    rtol 1e-12: the integration error is ~1e-11 of the amplitude, so atol 1e-9 x amplitude."""
    m, k = 2.0, 800.0
    c = 2 * zeta * np.sqrt(k * m)
    t = np.linspace(0, 3.0, 601)
    u, ud, udd = sdof_free_vibration(m, c, k, 0.01, -0.3, t)
    ref = _ivp_sdof(m, c, k, lambda s: 0.0, 0.01, -0.3, t)
    np.testing.assert_allclose(u, ref[0], atol=1e-9 * np.abs(ref[0]).max())
    np.testing.assert_allclose(ud, ref[1], atol=1e-9 * np.abs(ref[1]).max())
    u, ud, udd = sdof_step_load(m, c, k, 50.0, t)
    ref = _ivp_sdof(m, c, k, lambda s: 50.0, 0.0, 0.0, t)
    np.testing.assert_allclose(u, ref[0], atol=1e-9 * np.abs(ref[0]).max())
    np.testing.assert_allclose(ud, ref[1], atol=1e-9 * np.abs(ref[1]).max())
    for W in (7.0, 20.0, 31.0):  # below, at (undamped: exact resonance branch), above omega = 20
        u, ud, udd = sdof_harmonic_load(m, c, k, 50.0, W, t)
        ref = _ivp_sdof(m, c, k, lambda s: 50.0 * np.sin(W * s), 0.0, 0.0, t)
        np.testing.assert_allclose(u, ref[0], atol=1e-9 * np.abs(ref[0]).max())
        np.testing.assert_allclose(ud, ref[1], atol=1e-9 * np.abs(ref[1]).max())
        np.testing.assert_allclose(m * udd + c * ud + k * u, 50.0 * np.sin(W * t), atol=1e-9 * 50)
    # Superposition in the dispatcher.
    uu = sdof_newmark_reference(m, c, k, t, u0=0.01, v0=-0.3, load="step", F0=50.0)[0]
    np.testing.assert_allclose(uu, sdof_free_vibration(m, c, k, 0.01, -0.3, t)[0] + sdof_step_load(m, c, k, 50.0, t)[0],
                               rtol=0, atol=1e-15)


def test_sdof_textbook_values():
    """Textbook facts (Chopra ch. 3-4): undamped step load peaks at exactly 2 F0/k at t = T/2;
    damped steady-state amplitude (F0/k)/sqrt((1-r^2)^2 + (2 zeta r)^2), reached once the
    transient exp(-zeta w t) has decayed (here e^-40 at the end): rtol 1e-9."""
    m, k, F0 = 2.0, 800.0, 50.0
    w = np.sqrt(k / m)
    u = sdof_step_load(m, 0.0, k, F0, np.array([np.pi / w]))[0]
    assert u[0] == pytest.approx(2 * F0 / k, rel=1e-14)
    zeta, W = 0.1, 13.0
    c = 2 * zeta * np.sqrt(k * m)
    r = W / w
    t = np.linspace(20.0, 20.0 + 2 * np.pi / W, 20001)
    amp = np.abs(sdof_harmonic_load(m, c, k, F0, W, t)[0]).max()
    assert amp == pytest.approx(F0 / k / np.sqrt((1 - r**2) ** 2 + (2 * zeta * r) ** 2), rel=1e-7)  # grid 1e-8


def test_newmark_discrete_closed_form_matches_a_newmark_loop():
    """Hughes §9.3: average acceleration = trapezoidal rule = rotation by 2 arctan(w dt/2).
    A plain Newmark (gamma 1/2, beta 1/4) loop written here must match it to rounding (1e-12)."""
    w, u0, v0, dt, nst = 20.0, 0.01, -0.3, 0.02, 500
    u_ref, v_ref, ratio = newmark_average_acceleration_free_undamped(w, u0, v0, dt, nst)
    u, v = np.empty(nst + 1), np.empty(nst + 1)
    u[0], v[0] = u0, v0
    a = -w * w * u0
    for j in range(nst):
        keff = w * w + 4 / dt**2
        un = (4 / dt**2 * u[j] + 4 / dt * v[j] + a) / keff
        an = 4 / dt**2 * (un - u[j]) - 4 / dt * v[j] - a
        v[j + 1] = v[j] + dt / 2 * (a + an)
        u[j + 1], a = un, an
    np.testing.assert_allclose(u, u_ref, atol=ROUND_OFF * abs(u_ref).max())
    np.testing.assert_allclose(v, v_ref, atol=ROUND_OFF * abs(v_ref).max())
    assert ratio == pytest.approx(0.2 / np.arctan(0.2), rel=1e-15)


# ----------------------------------------------------------------------------------------
# 7. Sprung mass (Biggs / Yang–Yau), monolithic ODE
# ----------------------------------------------------------------------------------------

BIGGS = biggs_sprung_mass_case()
BIGGS_STATIC = 5750.0 * GRAVITY * 25.0**3 / (48 * BIGGS["EI"])


def test_biggs_static_deflection():
    """VC §2a: static midspan deflection under m_v g at midspan = 2.2062 mm (g = 9.81; printed
    to 5 significant digits)."""
    assert BIGGS_STATIC * 1e3 == pytest.approx(2.2062, abs=5e-5)


def test_biggs_sprung_mass_20_modes():
    """VC §2a COMPUTED (DOP853, rtol 1e-10, 20 modes): max midspan deflection 2.4073 mm at
    t = 0.371 s; DAF 1.0912; max |sprung-mass acceleration| 0.1480 m/s^2, upward, at 0.448 s;
    max sprung-mass displacement 2.590 mm at 0.425 s. Tolerances: half a unit of the printed
    digit (values are from the same kind of computation, so they must agree to print precision),
    times to the printed 1 ms (+-0.5 ms plus peak-refinement margin -> 1e-3)."""
    r = sprung_mass_on_beam_reference(**BIGGS, n_modes=20)
    tw, wmax = r.peak("w_mid")
    assert wmax * 1e3 == pytest.approx(2.4073, abs=5e-5)
    assert tw == pytest.approx(0.371, abs=1e-3)
    assert wmax / BIGGS_STATIC == pytest.approx(1.0912, abs=5e-5)
    ta, amax = r.peak("z_acc", absolute=True)
    assert amax < 0  # upward (downward positive)
    assert -amax == pytest.approx(0.1480, abs=5e-5)
    assert ta == pytest.approx(0.448, abs=1e-3)
    tz, zmax = r.peak("z")
    assert zmax * 1e3 == pytest.approx(2.590, abs=5e-4)
    assert tz == pytest.approx(0.425, abs=1e-3)
    # Contact force starts at the static wheel load and stays compressive.
    assert r.contact_force[0] == pytest.approx(5750.0 * GRAVITY, rel=1e-14)
    assert r.contact_force.min() > 0


def test_biggs_sprung_mass_1_mode():
    """VC §2a, 1-mode values in brackets: 2.3839 mm, DAF 1.0806, sprung-mass acc 0.1836 m/s^2
    (half a unit of the printed digit)."""
    r = sprung_mass_on_beam_reference(**BIGGS, n_modes=1)
    _, wmax = r.peak("w_mid")
    assert wmax * 1e3 == pytest.approx(2.3839, abs=5e-5)
    assert wmax / BIGGS_STATIC == pytest.approx(1.0806, abs=5e-5)
    _, amax = r.peak("z_acc", absolute=True)
    assert abs(amax) == pytest.approx(0.1836, abs=5e-5)


@pytest.mark.parametrize("n_modes, expected", [(1, 0.273), (3, 0.352), (10, 0.405), (20, 0.413)])
def test_biggs_midspan_acceleration_by_mode_count(n_modes, expected):
    """VC §2a: max midspan acceleration 0.273 / 0.352 / 0.405 / 0.413 m/s^2 for 1/3/10/20 modes.
    The 20-mode value computed here is 0.41388 (refined peak), i.e. it rounds to 0.414: the note
    probably sampled a grid, which can miss the sharp high-mode peak by ~1e-3. Tolerance 1.5e-3
    (the note's own tolerance for midspan acceleration is 5 %)."""
    r = sprung_mass_on_beam_reference(**BIGGS, n_modes=n_modes)
    _, a = r.peak("a_mid", absolute=True)
    assert abs(a) == pytest.approx(expected, abs=1.5e-3)


@pytest.mark.slow  # 17 s in the full suite on the loaded 2-core machine (load ~7)
@pytest.mark.parametrize("damping", [0.0, Rayleigh(0.6, 2e-4)])
def test_soft_sprung_mass_reduces_to_moving_force(damping):
    """Cross-check of two independent code paths: with a very soft spring (k_v = 1 N/m) the
    sprung mass barely moves and the contact force is m_v g to ~1e-7 relative, so the ODE
    solution must equal the closed-form moving force (function 4, same 8 modes, same bridge
    damping, undamped and Rayleigh) to ~1e-7 of the peak; 1e-6 allows the ODE tolerance."""
    c = dict(BIGGS, k_v=1.0)
    r = sprung_mass_on_beam_reference(**c, n_modes=8, zeta_bridge=damping)
    x = np.array([c["L"] / 2, 0.3 * c["L"]])
    w = moving_force_response(c["L"], c["EI"], c["mu"], c["m_v"] * GRAVITY, c["v"], x, r.t, n_modes=8,
                              damping=damping, quasi_static_correction=False)  # same truncated 8-mode model
    np.testing.assert_allclose(r.w_mid, w[0], rtol=0, atol=1e-6 * np.abs(w).max())
    np.testing.assert_allclose(r.deflection(x), w, rtol=0, atol=1e-6 * np.abs(w).max())


def test_references_do_not_import_trainbridge():
    """Independence is the point of these references: importing them must not pull in the
    package under test."""
    import subprocess
    import sys
    from pathlib import Path

    code = ("import sys; sys.path.insert(0, %r); import references.analytic; "
            "print('trainbridge' in sys.modules)") % str(Path(__file__).parents[1])
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
