"""Crafted files through the command line: every file the package reads is validated, bounded and
never a door to another file (fault class: "Files that are not what they claim" and "Internal errors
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
    ("vehicle_0_u", np.zeros((50, 3)), ("'vehicle_0_u'", "dof")),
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
def test_npz_crafted_header_is_refused(tmp_path, key, value):
    """Crafted .npz results of format version 3 (list metadata, wrong types in the header of its
    own): exit 2 naming the key. The file: one that version wrote (tests/results/data)."""
    npz = tmp_path / "run.npz"
    npz.write_bytes((Path(__file__).parents[1] / "results" / "data" / "moving_force_load_effects.npz").read_bytes())
    header = _header(npz)
    header[key] = value
    _rewrite_npz(npz, header=header)
    refused(["check", npz], str(npz), key if key != "iteration" else "iteration record")


@pytest.mark.parametrize("key, attribute, value, words", [
    ("metadata", True, json.dumps(["a", "list"]), ("metadata",)),
    ("speed", False, np.array("fast"), ("'speed'", "strings")),
    ("node", False, np.array([[1]]), ("'node'", "shape")),
    ("vehicle_name", False, np.array([1.0]), ("'vehicle_name'", "names")),
    ("iteration", True, json.dumps({"method": "isi", "scheme": "plain", "passes": "two"}), ("iteration record",)),
    ("iteration", True, json.dumps({"bogus": 1}), ("iteration record",)),
    ("dt", False, np.float64(-1.0), ("'dt'",)),
    ("attrs", None, ["a", "list"], ("header attrs",)),
    ("json_attributes", True, 5, ("'json_attributes'", "list of attribute names")),
])
def test_npz_crafted_variables_and_attributes_are_refused(npz, key, attribute, value, words):
    """Crafted .npz results of today's layout (the NetCDF variables, their attributes in the JSON
    header): a root attribute or a variable of the wrong type: exit 2 naming it."""
    header = _header(npz)
    if attribute is None:
        header[key] = value
    elif attribute:
        header["attrs"][key] = value
    _rewrite_npz(npz, header=header, **({} if attribute is not False else {key: value}))
    refused(["check", npz], str(npz), *words)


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


# ------------------------------------------------------------------ special files
def _scenario(tmp_path, replace=None, name="scenario.toml"):
    """The Biggs sprung-mass example (a 1-vehicle train file beside it) in ``tmp_path``, with
    ``replace`` {old: new} applied to its text."""
    (tmp_path / "biggs_vehicle.toml").write_text((EXAMPLES / "biggs_vehicle.toml").read_text())
    text = (EXAMPLES / "biggs_sprung_mass.toml").read_text()
    for old, new in (replace or {}).items():
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / name
    path.write_text(text)
    return path


def test_check_on_a_fifo_does_not_block(tmp_path):
    """Special files: check on a FIFO blocks forever."""
    fifo = tmp_path / "run.nc"
    os.mkfifo(fifo)
    refused(["check", fifo], str(fifo), "FIFO")
    refused(["plot", fifo], str(fifo), "FIFO")


def test_info_on_dev_zero_is_refused():
    """Special files: info /dev/zero reads until memory runs out."""
    refused(["info", "/dev/zero"], "/dev/zero", "character device")


def test_info_on_a_fifo_scenario_does_not_block(tmp_path):
    """Special files: a scenario that is a FIFO is refused, not waited on."""
    fifo = tmp_path / "s.toml"
    os.mkfifo(fifo)
    refused(["info", fifo], str(fifo), "FIFO")


@pytest.mark.parametrize("target, words", [("/dev/zero", ("character device",)), ("FIFO", ("FIFO",)),
                                           ("DIR", ("directory",))])
def test_special_profile_path_is_named_for_what_it_is(tmp_path, target, words):
    """Special files: a profile path of /dev/zero is reported as "does not exist"."""
    if target == "FIFO":
        target = tmp_path / "p.csv"
        os.mkfifo(target)
    elif target == "DIR":
        target = tmp_path
    sc = _scenario(tmp_path, {"[output]": f'[track]\nprofile = "{target}"\nunits = "mm"\n\n[output]'})
    err = refused(["run", sc, "-o", tmp_path / "x.nc", "-q"], str(sc), "track.profile", *words)
    assert "does not exist" not in err


def test_special_train_file_is_named_for_what_it_is(tmp_path):
    """Special files: a train file of /dev/zero is a character device, not a missing file or a
    read until memory runs out."""
    sc = _scenario(tmp_path, {'file = "biggs_vehicle.toml"': 'file = "/dev/zero"'})
    refused(["info", sc], str(sc), "train.file", "character device")


def test_oversized_scenario_is_refused_with_the_cap(tmp_path):
    """Refuse what is not a regular file, with a size cap where a file is read whole (name the cap)."""
    from trainbridge._files import MAX_TEXT_BYTES

    big = tmp_path / "big.toml"
    with open(big, "wb") as handle:
        handle.truncate(MAX_TEXT_BYTES + 1)  # sparse: no disk used
    refused(["info", big], str(big), f"{MAX_TEXT_BYTES // 2**20} MiB")


# ------------------------------------------------------------------ train and profile files
@pytest.mark.parametrize("content, words", [
    (b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe", ("binary",)),
    (b"\xff\xfe[trains.t]\n", ("UTF-8",)),
    (b'[trains.t]\nvehicles = ["biggs_sprung_mass"]\npositions = ["abc"]\n', ("trains.t", "positions")),
    (b'[trains.t]\nvehicles = ["biggs_sprung_mass"]\npositions = [[1]]\n', ("trains.t", "positions")),
    (b'[trains.t]\nkind = "hslm_a"\nN = 10\nD = 18.0\nd = 2.0\nP = 170e3\nfoo = 1\n', ("trains.t", "foo")),
    (b'[trains.t]\nkind = "hslm_a"\nN = "ten"\nD = 18.0\nd = 2.0\nP = 170e3\n', ("trains.t.N", "'ten'")),
    (b'[trains.t]\nkind = "hslm_a"\nN = 10\nD = 18.0\nd = 2.0\n', ("trains.t", "P")),
    (b'[trains.t]\nkind = "hslm_a"\nN = 10\nD = -18.0\nd = 2.0\nP = 1e5\n', ("trains.t.D",)),
    (b'[vehicles.v]\nkind = "sprung_masses"\nsources = 5\n[vehicles.v.parameters]\n', ("vehicles.v.sources",)),
    # found by the fuzz run: an integer of 100 000 digits, which Python's int() refuses
    (b'[trains.t]\nkind = "hslm_a"\nN = ' + b"9" * 100000 + b'\nD = 18.0\nd = 2.0\nP = 1e5\n',
     ("not valid TOML", "digits")),
])
def test_malformed_train_files_are_input_errors(tmp_path, content, words):
    """Internal errors where the input is at fault: malformed train files (binary content;
    positions = ["abc"] or [[1]]; an hslm_a train with an unknown key or N = "ten")."""
    (tmp_path / "train.toml").write_bytes(content)
    sc = _scenario(tmp_path, {'file = "biggs_vehicle.toml"': 'file = "train.toml"'})
    refused(["info", sc], str(tmp_path / "train.toml"), *words)


def test_binary_profile_csv_is_an_input_error(tmp_path):
    """Internal errors where the input is at fault: binary profile CSVs."""
    csv = tmp_path / "p.csv"
    csv.write_bytes(bytes(range(256)) * 20)
    sc = _scenario(tmp_path, {"[output]": f'[track]\nprofile = "{csv}"\nunits = "mm"\n\n[output]'})
    refused(["run", sc, "-o", tmp_path / "x.nc", "-q"], str(csv), "binary")


def test_profile_error_does_not_echo_a_foreign_file(tmp_path):
    """Error messages echo the content of files outside the scenario directory (the first line of
    /etc/passwd named as a CSV profile)."""
    foreign = tmp_path / "passwd"
    foreign.write_text("root:x:0:0:root:/root:/bin/bash\ndaemon:x:1:1:daemon:/usr/sbin:/usr/sbin/nologin\n" * 5)
    sc = _scenario(tmp_path, {"[output]": f'[track]\nprofile = "{foreign}"\nunits = "mm"\n\n[output]'})
    err = refused(["run", sc, "-o", tmp_path / "x.nc", "-q"], str(foreign), "position column")
    assert "root:x" not in err and "daemon" not in err


def test_profile_cells_are_quoted_and_cut(tmp_path):
    """Quote what is echoed (repr-style, length-limited): a non-numeric cell with an escape
    sequence and 200 characters is echoed escaped and cut."""
    csv = tmp_path / "p.csv"
    rows = "".join(f"{k},0,0,0,0\n" for k in range(20))
    csv.write_text("x [m],z_left [mm],z_right [mm],y_left [mm],y_right [mm]\n" + rows
                   + "21,\x1b[2J" + "9" * 200 + ",0,0,0\n")
    sc = _scenario(tmp_path, {"[output]": f'[track]\nprofile = "{csv}"\n\n[output]'})
    err = refused(["run", sc, "-o", tmp_path / "x.nc", "-q"], str(csv), "line 22", "z_left", "\\x1b[2J")
    assert "\x1b" not in err and "9" * 60 not in err


# ------------------------------------------------------------------ what the CLI prints from a file
def test_info_escapes_control_characters_of_the_description(tmp_path):
    """info prints the scenario description raw, so terminal escape sequences clear the screen or
    set the title."""
    sc = _scenario(tmp_path, {'description = "Biggs': 'description = "\\u001b[2J\\u001b]0;pwned\\u0007 Biggs'})
    code, out, err = cli("info", sc)
    assert code == 0, err
    assert "\x1b" not in out and "\x07" not in out
    assert "\\x1b[2J" in out


def test_error_messages_escape_control_characters(tmp_path):
    """Strip or escape control characters in every text the CLI prints from a file: an error that
    quotes a train name with an escape sequence."""
    (tmp_path / "t.toml").write_text('[trains."a\\u001b[2Jb"]\nvehicles = 5\n')
    sc = _scenario(tmp_path, {'file = "biggs_vehicle.toml"': 'file = "t.toml"'})
    err = refused(["info", sc], "vehicles")
    assert "\x1b" not in err


# ------------------------------------------------------------------ sweep manifests
def _good_manifest():
    return {"format": "trainbridge.sweep", "version": 1, "scenario": "s.toml", "scenario_sha256": "0" * 64,
            "content_sha256": "0" * 64, "input_files": {},
            "cases": {"v0100.00kmh": {"status": "done", "file": "v0100.00kmh.nc", "label": "100.00 km/h",
                                      "speed": 27.7, "train": None, "peaks": {"deck_acceleration": 0.1},
                                      "where": {"deck_acceleration": [1.0, None]}}}}


def _manifest_with(**changes):
    m = _good_manifest()
    for key, value in changes.items():
        if key == "entry":
            m["cases"]["v0100.00kmh"].update(value)
        else:
            m[key] = value
    return json.dumps(m)


@pytest.mark.parametrize("text, words", [
    (json.dumps(_good_manifest())[:120], ("not JSON", "truncated")),
    (_manifest_with(cases=[1, 2]), ("cases", "list")),
    (_manifest_with(entry={"file": 5}), ("cases['v0100.00kmh'].file",)),
    (_manifest_with(entry={"file": "../../etc/passwd"}), ("cases['v0100.00kmh'].file", "not a file name")),
    (_manifest_with(entry={"peaks": "high"}), ("cases['v0100.00kmh'].peaks",)),
    (_manifest_with(entry={"peaks": {"deck_acceleration": "x"}}), ("cases['v0100.00kmh'].peaks", "numbers")),
    (_manifest_with(entry={"speed": "fast"}), ("cases['v0100.00kmh'].speed",)),
    (_manifest_with(entry={"status": 7}), ("cases['v0100.00kmh'].status",)),
    (_manifest_with(entry={"where": {"a": 3}}), ("cases['v0100.00kmh'].where",)),
    (_manifest_with(trains={"a": 1}), ("trains",)),
    (_manifest_with(input_files={"train.file": {"path": "t.toml"}}), ("input_files",)),
    (json.dumps({**_good_manifest(), "cases": {"v0100.00kmh": {"status": "done", "file": "v.nc"}}}),
     ("cases['v0100.00kmh'].speed",)),
    ("[1, 2]", ("top level",)),
    ("\x00\x01", ("binary",)),
    # found by the fuzz run (tests/faults/fuzz.py): integers beyond int64, an entry without a
    # speed, a train name with a NUL, trains as a string
    (_manifest_with(entry={"passes": 10**30}), ("cases['v0100.00kmh'].passes", "64-bit")),
    (_manifest_with(entry={"seed": -2**63 - 1}), ("cases['v0100.00kmh'].seed", "64-bit")),
    (json.dumps({**_good_manifest(), "cases": {**_good_manifest()["cases"], "deck_twist_limit": {}}}),
     ("cases['deck_twist_limit'].speed",)),
    (_manifest_with(entry={"train": "\u0000"}), ("cases['v0100.00kmh'].train", "control characters")),
    (_manifest_with(trains="-rf"), ("trains", "list")),
    # found by the fuzz run of the final code: a NUL in a string the dataset stores
    (_manifest_with(entry={"method": "\u0000"}), ("cases['v0100.00kmh'].method", "NUL")),
])
def test_corrupt_sweep_manifest_is_an_input_error(tmp_path, text, words):
    """Internal errors where the input is at fault: corrupt sweep.json (truncated; cases a list,
    file an integer, peaks a string ...)."""
    sc = _scenario(tmp_path)
    out = tmp_path / "sweep"
    out.mkdir()
    (out / "sweep.json").write_text(text)
    refused(["sweep", sc, "--speeds", "100", "-o", out, "-q", "--workers", "1"], str(out / "sweep.json"), *words)


# ------------------------------------------------------------------ names that become file names
@pytest.mark.parametrize("name, words", [
    ('"a\\nb"', ("'\\n'",)), ('"-rf"', ("'-'",)), ('".."', ("'.'",)), ('"."', ("'.'",)),
    ('"a\\u001bb"', ("'\\x1b'",)), ('"' + "\U0001d49c" * 100 + '"', ("400 bytes", "200")),
])
def test_scenario_names_that_are_no_file_names_are_refused(tmp_path, name, words):
    """Names with newlines, control characters, a leading -, or ./.. become file names; a name of
    100 four-byte characters passes the schema and fails at write time."""
    sc = _scenario(tmp_path, {'name = "biggs_sprung_mass"': f"name = {name}"})
    err = refused(["info", sc], str(sc), "name", *words)
    assert "\x1b" not in err


def test_default_output_names_follow_the_safe_name_rule(tmp_path):
    """safe_file_name is not applied to run's default output name or the sweep directory: a
    scenario file named '-x y.toml' (no name key) writes _x_y.nc, not a file starting with '-'."""
    from trainbridge._files import safe_file_name

    assert safe_file_name("-x y") == "_x_y" and safe_file_name("..") == "_."
    assert len(safe_file_name("\U0001d49c" * 100).encode()) <= 200
    sc = _scenario(tmp_path, {'name = "biggs_sprung_mass"\n': ""}, name="-x y.toml")  # writes .npz
    code, out, err = cli("run", sc.name, "-q", cwd=tmp_path)
    assert code == 0, err
    assert Path(out.strip()).name == "_x_y.npz" and (tmp_path / "_x_y.npz").is_file()
    assert not list(tmp_path.glob("-*.npz"))


def test_a_tiny_speed_is_an_input_error(tmp_path):
    """Internal errors where the input is at fault: --speed 1e-300 (the time grid overflows)."""
    sc = _scenario(tmp_path)
    refused(["run", sc, "--speed", "1e-300", "-o", tmp_path / "x.nc", "-q"], "speed")


@pytest.mark.parametrize("metadata, key", [
    ({"train_info": 5}, "metadata.train_info"), ({"checks": {"code": 5, "limits": "x"}}, "metadata.checks.code"),
    ({"checks": {"limits": {"deck_acceleration": [1]}}}, "metadata.checks.limits"),
    ({"bridge_info": "deck"}, "metadata.bridge_info"),
])
def test_crafted_metadata_is_an_input_error(tmp_path, metadata, key):
    """The loaders validate what they read: metadata of the wrong types (a train_info number, a
    checks table with a numeric code) was an internal error in check and plot."""
    result = tiny_result()
    result.metadata = metadata
    path = result.save(tmp_path / "run.nc")
    refused(["check", path], str(path), key)
    refused(["plot", path, "-o", tmp_path / "fig"], str(path), key)


def test_hdf5_dataset_beyond_memory_is_refused(nc):
    """Bounded reads: a compressed dataset of zeros declared far beyond the machine's memory is
    refused before it is read (the cap: physical memory)."""
    import h5py

    with h5py.File(nc, "a") as f:
        del f["forces"]
        f.create_dataset("forces", shape=(2**40, 2, 4), dtype="<f8", chunks=(2**16, 2, 4), compression="gzip")
    refused(["check", nc], str(nc), "memory")


@pytest.mark.parametrize("example, folder, fifo", [("box_girder_modal.toml", "box_girder_modes", "nodes.csv"),
                                                   ("box_girder_imported.toml", "box_girder_matrices", "dofs.csv")])
def test_fifo_inside_a_bridge_folder_does_not_block(tmp_path, example, folder, fifo):
    """Special files: a FIFO among the files of a modal table or an imported-matrices folder is
    refused (one helper every reader uses), not waited on."""
    import shutil

    shutil.copytree(EXAMPLES / folder, tmp_path / folder)
    (tmp_path / example).write_text((EXAMPLES / example).read_text())
    for name in ("biggs_vehicle.toml",):
        (tmp_path / name).write_text((EXAMPLES / name).read_text())
    (tmp_path / folder / fifo).unlink()
    os.mkfifo(tmp_path / folder / fifo)
    refused(["info", tmp_path / example], fifo, "FIFO")


def test_names_from_a_file_are_escaped_in_output_and_warnings(tmp_path):
    """Strip or escape control characters in every text the CLI prints from a file: a bridge name
    with an escape sequence appears in info's summary and in a warning."""
    sc = _scenario(tmp_path, {'name = "Biggs 25 m beam"': 'name = "Biggs\\u001b[2J beam"'})
    code, out, err = cli("info", sc)
    assert code == 0, err
    assert "\x1b" not in out + err
    assert "Biggs\\x1b[2J beam" in out


@pytest.mark.slow  # 6 s in the full suite on the loaded 2-core machine (load ~7)
def test_vehicle_parameters_beyond_floating_point_are_input_errors(tmp_path):
    """Internal errors where the input is at fault: a train file whose stiffness is 1e308 (finite,
    but its matrices overflow) was an internal error in the modes of the vehicle."""
    text = (EXAMPLES / "biggs_vehicle.toml").read_text().replace("stiffness = [1.595e6]", "stiffness = [1.7e308]")
    assert "1.7e308" in text
    sc = _scenario(tmp_path)
    (tmp_path / "biggs_vehicle.toml").write_text(text)
    code, out, err = cli("info", sc)  # the vehicle's modes: K + K.T overflowed to inf, then eigh raised
    assert "Traceback" not in err and code in (0, 2), (code, err)
    code, out, err = cli("run", sc, "-o", tmp_path / "x.npz", "-q")
    assert "Traceback" not in err and code in (2, 3), (code, err)


@pytest.mark.slow  # 16 s in the full suite on the loaded 2-core machine (load ~7)
@pytest.mark.parametrize("where, value, key", [("attrs", "\x1b[2Jjunk", "line_speed"),
                                              ("limit", "high", "limit"), ("values", "strings", "deck_acceleration")])
def test_crafted_sweep_envelope_is_an_input_error(tmp_path, where, value, key):
    """Internal errors where the input is at fault: a sweep envelope whose line speed is a string
    (found by the fuzz run: 'could not convert string to float'), a limit or an index of strings."""
    import xarray as xr

    from trainbridge.results import write_dataset_atomic

    values = np.array([1.0, 2.0]) if where != "values" else np.array(["a", "b"], dtype=object)
    limit = 3.5 if where != "limit" else value
    ds = xr.Dataset({"deck_acceleration": ("speed", values, {"limit": limit, "unit": "m/s2", "standard": "EN"})},
                    coords={"speed": [50.0, 60.0]}, attrs={"speed_margin": 0.2, "code": "EN"})
    if where == "attrs":
        ds.attrs["line_speed"] = value
    env = write_dataset_atomic(ds, tmp_path / "envelope.nc")
    err = refused(["check", env], str(env), key)
    assert "\x1b" not in err


@pytest.mark.slow  # 9 s in the full suite on the loaded 2-core machine (load ~7)
@pytest.mark.parametrize("where, key", [("dims", "deck_acceleration"), ("checked", "checked")])
def test_envelope_index_off_the_speed_axis_or_a_text_checked_flag_is_an_input_error(tmp_path, where, key):
    """Found by the fuzz run (tests/faults/fuzz.py, structured mutations of envelope.nc): an index
    laid on other dimensions than speed gave an IndexError, a `checked` attribute of text a
    ValueError, both exit 70; each is an input error naming the file and the variable."""
    import xarray as xr

    from trainbridge.results import write_dataset_atomic

    if where == "dims":
        var = (("phony_dim_0", "speed"), np.ones((3, 2)), {"limit": 3.5, "unit": "m/s2", "checked": 1})
    else:
        var = ("speed", np.ones(2), {"limit": 3.5, "unit": "m/s2", "checked": "\x1b[2Jjunk"})
    ds = xr.Dataset({"deck_acceleration": var}, coords={"speed": [50.0, 60.0]},
                    attrs={"speed_margin": 0.2, "code": "EN"})
    env = write_dataset_atomic(ds, tmp_path / "envelope.nc")
    err = refused(["check", env], str(env), "deck_acceleration", key)
    assert "\x1b" not in err


def test_results_mesh_coordinates_of_different_shapes_are_refused(tmp_path):
    """Found by the fuzz run: a results file whose mesh_node_x is reshaped gave exit 70 ("all
    input arrays must have the same shape"); it is an input error naming the variables."""
    import h5py

    from trainbridge import Bridge, Section

    section = Section(name="beam", E=3e10, nu=0.2, A=1.0, Iy=0.1, Iz=1.0, J=0.1, rho=2500.0, polar_inertia=1e3)
    bridge = Bridge.girder([10.0], elements_per_span=4, section=section)
    result = tiny_result()
    from trainbridge.mesh import store_mesh

    store_mesh(result, bridge)
    path = result.save(tmp_path / "mesh.nc")
    with h5py.File(path, "r+") as f:
        del f["mesh_node_x"]
        f["mesh_node_x"] = np.zeros((3, 2, 1))
    refused(["check", path], str(path), "mesh_node_x", "1-D")
