"""The sample bridges of trainbridge.samples (docs/samples.md): each is the bridge its bundled scenario
file describes (the file's numbers, read by the scenario layer, give the same matrices), its first
vertical frequency is the Euler–Bernoulli closed form f_n = n² π / (2 L²) √(EI/μ) of its published
numbers, and every call builds a new object."""

import warnings
from pathlib import Path

import numpy as np
import pytest

import trainbridge as tb
from references.analytic import simply_supported_bending_frequencies
from trainbridge import samples
from trainbridge.scenario import load_scenario

SCENARIOS = Path(__file__).resolve().parents[1] / "examples" / "scenarios"


@pytest.mark.parametrize("sample, scenario", [(samples.box_girder_3x32, "box_girder_ice3"),
                                              (samples.biggs_beam, "biggs_sprung_mass"),
                                              (samples.hslm_slab_15m, "hslm_15m")])
def test_sample_is_the_bridge_of_its_scenario_file(sample, scenario):
    """Same mesh, K, M and C (exactly: the same numbers through the same builder) and damping."""
    with warnings.catch_warnings():  # the files leave polar_inertia to its derived value, the samples state it
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        expected = load_scenario(SCENARIOS / f"{scenario}.toml").build_bridge()
    with warnings.catch_warnings():
        warnings.simplefilter("error", tb.TrainbridgeWarning)  # a sample states every value it uses
        bridge = sample()
    assert bridge.name == expected.name
    np.testing.assert_array_equal(bridge.node_coordinates, expected.node_coordinates)
    for matrix in ("stiffness_matrix", "mass_matrix", "damping_matrix"):
        got, want = getattr(bridge, matrix)(), getattr(expected, matrix)()
        assert (got - want).count_nonzero() == 0, matrix
    assert bridge.describe_damping() == expected.describe_damping()


@pytest.mark.parametrize("sample, L, EI, mu", [
    # R1 section, 12 t/m superimposed dead load (docs/samples.md)
    (samples.box_girder_3x32, 32.0, 3.45e10 * 10.947, 2500.0 * 8.8889 + 12_000.0),
    # Biggs (1964) p. 322 / Yang & Yau (1997)
    (samples.biggs_beam, 25.0, 2.87e9 * 2.90, 2303.0),
    # the 8.0 x 0.85 m C35/45 slab with 6.3 t/m of ballast
    (samples.hslm_slab_15m, 15.0, 34e9 * 8.0 * 0.85**3 / 12, 2500.0 * 8.0 * 0.85 + 6300.0),
    # Frýba's moving-force problem on 32 m
    (samples.fryba_beam_32m, 32.0, 3.45e10 * 10.947, 3.4e4),
])
def test_first_vertical_frequency_is_the_closed_form(sample, L, EI, mu):
    """Within 1e-5: the cubic elements' discretisation error of f1 falls as h⁴ (measured 6.7e-6 with
    the box girder's 10 elements, ≤ 5e-7 with 20 or 40); the slab's Iy is rounded to 5 digits in the
    sample (0.40942 against 0.409417 m⁴), 4e-6 of f1."""
    bridge = sample()
    modes = bridge.modes(12)
    f1 = next(f for f, kind in zip(modes.frequencies, modes.kinds) if kind == "vertical")
    assert f1 == pytest.approx(simply_supported_bending_frequencies(L, EI, mu, 1)[0], rel=1e-5)


@pytest.mark.filterwarnings("ignore::trainbridge.TrainbridgeWarning")  # the file's derived polar inertia
def test_biggs_sprung_mass_is_the_train_of_its_vehicle_file():
    """5750 kg on 1595 kN/m, undamped (Biggs 1964, p. 322), as the scenario's vehicle file gives it."""
    expected = load_scenario(SCENARIOS / "biggs_sprung_mass.toml").build_train()
    train = samples.biggs_sprung_mass()
    assert train.n_axles == expected.n_axles == 1
    assert train.weight == pytest.approx(expected.weight, rel=1e-15)  # same numbers: round-off only
    assert train.weight == pytest.approx(5750.0 * 9.81, rel=1e-15)
    assert train.vehicles[0].kind == "sprung_masses"


def test_every_call_builds_a_new_bridge():
    """Changing one sample (here its damping) leaves the next call's untouched."""
    first = samples.box_girder_3x32()
    first.set_rayleigh_damping(ratio=0.05)
    assert samples.box_girder_3x32() is not first
    assert samples.box_girder_3x32().describe_damping() != first.describe_damping()
    assert samples.box_girder_3x32(16).n_elements == 48
