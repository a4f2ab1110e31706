"""Scenario files: a whole analysis (bridge, train, track, speeds, outputs, checks) in one TOML file.

>>> from trainbridge.scenario import load_scenario
>>> scenario = load_scenario("examples/scenarios/hslm_15m.toml")   # doctest: +SKIP
>>> print(scenario.summary_text())                                 # doctest: +SKIP
>>> result = scenario.run(scenario.speeds[0], train="hslm_a1")     # doctest: +SKIP

The tables and keys are the pydantic models of :mod:`trainbridge.scenario.schema` (the bundled
files in ``examples/scenarios/`` show them in use); bridge model files are described in
:mod:`trainbridge.scenario.model_file`. Bad input gives a :class:`ScenarioError`
``"<file>: <key path>: <problem>; expected <what>"``.
"""

from trainbridge.scenario.load import Case, OutputSettings, Scenario, load_scenario, load_scenario_text
from trainbridge.scenario.errors import ScenarioError

__all__ = ["Case", "OutputSettings", "Scenario", "ScenarioError", "load_scenario", "load_scenario_text"]
