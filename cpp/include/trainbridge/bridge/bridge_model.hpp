#pragma once
// Immutable assembled bridge: sparse K, M and discrete damping on the free DOFs, the DOF map,
// the track lines, and what is needed for support reactions.
#include <memory>
#include <string>
#include <vector>

#include "trainbridge/bridge/beam_element.hpp"
#include "trainbridge/bridge/bridge_spec.hpp"
#include "trainbridge/common/types.hpp"

namespace trainbridge::bridge {

inline constexpr int dofs_per_node = 6;
const char* dof_name(int component);  // "ux", "uy", ...

// One element of a track line, in the direction of travel.
struct TrackSegment {
  int element = -1;
  double s_start = 0.0;   // track abscissa at the segment start [m]
  double length = 0.0;
  bool reversed = false;  // travel runs from the element's node j to node i
};

struct TrackLine {
  std::vector<TrackSegment> segments;
  double eccentricity = 0.0;
  double height = 0.0;
  double half_gauge = 0.75;
  TrackInterpolation interpolation = TrackInterpolation::hermite;
  std::string name;
  double s_begin() const { return segments.front().s_start; }
  double s_end() const { return segments.back().s_start + segments.back().length; }
};

struct ElementGeometry {
  int node_i = -1;
  int node_j = -1;
  double length = 0.0;
  Matrix3 rotation;  // rows: local axes in global components
  bool aligned = false;  // local axes are the global ones (a girder along +X): no rotation needed
  bool deck_segment = false;  // geometry only: no stiffness, no mass
};

class BridgeModel {
 public:
  explicit BridgeModel(const BridgeSpec& spec);

  Index n_nodes() const { return n_nodes_; }
  Index n_free() const { return n_free_; }
  // Free DOF number of (node, component), or -1 when fixed.
  int free_dof(int node, int component) const { return dof_map_[dofs_per_node * node + component]; }
  const std::vector<int>& dof_map() const { return dof_map_; }
  std::string describe_free_dof(Index free) const;  // "node 12 uz" (the node's label where given)
  // The node's label in messages: spec.node_labels[node], or the index when no labels were given.
  long long node_label(int node) const;

  // K and M share one sparsity pattern (verified at build), so a step computes M x + K y in
  // one sweep over the pattern.
  const SparseMatrix& stiffness() const { return K_; }
  // The rounding remainder of the assembly: (every entry of K summed exactly from the element
  // matrices) - K, entries where it is not zero. K + stiffness_remainder() carries the assembled
  // stiffness to about twice double precision; at fine meshes (cond K ~ (L/h)^4) the rounding of
  // K alone moves the low modes visibly (0.2 % at h = L/4000), so the time step applies both.
  const SparseMatrix& stiffness_remainder() const { return K_remainder_; }
  // b - (K + stiffness_remainder()) x for a block x (n_free x m), every entry accumulated in about
  // twice double precision (error-free products and sums): the residual of a solve with K at a
  // fine mesh, where a residual rounded in double would be as wrong as the rounding of K itself.
  Matrix stiffness_residual(const Matrix& b, const Matrix& x) const;
  const SparseMatrix& mass() const { return M_; }
  const SparseMatrix& discrete_damping() const { return C_discrete_; }  // dashpots only
  SparseMatrix damping() const;  // sparse C = a_m M + a_k K + dashpots (without the modal part below)
  const RayleighDamping& rayleigh() const { return rayleigh_; }

  // Modal damping C_modal = (M Phi) diag(c) (M Phi)^T on top of the sparse C: Phi (n_free x r) are
  // mass-normalised modes, c_i = 2 zeta_i omega_i, so mode i gets zeta_i more damping and every
  // mode orthogonal to them (in M) none. A copy of this model with it (replacing any before).
  std::shared_ptr<BridgeModel> with_modal_damping(const Matrix& shapes, const Vector& coefficients) const;
  bool has_modal_damping() const { return modal_coefficients_.size() > 0; }
  const Matrix& modal_damping_shapes() const { return modal_shapes_; }            // Phi
  const Matrix& modal_damping_basis() const { return modal_basis_; }              // M Phi
  const Vector& modal_damping_coefficients() const { return modal_coefficients_; }  // c
  const Matrix& modal_damping_reaction_basis() const { return modal_reaction_basis_; }  // M_rf Phi

  const std::vector<ElementGeometry>& elements() const { return elements_; }
  const std::vector<TrackLine>& track_lines() const { return track_lines_; }
  const std::vector<Vector3>& node_coordinates() const { return coordinates_; }

  // Rows of [K; C; M] coupling each fixed DOF to the free DOFs (for reactions): row r belongs to
  // full DOF fixed_dofs()[r].
  const std::vector<int>& fixed_dofs() const { return fixed_full_dofs_; }
  const SparseMatrix& reaction_stiffness() const { return K_rf_; }
  const SparseMatrix& reaction_damping() const { return C_rf_; }
  const SparseMatrix& reaction_mass() const { return M_rf_; }
  // Springs to ground per node: stiffness and damping per component (for their reaction forces).
  const std::vector<SpringSpec>& ground_springs() const { return ground_springs_; }

  // Mass of the elements (mass per length x length) and point masses, plus for imported matrices
  // the rigid translation mass e_x^T M_imported e_x over the free ux DOFs (e_x = 1 at every free ux).
  double total_mass() const { return total_mass_; }

 private:
  Index n_nodes_ = 0;
  Index n_free_ = 0;
  std::vector<int> dof_map_;
  std::vector<int> fixed_full_dofs_;
  std::vector<Vector3> coordinates_;
  std::vector<ElementGeometry> elements_;
  std::vector<TrackLine> track_lines_;
  std::vector<SpringSpec> ground_springs_;
  std::vector<long long> node_labels_;
  SparseMatrix K_, M_, C_discrete_;
  SparseMatrix K_remainder_;
  SparseMatrix K_rf_, C_rf_, M_rf_;
  RayleighDamping rayleigh_;
  Matrix modal_shapes_, modal_basis_, modal_reaction_basis_;
  Vector modal_coefficients_;
  double total_mass_ = 0.0;
};

}  // namespace trainbridge::bridge
