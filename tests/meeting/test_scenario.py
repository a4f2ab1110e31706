"""Several trains from a scenario file: [[trains]], [meeting] and bridge.additional_tracks.

The scenario's runs must be the Python API's (the same simulate call, compared to round-off), and
its symmetric meeting (equal trains and speeds, lines at ±e, meeting at midspan) must leave the
midspan untwisted, by the symmetry argument of test_symmetric_meeting.py."""

import warnings
from pathlib import Path

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.crossing import TrainRun
from trainbridge.scenario import ScenarioError, load_scenario
from tolerances import ROUND_OFF

DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="module")
def scenario():
    return load_scenario(DATA / "meeting_double_track.toml")


def test_cases_are_the_meeting_points(scenario):
    assert scenario.train_names == ["meeting at 8 m", "meeting at 12 m", "meeting at 16 m"]
    assert [c.label for c in scenario.cases] == [f"meeting at {x} m 270.00 km/h" for x in (8, 12, 16)]
    assert scenario.method("meeting at 12 m") == "isi"
    bridge = scenario.build_bridge()
    assert [line.eccentricity for line in bridge.track_lines] == [2.3, -2.3]
    text = scenario.summary_text()
    assert "track line 1, direction +1" in text and "track line 2, direction -1" in text


def test_a_scenario_case_is_the_api_run(scenario):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        result = scenario.run(270 / 3.6, train="meeting at 12 m")
        nodes = scenario.record_nodes()
        train = tb.Train.hslm_a(1).as_moving_forces()
        api = tb.simulate(scenario.build_bridge(), [TrainRun(train, 75.0, track_line=0, direction=1),
                                                    TrainRun(train, 75.0, track_line=1, direction=-1)], None,
                          dt=2e-3, meeting_point=12.0, record_nodes=nodes)
    # the same call: bit-for-bit up to the order of operations (round-off)
    assert np.max(np.abs(result.node_displacement - api.node_displacement)) <= ROUND_OFF * np.max(
        np.abs(api.node_displacement))
    assert result.metadata["meeting_point"] == 12.0
    assert result.metadata["wheelset_track_line"][-1] == 1
    mid = nodes.index(int(scenario.build_bridge().track_lines[0].nodes[6]))
    twist = np.max(np.abs(result.node_displacement[:, :, 3]))
    assert np.max(np.abs(result.node_displacement[:, mid, 3])) < 1e-10 * twist  # symmetric meeting
    # the quasi-static pass loads each train on its own line: its midspan twist cancels too
    static = result.static_node_displacement
    assert np.max(np.abs(static[:, mid, 3])) < 1e-10 * np.max(np.abs(static[:, :, 3]))
    assert np.max(np.abs(static[:, :, 3])) > 0


def _edited(tmp_path, old, new):
    text = (DATA / "meeting_double_track.toml").read_text()
    assert old in text
    path = tmp_path / "meeting.toml"
    path.write_text(text.replace(old, new))
    return path


@pytest.mark.parametrize("old, new, key, problem", [
    ('[[trains]]\ntrack_line = 1\ndirection = 1', '[[trains]]\ntrack_line = 1\ndirection = 2', "trains[0].direction",
     ""),
    ('speed_kmh = 270', 'speed_kmh = 270\nmethod = "coupled"', "analysis.method", "'coupled' with [[trains]]"),
    ('track_line = 1\ndirection = 1', 'track_line = 1\ndirection = 1\ntrain = "ice3_8car"', "trains[0].train",
     "not a train of the [train] table"),
])
def test_bad_trains_tables(tmp_path, old, new, key, problem):
    with pytest.raises(ScenarioError) as err:
        load_scenario(_edited(tmp_path, old, new))
    assert err.value.key == key and problem in str(err.value)


def test_a_track_line_the_bridge_does_not_have(tmp_path):
    s = load_scenario(_edited(tmp_path, "track_line = 2", "track_line = 3"))
    with pytest.raises(ScenarioError) as err:
        s.run(75.0)
    assert err.value.key == "trains" and "track_line 2 does not exist; the bridge has 2" in str(err.value)


def test_meeting_without_trains(tmp_path):
    text = (DATA / "meeting_double_track.toml").read_text()
    head, _, tail = text.partition("[[trains]]")
    path = tmp_path / "m.toml"
    path.write_text(head + "[meeting]" + tail.partition("[meeting]")[2])
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    assert err.value.key == "meeting"


@pytest.mark.slow  # 11 s in the full suite on the loaded 2-core machine (load ~7)
def test_sweep_puts_the_meeting_points_on_the_train_axis(scenario, tmp_path):
    """Meetings at 8 m and 16 m of equal trains at equal speeds are mirror images about midspan
    (rotation by 180° about the vertical axis at midspan): equal deck peaks."""
    import xarray as xr

    from trainbridge.sweep import run_sweep

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        summary = run_sweep(scenario, tmp_path / "sweep", workers=1)
    ds = (summary.dataset if isinstance(summary.dataset, xr.Dataset)
          else xr.open_dataset(tmp_path / "sweep" / "sweep.nc"))
    assert list(ds["train"].values) == ["meeting at 8 m", "meeting at 12 m", "meeting at 16 m"]
    assert ds.attrs.get("solver") != "modal"  # the moving-force kernel does not apply to [[trains]]
    for name in ("deck_twist", "deck_displacement"):
        values = ds[name].values[:, 0, 0]
        assert values[0] == pytest.approx(values[2], rel=1e-7), name  # round-off of the mirrored runs
