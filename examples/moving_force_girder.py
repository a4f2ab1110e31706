"""An 8-car ICE3-type train as moving axle loads over three 32 m simply supported box girders.

The box girder of the published ICE3 train-bridge data set (``trainbridge.samples.box_girder_3x32``,
docs/samples.md: PC box girder of R1, 12 t/m superimposed dead load with its polar inertia, track
2.5 m off the axis and 1.64 m above it; here 2 % damping in every mode up to the EN cut-off),
crossed at 300 km/h. Prints the lowest modes, the peak mid-span deflection and deck acceleration of each span
and the dynamic amplification against a slow (quasi-static) crossing.

Run: ``.venv/bin/python examples/moving_force_girder.py`` (or ``make demo``).
"""

from __future__ import annotations

import time

import numpy as np

import trainbridge as tb


def main(speed_kmh: float = 300.0, dt: float = 1e-3) -> dict:
    # the sample box girder (docs/samples.md), 16 elements per span, 2 % in every mode up to the cut-off
    bridge = tb.samples.box_girder_3x32(16, damping=0.02)
    train = tb.Train.from_library("ice3_8car")
    modes = bridge.modes(6)
    print(f"{bridge}: {bridge.n_dofs} free DOFs, total mass {bridge.total_mass / 1e3:.0f} t")
    for f, kind in zip(modes.frequencies, modes.kinds):
        print(f"  mode {f:7.3f} Hz  {kind}")

    midspans = [8, 25, 42]  # girder() numbers each span's 17 nodes in turn
    speed = speed_kmh / 3.6
    t0 = time.perf_counter()
    run = bridge.run_moving_forces(train.axle_loads, train.axle_positions, speed=speed, dt=dt,
                                   duration=(96.0 + train.axle_positions.max()) / speed + 1.0,
                                   record_nodes=midspans)
    wall = time.perf_counter() - t0
    slow = bridge.run_moving_forces(train.axle_loads, train.axle_positions, speed=5.0, dt=5e-3,
                                    record_nodes=midspans, check_dt=False)
    deflection = -run.node_displacement[:, :, 2].min(axis=0)
    static = -slow.node_displacement[:, :, 2].min(axis=0)
    acceleration = np.abs(run.node_acceleration[:, :, 2]).max(axis=0)
    print(f"{train.n_vehicles}-car train, {train.n_axles} axles, {train.weight / 1e3:.0f} kN, at {speed_kmh:g} km/h: "
          f"{len(run.time)} steps in {wall:.2f} s")
    for k, node in enumerate(midspans):
        print(f"  span {k + 1}: peak deflection {deflection[k] * 1e3:.3f} mm (DAF {deflection[k] / static[k]:.3f}), "
              f"peak vertical acceleration {acceleration[k]:.3f} m/s^2")
    return {"frequencies": modes.frequencies, "deflection": deflection, "daf": deflection / static,
            "acceleration": acceleration}


if __name__ == "__main__":
    main()
