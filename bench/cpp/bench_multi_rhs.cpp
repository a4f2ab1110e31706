// Does the FE moving-force path gain from batching speeds? A pass at k speeds on one factor
// would solve k right-hand sides per step (one per speed) instead of one. This measures, on the
// Newmark iteration matrix S = M + gamma dt C + beta dt^2 K of girders of growing size, one
// CHOLMOD solve with k columns against k solves of one column (per column, in microseconds).
//
// Run: build/cpp/bench/cpp/bench_multi_rhs --benchmark_min_time=0.2
#include <benchmark/benchmark.h>

#include <Eigen/CholmodSupport>
#include <map>
#include <memory>

#include "trainbridge/bridge/generators.hpp"
#include "trainbridge/bridge/newmark_integrator.hpp"
#include "trainbridge/bridge/sparse_solver.hpp"

using namespace trainbridge;
using namespace trainbridge::bridge;

namespace {

// Simply supported spans of 20 m with 20 elements (the HSLM deck) and 32 m box girders.
std::shared_ptr<BridgeModel> model_for(int64_t spans) {
  static std::map<int64_t, std::shared_ptr<BridgeModel>> cache;
  auto& m = cache[spans];
  if (!m) m = std::make_shared<BridgeModel>(make_girder(static_cast<int>(spans), 20.0, 20, box_girder_section()));
  return m;
}

struct Fixture {
  std::shared_ptr<BridgeModel> model;
  Eigen::CholmodDecomposition<SparseMatrix, Eigen::Lower> chol;
  CholmodSolver step_solver;  // the integrator's solver: cholmod_solve2 with reused workspace
};

Fixture& fixture(int64_t spans) {
  static std::map<int64_t, std::unique_ptr<Fixture>> cache;
  auto& f = cache[spans];
  if (!f) {
    f = std::make_unique<Fixture>();
    f->model = model_for(spans);
    const double dt = 1e-3, beta = 0.25, gamma = 0.5;
    const SparseMatrix S = f->model->mass() + (gamma * dt) * f->model->damping() + (beta * dt * dt) * f->model->stiffness();
    f->chol.compute(S);
    f->step_solver.analyze(S);
    f->step_solver.factorize(S);
  }
  return *f;
}

// k right-hand sides in one CHOLMOD call
void BM_Solve_Batched(benchmark::State& state) {
  auto& f = fixture(state.range(0));
  const Index n = f.model->n_free(), k = state.range(1);
  const Matrix B = Matrix::Random(n, k);
  Matrix X(n, k);
  for (auto _ : state) {
    X = f.chol.solve(B);
    benchmark::DoNotOptimize(X.data());
  }
  state.counters["dofs"] = static_cast<double>(n);
  state.counters["us_per_rhs"] = benchmark::Counter(static_cast<double>(k) * state.iterations(),
                                                    benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// the same k right-hand sides one column at a time
void BM_Solve_OneByOne(benchmark::State& state) {
  auto& f = fixture(state.range(0));
  const Index n = f.model->n_free(), k = state.range(1);
  const Matrix B = Matrix::Random(n, k);
  Matrix X(n, k);
  Vector x(n);
  for (auto _ : state) {
    for (Index c = 0; c < k; ++c) {
      x = f.chol.solve(B.col(c));
      X.col(c) = x;
    }
    benchmark::DoNotOptimize(X.data());
  }
  state.counters["dofs"] = static_cast<double>(n);
  state.counters["us_per_rhs"] = benchmark::Counter(static_cast<double>(k) * state.iterations(),
                                                    benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

// the same k right-hand sides one column at a time as a pass solves them (cholmod_solve2, reused
// workspace, no allocation): the fair single-column baseline
void BM_Solve_OneByOneSolve2(benchmark::State& state) {
  auto& f = fixture(state.range(0));
  const Index n = f.model->n_free(), k = state.range(1);
  const Matrix B = Matrix::Random(n, k);
  Matrix X(n, k);
  Vector b(n), x(n);
  for (auto _ : state) {
    for (Index c = 0; c < k; ++c) {
      b = B.col(c);
      f.step_solver.solve_with_cholmod(b, x);
      X.col(c) = x;
    }
    benchmark::DoNotOptimize(X.data());
  }
  state.counters["dofs"] = static_cast<double>(n);
  state.counters["us_per_rhs"] = benchmark::Counter(static_cast<double>(k) * state.iterations(),
                                                    benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int64_t spans : {2, 20, 200})
    for (int64_t k : {1, 4, 16, 101}) b->Args({spans, k});
  b->ArgNames({"spans", "k"})->Unit(benchmark::kMicrosecond)->UseRealTime();
}

}  // namespace

BENCHMARK(BM_Solve_OneByOne)->Apply(sizes);
BENCHMARK(BM_Solve_OneByOneSolve2)->Apply(sizes);
BENCHMARK(BM_Solve_Batched)->Apply(sizes);
BENCHMARK_MAIN();
