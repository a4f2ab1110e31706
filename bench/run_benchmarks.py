"""Run the benchmarks and print their results: the C++ Google Benchmark programs (JSON in
bench/results/) and the Python benchmarks. The thread settings are those the package uses by
default (OPENBLAS_NUM_THREADS=1, OMP_THREAD_LIMIT=cores) and are printed with the results.

Usage: .venv/bin/python bench/run_benchmarks.py [--quick]
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# the benchmark programs: in the one build tree of `make bench` (it passes the directory), else
# a developer's own CMake tree build/cpp
BUILD = Path(os.environ.get("TRAINBRIDGE_BENCH_DIR") or ROOT / "build" / "cpp" / "bench" / "cpp")
RESULTS = ROOT / "bench" / "results"


def run_cpp(quick: bool) -> None:
    RESULTS.mkdir(exist_ok=True)
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_THREAD_LIMIT=str(os.cpu_count() or 1))
    for exe in sorted(BUILD.glob("bench_*")):
        if not os.access(exe, os.X_OK) or exe.is_dir():
            continue
        out = RESULTS / f"{exe.name}.json"
        args = [str(exe), f"--benchmark_out={out}", "--benchmark_out_format=json"]
        if quick:
            args += ["--benchmark_min_time=0.05", "--benchmark_filter=dofs:(1000|10000)/|/16|/1/"]
        print(f"$ {' '.join(args)}", flush=True)
        subprocess.run(args, env=env, check=True)
        summarize(out)


def summarize(path: Path) -> None:
    data = json.loads(path.read_text())
    rows = {b["name"]: b for b in data["benchmarks"]}
    steps = [n for n in rows if n.startswith("BM_Bridge_Step/")]
    if steps:
        print("\nstep / solve on the same factor:")
        for name in steps:
            solve = rows.get(name.replace("BM_Bridge_Step", "BM_Bridge_Solve"))
            if solve:
                print(f"  {name.split('/', 1)[1]:40s} {rows[name]['real_time'] / solve['real_time']:.2f}")


def run_python() -> None:
    subprocess.run([sys.executable, str(ROOT / "bench" / "python" / "bench_moving_force.py"), "40", "400", "4000",
                    "40000"], check=True)


if __name__ == "__main__":
    quick = "--quick" in sys.argv
    run_cpp(quick)
    if not quick:
        run_python()
