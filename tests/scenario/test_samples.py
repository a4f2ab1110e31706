"""Irregularity samples in scenarios: ``[track] samples = N`` (seeds seed ... seed + N - 1) or
``seeds = [...]``; cases are trains x speeds x seeds; a run names its seed and method.

The reference for every sample is :func:`trainbridge.irregularity.generate_profile` called
directly with the scenario's spectrum, band, spacing and the seed (the documented public way to
draw one sample), and :func:`trainbridge.simulate` on objects built by hand from the file's numbers:
the scenario layer must only pass the right seed on."""

from __future__ import annotations

import math

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.irregularity import generate_profile, spectrum_set
from trainbridge.scenario import ScenarioError, load_scenario

BASE = """\
name = "samples"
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
formation = ["ice3_trailer"]
[track]
spectrum = "german_low"
band = [2.0, 80.0]
{track}
[analysis]
speeds_kmh = [200, 250]
approach = 25.0
tail = 0.2
{analysis}
"""


def write(tmp_path, track="seed = 7", analysis="", name="s.toml"):
    path = tmp_path / name
    path.write_text(BASE.format(track=track, analysis=analysis))
    return path


def test_samples_give_consecutive_seeds_and_cases_per_seed(tmp_path):
    """samples = 3 from seed 7: seeds 7, 8, 9; cases are speeds x seeds, the samples of a speed
    together, each named by its seed in its label and file name."""
    s = load_scenario(write(tmp_path, "seed = 7\nsamples = 3"))
    assert s.seeds == [7, 8, 9]
    cases = s.cases
    assert [(round(c.speed * 3.6), c.seed) for c in cases] == [(200, 7), (200, 8), (200, 9),
                                                               (250, 7), (250, 8), (250, 9)]
    assert cases[1].file_stem == "v0200.00kmh-seed8" and cases[1].label == "200.00 km/h seed 8"
    assert len({c.file_stem for c in cases}) == len(cases)  # one results file per case
    assert [c.seed for c in s.cases_at([300 / 3.6])] == [7, 8, 9]


def test_listed_seeds_and_one_sample_keep_todays_names(tmp_path):
    """seeds = [...] are taken as listed; a scenario with one sample keeps the file names without
    a seed (results of earlier sweeps stay valid), and a smooth track has the seed None."""
    s = load_scenario(write(tmp_path, "seeds = [11, 3]"))
    assert s.seeds == [11, 3] and [c.seed for c in s.cases] == [11, 3, 11, 3]
    one = load_scenario(write(tmp_path, "seed = 5", name="one.toml"))
    assert one.seeds == [5] and [c.file_stem for c in one.cases] == ["v0200.00kmh", "v0250.00kmh"]
    assert one.cases[0].seed == 5 and one.cases[0].label == "200.00 km/h"
    smooth = tmp_path / "smooth.toml"
    smooth.write_text(BASE.replace('spectrum = "german_low"\nband = [2.0, 80.0]\n', "").format(track="", analysis=""))
    flat = load_scenario(smooth)
    assert flat.seeds == [None] and flat.cases[0].seed is None and flat.build_track() is None


def test_each_seed_is_the_sample_generate_profile_draws(tmp_path):
    """build_track(speed, seed) is the sample generate_profile draws with that seed over the
    run's extent (exactly: the same series), and different seeds are different samples."""
    s = load_scenario(write(tmp_path, "seed = 7\nsamples = 2"))
    v = 250 / 3.6
    spectra = spectrum_set("german_low")
    for seed in (7, 8):
        track = s.build_track(v, seed)
        reference = generate_profile(spectra, length=800.0, dx=0.25, band=(2.0, 80.0), seed=seed,
                                     x_start=track.x_start)
        x = np.linspace(track.x_start, track.x_start + 800.0, 3001)
        for d in (0, 1, 2):
            np.testing.assert_array_equal(track.evaluate_components(x, d).as_array(),
                                          reference.evaluate_components(x, d).as_array())
    x = np.linspace(0.0, 20.0, 101)
    assert not np.allclose(s.build_track(v, 7).evaluate(x).z_left, s.build_track(v, 8).evaluate(x).z_left)
    assert s.build_track() is s.build_track(v, 7)  # the first seed by default


def test_one_profile_object_per_seed_for_every_speed(tmp_path):
    """A sample is generated once per seed and serves every speed whose run fits in its period
    (2.1 km for the 2-80 m band): the scenario's speeds and a faster one given later alike."""
    s = load_scenario(write(tmp_path, "seed = 7\nsamples = 2"))
    first = s.build_track(200 / 3.6, 8)
    assert s.build_track(250 / 3.6, 8) is first and s.build_track(500 / 3.6, 8) is first
    assert first.x_end - first.x_start == pytest.approx(first.period)
    assert s.build_track(200 / 3.6, 7) is not first


def test_run_uses_the_seed_and_records_it(tmp_path):
    """run(speed, seed=8) equals trainbridge.simulate over the sample generate_profile draws with
    seed 8, and its metadata records the seed and the method."""
    s = load_scenario(write(tmp_path, "seed = 7\nsamples = 2", 'method = "isi"'))
    v = 200 / 3.6
    result = s.run(v, seed=8)
    assert result.metadata["seed"] == 8 and result.metadata["case"]["seed"] == 8
    assert result.metadata["method"] == "isi"
    section = tb.Section(E=3.45e10, nu=0.2, A=7.0, Iy=8.0, Iz=60.0, J=15.0, rho=2500.0, polar_inertia=1.7e5,
                         added_mass=10e3)
    bridge = tb.Bridge.girder([20.0], 8, section, damping=0.02)
    track = s.build_track(v, 8)
    reference = generate_profile(spectrum_set("german_low"), length=track.length, dx=0.25, band=(2.0, 80.0),
                                 seed=8, x_start=track.x_start)
    direct = tb.simulate(bridge, tb.Train([tb.Vehicle.from_library("ice3_trailer")], name="formation"), v,
                         track=reference, dt=min(1e-3, 0.05 / v), approach=25.0, tail=0.2,
                         record_nodes=result.record_nodes)
    # the same computation on the same inputs: equal to round-off of the summation order
    np.testing.assert_allclose(result.forces, direct.forces, rtol=0, atol=1e-9 * np.abs(direct.forces).max())
    other = s.run(v, seed=7)
    assert other.metadata["seed"] == 7
    assert np.abs(other.forces - result.forces).max() > 1e-3 * np.abs(result.static_forces).max()


@pytest.mark.parametrize("track, key, problem", [
    ("seed = 1\nsamples = 0", "track.samples", "1"),
    ("seed = 1\nsamples = 2.0", "track.samples", "integer"),
    ("seeds = []", "track.seeds", "at least 1"),
    ("seeds = [1, -2]", "track.seeds[1]", "0"),
    ("seeds = [4, 5, 4]", "track.seeds[2]", "listed twice"),
    ("seed = 1\nseeds = [2, 3]", "track.seed", "together with track.seeds"),
    ("samples = 3\nseeds = [2, 3]", "track.samples", "together with track.seeds"),
    ("samples = 3", "track.seed", "missing"),
])
def test_bad_samples_name_the_key(tmp_path, track, key, problem):
    with pytest.raises(ScenarioError) as info:
        load_scenario(write(tmp_path, track))
    assert info.value.key == key and problem in str(info.value), str(info.value)


def test_samples_need_a_spectrum(tmp_path):
    """samples or seeds without a spectrum (smooth track) or with a measured profile are errors."""
    smooth = BASE.replace('spectrum = "german_low"\nband = [2.0, 80.0]\n', "")
    path = tmp_path / "smooth.toml"
    path.write_text(smooth.format(track="samples = 3", analysis=""))
    with pytest.raises(ScenarioError, match=r"track\.samples: given without track\.spectrum"):
        load_scenario(path)
    path.write_text(BASE.replace('spectrum = "german_low"\nband = [2.0, 80.0]\n', 'profile = "p.csv"\n')
                    .format(track="seeds = [1, 2]", analysis=""))
    with pytest.raises(ScenarioError, match=r"track\.seeds: not allowed with track\.profile"):
        load_scenario(path)


def test_a_seed_the_track_cannot_take(tmp_path):
    """run/build_track with a seed on a smooth track, or a seed that is no integer >= 0, name
    track.seed."""
    path = tmp_path / "smooth.toml"
    path.write_text(BASE.replace('spectrum = "german_low"\nband = [2.0, 80.0]\n', "").format(track="", analysis=""))
    smooth = load_scenario(path)
    with pytest.raises(ScenarioError, match=r"track\.seed: seed 3 given, but the track has no spectrum"):
        smooth.run(200 / 3.6, seed=3)
    s = load_scenario(write(tmp_path))
    for bad in (-1, 1.5, True, "2"):
        with pytest.raises(ScenarioError, match=r"track\.seed: seed .* is not an integer >= 0"):
            s.build_track(200 / 3.6, bad)


def test_summary_names_the_samples(tmp_path):
    s = load_scenario(write(tmp_path, "seed = 7\nsamples = 25"))
    assert s.summary()["track"]["seeds"] == list(range(7, 32))
    assert "25 samples, seeds 7-31" in s.summary_text()
    assert math.isclose(s.summary()["track"]["band"][1], 80.0)


def test_a_case_gives_the_same_bits_whatever_ran_before(tmp_path):
    """The kept irregularity grids and quasi-static pass are functions of the case alone: a case
    run after others in one Scenario (a sweep worker) equals, bit for bit, the same case run first
    in a fresh one (a resumed sweep in a new process)."""
    path = write(tmp_path, "seed = 7\nsamples = 2")
    v, other = 250 / 3.6, 200 / 3.6
    worker = load_scenario(path)
    worker.run(other, seed=8)
    worker.run(other, seed=7)
    late = worker.run(v, seed=8)
    fresh = load_scenario(path).run(v, seed=8)
    for name in ("forces", "rail_excitation", "deck_motion", "node_displacement", "node_acceleration",
                 "static_node_displacement"):
        np.testing.assert_array_equal(getattr(late, name), getattr(fresh, name), err_msg=name)
