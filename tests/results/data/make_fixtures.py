"""Write the results files of tests/results/data/ and the facts of what the package reads from them.

Run once, with the code of the commit named in README.md (the results-file code before the one
schema), from the repository root: ``.venv/bin/python tests/results/data/make_fixtures.py``.
test_old_files.py then reads the files with today's code and compares what it gets with these
facts: the independent check that files of that format still read the same.
"""

import json
import sys
import warnings
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE.parents[1]), str(HERE.parent.parent)]  # tests/ (cases.py), tests/results

import numpy as np  # noqa: E402

import trainbridge as tb  # noqa: E402
from trainbridge import load_effects as le  # noqa: E402
from trainbridge.crossing import TrainRun  # noqa: E402
from trainbridge.results import Result  # noqa: E402

from results.file_digest import result_facts  # noqa: E402
from results.result_case import FLOOR_POINTS, SCENARIO_TEXT  # noqa: E402


def isi_run():
    """One ICE3 motor car through the ISI over a light 24 m girder on a German low-disturbance track,
    two record nodes, two floor points, a scenario text, and a synthetic static_node_displacement
    holding the values a lossy format would change (NaN, +-inf, -0.0, a subnormal, the float64
    extremes)."""
    from cases import light_girder

    train = tb.Train([tb.Vehicle.from_library("ice3_motor")], name="ICE3 motor")
    track = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=120.0, dx=0.5,
                                band=(2.0, 80.0), seed=1, x_start=-40.0)
    result = tb.simulate(light_girder(12e3, elements=8), train, 250 / 3.6, track=track, approach=2.0, tail=0.05,
                         dt=4e-3, record_nodes=[2, 4], floor_points=FLOOR_POINTS)
    static = np.random.default_rng(5).normal(scale=1e-3, size=result.node_displacement.shape)
    static.reshape(-1)[:7] = [np.nan, np.inf, -np.inf, -0.0, 5e-324, np.finfo(float).max, np.finfo(float).tiny]
    result.static_node_displacement = static
    result.metadata.update(scenario=SCENARIO_TEXT, case={"speed": 250 / 3.6, "speed_kmh": 250.0})
    return result


def moving_force_run():
    """Moving forces on a 24 m girder with load effects at the midspan and the reactions."""
    section = tb.Section(E=3.45e10, nu=0.2, A=4.8, Iy=0.42, Iz=8.4, J=0.42, rho=2500.0, polar_inertia=2.2e4)
    bridge = tb.Bridge.girder([24.0], 8, section, name="24 m, 12 t/m")
    train = tb.Train([tb.Vehicle.from_library("ice3_motor")]).as_moving_forces()
    result = tb.simulate(bridge, train, 200 / 3.6, approach=1.0, tail=0.05, dt=4e-3)
    result.load_effects = le.for_result(bridge, result, ["midspans", "reactions"])
    return result


def two_trains_braking():
    """Two ICE3 motor cars (moving forces) meeting on a double-track 24 m deck, one braking (a speed history)."""
    from trainbridge import motion

    section = tb.Section(E=3.4e10, nu=0.2, A=8.0, Iy=6.0, Iz=40.0, J=8.0, rho=2500.0, polar_inertia=1.15e5)
    bridge = tb.Bridge.girder([24.0], 8, section, track_eccentricity=2.3, name="double track")
    bridge.add_track_line(bridge.track_lines[0].nodes, eccentricity=-2.3, name="track 2")
    train = tb.Train([tb.Vehicle.from_library("ice3_motor")], name="ICE3 motor").as_moving_forces()
    runs = [TrainRun(train, motion=motion.ConstantAcceleration(70.0, -0.8), track_line=0, direction=+1),
            TrainRun(train, 60.0, track_line=1, direction=-1)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        return tb.simulate(bridge, runs, None, dt=8e-3, tail=0.0, record_nodes=[4], sections=["reactions"])


def coupled_braking():
    """One ICE3 motor car braking from 200 km/h at 1.2 m/s² over the light 24 m girder, through the
    fully coupled solver (a speed history; the coupled solver's iteration record)."""
    from cases import light_girder
    from trainbridge.motion import ConstantAcceleration

    train = tb.Train([tb.Vehicle.from_library("ice3_motor")], name="ICE3 motor")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        return tb.simulate(light_girder(12e3, elements=8), train, None, method="coupled", dt=4e-3, approach=2.0,
                           tail=0.05, motion=ConstantAcceleration(200 / 3.6, -1.2), record_nodes=[4])


CASES = {"isi_vehicles": (isi_run, {"compress": True}),
         "isi_vehicles_float32_no_deck": (isi_run, {"compress": True, "precision": "float32",
                                                          "channels": ["wheel_forces", "vehicles", "iteration"]}),
         "moving_force_load_effects": (moving_force_run, {"compress": True}),
         "two_trains_braking": (two_trains_braking, {"compress": True}),
         "coupled_braking": (coupled_braking, {"compress": True})}


def main():
    facts = {"package_version": tb.__version__}
    made = {}
    for name, (make, options) in CASES.items():
        result = made.setdefault(make, make())
        for suffix in (".nc", ".npz"):
            path = result.save(HERE / f"{name}{suffix}", **options)
            facts[path.name] = result_facts(Result.load(path))
    (HERE / "facts.json").write_text(json.dumps(facts, indent=1, sort_keys=True) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
