#include "trainbridge/bridge/load_triplets.hpp"

#include <cstddef>

#include "trainbridge/bridge/track_kinematics.hpp"
#include "trainbridge/common/channels.hpp"
#include "trainbridge/common/errors.hpp"

namespace trainbridge::bridge {

MatrixTriplets imported_matrix_triplets(const SparseMatrix& matrix, Index n_full, const char* what) {
  TB_CHECK_ARG(matrix.rows() == n_full && matrix.cols() == n_full, what, ": expected shape (", n_full, ", ", n_full,
               ") (6 DOFs per node), got (", matrix.rows(), ", ", matrix.cols(), ")");
  MatrixTriplets out;
  const auto nnz = static_cast<std::size_t>(matrix.nonZeros());
  out.rows.reserve(nnz);
  out.cols.reserve(nnz);
  out.values.reserve(nnz);
  for (Index c = 0; c < matrix.outerSize(); ++c)
    for (SparseMatrix::InnerIterator it(matrix, c); it; ++it) {
      out.rows.push_back(static_cast<int>(it.row()));
      out.cols.push_back(static_cast<int>(it.col()));
      out.values.push_back(it.value());
    }
  return out;
}

LoadTriplets contact_load_triplets(const BridgeModel& model, Index n_samples, Index n_contacts, const int* track_line,
                                   const double* position, const double* forces, const double* longitudinal) {
  const auto n_lines = static_cast<int>(model.track_lines().size());
  for (Index c = 0; c < n_contacts; ++c)
    TB_CHECK_ARG(track_line[c] >= 0 && track_line[c] < n_lines, "track line index ", track_line[c], " of contact ", c,
                 " out of range [0, ", n_lines, ")");
  constexpr int element_dofs = 12;
  LoadTriplets out;
  const auto capacity = static_cast<std::size_t>(element_dofs * n_samples * n_contacts);
  out.dofs.reserve(capacity);
  out.samples.reserve(capacity);
  out.values.reserve(capacity);
  ContactInterpolation ci;
  double nodal[element_dofs];
  for (Index k = 0; k < n_samples; ++k)
    for (Index c = 0; c < n_contacts; ++c) {
      const Index at = k * n_contacts + c;
      interpolate_contact(model, track_line[c], position[at], ci);
      if (!ci.on_bridge) continue;
      if (longitudinal)
        contact_nodal_loads(ci, forces + force_channels * at, longitudinal[at], nodal);
      else
        contact_nodal_loads(ci, forces + force_channels * at, nodal);
      for (int j = 0; j < element_dofs; ++j) {
        const int d = ci.free_dofs[static_cast<std::size_t>(j)];
        if (d < 0 || nodal[j] == 0.0) continue;
        out.dofs.push_back(d);
        out.samples.push_back(static_cast<int>(k));
        out.values.push_back(nodal[j]);
      }
    }
  return out;
}

void solve_columns(SpdSolver& solver, Matrix& x) {
  Vector column(x.rows());
  for (Index k = 0; k < x.cols(); ++k) {
    column = x.col(k);
    solver.solve_in_place(column);
    x.col(k) = column;
  }
}

}  // namespace trainbridge::bridge
