"""The 3 x 32 m box girder of :func:`trainbridge.samples.box_girder_3x32` as an OpenSeesPy model,
built with OpenSees' own elements: the model of the external-bridge examples
(``examples/external/``, docs/external-bridges.md) and of their tests.

:func:`build` builds it in the OpenSees domain (openseespy is imported then; the ``opensees``
extra installs it); ``examples/external/box_girder_model.py`` is the script that calls it, which
``trainbridge.external.OpenSeesBridge("box_girder_model.py")`` runs. Units SI, axes of
docs/conventions.md (X along the track, Z up, Y left). The numbers are those of the sample
(docs/samples.md), read from :mod:`trainbridge.samples`.

Model:
- one ``elasticBeamColumn`` per element (E = 34.5 GPa, G = E / 2.4, A = 8.8889 m^2,
  Iy = 10.947 m^4 vertical bending, Iz = 86.216 m^4 lateral bending, J = 22.65 m^4), local z = global
  Z (``geomTransf Linear`` with vecxz = (0, 0, 1)), consistent mass ``-cMass``;
- the 12 t/m of ballast is added to the element mass per length;
- OpenSees' consistent beam mass (3.7.1) carries a torsional inertia of ``m J / A`` per length
  (87.2 t m^2/m here), about a quarter of this girder's polar inertia (section rho (Iy + Iz) =
  242.9 t m^2/m plus 75 t m^2/m of ballast). What it lacks is added in one of two ways:
  ``torsional_inertia="lumped"`` (default): as nodal rotary mass about X (``mass`` command, the
  tributary length of each node); ``"companion"``: on a second ``elasticBeamColumn`` on the same
  nodes with no stiffness to speak of (E = 1e-6 Pa) whose J / A gives the missing part with the
  consistent (linear-shape) torsional mass pattern of trainbridge's own beam — the exact twin of
  ``trainbridge.Bridge.girder``, but every OpenSees time step costs about twice as much, as
  OpenSees' cost per step grows with the number of elements;
- every span on its own end nodes, fork supports: ux, uy, uz, rx fixed at the start, uy, uz, rx at
  the end (the same supports as ``trainbridge.Bridge.girder``);
- Rayleigh damping 2 % at f1 and 4 f1 of the simply supported span (closed form; the first two
  distinct vertical frequencies), ``rayleigh(a_m, a_k, 0, 0)``.

Node tags: span k (1, 2, 3), node j (0 ... elements_per_span) along it: ``100 k + j``.
"""

from __future__ import annotations

import math

from trainbridge import samples

E, NU = samples.BOX_E, samples.BOX_NU
AREA, I_VERTICAL, I_LATERAL, TORSION = samples.BOX_A, samples.BOX_IY, samples.BOX_IZ, samples.BOX_J
RHO, BALLAST_MASS = samples.BOX_RHO, samples.BOX_BALLAST  # kg/m3, kg/m
BALLAST_POLAR = samples.BOX_BALLAST * samples.BOX_TRACK_ECCENTRICITY**2  # kg m2/m (75 000)
SPANS = (32.0, 32.0, 32.0)
DAMPING_RATIO = 0.02
TRACK_ECCENTRICITY, TRACK_HEIGHT = samples.BOX_TRACK_ECCENTRICITY, samples.BOX_TRACK_HEIGHT
HALF_GAUGE = samples.BOX_HALF_GAUGE
# 1e-6 Pa: the companion element's stiffness is ~1e-17 of the girder's, far below rounding
COMPANION_MODULUS = 1e-6


def node_tag(span: int, j: int) -> int:
    """Tag of node ``j`` along span ``span`` (both from 0)."""
    return 100 * (span + 1) + j


def deck_nodes(elements_per_span: int = 16) -> list[int]:
    """Every deck node tag in the direction of travel (the coincident end nodes at a pier both)."""
    return [node_tag(k, j) for k in range(len(SPANS)) for j in range(elements_per_span + 1)]


def mass_per_length() -> float:
    return RHO * AREA + BALLAST_MASS


def polar_inertia_per_length() -> float:
    return RHO * (I_VERTICAL + I_LATERAL) + BALLAST_POLAR


def rayleigh_coefficients() -> tuple[float, float]:
    """(a_m, a_k) for 2 % at f1 and f2 = 4 f1 of one simply supported span (Euler-Bernoulli)."""
    f1 = math.pi / (2 * SPANS[0] ** 2) * math.sqrt(E * I_VERTICAL / mass_per_length())
    w1, w2 = 2 * math.pi * f1, 2 * math.pi * 4 * f1
    a_m = 2 * DAMPING_RATIO * w1 * w2 / (w1 + w2)
    a_k = 2 * DAMPING_RATIO / (w1 + w2)
    return a_m, a_k


def build(elements_per_span: int = 16, ops=None, damping: bool = True, torsional_inertia: str = "lumped") -> list[int]:
    """Build the model in the OpenSees domain (wiped first); returns the deck node tags."""
    if torsional_inertia not in ("lumped", "companion"):
        raise ValueError(f"torsional_inertia: expected 'lumped' or 'companion', got {torsional_inertia!r}")
    if ops is None:
        import openseespy.opensees as ops
    ops.wipe()
    ops.model("basic", "-ndm", 3, "-ndf", 6)
    shear_modulus = E / (2 * (1 + NU))
    companion = torsional_inertia == "companion"
    girder_mass = RHO * AREA if companion else mass_per_length()
    # the polar inertia per length the beam element lacks
    missing_polar = polar_inertia_per_length() - girder_mass * TORSION / AREA
    # the companion (A2 = 1) carries the ballast, its J2 makes m2 J2 / A2 the missing part
    companion_j = missing_polar / BALLAST_MASS
    ops.geomTransf("Linear", 1, 0.0, 0.0, 1.0)
    element = 0
    x0 = 0.0
    for k, length in enumerate(SPANS):
        for j in range(elements_per_span + 1):
            ops.node(node_tag(k, j), x0 + length * j / elements_per_span, 0.0, 0.0)
        for j in range(elements_per_span):
            i_node, j_node = node_tag(k, j), node_tag(k, j + 1)
            element += 1
            ops.element("elasticBeamColumn", element, i_node, j_node, AREA, E, shear_modulus, TORSION, I_VERTICAL,
                        I_LATERAL, 1, "-mass", girder_mass, "-cMass")
            if companion:
                element += 1
                ops.element("elasticBeamColumn", element, i_node, j_node, 1.0, COMPANION_MODULUS, COMPANION_MODULUS,
                            companion_j, 1.0, 1.0, 1, "-mass", BALLAST_MASS, "-cMass")
        if not companion:
            element_length = length / elements_per_span
            for j in range(elements_per_span + 1):
                tributary = element_length / 2 if j in (0, elements_per_span) else element_length
                ops.mass(node_tag(k, j), 0.0, 0.0, 0.0, missing_polar * tributary, 0.0, 0.0)
        ops.fix(node_tag(k, 0), 1, 1, 1, 1, 0, 0)
        ops.fix(node_tag(k, elements_per_span), 0, 1, 1, 1, 0, 0)
        x0 += length
    if damping:
        a_m, a_k = rayleigh_coefficients()
        ops.rayleigh(a_m, a_k, 0.0, 0.0)
    return deck_nodes(elements_per_span)

