"""Safety, comfort and bridge-deck indices, code checks and speed-sweep envelopes.

One function per index, each citing its standard: running safety (:mod:`.safety`: derailment
factor Q/P = Y/Q, wheel unloading ΔP/P̄, wheelset lateral force against Prud'homme, contact loss),
ride comfort (:mod:`.comfort`: car-body accelerations, Sperling Wz, ISO 2631-1 / EN 12299
weightings, EN 12299 N_MV), the bridge deck (:mod:`.deck`: EN 1990 A2 deck acceleration,
deflection, twist, dynamic amplification, resonance speeds); code checks by threshold set
(:mod:`.checks`: ``check_result``); peaks and sweep envelopes (:mod:`.sweep`). Every index is
defined once, in the registry (:mod:`.registry`: ``INDICES``, one :class:`Index` object each),
which all of these read.
"""

from trainbridge.indices.checks import CODES, LIMIT_NAMES, THRESHOLDS, Check, CheckReport, check_result, thresholds
from trainbridge.indices.comfort import (
    car_body_acceleration,
    comfort_index_nmv,
    en1990_comfort_level,
    iso2631_rms,
    sperling,
    sperling_grade,
    sperling_harmonic,
    sperling_index,
    sperling_weighting,
    weighted_acceleration,
    weighted_rms,
    weighting_response,
)
from trainbridge.indices.deck import (
    deck_acceleration,
    deck_acceleration_cutoff,
    deck_acceleration_cutoffs,
    deck_acceleration_limit,
    deck_displacement,
    deck_twist,
    deflection_limit,
    dynamic_amplification,
    en1990_cutoff_frequency,
    phi_dynamic_factor,
    resonance_speeds,
    span_deflections,
    twist_limit,
)
from trainbridge.indices.safety import (
    contact_loss,
    derailment_factor,
    prudhomme_utilisation,
    wheel_unloading,
    wheelset_lateral_force,
    wheelset_lateral_limit,
)
from trainbridge.indices.registry import INDICES, Evaluation, Index, parse_limit
from trainbridge.indices.sweep import PEAKS, SPEED_MARGIN, design_values, envelope_from_peaks, peaks, sweep_envelope

__all__ = [
    "INDICES", "Evaluation", "Index", "parse_limit", "CODES", "LIMIT_NAMES", "PEAKS", "SPEED_MARGIN", "THRESHOLDS",
    "Check", "CheckReport", "car_body_acceleration", "check_result", "comfort_index_nmv", "contact_loss",
    "deck_acceleration", "deck_acceleration_cutoff", "deck_acceleration_cutoffs", "deck_acceleration_limit",
    "deck_displacement", "deck_twist", "deflection_limit", "derailment_factor", "design_values",
    "dynamic_amplification", "envelope_from_peaks", "en1990_comfort_level", "en1990_cutoff_frequency",
    "iso2631_rms", "peaks", "phi_dynamic_factor", "prudhomme_utilisation", "resonance_speeds", "span_deflections",
    "sperling", "sperling_grade", "sperling_harmonic", "sperling_index", "sperling_weighting", "sweep_envelope",
    "thresholds", "twist_limit", "weighted_acceleration", "weighted_rms", "weighting_response", "wheel_unloading",
    "wheelset_lateral_force", "wheelset_lateral_limit",
]
