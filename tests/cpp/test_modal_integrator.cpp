// ModalBridgeIntegrator with one mode against the single-degree-of-freedom oscillator it must be:
// q'' + 2 zeta omega q' + omega^2 q = phi^T f, under a constant force standing at midspan, from rest.
//
// References: (1) the discrete solution of Newmark's average-acceleration rule (the trapezoidal
// rule): undamped, from rest under a constant p with a0 = p, q_n = (p / omega^2) (1 - cos(n theta)),
// theta = 2 atan(omega dt / 2) (its amplification matrix has unit eigenvalues exp(+-i theta);
// Hughes, The Finite Element Method, 2000, §9.3) - exact to rounding; (2) the Duhamel integral of
// the step load, q(t) = (p / omega^2) [1 - exp(-zeta omega t) (cos(omega_d t) + zeta omega /
// omega_d sin(omega_d t))] (Chopra, Dynamics of Structures, eq. 4.3.4), to Newmark's period error.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "trainbridge/bridge/generators.hpp"
#include "trainbridge/bridge/modal_analysis.hpp"
#include "trainbridge/bridge/modal_integrator.hpp"
#include "trainbridge/common/channels.hpp"
#include "test_pass_fixtures.hpp"

using namespace trainbridge;
using namespace trainbridge::bridge;

namespace {

struct StandingForce {
  static constexpr double L = 32.0, P = 2.0e5, dt = 2.0e-3;
  static constexpr int elements = 16, mid_node = elements / 2;
  std::shared_ptr<BridgeModel> model = std::make_shared<BridgeModel>(make_girder(1, L, elements, box_girder_section()));
  ModalResult modes = compute_modes(*model, 1);
  double omega = std::sqrt(modes.omega_squared[0]);
  // the mode's vertical displacement at midspan (mass-normalised shape)
  double phi_mid = modes.shapes(model->dof_map()[static_cast<std::size_t>(6 * mid_node + 2)], 0);

  // Midspan uz history of n_samples under P (down) at midspan, one mode of damping ratio zeta.
  std::vector<double> midspan(Index n_samples, double zeta) const {
    const testing_fixtures::SingleContact standing(n_samples, dt, L / 2, 0.0, L, [](Index) { return P; });
    const std::vector<double>& position = standing.position;
    std::vector<double> u(position.size() * 6), a(position.size() * 6);
    PassOutputs out;
    out.record_nodes = {mid_node};
    out.node_displacement = u.data();
    out.node_acceleration = a.data();
    ModalBridgeIntegrator integrator(model, modes.omega_squared, modes.shapes, Vector::Constant(1, zeta), dt,
                                     NewmarkParameters{});
    integrator.run_pass(standing.loads(), out);
    std::vector<double> mid(position.size());
    for (std::size_t k = 0; k < mid.size(); ++k) mid[k] = u[6 * k + 2];
    return mid;
  }
  // modal force of P down at midspan, on both rails alike: phi^T f = -P phi_mid (f_z = -P at the
  // midspan node, no roll moment; the Hermite rows at a node are exactly its uz)
  double modal_force() const { return -P * phi_mid; }
};

}  // namespace

// Undamped: the discrete Newmark solution, to rounding (1e-12 of the static deflection: a few
// hundred steps of O(eps) recursion).
TEST(ModalIntegrator, OneUndampedModeIsTheDiscreteNewmarkOscillator) {
  StandingForce s;
  ASSERT_GT(std::abs(s.phi_mid), 0.0);
  const Index n = 400;  // 2.5 periods of the 6.3 Hz mode
  const std::vector<double> mid = s.midspan(n, 0.0);
  const double theta = 2.0 * std::atan(s.omega * StandingForce::dt / 2.0);
  const double q_static = s.modal_force() / (s.omega * s.omega);
  double worst = 0.0;
  for (Index k = 0; k < n; ++k) {
    const double expected = s.phi_mid * q_static * (1.0 - std::cos(theta * static_cast<double>(k)));
    worst = std::max(worst, std::abs(mid[static_cast<std::size_t>(k)] - expected));
  }
  EXPECT_LT(worst, 1e-12 * std::abs(s.phi_mid * q_static));
}

// Damped (zeta = 5 %): the continuous Duhamel solution, within Newmark's phase error.  The phase
// lag after t is omega t ((omega dt)^2 / 12) = 0.016 rad at t = 0.8 s (omega dt = 0.079), so the
// response differs by at most ~0.016 of its dynamic amplitude (<= the static value): 2e-2 of it.
TEST(ModalIntegrator, OneDampedModeFollowsDuhamelsStepResponse) {
  StandingForce s;
  const double zeta = 0.05, dt = StandingForce::dt;
  const Index n = 401;
  const std::vector<double> mid = s.midspan(n, zeta);
  const double q_static = s.modal_force() / (s.omega * s.omega);
  const double omega_d = s.omega * std::sqrt(1.0 - zeta * zeta);
  double worst = 0.0;
  for (Index k = 0; k < n; ++k) {
    const double t = dt * static_cast<double>(k);
    const double q = q_static * (1.0 - std::exp(-zeta * s.omega * t) *
                                           (std::cos(omega_d * t) + zeta * s.omega / omega_d * std::sin(omega_d * t)));
    worst = std::max(worst, std::abs(mid[static_cast<std::size_t>(k)] - s.phi_mid * q));
  }
  EXPECT_LT(worst, 2e-2 * std::abs(s.phi_mid * q_static));
  RecordProperty("error_over_static", std::to_string(worst / std::abs(s.phi_mid * q_static)));
  // and the phase error bound is not loose by orders: the two differ visibly at this step
  EXPECT_GT(worst, 1e-5 * std::abs(s.phi_mid * q_static));
}
