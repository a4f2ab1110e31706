"""The bundled scenarios (examples/scenarios/) load, summarise and run, checked against closed
forms, hand-computed masses and published (or independently computed) reference values."""

import dataclasses
import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

import trainbridge as tb
from references.analytic import (
    GRAVITY,
    moving_force_response,
    rayleigh_coefficients,
    simply_supported_bending_frequencies,
)
from trainbridge.scenario import ScenarioError, load_scenario
from tolerances import ROUND_OFF

SCENARIOS = Path(__file__).resolve().parents[2] / "examples" / "scenarios"
EXAMPLES = ["box_girder_ice3", "hslm_15m", "biggs_sprung_mass"]

# Inputs written in the example files' headers (repeated here as the independent side).
HSLM_SPAN, HSLM_EI, HSLM_MU = 15.0, 34e9 * 8.0 * 0.85**3 / 12, 2500.0 * 6.8 + 6300.0
BOX_MU = 2500.0 * 8.8889 + 12_000.0
BIGGS_MU, BIGGS_EI = 2303.0, 2.87e9 * 2.90


@pytest.fixture(scope="module")
def scenarios():
    return {name: load_scenario(SCENARIOS / f"{name}.toml") for name in EXAMPLES}


@pytest.fixture(scope="module")
def biggs_result(scenarios):
    s = scenarios["biggs_sprung_mass"]
    return s.run(s.speeds[0], threads=1)


def test_every_example_loads_with_a_summary(scenarios):
    """Each bundled file loads, has a header comment saying what it is, and its summary text names
    DOFs, masses, the lowest modes with their kind, the time step and the memory estimate."""
    for name, s in scenarios.items():
        assert s.text.startswith("#"), name
        text = s.summary_text()
        for word in ("free DOFs", "total mass", "t/m", "Hz (vertical)", "dt ", "samples", "MiB", "memory:"):
            assert word in text, (name, word)
        summary = s.summary()
        assert json.dumps(summary)  # JSON-able for `trainbridge info --json`-style use
        assert len(summary["bridge"]["frequencies"]) == 6


def test_hslm_15m_frequencies_match_the_closed_form(scenarios):
    """The 15 m span's vertical frequencies f_n = n^2 pi/(2 L^2) sqrt(EI/mu) (Euler-Bernoulli
    simply supported beam, e.g. Frýba 1972, ch. 1) from the section in the file header: 20 cubic elements are exact
    to < 1e-4 for n <= 3 (the Hermite element's error falls as (n h/L)^4)."""
    s = scenarios["hslm_15m"]
    info = s.bridge_info()
    vertical = [f for f, k in zip(info["frequencies"], info["mode_kinds"]) if k == "vertical"]
    expected = simply_supported_bending_frequencies(HSLM_SPAN, HSLM_EI, HSLM_MU, 3)
    np.testing.assert_allclose(vertical[:3], expected, rtol=1e-4)
    assert vertical[0] == pytest.approx(5.40, abs=0.01)  # the value quoted in the file header


def test_masses_by_hand(scenarios):
    """Bridge mass = mass per length x length (no lumped masses in the examples); train masses from
    the library data: ICE3 motor car m_c + 2 m_t + 4 m_w = 48 + 6.4 + 9.6 t, trailer 44 + 4.8 + 9.6
    t; an HSLM-A1 moving-force train carries N_axles x P / g; the Biggs vehicle 5750 kg."""
    box, hslm, biggs = scenarios["box_girder_ice3"], scenarios["hslm_15m"], scenarios["biggs_sprung_mass"]
    assert box.summary()["bridge"]["total_mass"] == pytest.approx(BOX_MU * 96.0, rel=ROUND_OFF)
    assert box.summary()["bridge"]["mass_per_length"]["deck"] == pytest.approx(BOX_MU, rel=ROUND_OFF)
    assert hslm.summary()["bridge"]["total_mass"] == pytest.approx(HSLM_MU * HSLM_SPAN, rel=ROUND_OFF)
    assert biggs.summary()["bridge"]["total_mass"] == pytest.approx(BIGGS_MU * 25.0, rel=ROUND_OFF)
    assert box.train_info()["mass"] == pytest.approx(2 * 64_000.0 + 6 * 58_400.0, rel=ROUND_OFF)
    a1 = hslm.train_info("hslm_a1")
    assert a1["n_axles"] == 50 and a1["mass"] == pytest.approx(50 * 170e3 / 9.81, rel=ROUND_OFF)
    assert a1["coach_length"] == 18.0  # EN 1991-2 Table 6.3, D of A1
    assert biggs.train_info()["mass"] == 5750.0


def test_speeds_and_cases(scenarios):
    """Speeds in km/h convert by 1/3.6; a range includes its stop; HSLM sweeps trains x speeds."""
    assert scenarios["box_girder_ice3"].speeds == pytest.approx([250 / 3.6, 300 / 3.6, 360 / 3.6], rel=1e-15)
    hslm = scenarios["hslm_15m"]
    assert hslm.speeds == pytest.approx([v / 3.6 for v in range(140, 421, 20)], rel=ROUND_OFF)
    assert len(hslm.cases) == 10 * 15
    assert {c.train for c in hslm.cases} == {f"hslm_a{k}" for k in range(1, 11)}
    assert len({c.label for c in hslm.cases}) == len(hslm.cases)  # file names stay distinct


def test_biggs_peak_deflection_matches_the_published_value(biggs_result):
    """Biggs 1964 / Yang & Yau 1997: peak mid-span deflection 2.4073 mm (the independent monolithic
    modal ODE solution of the moving sprung mass) within 1 %, the tolerance for a
    20-element FE beam with Newmark; the static pass under m_v g gives the closed form
    m_v g L^3/(48 EI) = 2.2062 mm at mid-span within 0.1 % (sampling of the load position, 5.6 mm
    steps, and the 40-element mesh)."""
    result = biggs_result
    assert result.iteration.converged
    mid = result.record_nodes.index(20)
    assert result.metadata["bridge_info"]["record_node_x"][mid] == 12.5
    peak = -result.node_displacement[:, mid, 2].min()
    assert peak == pytest.approx(2.4073e-3, rel=1e-2)
    static = result.static_node_displacement
    assert static.shape == result.node_displacement.shape
    assert -static[:, mid, 2].min() == pytest.approx(5750 * GRAVITY * 25.0**3 / (48 * BIGGS_EI), rel=1e-3)


def test_run_fills_the_contract_metadata(biggs_result):
    """Every metadata key a scenario run stores (docs/subsystems.md, "The deck description"), JSON-serialisable, and
    the record nodes are the user's nodes then every deck node."""
    result = biggs_result
    m = result.metadata
    assert json.loads(json.dumps(m)) == m
    assert m["scenario"] == (SCENARIOS / "biggs_sprung_mass.toml").read_text()
    assert m["scenario_path"] == str(SCENARIOS / "biggs_sprung_mass.toml")
    assert m["case"]["speed"] == pytest.approx(100 / 3.6) and m["case"]["speed_kmh"] == pytest.approx(100.0)
    assert "package_version" in m
    b = m["bridge_info"]
    for key in ("name", "n_dofs", "total_mass", "frequencies", "mode_kinds", "spans", "track_type", "rail_spacing",
                "record_node_x", "record_node_span", "deck_nodes"):
        assert key in b, key
    assert len(b["frequencies"]) >= 6 and len(b["mode_kinds"]) == len(b["frequencies"])
    assert b["spans"] == [[0.0, 25.0]] and b["rail_spacing"] == 1.435
    assert result.record_nodes[0] == 20 and sorted(result.record_nodes) == list(range(41))
    xs = [b["record_node_x"][k] for k in b["deck_nodes"]]
    assert xs == sorted(xs) and len(xs) == 41
    assert set(b["record_node_span"]) == {0}
    t = m["train_info"]
    assert (t["n_vehicles"], t["n_axles"], t["mass"]) == (1, 1, 5750.0)
    assert t["axle_loads"] == [pytest.approx(5750 * 9.81)]
    assert m["checks"] == {"code": "EN", "limits": {}, "line_speed": None}


def test_memory_estimate_counts_the_result_arrays(scenarios, biggs_result):
    """The 'result' estimate equals the bytes of the Result's arrays (counted with nbytes)."""
    s = scenarios["biggs_sprung_mass"]
    result = biggs_result
    arrays = [result.time, result.wheelset_position, result.forces, result.deck_motion, result.rail_excitation,
              result.node_displacement, result.node_acceleration, result.static_node_displacement]
    arrays += [a for v in result.vehicles for a in (v.u, v.v, v.a, v.floor_accelerations) if a is not None]
    counted = sum(a.nbytes for a in arrays)
    assert s.memory_estimate(s.speeds[0])["result"] == counted


@pytest.mark.slow  # 6 s in the full suite on the loaded 2-core machine (load ~7)
def test_hslm_run_matches_the_moving_force_closed_form(scenarios):
    """HSLM-A5 at 200 km/h over the 15 m span: the mid-span history equals the superposed Frýba
    closed form (Frýba, Vibration of solids and structures under moving loads, 1972; 42 axles at
    EN 1991-2 positions, Rayleigh damping 1.85 %
    at f1 and f2 = 4 f1 from the closed-form frequencies) within 1 % of its peak: the
    tolerance for a 20-element beam, here with dt = 1 ms (T1/185)."""
    s = scenarios["hslm_15m"]
    v = 200 / 3.6
    result = s.run(v, train="hslm_a5")
    assert result.metadata["case"]["train"] == "hslm_a5"
    mid = result.metadata["bridge_info"]["record_node_x"].index(7.5)
    w = -result.node_displacement[:, mid, 2]
    omega1 = 2 * math.pi * simply_supported_bending_frequencies(HSLM_SPAN, HSLM_EI, HSLM_MU, 1)[0]
    damping = rayleigh_coefficients(omega1, 4 * omega1, 0.0185)
    offsets = tb.train.hslm_a_axle_positions(14, 22.0, 2.0)
    ref = sum(moving_force_response(HSLM_SPAN, HSLM_EI, HSLM_MU, 170e3, v, 7.5, result.time - d / v,
                                    damping=damping, n_modes=40) for d in offsets)
    assert np.abs(w - ref).max() <= 1e-2 * ref.max()


@pytest.mark.slow  # 14 s in the full suite on the loaded 2-core machine (load ~7)
def test_box_girder_example_runs_like_the_direct_api(scenarios):
    """The scenario's run at 300 km/h equals trainbridge.simulate on objects built in Python with the
    numbers of the file (the sample box girder, trainbridge.samples, whose numbers tests/test_samples.py
    checks against the file; the same profile object): the scenario layer only translates (to rounding)."""
    s = scenarios["box_girder_ice3"]
    v = 300 / 3.6
    calls = []
    result = s.run(v, progress=lambda *a: calls.append(a))
    bridge = tb.samples.box_girder_3x32(10, damping="rayleigh:0.02")  # the file's { rayleigh = 0.02 }
    direct = tb.simulate(bridge, tb.Train.from_library("ice3_8car"), v, track=s.build_track(v),
                         dt=min(1e-3, 0.05 / v), approach=50.0, tail=1.0, record_nodes=result.record_nodes,
                         floor_points=[[8.0, 0.0], [-8.0, 0.0]])
    assert result.iteration.converged and result.iteration.passes == direct.iteration.passes
    np.testing.assert_allclose(result.node_displacement, direct.node_displacement, rtol=0,
                               atol=ROUND_OFF * np.abs(direct.node_displacement).max())
    assert [c[0] for c in calls] == list(range(1, result.iteration.passes + 1))  # one call per ISI pass
    spans = result.metadata["bridge_info"]["record_node_span"]
    xs = result.metadata["bridge_info"]["record_node_x"]
    # the two deck nodes at x = 32 m belong to span 0 (end) and span 1 (start)
    assert sorted(sp for sp, x in zip(spans, xs) if x == 32.0) == [0, 1]
    assert result.metadata["checks"]["line_speed"] == pytest.approx(300 / 3.6)


def test_relative_paths_resolve_against_the_scenario_directory(tmp_path, monkeypatch):
    """The Biggs example names its train file relatively; loaded from elsewhere it still works."""
    for name in ("biggs_sprung_mass.toml", "biggs_vehicle.toml"):
        shutil.copy(SCENARIOS / name, tmp_path / name)
    monkeypatch.chdir(Path("/"))
    s = load_scenario(tmp_path / "biggs_sprung_mass.toml")
    assert s.build_train().vehicles[0].kind == "sprung_masses"
    (tmp_path / "biggs_vehicle.toml").unlink()
    with pytest.raises(ScenarioError, match=r"train\.file"):
        load_scenario(tmp_path / "biggs_sprung_mass.toml")


def test_unit_strings_convert_to_si(tmp_path):
    """pint conversions as written in the files: 34.5 GPa, 12 t/m, 1 ms, 300 km/h."""
    s = load_scenario(SCENARIOS / "box_girder_ice3.toml")
    sec = s.spec.bridge.section
    assert (sec.E, sec.added_mass) == (3.45e10, 12_000.0)
    assert s.spec.analysis.time_step.max_dt == pytest.approx(1e-3, rel=1e-15)
    text = (SCENARIOS / "biggs_sprung_mass.toml").read_text().replace("speed_kmh = 100", 'speed = "300 km/h"')
    (tmp_path / "s.toml").write_text(text)
    shutil.copy(SCENARIOS / "biggs_vehicle.toml", tmp_path)
    assert load_scenario(tmp_path / "s.toml").speeds == [pytest.approx(300 / 3.6, rel=1e-15)]


MODEL = """
name = "two simply supported spans from a model file"
nodes = [{nodes}]
spans = [[0.0, 20.0], [20.0, 40.0]]
[sections.deck]
E = 3.0e10
nu = 0.2
A = 2.0
Iy = 0.5
Iz = 5.0
J = 1.0
rho = 2500.0
[[elements]]
section = "deck"
chain = [0, 1, 2, 3, 4]
[[elements]]
section = "deck"
chain = [5, 6, 7, 8, 9]
[[supports]]
node = 0
dofs = ["ux", "uy", "uz", "rx"]
[[supports]]
node = 4
dofs = ["uy", "uz", "rx"]
[[supports]]
node = 5
dofs = ["ux", "uy", "uz", "rx"]
[[supports]]
node = 9
dofs = ["uy", "uz", "rx"]
[[track_lines]]
nodes = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
[damping]
ratio = 0.02
"""


def test_model_file_equals_the_parametric_girder(tmp_path):
    """The same two 20 m simply supported spans written as a model file (nodes, elements, fork
    supports as Bridge.girder documents them, a track line over the deck joint) have the girder's
    DOFs, mass and frequencies (a second route to the same model)."""
    xs = [5.0 * k for k in range(5)] + [20.0 + 5.0 * k for k in range(5)]
    (tmp_path / "frame.toml").write_text(MODEL.format(nodes=", ".join(f"[{x}, 0.0, 0.0]" for x in xs)))
    common = '[train]\nlibrary = "hslm_a1"\n[analysis]\nspeed_kmh = 200\n'
    (tmp_path / "file.toml").write_text('[bridge]\nmodel = "frame.toml"\n' + common)
    (tmp_path / "girder.toml").write_text(
        "[bridge]\nspans = [20.0, 20.0]\nelements_per_span = 4\ndamping = 0.02\n[bridge.section]\nE = 3.0e10\n"
        "nu = 0.2\nA = 2.0\nIy = 0.5\nIz = 5.0\nJ = 1.0\nrho = 2500.0\n" + common)
    a, b = load_scenario(tmp_path / "file.toml"), load_scenario(tmp_path / "girder.toml")
    ia, ib = a.bridge_info(), b.bridge_info()
    assert ia["n_dofs"] == ib["n_dofs"] and ia["total_mass"] == pytest.approx(ib["total_mass"], rel=ROUND_OFF)
    np.testing.assert_allclose(ia["frequencies"], ib["frequencies"], rtol=1e-9)
    assert ia["spans"] == ib["spans"]
    assert a.build_bridge().rayleigh_coefficients == pytest.approx(b.build_bridge().rayleigh_coefficients, rel=1e-9)


def test_scenario_error_is_an_input_error():
    """ScenarioError is a trainbridge InputError (and a ValueError) with file, key and message."""
    err = ScenarioError("a.toml", "bridge.spans[2]", "-5.0 is out of range", "a value > 0")
    assert isinstance(err, tb.InputError) and isinstance(err, ValueError)
    assert str(err) == "a.toml: bridge.spans[2]: -5.0 is out of range; expected a value > 0"
    assert dataclasses.is_dataclass(load_scenario(SCENARIOS / "hslm_15m.toml").output)


def _biggs_variant(tmp_path, replace: dict[str, str], extra: str = "") -> Path:
    text = (SCENARIOS / "biggs_sprung_mass.toml").read_text()
    for old, new in replace.items():
        assert old in text
        text = text.replace(old, new)
    shutil.copy(SCENARIOS / "biggs_vehicle.toml", tmp_path)
    (tmp_path / "s.toml").write_text(text + extra)
    return tmp_path / "s.toml"


def test_measured_profile_track(tmp_path):
    """A measured profile (the package's example CSV, 0-200 m, units in its header) is read and
    used; the run's rail excitation under the single wheel is the file's vertical profile
    (z_left + z_right)/2 at the wheel position plus the deck motion (conventions.md). A profile that
    does not cover the approach is refused at load time, naming track.profile."""
    from trainbridge.irregularity import EXAMPLE_PROFILE_CSV

    shutil.copy(EXAMPLE_PROFILE_CSV, tmp_path / "profile.csv")
    path = _biggs_variant(tmp_path, {"dt = \"0.2 ms\"": "dt = \"1 ms\""}, '\n[track]\nprofile = "profile.csv"\n')
    s = load_scenario(path)
    result = s.run(s.speeds[0])
    data = np.genfromtxt(tmp_path / "profile.csv", delimiter=",", comments="#", skip_header=5)
    x = result.wheelset_position[:, 0]
    expected = np.interp(x, data[:, 0], 0.5 * (data[:, 1] + data[:, 2]) * 1e-3)
    irregularity = result.rail_excitation[:, 0, 0] - result.deck_motion[:, 0, 0]
    # the profile is a quintic spline through 0.25 m samples: within 2 % of the 5 mm amplitude of
    # linear interpolation between samples
    assert np.abs(irregularity - expected).max() <= 0.02 * np.abs(expected).max()
    path = _biggs_variant(tmp_path, {"approach = 0.0": "approach = 10.0"}, '\n[track]\nprofile = "profile.csv"\n')
    with pytest.raises(ScenarioError, match=r"track\.profile: the profile covers 0 to 200 m"):
        load_scenario(path)


def test_formation_train(tmp_path):
    """A formation of library vehicles with positions; the summary lists its mass by hand
    (motor 64 t + trailer 58.4 t)."""
    path = _biggs_variant(tmp_path, {'file = "biggs_vehicle.toml"': 'formation = ["ice3_motor", "ice3_trailer"]\n'
                                     'positions = [0.0, "25 m"]\nname = "two cars"'})
    s = load_scenario(path)
    t = s.build_train()
    assert t.name == "two cars" and list(t.positions) == [0.0, 25.0]
    assert s.train_info()["mass"] == pytest.approx(64_000.0 + 58_400.0)
    assert s.train_info()["coach_length"] == 24.775


def test_limit_names_are_those_of_the_indices():
    """[checks.limits] accepts exactly the overridable limits of trainbridge.indices, and a
    scenario's limits reach check_result through the result metadata (the override shows as the
    row's limit)."""
    from trainbridge.indices import LIMIT_NAMES
    from trainbridge.scenario.schema import LimitsSpec

    assert set(LimitsSpec.model_fields) == set(LIMIT_NAMES)


def test_checks_metadata_reaches_the_indices(tmp_path):
    """A limit override in the scenario file ends up as the check's limit (the metadata
    'checks' read by trainbridge.indices.check_result)."""
    from trainbridge.indices import check_result

    path = _biggs_variant(tmp_path, {}, '\n[checks]\ncode = "EN"\nline_speed_kmh = 120\n'
                                         '[checks.limits]\ndeck_acceleration = "0.25 m/s^2"\n')
    s = load_scenario(path)
    result = s.run(s.speeds[0])
    assert result.metadata["checks"] == {"code": "EN", "limits": {"deck_acceleration": 0.25},
                                         "line_speed": pytest.approx(120 / 3.6)}
    row = next(r for r in check_result(result).rows if r.name == "deck_acceleration")
    assert row.limit == 0.25


@pytest.mark.parametrize("analysis", ['method = "coupled"', "modes = 20", 'newmark = { alpha = -0.05 }'],
                         ids=["coupled", "modal", "hht"])
def test_biggs_by_other_analysis_options(tmp_path, analysis):
    """analysis.method = "coupled", analysis.modes and an HHT-alpha integrator reach simulate: each
    reproduces the Biggs peak 2.4073 mm (Biggs 1964, the sprung mass of Yang & Yau 1997) within 1 %
    (HHT's damping of alpha = -0.05 acts on the > 100 Hz modes, not on the 4.8 Hz response). The
    default method "auto" takes the coupled solver for this own FE beam and sprung mass, the
    modal bridge the ISI."""
    path = _biggs_variant(tmp_path, {"[analysis]\n": f"[analysis]\n{analysis}\n"})
    s = load_scenario(path)
    result = s.run(s.speeds[0])
    assert result.iteration.method == ("isi" if "modes" in analysis else "coupled")
    assert result.metadata["method"] == result.iteration.method
    assert -result.node_displacement[:, 0, 2].min() == pytest.approx(2.4073e-3, rel=1e-2)


def test_missing_or_unreadable_scenario_file(tmp_path):
    """A path that is not a file gives a ScenarioError naming it."""
    with pytest.raises(ScenarioError, match=r"no_such\.toml: \(file\): scenario file does not exist"):
        load_scenario(tmp_path / "no_such.toml")
    with pytest.raises(ScenarioError, match=r"is a directory"):
        load_scenario(tmp_path)


def test_one_track_sample_for_every_speed(scenarios):
    """The scenario's speeds share one irregularity sample, and a faster speed given later (a
    command-line sweep) gets the same one: the profile extends over the harmonic period (2.1 km
    for the 2-80 m band), which the runs of all these speeds fit in. It is the sample that
    generate_profile draws for the shortest run's length (the period, hence the series, does not
    depend on the length below it)."""
    from trainbridge.irregularity import generate_profile

    s = scenarios["box_girder_ice3"]
    slow, fast = s.build_track(250 / 3.6), s.build_track(500 / 3.6)
    assert slow is s.build_track(350 / 3.6) and fast is slow
    short = generate_profile("german_low", length=600.0, dx=0.25, band=(2.0, 80.0), seed=2013, x_start=slow.x_start)
    x = np.linspace(short.x_start, short.x_end, 2001)
    np.testing.assert_array_equal(slow.evaluate_components(x).as_array(), short.evaluate_components(x).as_array())
