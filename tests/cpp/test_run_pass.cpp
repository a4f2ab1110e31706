// BridgeIntegrator::run_pass against Frýba's moving-force series on a simply supported beam.
//
// Frýba, L. (1972) Vibration of Solids and Structures under Moving Loads, ch. 1 (docs/verification.md
// §1): a constant force P moving at speed v over an undamped Euler-Bernoulli beam of span L,
// bending stiffness EI and mass per length mu, from rest, has in the forced phase (0 <= t <= L/v)
//     w(x, t) = sum_n 2 P / (mu L) / (omega_n^2 - Omega_n^2) [sin(Omega_n t) - (Omega_n / omega_n)
//               sin(omega_n t)] sin(n pi x / L),   omega_n = (n pi / L)^2 sqrt(EI / mu),
//               Omega_n = n pi v / L,
// (w down-positive under a down-positive P).  The series is written here, independently of the
// engine.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "trainbridge/bridge/beam_element.hpp"
#include "trainbridge/bridge/generators.hpp"
#include "trainbridge/bridge/newmark_integrator.hpp"
#include "trainbridge/common/channels.hpp"
#include "test_pass_fixtures.hpp"

using namespace trainbridge;
using namespace trainbridge::bridge;

namespace {

double fryba_deflection(double L, double EI, double mu, double P, double v, double x, double t, int n_modes) {
  double w = 0.0;
  for (int n = 1; n <= n_modes; ++n) {
    const double omega_n = std::pow(n * M_PI / L, 2) * std::sqrt(EI / mu);
    const double Omega_n = n * M_PI * v / L;
    w += 2.0 * P / (mu * L) / (omega_n * omega_n - Omega_n * Omega_n) *
         (std::sin(Omega_n * t) - Omega_n / omega_n * std::sin(omega_n * t)) * std::sin(n * M_PI * x / L);
  }
  return w;
}

// One force moving at constant speed over the whole span of a 32 m girder from s = 0.
struct MovingForcePass {
  static constexpr double L = 32.0, P = 1.0e5, v = 80.0, dt = 2.0e-4;
  static constexpr int elements = 32, mid_node = elements / 2;
  SectionProperties section = box_girder_section();
  std::shared_ptr<BridgeModel> model = std::make_shared<BridgeModel>(make_girder(1, L, elements, section));
  Index n_samples = static_cast<Index>(std::lround(L / v / dt)) + 1;
  testing_fixtures::SingleContact contact{n_samples, dt, 0.0, v, L, [](Index) { return P; }};
  std::vector<double> contact_motion, displacement, acceleration;

  void run() {
    const std::vector<double>& position = contact.position;
    contact_motion.assign(position.size() * deck_channels, 0.0);
    displacement.assign(position.size() * 6, 0.0);
    acceleration.assign(position.size() * 6, 0.0);
    PassOutputs out;
    out.contact_motion = contact_motion.data();
    out.record_nodes = {mid_node};
    out.node_displacement = displacement.data();
    out.node_acceleration = acceleration.data();
    BridgeIntegrator integrator(model, dt, NewmarkParameters{});
    integrator.run_pass(contact.loads(), out);
  }
};

}  // namespace

// Midspan deflection history and the deck deflection under the moving force.  Error budget, each
// well below the 2e-3 x peak tolerance: the 60-term series truncation (terms fall as 1/n^4 at
// midspan: < 1e-6 of the peak); the cubic FE of 32 elements (frequency error of mode n ~ (n/32)^4,
// 1e-6 for mode 1, and the modes the mesh misrepresents carry < 1e-4 of the response); Newmark's
// average-acceleration period elongation (omega_1 dt)^2 / 12 = 5e-6, a phase error of 2e-4 rad
// after the 0.4 s pass at f_1 = 6.3 Hz, and the higher modes (f_3 = 57 Hz: 2e-2 rad) that carry
// ~1 % of the dynamic part, a few 1e-4 of the peak.
TEST(RunPass, MovingForceOnASimpleSpanMatchesFrybasSeries) {
  MovingForcePass pass;
  pass.run();
  const double EI = pass.section.E * pass.section.Iy, mu = mass_per_length(pass.section);
  const double L = MovingForcePass::L, P = MovingForcePass::P, v = MovingForcePass::v, dt = MovingForcePass::dt;
  double peak = 0.0;
  for (Index k = 0; k < pass.n_samples; ++k)
    peak = std::max(peak, fryba_deflection(L, EI, mu, P, v, L / 2, dt * static_cast<double>(k), 60));
  // the peak is of the order of the static P L^3 / (48 EI) (dynamic amplification at alpha = 0.13)
  ASSERT_GT(peak, P * L * L * L / (48 * EI));
  ASSERT_LT(peak, 1.5 * P * L * L * L / (48 * EI));
  double worst_mid = 0.0, worst_contact = 0.0;
  for (Index k = 0; k < pass.n_samples; ++k) {
    const double t = dt * static_cast<double>(k);
    // uz is + up, w + down
    const double mid = -pass.displacement[static_cast<std::size_t>(6 * k + 2)];
    worst_mid = std::max(worst_mid, std::abs(mid - fryba_deflection(L, EI, mu, P, v, L / 2, t, 60)));
    const double under = -pass.contact_motion[static_cast<std::size_t>(deck_channels * k + deck_z)];
    const double x = pass.contact.position[static_cast<std::size_t>(k)];
    worst_contact = std::max(worst_contact, std::abs(under - fryba_deflection(L, EI, mu, P, v, x, t, 60)));
  }
  EXPECT_LT(worst_mid, 2e-3 * peak);
  EXPECT_LT(worst_contact, 2e-3 * peak);
  RecordProperty("midspan_error_over_peak", std::to_string(worst_mid / peak));
  RecordProperty("contact_error_over_peak", std::to_string(worst_contact / peak));
}

// The deck rate reported at the contact is the total time derivative d/dt w(v t, t): against a
// central difference of the reported deflection (second-order accurate: error ~ dt^2 w''' / 6,
// below 1e-3 of the largest rate at dt = 2e-4 s).
TEST(RunPass, ContactRateIsTheTotalDerivativeOfTheContactDeflection) {
  MovingForcePass pass;
  pass.run();
  double largest = 0.0, worst = 0.0;
  const double dt = MovingForcePass::dt;
  for (Index k = 1; k + 1 < pass.n_samples; ++k) {
    const auto at = [&](Index j, int ch) { return pass.contact_motion[static_cast<std::size_t>(deck_channels * j + ch)]; };
    const double central = (at(k + 1, deck_z) - at(k - 1, deck_z)) / (2 * dt);
    largest = std::max(largest, std::abs(at(k, deck_dz)));
    worst = std::max(worst, std::abs(at(k, deck_dz) - central));
  }
  ASSERT_GT(largest, 0.0);
  EXPECT_LT(worst, 1e-3 * largest);
  RecordProperty("rate_error_over_largest", std::to_string(worst / largest));
}
