"""The ISI stop test (docs/subsystems.md "What converged means"): the force residual of the last
pass and the deck residual it implies, against independent references — the fully coupled solver
(method="coupled", the discrete fixed point the iteration converges to) and an explicit bridge pass
(Bridge.run_moving_loads) under the returned forces."""

import math
import warnings

import numpy as np
import pytest

import trainbridge as tb
from trainbridge import ISIOptions
from cases import light_girder

B0 = 0.75  # m: the deck norm weights the roll at the rails, b0·θ (trainbridge.convergence.deck_norm2)
TOLERANCE = 1e-4


def box_girder_32m():
    """The 32 m box girder of bench/python/bench_isi_convergence.py (22.2 t/m, f1 6.3 Hz)."""
    section = tb.Section(E=3.45e10, nu=0.2, A=8.8889, Iy=10.947, Iz=86.216, J=22.650, rho=2500.0)
    return tb.Bridge.girder([32.0], 16, section, damping=0.02, name="32 m box, 22.2 t/m")


@pytest.fixture(scope="module")
def train():
    return tb.Train.from_library("ice3_8car")


@pytest.fixture(scope="module")
def track():
    return tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=700.0, dx=0.25, band=(2.0, 80.0),
                               seed=2013, x_start=-350.0)


def deck_norm(deck):
    return math.sqrt(np.sum(deck[..., 0] ** 2) + B0 * B0 * np.sum(deck[..., 3] ** 2) + np.sum(deck[..., 6] ** 2))


def deviation(result, reference):
    """(forces, deck) of ``result`` against the coupled solver, as bench/python/bench_isi_convergence.py
    measures them: relative to the dynamic forces and to the deck displacements under the wheels."""
    dynamic = reference.forces - reference.static_forces[None]
    return (float(np.linalg.norm(result.forces - reference.forces) / np.linalg.norm(dynamic)),
            deck_norm(result.deck_motion - reference.deck_motion) / deck_norm(reference.deck_motion))


def run(bridge, train, track, speed_kmh, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        return tb.simulate(bridge, train, speed_kmh / 3.6, track=track, approach=20.0, tail=0.5,
                           options=ISIOptions(on_failure="flag", **options))


def test_stops_at_pass_two_where_the_lagging_test_needed_three(train, track):
    """On the 32 m box girder at 200 km/h the plain scheme's forces after pass 1 are already within
    1e-2 of the coupled solution (measured 3.1e-3), so with tolerance 1e-2 pass 2 has a force
    residual below it. The old test compared the decks of passes 2 and 1, which differ by the
    bridge's response to the pass-1 residual (measured 1.7e-2 > 1e-2) and would have run a third
    pass; the new one stops at pass 2, and its answer is within the tolerance of the coupled one."""
    bridge = box_girder_32m()
    reference = tb.simulate(bridge, train, 200 / 3.6, track=track, approach=20.0, tail=0.5, method="coupled")
    first = run(bridge, train, track, 200, scheme="none", tolerance=1e-2, max_passes=1)
    assert deviation(first, reference)[0] <= 1e-2  # the premise: the forces after pass 1 are good enough
    r = run(bridge, train, track, 200, scheme="none", tolerance=1e-2)
    assert r.iteration.converged and r.iteration.passes == 2
    lagging_deck_change = deck_norm(r.deck_motion - first.deck_motion) / deck_norm(r.deck_motion)
    assert lagging_deck_change > 1e-2  # the old criterion at pass 2: not converged
    assert max(deviation(r, reference)) <= 1e-2


def test_first_pass_after_a_rigid_start_cannot_stop(train, track):
    """After a rigid-bridge start the first bridge-gain sample is quasi-static and under-estimates
    the dynamic response, so pass 1 carries no deck bound (inf) and cannot stop, however loose the
    tolerance; after a static initial guess it can."""
    bridge = box_girder_32m()
    rigid = run(bridge, train, track, 200, scheme="none", tolerance=0.5, max_passes=3)
    assert rigid.iteration.deck_residual[0] == math.inf and rigid.iteration.passes == 2
    static = run(bridge, train, track, 200, scheme="none", tolerance=0.5, max_passes=3, initial_guess="static")
    assert static.iteration.passes == 1 and math.isfinite(static.iteration.deck_residual[0])


@pytest.mark.slow  # five runs and five bridge passes: 4 s idle, 27 s on the loaded 2-core machine
def test_deck_residual_is_the_bridge_response_to_the_force_residual(train, track):
    """The quantity the stop test bounds, B r_k = B o_k − d_k, formed independently: one explicit
    bridge pass (Bridge.run_moving_loads) under the forces the run returns, minus the deck it
    returns. With verify_deck (the default) the driver's last deck residual is exactly that (to
    rounding: 1e-9 relative, the two passes sum in the same order but the deck norms in another).
    Without it the driver's gain estimate stands in; for the plain scheme on this girder it is
    within a factor of 2.5 of the true value at every pass (measured 0.497 at pass 2 to 1.5 at
    pass 5: the gain is measured on the iteration's previous steps, not on the residual itself,
    which is why the default confirms it by a bridge pass)."""
    bridge = box_girder_32m()
    for passes in (2, 3, 4, 5):
        r = run(bridge, train, track, 200, scheme="none", tolerance=1e-12, max_passes=passes, verify_deck=False)
        response = bridge.run_moving_loads(r.dt, r.wheelset_position, np.ascontiguousarray(r.forces),
                                           speed=np.full_like(r.wheelset_position, r.speed), check_dt=False)
        true = deck_norm(response.contact_motion - r.deck_motion) / deck_norm(r.deck_motion)
        assert true / 2.5 <= r.iteration.deck_residual[-1] <= 2.5 * true, passes
    checked = run(bridge, train, track, 200, scheme="none")
    assert checked.iteration.converged and "deck residual measured" in checked.iteration.message
    response = bridge.run_moving_loads(checked.dt, checked.wheelset_position, np.ascontiguousarray(checked.forces),
                                       speed=np.full_like(checked.wheelset_position, checked.speed), check_dt=False)
    true = deck_norm(response.contact_motion - checked.deck_motion) / deck_norm(checked.deck_motion)
    assert checked.iteration.deck_residual[-1] == pytest.approx(true, rel=1e-9)


CASES = [  # (bridge, speed, options): heavy and light girders, several speeds and schemes
    ("box", 160, {}),
    ("box", 300, {"scheme": "none"}),
    # the case where the gain estimate alone stopped too early (deck 1.4e-4 off at pass 3) and the
    # deck check sends the iteration on to pass 4
    ("box", 240, {"moving_masses": True}),
    ("22t", 360, {"moving_masses": True}),
    ("22t", 200, {"scheme": "aitken"}),
    ("12t", 280, {}),
    ("6t", 240, {}),
]


@pytest.mark.slow  # 22 s in the full suite on the loaded 2-core machine (load ~7)
@pytest.mark.parametrize("name, speed_kmh, options", CASES)
def test_converged_means_within_tolerance_of_the_coupled_solver(train, track, name, speed_kmh, options):
    """Whenever the iteration reports converged at tolerance 1e-4, its wheel forces and its deck
    motion under the wheels are within 1e-4 of the coupled solver's (the discrete fixed point on
    the same grid), measured as bench/README.md states them. The tolerance is the claim itself:
    both residuals of the last pass are below it and the iteration contracts (the error is the
    residual scaled by 1/|1 − λ|, below 1 for the alternating added-mass iteration)."""
    bridge = {"box": box_girder_32m, "22t": lambda: light_girder(22e3), "12t": lambda: light_girder(12e3),
              "6t": lambda: light_girder(6e3)}[name]()
    reference = tb.simulate(bridge, train, speed_kmh / 3.6, track=track, approach=20.0, tail=0.5, method="coupled")
    r = run(bridge, train, track, speed_kmh, tolerance=TOLERANCE, max_passes=40, **options)
    assert r.iteration.converged
    error_forces, error_deck = deviation(r, reference)
    assert error_forces <= TOLERANCE and error_deck <= TOLERANCE, (error_forces, error_deck, r.iteration.passes)


def test_verify_deck_must_be_a_bool(train):
    with pytest.raises(tb.InputError, match="verify_deck must be True or False, got 'yes'"):
        tb.simulate(box_girder_32m(), train, 50.0, options=ISIOptions(verify_deck="yes"))
