// The vehicle step operator allocates nothing per step (constant speed, and variable speed with
// the creep damping's Woodbury correction and the step coupling rebuilt per step, as the coupled
// solver takes it): malloc/calloc/realloc are interposed in this test binary.
#include <gtest/gtest.h>

#include "test_vehicle_fixtures.hpp"
#include "trainbridge/vehicle/vehicle_step.hpp"

#include "alloc_counter.hpp"

using namespace tbv_test;

TEST(VehicleStepAllocation, StepAllocatesNothing) {
  const VehicleModel m = four_axle_car(ice3_trailer());
  ASSERT_TRUE(m.has_creep());
  const double V = 70.0, dt = 1e-3;
  const Eigen::Index n = m.n_dofs(), ne = 9 * m.n_wheelsets(), nf = 4 * m.n_wheelsets();
  for (double alpha : {0.0, -0.1})
  for (bool variable : {false, true}) {
    const VehicleStep step(m, V, dt, NewmarkParameters::hht(alpha));
    StepWorkspace ws(step, 1);
    StepMode mode;
    mode.variable = variable;
    mode.longitudinal = variable;
    const RowMatrix E = multisine_excitation(m, V, dt, 101, 2e-3, 5e-4, 2e-3);
    RowMatrix s_old = RowMatrix::Zero(1, 3 * n), s_new(1, 3 * n), g_old = RowMatrix::Zero(1, n), g_new(1, n),
              F(1, nf);
    Matrix coupling(nf, ne);
    const double r = 1.0 / V, accel = -0.5;
    counting = true;
    for (Eigen::Index k = 1; k <= 100; ++k) {
      const Eigen::Map<const RowMatrix> e(E.row(k).data(), 1, ne);
      step.forcing(e, e, &r, &accel, mode, g_new, ws);
      if (variable) {
        step.step_coupling(r, coupling, ws);
        step.advance_variable(s_old.data(), g_old.data(), g_new.data(), r, r, s_new.data(), ws);
      } else {
        step.advance(s_old.data(), g_old.data(), g_new.data(), s_new.data(), ws);
      }
      step.forces(e, e, s_new, &r, mode, F, ws);
      s_old.swap(s_new);
      g_old.swap(g_new);
    }
    counting = false;
    EXPECT_EQ(allocations.load(), 0) << "alpha = " << alpha << ", variable " << variable;
    EXPECT_TRUE(F.allFinite());
    allocations = 0;
  }
}
