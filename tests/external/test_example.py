"""The worked example examples/external/opensees_box_girder.py, run as a test: ISI with the live
OpenSees bridge against ISI on our import of the matrices OpenSees prints, and against the fully
coupled solver on our own Bridge.girder."""

import importlib.util
import math

import pytest
from opensees_helpers import EXAMPLES

from references.analytic import simply_supported_bending_frequencies


@pytest.fixture(scope="module")
def example():
    spec = importlib.util.spec_from_file_location("opensees_box_girder", EXAMPLES / "opensees_box_girder.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.main(verbose=False)


@pytest.mark.slow
def test_live_opensees_isi_equals_isi_on_imported_matrices(example):
    """2-car ICE3-type train at 300 km/h over the 3 x 32 m girder (8 elements per span) on German
    low-disturbance track: every peak (mid-span deflection and acceleration, dynamic wheel load,
    lateral wheel force, car-body vertical and lateral acceleration) of ISI with the live OpenSees
    bridge is that of ISI on the imported matrices within 0.5 % (the brief's bound). Both are one
    discrete model solved by two codes, and both iterations stop at ISI's 1e-4 tolerance, so they
    agree far closer (measured: 1e-13 at most: the passes agree to rounding and the iterations
    take the same steps)."""
    live, imported = example["peaks"]["live"], example["peaks"]["imported"]
    assert example["live"].iteration.converged and example["imported"].iteration.converged
    for name, value in live.items():
        assert abs(value / imported[name] - 1) < 5e-3, name


@pytest.mark.slow
def test_live_opensees_isi_against_coupled_own_girder(example):
    """The same crossing by the fully coupled solver on our own Bridge.girder (consistent polar
    inertia of section and ballast). The OpenSees model lumps at the nodes the 73 % of the polar
    inertia its elasticBeamColumn lacks (first torsional frequency 0.23 % lower,
    test_opensees_model.py); vertical and lateral bending are the same element. Measured (ISI on
    our own girder against the coupled solver: below 2e-6 on every peak, so the rest is the model):
    dynamic wheel load on the bridge +1.1 %, deck acceleration -0.28 %, lateral wheel force
    +0.04 %, deflection and car-body accelerations within 1e-5. Bound 1.5 %: the lumping's effect on
    the roll of the eccentrically loaded deck; with the consistent companion element the two
    models are one (a pass agrees to 1e-8, test_opensees_pass.py)."""
    live, coupled = example["peaks"]["live"], example["peaks"]["coupled"]
    for name, value in live.items():
        assert abs(value / coupled[name] - 1) < 1.5e-2, name
    for name in ("deck_deflection", "car_body_vertical_acceleration", "car_body_lateral_acceleration"):
        assert abs(live[name] / coupled[name] - 1) < 1e-4, name  # bending and vehicles: the same model


@pytest.mark.slow
def test_example_frequency_is_the_closed_form(example, girder_model):
    """The first OpenSees frequency is the simply supported span's Euler-Bernoulli f1 (with the
    ballast's mass; tests/references/analytic.py) to the 8-element mesh error (< 1e-4: the
    consistent-mass error (kh)^4/1440-type, 2e-5 measured at 8 elements)."""
    f1 = simply_supported_bending_frequencies(32.0, girder_model.E * girder_model.I_VERTICAL,
                                              girder_model.mass_per_length(), 1)[0]
    assert math.isclose(example["frequencies"][0], f1, rel_tol=1e-4)
