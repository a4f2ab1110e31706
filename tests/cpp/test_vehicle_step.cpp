// The vehicle step operator (VehicleStep) on its own: a free vibration against the exact Newmark
// recurrence and the analytic frequency, its forces against the sprung mass's force balance, and
// its step coupling (the slope of the forces in the excitation of the step) against a difference
// of two steps and against the variable-speed route.
#include <gtest/gtest.h>

#include <cmath>

#include "test_vehicle_fixtures.hpp"
#include "trainbridge/vehicle/vehicle_step.hpp"

namespace {

using namespace tbv_test;

constexpr double g_n = 9.81;  // the models' gravity [m/s^2]

SprungMassParameters one_sprung_mass(double damping) {
  SprungMassParameters p;
  p.offsets = {0.0};
  p.sprung_mass = {5750};
  p.stiffness = {1595e3};
  p.damping = {damping};
  p.unsprung_mass = {700};
  return p;
}

// Steps the operator n_steps from [u0 0 a0] on a rigid, smooth track (zero excitation).
RowMatrix free_vibration(const VehicleStep& step, double u0, double a0, Eigen::Index n_steps, RowMatrix* forces) {
  StepWorkspace ws(step, 1);
  const StepMode mode;
  RowMatrix S(n_steps + 1, 3), G = RowMatrix::Zero(1, 1), E = RowMatrix::Zero(1, 9);
  S.row(0) << u0, 0.0, a0;
  step.forcing(E, E, nullptr, nullptr, mode, G, ws);
  forces->resize(n_steps + 1, 4);
  for (Eigen::Index s = 0; s <= n_steps; ++s) {
    if (s > 0) step.advance(&S(s - 1, 0), G.data(), G.data(), &S(s, 0), ws);
    step.forces(E, E, S.row(s), nullptr, mode, forces->row(s), ws);
  }
  return S;
}

}  // namespace

TEST(VehicleStep, FreeVibrationFollowsTheExactNewmarkRecurrence) {
  // Average acceleration (beta = 1/4, gamma = 1/2) is the trapezoidal rule on [u, v]; undamped, its
  // amplification is the Cayley transform of [[0, 1], [-w^2, 0]], a rotation by Omega with
  // tan(Omega / 2) = w dt / 2 (Hughes, The Finite Element Method, 2000, section 9.3.2): from
  // u(0) = A, v(0) = 0 the discrete solution is exactly u_n = A cos(n Omega).  Tolerance: rounding
  // of 4000 steps of a unit-norm recurrence (~4000 x 1e-16 ~ 1e-12 relative).
  const SprungMassParameters p = one_sprung_mass(0.0);
  const VehicleModel m = sprung_masses(p);
  ASSERT_EQ(m.n_dofs(), 1);
  const double dt = 2e-3, A = 5e-3, k = p.stiffness[0], ms = p.sprung_mass[0];
  const double w = std::sqrt(k / ms), Omega = 2.0 * std::atan(0.5 * w * dt);
  const VehicleStep step(m, 20.0, dt, NewmarkParameters{});
  const Eigen::Index N = 4000;
  RowMatrix F;
  const RowMatrix S = free_vibration(step, A, -w * w * A, N, &F);
  double err = 0.0, ferr = 0.0;
  for (Eigen::Index s = 0; s <= N; ++s) {
    err = std::max(err, std::abs(S(s, 0) - A * std::cos(s * Omega)));
    // wheel load of the sprung mass over a rigid unsprung one: (m + mu) g - k u (undamped), split
    // equally between the wheels of the one wheelset
    const double P = (ms + p.unsprung_mass[0]) * g_n - k * S(s, 0);
    ferr = std::max(ferr, std::abs(F(s, 0) + F(s, 1) - P));
  }
  EXPECT_LE(err, 1e-12 * A);
  EXPECT_LE(ferr, 1e-9 * (ms + p.unsprung_mass[0]) * g_n);  // 1e-9: P0 ~ 6e4 N summed with k u ~ 8e3 N
}

TEST(VehicleStep, PeriodMatchesTheAnalyticFrequencyWithinTheNewmarkElongation) {
  // Zero crossings of the free vibration give the period; analytic T = 2 pi sqrt(m / k).  The
  // average-acceleration period elongation is (w dt)^2 / 12 to leading order (Chopra, Dynamics of
  // Structures, 4th ed., Fig. 5.5.2); with w dt = 0.033 that is 9.3e-5, the test allows 1.5 x that
  // (the crossing times are interpolated linearly between steps: error O((w dt)^2 / 8) per crossing,
  // averaged over 30 periods to ~1e-6).
  const SprungMassParameters p = one_sprung_mass(0.0);
  const VehicleModel m = sprung_masses(p);
  const double dt = 2e-3, k = p.stiffness[0], ms = p.sprung_mass[0], w = std::sqrt(k / ms);
  const double T = 2 * M_PI / w;
  const VehicleStep step(m, 20.0, dt, NewmarkParameters{});
  const Eigen::Index N = static_cast<Eigen::Index>(31 * T / dt);
  RowMatrix F;
  const RowMatrix S = free_vibration(step, 1e-3, -w * w * 1e-3, N, &F);
  std::vector<double> up;  // upward zero crossings
  for (Eigen::Index s = 1; s <= N; ++s)
    if (S(s - 1, 0) < 0.0 && S(s, 0) >= 0.0) up.push_back((s - 1 + S(s - 1, 0) / (S(s - 1, 0) - S(s, 0))) * dt);
  ASSERT_GE(up.size(), 30u);
  const double T_num = (up.back() - up.front()) / static_cast<double>(up.size() - 1);
  const double elongation = (w * dt) * (w * dt) / 12.0;
  EXPECT_NEAR(T_num / T - 1.0, elongation, 0.5 * elongation);
}

TEST(VehicleStep, StepCouplingIsTheSlopeOfTheForcesInTheExcitationOfTheStep) {
  // The coupled solver relies on F_{n+1}(e) = F_{n+1}(0) + step_coupling() e: compared with the
  // difference of two steps from the same state (linear in e; tolerance: rounding of forces ~1e5 N).
  const VehicleModel m = four_axle_car(ice3_trailer());
  const double V = 70.0, dt = 1e-3;
  const VehicleStep step(m, V, dt, NewmarkParameters::hht(-0.1));
  StepWorkspace ws(step, 1);
  const Eigen::Index n = m.n_dofs(), ne = 9 * m.n_wheelsets(), nf = 4 * m.n_wheelsets();
  const StepMode mode;
  RowMatrix s0 = RowMatrix::Random(1, 3 * n) * 1e-3, g0(1, n), g1(1, n), s1(1, 3 * n), F0(1, nf), F1(1, nf);
  const RowMatrix e0 = RowMatrix::Zero(1, ne), e1 = RowMatrix::Random(1, ne) * 1e-3;
  step.forcing(e0, e0, nullptr, nullptr, mode, g0, ws);
  step.advance(s0.data(), g0.data(), g0.data(), s1.data(), ws);
  step.forces(e0, e0, s1, nullptr, mode, F0, ws);
  step.forcing(e1, e1, nullptr, nullptr, mode, g1, ws);
  step.advance(s0.data(), g0.data(), g1.data(), s1.data(), ws);
  step.forces(e1, e1, s1, nullptr, mode, F1, ws);
  const Vector predicted = step.step_coupling() * e1.row(0).transpose();
  const Vector measured = (F1 - F0).row(0).transpose();
  EXPECT_LE((predicted - measured).cwiseAbs().maxCoeff(), 1e-9 * F0.cwiseAbs().maxCoeff());

  // The variable-speed route (S0 factorised without creep, the creep damping by a Woodbury
  // correction) at the same speed gives the same slope (tolerance: conditioning of S ~1e6 x 1e-16).
  Matrix at_speed(nf, ne);
  step.step_coupling(1.0 / V, at_speed, ws);
  EXPECT_LE((at_speed - step.step_coupling()).cwiseAbs().maxCoeff(), 1e-8 * step.step_coupling().cwiseAbs().maxCoeff());
}

TEST(VehicleStep, VariableStepAtConstantSpeedEqualsTheConstantStep) {
  // Two formulations of the same HHT-alpha step (premultiplied forcing on the factor of S at V;
  // the forcing itself on S0 with the creep damping by Woodbury): the same state after 200 steps of
  // a multi-sine excitation (tolerance: rounding growth over 200 steps of a stable recurrence).
  const VehicleModel m = four_axle_car(ice3_trailer());
  const double V = 70.0, dt = 1e-3;
  const VehicleStep step(m, V, dt, NewmarkParameters::hht(-0.05));
  StepWorkspace ws(step, 1);
  const Eigen::Index n = m.n_dofs(), N = 200;
  const RowMatrix E = multisine_excitation(m, V, dt, N, 2e-3, 5e-4, 2e-3);
  StepMode constant, variable;
  variable.variable = true;
  const double r = 1.0 / V;
  Vector sc = Vector::Zero(3 * n), sv = sc, tmp(3 * n);
  RowMatrix gc_old(1, n), gc(1, n), fv_old(1, n), fv(1, n);
  step.forcing(E.row(0), E.row(0), &r, nullptr, constant, gc_old, ws);
  step.forcing(E.row(0), E.row(0), &r, nullptr, variable, fv_old, ws);
  for (Eigen::Index s = 1; s <= N; ++s) {
    step.forcing(E.row(s), E.row(s), &r, nullptr, constant, gc, ws);
    step.forcing(E.row(s), E.row(s), &r, nullptr, variable, fv, ws);
    step.advance(sc.data(), gc_old.data(), gc.data(), tmp.data(), ws);
    sc = tmp;
    step.advance_variable(sv.data(), fv_old.data(), fv.data(), r, r, tmp.data(), ws);
    sv = tmp;
    gc_old = gc;
    fv_old = fv;
  }
  EXPECT_LE((sc - sv).cwiseAbs().maxCoeff(), 1e-9 * sc.cwiseAbs().maxCoeff());
}

TEST(VehicleStep, WheelLoadCheckNamesTheWheelTheStepAndTheTime) {
  const double forces[8] = {5e4, 5e4, 0, 0, 5e4, -12.5, 0, 0};
  EXPECT_NO_THROW(check_wheel_loads("vehicle 'x'", forces, 1, 3, 1e-3));
  try {
    check_wheel_loads("vehicle 'x'", forces, 2, 250, 1e-3);
    FAIL() << "no SolverError";
  } catch (const SolverError& e) {
    const std::string msg = e.what();
    for (const char* frag : {"vehicle 'x'", "right wheel of wheelset 2", "P = -12.5", "t = 0.25 s", "step 250",
                             "contact loss"})
      EXPECT_NE(msg.find(frag), std::string::npos) << frag << " in " << msg;
  }
}
