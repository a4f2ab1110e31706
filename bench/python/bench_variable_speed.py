"""Vehicle passes at constant and at variable speed, interleaved in one process: an 8-car
ICE3-type train (four-axle cars, 19 DOFs, lateral creep 2 f22 / V) over German low-disturbance
irregularities on rigid track, 8001 steps of 1 ms, one thread, forces only (the ISI's pass).

- ``constant``: the constant-speed pass (one factorisation per vehicle, the path every
  constant-speed run takes);
- ``variable_held``: the variable-speed path with every speed equal to the constant one
  (terms rebuilt from A0 + A1 / V and the iteration matrix refactorised every step);
- ``variable_braking``: braking at 1 m/s² from the same speed.

Each figure is the median of ``repeats`` rounds, the contenders interleaved within a round; the
load average is printed before and after (``python bench_variable_speed.py [repeats]``)."""

from __future__ import annotations

import os
import statistics
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import trainbridge as tb  # noqa: E402
from trainbridge._core import vehicle as cv  # noqa: E402
from trainbridge.crossing import excitation_along  # noqa: E402


def main(repeats: int = 7) -> dict:
    train = tb.Train.from_library("ice3_8car")
    track = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=1400.0, dx=0.25, band=(2.0, 80.0),
                                seed=5, x_start=-450.0)
    dt, n, v0 = 1e-3, 8001, 83.0
    t = np.arange(n) * dt
    offsets = np.concatenate([p + v.wheelset_offsets for p, v in zip(train.positions, train.vehicles)])
    b0 = train.vehicles[0].b0
    first = [int(x) for x in np.cumsum([0] + [v.n_wheelsets for v in train.vehicles])[:-1]]
    labels = [str(k) for k in range(len(train.vehicles))]
    integ = [v.integrator(v0, dt) for v in train.vehicles]

    def excitation(x, v, a):
        pos = -100.0 + x[:, None] - offsets[None, :]
        return np.ascontiguousarray(excitation_along(pos, np.broadcast_to(v[:, None], pos.shape),
                                                     np.broadcast_to(a[:, None], pos.shape), b0, track))

    held = dict(speeds=np.full(n, v0), accelerations=np.zeros(n))
    brake_v = v0 - 1.0 * t
    braking = dict(speeds=brake_v, accelerations=np.full(n, -1.0))
    cases = {"constant": (excitation(v0 * t, held["speeds"], held["accelerations"]), {}),
             "variable_held": (excitation(v0 * t, held["speeds"], held["accelerations"]), held),
             "variable_braking": (excitation(v0 * t - 0.5 * t * t, brake_v, braking["accelerations"]), braking)}
    times = {k: [] for k in cases}
    forces = {}
    load_before = os.getloadavg()
    for _ in range(repeats):
        for name, (e, motion) in cases.items():
            f = np.empty(e.shape[:2] + (4,))
            t0 = time.perf_counter()
            cv.run_train_on_track(integrators=integ, first_wheelset=first, irregularity=e, deck=None, forces=f,
                                  labels=labels, initial="static", keep_dofs=False, floor_points=None,
                                  check_wheel_loads=False, n_threads=1, **motion)
            times[name].append(time.perf_counter() - t0)
            forces[name] = f
    load_after = os.getloadavg()
    med = {k: statistics.median(v) for k, v in times.items()}
    peak = np.abs(forces["constant"]).max()
    return {"median_s": med, "ratio_to_constant": {k: med[k] / med["constant"] for k in med},
            "held_vs_constant_max_rel": float(np.abs(forces["variable_held"] - forces["constant"]).max() / peak),
            "load_before": load_before, "load_after": load_after, "repeats": repeats}


if __name__ == "__main__":
    out = main(int(sys.argv[1]) if len(sys.argv) > 1 else 7)
    for key, value in out.items():
        print(f"{key}: {value}")
