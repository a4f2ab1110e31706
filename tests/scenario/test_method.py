"""analysis.method = "auto" (the default): the coupled solver for our own FE bridge crossed by
vehicles with DOFs, the ISI otherwise; the result says which was used.

The rule is the one measured in bench/python/bench_interaction_sweep.py and stated in
Scenario.method. Its correctness reference: the ISI converges to the discrete fixed point the
coupled solver computes directly (Zhang & Xia 2013; trainbridge.coupled module docstring), so both
give the same run to the ISI's tolerance."""

from __future__ import annotations

import numpy as np
import pytest

from trainbridge.scenario import ScenarioError, load_scenario

BASE = """\
name = "method"
[bridge]
spans = [20.0]
elements_per_span = 8
damping = 0.02
[bridge.section]
E = 3.45e10
nu = 0.2
A = 7.0
Iy = 8.0
Iz = 60.0
J = 15.0
rho = 2500.0
polar_inertia = 1.7e5
added_mass = "10 t/m"
[train]
{train}
[track]
spectrum = "german_low"
band = [2.0, 80.0]
seed = 3
[analysis]
speed_kmh = 200
approach = 25.0
tail = 0.2
{analysis}
"""
VEHICLE = 'formation = ["ice3_trailer"]'


def load(tmp_path, train=VEHICLE, analysis=""):
    path = tmp_path / "m.toml"
    path.write_text(BASE.format(train=train, analysis=analysis))
    return load_scenario(path)


@pytest.mark.parametrize("train, analysis, expected", [
    (VEHICLE, "", "coupled"),
    (VEHICLE, 'method = "auto"', "coupled"),
    (VEHICLE, 'method = "isi"', "isi"),
    (VEHICLE, "modes = 10", "isi"),
    (VEHICLE, "[analysis.isi]\nmoving_masses = true", "isi"),
    ('library = "hslm_a1"', "", "isi"),
    (VEHICLE + "\nmoving_forces = true", "", "isi"),
])
def test_the_rule(tmp_path, train, analysis, expected):
    s = load(tmp_path, train, analysis)
    assert s.method() == expected
    assert s.summary()["analysis"]["method"] == expected


def test_auto_runs_the_coupled_solver_and_agrees_with_the_isi(tmp_path):
    """The default runs the coupled solver, says so in the metadata, and gives the ISI's run to its
    tolerance: wheel forces within 1e-3 of their largest dynamic part (the ISI stops when the
    relative force residual is below 1e-4; 10x for the residual-to-error gain of a converged
    contraction), deck displacements within 1e-3 of their peak."""
    auto = load(tmp_path).run(200 / 3.6)
    assert auto.iteration.method == "coupled" and auto.metadata["method"] == "coupled"
    isi = load(tmp_path, analysis='method = "isi"').run(200 / 3.6)
    assert isi.iteration.method == "isi" and isi.metadata["method"] == "isi" and isi.iteration.converged
    dynamic = np.abs(isi.forces - isi.static_forces[None]).max()
    assert np.abs(auto.forces - isi.forces).max() <= 1e-3 * dynamic
    peak = np.abs(isi.node_displacement[:, :, 2]).max()
    assert np.abs(auto.node_displacement[:, :, 2] - isi.node_displacement[:, :, 2]).max() <= 1e-3 * peak


def test_method_values(tmp_path):
    with pytest.raises(ScenarioError, match=r"analysis\.method"):
        load(tmp_path, analysis='method = "fastest"')
    with pytest.raises(ScenarioError, match=r"analysis\.modes: the coupled method"):
        load(tmp_path, analysis='method = "coupled"\nmodes = 4')


def test_the_kept_static_pass_is_the_static_pass_of_each_run(tmp_path):
    """The quasi-static pass a run returns (kept over runs at the same travel per step) equals
    Bridge.run_static_loads on that run's own positions (the direct solve) to round-off, at a
    first speed and at a second one that takes it from the kept blocks."""
    s = load(tmp_path, analysis='method = "isi"\n[analysis.time_step]\nmax_travel = 0.05\nmax_dt = 0.002')
    bridge, record = s.build_bridge(), s.record_nodes()
    for kmh in (200.0, 230.0):
        result = s.run(kmh / 3.6)
        forces = np.broadcast_to(result.static_forces[None], result.forces.shape)
        direct = bridge.run_static_loads(result.wheelset_position, forces, track_line=0, record_nodes=record)
        # positions on the grid to 1 nm: the displacement moves by < 1e-9 m x slope, far below 1e-10 of the peak
        np.testing.assert_allclose(result.static_node_displacement, direct, rtol=0, atol=1e-10 * np.abs(direct).max())
    assert len(s._static_blocks) == 1  # one grid served both speeds
