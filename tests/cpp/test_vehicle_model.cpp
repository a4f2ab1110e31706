// Vehicle model assembly: matrices against the hand-derived table of docs/method.md §2.3 (converted to
// the axes of docs/conventions.md), natural frequencies against published values, static loads,
// and the checks on bad parameters.
#include <gtest/gtest.h>

#include <map>

#include "test_vehicle_fixtures.hpp"
#include "trainbridge/common/errors.hpp"

using namespace tbv_test;

namespace {

// docs/method.md §2.3 table of the 4-axle car, written in docs/method.md's frame (y right, z down, pitch
// nose-up, yaw nose-right) and converted: q_method = T q with T = -1 for Y, Z, V, W and +1 for U,
// so K_ours(i, j) = t_i t_j K_method(i, j).  Damping has the same pattern with c for k.
Matrix table_matrix(const VehicleModel& m, const CarParameters& p, bool damping) {
  const double k2x = damping ? p.c2x : p.k2x, k2y = damping ? p.c2y : p.k2y, k2z = damping ? p.c2z : p.k2z;
  const double k1x = damping ? p.c1x : p.k1x, k1y = damping ? p.c1y : p.k1y, k1z = damping ? p.c1z : p.k1z;
  const double h1 = p.h1, h2 = p.h2, h3 = p.h3, b1 = p.b1, b2 = p.b2, lc = p.l_c, lt = p.l_t;
  const Eigen::Index n = m.n_dofs();
  Matrix K = Matrix::Zero(n, n);
  std::map<char, double> t = {{'Y', -1}, {'Z', -1}, {'U', 1}, {'V', -1}, {'W', -1}};
  auto set = [&](const std::string& a, const std::string& b, double v) {
    const int i = dof(m, a), j = dof(m, b);
    ASSERT_GE(i, 0) << a;
    ASSERT_GE(j, 0) << b;
    const double s = t[a.back()] * t[b.back()];
    K(i, j) += s * v;
    if (i != j) K(j, i) += s * v;
  };
  const std::string c = "car_body.";
  set(c + "Y", c + "Y", 4 * k2y);
  set(c + "Y", c + "U", -4 * k2y * h1);
  set(c + "Z", c + "Z", 4 * k2z);
  set(c + "U", c + "U", 4 * (k2z * b2 * b2 + k2y * h1 * h1));
  set(c + "V", c + "V", 4 * k2z * lc * lc);
  set(c + "W", c + "W", 4 * (k2y * lc * lc + k2x * b2 * b2));
  for (int j = 0; j < 2; ++j) {
    const std::string tb = "bogie_" + std::to_string(j + 1) + ".";
    const double aj = j == 0 ? lc : -lc;
    set(c + "Y", tb + "Y", -2 * k2y);
    set(c + "Y", tb + "U", -2 * k2y * h2);
    set(c + "Z", tb + "Z", -2 * k2z);
    set(c + "U", tb + "Y", 2 * k2y * h1);
    set(c + "U", tb + "U", 2 * (k2y * h1 * h2 - k2z * b2 * b2));
    set(c + "V", tb + "Z", 2 * k2z * aj);
    set(c + "W", tb + "Y", -2 * k2y * aj);
    set(c + "W", tb + "U", -2 * k2y * h2 * aj);
    set(c + "W", tb + "W", -2 * k2x * b2 * b2);
    set(tb + "Y", tb + "Y", 2 * k2y + 4 * k1y);
    set(tb + "Y", tb + "U", 2 * k2y * h2 - 4 * k1y * h3);
    set(tb + "Z", tb + "Z", 2 * k2z + 4 * k1z);
    set(tb + "U", tb + "U", 2 * k2y * h2 * h2 + 2 * k2z * b2 * b2 + 4 * k1y * h3 * h3 + 4 * k1z * b1 * b1);
    set(tb + "V", tb + "V", 4 * k1z * lt * lt);
    set(tb + "W", tb + "W", 4 * k1y * lt * lt + 4 * k1x * b1 * b1 + 2 * k2x * b2 * b2);
    for (int i = 0; i < 2; ++i) {
      const std::string ws = "wheelset_" + std::to_string(2 * j + i + 1) + ".";
      const double ai = i == 0 ? lt : -lt;
      set(tb + "Y", ws + "Y", -2 * k1y);
      set(tb + "U", ws + "Y", 2 * k1y * h3);
      set(tb + "W", ws + "Y", -2 * k1y * ai);
      set(ws + "Y", ws + "Y", 2 * k1y);
    }
  }
  return K;
}

}  // namespace

TEST(VehicleModel, FourAxleCarHasNineteenIndependentDofsInConventionOrder) {
  const VehicleModel m = four_axle_car(ice3_trailer());
  ASSERT_EQ(m.n_dofs(), 19);
  EXPECT_EQ(m.n_wheelsets(), 4);
  EXPECT_EQ(m.dof_labels()[0], "car_body.Y");
  EXPECT_EQ(m.dof_labels()[4], "car_body.W");
  EXPECT_EQ(m.dof_labels()[5], "bogie_1.Y");
  EXPECT_EQ(m.dof_labels()[15], "wheelset_1.Y");
  EXPECT_EQ(m.dof_labels()[18], "wheelset_4.Y");
  // Symmetric ICE3 car: axles 2.45 m, 4.95 m, 20.325 m, 22.825 m behind the front coupler.
  const Vector off = m.wheelset_offsets();
  EXPECT_NEAR(off[0], 24.775 / 2 - 8.6875 - 1.25, 1e-12);
  EXPECT_NEAR(off[3], 24.775 / 2 + 8.6875 + 1.25, 1e-12);
}

TEST(VehicleModel, StiffnessAndDampingEqualTheHandDerivedTable) {
  // Tolerance: round-off of sums of terms up to ~1e8 (k2y lc^2).
  for (const CarParameters& p : {ice3_trailer(), ice3_motor()}) {
    CarParameters q = p;
    q.c1x = 1.1e4; q.c1y = 2.2e4; q.c2x = 3.3e4;  // make every damping pattern entry non-zero
    const VehicleModel m = four_axle_car(q);
    const Matrix Kt = table_matrix(m, q, false), Ct = table_matrix(m, q, true);
    EXPECT_LE((m.stiffness() - Kt).cwiseAbs().maxCoeff(), 1e-12 * Kt.cwiseAbs().maxCoeff()) << p.name;
    EXPECT_LE((m.damping() - Ct).cwiseAbs().maxCoeff(), 1e-12 * Ct.cwiseAbs().maxCoeff()) << p.name;
    EXPECT_TRUE(m.stiffness().isApprox(m.stiffness().transpose()));
  }
}

TEST(VehicleModel, MassMatrixIsDiagonalWithBodyInertias) {
  const CarParameters p = ice3_motor();
  const VehicleModel m = four_axle_car(p);
  EXPECT_DOUBLE_EQ(m.mass()(dof(m, "car_body.Y"), dof(m, "car_body.Y")), p.m_c);
  EXPECT_DOUBLE_EQ(m.mass()(dof(m, "car_body.U"), dof(m, "car_body.U")), p.J_cx);
  EXPECT_DOUBLE_EQ(m.mass()(dof(m, "bogie_2.V"), dof(m, "bogie_2.V")), p.J_ty);
  EXPECT_DOUBLE_EQ(m.mass()(dof(m, "wheelset_3.Y"), dof(m, "wheelset_3.Y")), p.m_w);
  EXPECT_EQ((m.mass() - Matrix(m.mass().diagonal().asDiagonal())).cwiseAbs().maxCoeff(), 0.0);
}

TEST(VehicleModel, VerticalFrequenciesOfTheIce3TrailerMatchThePublishedValues) {
  // docs/method.md §2.3 quotes R3 (Shock and Vibration 2014, 304219, Table 1) for this set: car-body
  // bounce 0.75 Hz, pitch 0.84 Hz, bogie bounce 6.00 Hz, bogie pitch 7.10 Hz (2 printed decimals,
  // so the tolerance is half a unit of the last digit plus a rounding margin: 0.006 Hz).
  const VehicleModel m = four_axle_car(ice3_trailer());
  std::vector<int> keep;
  for (const char* l : {"car_body.Z", "car_body.V", "bogie_1.Z", "bogie_1.V", "bogie_2.Z", "bogie_2.V"})
    keep.push_back(dof(m, l));
  const auto f = frequencies(m, keep);
  EXPECT_NEAR(f[0], 0.75, 0.006);
  EXPECT_NEAR(f[1], 0.84, 0.006);
  EXPECT_NEAR(f[2], 6.00, 0.006);
  EXPECT_NEAR(f[3], 6.00, 0.006);
  EXPECT_NEAR(f[4], 7.10, 0.006);
  EXPECT_NEAR(f[5], 7.10, 0.006);
}

TEST(VehicleModel, PlanarAveS103MatchesTheComputedPitchPlaneFrequencies) {
  // docs/verification.md §6 (COMPUTED from Goicolea 2014 data via TTB-2D): 0.8037, 1.0898,
  // 6.3167, 6.3233, 10.5249 (x2) Hz, tolerance 0.5 %.
  CarParameters p;
  p.name = "ave_s103";
  p.lateral = false;
  p.m_c = 47800; p.J_cy = 1957888; p.m_t = 3500; p.J_ty = 1715; p.m_w = 1800;
  p.k1z = 1.2e6; p.c1z = 1.0e4; p.k2z = 3.5e5; p.c2z = 2.0e4;
  p.l_c = 17.375 / 2; p.l_t = 1.25; p.length = 24.775;
  const VehicleModel m = four_axle_car(p);
  ASSERT_EQ(m.n_dofs(), 6);
  std::vector<int> all = {0, 1, 2, 3, 4, 5};
  const auto f = frequencies(m, all);
  const double ref[6] = {0.8037, 1.0898, 6.3167, 6.3233, 10.5249, 10.5249};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(f[i], ref[i], 0.005 * ref[i]) << i;
}

TEST(VehicleModel, StaticAxleLoadsOfFourAndSixAxleCars) {
  // docs/method.md §2.5/§2.6: (Mc/4 + Mt/2 + mw) g and (Mc/6 + Mt/3 + mw) g, shared equally by the wheels.
  const CarParameters p = ice3_motor();
  const double g = p.gravity;
  const VehicleModel m4 = four_axle_car(p);
  const VehicleModel m6 = six_axle_car(p);
  ASSERT_EQ(m6.n_dofs(), 21);
  ASSERT_EQ(m6.n_wheelsets(), 6);
  const double P4 = (p.m_c / 4 + p.m_t / 2 + p.m_w) * g, P6 = (p.m_c / 6 + p.m_t / 3 + p.m_w) * g;
  for (Eigen::Index w = 0; w < 4; ++w)
    for (int s = 0; s < 2; ++s) EXPECT_NEAR(m4.static_wheel_loads()(w, s), P4 / 2, 1e-9 * P4);
  for (Eigen::Index w = 0; w < 6; ++w)
    for (int s = 0; s < 2; ++s) EXPECT_NEAR(m6.static_wheel_loads()(w, s), P6 / 2, 1e-9 * P6);
  EXPECT_NEAR(m4.static_wheel_loads().sum(), (p.m_c + 2 * p.m_t + 4 * p.m_w) * g, 1e-9 * P4);
}

TEST(VehicleModel, SixAxleBogieMiddleAxleHasNoPitchLever) {
  // docs/method.md §2.6: K[Vt,Vt] = 4 k1z lt^2 (middle axle adds nothing), K[Zt,Zt] = 2 k2z + 6 k1z.
  const CarParameters p = ice3_motor();
  const VehicleModel m = six_axle_car(p);
  const int v = dof(m, "bogie_1.V"), z = dof(m, "bogie_1.Z"), u = dof(m, "bogie_1.U"), y = dof(m, "bogie_1.Y");
  EXPECT_NEAR(m.stiffness()(v, v), 4 * p.k1z * p.l_t * p.l_t, 1e-6);
  EXPECT_NEAR(m.stiffness()(z, z), 2 * p.k2z + 6 * p.k1z, 1e-6);
  // docs/method.md: 2 k2y h2 - 6 k1y h3 in its frame; t_Y t_U = -1 in ours.
  EXPECT_NEAR(m.stiffness()(y, u), -(2 * p.k2y * p.h2 - 6 * p.k1y * p.h3), 1e-6);
  EXPECT_NEAR(m.stiffness()(dof(m, "bogie_1.W"), dof(m, "wheelset_2.Y")), 0.0, 1e-9);
}

TEST(VehicleModel, MovingForcesHaveNoDofs) {
  MovingForceParameters p;
  p.name = "two_forces";
  p.offsets = {1.0, 4.0};
  p.axle_loads = {100e3, 200e3};
  const VehicleModel m = moving_forces(p);
  EXPECT_EQ(m.n_dofs(), 0);
  EXPECT_DOUBLE_EQ(m.static_wheel_loads()(1, 0), 100e3);
  EXPECT_DOUBLE_EQ(m.length(), 5.0);
}

TEST(VehicleModel, BadParametersNameVehicleParameterAndValue) {
  CarParameters p = ice3_trailer();
  p.m_c = -5.0;
  try {
    four_axle_car(p);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("ice3_trailer"), std::string::npos) << msg;
    EXPECT_NE(msg.find("m_c"), std::string::npos) << msg;
    EXPECT_NE(msg.find("-5"), std::string::npos) << msg;
  }
  p = ice3_trailer();
  p.k2z = 0.0;
  EXPECT_THROW(four_axle_car(p), InputError);
  p = ice3_trailer();
  p.f22 = 0.0;  // wheelsets laterally free
  EXPECT_THROW(four_axle_car(p), InputError);
  p = ice3_trailer();
  p.length = 15.0;  // axles do not fit
  EXPECT_THROW(four_axle_car(p), InputError);
}

TEST(VehicleModel, FreeMechanismIsReportedWithItsDofs) {
  VehicleDescription d;
  d.name = "floating";
  d.length = 2.0;
  RigidBody wheel;
  wheel.name = "wheelset_1";
  wheel.mass = 1000;
  wheel.offset = 1.0;
  wheel.height = 0.46;
  wheel.dofs = {DofKind::absent, DofKind::rail, DofKind::absent, DofKind::absent, DofKind::absent};
  wheel.wheelset = 0;
  RigidBody mass;
  mass.name = "mass";
  mass.mass = 500;
  mass.Jy = 10;
  mass.offset = 1.0;
  mass.dofs = {DofKind::absent, DofKind::independent, DofKind::absent, DofKind::independent, DofKind::absent};
  d.bodies = {mass, wheel};
  SuspensionUnit s;
  s.body_a = 0;
  s.body_b = 1;
  s.direction = 2;
  s.offset = 1.0;
  s.stiffness = 1e5;
  d.units = {s};  // holds Z but not the pitch V
  WheelsetContact c;
  c.body = 1;
  c.offset = 1.0;
  d.wheelsets = {c};
  try {
    VehicleModel m(d);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mass.V"), std::string::npos) << e.what();
  }
}

TEST(VehicleModel, SpeedZeroIsRejectedWithCreepAndAcceptedWithout) {
  const VehicleModel car = four_axle_car(ice3_trailer());
  EXPECT_THROW(car.speed_terms(0.0), InputError);
  SprungMassParameters p;
  p.offsets = {0.0};
  p.sprung_mass = {5750};
  p.stiffness = {1595e3};
  p.damping = {0};
  p.unsprung_mass = {0};
  const VehicleModel sm = sprung_masses(p);
  EXPECT_NO_THROW(sm.speed_terms(0.0));
}
