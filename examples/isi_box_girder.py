"""An 8-car ICE3-type train over three 32 m box girders on a German low-disturbance track, by the
inter-system iteration: the box girder and ICE3-type train of the published data set (R1, R2 of
trainbridge/data/trains/ice3.toml) end to end.

Prints the iteration record, the peak mid-span deflection and deck acceleration, the wheel
unloading and derailment ratios, and the car-body accelerations of the leading car, and saves the
result to ``isi_box_girder.npz`` in the working directory.

Run: ``.venv/bin/python examples/isi_box_girder.py`` (or ``make demo``).
"""

from __future__ import annotations

import numpy as np

import trainbridge as tb


def box_girder_bridge() -> tb.Bridge:
    """The sample box girder (docs/samples.md), 10 elements per span, 2 % in every mode up to the cut-off."""
    return tb.samples.box_girder_3x32(10, damping=0.02)


def main(speed_kmh: float = 300.0, save: str | None = "isi_box_girder.npz") -> tb.Result:
    bridge = box_girder_bridge()
    train = tb.Train.from_library("ice3_8car")
    # German low-disturbance irregularities, 2-80 m wavelengths, a fixed seed; the profile covers
    # the 50 m approach, the bridge, the train and the run-out.
    track = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=800.0, dx=0.25,
                                band=(2.0, 80.0), seed=2013, x_start=-350.0)
    result = tb.simulate(bridge, train, speed_kmh / 3.6, track=track, approach=50.0, tail=1.0,
                         record_nodes=[5, 16, 27], floor_points=[[8.0, 0.0], [-8.0, 0.0]])
    it = result.iteration
    print(f"{bridge.name}, {train.name} at {speed_kmh:g} km/h: {len(result.time)} steps of {result.dt * 1e3:.2f} ms")
    print(f"ISI ({it.scheme}): {it.passes} passes, converged={it.converged}, residuals "
          + ", ".join(f"{e:.1e}" for e in it.force_residual))
    print(f"  wall time {it.wall_time_total:.2f} s (vehicles {it.wall_time_vehicles:.2f} s, "
          f"bridge {it.wall_time_bridge:.2f} s)")
    w = -result.node_displacement[:, :, 2].min(axis=0)
    acc = np.abs(result.node_acceleration[:, :, 2]).max(axis=0)
    for k in range(3):
        print(f"  span {k + 1}: peak deflection {w[k] * 1e3:.3f} mm, peak deck acceleration {acc[k]:.3f} m/s^2")
    on_bridge = (result.wheelset_position >= 0.0) & (result.wheelset_position <= 96.0)
    loads = result.forces[:, :, :2]
    static = result.static_forces[None, :, :2]
    unloading = np.where(on_bridge[:, :, None], (static - loads) / static, 0.0).max()
    derailment = np.where(on_bridge[:, :, None], np.abs(result.forces[:, :, 2:]) / loads, 0.0).max()
    print(f"  on the bridge: max wheel unloading dP/P = {unloading:.3f}, max Q/P = {derailment:.3f}")
    floor = result.vehicles[0].floor_accelerations
    print(f"  leading car floor: max |vertical| {np.abs(floor[:, :, 1]).max():.3f} m/s^2, "
          f"max |lateral| {np.abs(floor[:, :, 0]).max():.3f} m/s^2")
    if save:
        print(f"  saved to {result.save(save)}")
    return result


if __name__ == "__main__":
    main()
