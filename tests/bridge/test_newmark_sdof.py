"""Newmark / HHT on a single-DOF oscillator vs the exact solution.

The oscillator is a one-element cantilever with every DOF fixed but the tip's vertical one:
k = 12 EI / L³ and m = 13/35 μL (the w2-w2 entries of the Euler-Bernoulli stiffness and
consistent mass, Przemieniecki 1968), so the bridge integrator itself is under test.
"""

import math

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.bridge import Newmark
from references.analytic import newmark_average_acceleration_free_undamped, sdof_step_load
from tolerances import ROUND_OFF

L, EI, MU = 2.0, 4.0e6, 300.0
K = 12 * EI / L**3
M = 13.0 / 35.0 * MU * L


def one_dof_bridge(damping_ratio: float = 0.0) -> tb.Bridge:
    sec = tb.Section(E=EI, nu=0.25, A=1.0, Iy=1.0, Iz=1.0, J=1.0, rho=MU)
    b = tb.Bridge("sdof")
    n0, n1 = b.add_node(0.0), b.add_node(L)
    b.add_beam(n0, n1, sec)
    b.fix(n0, "all")
    b.fix(n1, ["ux", "uy", "rx", "ry", "rz"])
    if damping_ratio:
        # stiffness-proportional damping c = a_k k gives zeta = a_k omega / 2
        b.set_rayleigh_damping(stiffness_coefficient=2 * damping_ratio / math.sqrt(K / M))
    return b


def test_one_dof_model_has_the_textbook_stiffness_and_mass():
    """k = 12EI/L³ and m = 13μL/35 to rounding (Przemieniecki, Theory of Matrix Structural Analysis)."""
    b = one_dof_bridge()
    assert b.n_dofs == 1
    assert b.stiffness_matrix().toarray()[0, 0] == pytest.approx(K, rel=1e-14)
    assert b.mass_matrix().toarray()[0, 0] == pytest.approx(M, rel=1e-14)


def test_average_acceleration_reproduces_the_exact_discrete_solution():
    """Undamped free vibration: the trapezoidal rule is a rotation by 2 arctan(ω dt/2) per step
    (Hughes, The Finite Element Method, §9.3), so the integrator must match that discrete solution
    to rounding (1e-12 relative over 200 steps allows ~200 ulp of accumulated round-off)."""
    b = one_dof_bridge()
    omega = math.sqrt(K / M)
    dt = 0.1 / omega
    integ = b.integrator(dt)
    u0, v0 = 1e-3, 0.0
    integ.set_state(u=np.array([u0]), v=np.array([v0]), a=np.array([-omega**2 * u0]))
    zero = np.zeros(1)
    u = [u0]
    for _ in range(200):
        integ.step(load_current=zero, load_next=zero)
        u.append(integ.u[0])
    expected, _, _ = newmark_average_acceleration_free_undamped(omega, u0, v0, dt, 200)
    np.testing.assert_allclose(u, expected, rtol=0, atol=ROUND_OFF * u0)


@pytest.mark.parametrize("newmark", [Newmark(), Newmark.hht(-0.1), Newmark.hht(-0.3)],
                         ids=["newmark", "hht-0.1", "hht-0.3"])
def test_second_order_convergence_on_a_damped_step_load(newmark):
    """Damped (5 %) oscillator under a step load from rest vs Chopra's closed form
    (Dynamics of Structures, eq. 4.3.2 with damping). Average acceleration and HHT-α are second
    order (Hilber, Hughes & Taylor 1977): halving dt must divide the error by 4, i.e. a fitted
    order within 1.9–2.1 over three halvings in the asymptotic range (ω dt ≤ 0.07), with the
    error taken as the maximum over the history."""
    zeta, F0 = 0.05, 1e4
    b = one_dof_bridge(zeta)
    omega = math.sqrt(K / M)
    t_end = 3 * 2 * math.pi / omega
    errors = []
    coarse = 300
    t_check = np.arange(coarse + 1) * (t_end / coarse)
    exact = sdof_step_load(M, 2 * zeta * math.sqrt(K * M), K, F0, t_check)[0]
    for n_steps in (coarse, 2 * coarse, 4 * coarse, 8 * coarse):
        dt = t_end / n_steps
        integ = b.integrator(dt, newmark)
        f = np.array([F0])
        integ.initialize(load=f)
        u = [0.0]
        for _ in range(n_steps):
            integ.step(load_current=f, load_next=f)
            u.append(integ.u[0])
        # max error over the history on the coarse grid's times
        errors.append(np.max(np.abs(np.array(u)[:: n_steps // coarse] - exact)))
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(rates - 2.0) < 0.1), (errors, rates)
