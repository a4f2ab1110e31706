"""Full-interaction sweep cases at the cost of their passes: per-case wall time, before and after.

The case of the goal (issue "1 000 interaction cases in minutes"): the bundled scenario
``examples/scenarios/box_girder_ice3.toml`` (3 x 32 m PC box girders, 10 elements per span, 8-car
ICE3-type train, German low-interference track 2-80 m, 0.05 m of travel per step, 50 m approach,
1 s of free vibration, two car-body floor points), over ``--speeds`` x ``--samples`` cases, one
thread per case as a sweep worker runs it (``threads=1``). Two contenders, interleaved case by
case in one process (the same machine load for both):

- ``before`` (today's HEAD behaviour): ``method = "isi"``, the rail excitation evaluated vehicle by
  vehicle and row by row on every case (the path ``Train.rigid_track_excitations`` takes), the
  quasi-static pass solved for every case, a results file per case (``Result.save``,
  uncompressed);
- ``after``: the scenario's default ``method = "auto"`` (the coupled solver for this case), the
  irregularity of a sample evaluated on the grids of its wheelset rows once and kept for every
  speed (``TrackProfile.on_grid``), the quasi-static pass kept over the speeds at the same
  travel per step, no results file per case (a sweep writes the peaks into one
  dataset and histories only for the governing cases); the write of a results file is measured
  beside it all the same.

Each case is split into ``setup`` (the run plan, the subsystems and the rail excitation:
``trainbridge.isi._prepare``), ``simulation`` (the passes, or the coupled run, and the result
assembly inside ``simulate``), ``static`` (the scenario's quasi-static pass and metadata),
``indices`` (the sweep's per-case peaks, ``trainbridge.sweep.peaks.case_peaks``) and ``write``.
The projection to 1 000 cases on 2 cores is the measured mean per case times 1 000 / 2 (two
workers, each one case at a time), stated as such; the floor is what one pass costs here.

Usage: ``python bench/python/bench_interaction_sweep.py [--speeds 250,300,350] [--samples 2]``.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from trainbridge import isi  # noqa: E402
from trainbridge.scenario import load_scenario  # noqa: E402
from trainbridge.subsystems import TrainSubsystem  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "examples" / "scenarios" / "box_girder_ice3.toml"
PARTS = ("setup", "simulation", "static", "indices", "write")


def _scenario(directory: Path, method: str | None, samples: int):
    """The bundled scenario with ``method`` (None: the default, "auto") and ``samples`` seeds."""
    text = SCENARIO.read_text()
    text = text.replace('method = "isi"\n', "" if method is None else f'method = "{method}"\n')
    text = text.replace("seed = 2013\n", f"seed = 2013\nsamples = {samples}\n")
    path = directory / f"ice3_{method or 'auto'}.toml"
    path.write_text(text)
    return load_scenario(path)


def _per_vehicle_excitation(self, plan, profile):
    """Today's HEAD path: vehicle by vehicle, every wheelset row evaluated on its own."""
    excitations = self.train.rigid_track_excitations(plan.speed, plan.dt, plan.n_steps, profile=profile,
                                                     x_front=plan.front_at_t0)
    return np.concatenate(excitations, axis=1)


class _Timer:
    """Times isi._prepare (the set-up inside simulate) while installed."""

    def __init__(self):
        self.prepare = 0.0
        self._original = isi._prepare

    def __enter__(self):
        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return self._original(*args, **kwargs)
            finally:
                self.prepare += time.perf_counter() - t0

        isi._prepare = timed
        return self

    def __exit__(self, *exc):
        isi._prepare = self._original


def run_case(scenario, case, contender: str, directory: Path) -> dict:
    from trainbridge.sweep.peaks import case_peaks

    original = TrainSubsystem.rigid_track_excitation
    simulate = isi.simulate
    spent = {"simulate": 0.0}

    def timed_simulate(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return simulate(*args, **kwargs)
        finally:
            spent["simulate"] += time.perf_counter() - t0

    if contender == "before":
        TrainSubsystem.rigid_track_excitation = _per_vehicle_excitation
    isi.simulate = timed_simulate
    try:
        with _Timer() as timer:
            t0 = time.perf_counter()
            result = scenario.run(case.speed, train=case.train, threads=1, seed=case.seed)
            t_run = time.perf_counter() - t0
    finally:
        TrainSubsystem.rigid_track_excitation = original
        isi.simulate = simulate
    t0 = time.perf_counter()
    case_peaks(result)
    t_indices = time.perf_counter() - t0
    path = directory / f"{contender}-{case.file_stem}.nc"
    t0 = time.perf_counter()
    result.save(path, compress=False)
    t_write = time.perf_counter() - t0
    path.unlink()
    it = result.iteration
    row = {"contender": contender, "speed_kmh": round(case.speed * 3.6, 2), "seed": case.seed,
           "method": it.method, "passes": it.passes, "n_samples": len(result.time),
           "setup": timer.prepare, "simulation": spent["simulate"] - timer.prepare,
           "static": t_run - spent["simulate"], "indices": t_indices, "write": t_write,
           "vehicle_passes": it.wall_time_vehicles, "bridge_passes": it.wall_time_bridge}
    row["total_without_write"] = t_run + t_indices
    row["total"] = row["total_without_write"] + t_write
    return row


def main(speeds_kmh=(250.0, 300.0, 350.0), samples: int = 2, warm: bool = True) -> dict:
    load = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        directory = Path(tmp)
        scenarios = {"before": _scenario(directory, "isi", samples), "after": _scenario(directory, None, samples)}
        if warm:  # imports, first factorisations and plans: a worker pays them once, not per case
            for name, s in scenarios.items():
                run_case(s, s.cases_at([speeds_kmh[0] / 3.6 + 1.0])[0], name, directory)
            scenarios["after"]._tracks.clear()  # the measured cases start from fresh samples
            scenarios["after"].__dict__.pop("_static_blocks", None)
        rows = []
        cases = scenarios["after"].cases_at([v / 3.6 for v in speeds_kmh])
        for k, case in enumerate(cases):
            order = ("before", "after") if k % 2 == 0 else ("after", "before")
            for name in order:
                if name == "before":  # HEAD built one sample per speed and kept neither grids nor static passes
                    scenarios["before"]._tracks.clear()
                    scenarios["before"].__dict__.pop("_static_blocks", None)
                rows.append(run_case(scenarios[name], case, name, directory))
                r = rows[-1]
                print(f"{name:6s} {r['speed_kmh']:6.1f} km/h seed {r['seed']} {r['method']:7s} passes {r['passes']}: "
                      + ", ".join(f"{p} {r[p]:.3f}" for p in PARTS) + f" | total {r['total']:.3f} s", flush=True)
    summary = {"load_before": load, "load_after": os.getloadavg(), "n_cases": len(cases),
               "speeds_kmh": list(speeds_kmh), "samples": samples, "cases": rows, "contenders": {}}
    for name in ("before", "after"):
        mine = [r for r in rows if r["contender"] == name]
        mean = {p: statistics.fmean(r[p] for r in mine) for p in PARTS + ("total", "total_without_write")}
        summary["contenders"][name] = mean
        print(f"{name}: mean per case over {len(mine)} cases: " + ", ".join(f"{p} {mean[p]:.3f} s" for p in PARTS)
              + f"; total {mean['total']:.3f} s, without the write {mean['total_without_write']:.3f} s")
    before, after = summary["contenders"]["before"], summary["contenders"]["after"]
    # a sweep after: no results file per case; before: one per case (HEAD)
    per_case_after, per_case_before = after["total_without_write"], before["total"]
    summary["projection_1000_cases_2_cores_s"] = {"before": 1000 * per_case_before / 2,
                                                  "after": 1000 * per_case_after / 2}
    summary["after_over_before"] = per_case_after / per_case_before
    print(f"projection from {len(cases)} measured cases each: 1000 cases on 2 cores (2 workers, one case each at a "
          f"time) before {1000 * per_case_before / 2:.0f} s, after {1000 * per_case_after / 2:.0f} s "
          f"(after/before {per_case_after / per_case_before:.2f}); load average {load[0]:.2f} at the start, "
          f"{summary['load_after'][0]:.2f} at the end")
    isi_rows = [r for r in rows if r["method"] == "isi"]
    coupled_rows = [r for r in rows if r["method"] == "coupled"]
    if isi_rows:
        per_pass = statistics.fmean((r["vehicle_passes"] + r["bridge_passes"]) / max(r["passes"], 1) for r in isi_rows)
        summary["isi_seconds_per_pass"] = per_pass
        print(f"floor: one ISI pass (bridge + vehicles) {per_pass:.3f} s, "
              f"{statistics.fmean(r['passes'] for r in isi_rows):.1f} passes per case")
    if coupled_rows:
        summary["coupled_run_seconds"] = statistics.fmean(r["simulation"] for r in coupled_rows)
        print(f"floor: one coupled run {summary['coupled_run_seconds']:.3f} s (vehicles "
              f"{statistics.fmean(r['vehicle_passes'] for r in coupled_rows):.3f} s, bridge step and coupling "
              f"{statistics.fmean(r['bridge_passes'] for r in coupled_rows):.3f} s, "
              f"{statistics.fmean(r['n_samples'] for r in coupled_rows):.0f} steps)")
    return summary


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--speeds", default="250,300,350", help="speeds in km/h, comma-separated")
    parser.add_argument("--samples", type=int, default=2, help="irregularity samples (seeds 2013, 2014, ...)")
    parser.add_argument("--json", type=Path, help="write the rows and the summary here")
    args = parser.parse_args()
    out = main(tuple(float(v) for v in args.speeds.split(",")), args.samples)
    if args.json:
        args.json.write_text(json.dumps(out, indent=1))
