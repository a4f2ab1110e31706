// The fully coupled solver (coupling::run_coupled) against an independent monolithic solution
// written here: the modal equations of a simply supported Euler-Bernoulli beam (exact sine modes)
// together with the vehicle, integrated as ONE system by a dense Newmark step.  Cases: the Biggs
// (1964, p. 322) / Yang & Yau (1997) sprung mass, and its moving-mass limit (the mass rides the
// rail: an unsprung mass, with the convective terms of the deck acceleration under a moving point).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include <Eigen/Dense>

#include "trainbridge/bridge/generators.hpp"
#include "trainbridge/bridge/newmark_integrator.hpp"
#include "trainbridge/coupling/coupled_solver.hpp"
#include "trainbridge/vehicle/car_models.hpp"

namespace {

using namespace trainbridge;

// Biggs (1964) / Yang & Yau (1997): L = 25 m, E = 2.87 GPa, I = 2.90 m^4, mu = 2303 kg/m,
// v = 100 km/h; the vehicle's mass and spring per case.
constexpr double L = 25.0, E = 2.87e9, I = 2.90, mu = 2303.0, V = 100.0 / 3.6, g = 9.81;

struct Histories {
  std::vector<double> w_mid, z;  // midspan deflection and vehicle displacement, both + down [m]
};

// The monolithic reference: y = [q_1 .. q_N, z], beam w = sum q_n sin(n pi x / L) (+ down), a mass
// m_u riding the rail at x = V t and a mass m_v on a spring k_v above it (z + down from its static
// equilibrium on rigid ground).  With phi = phi(V t), phi' and phi'' its x derivatives:
//   (mu L / 2)(q'' + w_n^2 q) = phi f_c,  f_c = m_u (g - w_c'') + m_v g + k_v (z - w_c),
//   m_v z'' + k_v (z - w_c) = 0,          w_c'' = phi.q'' + 2 V phi'.q' + V^2 phi''.q.
// Average-acceleration Newmark with the matrices of t_{n+1} (Newmark 1959).
// inertia = false: m_u as a moving force m_u g only (no inertia), the limit the mass is checked against.
Histories modal_reference(double m_u, double m_v, double k_v, double dt, int n_steps, int n_modes,
                          bool inertia = true) {
  const int n = n_modes + 1;
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n), v = u, a = u;
  Histories h;
  const auto record = [&]() {
    double w = 0.0;
    for (int j = 0; j < n_modes; ++j) w += u[j] * std::sin((j + 1) * M_PI * 0.5);
    h.w_mid.push_back(w);
    h.z.push_back(u[n_modes]);
  };
  const auto matrices = [&](double t, Eigen::MatrixXd& M, Eigen::MatrixXd& C, Eigen::MatrixXd& K,
                            Eigen::VectorXd& f) {
    const double x = V * t;
    const bool on = x >= 0.0 && x <= L;
    Eigen::VectorXd phi(n_modes), dphi(n_modes), ddphi(n_modes);
    for (int j = 0; j < n_modes; ++j) {
      const double kx = (j + 1) * M_PI / L;
      phi[j] = on ? std::sin(kx * x) : 0.0;
      dphi[j] = on ? kx * std::cos(kx * x) : 0.0;
      ddphi[j] = on ? -kx * kx * std::sin(kx * x) : 0.0;
    }
    M.setZero(n, n);
    C.setZero(n, n);
    K.setZero(n, n);
    f.setZero(n);
    for (int j = 0; j < n_modes; ++j) {
      const double kx = (j + 1) * M_PI / L;
      M(j, j) = mu * L / 2;
      K(j, j) = mu * L / 2 * kx * kx * kx * kx * E * I / mu;
    }
    auto Mq = M.topLeftCorner(n_modes, n_modes);
    auto Cq = C.topLeftCorner(n_modes, n_modes);
    auto Kq = K.topLeftCorner(n_modes, n_modes);
    const double mi = inertia ? m_u : 0.0;
    Mq += mi * phi * phi.transpose();
    Cq += 2.0 * mi * V * phi * dphi.transpose();
    Kq += mi * V * V * phi * ddphi.transpose() + k_v * phi * phi.transpose();
    K.topRightCorner(n_modes, 1) = -k_v * phi;
    K.bottomLeftCorner(1, n_modes) = -k_v * phi.transpose();
    K(n_modes, n_modes) = k_v;
    M(n_modes, n_modes) = m_v;
    f.head(n_modes) = (m_u + m_v) * g * phi;
  };
  Eigen::MatrixXd M, C, K;
  Eigen::VectorXd f;
  matrices(0.0, M, C, K, f);
  a = M.ldlt().solve(f - K * u - C * v);  // zero: the load enters on the support
  record();
  const double beta = 0.25, gamma = 0.5;
  for (int s = 1; s <= n_steps; ++s) {
    matrices(s * dt, M, C, K, f);
    const Eigen::VectorXd up = u + dt * v + (0.5 - beta) * dt * dt * a, vp = v + (1 - gamma) * dt * a;
    a = (M + gamma * dt * C + beta * dt * dt * K).partialPivLu().solve(f - C * vp - K * up);
    u = up + beta * dt * dt * a;
    v = vp + gamma * dt * a;
    record();
  }
  return h;
}

// The same crossing by run_coupled on a 40-element FE beam.
Histories coupled_run(double m_u, double m_v, double k_v, double dt, int n_steps, int* mid_node) {
  bridge::SectionProperties section;
  section.E = E;
  section.G = E / 2.5;  // nu = 0.25; torsion and lateral bending are not excited by a centred load
  section.rho = 1000.0;
  section.A = mu / section.rho;
  section.Iy = I;
  section.Iz = 10 * I;
  section.J = I;
  auto model = std::make_shared<bridge::BridgeModel>(bridge::make_girder(1, L, 40, section));
  int mid = -1;
  for (int k = 0; k < model->n_nodes(); ++k)
    if (std::abs(model->node_coordinates()[k][0] - 0.5 * L) < 1e-9) mid = k;
  *mid_node = mid;
  bridge::BridgeIntegrator bridge(model, dt, NewmarkParameters{});
  vehicle::SprungMassParameters p;
  p.offsets = {0.0};
  p.sprung_mass = {m_v};
  p.stiffness = {k_v};
  p.damping = {0.0};
  p.unsprung_mass = {m_u};
  const vehicle::VehicleIntegrator vi(vehicle::sprung_masses(p), V, dt, NewmarkParameters{});
  const Index ns = n_steps + 1;
  std::vector<double> position(ns), irregularity(9 * ns, 0.0), node_u(6 * ns);
  for (Index s = 0; s < ns; ++s) position[s] = V * dt * s;
  coupling::CoupledInputs in;
  in.n_samples = ns;
  in.vehicles = {&vi};
  in.labels = {"vehicle 1"};
  in.position = position.data();
  in.track_line = {0};
  in.irregularity = irregularity.data();
  coupling::CoupledOutputs out;
  std::vector<double> vu(ns), vv(ns), va(ns);
  out.vehicle_u = {vu.data()};
  out.vehicle_v = {vv.data()};
  out.vehicle_a = {va.data()};
  out.record_nodes = {mid};
  out.node_displacement = node_u.data();
  coupling::run_coupled(bridge, in, out);
  Histories h;
  for (Index s = 0; s < ns; ++s) {
    h.w_mid.push_back(-node_u[6 * s + 2]);  // uz is up
    h.z.push_back(-vu[s]);                   // the vehicle's vertical DOF is up
  }
  return h;
}

double max_abs(const std::vector<double>& x) {
  double m = 0.0;
  for (double v : x) m = std::max(m, std::abs(v));
  return m;
}

double max_diff(const std::vector<double>& x, const std::vector<double>& y) {
  double m = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) m = std::max(m, std::abs(x[i] - y[i]));
  return m;
}

}  // namespace

TEST(CoupledSolver, BiggsSprungMassMatchesTheMonolithicModalNewmark) {
  // Same dt and Newmark rule on both sides; the difference is the discretisation, 40 cubic
  // elements vs 10 exact sine modes: the modes above 10 carry < 1e-4 of a midspan deflection
  // (static series ~ 1/n^4), the FE frequencies of the first modes are within 1e-5.  Tolerances:
  // 0.5 % of the peak deflection and 1 % of the peak vehicle displacement, far above those, far
  // below what a lag of 2 steps (~1.5 %) or a missing coupling term (the vehicle response is 30 %
  // of the static sag) would give.
  const double dt = 5e-4;
  const int n_steps = static_cast<int>(std::lround(L / V / dt));
  int mid = -1;
  const Histories fe = coupled_run(0.0, 5750.0, 1.595e6, dt, n_steps, &mid);
  ASSERT_GE(mid, 0);
  const Histories ref = modal_reference(0.0, 5750.0, 1.595e6, dt, n_steps, 10);
  ASSERT_EQ(fe.w_mid.size(), ref.w_mid.size());
  EXPECT_LE(max_diff(fe.w_mid, ref.w_mid), 0.005 * max_abs(ref.w_mid));
  EXPECT_LE(max_diff(fe.z, ref.z), 0.01 * max_abs(ref.z));
  // the published peak midspan deflection of the case, 2.4 mm (Yang & Yau 1997, Fig. 3): 2 %
  // (read off a figure)
  EXPECT_NEAR(max_abs(ref.w_mid), 2.4e-3, 0.02 * 2.4e-3);
}

TEST(CoupledSolver, MovingMassLimitMatchesTheMonolithicModalNewmark) {
  // The mass rides the rail (an unsprung mass; a 1 kg sprung mass on a soft spring, which the
  // vehicle model needs, is in the reference too): the coupled solver's implicit contact
  // coupling carries the mass's inertia, including the convective terms 2 V w' and V^2 w'' of
  // the deck acceleration under the moving contact.  Tolerance as the sprung case (0.5 % of the
  // peak deflection); the same load as a moving force (no inertia) must be further off than that,
  // so that the check sees the mass.
  const double dt = 5e-4, m = 5750.0;
  const int n_steps = static_cast<int>(std::lround(L / V / dt));
  int mid = -1;
  const Histories fe = coupled_run(m, 1.0, 1e3, dt, n_steps, &mid);
  const Histories ref = modal_reference(m, 1.0, 1e3, dt, n_steps, 10);
  EXPECT_LE(max_diff(fe.w_mid, ref.w_mid), 0.005 * max_abs(ref.w_mid));
  const Histories force = modal_reference(m, 1.0, 1e3, dt, n_steps, 10, false);
  EXPECT_GT(max_diff(force.w_mid, ref.w_mid), 0.01 * max_abs(ref.w_mid));
}
