#pragma once
// Plain input description of a bridge FE model.  The Python builder fills it; the
// core validates it once and builds an immutable BridgeModel from it.
#include <array>
#include <string>
#include <vector>

namespace trainbridge::bridge {

// Beam cross-section with its material and distributed masses.
struct SectionProperties {
  double E = 0.0;    // Young's modulus [Pa]
  double G = 0.0;    // shear modulus [Pa]
  double A = 0.0;    // area [m^2]
  double Iy = 0.0;   // second moment about local y (vertical bending of a girder) [m^4]
  double Iz = 0.0;   // second moment about local z (lateral bending) [m^4]
  double J = 0.0;    // torsion constant [m^4]
  double rho = 0.0;  // density of the structural material [kg/m^3]
  // Mass moment of inertia per length of the structural section about the beam axis [kg m^2/m];
  // a negative value means "rho * (Iy + Iz)" (a solid section's polar moment).
  double polar_inertia = -1.0;
  double added_mass = 0.0;           // superimposed dead load per length (ballast, track) [kg/m]
  double added_polar_inertia = 0.0;  // its mass moment of inertia per length about the axis [kg m^2/m]
  // Shear areas for the Timoshenko option; 0 gives Euler-Bernoulli bending in that plane.
  double shear_area_y = 0.0;  // for bending in the local x-y plane
  double shear_area_z = 0.0;  // for bending in the local x-z plane
  std::string name;
};

// A beam element, or with section = deck_segment a *deck segment*: an element that exists only for
// the track-line geometry and the contact kinematics (local frame, length) and adds no stiffness and
// no mass; models imported from another FE program carry their K and M in the imported matrices.
inline constexpr int deck_segment = -1;

struct BeamElementSpec {
  int node_i = -1;
  int node_j = -1;
  int section = deck_segment;
  std::array<double, 3> up{0.0, 0.0, 0.0};  // zero: global Z (global Y for vertical elements)
};

// Linear spring-dashpot between two nodes, or to ground when node_j < 0; global axes,
// components in the node DOF order ux, uy, uz, rx, ry, rz.
struct SpringSpec {
  int node_i = -1;
  int node_j = -1;
  std::array<double, 6> stiffness{};
  std::array<double, 6> damping{};
  std::string name;
};

struct PointMassSpec {
  int node = -1;
  double mass = 0.0;
  std::array<double, 3> rotary_inertia{};  // about global X, Y, Z [kg m^2]
};

struct FixedDofSpec {
  int node = -1;
  int component = -1;  // 0..5: ux, uy, uz, rx, ry, rz
};

// How the deck motion is interpolated between two track nodes (docs/conventions.md):
// - hermite: the beam's cubic shape functions for bending (needs the rotations ry, rz at the nodes),
//   linear for roll;
// - linear: translations and roll linear between the two nodes, slopes those of the chord, second
//   derivatives zero within a segment (deck nodes without rotational DOFs, e.g. solid or shell meshes).
enum class TrackInterpolation { hermite, linear };

// A rail line along a chain of nodes joined by beam elements or deck segments, in the direction of travel.
struct TrackLineSpec {
  std::vector<int> nodes;
  double start_abscissa = 0.0;  // track abscissa s of the first node [m]
  double eccentricity = 0.0;    // lateral offset of the track centre from the beam axis (+ left) [m]
  double height = 0.0;          // height of the rail head above the beam axis [m]
  double half_gauge = 0.75;     // half distance between the rails' contact points [m]
  TrackInterpolation interpolation = TrackInterpolation::hermite;
  std::string name;
};

// A sparse matrix as triplets (duplicates are summed), in the FULL DOF numbering 6*node + component
// (before fixed DOFs are eliminated); rows, cols and values have one entry per triplet.
struct MatrixTriplets {
  std::vector<int> rows, cols;
  std::vector<double> values;
  bool empty() const { return values.empty(); }
};

// Rayleigh damping C = mass_coefficient M + stiffness_coefficient K (coefficients already
// resolved from (frequency, ratio) pairs by the Python layer).
struct RayleighDamping {
  double mass_coefficient = 0.0;
  double stiffness_coefficient = 0.0;
};

struct BridgeSpec {
  std::vector<std::array<double, 3>> nodes;
  std::vector<SectionProperties> sections;
  std::vector<BeamElementSpec> elements;
  std::vector<SpringSpec> springs;
  std::vector<PointMassSpec> masses;
  std::vector<FixedDofSpec> fixed;
  std::vector<TrackLineSpec> track_lines;
  RayleighDamping damping;
  // Lumped (diagonal, translational only) element mass instead of consistent; kept only to
  // demonstrate what lumping loses (torsional inertia) - not for production runs.
  bool lumped_mass = false;
  // Global matrices of another FE program, added to the element, spring and point-mass matrices
  // before the fixed DOFs are eliminated (so fixed DOFs still give reactions); the imported damping
  // joins the dashpots (discrete damping).
  MatrixTriplets imported_stiffness, imported_mass, imported_damping;
  // The other program's node numbers, used in messages ("node 1012 uz"); empty: the node indices.
  std::vector<long long> node_labels;
};

}  // namespace trainbridge::bridge
