#include "trainbridge/vehicle/vehicle_integrator.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <thread>
#include <vector>

#include "trainbridge/common/errors.hpp"

namespace trainbridge::vehicle {

namespace {
constexpr Index block_steps = 256;  // steps per blocked product (workspace ~ 256 x 3n doubles)

bool wheelset_block_diagonal(const Matrix& Fe, Index n_ws) {
  for (Index j = 0; j < Fe.cols(); ++j)
    for (Index i = 0; i < Fe.rows(); ++i)
      if (i / force_channels != j / excitation_channels && Fe(i, j) != 0.0) return false;
  return Fe.rows() == force_channels * n_ws && Fe.cols() == excitation_channels * n_ws;
}

// F = E Fe^T, by wheelset blocks when Fe is block diagonal.
template <class Out>
void excitation_forces(Out&& F, const Eigen::Ref<const RowMatrix>& E, const Matrix& Fe, bool block_diagonal,
                       Index n_ws) {
  if (!block_diagonal) {
    F.noalias() = E * Fe.transpose();
    return;
  }
  for (Index w = 0; w < n_ws; ++w)
    F.middleCols(force_channels * w, force_channels).noalias() =
        E.middleCols(excitation_channels * w, excitation_channels) *
        Fe.block(force_channels * w, excitation_channels * w, force_channels, excitation_channels).transpose();
}

std::string vehicle_label(const VehicleModel& model, const PassOptions& options) {
  return options.label.empty() ? "vehicle '" + model.name() + "'" : options.label;
}
}  // namespace

VehicleIntegrator::VehicleIntegrator(VehicleModel model, double speed, double dt, const NewmarkParameters& newmark)
    : model_(std::move(model)), dt_(dt), newmark_(newmark) {
  newmark_.validate();
  TB_CHECK_ARG(std::isfinite(dt) && dt > 0.0, "vehicle '", model_.name(), "': time step dt must be > 0, got ", dt);
  terms_ = model_.speed_terms(speed);
  const Index n = model_.n_dofs(), n_ws = model_.n_wheelsets();
  // Default rail yaw psi = (dy/dt) / V folded into the dy/dt columns.
  X_eff_ = terms_.X;
  F_e_eff_ = terms_.F_e;
  if (model_.has_wheelset_yaw()) {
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
    const SpeedTerms inf = model_.speed_independent_terms(), one = model_.speed_terms(1.0);
    const auto nonzero = [](const Matrix& A) { return A.size() > 0 && A.cwiseAbs().maxCoeff() > 0.0; };
    if (nonzero(one.K - inf.K) || nonzero(one.X_yaw - inf.X_yaw) || nonzero(one.F_u - inf.F_u) ||
        nonzero(one.F_yaw - inf.F_yaw))
      throw SolverError(detail::concat("vehicle '", model_.name(),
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
    if (model_.has_wheelset_yaw()) {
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
    const auto& bodies = model_.description().bodies;
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      const int i = model_.dof_index(static_cast<int>(b), comp_V);
      if (i >= 0) pitch_inertia_[i] = -bodies[b].mass * bodies[b].height;
    }
  }
  if (n == 0) return;
  const double a = newmark_.alpha, b = newmark_.beta, g = newmark_.gamma;
  const Matrix& M = model_.mass();
  const Matrix& C = terms_.C;
  const Matrix& K = terms_.K;
  const Matrix S = M + (1.0 + a) * g * dt * C + (1.0 + a) * b * dt * dt * K;
  Eigen::PartialPivLU<Matrix> lu(S);
  const double rcond = lu.rcond();
  if (!(rcond > 1e-14))
    throw SolverError(detail::concat("vehicle '", model_.name(),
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
  for (Index i = 0; i < n; ++i)
    if (C1_.row(i).cwiseAbs().maxCoeff() > 0.0 || C1_.col(i).cwiseAbs().maxCoeff() > 0.0) creep_dofs_.push_back(i);
  const Index k = static_cast<Index>(creep_dofs_.size());
  creep_D_.resize(k, k);
  Matrix P = Matrix::Zero(n, k);
  for (Index r = 0; r < k; ++r) {
    P(creep_dofs_[r], r) = 1.0;
    for (Index c = 0; c < k; ++c) creep_D_(r, c) = C1_(creep_dofs_[r], creep_dofs_[c]);
  }
  creep_W_ = lu0_.solve(P);
  creep_Q_ = P.transpose() * creep_W_;
  k_static_.compute(K);
  Eigen::JacobiSVD<Matrix> svd(K, Eigen::ComputeFullV);
  const Vector& sv = svd.singularValues();
  Index rank = 0;
  while (rank < n && sv[rank] > 1e-10 * std::max(sv[0], 1.0)) ++rank;
  if (rank < n) {
    null_ = svd.matrixV().rightCols(n - rank);
    null_damping_.compute(null_.transpose() * C * null_);
  }
}

VehicleResponse VehicleIntegrator::run(const Eigen::Ref<const RowMatrix>& excitation,
                                       const PassOptions& options) const {
  return run(excitation, RowMatrix(0, model_.n_wheelsets()), options);
}

VehicleResponse VehicleIntegrator::run(const Eigen::Ref<const RowMatrix>& E, const Eigen::Ref<const RowMatrix>& yaw,
                                       const PassOptions& options) const {
  RowMatrix none(0, 0);
  return run(E, yaw, options, none, none);
}

VehicleResponse VehicleIntegrator::run(const Eigen::Ref<const RowMatrix>& E, const Eigen::Ref<const RowMatrix>& yaw,
                                       const PassOptions& options, const Eigen::Ref<const RowMatrix>& deck,
                                       Eigen::Ref<RowMatrix> forces_out, const InterfaceSweep* sweep) const {
  const std::string who = vehicle_label(model_, options);
  const Index n = model_.n_dofs(), n_ws = model_.n_wheelsets();
  const Index ne = excitation_channels * n_ws, nf = force_channels * n_ws;
  TB_CHECK_ARG(E.rows() >= 1, who, ": the excitation needs at least one time step (n_steps+1 >= 1 rows)");
  TB_CHECK_SIZE(who + ": excitation columns (9 channels x n_wheelsets)", ne, E.cols());
  TB_CHECK_ARG(E.allFinite(), who, ": the excitation contains NaN or infinite values");
  const Index N1 = E.rows();
  const bool with_deck = deck.rows() > 0, external_forces = forces_out.rows() > 0;
  if (with_deck) {
    TB_CHECK_SIZE(who + ": deck motion rows (n_steps+1)", N1, deck.rows());
    TB_CHECK_SIZE(who + ": deck motion columns (9 channels x n_wheelsets)", ne, deck.cols());
  }
  if (external_forces) {
    TB_CHECK_SIZE(who + ": force output rows (n_steps+1)", N1, forces_out.rows());
    TB_CHECK_SIZE(who + ": force output columns (4 channels x n_wheelsets)", nf, forces_out.cols());
  }
  const bool sweep_deck = sweep && sweep->deck_change && with_deck;
  const bool sweep_before = sweep_deck && sweep->deck_before.rows() > 0;
  const bool sweep_forces = sweep && sweep->force_input.rows() > 0;
  if (sweep_before) {
    TB_CHECK_SIZE(who + ": previous deck motion rows", N1, sweep->deck_before.rows());
    TB_CHECK_SIZE(who + ": previous deck motion columns", ne, sweep->deck_before.cols());
  }
  if (sweep_forces) {
    TB_CHECK_SIZE(who + ": force input rows", N1, sweep->force_input.rows());
    TB_CHECK_SIZE(who + ": force input columns", nf, sweep->force_input.cols());
    TB_CHECK_SIZE(who + ": residual rows", N1, sweep->residual.rows());
    TB_CHECK_SIZE(who + ": residual columns", nf, sweep->residual.cols());
    TB_CHECK_SIZE(who + ": static forces", nf, sweep->static_forces.size());
  }
  // per-column accumulators of the sweeps (independent sums: vectorised, summed at the end)
  std::vector<double> change2(sweep_deck ? ne : 0, 0.0), norm2(change2), residual2(sweep_forces ? nf : 0, 0.0),
      dynamic2(residual2);
  // The rail excitation at t = 0 (irregularity + deck), for the initial state.
  Vector e0 = E.row(0).transpose();
  if (with_deck) e0 += deck.row(0).transpose();
  const bool explicit_yaw = yaw.rows() > 0;
  if (explicit_yaw) {
    TB_CHECK_ARG(model_.has_wheelset_yaw(), who, ": rail_yaw given, but the model has no wheelset yaw DOF");
    TB_CHECK_SIZE(who + ": rail_yaw rows (n_steps+1)", N1, yaw.rows());
    TB_CHECK_SIZE(who + ": rail_yaw columns (n_wheelsets)", n_ws, yaw.cols());
    TB_CHECK_ARG(yaw.allFinite(), who, ": rail_yaw contains NaN or infinite values");
  }
  // A speed that changes: the creep terms follow it (see PassOptions::speeds).
  const bool variable = options.speeds.size() > 0;
  const bool with_accel = variable && options.accelerations.size() > 0;
  const bool longitudinal = with_accel && options.longitudinal_inertia && pitch_inertia_.size() > 0 &&
                            pitch_inertia_.cwiseAbs().maxCoeff() > 0.0;
  TB_CHECK_ARG(variable || options.accelerations.size() == 0, who,
               ": accelerations given without speeds (a constant speed has no acceleration)");
  if (variable) {
    TB_CHECK_SIZE(who + ": speeds (n_steps+1)", N1, options.speeds.size());
    TB_CHECK_ARG(options.speeds.allFinite(), who, ": the speeds contain NaN or infinite values");
    const double v_min = options.speeds.minCoeff();
    TB_CHECK_ARG(v_min >= 0.0, who, ": the speeds must be >= 0, the smallest is ", v_min);
    TB_CHECK_ARG(v_min > 0.0 || !model_.has_creep(), who,
                 ": the speed reaches 0, but the model has wheel-rail creep (the creep damping is 2 f / V)");
    if (with_accel) {
      TB_CHECK_SIZE(who + ": accelerations (n_steps+1)", N1, options.accelerations.size());
      TB_CHECK_ARG(options.accelerations.allFinite(), who, ": the accelerations contain NaN or infinite values");
    }
  }
  const double v_init = variable ? options.speeds[0] : speed();
  const double r_init = v_init > 0.0 ? 1.0 / v_init : 0.0;
  // the speed terms at t = 0 (the integrator's own at constant speed: unchanged bits)
  Matrix C_init_store, X_init_store;
  if (variable) {
    C_init_store = C0_ + r_init * C1_;
    X_init_store = X0_ + r_init * X1_;
  }
  const Matrix& C_init = variable ? C_init_store : terms_.C;
  const Matrix& X_init = variable ? X_init_store : terms_.X;
  const bool want_floor = options.floor_points.rows() > 0;
  const Matrix floor_map = want_floor ? model_.floor_acceleration_map(options.floor_points) : Matrix();
  const Index n_fl = floor_map.rows();

  VehicleResponse out;
  if (!external_forces) out.forces.resize(N1, nf);
  if (options.keep_dofs) {
    out.u.resize(N1, n);
    out.v.resize(N1, n);
    out.a.resize(N1, n);
  }
  if (want_floor) out.floor_accel.resize(N1, n_fl);

  // Initial state.
  Vector u0 = Vector::Zero(n), v0 = Vector::Zero(n);
  Matrix X_var;
  if (variable) X_var = X0_ + r_init * (explicit_yaw ? X1_ : X1_eff_);
  const Matrix& X = variable ? X_var : explicit_yaw ? terms_.X : X_eff_;
  if (n > 0) {
    if (options.initial == InitialState::given) {
      TB_CHECK_SIZE(who + ": initial displacement u0", n, options.u0.size());
      TB_CHECK_SIZE(who + ": initial velocity v0", n, options.v0.size());
      TB_CHECK_ARG(options.u0.allFinite() && options.v0.allFinite(), who, ": initial state must be finite");
      u0 = options.u0;
      v0 = options.v0;
    } else if (options.initial == InitialState::static_equilibrium) {
      // K u0 = (displacement part of the forcing); v0 its rate, from the velocity channels.
      Vector f_u = Vector::Zero(n), f_v = Vector::Zero(n);
      for (Index w = 0; w < n_ws; ++w) {
        for (int c : {ch_z, ch_theta, ch_y}) {
          const Index col = excitation_channels * w + c;
          f_u += X_init.col(col) * e0(col);
          f_v += X_init.col(col) * e0(col + 1);
        }
        if (model_.has_wheelset_yaw()) {
          const double psi = explicit_yaw ? yaw(0, w) : e0(excitation_channels * w + ch_dy) / v_init;
          // Rate of an explicit rail yaw: one-sided difference (second order when 3 steps exist).
          const double dpsi = !explicit_yaw ? e0(excitation_channels * w + ch_ddy) / v_init
                              : N1 > 2      ? (-3.0 * yaw(0, w) + 4.0 * yaw(1, w) - yaw(2, w)) / (2.0 * dt_)
                              : N1 > 1      ? (yaw(1, w) - yaw(0, w)) / dt_
                                            : 0.0;
          f_u += terms_.X_yaw.col(w) * psi;
          f_v += terms_.X_yaw.col(w) * dpsi;
        }
      }
      if (longitudinal) f_u += options.accelerations[0] * pitch_inertia_;  // braking from t = 0: loaded
      u0 = k_static_.solve(f_u);
      v0 = k_static_.solve(f_v);
      if (null_.cols() > 0) {
        // On the null space of K only damping holds the motion: N^T C v0 = N^T (velocity forcing).
        Vector f_c = -C_init * v0;
        for (Index w = 0; w < n_ws; ++w)
          for (int c : {ch_dz, ch_dtheta, ch_dy})
            f_c += X_init.col(excitation_channels * w + c) * e0(excitation_channels * w + c);
        if (variable)
          v0 += null_ * Eigen::PartialPivLU<Matrix>(null_.transpose() * C_init * null_).solve(null_.transpose() * f_c);
        else
          v0 += null_ * null_damping_.solve(null_.transpose() * f_c);
      }
    }
  }

  // Blocked integration.
  const double al = newmark_.alpha, be = newmark_.beta, ga = newmark_.gamma, dt = dt_;
  const Matrix& G = explicit_yaw ? G_ : G_eff_;
  const Matrix& Fe = explicit_yaw ? terms_.F_e : F_e_eff_;
  RowMatrix S(block_steps, 3 * n), Gb(block_steps, n), Fb(block_steps, nf), Eb(with_deck ? block_steps : 0, ne);
  Vector prev_state(3 * n), prev_g(n), a_new(n);
  // variable speed: per-block 1/V, the 1/V parts of the forcing and forces, per-step work vectors
  // and the iteration matrix refactorised per step when creep damps a DOF (all allocated here)
  const Matrix& X1v = explicit_yaw ? X1_ : X1_eff_;
  const Matrix& Fe1v = explicit_yaw ? Fe1_ : Fe1_eff_;
  const bool fe1v = explicit_yaw ? fe1_ : fe1_eff_;
  const Index vb = variable ? block_steps : 0;
  RowMatrix G1b(x1_ ? vb : 0, n), F1b(fe1v || fv1_ ? vb : 0, nf);
  Vector rb(vb), w_vec(variable ? n : 0), z_vec(variable ? n : 0), rhs(variable ? n : 0), tmp(variable ? n : 0);
  double prev_r = r_init;
  const Index nk = variable && creep_damping_ ? static_cast<Index>(creep_dofs_.size()) : 0;
  Matrix small(nk, nk);
  Vector small_rhs(nk), small_x(nk);
  Eigen::PartialPivLU<Matrix> small_lu(nk);
  for (Index s0 = 0; s0 < N1; s0 += block_steps) {
    const Index rows = std::min(block_steps, N1 - s0);
    auto Sb = S.topRows(rows);
    auto Gblk = Gb.topRows(rows);
    if (with_deck) {
      // checked here, block by block while in cache (E itself was checked above)
      Eb.topRows(rows) = E.middleRows(s0, rows) + deck.middleRows(s0, rows);
      TB_CHECK_ARG(Eb.topRows(rows).allFinite(), who, ": the deck motion contains NaN or infinite values within t = ",
                   s0 * dt_, " .. ", (s0 + rows - 1) * dt_, " s");
    }
    const Eigen::Ref<const RowMatrix> Eblk = with_deck ? Eigen::Ref<const RowMatrix>(Eb.topRows(rows))
                                                       : Eigen::Ref<const RowMatrix>(E.middleRows(s0, rows));
    if (variable) {
      for (Index i = 0; i < rows; ++i) {
        const double v = options.speeds[s0 + i];
        rb[i] = v > 0.0 ? 1.0 / v : 0.0;  // speed 0 only without creep: no 1/V term to scale
      }
    }
    if (n > 0 && !variable) {
      Gblk.noalias() = Eblk * G.transpose();
      if (explicit_yaw) Gblk.noalias() += yaw.middleRows(s0, rows) * G_yaw_.transpose();
    } else if (n > 0) {
      // the forcing itself (not premultiplied by S^-1): f = X0 e + (1/V) X1 e + X_yaw psi - m h a
      Gblk.noalias() = Eblk * X0_.transpose();
      if (explicit_yaw) Gblk.noalias() += yaw.middleRows(s0, rows) * terms_.X_yaw.transpose();
      if (x1_) {
        G1b.topRows(rows).noalias() = Eblk * X1v.transpose();
        for (Index i = 0; i < rows; ++i) Gblk.row(i) += rb[i] * G1b.row(i);
      }
      if (longitudinal)
        for (Index i = 0; i < rows; ++i) Gblk.row(i) += options.accelerations[s0 + i] * pitch_inertia_.transpose();
    }
    auto advance = [&](const double* s_old, const double* g_old, const double* g_new, double* s_new) {
      Eigen::Map<const Vector> so(s_old, 3 * n), gold(g_old, n), gnew(g_new, n);
      Eigen::Map<Vector> sn(s_new, 3 * n);
      a_new.noalias() = P_ * so;
      a_new += (1.0 + al) * gnew - al * gold;
      sn.head(n) = so.head(n) + dt * so.segment(n, n) + (dt * dt * (0.5 - be)) * so.tail(n) + (be * dt * dt) * a_new;
      sn.segment(n, n) = so.segment(n, n) + (dt * (1.0 - ga)) * so.tail(n) + (ga * dt) * a_new;
      sn.tail(n) = a_new;
    };
    // HHT-alpha with time-dependent damping C(t) = C0 + C1 / V(t):
    //   M a1 + (1+al) (C1 v1 + K u1 - f1) - al (C0 v0 + K u0 - f0) = 0, solved for a1.
    auto advance_variable = [&](const double* s_old, const double* f_old, const double* f_new, double r_old,
                                double r_new, double* s_new) {
      Eigen::Map<const Vector> so(s_old, 3 * n), fold(f_old, n), fnew(f_new, n);
      Eigen::Map<Vector> sn(s_new, 3 * n);
      const auto u = so.head(n), v = so.segment(n, n), acc = so.tail(n);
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
        small.noalias() = sc * creep_D_ * creep_Q_;
        small.diagonal().array() += 1.0;
        small_lu.compute(small);
        for (Index r = 0; r < nk; ++r) small_x[r] = a_new[creep_dofs_[static_cast<std::size_t>(r)]];
        small_rhs.noalias() = sc * creep_D_ * small_x;
        small_x.noalias() = small_lu.solve(small_rhs);
        a_new.noalias() -= creep_W_ * small_x;
      }
      sn.head(n) = u + dt * v + (dt * dt * (0.5 - be)) * acc + (be * dt * dt) * a_new;
      sn.segment(n, n) = v + (dt * (1.0 - ga)) * acc + (ga * dt) * a_new;
      sn.tail(n) = a_new;
    };
    if (n > 0) {
      if (s0 == 0) {
        // a0 from the equation of motion at t = 0.
        const Vector f0 = X * e0 +
                          (explicit_yaw ? Vector(terms_.X_yaw * yaw.row(0).transpose()) : Vector::Zero(n));
        // (the pitch moments only when asked: the constant-speed path keeps its exact operations)
        const Vector f0_all = longitudinal ? Vector(f0 + options.accelerations[0] * pitch_inertia_) : f0;
        const Vector a0 = model_.solve_mass(f0_all - C_init * v0 - terms_.K * u0);
        Sb.row(0) << u0.transpose(), v0.transpose(), a0.transpose();
      } else if (variable) {
        advance_variable(prev_state.data(), prev_g.data(), &Gblk(0, 0), prev_r, rb[0], &Sb(0, 0));
      } else {
        advance(prev_state.data(), prev_g.data(), &Gblk(0, 0), &Sb(0, 0));
      }
      if (variable) {
        for (Index i = 1; i < rows; ++i)
          advance_variable(&Sb(i - 1, 0), &Gblk(i - 1, 0), &Gblk(i, 0), rb[i - 1], rb[i], &Sb(i, 0));
      } else {
        for (Index i = 1; i < rows; ++i) advance(&Sb(i - 1, 0), &Gblk(i - 1, 0), &Gblk(i, 0), &Sb(i, 0));
      }
      prev_state = Sb.row(rows - 1).transpose();
      prev_g = Gblk.row(rows - 1).transpose();
    }
    if (variable) prev_r = rb[rows - 1];
    auto Fblk = Fb.topRows(rows);
    if (!variable) {
      excitation_forces(Fblk, Eblk, Fe, explicit_yaw ? fe_block_diagonal_ : fe_eff_block_diagonal_, n_ws);
      if (explicit_yaw) Fblk.noalias() += yaw.middleRows(s0, rows) * terms_.F_yaw.transpose();
      if (n > 0) Fblk.noalias() += Sb * F_state_.transpose();
    } else {
      // forces = P0 + F_u u + (Fv0 + Fv1 / V) v + (Fe0 + Fe1 / V) e + F_yaw psi
      excitation_forces(Fblk, Eblk, Fe0_, fe0_block_diagonal_, n_ws);
      if (explicit_yaw) Fblk.noalias() += yaw.middleRows(s0, rows) * terms_.F_yaw.transpose();
      if (n > 0) Fblk.noalias() += Sb * F_state0_.transpose();
      if (fe1v || fv1_) {
        auto F1 = F1b.topRows(rows);
        if (fe1v)
          F1.noalias() = Eblk * Fe1v.transpose();
        else
          F1.setZero();
        if (fv1_ && n > 0) F1.noalias() += Sb.middleCols(n, n) * Fv1_.transpose();
        for (Index i = 0; i < rows; ++i) Fblk.row(i) += rb[i] * F1.row(i);
      }
    }
    Fblk.rowwise() += terms_.P0.transpose();
    if (external_forces)
      forces_out.middleRows(s0, rows) = Fblk;
    else
      out.forces.middleRows(s0, rows) = Fblk;
    if (sweep_forces) {
      // plain loops over contiguous rows: Eigen's per-row expressions of 16-36 values cost more
      // than the arithmetic
      const double* p0 = sweep->static_forces.data();
      StridedMap residual = sweep->residual;  // a view: writes go to the caller's array
      for (Index i = 0; i < rows; ++i) {
        const double* f = Fblk.data() + i * Fblk.outerStride();
        const double* x = sweep->force_input.data() + (s0 + i) * sweep->force_input.outerStride();
        double* r = residual.data() + (s0 + i) * residual.outerStride();
        for (Index j = 0; j < nf; ++j) {
          const double ri = f[j] - x[j], di = f[j] - p0[j];
          r[j] = ri;
          residual2[j] += ri * ri;
          dynamic2[j] += di * di;
        }
      }
    }
    if (sweep_deck) {
      for (Index i = 0; i < rows; ++i) {
        const double* d = deck.data() + (s0 + i) * deck.outerStride();
        const double* b =
            sweep_before ? sweep->deck_before.data() + (s0 + i) * sweep->deck_before.outerStride() : nullptr;
        for (Index j = 0; j < ne; ++j) {
          const double c = b ? d[j] - b[j] : d[j];
          norm2[j] += d[j] * d[j];
          change2[j] += c * c;
        }
      }
    }
    if (options.keep_dofs && n > 0) {
      out.u.middleRows(s0, rows) = Sb.leftCols(n);
      out.v.middleRows(s0, rows) = Sb.middleCols(n, n);
      out.a.middleRows(s0, rows) = Sb.rightCols(n);
    }
    if (want_floor) out.floor_accel.middleRows(s0, rows).noalias() = Sb.rightCols(n) * floor_map.transpose();

    if (!Fblk.allFinite())
      throw SolverError(detail::concat(who, ": non-finite wheel-rail force within t = ", s0 * dt, " .. ",
                                       (s0 + rows - 1) * dt, " s"));
    if (options.check_wheel_loads) {
      for (Index i = 0; i < rows; ++i) {
        for (Index w = 0; w < n_ws; ++w) {
          for (int side = 0; side < 2; ++side) {
            const double P = Fblk(i, force_channels * w + side);
            if (P < 0.0) {
              const Index step = s0 + i;
              throw SolverError(detail::concat(
                  who, ": ", side == 0 ? "left" : "right", " wheel of wheelset ", w + 1, " lifts off (P = ", P,
                  " N) at t = ", step * dt, " s (step ", step,
                  "); the linear wheel-rail contact cannot represent contact loss"));
            }
          }
        }
      }
    }
  }
  for (Index j = 0; j < static_cast<Index>(change2.size()); ++j) {
    out.sums.deck_change2[j % excitation_channels] += change2[static_cast<std::size_t>(j)];
    out.sums.deck_norm2[j % excitation_channels] += norm2[static_cast<std::size_t>(j)];
  }
  for (std::size_t j = 0; j < residual2.size(); ++j) {
    out.sums.residual2 += residual2[j];
    out.sums.dynamic2 += dynamic2[j];
  }
  return out;
}

std::vector<VehicleResponse> run_train(const std::vector<TrainJob>& jobs, int n_threads) {
  TB_CHECK_ARG(n_threads >= 0, "run_train: n_threads must be >= 0, got ", n_threads);
  for (std::size_t k = 0; k < jobs.size(); ++k)
    TB_CHECK_ARG(jobs[k].integrator != nullptr, "run_train: job ", k, " has no integrator");
  const std::size_t n_jobs = jobs.size();
  std::vector<VehicleResponse> results(n_jobs);
  std::vector<std::exception_ptr> errors(n_jobs);
  auto run_one = [&](std::size_t k) {
    try {
      const TrainJob& job = jobs[k];
      StridedMap forces = job.forces;  // a view: writing through a copy writes the caller's array
      results[k] = job.integrator->run(job.excitation, job.rail_yaw, job.options, job.deck, forces,
                                       job.with_sweep ? &job.sweep : nullptr);
    } catch (...) {
      errors[k] = std::current_exception();
    }
  };
  std::size_t threads = n_threads == 0 ? std::max(1u, std::thread::hardware_concurrency())
                                       : static_cast<std::size_t>(n_threads);
  threads = std::min(threads, n_jobs);
  if (threads <= 1) {
    for (std::size_t k = 0; k < n_jobs; ++k) run_one(k);
  } else {
    std::atomic<std::size_t> next{0};
    auto worker = [&]() {
      for (std::size_t k = next++; k < n_jobs; k = next++) run_one(k);
    };
    std::vector<std::thread> pool;
    pool.reserve(threads - 1);
    for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (auto& th : pool) th.join();
  }
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
  return results;
}

}  // namespace trainbridge::vehicle
