#include "trainbridge/coupling/coupled_solver.hpp"

#include <cmath>
#include <cstring>

#include <Eigen/Dense>

#include "trainbridge/bridge/contact_field.hpp"
#include "trainbridge/common/channels.hpp"
#include "trainbridge/common/errors.hpp"

namespace trainbridge::coupling {

namespace {

using vehicle::ch_dy;
using vehicle::excitation_channels;
using vehicle::InitialState;
using vehicle::VehicleIntegrator;

// One vehicle advanced step by step with its integrator's step operator (vehicle::VehicleStep),
// so that the coupled solution is the fixed point of the ISI vehicle pass.  The state and the
// forcing of the last step live here; a step is taken twice: once with the irregularity alone
// (the predictor: the forces for zero deck motion, which with step_coupling() are affine in the
// deck motion) and once with the final excitation (the corrector, which commits the state).
class VehicleStepper {
 public:
  VehicleStepper(const VehicleIntegrator& vi, std::string label)
      : vi_(vi), step_(vi.step()), label_(std::move(label)), ws_(step_, 1) {
    n_ = step_.n_dofs();
    nw_ = step_.n_wheelsets();
    step_coupling_ = step_.step_coupling();
    // At t = 0 the state follows from the displacement and velocity channels only, which the deck
    // at rest leaves zero: the forces depend on the deck (acceleration) through F_e alone.
    initial_coupling_ = step_.excitation_forces_eff();
    for (Vector* w : {&state_, &trial_}) w->setZero(3 * n_);
    g_prev_.setZero(1, n_);
    g_new_.setZero(1, n_);
  }

  // Variable speed from t = 0 on (r0 = 1 / V(0)): the step coupling is rebuilt per step in
  // predict_variable(), the initial coupling here; the pointers handed to the bridge stay valid.
  void set_variable(double r0, bool longitudinal) {
    mode_.variable = true;
    mode_.longitudinal = longitudinal && n_ > 0 && step_.pitch_inertia().cwiseAbs().maxCoeff() > 0.0;
    r_prev_ = r_next_ = r0;
    initial_coupling_ = step_.excitation_forces_0() + r0 * step_.excitation_forces_1();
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
      state_.head(n_) = r.u.row(0).transpose();
      state_.segment(n_, n_) = r.v.row(0).transpose();
    }
    Eigen::Map<Vector>(known_forces, vehicle::force_channels * nw_) = r.forces.row(0).transpose();
  }

  // With the final excitation of t = 0 (deck accelerations included): the initial acceleration
  // and the forces, again by the vehicle integrator (given u0, v0), and the forcing of t = 0.
  void finish_initial(const double* e0_ptr, double* forces) {
    const Eigen::Map<const RowMatrix> e0(e0_ptr, 1, excitation_channels * nw_);
    vehicle::PassOptions opt;
    opt.initial = InitialState::given;
    opt.u0 = state_.head(n_);
    opt.v0 = state_.segment(n_, n_);
    opt.check_wheel_loads = false;
    opt.label = label_;
    motion_options(opt);
    const vehicle::VehicleResponse r = vi_.run(e0, opt);
    if (n_ > 0) state_.tail(n_) = r.a.row(0).transpose();
    step_.forcing(e0, e0, &r_prev_, &a_start_, mode_, g_prev_, ws_);
    Eigen::Map<Vector>(forces, vehicle::force_channels * nw_) = r.forces.row(0).transpose();
  }

  // Predictor of step n -> n+1: the forces for zero deck motion (excitation = irregularity).
  void predict(const double* irregularity_next, double* known_forces) { take_step(irregularity_next, trial_, known_forces); }

  // Predictor at a speed that changes: the step n -> n+1 at 1/V = r_next and train acceleration
  // acc_next; rebuilds the step coupling.
  void predict_variable(const double* irregularity_next, double r_next, double acc_next, double* known_forces) {
    r_next_ = r_next;
    acc_next_ = acc_next;
    step_.step_coupling(r_next, step_coupling_, ws_);
    take_step(irregularity_next, trial_, known_forces);
  }

  // Corrector with the final excitation of t_{n+1}; commits the state, writes the forces.
  void correct(const double* e_ptr, double* forces) {
    take_step(e_ptr, trial_, forces);
    state_.swap(trial_);
    g_prev_.swap(g_new_);
    r_prev_ = r_next_;
  }

  auto u() const { return state_.head(n_); }
  auto v() const { return state_.segment(n_, n_); }
  auto a() const { return state_.tail(n_); }

 private:
  void motion_options(vehicle::PassOptions& opt) const {
    if (!mode_.variable) return;
    opt.speeds = Vector::Constant(1, v_start_);
    opt.accelerations = Vector::Constant(1, a_start_);
    opt.longitudinal_inertia = mode_.longitudinal;
  }

  // The step from the committed state under excitation e (of t_{n+1}) into s_new, its forces.
  void take_step(const double* e_ptr, Vector& s_new, double* forces) {
    const Eigen::Map<const RowMatrix> e(e_ptr, 1, excitation_channels * nw_);
    Eigen::Map<RowMatrix> F(forces, 1, vehicle::force_channels * nw_);
    step_.forcing(e, e, &r_next_, &acc_next_, mode_, g_new_, ws_);
    if (n_ > 0) {
      if (mode_.variable)
        step_.advance_variable(state_.data(), g_prev_.data(), g_new_.data(), r_prev_, r_next_, s_new.data(), ws_);
      else
        step_.advance(state_.data(), g_prev_.data(), g_new_.data(), s_new.data(), ws_);
    }
    const Eigen::Map<const RowMatrix> s(s_new.data(), 1, 3 * n_);
    step_.forces(e, e, s, &r_next_, mode_, F, ws_);
  }

  const VehicleIntegrator& vi_;
  const vehicle::VehicleStep& step_;
  std::string label_;
  Index n_ = 0, nw_ = 0;
  vehicle::StepMode mode_;  // the default rail yaw (dy/dt) / V, as the ISI vehicle pass
  vehicle::StepWorkspace ws_;
  Matrix step_coupling_, initial_coupling_;
  Vector state_, trial_;     // [u v a] committed (t_n) and of the step taken (t_{n+1})
  RowMatrix g_prev_, g_new_;  // 1 x n: the forcing of t_n and t_{n+1} (VehicleStep::forcing)
  double r_prev_ = 0.0, r_next_ = 0.0, acc_next_ = 0.0, v_start_ = 0.0, a_start_ = 0.0;
};

// The recorded nodes of the bridge's state (model numbering) at a sample.
void record_nodes(const bridge::NodeRecorder& recorder, const bridge::BridgeState& s, Index sample, double* disp,
                  double* vel, double* acc) {
  recorder.write(
      sample,
      [&s](int d, double& u, double& v, double& a) {
        u = s.u[d];
        v = s.v[d];
        a = s.a[d];
      },
      disp, vel, acc);
}

void check_wheel_forces(const VehicleStepper& v, const double* forces, Index step, double dt, bool check_loads) {
  for (Index w = 0; w < v.n_wheelsets(); ++w)
    for (int f = 0; f < vehicle::force_channels; ++f)
      if (!std::isfinite(forces[vehicle::force_channels * w + f]))
        throw SolverError(detail::concat(v.label(), ": non-finite wheel-rail force at wheelset ", w + 1, " at t = ",
                                         static_cast<double>(step) * dt, " s (step ", step, ")"),
                          step, static_cast<double>(step) * dt);
  if (check_loads) vehicle::check_wheel_loads(v.label(), forces, v.n_wheelsets(), step, dt);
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
  const bridge::NodeRecorder recorder(model, out.record_nodes);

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
  std::vector<double> speed(nw, V), known(force_channels * nw), total(force_channels * nw), deck(deck_channels * nw), excitation(deck_channels * nw),
      forces(force_channels * nw);
  const auto positions_at = [&](Index sample) { return in.position + sample * nw_total; };
  const auto write_sample = [&](Index sample) {
    const auto t0 = Clock::now();
    if (out.forces) std::memcpy(out.forces + sample * force_channels * nw_total, forces.data(), sizeof(double) * force_channels * nw);
    if (out.contact_motion) std::memcpy(out.contact_motion + sample * deck_channels * nw_total, deck.data(), sizeof(double) * deck_channels * nw);
    if (keep_dofs)
      for (std::size_t k = 0; k < n_veh; ++k) {
        const Index n = steppers[k].n_dofs();
        if (n == 0) continue;
        std::memcpy(out.vehicle_u[k] + sample * n, steppers[k].u().data(), sizeof(double) * static_cast<std::size_t>(n));
        std::memcpy(out.vehicle_v[k] + sample * n, steppers[k].v().data(), sizeof(double) * static_cast<std::size_t>(n));
        std::memcpy(out.vehicle_a[k] + sample * n, steppers[k].a().data(), sizeof(double) * static_cast<std::size_t>(n));
      }
    record_nodes(recorder, bridge.state(), sample, out.node_displacement, out.node_velocity, out.node_acceleration);
    out.timing.outputs += seconds_since(t0);
  };
  const auto finish_vehicles = [&](Index sample, bool initial) {
    const double* irr = in.irregularity + sample * deck_channels * nw_total;
    for (std::size_t j = 0; j < deck_channels * nw; ++j) excitation[j] = irr[j] + deck[j];
    for (std::size_t k = 0; k < n_veh; ++k) {
      double* e = excitation.data() + deck_channels * first[k];
      double* F = forces.data() + force_channels * first[k];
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
    steppers[k].initial_state(in.irregularity + deck_channels * first[k], options.initial, known.data() + force_channels * first[k]);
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
    const double* irr = in.irregularity + sample * deck_channels * nw_total;
    for (std::size_t k = 0; k < n_veh; ++k) {
      if (variable) {
        double v = 0.0, a = 0.0;
        travel(k, sample, v, a);
        if (!(v > 0.0) && in.vehicles[k]->model().has_creep())
          throw InputError(detail::concat(in.labels[k], ": the speed reaches 0 at step ", sample,
                                          ", but the model has wheel-rail creep (2 f / V)"));
        steppers[k].predict_variable(irr + deck_channels * first[k], v > 0.0 ? 1.0 / v : 0.0, a, known.data() + force_channels * first[k]);
      } else {
        steppers[k].predict(irr + deck_channels * first[k], known.data() + force_channels * first[k]);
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
    for (int f = 0; f < force_channels; ++f) ok = ok && std::isfinite(loads.forces[force_channels * k + f]);
    ok = ok && (!loads.longitudinal || std::isfinite(loads.longitudinal[k]));
    TB_CHECK_ARG(ok, "moving-mass pass: non-finite position, speed or force of contact ", k % nc, " at step ", k / nc,
                 " (t = ", static_cast<double>(k / nc) * bridge.dt(), " s)");
  }
  const bridge::NodeRecorder recorder(model, out.record_nodes);

  // One group per contact with its 4 x 9 map over [z z' z'' theta .. y ..].
  std::vector<Matrix> coupling(static_cast<std::size_t>(nc));
  std::vector<ContactGroup> groups;
  for (Index c = 0; c < nc; ++c) {
    Matrix& G = coupling[static_cast<std::size_t>(c)];
    G.setZero(force_channels, deck_channels);
    for (int f = 0; f < force_channels; ++f)
      for (int ch = 0; ch < load_channels; ++ch) {
        const Index k = (c * force_channels + f) * load_channels + ch;
        if (matrices.stiffness) G(f, channel_derivatives * ch + 0) = matrices.stiffness[k];
        if (matrices.damping) G(f, channel_derivatives * ch + 1) = matrices.damping[k];
        if (matrices.mass) G(f, channel_derivatives * ch + 2) = matrices.mass[k];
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
  std::vector<double> deck(static_cast<std::size_t>(deck_channels * nc)), total(static_cast<std::size_t>(force_channels * nc));
  const auto write = [&](Index sample) {
    if (out.contact_motion) std::memcpy(out.contact_motion + sample * deck_channels * nc, deck.data(), sizeof(double) * deck.size());
    if (total_forces) std::memcpy(total_forces + sample * force_channels * nc, total.data(), sizeof(double) * total.size());
    record_nodes(recorder, bridge.state(), sample, out.node_displacement, out.node_velocity, out.node_acceleration);
  };
  const auto accel = [&](Index sample) { return loads.acceleration ? loads.acceleration + sample * nc : nullptr; };
  const auto longitudinal = [&](Index sample) { return loads.longitudinal ? loads.longitudinal + sample * nc : nullptr; };
  coupled.initialize(loads.position, loads.speed, accel(0), loads.forces, deck.data(), total.data(), longitudinal(0));
  write(0);
  for (Index sample = 1; sample < ns; ++sample) {
    coupled.advance(sample, loads.position + sample * nc, loads.speed + sample * nc, accel(sample),
                    loads.forces + sample * force_channels * nc, deck.data(), total.data(), longitudinal(sample));
    write(sample);
  }
  if (timing) *timing = coupled.timing();
}

std::vector<double> wheelset_contact_mass(const VehicleIntegrator& vi) {
  const Index nw = vi.model().n_wheelsets();
  const Matrix& Fe = vi.terms().F_e;
  std::vector<double> out(static_cast<std::size_t>(nw * 12), 0.0);
  for (Index w = 0; w < nw; ++w)
    for (int f = 0; f < force_channels; ++f)
      for (int ch = 0; ch < load_channels; ++ch)
        out[static_cast<std::size_t>((w * force_channels + f) * load_channels + ch)] = Fe(force_channels * w + f, excitation_channels * w + channel_derivatives * ch + 2);
  return out;
}

}  // namespace trainbridge::coupling
