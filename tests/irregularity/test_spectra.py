"""Spectra: published spot values and σ tables, unit conversions, bad input.

The expected numbers were computed independently of this package from the published formulas and
coefficients (German: Zhai, Vehicle-Track Coupled Dynamics, 2020; FRA: Hamid & Yang 1981, Garg &
Dukkipati 1984; Chinese: TB/T 3352-2014), σ by exact quadrature; the integrals are recomputed
here with scipy.integrate.quad on the spectrum's PSD, so a wrong formula, constant or unit fails
against the table.
"""

import math

import numpy as np
import pytest
from scipy import integrate

from trainbridge.errors import InputError
from trainbridge import irregularity as ir

TWO_PI = 2 * math.pi


def quad_sigma_mm(spec, lam_min, lam_max):
    """σ in mm over a wavelength band by adaptive quadrature of spec.psd (independent of the
    library's own integrators)."""
    points = [b for b in spec.breakpoints if TWO_PI / lam_max < b < TWO_PI / lam_min] or None
    var, _ = integrate.quad(lambda w: float(spec.psd(w)), TWO_PI / lam_max, TWO_PI / lam_min,
                            points=points, epsabs=0, epsrel=1e-12, limit=400)
    return 1e3 * math.sqrt(var)


def round_tol(value_text: str) -> float:
    """Half a unit of the last printed digit: the rounding uncertainty of a table entry."""
    decimals = len(value_text.split(".")[1]) if "." in value_text else 0
    return 0.5 * 10.0 ** (-decimals) * (1 + 1e-9)


def test_german_low_vertical_spot_values():
    """German spectra (Zhai 2020): S_v(low) = 3.8118e-5 at Ω = 0.1 rad/m and 1.6313e-7 at 1.0 rad/m
    (m²/(rad/m)); tolerance half a unit of the 5th printed digit."""
    s = ir.GermanSpectrum("low", "vertical")
    assert s.psd(0.1) == pytest.approx(3.8118e-5, abs=0.00005e-5)
    assert s.psd(1.0) == pytest.approx(1.6313e-7, abs=0.00005e-7)


# German spectra (Zhai 2020), σ computed independently by exact quadrature (mm; cross-level angle in mrad and
# height in mm).
GERMAN_SIGMA = [
    ("low", (1, 80), "2.074", "1.504", "1.1725", "1.759", "0.319"),
    ("low", (2, 120), "2.569", "1.863", "1.2069", "1.810", "0.329"),
    ("low", (2, 200), "3.258", "2.362", "1.2322", "1.848", "0.336"),
    ("high", (1, 80), "3.394", "2.556", "1.9190", "2.879", "0.445"),
    ("high", (2, 120), "4.205", "3.167", "1.9753", "2.963", "0.458"),
    ("high", (2, 200), "5.332", "4.015", "2.0167", "3.025", "0.468"),
]


@pytest.mark.parametrize("level, band, v, a, c_angle, c_height, g", GERMAN_SIGMA)
def test_german_sigma_table(level, band, v, a, c_angle, c_height, g):
    """German spectra σ over wavelength bands (computed independently by exact quadrature).
    Cross-level: the library's height-difference spectrum must give the table's height column,
    and its angle spectrum (b = 0.75 m) the angle column. Tolerance: table rounding."""
    for comp, text in (("vertical", v), ("alignment", a), ("cross_level", c_height), ("gauge", g)):
        spec = ir.GermanSpectrum(level, comp)
        assert quad_sigma_mm(spec, *band) == pytest.approx(float(text), abs=round_tol(text)), comp
        # the library's own variance() must agree with the independent quadrature to 1e-9
        assert 1e3 * spec.std(band) == pytest.approx(quad_sigma_mm(spec, *band), rel=1e-9)
    spec = ir.GermanSpectrum(level, "cross_level")
    var_angle, _ = integrate.quad(spec.cross_level_angle_psd, TWO_PI / band[1], TWO_PI / band[0],
                                  epsabs=0, epsrel=1e-12)
    assert 1e3 * math.sqrt(var_angle) == pytest.approx(float(c_angle), abs=round_tol(c_angle))


def test_german_half_band_matches_table():
    """§4a: the 0.5–80 m band gives the 1–80 m values to 3 digits."""
    spec = ir.GermanSpectrum("low", "vertical")
    assert quad_sigma_mm(spec, 0.5, 80) == pytest.approx(2.074, abs=round_tol("2.074"))


def test_german_cross_level_height_is_4b2_times_angle():
    """conventions.md: cross-level is the height difference = 2b × angle, so its PSD is (2b)² times
    the published angle PSD, b = 0.75 m (the published formula is the angle's spectrum)."""
    spec = ir.GermanSpectrum("high", "cross_level")
    omega = np.geomspace(0.05, 10, 50)
    np.testing.assert_allclose(spec.psd(omega), (2 * 0.75) ** 2 * spec.cross_level_angle_psd(omega),
                               rtol=1e-14)  # exact algebraic identity, round-off only


FRA_SIGMA = [
    (1, (1.5, 300), "37.3", "62.1", "13.2"),
    (1, (2, 120), "22.9", "38.1", "12.8"),
    (5, (1.5, 300), "15.5", "9.35", "4.40"),
    (5, (2, 120), "9.51", "5.73", "4.28"),
    (6, (1.5, 300), "6.23", "6.23", "2.75"),
    (6, (2, 120), "3.83", "3.83", "2.65"),
]


@pytest.mark.parametrize("track_class, band, v, a, c", FRA_SIGMA)
def test_fra_sigma_table(track_class, band, v, a, c):
    """FRA spectra σ (computed independently by exact quadrature, mm); cross-level as height difference.
    Tolerance: table rounding (3 significant digits)."""
    for comp, text in (("vertical", v), ("alignment", a), ("cross_level", c)):
        spec = ir.FRASpectrum(track_class, comp)
        assert quad_sigma_mm(spec, *band) == pytest.approx(float(text), abs=round_tol(text)), comp


def test_fra_closed_form_variance_vertical():
    """Closed form: ∫ k A Ω_c² / (Ω²(Ω²+Ω_c²)) dΩ = k A [−1/Ω − atan(Ω/Ω_c)/Ω_c] (partial
    fractions), class 4, 1.5–300 m; A in cm² → 1e-4 m². Tolerance 1e-10: quadrature error only."""
    k, a_v, omega_c = 0.25, 0.5376e-4, 0.8245
    lo, hi = TWO_PI / 300, TWO_PI / 1.5
    antider = lambda w: k * a_v * (-1 / w - math.atan(w / omega_c) / omega_c)
    exact = antider(hi) - antider(lo)
    spec = ir.FRASpectrum(4, "vertical")
    assert spec.variance((1.5, 300)) == pytest.approx(exact, rel=1e-10)


def test_fra_gauge_equals_cross_level():
    """S_c = S_g for the FRA spectra (Garg & Dukkipati 1984)."""
    omega = np.geomspace(0.03, 4, 30)
    for cls in range(1, 7):
        np.testing.assert_array_equal(ir.FRASpectrum(cls, "gauge").psd(omega),
                                      ir.FRASpectrum(cls, "cross_level").psd(omega))


CHINESE_SIGMA = {"vertical": "1.220", "alignment": "0.668", "cross_level": "0.524", "gauge": "0.344"}
CHINESE_SPOT = {"vertical": 0.4577, "alignment": 0.3790, "cross_level": 0.4858, "gauge": 0.3702}


@pytest.mark.parametrize("component", list(CHINESE_SIGMA))
def test_chinese_sigma_and_spot_values(component):
    """TB/T 3352-2014: σ over 2–200 m (computed independently, mm) and S(f = 0.1 1/m) in mm²/(1/m).
    The spot value goes through the library's S_f = 2π S_Ω conversion (psd_frequency).
    Tolerances: table rounding."""
    spec = ir.ChineseSpectrum(component)
    text = CHINESE_SIGMA[component]
    assert quad_sigma_mm(spec, 2, 200) == pytest.approx(float(text), abs=round_tol(text))
    spot_mm2 = 1e6 * spec.psd_frequency(0.1)
    assert spot_mm2 == pytest.approx(CHINESE_SPOT[component], abs=0.00005)


@pytest.mark.parametrize("component", list(CHINESE_SIGMA))
def test_chinese_segments_join_continuously(component):
    """§4c: the published segments join at the breakpoints with jump ratios 0.999–1.004; a wrong
    coefficient or a misplaced breakpoint breaks this. Tolerance: the 0.996–1.004 range stated."""
    spec = ir.ChineseSpectrum(component)
    for f_b in spec.frequency_breakpoints:
        below = spec.psd_frequency(f_b * (1 - 1e-9))
        above = spec.psd_frequency(f_b * (1 + 1e-9))
        assert 0.996 < above / below < 1.004


def test_integrate_matches_quad_on_cells():
    """Spectrum.integrate (Gauss–Legendre per cell, split at breakpoints) against scipy quad on
    a few cells, including one that straddles a Chinese breakpoint. Tolerance 1e-10 relative:
    both are converged quadratures of a smooth (piecewise) integrand."""
    spec = ir.ChineseSpectrum("vertical")
    b = spec.breakpoints[1]
    edges = np.array([0.04, 0.05, b - 0.003, b + 0.004, 0.5, 3.0])
    got = spec.integrate(edges)
    for i in range(len(edges) - 1):
        pts = [p for p in spec.breakpoints if edges[i] < p < edges[i + 1]] or None
        ref, _ = integrate.quad(lambda w: float(spec.psd(w)), edges[i], edges[i + 1], points=pts,
                                epsabs=0, epsrel=1e-13)
        assert got[i] == pytest.approx(ref, rel=1e-10)


def test_spectrum_factory_names():
    """The name-based factory returns the right classes and parameters."""
    assert isinstance(ir.spectrum("german_high", "gauge"), ir.GermanSpectrum)
    assert ir.spectrum("FRA_3", "alignment").track_class == 3
    assert isinstance(ir.spectrum("tbt3352", "vertical"), ir.ChineseSpectrum)
    sset = ir.spectrum_set("german_low")
    assert list(sset) == ["vertical", "cross_level", "alignment", "gauge"]
    assert sset["gauge"].component == "gauge"
    assert sset.typical_band == (1.0, 80.0)
    assert ir.spectrum_set("fra_2").typical_band == (1.5, 300.0)


@pytest.mark.parametrize("call, words", [
    (lambda: ir.spectrum("swiss_low"), ["swiss_low", "name"]),
    (lambda: ir.spectrum("fra_7"), ["track class", "7"]),
    (lambda: ir.spectrum("fra_x"), ["FRA track class"]),
    (lambda: ir.FRASpectrum(0), ["track_class", "1–6"]),
    (lambda: ir.FRASpectrum(2.0), ["track_class"]),
    (lambda: ir.GermanSpectrum("medium"), ["level", "medium"]),
    (lambda: ir.GermanSpectrum("low", "twist"), ["component", "twist"]),
    (lambda: ir.ChineseSpectrum().std((1.0, 200.0)), ["band", "2.0–200.0"]),
    (lambda: ir.GermanSpectrum().std((0.1, 80.0)), ["band", "validity"]),
    (lambda: ir.FRASpectrum(5).std((2.0, 1000.0)), ["band", "validity"]),
    (lambda: ir.GermanSpectrum().std((80.0, 1.0)), ["band", "lambda_min < lambda_max"]),
    (lambda: ir.GermanSpectrum().psd([-1.0, 1.0]), ["omega", "> 0"]),
])
def test_bad_spectrum_input(call, words):
    """Unknown spectrum, class, level or component, and bands outside the validity raise an
    InputError naming the parameter."""
    with pytest.raises(InputError) as info:
        call()
    for word in words:
        assert word in str(info.value)


def test_extrapolation_is_explicit():
    """A band outside the validity is accepted only with allow_extrapolation=True."""
    spec = ir.ChineseSpectrum("vertical")
    assert spec.std((1.0, 200.0), allow_extrapolation=True) > spec.std((2.0, 200.0))
