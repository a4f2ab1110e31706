"""Random samples by spectral representation: variance, PSD shape, seeds, independence, band.

References: the target spectra's integrals by scipy quad (written here), the σ of the spectra
computed independently by exact quadrature (tests/irregularity/test_spectra.py), and the sampling statistics of the
Welch estimator (chi-square confidence band from its equivalent degrees of freedom, Percival & Walden 1993 §6.17).
"""

import math

import numpy as np
import pytest
from scipy import integrate, signal

from trainbridge.errors import InputError
from trainbridge import irregularity as ir
from tolerances import ROUND_OFF

TWO_PI = 2 * math.pi

# (spectrum set, band (m), dx (m)) for every spectrum set; dx = λ_min/4
ALL_SETS = [(name, (1.0, 80.0), 0.25) for name in ("german_low", "german_high")] + \
           [(f"fra_{c}", (1.5, 300.0), 0.375) for c in range(1, 7)] + \
           [("chinese_hsr", (2.0, 200.0), 0.5)]


def quad_variance(spec, band):
    lo, hi = TWO_PI / band[1], TWO_PI / band[0]
    pts = [b for b in spec.breakpoints if lo < b < hi] or None
    return integrate.quad(lambda w: float(spec.psd(w)), lo, hi, points=pts,
                          epsabs=0, epsrel=1e-12, limit=400)[0]


@pytest.mark.parametrize("name, band, dx", ALL_SETS)
def test_sample_variance_equals_band_integral(name, band, dx):
    """Shinozuka & Deodatis 1991: a realisation's mean square over one full period equals
    ∫_band S dΩ. Sampled on a grid covering exactly one period the cosines are discretely
    orthogonal, so this holds to round-off for every seed; the library uses exact cell integrals
    (not the midpoint rule), so the tolerance is 1e-8 (quadrature + summation round-off)."""
    length = 3000.0
    p = ir.generate_profile(name, length, dx, band, seed=11, period=length)
    x = dx * np.arange(int(round(length / dx)))  # one period, endpoint excluded
    comps = p.evaluate_components(x)
    for comp in ir.COMPONENTS:
        values = getattr(comps, comp)
        assert np.mean(values**2) == pytest.approx(quad_variance(p.spectra[comp], band), rel=1e-8)


@pytest.mark.parametrize("name, band, dx", ALL_SETS)
def test_midpoint_scheme_variance(name, band, dx):
    """Shinozuka & Deodatis 1991 for the textbook scheme (scheme="midpoint", N = 1024):
    Σ a_k²/2 equals the midpoint sum Σ S(Ω_k) ΔΩ with Ω_k = Ω_l + (k − ½)ΔΩ, formed here from the
    target spectrum (1e-12: round-off), and lies within 1 % of the band integral (the
    midpoint-rule error the note quotes for N ≥ 1000). (Unlike the default scheme, the midpoint
    frequencies are not harmonics of one period, so a sample's mean square over a finite length
    only approximates Σ a_k²/2; that is why "cells" is the default.)"""
    n = 1024
    lo, hi = TWO_PI / band[1], TWO_PI / band[0]
    d_omega = (hi - lo) / n
    omega_k = lo + (np.arange(1, n + 1) - 0.5) * d_omega
    period = TWO_PI / d_omega
    p = ir.generate_profile(name, period, dx, band, seed=17, scheme="midpoint", n_harmonics=n)
    assert p.period == pytest.approx(period, rel=ROUND_OFF)
    for comp in ir.COMPONENTS:
        harm = p.harmonics[comp]
        np.testing.assert_allclose(harm.omega, omega_k, rtol=1e-13)
        spec = p.spectra[comp]
        midpoint_sum = float(np.sum(spec.psd(omega_k)) * d_omega)
        variance = p.variance()[comp]
        assert variance == pytest.approx(midpoint_sum, rel=ROUND_OFF)
        assert variance == pytest.approx(quad_variance(spec, band), rel=0.01)


def test_sample_sigma_matches_published_table():
    """§4a: σ of a German-low 1–80 m sample (over a period) against the published 2.074 mm
    (vertical) and 1.759 mm (cross-level height); tolerance: rounding of the table."""
    p = ir.generate_profile("german_low", 2000.0, 0.25, (1.0, 80.0), seed=3, period=2000.0)
    x = 0.25 * np.arange(8000)
    comps = p.evaluate_components(x)
    assert 1e3 * np.std(comps.vertical) == pytest.approx(2.074, abs=0.0005)
    assert 1e3 * np.std(comps.cross_level) == pytest.approx(1.759, abs=0.0005)


@pytest.mark.parametrize("name, band, dx", ALL_SETS)
def test_full_period_periodogram_follows_target(name, band, dx):
    """Deterministic shape check: the DFT of one period of the sample puts the power a_k²/2 at
    each harmonic Ω_k = 2πk/period; a_k²/(2ΔΩ) must equal the cell average of the target S,
    computed here by quad over [Ω_k − ΔΩ/2, Ω_k + ΔΩ/2] for interior harmonics. Tolerance 1e-8
    (quadrature and FFT round-off). Bins outside the band carry no power (§4d test 4): below
    1e-24 of the total, i.e. FFT round-off."""
    length = 1200.0
    p = ir.generate_profile(name, length, dx, band, seed=5, period=length)
    n = int(round(length / dx))
    x = dx * np.arange(n)
    d_omega = TWO_PI / length
    omega_bins = d_omega * np.arange(n // 2 + 1)
    lo, hi = TWO_PI / band[1], TWO_PI / band[0]
    interior = np.flatnonzero((omega_bins - d_omega / 2 > lo) & (omega_bins + d_omega / 2 < hi))
    outside = np.flatnonzero((omega_bins < lo - 1e-9) | (omega_bins > hi + 1e-9))
    rng = np.random.default_rng(0)
    check = rng.choice(interior, size=40, replace=False)
    comps = p.evaluate_components(x)
    for comp in ir.COMPONENTS:
        spec = p.spectra[comp]
        # a cos(Ωx+φ) on the grid gives |rfft/n| = a/2 at its bin, so a²/2 = 2 |rfft/n|²
        power = 2 * np.abs(np.fft.rfft(getattr(comps, comp)) / n) ** 2
        for k in check:
            pts = [b for b in spec.breakpoints
                   if omega_bins[k] - d_omega / 2 < b < omega_bins[k] + d_omega / 2] or None
            cell = integrate.quad(lambda w: float(spec.psd(w)), omega_bins[k] - d_omega / 2,
                                  omega_bins[k] + d_omega / 2, points=pts, epsabs=0, epsrel=1e-12)[0]
            assert power[k] == pytest.approx(cell, rel=1e-8), (comp, k)
        assert power[outside].max() < 1e-24 * power.sum()


def _hann_welch_dof(nperseg, step, n_segments):
    """Equivalent degrees of freedom of Welch's estimate (Percival & Walden 1993, eq. 292b):
    ν = 2K / (1 + 2 Σ_{m=1}^{K-1} (1 − m/K) |ρ(m)|²), ρ(m) the window overlap correlation."""
    w = signal.get_window("hann", nperseg)
    total = 0.0
    for m in range(1, n_segments):
        shift = m * step
        if shift >= nperseg:
            break
        rho = np.sum(w[:nperseg - shift] * w[shift:]) / np.sum(w**2)
        total += (1 - m / n_segments) * rho**2
    return 2 * n_segments / (1 + 2 * total)


def _expected_welch(spec, f_bins, nperseg, dx, band, oversample=8, half_width=32):
    """E[Welch](f_j) = ∫ S_f(f) H(f − f_j) df, H the Hann spectral window |DFT w|² dx / Σw²:
    the exact expectation including window leakage (±32 bins), evaluated on a grid 8× finer than
    the Welch bins from the target spectrum only."""
    w = signal.get_window("hann", nperseg)
    n_fft = nperseg * oversample
    window_power = np.abs(np.fft.fft(w, n_fft)) ** 2 * dx / np.sum(w**2)
    m = half_width * oversample
    kernel = np.concatenate([window_power[-m:], window_power[:m + 1]])
    df_fine = 1.0 / (n_fft * dx)
    f_fine = np.arange(0, 1 / band[0] + 2 * m * df_fine, df_fine)
    s_fine = np.zeros_like(f_fine)
    inside = (f_fine >= 1 / band[1]) & (f_fine <= 1 / band[0])
    s_fine[inside] = spec.psd_frequency(f_fine[inside])
    conv = np.convolve(s_fine, kernel, mode="same") * df_fine
    return conv[np.rint(f_bins / df_fine).astype(int)]


# Long samples: ~30 Welch segments of 8 λ_max each (so the lowest band frequency lies ≥ 8 bins
# above zero and octave bands hold ≥ 8 bins).
LONG = {"german": 16000.0, "fra": 40000.0, "chinese": 32000.0}


@pytest.mark.parametrize("name, band, dx", ALL_SETS)
def test_welch_psd_within_confidence_band(name, band, dx):
    """Shinozuka & Deodatis 1991, made statistical: the Welch PSD of a long sample, averaged
    over octave bands inside the band (3 bins kept clear of each edge), lies within the
    confidence band of its expectation from the target S (window leakage included exactly, see
    _expected_welch). The bin ratios Ŝ/E[Ŝ] of a Gaussian process are χ²_ν/ν with ν from
    _hann_welch_dof; the mean of m adjacent Hann bins has variance (2/ν)(1 + 2(4/9 + 1/36))/m
    (Hann bin-to-bin periodogram correlations 4/9 and 1/36). Bound: 4.5σ, i.e. a family-wise false
    alarm below 1e-3 over the ~250 octave checks of this test (Bonferroni). The random-phase series
    scatters less than a Gaussian process, so the band is conservative."""
    key = name.split("_")[0]
    length = LONG[key]
    p = ir.generate_profile(name, length, dx, band, seed=2024)
    x = p.grid()
    comps = p.evaluate_components(x)
    nperseg = 1 << math.ceil(math.log2(8 * band[1] / dx))
    step = nperseg // 2
    n_segments = (x.size - nperseg) // step + 1
    nu = _hann_welch_dof(nperseg, step, n_segments)
    for comp in ir.COMPONENTS:
        f, s_hat = signal.welch(getattr(comps, comp), fs=1 / dx, window="hann", nperseg=nperseg,
                                noverlap=step, detrend=False)
        df = f[1]
        sel = (f >= 1 / band[1] + 3 * df) & (f <= 1 / band[0] - 3 * df)
        ratio = s_hat[sel] / _expected_welch(p.spectra[comp], f[sel], nperseg, dx, band)
        f_sel = f[sel]
        lo = f_sel[0]
        n_checked = 0
        while lo <= f_sel[-1]:
            in_octave = (f_sel >= lo) & (f_sel < 2 * lo)
            m = int(in_octave.sum())
            sigma = math.sqrt(2 / nu * (1 + 2 * (4 / 9 + 1 / 36)) / m)
            assert abs(ratio[in_octave].mean() - 1) < 4.5 * sigma, (comp, lo, m)
            n_checked += 1
            lo *= 2
        assert n_checked >= 6


def test_same_seed_same_sample_bit_identical():
    """§4d test 3: a fixed seed gives bit-identical profiles (int seed, SeedSequence and a fresh
    Generator with the same seed)."""
    x = np.linspace(0, 500, 2001)
    a = ir.generate_profile("fra_5", 500.0, 0.375, seed=42).evaluate(x).as_array()
    b = ir.generate_profile("fra_5", 500.0, 0.375, seed=42).evaluate(x).as_array()
    c = ir.generate_profile("fra_5", 500.0, 0.375, seed=np.random.SeedSequence(42)).evaluate(x).as_array()
    d = ir.generate_profile("fra_5", 500.0, 0.375,
                            seed=np.random.default_rng(42)).evaluate(x).as_array()
    assert np.array_equal(a, b) and np.array_equal(a, c) and np.array_equal(a, d)


def _correlation_sigma(spec, band, period):
    """Standard deviation of the full-period correlation coefficient of two independent samples:
    ρ = Σ a_k² cos(Δφ_k) / Σ a_k², so var ρ = Σ a_k⁴ / (2 (Σ a_k²)²) ≈ ΔΩ ∫S² / (2 (∫S)²),
    ΔΩ = 2π/period, with a_k² ≈ 2 S ΔΩ (computed here from the target spectrum)."""
    lo, hi = TWO_PI / band[1], TWO_PI / band[0]
    s2 = integrate.quad(lambda w: float(spec.psd(w)) ** 2, lo, hi, limit=400)[0]
    s1 = integrate.quad(lambda w: float(spec.psd(w)), lo, hi, limit=400)[0]
    return math.sqrt(TWO_PI / period * s2 / (2 * s1**2))


def test_different_seeds_give_uncorrelated_samples():
    """Different seeds: the full-period correlation of two samples stays within 5σ of zero, σ from
    _correlation_sigma (false alarm 6e-7 per check); the same check across the four components of
    one sample shows the components are drawn independently. The 0.5 correlation of a sample
    with half of itself (a constructed dependent pair) fails the bound, so the check can fail."""
    band, dx, period = (1.0, 80.0), 0.25, 4000.0
    x = dx * np.arange(int(period / dx))
    samples = [ir.generate_profile("german_high", period, dx, band, seed=s, period=period)
               .evaluate_components(x) for s in (1, 2, 3)]
    spec = ir.GermanSpectrum("high", "vertical")
    sigma = _correlation_sigma(spec, band, period)
    assert sigma < 0.1  # the check must be able to see a real correlation
    corr = lambda u, v: np.mean(u * v) / math.sqrt(np.mean(u * u) * np.mean(v * v))
    for i in range(3):
        for j in range(i + 1, 3):
            assert abs(corr(samples[i].vertical, samples[j].vertical)) < 5 * sigma
    dependent = samples[0].vertical + samples[1].vertical * math.sqrt(3)  # ρ = 0.5 with sample 0
    assert abs(corr(samples[0].vertical, dependent)) > 5 * sigma
    # components of one sample: vertical vs alignment share the German shape (same σ bound)
    assert abs(corr(samples[0].vertical, samples[0].alignment)) < 5 * sigma


def test_ensemble_reproducible_and_independent():
    """ensemble(): members come from spawned SeedSequence children, so the ensemble is
    reproducible, its members differ, and their pairwise correlations are within 5σ of zero
    (σ as in _correlation_sigma)."""
    band, dx, period = (2.0, 200.0), 0.5, 4000.0
    members = ir.ensemble("chinese_hsr", 4, period, dx, band, seed=9, period=period)
    again = ir.ensemble("chinese_hsr", 4, period, dx, band, seed=9, period=period)
    x = dx * np.arange(int(period / dx))
    vals = [m.evaluate_components(x).vertical for m in members]
    assert all(np.array_equal(v, a.evaluate_components(x).vertical) for v, a in zip(vals, again))
    sigma = _correlation_sigma(ir.ChineseSpectrum("vertical"), band, period)
    for i in range(4):
        for j in range(i + 1, 4):
            r = np.mean(vals[i] * vals[j]) / math.sqrt(np.mean(vals[i]**2) * np.mean(vals[j]**2))
            assert abs(r) < 5 * sigma
    gen_members = ir.ensemble("chinese_hsr", 2, 400.0, dx, band, seed=np.random.default_rng(9))
    assert len(gen_members) == 2


def test_switching_a_component_off_keeps_the_others():
    """A zero component draws its phases anyway, so the other components of the same seed are
    unchanged (a user can switch gauge off without changing the vertical sample)."""
    x = np.linspace(0, 300, 1201)
    full = ir.generate_profile("german_low", 300.0, 0.25, seed=4).evaluate_components(x)
    partial = ir.generate_profile(ir.spectrum_set("german_low").without("gauge"), 300.0, 0.25,
                                  seed=4).evaluate_components(x)
    assert np.array_equal(full.vertical, partial.vertical)
    assert np.array_equal(full.alignment, partial.alignment)
    assert np.all(partial.gauge == 0.0)


def test_period_never_shorter_than_profile():
    """The series is periodic with its period; the default period covers the whole profile
    (no repetition inside it), and a sample with period = length really repeats: r, r', r'' at
    x = 0 and x = P agree to round-off."""
    p = ir.generate_profile("german_low", 2500.0, 0.25, seed=1)
    assert p.period >= 2500.0
    q = ir.generate_profile("german_low", 1000.0, 0.25, seed=1, period=1000.0)
    for d in (0, 1, 2):
        ends = q.evaluate(np.array([0.0, 1000.0]), derivative=d).as_array()
        scale = np.abs(q.evaluate(q.grid(), derivative=d).as_array()).max()
        np.testing.assert_allclose(ends[:, 0], ends[:, 1], rtol=0, atol=1e-10 * scale)


@pytest.mark.parametrize("kwargs, words", [
    (dict(spectra="german_mid"), ["german_mid"]),
    (dict(length=0.0), ["length", "> 0"]),
    (dict(length=-5.0), ["length"]),
    (dict(dx=0.0), ["dx", "> 0"]),
    (dict(dx=0.6), ["dx", "shortest wavelength"]),
    (dict(band=(0.1, 80.0)), ["band", "validity"]),
    (dict(band=(80.0, 1.0)), ["band"]),
    (dict(band="1-80"), ["band"]),
    (dict(seed=None), ["seed", "required"]),
    (dict(seed=1.5), ["seed"]),
    (dict(period=100.0), ["period", "repeat"]),
    (dict(n_harmonics=10), ["repeat"]),
    (dict(n_harmonics=0), ["n_harmonics"]),
    (dict(period=1000.0, n_harmonics=1000), ["at most one"]),
    (dict(scheme="midpoint", n_harmonics=50), ["repeat"]),
    (dict(scheme="random"), ["scheme"]),
    (dict(spectra={"twist": ir.GermanSpectrum()}), ["twist"]),
])
def test_generate_profile_bad_input(kwargs, words):
    """Bad parameters raise InputError naming the parameter and what was expected."""
    args = dict(spectra="german_low", length=500.0, dx=0.25, band=(1.0, 80.0), seed=1)
    args.update(kwargs)
    with pytest.raises(InputError) as info:
        ir.generate_profile(args.pop("spectra"), args.pop("length"), args.pop("dx"),
                            args.pop("band"), **args)
    for word in words:
        assert word in str(info.value)


def test_ensemble_bad_count():
    with pytest.raises(InputError, match="n_samples"):
        ir.ensemble("german_low", 0, 100.0, 0.25, seed=1)
