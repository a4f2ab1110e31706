"""docs/scenario.md: its generated key tables are what docs/make_scenario_reference.py renders from
the schema now, every key the bundled example files use is documented in the table it belongs to,
and the example files shown on the page load."""

import difflib
import importlib.util
import re
import tomllib
import typing
from pathlib import Path

import pytest
from pydantic import BaseModel

from trainbridge.scenario import load_scenario, schema

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "scenario.md"
EXAMPLES = sorted((ROOT / "examples" / "scenarios").glob("*.toml"))


def _script():
    spec = importlib.util.spec_from_file_location("make_scenario_reference",
                                                  ROOT / "docs" / "make_scenario_reference.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def script():
    return _script()


@pytest.fixture(scope="module")
def doc():
    return DOC.read_text(encoding="utf-8")


def test_committed_reference_is_what_the_script_renders(script, doc):
    """A schema change (a key, a default, a bound, a description) without a regenerated page fails."""
    fresh = script.render(doc)
    if fresh != doc:
        diff = "".join(difflib.unified_diff(doc.splitlines(True), fresh.splitlines(True),
                                            "docs/scenario.md (committed)", "docs/scenario.md (rendered)"))
        pytest.fail("docs/scenario.md is stale; run `python docs/make_scenario_reference.py` and commit it:\n" + diff)


def test_every_schema_field_has_a_description(script):
    for model in script.schema_tables():
        for name, info in model.model_fields.items():
            assert info.description, f"{model.__name__}.{name}"


def _block(doc: str, name: str) -> str:
    match = re.search(rf"<!-- BEGIN GENERATED {re.escape(name)} -->\n(.*?)<!-- END GENERATED {re.escape(name)} -->",
                      doc, re.S)
    assert match, f"no generated block {name}"
    return match.group(1)


def _field(model: type[BaseModel], key: str):
    return next((info for name, info in model.model_fields.items() if key in (name, info.alias)), None)


def _models_in(annotation) -> list[type[BaseModel]]:
    """The models a value of this annotation may be (directly, or as list items / dict values)."""
    out, stack = [], [annotation]
    while stack:
        tp = stack.pop()
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            out.append(tp)
        else:
            stack.extend(typing.get_args(tp))
    return out


def _keys(document: dict, model: type[BaseModel], where: str = ""):
    """(model, key, key path) of every key of ``document``, descending into sub-tables."""
    for key, value in document.items():
        info = _field(model, key)
        yield model, key, f"{where}{key}"
        if info is None:
            continue
        models = _models_in(info.annotation)
        if not models:
            continue
        inner = models[0]
        if isinstance(value, dict) and _field(inner, next(iter(value), "")) is not None:
            yield from _keys(value, inner, f"{where}{key}.")
        elif isinstance(value, dict):  # dict[str, Model], e.g. [sections.<name>]
            for name, item in value.items():
                yield from _keys(item, inner, f"{where}{key}.{name}.")
        elif isinstance(value, list):
            for k, item in enumerate(value):
                if isinstance(item, dict):
                    yield from _keys(item, inner, f"{where}{key}[{k}].")


def _section(doc: str, heading: str) -> str:
    start = doc.index(f"\n## {heading}\n")
    end = doc.find("\n## ", start + 1)
    return doc[start:end if end > 0 else None]


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_every_key_of_the_bundled_examples_is_documented(path, doc):
    document = tomllib.loads(path.read_text(encoding="utf-8"))
    if set(document) <= {"vehicles", "trains"}:  # a train file
        train_files = _section(doc, "Train files")
        kinds = _block(doc, "vehicle-kinds")
        for name, vehicle in document.get("vehicles", {}).items():
            for key in vehicle:
                assert f"`{key}`" in train_files, f"{path.name}: vehicles.{name}.{key}"
            row = next(line for line in kinds.splitlines() if line.startswith(f"| `{vehicle['kind']}` |"))
            for parameter in vehicle.get("parameters", {}):
                assert f"`{parameter}`" in row, f"{path.name}: vehicles.{name}.parameters.{parameter}"
        for name, train in document.get("trains", {}).items():
            for key in train:
                assert f"`{key}`" in train_files, f"{path.name}: trains.{name}.{key}"
        return
    seen = 0
    for model, key, where in _keys(document, schema.ScenarioSpec):
        assert _field(model, key) is not None, f"{path.name}: {where} is not a key of the schema"
        assert f"| `{key}` |" in _block(doc, model.__name__), f"{path.name}: {where} missing from docs/scenario.md"
        seen += 1
    assert seen > 10


def test_example_files_on_the_page_load(doc, tmp_path):
    """The model file, the train file and the two scenarios shown on the page are valid and load
    (bridge, trains and track built), with their relative paths resolved from the scenario's
    directory."""
    files = re.findall(r"<!-- example file: (\S+) -->\n```toml\n(.*?)```", doc, re.S)
    names = [name for name, _ in files]
    assert {"frame.toml", "trains.toml", "frame_scenario.toml", "girder_scenario.toml"} <= set(names), names
    for name, text in files:
        (tmp_path / name).write_text(text, encoding="utf-8")
    frame = load_scenario(tmp_path / "frame_scenario.toml")
    assert frame.build_bridge().name == "two-span frame"
    assert frame.build_train().n_vehicles == 3
    assert frame.spans() == [[0.0, 16.0], [16.0, 32.0]]
    girder = load_scenario(tmp_path / "girder_scenario.toml")
    assert [round(v * 3.6, 6) for v in girder.speeds] == [200.0, 250.0, 300.0]
    assert girder.checks_info()["limits"] == {"deck_acceleration": 3.5, "car_body_acceleration_vertical": 1.3}
    # several trains on a double-track deck ([[trains]] in place of the [train]'s one train)
    meeting = load_scenario(tmp_path / "meeting_scenario.toml")
    assert meeting.train_names == ["meeting at 6 m", "meeting at 12 m", "meeting at 18 m"]
    assert len(meeting.build_bridge().track_lines) == 2
    # the complete example and the several-trains example use every table of a scenario file but
    # speed_range (they have speed_range_kmh / speed_kmh)
    used = {model for name in ("girder_scenario.toml", "meeting_scenario.toml")
            for model, _, _ in _keys(tomllib.loads(dict(files)[name]), schema.ScenarioSpec)}
    model_file_tables = {m for m in _script().schema_tables() if m not in _scenario_tables()}
    # the external bridge kinds exclude the girder (their tables are used by the bundled box_girder_*.toml)
    external = {schema.MatricesSpec, schema.ModesSpec, schema.OpenSeesSpec, schema.BatchSpec,
                schema.DeckTrackLineSpec, schema.FixedDofSpec}
    unused = _scenario_tables() - used - external
    assert unused == {schema.SpeedRange}, sorted(m.__name__ for m in unused)
    assert model_file_tables


def _scenario_tables() -> set[type[BaseModel]]:
    """The tables a scenario file can hold (the schema walk from ScenarioSpec)."""
    out, stack = set(), [schema.ScenarioSpec]
    while stack:
        model = stack.pop()
        if model in out:
            continue
        out.add(model)
        for info in model.model_fields.values():
            stack.extend(_models_in(info.annotation))
    return out
