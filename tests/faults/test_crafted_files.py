"""Crafted files through the command line: every file the package reads is validated, bounded and
never a door to another file (issue 15, "Files that are not what they claim" and "Internal errors
where the input is at fault").

Each test runs ``.venv/bin/trainbridge`` in a subprocess with a timeout and asserts exit 2, a
message naming the file and the key, no traceback, and no hang.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
EXE = Path(sys.executable).with_name("trainbridge")
EXAMPLES = ROOT / "examples" / "scenarios"
TIMEOUT = 60


def cli(*args, cwd=None, timeout=TIMEOUT):
    """(exit code, stdout, stderr) of ``trainbridge ARGS``; a hang fails the test."""
    try:
        proc = subprocess.run([str(EXE), *map(str, args)], capture_output=True, text=True, timeout=timeout,
                              cwd=cwd, stdin=subprocess.DEVNULL,
                              env={**os.environ, "PYTHONWARNINGS": "ignore"})
    except subprocess.TimeoutExpired:
        pytest.fail(f"trainbridge {' '.join(map(str, args))} did not finish in {timeout} s (hangs)")
    return proc.returncode, proc.stdout, proc.stderr


def refused(args, *words, cwd=None):
    """Assert exit 2 with one clean error line holding every word; return stderr."""
    code, out, err = cli(*args, cwd=cwd)
    assert "Traceback" not in err, err
    assert code == 2, f"exit {code}\nstdout: {out}\nstderr: {err}"
    for word in words:
        assert word in err, f"{word!r} not in {err!r}"
    return err


def tiny_result():
    from trainbridge.results import IterationRecord, Result, VehicleHistory

    n, w = 50, 2
    t = np.arange(n) * 0.01
    car = VehicleHistory("car", ["car_body.Z"], u=np.zeros((n, 1)), v=np.zeros((n, 1)), a=np.zeros((n, 1)),
                         floor_points=np.zeros((1, 2)), floor_accelerations=np.zeros((n, 1, 2)))
    return Result(time=t, speed=50.0, dt=0.01, wheelset_position=np.tile(t[:, None] * 50, (1, w)),
                  wheelset_vehicle=np.zeros(w, dtype=np.int64), static_forces=np.full((w, 4), 1e5),
                  forces=np.full((n, w, 4), 1e5), deck_motion=np.zeros((n, w, 9)),
                  rail_excitation=np.zeros((n, w, 9)), record_nodes=[3], node_displacement=np.zeros((n, 1, 6)),
                  node_acceleration=np.zeros((n, 1, 6)), vehicles=[car],
                  iteration=IterationRecord("isi", "plain", passes=2, converged=True, force_residual=[1.0, 0.1],
                                            deck_residual=[1.0, 0.1], relaxation=[1.0]),
                  metadata={"train": "t"})


@pytest.fixture
def nc(tmp_path):
    return tiny_result().save(tmp_path / "run.nc")


@pytest.fixture
def npz(tmp_path):
    return tiny_result().save(tmp_path / "run.npz")


def _rewrite_npz(path: Path, **changes):
    """The npz ``path`` with arrays replaced (``header`` as a dict is JSON-encoded)."""
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    for key, value in changes.items():
        if key == "header":
            value = np.frombuffer(json.dumps(value).encode(), dtype=np.uint8)
        arrays[key] = value
    np.savez(path, **arrays)


def _header(path: Path) -> dict:
    with np.load(path) as data:
        return json.loads(bytes(data["header"]).decode())


# ------------------------------------------------------------------ a results file reads no other file
def _with_external(nc: Path, make):
    import h5py

    with h5py.File(nc, "a") as f:
        del f["forces"]
        make(f)


def test_hdf5_external_storage_is_refused(nc, tmp_path):
    """A crafted results file reads any file: an HDF5 dataset with external storage pointing at
    /etc/passwd loads and plot draws its bytes."""
    secret = tmp_path / "secret.txt"
    secret.write_bytes(b"root:x:0:0:root:/root:/bin/bash\n" * 100)
    _with_external(nc, lambda f: f.create_dataset("forces", shape=(50, 2, 4), dtype="<f8",
                                                  external=[(str(secret), 0, 50 * 8 * 8)]))
    err = refused(["check", nc], str(nc), "forces", "external storage")
    assert "root:x" not in err
    refused(["plot", nc, "-o", tmp_path / "fig"], str(nc), "external storage")


def test_hdf5_external_link_is_refused(nc, tmp_path):
    """A crafted results file reads any file: an external link to another HDF5 file."""
    import h5py

    other = tiny_result().save(tmp_path / "other.nc")
    _with_external(nc, lambda f: f.__setitem__("forces", h5py.ExternalLink(str(other), "/forces")))
    refused(["check", nc], str(nc), "/forces", "external link")


def test_hdf5_virtual_dataset_is_refused(nc, tmp_path):
    """A crafted results file reads any file: a virtual dataset mapping another file's data."""
    import h5py

    other = tiny_result().save(tmp_path / "other.nc")

    def virtual(f):
        layout = h5py.VirtualLayout(shape=(50, 2, 4), dtype="<f8")
        layout[:] = h5py.VirtualSource(str(other), "forces", shape=(50, 2, 4))
        f.create_virtual_dataset("forces", layout)

    _with_external(nc, virtual)
    refused(["check", nc], str(nc), "forces", "virtual dataset")


def test_sweep_envelope_with_external_storage_is_refused(tmp_path):
    """Refuse external storage in every HDF5/NetCDF the package reads: an envelope file (read by
    xarray) too."""
    import h5py
    import xarray as xr

    from trainbridge.results import write_dataset_atomic

    env = tmp_path / "envelope.nc"
    ds = xr.Dataset({"deck_acceleration": ("speed", np.array([1.0, 2.0]))}, coords={"speed": [50.0, 60.0]},
                    attrs={"speed_margin": 0.2})
    write_dataset_atomic(ds, env)
    secret = tmp_path / "secret.bin"
    secret.write_bytes(np.arange(4.0).tobytes())
    with h5py.File(env, "a") as f:
        f.create_dataset("stolen", shape=(2,), dtype="<f8", external=[(str(secret), 0, 16)])
    refused(["check", env], str(env), "stolen", "external storage")


# ------------------------------------------------------------------ the loaders validate what they read
def test_string_forces_are_refused_not_converted(nc):
    """A results file whose forces are strings is silently converted by check, which reports a FAIL."""
    import h5py

    with h5py.File(nc, "a") as f:
        del f["forces"]
        f.create_dataset("forces", data=np.full((50, 2, 4), "1e5", dtype=object), dtype=h5py.string_dtype())
    refused(["check", nc], str(nc), "'forces'", "strings")


def test_npz_string_forces_are_refused(npz):
    """A results file whose forces are strings (.npz): refused, not converted."""
    _rewrite_npz(npz, forces=np.full((50, 2, 4), "1e5"))
    refused(["check", npz], str(npz), "'forces'", "strings")


@pytest.mark.parametrize("name, value, words", [
    ("forces", np.zeros((50, 2)), ("'forces'", "shape")),
    ("forces", np.zeros((50, 3, 4)), ("'forces'", "wheelset")),
    ("deck_motion", np.zeros((50, 2, 4)), ("'deck_motion'", "deck_channel")),
    ("time", np.zeros((7,)), ("time",)),
    ("wheelset_vehicle", np.array([0.5, 0.0]), ("'wheelset_vehicle'", "integer")),
    ("vehicle0_u", np.zeros((50, 3)), ("'vehicle0_u'", "dof")),
])
def test_npz_wrong_shapes_are_refused(npz, name, value, words):
    """Crafted .npz results (wrong shapes): exit 2 naming the array, not an internal error."""
    _rewrite_npz(npz, **{name: value})
    refused(["check", npz], str(npz), *words)


@pytest.mark.parametrize("key, value", [
    ("metadata", ["a", "list"]), ("speed", "fast"), ("record_nodes", [[1]]), ("vehicles", {"a": 1}),
    ("iteration", {"method": "isi", "scheme": "plain", "passes": "two"}), ("iteration", {"bogus": 1}),
    ("dt", -1.0),
])
def test_npz_crafted_header_is_refused(npz, key, value):
    """Crafted .npz results (list metadata, wrong types in the header): exit 2 naming the key."""
    header = _header(npz)
    header[key] = value
    _rewrite_npz(npz, header=header)
    refused(["check", npz], str(npz), key if key != "iteration" else "iteration record")


def test_netcdf_list_metadata_and_bad_version_are_refused(nc, tmp_path):
    """Crafted NetCDF results (list metadata, a non-numeric format version): exit 2 naming the attribute."""
    import h5py

    with h5py.File(nc, "a") as f:
        f.attrs["metadata"] = json.dumps([1, 2])
    refused(["check", nc], str(nc), "metadata")
    with h5py.File(nc, "a") as f:
        f.attrs["metadata"] = "{}"
        f.attrs["format_version"] = "two"
    refused(["check", nc], str(nc), "format_version")


def test_layout_agrees_with_the_written_variables():
    """One schema of what a results file holds: the dimensions RESULT_LAYOUT gives are those
    to_dataset writes (so a valid file always passes the loaders' check)."""
    from trainbridge.results import RESULT_LAYOUT

    coords, variables, _ = tiny_result()._labelled()
    names = {"vehicle_0_u": "u", "vehicle_0_v": "v", "vehicle_0_a": "a", "vehicle_0_floor_points": "floor_points",
             "vehicle_0_floor_acceleration": "floor_accelerations"}
    for name, (dims, _, _) in {**coords, **variables}.items():
        key = names.get(name, name)
        if key in RESULT_LAYOUT:
            want = tuple(d.replace("dof", "vehicle_0_dof").replace("floor_point", "vehicle_0_floor_point")
                         if d in ("dof", "floor_point") else d for d in RESULT_LAYOUT[key][0])
            assert tuple((dims,) if isinstance(dims, str) else dims) == want, name
