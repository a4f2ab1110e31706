"""Any FE program run as a job per bridge pass, exchanging documented files.

Per pass, :class:`BatchBridge` writes into ``<work_dir>/pass_<k>/`` the nodal load histories
(``loads.csv`` and ``loads.nc``) and ``request.json``, runs the user's command there, and reads the
deck node histories back (``response.nc``, or ``displacement.csv``, ``velocity.csv``,
``acceleration.csv``). The layouts are those of docs/external-bridges.md, "Batch programs". The
work directories are kept for inspection.
"""

from __future__ import annotations

import json
import math
import os
import shlex
import signal
import subprocess
import time as _time
from pathlib import Path
from typing import Sequence

import numpy as np

from trainbridge.bridge import DOF_NAMES, BridgeResponse
from trainbridge.errors import InputError, SubsystemError, error_context
from trainbridge.external._deck import ExternalDeckBridge, check_track_lines, deck_node_labels, load_column_names
from trainbridge.subsystems import BridgeLoad

QUANTITIES = ("displacement", "velocity", "acceleration")
UNITS = {"time": "s", "force": "N", "moment": "N m", "displacement": "m, rad", "velocity": "m/s, rad/s",
         "acceleration": "m/s2, rad/s2"}
REQUEST_FORMAT = "trainbridge.batch"
REQUEST_VERSION = 1
# A time column read back may differ from t_n = n dt by the rounding of its text: 1e-6 of a step
# is far below any printed precision a program would use for time (>= 7 significant digits of a
# value below 1e4 s at dt >= 1e-5 s) and far above float rounding.
TIME_TOLERANCE = 1e-6


class BatchBridge(ExternalDeckBridge):
    """The bridge subsystem of an FE program run as a job per pass.

    - ``command``: a list of arguments (run directly) or a string (run by ``/bin/sh -c``); every
      ``{pass_dir}`` in it is replaced by the pass's work directory, which is also the working
      directory of the job and in the environment variable ``TRAINBRIDGE_PASS_DIR``.
    - ``node_labels`` (n,) and ``coordinates`` (n, 3) [m]: the program's nodes (at least every deck
      node); ``track_lines``: :class:`trainbridge.bridge.TrackLine` with ``nodes`` by those labels.
      Labels are integers (the node numbers of the FE program). ``interpolation``: as
      :class:`~trainbridge.external.OpenSeesBridge`.
    - ``work_dir``: where the ``pass_<k>`` directories go (numbered on after any already there).
    - ``timeout`` [s] per job; ``env``: extra environment variables of the job.
    - ``supported`` (deck nodes held vertically: span ends), ``spans`` ([[s_start, s_end], ...]) and
      ``frequencies`` [Hz]: what :meth:`deck` tells the indices, where the program's model knows it.
    """

    def __init__(self, command: "str | Sequence[str]", *, node_labels, coordinates, track_lines, work_dir,
                 timeout: float = 3600.0, name: str = "batch", interpolation: str | None = None,
                 env: dict | None = None, supported: Sequence = (), spans=None, frequencies=None):
        self.name = name
        self._deck_facts = dict(supported=tuple(supported), spans=spans,
                                frequencies=None if frequencies is None else tuple(float(f) for f in frequencies))
        if isinstance(command, str):
            if not command.strip():
                raise InputError(f"bridge subsystem {name!r}: command is empty", key="command")
        elif not (isinstance(command, Sequence) and command
                  and all(isinstance(a, (str, os.PathLike)) for a in command)):
            raise InputError(f"bridge subsystem {name!r}: command: expected a string or a non-empty list of arguments, "
                             f"got {command!r}", key="command")
        self.command = command if isinstance(command, str) else [os.fspath(a) for a in command]
        if not (isinstance(timeout, (int, float)) and math.isfinite(timeout) and timeout > 0):
            raise InputError(f"bridge subsystem {name!r}: timeout must be a positive number of seconds, got "
                             f"{timeout!r}", key="timeout")
        self.timeout = float(timeout)
        self.env = {str(k): str(v) for k, v in (env or {}).items()}
        self.work_dir = Path(work_dir)
        with error_context(key="track_lines"):
            lines = check_track_lines(track_lines, f"bridge subsystem {name!r}")
        labels = list(node_labels)
        coordinates = np.asarray(coordinates, dtype=float)
        if coordinates.shape != (len(labels), 3) or not np.all(np.isfinite(coordinates)):
            raise InputError(f"bridge subsystem {name!r}: coordinates: expected finite values of shape "
                             f"({len(labels)}, 3), got {coordinates.shape}", key="coordinates")
        for k, label in enumerate(labels):
            if isinstance(label, bool) or not isinstance(label, (int, np.integer)):
                raise InputError(f"bridge subsystem {name!r}: node_labels[{k}] is {label!r}; expected an integer node "
                                 f"number", key="node_labels")
        labels = [int(n) for n in labels]
        if len(set(labels)) != len(labels):
            raise InputError(f"bridge subsystem {name!r}: node_labels repeat a label", key="node_labels")
        where = {label: k for k, label in enumerate(labels)}
        deck = deck_node_labels(lines)
        missing = [n for n in deck if n not in where]
        if missing:
            raise InputError(f"bridge subsystem {name!r}: the track lines name nodes {missing[:5]} that are not in "
                             f"node_labels", key="track_lines")
        self._make_geometry(deck, coordinates[[where[n] for n in deck]], lines, interpolation)
        self.timings: list[dict] = []
        self.work_dir.mkdir(parents=True, exist_ok=True)
        done = [int(p.name[5:]) for p in self.work_dir.glob("pass_*") if p.name[5:].isdigit()]
        self._passes = max(done, default=0)

    def deck(self):
        """The deck from the track lines and coordinates, with ``supported``, ``spans`` and
        ``frequencies`` as given (:meth:`ExternalDeckBridge.describe_deck`)."""
        return self.describe_deck(**self._deck_facts)

    # ------------------------------------------------------------------ a pass
    def run_pass(self, load: BridgeLoad) -> BridgeResponse:
        if load.contact_mass is not None:
            raise InputError(f"bridge subsystem {self.name!r}, {load.label or 'bridge pass'}: moving masses are not "
                             f"supported by a batch bridge (ISIOptions.moving_masses=False)")
        self._passes += 1
        pass_dir = self.work_dir / f"pass_{self._passes}"
        label = f"{load.label or 'bridge pass'} ({pass_dir})"
        pass_dir.mkdir(parents=True, exist_ok=True)
        for stale in ("response.nc",) + tuple(f"{q}.csv" for q in QUANTITIES):
            (pass_dir / stale).unlink(missing_ok=True)
        t0 = _time.perf_counter()
        nodes = list(self.deck_labels) + [n for n in load.record_nodes if n not in self._deck_index]
        self.write_inputs(pass_dir, load, nodes)
        t1 = _time.perf_counter()
        self._run_command(pass_dir, label, load.label)
        t2 = _time.perf_counter()
        histories = read_response(pass_dir, nodes, load.n_samples, load.dt, f"bridge subsystem {self.name!r}, {label}")
        t3 = _time.perf_counter()
        self.timings.append({"write": t1 - t0, "run": t2 - t1, "read": t3 - t2})
        nd = len(self.deck_labels)
        deck = {q: histories[q][:, :nd] for q in QUANTITIES}
        extra = {n: tuple(histories[q][:, nd + i] for q in QUANTITIES) for i, n in enumerate(nodes[nd:])}
        return self.response(load, deck, extra)

    def write_inputs(self, pass_dir: Path, load: BridgeLoad, nodes: list) -> None:
        """loads.csv, loads.nc and request.json of a pass (docs/external-bridges.md)."""
        import xarray as xr

        labels, components, values = self.nodal_loads(load)
        columns = load_column_names(labels, components)
        t = load.time
        table = np.column_stack([t, values])
        # %.17g: every double written is read back to the last bit
        np.savetxt(pass_dir / "loads.csv", table, fmt="%.17g", delimiter=",", header=",".join(["time"] + columns),
                   comments="")
        node_coord = _label_array(labels)
        data = xr.Dataset(
            {"load": (("time", "load"), values, {"units": "N (ux, uy, uz), N m (rx, ry, rz)",
                                                 "long_name": "nodal load on the node, global axes"})},
            coords={"time": ("time", t, {"units": "s"}), "node": ("load", node_coord),
                    "dof": ("load", np.array([DOF_NAMES[int(c)] for c in components], dtype=object))},
            attrs={"format": REQUEST_FORMAT, "version": REQUEST_VERSION, "label": load.label, "dt": float(load.dt)})
        data.to_netcdf(pass_dir / "loads.nc", engine="h5netcdf", invalid_netcdf=False)
        request = {
            "format": REQUEST_FORMAT, "version": REQUEST_VERSION, "pass": self._passes, "label": load.label,
            "dt": float(load.dt), "n_samples": int(load.n_samples), "time_end": float(t[-1]), "units": UNITS,
            "loads": {"csv": "loads.csv", "netcdf": "loads.nc", "columns": columns},
            "return": {"nodes": [_json_label(n) for n in nodes], "dofs": list(DOF_NAMES),
                       "quantities": list(QUANTITIES),
                       "netcdf": "response.nc", "csv": {q: f"{q}.csv" for q in QUANTITIES}},
        }
        (pass_dir / "request.json").write_text(json.dumps(request, indent=1))

    def _run_command(self, pass_dir: Path, where_label: str, label: str) -> None:
        where = f"bridge subsystem {self.name!r}, {where_label}"
        if isinstance(self.command, str):
            args, shell = self.command.replace("{pass_dir}", shlex.quote(str(pass_dir))), True
        else:
            args, shell = [a.replace("{pass_dir}", str(pass_dir)) for a in self.command], False
        env = dict(os.environ, **self.env, TRAINBRIDGE_PASS_DIR=str(pass_dir))
        stdout, stderr = pass_dir / "stdout.txt", pass_dir / "stderr.txt"
        with open(stdout, "wb") as out, open(stderr, "wb") as err:
            try:
                # a session of its own: a time-out ends the job and whatever it started
                process = subprocess.Popen(args, cwd=pass_dir, env=env, stdout=out, stderr=err, shell=shell,
                                           start_new_session=True)
            except OSError as error:
                raise InputError(f"{where}: cannot start the command {args!r}: {error}") from error
            try:
                code = process.wait(timeout=self.timeout)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
                raise SubsystemError(f"{where}: the job did not finish within the time-out of {self.timeout:g} s and "
                                     f"was stopped; its files are kept", subsystem=self.name,
                                     label=label) from None
        if code != 0:
            raise SubsystemError(f"{where}: the job exited with status {code}; the end of its {stderr.name}:\n"
                                 f"{_tail(stderr)}", subsystem=self.name, label=label)


# ---------------------------------------------------------------------------------- files
def _label_array(labels) -> np.ndarray:
    return np.asarray(labels, dtype=np.int64)


def _json_label(label):
    return int(label)


def _tail(path: Path, n_chars: int = 1500) -> str:
    try:
        text = path.read_text(errors="replace").rstrip()
    except OSError:
        return "(no stderr file)"
    return text[-n_chars:] if text else "(stderr is empty)"


def read_response(pass_dir: Path, nodes: list, n_samples: int, dt: float, where: str) -> dict[str, np.ndarray]:
    """The node histories of a pass, (n_samples, n_nodes, 6) per quantity, from ``response.nc`` or
    the three CSV files; InputError naming the file and what is wrong otherwise."""
    netcdf = pass_dir / "response.nc"
    if netcdf.exists():
        return _read_netcdf(netcdf, nodes, n_samples, dt, where)
    csv_files = [pass_dir / f"{q}.csv" for q in QUANTITIES]
    if all(p.exists() for p in csv_files):
        return {q: _read_csv(p, nodes, n_samples, dt, where) for q, p in zip(QUANTITIES, csv_files)}
    present = sorted(p.name for p in pass_dir.iterdir())
    raise InputError(f"{where}: the job wrote no response: expected {netcdf.name}, or "
                     f"{', '.join(p.name for p in csv_files)}, in {pass_dir} (it holds {present})")


def _check_time(time: np.ndarray, n_samples: int, dt: float, path: Path, where: str) -> None:
    if time.shape[0] != n_samples:
        raise InputError(f"{where}: {path.name}: {time.shape[0]} time samples, expected {n_samples} "
                         f"(t = 0 ... {(n_samples - 1) * dt:g} s by {dt:g} s)")
    expected = np.arange(n_samples) * dt
    bad = np.flatnonzero(~(np.abs(time - expected) <= TIME_TOLERANCE * dt))
    if bad.size:
        k = int(bad[0])
        raise InputError(f"{where}: {path.name}: time row {k} is {time[k]!r} s, expected {expected[k]:.17g} s "
                         f"(the grid t_n = n dt, dt = {dt:g} s)")


def _check_finite(values: np.ndarray, nodes: list, path: Path, quantity: str, where: str) -> None:
    if not np.all(np.isfinite(values)):
        n, k, c = np.argwhere(~np.isfinite(values))[0]
        raise InputError(f"{where}: {path.name}: {quantity} of node {nodes[k]} {DOF_NAMES[c]} is "
                         f"{float(values[n, k, c])!r} at "
                         f"time row {n}")


def _read_csv(path: Path, nodes: list, n_samples: int, dt: float, where: str) -> np.ndarray:
    import pandas as pd

    quantity = path.stem
    try:
        # pandas' default C parser converts %.17g text back to the last bit (tests/external/test_batch.py)
        table = pd.read_csv(path, skipinitialspace=True)
    except (ValueError, OSError, pd.errors.ParserError) as err:
        raise InputError(f"{where}: {path.name}: not a readable CSV table: {err}") from err
    if not len(table.columns) or str(table.columns[0]).strip() != "time":
        raise InputError(f"{where}: {path.name}: the first column must be 'time', got {str(table.columns[0])!r}")
    columns = {str(c).strip(): k for k, c in enumerate(table.columns)}
    wanted = [f"{n}:{d}" for n in nodes for d in DOF_NAMES]
    missing = [c for c in wanted if c not in columns]
    if missing:
        raise InputError(f"{where}: {path.name}: {len(missing)} of the {len(wanted)} columns <node>:<dof> are missing, "
                         f"e.g. {missing[:4]}")
    try:
        data = table.to_numpy(dtype=float)
    except (ValueError, TypeError) as err:
        raise InputError(f"{where}: {path.name}: a value is not a number: {err}") from err
    _check_time(data[:, 0], n_samples, dt, path, where)
    values = data[:, [columns[c] for c in wanted]].reshape(n_samples, len(nodes), 6)
    _check_finite(values, nodes, path, quantity, where)
    return values


def _read_netcdf(path: Path, nodes: list, n_samples: int, dt: float, where: str) -> dict[str, np.ndarray]:
    import h5py
    import xarray as xr

    from trainbridge._files import check_hdf5, open_regular

    try:
        open_regular(path, "response file").close()  # a FIFO or a device: refused, not waited on
        with h5py.File(path, "r") as handle:
            check_hdf5(handle, path)  # no external storage, external links or virtual datasets: no other file read
        data = xr.load_dataset(path, engine="h5netcdf")
    except (ValueError, OSError) as err:
        raise InputError(f"{where}: {path.name}: not a readable NetCDF file: {err}") from err
    for q in QUANTITIES:
        if q not in data:
            raise InputError(f"{where}: {path.name}: no variable {q!r} (it has {sorted(data.data_vars)})")
        if data[q].dims != ("time", "node", "dof"):
            raise InputError(f"{where}: {path.name}: {q} has dimensions {data[q].dims}, expected "
                             f"('time', 'node', 'dof')")
    for coord in ("time", "node", "dof"):
        if coord not in data.coords:
            raise InputError(f"{where}: {path.name}: no coordinate {coord!r}")
    _check_time(np.asarray(data["time"], dtype=float), n_samples, dt, path, where)
    file_nodes = {str(n): k for k, n in enumerate(np.asarray(data["node"]).tolist())}
    file_dofs = {str(d): k for k, d in enumerate(np.asarray(data["dof"]).tolist())}
    missing_nodes = [n for n in nodes if str(n) not in file_nodes]
    missing_dofs = [d for d in DOF_NAMES if d not in file_dofs]
    if missing_nodes or missing_dofs:
        raise InputError(f"{where}: {path.name}: missing nodes {missing_nodes[:5]} and dofs {missing_dofs} (every deck "
                         f"node with {list(DOF_NAMES)} expected)")
    node_index = [file_nodes[str(n)] for n in nodes]
    dof_index = [file_dofs[d] for d in DOF_NAMES]
    out = {}
    for q in QUANTITIES:
        values = np.asarray(data[q], dtype=float)[:, node_index][:, :, dof_index]
        _check_finite(values, nodes, path, q, where)
        out[q] = np.ascontiguousarray(values)
    return out


__all__ = ["BatchBridge", "QUANTITIES", "read_response"]
