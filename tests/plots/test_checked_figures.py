"""Every number a figure shows is the number its check uses.

The reference of each figure is the check report (:func:`trainbridge.indices.check_result`, what
``trainbridge run --check`` prints): the largest magnitude of the drawn lines, read back from the
matplotlib Artists, must be the row's value, and the drawn limit the row's limit. The values are
computed from the same records by the same index functions, so they agree to round-off; the
tolerance rtol 1e-12 leaves room only for that (the drawn arrays are the index arrays, not a
rescaled copy). Each test also asserts that the case is one where the old figures were wrong (the
beam-axis record differs from the track centre's, the whole run from the on-bridge window), so a
figure drawing the other quantity fails it.

Sweep envelopes are built by hand (the layout of the sweep dataset and its envelope: indices on
``speed``, per-train peaks on ``(train, speed)``, ``<index>_governing_train``, ``_mean``/``_std``/
``_characteristic``, ``status`` "not applicable") and, once, from real HSLM runs of moving forces.
"""

import math
import re
import warnings

import numpy as np
import pytest
import xarray as xr

from trainbridge import plots
from trainbridge.errors import InputError
from trainbridge.indices import check_result, peaks
from trainbridge.scenario import load_scenario

matplotlib = pytest.importorskip("matplotlib")

RTOL = 1e-12  # the drawn arrays are the index arrays: round-off only

#: 2 x 16 m box girders with the track 2.5 m off the axis (the eccentric track of the demo's deck,
#: where the track-centre acceleration the check uses is not the beam axis's), two ICE3-type cars,
#: a German low-disturbance track, two floor points per car; a coarse step keeps it at a few seconds.
SCENARIO = """
name = "checked_figures"
[bridge]
name = "2 x 16 m box girders, eccentric track"
spans = ["16 m", "16 m"]
elements_per_span = 8
track_type = "ballasted"
track_eccentricity = "2.5 m"
track_height = "1.64 m"
half_gauge = "0.75 m"
damping = 0.02
[bridge.section]
name = "box"
E = "34.5 GPa"
nu = 0.2
A = "8.8889 m^2"
Iy = "10.947 m^4"
Iz = "86.216 m^4"
J = "22.65 m^4"
rho = "2500 kg/m^3"
polar_inertia = 242907.5          # kg m^2/m = rho (Iy + Iz), stated
added_mass = "12 t/m"
added_polar_inertia = 75000.0     # kg m^2/m = 12 t/m x (2.5 m)^2
[train]
formation = ["ice3_motor", "ice3_trailer"]
[track]
spectrum = "german"
class = "low"
band = ["2 m", "80 m"]
seed = 7
dx = "0.25 m"
[analysis]
speeds_kmh = [300]
method = "isi"
approach = "10 m"
tail = "0.2 s"
[analysis.time_step]
max_travel = "0.04 m"             # 0.48 ms: 10 steps per period of the deck acceleration's 184 Hz cut-off
max_dt = "2 ms"
[output]
floor_points = [[8.0, 0.0], [-8.0, 1.0]]
"""
BRIDGE = (0.0, 32.0)  # the deck's extent [m] in the scenario above


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    path = tmp_path_factory.mktemp("checked") / "checked.toml"
    path.write_text(SCENARIO)
    return load_scenario(path).run(300 / 3.6)


@pytest.fixture(scope="module")
def hslm():
    """One HSLM-A1 run of the bundled moving-force scenario (15 m slab) at 300 km/h."""
    from pathlib import Path

    scenario = load_scenario(Path(__file__).parents[2] / "examples" / "scenarios" / "hslm_15m.toml")
    return scenario, scenario.run(300 / 3.6, train="hslm_a1")


def lines(fig, prefix):
    return [line for ax in fig.axes for line in ax.get_lines() if (line.get_gid() or "").startswith(prefix)]


def texts(fig):
    return {t.get_gid(): t.get_text() for ax in fig.axes for t in ax.texts if t.get_gid()}


def drawn_peak(drawn) -> float:
    return max(float(np.nanmax(np.abs(np.asarray(line.get_ydata(), dtype=float)))) for line in drawn)


# ---------------------------------------------------------------------------------- deck acceleration
def test_deck_acceleration_panel_is_the_checked_quantity(run):
    """The deck-acceleration panel's lines peak at the check's value, its limit lines are at ±the
    check's limit, the marked peak is the check's value and the title names the check's cut-off;
    here the beam-axis record (the old figure) is more than 10 % off, so drawing it would fail."""
    row = check_result(run)["deck_acceleration"]
    fig = plots.deck_histories(run)
    drawn = lines(fig, "deck_acceleration:")
    assert drawn, "no deck-acceleration lines"
    assert drawn_peak(drawn) == pytest.approx(row.value, rel=RTOL)
    beam_axis = float(np.max(np.abs(run.node_acceleration[:, :, 2])))
    assert abs(beam_axis - row.value) > 0.1 * row.value  # the case tells the two quantities apart
    (peak,) = lines(fig, "deck_acceleration_peak")
    assert abs(peak.get_ydata()[0]) == pytest.approx(row.value, rel=RTOL)
    assert f"{row.value:.3g} m/s²" in texts(fig)["deck_acceleration_peak:text"]
    limits = sorted(line.get_ydata()[0] for line in lines(fig, "deck_acceleration_limit:"))
    assert limits == [-row.limit, row.limit]
    ax = peak.axes
    assert ax.get_ylim()[1] >= row.limit  # the limit is in view
    cutoff = re.search(r"low-pass ([0-9.]+ Hz)", row.where).group(1)
    assert f"low-pass {cutoff}" in ax.get_title() and "track centre" in ax.get_title()


def test_deflection_mark_is_the_checked_value(run):
    """The displacement panel marks the deflection check's value (uz = −deflection, in mm) with the
    span counted from 1 as the check names it, and its limit (off scale here: L/600 = 26.7 mm
    against 0.1 mm, so said rather than drawn)."""
    row = check_result(run)["deck_displacement"]
    fig = plots.deck_histories(run)
    (mark,) = lines(fig, "deflection_peak")
    assert mark.get_ydata()[0] == pytest.approx(-1e3 * row.value, rel=RTOL)
    drawn = [line for line in lines(fig, "node_displacement:")]
    assert min(float(np.min(line.get_ydata())) for line in drawn) == pytest.approx(-1e3 * row.value, rel=RTOL)
    text = texts(fig)["deflection_peak:text"]
    span = re.search(r"span (\d+)", row.where).group(0)
    assert span in text and f"limit {1e3 * row.limit:.3g} mm (off scale)" in text
    assert not lines(fig, "deflection_limit")


def test_deck_acceleration_panel_of_a_moving_force_run(hslm):
    """The same on the HSLM run (its check fails: the peak above 3.5 m/s² is drawn as it is)."""
    _, result = hslm
    row = check_result(result)["deck_acceleration"]
    fig = plots.deck_histories(result)
    assert drawn_peak(lines(fig, "deck_acceleration:")) == pytest.approx(row.value, rel=RTOL)
    assert sorted(line.get_ydata()[0] for line in lines(fig, "deck_acceleration_limit:")) == [-row.limit, row.limit]


def test_deck_acceleration_panel_without_frequencies_says_it_is_not_the_checked_quantity(run):
    """Without the deck's frequencies the check cannot filter: the panel draws the record and says
    that it is not what a check uses, with the check's reason."""
    from dataclasses import replace

    info = {k: v for k, v in run.metadata["bridge_info"].items() if k not in ("frequencies", "mode_kinds",
                                                                              "span_frequencies")}
    bare = replace(run, metadata={**run.metadata, "bridge_info": info})
    assert "deck_acceleration" in check_result(bare).skipped
    fig = plots.deck_histories(bare)
    assert not lines(fig, "deck_acceleration:") and lines(fig, "node_acceleration:")
    assert any("NOT the checked quantity" in ax.get_title() for ax in fig.axes)
    assert "not evaluated" in texts(fig)["deck_acceleration_not_checked"]


# ---------------------------------------------------------------------------------- car body
def on_bridge_samples(result, vehicle) -> np.ndarray:
    """Samples during which any wheelset of ``vehicle`` is on the deck, from the positions."""
    own = np.asarray(result.wheelset_vehicle) == vehicle
    x = np.asarray(result.wheelset_position)[:, own]
    return np.flatnonzero(((x >= BRIDGE[0]) & (x <= BRIDGE[1])).any(axis=1))


def vehicle_number(text: str) -> int:
    return int(re.search(r"vehicle (\d+)", text).group(1))


@pytest.mark.parametrize("code", ["EN", "TB10621"])
def test_car_body_figure_is_the_checked_quantity(run, code):
    """Per direction: the highlighted line is the governing vehicle's floor point inside its
    on-bridge window (finite exactly there), peaking at the check's value, the window shaded over
    those samples, the limit lines at ±the check's limit; the vehicle named as the check names it
    (counted from 1). A direction the code sets no limit for (EN lateral) says so and draws none.
    The whole-run peak (the old figure) is larger here in at least one direction."""
    report = check_result(run, code=code)
    fig = plots.car_body_accelerations(run, report=report)
    whole_run_differs = False
    for direction in ("vertical", "lateral"):
        (checked,) = lines(fig, f"floor_checked:{direction}")
        values = np.asarray(checked.get_ydata(), dtype=float)
        name = f"car_body_acceleration_{direction}"
        limit_lines = sorted(line.get_ydata()[0] for line in lines(fig, f"limit:{direction}:"))
        vehicle = vehicle_number(checked.get_label()) - 1
        window = on_bridge_samples(run, vehicle)
        np.testing.assert_array_equal(np.flatnonzero(np.isfinite(values)), window)
        (span,) = [p for ax in fig.axes for p in ax.patches if p.get_gid() == f"window:{direction}"]
        assert (span.get_x(), span.get_x() + span.get_width()) == pytest.approx(
            (run.time[window[0]], run.time[window[-1]]), rel=RTOL)
        d = 1 if direction == "vertical" else 0  # floor channels: lateral, vertical
        whole = max(float(np.max(np.abs(vh.floor_accelerations[:, :, d]))) for vh in run.vehicles)
        (peak,) = lines(fig, f"floor_peak:{direction}")
        try:
            row = report[name]
        except KeyError:
            row = None
        if row is None:
            assert limit_lines == [] and f"no_limit:{direction}" in texts(fig)
            value = float(np.nanmax(np.abs(values)))
        else:
            value = row.value
            assert np.nanmax(np.abs(values)) == pytest.approx(row.value, rel=RTOL)
            assert limit_lines == [-row.limit, row.limit]
            assert vehicle_number(row.where) == vehicle + 1
            point = re.compile(r"vehicle \d+ \([^)]*\), floor point \d+")  # both count from 1
            assert point.search(checked.get_label()).group(0) == point.search(row.where).group(0)
        assert abs(peak.get_ydata()[0]) == pytest.approx(value, rel=RTOL)
        whole_run_differs |= whole > value * 1.05
    assert whole_run_differs
    assert "as checked" in fig.get_suptitle() and "unweighted" in fig.get_suptitle()


# ---------------------------------------------------------------------------------- moving forces
@pytest.mark.slow  # 7 s in the full suite on the loaded 2-core machine (load ~7)
def test_moving_force_run_figures_without_warnings(hslm, tmp_path):
    """A moving-force result plots with every warning an error (while plotting; the run's own
    warnings about its input are not the figures'): only the deck figure is written (no flat
    wheel-force figure, no residual figure of zeros); asked for directly, the wheel forces are an
    InputError saying why, and the residual figure draws the iteration's message on a plain axis
    instead of an empty log axis."""
    _, result = hslm
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        written = plots.save_figures(result, tmp_path, formats=("png", "svg"))
        with pytest.raises(InputError, match="moving forces"):
            plots.wheel_forces(result)
        fig = plots.iteration_residuals(result)
        fig.savefig(tmp_path / "residuals.png")
    assert sorted(p.name for p in written) == ["deck_histories.png", "deck_histories.svg"]
    ax = fig.axes[0]
    assert ax.get_yscale() == "linear" and not ax.get_lines()
    assert "moving forces" in " ".join(t.get_text() for t in ax.texts).replace("\n", " ")


@pytest.mark.slow  # 5 s in the full suite on the loaded 2-core machine (load ~7)
@pytest.mark.parametrize("channels, figures", [
    (["deck"], ["deck_histories"]),
    (["contact", "iteration"], ["deck_histories", "iteration_residuals"]),
    (["wheel_forces", "vehicles"], ["car_body_accelerations", "wheel_forces"]),
])
def test_figures_of_a_results_file_with_some_history_groups(run, tmp_path, channels, figures):
    """A results file that keeps only some history groups (``Result.save(channels=...)``) gives
    the figures of what it holds, each drawn from the data it has; the deck figure of the deck
    group alone still draws the checked deck acceleration."""
    from trainbridge.results import Result

    back = Result.load(run.save(tmp_path / "part.nc", channels=channels))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        written = plots.save_figures(back, tmp_path / "figs")
    assert sorted(p.stem for p in written) == figures
    if channels == ["deck"]:
        fig = plots.deck_histories(back)
        assert drawn_peak(lines(fig, "deck_acceleration:")) == pytest.approx(
            check_result(run)["deck_acceleration"].value, rel=RTOL)
        assert not lines(fig, "wheel_z")
    if "wheel_forces" not in channels:
        with pytest.raises(InputError, match="no wheel_forces histories"):
            plots.wheel_forces(back)


# ---------------------------------------------------------------------------------- wheel forces
def test_wheel_force_figure_is_the_checked_quantity(run):
    """The highlighted wheelsets are those the checks find, computed here by hand from the forces
    (the largest ΔP/P̄ = (P̄ − P)/P̄ and the largest |H_l + H_r| / (10 kN + P0/3), Prud'homme, while
    the wheelset is on the deck), named counting from 1 as the check names them; the marked
    points are the check's values; the limits drawn are the check's (Prud'homme ±limit, and the
    wheel-unloading limit as the load P̄ (1 − limit)); no label says "car"."""
    report = check_result(run)
    fig = plots.wheel_forces(run, report=report)
    x = np.asarray(run.wheelset_position)
    on = (x >= BRIDGE[0]) & (x <= BRIDGE[1])
    p_mean = 0.5 * (run.static_forces[:, 0] + run.static_forces[:, 1])
    unloading = np.where(on[:, :, None], (p_mean[None, :, None] - run.forces[:, :, :2]) / p_mean[None, :, None], np.nan)
    _, w_u, _ = np.unravel_index(int(np.nanargmax(unloading)), unloading.shape)
    row = report["wheel_unloading"]
    assert np.nanmax(unloading) == pytest.approx(row.value, rel=RTOL)
    (left, right) = lines(fig, "P_highlight:")
    assert left.get_label().startswith(f"wheelset {w_u + 1} (vehicle {int(run.wheelset_vehicle[w_u]) + 1})")
    assert f"wheelset {w_u + 1} (vehicle {int(run.wheelset_vehicle[w_u]) + 1})" in row.where
    (mark,) = lines(fig, "unloading_peak")
    assert mark.get_ydata()[0] == pytest.approx(1e-3 * p_mean[w_u] * (1 - row.value), rel=RTOL)
    (level,) = lines(fig, "unloading_limit")
    assert level.get_ydata()[0] == pytest.approx(1e-3 * p_mean[w_u] * (1 - row.limit), rel=RTOL)

    lateral = run.forces[:, :, 2] + run.forces[:, :, 3]
    limit = 10e3 + (run.static_forces[:, 0] + run.static_forces[:, 1]) / 3.0  # Prud'homme, alpha = 1
    utilisation = np.where(on, np.abs(lateral) / limit[None, :], np.nan)
    k, w = np.unravel_index(int(np.nanargmax(utilisation)), utilisation.shape)
    row = report["wheelset_lateral_force"]
    assert abs(lateral[k, w]) == pytest.approx(row.value, rel=RTOL)
    (line,) = lines(fig, "H_highlight")
    assert line.get_label() == f"wheelset {w + 1} (vehicle {int(run.wheelset_vehicle[w]) + 1})"
    assert line.get_label() in row.where
    (mark,) = lines(fig, "lateral_peak")
    assert abs(mark.get_ydata()[0]) == pytest.approx(1e-3 * row.value, rel=RTOL)
    assert sorted(line.get_ydata()[0] for line in lines(fig, "prudhomme:")) == pytest.approx(
        [-1e-3 * row.limit, 1e-3 * row.limit], rel=RTOL)
    assert row.limit == pytest.approx(limit[w], rel=RTOL)
    labels = [line.get_label() for ax in fig.axes for line in ax.get_lines()]
    assert not any(re.search(r"\bcar \d", label) for label in labels)


def test_wheel_force_figure_with_en14363_processing(run):
    """With the run's checks set to EN 14363 processing (20 Hz low-pass, 2 m sliding mean of ΣY)
    the lateral panel also draws the processed force, and the marked point and the wheel-unloading
    mark are the processed check values (which differ from the raw ones here)."""
    from dataclasses import replace

    processed = replace(run, metadata={**run.metadata, "checks": {**(run.metadata.get("checks") or {}),
                                                                  "safety_processing": "EN14363"}})
    report, raw = check_result(processed), check_result(run)
    assert report["wheelset_lateral_force"].value < 0.95 * raw["wheelset_lateral_force"].value
    fig = plots.wheel_forces(processed)
    (mark,) = lines(fig, "lateral_peak")
    assert abs(mark.get_ydata()[0]) == pytest.approx(1e-3 * report["wheelset_lateral_force"].value, rel=RTOL)
    (line,) = lines(fig, "H_checked")
    assert drawn_peak([line]) == pytest.approx(1e-3 * report["wheelset_lateral_force"].value, rel=RTOL)
    assert "EN 14363 processing" in texts(fig)["lateral_peak:text"]
    (mark,) = lines(fig, "unloading_peak")
    p_mean = 0.5 * run.static_forces[:, :2].sum(axis=1)
    value = report["wheel_unloading"].value
    assert any(mark.get_ydata()[0] == pytest.approx(1e-3 * p * (1 - value), rel=RTOL) for p in p_mean)


def test_lateral_panels_of_planar_vehicles_say_not_applicable(tmp_path):
    """Planar vehicle models (no lateral DOF) produce no lateral force or car-body motion: the
    lateral panels say "not applicable" with the reason and draw nothing (not a line at 0), while
    the vertical panels still draw the checked quantities."""
    path = tmp_path / "planar.toml"
    path.write_text(SCENARIO.replace('formation = ["ice3_motor", "ice3_trailer"]',
                                     'formation = ["pioneer_motor", "pioneer_trailer"]'))
    result = load_scenario(path).run(300 / 3.6)
    report = check_result(result)
    assert "wheelset_lateral_force" in report.not_applicable
    car = plots.car_body_accelerations(result, report=report)
    assert "planar" in texts(car)["not_applicable:lateral"]
    assert not lines(car, "floor:lateral:") and not lines(car, "floor_checked:lateral")
    assert drawn_peak(lines(car, "floor_checked:vertical")) == pytest.approx(
        report["car_body_acceleration_vertical"].value, rel=RTOL)
    forces = plots.wheel_forces(result, report=report)
    assert "planar" in texts(forces)["not_applicable:lateral"]
    assert not lines(forces, "H:") and not lines(forces, "prudhomme:")
    assert lines(forces, "unloading_peak")


# ---------------------------------------------------------------------------------- envelopes
SPEEDS_KMH = np.arange(200.0, 321.0, 20.0)


def speeds():
    return SPEEDS_KMH / 3.6


def base_envelope(**variables):
    coords = {"speed": speeds(), "speed_kmh": ("speed", SPEEDS_KMH)}
    return xr.Dataset(variables, coords=coords, attrs={"resonance_speeds": [250 / 3.6], "line_speed": 250 / 3.6})


def acc(values, **attrs):
    return ("speed", np.asarray(values, dtype=float), {"limit": 3.5, "unit": "m/s2", **attrs})


def test_envelope_leaves_out_indices_that_do_not_apply():
    """An index with status "not applicable" (NaN) has no panel and is named under the panels;
    asked for, its panel says "not applicable" and draws no line; an old file's vehicle index of
    moving forces (NaN, attribute moving_forces) is left out the same way; an applicable index that
    no run evaluated still has its panel ("not evaluated")."""
    nan = np.full(SPEEDS_KMH.size, np.nan)
    ds = base_envelope(deck_acceleration=acc(np.linspace(1, 2, SPEEDS_KMH.size)),
                       derailment_factor=("speed", nan, {"limit": 0.8, "unit": "-", "status": "not applicable",
                                                         "not_applicable": "planar vehicle models"}),
                       deck_twist=("speed", nan, {"limit": 1.5e-3, "unit": "m"}))
    fig = plots.sweep_envelope(ds)
    assert [line.get_gid() for line in lines(fig, "peak:")] == ["peak:deck_acceleration", "peak:deck_twist"]
    assert "no_data:deck_twist" in texts(fig)
    title = fig.legends[0].get_title().get_text().replace("\n", " ")
    assert "not applicable" in title and "derailment factor" in title and "planar vehicle models" in title
    asked = plots.sweep_envelope(ds, variables=["deck_acceleration", "derailment_factor"])
    assert "not_applicable:derailment_factor" in texts(asked)
    (panel,) = [ax for ax in asked.axes if "not_applicable:derailment_factor" in {t.get_gid() for t in ax.texts}]
    assert not [line for line in panel.get_lines() if (line.get_gid() or "").startswith(("peak:", "governing:"))]
    old = base_envelope(deck_acceleration=acc(np.ones(SPEEDS_KMH.size)), wheel_unloading=("speed", nan, {"unit": "-"}))
    old.attrs["moving_forces"] = 1
    assert [line.get_gid() for line in lines(plots.sweep_envelope(old), "peak:")] == ["peak:deck_acceleration"]


def test_envelope_companions_are_not_panels_and_per_speed_limits_are_drawn():
    """``_x``, ``_time`` and ``_limit`` go with their index; a limit that differs per speed
    (``<index>_limit``) is drawn at each speed's value (in mm, the unit the check table reads a
    twist in), the points above it marked."""
    n = SPEEDS_KMH.size
    limit = np.where(SPEEDS_KMH <= 250, 3e-3, 1.5e-3)  # the twist class changes at 250 km/h here
    twist = np.full(n, 2e-3)
    ds = base_envelope(deck_twist=("speed", twist, {"limit": 1.5e-3, "unit": "m"}),
                       deck_twist_limit=("speed", limit, {"unit": "m"}),
                       deck_twist_x=("speed", np.zeros(n), {"unit": "m"}),
                       deck_twist_time=("speed", np.zeros(n), {"unit": "s"}))
    fig = plots.sweep_envelope(ds)
    assert [line.get_gid() for line in lines(fig, "peak:")] == ["peak:deck_twist"]
    (drawn,) = lines(fig, "limit:deck_twist")
    np.testing.assert_allclose(drawn.get_ydata(), 1e3 * limit, rtol=RTOL)  # twist read in mm, as checked
    (over,) = lines(fig, "exceeds:deck_twist")
    np.testing.assert_array_equal(over.get_xdata(), SPEEDS_KMH[twist > limit])


def governing_points(fig, name):
    """{speed [km/h]: train} from the governing markers of panel ``name``."""
    out = {}
    for line in lines(fig, f"governing:{name}:"):
        train = line.get_gid().split(":", 2)[2]
        for x in line.get_xdata():
            assert float(x) not in out, "two trains marked at one speed"
            out[float(x)] = train
    return out


def test_envelope_governing_train_from_the_variable():
    """``<index>_governing_train`` colours each point by its train, one legend entry per train."""
    trains = np.array(["HSLM-A1"] * 3 + ["HSLM-A7"] * 4)
    ds = base_envelope(deck_acceleration=acc(np.linspace(1, 4, SPEEDS_KMH.size)),
                       deck_acceleration_governing_train=("speed", trains))
    fig = plots.sweep_envelope(ds)
    assert governing_points(fig, "deck_acceleration") == dict(zip(SPEEDS_KMH.tolist(), trains.tolist()))
    labels = fig.legends[0].get_texts()
    assert {"governing: HSLM-A1", "governing: HSLM-A7"} <= {t.get_text() for t in labels}
    assert [line.get_gid() for line in lines(fig, "peak:")] == ["peak:deck_acceleration"]  # not a panel
    one = ds.assign(deck_acceleration_governing_train=("speed", np.full(SPEEDS_KMH.size, "ICE3")))
    one.attrs["trains"] = ["ICE3"]
    assert not lines(plots.sweep_envelope(one), "governing:")  # one train: nothing to tell apart


def test_envelope_governing_train_derived_from_per_train_peaks():
    """A dataset with a train dimension (and samples): the drawn peak is the maximum over trains
    and samples at each speed, and each point is marked with the train of that maximum; a speed
    where no train has a value is neither drawn nor marked."""
    a = np.array([[1.0, 3.0, 2.0, 5.0, 1.0, 0.5, np.nan]])  # train A, one sample
    b = np.array([[2.0, 1.0, 2.5, 4.0, 0.0, 2.0, np.nan]])  # train B
    c = np.array([[0.5, 0.5, 0.5, 0.5, 9.0, 0.5, np.nan]])  # train C
    values = np.stack([np.concatenate([x, x - 0.1]) for x in (a, b, c)])  # (train, sample, speed)
    dims = ("train", "sample", "speed")
    ds = xr.Dataset({"deck_acceleration": (dims, values, {"limit": 3.5, "unit": "m/s2"}),
                     # companions and a case's bookkeeping, as sweep.nc has them: not panels
                     "deck_acceleration_x": (dims, np.zeros_like(values), {"unit": "m"}),
                     "deck_acceleration_envelope": ("speed", np.array([2.0, 3.0, 2.5, 5.0, 9.0, 2.0, np.nan]),
                                                    {"unit": "m/s2"}),
                     "status": (dims, np.full(values.shape, "done")),
                     "passes": (dims, np.ones(values.shape, dtype=int), {"long_name": "coupling passes"})},
                    coords={"train": ["A", "B", "C"], "speed": speeds(), "speed_kmh": ("speed", SPEEDS_KMH)})
    with warnings.catch_warnings():  # the speed without values must not warn either
        warnings.simplefilter("error")
        fig = plots.sweep_envelope(ds)
    assert [line.get_gid() for line in lines(fig, "peak:")] == ["peak:deck_acceleration"]
    (peak,) = lines(fig, "peak:deck_acceleration")
    expected = [2.0, 3.0, 2.5, 5.0, 9.0, 2.0, np.nan]  # by hand: the larger of the three rows
    np.testing.assert_array_equal(peak.get_ydata(), expected)
    assert governing_points(fig, "deck_acceleration") == {200.0: "B", 220.0: "A", 240.0: "B", 260.0: "A",
                                                          280.0: "C", 300.0: "B"}


def test_envelope_statistics_over_samples():
    """``_mean`` ± ``_std`` is a band between those values, ``_characteristic`` a line named by its
    rule."""
    n = SPEEDS_KMH.size
    mean, std = np.linspace(1.0, 2.0, n), np.full(n, 0.25)
    ds = base_envelope(deck_acceleration=acc(mean + 3 * std),
                       deck_acceleration_mean=("speed", mean), deck_acceleration_std=("speed", std),
                       deck_acceleration_characteristic=("speed", mean + 2 * std, {"rule": "mean + 2 std"}))
    fig = plots.sweep_envelope(ds)
    (band,) = [c for ax in fig.axes for c in ax.collections if c.get_gid() == "band:deck_acceleration"]
    vertices = band.get_paths()[0].vertices
    for k, v in enumerate(SPEEDS_KMH):  # the band's edges at each speed are mean ± std
        ys = vertices[np.isclose(vertices[:, 0], v), 1]
        assert min(ys) == pytest.approx(mean[k] - std[k]) and max(ys) == pytest.approx(mean[k] + std[k])
    (char,) = lines(fig, "characteristic:deck_acceleration")
    np.testing.assert_allclose(char.get_ydata(), mean + 2 * std, rtol=RTOL)
    assert char.get_label() == "characteristic (mean + 2 std)"
    np.testing.assert_allclose(lines(fig, "mean:deck_acceleration")[0].get_ydata(), mean, rtol=RTOL)
    assert [line.get_gid() for line in lines(fig, "peak:")] == ["peak:deck_acceleration"]


def test_envelope_statistics_of_one_sample_are_not_drawn():
    """With one sample (attribute samples = 1, or std 0 everywhere) mean and characteristic are the
    peak itself: no band or extra lines."""
    n = SPEEDS_KMH.size
    peak = np.linspace(1.0, 2.0, n)
    for attrs in ({"samples": 1}, {}):
        ds = base_envelope(deck_acceleration=acc(peak), deck_acceleration_mean=("speed", peak),
                           deck_acceleration_std=("speed", np.zeros(n)),
                           deck_acceleration_characteristic=("speed", peak, {"rule": "mean + 2 std"}))
        ds.attrs.update(attrs)
        fig = plots.sweep_envelope(ds)
        assert not lines(fig, "mean:") and not lines(fig, "characteristic:")
        assert not [c for ax in fig.axes for c in ax.collections if (c.get_gid() or "").startswith("band:")]


@pytest.mark.slow  # 10 s in the full suite on the loaded 2-core machine (load ~7)
def test_hslm_envelope_of_real_runs(hslm, tmp_path):
    """Two HSLM trains at three speeds, each run's peaks by :func:`trainbridge.indices.peaks`:
    the envelope over the per-train dataset draws the larger deck acceleration at each speed
    marked with its train, the vehicle indices of moving forces are not drawn (at 0 or at all),
    and plotting warns of nothing."""
    from trainbridge.indices import envelope_from_peaks

    scenario, _ = hslm
    per_train = {}
    for train in ("hslm_a1", "hslm_a6"):
        rows = [peaks(scenario.run(v / 3.6, train=train)) for v in (200.0, 260.0, 320.0)]
        per_train[train] = (rows, envelope_from_peaks([v / 3.6 for v in (200.0, 260.0, 320.0)], rows,
                                                      scenario.run(200 / 3.6, train=train)))
    ds = xr.concat([env for _, env in per_train.values()], dim="train").assign_coords(train=list(per_train))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fig = plots.sweep_envelope(ds)
        fig.savefig(tmp_path / "envelope.png")
    values = {t: [row["deck_acceleration"] for row in rows] for t, (rows, _) in per_train.items()}
    expected = {v: max(values, key=lambda t: values[t][k]) for k, v in enumerate((200.0, 260.0, 320.0))}
    assert governing_points(fig, "deck_acceleration") == expected
    (peak,) = lines(fig, "peak:deck_acceleration")
    np.testing.assert_allclose(peak.get_ydata(), np.max([values[t] for t in values], axis=0), rtol=RTOL)
    drawn = {line.get_gid().split(":", 1)[1] for line in lines(fig, "peak:")}
    assert drawn and not drawn & {"derailment_factor", "wheel_unloading", "car_body_acceleration_vertical",
                                  "contact_loss"}
    assert all(math.isfinite(y) for line in lines(fig, "peak:") for y in line.get_ydata())
