// Coupled-solver benchmark: the time step of the fully coupled train-bridge solver against the
// plain bridge step (one ISI bridge pass) on the 3 x 32 m box girder of docs/method.md §5 with an
// 8-car ICE3-type train (motor, 6 trailers, motor; docs/method.md §3.1) filling the bridge.
// Argument: elements per span (10 = the stand-in model; 40 a refined one).
// Run with OPENBLAS_NUM_THREADS=1 OMP_THREAD_LIMIT=2 (README.md, Threading).
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "trainbridge/bridge/generators.hpp"
#include "trainbridge/bridge/newmark_integrator.hpp"
#include "trainbridge/coupling/coupled_solver.hpp"
#include "trainbridge/vehicle/car_models.hpp"

using namespace trainbridge;

namespace {

constexpr double speed = 300.0 / 3.6, dt = 1e-3;
constexpr int steps = 400;  // 33 m of travel with the bridge full of wheelsets

vehicle::CarParameters trailer() {  // docs/method.md §3.1 (R2), k1x / k2x as assumed there
  vehicle::CarParameters p;
  p.name = "ice3_trailer";
  p.m_c = 44000; p.J_cx = 1.0e5; p.J_cy = 2.7e6; p.J_cz = 2.7e6;
  p.m_t = 2400; p.J_tx = 1800; p.J_ty = 2200; p.J_tz = 2200;
  p.m_w = 2400; p.J_wx = 1100; p.J_wz = 1100;
  p.k1x = 1.0e7; p.k1y = 5.0e6; p.k1z = 7.0e5; p.c1z = 5.0e3;
  p.k2x = 2.8e5; p.k2y = 2.8e5; p.k2z = 3.0e5; p.c2y = 2.5e4; p.c2z = 6.0e3;
  p.b1 = 1.0; p.b2 = 0.95; p.l_c = 8.6875; p.l_t = 1.25; p.h1 = 0.8; p.h2 = 0.3; p.h3 = 0.14;
  p.b0 = 0.75; p.r0 = 0.46; p.length = 24.775; p.f22 = 1.0e7;
  return p;
}

vehicle::CarParameters motor() {
  vehicle::CarParameters p = trailer();
  p.name = "ice3_motor";
  p.m_c = 48000; p.J_cx = 1.15e5; p.m_t = 3200; p.J_tx = 3200; p.J_ty = 7200; p.J_tz = 6800;
  p.J_wx = 1200; p.J_wz = 1200; p.k1y = 3.0e6; p.k1z = 1.04e6; p.k2y = 2.4e5; p.k2z = 4.0e5; p.c2y = 3.0e4;
  p.k2x = 2.4e5;
  return p;
}

struct Scenario {
  std::shared_ptr<bridge::BridgeModel> model;
  std::vector<vehicle::VehicleIntegrator> vehicles;
  std::vector<std::string> labels;
  std::vector<double> position, irregularity, forces;
  std::vector<int> track_line;
  Index n_wheelsets = 0;
};

Scenario make_scenario(int elements_per_span) {
  Scenario s;
  bridge::BridgeSpec spec = bridge::make_girder(3, 32.0, elements_per_span, bridge::box_girder_section());
  spec.track_lines[0].eccentricity = 2.5;  // docs/method.md §5
  spec.track_lines[0].height = 1.64;
  spec.damping = {0.6, 2e-4};
  s.model = std::make_shared<bridge::BridgeModel>(spec);
  const vehicle::VehicleModel m = vehicle::four_axle_car(motor()), t = vehicle::four_axle_car(trailer());
  std::vector<double> offsets;
  double front = 0.0;
  for (int k = 0; k < 8; ++k) {
    const vehicle::VehicleModel& car = (k == 0 || k == 7) ? m : t;
    s.vehicles.emplace_back(car, speed, dt, NewmarkParameters{});
    s.labels.push_back("car " + std::to_string(k + 1));
    for (double o : car.wheelset_offsets()) offsets.push_back(front + o);
    front += car.length();
  }
  s.n_wheelsets = static_cast<Index>(offsets.size());
  const double front0 = 100.0;  // train front just past the bridge end: the bridge is full
  const Index ns = steps + 1, nw = s.n_wheelsets;
  s.position.resize(static_cast<std::size_t>(ns * nw));
  for (Index n = 0; n < ns; ++n)
    for (Index w = 0; w < nw; ++w)
      s.position[static_cast<std::size_t>(n * nw + w)] = front0 + speed * static_cast<double>(n) * dt - offsets[static_cast<std::size_t>(w)];
  s.irregularity.assign(static_cast<std::size_t>(ns * nw * 9), 0.0);
  s.track_line.assign(static_cast<std::size_t>(nw), 0);
  s.forces.assign(static_cast<std::size_t>(ns * nw * 4), 7e4);
  return s;
}

void BM_Coupled_Step(benchmark::State& state) {
  Scenario s = make_scenario(static_cast<int>(state.range(0)));
  bridge::BridgeIntegrator integ(s.model, dt, NewmarkParameters{});
  coupling::CoupledInputs in;
  in.n_samples = steps + 1;
  for (const auto& v : s.vehicles) in.vehicles.push_back(&v);
  in.labels = s.labels;
  in.position = s.position.data();
  in.track_line = s.track_line;
  in.irregularity = s.irregularity.data();
  std::vector<double> forces(s.forces.size());
  coupling::CoupledTiming timing;
  for (auto _ : state) {
    coupling::CoupledOutputs out;
    out.forces = forces.data();
    coupling::run_coupled(integ, in, out);
    timing = out.timing;
    benchmark::DoNotOptimize(forces.data());
  }
  state.counters["dofs"] = static_cast<double>(s.model->n_free());
  state.counters["wheelsets"] = static_cast<double>(s.n_wheelsets);
  state.counters["us_per_step"] = 1e6 * timing.total / steps;
  state.counters["us_vehicles"] = 1e6 * timing.vehicles / steps;
  state.counters["us_bridge"] = 1e6 * timing.bridge_step / steps;
  state.counters["us_coupling"] = 1e6 * timing.coupling / steps;  // incl. the cache fill of the first run
}

void BM_Bridge_Pass_Step(benchmark::State& state) {
  // The same bridge and contacts as one ISI bridge pass (given forces): the reference step cost.
  Scenario s = make_scenario(static_cast<int>(state.range(0)));
  bridge::BridgeIntegrator integ(s.model, dt, NewmarkParameters{});
  std::vector<double> speeds(s.position.size(), speed), motion(s.position.size() * 9);
  bridge::ContactLoads loads;
  loads.n_samples = steps + 1;
  loads.n_contacts = s.n_wheelsets;
  loads.track_line = s.track_line.data();
  loads.position = s.position.data();
  loads.speed = speeds.data();
  loads.forces = s.forces.data();
  double seconds = 0.0;
  for (auto _ : state) {
    bridge::PassOutputs out;
    out.contact_motion = motion.data();
    const auto t0 = coupling::Clock::now();
    integ.run_pass(loads, out);
    seconds = coupling::seconds_since(t0);
    benchmark::DoNotOptimize(motion.data());
  }
  state.counters["dofs"] = static_cast<double>(s.model->n_free());
  state.counters["us_per_step"] = 1e6 * seconds / steps;
}

}  // namespace

BENCHMARK(BM_Coupled_Step)->Arg(10)->Arg(40)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Bridge_Pass_Step)->Arg(10)->Arg(40)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
