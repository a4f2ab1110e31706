"""What "converged" means for the inter-system iteration, defined once (docs/subsystems.md,
"What converged means").

Notation, per pass k of the driver (:func:`trainbridge.isi.simulate`): the bridge gets the force
histories ``x_k`` and returns the deck motion ``d_k = B x_k``; the vehicles run over it and return
``o_k = V(d_k)``; the force residual is ``r_k = o_k − x_k``. The bridge is linear and starts at rest,
so ``B`` is a linear map of whole histories (``B 0 = 0``); the vehicles are affine.

**Force residual** ``ε_F = ‖r_k‖ / ‖o_k − F_static‖``: exact, from the sums the vehicle pass forms.

**Deck residual** ``ε_d``: the deck is consistent with the returned forces when ``d_k = B o_k``; its
fixed-point residual is ``B o_k − d_k = B r_k`` — the bridge's response to the force residual, which
is also exactly the deck change the next plain pass would make. Forming it costs a bridge pass; the
driver bounds it with the bridge's own gain measured on the last step it took::

    ‖B r_k‖ ≈ γ_k ‖r_k‖,   γ_k = ‖d_k − d_{k−1}‖ / ‖x_k − x_{k−1}‖ = ‖B Δx_k‖ / ‖Δx_k‖,

a Rayleigh-type quotient of B along the last input change (``x_0 = 0, d_0 = 0`` on a rigid bridge:
then ``γ_1 = ‖d_1‖ / ‖x_1‖``, the quasi-static gain under the wheel loads themselves, which is not
used, :attr:`StopTest.first_step_is_dynamic`; ``x_0`` = the static loads after a static initial
guess). The driver takes the largest
gain seen so far in the run, ``γ = max_j γ_j``, so that a residual richer in the frequencies the
bridge amplifies than the last step was is not under-estimated, and reports
``ε_d = γ ‖r_k‖ / ‖d_k‖`` (deck channels z, b0·θ, y in metres, as the vehicles see them).

The old criterion, the change ``‖d_k − d_{k−1}‖ = ‖B Δx_k‖``, is the same quantity one pass late
(``Δx_k = r_{k−1}`` in the plain scheme), which is why no run could stop before pass 3.

The gain on past steps is an estimate, not a bound (measured 5.2x low after a large quasi-Newton
step, whose remaining residual the bridge amplifies about as much as a resonant mode), so the
driver confirms a stop by one bridge pass under the returned forces, which gives ``B r_k`` exactly
(``ISIOptions.verify_deck``).

**Stop**: ``ε_F ≤ tol`` and ``ε_d ≤ tol`` at the same pass. Both are residuals of the fixed point
``x* = V(B x*)``; the distance to it is ``x_k − x* = −(I − J)⁻¹ r_k`` with ``J`` the Jacobian of
``V∘B`` — the residual scaled by ``1/|1 − λ|`` along an eigendirection of ``J`` (below 1 for the
negative λ of the added-mass effect, above 1 only for a slowly contracting λ close to +1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

#: how many times the static wheel-load level the dynamic force level may reach before the
#: iteration is called divergent: physical dynamic wheel forces are a fraction of the static
#: loads (a wheel that unloads completely has a dynamic force equal to its static load), so an
#: iterate 100x above them is a blow-up, whatever its relative residual says.
FORCE_LEVEL_LIMIT = 100.0

#: how many times its smallest value the absolute force residual may grow to, for
#: ``divergence_passes`` consecutive growing passes, before the iteration is called divergent: slow
#: iterations on light girders grow transiently and then converge (measured on the 24 m, 3 t/m
#: girder at 160 km/h with moving masses: the residual up to 1320x its smallest, the dynamic forces
#: up to 16x the static level, converged at pass 57), a blow-up keeps its ratio (2.1-2.2 per pass
#: on the narrow deck of tests/isi/test_divergence.py) and is mostly caught first by :data:`FORCE_LEVEL_LIMIT`.
RESIDUAL_GROWTH_LIMIT = 1e4


def ratio(change2: float, reference2: float) -> float:
    """sqrt(change2 / reference2), inf for non-finite values, 0/0 = 0."""
    if not math.isfinite(change2):
        return math.inf
    return math.sqrt(change2 / reference2) if reference2 > 0 else (0.0 if change2 == 0 else math.inf)


def deck_norm2(per_channel2: np.ndarray, half_gauge: float) -> float:
    """The squared deck-displacement norm under the wheels from per-channel sums of squares of the
    nine deck channels: track-centre vertical, roll at the rails (b0·θ) and lateral, all in metres.
    The accelerations follow the forces, which are measured on their own; their rounding noise
    would hide convergence."""
    weight2 = np.zeros(len(per_channel2))
    weight2[[0, 3, 6]] = (1.0, half_gauge * half_gauge, 1.0)  # z, theta, y
    return float(weight2 @ per_channel2)


@dataclass
class StopTest:
    """The per-pass residuals of the module docstring and the bridge gain they need."""

    tolerance: float
    #: False after a rigid (or resampled) start: the first input change is then the whole force
    #: history x_1 − 0, mostly the static loads, and its gain is the bridge's quasi-static one, which
    #: under-estimates its response to a dynamic residual (measured: 13x on the 32 m box girder at
    #: 200 km/h, 11x on a 24 m, 6 t/m girder) — no deck bound, so no stop, at pass 1 then.
    first_step_is_dynamic: bool = True
    gain: float = 0.0  # γ: the largest bridge secant gain seen in this run [m/N]
    gains: list[float] = field(default_factory=list)

    def residuals(self, residual2: float, dynamic2: float, deck_change2: float, deck2: float,
                  input_change2: float) -> tuple[float, float]:
        """(ε_F, ε_d) of a pass from the squared norms of the force residual, the dynamic forces,
        the deck change since the last pass, the deck and the bridge-input change since the last
        pass (the three deck and input norms in the units of :func:`deck_norm2`)."""
        eps_f = ratio(residual2, dynamic2)
        if residual2 == 0.0:
            # The vehicles returned exactly what the bridge was given (moving forces, or a run at
            # its fixed point): the next bridge pass would repeat this one bit for bit.
            return eps_f, 0.0
        if input_change2 > 0 and math.isfinite(deck_change2):
            self.gains.append(math.sqrt(deck_change2 / input_change2))
            if self.first_step_is_dynamic or len(self.gains) > 1:
                self.gain = max(self.gain, self.gains[-1])
        if not (math.isfinite(residual2) and math.isfinite(deck2)):
            return eps_f, math.inf
        if self.gain == 0.0:
            return eps_f, math.inf  # no step seen yet: nothing bounds the deck error
        return eps_f, ratio(self.gain * self.gain * residual2, deck2)

    def converged(self, eps_f: float, eps_d: float) -> bool:
        return max(eps_f, eps_d) <= self.tolerance


@dataclass
class DivergenceMonitor:
    """Divergence of the iteration, judged on absolute levels, not on the relative residual: in a
    blow-up the residual and the forces grow together, so their ratio levels off (measured: near
    1.15 with wheel forces of 6e10 kN) and says nothing.

    Divergent when either
    - the dynamic force level ‖o_k − F_static‖ exceeds :data:`FORCE_LEVEL_LIMIT` times the static
      one ‖F_static‖ over the run, or
    - the absolute force residual ‖r_k‖ grew in ``passes`` consecutive passes (successive ratio
      > 1) and stands above :data:`RESIDUAL_GROWTH_LIMIT` times the smallest seen — a converging
      run may grow transiently by three orders of magnitude, not by four."""

    passes: int
    static2: float  # ‖F_static‖² over the whole run
    residual_norms: list[float] = field(default_factory=list)
    growing: int = 0

    def check(self, residual2: float, dynamic2: float) -> str | None:
        """None, or why the iteration is judged divergent after this pass."""
        norm = math.sqrt(residual2) if math.isfinite(residual2) else math.inf
        previous = self.residual_norms[-1] if self.residual_norms else None
        best = min(self.residual_norms) if self.residual_norms else math.inf
        self.residual_norms.append(norm)
        level = ratio(dynamic2, self.static2)
        if level > FORCE_LEVEL_LIMIT:
            return (f"the dynamic wheel forces grew to {level:.3g} times the static wheel loads (norms over the run; "
                    f"limit {FORCE_LEVEL_LIMIT:g})")
        self.growing = (self.growing + 1 if (previous is not None and norm > previous
                                             and norm > RESIDUAL_GROWTH_LIMIT * best) else 0)
        if self.growing >= self.passes:
            window = self.residual_norms[-self.growing - 1:]
            ratios = [b / a for a, b in zip(window[:-1], window[1:]) if a > 0]
            return (f"the absolute force residual grew for {self.growing} passes (ratios "
                    + ", ".join(f"{q:.3g}" for q in ratios) + f") to {norm:.3g} N, {norm / best:.3g} times the "
                    f"smallest ({best:.3g} N)")
        return None


def largest_dynamic_force(forces: np.ndarray, static: np.ndarray) -> tuple[int, int, int, float]:
    """(sample, wheelset, channel, value [N]) of the largest |dynamic force| in a force history."""
    dynamic = np.abs(forces - static[None])
    n, w, c = np.unravel_index(int(np.nanargmax(dynamic)), dynamic.shape)
    return int(n), int(w), int(c), float(forces[n, w, c] - static[w, c])


__all__ = ["FORCE_LEVEL_LIMIT", "RESIDUAL_GROWTH_LIMIT", "DivergenceMonitor", "StopTest", "deck_norm2",
           "largest_dynamic_force", "ratio"]
