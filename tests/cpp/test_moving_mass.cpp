// coupling::run_moving_mass_pass (forces linear in the deck motion at each contact, solved
// implicitly per step by the Woodbury correction) against two independent constructions:
// (1) a standing mass m at a node is a point mass of the structure: the same discrete Newmark
//     system solved with m in the assembled mass matrix by BridgeIntegrator::run_pass;
// (2) a light moving mass is the moving force plus, to first order in m, the inertia force of the
//     force-only response: F = P + m z''_0(t) with z''_0 the deck acceleration under the contact of
//     the moving-force pass (a regular perturbation expansion in m; Frýba 1972, ch. 6, treats the
//     moving mass by the same expansion), with a remainder O(m^2).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "trainbridge/bridge/generators.hpp"
#include "trainbridge/bridge/newmark_integrator.hpp"
#include "trainbridge/common/channels.hpp"
#include "trainbridge/coupling/coupled_solver.hpp"
#include "test_pass_fixtures.hpp"

using namespace trainbridge;
using namespace trainbridge::bridge;

namespace {

constexpr double L = 32.0, P = 1.5e5, dt = 1e-3;
constexpr int elements = 16, mid_node = elements / 2;

struct Pass {
  std::vector<double> contact_motion, midspan;
};

using testing_fixtures::SingleContact;

// One contact from s0 at speed v carrying P (or the given vertical force history).
SingleContact one_contact(Index n, double s0, double v, const std::vector<double>* vertical = nullptr) {
  return SingleContact(n, dt, s0, v, L, [vertical](Index k) {
    return vertical ? (*vertical)[static_cast<std::size_t>(k)] : P;
  });
}

struct Outputs {
  std::vector<double> motion, u, a;
  PassOutputs out;
  explicit Outputs(Index n) : motion(static_cast<std::size_t>(n) * deck_channels), u(static_cast<std::size_t>(n) * 6),
                              a(u.size()) {
    out.contact_motion = motion.data();
    out.record_nodes = {mid_node};
    out.node_displacement = u.data();
    out.node_acceleration = a.data();
  }
  double mid(Index k) const { return u[static_cast<std::size_t>(6 * k + 2)]; }
};

// M_c of a mass m following the deck vertically: half on each wheel load (coupled_solver.hpp).
std::vector<double> vertical_contact_mass(double m) {
  std::vector<double> mc(force_channels * load_channels, 0.0);
  mc[force_P_left * load_channels + load_vertical] = 0.5 * m;
  mc[force_P_right * load_channels + load_vertical] = 0.5 * m;
  return mc;
}

Outputs moving_mass_pass(const std::shared_ptr<BridgeModel>& model, const SingleContact& c, double m) {
  BridgeIntegrator integrator(model, dt, NewmarkParameters{});
  Outputs o(c.n_samples);
  const std::vector<double> mc = vertical_contact_mass(m);
  coupling::ContactMatrices matrices;
  matrices.mass = mc.data();
  coupling::run_moving_mass_pass(integrator, c.loads(), matrices, o.out, nullptr);
  return o;
}

Outputs force_pass(const std::shared_ptr<BridgeModel>& model, const SingleContact& c) {
  BridgeIntegrator integrator(model, dt, NewmarkParameters{});
  Outputs o(c.n_samples);
  integrator.run_pass(c.loads(), o.out);
  return o;
}

}  // namespace

// (1): both solve one linear system per step (Woodbury on the bare factor vs the factor with the
// mass), so they agree to the solves' rounding: 1e-9 of the deflection (the capacitance system and
// the factors have condition numbers ~1e3 here).
TEST(MovingMassPass, StandingMassIsAPointMassOfTheStructure) {
  const double m = 4.0e4;  // 6 % of the span's mass: a strong effect on the response
  auto bare = std::make_shared<BridgeModel>(make_girder(1, L, elements, box_girder_section()));
  BridgeSpec with_mass_spec = make_girder(1, L, elements, box_girder_section());
  PointMassSpec pm;
  pm.node = mid_node;
  pm.mass = m;
  with_mass_spec.masses.push_back(pm);
  auto with_mass = std::make_shared<BridgeModel>(with_mass_spec);
  const Index n = 301;
  const SingleContact standing = one_contact(n, L / 2, 0.0);
  const Outputs a = moving_mass_pass(bare, standing, m), b = force_pass(with_mass, standing),
                plain = force_pass(bare, standing);
  double peak = 0.0, worst = 0.0, effect = 0.0;
  for (Index k = 0; k < n; ++k) {
    peak = std::max(peak, std::abs(b.mid(k)));
    worst = std::max(worst, std::abs(a.mid(k) - b.mid(k)));
    effect = std::max(effect, std::abs(plain.mid(k) - b.mid(k)));
  }
  EXPECT_LT(worst, 1e-9 * peak);
  EXPECT_GT(effect, 1e-2 * peak);  // the mass changes the response: the agreement is not trivial
}

// (2): with m = 1 t on a 711 t span the first-order effect is ~1e-3 of the deflection and the O(m^2)
// remainder a few times m / (mu L / 2) = 2.8e-3 of that (1.0e-2 measured); the perturbation must
// account for all but 2 % of the effect.
TEST(MovingMassPass, LightMovingMassIsTheForcePlusItsFirstOrderInertia) {
  const double m = 1.0e3, v = 60.0;
  auto model = std::make_shared<BridgeModel>(make_girder(1, L, elements, box_girder_section()));
  const Index n = static_cast<Index>(std::lround(L / v / dt)) + 1;
  const SingleContact moving = one_contact(n, 0.0, v);
  const Outputs zero_order = force_pass(model, moving);
  std::vector<double> corrected(static_cast<std::size_t>(n));
  for (Index k = 0; k < n; ++k)
    corrected[static_cast<std::size_t>(k)] =
        P + m * zero_order.motion[static_cast<std::size_t>(deck_channels * k + deck_ddz)];
  const Outputs first_order = force_pass(model, one_contact(n, 0.0, v, &corrected));
  const Outputs mass = moving_mass_pass(model, moving, m);
  double effect = 0.0, remainder = 0.0;
  for (Index k = 0; k < n; ++k) {
    effect = std::max(effect, std::abs(mass.mid(k) - zero_order.mid(k)));
    remainder = std::max(remainder, std::abs(mass.mid(k) - first_order.mid(k)));
  }
  ASSERT_GT(effect, 0.0);
  EXPECT_LT(remainder, 2e-2 * effect);
  RecordProperty("remainder_over_effect", std::to_string(remainder / effect));
}
