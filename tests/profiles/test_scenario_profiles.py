"""Scenario files: [track.profile] kind = "piecewise_linear", [[track.defects]] and [train] file = an
axle table — what they build equals the Python API's objects, and bad values name file and key.

The reference is the Python API itself (tests/profiles/test_exact_profiles.py verifies it against
the closed forms): these tests check the plumbing, that a key gives the profile it documents.
"""

from __future__ import annotations

import numpy as np
import pytest

from trainbridge.irregularity import DippedWeld, PiecewiseLinearProfile, RailJoint, generate_profile, spectrum_set
from trainbridge.scenario import ScenarioError, load_scenario
from tolerances import ROUND_OFF

BASE = """
[bridge]
spans = [20.0]
[bridge.section]
E = 3.45e10
nu = 0.2
A = 6.0
Iy = 0.9
Iz = 20.0
J = 1.0
rho = 2500.0
polar_inertia = 52250.0
[train]
{train}
[track]
{track}
[analysis]
speed_kmh = 200
"""

TRACK = """spectrum = "german_low"
seed = 4
[track.profile]
kind = "piecewise_linear"
points = [[5.0, 0.0], [10.0, "5 mm"], [15.0, 0.0]]
radius = 500.0
rail = "right"
[[track.defects]]
kind = "dipped_weld"
x = 12.0
depth = "2 mm"
length = 1.0
rail = "left"
[[track.defects]]
kind = "rail_joint"
x = 18.0
depth = 0.001
length = 1.2
shape = "double_cosine"
short_depth = 0.0004
short_length = 0.1
"""


def scenario(tmp_path, track=TRACK, train='library = "hslm_a1"', files=None):
    for name, text in (files or {}).items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    path = tmp_path / "s.toml"
    path.write_text(BASE.format(train=train, track=track), encoding="utf-8")
    return load_scenario(path)


def test_track_keys_build_the_documented_sum(tmp_path):
    s = scenario(tmp_path)
    track = s.build_track()
    sample = track.parts[0]
    x0, x1 = s._track_extent(max(s.speeds))
    expected_sample = generate_profile(spectrum_set("german_low"), length=x1 - x0, dx=0.25, seed=4, x_start=x0)
    parts = [PiecewiseLinearProfile([[5.0, 0.0], [10.0, 0.005], [15.0, 0.0]], radius=500.0, rail="right"),
             DippedWeld(12.0, 0.002, 1.0, rail="left"),
             RailJoint(18.0, 0.001, 1.2, shape="double_cosine", short_depth=0.0004, short_length=0.1)]
    x = np.linspace(0.0, 25.0, 2501)
    for d in range(3):
        want = sum(p.evaluate(x, d).as_array() for p in parts) + expected_sample.evaluate(x, d).as_array()
        got = track.evaluate(x, d).as_array()
        # the same series and closed forms: round-off of the sums only
        np.testing.assert_allclose(got, want, rtol=0, atol=ROUND_OFF * np.max(np.abs(want)))
    assert sample.x_start == track.x_start  # the sample's extent bounds the run as before
    assert s.build_track() is track  # one sum per sample, kept for every speed
    text = s.summary_text()
    assert "piecewise linear through 3 points (right rails)" in text and "dipped_weld at x = 12 m" in text


def test_defects_alone_on_a_smooth_track(tmp_path):
    s = scenario(tmp_path, track='[[track.defects]]\nkind = "dipped_weld"\nx = 10.0\ndepth = 0.002\nlength = 1.0\n')
    track = s.build_track()
    assert isinstance(track, DippedWeld) and track.depth == 0.002
    assert s.seeds == [None]
    assert "no random irregularities" in s.summary_text()


def test_axle_table_train_from_a_scenario(tmp_path):
    s = scenario(tmp_path, track="", train='file = "axles.csv"\nname = "works train"',
                 files={"axles.csv": "vehicle;position [m];load [kN]\nA;2,5;200\nA;5;200\nB;12;180\n"})
    train = s.build_train()
    assert train.name == "works train" and train.n_vehicles == 2
    np.testing.assert_allclose(train.axle_positions, [2.5, 5.0, 12.0], rtol=1e-15)
    np.testing.assert_allclose(train.axle_loads, [200e3, 200e3, 180e3], rtol=1e-15)


@pytest.mark.parametrize("track, train, files, key, message", [
    ('[track.profile]\nkind = "piecewise_linear"\npoints = [[0.0, 0.0], [0.0, 0.01]]\nrounding = 1.0\n',
     None, None, "track.profile", "point 2 (x = 0 m) does not come after point 1"),
    ('[track.profile]\nkind = "piecewise_linear"\npoints = [[0.0, 0.0], [10.0, 0.01]]\n',
     None, None, "track.profile", "no rounding"),
    ('[track.profile]\nkind = "piecewise_linear"\npoints = [[0.0, 0.0], [10.0, 0.01]]\nrounding = -1.0\n',
     None, None, "track.profile", "rounding: -1.0 is out of range; expected a value > 0 m"),
    ('[track.profile]\nkind = "piecewise_linear"\npoints = [[0.0, 0.0], [10.0, 0.01]]\nround = 1.0\n',
     None, None, "track.profile", "round: unknown key"),
    ('[[track.defects]]\nkind = "dipped_weld"\nx = 10.0\ndepth = 0.002\nlength = -1.0\n',
     None, None, "track.defects[0].length", ""),
    ('[[track.defects]]\nkind = "dipped_weld"\nx = 10.0\ndepth = 0.002\nlength = 1.0\nshape = "angle"\n',
     None, None, "track.defects[0].shape", "only for kind"),
    ('[[track.defects]]\nkind = "rail_joint"\nx = 10.0\ndepth = 0.002\nlength = 1.0\nshape = "double_cosine"\n',
     None, None, "track.defects[0]", "needs 'short_depth'"),
    ('[[track.defects]]\nkind = "squat"\nx = 10.0\ndepth = 0.002\nlength = 1.0\n',
     None, None, "track.defects[0].kind", ""),
    ('profile = "p.csv"\nunits = "mm"\n[[track.defects]]\nkind = "dipped_weld"\nx = 1.0\ndepth = 0.002\n'
     'length = 1.0\nrail = "middle"\n', None, {"p.csv": "x,vertical\n0,0\n"}, "track.defects[0].rail", ""),
    ("", 'file = "axles.csv"\nsheet = "axles"', {"axles.csv": "position [m],load [kN]\n0,1\n"}, "train.sheet",
     "only with an Excel"),
    ("", 'file = "axles.csv"\ntrain = "x"', {"axles.csv": "position [m],load [kN]\n0,1\n"}, "train.train",
     "not with an axle table"),
])
def test_bad_values_name_the_key(tmp_path, track, train, files, key, message):
    with pytest.raises(ScenarioError) as err:
        scenario(tmp_path, track=track, train=train or 'library = "hslm_a1"', files=files).build_track()
    assert err.value.key == key, str(err.value)
    assert message in str(err.value)
    assert str(tmp_path / "s.toml") in str(err.value)


def test_bad_axle_table_row_is_named_under_train_file(tmp_path):
    with pytest.raises(ScenarioError) as err:
        scenario(tmp_path, track="", train='file = "axles.csv"',
                 files={"axles.csv": "position [m],load [kN]\n0,170\n3,-1\n"}).build_train()
    assert err.value.key == "train.file"
    assert "axles.csv: row 3, column 2 (load [kN]): negative axle load" in str(err.value)
