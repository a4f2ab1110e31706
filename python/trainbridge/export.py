"""``trainbridge export``: a results file or a sweep as CSV, Excel, or the deck's motion for ParaView.

Tables (:mod:`trainbridge.tables`; every number in SI, the unit in the header):

- of a results file: ``histories`` (one row per time step, one column per channel, e.g.
  ``node 8 uz displacement [m]``; load effects too when the result has them), ``peaks`` (every
  index, its value, unit, where and when) and ``checks`` (the check table of ``trainbridge check``
  under the result's own settings);
- of a sweep directory (or its ``envelope.nc``): ``envelope`` (one row per speed), ``peaks``
  (every case's peaks, one row per case and index) and ``checks`` (the envelope's check table).

``--format csv`` writes a directory of ``<table>.csv`` (comma separated, a header row, numbers
with the 17 significant digits that give the stored float64 back exactly); ``--format xlsx`` one
workbook with one sheet per table (openpyxl, the extra ``excel``).

``--format vtk`` / ``xdmf`` write the deck's motion as a time series ParaView opens (meshio, the
extra ``vtk``): the record nodes at their coordinates and the beam elements between them (line
cells), with point data ``displacement`` and ``rotation`` (vectors, m and rad), ``acceleration``
(m s^-2) and, when computed, ``quasi_static_displacement``, every ``--every``-th time step. VTK:
one ``.vtu`` file per step and a ``.pvd`` index with the times; XDMF: one ``.xdmf`` file and its
``.h5`` of the data.

Every file but the XDMF pair is written atomically (a temporary name, then renamed; the XDMF
file names its HDF5 file inside, so meshio writes both in place); a results file that cannot be
read, or that lacks what the export needs, is an :class:`~trainbridge.errors.InputError` naming it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from trainbridge.errors import InputError

FORMATS = ("csv", "xlsx", "vtk", "xdmf")
RESULT_TABLES = ("histories", "peaks", "checks")
SWEEP_TABLES = ("envelope", "peaks", "checks")
TABLES = ("histories", "peaks", "checks", "envelope")
#: Excel's sheet limits (rows with the header, columns with the index).
EXCEL_ROWS, EXCEL_COLUMNS = 1_048_576, 16_384
_FLOAT_FORMAT = "%.17g"  # 17 significant digits: every float64 read back exactly


def export(source, fmt: str, output=None, *, what=None, every: int = 1) -> list[Path]:
    """Export ``source`` (a results file, a sweep directory or an ``envelope.nc``) in ``fmt``
    (:data:`FORMATS`) to ``output`` (default beside the source); ``what``: the tables
    (:data:`TABLES`; None: all the source has; not for vtk/xdmf); ``every``: every N-th time
    step (histories, vtk, xdmf). Returns the paths written."""
    from trainbridge.tables import checked_stride

    source = Path(source)
    if fmt not in FORMATS:
        raise InputError(f"--format {fmt!r}: expected one of {', '.join(FORMATS)}")
    every = checked_stride(every)
    if not source.exists():
        raise InputError(f"{source}: no such file or directory")
    sweep = source.is_dir() or is_envelope(source)
    if fmt in ("vtk", "xdmf"):
        if sweep:
            raise InputError(f"{source}: a sweep holds no histories; export one case's results file with "
                             f"--format {fmt}")
        if what:
            raise InputError(f"--what: not for --format {fmt} (it writes the deck's motion)")
        result = _load(source)
        writer = write_vtk if fmt == "vtk" else write_xdmf
        return writer(result, output or _default_output(source, fmt), every=every, source=source)
    tables = table_frames(source, what, every=every)
    out = Path(output) if output is not None else _default_output(source, fmt)
    return write_csv(tables, out) if fmt == "csv" else [write_xlsx(tables, out)]


def table_frames(source, what=None, *, every: int = 1) -> dict:
    """name -> :class:`pandas.DataFrame` of the tables ``what`` (None: all) of a results file or a sweep."""
    from trainbridge import tables

    source = Path(source)
    sweep = source.is_dir() or is_envelope(source)
    available = SWEEP_TABLES if sweep else RESULT_TABLES
    names = list(available) if not what else ([what] if isinstance(what, str) else list(what))
    for name in names:
        if name not in TABLES:
            raise InputError(f"--what {name!r}: expected some of {', '.join(TABLES)}")
        if name not in available:
            kind = "a sweep" if sweep else "a results file"
            raise InputError(f"{source}: {kind} has no {name} table; it has {', '.join(available)}")
    frames = {}
    if sweep:
        from trainbridge.sweep.check import check_sweep
        from trainbridge.results import read_dataset
        from trainbridge.sweep.dataset import SWEEP_DATASET
        from trainbridge.sweep.envelope import ENVELOPE

        directory = source if source.is_dir() else source.parent
        envelope_path = source if not source.is_dir() else directory / ENVELOPE
        for name in names:
            if name == "envelope":
                frames[name] = tables.envelope_frame(_read(envelope_path, read_dataset))
            elif name == "peaks":
                frames[name] = tables.sweep_peaks_frame(_read(directory / SWEEP_DATASET, read_dataset))
            else:
                frames[name] = tables.checks_frame(check_sweep(source))
        return frames
    result = _load(source)
    for name in names:
        if name == "histories":
            frames[name] = tables.history_frame(result, every=every).reset_index()
        elif name == "peaks":
            frames[name] = tables.peaks_frame(result)
        else:
            from trainbridge.indices import check_result

            frames[name] = tables.checks_frame(check_result(result))
    return frames


def write_csv(frames: dict, directory) -> list[Path]:
    """Each frame as ``<directory>/<name>.csv`` (created), written atomically; returns the paths."""
    from trainbridge._files import write_atomic

    directory = Path(directory)
    if directory.exists() and not directory.is_dir():
        raise InputError(f"{directory}: exists and is not a directory (csv writes one file per table there)")
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name, frame in frames.items():
        written.append(write_atomic(directory / f"{name}.csv",
                                     lambda tmp, f=frame: f.to_csv(tmp, index=False, float_format=_FLOAT_FORMAT)))
    return written


def write_xlsx(frames: dict, path) -> Path:
    """All frames in one workbook ``path`` (``.xlsx``), one sheet per frame, atomically."""
    import pandas as pd

    from trainbridge._files import write_atomic

    path = Path(path)
    if path.suffix.lower() != ".xlsx":
        raise InputError(f"{path}: an Excel workbook ends in .xlsx")
    try:
        import openpyxl  # noqa: F401 - the writer pandas uses: its absence said here, not deep in pandas
    except ImportError:
        raise InputError("--format xlsx needs openpyxl, which is not installed; pip install "
                         "'trainbridge[excel]'") from None
    for name, frame in frames.items():
        if len(frame) + 1 > EXCEL_ROWS or frame.shape[1] > EXCEL_COLUMNS:
            raise InputError(f"{path}: the {name} table has {len(frame)} rows and {frame.shape[1]} columns, more "
                             f"than an Excel sheet holds ({EXCEL_ROWS} x {EXCEL_COLUMNS}); use --every N or "
                             "--format csv")

    def write(tmp):
        with pd.ExcelWriter(tmp, engine="openpyxl") as book:
            for name, frame in frames.items():
                frame.to_excel(book, sheet_name=name[:31], index=False)

    return write_atomic(path, write)


# ------------------------------------------------------------------------------- ParaView
def deck_mesh(result, source="result"):
    """``(points (n, 3) [m], line cells (m, 2), record columns (n,))`` of the record nodes of
    ``result`` that lie on its stored mesh: the points in record order (a node recorded twice
    once), the cells the beam elements with both ends recorded."""
    if result.mesh_nodes is None:
        raise InputError(f"{source}: the results file holds no bridge mesh (node coordinates and elements; "
                         "written by an older trainbridge or for a bridge without coordinates): run the case again")
    result.require_history("deck", f"{source}: the deck's motion")
    if result.node_displacement is None or not len(result.record_nodes):
        raise InputError(f"{source}: the result has no record nodes, so no deck motion to export")
    nodes = np.asarray(result.mesh_nodes, dtype=float)
    columns, seen = [], {}
    for k, node in enumerate(result.record_nodes):
        if 0 <= int(node) < len(nodes) and int(node) not in seen:
            seen[int(node)] = len(columns)
            columns.append(k)
    if not columns:
        raise InputError(f"{source}: no record node lies on the stored mesh")
    ids = np.array([int(result.record_nodes[k]) for k in columns])
    elements = np.asarray(result.mesh_elements if result.mesh_elements is not None else np.zeros((0, 2)), dtype=int)
    keep = np.array([int(i) in seen and int(j) in seen for i, j in elements], dtype=bool) if elements.size \
        else np.zeros(0, dtype=bool)
    cells = np.array([[seen[int(i)], seen[int(j)]] for i, j in elements[keep]], dtype=np.int64).reshape(-1, 2)
    return nodes[ids], cells, np.array(columns, dtype=int)


def _point_data(result, columns, step):
    data = {"displacement": result.node_displacement[step][columns, :3],
            "rotation": result.node_displacement[step][columns, 3:]}
    if result.node_acceleration is not None:
        data["acceleration"] = result.node_acceleration[step][columns, :3]
    if result.static_node_displacement is not None:
        data["quasi_static_displacement"] = result.static_node_displacement[step][columns, :3]
    return {name: np.ascontiguousarray(values, dtype=np.float64) for name, values in data.items()}


def write_vtk(result, output, *, every: int = 1, source="result") -> list[Path]:
    """A ``.vtu`` file per exported step and the ``.pvd`` index (``output``: the ``.pvd`` path, or a
    directory that gets ``deck.pvd``); returns the index path and the step files."""
    meshio = _meshio()
    from trainbridge._files import write_atomic

    points, cells, columns = deck_mesh(result, source)
    output = Path(output)
    index = output if output.suffix.lower() == ".pvd" else output / "deck.pvd"
    index.parent.mkdir(parents=True, exist_ok=True)
    steps = range(0, len(result.time), every)
    written, entries = [], []
    for n, step in enumerate(steps):
        name = f"{index.stem}_{n:06d}.vtu"
        mesh = meshio.Mesh(points, [("line", cells)], point_data=_point_data(result, columns, step))
        written.append(write_atomic(index.parent / name,
                                     lambda tmp, m=mesh: meshio.write(tmp, m, file_format="vtu")))
        entries.append(f'    <DataSet timestep="{float(result.time[step])!r}" group="" part="0" file="{name}"/>')
    text = ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">\n'
            "  <Collection>\n" + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")
    write_atomic(index, lambda tmp: Path(tmp).write_text(text, encoding="utf-8"))
    return [index] + written


def write_xdmf(result, output, *, every: int = 1, source="result") -> list[Path]:
    """One XDMF time series (``output``: the ``.xdmf`` path, or a directory that gets ``deck.xdmf``)
    with its HDF5 data file beside it; returns both paths."""
    meshio = _meshio()

    points, cells, columns = deck_mesh(result, source)
    output = Path(output)
    path = output if output.suffix.lower() == ".xdmf" else output / "deck.xdmf"
    path.parent.mkdir(parents=True, exist_ok=True)
    import contextlib

    # meshio 5.3 opens the data file <stem>.h5 relative to the working directory (and names it so in
    # the XDMF file, which readers resolve beside the XDMF file): write from the XDMF file's directory
    with contextlib.chdir(path.parent), meshio.xdmf.TimeSeriesWriter(path.name) as writer:
        writer.write_points_cells(points, [("line", cells)])
        for step in range(0, len(result.time), every):
            writer.write_data(float(result.time[step]), point_data=_point_data(result, columns, step))
    return [path, path.with_suffix(".h5")]


# ------------------------------------------------------------------------------- helpers
def _meshio():
    try:
        import meshio
    except ImportError:
        raise InputError("--format vtk/xdmf needs meshio, which is not installed; pip install "
                         "'trainbridge[vtk]'") from None
    return meshio


def _load(path: Path):
    from trainbridge.results import Result

    return Result.load(path)  # an unreadable or foreign file: an InputError naming it


def _read(path: Path, reader):
    if not path.is_file():
        raise InputError(f"{path}: no such file (is {path.parent} a finished sweep directory?)")
    return reader(path)


def is_envelope(path: Path) -> bool:
    from trainbridge.sweep.envelope import is_envelope  # the sweep's test of its own file

    return is_envelope(path)


def _default_output(source: Path, fmt: str) -> Path:
    if source.is_dir():
        return source / ("export" if fmt == "csv" else "sweep.xlsx")
    stem = source.with_suffix("")
    return {"csv": Path(f"{stem}-export"), "xlsx": stem.with_suffix(".xlsx"), "vtk": Path(f"{stem}-vtk"),
            "xdmf": stem.with_suffix(".xdmf")}[fmt]


__all__ = ["FORMATS", "TABLES", "deck_mesh", "export", "table_frames", "write_csv", "write_vtk", "write_xdmf",
           "write_xlsx"]
