"""Where and when a sweep case's peaks occur (trainbridge.sweep.peaks.case_peaks, the place and time
of the index registry's evaluation) against an independent reference: Frýba's modal series of a
single constant force crossing a simply supported beam (L. Frýba, Vibration of Solids and
Structures under Moving Loads, 3rd ed., 1999, ch. 1; tests/references/analytic.py), evaluated at
every deck node on the run's own time grid, gives the node and the time of the largest deflection.
"""

from __future__ import annotations

import numpy as np
import pytest

import trainbridge as tb
from references.analytic import Rayleigh, moving_force_response, simply_supported_bending_frequencies
from trainbridge.indices import peaks
from trainbridge.sweep.peaks import case_peaks

# the peer baseline of tests/bridge/test_moving_force.py (docs/verification.md §1), on 20 elements
L, E, IY, MU, P = 32.0, 3.45e10, 10.947, 3.4e4, 1.5e5
SPEED, DT, ELEMENTS = 300 / 3.6, 1e-3, 20

#: |w_FE - w_ref| <= HISTORY_RTOL x peak at every deck node and sample (measured 0.065 %: the
#: 20-element Hermite beam is exact statically at its nodes, and a 1 ms average-acceleration step
#: errs by (pi^2 / 12) (dt / T)^2 per period, 3e-6 at the 17 ms period of the third mode; the
#: margin of 1.5x covers the higher modes the 20 elements resolve less well).
HISTORY_RTOL = 1e-3


@pytest.fixture(scope="module")
def run_and_reference():
    section = tb.Section(E=E, nu=0.2, A=MU / 2500.0, Iy=IY, Iz=8 * IY, J=2 * IY, rho=2500.0,
                         polar_inertia=2500.0 * 9 * IY, name="beam")
    bridge = tb.Bridge.girder([L], ELEMENTS, section)
    f1, f2 = simply_supported_bending_frequencies(L, E * IY, MU, 2)
    bridge.set_rayleigh_damping((f1, 0.02), (f2, 0.02))
    train = tb.Train([tb.Vehicle.moving_forces(name="P", offsets=[0.0], axle_loads=[P], length=1.0)], name="P")
    deck = bridge.deck_description()
    record = list(deck.nodes)
    result = tb.simulate(bridge, train, SPEED, dt=DT, record_nodes=record)
    result.metadata["bridge_info"] = deck.to_metadata(record)
    x = np.asarray(result.metadata["bridge_info"]["record_node_x"], dtype=float)
    entered = result.wheelset_position[:, 0] / SPEED  # the series' time: the force enters at t = 0
    damping = Rayleigh(*bridge.rayleigh_coefficients)  # the model's own ratio in every mode
    reference = moving_force_response(L, E * IY, MU, P, SPEED, x, entered, damping=damping)
    return result, x, reference  # reference: (node, sample), positive downward


def test_the_deflection_peak_is_at_the_node_and_time_of_frybas_series(run_and_reference):
    """The node of the largest deflection is the series' (its peak exceeds every other node's by
    more than 2 x HISTORY_RTOL, so a history within HISTORY_RTOL cannot peak elsewhere), and the
    time is one at which the series is within 2 x HISTORY_RTOL of its maximum (a 7 ms window of
    the 2 s run: the peak is flat to that depth over it, and nowhere else)."""
    result, x, reference = run_and_reference
    fe = -result.node_displacement[:, :, 2].T
    peak = float(reference.max())
    assert np.max(np.abs(fe - reference)) <= HISTORY_RTOL * peak  # the premise of the place and the time

    per_node = reference.max(axis=1)
    node = int(np.argmax(per_node))
    assert np.all(np.delete(per_node, node) < peak * (1 - 2 * HISTORY_RTOL))  # one node can hold the peak
    at_peak = result.time[reference[node] >= peak * (1 - 2 * HISTORY_RTOL)]
    assert at_peak.max() - at_peak.min() <= 0.01  # the window is narrow: the time check can fail

    value, where, when = case_peaks(result)["deck_displacement"]
    assert value == peaks(result)["deck_displacement"]  # the stored value and its place: one evaluation
    assert value == pytest.approx(peak, rel=HISTORY_RTOL)
    assert where == x[node] == pytest.approx(L / 2)  # 20 elements: the series peaks at the midspan node
    assert at_peak.min() <= when <= at_peak.max()
    assert -result.node_displacement[int(np.argmin(np.abs(result.time - when))), node, 2] == value


def test_every_located_value_is_the_record_at_its_place_and_time(run_and_reference):
    """The deck indices' place and time read the value back from the index's own record (the
    deflection from -uz, the acceleration from the filtered record the index reduces): where and
    when belong to the stored value, not to another quantity."""
    from trainbridge.indices import deck_acceleration

    result, x, _ = run_and_reference
    located = case_peaks(result)
    columns = np.asarray(result.metadata["bridge_info"]["deck_nodes"])
    for name, record in (("deck_displacement", -result.node_displacement[:, columns, 2]),
                         ("deck_acceleration", np.abs(deck_acceleration(result)))):
        value, where, when = located[name]
        k = int(np.argmin(np.abs(result.time - when)))
        m = int(np.argmin(np.abs(x[columns] - where)))
        assert (result.time[k], x[columns][m]) == (when, where), name
        assert record[k, m] == value, name
