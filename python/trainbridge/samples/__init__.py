"""Sample bridge models: the girders the examples, the tests and the documentation use.

Each function builds a fresh :class:`trainbridge.Bridge` (change it freely: nothing is shared
between calls). The numbers and where they come from are in each docstring and, with the
closed-form frequencies they give, in ``docs/samples.md``:

- :func:`box_girder_3x32`: three simply supported 32 m PC box girders of the ICE3 train-bridge
  data set (the bridge of ``examples/scenarios/box_girder_ice3.toml``);
- :func:`biggs_beam` (with :func:`biggs_sprung_mass`): the 25 m beam and the moving sprung mass of
  Biggs (1964) and Yang & Yau (1997) (``examples/scenarios/biggs_sprung_mass.toml``);
- :func:`hslm_slab_15m`: the 15 m reinforced-concrete slab swept by the HSLM-A trains
  (``examples/scenarios/hslm_15m.toml``);
- :func:`fryba_beam_32m`: a 32 m beam for moving-force checks against Frýba's closed form;
- :mod:`trainbridge.samples.opensees_box_girder`: the box girder as an OpenSeesPy model.

The bundled scenario files describe the same bridges in TOML; ``tests/test_samples.py`` checks
that each sample is the bridge its scenario file builds.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from trainbridge import Bridge, Train

# The 32 m PC box section of R1 (the public MATLAB "ICE train" script of the ICE3 train-bridge
# data set, see trainbridge/data/trains/ice3.toml): SI units.
BOX_E, BOX_NU, BOX_RHO = 3.45e10, 0.2, 2500.0  # Pa, -, kg/m³
BOX_A, BOX_IY, BOX_IZ, BOX_J = 8.8889, 10.947, 86.216, 22.65  # m², m⁴ (vertical, lateral bending), m⁴
BOX_BALLAST = 12_000.0  # kg/m superimposed dead load: brings f1 from 6.3 Hz (girder alone) to R1's 5.1 Hz
BOX_TRACK_ECCENTRICITY, BOX_TRACK_HEIGHT, BOX_HALF_GAUGE = 2.5, 1.14 + 0.5, 0.75  # m


def box_girder_3x32(elements_per_span: int = 10, damping="rayleigh:0.02",
                    name: str = "3 x 32 m box girders") -> Bridge:
    """Three simply supported 32 m prestressed-concrete box girders (each span on its own bearings).

    Source R1, the public MATLAB "ICE train" script of the ICE3 train-bridge data set
    (``trainbridge/data/trains/ice3.toml`` lists it with the train): E = 34.5 GPa, ν = 0.2,
    ρ = 2500 kg/m³, A = 8.8889 m², Iy = 10.947 m⁴ (vertical bending), Iz = 86.216 m⁴ (lateral),
    J = 22.65 m⁴; track 2.5 m off the girder axis and 1.14 m (axis to deck) + 0.5 m (track) above
    it; Rayleigh damping, 2 % at the first two vertical modes. R1's 32 m span has f1 = 5.12 Hz,
    which the girder alone (ρA = 22.2 t/m: 6.3 Hz) does not give: 12 t/m of superimposed dead load
    (ballast and track) is added, with its torsional inertia 12 t/m × (2.5 m)² = 75 000 kg m²/m
    (the load taken at the track's eccentricity), so f1 = π/(2L²)·√(EI/m) = 5.10 Hz. The girder's
    own torsional inertia is stated as ρ(Iy + Iz) = 242 907.5 kg m²/m. Half gauge 0.75 m.

    This is the bridge of ``examples/scenarios/box_girder_ice3.toml`` (10 elements per span).

    - ``elements_per_span``: beam elements per span (the examples use 10 or 16);
    - ``damping``: as :meth:`trainbridge.Bridge.girder` takes it, e.g. ``0.02`` for 2 % in every
      mode up to the EN cut-off, or ``None``.
    """
    from trainbridge import Bridge, Section

    section = Section(E=BOX_E, nu=BOX_NU, A=BOX_A, Iy=BOX_IY, Iz=BOX_IZ, J=BOX_J, rho=BOX_RHO,
                      polar_inertia=BOX_RHO * (BOX_IY + BOX_IZ), added_mass=BOX_BALLAST,
                      added_polar_inertia=BOX_BALLAST * BOX_TRACK_ECCENTRICITY**2, name="32 m PC box")
    return Bridge.girder([32.0, 32.0, 32.0], elements_per_span, section, track_eccentricity=BOX_TRACK_ECCENTRICITY,
                         track_height=BOX_TRACK_HEIGHT, half_gauge=BOX_HALF_GAUGE, damping=damping, name=name)


# Biggs, Introduction to Structural Dynamics (1964), p. 322, and Yang & Yau, J. Struct. Eng.
# 123(11) (1997): L = 25 m, E = 2.87 GPa, I = 2.90 m⁴, mu = 2303 kg/m; m_v = 5750 kg, k_v = 1595 kN/m.
BIGGS_L, BIGGS_E, BIGGS_I, BIGGS_MU = 25.0, 2.87e9, 2.90, 2303.0
BIGGS_SPRUNG_MASS, BIGGS_STIFFNESS = 5750.0, 1.595e6


def biggs_beam(elements: int = 40, damping: float | None = None) -> Bridge:
    """The 25 m simply supported beam of the moving sprung-mass example of Biggs (Introduction to
    Structural Dynamics, 1964, p. 322) and Yang & Yau (J. Struct. Eng. 123(11), 1997):
    L = 25 m, E = 2.87 GPa, I = 2.90 m⁴, μ = 2303 kg/m (ρ = 1000 kg/m³, A = 2.303 m²), no damping.

    Not in the source (a 3-D beam needs them; a centred vertical load does not excite them):
    Iz = 29.0 m⁴, J = 2.90 m⁴, ν = 0.25, torsional inertia ρ(Iy + Iz). This is the bridge of
    ``examples/scenarios/biggs_sprung_mass.toml`` (40 elements).

    - ``elements``: beam elements over the span;
    - ``damping``: a Rayleigh damping ratio at the first two vertical modes, or None (undamped).
    """
    from trainbridge import Bridge, Section

    rho = 1000.0
    section = Section(E=BIGGS_E, nu=0.25, A=BIGGS_MU / rho, Iy=BIGGS_I, Iz=10 * BIGGS_I, J=BIGGS_I, rho=rho,
                      polar_inertia=rho * (BIGGS_I + 10 * BIGGS_I), name="Biggs beam")
    return Bridge.girder([BIGGS_L], elements, section, damping=None if damping is None else f"rayleigh:{damping}",
                         name="Biggs 25 m beam")


def biggs_sprung_mass() -> Train:
    """The moving sprung mass of :func:`biggs_beam`'s example: 5750 kg on a 1595 kN/m spring, no
    damping and no unsprung mass (Biggs 1964, p. 322; Yang & Yau 1997), as one train of one
    vehicle (the train ``biggs`` of ``examples/scenarios/biggs_vehicle.toml``). The example's speed
    is 100 km/h."""
    from trainbridge import Train, Vehicle

    vehicle = Vehicle.sprung_masses(offsets=[0.0], sprung_mass=BIGGS_SPRUNG_MASS, stiffness=BIGGS_STIFFNESS,
                                    damping=0.0, unsprung_mass=0.0, name="Biggs sprung mass")
    return Train([vehicle])


# A representative 15 m slab deck (not a published one): 8.0 m wide, 0.85 m deep, C35/45.
SLAB_E, SLAB_RHO, SLAB_BALLAST = 34e9, 2500.0, 6300.0  # Pa, kg/m³, kg/m
SLAB_A, SLAB_IY, SLAB_IZ, SLAB_J = 6.8, 0.40942, 36.267, 1.5231  # m², m⁴


def hslm_slab_15m(elements_per_span: int = 20, damping=0.0185) -> Bridge:
    """A 15 m simply supported reinforced-concrete slab deck for the HSLM-A checks of EN 1991-2 6.4.6
    (a representative deck, not a published one).

    Slab 8.0 m wide × 0.85 m deep, C35/45: E = 34 GPa (EN 1992-1-1 Table 3.1, Ecm), ρ = 2500 kg/m³,
    A = 6.8 m², Iy = 8.0 × 0.85³/12 = 0.40942 m⁴, Iz = 0.85 × 8.0³/12 = 36.267 m⁴,
    J = 0.31 × 8.0 × 0.85³ = 1.5231 m⁴ (thin-rectangle torsion constant, b/t = 9.4); ballast and
    track 6.3 t/m (0.5 m × 7.0 m × 1800 kg/m³), without torsional inertia; the slab's own
    ρ(Iy + Iz). 23.3 t/m in all: f1 = π/(2L²)·√(EI/m) = 5.40 Hz, inside the EN 1991-2 Figure 6.10
    range for 15 m. Damping 1.85 % = 1.5 + 0.07 (20 − L) %, the EN 1991-2 Table 6.6 lower bound for
    reinforced concrete, in every mode up to the EN cut-off. Track on the axis.

    This is the bridge of ``examples/scenarios/hslm_15m.toml`` (20 elements).
    """
    from trainbridge import Bridge, Section

    section = Section(E=SLAB_E, nu=0.2, A=SLAB_A, Iy=SLAB_IY, Iz=SLAB_IZ, J=SLAB_J, rho=SLAB_RHO,
                      polar_inertia=SLAB_RHO * (SLAB_IY + SLAB_IZ), added_mass=SLAB_BALLAST, added_polar_inertia=0.0,
                      name="RC slab 8.0 x 0.85 m")
    return Bridge.girder([15.0], elements_per_span, section, damping=damping, name="15 m RC slab")


# The moving-force problem of Frýba (Vibration of Solids and Structures under Moving Loads, 3rd ed.,
# 1999, ch. 1) on a 32 m span: EI = 3.45e10 × 10.947 N m², mu = 3.4e4 kg/m (a load P = 1.5e5 N).
FRYBA_L, FRYBA_E, FRYBA_IY, FRYBA_MU = 32.0, 3.45e10, 10.947, 3.4e4


def fryba_beam_32m(elements: int = 40, **girder_options) -> Bridge:
    """A 32 m simply supported beam for a moving force against Frýba's closed form (Vibration of
    Solids and Structures under Moving Loads, 3rd ed., 1999, ch. 1): EI = 3.45e10 × 10.947 N m²,
    μ = 3.4e4 kg/m (ρ = 2500 kg/m³, A = 13.6 m²), with the box girder's vertical inertia and a mass
    near that of the ballasted box (f1 = 5.12 Hz, R1's 32 m span); lateral Iz = 8 Iy, J = 2 Iy,
    ν = 0.2, torsional inertia ρ(Iy + Iz) (only the torsion and lateral checks read them).

    ``girder_options`` go to :meth:`trainbridge.Bridge.girder` (e.g. ``damping``,
    ``track_eccentricity``); undamped unless ``damping`` is given.
    """
    from trainbridge import Bridge, Section

    section = Section(E=FRYBA_E, nu=0.2, A=FRYBA_MU / 2500.0, Iy=FRYBA_IY, Iz=8 * FRYBA_IY, J=2 * FRYBA_IY, rho=2500.0,
                      polar_inertia=2500.0 * (FRYBA_IY + 8 * FRYBA_IY), name="beam")
    return Bridge.girder([FRYBA_L], elements, section, **girder_options)


__all__ = ["biggs_beam", "biggs_sprung_mass", "box_girder_3x32", "fryba_beam_32m", "hslm_slab_15m"]
