// VehicleModel::from_matrices: a vehicle from the linear matrices of a multibody program.
//
// The rail-following DOFs (per wheelset z, optionally roll and lateral) are eliminated exactly as
// the dependent DOFs of a VehicleDescription: the independent equations are forced by
// -(K_id d + C_id d'), and the wheel forces are the reactions R = M_dd d'' + K_di q + K_dd d +
// C_di q' + C_dd d' at the rail-following DOFs (docs/conventions.md, "Vehicles from matrices").
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include <Eigen/Dense>

#include "trainbridge/common/errors.hpp"
#include "trainbridge/vehicle/vehicle_model.hpp"

namespace trainbridge::vehicle {

namespace {

// Relative round-off allowed in "zero" and "symmetric": a matrix exported as text with 12
// significant digits carries 1e-12 relative noise; 1e-10 leaves a factor 100 above it and is
// still far below any physical coupling.
constexpr double export_round_off = 1e-10;

const char* rail_name(int k) {
  static const char* names[] = {"z", "roll", "y"};
  return names[k];
}

std::string dof_list(const Vector& mode, const std::vector<std::string>& labels, const std::vector<int>& index) {
  std::ostringstream out;
  const double big = mode.cwiseAbs().maxCoeff();
  int listed = 0;
  for (Index i = 0; i < mode.size() && listed < 6; ++i)
    if (std::abs(mode[i]) > 0.2 * big) out << (listed++ ? ", " : "") << labels[index[i]];
  return out.str();
}

}  // namespace

VehicleModel VehicleModel::from_matrices(const LinearVehicleSpec& spec) {
  const std::string who = "vehicle '" + spec.name + "' (from matrices)";
  const Index nf = spec.M.rows();
  TB_CHECK_ARG(nf > 0, who, ": M is empty");
  TB_CHECK_ARG(spec.M.cols() == nf, who, ": M must be square: expected ", nf, " x ", nf, ", got ", nf, " x ",
               spec.M.cols());
  TB_CHECK_ARG(spec.C.rows() == nf && spec.C.cols() == nf, who, ": C: expected ", nf, " x ", nf,
               " (the shape of M), got ", spec.C.rows(), " x ", spec.C.cols());
  TB_CHECK_ARG(spec.K.rows() == nf && spec.K.cols() == nf, who, ": K: expected ", nf, " x ", nf,
               " (the shape of M), got ", spec.K.rows(), " x ", spec.K.cols());
  for (const auto& [what, A] : {std::pair<const char*, const Matrix*>{"M", &spec.M}, {"C", &spec.C}, {"K", &spec.K}})
    for (Index j = 0; j < nf; ++j)
      for (Index i = 0; i < nf; ++i)
        TB_CHECK_ARG(std::isfinite((*A)(i, j)), who, ": ", what, "[", i, ", ", j, "] is not finite: ", (*A)(i, j));
  std::vector<std::string> labels = spec.dof_labels;
  if (labels.empty())
    for (Index i = 0; i < nf; ++i) labels.push_back("dof_" + std::to_string(i));
  TB_CHECK_ARG(static_cast<Index>(labels.size()) == nf, who, ": dof_labels: expected ", nf, " labels, got ",
               labels.size());
  {
    std::set<std::string> seen;
    for (const auto& l : labels) TB_CHECK_ARG(seen.insert(l).second, who, ": DOF label '", l, "' is given twice");
  }
  const double m_scale = spec.M.cwiseAbs().maxCoeff();
  for (Index j = 0; j < nf; ++j)
    for (Index i = 0; i < j; ++i)
      TB_CHECK_ARG(std::abs(spec.M(i, j) - spec.M(j, i)) <= export_round_off * m_scale, who,
                   ": M must be symmetric: M[", labels[i], ", ", labels[j], "] = ", spec.M(i, j), " but M[",
                   labels[j], ", ", labels[i], "] = ", spec.M(j, i));
  TB_CHECK_ARG(std::isfinite(spec.half_contact_distance) && spec.half_contact_distance > 0.0, who,
               ": half_contact_distance b0 must be > 0, got ", spec.half_contact_distance);
  TB_CHECK_ARG(std::isfinite(spec.wheel_radius) && spec.wheel_radius > 0.0, who, ": wheel_radius must be > 0, got ",
               spec.wheel_radius);
  TB_CHECK_ARG(std::isfinite(spec.gravity) && spec.gravity >= 0.0, who, ": gravity must be >= 0, got ", spec.gravity);
  TB_CHECK_ARG(std::isfinite(spec.length) && spec.length >= 0.0, who, ": length must be >= 0, got ", spec.length);
  TB_CHECK_ARG(std::isfinite(spec.floor_height), who, ": floor_height must be finite, got ", spec.floor_height);
  const Index n_ws = static_cast<Index>(spec.wheelsets.size());
  TB_CHECK_ARG(n_ws > 0, who, ": a vehicle needs at least one wheelset");

  // Rail-following DOFs: dependent coordinate 3 w + k (k: z, roll, y) <- DOF index.
  std::vector<int> dep_dof(3 * n_ws, -1);
  std::vector<std::string> owner(nf);  // who claimed a DOF, for "named twice"
  for (Index w = 0; w < n_ws; ++w) {
    const MatrixWheelset& ws = spec.wheelsets[w];
    TB_CHECK_ARG(std::isfinite(ws.offset) && ws.offset >= 0.0 && ws.offset <= spec.length, who, ": wheelset ", w + 1,
                 ": offset must lie in [0, length=", spec.length, "], got ", ws.offset);
    TB_CHECK_ARG(ws.z >= 0, who, ": wheelset ", w + 1, ": the vertical DOF z is required");
    const int idx[3] = {ws.z, ws.roll, ws.y};
    for (int k = 0; k < 3; ++k) {
      if (idx[k] == -1 && k > 0) continue;
      TB_CHECK_ARG(idx[k] >= 0 && idx[k] < nf, who, ": wheelset ", w + 1, ": ", rail_name(k), " DOF ", idx[k],
                   " out of range: expected 0 .. ", nf - 1);
      const std::string me = "wheelset " + std::to_string(w + 1) + " " + rail_name(k);
      TB_CHECK_ARG(owner[idx[k]].empty(), who, ": DOF ", labels[idx[k]], " is named twice (", owner[idx[k]], " and ",
                   me, ")");
      owner[idx[k]] = me;
      dep_dof[3 * w + k] = idx[k];
    }
  }
  std::vector<int> indep;
  for (Index i = 0; i < nf; ++i)
    if (owner[i].empty()) indep.push_back(static_cast<int>(i));
  const Index n = static_cast<Index>(indep.size()), nd = 3 * n_ws;

  VehicleModel v;
  v.d_.name = spec.name;
  v.d_.kind = "matrices";
  v.d_.half_contact_distance = spec.half_contact_distance;
  v.d_.wheel_radius = spec.wheel_radius;
  v.d_.length = spec.length;
  v.d_.gravity = spec.gravity;
  v.d_.floor_height = spec.floor_height;
  for (const MatrixWheelset& ws : spec.wheelsets) {
    WheelsetContact c;  // no body: the creep, if any, is in the matrices
    c.offset = ws.offset;
    v.d_.wheelsets.push_back(c);
  }
  for (int i : indep) v.labels_.push_back(labels[i]);

  // Blocks; an absent rail DOF is a zero column (its excitation channel does not act).
  auto block = [&](const Matrix& A, const std::vector<int>& rows, const std::vector<int>& cols) {
    Matrix out = Matrix::Zero(static_cast<Index>(rows.size()), static_cast<Index>(cols.size()));
    for (std::size_t i = 0; i < rows.size(); ++i)
      for (std::size_t j = 0; j < cols.size(); ++j)
        if (rows[i] >= 0 && cols[j] >= 0) out(i, j) = A(rows[i], cols[j]);
    return out;
  };
  const Matrix M_sym = 0.5 * (spec.M + spec.M.transpose());
  v.M_ = block(M_sym, indep, indep);
  v.C_ = block(spec.C, indep, indep);
  v.K_ = block(spec.K, indep, indep);
  v.K_id_ = block(spec.K, indep, dep_dof);
  v.C_id_ = block(spec.C, indep, dep_dof);
  v.K_di_ = block(spec.K, dep_dof, indep);
  v.C_di_ = block(spec.C, dep_dof, indep);
  v.K_dd_ = block(spec.K, dep_dof, dep_dof);
  v.C_dd_ = block(spec.C, dep_dof, dep_dof);
  v.M_dd_ = block(M_sym, dep_dof, dep_dof);

  // The wheel forces have no map from the independent accelerations: an inertia coupling to a
  // rail-following DOF cannot be represented.
  const Matrix M_id = block(M_sym, indep, dep_dof);
  for (Index j = 0; j < nd; ++j)
    for (Index i = 0; i < n; ++i)
      if (std::abs(M_id(i, j)) > export_round_off * m_scale)
        throw InputError(detail::concat(who, ": mass coupling between independent DOF ", v.labels_[i],
                                        " and rail-following DOF ", labels[dep_dof[j]],
                                        ": expected 0 (principal axes at the body CGs), got ", M_id(i, j)));

  if (n > 0) {
    for (Index i = 0; i < n; ++i)
      TB_CHECK_ARG(v.M_(i, i) > 0.0, who, ": DOF ", v.labels_[i], " has mass or inertia ", v.M_(i, i),
                   " on the diagonal of M: expected > 0 for an independent DOF");
    v.mass_diagonal_ = v.M_.isDiagonal(0.0);
    v.mass_llt_.compute(v.M_);
    TB_CHECK_ARG(v.mass_llt_.info() == Eigen::Success, who,
                 ": M on the independent DOFs is not positive definite (a coupling exceeds the masses)");
    // A mechanism: a mode of the independent DOFs that neither K nor C holds with the rail held.
    // Mass-normalised, so that the threshold compares frequencies; a mode held by damping alone
    // (a wheelset's lateral creep at V > 0) is accepted, as for a description.
    const Matrix L_inv = v.mass_llt_.matrixL().solve(Matrix::Identity(n, n));
    const Matrix A = L_inv * v.K_ * L_inv.transpose();
    Eigen::JacobiSVD<Matrix> svd(A, Eigen::ComputeFullV);
    const Vector& sv = svd.singularValues();
    Index rank = 0;
    while (rank < n && sv[rank] > 1e-10 * std::max(sv[0], 1.0)) ++rank;
    if (rank < n) {
      const Matrix N = svd.matrixV().rightCols(n - rank);
      const Matrix B = N.transpose() * (L_inv * v.C_ * L_inv.transpose()) * N;
      Eigen::JacobiSVD<Matrix> svd_c(B, Eigen::ComputeFullV);
      const double c_scale = std::max((L_inv * v.C_ * L_inv.transpose()).cwiseAbs().maxCoeff(), 1e-300);
      const Index last = B.rows() - 1;
      if (!(svd_c.singularValues()[last] > 1e-10 * c_scale)) {
        const Vector mode = L_inv.transpose() * (N * svd_c.matrixV().col(last));
        throw InputError(detail::concat(who, ": a mechanism: K of the independent DOFs is singular with the "
                                        "rail-following DOFs held, and no damping holds the free mode of ",
                                        dof_list(mode, labels, indep)));
      }
    }
  }

  // Car-body DOFs for floor accelerations.
  bool any_car = false;
  for (int c = 0; c < components_per_body; ++c) {
    const int i = spec.car_body[c];
    if (i == -1) continue;
    TB_CHECK_ARG(i >= 0 && i < nf, who, ": car_body ", component_name(c), " DOF ", i, " out of range: expected 0 .. ",
                 nf - 1);
    TB_CHECK_ARG(owner[i].empty(), who, ": car_body ", component_name(c), " DOF ", labels[i],
                 " follows the rail (", owner[i], "): expected an independent DOF");
    for (int cc = 0; cc < c; ++cc)
      TB_CHECK_ARG(spec.car_body[cc] != i, who, ": DOF ", labels[i], " is named twice (car_body ",
                   component_name(cc), " and ", component_name(c), ")");
    v.car_body_dofs_[c] = static_cast<int>(std::find(indep.begin(), indep.end(), i) - indep.begin());
    any_car = true;
  }
  v.has_car_body_ = any_car;

  // Static wheel loads: given, or from gravity.  The weight is -g M u_r with u_r the vertical
  // rigid-body translation, found as the quasi-static response to a unit rise of every wheelset's
  // z (the rail DOFs roll and y held): no label or DOF type needs to be known.
  const double b0 = spec.half_contact_distance;
  v.static_loads_.resize(n_ws, 2);
  if (spec.static_wheel_loads.rows() > 0) {
    TB_CHECK_ARG(spec.static_wheel_loads.rows() == n_ws && spec.static_wheel_loads.cols() == 2, who,
                 ": static_wheel_loads: expected ", n_ws, " x 2 (n_wheelsets x [P_left, P_right]), got ",
                 spec.static_wheel_loads.rows(), " x ", spec.static_wheel_loads.cols());
    v.static_loads_ = spec.static_wheel_loads;
  } else {
    Vector d_r = Vector::Zero(nd);
    for (Index w = 0; w < n_ws; ++w) d_r[3 * w] = 1.0;
    Vector q_r = Vector::Zero(n), q0 = Vector::Zero(n);
    const Matrix M_ii = v.M_, M_dd = v.M_dd_;
    const Vector g_d = -spec.gravity * (M_dd * d_r);
    if (n > 0) {
      Eigen::CompleteOrthogonalDecomposition<Matrix> cod(v.K_);
      const Vector lift = -v.K_id_ * d_r;
      q_r = cod.solve(lift);
      const double res = (v.K_ * q_r - lift).norm();
      TB_CHECK_ARG(res <= 1e-8 * std::max(1.0, lift.norm()), who,
                   ": a uniform rise of the rail does not move the vehicle rigidly (static residual ", res,
                   " N): give static_wheel_loads");
      const Vector g_i = -spec.gravity * (M_ii * q_r);
      q0 = cod.solve(g_i);
      const double res0 = (v.K_ * q0 - g_i).norm();
      TB_CHECK_ARG(res0 <= 1e-8 * std::max(1.0, g_i.norm()), who,
                   ": the weight has no load path to the wheelsets (static residual ", res0, " N)");
    }
    const Vector reaction = v.K_di_ * q0 - g_d;
    for (Index w = 0; w < n_ws; ++w) {
      v.static_loads_(w, 0) = 0.5 * (reaction[3 * w] + reaction[3 * w + 1] / b0);
      v.static_loads_(w, 1) = 0.5 * (reaction[3 * w] - reaction[3 * w + 1] / b0);
    }
  }
  double total = 0.0;
  for (Index w = 0; w < n_ws; ++w)
    for (int side = 0; side < 2; ++side) {
      const double P = v.static_loads_(w, side);
      TB_CHECK_ARG(std::isfinite(P) && P >= 0.0, who, ": static wheel load of wheelset ", w + 1,
                   side == 0 ? " left" : " right", ": expected >= 0, got ", P, " N");
      total += P;
    }
  v.total_mass_ = spec.gravity > 0.0 ? total / spec.gravity : 0.0;

  v.given_.M = spec.M;
  v.given_.C = spec.C;
  v.given_.K = spec.K;
  v.given_.dof_labels = labels;
  for (Index w = 0; w < n_ws; ++w)
    v.given_.rail_dofs.push_back({dep_dof[3 * w], dep_dof[3 * w + 1], dep_dof[3 * w + 2]});
  v.given_.car_body = spec.car_body;
  return v;
}

}  // namespace trainbridge::vehicle
