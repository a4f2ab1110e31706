"""Results files written by an earlier version of the package read back as they did then.

The files in tests/results/data/ (and facts.json, what the package read from each of them right
after writing it) were made by make_fixtures.py with the code of the commit named in
tests/results/data/README.md, before the results files were derived from one schema. The facts
are plain hashes of the arrays and JSON of the rest (file_digest.py): independent of the
results-file code under test. A NetCDF file written again today from what was read holds the
same variables, dimensions, attributes and bytes as the old one (only the package version and
the format version may differ): the layout did not change.
"""

import json
from pathlib import Path

import h5py
import numpy as np
import pytest

from results.file_digest import result_facts
from trainbridge.results import Result

DATA = Path(__file__).parent / "data"
FACTS = json.loads((DATA / "facts.json").read_text(encoding="utf-8"))
FILES = sorted(name for name in FACTS if name != "package_version")
#: Root attributes that name the writer, not the content.
WRITER_ATTRIBUTES = {"trainbridge_version", "_NCProperties", "format_version"}


def test_the_fixtures_cover_the_cases():
    """Every case in both formats: ISI with vehicles, a float32 file without the deck and contact
    groups, moving forces with load effects, two trains of which one brakes, a braking train through the
    coupled solver."""
    cases = {name.rsplit(".", 1)[0] for name in FILES}
    assert {f"{case}.{suffix}" for case in cases for suffix in ("nc", "npz")} == set(FILES)
    assert len(cases) == 5
    assert FACTS["two_trains_braking.nc"]["metadata"]["trains"]
    assert FACTS["coupled_braking.nc"]["metadata"]["speed_history"]
    assert FACTS["moving_force_load_effects.npz"]["load_effects"] is not None
    assert FACTS["isi_vehicles_float32_no_deck.npz"]["omitted_histories"] == ["deck", "contact"]


@pytest.mark.parametrize("name", FILES)
def test_an_old_file_reads_as_it_did(name):
    assert result_facts(Result.load(DATA / name)) == FACTS[name]


def _layout(path: Path) -> dict:
    """Every object of an HDF5 file: datasets with dtype, shape, filters, bytes and attributes
    (dimension scales by name), the root attributes but the writer's."""
    out = {}

    def attrs(obj):
        items = {}
        for key, value in obj.attrs.items():
            if key in ("DIMENSION_LIST", "REFERENCE_LIST"):
                continue
            value = np.asarray(value)
            items[key] = (value.dtype.str if value.dtype.kind != "O" else "O", value.tolist())
        return items

    with h5py.File(path, "r") as f:
        out["/"] = {k: v for k, v in attrs(f).items() if k not in WRITER_ATTRIBUTES}
        for name, obj in f.items():
            value = obj[()]
            data = (value.tobytes() if isinstance(value, np.ndarray) and value.dtype.kind != "O"
                    else repr(np.asarray(value).tolist()))
            out[name] = {"dtype": str(obj.dtype), "shape": obj.shape, "filters": (obj.compression, obj.shuffle,
                                                                                   obj.fletcher32),
                         "dims": [[d.name for d in obj.dims[i].values()] for i in range(obj.ndim)],
                         "attrs": attrs(obj), "data": data}
    return out


@pytest.mark.parametrize("name", [n for n in FILES if n.endswith(".nc")])
def test_an_old_netcdf_file_is_written_again_the_same(name, tmp_path):
    old = DATA / name
    with h5py.File(old, "r") as f:
        precision = f.attrs["precision"]
        compress = f["time"].compression is not None or any(
            obj.compression is not None for obj in f.values() if isinstance(obj, h5py.Dataset))
    new = Result.load(old).save(tmp_path / name, precision=precision, compress=compress)
    before, after = _layout(old), _layout(new)
    assert sorted(after) == sorted(before)
    for key in before:
        assert after[key] == before[key], key
