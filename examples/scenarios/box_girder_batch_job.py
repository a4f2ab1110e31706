"""The batch job of box_girder_batch.toml: examples/external/opensees_batch_job.py (one bridge pass
of the OpenSeesPy box girder in its own process, exchanging the files of docs/external-bridges.md,
"Batch programs"), with the model's ``torsional_inertia="companion"`` as box_girder_opensees_model.py
(the twin of trainbridge.Bridge.girder). Arguments as opensees_batch_job.py's.
"""

from __future__ import annotations

import functools
import importlib.util
import sys
from pathlib import Path

_JOB = Path(__file__).resolve().parents[1] / "external" / "opensees_batch_job.py"

if __name__ == "__main__":
    spec = importlib.util.spec_from_file_location("opensees_batch_job", _JOB)
    job = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(job)
    model = job.box_girder_model
    model.build = functools.partial(model.build, torsional_inertia="companion")
    job.main(sys.argv[1:])
