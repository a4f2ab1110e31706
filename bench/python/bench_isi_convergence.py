"""Passes to convergence of the ISI per acceleration scheme, over speeds 160–420 km/h, for the
32 m box girder (22.2 t/m, f1 = 6.3 Hz) and light 24 m girders (22, 12, 6 t/m at f1 = 3 Hz and
3 t/m at f1 = 2 Hz; and the torsionally light 24 m, 6 t/m girder with a torsional mass
inertia of 653 kg m²/m), an 8-car ICE3-type train on German low-disturbance irregularities
(2–80 m, fixed seed; with 1–2 m wavelengths the rigidly rail-following wheelsets unload the
wheels completely at 420 km/h), tolerance 1e-4, at most 60 passes: the cases of docs/method.md §1.6.

Each converged FE-bridge run is also compared with the fully coupled solver on the same grid
(``method="coupled"``, the discrete fixed point): ``error_forces`` = ‖F_isi − F_coupled‖ /
‖F_coupled − F_static‖ and ``error_deck`` = the same for the deck displacements under the wheels
(z, b0·θ, y), so that a scheme cannot buy passes with accuracy. The moving-mass rows run the FE
bridge carrying the wheelset inertia (``ISIOptions(moving_masses=True)``).

Arguments: ``bridges`` (comma-separated indices into :func:`bridges`, default all).

Writes bench/results/isi_convergence.json and prints a table ("–" = not converged).
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_THREAD_LIMIT", str(os.cpu_count() or 1))

import numpy as np  # noqa: E402

import trainbridge as tb  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))
from cases import light_girder, narrow_light_girder  # noqa: E402

SPEEDS_KMH = (160, 200, 240, 280, 320, 360, 420)
SCHEMES = ("none", "relaxation", "aitken", "iqn-ils")
# (label, scheme, moving masses, modes): the FE bridge with every scheme, and the FE bridge
# carrying the wheelset masses (docs/method.md §6 item 2), so that every row has the coupled solver's
# fixed point as its reference
VARIANTS = tuple((s, s, False, None) for s in SCHEMES) + (("none + moving masses", "none", True, None),
                                                          ("iqn-ils + moving masses", "iqn-ils", True, None))


def box_girder_32m() -> tb.Bridge:
    section = tb.Section(E=3.45e10, nu=0.2, A=8.8889, Iy=10.947, Iz=86.216, J=22.650, rho=2500.0)
    return tb.Bridge.girder([32.0], 16, section, damping=0.02, name="32 m box, 22.2 t/m")


def bridges():
    yield box_girder_32m()
    for m in (22e3, 12e3, 6e3):
        yield light_girder(m, f1=3.0)
    yield light_girder(3e3, f1=2.0)
    yield narrow_light_girder(6e3, polar_inertia=653.0)  # torsionally light (tests/cases.py)


def main(speeds=SPEEDS_KMH, variants=VARIANTS, which=None) -> list[dict]:
    train = tb.Train.from_library("ice3_8car")
    track = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=700.0, dx=0.25, band=(2.0, 80.0),
                                seed=2013, x_start=-350.0)
    rows = []
    for index, bridge in enumerate(bridges()):
        if which is not None and index not in which:
            continue
        for v in speeds:
            try:
                reference = tb.simulate(bridge, train, v / 3.6, track=track, approach=20.0, tail=0.5, method="coupled")
            except tb.TrainbridgeError:  # contact loss: no reference
                reference = None
            for label, scheme, moving, modes in variants:
                opts = tb.ISIOptions(scheme=scheme, tolerance=1e-4, max_passes=60, on_failure="flag",
                                     moving_masses=moving)
                t0 = time.perf_counter()
                try:
                    import warnings

                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore")
                        r = tb.simulate(bridge, train, v / 3.6, track=track, approach=20.0, tail=0.5, options=opts,
                                        modes=modes)
                    it = r.iteration
                    row = {"bridge": bridge.name, "speed_kmh": v, "scheme": label, "passes": it.passes,
                           "converged": it.converged, "wall_s": time.perf_counter() - t0,
                           "vehicles_s": it.wall_time_vehicles, "bridge_s": it.wall_time_bridge,
                           "final_residual": it.force_residual[-1] if it.force_residual else math.nan,
                           "final_deck_residual": it.deck_residual[-1] if it.deck_residual else math.nan,
                           # the deck check that confirmed the stop is one bridge pass more
                           "bridge_passes": it.passes + int(it.converged and it.message.startswith("deck residual")),
                           "message": it.message[:300]}
                    if reference is not None and modes is None and it.converged:
                        row.update(deviation_from_coupled(r, reference))
                except tb.TrainbridgeError as err:
                    row = {"bridge": bridge.name, "speed_kmh": v, "scheme": label, "passes": None, "converged": False,
                           "error": str(err)[:200]}
                rows.append(row)
                print(json.dumps(row), flush=True)
    out = ROOT / "bench" / "results" / ("isi_convergence.json" if which is None else
                                         f"isi_convergence_{'_'.join(map(str, sorted(which)))}.json")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(rows, indent=1))
    print_table(rows)
    return rows


def deviation_from_coupled(r, reference) -> dict:
    b0 = 0.75  # m: roll at the rails, as the ISI deck residual
    scale = np.array([1.0, b0, 1.0])

    def deck(x):
        return x.deck_motion[..., [0, 3, 6]] * scale

    dyn = reference.forces - reference.static_forces[None]
    return {"error_forces": float(np.linalg.norm(r.forces - reference.forces) / np.linalg.norm(dyn)),
            "error_deck": float(np.linalg.norm(deck(r) - deck(reference)) / np.linalg.norm(deck(reference)))}


def print_table(rows):
    names = list(dict.fromkeys(r["bridge"] for r in rows))
    for name in names:
        print(f"\n{name}")
        print(f"{'scheme':24s}" + " ".join(f"{v:>5d}" for v in SPEEDS_KMH))
        for scheme in [v[0] for v in VARIANTS]:
            cells = []
            for v in SPEEDS_KMH:
                r = next((x for x in rows if x["bridge"] == name and x["scheme"] == scheme and x["speed_kmh"] == v),
                         None)
                cells.append("  n/r" if r is None else (f"{r['passes']:5d}" if r["converged"] else "    –"))
            print(f"{scheme:24s}" + " ".join(cells))
        print("largest deviation from the coupled solver (forces, deck) per scheme:")
        for scheme in [v[0] for v in VARIANTS]:
            got = [x for x in rows if x["bridge"] == name and x["scheme"] == scheme and "error_forces" in x]
            if got:
                worst_forces, worst_deck = max(x["error_forces"] for x in got), max(x["error_deck"] for x in got)
                print(f"  {scheme:24s} {worst_forces:.2e} {worst_deck:.2e}")


if __name__ == "__main__":
    main(which=None if len(sys.argv) < 2 else {int(i) for i in sys.argv[1].split(",")})
