"""Fixtures of the coupling tests."""

import pytest

import trainbridge as tb
from references.analytic import biggs_sprung_mass_case

from coupling.coupling_models import biggs_beam


@pytest.fixture(scope="module")
def biggs():
    """Biggs / Yang-Yau moving sprung mass (docs/verification.md §2a) on the 40-element beam."""
    case = biggs_sprung_mass_case()
    vehicle = tb.Vehicle.sprung_masses(offsets=[0.0], sprung_mass=case["m_v"], stiffness=case["k_v"], damping=0.0,
                                       unsprung_mass=0.0, name="Biggs sprung mass")
    return case, biggs_beam(), tb.Train([vehicle])
