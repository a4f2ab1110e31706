"""Track profiles: component ↔ rail conversion, exact series evaluation and spline profiles.

References: the conventions of docs/conventions.md ("Track irregularities"), closed-form
derivatives of a cosine, and the interpolation error order of B-splines.
"""

import math

import numpy as np
import pytest

from trainbridge.errors import InputError
from trainbridge import irregularity as ir
from trainbridge.irregularity import profile as profile_module
from tolerances import ROUND_OFF


def test_rails_from_components_follow_conventions():
    """docs/conventions.md: z_left = v + c/2, z_right = v − c/2 (c = z_left − z_right, + = left rail
    high), y_left = a + g/2, y_right = a − g/2 (g = y_left − y_right, + = widened). Hand values."""
    rails = ir.rails_from_components(vertical=0.010, cross_level=0.004, alignment=-0.002, gauge=0.001)
    assert (rails.z_left, rails.z_right) == pytest.approx((0.012, 0.008), abs=1e-15)
    assert (rails.y_left, rails.y_right) == pytest.approx((-0.0015, -0.0025), abs=1e-15)


def test_round_trip_rails_components_rails():
    """Round trip per-rail → components → per-rail (and back) is the identity to round-off
    (1e-16 of the magnitudes: each step is one addition and a halving)."""
    rng = np.random.default_rng(1)
    zl, zr, yl, yr = rng.normal(scale=3e-3, size=(4, 1000))
    back = ir.components_from_rails(zl, zr, yl, yr).rails()
    np.testing.assert_allclose(back.as_array(), np.stack([zl, zr, yl, yr]), rtol=0, atol=1e-17)
    comps = rng.normal(scale=3e-3, size=(4, 1000))
    again = ir.rails_from_components(*comps).components()
    np.testing.assert_allclose(again.as_array(), comps, rtol=0, atol=1e-17)


def _single_harmonic_profile(a=2e-3, omega=0.7, phi=0.4, component="cross_level"):
    harm = ir.Harmonics(np.array([omega]), np.array([a]), np.array([phi]))
    return ir.HarmonicProfile({component: harm}, x_start=0.0, x_end=200.0, dx=0.25)


@pytest.mark.parametrize("method", ["czt", "horner", "direct"])
def test_series_derivatives_exact_single_harmonic(method):
    """r = a cos(Ωx + φ): r' = −aΩ sin(Ωx + φ), r'' = −aΩ² cos(Ωx + φ) (closed form), for each
    evaluation path. Cross-level c splits into z_left = c/2 and z_right = −c/2. Tolerance 1e-12
    of the amplitude: round-off of the transforms."""
    a, omega, phi = 2e-3, 0.7, 0.4
    p = _single_harmonic_profile(a, omega, phi)
    x = np.linspace(3.0, 180.0, 709)  # uniform row, as the czt path needs
    expected = [a * np.cos(omega * x + phi), -a * omega * np.sin(omega * x + phi),
                -a * omega**2 * np.cos(omega * x + phi)]
    for d in (0, 1, 2):
        if method == "horner":
            # Horner's path is meant for non-uniform positions
            xs = np.sort(np.random.default_rng(d).uniform(0, 200, 500))
            ref = [a * np.cos(omega * xs + phi), -a * omega * np.sin(omega * xs + phi),
                   -a * omega**2 * np.cos(omega * xs + phi)][d]
            got = p.evaluate_components(xs, d, method="horner").cross_level
            np.testing.assert_allclose(got, ref, rtol=0, atol=ROUND_OFF * a * omega**d)
            continue
        rails = p.evaluate(x, d, method=method)
        np.testing.assert_allclose(rails.z_left, 0.5 * expected[d], rtol=0, atol=ROUND_OFF * a * omega**d)
        np.testing.assert_allclose(rails.z_right, -0.5 * expected[d], rtol=0, atol=ROUND_OFF * a * omega**d)
        assert np.all(rails.y_left == 0) and np.all(rails.y_right == 0)


def test_evaluation_paths_agree_on_generated_profile():
    """The chirp-z (uniform rows) and Horner paths against the plain cosine sum, for values,
    slopes and curvatures at the positions of 32 wheelsets moving at 83 m/s (rows of shape
    (32, n)). Tolerance 1e-10 of the largest value: accumulated round-off over ~2000 harmonics."""
    p = ir.generate_profile("german_low", 1000.0, 0.25, seed=8)
    t = np.arange(400) * 2e-3
    x = 100.0 + 17.5 * np.arange(32)[:, None] + 83.3 * t[None, :]
    x_random = np.random.default_rng(3).uniform(0, 1000, size=(4, 300))
    for d in (0, 1, 2):
        fast = p.evaluate(x, d).as_array()
        ref = p.evaluate(x[:3], d, method="direct").as_array()
        scale = np.abs(ref).max()
        np.testing.assert_allclose(fast[:, :3], ref, rtol=0, atol=1e-10 * scale)
        assert fast.shape == (4, 32, 400)
        horner = p.evaluate(x_random, d, method="horner").as_array()
        direct = p.evaluate(x_random, d, method="direct").as_array()
        np.testing.assert_allclose(horner, direct, rtol=0, atol=1e-10 * np.abs(direct).max())


def test_direct_sum_chunking_does_not_change_values(monkeypatch):
    """The direct sum bounds its temporaries by chunking; a tiny chunk must give the same
    numbers (to round-off of the summation order: 1e-13 of the values)."""
    p = ir.generate_profile("fra_4", 600.0, 0.375, seed=2)
    x = np.random.default_rng(4).uniform(0, 600, 1000)
    big = p.evaluate(x, 2, method="direct").as_array()
    monkeypatch.setattr(profile_module, "_DIRECT_CHUNK_ELEMENTS", 5000)
    small = p.evaluate(x, 2, method="direct").as_array()
    np.testing.assert_allclose(small, big, rtol=0, atol=1e-13 * np.abs(big).max())


def test_slope_matches_finite_difference_of_values():
    """Independent check of r' and r'' of a generated profile: central differences of r with
    h = 1e-3 m have truncation error h² r'''/6 and h² r''''/12; with Ω ≤ 2π rad/m that is
    below (hΩ)² ≈ 4e-5 of the derivative scale, so the tolerance is 1e-4 of it (+ round-off)."""
    p = ir.generate_profile("german_high", 500.0, 0.25, seed=6)
    x = np.linspace(10.0, 490.0, 3001)
    h = 1e-3
    r = lambda y, d=0: p.evaluate_components(y, d).vertical
    fd1 = (r(x + h) - r(x - h)) / (2 * h)
    fd2 = (r(x + h) - 2 * r(x) + r(x - h)) / h**2
    d1, d2 = r(x, 1), r(x, 2)
    assert np.abs(fd1 - d1).max() < 1e-4 * np.abs(d1).max()
    # the second difference also carries round-off ~ eps·|r|/h² ≈ 1e-16·3e-3/1e-6 = 3e-13 (1/m)
    assert np.abs(fd2 - d2).max() < 1e-4 * np.abs(d2).max() + 1e-12


@pytest.mark.parametrize("degree", [3, 5])
def test_sampled_profile_interpolation_order(degree):
    """SampledProfile of a·sin(kx), λ = 20 m, h = 0.25 m: interpolating B-splines of degree p have
    errors ≤ C (kh)^(p+1−d) a k^d in the d-th derivative away from the ends; the bound used is
    that with C = 1 (the error constants of spline interpolation are far below 1 for these
    degrees), and halving h must reduce the error by about 2^(p+1−d) (order check, ≥ 0.6 of it).
    The spline passes exactly through the data (interpolation, 1e-15)."""
    a, k = 3e-3, 2 * math.pi / 20.0
    errs = {}
    for h in (0.25, 0.125):
        x = np.arange(0, 400 + h / 2, h)
        p = ir.SampledProfile.from_components(x, a * np.sin(k * x), 0 * x, 0 * x, 0 * x, degree=degree)
        assert np.abs(p.evaluate_components(x).vertical - a * np.sin(k * x)).max() < 1e-15
        xe = np.random.default_rng(0).uniform(40, 360, 2000)
        exact = [a * np.sin(k * xe), a * k * np.cos(k * xe), -a * k**2 * np.sin(k * xe)]
        for d in (0, 1, 2):
            err = np.abs(p.evaluate_components(xe, d).vertical - exact[d]).max()
            assert err < (k * h) ** (degree + 1 - d) * a * k**d, (h, d)
            errs[h, d] = err
    for d in (0, 1, 2):
        assert errs[0.25, d] / errs[0.125, d] > 0.6 * 2 ** (degree + 1 - d)


def test_sampled_profile_curvature_continuous_at_knots():
    """The lead's requirement: r' and r'' continuous across the knots. At knot ± 1e-7 m the jump
    must be of the size r''' · 2e-7 (smooth), not a finite discontinuity: bound 1e-5 of max|r''|."""
    x = np.arange(0, 100.25, 0.25)
    y = 1e-3 * np.random.default_rng(5).normal(size=x.size)  # rough data: worst case for the spline
    for degree in (3, 5):
        p = ir.SampledProfile.from_components(x, y, 0 * x, 0 * x, 0 * x, degree=degree)
        knots = x[20:-20]
        for d in (1, 2):
            left = p.evaluate_components(knots - 1e-7, d).vertical
            right = p.evaluate_components(knots + 1e-7, d).vertical
            scale = np.abs(p.evaluate_components(x, d).vertical).max()
            assert np.abs(right - left).max() < 1e-5 * scale


def test_to_sampled_converges_to_series():
    """A generated (series) profile resampled on dx = λ_min/20 and splined (degree 5) agrees with
    the exact series; bound: Σ_k a_k Ω_k^d (Ω_k dx)^(6−d) summed over harmonics, the per-harmonic
    interpolation bound of test_sampled_profile_interpolation_order with the triangle inequality."""
    p = ir.generate_profile("german_low", 400.0, 0.25, (1.0, 80.0), seed=12)
    dx = 0.05
    s = p.to_sampled(dx=dx)
    xe = np.random.default_rng(1).uniform(20, 380, 3000)
    harm = p.harmonics["vertical"]
    for d in (0, 1, 2):
        bound = np.sum(harm.amplitude * harm.omega**d * (harm.omega * dx) ** (6 - d))
        err = np.abs(s.evaluate_components(xe, d).vertical - p.evaluate_components(xe, d).vertical)
        assert err.max() < bound


def test_sample_and_grid():
    """sample() returns the analysis grid and rails on it; the grid stays inside the extent."""
    p = ir.generate_profile("fra_5", 1000.0, 0.375, seed=1)
    x, rails = p.sample()
    assert x[0] == 0.0 and x[-1] <= 1000.0 and x[-1] > 1000.0 - 0.375
    np.testing.assert_allclose(np.diff(x), 0.375, rtol=ROUND_OFF)
    assert rails.as_array().shape == (4, x.size)


@pytest.mark.parametrize("x, derivative, words", [
    (np.array([-1.0, 5.0]), 0, ["'x'", "outside the profile extent"]),
    (np.array([10.0, 250.0]), 0, ["'x'", "outside"]),
    (np.array([np.nan]), 0, ["'x'", "NaN"]),
    (np.array([1.0]), 3, ["derivative", "0, 1 or 2"]),
])
def test_evaluate_bad_input(x, derivative, words):
    """Positions outside the extent, NaN, or a derivative order other than 0–2: InputError."""
    p = _single_harmonic_profile()
    with pytest.raises(InputError) as info:
        p.evaluate(x, derivative)
    for w in words:
        assert w in str(info.value)


def test_sampled_profile_bad_input():
    """Unsorted or duplicated positions, NaN values and a wrong degree are rejected."""
    x = np.arange(10.0)
    zeros = np.zeros(10)
    with pytest.raises(InputError, match="strictly increasing"):
        ir.SampledProfile.from_components(x[::-1], zeros, zeros, zeros, zeros)
    with pytest.raises(InputError, match="NaN"):
        ir.SampledProfile.from_components(x, np.where(x == 3, np.nan, 0), zeros, zeros, zeros)
    with pytest.raises(InputError, match="degree"):
        ir.SampledProfile.from_components(x, zeros, zeros, zeros, zeros, degree=4)


def test_excitation_matches_time_differences():
    """excitation(): r_dot = V r', r_ddot = V² r'' + V̇ r' (chain rule). Checked against central
    differences in time of r(x(t)) for a braking contact point x(t) = x0 + V0 t + ½ a t²
    (V0 = 80 m/s, a = −1.2 m/s²), step τ = 1e-5 s: truncation (Ωmax V τ)² ≈ 2.5e-5 relative, so
    the tolerance is 1e-4 of the magnitude (+ second-difference round-off)."""
    p = ir.generate_profile("german_high", 800.0, 0.25, seed=21)
    t = np.linspace(0.5, 8.0, 400)
    x0, v0, acc = 30.0, 80.0, -1.2
    pos = lambda tt: x0 + v0 * tt + 0.5 * acc * tt**2
    r, r_dot, r_ddot = p.excitation(pos(t), v0 + acc * t, acc)
    assert r.shape == (4, t.size)
    tau = 1e-5
    rr = lambda tt: p.evaluate(pos(tt)).as_array()
    fd1 = (rr(t + tau) - rr(t - tau)) / (2 * tau)
    fd2 = (rr(t + tau) - 2 * rr(t) + rr(t - tau)) / tau**2
    np.testing.assert_allclose(r, rr(t), rtol=0, atol=0)
    assert np.abs(fd1 - r_dot).max() < 1e-4 * np.abs(r_dot).max()
    # second difference round-off: eps |r| / τ² ≈ 2e-16 · 5e-3 / 1e-10 ≈ 1e-8 m/s²
    assert np.abs(fd2 - r_ddot).max() < 1e-4 * np.abs(r_ddot).max() + 1e-7


def test_tapered_profile_fades_in_and_out_smoothly():
    """tapered(): exactly zero before the fade-in, exactly the base profile between the ramps,
    derivatives by the product rule (checked against central differences, h = 1e-4 m: truncation
    below 1e-5 of the scale for Ω ≤ 2π rad/m and 20 m ramps), and r', r'' continuous at the ramp
    ends (the quintic smoothstep has s' = s'' = 0 there: jumps bounded by r''' · 2e-7 m)."""
    base = ir.generate_profile("german_low", 600.0, 0.25, seed=2)
    p = base.tapered(ramp_in=(50.0, 70.0), ramp_out=(500.0, 520.0))
    x_before = np.linspace(0, 50, 101)
    assert np.all(p.evaluate(x_before).as_array() == 0.0)
    x_mid = np.linspace(70, 500, 1001)
    for d in (0, 1, 2):
        np.testing.assert_array_equal(p.evaluate(x_mid, d).as_array(), base.evaluate(x_mid, d).as_array())
    assert np.all(p.evaluate(np.linspace(520, 600, 51)).as_array() == 0.0)
    x = np.concatenate([np.linspace(50.5, 69.5, 300), np.linspace(500.5, 519.5, 300)])
    h = 1e-4
    r = lambda y, d=0: p.evaluate(y, d).as_array()
    fd1 = (r(x + h) - r(x - h)) / (2 * h)
    fd2 = (r(x + h) - 2 * r(x) + r(x - h)) / h**2
    assert np.abs(fd1 - r(x, 1)).max() < 1e-5 * np.abs(r(x, 1)).max()
    assert np.abs(fd2 - r(x, 2)).max() < 1e-4 * np.abs(r(x, 2)).max() + 1e-8
    for edge in (50.0, 70.0, 500.0, 520.0):
        for d in (1, 2):
            jump = r(np.array([edge + 1e-7]), d) - r(np.array([edge - 1e-7]), d)
            assert np.abs(jump).max() < 1e-5 * np.abs(base.evaluate(x_mid, d).as_array()).max()


def test_tapered_bad_ramps():
    base = _single_harmonic_profile()
    with pytest.raises(InputError, match="ramp_in"):
        base.tapered(ramp_in=(10.0, 5.0))
    with pytest.raises(InputError, match="ramp_out"):
        base.tapered(ramp_in=(0.0, 50.0), ramp_out=(40.0, 60.0))
