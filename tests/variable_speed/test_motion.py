"""trainbridge.motion: the kinematics against their closed forms (x = v0 t + a t²/2, the speed
integrated numerically) and the input checks."""

import numpy as np
import pytest
from scipy import integrate

from trainbridge.errors import InputError
from trainbridge.motion import ConstantAcceleration, ConstantSpeed, SpeedProfile, as_motion, check_longitudinal_force
from tolerances import ROUND_OFF


def test_constant_acceleration_is_the_uniformly_accelerated_motion():
    """x = v0 t + a t²/2, v = v0 + a t (elementary kinematics) until final_speed, then constant."""
    m = ConstantAcceleration(20.0, 1.5, final_speed=30.0)
    t = np.linspace(0.0, 10.0, 101)
    t1 = 10.0 / 1.5  # reaches 30 m/s
    x1 = 20.0 * t1 + 0.75 * t1**2
    expected = np.where(t < t1, 20.0 * t + 0.75 * t**2, x1 + 30.0 * (t - t1))
    np.testing.assert_allclose(m.position(t), expected, rtol=1e-14, atol=ROUND_OFF)  # rounding only
    np.testing.assert_allclose(m.speed(t), np.minimum(20.0 + 1.5 * t, 30.0), rtol=1e-15)
    np.testing.assert_array_equal(m.acceleration(t), np.where(t < t1, 1.5, 0.0))


def test_a_braking_train_stops_and_stays():
    """Braking at 2 m/s² from 50 m/s: stops after 25 s and 625 m (v0²/2a) and stays there."""
    m = ConstantAcceleration(50.0, -2.0)
    assert m.stops
    t = np.array([0.0, 10.0, 25.0, 40.0, 100.0])
    np.testing.assert_allclose(m.position(t), [0.0, 400.0, 625.0, 625.0, 625.0], rtol=1e-15)
    np.testing.assert_array_equal(m.speed(t), [50.0, 30.0, 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(m.acceleration(t), [-2.0, -2.0, 0.0, 0.0, 0.0])
    assert m.time_at(625.0) == pytest.approx(25.0, rel=ROUND_OFF)
    assert np.isinf(m.time_at(625.5))


def test_speed_profile_position_is_the_integral_of_its_speed():
    """The position equals the numerical integral (scipy quad, tol 1e-12) of the speed."""
    p = SpeedProfile([0.0, 4.0, 9.0, 12.0], [30.0, 20.0, 20.0, 35.0])
    for t in (0.0, 1.3, 4.0, 7.7, 11.9, 15.0):
        ref, _ = integrate.quad(lambda s: float(p.speed(s)), 0.0, t, points=[4.0, 9.0, 12.0], epsabs=1e-12)
        assert float(p.position(t)) == pytest.approx(ref, rel=1e-11, abs=1e-10)
    np.testing.assert_allclose(p.acceleration([0.0, 3.9, 4.0, 10.0, 12.0]), [-2.5, -2.5, 0.0, 5.0, 0.0])
    np.testing.assert_allclose(p.time_at(p.position([0.5, 6.0, 11.0, 14.0])), [0.5, 6.0, 11.0, 14.0], rtol=ROUND_OFF)


def test_constant_speed_and_as_motion():
    m = ConstantSpeed(25.0)
    assert m.is_constant and m.constant_speed == 25.0
    np.testing.assert_array_equal(m.position([0.0, 2.0]), [0.0, 50.0])
    assert as_motion(25.0) == m
    assert as_motion(None, ConstantAcceleration(10.0, 0.0)).is_constant
    assert SpeedProfile([0.0, 1.0], [10.0, 10.0]).constant_speed == 10.0


@pytest.mark.parametrize("make, match", [
    (lambda: ConstantSpeed(0.0), "speed must be > 0"),
    (lambda: ConstantSpeed(300.0), "km/h given as m/s"),
    (lambda: ConstantSpeed("fast"), "must be a number"),
    (lambda: ConstantAcceleration(0.0, -1.0), "initial_speed must be > 0"),
    (lambda: ConstantAcceleration(10.0, 1.0, final_speed=5.0), "must be above initial_speed"),
    (lambda: ConstantAcceleration(10.0, -1.0, final_speed=12.0), "must be below initial_speed"),
    (lambda: ConstantAcceleration(10.0, 36.0), "beyond"),
    (lambda: ConstantAcceleration(10.0, float("nan")), "finite"),
    (lambda: SpeedProfile([1.0, 2.0], [10.0, 12.0]), "start at 0"),
    (lambda: SpeedProfile([0.0, 2.0, 2.0], [10.0, 12.0, 13.0]), "increase strictly"),
    (lambda: SpeedProfile([0.0, 2.0], [10.0]), "same, non-zero length"),
    (lambda: SpeedProfile([0.0, 2.0], [10.0, -1.0]), r"speeds\[1\]"),
    (lambda: SpeedProfile([0.0, 1.0], [0.0, 0.0]), "never moves"),
    (lambda: SpeedProfile([0.0, 1.0], [10.0, 40.0]), "beyond"),
    (lambda: as_motion(10.0, ConstantSpeed(10.0)), "either speed or motion"),
    (lambda: as_motion(None, "fast"), "motion must be"),
    (lambda: check_longitudinal_force("yes"), "'ignore', 'include'"),
])
def test_bad_input_is_named(make, match):
    with pytest.raises(InputError, match=match):
        make()
