"""The manifest ``sweep.json`` of a sweep directory: the scenario's hashes (text, content without
the speed keys, and the files it reads), and every case's state (done / failed with the message)
with its peak indices; written atomically after every case."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from trainbridge.errors import InputError

MANIFEST = "sweep.json"


def _scenario_hash(scenario) -> str:
    return hashlib.sha256(scenario.text.encode()).hexdigest()


def _content_hash(scenario) -> str:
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


def _input_hashes(scenario) -> dict[str, dict[str, str]]:
    """key -> {path, sha256} of the files the scenario reads (model, train, profile)."""
    return {key: {"path": str(p), "sha256": hashlib.sha256(p.read_bytes()).hexdigest()}
            for key, p in scenario.input_files().items()}


def _open_manifest(directory: Path, scenario) -> dict:
    path = directory / MANIFEST
    digest = _scenario_hash(scenario)
    content = _content_hash(scenario)
    inputs = _input_hashes(scenario)
    if path.exists():
        try:
            manifest = json.loads(path.read_text())
            manifest["cases"]  # noqa: B018 - the key must be there
        except (ValueError, KeyError, TypeError):
            raise InputError(f"{path}: not a trainbridge sweep manifest (unreadable); remove it or use another -o")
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
            raise InputError(f"{directory}: holds a sweep made with other contents of {', '.join(changed)}; its results "
                             "would mix with this one's: use another -o or delete the directory")
        return manifest
    return {"format": "trainbridge.sweep", "version": 1, "scenario": str(scenario.path), "scenario_sha256": digest,
            "content_sha256": content, "input_files": inputs, "cases": {}}


def _write_manifest(directory: Path, manifest: dict) -> None:
    path = directory / MANIFEST
    tmp = path.with_name(f".{MANIFEST}.{os.getpid()}.tmp")
    with open(tmp, "w") as handle:
        json.dump(manifest, handle, indent=1, sort_keys=True)
        handle.flush()
        os.fsync(handle.fileno())
    os.replace(tmp, path)

