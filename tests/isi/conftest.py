"""Shared cases for the ISI tests."""

import pytest

import trainbridge as tb
from references.analytic import biggs_sprung_mass_case


@pytest.fixture(scope="module")
def biggs():
    """Biggs / Yang–Yau moving sprung mass on a 25 m beam (Biggs 1964; Yang & Yau 1997), 40 elements."""
    case = biggs_sprung_mass_case()
    E = 2.87e9
    section = tb.Section(E=E, nu=0.25, A=case["mu"] / 1000.0, Iy=case["EI"] / E, Iz=10 * case["EI"] / E,
                         J=case["EI"] / E, rho=1000.0, name="Biggs beam")
    bridge = tb.Bridge.girder([case["L"]], 40, section, name="Biggs 25 m")
    vehicle = tb.Vehicle.sprung_masses(offsets=[0.0], sprung_mass=case["m_v"], stiffness=case["k_v"], damping=0.0,
                                       unsprung_mass=0.0, name="Biggs sprung mass")
    return case, bridge, tb.Train([vehicle])
