#include "trainbridge/coupling/coupled_solver.hpp"

#include <cmath>
#include <cstring>

#include <Eigen/Dense>

#include "trainbridge/common/errors.hpp"

namespace trainbridge::coupling {

namespace {

using vehicle::ch_dy;
using vehicle::excitation_channels;
using vehicle::InitialState;
using vehicle::VehicleIntegrator;

// One vehicle advanced step by step.  It mirrors VehicleIntegrator (its constructor and run()
// with the default rail yaw) term by term, so that the coupled solution is the fixed point of
// the ISI vehicle pass; the vehicle integrator keeps its step operator private, so the same
// matrices are rebuilt here from its public model, speed terms, dt and Newmark parameters.
class VehicleStepper {
 public:
  VehicleStepper(const VehicleIntegrator& vi, std::string label) : vi_(vi), label_(std::move(label)) {
    const vehicle::VehicleModel& model = vi.model();
    const vehicle::SpeedTerms& t = vi.terms();
    n_ = model.n_dofs();
    nw_ = model.n_wheelsets();
    const Index ne = excitation_channels * nw_;
    X_eff_ = t.X;
    F_e_eff_ = t.F_e;
    if (model.has_wheelset_yaw())  // default rail yaw psi = (dy/dt) / V, as VehicleIntegrator
      for (Index w = 0; w < nw_; ++w) {
        X_eff_.col(excitation_channels * w + ch_dy) += t.X_yaw.col(w) / vi.speed();
        F_e_eff_.col(excitation_channels * w + ch_dy) += t.F_yaw.col(w) / vi.speed();
      }
    const NewmarkParameters& nm = vi.newmark();
    const double a = nm.alpha, b = nm.beta, g = nm.gamma, dt = vi.dt();
    G_e_.setZero(n_, ne);
    P_.setZero(n_, 3 * n_);
    if (n_ > 0) {
      const Matrix S = model.mass() + (1.0 + a) * g * dt * t.C + (1.0 + a) * b * dt * dt * t.K;
      Eigen::PartialPivLU<Matrix> lu(S);
      P_.leftCols(n_) = -lu.solve(t.K);
      P_.middleCols(n_, n_) = -lu.solve(t.C + (1.0 + a) * dt * t.K);
      P_.rightCols(n_) = -(1.0 + a) * lu.solve(dt * (1.0 - g) * t.C + dt * dt * (0.5 - b) * t.K);
      G_e_ = lu.solve(X_eff_);
    }
    // Forces of a step per unit rail excitation of that step, through the Newmark step.
    step_coupling_ = (1.0 + a) * (b * dt * dt * t.F_u + g * dt * t.F_v) * G_e_ + F_e_eff_;
    // At t = 0 the state follows from the displacement and velocity channels only, which the deck
    // at rest leaves zero: the forces depend on the deck (acceleration) through F_e alone.
    initial_coupling_ = F_e_eff_;
    for (Vector* w : {&u_, &v_, &a_, &u_c_, &v_c_, &a_c_}) w->setZero(n_);
    e_prev_.setZero(ne);
    ge_.setZero(n_);
  }

  // Variable speed from t = 0 on (r0 = 1 / V(0)): the step coupling is rebuilt per step in
  // predict_variable(), the initial coupling here; the pointers handed to the bridge stay valid.
  void set_variable(double r0, bool longitudinal) {
    variable_ = true;
    const Index ne = excitation_channels * nw_, nf = vehicle::force_channels * nw_;
    longitudinal_ = longitudinal && n_ > 0 && vi_.pitch_inertia().cwiseAbs().maxCoeff() > 0.0;
    r_prev_ = r_next_ = r0;
    X_r_.resize(n_, ne);
    Fv_r_.resize(nf, n_);
    Fe_r_ = vi_.excitation_forces_0() + r0 * vi_.excitation_forces_1();
    initial_coupling_ = Fe_r_;
    S_r_.resize(n_, n_);
    lu_ = Eigen::PartialPivLU<Matrix>(n_);
    M_r_.resize(nf, n_);
    for (Vector* w : {&w_, &z_, &rhs_, &tmp_, &f_prev_}) w->setZero(n_);
  }
  void set_motion_at_start(double speed, double acceleration) {
    v_start_ = speed;
    a_start_ = acceleration;
  }

  Index n_wheelsets() const { return nw_; }
  Index n_dofs() const { return n_; }
  const std::string& label() const { return label_; }
  // Null when the forces do not depend on the rail motion (moving forces): no coupling work.
  const Matrix* step_coupling() const { return step_coupling_.isZero(0.0) ? nullptr : &step_coupling_; }
  const Matrix* initial_coupling() const { return initial_coupling_.isZero(0.0) ? nullptr : &initial_coupling_; }

  // Initial state from the rail excitation of t = 0 (irregularity; the deck at rest adds only
  // accelerations, which do not enter u0, v0).  The vehicle integrator itself computes it (a
  // one-sample pass), so the coupled run starts exactly as the ISI vehicle pass does.  Writes the
  // forces for zero deck motion.
  void initial_state(const double* e0_ptr, InitialState initial, double* known_forces) {
    const Eigen::Map<const RowMatrix> e0(e0_ptr, 1, excitation_channels * nw_);
    vehicle::PassOptions opt;
    opt.initial = initial;
    opt.check_wheel_loads = false;  // checked on the final forces of t = 0
    opt.label = label_;
    motion_options(opt);
    const vehicle::VehicleResponse r = vi_.run(e0, opt);
    if (n_ > 0) {
      u_ = r.u.row(0).transpose();
      v_ = r.v.row(0).transpose();
    }
    Eigen::Map<Vector>(known_forces, vehicle::force_channels * nw_) = r.forces.row(0).transpose();
  }

  // With the final excitation of t = 0 (deck accelerations included): the initial acceleration
  // and the forces, again by the vehicle integrator (given u0, v0).
  void finish_initial(const double* e0_ptr, double* forces) {
    const Eigen::Map<const RowMatrix> e0(e0_ptr, 1, excitation_channels * nw_);
    vehicle::PassOptions opt;
    opt.initial = InitialState::given;
    opt.u0 = u_;
    opt.v0 = v_;
    opt.check_wheel_loads = false;
    opt.label = label_;
    motion_options(opt);
    const vehicle::VehicleResponse r = vi_.run(e0, opt);
    if (n_ > 0) a_ = r.a.row(0).transpose();
    e_prev_ = e0.row(0).transpose();
    if (variable_ && n_ > 0) {  // the forcing of t = 0, f = X(V) e + pitch moments
      X_r_ = vi_.forcing_0() + r_prev_ * vi_.forcing_1();
      f_prev_.noalias() = X_r_ * e_prev_;
      if (longitudinal_) f_prev_ += a_start_ * vi_.pitch_inertia();
    }
    Eigen::Map<Vector>(forces, vehicle::force_channels * nw_) = r.forces.row(0).transpose();
  }

  // Predictor of step n -> n+1: the forces for zero deck motion (excitation = irregularity).
  void predict(const double* irregularity_next, double* known_forces) {
    const vehicle::SpeedTerms& t = vi_.terms();
    const NewmarkParameters& nm = vi_.newmark();
    const double al = nm.alpha, be = nm.beta, ga = nm.gamma, dt = vi_.dt();
    Eigen::Map<Vector> F(known_forces, vehicle::force_channels * nw_);
    const Eigen::Map<const Vector> irr(irregularity_next, excitation_channels * nw_);
    F.noalias() = step_coupling_ * irr;
    F += t.P0;
    if (n_ == 0) return;
    // a_{n+1} = P [u v a]_n + (1+alpha) g_{n+1} - alpha g_n with g = S^-1 X e (VehicleIntegrator).
    a_c_.noalias() = P_.leftCols(n_) * u_;
    a_c_.noalias() += P_.middleCols(n_, n_) * v_;
    a_c_.noalias() += P_.rightCols(n_) * a_;
    ge_.noalias() = G_e_ * e_prev_;
    a_c_ -= al * ge_;
    u_c_ = u_ + dt * v_ + (dt * dt * (0.5 - be)) * a_ + (be * dt * dt) * a_c_;
    v_c_ = v_ + (dt * (1.0 - ga)) * a_ + (ga * dt) * a_c_;
    F.noalias() += t.F_u * u_c_;
    F.noalias() += t.F_v * v_c_;
  }

  // Predictor at a speed that changes: the step n -> n+1 at 1/V = r_next and train acceleration
  // acc_next (HHT-alpha with C(t), as VehicleIntegrator's variable path); rebuilds the step coupling.
  void predict_variable(const double* irregularity_next, double r_next, double acc_next, double* known_forces) {
    const vehicle::SpeedTerms& t = vi_.terms();
    const NewmarkParameters& nm = vi_.newmark();
    const double al = nm.alpha, be = nm.beta, ga = nm.gamma, dt = vi_.dt();
    r_next_ = r_next;
    acc_next_ = acc_next;
    Eigen::Map<Vector> F(known_forces, vehicle::force_channels * nw_);
    const Eigen::Map<const Vector> irr(irregularity_next, excitation_channels * nw_);
    Fe_r_ = vi_.excitation_forces_0() + r_next * vi_.excitation_forces_1();
    if (n_ == 0) {
      F.noalias() = Fe_r_ * irr;
      F += t.P0;
      return;
    }
    const Matrix& C1 = vi_.damping_1();
    S_r_ = vi_.iteration_matrix_0() + ((1.0 + al) * ga * dt * r_next) * C1;
    lu_.compute(S_r_);
    X_r_ = vi_.forcing_0() + r_next * vi_.forcing_1();
    G_e_.noalias() = lu_.solve(X_r_);
    Fv_r_ = vi_.velocity_forces_0() + r_next * vi_.velocity_forces_1();
    M_r_ = (1.0 + al) * (be * dt * dt) * t.F_u + (1.0 + al) * (ga * dt) * Fv_r_;
    step_coupling_ = Fe_r_;
    step_coupling_.noalias() += M_r_ * G_e_;
    // the known part: everything but (1+alpha) S^-1 X e_{n+1}
    w_ = v_ + (dt * (1.0 - ga)) * a_;
    z_ = u_ + ((1.0 + al) * dt) * v_ + ((1.0 + al) * dt * dt * (0.5 - be)) * a_;
    rhs_ = -al * f_prev_;
    rhs_.noalias() -= t.K * z_;
    tmp_.noalias() = vi_.damping_0() * w_;
    tmp_.noalias() += r_next * (C1 * w_);
    rhs_ -= (1.0 + al) * tmp_;
    if (al != 0.0) {
      tmp_.noalias() = vi_.damping_0() * v_;
      tmp_.noalias() += r_prev_ * (C1 * v_);
      rhs_ += al * tmp_;
    }
    if (longitudinal_) rhs_ += ((1.0 + al) * acc_next) * vi_.pitch_inertia();
    a_c_.noalias() = lu_.solve(rhs_);
    u_c_ = u_ + dt * v_ + (dt * dt * (0.5 - be)) * a_ + (be * dt * dt) * a_c_;
    v_c_ = v_ + (dt * (1.0 - ga)) * a_ + (ga * dt) * a_c_;
    F.noalias() = step_coupling_ * irr;
    F += t.P0;
    F.noalias() += t.F_u * u_c_;
    F.noalias() += Fv_r_ * v_c_;
  }

  // Corrector with the final excitation of t_{n+1}; writes the forces computed from the state.
  void correct(const double* e_ptr, double* forces) {
    if (variable_) {
      correct_variable(e_ptr, forces);
      return;
    }
    const NewmarkParameters& nm = vi_.newmark();
    const double al = nm.alpha, be = nm.beta, ga = nm.gamma, dt = vi_.dt();
    const Eigen::Map<const Vector> e(e_ptr, excitation_channels * nw_);
    if (n_ > 0) {
      ge_.noalias() = G_e_ * e;
      // Same update order as VehicleIntegrator::run's advance().
      const Vector& a_old = a_;
      a_c_ += (1.0 + al) * ge_;  // now a_{n+1}
      u_ = u_ + dt * v_ + (dt * dt * (0.5 - be)) * a_old + (be * dt * dt) * a_c_;
      v_ = v_ + (dt * (1.0 - ga)) * a_old + (ga * dt) * a_c_;
      a_ = a_c_;
    }
    e_prev_ = e;
    write_forces(e, forces);
  }

  const Vector& u() const { return u_; }
  const Vector& v() const { return v_; }
  const Vector& a() const { return a_; }

 private:
  void motion_options(vehicle::PassOptions& opt) const {
    if (!variable_) return;
    opt.speeds = Vector::Constant(1, v_start_);
    opt.accelerations = Vector::Constant(1, a_start_);
    opt.longitudinal_inertia = longitudinal_;
  }

  void correct_variable(const double* e_ptr, double* forces) {
    const vehicle::SpeedTerms& t = vi_.terms();
    const NewmarkParameters& nm = vi_.newmark();
    const double al = nm.alpha, be = nm.beta, ga = nm.gamma, dt = vi_.dt();
    const Eigen::Map<const Vector> e(e_ptr, excitation_channels * nw_);
    Eigen::Map<Vector> F(forces, vehicle::force_channels * nw_);
    F.noalias() = Fe_r_ * e;
    F += t.P0;
    if (n_ > 0) {
      ge_.noalias() = G_e_ * e;
      a_c_ += (1.0 + al) * ge_;  // now a_{n+1}
      u_ = u_ + dt * v_ + (dt * dt * (0.5 - be)) * a_ + (be * dt * dt) * a_c_;
      v_ = v_ + (dt * (1.0 - ga)) * a_ + (ga * dt) * a_c_;
      a_ = a_c_;
      f_prev_.noalias() = X_r_ * e;
      if (longitudinal_) f_prev_ += acc_next_ * vi_.pitch_inertia();
      F.noalias() += t.F_u * u_;
      F.noalias() += Fv_r_ * v_;
    }
    r_prev_ = r_next_;
    e_prev_ = e;
  }

  void write_forces(const Eigen::Map<const Vector>& e, double* forces) {
    const vehicle::SpeedTerms& t = vi_.terms();
    Eigen::Map<Vector> F(forces, vehicle::force_channels * nw_);
    F.noalias() = F_e_eff_ * e;
    F += t.P0;
    if (n_ > 0) {
      F.noalias() += t.F_u * u_;
      F.noalias() += t.F_v * v_;
    }
  }

  const VehicleIntegrator& vi_;
  std::string label_;
  Index n_ = 0, nw_ = 0;
  Matrix X_eff_, F_e_eff_, P_, G_e_, step_coupling_, initial_coupling_;
  Vector u_, v_, a_, u_c_, v_c_, a_c_, e_prev_, ge_;
  // variable speed (set_variable): per-step speed terms and work arrays, allocated once
  bool variable_ = false, longitudinal_ = false;
  double r_prev_ = 0.0, r_next_ = 0.0, acc_next_ = 0.0, v_start_ = 0.0, a_start_ = 0.0;
  Matrix X_r_, Fv_r_, Fe_r_, S_r_, M_r_;
  Eigen::PartialPivLU<Matrix> lu_;
  Vector w_, z_, rhs_, tmp_, f_prev_;
};

void record_nodes(const bridge::BridgeModel& model, const bridge::BridgeState& s, const std::vector<int>& nodes,
                  Index sample, double* disp, double* vel, double* acc) {
  const Index n_rec = static_cast<Index>(nodes.size());
  for (Index r = 0; r < n_rec; ++r) {
    const int node = nodes[static_cast<std::size_t>(r)];
    for (int c = 0; c < bridge::dofs_per_node; ++c) {
      const int d = model.free_dof(node, c);
      const Index k = (sample * n_rec + r) * bridge::dofs_per_node + c;
      if (disp) disp[k] = d >= 0 ? s.u[d] : 0.0;
      if (vel) vel[k] = d >= 0 ? s.v[d] : 0.0;
      if (acc) acc[k] = d >= 0 ? s.a[d] : 0.0;
    }
  }
}

void check_record_nodes(const bridge::BridgeModel& model, const std::vector<int>& nodes) {
  for (int node : nodes)
    TB_CHECK_ARG(node >= 0 && node < model.n_nodes(), "record_nodes: expected node indices in [0, ", model.n_nodes(),
                 "), got ", node);
}

void check_wheel_forces(const VehicleStepper& v, const double* forces, Index step, double dt, bool check_loads) {
  for (Index w = 0; w < v.n_wheelsets(); ++w) {
    for (int f = 0; f < vehicle::force_channels; ++f)
      if (!std::isfinite(forces[vehicle::force_channels * w + f]))
        throw SolverError(detail::concat(v.label(), ": non-finite wheel-rail force at wheelset ", w + 1, " at t = ",
                                         static_cast<double>(step) * dt, " s (step ", step, ")"));
    if (!check_loads) continue;
    for (int side = 0; side < 2; ++side) {
      const double P = forces[vehicle::force_channels * w + side];
      if (P < 0.0)
        throw SolverError(detail::concat(v.label(), ": ", side == 0 ? "left" : "right", " wheel of wheelset ", w + 1,
                                         " lifts off (P = ", P, " N) at t = ", static_cast<double>(step) * dt,
                                         " s (step ", step,
                                         "); the linear wheel-rail contact cannot represent contact loss"));
    }
  }
}

}  // namespace

void run_coupled(bridge::BridgeIntegrator& bridge, const CoupledInputs& in, CoupledOutputs& out,
                 const CoupledOptions& options) {
  const auto t_start = Clock::now();
  const bridge::BridgeModel& model = bridge.model();
  const Index ns = in.n_samples;
  const std::size_t n_veh = in.vehicles.size();
  TB_CHECK_ARG(ns >= 1, "run_coupled: n_samples: expected >= 1, got ", ns);
  TB_CHECK_ARG(n_veh >= 1, "run_coupled: expected at least 1 vehicle, got 0");
  TB_CHECK_SIZE("run_coupled: labels (one per vehicle)", n_veh, in.labels.size());
  TB_CHECK_ARG(in.irregularity != nullptr, "run_coupled: the irregularity excitation is required");
  TB_CHECK_ARG(options.initial != InitialState::given,
               "run_coupled: initial state: expected static_equilibrium or rest, got given");
  Index nw_total = 0;
  const NewmarkParameters& nb = bridge.parameters();
  for (std::size_t k = 0; k < n_veh; ++k) {
    const VehicleIntegrator* vi = in.vehicles[k];
    TB_CHECK_ARG(vi != nullptr, "run_coupled: vehicle ", k + 1, " has no integrator");
    const NewmarkParameters& nv = vi->newmark();
    TB_CHECK_ARG(std::abs(vi->dt() - bridge.dt()) <= 1e-12 * bridge.dt(), in.labels[k], ": time step: expected ",
                 bridge.dt(), " (the bridge's), got ", vi->dt());
    TB_CHECK_ARG(nv.beta == nb.beta && nv.gamma == nb.gamma && nv.alpha == nb.alpha, in.labels[k],
                 ": Newmark parameters: expected the bridge's (beta ", nb.beta, ", gamma ", nb.gamma, ", alpha ",
                 nb.alpha, "), got (", nv.beta, ", ", nv.gamma, ", ", nv.alpha, ")");
    TB_CHECK_ARG(in.speed || vi->speed() == in.vehicles[0]->speed(), in.labels[k], ": speed: expected ",
                 in.vehicles[0]->speed(), " m/s (one train speed), got ", vi->speed());
    nw_total += vi->model().n_wheelsets();
  }
  TB_CHECK_ARG(in.position != nullptr, "run_coupled: the wheelset positions are required");
  TB_CHECK_SIZE("run_coupled: track_line (one per wheelset)", nw_total, static_cast<Index>(in.track_line.size()));
  const double V = in.vehicles[0]->speed(), dt = bridge.dt();
  const bool variable = in.speed != nullptr;
  TB_CHECK_ARG(variable || in.acceleration == nullptr, "run_coupled: accelerations need speeds");
  for (Index k = 0; k < ns * nw_total; ++k) {
    const Index sample = k / nw_total, w = k % nw_total;
    TB_CHECK_ARG(std::isfinite(in.position[k]), "run_coupled: position of wheelset ", w + 1, " at step ", sample,
                 " is not finite");
    if (variable) {
      TB_CHECK_ARG(std::isfinite(in.speed[k]) && (!in.acceleration || std::isfinite(in.acceleration[k])),
                   "run_coupled: speed or acceleration of wheelset ", w + 1, " at step ", sample, " is not finite");
      if (sample > 0) {
        // the positions must follow the speeds (the vehicles are stepped with them): the step's
        // advance within the trapezoid rule's error, bounded by the speed change over the step
        const double advance = in.position[k] - in.position[k - nw_total];
        const double mean = 0.5 * (in.speed[k] + in.speed[k - nw_total]) * dt;
        const double slack = std::abs(in.speed[k] - in.speed[k - nw_total]) * dt + 1e-9 * (std::abs(mean) + 1.0);
        TB_CHECK_ARG(std::abs(advance - mean) <= slack, "run_coupled: wheelset ", w + 1, " advances by ", advance,
                     " m at step ", sample, "; its speeds give ", mean, " m");
      }
      continue;
    }
    // The vehicles' creep and Newmark matrices hold for their speed: the positions must follow it.
    if (sample > 0) {
      const double advance = in.position[k] - in.position[k - nw_total];
      TB_CHECK_ARG(std::abs(advance - V * dt) <= 1e-9 * (V * dt + std::abs(in.position[k])), "run_coupled: wheelset ",
                   w + 1, " advances by ", advance, " m at step ", sample, "; expected speed x dt = ", V * dt, " m");
    }
  }
  if (in.longitudinal)
    for (Index k = 0; k < ns * nw_total; ++k)
      TB_CHECK_ARG(std::isfinite(in.longitudinal[k]), "run_coupled: longitudinal force of wheelset ", k % nw_total + 1,
                   " at step ", k / nw_total, " is not finite");
  const Index n_irr = ns * nw_total * excitation_channels;
  for (Index k = 0; k < n_irr; ++k)
    TB_CHECK_ARG(std::isfinite(in.irregularity[k]), "run_coupled: irregularity excitation is not finite at step ",
                 k / (nw_total * excitation_channels), ", wheelset ", (k / excitation_channels) % nw_total + 1);
  const bool keep_dofs = !out.vehicle_u.empty();
  if (keep_dofs) {
    TB_CHECK_SIZE("run_coupled: vehicle_u (one per vehicle)", n_veh, out.vehicle_u.size());
    TB_CHECK_SIZE("run_coupled: vehicle_v (one per vehicle)", n_veh, out.vehicle_v.size());
    TB_CHECK_SIZE("run_coupled: vehicle_a (one per vehicle)", n_veh, out.vehicle_a.size());
  }
  check_record_nodes(model, out.record_nodes);

  std::vector<VehicleStepper> steppers;
  steppers.reserve(n_veh);
  std::vector<ContactGroup> groups;
  std::vector<Index> first(n_veh);
  Index next = 0;
  // each vehicle's travel speed and acceleration: those of its first wheelset, along its direction
  const auto travel = [&](std::size_t k, Index sample, double& speed, double& accel) {
    const Index j = sample * nw_total + first[k];
    const double s = in.speed[j];
    speed = std::abs(s);
    accel = in.acceleration ? (s < 0.0 ? -in.acceleration[j] : in.acceleration[j]) : 0.0;
  };
  for (std::size_t k = 0; k < n_veh; ++k) {
    steppers.emplace_back(*in.vehicles[k], in.labels[k]);
    first[k] = next;
    if (variable) {
      double v0 = 0.0, a0 = 0.0;
      travel(k, 0, v0, a0);
      TB_CHECK_ARG(v0 > 0.0 || !in.vehicles[k]->model().has_creep(), in.labels[k],
                   ": the speed is 0 at t = 0, but the model has wheel-rail creep (2 f / V)");
      steppers.back().set_variable(v0 > 0.0 ? 1.0 / v0 : 0.0, options.longitudinal_inertia);
      steppers.back().set_motion_at_start(v0, a0);
    }
    ContactGroup g;
    g.first = next;
    g.count = steppers.back().n_wheelsets();
    g.step_coupling = steppers.back().step_coupling();
    g.initial_coupling = steppers.back().initial_coupling();
    g.label = in.labels[k];
    groups.push_back(g);
    next += g.count;
  }
  ContactCoupledBridge coupled(bridge, in.track_line, groups, options.cache_bytes, options.cache);

  const std::size_t nw = static_cast<std::size_t>(nw_total);
  std::vector<double> speed(nw, V), known(4 * nw), total(4 * nw), deck(9 * nw), excitation(9 * nw),
      forces(4 * nw);
  const auto positions_at = [&](Index sample) { return in.position + sample * nw_total; };
  const auto write_sample = [&](Index sample) {
    const auto t0 = Clock::now();
    if (out.forces) std::memcpy(out.forces + sample * 4 * nw_total, forces.data(), sizeof(double) * 4 * nw);
    if (out.contact_motion) std::memcpy(out.contact_motion + sample * 9 * nw_total, deck.data(), sizeof(double) * 9 * nw);
    if (keep_dofs)
      for (std::size_t k = 0; k < n_veh; ++k) {
        const Index n = steppers[k].n_dofs();
        if (n == 0) continue;
        std::memcpy(out.vehicle_u[k] + sample * n, steppers[k].u().data(), sizeof(double) * static_cast<std::size_t>(n));
        std::memcpy(out.vehicle_v[k] + sample * n, steppers[k].v().data(), sizeof(double) * static_cast<std::size_t>(n));
        std::memcpy(out.vehicle_a[k] + sample * n, steppers[k].a().data(), sizeof(double) * static_cast<std::size_t>(n));
      }
    record_nodes(model, bridge.state(), out.record_nodes, sample, out.node_displacement, out.node_velocity,
                 out.node_acceleration);
    out.timing.outputs += seconds_since(t0);
  };
  const auto finish_vehicles = [&](Index sample, bool initial) {
    const double* irr = in.irregularity + sample * 9 * nw_total;
    for (std::size_t j = 0; j < 9 * nw; ++j) excitation[j] = irr[j] + deck[j];
    for (std::size_t k = 0; k < n_veh; ++k) {
      double* e = excitation.data() + 9 * first[k];
      double* F = forces.data() + 4 * first[k];
      if (initial)
        steppers[k].finish_initial(e, F);
      else
        steppers[k].correct(e, F);
      check_wheel_forces(steppers[k], F, sample, dt, options.check_wheel_loads);
    }
  };

  // t = 0: vehicles in their initial state on the bridge at rest.
  auto t0 = Clock::now();
  for (std::size_t k = 0; k < n_veh; ++k)
    steppers[k].initial_state(in.irregularity + 9 * first[k], options.initial, known.data() + 4 * first[k]);
  out.timing.vehicles += seconds_since(t0);
  const auto speeds_at = [&](Index sample) { return variable ? in.speed + sample * nw_total : speed.data(); };
  const auto accels_at = [&](Index sample) {
    return variable && in.acceleration ? in.acceleration + sample * nw_total : nullptr;
  };
  const auto longitudinal_at = [&](Index sample) {
    return in.longitudinal ? in.longitudinal + sample * nw_total : nullptr;
  };
  coupled.initialize(positions_at(0), speeds_at(0), accels_at(0), known.data(), deck.data(), total.data(),
                     longitudinal_at(0));
  t0 = Clock::now();
  finish_vehicles(0, true);
  out.timing.vehicles += seconds_since(t0);
  write_sample(0);

  for (Index sample = 1; sample < ns; ++sample) {
    t0 = Clock::now();
    const double* irr = in.irregularity + sample * 9 * nw_total;
    for (std::size_t k = 0; k < n_veh; ++k) {
      if (variable) {
        double v = 0.0, a = 0.0;
        travel(k, sample, v, a);
        if (!(v > 0.0) && in.vehicles[k]->model().has_creep())
          throw InputError(detail::concat(in.labels[k], ": the speed reaches 0 at step ", sample,
                                          ", but the model has wheel-rail creep (2 f / V)"));
        steppers[k].predict_variable(irr + 9 * first[k], v > 0.0 ? 1.0 / v : 0.0, a, known.data() + 4 * first[k]);
      } else {
        steppers[k].predict(irr + 9 * first[k], known.data() + 4 * first[k]);
      }
    }
    out.timing.vehicles += seconds_since(t0);
    coupled.advance(sample, positions_at(sample), speeds_at(sample), accels_at(sample), known.data(), deck.data(),
                    total.data(), longitudinal_at(sample));
    t0 = Clock::now();
    finish_vehicles(sample, false);
    out.timing.vehicles += seconds_since(t0);
    write_sample(sample);
  }
  const BridgeTiming& bt = coupled.timing();
  out.timing.bridge_step = bt.trial_step;
  out.timing.coupling = bt.correction;
  out.timing.outputs += bt.outputs;
  out.timing.total = seconds_since(t_start);
  out.cached_nodes = coupled.cached_nodes();
  out.fallback_solves = coupled.fallback_solves();
}

void run_moving_mass_pass(bridge::BridgeIntegrator& bridge, const bridge::ContactLoads& loads,
                          const ContactMatrices& matrices, bridge::PassOutputs& out, double* total_forces,
                          std::size_t cache_bytes, BridgeTiming* timing,
                          std::shared_ptr<ElementSolveCache> cache) {
  const bridge::BridgeModel& model = bridge.model();
  TB_CHECK_ARG(loads.n_samples >= 1, "moving-mass pass: n_samples: expected >= 1, got ", loads.n_samples);
  TB_CHECK_ARG(out.reactions == nullptr, "moving-mass pass: reactions are not available in this pass");
  const Index ns = loads.n_samples, nc = loads.n_contacts;
  TB_CHECK_ARG(nc == 0 || (loads.track_line && loads.position && loads.speed && loads.forces),
               "moving-mass pass: track_line, position, speed and forces are required");
  for (Index k = 0; k < ns * nc; ++k) {
    bool ok = std::isfinite(loads.position[k]) && std::isfinite(loads.speed[k]) &&
              (!loads.acceleration || std::isfinite(loads.acceleration[k]));
    for (int f = 0; f < 4; ++f) ok = ok && std::isfinite(loads.forces[4 * k + f]);
    ok = ok && (!loads.longitudinal || std::isfinite(loads.longitudinal[k]));
    TB_CHECK_ARG(ok, "moving-mass pass: non-finite position, speed or force of contact ", k % nc, " at step ", k / nc,
                 " (t = ", static_cast<double>(k / nc) * bridge.dt(), " s)");
  }
  check_record_nodes(model, out.record_nodes);

  // One group per contact with its 4 x 9 map over [z z' z'' theta .. y ..].
  std::vector<Matrix> coupling(static_cast<std::size_t>(nc));
  std::vector<ContactGroup> groups;
  for (Index c = 0; c < nc; ++c) {
    Matrix& G = coupling[static_cast<std::size_t>(c)];
    G.setZero(force_channels, deck_channels);
    for (int f = 0; f < force_channels; ++f)
      for (int ch = 0; ch < 3; ++ch) {
        const Index k = (c * force_channels + f) * 3 + ch;
        if (matrices.stiffness) G(f, 3 * ch + 0) = matrices.stiffness[k];
        if (matrices.damping) G(f, 3 * ch + 1) = matrices.damping[k];
        if (matrices.mass) G(f, 3 * ch + 2) = matrices.mass[k];
      }
    TB_CHECK_ARG(G.allFinite(), "moving-mass pass: contact matrices of contact ", c, " are not finite");
    ContactGroup g;
    g.first = c;
    g.count = 1;
    g.step_coupling = G.isZero(0.0) ? nullptr : &G;
    g.initial_coupling = g.step_coupling;  // at rest only the mass term acts; the map is the same
    g.label = detail::concat("contact ", c);
    groups.push_back(g);
  }
  std::vector<int> lines(loads.track_line, loads.track_line + nc);
  ContactCoupledBridge coupled(bridge, lines, groups, cache_bytes, std::move(cache));
  std::vector<double> deck(static_cast<std::size_t>(9 * nc)), total(static_cast<std::size_t>(4 * nc));
  const auto write = [&](Index sample) {
    if (out.contact_motion) std::memcpy(out.contact_motion + sample * 9 * nc, deck.data(), sizeof(double) * deck.size());
    if (total_forces) std::memcpy(total_forces + sample * 4 * nc, total.data(), sizeof(double) * total.size());
    record_nodes(model, bridge.state(), out.record_nodes, sample, out.node_displacement, out.node_velocity,
                 out.node_acceleration);
  };
  const auto accel = [&](Index sample) { return loads.acceleration ? loads.acceleration + sample * nc : nullptr; };
  const auto longitudinal = [&](Index sample) { return loads.longitudinal ? loads.longitudinal + sample * nc : nullptr; };
  coupled.initialize(loads.position, loads.speed, accel(0), loads.forces, deck.data(), total.data(), longitudinal(0));
  write(0);
  for (Index sample = 1; sample < ns; ++sample) {
    coupled.advance(sample, loads.position + sample * nc, loads.speed + sample * nc, accel(sample),
                    loads.forces + sample * 4 * nc, deck.data(), total.data(), longitudinal(sample));
    write(sample);
  }
  if (timing) *timing = coupled.timing();
}

std::vector<double> wheelset_contact_mass(const VehicleIntegrator& vi) {
  const Index nw = vi.model().n_wheelsets();
  const Matrix& Fe = vi.terms().F_e;
  std::vector<double> out(static_cast<std::size_t>(nw * 12), 0.0);
  for (Index w = 0; w < nw; ++w)
    for (int f = 0; f < 4; ++f)
      for (int ch = 0; ch < 3; ++ch)
        out[static_cast<std::size_t>((w * 4 + f) * 3 + ch)] = Fe(4 * w + f, excitation_channels * w + 3 * ch + 2);
  return out;
}

}  // namespace trainbridge::coupling
