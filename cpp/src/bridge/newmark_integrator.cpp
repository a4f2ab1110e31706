#include "trainbridge/bridge/newmark_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "trainbridge/bridge/contact_field.hpp"
#include "trainbridge/common/channels.hpp"
#include "trainbridge/common/errors.hpp"

namespace trainbridge::bridge {

namespace {

// P A P^T for perm[k] = original index of row k (iperm its inverse).
SparseMatrix permuted(const SparseMatrix& a, const std::vector<int>& iperm) {
  std::vector<Triplet> t;
  t.reserve(static_cast<std::size_t>(a.nonZeros()));
  for (int c = 0; c < a.outerSize(); ++c)
    for (SparseMatrix::InnerIterator it(a, c); it; ++it)
      t.emplace_back(iperm[static_cast<std::size_t>(it.row())], iperm[static_cast<std::size_t>(it.col())], it.value());
  SparseMatrix out(a.rows(), a.cols());
  out.setFromTriplets(t.begin(), t.end());
  out.makeCompressed();
  return out;
}

}  // namespace

BridgeIntegrator::BridgeIntegrator(std::shared_ptr<const BridgeModel> model, double dt,
                                   NewmarkParameters parameters, const std::string& solver)
    : model_(std::move(model)), dt_(dt), parameters_(parameters), solver_(make_solver(solver)) {
  TB_CHECK_ARG(model_ != nullptr, "bridge integrator: no model");
  TB_CHECK_ARG(std::isfinite(dt) && dt > 0.0, "time step dt must be > 0, got ", dt);
  parameters_.validate();
  const double alpha = parameters_.alpha, beta = parameters_.beta, gamma = parameters_.gamma;
  const RayleighDamping& r = model_->rayleigh();
  const double c_scale = (1.0 + alpha) * gamma * dt;
  const double k_scale = (1.0 + alpha) * beta * dt * dt;
  {
    const double s_m = 1.0 + c_scale * r.mass_coefficient;
    const double s_k = k_scale + c_scale * r.stiffness_coefficient;
    shift_ = r.mass_coefficient * s_k / s_m;  // applied to x_v inside the K product
    back_ = r.mass_coefficient / s_m;         // subtracted from the solve
  }
  // S = M + c_scale (a_m M + a_k K + C_d) + k_scale K on the shared K/M pattern.
  S_ = (1.0 + c_scale * r.mass_coefficient) * model_->mass() +
       (k_scale + c_scale * r.stiffness_coefficient) * model_->stiffness();
  if (model_->discrete_damping().nonZeros() > 0) S_ += c_scale * model_->discrete_damping();
  S_.makeCompressed();
  const Index n = model_->n_free();

  // The fill-reducing ordering (CHOLMOD's); a solver that orders for itself gets the identity.
  auto* cholmod = dynamic_cast<CholmodSolver*>(solver_.get());
  if (cholmod) {
    CholmodSolver ordering;
    perm_ = ordering.fill_reducing_permutation(S_);
    cholmod->use_natural_ordering();
  } else {
    perm_.resize(static_cast<std::size_t>(n));
    for (Index k = 0; k < n; ++k) perm_[static_cast<std::size_t>(k)] = static_cast<int>(k);
  }
  iperm_.assign(static_cast<std::size_t>(n), 0);
  for (Index k = 0; k < n; ++k) iperm_[static_cast<std::size_t>(perm_[static_cast<std::size_t>(k)])] = static_cast<int>(k);
  const SparseMatrix S_p = permuted(S_, iperm_);
  const SparseMatrix K_upper_all = permuted(model_->stiffness(), iperm_).triangularView<Eigen::Upper>();
  K_upper_ = K_upper_all;
  // K carries M's pattern too (shared for the modal and coupled paths); its explicit zeros and the
  // round-off of rotated element matrices cost sweep traffic for nothing. The diagonal is kept.
  {
    const double tiny = 1e-14 * K_upper_.coeffs().cwiseAbs().maxCoeff();
    K_upper_.prune([tiny](Index i, Index j, double v) { return i == j || std::abs(v) > tiny; });
  }
  K_upper_.makeCompressed();
  {
    // What the sweep leaves out: the small entries it pruned and the assembly's rounding remainder
    // (BridgeModel::stiffness_remainder()). At fine meshes the low modes live in the last bits of
    // K's entries (cond K ~ (L/h)^4): without the remainder the peak of a moving force on a 32 m
    // span of 4 000 elements is 0.2 % high, with it within 0.003 % (bench/README.md). A few
    // entries, applied by a short loop after the sweep.
    SparseMatrix correction =
        SparseMatrix(K_upper_all - K_upper_) +
        SparseMatrix(permuted(model_->stiffness_remainder(), iperm_).triangularView<Eigen::Upper>());
    correction.prune([](Index, Index, double v) { return v != 0.0; });
    for (int c = 0; c < correction.outerSize(); ++c)
      for (SparseMatrix::InnerIterator it(correction, c); it; ++it)
        if (it.row() == c) {  // the remainders sit mostly on the diagonal: a loop of their own, no branch
          correction_diagonal_dof_.push_back(c);
          correction_diagonal_.push_back(it.value());
        } else {
          correction_row_.push_back(static_cast<int>(it.row()));
          correction_col_.push_back(c);
          correction_value_.push_back(it.value());
        }
  }
  for (Index j = 0; j < K_upper_.outerSize(); ++j)  // the sweep relies on a stored diagonal, last in column
    TB_CHECK_ARG(K_upper_.outerIndexPtr()[j + 1] > K_upper_.outerIndexPtr()[j] &&
                     K_upper_.innerIndexPtr()[K_upper_.outerIndexPtr()[j + 1] - 1] == j,
                 "bridge integrator: ", model_->describe_free_dof(perm_[static_cast<std::size_t>(j)]),
                 " has no stiffness (diagonal entry missing)");
  if (model_->discrete_damping().nonZeros() > 0) C_discrete_ = permuted(model_->discrete_damping(), iperm_);
  try {
    solver_->analyze(S_p);
    solver_->factorize(S_p);
  } catch (const SolverError& e) {
    const Index col = solver_->failed_column();
    throw SolverError(detail::concat("bridge Newmark matrix S = M + gamma dt C + beta dt^2 K is not positive definite",
                                     col >= 0 ? " at " + model_->describe_free_dof(perm_[static_cast<std::size_t>(col)])
                                              : std::string(),
                                     ": a DOF without mass and stiffness? (", e.what(), ")"));
  }
  step_solver_ = solver_.get();
  {
    // Every damping term E in S but outside s_m M + s_k K (dashpots, modal damping) enters the
    // right-hand side as -E x_v / s_m: the a_m M x_v folded into the solve (see sweep()) is
    // (a_m/s_m)(S - s_k K - c_scale E) x_v, whose last part this restores.
    const double s_m = 1.0 + c_scale * r.mass_coefficient;
    extra_damping_scale_ = 1.0 / s_m;
    if (model_->has_modal_damping()) {
      // S_p = S_0 + U U^T with U = P (M Phi) diag(sqrt(c_scale c)), c_i = 2 zeta_i omega_i.
      const Matrix& basis = model_->modal_damping_basis();
      const Vector& c = model_->modal_damping_coefficients();
      const Index r_modes = basis.cols();
      Matrix U(n, r_modes);
      for (Index k = 0; k < n; ++k) U.row(k) = basis.row(perm_[static_cast<std::size_t>(k)]);
      const Vector root = (c_scale * c).cwiseSqrt();
      U = U * root.asDiagonal();
      modal_reaction_scale_ = (c / c_scale).cwiseSqrt();
      modal_rhs_scale_ = 1.0 / (s_m * c_scale);
      modal_work_.setZero(r_modes);
      low_rank_ = std::make_unique<LowRankUpdatedSolver>(*solver_, std::move(U));
      step_solver_ = low_rank_.get();
    }
  }
  external_solver_ = std::make_unique<PermutedSolver>(*step_solver_, perm_);
  for (Vector* w : {&x_stiff_, &damping_product_, &xv_, &load_work_}) w->setZero(n);
  reset();
}

void BridgeIntegrator::reset() {
  pending_ = false;
  external_stale_ = true;
  const Index n = model_->n_free();
  u_.setZero(n);
  v_.setZero(n);
  a_.setZero(n);
  t_ = 0.0;
  step_count_ = 0;
}

const BridgeState& BridgeIntegrator::state() const {
  finalize();
  if (external_stale_) {
    const Index n = model_->n_free();
    external_.u.resize(n);
    external_.v.resize(n);
    external_.a.resize(n);
    for (Index k = 0; k < n; ++k) {
      const int d = perm_[static_cast<std::size_t>(k)];
      external_.u[d] = u_[k];
      external_.v[d] = v_[k];
      external_.a[d] = a_[k];
    }
    external_stale_ = false;
  }
  external_.t = t_;
  external_.step = step_count_;
  return external_;
}

void BridgeIntegrator::set_state(const Vector& u, const Vector& v, const Vector& a) {
  const Index n = model_->n_free();
  TB_CHECK_SIZE("state u length", n, u.size());
  TB_CHECK_SIZE("state v length", n, v.size());
  TB_CHECK_SIZE("state a length", n, a.size());
  TB_CHECK_ARG(u.allFinite() && v.allFinite() && a.allFinite(), "state must be finite");
  pending_ = false;
  external_stale_ = true;
  for (Index k = 0; k < n; ++k) {
    const int d = perm_[static_cast<std::size_t>(k)];
    u_[k] = u[d];
    v_[k] = v[d];
    a_[k] = a[d];
  }
}

void BridgeIntegrator::initialize(const Vector& f0) {
  TB_CHECK_SIZE("initial load length", model_->n_free(), f0.size());
  reset();
  if (f0.cwiseAbs().maxCoeff() == 0.0) return;
  if (!mass_solver_) {  // factorised once, on the first pass that starts under load
    auto solver = std::make_unique<CholmodSolver>();
    try {
      solver->factorize(model_->mass());
    } catch (const SolverError&) {
      throw SolverError(
          "initial acceleration undefined: the mass matrix is singular; start the run with no load on the bridge");
    }
    mass_solver_ = std::move(solver);
  }
  Vector a0;
  mass_solver_->solve(f0, a0);
  for (Index k = 0; k < a_.size(); ++k) a_[k] = a0[perm_[static_cast<std::size_t>(k)]];
}

void BridgeIntegrator::finalize() const {
  if (!pending_) return;
  const Index n = model_->n_free();
  const double b2 = parameters_.beta * dt_ * dt_, g1 = parameters_.gamma * dt_;
  const double* xv = parameters_.alpha != 0.0 ? xv_.data() : v_.data();
  double* u = u_.data();
  double* v = v_.data();
  double* a = a_.data();
  for (Index i = 0; i < n; ++i) {
    const double ai = a[i] - back_ * xv[i];
    a[i] = ai;
    u[i] += b2 * ai;
    v[i] += g1 * ai;
  }
  pending_ = false;
}

void BridgeIntegrator::corrected(Index dof, double& u, double& v, double& a) const {
  if (!pending_) {
    u = u_[dof], v = v_[dof], a = a_[dof];
    return;
  }
  const double xv = parameters_.alpha != 0.0 ? xv_[dof] : v_[dof];
  a = a_[dof] - back_ * xv;
  u = u_[dof] + parameters_.beta * dt_ * dt_ * a;
  v = v_[dof] + parameters_.gamma * dt_ * a;
}

template <bool hht, bool pending>
void BridgeIntegrator::predict_and_residual() {
  // One sweep over the upper triangle of K (half the index and value traffic of the full matrix).
  // Column j first completes the previous step's corrector for DOF j (when pending), then forms
  // its predictors (u, v overwritten in place by u~, v~, and the K-product argument x_k), then
  // gives row j's upper part by symmetry and scatters its strictly upper entries to the rows
  // above, whose x_k and right-hand side already exist. The right-hand side -K x_k is written into
  // a_ itself: entry j of a_ is read (for the predictor) before the column writes it, and the
  // scattered entries i < j were read at their own columns. The loads are added by the caller.
  const Index n = model_->n_free();
  const double alpha = parameters_.alpha, beta = parameters_.beta, gamma = parameters_.gamma, dt = dt_;
  const double ak = model_->rayleigh().stiffness_coefficient;
  const double c1 = dt * dt * (0.5 - beta), c2 = dt * (1.0 - gamma);
  const double b2 = beta * dt * dt, g1 = gamma * dt, back = back_;
  const double k_v = ak - shift_;  // coefficient of x_v in x_k
  const int* outer = K_upper_.outerIndexPtr();
  const int* inner = K_upper_.innerIndexPtr();
  const double* kv = K_upper_.valuePtr();
  double* u = u_.data();
  double* v = v_.data();
  double* a = a_.data();
  double* xk = x_stiff_.data();
  double* xv = xv_.data();
  for (Index j = 0; j < n; ++j) {
    double uj = u[j], vj = v[j], aj = a[j];
    if constexpr (pending) {
      aj -= back * (hht ? xv[j] : vj);
      uj += b2 * aj;
      vj += g1 * aj;
    }
    const double up = uj + dt * vj + c1 * aj;
    const double vp = vj + c2 * aj;
    double xj;
    if constexpr (hht) {
      const double xvj = (1.0 + alpha) * vp - alpha * vj;
      xv[j] = xvj;
      xj = k_v * xvj + (1.0 + alpha) * up - alpha * uj;
    } else {
      xj = k_v * vp + up;
    }
    xk[j] = xj;
    u[j] = up;
    v[j] = vp;
    const int p_end = outer[j + 1] - 1;  // the diagonal is the last entry of an upper column
    double sum = kv[p_end] * xj;
    for (int p = outer[j]; p < p_end; ++p) {
      const int i = inner[p];
      sum += kv[p] * xk[i];
      a[i] -= kv[p] * xj;
    }
    a[j] = -sum;
  }
}

void BridgeIntegrator::apply_stiffness_correction() {
  // a -= K_c x_k for the symmetric correction K_c held as its upper triangle (row <= column).
  double* a = a_.data();
  const double* xk = x_stiff_.data();
  const std::size_t n_diagonal = correction_diagonal_.size(), n_off = correction_value_.size();
  for (std::size_t p = 0; p < n_diagonal; ++p) {
    const int i = correction_diagonal_dof_[p];
    a[i] -= correction_diagonal_[p] * xk[i];
  }
  for (std::size_t p = 0; p < n_off; ++p) {
    const int i = correction_row_[p], j = correction_col_[p];
    const double value = correction_value_[p];
    a[i] -= value * xk[j];
    a[j] -= value * xk[i];
  }
}

void BridgeIntegrator::sweep() {
  // With Rayleigh damping the right-hand side is F - a_m M x_v - K x_k (HHT-weighted predictors
  // x_v, x_k). Since S = s_m M + s_k K, a_m M x_v = (a_m/s_m)(S x_v - s_k K x_v), and S^{-1} S x_v
  // is x_v exactly, so a_{n+1} = S^{-1}(F - K (x_k - (a_m s_k/s_m) x_v)) - (a_m/s_m) x_v:
  // one sweep over K alone instead of over K and M, with no cancellation introduced. The
  // corrector (the last term and u += b2 a, v += g1 a) is left pending and done in the next sweep.
  const bool hht = parameters_.alpha != 0.0;
  if (hht) {
    if (pending_) predict_and_residual<true, true>();
    else predict_and_residual<true, false>();
  } else {
    if (pending_) predict_and_residual<false, true>();
    else predict_and_residual<false, false>();
  }
  if (stiffness_correction_) apply_stiffness_correction();
  external_stale_ = true;
}

void BridgeIntegrator::solve_step() {
  const Vector& xv = parameters_.alpha != 0.0 ? xv_ : v_;
  if (C_discrete_.nonZeros() > 0) {
    damping_product_.noalias() = C_discrete_ * xv;
    a_.noalias() -= extra_damping_scale_ * damping_product_;
  }
  if (low_rank_) {  // - C_modal x_v / s_m = - U (U^T x_v) / (c_scale s_m)
    low_rank_->project(xv, modal_work_);
    low_rank_->add_basis(-modal_rhs_scale_, modal_work_, a_);
  }
  step_solver_->solve_in_place(a_);
  pending_ = true;
  t_ += dt_;
  ++step_count_;
}

void BridgeIntegrator::step(const Vector& f_current, const Vector& f_next) {
  TB_CHECK_SIZE("load_current length", model_->n_free(), f_current.size());
  TB_CHECK_SIZE("load_next length", model_->n_free(), f_next.size());
  sweep();
  const double alpha = parameters_.alpha;
  const Index n = model_->n_free();
  for (Index k = 0; k < n; ++k) {
    const int d = perm_[static_cast<std::size_t>(k)];
    a_[k] += alpha == 0.0 ? f_next[d] : (1.0 + alpha) * f_next[d] - alpha * f_current[d];
  }
  solve_step();
}

void BridgeIntegrator::validate_loads(const ContactLoads& loads) const {
  TB_CHECK_ARG(loads.n_samples >= 1, "bridge pass: need at least one time sample, got ", loads.n_samples);
  TB_CHECK_ARG(loads.n_contacts >= 0, "bridge pass: negative number of contacts");
  if (loads.n_contacts == 0) return;
  TB_CHECK_ARG(loads.track_line && loads.position && loads.speed && loads.forces,
               "bridge pass: track_line, position, speed and forces are required");
  const Index nc = loads.n_contacts;
  for (Index n = 0; n < loads.n_samples; ++n)
    for (Index c = 0; c < nc; ++c) {
      const Index k = n * nc + c;
      const bool ok = std::isfinite(loads.position[k]) && std::isfinite(loads.speed[k]) &&
                      (!loads.acceleration || std::isfinite(loads.acceleration[k])) &&
                      std::isfinite(loads.forces[force_channels * k]) && std::isfinite(loads.forces[force_channels * k + 1]) &&
                      std::isfinite(loads.forces[force_channels * k + 2]) && std::isfinite(loads.forces[force_channels * k + 3]) &&
                      (!loads.longitudinal || std::isfinite(loads.longitudinal[k]));
      TB_CHECK_ARG(ok, "bridge pass: non-finite position, speed or force of contact ", c, " at step ", n,
                   " (t = ", n * dt_, " s)");
    }
}

void BridgeIntegrator::run_pass(const ContactLoads& loads, PassOutputs& out) {
  validate_loads(loads);
  const BridgeModel& model = *model_;
  const Index n = model.n_free();
  const Index ns = loads.n_samples, nc = loads.n_contacts;
  const double alpha = parameters_.alpha;

  // Reaction rows: one per (reaction node, component), combining fixed-DOF coupling rows
  // (+K u + C v + M a - load on the fixed DOF) and ground springs (-(k u + c v)).
  const Index n_reac = static_cast<Index>(out.reaction_nodes.size());
  std::vector<int> reaction_row_of_full(static_cast<std::size_t>(dofs_per_node * model.n_nodes()), -1);
  Eigen::SparseMatrix<double, Eigen::RowMajor, int> rk, rc, rm;
  Matrix reaction_modal;  // rows x r, with modal damping only
  if (out.reactions && n_reac > 0) {
    std::vector<Triplet> tk, tc, tm;
    std::vector<int> fixed_row_of_full(reaction_row_of_full.size(), -1);
    const auto& fixed = model.fixed_dofs();
    for (std::size_t r = 0; r < fixed.size(); ++r) fixed_row_of_full[static_cast<std::size_t>(fixed[r])] = static_cast<int>(r);
    const SparseMatrix Crf = model.rayleigh().mass_coefficient * model.reaction_mass() +
                             model.rayleigh().stiffness_coefficient * model.reaction_stiffness() +
                             model.reaction_damping();
    const auto add_rows = [this](const SparseMatrix& src, int src_row, int dst_row, std::vector<Triplet>& dst) {
      // src is column-major: scan for the row (reaction blocks are small: n_fixed rows); the
      // columns go to the internal (factor) ordering of the state.
      for (int col = 0; col < src.outerSize(); ++col)
        for (SparseMatrix::InnerIterator it(src, col); it; ++it)
          if (it.row() == src_row) dst.emplace_back(dst_row, iperm_[static_cast<std::size_t>(col)], it.value());
    };
    for (Index r = 0; r < n_reac; ++r) {
      const int node = out.reaction_nodes[static_cast<std::size_t>(r)];
      TB_CHECK_ARG(node >= 0 && node < model.n_nodes(), "reaction node index must be in [0, ", model.n_nodes(),
                   "), got ", node);
      for (int c = 0; c < dofs_per_node; ++c) {
        const int full = dofs_per_node * node + c;
        const int row = static_cast<int>(dofs_per_node * r + c);
        reaction_row_of_full[static_cast<std::size_t>(full)] = row;
        const int fr = fixed_row_of_full[static_cast<std::size_t>(full)];
        if (fr >= 0) {
          add_rows(model.reaction_stiffness(), fr, row, tk);
          add_rows(Crf, fr, row, tc);
          add_rows(model.reaction_mass(), fr, row, tm);
        }
        for (const SpringSpec& sp : model.ground_springs())
          if (sp.node_i == node) {
            const int d = model.free_dof(node, c);
            if (d >= 0) {
              const int di = iperm_[static_cast<std::size_t>(d)];
              if (sp.stiffness[c] != 0.0) tk.emplace_back(row, di, -sp.stiffness[c]);
              if (sp.damping[c] != 0.0) tc.emplace_back(row, di, -sp.damping[c]);
            }
          }
      }
    }
    const Index rows = dofs_per_node * n_reac;
    if (low_rank_) {  // C_modal rows of the fixed DOFs: (M_rf Phi) diag(c) (M Phi)^T v = R_s (U^T v)
      const Matrix& reaction_basis = model.modal_damping_reaction_basis();
      reaction_modal.setZero(rows, low_rank_->rank());
      for (Index r = 0; r < n_reac; ++r)
        for (int c = 0; c < dofs_per_node; ++c) {
          const int fr = fixed_row_of_full[static_cast<std::size_t>(dofs_per_node * out.reaction_nodes[static_cast<std::size_t>(r)] + c)];
          if (fr >= 0)
            reaction_modal.row(dofs_per_node * r + c) =
                reaction_basis.row(fr).cwiseProduct(modal_reaction_scale_.transpose());
        }
    }
    rk.resize(rows, n);
    rc.resize(rows, n);
    rm.resize(rows, n);
    rk.setFromTriplets(tk.begin(), tk.end());
    rc.setFromTriplets(tc.begin(), tc.end());
    rm.setFromTriplets(tm.begin(), tm.end());
  }
  const NodeRecorder recorder(model, out.record_nodes);
  ContactField field(model, nc, loads.track_line, "bridge pass: ");

  // Buffers, allocated once. The loads live in the factor's ordering (iperm_), as the state.
  ContactLoadVector f_current(n, static_cast<std::size_t>(element_dofs * nc));
  ContactLoadVector f_next(n, static_cast<std::size_t>(element_dofs * nc));
  Vector fixed_load = Vector::Zero(dofs_per_node * std::max<Index>(n_reac, 1));
  Vector reaction_values = Vector::Zero(dofs_per_node * std::max<Index>(n_reac, 1));

  const auto assemble_loads = [&](Index sample, ContactLoadVector& f) {
    f.clear();
    fixed_load.setZero();
    const Index k = sample * nc;
    field.locate(loads.position + k);
    field.distribute(loads.forces + force_channels * k, loads.longitudinal ? loads.longitudinal + k : nullptr,
                     [&](int free, int full, double value) {
                       if (free >= 0) {
                         f.add(iperm_[static_cast<std::size_t>(free)], value);
                       } else if (out.reactions) {
                         const int row = reaction_row_of_full[static_cast<std::size_t>(full)];
                         if (row >= 0) fixed_load[row] += value;
                       }
                     });
    f.sort_touched();
  };
  // the corrected state of a free DOF (model numbering)
  const auto state_of_dof = [this](int free, double& u, double& v, double& a) {
    corrected(iperm_[static_cast<std::size_t>(free)], u, v, a);
  };

  const auto write_outputs = [&](Index sample) {
    if (out.reactions && n_reac > 0) finalize();  // the sparse reaction rows read many DOFs
    if (out.contact_motion) {
      const Index k = sample * nc;
      field.deck_motion(loads.speed + k, loads.acceleration ? loads.acceleration + k : nullptr,
                        [&](int free, int, double& u, double& v, double& a) { state_of_dof(free, u, v, a); },
                        out.contact_motion + deck_channels * k);
    }
    recorder.write(sample, state_of_dof, out.node_displacement, out.node_velocity, out.node_acceleration);
    if (out.reactions && n_reac > 0) {
      reaction_values.noalias() = rk * u_;
      reaction_values.noalias() += rc * v_;
      reaction_values.noalias() += rm * a_;
      if (reaction_modal.size() > 0) {
        low_rank_->project(v_, modal_work_);
        reaction_values.noalias() += reaction_modal * modal_work_;
      }
      reaction_values -= fixed_load;
      std::memcpy(out.reactions + sample * dofs_per_node * n_reac, reaction_values.data(),
                  sizeof(double) * static_cast<std::size_t>(dofs_per_node * n_reac));
    }
  };

  assemble_loads(0, f_current);
  {
    Vector f0(n);  // initialize() takes the model numbering
    for (Index k = 0; k < n; ++k) f0[perm_[static_cast<std::size_t>(k)]] = f_current.values()[k];
    initialize(f0);
  }
  write_outputs(0);
  for (Index sample = 1; sample < ns; ++sample) {
    assemble_loads(sample, f_next);
    sweep();
    // the loads enter only where they act: (1+alpha) f_{n+1} - alpha f_n
    for (int d : f_next.touched()) a_[d] += (1.0 + alpha) * f_next.values()[d];
    if (alpha != 0.0)
      for (int d : f_current.touched()) a_[d] -= alpha * f_current.values()[d];
    solve_step();
    if ((sample & 63) == 0 || sample == ns - 1) {
      if (!std::isfinite(u_.squaredNorm()))
        throw SolverError(detail::concat("bridge pass: the response became non-finite at step ", sample, " (t = ",
                                         sample * dt_, " s)"), sample, sample * dt_);
    }
    write_outputs(sample);
    f_current.swap(f_next);
  }
  finalize();
}

}  // namespace trainbridge::bridge
