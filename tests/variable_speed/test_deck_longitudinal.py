"""The traction / braking force on the deck (``longitudinal_force="include"``, docs/variable-speed.md).

Every wheelset puts ``-m_w s̈`` on the rails along the track at the rail head, the track line's
``height`` above the beam axis: the deck gets an axial force and the pitching moment of its
eccentricity. Checked against

- beam theory at crawl speed under a constant force (Gere & Timoshenko, *Mechanics of
  Materials*: the bar's elongation ``N a / (EA)``; the simply supported beam under a couple ``M0``
  at ``a``, whose reactions are ``±M0/L`` and whose midspan deflection is, by Maxwell–Betti, ``M0``
  times the slope at ``a`` under a unit midspan load, ``(L² − 4a²)/(16 EI)``);
- statics at every step of a braking run: the fixed bearing's longitudinal reaction equals the
  deck's axial inertia ``Σ m_n ü_x,n`` less the longitudinal forces of the axles on the bridge
  (its nodal masses ``μ l/2`` per element end, by hand);
- a second method: the coupled solver (the fixed point the ISI iterates to, Zhang & Xia 2013)
  and the modal path with every mode.
"""

import warnings
from pathlib import Path

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.errors import InputError
from trainbridge.isi import ISIOptions
from trainbridge.motion import ConstantAcceleration, wheelset_masses
from trainbridge.scenario import load_scenario

DATA = Path(__file__).parent / "data"

L, E, A, IY, RHO = 20.0, 3.4e10, 6.0, 4.0, 2500.0
HEIGHT = 1.6  # rail head above the beam axis [m]


def _girder(height=HEIGHT, eccentricity=0.0):
    section = tb.Section(E=E, A=A, Iy=IY, Iz=30.0, J=6.0, rho=RHO, nu=0.2, polar_inertia=8.0e4)
    return tb.Bridge.girder([L], elements_per_span=20, section=section, track_height=height,
                            track_eccentricity=eccentricity, damping=((2.0, 0.3), (200.0, 0.3)))


def _node_at(bridge, x):
    return int(np.argmin(np.abs(bridge.node_coordinates[:, 0] - x) + np.abs(bridge.node_coordinates[:, 1])
                         + np.abs(bridge.node_coordinates[:, 2])))


def _crawl(bridge, modes=None, force=1.0e6, speed=0.5, dt=4e-3, duration=32.0, start=1.0):
    """One contact crawling along the girder with a constant longitudinal force, faded in over the
    first 4 s (no step: the pass starts at rest) and no wheel load."""
    t = np.arange(0.0, duration + dt / 2, dt)
    position = (start + speed * t)[:, None]
    fx = force * np.where(t < 4.0, 0.5 * (1 - np.cos(np.pi * t / 4.0)), 1.0)[:, None]
    nodes = [_node_at(bridge, 0.0), _node_at(bridge, L / 2), _node_at(bridge, L)]
    kw = dict(speed=np.full_like(position, speed), record_nodes=nodes, check_dt=False, longitudinal=fx)
    if modes is None:
        kw["reaction_nodes"] = [nodes[0], nodes[2]]
    out = bridge.run_moving_loads(dt, position, np.zeros(position.shape + (4,)), modes=modes, **kw)
    return t, position[:, 0], fx[:, 0], out


@pytest.mark.parametrize("start", [3.0, 5.5, 8.0])
def test_crawling_braking_force_against_beam_theory(start):
    bridge = _girder()
    t, a, fx, out = _crawl(bridge, speed=0.05, duration=12.0, start=start)
    # quasi-static once the fade-in's transient has died out: the slowest mode, 5.6 Hz, damped at
    # about 0.3, is down to e^-25 by t = 10 s
    late = t > 10.0
    F, x = fx[late], a[late]
    u_end = out.node_displacement[late, 2, 0]
    np.testing.assert_allclose(u_end, F * x / (E * A), rtol=1e-4)  # the bar 0..a in tension, a..L unstressed
    m0 = F * HEIGHT  # the couple of the eccentric force about +Y (r x F: h Fx)
    w_mid = out.node_displacement[late, 1, 2]
    # Maxwell-Betti: w(L/2) = M0 * ry(a) under a unit upward midspan load, ry = -w' = -(L^2 - 4a^2)/(16 EI)
    np.testing.assert_allclose(w_mid, -m0 * (L ** 2 - 4 * x ** 2) / (16 * E * IY), rtol=1e-4)
    # supports: the fixed bearing takes the whole force, the couple the vertical pair -/+ M0/L
    fixed, roller = out.reactions[late, 0], out.reactions[late, 1]
    # within the deck's axial inertia: its axial modes ring faintly as the force's share moves from
    # node to node (measured up to 2e-6 of F)
    np.testing.assert_allclose(fixed[:, 0], -F, rtol=1e-5)
    np.testing.assert_allclose(roller[:, 0], 0.0, atol=1e-9 * np.max(F))  # a free DOF: no reaction
    np.testing.assert_allclose(fixed[:, 2], -m0 / L, rtol=1e-4)
    np.testing.assert_allclose(roller[:, 2], m0 / L, rtol=1e-4)
    # tolerances: what is left of quasi-static is the lag of the mass-proportional damping (a_m = 7.5/s)
    # on the 5.6 Hz mode, a_m / omega^2 * dw/dt: 3e-9 m at 0.05 m/s, 2e-5 of the deflection (measured
    # 2e-4 at 0.5 m/s, ten times the speed); round-off below 1e-10


def test_eccentricity_across_the_track_gives_a_yaw_moment():
    """The force at e left of the axis: r x F = (0, e, h) x (F, 0, 0) = (0, h F, -e F); the -e F couple
    about Z is carried by a lateral pair of reactions ±e F / L at the forks (statics)."""
    e = 2.0
    bridge = _girder(eccentricity=e)
    t, a, fx, out = _crawl(bridge, duration=16.0)
    late = t > 10.0
    F = fx[late]
    fixed, roller = out.reactions[late, 0], out.reactions[late, 1]
    # moment about Z at x = 0: L * R_y(L) - e F = 0 -> R_y(L) = e F / L, R_y(0) = -e F / L
    np.testing.assert_allclose(roller[:, 1], e * F / L, rtol=1e-4)
    np.testing.assert_allclose(fixed[:, 1], -e * F / L, rtol=1e-4)


def test_modal_path_with_every_mode_equals_the_fe_path():
    """Same Newmark scheme on the decoupled modes: with every mode (axial ones included) the modal
    pass is the FE pass (docs/method.md); 1e-6 of the peak leaves room for the eigensolver's round-off."""
    bridge = _girder()
    n_free = bridge.model.n_free
    _t, _a, _fx, fe = _crawl(bridge, duration=12.0)
    _t, _a, _fx, modal = _crawl(bridge, modes=n_free - 1, duration=12.0)
    for c in (0, 2, 4):  # ux, uz, ry
        ref = fe.node_displacement[:, :, c]
        np.testing.assert_allclose(modal.node_displacement[:, :, c], ref, atol=1e-6 * np.max(np.abs(ref)))


def test_ignore_is_the_constant_force_free_pass_bit_for_bit():
    bridge = _girder()
    t = np.arange(0.0, 2.0, 2e-3)
    position = (2.0 + 5.0 * t)[:, None]
    forces = np.zeros(position.shape + (4,))
    forces[..., :2] = 8e4
    a = bridge.run_moving_loads(2e-3, position, forces, record_nodes=[5], check_dt=False)
    b = bridge.run_moving_loads(2e-3, position, forces, record_nodes=[5], check_dt=False, longitudinal=None)
    np.testing.assert_array_equal(a.node_displacement, b.node_displacement)
    zero = bridge.run_moving_loads(2e-3, position, forces, record_nodes=[5], check_dt=False,
                                   longitudinal=np.zeros(position.shape))
    np.testing.assert_array_equal(zero.node_displacement, a.node_displacement)


def _braking_run(method, longitudinal_force="include", sections=("reactions",), **extra):
    s = load_scenario(DATA / "braking.toml")
    bridge, train = s.build_bridge(), s.build_train()
    nodes = list(range(bridge.n_nodes))
    kw = dict(motion=ConstantAcceleration(200 / 3.6, -1.2), longitudinal_force=longitudinal_force, dt=1e-3,
              approach=10.0, tail=0.2, record_nodes=nodes, sections=list(sections) if sections else None, **extra)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        return bridge, train, tb.simulate(bridge, train, None, method=method, **kw)


def test_wheelset_shares_of_the_car_mass():
    """The ICE3 motor car is symmetric (two equal bogies): each of its four wheelsets takes a quarter
    of the car's mass (the static axle loads are equal), together the car's mass."""
    _b, train, _r = None, load_scenario(DATA / "braking.toml").build_train(), None
    car = train.vehicles[0]
    m = wheelset_masses(car)
    np.testing.assert_allclose(m, car.mass / 4, rtol=1e-12)
    assert m.sum() == pytest.approx(car.mass, rel=1e-14)


@pytest.mark.parametrize("method", ["isi", "coupled"])
def test_fixed_bearing_reaction_balances_the_braking_force_at_every_step(method):
    bridge, train, r = _braking_run(method, options=ISIOptions(tolerance=1e-9)) if method == "isi" else \
        _braking_run(method)
    effects = r.load_effects
    assert effects.components[-1] == "axial_force"
    labels = effects.labels
    support = [s for s in effects.sections if s["kind"] == "support"]
    first = min(support, key=lambda s: s["x"])
    last = max(support, key=lambda s: s["x"])
    reaction = effects.effect(first["label"], "axial_force")
    # the longitudinal forces the run applied: -m_w s'' of the axles on the bridge (abscissa 0..24 m)
    m_w = wheelset_masses(train.vehicles[0])
    accel = -1.2 * (r.speeds > 0)  # the car brakes until it stops; here it crosses at > 150 km/h
    fx = -m_w[None, :] * accel[:, None]
    np.testing.assert_allclose(r.longitudinal_forces, fx, rtol=1e-12)
    on = (r.wheelset_position >= 0.0) & (r.wheelset_position <= 24.0)
    applied = np.sum(np.where(on, fx, 0.0), axis=1)
    # the deck's axial inertia and damping: nodal masses mu l / 2 per element end (12 elements of 2 m)
    mu = 2500.0 * 8.0
    x = bridge.node_coordinates[:, 0]
    node_mass = np.zeros(bridge.n_nodes)
    order = np.argsort(x)
    lengths = np.diff(x[order])
    node_mass[order[:-1]] += mu * lengths / 2
    node_mass[order[1:]] += mu * lengths / 2
    acc = r.node_acceleration[:, :, 0]
    # Rayleigh damping C = a_m M + a_k K: K and the stiffness part take no net x force from a rigid
    # translation (1^T K = 0), the mass part a_m M v does (the ground dashpot of mass-proportional damping);
    # v by the average-acceleration rule v_{n+1} = v_n + dt (a_n + a_{n+1}) / 2 from rest, the scheme's own
    vel = np.concatenate([np.zeros((1, acc.shape[1])), np.cumsum(0.5 * r.dt * (acc[1:] + acc[:-1]), axis=0)])
    a_m, _a_k = bridge.rayleigh_coefficients
    inertia = (acc + a_m * vel) @ node_mass
    scale = np.max(np.abs(applied))
    assert scale > 0.9 * 4 * m_w[0] * 1.2  # all four axles on the span at some time
    # statics: R_x = sum m u''_x - sum F_x (the deck's x equilibrium); round-off of the element end forces
    np.testing.assert_allclose(reaction, inertia - applied, atol=1e-6 * scale)
    # quasi-static until the first axle leaves: an axle enters over the fixed bearing (its force goes
    # straight into the bearing) and its force moves slowly along the bar, so the reaction is minus
    # the braking force of the axles on the bridge within the deck's axial inertia and damping. An
    # axle that leaves over the roller end drops its force off the free end at once, and the girder's
    # axial mode (sqrt(E/rho)/(4 L) = 38 Hz) rings: from then on only the statics above hold.
    entered = np.argmax(on[:, 0])
    left = entered + np.argmax(~on[entered:, 0])
    window = slice(entered, left)
    # measured 0.6 % of the braking force of the car (ISI and coupled); 2 % leaves room for the mesh
    assert np.max(np.abs(reaction[window] + applied[window])) < 0.02 * scale
    np.testing.assert_allclose(effects.effect(last["label"], "axial_force"), 0.0, atol=1e-6 * scale)
    assert len(labels) == len(effects.sections)


def test_isi_equals_the_coupled_solver_with_the_longitudinal_force():
    """The longitudinal force is a known load of both methods; ISI (tolerance 1e-9) = coupled to 1e-6."""
    _b, _t, isi = _braking_run("isi", sections=None, options=ISIOptions(tolerance=1e-9))
    _b, _t, coupled = _braking_run("coupled", sections=None)
    for c in (0, 2, 4):  # ux (the axial response the force causes), uz, ry
        ref = coupled.node_displacement[:, :, c]
        assert np.max(np.abs(ref)) > 0
        np.testing.assert_allclose(isi.node_displacement[:, :, c], ref, atol=1e-6 * np.max(np.abs(ref)))


def test_include_moves_the_deck_ignore_does_not():
    _b, _t, ignore = _braking_run("coupled", longitudinal_force="ignore", sections=None)
    _b, _t, include = _braking_run("coupled", sections=None)
    assert ignore.longitudinal_forces is None
    # a girder under vertical loads only has no axial displacement; braking pushes it along +X
    assert np.max(np.abs(ignore.node_displacement[:, :, 0])) < 1e-12
    assert np.max(include.node_displacement[:, :, 0]) > 1e-7


def test_a_bridge_subsystem_without_the_channel_refuses_include():
    from trainbridge.subsystems import FEBridge

    class NoLongitudinal(FEBridge):
        supports_longitudinal_force = False

    s = load_scenario(DATA / "braking.toml")
    with pytest.raises(InputError, match="supports_longitudinal_force"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", tb.TrainbridgeWarning)
            tb.simulate(NoLongitudinal(s.build_bridge()), s.build_train(), None,
                        motion=ConstantAcceleration(200 / 3.6, -1.2), longitudinal_force="include", dt=1e-3,
                        approach=10.0, tail=0.2)


def test_bad_longitudinal_input_is_an_input_error():
    bridge = _girder()
    position = np.zeros((3, 1))
    with pytest.raises(InputError, match="longitudinal"):
        bridge.run_moving_loads(1e-3, position, np.zeros((3, 1, 4)), longitudinal=np.zeros((3, 2)), check_dt=False)
    with pytest.raises(InputError, match="not finite"):
        bridge.run_moving_loads(1e-3, position, np.zeros((3, 1, 4)), longitudinal=np.full((3, 1), np.nan),
                                check_dt=False)


def test_the_modal_sweep_kernel_leaves_a_changing_speed_to_the_time_stepping_path():
    """The kernel runs every case at one constant speed: a scenario whose train brakes is not given to
    it ("auto" takes the FE path), and asking for it by name is an InputError that says why."""
    from types import SimpleNamespace

    from trainbridge.sweep.cases import _use_kernel, kernel_applies

    spec = SimpleNamespace(trains=None, analysis=SimpleNamespace(acceleration=-1.2),
                           output=SimpleNamespace(sections=None, load_effects=False),
                           train=SimpleNamespace(moving_forces=True))
    scenario = SimpleNamespace(spec=spec, bridge_kind="girder", path="braking.toml")
    assert "accelerates or brakes" in kernel_applies(scenario)
    assert not _use_kernel(scenario, "auto")
    with pytest.raises(InputError, match="accelerates or brakes"):
        _use_kernel(scenario, "modal")
    spec.analysis.acceleration = None
    assert kernel_applies(scenario) is None


def test_a_train_braking_in_minus_x_pushes_the_deck_in_minus_x():
    """docs/conventions.md (trains running in −X): a train in −X has s' < 0, and braking s'' > 0, so its
    longitudinal forces -m_w s'' on the rails point along −X, and the deck's free (roller) end moves −X."""
    s = load_scenario(DATA / "braking.toml")
    bridge, train = s.build_bridge(), s.build_train()
    run = tb.TrainRun(train, motion=ConstantAcceleration(200 / 3.6, -1.2), direction=-1)
    end = _node_at(bridge, 24.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        r = tb.simulate(bridge, [run], None, longitudinal_force="include", dt=1e-3, approach=10.0, tail=0.2,
                        record_nodes=[end])
    m_w = wheelset_masses(train.vehicles[0])
    np.testing.assert_allclose(r.longitudinal_forces, np.broadcast_to(-1.2 * m_w, r.longitudinal_forces.shape),
                               rtol=1e-12)
    on = np.all((r.wheelset_position >= 0.0) & (r.wheelset_position <= 24.0), axis=1)
    assert on.any() and np.all(r.node_displacement[on, 0, 0] < 0)
