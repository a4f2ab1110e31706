"""Model builders shared by several test suites (not references: the models under test)."""

import math

import trainbridge as tb


def light_girder(mass_per_length: float, f1: float = 3.0, span: float = 24.0, elements: int = 16) -> tb.Bridge:
    """A simply supported girder of the given mass per length [kg/m] tuned to the first vertical
    frequency f1 [Hz] (the light girders of docs/method.md §1.6), 2 % Rayleigh damping."""
    EI = (f1 * 2 * span**2 / math.pi) ** 2 * mass_per_length
    E = 3.45e10
    section = tb.Section(E=E, nu=0.2, A=mass_per_length / 2500.0, Iy=EI / E, Iz=20 * EI / E, J=EI / E, rho=2500.0)
    return tb.Bridge.girder([span], elements, section, damping="rayleigh:0.02",
                            name=f"{span:g} m, {mass_per_length / 1e3:g} t/m")


def narrow_light_girder(mass_per_length: float = 6e3, polar_inertia: float = 653.0, f1: float = 3.0,
                        span: float = 24.0, elements: int = 16) -> tb.Bridge:
    """:func:`light_girder` with a given torsional mass inertia per length [kg m²/m] (a narrow deck:
    653 kg m²/m is the torsionally light case, against rho·(Iy + Iz) = 11 050 kg m²/m of the default
    section at 6 t/m), so that the wheelset roll inertia is the dominant added mass."""
    EI = (f1 * 2 * span**2 / math.pi) ** 2 * mass_per_length
    E = 3.45e10
    section = tb.Section(E=E, nu=0.2, A=mass_per_length / 2500.0, Iy=EI / E, Iz=20 * EI / E, J=EI / E, rho=2500.0,
                         polar_inertia=polar_inertia)
    return tb.Bridge.girder([span], elements, section, damping="rayleigh:0.02",
                            name=f"{span:g} m, {mass_per_length / 1e3:g} t/m, {polar_inertia:g} kg m2/m")
