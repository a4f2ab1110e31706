"""The sweep dataset (sweep.nc) and the envelope of a sweep, as trainbridge.sweep.run_sweep writes
them, against independent references:

- every case's peaks equal those of the same case run alone on today's path
  (Scenario.run + trainbridge.indices.peaks): same solver, same code, so equal to the bit;
- where and when a peak occurs equal the place and time of the extreme read directly from the
  case's own records with numpy (deflection: -uz at the deck nodes; acceleration: the deck nodes'
  filtered record as the index gives it, at its largest magnitude);
- the statistics over samples against numpy on the per-case peaks, and the EN 1990 k_n against
  the published Table D1;
- the train that governs each speed against numpy's argmax over the per-case peaks;
- a sweep killed (SIGKILL) mid-way and resumed gives the same sweep.nc and envelope.nc, bit for
  bit (xarray.testing.assert_identical and equal bytes of every array), as an uninterrupted one.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from trainbridge.results import Result, read_dataset
from trainbridge.scenario import load_scenario
from trainbridge.sweep import run_sweep
from trainbridge.sweep.statistics import en1990_kn, sample_statistics
from tolerances import ROUND_OFF

TRAINBRIDGE = Path(sys.executable).with_name("trainbridge")

#: A small moving-force sweep: one 15 m span, two HSLM trains, three speeds. 10 elements and a
#: 2 ms step keep a case near 0.1 s; nothing here depends on the model being a fine one.
SCENARIO = """
name = "tiny"

[bridge]
name = "15 m slab"
spans = ["15 m"]
elements_per_span = 10
track_type = "ballasted"
damping = 0.0185

[bridge.section]
name = "slab"
E = "34 GPa"
nu = 0.2
A = "6.8 m^2"
Iy = "0.40942 m^4"
Iz = "36.267 m^4"
J = "1.5231 m^4"
rho = "2500 kg/m^3"
added_mass = "6.3 t/m"

[train]
library = ["hslm_a1", "hslm_a4"]
moving_forces = true

[analysis]
speeds_kmh = SPEEDS
approach = "0 m"
tail = "0.1 s"
dt = "2 ms"

[output]
format = "netcdf"

[checks]
code = "EN"
"""


def _scenario(tmp_path: Path, speeds=(200, 250, 300)) -> Path:
    path = tmp_path / "tiny.toml"
    path.write_text(SCENARIO.replace("SPEEDS", str(list(speeds))))
    return path


@pytest.fixture(scope="module")
def fe_sweep(tmp_path_factory):
    """The tiny sweep on the FE path, every case's results file kept (histories = "all")."""
    base = tmp_path_factory.mktemp("fe_sweep")
    path = _scenario(base)
    summary = run_sweep(path, base / "sweep", workers=1, solver="fe", histories="all")
    return load_scenario(path), base / "sweep", summary


@pytest.mark.slow  # 20 s in the full suite on the loaded 2-core machine (load ~7)
def test_dataset_peaks_equal_the_cases_run_alone(fe_sweep):
    """Each (train, speed) of sweep.nc equals trainbridge.indices.peaks of the same case run alone
    by Scenario.run (the path of `trainbridge run`): the same solver and the same index code, so
    equal to the bit."""
    from trainbridge.indices import PEAKS, peaks

    scenario, directory, summary = fe_sweep
    ds = read_dataset(directory / "sweep.nc")
    assert ds.sizes == {"train": 2, "speed": 3, "sample": 1}
    assert list(ds["train"].values) == ["hslm_a1", "hslm_a4"]
    assert ds.attrs["solver"] == "fe" and set(np.ravel(ds["status"].values)) == {"done"}
    for train in ("hslm_a1", "hslm_a4"):
        for kmh in (200, 250):  # two of the three speeds: each costs a run here
            alone = peaks(scenario.run(kmh / 3.6, train=train))
            at = ds.sel(train=train, sample=0).isel(speed=int(np.argmin(abs(ds["speed_kmh"].values - kmh))))
            for name in PEAKS:
                want = alone[name]
                got = float(at[name].values)
                assert (np.isnan(want) and np.isnan(got)) or got == want, (train, kmh, name, got, want)


@pytest.mark.slow  # 8 s in the full suite on the loaded 2-core machine (load ~7)
def test_where_and_when_are_those_of_the_records(fe_sweep):
    """<index>_x and <index>_time of the deck deflection are the node position and the time of the
    largest -uz over the deck nodes, read from the case's own results file with numpy; those of
    the deck acceleration are where the index's own record (trainbridge.indices.deck_acceleration,
    filtered as EN 1990 A2 asks) has its largest magnitude."""
    from trainbridge.indices import deck_acceleration

    _, directory, _ = fe_sweep
    ds = read_dataset(directory / "sweep.nc")
    manifest = json.loads((directory / "sweep.json").read_text())
    for entry in manifest["cases"].values():
        result = Result.load(directory / entry["file"])
        info = result.metadata["bridge_info"]
        columns = np.asarray(info["deck_nodes"])
        x = np.asarray(info["record_node_x"], dtype=float)[columns]
        sag = -result.node_displacement[:, columns, 2]
        k, m = np.unravel_index(np.argmax(sag), sag.shape)
        at = ds.sel(train=entry["train"], sample=0).isel(
            speed=int(np.argmin(abs(ds["speed"].values - entry["speed"]))))
        assert float(at["deck_displacement"]) == sag[k, m]
        assert float(at["deck_displacement_x"]) == x[m]
        assert float(at["deck_displacement_time"]) == result.time[k]
        acc = np.abs(deck_acceleration(result))
        k, m = np.unravel_index(np.argmax(acc), acc.shape)
        assert float(at["deck_acceleration_time"]) == result.time[k]
        assert float(at["deck_acceleration_x"]) == x[m]


@pytest.mark.slow  # 7 s in the full suite on the loaded 2-core machine (load ~7)
def test_envelope_governing_train_and_summary(fe_sweep):
    """envelope.nc at each speed is the largest per-case peak over trains and samples, and
    <index>_governing_train the train of numpy's argmax; summary.csv repeats them (mm for the
    deflection, the check table's unit)."""
    import csv

    _, directory, summary = fe_sweep
    ds = read_dataset(directory / "sweep.nc")
    env = read_dataset(directory / "envelope.nc")
    for name in ("deck_acceleration", "deck_displacement"):
        per_case = ds[name].max("sample").values  # (train, speed)
        assert np.array_equal(env[name].values, per_case.max(axis=0))
        trains = ds["train"].values[np.argmax(per_case, axis=0)]
        assert list(env[f"{name}_governing_train"].values) == list(trains)
        assert list(ds[f"{name}_governing_train"].values) == list(trains)
    with open(directory / "summary.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert [float(r["speed [km/h]"]) for r in rows] == [200.0, 250.0, 300.0]
    deflection = [float(r["deck_displacement [mm]"]) for r in rows]
    assert np.allclose(deflection, 1e3 * env["deck_displacement"].values, rtol=1e-15)
    assert ([r["deck_displacement governing train"] for r in rows]
            == list(env["deck_displacement_governing_train"].values))
    assert summary.report is not None and summary.solver == "fe"


@pytest.mark.slow  # 13 s in the full suite on the loaded 2-core machine (load ~7)
def test_histories_only_for_the_governing_cases(tmp_path):
    """histories = "governing" writes the results file of the case that governs each index and
    no other: the argmax of that index over the per-case peaks of sweep.nc."""
    path = _scenario(tmp_path, speeds=(250, 300))
    summary = run_sweep(path, tmp_path / "sweep", workers=1, solver="fe", histories="governing")
    ds = read_dataset(tmp_path / "sweep" / "sweep.nc")
    files = sorted(p.name for p in (tmp_path / "sweep").glob("*kmh*.nc"))
    from trainbridge.indices import PEAKS

    expected = set()
    for name in PEAKS:
        values = ds[name].isel(sample=0).values
        if not np.isfinite(values).any() or np.nanmax(values) == 0:  # not given, or 0 everywhere (twist)
            continue
        t, s = np.unravel_index(np.nanargmax(values), values.shape)
        expected.add(f"{ds['train'].values[t]}-v{ds['speed_kmh'].values[s]:07.2f}kmh.nc")
    assert {"deck_acceleration", "deck_displacement"} <= {n for n in PEAKS if np.isfinite(ds[n].values).any()}
    assert set(files) == expected
    assert sorted(p.name for p in summary.history_files) == files


# ------------------------------------------------------------------------------ statistics
#: EN 1990:2002 Table D1, k_n for the 5 % characteristic value, V_X unknown (published to two decimals).
TABLE_D1 = {3: 3.37, 4: 2.63, 5: 2.33, 6: 2.18, 8: 2.00, 10: 1.92, 20: 1.76, 30: 1.73}


def test_en1990_kn_is_table_d1():
    """k_n = t(0.95, n-1) sqrt(1 + 1/n) (the Student-t prediction fractile of EN 1990 D.7.2)
    reproduces EN 1990 Table D1 (V_X unknown). Tolerance 0.015: the printed table is rounded to two
    decimals and lies up to 0.012 below the formula (n = 20: 1.772 against 1.76; n = 8: 2.010
    against 2.00); a wrong distribution (normal: 1.80 at n = 5) or a wrong n (t with n degrees of
    freedom: 2.20 at n = 5) misses it by far more. It tends to the normal 95 % fractile 1.645."""
    for n, published in TABLE_D1.items():
        assert en1990_kn(n) == pytest.approx(published, abs=0.015)
    assert en1990_kn(100000) == pytest.approx(1.6449, abs=1e-3)
    assert np.isnan(en1990_kn(1))


def test_sample_statistics_against_numpy():
    """Mean, standard deviation (n - 1) and the characteristic value of every rule against numpy
    on the same numbers, with a missing sample (NaN) left out of n."""
    rng = np.random.default_rng(7)
    values = rng.normal(2.0, 0.3, size=(2, 4, 6))
    values[1, 2, 3] = np.nan
    mean, std, char = sample_statistics(values)
    for t in range(2):
        for s in range(4):
            row = values[t, s][np.isfinite(values[t, s])]
            assert mean[t, s] == pytest.approx(np.mean(row), rel=1e-14)
            assert std[t, s] == pytest.approx(np.std(row, ddof=1), rel=1e-13)
            assert char[t, s] == pytest.approx(np.mean(row) + en1990_kn(row.size) * np.std(row, ddof=1), rel=1e-13)
    _, _, two = sample_statistics(values, "mean + 2 std")
    assert np.allclose(two, mean + 2 * std, rtol=1e-14)
    _, _, q = sample_statistics(values, "quantile 0.95")
    assert q[1, 2] == pytest.approx(np.quantile(values[1, 2][np.isfinite(values[1, 2])], 0.95), rel=1e-14)
    deterministic = sample_statistics(values[..., :1], deterministic=True)
    assert np.all(deterministic[1] == 0) and np.array_equal(deterministic[2], values[..., 0])


def test_statistics_over_samples_in_the_dataset_and_envelope(fe_sweep, tmp_path):
    """A sweep directory whose manifest holds five samples (seeds 1-5) of each case, with peaks
    scattered as irregularity samples would scatter them: sweep.nc's <index>_mean, _std and
    _characteristic per (train, speed) equal numpy over its own per-case peaks, and envelope.nc
    takes at each speed the statistics of the train of the largest characteristic value."""
    import shutil

    from trainbridge.sweep.envelope import write_sweep_files

    _, source, _ = fe_sweep
    directory = tmp_path / "samples"
    shutil.copytree(source, directory)
    manifest = json.loads((directory / "sweep.json").read_text())
    rng = np.random.default_rng(3)
    cases = {}
    for stem, entry in manifest["cases"].items():
        for seed in range(1, 6):
            copy = json.loads(json.dumps(entry))
            copy.update(seed=seed, label=f"{entry['label']} seed {seed}")
            copy["peaks"] = {k: v * float(rng.uniform(0.8, 1.2)) for k, v in entry["peaks"].items()}
            cases[f"{stem}-seed{seed}"] = copy
    manifest["cases"] = cases
    _, _, ds, env = write_sweep_files(directory, manifest)
    assert ds.sizes["sample"] == 5 and list(ds["seed"].values) == [1, 2, 3, 4, 5]
    for name in ("deck_acceleration", "deck_displacement", "dynamic_amplification"):
        values = ds[name].values  # (train, speed, sample)
        mean, std = values.mean(axis=2), values.std(axis=2, ddof=1)
        assert np.allclose(ds[f"{name}_mean"].values, mean, rtol=1e-14)
        assert np.allclose(ds[f"{name}_std"].values, std, rtol=ROUND_OFF)
        char = mean + en1990_kn(5) * std
        assert np.allclose(ds[f"{name}_characteristic"].values, char, rtol=ROUND_OFF)
        best = np.argmax(char, axis=0)
        columns = np.arange(char.shape[1])
        assert np.allclose(env[f"{name}_characteristic"].values, char[best, columns], rtol=ROUND_OFF)
        assert np.allclose(env[f"{name}_mean"].values, mean[best, columns], rtol=1e-14)
        assert np.array_equal(env[name].values, values.max(axis=(0, 2)))
        assert "EN 1990" in env[f"{name}_characteristic"].attrs["rule"]


# -------------------------------------------------------------------------- kill and resume
def _done(directory: Path) -> int:
    """Finished cases of a running sweep: those of its manifest and of its journal (appended as
    each case finishes)."""
    cases = {}
    try:
        cases.update(json.loads((directory / "sweep.json").read_text())["cases"])
    except (OSError, ValueError, KeyError):
        pass
    try:
        for line in (directory / ".sweep.journal").read_bytes().splitlines():
            try:
                stem, entry = json.loads(line)
            except ValueError:
                continue
            cases[stem] = entry
    except OSError:
        pass
    return sum(1 for e in cases.values() if e.get("status") == "done")


@pytest.mark.slow  # 88 s in the full suite on the loaded 2-core machine (load ~7)
def test_killed_and_resumed_sweep_gives_the_same_dataset_bit_for_bit(tmp_path):
    """SIGKILL (no clean-up) once some but not all of 8 cases are done, then the same command
    again: sweep.nc and envelope.nc equal those of an uninterrupted sweep, values, coordinates
    and attributes (assert_identical) and every array's bytes."""
    import xarray as xr

    path = _scenario(tmp_path, speeds=(180, 220, 260, 300))
    killed, whole = tmp_path / "killed", tmp_path / "whole"
    argv = [str(TRAINBRIDGE), "sweep", str(path), "--solver", "fe", "--workers", "1", "-q"]
    proc = subprocess.Popen(argv + ["-o", str(killed)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 300  # a case takes ~0.1-1 s here; 300 s only guards against a hang
    while time.monotonic() < deadline and _done(killed) < 2 and proc.poll() is None:
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    at_kill = _done(killed)
    assert 2 <= at_kill < 8, at_kill
    assert not (killed / "sweep.nc").exists()
    resumed = subprocess.run(argv + ["-o", str(killed)], capture_output=True, text=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr
    assert f"{8 - at_kill} computed now, {at_kill} kept" in resumed.stderr
    full = subprocess.run(argv + ["-o", str(whole)], capture_output=True, text=True, timeout=600)
    assert full.returncode == 0, full.stderr
    for name in ("sweep.nc", "envelope.nc", "envelope-hslm_a1.nc"):
        a, b = read_dataset(killed / name), read_dataset(whole / name)
        xr.testing.assert_identical(a, b)
        for var in a.variables:
            assert a[var].values.tobytes() == b[var].values.tobytes(), (name, var)
    assert (killed / "summary.csv").read_bytes() == (whole / "summary.csv").read_bytes()


# -------------------------------------------------------------------------- the modal kernel
@pytest.mark.slow  # 29 s in the full suite on the loaded 2-core machine (load ~7)
def test_moving_force_sweep_through_the_modal_kernel_equals_the_fe_path(tmp_path):
    """solver "modal" (one call of trainbridge.moving_force.moving_force_sweep for every train and
    speed) against solver "fe" (each case time-stepped): the same envelope within 0.5 % (the goal
    of the kernel against the FE path), the same governing trains, and the dataset names the
    solver and each case's method. dt = 0.5 ms so that the FE path resolves the cut-off
    f3 = 48.6 Hz of the 15 m span with 41 steps per period (Newmark's period error about 0.2 %
    there, far less at f1 = 5.4 Hz, which governs the deflection)."""
    pytest.importorskip("trainbridge.moving_force", reason="the modal moving-force kernel is not in this build")
    path = _scenario(tmp_path, speeds=(250, 300))
    path.write_text(path.read_text().replace('dt = "2 ms"', 'dt = "0.5 ms"'))
    modal = run_sweep(path, tmp_path / "modal", solver="modal", histories="none")
    fe = run_sweep(path, tmp_path / "fe", solver="fe", workers=1, histories="none")
    assert (modal.solver, fe.solver) == ("modal", "fe")
    a, b = read_dataset(tmp_path / "modal" / "sweep.nc"), read_dataset(tmp_path / "fe" / "sweep.nc")
    assert a.attrs["solver"] == "modal" and set(np.ravel(a["method"].values)) == {"modal"}
    assert set(np.ravel(b["method"].values)) == {"isi"}
    for name in ("deck_displacement", "deck_acceleration"):
        assert np.allclose(a[name].values, b[name].values, rtol=5e-3, atol=0), name
        assert list(a[f"{name}_governing_train"].values) == list(b[f"{name}_governing_train"].values)
    ea, eb = read_dataset(tmp_path / "modal" / "envelope.nc"), read_dataset(tmp_path / "fe" / "envelope.nc")
    assert ea["deck_displacement"].attrs["limit"] == eb["deck_displacement"].attrs["limit"]
    assert ea.attrs["moving_forces"] == eb.attrs["moving_forces"] == 1


@pytest.mark.slow  # 9 s in the full suite on the loaded 2-core machine (load ~7)
def test_command_line_prints_the_per_speed_summary_and_the_verdict(tmp_path, capsys):
    """`trainbridge sweep` prints one line per speed with the governing value and train of each
    check, the verdict of the sweep check, and copies summary.csv where --summary-csv says."""
    from trainbridge.cli import main

    path = _scenario(tmp_path, speeds=(250, 300))
    out = tmp_path / "sweep"
    assert main(["sweep", str(path), "--solver", "fe", "--workers", "1", "--histories", "none",
                 "--summary-csv", str(tmp_path / "copy.csv"), "-o", str(out), "-q"]) == 0
    text = capsys.readouterr().out
    env = read_dataset(out / "envelope.nc")
    lines = [line for line in text.splitlines() if line.strip().startswith(("250.00", "300.00"))]
    assert len(lines) == 2
    for k, line in enumerate(lines):
        assert f"{env['deck_acceleration'].values[k]:.4g} {env['deck_acceleration_governing_train'].values[k]}" in line
    assert "check of the sweep: " in text and str(out / "sweep.nc") in text
    assert (tmp_path / "copy.csv").read_bytes() == (out / "summary.csv").read_bytes()
    assert not list(out.glob("*kmh*.nc"))  # histories = none


@pytest.mark.slow  # 11 s in the full suite on the loaded 2-core machine (load ~7)
def test_irregularity_samples_of_a_real_sweep(tmp_path):
    """The Biggs sprung mass (examples/scenarios/biggs_sprung_mass.toml) over a German low-
    disturbance track, three irregularity samples (seeds 11, 12, 13) at one speed: sweep.nc holds
    the three cases on the sample dimension with their seeds, each equal to that sample run alone
    (Scenario.run(seed=...) and trainbridge.indices.peaks), and the statistics over them equal
    numpy on those three per-case peaks (mean; std with n - 1; mean + k_3 std, k_3 = 3.37 of
    EN 1990 Table D1)."""
    import shutil

    from trainbridge.indices import peaks

    root = Path(__file__).resolve().parents[2] / "examples" / "scenarios"
    for name in ("biggs_sprung_mass.toml", "biggs_vehicle.toml"):
        shutil.copy(root / name, tmp_path / name)
    path = tmp_path / "biggs_sprung_mass.toml"
    text = path.read_text().replace('format = "npz"', 'format = "netcdf"').replace(
        "[analysis]", '[track]\nspectrum = "german"\nclass = "low"\nband = ["2 m", "80 m"]\nseed = 11\nsamples = 3\n\n'
        "[analysis]")
    path.write_text(text)
    scenario = load_scenario(path)
    assert scenario.seeds == [11, 12, 13]
    run_sweep(scenario, tmp_path / "sweep", workers=1, histories="none")
    ds = read_dataset(tmp_path / "sweep" / "sweep.nc")
    assert ds.sizes == {"train": 1, "speed": 1, "sample": 3} and list(ds["seed"].values) == [11, 12, 13]
    for name in ("deck_acceleration", "wheel_unloading"):
        values = ds[name].values[0, 0]
        assert np.unique(values).size == 3, values  # the samples differ
        alone = peaks(scenario.run(scenario.speeds[0], seed=12))[name]
        assert values[1] == alone
        assert float(ds[f"{name}_mean"].values[0, 0]) == pytest.approx(np.mean(values), rel=1e-14)
        assert float(ds[f"{name}_std"].values[0, 0]) == pytest.approx(np.std(values, ddof=1), rel=ROUND_OFF)
        assert float(ds[f"{name}_characteristic"].values[0, 0]) == pytest.approx(
            np.mean(values) + en1990_kn(3) * np.std(values, ddof=1), rel=ROUND_OFF)
