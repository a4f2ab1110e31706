"""Results files: lossless round trips through every format, the labelled layout as an independent
reader (plain h5py) sees it, atomic writes under simulated crashes, and clear errors for corrupt,
truncated and foreign files."""

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import h5py
import numpy as np
import pytest
import xarray as xr

import trainbridge as tb
from results.result_case import FLOOR_POINTS, RECORD_NODES, SCENARIO_TEXT
from trainbridge import _netcdf
from trainbridge.errors import InputError
from trainbridge.results import (DECK_CHANNELS, FORCE_CHANNELS, NODE_COMPONENTS, Result, read_dataset,
                                 write_dataset_atomic)

ARRAYS = ("time", "wheelset_position", "wheelset_vehicle", "static_forces", "forces", "deck_motion",
          "rail_excitation", "node_displacement", "node_acceleration", "static_node_displacement")
VEHICLE_ARRAYS = ("u", "v", "a", "floor_points", "floor_accelerations")


def assert_bits_equal(actual, expected, what):
    """Same dtype, same shape, same bytes: NaN payloads, −0.0 and subnormals included."""
    assert actual is not None, what
    actual, expected = np.asarray(actual), np.asarray(expected)
    assert actual.dtype == expected.dtype, f"{what}: dtype {actual.dtype} != {expected.dtype}"
    assert actual.shape == expected.shape, f"{what}: shape {actual.shape} != {expected.shape}"
    assert np.ascontiguousarray(actual).tobytes() == np.ascontiguousarray(expected).tobytes(), what


def assert_same_result(back: Result, r: Result):
    for key in ARRAYS:
        if getattr(r, key) is None:
            assert getattr(back, key) is None, key
        else:
            assert_bits_equal(getattr(back, key), getattr(r, key), key)
    assert len(back.vehicles) == len(r.vehicles)
    for k, (vb, vr) in enumerate(zip(back.vehicles, r.vehicles)):
        assert vb.name == vr.name and vb.dof_labels == vr.dof_labels
        for key in VEHICLE_ARRAYS:
            if getattr(vr, key) is None:
                assert getattr(vb, key) is None, f"vehicle {k} {key}"
            else:
                assert_bits_equal(getattr(vb, key), getattr(vr, key), f"vehicle {k} {key}")
    assert back.speed == r.speed and back.dt == r.dt and back.record_nodes == list(r.record_nodes)
    assert back.iteration == r.iteration  # dataclass equality: every field, the residual lists exactly
    assert back.metadata == r.metadata


@pytest.mark.parametrize("name,compress", [("run.nc", True), ("run.nc", False), ("run.h5", True),
                                           ("run.nc4", True), ("run.npz", True)])
def test_round_trip_is_bit_for_bit(tmp_path, run, name, compress):
    """Every array comes back with its dtype, shape and bytes (the synthetic static displacement
    holds NaN, ±inf, −0.0, a subnormal and the float64 extremes), the vehicles with their labels,
    the iteration record and the metadata (scenario text included) equal; nothing else is left in
    the directory."""
    assert run.static_node_displacement is not None and run.iteration.passes > 1
    path = run.save(tmp_path / name, compress=compress)
    assert path == tmp_path / name
    assert_same_result(Result.load(path), run)
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]


def test_dataset_round_trip_in_memory(run):
    """to_dataset()/from_dataset() without a file keep everything too."""
    assert_same_result(Result.from_dataset(run.to_dataset()), run)


def test_dataset_labels_select_the_right_numbers(run):
    """Selecting by label gives the same numbers as indexing the Result by the conventions' order."""
    ds = run.to_dataset()
    np.testing.assert_array_equal(ds.forces.sel(wheel_force="P_right").values, run.forces[:, :, 1])
    np.testing.assert_array_equal(ds.deck_motion_z_ddot.values, run.deck_motion[:, :, 2])
    np.testing.assert_array_equal(ds.node_displacement_translation.sel(node=8, translation="uz").values,
                                  run.node_displacement[:, RECORD_NODES.index(8), 2])
    np.testing.assert_array_equal(ds.node_displacement_rotation.sel(node=8, rotation="ry").values,
                                  run.node_displacement[:, RECORD_NODES.index(8), 4])
    np.testing.assert_array_equal(ds.vehicle_1_u_translation.sel(vehicle_1_translation_dof="car_body.Z").values,
                                  run.vehicles[1].dof("car_body.Z"))
    np.testing.assert_array_equal(ds.vehicle_1_u_rotation.sel(vehicle_1_rotation_dof="car_body.V").values,
                                  run.vehicles[1].dof("car_body.V"))
    np.testing.assert_array_equal(ds.vehicle_0_floor_acceleration.sel(floor_direction="vertical").values,
                                  run.vehicles[0].floor_accelerations[:, :, 1])
    assert list(ds.wheelset_vehicle.values) == [0, 0, 0, 0, 1, 1, 1, 1]
    assert list(ds.vehicle_name.values) == ["ice3_motor", "ice3_trailer"]
    assert ds.iteration_force_residual.values.tolist() == run.iteration.force_residual
    assert ds.forces.attrs["units"] == "N" and ds.time.attrs["units"] == "s"
    assert ds.node_acceleration_translation.attrs["units"] == "m s^-2"
    assert ds.node_acceleration_rotation.attrs["units"] == "rad s^-2"
    assert ds.vehicle_0_u_translation.attrs["units"] == "m" and ds.vehicle_0_u_rotation.attrs["units"] == "rad"
    assert list(ds.vehicle_0_rotation_dof.values[:3]) == ["car_body.U", "car_body.V", "car_body.W"]


def test_netcdf_layout_seen_by_plain_h5py(tmp_path, run):
    """An independent reader (h5py, no xarray) finds the labelled layout: every dimension a
    dimension scale with its labels, variables attached to them in order, units and long names,
    the scenario text, the package version, the metadata as JSON, checksummed compressed data
    (asked for: files are uncompressed by default)."""
    path = run.save(tmp_path / "run.nc", compress=True)
    with h5py.File(path, "r") as f:
        assert f.attrs["format"] == "trainbridge.Result"
        assert f.attrs["trainbridge_version"] == tb.__version__
        assert f.attrs["scenario"] == SCENARIO_TEXT
        meta = json.loads(f.attrs["metadata"])
        assert meta["case"] == {"speed": 250 / 3.6, "speed_kmh": 250.0} and "scenario" not in meta
        assert json.loads(f.attrs["iteration"])["passes"] == run.iteration.passes

        def dims(name):
            return [f[name].dims[i][0].name.lstrip("/") for i in range(f[name].ndim)]

        assert dims("forces") == ["time", "wheelset", "wheel_force"]
        assert dims("deck_motion_roll") == ["time", "wheelset"]
        assert dims("static_node_displacement_translation") == ["time", "node", "translation"]
        assert dims("static_node_displacement_rotation") == ["time", "node", "rotation"]
        assert dims("vehicle_1_floor_acceleration") == ["time", "vehicle_1_floor_point", "floor_direction"]
        assert dims("vehicle_0_a_translation") == ["time", "vehicle_0_translation_dof"]
        assert f["node"][()].tolist() == RECORD_NODES
        assert [s.decode() for s in f["wheel_force"][()]] == list(FORCE_CHANNELS)
        assert [s.decode() for s in f["deck_channel"][()]] == list(DECK_CHANNELS)
        assert [s.decode() for s in f["component"][()]] == list(NODE_COMPONENTS)
        assert [s.decode() for s in f["vehicle_0_dof"][()]] == run.vehicles[0].dof_labels
        assert f["vehicle_0_floor_points"][()].tolist() == FLOOR_POINTS
        assert f["forces"].attrs["units"] == "N" and "wheel" in f["forces"].attrs["long_name"]
        assert [f[f"deck_motion_{c}"].attrs["units"] for c in ("z", "z_dot", "z_ddot")] == ["m", "m s^-1", "m s^-2"]
        assert f["speed"][()] == run.speed and f["speed"].attrs["units"] == "m s^-1"
        assert f["forces"].compression == "gzip" and f["forces"].fletcher32 and f["forces"].shuffle
        assert_bits_equal(f["forces"][()], run.forces, "forces via h5py")
        assert_bits_equal(np.concatenate([f["static_node_displacement_translation"][()],
                                          f["static_node_displacement_rotation"][()]], axis=-1),
                          run.static_node_displacement, "static via h5py")


def test_moving_force_train_without_record_nodes_round_trips(tmp_path):
    """Empty dimensions (vehicles without DOFs, no record nodes, no floor points) survive a
    NetCDF file: a moving-force train on the 24 m girder."""
    from cases import light_girder

    train = tb.Train([tb.Vehicle.from_library("ice3_motor")] * 2).as_moving_forces()
    r = tb.simulate(light_girder(12e3), train, 200 / 3.6, approach=2.0, tail=0.1)
    assert r.vehicles and r.vehicles[0].dof_labels == [] and r.record_nodes == []
    back = Result.load(r.save(tmp_path / "forces.nc"))
    assert_same_result(back, r)
    assert back.node_displacement is None and back.static_node_displacement is None


def test_format_is_detected_by_content_not_suffix(tmp_path, run):
    """A NetCDF file renamed to .npz (and an .npz renamed to .nc) still loads."""
    nc = run.save(tmp_path / "a.nc").rename(tmp_path / "a.npz")
    npz = run.save(tmp_path / "b.npz").rename(tmp_path / "b.nc")
    assert_same_result(Result.load(nc), run)
    assert_same_result(Result.load(npz), run)


def test_unknown_suffix_is_refused(tmp_path, run):
    with pytest.raises(InputError, match=r"run\.csv.*'\.csv' unknown; expected one of \.nc, \.nc4, \.h5, \.npz"):
        run.save(tmp_path / "run.csv")
    with pytest.raises(InputError, match="does not exist"):
        run.save(tmp_path / "missing" / "run.nc")
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------------------------ atomicity
def _half_writer(real_bytes: bytes, error=OSError("simulated crash: disk full")):
    """A stand-in writer that writes the first half of a real file's bytes and then fails."""
    def write(*args, **kwargs):
        target = next(a for a in args if isinstance(a, (str, Path)))
        Path(target).write_bytes(real_bytes[: len(real_bytes) // 2])
        raise error

    return write


@pytest.mark.parametrize("suffix", [".nc", ".npz"])
def test_crash_during_write_keeps_the_old_file(tmp_path, run, monkeypatch, suffix):
    """The writer fails half-way (the NetCDF4 writer, numpy's savez replaced by one that writes
    half a file and raises): the call raises, the file already under the final name is intact
    byte for byte, and no temporary file is left."""
    final = tmp_path / f"run{suffix}"
    old = run.save(final).read_bytes()
    half = _half_writer(old)
    if suffix == ".nc":
        monkeypatch.setattr(_netcdf, "write_netcdf4", lambda path, *args, **kw: half(path))
    else:
        monkeypatch.setattr(np, "savez", lambda handle, **kw: half(handle.name))
    with pytest.raises(OSError, match="disk full"):
        run.save(final)
    assert final.read_bytes() == old
    assert sorted(p.name for p in tmp_path.iterdir()) == [final.name]


def test_crash_on_first_write_leaves_no_file(tmp_path, run, monkeypatch):
    """Interrupted (KeyboardInterrupt) before a first file exists: nothing under the final name."""
    monkeypatch.setattr(_netcdf, "write_netcdf4",
                        lambda path, *args, **kw: _half_writer(b"x" * 100, KeyboardInterrupt())(path))
    with pytest.raises(KeyboardInterrupt):
        run.save(tmp_path / "run.nc")
    assert list(tmp_path.iterdir()) == []


def test_killed_process_leaves_only_a_hidden_partial_that_is_never_a_result(tmp_path):
    """A process killed in the middle of writing (os._exit inside the writer: no clean-up runs)
    leaves no file under the final name, only a hidden ``.<name>.*.partial`` that no results glob
    matches and that Result.load refuses as a truncated file."""
    script = textwrap.dedent(f"""
        import os, numpy as np
        import trainbridge as tb
        from trainbridge import _netcdf
        n = 2000
        r = tb.Result(time=np.arange(n) * 1e-3, speed=50.0, dt=1e-3, wheelset_position=np.zeros((n, 2)),
                      wheelset_vehicle=np.zeros(2, dtype=np.int64), static_forces=np.ones((2, 4)),
                      forces=np.ones((n, 2, 4)), deck_motion=np.zeros((n, 2, 9)), rail_excitation=np.zeros((n, 2, 9)))
        real = _netcdf.write_netcdf4
        def dying(path, *args, **kw):
            real(path, *args, **kw)
            with open(path, "r+b") as handle:
                handle.truncate(os.path.getsize(path) // 2)
            os._exit(3)
        _netcdf.write_netcdf4 = dying
        r.save({str(tmp_path / "case.nc")!r})
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert done.returncode == 3, done.stderr
    assert not (tmp_path / "case.nc").exists() and list(tmp_path.glob("*.nc")) == []
    (partial,) = tmp_path.iterdir()
    assert partial.name.startswith(".case.nc.") and partial.name.endswith(".partial")
    with pytest.raises(InputError, match=str(partial)):
        Result.load(partial)


# ------------------------------------------------------------------------------------ bad files
def _truncated_netcdf(tmp_path, run):
    data = run.save(tmp_path / "good.nc").read_bytes()
    path = tmp_path / "truncated.nc"
    path.write_bytes(data[: len(data) // 3])
    return path


def _random_bytes(tmp_path, run):
    path = tmp_path / "random.nc"
    path.write_bytes(np.random.default_rng(0).bytes(5000))
    return path


def _unrelated_netcdf(tmp_path, run):
    path = tmp_path / "weather.nc"
    xr.Dataset({"temperature": ("x", np.arange(3.0))}, attrs={"title": "not ours"}).to_netcdf(path, engine="h5netcdf")
    return path


def _plain_hdf5(tmp_path, run):
    path = tmp_path / "plain.h5"
    with h5py.File(path, "w") as f:
        f["matrix"] = np.eye(3)
    return path


def _netcdf3(tmp_path, run):
    path = tmp_path / "classic.nc"
    xr.Dataset({"a": ("x", np.arange(3.0))}).to_netcdf(path, engine="scipy")
    return path


def _truncated_npz(tmp_path, run):
    data = run.save(tmp_path / "good.npz").read_bytes()
    path = tmp_path / "truncated.npz"
    path.write_bytes(data[: len(data) // 2])
    return path


def _foreign_npz(tmp_path, run):
    path = tmp_path / "other.npz"
    np.savez(path, a=np.arange(3))
    return path


def _empty(tmp_path, run):
    path = tmp_path / "empty.nc"
    path.write_bytes(b"")
    return path


def _missing_variable(tmp_path, run):
    path = tmp_path / "incomplete.nc"
    write_dataset_atomic(run.to_dataset().drop_vars("forces"), path)
    return path


@pytest.mark.parametrize("make,message", [
    (_truncated_netcdf, "corrupt, truncated"), (_random_bytes, "not a trainbridge results file"),
    (_unrelated_netcdf, "not a trainbridge result .attribute 'format' is None"),
    (_plain_hdf5, "not a trainbridge result .attribute .format. is None"), (_netcdf3, "NetCDF classic"),
    (_truncated_npz, "corrupt or truncated .npz"), (_foreign_npz, "without a header"),
    (_empty, "an empty file"), (_missing_variable, "without the variable 'forces'")],
    ids=lambda v: getattr(v, "__name__", "")[1:] if callable(v) else "")
def test_bad_files_give_an_input_error_naming_the_path(tmp_path, run, make, message):
    path = make(tmp_path, run)
    with pytest.raises(InputError, match=message) as err:
        Result.load(path)
    assert str(path) in str(err.value)


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="no such results file"):
        Result.load(tmp_path / "nothing.nc")
    with pytest.raises(InputError, match="no such file"):
        read_dataset(tmp_path / "nothing.nc")


def test_npz_of_format_version_1_still_loads(tmp_path, run):
    """Files written before the labelled layout (version-1 header, no static displacement)."""
    header = {"format": "trainbridge.Result", "version": 1, "speed": run.speed, "dt": run.dt, "record_nodes": [],
              "vehicles": [], "iteration": None, "metadata": {"bridge": "old"}}
    arrays = {k: getattr(run, k) for k in ("time", "wheelset_position", "wheelset_vehicle", "static_forces", "forces",
                                           "deck_motion", "rail_excitation")}
    np.savez(tmp_path / "old.npz", header=np.frombuffer(json.dumps(header).encode(), dtype=np.uint8), **arrays)
    back = Result.load(tmp_path / "old.npz")
    assert_bits_equal(back.forces, run.forces, "forces")
    assert back.static_node_displacement is None and back.metadata == {"bridge": "old"}


def test_inconsistent_result_is_an_input_error(run):
    from dataclasses import replace

    bad = replace(run, record_nodes=[1, 2])  # three nodes recorded
    with pytest.raises(InputError, match="inconsistent array shapes"):
        bad.to_dataset()


# ------------------------------------------------------------------------------------ other datasets
def test_write_and_read_dataset_keep_values_and_attributes(tmp_path):
    """A sweep-envelope-like Dataset: values bit for bit, attributes NetCDF cannot hold (dict, None,
    bool) through JSON, lists of numbers as they are; the caller's Dataset is not modified."""
    speeds = np.array([50.0, 60.0, 70.0])
    ds = xr.Dataset({"deck_acceleration": ("speed", np.array([1.5, np.nan, 3.25]), {"limit": 3.5, "unit": "m/s2",
                                                                                 "standard": "EN 1990 A2.4.4.2.1",
                                                                                 "filter": {"cut_off": 30.0}})},
                    coords={"speed": speeds, "speed_kmh": ("speed", speeds * 3.6)},
                    attrs={"resonance_speeds": [55.5, 27.75], "speed_margin": 0.2, "checks": {"code": "EN"},
                           "line_speed": None, "passed": False})
    before = {k: v for k, v in ds.attrs.items()}
    before_var = dict(ds.deck_acceleration.attrs)
    path = write_dataset_atomic(ds, tmp_path / "envelope.nc")
    assert ds.attrs == before and ds.deck_acceleration.attrs == before_var
    back = read_dataset(path)
    assert_bits_equal(back.deck_acceleration.values, ds.deck_acceleration.values, "deck_acceleration")
    assert_bits_equal(back.speed_kmh.values, ds.speed_kmh.values, "speed_kmh")
    assert back.attrs["checks"] == {"code": "EN"} and back.attrs["line_speed"] is None
    assert back.attrs["passed"] is False and back.attrs["trainbridge_version"] == tb.__version__
    assert list(back.attrs["resonance_speeds"]) == [55.5, 27.75] and back.attrs["speed_margin"] == 0.2
    assert back.deck_acceleration.attrs["limit"] == 3.5
    assert back.deck_acceleration.attrs["filter"] == {"cut_off": 30.0}
    with pytest.raises(InputError, match=r"envelope\.npz.*expected one of \.nc, \.nc4, \.h5"):
        write_dataset_atomic(ds, tmp_path / "envelope.npz")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["envelope.nc"]
