"""Cases of a sweep and their execution: trains x speeds x irregularity samples, run on a local
process pool (started once for the whole sweep; each worker loads the scenario once), on a Dask
cluster or here, or, for moving forces on our own linear bridge, all at once by the modal
moving-force kernel. Each finished case is kept durably in the manifest ``sweep.json`` (its state,
its peaks and where and when they occur) so that a killed sweep loses no finished case and a
re-run resumes; results files (histories) are written only where asked (``histories``). One
sweep per directory at a time (a lock). At the end the sweep dataset ``sweep.nc`` and the
envelope ``envelope.nc`` are written, both from the manifest alone, so that a resumed sweep gives
the same files as an uninterrupted one.
"""

from __future__ import annotations

import hashlib
import math
import os
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

from trainbridge.errors import InputError
from trainbridge.sweep.manifest import open_manifest, write_manifest, journal_case

#: What a sweep writes as results files (histories): the governing case of each check, every
#: case (the behaviour before the sweep dataset) or none; speeds listed in ``history_speeds``
#: are written in every mode.
HISTORIES = ("governing", "all", "none")

#: Solvers of a moving-force sweep on our own linear bridge: the modal kernel (all cases in one
#: call) or the time-stepping FE path, case by case.
SOLVERS = ("auto", "modal", "fe")


# ---------------------------------------------------------------------------------------- cases
def run_one(scenario, case, progress=None, threads: int | None = None):
    """Run one :class:`trainbridge.scenario.Case` of ``scenario``; the memory guard was applied by
    the caller (``trainbridge run``, :func:`run_sweep`), once for all its cases."""
    seed = getattr(case, "seed", None)
    if seed is None:
        return scenario.run(case.speed, progress=progress, train=case.train, threads=threads, allow_large=True)
    return scenario.run(case.speed, progress=progress, train=case.train, threads=threads, seed=seed,
                        allow_large=True)


def scenario_trains(scenario) -> list[str] | None:
    """Names of the trains of a multi-train scenario, or None for one train."""
    names = [n for n in scenario.train_names if n is not None]
    return names if len(names) > 1 else None


def scenario_seeds(scenario) -> list:
    """The seeds of the scenario's irregularity samples ([None]: one deterministic sample)."""
    return list(getattr(scenario, "seeds", None) or [None])


def cases_of(scenario, speeds=None, trains=None, samples=None):
    """The cases trains x speeds x samples of ``scenario`` (its speeds, trains and seeds by
    default). ``trains``: names among the scenario's; ``samples``: a number N (the first N seeds)
    or a list of seeds among the scenario's."""
    speeds = list(scenario.speeds if speeds is None else speeds)
    if not speeds:
        raise InputError(f"{scenario.path}: analysis: no speeds given; expected a speed or a speed list")
    cases = scenario.cases_at(speeds)
    if trains is not None:
        known = scenario_trains(scenario) or [n for n in scenario.train_names if n is not None]
        trains = [trains] if isinstance(trains, str) else list(trains)
        unknown = [t for t in trains if t not in known]
        if unknown or not trains:
            raise InputError(f"trains {unknown or trains!r}: expected names among the scenario's trains {known}")
        if scenario_trains(scenario) is not None:
            cases = [c for c in cases if c.train in trains]
    if samples is not None:
        seeds = scenario_seeds(scenario)
        if isinstance(samples, bool):
            raise InputError(f"samples {samples!r}: expected a number of samples or a list of seeds")
        if isinstance(samples, int):
            if not (1 <= samples <= len(seeds)):
                raise InputError(f"samples {samples}: expected 1 to {len(seeds)} (the scenario's irregularity samples)")
            chosen = seeds[:samples]
        else:
            chosen = list(samples)
            unknown = [s for s in chosen if s not in seeds]
            if unknown or not chosen:
                raise InputError(f"samples {unknown or chosen!r}: expected seeds among the scenario's {seeds}")
        cases = [c for c in cases if getattr(c, "seed", None) in chosen]
    return cases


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
        from trainbridge._speed import RANGE_TEXT, kmh_to_ms, speed_in_range_kmh

        if not speed_in_range_kmh(speed_kmh):  # the schema's range
            raise InputError(f"--speed {speed_kmh!r}: expected a speed in {RANGE_TEXT}")
        return _one_case(scenario, kmh_to_ms(speed_kmh), train)
    speeds = list(scenario.speeds)
    if len(speeds) != 1:
        listed = ", ".join(f"{v * 3.6:g}" for v in speeds[:6]) + (" ..." if len(speeds) > 6 else "")
        raise InputError(f"{scenario.path}: analysis: the scenario lists {len(speeds)} speeds ({listed} km/h); "
                         "choose one with --speed KMH or run them all with `trainbridge sweep`")
    return _one_case(scenario, float(speeds[0]), train)


def _one_case(scenario, speed: float, train: str | None, seed=None):
    cases = [c for c in scenario.cases_at([speed]) if c.train == train]
    return next((c for c in cases if getattr(c, "seed", None) == seed), cases[0])


# ------------------------------------------------------------------------------------ the worker
_SCENARIOS: dict[str, object] = {}  # (text's and input files' hashes, path) -> Scenario

#: Scenarios a worker keeps (a long-lived Dask worker serves sweeps of several scenario contents).
KEPT_SCENARIOS = 2


def _text_digest(scenario) -> str:
    return hashlib.sha256(scenario.text.encode()).hexdigest()


def _worker_scenario(scenario_path: str, digest: str | None, text: str | None = None, inputs: dict | None = None):
    """The scenario of this worker, cached by content, never by path: built from ``text`` (the
    exact text the sweep hashed; relative files resolved against ``scenario_path``'s directory)
    with the files it reads verified against ``inputs`` (key -> SHA-256) before use, on every case
    (a file changed since the sweep started is an error naming it). Without ``text`` (a caller of
    the library's own), the file is read now and its text must be the one of ``digest``."""
    import json

    from trainbridge.scenario import load_scenario_text

    if text is None:
        from trainbridge.scenario.errors import read_toml

        text, _ = read_toml(Path(scenario_path), "scenario file")
    if digest is not None and hashlib.sha256(text.encode()).hexdigest() != digest:
        raise InputError(f"{scenario_path}: the scenario file changed after the sweep started; its cases would "
                         "mix two scenarios (run the sweep again)")
    # the content, and the path its relative files are resolved against (and errors name)
    key = json.dumps([hashlib.sha256(text.encode()).hexdigest(), inputs, str(scenario_path)], sort_keys=True)
    scenario = _SCENARIOS.pop(key, None)
    if scenario is None:
        scenario = load_scenario_text(text, scenario_path, inputs)
    elif inputs is not None:
        scenario.verify_inputs(inputs)  # a few stat calls unless a file changed
    _SCENARIOS[key] = scenario  # the most recent last
    while len(_SCENARIOS) > KEPT_SCENARIOS:
        _SCENARIOS.pop(next(iter(_SCENARIOS)))
    return scenario


def _source_hashes(scenario, inputs: dict | None) -> dict:
    """What a case records of the scenario it was computed from: ``content_sha256`` (as the
    manifest's) and ``input_sha256`` (of the input files' hashes, :func:`inputs_digest`)."""
    from trainbridge.sweep.manifest import content_hash, inputs_digest

    content = getattr(scenario, "_sweep_content_sha256", None)
    if content is None:
        content = scenario._sweep_content_sha256 = content_hash(scenario)
    return {"content_sha256": content,
            "input_sha256": inputs_digest(inputs if inputs is not None else scenario.input_sha256())}


def run_case(scenario_path: str, speed: float, train: str | None, output: str | None, threads: int | None = None,
             *, seed=None, reference: str | None = None, digest: str | None = None, text: str | None = None,
             inputs: dict | None = None) -> dict:
    """Run one case in a worker; never raises (the error is returned).

    Returns the case's manifest entry: ``status``, ``peaks`` (finite index values) and ``where``
    (name -> [x, time] where known), ``passes``/``converged``/``method`` of the coupling, and
    ``file`` when its results file was written to ``output`` (None: no histories asked for).
    ``reference``: also write there the case's reference file (its metadata and one step, for the
    limits and attributes of the sweep dataset). ``text`` and ``inputs``: the scenario's text and
    its files' hashes as the sweep recorded them (see :func:`_worker_scenario`); the entry records
    ``content_sha256`` and ``input_sha256`` of what the case was computed from.
    """
    t0 = time.perf_counter()
    try:
        scenario = _worker_scenario(scenario_path, digest, text, inputs)
        case = _one_case(scenario, speed, train, seed)
        result = run_one(scenario, case, threads=threads)
        info = {"status": "done", "seconds": 0.0}
        if output is not None:
            _save(result, output, getattr(getattr(scenario, "output", None), "save_options", None))
            info["file"] = Path(output).name
        if reference is not None:
            write_reference(result, reference)
        info.update(case_record(result))
        info.update(_source_hashes(scenario, inputs))
        info["seconds"] = time.perf_counter() - t0
        return info
    except Exception as err:  # reported, the sweep goes on
        from trainbridge._exit_codes import EXIT_INTERNAL, classify

        code, message = classify(err)
        info = {"status": "failed", "message": message, "exit_code": code, "seconds": time.perf_counter() - t0}
        from trainbridge.errors import json_context

        context = json_context(err)
        if context:  # what the error is about (key, file, step, time ...), for programs reading the manifest
            info["context"] = context
        if code == EXIT_INTERNAL:
            info["traceback"] = traceback.format_exc()
        from trainbridge._space import is_no_space

        if is_no_space(err):  # the directory's fault, not the case's: the sweep stops (exit 2)
            info["no_space"] = True
        return info


def case_record(result) -> dict:
    """The durable record of a finished case (strict JSON: only finite numbers): ``peaks``,
    ``where`` and the coupling's ``passes``, ``converged`` and ``method``."""
    from trainbridge.sweep.peaks import case_peaks

    record: dict = {}
    it = result.iteration
    if it is not None:
        record.update(passes=int(it.passes), converged=bool(it.converged), method=str(it.method))
    method = (result.metadata or {}).get("method")
    if method and "method" not in record:
        record["method"] = str(method)
    located = case_peaks(result)
    record["peaks"] = {k: v for k, (v, _, _) in located.items() if math.isfinite(v)}
    record["where"] = {k: [x if math.isfinite(x) else None, t if math.isfinite(t) else None]
                       for k, (v, x, t) in located.items()
                       if math.isfinite(v) and (math.isfinite(x) or math.isfinite(t))}
    return record


def _save(result, path, options: dict | None = None) -> None:
    """The results file as ``[output]`` asks (``compress``, ``channels``, ``precision``; default
    uncompressed, every channel: the cost of a memory copy)."""
    result.save(path, **(options or {"compress": False}))


#: Time steps kept in a reference file (its metadata, static loads and vehicle layout are what is read).
REFERENCE_STEPS = 2


def write_reference(result, path) -> Path:
    """Write ``result`` cut to its first :data:`REFERENCE_STEPS` time steps (the metadata, the
    record nodes, the static wheel loads and the vehicles' DOF labels are what the sweep dataset
    reads of it: the limits and the attributes of the envelope)."""
    from dataclasses import replace

    import numpy as np

    def cut(a):
        return None if a is None else np.ascontiguousarray(np.asarray(a)[:REFERENCE_STEPS])

    vehicles = [replace(v, u=cut(v.u), v=cut(v.v), a=cut(v.a), floor_accelerations=cut(v.floor_accelerations))
                for v in result.vehicles]
    short = replace(result, time=cut(result.time), wheelset_position=cut(result.wheelset_position),
                    forces=cut(result.forces), deck_motion=cut(result.deck_motion),
                    rail_excitation=cut(result.rail_excitation), node_displacement=cut(result.node_displacement),
                    node_acceleration=cut(result.node_acceleration),
                    static_node_displacement=cut(result.static_node_displacement), vehicles=vehicles)
    effects = getattr(result, "load_effects", None)
    if effects is not None:  # kept (cut), so that the load-effect checks apply to the reference too
        short.load_effects = replace(effects, values=cut(effects.values), static_values=cut(effects.static_values))
    path = Path(path)
    if not path.exists():  # first writer wins: every case of a train gives the same reference content
        _save(short, path)
    return path


# ----------------------------------------------------------------------------------- the sweep
@dataclass
class SweepSummary:
    """What :func:`run_sweep` did: cases ``done`` (of the cases asked for), ``computed`` now,
    ``skipped`` (finished before), ``failed`` (label -> message), ``recomputed`` (labels of
    cases finished before from another content of the scenario or its files, computed again), the files written
    (``dataset_path`` ``sweep.nc``, ``envelope_path`` ``envelope.nc``, ``history_files``), the ``solver`` used
    ("fe" or "modal"), the ``dataset`` and ``envelope`` themselves and the ``report`` of the check
    of the envelope (None when no case finished)."""

    directory: Path
    done: int = 0
    computed: int = 0
    skipped: int = 0
    failed: dict[str, str] = field(default_factory=dict)
    recomputed: list[str] = field(default_factory=list)
    envelope_path: Path | None = None
    dataset_path: Path | None = None
    summary_path: Path | None = None
    history_files: list[Path] = field(default_factory=list)
    solver: str = "fe"
    dataset: object = None
    envelope: object = None
    report: object = None
    seconds: float = 0.0


def run_sweep(scenario, directory, speeds=None, workers: int | None = None, scheduler: str | None = None,
              quiet: bool = True, retry_failed: bool = False, *, trains=None, samples=None,
              histories: str | None = None, history_speeds=None, solver: str | None = None,
              characteristic: str | None = None, security=None, allow_large: bool = False) -> SweepSummary:
    """Run the cases trains x speeds x samples of ``scenario`` (a :class:`trainbridge.scenario.Scenario`
    or the path of a scenario file) into ``directory``, resumably.

    ``speeds`` [m/s] (default the scenario's), ``trains`` (names; default all), ``samples`` (a
    number N of the scenario's irregularity samples, or a list of seeds; default all).
    ``workers``: local processes (default the number of cores; 1 runs here); ``scheduler``: the
    address of a Dask scheduler instead. ``histories``: "governing" (default; the governing case of
    each check gets its results file), "all" or "none"; ``history_speeds`` [m/s]: speeds whose
    cases get their results files in every mode. ``solver``: "auto" (default; the modal kernel for
    moving forces on our own linear bridge when the package has it), "modal" or "fe".
    ``characteristic``: the rule of the characteristic value over samples (see
    :mod:`trainbridge.sweep.statistics`). ``security``: a ``distributed.security.Security`` for a
    ``tls://`` scheduler (:func:`tls_security`; None: Dask's configuration). Cases whose memory
    estimate exceeds the limit are refused before anything runs
    (:meth:`~trainbridge.scenario.Scenario.check_memory`) unless ``allow_large``. The scheduler is
    reached before anything is created in ``directory``. Every case is computed from the
    scenario's text as loaded and the hashes of the files it reads, as the manifest records them.
    Returns a :class:`SweepSummary`.
    """
    from trainbridge.sweep import statistics

    if isinstance(scenario, (str, os.PathLike)):
        from trainbridge.scenario import load_scenario

        scenario = load_scenario(scenario)
    t0 = time.perf_counter()
    directory = Path(directory).resolve()  # workers (Dask) resolve relative paths against their own directory
    output = getattr(scenario, "output", None)
    histories = histories if histories is not None else getattr(output, "histories", None) or "governing"
    if histories not in HISTORIES:
        raise InputError(f"histories {histories!r}: expected one of {', '.join(HISTORIES)}")
    if history_speeds is None:  # [output] history_speeds_kmh, resolved to m/s by the scenario
        history_speeds = list(getattr(output, "history_speeds", None) or ())
    solver = solver if solver is not None else (getattr(getattr(scenario.spec, "analysis", None),
                                                        "moving_force_solver", None) or "auto")
    if solver not in SOLVERS:
        raise InputError(f"solver {solver!r}: expected one of {', '.join(SOLVERS)}")
    statistics.parse_rule(characteristic)
    if workers is not None and (isinstance(workers, bool) or int(workers) < 1):
        raise InputError(f"workers: expected a positive number of processes, got {workers!r}")
    cases = cases_of(scenario, speeds, trains, samples)
    if not allow_large and cases and hasattr(scenario, "check_memory"):  # refused before anything is allocated
        names = sorted({c.train for c in cases if c.train is not None}) or None
        scenario.check_memory(sorted({c.speed for c in cases}), names)
    client = None
    if security is not None and scheduler is None:
        raise InputError("--tls-ca-file/--tls-cert/--tls-key: given without --scheduler (TLS is for a Dask scheduler)")
    if scheduler is not None and isinstance(scheduler, str):  # checked and connected before anything is made
        client = connect_scheduler(scheduler, security)
    try:
        directory.mkdir(parents=True, exist_ok=True)
        with _SweepLock(directory):
            summary = _run_locked(scenario, directory, cases, workers, client if client is not None else scheduler,
                                  quiet, retry_failed, histories, [float(v) for v in history_speeds], solver,
                                  characteristic)
    finally:
        if client is not None:
            client.close()
    summary.seconds = time.perf_counter() - t0
    return summary


class _SweepLock:
    """One sweep per directory at a time (an advisory lock held for the whole sweep), so that the
    temporary files left by a killed sweep can be removed safely."""

    def __init__(self, directory: Path):
        self.path = directory / LOCK
        self.handle = None

    def __enter__(self):
        import fcntl

        self.handle = _open_lock(self.path)
        try:
            fcntl.flock(self.handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self.handle.close()
            raise InputError(f"{self.path.parent}: another sweep is running in this directory") from None
        # the owner's pid, which a worker reads before it renames a file into the directory
        self.handle.truncate(0)
        self.handle.write(f"{os.getpid()}\n".encode())
        self.handle.flush()
        remove_stale_files(self.path.parent)
        return self

    def __exit__(self, *exc):
        self.handle.close()
        return False


LOCK = ".sweep.lock"


def _open_lock(path: Path):
    """The lock file ``path`` opened for writing without following a link: created exclusively
    (``O_CREAT | O_EXCL | O_NOFOLLOW``, mode 0600) or, when it exists, opened with
    ``O_NOFOLLOW`` and no truncation; a symbolic link, a hard link to another file or anything
    but a regular file there is refused (InputError naming it), its target untouched."""
    import errno
    import stat

    base = os.O_RDWR | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0)
    try:
        fd = os.open(path, base | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:
        try:
            fd = os.open(path, base)
        except OSError as err:
            if err.errno == errno.ELOOP or path.is_symlink():
                target = os.readlink(path) if path.is_symlink() else "?"
                raise InputError(f"{path}: the sweep lock is a symbolic link (to {target!r}); refused, nothing "
                                 "written through it: remove the link") from None
            raise InputError(f"{path}: the sweep lock cannot be opened ({err.strerror or err})") from None
    info = os.fstat(fd)
    problem = (None if stat.S_ISREG(info.st_mode) else "is not a regular file") or \
        (f"has {info.st_nlink} hard links (another file's name)" if info.st_nlink != 1 else None)
    if problem:
        os.close(fd)
        raise InputError(f"{path}: the sweep lock {problem}; refused, left as it is: remove it")
    os.set_blocking(fd, True)
    return os.fdopen(fd, "r+b", buffering=0)


#: Temporary files of writers in a sweep directory, with the writer's pid: a results or dataset
#: file being written (``.<name>.<pid>.<hex>.partial``, trainbridge.results) and the manifest's
#: (``.sweep.json.<pid>[.<random>].tmp``).
TEMPORARY_PATTERNS = (r"\..+\.(\d+)\.[0-9a-f]+\.partial", r"\.sweep\.json\.(\d+)(?:\.[^./]+)?\.tmp")

#: A temporary file untouched this long is stale even when a process of its pid runs (pid reuse).
STALE_SECONDS = 3600.0


def _process_alive(pid: int) -> bool:
    if pid == os.getpid():
        return False  # ours from before: this process writes nothing while it cleans up
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    except OSError:
        return False
    return True


def remove_stale_files(directory: Path) -> list[Path]:
    """Remove the temporary files (:data:`TEMPORARY_PATTERNS`) of ``directory`` whose writer is
    gone (no process of that pid here, or untouched for :data:`STALE_SECONDS`); never a result.
    Called with the sweep's lock held. Returns the files removed."""
    import re

    patterns = [re.compile(p) for p in TEMPORARY_PATTERNS]
    removed = []
    now = time.time()
    for path in directory.glob(".*"):
        match = next((m for m in (p.fullmatch(path.name) for p in patterns) if m), None)
        if match is None:
            continue
        try:
            info = path.lstat()
        except OSError:
            continue
        if _process_alive(int(match.group(1))) and now - info.st_mtime < STALE_SECONDS:
            continue
        try:
            path.unlink()
            removed.append(path)
        except FileNotFoundError:
            pass
    return removed


def _same_speed(a: float, b: float) -> bool:
    return f"{a * 3.6:07.2f}" == f"{b * 3.6:07.2f}"  # the resolution of the case file names


def _run_locked(scenario, directory, cases, workers, scheduler, quiet, retry_failed, histories, history_speeds,
                solver, rule) -> SweepSummary:
    from trainbridge.sweep.progress import CaseProgress
    from trainbridge.sweep.dataset import reference_path
    from trainbridge.sweep.envelope import write_sweep_files

    manifest = open_manifest(directory, scenario)
    order = manifest.setdefault("trains", [])
    for name in scenario.train_names:  # the trains' order of the dataset (that of the scenario)
        if name not in order:
            order.append(name)
    suffix = ".npz" if getattr(getattr(scenario, "output", None), "format", "netcdf") == "npz" else ".nc"
    summary = SweepSummary(directory)
    todo = []
    from trainbridge.sweep.manifest import MANIFEST, inputs_digest

    inputs = {key: value["sha256"] for key, value in manifest["input_files"].items()}
    source = {"content_sha256": manifest["content_sha256"], "input_sha256": inputs_digest(inputs)}
    for case in cases:
        entry = manifest["cases"].get(case.file_stem)
        path = directory / (case.file_stem + suffix)
        if entry is not None and entry.get("status") == "done" and any(
                entry.get(k, v) != v for k, v in source.items()):  # computed from another content: again
            summary.recomputed.append(case.label)
            if entry.get("file"):
                (directory / entry["file"]).unlink(missing_ok=True)
            manifest["cases"].pop(case.file_stem)
            todo.append(case)
            continue
        if path.exists() and (entry is None or entry.get("status") != "done") and not _file_content_is(
                path, source["content_sha256"]):  # a file of another content (or unreadable): again
            summary.recomputed.append(case.label)
            path.unlink(missing_ok=True)
            manifest["cases"].pop(case.file_stem, None)
            todo.append(case)
            continue
        if path.exists() and (entry is None or entry.get("status") != "done"):
            # a file from before the manifest entry (a sweep killed between the two): done
            summary.skipped += 1
            manifest["cases"][case.file_stem] = {"status": "done", "file": path.name, "label": case.label,
                                                 "speed": case.speed, "train": case.train,
                                                 "seed": getattr(case, "seed", None)}
            continue
        if entry is not None and entry.get("status") == "done":
            summary.skipped += 1
            continue
        if entry is not None and entry.get("status") == "failed" and not retry_failed and not _pool_loss(entry):
            summary.failed[case.label] = (entry.get("message", "failed before")
                                          + " (from an earlier run; --retry-failed)")
            continue
        todo.append(case)
    if summary.recomputed:
        import warnings

        from trainbridge.errors import TrainbridgeWarning

        warnings.warn(f"{directory}: {len(summary.recomputed)} finished case(s) were computed from another content "
                      f"of the scenario or of its files than {MANIFEST} records ({', '.join(summary.recomputed[:4])}"
                      f"{' ...' if len(summary.recomputed) > 4 else ''}); not used, computed again",
                      TrainbridgeWarning, stacklevel=3)
    write_manifest(directory, manifest)

    def wants_history(case) -> bool:
        return histories == "all" or any(_same_speed(case.speed, v) for v in history_speeds)

    modal = _use_kernel(scenario, solver)
    summary.solver = "modal" if modal else "fe"
    digest = _text_digest(scenario)
    # what every worker computes from: the text hashed here and the hashes of the files it reads
    digest = dict(digest=digest, text=scenario.text, inputs=inputs)
    bar = CaseProgress(len(cases), initial=len(cases) - len(todo), quiet=quiet)
    runner = _Runner(scenario, workers, scheduler, len(todo), directory=directory)
    try:
        def record(case, info):
            info.update(label=case.label, speed=case.speed, train=case.train, seed=getattr(case, "seed", None))
            manifest["cases"][case.file_stem] = info
            if info["status"] == "done":
                summary.computed += 1
                if info.get("file"):
                    summary.history_files.append(directory / info["file"])
            else:
                summary.failed[case.label] = info["message"]
            bar.done(case.label, info["status"] == "done")

        if modal and todo:
            if hasattr(scenario, "verify_inputs"):  # the files this process built from are the manifest's
                scenario.verify_inputs(inputs)
            for case, info in _run_kernel(scenario, todo, threads=1 if scheduler else runner.workers):
                info.update(source)
                record(case, info)
            write_manifest(directory, manifest)  # all at once: one manifest, no journal
            for case in todo:
                path = reference_path(directory, case.train)
                if not path.exists():
                    write_reference(moving_force_reference(scenario, case), path)
            todo_fe = [c for c in todo if wants_history(c)]  # histories of the kernel's cases: the FE path
        else:
            todo_fe = []
            items = []
            wanted_reference = {c.train for c in todo if not reference_path(directory, c.train).exists()}
            for case in todo:
                reference = None
                if case.train in wanted_reference:
                    reference = str(reference_path(directory, case.train))
                    wanted_reference.discard(case.train)
                out = str(directory / (case.file_stem + suffix)) if wants_history(case) else None
                items.append((case, dict(output=out, seed=getattr(case, "seed", None), reference=reference,
                                         **digest)))
            for case, info in runner.run(items):
                record(case, info)
                journal_case(directory, case.file_stem, info)
        # results files of the kernel's cases asked for, and the governing case of each check
        extra = [(c, directory / (c.file_stem + suffix)) for c in todo_fe]
        if histories == "governing":
            extra += [(c, directory / (c.file_stem + suffix)) for c in _governing_cases(scenario, manifest, cases)]
        _write_histories(scenario, directory, manifest, runner, extra, digest, summary)
        _ensure_references(scenario, directory, manifest, runner, cases, digest)
    finally:
        runner.close()
        bar.close()
        write_manifest(directory, manifest)
    summary.done = sum(1 for c in cases if manifest["cases"].get(c.file_stem, {}).get("status") == "done")
    # over every finished case of the directory (earlier runs' other --speeds too), as check_sweep
    written = write_sweep_files(directory, manifest, None, rule=rule, attrs={"solver": summary.solver})
    if written is not None:
        summary.dataset_path, summary.envelope_path, summary.dataset, summary.envelope = written
        from trainbridge.sweep.summary import SUMMARY_CSV, write_summary_csv

        summary.summary_path = write_summary_csv(summary.envelope, directory / SUMMARY_CSV)
        try:
            from trainbridge.sweep.check import check_envelope

            summary.report = check_envelope(summary.envelope)
        except InputError:
            summary.report = None
    return summary


def _file_content_is(path: Path, content_sha256: str) -> bool:
    """True when the results file ``path`` was computed from a scenario of content
    ``content_sha256`` (the scenario text it records, hashed as the manifest's)."""
    from types import SimpleNamespace

    from trainbridge.results import Result
    from trainbridge.sweep.manifest import content_hash

    try:
        text = Result.load(path).metadata.get("scenario")
        return isinstance(text, str) and content_hash(SimpleNamespace(text=text)) == content_sha256
    except (InputError, ValueError, OSError):  # unreadable: not a finished case
        return False


def _write_histories(scenario, directory, manifest, runner, wanted, digest, summary) -> None:
    """Run again (the same case gives the same numbers) the finished cases in ``wanted`` that have
    no results file yet, writing it; the manifest entry keeps its peaks and gains ``file``."""
    items, seen = [], set()
    for case, path in wanted:
        entry = manifest["cases"].get(case.file_stem, {})
        if entry.get("status") != "done" or case.file_stem in seen:
            continue
        seen.add(case.file_stem)
        if entry.get("file") and (directory / entry["file"]).is_file():
            continue
        items.append((case, dict(output=str(path), seed=getattr(case, "seed", None), reference=None, **digest)))
    for case, info in runner.run(items):
        entry = manifest["cases"][case.file_stem]
        if info.get("status") == "done" and info.get("file"):
            entry["file"] = info["file"]
            summary.history_files.append(directory / info["file"])
            journal_case(directory, case.file_stem, entry)


def _ensure_references(scenario, directory, manifest, runner, cases, digest) -> None:
    """A reference file for every train with a finished case: from one of its results files, or by
    running one of its cases again."""
    from trainbridge.results import Result
    from trainbridge.sweep.dataset import reference_path

    items = []
    for train in {e.get("train") for e in manifest["cases"].values() if e.get("status") == "done"}:
        path = reference_path(directory, train)
        if path.exists():
            continue
        entries = sorted((stem, e) for stem, e in manifest["cases"].items()
                         if e.get("train") == train and e.get("status") == "done")
        with_file = [(s, e) for s, e in entries if e.get("file") and (directory / e["file"]).is_file()]
        if with_file:
            write_reference(Result.load(directory / with_file[0][1]["file"]), path)
            continue
        stem, entry = entries[0]
        case = next((c for c in cases if c.file_stem == stem), None)
        if case is None:
            case = _one_case(scenario, float(entry["speed"]), train, entry.get("seed"))
        items.append((case, dict(output=None, seed=getattr(case, "seed", None), reference=str(path), **digest)))
    for _case, _info in runner.run(items):
        pass


def _governing_cases(scenario, manifest, cases) -> list:
    """The finished cases that govern an index (its largest value over the sweep's cases, at the
    speeds up to 1.2 x the line speed when the scenario gives one, EN 1991-2 6.4.6.2(1)); an index
    that no case gives, or that is 0 in every case (e.g. the twist of a centred load), has none."""
    import numpy as np

    from trainbridge.indices import PEAKS

    checks = scenario.checks_info() if hasattr(scenario, "checks_info") else {}
    line_speed = checks.get("line_speed")
    top = 1.2 * float(line_speed) * (1 + 1e-9) if line_speed else math.inf
    entries = [(c, manifest["cases"].get(c.file_stem, {})) for c in cases]
    entries = [(c, e) for c, e in entries if e.get("status") == "done" and e.get("peaks") and c.speed <= top]
    chosen, stems = [], set()
    for name in PEAKS:
        values = np.array([float(e["peaks"].get(name, math.nan)) for _, e in entries])
        if not np.isfinite(values).any() or np.nanmax(values) == 0.0:  # no case gives it: nothing to show
            continue
        case = entries[int(np.nanargmax(values))][0]
        if case.file_stem not in stems:
            stems.add(case.file_stem)
            chosen.append(case)
    return chosen


# -------------------------------------------------------------------------------- execution
class _Runner:
    """Runs items (case, run_case keywords) and yields (case, info) as they finish: here (one
    worker), on a local process pool or on Dask, the pool or client made on first use and kept
    for the whole sweep (the workers start once and load the scenario once)."""

    def __init__(self, scenario, workers, scheduler, n_cases: int, directory: Path | None = None):
        self.path = str(Path(scenario.path).resolve())
        self.scheduler = scheduler
        self.directory = directory
        cores = os.cpu_count() or 1
        self.workers = max(1, min(workers or cores, max(1, n_cases)))
        self.share = max(1, cores // self.workers)
        self.pool = None
        self.client = None

    def run(self, items):
        """(case, info) of each item as it finishes; a case that ran out of disk space stops the
        sweep (NoSpaceError: every later case would too; the finished ones are kept)."""
        from trainbridge.errors import NoSpaceError

        for case, info in self._run(items):
            if info.get("no_space"):
                raise NoSpaceError(info.get("message") or "no space left", directory=str(self.directory))
            yield case, info

    def _run(self, items):
        if not items:
            return
        if self.scheduler:
            yield from self._dask(items)
        elif self.workers == 1:
            for case, kw in items:
                yield case, run_case(self.path, case.speed, case.train, kw.pop("output"), **kw)
        else:
            yield from self._pool(items)

    def _start_pool(self):
        import concurrent.futures as cf
        import multiprocessing

        context = multiprocessing.get_context("spawn")
        self.started = context.SimpleQueue()  # (pid, case) as each case starts: whose worker died
        lock = None if self.directory is None else str(self.directory / LOCK)
        # Spawned workers inherit the environment: one OpenMP/CHOLMOD thread share per worker,
        # set before they import the core (it reads the variables when it is loaded).
        saved = {k: os.environ.get(k) for k in ("OMP_THREAD_LIMIT", "OMP_NUM_THREADS")}
        os.environ["OMP_THREAD_LIMIT"] = os.environ["OMP_NUM_THREADS"] = str(self.share)
        try:
            self.pool = cf.ProcessPoolExecutor(max_workers=self.workers, mp_context=context,
                                               initializer=_worker_init, initargs=(os.getpid(), lock, self.started))
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v

    def _pool(self, items):
        """Run ``items`` on the local pool. A worker process that dies (killed, out of memory, a
        crash) breaks the pool: it is made again and every unfinished case submitted again; only a
        case whose own worker died :data:`WORKER_LOSSES` times is reported failed."""
        import concurrent.futures as cf

        pending = [(case, dict(kw)) for case, kw in items]
        losses: dict[str, int] = {}
        fruitless = 0  # pool losses in a row that finished nothing and lost no case's worker
        while pending:
            if self.pool is None:
                self._start_pool()
            futures, running, finished, lost = {}, {}, set(), []
            try:
                for case, kw in pending:
                    args = dict(kw)
                    fut = self.pool.submit(_pool_case, case.file_stem, self.path, case.speed, case.train,
                                           args.pop("output"), self.share, **args)
                    futures[fut] = (case, kw)
                for fut in cf.as_completed(futures):
                    case, kw = futures[fut]
                    _drain(self.started, running)
                    try:
                        info = fut.result()
                    except cf.process.BrokenProcessPool:
                        lost.append((case, kw))
                        continue
                    except Exception as err:  # noqa: BLE001 - e.g. an argument that does not pickle
                        info = {"status": "failed", "message": f"worker process lost: {type(err).__name__}: {err}",
                                "exit_code": 3}
                    finished.add(case.file_stem)
                    yield case, info
            except BaseException:
                self.pool.shutdown(wait=False, cancel_futures=True)
                self.pool = None
                raise
            pending = []
            if not lost:
                continue
            culprits = self._lost_pool(running, finished)
            fruitless = 0 if finished or culprits else fruitless + 1
            for case, kw in lost:
                if case.file_stem in culprits:
                    losses[case.file_stem] = losses.get(case.file_stem, 0) + 1
                if losses.get(case.file_stem, 0) >= WORKER_LOSSES:
                    yield case, {"status": "failed", "exit_code": 3,
                                 "message": f"worker process lost while running this case ({losses[case.file_stem]} "
                                            "times; killed, out of memory or a crash)"}
                elif fruitless >= WORKER_LOSSES + 1:  # workers die before any case runs: no use going on
                    yield case, {"status": "failed", "exit_code": 3,
                                 "message": "worker processes lost before running any case, "
                                            f"{fruitless} times in a row"}
                else:
                    pending.append((case, kw))

    def _lost_pool(self, running: dict, finished: set) -> set:
        """After the pool broke: shut it down and return the cases whose own worker died (the
        others were only terminated with it); temporary files of the dead workers removed."""
        import signal

        processes = dict(getattr(self.pool, "_processes", None) or {})
        self.pool.shutdown(wait=True, cancel_futures=True)
        self.pool = None
        _drain(self.started, running)
        dead = {pid for pid, p in processes.items() if p.exitcode not in (None, -signal.SIGTERM)}
        culprits = {stem for pid, stem in running.items() if pid in dead and stem not in finished}
        if not processes:  # no record of the processes: every unfinished case that had started
            culprits = {stem for stem in running.values() if stem not in finished}
        if self.directory is not None:
            remove_stale_files(self.directory)
        return culprits

    def _dask(self, items):
        try:
            from distributed import Client, as_completed
        except ImportError:
            raise InputError("--scheduler: Dask distributed is not installed; "
                             "pip install 'trainbridge[dask]'") from None
        if self.client is None:  # a Client (connected by run_sweep), or an address
            self.client = self.scheduler if not isinstance(self.scheduler, str) else _connect(Client, self.scheduler)
        futures = {}
        for case, kw in items:
            fut = self.client.submit(run_case, self.path, case.speed, case.train, kw.pop("output"), 1, pure=False,
                                     key=f"trainbridge-{case.file_stem}-{os.getpid()}-{time.time_ns()}", **kw)
            futures[fut] = case
        for fut in as_completed(list(futures), loop=self.client.loop):  # not the default client
            case = futures[fut]
            try:
                info = fut.result()
            except Exception as err:
                info = {"status": "failed", "message": f"dask worker lost: {type(err).__name__}: {err}",
                        "exit_code": 3}
            yield case, info

    def close(self):
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)  # a sweep that stops runs nothing more
            self.pool = None
        if self.client is not None:
            if self.client is not self.scheduler:  # a client given to the runner is its giver's to close
                self.client.close()
            self.client = None


#: Times a case's own worker process may die before the case is reported failed (a worker lost
#: once is the machine's trouble, e.g. killed or out of memory, and the case runs again).
WORKER_LOSSES = 2

#: Seconds between two looks of a worker at its parent (the portable fallback of PR_SET_PDEATHSIG).
PARENT_POLL_SECONDS = 0.5

_STARTED = []  # in a pool worker: the queue of the cases it starts


def _pool_loss(entry: dict) -> bool:
    """True for the failure an earlier version recorded for every case of a broken local pool
    (BrokenProcessPool: the machine's trouble, not the case's): a re-run computes the case."""
    return str(entry.get("message", "")).startswith("worker process lost: BrokenProcessPool")


def _worker_init(parent: int, lock: str | None, started) -> None:
    """Initializer of a local-pool worker: it ends when the sweep's process does (Linux
    ``prctl(PR_SET_PDEATHSIG, SIGKILL)``; elsewhere, and for the moment before, a thread that
    watches the parent's pid), and renames a file into the sweep directory only while that
    process holds the directory's lock (:data:`trainbridge._files.WRITE_GUARD`)."""
    import sys
    import threading

    if sys.platform.startswith("linux"):
        try:
            import ctypes
            import signal

            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)  # 1 = PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:  # the parent ended before the signal was asked for
        os._exit(1)

    def watch():
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_SECONDS)
        os._exit(1)

    threading.Thread(target=watch, name="trainbridge-parent-watch", daemon=True).start()
    _STARTED[:] = [started]
    if lock is not None:
        from trainbridge import _files

        _files.WRITE_GUARD = lambda path: _check_owner(parent, lock, path)


def _check_owner(parent: int, lock: str, path) -> None:
    """InputError unless the sweep process ``parent`` is alive, this worker's parent, and the
    owner the lock file ``lock`` names."""
    owner = None
    try:
        fd = os.open(lock, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0))
        try:
            owner = int(os.read(fd, 32).split()[0])
        finally:
            os.close(fd)
    except (OSError, ValueError, IndexError):
        pass
    if os.getppid() != parent or owner != parent:
        raise InputError(f"{path}: not written: the sweep that started this worker (pid {parent}) no longer holds "
                         f"the lock {lock}")


def _pool_case(stem: str, *args, **kwargs) -> dict:
    """:func:`run_case` in a pool worker, telling the sweep first which case it starts."""
    if _STARTED:
        _STARTED[0].put((os.getpid(), stem))
    return run_case(*args, **kwargs)


def _drain(queue, running: dict) -> None:
    """Read the (pid, case) messages of ``queue`` into ``running`` (pid -> its latest case)."""
    while queue is not None and not queue.empty():
        pid, stem = queue.get()
        running[pid] = stem


# ------------------------------------------------------------------ the modal moving-force kernel
def kernel_available() -> bool:
    """True when the package has the modal moving-force kernel."""
    import importlib.util

    try:
        return importlib.util.find_spec("trainbridge.moving_force") is not None
    except (ImportError, ValueError):
        return False


def kernel_applies(scenario) -> str | None:
    """None when the modal moving-force kernel can compute the scenario's cases (moving forces on
    our own linear bridge), else why not."""
    if getattr(getattr(scenario, "spec", None), "trains", None):
        return "several trains ([[trains]]) run through the ISI, each case on its own"
    analysis = getattr(getattr(scenario, "spec", None), "analysis", None)
    if getattr(analysis, "acceleration", None):
        # the kernel sums each mode's response to loads at one constant speed; a train that changes
        # speed (and its longitudinal force on the deck) runs through the time-stepping path
        return ("a train that accelerates or brakes ([analysis] acceleration) is computed on the time-stepping "
                "path (the modal kernel runs each case at one constant speed)")
    output = getattr(getattr(scenario, "spec", None), "output", None)
    if getattr(output, "sections", None) or getattr(output, "load_effects", False):
        # section forces need the element end forces of the recorded nodal states (M_e ü_e and the
        # share of the wheel loads on the element are not linear read-outs of the modal displacements)
        return "load effects ([output] sections / load_effects) are computed on the time-stepping path"
    check = getattr(scenario, "moving_force_kernel_applies", None)
    if callable(check):
        answer = check()
        if answer is True or answer is None:
            return None
        return str(answer) if answer else "the scenario is not moving forces on our own linear bridge"
    if not getattr(scenario.spec.train, "moving_forces", False):
        return "the train is not run as moving forces ([train] moving_forces = true)"
    if getattr(scenario, "bridge_kind", None) not in ("girder", "model", "matrices"):
        return "the bridge is not our own FE model"
    return None


def _use_kernel(scenario, solver: str) -> bool:
    if solver == "fe":
        return False
    reason = kernel_applies(scenario)
    if solver == "modal":
        if reason is not None:
            raise InputError(f"{scenario.path}: solver 'modal': {reason}")
        if not kernel_available():
            raise InputError("solver 'modal': this build of trainbridge has no modal moving-force kernel "
                             "(trainbridge.moving_force)")
        return True
    return reason is None and kernel_available()


def _run_kernel(scenario, todo, threads: int = 1):
    """(case, info) of every case in ``todo``, all computed by one call of
    :func:`trainbridge.moving_force.moving_force_sweep` (trains x speeds; the samples of an
    irregularity do not change moving forces, so every seed of a (train, speed) gets its peaks);
    ``threads``: the kernel's threads (the local workers: its cases are independent, the same peaks)."""
    import numpy as np

    from trainbridge import moving_force

    trains = {}
    for case in todo:
        if case.train not in trains:
            trains[case.train] = scenario.build_train(case.train)
    speeds = sorted({case.speed for case in todo})
    a = scenario.spec.analysis
    options = dict(dt=scenario.time_step, approach=a.approach, tail=a.tail)
    deck = getattr(scenario, "_deck", None)
    if callable(deck):
        options["deck"] = deck()
    t0 = time.perf_counter()
    peaks = moving_force.moving_force_sweep(scenario.build_bridge(), {str(k): v for k, v in trains.items()},
                                            np.asarray(speeds, dtype=float), threads=threads, **options)
    seconds = (time.perf_counter() - t0) / max(1, len(todo))
    names = [str(v) for v in peaks.data_vars if not str(v).endswith(("_x", "_time"))]
    table = {name: np.asarray(peaks[name].values, dtype=float) for name in peaks.data_vars}
    row_of = {str(t): k for k, t in enumerate(peaks["train"].values)}
    column_of = {_speed_text(v): k for k, v in enumerate(np.asarray(peaks["speed"].values, dtype=float))}
    for case in todo:
        i, j = row_of[str(case.train)], column_of[_speed_text(case.speed)]
        record = {"status": "done", "method": "modal", "seconds": seconds, "peaks": {}, "where": {},
                  "n_modes": int(peaks.attrs.get("n_modes", 0))}
        for name in names:
            value = float(table[name][i, j])
            if math.isfinite(value):
                record["peaks"][name] = value
                x = float(table[f"{name}_x"][i, j]) if f"{name}_x" in table else math.nan
                t = float(table[f"{name}_time"][i, j]) if f"{name}_time" in table else math.nan
                if math.isfinite(x) or math.isfinite(t):
                    record["where"][name] = [x if math.isfinite(x) else None, t if math.isfinite(t) else None]
        yield case, record


def _speed_text(speed: float) -> str:
    return f"{float(speed) * 3.6:07.2f}"


def moving_force_reference(scenario, case):
    """The reference Result of a moving-force case without running it: its metadata, record
    nodes, static wheel loads (each axle load shared by its two wheels, no lateral force, as the
    moving-force vehicle applies them) and vehicles without DOFs, over two time steps: what the
    sweep dataset reads for the limits and the attributes of the envelope."""
    import numpy as np

    from trainbridge.results import Result, VehicleHistory

    train = scenario.build_train(case.train)
    loads = np.asarray(train.axle_loads, dtype=float)
    n = loads.size
    static = np.zeros((n, 4))
    static[:, 0] = static[:, 1] = 0.5 * loads
    wheelset_vehicle = np.concatenate([np.full(len(p), k, dtype=np.int64)
                                       for k, p in enumerate(train.wheelset_positions())])
    record = list(scenario.record_nodes())
    metadata = scenario.metadata(case.speed, case.train, record)
    metadata["method"] = "modal"
    return Result.reference(speed=float(case.speed), dt=float(scenario.time_step(case.speed)), steps=REFERENCE_STEPS,
                            static_forces=static, wheelset_vehicle=wheelset_vehicle, record_nodes=record,
                            vehicles=[VehicleHistory(str(v.name), []) for v in train.vehicles], metadata=metadata)


#: Seconds to reach a Dask scheduler and complete its handshake before a sweep gives up.
CONNECT_TIMEOUT = 20.0


def connect_scheduler(scheduler: str, security=None):
    """A Dask client of the scheduler at ``scheduler``, connected (or an InputError, within about
    :data:`CONNECT_TIMEOUT` s): what :func:`run_sweep` does before it creates anything in the
    sweep directory. ``security``: a ``distributed.security.Security`` (see :func:`tls_security`);
    None: Dask's configuration (``distributed.comm.tls.*``, e.g. in ``~/.config/dask/``)."""
    try:
        from distributed import Client
    except ImportError:
        raise InputError("--scheduler: Dask distributed is not installed; pip install 'trainbridge[dask]'") from None
    return _connect(Client, scheduler, security)


def tls_security(ca_file=None, cert=None, key=None):
    """The ``distributed.security.Security`` of a client of a TLS scheduler (``tls://``): the
    certificate authority ``ca_file`` that signed the cluster's certificates, this client's
    certificate ``cert`` and its private key ``key`` (None: in the ``cert`` file), encryption
    required. None when no file is given (Dask's configuration then applies)."""
    given = {"--tls-ca-file": ca_file, "--tls-cert": cert, "--tls-key": key}
    if all(v is None for v in given.values()):
        return None
    from trainbridge._files import file_problem

    for option, value in given.items():
        problem = None if value is None else file_problem(Path(value))
        if problem:
            raise InputError(f"{option} {str(value)!r}: the file {problem}; expected a PEM file")
    missing = [o for o in ("--tls-ca-file", "--tls-cert") if given[o] is None]
    if missing:
        raise InputError(f"{' and '.join(missing)}: missing; a TLS client needs the cluster's certificate authority "
                         "(--tls-ca-file) and its own certificate (--tls-cert, with --tls-key unless the key is in it)")
    try:
        from distributed.security import Security
    except ImportError:
        raise InputError("--tls-*: Dask distributed is not installed; pip install 'trainbridge[dask]'") from None
    resolved = {k: None if v is None else str(Path(v).expanduser().resolve()) for k, v in given.items()}
    return Security(tls_ca_file=resolved["--tls-ca-file"], tls_client_cert=resolved["--tls-cert"],
                    tls_client_key=resolved["--tls-key"], require_encryption=True)


def _connect(client_class, scheduler: str, security=None):
    """A Dask client of ``scheduler``, or an InputError within about :data:`CONNECT_TIMEOUT` s:
    nothing listening, a server that accepts and never answers (Dask's own timeout covers the
    connection, not the handshake after it) or one that answers but is no scheduler."""
    import threading

    _probe_scheduler(scheduler, timeout=min(5.0, CONNECT_TIMEOUT), security=security)
    box: dict = {}

    def connect():
        try:
            # not the default client: a half-made one would stay dask's scheduler in this process
            # (xarray would then take a distributed lock for every NetCDF file it writes)
            options = {} if security is None else {"security": security}
            client = box["half"] = client_class.__new__(client_class)
            client.__init__(scheduler, timeout=f"{max(1.0, 0.8 * CONNECT_TIMEOUT):g}s", set_as_default=False,
                            **options)
            box["client"] = client
        except BaseException as err:  # noqa: B036 - handed to the caller
            box["error"] = err
            _disarm(box.get("half"))

    thread = threading.Thread(target=connect, name="trainbridge-dask-connect", daemon=True)
    thread.start()
    thread.join(CONNECT_TIMEOUT)
    if thread.is_alive():  # left behind (a daemon thread): the command ends with the error
        raise InputError(f"--scheduler {scheduler!r}: the address accepts connections but no Dask scheduler "
                         f"answered within {CONNECT_TIMEOUT:g} s (is it the scheduler's address and port?)")
    err = box.get("error")
    if isinstance(err, (OSError, TimeoutError, ValueError)):
        raise InputError(f"--scheduler {scheduler!r}: cannot connect ({err})") from None
    if isinstance(err, TypeError) and scheduler.startswith("tls://") and "ssl" in str(err).lower():
        raise InputError(f"--scheduler {scheduler!r}: a TLS scheduler needs this client's certificates: "
                         "--tls-ca-file, --tls-cert and --tls-key, or Dask's configuration distributed.comm.tls "
                         f"({err})") from None
    if isinstance(err, Exception):  # e.g. MemoryError: another server's reply read as a frame length
        raise InputError(f"--scheduler {scheduler!r}: the address answers, but not as a Dask scheduler "
                         f"({type(err).__name__}); the dashboard (HTTP, often port 8787) is not the scheduler "
                         "(often tcp://host:8786)") from None
    if err is not None:
        raise err
    return box["client"]


def _disarm(client) -> None:
    """A Dask client whose constructor failed, made harmless: its ``__del__`` would otherwise
    wait twice the connect timeout (32 s) to close it on a loop that no longer runs, then print
    a traceback."""
    if client is None:
        return
    try:
        runner = getattr(client, "_loop_runner", None)
        client.status = "closed"
        if runner is not None:
            runner.stop()
    except Exception:  # noqa: BLE001 - best effort on a half-made object
        pass


def _probe_scheduler(scheduler: str, timeout: float = 5.0, security=None) -> None:
    """Fail fast on an address that cannot be a scheduler's (an unknown scheme such as the
    dashboard's ``http://``: Dask's client would fail, then stall half a minute closing itself),
    or a TCP one where nothing answers (Dask's client would retry until its whole timeout)."""
    import socket

    from distributed.comm import parse_address, parse_host_port
    from distributed.comm.registry import backends

    try:
        protocol, location = parse_address(scheduler)
        host, port = parse_host_port(location) if protocol in ("tcp", "tls") else (None, None)
    except ValueError as err:
        raise InputError(f"--scheduler {scheduler!r}: not a scheduler address ({err}); expected e.g. "
                         "tcp://host:8786") from None
    if protocol not in backends:
        hint = (" (the dashboard, HTTP, often port 8787, is not the scheduler)" if protocol in ("http", "https")
                else "")
        raise InputError(f"--scheduler {scheduler!r}: not a Dask scheduler address{hint}; expected "
                         f"{' or '.join(f'{p}://' for p in ('tcp', 'tls') if p in backends)}host:port, e.g. "
                         "tcp://host:8786")
    if security is not None and protocol != "tls":
        raise InputError(f"--scheduler {scheduler!r}: TLS certificates given (--tls-*) for a {protocol}:// address; "
                         "a TLS scheduler's address starts with tls://")
    if host is None:
        return
    try:
        socket.create_connection((host, port), timeout=timeout).close()
    except OSError as err:
        reason = err.strerror or str(err) or type(err).__name__
        raise InputError(f"--scheduler {scheduler!r}: cannot connect to {host}:{port} ({reason}); is the "
                         "scheduler running and the address right?") from None




__all__ = ["CONNECT_TIMEOUT", "HISTORIES", "SOLVERS", "SweepSummary", "case_record", "cases_of", "connect_scheduler",
           "kernel_applies", "tls_security",
           "kernel_available", "run_case", "run_one", "run_sweep", "scenario_seeds", "scenario_trains", "select_case",
           "write_reference"]
