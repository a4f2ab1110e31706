#pragma once
// Parametric model generators used by the C++ tests and benchmarks (the Python layer has its own
// builder, Bridge.girder): long multi-span girders and refined 3D ladder frames, to any size.
#include "trainbridge/bridge/bridge_spec.hpp"

namespace trainbridge::bridge {

// The 32 m PC box girder of the ICE3 train-bridge data set (data/trains/ice3.toml's sources R1, R2: E 3.45e10 Pa, rho 2500, nu 0.2,
// A 8.8889 m2, Iy 10.947 m4, Iz 86.216 m4, J 22.65 m4).
SectionProperties box_girder_section();

// n_spans simply supported spans (continuous = false) or one continuous girder, each span with
// elements_per_span elements, fork supports, one track line on the axis.
BridgeSpec make_girder(int n_spans, double span, int elements_per_span, const SectionProperties& section,
                       bool continuous = false);

// Two longitudinal girders 2 * half_width apart joined by a cross-beam at every node, simply
// supported at both ends of every span: a 3D frame with real fill in its factor.
BridgeSpec make_ladder_frame(int n_spans, double span, int elements_per_span, double half_width,
                             const SectionProperties& girder, const SectionProperties& cross_beam);

}  // namespace trainbridge::bridge
