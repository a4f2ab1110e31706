"""Divergence detection on absolute levels, and the torsionally light deck (tests/cases.py; a 24 m
girder of 6 t/m with a torsional mass inertia of 653 kg m²/m: the wheelset roll inertia is then the
dominant added mass). References: the fully coupled solver (method="coupled") for the answer, and
closed-form sequences for the monitor."""

import re

import numpy as np
import pytest

import trainbridge as tb
from trainbridge import ConvergenceError, ISIOptions
from trainbridge.convergence import FORCE_LEVEL_LIMIT, DivergenceMonitor
from cases import narrow_light_girder


def test_monitor_catches_geometric_growth_with_a_levelled_relative_residual():
    """A blow-up x_k = (−2.2)^k x_0: residual and forces grow together, so the relative residual is
    constant (|1 − 1/λ| = 1.45) and says nothing; the absolute residual grows by 2.2 per pass and is
    called divergent after 4 consecutive growths above 10^4 times its smallest value."""
    monitor = DivergenceMonitor(passes=4, static2=1.0)
    verdicts = []
    for k in range(20):
        level2 = (1e-7 * 2.2 ** k) ** 2  # below the static level throughout: only growth can tell
        verdicts.append(monitor.check(residual2=(1.45**2) * level2, dynamic2=level2))
    first = next(k for k, v in enumerate(verdicts) if v is not None)
    # a growth counts once the residual stands above 10^4 x the smallest: from k = 12
    # (2.2^12 = 1.3e4); the fourth such growth is k = 15
    assert first == 15
    assert "grew for 4 passes" in verdicts[first] and "2.2" in verdicts[first]


def test_monitor_leaves_a_converging_alternating_iteration_alone():
    """A converging added-mass iteration alternates (λ = −0.8) and overshoots once at the start
    (an accelerated scheme's second pass): never flagged."""
    monitor = DivergenceMonitor(passes=4, static2=1.0)
    norms = [1e-2, 3e-2] + [3e-2 * 0.8**k for k in range(1, 40)]
    assert all(monitor.check(n * n, 0.04) is None for n in norms)


def test_monitor_leaves_the_transient_growth_of_a_converging_iteration_alone():
    """The residual norms of a run that converges after a transient growth, as measured (plain
    scheme with moving masses on the 24 m, 3 t/m girder at 160 km/h, relative to the first pass:
    down to 0.13, then up to 172, i.e. 1320x the smallest, with a dynamic force level up to 16x the
    static one; it converged at pass 57): not flagged."""
    growth = [1, 0.601, 0.328, 0.156, 0.13, 0.304, 0.734, 1.62, 3.28, 6.05, 10.3, 16.1, 23.7, 33, 44, 57.3, 73.2,
              91.9, 112, 133, 151, 165, 172, 172, 166, 153, 137, 118, 98, 79, 62, 47, 35, 25, 17, 12, 8, 5, 3, 2, 1]
    peak_level = 16.0
    monitor = DivergenceMonitor(passes=4, static2=1.0)
    assert all(monitor.check(g * g, (peak_level * g / max(growth)) ** 2) is None for g in growth)


def test_monitor_catches_a_force_level_far_above_the_static_loads():
    """Dynamic forces 100x the static wheel loads (norms over the run) are no physical iterate."""
    monitor = DivergenceMonitor(passes=4, static2=4.0)
    assert monitor.check(1.0, (0.9 * FORCE_LEVEL_LIMIT * 2.0) ** 2) is None
    why = monitor.check(1.0, (1.1 * FORCE_LEVEL_LIMIT * 2.0) ** 2)
    assert why is not None and "times the static wheel loads" in why


@pytest.fixture(scope="module")
def case():
    bridge = narrow_light_girder(6e3, polar_inertia=653.0)
    train = tb.Train.from_library("ice3_8car")
    track = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=700.0, dx=0.25,
                                band=(2.0, 80.0), seed=2013, x_start=-350.0)
    return bridge, train, track, dict(track=track, approach=20.0, tail=0.5)


def test_plain_scheme_blow_up_on_the_narrow_deck_is_reported_as_divergence(case):
    """Issue 10's case: the plain scheme at 300 km/h blows up (measured before: wheel forces of
    3e13 N with a relative residual levelled near 1.1, reported as 'no convergence in 30 passes').
    It is now reported as divergence within 16 passes (measured: pass 15, the force level), with the pass, the
    residuals, the force level and the wheelset, channel and time of the largest dynamic force."""
    bridge, train, _, kw = case
    with pytest.raises(ConvergenceError, match="diverges at pass") as err:
        tb.simulate(bridge, train, 300 / 3.6, options=ISIOptions(scheme="none", max_passes=30), **kw)
    history = err.value.history
    assert history.passes <= 16
    assert max(history.force_residual[-3:]) < 2.0  # the relative residual alone would not tell
    text = str(err.value)
    assert re.search(r"largest dynamic wheel force is [-0-9.e+]+ kN \(P_(left|right)", text)
    assert "wheelset" in text and "t = " in text and "moving_masses=True" in text


@pytest.mark.slow  # 10 + 7 passes and the coupled run: ~28 s on the shared 2-core machine
def test_torsionally_light_deck_converges_with_moving_masses(case):
    """The default (IQN-ILS on the FE bridge) stalls on this deck (measured: residual ~4e-3 after
    50 passes at 300 km/h); the non-convergence message names the option that converges. With
    moving_masses=True (the wheelset mass and roll inertia carried by the bridge) IQN-ILS converges
    in at most 10 passes (measured 7) to the coupled solver's answer within the 1e-4 tolerance."""
    bridge, train, _, kw = case
    with pytest.raises(ConvergenceError, match=r"ISIOptions\(moving_masses=True\)"):
        tb.simulate(bridge, train, 300 / 3.6, options=ISIOptions(max_passes=10), **kw)
    reference = tb.simulate(bridge, train, 300 / 3.6, method="coupled", **kw)
    r = tb.simulate(bridge, train, 300 / 3.6, options=ISIOptions(moving_masses=True), **kw)
    assert r.iteration.converged and r.iteration.passes <= 10
    dynamic = reference.forces - reference.static_forces[None]
    assert np.linalg.norm(r.forces - reference.forces) <= 1e-4 * np.linalg.norm(dynamic)
    z = reference.deck("z")
    assert np.linalg.norm(r.deck("z") - z) <= 1e-4 * np.linalg.norm(z)
