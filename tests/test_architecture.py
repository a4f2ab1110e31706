"""The layers of docs/architecture.md, checked on the imports the package's modules make.

Every module under ``python/trainbridge`` is read with :mod:`ast` (not imported), and every
``import`` / ``from ... import`` it makes, at module level or inside a function, is resolved to the
package module it names (``from trainbridge import Bridge`` to ``trainbridge.bridge`` through the
package's own table of lazy exports). A module may import modules of its own layer and of the
layers below it; only the modules listed in :data:`CORE_WRAPPERS` import the compiled core
``trainbridge._core``. An import against the table fails the test unless :data:`EXCEPTIONS` lists it
with its reason; an exception that the code no longer needs fails too, so that the list stays
the list of what is left to move.
"""

from __future__ import annotations

import ast
import fnmatch
import functools
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "python" / "trainbridge"

#: The layers, bottom to top, each with the module-name patterns it holds (docs/architecture.md).
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("core", ("trainbridge._core",)),
    ("base", ("trainbridge.errors", "trainbridge._files", "trainbridge._space", "trainbridge._memory",
              "trainbridge._speed", "trainbridge._threading", "trainbridge._netcdf", "trainbridge._cf",
              "trainbridge.convergence", "trainbridge.dynamic_factors", "trainbridge.library", "trainbridge.motion",
              "trainbridge.irregularity", "trainbridge.irregularity.*", "trainbridge._exit_codes",
              # the package's one pint registry and unit parser: leaf modules kept under scenario/
              "trainbridge.scenario.units", "trainbridge.scenario.common_units")),
    ("pipeline", ("trainbridge.bridge", "trainbridge.bridge.*", "trainbridge._bridge_*", "trainbridge._girder",
                  "trainbridge._block_modes", "trainbridge.bridge_import", "trainbridge.damping", "trainbridge.deck",
                  "trainbridge.mesh", "trainbridge.modal_bridge", "trainbridge.samples", "trainbridge.samples.*",
                  "trainbridge.vehicle", "trainbridge.train", "trainbridge.train_table", "trainbridge.interop",
                  "trainbridge.interop.*", "trainbridge.load_effects", "trainbridge.subsystems", "trainbridge.isi",
                  "trainbridge.coupled", "trainbridge.crossing", "trainbridge.moving_force", "trainbridge.external",
                  "trainbridge.external.*", "trainbridge.results", "trainbridge._result_schema")),
    ("indices", ("trainbridge.indices", "trainbridge.indices.*")),
    ("scenario", ("trainbridge.scenario", "trainbridge.scenario.*")),
    ("sweep", ("trainbridge.sweep", "trainbridge.sweep.*")),
    ("output", ("trainbridge.tables", "trainbridge.export", "trainbridge.plots", "trainbridge.report",
                "trainbridge.report.*")),
    ("cli", ("trainbridge.cli", "trainbridge.cli.*", "trainbridge.__main__")),
    # the package's __init__: public names imported on first use, from any layer
    ("facade", ("trainbridge",)),
)
RANK = {name: k for k, (name, _) in enumerate(LAYERS)}

#: The modules that call the compiled core: the pipeline's wrappers of the C++ engine (and the
#: package's __version__). Scenario, sweep, indices, output and CLI reach it only through them.
CORE_WRAPPERS = frozenset({
    "trainbridge", "trainbridge.bridge", "trainbridge._bridge_modes", "trainbridge._bridge_static",
    "trainbridge._bridge_types", "trainbridge.bridge_import", "trainbridge.modal_bridge", "trainbridge.vehicle",
    "trainbridge.train", "trainbridge.load_effects", "trainbridge.subsystems", "trainbridge.isi",
    "trainbridge.coupled", "trainbridge.moving_force", "trainbridge.results",
})

#: (importer, imported) -> why today's code imports upwards. Each is imported inside the function
#: that needs it, so that loading the lower module does not load the higher one.
EXCEPTIONS: dict[tuple[str, str], str] = {
    ("trainbridge.moving_force", "trainbridge.indices.deck"):
        "the modal moving-force kernel evaluates the deck indices on its modes (the deck acceleration's cut-offs, "
        "displacement, twist, amplification)",
    ("trainbridge.moving_force", "trainbridge.indices._common"):
        "the moving-force run stores the deck description the indices read (store_deck_description)",
    ("trainbridge.isi", "trainbridge.indices._common"):
        "simulate stores the deck description the indices read in the result (store_deck_description)",
    ("trainbridge.crossing", "trainbridge.indices"):
        "the meeting sweep summarises each case by the peaks of the index registry",
    ("trainbridge.vehicle", "trainbridge.indices.safety"):
        "VehicleResponse's running-safety methods are the registry's formulas (one definition)",
    ("trainbridge.results", "trainbridge.tables"):
        "Result.to_dataframe hands over to the frames module",
    ("trainbridge.indices.checks", "trainbridge.tables"):
        "CheckReport.to_dataframe hands over to the frames module",
}


def module_name(path: Path) -> str:
    parts = ("trainbridge",) + path.relative_to(PACKAGE).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _lazy_exports() -> dict[str, str]:
    """The package __init__'s table public name -> defining module (read, not imported)."""
    tree = ast.parse((PACKAGE / "__init__.py").read_text(encoding="utf-8"))
    for node in tree.body:
        if isinstance(node, ast.AnnAssign) and getattr(node.target, "id", "") == "_LAZY_EXPORTS":
            table = ast.literal_eval(node.value)
            return {name: module for module, names in table.items() for name in names}
    raise AssertionError("trainbridge/__init__.py has no _LAZY_EXPORTS table")


EXPORTS = _lazy_exports()


def _is_module(name: str) -> bool:
    return name == "trainbridge._core" or name in MODULES


def imports_of(name: str) -> set[tuple[str, int]]:
    """The package modules ``name`` imports, with the line of each import."""
    path = MODULES[name]
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out |= {(alias.name, node.lineno) for alias in node.names if alias.name.startswith("trainbridge")}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            if not (source == "trainbridge" or source.startswith("trainbridge.")):
                continue
            for alias in node.names:
                full = f"{source}.{alias.name}"
                if source == "trainbridge" and alias.name == "__version__":
                    continue  # the version string: an attribute of the facade itself, for any layer
                if _is_module(full):
                    out.add((full, node.lineno))
                elif source == "trainbridge" and alias.name in EXPORTS:
                    out.add((EXPORTS[alias.name], node.lineno))
                else:
                    out.add((source, node.lineno))
    return {(target, line) for target, line in out if target != name}


def layer_of(name: str) -> str:
    for layer, patterns in LAYERS:
        if any(fnmatch.fnmatchcase(name, pattern) for pattern in patterns):
            return layer
    raise AssertionError(f"{name} is in no layer: place it in tests/test_architecture.py LAYERS and "
                         "docs/architecture.md")


@functools.lru_cache(maxsize=1)
def _violations() -> dict[tuple[str, str], list[str]]:
    """(importer, imported) -> the places of every import against the table."""
    found: dict[tuple[str, str], list[str]] = {}
    for name in MODULES:
        own = RANK[layer_of(name)]
        for target, line in sorted(imports_of(name)):
            problem = None
            if target == "trainbridge._core":
                if name not in CORE_WRAPPERS:
                    problem = "imports the compiled core outside the wrapper modules"
            elif RANK[layer_of(target)] > own:
                problem = f"{layer_of(name)} imports the {layer_of(target)} layer"
            if problem:
                found.setdefault((name, target), []).append(f"{MODULES[name].relative_to(PACKAGE.parent)}:{line} "
                                                            f"{problem}")
    return found


def test_every_module_has_a_layer():
    """Each module of the package is placed in exactly the layer its first matching pattern gives."""
    unplaced = []
    for name in MODULES:
        try:
            layer_of(name)
        except AssertionError as err:
            unplaced.append(str(err))
    assert not unplaced, "\n".join(unplaced)


def test_imports_follow_the_layers():
    """No module imports a layer above its own, nor the compiled core unless it is a wrapper,
    except the listed exceptions."""
    found = _violations()
    unexplained = {edge: places for edge, places in found.items() if edge not in EXCEPTIONS}
    assert not unexplained, "imports against docs/architecture.md:\n" + "\n".join(
        f"  {place}: {a} -> {b}" for (a, b), places in sorted(unexplained.items()) for place in places)


def test_every_exception_is_still_needed():
    """An exception the code no longer needs is removed from the list (it documents what is left)."""
    found = _violations()
    stale = [f"{a} -> {b}" for (a, b) in EXCEPTIONS if (a, b) not in found]
    assert not stale, "exceptions no longer needed, remove them from EXCEPTIONS: " + ", ".join(stale)


@pytest.mark.parametrize("lower, higher", [("indices", "scenario"), ("indices", "cli"), ("pipeline", "scenario"),
                                           ("scenario", "sweep"), ("sweep", "output"), ("output", "cli")])
def test_the_table_orders_the_layers(lower, higher):
    """The rules the docs state: indices never import scenario or the CLI, nothing below the CLI
    imports it, the pipeline knows no scenario file (a higher rank may import a lower, never back)."""
    assert RANK[lower] < RANK[higher]


def test_the_reader_sees_upward_imports():
    """The import reader is not blind: it finds a known import of the code (the CLI imports the
    scenario package) and resolves a name imported from the package facade to its module."""
    assert any(target.startswith("trainbridge.scenario") for target, _ in imports_of("trainbridge.cli.commands"))
    assert EXPORTS["Bridge"] == "trainbridge.bridge"
    assert layer_of("trainbridge.indices.sweep") == "indices" and layer_of("trainbridge.cli") == "cli"
