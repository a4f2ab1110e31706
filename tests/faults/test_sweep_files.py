"""Files of runs and sweeps under faults (fault class: "Lost work and stray processes" and "Files that
are not what they claim"): a full disk is a clean exit 2 naming the directory, with no temporary
file left and the old file intact; the sweep lock never follows a link; temporary files whose
writer is gone are cleaned.

The full disk is a 2 MB tmpfs (the tests run as root; skipped where mounting is not permitted),
filled up to the free space a test wants by a filler file. The scenario is the cheap one of
test_sweep_processes.py (a four-axle locomotive as moving forces on a 15 m span) with every
history group kept (a results file of about 1.6 MB at 200 km/h).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from faults.test_sweep_processes import EXE, write_scenario

TIMEOUT = 180


def _env():
    return {**os.environ, "PYTHONWARNINGS": "ignore"}


def cli(*args, cwd=None):
    try:
        proc = subprocess.run([str(EXE), *map(str, args)], capture_output=True, text=True, timeout=TIMEOUT, cwd=cwd,
                              stdin=subprocess.DEVNULL, env=_env())
    except subprocess.TimeoutExpired:
        pytest.fail(f"trainbridge {' '.join(map(str, args))} did not finish in {TIMEOUT} s")
    return proc.returncode, proc.stdout, proc.stderr


@pytest.fixture
def scenario(tmp_path):
    """The cheap scenario with every history group (no [output] channels): 1.6 MB per case."""
    path = write_scenario(tmp_path)
    path.write_text(path.read_text().replace('record_nodes = [5]\nchannels = ["deck"]\n', ""))
    return path


@pytest.fixture
def small_disk(tmp_path):
    """A directory on its own 2 MB tmpfs; unmounted afterwards."""
    mount = tmp_path / "disk"
    mount.mkdir()
    try:
        done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(mount)], capture_output=True,
                              text=True, timeout=30)
    except (OSError, subprocess.TimeoutExpired) as err:
        pytest.skip(f"cannot mount a tmpfs here ({err})")
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here (not root or no permission): {done.stderr.strip()}")
    try:
        yield mount
    finally:
        subprocess.run(["umount", "-l", str(mount)], capture_output=True, timeout=30)


def fill(mount: Path, leave: int) -> None:
    """Fill the file system of ``mount`` until about ``leave`` bytes are free."""
    import shutil

    free = shutil.disk_usage(mount).free
    if free > leave:
        with open(mount / "filler", "wb") as handle:
            handle.write(b"\0" * (free - leave))


def leftovers(directory: Path) -> list[str]:
    return sorted(p.name for p in directory.iterdir() if p.name.endswith((".partial", ".tmp")))


def test_run_on_a_full_disk_exits_2_naming_the_directory(scenario, small_disk):
    """`trainbridge run -o` onto a file system too small for the results file: exit 2 with
    "no space left on <dir>" (before: a segmentation fault, exit 139, after ~290 h5py
    tracebacks), no temporary file left, the old file of that name intact."""
    old = small_disk / "run.nc"
    old.write_bytes(b"the old results")
    code, _, err = cli("run", scenario, "--speed", "200", "-o", old, "-q")
    assert code == 2, err
    assert f"no space left on {small_disk}" in err and "Traceback" not in err, err
    assert old.read_bytes() == b"the old results"
    assert leftovers(small_disk) == []


def test_a_write_that_runs_out_of_space_is_a_clean_error(scenario, small_disk, tmp_path):
    """The write itself running out of space (the free-space check passed, e.g. another writer
    took the space since): h5py's ENOSPC becomes NoSpaceError naming the directory, the temporary
    file is removed, the old file is intact and the process ends normally (no segfault) - for
    NetCDF (a failure at the data and at the close) and for .npz."""
    script = tmp_path / "write.py"
    script.write_text(textwrap.dedent(f"""
        import collections, shutil, sys
        from trainbridge.scenario import load_scenario
        result = load_scenario({str(scenario)!r}).run(200 / 3.6)
        Usage = collections.namedtuple("Usage", "total used free")
        shutil.disk_usage = lambda d: Usage(1 << 40, 0, 1 << 40)  # the check passes: the write fails
        for name in sys.argv[1:]:
            try:
                result.save({str(small_disk)!r} + "/" + name)
            except Exception as err:
                print(type(err).__name__, err.directory, err)
    """))
    (small_disk / "run.nc").write_bytes(b"old nc")
    (small_disk / "run.npz").write_bytes(b"old npz")
    fill(small_disk, 600_000)  # room for the HDF5 metadata and part of the data, not the whole file
    done = subprocess.run([sys.executable, str(script), "run.nc", "run.npz"], capture_output=True, text=True,
                          timeout=TIMEOUT, env=_env())
    assert done.returncode == 0, (done.returncode, done.stderr[-2000:])
    lines = done.stdout.splitlines()
    assert len(lines) == 2 and all(line.startswith(f"NoSpaceError {small_disk} no space left on {small_disk}")
                                   for line in lines), done.stdout
    assert (small_disk / "run.nc").read_bytes() == b"old nc" and (small_disk / "run.npz").read_bytes() == b"old npz"
    assert leftovers(small_disk) == []


@pytest.mark.slow  # 12 s in the full suite on the loaded 2-core machine (load ~7)
def test_sweep_on_a_full_disk_exits_2_and_keeps_its_pool(scenario, small_disk):
    """A sweep (two workers) whose case files do not fit: exit 2 with "no space left on <dir>"
    (before: the worker died and every case was "worker process lost", without a word about
    disk space), no temporary file left (.partial, .sweep.json.*.tmp), the manifest readable."""
    out = small_disk / "sweep"
    fill(small_disk, 1_000_000)  # the manifest and the reference fit; a 1.6 MB case file does not
    code, _, err = cli("sweep", scenario, "--speeds", "200:250:25", "--solver", "fe", "--workers", "2",
                       "--histories", "all", "-o", out, "-q")
    assert code == 2, err
    assert f"no space left on {out}" in err, err
    assert "worker process lost" not in err and "Traceback" not in err, err
    assert leftovers(out) == []
    manifest = json.loads((out / "sweep.json").read_text())
    assert all(e.get("status") != "failed" for e in manifest["cases"].values())  # nothing blamed on a case


def test_a_symlinked_lock_is_refused_and_its_target_untouched(scenario, tmp_path):
    """A symbolic link where the sweep lock goes (`.sweep.lock` -> a victim file): the sweep is
    refused, naming the lock, and the victim keeps its bytes (before: opened with
    open(path, "w"), which truncated the link's target)."""
    out = tmp_path / "sweep"
    out.mkdir()
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    (out / ".sweep.lock").symlink_to(victim)
    code, _, err = cli("sweep", scenario, "--speeds", "200", "-o", out, "-q")
    assert code == 2, err
    assert f"{out / '.sweep.lock'}: the sweep lock is a symbolic link" in err, err
    assert victim.read_text() == "precious"
    assert not (out / "sweep.json").exists()


def test_a_hard_linked_lock_is_refused_and_its_target_untouched(tmp_path):
    """A hard link where the sweep lock goes (another file's name) is refused too: writing the
    owner's pid into it would overwrite that file."""
    from trainbridge.errors import InputError
    from trainbridge.sweep.cases import _SweepLock

    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    os.link(victim, tmp_path / ".sweep.lock")
    with pytest.raises(InputError, match="hard links"):
        with _SweepLock(tmp_path):
            pass
    assert victim.read_text() == "precious"


def test_stale_temporary_files_of_gone_writers_are_cleaned(tmp_path):
    """Taking the sweep lock removes the temporary files whose writer is gone: a manifest's
    `.sweep.json.<pid>.tmp` (left by a full disk) and a results file's `.partial` (left by a lost
    worker), old and new names; a live writer's file and every other file stay."""
    from trainbridge.sweep.cases import _SweepLock

    gone = _dead_pid()
    live = os.getppid()  # a process that runs (this one's parent)
    stale = [f".sweep.json.{gone}.tmp", f".sweep.json.{gone}.k3j_x9a.tmp", f".v0200.00kmh.nc.{gone}.1a2b3c4d.partial",
             f".sweep.nc.{gone}.deadbeef.partial"]
    kept = [f".v0225.00kmh.nc.{live}.1a2b3c4d.partial", f".sweep.json.{live}.abc.tmp", "v0200.00kmh.nc", "sweep.json",
            ".reference.nc"]
    for name in stale + kept:
        (tmp_path / name).write_bytes(b"x")
    with _SweepLock(tmp_path):
        assert sorted(p.name for p in tmp_path.iterdir()) == sorted(kept + [".sweep.lock"])
    assert (tmp_path / ".sweep.lock").read_text().strip() == str(os.getpid())  # the owner, for the workers


def _dead_pid() -> int:
    proc = subprocess.Popen(["true"])
    proc.wait()
    return proc.pid
