"""Helpers of the external-bridge tests: the OpenSeesPy box girder of examples/external and our own
twin of it."""

import importlib.util
from pathlib import Path

import numpy as np

EXAMPLES = Path(__file__).resolve().parents[2] / "examples" / "external"
MODEL_SCRIPT = EXAMPLES / "box_girder_model.py"
BATCH_JOB = EXAMPLES / "opensees_batch_job.py"


def _load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def girder_model():
    """The example's model module (trainbridge.samples.opensees_box_girder, which box_girder_model.py runs)."""
    from trainbridge.samples import opensees_box_girder

    return opensees_box_girder


def track_line(model, elements_per_span=16):
    from trainbridge.bridge import TrackLine

    return TrackLine(nodes=tuple(model.deck_nodes(elements_per_span)), eccentricity=model.TRACK_ECCENTRICITY,
                     height=model.TRACK_HEIGHT, half_gauge=model.HALF_GAUGE, name="track")


def opensees_bridge(model, elements_per_span=16, torsional_inertia="lumped", **kwargs):
    from trainbridge.external import OpenSeesBridge

    return OpenSeesBridge(lambda: model.build(elements_per_span, torsional_inertia=torsional_inertia),
                          [track_line(model, elements_per_span)], name="box girder", **kwargs)


def own_girder(model, elements_per_span=16):
    """The worked example's twin of the model: trainbridge.Bridge.girder with the section of
    examples/scenarios/box_girder_ice3.toml and the model's Rayleigh coefficients."""
    return _load("opensees_box_girder").own_girder(model, elements_per_span)


def first_of_kind(frequencies, kinds, kind):
    return float(np.asarray(frequencies)[[k == kind for k in kinds]][0])
