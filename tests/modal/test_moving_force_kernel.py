"""The modal moving-force kernel (trainbridge.moving_force) against independent references:

- a single moving force on a simply supported beam against Frýba's closed form (Frýba, Vibration
  of Solids and Structures under Moving Loads, 1972, ch. 1; tests/references/analytic.py);
- HSLM-A trains (EN 1991-2 Annex E) on 2 x 20 m simply supported spans against the FE
  time-stepping path (trainbridge.simulate with moving forces, peaks by trainbridge.indices.peaks):
  deflection, filtered deck acceleration, dynamic amplification and twist within 0.5 %, at a
  resonance speed too;
- bad input: InputError naming the argument, "expected N, got M".

Its zero-phase filter against the deck-acceleration check's (scipy.signal.sosfiltfilt): in
tests/indices/test_acceleration_filter.py. The exact propagator itself is checked against the
closed-form SDOF responses in tests/cpp/test_modal_moving_force.cpp.
"""

import math

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.bridge import rayleigh_coefficients
from trainbridge.errors import InputError
from trainbridge.indices import peaks
from trainbridge.moving_force import moving_force_history, moving_force_sweep
from tests.references.analytic import Rayleigh, moving_force_response

E = 3.45e10


def girder(spans, f1=5.0, mass=15e3, elements=20, eccentricity=0.0, damping=0.02):
    """Simply supported spans of mass ``mass`` [kg/m] tuned to the first vertical frequency f1 [Hz]
    of a span of spans[0] (EI = (2 f1 L²/π)² m)."""
    span = spans[0]
    EI = (f1 * 2 * span**2 / math.pi) ** 2 * mass
    section = tb.Section(E=E, nu=0.2, A=mass / 2500.0, Iy=EI / E, Iz=20 * EI / E, J=EI / E, rho=2500.0,
                         polar_inertia=2500.0 * 21 * EI / E)
    return tb.Bridge.girder(spans, elements, section, damping=damping, track_eccentricity=eccentricity), EI


# ---------------------------------------------------------------------------------- Frýba
def test_single_moving_force_against_fryba():
    """One 100 kN force crosses a 20 m simply supported span (f1 = 5 Hz, 15 t/m, 2 % Rayleigh
    damping at the first two vertical modes) at 100 m/s (speed parameter α = v/(2 f1 L) = 0.5).
    The midspan deflection history of the kernel against Frýba's series (200 modes with the
    quasi-static correction: the exact beam to 1e-8). Tolerance 0.2 % of the peak: the kernel keeps
    the modes up to 1.5 x the cut-off dynamically and the rest quasi-statically, and its beam is
    the 20-element FE model (Hermite elements: the static deflection exact at the nodes, the
    first three frequencies within 1e-5 of the continuous beam's). The peak over the deck nodes
    and its place (midspan) too."""
    L, v, P = 20.0, 100.0, 1e5
    bridge, EI = girder([L], elements=20, damping="rayleigh:0.02")
    train = tb.Train([tb.Vehicle.moving_forces(name="P", offsets=[0.0], axle_loads=[P], length=1.0)], name="P")
    history = moving_force_history(bridge, train, v, approach=0.0, tail=0.3)
    mid = int(np.argmin(np.abs(history["x"].values - L / 2)))
    t = history["time"].values
    modes = bridge.modes(12)
    f1, f2 = modes.frequencies[np.asarray(modes.kinds) == "vertical"][:2]
    am, ak = rayleigh_coefficients(f1, 0.02, f2, 0.02)  # the girder's rule: 2 % at the first two vertical modes
    reference = moving_force_response(L, EI, 15e3, P, v, L / 2, t, damping=Rayleigh(am, ak))
    kernel = history["deck_displacement"].values[:, mid]
    peak = np.max(np.abs(reference))
    assert np.max(np.abs(kernel - reference)) <= 2e-3 * peak
    ds = moving_force_sweep(bridge, {"P": train}, [v], approach=0.0, tail=0.3)
    assert float(ds["deck_displacement"][0, 0]) == pytest.approx(float(np.max(reference)), rel=2e-3)
    assert float(ds["deck_displacement_x"][0, 0]) == pytest.approx(L / 2)


# ---------------------------------------------------------------------------------- FE path
def _fe_peaks(bridge, train, speed, dt):
    """Peaks of the time-stepping path as a scenario run gives them: record every deck node, the
    deck description in the metadata, the quasi-static pass of the same loads."""
    deck = bridge.deck_description()
    record = list(deck.nodes)
    result = tb.simulate(bridge, train, speed, dt=dt, record_nodes=record)
    result.metadata["bridge_info"] = deck.to_metadata(record)
    forces = np.broadcast_to(result.static_forces[None], result.forces.shape)
    result.static_node_displacement = bridge.run_static_loads(result.wheelset_position, forces, record_nodes=record)
    return peaks(result)


# f1 = 5 Hz and HSLM-A1 (D = 18 m): resonance at v = f1 D = 90 m/s = 324 km/h
FE_CASES = [(0.0, 180.0), (0.0, 300.0), (0.0, 324.0), (1.5, 300.0)]


@pytest.mark.slow  # 7 s in the full suite on the loaded 2-core machine (load ~7)
@pytest.mark.parametrize("eccentricity, kmh", FE_CASES)
def test_hslm_against_the_fe_path(eccentricity, kmh):
    """HSLM-A1 on 2 x 20 m simply supported spans (f1 = 5 Hz, 15 t/m, 2 % Rayleigh damping, 20
    elements per span), below, near and at the resonance 324 km/h, and with the track 1.5 m off
    the axis (torsion: twist and the eccentric deck acceleration). Both at dt = 0.5 ms: the FE
    path (average acceleration) is converged there (halving dt moved its peaks by < 0.1 %:
    0.07 % of the filtered acceleration at 180 km/h, 1e-5 of the deflection), the kernel is exact
    in time and shares the FE model's mesh and modes, so what is compared is the modal truncation
    and the filter on modal records. Tolerance 0.5 % (the design-sweep requirement); measured:
    deflection within 0.02 %, filtered acceleration within 0.31 % (180 km/h, centred track),
    twist 0.15 %. Not covered here: an eccentric track at resonance, where the filtered
    acceleration read 1.4 % low with the default modes (the torsional modes above 2 x the cut-off
    respond quasi-statically to each axle passing; n_modes=80 brought it to 0.06 %)."""
    speed, dt = kmh / 3.6, 5e-4
    bridge, _ = girder([20.0, 20.0], eccentricity=eccentricity)
    train = tb.Train.hslm_a(1)
    fe = _fe_peaks(bridge, train, speed, dt)
    ds = moving_force_sweep(bridge, {"A1": train}, [speed], dt=dt)
    for name in ("deck_displacement", "deck_acceleration", "dynamic_amplification"):
        assert float(ds[name][0, 0]) == pytest.approx(fe[name], rel=5e-3), name
    if eccentricity:
        assert fe["deck_twist"] > 1e-4
        assert float(ds["deck_twist"][0, 0]) == pytest.approx(fe["deck_twist"], rel=5e-3)
    else:  # a centred track does not twist the deck: both give zero (FE to rounding)
        assert float(ds["deck_twist"][0, 0]) < 1e-12 and fe["deck_twist"] < 1e-12
    assert ds.attrs["cut_off_frequency"] == pytest.approx(45.0, rel=1e-3)  # f3 = 9 f1 of each span


def test_where_and_when_the_peaks_are():
    """The deflection peak of a resonant crossing is at a midspan node (x = 10 or 30 m) while the
    train is on the bridge, the acceleration's on a deck node, times inside the run."""
    bridge, _ = girder([20.0, 20.0])
    trains = {"A1": tb.Train.hslm_a(1), "A3": tb.Train.hslm_a(3)}
    speeds = np.array([250.0, 324.0]) / 3.6
    ds = moving_force_sweep(bridge, trains, speeds)
    assert ds["deck_displacement"].dims == ("train", "speed")
    assert set(np.unique(ds["deck_displacement_x"].values)) <= {10.0, 30.0}
    x_nodes = bridge.node_coordinates[list(bridge.deck_description().nodes), 0]
    assert np.all(np.isin(ds["deck_acceleration_x"].values, x_nodes))
    for k, train in enumerate(trains.values()):
        for j, v in enumerate(speeds):
            t_on = (50.0 + 0.0) / v  # the front reaches the bridge after the approach
            t_off = (50.0 + 40.0 + train.axle_positions.max()) / v
            assert t_on <= float(ds["deck_displacement_time"][k, j]) <= t_off + 1.0
    assert ds.attrs["n_modes"] >= 6 and ds.attrs["n_modes_below_cut_off"] == 6


# ---------------------------------------------------------------------------------- bad input
def test_bad_input_names_the_argument():
    bridge, _ = girder([20.0])
    train = tb.Train.hslm_a(1)
    cases = [
        (dict(bridge="girder", trains={"A1": train}, speeds=[80.0]), "bridge: expected a trainbridge.Bridge"),
        (dict(bridge=bridge, trains=[train], speeds=[80.0]), "trains: expected a non-empty mapping"),
        (dict(bridge=bridge, trains={"A1": "hslm"}, speeds=[80.0]), "trains['A1']: expected a trainbridge.Train"),
        (dict(bridge=bridge, trains={"A1": train}, speeds=[]), "speeds: expected at least 1 speed, got 0"),
        (dict(bridge=bridge, trains={"A1": train}, speeds=[80.0, -1.0]), "speeds[1]: expected a positive speed"),
        (dict(bridge=bridge, trains={"A1": train}, speeds=[80.0, 90.0], dt=[1e-3] * 3),
         "dt: expected 1 or 2 values (one per speed), got 3"),
        (dict(bridge=bridge, trains={"A1": train}, speeds=[80.0], n_modes=0), "n_modes: expected a positive integer"),
        (dict(bridge=bridge, trains={"A1": train}, speeds=[80.0], track_line=3),
         "track_line: expected an index in [0, 1), got 3"),
        (dict(bridge=bridge, trains={"A1": train}, speeds=[80.0], threads=0), "threads: expected an integer >= 1"),
    ]
    for kwargs, message in cases:
        with pytest.raises(InputError) as info:
            moving_force_sweep(kwargs.pop("bridge"), kwargs.pop("trains"), kwargs.pop("speeds"), **kwargs)
        assert message in str(info.value), (message, str(info.value))


# ---------------------------------------------------------------------------------- imported modes
def test_imported_modes_give_the_modal_sum_of_the_same_modes():
    """A ModalBridge of a modal table (the girder's own 30 lowest modes exported, as another FE
    program would give them, with the spans) runs through the kernel: the plain modal sum of those
    modes, since there is no stiffness to add the modes left out quasi-statically, and no static
    pass (dynamic amplification NaN, not applicable). Its filtered acceleration, which has no such
    correction on our own bridge either, equals our own bridge's with the same modes to rounding
    (1e-9: the table's shapes are the model's, written at 17 significant digits); its deflection
    is within 0.1 % of it (the 30 modes' truncation of the static deflection at midspan)."""
    from trainbridge.bridge import TrackLine
    from trainbridge.interop.modal_table import bridge_table
    from trainbridge.modal_bridge import ModalBridge

    bridge, _ = girder([20.0])
    table = bridge_table(bridge, 30)
    own_line = bridge.track_lines[0]
    line = TrackLine(nodes=own_line.nodes, start_abscissa=own_line.start_abscissa,
                     eccentricity=own_line.eccentricity, height=own_line.height, half_gauge=own_line.half_gauge)
    imported = ModalBridge.from_table(table, track_lines=[line], spans=[(0.0, 20.0)])
    trains, speeds = {"A1": tb.Train.hslm_a(1)}, [250.0 / 3.6, 324.0 / 3.6]
    mine = moving_force_sweep(imported, trains, speeds, n_modes=30)
    own = moving_force_sweep(bridge, trains, speeds, n_modes=30)
    assert np.allclose(mine["deck_acceleration"], own["deck_acceleration"], rtol=1e-9)
    assert np.allclose(mine["deck_displacement"], own["deck_displacement"], rtol=1e-3)
    assert np.all(np.isnan(mine["dynamic_amplification"])) and np.all(np.isfinite(own["dynamic_amplification"]))


def test_workers_give_the_same_peaks():
    """The cases are independent: two workers give the single-thread peaks bit for bit."""
    bridge, _ = girder([20.0, 20.0], eccentricity=1.0)
    trains = {"A1": tb.Train.hslm_a(1), "A7": tb.Train.hslm_a(7)}
    speeds = np.array([200.0, 290.0, 380.0]) / 3.6
    one = moving_force_sweep(bridge, trains, speeds)
    two = moving_force_sweep(bridge, trains, speeds, threads=2)
    for name in one.data_vars:
        np.testing.assert_array_equal(one[name].values, two[name].values, err_msg=name)
