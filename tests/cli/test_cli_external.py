"""``trainbridge info`` and ``trainbridge run --check`` on scenarios whose bridge comes from another
program (examples/scenarios/box_girder_{imported,modal,opensees,batch}.toml), each in a temporary
directory, and the broken ones with their key paths and exit code 2.

Verification (docs/scenario.md "Bridges from other programs"):
- imported matrices: the files are our own 16-element box girder exported with 17 significant
  digits (tests/scenario/test_external_bridges.py checks the files are the generator's), so the
  run must give the parametric scenario's peaks to 1e-9 of each peak (identical K, M, C; only the
  round-off of two assemblies of the same factor differs, ~1e-13);
- OpenSees: OpenSees' own elasticBeamColumn model of the same girder (examples/external/
  box_girder_model.py with the companion torsional inertia, examples/scenarios/
  box_girder_opensees_model.py) agrees with the imported matrices on the deck peaks to 1e-4
  (measured 5e-7): the models differ only in the Rayleigh coefficients (closed-form f1 and 4 f1
  against the FE's first two vertical frequencies, 1e-4 apart) and in OpenSees' own assembly;
- batch: the same OpenSees model run by examples/external/opensees_batch_job.py in its own
  process gives the live OpenSees bridge's pass to the last bit (docs/external-bridges.md), so its
  peaks equal the OpenSees scenario's to 1e-9;
- a bridge without a quasi-static pass: `run --check` gives the verdict of its checks, and with a
  dynamic-amplification limit (`trainbridge check --limit dynamic_amplification=...`) the check is
  not evaluated, with its reason, and the command exits 5 (incomplete), never 0.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import trainbridge as tb
from scenario.external_scenarios import BROKEN, broken_scenario, copy_examples, parametric
from trainbridge.cli import EXIT_CHECK_INCOMPLETE, EXIT_INPUT, main
from trainbridge.results import Result
from trainbridge.scenario import load_scenario


def _deck_peaks(result, like=None) -> dict[str, float]:
    """Deck peaks of ``result``; the acceleration filtered at the EN 1990 A2 cut-off of ``like``
    (default its own: a batch program tells no frequencies, so it is filtered at another run's)."""
    from trainbridge.indices import deck

    cutoff = float(np.max(deck.deck_acceleration_cutoffs(like if like is not None else result)))
    peaks = tb.peaks(result)
    return {"deck_acceleration": float(np.nanmax(np.abs(deck.deck_acceleration(result, cutoff=cutoff)))),
            "deck_displacement": peaks["deck_displacement"], "deck_twist": peaks["deck_twist"]}


@pytest.fixture(scope="module")
def examples(tmp_path_factory):
    return copy_examples(tmp_path_factory.mktemp("cli_external"))


@pytest.fixture(scope="module")
def runs(examples):
    """Results of the command's runs, by name, computed once per module (kept in memory)."""
    return {}


def _run(examples, runs, name: str, path, capsys) -> tuple[int, Result, str]:
    """``trainbridge run PATH --check -o <name>.nc -q`` in the examples' temporary directory:
    (exit code, the results file loaded, the check table)."""
    if name not in runs:
        out = examples["matrices"].parent / f"{name}.nc"
        code = main(["run", str(path), "--check", "-o", str(out), "-q"])
        captured = capsys.readouterr()
        result = Result.load(out)
        subsystem = result.metadata.get("bridge_subsystem")
        if subsystem is not None:  # the command says which program's bridge ran, and without what
            assert f"bridge {subsystem['name']!r}: {subsystem['description']}; not computed" in captured.err
        runs[name] = (code, result, captured.out)
    return runs[name]


def _verdict(report) -> int:
    return 0 if report.passed else (1 if report.failed else EXIT_CHECK_INCOMPLETE)


def _no_static_pass(examples, name: str, result, capsys, why: str) -> None:
    """`trainbridge check` with a dynamic-amplification limit on a run without a quasi-static pass:
    exit 5 (nothing failed that could be evaluated... or 1 if something did) and the reason."""
    report = tb.check_result(result, limits={"dynamic_amplification": 1.5})
    code = main(["check", str(examples["matrices"].parent / f"{name}.nc"), "--limit", "dynamic_amplification=1.5"])
    out = capsys.readouterr().out
    assert code == _verdict(report) and code != 0, out
    # the table wraps its reason lines at 100 columns, so compare with the line breaks undone
    assert why in " ".join(out.split()), out


# ------------------------------------------------------------------------------------ info
@pytest.mark.parametrize("kind", ["matrices", "modes", "opensees", "batch"])
def test_info_tells_kind_files_and_what_the_model_knows(examples, kind, capsys):
    """info exits 0 and prints the kind, the source files and the frequencies where the bridge
    gives them (a batch program cannot tell: the example states them in bridge.batch.frequencies);
    the first vertical frequency of the 32 m spans is the Euler-Bernoulli closed form
    pi/(2 L^2) sqrt(EI/m) = 5.10 Hz within the mesh and model differences (0.2 %)."""
    assert main(["info", str(examples[kind])]) == 0
    text = capsys.readouterr().out
    kinds = {"matrices": "imported matrices", "modes": "modal table", "opensees": "live OpenSeesPy model",
             "batch": "batch program"}
    assert f"kind: {kinds[kind]}" in text
    files = {"matrices": "bridge.matrices.path/K.mtx", "modes": "bridge.modes.path/shapes.csv",
             "opensees": "bridge.opensees.script", "batch": "bridge.batch.nodes"}
    assert files[kind] in text
    assert "spans: 3 × 32 m" in text
    line = next(t for t in text.splitlines() if "lowest modes:" in t)
    first = float(line.split("lowest modes:")[1].split("Hz")[0])
    closed_form = math.pi / (2 * 32.0**2) * math.sqrt(34.5e9 * 10.947 / (2500 * 8.8889 + 12000))
    assert first == pytest.approx(closed_form, rel=2e-3)


def test_info_of_a_batch_bridge_without_frequencies_says_they_are_not_known(examples, capsys):
    """A batch program cannot tell its frequencies: without bridge.batch.frequencies, info says
    they are not known."""
    text = examples["batch"].read_text(encoding="utf-8")
    assert text.count("\nfrequencies = [") == 1
    path = examples["batch"].with_name("batch_without_frequencies.toml")
    path.write_text("\n".join(l for l in text.splitlines() if not l.startswith("frequencies = [")), encoding="utf-8")
    assert main(["info", str(path)]) == 0
    line = next(t for t in capsys.readouterr().out.splitlines() if "lowest modes:" in t)
    assert "not known" in line


def test_batch_frequencies_fewer_than_three_name_the_key(examples, capsys):
    """The cut-off max(30 Hz, 1.5 f1, f3) needs the third frequency: two are an input error (exit 2)
    naming bridge.batch.frequencies."""
    text = examples["batch"].read_text(encoding="utf-8")
    path = examples["batch"].with_name("batch_two_frequencies.toml")
    path.write_text(text.replace('frequencies = ["5.0959 Hz", "20.384 Hz", "45.867 Hz"]',
                                 'frequencies = ["5.0959 Hz", "20.384 Hz"]'), encoding="utf-8")
    assert main(["info", str(path)]) == 2
    assert "bridge.batch.frequencies" in capsys.readouterr().err


# ------------------------------------------------------------------------------------- run
@pytest.mark.slow
def test_run_imported_matrices_gives_the_parametric_peaks(examples, runs, capsys):
    """The imported-matrix scenario through the command: the same verdict (exit code) and every
    peak of the parametric scenario of the girder it was exported from, to 1e-9 of the peak."""
    own = load_scenario(parametric(examples["matrices"].parent))
    reference = own.run(own.speeds[0])
    report = tb.check_result(reference)
    code, result, out = _run(examples, runs, "imported", examples["matrices"], capsys)
    assert code == _verdict(report), out
    assert result.static_node_displacement is not None  # our own FE bridge: the quasi-static pass too
    expected, got = tb.peaks(reference), tb.peaks(result)
    for key, value in expected.items():
        assert got[key] == pytest.approx(value, rel=1e-9, abs=1e-15, nan_ok=True), key  # NaN: not applicable in both


@pytest.mark.slow
def test_run_modal_table_says_why_the_amplification_is_missing(examples, runs, capsys):
    """The modal-table scenario runs end to end with the verdict of its checks; checked with a
    dynamic-amplification limit, the table says why the amplification is not there, and the command
    does not exit 0.
    Its peaks against analysis.modes are in tests/scenario/test_external_bridges.py."""
    code, result, out = _run(examples, runs, "modal", examples["modes"], capsys)
    assert code == _verdict(tb.check_result(result)), out
    assert result.static_node_displacement is None
    _no_static_pass(examples, "modal", result, capsys, "not computed: the bridge is a modal table")
    assert result.metadata["bridge_subsystem"]["kind"] == "modes"
    assert math.isfinite(tb.peaks(result)["deck_acceleration"])


@pytest.mark.slow
def test_run_opensees_agrees_with_the_imported_matrices(examples, runs, capsys):
    """The live OpenSees model through the command, against the imported matrices of our own
    girder under the same moving forces: deck peaks to 1e-4 (the two models' differences,
    module docstring; the accelerations filtered alike, :func:`_deck_peaks`); no quasi-static
    pass."""
    code, result, out = _run(examples, runs, "opensees", examples["opensees"], capsys)
    assert code == _verdict(tb.check_result(result)), out
    _no_static_pass(examples, "opensees", result, capsys, "not computed: the bridge is a live OpenSeesPy model")
    # the imported matrices under the OpenSees scenario's train, track and time grid
    text = examples["opensees"].read_text()
    head, rest = text.split("\n[bridge]", 1)
    tail = rest.split("\n[train]", 1)[1].replace("record_nodes = [108, 208, 308]", "record_nodes = [8, 25, 42]")
    bridge = examples["matrices"].read_text().split("\n[bridge]", 1)[1].split("\n[train]", 1)[0]
    forces = examples["matrices"].with_name("box_girder_imported_forces.toml")
    forces.write_text(head.replace('name = "box_girder_opensees"', 'name = "box_girder_imported_forces"')
                      + "\n[bridge]" + bridge + "\n[train]" + tail)
    _, imported, _ = _run(examples, runs, "imported_forces", forces, capsys)
    # the OpenSees deck knows its mode kinds (OpenSeesBridge.deck): the same EN cut-off, the third
    # vertical frequency of a span (45.9 Hz), as our import of the same girder
    from trainbridge.indices import deck

    np.testing.assert_allclose(deck.deck_acceleration_cutoffs(result), deck.deck_acceleration_cutoffs(imported),
                               rtol=1e-6)  # eigenvalues of one discrete model by two solvers
    # f3 = 9 f1 of a simply supported 32 m span (Euler-Bernoulli; f1 = 5.10 Hz), not the 30 Hz floor;
    # 2e-3: the 16-element mesh error of the third mode (45.87 Hz measured)
    assert float(np.max(deck.deck_acceleration_cutoffs(result))) == pytest.approx(9 * 5.096, rel=2e-3)
    expected, got = _deck_peaks(imported), _deck_peaks(result)
    for key in expected:
        # measured 5e-7; 1e-4 is how far the two Rayleigh coefficient pairs are apart (closed-form
        # against FE frequencies), a bound on what they change (the brief's bound was 0.5 %)
        assert got[key] == pytest.approx(expected[key], rel=1e-4), key


@pytest.mark.slow
def test_run_batch_equals_the_live_opensees_model(examples, runs, capsys):
    """The batch job (the same OpenSees model in its own process, exchanging NetCDF files)
    through the command: the live OpenSees scenario's deck peaks to 1e-9 (the job's pass equals
    the live pass to the last bit), the job's pass directory kept; no quasi-static pass."""
    code, result, out = _run(examples, runs, "batch", examples["batch"], capsys)
    assert code == _verdict(tb.check_result(result)), out
    _no_static_pass(examples, "batch", result, capsys, "not computed: the bridge is a batch program")
    # each case works in a directory of its own (the sweep's cases run in parallel)
    assert (examples["batch"].parent / "box_girder_batch_runs" / "v0300.00kmh" / "pass_1" / "response.nc").is_file()
    _, live, _ = _run(examples, runs, "opensees", examples["opensees"], capsys)
    # a batch program tells no frequencies: its deck acceleration is filtered at the live model's cut-off
    expected, got = _deck_peaks(live), _deck_peaks(result, like=live)
    for key in expected:
        assert got[key] == pytest.approx(expected[key], rel=1e-9), key


# ------------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("name", sorted(BROKEN))
def test_broken_external_scenario_exits_2_naming_the_key(examples, name, capsys):
    """Each broken external-bridge scenario (missing file, wrong format, bad DOF map, unknown node
    tag, two kinds at once, bad unit, ...) is one error line naming the file and its key path, and
    exit code 2, from `trainbridge info` as from `trainbridge run`."""
    path, key, fragment = broken_scenario(examples, name)
    for command in (["info", str(path)], ["run", str(path), "-q", "-o", str(path.with_suffix(".nc"))]):
        assert main(command) == EXIT_INPUT, command
        err = capsys.readouterr().err.strip()
        assert err.startswith(f"trainbridge: error: {path}: {key}: "), err
        assert fragment in err and len(err.splitlines()) == 1, err
