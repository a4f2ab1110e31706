"""Bridge.set_modal_damping / damping_table / the damping= forms of Bridge.girder: what each mode
is reported to get (against the formulas: Rayleigh ζ_i = a_m/(2ω_i) + a_k ω_i/2, Chopra, Dynamics
of Structures, eq. 11.4.3; modal: the given ratio; EN 1991-2:2003 Table 6.6 by hand), and bad
input as InputErrors naming the value."""

import math

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.damping import EN1991_2Damping
from trainbridge.errors import InputError
from tolerances import ROUND_OFF

E, MU, F1, L = 3.45e10, 15e3, 5.0, 15.0
EI = (F1 * 2 * L**2 / math.pi) ** 2 * MU
SECTION = tb.Section(E=E, nu=0.2, A=MU / 2500.0, Iy=EI / E, Iz=20 * EI / E, J=EI / E, rho=2500.0,
                     polar_inertia=2e4)


def girder(damping=None, spans=(L,), **kwargs):
    return tb.Bridge.girder(list(spans), 12, SECTION, damping=damping, **kwargs)


def test_rayleigh_table_is_its_formula():
    """Every row up to the cut-off: a_m/(2ω) + a_k ω/2 of the bridge's own coefficients and
    frequencies (round-off), and the rows stop at the EN cut-off max(30, 1.5 f1, f3) = 45 Hz."""
    b = girder(((5.0, 0.02), (20.0, 0.02)))
    am, ak = b.rayleigh_coefficients
    rows = b.damping_table()
    f = np.array([r.frequency for r in rows])
    w = 2 * math.pi * f
    assert [r.ratio for r in rows] == pytest.approx(am / (2 * w) + ak * w / 2, rel=ROUND_OFF)
    assert [r.mode for r in rows] == list(range(1, len(rows) + 1))
    assert f.max() == pytest.approx(45.0, rel=2e-3) and f.max() <= 45.0 * 1.01
    assert b.frequencies(len(rows) + 1)[-1] > f.max()
    assert len(b.damping_table(max_frequency=25.0)) == int(np.sum(f <= 25.0))


def test_modal_table_is_the_ratio_and_above_the_cut_off():
    b = girder(0.02)
    rows = b.damping_table()
    assert [r.ratio for r in rows] == pytest.approx([0.02] * len(rows), rel=ROUND_OFF)
    above = b.damping_table(max_frequency=200.0)
    cutoff = b._modal_plan().cutoff
    for r in above:  # above the cut-off the stiffness-proportional part alone: 2 % f/f_c
        expected = 0.02 if r.frequency <= cutoff * (1 + 1e-6) else 0.02 * r.frequency / cutoff
        assert r.ratio == pytest.approx(expected, rel=1e-9), r
    none = girder()
    none.set_modal_damping(0.02, above_cutoff="none")
    assert none.damping_ratios([200.0])[0] == 0.0 and none.rayleigh_coefficients == (0.0, 0.0)
    assert "stiffness-proportional above" in b.describe_damping()


def test_dashpots_enter_the_table():
    """A dashpot c at midspan uz adds φᵀ C φ/(2ω) = c φ(mid)²/(2ω) to a vertical mode (written out)."""
    b = girder(0.02)
    mid = 6
    b.add_spring(mid, None, damping={"uz": 5e5})
    modes = b.modes(6)
    k = [i for i, kind in enumerate(modes.kinds) if kind == "vertical"][0]
    phi_mid = modes.shapes[b.free_dof(mid, "uz"), k]
    row = b.damping_table()[k]
    assert row.ratio == pytest.approx(0.02 + 5e5 * phi_mid**2 / (4 * math.pi * modes.frequencies[k]), rel=1e-9)


def test_en_rule_on_a_girder():
    """Prestressed concrete, 15 m (Table 6.6: 1.0 + 0.07·5 = 1.35 %) plus Δζ(15 m) = 0.653 % (Figure
    6.15); a continuous 2 x 15 m girder takes L_Φ = 1.2 · 15 = 18 m: 1.0 + 0.07·2 = 1.14 %."""
    b = girder("en1991-2:prestressed_concrete+additional")
    assert b.damping_table()[0].ratio == pytest.approx(0.0135 + 0.00653, abs=6e-6)
    c = girder(EN1991_2Damping("prestressed_concrete"), spans=(L, L), continuous=True)
    assert c.damping_table()[0].ratio == pytest.approx(0.0114, rel=ROUND_OFF)
    d = girder(EN1991_2Damping("steel", span=30.0))
    assert d.damping_table()[0].ratio == pytest.approx(0.005, rel=ROUND_OFF)


def test_rule_without_a_span_on_a_frame():
    b = girder()
    frame = tb.Bridge.from_matrices(b.stiffness_matrix(), b.mass_matrix(), dofs=b.equation_map(),
                                    nodes=b.node_coordinates, track_lines=[b.track_lines[0]])
    frame.set_modal_damping(EN1991_2Damping("steel"))
    with pytest.raises(InputError, match=r"needs the span, which only a Bridge.girder knows"):
        frame.damping_table()


@pytest.mark.parametrize("value, message", [
    (1.2, r"must lie in \[0, 1\)"), (-0.1, r"must lie in \[0, 1\)"), ("rayleigh:0.02", "is Rayleigh damping"),
    ("often", "expected a ratio"), (None, "expected a ratio"),
])
def test_set_modal_damping_bad_input(value, message):
    with pytest.raises(InputError, match=message):
        girder().set_modal_damping(value)


def test_set_modal_damping_bad_options():
    with pytest.raises(InputError, match="above_cutoff must be 'stiffness' or 'none', got 'all'"):
        girder().set_modal_damping(0.02, above_cutoff="all")
    with pytest.raises(InputError, match=r"max_frequency must be a positive frequency \[Hz\], got -3"):
        girder().set_modal_damping(0.02, max_frequency=-3)


def test_rayleigh_string_keeps_the_old_default():
    """damping="rayleigh:0.02" is what damping=0.02 gave before: 2 % at vertical modes 1 and 2."""
    b = girder("rayleigh:0.02")
    vertical = [r for r in b.damping_table() if r.kind == "vertical"]
    assert [r.ratio for r in vertical[:2]] == pytest.approx([0.02, 0.02], rel=1e-9)
    assert vertical[2].ratio > 0.03


def test_modal_bridge_follows_the_bridge():
    """ModalBridge(bridge, n) (the modal path) gives each mode the bridge's ratio: 2 % in all six."""
    b = girder(0.02)
    modal = tb.ModalBridge(b, 6)
    assert np.asarray(modal.damping_ratios) == pytest.approx([0.02] * 6, rel=ROUND_OFF)
    r = girder("rayleigh:0.02")
    assert np.asarray(tb.ModalBridge(r, 6).damping_ratios) == pytest.approx(
        [row.ratio for row in r.damping_table()][:6], rel=ROUND_OFF)
    assert EN1991_2Damping("reinforced_concrete", span=12.0).ratio() == pytest.approx((1.5 + 0.07 * 8) / 100)
