"""Section forces and reactions at crawl speed against beam theory's static influence lines.

References: the closed forms of elementary beam statics (e.g. Timoshenko & Young, *Theory of
Structures*, 2nd ed., 1965: simply supported beam under a point load; the three-moment equation of
Clapeyron for the two-span continuous beam; uniform torsion of a bar fixed against twist at both
ends, the torque shared in proportion to the torsional stiffnesses GJ/a and GJ/(L−a)).

The beam elements are Hermite (Euler–Bernoulli) elements, whose nodal displacements and end forces
are exact for point loads, so the only error is round-off: tolerance 1e-9 relative.
"""

import numpy as np
import pytest

import trainbridge as tb
from trainbridge import load_effects as le
from trainbridge.errors import InputError

SECTION = tb.Section(E=3.5e10, A=5.0, Iy=2.0, Iz=10.0, J=4.0, rho=2500.0, nu=0.2, polar_inertia=5e4)
P = 1.0e5  # N, one axle
REL = 1e-9  # exact elements: round-off only


def _static(bridge, sections, position, wheel):
    nodes = le.needed_nodes(bridge, sections)
    position = np.atleast_2d(np.asarray(position, dtype=float)).reshape(-1, 1)
    forces = np.asarray([wheel], dtype=float)
    u = bridge.run_static_loads(position, forces, record_nodes=nodes)
    return le.compute(bridge, sections, nodes=nodes, displacement=u, position=position, forces=forces)


def _column(sections, label):
    return [s["label"] for s in sections].index(label)


def test_simply_supported_point_load():
    """M = P a b / L at the load, V = ±P/2 either side of a midspan load, reactions P b/L and P a/L."""
    L = 20.0
    bridge = tb.Bridge.girder([L], elements_per_span=20, section=SECTION)
    sections = le.resolve_sections(bridge, ["midspans", "reactions", 5.0])
    mid, r1, r2, quarter = (_column(sections, k) for k in
                            ("span 1 midspan", "support 1 reaction", "support 2 reaction", "x = 5 m"))
    values = _static(bridge, sections, [10.0, 10.0 + 1e-6, 10.0 - 1e-6, 5.0], [P / 2, P / 2, 0, 0])
    M, V = values[:, :, 0], values[:, :, 1]
    assert M[0, mid] == pytest.approx(P * L / 4, rel=REL)
    # the cut at a node: a wheel exactly there counts on the far side, so V is the value just before it
    assert V[0, mid] == pytest.approx(P / 2, rel=REL)
    assert V[1, mid] == pytest.approx(P / 2, rel=1e-6)  # wheel 1 µm beyond: still before the load
    assert V[2, mid] == pytest.approx(-P / 2, rel=1e-6)  # wheel 1 µm before: the cut lies beyond it
    for row in range(3):
        assert values[row, r1, 1] == pytest.approx(P / 2, rel=1e-6)
        assert values[row, r2, 1] == pytest.approx(P / 2, rel=1e-6)
    # load at a = 5 m: M(5) = P a b / L, M(10) = R2 * 10, reactions 3P/4 and P/4
    a, b = 5.0, 15.0
    assert M[3, quarter] == pytest.approx(P * a * b / L, rel=REL)
    assert M[3, mid] == pytest.approx(P * a / L * 10.0, rel=REL)
    assert values[3, r1, 1] == pytest.approx(P * b / L, rel=REL)
    assert values[3, r2, 1] == pytest.approx(P * a / L, rel=REL)
    assert np.all(np.abs(values[:, :, 2]) < 1e-9 * P)  # a centred track twists nothing


def test_two_span_continuous_three_moment_equation():
    """Two equal spans L, load P at the middle of span 1: by the three-moment equation
    M_B = −3PL/32 (hogging), R_A = 13P/32, R_B = 11P/16, R_C = −3P/32."""
    L = 15.0
    bridge = tb.Bridge.girder([L, L], elements_per_span=16, section=SECTION, continuous=True)
    sections = le.resolve_sections(bridge, ["supports", "reactions", "midspans"])
    labels = [s["label"] for s in sections]
    assert labels == ["support 2", "support 1 reaction", "support 2 reaction", "support 3 reaction",
                      "span 1 midspan", "span 2 midspan"]
    values = _static(bridge, sections, [L / 2], [P / 2, P / 2, 0, 0])[0]
    assert values[0, 0] == pytest.approx(-3 * P * L / 32, rel=REL)
    assert values[1, 1] == pytest.approx(13 * P / 32, rel=REL)
    assert values[2, 1] == pytest.approx(22 * P / 32, rel=REL)
    assert values[3, 1] == pytest.approx(-3 * P / 32, rel=REL)
    # midspan of span 1 under the load: R_A L/2
    assert values[4, 0] == pytest.approx(13 * P / 32 * L / 2, rel=REL)
    # midspan of span 2: M_B / 2
    assert values[5, 0] == pytest.approx(-3 * P * L / 64, rel=REL)


def test_eccentric_load_torsion_split_by_torsional_stiffness():
    """A wheelset on a track at e = 1.2 m (left) puts the torque −P e about +X onto the girder axis
    (docs/conventions.md); with both ends held against twist the part between the load and each
    support carries the share of its stiffness GJ/a : GJ/(L−a), i.e. (L−a)/L on the left part."""
    L, e, a = 20.0, 1.2, 5.0
    bridge = tb.Bridge.girder([L], elements_per_span=20, section=SECTION, track_eccentricity=e)
    sections = le.resolve_sections(bridge, [2.0, 12.0])
    T = _static(bridge, sections, [a], [P / 2, P / 2, 0, 0])[0, :, 2]
    # the torsional moment is that on the far (+x) side of the cut: +P e (L−a)/L left of the load
    assert T[0] == pytest.approx(P * e * (L - a) / L, rel=REL)
    assert T[1] == pytest.approx(-P * e * a / L, rel=REL)
    sections = le.resolve_sections(bridge, ["reactions"])
    R = _static(bridge, sections, [a], [P / 2, P / 2, 0, 0])[0]
    # the fork supports' reaction torques sum to +P e, shared as (L−a)/L and a/L
    assert R[0, 2] == pytest.approx(P * e * (L - a) / L, rel=REL)
    assert R[1, 2] == pytest.approx(P * e * a / L, rel=REL)


def test_bad_sections_are_input_errors():
    bridge = tb.Bridge.girder([20.0], elements_per_span=4, section=SECTION)
    for bad, words in ((["middle"], "unknown preset"), ([25.0], "outside track line 1"),
                       ([{"x": "a"}], "x must be"), ([{"y": 1}], "unknown keys"), ([True], "expected an abscissa"),
                       ([{"x": 1.0, "track_line": 3}], "track_line must be")):
        with pytest.raises(InputError, match=words):
            le.resolve_sections(bridge, bad)


def test_torsion_shared_by_the_torsional_stiffness_of_two_parts():
    """A girder of two parts with torsion constants J1 (0..a) and J2 (a..L), held against twist at
    both ends, a wheelset at a on a track at e: the parts are torsion springs G J1/a and G J2/(L−a)
    in parallel, so the left one carries P e · k1/(k1 + k2)."""
    from dataclasses import replace

    L, a, e, n = 20.0, 8.0, 1.0, 20
    soft = replace(SECTION, J=1.0)
    bridge = tb.Bridge("two parts")
    nodes = bridge.add_nodes(np.column_stack([np.linspace(0, L, n + 1), np.zeros(n + 1), np.zeros(n + 1)]))
    k_a = int(round(a / L * n))
    bridge.add_beams(np.column_stack([nodes[:k_a], nodes[1:k_a + 1]]), SECTION)  # J = 4
    bridge.add_beams(np.column_stack([nodes[k_a:-1], nodes[k_a + 1:]]), soft)
    bridge.fix(int(nodes[0]), ["ux", "uy", "uz", "rx"])
    bridge.fix(int(nodes[-1]), ["uy", "uz", "rx"])
    bridge.add_track_line(nodes.tolist(), eccentricity=e)
    k1, k2 = SECTION.J / a, soft.J / (L - a)  # G cancels
    sections = le.resolve_sections(bridge, [4.0, 14.0])
    T = _static(bridge, sections, [a], [P / 2, P / 2, 0, 0])[0, :, 2]
    assert T[0] == pytest.approx(P * e * k1 / (k1 + k2), rel=REL)
    assert T[1] == pytest.approx(-P * e * k2 / (k1 + k2), rel=REL)
