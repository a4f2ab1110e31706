"""The OpenSeesPy box girder of box_girder_opensees.toml: trainbridge.samples.opensees_box_girder, the
model of examples/external/box_girder_model.py (elasticBeamColumn with consistent mass, 16 elements
per span, fork supports, 2 % Rayleigh damping at f1 and 4 f1) with its
``torsional_inertia="companion"``: the polar inertia OpenSees' beam mass lacks is carried with the
consistent pattern of trainbridge's own beam, so the model is the twin of
``trainbridge.Bridge.girder`` (the default, lumped rotary mass, lowers the first torsional frequency
by 0.23 % and changes the deck acceleration at the eccentric track by ~5 %).

OpenSeesBridge runs this file as ``__main__``; it builds the model in OpenSees' domain.
"""

from __future__ import annotations

from trainbridge.samples import opensees_box_girder

ELEMENTS_PER_SPAN = 16

if __name__ == "__main__":
    opensees_box_girder.build(ELEMENTS_PER_SPAN, torsional_inertia="companion")
