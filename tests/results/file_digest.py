"""A Result as plain facts (dtype, shape and SHA-256 of every array's bytes; the metadata, the
iteration record and the names as JSON values), for comparing a Result read today with the one
the package read from the same file when the file was written (tests/results/data/README.md).

Independent of the results-file code under test: only numpy, hashlib and the Result's public
attributes."""

import hashlib
import json

import numpy as np

ARRAYS = ("time", "wheelset_position", "wheelset_vehicle", "static_forces", "forces", "deck_motion",
          "rail_excitation", "node_displacement", "node_acceleration", "static_node_displacement",
          "mesh_nodes", "mesh_elements")
VEHICLE_ARRAYS = ("u", "v", "a", "floor_points", "floor_accelerations")


def array_facts(value):
    """None, or dtype, shape and the SHA-256 of the C-ordered bytes (NaN payloads and -0.0 count)."""
    if value is None:
        return None
    value = np.ascontiguousarray(value)
    return {"dtype": value.dtype.str, "shape": list(value.shape), "sha256": hashlib.sha256(value.tobytes()).hexdigest()}


def result_facts(result) -> dict:
    """Everything a reader of a Result sees, as JSON-comparable values."""
    facts = {name: array_facts(getattr(result, name)) for name in ARRAYS}
    facts["speed"], facts["dt"] = float(result.speed).hex(), float(result.dt).hex()
    facts["record_nodes"] = [int(n) for n in result.record_nodes]
    facts["speeds"] = array_facts(result.speeds)
    facts["vehicles"] = [{"name": vh.name, "dof_labels": list(vh.dof_labels),
                          **{key: array_facts(getattr(vh, key)) for key in VEHICLE_ARRAYS}} for vh in result.vehicles]
    facts["iteration"] = None if result.iteration is None else json.loads(json.dumps(result.iteration.as_dict()))
    facts["metadata"] = json.loads(json.dumps(result.metadata))
    facts["omitted_histories"] = list(result.omitted_histories)
    facts["history_precision"] = result.history_precision
    effects = result.load_effects
    facts["load_effects"] = None if effects is None else {
        "components": list(effects.components), "sections": json.loads(json.dumps(effects.sections)),
        "values": array_facts(effects.values), "static_values": array_facts(effects.static_values)}
    return facts
