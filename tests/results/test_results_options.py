"""What a results file holds, as asked: history groups (``channels``), float32 storage, compression,
and the scenario's ``[output]`` keys (``record``, ``channels``, ``precision``, ``compress``) through
``Scenario.run`` and ``trainbridge run``.

References are the arrays of the run itself before writing (what a file keeps must be them, bit
for bit at float64, and ``numpy.float32`` of them at float32: IEEE 754 round to nearest), and the
record nodes the scenario names."""

import json
import textwrap

import h5py
import numpy as np
import pytest
import xarray as xr

from results.test_results_files import assert_bits_equal, assert_same_result
from trainbridge.cli import main
from trainbridge.errors import InputError
from trainbridge.indices import check_result
from trainbridge.results import HISTORY_GROUPS, Result, read_dataset, write_dataset_atomic
from trainbridge.scenario import ScenarioError, load_scenario
from tolerances import ROUND_OFF

GROUP_ARRAYS = {"deck": ("node_displacement", "node_acceleration", "static_node_displacement"),
                "wheel_forces": ("forces",), "contact": ("deck_motion", "rail_excitation")}
ALWAYS = ("time", "wheelset_position", "wheelset_vehicle", "static_forces")


def finite(run):
    """The two-car run without the synthetic float64 extremes (float32 cannot hold 1.8e308)."""
    from dataclasses import replace

    static = run.static_node_displacement.copy()
    static[~np.isfinite(static) | (np.abs(static) > 1e30)] = 0.0
    return replace(run, static_node_displacement=static)


# ------------------------------------------------------------------------------------ channels
@pytest.mark.parametrize("suffix", [".nc", ".npz"])
@pytest.mark.parametrize("channels", [["deck"], ["wheel_forces", "vehicles"], ["contact", "iteration"], []])
def test_a_subset_of_history_groups_round_trips(tmp_path, run, suffix, channels):
    """The groups asked for come back bit for bit, the others are None and named in
    omitted_histories; what is always kept (axes, static forces, labels, metadata) is there."""
    back = Result.load(run.save(tmp_path / f"part{suffix}", channels=channels))
    assert back.omitted_histories == tuple(g for g in HISTORY_GROUPS if g not in channels)
    assert back.history_groups == tuple(g for g in HISTORY_GROUPS if g in channels)
    for group, names in GROUP_ARRAYS.items():
        for name in names:
            if group in channels:
                assert_bits_equal(getattr(back, name), getattr(run, name), name)
            else:
                assert getattr(back, name) is None, name
    for name in ALWAYS:
        assert_bits_equal(getattr(back, name), getattr(run, name), name)
    for vb, vr in zip(back.vehicles, run.vehicles, strict=True):
        assert vb.name == vr.name and vb.dof_labels == vr.dof_labels
        assert_bits_equal(vb.floor_points, vr.floor_points, "floor points")
        for key in ("u", "v", "a", "floor_accelerations"):
            if "vehicles" in channels:
                assert_bits_equal(getattr(vb, key), getattr(vr, key), key)
            else:
                assert getattr(vb, key) is None, key
    assert back.iteration.passes == run.iteration.passes and back.iteration.converged == run.iteration.converged
    assert back.iteration.force_residual == (run.iteration.force_residual if "iteration" in channels else [])
    assert back.metadata == run.metadata and back.record_nodes == run.record_nodes
    assert back.n_wheelsets == run.n_wheelsets


def test_a_partial_result_written_again_keeps_what_it_has(tmp_path, run):
    """Saving a Result read from a partial file with every group asked for writes what it holds
    and still names the groups it lacks."""
    part = Result.load(run.save(tmp_path / "deck.nc", channels=["deck"]))
    again = Result.load(part.save(tmp_path / "again.npz"))
    assert again.omitted_histories == part.omitted_histories
    assert_bits_equal(again.node_displacement, run.node_displacement, "node_displacement")


def test_views_of_a_missing_group_say_the_file_does_not_hold_it(tmp_path, run):
    back = Result.load(run.save(tmp_path / "deck.nc", channels="deck"))
    for view in (lambda: back.force("P_left"), lambda: back.dynamic_forces, lambda: back.deck("z")):
        with pytest.raises(InputError, match=r"the results file holds no (wheel_forces|contact) histories"):
            view()


def test_checks_of_a_missing_group_are_not_evaluated(tmp_path, run):
    """A check reading a group the file does not hold is listed as not evaluated with that reason
    (never a crash, never a pass); the checks of the groups kept give the values of the whole run."""
    full = check_result(run)
    back = Result.load(run.save(tmp_path / "forces.nc", channels=["wheel_forces"]))
    report = check_result(back)
    kept = {r.name: r.value for r in report.rows}
    assert kept and all(name in ("derailment_factor", "wheel_unloading", "wheelset_lateral_force", "contact_loss")
                        for name in kept)
    assert kept == {r.name: r.value for r in full.rows if r.name in kept}
    assert "holds no vehicles histories" in report.skipped["car_body_acceleration_vertical"]
    assert not report.passed
    none = check_result(Result.load(run.save(tmp_path / "none.nc", channels=[])))
    assert not none.rows and not none.passed
    assert all("the results file holds no" in why for name, why in none.skipped.items() if name != "iteration")


def test_unknown_channels_and_precision_are_refused(tmp_path, run):
    with pytest.raises(InputError, match=r"unknown history group\(s\) 'nodes'.*deck, wheel_forces"):
        run.save(tmp_path / "x.nc", channels=["deck", "nodes"])
    with pytest.raises(InputError, match="precision: expected one of float64, float32"):
        run.save(tmp_path / "x.npz", precision="float16")
    with pytest.raises(InputError, match="to_dataframe: group 'vehicles'"):
        run.to_dataframe("vehicles")
    assert list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------------------------ precision
@pytest.mark.parametrize("suffix", [".nc", ".npz"])
def test_float32_histories_are_flagged_and_load_as_float64(tmp_path, run, suffix):
    """float32 storage: the file says so, the histories are the float32 roundings of the run's
    (loaded back as float64 arrays), the axes and static forces stay float64 bit for bit."""
    r = finite(run)
    path = r.save(tmp_path / f"single{suffix}", precision="float32")
    back = Result.load(path)
    assert back.history_precision == "float32"
    for name in GROUP_ARRAYS["deck"] + ("forces", "deck_motion", "rail_excitation"):
        value = getattr(back, name)
        assert value.dtype == np.float64, name
        np.testing.assert_array_equal(value, getattr(r, name).astype(np.float32).astype(np.float64), name)
    for vb, vr in zip(back.vehicles, r.vehicles):
        np.testing.assert_array_equal(vb.a, vr.a.astype(np.float32).astype(np.float64))
    for name in ALWAYS:
        assert_bits_equal(getattr(back, name), getattr(r, name), name)
    if suffix == ".nc":
        with h5py.File(path, "r") as f:
            assert f.attrs["precision"] == "float32"
            assert f["forces"].dtype == np.float32 and f["time"].dtype == np.float64
    else:
        with np.load(path) as data:
            assert json.loads(bytes(data["header"]))["attrs"]["precision"] == "float32"
            assert data["forces"].dtype == np.float32
    # half the bytes of the histories: the file is well under the float64 one
    assert path.stat().st_size < 0.6 * r.save(tmp_path / f"double{suffix}").stat().st_size
    # written again at float64, the file still says the values are float32 roundings
    assert Result.load(back.save(tmp_path / f"again{suffix}")).history_precision == "float32"


def test_float32_refuses_values_beyond_its_range(tmp_path, run):
    """The synthetic static displacement holds 1.8e308: float32 would store inf, so it is refused."""
    with pytest.raises(InputError, match="static_node_displacement holds values beyond float32's range"):
        run.save(tmp_path / "x.nc", precision="float32")


# ------------------------------------------------------------------------------------ compression
@pytest.mark.parametrize("suffix", [".nc", ".npz"])
def test_files_are_uncompressed_unless_asked(tmp_path, run, suffix):
    plain = run.save(tmp_path / f"plain{suffix}")
    packed = run.save(tmp_path / f"packed{suffix}", compress=True)
    assert packed.stat().st_size < 0.9 * plain.stat().st_size  # measured ~0.7 on this irregular track
    assert_same_result(Result.load(packed), run)
    if suffix == ".nc":
        with h5py.File(plain, "r") as f:
            assert f["forces"].compression is None and f["forces"].chunks is None
        with h5py.File(packed, "r") as f:
            assert f["forces"].compression == "gzip" and f["forces"].fletcher32


def test_netcdf4_conventions_of_the_writer(tmp_path, run):
    """What NetCDF-C looks for: dimension ids on the scales, coordinates ids on the variables,
    creation order tracked, _NCProperties; a dimension without a coordinate variable as a phony
    scale; non-dimension coordinates named in the root attribute 'coordinates'."""
    path = run.save(tmp_path / "run.nc")
    with h5py.File(path, "r") as f:
        assert f.attrs["_NCProperties"].startswith(b"version=2,")
        ids = {name: int(f[name].attrs["_Netcdf4Dimid"]) for name in ("time", "wheelset", "wheel_force")}
        assert len(set(ids.values())) == 3
        assert f["forces"].attrs["_Netcdf4Coordinates"].tolist() == [ids["time"], ids["wheelset"], ids["wheel_force"]]
        assert f["iteration_update"].attrs["NAME"].startswith(b"This is a netCDF dimension but not a netCDF variable.")
        assert set(f.attrs["coordinates"].split()) >= {"wheelset_vehicle", "vehicle_name"}
        assert f["/"].id.get_create_plist().get_link_creation_order() != 0  # tracked (and indexed)
        assert f["forces"].id.get_create_plist().get_attr_creation_order() != 0
    ds = xr.open_dataset(path, engine="h5netcdf")
    assert "wheelset_vehicle" in ds.coords and "iteration_update" not in ds.variables
    ds.close()


def test_datasets_with_booleans_and_strings(tmp_path):
    """write_dataset_atomic of a sweep-like Dataset: booleans come back as booleans (int8 with
    dtype = "bool", as xarray encodes them), strings as strings, NaN and ints as they are."""
    ds = xr.Dataset({"passed": ("speed", np.array([True, False, True])),
                     "governing_train": ("speed", np.array(["a1", "a10", "a3"])),
                     "count": ("speed", np.array([1, 2, 3], dtype=np.int32)),
                     "value": (("train", "speed"), np.array([[1.0, np.nan, 2.0]]))},
                    coords={"speed": [50.0, 60.0, 70.0], "train": ["hslm_a1"]})
    back = read_dataset(write_dataset_atomic(ds, tmp_path / "sweep.nc"))
    assert back.passed.dtype == bool and back.passed.values.tolist() == [True, False, True]
    assert [str(s) for s in back.governing_train.values] == ["a1", "a10", "a3"]
    assert back["count"].dtype == np.int32 and [str(t) for t in back.train.values] == ["hslm_a1"]
    assert_bits_equal(back.value.values, ds.value.values, "value")


# ------------------------------------------------------------------------------------ scenarios
GIRDER = """
name = "girder"
[bridge]
spans = ["20 m", "20 m"]
elements_per_span = 8
[bridge.section]
E = "30 GPa"
nu = 0.2
A = "5 m^2"
Iy = "3 m^4"
Iz = "20 m^4"
J = "5 m^4"
rho = "2500 kg/m^3"
[train]
library = "hslm_a1"
moving_forces = true
[analysis]
speed_kmh = 200
approach = "1 m"
tail = "0.1 s"
[output]
"""


def girder(tmp_path, output: str = ""):
    path = tmp_path / "girder.toml"
    path.write_text(GIRDER + textwrap.dedent(output))
    return load_scenario(path)


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    return girder(tmp_path_factory.mktemp("girder")).run(200 / 3.6)


def test_record_deck_is_the_default_and_records_every_deck_node(tmp_path, default_run):
    """Two spans of 8 elements: 18 girder nodes (9 per span, the joint twice), all on the track line."""
    scenario = girder(tmp_path)
    assert scenario.output.record == "deck"
    assert default_run.record_nodes == scenario.deck_nodes() and len(default_run.record_nodes) == 18
    assert default_run.node_displacement.shape[1] == 18


def test_record_none_records_only_record_nodes_and_deck_checks_say_why(tmp_path, default_run):
    scenario = girder(tmp_path, 'record = "none"\nrecord_nodes = [4]')
    result = scenario.run(200 / 3.6)
    assert result.record_nodes == [4]
    assert_bits_equal(result.node_displacement[:, 0], default_run.node_displacement[:, 4], "node 4")
    bare = girder(tmp_path, 'record = "none"').run(200 / 3.6)
    assert bare.record_nodes == [] and (bare.node_displacement is None or not bare.node_displacement.size)
    report = check_result(bare)
    assert "no recorded bridge nodes" in report.skipped["deck_acceleration"]
    assert '[output] record = "deck"' in report.skipped["deck_acceleration"]


def test_record_list_records_those_nodes_and_deck_checks_see_them(tmp_path, default_run):
    """The mid-span nodes only: the deflection check sees the same peak as the full record (the
    peak of a simply supported span under these loads is at mid-span)... of those nodes."""
    result = girder(tmp_path, "record = [4, 13, 2]").run(200 / 3.6)
    assert result.record_nodes == [4, 13, 2]
    cols = [default_run.record_nodes.index(n) for n in (4, 13, 2)]
    assert_bits_equal(result.node_displacement, default_run.node_displacement[:, cols], "listed nodes")
    rows = {r.name: r for r in check_result(result).rows}
    expected = np.max(-default_run.node_displacement[:, cols, 2])
    assert rows["deck_displacement"].value == pytest.approx(expected, rel=ROUND_OFF)  # same numbers, max of them


@pytest.mark.parametrize("output,key,message", [
    ('record = "all"', "output.record", 'expected "deck", "none" or a list of node indices'),
    ("record = [3, 3]", "output.record[1]", "listed twice"),
    ("record = [3, 300]", "output.record[1]", "node 300 does not exist"),
    ('channels = ["deck", "nodes"]', "output.channels[1]", "expected one of 'deck'"),
    ('channels = ["deck", "deck"]', "output.channels[1]", "listed twice"),
    ('precision = "float16"', "output.precision", "float32"),
    ('compress = "yes"', "output.compress", ""),
    ('histories = "some"', "output.histories", "governing"),
    ("history_speeds_kmh = [200, 200.001]", "output.history_speeds_kmh[1]", "listed twice"),
    ("history_speeds_kmh = [-5]", "output.history_speeds_kmh[0]", ""),
])
def test_bad_output_keys_name_the_key(tmp_path, output, key, message):
    with pytest.raises(ScenarioError) as err:
        girder(tmp_path, output)
    assert f"{key}:" in str(err.value) and message in str(err.value) and "girder.toml" in str(err.value)


def test_output_keys_reach_the_results_file_of_trainbridge_run(tmp_path, capsys):
    path = tmp_path / "girder.toml"
    path.write_text(GIRDER + 'channels = ["deck"]\nprecision = "float32"\nhistory_speeds_kmh = [200]\n')
    scenario = load_scenario(path)
    assert scenario.output.save_options == {"compress": False, "channels": ["deck"], "precision": "float32"}
    assert scenario.output.history_speeds == pytest.approx((200 / 3.6,))
    assert main(["run", str(path), "-o", str(tmp_path / "run.nc"), "-q"]) == 0
    err = capsys.readouterr().err
    assert "wall time set-up" in err and "simulation" in err and "file" in err
    back = Result.load(tmp_path / "run.nc")
    assert back.history_precision == "float32" and back.omitted_histories == tuple(g for g in HISTORY_GROUPS
                                                                                    if g != "deck")
    assert back.node_displacement.dtype == np.float64 and back.forces is None
    # the estimate of the file (info's disk use) counts what these keys keep: the bytes of the
    # arrays; the file adds the labels, attributes and metadata (tens of kB here)
    estimate = scenario.memory_estimate(200 / 3.6)["file"]
    arrays = (back.time.nbytes + back.wheelset_position.nbytes
              + sum(getattr(back, n).nbytes // 2 for n in GROUP_ARRAYS["deck"]))  # stored float32: half
    assert estimate == arrays
    assert 0 < (tmp_path / "run.nc").stat().st_size - estimate < 200e3


def test_to_dataframe_of_a_moving_force_run_has_the_deck_histories(default_run):
    """A moving-force run has vehicles without DOFs (an empty dimension): the deck frame still has
    one row per sample, node and component."""
    frame = default_run.to_dataframe()
    n, k = default_run.time.size, len(default_run.record_nodes)
    assert len(frame) == n * k * 6
    assert list(frame.index.names) == ["time", "node", "component"]
    np.testing.assert_array_equal(frame["node_displacement"].to_numpy().reshape(n, k, 6),
                                  default_run.node_displacement)
    forces = default_run.to_dataframe("wheel_forces")
    assert len(forces) == n * default_run.n_wheelsets * 4


def test_netcdf_c_reads_the_file(tmp_path, run):
    """The reference NetCDF library (ncdump of netcdf-bin, NetCDF-C) reads the file: dimensions,
    a float32 variable, string labels and the numbers (an independent reader of the format)."""
    import shutil
    import subprocess

    ncdump = shutil.which("ncdump")
    if ncdump is None:
        pytest.skip("ncdump (Debian package netcdf-bin) is not installed")
    path = finite(run).save(tmp_path / "run.nc", channels=["deck", "wheel_forces"], precision="float32")
    header = subprocess.run([ncdump, "-h", str(path)], capture_output=True, text=True, check=True).stdout
    assert f"time = {run.time.size} ;" in header and "float forces(time, wheelset, wheel_force)" in header
    assert 'string :precision = "float32"' in header and "deck_motion" not in header
    data = subprocess.run([ncdump, "-v", "wheel_force,node", str(path)], capture_output=True, text=True,
                          check=True).stdout
    assert 'wheel_force = "P_left", "P_right", "H_left", "H_right" ;' in data
    assert "node = 4, 8, 12 ;" in data


@pytest.mark.slow  # 8 s in the full suite on the loaded 2-core machine (load ~7)
def test_files_written_by_xarray_still_load(tmp_path, run, monkeypatch):
    """Results files of the earlier writer (xarray's h5netcdf engine, compressed: the fallback of
    write_dataset_atomic, forced here) load bit for bit through the h5py reader of Result.load,
    and equal what xarray reads of the same file."""
    from trainbridge import _netcdf

    monkeypatch.setattr(_netcdf, "writable", lambda values: False)
    path = write_dataset_atomic(run.to_dataset(), tmp_path / "xarray.nc", compress=True)
    with h5py.File(path, "r") as f:
        assert f["forces"].compression == "gzip"  # really the xarray writer's file
    back = Result.load(path)
    assert_same_result(back, run)
    assert_same_result(Result.from_dataset(read_dataset(path)), back)
