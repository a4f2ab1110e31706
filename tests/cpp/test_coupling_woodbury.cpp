// The low-rank (Woodbury / Schur complement) coupled bridge step against a DIRECT dense solve of
// the monolithic step equations written out here from their definitions:
//   M a + (1+alpha)(C v + K u)_{n+1} - alpha (C v + K u)_n = (1+alpha) f_{n+1} - alpha f_n
//   u_{n+1} = u~ + beta dt^2 a,  v_{n+1} = v~ + gamma dt a                  (Newmark)
//   f_{n+1} = sum_i E_i Q_i (F_known_i + sum_j G_ij e_j(u, v, a)_{n+1})    (contact forces)
//   e_j = [N0 u, N0 v + V N1 u, N0 a + 2V N1 v + V^2 N2 u] per channel    (docs/conventions.md)
// with dense M, C, K from the model and a dense LU, i.e. an independent route to the same
// discrete solution; only the interpolation rows are shared (tested in test_bridge_element.cpp).
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "trainbridge/bridge/generators.hpp"
#include "trainbridge/coupling/contact_coupling.hpp"

namespace {

using namespace trainbridge;
using namespace trainbridge::bridge;
using namespace trainbridge::coupling;

struct Fixture {
  std::shared_ptr<BridgeModel> model;
  Matrix M, C, K;
  int n_contacts = 3;
  Matrix G;  // 12 x 27: one group of three contacts
  double V = 30.0, dt = 0.002;
  std::vector<double> start{0.3, -1.2, -2.9};
};

Fixture make_fixture(double scale_coupling) {
  Fixture fx;
  SectionProperties sec = box_girder_section();
  BridgeSpec spec = make_girder(2, 8.0, 6, sec);
  spec.track_lines[0].eccentricity = 1.5;  // roll and lateral channels couple with the vertical one
  spec.track_lines[0].height = 0.8;
  spec.damping = {0.6, 2e-4};
  fx.model = std::make_shared<BridgeModel>(spec);
  fx.M = Matrix(fx.model->mass());
  fx.K = Matrix(fx.model->stiffness());
  fx.C = Matrix(fx.model->damping());
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  fx.G.resize(12, 27);
  // Displacement, velocity and acceleration channels scaled like stiffness, damping and mass of a
  // heavy wheelset group, so that all three terms of W matter.
  const double unit[3] = {2e7, 1e5, 4e3};
  for (int r = 0; r < 12; ++r)
    for (int c = 0; c < 27; ++c) fx.G(r, c) = scale_coupling * unit[c % 3] * uni(rng);
  return fx;
}

// Dense 3 x n load map E_i^T and the 9 x n deck rows for one derivative level.
void dense_rows(const BridgeModel& model, double s, Matrix& E, Matrix N[3], double& b0, bool& on) {
  ContactInterpolation ci;
  interpolate_contact(model, 0, s, ci);
  const Index n = model.n_free();
  E.setZero(3, n);
  for (int d = 0; d < 3; ++d) N[d].setZero(3, n);
  on = ci.on_bridge;
  b0 = ci.half_gauge;
  if (!on) return;
  for (int j = 0; j < 12; ++j) {
    const int f = ci.free_dofs[j];
    if (f < 0) continue;
    for (int ch = 0; ch < 3; ++ch) {
      E(ch, f) += ci.rows[ch][0][j];
      for (int d = 0; d < 3; ++d) N[d](ch, f) += ci.rows[ch][d][j];
    }
  }
}

Matrix Qmap(double b0) {
  Matrix Q(3, 4);
  Q << -1, -1, 0, 0, -b0, b0, 0, 0, 0, 0, 1, 1;
  return Q;
}

struct DenseStep {
  Vector u, v, a;
  double condition = 0.0;
};

// The monolithic step solved directly.  f_n: total nodal load at t_n.
DenseStep dense_step(const Fixture& fx, const NewmarkParameters& p, const Vector& u0, const Vector& v0,
                     const Vector& a0, const Vector& f_n, const std::vector<double>& s_next,
                     const std::vector<double>& known_next) {
  const Index n = fx.model->n_free();
  const double al = p.alpha, be = p.beta, ga = p.gamma, dt = fx.dt, V = fx.V;
  const Vector ut = u0 + dt * v0 + dt * dt * (0.5 - be) * a0;
  const Vector vt = v0 + dt * (1 - ga) * a0;
  Matrix A = fx.M + (1 + al) * (ga * dt * fx.C + be * dt * dt * fx.K);
  Vector b = -(1 + al) * (fx.C * vt + fx.K * ut) + al * (fx.C * v0 + fx.K * u0) - al * f_n;
  // Deck excitation e_j = e0_j + W_j a for every contact (9 x n each), zero off the bridge.
  std::vector<Matrix> W(3), EQ(3);
  std::vector<Vector> e0(3);
  for (int j = 0; j < fx.n_contacts; ++j) {
    Matrix E, N[3];
    double b0;
    bool on;
    dense_rows(*fx.model, s_next[j], E, N, b0, on);
    W[j].setZero(9, n);
    e0[j].setZero(9);
    EQ[j] = E.transpose() * Qmap(b0);  // n x 4
    if (!on) continue;
    for (int ch = 0; ch < 3; ++ch) {
      W[j].row(3 * ch + 0) = be * dt * dt * N[0].row(ch);
      W[j].row(3 * ch + 1) = ga * dt * N[0].row(ch) + V * be * dt * dt * N[1].row(ch);
      W[j].row(3 * ch + 2) = N[0].row(ch) + 2 * V * ga * dt * N[1].row(ch) + V * V * be * dt * dt * N[2].row(ch);
      e0[j][3 * ch + 0] = N[0].row(ch).dot(ut);
      e0[j][3 * ch + 1] = N[0].row(ch).dot(vt) + V * N[1].row(ch).dot(ut);
      e0[j][3 * ch + 2] = 2 * V * N[1].row(ch).dot(vt) + V * V * N[2].row(ch).dot(ut);
    }
  }
  for (int i = 0; i < fx.n_contacts; ++i) {
    Vector F = Eigen::Map<const Vector>(&known_next[4 * i], 4);
    for (int j = 0; j < fx.n_contacts; ++j) {
      const Matrix Gij = fx.G.block(4 * i, 9 * j, 4, 9);
      F += Gij * e0[j];
      A -= (1 + al) * EQ[i] * Gij * W[j];
    }
    b += (1 + al) * EQ[i] * F;
  }
  DenseStep out;
  Eigen::FullPivLU<Matrix> lu(A);
  out.a = lu.solve(b);
  out.u = ut + be * dt * dt * out.a;
  out.v = vt + ga * dt * out.a;
  Eigen::JacobiSVD<Matrix> svd(A);
  out.condition = svd.singularValues()(0) / svd.singularValues()(svd.singularValues().size() - 1);
  return out;
}

Vector assemble_total(const Fixture& fx, const std::vector<double>& s, const std::vector<double>& F) {
  Vector f = Vector::Zero(fx.model->n_free());
  for (int j = 0; j < fx.n_contacts; ++j) {
    Matrix E, N[3];
    double b0;
    bool on;
    dense_rows(*fx.model, s[j], E, N, b0, on);
    if (on) f += E.transpose() * Qmap(b0) * Eigen::Map<const Vector>(&F[4 * j], 4);
  }
  return f;
}

// cache_slots < 0: no cap worth speaking of; otherwise room for that many node blocks (6 columns).
void run_against_dense(const NewmarkParameters& p, int cache_slots, int n_steps) {
  const Fixture fx = make_fixture(1.0);
  const std::size_t cache_bytes = cache_slots < 0 ? std::size_t(64) << 20
                                                  : static_cast<std::size_t>(cache_slots) * 6 * sizeof(double) *
                                                        static_cast<std::size_t>(fx.model->n_free());
  BridgeIntegrator integ(fx.model, fx.dt, p);
  ContactGroup g;
  g.first = 0;
  g.count = 3;
  g.step_coupling = &fx.G;
  g.initial_coupling = &fx.G;
  g.label = "test group";
  ContactCoupledBridge cb(integ, {0, 0, 0}, {g}, cache_bytes);
  std::vector<double> s(3), speed(3, fx.V), known(12), deck(27), total(12);
  const auto at = [&](int step) {
    for (int j = 0; j < 3; ++j) {
      s[j] = fx.start[j] + fx.V * step * fx.dt;
      // Known forces vary in time so that the HHT f_n term is exercised.
      known[4 * j + 0] = 7e4 + 1e4 * std::sin(0.3 * step + j);
      known[4 * j + 1] = 6e4 - 5e3 * std::cos(0.2 * step);
      known[4 * j + 2] = 3e3 * std::sin(0.1 * step);
      known[4 * j + 3] = 2e3;
    }
  };
  at(0);
  cb.initialize(s.data(), speed.data(), nullptr, known.data(), deck.data(), total.data());
  int compared = 0;
  double worst = 0.0;
  for (int step = 1; step <= n_steps; ++step) {
    const BridgeState before = integ.state();
    const Vector f_n = assemble_total(fx, s, total);
    at(step);
    cb.advance(step, s.data(), speed.data(), nullptr, known.data(), deck.data(), total.data());
    if (cb.contacts_on_bridge() == 0) continue;
    const DenseStep ref = dense_step(fx, p, before.u, before.v, before.a, f_n, s, known);
    // Two factorisations of the same matrix agree to about eps * cond; 100x margin for the
    // differing operation order (CHOLMOD + low-rank update vs dense LU).
    const double tol = 100.0 * 2.2e-16 * ref.condition;
    const double scale_a = ref.a.cwiseAbs().maxCoeff();
    const double err = (integ.state().a - ref.a).cwiseAbs().maxCoeff() / scale_a;
    worst = std::max(worst, err / tol);
    ASSERT_LT(err, tol) << "step " << step << ", cond " << ref.condition;
    ASSERT_LT((integ.state().u - ref.u).cwiseAbs().maxCoeff(), tol * ref.u.cwiseAbs().maxCoeff()) << "step " << step;
    ++compared;
  }
  EXPECT_GT(compared, n_steps / 2);  // the contacts really were on the bridge
  if (cache_slots == 0) {
    EXPECT_GT(cb.fallback_solves(), 0u);
  }
  if (cache_slots > 0) {
    EXPECT_LE(cb.cached_nodes(), static_cast<std::size_t>(cache_slots));
  }
  if (cache_slots > 0 && cache_slots < 2 * fx.n_contacts) {
    EXPECT_GT(cb.fallback_solves(), 0u);  // 3 elements need up to 6 nodes
  }
  ::testing::Test::RecordProperty("worst_error_over_tolerance", std::to_string(worst));
}

TEST(CouplingWoodbury, NewmarkStepEqualsDenseMonolithicSolve) {
  run_against_dense(NewmarkParameters{}, -1, 250);
}

TEST(CouplingWoodbury, FallbackPerStepSolvesEqualDenseSolve) {
  run_against_dense(NewmarkParameters{}, 0, 120);  // cache disabled: 3 solves per contact per step
}

TEST(CouplingWoodbury, LruEvictionAndMixedFallbackEqualDenseSolve) {
  // Three node slots for three contacts that walk through 12 elements: slots are evicted (least
  // recently used first) and a contact whose element's nodes find no free slot in its step falls
  // back to per-step solves.
  run_against_dense(NewmarkParameters{}, 3, 250);
}

TEST(CouplingWoodbury, HhtStepEqualsDenseMonolithicSolve) {
  NewmarkParameters p;
  p.alpha = -0.1;
  p.beta = (1 - p.alpha) * (1 - p.alpha) / 4;
  p.gamma = 0.5 - p.alpha;
  run_against_dense(p, -1, 200);
}

TEST(CouplingWoodbury, InitialAccelerationWithContactsOnTheBridge) {
  // t = 0, bridge at rest: M a0 = sum E Q (F + G e(a0)), e = [0, 0, N0 a0] per channel.
  const Fixture fx = make_fixture(1.0);
  BridgeIntegrator integ(fx.model, fx.dt, NewmarkParameters{});
  ContactGroup g;
  g.count = 3;
  g.step_coupling = &fx.G;
  g.initial_coupling = &fx.G;
  ContactCoupledBridge cb(integ, {0, 0, 0}, {g}, 1 << 20);
  std::vector<double> s{5.0, 3.3, 9.1}, speed(3, fx.V), known{8e4, 7e4, 1e3, 1e3, 8e4, 8e4, 0, 0, 6e4, 9e4, -2e3, 0},
      deck(27), total(12);
  cb.initialize(s.data(), speed.data(), nullptr, known.data(), deck.data(), total.data());
  const Index n = fx.model->n_free();
  Matrix A = fx.M;
  Vector b = Vector::Zero(n);
  for (int i = 0; i < 3; ++i) {
    Matrix Ei, Ni[3];
    double b0;
    bool on;
    dense_rows(*fx.model, s[i], Ei, Ni, b0, on);
    ASSERT_TRUE(on);
    const Matrix EQ = Ei.transpose() * Qmap(b0);
    b += EQ * Eigen::Map<const Vector>(&known[4 * i], 4);
    for (int j = 0; j < 3; ++j) {
      Matrix Ej, Nj[3];
      dense_rows(*fx.model, s[j], Ej, Nj, b0, on);
      Matrix Wj = Matrix::Zero(9, n);
      for (int ch = 0; ch < 3; ++ch) Wj.row(3 * ch + 2) = Nj[0].row(ch);
      A -= EQ * fx.G.block(4 * i, 9 * j, 4, 9) * Wj;
    }
  }
  const Vector a0 = A.fullPivLu().solve(b);
  Eigen::JacobiSVD<Matrix> svd(A);
  const double cond = svd.singularValues()(0) / svd.singularValues()(n - 1);
  const double tol = 100.0 * 2.2e-16 * cond;  // as above: two factorisations of one matrix
  EXPECT_LT((integ.state().a - a0).cwiseAbs().maxCoeff(), tol * a0.cwiseAbs().maxCoeff());
  EXPECT_EQ(integ.state().u.cwiseAbs().maxCoeff(), 0.0);  // the bridge starts at rest
}

TEST(CouplingWoodbury, SmallLuSolvesAndFlagsSingularity) {
  Matrix A(3, 3);
  A << 0, 2, 1, 1, 1, 0, 3, 0, 1;  // needs pivoting (zero leading entry)
  Matrix lu = A;
  std::vector<Index> piv(3);
  EXPECT_GT(lu_factor_in_place(lu, 3, piv), 0.1);
  Vector b(3);
  b << 1, 2, 3;
  Vector x = b;
  lu_solve_in_place(lu, 3, piv, x);
  EXPECT_LT((A * x - b).norm(), 1e-14);
  Matrix S(2, 2);
  S << 1, 2, 2, 4;  // rank 1
  std::vector<Index> p2(2);
  EXPECT_LT(lu_factor_in_place(S, 2, p2), 1e-14);
}

}  // namespace

namespace {

TEST(CouplingWoodbury, SharedElementCacheAcrossRunsGivesIdenticalSteps) {
  // The same run twice with one ElementSolveCache: the second run refills nothing (same number of
  // cached elements, no fallback) and reproduces the first bit for bit; a third run with a
  // private cache also agrees bit for bit (the cached numbers are the same solves).
  const Fixture fx = make_fixture(1.0);
  BridgeIntegrator integ(fx.model, fx.dt, NewmarkParameters{});
  ContactGroup g;
  g.count = 3;
  g.step_coupling = &fx.G;
  g.initial_coupling = &fx.G;
  auto cache = std::make_shared<ElementSolveCache>(integ, std::vector<int>{0}, std::size_t(64) << 20);
  const auto run = [&](std::shared_ptr<ElementSolveCache> c) {
    ContactCoupledBridge cb(integ, {0, 0, 0}, {g}, std::size_t(64) << 20, c);
    std::vector<double> s(3), speed(3, fx.V), known(12, 5e4), deck(27), total(12);
    const auto at = [&](int step) {
      for (int j = 0; j < 3; ++j) s[j] = fx.start[j] + fx.V * step * fx.dt;
    };
    at(0);
    cb.initialize(s.data(), speed.data(), nullptr, known.data(), deck.data(), total.data());
    for (int step = 1; step <= 200; ++step) {
      at(step);
      cb.advance(step, s.data(), speed.data(), nullptr, known.data(), deck.data(), total.data());
    }
    EXPECT_EQ(cb.fallback_solves(), 0u);
    return integ.state().a;
  };
  const Vector first = run(cache);
  const std::size_t filled = cache->cached_nodes();
  EXPECT_GT(filled, 3u);
  const Vector second = run(cache);
  EXPECT_EQ(cache->cached_nodes(), filled);
  EXPECT_EQ((second - first).cwiseAbs().maxCoeff(), 0.0);
  const Vector fresh = run(nullptr);
  EXPECT_EQ((fresh - first).cwiseAbs().maxCoeff(), 0.0);
  BridgeIntegrator other(fx.model, fx.dt, NewmarkParameters{});
  EXPECT_THROW(ContactCoupledBridge(other, {0, 0, 0}, {g}, 0, cache), InputError);  // another factor
}

}  // namespace
