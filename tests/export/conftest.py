"""Runs shared by the export tests (the data under test, not references)."""

import textwrap

import pytest

from trainbridge.scenario import load_scenario

#: Two simply supported 20 m spans of 8 beam elements each under HSLM-A1 as moving forces: the
#: bridge's geometry is known in closed form (nodes every 2.5 m along x on the track axis).
GIRDER = textwrap.dedent("""
    name = "girder"
    [bridge]
    spans = ["20 m", "20 m"]
    elements_per_span = 8
    [bridge.section]
    E = "30 GPa"
    nu = 0.2
    A = "5 m^2"
    Iy = "3 m^4"
    Iz = "20 m^4"
    J = "5 m^4"
    rho = "2500 kg/m^3"
    [train]
    library = "hslm_a1"
    moving_forces = true
    [analysis]
    speed_kmh = 200
    approach = "1 m"
    tail = "0.1 s"
    """)
SPANS, ELEMENTS_PER_SPAN = (20.0, 20.0), 8


def girder_scenario(directory):
    path = directory / "girder.toml"
    path.write_text(GIRDER)
    return load_scenario(path)


@pytest.fixture(scope="package")
def moving_force_run(tmp_path_factory):
    """The girder under HSLM-A1 moving forces at 200 km/h (vehicles without DOFs)."""
    return girder_scenario(tmp_path_factory.mktemp("girder")).run(200 / 3.6)


@pytest.fixture(scope="package")
def load_effect_run(tmp_path_factory):
    """The girder run with load effects at the midspans and the support reactions."""
    directory = tmp_path_factory.mktemp("girder_effects")
    path = directory / "girder.toml"
    path.write_text(GIRDER + '[output]\nsections = ["midspans", "reactions"]\n')
    return load_scenario(path).run(200 / 3.6)


@pytest.fixture(scope="package")
def moving_force_file(tmp_path_factory, moving_force_run):
    return moving_force_run.save(tmp_path_factory.mktemp("girder_file") / "girder.nc")


@pytest.fixture(scope="package")
def vehicle_run():
    """The two-car ICE3 run of tests/results (vehicles with DOFs and floor points)."""
    from results.result_case import two_car_run

    return two_car_run()


@pytest.fixture(scope="package")
def sweep_directory(tmp_path_factory):
    """The tiny sweep of tests/sweep (two HSLM trains, three speeds) on the modal kernel."""
    from tests.sweep.test_sweep_dataset import _scenario
    from trainbridge.sweep import run_sweep

    base = tmp_path_factory.mktemp("sweep")
    run_sweep(_scenario(base), base / "sweep", solver="modal", workers=1, histories="none")
    return base / "sweep"
