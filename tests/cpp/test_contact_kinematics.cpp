// The deck motion at a moving contact (interpolate_contact, contact_deck_motion) and its
// transpose, the nodal loads of the wheel forces (contact_nodal_loads).
//
// References: Hermite cubics reproduce any cubic deflection field exactly, the chord any linear
// one (Zienkiewicz & Taylor, The Finite Element Method, vol. 2, §1.4: the beam element's shape
// functions); the total time derivative of w(s(t), t) is w_t + V w_s, and its second derivative
// w_tt + 2 V w_st + V^2 w_ss + A w_s (chain rule); the wheel forces' resultant about the beam axis
// is Mx = -(e + b0) P_left - (e - b0) P_right - h (H_left + H_right) (docs/conventions.md,
// "Wheel-rail forces"), and consistent nodal loads are statically equivalent to the point forces.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "trainbridge/bridge/bridge_model.hpp"
#include "trainbridge/bridge/track_kinematics.hpp"
#include "trainbridge/common/channels.hpp"

using namespace trainbridge;
using namespace trainbridge::bridge;

namespace {

constexpr double x0 = 2.0, length = 3.0;  // one element from x = 2 to 5 along global X

// One simply supported element with a track line (eccentricity e, height h, half gauge 0.75).
BridgeModel one_element(double e, double h, TrackInterpolation rule) {
  BridgeSpec spec;
  SectionProperties s;
  s.E = 2.1e11, s.G = 8.1e10, s.A = 0.1, s.Iy = s.Iz = 1e-2, s.J = 2e-2, s.rho = 7850;
  spec.sections.push_back(s);
  spec.nodes = {{x0, 0.0, 0.0}, {x0 + length, 0.0, 0.0}};
  spec.elements.push_back({0, 1, 0, {0, 0, 0}});
  for (int c = 0; c < 3; ++c) spec.fixed.push_back({0, c});
  for (int c = 1; c < 4; ++c) spec.fixed.push_back({1, c});
  TrackLineSpec track;
  track.nodes = {0, 1};
  track.eccentricity = e;
  track.height = h;
  track.interpolation = rule;
  spec.track_lines.push_back(track);
  return BridgeModel(spec);
}

// A cubic c0 + c1 x + c2 x^2 + c3 x^3 and its derivatives.
struct Cubic {
  double c[4];
  double value(double x) const { return c[0] + x * (c[1] + x * (c[2] + x * c[3])); }
  double slope(double x) const { return c[1] + x * (2 * c[2] + 3 * x * c[3]); }
  double curvature(double x) const { return 2 * c[2] + 6 * x * c[3]; }
};

// Element DOFs (node i then j; ux, uy, uz, rx, ry, rz) of a deflection w(x) (uz), a lateral v(x)
// (uy) and a twist rx(x): ry = -dw/dx, rz = dv/dx (docs/conventions.md, right-handed about Y, Z).
std::array<double, 12> element_dofs(const Cubic& w, const Cubic& v, const Cubic& twist) {
  std::array<double, 12> q{};
  for (int end = 0; end < 2; ++end) {
    const double x = x0 + end * length;
    q[6 * end + 1] = v.value(x);
    q[6 * end + 2] = w.value(x);
    q[6 * end + 3] = twist.value(x);
    q[6 * end + 4] = -w.slope(x);
    q[6 * end + 5] = v.slope(x);
  }
  return q;
}

double row_times(const double row[12], const std::array<double, 12>& q) {
  double r = 0.0;
  for (int j = 0; j < 12; ++j) r += row[j] * q[static_cast<std::size_t>(j)];
  return r;
}

}  // namespace

// Cubic deflection and lateral fields with a linear twist, track on the axis: the rows give the
// fields and their first and second s-derivatives exactly (to rounding: 1e-12 of the field).
TEST(ContactKinematics, HermiteRowsReproduceCubicFieldsExactly) {
  const BridgeModel model = one_element(0.0, 0.0, TrackInterpolation::hermite);
  const Cubic w{{1e-3, -2e-4, 3e-5, -4e-6}}, v{{-5e-4, 1e-4, 2e-5, 3e-6}}, twist{{2e-4, -3e-5, 0.0, 0.0}};
  const std::array<double, 12> q = element_dofs(w, v, twist);
  ContactInterpolation ci;
  for (double s : {0.0, 0.7, 1.5, 2.2, 3.0}) {  // track abscissa from the first node
    interpolate_contact(model, 0, s, ci);
    ASSERT_TRUE(ci.on_bridge);
    const double x = x0 + s;
    EXPECT_NEAR(row_times(ci.rows[load_vertical][0], q), w.value(x), 1e-15);
    EXPECT_NEAR(row_times(ci.rows[load_vertical][1], q), w.slope(x), 1e-15);
    EXPECT_NEAR(row_times(ci.rows[load_vertical][2], q), w.curvature(x), 1e-15);
    EXPECT_NEAR(row_times(ci.rows[load_lateral][0], q), v.value(x), 1e-15);
    EXPECT_NEAR(row_times(ci.rows[load_lateral][1], q), v.slope(x), 1e-15);
    EXPECT_NEAR(row_times(ci.rows[load_lateral][2], q), v.curvature(x), 1e-15);
    EXPECT_NEAR(row_times(ci.rows[load_roll][0], q), twist.value(x), 1e-15);
    EXPECT_NEAR(row_times(ci.rows[load_roll][1], q), twist.slope(x), 1e-15);
  }
  interpolate_contact(model, 0, 3.0 + 1e-9, ci);
  EXPECT_FALSE(ci.on_bridge);  // beyond the line: rigid track
}

// The chord rule reproduces linear fields (and nothing of the rotations).
TEST(ContactKinematics, LinearRowsReproduceLinearFieldsExactly) {
  const BridgeModel model = one_element(0.0, 0.0, TrackInterpolation::linear);
  const Cubic w{{1e-3, -2e-4, 0.0, 0.0}}, v{{-5e-4, 1e-4, 0.0, 0.0}}, twist{{2e-4, -3e-5, 0.0, 0.0}};
  std::array<double, 12> q = element_dofs(w, v, twist);
  q[4] = q[10] = q[5] = q[11] = 7.0;  // rotations are not read by the chord
  ContactInterpolation ci;
  for (double s : {0.0, 1.1, 3.0}) {
    interpolate_contact(model, 0, s, ci);
    const double x = x0 + s;
    EXPECT_NEAR(row_times(ci.rows[load_vertical][0], q), w.value(x), 1e-15);
    EXPECT_NEAR(row_times(ci.rows[load_vertical][1], q), w.slope(x), 1e-15);
    EXPECT_NEAR(row_times(ci.rows[load_vertical][2], q), 0.0, 1e-15);
    EXPECT_NEAR(row_times(ci.rows[load_lateral][0], q), v.value(x), 1e-15);
    EXPECT_NEAR(row_times(ci.rows[load_roll][0], q), twist.value(x), 1e-15);
  }
}

// contact_deck_motion: for displacement, velocity and acceleration fields U, Vf, Af (cubics), a
// contact at speed V and acceleration A sees z = U, z' = Vf + V U', z'' = Af + 2 V Vf' + V^2 U''
// + A U' at its abscissa (1e-12 relative: rounding of a few products).
TEST(ContactKinematics, DeckMotionIsTheTotalTimeDerivative) {
  const BridgeModel model = one_element(0.0, 0.0, TrackInterpolation::hermite);
  const Cubic U{{1e-3, -2e-4, 3e-5, -4e-6}}, Vf{{2e-2, 1e-3, -3e-4, 5e-5}}, Af{{-0.3, 0.02, 0.01, -1e-3}};
  const Cubic zero{{0, 0, 0, 0}};
  const std::array<double, 12> u = element_dofs(U, zero, zero), v = element_dofs(Vf, zero, zero),
                               a = element_dofs(Af, zero, zero);
  const double V = 83.3, A = -1.2, s = 1.3, x = x0 + s;
  ContactInterpolation ci;
  interpolate_contact(model, 0, s, ci);
  double motion[deck_channels];
  contact_deck_motion(ci, u.data(), v.data(), a.data(), V, A, motion);
  const double z1 = Vf.value(x) + V * U.slope(x);
  const double z2 = Af.value(x) + 2 * V * Vf.slope(x) + V * V * U.curvature(x) + A * U.slope(x);
  EXPECT_NEAR(motion[deck_z], U.value(x), 1e-12 * std::abs(U.value(x)));
  EXPECT_NEAR(motion[deck_dz], z1, 1e-12 * std::abs(z1));
  EXPECT_NEAR(motion[deck_ddz], z2, 1e-12 * std::abs(z2));
  for (int ch : {deck_theta, deck_dtheta, deck_ddtheta, deck_y, deck_dy, deck_ddy}) EXPECT_EQ(motion[ch], 0.0);
}

// Transpose (virtual work): for any element motion q and wheel forces F, the work of the nodal
// loads on q equals the work of the contact loads on the deck motion the rows read from q:
//     loads . q = -(P_l + P_r) z + b0 (P_r - P_l) theta + (H_l + H_r) y,
// with the track off the axis (e, h) so that every offset term takes part.
TEST(ContactKinematics, NodalLoadsAreTheTransposeOfTheInterpolation) {
  const double e = 0.4, h = 0.9;
  const BridgeModel model = one_element(e, h, TrackInterpolation::hermite);
  ContactInterpolation ci;
  interpolate_contact(model, 0, 1.7, ci);
  const double F[force_channels] = {1.1e5, 0.8e5, 2.0e4, -0.5e4};
  double loads[12];
  contact_nodal_loads(ci, F, loads);
  const std::array<double, 12> q = {1e-4, -2e-4, 3e-4, 4e-5, -5e-5, 6e-5, -7e-4, 8e-4, -9e-4, 1e-5, 2e-5, -3e-5};
  double work = 0.0;
  for (int j = 0; j < 12; ++j) work += loads[j] * q[static_cast<std::size_t>(j)];
  const double z = row_times(ci.rows[load_vertical][0], q), theta = row_times(ci.rows[load_roll][0], q),
               y = row_times(ci.rows[load_lateral][0], q);
  const double b0 = ci.half_gauge;
  const double expected = -(F[force_P_left] + F[force_P_right]) * z + b0 * (F[force_P_right] - F[force_P_left]) * theta +
                          (F[force_H_left] + F[force_H_right]) * y;
  // rounding of 12-term sums: 1e-12 of |F| |q| (|q| <= 1e-3)
  EXPECT_NEAR(work, expected, 1e-12 * (std::abs(F[0]) + std::abs(F[1]) + std::abs(F[2]) + std::abs(F[3])) * 1e-3);
  EXPECT_GT(std::abs(expected), 1.0);  // every channel does work here (not 0 = 0)
}

// Static equivalence: the nodal loads have the wheel forces' resultant (docs/conventions.md) and
// no moment about the contact point, to rounding (1e-10 of the forces, the loads being O(1e5)).
TEST(ContactKinematics, NodalLoadsHaveTheWheelForcesResultant) {
  const double e = 0.4, h = 0.9, s = 1.7, xc = x0 + s;
  const BridgeModel model = one_element(e, h, TrackInterpolation::hermite);
  ContactInterpolation ci;
  interpolate_contact(model, 0, s, ci);
  const double b0 = ci.half_gauge;
  const double Pl = 1.1e5, Pr = 0.8e5, Hl = 2.0e4, Hr = -0.5e4;
  const double F[force_channels] = {Pl, Pr, Hl, Hr};
  double loads[12];
  contact_nodal_loads(ci, F, loads);
  const double tol = 1e-10 * 1e5;
  EXPECT_NEAR(loads[2] + loads[8], -(Pl + Pr), tol);  // vertical resultant, P down
  EXPECT_NEAR(loads[1] + loads[7], Hl + Hr, tol);     // lateral resultant, H to +Y
  EXPECT_NEAR(loads[3] + loads[9], -(e + b0) * Pl - (e - b0) * Pr - h * (Hl + Hr), tol);
  // moments about Y and Z at the contact point: (r x F)_y = -dx Fz, (r x F)_z = dx Fy
  double my = 0.0, mz = 0.0;
  for (int end = 0; end < 2; ++end) {
    const double dx = x0 + end * length - xc;
    my += loads[6 * end + 4] - dx * loads[6 * end + 2];
    mz += loads[6 * end + 5] + dx * loads[6 * end + 1];
  }
  EXPECT_NEAR(my, 0.0, tol * length);
  EXPECT_NEAR(mz, 0.0, tol * length);
}
