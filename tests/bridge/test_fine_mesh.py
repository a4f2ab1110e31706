"""Fine meshes keep their accuracy: the peak midspan deflection of a moving force on a 32 m simply
supported beam of 40, 400 and 4 000 elements against Frýba's closed form (L. Frýba, Vibration of
Solids and Structures under Moving Loads, 3rd ed., 1999, ch. 1; the case of docs/verification.md
§1: EI = 3.45e10·10.947 N m², μ = 3.4e4 kg/m, P = 150 kN at 300 km/h, 2 % Rayleigh damping at the
analytic modes 1 and 2, dt = 1 ms, 884 steps).

At 4 000 elements (h = 8 mm) the stiffness matrix has cond K ~ (L/h)⁴ ~ 10¹⁴, and the low modes
live in the last bits of its entries: the rounding of the assembled entries alone (element lengths
that differ in the last bit, because the node coordinates are rounded) put the peak 0.21 % high.
The step applies K together with the assembly's rounding remainder (docs/conventions.md, "The
Newmark step at fine meshes"). The static solve and the eigen analysis of the same span apply it too
(the tests at the end: the static midspan deflection and the first frequency)."""

import math

import pytest

import trainbridge as tb
from references.analytic import find_peak, moving_force_response, rayleigh_coefficients

L, E, IY, MU, P, V, DT, STEPS = 32.0, 3.45e10, 10.947, 3.4e4, 1.5e5, 300 / 3.6, 1e-3, 884
OMEGA = [(n * math.pi / L) ** 2 * math.sqrt(E * IY / MU) for n in (1, 2)]  # rad/s, analytic modes 1, 2
RAYLEIGH = rayleigh_coefficients(OMEGA[0], OMEGA[1], 0.02)


def closed_form_peak():
    """Peak of w(L/2, t) of the modal series (200 modes, each with its Rayleigh ratio), continuous
    in time: 0.338563 mm."""
    return find_peak(lambda t: moving_force_response(L, E * IY, MU, P, V, L / 2, t, damping=RAYLEIGH),
                     0.0, (STEPS - 1) * DT, n_grid=8001)[1]


def fe_peak(n_elements, dt=DT):
    section = tb.Section(E=E, nu=0.2, A=MU / 2500.0, Iy=IY, Iz=8 * IY, J=2 * IY, rho=2500.0,
                         polar_inertia=2500.0 * 9 * IY, name="beam")
    bridge = tb.Bridge.girder([L], n_elements, section)
    bridge.set_rayleigh_damping((OMEGA[0] / (2 * math.pi), 0.02), (OMEGA[1] / (2 * math.pi), 0.02))
    steps = int(round((STEPS - 1) * DT / dt))
    r = bridge.run_moving_forces([P], [0.0], speed=V, dt=dt, duration=steps * dt,
                                 record_nodes=[n_elements // 2])
    return -r.node_displacement[:, 0, 2].min()


@pytest.fixture(scope="module")
def reference():
    return closed_form_peak()


def test_reference_is_the_published_peak(reference):
    """The closed form gives the peak of docs/verification.md §1 (0.338563 mm)."""
    assert reference == pytest.approx(0.338563e-3, rel=2e-6)  # the value is printed to 6 digits


@pytest.mark.parametrize("n_elements", [40, 400, 4000])
def test_peak_within_0_01_percent_of_fryba(reference, n_elements):
    """Within 0.01 % of the continuous closed form at every mesh (the level of OpenSees and an
    incremental SciPy loop on this case). What separates the FE peak from the series, measured
    (bench/README.md, "Fine meshes"): the time step, +0.0021 % at dt = 1 ms (+0.0048 % against the
    series sampled on the same grid, of which the grid's sampling of the peak takes -0.0027 %),
    falling like dt^2 to +0.0011 % at 0.5 ms and +0.0003 % at 0.25 ms (40 and 400 elements); the
    mesh, below 0.0003 % at 40 elements; the rounding left at 4 000 elements, +0.0008 % (+0.0029 %
    there at 1 ms). 0.01 % is 3x the worst measured (+0.0029 %) and 20x below the +0.21 % that the
    rounding of K's entries gave at 4 000 elements."""
    peak = fe_peak(n_elements)
    assert peak / reference - 1.0 == pytest.approx(0.0, abs=1e-4)


def test_mesh_does_not_move_the_peak():
    """40 and 4 000 elements give the same peak to 5e-5 relative: the consistent beam's own
    discretisation error is below 0.0003 % at 40 elements (see above), so a drift with the mesh is
    rounding. Measured 8e-6 (bench/README.md, "Fine meshes"); it was 2e-3 before the step applied
    the assembly remainder. 5e-5 is 6x the measured drift and 40x below the old one."""
    coarse, fine = fe_peak(40), fe_peak(4000)
    assert fine / coarse - 1.0 == pytest.approx(0.0, abs=5e-5)


def beam(n_elements):
    """The span of the cases above (the section of :func:`fe_peak`), undamped."""
    section = tb.Section(E=E, nu=0.2, A=MU / 2500.0, Iy=IY, Iz=8 * IY, J=2 * IY, rho=2500.0,
                         polar_inertia=2500.0 * 9 * IY, name="beam")
    return tb.Bridge.girder([L], n_elements, section)


@pytest.mark.parametrize("n_elements", [40, 4000])
def test_static_midspan_deflection_is_beam_theory(n_elements):
    """The static deflection under P at midspan is P L³/(48 EI) (beam theory, e.g. Gere &
    Timoshenko, Mechanics of Materials, table of beam deflections). The FE error is zero: the Hermite
    cubics solve the unloaded Euler–Bernoulli beam exactly between nodes, and P acts at a node
    (measured 2e-11 at 40 elements), so only rounding remains. With K alone the rounding of its
    entries put the deflection 0.142 % high at 4 000 elements; the static solve's refinement with
    the assembly remainder leaves -2.1e-6 (measured). 2e-5 is 10x that and 70x below the error it
    removes: the test fails without the refinement (checked)."""
    u = beam(n_elements).run_static_loads([[L / 2]], [[P / 2, P / 2, 0.0, 0.0]], record_nodes=[n_elements // 2])
    deflection = -u[0, 0, 2]
    assert deflection / (P * L**3 / (48 * E * IY)) - 1.0 == pytest.approx(0.0, abs=2e-5)


@pytest.mark.parametrize("n_elements", [40, 4000])
def test_first_frequency_is_euler_bernoulli(n_elements):
    """f1 = (π/(2L²))·√(EI/μ) of the simply supported Euler–Bernoulli beam (ω_1 of the modal
    series of Frýba, ch. 1, above; the element has no rotary inertia in bending). The consistent
    mass FE error of the cubic Hermite beam, ω_h/ω − 1 ≈ (k h)⁴/1440 with k = π/L, is 2.6e-8 at 40
    elements (measured 2.6e-8) and 2.6e-16 at 4 000. With the Ritz values of K alone f1 was 0.071 %
    low at 4 000 elements (the rounding of K's entries); the Rayleigh quotient with the assembly
    remainder leaves 3.3e-8 (measured). 1e-6 is 30x the rounding left and 700x below the error it
    removes: the test fails without the quotient (checked)."""
    modes = beam(n_elements).modes(1)
    assert modes.kinds[0] == "vertical"
    f1 = math.pi / (2 * L**2) * math.sqrt(E * IY / MU)
    assert modes.frequencies[0] / f1 - 1.0 == pytest.approx(0.0, abs=1e-6)
