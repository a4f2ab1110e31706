"""Track irregularities: spectra, seeded random profiles, measured profiles.

* :mod:`~trainbridge.irregularity.spectra`: German (low/high interference), US FRA classes 1–6
  and Chinese TB/T 3352-2014 spectra, one-sided in Ω (rad/m), m²/(rad/m).
* :func:`generate_profile`, :func:`ensemble`: samples by spectral representation with an
  explicit seed.
* :func:`read_measured_profile`: measured profiles from CSV, validated, resampled and optionally
  band-passed.
* :class:`TrackProfile`: per-rail profile, slope and curvature at arbitrary positions.
* :class:`PiecewiseLinearProfile`, :class:`DippedWeld`, :class:`RailJoint`: closed-form
  geometry (ramps, steps, rounded kinks) and local defects, exact; ``sample + defect`` or
  :class:`CompositeProfile` sums profiles.
* :func:`plot_psd_check`: Welch PSD of a profile against its target spectrum.

Conventions: ``docs/conventions.md``, section "Track irregularities".
"""

from trainbridge.irregularity.local_defects import (
    DEFECT_KINDS,
    RAILS,
    CompositeProfile,
    DeterministicProfile,
    DippedWeld,
    LocalDefect,
    PiecewiseLinearProfile,
    RailJoint,
)
from trainbridge.irregularity.measured import EXAMPLE_PROFILE_CSV, bandpass, read_measured_profile
from trainbridge.irregularity.plot import plot_psd_check, welch_psd
from trainbridge.irregularity.profile import (
    RAIL_CHANNELS,
    ComponentValues,
    HarmonicProfile,
    Harmonics,
    RailValues,
    SampledProfile,
    TaperedProfile,
    TrackProfile,
    components_from_rails,
    rails_from_components,
)
from trainbridge.irregularity.spectra import (
    COMPONENTS,
    NAMED_BANDS,
    SPECTRUM_NAMES,
    ChineseSpectrum,
    FRASpectrum,
    GermanSpectrum,
    Spectrum,
    SpectrumSet,
    ZeroSpectrum,
    resolve_band,
    spectrum,
    spectrum_set,
)
from trainbridge.irregularity.synthesis import ensemble, generate_profile

__all__ = [
    "COMPONENTS",
    "DEFECT_KINDS",
    "RAILS",
    "CompositeProfile",
    "DeterministicProfile",
    "DippedWeld",
    "LocalDefect",
    "PiecewiseLinearProfile",
    "RailJoint",
    "EXAMPLE_PROFILE_CSV",
    "NAMED_BANDS",
    "RAIL_CHANNELS",
    "SPECTRUM_NAMES",
    "ChineseSpectrum",
    "ComponentValues",
    "FRASpectrum",
    "GermanSpectrum",
    "HarmonicProfile",
    "Harmonics",
    "RailValues",
    "SampledProfile",
    "Spectrum",
    "SpectrumSet",
    "TaperedProfile",
    "TrackProfile",
    "ZeroSpectrum",
    "bandpass",
    "components_from_rails",
    "ensemble",
    "generate_profile",
    "plot_psd_check",
    "rails_from_components",
    "read_measured_profile",
    "resolve_band",
    "spectrum",
    "spectrum_set",
    "welch_psd",
]
