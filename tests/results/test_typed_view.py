"""Result and VehicleHistory as typed views made from the result schema (trainbridge._result_schema).

What is checked is the contract of the view, not numbers: every field of the schema is a
property of the class, returns the very array it was given (no copy), is required by the
constructor exactly when the schema makes it neither optional nor a list, and survives
``dataclasses.replace`` and ``Result(**vars(result))`` as on a plain dataclass.
"""

import dataclasses
import inspect

import numpy as np

from trainbridge._result_schema import FIELDS, VEHICLE_FIELDS
from trainbridge.results import Result, VehicleHistory


def _attributes(schema):
    return {spec.attribute or name: spec for name, spec in schema.items()}


def test_every_schema_field_is_a_property_and_the_constructor_follows_the_schema():
    for cls, schema, own_required in ((Result, FIELDS, []), (VehicleHistory, VEHICLE_FIELDS, ["name", "dof_labels"])):
        attributes = _attributes(schema)
        for attribute in attributes:
            assert isinstance(cls.__dict__[attribute], property), (cls.__name__, attribute)
        assert set(attributes) <= {f.name for f in dataclasses.fields(cls)}
        required = [p.name for p in inspect.signature(cls).parameters.values() if p.default is inspect.Parameter.empty]
        assert sorted(required) == sorted(own_required + [a for a, spec in attributes.items()
                                                          if not spec.optional and not spec.listed])


def test_the_view_returns_what_it_holds_without_a_copy(run):
    again = Result(**vars(run))
    for attribute in _attributes(FIELDS):
        assert getattr(again, attribute) is getattr(run, attribute), attribute
    moved = dataclasses.replace(run, speed=1.0)
    assert moved.speed == 1.0 and run.speed != 1.0 and moved.forces is run.forces
    vehicle = run.vehicles[0]
    assert dataclasses.replace(vehicle).u is vehicle.u
    assert Result(time=run.time, speed=1.0, dt=run.dt, wheelset_position=run.wheelset_position,
                  wheelset_vehicle=run.wheelset_vehicle, static_forces=run.static_forces, forces=None,
                  deck_motion=None, rail_excitation=None).record_nodes == []


def test_reference_holds_the_static_loads_and_reads_back(tmp_path):
    static = np.array([[5.0e4, 5.0e4, 0.0, 0.0], [6.0e4, 6.0e4, 0.0, 0.0]])
    ref = Result.reference(speed=50.0, dt=0.01, steps=2, static_forces=static, wheelset_vehicle=[0, 0],
                           record_nodes=[3], vehicles=[VehicleHistory("car", [])], metadata={"method": "modal"})
    assert np.array_equal(ref.time, [0.0, 0.01]) and ref.wheelset_position.shape == (2, 2)
    assert np.array_equal(ref.dynamic_forces, np.zeros((2, 2, 4))) and not np.any(ref.deck_motion)
    back = Result.load(ref.save(tmp_path / "reference.nc"))
    assert np.array_equal(back.forces, ref.forces) and back.record_nodes == [3] and back.metadata["method"] == "modal"
    assert [v.name for v in back.vehicles] == ["car"]
