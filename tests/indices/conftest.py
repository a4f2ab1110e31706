"""Synthetic results built by hand and one small real run, shared by the index tests."""

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.results import Result

from cases import light_girder


def make_result(n_samples=101, dt=0.01, speed=10.0, n_wheelsets=2, spacing=2.5, x0=-5.0, static_wheel=60e3,
                spans=((0.0, 4.0),), vehicles=None, metadata=None):
    """A Result with wheelset w at x = x0 + speed t - w spacing, static wheel loads ``static_wheel``
    on both wheels, forces equal to the static ones (tests then edit them), no deck records."""
    t = np.arange(n_samples) * dt
    position = x0 + speed * t[:, None] - spacing * np.arange(n_wheelsets)[None, :]
    static = np.zeros((n_wheelsets, 4))
    static[:, 0:2] = static_wheel
    forces = np.repeat(static[None], n_samples, axis=0).copy()
    meta = {"bridge_info": {"spans": [list(s) for s in spans]}} if spans is not None else {}
    meta.update(metadata or {})
    return Result(time=t, speed=speed, dt=dt, wheelset_position=position,
                  wheelset_vehicle=np.zeros(n_wheelsets, dtype=int), static_forces=static, forces=forces,
                  deck_motion=np.zeros((n_samples, n_wheelsets, 9)),
                  rail_excitation=np.zeros((n_samples, n_wheelsets, 9)),
                  vehicles=vehicles or [], metadata=meta)


@pytest.fixture
def synthetic():
    return make_result


def run_light_girder(speed_kmh=250.0, seed=3):
    """One ICE3 trailer car over the 24 m, 12 t/m light girder (tests/cases.py) on a German
    low-disturbance track sample, every deck node recorded, two floor points; with the
    quasi-static pass and the metadata a scenario run stores (docs/subsystems.md, "The deck description")."""
    bridge = light_girder(12e3)
    train = tb.Train([tb.Vehicle.from_library("ice3_trailer")])
    nodes = list(range(17))
    profile = tb.generate_profile("german_low", 200.0, 0.05, band=(2.0, 80.0), seed=seed, x_start=-80.0)
    r = tb.simulate(bridge, train, speed_kmh / 3.6, track=profile, approach=5.0, tail=0.3, record_nodes=nodes,
                    floor_points=[[0.0, 0.0], [8.0, 1.0]], options=tb.ISIOptions(scheme="aitken"))
    r.static_node_displacement = bridge.run_static_loads(r.wheelset_position, r.static_forces, record_nodes=nodes)
    modes = bridge.modes(8)
    r.metadata["bridge_info"] = {
        "spans": [[0.0, 24.0]], "frequencies": modes.frequencies.tolist(), "mode_kinds": modes.kinds,
        "track_type": "ballasted", "rail_spacing": 1.435, "record_node_x": [24.0 * k / 16 for k in nodes],
        "record_node_span": [0] * 17, "deck_nodes": list(range(17))}
    r.metadata["train_info"] = {"coach_length": 24.775}
    return r


@pytest.fixture(scope="session")
def small_run():
    return run_light_girder()


@pytest.fixture(scope="session")
def small_sweep():
    return [run_light_girder(v) for v in (200.0, 250.0, 300.0)]
