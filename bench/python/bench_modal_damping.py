"""Cost per FE Newmark step: modal damping (the same ratio in every mode up to the EN cut-off;
sparse factor + Woodbury correction of rank r) against Rayleigh damping (one sparse factor), on
the same girder, the same moving loads, interleaved.

Girders of 1, 4 and 16 simply supported 20 m spans (32 elements each, f1 = 5 Hz, 15 t/m),
8 moving axles of 170 kN at 300 km/h, dt = 1 ms, the whole run_pass (deck motion under every axle
recorded). Each contender runs 5 times alternately; the medians are printed with the rank r and
the load average (`uptime`) before and after.

    .venv/bin/python bench/python/bench_modal_damping.py
"""

from __future__ import annotations

import json
import math
import os
import statistics
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import trainbridge as tb  # noqa: E402

L, MU, F1, E = 20.0, 15e3, 5.0, 3.45e10
EI = (F1 * 2 * L**2 / math.pi) ** 2 * MU
SECTION = tb.Section(E=E, nu=0.2, A=MU / 2500.0, Iy=EI / E, Iz=20 * EI / E, J=EI / E, rho=2500.0,
                     polar_inertia=2e4)


def load_average() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def pass_seconds(bridge: tb.Bridge) -> tuple[float, int]:
    start = time.perf_counter()
    r = bridge.run_moving_forces([1.7e5] * 8, [0, 3, 17, 20, 25, 28, 42, 45], speed=300 / 3.6, dt=1e-3,
                                 check_dt=False)
    return time.perf_counter() - start, len(r.time) - 1


def main() -> None:
    print(json.dumps({"load_average_before": load_average()}))
    for n_spans in (1, 4, 16):
        # Rayleigh through 2 % at f1 and f2 = 4 f1 (the ratio form needs two distinct vertical
        # frequencies among the lowest 24 modes, which 16 identical spans do not have)
        bridges = {"rayleigh": tb.Bridge.girder([L] * n_spans, 32, SECTION, damping=((F1, 0.02), (4 * F1, 0.02))),
                   "modal": tb.Bridge.girder([L] * n_spans, 32, SECTION, damping=0.02)}
        integ = bridges["modal"].integrator(1e-3)
        rank, sparse = integ.modal_damping_rank, integ.modal_damping_sparse
        for b in bridges.values():
            pass_seconds(b)  # warm: factorisation, Woodbury set-up, caches
        times: dict[str, list[float]] = {k: [] for k in bridges}
        steps = 0
        for _ in range(5):
            for name, b in bridges.items():
                seconds, steps = pass_seconds(b)
                times[name].append(seconds / steps)
        med = {k: statistics.median(v) for k, v in times.items()}
        print(json.dumps({"spans": n_spans, "free_dofs": bridges["modal"].n_dofs, "rank": rank, "sparse": sparse,
                          "steps": steps,
                          "rayleigh_us_per_step": round(med["rayleigh"] * 1e6, 2),
                          "modal_us_per_step": round(med["modal"] * 1e6, 2),
                          "modal_over_rayleigh": round(med["modal"] / med["rayleigh"], 3)}))
    print(json.dumps({"load_average_after": load_average()}))


if __name__ == "__main__":
    main()
