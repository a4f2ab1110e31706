"""OpenSeesPy model of the 3 x 32 m simply supported PC box girders of
examples/scenarios/box_girder_ice3.toml (the sample ``trainbridge.samples.box_girder_3x32``, docs/samples.md),
built with OpenSees' own elements by ``trainbridge.samples.opensees_box_girder.build`` (its docstring
describes the model: elasticBeamColumn with consistent mass, fork supports, 2 % Rayleigh damping at
f1 and 4 f1; node tags 100 k + j, span k = 1, 2, 3, node j = 0 ... elements_per_span).

Run it as a script (``python box_girder_model.py`` or ``runpy.run_path(..., run_name="__main__")``,
which is what ``trainbridge.external.OpenSeesBridge("box_girder_model.py")`` does) and it builds the
model, 16 elements per span, in the OpenSees domain; or call ``build`` yourself. A model script of
your own builds its model here with ``openseespy.opensees`` commands instead.
"""

from __future__ import annotations

from trainbridge.samples.opensees_box_girder import build

if __name__ == "__main__":
    build()
