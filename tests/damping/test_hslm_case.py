"""HSLM-A1 at 350 km/h on a 20 m simply supported span (f1 = 5 Hz, f3 = 45 Hz = the EN cut-off,
15 t/m): 2 % in every mode up to the cut-off against the old Rayleigh default (2 % at vertical
modes 1 and 2, so 3.78 % at mode 3).

Reference for the modal-damping FE run: the modal moving-force kernel (trainbridge.moving_force,
the exact modal propagator on the bridge's own modes, each with the ratio the model gives it) — a
second method, against which the FE path (Newmark on the full model with the Woodbury-corrected
factor) must agree within 0.5 %, the tolerance of tests/modal/test_moving_force_kernel.py for the
same comparison under Rayleigh damping (FE converged at dt = 0.5 ms: period error 0.8e-3 at 45 Hz
moves the peaks < 0.1 %)."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.indices.deck import deck_acceleration
from trainbridge.moving_force import moving_force_sweep
from tolerances import ROUND_OFF

E, MU, F1, L = 3.45e10, 15e3, 5.0, 20.0
EI = (F1 * 2 * L**2 / math.pi) ** 2 * MU


def girder(damping):
    section = tb.Section(E=E, nu=0.2, A=MU / 2500.0, Iy=EI / E, Iz=20 * EI / E, J=EI / E, rho=2500.0,
                         polar_inertia=2500.0 * 21 * EI / E)
    return tb.Bridge.girder([L], 20, section, damping=damping)


def fe_peaks(bridge, train, speed, dt, tail=1.0):
    """Peak deflection and EN-filtered deck acceleration over the deck nodes of the FE pass of the
    train's axle loads (moving forces, front axle entering at t = 0), as the deck check reads them
    (trainbridge.indices.deck.deck_acceleration at the 45 Hz cut-off)."""
    deck = bridge.deck_description()
    nodes = list(deck.nodes)
    duration = (L + float(np.max(train.axle_positions))) / speed + tail
    r = bridge.run_moving_forces(train.axle_loads, train.axle_positions, speed=speed, dt=dt, duration=duration,
                                 record_nodes=nodes)
    view = SimpleNamespace(node_acceleration=r.node_acceleration, record_nodes=nodes, dt=dt, time=r.time,
                           metadata=None)
    acc = deck_acceleration(view, cutoff=45.0, deck=deck)
    return {"deck_displacement": float(np.max(-r.node_displacement[:, :, 2])),
            "deck_acceleration": float(np.max(np.abs(acc)))}


def test_hslm_a1_350_kmh_modal_against_rayleigh():
    speed, dt = 350 / 3.6, 5e-4
    train = tb.Train.hslm_a(1)
    modal, rayleigh = girder(0.02), girder("rayleigh:0.02")
    rows = modal.damping_table()
    assert [r.ratio for r in rows if r.kind == "vertical"] == pytest.approx([0.02] * 3, rel=ROUND_OFF)
    old = [r.ratio for r in rayleigh.damping_table() if r.kind == "vertical"]
    assert old[:2] == pytest.approx([0.02, 0.02], rel=1e-6)
    assert old[2] == pytest.approx(0.02 * (5 * 20 / (45 * 25) + 45 / 25), rel=3e-3)
    fe_modal = fe_peaks(modal, train, speed, dt)
    fe_rayleigh = fe_peaks(rayleigh, train, speed, dt)
    kernel = moving_force_sweep(modal, {"A1": train}, [speed], dt=dt, approach=0.0, tail=1.0)
    for name in ("deck_displacement", "deck_acceleration"):
        assert float(kernel[name][0, 0]) == pytest.approx(fe_modal[name], rel=5e-3), name
    change = fe_rayleigh["deck_acceleration"] / fe_modal["deck_acceleration"] - 1
    print(f"\nHSLM-A1 350 km/h, 20 m span: deck acceleration modal {fe_modal['deck_acceleration']:.4f} m/s2, "
          f"Rayleigh {fe_rayleigh['deck_acceleration']:.4f} m/s2 ({100 * change:+.2f} %); deflection "
          f"{fe_modal['deck_displacement'] * 1e3:.4f} / {fe_rayleigh['deck_displacement'] * 1e3:.4f} mm")
    # more damping in mode 3 and above can only lower the filtered acceleration here
    assert fe_rayleigh["deck_acceleration"] <= fe_modal["deck_acceleration"] * (1 + 1e-9)
