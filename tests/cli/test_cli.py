"""The ``trainbridge`` command end to end: run, sweep (serial, two workers, Dask), resume, check,
plot, info, bad input and exit codes.

The numerical reference of these tests is the published Biggs / Yang-Yau sprung-mass result
(docs/verification.md §2a: peak mid-span deflection 2.4073 mm), reproduced through the command and
its results file; everything else checks what the command promises (files, exit codes, resuming,
one-line errors) against values computed here from the files it wrote.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from trainbridge.cli import main
from trainbridge.cli import sweep as sweep_module
from trainbridge.sweep import cases as sweep_cases
from trainbridge.results import Result
from tolerances import ROUND_OFF

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "scenarios"
BIGGS = EXAMPLES / "biggs_sprung_mass.toml"
CORPUS = ROOT / "tests" / "scenario" / "corpus"
TRAINBRIDGE = Path(sys.executable).with_name("trainbridge")


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _biggs_copy(tmp_path: Path, speeds_kmh=None) -> Path:
    """The Biggs scenario copied into a clean directory (with its vehicle file), NetCDF output."""
    for name in ("biggs_sprung_mass.toml", "biggs_vehicle.toml"):
        shutil.copy(EXAMPLES / name, tmp_path / name)
    path = tmp_path / "biggs_sprung_mass.toml"
    text = path.read_text().replace('format = "npz"', 'format = "netcdf"')
    if speeds_kmh is not None:
        text = text.replace("speed_kmh = 100", f"speeds_kmh = {list(speeds_kmh)}")
    path.write_text(text)
    return path


# ------------------------------------------------------------------------------------ run
def test_run_biggs_reproduces_the_published_peak(tmp_path, monkeypatch, capsys):
    """`trainbridge run` on the bundled Biggs example from a clean directory: the results file
    loads back into a Result whose mid-span deflection peak is Biggs / Yang-Yau's 2.4073 mm within
    1 % (docs/verification.md §2a; 1 % is the case's stated tolerance for a 40-element FE model)."""
    monkeypatch.chdir(tmp_path)
    assert main(["run", str(BIGGS), "-o", "biggs.nc", "-q"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert Path(out[-1]) == tmp_path / "biggs.nc"
    result = Result.load(tmp_path / "biggs.nc")
    mid = result.record_nodes.index(20)
    peak = -result.node_displacement[:, mid, 2].min()
    assert peak == pytest.approx(2.4073e-3, rel=0.01)
    assert result.iteration.converged
    assert "scenario" in result.metadata and "biggs" in result.metadata["scenario"].lower()


def test_run_writes_the_default_name_in_the_working_directory(tmp_path, monkeypatch, capsys):
    scenario = _biggs_copy(tmp_path)
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    assert main(["run", str(scenario), "-q"]) == 0
    assert (work / "biggs_sprung_mass.nc").exists()


def test_run_with_several_speeds_asks_for_one(tmp_path, capsys):
    scenario = _biggs_copy(tmp_path, speeds_kmh=[80, 100])
    assert main(["run", str(scenario), "-q"]) == 2
    err = capsys.readouterr().err
    assert "2 speeds" in err and "--speed" in err and err.count("\n") == 1


# ---------------------------------------------------------------------------------- sweeps
def _same_case(a: Result, b: Result) -> bool:
    """The same case computed in two processes. Bit-for-bit equality is not promised: numpy's
    reductions inside the iteration may round differently with memory alignment (seen: 3e-13
    relative), and the iteration carries such differences to its fixed point, so the two agree to
    the scenario's ISI tolerance (1e-8 relative, biggs_sprung_mass.toml), which is asserted."""
    tol = 1e-8
    return bool(np.abs(a.forces - b.forces).max() <= tol * np.abs(a.forces).max()
                and np.abs(a.node_displacement - b.node_displacement).max() <= tol * np.abs(a.node_displacement).max())


def _case_files(directory: Path) -> list[Path]:
    return sorted(p for p in directory.glob("v*kmh.nc"))


@pytest.mark.slow  # 13 s in the full suite on the loaded 2-core machine (load ~7)
def test_sweep_with_two_workers_equals_single_runs(tmp_path, capsys):
    """A two-worker sweep writes one file per speed and the envelope; each case equals the same
    case run alone by `trainbridge run` (to the ISI tolerance, see _same_case), and the
    envelope's peak deflection at each speed is the maximum of that case's record node history."""
    scenario = _biggs_copy(tmp_path)
    out = tmp_path / "sweep"
    assert main(["sweep", str(scenario), "--speeds", "80:120:20", "--workers", "2", "--histories", "all",
                 "-o", str(out), "-q"]) == 0
    files = _case_files(out)
    assert [f.name for f in files] == ["v0080.00kmh.nc", "v0100.00kmh.nc", "v0120.00kmh.nc"]
    manifest = json.loads((out / "sweep.json").read_text())
    assert {e["status"] for e in manifest["cases"].values()} == {"done"}
    assert main(["run", str(scenario), "--speed", "100", "-o", str(tmp_path / "single.nc"), "-q"]) == 0
    single = Result.load(tmp_path / "single.nc")
    swept = Result.load(out / "v0100.00kmh.nc")
    assert _same_case(single, swept)
    from trainbridge.results import read_dataset

    envelope = read_dataset(out / "envelope.nc")
    assert np.allclose(envelope["speed_kmh"].values, [80, 100, 120])
    for k, f in enumerate(files):
        r = Result.load(f)
        deck = r.metadata["bridge_info"]["deck_nodes"]
        assert envelope["deck_displacement"].values[k] == pytest.approx(-r.node_displacement[:, deck, 2].min(),
                                                                        rel=ROUND_OFF)


@pytest.mark.slow  # 12 s in the full suite on the loaded 2-core machine (load ~7)
def test_sweep_on_a_dask_local_cluster(tmp_path):
    """`--scheduler` runs the cases on a Dask LocalCluster started here; the files are the same
    as those of the local pool (to the ISI tolerance, see _same_case)."""
    distributed = pytest.importorskip("distributed")
    scenario = _biggs_copy(tmp_path)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        assert main(["sweep", str(scenario), "--speeds", "90,110", "--scheduler", cluster.scheduler_address,
                     "--histories", "all", "-o", str(tmp_path / "dask"), "-q"]) == 0
    assert main(["sweep", str(scenario), "--speeds", "90,110", "--workers", "1", "--histories", "all",
                 "-o", str(tmp_path / "local"), "-q"]) == 0
    for name in ("v0090.00kmh.nc", "v0110.00kmh.nc"):
        a = Result.load(tmp_path / "dask" / name)
        b = Result.load(tmp_path / "local" / name)
        assert _same_case(a, b)


def test_interrupted_sweep_resumes_without_loss_or_recomputation(tmp_path, monkeypatch, capsys):
    """Ctrl-C after the first case: exit 130 and the first case is kept; the re-run computes only
    the two missing cases and leaves the first file untouched (same bytes, same mtime)."""
    scenario = _biggs_copy(tmp_path)
    out = tmp_path / "sweep"
    real = sweep_module.run_case
    calls = []

    def interrupted(*args, **kwargs):
        calls.append(args[1])
        if len(calls) == 2:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(sweep_cases, "run_case", interrupted)
    argv = ["sweep", str(scenario), "--speeds", "80:120:20", "--workers", "1", "--histories", "all",
            "-o", str(out), "-q"]
    assert main(argv) == 130
    first = out / "v0080.00kmh.nc"
    assert _case_files(out) == [first]
    before = (_sha(first), first.stat().st_mtime_ns)

    calls.clear()
    monkeypatch.setattr(sweep_cases, "run_case", lambda *a, **k: (calls.append(a[1]), real(*a, **k))[1])
    assert main(argv) == 0
    assert sorted(round(v * 3.6) for v in calls) == [100, 120]
    assert (_sha(first), first.stat().st_mtime_ns) == before
    assert len(_case_files(out)) == 3
    assert "2 computed now, 1 kept" in capsys.readouterr().err


@pytest.mark.slow  # 16 s in the full suite on the loaded 2-core machine (load ~7)
def test_killed_sweep_keeps_finished_cases(tmp_path):
    """A sweep process killed with SIGKILL (a crash: no clean-up at all) leaves only complete
    results under final names; the re-run finishes the rest and every file loads."""
    scenario = _biggs_copy(tmp_path)
    out = tmp_path / "sweep"
    argv = [str(TRAINBRIDGE), "sweep", str(scenario), "--speeds", "70:110:10", "--workers", "1", "--histories", "all",
            "-o", str(out), "-q"]
    proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120  # a case takes ~1 s here; 120 s only guards against a hang
    while time.monotonic() < deadline and len(_case_files(out)) < 2:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    kept = {p.name: _sha(p) for p in _case_files(out)}
    assert 2 <= len(kept) < 5
    done = subprocess.run(argv, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    files = _case_files(out)
    assert len(files) == 5
    assert all(_sha(out / name) == digest for name, digest in kept.items())
    for f in files:
        Result.load(f)
    assert not list(out.glob(".*.partial"))
    assert f"{5 - len(kept)} computed now, {len(kept)} kept" in done.stderr


def test_failed_case_is_reported_and_the_others_go_on(tmp_path, monkeypatch, capsys):
    scenario = _biggs_copy(tmp_path)
    out = tmp_path / "sweep"
    real = sweep_module.run_case

    def failing(path, speed, train, output, threads=None, **kwargs):
        if round(speed * 3.6) == 100:
            from trainbridge.errors import ConvergenceError

            return {"status": "failed", "message": str(ConvergenceError("ISI diverged at pass 7")), "exit_code": 3}
        return real(path, speed, train, output, threads, **kwargs)

    monkeypatch.setattr(sweep_cases, "run_case", failing)
    assert main(["sweep", str(scenario), "--speeds", "80:120:20", "--workers", "1", "--histories", "all",
                 "-o", str(out), "-q"]) == 4
    err = capsys.readouterr().err
    assert "FAILED 100.00 km/h: ISI diverged at pass 7" in err
    assert [f.name for f in _case_files(out)] == ["v0080.00kmh.nc", "v0120.00kmh.nc"]
    manifest = json.loads((out / "sweep.json").read_text())
    assert manifest["cases"]["v0100.00kmh"]["status"] == "failed"


def test_sweep_refuses_a_directory_of_another_scenario(tmp_path, capsys):
    scenario = _biggs_copy(tmp_path)
    out = tmp_path / "sweep"
    assert main(["sweep", str(scenario), "--speeds", "100", "--workers", "1", "-o", str(out), "-q"]) == 0
    scenario.write_text(scenario.read_text().replace('dt = "0.2 ms"', 'dt = "0.25 ms"'))
    assert main(["sweep", str(scenario), "--speeds", "100", "--workers", "1", "-o", str(out), "-q"]) == 2
    assert "different scenario" in capsys.readouterr().err


# -------------------------------------------------------------------------- check and plot
def test_check_exit_codes_follow_the_limits(tmp_path, capsys):
    """The check table's deck deflection row is the result's own maximum downward deflection
    (computed here from the file) against L/600 = 41.7 mm (EN 1990 A2.4.4.2.3); overriding the
    limit below the value turns exit 0 into exit 1."""
    scenario = _biggs_copy(tmp_path)
    results = tmp_path / "biggs.nc"
    assert main(["run", str(scenario), "-o", str(results), "-q"]) == 0
    capsys.readouterr()
    # a sprung mass has no car body: the car-body check is not applicable (not a pass, not missing
    # floor points), and every check it can have passes: exit 0
    assert main(["check", str(results), "--json", "--limit", "car_body_acceleration_vertical=1.0"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["passed"] and "car_body_acceleration_vertical" in report["not_applicable"]
    assert "car_body_acceleration_vertical" not in {row["name"] for row in report["rows"]}
    rows = {r["name"]: r for r in report["rows"]}
    r = Result.load(results)
    deck = r.metadata["bridge_info"]["deck_nodes"]
    assert rows["deck_displacement"]["value"] == pytest.approx(-r.node_displacement[:, deck, 2].min(), rel=ROUND_OFF)
    assert rows["deck_displacement"]["limit"] == pytest.approx(25.0 / 600)
    assert main(["check", str(results), "--limit", "deck_deflection_ratio=30000"]) == 1  # L/30000 = 0.83 mm
    table = capsys.readouterr().out
    assert "deck_displacement" in table and "FAIL" in table


@pytest.mark.slow  # 15 s in the full suite on the loaded 2-core machine (load ~7)
def test_plot_writes_figures_of_a_run_and_of_a_sweep(tmp_path, capsys):
    scenario = _biggs_copy(tmp_path)
    results = tmp_path / "biggs.nc"
    assert main(["run", str(scenario), "-o", str(results), "-q"]) == 0
    capsys.readouterr()
    assert main(["plot", str(results), "--format", "png,pdf", "-o", str(tmp_path / "figs")]) == 0
    written = [Path(p) for p in capsys.readouterr().out.split()]
    assert written and all(p.exists() and p.stat().st_size > 1000 for p in written)
    assert {p.suffix for p in written} == {".png", ".pdf"}
    out = tmp_path / "sweep"
    assert main(["sweep", str(scenario), "--speeds", "90,110", "--workers", "1", "-o", str(out), "-q"]) == 0
    capsys.readouterr()
    assert main(["plot", str(out)]) == 0
    assert all(Path(p).exists() for p in capsys.readouterr().out.split())


# ----------------------------------------------------------------------------------- info
def test_info_of_every_bundled_example(capsys):
    """`trainbridge info` on each bundled scenario: exit 0, and the box girder's DOF count is the
    hand count 33 nodes x 6 - restraints (each of the 6 bearings fixes uy, uz, rx; the 3 fixed
    bearings also ux) = 198 - 21 = 177."""
    for path in sorted(EXAMPLES.glob("*.toml")):
        if path.name.endswith("_vehicle.toml"):
            continue
        assert main(["info", str(path)]) == 0, path
    capsys.readouterr()
    assert main(["info", str(EXAMPLES / "box_girder_ice3.toml"), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["bridge"]["n_dofs"] == 33 * 6 - (6 * 3 + 3)


# ------------------------------------------------------------------------------ bad input
@pytest.mark.parametrize("path", sorted(CORPUS.glob("*.toml")), ids=lambda p: p.stem)
def test_malformed_scenarios_give_one_line_and_exit_2(path, capsys):
    """Every broken file of the scenario corpus: exit 2 and one message (a line per problem found)
    naming the file, no traceback."""
    assert main(["info", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("trainbridge: error: ") and "this is a bug" not in err
    assert path.name in err and "Traceback" not in err


@pytest.mark.slow  # 6 s in the full suite on the loaded 2-core machine (load ~7)
def test_errors_of_the_real_process_have_no_traceback(tmp_path):
    """Through the installed entry point: a missing scenario, a corrupt results file and a bad
    option give exit 2 and no traceback; --debug shows the traceback."""
    bad = tmp_path / "bad.nc"
    bad.write_bytes(b"\x89HDF\r\n\x1a\n" + os.urandom(200))
    for argv in (["run", str(tmp_path / "missing.toml")], ["check", str(bad)], ["sweep", str(BIGGS), "--speeds", "a:b"],
                 ["frobnicate"]):
        done = subprocess.run([str(TRAINBRIDGE), *argv], capture_output=True, text=True, timeout=120)
        assert done.returncode == 2, (argv, done.stderr)
        assert "Traceback" not in done.stderr and "error" in done.stderr
    done = subprocess.run([str(TRAINBRIDGE), "check", str(bad), "--debug"], capture_output=True, text=True, timeout=120)
    assert done.returncode != 0 and "Traceback" in done.stderr


def test_speed_lists_parse_in_kmh():
    from trainbridge.cli.commands import parse_speeds

    assert np.allclose(np.array(parse_speeds("160:200:20")) * 3.6, [160, 180, 200])
    assert np.allclose(np.array(parse_speeds("160,250")) * 3.6, [160, 250])
    from trainbridge.errors import InputError

    for text in ("200:160:10", "160:200", "0:10:5", "fast", "160:200:-1"):
        with pytest.raises(InputError, match="--speeds"):
            parse_speeds(text)


@pytest.mark.slow  # 70 s in the full suite on the loaded 2-core machine (load ~7)
def test_bundled_examples_end_to_end_from_a_clean_directory(tmp_path, monkeypatch, capsys):
    """The box-girder example run and checked, and the HSLM example swept over its ten trains on
    two workers, from an empty working directory. The HSLM envelope is the maximum over the trains
    (EN 1991-2 6.4.6.1.1: the HSLM envelope); checked here against each train's own results file."""
    monkeypatch.chdir(tmp_path)
    assert main(["run", str(EXAMPLES / "box_girder_ice3.toml"), "--speed", "300", "--check", "-q"]) == 0
    assert "overall: PASS" in capsys.readouterr().out
    assert Result.load(tmp_path / "box_girder_ice3.nc").iteration.converged

    assert main(["sweep", str(EXAMPLES / "hslm_15m.toml"), "--speeds", "300", "--workers", "2", "--solver", "fe",
                 "--histories", "all", "-q"]) in (0, 1)
    out = tmp_path / "hslm_15m-sweep"
    files = sorted(out.glob("hslm_a*-v0300.00kmh.nc"))
    assert len(files) == 10
    from trainbridge.indices import peaks
    from trainbridge.results import read_dataset

    envelope = read_dataset(out / "envelope.nc")
    by_train = {f.name.split("-")[0]: peaks(Result.load(f))["deck_acceleration"] for f in files}
    governing = max(by_train, key=by_train.get)
    assert envelope["deck_acceleration"].values[0] == pytest.approx(by_train[governing], rel=ROUND_OFF)
    assert list(np.atleast_1d(envelope["deck_acceleration"].attrs["governing_train"])) == [governing]
    capsys.readouterr()
    # HSLM runs as moving forces: running safety and comfort are not applicable (not missing); the
    # sweep stops at 300 km/h, short of 1.2 x 350 km/h (NOT EVALUATED), and the light 15 m slab
    # fails the 3.5 m/s2 deck acceleration near its resonance with HSLM-A10: exit 1 (a failure wins)
    assert main(["check", str(out)]) == 1
    text = capsys.readouterr().out
    row = next(line for line in text.splitlines() if line.startswith("deck_acceleration"))
    assert "FAIL" in row and float(row.split()[1]) == pytest.approx(envelope["deck_acceleration"].values[0], rel=1e-3)
    assert "not applicable: derailment_factor" in text and "design_speed: NOT EVALUATED" in text
    assert main(["plot", str(out)]) == 0


def test_check_of_a_moving_force_run_leaves_the_vehicle_checks_out(tmp_path, monkeypatch, capsys):
    """HSLM-A1 as moving forces: the wheel loads are the static loads, so Q/P, dP/P, Prud'homme,
    contact loss and comfort say nothing; they are listed as not applicable and the deck checks
    alone decide (exit 0 when they pass: 15 m RC slab at 200 km/h, far from resonance)."""
    monkeypatch.chdir(tmp_path)
    assert main(["run", str(EXAMPLES / "hslm_15m.toml"), "--train", "hslm_a1", "--speed", "200", "--check", "-q"]) == 0
    text = capsys.readouterr().out
    assert "not applicable: derailment_factor, wheel_unloading" in text and "overall: PASS" in text
    rows = [line for line in text.splitlines() if line.startswith("derailment_factor")]
    assert rows and all(line.rstrip().endswith("N/A") for line in rows)  # shown as N/A, never PASS


@pytest.mark.slow  # 9 s in the full suite on the loaded 2-core machine (load ~7)
def test_resuming_ignores_comments_and_accepts_more_speeds(tmp_path, capsys):
    """A comment added to the scenario, or a longer speed list, does not change what a case
    computes: the sweep resumes in its directory (a changed model parameter is refused, see
    test_sweep_refuses_a_directory_of_another_scenario)."""
    scenario = _biggs_copy(tmp_path, speeds_kmh=[90])
    out = tmp_path / "sweep"
    assert main(["sweep", str(scenario), "--workers", "1", "-o", str(out), "-q"]) == 0
    text = scenario.read_text().replace("speeds_kmh = [90]", "speeds_kmh = [90, 110]")
    scenario.write_text("# reviewed for the report\n" + text)
    capsys.readouterr()
    assert main(["sweep", str(scenario), "--workers", "1", "-o", str(out), "-q"]) == 0
    assert "1 computed now, 1 kept" in capsys.readouterr().err


def test_output_directory_of_the_scenario_is_the_default(tmp_path, monkeypatch):
    """[output] directory (relative to the scenario file) receives `run`'s file and `sweep`'s
    directory when -o is not given."""
    scenario = _biggs_copy(tmp_path)
    scenario.write_text(scenario.read_text().replace("[output]", '[output]\ndirectory = "results"'))
    work = tmp_path / "elsewhere"
    work.mkdir()
    monkeypatch.chdir(work)
    assert main(["run", str(scenario), "-q"]) == 0
    assert (tmp_path / "results" / "biggs_sprung_mass.nc").exists()
    assert main(["sweep", str(scenario), "--speeds", "100", "--workers", "1", "-q"]) == 0
    assert (tmp_path / "results" / "biggs_sprung_mass-sweep" / "v0100.00kmh.nc").exists()
    assert not list(work.iterdir())
