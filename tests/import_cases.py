"""Shared cases of the imported-bridge tests (tests/bridge/test_deck_geometry.py,
tests/bridge/test_from_matrices.py): the 3 x 32 m box girder of
examples/scenarios/box_girder_ice3.toml (trainbridge.samples.box_girder_3x32) and two moving wheelsets."""

import numpy as np

from trainbridge import samples

# the sample's track line (docs/samples.md)
ECCENTRICITY, HEIGHT, HALF_GAUGE = samples.BOX_TRACK_ECCENTRICITY, samples.BOX_TRACK_HEIGHT, samples.BOX_HALF_GAUGE
LABEL_OFFSET = 1000  # the "other program" numbers its nodes from 1000


def box_girder(elements_per_span=10, damping="rayleigh:0.02"):
    return samples.box_girder_3x32(elements_per_span, damping=damping)


def moving_wheelsets(dt, speed=83.0, tail=0.2):
    """Two wheelsets with unequal rail loads and lateral forces, so every channel is excited."""
    offsets = np.array([0.0, 17.5])
    ns = int(round((96.0 + offsets[-1]) / speed / dt + tail / dt)) + 1
    t = np.arange(ns) * dt
    position = speed * t[:, None] - offsets
    forces = np.empty((ns, 2, 4))
    forces[...] = [80e3, 60e3, 6e3, 4e3]
    forces[:, :, 2] *= np.sin(2 * np.pi * 1.3 * t)[:, None]  # a lateral force that changes sign
    return position, np.full_like(position, speed), forces
