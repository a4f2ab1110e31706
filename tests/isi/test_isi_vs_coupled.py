"""Converged ISI equals the fully coupled solution on a 3D case: a case after the benchmark
of Zhang & Xia, Comput. Struct. 2013 (3 x 32 m PC box girders with ballast and an eccentric track, 8-car ICE3-type
train, German low-disturbance irregularities, several speeds)."""

import numpy as np
import pytest

import trainbridge as tb


@pytest.fixture(scope="module")
def case():
    bridge = tb.samples.box_girder_3x32(10, damping=0.02)  # the ISI example's model (docs/samples.md)
    train = tb.Train.from_library("ice3_8car")
    # 2-80 m: with the rigid wheel-rail correspondence the 1-2 m wavelengths unload the wheels
    # completely at the highest speeds (vehicle notes in data/trains/ice3.toml)
    track = tb.generate_profile(tb.irregularity.spectrum_set("german_low"), length=700.0, dx=0.25, band=(2.0, 80.0),
                                seed=5, x_start=-300.0)
    return bridge, train, track


@pytest.mark.slow  # 23 s in the full suite on the loaded 2-core machine (load ~7)
@pytest.mark.parametrize("speed_kmh", [160, 250, 330])
def test_converged_isi_equals_the_coupled_solver(case, speed_kmh):
    """ISI changes the solution procedure, not the discrete solution (Zhang & Xia 2013): iterated to
    1e-8, its wheel forces, deck motion under the wheels, mid-span histories and car-body
    accelerations equal the coupled solver's on the same grid to 1e-6 of their peaks (the
    measured gap is 1e-8 to 1e-10: the iteration tolerance, amplified in the accelerations by
    the high-frequency content of the exchanged histories)."""
    bridge, train, track = case
    kw = dict(track=track, approach=20.0, tail=0.5, record_nodes=[5, 16, 27])
    isi = tb.simulate(bridge, train, speed_kmh / 3.6, options=tb.ISIOptions(tolerance=1e-8), **kw)
    coupled = tb.simulate(bridge, train, speed_kmh / 3.6, method="coupled", **kw)
    assert isi.iteration.converged
    for name in ("forces", "deck_motion", "node_displacement", "node_acceleration"):
        a, b = getattr(isi, name), getattr(coupled, name)
        assert np.abs(a - b).max() <= 1e-6 * np.abs(b).max(), name
    for vi, vc in zip(isi.vehicles, coupled.vehicles):
        assert np.abs(vi.a - vc.a).max() <= 1e-6 * np.abs(vc.a).max()
    # the peaks an engineer reads off
    assert np.abs(isi.node_displacement[:, :, 2]).max() == pytest.approx(
        np.abs(coupled.node_displacement[:, :, 2]).max(), rel=1e-6)
