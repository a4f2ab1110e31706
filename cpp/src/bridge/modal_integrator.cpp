#include "trainbridge/bridge/modal_integrator.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "trainbridge/bridge/contact_field.hpp"
#include "trainbridge/common/channels.hpp"
#include "trainbridge/common/errors.hpp"

namespace trainbridge::bridge {

ModalBridgeIntegrator::ModalBridgeIntegrator(std::shared_ptr<const BridgeModel> model, const Vector& omega_squared,
                                             const Matrix& shapes, const Vector& damping_ratio, double dt,
                                             NewmarkParameters parameters)
    : model_(std::move(model)), omega2_(omega_squared), zeta_(damping_ratio), shapes_(shapes), dt_(dt), p_(parameters) {
  TB_CHECK_ARG(model_ != nullptr, "modal integrator: no model");
  TB_CHECK_ARG(std::isfinite(dt) && dt > 0.0, "time step dt must be > 0, got ", dt);
  p_.validate();
  const Index m = omega2_.size();
  TB_CHECK_ARG(m >= 1, "modal integrator: need at least one mode");
  TB_CHECK_SIZE("mode shapes rows (free DOFs)", model_->n_free(), shapes_.rows());
  TB_CHECK_SIZE("mode shapes columns (modes)", m, shapes_.cols());
  TB_CHECK_SIZE("damping ratios", m, zeta_.size());
  TB_CHECK_ARG(omega2_.allFinite() && (omega2_.array() >= 0.0).all(), "modal integrator: omega^2 must be >= 0");
  TB_CHECK_ARG(zeta_.allFinite() && (zeta_.array() >= 0.0).all(), "modal integrator: damping ratios must be >= 0");
}

void ModalBridgeIntegrator::run_pass(const ContactLoads& loads, PassOutputs& out, const MovingMasses& masses) {
  const BridgeModel& model = *model_;
  const Index m = omega2_.size();
  const Index ns = loads.n_samples, nc = loads.n_contacts;
  TB_CHECK_ARG(ns >= 1, "modal pass: need at least one time sample");
  if (nc > 0)
    TB_CHECK_ARG(loads.track_line && loads.position && loads.speed && loads.forces,
                 "modal pass: track_line, position, speed and forces are required");
  if (loads.longitudinal)
    for (Index k = 0; k < ns * nc; ++k)
      TB_CHECK_ARG(std::isfinite(loads.longitudinal[k]), "modal pass: non-finite longitudinal force of contact ",
                   k % nc, " at step ", k / nc);
  const double alpha = p_.alpha, beta = p_.beta, gamma = p_.gamma, dt = dt_;
  const Vector c = 2.0 * zeta_.cwiseProduct(omega2_.cwiseSqrt());  // modal damping 2 zeta omega
  const Vector& k = omega2_;

  // Per contact and step: the modal rows of the contact field (the FE path's rows times the shapes).
  ModalContactField field(model, shapes_, nc, loads.track_line, loads.longitudinal != nullptr && nc > 0,
                          "modal pass: ");
  const NodeRecorder recorder(model, out.record_nodes);
  const auto locate = [&](Index sample) { field.locate(loads.position + sample * nc); };
  const auto modal_force = [&](Index sample, Vector& p) {
    field.load(loads.forces + force_channels * sample * nc, loads.longitudinal ? loads.longitudinal + sample * nc : nullptr,
               p);
  };

  Vector q = Vector::Zero(m), qd = Vector::Zero(m), qdd = Vector::Zero(m);
  Vector p_cur(m), p_next(m), up(m), vp(m), rhs(m);
  Matrix A(m, m), Mq(m, m), Cq(m, m), Kq(m, m);
  // The convective terms (2V R0'G R1, V^2 R0'G R2) make the moving-mass matrix unsymmetric.
  Eigen::PartialPivLU<Matrix> lu(m);
  const bool moving = masses.matrices != nullptr && nc > 0;

  // Moving-mass contributions at a sample: Mq += R0^T G R0, Cq += 2V R0^T G R1, Kq += (V^2 R0^T G R2 + A R0^T G R1).
  const auto moving_terms = [&](Index sample) {
    Mq.setIdentity();
    Cq = c.asDiagonal();
    Kq = k.asDiagonal();
    for (Index ci = 0; ci < nc; ++ci) {
      if (!field.on_bridge(ci)) continue;
      const Eigen::Map<const Eigen::Matrix<double, load_channels, load_channels, Eigen::RowMajor>> G(masses.matrices + load_channels * load_channels * ci);
      const Index kk = sample * nc + ci;
      const double V = loads.speed[kk], Acc = loads.acceleration ? loads.acceleration[kk] : 0.0;
      for (int a = 0; a < load_channels; ++a)
        for (int b = 0; b < load_channels; ++b) {
          const double g = G(a, b);
          if (g == 0.0) continue;
          const auto r0a = field.row(ci, a, 0);
          Mq.noalias() += g * r0a.transpose() * field.row(ci, b, 0);
          Cq.noalias() += (2.0 * V * g) * r0a.transpose() * field.row(ci, b, 1);
          Kq.noalias() += g * r0a.transpose() * (V * V * field.row(ci, b, 2) + Acc * field.row(ci, b, 1));
        }
    }
  };

  const auto write_outputs = [&](Index sample) {
    if (out.contact_motion)
      field.deck_motion(loads.speed + sample * nc, loads.acceleration ? loads.acceleration + sample * nc : nullptr, q,
                        qd, qdd, out.contact_motion + deck_channels * sample * nc);
    recorder.write(
        sample,
        [&](int dof, double& u, double& v, double& a) {
          u = shapes_.row(dof).dot(q);
          v = shapes_.row(dof).dot(qd);
          a = shapes_.row(dof).dot(qdd);
        },
        out.node_displacement, out.node_velocity, out.node_acceleration);
  };

  // t = 0: at rest; the initial acceleration balances the load (with moving masses in the mass).
  locate(0);
  modal_force(0, p_cur);
  if (moving) {
    moving_terms(0);
    qdd = Mq.ldlt().solve(p_cur);  // Mq = I + R0'G R0 is symmetric
  } else {
    qdd = p_cur;
  }
  write_outputs(0);
  const double c1 = dt * dt * (0.5 - beta), c2 = dt * (1.0 - gamma);
  for (Index sample = 1; sample < ns; ++sample) {
    locate(sample);
    modal_force(sample, p_next);
    up = q + dt * qd + c1 * qdd;
    vp = qd + c2 * qdd;
    if (!moving) {
      // Decoupled modes: (1 + (1+a)(g dt c + b dt^2 k)) a = (1+a) p_{n+1} - a p_n - (1+a)(c v~ + k u~) + a (c v + k u)
      for (Index i = 0; i < m; ++i) {
        const double s = 1.0 + (1.0 + alpha) * (gamma * dt * c[i] + beta * dt * dt * k[i]);
        const double r = (1.0 + alpha) * p_next[i] - alpha * p_cur[i] - (1.0 + alpha) * (c[i] * vp[i] + k[i] * up[i]) +
                         alpha * (c[i] * qd[i] + k[i] * q[i]);
        qdd[i] = r / s;
      }
    } else {
      // HHT weights the coupled damping and stiffness of t_{n+1}; the moving-mass terms are
      // evaluated at t_{n+1} (where the contact is), as in the monolithic solver.
      moving_terms(sample);
      A = Mq + (1.0 + alpha) * (gamma * dt * Cq + beta * dt * dt * Kq);
      rhs = (1.0 + alpha) * p_next - alpha * p_cur - (1.0 + alpha) * (Cq * vp + Kq * up) +
            alpha * (c.cwiseProduct(qd) + k.cwiseProduct(q));
      lu.compute(A);
      const double pivot = lu.matrixLU().diagonal().cwiseAbs().minCoeff();
      if (!(pivot > 1e-14 * lu.matrixLU().diagonal().cwiseAbs().maxCoeff()))
        throw SolverError(detail::concat("modal pass: the moving-mass system is singular at step ", sample), sample,
                          sample * dt);
      qdd = lu.solve(rhs);
    }
    q = up + beta * dt * dt * qdd;
    qd = vp + gamma * dt * qdd;
    if (!q.allFinite())
      throw SolverError(detail::concat("modal pass: the response became non-finite at step ", sample, " (t = ",
                                       sample * dt, " s)"), sample, sample * dt);
    write_outputs(sample);
    std::swap(p_cur, p_next);
  }
}

}  // namespace trainbridge::bridge
