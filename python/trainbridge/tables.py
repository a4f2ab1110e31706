"""Tables people read: histories, peaks, checks and envelopes as :class:`pandas.DataFrame`.

The builders here are what :meth:`Result.history_frame`, :meth:`CheckReport.to_dataframe`,
``trainbridge export`` and the report use; each gives its numbers in SI with the unit in the
column name (histories: ``"node 8 uz displacement [m]"``) or in a ``unit`` column (peaks, checks),
units spelled as in the results files (``m s^-2``; :mod:`trainbridge._cf`). Everything a person
reads counts from 1 (wheelset 1, vehicle 1, floor point 1); record nodes keep their node ids.

- :func:`history_columns` / :func:`history_frame`: the histories of a :class:`~trainbridge.Result`,
  ``layout="wide"`` one row per time step (index ``time [s]``, one column per channel) or
  ``layout="long"`` one row per time step and channel (columns ``time [s]``, ``group``,
  ``quantity``, ``item``, ``component``, ``unit``, ``value``). A train of moving forces has no
  vehicle DOFs: its frame has one row per time step all the same (where
  ``Result.to_dataset().to_dataframe()`` forms the product of every dimension, and none for an
  empty one).
- :func:`peaks_frame`: every index of a result, its peak, unit, where and when.
- :func:`checks_frame`: the rows of a :class:`~trainbridge.indices.CheckReport`, the checks not
  applicable and those not evaluated, each with its verdict.
- :func:`envelope_frame`: the envelope over speeds of a sweep (``envelope.nc``), one row per speed;
  :func:`sweep_peaks_frame`: every case's peaks of ``sweep.nc``, one row per case and index.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from trainbridge._cf import cf_unit
from trainbridge.errors import InputError

#: History groups of :func:`history_columns`, in column order: those of the results files
#: (:data:`trainbridge.results.HISTORY_GROUPS` but the iteration, which is per pass, not per step),
#: the wheelset positions and the load effects when the result has them.
FRAME_GROUPS = ("positions", "deck", "wheel_forces", "contact", "vehicles", "load_effects")
LAYOUTS = ("wide", "long")

_NODE_QUANTITIES = (("node_displacement", 0, "displacement"), ("node_acceleration", 2, "acceleration"),
                    ("static_node_displacement", 0, "quasi-static displacement"))


def _unit(base: str, order: int) -> str:
    return base if order == 0 else f"{base} s^-{order}"


def _load_effect_unit(component: str) -> str:
    return "N m" if "moment" in component else "N"


def history_columns(result, groups=None) -> list[tuple[dict[str, Any], np.ndarray]]:
    """``[(label, values (n_samples,)), ...]`` of every history of ``result`` in ``groups``
    (:data:`FRAME_GROUPS`; None: every group the result holds). ``label``: ``group``,
    ``quantity``, ``item`` (``node 8``, ``wheelset 1``, ``vehicle 2``, a section's label),
    ``component`` and ``unit``. Values are views of the result's arrays, not copies."""
    wanted = _frame_groups(groups)
    columns: list[tuple[dict[str, Any], np.ndarray]] = []

    def add(group, quantity, item, component, unit, values):
        columns.append(({"group": group, "quantity": quantity, "item": item, "component": component,
                         "unit": unit}, values))

    from trainbridge.results import DECK_CHANNELS, FLOOR_DIRECTIONS, FORCE_CHANNELS, NODE_COMPONENTS

    if "positions" in wanted and result.wheelset_position is not None:
        for w in range(result.wheelset_position.shape[1]):
            add("positions", "position", f"wheelset {w + 1}", "x", "m", result.wheelset_position[:, w])
    if "deck" in wanted and "deck" not in result.omitted_histories:
        for name, order, quantity in _NODE_QUANTITIES:
            array = getattr(result, name)
            if array is None:
                continue
            for k, node in enumerate(result.record_nodes):
                for c, component in enumerate(NODE_COMPONENTS):
                    add("deck", quantity, f"node {node}", component, _unit("m" if c < 3 else "rad", order),
                        array[:, k, c])
    if "wheel_forces" in wanted and result.forces is not None:
        for w in range(result.forces.shape[1]):
            for c, channel in enumerate(FORCE_CHANNELS):
                add("wheel_forces", "wheel-rail force", f"wheelset {w + 1}", channel, "N", result.forces[:, w, c])
    if "contact" in wanted:
        for name, quantity in (("deck_motion", "deck motion"), ("rail_excitation", "rail excitation")):
            array = getattr(result, name)
            if array is None:
                continue
            for w in range(array.shape[1]):
                for c, channel in enumerate(DECK_CHANNELS):
                    order = 2 if channel.endswith("_ddot") else 1 if channel.endswith("_dot") else 0
                    add("contact", quantity, f"wheelset {w + 1}", channel,
                        _unit("rad" if channel.startswith("roll") else "m", order), array[:, w, c])
    if "vehicles" in wanted:
        for k, vh in enumerate(result.vehicles):
            base = ["rad" if label.rsplit(".", 1)[-1] in ("U", "V", "W") else "m" for label in vh.dof_labels]
            for key, order, quantity in (("u", 0, "displacement"), ("v", 1, "velocity"), ("a", 2, "acceleration")):
                array = getattr(vh, key)
                if array is None:
                    continue
                for d, label in enumerate(vh.dof_labels):
                    add("vehicles", f"DOF {quantity}", f"vehicle {k + 1}", label, _unit(base[d], order), array[:, d])
            if vh.floor_accelerations is not None:
                for p in range(vh.floor_accelerations.shape[1]):
                    for c, direction in enumerate(FLOOR_DIRECTIONS):
                        add("vehicles", f"floor point {p + 1} acceleration", f"vehicle {k + 1}", direction,
                            "m s^-2", vh.floor_accelerations[:, p, c])
    effects = getattr(result, "load_effects", None)
    if "load_effects" in wanted and effects is not None:
        for prefix, values in (("", effects.values), ("quasi-static ", getattr(effects, "static_values", None))):
            if values is None:
                continue
            values = np.asarray(values)
            for s, section in enumerate(effects.sections):
                for c, component in enumerate(effects.components):
                    unit = (getattr(effects, "units", None) or {}).get(component) or _load_effect_unit(str(component))
                    add("load_effects", prefix + str(component).replace("_", " "),
                        str(section.get("label", f"section {s + 1}")), "", cf_unit(unit), values[:, s, c])
    return columns


def column_name(label: dict[str, Any]) -> str:
    """The wide frame's column name of a history: ``"<item> <component> <quantity> [<unit>]"`` (a
    load effect has no component: ``"span 1 midspan bending moment [N m]"``)."""
    return " ".join(str(part) for part in (label["item"], label["component"], label["quantity"]) if part) + \
        f" [{label['unit']}]"


def history_frame(result, groups=None, *, layout: str = "wide", every: int = 1):
    """The histories of ``result`` as a :class:`pandas.DataFrame` (module docstring): ``wide``
    (default) one row per time step, index ``time [s]``, columns :func:`column_name`; ``long`` one
    row per time step and channel. ``every``: every N-th time step (1: all). ``frame.attrs``
    holds ``units`` (column -> unit) of the wide frame."""
    import pandas as pd

    if layout not in LAYOUTS:
        raise InputError(f"history frame: layout {layout!r}; expected one of {', '.join(LAYOUTS)}")
    every = checked_stride(every)
    columns = history_columns(result, groups)
    time = np.asarray(result.time)[::every]
    if layout == "wide":
        names = [column_name(label) for label, _ in columns]
        data = np.column_stack([values[::every] for _, values in columns]) if columns else np.zeros((time.size, 0))
        frame = pd.DataFrame(data, index=pd.Index(time, name="time [s]"), columns=names)
        frame.attrs["units"] = {name: label["unit"] for name, (label, _) in zip(names, columns)}
        return frame
    n_time = time.size
    parts = {"time [s]": np.tile(time, len(columns))}
    for key in ("group", "quantity", "item", "component", "unit"):
        parts[key] = np.repeat(np.array([label[key] for label, _ in columns], dtype=object), n_time)
    parts["value"] = (np.concatenate([values[::every] for _, values in columns]) if columns
                      else np.zeros(0))
    return pd.DataFrame(parts)


def peaks_frame(result):
    """Every index of ``result`` (:data:`trainbridge.indices.INDICES`): ``index``, ``quantity``,
    ``value`` (NaN where not applicable or not computable), ``unit``, ``x [m]`` and ``time [s]``
    where and when it occurs, and the ``standard`` (EN) it refers to."""
    import pandas as pd

    from trainbridge.indices.registry import BY_NAME
    from trainbridge.indices.sweep import peak_places

    rows = []
    for name, (value, x, t) in peak_places(result).items():
        idx = BY_NAME[name]
        rows.append({"index": name, "quantity": idx.quantity, "value": value, "unit": cf_unit(idx.unit),
                     "x [m]": x, "time [s]": t, "standard": idx.standard("EN")})
    return pd.DataFrame(rows, columns=["index", "quantity", "value", "unit", "x [m]", "time [s]", "standard"])


def checks_frame(report):
    """The check table of a :class:`~trainbridge.indices.CheckReport`: one row per check
    (``check``, ``quantity``, ``value``, ``limit``, ``unit``, ``utilisation``, ``result`` PASS /
    FAIL, ``where``, ``standard``), then the checks not applicable (``result`` N/A) and those not
    evaluated (``result`` NOT EVALUATED, the reason in ``where``). Values in SI. ``frame.attrs``:
    ``code`` and ``verdict``."""
    import pandas as pd

    from trainbridge.indices.registry import BY_NAME

    rows = [{"check": r.name, "quantity": r.quantity, "value": r.value, "limit": r.limit, "unit": cf_unit(r.unit),
             "utilisation": r.utilisation, "result": r.result, "where": r.where,
             "standard": r.standard} for r in report.rows]
    for status, table in (("N/A", report.not_applicable), ("NOT EVALUATED", report.skipped)):
        for name, reason in table.items():
            idx = BY_NAME.get(name)
            rows.append({"check": name, "quantity": idx.quantity if idx else "", "value": math.nan,
                         "limit": math.nan, "unit": cf_unit(idx.unit) if idx else "", "utilisation": math.nan,
                         "result": status, "where": reason, "standard": idx.standard(report.code) if idx else ""})
    frame = pd.DataFrame(rows, columns=["check", "quantity", "value", "limit", "unit", "utilisation", "result",
                                        "where", "standard"])
    frame.attrs.update(code=report.code, verdict=report.verdict)
    return frame


def envelope_frame(envelope):
    """The envelope of a sweep (an :class:`xarray.Dataset` of ``envelope.nc``) one row per speed:
    ``speed [km/h]``, ``speed [m s^-1]``, then per index its maximum over trains and samples
    ``<index> [<unit>]`` and, where the envelope has them, ``<index> governing train``."""
    import pandas as pd

    speed = np.asarray(envelope["speed"].values, dtype=float)
    data: dict[str, Any] = {"speed [km/h]": speed * 3.6, "speed [m s^-1]": speed}
    for name, var in envelope.data_vars.items():
        if var.dims != ("speed",):
            continue
        values = np.asarray(var.values)
        if values.dtype.kind in "fiu":
            unit = cf_unit(var.attrs.get("unit", var.attrs.get("units", "1")))
            data[f"{name} [{unit}]"] = values
        elif str(name).endswith("_governing_train"):
            data[str(name).replace("_governing_train", " governing train")] = values.astype(str)
    return pd.DataFrame(data)


def sweep_peaks_frame(dataset):
    """Every case's peaks of a sweep dataset (``sweep.nc``): one row per (train, speed, sample,
    index) with ``value``, ``unit``, ``x [m]`` and ``time [s]`` where they are stored."""
    import pandas as pd

    trains = [str(t) for t in np.asarray(dataset["train"].values)]
    speeds = np.asarray(dataset["speed"].values, dtype=float)
    samples = np.asarray(dataset["sample"].values)
    rows = []
    for name, var in dataset.data_vars.items():
        if var.dims != ("train", "speed", "sample") or str(name).endswith(("_x", "_time", "_limit")) or \
                np.asarray(var.values).dtype.kind != "f":
            continue
        values = np.asarray(var.values, dtype=float)
        x = np.asarray(dataset[f"{name}_x"].values, dtype=float) if f"{name}_x" in dataset else None
        t = np.asarray(dataset[f"{name}_time"].values, dtype=float) if f"{name}_time" in dataset else None
        unit = cf_unit(var.attrs.get("unit", var.attrs.get("units", "1")))
        for i, j, k in np.ndindex(values.shape):
            rows.append({"train": trains[i], "speed [km/h]": speeds[j] * 3.6, "sample": int(samples[k]) + 1,
                         "index": str(name), "value": values[i, j, k], "unit": unit,
                         "x [m]": math.nan if x is None else x[i, j, k],
                         "time [s]": math.nan if t is None else t[i, j, k]})
    return pd.DataFrame(rows, columns=["train", "speed [km/h]", "sample", "index", "value", "unit", "x [m]",
                                       "time [s]"])


def _frame_groups(groups) -> tuple[str, ...]:
    if groups is None:
        return FRAME_GROUPS
    names = [groups] if isinstance(groups, str) else list(groups)
    unknown = [g for g in names if g not in FRAME_GROUPS]
    if unknown:
        raise InputError(f"history frame: unknown group(s) {', '.join(map(repr, unknown))}; expected some of "
                         f"{', '.join(FRAME_GROUPS)}")
    return tuple(names)


def checked_stride(every) -> int:
    if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
        raise InputError(f"every: expected a whole number of time steps >= 1, got {every!r}")
    return int(every)


__all__ = ["FRAME_GROUPS", "LAYOUTS", "checks_frame", "column_name", "envelope_frame", "history_columns",
           "history_frame", "peaks_frame", "sweep_peaks_frame"]
