"""The modal moving-force kernel against the FE time-stepping path on the HSLM design sweep.

The sweep of examples/scenarios/hslm_2x20m.toml: two 20 m simply supported PSC slab spans,
HSLM-A1 ... A10 (EN 1991-2 Annex E) as moving forces, 101 speeds from 150 to 400 km/h, the
scenario's time step (1 ms), approach and tail.

- kernel: :func:`trainbridge.moving_force.moving_force_sweep`, all 1 010 cases in one call
  (single thread, and with 2 workers);
- FE path: ``trainbridge.simulate`` (moving forces, every deck node recorded) + the quasi-static
  pass + ``trainbridge.indices.peaks``, the per-case work of a time-stepping sweep without its
  file, on a subset of cases (FE_TRAINS x FE_SPEEDS_KMH), interleaved with kernel runs;

and prints one JSON line: wall time of the whole kernel sweep, per case, the FE path per case and
their ratio, the largest relative difference of the peaks over the FE subset (both at the
scenario's dt, and both at dt / 4 where the FE path is converged in time), and the machine load
(``uptime``) before and after.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import trainbridge as tb  # noqa: E402
from trainbridge.indices import peaks  # noqa: E402
from trainbridge.moving_force import moving_force_sweep  # noqa: E402

SCENARIO = Path(__file__).resolve().parents[2] / "examples" / "scenarios" / "hslm_2x20m.toml"
FE_TRAINS = ("hslm_a1", "hslm_a5", "hslm_a10")
FE_SPEEDS_KMH = (150.0, 300.0, 400.0)
NAMES = ("deck_displacement", "deck_acceleration", "dynamic_amplification")


def uptime() -> str:
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def fe_case(scenario, bridge, deck, train, speed, refine=1):
    a = scenario.spec.analysis
    record = list(deck.nodes)
    result = tb.simulate(bridge, train, speed, dt=scenario.time_step(speed) / refine, approach=a.approach,
                         tail=a.tail, record_nodes=record)
    result.metadata["bridge_info"] = deck.to_metadata(record)
    forces = np.broadcast_to(result.static_forces[None], result.forces.shape)
    result.static_node_displacement = bridge.run_static_loads(result.wheelset_position, forces, record_nodes=record)
    return peaks(result)


def main() -> int:
    load_before = uptime()
    scenario = tb.load_scenario(SCENARIO)
    bridge = scenario.build_bridge()
    deck = scenario._deck()
    names = [f"hslm_a{k}" for k in range(1, 11)]
    trains = {name: scenario.build_train(name) for name in names}
    speeds = np.linspace(150.0, 400.0, 101) / 3.6
    a = scenario.spec.analysis
    options = dict(dt=scenario.time_step, approach=a.approach, tail=a.tail, deck=deck)
    moving_force_sweep(bridge, {"w": trains["hslm_a1"]}, speeds[:2], **options)  # modes, factor, imports: warm

    kernel_1, kernel_2, fe_seconds = [], [], []
    fe_peaks = {}
    ds = None
    for round_ in range(2):  # interleaved: kernel, FE subset, kernel (2 workers), ...
        t0 = time.perf_counter()
        ds = moving_force_sweep(bridge, trains, speeds, **options)
        kernel_1.append(time.perf_counter() - t0)
        for name in FE_TRAINS:
            for kmh in FE_SPEEDS_KMH:
                t0 = time.perf_counter()
                fe_peaks[(name, kmh)] = fe_case(scenario, bridge, deck, trains[name], kmh / 3.6)
                fe_seconds.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        moving_force_sweep(bridge, trains, speeds, threads=2, **options)
        kernel_2.append(time.perf_counter() - t0)

    # accuracy: against the FE path at the scenario's dt, and at dt / 4 where it is converged (its
    # average-acceleration period error (2 pi f dt)^2 / 12 is 0.56 % at f3 = 41 Hz and 1 ms)
    fine = {key: fe_case(scenario, bridge, deck, trains[key[0]], key[1] / 3.6, refine=4) for key in fe_peaks}
    kernel_fine = moving_force_sweep(bridge, {n: trains[n] for n in FE_TRAINS}, np.array(FE_SPEEDS_KMH) / 3.6,
                                     **{**options, "dt": lambda v: scenario.time_step(v) / 4})

    def worst_of(reference, kernel, speed_list):
        out = {}
        for (name, kmh), fe in reference.items():
            j = int(np.argmin(np.abs(np.asarray(speed_list) * 3.6 - kmh)))
            for key in NAMES:
                out[key] = max(out.get(key, 0.0), abs(float(kernel[key].sel(train=name).values[j]) / fe[key] - 1.0))
        return {k: float(f"{v:.3g}") for k, v in out.items()}

    worst = worst_of(fe_peaks, ds, speeds)
    worst_fine = worst_of(fine, kernel_fine, np.array(FE_SPEEDS_KMH) / 3.6)
    n_cases = len(trains) * speeds.size
    kernel_case = min(kernel_1) / n_cases
    fe_case_s = float(np.median(fe_seconds))
    print(json.dumps({
        "bench": "moving_force_kernel", "scenario": SCENARIO.name, "cases": n_cases,
        "n_modes": ds.attrs["n_modes"], "cut_off_frequency_hz": round(ds.attrs["cut_off_frequency"], 3),
        "kernel_sweep_s": [round(t, 4) for t in kernel_1], "kernel_sweep_2_threads_s": [round(t, 4) for t in kernel_2],
        "kernel_per_case_ms": round(1e3 * kernel_case, 4),
        "fe_per_case_s_median": round(fe_case_s, 4), "fe_cases": len(fe_seconds),
        "fe_over_kernel_per_case": round(fe_case_s / kernel_case, 1),
        "largest_relative_difference_at_dt": worst,
        "largest_relative_difference_both_at_dt_over_4": worst_fine,
        "uptime_before": load_before, "uptime_after": uptime(), "python": sys.version.split()[0],
    }))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
