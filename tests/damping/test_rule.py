"""The EN 1991-2 damping rule (trainbridge.damping) against the standard.

References: EN 1991-2:2003, 6.4.6.3.1, Table 6.6 (lower bound of the percentage of critical
damping ζ by bridge type and span L) and 6.4.6.3.1(3), eq. (6.13) (the additional damping Δζ of
spans below 30 m, plotted in Figure 6.15). The expected values are the table's formulas evaluated
by hand (written out below, not computed by the package) and, for Δζ, the values of Figure 6.15
(0.110 % at 5 m, 0.329 % at 10 m, 0.653 % at 15 m, 0.296 % at 20 m, 0.060 % at 25 m, 0 at 30 m)."""

import math

import pytest

from trainbridge.damping import (EN1991_2Damping, additional_damping, determinant_span, en1991_2_damping,
                                 lower_bound_damping, parse_damping)
from trainbridge.errors import InputError
from tolerances import ROUND_OFF

# Table 6.6 by hand, in %: steel/composite 0.5 + 0.125 (20 - L), prestressed 1.0 + 0.07 (20 - L),
# filler beam / reinforced 1.5 + 0.07 (20 - L) for L < 20 m; 0.5, 1.0, 1.5 from 20 m.
TABLE_6_6_BY_HAND = {
    # L:    steel_composite, prestressed_concrete, reinforced_concrete   [%]
    5.0: (0.5 + 0.125 * 15, 1.0 + 0.07 * 15, 1.5 + 0.07 * 15),   # 2.375, 2.05, 2.55
    10.0: (0.5 + 0.125 * 10, 1.0 + 0.07 * 10, 1.5 + 0.07 * 10),  # 1.75, 1.70, 2.20
    15.0: (0.5 + 0.125 * 5, 1.0 + 0.07 * 5, 1.5 + 0.07 * 5),     # 1.125, 1.35, 1.85
    19.9: (0.5 + 0.125 * 0.1, 1.0 + 0.07 * 0.1, 1.5 + 0.07 * 0.1),  # 0.5125, 1.007, 1.507
    20.0: (0.5, 1.0, 1.5),
    25.0: (0.5, 1.0, 1.5),
    40.0: (0.5, 1.0, 1.5),
}
TYPES = ("steel_composite", "prestressed_concrete", "reinforced_concrete")


@pytest.mark.parametrize("span", sorted(TABLE_6_6_BY_HAND))
@pytest.mark.parametrize("column", range(3))
def test_table_6_6(span, column):
    """EN 1991-2:2003 Table 6.6 at L = 5 ... 40 m for every bridge type (fractions, not %).
    Tolerance 1e-12: the same arithmetic, only round-off differs."""
    expected = TABLE_6_6_BY_HAND[span][column] / 100
    assert lower_bound_damping(TYPES[column], span) == pytest.approx(expected, abs=ROUND_OFF)
    assert en1991_2_damping(TYPES[column], span) == pytest.approx(expected, abs=ROUND_OFF)


def test_table_6_6_printed_values():
    """The round values of Table 6.6 itself: 0.5 %, 1.0 %, 1.5 % from 20 m on, and the L < 20 m
    lines reaching them continuously at 20 m (EN 1991-2:2003 Table 6.6)."""
    for kind, at_20 in zip(TYPES, (0.005, 0.010, 0.015)):
        assert en1991_2_damping(kind, 20.0) == at_20
        assert en1991_2_damping(kind, 20.0 - 1e-9) == pytest.approx(at_20, abs=1e-10)


@pytest.mark.parametrize("span, percent", [(5.0, 0.110), (10.0, 0.329), (15.0, 0.653), (20.0, 0.296),
                                           (25.0, 0.060)])
def test_additional_damping_figure_6_15(span, percent):
    """Δζ of EN 1991-2:2003 eq. (6.13) against the values read from Figure 6.15 (three digits:
    tolerance 0.0006 %, half a unit of the last digit plus round-off)."""
    assert additional_damping(span) * 100 == pytest.approx(percent, abs=6e-4)


@pytest.mark.parametrize("span", [5.0, 10.0, 15.0, 19.9, 20.0, 25.0, 29.0])
def test_additional_damping_by_hand(span):
    """Eq. (6.13) written out here: Δζ = (0.0187 L − 0.00064 L²)/(1 − 0.0441 L − 0.0044 L² + 0.000255 L³) %."""
    L = span
    expected = (0.0187 * L - 0.00064 * L**2) / (1 - 0.0441 * L - 0.0044 * L**2 + 0.000255 * L**3) / 100
    assert additional_damping(span) == pytest.approx(expected, rel=ROUND_OFF)
    for kind in TYPES:
        assert en1991_2_damping(kind, span, additional=True) == pytest.approx(
            lower_bound_damping(kind, span) + expected, rel=ROUND_OFF)


def test_additional_damping_never_negative():
    """The numerator 0.0187 L − 0.00064 L² of eq. (6.13) changes sign at L = 0.0187/0.00064 =
    29.22 m: between there and 30 m the formula is slightly negative (−0.003 % at 29.6 m, written
    out here); an additional damping cannot remove damping, so it is 0 there."""
    L = 29.6
    assert (0.0187 * L - 0.00064 * L**2) / (1 - 0.0441 * L - 0.0044 * L**2 + 0.000255 * L**3) < 0
    assert additional_damping(29.6) == 0.0 and additional_damping(29.2) > 0


@pytest.mark.parametrize("span", [30.0, 40.0, 100.0])
def test_additional_damping_only_below_30_m(span):
    """6.4.6.3.1(3) gives Δζ for spans below 30 m only: none from 30 m on (the formula itself would
    turn negative: −0.006 % at 30 m, written out here)."""
    L = 30.0
    assert (0.0187 * L - 0.00064 * L**2) / (1 - 0.0441 * L - 0.0044 * L**2 + 0.000255 * L**3) < 0
    assert additional_damping(span) == 0.0
    assert en1991_2_damping("prestressed_concrete", span, additional=True) == 0.010


def test_example_of_the_interface():
    """en1991_2_damping("prestressed_concrete", span=15.0, additional=True): 1.35 % + 0.653 %
    (Table 6.6, Figure 6.15 value; tolerance as there)."""
    assert en1991_2_damping("prestressed_concrete", span=15.0, additional=True) * 100 == pytest.approx(
        1.35 + 0.653, abs=6e-4)


@pytest.mark.parametrize("alias, row", [("steel", "steel_composite"), ("Composite", "steel_composite"),
                                        ("filler beam", "reinforced_concrete"), ("prestressed", "prestressed_concrete"),
                                        ("filler-beam and reinforced concrete", "reinforced_concrete")])
def test_aliases(alias, row):
    assert en1991_2_damping(alias, 12.0) == en1991_2_damping(row, 12.0)


@pytest.mark.parametrize("kind, span, message", [
    ("timber", 10.0, r"bridge type 'timber' is not in EN 1991-2 Table 6\.6"),
    (3, 10.0, r"bridge type: expected one of .* got 3"),
    ("steel", 0.0, r"span must be a positive length \[m\], got 0\.0"),
    ("steel", -5.0, r"span must be a positive length \[m\], got -5\.0"),
    ("steel", math.nan, r"span must be a positive length \[m\], got nan"),
    ("steel", math.inf, r"span must be a positive length \[m\], got inf"),
    ("steel", True, r"span must be a positive length \[m\], got True"),
    ("steel", "10", r"span must be a positive length \[m\], got '10'"),
])
def test_bad_input(kind, span, message):
    with pytest.raises(InputError, match=message):
        en1991_2_damping(kind, span)


def test_additional_flag_checked():
    with pytest.raises(InputError, match="additional must be true or false, got 'yes'"):
        en1991_2_damping("steel", 10.0, additional="yes")


def test_determinant_span():
    """Simply supported: the longest span. Continuous: L_Φ = k L_m of EN 1991-2:2003 Table 6.2
    case 5.1 (k = 1.2, 1.3, 1.4, 1.5 for n = 2, 3, 4, ≥ 5), at least the longest span (by hand)."""
    assert determinant_span([15.0, 20.0], continuous=False) == 20.0
    assert determinant_span([20.0, 20.0], continuous=True) == pytest.approx(24.0)
    assert determinant_span([15.0, 20.0, 15.0], continuous=True) == pytest.approx(1.3 * 50 / 3)  # 21.67 > 20
    assert determinant_span([10.0, 20.0, 10.0], continuous=True) == 20.0  # 1.3 x 13.3 = 17.3 < longest
    assert determinant_span([10.0, 30.0, 10.0], continuous=True) == 30.0  # 1.3 x 16.7 = 21.7 < longest
    assert determinant_span([10.0] * 6, continuous=True) == pytest.approx(15.0)
    with pytest.raises(InputError, match="span length must be a positive length"):
        determinant_span([10.0, -1.0], continuous=False)


def test_rule_object_and_parser():
    rule = EN1991_2Damping("prestressed", additional=True, span=15.0)
    assert rule.bridge_type == "prestressed_concrete"
    assert rule.ratio() == en1991_2_damping("prestressed_concrete", 15.0, additional=True)
    assert EN1991_2Damping("steel").ratio(10.0) == pytest.approx(0.0175)
    with pytest.raises(InputError, match="the span is not known"):
        EN1991_2Damping("steel").ratio()
    assert parse_damping(0.02).kind == "modal" and parse_damping(0.02).ratio == 0.02
    assert parse_damping("modal:0.03").ratio == 0.03
    r = parse_damping("rayleigh:0.02")
    assert (r.kind, r.ratio) == ("rayleigh", 0.02)
    e = parse_damping("en1991-2:prestressed_concrete+additional")
    assert e.kind == "modal" and e.ratio == EN1991_2Damping("prestressed_concrete", additional=True)
    assert parse_damping(((3.0, 0.02), (9.0, 0.02))).pairs == ((3.0, 0.02), (9.0, 0.02))
    for bad, message in (("0.02", r"expected a ratio or two \(frequency \[Hz\], ratio\) pairs, got '0\.02'"),
                         ("modal:1.5", r"must lie in \[0, 1\)"), ("rayleigh:x", "expected a damping ratio"),
                         ("en1991-2:wood", "bridge type 'wood'"), ("en1991-2:steel+more", "only 'additional'"),
                         (None, "expected a ratio or two")):
        with pytest.raises(InputError, match=message):
            parse_damping(bad)
