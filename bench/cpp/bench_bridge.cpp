// Bridge subsystem benchmarks: assembly, factorisation, one Newmark step and the bare solve on
// the same factor, for girders and 3D ladder frames of about 1e3 ... 1e6 DOFs.
// Run with OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=2 (README.md, Threading); bench/run_benchmarks.py
// sets them.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <random>

#include "trainbridge/bridge/generators.hpp"
#include "trainbridge/bridge/newmark_integrator.hpp"
#include "trainbridge/bridge/sparse_solver.hpp"

using namespace trainbridge;
using namespace trainbridge::bridge;

namespace {

// Simply supported 32 m spans of 32 elements: ~192 free DOFs per span.
int spans_for(int64_t dofs) { return std::max<int64_t>(1, dofs / 192); }

BridgeSpec spec_for(int kind, int64_t dofs) {
  if (kind == 0) return make_girder(spans_for(dofs), 32.0, 32, box_girder_section());
  SectionProperties cross = box_girder_section();
  cross.A = 0.6, cross.Iy = 0.08, cross.Iz = 0.2, cross.J = 0.05, cross.name = "cross beam";
  return make_ladder_frame(std::max<int64_t>(1, dofs / 384), 32.0, 32, 2.5, box_girder_section(), cross);
}

std::shared_ptr<BridgeModel> model_for(int kind, int64_t dofs) {
  static std::map<std::pair<int, int64_t>, std::shared_ptr<BridgeModel>> cache;
  auto& m = cache[{kind, dofs}];
  if (!m) m = std::make_shared<BridgeModel>(spec_for(kind, dofs));
  return m;
}

void add_counters(benchmark::State& state, const BridgeModel& model) {
  state.counters["dofs"] = static_cast<double>(model.n_free());
  state.counters["nnz_K"] = static_cast<double>(model.stiffness().nonZeros());
}

void BM_Bridge_Assembly(benchmark::State& state) {
  const BridgeSpec spec = spec_for(static_cast<int>(state.range(0)), state.range(1));
  for (auto _ : state) {
    BridgeModel model(spec);
    benchmark::DoNotOptimize(model.stiffness().nonZeros());
  }
  add_counters(state, *model_for(static_cast<int>(state.range(0)), state.range(1)));
}

void BM_Bridge_Factorize(benchmark::State& state) {
  auto model = model_for(static_cast<int>(state.range(0)), state.range(1));
  for (auto _ : state) {
    BridgeIntegrator integ(model, 1e-3, NewmarkParameters{});  // builds S, analyses, factorises
    benchmark::DoNotOptimize(integ.dt());
  }
  add_counters(state, *model);
}

struct StepFixture {
  std::shared_ptr<BridgeModel> model;
  std::unique_ptr<BridgeIntegrator> integ;
  Vector f, b, x;
};

StepFixture& step_fixture(int kind, int64_t dofs) {
  static std::map<std::pair<int, int64_t>, StepFixture> cache;
  auto& fx = cache[{kind, dofs}];
  if (!fx.integ) {
    fx.model = model_for(kind, dofs);
    fx.integ = std::make_unique<BridgeIntegrator>(fx.model, 1e-3, NewmarkParameters{});
    fx.f = Vector::Zero(fx.model->n_free());
    for (Index i = 0; i < fx.f.size(); i += 97) fx.f[i] = 1e5;  // a few loaded DOFs, as under wheels
    fx.b = Vector::Random(fx.model->n_free());
    fx.x = Vector::Zero(fx.model->n_free());
  }
  return fx;
}

void BM_Bridge_Step(benchmark::State& state) {
  auto& fx = step_fixture(static_cast<int>(state.range(0)), state.range(1));
  fx.integ->reset();
  for (auto _ : state) fx.integ->step(fx.f, fx.f);
  add_counters(state, *fx.model);
}

// A whole pass: 32 wheelsets (an 8-car train) moving over the girder at 300 km/h, deck motion
// under every wheel recorded; reported per step, including load distribution and outputs.
void run_passes(benchmark::State& state, StepFixture& fx) {
  const Index nc = 32, ns = 200;
  std::vector<int> lines(nc, 0);
  std::vector<double> position(ns * nc), speed(ns * nc, 300 / 3.6), forces(ns * nc * 4, 7.0e4), motion(ns * nc * 9);
  std::fill(forces.begin(), forces.begin() + nc * 4, 0.0);  // the loads appear after t = 0 (as in a crossing)
  for (Index n = 0; n < ns; ++n)
    for (Index c = 0; c < nc; ++c) position[n * nc + c] = 10.0 + (300 / 3.6) * 1e-3 * n - 3.0 * c;
  ContactLoads loads;
  loads.n_samples = ns;
  loads.n_contacts = nc;
  loads.track_line = lines.data();
  loads.position = position.data();
  loads.speed = speed.data();
  loads.forces = forces.data();
  PassOutputs out;
  out.contact_motion = motion.data();
  for (auto _ : state) fx.integ->run_pass(loads, out);
  state.counters["steps"] = static_cast<double>(ns - 1);  // time per step = time / steps
  add_counters(state, *fx.model);
}

void BM_Bridge_PassStep(benchmark::State& state) {
  run_passes(state, step_fixture(static_cast<int>(state.range(0)), state.range(1)));
}

// One 32 m span of range(0) elements (the fine-mesh accuracy case of bench/python/bench_fine_mesh.py):
// the pass with the stiffness correction (range(1) = 1, the default) or without it (0, the step
// before the correction), and the bare solve on the same factor; run them interleaved.
StepFixture& fine_fixture(int64_t elements) {
  static std::map<int64_t, StepFixture> cache;
  auto& fx = cache[elements];
  if (!fx.integ) {
    fx.model = std::make_shared<BridgeModel>(make_girder(1, 32.0, static_cast<int>(elements), box_girder_section()));
    fx.integ = std::make_unique<BridgeIntegrator>(fx.model, 1e-3, NewmarkParameters{});
    fx.b = Vector::Random(fx.model->n_free());
    fx.x = Vector::Zero(fx.model->n_free());
  }
  return fx;
}

void BM_FineMesh_PassStep(benchmark::State& state) {
  auto& fx = fine_fixture(state.range(0));
  fx.integ->set_stiffness_correction(state.range(1) != 0);
  run_passes(state, fx);
  fx.integ->set_stiffness_correction(true);
  state.counters["correction_entries"] = static_cast<double>(fx.integ->stiffness_correction_entries());
}

void BM_FineMesh_CholmodSolve2(benchmark::State& state) {
  auto& fx = fine_fixture(state.range(0));
  auto* cholmod = dynamic_cast<CholmodSolver*>(&fx.integ->permuted_solver());
  for (auto _ : state) {
    cholmod->solve_with_cholmod(fx.b, fx.x);
    benchmark::DoNotOptimize(fx.x.data());
  }
  add_counters(state, *fx.model);
}

// A standard CHOLMOD solve with S in the model numbering (permutation in, solve, permutation out).
void BM_Bridge_Solve(benchmark::State& state) {
  auto& fx = step_fixture(static_cast<int>(state.range(0)), state.range(1));
  for (auto _ : state) {
    fx.integ->solver().solve(fx.b, fx.x);
    benchmark::DoNotOptimize(fx.x.data());
  }
  add_counters(state, *fx.model);
  auto* cholmod = dynamic_cast<CholmodSolver*>(&fx.integ->permuted_solver());
  state.counters["supernodal"] = cholmod && cholmod->is_supernodal() ? 1.0 : 0.0;
}

// The bare cholmod_solve2 on the very factor the step uses (of P S P^T, natural order): the floor
// the step is measured against.
void BM_Bridge_CholmodSolve2(benchmark::State& state) {
  auto& fx = step_fixture(static_cast<int>(state.range(0)), state.range(1));
  auto* cholmod = dynamic_cast<CholmodSolver*>(&fx.integ->permuted_solver());
  for (auto _ : state) {
    cholmod->solve_with_cholmod(fx.b, fx.x);
    benchmark::DoNotOptimize(fx.x.data());
  }
  add_counters(state, *fx.model);
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int kind : {0, 1})
    for (int64_t dofs : {1000, 10000, 100000, 1000000}) b->Args({kind, dofs});
  b->ArgNames({"frame", "dofs"})->Unit(benchmark::kMillisecond)->UseRealTime();
}

}  // namespace

BENCHMARK(BM_Bridge_Assembly)->Apply(sizes);
BENCHMARK(BM_Bridge_Factorize)->Apply(sizes);
BENCHMARK(BM_Bridge_Step)->Apply(sizes);
BENCHMARK(BM_Bridge_PassStep)->Apply(sizes);
BENCHMARK(BM_Bridge_Solve)->Apply(sizes);
BENCHMARK(BM_Bridge_CholmodSolve2)->Apply(sizes);
BENCHMARK(BM_FineMesh_PassStep)
    ->ArgsProduct({{400, 4000, 40000}, {0, 1}})
    ->ArgNames({"elements", "correction"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK(BM_FineMesh_CholmodSolve2)->ArgsProduct({{400, 4000, 40000}})->ArgNames({"elements"})->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK_MAIN();
