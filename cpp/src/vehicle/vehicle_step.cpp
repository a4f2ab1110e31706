#include "trainbridge/vehicle/vehicle_step.hpp"

#include <cmath>

#include "trainbridge/common/errors.hpp"

namespace trainbridge::vehicle {

namespace {

bool wheelset_block_diagonal(const Matrix& Fe, Index n_ws) {
  for (Index j = 0; j < Fe.cols(); ++j)
    for (Index i = 0; i < Fe.rows(); ++i)
      if (i / force_channels != j / excitation_channels && Fe(i, j) != 0.0) return false;
  return Fe.rows() == force_channels * n_ws && Fe.cols() == excitation_channels * n_ws;
}

// F = E Fe^T, by wheelset blocks when Fe is block diagonal.
void excitation_forces(Eigen::Ref<RowMatrix> F, const Eigen::Ref<const RowMatrix>& E, const Matrix& Fe,
                       bool block_diagonal, Index n_ws) {
  if (!block_diagonal) {
    F.noalias() = E * Fe.transpose();
    return;
  }
  for (Index w = 0; w < n_ws; ++w)
    F.middleCols(force_channels * w, force_channels).noalias() =
        E.middleCols(excitation_channels * w, excitation_channels) *
        Fe.block(force_channels * w, excitation_channels * w, force_channels, excitation_channels).transpose();
}

bool nonzero(const Matrix& A) { return A.size() > 0 && A.cwiseAbs().maxCoeff() > 0.0; }

}  // namespace

StepWorkspace::StepWorkspace(const VehicleStep& step, Index block_rows) {
  const Index n = step.n_dofs(), ne = excitation_channels * step.n_wheelsets(), nf = force_channels * step.n_wheelsets();
  forcing_1.resize(block_rows, n);
  forces_1.resize(block_rows, nf);
  for (Vector* v : {&a_new, &w, &z, &rhs, &tmp}) v->setZero(n);
  const Index k = step.n_creep_dofs();
  small.setZero(k, k);
  coupling_k.setZero(k, ne);
  coupling_rhs.setZero(k, ne);
  small_rhs.setZero(k);
  small_x.setZero(k);
  small_lu = Eigen::PartialPivLU<Matrix>(k);
  gain.setZero(n, ne);
  force_gain.setZero(nf, n);
}

VehicleStep::VehicleStep(const VehicleModel& model, double speed, double dt, const NewmarkParameters& newmark)
    : dt_(dt), newmark_(newmark) {
  newmark_.validate();
  TB_CHECK_ARG(std::isfinite(dt) && dt > 0.0, "vehicle '", model.name(), "': time step dt must be > 0, got ", dt);
  terms_ = model.speed_terms(speed);
  n_ = model.n_dofs();
  n_ws_ = model.n_wheelsets();
  const Index n = n_, n_ws = n_ws_;
  // Default rail yaw psi = (dy/dt) / V folded into the dy/dt columns.
  X_eff_ = terms_.X;
  F_e_eff_ = terms_.F_e;
  if (model.has_wheelset_yaw()) {
    for (Index w = 0; w < n_ws; ++w) {
      X_eff_.col(excitation_channels * w + ch_dy) += terms_.X_yaw.col(w) / speed;
      F_e_eff_.col(excitation_channels * w + ch_dy) += terms_.F_yaw.col(w) / speed;
    }
  }
  fe_block_diagonal_ = wheelset_block_diagonal(terms_.F_e, n_ws);
  fe_eff_block_diagonal_ = wheelset_block_diagonal(F_e_eff_, n_ws);
  F_state_.resize(force_channels * n_ws, 3 * n);
  F_state_ << terms_.F_u, terms_.F_v, Matrix::Zero(force_channels * n_ws, n);
  {
    // Variable speed: the terms at V = inf (no creep) and their 1/V coefficients (terms(1) - terms(inf)).
    const SpeedTerms inf = model.speed_independent_terms(), one = model.speed_terms(1.0);
    if (nonzero(one.K - inf.K) || nonzero(one.X_yaw - inf.X_yaw) || nonzero(one.F_u - inf.F_u) ||
        nonzero(one.F_yaw - inf.F_yaw))
      throw SolverError(detail::concat("vehicle '", model.name(),
                                       "': internal error: a speed term that is not ~ 1/V (variable speed)"));
    C0_ = inf.C;
    C1_ = one.C - inf.C;
    X0_ = inf.X;
    X1_ = one.X - inf.X;
    Fv0_ = inf.F_v;
    Fv1_ = one.F_v - inf.F_v;
    Fe0_ = inf.F_e;
    Fe1_ = one.F_e - inf.F_e;
    X1_eff_ = X1_;
    Fe1_eff_ = Fe1_;
    if (model.has_wheelset_yaw()) {
      for (Index w = 0; w < n_ws; ++w) {  // the default rail yaw (dy/dt) / V: a 1/V term
        X1_eff_.col(excitation_channels * w + ch_dy) += inf.X_yaw.col(w);
        Fe1_eff_.col(excitation_channels * w + ch_dy) += inf.F_yaw.col(w);
      }
    }
    creep_damping_ = nonzero(C1_);
    x1_ = nonzero(X1_) || nonzero(X1_eff_);
    fv1_ = nonzero(Fv1_);
    fe1_ = nonzero(Fe1_);
    fe1_eff_ = nonzero(Fe1_eff_);
    fe0_block_diagonal_ = wheelset_block_diagonal(Fe0_, n_ws);
    F_state0_.resize(force_channels * n_ws, 3 * n);
    F_state0_ << inf.F_u, Fv0_, Matrix::Zero(force_channels * n_ws, n);
    pitch_inertia_ = Vector::Zero(n);
    const auto& bodies = model.description().bodies;
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      const int i = model.dof_index(static_cast<int>(b), comp_V);
      if (i >= 0) pitch_inertia_[i] = -bodies[b].mass * bodies[b].height;
    }
  }
  const double a = newmark_.alpha, b = newmark_.beta, g = newmark_.gamma;
  G_eff_.setZero(n, excitation_channels * n_ws);
  if (n > 0) {
    const Matrix& M = model.mass();
    const Matrix& C = terms_.C;
    const Matrix& K = terms_.K;
    const Matrix S = M + (1.0 + a) * g * dt * C + (1.0 + a) * b * dt * dt * K;
    Eigen::PartialPivLU<Matrix> lu(S);
    const double rcond = lu.rcond();
    if (!(rcond > 1e-14))
      throw SolverError(detail::concat("vehicle '", model.name(),
                                       "': the Newmark iteration matrix is singular (rcond ", rcond, ")"));
    P_.resize(n, 3 * n);
    P_.leftCols(n) = -lu.solve(K);
    P_.middleCols(n, n) = -lu.solve(C + (1.0 + a) * dt * K);
    P_.rightCols(n) = -(1.0 + a) * lu.solve(dt * (1.0 - g) * C + dt * dt * (0.5 - b) * K);
    G_ = lu.solve(terms_.X);
    G_eff_ = lu.solve(X_eff_);
    G_yaw_ = lu.solve(terms_.X_yaw);
    S0_ = M + (1.0 + a) * g * dt * C0_ + (1.0 + a) * b * dt * dt * K;
    lu0_.compute(S0_);
    G0_ = lu0_.solve(X0_);
    G1_ = lu0_.solve(X1_eff_);
    for (Index i = 0; i < n; ++i)
      if (C1_.row(i).cwiseAbs().maxCoeff() > 0.0 || C1_.col(i).cwiseAbs().maxCoeff() > 0.0) creep_dofs_.push_back(i);
    const Index k = static_cast<Index>(creep_dofs_.size());
    creep_D_.resize(k, k);
    Matrix Pk = Matrix::Zero(n, k);
    for (Index r = 0; r < k; ++r) {
      Pk(creep_dofs_[r], r) = 1.0;
      for (Index c = 0; c < k; ++c) creep_D_(r, c) = C1_(creep_dofs_[r], creep_dofs_[c]);
    }
    creep_W_ = lu0_.solve(Pk);
    creep_Q_ = Pk.transpose() * creep_W_;
  }
  // Forces of a step per unit rail excitation of that step, through the Newmark step.
  step_coupling_ = (1.0 + a) * (b * dt * dt * terms_.F_u + g * dt * terms_.F_v) * G_eff_ + F_e_eff_;
}

void VehicleStep::forcing(const Eigen::Ref<const RowMatrix>& E, const Eigen::Ref<const RowMatrix>& yaw,
                          const double* inv_speed, const double* accel, StepMode mode, Eigen::Ref<RowMatrix> G,
                          StepWorkspace& ws) const {
  if (n_ == 0) return;
  const Index rows = E.rows();
  if (!mode.variable) {
    G.noalias() = E * (mode.explicit_yaw ? G_ : G_eff_).transpose();
    if (mode.explicit_yaw) G.noalias() += yaw * G_yaw_.transpose();
    return;
  }
  // the forcing itself (not premultiplied by S^-1): f = X0 e + (1/V) X1 e + X_yaw psi - m h a
  G.noalias() = E * X0_.transpose();
  if (mode.explicit_yaw) G.noalias() += yaw * terms_.X_yaw.transpose();
  if (x1_) {
    auto G1 = ws.forcing_1.topRows(rows);
    G1.noalias() = E * forcing_1(mode.explicit_yaw).transpose();
    for (Index i = 0; i < rows; ++i) G.row(i) += inv_speed[i] * G1.row(i);
  }
  if (mode.longitudinal)
    for (Index i = 0; i < rows; ++i) G.row(i) += accel[i] * pitch_inertia_.transpose();
}

void VehicleStep::forces(const Eigen::Ref<const RowMatrix>& E, const Eigen::Ref<const RowMatrix>& yaw,
                         const Eigen::Ref<const RowMatrix>& S, const double* inv_speed, StepMode mode,
                         Eigen::Ref<RowMatrix> F, StepWorkspace& ws) const {
  const Index rows = E.rows();
  if (!mode.variable) {
    excitation_forces(F, E, mode.explicit_yaw ? terms_.F_e : F_e_eff_,
                      mode.explicit_yaw ? fe_block_diagonal_ : fe_eff_block_diagonal_, n_ws_);
    if (mode.explicit_yaw) F.noalias() += yaw * terms_.F_yaw.transpose();
    if (n_ > 0) F.noalias() += S * F_state_.transpose();
  } else {
    // forces = P0 + F_u u + (Fv0 + Fv1 / V) v + (Fe0 + Fe1 / V) e + F_yaw psi
    excitation_forces(F, E, Fe0_, fe0_block_diagonal_, n_ws_);
    if (mode.explicit_yaw) F.noalias() += yaw * terms_.F_yaw.transpose();
    if (n_ > 0) F.noalias() += S * F_state0_.transpose();
    const bool fe1v = mode.explicit_yaw ? fe1_ : fe1_eff_;
    if (fe1v || fv1_) {
      auto F1 = ws.forces_1.topRows(rows);
      if (fe1v)
        F1.noalias() = E * excitation_forces_1(mode.explicit_yaw).transpose();
      else
        F1.setZero();
      if (fv1_ && n_ > 0) F1.noalias() += S.middleCols(n_, n_) * Fv1_.transpose();
      for (Index i = 0; i < rows; ++i) F.row(i) += inv_speed[i] * F1.row(i);
    }
  }
  F.rowwise() += terms_.P0.transpose();
}

void VehicleStep::advance(const double* s_old, const double* g_old, const double* g_new, double* s_new,
                          StepWorkspace& ws) const {
  const Index n = n_;
  const double al = newmark_.alpha, be = newmark_.beta, ga = newmark_.gamma, dt = dt_;
  Eigen::Map<const Vector> so(s_old, 3 * n), gold(g_old, n), gnew(g_new, n);
  Eigen::Map<Vector> sn(s_new, 3 * n);
  Vector& a_new = ws.a_new;
  a_new.noalias() = P_ * so;
  a_new += (1.0 + al) * gnew - al * gold;
  sn.head(n) = so.head(n) + dt * so.segment(n, n) + (dt * dt * (0.5 - be)) * so.tail(n) + (be * dt * dt) * a_new;
  sn.segment(n, n) = so.segment(n, n) + (dt * (1.0 - ga)) * so.tail(n) + (ga * dt) * a_new;
  sn.tail(n) = a_new;
}

void VehicleStep::factor_creep(double inv_speed, StepWorkspace& ws) const {
  const double al = newmark_.alpha, ga = newmark_.gamma;
  const double sc = (1.0 + al) * ga * dt_ * inv_speed;
  ws.small.noalias() = sc * creep_D_ * creep_Q_;
  ws.small.diagonal().array() += 1.0;
  ws.small_lu.compute(ws.small);
}

// HHT-alpha with time-dependent damping C(t) = C0 + C1 / V(t):
//   M a1 + (1+al) (C1 v1 + K u1 - f1) - al (C0 v0 + K u0 - f0) = 0, solved for a1.
void VehicleStep::advance_variable(const double* s_old, const double* f_old, const double* f_new, double r_old,
                                   double r_new, double* s_new, StepWorkspace& ws) const {
  const Index n = n_;
  const double al = newmark_.alpha, be = newmark_.beta, ga = newmark_.gamma, dt = dt_;
  Eigen::Map<const Vector> so(s_old, 3 * n), fold(f_old, n), fnew(f_new, n);
  Eigen::Map<Vector> sn(s_new, 3 * n);
  const auto u = so.head(n), v = so.segment(n, n), acc = so.tail(n);
  Vector &w_vec = ws.w, &z_vec = ws.z, &rhs = ws.rhs, &tmp = ws.tmp, &a_new = ws.a_new;
  w_vec = v + (dt * (1.0 - ga)) * acc;
  z_vec = u + ((1.0 + al) * dt) * v + ((1.0 + al) * dt * dt * (0.5 - be)) * acc;
  rhs = (1.0 + al) * fnew - al * fold;
  rhs.noalias() -= terms_.K * z_vec;
  tmp.noalias() = C0_ * w_vec;
  rhs -= (1.0 + al) * tmp;
  if (creep_damping_) {
    tmp.noalias() = C1_ * w_vec;
    rhs -= ((1.0 + al) * r_new) * tmp;
  }
  if (al != 0.0) {
    tmp.noalias() = C0_ * v;
    rhs += al * tmp;
    if (creep_damping_) {
      tmp.noalias() = C1_ * v;
      rhs += (al * r_old) * tmp;
    }
  }
  a_new.noalias() = lu0_.solve(rhs);
  if (creep_damping_) {
    // (S0 + s P D P^T)^-1 rhs = y - W (I + s D Q)^-1 s D P^T y,  y = S0^-1 rhs (Woodbury)
    const double sc = (1.0 + al) * ga * dt * r_new;
    factor_creep(r_new, ws);
    const Index nk = static_cast<Index>(creep_dofs_.size());
    for (Index r = 0; r < nk; ++r) ws.small_x[r] = a_new[creep_dofs_[static_cast<std::size_t>(r)]];
    ws.small_rhs.noalias() = sc * creep_D_ * ws.small_x;
    ws.small_x.noalias() = ws.small_lu.solve(ws.small_rhs);
    a_new.noalias() -= creep_W_ * ws.small_x;
  }
  sn.head(n) = u + dt * v + (dt * dt * (0.5 - be)) * acc + (be * dt * dt) * a_new;
  sn.segment(n, n) = v + (dt * (1.0 - ga)) * acc + (ga * dt) * a_new;
  sn.tail(n) = a_new;
}

void VehicleStep::step_coupling(double inv_speed, Eigen::Ref<Matrix> out, StepWorkspace& ws) const {
  const double al = newmark_.alpha, be = newmark_.beta, ga = newmark_.gamma, dt = dt_;
  out = Fe0_;
  out += inv_speed * Fe1_eff_;
  if (n_ == 0) return;
  // S(V)^-1 X(V) = S0^-1 (X0 + X1 / V), creep-corrected as in advance_variable
  ws.gain = G0_;
  ws.gain += inv_speed * G1_;
  if (creep_damping_) {
    const double sc = (1.0 + al) * ga * dt * inv_speed;
    factor_creep(inv_speed, ws);
    const Index nk = static_cast<Index>(creep_dofs_.size());
    for (Index r = 0; r < nk; ++r) ws.coupling_k.row(r) = ws.gain.row(creep_dofs_[static_cast<std::size_t>(r)]);
    ws.coupling_rhs.noalias() = sc * creep_D_ * ws.coupling_k;
    ws.coupling_k.noalias() = ws.small_lu.solve(ws.coupling_rhs);
    ws.gain.noalias() -= creep_W_ * ws.coupling_k;
  }
  ws.force_gain = terms_.F_u;
  ws.force_gain *= (1.0 + al) * (be * dt * dt);
  ws.force_gain += ((1.0 + al) * (ga * dt)) * (Fv0_ + inv_speed * Fv1_);
  out.noalias() += ws.force_gain * ws.gain;
}

void check_wheel_loads(const std::string& who, const double* forces, Index n_wheelsets, Index step, double dt) {
  for (Index w = 0; w < n_wheelsets; ++w) {
    for (int side = 0; side < 2; ++side) {
      const double P = forces[force_channels * w + (side == 0 ? f_P_left : f_P_right)];
      if (P < 0.0) throw SolverError(lift_off_message(who, w, side, P, static_cast<double>(step) * dt, step));
    }
  }
}

std::string lift_off_message(const std::string& who, Index wheelset, int side, double load, double time, Index step) {
  return detail::concat(who, ": ", side == 0 ? "left" : "right", " wheel of wheelset ", wheelset + 1, " lifts off (P = ",
                        load, " N) at t = ", time, " s (step ", step,
                        "); the linear wheel-rail contact cannot represent contact loss");
}

}  // namespace trainbridge::vehicle
