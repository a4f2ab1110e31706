#pragma once
// Sparse inputs and outputs of the bridge area as triplets: an imported global matrix, the nodal
// loads of wheel forces at fixed positions, and solves of several right-hand sides.  What the
// Python bindings used to do by hand; here so that they only check shapes and convert.
#include <vector>

#include "trainbridge/bridge/bridge_model.hpp"
#include "trainbridge/bridge/bridge_spec.hpp"
#include "trainbridge/bridge/sparse_solver.hpp"
#include "trainbridge/common/types.hpp"

namespace trainbridge::bridge {

// Triplets of a global matrix in the full DOF numbering; InputError "<what>: expected shape (n, n)
// (6 DOFs per node), got (r, c)" unless it is n_full x n_full.
MatrixTriplets imported_matrix_triplets(const SparseMatrix& matrix, Index n_full, const char* what);

// Nodal loads as triplets (free DOF, sample, value); duplicates are left to the caller to sum (a
// sparse matrix constructor does).
struct LoadTriplets {
  std::vector<int> dofs, samples;
  std::vector<double> values;
};

// Nodal loads of wheel forces at fixed positions, distributed as a pass distributes them
// (interpolate_contact + contact_nodal_loads): position [n_samples][n_contacts], forces
// [n_samples][n_contacts][force_channels], longitudinal [n_samples][n_contacts] or null, track_line
// [n_contacts].  Loads on fixed DOFs, zero loads and contacts off every track line are dropped (they
// load nothing).  InputError if a track line index is out of range.
LoadTriplets contact_load_triplets(const BridgeModel& model, Index n_samples, Index n_contacts, const int* track_line,
                                   const double* position, const double* forces, const double* longitudinal);

// X = A^{-1} X column by column with a factorised solver (one work vector for all columns).
void solve_columns(SpdSolver& solver, Matrix& x);

}  // namespace trainbridge::bridge
