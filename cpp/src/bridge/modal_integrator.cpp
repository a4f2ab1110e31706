#include "trainbridge/bridge/modal_integrator.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <cstring>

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

  // Per contact and step: modal rows R[channel][derivative] (1 x m) = interpolation rows x shapes.
  std::vector<ContactInterpolation> interp(static_cast<std::size_t>(nc));
  Matrix rows(deck_channels * std::max<Index>(nc, 1), m);  // row 9 c + 3 channel + derivative
  std::vector<char> on(static_cast<std::size_t>(nc), 0);
  // With a longitudinal force: per contact the modal row of ContactInterpolation::longitudinal.
  const bool longitudinal = loads.longitudinal != nullptr && nc > 0;
  Matrix longitudinal_rows(longitudinal ? nc : 0, m);
  const auto modal_rows = [&](Index sample) {
    for (Index ci = 0; ci < nc; ++ci) {
      const Index kk = sample * nc + ci;
      ContactInterpolation& ip = interp[static_cast<std::size_t>(ci)];
      interpolate_contact(model, loads.track_line[ci], loads.position[kk], ip);
      on[static_cast<std::size_t>(ci)] = ip.on_bridge;
      if (!ip.on_bridge) continue;
      for (int ch = 0; ch < load_channels; ++ch)
        for (int d = 0; d < channel_derivatives; ++d) {
          auto row = rows.row(deck_channels * ci + channel_derivatives * ch + d);
          row.setZero();
          for (int j = 0; j < 12; ++j) {
            const int dof = ip.free_dofs[static_cast<std::size_t>(j)];
            if (dof >= 0) row += ip.rows[ch][d][j] * shapes_.row(dof);
          }
        }
      if (longitudinal) {
        auto row = longitudinal_rows.row(ci);
        row.setZero();
        for (int j = 0; j < 12; ++j) {
          const int dof = ip.free_dofs[static_cast<std::size_t>(j)];
          if (dof >= 0) row += ip.longitudinal[j] * shapes_.row(dof);
        }
      }
    }
  };
  // Modal load of the given wheel forces: channel forces (fz, fr, fy) on the derivative-0 rows.
  const auto modal_force = [&](Index sample, Vector& p) {
    p.setZero();
    for (Index ci = 0; ci < nc; ++ci) {
      if (!on[static_cast<std::size_t>(ci)]) continue;
      const double* F = loads.forces + force_channels * (sample * nc + ci);
      const double g[load_channels] = {-(F[0] + F[1]), -interp[static_cast<std::size_t>(ci)].half_gauge * (F[0] - F[1]), F[2] + F[3]};
      for (int ch = 0; ch < load_channels; ++ch) p += g[ch] * rows.row(deck_channels * ci + channel_derivatives * ch).transpose();
      if (longitudinal) p += loads.longitudinal[sample * nc + ci] * longitudinal_rows.row(ci).transpose();
    }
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
      if (!on[static_cast<std::size_t>(ci)]) continue;
      const Eigen::Map<const Eigen::Matrix<double, load_channels, load_channels, Eigen::RowMajor>> G(masses.matrices + load_channels * load_channels * ci);
      const Index kk = sample * nc + ci;
      const double V = loads.speed[kk], Acc = loads.acceleration ? loads.acceleration[kk] : 0.0;
      for (int a = 0; a < load_channels; ++a)
        for (int b = 0; b < load_channels; ++b) {
          const double g = G(a, b);
          if (g == 0.0) continue;
          const auto r0a = rows.row(deck_channels * ci + channel_derivatives * a);
          Mq.noalias() += g * r0a.transpose() * rows.row(deck_channels * ci + channel_derivatives * b);
          Cq.noalias() += (2.0 * V * g) * r0a.transpose() * rows.row(deck_channels * ci + channel_derivatives * b + 1);
          Kq.noalias() += g * r0a.transpose() * (V * V * rows.row(deck_channels * ci + channel_derivatives * b + 2) + Acc * rows.row(deck_channels * ci + channel_derivatives * b + 1));
        }
    }
  };

  const auto write_outputs = [&](Index sample) {
    if (out.contact_motion) {
      for (Index ci = 0; ci < nc; ++ci) {
        double* dst = out.contact_motion + deck_channels * (sample * nc + ci);
        if (!on[static_cast<std::size_t>(ci)]) {
          std::memset(dst, 0, deck_channels * sizeof(double));
          continue;
        }
        const Index kk = sample * nc + ci;
        const double V = loads.speed[kk], Acc = loads.acceleration ? loads.acceleration[kk] : 0.0;
        for (int ch = 0; ch < load_channels; ++ch) {
          const auto r0 = rows.row(deck_channels * ci + channel_derivatives * ch), r1 = rows.row(deck_channels * ci + channel_derivatives * ch + 1), r2 = rows.row(deck_channels * ci + channel_derivatives * ch + 2);
          const double n1u = r1.dot(q);
          dst[channel_derivatives * ch] = r0.dot(q);
          dst[channel_derivatives * ch + 1] = r0.dot(qd) + V * n1u;
          dst[channel_derivatives * ch + 2] = r0.dot(qdd) + 2.0 * V * r1.dot(qd) + V * V * r2.dot(q) + Acc * n1u;
        }
      }
    }
    const Index n_rec = static_cast<Index>(out.record_nodes.size());
    for (Index r = 0; r < n_rec; ++r) {
      const int node = out.record_nodes[static_cast<std::size_t>(r)];
      TB_CHECK_ARG(node >= 0 && node < model.n_nodes(), "recorded node index out of range: ", node);
      for (int cc = 0; cc < dofs_per_node; ++cc) {
        const int dof = model.free_dof(node, cc);
        const Index kk = (sample * n_rec + r) * dofs_per_node + cc;
        if (out.node_displacement) out.node_displacement[kk] = dof >= 0 ? shapes_.row(dof).dot(q) : 0.0;
        if (out.node_velocity) out.node_velocity[kk] = dof >= 0 ? shapes_.row(dof).dot(qd) : 0.0;
        if (out.node_acceleration) out.node_acceleration[kk] = dof >= 0 ? shapes_.row(dof).dot(qdd) : 0.0;
      }
    }
  };

  // t = 0: at rest; the initial acceleration balances the load (with moving masses in the mass).
  modal_rows(0);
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
    modal_rows(sample);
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
