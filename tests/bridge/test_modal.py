"""Modal superposition of the bridge: against the FE pass, Frýba's closed form, and an independent
moving-mass solution."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import trainbridge as tb
from trainbridge import samples

L, E, IY, MU, P = 32.0, 3.45e10, 10.947, 3.4e4, 1.5e5
# the model: the sample 32 m beam with these numbers (trainbridge.samples.fryba_beam_32m, docs/samples.md)
beam = samples.fryba_beam_32m


def test_modal_pass_with_every_mode_equals_the_fe_pass():
    """With all modes but the highest kept and Rayleigh ratios per mode, modal superposition is an
    exact change of basis of the same Newmark recursion: displacements and deck motion agree to
    1e-9 of their peak (the dropped mode's share plus rounding; measured 5e-13)."""
    bridge = beam(20, track_eccentricity=1.5, damping=0.02)
    kwargs = dict(speed=300 / 3.6, dt=1e-3, duration=0.883, record_nodes=[10])
    fe = bridge.run_moving_forces([P, P], [0.0, 3.0], **kwargs)
    modal = bridge.run_moving_forces([P, P], [0.0, 3.0], modes=bridge.n_dofs - 1, **kwargs)
    scale = np.abs(fe.node_displacement).max()
    assert np.abs(modal.node_displacement - fe.node_displacement).max() <= 1e-9 * scale
    for k in (0, 3):  # z and roll at the contacts
        peak = np.abs(fe.contact_motion[:, :, k]).max()
        assert np.abs(modal.contact_motion[:, :, k] - fe.contact_motion[:, :, k]).max() <= 1e-9 * peak


def test_ten_modes_reproduce_the_peer_baseline():
    """docs/verification.md §1 (peer baseline): NumPy modal superposition with 10 modes gave
    0.338597 mm (+0.010 % against
    the closed form 0.338563 mm) for its 32 m problem with 2 % Rayleigh at modes 1, 2; ours must be
    within 0.05 % of the closed form (10-mode truncation +0.008 % per the note, plus the mesh)."""
    bridge = beam(40)
    f = [math.pi * n**2 / (2 * L**2) * math.sqrt(E * IY / MU) for n in (1, 2)]
    bridge.set_rayleigh_damping((f[0], 0.02), (f[1], 0.02))
    r = bridge.run_moving_forces([P], [0.0], speed=300 / 3.6, dt=1e-3, duration=0.883, record_nodes=[20], modes=10)
    assert -r.node_displacement[:, 0, 2].min() == pytest.approx(0.338563e-3, rel=5e-4)


def moving_mass_reference(m, v, n_modes=20, g=9.81):
    """Independent moving-mass solution on the sine modes (Frýba 1972, ch. 10 formulation):
    (M0 + m φφᵀ) q̈ + 2 m v φ φ′ᵀ q̇ + (K0 + m v² φ φ″ᵀ) q = m g φ, φ = sin(nπx/L) at x = vt,
    w positive downward, integrated with DOP853 at rtol 1e-10."""
    n = np.arange(1, n_modes + 1)
    k_n = n * np.pi / L
    omega2 = k_n**4 * E * IY / MU
    m0 = MU * L / 2

    def rhs(t, y):
        q, qd = y[:n_modes], y[n_modes:]
        x = v * t
        phi, dphi, ddphi = np.sin(k_n * x), k_n * np.cos(k_n * x), -k_n**2 * np.sin(k_n * x)
        A = m0 * np.eye(n_modes) + m * np.outer(phi, phi)
        b = m * g * phi - m0 * omega2 * q - 2 * m * v * phi * (dphi @ qd) - m * v**2 * phi * (ddphi @ q)
        return np.concatenate([qd, np.linalg.solve(A, b)])

    t_end = L / v
    t = np.linspace(0, t_end, 801)
    sol = solve_ivp(rhs, (0, t_end), np.zeros(2 * n_modes), method="DOP853", t_eval=t, rtol=1e-10, atol=1e-14)
    w_mid = np.sin(k_n * L / 2) @ sol.y[:n_modes]
    return t, w_mid


@pytest.mark.slow  # 17 s in the full suite on the loaded 2-core machine (load ~7)
def test_moving_mass_on_the_modal_path():
    """A heavy moving mass (60 t on a 1088 t span, so the inertia changes the peak by about 1 %) at
    200 km/h vs the independent moving-mass ODE above with the same 20 modes: peak midspan
    deflection within 0.2 % (FE mode shapes vs exact sine modes at 40 elements, Newmark at
    dt = 2e-4 s), and the moving mass must matter: the massless moving force differs by more."""
    m, v = 60e3, 200 / 3.6
    bridge = beam(40)
    dt = 2e-4
    ns = int(round(L / v / dt)) + 1
    t = np.arange(ns) * dt
    position = (v * t)[:, None]
    forces = np.zeros((ns, 1, 4))
    forces[:, 0, :2] = 0.5 * m * 9.81
    masses = np.zeros((1, 4, 3))  # each wheel's load grows by m/2 per unit upward deck acceleration
    masses[0, :2, 0] = 0.5 * m
    kwargs = dict(speed=np.full_like(position, v), record_nodes=[20], modes=20, check_dt=False)
    with_mass = bridge.run_moving_loads(dt, position, forces, contact_mass=masses, **kwargs)
    without = bridge.run_moving_loads(dt, position, forces, **kwargs)
    t_ref, w_ref = moving_mass_reference(m, v)
    peak = -with_mass.node_displacement[:, 0, 2].min()
    assert peak == pytest.approx(w_ref.max(), rel=2e-3)
    assert abs(-without.node_displacement[:, 0, 2].min() / w_ref.max() - 1) > 4e-3


def test_contact_mass_needs_the_modal_path():
    bridge = beam(10)
    with pytest.raises(tb.InputError, match="contact_mass needs the modal path"):
        bridge.run_moving_loads(1e-3, np.zeros((3, 1)), np.zeros((3, 1, 4)), contact_mass=np.zeros((1, 4, 3)),
                                check_dt=False)
    with pytest.raises(tb.InputError, match=r"contact_mass: expected finite values of shape \(1, 4, 3\)"):
        bridge.run_moving_loads(1e-3, np.zeros((3, 1)), np.zeros((3, 1, 4)), contact_mass=np.zeros((1, 3, 3)),
                                modes=5, check_dt=False)
