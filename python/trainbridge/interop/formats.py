"""One entry point to read and write a :class:`MatrixSet` in any supported format.

Formats (``format=``): ``"matrix_market"`` (``.mtx`` + DOF-map CSV), ``"harwell_boeing"`` (RSA/RUA +
ANSYS ``.mapping``), ``"abaqus"`` (``*MATRIX OUTPUT`` node-DOF text), ``"csv"`` (our own directory)
and ``"netcdf"`` (our own ``.nc`` file). Where the format is not given it is detected from the
files: a ``.nc``/``.h5`` file is NetCDF; a directory by the files in it; a matrix file by its first
lines (``%%MatrixMarket``, a Harwell-Boeing type code on line 3, or five comma-separated fields).
"""

from __future__ import annotations

from pathlib import Path

from trainbridge._files import open_text
from trainbridge.errors import InputError, error_context
from trainbridge.interop import abaqus, harwell_boeing, matrix_market, own_layout
from trainbridge.interop.matrices import MatrixSet, checked_path, unit_scales
from trainbridge.interop.tables import read_dof_map_csv, write_dof_map_csv

FORMATS = ("matrix_market", "harwell_boeing", "abaqus", "csv", "netcdf")
_ALIASES = {"mtx": "matrix_market", "mm": "matrix_market", "mmf": "matrix_market", "hb": "harwell_boeing",
            "hbmat": "harwell_boeing", "rsa": "harwell_boeing", "rua": "harwell_boeing", "nc": "netcdf",
            "own": "csv"}
_ROLE_NAMES = {"k": "K", "stiffness": "K", "m": "M", "mass": "M", "c": "C", "damping": "C"}
NETCDF_SUFFIXES = (".nc", ".nc4", ".h5")
# file names the writers use in a directory, per format and role
FILE_NAMES = {
    "matrix_market": {"K": "K.mtx", "M": "M.mtx", "C": "C.mtx", "dof_map": "dofs.csv"},
    "harwell_boeing": {"K": "K.rsa", "M": "M.rsa", "C": "C.rsa", "dof_map": "K.mapping"},
    "abaqus": {role: f"matrices_{kind}1.mtx" for role, kind in abaqus.FILE_KINDS.items()},
}


def _format_name(format) -> str:
    name = str(format).strip().lower().replace("-", "_").replace(" ", "_")
    name = _ALIASES.get(name, name)
    if name not in FORMATS:
        raise InputError(f"format {format!r}: expected one of {', '.join(FORMATS)}")
    return name


def _sniff(path: Path) -> str:
    """The format of one matrix file by its content."""
    with open_text(path, "matrix file", encoding="ascii", errors="replace") as handle:  # a regular file only
        head = [handle.readline() for _ in range(4)]
    if head[0].startswith("%%MatrixMarket"):
        return "matrix_market"
    if len(head[2]) >= 3 and head[2][0] in "RCPI" and head[2][1] in "SUHZR" and head[2][2] in "AE" \
            and head[2][3:14].strip() == "":
        return "harwell_boeing"
    if abaqus.is_abaqus_text(path):
        return "abaqus"
    if head[0].strip().lower().startswith("row,col,value"):
        return "csv"
    raise InputError(f"{path}: cannot tell the matrix format from the file (not Matrix Market, Harwell-Boeing, "
                     f"Abaqus node-DOF text or row,col,value CSV); give format=")


def _directory_files(directory: Path, format: str | None) -> tuple[str, dict]:
    """(format, {role: path}) of the matrices in a directory."""
    candidates = [format] if format else ["csv", "matrix_market", "harwell_boeing", "abaqus"]
    for name in candidates:
        if name == "csv":
            found = {role: directory / own_layout.CSV_FILES[role] for role in ("K", "M", "C")}
        elif name == "abaqus":
            found = {}
            for role, kind in abaqus.FILE_KINDS.items():
                matches = sorted(directory.glob(f"*_{kind}*.mtx"))
                if len(matches) > 1:
                    names = ", ".join(m.name for m in matches)
                    raise InputError(f"{directory}: {len(matches)} Abaqus {kind} files ({names}); "
                                     f"give the files as {{'K': ..., 'M': ...}}")
                if matches:
                    found[role] = matches[0]
        elif name == "harwell_boeing":
            found = {}
            for role in ("K", "M", "C"):
                for suffix in (".rsa", ".rua", ".hb", ".matrix"):
                    if (directory / f"{role}{suffix}").is_file():
                        found[role] = directory / f"{role}{suffix}"
                        break
        else:
            found = {role: directory / FILE_NAMES[name][role] for role in ("K", "M", "C")}
        found = {role: path for role, path in found.items() if Path(path).is_file()}
        if "K" in found or format:
            return name, found
    raise InputError(f"{directory}: no matrix files found (K.csv, K.mtx, K.rsa or <job>_STIF1.mtx); give the files "
                     f"as {{'K': ..., 'M': ...}} or format=")


def _roles(path_or_paths) -> dict:
    if isinstance(path_or_paths, dict):
        paths = {}
        for key, value in path_or_paths.items():
            role = _ROLE_NAMES.get(str(key).lower())
            if role is None:
                raise InputError(f"matrix files: key {key!r}; expected 'K', 'M' or 'C'")
            paths[role] = Path(value)
        return paths
    paths = [Path(p) for p in path_or_paths]
    named = {abaqus.role_of(p) for p in paths}
    if None not in named and len(named) == len(paths):
        return {abaqus.role_of(p): p for p in paths}
    if not 2 <= len(paths) <= 3:
        raise InputError(f"matrix files: expected (K, M) or (K, M, C), got {len(paths)} paths")
    return dict(zip(("K", "M", "C"), paths))


def read_matrices(path_or_paths, format: str | None = None, dof_map=None, units: str = "SI") -> MatrixSet:
    """Read K, M (and C) with their DOF map, in any supported format.

    - ``path_or_paths``: a directory (the writers' file names, or Abaqus ``<job>_STIF1.mtx`` ...),
      a NetCDF file, a mapping ``{"K": path, "M": path, "C": path}``, or a sequence (K, M[, C]).
    - ``format``: one of ``FORMATS``; detected where not given.
    - ``dof_map``: the DOF-map file (Matrix Market: CSV ``equation,node,dof``; Harwell-Boeing: the
      ANSYS ``.mapping``); by default ``dofs.csv`` (Matrix Market) or ``<K stem>.mapping`` (or the one
      ``*.mapping``) beside the K file. Abaqus files and our own layout carry their DOF map.

    - ``units``: the consistent unit system the files are written in (:data:`UNIT_SYSTEMS`, e.g.
      ``"N-mm-t"``); matrices and node coordinates are converted to SI.

    Nodes (``nodes.csv``) and track lines (``track_lines.csv``) beside the matrices are read too.
    """
    unit_scales(units, str(path_or_paths))
    return _read_matrices(path_or_paths, format, dof_map).in_si(units)


def _read_matrices(path_or_paths, format: str | None, dof_map) -> MatrixSet:
    name = None if format is None else _format_name(format)
    if isinstance(path_or_paths, (str, Path)):
        path = Path(path_or_paths)
        if not path.exists():
            raise InputError(f"{path}: no such file or directory", file=str(path))
        if path.is_file() and (name == "netcdf" or (name is None and path.suffix.lower() in NETCDF_SUFFIXES)):
            _no_dof_map(dof_map, "netcdf", path)
            with error_context(file=str(path)):
                return own_layout.read_netcdf(path)
        if path.is_dir():
            if name == "netcdf":
                raise InputError(f"{path}: a directory; the NetCDF layout is one .nc file", file=str(path))
            with error_context(file=str(path)):
                name, paths = _directory_files(path, name)
                if name == "csv":
                    _no_dof_map(dof_map, name, path)
                    return own_layout.read_csv_directory(path)
        else:
            raise InputError(f"{path}: one matrix file; give K and M as {{'K': ..., 'M': ...}}, a directory or a "
                             f".nc file", file=str(path))
    else:
        paths = _roles(path_or_paths)
    for role in ("K", "M"):
        if role not in paths:
            raise InputError(f"matrix files: {role} is missing (got {', '.join(map(str, paths.values())) or 'none'})")
    for path in paths.values():
        with error_context(file=str(path)):
            checked_path(path, "matrix file")
    with error_context(file=str(paths["K"])):
        name = name or _sniff(paths["K"])
    directory = paths["K"].parent
    if name == "csv":
        dof_source = dof_map or directory / own_layout.CSV_FILES["dofs"]
        with error_context(file=str(dof_source)):
            dofs = read_dof_map_csv(checked_path(dof_source, "DOF map"))
        matrices = {role: _read_file(p, own_layout.read_triplets_csv, len(dofs)) for role, p in paths.items()}
    elif name == "abaqus":
        _no_dof_map(dof_map, name, paths["K"])
        matrices, dofs = abaqus.read_matrices(paths)
        dof_source = None
    else:
        reader = matrix_market if name == "matrix_market" else harwell_boeing
        matrices = {role: _read_file(p, reader.read_matrix) for role, p in paths.items()}
        with error_context(file=str(paths["K"])):  # no DOF map beside K: K's
            dof_source = Path(dof_map) if dof_map is not None else _default_dof_map(name, paths["K"])
        with error_context(file=str(dof_source)):
            dofs = read_dof_map_csv(dof_source) if name == "matrix_market" else harwell_boeing.read_mapping(dof_source)
    _check_sizes(matrices, paths, dofs, dof_source)
    return MatrixSet(**matrices, dofs=dofs, **own_layout.companions(directory), source=str(paths["K"]))


def _read_file(path, reader, *args):
    """``reader(path, *args)``, its errors about ``path`` (context ``file``)."""
    with error_context(file=str(path)):
        return reader(path, *args)


def _no_dof_map(dof_map, name: str, path) -> None:
    if dof_map is not None:
        raise InputError(f"{path}: {name} files carry their own DOF map; dof_map={dof_map!r} is not used",
                         file=str(dof_map))


def _default_dof_map(name: str, k_path: Path) -> Path:
    if name == "matrix_market":
        candidate = k_path.parent / "dofs.csv"
        if not candidate.exists():
            raise InputError(f"{k_path}: Matrix Market files hold no DOF map and {candidate} does not exist; give "
                             f"dof_map= (a CSV equation,node,dof)")
        return candidate
    candidate = k_path.with_suffix(".mapping")
    if candidate.is_file():
        return candidate
    found = sorted(k_path.parent.glob("*.mapping"))
    if len(found) != 1:
        raise InputError(f"{k_path}: no ANSYS mapping file {candidate.name}" +
                         (f" and {len(found)} other *.mapping files" if found else "") + "; give dof_map=")
    return found[0]


def _check_sizes(matrices: dict, paths: dict, dofs, dof_source) -> None:
    n_k = matrices["K"].shape[0]
    for role, matrix in matrices.items():
        if matrix.shape[0] != n_k:
            raise InputError(f"{paths[role]}: {role} has {matrix.shape[0]} equations but K ({paths['K']}) has {n_k}; "
                             f"expected matrices over the same equations", file=str(paths[role]))
    if len(dofs) != n_k:
        raise InputError(f"{dof_source}: the DOF map has {len(dofs)} equations but K ({paths['K']}) has {n_k}; "
                         f"expected one DOF-map row per equation", file=None if dof_source is None else str(dof_source))


def write_matrices(matrix_set: MatrixSet, path, format: str) -> dict:
    """Write a MatrixSet; returns ``{role: path}`` of what was written.

    ``path`` is a directory (created if needed) for the file formats, with the names of
    ``FILE_NAMES`` (our CSV: ``K.csv`` ...), plus ``nodes.csv`` and ``track_lines.csv`` where the set
    has nodes and track lines; for ``"netcdf"`` it is the ``.nc`` file. Values are written to 17
    significant digits (shortest round-trip form in Matrix Market), so they read back exactly.
    """
    name = _format_name(format)
    if not isinstance(matrix_set, MatrixSet):
        raise InputError(f"write_matrices: expected a MatrixSet, got {type(matrix_set).__name__}")
    path = Path(path)
    if name == "netcdf":
        path.parent.mkdir(parents=True, exist_ok=True)
        return {"netcdf": own_layout.write_netcdf(matrix_set, path)}
    if name == "csv":
        return own_layout.write_csv_directory(matrix_set, path)
    path.mkdir(parents=True, exist_ok=True)
    files = FILE_NAMES[name]
    written = {}
    for role, matrix in matrix_set.matrices().items():
        target = path / files[role]
        if name == "matrix_market":
            written[role] = matrix_market.write_matrix(target, matrix)
        elif name == "harwell_boeing":
            written[role] = harwell_boeing.write_matrix(target, matrix, title=f"{matrix_set.source} {role}", key=role)
        else:
            written[role] = abaqus.write_matrix(target, matrix, matrix_set.dofs)
    if name == "matrix_market":
        written["dof_map"] = write_dof_map_csv(path / files["dof_map"], matrix_set.dofs)
    elif name == "harwell_boeing":
        written["dof_map"] = harwell_boeing.write_mapping(path / files["dof_map"], matrix_set.dofs)
    written.update(own_layout.write_companions(path, matrix_set))
    return written
