"""Shared cases for the ISI tests."""

import pytest

from references.analytic import biggs_sprung_mass_case
from trainbridge.samples import biggs_beam, biggs_sprung_mass


@pytest.fixture(scope="module")
def biggs():
    """Biggs / Yang–Yau moving sprung mass on a 25 m beam (Biggs 1964; Yang & Yau 1997), 40 elements
    (the package's samples, docs/samples.md)."""
    return biggs_sprung_mass_case(), biggs_beam(40), biggs_sprung_mass()
