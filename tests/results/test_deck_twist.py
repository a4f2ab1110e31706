"""The deck twist of trainbridge.indices.deck.deck_twist (EN 1990 A2.4.4.2.2: t = s (θ(x + 3 m) − θ(x)))
against closed forms of roll fields the beam elements represent exactly (their torsion shape
functions are linear, so θ between nodes is the linear interpolation of the nodal rolls):

- a rigid rotation of the whole deck, θ(x, t) = θ0(t): no twist at all;
- a uniform rate of twist, θ(x, t) = θ0(t) + κ(t) x: t = s κ(t) base at every start;
- a roll with a kink at a node, θ(x, t) = A(t) |x − x_k|: t(x0) = s A(t) (|x0 + base − x_k| − |x0 − x_k|).

The nodes are unevenly spaced, recorded out of x order, with a joint (two nodes at one x, as
between simply supported spans). Tolerances: 1e-12 of the largest twist, a few round-offs of the
interpolation weights (the values are O(1) here).
"""

import numpy as np
import pytest

import trainbridge as tb
from trainbridge.indices.deck import deck_twist
from tolerances import ROUND_OFF

BASE, RAIL = 3.0, 1.435
X = np.array([0.0, 1.3, 4.0, 5.5, 8.0, 8.0, 9.1, 12.7, 16.0])  # a joint at 8 m
ORDER = np.array([3, 0, 8, 5, 1, 7, 2, 4, 6])  # the record order: not by x
T = np.linspace(0.0, 1.0, 7)


def deck_result(theta_at) -> tb.Result:
    """A Result whose record nodes lie on the deck at X (recorded in ORDER) with roll θ(x, t)."""
    x = X[ORDER]
    n, k = T.size, x.size
    disp = np.zeros((n, k, 6))
    disp[:, :, 3] = theta_at(x[None, :], T[:, None])
    return tb.Result(time=T, speed=80.0, dt=T[1] - T[0], wheelset_position=np.zeros((n, 1)),
                     wheelset_vehicle=np.zeros(1, dtype=np.int64), static_forces=np.zeros((1, 4)),
                     forces=np.zeros((n, 1, 4)), deck_motion=np.zeros((n, 1, 9)), rail_excitation=np.zeros((n, 1, 9)),
                     record_nodes=list(range(100, 100 + k)), node_displacement=disp,
                     metadata={"bridge_info": {"record_node_x": x.tolist(), "deck_nodes": list(range(k)),
                                               "rail_spacing": RAIL}})


def expected_starts():
    """Where t is extreme for a piecewise-linear θ: x or x + base at a node, both ends on the deck."""
    starts = np.unique(np.concatenate([X, X - BASE]))
    return starts[(starts >= X[0]) & (starts + BASE <= X[-1])]


def test_rigid_rotation_gives_no_twist():
    twist, starts = deck_twist(deck_result(lambda x, t: 0.01 * np.sin(3 * t) + 0 * x))
    np.testing.assert_allclose(starts, expected_starts(), rtol=0, atol=ROUND_OFF)
    assert np.max(np.abs(twist)) <= 1e-16  # equal rolls: the difference of two equal interpolations


def test_uniform_rate_of_twist():
    theta0, kappa = (lambda t: 0.002 * t), (lambda t: 1e-4 * (1 + 2 * t))
    twist, starts = deck_twist(deck_result(lambda x, t: theta0(t) + kappa(t) * x))
    expected = RAIL * kappa(T)[:, None] * BASE * np.ones(starts.size)[None, :]
    np.testing.assert_allclose(twist, expected, rtol=0, atol=ROUND_OFF * np.max(np.abs(expected)))


@pytest.mark.parametrize("kink", [5.5, 8.0, 12.7])  # an interior node, the joint, a node near the end
def test_roll_with_a_kink_at_a_node(kink):
    amplitude = lambda t: 1e-3 * np.cos(2 * t)  # noqa: E731
    twist, starts = deck_twist(deck_result(lambda x, t: amplitude(t) * np.abs(x - kink)))
    expected = RAIL * amplitude(T)[:, None] * (np.abs(starts + BASE - kink) - np.abs(starts - kink))[None, :]
    np.testing.assert_allclose(starts, expected_starts(), rtol=0, atol=ROUND_OFF)
    np.testing.assert_allclose(twist, expected, rtol=0, atol=ROUND_OFF * np.max(np.abs(expected)))
