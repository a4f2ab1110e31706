"""The subsystem boundary (docs/subsystems.md): a vehicle subsystem written by a user in numpy
takes part in the inter-system iteration, and every pass is checked where it crosses the boundary."""

import numpy as np
import pytest

import trainbridge as tb
from trainbridge import BridgeResponse, BridgeSubsystem, FEBridge, ISIOptions, SubsystemError, VehicleSubsystem
from references.analytic import sprung_mass_on_beam_reference


class NumpySprungMasses(VehicleSubsystem):
    """A user's own vehicle model, outside trainbridge's C++ core: one sprung mass per axle on a
    spring-dashpot over a massless wheel that follows the rail, integrated by its own Newmark
    average-acceleration loop in numpy. ``m z̈ = −k (z − r) − c (ż − ṙ)`` with ``r`` the rail
    (track-centre) level; the wheel presses the rail with ``P = m g + m z̈`` (the spring and dashpot
    force plus the weight), split equally between the rails."""

    name = "numpy sprung masses"

    def __init__(self, offsets, mass, stiffness, damping=0.0, gravity=9.81):
        self.offsets = np.asarray(offsets, dtype=float)
        self.m, self.k, self.c, self.g = float(mass), float(stiffness), float(damping), gravity
        self.passes = 0
        self.dt = None

    @property
    def wheelset_offsets(self):
        return self.offsets

    @property
    def static_forces(self):
        out = np.zeros((self.offsets.size, 4))
        out[:, :2] = self.m * self.g / 2
        return out

    def prepare(self, plan):
        self.dt = plan.dt

    def run_pass(self, excitation, *, label="", keep=False):
        self.passes += 1
        m, k, c, dt = self.m, self.k, self.c, self.dt
        r, rd = excitation[:, :, 0], excitation[:, :, 1]
        n = r.shape[0]
        u = np.zeros_like(r)  # z, from static equilibrium on the rail at t = 0
        v = np.zeros_like(r)
        a = np.zeros_like(r)
        u[0], v[0] = r[0], rd[0]
        a[0] = (-k * (u[0] - r[0]) - c * (v[0] - rd[0])) / m
        s = m + 0.5 * dt * c + 0.25 * dt * dt * k
        for i in range(n - 1):
            up = u[i] + dt * v[i] + 0.25 * dt * dt * a[i]
            vp = v[i] + 0.5 * dt * a[i]
            a[i + 1] = (-k * (up - r[i + 1]) - c * (vp - rd[i + 1])) / s
            u[i + 1] = up + 0.25 * dt * dt * a[i + 1]
            v[i + 1] = vp + 0.5 * dt * a[i + 1]
        forces = np.zeros(r.shape + (4,))
        forces[:, :, 0] = forces[:, :, 1] = (m * self.g + m * a) / 2
        if keep:
            self.kept = a
        return forces


@pytest.mark.slow  # 8 s in the full suite on the loaded 2-core machine (load ~7)
def test_a_users_numpy_vehicle_reproduces_biggs_sprung_mass(biggs):
    """Biggs (Introduction to Structural Dynamics, 1964) / Yang & Yau (1997) sprung mass on a 25 m
    beam at 100 km/h, with the vehicle solved outside trainbridge (a numpy Newmark loop behind the
    VehicleSubsystem interface): peak midspan deflection 2.4073 mm within 1 % (the tolerance of the
    existing ISI test for a 40-element FE beam), and the midspan history within 0.5 % of the peak of
    the monolithic modal ODE solution (20 modes, DOP853: FE and time discretisation at dt = 2e-4 s).
    The same physics by our own C++ sprung-mass vehicle gives the same discrete answer: both solve
    the sprung mass by average acceleration on one grid, so they agree to the ISI tolerance."""
    case, bridge, train = biggs
    vehicles = NumpySprungMasses([0.0], case["m_v"], case["k_v"])
    options = ISIOptions(tolerance=1e-8)
    r = tb.simulate(bridge, vehicles, case["v"], dt=2e-4, approach=0.0, tail=0.0, record_nodes=[20], options=options)
    assert r.iteration.converged and vehicles.passes == r.iteration.passes + 1  # pass 0 on the rigid bridge
    w = -r.node_displacement[:, 0, 2]
    assert w.max() == pytest.approx(2.4073e-3, rel=1e-2)
    ref = sprung_mass_on_beam_reference(case["L"], case["EI"], case["mu"], case["m_v"], case["k_v"], 0.0, case["v"])
    assert np.max(np.abs(w - np.interp(r.time, ref.t, ref.w_mid))) <= 5e-3 * ref.w_mid.max()
    own = tb.simulate(bridge, train, case["v"], dt=2e-4, approach=0.0, tail=0.0, record_nodes=[20], options=options)
    # both converged to 1e-8 of the dynamic forces: the histories agree to a few times that
    assert np.max(np.abs(r.forces - own.forces)) <= 1e-6 * np.max(np.abs(own.forces - own.static_forces))
    assert np.max(np.abs(w + own.node_displacement[:, 0, 2])) <= 1e-6 * w.max()
    assert r.metadata["train"] == "numpy sprung masses"


class _Broken(NumpySprungMasses):
    def __init__(self, fault):
        super().__init__([0.0], 5750.0, 1.595e6)
        self.fault = fault

    def run_pass(self, excitation, *, label="", keep=False):
        forces = super().run_pass(excitation, label=label, keep=keep)
        if self.passes < 2:
            return forces
        if self.fault == "short":
            return forces[:-3]
        if self.fault == "nan":
            forces[len(forces) // 2, 0, 1] = np.nan
            return forces
        if self.fault == "raise":
            raise RuntimeError("the multibody solver stopped")
        return forces[:, :, :2]


@pytest.mark.parametrize("fault, text", [
    ("short", "have 898 samples, expected 901"), ("nan", "not finite .*channel P_right"),
    ("raise", "the pass failed: RuntimeError: the multibody solver stopped"), ("shape", "shape .*expected")])
def test_a_faulty_vehicle_pass_is_an_error_naming_subsystem_and_pass(biggs, fault, text):
    """A short history, a NaN, an exception inside the pass, a wrong shape: each is a SubsystemError
    naming the subsystem and the pass (pass 0 is on the rigid bridge, so the fault of the second
    vehicle pass is seen in ISI pass 1), never a converged-looking result."""
    case, bridge, _ = biggs
    with pytest.raises(SubsystemError, match=rf"vehicle subsystem 'numpy sprung masses', ISI pass 1: .*{text}") as err:
        tb.simulate(bridge, _Broken(fault), case["v"], dt=1e-3, approach=0.0, tail=0.0)
    assert err.value.subsystem == "numpy sprung masses" and err.value.label == "ISI pass 1"


class _FaultyBridge(BridgeSubsystem):
    """Our own FE bridge behind the interface, with a fault injected into its second pass."""

    def __init__(self, bridge, fault):
        self.inner = FEBridge(bridge)
        self.fault = fault
        self.name = "faulty FE"
        self.passes = 0

    def track_line_extent(self, line):
        return self.inner.track_line_extent(line)

    def half_gauge(self, line):
        return self.inner.half_gauge(line)

    def run_pass(self, load):
        self.passes += 1
        out = self.inner.run_pass(load)
        if self.passes < 2:
            return out
        if self.fault == "short":
            return BridgeResponse(time=out.time[:-1], contact_motion=out.contact_motion[:-1])
        if self.fault == "nan":
            out.contact_motion[5, 0, 2] = np.inf
            return out
        if self.fault == "type":
            return out.contact_motion
        raise FloatingPointError("overflow in the external solver")


@pytest.mark.parametrize("fault, text", [
    ("short", r"contact_motion has \d+ samples, expected \d+ \(the grid of the pass"),
    ("nan", r"not finite \(inf\) at t = 0.005 s \(sample 5\), contact 0, channel z_ddot"),
    ("type", "returned ndarray, expected a trainbridge.BridgeResponse"),
    ("raise", "the pass failed: FloatingPointError: overflow in the external solver")])
def test_a_faulty_bridge_pass_is_an_error_naming_subsystem_and_pass(biggs, fault, text):
    """The same at the bridge side of the boundary."""
    case, bridge, train = biggs
    with pytest.raises(SubsystemError, match=rf"bridge subsystem 'faulty FE', ISI pass 2: .*{text}"):
        tb.simulate(_FaultyBridge(bridge, fault), train, case["v"], dt=1e-3, approach=0.0, tail=0.0,
                    options=ISIOptions(scheme="none", tolerance=1e-12))


def test_the_coupled_solver_refuses_what_it_cannot_step(biggs):
    """method='coupled' steps both subsystems together, so it needs our own models; modes= is a
    modal option of the ISI (refused, never silently ignored)."""
    case, bridge, train = biggs
    with pytest.raises(tb.InputError, match="needs our own FE bridge"):
        tb.simulate(FEBridge(bridge), train, case["v"], method="coupled")
    with pytest.raises(tb.InputError, match="needs our own FE bridge"):
        tb.simulate(bridge, NumpySprungMasses([0.0], 5750.0, 1.595e6), case["v"], method="coupled")
    with pytest.raises(tb.InputError, match="modes=1: the coupled solver integrates the full FE bridge"):
        tb.simulate(bridge, train, case["v"], method="coupled", modes=1)
    with pytest.raises(tb.InputError, match="modes must be a positive number of modes, got -3"):
        tb.simulate(bridge, train, case["v"], modes=-3)


def test_the_run_plan_is_the_grid_of_simulate(biggs):
    """RunPlan.for_crossing lays out the grid simulate runs on: front `approach` before the line,
    until the last axle has left plus `tail` (docs/subsystems.md), and rejects a speed whose grid
    would not fit in memory with a clear message (a speed of 1e-308 km/h)."""
    case, bridge, train = biggs
    plan = tb.plan_run(bridge, train, case["v"], 1e-3, approach=10.0, tail=0.5)
    r = tb.simulate(bridge, train, case["v"], dt=1e-3, approach=10.0, tail=0.5)
    np.testing.assert_array_equal(plan.time, r.time)
    np.testing.assert_array_equal(plan.positions, r.wheelset_position)
    assert plan.front_at_t0 == -10.0
    # the last sample is the first at or after the last axle's exit plus the tail
    assert plan.time[-1] >= (case["L"] + 10.0) / case["v"] + 0.5 > plan.time[-2]
    with pytest.raises(tb.InputError, match="the run needs .* time steps"):
        tb.plan_run(bridge, train, 1e-308, 1e-3)
