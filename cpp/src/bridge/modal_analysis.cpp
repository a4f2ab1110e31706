#include "trainbridge/bridge/modal_analysis.hpp"

#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>
#include <utility>

#include "trainbridge/bridge/sparse_solver.hpp"
#include "trainbridge/common/errors.hpp"

namespace trainbridge::bridge {

namespace {

// Spectra operation y = (K - sigma M)^{-1} x on a CHOLMOD factor; the pattern is analysed once.
class CholmodShiftInvert {
 public:
  using Scalar = double;
  CholmodShiftInvert(const SparseMatrix& K, const SparseMatrix& M) : K_(K), M_(M), x_(K.rows()), y_(K.rows()) {}
  Index rows() const { return K_.rows(); }
  Index cols() const { return K_.cols(); }
  void set_shift(double sigma) {
    shifted_ = K_ - sigma * M_;
    shifted_.makeCompressed();
    solver_.factorize(shifted_);
  }
  void perform_op(const double* x_in, double* y_out) const {
    std::copy(x_in, x_in + x_.size(), x_.data());
    solver_.solve(x_, y_);
    std::copy(y_.data(), y_.data() + y_.size(), y_out);
  }

 private:
  const SparseMatrix& K_;
  const SparseMatrix& M_;
  SparseMatrix shifted_;
  mutable CholmodSolver solver_;
  mutable Vector x_, y_;
};

Matrix energy_by_component(const BridgeModel& model, const Matrix& shapes) {
  const Matrix mphi = model.mass() * shapes;
  std::vector<int> component(static_cast<std::size_t>(model.n_free()), 0);
  for (std::size_t d = 0; d < model.dof_map().size(); ++d)
    if (model.dof_map()[d] >= 0) component[static_cast<std::size_t>(model.dof_map()[d])] = static_cast<int>(d % dofs_per_node);
  Matrix energy = Matrix::Zero(shapes.cols(), dofs_per_node);
  for (Index m = 0; m < shapes.cols(); ++m) {
    for (Index i = 0; i < shapes.rows(); ++i)
      energy(m, component[static_cast<std::size_t>(i)]) += std::abs(shapes(i, m) * mphi(i, m));
    const double total = energy.row(m).sum();
    if (total > 0.0) energy.row(m) /= total;
  }
  return energy;
}

}  // namespace

ModalResult compute_modes(const BridgeModel& model, int n_modes, double shift, double tolerance) {
  const Index n = model.n_free();
  TB_CHECK_ARG(n_modes >= 1, "number of modes must be >= 1, got ", n_modes);
  TB_CHECK_ARG(n_modes < n, "number of modes must be < the number of free DOFs (", n, "), got ", n_modes);
  CholmodShiftInvert op(model.stiffness(), model.mass());
  Spectra::SparseSymMatProd<double> bop(model.mass());
  const Index ncv = std::min<Index>(n, std::max<Index>(2 * n_modes + 1, n_modes + 20));
  Spectra::SymGEigsShiftSolver<CholmodShiftInvert, Spectra::SparseSymMatProd<double>, Spectra::GEigsMode::ShiftInvert>
      eigs(op, bop, n_modes, ncv, shift);
  eigs.init();
  eigs.compute(Spectra::SortRule::LargestMagn, 1000, tolerance, Spectra::SortRule::SmallestAlge);
  if (eigs.info() != Spectra::CompInfo::Successful)
    throw SolverError(detail::concat("eigenvalue iteration did not converge for ", n_modes, " modes"));
  ModalResult result;
  result.shapes = eigs.eigenvectors();
  // Spectra returns them ascending with SmallestAlge; normalise to unit modal mass explicitly.
  for (Index m = 0; m < result.shapes.cols(); ++m) {
    const double mm = result.shapes.col(m).dot(model.mass() * result.shapes.col(m));
    result.shapes.col(m) /= std::sqrt(mm);
  }
  // The eigenvalues as Rayleigh quotients phi^T (K + R) phi / phi^T M phi with R the assembly's
  // rounding remainder (BridgeModel::stiffness_remainder()): the factor and the Ritz values know K's
  // rounded entries only, which at fine meshes (cond K ~ (L/h)^4) move the low modes (f1 of a 32 m
  // span of 4 000 elements 0.07 % low), and the quotient's error is second order in the shape's.
  // (K + R) phi is accumulated in twice the precision; phi . (K + R) phi ~ omega^2 phi . M phi then
  // sums terms of one sign.
  const Matrix stiff = -model.stiffness_residual(Matrix::Zero(n, result.shapes.cols()), result.shapes);
  const Matrix mass = model.mass() * result.shapes;
  Vector quotient(result.shapes.cols());
  for (Index m = 0; m < quotient.size(); ++m)
    quotient[m] = result.shapes.col(m).dot(stiff.col(m)) / result.shapes.col(m).dot(mass.col(m));
  std::vector<Index> order(static_cast<std::size_t>(quotient.size()));
  std::iota(order.begin(), order.end(), Index{0});  // ascending still (near-repeated ones may swap)
  std::stable_sort(order.begin(), order.end(), [&](Index i, Index j) { return quotient[i] < quotient[j]; });
  result.omega_squared.resize(quotient.size());
  Matrix sorted(n, quotient.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    result.omega_squared[static_cast<Index>(k)] = quotient[order[k]];
    sorted.col(static_cast<Index>(k)) = result.shapes.col(order[k]);
  }
  result.shapes = std::move(sorted);
  result.component_energy = energy_by_component(model, result.shapes);
  return result;
}

void check_supported(const BridgeModel& model) {
  CholmodSolver solver;
  try {
    solver.factorize(model.stiffness());
    return;
  } catch (const SolverError&) {
  }
  // DOFs that nothing stiffens at all are named directly (the modal probe needs M definite there).
  const Vector kdiag = model.stiffness().diagonal();
  std::map<int, std::vector<int>> unrestrained;  // node -> components
  for (std::size_t d = 0; d < model.dof_map().size(); ++d) {
    const int f = model.dof_map()[d];
    if (f >= 0 && kdiag[f] == 0.0)
      unrestrained[static_cast<int>(d / dofs_per_node)].push_back(static_cast<int>(d % dofs_per_node));
  }
  if (!unrestrained.empty()) {
    std::ostringstream msg;
    msg << "the structure is a mechanism: these DOFs have no stiffness at all (no element, spring or support):";
    int listed = 0;
    for (const auto& [node, comps] : unrestrained) {
      if (++listed > 20) {
        msg << " ... (" << unrestrained.size() << " nodes)";
        break;
      }
      msg << " node " << model.node_label(node) << ":";
      for (std::size_t k = 0; k < comps.size(); ++k) msg << (k ? "," : " ") << dof_name(comps[k]);
      msg << ";";
    }
    throw SolverError(msg.str());
  }
  // K is singular: find its zero-energy modes with a negative shift (K + |sigma| M is definite).
  const double scale = model.stiffness().diagonal().cwiseAbs().maxCoeff() /
                       std::max(model.mass().diagonal().cwiseAbs().maxCoeff(), 1e-300);
  const int n_probe = static_cast<int>(std::min<Index>(12, model.n_free() - 1));
  std::ostringstream msg;
  msg << "the structure is a mechanism (the stiffness matrix is singular): ";
  try {
    const ModalResult modes = compute_modes(model, n_probe, -1e-6 * scale, 1e-8);
    int zero = 0;
    std::ostringstream detail_msg;
    for (Index m = 0; m < modes.omega_squared.size(); ++m) {
      if (modes.omega_squared[m] > 1e-8 * scale) continue;
      ++zero;
      // Name the DOFs that carry the mode (relative amplitude above 10 % of its largest).
      const Vector phi = modes.shapes.col(m).cwiseAbs();
      const double peak = phi.maxCoeff();
      std::map<int, std::vector<int>> nodes_by_component;
      for (Index i = 0; i < phi.size(); ++i)
        if (phi[i] > 0.1 * peak) {
          for (std::size_t d = 0; d < model.dof_map().size(); ++d)
            if (model.dof_map()[d] == i) {
              nodes_by_component[static_cast<int>(d % dofs_per_node)].push_back(static_cast<int>(d / dofs_per_node));
              break;
            }
        }
      detail_msg << "\n  zero-energy mode " << zero << " moves:";
      for (const auto& [component, nodes] : nodes_by_component) {
        detail_msg << " " << dof_name(component) << " of node" << (nodes.size() > 1 ? "s " : " ");
        for (std::size_t k = 0; k < std::min<std::size_t>(nodes.size(), 8); ++k)
          detail_msg << (k ? "," : "") << model.node_label(nodes[k]);
        if (nodes.size() > 8) detail_msg << ",... (" << nodes.size() << " nodes)";
        detail_msg << ";";
      }
    }
    msg << zero << (zero == 12 ? " or more" : "") << " free rigid-body/mechanism mode(s)." << detail_msg.str()
        << "\nAdd supports, springs or elements that restrain these DOFs.";
  } catch (const SolverError&) {
    const Index col = solver.failed_column();
    msg << "factorisation broke down at " << (col >= 0 ? model.describe_free_dof(col) : std::string("an unknown DOF"))
        << "; add supports, springs or elements that restrain it.";
  }
  throw SolverError(msg.str());
}

}  // namespace trainbridge::bridge
