"""Bridge.run_static_loads (the quasi-static pass) against beam theory, superposition and a
crawl-speed dynamic pass."""

import math
import time

import numpy as np
import pytest

import trainbridge as tb
from trainbridge import InputError
from trainbridge.indices import dynamic_amplification
from trainbridge.results import Result

from cases import light_girder
from tolerances import ROUND_OFF

L, E, G_MOD = 24.0, 3.45e10, 1.4375e10
IY, IZ, J = 2.0, 30.0, 5.0


@pytest.fixture(scope="module")
def girder():
    """A simply supported Euler–Bernoulli girder, 24 m in 16 elements, fork-supported (rx fixed)."""
    section = tb.Section(E=E, G=G_MOD, A=4.0, Iy=IY, Iz=IZ, J=J, rho=2500.0)
    return tb.Bridge.girder([L], 16, section)


def test_midspan_load_gives_pl3_over_48ei(girder):
    """A 100 kN axle (50 kN per rail) at mid-span: w = P L³/(48 E I) at mid-span node 8.
    Euler–Bernoulli elements with work-equivalent loads are nodally exact, so 1e-10."""
    u = girder.run_static_loads([[L / 2]], [[50e3, 50e3, 0.0, 0.0]], record_nodes=[8])
    assert u.shape == (1, 1, 6)
    assert -u[0, 0, 2] == pytest.approx(100e3 * L**3 / (48 * E * IY), rel=1e-10)


def test_load_inside_an_element_is_distributed_exactly(girder):
    """P at a = 5.1 m (inside element 3, not on a node): mid-span deflection
    P a (3L² − 4a²)/(48 E I) (Roark, simply supported beam, a <= L/2), nodally exact: 1e-10.
    This checks the project's load distribution (Hermite shape functions, contact_nodal_loads)."""
    a = 5.1
    u = girder.run_static_loads([[a]], [[50e3, 50e3, 0.0, 0.0]], record_nodes=[8])
    assert -u[0, 0, 2] == pytest.approx(100e3 * a * (3 * L**2 - 4 * a**2) / (48 * E * IY), rel=1e-10)


def test_unequal_wheel_loads_twist_and_lateral_force_bend_sideways(girder):
    """P_left − P_right = 20 kN at mid-span with half gauge b0 = 0.75 m: torque
    Mx = −b0 (P_L − P_R) (conventions.md) and mid-span roll Mx L/(4 G J) between fork supports;
    H_left + H_right = 30 kN at rail height 0: lateral deflection H L³/(48 E Iz). Exact (linear
    torsion and Hermite bending elements): 1e-10."""
    u = girder.run_static_loads([[L / 2]], [[60e3, 40e3, 10e3, 20e3]], record_nodes=[8])
    torque = -0.75 * 20e3
    assert u[0, 0, 3] == pytest.approx(torque * L / (4 * G_MOD * J), rel=1e-10)
    assert u[0, 0, 1] == pytest.approx(30e3 * L**3 / (48 * E * IZ), rel=1e-10)
    assert -u[0, 0, 2] == pytest.approx(100e3 * L**3 / (48 * E * IY), rel=1e-10)


def test_two_loads_superpose(girder):
    """Two wheelsets at once equal the sum of each alone (linear statics), at every record node
    and position, to rounding; rows with no wheel on the bridge are zero."""
    position = np.array([[3.0, -1.0], [7.3, 4.8], [20.0, 17.5], [30.0, 27.5]])
    forces = np.array([[50e3, 50e3, 0, 0], [70e3, 60e3, 5e3, 5e3]])
    nodes = [2, 8, 13]
    both = girder.run_static_loads(position, forces, record_nodes=nodes)
    first = girder.run_static_loads(position[:, :1], forces[:1], record_nodes=nodes)
    second = girder.run_static_loads(position[:, 1:], forces[1:], record_nodes=nodes)
    np.testing.assert_allclose(both, first + second, rtol=0, atol=1e-14)
    assert np.all(both[3] == 0.0)
    # per-sample forces (n_samples, n_wheelsets, 4) give the same as constant ones
    per_sample = girder.run_static_loads(position, np.broadcast_to(forces, (4, 2, 4)), record_nodes=nodes)
    np.testing.assert_array_equal(per_sample, both)


def test_reciprocal_and_direct_paths_agree():
    """run_static_loads solves by reciprocity (few record DOFs) or sample by sample (many); the
    record set picks the path by operation count. Three record nodes (18 solves: reciprocity)
    against every node (about 1800 record DOFs for 200 positions: direct) on a
    3 × 32 m girder, 200 positions of 4 wheelsets with unequal and lateral loads: the same
    displacements to rounding (1e-12 of the peak)."""
    section = tb.Section(E=E, G=G_MOD, A=4.0, Iy=IY, Iz=IZ, J=J, rho=2500.0)
    bridge = tb.Bridge.girder([32.0] * 3, 100, section)
    position = np.linspace(-20.0, 120.0, 200)[:, None] - np.array([0.0, 2.5, 17.5, 20.0])[None, :]
    forces = np.tile([70e3, 60e3, 3e3, 1e3], (4, 1))
    few = [50, 151, 252]
    all_nodes = list(range(bridge.n_nodes))
    u_few = bridge.run_static_loads(position, forces, record_nodes=few)
    u_all = bridge.run_static_loads(position, forces, record_nodes=all_nodes)
    np.testing.assert_allclose(u_all[:, few], u_few, rtol=0, atol=ROUND_OFF * np.abs(u_few).max())
    assert np.all(np.abs(u_few[:, :, [1, 2, 3]]).max(axis=(0, 1)) > 0)  # lateral, vertical and roll all occur


def test_bad_inputs(girder):
    with pytest.raises(InputError, match="position"):
        girder.run_static_loads([1.0, 2.0], [[1, 1, 0, 0]])
    with pytest.raises(InputError, match="forces"):
        girder.run_static_loads([[1.0]], [[1, 1, 0]])
    with pytest.raises(InputError, match="finite"):
        girder.run_static_loads([[math.nan]], [[1, 1, 0, 0]])
    with pytest.raises(InputError, match="record node"):
        girder.run_static_loads([[1.0]], [[1, 1, 0, 0]], record_nodes=[999])


def test_crawl_speed_dynamic_pass_amplification_tends_to_one():
    """Second method: a dynamic FE pass (run_moving_forces) of one 100 kN axle at 1 m/s over the
    24 m, f1 = 3 Hz light girder. The speed parameter α = v/(2 f1 L) = 0.007, and the dynamic
    increment of a moving force is of order α (Frýba), so the amplification is 1 within 1 % and
    the histories agree within 1 % of the static peak (the damping's quasi-static lag is also
    O(α))."""
    bridge = light_girder(12e3)
    run = bridge.run_moving_forces([100e3], [0.0], 1.0, 1.5e-3, record_nodes=[8])
    position = run.time[:, None] * 1.0
    static = bridge.run_static_loads(position, [[50e3, 50e3, 0.0, 0.0]], record_nodes=[8])
    n = run.time.size
    result = Result(time=run.time, speed=1.0, dt=1.5e-3, wheelset_position=position,
                    wheelset_vehicle=np.zeros(1, int), static_forces=np.array([[50e3, 50e3, 0, 0]]),
                    forces=np.zeros((n, 1, 4)), deck_motion=np.zeros((n, 1, 9)), rail_excitation=np.zeros((n, 1, 9)),
                    record_nodes=[8], node_displacement=run.node_displacement, static_node_displacement=static)
    (amp,) = dynamic_amplification(result)
    assert amp["amplification"] == pytest.approx(1.0, abs=1e-2)
    peak = np.max(-static[:, 0, 2])
    assert np.max(np.abs(run.node_displacement[:, 0, 2] - static[:, 0, 2])) < 1e-2 * peak


def test_large_model_many_positions_is_cheap():
    """About 10⁴ DOFs (3 × 32 m in 560 elements per span), 5000 positions of an 8-wheelset train,
    61 record nodes: one factorisation and 6 solves per record node (reciprocity), well under 5 s
    on a shared 2-core machine (measured 0.3 s alone). For one axle on a node the record nodes'
    deflections agree with SciPy's sparse LU on K to 1e-6 of their peak: the two factorisations'
    rounding differs by about cond(K)·ε, and K of 5.7 cm elements is ill-conditioned (axial EA/h
    against bending EI/L³; measured 1.6e-7)."""
    import scipy.sparse.linalg as spla

    section = tb.Section(E=E, G=G_MOD, A=4.0, Iy=IY, Iz=IZ, J=J, rho=2500.0)
    bridge = tb.Bridge.girder([32.0] * 3, 560, section)
    assert bridge.n_dofs > 9000
    position = np.linspace(-50.0, 150.0, 5000)[:, None] - np.array([0, 2.5, 15, 17.5, 25, 27.5, 40, 42.5])[None, :]
    forces = np.tile([70e3, 70e3, 2e3, 2e3], (8, 1))
    nodes = list(range(0, 1683, 28))
    start = time.perf_counter()
    u = bridge.run_static_loads(position, forces, record_nodes=nodes)
    assert time.perf_counter() - start < 5.0
    # second method for one load: SciPy's sparse LU on K with the load vector written by hand
    # (an axle on a node loads only that node's uz), against the CHOLMOD/reciprocity path
    k = 2500
    on_node = [n for n in nodes if 1 <= n < 560][0]
    x_node = 32.0 * on_node / 560
    single = bridge.run_static_loads([[x_node]], [[70e3, 70e3, 0.0, 0.0]], record_nodes=nodes)
    f = np.zeros(bridge.n_dofs)
    f[bridge.free_dof(on_node, "uz")] = -140e3
    ref = spla.spsolve(bridge.stiffness_matrix().tocsc(), f)
    expected = np.array([ref[bridge.free_dof(n, "uz")] if bridge.free_dof(n, "uz") >= 0 else 0.0 for n in nodes])
    np.testing.assert_allclose(single[0, :, 2], expected, rtol=0, atol=1e-6 * np.abs(expected).max())
    assert np.all(np.isfinite(u)) and np.max(-u[k, :, 2]) > 0
