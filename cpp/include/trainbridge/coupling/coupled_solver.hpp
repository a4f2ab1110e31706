#pragma once
// Fully coupled (monolithic) train-bridge reference solver and the moving-mass bridge pass.
//
// run_coupled: the vehicles and the bridge are advanced TOGETHER in every time step, on the same
// grid, with the same models and the same Newmark/HHT parameters as the inter-system iteration
// (ISI).  Each vehicle's Newmark step makes its wheel forces affine in its rail excitation,
//     F_{n+1} = F_c + G e_{n+1},  G = (1+alpha)(beta dt^2 F_u + gamma dt F_v) S_v^-1 X + F_e,
// (constant per vehicle, speed and dt); ContactCoupledBridge then solves the bridge step with
// those forces implicitly on the one bridge factor.  The result is the fixed point the ISI
// converges to (vehicle pass and bridge pass of the ISI reproduce it to rounding), which makes it
// the reference for ISI convergence tests, and is itself a usable solver (no iteration).
//
// run_moving_mass_pass: a bridge pass (as BridgeIntegrator::run_pass) in which every contact
// carries, besides its given force history, forces linear in the deck motion at the contact:
//     F_total = F_given + M_c d'' + C_c d' + K_c d,     d = (z, theta, y) at the contact,
// M_c, C_c, K_c: 4 x 3 per contact (rows P_left, P_right, H_left, H_right, the wheel on the rail,
// P positive down).  A wheelset of mass m and roll inertia J following the deck has
// M_c = [[m/2, J/(2 b0), 0], [m/2, -J/(2 b0), 0], [0, 0, 0], [0, 0, 0]] (its inertia force adds to
// the wheel load when the deck accelerates upwards).  Solved implicitly per step.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "trainbridge/bridge/newmark_integrator.hpp"
#include "trainbridge/coupling/contact_coupling.hpp"
#include "trainbridge/vehicle/vehicle_integrator.hpp"

namespace trainbridge::coupling {

inline constexpr std::size_t default_cache_bytes = std::size_t(512) << 20;  // 512 MiB of element solves

struct CoupledTiming {
  double vehicles = 0.0;     // vehicle predictor and corrector steps [s]
  double bridge_step = 0.0;  // trial bridge steps (load assembly + BridgeIntegrator::step)
  double coupling = 0.0;     // element solves, interface system, state correction
  double outputs = 0.0;      // deck motion, recorded nodes
  double total = 0.0;
};

struct CoupledInputs {
  Index n_samples = 0;                                     // n_steps + 1
  std::vector<const vehicle::VehicleIntegrator*> vehicles;  // one per vehicle, in train order
  std::vector<std::string> labels;                         // how errors name each vehicle
  // [n_samples][n_wheelsets_total] track abscissa of each wheelset [m]; it must advance at the
  // vehicles' speed (the vehicle equations are built for it).
  const double* position = nullptr;
  std::vector<int> track_line;         // [n_wheelsets_total]
  const double* irregularity = nullptr;  // [n_samples][n_wheelsets_total][9] rail excitation from the track
  // A speed that changes (null: the vehicles' one constant speed): [n_samples][n_wheelsets_total]
  // d position / dt and its rate, signed along the abscissa.  The vehicles then follow the speed of
  // their first wheelset (their creep terms ~ 1/V rebuilt per step, as VehicleIntegrator with
  // PassOptions::speeds) and the deck kinematics at each contact take both.
  const double* speed = nullptr;
  const double* acceleration = nullptr;
  // [n_samples][n_wheelsets_total] the longitudinal force of each wheelset on the rails along +s
  // (bridge::ContactLoads::longitudinal), a known load of the bridge; null: none.
  const double* longitudinal = nullptr;
};

struct CoupledOptions {
  vehicle::InitialState initial = vehicle::InitialState::static_equilibrium;  // or rest
  std::size_t cache_bytes = default_cache_bytes;
  // Element solves kept from earlier runs on the same integrator (null: a private cache of
  // cache_bytes for this run).
  std::shared_ptr<ElementSolveCache> cache;
  bool check_wheel_loads = true;
  bool longitudinal_inertia = false;  // with CoupledInputs::acceleration: PassOptions::longitudinal_inertia
};

// Any pointer may be null (not recorded).  All C-ordered.
struct CoupledOutputs {
  double* forces = nullptr;          // [n_samples][n_wheelsets_total][4]
  double* contact_motion = nullptr;  // [n_samples][n_wheelsets_total][9] deck part only (as the ISI bridge pass)
  std::vector<double*> vehicle_u, vehicle_v, vehicle_a;  // per vehicle [n_samples][n_dofs], or empty
  std::vector<int> record_nodes;
  double* node_displacement = nullptr;  // [n_samples][n_record][6]
  double* node_velocity = nullptr;
  double* node_acceleration = nullptr;
  CoupledTiming timing;
  std::size_t cached_nodes = 0;  // nodes whose S^-1 columns are cached
  std::size_t fallback_solves = 0;
};

// The bridge starts at rest; the vehicles in the state a vehicle pass of the ISI starts from
// (VehicleIntegrator::run with the same InitialState and the irregularity of t = 0).  Every
// vehicle integrator must have the bridge's dt and Newmark parameters and one common speed.
void run_coupled(bridge::BridgeIntegrator& bridge, const CoupledInputs& inputs, CoupledOutputs& outputs,
                 const CoupledOptions& options = {});

struct ContactMatrices {
  // [n_contacts][4][3] each, columns z, theta, y; null = zero.
  const double* mass = nullptr;
  const double* damping = nullptr;
  const double* stiffness = nullptr;
};

// outputs.reactions must be null (not available in this pass).  total_forces: optional
// [n_samples][n_contacts][4], the given plus the motion-dependent forces.
void run_moving_mass_pass(bridge::BridgeIntegrator& bridge, const bridge::ContactLoads& loads,
                          const ContactMatrices& matrices, bridge::PassOutputs& outputs, double* total_forces,
                          std::size_t cache_bytes = default_cache_bytes, BridgeTiming* timing = nullptr,
                          std::shared_ptr<ElementSolveCache> cache = nullptr);

// The wheelset inertia part of a vehicle's force map: per wheelset the 4 x 3 block of F_e on its
// own acceleration channels (z'', theta'', y''), [n_wheelsets][4][3] row-major.  This is the
// contact mass of run_moving_mass_pass for the ISI moving-mass option.
std::vector<double> wheelset_contact_mass(const vehicle::VehicleIntegrator& vehicle);

}  // namespace trainbridge::coupling
