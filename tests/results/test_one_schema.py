"""One schema for both results formats: a Result written as .npz and as NetCDF reads back the same,
and both files hold the same labelled dataset as Result.to_dataset() (the same variables,
dimensions, values bit for bit and attributes), for every kind of run the package makes: ISI with
vehicles (floor points, a synthetic static displacement of NaN, +-inf, -0.0, subnormals), float32
histories without the deck and contact groups, moving forces with load effects, two trains of which
one brakes, a braking train through the coupled solver. The runs are those of tests/results/data
(read from their files of format version 3, so the inputs do not depend on today's solvers)."""

from pathlib import Path

import numpy as np
import pytest

from results.file_digest import result_facts
from trainbridge.results import Result, read_dataset

DATA = Path(__file__).parent / "data"
CASES = sorted(p.stem for p in DATA.glob("*.nc"))


@pytest.fixture(scope="module", params=CASES)
def case(request):
    return request.param, Result.load(DATA / f"{request.param}.nc")


def _comparable(value):
    """Attribute or label values as plain Python: arrays and lists of strings or numbers as lists."""
    if isinstance(value, (np.ndarray, list, tuple)):
        return [_comparable(v) for v in np.asarray(value, dtype=object).reshape(-1).tolist()] \
            if np.ndim(value) else _comparable(np.asarray(value).item())
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.generic):
        return value.item()
    return value


def _dataset_facts(ds) -> dict:
    out = {"attrs": {k: _comparable(v) for k, v in ds.attrs.items() if k != "trainbridge_version"}}
    for name, var in ds.variables.items():
        values = np.asarray(var.values)
        data = (values.tobytes() if values.dtype.kind in "fiub" else [str(v) for v in values.reshape(-1)])
        out[name] = (tuple(var.dims), values.shape, values.dtype.str if values.dtype.kind in "fiub" else "text",
                     data, {k: _comparable(v) for k, v in var.attrs.items()})
    return out


def test_npz_and_netcdf_read_back_the_same_result(case, tmp_path):
    name, result = case
    want = result_facts(result)
    for suffix in (".nc", ".npz"):
        for compress in (False, True):
            back = Result.load(result.save(tmp_path / f"{name}{suffix}", compress=compress))
            assert result_facts(back) == want, (suffix, compress)
    assert result_facts(Result.from_dataset(result.to_dataset())) == want


def test_npz_and_netcdf_hold_the_same_dataset(case, tmp_path):
    """read_dataset of either file is to_dataset(): the same variables with the same dimensions,
    dtypes, bytes and attributes, the same root attributes."""
    name, result = case
    want = _dataset_facts(result.to_dataset())
    for suffix in (".nc", ".npz"):
        got = _dataset_facts(read_dataset(result.save(tmp_path / f"{name}{suffix}")))
        assert sorted(got) == sorted(want), suffix
        for key in want:
            assert got[key] == want[key], (suffix, key)
