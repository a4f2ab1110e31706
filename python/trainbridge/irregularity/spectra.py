"""Power spectral densities of track irregularities.

Convention (used everywhere in :mod:`trainbridge.irregularity`, see ``docs/conventions.md``,
section "Track irregularities"): every spectrum is **one-sided** in the spatial circular frequency
``Omega`` (rad/m) and returned in m²/(rad/m), so that the variance of the irregularity over a
wavelength band ``[lambda_min, lambda_max]`` is ``∫ S(Omega) dOmega`` from ``2π/lambda_max`` to
``2π/lambda_min``. A spectrum given per spatial frequency ``f`` (1/m) converts as
``S_f(f) = 2π S_Omega(2π f)``.

The four components are

* ``"vertical"``: vertical profile ``(z_left + z_right)/2``;
* ``"cross_level"``: height difference ``z_left − z_right`` in m (not the angle);
* ``"alignment"``: ``(y_left + y_right)/2``;
* ``"gauge"``: ``y_left − y_right``.

Spectra in the literature that are defined for the cross-level *angle* (German spectra) are
converted to the height difference here; the angle spectrum stays available as
:meth:`GermanSpectrum.cross_level_angle_psd`.

Available spectrum sets (names for :func:`spectrum` and :func:`spectrum_set`):

* ``"german_low"``, ``"german_high"``: German high-speed spectra, low/high interference;
* ``"fra_1"`` … ``"fra_6"``: US FRA track classes 1–6;
* ``"chinese_hsr"`` (alias ``"tbt3352"``): Chinese ballastless high-speed track, TB/T 3352-2014.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterator, Mapping

import numpy as np

from trainbridge.errors import InputError

COMPONENTS: tuple[str, ...] = ("vertical", "cross_level", "alignment", "gauge")
"""Irregularity components in their canonical order."""

_TWO_PI = 2.0 * math.pi

# Gauss–Legendre nodes for the bin integrals that set the harmonic amplitudes. The spectra are
# smooth (rational or power laws) on every sub-interval between breakpoints, and a bin never spans
# more than a factor ~3 in Omega, so 16 nodes integrate them to round-off.
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(16)


def _check_component(component: str) -> str:
    if component not in COMPONENTS:
        raise InputError(
            f"unknown irregularity component {component!r} (parameter 'component'); "
            f"expected one of {', '.join(COMPONENTS)}"
        )
    return component


NAMED_BANDS: dict[str, tuple[float, float]] = {
    "D1": (3.0, 25.0),
    "D2": (25.0, 70.0),
    "D3": (70.0, 150.0),
}
"""Wavelength bands (m) of EN 13848-1 track-geometry evaluation, D1 3–25 m, D2 25–70 m,
D3 70–150 m (as cited in Appl. Sci. 12 (2022) 2529; the standard's text was not checked here).
Usable wherever a ``band`` is accepted."""


def resolve_band(band, name: str = "band") -> tuple[float, float]:
    """A wavelength band ``(lambda_min, lambda_max)`` in m, or a name of :data:`NAMED_BANDS`.

    Returns the validated pair of floats; raises :class:`InputError` (naming ``name``) unless
    ``0 < lambda_min < lambda_max < inf``.
    """
    if isinstance(band, str):
        if band not in NAMED_BANDS:
            raise InputError(
                f"unknown wavelength band {band!r} (parameter {name!r}); expected a pair "
                f"(lambda_min, lambda_max) in m or one of {', '.join(NAMED_BANDS)}", key=name
            )
        return NAMED_BANDS[band]
    try:
        lam_min, lam_max = (float(v) for v in band)
    except (TypeError, ValueError):
        raise InputError(
            f"parameter {name!r} must be a pair (lambda_min, lambda_max) of wavelengths in m, got {band!r}",
            key=name) from None
    if not (math.isfinite(lam_min) and math.isfinite(lam_max)) or lam_min <= 0.0 or lam_max <= lam_min:
        raise InputError(
            f"parameter {name!r} = ({lam_min}, {lam_max}) m: expected finite wavelengths with "
            f"0 < lambda_min < lambda_max", key=name
        )
    return lam_min, lam_max


def wavelength_band_to_omega(band, name: str = "band") -> tuple[float, float]:
    """Convert a wavelength band (see :func:`resolve_band`) to ``(Omega_l, Omega_u)`` in rad/m."""
    lam_min, lam_max = resolve_band(band, name)
    return _TWO_PI / lam_max, _TWO_PI / lam_min


class Spectrum:
    """One-sided PSD ``S(Omega)`` of one irregularity component, in m²/(rad/m).

    Subclasses set ``name`` (the spectrum-set name), ``component``, ``validity`` (the wavelength
    range in m for which the model is published, ``(lambda_min, lambda_max)``), ``source`` and
    ``breakpoints`` (Omega values where the formula changes, for accurate integration), and
    implement :meth:`_psd`.
    """

    name: str = ""
    component: str = ""
    validity: tuple[float, float] = (0.0, math.inf)
    typical_band: tuple[float, float] = (1.0, 80.0)
    source: str = ""
    breakpoints: tuple[float, ...] = ()

    # -- evaluation -----------------------------------------------------------------------------
    def _psd(self, omega: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def psd(self, omega) -> np.ndarray:
        """One-sided PSD at the circular spatial frequencies ``omega`` (rad/m, > 0), m²/(rad/m)."""
        omega = np.asarray(omega, dtype=float)
        if np.any(~np.isfinite(omega)) or np.any(omega <= 0.0):
            raise InputError(f"{self!r}: parameter 'omega' must be finite and > 0 rad/m")
        return self._psd(omega)

    def psd_frequency(self, frequency) -> np.ndarray:
        """One-sided PSD per spatial frequency ``frequency`` (1/m), in m²/(1/m): ``2π S(2π f)``."""
        return _TWO_PI * self.psd(_TWO_PI * np.asarray(frequency, dtype=float))

    __call__ = psd

    # -- bands ----------------------------------------------------------------------------------
    def check_band(self, band: tuple[float, float], allow_extrapolation: bool = False) -> tuple[float, float]:
        """Validate a wavelength band (m) against :attr:`validity`; return ``(Omega_l, Omega_u)``.

        A band reaching outside the published validity raises :class:`InputError` unless
        ``allow_extrapolation`` is true.
        """
        band = resolve_band(band)
        omega_l, omega_u = wavelength_band_to_omega(band)
        lam_lo, lam_hi = self.validity
        # Relative slack of 1e-9 so that a band given exactly at the validity limits (possibly
        # after a unit conversion) is accepted.
        inside = band[0] >= lam_lo * (1 - 1e-9) and band[1] <= lam_hi * (1 + 1e-9)
        if not inside and not allow_extrapolation:
            raise InputError(
                f"parameter 'band' = ({band[0]}, {band[1]}) m is outside the validity of the "
                f"{self.name} {self.component} spectrum, wavelengths {lam_lo}–{lam_hi} m "
                f"(pass allow_extrapolation=True to use the formula outside it)", key="band"
            )
        return omega_l, omega_u

    def integrate(self, omega_edges) -> np.ndarray:
        """Exact integrals of ``S`` over consecutive intervals ``[omega_edges[i], omega_edges[i+1]]``.

        Vectorised Gauss–Legendre quadrature on every interval after splitting it at the
        spectrum's breakpoints; used for the harmonic amplitudes of the synthesis.
        """
        edges = np.asarray(omega_edges, dtype=float)
        if edges.ndim != 1 or edges.size < 2 or np.any(np.diff(edges) <= 0) or edges[0] <= 0:
            raise InputError("parameter 'omega_edges' must be increasing and positive (rad/m)")
        inner = [b for b in self.breakpoints if edges[0] < b < edges[-1]]
        refined = np.union1d(edges, inner)
        lo, hi = refined[:-1], refined[1:]
        half = 0.5 * (hi - lo)
        mid = 0.5 * (hi + lo)
        nodes = mid[:, None] + half[:, None] * _GL_NODES[None, :]
        sub = half * (self._psd(nodes) @ _GL_WEIGHTS)
        start = np.searchsorted(refined, edges[:-1])
        return np.add.reduceat(sub, start)

    def variance(self, band: tuple[float, float], allow_extrapolation: bool = False) -> float:
        """Variance ``∫ S dOmega`` over a wavelength band (m), by adaptive quadrature (m²)."""
        omega_l, omega_u = self.check_band(band, allow_extrapolation)
        points = [b for b in self.breakpoints if omega_l < b < omega_u] or None
        from scipy import integrate  # here, not at import: scipy.integrate costs start-up

        value, _ = integrate.quad(
            lambda w: float(self._psd(np.asarray(w))), omega_l, omega_u,
            points=points, epsabs=0.0, epsrel=1e-11, limit=500,
        )
        return value

    def std(self, band: tuple[float, float], allow_extrapolation: bool = False) -> float:
        """Standard deviation over a wavelength band (m)."""
        return math.sqrt(self.variance(band, allow_extrapolation))

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name} {self.component}>"


class ZeroSpectrum(Spectrum):
    """A component without irregularity (S = 0), e.g. to switch a channel off."""

    source = "no irregularity"
    validity = (0.0, math.inf)

    def __init__(self, component: str):
        self.component = _check_component(component)
        self.name = "zero"

    def _psd(self, omega):
        return np.zeros_like(np.asarray(omega, dtype=float))


# ---------------------------------------------------------------------------------------------
# German high-speed spectra
# ---------------------------------------------------------------------------------------------
_GERMAN_LEVELS = {
    # A_v, A_a, A_g in m²·rad/m
    "low": (4.032e-7, 2.119e-7, 5.32e-8),
    "high": (1.080e-6, 6.125e-7, 1.032e-7),
}


class GermanSpectrum(Spectrum):
    """German high-speed track spectra, "low interference" (good track) or "high interference".

    With Ω in rad/m and S one-sided in m²/(rad/m)::

        vertical     S_v = A_v Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²))
        alignment    S_a = A_a Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²))
        cross-level  S_c,angle = (A_v / b²) Ω_c² Ω² / ((Ω² + Ω_r²)(Ω² + Ω_c²)(Ω² + Ω_s²))  [rad²/(rad/m)]
        gauge        S_g = A_g Ω_c² Ω² / ((Ω² + Ω_r²)(Ω² + Ω_c²)(Ω² + Ω_s²))

    Ω_c = 0.8246, Ω_r = 0.0206, Ω_s = 0.438 rad/m, b = 0.75 m; low: A_v = 4.032e-7,
    A_a = 2.119e-7, A_g = 5.32e-8; high: A_v = 1.080e-6, A_a = 6.125e-7, A_g = 1.032e-7 (m²·rad/m).

    The published cross-level formula is the spectrum of the cross-level *angle*; this class returns
    the spectrum of the height difference ``z_left − z_right``, ``(2b)² S_c,angle =
    4 A_v Ω_c² Ω² / (...)`` (b cancels). The angle for a track with half-distance ``b0`` between the
    contact points is the height difference divided by ``2 b0``.

    Source: W. Zhai, *Vehicle–Track Coupled Dynamics*, Science Press/Springer 2020, and the
    Xia/Zhang papers (e.g. Zhang & Xia, "Dynamic analysis of coupled train–bridge system based on
    inter-system iteration method", Comput. Struct. 114–115, 2013), whose values are those above.
    Validity: the rational model is used in the literature for wavelengths from about 0.5–1 m up
    to 80–200 m; this class accepts bands within 0.5–200 m. Typical band 1–80 m.
    """

    OMEGA_C = 0.8246
    OMEGA_R = 0.0206
    OMEGA_S = 0.438
    B = 0.75
    validity = (0.5, 200.0)
    typical_band = (1.0, 80.0)
    source = "Zhai, Vehicle-Track Coupled Dynamics (2020); German high-speed spectra"

    def __init__(self, level: str = "low", component: str = "vertical"):
        if level not in _GERMAN_LEVELS:
            raise InputError(
                f"unknown German spectrum level {level!r} (parameter 'level'); expected 'low' or 'high'"
            )
        self.level = level
        self.component = _check_component(component)
        self.name = f"german_{level}"
        self.A_v, self.A_a, self.A_g = _GERMAN_LEVELS[level]

    def _psd(self, omega):
        w2 = omega * omega
        base = self.OMEGA_C**2 / ((w2 + self.OMEGA_R**2) * (w2 + self.OMEGA_C**2))
        if self.component == "vertical":
            return self.A_v * base
        if self.component == "alignment":
            return self.A_a * base
        shape = base * w2 / (w2 + self.OMEGA_S**2)
        if self.component == "cross_level":
            return 4.0 * self.A_v * shape  # (2b)² · A_v/b² : height difference, b cancels
        return self.A_g * shape

    def cross_level_angle_psd(self, omega) -> np.ndarray:
        """The published cross-level angle spectrum (A_v/b²)… in rad²/(rad/m), b = 0.75 m."""
        omega = np.asarray(omega, dtype=float)
        w2 = omega * omega
        return (self.A_v / self.B**2) * self.OMEGA_C**2 * w2 / (
            (w2 + self.OMEGA_R**2) * (w2 + self.OMEGA_C**2) * (w2 + self.OMEGA_S**2)
        )


# ---------------------------------------------------------------------------------------------
# US FRA spectra
# ---------------------------------------------------------------------------------------------
_FRA_CLASSES = {
    # A_v, A_a [cm²·rad/m], Omega_s [rad/m]; Omega_c = 0.8245 rad/m for all classes
    1: (1.2107, 3.3634, 0.6046),
    2: (1.0181, 1.2107, 0.9308),
    3: (0.6816, 0.4128, 0.8520),
    4: (0.5376, 0.3027, 1.1312),
    5: (0.2095, 0.0762, 0.8209),
    6: (0.0339, 0.0339, 0.4380),
}


class FRASpectrum(Spectrum):
    """US FRA track spectra for track classes 1 (poorest) to 6 (best).

    With k = 0.25, A in cm²·rad/m and S in cm²/(rad/m) (converted here to m² by 1e-4)::

        vertical     S_v = k A_v Ω_c² / (Ω² (Ω² + Ω_c²))
        alignment    S_a = k A_a Ω_c² / (Ω² (Ω² + Ω_c²))
        cross-level  S_c = 4 k A_v Ω_c² / ((Ω² + Ω_c²)(Ω² + Ω_s²))   (height difference)
        gauge        S_g = S_c

    Ω_c = 0.8245 rad/m; A_v, A_a, Ω_s per class as in the table ``_FRA_CLASSES`` above.
    Sources: A_v and Ω_c as in several open codes and the STEM documentation citing Lei & Noda
    2002; A_a and Ω_s from Hamid & Yang 1981 and Garg & Dukkipati 1984, not confirmed against a
    second source. The gauge
    spectrum reuses the cross-level formula as in Garg & Dukkipati; treat it as unconfirmed.
    Validity: wavelengths 1.5–304.8 m (about 5–1000 ft). Typical band 1.5–300 m.
    """

    K = 0.25
    OMEGA_C = 0.8245
    validity = (1.5, 304.8)
    typical_band = (1.5, 300.0)
    source = "US FRA classes (Hamid & Yang 1981; Garg & Dukkipati 1984; Lei & Noda 2002)"

    def __init__(self, track_class: int = 5, component: str = "vertical"):
        if isinstance(track_class, bool) or not isinstance(track_class, (int, np.integer)) \
                or int(track_class) not in _FRA_CLASSES:
            raise InputError(
                f"unknown FRA track class {track_class!r} (parameter 'track_class'); "
                f"expected an integer 1–6"
            )
        self.track_class = int(track_class)
        self.component = _check_component(component)
        self.name = f"fra_{self.track_class}"
        self.A_v, self.A_a, self.omega_s = _FRA_CLASSES[self.track_class]

    def _psd(self, omega):
        w2 = omega * omega
        cm2_to_m2 = 1e-4
        if self.component == "vertical":
            return cm2_to_m2 * self.K * self.A_v * self.OMEGA_C**2 / (w2 * (w2 + self.OMEGA_C**2))
        if self.component == "alignment":
            return cm2_to_m2 * self.K * self.A_a * self.OMEGA_C**2 / (w2 * (w2 + self.OMEGA_C**2))
        return cm2_to_m2 * 4.0 * self.K * self.A_v * self.OMEGA_C**2 / (
            (w2 + self.OMEGA_C**2) * (w2 + self.omega_s**2)
        )


# ---------------------------------------------------------------------------------------------
# Chinese TB/T 3352-2014
# ---------------------------------------------------------------------------------------------
_CHINESE = {
    # breakpoints f [1/m], segments (A, n) from low to high f; S(f) = A / f**n in mm²/(1/m)
    "vertical": ((0.0187, 0.0474, 0.1533),
                 ((1.0544e-5, 3.3891), (3.5588e-3, 1.9271), (1.9784e-2, 1.3643), (3.9488e-4, 3.4516))),
    "alignment": ((0.0450, 0.1234),
                  ((3.9513e-3, 1.8670), (1.1047e-2, 1.5354), (7.5633e-4, 2.8171))),
    "cross_level": ((0.0258, 0.1163),
                    ((3.6148e-3, 1.7278), (4.3685e-2, 1.0461), (4.5867e-3, 2.0939))),
    "gauge": ((0.1090, 0.2938),
              ((5.4978e-2, 0.8282), (5.0701e-3, 1.9037), (1.8778e-4, 4.5948))),
}


class ChineseSpectrum(Spectrum):
    """Chinese high-speed ballastless-track spectrum, TB/T 3352-2014.

    Piecewise power law in the spatial frequency f (1/m)::

        S(f) = A / f**n   [mm²/(1/m)],   valid for f = 0.005–0.5 1/m (wavelengths 2–200 m),

    with the breakpoints and (A, n) per segment of the table ``_CHINESE`` above. Converted here to
    ``S(Ω) = 1e-6 · S(Ω/2π) / 2π`` in m²/(rad/m). The cross-level spectrum is that of the height
    difference between the rails (mm in the standard).

    Source: TB/T 3352-2014; the coefficients agree between three open implementations and the
    segments join continuously at the breakpoints, but they were not
    checked against the text of the standard itself, which was not available here; the statement
    that cross-level is a height (not an angle) spectrum follows those implementations.
    Validity: wavelengths 2–200 m, which is also the typical band.
    """

    validity = (2.0, 200.0)
    typical_band = (2.0, 200.0)
    source = "TB/T 3352-2014 (Chinese ballastless high-speed track spectrum)"

    def __init__(self, component: str = "vertical"):
        self.component = _check_component(component)
        self.name = "chinese_hsr"
        f_breaks, segments = _CHINESE[self.component]
        self.frequency_breakpoints = np.asarray(f_breaks)
        self.coefficients = np.asarray([s[0] for s in segments])
        self.exponents = np.asarray([s[1] for s in segments])
        self.breakpoints = tuple(_TWO_PI * self.frequency_breakpoints)

    def _psd(self, omega):
        f = omega / _TWO_PI
        seg = np.searchsorted(self.frequency_breakpoints, f, side="right")
        s_f_mm2 = self.coefficients[seg] * f ** (-self.exponents[seg])
        return s_f_mm2 * 1e-6 / _TWO_PI


# ---------------------------------------------------------------------------------------------
# spectrum sets and factories
# ---------------------------------------------------------------------------------------------
_ALIASES = {"tbt3352": "chinese_hsr", "tb/t3352": "chinese_hsr", "chinese": "chinese_hsr"}

SPECTRUM_NAMES: tuple[str, ...] = (
    "german_low", "german_high", "fra_1", "fra_2", "fra_3", "fra_4", "fra_5", "fra_6", "chinese_hsr",
)


def spectrum(name: str, component: str = "vertical") -> Spectrum:
    """The spectrum ``name`` (see :data:`SPECTRUM_NAMES`) of one component.

    >>> spectrum("german_low", "vertical").psd(0.1)   # m²/(rad/m)
    """
    if not isinstance(name, str):
        raise InputError(f"parameter 'name' must be a spectrum name string, got {name!r}")
    key = _ALIASES.get(name.lower(), name.lower())
    _check_component(component)
    if key in ("german_low", "german_high"):
        return GermanSpectrum(key.split("_")[1], component)
    if key.startswith("fra_"):
        digits = key[4:]
        if not digits.isdigit():
            raise InputError(f"unknown FRA track class in spectrum name {name!r}; expected fra_1 … fra_6")
        return FRASpectrum(int(digits), component)
    if key == "chinese_hsr":
        return ChineseSpectrum(component)
    raise InputError(
        f"unknown spectrum {name!r} (parameter 'name'); expected one of {', '.join(SPECTRUM_NAMES)}"
        f" or the alias 'tbt3352'"
    )


@dataclass(frozen=True)
class SpectrumSet(Mapping):
    """The four component spectra of one track, as a read-only mapping component → Spectrum.

    The components are treated as mutually independent random processes (the usual assumption
    behind all the published spectra here).
    """

    vertical: Spectrum
    cross_level: Spectrum
    alignment: Spectrum
    gauge: Spectrum
    name: str = ""

    def __post_init__(self):
        for comp in COMPONENTS:
            spec = getattr(self, comp)
            if not isinstance(spec, Spectrum):
                raise InputError(f"SpectrumSet: {comp!r} must be a Spectrum, got {spec!r}")
            if spec.component != comp:
                raise InputError(
                    f"SpectrumSet: the {comp!r} entry is a {spec.component!r} spectrum ({spec!r})"
                )

    def __getitem__(self, component: str) -> Spectrum:
        _check_component(component)
        return getattr(self, component)

    def __iter__(self) -> Iterator[str]:
        return iter(COMPONENTS)

    def __len__(self) -> int:
        return len(COMPONENTS)

    @property
    def validity(self) -> tuple[float, float]:
        """Wavelength range (m) in which every non-zero component spectrum is valid."""
        specs = [s for s in self.values() if not isinstance(s, ZeroSpectrum)]
        if not specs:
            return (0.0, math.inf)
        return (max(s.validity[0] for s in specs), min(s.validity[1] for s in specs))

    @property
    def typical_band(self) -> tuple[float, float]:
        """The band commonly used with these spectra (m), clipped to :attr:`validity`."""
        specs = [s for s in self.values() if not isinstance(s, ZeroSpectrum)] or [self.vertical]
        lo = max(s.typical_band[0] for s in specs)
        hi = min(s.typical_band[1] for s in specs)
        return (lo, hi)

    def without(self, *components: str) -> "SpectrumSet":
        """A copy with the given components switched off (zero spectrum)."""
        values = dict(self.items())
        for comp in components:
            values[_check_component(comp)] = ZeroSpectrum(comp)
        return SpectrumSet(**values, name=self.name)


def spectrum_set(name: str) -> SpectrumSet:
    """All four component spectra of the spectrum set ``name`` (see :data:`SPECTRUM_NAMES`)."""
    specs = {comp: spectrum(name, comp) for comp in COMPONENTS}
    return SpectrumSet(**specs, name=specs["vertical"].name)


def as_spectrum_set(spectra) -> SpectrumSet:
    """Accept a :class:`SpectrumSet`, a name, or a mapping component → Spectrum (missing = zero)."""
    if isinstance(spectra, SpectrumSet):
        return spectra
    if isinstance(spectra, str):
        return spectrum_set(spectra)
    if isinstance(spectra, Mapping):
        unknown = set(spectra) - set(COMPONENTS)
        if unknown:
            raise InputError(
                f"parameter 'spectra' has unknown component(s) {sorted(unknown)}; "
                f"expected keys among {', '.join(COMPONENTS)}"
            )
        values = {c: spectra.get(c) or ZeroSpectrum(c) for c in COMPONENTS}
        names = {s.name for s in values.values() if not isinstance(s, ZeroSpectrum)}
        return SpectrumSet(**values, name="+".join(sorted(names)))
    raise InputError(
        f"parameter 'spectra' must be a SpectrumSet, a spectrum name or a mapping component → "
        f"Spectrum, got {type(spectra).__name__}"
    )
