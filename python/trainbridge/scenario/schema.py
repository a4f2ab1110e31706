"""The scenario file schema as pydantic models (strict types, no unknown keys).

Every table is a model with ``extra="forbid"`` and ``strict=True``: a key the schema does not
know, a value of the wrong TOML type, a missing value or a number out of range is a validation
error located by its key path. Quantities are SI numbers or strings with a unit (see
:mod:`trainbridge.scenario.units`); keys ending in ``_kmh`` take plain numbers in km/h, the one
non-SI spelling ``docs/conventions.md`` allows, and only here.

Rules that involve several keys (exclusive alternatives, ranges, files) are checked after the
structure, in :mod:`trainbridge.scenario.rules`, with the same key paths.

The file, table by table (``|`` separates alternatives; defaults in brackets)::

    name, description                        # optional; name defaults to the file's stem
    [bridge]      model = "file.toml"  (a bridge model file, see trainbridge.scenario.model_file)
                | matrices = {path | K, M, C, format, dof_map, nodes, track_lines | track_lines_file,
                  damping, fixed}  (imported K, M, C: trainbridge.interop.load_bridge)
                | modes = {path, track_lines, n_modes, damping}  (a modal table: trainbridge.ModalBridge)
                | opensees = {script, track_lines, system, constraints}
                | batch = {command, work_dir, timeout, exchange, nodes, track_lines}
                  (track_lines: [[bridge.<kind>.track_lines]] nodes by label, start_abscissa,
                  eccentricity, height, half_gauge, interpolation, name)
                  (the four external kinds take name, track_type, rail_spacing and spans =
                  [length, ...] | [[s_start, s_end], ...] beside them)
                | spans = [...], elements_per_span [16], continuous [false], track_eccentricity [0],
                  track_height [0], half_gauge [0.75], bearing_stiffness {ux, uy, uz},
                  pier_stiffness {ux, uy, uz}, damping = ratio | {modal} | {rule = "EN 1991-2", type,
                  additional, span} (these three: the ratio in every mode up to the EN cut-off, with
                  max_frequency, above_cutoff) | {rayleigh = ratio | [[f1, z1], [f2, z2]]}
                  | {frequencies, ratios} | {mass_coefficient, stiffness_coefficient}, lumped_mass [false]
                  [bridge.section] E, G | nu, A, Iy, Iz, J, rho, polar_inertia, added_mass,
                  added_polar_inertia, shear_area_y, shear_area_z, shear_factor, name
                  name, track_type ["ballasted"] | "ballastless", rail_spacing [1.435]
                  [[bridge.additional_tracks]] eccentricity, height, half_gauge, name (girder only)
    [train]       library = "ice3_8car" | ["hslm_a1", ...]  (a list sweeps the trains)
                | formation = [library vehicles], positions | file = "train.toml", train = name
                | file = "axles.csv" | "axles.xlsx", sheet  (a table of axle positions and loads)
                  name, moving_forces [false]
    [[trains]]    (several trains, docs/meeting.md) train (a [train] library name), name,
                  track_line [1], direction [1] | -1, speed | speed_kmh [the case's]
    [meeting]     points_m = [x, ...]  (one case per point, named "meeting at <x> m")
    [track]       (absent: smooth) spectrum = "german_low" | "german" + class = "low" | "fra" +
                  class = 5 | "chinese_hsr" | "none", seed, samples [1] | seeds = [...], band [the
                  spectra's typical band], dx [0.25 m], components [all]
                | profile = "measured.csv", units, band, dx
                  [track.profile] kind = "piecewise_linear", points, rounding | radius, rail
                  (with or without a spectrum); [[track.defects]] kind = "dipped_weld" | "rail_joint",
                  x, depth, length, rail, shape, rounding, short_depth, short_length (added to any)
    [analysis]    speed | speeds | speed_range {start, stop, step} (m/s or with units)
                | speed_kmh | speeds_kmh | speed_range_kmh (km/h numbers);
                  dt | time_step {max_travel [0.05 m], max_dt [1 ms]}; newmark {beta, gamma, alpha};
                  method ["auto"] | "isi" | "coupled"; modes; approach [50 m]; tail [1 s]; threads [0];
                  [analysis.isi] tolerance, max_passes, scheme, relaxation, aitken_bounds, history,
                  initial_guess, on_failure, divergence_passes, moving_masses (trainbridge.ISIOptions)
    [output]      record_nodes (every deck node is recorded as well), floor_points [[x, y], ...],
                  format ["netcdf"] | "npz", directory
    [checks]      code ["EN"] | "TB10621", line_speed | line_speed_kmh,
                  [checks.limits] overrides by the names of trainbridge.indices.LIMIT_NAMES
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Optional

from pydantic import AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field, StrictBool, StrictInt, StrictStr
from pydantic import TypeAdapter, create_model
from pydantic import ValidationError
from pydantic_core import PydanticKnownError

from trainbridge._speed import MAX_SPEED, MAX_SPEED_KMH
from trainbridge.scenario import units as u


class Table(BaseModel):
    """A TOML table: unknown keys and loose types are errors.

    Bounds on quantities are wide plausibility limits (e.g. E <= 1e13 Pa, spans 1 mm to 10 km,
    speeds <= 720 km/h): they catch unit slips and keep the numerics away from overflow."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True, allow_inf_nan=False)


def _quantity(dimension: dict[str, int]):
    def convert(value: Any) -> Any:
        if isinstance(value, bool):
            raise ValueError(f"got {value!r} (a boolean); expected {u.describe(dimension)}: a number in "
                             f"{u.si_unit(dimension)} or a string with a unit")
        if isinstance(value, int):
            return float(value)
        if isinstance(value, str):
            return u.parse_quantity(value, dimension)
        if isinstance(value, float):
            return value
        raise ValueError(f"got {type(value).__name__} {value!r}; expected {u.describe(dimension)}: a number in "
                         f"{u.si_unit(dimension)} or a string with a unit such as '1 {u.si_unit(dimension)}'")

    return BeforeValidator(convert)


class SIUnit(str):
    """Marks a quantity field with its SI unit (for messages such as 'a value > 0 m')."""


def Q(dimension: dict[str, int], **constraints):  # noqa: N802 - a type factory
    """A float field holding a quantity of ``dimension`` in SI, with pydantic constraints."""
    return Annotated[float, _quantity(dimension), Field(allow_inf_nan=False, **constraints),
                     SIUnit(u.si_unit(dimension))]


def _kmh(value: Any) -> Any:
    if isinstance(value, str):
        raise ValueError(f"got the string {value!r} in a key ending in _kmh; expected a plain number of km/h "
                         f"(or use the key without _kmh for a value with its unit)")
    if isinstance(value, bool):
        raise ValueError(f"got {value!r}; expected a number of km/h")
    if isinstance(value, int):
        return float(value)
    return value


def _size(value: Any) -> int:
    from trainbridge._memory import parse_size

    return parse_size(value)


KMH = Annotated[float, BeforeValidator(_kmh), Field(gt=0, le=MAX_SPEED_KMH, allow_inf_nan=False)]
Length = Q(u.LENGTH, ge=-1e6, le=1e6)
PositiveLength = Q(u.LENGTH, ge=1e-3, le=1e4)
NonNegativeLength = Q(u.LENGTH, ge=0, le=1e5)
Speed = Q(u.SPEED, gt=0, le=MAX_SPEED)  # MAX_SPEED_KMH (720 km/h), the range of the command line too
DofName = Literal["ux", "uy", "uz", "rx", "ry", "rz"]
ALL_DOFS = ("ux", "uy", "uz", "rx", "ry", "rz")


def _dofs(value: Any) -> Any:
    if value == "all":
        return list(ALL_DOFS)
    if isinstance(value, str):
        return [value]
    return value


# ------------------------------------------------------------------------------------------ bridge
class SectionSpec(Table):
    """[bridge.section] / [sections.<name>]: a beam section (trainbridge.Section)."""

    E: Q(u.PRESSURE, ge=1e3, le=1e13) = Field(description="Young's modulus (Pa or e.g. '34.5 GPa')")
    G: Optional[Q(u.PRESSURE, ge=1e3, le=1e13)] = Field(None, description="shear modulus (or give nu)")
    nu: Optional[Annotated[float, Field(gt=-1.0, lt=0.5, allow_inf_nan=False)]] = Field(
        None, description="Poisson's ratio in (-1, 0.5) (or give G)")
    A: Q(u.AREA, ge=1e-8, le=1e3) = Field(description="cross-section area (m^2)")
    Iy: Q(u.SECOND_MOMENT, ge=1e-16, le=1e5) = Field(description="second moment of area for vertical bending (m^4)")
    Iz: Q(u.SECOND_MOMENT, ge=1e-16, le=1e5) = Field(description="second moment of area for lateral bending (m^4)")
    J: Q(u.SECOND_MOMENT, ge=1e-16, le=1e5) = Field(description="torsion constant (m^4)")
    rho: Q(u.DENSITY, ge=0, le=1e5) = Field(description="density of the structural material (kg/m^3)")
    polar_inertia: Optional[Q(u.INERTIA_PER_LENGTH, ge=0, le=1e9)] = Field(
        None, description="mass moment of inertia per length of the structural section about its axis (kg m^2/m); "
                          "absent: rho (Iy + Iz)")
    added_mass: Q(u.MASS_PER_LENGTH, ge=0, le=1e6) = Field(
        0.0, description="superimposed dead load per length (ballast, track, barriers; kg/m or e.g. '12 t/m')")
    added_polar_inertia: Q(u.INERTIA_PER_LENGTH, ge=0, le=1e9) = Field(
        0.0, description="torsional mass moment of inertia per length of the superimposed dead load (kg m^2/m)")
    shear_area_y: Q(u.AREA, ge=0, le=1e3) = Field(
        0.0, description="shear area along local y (m^2); > 0 makes the beam a Timoshenko beam")
    shear_area_z: Q(u.AREA, ge=0, le=1e3) = Field(
        0.0, description="shear area along local z (m^2); > 0 makes the beam a Timoshenko beam")
    shear_factor: Optional[Annotated[float, Field(gt=0, le=1.5, allow_inf_nan=False)]] = Field(
        None, description="Timoshenko shear factor in (0, 1.5] (shear areas factor x A)")
    name: StrictStr = Field(
        "", description="a label for messages and summaries (absent: the [sections] key, or 'deck')")


_Ratio = Annotated[float, Field(ge=0, lt=1, allow_inf_nan=False)]


class DampingSpec(Table):
    """Bridge damping (docs/damping.md): the same ratio in every mode up to the EN cut-off (a bare
    ratio, ``ratio``, ``modal`` or the EN 1991-2 ``rule``), or Rayleigh damping (``rayleigh``: a
    ratio at the first two vertical modes or two [frequency, ratio] pairs; ``frequencies`` with
    ``ratios``; the coefficients a_m, a_k of C = a_m M + a_k K)."""

    ratio: Optional[_Ratio] = Field(
        None, description="damping ratio in every mode up to the EN cut-off (e.g. 0.02 for 2 %); as modal")
    modal: Optional[_Ratio] = Field(None, description="damping ratio in every mode up to the EN cut-off")
    rule: Optional[Literal["EN 1991-2"]] = Field(
        None, description='"EN 1991-2": the Table 6.6 ratio of type (+ eq. 6.13 with additional) in every mode')
    type: Optional[Literal["steel_composite", "prestressed_concrete", "reinforced_concrete", "filler_beam"]] = Field(
        None, description="EN 1991-2 Table 6.6 bridge type; with rule")
    additional: Optional[StrictBool] = Field(
        None, description="add the additional damping of EN 1991-2 eq. (6.13) (spans below 30 m); with rule")
    span: Optional[Q(u.LENGTH, gt=0, le=1e4)] = Field(
        None, description="the span L (m) of the rule; absent: the girder's (the span, or L_Phi if continuous)")
    max_frequency: Optional[Q(u.FREQUENCY, gt=0, le=1e4)] = Field(
        None, description="last frequency (Hz) given the modal ratio; absent: max(30 Hz, 1.5 f1, f3)")
    above_cutoff: Optional[Literal["stiffness", "none"]] = Field(
        None, description='modes above the cut-off: "stiffness" (zeta f/f_c, default) or "none" (undamped)')
    rayleigh: Optional[_Ratio | Annotated[list[Annotated[list[Annotated[float, Field(ge=0, allow_inf_nan=False)]],
                                                         Field(min_length=2, max_length=2)]],
                                          Field(min_length=2, max_length=2)]] = Field(
        None, description="Rayleigh damping: a ratio at the first two vertical modes, or [[f1, z1], [f2, z2]] "
                          "(Hz, ratio)")
    frequencies: Optional[Annotated[list[Q(u.FREQUENCY, gt=0, le=1e4)], Field(min_length=2, max_length=2)]] = Field(
        None, description="two distinct frequencies (Hz) at which the ratios hold; with ratios")
    ratios: Optional[Annotated[list[Annotated[float, Field(ge=0, lt=1, allow_inf_nan=False)]],
                               Field(min_length=2, max_length=2)]] = Field(
        None, description="the damping ratios at the two frequencies; with frequencies")
    mass_coefficient: Optional[Q(u.FREQUENCY, ge=0, le=1e3)] = Field(
        None, description="a_m of C = a_m M + a_k K (1/s); absent with stiffness_coefficient given: 0")
    stiffness_coefficient: Optional[Q(u.TIME, ge=0, le=1.0)] = Field(
        None, description="a_k of C = a_m M + a_k K (s); absent with mass_coefficient given: 0")


def _damping(value: Any) -> Any:
    # a bare number is the ratio in every mode up to the cut-off (the common case)
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return {"ratio": float(value)}
    return value


Damping = Annotated[DampingSpec, BeforeValidator(_damping)]


class TranslationalStiffness(Table):
    """bearing_stiffness / pier_stiffness: translational springs (trainbridge.Bridge.girder)."""

    ux: Optional[Q(u.STIFFNESS, gt=0, le=1e15)] = Field(None, description="longitudinal (N/m); absent: rigid")
    uy: Optional[Q(u.STIFFNESS, gt=0, le=1e15)] = Field(None, description="lateral (N/m); absent: rigid")
    uz: Optional[Q(u.STIFFNESS, gt=0, le=1e15)] = Field(None, description="vertical (N/m); absent: rigid")


NodeIndex = Annotated[StrictInt, Field(ge=0)]
INTERPOLATIONS = ("hermite", "linear")  # trainbridge.bridge.TRACK_INTERPOLATIONS
_STRICT = ConfigDict(strict=True, allow_inf_nan=False)
_SPAN_LENGTH = TypeAdapter(PositiveLength, config=_STRICT)
_SPAN_END = TypeAdapter(Length, config=_STRICT)


def _span_item(value: Any) -> Any:
    """A span length (-> float) or a [s_start, s_end] pair (-> tuple): the length's own range and
    unit errors are raised again as they are, so that they read as those of any quantity key."""
    if isinstance(value, list):
        if len(value) != 2:
            raise ValueError(f"a list of {len(value)} items; expected a span length or a [s_start, s_end] pair")
        ends = []
        for name, item in zip(("s_start", "s_end"), value):
            try:
                ends.append(_SPAN_END.validate_python(item))
            except ValidationError as err:
                first = err.errors(include_url=False)[0]
                text = str((first.get("ctx") or {}).get("error", first["msg"]))
                raise ValueError(f"{name} {item!r}: {text}") from None
        if not ends[1] > ends[0]:
            raise ValueError(f"[{ends[0]:g}, {ends[1]:g}] does not increase; expected [s_start, s_end] with s_end > "
                             f"s_start (m)")
        return (ends[0], ends[1])
    try:
        return _SPAN_LENGTH.validate_python(value)
    except ValidationError as err:
        first = err.errors(include_url=False)[0]
        if first["type"] == "value_error":
            raise ValueError(str(first["ctx"]["error"])) from None
        raise PydanticKnownError(first["type"], first.get("ctx")) from None


#: A span: its length (m or with a unit), or [s_start, s_end] along the track (external bridges).
SpanItem = Annotated[Any, BeforeValidator(_span_item), SIUnit("m")]


class DeckTrackLineSpec(Table):
    """[[bridge.<kind>.track_lines]]: a track line of an external bridge, by the other program's
    integer node labels (OpenSees node tags), in the direction of travel."""

    nodes: Annotated[list[NodeIndex], Field(min_length=2)] = Field(
        description="the deck nodes by their integer label in the other program (OpenSees: node tags), in the "
                    "direction of travel, at least 2")
    start_abscissa: Length = Field(0.0, description="track abscissa s of the first node (m)")
    eccentricity: Length = Field(0.0, description="track centre offset from the beam axis along local y, + left (m)")
    height: Length = Field(0.0, description="track centre height above the beam axis along local z (m)")
    half_gauge: Q(u.LENGTH, gt=0, le=2.0) = Field(
        0.75, description="half the distance between the rails' contact points b0 (m)")
    interpolation: Literal[INTERPOLATIONS] = Field(
        "hermite", description="the deck between the nodes: hermite (the beam's cubic, needs ry and rz at the nodes) "
                               "or linear (translations and roll linear, for decks without rotations)")
    name: StrictStr = Field("", description="a label")


class FixedDofSpec(Table):
    """[[bridge.matrices.fixed]]: DOFs of the imported equations still to be fixed."""

    node: NodeIndex = Field(description="the node's integer label in the matrix files")
    dofs: Annotated[list[DofName], BeforeValidator(_dofs), Field(min_length=1)] = Field(
        description="'all' or a list of DOF names ux, uy, uz, rx, ry, rz")


MATRIX_FORMATS = ("matrix_market", "harwell_boeing", "abaqus", "csv", "netcdf")  # trainbridge.interop.FORMATS
# trainbridge.interop.UNIT_SYSTEMS (a test checks that the two agree; the schema imports no reader)
MATRIX_UNIT_SYSTEMS = ("SI", "N-mm-t", "kN-m-t", "kN-mm-kt", "lbf-in-s", "kip-in-s", "lbf-ft-slug")


class MatricesSpec(Table):
    """bridge.matrices: K, M (and C) exported by another FE program (docs/external-bridges.md,
    "Matrix formats"), built into our own FE bridge by trainbridge.interop.load_bridge."""

    path: Optional[StrictStr] = Field(
        None, description="a directory of matrix files (the DOF map, nodes.csv and track_lines.csv beside them) or "
                          "a NetCDF .nc file; or give K and M")
    K: Optional[StrictStr] = Field(None, description="the stiffness matrix file (with M, in place of path)")
    M: Optional[StrictStr] = Field(None, description="the mass matrix file (with K)")
    C: Optional[StrictStr] = Field(None, description="the damping matrix file (optional, with K and M)")
    format: Optional[Literal[MATRIX_FORMATS]] = Field(
        None, description="the files' format; absent: detected from the files")
    dof_map: Optional[StrictStr] = Field(
        None, description="the DOF-map file (Matrix Market: CSV equation,node,dof; Harwell-Boeing: ANSYS .mapping); "
                          "absent: dofs.csv or <K>.mapping beside K")
    units: Literal[MATRIX_UNIT_SYSTEMS] = Field(
        "SI", description="the consistent unit system of the matrix files and the nodes (e.g. 'N-mm-t': N, mm, "
                          "tonne, s), converted to SI; the track lines here are in SI")
    nodes: Optional[StrictStr] = Field(
        None, description="a CSV node,x,y,z of the node coordinates (in units); absent: nodes.csv beside the "
                          "matrices")
    track_lines: Optional[Annotated[list[DeckTrackLineSpec], Field(min_length=1)]] = Field(
        None, description="the track lines by node label; absent: track_lines_file, or track_lines.csv beside the "
                          "matrices")
    track_lines_file: Optional[StrictStr] = Field(
        None, description="a track_lines.csv (docs/external-bridges.md) in place of track_lines")
    damping: Optional[Damping] = Field(
        None, description="damping where the files hold no C: a ratio, or a table as [bridge.damping]; "
                          "absent: C from the files, else undamped")
    fixed: list[FixedDofSpec] = Field(
        [], description="[[bridge.matrices.fixed]] DOFs still to fix (the exporting program's supports are in "
                        "the matrices already)")


class ModesSpec(Table):
    """bridge.modes: a modal table (docs/external-bridges.md, "Modal tables"), integrated by
    modal superposition (trainbridge.ModalBridge)."""

    path: StrictStr = Field(description="the modal table: a CSV directory (frequencies.csv, shapes.csv, nodes.csv) "
                                        "or a NetCDF file")
    track_lines: Annotated[list[DeckTrackLineSpec], Field(min_length=1)] = Field(
        description="the track lines by the table's integer node labels")
    n_modes: Optional[Annotated[StrictInt, Field(ge=1, le=100000)]] = Field(
        None, description="keep the lowest n modes of the table; absent: all")
    damping: Optional[Annotated[float, Field(ge=0, lt=1, allow_inf_nan=False)]] = Field(
        None, description="one damping ratio for every mode in place of the table's ratios; absent: the table's")


OPENSEES_SYSTEMS = ("BandSPD", "UmfPack", "BandGeneral", "ProfileSPD", "SparseSYM")  # external.opensees.SYSTEMS


class OpenSeesSpec(Table):
    """bridge.opensees: a live OpenSeesPy model built by a script (trainbridge.external.OpenSeesBridge,
    docs/external-bridges.md "OpenSees")."""

    script: StrictStr = Field(description="the OpenSeesPy script that builds the model when run as __main__")
    track_lines: Annotated[list[DeckTrackLineSpec], Field(min_length=1)] = Field(
        description="the deck track lines by OpenSees node tag")
    system: Literal[OPENSEES_SYSTEMS] = Field("BandSPD", description="OpenSees' linear system of a pass")
    constraints: Literal["Plain", "Transformation"] = Field(
        "Plain", description="OpenSees' constraint handler: Plain (fix only) or Transformation (equalDOF, rigidLink)")


def _command(value: Any) -> Any:
    if isinstance(value, str):
        if not value.strip():
            raise ValueError("an empty command; expected a command line or a list of arguments")
        return value
    if isinstance(value, list) and value and all(isinstance(a, str) for a in value):
        return tuple(value)
    raise ValueError(f"got {value!r}; expected a command line (a string, run by /bin/sh) or a non-empty list of "
                     f"argument strings")


class BatchSpec(Table):
    """bridge.batch: any FE program run as a job per bridge pass (trainbridge.external.BatchBridge,
    docs/external-bridges.md "Batch programs")."""

    command: Annotated[Any, BeforeValidator(_command)] = Field(
        description="the job: a list of arguments, or a string run by /bin/sh; {pass_dir} (the pass's work "
                    "directory), {scenario_dir}, {python} (this Python) and {exchange} are replaced")
    work_dir: StrictStr = Field(description="the directory of the work directories, relative to the scenario: "
                                            "<work_dir>/<case>/pass_<k> (case e.g. v0300.00kmh), kept for inspection")
    timeout: Q(u.TIME, gt=0, le=1e6) = Field(3600.0, description="the longest a job may run (s)")
    exchange: Literal["netcdf", "csv"] = Field(
        "netcdf", description="the response files the program is asked to write (the job's {exchange} and "
                              "TRAINBRIDGE_EXCHANGE); trainbridge writes both load files and reads either response")
    nodes: StrictStr = Field(description="a CSV node,x,y,z of the program's nodes (m), at least every deck node")
    track_lines: Annotated[list[DeckTrackLineSpec], Field(min_length=1)] = Field(
        description="the deck track lines by node label")
    frequencies: Optional[Annotated[list[Q(u.FREQUENCY, gt=0, le=1e4)], Field(min_length=3)]] = Field(
        None, description="the program's vertical bending frequencies of the deck (Hz, from its own modal "
                          "analysis), at least three: the deck-acceleration check's EN 1990 A2.4.4.2.1 "
                          "cut-off max(30 Hz, 1.5 f1, f3) is taken from them; absent: that check is not "
                          "evaluated")


class BridgeSpec(Table):
    """[bridge]: a parametric girder (trainbridge.Bridge.girder), ``model = "file.toml"``, or one of
    the external kinds ``matrices``, ``modes``, ``opensees``, ``batch``."""

    model: Optional[StrictStr] = Field(None, description="a bridge model file (TOML), relative to the scenario")
    matrices: Optional[MatricesSpec] = Field(
        None, description="imported K, M, C: a bridge.matrices table")
    modes: Optional[ModesSpec] = Field(None, description="a modal table: a bridge.modes table")
    opensees: Optional[OpenSeesSpec] = Field(None, description="a live OpenSeesPy model: a bridge.opensees table")
    batch: Optional[BatchSpec] = Field(None, description="an FE program run per pass: a bridge.batch table")
    name: Optional[StrictStr] = Field(None, description="the bridge's name (absent: the scenario's name, or the "
                                                        "model file's name)")
    track_type: Literal["ballasted", "ballastless"] = Field(
        "ballasted", description="'ballasted' or 'ballastless' (deck acceleration limit)")
    spans: Optional[Annotated[list[SpanItem], Field(min_length=1, max_length=200)]] = Field(
        None, description="a list of span lengths (m or e.g. '32 m'); required for a parametric girder; for an "
                          "external bridge the spans of the deck checks, as lengths from the first track line's "
                          "start or [s_start, s_end] pairs (absent: what the bridge's deck description gives)")
    elements_per_span: Optional[Annotated[StrictInt, Field(ge=1, le=1000)]] = Field(
        None, description="an integer number of beam elements per span, 1 to 1000; absent: 16")
    section: Optional[SectionSpec] = Field(None, description="a [bridge.section] table; required without model")
    continuous: Optional[StrictBool] = Field(
        None, description="true: one girder continuous over the supports; absent or false: simply supported spans")
    bearing_stiffness: Optional[TranslationalStiffness] = Field(
        None, description="bearing springs {ux, uy, uz} (N/m) in place of rigid restraints")
    pier_stiffness: Optional[TranslationalStiffness] = Field(
        None, description="interior supports on pier-top nodes sprung to ground {ux, uy, uz} (N/m)")
    track_eccentricity: Optional[Length] = Field(
        None, description="track centre offset from the girder axis, + left (m); absent: 0")
    track_height: Optional[Length] = Field(None, description="track centre height above the girder axis (m); absent: 0")
    half_gauge: Optional[Q(u.LENGTH, gt=0, le=2.0)] = Field(
        None, description="half the distance between the rails' contact points b0 (m); absent: 0.75")
    damping: Optional[Damping] = Field(
        None, description="damping: a ratio (every mode up to the cut-off), or a [bridge.damping] table; "
                          "absent: undamped")
    lumped_mass: Optional[StrictBool] = Field(
        None, description="true: lumped (diagonal) beam mass instead of consistent mass; absent: false")
    rail_spacing: Q(u.LENGTH, gt=0, le=3.0) = Field(
        1.435, description="the rail spacing for deck twist (m; EN 1990 A2.4.4.2.2 measures twist over the "
                           "standard gauge 1.435 m)")
    additional_tracks: Optional[Annotated[list["GirderTrackSpec"], Field(min_length=1, max_length=20)]] = Field(
        None, description="more track lines of a parametric girder over the same deck nodes, numbered 2, 3, ... "
                          "after the girder's own (track 1): a list of {eccentricity, height, half_gauge, name} "
                          "tables (docs/meeting.md)")


EXTERNAL_KINDS = ("matrices", "modes", "opensees", "batch")
PARAMETRIC_KEYS = ("spans", "elements_per_span", "section", "continuous", "bearing_stiffness", "pier_stiffness",
                   "track_eccentricity", "track_height", "half_gauge", "damping", "lumped_mass", "additional_tracks")


class GirderTrackSpec(Table):
    """[[bridge.additional_tracks]]: one more track line of a parametric girder, over its deck nodes."""

    eccentricity: Length = Field(description="track centre offset from the girder axis, + left (m)")
    height: Optional[Length] = Field(None, description="track centre height above the girder axis (m); absent: "
                                                       "the girder's track_height")
    half_gauge: Optional[Q(u.LENGTH, gt=0, le=2.0)] = Field(
        None, description="half the distance between the rails' contact points b0 (m); absent: the girder's")
    name: Optional[StrictStr] = Field(None, description="a label for messages (absent: 'track <n>')")


BridgeSpec.model_rebuild()


# ---------------------------------------------------------------------------------- model file
class SixStiffness(Table):
    """[springs.stiffness]: one stiffness per DOF, in the global frame."""

    ux: Q(u.STIFFNESS, ge=0, le=1e15) = Field(0.0, description="along X (N/m)")
    uy: Q(u.STIFFNESS, ge=0, le=1e15) = Field(0.0, description="along Y (N/m)")
    uz: Q(u.STIFFNESS, ge=0, le=1e15) = Field(0.0, description="along Z (N/m)")
    rx: Q(u.ROTATIONAL_STIFFNESS, ge=0, le=1e15) = Field(0.0, description="about X (N m/rad)")
    ry: Q(u.ROTATIONAL_STIFFNESS, ge=0, le=1e15) = Field(0.0, description="about Y (N m/rad)")
    rz: Q(u.ROTATIONAL_STIFFNESS, ge=0, le=1e15) = Field(0.0, description="about Z (N m/rad)")


class SixDamping(Table):
    """[springs.damping]: one dashpot coefficient per DOF, in the global frame."""

    ux: Q(u.DAMPING, ge=0, le=1e15) = Field(0.0, description="along X (N s/m)")
    uy: Q(u.DAMPING, ge=0, le=1e15) = Field(0.0, description="along Y (N s/m)")
    uz: Q(u.DAMPING, ge=0, le=1e15) = Field(0.0, description="along Z (N s/m)")
    rx: Q(u.ROTATIONAL_DAMPING, ge=0, le=1e15) = Field(0.0, description="about X (N m s/rad)")
    ry: Q(u.ROTATIONAL_DAMPING, ge=0, le=1e15) = Field(0.0, description="about Y (N m s/rad)")
    rz: Q(u.ROTATIONAL_DAMPING, ge=0, le=1e15) = Field(0.0, description="about Z (N m s/rad)")


class ElementGroup(Table):
    """[[elements]]: beams of one section, as node pairs or as a chain of nodes."""

    section: StrictStr = Field(description="the name of a [sections.<name>] table")
    nodes: Optional[list[Annotated[list[NodeIndex], Field(min_length=2, max_length=2)]]] = Field(
        None, description="a list of [node_i, node_j] pairs")
    chain: Optional[Annotated[list[NodeIndex], Field(min_length=2)]] = Field(
        None, description="a list of nodes joined one after the other")
    up: Optional[Annotated[list[Annotated[float, Field(allow_inf_nan=False)]],
                           Field(min_length=3, max_length=3)]] = Field(
        None, description="the elements' up vector [X, Y, Z] fixing local z (absent: global Z; global Y for "
                          "vertical elements; docs/conventions.md)")


class SupportSpec(Table):
    """[[supports]]: fixed DOFs of a node."""

    node: NodeIndex = Field(description="a node index")
    dofs: Annotated[list[DofName], BeforeValidator(_dofs), Field(min_length=1)] = Field(
        description="'all' or a list of DOF names ux, uy, uz, rx, ry, rz")


class SpringSpec(Table):
    """[[springs]]: a spring-dashpot to ground (no node_j) or between two nodes."""

    node_i: NodeIndex = Field(description="a node index")
    node_j: Optional[NodeIndex] = Field(None, description="the second node; absent: a spring to ground")
    stiffness: SixStiffness = Field(SixStiffness(), description="stiffness per DOF {ux, uy, uz, rx, ry, rz}")
    damping: SixDamping = Field(SixDamping(), description="dashpot coefficient per DOF {ux, uy, uz, rx, ry, rz}")
    name: StrictStr = Field("", description="a label (e.g. the bearing it models)")


class MassSpec(Table):
    """[[masses]]: a lumped mass with rotary inertias about X, Y, Z."""

    node: NodeIndex = Field(description="a node index")
    mass: Q(u.MASS, ge=0, le=1e9) = Field(description="a mass (kg)")
    rotary_inertia: Annotated[list[Q(u.ROTARY_INERTIA, ge=0, le=1e12)], Field(min_length=3, max_length=3)] = Field(
        [0.0, 0.0, 0.0], description="rotary inertias about global X, Y, Z (kg m^2)")


class TrackLineSpec(Table):
    """[[track_lines]]: a rail line along a node chain in the direction of travel."""

    nodes: Annotated[list[NodeIndex], Field(min_length=2)] = Field(description="a chain of at least 2 node indices")
    start_abscissa: Optional[Length] = Field(
        None, description="track abscissa s of the first node (m); absent: its x coordinate")
    eccentricity: Length = Field(0.0, description="track centre offset from the beam axis along local y, + left (m)")
    height: Length = Field(0.0, description="track centre height above the beam axis along local z (m)")
    half_gauge: Q(u.LENGTH, gt=0, le=2.0) = Field(
        0.75, description="half the distance between the rails' contact points b0 (m)")
    name: StrictStr = Field("", description="a label")


class ModelFileSpec(Table):
    """A bridge model file: nodes, sections, elements, supports, springs, masses, track lines."""

    name: StrictStr = Field("", description="the bridge's name (absent: the file's stem)")
    nodes: Annotated[list[Annotated[list[Length], Field(min_length=3, max_length=3)]], Field(min_length=2)] = Field(
        description="a list of [x, y, z] node coordinates")
    sections: Annotated[dict[str, SectionSpec], Field(min_length=1)] = Field(description="[sections.<name>] tables")
    elements: Annotated[list[ElementGroup], Field(min_length=1)] = Field(description="[[elements]] groups")
    supports: list[SupportSpec] = Field([], description="[[supports]] tables")
    springs: list[SpringSpec] = Field([], description="[[springs]] tables")
    masses: list[MassSpec] = Field([], description="[[masses]] tables")
    track_lines: Annotated[list[TrackLineSpec], Field(min_length=1)] = Field(description="[[track_lines]] tables")
    damping: Optional[Damping] = Field(
        None, description="damping: a ratio (every mode up to the cut-off), or a [damping] table; "
                          "absent: undamped")
    spans: list[Annotated[list[Length], Field(min_length=2, max_length=2)]] = Field(
        [], description="deck spans as [x_start, x_end] along the track")
    lumped_mass: StrictBool = Field(False, description="true: lumped (diagonal) beam mass instead of consistent mass")


# ------------------------------------------------------------------------------------------ train
class TrainSpecTable(Table):
    """[train]: a library train (or a list for a sweep over trains), a formation of library
    vehicles, or a train file in the library's layout."""

    library: Optional[Annotated[list[StrictStr], BeforeValidator(lambda v: [v] if isinstance(v, str) else v),
                                Field(min_length=1)]] = Field(None, description="a library train name or a list")
    formation: Optional[Annotated[list[StrictStr], Field(min_length=1)]] = Field(
        None, description="a list of library vehicle names, front to rear")
    positions: Optional[list[NonNegativeLength]] = Field(
        None, description="leading end of each formation vehicle behind the train front (m); absent: "
                          "the vehicles coupled end to end")
    file: Optional[StrictStr] = Field(
        None, description="a train file (TOML, the library's layout), or a table of axle positions and loads "
                          "(.csv, .txt, .xlsx, .xlsm; docs/trains.md)")
    sheet: Optional[StrictStr] = Field(None, description="the sheet of an Excel axle table (absent: the first)")
    train: Optional[StrictStr] = Field(None, description="the train's name in the file")
    name: Optional[StrictStr] = Field(
        None, description="the train's name (formation or file; a library train keeps its own)")
    moving_forces: StrictBool = Field(
        False, description="true: replace every vehicle by its static axle loads as moving forces")


# ------------------------------------------------------------------------------------------ track
_Rail = Literal["both", "left", "right"]


class PiecewiseProfileSpec(Table):
    """[track.profile] kind = "piecewise_linear": points (x, z) joined by straight lines, every kink
    rounded by a parabolic transition (trainbridge.irregularity.PiecewiseLinearProfile)."""

    kind: Literal["piecewise_linear"] = Field(description='"piecewise_linear"')
    points: Annotated[list[Annotated[list[Length], Field(min_length=2, max_length=2)]], Field(min_length=2)] = Field(
        description="[[x, z], ...]: track abscissa and rail level (m), x increasing; flat beyond the first and last")
    rounding: Optional[Q(u.LENGTH, gt=0, le=1e4)] = Field(
        None, description="the length of the parabolic transition at every kink (m); or radius")
    radius: Optional[Q(u.LENGTH, gt=0, le=1e8)] = Field(
        None, description="the vertical-curve radius of every kink (m; transition length R x the change of slope)")
    rail: _Rail = Field("both",
                        description="the rail(s) the profile lifts: both (vertical), left or right (cross-level)")


class DefectSpec(Table):
    """[[track.defects]]: a local vertical rail defect (trainbridge.irregularity.DippedWeld, RailJoint)."""

    kind: Literal["dipped_weld", "rail_joint"] = Field(description="the defect")
    x: Length = Field(description="the track abscissa of the defect's centre, the weld or the joint (m)")
    depth: Q(u.LENGTH, gt=0, le=0.1) = Field(description="the depth of the dip (m, > 0)")
    length: Q(u.LENGTH, gt=0, le=100.0) = Field(description="the length of the dip (m), centred on x")
    rail: _Rail = Field("both", description="the rail(s) with the defect: both, left or right")
    shape: Optional[Literal["cosine", "angle", "double_cosine"]] = Field(
        None, description='rail_joint: "cosine" (default), "angle" (straight ramps, rounded kinks) or "double_cosine"')
    rounding: Optional[Q(u.LENGTH, gt=0, le=50.0)] = Field(
        None, description='rail_joint, shape = "angle": the rounding of its kinks (m; default length/10)')
    short_depth: Optional[Q(u.LENGTH, gt=0, le=0.1)] = Field(
        None, description='rail_joint, shape = "double_cosine": the depth of the short dip at the joint (m)')
    short_length: Optional[Q(u.LENGTH, gt=0, le=100.0)] = Field(
        None, description='rail_joint, shape = "double_cosine": the length of the short dip (m)')


def _profile_table(value: Any) -> Any:
    """A [track.profile] table is validated here, so that its errors name its own keys (pydantic
    would report the table against both alternatives, the file name first)."""
    if isinstance(value, dict):
        from trainbridge.scenario.errors import from_validation_error

        try:
            return PiecewiseProfileSpec.model_validate(value)
        except ValidationError as err:
            sub = from_validation_error("", err, PiecewiseProfileSpec)
            raise ValueError(f"{sub.key}: {sub.problem}" + (f"; expected {sub.expected}" if sub.expected else "")
                             ) from None
    return value


class TrackSpec(Table):
    """[track]: a random sample of a spectrum set, a measured profile, or none (smooth)."""

    spectrum: Optional[StrictStr] = Field(None, description="a spectrum set name such as 'german_low' or 'fra'")
    track_class: Optional[Any] = Field(None, alias="class", description="'low'/'high' (German) or 1-6 (FRA)")
    band: Optional[Any] = Field(None, description="[lambda_min, lambda_max] wavelengths or a band name")
    seed: Optional[Annotated[StrictInt, Field(ge=0)]] = Field(
        None, description="an integer seed >= 0 (the first of track.samples seeds)")
    samples: Optional[Annotated[StrictInt, Field(ge=1, le=100000)]] = Field(
        None, description="this many irregularity samples, seeds seed, seed + 1, ... (default 1): every speed and "
                          "train is run on each")
    seeds: Optional[Annotated[list[Annotated[StrictInt, Field(ge=0)]], Field(min_length=1, max_length=100000)]] = Field(
        None, description="the seeds of the irregularity samples, listed (instead of seed and samples)")
    dx: Optional[Q(u.LENGTH, gt=0, le=10.0)] = Field(
        None, description="the sample spacing along the track (m); absent: 0.25 for a spectrum sample, the "
                          "file's own spacing for a measured profile")
    components: Optional[list[Literal["vertical", "cross_level", "alignment", "gauge"]]] = Field(
        None, description="the irregularity components kept (default all four; the others are zero); with a "
                          "measured profile, the components the file holds (the others are zero, e.g. "
                          "['vertical'] for a file with x and vertical columns only)")
    profile: Optional[Annotated[StrictStr | PiecewiseProfileSpec, BeforeValidator(_profile_table)]] = Field(
        None, description="a measured profile CSV file, or a [track.profile] table (piecewise linear)")
    defects: list[DefectSpec] = Field(
        [], description="[[track.defects]] local rail defects, added to the profile or the spectrum sample")
    units: Optional[Literal["m", "mm", "cm", "um"]] = Field(
        None, description="the unit of the values in the profile CSV file (only with profile)")
    ramp: Optional[Q(u.LENGTH, ge=0, le=1000.0)] = Field(
        None, description="the irregularities fade in over the first metres each wheelset travels, so that the "
                          "vehicles start without a kick (m; default min(20 m, analysis.approach); at most the "
                          "approach; 0: off)")



# --------------------------------------------------------------------------------------- analysis
class SpeedRange(Table):
    start: Speed = Field(description="the first speed")
    stop: Speed = Field(description="the last speed (included when on the grid)")
    step: Speed = Field(description="the speed step")


class SpeedRangeKmh(Table):
    start: KMH = Field(description="the first speed in km/h")
    stop: KMH = Field(description="the last speed in km/h")
    step: KMH = Field(description="the speed step in km/h")


class TimeStepRule(Table):
    """dt = min(max_dt, max_travel / speed)."""

    max_travel: Q(u.LENGTH, gt=0, le=10.0) = Field(0.05, description="the longest travel per time step (m)")
    max_dt: Q(u.TIME, gt=0, le=0.1) = Field(1e-3, description="the longest time step (s)")


class NewmarkSpec(Table):
    """[analysis.newmark]: Newmark-beta / HHT-alpha parameters of both subsystems."""

    beta: Optional[Annotated[float, Field(gt=0, le=1, allow_inf_nan=False)]] = Field(
        None, description="Newmark beta; absent: 1/4, or (1 - alpha)^2/4 with alpha alone")
    gamma: Optional[Annotated[float, Field(ge=0.5, le=1.5, allow_inf_nan=False)]] = Field(
        None, description="Newmark gamma; absent: 1/2, or 1/2 - alpha with alpha alone")
    alpha: Annotated[float, Field(ge=-1.0 / 3.0, le=0.0, allow_inf_nan=False)] = Field(
        0.0, description="HHT alpha (0: plain Newmark)")


class ISIOptionsSpec(Table):
    """[analysis.isi] -> trainbridge.ISIOptions."""

    tolerance: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)] = Field(
        1e-4, description="on the relative change per pass of the dynamic wheel forces and of the deck motion "
                          "under the wheels (both must pass)")
    max_passes: Annotated[StrictInt, Field(ge=1, le=10000)] = Field(50, description="bridge passes at most")
    scheme: Literal["none", "relaxation", "aitken", "iqn-ils"] = Field(
        "iqn-ils", description="the acceleration of the iteration (none: the plain scheme of the paper)")
    relaxation: Annotated[float, Field(gt=0, le=2, allow_inf_nan=False)] = Field(
        0.5, description="omega of the constant scheme, the first omega of Aitken and of IQN-ILS's first pass")
    aitken_bounds: Optional[Annotated[list[Annotated[float, Field(gt=0, allow_inf_nan=False)]],
                                      Field(min_length=2, max_length=2)]] = Field(
        None, description="[low, high] clip of Aitken's omega, 0 < low < high; absent: [0.05, 1.5]")
    history: Annotated[StrictInt, Field(ge=1, le=1000)] = Field(
        12, description="passes kept by IQN-ILS for its least-squares Jacobian")
    initial_guess: Literal["rigid", "static"] = Field(
        "rigid", description="rigid: the vehicles on a rigid bridge (the paper); static: the deck motion under the "
                             "moving static wheel loads")
    on_failure: Literal["raise", "flag"] = Field(
        "raise", description="no convergence: raise an error (exit code 3), or flag the result and warn")
    divergence_passes: Annotated[StrictInt, Field(ge=1, le=1000)] = Field(
        4, description="this many consecutive growing residuals above 10 x the best one count as divergence")
    moving_masses: StrictBool = Field(
        False, description="move the wheelsets' rail-following inertia to the bridge side (needs analysis.modes "
                           "or the FE moving-mass pass; trainbridge.ISIOptions)")


class AnalysisSpec(Table):
    """[analysis]: speeds, time step, integrator, method and ISI options."""

    speed: Optional[Speed] = Field(None, description="one speed (m/s or e.g. '300 km/h')")
    speeds: Optional[Annotated[list[Speed], Field(min_length=1, max_length=10000)]] = Field(
        None, description="a list of speeds (m/s or with units)")
    speed_range: Optional[SpeedRange] = Field(
        None, description="speeds {start, stop, step} (m/s or with units), stop included when on the grid")
    speed_kmh: Optional[KMH] = Field(None, description="one speed in km/h (a plain number)")
    speeds_kmh: Optional[Annotated[list[KMH], Field(min_length=1, max_length=10000)]] = Field(
        None, description="a list of speeds in km/h (plain numbers)")
    speed_range_kmh: Optional[SpeedRangeKmh] = Field(
        None, description="speeds {start, stop, step} in km/h (plain numbers)")
    acceleration: Optional[Q(u.ACCELERATION, ge=-10.0, le=10.0)] = Field(
        None, description="the train accelerates (> 0) or brakes (< 0) at this rate (m/s^2 or with units) from "
                          "each case's speed, its initial speed (docs/variable-speed.md); absent or 0: constant speed")
    final_speed_kmh: Optional[KMH] = Field(
        None, description="with acceleration: the speed (km/h) at which the speed stops changing (absent when "
                          "braking: 0, the train stops -- it must still leave the bridge)")
    longitudinal_force: Literal["ignore", "include"] = Field(
        "ignore", description="with acceleration: include the bodies' inertia -m a at their CG height (pitch "
                              "moments that transfer load between the wheelsets); ignore: the speed changes only")
    dt: Optional[Q(u.TIME, gt=0, le=0.1)] = Field(
        None, description="a fixed time step (s); absent: the [analysis.time_step] rule")
    time_step: Optional[TimeStepRule] = Field(
        None, description="dt = min(max_dt, max_travel / speed); absent (and no dt): 0.05 m and 1 ms")
    newmark: NewmarkSpec = Field(NewmarkSpec(), description="the time integrator (absent: average acceleration)")
    method: Literal["auto", "isi", "coupled"] = Field(
        "auto", description="auto: coupled for our own FE bridge (a girder, a model file, bridge.matrices) with "
                            "vehicles that have DOFs, else isi (moving forces, analysis.modes, isi.moving_masses, "
                            "an external bridge); isi: the inter-system iteration; coupled: the fully coupled solver")
    modes: Optional[Annotated[StrictInt, Field(ge=1, le=100000)]] = Field(
        None, description="bridge by modal superposition of this many modes (method isi only); absent: the "
                          "full FE bridge")
    approach: Q(u.LENGTH, ge=0, le=1e4) = Field(
        50.0, description="the train front's distance before the bridge at t = 0 (m)")
    tail: Q(u.TIME, ge=0, le=100.0) = Field(
        1.0, description="time the run goes on after the last axle has left the bridge (s)")
    threads: Annotated[StrictInt, Field(ge=0, le=1024)] = Field(
        0, description="threads of the vehicle passes (0: all cores; a parallel sweep sets each worker's share)")
    isi: ISIOptionsSpec = Field(ISIOptionsSpec(), description="the [analysis.isi] options")
    max_memory: Optional[Annotated[int, BeforeValidator(_size)]] = Field(
        None, description="the memory a case may take, e.g. '64 GB' (default: the memory available when it "
                          "starts); run and sweep refuse a case whose estimate (trainbridge info) is larger")


SPEED_KEYS = ("speed", "speeds", "speed_range", "speed_kmh", "speeds_kmh", "speed_range_kmh")


# ----------------------------------------------------------------------------------------- output
#: The history groups of a results file ([output] channels; trainbridge.results.HISTORY_GROUPS).
HistoryGroup = Literal["deck", "wheel_forces", "contact", "vehicles", "iteration"]


def _record_choice(value: Any) -> Any:
    """[output] record: "deck", "none" or a list of node indices, checked here in full so that a
    wrong value gets one message (not one per member of the union)."""
    expected = 'expected "deck", "none" or a list of node indices'
    if isinstance(value, str):
        if value not in ("deck", "none"):
            raise ValueError(f"got {value!r}; {expected}")
        return value
    if not isinstance(value, list):
        raise ValueError(f"got {value!r}; {expected}")
    for k, node in enumerate(value):
        if isinstance(node, bool) or not isinstance(node, int) or node < 0:
            raise ValueError(f"entry {k} is {node!r}; expected a node index >= 0")
    return value


class OutputSpec(Table):
    """[output]: what is recorded and how the results are written."""

    record_nodes: list[NodeIndex] = Field(
        [], description="bridge nodes whose histories are recorded first (then those of record); an external "
                        "bridge's by their labels")
    record: Annotated[Literal["deck", "none"] | list[NodeIndex], BeforeValidator(_record_choice)] = Field(
        "deck", description="the bridge nodes recorded after record_nodes: \"deck\" every deck (track-line) node, "
                            "as the deck checks need; \"none\" no other node; or a list of nodes (the deck "
                            "checks then see only the deck nodes listed)")
    channels: Optional[list[HistoryGroup]] = Field(
        None, description="the history groups a results file keeps (absent: all): deck (record-node histories, "
                          "the deck checks), wheel_forces (running safety), contact (deck motion and rail "
                          "excitation under the wheels), vehicles (DOF histories and floor accelerations, comfort), "
                          "iteration (residuals per pass); a check whose group is left out is not evaluated")
    precision: Literal["float64", "float32"] = Field(
        "float64", description="storage precision of the histories: float64 keeps every bit, float32 halves the "
                               "file (7 significant digits; read back as float64)")
    compress: StrictBool = Field(
        False, description="zlib-compress the NetCDF variables (deflate the .npz): 0.4-0.7 of the size for an order "
                           "of magnitude more write time")
    histories: Literal["governing", "all", "none"] = Field(
        "governing", description="the cases whose histories `trainbridge sweep` writes as results files: the case "
                                 "that governs each check, every case, or none (the sweep dataset holds the peaks "
                                 "of every case)")
    history_speeds_kmh: list[KMH] = Field(
        [], description="speeds (km/h) whose cases a sweep writes as results files too, whatever histories says")
    floor_points: list[Annotated[list[Length], Field(min_length=2, max_length=2)]] = Field(
        [], description="car-body floor points [x, y] from the car-body CG (m, x forward, y left) whose "
                        "accelerations are recorded in every car")
    format: Literal["netcdf", "npz"] = Field(
        "netcdf", description="the results file format (.nc NetCDF4/HDF5 or .npz)")
    sections: list[Any] = Field(
        [], description="load-effect sections (docs/load_effects.md): track abscissae (m, snapped to the nearest "
                        "node), presets \"midspans\", \"supports\", \"reactions\", \"abutments\", or tables "
                        "{x, label, track_line (from 1)}: bending moment, shear, torsion and support reactions "
                        "per step into the results, with phi'_dyn and the EN 1991-2 6.4.6.5 check")
    load_effects: StrictBool = Field(
        False, description="true: the load effects of the presets midspans, supports and reactions (added to "
                           "sections)")
    directory: Optional[StrictStr] = Field(
        None, description="the results directory, relative to the scenario file: `trainbridge run` writes "
                          "<name>.nc and `trainbridge sweep` <name>-sweep/ there unless -o says otherwise "
                          "(absent: the working directory)")


# ----------------------------------------------------------------------------------------- checks
def _limit_fields() -> dict[str, Any]:
    """The [checks.limits] keys: one per overridable limit of the index registry, in its order,
    with the registry's dimension and description (trainbridge.indices.registry: an index and its
    limit are defined there once)."""
    from trainbridge.indices.registry import INDICES, limit_dimension

    return {i.limit_name: (Optional[Q(limit_dimension(i), gt=0)], Field(None, description=i.limit_text))
            for i in INDICES if i.limit_name}


#: [checks.limits]: overrides of the code's limits, by the names of trainbridge.indices
#: (LIMIT_NAMES), SI numbers or strings with a unit; its keys are those of the index registry.
LimitsSpec = create_model(
    "LimitsSpec", __base__=Table, __module__=__name__, **_limit_fields(),
    __doc__="""[checks.limits]: overrides of the code's limits, by the names of trainbridge.indices
    (LIMIT_NAMES), SI numbers or strings with a unit.""")


class ChecksSpec(Table):
    """[checks]: the code whose limits apply, the line speed, and limit overrides."""

    code: Literal["EN", "TB10621"] = Field(
        "EN", description="the threshold set: EN (EN 1990 A2, EN 14363) or TB10621 (TB 10621-2014, GB 5599-85)")
    line_speed: Optional[Speed] = Field(
        None, description="the line speed (m/s or with units): EN deck-twist limit, sweep checks up to 1.2 x it")
    line_speed_kmh: Optional[KMH] = Field(None, description="the line speed in km/h (a plain number)")
    limits: LimitsSpec = Field(LimitsSpec(), description="the [checks.limits] overrides")
    track_maintenance: Literal["careful", "standard"] = Field(
        "careful", description="EN 1991-2 6.4.5.2: carefully maintained track (Phi2) or standard maintenance "
                               "(Phi3), the dynamic factor the load effects are compared with")


# --------------------------------------------------------------------------------------- scenario
def _file_name(value: str) -> str:
    """A name that becomes part of file names (results, sweep directory): trainbridge._files's rule."""
    from trainbridge._files import MAX_NAME_BYTES, name_problem

    problem = name_problem(value)
    if problem is not None:
        raise ValueError(f"the name {value[:40]!r} {problem}; expected 1 to {MAX_NAME_BYTES} bytes of UTF-8 without "
                         "control characters or path separators, not starting with - or .")
    return value


class TrainRunSpec(Table):
    """[[trains]]: one of several trains, each on its own track line in its own direction
    (docs/meeting.md); the train itself is one of the [train] table's."""

    train: Optional[StrictStr] = Field(
        None, description="a train of the [train] table: one of its library names (absent: its first train)")
    name: Optional[StrictStr] = Field(None, description="a label for messages and results (absent: the train's name)")
    track_line: Annotated[StrictInt, Field(ge=1, le=1000)] = Field(
        1, description="the track line it runs on, counted from 1 (1: the girder's own track, 2...: "
                       "bridge.additional_tracks, or the lines of a model file in their order)")
    direction: Literal[1, -1] = Field(1, description="+1: towards increasing track abscissa; -1: against it")
    speed: Optional[Speed] = Field(None, description="its own constant speed (m/s or e.g. '250 km/h'); absent: the "
                                                     "case's speed of [analysis]")
    speed_kmh: Optional[KMH] = Field(None, description="its own constant speed in km/h (a plain number)")


class MeetingSpec(Table):
    """[meeting]: where the fronts of the [[trains]] are side by side (docs/meeting.md)."""

    points_m: Annotated[list[Length], Field(min_length=1, max_length=1000)] = Field(
        description="meeting points: track abscissae (m) where the train fronts are side by side at one instant; "
                    "one case per point (named 'meeting at <x> m')")


class ScenarioSpec(Table):
    """A whole scenario file."""

    # the name becomes part of results file names: the one rule of trainbridge._files.name_problem
    name: Optional[Annotated[StrictStr, AfterValidator(_file_name)]] = Field(
        None, description="a name of 1 to 200 bytes (UTF-8) without control characters, / or \\, not starting "
                          "with - or .")
    description: StrictStr = Field("", description="a line for summaries and results files")
    bridge: BridgeSpec = Field(description="a [bridge] table")
    train: TrainSpecTable = Field(description="a [train] table")
    track: TrackSpec = Field(TrackSpec(), description="a [track] table (absent: a smooth track)")
    analysis: AnalysisSpec = Field(description="an [analysis] table with the speed(s)")
    output: OutputSpec = Field(OutputSpec(), description="an [output] table")
    checks: ChecksSpec = Field(ChecksSpec(), description="a [checks] table")
    trains: Optional[Annotated[list[TrainRunSpec], Field(min_length=1, max_length=20)]] = Field(
        None, description="several trains at once, each on its own track line: [[trains]] tables (absent: the "
                          "[train] table's train alone on track 1)")
    meeting: Optional[MeetingSpec] = Field(
        None, description="a [meeting] table: the meeting points of the [[trains]] (absent: each train starts "
                          "the approach before its line)")


__all__ = ["ModelFileSpec", "ScenarioSpec"]
