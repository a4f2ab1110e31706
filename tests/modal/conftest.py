"""Models of the modal-bridge tests (models under test, not references)."""

import pytest

import trainbridge as tb
from trainbridge.interop.modal_table import export_modes


def box_girder_scenario(elements_per_span: int = 10) -> tb.Bridge:
    """The 3 x 32 m PC box girders of examples/scenarios/box_girder_ice3.toml
    (trainbridge.samples.box_girder_3x32, numbers and sources in docs/samples.md: 2 % Rayleigh
    damping at the first two vertical modes; 10 elements per span)."""
    return tb.samples.box_girder_3x32(elements_per_span)


def small_girder() -> tb.Bridge:
    """A 20 m span of 4 elements: 5 deck nodes, quick modes for the file tests."""
    section = tb.Section(E=3.0e10, nu=0.2, A=5.0, Iy=4.0, Iz=20.0, J=8.0, rho=2500.0, name="small")
    return tb.Bridge.girder([20.0], 4, section, track_eccentricity=1.0, damping=0.02, name="small girder")


@pytest.fixture(scope="session")
def box_girder():
    return box_girder_scenario()


@pytest.fixture(scope="session")
def box_table_dir(box_girder, tmp_path_factory):
    """The box girder's 10 lowest modes exported as a CSV modal table."""
    path = tmp_path_factory.mktemp("box_table") / "modes"
    export_modes(box_girder, 10, path)
    return path


@pytest.fixture(scope="session")
def small_table_dir(tmp_path_factory):
    """The small girder's 3 lowest modes as a CSV modal table (copied and edited by the bad-input
    tests)."""
    path = tmp_path_factory.mktemp("small_table") / "modes"
    export_modes(small_girder(), 3, path)
    return path
