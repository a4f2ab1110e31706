"""[output] sections / load_effects and [checks] track_maintenance in a scenario file (plumbing:
the values are verified in test_static_influence.py and test_moving_force.py)."""

from pathlib import Path

import pytest

from trainbridge.scenario import ScenarioError, load_scenario_text

BASE = """
name = "le"
[bridge]
name = "20 m"
spans = ["20 m"]
elements_per_span = 10
[bridge.section]
E = "34 GPa"
nu = 0.2
A = "6.8 m^2"
Iy = "0.40942 m^4"
Iz = "36.267 m^4"
J = "1.5231 m^4"
rho = "2500 kg/m^3"
polar_inertia = "2e5 kg m^2/m"
[train]
library = ["hslm_a1"]
moving_forces = true
[analysis]
speed_kmh = 200
approach = "0 m"
tail = "0.1 s"
dt = "1.5 ms"
[output]
{output}
[checks]
code = "EN"
{checks}
"""


def _scenario(tmp_path, output="", checks=""):
    text = BASE.format(output=output, checks=checks)
    return load_scenario_text(text, Path(tmp_path) / "le.toml")


def test_sections_and_presets_reach_the_result(tmp_path):
    sc = _scenario(tmp_path, 'sections = [6.0, {x = 12.0, label = "pier side", track_line = 1}]\nload_effects = true',
                   'track_maintenance = "standard"')
    result = sc.run(200 / 3.6)
    labels = [s["label"] for s in result.load_effects.sections]
    assert labels == ["x = 6 m", "pier side", "span 1 midspan", "support 1 reaction", "support 2 reaction"]
    assert result.metadata["track_maintenance"] == "standard"


@pytest.mark.parametrize("entry, words", [("[99.0]", "outside track line 1"), ('["middle"]', "unknown preset"),
                                          ("[{x = 1.0, track_line = 0}]", "track line from 1")])
def test_bad_sections_name_the_key(tmp_path, entry, words):
    sc = _scenario(tmp_path, f"sections = {entry}")
    with pytest.raises(ScenarioError, match=words) as err:
        sc.run(200 / 3.6)
    assert "output.sections" in str(err.value)
