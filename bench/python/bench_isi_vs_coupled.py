"""Wall time of ISI against the fully coupled solver on the stand-in benchmark of docs/method.md §5:
3 x 32 m PC box girders (10 elements per span, ballast with polar inertia, track 2.5 m off the
axis), 8-car ICE3-type train, German low-disturbance irregularities (2–80 m, fixed seed), 50 m
approach, 1 s of free vibration. ISI at its default tolerance (1e-4) and scheme, split into the
vehicle passes, the bridge passes and the driver (Python) overhead; the coupled solver's total.
Each figure is the median of ``repeats`` runs in this process (``python bench_isi_vs_coupled.py
[elements_per_span [repeats]]``). The vehicle passes include the residual sums the ISI takes
inside them (trainbridge._core.vehicle.run_train_on_track); the driver overhead is everything
else between the first and the last pass plus the result assembly.
"""

from __future__ import annotations

import json
import os
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_THREAD_LIMIT", str(os.cpu_count() or 1))

import trainbridge as tb  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples"))
from moving_force_girder import box_girder_bridge  # noqa: E402


def main(speeds_kmh=(200, 300, 360), repeats=3, elements_per_span=10) -> list[dict]:
    bridge = box_girder_bridge(elements_per_span)
    train = tb.Train.from_library("ice3_8car")
    track = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=800.0, dx=0.25, band=(2.0, 80.0),
                                seed=5, x_start=-350.0)
    rows = []
    for v in speeds_kmh:
        mid = elements_per_span // 2
        kw = dict(track=track, approach=50.0, tail=1.0,
                  record_nodes=[mid, mid + elements_per_span + 1, mid + 2 * (elements_per_span + 1)])
        isi_runs, coupled = [], []
        for _ in range(repeats):
            t0 = time.perf_counter()
            r = tb.simulate(bridge, train, v / 3.6, **kw)
            total = time.perf_counter() - t0
            it = r.iteration
            isi_runs.append((total, it.wall_time_total, it.wall_time_vehicles, it.wall_time_bridge, it.passes))
            t0 = time.perf_counter()
            tb.simulate(bridge, train, v / 3.6, method="coupled", **kw)
            coupled.append(time.perf_counter() - t0)
        med = lambda k: statistics.median(x[k] for x in isi_runs)  # noqa: E731
        row = {"elements_per_span": elements_per_span, "dofs": bridge.n_dofs, "speed_kmh": v, "steps": len(r.time),
               "passes": isi_runs[0][4], "isi_total_s": med(0),
               "isi_iteration_s": med(1), "vehicle_passes_s": med(2), "bridge_passes_s": med(3),
               # the overhead per run (iteration minus its passes), then its median: medians of the
               # parts do not subtract
               "driver_overhead_s": statistics.median(x[1] - x[2] - x[3] for x in isi_runs),
               "driver_share": statistics.median((x[1] - x[2] - x[3]) / x[1] for x in isi_runs),
               "setup_s": statistics.median(x[0] - x[1] for x in isi_runs),
               "coupled_total_s": statistics.median(coupled)}
        row["coupled_over_isi"] = row["coupled_total_s"] / row["isi_total_s"]
        rows.append(row)
        print(json.dumps(row), flush=True)
    return rows


if __name__ == "__main__":
    main(elements_per_span=int(sys.argv[1]) if len(sys.argv) > 1 else 10,
         repeats=int(sys.argv[2]) if len(sys.argv) > 2 else 3)
