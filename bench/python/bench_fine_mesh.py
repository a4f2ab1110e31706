"""Accuracy of the bridge step at fine meshes: the peak midspan deflection of a moving force on a
32 m simply supported beam of 40 / 400 / 4 000 elements against Frýba's closed form (L. Frýba,
Vibration of Solids and Structures under Moving Loads, 3rd ed., 1999, ch. 1), the case of
docs/verification.md §1 (EI = 3.45e10·10.947 N m², μ = 3.4e4 kg/m, P = 150 kN at 300 km/h, 2 %
Rayleigh damping at the analytic modes 1 and 2, dt = 1 ms, 884 steps).

Prints one JSON line per (elements, dt): the FE peak, its error against the continuous closed form
and against the closed form sampled on the same time grid (which removes the peak-sampling part of
the time-step error), and the wall time of the pass. Run from the repository root:
``.venv/bin/python bench/python/bench_fine_mesh.py [elements ...]``.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests"))

import trainbridge as tb  # noqa: E402
from references.analytic import find_peak, moving_force_response, rayleigh_coefficients  # noqa: E402

L, E, IY, MU, P, V, DT, DURATION = 32.0, 3.45e10, 10.947, 3.4e4, 1.5e5, 300 / 3.6, 1e-3, 0.883
OMEGA = [(n * math.pi / L) ** 2 * math.sqrt(E * IY / MU) for n in (1, 2)]
RAYLEIGH = rayleigh_coefficients(OMEGA[0], OMEGA[1], 0.02)


def midspan_closed_form(t):
    return moving_force_response(L, E * IY, MU, P, V, L / 2, t, damping=RAYLEIGH)


def beam(n_elements: int) -> tb.Bridge:
    section = tb.Section(E=E, nu=0.2, A=MU / 2500.0, Iy=IY, Iz=8 * IY, J=2 * IY, rho=2500.0,
                         polar_inertia=2500.0 * 9 * IY, name="beam")
    bridge = tb.Bridge.girder([L], n_elements, section)
    bridge.set_rayleigh_damping((OMEGA[0] / (2 * math.pi), 0.02), (OMEGA[1] / (2 * math.pi), 0.02))
    return bridge


def run(n_elements: int, dt: float, continuous_peak: float) -> dict:
    bridge = beam(n_elements)
    t0 = time.perf_counter()
    r = bridge.run_moving_forces([P], [0.0], speed=V, dt=dt, duration=round(DURATION / dt) * dt,
                                 record_nodes=[n_elements // 2])
    wall = time.perf_counter() - t0
    w = -r.node_displacement[:, 0, 2]
    grid_peak = float(midspan_closed_form(np.asarray(r.time)).max())
    peak = float(w.max())
    return {"elements": n_elements, "dofs": bridge.n_dofs, "dt": dt, "peak_mm": peak * 1e3,
            "error_vs_continuous": peak / continuous_peak - 1, "error_vs_same_grid": peak / grid_peak - 1,
            "pass_s": wall}


def main(meshes=(40, 400, 4000), steps=(1e-3, 5e-4, 2.5e-4)) -> list[dict]:
    continuous = find_peak(midspan_closed_form, 0.0, DURATION, n_grid=8001)[1]
    print(json.dumps({"closed_form_peak_mm": continuous * 1e3, "load": os.getloadavg()}))
    out = []
    for n in meshes:
        for dt in steps:
            out.append(run(n, dt, continuous))
            print(json.dumps(out[-1]), flush=True)
    return out


if __name__ == "__main__":
    main(tuple(int(a) for a in sys.argv[1:]) or (40, 400, 4000))
