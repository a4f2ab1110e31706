"""Shared cases for the meeting-train tests: a symmetric double-track deck."""

import warnings

import numpy as np
import pytest

import trainbridge as tb

SPAN = 24.0
ELEMENTS = 12  # an even count: a node at midspan
ECCENTRICITY = 2.3  # m, track centres at +-e (double track, 4.6 m apart)
HEIGHT = 1.5  # m, rail heads above the girder axis


def double_track_deck(eccentricity_2: float = -ECCENTRICITY) -> tb.Bridge:
    """A simply supported 24 m box girder with fork supports, two track lines over the same nodes at
    +e (line 0) and ``eccentricity_2`` (line 1, default -e: symmetric about the girder axis)."""
    section = tb.Section(E=3.4e10, nu=0.2, A=8.0, Iy=6.0, Iz=40.0, J=8.0, rho=2500.0, polar_inertia=2500.0 * 46.0,
                         name="box")
    bridge = tb.Bridge.girder([SPAN], ELEMENTS, section, track_eccentricity=ECCENTRICITY, track_height=HEIGHT,
                              name="double track")
    bridge.set_rayleigh_damping(ratio=0.02)  # 2 % at the first two vertical modes
    bridge.add_track_line(bridge.track_lines[0].nodes, eccentricity=eccentricity_2, height=HEIGHT, half_gauge=0.75,
                          name="track 2")
    return bridge


def midspan_node(bridge: tb.Bridge) -> int:
    return int(bridge.track_lines[0].nodes[ELEMENTS // 2])


@pytest.fixture(scope="package")
def deck():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", tb.TrainbridgeWarning)
        bridge = double_track_deck()
        bridge.frequencies(4)  # factorised once for the package's tests
    return bridge


@pytest.fixture(scope="package")
def hslm():
    """HSLM-A1 (EN 1991-2 Annex E) as moving forces."""
    return tb.Train.hslm_a(1)


def relative(a, b) -> float:
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / max(np.max(np.abs(b)), 1e-300))
