"""The inter-system iteration against independent references, and its bookkeeping."""


import numpy as np
import pytest

import trainbridge as tb
from trainbridge import ConvergenceError, InputError, ISIOptions, TrainbridgeWarning
from references.analytic import sprung_mass_on_beam_reference

from cases import light_girder
from tolerances import ROUND_OFF


@pytest.mark.parametrize("scheme", ["none", "aitken", "iqn-ils"])
def test_biggs_sprung_mass_by_isi(biggs, scheme):
    """Biggs 1964 / Yang & Yau 1997: peak midspan deflection 2.4073 mm (1 %) and peak sprung-mass
    acceleration 0.1480 m/s² (3 %), the tolerances for a 20-element FE beam with
    Newmark; the whole midspan history also agrees with the monolithic modal ODE solution (20
    modes, DOP853) within 0.5 % of its peak (FE and time discretisation at dt = 2e-4 s)."""
    case, bridge, train = biggs
    r = tb.simulate(bridge, train, case["v"], dt=2e-4, approach=0.0, tail=0.0, record_nodes=[20],
                    options=ISIOptions(scheme=scheme, tolerance=1e-8))
    assert r.iteration.converged
    w = -r.node_displacement[:, 0, 2]
    assert w.max() == pytest.approx(2.4073e-3, rel=1e-2)
    acc = np.abs(r.vehicles[0].a[:, 0]).max()
    assert acc == pytest.approx(0.1480, rel=3e-2)
    ref = sprung_mass_on_beam_reference(case["L"], case["EI"], case["mu"], case["m_v"], case["k_v"], 0.0, case["v"])
    w_ref = ref.deflection(case["L"] / 2)(r.time) if callable(ref.deflection(case["L"] / 2)) else None
    if w_ref is None:
        w_ref = np.interp(r.time, ref.t, ref.w_mid)
    assert np.max(np.abs(w - w_ref)) <= 5e-3 * w_ref.max()


def test_moving_force_limit_equals_the_bridge_pass(biggs):
    """With the vehicle dynamics switched off (moving constant forces) the forces do not depend on
    the deck: the vehicles return exactly what the bridge was given at the first pass, so the next
    bridge pass would repeat it and the iteration stops there (one pass, exact fixed point), and the
    result equals one bridge pass under the static axle loads, to rounding."""
    case, bridge, _ = biggs
    train = tb.Train.from_library("ice3_8car").as_moving_forces()
    r = tb.simulate(bridge, train, 250 / 3.6, dt=5e-4, approach=5.0, tail=0.1, record_nodes=[20])
    assert r.iteration.converged and r.iteration.passes == 1
    assert r.iteration.force_residual == [0.0] and r.iteration.deck_residual == [0.0]
    assert "exact fixed point" in r.iteration.message
    direct = bridge.run_moving_loads(5e-4, r.wheelset_position, np.broadcast_to(r.static_forces, r.forces.shape),
                                     speed=np.full_like(r.wheelset_position, 250 / 3.6), record_nodes=[20],
                                     check_dt=False)
    np.testing.assert_array_equal(r.forces, np.broadcast_to(r.static_forces, r.forces.shape))
    np.testing.assert_allclose(r.node_displacement, direct.node_displacement, rtol=0, atol=1e-15)
    np.testing.assert_allclose(r.deck_motion, direct.contact_motion, rtol=0, atol=ROUND_OFF)


@pytest.mark.slow  # 10 s in the full suite on the loaded 2-core machine (load ~7)
def test_all_schemes_reach_the_same_fixed_point():
    """The acceleration scheme changes the path, not the answer: converged histories of the plain,
    Aitken and IQN-ILS schemes agree to a few times the tolerance (ISI changes the solution
    procedure, not the discrete solution; Zhang & Xia 2013)."""
    bridge = light_girder(12e3)
    train = tb.Train.from_library("ice3_8car")
    runs = {s: tb.simulate(bridge, train, 200 / 3.6, approach=5.0, tail=0.3,
                           options=ISIOptions(scheme=s, tolerance=1e-7, max_passes=60))
            for s in ("none", "aitken", "iqn-ils")}
    base = runs["none"]
    for s, r in runs.items():
        assert r.iteration.converged, s
        dyn = base.dynamic_forces
        assert np.linalg.norm(r.dynamic_forces - dyn) <= 1e-5 * np.linalg.norm(dyn)


@pytest.mark.slow  # 10 s in the full suite on the loaded 2-core machine (load ~7)
def test_divergence_is_detected_and_reported():
    """A 24 m girder at 3 t/m under an ICE3 train: the plain scheme diverges (the added-mass
    instability of partitioned schemes, Causin, Gerbeau & Nobile 2005) and the driver stops with the pass history and
    a suggestion instead of returning an unconverged answer; with on_failure='flag' it returns the result flagged."""
    bridge = light_girder(3e3, f1=2.0)
    train = tb.Train.from_library("ice3_8car")
    with pytest.raises(ConvergenceError, match="did not converge") as err:
        tb.simulate(bridge, train, 180 / 3.6, approach=5.0, tail=0.3, options=ISIOptions(scheme="none", max_passes=30))
    assert err.value.history.passes >= 2 and "scheme='iqn-ils'" in str(err.value)
    with pytest.warns(TrainbridgeWarning, match="did not converge"):
        r = tb.simulate(bridge, train, 180 / 3.6, approach=5.0, tail=0.3,
                        options=ISIOptions(scheme="none", max_passes=30, on_failure="flag"))
    assert not r.iteration.converged


@pytest.mark.slow  # 10 s in the full suite on the loaded 2-core machine (load ~7)
def test_neighbouring_speed_initial_guess_saves_passes():
    """A converged result at 200 km/h, resampled by wheel position, starts the 205 km/h run closer
    to its fixed point than the rigid bridge does: fewer passes, same answer (to the tolerance)."""
    bridge = light_girder(6e3)
    train = tb.Train.from_library("ice3_8car")
    opts = ISIOptions(tolerance=1e-6)
    near = tb.simulate(bridge, train, 200 / 3.6, approach=5.0, tail=0.3, options=opts)
    cold = tb.simulate(bridge, train, 205 / 3.6, approach=5.0, tail=0.3, options=opts)
    warm = tb.simulate(bridge, train, 205 / 3.6, approach=5.0, tail=0.3,
                       options=ISIOptions(tolerance=1e-6, initial_guess=near))
    assert warm.iteration.passes < cold.iteration.passes
    assert np.linalg.norm(warm.dynamic_forces - cold.dynamic_forces) <= 1e-4 * np.linalg.norm(cold.dynamic_forces)


def test_result_round_trip_is_lossless(tmp_path, biggs):
    """save() then load() gives every array bit for bit and the iteration record."""
    case, bridge, train = biggs
    r = tb.simulate(bridge, train, case["v"], dt=1e-3, approach=2.0, tail=0.1, record_nodes=[10, 20])
    path = r.save(tmp_path / "run.npz")
    assert not list(tmp_path.glob("*.partial"))
    back = tb.Result.load(path)
    for key in ("time", "forces", "deck_motion", "rail_excitation", "node_displacement", "wheelset_position"):
        np.testing.assert_array_equal(getattr(back, key), getattr(r, key))
    np.testing.assert_array_equal(back.vehicles[0].a, r.vehicles[0].a)
    assert back.iteration.force_residual == r.iteration.force_residual
    assert back.record_nodes == [10, 20] and back.speed == r.speed


def test_bad_input(biggs):
    case, bridge, train = biggs
    with pytest.raises(InputError, match="speed must be a positive number"):
        tb.simulate(bridge, train, -10.0)
    with pytest.raises(InputError, match="method 'magic' unknown"):
        tb.simulate(bridge, train, 30.0, method="magic")
    with pytest.raises(InputError, match="ISI scheme 'fast' unknown"):
        tb.simulate(bridge, train, 30.0, options=ISIOptions(scheme="fast"))
    with pytest.raises(InputError, match="tolerance must lie in"):
        tb.simulate(bridge, train, 30.0, options=ISIOptions(tolerance=2.0))
    profile = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=50.0, dx=0.25, seed=3)
    with pytest.raises(InputError, match="the irregularity profile covers 0 to 50 m"):
        tb.simulate(bridge, train, 30.0, track=profile)


@pytest.mark.slow  # 10 s in the full suite on the loaded 2-core machine (load ~7)
def test_moving_masses_converge_faster_to_the_same_answer():
    """Causin, Gerbeau & Nobile 2005 (the added-mass effect): moving the wheelset inertia to the bridge side removes
    the lagged added mass. On the 24 m, 6 t/m girder (modal bridge, 12 modes) the moving-mass iteration needs at most
    two thirds of the plain scheme's passes (measured 12 vs 23), and both reach the same fixed point:
    the deck motion under the wheels and the dynamic wheel forces agree to 1e-4 of their norms (a
    few times the 1e-5 tolerance of each run)."""
    bridge = light_girder(6e3)
    train = tb.Train.from_library("ice3_8car")
    track = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=500.0, dx=0.25, band=(1.0, 80.0),
                                seed=7, x_start=-250.0)
    kw = dict(track=track, approach=20.0, tail=0.3, modes=12)
    plain = tb.simulate(bridge, train, 240 / 3.6, options=ISIOptions(scheme="none", tolerance=1e-5, max_passes=60),
                        **kw)
    moving = tb.simulate(bridge, train, 240 / 3.6,
                         options=ISIOptions(scheme="none", tolerance=1e-5, moving_masses=True), **kw)
    assert moving.iteration.passes <= (2 * plain.iteration.passes) // 3
    z_plain, z_moving = plain.deck("z"), moving.deck("z")
    assert np.linalg.norm(z_moving - z_plain) <= 1e-4 * np.linalg.norm(z_plain)
    assert np.linalg.norm(moving.forces - plain.forces) <= 1e-4 * np.linalg.norm(plain.dynamic_forces)


@pytest.mark.slow  # 12 s in the full suite on the loaded 2-core machine (load ~7)
def test_modal_and_fe_bridges_give_the_same_isi_answer():
    """With enough modes (all but one of a 16-element girder) the modal bridge reproduces the FE
    bridge inside the iteration too: converged deck motion within 1e-6 of its peak."""
    bridge = light_girder(12e3)
    train = tb.Train.from_library("ice3_8car")
    opts = ISIOptions(tolerance=1e-8)
    fe = tb.simulate(bridge, train, 220 / 3.6, approach=5.0, tail=0.2, options=opts)
    modal = tb.simulate(bridge, train, 220 / 3.6, approach=5.0, tail=0.2, options=opts, modes=bridge.n_dofs - 1)
    peak = np.abs(fe.deck("z")).max()
    assert np.abs(modal.deck("z") - fe.deck("z")).max() <= 1e-6 * peak


def test_progress_is_called_with_the_recorded_residuals(biggs):
    """Contract item 3: progress(pass_number, force_residual, deck_residual) after every ISI pass,
    with exactly the residuals the iteration record keeps; the coupled method calls it once at the
    end with zeros; a non-callable is refused."""
    case, bridge, train = biggs
    calls = []
    r = tb.simulate(bridge, train, case["v"], dt=1e-3, approach=2.0, tail=0.1,
                    options=ISIOptions(tolerance=1e-8), progress=lambda *a: calls.append(a))
    it = r.iteration
    assert it.passes >= 3
    assert calls == list(zip(range(1, it.passes + 1), it.force_residual, it.deck_residual))
    coupled = []
    tb.simulate(bridge, train, case["v"], dt=1e-3, approach=2.0, tail=0.1, method="coupled",
                progress=lambda *a: coupled.append(a))
    assert coupled == [(0, 0.0, 0.0)]
    with pytest.raises(InputError, match="progress must be a callable"):
        tb.simulate(bridge, train, case["v"], progress=3)
