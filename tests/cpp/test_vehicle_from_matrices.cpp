// VehicleModel::from_matrices: a vehicle rebuilt from the full matrices of a native model must
// reproduce the native model's forces; bad specs raise InputError naming the problem.
// Reference: the native VehicleDescription model (a second method inside the project) and
// docs/conventions.md ("Vehicle model", "Vehicles from matrices").
#include <gtest/gtest.h>

#include "test_vehicle_fixtures.hpp"
#include "trainbridge/common/errors.hpp"

using namespace tbv_test;

namespace {

LinearVehicleSpec spec_from(const VehicleModel& native, double speed) {
  const FullMatrices f = native.full_matrices(speed);
  LinearVehicleSpec s;
  s.name = native.name() + " (matrices)";
  s.M = f.M;
  s.C = f.C;
  s.K = f.K;
  s.dof_labels = f.dof_labels;
  for (Index w = 0; w < native.n_wheelsets(); ++w)
    s.wheelsets.push_back({native.wheelset_offsets()[w], f.rail_dofs[w][0], f.rail_dofs[w][1], f.rail_dofs[w][2]});
  s.gravity = native.description().gravity;
  s.half_contact_distance = native.half_contact_distance();
  s.wheel_radius = native.wheel_radius();
  s.length = native.length();
  s.car_body = f.car_body;
  s.floor_height = native.description().floor_height;
  return s;
}

std::string message_of(const LinearVehicleSpec& s) {
  try {
    VehicleModel::from_matrices(s);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

// The ICE3 trailer (19 DOFs, lateral creep) at 300 km/h: creep folded into C at that speed.
TEST(VehicleFromMatrices, RebuiltIce3PassMatchesTheNativeModelToRoundOff) {
  const VehicleModel native = four_axle_car(ice3_trailer());
  const double V = 300.0 / 3.6, dt = 1e-3;
  const VehicleModel rebuilt = VehicleModel::from_matrices(spec_from(native, V));
  ASSERT_EQ(rebuilt.n_dofs(), native.n_dofs());
  EXPECT_EQ(rebuilt.kind(), "matrices");
  // Static loads from gravity through the vertical rigid-body mode vs the native load path:
  // both are one linear solve of the same K (round-off ~1e-12 of the load).
  EXPECT_LT((rebuilt.static_wheel_loads() - native.static_wheel_loads()).cwiseAbs().maxCoeff(),
            1e-9 * native.static_wheel_loads().maxCoeff());
  NewmarkParameters nm;
  const VehicleIntegrator a(native, V, dt, nm), b(rebuilt, V, dt, nm);
  const RowMatrix E = multisine_excitation(native, V, dt, 2000, 2e-3, 5e-4, 2e-3);
  PassOptions opt;
  opt.floor_points = RowMatrix::Zero(1, 2);
  opt.floor_points << 5.0, 1.0;
  const VehicleResponse ra = a.run(E, opt), rb = b.run(E, opt);
  const RowMatrix dyn = ra.forces.rowwise() - ra.forces.row(0);
  // The same matrices reach the integrator through another assembly order: round-off only.
  EXPECT_LT((ra.forces - rb.forces).cwiseAbs().maxCoeff(), 1e-10 * ra.forces.cwiseAbs().maxCoeff());
  EXPECT_GT(dyn.rightCols(2).cwiseAbs().maxCoeff(), 1e3);  // the lateral channels were excited
  EXPECT_LT((ra.floor_accel - rb.floor_accel).cwiseAbs().maxCoeff(), 1e-9 * ra.floor_accel.cwiseAbs().maxCoeff());
}

TEST(VehicleFromMatrices, RejectsMassCouplingToARailDof) {
  LinearVehicleSpec s = spec_from(two_axle_car([] {
                                    TwoAxleCarParameters p;
                                    p.name = "half_car";
                                    p.m_c = 3e4; p.J_cy = 1e6; p.k = 1e6; p.c = 1e4; p.m_w = 1500;
                                    p.l = 5.0; p.length = 14.0;
                                    return p;
                                  }()),
                                  0.0);
  const int z = s.wheelsets[0].z;
  s.M(0, z) = s.M(z, 0) = 12.5;
  const std::string msg = message_of(s);
  EXPECT_NE(msg.find("mass coupling between independent DOF car_body.Z and rail-following DOF wheelset_1.Z"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("got 12.5"), std::string::npos) << msg;
}

TEST(VehicleFromMatrices, RejectsBadSpecsWithClearMessages) {
  TwoAxleCarParameters p;
  p.name = "half_car";
  p.m_c = 3e4; p.J_cy = 1e6; p.k = 1e6; p.c = 1e4; p.m_w = 1500; p.l = 5.0; p.length = 14.0;
  const LinearVehicleSpec good = spec_from(two_axle_car(p), 0.0);
  EXPECT_NO_THROW(VehicleModel::from_matrices(good));
  {
    LinearVehicleSpec s = good;
    s.C = Matrix::Zero(3, 3);
    EXPECT_NE(message_of(s).find("C: expected 4 x 4 (the shape of M), got 3 x 3"), std::string::npos)
        << message_of(s);
  }
  {
    LinearVehicleSpec s = good;
    s.wheelsets[1].z = s.wheelsets[0].z;
    EXPECT_NE(message_of(s).find("is named twice"), std::string::npos) << message_of(s);
  }
  {
    LinearVehicleSpec s = good;
    s.wheelsets[1].roll = 7;
    EXPECT_NE(message_of(s).find("roll DOF 7 out of range: expected 0 .. 3"), std::string::npos) << message_of(s);
  }
  {
    LinearVehicleSpec s = good;  // no spring on the pitch: a mechanism
    const int pitch = 1;
    s.K.row(pitch).setZero();
    s.K.col(pitch).setZero();
    s.C.row(pitch).setZero();
    s.C.col(pitch).setZero();
    EXPECT_NE(message_of(s).find("a mechanism"), std::string::npos) << message_of(s);
    EXPECT_NE(message_of(s).find("car_body.V"), std::string::npos) << message_of(s);
  }
}
