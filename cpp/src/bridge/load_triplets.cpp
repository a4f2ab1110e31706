#include "trainbridge/bridge/load_triplets.hpp"

#include <cstddef>

#include "trainbridge/bridge/contact_field.hpp"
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
  ContactField field(model, n_contacts, track_line, "contact load triplets: ");
  LoadTriplets out;
  const auto capacity = static_cast<std::size_t>(element_dofs * n_samples * n_contacts);
  out.dofs.reserve(capacity);
  out.samples.reserve(capacity);
  out.values.reserve(capacity);
  for (Index k = 0; k < n_samples; ++k) {
    const Index at = k * n_contacts;
    field.locate(position + at);
    field.distribute(forces + force_channels * at, longitudinal ? longitudinal + at : nullptr,
                     [&](int dof, int, double value) {
                       if (dof < 0 || value == 0.0) return;
                       out.dofs.push_back(dof);
                       out.samples.push_back(static_cast<int>(k));
                       out.values.push_back(value);
                     });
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
