"""Worked example: the 3 x 32 m box girder as a live OpenSees model, crossed by an ICE3-type train
by the inter-system iteration, and the same crossing on the matrices OpenSees prints (imported as
our own FE bridge) and on our own girder by the fully coupled solver.

    python examples/external/opensees_box_girder.py

The model is trainbridge.samples.opensees_box_girder, which examples/external/box_girder_model.py
runs (OpenSees' elasticBeamColumn with consistent mass, fork supports, 2 % Rayleigh damping).
``OpenSeesBridge("box_girder_model.py", ...)`` runs the script as it is (16 elements per span); this
example passes ``build`` with 8 elements per span as a callable to keep the run short, as OpenSees'
time step costs grow with the number of elements
(bench/README.md, "External bridges").
"""

from __future__ import annotations

import functools
import time

import numpy as np

import trainbridge as tb
from trainbridge.bridge import TrackLine
from trainbridge.external import OpenSeesBridge
from trainbridge.interop.bridges import load_bridge
from trainbridge.samples import opensees_box_girder


def girder_model():
    """The OpenSees model's module (its numbers, node tags and ``build``)."""
    return opensees_box_girder


def own_girder(model, elements_per_span: int) -> tb.Bridge:
    """Our own Bridge.girder: the sample box girder (docs/samples.md, the OpenSees model's numbers)
    with the OpenSees script's Rayleigh coefficients."""
    bridge = tb.samples.box_girder_3x32(elements_per_span, damping=None, name="own box girder")
    a_m, a_k = model.rayleigh_coefficients()
    bridge.set_rayleigh_damping(mass_coefficient=a_m, stiffness_coefficient=a_k)
    return bridge


def peaks(result: tb.Result, bridge_extent=(0.0, 96.0)) -> dict[str, float]:
    """Peaks compared between the three runs: mid-span deflection and acceleration (record nodes),
    dynamic wheel load |P - P0| and lateral wheel force |H| while the wheelset is on the bridge
    (off it the irregularities alone decide them), car-body vertical and lateral acceleration."""
    on_bridge = (result.wheelset_position >= bridge_extent[0]) & (result.wheelset_position <= bridge_extent[1])
    dynamic = (result.forces - result.static_forces[None]) * on_bridge[:, :, None]
    out = {"deck_deflection": float(-result.node_displacement[:, :, 2].min()),
           "deck_acceleration": float(np.abs(result.node_acceleration[:, :, 2]).max()),
           "dynamic_wheel_load": float(np.abs(dynamic[:, :, :2]).max()),
           "lateral_wheel_force": float(np.abs(dynamic[:, :, 2:]).max())}
    for name, label in (("car_body_vertical_acceleration", "car_body.Z"), ("car_body_lateral_acceleration",
                                                                           "car_body.Y")):
        out[name] = max(float(np.abs(v.a[:, v.dof_labels.index(label)]).max()) for v in result.vehicles)
    return out


def main(elements_per_span: int = 8, n_cars: int = 2, speed_kmh: float = 300.0, verbose: bool = True,
         compare_own_isi: bool = False) -> dict:
    model = girder_model()
    line = TrackLine(nodes=tuple(model.deck_nodes(elements_per_span)), eccentricity=model.TRACK_ECCENTRICITY,
                     height=model.TRACK_HEIGHT, half_gauge=model.HALF_GAUGE, name="track")
    live = OpenSeesBridge(functools.partial(model.build, elements_per_span), [line], name="box girder")
    full = tb.Train.from_library("ice3_8car")
    train = tb.Train(full.vehicles[:n_cars], full.positions[:n_cars], name=f"ice3_{n_cars}car")
    track = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=320.0, dx=0.25, band=(2.0, 80.0),
                                seed=2013, x_start=-110.0)
    mid = elements_per_span // 2
    run = dict(track=track, dt=1e-3, approach=20.0, tail=0.3, floor_points=None)
    out = {"frequencies": live.frequencies(9)}
    imported = load_bridge(live.export_matrices())
    t0 = time.perf_counter()
    out["live"] = tb.simulate(live, train, speed_kmh / 3.6, record_nodes=[100 + mid, 200 + mid, 300 + mid], **run)
    out["live_seconds"] = time.perf_counter() - t0
    live.close()
    # the imported bridge keeps OpenSees' node tags as labels: its own numbers are their positions
    labels = list(np.asarray(imported.node_labels)) if hasattr(imported, "node_labels") else None
    record = [labels.index(t) for t in (100 + mid, 200 + mid, 300 + mid)] if labels else [mid, 2 * mid + 1 + mid,
                                                                                             4 * mid + 2 + mid]
    out["imported"] = tb.simulate(imported, train, speed_kmh / 3.6, record_nodes=record, **run)
    own = own_girder(model, elements_per_span)
    n = elements_per_span + 1
    out["coupled"] = tb.simulate(own, train, speed_kmh / 3.6, record_nodes=[mid, n + mid, 2 * n + mid],
                                 method="coupled", **run)
    if compare_own_isi:  # splits the deviation from the coupled run into ISI's share and the model's
        out["own_isi"] = tb.simulate(own, train, speed_kmh / 3.6, record_nodes=[mid, n + mid, 2 * n + mid], **run)
    out["peaks"] = {key: peaks(out[key]) for key in ("live", "imported", "coupled", "own_isi") if key in out}
    if verbose:
        print(f"OpenSees frequencies [Hz]: {np.round(out['frequencies'], 3)}")
        print(f"ISI with the live OpenSees bridge: {out['live'].iteration.passes} passes, "
              f"{out['live_seconds']:.1f} s")
        for name, value in out["peaks"]["live"].items():
            imp, cpl = out["peaks"]["imported"][name], out["peaks"]["coupled"][name]
            print(f"  {name:32s} live {value:.5g}  imported {imp:.5g} ({value / imp - 1:+.2e})  "
                  f"coupled own girder {cpl:.5g} ({value / cpl - 1:+.2e})")
    return out


if __name__ == "__main__":
    main()
