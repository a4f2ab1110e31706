"""HSLM sweep end to end: HSLM-A1...A10 x 101 speeds (150-400 km/h) on 2 x 20 m simply supported
spans as moving forces, EN deck checks and envelope, through `trainbridge sweep` (process start
included): examples/scenarios/hslm_2x20m.toml.

Three contenders, interleaved in one run (the machine's load is printed with each):

1. **sweep**: `trainbridge sweep hslm_2x20m.toml` (the modal moving-force kernel for every case in
   one call, histories "none"): wall time of the whole command, median of ``--repeat`` runs.
   Goal: <= 2 s on the 2-core machine.
2. **fe**: the same sweep on the time-stepping FE path (``--solver fe``) on a subset of speeds,
   every train: its peaks against the kernel's (goal: within 0.5 %), and its seconds per case.
3. **head**: the path before the sweep dataset (a results file per case, the peaks from the
   files; the package at ``--head-commit``, run from a copy of that commit's Python sources
   with the installed compiled core) on a subset of cases: seconds per case, and the ratio to
   the kernel sweep's wall time per case.

Run: ``.venv/bin/python bench/python/bench_hslm_sweep.py [--repeat 3] [--fe-speeds 150,250,320,350,400]
[--head-cases 6] [--head-commit b701c36] [--before-commit <commit>]`` (``--fe-speeds ""`` and
``--head-cases 0`` leave those contenders out).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "examples" / "scenarios" / "hslm_2x20m.toml"
TRAINBRIDGE = Path(sys.executable).with_name("trainbridge")


def load() -> str:
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip().split("load average:")[-1].strip()


CPU = [0.0]  # CPU seconds (user + system) of the last command, its workers included


def timed(argv, env=None) -> tuple[float, subprocess.CompletedProcess]:
    import resource

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(argv, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    CPU[0] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if done.returncode not in (0, 1, 4, 5):
        raise SystemExit(f"{' '.join(map(str, argv))} failed ({done.returncode}):\n{done.stderr}")
    return wall, done


def sweep_once(work: Path, extra=(), scenario: Path = SCENARIO) -> tuple[float, Path]:
    out = work / f"sweep-{time.time_ns()}"
    wall, _ = timed([str(TRAINBRIDGE), "sweep", str(scenario), "-o", str(out), "-q", *extra])
    return wall, out


def head_tree(commit: str, work: Path, repo: Path = ROOT) -> Path:
    """The Python sources of ``commit`` (of the git repository ``repo``) with the installed
    compiled core linked in."""
    tree = work / f"head-{commit}"
    if not tree.exists():
        tree.mkdir()
        archive = subprocess.run(["git", "-C", str(repo), "archive", commit, "python"], capture_output=True, check=True)
        subprocess.run(["tar", "-x", "-C", str(tree)], input=archive.stdout, check=True)
        import trainbridge._core as core

        so = Path(core.__file__)
        (tree / "python" / "trainbridge" / so.name).symlink_to(so)
    return tree / "python"


def head_env(python_path: Path) -> dict:
    import _editable_skbc_trainbridge as editable  # the editable install's finder: step aside for the copy

    env = dict(os.environ)
    finder = next((f for f in sys.meta_path if type(f).__module__ == editable.__name__), None)
    build = getattr(finder, "path", None) or ""
    env["SKBUILD_EDITABLE_SKIP"] = build
    env["PYTHONPATH"] = str(python_path)
    return env


def compare(modal, fe) -> None:
    """The kernel's peaks against the FE path's on the FE subset of cases."""
    subset = modal.sel(speed=fe["speed"].values, method="nearest")
    for name in ("deck_displacement", "deck_acceleration"):
        a, b = subset[name].values, fe[name].values
        rel = np.abs(a - b) / np.abs(b)
        print(f"  {name}: kernel vs FE over {b.size} cases: max relative difference {np.nanmax(rel) * 100:.3f} % "
              f"(goal 0.5 %)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--fe-speeds", default="150,250,320,350,400")
    parser.add_argument("--fe-dt", default="0.25 ms",
                        help="time step of the FE reference (the scenario's 1 ms leaves Newmark's period error "
                             "of the modes near the 41 Hz cut-off in the filtered acceleration)")
    parser.add_argument("--head-cases", type=int, default=6, help="cases of the HEAD path (hslm_a1..: first speeds)")
    parser.add_argument("--head-commit", default="b701c36")
    parser.add_argument("--repo", type=Path, default=ROOT, help="the git repository holding --head-commit")
    parser.add_argument("--before-commit", default=None,
                        help="also run the kernel sweep from this commit's Python sources (the installed compiled "
                             "core), interleaved with the working tree's: before/after in one run")
    args = parser.parse_args()
    from trainbridge.results import read_dataset

    work = Path(tempfile.mkdtemp(prefix="bench_hslm_"))
    try:
        print(f"machine: {os.cpu_count()} cores; scenario {SCENARIO.relative_to(ROOT)}")
        walls, outs, sweep_cpu = [], [], []
        head_seconds = []
        fe_out = None
        head_python = head_tree(args.head_commit, work, args.repo) if args.head_cases else None
        before_python = head_tree(args.before_commit, work, args.repo) if args.before_commit else None
        before_walls, before_cpu = [], []
        for k in range(args.repeat):
            print(f"[load {load()}]")
            wall, out = sweep_once(work)
            walls.append(wall)
            sweep_cpu.append(CPU[0])
            outs.append(out)
            print(f"  sweep (modal kernel, 1010 cases): {wall:.2f} s wall, {CPU[0]:.2f} s CPU")
            if before_python is not None:
                print(f"[load {load()}]")
                before_out = work / f"before-{k}"
                wall, _ = timed([sys.executable, "-m", "trainbridge", "sweep", str(SCENARIO), "-o", str(before_out),
                                 "-q"], env=head_env(before_python))
                before_walls.append(wall)
                before_cpu.append(CPU[0])
                print(f"  sweep from {args.before_commit} (before): {wall:.2f} s wall, {CPU[0]:.2f} s CPU")
            if k == 0 and args.fe_speeds:
                print(f"[load {load()}]")
                fe_scenario = work / "fe.toml"
                fe_scenario.write_text(SCENARIO.read_text().replace('dt = "1 ms"', f'dt = "{args.fe_dt}"'))
                wall, fe_out = sweep_once(work, ["--solver", "fe", "--speeds", args.fe_speeds, "--workers", "2"],
                                          scenario=fe_scenario)
                n_fe = 10 * len(args.fe_speeds.split(","))
                print(f"  fe path (dt {args.fe_dt}), {n_fe} cases on 2 workers: {wall:.2f} s wall, {CPU[0]:.1f} s CPU, "
                      f"{CPU[0] / n_fe:.2f} CPU-s per case")
                compare(read_dataset(out / "sweep.nc"), read_dataset(fe_out / "sweep.nc"))
            if head_python is not None:
                print(f"[load {load()}]")
                head_out = work / f"head-{k}"
                scenario = work / "head_scenario.toml"
                text = SCENARIO.read_text().replace('histories = "none"', "")
                scenario.write_text(text)
                speeds = ",".join(f"{150 + 2.5 * j:g}" for j in range(max(1, args.head_cases // 2)))
                scenario.write_text(text.replace('library = ["hslm_a1", "hslm_a2", "hslm_a3", "hslm_a4", "hslm_a5",\n'
                                                 '           "hslm_a6", "hslm_a7", "hslm_a8", "hslm_a9", "hslm_a10"]',
                                                 'library = ["hslm_a1", "hslm_a2"]'))
                wall, _ = timed([sys.executable, "-m", "trainbridge", "sweep", str(scenario), "--speeds", speeds,
                                 "--workers", "1", "-o", str(head_out), "-q"], env=head_env(head_python))
                n = 2 * len(speeds.split(","))
                manifest = json.loads((head_out / "sweep.json").read_text())
                per_case = [e["seconds"] for e in manifest["cases"].values()]
                head_seconds.append(CPU[0] / n)
                print(f"  HEAD {args.head_commit} path, {n} cases (hslm_a1, hslm_a2 x {speeds} km/h), 1 worker: "
                      f"{wall:.2f} s wall, {CPU[0]:.2f} s CPU = {CPU[0] / n:.2f} CPU-s per case (in the worker: "
                      f"{statistics.median(per_case):.2f} s wall median)")
        print(f"[load {load()}]")
        median = statistics.median(walls)
        sweep_cpu.sort()
        print(f"\nsweep, end to end: median {median:.2f} s wall of {[round(w, 2) for w in walls]} (goal <= 2 s), "
              f"CPU {[round(c, 2) for c in sweep_cpu]} s")
        if before_walls:
            print(f"before ({args.before_commit}): median {statistics.median(before_walls):.2f} s wall of "
                  f"{[round(w, 2) for w in before_walls]}, CPU {[round(c, 2) for c in sorted(before_cpu)]} s")
        if head_seconds:
            per_case_new = sweep_cpu[len(sweep_cpu) // 2] / 1010
            ratio = statistics.median(head_seconds) / per_case_new
            print(f"CPU per case: HEAD {statistics.median(head_seconds):.3f} s, sweep {per_case_new * 1e3:.2f} ms "
                  f"(process start included): {ratio:.0f}x")
        env = read_dataset(outs[0] / "envelope.nc")
        print("envelope maxima:", {n: float(env[n].max()) for n in ("deck_acceleration", "deck_displacement")})
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
