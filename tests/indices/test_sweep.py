"""peaks() and the sweep envelope (trainbridge.indices.sweep_envelope)."""

import copy
import math

import numpy as np
import pytest

from trainbridge import InputError
from trainbridge.indices import PEAKS, check_result, design_values, peaks, sweep_envelope
from trainbridge.indices.sweep import CASE_LIMITS
from tolerances import ROUND_OFF

CONTRACT_PEAKS = {"deck_acceleration", "deck_displacement", "deck_twist", "dynamic_amplification",
                  "derailment_factor", "wheel_unloading", "wheelset_lateral_force", "prudhomme_utilisation",
                  "car_body_acceleration_vertical", "car_body_acceleration_lateral", "sperling_vertical",
                  "sperling_lateral", "iso2631_vertical", "iso2631_lateral", "contact_loss",
                  "dynamic_enhancement_bending_moment", "dynamic_enhancement_shear_force",
                  "dynamic_enhancement_torsional_moment", "dynamic_factor"}
#: the load-effect indices (docs/load_effects.md): not applicable (NaN) to a run without sections
LOAD_EFFECT_PEAKS = {name for name in CONTRACT_PEAKS if name.startswith("dynamic_") and name != "dynamic_amplification"}


def test_peaks_have_the_contract_names_and_hand_values(small_run):
    """All 19 names; spot values recomputed by hand from the arrays: the largest downward deck
    deflection, the amplification max dynamic / max static, and no contact loss; the load-effect
    indices NaN (the run has no sections)."""
    p = peaks(small_run)
    assert CONTRACT_PEAKS == set(PEAKS)
    assert set(p) == CONTRACT_PEAKS | {f"{name}_limit" for name in CASE_LIMITS}  # + each case's own limits
    assert all(math.isfinite(v) for k, v in p.items() if k not in LOAD_EFFECT_PEAKS and k != "dynamic_factor_limit")
    assert all(math.isnan(p[k]) for k in LOAD_EFFECT_PEAKS)
    assert p["deck_displacement"] == pytest.approx((-small_run.node_displacement[:, :, 2]).max(), rel=ROUND_OFF)
    hand = (-small_run.node_displacement[:, :, 2]).max() / (-small_run.static_node_displacement[:, :, 2]).max()
    assert p["dynamic_amplification"] == pytest.approx(hand, rel=ROUND_OFF)
    # contact loss: the largest unfiltered dP/P on the bridge (the check's value; loss at 1)
    assert p["contact_loss"] == pytest.approx(check_result(small_run)["contact_loss"].value, rel=0)
    assert 0 < p["contact_loss"] < 1


def test_peaks_without_inputs_are_nan(synthetic):
    """A result without record nodes, floor points or metadata: the deck and comfort peaks are NaN
    (not zero, which would read as 'fine'); the safety peaks are still computed."""
    p = peaks(synthetic(spans=None))
    assert math.isnan(p["deck_acceleration"]) and math.isnan(p["sperling_vertical"])
    assert p["derailment_factor"] == 0.0 and p["contact_loss"] == 0.0


def test_envelope_layout_limits_and_resonance_speeds(small_sweep):
    """Dimension speed (sorted), coordinate speed_kmh, one variable per peak holding each run's
    peak, attrs limit/unit/standard; resonance speeds f0·D/i with f0 the first vertical frequency
    of the metadata and D = 24.775 m; speed margin 0.2; the design speed 1.2 × line speed."""
    runs = [copy.deepcopy(r) for r in reversed(small_sweep)]
    for r in runs:
        r.metadata["checks"] = {"code": "EN", "line_speed": 250 / 3.6}
    env = sweep_envelope(runs)
    np.testing.assert_allclose(env["speed"].values, np.array([200.0, 250.0, 300.0]) / 3.6)
    np.testing.assert_allclose(env["speed_kmh"].values, [200.0, 250.0, 300.0])
    assert set(env.data_vars) == CONTRACT_PEAKS | {f"{name}_limit" for name in CASE_LIMITS}
    for name in CONTRACT_PEAKS:
        assert {"limit", "unit", "standard"} <= set(env[name].attrs)
    for k, r in enumerate(small_sweep):
        assert env["deck_displacement"].values[k] == pytest.approx(peaks(r)["deck_displacement"], rel=ROUND_OFF)
    assert env["deck_acceleration"].attrs["limit"] == 3.5
    assert env["deck_displacement"].attrs["limit"] == pytest.approx(24.0 / 600)
    assert env["deck_twist"].attrs["limit"] == 1.5e-3  # line speed 250 km/h
    assert math.isnan(env["iso2631_vertical"].attrs["limit"])
    info = small_sweep[0].metadata["bridge_info"]
    f0 = min(f for f, k in zip(info["frequencies"], info["mode_kinds"]) if k == "vertical")
    assert f0 == pytest.approx(3.0, rel=2e-2)  # the light girder is tuned to 3 Hz
    np.testing.assert_allclose(env.attrs["resonance_speeds"], [f0 * 24.775 / i for i in (1, 2, 3, 4)], rtol=ROUND_OFF)
    assert env.attrs["speed_margin"] == 0.2
    assert env.attrs["max_design_speed"] == pytest.approx(1.2 * 250 / 3.6)
    assert env.attrs["covers_design_speed"] == 1


def test_design_values_cover_the_speed_margin(small_sweep):
    """EN 1991-2 6.4.6.2: the design value for a line speed V is the envelope's maximum up to
    1.2 V; a sweep that stops short of 1.2 V is refused."""
    env = sweep_envelope(small_sweep)
    values = design_values(env, line_speed=250 / 3.6)  # 1.2 x 250 = 300 km/h: all three runs
    assert values["deck_acceleration"] == pytest.approx(np.nanmax(env["deck_acceleration"].values))
    low = design_values(env, line_speed=200 / 3.6)  # up to 240 km/h: only the 200 km/h run
    assert low["deck_displacement"] == pytest.approx(env["deck_displacement"].values[0])
    with pytest.raises(InputError, match="short of the maximum design speed"):
        design_values(env, line_speed=300 / 3.6)


def test_repeated_speeds_are_refused(small_sweep):
    with pytest.raises(InputError, match="repeated speeds"):
        sweep_envelope([small_sweep[0], small_sweep[0]])
    with pytest.raises(InputError, match="no results"):
        sweep_envelope([])


def test_envelope_from_results_files_round_trips(small_sweep, tmp_path):
    """A sweep as the CLI runs it: each case saved to its own NetCDF file, the envelope built from
    the paths and written with results.write_dataset_atomic; read back, it has the same values
    and attributes as the envelope of the in-memory results, and check_result of a loaded case
    gives the same report as of the original."""
    from trainbridge.indices import check_result
    from trainbridge.results import Result, read_dataset, write_dataset_atomic

    paths = [r.save(tmp_path / f"case_{k}.nc") for k, r in enumerate(small_sweep)]
    env = sweep_envelope(paths)
    reference = sweep_envelope(small_sweep)
    for name in CONTRACT_PEAKS:
        np.testing.assert_array_equal(env[name].values, reference[name].values)
    back = read_dataset(write_dataset_atomic(env, tmp_path / "envelope.nc"))
    np.testing.assert_allclose(back.attrs["resonance_speeds"], env.attrs["resonance_speeds"], rtol=0)
    assert back.attrs["speed_margin"] == 0.2
    assert back["deck_displacement"].attrs["limit"] == env["deck_displacement"].attrs["limit"]
    assert check_result(Result.load(paths[1])).as_dict() == check_result(small_sweep[1]).as_dict()
