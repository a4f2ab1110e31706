"""Property-based fuzzing of the scenario schema (hypothesis): a valid scenario (and a valid bridge
model file) is mutated — keys dropped, unknown keys inserted, values swapped for other types,
numbers pushed out of range, random unit strings — and load_scenario must either succeed or raise
a ScenarioError with a non-empty key path: never another exception, never a hang."""

import copy
import signal
from contextlib import contextmanager

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from trainbridge.scenario import ScenarioError, load_scenario

BASE = {
    "name": "fuzz base",
    "bridge": {
        "spans": [12.0, "12 m"], "elements_per_span": 4, "track_eccentricity": "0.5 m", "track_height": 1.0,
        "damping": 0.02, "bearing_stiffness": {"uz": 2e9},
        "section": {"E": "30 GPa", "nu": 0.2, "A": 2.0, "Iy": 0.5, "Iz": 5.0, "J": 1.0, "rho": 2500.0,
                    "added_mass": "2 t/m"},
    },
    "train": {"library": "hslm_a1", "moving_forces": True},
    "track": {"spectrum": "german", "class": "low", "band": ["2 m", 80.0], "seed": 7, "dx": 0.25},
    "analysis": {"speed_range_kmh": {"start": 200, "stop": 240, "step": 20}, "approach": "20 m", "tail": 0.5,
                 "time_step": {"max_travel": 0.05, "max_dt": "1 ms"}, "newmark": {"alpha": -0.05},
                 "isi": {"tolerance": 1e-4, "scheme": "aitken", "max_passes": 20}},
    "output": {"record_nodes": [2], "floor_points": [[1.0, 0.0]], "format": "npz"},
    "checks": {"code": "EN", "line_speed": "250 km/h", "limits": {"deck_acceleration": "3.5 m/s^2"}},
}

MODEL = {
    "name": "fuzz frame",
    "nodes": [[0.0, 0.0, 0.0], [5.0, 0.0, 0.0], ["10 m", 0.0, 0.0]],
    "sections": {"deck": {"E": 3.0e10, "nu": 0.2, "A": 2.0, "Iy": 0.5, "Iz": 5.0, "J": 1.0, "rho": 2500.0}},
    "elements": [{"section": "deck", "chain": [0, 1, 2]}],
    "supports": [{"node": 0, "dofs": ["ux", "uy", "uz", "rx"]}, {"node": 2, "dofs": ["uy", "uz", "rx"]}],
    "springs": [{"node_i": 1, "stiffness": {"uz": "1e6 N/m"}}],
    "masses": [{"node": 1, "mass": "2 t"}],
    "track_lines": [{"nodes": [0, 1, 2], "eccentricity": 0.0}],
    "damping": {"ratio": 0.02},
}
MODEL_SCENARIO = {"bridge": {"model": "frame.toml"}, "train": {"library": "hslm_a1"},
                  "analysis": {"speed": "200 km/h"}}

UNITS = ["m", "km", "mm", "kg", "t", "s", "ms", "km/h", "m/s", "m/s^2", "Pa", "GPa", "N", "kN", "N/m", "Hz", "rad",
         "t/m", "kg/m^3", "m^4", "m^2", "", "furlong", "parsec", "degC", "%", "m**99", "1/s", "foo", "m/"]
ODD_VALUES = [None, True, False, 0, -1, 1, 10**6, 2**70, -(2**70), 0.0, -1.0, 1e-300, 1e300, -1e300,
              float("nan"), float("inf"), float("-inf"), "", "x", "1e999 m", "nan m", "-3 m", "32 kg",
              "300 km/h", [], [1.0], [1, "a", True], {}, {"a": 1}]


def _paths(doc, prefix=()):
    """Every (path, value) in a nested document, tables and lists included."""
    out = []
    items = doc.items() if isinstance(doc, dict) else enumerate(doc) if isinstance(doc, list) else []
    for key, value in items:
        path = prefix + (key,)
        out.append(path)
        out.extend(_paths(value, path))
    return out


def _parent(doc, path):
    for key in path[:-1]:
        doc = doc[key]
    return doc


@st.composite
def mutated(draw, base):
    doc = copy.deepcopy(base)
    for _ in range(draw(st.integers(1, 3))):
        paths = _paths(doc)
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent, key = _parent(doc, path), path[-1]
        kind = draw(st.sampled_from(["drop", "insert", "swap", "range", "unit"]))
        if kind == "drop":
            del parent[key]
        elif kind == "insert":
            table = parent if isinstance(parent, dict) else doc
            table[draw(st.sampled_from(["spam", "Spans", "spans ", "E", "class", "speed_kmh", "model"]))] = \
                draw(st.sampled_from([v for v in ODD_VALUES if v is not None]))
        elif kind == "swap":
            value = draw(st.sampled_from(ODD_VALUES))
            if value is None:
                del parent[key]
            else:
                parent[key] = value
        elif kind == "range":
            parent[key] = draw(st.one_of(st.floats(allow_nan=False, width=64), st.integers(-(10**9), 10**9)))
        else:
            number = draw(st.floats(-1e6, 1e6, allow_nan=False))
            unit = draw(st.one_of(st.sampled_from(UNITS), st.text(max_size=8)))
            parent[key] = f"{number:g} {unit}"
    return doc


@contextmanager
def time_limit(seconds):
    """Fail (rather than hang) if loading takes longer than ``seconds``: SIGALRM in the main thread."""
    def stop(signum, frame):
        raise TimeoutError(f"load_scenario took more than {seconds} s")

    previous = signal.signal(signal.SIGALRM, stop)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _load(path):
    # 10 s: a valid mutated scenario builds a small girder and a track sample in well under 1 s
    with time_limit(10.0):
        try:
            load_scenario(path)
        except ScenarioError as err:
            assert err.key and err.key.strip(), str(err)
            assert str(err).startswith(err.file)


def test_the_base_documents_are_valid(tmp_path):
    """The fuzzer starts from valid files (else it would test only the first error)."""
    (tmp_path / "s.toml").write_text(tomli_w.dumps(BASE))
    load_scenario(tmp_path / "s.toml")
    (tmp_path / "frame.toml").write_text(tomli_w.dumps(MODEL))
    (tmp_path / "m.toml").write_text(tomli_w.dumps(MODEL_SCENARIO))
    load_scenario(tmp_path / "m.toml")


# No example database: the runs stay independent of earlier ones and leave no files behind.
FUZZ = settings(max_examples=120, deadline=5000, database=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])


@pytest.mark.slow  # 5 s in the full suite on the loaded 2-core machine (load ~7)
@FUZZ
@given(doc=mutated(BASE))
def test_mutated_scenarios_fail_cleanly(tmp_path, doc):
    path = tmp_path / "fuzz.toml"
    path.write_text(tomli_w.dumps(doc))
    _load(path)


@pytest.mark.slow  # 6 s in the full suite on the loaded 2-core machine (load ~7)
@FUZZ
@given(doc=mutated(MODEL))
def test_mutated_model_files_fail_cleanly(tmp_path, doc):
    (tmp_path / "frame.toml").write_text(tomli_w.dumps(doc))
    (tmp_path / "m.toml").write_text(tomli_w.dumps(MODEL_SCENARIO))
    _load(tmp_path / "m.toml")


@pytest.mark.parametrize("text", ["x = \x00", "\xff\xfe", "[a]\n[a]\n", "a = [1, 2", "=", "[[bridge]]\n"])
def test_raw_garbage_fails_cleanly(tmp_path, text):
    """Bytes that are not TOML (or not UTF-8) give a ScenarioError with a position."""
    path = tmp_path / "g.toml"
    path.write_bytes(text.encode("latin-1"))
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.key
