"""Track profiles: per-rail irregularities and their exact evaluation at arbitrary positions.

A :class:`TrackProfile` gives, at any positions ``x`` (m) inside its extent, the four rail channels
``z_left, z_right, y_left, y_right`` (m; z + up, y + left, see ``docs/conventions.md``) and their
first and second derivatives along the track, ``r'`` (m/m) and ``r''`` (1/m). A vehicle running at
speed ``V`` sees the excitation velocity ``V r'`` and acceleration ``V² r''``.

Two kinds exist:

* :class:`HarmonicProfile`: a trigonometric series ``Σ a_k cos(Ω_k x + φ_k)`` per component (from
  :func:`~trainbridge.irregularity.generate_profile`). Values and derivatives are exact, evaluated by
  a chirp-z transform on uniformly spaced rows of positions and by Horner's scheme (or a chunked
  direct sum) otherwise.
* :class:`SampledProfile`: values on a grid (measured or resampled), interpolated by an
  interpolating B-spline of degree 5 (default) or 3. The interpolant is the exact function that is
  differentiated: with degree 5 the profile, slope and curvature are continuous (C⁴), with degree 3
  the curvature is continuous and piecewise linear (C²).
"""

from __future__ import annotations

import functools
import math
import weakref
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from trainbridge.errors import InputError
from trainbridge.irregularity.spectra import COMPONENTS

RAIL_CHANNELS: tuple[str, ...] = ("z_left", "z_right", "y_left", "y_right")
"""Per-rail channels in their canonical order (the order of :meth:`RailValues.as_array`)."""

# Memory cap of the direct series evaluation: at most this many (position, harmonic) pairs are
# formed at once (8 bytes each → 32 MB per temporary).
_DIRECT_CHUNK_ELEMENTS = 1 << 22
# Rows are evaluated by chirp-z transform in blocks of this many positions; short blocks keep the
# chirp phases (∝ n²) accurate and the FFT work small.
_CZT_BLOCK = 4096
# A row of positions within this distance (m) of an exact uniform grid is evaluated as lying on it;
# the resulting error is below 1e-9 m × |r'|, far under any physical effect.
_UNIFORM_TOLERANCE_M = 1e-9
#: Columns of :meth:`TrackProfile.on_grid`: column 3 c + d is the d-th x-derivative of component c.
GRID_COLUMNS: tuple[str, ...] = tuple(f"{c}{''.join(chr(39) * d)}" for c in COMPONENTS for d in range(3))


# ---------------------------------------------------------------------------------------------
# containers and the component ↔ rail transformation
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RailValues:
    """Per-rail values (or derivatives) at a set of positions, each array shaped like ``x``."""

    z_left: np.ndarray
    z_right: np.ndarray
    y_left: np.ndarray
    y_right: np.ndarray

    def as_array(self) -> np.ndarray:
        """Stack to shape ``(4, *x.shape)`` in the order ``z_left, z_right, y_left, y_right``."""
        return np.stack([self.z_left, self.z_right, self.y_left, self.y_right])

    def components(self) -> "ComponentValues":
        """The four components of these rail values."""
        return components_from_rails(self.z_left, self.z_right, self.y_left, self.y_right)


@dataclass(frozen=True)
class ComponentValues:
    """Component values (or derivatives), each array shaped like ``x``."""

    vertical: np.ndarray
    cross_level: np.ndarray
    alignment: np.ndarray
    gauge: np.ndarray

    def as_array(self) -> np.ndarray:
        """Stack to shape ``(4, *x.shape)`` in the order vertical, cross_level, alignment, gauge."""
        return np.stack([self.vertical, self.cross_level, self.alignment, self.gauge])

    def rails(self) -> RailValues:
        """The per-rail values of these components."""
        return rails_from_components(self.vertical, self.cross_level, self.alignment, self.gauge)


def rails_from_components(vertical, cross_level, alignment, gauge) -> RailValues:
    """Per-rail profiles from the components (``docs/conventions.md``, "Track irregularities").

    ``z_left = vertical + cross_level/2``, ``z_right = vertical − cross_level/2``,
    ``y_left = alignment + gauge/2``, ``y_right = alignment − gauge/2``; cross-level is the height
    difference ``z_left − z_right`` (m) and gauge ``y_left − y_right`` (+ = widened).
    """
    v, c, a, g = (np.asarray(t, dtype=float) for t in (vertical, cross_level, alignment, gauge))
    return RailValues(v + 0.5 * c, v - 0.5 * c, a + 0.5 * g, a - 0.5 * g)


def components_from_rails(z_left, z_right, y_left, y_right) -> ComponentValues:
    """Components from per-rail profiles: the inverse of :func:`rails_from_components`."""
    zl, zr, yl, yr = (np.asarray(t, dtype=float) for t in (z_left, z_right, y_left, y_right))
    return ComponentValues(0.5 * (zl + zr), zl - zr, 0.5 * (yl + yr), yl - yr)


def check_derivative(derivative) -> int:
    """``derivative`` (0, 1 or 2: the profile, its slope, its curvature) as an int, or an InputError."""
    if derivative not in (0, 1, 2) or isinstance(derivative, bool):
        raise InputError(f"parameter 'derivative' must be 0, 1 or 2, got {derivative!r}")
    return int(derivative)


def check_positive(value, name: str) -> float:
    """``value`` as a finite length > 0 [m]; an InputError naming the parameter ``name`` otherwise."""
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise InputError(f"parameter {name!r} must be a number in m, got {value!r}", key=name) from None
    if not math.isfinite(value) or value <= 0.0:
        raise InputError(f"parameter {name!r} must be finite and > 0 m, got {value}", key=name)
    return value


def check_rows(starts, h, count, n_components) -> tuple[np.ndarray, float, int, int]:
    starts = np.asarray(starts, dtype=float).reshape(-1)
    if starts.size == 0 or not np.all(np.isfinite(starts)):
        raise InputError("parameter 'starts' must hold at least one finite position (m)")
    h = check_positive(h, "h")
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
        raise InputError(f"parameter 'count' must be a positive integer, got {count!r}")
    if n_components not in (1, 2, 3, 4) or isinstance(n_components, bool):
        raise InputError(f"parameter 'n_components' must be 1, 2, 3 or 4, got {n_components!r}")
    return starts, h, int(count), int(n_components)


def _uniform_grid(x_start: float, length: float, dx: float) -> np.ndarray:
    # 1e-9 relative slack: a spacing that divides the length up to round-off keeps its last point
    n = int(math.floor(length / dx * (1 + 1e-9)))
    x = x_start + dx * np.arange(n + 1)
    return np.minimum(x, x_start + length)


# ---------------------------------------------------------------------------------------------
# base class
# ---------------------------------------------------------------------------------------------
class TrackProfile:
    """Irregularity of one track over ``[x_start, x_end]`` (m), per rail and per component.

    Attributes: ``x_start``, ``x_end`` (extent, m), ``dx`` (spacing of the analysis grid, m),
    ``band`` (wavelength band ``(lambda_min, lambda_max)`` in m of the content, or ``None`` when
    unknown), ``spectra`` (the :class:`~trainbridge.irregularity.SpectrumSet` it was drawn from, or
    ``None``) and ``source`` (a text saying where it came from).
    """

    x_start: float
    x_end: float
    dx: float
    band: tuple[float, float] | None
    spectra = None
    source: str = ""

    # subclasses implement: values of the four components, shape (4, *x.shape)
    def _components(self, x: np.ndarray, derivative: int) -> np.ndarray:  # pragma: no cover
        raise NotImplementedError

    @property
    def length(self) -> float:
        """Length of the profile (m)."""
        return self.x_end - self.x_start

    def _check_x(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if x.size == 0:
            return x
        if not np.all(np.isfinite(x)):
            raise InputError("parameter 'x' contains NaN or infinite positions")
        # Positions may exceed the extent by rounding only (1e-9 of the length).
        slack = 1e-9 * max(self.length, 1.0)
        lo, hi = float(x.min()), float(x.max())
        if lo < self.x_start - slack or hi > self.x_end + slack:
            raise InputError(
                f"parameter 'x' spans {lo:.10g}–{hi:.10g} m, outside the profile extent "
                f"{self.x_start:.10g}–{self.x_end:.10g} m; generate or read a longer profile "
                f"(approach + bridge + train length + run-out)"
            )
        return x

    def evaluate_components(self, x, derivative: int = 0) -> ComponentValues:
        """Components (vertical, cross_level, alignment, gauge) or their x-derivatives at ``x``."""
        d = check_derivative(derivative)
        x = self._check_x(x)
        return ComponentValues(*self._components(x, d))

    def evaluate(self, x, derivative: int = 0) -> RailValues:
        """Per-rail irregularity at positions ``x`` (m, any shape) or its derivative along x.

        ``derivative`` = 0 gives r (m), 1 gives r' (m/m), 2 gives r'' (1/m); each channel of the
        result has the shape of ``x``. Vectorised: pass all positions of all wheelsets at once,
        e.g. an array of shape ``(n_wheelsets, n_steps)``; for a series profile, rows along the
        last axis that are uniformly spaced (constant speed and time step) take the fast
        chirp-z path.
        """
        return self.evaluate_components(x, derivative).rails()

    def excitation(self, x, speed, acceleration=0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rail excitation seen by contact points at ``x`` moving at ``speed`` (m/s).

        Returns ``(r, r_dot, r_ddot)``, each of shape ``(4, *x.shape)`` in the order
        ``z_left, z_right, y_left, y_right`` (:data:`RAIL_CHANNELS`): ``r`` (m), ``r_dot = V r'``
        (m/s) and ``r_ddot = V² r'' + V̇ r'`` (m/s²) with ``V̇ = acceleration`` (m/s², 0 for a
        constant speed). ``speed`` and ``acceleration`` broadcast against ``x``.
        """
        x = np.asarray(x, dtype=float)
        speed = np.asarray(speed, dtype=float)
        acceleration = np.asarray(acceleration, dtype=float)
        if not (np.all(np.isfinite(speed)) and np.all(np.isfinite(acceleration))):
            raise InputError("parameters 'speed' and 'acceleration' must be finite (m/s, m/s²)")
        r = self.evaluate(x, 0).as_array()
        slope = self.evaluate(x, 1).as_array()
        curvature = self.evaluate(x, 2).as_array()
        return r, speed * slope, speed**2 * curvature + acceleration * slope

    def __add__(self, other: "TrackProfile") -> "TrackProfile":
        """The sum of two profiles (:class:`~trainbridge.irregularity.CompositeProfile`): e.g. a
        spectrum sample plus a :class:`~trainbridge.irregularity.DippedWeld`."""
        if not isinstance(other, TrackProfile):
            return NotImplemented
        from trainbridge.irregularity.local_defects import CompositeProfile

        return CompositeProfile([self, other])

    def tapered(self, ramp_in: tuple[float, float] | None = None,
                ramp_out: tuple[float, float] | None = None) -> "TaperedProfile":
        """This profile faded in over ``ramp_in = (x_a, x_b)`` and out over ``ramp_out = (x_c, x_d)``.

        Avoids the shock of a vehicle that starts in static equilibrium on a perfect track and
        meets the full irregularity at once; see :class:`TaperedProfile`.
        """
        return TaperedProfile(self, ramp_in, ramp_out)

    def on_grid(self, starts, h: float, count: int, n_components: int = 4) -> np.ndarray:
        """The components and their first two x-derivatives along rows of uniformly spaced
        positions ``x = starts[w] + n h`` (m), n = 0 … count − 1: an array
        ``(count, len(starts), 3 n_components)`` whose column ``3 c + d`` is the d-th derivative of
        component c (vertical, cross_level, alignment, gauge; :data:`GRID_COLUMNS`), the first
        ``n_components`` of them (3: what a vehicle's rail excitation needs). The rows of the
        wheelsets of a run at constant speed (``h`` = speed × dt). A series profile evaluates each
        grid once and keeps it (:meth:`HarmonicProfile.on_grid`); this generic version evaluates the
        positions."""
        starts, h, count, n_components = check_rows(starts, h, count, n_components)
        x = self._check_x(np.ascontiguousarray(starts[:, None] + h * np.arange(count)[None, :]))
        out = np.empty((count, starts.size, 3 * n_components))
        for d in range(3):
            values = self._components(x, d)[:n_components]  # (n_components, rows, count)
            out[:, :, d::3] = values.transpose(2, 1, 0)
        return out

    def grid(self) -> np.ndarray:
        """The analysis grid ``x_start + i dx``, i = 0 … n, with n the largest for which the
        last point stays inside the extent (n dx = the length when dx divides it)."""
        return _uniform_grid(self.x_start, self.length, self.dx)

    def sample(self, derivative: int = 0) -> tuple[np.ndarray, RailValues]:
        """``(x, rails)`` on :meth:`grid`: what is passed to the compiled core."""
        x = self.grid()
        return x, self.evaluate(x, derivative)

    def to_sampled(self, dx: float | None = None, degree: int = 5) -> "SampledProfile":
        """Resample onto a uniform grid of spacing ``dx`` (default: :attr:`dx`) as a spline profile."""
        dx = self.dx if dx is None else check_positive(dx, "dx")
        x = _uniform_grid(self.x_start, self.length, dx)
        comps = self._components(np.clip(x, self.x_start, self.x_end), 0)
        return SampledProfile(x, comps, dx=dx, band=self.band, degree=degree,
                              source=f"resampled from {self.source}", spectra=self.spectra)


# ---------------------------------------------------------------------------------------------
# trigonometric series
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Harmonics:
    """Trigonometric series ``Σ_k amplitude_k cos(omega_k x + phase_k)`` of one component."""

    omega: np.ndarray  # rad/m
    amplitude: np.ndarray  # m
    phase: np.ndarray  # rad

    def __post_init__(self):
        for name in ("omega", "amplitude", "phase"):
            arr = np.ascontiguousarray(getattr(self, name), dtype=float)
            if arr.ndim != 1 or not np.all(np.isfinite(arr)):
                raise InputError(f"Harmonics: {name!r} must be a finite 1-D array")
            object.__setattr__(self, name, arr)
        if not (self.omega.shape == self.amplitude.shape == self.phase.shape):
            raise InputError("Harmonics: 'omega', 'amplitude' and 'phase' must have the same length")

    @property
    def variance(self) -> float:
        """Mean square of the series over a common period: ``Σ a_k² / 2`` (m²)."""
        return 0.5 * float(np.sum(self.amplitude**2))

    def _uniform_step(self) -> float | None:
        """Step δ if omega is an arithmetic sequence (chirp-z applicable), else None."""
        w = self.omega
        if w.size == 1:
            return 0.0  # one harmonic is an arithmetic sequence of any step
        if w.size < 2:
            return None
        step = (w[-1] - w[0]) / (w.size - 1)
        if step <= 0 or np.max(np.abs(w - (w[0] + step * np.arange(w.size)))) > 1e-12 * abs(w[-1]):
            return None
        return step

    def evaluate(self, x: np.ndarray, derivative: int, method: str = "auto") -> np.ndarray:
        """d-th derivative of the series at ``x`` (any shape)."""
        if self.omega.size == 0 or x.size == 0:
            return np.zeros(x.shape)
        # d/dx^d of a cos(Ωx + φ) = a Ω^d cos(Ωx + φ + dπ/2)
        coeff = self.amplitude * self.omega**derivative
        phase = self.phase + 0.5 * math.pi * derivative
        flat = x.reshape(-1, x.shape[-1]) if x.ndim >= 1 else x.reshape(1, 1)
        out = np.empty(flat.shape)
        step = self._uniform_step()
        if method in ("czt", "horner") and step is None:
            raise InputError(f"method {method!r} needs equally spaced harmonics")
        rest = []  # rows not on a uniform grid: evaluated together, Horner or direct
        for i, row in enumerate(flat):
            h = _uniform_spacing(row) if method in ("auto", "czt") and step is not None else None
            if method == "czt" and (h is None or row.size < 32):
                raise InputError("method 'czt' needs rows of ≥ 32 uniformly spaced positions")
            if h is not None and row.size >= 32:
                out[i] = _czt_row(row[0], h, row.size, self.omega, step, coeff, phase)
            else:
                rest.append(i)
        if rest:
            points = flat[rest].ravel()
            if step is not None and method in ("auto", "horner"):
                values = _horner(points, self.omega[0], step, coeff, phase)
            else:
                values = _direct(points, self.omega, coeff, phase)
            out[rest] = values.reshape(len(rest), -1)
        return out.reshape(x.shape)


def _uniform_spacing(row: np.ndarray) -> float | None:
    if row.size < 2:
        return None
    h = (row[-1] - row[0]) / (row.size - 1)
    if h == 0.0:
        return None
    if np.max(np.abs(row - (row[0] + h * np.arange(row.size)))) > _UNIFORM_TOLERANCE_M:
        return None
    return h


def _direct(x: np.ndarray, omega, coeff, phase) -> np.ndarray:
    """Σ coeff_k cos(omega_k x + phase_k), chunked over x so temporaries stay bounded."""
    out = np.empty(x.size)
    chunk = max(1, _DIRECT_CHUNK_ELEMENTS // omega.size)
    for start in range(0, x.size, chunk):
        xs = x[start:start + chunk]
        arg = np.multiply.outer(xs, omega)
        arg += phase
        np.cos(arg, out=arg)
        out[start:start + chunk] = arg @ coeff
    return out


def _horner(x: np.ndarray, omega0: float, step: float, coeff, phase) -> np.ndarray:
    """Σ_k coeff_k cos(Ω_k x + φ_k) for Ω_k = Ω_0 + k·step at arbitrary x, by Horner's scheme.

    r = Re[e^{iΩ_0 x} P(z)] with z = e^{i step x} and P(z) = Σ_k c_k z^k, c_k = coeff_k e^{iφ_k};
    |z| = 1, so the recurrence is stable (round-off grows like N·eps). Chunked over x.
    """
    c = coeff * np.exp(1j * phase)
    out = np.empty(x.size)
    chunk = 1 << 16
    for start in range(0, x.size, chunk):
        xs = x[start:start + chunk]
        z = np.exp(1j * step * xs)
        acc = np.full(xs.shape, c[-1])
        for b in c[-2::-1]:
            acc *= z
            acc += b
        out[start:start + chunk] = (np.exp(1j * omega0 * xs) * acc).real
    return out


class _ChirpZ:
    """The chirp-z transform y_k = Σ_{j<n} u_j e^{i θ j k}, k < m, on the unit circle, by
    Bluestein's convolution (j k = (j² + k² − (k − j)²)/2) with numpy's FFT of a length
    L ≥ n + m − 1: y = e^{iθk²/2} · IFFT(FFT(u e^{iθj²/2}) · FFT(e^{−iθ(·)²/2})). Rows of ``u``
    are transformed together (numpy's FFT, no scipy.signal at run time)."""

    def __init__(self, n: int, m: int, theta: float):
        self.n, self.m = n, m
        self.length = 1 << max(1, (n + m - 2).bit_length())
        j = np.arange(max(n, m), dtype=float)
        half = np.exp(0.5j * theta * (j * j))  # j² exact in float64 below 2^53
        self.chirp_in = half[:n]
        self.chirp_out = half[:m]
        kernel = np.zeros(self.length, dtype=complex)
        kernel[:m] = np.conj(half[:m])
        kernel[self.length - n + 1:] = np.conj(half[1:n])[::-1]
        self.kernel_spectrum = np.fft.fft(kernel)

    def __call__(self, u: np.ndarray) -> np.ndarray:
        spectrum = np.fft.fft(u * self.chirp_in, n=self.length, axis=-1)
        spectrum *= self.kernel_spectrum
        return np.fft.ifft(spectrum, axis=-1)[..., :self.m] * self.chirp_out


@functools.lru_cache(maxsize=32)
def _czt_plan(n_harmonics: int, block_len: int, theta: float) -> _ChirpZ:
    """The chirp-z plan depends only on the sizes and the ratio: every wheelset row and every
    derivative order of one run share it (building it dominates a row's cost)."""
    return _ChirpZ(n_harmonics, block_len, theta)


def _czt_row(x0: float, h: float, count: int, omega, step, coeff, phase) -> np.ndarray:
    """Σ_k coeff_k cos(Ω_k x_j + φ_k) at x_j = x0 + j h, Ω_k = Ω_0 + k·step, by chirp-z blocks.

    r_j = Re[ e^{iΩ_0 j h} Σ_k (c_k e^{iΩ_k a}) e^{i k step h j} ] with c_k = coeff_k e^{iφ_k} and a
    the start of the block: a chirp-z transform on the unit circle with ratio w = e^{i step h}.
    """
    out = np.empty(count)
    c = coeff * np.exp(1j * phase)
    block_len = min(count, _CZT_BLOCK)
    transform = _czt_plan(omega.size, block_len, float(step * h))
    j_block = np.arange(block_len)
    carrier = np.exp(1j * omega[0] * h * j_block)
    for start in range(0, count, block_len):
        a = x0 + start * h
        spectrum = transform(c * np.exp(1j * omega * a))
        n = min(block_len, count - start)
        out[start:start + n] = (carrier[:n] * spectrum[:n]).real
    return out


class _SeriesGrid:
    """A series profile's four components and their first two derivatives on the grid
    ``x_k = origin + k h`` (every integer k), evaluated block by block as rows ask for them and
    kept. Block b holds k in [b B, (b + 1) B) with B = 4096, each evaluated alone by one chirp-z
    transform of its 12 series (the same operations whoever asks first), so that a value does not
    depend on which runs came before: a sweep resumed in a fresh process gives the same bits."""

    def __init__(self, profile: "HarmonicProfile", origin: float, h: float):
        self.profile = profile
        self.origin = origin
        self.h = h
        self.blocks: dict[int, np.ndarray] = {}

    @property
    def nbytes(self) -> int:
        return sum(b.nbytes for b in self.blocks.values())

    def take(self, k0: int, out: np.ndarray) -> None:
        """``out[n] = grid[k0 + n, :out.shape[1]]`` for n < len(out) (``out`` a (count, 3 m) view)."""
        count, columns = out.shape
        n = 0
        while n < count:
            k = k0 + n
            b, offset = divmod(k, _CZT_BLOCK)
            block = self.blocks.get(b)
            if block is None:
                block = self.blocks[b] = self._evaluate(b)
            m = min(count - n, _CZT_BLOCK - offset)
            out[n:n + m] = block[offset:offset + m, :columns]
            n += m

    def _evaluate(self, b: int) -> np.ndarray:
        a = self.origin + (b * _CZT_BLOCK) * self.h  # the block's first position
        block = np.zeros((_CZT_BLOCK, 4 * 3))
        for c, name in enumerate(COMPONENTS):
            series = self.profile.harmonics[name]
            if series.omega.size == 0:
                continue
            omega = series.omega
            # d-th derivative of Σ a cos(Ωx + φ) = Re Σ a (iΩ)^d e^{iφ} e^{iΩx}
            base = series.amplitude * np.exp(1j * series.phase)
            coefficients = np.stack([base, base * (1j * omega), base * (-omega * omega)])
            step = series._uniform_step()
            if step is None:  # harmonics off a lattice: the direct sum
                x = a + self.h * np.arange(_CZT_BLOCK)
                for d in range(3):
                    block[:, 3 * c + d] = _direct(x, omega, np.abs(coefficients[d]), np.angle(coefficients[d]))
                continue
            transform = _czt_plan(omega.size, _CZT_BLOCK, float(step * self.h))
            carrier = np.exp(1j * omega[0] * self.h * np.arange(_CZT_BLOCK))
            values = transform(coefficients * np.exp(1j * omega * a)) * carrier
            block[:, 3 * c:3 * c + 3] = values.real.T
        return block


class HarmonicProfile(TrackProfile):
    """Irregularity given by a trigonometric series per component; exact at every position.

    ``harmonics`` maps each component name to a :class:`Harmonics` (missing = zero). Values and
    derivatives are exact: rows of uniformly spaced positions (≥ 32, within 1 nm of a uniform
    grid) use a chirp-z transform in blocks of 4096 positions (cost O((n + N) log)); other
    positions use Horner's scheme on e^{iΔΩx} when the harmonics are equally spaced (as generated)
    and otherwise a direct cosine sum chunked to 4 M position-harmonic pairs at a time.
    ``method`` = "czt", "horner" or "direct" forces one path (for checks).
    """

    def __init__(self, harmonics: dict, x_start: float, x_end: float, dx: float,
                 band=None, spectra=None, source: str = "trigonometric series", period=None):
        unknown = set(harmonics) - set(COMPONENTS)
        if unknown:
            raise InputError(f"HarmonicProfile: unknown component(s) {sorted(unknown)}")
        empty = Harmonics(np.empty(0), np.empty(0), np.empty(0))
        self.harmonics = {c: harmonics.get(c, empty) for c in COMPONENTS}
        self.x_start = float(x_start)
        self.x_end = float(x_end)
        if not self.x_end > self.x_start:
            raise InputError(f"HarmonicProfile: x_end ({x_end}) must exceed x_start ({x_start})")
        self.dx = check_positive(dx, "dx")
        self.band = band
        self.spectra = spectra
        self.source = source
        self.period = period

    def _components(self, x, derivative, method: str = "auto"):
        return np.stack([self.harmonics[c].evaluate(x, derivative, method) for c in COMPONENTS])

    def evaluate_components(self, x, derivative: int = 0, method: str = "auto") -> ComponentValues:
        """As :meth:`TrackProfile.evaluate_components`; ``method``: "auto", "czt", "horner", "direct"."""
        if method not in ("auto", "czt", "horner", "direct"):
            raise InputError(
                f"parameter 'method' must be 'auto', 'czt', 'horner' or 'direct', got {method!r}"
            )
        d = check_derivative(derivative)
        x = self._check_x(x)
        return ComponentValues(*self._components(x, d, method))

    def evaluate(self, x, derivative: int = 0, method: str = "auto") -> RailValues:
        """As :meth:`TrackProfile.evaluate`; ``method``: "auto", "czt", "horner" or "direct"."""
        return self.evaluate_components(x, derivative, method).rails()

    def variance(self) -> dict[str, float]:
        """Mean square of each component over one period of the series (m²)."""
        return {c: h.variance for c, h in self.harmonics.items()}

    def on_grid(self, starts, h: float, count: int, n_components: int = 4) -> np.ndarray:
        """As :meth:`TrackProfile.on_grid`, exact (the series), each grid evaluated once.

        The rows of a run whose starts differ by whole steps h lie on one grid ``x_start + φ + k h``
        (φ in [0, h)): it is evaluated once, in blocks of 4096 points, for all of them, and kept for
        later runs with the same step, as the runs of every speed at a fixed travel per step are
        (dt = 0.05 m / speed). A row is placed on its grid to within 1 nm (step and phase rounded to
        14 digits and 0.1 nm, so that the grid is a function of the row alone); where that is not
        possible the row is evaluated directly."""
        starts, h, count, n_components = check_rows(starts, h, count, n_components)
        self._check_x(np.array([starts.min(), starts.max() + h * (count - 1)]))
        out = np.empty((count, starts.size, 3 * n_components))
        step = float(f"{h:.13e}")  # the grid's step: the run's to 14 digits
        for w, s0 in enumerate(starts):
            k = math.floor((s0 - self.x_start) / step)
            phase = round(s0 - self.x_start - k * step, 10) + 0.0
            if phase >= step:
                k, phase = k + 1, round(phase - step, 10) + 0.0
            drift = abs(self.x_start + phase + k * step - s0) + abs(h - step) * count
            if drift > _UNIFORM_TOLERANCE_M:  # pragma: no cover - a row far from any grid (huge h or count)
                out[:, w, :] = TrackProfile.on_grid(self, [s0], h, count, n_components)[:, 0, :]
                continue
            self._grid(step, phase).take(k, out[:, w, :])
        return out

    def _grid(self, step: float, phase: float) -> _SeriesGrid:
        grids = self.__dict__.get("_grids")
        if grids is None:
            grids = self._grids = {}
            weakref.finalize(self, _forget_grids, id(self))
        key = (step, phase)
        grid = grids.get(key)
        if grid is None:
            grid = grids[key] = _SeriesGrid(self, self.x_start + phase, step)
        _GRID_USE[(id(self), key)] = grids
        _GRID_USE.move_to_end((id(self), key))
        _trim_grids(keep=(id(self), key))
        return grid


#: Bytes of evaluated grids kept over all profiles of the process (the least recently used grid
#: goes first): one run of an 8-car train over 3 x 32 m at 0.05 m per step uses about 4 MB, so a
#: sweep worker keeps the grids of about 30 samples at every speed of that step.
GRID_CACHE_BYTES = 128 << 20
_GRID_USE: "OrderedDict[tuple, dict]" = OrderedDict()  # (profile id, grid key) -> the profile's grids


def _trim_grids(keep) -> None:
    total = sum(grids[key].nbytes for (_, key), grids in _GRID_USE.items() if key in grids)
    while total > GRID_CACHE_BYTES and len(_GRID_USE) > 1:
        (owner, key), grids = next(iter(_GRID_USE.items()))
        if (owner, key) == keep:  # pragma: no cover - the grid in use is the most recent one
            break
        del _GRID_USE[(owner, key)]
        dropped = grids.pop(key, None)
        total -= 0 if dropped is None else dropped.nbytes


def _forget_grids(owner: int) -> None:
    for entry in [e for e in _GRID_USE if e[0] == owner]:
        del _GRID_USE[entry]


# ---------------------------------------------------------------------------------------------
# sampled (spline) profile
# ---------------------------------------------------------------------------------------------
class SampledProfile(TrackProfile):
    """Irregularity known at positions ``x``, interpolated by an interpolating B-spline.

    ``components`` has shape ``(4, len(x))`` in the order vertical, cross_level, alignment, gauge
    (m). ``degree`` 5 (default) gives a C⁴ interpolant, 3 a C² one (not-a-knot end conditions);
    the returned values, slopes and curvatures are those of this interpolant, exactly.
    """

    def __init__(self, x, components, dx: float | None = None, band=None, degree: int = 5,
                 source: str = "sampled profile", spectra=None):
        x = np.ascontiguousarray(x, dtype=float)
        comps = np.ascontiguousarray(components, dtype=float)
        if x.ndim != 1 or x.size < 8:
            raise InputError(f"{source}: positions must be a 1-D array of at least 8 values")
        if comps.shape != (4, x.size):
            raise InputError(f"{source}: components must have shape (4, {x.size}), got {comps.shape}")
        if not np.all(np.isfinite(x)) or not np.all(np.isfinite(comps)):
            raise InputError(f"{source}: positions and values must be finite (no NaN)")
        if np.any(np.diff(x) <= 0.0):
            raise InputError(f"{source}: positions must be strictly increasing")
        if degree not in (3, 5):
            raise InputError(f"parameter 'degree' must be 3 or 5, got {degree!r}")
        self.x = x
        self.values = comps
        self.x_start = float(x[0])
        self.x_end = float(x[-1])
        self.dx = float(np.median(np.diff(x))) if dx is None else check_positive(dx, "dx")
        self.band = band
        self.degree = degree
        self.source = source
        self.spectra = spectra
        from scipy import interpolate  # here, not at import: scipy.interpolate costs start-up

        spline = interpolate.make_interp_spline(x, comps.T, k=degree)
        self._splines = (spline, spline.derivative(1), spline.derivative(2))

    @classmethod
    def from_rails(cls, x, z_left, z_right, y_left, y_right, **kwargs) -> "SampledProfile":
        """A profile from per-rail arrays on positions ``x`` (m)."""
        comps = components_from_rails(z_left, z_right, y_left, y_right).as_array()
        return cls(x, comps, **kwargs)

    @classmethod
    def from_components(cls, x, vertical, cross_level, alignment, gauge, **kwargs) -> "SampledProfile":
        """A profile from component arrays on positions ``x`` (m)."""
        return cls(x, np.stack([np.asarray(t, dtype=float) for t in
                                (vertical, cross_level, alignment, gauge)]), **kwargs)

    def _components(self, x, derivative):
        values = self._splines[derivative](x)  # shape x.shape + (4,)
        return np.moveaxis(values, -1, 0)


# ---------------------------------------------------------------------------------------------
# fade-in / fade-out
# ---------------------------------------------------------------------------------------------
def _smoothstep(t: np.ndarray, derivative: int) -> np.ndarray:
    """Quintic smoothstep s(t) = t³(10 − 15t + 6t²) on [0, 1] (0 before, 1 after) and its t-derivatives.

    s', s'' vanish at both ends, so a profile multiplied by it keeps continuous r' and r''.
    """
    tc = np.clip(t, 0.0, 1.0)
    inside = (t > 0.0) & (t < 1.0)
    if derivative == 0:
        return tc**3 * (10.0 - 15.0 * tc + 6.0 * tc**2)
    if derivative == 1:
        return np.where(inside, 30.0 * tc**2 * (1.0 - tc) ** 2, 0.0)
    return np.where(inside, 60.0 * tc * (1.0 - tc) * (1.0 - 2.0 * tc), 0.0)


class TaperedProfile(TrackProfile):
    """A profile multiplied by a C² window w(x): 0 → 1 over ``ramp_in``, 1 → 0 over ``ramp_out``.

    The window is the quintic smoothstep of the position inside each ramp (``(x_a, x_b)`` with
    ``x_a < x_b``); before ``x_a`` the profile is exactly zero and between the ramps it equals the
    base profile. Derivatives follow the product rule, ``(w r)' = w' r + w r'`` and
    ``(w r)'' = w'' r + 2 w' r' + w r''``, exactly.
    """

    def __init__(self, base: TrackProfile, ramp_in=None, ramp_out=None):
        if not isinstance(base, TrackProfile):
            raise InputError("TaperedProfile: 'base' must be a TrackProfile")
        self.base = base
        self.ramp_in = self._check_ramp(ramp_in, "ramp_in", base)
        self.ramp_out = self._check_ramp(ramp_out, "ramp_out", base)
        if self.ramp_in and self.ramp_out and self.ramp_out[0] < self.ramp_in[1]:
            raise InputError(
                f"parameter 'ramp_out' = {self.ramp_out} must start after 'ramp_in' = {self.ramp_in} ends"
            )
        self.x_start, self.x_end, self.dx = base.x_start, base.x_end, base.dx
        self.band, self.spectra = base.band, base.spectra
        self.source = f"{base.source}, tapered"

    @staticmethod
    def _check_ramp(ramp, name, base):
        if ramp is None:
            return None
        try:
            a, b = (float(v) for v in ramp)
        except (TypeError, ValueError):
            raise InputError(f"parameter {name!r} must be a pair (x_a, x_b) in m, got {ramp!r}") from None
        if not (math.isfinite(a) and math.isfinite(b) and a < b):
            raise InputError(f"parameter {name!r} = ({a}, {b}) m: expected x_a < x_b, both finite")
        return (a, b)

    def window(self, x, derivative: int = 0) -> np.ndarray:
        """The window w(x) or its derivative (1/m^d)."""
        x = np.asarray(x, dtype=float)
        d = check_derivative(derivative)
        w = [np.ones_like(x), np.zeros_like(x), np.zeros_like(x)]
        for ramp, sign in ((self.ramp_in, 1.0), (self.ramp_out, -1.0)):
            if ramp is None:
                continue
            a, b = ramp
            t = (x - a) / (b - a)
            f = [_smoothstep(t, k) / (b - a) ** k for k in range(3)]
            if sign < 0:  # fade-out: 1 − s
                f = [1.0 - f[0], -f[1], -f[2]]
            # product of the two ramps (they do not overlap, but the product rule keeps it exact)
            w = [w[0] * f[0], w[1] * f[0] + w[0] * f[1], w[2] * f[0] + 2 * w[1] * f[1] + w[0] * f[2]]
        return w[d]

    def _components(self, x, derivative):
        w = [self.window(x, k) for k in range(derivative + 1)]
        r = [self.base._components(x, k) for k in range(derivative + 1)]
        if derivative == 0:
            return w[0] * r[0]
        if derivative == 1:
            return w[1] * r[0] + w[0] * r[1]
        return w[2] * r[0] + 2.0 * w[1] * r[1] + w[0] * r[2]
