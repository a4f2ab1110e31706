"""[bridge] damping in scenario files (docs/scenario.md, docs/damping.md): each form builds the
damping it names, bad forms are ScenarioErrors naming the key, and `trainbridge info` prints the
ratio of every mode up to the cut-off. Expected ratios: EN 1991-2:2003 Table 6.6 and eq. (6.13) by
hand (prestressed concrete, L = 15 m: 1.0 + 0.07·5 = 1.35 %, Δζ = 0.653 % of Figure 6.15)."""

import math

import pytest

from trainbridge.scenario import ScenarioError
from trainbridge.scenario import load_scenario
from tolerances import ROUND_OFF

BASE = """
[bridge]
spans = [15.0]
elements_per_span = 8
{damping}

[bridge.section]
E = 3.45e10
nu = 0.2
A = 6.0
Iy = 1.2
Iz = 24.0
J = 1.2
rho = 2500.0
polar_inertia = 2e4

[train]
library = "hslm_a1"

[analysis]
speed_kmh = 200
"""


def scenario(tmp_path, damping):
    path = tmp_path / "s.toml"
    path.write_text(BASE.format(damping=damping))
    return path


def bridge_of(tmp_path, damping):
    return load_scenario(scenario(tmp_path, damping)).build_bridge()


def vertical_ratios(bridge):
    return [r.ratio for r in bridge.damping_table() if r.kind == "vertical"]


def test_bare_ratio_is_every_mode(tmp_path):
    b = bridge_of(tmp_path, "damping = 0.02")
    assert vertical_ratios(b) == pytest.approx([0.02] * len(vertical_ratios(b)), rel=ROUND_OFF)
    assert len(vertical_ratios(b)) >= 2
    assert bridge_of(tmp_path, "damping = { modal = 0.03 }").damping_ratios([1.0])[0] == pytest.approx(0.03)


def test_en_rule(tmp_path):
    """Prestressed concrete, 15 m, with Δζ: 1.35 % + 0.653 % (tolerance 6e-6: the figure's three digits)."""
    b = bridge_of(tmp_path, 'damping = { rule = "EN 1991-2", type = "prestressed_concrete", additional = true }')
    assert vertical_ratios(b)[0] == pytest.approx(0.0135 + 0.00653, abs=6e-6)
    b = bridge_of(tmp_path, 'damping = { rule = "EN 1991-2", type = "steel_composite", span = "10 m" }')
    assert vertical_ratios(b)[0] == pytest.approx((0.5 + 0.125 * 10) / 100, rel=ROUND_OFF)


def test_rayleigh_forms(tmp_path):
    """{ rayleigh = [[f1, z1], [f2, z2]] }: ζ(f) = a_m/(2ω) + a_k ω/2 through both pairs (the
    formula, solved by hand for 2 % at 5 and 45 Hz, gives 2 % there)."""
    b = bridge_of(tmp_path, "damping = { rayleigh = [[5.0, 0.02], [45.0, 0.02]] }")
    assert b.damping_ratios([5.0, 45.0]) == pytest.approx([0.02, 0.02], rel=1e-9)
    w1, w2 = 2 * math.pi * 5.0, 2 * math.pi * 45.0
    am, ak = 2 * 0.02 * w1 * w2 / (w1 + w2), 2 * 0.02 / (w1 + w2)
    assert b.rayleigh_coefficients == pytest.approx((am, ak), rel=1e-9)
    b = bridge_of(tmp_path, "damping = { rayleigh = 0.02 }")
    assert vertical_ratios(b)[:2] == pytest.approx([0.02, 0.02], rel=1e-6)


@pytest.mark.parametrize("damping, key, message", [
    ('damping = { rule = "EN 1991-2" }', "bridge.damping.type", "missing value"),
    ('damping = { rule = "EN 1991-2", type = "timber" }', "bridge.damping.type", "timber"),
    ('damping = { rule = "EN 1991-2 2003", type = "steel_composite" }', "bridge.damping.rule", ""),
    ("damping = { modal = 0.02, rayleigh = 0.02 }", "bridge.damping", "modal and rayleigh damping given"),
    ("damping = { rayleigh = 0.02, span = 10.0 }", "bridge.damping.span", "belongs to the EN 1991-2 rule"),
    ("damping = { rayleigh = 0.02, max_frequency = 40.0 }", "bridge.damping.max_frequency", "belongs to modal"),
    ("damping = { rayleigh = [[5.0, 0.02], [5.0, 0.03]] }", "bridge.damping.rayleigh", "frequencies are equal"),
    ("damping = { modal = 1.5 }", "bridge.damping.modal", ""),
    ('damping = { modal = 0.02, above_cutoff = "rayleigh" }', "bridge.damping.above_cutoff", ""),
    ("damping = { modl = 0.02 }", "bridge.damping.modl", ""),
])
def test_bad_forms_name_the_key(tmp_path, damping, key, message):
    with pytest.raises(ScenarioError) as info:
        load_scenario(scenario(tmp_path, damping)).build_bridge()
    text = str(info.value)
    assert key in text and message in text, text


def test_info_prints_damping_per_mode(tmp_path):
    """The summary `trainbridge info` prints (Scenario.summary_text, and summary() for --json)."""
    s = load_scenario(scenario(tmp_path, 'damping = { rule = "EN 1991-2", type = "prestressed_concrete" }'))
    out = s.summary_text()
    assert "damping: modal: EN 1991-2 Table 6.6 prestressed concrete, L = 15 m" in out
    assert "damping per mode: 1: " in out and "1.35 %" in out
    rows = s.summary()["bridge"]["damping"]["modes"]
    assert rows[0]["mode"] == 1 and rows[0]["ratio"] == pytest.approx(0.0135, rel=ROUND_OFF)
