"""Processes of a local-pool sweep under faults (fault class: "Lost work and stray processes"): a
killed worker loses no case, a killed sweep leaves no worker behind and no file written after it.

Each test runs ``.venv/bin/trainbridge sweep`` in a subprocess on the cheapest scenario there is
(a 19 m four-axle locomotive as moving forces over a 15 m span of 10 elements, the FE path, two
workers) and waits for a readiness signal, the first case in the sweep's journal, before it kills
anything: no guessed sleeps.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

EXE = Path(sys.executable).with_name("trainbridge")
SPEEDS = "150:250:25"  # 5 cases: 3 or more are left when the first one is in the journal
N_CASES = 5
TIMEOUT = 240  # guards against a hang only; a sweep here takes 10-50 s on a loaded 2-core machine

SCENARIO = """
name = "fault_sweep"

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
polar_inertia = "91690 kg*m^2/m"
added_mass = "6.3 t/m"

[train]
file = "loco.toml"
moving_forces = true

[analysis]
speeds_kmh = [200]
approach = "0 m"
tail = "0.1 s"
dt = "1 ms"

[output]
format = "netcdf"
record_nodes = [5]
channels = ["deck"]
"""

TRAIN = """
[vehicles.loco]
kind = "moving_forces"
description = "a four-axle locomotive as moving forces"
sources = ["made up for the fault tests"]
[vehicles.loco.parameters]
offsets = [2.5, 5.0, 14.0, 16.5]
axle_loads = [200e3, 200e3, 200e3, 200e3]
length = 19.0

[trains.loco]
vehicles = ["loco"]
"""


def write_scenario(directory: Path) -> Path:
    (directory / "loco.toml").write_text(TRAIN)
    path = directory / "fault_sweep.toml"
    path.write_text(SCENARIO)
    return path


def sweep_argv(scenario: Path, out: Path, *extra, speeds: str = SPEEDS) -> list[str]:
    return [str(EXE), "sweep", str(scenario), "--speeds", speeds, "--solver", "fe", "--workers", "2",
            "--histories", "all", "-o", str(out), "-q", *extra]


def _env():
    return {**os.environ, "PYTHONWARNINGS": "ignore"}


def children(pid: int) -> dict[int, str]:
    """pid -> command line of the live child processes of ``pid`` (from /proc)."""
    found = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid and stat.rsplit(")", 1)[1].split()[0] != "Z":
                found[int(entry.name)] = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except (OSError, IndexError, ValueError):
            continue
    return found


def alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"  # a zombie has ended


def workers_of(pid: int) -> list[int]:
    return sorted(p for p, cmd in children(pid).items() if "spawn_main" in cmd)


def wait_first_case(proc: subprocess.Popen, out: Path) -> None:
    """Until the sweep's journal holds a finished case (or the sweep ended: a failure)."""
    journal = out / ".sweep.journal"
    deadline = time.monotonic() + TIMEOUT
    while not (journal.is_file() and journal.stat().st_size > 0):
        if proc.poll() is not None:
            pytest.fail(f"the sweep ended (exit {proc.returncode}) before its first case: {proc.stderr.read()}")
        if time.monotonic() > deadline:
            proc.kill()
            pytest.fail("no case finished in time")
        time.sleep(0.02)


def case_files(out: Path) -> dict[str, int]:
    return {p.name: p.stat().st_mtime_ns for p in out.glob("v*.nc")}


@pytest.fixture
def scenario(tmp_path):
    return write_scenario(tmp_path)


@pytest.mark.slow  # 33 s in the full suite on the loaded 2-core machine (load ~7)
@pytest.mark.skipif(not Path("/proc").is_dir(), reason="finds the worker processes in /proc")
def test_a_killed_worker_fails_no_case_and_the_same_run_finishes_them(scenario, tmp_path):
    """A local-pool worker killed (SIGKILL) in the middle of a sweep fails no other case: the pool
    is made again, the unfinished cases run again, and the same run ends with every case done,
    exit 0, no .partial file left (before: 16 of 20 cases failed with BrokenProcessPool)."""
    out = tmp_path / "sweep"
    proc = subprocess.Popen(sweep_argv(scenario, out), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=_env())
    try:
        wait_first_case(proc, out)
        workers = workers_of(proc.pid)
        assert len(workers) == 2, children(proc.pid)
        os.kill(workers[0], signal.SIGKILL)
        _, err = proc.communicate(timeout=TIMEOUT)
    finally:
        proc.kill()
        proc.wait()
    assert proc.returncode == 0, err
    assert f"{N_CASES} cases done ({N_CASES} computed now, 0 kept from before), 0 failed" in err, err
    manifest = json.loads((out / "sweep.json").read_text())
    assert {stem: e["status"] for stem, e in manifest["cases"].items()} == {
        Path(name).stem: "done" for name in case_files(out)}
    assert len(case_files(out)) == N_CASES
    assert not list(out.glob(".*.partial")) and not list(out.glob(".sweep.json.*.tmp"))
    assert not workers_of(proc.pid)


@pytest.mark.slow  # 17 s in the full suite on the loaded 2-core machine (load ~7)
@pytest.mark.skipif(not Path("/proc").is_dir(), reason="finds the worker processes in /proc")
def test_a_killed_sweep_leaves_no_worker_and_no_file_written_after_it(scenario, tmp_path):
    """The sweep's main process killed with SIGKILL: its workers end within a few seconds (they
    die with their parent) and write no case file after the kill (before: they went on, wrote five
    case files outside any lock and then idled at ~330 MB each). (A re-run resumes:
    tests/cli/test_cli.py::test_killed_sweep_keeps_finished_cases.)"""
    out = tmp_path / "sweep"
    proc = subprocess.Popen(sweep_argv(scenario, out), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            env=_env())
    try:
        wait_first_case(proc, out)
        workers = workers_of(proc.pid)
        assert len(workers) == 2, children(proc.pid)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        files = case_files(out)
        deadline = time.monotonic() + 5.0
        while any(alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.02)
        assert not [w for w in workers if alive(w)], "workers outlived the sweep"
        assert len(files) < N_CASES
        assert case_files(out) == files  # nothing renamed into the directory after the kill
    finally:
        for w in workers_of(proc.pid):
            os.kill(w, signal.SIGKILL)


def test_a_worker_renames_nothing_once_its_sweep_is_gone(tmp_path, monkeypatch):
    """The check a pool worker makes before a file is renamed into the sweep directory: it is
    refused when the lock names another owner than the worker's parent (a killed sweep whose
    directory a new sweep has locked) or when the worker's parent is no longer the sweep."""
    from trainbridge.errors import InputError
    from trainbridge.sweep import cases

    lock = tmp_path / ".sweep.lock"
    monkeypatch.setattr(os, "getppid", lambda: 4242)
    lock.write_text("4242\n")
    cases._check_owner(4242, str(lock), tmp_path / "v.nc")  # the parent holds the lock: allowed
    lock.write_text("4343\n")
    with pytest.raises(InputError, match="no longer holds the lock"):
        cases._check_owner(4242, str(lock), tmp_path / "v.nc")
    lock.write_text("4242\n")
    with pytest.raises(InputError, match="no longer holds the lock"):
        cases._check_owner(1111, str(lock), tmp_path / "v.nc")  # the worker's parent is not the sweep


#: Installed in the workers through PYTHONPATH (sitecustomize runs at every interpreter start):
#: the case at FAULT_KILL_KMH kills its own worker process each time it starts; the package has
#: no hook for this.
SITECUSTOMIZE = '''
import os
if os.environ.get("FAULT_KILL_KMH"):
    import signal
    import trainbridge.sweep.cases as cases

    real = cases.run_case

    def run_case(path, speed, *args, **kwargs):
        if round(speed * 3.6) == int(os.environ["FAULT_KILL_KMH"]):
            os.kill(os.getpid(), signal.SIGKILL)
        return real(path, speed, *args, **kwargs)

    cases.run_case = run_case
'''


@pytest.mark.slow  # 24 s in the full suite on the loaded 2-core machine (load ~7)
def test_a_case_that_kills_its_worker_twice_is_failed_and_only_that_one(scenario, tmp_path):
    """A case whose own worker dies every time it runs (here: it kills itself) is reported failed
    after two losses, "worker process lost while running this case"; the cases that ran beside it
    in the other worker are not blamed and finish (exit 4: some cases failed)."""
    hooks = tmp_path / "hooks"
    hooks.mkdir()
    (hooks / "sitecustomize.py").write_text(SITECUSTOMIZE)
    env = {**_env(), "FAULT_KILL_KMH": "200",
           "PYTHONPATH": os.pathsep.join(filter(None, [str(hooks), os.environ.get("PYTHONPATH")]))}
    out = tmp_path / "sweep"
    done = subprocess.run(sweep_argv(scenario, out, speeds="175,200,225"), capture_output=True, text=True,
                          timeout=TIMEOUT, env=env)
    assert done.returncode == 4, done.stderr
    assert "FAILED 200.00 km/h: worker process lost while running this case (2 times" in done.stderr, done.stderr
    assert "2 cases done (2 computed now, 0 kept from before), 1 failed" in done.stderr, done.stderr
    manifest = json.loads((out / "sweep.json").read_text())
    assert [stem for stem, e in manifest["cases"].items() if e["status"] != "done"] == ["v0200.00kmh"]
    assert not list(out.glob(".*.partial"))


def test_a_case_lost_with_a_broken_pool_before_runs_again_on_a_plain_rerun(scenario, tmp_path):
    """A case an earlier version recorded as failed only because the pool broke ("worker process
    lost: BrokenProcessPool ...") is computed by a plain re-run, without --retry-failed; a case
    that failed by itself stays failed until --retry-failed."""
    from trainbridge.sweep import run_sweep

    out = tmp_path / "sweep"
    run_sweep(scenario, out, speeds=[200 / 3.6, 225 / 3.6], workers=1, solver="fe", histories="none")
    manifest = json.loads((out / "sweep.json").read_text())
    for stem, message in (("v0200.00kmh", "worker process lost: BrokenProcessPool: A process in the process pool "
                                          "was terminated abruptly"), ("v0225.00kmh", "ISI diverged at pass 7")):
        entry = manifest["cases"][stem]
        manifest["cases"][stem] = {"status": "failed", "exit_code": 3, "message": message,
                                   **{k: entry[k] for k in ("label", "speed", "train", "seed")}}
    (out / "sweep.json").write_text(json.dumps(manifest))
    again = run_sweep(scenario, out, speeds=[200 / 3.6, 225 / 3.6], workers=1, solver="fe", histories="none")
    assert again.computed == 1 and list(again.failed) == ["225.00 km/h"], (again.computed, again.failed)
    assert json.loads((out / "sweep.json").read_text())["cases"]["v0200.00kmh"]["status"] == "done"


@pytest.mark.parametrize("how", ["pdeathsig", "watch"])
def test_a_worker_ends_when_its_parent_does(tmp_path, how):
    """The worker initializer alone: a process set up by it ends when its parent is killed, by
    Linux's PR_SET_PDEATHSIG or, with that left out (as on other systems), by its watch of the
    parent's pid (every PARENT_POLL_SECONDS)."""
    if how == "pdeathsig" and not sys.platform.startswith("linux"):
        pytest.skip("PR_SET_PDEATHSIG is Linux's")
    pid_file = tmp_path / "child.pid"
    child = ("import os, sys, time\n"
             + ("sys.platform = 'other'\n" if how == "watch" else "")
             + "from trainbridge.sweep import cases\n"
             "cases._worker_init(os.getppid(), None, None)\n"
             f"open({str(pid_file)!r}, 'w').write(str(os.getpid()))\n"
             "time.sleep(60)\n")
    parent = subprocess.Popen([sys.executable, "-c", f"import subprocess, sys, time\n"
                               f"subprocess.Popen([sys.executable, '-c', {child!r}])\ntime.sleep(60)\n"])
    try:
        deadline = time.monotonic() + 60
        while not (pid_file.is_file() and pid_file.read_text()):
            assert time.monotonic() < deadline, "the child did not start"
            time.sleep(0.02)
        worker = int(pid_file.read_text())
        assert alive(worker)
        parent.kill()
        parent.wait()
        deadline = time.monotonic() + 5.0
        while alive(worker) and time.monotonic() < deadline:
            time.sleep(0.02)
        assert not alive(worker), "the worker outlived its parent"
    finally:
        parent.kill()
        if pid_file.is_file() and pid_file.read_text() and alive(int(pid_file.read_text())):
            os.kill(int(pid_file.read_text()), signal.SIGKILL)
