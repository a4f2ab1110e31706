"""The in-place machinery of the ISI driver against plain numpy: the vehicle pass over whole-train
arrays with its residual sums, the residual and combination sweeps, and IQN-ILS in Gram form
against the textbook least-squares update (Degroote, Bathe & Vierendeels 2009, eqs. 18-21)."""

import math

import numpy as np
import pytest

import trainbridge as tb
from trainbridge import ISIOptions, _core
from trainbridge import isi as isi_module
from trainbridge.subsystems import interface_sums
from tolerances import ROUND_OFF


def _whole_train_arrays(train, n_samples, rng):
    nw = train.n_axles
    irregularity = 1e-3 * rng.standard_normal((n_samples, nw, 9))
    deck = 1e-3 * rng.standard_normal((n_samples, nw, 9))
    before = deck + 1e-5 * rng.standard_normal(deck.shape)
    return irregularity, deck, before


def test_vehicle_pass_on_whole_train_arrays_equals_the_per_vehicle_pass():
    """Vehicles reading their wheelsets of the whole-train irregularity and deck arrays, and
    writing into one force array, give the forces of Train.run over the per-vehicle sums bit for
    bit (the same additions and products); the convergence sums after the pass equal numpy's over
    the whole arrays to rounding (1e-12: different summation order)."""
    rng = np.random.default_rng(4)
    train = tb.Train.from_library("ice3_8car")
    speed, dt, ns = 70.0, 1e-3, 700  # more than two blocks of 256 steps
    irr, deck, before = _whole_train_arrays(train, ns, rng)
    slices, start = [], 0
    for v in train.vehicles:
        slices.append(slice(start, start + v.n_wheelsets))
        start += v.n_wheelsets
    reference = train.run([np.ascontiguousarray(irr[:, sl] + deck[:, sl]) for sl in slices], speed, dt,
                          check_wheel_loads=False)
    ref_forces = np.concatenate([r.forces for r in reference], axis=1)
    forces_in = ref_forces + 100.0 * rng.standard_normal(ref_forces.shape)
    static = np.zeros((train.n_axles, 4))
    static[:, :2] = np.concatenate([v.static_wheel_loads for v in train.vehicles])
    forces = np.full_like(ref_forces, np.nan)
    residual = np.full_like(ref_forces, np.nan)
    integrators = [v.integrator(speed, dt) for v in train.vehicles]
    outs = _core.vehicle.run_train_on_track(
        integrators=integrators, first_wheelset=[sl.start for sl in slices], irregularity=irr, deck=deck,
        forces=forces, labels=[v.name for v in train.vehicles], initial="static", keep_dofs=True, floor_points=None,
        check_wheel_loads=False, n_threads=2, speeds=None, accelerations=None, longitudinal_inertia=False)
    sums = interface_sums(forces, deck, {"deck_before": before, "force_input": forces_in, "residual": residual,
                                         "static_forces": static})
    np.testing.assert_array_equal(forces, ref_forces)
    for out, ref in zip(outs, reference):
        np.testing.assert_array_equal(out["a"], ref.a)
    np.testing.assert_array_equal(residual, ref_forces - forces_in)
    total = sums.__getitem__
    assert total("residual2") == pytest.approx(np.sum((ref_forces - forces_in) ** 2), rel=ROUND_OFF)
    assert total("dynamic2") == pytest.approx(np.sum((ref_forces - static) ** 2), rel=ROUND_OFF)
    np.testing.assert_allclose(total("deck_change2"), np.sum((deck - before) ** 2, axis=(0, 1)), rtol=ROUND_OFF)
    np.testing.assert_allclose(total("deck_norm2"), np.sum(deck**2, axis=(0, 1)), rtol=ROUND_OFF)
    with pytest.raises(tb.InputError, match="forces must be a writeable C-contiguous float64"):
        _core.vehicle.run_train_on_track(
            integrators=integrators, first_wheelset=[sl.start for sl in slices], irregularity=irr, deck=deck,
            forces=forces[::2], labels=[v.name for v in train.vehicles], initial="static", keep_dofs=False,
            floor_points=None, check_wheel_loads=False, n_threads=1, speeds=None, accelerations=None,
            longitudinal_inertia=False)


def test_residual_and_combination_sweeps_equal_numpy():
    rng = np.random.default_rng(5)
    shape = (300, 6, 4)
    target, given, forces = (rng.standard_normal(shape) for _ in range(3))
    static = rng.standard_normal(shape[1:])
    residual = np.empty(shape)
    r2, d2 = _core.isi.force_residual(target, given, forces, static, residual)
    np.testing.assert_array_equal(residual, target - given)
    assert r2 == pytest.approx(np.sum((target - given) ** 2), rel=ROUND_OFF)
    assert d2 == pytest.approx(np.sum((forces - static) ** 2), rel=ROUND_OFF)
    rows = rng.standard_normal((5, 5000))
    c = rng.standard_normal(5)
    out = np.empty(5000)
    change2 = _core.isi.combine_rows(rows, c, 3, out)
    np.testing.assert_allclose(out, c @ rows, rtol=1e-13, atol=1e-13)
    assert change2 == pytest.approx(np.sum((c @ rows - rows[3]) ** 2), rel=ROUND_OFF)
    with pytest.raises(tb.InputError, match="writeable C-contiguous float64"):
        _core.isi.force_residual(target, given, forces, static, residual[:, ::-1])


def _textbook_iqn_ils(h, x0, omega, history, n_iterations):
    """Degroote et al. (2009): x_{k+1} = o_k + W c, c = argmin ‖V c + r_k‖ by lstsq, with
    V, W the differences of residuals and outputs of the last passes; first step relaxed."""
    xs, outs, res = [x0], [], []
    x = x0
    for _ in range(n_iterations):
        o = h(x)
        r = o - x
        outs.append(o)
        res.append(r)
        if len(res) == 1:
            x = x + omega * r
        else:
            v = np.column_stack([res[i + 1] - res[i] for i in range(len(res) - 1)][-history:])
            w = np.column_stack([outs[i + 1] - outs[i] for i in range(len(outs) - 1)][-history:])
            c = np.linalg.lstsq(v, -r, rcond=None)[0]
            x = o + w @ c
        xs.append(x)
    return xs


@pytest.mark.parametrize("history", [12, 2])
def test_iqn_ils_in_gram_form_follows_the_textbook_update(history):
    """On a linear contraction h(x) = A x + b in R^n (n = 3 x 4 x 4), the ring-buffer / Gram
    IQN-ILS of the driver produces the iterates of the textbook least-squares IQN-ILS to 1e-9
    (the Gram route squares the conditioning: 1e-9 of the iterate norm covers it over 6 passes),
    also when the history is truncated to 2 differences; the scheme's ``step2`` is ‖x_{k+1} − x_k‖²."""
    rng = np.random.default_rng(6)
    shape = (3, 4, 4)
    n = int(np.prod(shape))
    a = rng.standard_normal((n, n))
    a *= 0.9 / np.max(np.abs(np.linalg.eigvals(a)))
    b = rng.standard_normal(n)

    def h(x):
        return a @ x + b

    x0 = rng.standard_normal(n)
    options = ISIOptions(scheme="iqn-ils", history=history, relaxation=0.5)
    expected = _textbook_iqn_ils(h, x0, 0.5, history, 6)
    scheme = isi_module._IQNILS(options, shape)
    x = x0.reshape(shape).copy()
    for k in range(6):
        target = scheme.output_buffer(x)
        target[...] = h(x.reshape(-1)).reshape(shape)
        residual = scheme.residual_buffer()
        np.subtract(target, x, out=residual)
        before = x.copy()
        x, _ = scheme.update(x, target, residual)
        scale = np.linalg.norm(expected[k + 1])
        assert np.linalg.norm(x.reshape(-1) - expected[k + 1]) <= 1e-9 * scale, k
        # the input change the stop test's bridge gain needs, formed from the Gram products without
        # the overwritten input: equal to the difference of the iterates (1e-9 as above)
        assert math.sqrt(scheme.step2) == pytest.approx(np.linalg.norm(x - before), rel=1e-9), k
