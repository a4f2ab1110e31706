"""Bundled examples run as tests and are checked against an independent number; each bundled
scenario's ``--check`` ends as its comment states."""

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from references.analytic import simply_supported_bending_frequencies

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_moving_force_girder_example():
    """The demo's first vertical frequency is the simply supported closed form with the ballast's
    mass (μ = ρA + 12 t/m; Frýba 1999 / Clough & Penzien ω = (nπ/L)² √(EI/μ)) to the 16-element mesh error (< 1e-5),
    R1's quoted 5.12 Hz within 1 %, and the three identical spans respond identically (to rounding)."""
    result = load("moving_force_girder").main()
    mu = 2500.0 * 8.8889 + 12_000.0
    f1 = simply_supported_bending_frequencies(32.0, 3.45e10 * 10.947, mu, 1)[0]
    assert math.isclose(result["frequencies"][0], f1, rel_tol=1e-5)
    assert abs(result["frequencies"][0] / 5.12 - 1) < 1e-2
    np.testing.assert_allclose(result["deflection"], result["deflection"][0], rtol=1e-9)
    assert np.all(result["daf"] > 1.0)


@pytest.mark.slow  # 11 s in the full suite on the loaded 2-core machine (load ~7)
def test_isi_box_girder_example(tmp_path):
    """The demo's ISI run converges, and its mid-span deflection histories equal the fully coupled
    solver's (a second method in the project) to 1e-3 of the peak: ISI runs at its default 1e-4
    tolerance, and the coupled solution is exact for the same discrete model."""
    import trainbridge as tb

    module = load("isi_box_girder")
    result = module.main(save=str(tmp_path / "demo.npz"))
    assert result.iteration.converged
    assert (tmp_path / "demo.npz").exists()
    bridge = module.box_girder_bridge()
    train = tb.Train.from_library("ice3_8car")
    track = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=800.0, dx=0.25, band=(2.0, 80.0),
                                seed=2013, x_start=-350.0)
    coupled = tb.simulate(bridge, train, 300 / 3.6, track=track, approach=50.0, tail=1.0, record_nodes=[5, 16, 27],
                          method="coupled")
    w_isi, w_cp = result.node_displacement[:, :, 2], coupled.node_displacement[:, :, 2]
    assert np.abs(w_isi - w_cp).max() <= 1e-3 * np.abs(w_cp).max()


# ------------------------------------------------------------ each scenario's --check verdict
SCENARIOS = EXAMPLES / "scenarios"
#: (scenario, the one case run here: --speed and --train); the expensive ones run one speed only
CHECKED_EXAMPLES = [
    ("biggs_sprung_mass", []),
    ("hslm_15m", ["--speed", "360", "--train", "hslm_a1"]),
    ("hslm_2x20m", ["--speed", "380", "--train", "hslm_a1"]),
    pytest.param("box_girder_ice3", ["--speed", "360"], marks=pytest.mark.slow),
    pytest.param("box_girder_imported", [], marks=pytest.mark.slow),
    pytest.param("box_girder_modal", [], marks=pytest.mark.slow),
    pytest.param("box_girder_opensees", [], marks=pytest.mark.slow),
    pytest.param("box_girder_batch", [], marks=pytest.mark.slow),
]


def test_every_bundled_scenario_states_its_verdict():
    """Each scenario file of examples/scenarios (a file with an [analysis] table; the others are
    train files) is run by the verdict test below and says in its comment what --check gives."""
    names = {p.stem for p in SCENARIOS.glob("*.toml") if "\n[analysis]" in p.read_text()}
    listed = {case.values[0] if hasattr(case, "values") else case[0] for case in CHECKED_EXAMPLES}
    assert names == listed
    for name in names:
        stated_verdict(SCENARIOS / f"{name}.toml")


def stated_verdict(path):
    """What the scenario's comment says ``--check`` gives: the line ``# --check: VERDICT ...``, and
    the checks named (in backticks) on the ``# not evaluated:`` and ``# fails:`` lines after it."""
    import re

    text = path.read_text()
    match = re.search(r"^# --check: (PASS|FAIL|INCOMPLETE)\b", text, re.M)
    assert match, f"{path.name}: no '# --check: PASS|FAIL|INCOMPLETE' line in its comment"

    def named(label):
        line = re.search(rf"^# {label}:(.*(?:\n#  .*)*)", text, re.M)
        return set(re.findall(r"`([a-z0-9_]+)`", line.group(1))) if line else set()

    return match.group(1), named("not evaluated"), named("fails")


@pytest.mark.slow  # 145 s in the full suite on the loaded 2-core machine (load ~7)
@pytest.mark.parametrize("name, options", CHECKED_EXAMPLES)
def test_example_check_gives_the_verdict_its_comment_states(name, options, tmp_path, capsys):
    """Every bundled scenario's ``--check`` ends as its comment says, for the reason it says: the
    checks that fail are those it names, and so are those that cannot be evaluated (a check it
    names as not evaluated may instead be reported as not applicable, the clearer form)."""
    from trainbridge.cli import main

    verdict, not_evaluated, fails = stated_verdict(SCENARIOS / f"{name}.toml")
    results = tmp_path / f"{name}.nc"
    assert main(["run", str(SCENARIOS / f"{name}.toml"), *options, "-o", str(results), "-q"]) == 0
    capsys.readouterr()
    code = main(["check", str(results), "--json"])
    report = json.loads(capsys.readouterr().out)
    failed = {row["name"] for row in report["rows"] if not row["passed"]}
    skipped = set(report["skipped"])
    assert failed == fails
    assert skipped <= not_evaluated
    assert not_evaluated <= skipped | set(report["not_applicable"])
    expected_code = {"PASS": 0, "FAIL": 1, "INCOMPLETE": 5}[verdict]
    if verdict == "INCOMPLETE" and not skipped:  # what it could not evaluate is now "not applicable"
        expected_code = 0
    assert code == expected_code
