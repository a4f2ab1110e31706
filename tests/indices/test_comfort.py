"""Comfort indices against published tables and closed forms (docs/verification.md §5a, §5b)."""

import math

import numpy as np
import pytest

from trainbridge import InputError
from trainbridge.indices import (car_body_acceleration, comfort_index_nmv, en1990_comfort_level, sperling_grade,
                                 sperling_harmonic, sperling_index, weighted_rms, weighting_response)
from trainbridge.results import VehicleHistory
from tolerances import ROUND_OFF

# docs/verification.md §5a (COMPUTED): amplitude [m/s²], frequency [Hz], Wz vertical, Wz lateral
SPERLING_TABLE = [(0.5, 1.0, 2.5893, 2.8334), (0.5, 2.0, 2.7752, 3.0368), (1.0, 1.0, 3.1878, 3.4883),
                  (0.3, 5.0, 2.6093, 2.8553), (0.3, 10.0, 2.2680, 2.3809)]


def sine(amplitude, frequency, duration, dt=1 / 200, phase=0.3):
    t = np.arange(int(round(duration / dt))) * dt
    return amplitude * np.sin(2 * np.pi * frequency * t + phase)


@pytest.mark.parametrize("amplitude, frequency, w_vertical, w_lateral", SPERLING_TABLE)
def test_sperling_single_harmonic_table(amplitude, frequency, w_vertical, w_lateral):
    """§5a table, 1e-4 relative (the note's tolerance for a harmonic; the table is printed to
    4 decimals, 2e-5 relative): the closed form, and the band form on a 10 s record in which the
    harmonic sits on a frequency bin, where the band form is exact."""
    assert sperling_harmonic(amplitude, frequency, "vertical") == pytest.approx(w_vertical, rel=1e-4)
    assert sperling_harmonic(amplitude, frequency, "lateral") == pytest.approx(w_lateral, rel=1e-4)
    x = sine(amplitude, frequency, 10.0)
    assert sperling_index(x, 1 / 200, "vertical") == pytest.approx(w_vertical, rel=1e-4)
    assert sperling_index(x, 1 / 200, "lateral") == pytest.approx(w_lateral, rel=1e-4)


def test_sperling_two_harmonics_combine_by_the_tenth_power():
    """Band form W = (Σ W_i¹⁰)^(1/10) with the §5a rows 0.5 m/s² at 1 Hz and 0.3 m/s² at 10 Hz
    (bin-centred: exact, 1e-4 as above)."""
    x = sine(0.5, 1.0, 10.0) + sine(0.3, 10.0, 10.0, phase=1.1)
    expected = (2.5893**10 + 2.2680**10) ** 0.1
    assert sperling_index(x, 1 / 200, "vertical") == pytest.approx(expected, rel=1e-4)


@pytest.mark.parametrize("frequency, duration", [(1.23, 3.7), (3.37, 2.0), (7.77, 5.3)])
def test_sperling_off_bin_harmonic_within_two_percent(frequency, duration):
    """A harmonic that does not sit on a frequency bin of a short record: the note's ±2 % for an
    FFT implementation on a recorded signal, against the single-harmonic closed form."""
    x = sine(0.4, frequency, duration)
    assert sperling_index(x, 1 / 200, "vertical") == pytest.approx(sperling_harmonic(0.4, frequency), rel=2e-2)


def test_sperling_grades():
    """GB 5599-85 passenger-car grades: < 2.5 excellent, < 2.75 good, < 3.0 acceptable."""
    assert [sperling_grade(w) for w in (2.49, 2.5, 2.74, 2.99, 3.0)] == [
        "excellent", "good", "good", "acceptable", "not acceptable"]
    assert sperling_grade(3.2, "locomotive") == "acceptable"


# docs/verification.md §5b check values (gain × 1000)
WK_TABLE = [(1.0, 482), (2.0, 531), (8.0, 1036), (16.0, 768)]
WD_TABLE = [(0.5, 853), (1.0, 1011), (2.0, 890), (4.0, 512), (8.0, 253), (16.0, 125)]


@pytest.mark.parametrize("weighting, table", [("Wk", WK_TABLE), ("Wd", WD_TABLE)])
def test_weighting_gains_match_the_table(weighting, table):
    """§5b gains × 1000 at the nominal frequencies, to the table's rounding: within one unit of
    the printed integer (the W_k value at 16 Hz, 768.7 from the filter formula, is printed 768,
    so the table is not uniformly rounded to nearest)."""
    for frequency, thousandths in table:
        assert abs(1000 * abs(weighting_response(frequency, weighting)) - thousandths) < 1.0, frequency


def test_wb_is_the_en12299_filter_with_its_gain():
    """EN 12299 W_b: the W_k structure with f3 = f4 = 16 Hz, f5 = 2.5, f6 = 4 Hz (Q 0.8) and gain
    1.024 — at low frequency (above the 0.4 Hz high-pass) the upward step tends to ω5²/ω6²,
    so |W_b| at 1 Hz lies near 1.024·(2.5/4)² ≈ 0.40 (the band-limiting and step filters are not
    yet flat there: 3 %)."""
    assert abs(weighting_response(1.0, "Wb")) == pytest.approx(1.024 * (2.5 / 4.0) ** 2, rel=3e-2)
    with pytest.raises(InputError, match="weighting"):
        weighting_response(1.0, "Wz")


@pytest.mark.parametrize("weighting, frequency, table_gain", [("Wk", 8.0, 1.036), ("Wd", 1.0, 1.011),
                                                                ("Wd", 4.0, 0.512)])
def test_weighted_rms_of_a_sinusoid(weighting, frequency, table_gain):
    """The weighted rms of a pure sinusoid of amplitude A is |W(f)|·A/√2, with |W(f)| from the
    §5b table (so within its rounding, 0.5/512 = 0.1 %), for a record of whole cycles."""
    x = sine(0.7, frequency, 10.0)
    assert weighted_rms(x, 1 / 200, weighting) == pytest.approx(table_gain * 0.7 / math.sqrt(2), rel=1.1e-3)


def test_weighted_rms_of_a_sinusoid_wb():
    """Same identity for W_b, with |W_b(f)| from the filter definition (no published table value):
    the frequency-domain application and the rms are checked, to rounding."""
    x = sine(0.7, 3.0, 10.0)
    assert weighted_rms(x, 1 / 200, "Wb") == pytest.approx(abs(weighting_response(3.0, "Wb")) * 0.7 / math.sqrt(2),
                                                           rel=1e-9)


def test_nmv_of_sinusoids():
    """EN 12299 N_MV = 6 √(a_Y² + a_Z²) (no longitudinal DOF) with 5 s block rms values of
    weighted sinusoids: every block holds whole cycles, so every block rms is |W(f)|·A/√2 and so
    is the 95th percentile. Lateral 0.4 m/s² at 1 Hz with |W_d(1 Hz)| = 1.011 (§5b table);
    vertical 0.3 m/s² at 2 Hz with |W_b(2 Hz)| from the filter definition."""
    lateral, vertical = sine(0.4, 1.0, 20.0), sine(0.3, 2.0, 20.0, phase=0.0)
    out = comfort_index_nmv(lateral, vertical, 1 / 200)
    a_y = 1.011 * 0.4 / math.sqrt(2)
    a_z = abs(weighting_response(2.0, "Wb")) * 0.3 / math.sqrt(2)
    assert out["blocks"] == 4
    assert out["a_YP95"] == pytest.approx(a_y, rel=1e-3)
    assert out["N_MV"] == pytest.approx(6 * math.sqrt(a_y**2 + a_z**2), rel=1e-3)
    with pytest.raises(InputError, match="shorter than one 5 s block"):
        comfort_index_nmv(lateral[:500], vertical[:500], 1 / 200)


def test_en1990_comfort_levels():
    """EN 1990 A2.4.4.3: b_v 1.0 very good, 1.3 good, 2.0 acceptable."""
    assert [en1990_comfort_level(a) for a in (0.9, 1.0, 1.2, 2.0, 2.1)] == [
        "very good", "very good", "good", "acceptable", "not acceptable"]


def test_floor_channel_order_and_vehicle_window(synthetic):
    """floor_accelerations (n_samples, k, 2) are [lateral, vertical] (trainbridge.vehicle): a
    synthetic vehicle with 0.2 m/s² lateral and a vertical pulse of 0.9 m/s² while on the bridge
    and 3 m/s² off it."""
    fa = np.zeros((101, 1, 2))
    fa[:, 0, 0] = 0.2
    fa[60, 0, 1] = -0.9  # t = 0.6 s: wheelset 0 on the bridge
    fa[5, 0, 1] = 3.0  # t = 0.05 s: both wheelsets before the bridge
    vh = VehicleHistory("car", [], floor_points=np.array([[0.0, 0.0]]), floor_accelerations=fa)
    r = synthetic(vehicles=[vh])
    vertical = car_body_acceleration(r, "vertical")[0]
    assert np.nanmax(np.abs(vertical)) == pytest.approx(0.9)
    assert np.nanmax(np.abs(car_body_acceleration(r, "vertical", window="all")[0])) == pytest.approx(3.0)
    assert np.nanmax(car_body_acceleration(r, "lateral")[0]) == pytest.approx(0.2)


def test_floor_vertical_acceleration_is_the_car_body_bounce(small_run):
    """Second method for the channel order on a real run: at the floor point above the car-body
    CG (x = y = 0) the vertical floor acceleration is the car body's Z acceleration
    (conventions.md: z̈ = Z̈c + y Üc − x V̈c), to rounding."""
    vh = small_run.vehicles[0]
    vertical = car_body_acceleration(small_run, "vertical", window="all")[0][:, 0]
    np.testing.assert_allclose(vertical, vh.a[:, vh.dof_labels.index("car_body.Z")], rtol=0, atol=ROUND_OFF)
