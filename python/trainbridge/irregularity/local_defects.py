"""Deterministic track profiles: piecewise-linear geometry and local rail defects, exact.

These profiles are closed-form functions of the position, defined on the whole line (zero, or the
end level, outside what they describe), so that value, slope and curvature are exact at every
position — no spline through points, hence no overshoot at the kinks.

* :class:`PiecewiseLinearProfile`: points ``(x, z)`` joined by straight lines (ramps, steps of a
  given length), each kink rounded by a **parabolic transition** (the railway vertical curve) of a
  given length ``L`` or radius ``R``: across the kink the curvature is the constant ``Δs / L``
  (``Δs`` the change of slope; ``L = R |Δs|``), slope and value are continuous, and outside the
  transitions the profile is the polyline itself. A sharp kink would be a Dirac in the curvature,
  which the wheel (its inertia is driven by ``V² z''``) cannot receive on a time grid: an impulse
  lost without trace. A kink without a rounding is therefore refused; a short rounding (of the
  order of the travel of a few time steps) gives the impulse ``m V Δs`` spread over ``L / V``.
* :class:`DippedWeld`: the cosine dip ``z = -d/2 (1 + cos(2π (x − x_c)/λ))`` for
  ``|x − x_c| ≤ λ/2`` (the same as ``-d/2 (1 − cos(2π (x − x_0)/λ))`` from ``x_0 = x_c − λ/2``),
  depth ``d``, length ``λ``; slope zero at both ends, curvature ``±d/2 (2π/λ)²`` (finite jumps).
* :class:`RailJoint`: a dipped joint of depth ``d`` and length ``λ`` as the cosine dip
  (``shape="cosine"``), the classic angle form (``shape="angle"``: two straight ramps meeting at
  the joint, total angle ``4 d / λ``, each of the three kinks rounded parabolically over
  ``rounding``, default ``λ / 10``) or a long cosine with a short one superposed at the joint
  (``shape="double_cosine"``: ``short_depth`` over ``short_length``, as in W. Zhai,
  *Vehicle–Track Coupled Dynamics*, Springer 2020, for welded joints).

Each acts on the vertical profile of one rail (``rail="left"`` or ``"right"``) or both
(``"both"``, default): in components, both rails = vertical; one rail = vertical ``f/2`` and
cross-level ``±f`` (``docs/conventions.md``: cross-level is ``z_left − z_right``).

A profile of this module added to another (``spectrum_sample + DippedWeld(...)``, or
:class:`CompositeProfile`) sums the components, slopes and curvatures; the sum covers the extent of
its finite parts.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from trainbridge.errors import InputError
from trainbridge.irregularity.profile import TrackProfile, check_derivative, check_rows

RAILS: tuple[str, ...] = ("both", "left", "right")
"""Where a deterministic vertical profile acts."""

# the (vertical, cross_level) weights of a profile f(x) on each choice of rail
_RAIL_WEIGHTS = {"both": (1.0, 0.0), "left": (0.5, 1.0), "right": (0.5, -1.0)}
_KINK_TOL = 1e-12  # slope changes below this are not kinks (round-off of equal slopes)


def _number(value, name: str, where: str, *, positive: bool = False, nonnegative: bool = False) -> float:
    try:
        if isinstance(value, bool):
            raise TypeError
        value = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{where}: {name!r} must be a number (m), got {value!r}") from None
    if not math.isfinite(value):
        raise InputError(f"{where}: {name!r} must be finite, got {value}")
    if positive and value <= 0.0:
        raise InputError(f"{where}: {name!r} must be > 0 m, got {value:g}")
    if nonnegative and value < 0.0:
        raise InputError(f"{where}: {name!r} must be >= 0 m, got {value:g}")
    return value


def _check_rail(rail, where: str) -> str:
    if rail not in RAILS:
        raise InputError(f"{where}: 'rail' must be one of {', '.join(RAILS)}, got {rail!r}")
    return rail


class DeterministicProfile(TrackProfile):
    """A vertical profile ``f(x)`` of one rail or both, closed form, defined on the whole line.

    ``x_start = -inf`` and ``x_end = +inf`` (any run is covered); :attr:`support` is the interval
    outside which ``f`` is constant (zero for a defect) and :meth:`grid` spans it. Subclasses give
    :meth:`shape` (f and its first two x-derivatives).
    """

    x_start = -math.inf
    x_end = math.inf
    band = None
    spectra = None
    support: tuple[float, float]
    rail: str = "both"

    def shape(self, x: np.ndarray, derivative: int) -> np.ndarray:  # pragma: no cover - abstract
        raise NotImplementedError

    def _components(self, x, derivative):
        f = self.shape(np.asarray(x, dtype=float), derivative)
        wv, wc = _RAIL_WEIGHTS[self.rail]
        zero = np.zeros_like(f)
        return np.stack([wv * f, wc * f, zero, zero])

    def value(self, x, derivative: int = 0) -> np.ndarray:
        """The rail's vertical profile ``f`` (m), slope (m/m) or curvature (1/m) at ``x``."""
        return self.shape(np.asarray(x, dtype=float), check_derivative(derivative))

    def grid(self) -> np.ndarray:
        a, b = self.support
        n = max(1, int(math.ceil((b - a) / self.dx - 1e-9)))
        return np.linspace(a, b, n + 1)

    def to_sampled(self, dx=None, degree: int = 5):
        raise InputError(f"{self.source}: a closed-form profile is exact; resampling it onto a spline "
                         "would bring back the overshoot it avoids")

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.source})"


# ---------------------------------------------------------------------------------------------
# polyline with parabolic roundings
# ---------------------------------------------------------------------------------------------
class _RoundedPolyline:
    """z(x): the polyline through ``(xp, zp)``, flat beyond the ends, each kink ``i`` (slope change
    ``Δs_i``) replaced over ``[x_i − L_i/2, x_i + L_i/2]`` by the parabola tangent to both lines:
    ``z = z_lin + Δs/(2L) · min(t, L − t)²`` with ``t = x − x_i + L/2``, so that ``z' = z_lin' +
    Δs/L · (t or t − L)`` and ``z'' = Δs / L`` there (the Dirac of ``z_lin''`` cancels)."""

    def __init__(self, xp: np.ndarray, zp: np.ndarray, lengths: np.ndarray, kinks: np.ndarray):
        self.xp, self.zp = xp, zp
        slopes = np.diff(zp) / np.diff(xp)
        self.slopes = np.concatenate([[0.0], slopes, [0.0]])  # flat before the first and after the last point
        self.kx = xp[kinks]
        self.kds = np.diff(self.slopes)[kinks]
        self.kl = lengths
        self.left = self.kx - 0.5 * self.kl

    def __call__(self, x: np.ndarray, derivative: int) -> np.ndarray:
        shape = np.shape(x)
        return self._flat(np.asarray(x, dtype=float).reshape(-1), derivative).reshape(shape)

    def _flat(self, x: np.ndarray, derivative: int) -> np.ndarray:
        if derivative == 0:
            out = np.interp(x, self.xp, self.zp)
        elif derivative == 1:
            out = self.slopes[np.searchsorted(self.xp, x, side="right")]
        else:
            out = np.zeros(x.shape)
        if self.kx.size == 0:
            return out
        k = np.clip(np.searchsorted(self.left, x, side="right") - 1, 0, self.kx.size - 1)
        t = x - self.left[k]
        length = self.kl[k]
        inside = (t >= 0.0) & (t <= length)
        if not np.any(inside):
            return out
        t, length, ds = t[inside], length[inside], self.kds[k][inside]
        # the side of the kink as searchsorted(side="right") chose the segment's slope above
        first_half = x[inside] < self.kx[k][inside]
        if derivative == 0:
            u = np.where(first_half, t, length - t)
            out[inside] += ds / (2.0 * length) * u * u
        elif derivative == 1:
            out[inside] += ds / length * np.where(first_half, t, t - length)
        else:
            out[inside] = ds / length
        return out


def _polyline(points, rounding, radius, where: str) -> tuple[_RoundedPolyline, tuple[float, float]]:
    try:
        p = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{where}: 'points' must be a list of [x, z] pairs in m, got {points!r}") from None
    if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] < 2:
        raise InputError(f"{where}: 'points' must be at least two [x, z] pairs (m), got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(p), axis=1))[0])
        raise InputError(f"{where}: point {bad + 1} {p[bad].tolist()} is not finite")
    xp, zp = p[:, 0].copy(), p[:, 1].copy()
    steps = np.diff(xp)
    if np.any(steps <= 0.0):
        k = int(np.flatnonzero(steps <= 0.0)[0])
        raise InputError(f"{where}: the points' x must increase strictly: point {k + 2} (x = {xp[k + 1]:g} m) "
                         f"does not come after point {k + 1} (x = {xp[k]:g} m)")
    slopes = np.concatenate([[0.0], np.diff(zp) / steps, [0.0]])
    ds = np.diff(slopes)
    kinks = np.flatnonzero(np.abs(ds) > _KINK_TOL)
    if rounding is not None and radius is not None:
        raise InputError(f"{where}: give 'rounding' (a length) or 'radius', not both")
    if kinks.size and rounding is None and radius is None:
        raise InputError(
            f"{where}: the profile has {kinks.size} kink(s) (first at x = {xp[kinks[0]]:g} m) and no rounding: the "
            "curvature of a sharp kink is a Dirac the vehicle cannot receive; give 'rounding' (the length of the "
            "parabolic transition, m) or 'radius' (m)")
    if radius is not None:
        lengths = _number(radius, "radius", where, positive=True) * np.abs(ds[kinks])
    else:
        lengths = np.full(kinks.size, _number(rounding if rounding is not None else 1.0, "rounding", where,
                                              positive=True))
    # each transition must end before the next begins (and, at the ends, the flat run-outs are free)
    room = np.diff(xp[kinks]) - 0.5 * (lengths[1:] + lengths[:-1])
    if np.any(room < -1e-12 * (1.0 + np.abs(xp[kinks][1:]))):
        j = int(np.flatnonzero(room < -1e-12 * (1.0 + np.abs(xp[kinks][1:])))[0])
        raise InputError(
            f"{where}: the roundings of the kinks at x = {xp[kinks[j]]:g} m and {xp[kinks[j + 1]]:g} m overlap "
            f"({lengths[j]:g} m and {lengths[j + 1]:g} m long, {xp[kinks[j + 1]] - xp[kinks[j]]:g} m apart); "
            "give a shorter rounding (or a smaller radius)")
    line = _RoundedPolyline(xp, zp, lengths, kinks)
    lo = float(xp[0] - (0.5 * lengths[0] if kinks.size and kinks[0] == 0 else 0.0))
    hi = float(xp[-1] + (0.5 * lengths[-1] if kinks.size and kinks[-1] == xp.size - 1 else 0.0))
    return line, (lo, hi)


class PiecewiseLinearProfile(DeterministicProfile):
    """Points ``(x, z)`` (m) joined by straight lines, flat beyond the first and last point, every
    kink rounded by a parabolic transition (see the module docstring).

    ``rounding``: the length ``L`` (m) of every transition, centred on its kink; or ``radius``: the
    vertical-curve radius ``R`` (m), giving each kink ``L = R |Δs|`` and the curvature ``±1/R``.
    One of them is needed as soon as the slopes change; transitions may not overlap.
    ``rail``: "both" (default), "left" or "right".
    """

    def __init__(self, points: Sequence[Sequence[float]], *, rounding: float | None = None,
                 radius: float | None = None, rail: str = "both", source: str | None = None):
        where = source or "piecewise-linear profile"
        self.rail = _check_rail(rail, where)
        self._line, self.support = _polyline(points, rounding, radius, where)
        self.points = np.column_stack([self._line.xp, self._line.zp])
        self.points.flags.writeable = False
        self.rounding_lengths = self._line.kl.copy()
        self.kinks = self._line.kx.copy()
        spacing = np.diff(self._line.xp)
        features = np.concatenate([spacing, self._line.kl])
        self.dx = float(min(0.25, features.min() / 8.0))
        self.source = source or f"piecewise-linear profile of {len(self.points)} points ({rail} rails)"

    def shape(self, x, derivative):
        return self._line(x, derivative)


# ---------------------------------------------------------------------------------------------
# local defects
# ---------------------------------------------------------------------------------------------
def _cosine_dip(x: np.ndarray, centre: float, depth: float, length: float, derivative: int) -> np.ndarray:
    """-d/2 (1 + cos(k (x − x_c))) for |x − x_c| <= λ/2 (k = 2π/λ), 0 outside, and its derivatives."""
    k = 2.0 * math.pi / length
    u = x - centre
    inside = np.abs(u) <= 0.5 * length
    arg = k * u
    if derivative == 0:
        f = -0.5 * depth * (1.0 + np.cos(arg))
    elif derivative == 1:
        f = 0.5 * depth * k * np.sin(arg)
    else:
        f = 0.5 * depth * k * k * np.cos(arg)
    return np.where(inside, f, 0.0)


class LocalDefect(DeterministicProfile):
    """A local vertical defect centred at ``x`` (m) of depth ``depth`` (m, > 0: a dip) and length
    ``length`` (m) on ``rail`` ("both", "left", "right"); zero outside ``[x − λ/2, x + λ/2]``."""

    kind: str = "defect"
    # the defect's length λ (m), an instance attribute here (TrackProfile.length, the extent, is
    # infinite for a closed-form profile)
    length: float = math.nan

    def __init__(self, x: float, depth: float, length: float, rail: str = "both"):
        where = f"{self.kind} at x = {x!r}"
        self.x = _number(x, "x", where)
        where = f"{self.kind} at x = {self.x:g} m"
        self.depth = _number(depth, "depth", where, positive=True)
        self.length = _number(length, "length", where, positive=True)
        self.rail = _check_rail(rail, where)
        self.support = (self.x - 0.5 * self.length, self.x + 0.5 * self.length)
        self.dx = float(min(0.25, self.length / 16.0))
        self.source = f"{self.kind} at x = {self.x:g} m, depth {self.depth * 1e3:g} mm over {self.length:g} m ({rail})"

    @property
    def where(self) -> str:
        return f"{self.kind} at x = {self.x:g} m"


class DippedWeld(LocalDefect):
    """A dipped weld: the cosine dip ``z = -d/2 (1 + cos(2π (x − x_c)/λ))`` over ``|x − x_c| <= λ/2``."""

    kind = "dipped_weld"

    def shape(self, x, derivative):
        return _cosine_dip(x, self.x, self.depth, self.length, derivative)


class RailJoint(LocalDefect):
    """A dipped rail joint of depth ``d`` and length ``λ`` centred on the joint at ``x``.

    ``shape``: "cosine" (as :class:`DippedWeld`), "angle" (straight ramps down to ``-d`` at the
    joint, the three kinks rounded parabolically over ``rounding`` m, default ``λ/10``, at most
    ``λ/2``) or "double_cosine" (the cosine dip plus a short cosine dip of ``short_depth`` over
    ``short_length`` at the joint; ``short_length <= length``).
    """

    kind = "rail_joint"
    SHAPES = ("cosine", "angle", "double_cosine")

    def __init__(self, x: float, depth: float, length: float, rail: str = "both", *, shape: str = "cosine",
                 rounding: float | None = None, short_depth: float | None = None,
                 short_length: float | None = None):
        super().__init__(x, depth, length, rail)
        where = self.where
        if shape not in self.SHAPES:
            raise InputError(f"{where}: 'shape' must be one of {', '.join(self.SHAPES)}, got {shape!r}")
        self.form = shape
        if shape != "angle" and rounding is not None:
            raise InputError(f"{where}: 'rounding' is only for shape = 'angle'")
        if shape != "double_cosine" and (short_depth is not None or short_length is not None):
            raise InputError(f"{where}: 'short_depth' and 'short_length' are only for shape = 'double_cosine'")
        self._line = None
        if shape == "angle":
            rounding = 0.1 * self.length if rounding is None else _number(rounding, "rounding", where, positive=True)
            if rounding > 0.5 * self.length * (1 + 1e-12):
                raise InputError(f"{where}: 'rounding' = {rounding:g} m exceeds half the length "
                                 f"({0.5 * self.length:g} m): the roundings would overlap")
            self.rounding = rounding
            half = 0.5 * self.length
            self._line, _ = _polyline([[self.x - half, 0.0], [self.x, -self.depth], [self.x + half, 0.0]],
                                      rounding, None, where)
            self.support = (self.x - half - 0.5 * rounding, self.x + half + 0.5 * rounding)
        elif shape == "double_cosine":
            if short_depth is None or short_length is None:
                raise InputError(f"{where}: shape = 'double_cosine' needs 'short_depth' and 'short_length' (m)")
            self.short_depth = _number(short_depth, "short_depth", where, positive=True)
            self.short_length = _number(short_length, "short_length", where, positive=True)
            if self.short_length > self.length:
                raise InputError(f"{where}: 'short_length' = {self.short_length:g} m exceeds 'length' = "
                                 f"{self.length:g} m (the short wave lies inside the long one)")
            self.dx = float(min(self.dx, self.short_length / 16.0))
        self.source = f"{self.source}, {shape}"

    def shape(self, x, derivative):
        if self._line is not None:
            return self._line(x, derivative)
        f = _cosine_dip(x, self.x, self.depth, self.length, derivative)
        if self.form == "double_cosine":
            f = f + _cosine_dip(x, self.x, self.short_depth, self.short_length, derivative)
        return f


DEFECT_KINDS = {"dipped_weld": DippedWeld, "rail_joint": RailJoint}
"""The local defects by the name scenario files use (``[[track.defects]] kind = ...``)."""


# ---------------------------------------------------------------------------------------------
# sums
# ---------------------------------------------------------------------------------------------
class CompositeProfile(TrackProfile):
    """The sum of track profiles: a spectrum sample or a measured profile plus local defects and
    piecewise-linear geometry. Components, slopes and curvatures add, exactly; the extent is the
    common extent of the parts (a closed-form part covers the whole line), ``dx`` the finest part's.
    """

    def __init__(self, parts: Sequence[TrackProfile]):
        flat: list[TrackProfile] = []
        for k, p in enumerate(parts):
            if not isinstance(p, TrackProfile):
                raise InputError(f"CompositeProfile: part {k + 1} is a {type(p).__name__}, not a TrackProfile")
            flat.extend(p.parts if isinstance(p, CompositeProfile) else [p])
        if not flat:
            raise InputError("CompositeProfile: needs at least one part")
        self.parts = tuple(flat)
        self.x_start = max(p.x_start for p in flat)
        self.x_end = min(p.x_end for p in flat)
        if not self.x_end > self.x_start:
            raise InputError(f"CompositeProfile: the parts have no common extent "
                             f"({self.x_start:g} to {self.x_end:g} m)")
        self.dx = min(p.dx for p in flat)
        random = [p for p in flat if not isinstance(p, DeterministicProfile)]
        self.band = random[0].band if len(random) == 1 else None
        self.spectra = random[0].spectra if len(random) == 1 else None
        self.source = " + ".join(p.source for p in flat)

    def _components(self, x, derivative):
        return sum(p._components(x, derivative) for p in self.parts)

    def on_grid(self, starts, h: float, count: int, n_components: int = 4) -> np.ndarray:
        """The sum of the parts' :meth:`~TrackProfile.on_grid` (each on its own fast path)."""
        starts, h, count, n_components = check_rows(starts, h, count, n_components)
        self._check_x(np.array([starts.min(), starts.max() + h * (count - 1)]))
        out = self.parts[0].on_grid(starts, h, count, n_components)
        for p in self.parts[1:]:
            out += p.on_grid(starts, h, count, n_components)
        return out

    def grid(self) -> np.ndarray:
        if math.isfinite(self.x_start) and math.isfinite(self.x_end):
            return super().grid()
        a = min(p.support[0] for p in self.parts if isinstance(p, DeterministicProfile))
        b = max(p.support[1] for p in self.parts if isinstance(p, DeterministicProfile))
        n = max(1, int(math.ceil((b - a) / self.dx - 1e-9)))
        return np.linspace(a, b, n + 1)

    def to_sampled(self, dx=None, degree: int = 5):
        raise InputError(f"{self.source}: a profile with closed-form parts is exact; resampling it onto a spline "
                         "would bring back the overshoot at its kinks")

    def __repr__(self) -> str:
        return f"CompositeProfile({self.source})"


__all__ = ["CompositeProfile", "DEFECT_KINDS", "DeterministicProfile", "DippedWeld", "LocalDefect",
           "PiecewiseLinearProfile", "RAILS", "RailJoint"]
