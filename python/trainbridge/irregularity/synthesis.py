"""Random track profiles drawn from irregularity spectra (spectral representation).

Each component is the trigonometric series (Shinozuka & Deodatis 1991)::

    r(x) = Σ_k a_k cos(Ω_k x + φ_k),   a_k = sqrt(2 ∫_{cell k} S(Ω) dΩ),

with one-sided ``S`` in m²/(rad/m), independent phases ``φ_k`` uniform on [0, 2π), and harmonics
on the lattice ``Ω_k = k ΔΩ`` (``ΔΩ = 2π / period``) inside the band ``[2π/λ_max, 2π/λ_min]``.
Cell k reaches from midpoint to midpoint between neighbouring harmonics and the outer cells end
exactly at the band edges, so the amplitudes carry the *exact* band integral of ``S``:

* every sample has mean square ``Σ a_k²/2 = ∫_band S dΩ`` over one period (no midpoint-rule error,
  which is ~1 % for N ≈ 1000 with the textbook ``a_k = sqrt(2 S(Ω_k) ΔΩ)``);
* the sample is exactly periodic with ``period`` ≥ the requested length, so it never repeats
  inside the profile; no content lies outside the band.

The textbook variant (``scheme="midpoint"``: ``Ω_k = Ω_l + (k − ½)ΔΩ``, ``a_k = sqrt(2 S(Ω_k) ΔΩ)``)
is available to reproduce published practice.

The four components are drawn independently, in the fixed order vertical, cross_level,
alignment, gauge; switching a component off (zero spectrum) does not change the others.
"""

from __future__ import annotations

import math

import numpy as np

from trainbridge.errors import InputError
from trainbridge.irregularity.profile import Harmonics, HarmonicProfile, check_positive
from trainbridge.irregularity.spectra import (
    COMPONENTS,
    ZeroSpectrum,
    as_spectrum_set,
    resolve_band,
)

DEFAULT_MIN_HARMONICS = 1024
"""Fewest harmonics used when neither ``period`` nor ``n_harmonics`` is given (literature: 1000–2048)."""


def _as_generator(seed) -> np.random.Generator:
    if seed is None:
        raise InputError(
            "parameter 'seed' is required (an int, a numpy SeedSequence or a numpy Generator) so "
            "that every sample can be reproduced"
        )
    if isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, (bool, float)) or not isinstance(seed, (int, np.integer, np.random.SeedSequence)):
        raise InputError(
            f"parameter 'seed' must be an int, a numpy SeedSequence or a numpy Generator, got {seed!r}"
        )
    return np.random.default_rng(seed)


def harmonic_lattice(band_omega: tuple[float, float], period: float) -> tuple[np.ndarray, np.ndarray]:
    """Harmonics ``Ω_k = k 2π/period`` inside ``[Ω_l, Ω_u]`` and their cell edges (rad/m).

    Returns ``(omega, edges)`` with ``len(edges) = len(omega) + 1``, ``edges[0] = Ω_l``,
    ``edges[-1] = Ω_u`` and the inner edges at the midpoints between harmonics.
    """
    omega_l, omega_u = band_omega
    d_omega = 2.0 * math.pi / period
    k_first = math.ceil(omega_l / d_omega * (1 - 1e-12))
    k_last = math.floor(omega_u / d_omega * (1 + 1e-12))
    if k_last < k_first:
        raise InputError(
            f"no harmonic of period {period:.6g} m falls inside the band; increase 'period' or "
            f"'length', or widen 'band'"
        )
    k = np.arange(k_first, k_last + 1)
    omega = k * d_omega
    edges = np.concatenate(([omega_l], 0.5 * (omega[:-1] + omega[1:]), [omega_u]))
    return omega, edges


def generate_profile(spectra, length: float, dx: float, band=None, *, seed,
                     x_start: float = 0.0, period: float | None = None,
                     n_harmonics: int | None = None, scheme: str = "cells",
                     allow_extrapolation: bool = False) -> HarmonicProfile:
    """Draw one random track profile of ``length`` m from the spectra.

    Parameters
    ----------
    spectra:
        A :class:`~trainbridge.irregularity.SpectrumSet`, a set name (``"german_low"``, ``"fra_5"``,
        ``"chinese_hsr"`` …) or a mapping component → Spectrum (missing components are zero).
    length:
        Extent of the profile (m): approach + bridge + train length + run-out. Positions
        ``x_start … x_start + length`` can then be evaluated.
    dx:
        Spacing of the analysis grid (m) used by :meth:`~TrackProfile.sample`; must resolve the
        shortest wavelength, ``dx < λ_min / 2``.
    band:
        Wavelength band ``(λ_min, λ_max)`` in m; default the spectra's typical band
        (German 1–80 m, FRA 1.5–300 m, Chinese 2–200 m). It must lie inside the validity of every
        spectrum unless ``allow_extrapolation`` is true.
    seed:
        int, :class:`numpy.random.SeedSequence` or :class:`numpy.random.Generator` (required).
    period, n_harmonics:
        At most one. ``period`` (m, ≥ length) sets the harmonic spacing ``ΔΩ = 2π/period``;
        ``n_harmonics`` sets ``period = 2π n / (Ω_u − Ω_l)``. Default: the largest of the length,
        ``2 λ_max`` and the period giving 1024 harmonics.
    scheme:
        ``"cells"`` (default): harmonics on the lattice ``k 2π/period`` with exact cell integrals
        (module docstring). ``"midpoint"``: the textbook scheme of Shinozuka & Deodatis as used by
        Xia/Zhang and Zhai, ``Ω_k = Ω_l + (k − ½) ΔΩ``, ``ΔΩ = (Ω_u − Ω_l)/N``,
        ``a_k = sqrt(2 S(Ω_k) ΔΩ)``, to reproduce published practice; its variance is the
        midpoint sum (≈ 1 % off the band integral for N ≈ 1000) and its quasi-period
        ``2π/ΔΩ`` must cover the length.
    """
    spectrum_set = as_spectrum_set(spectra)
    length = check_positive(length, "length")
    dx = check_positive(dx, "dx")
    try:
        x_start = float(x_start)
    except (TypeError, ValueError):
        raise InputError(f"parameter 'x_start' must be a number in m, got {x_start!r}") from None
    if not math.isfinite(x_start):
        raise InputError(f"parameter 'x_start' must be finite, got {x_start}")
    if band is None:
        band = spectrum_set.typical_band
    band = resolve_band(band)
    omega_band = None
    for comp in COMPONENTS:
        omega_band = spectrum_set[comp].check_band(band, allow_extrapolation)
    lam_min, lam_max = band
    omega_l, omega_u = omega_band
    if not dx < 0.5 * lam_min:
        raise InputError(
            f"parameter 'dx' = {dx} m does not resolve the shortest wavelength {lam_min} m of "
            f"the band; expected dx < {0.5 * lam_min} m (λ_min/2; λ_min/8 or finer is advisable)", key="dx"
        )
    if period is not None and n_harmonics is not None:
        raise InputError("give at most one of the parameters 'period' and 'n_harmonics'")
    if n_harmonics is not None:
        if isinstance(n_harmonics, bool) or not isinstance(n_harmonics, (int, np.integer)) or n_harmonics < 1:
            raise InputError(f"parameter 'n_harmonics' must be a positive integer, got {n_harmonics!r}")
        period = 2.0 * math.pi * int(n_harmonics) / (omega_u - omega_l)
    if scheme not in ("cells", "midpoint"):
        raise InputError(f"parameter 'scheme' must be 'cells' or 'midpoint', got {scheme!r}")
    if period is None:
        period = max(length, 2.0 * lam_max,
                     2.0 * math.pi * DEFAULT_MIN_HARMONICS / (omega_u - omega_l))
    else:
        period = check_positive(period, "period")
    if scheme == "midpoint":
        n = int(n_harmonics) if n_harmonics is not None else \
            math.ceil(period * (omega_u - omega_l) / (2.0 * math.pi) * (1 - 1e-12))
        d_omega = (omega_u - omega_l) / n
        omega = omega_l + (np.arange(1, n + 1) - 0.5) * d_omega
        period = 2.0 * math.pi / d_omega
    if period < length * (1 - 1e-12):
        raise InputError(
            f"the series would repeat within the profile: its period {period:.6g} m (parameter "
            f"'period' or 'n_harmonics') is shorter than 'length' = {length:.6g} m"
        )
    if scheme == "cells":
        omega, edges = harmonic_lattice(omega_band, period)
    rng = _as_generator(seed)
    harmonics = {}
    for comp in COMPONENTS:
        # Draw the phases of every component, even a zero one, so that the others do not change
        # when a component is switched off.
        phase = rng.uniform(0.0, 2.0 * math.pi, size=omega.size)
        spec = spectrum_set[comp]
        if isinstance(spec, ZeroSpectrum):
            continue
        if scheme == "cells":
            cell_variance = spec.integrate(edges)
        else:
            cell_variance = spec.psd(omega) * d_omega
        harmonics[comp] = Harmonics(omega.copy(), np.sqrt(2.0 * cell_variance), phase)
    return HarmonicProfile(
        harmonics, x_start=x_start, x_end=x_start + length, dx=dx, band=band,
        spectra=spectrum_set, period=period,
        source=f"{spectrum_set.name} sample, band {band[0]:g}–{band[1]:g} m, "
               f"{omega.size} harmonics ({scheme}), period {period:.6g} m",
    )


def ensemble(spectra, n_samples: int, length: float, dx: float, band=None, *, seed,
             **kwargs) -> list[HarmonicProfile]:
    """``n_samples`` statistically independent profiles for Monte-Carlo work.

    Sample i uses the i-th child of ``numpy.random.SeedSequence(seed)`` (or of the Generator passed
    as ``seed``), so the ensemble is reproducible and the samples are independent streams; other
    keyword arguments are those of :func:`generate_profile`.
    """
    if isinstance(n_samples, bool) or not isinstance(n_samples, (int, np.integer)) or n_samples < 1:
        raise InputError(f"parameter 'n_samples' must be a positive integer, got {n_samples!r}")
    if seed is None:
        _as_generator(None)
    if isinstance(seed, np.random.Generator):
        children = seed.spawn(int(n_samples))
    else:
        if isinstance(seed, (bool, float)) or not isinstance(seed, (int, np.integer, np.random.SeedSequence)):
            _as_generator(seed)
        seq = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(int(seed))
        children = seq.spawn(int(n_samples))
    return [generate_profile(spectra, length, dx, band, seed=child, **kwargs) for child in children]
