"""Result.load_effects: computed for a simulated crossing, stored in and read back from NetCDF and
.npz results files bit for bit (a plumbing test: the values themselves are verified in
test_static_influence.py and test_moving_force.py)."""

import numpy as np
import pytest

import trainbridge as tb
from trainbridge import load_effects as le
from trainbridge.errors import InputError
from trainbridge.results import Result


@pytest.fixture(scope="module")
def run():
    section = tb.Section(E=3.45e10, nu=0.2, A=4.8, Iy=0.42, Iz=8.4, J=0.42, rho=2500.0, polar_inertia=2.2e4)
    bridge = tb.Bridge.girder([24.0], 16, section, name="24 m, 12 t/m")  # undamped: no damping model needed
    train = tb.Train([tb.Vehicle.from_library("ice3_motor")]).as_moving_forces()
    result = tb.simulate(bridge, train, 200 / 3.6, approach=2.0, tail=0.1)
    result.load_effects = le.for_result(bridge, result, ["midspans", "reactions"])
    return bridge, result


def test_crossing_load_effects_are_physical(run):
    """Reactions of a moving-force train balance its axle loads plus the deck inertia: while the
    whole train is on the 24 m span the reactions sum to the train weight within the inertia
    (a few %: the deck accelerations of a 200 km/h pass on a 3 Hz girder)."""
    _bridge, result = run
    eff = result.load_effects
    assert eff.values.shape == (len(result.time), 3, 3)
    assert [s["kind"] for s in eff.sections] == ["section", "support", "support"]
    weight = result.static_forces[:, :2].sum()
    on = np.all((result.wheelset_position > 0.5) & (result.wheelset_position < 23.5), axis=1)
    assert on.any()
    static_sum = eff.static_values[on][:, 1:, 1].sum(axis=1)
    np.testing.assert_allclose(static_sum, weight, rtol=1e-9)  # no inertia: exactly the weight
    assert np.max(eff.values[:, 0, 0]) > 0  # sagging at midspan
    phi = eff.dynamic_enhancement()
    assert np.isfinite(phi[0, 0]) and -0.5 < phi[0, 0] < 1.0


@pytest.mark.parametrize("suffix", [".nc", ".npz"])
def test_load_effects_round_trip(run, tmp_path, suffix):
    _bridge, result = run
    back = Result.load(result.save(tmp_path / f"run{suffix}"))
    a, b = result.load_effects, back.load_effects
    assert b is not None and b.components == a.components
    assert b.sections == a.sections
    assert np.array_equal(a.values, b.values) and np.array_equal(a.static_values, b.static_values)
    ds = result.to_dataset()
    for component in a.components:  # CF: one variable a unit (docs/export.md), joined again on load
        assert ds[f"load_effect_{component}"].dims == ("time", "section")
    assert ds["load_effect_bending_moment"].attrs["units"] == "N m"
    assert ds["load_effect_shear_force"].attrs["units"] == "N"
    assert list(ds["section"].values) == [s["label"] for s in a.sections]


def test_solved_elsewhere_is_an_input_error(run):
    _bridge, result = run
    with pytest.raises(InputError, match="our own trainbridge.Bridge"):
        le.for_result(object(), result, ["midspans"])


def test_simulate_sections_equals_for_result(run):
    """simulate(..., sections=...) gives the load effects of for_result on the same run, and a bad
    section is an InputError before the run."""
    bridge, result = run
    train = tb.Train([tb.Vehicle.from_library("ice3_motor")]).as_moving_forces()
    again = tb.simulate(bridge, train, 200 / 3.6, approach=2.0, tail=0.1, sections=["midspans", "reactions"])
    assert np.array_equal(again.load_effects.values, result.load_effects.values)
    assert again.metadata["load_effect_sections"] == ["span 1 midspan", "support 1 reaction", "support 2 reaction"]
    with pytest.raises(InputError, match="outside track line 1"):
        tb.simulate(bridge, train, 200 / 3.6, sections=[99.0])


def test_damaged_load_effects_in_a_file_are_input_errors():
    from trainbridge.load_effects import from_labelled

    good = {"load_effect": np.zeros((2, 1, 3)), "section": np.array(["a"]),
            "load_effect_component": np.array(["bending_moment", "shear_force", "torsional_moment"]),
            "section_x": np.array([1.0]), "section_node": np.array([1]), "section_element": np.array([1]),
            "section_kind": np.array(["section"]), "section_track_line": np.array([0])}
    assert from_labelled(good.get, "f.nc", 2).sections[0]["x"] == 1.0
    for key, value, words in (("load_effect", np.zeros((3, 1, 3)), "shape"),
                              ("section_node", np.array(["x"]), "section_node"),
                              ("section_x", None, "section_x missing"),
                              ("load_effect", np.array([["a"]]), "not numeric")):
        bad = dict(good)
        bad[key] = value
        with pytest.raises(InputError, match=words):
            from_labelled(bad.get, "f.nc", 2)
