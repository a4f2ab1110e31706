"""What writing a results file costs against copying its arrays in memory, and where the wall time of
one ``trainbridge run`` of the bundled example goes.

The case: ``examples/scenarios/box_girder_ice3.toml`` at 300 km/h (8-car ICE3, 3 x 32 m box
girders, 5 ISI passes; 33 record nodes, 16 floor points). Part 1 runs it once in this process and
times, interleaved and repeated (median of ``--repeat``), on the same Result:

- ``memory copy``: ``arr.tobytes()`` of every array the file holds (the reference cost);
- ``raw file``: the same bytes written to one file and fsync'ed (what any file costs at least);
- ``Result.save`` to ``.nc`` (default: float64, uncompressed), ``.nc`` float32, ``.nc``
  compressed, ``.npz``, ``.npz`` compressed;
- ``xarray to_netcdf``: the labelled Dataset written by xarray's h5netcdf engine, uncompressed, as
  the package wrote it before (``Result.to_dataset().to_netcdf(engine="h5netcdf")``; its first
  call in a process also imports dask.distributed, not counted here: the first repetition is a
  warm-up of every contender);
- reading the default file back: ``Result.load`` (h5py) against ``Result.from_dataset(read_dataset())``
  (xarray's reader, what ``Result.load`` used before).

Part 2 runs ``trainbridge run <example> --speed 300 --check`` as a user does, ``--repeat`` times,
and prints the split it reports (set-up, simulation, checks, file) and the process wall time.
The machine load (``os.getloadavg``) is printed before and after.

    python bench/python/bench_results_write.py [--repeat 3] [--skip-cli]
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "scenarios" / "box_girder_ice3.toml"
SPEED_KMH = 300.0


def arrays_of(result) -> list[np.ndarray]:
    out = [result.time, result.wheelset_position, result.static_forces]
    out += [a for a in (result.forces, result.deck_motion, result.rail_excitation, result.node_displacement,
                        result.node_acceleration, result.static_node_displacement) if a is not None]
    for vh in result.vehicles:
        out += [a for a in (vh.u, vh.v, vh.a, vh.floor_accelerations) if a is not None]
    return out


def raw_write(arrays, path: Path) -> None:
    with open(path, "wb") as handle:
        for a in arrays:
            handle.write(memoryview(np.ascontiguousarray(a)).cast("B"))
        handle.flush()
        os.fsync(handle.fileno())


def xarray_write(result, path: Path) -> None:
    ds = result.to_dataset()
    ds.to_netcdf(path, engine="h5netcdf", encoding={name: {"_FillValue": None} for name in ds.variables
                                                    if ds[name].dtype.kind in "fiu"})


def part_files(repeat: int) -> None:
    from trainbridge.scenario import load_scenario

    scenario = load_scenario(EXAMPLE)
    result = scenario.run(SPEED_KMH / 3.6)
    arrays = arrays_of(result)
    nbytes = sum(a.nbytes for a in arrays)
    with tempfile.TemporaryDirectory(dir=ROOT / "build" if (ROOT / "build").is_dir() else None) as tmp:
        tmp = Path(tmp)
        contenders = {
            "memory copy (tobytes)": lambda: [a.tobytes() for a in arrays],
            "raw file + fsync": lambda: raw_write(arrays, tmp / "raw.bin"),
            "save .nc (default)": lambda: result.save(tmp / "run.nc"),
            "save .nc float32": lambda: result.save(tmp / "single.nc", precision="float32"),
            "save .nc compress": lambda: result.save(tmp / "packed.nc", compress=True),
            "save .npz": lambda: result.save(tmp / "run.npz"),
            "save .npz compress": lambda: result.save(tmp / "packed.npz", compress=True),
            "xarray to_netcdf (before)": lambda: xarray_write(result, tmp / "xarray.nc"),
        }
        files = {"raw file + fsync": "raw.bin", "save .nc (default)": "run.nc", "save .nc float32": "single.nc",
                 "save .nc compress": "packed.nc", "save .npz": "run.npz", "save .npz compress": "packed.npz",
                 "xarray to_netcdf (before)": "xarray.nc"}
        times: dict[str, list[float]] = {name: [] for name in contenders}
        sizes: dict[str, int] = {}
        for rep in range(repeat + 1):  # repetition 0 is the warm-up (imports, page cache)
            for name, write in contenders.items():
                for f in tmp.iterdir():
                    f.unlink()  # every write makes a new file (no rename over an old one)
                t0 = time.perf_counter()
                write()
                elapsed = time.perf_counter() - t0
                if rep:
                    times[name].append(elapsed)
                if name in files:
                    sizes[name] = (tmp / files[name]).stat().st_size
        # reading back the default file: Result.load (h5py) against xarray's reader of the same file
        from trainbridge.results import Result, read_dataset

        result.save(tmp / "read.nc")
        readers = {"Result.load (h5py)": lambda: Result.load(tmp / "read.nc"),
                   "Result.from_dataset(read_dataset) (xarray, before)":
                       lambda: Result.from_dataset(read_dataset(tmp / "read.nc"))}
        read_times: dict[str, list[float]] = {name: [] for name in readers}
        for rep in range(repeat + 1):
            for name, read in readers.items():
                t0 = time.perf_counter()
                read()
                if rep:
                    read_times[name].append(time.perf_counter() - t0)
        copy = statistics.median(times["memory copy (tobytes)"])
        print(f"{len(arrays)} arrays, {nbytes / 1e6:.1f} MB of histories; medians of {repeat}, interleaved")
        print("| writer | time | / memory copy | file |")
        print("|---|---:|---:|---:|")
        for name, values in times.items():
            med = statistics.median(values)
            size = f"{sizes[name] / 1e6:.1f} MB" if name in sizes else "-"
            print(f"| {name} | {med:.3f} s | {med / copy:.1f} | {size} |")
        for name, values in read_times.items():
            med = statistics.median(values)
            print(f"| read: {name} | {med:.3f} s | {med / copy:.1f} | - |")


def part_cli(repeat: int) -> None:
    exe = Path(sys.executable).with_name("trainbridge")
    cmd = [str(exe) if exe.exists() else sys.executable, *([] if exe.exists() else ["-m", "trainbridge"]),
           "run", str(EXAMPLE), "--speed", f"{SPEED_KMH:g}", "--check", "--quiet"]
    pattern = re.compile(r"wall time (.*) \(([\d.]+) MB written\)")
    with tempfile.TemporaryDirectory() as tmp:
        for rep in range(repeat):
            t0 = time.perf_counter()
            done = subprocess.run(cmd + ["-o", str(Path(tmp) / "run.nc")], capture_output=True, text=True)
            total = time.perf_counter() - t0
            match = pattern.search(done.stderr)
            print(f"run {rep + 1}: exit {done.returncode}, process {total:.2f} s; "
                  + (f"{match.group(1)}; {match.group(2)} MB" if match else done.stderr[-300:]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--skip-cli", action="store_true")
    args = parser.parse_args()
    print("load average before:", os.getloadavg())
    part_files(args.repeat)
    if not args.skip_cli:
        part_cli(args.repeat)
    print("load average after:", os.getloadavg())


if __name__ == "__main__":
    main()
