"""Large models: info finishes, and the memory guard holds for the library as for the command line
(fault class: "Models far beyond memory within the schema's ranges start anyway ... 200 spans x 1 000
elements: info does not finish in 5 minutes").

The 200-span viaduct did not finish because the deck description asked an eigen solver of the
whole model for hundreds of modes clustered at a few frequencies (each of the 200 equal spans
repeats f1, f2, f3). A chain of separate spans is many structures: K and M are block diagonal,
each distinct span is solved once (:mod:`trainbridge._block_modes`). These tests check that
solution against the whole-model solver and against beam theory, and that the library refuses
a case beyond memory as ``trainbridge run`` does.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

import trainbridge._block_modes as block_modes
from trainbridge import Bridge, InputError, Section
from trainbridge._block_modes import lowest_modes, split_parts
from tolerances import ROUND_OFF

SECTION = Section(name="beam", E=2.87e9, nu=0.25, A=2.303, Iy=2.90, Iz=29.0, J=2.90, rho=1000.0, polar_inertia=3.19e4)


def chain(spans, elements_per_span):
    """Simply supported spans, each its own deck (no element or spring joins two)."""
    return Bridge.girder(spans, elements_per_span=elements_per_span, section=SECTION, continuous=False)


def split_parts_of(bridge):
    return split_parts(bridge.model)


def whole_and_split(bridge, monkeypatch):
    monkeypatch.setattr(block_modes, "SPLIT_ABOVE_DOFS", 10**12)  # the whole-model solver
    whole = bridge.deck_description()
    monkeypatch.setattr(block_modes, "SPLIT_ABOVE_DOFS", 0)  # split into parts
    block_modes._CACHE.clear()
    split = bridge.deck_description()
    return whole, split


def test_parts_of_a_span_chain_give_the_whole_models_frequencies(monkeypatch):
    """Six equal separate 25 m spans: the lowest modes of the model (frequencies, kinds) and each
    span's three vertical frequencies from one solve of one span equal the whole-model solve
    (Spectra shift-invert on the whole model) to 1e-8 relative: the two eigen solvers converge
    to about 1e-10 (measured 1.4e-10), with margin."""
    bridge = chain([25.0] * 6, 20)
    parts = split_parts(bridge.model)
    # a straight girder's axial, torsional, lateral and vertical DOFs are uncoupled too: each
    # distinct span gives as many parts as one span alone, each occurring six times
    single = split_parts_of(chain([25.0], 20))
    assert parts is not None and len(parts) == len(single) and all(len(p.instances) == 6 for p in parts)
    whole, split = whole_and_split(bridge, monkeypatch)
    np.testing.assert_allclose(split.frequencies, whole.frequencies, rtol=1e-8)
    assert split.mode_kinds == whole.mode_kinds
    assert len(split.span_frequencies) == 6
    for got, expected in zip(split.span_frequencies, whole.span_frequencies):
        np.testing.assert_allclose(got, expected, rtol=1e-8)


def test_span_frequencies_of_the_parts_follow_beam_theory(monkeypatch):
    """Spans of 20 m and 30 m alternating (two distinct parts): each span's vertical frequencies
    are the Euler-Bernoulli simply supported beam's f_n = (n pi / L)^2 / (2 pi) sqrt(EI / m)
    (e.g. Clough & Penzien, Dynamics of Structures, 2nd ed., eq. 18-24) for n = 1, 2, 3, to
    1e-4 relative: the cubic Hermite elements' discretisation error at 40 elements per span is
    below 1e-5 for n <= 3 (consistent mass, error ~ (n h / L)^4)."""
    spans = [20.0, 30.0, 20.0, 30.0]
    bridge = chain(spans, 40)
    parts = split_parts(bridge.model)
    per_span = len(split_parts_of(chain([20.0], 40)))
    assert parts is not None and len(parts) == 2 * per_span and all(len(p.instances) == 2 for p in parts)
    _, split = whole_and_split(bridge, monkeypatch)
    m = SECTION.rho * SECTION.A
    for length, frequencies in zip(spans, split.span_frequencies):
        expected = [(n * math.pi / length) ** 2 / (2 * math.pi) * math.sqrt(SECTION.E * SECTION.Iy / m)
                    for n in (1, 2, 3)]
        np.testing.assert_allclose(frequencies[:3], expected, rtol=1e-4)


def test_a_continuous_girder_keeps_its_spans_coupled(monkeypatch):
    """A continuous girder couples its spans in bending: its vertical DOFs form one part (not one
    per span), and the split model's lowest modes and kinds equal the whole-model solve (1e-8, as
    above); the uncoupled DOF groups of a straight girder (axial, torsional) are still parts."""
    bridge = Bridge.girder([25.0, 30.0], elements_per_span=10, section=SECTION, continuous=True)
    parts = split_parts(bridge.model)
    assert parts is not None
    vertical = [p for p in parts if set(np.unique(p.component)) >= {2, 4}]
    assert len(vertical) == 1 and len(vertical[0].instances) == 1
    whole, split = whole_and_split(bridge, monkeypatch)
    np.testing.assert_allclose(split.frequencies, whole.frequencies, rtol=1e-8)
    assert split.mode_kinds == whole.mode_kinds


def test_lowest_modes_count_each_occurrence():
    """Three equal spans: the lowest 3 modes of the model are the first mode of each span, at one
    frequency (a solve of the whole model repeats it three times)."""
    bridge = chain([25.0] * 3, 10)
    parts = split_parts(bridge.model)
    f, kinds = lowest_modes(parts, 4)
    assert f.size == 4
    np.testing.assert_allclose(f[:3], f[0], rtol=ROUND_OFF)
    assert f[3] > f[0] * 1.01


@pytest.mark.slow  # 10 s in the full suite on the loaded 2-core machine (load ~7)
def test_info_of_a_long_viaduct_finishes(tmp_path):
    """trainbridge info on 120 separate spans x 40 elements (145 000 free DOFs, 360 span
    frequencies): it finishes (here within the 300 s the issue allowed; it took about 20 s at
    load 9), names the spans once per run of equal spans, and says whether a run would be refused."""
    from tests.faults.test_guards import VEHICLE, TINY

    (tmp_path / "vehicle.toml").write_text(VEHICLE.read_text())
    text = TINY.replace("DT", "1 ms").replace("EXTRA", "").replace(
        "spans = [25.0]", "spans = [" + ", ".join(["25.0"] * 120) + "]").replace(
        "elements_per_span = 6", "elements_per_span = 40").replace("record_nodes = [3]", "record = \"none\"")
    path = tmp_path / "viaduct.toml"
    path.write_text(text)
    done = subprocess.run([sys.executable, "-m", "trainbridge", "info", str(path)], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "spans: 120 × 25 m" in done.stdout
    assert "memory:" in done.stdout and "Traceback" not in done.stderr


def test_the_library_refuses_a_case_beyond_memory(tmp_path):
    """Scenario.run and run_sweep apply the same guard as trainbridge run and sweep (the peak
    estimate of info against the limit), before anything is allocated, unless allow_large."""
    from tests.faults.test_guards import scenario

    from trainbridge.scenario import load_scenario
    from trainbridge.sweep import run_sweep

    path = scenario(tmp_path, extra='max_memory = "1 kB"\n')
    loaded = load_scenario(path)
    with pytest.raises(InputError, match="analysis.max_memory"):
        loaded.run(loaded.speeds[0])
    with pytest.raises(InputError, match="analysis.max_memory"):
        run_sweep(loaded, tmp_path / "sweep")
    assert not (tmp_path / "sweep").exists()
    result = loaded.run(loaded.speeds[0], allow_large=True)
    assert result.time.size > 1
