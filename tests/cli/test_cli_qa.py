"""QA regressions of the ``trainbridge`` command: defects found by using it as a bridge engineer
would for an approval report (odd but valid inputs, re-runs, failed cases, other codes).

Each test guards one defect; the runs are the bundled Biggs case (about 0.4 s each).
"""

from __future__ import annotations

import json
import shutil
import socket
import time
from pathlib import Path

import numpy as np
import pytest

from trainbridge.cli import main
from trainbridge.cli import sweep as sweep_module
from trainbridge.sweep import cases as sweep_cases
from trainbridge.results import read_dataset

from cli.test_cli import EXAMPLES
from cli.test_cli import _biggs_copy as _biggs  # the Biggs scenario in a clean directory, NetCDF output


# ------------------------------------------------------------------------------ --speeds
def test_speed_range_never_goes_past_its_stop():
    """160:426:10 gives 160 ... 420 and the stop 426, never 430 km/h (the grid count was rounded
    to the nearest integer, so a stop past the middle of a step added a speed above it)."""
    from trainbridge.cli.commands import parse_speeds

    kmh = np.array(parse_speeds("160:426:10")) * 3.6
    assert kmh.max() == pytest.approx(426.0)
    assert np.allclose(kmh, list(range(160, 421, 10)) + [426])
    assert np.allclose(np.array(parse_speeds("160:424:10")) * 3.6, list(range(160, 421, 10)) + [424])
    assert np.allclose(np.array(parse_speeds("300:300:10")) * 3.6, [300])


@pytest.mark.parametrize("text, words", [("160:inf:10", "finite"), ("420:160:10", "START <= STOP"),
                                         ("160:420:0", "STEP > 0"), ("100,100", "twice"),
                                         ("160:200:10,200", "START:STOP:STEP")])
def test_bad_speed_lists_name_the_problem(tmp_path, capsys, text, words):
    """Bad --speeds give exit 2 and a message that says what is wrong (an infinite stop was an
    OverflowError, exit 70; the specific range messages were swallowed by a generic one; a speed
    given twice was computed twice into one file and the sweep then failed on the envelope)."""
    scenario = _biggs(tmp_path)
    assert main(["sweep", str(scenario), "--speeds", text, "-o", str(tmp_path / "s"), "-q"]) == 2
    err = capsys.readouterr().err
    assert "--speeds" in err and words in err and "bug" not in err


# ----------------------------------------------------------------------------- --scheduler
def test_unparsable_scheduler_address_is_bad_input(tmp_path, capsys):
    """--scheduler 'not an address' is bad input (exit 2, the option named), not an internal
    error asking for a bug report."""
    scenario = _biggs(tmp_path)
    assert main(["sweep", str(scenario), "--scheduler", "not an address", "-o", str(tmp_path / "s"), "-q"]) == 2
    err = capsys.readouterr().err
    assert "--scheduler" in err and "bug" not in err


def test_scheduler_that_refuses_fails_fast(tmp_path, capsys):
    """A scheduler address where nothing listens fails within seconds (it waited the whole
    20 s connect timeout), with a message naming the address."""
    pytest.importorskip("distributed")
    with socket.socket() as s:  # a free port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    scenario = _biggs(tmp_path)
    t0 = time.monotonic()
    code = main(["sweep", str(scenario), "--scheduler", f"tcp://127.0.0.1:{port}", "-o", str(tmp_path / "s"), "-q"])
    assert code == 2
    assert time.monotonic() - t0 < 8.0
    assert f"127.0.0.1:{port}" in capsys.readouterr().err


# ---------------------------------------------------------------------------------- run -o
@pytest.mark.parametrize("target", ["missing/out.nc", ".", "/proc/out.nc"])
def test_run_checks_the_output_before_computing(tmp_path, monkeypatch, capsys, target):
    """`run -o` into a directory that does not exist, at a directory, or into one where nothing
    can be written (/proc, writable by os.access for root) is refused before the run: the whole
    computation was done and then lost when the file could not be written."""
    if target.startswith("/proc") and not Path("/proc").is_dir():
        pytest.skip("no /proc here")
    scenario = _biggs(tmp_path)
    calls = []
    monkeypatch.setattr(sweep_module, "run_one", lambda *a, **k: calls.append(a))
    monkeypatch.chdir(tmp_path)
    assert main(["run", str(scenario), "-o", target, "-q"]) == 2
    assert calls == []
    err = capsys.readouterr().err
    assert {"missing/out.nc": "does not exist", ".": "is a directory", "/proc/out.nc": "cannot write"}[target] in err


def test_an_os_error_without_a_file_name_keeps_its_message():
    """An OSError without a file name (h5py's) is reported by its own message, not as
    'None: no such file'."""
    from trainbridge.cli import classify

    code, message = classify(FileNotFoundError(2, "Unable to synchronously create file"))
    assert code == 2 and "None" not in message and "Unable to synchronously create file" in message


# ---------------------------------------------------------------------------------- sweeps
@pytest.fixture(scope="module")
def sweep_dir(tmp_path_factory):
    """A finished two-speed Biggs sweep (90, 100 km/h), serial."""
    base = tmp_path_factory.mktemp("qa_sweep")
    scenario = _biggs(base)
    out = base / "sweep"
    assert main(["sweep", str(scenario), "--speeds", "90,100", "--workers", "1", "-o", str(out), "-q"]) == 0
    return scenario, out


def _copy_sweep(sweep_dir, tmp_path):
    scenario, out = sweep_dir
    dest = tmp_path / "sweep"
    shutil.copytree(out, dest)
    return scenario, dest


@pytest.mark.slow  # 13 s in the full suite on the loaded 2-core machine (load ~7)
def test_rerun_with_other_speeds_keeps_the_earlier_cases_in_the_envelope(sweep_dir, tmp_path, capsys):
    """A sweep re-run in the same directory with other --speeds computes only those, and the
    envelope (and so `check DIR`) covers every finished case of the directory: it covered only
    the last --speeds, so a peak of the first run vanished from the check while `check --limit`
    (rebuilt from every case) still saw it."""
    scenario, out = _copy_sweep(sweep_dir, tmp_path)
    assert main(["sweep", str(scenario), "--speeds", "95", "--workers", "1", "-o", str(out), "-q"]) == 0
    env = read_dataset(out / "envelope.nc")
    assert np.allclose(env["speed_kmh"].values, [90, 95, 100])
    capsys.readouterr()
    assert main(["check", str(out), "--json"]) == main(["check", str(out), "--json", "--limit",
                                                        "deck_acceleration=3.5"])
    first, second = [json.loads(part) for part in _json_parts(capsys.readouterr().out)]
    row = {r["name"]: r for r in first["rows"]}["deck_acceleration"]
    again = {r["name"]: r for r in second["rows"]}["deck_acceleration"]
    assert row["value"] == again["value"] and row["where"] == again["where"]


def _json_parts(text: str) -> list[str]:
    parts, depth, start = [], 0, None
    for k, c in enumerate(text):
        if c == "{":
            depth += 1
            start = k if depth == 1 else start
        elif c == "}":
            depth -= 1
            if depth == 0:
                parts.append(text[start:k + 1])
    return parts


@pytest.mark.slow  # 8 s in the full suite on the loaded 2-core machine (load ~7)
def test_failed_case_keeps_the_sweep_check_from_passing(tmp_path, monkeypatch, capsys):
    """A case that failed (e.g. the ISI diverged near a resonance) is missing from the envelope;
    `check DIR` and `check envelope.nc` must not then pass: they passed on the other speeds."""
    scenario = _biggs(tmp_path)
    out = tmp_path / "sweep"
    real = sweep_module.run_case

    def failing(path, speed, train, output, threads=None, **kwargs):
        if round(speed * 3.6) == 100:
            return {"status": "failed", "message": "ISI diverged at pass 7", "exit_code": 3}
        return real(path, speed, train, output, threads, **kwargs)

    monkeypatch.setattr(sweep_cases, "run_case", failing)
    assert main(["sweep", str(scenario), "--speeds", "90,100", "--workers", "1", "-o", str(out), "-q"]) == 4
    capsys.readouterr()
    for target in (out, out / "envelope.nc"):
        assert main(["check", str(target), "--limit", "car_body_acceleration_vertical=1"]) == 5  # incomplete
        text = capsys.readouterr().out
        assert "100.00 km/h" in text and "NOT EVALUATED" in text


def test_sweep_check_lists_what_it_could_not_evaluate(sweep_dir, capsys):
    """A check the runs cannot give (no floor points: car-body acceleration) is NOT EVALUATED in
    the sweep check as in the check of one case, and the verdict is the same: the sweep check
    dropped the row silently and passed where `check RESULT` did not."""
    _, out = sweep_dir
    # the Biggs sprung mass has no car body: its car-body check is not applicable (N/A), listed by
    # both checks, and the checks it can have pass: the same verdict, exit 0
    assert main(["check", str(out / "v0100.00kmh.nc")]) == 0
    single = capsys.readouterr().out
    assert main(["check", str(out)]) == 0
    swept = capsys.readouterr().out
    for text in (single, swept):
        row = next(line for line in text.splitlines() if line.startswith("car_body_acceleration_vertical"))
        assert row.rstrip().endswith("N/A") and "no vehicle model has a car body" in text
    assert "overall: PASS" in swept


def test_sweep_check_by_another_code_cites_that_code(sweep_dir, capsys):
    """`check DIR --code TB10621` checks against the TB 10621 limits (0.35 g, L/1600) and its
    table cites TB 10621 for them (it cited EN 1990 and L/600 beside the TB numbers)."""
    _, out = sweep_dir
    main(["check", str(out), "--code", "TB10621", "--json", "--limit", "car_body_acceleration_vertical=1.3"])
    rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)["rows"]}
    assert rows["deck_acceleration"]["limit"] == pytest.approx(0.35 * 9.80665, rel=1e-3)
    assert rows["deck_displacement"]["limit"] == pytest.approx(25.0 / 1600)
    for name in ("deck_acceleration", "deck_displacement"):
        assert "TB 10621" in rows[name]["standard"] and "EN 1990" not in rows[name]["standard"]


@pytest.mark.slow  # 7 s in the full suite on the loaded 2-core machine (load ~7)
def test_an_envelope_file_under_another_name_is_checked_and_plotted(sweep_dir, tmp_path, capsys):
    """An envelope copied into a report folder under another name is still recognised as an
    envelope (by its content): it was taken for a single result and refused."""
    _, out = sweep_dir
    copy = tmp_path / "report" / "bridge 12 envelope (final).nc"
    copy.parent.mkdir()
    shutil.copy(out / "envelope.nc", copy)
    expected = main(["check", str(out / "envelope.nc")])
    capsys.readouterr()
    assert main(["check", str(copy)]) == expected
    assert "deck_acceleration" in capsys.readouterr().out
    assert main(["plot", str(copy), "-o", str(tmp_path / "figs"), "-q"]) == 0


def test_combined_envelope_labels_each_resonance_with_its_order(tmp_path):
    """The HSLM envelope (max over trains) keeps the order i of each resonance speed f0·D/i, and
    the plot labels the line by it: the union of the trains' speeds was sorted and the plot took
    the position in that list for i (i=30 at the first resonance of HSLM-A1)."""
    import matplotlib

    matplotlib.use("Agg")
    import xarray as xr

    from trainbridge import plots

    f0 = 5.0

    def env(train, coach):
        speeds = np.array([80.0, 90.0, 100.0])
        return xr.Dataset({"deck_acceleration": ("speed", np.array([1.0, 2.0, 3.0]), {"limit": 3.5, "unit": "m/s2"})},
                          coords={"speed": speeds, "speed_kmh": ("speed", 3.6 * speeds)},
                          attrs={"resonance_speeds": [f0 * coach / i for i in (1, 2, 3, 4)], "train": train,
                                 "resonance_frequency": f0})

    combined = sweep_module.combine_envelopes({"a": env("a", 18.0), "b": env("b", 19.0)})
    speeds = np.atleast_1d(combined.attrs["resonance_speeds"])
    orders = np.atleast_1d(combined.attrs["resonance_orders"])
    assert len(speeds) == len(orders) == 8
    for v, i in zip(speeds, orders):
        assert min(abs(v * i / f0 - d) for d in (18.0, 19.0)) < 1e-9
    fig = plots.sweep_envelope(combined)
    labels = {t.get_text() for ax in fig.axes for t in ax.texts if t.get_text().startswith("i=")}
    assert labels == {"i=1"}  # in 80-100 m/s: 90 m/s (D = 18 m) and 95 m/s (D = 19 m), both i = 1
    import matplotlib.pyplot as plt

    plt.close(fig)



def _server(reply: bytes | None):
    """A TCP server on a free local port that accepts connections and sends ``reply`` (None:
    never a byte); returns (address, stop)."""
    import threading

    sock = socket.socket()
    sock.bind(("127.0.0.1", 0))
    sock.listen(8)
    sock.settimeout(0.2)
    stop = threading.Event()
    conns = []

    def serve():
        while not stop.is_set():
            try:
                conn, _ = sock.accept()
            except OSError:
                continue
            conns.append(conn)
            if reply is not None:
                conn.sendall(reply)

    threading.Thread(target=serve, daemon=True).start()

    def close():
        stop.set()
        for c in conns:
            c.close()
        sock.close()

    return f"tcp://127.0.0.1:{sock.getsockname()[1]}", close


@pytest.mark.parametrize("reply, words", [
    (b"HTTP/1.0 426 Upgrade Required\r\nconnection: close\r\ncontent-length: 0\r\n\r\n", "not as a Dask scheduler"),
    (None, "no Dask scheduler answered")])
def test_scheduler_address_of_another_server_is_bad_input(tmp_path, monkeypatch, capsys, reply, words):
    """--scheduler at a server that is no Dask scheduler is bad input saying so, within the
    connect timeout: one answering HTTP (e.g. the dashboard port 8787 instead of 8786) was read
    as a frame length of exabytes and reported as 'out of memory' (exit 3); one that accepts
    and stays silent made the sweep hang for ever (Dask's timeout ends at the connection)."""
    pytest.importorskip("distributed")
    monkeypatch.setattr(sweep_cases, "CONNECT_TIMEOUT", 3.0)
    address, close = _server(reply)
    try:
        scenario = _biggs(tmp_path)
        t0 = time.monotonic()
        assert main(["sweep", str(scenario), "--scheduler", address, "-o", str(tmp_path / "s"), "-q"]) == 2
        assert time.monotonic() - t0 < 10.0
    finally:
        close()
    err = capsys.readouterr().err
    assert words in err and "memory" not in err


def test_unconverged_case_keeps_the_sweep_check_from_passing(tmp_path, monkeypatch, capsys):
    """A case kept although its iteration did not converge (on_failure = "flag") is named in the
    sweep check, which does not pass; its peaks entered the envelope as if they were a solution."""
    scenario = _biggs(tmp_path)
    out = tmp_path / "sweep"
    real = sweep_module.run_case

    def unconverged(path, speed, train, output, threads=None, **kwargs):
        info = real(path, speed, train, output, threads, **kwargs)
        if round(speed * 3.6) == 100:
            info["converged"] = False
        return info

    monkeypatch.setattr(sweep_cases, "run_case", unconverged)
    assert main(["sweep", str(scenario), "--speeds", "90,100", "--workers", "1", "-o", str(out), "-q"]) == 0
    capsys.readouterr()
    assert main(["check", str(out), "--limit", "car_body_acceleration_vertical=1"]) == 5  # incomplete
    text = capsys.readouterr().out
    assert "unconverged_cases: NOT EVALUATED" in text and "100.00 km/h" in text


def test_the_manifest_is_strict_json(sweep_dir):
    """sweep.json is standard JSON (scripts read it with jq or JSON.parse): the peaks a case
    cannot give were written as NaN, which strict JSON parsers reject."""
    _, out = sweep_dir

    def refuse(name):
        raise ValueError(f"non-standard JSON constant {name}")

    manifest = json.loads((out / "sweep.json").read_text(), parse_constant=refuse)
    peaks = manifest["cases"]["v0100.00kmh"]["peaks"]
    assert peaks["deck_displacement"] > 0 and "car_body_acceleration_vertical" not in peaks


def test_a_changed_input_file_keeps_the_old_cases_out(tmp_path, capsys):
    """The sweep directory remembers the files the scenario reads (here train.file): after the
    vehicle file is edited, a re-run refuses the directory naming the file, instead of keeping
    the old cases beside new ones of another vehicle in one envelope (only the scenario's own
    text was hashed)."""
    scenario = _biggs(tmp_path)
    out = tmp_path / "sweep"
    argv = ["sweep", str(scenario), "--speeds", "90", "--workers", "1", "-o", str(out), "-q"]
    assert main(argv) == 0
    vehicle = tmp_path / "biggs_vehicle.toml"
    vehicle.write_text(vehicle.read_text().replace("sprung_mass = [5750.0]", "sprung_mass = [57500.0]"))
    capsys.readouterr()
    assert main(argv[:3] + ["90,100"] + argv[4:]) == 2
    err = capsys.readouterr().err
    assert "biggs_vehicle.toml" in err and "train.file" in err
    assert sorted(p.name for p in out.glob("v*.nc")) == ["v0090.00kmh.nc"]


def test_a_manifest_from_before_the_input_hashes_is_still_resumed(sweep_dir, tmp_path):
    """A sweep directory written before the input files were hashed (no 'input_files' in its
    manifest) resumes as before: its finished cases are kept."""
    scenario, out = _copy_sweep(sweep_dir, tmp_path)
    manifest = json.loads((out / "sweep.json").read_text())
    manifest.pop("input_files", None)
    (out / "sweep.json").write_text(json.dumps(manifest))
    assert main(["sweep", str(scenario), "--speeds", "90,100", "--workers", "1", "-o", str(out), "-q"]) == 0
    assert "input_files" in json.loads((out / "sweep.json").read_text())


@pytest.mark.slow  # 7 s in the full suite on the loaded 2-core machine (load ~7)
def test_a_train_envelope_checked_with_limits_stays_that_trains(tmp_path, capsys):
    """`check envelope-<train>.nc --limit ...` rebuilds that train's envelope: it rebuilt the
    maximum over every train of the sweep, so the table named another train's peak."""
    scenario = tmp_path / "two_trains.toml"
    scenario.write_text((EXAMPLES / "hslm_15m.toml").read_text()
                        .replace('library = ["hslm_a1", "hslm_a2", "hslm_a3", "hslm_a4", "hslm_a5",\n'
                                 '           "hslm_a6", "hslm_a7", "hslm_a8", "hslm_a9", "hslm_a10"]',
                                 'library = ["hslm_a1", "hslm_a3"]')
                        .replace('tail = "0.5 s"', 'tail = "0 s"'))
    out = tmp_path / "sweep"
    assert main(["sweep", str(scenario), "--speeds", "350", "--workers", "1", "-o", str(out), "-q"]) in (0, 1)
    capsys.readouterr()
    for limits in ([], ["--limit", "deck_acceleration=3.5"]):
        main(["check", str(out / "envelope-hslm_a3.nc"), "--json", *limits])
        rows = {r["name"]: r for r in json.loads(capsys.readouterr().out)["rows"]}
        assert "hslm_a1" not in rows["deck_acceleration"]["where"]
        value = rows["deck_acceleration"]["value"]
        if not limits:
            first = value
    assert value == first


@pytest.mark.slow  # 5 s in the full suite on the loaded 2-core machine (load ~7)
def test_a_results_file_given_as_an_envelope_is_named(tmp_path):
    """check_sweep / load_envelope given the results file of one run (e.g. a file of the sweep
    directory) say it is one case, not an envelope: check_sweep failed with a TypeError."""
    from trainbridge.errors import InputError

    scenario = _biggs(tmp_path)
    result = tmp_path / "one.nc"
    assert main(["run", str(scenario), "-o", str(result), "-q"]) == 0
    for call in (sweep_module.check_sweep, sweep_module.load_envelope):
        with pytest.raises(InputError, match="one run, not a sweep envelope"):
            call(result)
