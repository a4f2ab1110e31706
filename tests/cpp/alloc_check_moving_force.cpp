// The modal moving-force kernel allocates nothing per time step: a sweep of the same cases with
// twice the samples (half the time step, same crossing) makes exactly as many allocations as the
// original (the scratch is sized once per call and worker). malloc/calloc/realloc are interposed
// in this test binary (glibc forwards to __libc_*).
#include <gtest/gtest.h>

#include "trainbridge/bridge/generators.hpp"
#include "trainbridge/bridge/modal_analysis.hpp"
#include "trainbridge/bridge/modal_moving_force.hpp"

#include "alloc_counter.hpp"

using namespace trainbridge;
using namespace trainbridge::bridge;

namespace {

// Allocations of one kernel call over 4 speeds of a 10-axle train, at time step dt.
long allocations_of_sweep(const MovingForceModel& mf, double dt) {
  MovingForceCases cases;
  cases.train_first = {0, 10};
  for (int a = 0; a < 10; ++a) {
    cases.axle_offset.push_back(3.0 * a);
    cases.axle_channel.insert(cases.axle_channel.end(), {-1.7e5, 0.0, 0.0});
  }
  const double length = 40.0 + 27.0 + 10.0;  // deck + train + run-out
  for (double v : {50.0, 70.0, 90.0, 110.0}) {
    cases.speed.push_back(v);
    cases.dt.push_back(dt);
    cases.front_at_t0.push_back(0.0);
    cases.n_samples.push_back(static_cast<Index>(length / v / dt) + 1);
  }
  const Index nc = 4, ng = mf.n_groups;
  std::vector<double> disp(nc * ng), acc(nc), twist(nc);
  std::vector<Index> i1(nc * ng), i2(nc * ng), i3(nc), i4(nc), i5(nc), i6(nc);
  MovingForcePeaks out;
  out.displacement = disp.data(), out.displacement_row = i1.data(), out.displacement_sample = i2.data();
  out.acceleration = acc.data(), out.acceleration_row = i3.data(), out.acceleration_sample = i4.data();
  out.twist = twist.data(), out.twist_row = i5.data(), out.twist_sample = i6.data();
  allocations = 0;
  counting = true;
  run_moving_force_cases(mf, cases, out, 1);
  counting = false;
  EXPECT_GT(disp[0], 0.0);
  return allocations.load();
}

}  // namespace

TEST(MovingForceKernelAllocation, NothingPerStep) {
  auto model = std::make_shared<BridgeModel>(make_girder(2, 20.0, 20, box_girder_section()));
  const ModalResult modes = compute_modes(*model, 8);
  MovingForceModel mf;
  mf.model = model;
  mf.shapes = modes.shapes;
  mf.omega = modes.omega_squared.cwiseSqrt();
  mf.zeta = Vector::Constant(8, 0.02);
  // read-outs: -uz and the roll of every track node, two groups (spans), one filter
  const auto& dof_map = model->dof_map();
  const int n_nodes = static_cast<int>(model->n_nodes());
  mf.displacement_rows = RowMatrix::Zero(n_nodes, 8);
  mf.acceleration_rows = RowMatrix::Zero(n_nodes, 8);
  mf.twist_rows = RowMatrix::Zero(n_nodes, 8);
  for (int node = 0; node < n_nodes; ++node) {
    const int uz = dof_map[6 * node + 2], rx = dof_map[6 * node + 3];
    if (uz >= 0) mf.displacement_rows.row(node) = -modes.shapes.row(uz), mf.acceleration_rows.row(node) = modes.shapes.row(uz);
    if (rx >= 0) mf.twist_rows.row(node) = modes.shapes.row(rx);
    mf.displacement_group.push_back(node < n_nodes / 2 ? 0 : 1);
    mf.acceleration_filter.push_back(0);
  }
  mf.n_groups = 2;
  ZeroPhaseFilter f;  // a second-order low-pass section (any stable one: the count is what is tested)
  f.sos = RowMatrix(1, 6);
  f.sos << 0.2, 0.4, 0.2, 1.0, -0.4, 0.2;
  f.zi = RowMatrix(1, 2);
  f.zi << 0.8, 0.0;
  f.padlen = 9;
  mf.filters = {f};
  mf.displacement_residual = Matrix::Zero(model->n_free(), n_nodes);
  mf.displacement_residual.row(0).setConstant(1e-12);
  const long coarse = allocations_of_sweep(mf, 1e-3);
  const long fine = allocations_of_sweep(mf, 5e-4);
  EXPECT_EQ(coarse, fine) << "allocations grow with the number of steps";
  EXPECT_GT(coarse, 0);  // the counter sees the per-call scratch (otherwise the test could not fail)
}
