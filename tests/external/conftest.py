"""The external-bridge tests need OpenSeesPy; their helpers live in opensees_helpers.py."""

import sys
from pathlib import Path

import pytest

import openseespy.opensees  # noqa: E402,F401 - the real program (the test extra installs it)
sys.path.insert(0, str(Path(__file__).parent))

from opensees_helpers import girder_model as _girder_model  # noqa: E402


@pytest.fixture(scope="session")
def girder_model():
    """The example's model module (trainbridge.samples.opensees_box_girder, run by
    examples/external/box_girder_model.py)."""
    return _girder_model()
