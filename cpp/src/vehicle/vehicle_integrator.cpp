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

std::string vehicle_label(const VehicleModel& model, const PassOptions& options) {
  return options.label.empty() ? "vehicle '" + model.name() + "'" : options.label;
}
}  // namespace

VehicleIntegrator::VehicleIntegrator(VehicleModel model, double speed, double dt, const NewmarkParameters& newmark)
    : model_(std::move(model)), step_(model_, speed, dt, newmark) {
  const Index n = model_.n_dofs();
  if (n == 0) return;
  const Matrix& K = step_.terms().K;
  k_static_.compute(K);
  Eigen::JacobiSVD<Matrix> svd(K, Eigen::ComputeFullV);
  const Vector& sv = svd.singularValues();
  Index rank = 0;
  while (rank < n && sv[rank] > 1e-10 * std::max(sv[0], 1.0)) ++rank;
  if (rank < n) {
    null_ = svd.matrixV().rightCols(n - rank);
    null_damping_.compute(null_.transpose() * step_.terms().C * null_);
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
                                       Eigen::Ref<RowMatrix> forces_out) const {
  const VehicleStep& st = step_;
  const SpeedTerms& tm = st.terms();
  const double dt = st.dt();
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
  const bool longitudinal = with_accel && options.longitudinal_inertia && st.pitch_inertia().size() > 0 &&
                            st.pitch_inertia().cwiseAbs().maxCoeff() > 0.0;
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
    C_init_store = st.damping_0() + r_init * st.damping_1();
    X_init_store = st.forcing_0() + r_init * st.forcing_1(true);
  }
  const Matrix& C_init = variable ? C_init_store : tm.C;
  const Matrix& X_init = variable ? X_init_store : tm.X;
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
  if (variable) X_var = st.forcing_0() + r_init * (explicit_yaw ? st.forcing_1(true) : st.forcing_1(false));
  const Matrix& X = variable ? X_var : explicit_yaw ? tm.X : st.forcing_eff();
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
                              : N1 > 2      ? (-3.0 * yaw(0, w) + 4.0 * yaw(1, w) - yaw(2, w)) / (2.0 * dt)
                              : N1 > 1      ? (yaw(1, w) - yaw(0, w)) / dt
                                            : 0.0;
          f_u += tm.X_yaw.col(w) * psi;
          f_v += tm.X_yaw.col(w) * dpsi;
        }
      }
      if (longitudinal) f_u += options.accelerations[0] * st.pitch_inertia();  // braking from t = 0: loaded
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

  // Blocked integration: the forcing and the forces of a block of steps as matrix products, the
  // steps themselves one by one (VehicleStep).
  const StepMode mode{explicit_yaw, variable, longitudinal};
  StepWorkspace ws(st, block_steps);
  RowMatrix S(block_steps, 3 * n), Gb(block_steps, n), Fb(block_steps, nf), Eb(with_deck ? block_steps : 0, ne);
  Vector prev_state(3 * n), prev_g(n);
  Vector rb(variable ? block_steps : 0);  // 1/V per step of the block
  double prev_r = r_init;
  for (Index s0 = 0; s0 < N1; s0 += block_steps) {
    const Index rows = std::min(block_steps, N1 - s0);
    auto Sb = S.topRows(rows);
    auto Gblk = Gb.topRows(rows);
    if (with_deck) {
      // checked here, block by block while in cache (E itself was checked above)
      Eb.topRows(rows) = E.middleRows(s0, rows) + deck.middleRows(s0, rows);
      TB_CHECK_ARG(Eb.topRows(rows).allFinite(), who, ": the deck motion contains NaN or infinite values within t = ",
                   s0 * dt, " .. ", (s0 + rows - 1) * dt, " s");
    }
    const Eigen::Ref<const RowMatrix> Eblk = with_deck ? Eigen::Ref<const RowMatrix>(Eb.topRows(rows))
                                                       : Eigen::Ref<const RowMatrix>(E.middleRows(s0, rows));
    const Eigen::Ref<const RowMatrix> yblk = explicit_yaw ? Eigen::Ref<const RowMatrix>(yaw.middleRows(s0, rows))
                                                          : Eigen::Ref<const RowMatrix>(yaw);
    if (variable) {
      for (Index i = 0; i < rows; ++i) {
        const double v = options.speeds[s0 + i];
        rb[i] = v > 0.0 ? 1.0 / v : 0.0;  // speed 0 only without creep: no 1/V term to scale
      }
    }
    const double* accel = longitudinal ? options.accelerations.data() + s0 : nullptr;
    st.forcing(Eblk, yblk, rb.data(), accel, mode, Gblk, ws);
    if (n > 0) {
      if (s0 == 0) {
        // a0 from the equation of motion at t = 0.
        const Vector f0 = X * e0 +
                          (explicit_yaw ? Vector(tm.X_yaw * yaw.row(0).transpose()) : Vector::Zero(n));
        // (the pitch moments only when asked: the constant-speed path keeps its exact operations)
        const Vector f0_all = longitudinal ? Vector(f0 + options.accelerations[0] * st.pitch_inertia()) : f0;
        const Vector a0 = model_.solve_mass(f0_all - C_init * v0 - tm.K * u0);
        Sb.row(0) << u0.transpose(), v0.transpose(), a0.transpose();
      } else if (variable) {
        st.advance_variable(prev_state.data(), prev_g.data(), &Gblk(0, 0), prev_r, rb[0], &Sb(0, 0), ws);
      } else {
        st.advance(prev_state.data(), prev_g.data(), &Gblk(0, 0), &Sb(0, 0), ws);
      }
      if (variable) {
        for (Index i = 1; i < rows; ++i)
          st.advance_variable(&Sb(i - 1, 0), &Gblk(i - 1, 0), &Gblk(i, 0), rb[i - 1], rb[i], &Sb(i, 0), ws);
      } else {
        for (Index i = 1; i < rows; ++i) st.advance(&Sb(i - 1, 0), &Gblk(i - 1, 0), &Gblk(i, 0), &Sb(i, 0), ws);
      }
      prev_state = Sb.row(rows - 1).transpose();
      prev_g = Gblk.row(rows - 1).transpose();
    }
    if (variable) prev_r = rb[rows - 1];
    auto Fblk = Fb.topRows(rows);
    st.forces(Eblk, yblk, Sb, rb.data(), mode, Fblk, ws);
    if (external_forces)
      forces_out.middleRows(s0, rows) = Fblk;
    else
      out.forces.middleRows(s0, rows) = Fblk;
    if (options.keep_dofs && n > 0) {
      out.u.middleRows(s0, rows) = Sb.leftCols(n);
      out.v.middleRows(s0, rows) = Sb.middleCols(n, n);
      out.a.middleRows(s0, rows) = Sb.rightCols(n);
    }
    if (want_floor) out.floor_accel.middleRows(s0, rows).noalias() = Sb.rightCols(n) * floor_map.transpose();

    if (!Fblk.allFinite())
      throw SolverError(detail::concat(who, ": non-finite wheel-rail force within t = ", s0 * dt, " .. ",
                                       (s0 + rows - 1) * dt, " s"));
    if (options.check_wheel_loads)
      for (Index i = 0; i < rows; ++i) check_wheel_loads(who, &Fblk(i, 0), n_ws, s0 + i, dt);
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
      results[k] = job.integrator->run(job.excitation, job.rail_yaw, job.options, job.deck, forces);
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
