// CHOLMOD against a second solver (Eigen simplicial LDL^T) through the residual, and the modal
// solver against the closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "trainbridge/bridge/generators.hpp"
#include "trainbridge/bridge/modal_analysis.hpp"
#include "trainbridge/bridge/newmark_integrator.hpp"
#include "trainbridge/bridge/sparse_solver.hpp"

using namespace trainbridge;
using namespace trainbridge::bridge;

// Both solvers on the Newmark matrix of a 3D ladder frame: each residual |S x - b| / (|S| |x|)
// must be at rounding level (1e-14, backward stability of Cholesky), and the two solutions agree
// to within the condition number times eps (checked loosely at 1e-8 relative).
TEST(SparseSolver, CholmodAgreesWithEigenLdltThroughTheResidual) {
  SectionProperties cross = box_girder_section();
  cross.A = 0.5, cross.Iy = cross.Iz = 0.05, cross.J = 0.02;
  auto model = std::make_shared<BridgeModel>(make_ladder_frame(2, 24.0, 24, 2.5, box_girder_section(), cross));
  BridgeIntegrator integ(model, 1e-3, NewmarkParameters{});
  const SparseMatrix& s = integ.iteration_matrix();
  std::mt19937 gen(42);
  std::normal_distribution<double> normal;
  Vector b(s.rows());
  for (Index i = 0; i < b.size(); ++i) b[i] = normal(gen);
  EigenLdltSolver ldlt;
  ldlt.analyze(s);
  ldlt.factorize(s);
  Vector x2;
  ldlt.solve(b, x2);
  const double norm_s = Matrix(s).norm();
  EXPECT_LT((s * x2 - b).norm() / (norm_s * x2.norm()), 1e-14);
  // both CHOLMOD factor kinds: supernodal and simplicial (whose solve workspace is kept in shape)
  for (auto mode : {CholmodSolver::Mode::simplicial, CholmodSolver::Mode::supernodal}) {
    CholmodSolver cholmod(mode);
    cholmod.analyze(s);
    cholmod.factorize(s);
    EXPECT_EQ(cholmod.is_supernodal(), mode == CholmodSolver::Mode::supernodal);
    Vector x1;
    cholmod.solve(b, x1);
    EXPECT_LT((s * x1 - b).norm() / (norm_s * x1.norm()), 1e-14);
    EXPECT_LT((x1 - x2).norm() / x1.norm(), 1e-8);
  }
}

TEST(SparseSolver, NotPositiveDefiniteIsReportedWithTheColumn) {
  SparseMatrix a(3, 3);
  std::vector<Triplet> t = {{0, 0, 1.0}, {1, 1, -2.0}, {2, 2, 1.0}};
  a.setFromTriplets(t.begin(), t.end());
  a.makeCompressed();
  CholmodSolver solver;
  EXPECT_THROW(solver.factorize(a), SolverError);
  EXPECT_EQ(solver.failed_column(), 1);
}

// Lowest vertical frequency of one 32 m span, f1 = pi/(2 L^2) sqrt(EI/mu) (docs/verification.md
// §7f), from the shift-invert Lanczos on the CHOLMOD factor: the 20-element cubic mesh error is
// 4e-7, so 1e-6.
TEST(ModalAnalysis, FirstVerticalFrequencyOfASimpleSpan) {
  const SectionProperties s = box_girder_section();
  const BridgeModel model(make_girder(1, 32.0, 20, s));
  const ModalResult modes = compute_modes(model, 3);
  const double f1 = std::sqrt(modes.omega_squared[0]) / (2 * M_PI);
  const double exact = M_PI / (2 * 32.0 * 32.0) * std::sqrt(s.E * s.Iy / mass_per_length(s));
  EXPECT_NEAR(f1, exact, 1e-6 * exact);
  // mass-normalised
  EXPECT_NEAR(modes.shapes.col(0).dot(model.mass() * modes.shapes.col(0)), 1.0, 1e-10);
  // its kinetic energy is vertical translation (uz) and pitch rotation (ry)
  EXPECT_GT(modes.component_energy(0, 2) + modes.component_energy(0, 4), 0.99);
}
