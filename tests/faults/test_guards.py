"""Guards that refuse before running (fault class: "Guards that should refuse before running").

- a time step that cannot resolve the deck acceleration's cut-off: the check is not evaluated and
  names the step needed (was: 0.455 m/s2 passed at dt = 0.1 s where 1 ms gives 0.233);
- a model far beyond memory within the schema's ranges: run and sweep refuse before allocating,
  by the estimate info prints, unless [analysis] max_memory or --allow-large allows it;
- one speed range and one km/h conversion for the schema and the command line.
"""

from __future__ import annotations

import contextlib
import io
import time
from pathlib import Path

import pytest

from trainbridge.cli import main

TINY = """\
name = "tiny"

[bridge]
name = "beam"
spans = [25.0]
elements_per_span = 6
track_type = "ballasted"

[bridge.section]
name = "beam"
E = 2.87e9
nu = 0.25
A = 2.303
Iy = 2.90
Iz = 29.0
J = 2.90
rho = 1000.0
polar_inertia = 3.19e4

[train]
file = "vehicle.toml"

[analysis]
speed_kmh = 100
dt = "DT"
approach = 0.0
tail = 0.0
EXTRA
[output]
record_nodes = [3]
format = "npz"
"""

VEHICLE = Path(__file__).resolve().parents[2] / "examples" / "scenarios" / "biggs_vehicle.toml"


def scenario(tmp_path: Path, dt="1 ms", extra="", **replace) -> Path:
    (tmp_path / "vehicle.toml").write_text(VEHICLE.read_text())
    text = TINY.replace("DT", dt).replace("EXTRA", extra)
    for old, new in replace.items():
        text = text.replace(old, new)
    path = tmp_path / "tiny.toml"
    path.write_text(text)
    return path


def cli(*args) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main([str(a) for a in args])
        except SystemExit as stop:
            code = stop.code
    return code, out.getvalue(), err.getvalue()


# ------------------------------------------------------------------ time step vs the cut-off
def test_a_step_that_cannot_resolve_the_cutoff_leaves_the_deck_acceleration_not_evaluated(tmp_path):
    """A time step that cannot resolve the check's cut-off (5 ms against 43 Hz, the 25 m beam's
    max(30 Hz, 1.5 f1, f3)): check marks the deck acceleration not evaluated (exit 5), naming the
    step needed; at 1 ms it is evaluated (the other checks are evaluated at either step)."""
    from trainbridge.indices.registry import STEPS_PER_PERIOD

    coarse = scenario(tmp_path, dt="5 ms")
    code, _, err = cli("run", "-q", coarse, "-o", tmp_path / "coarse.npz")
    assert code == 0, err
    code, out, _ = cli("check", tmp_path / "coarse.npz", "--json")
    assert code == 5
    import json

    report = json.loads(out)
    reason = report["skipped"]["deck_acceleration"]
    assert "5 ms" in reason and "needs dt <= 2.32 ms" in reason and f"{STEPS_PER_PERIOD} steps per period" in reason
    assert "deck_displacement" in {r["name"] for r in report["rows"]}
    fine = scenario(tmp_path, dt="1 ms")
    assert cli("run", "-q", fine, "-o", tmp_path / "fine.npz")[0] == 0
    code, out, _ = cli("check", tmp_path / "fine.npz", "--json")
    assert code == 0 and "deck_acceleration" not in json.loads(out)["skipped"]


def test_the_resolution_rule_is_ten_steps_per_period_of_the_cutoff():
    """The rule stated: dt <= 1 / (10 f_cut); a result just inside passes, just outside does not."""
    from types import SimpleNamespace

    import numpy as np

    from dataclasses import replace

    from trainbridge.indices.registry import BY_NAME

    assert BY_NAME["deck_acceleration"].resolves is not None  # the index carries the requirement
    probe = replace(BY_NAME["deck_acceleration"], resolves=lambda result: 50.0)
    inside = SimpleNamespace(time=np.arange(0, 1, 1 / 500.0))
    outside = SimpleNamespace(time=np.arange(0, 1, 1 / 490.0))
    assert probe.resolution_problem(inside) is None
    problem = probe.resolution_problem(outside)
    assert problem is not None and "needs dt <= 2 ms" in problem


# ------------------------------------------------------------------------------ memory guard
def test_a_case_beyond_memory_is_refused_before_it_runs(tmp_path):
    """Models far beyond memory within the schema's ranges start anyway (0.001 km/h: info
    estimates over 100 GiB): run and sweep refuse in seconds with exit 2, by the estimate info
    prints, naming both overrides; nothing is written."""
    path = scenario(tmp_path, extra="", **{"speed_kmh = 100": "speed_kmh = 0.001"})
    for args in (("run", "-q", path, "-o", tmp_path / "slow.npz"), ("sweep", "-q", path, "-o", tmp_path / "sw")):
        started = time.perf_counter()
        code, _, err = cli(*args)
        assert code == 2, err
        assert "needs about" in err and "GiB" in err and "max_memory" in err and "--allow-large" in err
        assert "Traceback" not in err
        assert time.perf_counter() - started < 20
    assert not (tmp_path / "slow.npz").exists() and not (tmp_path / "sw").exists()
    code, out, _ = cli("info", path)
    assert code == 0 and "run and sweep refuse it" in out


def test_max_memory_and_allow_large_override_the_guard(tmp_path):
    """[analysis] max_memory sets the limit (a tiny limit refuses the tiny case, a large one lets it
    run) and --allow-large runs it anyway; a malformed max_memory names the key."""
    small = scenario(tmp_path, extra='max_memory = "1 kB"\n')
    code, _, err = cli("run", "-q", small, "-o", tmp_path / "a.npz")
    assert code == 2 and "analysis.max_memory" in err
    assert cli("run", "-q", "--allow-large", small, "-o", tmp_path / "a.npz")[0] == 0
    large = scenario(tmp_path, extra='max_memory = "2 GiB"\n')
    assert cli("run", "-q", large, "-o", tmp_path / "b.npz")[0] == 0
    bad = scenario(tmp_path, extra='max_memory = "lots"\n')
    code, _, err = cli("info", bad)
    assert code == 2 and "analysis.max_memory" in err and "'lots'" in err


# ---------------------------------------------------------------------------- one speed range
def test_one_speed_range_for_the_schema_and_the_command_line(tmp_path):
    """--speed accepted up to 2000 km/h where the schema stops at 720: both stop at MAX_SPEED_KMH."""
    from trainbridge._speed import MAX_SPEED_KMH
    from trainbridge.cli.commands import parse_speeds

    path = scenario(tmp_path)
    code, _, err = cli("run", "-q", path, "--speed", "721", "-o", tmp_path / "x.npz")
    assert code == 2 and "(0, 720] km/h" in err
    with pytest.raises(Exception, match=r"\(0, 720\] km/h"):
        parse_speeds("700:730:10")
    assert parse_speeds(f"{MAX_SPEED_KMH:g}") == [200.0]
    code, _, err = cli("info", scenario(tmp_path, **{"speed_kmh = 100": "speed_kmh = 721"}))
    assert code == 2 and "analysis.speed_kmh" in err and "720" in err
    code, _, err = cli("info", scenario(tmp_path, **{"speed_kmh = 100": 'speed = "721 km/h"'}))
    assert code == 2 and "analysis.speed" in err


def test_speeds_kmh_unit_strings_and_the_command_line_give_the_same_float(tmp_path):
    """speeds_kmh = [150] and --speeds 150 gave speeds one ulp apart under the same case file name:
    the scenario's speeds_kmh, speed_range_kmh, '150 km/h' and --speeds / --speed give one float."""
    from trainbridge.cli.commands import parse_speeds
    from trainbridge.scenario import load_scenario
    from trainbridge.sweep.cases import select_case

    expected = parse_speeds("150")[0]
    forms = ["speeds_kmh = [150]", "speed_kmh = 150", 'speed = "150 km/h"',
             "speed_range_kmh = { start = 150, stop = 150, step = 10 }"]
    for k, form in enumerate(forms):
        directory = tmp_path / f"f{k}"
        directory.mkdir()
        s = load_scenario(scenario(directory, **{"speed_kmh = 100": form}))
        assert s.speeds[0] == expected, (form, s.speeds[0].hex(), expected.hex())
        assert select_case(s, 150.0, None).speed == expected
    assert parse_speeds("100:200:50")[1] == expected
