"""A dipped weld and a rounded step reach the coupled run: the rail excitation ``simulate`` records
minus the deck motion under the wheels is the closed form of the profile at each wheelset's
position (z, V z', V² z'').

Reference: the cosine dip written out by hand (as in tests/profiles/test_exact_profiles.py, which
also checks the parabolic transitions against their closed form), evaluated at the positions the
run records; the fade-in of the first 20 m of travel (docs/scenario.md, track.ramp) is over before
the wheels reach the defects.
"""

from __future__ import annotations

import numpy as np

import trainbridge as tb
from trainbridge.irregularity import DippedWeld, PiecewiseLinearProfile


def cosine_dip(x, x0, d, lam):
    """z = -d/2 (1 - cos(2π(x - x0)/λ)) over [x0, x0 + λ] and its derivatives, by hand."""
    k = 2 * np.pi / lam
    inside = (x >= x0) & (x <= x0 + lam)
    forms = (-d / 2 * (1 - np.cos(k * (x - x0))), -d / 2 * k * np.sin(k * (x - x0)),
             -d / 2 * k * k * np.cos(k * (x - x0)))
    return [np.where(inside, f, 0.0) for f in forms]


def test_simulate_feeds_the_closed_form_to_every_wheelset():
    E = 3.45e10
    EI = 1.0e10
    section = tb.Section(E=E, nu=0.2, A=6.0, Iy=EI / E, Iz=20 * EI / E, J=EI / E, rho=2500.0,
                         polar_inertia=2500.0 * 21 * EI / E)
    bridge = tb.Bridge.girder([20.0], 10, section)
    vehicle = tb.Vehicle.sprung_masses(offsets=[0.0, 2.5], sprung_mass=[2e4, 2e4], stiffness=[2e6, 2e6],
                                       damping=[2e4, 2e4], unsprung_mass=[1500.0, 1500.0], name="two masses")
    train = tb.Train([vehicle], name="two masses")
    weld = DippedWeld(x=8.0, depth=0.002, length=1.0, rail="both")
    step = PiecewiseLinearProfile([[12.0, 0.0], [13.0, 0.003]], rounding=0.4)
    V = 30.0
    result = tb.simulate(bridge, train, V, track=weld + step, dt=5e-4, approach=30.0, tail=0.2)
    x = result.wheelset_position  # (n_samples, n_wheelsets)
    irregularity = result.rail_excitation[:, :, :3] - result.deck_motion[:, :, :3]
    weld_ref = cosine_dip(x, 7.5, 0.002, 1.0)
    step_ref = [step.value(x, d) for d in range(3)]  # the step's own closed form is checked in test_exact_profiles
    # z'' jumps at the ends of the dip and of the transitions: a wheel within 1e-9 m of one (the run
    # places the wheels by n dt V, the record by t V: positions equal to round-off) may fall either side
    jumps = np.array([7.5, 8.5, 11.8, 12.2, 12.8, 13.2])
    off_jumps = np.min(np.abs(x[..., None] - jumps), axis=-1) > 1e-9
    assert off_jumps.mean() > 0.99
    for d, scale in ((0, 1.0), (1, V), (2, V * V)):
        want = scale * (weld_ref[d] + step_ref[d])
        peak = np.max(np.abs(want))
        assert peak > 0
        # the same closed forms at the recorded positions: round-off only (1e-9 of the peak)
        np.testing.assert_allclose(irregularity[:, :, d][off_jumps], want[off_jumps], rtol=0, atol=1e-9 * peak)
    assert np.all(np.isfinite(result.forces))
