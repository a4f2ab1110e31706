"""Load effects at speed.

- Midspan moment under a constant force crossing a simply supported span against the modal closed
  form of L. Frýba, *Vibration of Solids and Structures under Moving Loads*, 3rd ed., Thomas
  Telford 1999, §1.3 (undamped beam from rest): per mode j, with Ω_j = jπc/L and
  ω_j = (jπ/L)² √(EI/μ),
  q_j(t) = 2P/(μL) · [sin Ω_j t − (Ω_j/ω_j) sin ω_j t] / (ω_j² − Ω_j²),
  and the moment M(x, t) = Σ_j EI (jπ/L)² q_j(t) sin(jπx/L) (sagging positive).
- Reactions against the applied loads and the inertia of the deck at every step: the vertical
  equilibrium of the whole girder, Σ R_z = Σ P + ∫ μ ẅ dx, with the integral of the Hermite field
  of the nodal accelerations (Gauss–Legendre, exact for the cubic): a second, independent route
  to the reactions that uses no element matrix.
"""

import numpy as np
import pytest

import trainbridge as tb
from trainbridge import load_effects as le

SECTION = tb.Section(E=3.5e10, A=5.0, Iy=2.0, Iz=10.0, J=4.0, rho=2500.0, nu=0.2, polar_inertia=5e4)
P = 1.0e5
L = 20.0


def _fryba_moment(x, t, c, n_modes=4000):
    EI, mu = SECTION.E * SECTION.Iy, SECTION.mass_per_length
    j = np.arange(1, n_modes + 1)[:, None]
    Omega = j * np.pi * c / L
    omega = (j * np.pi / L) ** 2 * np.sqrt(EI / mu)
    q = 2 * P / (mu * L) * (np.sin(Omega * t) - Omega / omega * np.sin(omega * t)) / (omega**2 - Omega**2)
    return np.sum(EI * (j * np.pi / L) ** 2 * q * np.sin(j * np.pi * x / L), axis=0)


def _fryba_shear(x, t, c, n_modes=20000):
    """V = dM/dx = Σ EI (jπ/L)³ q_j cos(jπx/L), in blocks of modes (the series falls as 1/j)."""
    EI, mu = SECTION.E * SECTION.Iy, SECTION.mass_per_length
    out = np.zeros_like(t)
    for first in range(1, n_modes + 1, 2000):
        j = np.arange(first, min(first + 2000, n_modes + 1))[:, None]
        Omega = j * np.pi * c / L
        omega = (j * np.pi / L) ** 2 * np.sqrt(EI / mu)
        q = 2 * P / (mu * L) * (np.sin(Omega * t) - Omega / omega * np.sin(omega * t)) / (omega**2 - Omega**2)
        out += np.sum(EI * (j * np.pi / L) ** 3 * q * np.cos(j * np.pi * x / L), axis=0)
    return out


def _pass(bridge, c, dt, sections):
    n = int(np.floor(L / c / dt)) + 1  # while the force is on the span (the closed form's range)
    position = (np.arange(n) * dt * c)[:, None]
    forces = np.broadcast_to(np.array([P / 2, P / 2, 0.0, 0.0]), (n, 1, 4))
    resolved = le.resolve_sections(bridge, sections)
    nodes = le.needed_nodes(bridge, resolved)
    out = bridge.run_moving_loads(dt, position, forces, record_nodes=nodes, record_velocity=True, check_dt=False)
    values = le.compute(bridge, resolved, nodes=nodes, displacement=out.node_displacement,
                        velocity=out.node_velocity, acceleration=out.node_acceleration, position=position,
                        forces=forces)
    return np.arange(n) * dt, values, out, nodes


@pytest.mark.slow  # 9 s in the full suite on the loaded 2-core machine (load ~7)
@pytest.mark.parametrize("c", [40.0, 90.0])
def test_midspan_moment_against_fryba_modal_closed_form(c):
    """Within 1 % of the static peak PL/4 at every step, and the peak within 1 %. Error budget,
    measured (40 and 90 m/s): 40 elements, dt = 1e-4 s (107 steps per period of mode 1, 9.3 Hz)
    deviate by at most 0.16 % / 0.25 % of PL/4; 20 or 80 elements change that by < 0.03 % (the
    nodal end forces are exact statically, so the mesh matters little), dt = 5e-5 s halves it
    (0.10 % / 0.14 %): the time step dominates. The peaks agree within 0.04 %. The 4000-mode sum
    differs from an 8000-mode one by < 0.005 % of PL/4."""
    bridge = tb.Bridge.girder([L], elements_per_span=40, section=SECTION)
    t, values, _out, _nodes = _pass(bridge, c, 1e-4, ["midspans"])
    reference = _fryba_moment(L / 2, t, c)
    scale = P * L / 4
    assert np.max(np.abs(values[:, 0, 0] - reference)) < 0.01 * scale
    assert np.max(values[:, 0, 0]) == pytest.approx(np.max(reference), rel=0.01)


def test_reactions_balance_loads_and_inertia_every_step():
    """Σ R_z − P = ∫ μ ẅ dx at every step, to round-off (1e-9 of P: the two sides are sums of
    about 40 terms of size P)."""
    bridge = tb.Bridge.girder([L], elements_per_span=20, section=SECTION)  # undamped: no a_m term
    t, values, out, nodes = _pass(bridge, 70.0, 2e-4, ["reactions"])
    reactions = values[:, :, 1].sum(axis=1)
    xyz = bridge.node_coordinates
    chain = list(bridge.track_lines[0].nodes)
    # the reaction sections recorded only the nodes next to the supports: run again recording all
    full = bridge.run_moving_loads(2e-4, (np.arange(len(t)) * 2e-4 * 70.0)[:, None],
                                   np.broadcast_to(np.array([P / 2, P / 2, 0, 0]), (len(t), 1, 4)),
                                   record_nodes=chain, check_dt=False)
    acc = full.node_acceleration
    mu = SECTION.mass_per_length
    g, w = np.polynomial.legendre.leggauss(3)
    xi, w = (g + 1) / 2, w / 2
    N = np.stack([1 - 3 * xi**2 + 2 * xi**3, xi - 2 * xi**2 + xi**3, 3 * xi**2 - 2 * xi**3, -xi**2 + xi**3])
    inertia = np.zeros(len(t))
    for a in range(len(chain) - 1):
        le_ = xyz[chain[a + 1], 0] - xyz[chain[a], 0]
        wi, wj = acc[:, a, 2], acc[:, a + 1, 2]
        ti, tj = -acc[:, a, 4], -acc[:, a + 1, 4]  # dw/dx = −ry (a positive pitch lowers the +X end)
        field = np.outer(wi, N[0]) + np.outer(le_ * ti, N[1]) + np.outer(wj, N[2]) + np.outer(le_ * tj, N[3])
        inertia += mu * le_ * field @ w
    assert np.max(np.abs(inertia)) > 0.01 * P  # the check has something to balance
    assert np.allclose(reactions - P, inertia, rtol=0, atol=1e-9 * P)


def test_modal_pass_with_the_static_correction_of_the_modes_left_out():
    """With ``modes=10`` the load effects take the quasi-static response of the modes left out
    (mode-acceleration method), so that the truncated field equilibrates the wheel loads on the
    element: against the FE pass (verified above against Frýba), the midspan moment within 0.5 % of
    PL/4 (measured 0.18 %) and the reactions within 3 % of P (measured 1.9 %: the inertia of the
    modes left out, which no quasi-static term carries); without the correction the reactions were
    67 % of P off."""
    bridge = tb.Bridge.girder([L], elements_per_span=20, section=SECTION)
    c, dt = 60.0, 2e-4
    n = int(L / c / dt) + 1
    position = (np.arange(n) * dt * c)[:, None]
    forces = np.broadcast_to(np.array([P / 2, P / 2, 0.0, 0.0]), (n, 1, 4))
    fe = le.from_pass(bridge, ["midspans", "reactions"], dt=dt, position=position, forces=forces)
    modal = le.from_pass(bridge, ["midspans", "reactions"], dt=dt, position=position, forces=forces, modes=10)
    assert np.max(np.abs(modal.values[:, 0, 0] - fe.values[:, 0, 0])) < 0.005 * P * L / 4
    assert np.max(np.abs(modal.values[:, 1:, 1] - fe.values[:, 1:, 1])) < 0.03 * P


@pytest.mark.slow  # 8 s in the full suite on the loaded 2-core machine (load ~7)
@pytest.mark.parametrize("c", [40.0, 90.0])
def test_shear_at_a_quarter_point_against_fryba(c):
    """The shear force at x = 5 m against the series V = dM/dx of the same closed form, at the
    samples where the force is more than 1 m from the section (the series' Gibbs oscillation at
    the jump), within 4 % of P/2. Measured: 1.4 % (40 m/s) / 3.0 % (90 m/s) with 40 elements and
    dt = 0.1 ms, 2.1 % at 90 m/s with dt = 0.05 ms, 20 or 80 elements within 0.2 %: the time step
    dominates (the force's sudden entry at t = 0 excites high modes, which the shear weights by j³
    against the moment's j²); 20 000 against 40 000 modes differ by 0.03 %."""
    bridge = tb.Bridge.girder([L], elements_per_span=40, section=SECTION)
    t, values, _out, _nodes = _pass(bridge, c, 1e-4, [5.0])
    every = slice(None, None, 7)  # every 7th step: the series costs n_modes per sample
    t, shear = t[every], values[every, 0, 1]
    reference = _fryba_shear(5.0, t, c)
    far = np.abs(c * t - 5.0) > 1.0
    assert np.max(np.abs(reference[far])) > 0.5 * P  # the comparison spans the shear's range
    assert np.max(np.abs(shear[far] - reference[far])) < 0.04 * P / 2
