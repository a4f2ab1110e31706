"""Render the generated parts of docs/scenario.md from the code, so that the reference cannot drift.

    python docs/make_scenario_reference.py            # rewrite docs/scenario.md in place
    python docs/make_scenario_reference.py --check    # exit 1 (and print a diff) if it is stale

The key tables come from the pydantic models of :mod:`trainbridge.scenario.schema` (each field's
type, SI unit marker, default, constraints and ``description``), the limit names from
:data:`trainbridge.indices.LIMIT_NAMES` and ``THRESHOLDS``, the vehicle kinds of train files from
:data:`trainbridge.vehicle.VEHICLE_KINDS`. Each generated block sits between the comments
``<!-- BEGIN GENERATED <name> -->`` and ``<!-- END GENERATED <name> -->``; everything else in the
file is written by hand. A schema field without a description, a table of the schema without a
block, or a block name the script does not know is an error (tests/scenario/test_reference_doc.py
runs this check).
"""

from __future__ import annotations

import difflib
import re
import sys
import types
import typing
from pathlib import Path

import annotated_types as at
from pydantic import BaseModel, BeforeValidator
from pydantic.fields import FieldInfo

from trainbridge import indices, vehicle
from trainbridge.irregularity import NAMED_BANDS, SPECTRUM_NAMES
from trainbridge.scenario import schema

DOC = Path(__file__).resolve().parent / "scenario.md"
MARKER = re.compile(r"<!-- BEGIN GENERATED (?P<name>[\w.-]+) -->\n(?P<body>.*?)<!-- END GENERATED (?P=name) -->",
                    re.S)

#: How each table of the schema is named in the text.
TITLES: dict[type[BaseModel], str] = {
    schema.ScenarioSpec: "the top level",
    schema.BridgeSpec: "[bridge]",
    schema.MatricesSpec: "bridge.matrices",
    schema.ModesSpec: "bridge.modes",
    schema.OpenSeesSpec: "bridge.opensees",
    schema.BatchSpec: "bridge.batch",
    schema.DeckTrackLineSpec: "[[bridge.<kind>.track_lines]]",
    schema.FixedDofSpec: "[[bridge.matrices.fixed]]",
    schema.SectionSpec: "[bridge.section] / [sections.<name>]",
    schema.DampingSpec: "[bridge.damping] / [damping]",
    schema.TranslationalStiffness: "bearing_stiffness / pier_stiffness",
    schema.TrainSpecTable: "[train]",
    schema.TrainRunSpec: "[[trains]]",
    schema.MeetingSpec: "[meeting]",
    schema.GirderTrackSpec: "[[bridge.additional_tracks]]",
    schema.TrackSpec: "[track]",
    schema.PiecewiseProfileSpec: "[track.profile]",
    schema.DefectSpec: "[[track.defects]]",
    schema.AnalysisSpec: "[analysis]",
    schema.SpeedRange: "speed_range",
    schema.SpeedRangeKmh: "speed_range_kmh",
    schema.TimeStepRule: "[analysis.time_step]",
    schema.NewmarkSpec: "[analysis.newmark]",
    schema.ISIOptionsSpec: "[analysis.isi]",
    schema.OutputSpec: "[output]",
    schema.ChecksSpec: "[checks]",
    schema.LimitsSpec: "[checks.limits]",
    schema.ModelFileSpec: "the model file's top level",
    schema.ElementGroup: "[[elements]]",
    schema.SupportSpec: "[[supports]]",
    schema.SpringSpec: "[[springs]]",
    schema.SixStiffness: "springs' stiffness",
    schema.SixDamping: "springs' damping",
    schema.MassSpec: "[[masses]]",
    schema.TrackLineSpec: "[[track_lines]]",
}

_families = sorted({n.rsplit("_", 1)[0] for n in SPECTRUM_NAMES if "_" in n and n.rsplit("_", 1)[0] != "chinese"})
_classes = {f: [n.rsplit("_", 1)[1] for n in SPECTRUM_NAMES if n.rsplit("_", 1)[0] == f] for f in _families}

#: What the schema leaves to a before-validator or to the rules of trainbridge.scenario.rules.
OVERRIDES: dict[tuple[type[BaseModel], str], dict[str, str]] = {
    (schema.TrainSpecTable, "library"): {"type": "string or list of strings"},
    (schema.BridgeSpec, "spans"): {"type": "list of quantities, or of [s_start, s_end] pairs", "unit": "m",
                                   "range": "1–200 items; each length [0.001, 10000]; pairs increasing, in order"},
    (schema.BatchSpec, "command"): {"type": "string or list of strings"},
    (schema.FixedDofSpec, "dofs"): {"type": '`"all"`, a DOF name or a list of DOF names',
                                    "range": ", ".join(f"`{d}`" for d in schema.ALL_DOFS)},
    (schema.SupportSpec, "dofs"): {"type": '`"all"`, a DOF name or a list of DOF names',
                                   "range": ", ".join(f"`{d}`" for d in schema.ALL_DOFS)},
    (schema.TrackSpec, "spectrum"): {"range": ", ".join(f'`"{n}"`' for n in SPECTRUM_NAMES + ("none",))
                                     + "; or a family " + ", ".join(f'`"{f}"`' for f in _families)
                                     + " with `class`"},
    (schema.TrackSpec, "track_class"): {"type": "string or integer",
                                        "range": "; ".join(f"{f}: " + ", ".join(_classes[f]) for f in _families)},
    (schema.TrackSpec, "band"): {"type": "list of 2 quantities, or string", "unit": "m",
                                 "range": "λ_min < λ_max, each > 0; names: "
                                 + ", ".join(f"`{k}` ({a:g}–{b:g} m)" for k, (a, b) in NAMED_BANDS.items())},
}


# ---------------------------------------------------------------------------------- type analysis
def _flatten(annotation) -> tuple[typing.Any, list]:
    """(the bare type, the metadata of the Annotated and Field layers around it), Optional removed."""
    meta: list = []
    while True:
        origin = typing.get_origin(annotation)
        if origin is typing.Annotated:
            base, *extra = typing.get_args(annotation)
            for item in extra:
                meta.extend(item.metadata if isinstance(item, FieldInfo) else [item])
            annotation = base
        elif origin in (typing.Union, types.UnionType):
            args = [a for a in typing.get_args(annotation) if a is not type(None)]
            if len(args) != 1:
                return annotation, meta
            annotation = args[0]
        else:
            return annotation, meta


def _number(value: float) -> str:
    if isinstance(value, float) and value == 1.0 / 3.0:
        return "1/3"
    if isinstance(value, float) and value == -1.0 / 3.0:
        return "-1/3"
    text = f"{value:g}"
    return re.sub(r"e([+-])0*(\d)", lambda m: "e" + ("-" if m.group(1) == "-" else "") + m.group(2), text)


def _bounds(meta: list, unit: str | None) -> str:
    lo = hi = None
    for m in meta:
        if isinstance(m, at.Gt):
            lo = f"({_number(m.gt)}"
        elif isinstance(m, at.Ge):
            lo = f"[{_number(m.ge)}"
        elif isinstance(m, at.Lt):
            hi = f"{_number(m.lt)})"
        elif isinstance(m, at.Le):
            hi = f"{_number(m.le)}]"
    if lo is None and hi is None:
        return ""
    if hi is None:
        text = ("> " if lo[0] == "(" else "≥ ") + lo[1:]
    elif lo is None:
        text = ("< " if hi[-1] == ")" else "≤ ") + hi[:-1]
    else:
        text = f"{lo}, {hi}"
    if unit == "m/s" and hi is not None:
        text += f" ({_number(float(hi[:-1]) * 3.6)} km/h)"
    return text


def _length(meta: list) -> str:
    lo = next((m.min_length for m in meta if isinstance(m, at.MinLen)), None)
    hi = next((m.max_length for m in meta if isinstance(m, at.MaxLen)), None)
    if lo is not None and lo == hi:
        return f"{lo}"
    if lo is not None and hi is not None:
        return f"{lo}–{hi}"
    if lo is not None:
        return f"≥ {lo}"
    if hi is not None:
        return f"≤ {hi}"
    return ""


_PLURAL = {"quantity": "quantities", "number": "numbers", "integer": "integers", "string": "strings",
           "boolean": "booleans", "table": "tables", "list": "lists"}


def _plural(text: str) -> str:
    head, _, rest = text.partition(" ")
    return _PLURAL.get(head, head) + (" " + rest if rest else "")


def describe(annotation, meta=()) -> tuple[str, str, list[str]]:
    """(type, unit, range fragments) of a field's annotation and metadata."""
    base, more = _flatten(annotation)
    meta = list(meta) + more
    unit = next((str(m) for m in meta if isinstance(m, schema.SIUnit)), "")
    validators = [m.func for m in meta if isinstance(m, BeforeValidator)]
    if schema._kmh in validators:
        unit = "km/h"
    origin = typing.get_origin(base)
    if origin in (typing.Union, types.UnionType):  # e.g. "deck" / "none" or a list of nodes
        parts = [describe(a) for a in typing.get_args(base) if a is not type(None)]
        return (" or ".join(p[0] for p in parts), next((p[1] for p in parts if p[1]), ""),
                [r for p in parts for r in p[2]])
    if base is float:
        kind = "quantity" if unit and unit != "km/h" else "number"
        return kind, unit, [r for r in [_bounds(meta, unit)] if r]
    if base is int:
        return "integer", "", [r for r in [_bounds(meta, None)] if r]
    if base is bool:
        return "boolean", "", []
    if base is str:
        ranges = [f"{_length(meta)} characters"] if _length(meta) else []
        if any(getattr(m, "pattern", None) for m in meta):
            ranges.append("no `/`, `\\` or NUL")
        if any(getattr(m, "func", None) is schema._file_name for m in meta):  # the file-name rule of _files
            ranges.append("1–200 bytes of UTF-8; no control characters, `/` or `\\`; not starting with `-` or `.`")
        return "string", "", ranges
    if origin is typing.Literal:
        return " / ".join(f'`"{v}"`' if isinstance(v, str) else f"`{v}`" for v in typing.get_args(base)), "", []
    if origin is list:
        item, item_unit, item_ranges = describe(typing.get_args(base)[0])
        count = _length(meta)
        exact = count.isdigit()
        kind = f"list of {count + ' ' if exact else ''}{_plural(item)}"
        ranges = [f"{count} items"] if count and not exact else []
        ranges += [r if r.startswith("each ") else f"each {r}" for r in item_ranges]
        if schema._damping in validators:
            kind = "number or table"
        return kind, item_unit, ranges
    if origin is dict:
        model = typing.get_args(base)[1]
        count = _length(meta)
        return f"tables ({_title(model)})", "", [f"{count} tables"] if count else []
    if isinstance(base, type) and issubclass(base, BaseModel):
        if schema._damping in validators:
            return f"number (the ratio) or table ({_title(base)})", "", []
        return f"table ({_title(base)})", "", []
    if base is typing.Any:
        return "any", "", []
    raise TypeError(f"no rendering for the annotation {annotation!r}")


def _default(info: FieldInfo) -> str:
    if info.is_required():
        return "**required**"
    value = info.default
    if value is None:
        return "—"
    if isinstance(value, BaseModel):
        return "its defaults"
    if isinstance(value, bool):
        return f"`{str(value).lower()}`"
    if isinstance(value, str):
        return f'`"{value}"`'
    if isinstance(value, float):
        return f"`{_number(value)}`"
    if isinstance(value, list):
        return "`[" + ", ".join(_number(v) if isinstance(v, float) else str(v) for v in value) + "]`"
    return f"`{value!r}`"


def _cell(text: str) -> str:
    """Table-cell text: pipes escaped, and < > outside code spans (``[sections.<name>]`` would
    otherwise be read as an HTML tag)."""
    parts = re.split(r"(`[^`]*`)", text.replace("\n", " "))
    return "".join(part if part.startswith("`") else re.sub(r"<(?=[A-Za-z/])", "&lt;", part)
                   for part in parts).replace("|", "\\|")


def _title(model: type[BaseModel]) -> str:
    title = TITLES[model]
    return title if title.startswith("the ") else " / ".join(f"`{part}`" for part in title.split(" / "))


def key_table(model: type[BaseModel]) -> str:
    """The markdown table of one schema model's keys."""
    unknown = {name for (m, name) in OVERRIDES if m is model} - set(model.model_fields)
    if unknown:
        raise KeyError(f"OVERRIDES name fields that {model.__name__} does not have: {sorted(unknown)}")
    rows = ["| key | type | unit | default | range | meaning |", "|---|---|---|---|---|---|"]
    for name, info in model.model_fields.items():
        if not info.description:
            raise ValueError(f"{model.__name__}.{name} has no description= (add one in the schema)")
        kind, unit, ranges = describe(info.annotation, info.metadata)
        override = OVERRIDES.get((model, name), {})
        kind = override.get("type", kind)
        unit = override.get("unit", unit)
        ranges = [override["range"]] if "range" in override else ranges
        unit_text = {"": "—", "1": "1"}.get(unit, unit)
        key = info.alias or name
        rows.append(f"| `{key}` | {_cell(kind)} | {unit_text} | {_default(info)} | {_cell('; '.join(ranges)) or '—'} "
                    f"| {_cell(info.description)} |")
    return "\n".join(rows) + "\n"


# ---------------------------------------------------------------------------------- other blocks
def limit_names_table() -> str:
    """[checks.limits] names: what each limits, the value's meaning and the codes' defaults."""
    spec_fields = set(schema.LimitsSpec.model_fields)
    if spec_fields != set(indices.LIMIT_NAMES):
        raise ValueError(f"[checks.limits] keys {sorted(spec_fields ^ set(indices.LIMIT_NAMES))} differ between "
                         "schema.LimitsSpec and trainbridge.indices.LIMIT_NAMES")
    codes = list(indices.CODES)
    rows = ["| name | limits | the value | " + " | ".join(f"{c} default" for c in codes) + " |",
            "|---|---|---|" + "---|" * len(codes)]
    for name, (quantity, unit, meaning) in indices.LIMIT_NAMES.items():
        cells = []
        for code in codes:
            table = indices.THRESHOLDS[code]
            if name not in table:
                cells.append("only when given")
            elif table[name] is None:
                cells.append("from the result (below)")
            else:
                cells.append(f"`{_number(table[name])}`")
        unit_text = "" if unit == "-" else f" [{unit}]"
        rows.append(f"| `{name}` | {quantity}{unit_text} | {meaning} | " + " | ".join(cells) + " |")
    return "\n".join(rows) + "\n"


def vehicle_kinds_table() -> str:
    """Train files: the vehicle kinds with their parameters (the C++ parameter structs)."""
    rows = ["| kind | required parameters | all parameters |", "|---|---|---|"]
    for kind, (struct, _) in vehicle.VEHICLE_KINDS.items():
        names = sorted(a for a in dir(struct()) if not a.startswith("_") and a != "name")
        required = vehicle._REQUIRED[kind]
        rows.append(f"| `{kind}` | {', '.join(f'`{n}`' for n in required)} | {', '.join(f'`{n}`' for n in names)} |")
    rows.append("")
    rows.append("Four- and six-axle cars with `lateral = true` (the default) need "
                + ", ".join(f"`{n}`" for n in vehicle._CAR_LATERAL) + " as well; with `wheelset_yaw = true` also "
                + ", ".join(f"`{n}`" for n in vehicle._YAW) + " (a single wheelset needs these unless "
                "`wheelset_yaw = false`).")
    return "\n".join(rows) + "\n"


BLOCKS: dict[str, typing.Callable[[], str]] = {
    **{model.__name__: (lambda model=model: key_table(model)) for model in TITLES},
    "limit-names": limit_names_table,
    "vehicle-kinds": vehicle_kinds_table,
}


def schema_tables() -> set[type[BaseModel]]:
    """Every table model reachable from a scenario file and from a bridge model file."""
    seen: set[type[BaseModel]] = set()

    def visit(model):
        if model in seen:
            return
        seen.add(model)
        for info in model.model_fields.values():
            stack = [info.annotation]
            while stack:
                tp = stack.pop()
                if isinstance(tp, type) and issubclass(tp, BaseModel):
                    visit(tp)
                else:
                    stack.extend(a for a in typing.get_args(tp) if not isinstance(a, (str, int, float)) or
                                 isinstance(a, type))

    visit(schema.ScenarioSpec)
    visit(schema.ModelFileSpec)
    return seen


def render(text: str) -> str:
    """``text`` with every generated block re-rendered."""
    found = [m.group("name") for m in MARKER.finditer(text)]
    unknown = [n for n in found if n not in BLOCKS]
    if unknown:
        raise KeyError(f"{DOC.name}: unknown generated block(s) {unknown}; known: {', '.join(BLOCKS)}")
    missing = sorted(m.__name__ for m in schema_tables() if m.__name__ not in found)
    if missing:
        raise KeyError(f"{DOC.name}: no generated block for the schema table(s) {missing}")
    untitled = sorted(m.__name__ for m in schema_tables() if m not in TITLES)
    if untitled:
        raise KeyError(f"make_scenario_reference.TITLES lacks {untitled}")
    return MARKER.sub(lambda m: f"<!-- BEGIN GENERATED {m.group('name')} -->\n{BLOCKS[m.group('name')]()}"
                                f"<!-- END GENERATED {m.group('name')} -->", text)


def main(argv: list[str]) -> int:
    check = "--check" in argv
    current = DOC.read_text(encoding="utf-8")
    fresh = render(current)
    if check:
        if fresh != current:
            sys.stdout.writelines(difflib.unified_diff(current.splitlines(True), fresh.splitlines(True),
                                                       "docs/scenario.md (committed)", "docs/scenario.md (rendered)"))
            print("docs/scenario.md is stale: run python docs/make_scenario_reference.py", file=sys.stderr)
            return 1
        return 0
    if fresh != current:
        DOC.write_text(fresh, encoding="utf-8")
        print(f"wrote {DOC}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
