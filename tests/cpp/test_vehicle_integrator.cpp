// Whole-run vehicle passes: static loads on a smooth track, exact momentum balances of the
// recovered wheel-rail forces, a sprung mass against its closed-form steady state, Newmark
// order of convergence, Klingel hunting, contact loss, and the parallel train pass.
#include <gtest/gtest.h>

#include "test_vehicle_fixtures.hpp"
#include "trainbridge/common/errors.hpp"

using namespace tbv_test;

namespace {

NewmarkParameters average_acceleration() { return NewmarkParameters{}; }

// Sums over the bodies of the linear and angular momentum rates, and of the dynamic contact forces.
struct Balance {
  double vertical_inertia = 0, vertical_contact = 0;
  double lateral_inertia = 0, lateral_contact = 0;
  double roll_inertia = 0, roll_contact = 0;
  double pitch_inertia = 0, pitch_contact = 0;
};

Balance balance_at(const VehicleModel& m, const VehicleResponse& r, const RowMatrix& E, Eigen::Index s) {
  Balance b;
  const auto& d = m.description();
  for (std::size_t k = 0; k < d.bodies.size(); ++k) {
    const RigidBody& body = d.bodies[k];
    auto acc = [&](int c) -> double {
      const int i = m.dof_index(static_cast<int>(k), c);
      if (i >= 0) return r.a(s, i);
      if (body.dofs[c] == DofKind::rail) return E(s, 9 * body.wheelset + (c == comp_Z ? ch_ddz : ch_ddtheta));
      return 0.0;
    };
    const double x = -body.offset;  // forward abscissa
    b.vertical_inertia += body.mass * acc(comp_Z);
    b.lateral_inertia += body.mass * acc(comp_Y);
    b.roll_inertia += body.Jx * acc(comp_U) - body.height * body.mass * acc(comp_Y);
    b.pitch_inertia += body.Jy * acc(comp_V) - x * body.mass * acc(comp_Z);
  }
  const double b0 = m.half_contact_distance();
  for (Eigen::Index w = 0; w < m.n_wheelsets(); ++w) {
    const double dPl = r.forces(s, 4 * w) - m.static_wheel_loads()(w, 0);
    const double dPr = r.forces(s, 4 * w + 1) - m.static_wheel_loads()(w, 1);
    const double x = -m.wheelset_offsets()[w];
    b.vertical_contact += dPl + dPr;  // the rail pushes the vehicle up by P
    b.lateral_contact -= r.forces(s, 4 * w + 2) + r.forces(s, 4 * w + 3);
    b.roll_contact += b0 * (dPl - dPr);  // lateral forces act at rail level: no roll moment there
    b.pitch_contact -= x * (dPl + dPr);
  }
  return b;
}

}  // namespace

TEST(VehicleIntegrator, RigidSmoothTrackGivesTheStaticWheelLoads) {
  for (const VehicleModel& m : {four_axle_car(ice3_motor()), six_axle_car(ice3_trailer())}) {
    VehicleIntegrator integ(m, 80.0, 1e-3, average_acceleration());
    const RowMatrix E = RowMatrix::Zero(501, 9 * m.n_wheelsets());
    const VehicleResponse r = integ.run(E);
    double total = 0;
    for (Eigen::Index w = 0; w < m.n_wheelsets(); ++w) {
      for (int c = 0; c < 2; ++c) {
        EXPECT_EQ((r.forces.col(4 * w + c).array() - m.static_wheel_loads()(w, c)).abs().maxCoeff(), 0.0);
        total += m.static_wheel_loads()(w, c);
      }
      EXPECT_EQ(r.forces.col(4 * w + 2).cwiseAbs().maxCoeff(), 0.0);
    }
    EXPECT_NEAR(total, m.total_mass() * 9.81, 1e-9 * total) << "wheel loads sum to the weight";
    EXPECT_EQ(r.u.cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(VehicleIntegrator, WheelForcesSatisfyTheMomentumBalancesExactly) {
  // Vertical, lateral, roll and pitch balance of the whole vehicle: the suspension forces are
  // internal, so the dynamic contact forces must equal the inertia forces at every step.  Exact
  // up to round-off (relative 1e-9 of the inertia terms).
  CarParameters p = ice3_motor();
  p.k_gy = 2e5;
  for (const VehicleModel& m : {four_axle_car(p), six_axle_car(ice3_trailer())}) {
    const double V = 70.0, dt = 1e-3;
    VehicleIntegrator integ(m, V, dt, average_acceleration());
    const RowMatrix E = multisine_excitation(m, V, dt, 2000, 2e-3, 1e-3, 3e-3);
    const VehicleResponse r = integ.run(E);
    double scale[4] = {0, 0, 0, 0}, err[4] = {0, 0, 0, 0};
    for (Eigen::Index s = 0; s <= 2000; s += 7) {
      const Balance b = balance_at(m, r, E, s);
      const double in[4] = {b.vertical_inertia, b.lateral_inertia, b.roll_inertia, b.pitch_inertia};
      const double co[4] = {b.vertical_contact, b.lateral_contact, b.roll_contact, b.pitch_contact};
      for (int k = 0; k < 4; ++k) {
        scale[k] = std::max(scale[k], std::abs(in[k]));
        err[k] = std::max(err[k], std::abs(in[k] - co[k]));
      }
    }
    for (int k = 0; k < 4; ++k) {
      EXPECT_GT(scale[k], 1.0) << "balance " << k << " not excited";
      EXPECT_LE(err[k], 1e-9 * scale[k]) << m.name() << " balance " << k;
    }
  }
}

TEST(VehicleIntegrator, RigidTrackLiftAndRollLeaveTheWheelLoadsStatic) {
  // Constant lift and roll under all wheelsets: the vehicle moves as a rigid body (statically, from
  // the static initial state) and no suspension force changes.
  const VehicleModel m = four_axle_car(ice3_trailer());
  VehicleIntegrator integ(m, 50.0, 2e-3, average_acceleration());
  RowMatrix E = RowMatrix::Zero(301, 9 * m.n_wheelsets());
  for (Eigen::Index w = 0; w < m.n_wheelsets(); ++w) {
    E.col(9 * w + ch_z).setConstant(0.02);
    E.col(9 * w + ch_theta).setConstant(0.004);
  }
  const VehicleResponse r = integ.run(E);
  for (Eigen::Index w = 0; w < m.n_wheelsets(); ++w)
    for (int c = 0; c < 4; ++c) {
      const double P0 = c < 2 ? m.static_wheel_loads()(w, c) : 0.0;
      EXPECT_NEAR((r.forces.col(4 * w + c).array() - P0).abs().maxCoeff(), 0.0, 1e-7 * 7e4);
    }
  EXPECT_NEAR(r.u(300, dof(m, "car_body.Z")), 0.02, 1e-12);
  EXPECT_NEAR(r.u(300, dof(m, "bogie_2.U")), 0.004, 1e-12);
  EXPECT_LE(r.a.cwiseAbs().maxCoeff(), 1e-9);
}

TEST(VehicleIntegrator, SprungMassFollowsTheClosedFormSteadyState) {
  // One sprung mass m on k, c over an unsprung mass mu that follows z = A sin(w t):
  // Z = Re(H A e^{iwt}), H = (k + i w c) / (k - w^2 m + i w c); wheel force
  // P = (m + mu) g + mu z'' - k (Z - z) - c (Z' - z').  Started on the steady state, so the
  // only error is Newmark's period error (w dt)^2 / 12 per radian: ~3e-6 here.
  SprungMassParameters p;
  p.offsets = {0.0};
  p.sprung_mass = {5750};
  p.stiffness = {1595e3};
  p.damping = {2.0e4};
  p.unsprung_mass = {700};
  const VehicleModel m = sprung_masses(p);
  const double dt = 5e-4, A = 3e-3, om = 2 * M_PI * 3.1;
  const Eigen::Index N = 4000;
  const std::complex<double> i1(0, 1);
  const std::complex<double> H = (p.stiffness[0] + i1 * om * p.damping[0]) /
                                 (p.stiffness[0] - om * om * p.sprung_mass[0] + i1 * om * p.damping[0]);
  RowMatrix E = RowMatrix::Zero(N + 1, 9);
  for (Eigen::Index s = 0; s <= N; ++s) {
    const double t = s * dt;
    E(s, ch_z) = A * std::sin(om * t);
    E(s, ch_dz) = A * om * std::cos(om * t);
    E(s, ch_ddz) = -A * om * om * std::sin(om * t);
  }
  VehicleIntegrator integ(m, 10.0, dt, average_acceleration());
  PassOptions opt;
  opt.initial = InitialState::given;
  opt.u0 = Vector::Constant(1, std::imag(H * A));                      // Z(0) = Im(H A e^{0})
  opt.v0 = Vector::Constant(1, std::real(H * A * i1 * om) * 0 + std::imag(H * A * i1 * om));
  const VehicleResponse r = integ.run(E, opt);
  double err = 0, ferr = 0;
  const double g = 9.81, k = p.stiffness[0], c = p.damping[0];
  for (Eigen::Index s = 0; s <= N; ++s) {
    const double t = s * dt;
    const std::complex<double> ph = std::exp(i1 * om * t);
    const double Z = std::imag(H * A * ph), Zd = std::imag(H * A * i1 * om * ph);
    const double z = E(s, ch_z), zd = E(s, ch_dz), zdd = E(s, ch_ddz);
    const double P = (p.sprung_mass[0] + p.unsprung_mass[0]) * g + p.unsprung_mass[0] * zdd - k * (Z - z) -
                     c * (Zd - zd);
    err = std::max(err, std::abs(r.u(s, 0) - Z));
    ferr = std::max(ferr, std::abs(r.forces(s, 0) + r.forces(s, 1) - P));
  }
  EXPECT_LE(err, 2e-4 * A * std::abs(H));
  EXPECT_LE(ferr, 2e-4 * k * A * std::abs(H));
}

TEST(VehicleIntegrator, NewmarkConvergesAtSecondOrderOnAVehicleRun) {
  // Same smooth excitation sampled on grids dt, dt/2, dt/4 (dt = 2 ms); errors against dt/32.  Average
  // acceleration and HHT-alpha are both second order: each halving divides the error by ~4.
  const VehicleModel m = four_axle_car(ice3_motor());
  const double V = 60.0, T = 1.0;
  for (double alpha : {0.0, -0.1}) {
    NewmarkParameters nm;
    nm.alpha = alpha;
    nm.gamma = 0.5 - alpha;
    nm.beta = 0.25 * (1 - alpha) * (1 - alpha);
    auto run = [&](int refine) {
      const double dt = 2e-3 / refine;
      const Eigen::Index N = static_cast<Eigen::Index>(std::llround(T / dt));
      VehicleIntegrator integ(m, V, dt, nm);
      const RowMatrix E = multisine_excitation(m, V, dt, N, 2e-3, 1e-3, 2e-3);
      PassOptions opt;
      opt.initial = InitialState::rest;
      const VehicleResponse r = integ.run(E, opt);
      return RowMatrix(r.u.row(N));  // state at t = T
    };
    const RowMatrix ref = run(32);
    const double e1 = (run(1) - ref).norm(), e2 = (run(2) - ref).norm(), e4 = (run(4) - ref).norm();
    EXPECT_GT(e1 / e2, 3.4) << "alpha " << alpha;
    EXPECT_LT(e1 / e2, 4.6) << "alpha " << alpha;
    EXPECT_GT(e2 / e4, 3.4) << "alpha " << alpha;
    EXPECT_LT(e2 / e4, 4.6) << "alpha " << alpha;
  }
}

TEST(VehicleIntegrator, FreeConedWheelsetHuntsWithTheKlingelWavelength) {
  // docs/verification.md §7a: lambda_K = 2 pi sqrt(b r0 / lambda_e) = 8.2523 m for b = 0.75,
  // r0 = 0.46, lambda_e = 0.2.  Very stiff creep approaches the kinematic limit; tolerance 1 %.
  WheelsetParameters p;
  p.m_w = 1800;
  p.J_wx = 1100;
  p.J_wz = 1100;
  p.f11 = p.f22 = 1e9;
  p.conicity = 0.2;
  const VehicleModel m = single_wheelset(p);
  const double V = 300 / 3.6, dt = 1e-4;
  const Eigen::Index N = 6000;
  VehicleIntegrator integ(m, V, dt, average_acceleration());
  PassOptions opt;
  opt.initial = InitialState::given;
  opt.u0 = Vector::Zero(2);
  opt.u0[dof(m, "wheelset_1.Y")] = 1e-3;
  opt.v0 = Vector::Zero(2);
  const VehicleResponse r = integ.run(RowMatrix::Zero(N + 1, 9), opt);
  const int y = dof(m, "wheelset_1.Y");
  std::vector<double> crossings;
  for (Eigen::Index s = 1; s <= N; ++s) {
    const double a = r.u(s - 1, y), b = r.u(s, y);
    if ((a < 0) != (b < 0)) crossings.push_back((s - 1 + a / (a - b)) * dt);
  }
  ASSERT_GE(crossings.size(), 6u);
  const double half_period = (crossings.back() - crossings.front()) / (crossings.size() - 1);
  const double wavelength = 2 * half_period * V;
  EXPECT_NEAR(wavelength, 8.2523, 0.01 * 8.2523);
}

TEST(VehicleIntegrator, NegativeWheelLoadRaisesNamingVehicleWheelAndTime) {
  const VehicleModel m = four_axle_car(ice3_trailer());
  VehicleIntegrator integ(m, 50.0, 1e-3, average_acceleration());
  RowMatrix E = RowMatrix::Zero(201, 36);
  E.block(120, 9 * 1 + ch_ddz, 81, 1).setConstant(-100.0);  // rail of wheelset 2 drops away fast
  try {
    integ.run(E);
    FAIL() << "no error";
  } catch (const SolverError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("ice3_trailer"), std::string::npos) << msg;
    EXPECT_NE(msg.find("wheelset 2"), std::string::npos) << msg;
    EXPECT_NE(msg.find("t = 0.12 s"), std::string::npos) << msg;
  }
  PassOptions opt;
  opt.check_wheel_loads = false;
  EXPECT_LT(integ.run(E, opt).forces(150, 4), 0.0);
}

TEST(VehicleIntegrator, RejectsBadInput) {
  const VehicleModel m = four_axle_car(ice3_trailer());
  EXPECT_THROW(VehicleIntegrator(m, 50.0, 0.0, average_acceleration()), InputError);
  EXPECT_THROW(VehicleIntegrator(m, 0.0, 1e-3, average_acceleration()), InputError);
  VehicleIntegrator integ(m, 50.0, 1e-3, average_acceleration());
  EXPECT_THROW(integ.run(RowMatrix::Zero(10, 35)), InputError);
  RowMatrix E = RowMatrix::Zero(10, 36);
  E(3, 5) = std::nan("");
  EXPECT_THROW(integ.run(E), InputError);
  E.setZero();
  EXPECT_THROW(integ.run(E, RowMatrix::Zero(10, 4), PassOptions{}), InputError) << "rail_yaw without yaw DOF";
}

TEST(VehicleIntegrator, FloorAccelerationsFollowRigidBodyKinematics) {
  CarParameters p = ice3_motor();
  p.floor_height = -0.5;
  const VehicleModel m = four_axle_car(p);
  const double V = 70, dt = 1e-3;
  VehicleIntegrator integ(m, V, dt, average_acceleration());
  const RowMatrix E = multisine_excitation(m, V, dt, 500, 2e-3, 1e-3, 3e-3);
  PassOptions opt;
  opt.floor_points.resize(2, 2);
  opt.floor_points << 0.0, 0.0, 8.0, -1.2;
  const VehicleResponse r = integ.run(E, opt);
  ASSERT_EQ(r.floor_accel.cols(), 4);
  const int Y = dof(m, "car_body.Y"), Z = dof(m, "car_body.Z"), U = dof(m, "car_body.U"),
            Vp = dof(m, "car_body.V"), W = dof(m, "car_body.W");
  for (Eigen::Index s : {100, 333, 500}) {
    EXPECT_NEAR(r.floor_accel(s, 0), r.a(s, Y) + 0.5 * r.a(s, U), 1e-12);
    EXPECT_NEAR(r.floor_accel(s, 1), r.a(s, Z), 1e-12);
    EXPECT_NEAR(r.floor_accel(s, 2), r.a(s, Y) + 8.0 * r.a(s, W) + 0.5 * r.a(s, U), 1e-12);
    EXPECT_NEAR(r.floor_accel(s, 3), r.a(s, Z) - 1.2 * r.a(s, U) - 8.0 * r.a(s, Vp), 1e-12);
  }
}

TEST(TrainPass, ParallelResultsAreIdenticalToSerial) {
  const double V = 80, dt = 1e-3;
  std::vector<VehicleIntegrator> integrators;
  integrators.emplace_back(four_axle_car(ice3_motor()), V, dt, average_acceleration());
  integrators.emplace_back(four_axle_car(ice3_trailer()), V, dt, average_acceleration());
  std::vector<RowMatrix> excitations;
  std::vector<TrainJob> jobs;
  for (int k = 0; k < 7; ++k)
    excitations.push_back(multisine_excitation(integrators[k % 2].model(), V, dt, 1500, 1e-3 * (1 + 0.1 * k),
                                               5e-4, 1e-3));
  for (int k = 0; k < 7; ++k) {
    TrainJob job;
    job.integrator = &integrators[k % 2];
    new (&job.excitation) ConstStridedMap(excitations[k].data(), excitations[k].rows(), excitations[k].cols(),
                                          Eigen::OuterStride<>(excitations[k].cols()));
    job.options.floor_points = RowMatrix::Zero(1, 2);
    jobs.push_back(job);
  }
  const auto serial = run_train(jobs, 1);
  const auto parallel = run_train(jobs, 2);
  const auto many = run_train(jobs, 0);
  ASSERT_EQ(serial.size(), 7u);
  for (int k = 0; k < 7; ++k) {
    EXPECT_TRUE(serial[k].forces == parallel[k].forces) << k;
    EXPECT_TRUE(serial[k].u == parallel[k].u) << k;
    EXPECT_TRUE(serial[k].floor_accel == many[k].floor_accel) << k;
  }
}

TEST(TrainPass, FirstFailingVehicleIsReportedWithItsLabel) {
  const VehicleModel m = four_axle_car(ice3_trailer());
  VehicleIntegrator integ(m, 50.0, 1e-3, average_acceleration());
  RowMatrix ok = RowMatrix::Zero(101, 36), bad = RowMatrix::Zero(101, 36);
  bad.block(40, ch_ddz, 61, 1).setConstant(-100.0);
  std::vector<TrainJob> jobs(3);
  for (int k = 0; k < 3; ++k) {
    const RowMatrix& E = k == 1 ? bad : ok;
    jobs[k].integrator = &integ;
    new (&jobs[k].excitation) ConstStridedMap(E.data(), E.rows(), E.cols(), Eigen::OuterStride<>(E.cols()));
    jobs[k].options.label = "vehicle " + std::to_string(k + 1) + " of the train";
  }
  try {
    run_train(jobs, 2);
    FAIL() << "no error";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("vehicle 2 of the train"), std::string::npos) << e.what();
  }
}

TEST(TrainPass, DeckAddedInPlaceAndForcesWrittenToStridedColumnsEqualTheSummedExcitation) {
  // The ISI hands the irregularity and the deck motion as separate whole-train arrays and takes
  // the forces in one whole-train array: vehicle 2 of 2 reads and writes its own columns.  The
  // pass must equal a pass over the summed, contiguous excitation bit for bit (the same additions
  // and the same blocked products), at a block boundary too (1500 steps > 256).
  const double V = 80, dt = 1e-3;
  const Eigen::Index steps = 1500;
  VehicleIntegrator second(four_axle_car(ice3_trailer()), V, dt, average_acceleration());
  const RowMatrix irr = multisine_excitation(second.model(), V, dt, steps, 1e-3, 5e-4, 1e-3);
  const RowMatrix deck = multisine_excitation(second.model(), V, dt, steps, 2e-3, 1e-4, 3e-4);
  const RowMatrix summed = irr + deck;
  const VehicleResponse reference = second.run(summed);
  // whole-train arrays: 4 wheelsets of the first vehicle, then 4 of the second
  const Eigen::Index rows = irr.rows();
  RowMatrix train_irr = RowMatrix::Constant(rows, 72, 7.0), train_deck = RowMatrix::Constant(rows, 72, -3.0);
  train_irr.rightCols(36) = irr;
  train_deck.rightCols(36) = deck;
  RowMatrix train_forces = RowMatrix::Constant(rows, 32, 42.0);
  std::vector<TrainJob> jobs(1);
  jobs[0].integrator = &second;
  new (&jobs[0].excitation) ConstStridedMap(train_irr.data() + 36, rows, 36, Eigen::OuterStride<>(72));
  new (&jobs[0].deck) ConstStridedMap(train_deck.data() + 36, rows, 36, Eigen::OuterStride<>(72));
  new (&jobs[0].forces) StridedMap(train_forces.data() + 16, rows, 16, Eigen::OuterStride<>(32));
  const auto out = run_train(jobs, 1);
  EXPECT_EQ(out[0].forces.rows(), 0);
  EXPECT_TRUE(train_forces.rightCols(16) == reference.forces);
  EXPECT_TRUE((train_forces.leftCols(16).array() == 42.0).all());  // the first vehicle's columns untouched
  EXPECT_TRUE(out[0].u == reference.u);
  EXPECT_TRUE(out[0].a == reference.a);
}
