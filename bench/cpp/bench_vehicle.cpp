// Vehicle subsystem: one whole-run vehicle pass and a 16-car train pass, serial and parallel.
// Run: build/cpp-vehicle/bench/cpp/bench_vehicle --benchmark_min_time=0.5
// (environment OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=2, idle machine; see bench/README.md).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "trainbridge/vehicle/car_models.hpp"
#include "trainbridge/vehicle/vehicle_integrator.hpp"

using namespace trainbridge;
using namespace trainbridge::vehicle;

namespace {

CarParameters ice3(bool motor) {  // docs/method.md §3.1, R2 (k1x, k2x, f22 assumed as in the library)
  CarParameters p;
  p.name = motor ? "ice3_motor" : "ice3_trailer";
  p.m_c = motor ? 48000 : 44000; p.J_cx = motor ? 1.15e5 : 1.0e5; p.J_cy = 2.7e6; p.J_cz = 2.7e6;
  p.m_t = motor ? 3200 : 2400; p.J_tx = motor ? 3200 : 1800; p.J_ty = motor ? 7200 : 2200;
  p.J_tz = motor ? 6800 : 2200; p.m_w = 2400; p.J_wx = motor ? 1200 : 1100; p.J_wz = p.J_wx;
  p.k1x = 1e7; p.k1y = motor ? 3e6 : 5e6; p.k1z = motor ? 1.04e6 : 7e5; p.c1z = 5e3;
  p.k2y = motor ? 2.4e5 : 2.8e5; p.k2x = p.k2y; p.k2z = motor ? 4e5 : 3e5;
  p.c2y = motor ? 3e4 : 2.5e4; p.c2z = 6e3;
  p.b1 = 1.0; p.b2 = 0.95; p.l_c = 8.6875; p.l_t = 1.25; p.h1 = 0.8; p.h2 = 0.3; p.h3 = 0.14;
  p.length = 24.775; p.f22 = 1e7;
  return p;
}

RowMatrix excitation(const VehicleModel& m, double V, double dt, Index n_steps, double shift) {
  RowMatrix E = RowMatrix::Zero(n_steps + 1, 9 * m.n_wheelsets());
  const Vector off = m.wheelset_offsets();
  for (Index s = 0; s <= n_steps; ++s)
    for (Index w = 0; w < m.n_wheelsets(); ++w) {
      const double x = V * s * dt - off[w] - shift;
      for (int c = 0; c < 3; ++c) {
        const double k = 2 * M_PI / (11.0 + 7.0 * c), om = k * V, A = 1e-3;
        E(s, 9 * w + 3 * c) = A * std::sin(k * x);
        E(s, 9 * w + 3 * c + 1) = A * om * std::cos(k * x);
        E(s, 9 * w + 3 * c + 2) = -A * om * om * std::sin(k * x);
      }
    }
  return E;
}

constexpr double V = 300.0 / 3.6, dt = 1e-3;

void BM_Vehicle_Setup(benchmark::State& state) {
  const VehicleModel m = four_axle_car(ice3(true));
  for (auto _ : state) {
    VehicleIntegrator integ(m, V, dt, NewmarkParameters{});
    benchmark::DoNotOptimize(&integ);
  }
}
BENCHMARK(BM_Vehicle_Setup)->Unit(benchmark::kMicrosecond);

// One 19-DOF car over n steps, with the DOF histories kept (as the ISI driver's default).
void BM_Vehicle_Pass(benchmark::State& state) {
  CarParameters p = ice3(true);
  p.wheelset_yaw = state.range(1) != 0;
  p.f11 = 1e7;
  p.conicity = 0.05;  // linear critical speed 360 km/h (no yaw dampers in the data set)
  const VehicleModel m = four_axle_car(p);
  const Index n = state.range(0);
  const VehicleIntegrator integ(m, V, dt, NewmarkParameters{});
  const RowMatrix E = excitation(m, V, dt, n, 0.0);
  for (auto _ : state) {
    VehicleResponse r = integ.run(E);
    benchmark::DoNotOptimize(r.forces.data());
  }
  state.counters["dofs"] = static_cast<double>(m.n_dofs());
  state.counters["steps/s"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Vehicle_Pass)->Args({10000, 0})->Args({10000, 1})->Args({100000, 0})->Unit(benchmark::kMillisecond);

// 16-car ICE3-type train (motor cars at the ends of each 8-car unit), 10^4 steps, threads = arg.
void BM_Vehicle_Train16(benchmark::State& state) {
  const VehicleIntegrator motor(four_axle_car(ice3(true)), V, dt, NewmarkParameters{});
  const VehicleIntegrator trailer(four_axle_car(ice3(false)), V, dt, NewmarkParameters{});
  const Index n = 10000;
  std::vector<RowMatrix> E;
  std::vector<TrainJob> jobs(16);
  for (int k = 0; k < 16; ++k) {
    const bool is_motor = (k % 8 == 0) || (k % 8 == 7);
    jobs[k].integrator = is_motor ? &motor : &trailer;
    E.push_back(excitation(jobs[k].integrator->model(), V, dt, n, 24.775 * k));
  }
  for (int k = 0; k < 16; ++k)
    new (&jobs[k].excitation) ConstStridedMap(E[k].data(), E[k].rows(), E[k].cols(), Eigen::OuterStride<>(E[k].cols()));
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
    auto r = run_train(jobs, threads);
    benchmark::DoNotOptimize(r.data());
  }
  state.counters["threads"] = threads;
}
BENCHMARK(BM_Vehicle_Train16)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
