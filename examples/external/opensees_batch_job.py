"""A batch job as an external FE program would run it: one bridge pass of the OpenSeesPy box girder
model (trainbridge.samples.opensees_box_girder, the model of box_girder_model.py) in its own process,
exchanging the files of docs/external-bridges.md, "Batch programs". Of trainbridge it uses that
model alone: the files are read and written here, with numpy, xarray and json.

    python opensees_batch_job.py [PASS_DIR] [--input netcdf|csv] [--output netcdf|csv]
                                 [--elements-per-span N]

PASS_DIR defaults to $TRAINBRIDGE_PASS_DIR. The job reads request.json and the nodal load histories
(loads.nc or loads.csv), applies them as Path time series, runs Newmark average acceleration on the
grid of the request and writes the displacement, velocity and acceleration of the nodes the request
asks for (response.nc, or displacement.csv, velocity.csv, acceleration.csv; %.17g text).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

from trainbridge.samples import opensees_box_girder as box_girder_model

DOFS = ("ux", "uy", "uz", "rx", "ry", "rz")
QUANTITIES = ("displacement", "velocity", "acceleration")


def read_loads(pass_dir: Path, request: dict, kind: str):
    """(node tags, DOF indices, values (n_samples, k)) of the nodal load histories."""
    if kind == "netcdf":
        import xarray as xr

        data = xr.load_dataset(pass_dir / request["loads"]["netcdf"], engine="h5netcdf")
        nodes = [int(n) for n in data["node"].values]
        dofs = [DOFS.index(str(d)) for d in data["dof"].values]
        return nodes, dofs, np.asarray(data["load"].values, dtype=float)
    path = pass_dir / request["loads"]["csv"]
    header = path.read_text().split("\n", 1)[0].strip().split(",")
    table = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    nodes = [int(c.split(":")[0]) for c in header[1:]]
    dofs = [DOFS.index(c.split(":")[1]) for c in header[1:]]
    return nodes, dofs, table[:, 1:]


def run(pass_dir: Path, request: dict, nodes, dofs, values, elements_per_span: int) -> np.ndarray:
    """(3, n_samples, n_return, 6) histories of the requested nodes."""
    import openseespy.opensees as ops

    box_girder_model.build(elements_per_span)
    dt, ns = float(request["dt"]), int(request["n_samples"])
    for j, (node, dof) in enumerate(zip(nodes, dofs)):
        ops.timeSeries("Path", j + 1, "-dt", dt, "-values", *values[:, j].tolist())
        ops.pattern("Plain", j + 1, j + 1)
        unit = [0.0] * 6
        unit[dof] = 1.0
        ops.load(node, *unit)
    ops.constraints("Plain")
    ops.numberer("RCM")
    ops.system("BandSPD")
    ops.algorithm("Linear", "-factorOnce")
    ops.integrator("Newmark", 0.5, 0.25)
    ops.analysis("Transient")
    tags = [int(n) for n in request["return"]["nodes"]]
    out = np.zeros((3, ns, len(tags), 6))
    for n in range(1, ns):
        if ops.analyze(1, dt) != 0:
            raise SystemExit(f"OpenSees analyze failed at step {n}")
        out[0, n] = [ops.nodeDisp(t) for t in tags]
        out[1, n] = [ops.nodeVel(t) for t in tags]
        out[2, n] = [ops.nodeAccel(t) for t in tags]
    return out


def write(pass_dir: Path, request: dict, histories: np.ndarray, kind: str) -> None:
    tags = [int(n) for n in request["return"]["nodes"]]
    time = np.arange(int(request["n_samples"])) * float(request["dt"])
    if kind == "netcdf":
        import xarray as xr

        data = xr.Dataset({q: (("time", "node", "dof"), histories[k]) for k, q in enumerate(QUANTITIES)},
                          coords={"time": time, "node": np.asarray(tags, dtype=np.int64),
                                  "dof": np.array(DOFS, dtype=object)})
        data.to_netcdf(pass_dir / request["return"]["netcdf"], engine="h5netcdf")
        return
    header = ",".join(["time"] + [f"{t}:{d}" for t in tags for d in DOFS])
    for k, q in enumerate(QUANTITIES):
        table = np.column_stack([time, histories[k].reshape(time.size, -1)])
        np.savetxt(pass_dir / request["return"]["csv"][q], table, fmt="%.17g", delimiter=",", header=header,
                   comments="")


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("pass_dir", nargs="?", default=os.environ.get("TRAINBRIDGE_PASS_DIR"))
    parser.add_argument("--input", choices=("netcdf", "csv"), default="netcdf")
    parser.add_argument("--output", choices=("netcdf", "csv"), default="netcdf")
    parser.add_argument("--elements-per-span", type=int, default=16)
    args = parser.parse_args(argv)
    if not args.pass_dir:
        parser.error("give PASS_DIR or set TRAINBRIDGE_PASS_DIR")
    pass_dir = Path(args.pass_dir)
    t0 = time.perf_counter()
    request = json.loads((pass_dir / "request.json").read_text())
    nodes, dofs, values = read_loads(pass_dir, request, args.input)
    t1 = time.perf_counter()
    histories = run(pass_dir, request, nodes, dofs, values, args.elements_per_span)
    t2 = time.perf_counter()
    write(pass_dir, request, histories, args.output)
    # what the job spent on what, for bench/python/bench_external.py (not part of the layout)
    timing = {"read_s": t1 - t0, "analysis_s": t2 - t1, "write_s": time.perf_counter() - t2}
    (pass_dir / "job_timing.json").write_text(json.dumps(timing))


if __name__ == "__main__":
    main()
