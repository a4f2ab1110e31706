"""Dynamic factors of EN 1991-2:2003 for load effects.

- Φ2, Φ3 (6.4.5.2(3), eq. 6.4 and 6.5): the dynamic factors of the static design load LM71 for
  carefully maintained / standard-maintenance track, ``Φ2 = 1.44/(√Lφ − 0.2) + 0.82`` in
  [1.00, 1.67] and ``Φ3 = 2.16/(√Lφ − 0.2) + 0.73`` in [1.00, 2.00].
- φ', φ'' (Annex C, eq. C.1–C.4): the dynamic enhancement of a real train on a perfect track and
  that of track irregularities, ``φ'' = α/100 [56 e^{−(Lφ/10)²} + 50 (Lφ n0/80 − 1) e^{−(Lφ/20)²}]
  ≥ 0`` with ``α = v/22`` for v ≤ 22 m/s, else 1.
- The determinant length Lφ (6.4.5.3, Table 6.2), of the cases this package supports: a simply
  supported span (Table 6.2 case 4.1 / 5.1: Lφ = the span) and a continuous beam of n spans
  (6.4.5.3(2): Lφ = k·L_m, L_m the mean span, k = 1.2, 1.3, 1.4, 1.5 for n = 2, 3, 4, ≥ 5, and
  Lφ ≥ the longest span). Any other element of Table 6.2 (cross girders, slabs, cantilevers,
  arches, ...) is given as a length by the user.
- 6.4.6.5(3): a dynamic analysis' load effect with φ'_dyn = max|dynamic|/max|static| − 1 enters
  the design as (1 + φ'_dyn + φ''/2) × (real train or HSLM), to be compared with Φ × LM71; this
  module reports the factor against Φ2 or Φ3 and which is the larger.
"""

from __future__ import annotations

import math

import numpy as np

from trainbridge.errors import InputError

#: 6.4.5.3(2): k of Lφ = k L_m for a continuous beam of n spans (n >= 5: 1.5)
CONTINUOUS_K = {2: 1.2, 3: 1.3, 4: 1.4}
MAINTENANCE = ("careful", "standard")


def _length(value, what: str = "determinant length") -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not (math.isfinite(value) and value > 0.04):
        raise InputError(f"{what}: expected a length > 0.04 m (√Lφ > 0.2), got {value!r}")
    return float(value)


def phi_2(length: float) -> float:
    """Φ2 of EN 1991-2 eq. 6.4 (carefully maintained track) for the determinant length [m]."""
    length = _length(length)
    return float(min(max(1.44 / (math.sqrt(length) - 0.2) + 0.82, 1.0), 1.67))


def phi_3(length: float) -> float:
    """Φ3 of EN 1991-2 eq. 6.5 (standard maintenance) for the determinant length [m]."""
    length = _length(length)
    return float(min(max(2.16 / (math.sqrt(length) - 0.2) + 0.73, 1.0), 2.0))


def phi(length: float, maintenance: str = "careful") -> float:
    """Φ2 (``"careful"``) or Φ3 (``"standard"``)."""
    if maintenance not in MAINTENANCE:
        raise InputError(f"track maintenance: expected one of {MAINTENANCE}, got {maintenance!r}")
    return phi_2(length) if maintenance == "careful" else phi_3(length)


def phi_second(length: float, n0: float, speed: float) -> float:
    """φ'' of EN 1991-2 Annex C eq. C.4 (track irregularities): ``length`` Lφ [m], ``n0`` the first
    natural bending frequency [Hz] of the loaded bridge, ``speed`` [m/s] (α = v/22 up to 22 m/s)."""
    length = _length(length)
    if not (isinstance(n0, (int, float, np.floating)) and math.isfinite(n0) and n0 > 0):
        raise InputError(f"φ'': n0 must be a positive frequency [Hz], got {n0!r}")
    if not (isinstance(speed, (int, float, np.floating)) and math.isfinite(speed) and speed >= 0):
        raise InputError(f"φ'': speed must be a speed >= 0 [m/s], got {speed!r}")
    alpha = speed / 22.0 if speed <= 22.0 else 1.0
    value = alpha / 100.0 * (56.0 * math.exp(-((length / 10.0) ** 2))
                             + 50.0 * (length * n0 / 80.0 - 1.0) * math.exp(-((length / 20.0) ** 2)))
    return float(max(value, 0.0))


def determinant_length(spans, continuous: bool = False) -> float:
    """Lφ [m] of a main girder over ``spans`` [m]: simply supported (one span: the span) or
    continuous over n spans (6.4.5.3(2), k·L_m ≥ max L_i)."""
    lengths = [_length(s, "span") for s in np.atleast_1d(np.asarray(spans, dtype=float))]
    if not lengths:
        raise InputError("determinant length: no spans")
    if not continuous or len(lengths) == 1:
        if len(lengths) != 1:
            raise InputError(f"determinant length of simply supported spans: one span at a time, got {lengths}")
        return lengths[0]
    k = CONTINUOUS_K.get(len(lengths), 1.5)
    return float(max(k * sum(lengths) / len(lengths), max(lengths)))


def enhancement_rows(effects, *, speed: float, spans, span_frequencies=None, n0=None, continuous: bool = False,
                     maintenance: str = "careful", length: float | None = None) -> list[dict]:
    """EN 1991-2 6.4.6.5(3) per section and component of ``effects``
    (:class:`trainbridge.load_effects.LoadEffects` with static histories).

    ``spans`` [(s_start, s_end), ...] along the track; ``span_frequencies`` per span its first
    vertical frequency [Hz] (simply supported spans), else ``n0`` [Hz] for the whole deck
    (continuous). ``length`` overrides Lφ. Each row: ``section``, ``component``, ``phi_dyn``
    (φ'_dyn), ``length`` (Lφ), ``n0``, ``phi_second`` (φ''), ``factor`` (1 + φ'_dyn + φ''/2),
    ``Phi`` (Φ2 or Φ3 as ``maintenance``, named in ``Phi_name``), ``governs`` ("dynamic analysis" or "Phi2"/"Phi3"). A
    component whose static effect is zero has no row."""
    if effects.static_values is None:
        raise InputError("dynamic enhancement: the load effects have no static (quasi-static) histories")
    phi_dyn = effects.dynamic_enhancement()
    spans = [tuple(map(float, s)) for s in (spans or ())]
    if not spans and length is None:
        raise InputError("dynamic enhancement: the spans are not known; give the determinant length")
    name = "Phi2" if maintenance == "careful" else "Phi3"
    rows = []
    for c, section in enumerate(effects.sections):
        x = section["x"]
        if length is not None:
            L_phi, span_index = _length(length), -1
        else:
            span_index = _span_of(spans, x)
            if continuous:
                L_phi = determinant_length([b - a for a, b in spans], continuous=True)
            else:
                L_phi = spans[span_index][1] - spans[span_index][0]
        f0 = n0
        if span_frequencies is not None and not continuous and span_index >= 0:
            f0 = span_frequencies[span_index]
        if f0 is None:
            raise InputError("dynamic enhancement: the first vertical frequency n0 is not known")
        second = phi_second(L_phi, float(f0), speed)
        big_phi = phi(L_phi, maintenance)
        for k, component in enumerate(effects.components):
            value = phi_dyn[c, k]
            if not np.isfinite(value):
                continue
            factor = 1.0 + value + second / 2.0
            rows.append({"section": section["label"], "component": component, "phi_dyn": float(value),
                         "length": L_phi, "n0": float(f0), "phi_second": second, "factor": factor, "Phi": big_phi,
                         "Phi_name": name, "governs": "dynamic analysis" if factor > big_phi else name})
    return rows


def _span_of(spans, x: float) -> int:
    for k, (a, b) in enumerate(spans):
        if min(a, b) - 1e-9 <= x <= max(a, b) + 1e-9:
            return k
    # a support between spans or beyond: the nearest span
    return int(np.argmin([min(abs(x - a), abs(x - b)) for a, b in spans]))
