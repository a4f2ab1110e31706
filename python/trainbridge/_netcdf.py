"""A NetCDF4 writer on h5py: labelled arrays to a NetCDF4/HDF5 file at about the cost of copying them.

Why not ``xarray.Dataset.to_netcdf``: measured on one 8-car ICE3 run over 3 x 32 m girders
(73 variables, 45 dimensions, 120 MB of float64 histories; bench/README.md "Writing results"),
xarray's h5netcdf engine spent 2.7 s in its per-variable and per-dimension bookkeeping against
0.23 s writing the data, and its first call in a process imports ``dask.distributed`` (1.5 s) to
ask for a dask scheduler; h5py writing the same layout takes about the time of ``arr.tobytes()``
of the same arrays.

The layout is the one NetCDF4 (and xarray's h5netcdf engine) writes and reads: every dimension a
dimension scale (its coordinate variable, or for a dimension without one an empty ``>f4`` scale
named ``"This is a netCDF dimension but not a netCDF variable.<length>"``), ``_Netcdf4Dimid`` on
the scales and ``_Netcdf4Coordinates`` on the variables, creation order tracked (NetCDF-C asks for
it), ``_NCProperties`` on the root, non-dimension coordinates named in the root attribute
``coordinates`` (the CF way, which xarray decodes), booleans as int8 with ``dtype = "bool"`` (as
xarray encodes them), strings as variable-length UTF-8, no fill values. Reading stays with xarray
(:func:`trainbridge.results.read_dataset`).
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from trainbridge.errors import InputError

NOT_A_VARIABLE = "This is a netCDF dimension but not a netCDF variable."
#: zlib level 1 with the shuffle filter and a Fletcher-32 checksum per chunk (``compress=True``);
#: see trainbridge.results.COMPRESSION for the measurement behind the choice.
H5_COMPRESSION = {"compression": "gzip", "compression_opts": 1, "shuffle": True, "fletcher32": True}
COMPRESS_MIN_BYTES = 4096  # smaller variables stay contiguous and unfiltered: chunking costs more than it saves

#: One variable: (dimension names, values, attributes).
Variable = tuple[tuple[str, ...], np.ndarray, Mapping[str, Any]]


def writable(values: np.ndarray) -> bool:
    """Whether :func:`write_netcdf4` stores an array of this kind (numbers, booleans, strings)."""
    if values.dtype.kind in "fiubUS":
        return True
    return values.dtype.kind == "O" and all(isinstance(v, str) for v in values.reshape(-1))


def dimension_sizes(variables: Mapping[str, Variable]) -> dict[str, int]:
    """The length of every dimension, in the order of first use; InputError when variables disagree."""
    sizes: dict[str, int] = {}
    for name, (dims, values, _) in variables.items():
        if len(dims) != np.ndim(values):
            raise InputError(f"variable {name!r}: {np.ndim(values)}-dimensional values on dimensions {tuple(dims)}")
        for dim, n in zip(dims, np.shape(values)):
            if sizes.setdefault(dim, int(n)) != n:
                raise InputError(f"inconsistent array shapes: dimension {dim!r} has length {sizes[dim]} in one "
                                 f"variable and {n} in {name!r}")
    return sizes


def write_netcdf4(path: Path, variables: Mapping[str, Variable], attrs: Mapping[str, Any], *,
                  coordinates: tuple[str, ...] = (), compress: bool = False, version: str = "") -> None:
    """Write ``variables`` (name -> (dims, values, attrs)) and the root ``attrs`` to ``path``.

    A variable named like its only dimension is that dimension's coordinate. ``coordinates``:
    the other coordinate variables. Attribute values must be strings, numbers, flat lists of
    one of them or 1-D numeric arrays (:func:`trainbridge.results.write_dataset_atomic` encodes
    the rest as JSON before). ``compress``: variables of numbers of 4 KiB or more chunked and
    compressed (:data:`H5_COMPRESSION`).
    """
    import h5py

    sizes = dimension_sizes(variables)
    dim_ids = {dim: k for k, dim in enumerate(sizes)}
    string = h5py.string_dtype("utf-8")
    with _h5_file(path) as f:

        def create(name: str, values: np.ndarray):
            values = np.asarray(values)
            if values.dtype.kind in "UO":
                return f.create_dataset(name, data=values.astype(object), dtype=string, track_order=True)
            if values.dtype.kind == "S":
                return f.create_dataset(name, data=values, track_order=True)
            if values.dtype.kind == "b":
                values = values.astype(np.int8)
            options = H5_COMPRESSION if compress and values.nbytes >= COMPRESS_MIN_BYTES else {}
            return f.create_dataset(name, data=values, track_order=True, **options)

        scales = {}
        for dim, n in sizes.items():  # the scales first: variables attach to them
            if dim in variables and tuple(variables[dim][0]) == (dim,):
                scale = create(dim, variables[dim][1])
                scale.make_scale(dim)
            else:
                scale = f.create_dataset(dim, shape=(n,), dtype=">f4", track_order=True,
                                         **({"maxshape": (None,)} if n == 0 else {}))
                scale.make_scale(f"{NOT_A_VARIABLE}{n:10d}")
            scale.attrs["_Netcdf4Dimid"] = np.int32(dim_ids[dim])
            scales[dim] = scale
        for name, (dims, values, var_attrs) in variables.items():
            dset = scales[name] if name in scales and tuple(dims) == (name,) else create(name, values)
            for axis, dim in enumerate(dims):
                if dset is not scales[dim]:
                    dset.dims[axis].attach_scale(scales[dim])
            if dims:
                dset.attrs["_Netcdf4Coordinates"] = np.array([dim_ids[d] for d in dims], dtype=np.int32)
            if np.asarray(values).dtype.kind == "b":
                dset.attrs["dtype"] = "bool"
            for key, value in var_attrs.items():
                _set_attribute(dset.attrs, key, value, string)
        for key, value in attrs.items():
            _set_attribute(f.attrs, key, value, string)
        if coordinates:
            f.attrs["coordinates"] = " ".join(coordinates)
        properties = f"version=2,trainbridge={version},hdf5={h5py.version.hdf5_version},h5py={h5py.__version__}"
        f.attrs["_NCProperties"] = np.array(properties, dtype=h5py.string_dtype("ascii", len(properties)))


@contextlib.contextmanager
def _h5_file(path: Path):
    """``h5py.File(path, "w")``, flushed and closed at the end; when writing fails (a full disk)
    the file's bytes are released (truncated to 0) before it is closed, so that HDF5 can close it:
    a file that HDF5 cannot flush stays open in the library and crashes the process (a
    segmentation fault when its objects are freed). The caller removes the file."""
    import h5py

    f = h5py.File(path, "w", track_order=True)
    try:
        yield f
        f.flush()
    except BaseException:
        _abandon(f)
        raise
    try:
        f.close()
    except BaseException:
        _abandon(f)
        raise


def _abandon(f) -> None:
    try:
        os.ftruncate(f.id.get_vfd_handle(), 0)  # the space back: HDF5's close can write its metadata
    except Exception:  # noqa: BLE001 - closed already, or no POSIX descriptor
        pass
    try:
        f.close()
    except Exception:  # noqa: BLE001 - the error that got us here is the one raised
        pass


def _set_attribute(attrs, key: str, value, string) -> None:
    if isinstance(value, (list, tuple)) and value and all(isinstance(v, str) for v in value):
        attrs.create(key, np.array(value, dtype=object), dtype=string)
    elif isinstance(value, np.ndarray) and value.dtype.kind == "U":
        attrs.create(key, value.astype(object), dtype=string)
    else:
        attrs[key] = value


__all__ = ["H5_COMPRESSION", "dimension_sizes", "writable", "write_netcdf4"]
