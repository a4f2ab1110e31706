"""A sprung mass accelerating and braking over a simply supported beam (Biggs 1964 / Yang & Yau
1997 parameters) through the ISI and the coupled solver, against an independent scipy ODE
solution of the same system in the beam's first 10 modes (variable_speed/reference.py, LSODA,
rtol 1e-10).

The FE model (40 beam elements, Newmark average acceleration, dt = 2e-4 s) is the one that
matches the constant-speed Biggs solution within 0.5 % of its peak (tests/isi/test_isi.py); the
same tolerance holds here: modal truncation at 10 modes changes the midspan deflection by 1e-4
of its peak (measured against 20 modes: 1.7e-7 of 1.9e-3 m; the terms fall as 1/n⁴), and the
measured time-step error (dt = 4e-4 against 2e-4 s) is below 2e-3 of the peak -- it is the
FE beam's and Newmark's own error at constant speed, not the speed change's."""

import functools

import numpy as np
import pytest

import trainbridge as tb
from trainbridge import samples
from trainbridge.isi import ISIOptions
from trainbridge.motion import ConstantAcceleration

from variable_speed.reference import BIGGS, accelerating_sprung_mass, exit_time
from tolerances import ROUND_OFF

#: (v0 [m/s], a [m/s²]): braking from 54 to 18 km/h, accelerating from 36 to 62 km/h over 25 m
CASES = [(15.0, -4.0), (10.0, 4.0)]


@functools.lru_cache(maxsize=None)
def models():
    """The Biggs beam (40 elements) and sprung mass: the package's samples (docs/samples.md)."""
    return samples.biggs_beam(40), samples.biggs_sprung_mass()


def run(v0, a, method, dt=2e-4):
    bridge, train = models()
    return tb.simulate(bridge, train, None, motion=ConstantAcceleration(v0, a), dt=dt, approach=0.0, tail=0.0,
                       record_nodes=[20], method=method, options=ISIOptions(tolerance=1e-9))


def midspan_error(result, v0, a):
    t_exit, ref = accelerating_sprung_mass(v0, a)
    inside = result.time <= t_exit
    w = -result.node_displacement[inside, 0, 2]
    w_ref = ref(result.time[inside])["w_mid"]
    return np.max(np.abs(w - w_ref)) / np.max(np.abs(w_ref)), w_ref


@pytest.mark.slow  # 99 s in the full suite on the loaded 2-core machine (load ~7)
@pytest.mark.parametrize("v0, a", CASES)
@pytest.mark.parametrize("method", ["isi", "coupled"])
def test_midspan_deflection_follows_the_ode(v0, a, method):
    r = run(v0, a, method)
    if method == "isi":
        assert r.iteration.converged
    error, w_ref = midspan_error(r, v0, a)
    # measured 2.0e-4 of the peak for all four (modal truncation 1e-4, FE beam + Newmark the rest);
    # 1e-3 keeps a 5x margin and stays 5x tighter than the constant-speed test's 0.5 %
    assert error <= 1e-3
    # the speed history is the motion's, recorded per sample
    np.testing.assert_allclose(r.speeds, v0 + a * np.clip(r.time, 0, None), rtol=ROUND_OFF)
    assert r.speed == pytest.approx(max(v0, r.speeds.max()))
    # the test can tell the speed change: the same mass at the constant initial speed is far off
    _, constant = accelerating_sprung_mass(v0, 0.0, n_modes=4)  # 4 modes: the control needs no more
    t = r.time[r.time <= min(exit_time(BIGGS["L"], v0, a), exit_time(BIGGS["L"], v0, 0.0))]
    assert np.max(np.abs(constant(t)["w_mid"] - np.interp(t, r.time, -r.node_displacement[:, 0, 2]))) \
        > 10 * 5e-3 * np.max(np.abs(w_ref))


@pytest.mark.slow  # 6 s in the full suite on the loaded 2-core machine (load ~7)
def test_isi_and_coupled_agree_and_the_time_step_error_is_small():
    """ISI and the coupled solver reach the same discrete solution (1e-6 of the peak: the ISI
    tolerance 1e-9 on the forces); halving dt changes the midspan deflection by < 2e-3 of its
    peak (the measured dt error quoted in the module docstring)."""
    v0, a = CASES[0]
    isi, coupled = run(v0, a, "isi"), run(v0, a, "coupled")
    w_isi, w_cpl = -isi.node_displacement[:, 0, 2], -coupled.node_displacement[:, 0, 2]
    assert np.max(np.abs(w_isi - w_cpl)) <= 1e-6 * np.max(np.abs(w_cpl))
    coarse = run(v0, a, "coupled", dt=4e-4)
    w_coarse = np.interp(coupled.time, coarse.time, -coarse.node_displacement[:, 0, 2])
    assert np.max(np.abs(w_coarse - w_cpl)) <= 2e-3 * np.max(np.abs(w_cpl))
