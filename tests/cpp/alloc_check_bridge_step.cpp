// The bridge time step allocates nothing: malloc/calloc/realloc are interposed in this test binary
// (glibc forwards to __libc_*), so allocations inside CHOLMOD's C code are counted too.
#include <gtest/gtest.h>

#include "trainbridge/bridge/contact_field.hpp"
#include "trainbridge/bridge/generators.hpp"
#include "trainbridge/bridge/modal_analysis.hpp"
#include "trainbridge/bridge/newmark_integrator.hpp"

#include "alloc_counter.hpp"

using namespace trainbridge;
using namespace trainbridge::bridge;

TEST(BridgeIntegratorAllocation, StepAllocatesNothing) {
  auto model = std::make_shared<BridgeModel>(make_girder(3, 32.0, 50, box_girder_section()));
  for (const char* solver : {"cholmod_simplicial", "cholmod_supernodal"})
  for (double alpha : {0.0, -0.1}) {
    const NewmarkParameters p = NewmarkParameters::hht(alpha);
    BridgeIntegrator integ(model, 1e-3, p, solver);
    Vector f0 = Vector::Zero(model->n_free()), f1 = Vector::Ones(model->n_free());
    integ.step(f0, f1);  // first call: CHOLMOD sizes its solve workspace once
    counting = true;
    for (int k = 0; k < 100; ++k) integ.step(f1, f1);
    counting = false;
    EXPECT_EQ(allocations.load(), 0) << solver << ", alpha = " << alpha;
    allocations = 0;
  }
}

// With modal damping the step adds the Woodbury correction (dense U, W: the modes of the three
// identical spans as the eigen solver mixes them; and sparse) and the modal damping term: still
// nothing.
TEST(BridgeIntegratorAllocation, ModalDampingStepAllocatesNothing) {
  const BridgeModel base(make_girder(3, 32.0, 20, box_girder_section()));
  const ModalResult modes = compute_modes(base, 12);
  const Vector coefficients = 2.0 * 0.02 * modes.omega_squared.cwiseSqrt();
  // the sparse form: a basis with exact zeros outside the first tenth of the DOFs (any U will do
  // for the allocation count; the capacitance I + U^T S^-1 U is positive definite for any U)
  Matrix local = modes.shapes;
  local.bottomRows(local.rows() - local.rows() / 10).setZero();
  for (const Matrix* shapes : {static_cast<const Matrix*>(&modes.shapes), static_cast<const Matrix*>(&local)})
  for (double alpha : {0.0, -0.1}) {
    auto model = base.with_modal_damping(*shapes, coefficients);
    BridgeIntegrator integ(model, 1e-3, NewmarkParameters::hht(alpha), "cholmod_simplicial");
    ASSERT_EQ(integ.modal_damping_rank(), 12);
    ASSERT_EQ(integ.modal_damping_sparse(), shapes == &local);
    Vector f0 = Vector::Zero(model->n_free()), f1 = Vector::Ones(model->n_free());
    integ.step(f0, f1);
    counting = true;
    for (int k = 0; k < 100; ++k) integ.step(f1, f1);
    counting = false;
    EXPECT_EQ(allocations.load(), 0) << "modal damping, sparse " << integ.modal_damping_sparse() << ", alpha = "
                                     << alpha;
    allocations = 0;
  }
}

// What a pass does per step at its contacts (contact_field.hpp): locate, distribute the forces into
// a load vector, read the deck motion, build the modal rows and their load and motion, write the
// recorded nodes: nothing.
TEST(ContactFieldAllocation, PerStepWorkAllocatesNothing) {
  const BridgeModel model(make_girder(3, 32.0, 20, box_girder_section()));
  const ModalResult modes = compute_modes(model, 8);
  const std::vector<int> lines(4, 0);
  ContactField field(model, 4, lines.data(), "test: ");
  ModalContactField modal(model, modes.shapes, 4, lines.data(), true, "test: ");
  const NodeRecorder recorder(model, {5, 10, 30});
  ContactLoadVector f(model.n_free(), 48);
  const std::vector<double> forces(16, 1e5), longitudinal(4, 1e4), speed(4, 50.0);
  std::vector<double> motion(36), nodes(3 * 6);
  const Vector q = Vector::Ones(8);
  Vector p(8);
  const auto state = [](int d, double& u, double& v, double& a) { u = v = a = 1e-3 * d; };
  counting = true;
  for (int k = 0; k < 100; ++k) {
    const double position[4] = {0.5 * k - 10.0, 0.5 * k - 7.5, 0.5 * k + 7.5, 0.5 * k + 10.0};
    field.locate(position);
    f.clear();
    field.distribute(forces.data(), longitudinal.data(), [&](int free, int, double value) {
      if (free >= 0) f.add(free, value);
    });
    f.sort_touched();
    field.deck_motion(speed.data(), nullptr, [&](int d, int, double& u, double& v, double& a) { state(d, u, v, a); },
                      motion.data());
    modal.locate(position);
    modal.load(forces.data(), longitudinal.data(), p);
    modal.deck_motion(speed.data(), nullptr, q, q, q, motion.data());
    recorder.write(0, state, nodes.data(), nullptr, nullptr);
  }
  counting = false;
  EXPECT_EQ(allocations.load(), 0);
  allocations = 0;
}
