// Bridges from another FE program: imported global matrices on deck segments (geometry only), and
// the linear track interpolation for deck nodes without rotations.
//
// The references are independent of the import path: the same girder built from beam elements (a
// second method inside the project, tests above verify it against closed forms), the consistent
// axial mass matrix m L [1/3 1/6; 1/6 1/3] (Przemieniecki, Theory of Matrix Structural Analysis,
// 1968, ch. 11), and the linear interpolation's exact reproduction of linear fields and its
// lever-rule load split P (1 - xi), P xi (virtual work of the linear shape functions).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "trainbridge/bridge/generators.hpp"
#include "trainbridge/bridge/modal_analysis.hpp"
#include "trainbridge/bridge/newmark_integrator.hpp"
#include "trainbridge/bridge/track_kinematics.hpp"
#include "trainbridge/common/errors.hpp"

using namespace trainbridge;
using namespace trainbridge::bridge;

namespace {

constexpr int n_spans = 3, elements_per_span = 16;
constexpr double span = 32.0;

// The 3 x 32 m girder of the examples with an eccentric track and a sprung, damped bearing, so that
// roll, springs and dashpots all take part.
BridgeSpec element_girder() {
  BridgeSpec spec = make_girder(n_spans, span, elements_per_span, box_girder_section());
  spec.track_lines[0].eccentricity = 1.2;
  spec.track_lines[0].height = 0.4;
  SpringSpec bearing;
  bearing.node_i = elements_per_span / 2;  // mid-span of span 1: a tuned damper stand-in
  bearing.stiffness = {0.0, 1e7, 2e7, 0.0, 0.0, 0.0};
  bearing.damping = {0.0, 1e5, 3e5, 0.0, 0.0, 0.0};
  spec.springs.push_back(bearing);
  spec.damping = {0.3, 2e-4};
  return spec;
}

MatrixTriplets triplets_of(const SparseMatrix& a) {
  MatrixTriplets t;
  for (Index c = 0; c < a.outerSize(); ++c)
    for (SparseMatrix::InnerIterator it(a, c); it; ++it) {
      t.rows.push_back(static_cast<int>(it.row()));
      t.cols.push_back(static_cast<int>(it.col()));
      t.values.push_back(it.value());
    }
  return t;
}

// The same girder as another FE program would hand it over: the global K, M and dashpot matrix in
// the full DOF numbering (assembled without supports, so every DOF is in them), deck segments for
// the track geometry, and the supports as fixed DOFs.
BridgeSpec imported_girder(const BridgeSpec& built) {
  BridgeSpec unsupported = built;
  unsupported.fixed.clear();
  const BridgeModel full(unsupported);  // no fixed DOF: free numbering = full numbering
  BridgeSpec spec;
  spec.nodes = built.nodes;
  spec.fixed = built.fixed;
  spec.track_lines = built.track_lines;
  spec.damping = built.damping;
  for (BeamElementSpec e : built.elements) {
    e.section = deck_segment;
    spec.elements.push_back(e);
  }
  spec.imported_stiffness = triplets_of(full.stiffness());
  spec.imported_mass = triplets_of(full.mass());
  spec.imported_damping = triplets_of(full.discrete_damping());
  return spec;
}

double max_abs(const SparseMatrix& a) {
  double m = 0.0;
  for (Index k = 0; k < a.nonZeros(); ++k) m = std::max(m, std::abs(a.valuePtr()[k]));
  return m;
}

}  // namespace

// K, M, C over the free DOFs: the imported model assembles the very matrices the elements give;
// the only difference is the summation order of the element contributions, so 1e-14 of the
// largest entry (a few ulps).
TEST(ImportedBridge, MatricesEqualTheElementBuiltGirder) {
  const BridgeSpec built_spec = element_girder();
  const BridgeModel built(built_spec), imported(imported_girder(built_spec));
  ASSERT_EQ(imported.n_free(), built.n_free());
  EXPECT_LE(max_abs(SparseMatrix(imported.stiffness() - built.stiffness())), 1e-14 * max_abs(built.stiffness()));
  EXPECT_LE(max_abs(SparseMatrix(imported.mass() - built.mass())), 1e-14 * max_abs(built.mass()));
  EXPECT_LE(max_abs(SparseMatrix(imported.damping() - built.damping())), 1e-14 * max_abs(built.damping()));
  EXPECT_EQ(imported.stiffness().nonZeros(), imported.mass().nonZeros());  // one pattern
  // Reaction blocks too: the supports are eliminated after the import.
  EXPECT_LE(max_abs(SparseMatrix(imported.reaction_stiffness() - built.reaction_stiffness())),
            1e-14 * max_abs(built.stiffness()));
  EXPECT_TRUE(imported.elements()[0].deck_segment);
}

// total_mass of an imported model is e_x^T M e_x over the free ux DOFs. Per span the pinned end's
// ux is fixed; removing DOF i from e^T M e takes away 2 (row sum of i) - M_ii = 2 (1/2) - 1/3 = 2/3
// of one element's mass m l with the consistent axial mass m l [1/3 1/6; 1/6 1/3].
TEST(ImportedBridge, TotalMassIsTheRigidTranslationMassOverFreeUx) {
  const BridgeSpec built_spec = element_girder();
  const BridgeModel imported(imported_girder(built_spec));
  const double mu = mass_per_length(box_girder_section()), l = span / elements_per_span;
  const double expected = mu * n_spans * span - n_spans * (2.0 / 3.0) * mu * l;
  EXPECT_NEAR(imported.total_mass(), expected, 1e-12 * expected);  // sums of exact entries: round-off
}

// The lowest modes of the two models agree to 1e-10 relative (the eigen solver's tolerance is 1e-10
// on the Ritz residual; the matrices differ by round-off only).
TEST(ImportedBridge, FrequenciesEqualTheElementBuiltGirder) {
  const BridgeSpec built_spec = element_girder();
  const BridgeModel built(built_spec), imported(imported_girder(built_spec));
  const ModalResult a = compute_modes(built, 8), b = compute_modes(imported, 8);
  for (Index m = 0; m < 8; ++m) EXPECT_NEAR(b.omega_squared[m], a.omega_squared[m], 1e-10 * a.omega_squared[m]);
}

// A moving-force pass (Newmark, HHT-alpha) with support reactions: the same numbers to round-off
// (1e-9 of the peak: the factorisations of two matrices equal to a few ulps, over 750 steps).
TEST(ImportedBridge, MovingForcePassEqualsTheElementBuiltGirder) {
  const BridgeSpec built_spec = element_girder();
  auto built = std::make_shared<BridgeModel>(built_spec);
  auto imported = std::make_shared<BridgeModel>(imported_girder(built_spec));
  const double dt = 2e-3, speed = 80.0;
  const Index ns = static_cast<Index>(std::ceil(n_spans * span / speed / dt)) + 150;
  const int nc = 2;
  std::vector<int> line(nc, 0);
  std::vector<double> position(static_cast<std::size_t>(ns * nc)), v(position.size(), speed), forces(4 * position.size());
  for (Index k = 0; k < ns; ++k)
    for (int c = 0; c < nc; ++c) {
      position[static_cast<std::size_t>(k * nc + c)] = speed * dt * static_cast<double>(k) - 17.5 * c;
      double* f = &forces[static_cast<std::size_t>(4 * (k * nc + c))];
      f[0] = 80e3, f[1] = 60e3, f[2] = 5e3, f[3] = 4e3;
    }
  ContactLoads loads{ns, nc, line.data(), position.data(), v.data(), nullptr, forces.data()};
  const auto run = [&](std::shared_ptr<BridgeModel> model, std::vector<double>& motion, std::vector<double>& reactions) {
    BridgeIntegrator integ(model, dt, NewmarkParameters{0.3025, 0.6, -0.1});
    PassOutputs out;
    motion.assign(static_cast<std::size_t>(9 * ns * nc), 0.0);
    reactions.assign(static_cast<std::size_t>(6 * ns), 0.0);
    out.contact_motion = motion.data();
    out.reaction_nodes = {0};
    out.reactions = reactions.data();
    integ.run_pass(loads, out);
  };
  std::vector<double> m1, r1, m2, r2;
  run(built, m1, r1);
  run(imported, m2, r2);
  for (int channel = 0; channel < 9; ++channel) {
    double peak = 0.0, diff = 0.0;
    for (std::size_t k = static_cast<std::size_t>(channel); k < m1.size(); k += 9) {
      peak = std::max(peak, std::abs(m1[k]));
      diff = std::max(diff, std::abs(m2[k] - m1[k]));
    }
    EXPECT_GT(peak, 0.0) << "channel " << channel;
    EXPECT_LE(diff, 1e-9 * peak) << "channel " << channel;
  }
  double peak = 0.0, diff = 0.0;
  for (std::size_t k = 0; k < r1.size(); ++k) {
    peak = std::max(peak, std::abs(r1[k]));
    diff = std::max(diff, std::abs(r2[k] - r1[k]));
  }
  EXPECT_GT(peak, 50e3);  // the first support carries a good part of the wheel loads
  EXPECT_LE(diff, 1e-9 * peak);
}

namespace {

// Deck segments along a line in the X-Y plane at 30 degrees to X (so the rotation to the element
// frame takes part), linear interpolation, every DOF free and no stiffness: geometry only.
BridgeModel linear_deck(double eccentricity, double height) {
  BridgeSpec spec;
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  const double stations[] = {0.0, 3.0, 7.5, 12.0};
  for (double x : stations) spec.nodes.push_back({10.0 + c * x, -2.0 + s * x, 1.5});
  TrackLineSpec line;
  for (int k = 0; k < 4; ++k) line.nodes.push_back(k);
  for (int k = 0; k < 3; ++k) spec.elements.push_back({k, k + 1, deck_segment, {0, 0, 0}});
  line.start_abscissa = 100.0;
  line.eccentricity = eccentricity;
  line.height = height;
  line.half_gauge = 0.75;
  line.interpolation = TrackInterpolation::linear;
  spec.track_lines.push_back(line);
  return BridgeModel(spec);
}

}  // namespace

// A field linear in s along the line (vertical, lateral across the line, roll) is reproduced
// exactly, with its slope and zero curvature: z = w + e theta, y = v - h theta in the line's frame
// (conventions.md), z' = dz/ds, and the total derivatives V z', A z' for a motionless field.
TEST(LinearTrackInterpolation, ReproducesALinearFieldExactly) {
  const double e = 1.1, h = 0.6;
  const BridgeModel model = linear_deck(e, h);
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  const double stations[] = {0.0, 3.0, 7.5, 12.0};
  // w(s) = 0.01 + 2e-3 s, lateral (along the line's left normal (-s, c, 0)) 3e-3 - 1e-4 s, roll 1e-4 + 5e-5 s
  const auto w = [](double x) { return 0.01 + 2e-3 * x; };
  const auto lat = [](double x) { return 3e-3 - 1e-4 * x; };
  const auto roll = [](double x) { return 1e-4 + 5e-5 * x; };
  std::vector<double> u(6 * 4, 0.0);
  for (int k = 0; k < 4; ++k) {
    const double x = stations[k];
    u[6 * k + 0] = -s * lat(x) + 0.7 * c;  // plus an axial shift, which must not enter any channel
    u[6 * k + 1] = c * lat(x) + 0.7 * s;
    u[6 * k + 2] = w(x);
    // roll about the line's axis (c, s, 0); ry, rz arbitrary: the linear rule does not read them
    u[6 * k + 3] = c * roll(x) - s * 9.0;  // + 9 about the line's local y (-s, c, 0)
    u[6 * k + 4] = s * roll(x) + c * 9.0;
    u[6 * k + 5] = -7.0;                   // about local z = Z
  }
  const double V = 42.0, A = -1.5;
  for (double x : {0.0, 1.0, 3.0, 5.2, 7.5, 11.9, 12.0}) {
    ContactInterpolation ci;
    interpolate_contact(model, 0, 100.0 + x, ci);
    ASSERT_TRUE(ci.on_bridge);
    double ue[12], zero[12] = {0}, motion[9];
    for (int j = 0; j < 12; ++j) ue[j] = u[static_cast<std::size_t>(ci.full_dofs[static_cast<std::size_t>(j)])];
    contact_deck_motion(ci, ue, zero, zero, V, A, motion);
    const double z = w(x) + e * roll(x), dz = 2e-3 + e * 5e-5;
    const double y = lat(x) - h * roll(x), dy = -1e-4 - h * 5e-5;
    // exact arithmetic up to round-off of O(1e-2) values: 1e-15 absolute
    EXPECT_NEAR(motion[0], z, 1e-15) << x;
    EXPECT_NEAR(motion[1], V * dz, 1e-15 * V) << x;
    EXPECT_NEAR(motion[2], A * dz, 1e-15 * V) << x;
    EXPECT_NEAR(motion[3], roll(x), 1e-15) << x;
    EXPECT_NEAR(motion[4], V * 5e-5, 1e-15 * V) << x;
    EXPECT_NEAR(motion[6], y, 1e-15) << x;
    EXPECT_NEAR(motion[7], V * dy, 1e-15 * V) << x;
    for (int ch = 0; ch < 3; ++ch)
      for (int j = 0; j < 12; ++j) EXPECT_EQ(ci.rows[ch][2][j], 0.0);  // no curvature within a segment
  }
}

// The loads are the transpose of the interpolation: a wheel pair P at xi along a segment puts
// P (1 - xi) and P xi on the two nodes (lever rule), down, with the roll moment of the eccentric
// track and of the unequal rail loads shared the same way, and nothing on ry, rz.
TEST(LinearTrackInterpolation, LoadSplitIsTheLeverRule) {
  const double e = 0.8;
  const BridgeModel model = linear_deck(e, 0.0);
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  const double xi = 0.3, length = 4.5;  // segment 2 runs from station 3 to 7.5
  ContactInterpolation ci;
  interpolate_contact(model, 0, 100.0 + 3.0 + xi * length, ci);
  ASSERT_TRUE(ci.on_bridge);
  ASSERT_EQ(ci.full_dofs[0], 6 * 1);
  const double forces[4] = {70e3, 50e3, 0.0, 0.0};  // P_left, P_right
  const double P = forces[0] + forces[1];
  const double Mx = -(e + 0.75) * forces[0] - (e - 0.75) * forces[1];  // conventions.md
  double loads[12];
  contact_nodal_loads(ci, forces, loads);
  const double share[2] = {1.0 - xi, xi};
  for (int n = 0; n < 2; ++n) {
    EXPECT_NEAR(loads[6 * n + 2], -P * share[n], 1e-9 * P);  // round-off on 1e5 N
    EXPECT_NEAR(loads[6 * n + 0], 0.0, 1e-9 * P);
    EXPECT_NEAR(loads[6 * n + 1], 0.0, 1e-9 * P);
    // the roll moment about the line's axis (c, s, 0), in global components
    EXPECT_NEAR(loads[6 * n + 3], c * Mx * share[n], 1e-9 * P);
    EXPECT_NEAR(loads[6 * n + 4], s * Mx * share[n], 1e-9 * P);
    EXPECT_EQ(loads[6 * n + 5], 0.0);
  }
}

// Bad imported data is an InputError naming the matrix, the entry and the problem.
TEST(ImportedBridge, BadImportedEntriesAreInputErrors) {
  const BridgeSpec good = imported_girder(element_girder());
  const auto message = [](const BridgeSpec& spec) {
    try {
      BridgeModel model(spec);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  BridgeSpec bad = good;
  bad.imported_mass.rows[3] = static_cast<int>(6 * good.nodes.size());
  EXPECT_NE(message(bad).find("imported mass: entry 3"), std::string::npos) << message(bad);
  bad = good;
  bad.imported_stiffness.values[5] = std::nan("");
  EXPECT_NE(message(bad).find("imported stiffness: entry 5"), std::string::npos) << message(bad);
  EXPECT_NE(message(bad).find("not finite"), std::string::npos);
  bad = good;
  bad.imported_damping.cols.pop_back();
  EXPECT_NE(message(bad).find("imported damping: rows, cols and values"), std::string::npos) << message(bad);
  bad = good;
  bad.elements[0].section = -2;
  EXPECT_NE(message(bad).find("-1 (deck segment)"), std::string::npos) << message(bad);
  bad = good;
  bad.node_labels = {1, 2};
  EXPECT_NE(message(bad).find("node_labels"), std::string::npos) << message(bad);
}
