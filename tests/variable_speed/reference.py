"""Independent reference: a sprung mass accelerating or braking over a simply supported beam,
solved as ONE ODE system by scipy (LSODA, rtol 1e-10) in the beam's first modes.

Model (Biggs 1964, Introduction to Structural Dynamics, §8; Yang & Yau 1997, J. Struct. Eng.
123(11), 1512-1518 -- the constant-speed case, generalised here to x(t) = x0 + v0 t + a t²/2):
w(x, t) = sum_n q_n(t) sin(n pi x / L), modal mass mu L / 2, no bridge damping; the vehicle, a
mass m_v on a spring k_v (no unsprung mass), enters at x = 0. With w_c = w(x(t), t),
    m_v z'' = -k_v (z - w_c),           z downward from the static equilibrium on rigid ground,
    q_n'' + omega_n² q_n = (2 / (mu L)) sin(n pi x / L) (m_v g + k_v (z - w_c)),
the contact force m_v g + k_v (z - w_c) acting while 0 <= x(t) <= L. Only the contact
kinematics change with the speed: w_c depends on x(t), and z does not see the speed at all.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy import integrate

GRAVITY = 9.81
#: Biggs / Yang-Yau inputs: L = 25 m, EI = 2.87e9 x 2.90 N m², mu = 2303 kg/m, m_v = 5750 kg,
#: k_v = 1595 kN/m
BIGGS = dict(L=25.0, EI=2.87e9 * 2.90, mu=2303.0, m_v=5750.0, k_v=1.595e6)


def exit_time(L: float, v0: float, a: float) -> float:
    """The time x(t) = v0 t + a t²/2 reaches L (the train must get there)."""
    if a == 0.0:
        return L / v0
    disc = v0 * v0 + 2.0 * a * L
    if disc <= 0:
        raise ValueError("the train stops before the end of the beam")
    return 2.0 * L / (v0 + np.sqrt(disc))


@functools.lru_cache(maxsize=None)
def accelerating_sprung_mass(v0: float, a: float, n_modes: int = 10, *, L=BIGGS["L"], EI=BIGGS["EI"],
                             mu=BIGGS["mu"], m_v=BIGGS["m_v"], k_v=BIGGS["k_v"], g=GRAVITY):
    """Dense solution on [0, exit time]: returns (t_exit, evaluate(t) -> dict w_mid, z). Cached:
    the tests read the same cases several times."""
    n = np.arange(1, n_modes + 1, dtype=float)
    kn = n * np.pi / L
    w2 = kn**4 * EI / mu
    inv_mm = 2.0 / (mu * L)
    N = n_modes
    t_end = exit_time(L, v0, a)

    def rhs(t, y):
        x = v0 * t + 0.5 * a * t * t
        phi = np.sin(kn * x)
        q = y[:N]
        s = k_v * (y[2 * N] - phi @ q)
        dy = np.empty_like(y)
        dy[:N] = y[N:2 * N]
        dy[N:2 * N] = inv_mm * (m_v * g + s) * phi - w2 * q
        dy[2 * N] = y[2 * N + 1]
        dy[2 * N + 1] = -s / m_v
        return dy

    sol = integrate.solve_ivp(rhs, (0.0, t_end), np.zeros(2 * N + 2), method="LSODA", rtol=1e-10, atol=1e-13,
                              dense_output=True, max_step=t_end / 2000)
    if not sol.success:  # pragma: no cover - the reference itself failed
        raise RuntimeError(sol.message)
    phi_mid = np.sin(kn * L / 2)

    def evaluate(t):
        y = sol.sol(np.clip(np.asarray(t, dtype=float), 0.0, t_end))
        return {"w_mid": phi_mid @ y[:N], "z": y[2 * N]}

    return t_end, evaluate
