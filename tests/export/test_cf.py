"""Results files and sweep datasets that follow the CF conventions (CF-1.10): a ``Conventions``
attribute, one ``units`` per numeric variable that both UDUNITS-2 (the unit library CF names; its
``udunits2`` program from Debian's udunits-bin) and pint parse, ``standard_name = "time"``, and the
bridge's node coordinates and element connectivity stored (checked against the girder's geometry in
closed form: two 20 m spans of 8 elements, nodes every 2.5 m on the x axis). Older files, which
kept a variable's several units in ``units_by_<dim>``, still load."""

import shutil
import subprocess

import numpy as np
import pint
import pytest

from trainbridge._cf import cf_unit
from trainbridge.results import Result, read_dataset, write_dataset_atomic

from .conftest import ELEMENTS_PER_SPAN, SPANS
from tolerances import ROUND_OFF

UDUNITS = shutil.which("udunits2")
_REGISTRY = pint.UnitRegistry()


def udunits_parses(unit: str) -> bool:
    run = subprocess.run([UDUNITS, "-H", unit, "-W", ""], capture_output=True, text=True, timeout=30)
    return run.returncode == 0 and "recognize" not in run.stderr


def pint_parses(unit: str) -> bool:
    try:
        _REGISTRY.Unit("dimensionless" if unit == "1" else unit)
    except Exception:  # noqa: BLE001 - any pint failure is a unit it does not read
        return False
    return True


def all_units(ds) -> dict[str, str]:
    """name -> units of every variable that has one; a variable of real numbers without one, or
    with several (``units_by_<dim>``), is an error (integers are labels: node ids, numbers, counts)."""
    out = {}
    for name, var in ds.variables.items():
        assert not any(key.startswith("units_by") for key in var.attrs), name
        if var.dtype.kind == "f":
            assert "units" in var.attrs, f"{name} has no units"
        if "units" in var.attrs:
            out[name] = str(var.attrs["units"])
    return out


def assert_units_parse(ds):
    assert UDUNITS is not None, "udunits2 (Debian udunits-bin, in the Makefile's APT_PACKAGES) is not installed"
    units = all_units(ds)
    for unit in sorted(set(units.values())):
        names = [n for n, u in units.items() if u == unit][:3]
        assert pint_parses(unit), f"pint cannot parse {unit!r} ({names})"
        assert udunits_parses(unit), f"UDUNITS-2 cannot parse {unit!r} ({names})"
    return units


def test_units_of_udunits_and_pint_agree_with_the_spellings():
    """The test's own parsers say no to what they must refuse (so that the checks can fail)."""
    assert UDUNITS is not None
    assert not pint_parses("m s-2") and not udunits_parses("meters per fortnight squared")
    for old, new, meaning in (("m/s2", "m s^-2", "meter / second ** 2"), ("-", "1", "dimensionless"),
                              ("m/s", "m s^-1", "meter / second"), ("rad/s2", "rad s^-2", "radian / second ** 2"),
                              ("N", "N", "newton")):
        assert cf_unit(old) == new
        assert _REGISTRY.Unit(new if new != "1" else "dimensionless") == _REGISTRY.Unit(meaning)


@pytest.mark.slow  # 12 s in the full suite on the loaded 2-core machine (load ~7)
@pytest.mark.parametrize("which", ["moving_force_run", "vehicle_run", "load_effect_run"])
def test_results_file_units_parse_with_udunits_and_pint(tmp_path, request, which):
    run = request.getfixturevalue(which)
    ds = read_dataset(run.save(tmp_path / "run.nc"))
    assert ds.attrs["Conventions"] == "CF-1.10"
    assert ds["time"].attrs["standard_name"] == "time" and ds["time"].attrs["units"] == "s"
    units = assert_units_parse(ds)
    assert units["node_acceleration_translation"] == "m s^-2" and units["node_displacement_rotation"] == "rad"
    assert units["deck_motion_roll_dot"] == "rad s^-1" and units["forces"] == "N"
    if run.load_effects is not None:
        assert units["load_effect_bending_moment"] == "N m" and units["static_load_effect_shear_force"] == "N"
        back = Result.load(tmp_path / "run.nc")
        np.testing.assert_array_equal(back.load_effects.values, run.load_effects.values)
        np.testing.assert_array_equal(back.load_effects.static_values, run.load_effects.static_values)


@pytest.mark.slow  # 5 s in the full suite on the loaded 2-core machine (load ~7)
def test_sweep_datasets_units_parse_with_udunits_and_pint(sweep_directory):
    for name in ("sweep.nc", "envelope.nc"):
        ds = read_dataset(sweep_directory / name)
        assert ds.attrs["Conventions"] == "CF-1.10"
        units = assert_units_parse(ds)
        assert units["deck_acceleration"] == "m s^-2" and units["speed"] == "m s^-1"


@pytest.mark.slow  # 6 s in the full suite on the loaded 2-core machine (load ~7)
def test_mesh_is_the_girder(tmp_path, moving_force_run):
    """Node coordinates and connectivity against the girder's geometry: per span nodes at
    x = s0 + 2.5 m k (k = 0 ... 8), each element joining two neighbours 2.5 m apart."""
    run = moving_force_run
    ds = read_dataset(run.save(tmp_path / "run.nc"))
    assert ds["mesh"].attrs["cf_role"] == "mesh_topology" and ds["mesh"].attrs["topology_dimension"] == 1
    x, y, z = (ds[f"mesh_node_{a}"].values for a in "xyz")
    starts = np.cumsum((0.0,) + SPANS[:-1])
    want = np.concatenate([s0 + np.arange(ELEMENTS_PER_SPAN + 1) * L / ELEMENTS_PER_SPAN
                           for s0, L in zip(starts, SPANS)])
    np.testing.assert_allclose(np.sort(x[run.record_nodes]), np.sort(want), rtol=0, atol=ROUND_OFF)  # m, rounding
    np.testing.assert_array_equal(ds["node_x"].values, x[run.record_nodes])
    assert np.all(y[run.record_nodes] == 0.0)
    ends = ds["mesh_element_nodes"].values
    beams = [e for e in ends if np.isclose(abs(x[e[1]] - x[e[0]]), 2.5, rtol=0, atol=ROUND_OFF)]
    assert len(beams) == sum(1 for _ in SPANS) * ELEMENTS_PER_SPAN
    back = Result.load(tmp_path / "run.nc")
    np.testing.assert_array_equal(back.mesh_nodes, run.mesh_nodes)
    np.testing.assert_array_equal(back.mesh_elements, run.mesh_elements)
    npz = Result.load(run.save(tmp_path / "run.npz"))
    np.testing.assert_array_equal(npz.mesh_elements, run.mesh_elements)


def test_ncdump_reads_the_cf_layout(tmp_path, moving_force_run):
    """NetCDF-C's ncdump (netcdf-bin) sees the Conventions, the mesh and the units."""
    ncdump = shutil.which("ncdump")
    assert ncdump is not None, "ncdump (Debian netcdf-bin, in the Makefile's APT_PACKAGES) is not installed"
    header = subprocess.run([ncdump, "-h", str(moving_force_run.save(tmp_path / "run.nc"))], capture_output=True,
                            text=True, timeout=60, check=True).stdout
    assert ':Conventions = "CF-1.10"' in header and 'mesh:cf_role = "mesh_topology"' in header
    assert 'node_acceleration_translation:units = "m s^-2"' in header


def test_older_layout_with_units_by_still_loads(tmp_path, vehicle_run):
    """A file of the earlier layout (one variable per history, its units in units_by_<dim>, m/s2):
    built here from today's dataset by joining the parts back, then loaded bit for bit."""
    from trainbridge.results import DECK_CHANNELS

    ds = vehicle_run.to_dataset()
    old = ds.copy()
    for name in ("deck_motion", "rail_excitation"):
        parts = [f"{name}_{c}" for c in DECK_CHANNELS]
        old[name] = (("time", "wheelset", "deck_channel"), np.stack([ds[p].values for p in parts], axis=-1),
                     {"units_by_deck_channel": ["m", "m/s", "m/s2"] * 3})
        old = old.drop_vars(parts)
    for name in ("node_displacement", "node_acceleration", "static_node_displacement"):
        parts = [f"{name}_translation", f"{name}_rotation"]
        old[name] = (("time", "node", "component"), np.concatenate([ds[p].values for p in parts], axis=-1),
                     {"units_by_component": ["m/s2"] * 6})
        old = old.drop_vars(parts)
    for k, vh in enumerate(vehicle_run.vehicles):
        for key in ("u", "v", "a"):
            old[f"vehicle_{k}_{key}"] = (("time", f"vehicle_{k}_dof"), getattr(vh, key))
            old = old.drop_vars([f"vehicle_{k}_{key}_translation", f"vehicle_{k}_{key}_rotation"])
    old = old.drop_vars([n for n in ("mesh", "mesh_node_x", "mesh_node_y", "mesh_node_z", "mesh_element_nodes",
                                     "node_x", "node_y", "node_z") if n in old.variables])
    old.attrs.pop("Conventions")
    back = Result.load(write_dataset_atomic(old, tmp_path / "older.nc"))
    for name in ("deck_motion", "rail_excitation", "node_displacement", "node_acceleration",
                 "static_node_displacement", "forces"):
        np.testing.assert_array_equal(getattr(back, name), getattr(vehicle_run, name), err_msg=name)
    for a, b in zip(back.vehicles, vehicle_run.vehicles):
        for key in ("u", "v", "a", "floor_accelerations"):
            np.testing.assert_array_equal(getattr(a, key), getattr(b, key), err_msg=key)
    assert back.mesh_nodes is None
