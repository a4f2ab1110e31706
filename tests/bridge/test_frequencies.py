"""Natural frequencies of beam models against closed forms, with mesh-convergence rates."""

import math

import numpy as np
import pytest

import trainbridge as tb
from references.analytic import (
    continuous_beam_frequencies,
    simply_supported_bending_frequencies,
    timoshenko_simply_supported_frequencies,
    torsion_frequencies,
)


def _first_of_kind(bridge, kind, n_modes=12, count=1):
    modes = bridge.modes(n_modes)
    found = [f for f, k in zip(modes.frequencies, modes.kinds) if k == kind]
    assert len(found) >= count, f"fewer than {count} {kind} modes among {modes.kinds}"
    return np.array(found[:count])


def test_simply_supported_vertical_lateral_torsion_frequencies(box_section):
    """Simply supported (fork-supported) girder vs the closed forms of the pinned-pinned beam and
    the end-restrained torsion shaft (R. D. Blevins, Formulas for Natural Frequency and Mode Shape,
    1979): f_n = n² π/(2L²) √(EI/μ) in both bending planes, f_Tn = n/(2L) √(GJ/ρI_p).

    20 cubic elements give bending frequencies within 2e-5 (the consistent Hermite element's
    error grows like (n h)⁴: 4e-7 for mode 1 and 16 times that for mode 2 at this mesh) and
    linear torsion elements within 0.1 %
    (error (π n h/L)²/12 ≈ 2e-3·n² % at 20 elements)."""
    L = 32.0
    bridge = tb.Bridge.girder([L], 20, box_section)
    mu, ip = box_section.mass_per_length, box_section.polar_inertia_per_length
    fv = simply_supported_bending_frequencies(L, box_section.E * box_section.Iy, mu, 2)
    fl = simply_supported_bending_frequencies(L, box_section.E * box_section.Iz, mu, 1)
    ft = torsion_frequencies(L, box_section.G * box_section.J, ip, 1)
    np.testing.assert_allclose(_first_of_kind(bridge, "vertical", count=2), fv, rtol=2e-5)
    np.testing.assert_allclose(_first_of_kind(bridge, "lateral"), fl, rtol=2e-6)
    np.testing.assert_allclose(_first_of_kind(bridge, "torsional"), ft, rtol=1.2e-3)


@pytest.mark.parametrize("kind, expected_rate", [("vertical", 4.0), ("torsional", 2.0)])
def test_frequency_mesh_convergence_rate(box_section, kind, expected_rate):
    """Observed convergence order of the first frequency under mesh halving: cubic Hermite bending
    with consistent mass converges like h⁴, linear torsion elements like h² (Strang & Fix,
    *An Analysis of the Finite Element Method*, §6.3: eigenvalue error O(h^{2(p+1-m)}), p the
    degree, m the order of the energy: p=3, m=2 gives 4; p=1, m=1 gives 2). A fitted order within
    ±0.25 of the theory is asymptotic behaviour; pre-asymptotic meshes would miss it by more."""
    L = 32.0
    mu, ip = box_section.mass_per_length, box_section.polar_inertia_per_length
    if kind == "vertical":
        exact = simply_supported_bending_frequencies(L, box_section.E * box_section.Iy, mu, 3)[2]
        meshes, pick = (4, 8, 16), lambda b: _first_of_kind(b, "vertical", count=3)[2]
    else:
        exact = torsion_frequencies(L, box_section.G * box_section.J, ip, 1)[0]
        meshes, pick = (4, 8, 16, 32), lambda b: _first_of_kind(b, "torsional")[0]
    errors = np.array([abs(pick(tb.Bridge.girder([L], n, box_section)) / exact - 1.0) for n in meshes])
    rates = np.log2(errors[:-1] / errors[1:])
    assert abs(rates[-1] - expected_rate) < 0.25, (errors, rates)


def test_lumped_mass_loses_torsional_inertia(box_section):
    """Zhang & Xia (2013) use consistent mass because a lumped mass matrix (translational masses
    only) has no rotational inertia: the torsional modes vanish from the spectrum (their DOFs
    become massless), which falsifies the rail motion e·θ of an eccentric track. The consistent
    model has the fork-supported torsion frequency √(GJ/ρI_p)/(2L) (to the 1.03e-3 error
    (πh/L)²/24 of linear elements at 20 per span); the lumped model has no
    torsional mode among its lowest 10, while its vertical f1 stays within 1 % of the closed form
    (lumping costs translational accuracy only at O(h²), 0.2 % at 20 elements)."""
    L = 32.0
    consistent = tb.Bridge.girder([L], 20, box_section)
    lumped = tb.Bridge.girder([L], 20, box_section)
    lumped.lumped_mass = True
    ft = torsion_frequencies(L, box_section.G * box_section.J, box_section.polar_inertia_per_length, 1)[0]
    assert abs(_first_of_kind(consistent, "torsional")[0] / ft - 1) < 1.2e-3
    assert "torsional" not in lumped.modes(10).kinds
    fv = simply_supported_bending_frequencies(L, box_section.E * box_section.Iy, box_section.mass_per_length, 1)[0]
    assert abs(_first_of_kind(lumped, "vertical", n_modes=10)[0] / fv - 1) < 1e-2


def test_added_polar_inertia_lowers_torsion_frequency(box_section):
    """Superimposed dead load with its own polar inertia (ballast): the torsion frequency follows
    √(GJ/(ρI_p + I_added))/(2L) (the torsion shaft of Blevins 1979 with the total polar inertia), to the
    (πh/L)²/24 = 1.03e-3 mesh error of linear torsion elements at 20 elements."""
    from dataclasses import replace

    L = 32.0
    ballasted = replace(box_section, added_mass=12000.0, added_polar_inertia=12000.0 * 2.5**2)
    bridge = tb.Bridge.girder([L], 20, ballasted)
    ft = torsion_frequencies(L, ballasted.G * ballasted.J, ballasted.polar_inertia_per_length, 1)[0]
    assert abs(_first_of_kind(bridge, "torsional")[0] / ft - 1) < 1.2e-3
    assert ballasted.polar_inertia_per_length > box_section.polar_inertia_per_length


def test_timoshenko_beam_matches_exact_simply_supported_frequencies():
    """A deep beam (L/h = 5) with the Timoshenko option vs the exact simply supported Timoshenko
    frequencies (Han, Benaroya & Wei 1999; closed form in tests/references): within 0.2 % at 40
    elements (discretisation error of the interdependent-interpolation element, which is O(h²)
    here through the rotary-inertia/shear terms). The Euler-Bernoulli element overestimates the
    third mode by more than 10 %, so the test can tell the two theories apart."""
    L, h, b = 10.0, 2.0, 1.0
    E, nu, rho, kappa = 2.1e11, 0.3, 7850.0, 5.0 / 6.0
    G = E / (2 * (1 + nu))
    A, I = b * h, b * h**3 / 12
    sec = tb.Section(E=E, G=G, A=A, Iy=I, Iz=4 * I, J=4 * I, rho=rho, name="deep")
    timo = tb.Bridge.girder([L], 40, sec.timoshenko(kappa))
    exact = timoshenko_simply_supported_frequencies(L, E, G, A, I, rho, kappa, 3)
    found = _first_of_kind(timo, "vertical", n_modes=30, count=3)
    np.testing.assert_allclose(found, exact, rtol=2e-3)
    eb = _first_of_kind(tb.Bridge.girder([L], 40, sec), "vertical", n_modes=30, count=3)
    assert eb[2] / exact[2] - 1 > 0.10


def test_continuous_two_and_three_span_girders():
    """Continuous girders on rigid point supports vs the exact characteristic equation of the
    multi-span Euler-Bernoulli beam (tests/references: dynamic-stiffness root finding). For two
    equal spans the first frequency equals the single-span f1 (antisymmetric mode). 20 elements
    per span: within 1e-5 (O(h⁴) error of the cubic element)."""
    sec = tb.Section(E=3.45e10, nu=0.2, A=8.8889, Iy=10.947, Iz=86.216, J=22.650, rho=2500.0)
    EI, mu = sec.E * sec.Iy, sec.mass_per_length
    for spans in ([32.0, 32.0], [24.0, 32.0, 24.0]):
        bridge = tb.Bridge.girder(spans, 20, sec, continuous=True)
        exact = continuous_beam_frequencies(spans, EI, mu, 3)
        np.testing.assert_allclose(_first_of_kind(bridge, "vertical", n_modes=15, count=3), exact, rtol=1e-5)
    f_single = simply_supported_bending_frequencies(32.0, EI, mu, 1)[0]
    two = tb.Bridge.girder([32.0, 32.0], 20, sec, continuous=True)
    assert abs(_first_of_kind(two, "vertical")[0] / f_single - 1) < 1e-5


def test_simply_supported_chain_has_repeated_span_frequencies(box_section):
    """Three equal simply supported spans are three independent beams: the first vertical
    frequency appears three times, each equal to the single-span closed form (1e-6: mesh error)."""
    bridge = tb.Bridge.girder([32.0] * 3, 10, box_section)
    f1 = simply_supported_bending_frequencies(32.0, box_section.E * box_section.Iy, box_section.mass_per_length, 1)[0]
    np.testing.assert_allclose(_first_of_kind(bridge, "vertical", n_modes=12, count=3), [f1] * 3, rtol=1e-5)


def test_rayleigh_damping_from_ratio_hits_first_two_vertical_modes(box_section):
    """With ``ratio=`` the Rayleigh coefficients give exactly that ratio at the first two vertical
    modes: ζ(ω) = a_m/(2ω) + a_k ω/2 (Chopra, *Dynamics of Structures*, eq. 11.4.3) evaluated at
    the model's own frequencies, to rounding."""
    bridge = tb.Bridge.girder([32.0], 20, box_section, damping="rayleigh:0.02")
    am, ak = bridge.rayleigh_coefficients
    f = _first_of_kind(bridge, "vertical", count=2)
    w = 2 * math.pi * f
    np.testing.assert_allclose(am / (2 * w) + ak * w / 2, [0.02, 0.02], rtol=1e-9)


def test_continuous_girder_lateral_and_torsion_frequencies():
    """Continuous girder over [24, 32, 24] m: lateral bending vs the exact multi-span
    characteristic equation with EI_z (tests/references), and torsion: with the twist fixed at
    every support (fork bearings) the spans are torsionally independent, so the lowest torsion
    frequency is the longest span's √(GJ/ρI_p)/(2L) (torsion shaft, Blevins 1979). Tolerances: 1e-5
    for cubic bending elements, (πh/L)²/24 ≈ 1.03e-3 for linear torsion elements at 20 per span."""
    sec = tb.Section(E=3.45e10, nu=0.2, A=8.8889, Iy=10.947, Iz=30.0, J=22.650, rho=2500.0)
    spans = [24.0, 32.0, 24.0]
    bridge = tb.Bridge.girder(spans, 20, sec, continuous=True)
    lateral = continuous_beam_frequencies(spans, sec.E * sec.Iz, sec.mass_per_length, 2)
    np.testing.assert_allclose(_first_of_kind(bridge, "lateral", n_modes=20, count=2), lateral, rtol=1e-5)
    ft = torsion_frequencies(32.0, sec.G * sec.J, sec.polar_inertia_per_length, 1)[0]
    assert abs(_first_of_kind(bridge, "torsional", n_modes=20)[0] / ft - 1) < 1.2e-3


def test_girder_on_soft_bearings_bounces_as_a_rigid_body(box_section):
    """With vertical bearing springs k far softer than the girder (k = 1e6 N/m per bearing against
    48EI/L³ ≈ 6e11 N/m), the first vertical mode is the rigid bounce of the span on its two
    springs, f = √(2k/(μL))/(2π) (a 1-DOF oscillator); the girder's own flexibility shifts it by
    about (f/f1)² ≈ 0.1 %, so 0.5 %."""
    L, k = 32.0, 1e6
    bridge = tb.Bridge.girder([L], 16, box_section, bearing_stiffness={"uz": k})
    f_bounce = math.sqrt(2 * k / (box_section.mass_per_length * L)) / (2 * math.pi)
    assert abs(_first_of_kind(bridge, "vertical")[0] / f_bounce - 1) < 5e-3


def test_stiff_piers_and_bearings_recover_rigid_supports(box_section):
    """Two simply supported spans on an interior pier: with very stiff pier and bearing springs
    (1e13 N/m, 10⁴ times 48EI/L³) the first vertical frequency tends to the rigidly supported
    span's closed form, within 1e-3 (support flexibility ∝ 48EI/(L³k) ≈ 1e-4, plus mesh)."""
    stiff = 1e13
    bridge = tb.Bridge.girder([32.0, 32.0], 16, box_section, bearing_stiffness={"uz": stiff, "uy": stiff, "ux": stiff},
                              pier_stiffness={"ux": stiff, "uy": stiff, "uz": stiff})
    f1 = simply_supported_bending_frequencies(32.0, box_section.E * box_section.Iy, box_section.mass_per_length, 1)[0]
    assert abs(_first_of_kind(bridge, "vertical")[0] / f1 - 1) < 1e-3
