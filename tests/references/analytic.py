"""Independent analytic references for the trainbridge verification tests.

Everything here is plain numpy/scipy written from textbook formulas. Nothing in this
module imports ``trainbridge``: the references must stay independent of the code they
check.

Conventions of the closed forms below (the package's own axes, Z up, are docs/conventions.md):

* SI units throughout.
* Deflection ``w`` is positive DOWNWARD under a downward (positive) load ``P``.
  A twist angle ``theta`` is positive in the sense of a positive applied torque.
* Time ``t = 0`` is the instant the load enters the span at ``x = 0``; the load moves
  towards ``x = L`` at constant speed ``v`` and leaves at ``t = L / v``. For ``t < 0``
  the response is zero (beam at rest and undeformed). After exit the beam vibrates
  freely.
* Simply supported (or fork-supported, for torsion) beams have the mode shapes
  ``phi_n(x) = sin(n pi x / L)``, n = 1, 2, ...

Damping of the modal series (moving_force_response, moving_torque_response) is given by
the ``damping`` argument:

* a scalar ``zeta``: the same modal damping ratio for every mode;
* a 1-D array of length ``n_modes``: ``zeta_n`` per mode (mode 1 first);
* ``Rayleigh(a_m, a_k)``: ``C = a_m M + a_k K``, i.e.
  ``zeta_n = a_m / (2 omega_n) + a_k omega_n / 2``. High modes then have
  ``zeta_n >= 1``; the over-damped and critically damped modal responses are evaluated
  with their exact closed forms, not by clipping.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np
from scipy import integrate, optimize

__all__ = [
    "Rayleigh",
    "rayleigh_coefficients",
    "simply_supported_bending_frequencies",
    "torsion_frequencies",
    "axial_frequencies",
    "moving_force_response",
    "moving_force_daf",
    "moving_torque_response",
    "modal_moving_load_series",
    "find_peak",
    "simply_supported_static_deflection",
    "fixed_bar_static_twist",
    "timoshenko_simply_supported_frequencies",
    "continuous_beam_frequencies",
    "sdof_free_vibration",
    "sdof_step_load",
    "sdof_harmonic_load",
    "sdof_newmark_reference",
    "newmark_average_acceleration_free_undamped",
    "SprungMassResult",
    "sprung_mass_on_beam_reference",
    "biggs_sprung_mass_case",
]

GRAVITY = 9.81  # m/s^2, the value used for the COMPUTED numbers of docs/verification.md §2a


# --------------------------------------------------------------------------------------
# Damping specification
# --------------------------------------------------------------------------------------


class Rayleigh(NamedTuple):
    """Rayleigh damping ``C = a_m M + a_k K``.

    ``a_m`` in 1/s, ``a_k`` in s. The modal damping ratio of a mode with circular
    frequency ``omega`` is ``zeta = a_m / (2 omega) + a_k omega / 2``.
    """

    a_m: float
    a_k: float

    def zeta(self, omega):
        omega = np.asarray(omega, dtype=float)
        return self.a_m / (2.0 * omega) + self.a_k * omega / 2.0


def rayleigh_coefficients(omega_i, omega_j, zeta_i, zeta_j=None):
    """Rayleigh coefficients ``(a_m, a_k)`` giving ``zeta_i`` at ``omega_i`` and
    ``zeta_j`` (default ``zeta_i``) at ``omega_j`` (circular frequencies, rad/s).

    Solves ``zeta = a_m/(2 w) + a_k w/2`` at the two frequencies (Chopra, *Dynamics of
    Structures*, §11.4). Returns a :class:`Rayleigh`.
    """
    if zeta_j is None:
        zeta_j = zeta_i
    wi, wj = float(omega_i), float(omega_j)
    a = np.array([[1.0 / (2.0 * wi), wi / 2.0], [1.0 / (2.0 * wj), wj / 2.0]])
    a_m, a_k = np.linalg.solve(a, [zeta_i, zeta_j])
    return Rayleigh(float(a_m), float(a_k))


def _modal_damping(damping, omega):
    """Turn a damping specification into an array of modal ratios, same shape as omega."""
    omega = np.asarray(omega, dtype=float)
    if isinstance(damping, Rayleigh):
        return damping.zeta(omega)
    z = np.asarray(damping, dtype=float)
    if z.ndim == 0:
        return np.full_like(omega, float(z))
    if z.shape != omega.shape:
        raise ValueError(
            f"per-mode damping has shape {z.shape}, expected {omega.shape} (one ratio per mode); "
            "for Rayleigh damping pass Rayleigh(a_m, a_k)"
        )
    return z.copy()


# --------------------------------------------------------------------------------------
# 1. Natural frequencies of uniform members (closed form)
# --------------------------------------------------------------------------------------


def _mode_numbers(n):
    if np.ndim(n) == 0:
        return np.arange(1, int(n) + 1, dtype=float)
    return np.asarray(n, dtype=float)


def simply_supported_bending_frequencies(L, EI, mu, n):
    """Natural frequencies [Hz] of a simply supported Euler–Bernoulli beam.

    ``f_n = (n^2 pi / (2 L^2)) sqrt(EI / mu)`` (docs/verification.md §7f; Frýba 1972 ch. 1,
    where ``omega_n = (n pi / L)^2 sqrt(EI/mu)``).

    Parameters: span ``L`` [m], bending stiffness ``EI`` [N m^2], mass per length ``mu``
    [kg/m], ``n`` = number of modes (returns modes 1..n) or an array of mode numbers.
    """
    k = _mode_numbers(n)
    return k**2 * np.pi / (2.0 * L**2) * np.sqrt(EI / mu)


def torsion_frequencies(L, GJ, polar_inertia_per_length, n):
    """Torsional natural frequencies [Hz] of a fork-supported (twist fixed at both ends,
    warping free) uniform bar under St Venant torsion.

    ``f_Tn = (n / (2 L)) sqrt(GJ / (rho I_p))`` (docs/verification.md §7f), with mode shapes
    ``sin(n pi x / L)``. ``polar_inertia_per_length`` is ``rho I_p`` [kg m^2 / m], the mass
    polar moment of inertia per unit length about the shear centre.
    """
    k = _mode_numbers(n)
    return k / (2.0 * L) * np.sqrt(GJ / polar_inertia_per_length)


def axial_frequencies(L, EA, mu, n, ends="fixed-free"):
    """Axial (longitudinal) natural frequencies [Hz] of a uniform bar.

    * ``ends="fixed-free"``: ``f_n = (2n - 1)/(4L) sqrt(EA/mu)``, shapes ``sin((2n-1) pi x/(2L))``;
    * ``ends="fixed-fixed"`` (or ``"free-free"``, elastic modes only):
      ``f_n = n/(2L) sqrt(EA/mu)``.

    (Wave equation ``mu u_tt = EA u_xx``; any structural-dynamics text, e.g. Blevins,
    *Formulas for Natural Frequency and Mode Shape*, Table 8-16.)
    """
    k = _mode_numbers(n)
    c = np.sqrt(EA / mu)
    if ends == "fixed-free":
        return (2.0 * k - 1.0) / (4.0 * L) * c
    if ends in ("fixed-fixed", "free-free"):
        return k / (2.0 * L) * c
    raise ValueError(f"unknown ends={ends!r}; use 'fixed-free' or 'fixed-fixed'")


# --------------------------------------------------------------------------------------
# Shared kernel: one damped modal oscillator per mode, driven by F_n sin(Omega_n t)
# while the load is on the span, free afterwards.
# --------------------------------------------------------------------------------------


def _free_basis(omega, zeta, tau):
    """Exact homogeneous basis of q'' + 2 zeta omega q' + omega^2 q = 0 at time tau >= 0.

    Returns ``(Ec, g)`` with ``g`` the impulse response (g(0)=0, g'(0)=1) and
    ``Ec = exp(-zeta omega tau) * C(tau)``, where C = cos(omega_d tau) (under-damped),
    1 (critical) or cosh(omega' tau) (over-damped). The free response from (q0, v0) is
    ``q = q0 (Ec + zeta omega g) + v0 g`` and ``q' = -omega^2 q0 g + v0 (Ec - zeta omega g)``.
    Over-damped terms are combined so that nothing overflows or cancels badly.
    """
    omega, zeta, tau = np.broadcast_arrays(omega, zeta, tau)
    Ec = np.empty(tau.shape)
    g = np.empty(tau.shape)

    under = zeta < 1.0
    over = zeta > 1.0
    crit = ~(under | over)

    if np.any(under):
        w, z, s = omega[under], zeta[under], tau[under]
        wd = w * np.sqrt(1.0 - z * z)
        ex = np.exp(-z * w * s)
        Ec[under] = ex * np.cos(wd * s)
        g[under] = ex * np.sin(wd * s) / wd
    if np.any(over):
        w, z, s = omega[over], zeta[over], tau[over]
        root = np.sqrt(z * z - 1.0)
        wp = w * root
        slow = w / (z + root)  # = zeta*w - w'  (slow decay rate), computed without cancellation
        e1 = np.exp(-slow * s)
        em = np.expm1(-2.0 * wp * s)  # exp(-2 w' tau) - 1
        Ec[over] = e1 * (1.0 + 0.5 * em)
        g[over] = e1 * (-em) / (2.0 * wp)
    if np.any(crit):
        w, s = omega[crit], tau[crit]
        ex = np.exp(-w * s)
        Ec[crit] = ex
        g[crit] = s * ex
    return Ec, g


def _forced_state(omega, zeta, F, Omega, t):
    """q, q' of q'' + 2 zeta omega q' + omega^2 q = F sin(Omega t), q(0) = q'(0) = 0.

    Particular part A sin + B cos (docs/verification.md §1) plus the exact free response
    from (-B, -A Omega). The undamped resonant case (zeta = 0, Omega = omega) uses its
    limit q = F/(2 omega^2) (sin omega t - omega t cos omega t).
    """
    omega, zeta, F, Omega, t = np.broadcast_arrays(omega, zeta, F, Omega, t)
    D = (omega**2 - Omega**2) ** 2 + (2.0 * zeta * omega * Omega) ** 2
    res = D == 0.0
    Ds = np.where(res, 1.0, D)
    A = F * (omega**2 - Omega**2) / Ds
    B = -2.0 * zeta * omega * Omega * F / Ds
    sO, cO = np.sin(Omega * t), np.cos(Omega * t)
    Ec, g = _free_basis(omega, zeta, t)
    q0, v0 = -B, -A * Omega
    q = A * sO + B * cO + q0 * (Ec + zeta * omega * g) + v0 * g
    qd = A * Omega * cO - B * Omega * sO - omega**2 * q0 * g + v0 * (Ec - zeta * omega * g)
    if np.any(res):
        w, f, s = omega[res], F[res], t[res]
        q[res] = f / (2.0 * w**2) * (np.sin(w * s) - w * s * np.cos(w * s))
        qd[res] = 0.5 * f * s * np.sin(w * s)
    return q, qd


def modal_moving_load_series(omega, zeta, F, Omega, t_exit, t, order=0):
    """Modal coordinates of a moving-load problem, exact per mode (the shared kernel).

    Each mode n obeys ``q'' + 2 zeta_n omega_n q' + omega_n^2 q = F_n sin(Omega_n t)`` for
    ``0 <= t <= t_exit`` from rest, and the same equation with zero right-hand side for
    ``t > t_exit`` (free vibration from the state at exit); ``q = 0`` for ``t < 0``.
    This is the closed form of docs/verification.md §1 (Frýba 1972 ch. 1), extended to
    ``zeta_n >= 1``.

    ``omega, zeta, F, Omega``: 1-D arrays (one entry per mode); ``t``: any shape.
    ``order``: 0, 1 or 2 for q, q' or q''. Returns an array of shape ``(n_modes,) + t.shape``.
    """
    omega = np.asarray(omega, dtype=float).reshape(-1, 1)
    zeta = np.asarray(zeta, dtype=float).reshape(-1, 1)
    F = np.asarray(F, dtype=float).reshape(-1, 1)
    Omega = np.asarray(Omega, dtype=float).reshape(-1, 1)
    t = np.asarray(t, dtype=float)
    tf = t.reshape(1, -1)
    if np.any(zeta < 0.0):
        raise ValueError("damping ratios must be >= 0")

    out = np.zeros((omega.shape[0], tf.shape[1]))
    on = (tf >= 0.0) & (tf <= t_exit)
    off = tf > t_exit

    if np.any(on):
        ts = np.where(on, tf, 0.0)
        q, qd = _forced_state(omega, zeta, F, Omega, ts)
        if order == 0:
            val = q
        elif order == 1:
            val = qd
        else:
            val = F * np.sin(Omega * ts) - 2.0 * zeta * omega * qd - omega**2 * q
        out = np.where(on, val, out)
    if np.any(off):
        q0, v0 = _forced_state(omega, zeta, F, Omega, np.full_like(omega, t_exit))
        tau = np.where(off, tf - t_exit, 0.0)
        Ec, g = _free_basis(omega, zeta, tau)
        q = q0 * (Ec + zeta * omega * g) + v0 * g
        qd = -(omega**2) * q0 * g + v0 * (Ec - zeta * omega * g)
        if order == 0:
            val = q
        elif order == 1:
            val = qd
        else:
            val = -2.0 * zeta * omega * qd - omega**2 * q
        out = np.where(off, val, out)
    return out.reshape((omega.shape[0],) + t.shape)


_ORDERS = {"displacement": 0, "velocity": 1, "acceleration": 2}


def _moving_load_on_sine_modes(L, omega, zeta, load, modal_mass_per_length, v, x, t, output, chunk,
                               static_shape=None):
    """Sum the kernel over sine modes: u(x,t) = sum_n sin(n pi x/L) q_n(t).

    The modal force of a concentrated load ``load`` at x = v t on the mode sin(n pi x/L)
    with modal mass ``m L/2`` gives ``q'' + ... = (2 load/(m L)) sin(n pi v t/L)``.

    If ``static_shape(x, a)`` is given (the exact static response to a unit load at x = a),
    displacements are summed in the mode-acceleration form
        u = load * static_shape(x, vt) + sum_n sin(n pi x/L) [q_n - F_n sin(Omega_n t)/omega_n^2]
    while the load is on the span. This is the same infinite series rearranged (the bracketed
    static modal amplitudes sum exactly to the static response), but its terms fall off two
    powers of n faster, which matters for the twist under a concentrated torque.
    """
    if v <= 0.0:
        raise ValueError("speed v must be > 0")
    order = _ORDERS[output]
    n = np.arange(1, omega.size + 1, dtype=float)
    F = 2.0 * load / (modal_mass_per_length * L) * np.ones_like(n)
    Omega = n * np.pi * v / L
    t_exit = L / v
    x = np.asarray(x, dtype=float)
    t = np.asarray(t, dtype=float)
    phi = np.sin(np.multiply.outer(x, n * np.pi / L))  # x.shape + (N,)
    tf = t.reshape(-1)
    res = np.empty(x.shape + tf.shape)
    corr = static_shape is not None and order == 0
    for i0 in range(0, tf.size, chunk):
        sl = slice(i0, min(i0 + chunk, tf.size))
        ts = tf[sl]
        q = modal_moving_load_series(omega, zeta, F, Omega, t_exit, ts, order)
        if corr:
            on = (ts >= 0.0) & (ts <= t_exit)
            q = q - np.where(on, (F / omega**2)[:, None] * np.sin(np.multiply.outer(Omega, ts)), 0.0)
            a_pos = np.clip(v * ts, 0.0, L)
            stat = load * static_shape(x[..., None], a_pos)  # x.shape + (M,)
            res[..., sl] = phi @ q + np.where(on, stat, 0.0)
        else:
            res[..., sl] = phi @ q
    return res.reshape(x.shape + t.shape)


def simply_supported_static_deflection(L, EI, x, a):
    """Static deflection at x of a simply supported beam under a unit downward force at a
    (positive downward): P b x (L^2 - b^2 - x^2)/(6 EI L) for x <= a, b = L - a, and the
    mirror image for x >= a (any strength-of-materials text). Broadcasts x against a."""
    x, a = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(a, dtype=float))
    b = L - a
    left = b * x * (L**2 - b**2 - x**2)
    xr = L - x
    right = a * xr * (L**2 - a**2 - xr**2)
    return np.where(x <= a, left, right) / (6.0 * EI * L)


def fixed_bar_static_twist(L, GJ, x, a):
    """Static twist at x of a bar with twist fixed at both ends (fork supports) under a unit
    torque at a: x (L - a)/(GJ L) for x <= a, a (L - x)/(GJ L) for x >= a."""
    x, a = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(a, dtype=float))
    return np.where(x <= a, x * (L - a), a * (L - x)) / (GJ * L)


# --------------------------------------------------------------------------------------
# 4. Moving constant force on a simply supported Euler–Bernoulli beam
# --------------------------------------------------------------------------------------


def moving_force_response(L, EI, mu, P, v, x, t, damping=0.0, n_modes=200, output="displacement",
                          quasi_static_correction=True, chunk=2048):
    """Response of a simply supported Euler–Bernoulli beam to a constant force crossing it.

    Modal closed form of Frýba (1972, ch. 1; docs/verification.md §1): forced phase while
    the force is on the span (0 <= t <= L/v) and free vibration after it leaves, summed
    over modes n = 1..n_modes (odd and even). Each mode is solved exactly for its own
    damping ratio, including zeta_n >= 1.

    Parameters
    ----------
    L, EI, mu : span [m], bending stiffness [N m^2], mass per length [kg/m].
    P : force [N], positive DOWNWARD.
    v : speed [m/s] (> 0); the force is at x = v t, entering at t = 0.
    x, t : positions [m] and times [s], any shapes.
    damping : scalar zeta, per-mode array (length n_modes) or ``Rayleigh(a_m, a_k)``.
    n_modes : number of modes summed (default 200: displacement truncation error
        ~ 1e-8 relative; the displacement terms fall off like n^-4).
    output : "displacement" (w, positive downward), "velocity" or "acceleration"
        (time derivatives of w). Accelerations converge much more slowly with n_modes:
        fix n_modes to the model's cut-off when comparing.
    quasi_static_correction : displacements only. If True (default) the series is summed in
        the mode-acceleration form (exact static deflection + dynamic remainder, see
        ``_moving_load_on_sine_modes``), which converges like n^-6 instead of n^-4; the two
        forms differ by < 1e-8 relative at n_modes = 200. Set False for the plain modal sum
        (e.g. to mimic a truncated modal model with n_modes modes).

    Returns
    -------
    ndarray of shape ``np.shape(x) + np.shape(t)``.

    A series of axle loads P_i at distances d_i behind the first axle is the superposition
    ``sum_i moving_force_response(..., P_i, v, x, t - d_i / v)`` (the response is zero before
    a load enters).
    """
    n = np.arange(1, int(n_modes) + 1, dtype=float)
    omega = (n * np.pi / L) ** 2 * np.sqrt(EI / mu)
    zeta = _modal_damping(damping, omega)
    shape = (lambda xx, aa: simply_supported_static_deflection(L, EI, xx, aa)) if quasi_static_correction else None
    return _moving_load_on_sine_modes(L, omega, zeta, P, mu, v, x, t, output, chunk, shape)


def find_peak(fun, t0, t1, n_grid=4001, absolute=False):
    """Maximum of a smooth scalar function of time on [t0, t1]: grid search then a bounded
    Brent refinement around the best grid point. Returns ``(t_peak, value)``.

    ``fun`` must accept an array of times. With ``absolute=True`` the maximum of |fun| is
    found and the signed value at that time is returned.
    """
    tg = np.linspace(t0, t1, int(n_grid))
    vals = np.asarray(fun(tg), dtype=float)
    s = np.abs(vals) if absolute else vals
    k = int(np.argmax(s))
    sign = 1.0 if (not absolute or vals[k] >= 0) else -1.0
    lo, hi = tg[max(k - 1, 0)], tg[min(k + 1, tg.size - 1)]
    r = optimize.minimize_scalar(lambda s_: -sign * float(np.asarray(fun(np.array([s_])))[0]),
                                 bounds=(lo, hi), method="bounded",
                                 options={"xatol": 1e-12 * max(1.0, abs(t1))})
    tp = float(r.x)
    vp = float(np.asarray(fun(np.array([tp])))[0])
    if sign * vp < sign * vals[k]:  # refinement can only improve; keep the grid value otherwise
        tp, vp = float(tg[k]), float(vals[k])
    return tp, vp


def moving_force_daf(L, EI, mu, v, damping=0.0, n_modes=200, t_end=None, n_grid=4001):
    """Dynamic amplification factor of a moving constant force on a simply supported beam.

    DAF = max over t in [0, t_end] of the midspan deflection w(L/2, t), divided by the
    static midspan deflection under the same force at midspan, P L^3 / (48 EI)
    (the normalisation of docs/verification.md, not Frýba's 2PL^3/(pi^4 EI)).
    The response is linear in P, so P does not appear.

    ``t_end`` defaults to L/v + 2 T_1 (forced phase plus two fundamental periods of free
    vibration, which contains the free-phase maximum at high speed).

    Returns ``(daf, t_peak)``.
    """
    f1 = simply_supported_bending_frequencies(L, EI, mu, 1)[0]
    if t_end is None:
        t_end = L / v + 2.0 / f1
    w_static = L**3 / (48.0 * EI)

    def w_mid(t):
        return moving_force_response(L, EI, mu, 1.0, v, L / 2.0, t, damping=damping, n_modes=n_modes)

    tp, wp = find_peak(w_mid, 0.0, t_end, n_grid=n_grid)
    return wp / w_static, tp


# --------------------------------------------------------------------------------------
# 5. Moving concentrated torque on a fork-supported beam (St Venant torsion)
# --------------------------------------------------------------------------------------


def moving_torque_response(L, GJ, polar_inertia_per_length, torque, v, x, t, damping=0.0,
                           n_modes=200, output="displacement", quasi_static_correction=True, chunk=2048):
    """Twist angle theta(x, t) of a fork-supported beam under a moving concentrated torque.

    Equation ``rho I_p theta_tt - GJ theta_xx = T delta(x - v t)`` with theta = 0 at both
    ends. Mode shapes sin(n pi x/L), omega_n = (n pi/L) sqrt(GJ/(rho I_p))
    (docs/verification.md §7f) and modal mass rho I_p L/2, so every mode obeys the same
    equation as in the moving-force problem with F_n = 2T/(rho I_p L): this function
    shares its kernel with :func:`moving_force_response`.

    An eccentric moving force P at eccentricity e from the shear centre gives
    ``torque = P e`` (sign: positive theta in the sense of positive torque).

    Convergence: the plain twist series falls off only like n^-2 (a concentrated torque
    gives a kink in theta): at n_modes = 200 it is ~2e-3 low at the load. With
    ``quasi_static_correction=True`` (default, displacement only) the exact static twist
    T x (L-a)/(GJ L) is added and only the dynamic remainder is summed over modes. Because
    Omega_n/omega_n = v/c is the same for every torsional mode (c = sqrt(GJ/(rho I_p))), the
    remainder still has free-vibration terms ~ (v/c)/n^2; measured truncation error at 200
    modes: ~3e-8 of the peak for v/c = 1e-3, ~1.3e-5 for v/c = 0.08 (2 % damping), against
    ~2e-3 for the plain sum. Velocities and accelerations are always plain modal sums and
    converge slowly (fix n_modes to the model's cut-off when comparing).
    Twist-rate and internal-torque quantities are not provided.

    ``output``: "displacement" (theta [rad]), "velocity" or "acceleration".
    Returns an array of shape ``np.shape(x) + np.shape(t)``.
    """
    n = np.arange(1, int(n_modes) + 1, dtype=float)
    omega = n * np.pi / L * np.sqrt(GJ / polar_inertia_per_length)
    zeta = _modal_damping(damping, omega)
    shape = (lambda xx, aa: fixed_bar_static_twist(L, GJ, xx, aa)) if quasi_static_correction else None
    return _moving_load_on_sine_modes(L, omega, zeta, torque, polar_inertia_per_length, v, x, t,
                                      output, chunk, shape)


# --------------------------------------------------------------------------------------
# 2. Simply supported Timoshenko beam (exact)
# --------------------------------------------------------------------------------------


def timoshenko_simply_supported_frequencies(L, E, G, A, I, rho, shear_factor_kappa, n, branch="bending"):
    """Exact natural frequencies [Hz] of a simply supported Timoshenko beam (shear deformation
    and rotary inertia).

    With w = W sin(k x), psi = Psi cos(k x), k = n pi / L, which satisfy the simply supported
    conditions w = 0 and M = EI psi' = 0 exactly, the Timoshenko equations
    ``rho A w_tt = kappa G A (w_xx - psi_x)`` and
    ``rho I psi_tt = E I psi_xx + kappa G A (w_x - psi)`` give, for lambda = omega^2,

        rho A rho I lambda^2 - [rho A (E I k^2 + kappa G A) + rho I kappa G A k^2] lambda
            + kappa G A E I k^4 = 0

    (Timoshenko 1921; e.g. Han, Benaroya & Wei, J. Sound Vib. 225(5), 1999, 935–988, the
    "simply supported" case). Two positive roots per n: the lower one is the bending branch,
    the upper one the shear (thickness-shear) branch.

    ``branch``: "bending" (default), "shear", or "both" (array of shape (n_modes, 2)).
    For G -> infinity and I -> 0 (rotary inertia only in rho I) the bending branch tends to the
    Euler–Bernoulli value (n pi/L)^2 sqrt(EI/(rho A)).
    """
    k = _mode_numbers(n) * np.pi / L
    kGA = shear_factor_kappa * G * A
    rA, rI = rho * A, rho * I
    a = rA * rI
    b = rA * (E * I * k**2 + kGA) + rI * kGA * k**2
    c = kGA * E * I * k**4
    disc = np.sqrt(b * b - 4.0 * a * c)
    lam_lo = 2.0 * c / (b + disc)  # stable form of the smaller root
    lam_hi = (b + disc) / (2.0 * a)
    f_lo = np.sqrt(lam_lo) / (2.0 * np.pi)
    f_hi = np.sqrt(lam_hi) / (2.0 * np.pi)
    if branch == "bending":
        return f_lo
    if branch == "shear":
        return f_hi
    if branch == "both":
        return np.stack([f_lo, f_hi], axis=-1)
    raise ValueError(f"unknown branch={branch!r}; use 'bending', 'shear' or 'both'")


# --------------------------------------------------------------------------------------
# 3. Multi-span continuous Euler–Bernoulli beam on rigid point supports (exact)
# --------------------------------------------------------------------------------------


def _span_rotation_stiffness(x, EI_over_l):
    """Exact dynamic rotational stiffness of one span with zero end deflections.

    For x = beta l, beta^4 = mu omega^2 / EI, the end moments follow from the end rotations by
    [[a, b], [b, a]] with (Kolousek's dynamic stiffness functions)
        a = EI beta (sin x cosh x - cos x sinh x) / (1 - cos x cosh x),
        b = EI beta (sinh x - sin x) / (1 - cos x cosh x).
    Static limit (x -> 0): a -> 4EI/l, b -> 2EI/l. Written with tanh and sech so that large x
    does not overflow.
    """
    x = float(x)
    if x < 1e-3:  # series to O(x^4) avoids 0/0 at very low frequency
        return EI_over_l * (4.0 - x**4 / 105.0), EI_over_l * (2.0 + 13.0 * x**4 / 1260.0)
    s, c = np.sin(x), np.cos(x)
    th = np.tanh(x)
    sech = 2.0 * np.exp(-x) / (1.0 + np.exp(-2.0 * x))
    den = sech - c
    a = EI_over_l * x * (s - c * th) / den
    b = EI_over_l * x * (th - s * sech) / den
    return a, b


def _clamped_clamped_count(x):
    """Number of clamped–clamped beam eigenvalues (roots of cos x cosh x = 1, x > 0) below x.

    h(x) = cos x - sech x has exactly one root in each interval (j pi, (j+1) pi), j >= 1
    (4.7300, 7.8532, 10.9956, ...), and none in (0, pi).
    """
    j = int(np.floor(x / np.pi))
    if j < 1:
        return 0
    sech = 2.0 * np.exp(-x) / (1.0 + np.exp(-2.0 * x))
    h = np.cos(x) - sech
    return (j - 1) + (1 if (-1) ** j * h < 0.0 else 0)


def continuous_beam_frequencies(span_lengths, EI, mu, n, ends=("pinned", "pinned"), rtol=1e-13):
    """Exact natural frequencies [Hz] of a continuous Euler–Bernoulli beam over rigid point
    supports (zero deflection at every support, rotation continuous over inner supports).

    Method: exact dynamic stiffness of each span for the support rotations (see
    ``_span_rotation_stiffness``), assembled over the supports, and the Wittrick–Williams
    algorithm (Wittrick & Williams, Q. J. Mech. Appl. Math. 24, 1971, 263–284): the number of
    natural frequencies below omega is J(omega) = sum over spans of the clamped–clamped
    eigenvalues below omega + the number of negative eigenvalues of the assembled dynamic
    stiffness. Each frequency is then bracketed and bisected on J to ``rtol``. Unlike a sign
    scan of a determinant on a frequency grid, this cannot miss close roots or mistake the
    poles of the dynamic stiffness (clamped–clamped span frequencies) for roots. No FE is
    involved.

    Parameters
    ----------
    span_lengths : sequence of span lengths [m].
    EI, mu : scalars or one value per span.
    n : number of frequencies returned (the lowest n).
    ends : ("pinned" | "clamped", "pinned" | "clamped") for the first and last support.
    """
    ls = np.atleast_1d(np.asarray(span_lengths, dtype=float))
    ns = ls.size
    EIs = np.broadcast_to(np.asarray(EI, dtype=float), (ns,)).copy()
    mus = np.broadcast_to(np.asarray(mu, dtype=float), (ns,)).copy()
    keep = np.ones(ns + 1, bool)
    if ends[0] == "clamped":
        keep[0] = False
    if ends[1] == "clamped":
        keep[-1] = False
    for e in ends:
        if e not in ("pinned", "clamped"):
            raise ValueError(f"unknown end condition {e!r}")

    def count(omega):
        K = np.zeros((ns + 1, ns + 1))
        j0 = 0
        for i in range(ns):
            x = ls[i] * (mus[i] * omega**2 / EIs[i]) ** 0.25
            a, b = _span_rotation_stiffness(x, EIs[i] / ls[i])
            K[i, i] += a
            K[i + 1, i + 1] += a
            K[i, i + 1] += b
            K[i + 1, i] += b
            j0 += _clamped_clamped_count(x)
        Kr = K[np.ix_(keep, keep)]
        neg = int(np.sum(np.linalg.eigvalsh(Kr) < 0.0)) if Kr.size else 0
        return j0 + neg

    # Scale: the fundamental of the longest span as simply supported.
    w_ref = np.min((np.pi / ls) ** 2 * np.sqrt(EIs / mus))
    out = np.empty(int(n))
    lo = 1e-6 * w_ref
    for k in range(1, int(n) + 1):
        hi = max(lo, w_ref) * 1.5
        while count(hi) < k:
            lo, hi = hi, hi * 1.5
        a_, b_ = lo, hi  # count(a_) < k <= count(b_)
        while (b_ - a_) > rtol * b_:
            m_ = 0.5 * (a_ + b_)
            if count(m_) >= k:
                b_ = m_
            else:
                a_ = m_
        out[k - 1] = 0.5 * (a_ + b_)
        lo = a_
    return out / (2.0 * np.pi)


# --------------------------------------------------------------------------------------
# 6. Damped single-DOF oscillator, exact closed forms (for checking time integrators)
# --------------------------------------------------------------------------------------


def _sdof_params(m, c, k):
    omega = np.sqrt(k / m)
    zeta = c / (2.0 * np.sqrt(k * m))
    if zeta >= 1.0:
        raise ValueError(f"zeta = {zeta:g}: these SDOF references are for under-damped systems (zeta < 1)")
    return omega, zeta, omega * np.sqrt(1.0 - zeta**2)


def sdof_free_vibration(m, c, k, u0, v0, t):
    """Free vibration of m u'' + c u' + k u = 0 from u(0) = u0, u'(0) = v0 (under-damped).

    u = exp(-zeta w t) [u0 cos(wd t) + (v0 + zeta w u0)/wd sin(wd t)], w = sqrt(k/m),
    zeta = c/(2 sqrt(km)), wd = w sqrt(1 - zeta^2) (Chopra, *Dynamics of Structures*, eq. 2.2.4).
    Returns ``(u, u', u'')`` at the times ``t`` (any shape).
    """
    w, z, wd = _sdof_params(m, c, k)
    t = np.asarray(t, dtype=float)
    ex = np.exp(-z * w * t)
    cs, sn = np.cos(wd * t), np.sin(wd * t)
    u = ex * (u0 * cs + (v0 + z * w * u0) / wd * sn)
    ud = ex * (v0 * cs - (w * u0 + z * v0) * w / wd * sn)
    udd = -(c * ud + k * u) / m
    return u, ud, udd


def sdof_step_load(m, c, k, F0, t):
    """Response from rest to a step load f(t) = F0 for t >= 0 (under-damped).

    u = (F0/k) [1 - exp(-zeta w t) (cos wd t + zeta/sqrt(1-zeta^2) sin wd t)]
    (Chopra eq. 4.3.2 with damping). Returns ``(u, u', u'')``; zero for t < 0.
    """
    w, z, wd = _sdof_params(m, c, k)
    t = np.asarray(t, dtype=float)
    ts = np.maximum(t, 0.0)
    ex = np.exp(-z * w * ts)
    cs, sn = np.cos(wd * ts), np.sin(wd * ts)
    u = F0 / k * (1.0 - ex * (cs + z / np.sqrt(1.0 - z * z) * sn))
    ud = F0 / k * ex * (w**2 / wd) * sn
    udd = (F0 - c * ud - k * u) / m
    on = t >= 0.0
    return np.where(on, u, 0.0), np.where(on, ud, 0.0), np.where(on, udd, 0.0)


def sdof_harmonic_load(m, c, k, F0, W, t):
    """Response from rest to f(t) = F0 sin(W t), t >= 0 (under-damped), transient included.

    Steady state u_p = A sin Wt + B cos Wt with A = (F0/m)(w^2 - W^2)/D, B = -(F0/m) 2 zeta w W/D,
    D = (w^2 - W^2)^2 + (2 zeta w W)^2 (Chopra eq. 3.2.3), plus the free vibration that cancels
    u_p(0) = B and u_p'(0) = A W. At undamped resonance (c = 0, W = w) the limit
    u = F0/(2k) (sin wt - wt cos wt) is used. Returns ``(u, u', u'')``; zero for t < 0.
    """
    w, z, wd = _sdof_params(m, c, k)
    t = np.asarray(t, dtype=float)
    ts = np.maximum(t, 0.0)
    f = F0 / m
    D = (w**2 - W**2) ** 2 + (2.0 * z * w * W) ** 2
    if D == 0.0:
        u = f / (2.0 * w**2) * (np.sin(w * ts) - w * ts * np.cos(w * ts))
        ud = 0.5 * f * ts * np.sin(w * ts)
    else:
        A = f * (w**2 - W**2) / D
        B = -2.0 * z * w * W * f / D
        uh, udh, _ = sdof_free_vibration(m, c, k, -B, -A * W, ts)
        u = A * np.sin(W * ts) + B * np.cos(W * ts) + uh
        ud = A * W * np.cos(W * ts) - B * W * np.sin(W * ts) + udh
    udd = (F0 * np.sin(W * ts) - c * ud - k * u) / m
    on = t >= 0.0
    return np.where(on, u, 0.0), np.where(on, ud, 0.0), np.where(on, udd, 0.0)


def sdof_newmark_reference(m, c, k, t, u0=0.0, v0=0.0, load=None, F0=0.0, W=None):
    """Exact response of m u'' + c u' + k u = f(t) (under-damped), the reference against which a
    Newmark (or any) SDOF integration is checked.

    By superposition: free vibration from (u0, v0) plus, if ``load`` is
    * ``"step"``: f = F0 for t >= 0 (:func:`sdof_step_load`);
    * ``"harmonic"``: f = F0 sin(W t) for t >= 0 (:func:`sdof_harmonic_load`);
    * ``None``: no load (:func:`sdof_free_vibration`).
    Returns ``(u, u', u'')`` at the times ``t``.
    """
    u, ud, udd = sdof_free_vibration(m, c, k, u0, v0, t)
    if load is None:
        return u, ud, udd
    if load == "step":
        r = sdof_step_load(m, c, k, F0, t)
    elif load == "harmonic":
        if W is None:
            raise ValueError("harmonic load needs W (rad/s)")
        r = sdof_harmonic_load(m, c, k, F0, W, t)
    else:
        raise ValueError(f"unknown load={load!r}; use None, 'step' or 'harmonic'")
    return u + r[0], ud + r[1], udd + r[2]


def newmark_average_acceleration_free_undamped(omega, u0, v0, dt, n_steps):
    """Exact DISCRETE solution of Newmark's average-acceleration method (gamma = 1/2, beta = 1/4)
    for undamped free vibration u'' + omega^2 u = 0.

    The method is the trapezoidal rule, whose step in the coordinates (u, u'/omega) is a pure
    rotation by phi = 2 arctan(omega dt / 2): no amplitude decay, period elongated by
    (omega dt/2)/arctan(omega dt/2) (Hughes, *The Finite Element Method*, §9.3). Hence
    u_j = u0 cos(j phi) + (v0/omega) sin(j phi), u'_j = -u0 omega sin(j phi) + v0 cos(j phi)
    for j = 0..n_steps. An implementation of the method must reproduce these to rounding.

    Returns ``(u, u', period_ratio)`` with arrays of length n_steps + 1.
    """
    phi = 2.0 * np.arctan(0.5 * omega * dt)
    j = np.arange(int(n_steps) + 1)
    u = u0 * np.cos(j * phi) + v0 / omega * np.sin(j * phi)
    ud = -u0 * omega * np.sin(j * phi) + v0 * np.cos(j * phi)
    return u, ud, (omega * dt) / phi


# --------------------------------------------------------------------------------------
# 7. Moving sprung mass (quarter car) on a simply supported beam, monolithic ODE solution
# --------------------------------------------------------------------------------------


class SprungMassResult(NamedTuple):
    """Output of :func:`sprung_mass_on_beam_reference` (arrays are read-only).

    t : output times [s], 0 .. L/v.
    w_mid : midspan deflection [m], positive downward.
    a_mid : midspan acceleration [m/s^2] (from the n_modes modal accelerations).
    z : sprung-mass displacement [m] from its static position on rigid ground, positive downward.
    z_acc : sprung-mass absolute acceleration [m/s^2], positive downward.
    contact_force : force on the beam at x = v t [N], positive downward (compression),
        = m_v g + k_v (z - w_c) + c_v (z' - dw_c/dt).
    q : modal coordinates, shape (n_modes, len(t)).
    sol : the scipy OdeSolution (dense output) over [0, L/v]; state [q, q', z, z'].
    params : dict of the inputs.
    """

    t: np.ndarray
    w_mid: np.ndarray
    a_mid: np.ndarray
    z: np.ndarray
    z_acc: np.ndarray
    contact_force: np.ndarray
    q: np.ndarray
    sol: object
    params: dict

    def peak(self, name, absolute=False):
        """``(t_peak, value)`` of max(name) (or max |name|, signed value returned), refined on
        the dense output. ``name`` is one of "w_mid", "a_mid", "z", "z_acc", "contact_force"."""
        fun = self.params["_evaluate"]
        vals = np.asarray(getattr(self, name))
        s = np.abs(vals) if absolute else vals
        k = int(np.argmax(s))
        lo, hi = self.t[max(k - 1, 0)], self.t[min(k + 1, self.t.size - 1)]
        return find_peak(lambda tt: fun(tt)[name], lo, hi, n_grid=21, absolute=absolute)

    def deflection(self, x):
        """Beam deflection w(x, t) [m] on the output grid, shape ``np.shape(x) + (len(t),)``."""
        L, n = self.params["L"], self.q.shape[0]
        phi = np.sin(np.multiply.outer(np.asarray(x, dtype=float), np.arange(1, n + 1) * np.pi / L))
        return phi @ self.q


def _sprung_mass_solve(L, EI, mu, m_v, k_v, c_v, v, n_modes, zeta_bridge, g, rtol, atol, max_step, n_out):
    n = np.arange(1, n_modes + 1, dtype=float)
    kn = n * np.pi / L
    omega = kn**2 * np.sqrt(EI / mu)
    if isinstance(zeta_bridge, tuple) and zeta_bridge[:1] == ("per-mode",):
        zeta_bridge = np.asarray(zeta_bridge[1:], dtype=float)
    zeta = _modal_damping(zeta_bridge, omega)
    c2 = 2.0 * zeta * omega
    w2 = omega**2
    inv_mm = 2.0 / (mu * L)  # 1 / modal mass (mu L / 2)
    t_end = L / v
    N = n_modes

    def parts(t, y):
        # Vectorised over time: t (M,), y (2N+2, M).
        q, qd, z, zd = y[:N], y[N:2 * N], y[2 * N], y[2 * N + 1]
        arg = np.multiply.outer(kn, v * t)
        phi = np.sin(arg)
        dphi = kn[:, None] * np.cos(arg)
        wc = np.sum(phi * q, axis=0)
        wcd = np.sum(phi * qd, axis=0) + v * np.sum(dphi * q, axis=0)
        s = k_v * (z - wc) + c_v * (zd - wcd)
        fc = m_v * g + s
        qdd = inv_mm * phi * fc - c2[:, None] * qd - w2[:, None] * q
        return qdd, -s / m_v, fc

    dy = np.empty(2 * N + 2)

    def rhs(t, y):
        # Scalar fast path for the integrator.
        q, qd = y[:N], y[N:2 * N]
        arg = kn * (v * t)
        phi = np.sin(arg)
        wc = phi @ q
        wcd = phi @ qd + v * ((kn * np.cos(arg)) @ q)
        s = k_v * (y[2 * N] - wc) + c_v * (y[2 * N + 1] - wcd)
        dy[:N] = qd
        dy[N:2 * N] = (inv_mm * (m_v * g + s)) * phi - c2 * qd - w2 * q
        dy[2 * N] = y[2 * N + 1]
        dy[2 * N + 1] = -s / m_v
        return dy.copy()

    if max_step is None:
        max_step = t_end / 2000.0
    y0 = np.zeros(2 * N + 2)
    t = np.linspace(0.0, t_end, n_out)
    sol = integrate.solve_ivp(rhs, (0.0, t_end), y0, method="DOP853", rtol=rtol, atol=atol,
                              max_step=max_step, dense_output=True, t_eval=t)
    if not sol.success:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    phi_mid = np.sin(kn * L / 2.0)

    def from_state(tt, Y):
        qdd, zdd, fc = parts(tt, Y)
        return {"w_mid": phi_mid @ Y[:N], "a_mid": phi_mid @ qdd, "z": Y[2 * N], "z_acc": zdd,
                "contact_force": fc, "q": Y[:N]}

    def evaluate(tt):
        tt = np.clip(np.atleast_1d(np.asarray(tt, dtype=float)), 0.0, t_end)
        return from_state(tt, sol.sol(tt))

    ev = from_state(t, sol.y)
    params = dict(L=L, EI=EI, mu=mu, m_v=m_v, k_v=k_v, c_v=c_v, v=v, n_modes=n_modes,
                  zeta_bridge=zeta_bridge, g=g, rtol=rtol, atol=atol, max_step=max_step,
                  _evaluate=evaluate)
    arrays = [t, ev["w_mid"], ev["a_mid"], ev["z"], ev["z_acc"], ev["contact_force"], ev["q"]]
    for a in arrays:
        a.setflags(write=False)
    return SprungMassResult(*arrays, sol, params)


@functools.lru_cache(maxsize=16)
def _sprung_mass_cached(*args):
    return _sprung_mass_solve(*args)


def sprung_mass_on_beam_reference(L, EI, mu, m_v, k_v, c_v, v, n_modes=20, zeta_bridge=0.0, g=GRAVITY,
                                  rtol=1e-10, atol=1e-14, max_step=None, n_out=9001):
    """Moving sprung mass (quarter car) on a simply supported Euler–Bernoulli beam, solved
    MONOLITHICALLY as one ODE system (docs/verification.md §2a, "Independent computation";
    Biggs 1964, Yang & Yau 1997).

    Model: w(x,t) = sum_n q_n(t) sin(n pi x/L), modal mass mu L/2, modal damping zeta_bridge
    (scalar, per-mode sequence of length n_modes, or Rayleigh(a_m, a_k)). The vehicle (mass m_v on spring k_v and
    dashpot c_v) moves at x = v t, entering at t = 0; z is its displacement, positive downward,
    measured from its static equilibrium on rigid ground (so it starts at z = z' = 0 with the
    spring already carrying m_v g; gravity acts from t = 0). With w_c = w(vt, t):

        m_v z'' + k_v (z - w_c) + c_v (z' - dw_c/dt) = 0,
        (mu L/2)(q_n'' + 2 zeta_n omega_n q_n' + omega_n^2 q_n) = sin(n pi v t/L) f_c,
        f_c = m_v g + k_v (z - w_c) + c_v (z' - dw_c/dt),

    where dw_c/dt = sum [sin(n pi vt/L) q_n' + v (n pi/L) cos(n pi vt/L) q_n]. Integrated with
    scipy solve_ivp (DOP853, rtol 1e-10, atol 1e-14, max_step = (L/v)/2000 by default) over the
    crossing 0 <= t <= L/v, with dense output. For the Biggs case the peaks change by < 1e-10
    relative when max_step is tightened to T_1/2000 or removed; with 20 modes the step is set
    by the highest mode anyway. Runtime for the Biggs case: ~0.4 s (3 modes), ~1 s (10),
    ~3.5-4.5 s (20) on the project machine. Results are cached on the arguments (call it freely from
    several tests); the returned arrays are read-only.

    Returns a :class:`SprungMassResult`; use ``result.peak("w_mid")`` etc. for refined peaks.
    """
    if isinstance(zeta_bridge, (list, np.ndarray)) or (isinstance(zeta_bridge, tuple)
                                                        and not isinstance(zeta_bridge, Rayleigh)):
        zeta_bridge = ("per-mode",) + tuple(float(z) for z in np.ravel(zeta_bridge))  # hashable key
    elif not isinstance(zeta_bridge, Rayleigh):
        zeta_bridge = float(zeta_bridge)
    return _sprung_mass_cached(float(L), float(EI), float(mu), float(m_v), float(k_v), float(c_v), float(v),
                               int(n_modes), zeta_bridge, float(g), float(rtol), float(atol),
                               None if max_step is None else float(max_step), int(n_out))


def biggs_sprung_mass_case():
    """Inputs of the Biggs (1964) / Yang & Yau (1997) sprung-mass example as listed in
    docs/verification.md §2a (PUB-UNCONFIRMED there [M]): L = 25 m, E = 2.87e9 Pa, I = 2.90 m^4,
    mu = 2303 kg/m, m_v = 5750 kg, k_v = 1595 kN/m, c_v = 0, v = 100 km/h, no bridge damping.
    Returns a dict of keyword arguments for :func:`sprung_mass_on_beam_reference`."""
    return dict(L=25.0, EI=2.87e9 * 2.90, mu=2303.0, m_v=5750.0, k_v=1.595e6, c_v=0.0, v=100.0 / 3.6)
