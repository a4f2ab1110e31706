"""Cases of a sweep and their execution: trains x speeds, run on a local process pool, on a Dask
cluster or here, each finished case kept in the sweep directory (its results file and its entry in
the manifest ``sweep.json``) so that a re-run resumes; one sweep per directory at a time (a lock).
"""

from __future__ import annotations

import math
import os
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from trainbridge.errors import InputError
from trainbridge.sweep.envelope import write_envelope
from trainbridge.sweep.manifest import _open_manifest, _write_manifest

# ---------------------------------------------------------------------------------------- cases
def run_one(scenario, case, progress=None, threads: int | None = None):
    """Run one :class:`trainbridge.scenario.Case` of ``scenario``."""
    return scenario.run(case.speed, progress=progress, train=case.train, threads=threads)


def scenario_trains(scenario) -> list[str] | None:
    """Names of the trains of a multi-train scenario, or None for one train."""
    names = [n for n in scenario.train_names if n is not None]
    return names if len(names) > 1 else None


def cases_of(scenario, speeds=None):
    speeds = list(scenario.speeds if speeds is None else speeds)
    if not speeds:
        raise InputError(f"{scenario.path}: analysis: no speeds given; expected a speed or a speed list")
    return scenario.cases_at(speeds)




def select_case(scenario, speed_kmh: float | None, train: str | None):
    """The one case ``trainbridge run`` computes."""
    trains = scenario_trains(scenario)
    if train is not None and trains is None:
        raise InputError(f"--train {train!r}: the scenario {scenario.path} has one train")
    if trains is not None:
        if train is None:
            raise InputError(f"{scenario.path}: train: the scenario lists {len(trains)} trains ({', '.join(trains)}); "
                             "choose one with --train or run them all with `trainbridge sweep`")
        if train not in trains:
            raise InputError(f"--train {train!r}: expected one of {trains}")
    if speed_kmh is not None:
        if not (0 < speed_kmh < 2000):
            raise InputError(f"--speed {speed_kmh!r}: expected a speed in (0, 2000) km/h")
        return _one_case(scenario, speed_kmh / 3.6, train)
    speeds = list(scenario.speeds)
    if len(speeds) != 1:
        listed = ", ".join(f"{v * 3.6:g}" for v in speeds[:6]) + (" ..." if len(speeds) > 6 else "")
        raise InputError(f"{scenario.path}: analysis: the scenario lists {len(speeds)} speeds ({listed} km/h); "
                         "choose one with --speed KMH or run them all with `trainbridge sweep`")
    return _one_case(scenario, float(speeds[0]), train)


def _one_case(scenario, speed: float, train: str | None):
    return next(c for c in scenario.cases_at([speed]) if c.train == train)


# ------------------------------------------------------------------------------------ the worker
_SCENARIOS: dict[str, object] = {}


def run_case(scenario_path: str, speed: float, train: str | None, output: str, threads: int | None = None) -> dict:
    """Run one case in a worker and write its results file; never raises (the error is returned).

    The scenario is loaded once per worker process and kept.
    """
    t0 = time.perf_counter()
    try:
        from trainbridge.scenario import load_scenario

        scenario = _SCENARIOS.get(scenario_path)
        if scenario is None:
            scenario = _SCENARIOS[scenario_path] = load_scenario(scenario_path)
        case = _one_case(scenario, speed, train)
        result = run_one(scenario, case, threads=threads)
        result.save(output)
        info = {"status": "done", "file": Path(output).name, "seconds": time.perf_counter() - t0}
        it = result.iteration
        if it is not None:
            info.update(passes=it.passes, converged=bool(it.converged))
        info["peaks"] = _peaks(result)
        return info
    except Exception as err:  # reported, the sweep goes on
        from trainbridge.cli import EXIT_INTERNAL, classify

        code, message = classify(err)
        info = {"status": "failed", "message": message, "exit_code": code, "seconds": time.perf_counter() - t0}
        if code == EXIT_INTERNAL:
            info["traceback"] = traceback.format_exc()
        return info


def _peaks(result) -> dict:
    try:
        from trainbridge.indices import peaks
    except ImportError:  # pragma: no cover - the package ships the indices
        return {}
    # only the finite ones (the manifest stays strict JSON); a missing name is NaN in the envelope
    return {k: float(v) for k, v in peaks(result).items() if math.isfinite(v)}


# ----------------------------------------------------------------------------------- the sweep
@dataclass
class SweepSummary:
    directory: Path
    done: int = 0
    computed: int = 0
    skipped: int = 0
    failed: dict[str, str] = field(default_factory=dict)
    envelope_path: Path | None = None


def run_sweep(scenario, directory: Path, speeds=None, workers: int | None = None, scheduler: str | None = None,
              quiet: bool = False, retry_failed: bool = False) -> SweepSummary:
    directory = Path(directory)
    cases = cases_of(scenario, speeds)
    directory.mkdir(parents=True, exist_ok=True)
    with _SweepLock(directory):
        return _run_locked(scenario, directory, cases, workers, scheduler, quiet, retry_failed)


class _SweepLock:
    """One sweep per directory at a time (an advisory lock held for the whole sweep), so that the
    temporary files left by a killed sweep can be removed safely."""

    def __init__(self, directory: Path):
        self.path = directory / ".sweep.lock"
        self.handle = None

    def __enter__(self):
        import fcntl

        self.handle = open(self.path, "w")
        try:
            fcntl.flock(self.handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self.handle.close()
            raise InputError(f"{self.path.parent}: another sweep is running in this directory") from None
        for stale in self.path.parent.glob(".*.partial"):  # left by a killed writer: never a result
            stale.unlink(missing_ok=True)
        return self

    def __exit__(self, *exc):
        self.handle.close()
        return False


def _run_locked(scenario, directory, cases, workers, scheduler, quiet, retry_failed) -> SweepSummary:
    from trainbridge.cli.progress import CaseProgress

    manifest = _open_manifest(directory, scenario)
    suffix = ".npz" if getattr(getattr(scenario, "output", None), "format", "netcdf") == "npz" else ".nc"
    summary = SweepSummary(directory)
    todo = []
    for case in cases:
        entry = manifest["cases"].get(case.file_stem)
        path = directory / (case.file_stem + suffix)
        if path.exists():
            summary.skipped += 1
            if entry is None or entry.get("status") != "done":  # a file from before the manifest entry
                manifest["cases"][case.file_stem] = {"status": "done", "file": path.name, "label": case.label,
                                                     "speed": case.speed, "train": case.train}
            continue
        if entry is not None and entry.get("status") == "failed" and not retry_failed:
            summary.failed[case.label] = entry.get("message", "failed before") + " (from an earlier run; --retry-failed)"
            continue
        todo.append((case, path))
    _write_manifest(directory, manifest)

    bar = CaseProgress(len(cases), initial=len(cases) - len(todo), quiet=quiet)
    try:
        for case, info in _execute(scenario, todo, workers, scheduler):
            info.update(label=case.label, speed=case.speed, train=case.train)
            manifest["cases"][case.file_stem] = info
            _write_manifest(directory, manifest)
            if info["status"] == "done":
                summary.computed += 1
            else:
                summary.failed[case.label] = info["message"]
            bar.done(case.label, info["status"] == "done")
    finally:
        bar.close()
        _write_manifest(directory, manifest)
    summary.done = sum(1 for c in cases if manifest["cases"].get(c.file_stem, {}).get("status") == "done")
    # over every finished case of the directory (earlier runs' other --speeds too), as check_sweep
    summary.envelope_path = write_envelope(directory, manifest, None)
    return summary


def _execute(scenario, todo, workers, scheduler):
    """Yield (case, info) as cases finish, on Dask, on a process pool, or here (one worker)."""
    if not todo:
        return
    path = str(Path(scenario.path).resolve())
    if scheduler:
        yield from _execute_dask(path, todo, scheduler)
        return
    cores = os.cpu_count() or 1
    workers = min(workers or cores, len(todo))
    if workers == 1:
        for case, out in todo:
            yield case, run_case(path, case.speed, case.train, str(out))
        return
    import concurrent.futures as cf
    import multiprocessing

    # Spawned workers inherit the environment: one OpenMP/CHOLMOD thread share per worker,
    # set before they import the core (it reads the variables when it is loaded).
    share = str(max(1, cores // workers))
    saved = {k: os.environ.get(k) for k in ("OMP_THREAD_LIMIT", "OMP_NUM_THREADS")}
    os.environ["OMP_THREAD_LIMIT"] = share
    os.environ["OMP_NUM_THREADS"] = share
    try:
        pool = cf.ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    futures = {}
    try:
        for case, out in todo:
            futures[pool.submit(run_case, path, case.speed, case.train, str(out), int(share))] = case
        for fut in cf.as_completed(futures):
            case = futures[fut]
            try:
                info = fut.result()
            except Exception as err:  # the worker process died (e.g. killed, out of memory)
                info = {"status": "failed", "message": f"worker process lost: {type(err).__name__}: {err}",
                        "exit_code": 3}
            yield case, info
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _execute_dask(path: str, todo, scheduler: str):
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise InputError("--scheduler: Dask distributed is not installed; pip install 'trainbridge[dask]'") from None
    client = _connect(Client, scheduler)
    try:
        futures = {}
        for case, out in todo:
            fut = client.submit(run_case, path, case.speed, case.train, str(out), 1, pure=False,
                                key=f"trainbridge-{case.file_stem}-{os.getpid()}-{time.time_ns()}")
            futures[fut] = case
        for fut in as_completed(list(futures), loop=client.loop):  # not the default client
            case = futures[fut]
            try:
                info = fut.result()
            except Exception as err:
                info = {"status": "failed", "message": f"dask worker lost: {type(err).__name__}: {err}",
                        "exit_code": 3}
            yield case, info
    finally:
        client.close()


#: Seconds to reach a Dask scheduler and complete its handshake before a sweep gives up.
CONNECT_TIMEOUT = 20.0


def _connect(client_class, scheduler: str):
    """A Dask client of ``scheduler``, or an InputError within about :data:`CONNECT_TIMEOUT` s:
    nothing listening, a server that accepts and never answers (Dask's own timeout covers the
    connection, not the handshake after it) or one that answers but is no scheduler."""
    import threading

    _probe_scheduler(scheduler, timeout=min(5.0, CONNECT_TIMEOUT))
    box: dict = {}

    def connect():
        try:
            # not the default client: a half-made one would stay dask's scheduler in this process
            # (xarray would then take a distributed lock for every NetCDF file it writes)
            box["client"] = client_class(scheduler, timeout=f"{max(1.0, 0.8 * CONNECT_TIMEOUT):g}s",
                                         set_as_default=False)
        except BaseException as err:  # noqa: B036 - handed to the caller
            box["error"] = err

    thread = threading.Thread(target=connect, name="trainbridge-dask-connect", daemon=True)
    thread.start()
    thread.join(CONNECT_TIMEOUT)
    if thread.is_alive():  # left behind (a daemon thread): the command ends with the error
        raise InputError(f"--scheduler {scheduler!r}: the address accepts connections but no Dask scheduler "
                         f"answered within {CONNECT_TIMEOUT:g} s (is it the scheduler's address and port?)")
    err = box.get("error")
    if isinstance(err, (OSError, TimeoutError, ValueError)):
        raise InputError(f"--scheduler {scheduler!r}: cannot connect ({err})") from None
    if isinstance(err, Exception):  # e.g. MemoryError: another server's reply read as a frame length
        raise InputError(f"--scheduler {scheduler!r}: the address answers, but not as a Dask scheduler "
                         f"({type(err).__name__}); the dashboard (HTTP, often port 8787) is not the scheduler "
                         "(often tcp://host:8786)") from None
    if err is not None:
        raise err
    return box["client"]


def _probe_scheduler(scheduler: str, timeout: float = 5.0) -> None:
    """Fail fast on an address that cannot be a scheduler's, or a TCP one where nothing answers
    (Dask's client would retry until its whole timeout)."""
    import socket

    from distributed.comm import parse_address, parse_host_port

    try:
        protocol, location = parse_address(scheduler)
        host, port = parse_host_port(location) if protocol in ("tcp", "tls") else (None, None)
    except ValueError as err:
        raise InputError(f"--scheduler {scheduler!r}: not a scheduler address ({err}); expected e.g. "
                         "tcp://host:8786") from None
    if host is None:
        return
    try:
        socket.create_connection((host, port), timeout=timeout).close()
    except OSError as err:
        reason = err.strerror or str(err) or type(err).__name__
        raise InputError(f"--scheduler {scheduler!r}: cannot connect to {host}:{port} ({reason}); is the "
                         "scheduler running and the address right?") from None




__all__ = ["run_one", "cases_of", "select_case", "scenario_trains", "run_case", "run_sweep", "SweepSummary",
           "CONNECT_TIMEOUT"]
