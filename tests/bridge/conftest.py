"""Shared bridge fixtures: a 32 m prestressed-concrete box girder, the tests' standard span."""

import pytest

import trainbridge as tb

# 32 m PC box girder: E = 3.45e10 Pa, rho = 2500 kg/m3, nu = 0.2,
# A = 8.8889 m2, I_vertical = 10.947 m4, I_lateral = 86.216 m4, J = 22.650 m4.
BOX_GIRDER = dict(E=3.45e10, nu=0.2, A=8.8889, Iy=10.947, Iz=86.216, J=22.650, rho=2500.0)


@pytest.fixture
def box_section():
    return tb.Section(**BOX_GIRDER, name="box")
