"""Closed-form track profiles: piecewise-linear geometry with rounded kinks and local defects.

References (independent of the code under test):
- the cosine dip of a dipped weld, z = -d/2 (1 - cos(2π(x - x0)/λ)) over [x0, x0 + λ], and its
  derivatives, written out here by hand (W. Zhai, Vehicle–Track Coupled Dynamics, Springer 2020,
  the cosine model of local vertical defects);
- the parabolic vertical curve of highway and railway design (AASHTO, A Policy on Geometric Design
  of Highways and Streets, 2018, §3.4.6): over a curve of length L joining grades g1 and g2 the
  curvature is (g2 - g1)/L = 1/R and the curve passes the intersection of the grades at the middle
  ordinate e = (g2 - g1) L / 8;
- the response of a sprung mass running over a rigid rail with the analytic dip, integrated by
  scipy's solve_ivp (an explicit Runge–Kutta method, not the package's Newmark integrator).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import trainbridge as tb
from trainbridge.errors import InputError
from trainbridge.irregularity import (
    CompositeProfile,
    DippedWeld,
    PiecewiseLinearProfile,
    RailJoint,
    SampledProfile,
    generate_profile,
    spectrum_set,
)
from tolerances import ROUND_OFF


def cosine_dip(x, x0, d, lam):
    """The published form and its derivatives (by hand), zero outside [x0, x0 + λ]."""
    k = 2 * math.pi / lam
    inside = (x >= x0) & (x <= x0 + lam)
    z = -d / 2 * (1 - np.cos(k * (x - x0)))
    dz = -d / 2 * k * np.sin(k * (x - x0))
    ddz = -d / 2 * k * k * np.cos(k * (x - x0))
    return [np.where(inside, f, 0.0) for f in (z, dz, ddz)]


# ---------------------------------------------------------------------------------------------
# value, slope, curvature against closed forms
# ---------------------------------------------------------------------------------------------
def test_dipped_weld_matches_the_cosine_form_and_its_derivatives():
    weld = DippedWeld(x=40.0, depth=0.002, length=1.0)
    x = np.linspace(38.0, 42.0, 4001)
    expected = cosine_dip(x, 39.5, 0.002, 1.0)
    for d in range(3):
        got = weld.evaluate_components(x, d)
        # the same closed form evaluated in another arrangement: round-off only (1e-12 of the scale)
        scale = np.max(np.abs(expected[d]))
        np.testing.assert_allclose(got.vertical, expected[d], rtol=0, atol=ROUND_OFF * scale)
        np.testing.assert_array_equal(got.cross_level, 0.0)
    assert weld.value(40.0) == pytest.approx(-0.002, rel=1e-15)


def test_defect_on_one_rail_is_half_vertical_and_full_cross_level():
    """docs/conventions.md: z_left = vertical + cross_level/2, z_right = vertical - cross_level/2."""
    x = np.linspace(39.0, 41.0, 201)
    for rail, (zl, zr) in {"left": (1, 0), "right": (0, 1), "both": (1, 1)}.items():
        rails = DippedWeld(40.0, 0.003, 0.8, rail=rail).evaluate(x, 2)
        ref = cosine_dip(x, 39.6, 0.003, 0.8)[2]
        np.testing.assert_allclose(rails.z_left, zl * ref, atol=ROUND_OFF)  # round-off of the same form
        np.testing.assert_allclose(rails.z_right, zr * ref, atol=ROUND_OFF)


def test_rounded_kink_has_curvature_one_over_radius_and_the_vertical_curve_middle_ordinate():
    """A ramp of slope 1/500 from x = 10 m, rounded with R = 2000 m: L = R Δs = 4 m, z'' = 1/R inside
    the transition, zero outside; middle ordinate e = Δs L / 8 at the kink (AASHTO §3.4.6)."""
    R, s = 2000.0, 1.0 / 500.0
    ramp = PiecewiseLinearProfile([[10.0, 0.0], [60.0, 50.0 * s], [200.0, 50.0 * s]], radius=R)
    L = R * s
    x = np.linspace(5.0, 15.0, 10001)
    curvature = ramp.value(x, 2)
    inside = np.abs(x - 10.0) < L / 2 - 1e-9
    outside = np.abs(x - 10.0) > L / 2 + 1e-9
    np.testing.assert_allclose(curvature[inside], 1.0 / R, rtol=1e-14)  # a constant: round-off only
    np.testing.assert_array_equal(curvature[outside], 0.0)
    assert ramp.value(10.0) == pytest.approx(s * L / 8.0, rel=ROUND_OFF)
    # at the kink itself the parabola's slope is the mean of the grades (both sides of round-off)
    for xk in (10.0, np.nextafter(10.0, 0.0), np.nextafter(10.0, 20.0)):
        assert ramp.value(xk, 1) == pytest.approx(s / 2.0, rel=1e-9)
    # the kink at x = 60 m bends the other way with the same radius
    assert ramp.value(60.0, 2) == pytest.approx(-1.0 / R, rel=ROUND_OFF)
    # outside the transitions the profile is the polyline itself
    np.testing.assert_allclose(ramp.value(np.array([20.0, 40.0, 100.0])), [10 * s, 30 * s, 50 * s], rtol=1e-14)
    np.testing.assert_allclose(ramp.value(np.array([20.0, 40.0, 100.0]), 1), [s, s, 0.0], rtol=1e-14)


def test_slope_and_curvature_are_the_derivatives_of_the_value():
    """Central differences of z (independent of the code's derivative formulas) agree with z' and
    z'' everywhere away from the curvature jumps. With h = 1e-4 m the truncation error of the slope
    quotient is h² max|z'''| / 6 <= 1.3e-8 (the 0.2 m short cosine, the steepest), hence 5e-8; that
    of the curvature quotient h² max|z''''| / 12 is 2e-7 and its round-off 1e-16 |z| / h² ≈ 1e-10,
    hence 2e-4 (1/m) on curvatures up to 0.5 1/m; the parabolas have no truncation error at all."""
    h = 1e-4
    profiles = [PiecewiseLinearProfile([[0, 0], [3, 0.004], [5, 0.004], [9, -0.002]], rounding=0.6),
                DippedWeld(4.0, 0.002, 1.2), RailJoint(4.0, 0.002, 1.0, shape="angle", rounding=0.2),
                RailJoint(4.0, 0.0015, 1.0, shape="double_cosine", short_depth=0.0005, short_length=0.2)]
    x = np.linspace(-1.0, 10.0, 2201) + 1.234e-5  # off the transition edges
    for p in profiles:
        z = lambda y: p.value(y)  # noqa: E731
        # away from the finite jumps of z'' (within h of one the difference quotients mix the sides)
        jumps = _curvature_jumps(p)
        far = np.min(np.abs(x[:, None] - jumps[None, :]), axis=1) > 2 * h
        assert far.sum() > 2000
        slope_fd = (z(x + h) - z(x - h)) / (2 * h)
        np.testing.assert_allclose(p.value(x, 1)[far], slope_fd[far], rtol=0, atol=5e-8)
        curvature_fd = (z(x + h) - 2 * z(x) + z(x - h)) / h**2
        np.testing.assert_allclose(p.value(x, 2)[far], curvature_fd[far], rtol=0, atol=2e-4)


def _curvature_jumps(p) -> np.ndarray:
    if isinstance(p, PiecewiseLinearProfile) or getattr(p, "form", None) == "angle":
        line = p._line
        return np.concatenate([line.kx - line.kl / 2, line.kx + line.kl / 2])
    edges = [p.x - p.length / 2, p.x + p.length / 2]
    if getattr(p, "form", None) == "double_cosine":
        edges += [p.x - p.short_length / 2, p.x + p.short_length / 2]
    return np.asarray(edges)


def test_piecewise_linear_profile_does_not_overshoot_but_a_spline_through_the_points_does():
    """A 5 mm step over 0.5 m between flat runs: max |z| is the points' max (the transitions stay
    between the lines); the degree-5 spline through the same points (SampledProfile) overshoots,
    which is what this profile type is for."""
    pts = [[0.0, 0.0], [10.0, 0.0], [10.5, 0.005], [20.0, 0.005], [20.5, 0.0], [30.0, 0.0]]
    step = PiecewiseLinearProfile(pts, rounding=0.2)
    x = np.linspace(-5.0, 35.0, 400001)
    z = step.value(x)
    assert z.max() == pytest.approx(0.005, abs=1e-15)
    assert z.min() == pytest.approx(0.0, abs=1e-15)
    fine = np.array(pts)
    xs = np.concatenate([np.arange(0.0, 10.0, 0.5), [10.0, 10.5], np.arange(11.0, 20.0, 0.5), [20.0, 20.5],
                         np.arange(21.0, 30.01, 0.5)])
    spline = SampledProfile.from_components(xs, np.interp(xs, fine[:, 0], fine[:, 1]), 0 * xs, 0 * xs, 0 * xs)
    xin = np.linspace(0.0, 30.0, 30001)
    assert spline.evaluate_components(xin).vertical.max() > 0.005 * 1.02  # the spline's overshoot, > 2 %


# ---------------------------------------------------------------------------------------------
# a vehicle over the profiles against an independent ODE solution
# ---------------------------------------------------------------------------------------------
M_SPRUNG, K, C, M_WHEEL = 500.0, 2.0e6, 2.0e3, 300.0  # kg, N/m, N s/m, kg: a 10 Hz mass on a wheel


def _ode_reference(r, r_dot, t_end):
    """m y'' = -k (y - r(t)) - c (y' - r'(t)), y(0) = y'(0) = 0 (static equilibrium on level track)."""
    def rhs(t, s):
        y, v = s
        return [v, -(K * (y - r(t)) + C * (v - r_dot(t))) / M_SPRUNG]

    return solve_ivp(rhs, (0.0, t_end), [0.0, 0.0], method="DOP853", rtol=1e-11, atol=1e-14, dense_output=True)


@pytest.mark.parametrize("case", ["dipped_weld", "rounded_step"])
def test_sprung_mass_over_the_profile_matches_solve_ivp(case):
    """A sprung mass with an unsprung (wheel) mass on rigid track at 20 m/s over (a) a 2 mm dipped
    weld over 1 m, (b) a 3 mm step over 1 m with 0.3 m roundings. The sprung mass's acceleration is
    compared with solve_ivp of the ODE driven by the analytic profile, and the wheel load with
    Newton's law for the whole vehicle, P(t) - P(0) = m ÿ + m_w r̈ with r̈ = V² z'' — which checks that
    the curvature reaches the vehicle. Tolerance 0.3 % of the peak: the Newmark average-acceleration
    rule at dt = 2e-5 s has a period error (ω dt)²/12 ≈ 1e-5 at the 20-50 Hz content of the
    excitation, the rest is the difference between the integrators' interpolation at the kinks."""
    V, dt, x_front = 20.0, 2.0e-5, 0.0
    if case == "dipped_weld":
        profile = DippedWeld(x=5.0, depth=0.002, length=1.0)
        x0, lam, d = 4.5, 1.0, 0.002
        zeta = lambda x: cosine_dip(np.asarray(x, float), x0, d, lam)  # noqa: E731
    else:
        pts = [[4.0, 0.0], [5.0, 0.003]]
        profile = PiecewiseLinearProfile(pts, rounding=0.3)
        s, L = 0.003, 0.3

        def zeta(x):  # the step written out: parabolas of curvature ±s/L around x = 4 and x = 5
            x = np.asarray(x, float)
            z = np.where(x < 4.0, 0.0, np.where(x < 5.0, s * (x - 4.0), 0.003))
            dz = np.where((x >= 4.0) & (x < 5.0), s, 0.0)
            ddz = np.zeros_like(x)
            for xk, ds in ((4.0, s), (5.0, -s)):
                t = x - xk + L / 2
                inside = (t >= 0) & (t <= L)
                u = np.where(t < L / 2, t, L - t)
                z = z + np.where(inside, ds / (2 * L) * u * u, 0.0)
                dz = dz + np.where(inside, ds / L * np.where(t < L / 2, t, t - L), 0.0)
                ddz = np.where(inside, ds / L, ddz)
            return [z, dz, ddz]
    t_end = 0.5
    n = int(round(t_end / dt))
    vehicle = tb.Vehicle.sprung_masses(offsets=[0.0], sprung_mass=M_SPRUNG, stiffness=K, damping=C,
                                       unsprung_mass=M_WHEEL, name="quarter car")
    e = vehicle.rigid_track_excitation(V, dt, n, profile=profile, x_front=x_front)
    out = vehicle.run(e, V, dt)
    t = dt * np.arange(n + 1)
    ref = _ode_reference(lambda tt: zeta(V * tt)[0], lambda tt: V * zeta(V * tt)[1], t_end)
    y, v = ref.sol(t)
    accel_ref = -(K * (y - zeta(V * t)[0]) + C * (v - V * zeta(V * t)[1])) / M_SPRUNG
    accel = out.a[:, 0]
    peak = np.max(np.abs(accel_ref))
    assert peak > 1.0  # the excitation is felt (m/s²)
    np.testing.assert_allclose(accel, accel_ref, rtol=0, atol=3e-3 * peak)
    wheel_load = out.forces[:, 0, 0] + out.forces[:, 0, 1]
    expected = M_SPRUNG * accel_ref + M_WHEEL * V**2 * zeta(V * t)[2]
    np.testing.assert_allclose(wheel_load - wheel_load[0], expected, rtol=0,
                               atol=3e-3 * np.max(np.abs(expected)))


# ---------------------------------------------------------------------------------------------
# sums with random irregularities
# ---------------------------------------------------------------------------------------------
@pytest.mark.slow  # 7 s in the full suite on the loaded 2-core machine (load ~7)
def test_sum_with_a_spectrum_sample_adds_values_slopes_and_curvatures_on_every_path():
    sample = generate_profile(spectrum_set("german_low"), length=200.0, dx=0.25, seed=3)
    weld = DippedWeld(60.0, 0.002, 1.0, rail="right")
    ramp = PiecewiseLinearProfile([[80.0, 0.0], [90.0, 0.01]], rounding=1.0)
    total = sample + weld + ramp
    assert isinstance(total, CompositeProfile) and len(total.parts) == 3
    assert (total.x_start, total.x_end) == (sample.x_start, sample.x_end)
    starts = np.array([55.0, 57.5])
    h, count = 0.01, 4000
    grid = total.on_grid(starts, h, count, 3)
    x = starts[None, :] + h * np.arange(count)[:, None]
    for d in range(3):
        parts = sum(p.evaluate_components(x, d).as_array() for p in (sample, weld, ramp))
        scale = np.max(np.abs(parts[:3]))
        np.testing.assert_allclose(grid[:, :, d::3], np.moveaxis(parts[:3], 0, -1), rtol=0, atol=1e-9 * scale)
        np.testing.assert_allclose(total.evaluate_components(x, d).as_array(), parts, rtol=0, atol=1e-9 * scale)
    with pytest.raises(InputError, match="outside the profile extent 0–200 m"):
        total.evaluate(np.array([sample.x_end + 1.0]))  # the sample's extent still bounds the sum


# ---------------------------------------------------------------------------------------------
# bad values
# ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("make, message", [
    (lambda: DippedWeld(40.0, 0.002, -1.0), "'length' must be > 0"),
    (lambda: DippedWeld(40.0, 0.0, 1.0), "'depth' must be > 0"),
    (lambda: DippedWeld(40.0, 0.002, 1.0, rail="middle"), "'rail' must be one of"),
    (lambda: DippedWeld(float("nan"), 0.002, 1.0), "'x' must be finite"),
    (lambda: RailJoint(40.0, 0.002, 1.0, shape="square"), "'shape' must be one of"),
    (lambda: RailJoint(40.0, 0.002, 1.0, shape="angle", rounding=0.8), "exceeds half the length"),
    (lambda: RailJoint(40.0, 0.002, 1.0, shape="double_cosine"), "needs 'short_depth'"),
    (lambda: RailJoint(40.0, 0.002, 1.0, shape="double_cosine", short_depth=1e-3, short_length=2.0),
     "'short_length' = 2 m exceeds"),
    (lambda: PiecewiseLinearProfile([[0, 0], [10, 0.01], [10, 0.02]], rounding=1.0),
     "point 3 .x = 10 m. does not come after point 2"),
    (lambda: PiecewiseLinearProfile([[0, 0], [10, 0.01]]), "no rounding"),
    (lambda: PiecewiseLinearProfile([[0, 0], [1, 0.01], [2, 0.0]], rounding=1.5), "overlap"),
    (lambda: PiecewiseLinearProfile([[0, 0], [10, 0.01]], rounding=1.0, radius=100.0), "not both"),
    (lambda: PiecewiseLinearProfile([[0, 0]], rounding=1.0), "at least two"),
    (lambda: PiecewiseLinearProfile([[0, 0], [1, float("inf")]], rounding=0.1), "point 2 .* is not finite"),
])
def test_bad_values_are_input_errors_naming_the_problem(make, message):
    with pytest.raises(InputError, match=message):
        make()


def test_level_polyline_needs_no_rounding():
    flat = PiecewiseLinearProfile([[0.0, 0.001], [10.0, 0.001]])
    np.testing.assert_array_equal(flat.value(np.array([-5.0, 5.0, 50.0])), 0.001)
    np.testing.assert_array_equal(flat.value(np.array([-5.0, 5.0, 50.0]), 2), 0.0)
