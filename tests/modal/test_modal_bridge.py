"""trainbridge.ModalBridge: imported modes against our own modal bridge (a second method inside
the project: the same model's modes through a file and the deck skeleton), and the Biggs sprung
mass on imported tables against the monolithic modal solution and the published values."""

import warnings

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.bridge import TrackLine
from trainbridge.interop.modal_table import bridge_table, read_modes, write_modes
from trainbridge.modal_bridge import ModalBridge
from trainbridge.subsystems import BridgeLoad
from trainbridge.samples import biggs_beam, biggs_sprung_mass
from references.analytic import biggs_sprung_mass_case, sprung_mass_on_beam_reference


def _track(bridge: tb.Bridge) -> TrackLine:
    """The bridge's own track line with its nodes given by label (= our node numbers)."""
    line = bridge.track_lines[0]
    return TrackLine(nodes=line.nodes, start_abscissa=line.start_abscissa, eccentricity=line.eccentricity,
                     height=line.height, half_gauge=line.half_gauge, name=line.name)


def _box_load(with_mass: bool = False) -> BridgeLoad:
    """Three wheelsets crossing the 96 m girder at 80 m/s with unequal, time-varying wheel loads and
    lateral forces (so that vertical, roll and lateral modes all take part)."""
    dt, n = 2e-3, 1300
    t = np.arange(n) * dt
    position = -2.0 + 80.0 * t[:, None] - np.array([0.0, 2.5, 17.5])[None, :]
    forces = np.empty((n, 3, 4))
    forces[..., 0] = 8.0e4 + 6e3 * np.sin(2 * np.pi * 3.0 * t)[:, None]
    forces[..., 1] = 7.0e4 - 4e3 * np.sin(2 * np.pi * 5.0 * t)[:, None]
    forces[..., 2:] = 3e3 * np.cos(2 * np.pi * 1.5 * t)[:, None, None]
    mass = None
    if with_mass:  # rigid wheelsets of 2.4 t and 1200 kg m² roll inertia following the deck
        b0 = 0.75
        mass = np.zeros((3, 4, 3))
        mass[:, :2, 0] = 1200.0
        mass[:, 0, 1], mass[:, 1, 1] = 1200.0 / (2 * b0), -1200.0 / (2 * b0)
        mass[:, 2:, 2] = 1200.0
    return BridgeLoad.build(dt, position, forces, speed=np.full_like(position, 80.0), record_nodes=(5, 16, 27),
                            contact_mass=mass, label="test pass")


@pytest.mark.parametrize("layout", ["csv", "nc"])
@pytest.mark.parametrize("with_mass", [False, True], ids=["moving forces", "moving masses"])
def test_imported_box_girder_equals_the_own_modal_bridge(box_girder, box_table_dir, tmp_path, layout, with_mass):
    """The 3 x 32 m box girder's 10 lowest modes exported (CSV exact to 17 digits, NetCDF float64)
    and imported onto the deck skeleton give the pass of ModalBridge(bridge, 10) — the modal path of
    Bridge.run_moving_loads(modes=10) — to round-off, under moving forces and with the moving-mass
    option: 1e-10 of each channel's peak bounds the round trip of ω² through f = √(ω²)/2π and
    the interpolation summed over other (zero) DOFs of the skeleton (measured: bit-identical)."""
    path = box_table_dir
    if layout == "nc":
        path = tmp_path / "modes.nc"
        write_modes(read_modes(box_table_dir), path)
    imported = ModalBridge.from_file(path, track_lines=[_track(box_girder)])
    own = ModalBridge(box_girder, 10)
    assert imported.supports_moving_masses and own.supports_moving_masses
    np.testing.assert_allclose(imported.frequencies, own.frequencies, rtol=1e-15)
    np.testing.assert_allclose(imported.damping_ratios, own.damping_ratios, rtol=1e-15)
    assert imported.track_line_extent(0) == own.track_line_extent(0) == (0.0, 96.0)
    assert imported.half_gauge(0) == own.half_gauge(0) == 0.75
    load = _box_load(with_mass)
    a, b = imported.run_pass(load), own.run_pass(load)
    for got, want in ((a.contact_motion, b.contact_motion), (a.node_displacement, b.node_displacement),
                      (a.node_acceleration, b.node_acceleration)):
        peak = np.abs(want).max(axis=(0, 1))
        assert np.all(peak[[0, 3, 6] if got.shape[2] == 9 else [1, 2, 3]] > 0)  # vertical, roll, lateral excited
        np.testing.assert_array_less(np.abs(got - want).max(axis=(0, 1)), 1e-10 * peak + 1e-300)
    if with_mass:  # the moving masses do change the answer
        plain = own.run_pass(_box_load(False))
        assert np.abs(plain.contact_motion[:, :, 2] - b.contact_motion[:, :, 2]).max() > \
            1e-3 * np.abs(b.contact_motion[:, :, 2]).max()
    # the own modal bridge is the modal path of the Bridge itself
    direct = box_girder.run_moving_loads(load.dt, load.position, load.forces, speed=load.speed,
                                         record_nodes=[5, 16, 27], modes=10, contact_mass=load.contact_mass,
                                         check_dt=False)
    np.testing.assert_array_equal(b.contact_motion, direct.contact_motion)


BIGGS = biggs_sprung_mass_case()
BIGGS_TRAIN = biggs_sprung_mass()


@pytest.fixture(scope="module")
def biggs_tables(tmp_path_factory):
    """The 40-element Biggs beam's lowest 1 and 10 vertical modes (trainbridge.samples.biggs_beam),
    exported as CSV tables; the mode numbers keep their places among all modes (1, 6, 11, ...)."""
    bridge = biggs_beam()
    table = bridge_table(bridge, 120)
    vertical = [int(k) for k, kind in zip(table.mode_numbers, table.kinds) if kind == "vertical"][:10]
    paths = {}
    for n in (1, 10):
        paths[n] = tmp_path_factory.mktemp("biggs") / f"vertical_{n}"
        write_modes(table.select(vertical[:n]), paths[n])
    return bridge, paths


@pytest.mark.slow
@pytest.mark.parametrize("n_modes, published", [(1, (2.3839e-3, 0.1836)), (10, None)])
def test_biggs_sprung_mass_on_imported_modes(biggs_tables, n_modes, published):
    """docs/verification.md §2a (Biggs, Introduction to Structural Dynamics, 1964; Yang & Yau 1997):
    the sprung mass crossing the 25 m beam at 100 km/h, by ISI on the imported 1- and 10-mode
    tables, against the monolithic modal ODE with the same number of sine modes
    (references.analytic.sprung_mass_on_beam_reference, DOP853): peak midspan deflection within
    1 % and peak sprung-mass acceleration within 3 % (the tolerances of the note for an FE beam
    with Newmark, as in tests/isi/test_isi.py), the whole midspan history within 0.5 % of its peak
    (Newmark at dt = 2e-4 s, FE shapes vs sine shapes: the FE frequencies are within 3e-4 of the
    closed form); with 1 mode also the published values 2.3839 mm and 0.1836 m/s². Measured: peaks
    within 1e-6 (deflection) and 3e-5 (acceleration) of the reference, history within 1e-4 of the
    peak: the tolerances are the note's, far from what the imported path gives."""
    bridge, paths = biggs_tables
    modal = ModalBridge.from_file(paths[n_modes], track_lines=[_track(bridge)])
    r = tb.simulate(modal, BIGGS_TRAIN, BIGGS["v"], dt=2e-4, approach=0.0, tail=0.0, record_nodes=[20],
                    options=tb.ISIOptions(tolerance=1e-8))
    assert r.iteration.converged
    ref = sprung_mass_on_beam_reference(**BIGGS, n_modes=n_modes)
    w = -r.node_displacement[:, 0, 2]
    acc = np.abs(r.vehicles[0].a[:, 0]).max()
    assert w.max() == pytest.approx(ref.peak("w_mid")[1], rel=1e-2)
    assert acc == pytest.approx(abs(ref.peak("z_acc", absolute=True)[1]), rel=3e-2)
    w_ref = np.interp(r.time, ref.t, ref.w_mid)
    assert np.max(np.abs(w - w_ref)) <= 5e-3 * w_ref.max()
    if published:
        assert w.max() == pytest.approx(published[0], rel=1e-2)
        assert acc == pytest.approx(published[1], rel=3e-2)


def test_record_nodes_by_label_and_pass_errors(small_table_dir):
    """Record nodes are the table's labels; an unknown label or track line is an InputError naming
    the subsystem, the pass and the value."""
    bridge = ModalBridge.from_file(small_table_dir, track_lines=[TrackLine(nodes=(0, 1, 2, 3, 4), eccentricity=1.0)],
                                   name="small modal")
    dt, n = 1e-3, 300
    position = 20.0 * (np.arange(n) * dt)[:, None]
    forces = np.zeros((n, 1, 4))
    forces[..., :2] = 5e4
    load = BridgeLoad.build(dt, position, forces, record_nodes=(2,), label="ISI pass 3")
    out = bridge.run_pass(load)
    assert out.node_displacement.shape == (n, 1, 6) and out.node_displacement[:, 0, 2].min() < 0
    with pytest.raises(tb.InputError, match=r"bridge subsystem 'small modal', ISI pass 3: record node 9 is not a node "
                                            r"of the modal table"):
        bridge.run_pass(BridgeLoad.build(dt, position, forces, record_nodes=(9,), label="ISI pass 3"))
    with pytest.raises(tb.InputError, match=r"bridge subsystem 'small modal', ISI pass 3: track line 1 does not "
                                            r"exist \(it has 1\)"):
        bridge.run_pass(BridgeLoad.build(dt, position, forces, track_line=1, label="ISI pass 3"))
    with pytest.raises(tb.InputError, match=r"n_modes must be an integer in \[1, 3\]"):
        ModalBridge.from_file(small_table_dir, track_lines=[TrackLine(nodes=(0, 1, 2, 3, 4))], n_modes=4)


def test_time_step_check_and_absent_rotations(small_table_dir, tmp_path):
    """dt must resolve the retained modes up to the EN 1990 A2 cut-off with 20 steps per period;
    a table without ry/rz is run with linear interpolation and says so."""
    table = read_modes(small_table_dir)
    line = TrackLine(nodes=(0, 1, 2, 3, 4), eccentricity=1.0)
    bridge = ModalBridge.from_table(table, track_lines=[line])
    f_max = min(max(30.0, 1.5 * table.frequencies[0], table.frequencies[2]), table.frequencies.max())
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        bridge.check_time_step(0.99 / (20 * f_max))
    with pytest.warns(tb.TrainbridgeWarning, match="time step"):
        bridge.check_time_step(1.01 / (20 * f_max))
    shapes = table.shapes.copy()
    shapes[:, :, 4:] = np.nan
    with pytest.warns(tb.TrainbridgeWarning, match=r"no ry or rz .* interpolated linearly"):
        linear = ModalBridge.from_modes(table.frequencies, shapes, table.damping, node_labels=table.node_labels,
                                        coordinates=table.coordinates, track_lines=[line])
    assert linear.interpolation == "linear" and bridge.interpolation == "hermite"


def test_deck_description_with_spans(small_table_dir):
    """deck(): None without spans (the table does not say where the supports are); with spans a
    DeckDescription of the track nodes, their eccentricities and the table's frequencies."""
    from trainbridge import deck as deck_module
    line = TrackLine(nodes=(0, 1, 2, 3, 4), eccentricity=1.0)
    assert ModalBridge.from_file(small_table_dir, track_lines=[line]).deck() is None
    bridge = ModalBridge.from_file(small_table_dir, track_lines=[line], spans=[(0.0, 20.0)])
    deck = bridge.deck()
    assert isinstance(deck, deck_module.DeckDescription)
    assert deck.spans == ((0.0, 20.0),) and deck.nodes == (0, 1, 2, 3, 4)
    assert deck.track_offsets == ((1.0,),) * 5
    np.testing.assert_array_equal(deck.frequencies, bridge.frequencies)


@pytest.mark.slow
def test_biggs_sprung_mass_on_translations_only(biggs_tables):
    """A program that exports translations only (no rotation columns): the deck is interpolated
    linearly between the 41 nodes (0.625 m apart), and the 1-mode Biggs case still meets the
    reference within the note's tolerances (docs/verification.md §2a; Biggs 1964, Yang & Yau
    1997): 1 % on the peak deflection, 3 % on the sprung-mass acceleration — the chord of a half
    sine over 1/40 of the span differs from it by (π/40)²/8 ≈ 8e-4 of its amplitude, and the
    contact spring sees the deck position, continuous under either rule (measured: -5e-4 and
    -1.3e-3)."""
    bridge, paths = biggs_tables
    table = read_modes(paths[1])
    with pytest.warns(tb.TrainbridgeWarning, match=r"no rx .*|no ry or rz"):
        modal = ModalBridge.from_modes(table.frequencies, table.shapes[:, :, :3], table.damping,
                                       node_labels=table.node_labels, coordinates=table.coordinates,
                                       track_lines=[_track(bridge)], name="translations only")
    assert modal.interpolation == "linear"
    r = tb.simulate(modal, BIGGS_TRAIN, BIGGS["v"], dt=2e-4, approach=0.0, tail=0.0, record_nodes=[20],
                    options=tb.ISIOptions(tolerance=1e-8))
    assert r.iteration.converged
    ref = sprung_mass_on_beam_reference(**BIGGS, n_modes=1)
    assert -r.node_displacement[:, 0, 2].min() == pytest.approx(ref.peak("w_mid")[1], rel=1e-2)
    assert np.abs(r.vehicles[0].a[:, 0]).max() == pytest.approx(abs(ref.peak("z_acc", absolute=True)[1]), rel=3e-2)


def test_own_modal_bridge_bad_input():
    from modal.conftest import small_girder

    bridge = small_girder()
    with pytest.raises(tb.InputError, match=r"ModalBridge: n_modes must be a positive integer, got 0"):
        ModalBridge(bridge, 0)
    with pytest.raises(tb.InputError, match=r"number of modes must be < the number of free DOFs"):
        ModalBridge(bridge, 1000)
    with pytest.raises(tb.InputError, match=r"ModalBridge: expected a trainbridge.Bridge, got str"):
        ModalBridge("girder.csv", 3)
