"""Whole moving-force pass: trainbridge (C++ Newmark on one CHOLMOD factor) against a straightforward
SciPy implementation of the same Newmark loop (scipy.sparse.linalg.splu factorised once, residual
form), on the same mesh and the same matrices.

The problem is that of docs/verification.md §1 (peer baseline): one 32 m span, EI = 3.45e10·10.947,
μ = 3.4e4 kg/m, 2 % Rayleigh damping at modes 1 and 2, P = 150 kN at 300 km/h, dt = 1 ms, 884
steps (the force crosses in 0.384 s, then 0.5 s of free vibration). Our model is the 3D girder
(6 DOFs per node), so the SciPy loop runs on exactly our K, M, C and load vectors.

Prints one JSON line per mesh with both wall times, their ratio and the peak deflection of each
against the closed form (0.338554 mm on this grid).
"""

from __future__ import annotations

import json
import math
import os
import platform
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_THREAD_LIMIT", str(os.cpu_count() or 1))

import numpy as np  # noqa: E402
import scipy  # noqa: E402
from scipy.sparse.linalg import splu  # noqa: E402

import trainbridge as tb  # noqa: E402

L, E, IY, MU, P, V, DT, STEPS = 32.0, 3.45e10, 10.947, 3.4e4, 1.5e5, 300 / 3.6, 1e-3, 884
REFERENCE_PEAK = 0.338554e-3  # closed form sampled on the dt grid (docs/verification.md §1 (peer baseline))


def girder(n_elements: int) -> tb.Bridge:
    section = tb.Section(E=E, nu=0.2, A=MU / 2500.0, Iy=IY, Iz=8 * IY, J=2 * IY, rho=2500.0)
    bridge = tb.Bridge.girder([L], n_elements, section)
    f = [math.pi * n**2 / (2 * L**2) * math.sqrt(E * IY / MU) for n in (1, 2)]
    bridge.set_rayleigh_damping((f[0], 0.02), (f[1], 0.02))
    return bridge


def load_history(bridge: tb.Bridge) -> tuple[np.ndarray, np.ndarray]:
    """Consistent (Hermite) nodal loads of the moving force at every step, dense (n_steps, n_free),
    for the SciPy loop; the same distribution the bridge pass applies (the two peaks agree to
    rounding, which checks it), and the contact positions for our pass."""
    n = bridge.n_dofs
    t = np.arange(STEPS) * DT
    n_elements = bridge.n_elements
    h = L / n_elements
    f = np.zeros((STEPS, n))
    for k, s in enumerate(V * t):
        if not (0.0 <= s <= L):
            continue
        e = min(int(s // h), n_elements - 1)
        xi = (s - e * h) / h
        # w = H1 w1 - H2 ry1 + H3 w2 - H4 ry2 (ry = -dw/dx); a downward force is -P along Z
        shape = {(e, "uz"): 1 - 3 * xi**2 + 2 * xi**3, (e, "ry"): -h * (xi - 2 * xi**2 + xi**3),
                 (e + 1, "uz"): 3 * xi**2 - 2 * xi**3, (e + 1, "ry"): -h * (xi**3 - xi**2)}
        for (node, dof), value in shape.items():
            d = bridge.free_dof(node, dof)
            if d >= 0:
                f[k, d] += -P * value
    return f, (V * t)[:, None]


def scipy_newmark(K, M, C, f, dt):
    """Newmark average acceleration, residual (acceleration) form, splu factorised once."""
    beta, gamma = 0.25, 0.5
    S = (M + gamma * dt * C + beta * dt * dt * K).tocsc()
    lu = splu(S)
    n = K.shape[0]
    u, v, a = np.zeros(n), np.zeros(n), np.zeros(n)
    out = np.empty((f.shape[0], n))
    out[0] = u
    for k in range(1, f.shape[0]):
        up = u + dt * v + dt * dt * (0.5 - beta) * a
        vp = v + dt * (1 - gamma) * a
        a = lu.solve(f[k] - C @ vp - K @ up)
        u = up + beta * dt * dt * a
        v = vp + gamma * dt * a
        out[k] = u
    return out


def run(n_elements: int, repeats: int = 3) -> dict:
    bridge = girder(n_elements)
    mid = n_elements // 2
    f, pos = load_history(bridge)
    forces = np.zeros((STEPS, 1, 4))
    forces[:, 0, 0] = forces[:, 0, 1] = 0.5 * P
    K, M, C = bridge.stiffness_matrix().tocsr(), bridge.mass_matrix().tocsr(), bridge.damping_matrix().tocsr()
    ours, theirs = [], []
    for _ in range(repeats):
        bridge._integrators.clear()  # include the factorisation in our time, as SciPy's includes splu
        t0 = time.perf_counter()
        r = bridge.run_moving_loads(DT, pos, forces, speed=np.full_like(pos, V), record_nodes=[mid], check_dt=False)
        ours.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        hist = scipy_newmark(K, M, C, f, DT)
        theirs.append(time.perf_counter() - t0)
    peak_ours = -r.node_displacement[:, 0, 2].min()
    peak_scipy = -hist[:, bridge.free_dof(mid, "uz")].min()
    return {"elements": n_elements, "dofs": bridge.n_dofs, "trainbridge_s": float(np.median(ours)),
            "scipy_s": float(np.median(theirs)),
            "ratio_scipy_over_trainbridge": float(np.median(theirs) / np.median(ours)),
            "peak_mm_trainbridge": peak_ours * 1e3, "peak_mm_scipy": peak_scipy * 1e3,
            "error_trainbridge": peak_ours / REFERENCE_PEAK - 1, "error_scipy": peak_scipy / REFERENCE_PEAK - 1}


def main(meshes=(40, 400, 4000)) -> list[dict]:
    print(json.dumps({"machine": platform.processor() or platform.machine(), "cores": os.cpu_count(),
                      "python": sys.version.split()[0], "numpy": np.__version__, "scipy": scipy.__version__,
                      "OPENBLAS_NUM_THREADS": os.environ.get("OPENBLAS_NUM_THREADS"),
                      "OMP_THREAD_LIMIT": os.environ.get("OMP_THREAD_LIMIT")}))
    results = []
    for n in meshes:
        results.append(run(n))
        print(json.dumps(results[-1]))
    return results


if __name__ == "__main__":
    main(tuple(int(a) for a in sys.argv[1:]) or (40, 400, 4000))
