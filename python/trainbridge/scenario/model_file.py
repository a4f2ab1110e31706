"""Bridge model files: nodes, sections, elements, supports, springs, masses and track lines.

Layout (SI numbers or strings with units, as in scenario files)::

    name = "two-span frame"
    nodes = [[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], ...]        # x, y, z [m]; node index = position
    spans = [[0.0, 32.0]]                                   # optional: deck spans along the track
    lumped_mass = false
    [sections.deck]                                         # as [bridge.section] of a scenario
    E = "34.5 GPa"
    nu = 0.2
    ...
    [[elements]]
    section = "deck"
    chain = [0, 1, 2, 3]                                    # or nodes = [[0, 1], [1, 2], ...]
    [[supports]]
    node = 0
    dofs = ["ux", "uy", "uz", "rx"]                         # or "all"
    [[springs]]
    node_i = 3                                              # node_j = ... between two nodes
    stiffness = { uz = 2e9 }
    [[masses]]
    node = 5
    mass = "12 t"
    [[track_lines]]
    nodes = [0, 1, 2, 3]
    eccentricity = 2.5
    height = 1.64
    [damping]
    ratio = 0.02

Node references are checked here (index range, a track line that leaves the mesh) so that their
errors name the key; the rest (a mechanism) is found when the model is assembled.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from pydantic import ValidationError

from trainbridge.bridge import Bridge, Section
from trainbridge.errors import InputError, SolverError
from trainbridge.scenario import schema
from trainbridge.scenario.errors import ScenarioError, from_validation_error, read_toml


def section_from_spec(spec: schema.SectionSpec, name: str = "") -> Section:
    values = spec.model_dump(exclude={"shear_factor", "name"})
    section = Section(name=spec.name or name, **values)
    if spec.shear_factor is not None:
        section = section.timoshenko(spec.shear_factor)
    return section


def apply_damping(bridge: Bridge, damping: schema.DampingSpec | None, file, key: str) -> None:
    """The bridge damping of a damping table (docs/damping.md): exactly one of its forms."""
    if damping is None:
        return
    forms = {"ratio": damping.ratio is not None, "modal": damping.modal is not None,
             "rule": damping.rule is not None, "rayleigh": damping.rayleigh is not None,
             "frequencies/ratios": damping.frequencies is not None or damping.ratios is not None,
             "mass_coefficient/stiffness_coefficient": damping.mass_coefficient is not None
             or damping.stiffness_coefficient is not None}
    given = [k for k, v in forms.items() if v]
    if len(given) != 1:
        raise ScenarioError(file, key, f"{'no' if not given else ' and '.join(given)} damping given",
                            "exactly one of: ratio; modal; rule (with type); rayleigh; frequencies with ratios; "
                            "mass_coefficient and/or stiffness_coefficient")
    form = given[0]
    for extra in ("type", "additional", "span"):
        if getattr(damping, extra) is not None and form != "rule":
            raise ScenarioError(file, f"{key}.{extra}", f"{extra} belongs to the EN 1991-2 rule", 'rule = "EN 1991-2"')
    for extra in ("max_frequency", "above_cutoff"):
        if getattr(damping, extra) is not None and form not in ("ratio", "modal", "rule"):
            raise ScenarioError(file, f"{key}.{extra}", f"{extra} belongs to modal damping",
                                "ratio, modal or rule beside it")
    modal = dict(max_frequency=damping.max_frequency, above_cutoff=damping.above_cutoff or "stiffness")
    try:
        if form in ("ratio", "modal"):
            bridge.set_modal_damping(damping.ratio if form == "ratio" else damping.modal, **modal)
        elif form == "rule":
            from trainbridge.damping import EN1991_2Damping

            if damping.type is None:
                raise ScenarioError(file, f"{key}.type", "missing value", "the EN 1991-2 Table 6.6 bridge type: "
                                    "steel_composite, prestressed_concrete or reinforced_concrete (filler_beam)")
            rule = EN1991_2Damping(damping.type, additional=bool(damping.additional), span=damping.span)
            try:
                bridge.set_modal_damping(rule, **modal)
                bridge.describe_damping()  # the span is resolved here: a bridge without one says so now
            except InputError as err:
                if isinstance(err, ScenarioError):
                    raise
                raise ScenarioError(file, f"{key}.span", str(err), "span = L (m) for a bridge that is not a girder") \
                    from None
        elif form == "rayleigh":
            if isinstance(damping.rayleigh, float):
                bridge.set_rayleigh_damping(ratio=damping.rayleigh)
            else:
                (f1, z1), (f2, z2) = damping.rayleigh
                if f1 == f2:
                    raise ScenarioError(file, f"{key}.rayleigh", "the two frequencies are equal",
                                        "[[f1, z1], [f2, z2]] with two distinct frequencies (Hz)")
                bridge.set_rayleigh_damping((f1, z1), (f2, z2))
        elif form == "frequencies/ratios":
            if damping.frequencies is None or damping.ratios is None:
                missing = "frequencies" if damping.frequencies is None else "ratios"
                raise ScenarioError(file, f"{key}.{missing}", "missing value",
                                    "two frequencies and two ratios together")
            if damping.frequencies[0] == damping.frequencies[1]:
                raise ScenarioError(file, f"{key}.frequencies", "the two frequencies are equal",
                                    "two distinct frequencies")
            bridge.set_rayleigh_damping(*zip(damping.frequencies, damping.ratios))
        else:
            bridge.set_rayleigh_damping(mass_coefficient=damping.mass_coefficient or 0.0,
                                        stiffness_coefficient=damping.stiffness_coefficient or 0.0)
    except InputError as err:
        if isinstance(err, ScenarioError):
            raise
        raise ScenarioError(file, key, str(err), "a damping ratio in [0, 1) or Rayleigh damping with "
                            "non-negative coefficients") from None


def load_model_file(path: Path) -> tuple[Bridge, schema.ModelFileSpec]:
    """The bridge of a model file, assembled and checked; errors are ScenarioErrors of that file."""
    _, document = read_toml(path, "bridge model file")
    try:
        spec = schema.ModelFileSpec.model_validate(document)
    except ValidationError as err:
        raise from_validation_error(path, err, schema.ModelFileSpec) from None
    n = len(spec.nodes)

    def node(value: int, key: str) -> int:
        if value >= n:
            raise ScenarioError(path, key, f"node {value} does not exist", f"a node index in [0, {n})")
        return value

    bridge = Bridge(spec.name or path.stem)
    bridge.lumped_mass = spec.lumped_mass
    bridge.add_nodes(np.asarray(spec.nodes, dtype=float))
    sections = {name: section_from_spec(s, name) for name, s in spec.sections.items()}
    joined: set[frozenset[int]] = set()
    for g, group in enumerate(spec.elements):
        key = f"elements[{g}]"
        if group.section not in sections:
            raise ScenarioError(path, f"{key}.section", f"unknown section {group.section!r}",
                                f"one of the [sections] {', '.join(sections)}")
        if (group.nodes is None) == (group.chain is None):
            raise ScenarioError(path, key, "give exactly one of 'nodes' and 'chain'",
                                "nodes = [[i, j], ...] or chain = [i, j, k, ...]")
        if group.nodes is not None:
            pairs = [(node(a, f"{key}.nodes[{k}][0]"), node(b, f"{key}.nodes[{k}][1]"))
                     for k, (a, b) in enumerate(group.nodes)]
        else:
            chain = [node(a, f"{key}.chain[{k}]") for k, a in enumerate(group.chain)]
            pairs = list(zip(chain[:-1], chain[1:]))
        for k, (a, b) in enumerate(pairs):
            if a == b:
                raise ScenarioError(path, f"{key}.{'nodes' if group.nodes is not None else 'chain'}[{k}]",
                                    f"an element from node {a} to itself", "two different nodes")
            joined.add(frozenset((a, b)))
        try:
            bridge.add_beams(np.asarray(pairs, dtype=np.int64), sections[group.section], group.up)
        except InputError as err:
            raise ScenarioError(path, key, str(err), "a valid element group") from None
    for s, support in enumerate(spec.supports):
        bridge.fix(node(support.node, f"supports[{s}].node"), support.dofs)
    for s, spring in enumerate(spec.springs):
        i = node(spring.node_i, f"springs[{s}].node_i")
        j = None if spring.node_j is None else node(spring.node_j, f"springs[{s}].node_j")
        if i == j:
            raise ScenarioError(path, f"springs[{s}].node_j", "the spring joins a node to itself",
                                "another node, or no node_j for a spring to ground")
        bridge.add_spring(i, j, stiffness=spring.stiffness.model_dump(), damping=spring.damping.model_dump(),
                          name=spring.name)
    for m, mass in enumerate(spec.masses):
        bridge.add_mass(node(mass.node, f"masses[{m}].node"), mass.mass, mass.rotary_inertia)
    xyz = np.asarray(spec.nodes, dtype=float)
    for t, line in enumerate(spec.track_lines):
        key = f"track_lines[{t}]"
        chain = [node(a, f"{key}.nodes[{k}]") for k, a in enumerate(line.nodes)]
        for k in range(len(chain) - 1):
            a, b = chain[k], chain[k + 1]
            coincident = np.linalg.norm(xyz[a] - xyz[b]) <= 1e-9 * (1 + np.linalg.norm(xyz[a]))
            if frozenset((a, b)) not in joined and not coincident:
                raise ScenarioError(path, f"{key}.nodes[{k + 1}]",
                                    f"nodes {a} and {b} are not joined by a beam element (the track line leaves "
                                    f"the mesh)", "a chain of nodes along beam elements")
        bridge.add_track_line(chain, start_abscissa=line.start_abscissa, eccentricity=line.eccentricity,
                              height=line.height, half_gauge=line.half_gauge, name=line.name)
    for k, (x0, x1) in enumerate(spec.spans):
        if not x1 > x0:
            raise ScenarioError(path, f"spans[{k}]", f"[{x0:g}, {x1:g}] does not increase", "[x_start, x_end] "
                                "with x_end > x_start")
    apply_damping(bridge, spec.damping, path, "damping")
    try:
        bridge.model  # noqa: B018 - assemble and check for mechanisms now, with the file named
    except (InputError, SolverError) as err:
        raise ScenarioError(path, "(model)", str(err), "a supported structure") from None
    return bridge, spec


__all__ = ["apply_damping", "load_model_file", "section_from_spec"]
