"""The one description of what a results file holds: every array of a :class:`~trainbridge.Result`
with its dimensions, kind, unit, long name, history group, whether it may be absent, and how the
labelled layout (CF: one unit a variable) stores it.

The typed attributes and the constructor of :class:`trainbridge.Result` (and of
:class:`~trainbridge.results.VehicleHistory`) are made from :data:`FIELDS` (and
:data:`VEHICLE_FIELDS`): an array is added to a result, its files and their checks by one entry
here. :meth:`trainbridge.Result.to_dataset` writes the variables from :data:`FIELDS` and
:data:`VEHICLE_FIELDS`, :meth:`~trainbridge.Result.from_dataset` reads them back from the same
tables, the loaders check what they read against them (:data:`trainbridge.results.RESULT_LAYOUT`
is derived from them), and the ``.npz`` results file holds the same variables and attributes as
the NetCDF file (``docs/export.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DECK_CHANNELS = ("z", "z_dot", "z_ddot", "roll", "roll_dot", "roll_ddot", "y", "y_dot", "y_ddot")
FORCE_CHANNELS = ("P_left", "P_right", "H_left", "H_right")
NODE_COMPONENTS = ("ux", "uy", "uz", "rx", "ry", "rz")
FLOOR_DIRECTIONS = ("lateral", "vertical")  # order of VehicleHistory.floor_accelerations[..., :]
FLOOR_COORDINATES = ("x", "y")  # order of VehicleHistory.floor_points[:, :]

#: The parts of a node history in a results file, one unit each: (name, columns of NODE_COMPONENTS, base unit).
NODE_PARTS = (("translation", slice(0, 3), "m"), ("rotation", slice(3, 6), "rad"))


@dataclass(frozen=True)
class Field:
    """One array of a Result (or of one of its vehicles) as a results file stores it.

    ``dims``: the dimensions of the Result's own array (``dof`` and ``floor_point`` per vehicle:
    ``vehicle_<k>_dof``); ``kind``: ``"f"`` numbers, ``"i"`` integer values; ``base``: the unit of
    the quantity (None: a count or an index, no unit) and ``order`` the time derivative stored;
    ``group``: the history group (:data:`trainbridge.results.HISTORY_GROUPS`) that holds it, None
    when always kept; ``optional``: a Result may lack it (None); ``split``: stored in parts of one
    unit each (``"deck_channel"``: one variable a channel; ``"node_part"``: translations and
    rotations; ``"dof_part"``: a vehicle's translational and rotational DOFs); ``stored``: the
    variable's name when not the field's own; ``attribute``: the Result's attribute."""

    dims: tuple[str, ...]
    kind: str
    long_name: str
    base: str | None = None
    order: int = 0
    group: str | None = None
    optional: bool = False
    split: str | None = None
    stored: str | None = None
    attribute: str | None = None
    listed: bool = False

    def units(self, base: str | None = None) -> str:
        """The CF units of the stored quantity (of ``base`` instead of the field's, for a part)."""
        return time_derivative_unit(base or self.base or "1", self.order)


#: The Result's own arrays, in the order the labelled layout writes them (time, wheelset_vehicle
#: and node are coordinates of their dimensions).
FIELDS = {
    "time": Field(("time",), "f", "time", "s"),
    "speed": Field((), "f", "train speed", "m s^-1"),
    "dt": Field((), "f", "time step", "s"),
    "wheelset_position": Field(("time", "wheelset"), "f", "track abscissa of each wheelset", "m"),
    "wheelset_vehicle": Field(("wheelset",), "i", "vehicle of each wheelset (index along dimension vehicle)"),
    "static_forces": Field(("wheelset", "wheel_force"), "f", "static wheel-rail forces", "N"),
    "forces": Field(("time", "wheelset", "wheel_force"), "f",
                    "wheel-rail forces, the wheel on the rail (P + down, H + left)", "N", group="wheel_forces"),
    "longitudinal_forces": Field(("time", "wheelset"), "f",
                                 "longitudinal force of each wheelset on the rails along +s that the bridge carried",
                                 "N", group="wheel_forces", optional=True),
    "deck_motion": Field(("time", "wheelset", "deck_channel"), "f", "deck motion under each wheelset",
                         group="contact", split="deck_channel"),
    "rail_excitation": Field(("time", "wheelset", "deck_channel"), "f",
                             "rail excitation under each wheelset (deck motion + irregularity)", group="contact",
                             split="deck_channel"),
    "node": Field(("node",), "i", "bridge node id", attribute="record_nodes", listed=True),
    "node_displacement": Field(("time", "node", "component"), "f", "displacement of the record nodes", order=0,
                               group="deck", optional=True, split="node_part"),
    "node_acceleration": Field(("time", "node", "component"), "f", "acceleration of the record nodes", order=2,
                               group="deck", optional=True, split="node_part"),
    "static_node_displacement": Field(
        ("time", "node", "component"), "f",
        "displacement of the record nodes under the wheel loads applied statically", order=0, group="deck",
        optional=True, split="node_part"),
    "mesh_nodes": Field(("mesh_node", "xyz"), "f", "global {axis} of the bridge nodes (docs/conventions.md)", "m",
                        optional=True),
    "mesh_elements": Field(("mesh_element", "element_end"), "i",
                           "bridge nodes (indices along mesh_node) at the two ends of each beam element",
                           optional=True, stored="mesh_element_nodes"),
}

#: The arrays of one vehicle (:class:`~trainbridge.results.VehicleHistory`), stored as
#: ``vehicle_<k>_<stored name>``; ``{k}`` and ``{name}`` in the long names: the vehicle's index and name.
VEHICLE_FIELDS = {
    "u": Field(("time", "dof"), "f", "DOF displacement of vehicle {k} ({name}) from static equilibrium", order=0,
               group="vehicles", optional=True, split="dof_part"),
    "v": Field(("time", "dof"), "f", "DOF velocity of vehicle {k} ({name}) from static equilibrium", order=1,
               group="vehicles", optional=True, split="dof_part"),
    "a": Field(("time", "dof"), "f", "DOF acceleration of vehicle {k} ({name}) from static equilibrium", order=2,
               group="vehicles", optional=True, split="dof_part"),
    "floor_points": Field(("floor_point", "floor_coordinate"), "f",
                          "car-body floor points of vehicle {k} from its car-body CG", "m", optional=True),
    "floor_accelerations": Field(("time", "floor_point", "floor_direction"), "f",
                                 "car-body floor accelerations of vehicle {k} ({name})", "m", order=2,
                                 group="vehicles", optional=True, stored="floor_acceleration"),
}

#: Sizes of the dimensions of fixed length.
FIXED_SIZES = {"wheel_force": len(FORCE_CHANNELS), "deck_channel": len(DECK_CHANNELS),
               "component": len(NODE_COMPONENTS), "floor_direction": len(FLOOR_DIRECTIONS),
               "floor_coordinate": len(FLOOR_COORDINATES), "xyz": 3, "element_end": 2}

#: The label coordinates of the fixed dimensions: dimension -> (labels, long name).
LABELS = {
    "wheel_force": (FORCE_CHANNELS, "wheel-rail force channel (docs/conventions.md)"),
    "deck_channel": (DECK_CHANNELS, "deck-motion channel at a contact point (docs/conventions.md)"),
    "component": (NODE_COMPONENTS, "node DOF component (global axes)"),
    "translation": (NODE_COMPONENTS[:3], "node translation component (global axes)"),
    "rotation": (NODE_COMPONENTS[3:], "node rotation component (about the global axes)"),
    "floor_direction": (FLOOR_DIRECTIONS, "direction of a car-body floor acceleration"),
    "floor_coordinate": (FLOOR_COORDINATES, "floor point coordinate from the car-body CG (x forward, y left)"),
}


def time_derivative_unit(base: str, order: int) -> str:
    """The unit of the order-th time derivative of a quantity in ``base`` (m or rad)."""
    return base if order == 0 else f"{base} s^-1" if order == 1 else f"{base} s^-2"


def deck_units() -> list[str]:
    """The units of the deck channels, in the order of DECK_CHANNELS."""
    return [time_derivative_unit(base, order) for base in ("m", "rad", "m") for order in (0, 1, 2)]


def dof_parts(labels) -> dict[str, list[int]]:
    """Indices of a vehicle's translational (m) and rotational (rad: U, V, W) DOFs among ``labels``."""
    rotation = [d for d, label in enumerate(labels) if str(label).rsplit(".", 1)[-1] in ("U", "V", "W")]
    return {"translation": [d for d in range(len(labels)) if d not in set(rotation)], "rotation": rotation}


def split_variables(name: str, field: Field, value, *, long_name: str | None = None, dof_labels=None,
                    dims: tuple[str, ...] | None = None) -> dict:
    """The stored variables ``name -> (dims, values, attrs)`` of one array ``value`` of ``field``,
    in parts of one unit each when the field says so. ``dims``: the stored dimensions (the
    field's, or a vehicle's ``vehicle_<k>_dof`` ...); ``dof_labels``: a vehicle's, for ``dof_part``."""
    dims = field.dims if dims is None else dims
    long_name = long_name or field.long_name
    if field.split is None:
        return {name: (dims, value, {"units": field.units(), "long_name": long_name})}
    if field.split == "deck_channel":
        units = deck_units()
        return {f"{name}_{channel}": (dims[:-1], value[:, :, c], {"units": units[c],
                                                                  "long_name": f"{long_name}: {channel}"})
                for c, channel in enumerate(DECK_CHANNELS)}
    if field.split == "node_part":
        return {f"{name}_{part}": (dims[:-1] + (part,), value[:, :, columns],
                                   {"units": field.units(base), "long_name": f"{long_name}: {part}s"})
                for part, columns, base in NODE_PARTS}
    out = {}
    for part, columns in dof_parts(dof_labels).items():  # dof_part
        out[f"{name}_{part}"] = (dims[:-1] + (f"{dims[-1].removesuffix('_dof')}_{part}_dof",), value[:, columns],
                                 {"units": field.units("m" if part == "translation" else "rad"),
                                  "long_name": f"{long_name}: {part}s"})
    return out


def part_names(name: str, field: Field) -> list[str]:
    """The stored variables of a split field's parts (:func:`split_variables`)."""
    if field.split == "deck_channel":
        return [f"{name}_{channel}" for channel in DECK_CHANNELS]
    if field.split == "node_part":
        return [f"{name}_{part}" for part, _, _ in NODE_PARTS]
    return [f"{name}_translation", f"{name}_rotation"]


def join_parts(values: list, field: Field, dof_labels=None):
    """The array of a split field from its parts' values (the inverse of :func:`split_variables`)."""
    if field.split == "deck_channel":
        return np.stack(values, axis=-1)
    if field.split == "node_part":
        return np.concatenate(values, axis=-1)
    columns = dof_parts(dof_labels)
    out = np.empty(values[0].shape[:-1] + (len(dof_labels),), dtype=np.result_type(*values))
    for value, part in zip(values, ("translation", "rotation")):
        out[..., columns[part]] = value
    return out


__all__ = ["DECK_CHANNELS", "FIELDS", "FIXED_SIZES", "FLOOR_COORDINATES", "FLOOR_DIRECTIONS", "FORCE_CHANNELS",
           "Field", "LABELS", "NODE_COMPONENTS", "NODE_PARTS", "VEHICLE_FIELDS", "deck_units", "dof_parts",
           "join_parts", "part_names", "split_variables", "time_derivative_unit"]
