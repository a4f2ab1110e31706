"""[analysis] acceleration / final_speed_kmh / longitudinal_force: a scenario case is the Python
API's run with a ConstantAcceleration from the case's speed (the same call, to round-off), and
the keys' misuse is an input error naming the key."""

import warnings
from pathlib import Path

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.motion import ConstantAcceleration
from trainbridge.scenario import ScenarioError, load_scenario
from tolerances import ROUND_OFF

DATA = Path(__file__).parent / "data"


def test_a_braking_case_is_the_api_run():
    s = load_scenario(DATA / "braking.toml")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        result = s.run(200 / 3.6)
        api = tb.simulate(s.build_bridge(), s.build_train(), None, motion=ConstantAcceleration(200 / 3.6, -1.2),
                          longitudinal_force="include", dt=1e-3, approach=10.0, tail=0.2,
                          record_nodes=s.record_nodes(), method=s.method())
    assert np.max(np.abs(result.node_displacement - api.node_displacement)) <= ROUND_OFF * np.max(
        np.abs(api.node_displacement))
    np.testing.assert_allclose(result.speeds, 200 / 3.6 - 1.2 * result.time, rtol=ROUND_OFF)
    assert result.metadata["longitudinal_force"] == "include"
    assert result.static_node_displacement is not None


def _edited(tmp_path, old, new):
    text = (DATA / "braking.toml").read_text()
    assert old in text
    path = tmp_path / "case.toml"
    path.write_text(text.replace(old, new))
    return path


@pytest.mark.parametrize("old, new, key", [
    ('acceleration = "-1.2 m/s^2"', 'acceleration = "-12 m/s^2"', "analysis.acceleration"),
    ('acceleration = "-1.2 m/s^2"', 'acceleration = "-1.2 m/s"', "analysis.acceleration"),
    ('acceleration = "-1.2 m/s^2"', "final_speed_kmh = 100", "analysis.final_speed_kmh"),
    ('acceleration = "-1.2 m/s^2"', 'acceleration = 1.0\nfinal_speed_kmh = 150', "analysis.final_speed_kmh"),
    ('longitudinal_force = "include"', 'longitudinal_force = "yes"', "analysis.longitudinal_force"),
])
def test_bad_keys_are_named(tmp_path, old, new, key):
    with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
        s = load_scenario(_edited(tmp_path, old, new))
        s.run(200 / 3.6)
