#include "trainbridge/vehicle/vehicle_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <Eigen/Dense>
#include <sstream>

#include "trainbridge/common/errors.hpp"

namespace trainbridge::vehicle {

const char* component_name(int component) {
  static const char* names[] = {"Y", "Z", "U", "V", "W"};
  return (component >= 0 && component < components_per_body) ? names[component] : "?";
}

namespace {

// Displacement of a point of a body along a direction, per unit of each body component.
// r = point - CG with r_x forward, r_y left, r_z up (see docs/conventions.md).
std::array<double, components_per_body> point_row(const RigidBody& body, const SuspensionUnit& unit) {
  const double rx = -(unit.offset - body.offset);
  const double ry = unit.y;
  const double rz = unit.height - body.height;
  std::array<double, components_per_body> row{};
  switch (unit.direction) {
    case 0:  // horizontal plane only: dx = -W ry
      row[comp_W] = -ry;
      break;
    case 1:  // dy = Y + W rx - U rz
      row[comp_Y] = 1.0;
      row[comp_W] = rx;
      row[comp_U] = -rz;
      break;
    case 2:  // dz = Z + U ry - V rx
      row[comp_Z] = 1.0;
      row[comp_U] = ry;
      row[comp_V] = -rx;
      break;
    default:  // rotational unit about x, y, z
      row[comp_U + (unit.direction - 3)] = 1.0;
      break;
  }
  return row;
}

bool finite_nonneg(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

VehicleModel::VehicleModel(VehicleDescription description) : d_(std::move(description)) {
  const std::string& nm = d_.name;
  TB_CHECK_ARG(std::isfinite(d_.half_contact_distance) && d_.half_contact_distance > 0.0, "vehicle '", nm,
               "': half_contact_distance b0 must be > 0, got ", d_.half_contact_distance);
  TB_CHECK_ARG(std::isfinite(d_.wheel_radius) && d_.wheel_radius > 0.0, "vehicle '", nm,
               "': wheel radius r0 must be > 0, got ", d_.wheel_radius);
  TB_CHECK_ARG(std::isfinite(d_.gravity) && d_.gravity >= 0.0, "vehicle '", nm, "': gravity must be >= 0, got ",
               d_.gravity);
  TB_CHECK_ARG(!d_.wheelsets.empty(), "vehicle '", nm, "': a vehicle needs at least one wheelset");
  TB_CHECK_ARG(std::isfinite(d_.length) && d_.length >= 0.0, "vehicle '", nm, "': length must be >= 0, got ",
               d_.length);
  TB_CHECK_ARG(std::isfinite(d_.floor_height), "vehicle '", nm, "': floor_height must be finite");
  const int n_bodies = static_cast<int>(d_.bodies.size());
  TB_CHECK_ARG(d_.car_body >= -1 && d_.car_body < n_bodies, "vehicle '", nm, "': car_body index ", d_.car_body,
               " out of range");
  for (const auto& b : d_.bodies) {
    TB_CHECK_ARG(finite_nonneg(b.mass) && finite_nonneg(b.Jx) && finite_nonneg(b.Jy) && finite_nonneg(b.Jz),
                 "vehicle '", nm, "': body '", b.name, "' has a negative or non-finite mass or inertia");
    TB_CHECK_ARG(std::isfinite(b.offset) && std::isfinite(b.height), "vehicle '", nm, "': body '", b.name,
                 "' has a non-finite position");
  }
  for (std::size_t w = 0; w < d_.wheelsets.size(); ++w) {
    const auto& c = d_.wheelsets[w];
    TB_CHECK_ARG(c.body >= -1 && c.body < n_bodies, "vehicle '", nm, "': wheelset ", w + 1, " body index ", c.body,
                 " out of range");
    TB_CHECK_ARG(std::isfinite(c.offset) && c.offset >= 0.0 && c.offset <= d_.length, "vehicle '", nm,
                 "': wheelset ", w + 1, " offset must lie in [0, length=", d_.length, "], got ", c.offset);
    TB_CHECK_ARG(finite_nonneg(c.extra_load), "vehicle '", nm, "': wheelset ", w + 1,
                 " axle load must be >= 0, got ", c.extra_load);
    TB_CHECK_ARG(finite_nonneg(c.lateral_creep), "vehicle '", nm, "': lateral_creep must be >= 0, got ",
                 c.lateral_creep);
    TB_CHECK_ARG(finite_nonneg(c.longitudinal_creep), "vehicle '", nm, "': longitudinal_creep must be >= 0, got ",
                 c.longitudinal_creep);
    TB_CHECK_ARG(finite_nonneg(c.conicity), "vehicle '", nm, "': conicity must be >= 0, got ", c.conicity);
    TB_CHECK_ARG(finite_nonneg(c.gravitational_stiffness), "vehicle '", nm,
                 "': gravitational_stiffness must be >= 0, got ", c.gravitational_stiffness);
  }
  for (const auto& u : d_.units) {
    TB_CHECK_ARG(u.body_a >= 0 && u.body_a < n_bodies && u.body_b >= -1 && u.body_b < n_bodies &&
                     u.body_a != u.body_b,
                 "vehicle '", nm, "': suspension unit with invalid bodies ", u.body_a, ", ", u.body_b);
    TB_CHECK_ARG(u.direction >= 0 && u.direction <= 5, "vehicle '", nm, "': suspension direction ", u.direction,
                 " not in 0..5");
    TB_CHECK_ARG(finite_nonneg(u.stiffness) && finite_nonneg(u.damping), "vehicle '", nm,
                 "': suspension stiffness and damping must be >= 0, got ", u.stiffness, ", ", u.damping);
    TB_CHECK_ARG(std::isfinite(u.offset) && std::isfinite(u.y) && std::isfinite(u.height), "vehicle '", nm,
                 "': suspension unit position must be finite");
  }
  assemble();
  check_support();
  compute_static_loads();
}

void VehicleModel::assemble() {
  const int n_bodies = static_cast<int>(d_.bodies.size());
  const Index n_ws = n_wheelsets();
  dof_of_.assign(components_per_body * n_bodies, -1);
  dep_of_.assign(components_per_body * n_bodies, -1);
  std::vector<int> dep_owner(3 * n_ws, -1);
  for (int b = 0; b < n_bodies; ++b) {
    const RigidBody& body = d_.bodies[b];
    for (int c = 0; c < components_per_body; ++c) {
      if (body.dofs[c] == DofKind::independent) {
        dof_of_[components_per_body * b + c] = static_cast<int>(labels_.size());
        labels_.push_back(body.name + "." + component_name(c));
      } else if (body.dofs[c] == DofKind::rail) {
        TB_CHECK_ARG(c == comp_Z || c == comp_U, "vehicle '", d_.name, "': body '", body.name,
                     "': only Z and U can follow the rail");
        TB_CHECK_ARG(body.wheelset >= 0 && body.wheelset < n_ws, "vehicle '", d_.name, "': body '", body.name,
                     "' follows the rail but names no wheelset");
        const int dep = 3 * body.wheelset + (c == comp_Z ? 0 : 1);
        TB_CHECK_ARG(dep_owner[dep] < 0, "vehicle '", d_.name, "': two bodies follow the rail of wheelset ",
                     body.wheelset + 1);
        dep_owner[dep] = b;
        dep_of_[components_per_body * b + c] = dep;
      }
    }
    TB_CHECK_ARG(body.mass == 0.0 || body.dofs[comp_Z] != DofKind::absent, "vehicle '", d_.name, "': body '",
                 body.name, "' has mass but no vertical DOF, so its weight has no load path");
  }
  const Index n = n_dofs();
  const Index nd = 3 * n_ws;
  const Index nf = n + nd;
  auto full_index = [&](int body, int c) -> int {
    const int i = dof_of_[components_per_body * body + c];
    if (i >= 0) return i;
    const int j = dep_of_[components_per_body * body + c];
    return j >= 0 ? static_cast<int>(n) + j : -1;
  };
  Matrix Kf = Matrix::Zero(nf, nf), Cf = Matrix::Zero(nf, nf);
  Vector mf = Vector::Zero(nf);
  for (int b = 0; b < n_bodies; ++b) {
    const RigidBody& body = d_.bodies[b];
    const double inertia[components_per_body] = {body.mass, body.mass, body.Jx, body.Jy, body.Jz};
    for (int c = 0; c < components_per_body; ++c) {
      const int f = full_index(b, c);
      if (f >= 0) mf[f] = inertia[c];
    }
  }
  Vector row(nf);
  for (const SuspensionUnit& unit : d_.units) {
    row.setZero();
    const int bodies[2] = {unit.body_a, unit.body_b};
    for (int side = 0; side < 2; ++side) {
      if (bodies[side] < 0) continue;
      const auto r = point_row(d_.bodies[bodies[side]], unit);
      const double sign = side == 0 ? 1.0 : -1.0;
      for (int c = 0; c < components_per_body; ++c) {
        const int f = full_index(bodies[side], c);
        if (f >= 0 && r[c] != 0.0) row[f] += sign * r[c];
      }
    }
    Kf.noalias() += unit.stiffness * row * row.transpose();
    Cf.noalias() += unit.damping * row * row.transpose();
  }
  M_ = mf.head(n).asDiagonal();
  M_dd_ = mf.tail(nd).asDiagonal();
  K_ = Kf.topLeftCorner(n, n);
  C_ = Cf.topLeftCorner(n, n);
  K_id_ = Kf.topRightCorner(n, nd);
  C_id_ = Cf.topRightCorner(n, nd);
  K_di_ = Kf.bottomLeftCorner(nd, n);
  C_di_ = Cf.bottomLeftCorner(nd, n);
  K_dd_ = Kf.bottomRightCorner(nd, nd);
  C_dd_ = Cf.bottomRightCorner(nd, nd);

  if (d_.car_body >= 0) {
    has_car_body_ = true;
    for (int c = 0; c < components_per_body; ++c) car_body_dofs_[c] = dof_index(d_.car_body, c);
  }
  for (Index i = 0; i < n; ++i)
    TB_CHECK_ARG(M_(i, i) > 0.0, "vehicle '", d_.name, "': DOF ", labels_[i],
                 " has zero mass or inertia (give the body a positive mass and inertia)");

  for (std::size_t w = 0; w < d_.wheelsets.size(); ++w) {
    const WheelsetContact& c = d_.wheelsets[w];
    if (c.body < 0) continue;
    const int y = dof_index(c.body, comp_Y), yaw = dof_index(c.body, comp_W);
    if (y >= 0 && (c.lateral_creep > 0.0)) has_creep_ = true;
    if (yaw >= 0) {
      has_yaw_ = true;
      TB_CHECK_ARG(y >= 0, "vehicle '", d_.name, "': wheelset ", w + 1, " has a yaw DOF but no lateral DOF");
      if (c.longitudinal_creep > 0.0) has_creep_ = true;
    }
  }
}

void VehicleModel::check_support() const {
  // Every independent DOF must be held by a spring or by the wheel-rail contact: look for a
  // zero-stiffness mode of K (mass-normalised), with the creep-held wheelset DOFs grounded.
  const Index n = n_dofs();
  if (n == 0) return;
  const Vector inv_sqrt_m = M_.diagonal().cwiseSqrt().cwiseInverse();
  Matrix A = inv_sqrt_m.asDiagonal() * K_ * inv_sqrt_m.asDiagonal();
  const double scale = std::max(1.0, A.diagonal().maxCoeff());
  for (const WheelsetContact& c : d_.wheelsets) {
    if (c.body < 0) continue;
    const int y = dof_index(c.body, comp_Y), yaw = dof_index(c.body, comp_W);
    if (y >= 0 && (c.lateral_creep > 0.0 || c.gravitational_stiffness > 0.0)) A(y, y) += scale;
    if (yaw >= 0 && c.longitudinal_creep > 0.0) A(yaw, yaw) += scale;
  }
  Eigen::SelfAdjointEigenSolver<Matrix> eig(A);
  const double lmax = std::max(eig.eigenvalues().maxCoeff(), scale);
  if (eig.eigenvalues().minCoeff() > 1e-10 * lmax) return;
  const Vector mode = eig.eigenvectors().col(0);
  std::ostringstream free_dofs;
  int listed = 0;
  for (Index i = 0; i < n; ++i) {
    if (std::abs(mode[i]) > 0.2 * mode.cwiseAbs().maxCoeff() && listed < 6) {
      free_dofs << (listed ? ", " : "") << labels_[i];
      ++listed;
    }
  }
  throw InputError(detail::concat("vehicle '", d_.name, "': the suspension leaves a free mechanism involving ",
                                  free_dofs.str(),
                                  " (a zero stiffness where a DOF needs support, or a wheelset lateral/yaw DOF"
                                  " without creep)"));
}

void VehicleModel::compute_static_loads() {
  const Index n = n_dofs(), n_ws = n_wheelsets();
  Vector g_i = Vector::Zero(n), g_d = Vector::Zero(3 * n_ws);
  for (std::size_t b = 0; b < d_.bodies.size(); ++b) {
    const RigidBody& body = d_.bodies[b];
    const int i = dof_index(static_cast<int>(b), comp_Z);
    const int j = dep_of_[components_per_body * b + comp_Z];
    if (i >= 0) g_i[i] -= body.mass * d_.gravity;
    if (j >= 0) g_d[j] -= body.mass * d_.gravity;
  }
  Vector q = Vector::Zero(n);
  if (n > 0) {
    Eigen::CompleteOrthogonalDecomposition<Matrix> cod(K_);
    q = cod.solve(g_i);
    const double res = (K_ * q - g_i).norm();
    TB_CHECK_ARG(res <= 1e-8 * std::max(1.0, g_i.norm()), "vehicle '", d_.name,
                 "': the bodies' weight has no load path to the wheelsets (static residual ", res, " N)");
  }
  const Vector reaction = K_di_ * q - g_d;  // generalised force the rail supplies
  static_loads_.resize(n_ws, 2);
  const double b0 = d_.half_contact_distance;
  for (Index w = 0; w < n_ws; ++w) {
    const double total = reaction[3 * w] + d_.wheelsets[w].extra_load;
    const double diff = reaction[3 * w + 1] / b0;  // P_left - P_right
    static_loads_(w, 0) = 0.5 * (total + diff);
    static_loads_(w, 1) = 0.5 * (total - diff);
    TB_CHECK_ARG(static_loads_(w, 0) >= 0.0 && static_loads_(w, 1) >= 0.0, "vehicle '", d_.name,
                 "': negative static wheel load at wheelset ", w + 1, " (", static_loads_(w, 0), ", ",
                 static_loads_(w, 1), " N): the vehicle tips over its wheels");
  }
}

Vector VehicleModel::wheelset_offsets() const {
  Vector out(n_wheelsets());
  for (Index w = 0; w < n_wheelsets(); ++w) out[w] = d_.wheelsets[w].offset;
  return out;
}

double VehicleModel::total_mass() const {
  if (d_.kind == "matrices") return total_mass_;
  double m = 0.0;
  for (const auto& b : d_.bodies) m += b.mass;
  double extra = 0.0;
  for (const auto& c : d_.wheelsets) extra += c.extra_load;
  return m + (d_.gravity > 0.0 ? extra / d_.gravity : 0.0);
}

SpeedTerms VehicleModel::speed_terms(double speed) const {
  TB_CHECK_ARG(std::isfinite(speed) && speed >= 0.0, "vehicle '", d_.name, "': speed must be >= 0, got ", speed);
  TB_CHECK_ARG(speed > 0.0 || !has_creep_, "vehicle '", d_.name,
               "': speed must be > 0 for a model with wheel-rail creep (the creep damping is 2 f / V), got ",
               speed);
  return build_speed_terms(speed);
}

SpeedTerms VehicleModel::speed_independent_terms() const {
  // every speed-dependent term is a creep term 2 f / V: at V = inf they vanish (x / inf = 0)
  return build_speed_terms(std::numeric_limits<double>::infinity());
}

SpeedTerms VehicleModel::build_speed_terms(double speed) const {
  const Index n = n_dofs(), n_ws = n_wheelsets(), ne = excitation_channels * n_ws;
  const double b0 = d_.half_contact_distance, r0 = d_.wheel_radius;
  SpeedTerms t;
  t.speed = speed;
  t.C = C_;
  t.K = K_;
  t.X = Matrix::Zero(n, ne);
  t.X_yaw = Matrix::Zero(n, n_ws);
  t.F_u = Matrix::Zero(force_channels * n_ws, n);
  t.F_v = Matrix::Zero(force_channels * n_ws, n);
  t.F_e = Matrix::Zero(force_channels * n_ws, ne);
  t.F_yaw = Matrix::Zero(force_channels * n_ws, n_ws);
  t.P0 = Vector::Zero(force_channels * n_ws);

  // Dependent (rail-following) coordinates: forcing -K_id d - C_id d' and their reactions.
  auto dep_channel = [](Index dep, int derivative) {
    static constexpr int base[3] = {ch_z, ch_theta, ch_y};
    return excitation_channels * (dep / 3) + base[dep % 3] + derivative;
  };
  for (Index j = 0; j < 3 * n_ws; ++j) {
    t.X.col(dep_channel(j, 0)) -= K_id_.col(j);
    t.X.col(dep_channel(j, 1)) -= C_id_.col(j);
  }

  for (Index w = 0; w < n_ws; ++w) {
    const WheelsetContact& c = d_.wheelsets[w];
    const Index e0 = excitation_channels * w;
    // Reactions of the rail on the dependent coordinates: R = M d'' + K_di q + K_dd d + C_di q' + C_dd d'.
    // (z, theta, y: the y reaction exists only for a model from matrices.)
    Eigen::RowVectorXd Ru[3], Rv[3], Re[3];
    for (int k = 0; k < 3; ++k) {
      const Index j = 3 * w + k;
      Ru[k] = K_di_.row(j);
      Rv[k] = C_di_.row(j);
      Re[k] = Eigen::RowVectorXd::Zero(ne);
      for (Index jj = 0; jj < 3 * n_ws; ++jj) {
        Re[k][dep_channel(jj, 0)] += K_dd_(j, jj);
        Re[k][dep_channel(jj, 1)] += C_dd_(j, jj);
        Re[k][dep_channel(jj, 2)] += M_dd_(j, jj);
      }
    }
    // Lateral force of the rails on the wheelset, F_y = -2 f22 xi_y - k_g dy, with the creepage at
    // the contact point (r0 below the axle, so it moves by Y + r0 U) relative to the rail.
    Eigen::RowVectorXd Fy_u = Eigen::RowVectorXd::Zero(n), Fy_v = Eigen::RowVectorXd::Zero(n);
    Eigen::RowVectorXd Fy_e = Eigen::RowVectorXd::Zero(ne), Fy_yaw = Eigen::RowVectorXd::Zero(n_ws);
    const int y = c.body >= 0 ? dof_index(c.body, comp_Y) : -1;
    const int yaw = c.body >= 0 ? dof_index(c.body, comp_W) : -1;
    if (y >= 0) {
      const double f2 = 2.0 * c.lateral_creep;
      if (f2 > 0.0) {
        Fy_v[y] -= f2 / speed;
        Fy_e[e0 + ch_dtheta] -= f2 * r0 / speed;
        Fy_e[e0 + ch_dy] += f2 / speed;
        if (yaw >= 0) {  // xi_y also holds -(psi_w - psi_rail)
          Fy_u[yaw] += f2;
          Fy_yaw[w] -= f2;
        }
      }
      const double kg = c.gravitational_stiffness;
      Fy_u[y] -= kg;
      Fy_e[e0 + ch_theta] -= kg * r0;
      Fy_e[e0 + ch_y] += kg;
      t.K.row(y) -= Fy_u;
      t.C.row(y) -= Fy_v;
      t.X.row(y) += Fy_e;
      t.X_yaw.row(y) += Fy_yaw;
    }
    if (yaw >= 0 && c.longitudinal_creep > 0.0) {
      // Yaw moment of the longitudinal creep forces: Mz = -2 b0 f11 (lambda dy / r0 + b0 W' / V).
      const double k = 2.0 * b0 * c.longitudinal_creep;
      t.K(yaw, y) += k * c.conicity / r0;
      t.C(yaw, yaw) += k * b0 / speed;
      t.X(yaw, e0 + ch_theta) -= k * c.conicity;
      t.X(yaw, e0 + ch_y) += k * c.conicity / r0;
    }
    // Wheel forces: P_l + P_r = P0 + R_z, b0 (P_l - P_r) = b0 dP0 + R_theta - r0 F_y,
    // H_l = H_r = -(F_y + R_y) / 2.  A description has F_y (creep) and no R_y; a model from
    // matrices has R_y (its creep, if any, is a unit at the contact point, whose lever r0 is
    // already in R_theta) and no F_y.
    const Index r = force_channels * w;
    t.F_u.row(r + f_P_left) = 0.5 * Ru[0] + (0.5 / b0) * (Ru[1] - r0 * Fy_u);
    t.F_u.row(r + f_P_right) = 0.5 * Ru[0] - (0.5 / b0) * (Ru[1] - r0 * Fy_u);
    t.F_v.row(r + f_P_left) = 0.5 * Rv[0] + (0.5 / b0) * (Rv[1] - r0 * Fy_v);
    t.F_v.row(r + f_P_right) = 0.5 * Rv[0] - (0.5 / b0) * (Rv[1] - r0 * Fy_v);
    t.F_e.row(r + f_P_left) = 0.5 * Re[0] + (0.5 / b0) * (Re[1] - r0 * Fy_e);
    t.F_e.row(r + f_P_right) = 0.5 * Re[0] - (0.5 / b0) * (Re[1] - r0 * Fy_e);
    t.F_yaw.row(r + f_P_left) = -(0.5 / b0) * r0 * Fy_yaw;
    t.F_yaw.row(r + f_P_right) = (0.5 / b0) * r0 * Fy_yaw;
    for (int h : {f_H_left, f_H_right}) {
      t.F_u.row(r + h) = -0.5 * (Fy_u + Ru[2]);
      t.F_v.row(r + h) = -0.5 * (Fy_v + Rv[2]);
      t.F_e.row(r + h) = -0.5 * (Fy_e + Re[2]);
      t.F_yaw.row(r + h) = -0.5 * Fy_yaw;
    }
    t.P0[r + f_P_left] = static_loads_(w, 0);
    t.P0[r + f_P_right] = static_loads_(w, 1);
  }
  return t;
}

Matrix VehicleModel::floor_acceleration_map(const Eigen::Ref<const RowMatrix>& points) const {
  TB_CHECK_ARG(has_car_body_, "vehicle '", d_.name, "' (", d_.kind, ") has no car body for floor accelerations");
  TB_CHECK_SIZE("floor points: columns (x, y)", Index(2), points.cols());
  TB_CHECK_ARG(points.allFinite(), "vehicle '", d_.name, "': floor points must be finite");
  const Index np = points.rows();
  Matrix map = Matrix::Zero(2 * np, n_dofs());
  auto put = [&](Index row, int component, double value) {
    const int i = car_body_dofs_[component];
    if (i >= 0) map(row, i) += value;
  };
  for (Index p = 0; p < np; ++p) {
    const double x = points(p, 0), y = points(p, 1), z = d_.floor_height;
    put(2 * p, comp_Y, 1.0);  // lateral: Y + W x - U z
    put(2 * p, comp_W, x);
    put(2 * p, comp_U, -z);
    put(2 * p + 1, comp_Z, 1.0);  // vertical: Z + U y - V x
    put(2 * p + 1, comp_U, y);
    put(2 * p + 1, comp_V, -x);
  }
  return map;
}

}  // namespace trainbridge::vehicle

namespace trainbridge::vehicle {

Vector VehicleModel::solve_mass(const Vector& rhs) const {
  // The same operation order as before full mass matrices existed, so descriptions stay bit-identical.
  if (mass_diagonal_) return M_.diagonal().cwiseInverse().cwiseProduct(rhs);
  return mass_llt_.solve(rhs);
}

FullMatrices VehicleModel::full_matrices(double speed) const {
  TB_CHECK_ARG(std::isfinite(speed) && speed >= 0.0, "vehicle '", d_.name, "': speed must be >= 0, got ", speed);
  if (d_.kind == "matrices") {
    FullMatrices out = given_;
    out.speed = speed;
    return out;
  }
  TB_CHECK_ARG(speed > 0.0 || !has_creep_, "vehicle '", d_.name,
               "': the full matrices hold the creep damping 2 f22 / V: speed must be > 0, got ", speed);
  TB_CHECK_ARG(!(has_creep_ && has_yaw_), "vehicle '", d_.name,
               "': creep with a wheelset yaw DOF acts against the rail yaw angle, which matrices of the rail "
               "displacements cannot carry");
  const Index n = n_dofs(), n_ws = n_wheelsets();
  FullMatrices out;
  out.speed = speed;
  out.dof_labels = labels_;
  out.car_body = car_body_dofs_;
  // Which rail-following coordinates exist, and their labels.
  std::vector<std::string> dep_label(3 * n_ws);
  for (std::size_t b = 0; b < d_.bodies.size(); ++b)
    for (int c : {comp_Z, comp_U}) {
      const int j = dep_of_[components_per_body * b + c];
      if (j >= 0) dep_label[j] = d_.bodies[b].name + "." + component_name(c);
    }
  std::vector<int> creep_y(n_ws, -1);  // independent lateral DOF held by creep / k_gy
  for (Index w = 0; w < n_ws; ++w) {
    const WheelsetContact& c = d_.wheelsets[w];
    if (c.body < 0) continue;
    const int y = dof_index(c.body, comp_Y);
    if (y < 0 || (c.lateral_creep <= 0.0 && c.gravitational_stiffness <= 0.0)) continue;
    creep_y[w] = y;
    const std::string& body = d_.bodies[c.body].name;
    if (dep_label[3 * w + 1].empty()) dep_label[3 * w + 1] = body + ".U";  // the creepage reads the rail roll
    dep_label[3 * w + 2] = body + ".rail_Y";
  }
  std::vector<int> full_of(3 * n_ws, -1);
  Index nf = n;
  out.rail_dofs.assign(n_ws, {-1, -1, -1});
  for (Index j = 0; j < 3 * n_ws; ++j) {
    if (dep_label[j].empty()) continue;
    full_of[j] = static_cast<int>(nf++);
    out.rail_dofs[j / 3][j % 3] = full_of[j];
    out.dof_labels.push_back(dep_label[j]);
  }
  out.M = Matrix::Zero(nf, nf);
  out.C = Matrix::Zero(nf, nf);
  out.K = Matrix::Zero(nf, nf);
  out.M.topLeftCorner(n, n) = M_;
  out.C.topLeftCorner(n, n) = C_;
  out.K.topLeftCorner(n, n) = K_;
  for (Index j = 0; j < 3 * n_ws; ++j) {
    if (full_of[j] < 0) continue;
    const Index fj = full_of[j];
    out.K.block(0, fj, n, 1) = K_id_.col(j);
    out.C.block(0, fj, n, 1) = C_id_.col(j);
    out.K.block(fj, 0, 1, n) = K_di_.row(j);
    out.C.block(fj, 0, 1, n) = C_di_.row(j);
    for (Index jj = 0; jj < 3 * n_ws; ++jj) {
      if (full_of[jj] < 0) continue;
      out.M(fj, full_of[jj]) = M_dd_(j, jj);
      out.C(fj, full_of[jj]) = C_dd_(j, jj);
      out.K(fj, full_of[jj]) = K_dd_(j, jj);
    }
  }
  // The creep as a unit at the contact point (r0 below the axle: it moves by Y_w + r0 U_w) against
  // the rail: the same forces as SpeedTerms' F_y = -2 f22 xi_y - k_gy dy (no yaw DOF here).
  for (Index w = 0; w < n_ws; ++w) {
    if (creep_y[w] < 0) continue;
    const WheelsetContact& c = d_.wheelsets[w];
    Vector row = Vector::Zero(nf);
    row[creep_y[w]] = 1.0;
    row[full_of[3 * w + 1]] = d_.wheel_radius;
    row[full_of[3 * w + 2]] = -1.0;
    if (c.lateral_creep > 0.0) out.C.noalias() += (2.0 * c.lateral_creep / speed) * row * row.transpose();
    out.K.noalias() += c.gravitational_stiffness * row * row.transpose();
  }
  return out;
}

}  // namespace trainbridge::vehicle
