"""EN 1991-2:2003 dynamic factors against values worked out by hand from the standard's formulas.

Φ2, Φ3: 6.4.5.2(3) eq. 6.4 / 6.5; φ'': Annex C eq. C.4 with α of C(3); Lφ of a continuous beam:
6.4.5.3(2). The hand values carry 6 significant digits (the arithmetic is written next to each),
hence the tolerance 1e-5 relative.
"""

import math

import numpy as np
import pytest

from trainbridge import dynamic_factors as df
from trainbridge.errors import InputError
from trainbridge.load_effects import LoadEffects

HAND = 1e-5  # 6-digit hand arithmetic


def test_phi2_phi3_at_two_lengths_and_their_bounds():
    # L = 10 m: sqrt(10) - 0.2 = 2.96228; 1.44 / 2.96228 + 0.82 = 1.30611; 2.16 / 2.96228 + 0.73 = 1.45917
    assert df.phi_2(10.0) == pytest.approx(1.30611, rel=HAND)
    assert df.phi_3(10.0) == pytest.approx(1.45917, rel=HAND)
    # L = 40 m: sqrt(40) - 0.2 = 6.12456; 1.44 / 6.12456 + 0.82 = 1.05512; 2.16 / 6.12456 + 0.73 = 1.08268
    assert df.phi_2(40.0) == pytest.approx(1.05512, rel=HAND)
    assert df.phi_3(40.0) == pytest.approx(1.08268, rel=HAND)
    # L = 3 m: 1.75992 and 2.13988, above the upper bounds 1.67 and 2.0
    assert df.phi_2(3.0) == 1.67 and df.phi_3(3.0) == 2.0
    # L = 200 m: 0.92328 and 0.88493, below the lower bound 1.0
    assert df.phi_2(200.0) == 1.0 and df.phi_3(200.0) == 1.0
    with pytest.raises(InputError, match="determinant length"):
        df.phi_2(0.0)


def test_phi_second_at_two_lengths():
    # L = 10 m, n0 = 10 Hz, v = 50 m/s (alpha = 1): 56 e^-1 = 20.6012; 50 (100/80 - 1) e^-0.25 = 9.73501;
    # (20.6012 + 9.73501) / 100 = 0.303362
    assert df.phi_second(10.0, 10.0, 50.0) == pytest.approx(0.303362, rel=HAND)
    # L = 20 m, n0 = 5 Hz, v = 11 m/s (alpha = 0.5): 56 e^-4 = 1.02567; 50 (100/80 - 1) e^-1 = 4.59849;
    # 0.5 (1.02567 + 4.59849) / 100 = 0.0281208
    assert df.phi_second(20.0, 5.0, 11.0) == pytest.approx(0.0281208, rel=HAND)
    # L = 20 m, n0 = 2 Hz: 1.02567 + 50 (40/80 - 1) e^-1 = -8.17130 < 0: φ'' = 0
    assert df.phi_second(20.0, 2.0, 50.0) == 0.0


def test_determinant_length_of_continuous_beams():
    assert df.determinant_length([24.0]) == 24.0
    # three spans 20, 25, 20: k = 1.3, L_m = 21.6667: 28.1667 >= 25
    assert df.determinant_length([20.0, 25.0, 20.0], continuous=True) == pytest.approx(28.1667, rel=HAND)
    # two spans 10, 30: 1.2 x 20 = 24 < 30: the longest span
    assert df.determinant_length([10.0, 30.0], continuous=True) == 30.0
    # six spans: k = 1.5
    assert df.determinant_length([10.0] * 6, continuous=True) == pytest.approx(15.0)


def test_enhancement_rows_compare_with_phi_and_say_which_governs():
    """A 10 m span, n0 = 10 Hz, 50 m/s: φ'' = 0.303362 (above). A midspan moment 1.2 x its static
    value gives 1 + 0.2 + 0.151681 = 1.35168 > Φ2 = 1.30611 (the dynamic analysis governs) but
    < Φ3 = 1.45917; its shear 1.05 x static gives 1.20168 < Φ2."""
    static = np.zeros((3, 1, 3))
    static[1, 0] = [1.0e6, 2.0e5, 0.0]
    dynamic = static * np.array([1.2, 1.05, 1.0])
    effects = LoadEffects(sections=[{"label": "span 1 midspan", "x": 5.0, "node": 5, "element": 5, "kind": "section",
                                     "track_line": 0}], values=dynamic, static_values=static)
    rows = df.enhancement_rows(effects, speed=50.0, spans=[(0.0, 10.0)], span_frequencies=[10.0])
    assert [r["component"] for r in rows] == ["bending_moment", "shear_force"]  # no static torsion: no row
    moment, shear = rows
    assert moment["phi_dyn"] == pytest.approx(0.2) and moment["length"] == 10.0
    assert moment["factor"] == pytest.approx(1.35168, rel=HAND)
    assert moment["Phi"] == pytest.approx(1.30611, rel=HAND) and moment["governs"] == "dynamic analysis"
    assert shear["factor"] == pytest.approx(1.20168, rel=HAND) and shear["governs"] == "Phi2"
    standard = df.enhancement_rows(effects, speed=50.0, spans=[(0.0, 10.0)], span_frequencies=[10.0],
                                   maintenance="standard")
    assert standard[0]["Phi"] == pytest.approx(1.45917, rel=HAND) and standard[0]["governs"] == "Phi3"
    assert math.isnan(effects.dynamic_enhancement()[0, 2])
