#pragma once
// Shared vehicle parameter sets and helpers of the vehicle tests.
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "trainbridge/vehicle/car_models.hpp"
#include "trainbridge/vehicle/vehicle_integrator.hpp"

namespace tbv_test {

using namespace trainbridge;
using namespace trainbridge::vehicle;

// ICE3-type trailer, docs/method.md §3.1 (R2 values); k1x and k2x are the assumed values that
// docs/method.md §2.3 uses for its lateral eigen check.
inline CarParameters ice3_trailer() {
  CarParameters p;
  p.name = "ice3_trailer";
  p.m_c = 44000; p.J_cx = 1.0e5; p.J_cy = 2.7e6; p.J_cz = 2.7e6;
  p.m_t = 2400; p.J_tx = 1800; p.J_ty = 2200; p.J_tz = 2200;
  p.m_w = 2400; p.J_wx = 1100; p.J_wz = 1100;
  p.k1x = 1.0e7; p.k1y = 5.0e6; p.k1z = 7.0e5; p.c1x = 0; p.c1y = 0; p.c1z = 5.0e3;
  p.k2x = 2.8e5; p.k2y = 2.8e5; p.k2z = 3.0e5; p.c2x = 0; p.c2y = 2.5e4; p.c2z = 6.0e3;
  p.b1 = 1.0; p.b2 = 0.95; p.l_c = 8.6875; p.l_t = 1.25; p.h1 = 0.8; p.h2 = 0.3; p.h3 = 0.14;
  p.b0 = 0.75; p.r0 = 0.46; p.length = 24.775; p.f22 = 1.0e7;
  return p;
}

inline CarParameters ice3_motor() {
  CarParameters p = ice3_trailer();
  p.name = "ice3_motor";
  p.m_c = 48000; p.J_cx = 1.15e5;
  p.m_t = 3200; p.J_tx = 3200; p.J_ty = 7200; p.J_tz = 6800;
  p.J_wx = 1200; p.J_wz = 1200;
  p.k1y = 3.0e6; p.k1z = 1.04e6; p.k2y = 2.4e5; p.k2z = 4.0e5; p.c2y = 3.0e4;
  p.k2x = 2.4e5;
  return p;
}

inline int dof(const VehicleModel& m, const std::string& label) {
  const auto& l = m.dof_labels();
  for (std::size_t i = 0; i < l.size(); ++i)
    if (l[i] == label) return static_cast<int>(i);
  return -1;
}

// Undamped natural frequencies [Hz] of (K, M), ascending, keeping the DOFs in `keep`.
inline std::vector<double> frequencies(const VehicleModel& m, const std::vector<int>& keep) {
  const Eigen::Index n = static_cast<Eigen::Index>(keep.size());
  Matrix K(n, n), M(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      K(i, j) = m.stiffness()(keep[i], keep[j]);
      M(i, j) = m.mass()(keep[i], keep[j]);
    }
  Eigen::GeneralizedSelfAdjointEigenSolver<Matrix> es(K, M);
  std::vector<double> f;
  for (Eigen::Index i = 0; i < n; ++i) f.push_back(std::sqrt(std::max(0.0, es.eigenvalues()[i])) / (2 * M_PI));
  return f;
}

// Sprung-only DOFs (no wheelset DOF).
inline std::vector<int> sprung_dofs(const VehicleModel& m) {
  std::vector<int> keep;
  for (std::size_t i = 0; i < m.dof_labels().size(); ++i)
    if (m.dof_labels()[i].rfind("wheelset", 0) != 0) keep.push_back(static_cast<int>(i));
  return keep;
}

// A smooth multi-sine rail excitation with consistent total derivatives, per wheelset delayed by
// its offset / V (the wheels run over the same track).
inline RowMatrix multisine_excitation(const VehicleModel& m, double speed, double dt, Eigen::Index n_steps,
                                      double amp_z, double amp_theta, double amp_y) {
  const Eigen::Index nws = m.n_wheelsets();
  RowMatrix E = RowMatrix::Zero(n_steps + 1, excitation_channels * nws);
  const double lam[3] = {23.0, 7.3, 3.1};
  const double ph[3] = {0.3, 1.1, 2.0};
  for (Eigen::Index s = 0; s <= n_steps; ++s) {
    for (Eigen::Index w = 0; w < nws; ++w) {
      const double x = speed * s * dt - m.wheelset_offsets()[w];
      for (int k = 0; k < 3; ++k) {
        const double om = 2 * M_PI / lam[k] * speed;
        const double arg = om * x / speed + ph[k];
        const double amps[3] = {amp_z, amp_theta, amp_y};
        const int base[3] = {ch_z, ch_theta, ch_y};
        for (int c = 0; c < 3; ++c) {
          const double A = amps[c] / (k + 1) * (c == 1 ? 1.0 + 0.2 * w : 1.0);
          E(s, 9 * w + base[c]) += A * std::sin(arg + c);
          E(s, 9 * w + base[c] + 1) += A * om * std::cos(arg + c);
          E(s, 9 * w + base[c] + 2) += -A * om * om * std::sin(arg + c);
        }
      }
    }
  }
  return E;
}

}  // namespace tbv_test
