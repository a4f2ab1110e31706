"""Fixtures of the coupling tests."""

import pytest

from references.analytic import biggs_sprung_mass_case
from trainbridge.samples import biggs_beam, biggs_sprung_mass


@pytest.fixture(scope="module")
def biggs():
    """Biggs / Yang-Yau moving sprung mass (docs/verification.md §2a) on the 40-element beam."""
    return biggs_sprung_mass_case(), biggs_beam(), biggs_sprung_mass()
