"""The vehicle integrator at a speed that changes per step (PassOptions::speeds).

References: (1) the vertical equations of a rail vehicle hold no speed (the creep terms 2 f22 / V
act laterally only: Kalker's linear theory, Garg & Dukkipati 1984, Dynamics of Railway Vehicle
Systems, ch. 4), so the vertical response to a given rail excitation is the constant-speed
integrator's at any speed; (2) at a speed held constant, or after a speed change, the pass must
be the constant-speed integrator rebuilt at that speed (creep damping 2 f22 / V); (3) the
static load transfer m a h / L of a rigid body accelerated with a, its CG at height h above
the rail and supported L apart (statics, e.g. Meriam & Kraige, Engineering Mechanics: Dynamics,
rigid-body plane motion, a car accelerating)."""

import numpy as np
import pytest

import trainbridge as tb

DT = 1e-3


def car():
    return tb.Train.from_library("ice3_8car").vehicles[0]


def harmonic_excitation(vehicle, x_front, v, a, channel, amplitude=2e-3, wavelength=17.0):
    """Rail excitation (n_samples, n_wheelsets, 9): a harmonic rail r(x) = A sin(k x) in the
    triplet ``channel`` (0 vertical, 6 lateral) with its total time derivatives at a speed that
    changes: r' = A k cos(k x) x', r'' = -A k² sin(k x) x'² + A k cos(k x) x''."""
    k = 2 * np.pi / wavelength
    x = x_front[:, None] - vehicle.wheelset_offsets[None, :]
    e = np.zeros(x.shape + (9,))
    e[:, :, channel] = amplitude * np.sin(k * x)
    e[:, :, channel + 1] = amplitude * k * np.cos(k * x) * v[:, None]
    e[:, :, channel + 2] = (-amplitude * k * k * np.sin(k * x) * v[:, None] ** 2
                            + amplitude * k * np.cos(k * x) * a[:, None])
    return e


def braking(n=3001, v0=70.0, a=-1.2):
    t = np.arange(n) * DT
    return v0 * t + 0.5 * a * t * t, v0 + a * t, np.full(n, a)


def test_vertical_response_does_not_depend_on_the_speed():
    """Reference (1): braking from 252 km/h at 1.2 m/s² over a vertical harmonic rail, the
    variable-speed pass equals the constant-speed integrator's (at 50 m/s, any speed) to 1e-9 of
    the static wheel load (rounding of two algebraically equal step formulas)."""
    v = car()
    x, speed, acc = braking()
    e = harmonic_excitation(v, x, speed, acc, channel=0)
    variable = v.run(e, None, DT, speeds=speed, accelerations=acc)
    constant = v.run(e, 50.0, DT)
    p0 = v.static_wheel_loads.max()
    np.testing.assert_allclose(variable.forces, constant.forces, rtol=0, atol=1e-9 * p0)
    assert np.ptp(variable.forces[:, 0, 0]) > 1e-3 * p0  # the rail does excite it


@pytest.mark.parametrize("speed", [20.0, 55.0, 83.0])
def test_creep_terms_at_a_held_speed_are_the_rebuilt_integrators(speed):
    """Reference (2): speeds all equal to V through the variable path (terms rebuilt from the
    split C0 + C1 / V every step) against the integrator built at V; lateral rail, where the creep
    damping 2 f22 / V acts. 1e-8 of the peak lateral force (rounding of the split)."""
    v = car()
    n = 2001
    t = np.arange(n) * DT
    x, speeds, acc = speed * t, np.full(n, speed), np.zeros(n)
    e = harmonic_excitation(v, x, speeds, acc, channel=6)
    variable = v.run(e, None, DT, speeds=speeds, accelerations=acc)
    constant = v.run(e, speed, DT)
    peak = np.abs(constant.forces[:, :, 2:]).max()
    assert peak > 1e2  # lateral creep forces of hundreds of N and more
    np.testing.assert_allclose(variable.forces, constant.forces, rtol=0, atol=1e-8 * peak)


def test_after_a_speed_change_the_pass_is_the_integrator_of_the_new_speed():
    """Reference (2): 30 m/s for 1 s, then 75 m/s (a step change of the creep damping 2 f22 / V by
    2.5x): from the state at the change on, the pass equals the integrator built at 75 m/s and
    started from that state (1e-8 of the peak lateral force); and it differs from the one built
    at 30 m/s by far more (the 1/V change is seen)."""
    v = car()
    n, n_switch = 2501, 1000
    speeds = np.where(np.arange(n) < n_switch, 30.0, 75.0)
    x = np.concatenate(([0.0], np.cumsum(0.5 * (speeds[1:] + speeds[:-1]) * DT)))
    e = harmonic_excitation(v, x, speeds, np.zeros(n), channel=6)
    variable = v.run(e, None, DT, speeds=speeds)
    tail = e[n_switch:]
    state = dict(initial="given", u0=variable.u[n_switch], v0=variable.v[n_switch])
    fast, slow = v.run(tail, 75.0, DT, **state), v.run(tail, 30.0, DT, **state)
    peak = np.abs(fast.forces[:, :, 2:]).max()
    np.testing.assert_allclose(variable.forces[n_switch:], fast.forces, rtol=0, atol=1e-8 * peak)
    assert np.abs(slow.forces[:, :, 2:] - fast.forces[:, :, 2:]).max() > 1e-2 * peak


def test_longitudinal_inertia_transfers_m_a_h_over_l_between_the_wheelsets():
    """Reference (3), a four-axle car accelerating at +1.0 m/s² on smooth rigid track: the car
    body's moment m_c h_c a shifts m_c h_c a / (2 l_c) from the front to the rear bogie (half to
    each of its wheelsets), each bogie's m_t h_t a / (2 l_t) from its front to its rear wheelset.
    The car starts in that loaded equilibrium and stays in it: every sample within 1e-9 of the
    static wheel load. Without the option nothing moves."""
    v = car()
    a = 1.0
    n = 501
    bodies = {b["name"]: b for b in v.bodies}
    body, b1, b2 = bodies["car_body"], bodies["bogie_1"], bodies["bogie_2"]
    off = v.wheelset_offsets
    l_c = 0.5 * (b2["offset"] - b1["offset"])
    l_t = 0.5 * (off[1] - off[0])
    car_share = body["mass"] * body["height"] * a / (2 * l_c) / 2  # per wheelset of a bogie
    bogie_share = b1["mass"] * b1["height"] * a / (2 * l_t)
    expected = np.array([-car_share - bogie_share, -car_share + bogie_share,
                         car_share - bogie_share, car_share + bogie_share])
    speeds = 40.0 + a * np.arange(n) * DT
    e = np.zeros((n, v.n_wheelsets, 9))
    r = v.run(e, None, DT, speeds=speeds, accelerations=np.full(n, a), longitudinal_force="include")
    change = r.forces[:, :, 0] + r.forces[:, :, 1] - v.static_wheel_loads.sum(axis=1)[None, :]
    np.testing.assert_allclose(change, np.broadcast_to(expected, change.shape), rtol=0,
                               atol=1e-9 * v.static_wheel_loads.max())
    ignored = v.run(e, None, DT, speeds=speeds, accelerations=np.full(n, a))
    np.testing.assert_allclose(ignored.forces[:, :, :2], np.broadcast_to(v.static_wheel_loads, (n, 4, 2)),
                               rtol=0, atol=1e-9 * v.static_wheel_loads.max())


def test_two_axle_car_braking_loads_the_front_axle():
    """Reference (3) for one body on two axles 2 l apart, CG at h = r0: braking at 1.5 m/s² moves
    m a h / (2 l) onto the front axle."""
    v = tb.Vehicle.two_axle_car(m_c=20000.0, J_cy=2e5, k=1e6, c=2e4, m_w=1000.0, l=4.0, length=12.0)
    a, n = -1.5, 301
    body = [b for b in v.bodies if b["name"] == "car_body"][0]
    shift = body["mass"] * abs(a) * body["height"] / 8.0
    speeds = 30.0 + a * np.arange(n) * DT
    r = v.run(np.zeros((n, 2, 9)), None, DT, speeds=speeds, accelerations=np.full(n, a),
              longitudinal_force="include")
    change = r.forces[:, :, :2].sum(axis=2) - v.static_wheel_loads.sum(axis=1)[None, :]
    np.testing.assert_allclose(change[-1], [shift, -shift], rtol=1e-9)


@pytest.mark.parametrize("kwargs, match", [
    (dict(speeds=np.full(5, 10.0)), "11 finite values"),
    (dict(speeds=np.full(11, -1.0)), ">= 0"),
    (dict(accelerations=np.zeros(11)), "need speeds"),
    (dict(speeds=np.full(11, 10.0), longitudinal_force="yes"), "'ignore', 'include'"),
])
def test_bad_speed_histories_are_named(kwargs, match):
    v = car()
    with pytest.raises(tb.InputError, match=match):
        v.run(np.zeros((11, v.n_wheelsets, 9)), None, DT, **kwargs)


def test_a_creep_model_cannot_stop():
    v = car()
    with pytest.raises(tb.InputError, match="reaches 0"):
        v.run(np.zeros((11, v.n_wheelsets, 9)), None, DT, speeds=np.linspace(1.0, 0.0, 11))
