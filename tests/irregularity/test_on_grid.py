"""Profiles along the wheelsets' rows: ``TrackProfile.on_grid`` and the whole-train rail excitation.

Reference: the direct cosine sum of the series, Σ a_k Ω_k^d cos(Ω_k x + φ_k + d π/2)
(``method="direct"``, a different algorithm from the chirp-z grids under test), and for the
excitation the per-vehicle :func:`trainbridge.vehicle.excitation_on_rigid_track` of today's path.
Tolerances: 1e-11 of each channel's largest value. The grids are evaluated by FFTs of 8192 points
over 1000-odd harmonics, whose round-off is about 1e-13 of the largest term (measured 2.5e-13); the
positions are placed on the grid to within 1 nm, which moves a value by 1e-9 m x |r'| < 1e-11 of it.
"""

from __future__ import annotations

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.errors import InputError
from trainbridge.irregularity import generate_profile
from trainbridge.irregularity.profile import GRID_COLUMNS, TrackProfile
from trainbridge.vehicle import excitation_on_rigid_track, train_excitation_on_rigid_track

RTOL = 1e-11  # of a channel's largest value (module docstring)


@pytest.fixture(scope="module")
def profile():
    return generate_profile("german_low", length=900.0, dx=0.25, band=(2.0, 80.0), seed=11, x_start=-400.0)


def _direct(profile, starts, h, count):
    x = np.asarray(starts)[:, None] + h * np.arange(count)[None, :]
    out = np.empty((count, len(starts), 12))
    for d in range(3):
        values = profile.evaluate_components(x, d, method="direct").as_array()  # (4, rows, count)
        out[:, :, d::3] = values.transpose(2, 1, 0)
    return out


def _close(actual, expected):
    scale = np.abs(expected).max(axis=(0, 1))
    assert np.all(np.abs(actual - expected).max(axis=(0, 1)) <= RTOL * scale)


def test_rows_on_grids_equal_the_direct_sum(profile):
    """Rows on two grids (starts a whole number of steps apart, and half a step off), one off
    any grid of the others, crossing the boundary of the grids' blocks (4096 points from the
    profile's start, at -400 + 4096 x 0.05 = -195.2 m): the direct sum."""
    h = 0.05
    starts = [-205.0, -205.0 + 37 * h, -205.0 + 0.5 * h, -204.12345]
    got = profile.on_grid(starts, h, 400)
    assert got.shape == (400, 4, 12) and GRID_COLUMNS[3 * 1 + 2] == "cross_level''"
    _close(got, _direct(profile, starts, h, 400))
    assert len(profile._grids) == 3  # the first two rows share one grid


def test_a_value_does_not_depend_on_what_was_asked_before(profile):
    """The same row gives the same bits from a fresh profile, after other rows, and as part of a
    longer request: a resumed sweep in a new process repeats an uninterrupted one exactly."""
    h = 0.05 + 1e-17  # 300 km/h x (0.05 m / 300 km/h) is 0.05 to round-off: the same grid
    row = [-300.0 + 0.025]
    fresh = generate_profile("german_low", length=900.0, dx=0.25, band=(2.0, 80.0), seed=11, x_start=-400.0)
    first = fresh.on_grid(row, h, 5000)
    profile.on_grid([-395.0, 100.0], 0.05, 3000)
    again = profile.on_grid([-399.0 + 0.025, row[0]], 0.05, 5000)[:, 1:2]
    np.testing.assert_array_equal(first, again)


def test_generic_rows_and_fewer_components(profile):
    """The generic path (any TrackProfile: a spline profile) equals its own evaluate at the same
    positions, and n_components keeps the first columns."""
    sampled = profile.to_sampled(dx=0.25)
    starts, h = [-350.0, -349.975], 0.05
    got = sampled.on_grid(starts, h, 2000, 3)
    x = np.asarray(starts)[:, None] + h * np.arange(2000)[None, :]
    for d in range(3):
        expected = sampled.evaluate_components(x, d).as_array()[:3].transpose(2, 1, 0)
        np.testing.assert_allclose(got[:, :, d::3], expected, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(profile.on_grid(starts, h, 100, 3), profile.on_grid(starts, h, 100)[:, :, :9])


def test_bad_rows_are_refused(profile):
    with pytest.raises(InputError, match="outside the profile extent"):
        profile.on_grid([400.0], 0.05, 10000)
    with pytest.raises(InputError, match="'h'"):
        profile.on_grid([0.0], 0.0, 10)
    with pytest.raises(InputError, match="'count'"):
        profile.on_grid([0.0], 0.05, 0)
    with pytest.raises(InputError, match="'n_components'"):
        profile.on_grid([0.0], 0.05, 10, 5)
    with pytest.raises(InputError, match="'starts'"):
        TrackProfile.on_grid(profile, [np.nan], 0.05, 10)


def test_train_excitation_equals_the_vehicle_by_vehicle_one(profile):
    """The whole-train excitation (ICE3, 32 wheelsets, 300 km/h, 0.05 m per step) equals today's
    per-vehicle excitation_on_rigid_track, channel by channel (values, V r', V^2 r'')."""
    train = tb.Train.from_library("ice3_8car")
    v = 300 / 3.6
    dt = 0.05 / v
    front = -150.0
    n_steps = 6000
    old = np.concatenate([excitation_on_rigid_track(veh.wheelset_offsets, veh.b0, v, dt, n_steps, profile, front - p)
                          for p, veh in zip(train.positions, train.vehicles)], axis=1)
    offsets = np.concatenate([p + veh.wheelset_offsets for p, veh in zip(train.positions, train.vehicles)])
    b0 = np.concatenate([np.full(veh.n_wheelsets, veh.b0) for veh in train.vehicles])
    new = train_excitation_on_rigid_track(front - offsets, b0, v, dt, n_steps, profile)
    assert new.shape == old.shape == (n_steps + 1, 32, 9)
    _close(new, old)
    np.testing.assert_array_equal(train_excitation_on_rigid_track(front - offsets, b0, v, dt, n_steps, None), 0.0)


def test_the_kept_grids_stay_within_the_budget(monkeypatch):
    """Over many steps (every speed below 180 km/h has a step of its own) the grids kept by all
    profiles stay within GRID_CACHE_BYTES plus the grid in use, and a grid evaluated again after
    it was dropped gives the same bits."""
    from trainbridge.irregularity import profile as module

    monkeypatch.setattr(module, "GRID_CACHE_BYTES", 2 * 4096 * 12 * 8)  # two blocks
    p = generate_profile("german_low", length=500.0, dx=0.25, band=(2.0, 80.0), seed=4, x_start=0.0)
    first = p.on_grid([10.0], 0.04, 100)
    for k in range(6):
        p.on_grid([10.0], 0.041 + 0.001 * k, 100)
        kept = sum(g.nbytes for g in p._grids.values())
        assert kept <= 3 * 4096 * 12 * 8
    assert (0.04, 0.0) not in p._grids
    np.testing.assert_array_equal(p.on_grid([10.0], 0.04, 100), first)
