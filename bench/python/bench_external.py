"""External bridges: passes and wall time per pass of the live OpenSees bridge and the batch bridge
against our own FE bridge on the same girder, and the share of the exchange in a batch pass.

The 3 x 32 m box girder of trainbridge.samples.opensees_box_girder (OpenSees elasticBeamColumn,
``elements_per_span`` per span, lumped missing torsional inertia), a ``n_cars``-car ICE3-type
train at 300 km/h on German low-disturbance track (seed 2013), dt = 1 ms, 20 m approach, 0.3 s
tail. Three ISI runs: on our import of the matrices OpenSees prints (our own FE pass), with the
live OpenSees model and with the batch job examples/external/opensees_batch_job.py (one process
per pass). Per pass: the bridge's wall time (IterationRecord.wall_time_bridge / passes); for the
batch pass its parts (inputs written, job run, response read — BatchBridge.timings — and, inside
the job, OpenSees' analysis — the job's job_timing.json): the exchange is everything but the
analysis (file writing and reading on both sides, process start and imports). Also one live pass
with recorders to a file (``-precision 17``, text) instead of nodeDisp/nodeVel/nodeAccel per step.

    python bench/python/bench_external.py [elements_per_span [n_cars]]
"""

from __future__ import annotations

import functools
import json
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_THREAD_LIMIT", str(os.cpu_count() or 1))

import numpy as np  # noqa: E402

import trainbridge as tb  # noqa: E402
from trainbridge.bridge import TrackLine  # noqa: E402
from trainbridge.external import BatchBridge, OpenSeesBridge  # noqa: E402
from trainbridge.interop.bridges import load_bridge  # noqa: E402

from trainbridge.samples import opensees_box_girder as model  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]

JOB = ROOT / "examples" / "external" / "opensees_batch_job.py"


def recorder_pass(bridge: OpenSeesBridge, load) -> float:
    """One live pass recording the deck by Node recorders to text files (-precision 17) and one
    analyze(n_steps) call, read back by numpy: the alternative to per-step queries."""
    import openseespy.opensees as ops

    labels, components, values = bridge.nodal_loads(load)
    t0 = time.perf_counter()
    bridge._clear_loads(ops)
    for j, (node, component) in enumerate(zip(labels, components)):
        ops.timeSeries("Path", j + 1, "-dt", load.dt, "-values", *values[:, j].tolist())
        ops.pattern("Plain", j + 1, j + 1)
        unit = [0.0] * 6
        unit[int(component)] = 1.0
        ops.load(int(node), *unit)
        bridge._series.append(j + 1)
    ops.constraints("Plain"), ops.numberer("RCM"), ops.system("BandSPD")
    ops.algorithm("Linear", "-factorOnce"), ops.integrator("Newmark", 0.5, 0.25), ops.analysis("Transient")
    with tempfile.TemporaryDirectory() as tmp:
        files = [Path(tmp) / f"{q}.out" for q in ("disp", "vel", "accel")]
        for path, q in zip(files, ("disp", "vel", "accel")):
            ops.recorder("Node", "-file", str(path), "-precision", 17, "-node", *[int(n) for n in bridge.deck_labels],
                         "-dof", 1, 2, 3, 4, 5, 6, q)
        ops.analyze(load.n_samples - 1, load.dt)
        ops.remove("recorders")
        histories = [np.loadtxt(p).reshape(load.n_samples - 1, -1, 6) for p in files]
    elapsed = time.perf_counter() - t0
    bridge._clear_loads(ops)
    assert histories[0].shape[1] == len(bridge.deck_labels)
    return elapsed


def main(elements_per_span: int = 8, n_cars: int = 2) -> list[dict]:
    line = TrackLine(nodes=tuple(model.deck_nodes(elements_per_span)), eccentricity=model.TRACK_ECCENTRICITY,
                     height=model.TRACK_HEIGHT, half_gauge=model.HALF_GAUGE)
    live = OpenSeesBridge(functools.partial(model.build, elements_per_span), [line], name="box girder")
    imported = load_bridge(live.export_matrices())
    full = tb.Train.from_library("ice3_8car")
    train = tb.Train(full.vehicles[:n_cars], full.positions[:n_cars], name=f"ice3_{n_cars}car")
    track = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=320.0, dx=0.25, band=(2.0, 80.0),
                                seed=2013, x_start=-110.0)
    run = dict(track=track, dt=1e-3, approach=20.0, tail=0.3)
    rows = []
    with tempfile.TemporaryDirectory() as work:
        batch = BatchBridge([sys.executable, str(JOB), "{pass_dir}", "--elements-per-span", str(elements_per_span)],
                            node_labels=live.deck_labels, coordinates=live.deck_coordinates, track_lines=[line],
                            work_dir=work, name="batch box girder")
        from trainbridge.interop.modal_table import bridge_table

        # the modal route: the imported model's 24 lowest modes (past the EN 1990 A2 cut-off of
        # this deck, max(30 Hz, 1.5 f1, f3)) as a modal table at the deck nodes
        modal = tb.ModalBridge.from_table(bridge_table(imported, 24), track_lines=[imported.track_lines[0]],
                                          name="modal table (24 modes)")
        for name, bridge in (("own FE (imported matrices)", imported), ("modal table, 24 modes", modal),
                             ("live OpenSees", live), ("batch OpenSees job", batch)):
            t0 = time.perf_counter()
            result = tb.simulate(bridge, train, 300 / 3.6, **run)
            total = time.perf_counter() - t0
            it = result.iteration
            row = {"bridge": name, "elements_per_span": elements_per_span, "steps": len(result.time),
                   "passes": it.passes, "run_s": total, "bridge_per_pass_s": it.wall_time_bridge / it.passes}
            if bridge is batch:
                jobs = [json.loads((Path(work) / f"pass_{k + 1}" / "job_timing.json").read_text())
                        for k in range(len(batch.timings))]
                per_pass = [t["write"] + t["run"] + t["read"] for t in batch.timings]
                analysis = [j["analysis_s"] for j in jobs]
                row["exchange_share"] = float(np.median([(p - a) / p for p, a in zip(per_pass, analysis)]))
                row["write_s"] = float(np.median([t["write"] for t in batch.timings]))
                row["read_s"] = float(np.median([t["read"] for t in batch.timings]))
                row["job_outside_analysis_s"] = float(np.median([t["run"] - a for t, a in zip(batch.timings,
                                                                                              analysis)]))
            rows.append(row)
            print(json.dumps(row), flush=True)
        from trainbridge.subsystems import BridgeLoad

        forces = result.forces
        load = BridgeLoad.build(result.dt, result.wheelset_position, forces, speed=np.full(forces.shape[:2], 300 / 3.6))
        t0 = time.perf_counter()
        live.run_pass(load)
        step = time.perf_counter() - t0
        recorders = recorder_pass(live, load)
        row = {"live_pass_step_queries_s": step, "live_pass_recorders_s": recorders}
        rows.append(row)
        print(json.dumps(row), flush=True)
    live.close()
    print("load average:", os.getloadavg(), flush=True)
    return rows


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:3]))
