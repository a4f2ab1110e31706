"""Run time and disk use of a scenario, before it is run (``trainbridge info``).

Disk: a results file holds the float64 histories that :meth:`Scenario.memory_estimate` counts
(``result``), halved with ``[output] precision = "float32"``; compression (``compress = true``)
shrinks it by a data-dependent factor, so the figure is the uncompressed size (an upper bound). A
sweep writes one such file per case when ``[output] histories = "all"``; with ``"governing"`` (the
default) or ``"none"`` it keeps fewer history files, so the sweep figure is an upper bound.

Run time, from a calibration run on this machine, now: a bridge pass of :data:`CALIBRATION_STEPS`
time steps under the train's axle loads (the scenario's bridge, time step, modes and recorded
nodes; timed after a first run that factorises and sets up) gives the bridge's seconds per step
t_b, and a pass of the train over a rigid track of as many steps the vehicles' t_v. A case of n
time steps then takes about ``n (passes (t_b + t_v) + t_b)``: ``passes`` bridge and vehicle
passes (:data:`ISI_PASSES` assumed for the inter-system iteration, 1 for the coupled solver and
for moving forces) and the quasi-static bridge pass. The passes the iteration really needs, the
set-up, the output and the checks are not in it: on five bundled cases the run took 0.96 to 2.6
times the estimate (README, "Set-up times").
"""

from __future__ import annotations

import math
import textwrap

KMH = 1.0 / 3.6  # m/s per km/h

#: passes assumed for an inter-system iteration (bridge and vehicle passes each, the initial pass
#: included; IQN-ILS at tolerance 1e-4 needed 6 to 9 on the bundled examples)
ISI_PASSES = 8
#: time steps of the calibration passes: long enough to dwarf the set-up, short enough for info
CALIBRATION_STEPS = 400
#: a first, short calibration pass; when it shows that the full one would take more than
#: CALIBRATION_BUDGET seconds (a model of 10^6 DOFs), its figure is the estimate
SHORT_CALIBRATION_STEPS = 20
CALIBRATION_BUDGET = 5.0


def _method(scenario) -> str:
    if getattr(scenario.spec.train, "moving_forces", False):
        return "moving_forces"
    return scenario.method()  # "auto" resolved: the solver the run takes


def calibrate(scenario, speed: float, train: str | None) -> tuple[float, float]:
    """Seconds per time step of one bridge pass and of one vehicle pass, measured now."""
    import time

    from trainbridge.bridge import Bridge

    bridge = scenario.build_bridge()
    if not isinstance(bridge, Bridge):
        raise TypeError("an external bridge")
    built = scenario.build_train(train)
    dt = scenario.time_step(speed)
    duration = CALIBRATION_STEPS * dt
    modes = scenario.spec.analysis.modes
    extra = {"modes": modes} if modes else {}
    extra["record_nodes"] = scenario.record_nodes()  # a run records them all: a large share of its cost
    args = (built.axle_loads, built.axle_positions, speed, dt)
    short = SHORT_CALIBRATION_STEPS * dt
    bridge.run_moving_forces(*args, duration=short, **extra)  # factorises (cached per model and dt)
    t0 = time.perf_counter()
    bridge.run_moving_forces(*args, duration=short, **extra)
    t_bridge = (time.perf_counter() - t0) / SHORT_CALIBRATION_STEPS
    if t_bridge * CALIBRATION_STEPS <= CALIBRATION_BUDGET:  # else a large model: the short pass says enough
        t0 = time.perf_counter()
        bridge.run_moving_forces(*args, duration=duration, **extra)
        t_bridge = (time.perf_counter() - t0) / CALIBRATION_STEPS
    t_vehicle = 0.0
    if _method(scenario) != "moving_forces":
        excitations = built.rigid_track_excitations(speed, dt, CALIBRATION_STEPS)
        threads = scenario.spec.analysis.threads
        built.run(excitations, speed, dt, threads=threads)  # the vehicles' matrices and thread start-up
        t0 = time.perf_counter()
        built.run(excitations, speed, dt, threads=threads)
        t_vehicle = (time.perf_counter() - t0) / CALIBRATION_STEPS
    return t_bridge, t_vehicle


def case_estimate(scenario, speed: float, train: str | None, per_step=None) -> dict:
    """Samples, estimated seconds and results-file bytes of one case (``per_step``: the
    calibration of :func:`calibrate`, measured here when not given)."""
    method = _method(scenario)
    n_samples = scenario.n_samples(speed, train)
    passes = ISI_PASSES if method == "isi" else 1
    seconds, note = None, ""
    try:
        t_bridge, t_vehicle = per_step or calibrate(scenario, speed, train)
        seconds = n_samples * (passes * (t_bridge + t_vehicle) + t_bridge)
    except TypeError:
        note = "not estimated: the bridge runs in another program"
    memory = scenario.memory_estimate(speed, train)
    output = scenario.output
    factor = 0.5 if getattr(output, "precision", "float64") == "float32" else 1.0
    return {"speed_kmh": speed / KMH, "train": scenario.build_train(train).name, "method": method,
            "n_samples": n_samples, "passes": passes, "seconds": seconds, "note": note,
            "file_bytes": int(memory["result"] * factor), "compressed": bool(getattr(output, "compress", False))}


def estimate(scenario) -> dict:
    """Per case at the slowest and the fastest speed, and the whole sweep (every case): one
    calibration per train at the fastest speed (its time step serves every case of the train)."""
    fastest = max(scenario.speeds)
    per_step = {}
    for name in scenario.train_names:
        try:
            per_step[name] = calibrate(scenario, fastest, name)
        except TypeError:
            per_step[name] = None
    shown = [case_estimate(scenario, v, n, per_step[n] or (math.nan, math.nan))
             for v in sorted({min(scenario.speeds), fastest}) for n in scenario.train_names]
    only = scenario.train_names[0]  # a case of a one-train scenario names no train
    every = [case_estimate(scenario, c.speed, c.train, per_step[only if c.train is None else c.train]
                           or (math.nan, math.nan)) for c in scenario.cases]
    for c in shown + every:
        if c["seconds"] is not None and math.isnan(c["seconds"]):
            c["seconds"], c["note"] = None, "not estimated: the bridge runs in another program"
    histories = getattr(scenario.output, "histories", "all")
    seconds = [c["seconds"] for c in every]
    limit, source = scenario.memory_limit()  # the guard of run and sweep
    peak = max(scenario.memory_estimate(min(scenario.speeds), n)["peak"] for n in scenario.train_names)
    return {"cases": shown, "n_cases": len(every),
            "sweep_seconds": None if any(s is None for s in seconds) else sum(seconds),
            "sweep_file_bytes": sum(c["file_bytes"] for c in every), "histories": histories,
            "sweep_bytes_bound": histories != "all",
            "memory": {"peak_bytes": peak, "limit_bytes": limit, "limit_source": source,
                       "refused": limit is not None and peak > limit},
            "calibration": {str(scenario.build_train(n).name):
                            (None if v is None else {"bridge_s_per_step": v[0], "vehicle_s_per_step": v[1]})
                            for n, v in per_step.items()},
            "rule": f"run = n_steps (passes (t_b + t_v) + t_b), t_b and t_v the seconds per step of a "
                    f"{CALIBRATION_STEPS}-step bridge and vehicle pass timed now ({SHORT_CALIBRATION_STEPS} steps of "
                    f"the bridge when 400 would take over {CALIBRATION_BUDGET:g} s); disk = the float64 "
                    f"histories (halved for float32), uncompressed"}


def _duration(seconds) -> str:
    if seconds is None:
        return "not estimated (the calibration needs our own FE bridge)"
    if seconds < 90:
        return f"~{seconds:.2g} s"
    if seconds < 5400:
        return f"~{seconds / 60:.2g} min"
    return f"~{seconds / 3600:.2g} h"


def _size(n: int) -> str:
    return f"{n / 2**20:.1f} MiB" if n < 2**30 else f"{n / 2**30:.2f} GiB"


def estimate_lines(est: dict) -> list[str]:
    """The estimates as lines of at most 100 columns."""
    items = []
    for speed in sorted({c["speed_kmh"] for c in est["cases"]}):  # the largest over the trains
        group = [c for c in est["cases"] if c["speed_kmh"] == speed]
        c = max(group, key=lambda c: (c["seconds"] or 0.0, c["file_bytes"]))
        which = c["train"] if len(group) == 1 else f"the largest of {len(group)} trains"
        passes = f" ({c['passes']} passes assumed)" if c["method"] == "isi" and c["seconds"] is not None else ""
        items.append(f"one case at {speed:g} km/h ({which}): run {_duration(c['seconds'])}{passes}; "
                     f"results file {_size(max(g['file_bytes'] for g in group))}"
                     f"{' before compression' if c['compressed'] else ''}")
    bound = "at most " if est["sweep_bytes_bound"] else ""
    run = _duration(est["sweep_seconds"])
    items.append(f"sweep of {est['n_cases']} case(s): run {run}{' on one worker' if est['sweep_seconds'] else ''}; "
                 f"{bound}{_size(est['sweep_file_bytes'])} of case files (histories = {est['histories']!r})")
    memory = est.get("memory")
    if memory:
        limit = "no limit known" if memory["limit_bytes"] is None else \
            f"limit {_size(memory['limit_bytes'])} ({memory['limit_source']})"
        verdict = ": run and sweep refuse it ([analysis] max_memory or --allow-large to override)" \
            if memory["refused"] else ""
        items.append(f"memory: the slowest case peaks at about {_size(memory['peak_bytes'])}; {limit}{verdict}")
    items.append(f"rule: {est['rule']}")
    lines = ["estimates (rough: the machine, its load and the passes needed change them):"]
    for item in items:
        lines += textwrap.wrap(item, 100, initial_indent="  ", subsequent_indent="    ")
    return lines


__all__ = ["CALIBRATION_STEPS", "ISI_PASSES", "calibrate", "case_estimate", "estimate", "estimate_lines"]
