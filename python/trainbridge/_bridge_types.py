"""The value types of a bridge model: sections, track lines, Newmark parameters, modes, the
response of a pass and a row of the damping table, with the checks of their values.

Re-exported by :mod:`trainbridge.bridge`, the module to import them from.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np

from trainbridge import _core
from trainbridge.errors import InputError

DOF_NAMES = ("ux", "uy", "uz", "rx", "ry", "rz")
DOF_INDEX = {name: k for k, name in enumerate(DOF_NAMES)}

# Plausible ranges (low, high, unit) of the section properties in SI units; the upper bounds and those
# of E, G, A, I, J are the scenario file's [bridge.section] ones. Wide enough for any structure
# (elastomer to steel and beyond, a wire to a 1000 m² caisson), narrow enough that the matrices stay
# within what double-precision solvers separate: a value of 1e-300 or 1e300 reached the eigen solver
# as a bare failure. The properties of SECTION_ZERO_ALLOWED may also be 0 (absent: no such mass, or
# Euler-Bernoulli bending for the shear areas).
SECTION_RANGES: dict[str, tuple[float, float, str]] = {
    "E": (1e3, 1e13, "Pa"), "G": (1e3, 1e13, "Pa"), "A": (1e-8, 1e3, "m²"),
    "Iy": (1e-16, 1e5, "m⁴"), "Iz": (1e-16, 1e5, "m⁴"), "J": (1e-16, 1e5, "m⁴"),
    "rho": (1e-2, 1e5, "kg/m³"), "polar_inertia": (1e-6, 1e9, "kg m²/m"), "added_mass": (1e-6, 1e6, "kg/m"),
    "added_polar_inertia": (1e-6, 1e9, "kg m²/m"), "shear_area_y": (1e-8, 1e3, "m²"),
    "shear_area_z": (1e-8, 1e3, "m²"),
}
SECTION_ZERO_ALLOWED = ("rho", "polar_inertia", "added_mass", "added_polar_inertia", "shear_area_y", "shear_area_z")


@dataclass(frozen=True)
class Section:
    """Beam cross-section, material and distributed masses (SI units).

    ``Iy`` bends about the element's local y axis (vertical bending of a horizontal girder),
    ``Iz`` about local z (lateral bending), ``J`` is the torsion constant. ``added_mass`` and
    ``added_polar_inertia`` describe superimposed dead load (ballast, track, barriers) with its own
    torsional inertia. Give ``shear_area_y``/``shear_area_z`` (or ``shear_factor``) for
    shear-deformable (Timoshenko) bending with rotary inertia.

    ``polar_inertia`` is the structural section's mass moment of inertia per length about the beam
    axis [kg m²/m]. **Give it.** When it is absent it is derived as ``rho·(Iy + Iz)`` (the polar
    second moment of area times the density), which is right only if ``rho`` is the material's
    density and ``Iy``, ``Iz`` are the real section's; a section whose ``A`` (and with it ``rho``)
    was chosen to give a mass per length gets a torsional inertia that can be several times too
    small, and with it a torsional frequency too high and a coupled run that does not converge.
    A bridge that uses such a section warns (:class:`trainbridge.TrainbridgeWarning`, a
    ``UserWarning``) with the value derived (:attr:`polar_inertia_note`).

    Every property must be a finite real number in :data:`SECTION_RANGES` (positive for ``E``,
    ``G``, ``A``, ``Iy``, ``Iz``, ``J``), with a positive mass and torsional mass inertia per
    length; anything else is an :class:`~trainbridge.InputError` naming the property and the value.
    """

    E: float
    A: float
    Iy: float
    Iz: float
    J: float
    rho: float
    G: float | None = None
    nu: float | None = None
    polar_inertia: float | None = None
    added_mass: float = 0.0
    added_polar_inertia: float = 0.0
    shear_area_y: float = 0.0
    shear_area_z: float = 0.0
    name: str = ""

    def __post_init__(self):
        label = f"section {self.name!r}" if self.name else "section"
        if not isinstance(self.name, str):
            raise InputError(f"section name: expected a string, got {self.name!r}")
        optional = ("G", "nu", "polar_inertia")
        for key in ("E", "A", "Iy", "Iz", "J", "rho", "added_mass", "added_polar_inertia", "shear_area_y",
                    "shear_area_z") + optional:
            value = getattr(self, key)
            if value is None and key in optional:
                continue
            # numpy scalars are numbers too; a bool or a string is a mistake, not 1.0 or a value to parse
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise InputError(f"{label}: {key} must be a number, got {value!r}")
            object.__setattr__(self, key, float(value))
        if self.G is None:
            if self.nu is None:
                raise InputError(f"{label}: give the shear modulus G or Poisson's ratio nu")
            if not (-1.0 < self.nu < 0.5):
                raise InputError(f"{label}: nu must lie in (-1, 0.5), got {self.nu}")
            if math.isfinite(self.E):
                object.__setattr__(self, "G", self.E / (2.0 * (1.0 + self.nu)))
        for key in ("E", "G", "A", "Iy", "Iz", "J"):
            value = getattr(self, key)
            if not (math.isfinite(value) and value > 0):
                raise InputError(f"{label}: {key} must be a positive finite number, got {value!r}")
        for key in ("rho", "added_mass", "added_polar_inertia", "shear_area_y", "shear_area_z", "polar_inertia"):
            value = getattr(self, key)
            if value is not None and not (math.isfinite(value) and value >= 0):
                raise InputError(f"{label}: {key} must be >= 0 and finite, got {value!r}")
        for key, (low, high, unit) in SECTION_RANGES.items():
            value = getattr(self, key)
            if value is not None and not (low <= value <= high) and not (value == 0 and key in SECTION_ZERO_ALLOWED):
                derived = " (from E and nu)" if key == "G" and self.nu is not None else ""
                raise InputError(f"{label}: {key} = {value:g} {unit}{derived} is outside the plausible range "
                                 f"[{low:g}, {high:g}] {unit}; is it in SI units?")
        if self.mass_per_length <= 0:
            raise InputError(f"{label}: mass per length rho*A + added_mass must be > 0, got rho = {self.rho:g} "
                             f"kg/m³, A = {self.A:g} m², added_mass = {self.added_mass:g} kg/m")
        if self.polar_inertia_per_length <= 0:
            how = (f"polar_inertia = {self.polar_inertia:g}" if self.polar_inertia is not None
                   else f"derived rho (Iy + Iz) with rho = {self.rho:g} kg/m³")
            raise InputError(f"{label}: the torsional mass inertia per length must be > 0, got {how} and "
                             f"added_polar_inertia = {self.added_polar_inertia:g} kg m²/m; give polar_inertia")

    @property
    def mass_per_length(self) -> float:
        """Total mass per length [kg/m]."""
        return self.rho * self.A + self.added_mass

    @property
    def polar_inertia_per_length(self) -> float:
        """Total mass moment of inertia per length about the axis [kg m²/m]."""
        own = self.rho * (self.Iy + self.Iz) if self.polar_inertia is None else self.polar_inertia
        return own + self.added_polar_inertia

    @property
    def polar_inertia_note(self) -> str | None:
        """How the torsional mass inertia was derived, with its value, when ``polar_inertia`` is not
        given (None when it is): the text of the warning a bridge gives for this section."""
        if self.polar_inertia is not None:
            return None
        label = f"section {self.name!r}" if self.name else "section"
        own = self.rho * (self.Iy + self.Iz)
        note = (f"{label}: polar_inertia not given: the torsional mass inertia is derived as rho (Iy + Iz) = "
                f"{self.rho:g} kg/m³ × ({self.Iy:g} + {self.Iz:g}) m⁴ = {own:.4g} kg m²/m, right only if rho is "
                f"the material density and Iy, Iz the real section's (rho A = {self.rho * self.A:.4g} kg/m)")
        if self.added_mass > 0 and self.added_polar_inertia == 0:
            note += f"; the added mass {self.added_mass:g} kg/m carries no torsional inertia (added_polar_inertia = 0)"
        return note + "; give polar_inertia (and added_polar_inertia) to state them"

    def timoshenko(self, shear_factor: float) -> "Section":
        """The same section with shear areas ``shear_factor·A`` in both bending planes."""
        if not (0 < shear_factor <= 1.5):
            raise InputError(f"shear_factor must lie in (0, 1.5], got {shear_factor}")
        return replace(self, shear_area_y=shear_factor * self.A, shear_area_z=shear_factor * self.A)


def core_section(section: Section) -> _core.bridge.SectionProperties:
    """The compiled core's record of ``section`` (an absent polar_inertia as -1: derived there)."""
    s = _core.bridge.SectionProperties()
    s.E, s.G, s.A, s.rho = section.E, section.G, section.A, section.rho
    s.Iy, s.Iz, s.J = section.Iy, section.Iz, section.J
    s.polar_inertia = -1.0 if section.polar_inertia is None else section.polar_inertia
    s.added_mass, s.added_polar_inertia = section.added_mass, section.added_polar_inertia
    s.shear_area_y, s.shear_area_z, s.name = section.shear_area_y, section.shear_area_z, section.name
    return s


class Spring(NamedTuple):
    """A spring-dashpot of :meth:`Bridge.add_spring` (:attr:`Bridge.springs`)."""

    node_i: int
    node_j: int  # -1: to ground
    stiffness: np.ndarray  # (6,) ux..rz [N/m, N m/rad]
    damping: np.ndarray  # (6,) [N s/m, N m s/rad]
    name: str


class PointMass(NamedTuple):
    """A lumped mass of :meth:`Bridge.add_mass` (:attr:`Bridge.point_masses`)."""

    node: int
    mass: float  # [kg]
    rotary_inertia: np.ndarray  # (3,) about global X, Y, Z [kg m²]


TRACK_INTERPOLATIONS = ("hermite", "linear")


@dataclass(frozen=True)
class TrackLine:
    """A rail line along a chain of nodes, in the direction of travel.

    ``interpolation`` says how the deck motion is interpolated between two track nodes:
    ``"hermite"`` (the beam's cubic shape functions; needs the rotations ry, rz at the nodes) or
    ``"linear"`` (translations and roll linear between the nodes, the chord's slope, no curvature
    within a segment: for imported decks whose nodes have no rotational DOFs, e.g. solid or shell
    meshes). The wheel loads are distributed by the transpose of the same rule.
    """

    nodes: tuple[int, ...]
    start_abscissa: float = 0.0
    eccentricity: float = 0.0
    height: float = 0.0
    half_gauge: float = 0.75
    name: str = ""
    interpolation: str = "hermite"

    def __post_init__(self):
        if self.interpolation not in TRACK_INTERPOLATIONS:
            raise InputError(f"track line {self.name!r}: interpolation must be one of {TRACK_INTERPOLATIONS}, "
                             f"got {self.interpolation!r}")


@dataclass(frozen=True)
class Newmark:
    """Newmark-β / HHT-α parameters. ``Newmark.hht(alpha)`` gives the dissipative HHT set."""

    beta: float = 0.25
    gamma: float = 0.5
    alpha: float = 0.0

    @classmethod
    def hht(cls, alpha: float) -> "Newmark":
        if not (-1.0 / 3.0 <= alpha <= 0.0):
            raise InputError(f"HHT alpha must lie in [-1/3, 0], got {alpha}")
        return cls(beta=(1.0 - alpha) ** 2 / 4.0, gamma=0.5 - alpha, alpha=alpha)


@dataclass(frozen=True)
class Modes:
    """Natural modes: frequencies [Hz], mass-normalised shapes over the free DOFs, and hints."""

    frequencies: np.ndarray
    shapes: np.ndarray
    component_energy: np.ndarray  # (n_modes, 6) kinetic-energy share per DOF component

    @property
    def kinds(self) -> list[str]:
        """Mode type hints from the dominant kinetic energy: vertical, lateral, torsional, longitudinal.

        Bending about local y moves uz and ry, lateral bending uy and rz, torsion rx; the label is
        taken from the largest of (ux), (uy + rz), (uz + ry), (rx) in the global axes.
        """
        return mode_kinds(self.component_energy)


def mode_kinds(component_energy) -> list[str]:
    """The kind of each mode from its (n_modes, 6) kinetic-energy shares (:attr:`Modes.kinds`)."""
    e = np.asarray(component_energy).reshape(-1, 6)
    groups = np.stack([e[:, 0], e[:, 1] + e[:, 5], e[:, 2] + e[:, 4], e[:, 3]], axis=1)
    names = np.array(["longitudinal", "lateral", "vertical", "torsional"])
    return list(names[np.argmax(groups, axis=1)])


@dataclass
class BridgeResponse:
    """Result of a bridge pass on the time grid ``time`` (n_samples,)."""

    time: np.ndarray
    contact_motion: np.ndarray  # (n_samples, n_contacts, 9)
    record_nodes: list[int] = field(default_factory=list)
    node_displacement: np.ndarray | None = None  # (n_samples, n_record, 6)
    node_velocity: np.ndarray | None = None
    node_acceleration: np.ndarray | None = None
    reaction_nodes: list[int] = field(default_factory=list)
    reactions: np.ndarray | None = None  # (n_samples, n_reaction, 6)

    CHANNELS = ("z", "z_dot", "z_ddot", "roll", "roll_dot", "roll_ddot", "y", "y_dot", "y_ddot")

    def contact(self, channel: str) -> np.ndarray:
        """One deck-motion channel at every contact, (n_samples, n_contacts)."""
        try:
            k = self.CHANNELS.index(channel)
        except ValueError:
            raise InputError(f"unknown deck channel {channel!r}; expected one of {self.CHANNELS}") from None
        return self.contact_motion[:, :, k]


def is_real(value) -> bool:
    """A real number (numpy scalars included), not a bool or a string."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def rayleigh_coefficients(f1: float, zeta1: float, f2: float, zeta2: float) -> tuple[float, float]:
    """(a_m, a_k) of C = a_m M + a_k K giving ratio zeta_i at frequency f_i [Hz] (i = 1, 2).

    From zeta(omega) = a_m / (2 omega) + a_k omega / 2 at the two circular frequencies.
    """
    w1, w2 = 2 * math.pi * f1, 2 * math.pi * f2
    a = np.array([[1 / (2 * w1), w1 / 2], [1 / (2 * w2), w2 / 2]])
    am, ak = np.linalg.solve(a, [zeta1, zeta2])
    if am < 0 or ak < 0:
        raise InputError(f"Rayleigh damping from ({f1} Hz, {zeta1}) and ({f2} Hz, {zeta2}) gives a negative "
                         f"coefficient (a_m={am:.3g}, a_k={ak:.3g}); choose other frequencies or ratios")
    return float(am), float(ak)


class DampingRow(NamedTuple):
    """A row of :meth:`Bridge.damping_table`."""

    mode: int  # from 1
    frequency: float  # [Hz]
    kind: str  # the mode's kind (Modes.kinds)
    ratio: float  # damping ratio (fraction)
