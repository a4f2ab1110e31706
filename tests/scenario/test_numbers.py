"""Numbers of a scenario run checked against independent computations (QA round 2).

Each test cites the reference it is checked against and why its tolerance is what it is.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import scipy.signal

from trainbridge.indices import deck
from trainbridge.scenario import load_scenario

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "scenarios"
# the 15 m RC slab of examples/scenarios/hslm_15m.toml
E, IY, MASS = 34e9, 0.40942, 6.8 * 2500 + 6300.0
SPANS = (10.0, 12.0, 10.0)


def _closed_form(length: float, n: int) -> float:
    """f_n = n² π / (2 L²) √(EI/m) of a simply supported Euler–Bernoulli beam."""
    return n * n * math.pi / (2 * length ** 2) * math.sqrt(E * IY / MASS)


def _hslm_a1_at_300(replace: dict[str, str], after: dict[str, str] | None = None) -> list[str]:
    """The lines of examples/scenarios/hslm_15m.toml with HSLM-A1 alone at 300 km/h: a line starting
    with a key of ``replace`` becomes its value, one starting with a key of ``after`` is followed
    by its value."""
    lines, skip = [], False
    for line in (EXAMPLES / "hslm_15m.toml").read_text().splitlines():
        if line.startswith("library = ["):
            lines.append('library = "hslm_a1"')
            skip = not line.rstrip().endswith("]")
            continue
        if skip:
            skip = not line.rstrip().endswith("]")
            continue
        if line.startswith("speed_range_kmh"):
            line = "speed_kmh = 300"
        line = next((new for key, new in replace.items() if line.startswith(key)), line)
        lines.append(line)
        lines.extend(new for key, new in (after or {}).items() if line.startswith(key))
    return lines


@pytest.fixture(scope="module")
def unequal_spans(tmp_path_factory):
    """Three simply supported spans 10 + 12 + 10 m of the hslm_15m slab, HSLM-A1 at 300 km/h."""
    lines = _hslm_a1_at_300({"spans = ": 'spans = ["10 m", "12 m", "10 m"]',
                             "elements_per_span": "elements_per_span = 10"})
    path = tmp_path_factory.mktemp("unequal") / "unequal.toml"
    path.write_text("\n".join(lines) + "\n")
    scenario = load_scenario(path)
    return scenario, scenario.run(scenario.speeds[0])


def test_each_span_stores_its_own_vertical_frequencies(unequal_spans):
    """bridge_info["span_frequencies"] holds, per simply supported span, that span's vertical
    frequencies: the first three against the closed form f_n = n² π/(2 L²) √(EI/m). Tolerance
    0.3 %: the FE model (10 cubic Hermite elements per span, consistent mass, the rotary inertia
    and shear of the section not in the closed form) is within 0.06 % at f3."""
    scenario, result = unequal_spans
    per_span = result.metadata["bridge_info"]["span_frequencies"]
    assert len(per_span) == 3
    for length, freqs in zip(SPANS, per_span):
        for n in (1, 2, 3):
            assert freqs[n - 1] == pytest.approx(_closed_form(length, n), rel=3e-3)


def _independent_filter(cutoff, dt):
    """(b, a) of an elliptic low-pass whose forward-and-backward gain is within 0.1 % of 1 up to
    ``cutoff`` and at most 1e-3 from 1.5 × ``cutoff``: the deck check's stated bands
    (docs/conventions.md, "Deck-acceleration filter"), another design than its Chebyshev II."""
    ripple, stop = -10 * np.log10(1 - 1e-3), 30.0
    order, _ = scipy.signal.ellipord(cutoff, 1.5 * cutoff, ripple, stop, fs=1.0 / dt)
    return scipy.signal.ellip(order, ripple, stop, cutoff, fs=1.0 / dt)


def test_each_span_is_filtered_with_its_own_en1990_cutoff(unequal_spans):
    """EN 1990 A2.4.4.2.1(4): the deck acceleration is taken up to max(30 Hz, 1.5 f1, f3) of the
    member; for a chain of simply supported spans 10 + 12 + 10 m that is 109.3 Hz (10 m: f3 of the
    closed form) and 75.9 Hz (12 m), not the 33.7 Hz that f1, f3 of the whole bridge (8.4, 12.1,
    33.7 Hz) give. Reference: the raw node accelerations filtered by an independent zero-phase
    filter with the check's pass and stop band (docs/conventions.md: flat within 0.1 % up to the
    closed-form cut-off, -60 dB from 1.5 × it), but another design (elliptic, transfer-function
    form through scipy's filtfilt, its own edge padding). Tolerance 1 %: the two filters differ
    in the transition band only, by at most 0.05 % on these peaks, while the whole-bridge cut-off gives 5.5 %
    less on the 10 m spans."""
    scenario, result = unequal_spans
    cols = deck.deck_node_columns(result)
    span_of = np.asarray(result.metadata["bridge_info"]["record_node_span"])[cols]
    raw = result.node_acceleration[:, cols, 2]
    filtered = deck.deck_acceleration(result)
    cutoffs = deck.deck_acceleration_cutoffs(result)
    for s, length in enumerate(SPANS):
        on = span_of == s
        fc = max(30.0, 1.5 * _closed_form(length, 1), _closed_form(length, 3))
        assert cutoffs[on] == pytest.approx(fc, rel=3e-3)
        b, a = _independent_filter(fc, result.dt)
        own = np.abs(scipy.signal.filtfilt(b, a, raw[:, on], axis=0)).max()
        assert np.abs(filtered[:, on]).max() == pytest.approx(own, rel=1e-2)


def test_without_span_frequencies_the_whole_bridge_rule_applies(unequal_spans):
    """A results file written before span_frequencies existed (metadata without the key) keeps the
    rule on the whole bridge: max(30, 1.5 × 8.43, 33.73) Hz from the stored frequencies (the third
    distinct vertical frequency is f2 of the 12 m span, closed form 33.73 Hz; tolerance 0.3 % as
    above)."""
    scenario, result = unequal_spans
    info = dict(result.metadata["bridge_info"])
    del info["span_frequencies"]
    old = type(result)(**{**result.__dict__, "metadata": {**result.metadata, "bridge_info": info}})
    assert np.allclose(deck.deck_acceleration_cutoffs(old), _closed_form(12.0, 2), rtol=3e-3)
    assert np.allclose(deck.deck_acceleration(old),
                       deck.deck_acceleration(result, cutoff=deck.deck_acceleration_cutoff(old)))


def test_static_pass_is_the_influence_line_superposition(unequal_spans):
    """Result.static_node_displacement (the quasi-static pass behind dynamic_amplification) at
    every deck node equals Σ_k P_k w(a_k, x) with the Euler–Bernoulli influence line of a simply
    supported span, w = P b x (L² − b² − x²)/(6 EI L) for x <= a (so P L³/48EI at midspan for one
    axle at midspan), over the axles on that span. Tolerance 1e-8 relative to the peak: cubic
    Hermite elements with consistent nodal loads give the exact nodal deflections of the beam."""
    scenario, result = unequal_spans
    info = result.metadata["bridge_info"]
    cols = deck.deck_node_columns(result)
    x = np.asarray(info["record_node_x"])[cols]
    span_of = np.asarray(info["record_node_span"])[cols]
    loads = np.asarray(result.metadata["train_info"]["axle_loads"])
    position = result.wheelset_position
    ei = E * IY
    own = np.zeros((position.shape[0], cols.size))
    for s, (x0, x1) in enumerate(info["spans"]):
        length = x1 - x0
        xn = (x - x0)[span_of == s][None, :]
        for k, p in enumerate(loads):
            a = (position[:, k] - x0)[:, None]
            on = (a >= 0) & (a <= length)
            a = np.clip(a, 0.0, length)
            b = length - a
            w = np.where(xn <= a, b * xn * (length**2 - b**2 - xn**2),
                         a * (length - xn) * (length**2 - a**2 - (length - xn) ** 2)) / (6 * ei * length)
            own[:, span_of == s] += np.where(on, p * w, 0.0)
    static = -result.static_node_displacement[:, cols, 2]
    assert np.abs(static - own).max() <= 1e-8 * own.max()


@pytest.fixture(scope="module")
def eccentric_track(tmp_path_factory):
    """The hslm_15m slab with its track 2 m left of the axis, HSLM-A1 at 300 km/h."""
    lines = _hslm_a1_at_300({}, after={"elements_per_span": 'track_eccentricity = "2 m"'})
    path = tmp_path_factory.mktemp("eccentric") / "eccentric.toml"
    path.write_text("\n".join(lines) + "\n")
    scenario = load_scenario(path)
    return scenario.run(scenario.speeds[0])


def test_deck_acceleration_is_taken_at_the_eccentric_track(eccentric_track):
    """EN 1990 A2.4.4.2.1 limits the deck acceleration for the ballast's stability, i.e. at the
    track: for a track at e = 2 m left of the axis that is üz + e·r̈x (a roll rx lifts a point at
    +y by y·rx, conventions.md), not the axis' üz. Reference: the raw node accelerations combined
    by hand and filtered by an independent zero-phase filter with the check's pass and stop band
    (elliptic, pass band to the cut-off 48.6 Hz = f3 of the 15 m span, -60 dB from 1.5 × it;
    scipy filtfilt). Tolerance 1 % (the two filters differ in the transition band only, 0.15 % on
    this peak); the axis value is 6 % lower here. The sign is
    checked on the quasi-static pass: loads at e > 0 twist the deck down on the left, so the
    track deflects more than the axis."""
    result = eccentric_track
    cols = deck.deck_node_columns(result)
    acc = result.node_acceleration[:, cols]
    fc = max(30.0, 1.5 * _closed_form(15.0, 1), _closed_form(15.0, 3))
    b, a = _independent_filter(fc, result.dt)
    at_track = np.abs(scipy.signal.filtfilt(b, a, acc[:, :, 2] + 2.0 * acc[:, :, 3], axis=0)).max()
    at_axis = np.abs(scipy.signal.filtfilt(b, a, acc[:, :, 2], axis=0)).max()
    assert np.abs(deck.deck_acceleration(result)).max() == pytest.approx(at_track, rel=1e-2)
    assert at_track > 1.05 * at_axis
    static = result.static_node_displacement[:, cols]
    assert (-(static[:, :, 2] + 2.0 * static[:, :, 3])).max() > (-static[:, :, 2]).max()
