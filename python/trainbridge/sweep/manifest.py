"""The manifest ``sweep.json`` of a sweep directory: the scenario's hashes (text, content without
the speed keys, and the files it reads), and every case's state (done / failed with the message)
with its peak indices; written atomically after every case."""

from __future__ import annotations

import hashlib
import json
import math
import os
from pathlib import Path

from trainbridge.errors import InputError

MANIFEST = "sweep.json"


def _scenario_hash(scenario) -> str:
    return hashlib.sha256(scenario.text.encode()).hexdigest()


def content_hash(scenario) -> str:
    """Hash of what the scenario computes: its parsed content (comments and layout do not count)
    without the speed keys (a sweep may be extended to more speeds in the same directory)."""
    import tomllib

    from trainbridge.scenario.schema import SPEED_KEYS

    content = tomllib.loads(scenario.text)
    analysis = content.get("analysis")
    if isinstance(analysis, dict):
        for key in SPEED_KEYS:
            analysis.pop(key, None)
    canonical = json.dumps(content, sort_keys=True, default=str, separators=(",", ":"))
    return hashlib.sha256(canonical.encode()).hexdigest()


def input_hashes(scenario) -> dict[str, dict[str, str]]:
    """key -> {path, sha256} of the files the scenario reads (model, train, profile, the files of
    an external bridge), hashed once per scenario (:meth:`Scenario.input_sha256`): the hashes
    the workers verify before they use the files."""
    hashes = scenario.input_sha256() if hasattr(scenario, "input_sha256") else {
        key: hashlib.sha256(p.read_bytes()).hexdigest() for key, p in scenario.input_files().items()}
    return {key: {"path": str(p), "sha256": hashes[key]} for key, p in scenario.input_files().items()}


def inputs_digest(inputs: dict) -> str:
    """One SHA-256 of the input files' hashes (key -> sha256, or the manifest's key -> {path,
    sha256}): what a case entry records as ``input_sha256``."""
    plain = {key: (value.get("sha256") if isinstance(value, dict) else value) for key, value in inputs.items()}
    return hashlib.sha256(json.dumps(plain, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def open_manifest(directory: Path, scenario) -> dict:
    """The manifest of the sweep in ``directory`` for ``scenario``: the one there, checked against
    the scenario, or a new one."""
    path = directory / MANIFEST
    digest = _scenario_hash(scenario)
    content = content_hash(scenario)
    inputs = input_hashes(scenario)
    if path.exists():
        manifest = read_manifest(path)  # a regular file of JSON with the structure of a manifest
        same = (manifest["content_sha256"] == content if "content_sha256" in manifest  # from this version on
                else manifest.get("scenario_sha256") == digest)
        if not same:
            raise InputError(f"{directory}: holds a sweep of a different scenario (from {manifest.get('scenario')}); "
                             "its results would mix with this one's: use another -o or delete the directory")
        manifest.setdefault("content_sha256", content)
        before = manifest.setdefault("input_files", inputs)  # a manifest from before the input hashes: from now on
        changed = [f"{key} ({inputs[key]['path'] if key in inputs else 'no longer given'})"
                   for key in sorted(set(before) | set(inputs))
                   if before.get(key, {}).get("sha256") != inputs.get(key, {}).get("sha256")]
        if changed:
            raise InputError(f"{directory}: holds a sweep made with other contents of {', '.join(changed)}; "
                             "its results would mix with this one's: use another -o or delete the directory")
        _replay_journal(directory, manifest)
        return check_manifest(manifest, f"{path} (with {JOURNAL})")  # the journal's entries checked too
    return {"format": "trainbridge.sweep", "version": 1, "scenario": str(scenario.path), "scenario_sha256": digest,
            "content_sha256": content, "input_files": inputs, "cases": {}}


def write_manifest(directory: Path, manifest: dict) -> None:
    """Write the manifest atomically (temporary file, fsync, rename); the journal it now holds
    is removed. One line of JSON: the C encoder writes a thousand cases in milliseconds, where an
    indented dump takes the pure-Python one, about a hundred times slower."""
    import tempfile

    from trainbridge import _space

    path = directory / MANIFEST
    text = (json.dumps(manifest, sort_keys=True, separators=(",", ":")) + "\n").encode()
    # a fresh name made exclusively (O_EXCL, no link followed), the writer's pid in it for the
    # stale-file clean-up (:data:`TEMPORARY_PATTERNS`)
    fd, tmp = tempfile.mkstemp(prefix=f".{MANIFEST}.{os.getpid()}.", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "wb") as handle:
            os.fchmod(handle.fileno(), 0o644)  # readable as the file it replaces (mkstemp makes 0600)
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, path)
    except BaseException as err:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(err, OSError) and _space.is_no_space(err):
            raise _space.no_space(directory, path, err) from None
        raise
    (directory / JOURNAL).unlink(missing_ok=True)


#: The journal of the cases finished since the manifest was last written: one JSON line
#: ``[stem, entry]`` per case, appended as each case finishes (so a sweep of n cases writes O(n)
#: bytes instead of n manifests of O(n)), replayed into the manifest when the directory is opened
#: again. A line cut short by a kill is not JSON and is left out (that case runs again).
JOURNAL = ".sweep.journal"

#: Seconds between two fsyncs of the journal: a killed process loses nothing that it wrote (the
#: data is in the kernel's page cache); a machine that stops loses at most this much.
JOURNAL_SYNC_SECONDS = 1.0

_last_sync = [0.0]


def journal_case(directory: Path, stem: str, entry: dict) -> None:
    """Append a finished case's entry to the journal of ``directory``."""
    import time

    line = (json.dumps([stem, entry], sort_keys=True, separators=(",", ":")) + "\n").encode()
    flags = os.O_WRONLY | os.O_APPEND | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0)
    fd = os.open(directory / JOURNAL, flags, 0o644)
    try:
        os.write(fd, line)
        if time.monotonic() - _last_sync[0] >= JOURNAL_SYNC_SECONDS:
            os.fsync(fd)
            _last_sync[0] = time.monotonic()
    except OSError as err:
        from trainbridge import _space

        if _space.is_no_space(err):  # a line cut short is left out on replay
            raise _space.no_space(directory, directory / JOURNAL, err) from None
        raise
    finally:
        os.close(fd)


def _replay_journal(directory: Path, manifest: dict) -> None:
    path = directory / JOURNAL
    if not path.is_file():
        return
    for line in path.read_bytes().splitlines():
        try:
            stem, entry = json.loads(line)
        except (ValueError, TypeError):  # the line a kill cut short
            continue
        if isinstance(stem, str) and isinstance(entry, dict):
            manifest["cases"][stem] = entry



#: The types of what a manifest's case entry may hold (other keys are kept as they are).
_ENTRY_TYPES = {"status": str, "label": str, "message": str, "method": str, "train": (str, type(None)),
                "file": (str, type(None)), "converged": bool, "passes": int, "speed": (int, float),
                "seed": (int, type(None)), "seconds": (int, float), "peaks": (dict, type(None)),
                "where": (dict, type(None)), "content_sha256": str, "input_sha256": str}


def check_manifest(manifest, path) -> dict:
    """``manifest`` (the JSON of ``path``) when it has a manifest's structure, else an InputError
    naming the file and the key: a table with a ``cases`` table of case entries, each a table whose
    known keys have their types, its ``file`` a plain file name in the directory (no path), its
    ``peaks`` numbers and ``where`` pairs of numbers or nulls."""
    def bad(key: str, problem: str):
        return InputError(f"{path}: {key}: {problem}; remove the file (the cases run again) or use another -o")

    if not isinstance(manifest, dict):
        raise bad("(top level)", f"a JSON {type(manifest).__name__}, not a sweep manifest")
    cases = manifest.get("cases")
    if not isinstance(cases, dict):
        raise bad("cases", "missing" if cases is None else f"a JSON {type(cases).__name__}; expected an object")
    for key in ("content_sha256", "scenario_sha256", "scenario"):
        if key in manifest and not isinstance(manifest[key], str):
            raise bad(key, f"a JSON {type(manifest[key]).__name__}; expected a string")
    inputs = manifest.get("input_files", {})
    if not isinstance(inputs, dict) or not all(isinstance(v, dict) and isinstance(v.get("sha256"), str)
                                               and isinstance(v.get("path", ""), str) for v in inputs.values()):
        raise bad("input_files", "expected an object of {path, sha256} objects")
    trains = manifest.get("trains", [])
    if not isinstance(trains, list) or not all(t is None or isinstance(t, str) for t in trains):
        raise bad("trains", f"got {json.dumps(trains)[:40]}; expected a list of train names")
    for stem, entry in cases.items():
        where = f"cases[{stem[:80]!r}]"
        if not isinstance(entry, dict):
            raise bad(where, f"a JSON {type(entry).__name__}; expected an object")
        for key, kind in _ENTRY_TYPES.items():
            value = entry.get(key)
            if key in entry and (not isinstance(value, kind) or (kind is int and isinstance(value, bool))
                                 or (key in ("speed", "seconds") and isinstance(value, bool))):
                raise bad(f"{where}.{key}", f"got {json.dumps(value)[:40]}")
        if entry.get("status") not in (None, "done", "failed"):
            raise bad(f"{where}.status", f"got {json.dumps(entry['status'])[:40]}; expected \"done\" or \"failed\"")
        speed = entry.get("speed")  # every entry the sweep writes names its case's speed
        if not (isinstance(speed, (int, float)) and not isinstance(speed, bool) and math.isfinite(speed) and speed > 0):
            raise bad(f"{where}.speed", f"got {json.dumps(speed)[:40]}; expected a speed > 0 [m/s]")
        for key in ("passes", "seed"):  # they go into int64 arrays of the sweep dataset
            if isinstance(entry.get(key), int) and not -2**63 < entry[key] < 2**63:
                raise bad(f"{where}.{key}", f"{str(entry[key])[:40]} is beyond a 64-bit integer")
        train = entry.get("train")
        if isinstance(train, str) and (not train or any(ord(c) < 32 or ord(c) == 127 for c in train)):
            raise bad(f"{where}.train", f"{json.dumps(train)[:60]} is not a train name (empty or control characters)")
        file = entry.get("file")
        if file is not None and (not file or Path(file).name != file or file.startswith(".") or "\x00" in file):
            raise bad(f"{where}.file", f"{json.dumps(file)[:60]} is not a file name in the sweep directory")
        for key, value in entry.items():  # the dataset stores them as HDF5 strings, which hold no NUL
            if isinstance(value, str) and "\x00" in value:
                raise bad(f"{where}.{key[:40]}", f"{json.dumps(value)[:60]} holds a NUL character")
        peaks = entry.get("peaks") or {}
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in peaks.values()):
            raise bad(f"{where}.peaks", "expected numbers")
        located = entry.get("where") or {}
        if not all(isinstance(v, list) and len(v) == 2 and all(x is None or (isinstance(x, (int, float))
                                                                             and not isinstance(x, bool)) for x in v)
                   for v in located.values()):
            raise bad(f"{where}.where", "expected [x, t] pairs of numbers")
    return manifest


def read_manifest(path) -> dict:
    """The manifest ``path`` read (a regular file of at most MAX_TABLE_BYTES) and checked
    (:func:`check_manifest`); truncated or not JSON: an InputError naming the file."""
    from trainbridge._files import MAX_TABLE_BYTES, read_text

    text = read_text(path, "sweep manifest", MAX_TABLE_BYTES)
    try:
        manifest = json.loads(text)
    except ValueError as err:
        raise InputError(f"{path}: not a trainbridge sweep manifest (not JSON: {err}; a truncated file?); remove it "
                         "or use another -o") from None
    return check_manifest(manifest, path)
