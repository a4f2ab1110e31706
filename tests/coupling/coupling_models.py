"""Models shared by the coupling tests (models under test, not references)."""

import numpy as np

import trainbridge as tb
from references.analytic import biggs_sprung_mass_case


def biggs_beam(elements: int = 40, damping: float | None = None) -> tb.Bridge:
    """The 25 m beam of validation-cases.md §2a (EI = 8.323e9 N m², mu = 2303 kg/m), undamped
    unless a Rayleigh damping ratio is given."""
    case = biggs_sprung_mass_case()
    E = 2.87e9
    section = tb.Section(E=E, nu=0.25, A=case["mu"] / 1000.0, Iy=case["EI"] / E, Iz=10 * case["EI"] / E,
                         J=case["EI"] / E, rho=1000.0, name="Biggs beam")
    return tb.Bridge.girder([case["L"]], elements, section, damping=None if damping is None else f"rayleigh:{damping}",
                            name="Biggs 25 m")


def box_girder_3x32(elements_per_span: int = 10) -> tb.Bridge:
    """The 3 x 32 m PC box girder stand-in of method.md §5 (R1 values), track 2.5 m off the axis and
    1.64 m above it, 2 % Rayleigh damping, with 12 t/m of superimposed dead load."""
    section = tb.Section(E=3.45e10, nu=0.2, A=8.8889, Iy=10.947, Iz=86.216, J=22.65, rho=2500.0,
                         added_mass=12000.0, added_polar_inertia=12000.0 * 2.0, name="32 m box")
    return tb.Bridge.girder([32.0] * 3, elements_per_span, section, track_eccentricity=2.5, track_height=1.64,
                            damping="rayleigh:0.02", name="3 x 32 m box girder")


def sine_irregularity(train: tb.Train, speed: float, dt: float, n_steps: int, front0: float) -> np.ndarray:
    """Rail excitation of a smooth made-up track (vertical, cross-level and alignment waves of
    12-31 m), with exact total time derivatives, (n_steps+1, n_wheelsets, 9)."""
    t = dt * np.arange(n_steps + 1)
    x = front0 + speed * t[:, None] - train.axle_positions[None, :]
    e = np.zeros(x.shape + (9,))
    for base, amp, lam, phase in ((0, 2e-3, 31.0, 0.3), (3, 1.5e-3, 17.0, 1.1), (6, 2.5e-3, 12.0, 2.0)):
        k = 2 * np.pi / lam
        e[..., base] = amp * np.sin(k * x + phase)
        e[..., base + 1] = amp * k * speed * np.cos(k * x + phase)
        e[..., base + 2] = -amp * (k * speed) ** 2 * np.sin(k * x + phase)
    return e
