"""Build time of ``Bridge.girder`` against the number of spans, before and after the linear builder,
with the C++ assembly of the same model for comparison.

A chain of simply supported 20 m spans, 20 elements per span (the girder helper's default), a
box-girder-like section, one track line along the whole chain; no damping rule (a Rayleigh rule by
ratio would add an eigen-solution to the build). Per size, interleaved in one run:

- ``before``: ``Bridge.girder`` of the builder at ``BEFORE`` (default b701c36, the commit before
  the change), loaded from git as a separate module (``git show <commit>:python/trainbridge/bridge.py``)
  that uses the same compiled core;
- ``after``: ``Bridge.girder`` of the working tree;
- ``assembly``: the C++ ``BridgeModel`` of the built girder (``Bridge._build(0, 0)``: element
  matrices, global K and M, DOF map, track-line layout), the part that was never quadratic.

Medians of ``--repeat`` repetitions (the largest sizes of ``before`` once: it is quadratic). The
machine load (``os.getloadavg``) is printed before and after.

    python bench/python/bench_builder.py [--spans 100 500 1000 5000] [--repeat 3] [--before b701c36]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import trainbridge.bridge as after  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def load_before(commit: str):
    """The builder module of ``commit``, importable beside today's (its own Bridge and Section)."""
    source = subprocess.run(["git", "-C", str(ROOT), "show", f"{commit}:python/trainbridge/bridge.py"],
                            check=True, capture_output=True, text=True).stdout
    path = Path(tempfile.mkdtemp()) / "bridge_before.py"
    path.write_text(source, encoding="utf-8")
    spec = importlib.util.spec_from_file_location("bridge_before", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules["bridge_before"] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def section(module):
    # a 12 m wide prestressed box: A 8.5 m², Iy 12 m⁴, ballast and track as added mass
    return module.Section(E=3.45e10, nu=0.2, A=8.5, Iy=12.0, Iz=80.0, J=25.0, rho=2500.0, added_mass=13000.0,
                          polar_inertia=2.4e5, name="box")


def build(module, n_spans: int):
    t0 = time.perf_counter()
    bridge = module.Bridge.girder([20.0] * n_spans, section=section(module))
    return time.perf_counter() - t0, bridge


def assemble(bridge) -> float:
    t0 = time.perf_counter()
    bridge._build(0.0, 0.0)
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spans", type=int, nargs="+", default=[100, 500, 1000, 5000])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--before", default="b701c36", help="commit of the builder to compare with")
    parser.add_argument("--before-max-once", type=int, default=1000,
                        help="sizes above this run the old builder once (it is quadratic)")
    parser.add_argument("--json", type=Path, help="also write the table as JSON")
    args = parser.parse_args()
    before = load_before(args.before)
    print(f"load average at start: {os.getloadavg()}  (2-core machine)")
    rows = []
    print(f"{'spans':>6} {'nodes':>7} {'before [s]':>11} {'after [s]':>10} {'C++ assembly [s]':>17} "
          f"{'before/after':>12} {'after/assembly':>14}")
    for n in args.spans:
        t_before, t_after, t_asm = [], [], []
        for rep in range(args.repeat):
            if rep == 0 or n <= args.before_max_once:
                seconds, old = build(before, n)
                t_before.append(seconds)
                del old
            seconds, bridge = build(after, n)
            t_after.append(seconds)
            t_asm.append(assemble(bridge))
        row = {"spans": n, "nodes": bridge.n_nodes, "before_s": statistics.median(t_before),
               "after_s": statistics.median(t_after), "assembly_s": statistics.median(t_asm),
               "before_runs": len(t_before), "runs": args.repeat}
        rows.append(row)
        print(f"{n:>6} {row['nodes']:>7} {row['before_s']:>11.4f} {row['after_s']:>10.4f} {row['assembly_s']:>17.4f} "
              f"{row['before_s'] / row['after_s']:>12.1f} {row['after_s'] / row['assembly_s']:>14.2f}", flush=True)
    print(f"load average at end: {os.getloadavg()}")
    if args.json:
        args.json.write_text(json.dumps({"load_average_end": os.getloadavg(), "rows": rows}, indent=2))


if __name__ == "__main__":
    sys.exit(main())
