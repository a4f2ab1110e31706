#pragma once
// Whole-run integration of a vehicle over a prescribed rail excitation (one ISI vehicle pass),
// and the parallel pass of a train of independent vehicles.
//
// For (model, speed, dt, Newmark parameters) the integrator builds the step operator
// (VehicleStep: the speed-dependent matrices and the Newmark iteration matrix
// S = M + (1+a) g dt C + (1+a) b dt^2 K factorised once); a run then costs one small dense mat-vec
// per step plus blocked matrix products for the forcing and the outputs.  run() is const and allocates only its outputs and one block workspace, so one
// integrator can serve many passes (ISI iterations) and several threads at once.
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "trainbridge/common/newmark.hpp"
#include "trainbridge/common/types.hpp"
#include "trainbridge/vehicle/vehicle_model.hpp"
#include "trainbridge/vehicle/vehicle_step.hpp"

namespace trainbridge::vehicle {

enum class InitialState {
  static_equilibrium,  // displacement in equilibrium with the initial rail position, quasi-static
                       // velocity (modes held by creep damping alone move with the rail)
  rest,                // zero dynamic DOFs (static equilibrium on the undisturbed track)
  given                // PassOptions::u0, v0
};

struct PassOptions {
  InitialState initial = InitialState::static_equilibrium;
  Vector u0, v0;              // InitialState::given, n_dofs each
  bool keep_dofs = true;      // store the DOF displacement / velocity / acceleration histories
  RowMatrix floor_points;     // (n_points, 2): x forward of the car-body CG, y left [m]; empty: none
  bool check_wheel_loads = true;  // a negative wheel load raises SolverError
  std::string label;          // how errors name the vehicle (default: "vehicle '<name>'")
  // A speed that changes: n_steps+1 speeds [m/s] (> 0 with wheel-rail creep) and accelerations
  // [m/s^2] (empty: zero) along the direction of travel; empty speeds: the integrator's constant
  // speed (the factorised constant-speed path, unchanged).  The creep terms (all ~ 1/V) follow the
  // speed step by step; the iteration matrix is refactorised per step only when creep damps a DOF.
  Vector speeds, accelerations;
  // The inertia -m a of every body with an independent pitch DOF acts at its CG height: the pitch
  // moment -m h a it exerts about rail level transfers load between the wheelsets (the longitudinal
  // force itself is taken at rail level by the wheels).  Needs accelerations.
  bool longitudinal_inertia = false;
};

// Views of one vehicle's columns in whole-train arrays (rows = steps, outer stride = the train's
// row length), so that a train pass reads and writes them in place.
using ConstStridedMap = Eigen::Map<const RowMatrix, 0, Eigen::OuterStride<>>;
using StridedMap = Eigen::Map<RowMatrix, 0, Eigen::OuterStride<>>;

struct VehicleResponse {
  RowMatrix forces;        // (n_steps+1) x (4 n_wheelsets): [P_left, P_right, H_left, H_right] per wheelset [N]
                           // (0 rows when the pass wrote them to the caller's array)
  RowMatrix u, v, a;       // (n_steps+1) x n_dofs (0 x 0 without keep_dofs)
  RowMatrix floor_accel;   // (n_steps+1) x (2 n_points): [lateral, vertical] per point [m/s^2]
};

class VehicleIntegrator {
 public:
  VehicleIntegrator(VehicleModel model, double speed, double dt, const NewmarkParameters& newmark);

  const VehicleModel& model() const { return model_; }
  double speed() const { return step_.terms().speed; }
  double dt() const { return step_.dt(); }
  const NewmarkParameters& newmark() const { return step_.newmark(); }
  const SpeedTerms& terms() const { return step_.terms(); }
  // The pitch moments [N m per m/s^2] the longitudinal inertia puts on the DOFs (PassOptions::longitudinal_inertia).
  const Vector& pitch_inertia() const { return step_.pitch_inertia(); }
  // The step operator every pass advances the vehicle with (also for a solver that steps the
  // vehicle itself, as the coupled solver).
  const VehicleStep& step() const { return step_; }

  // excitation: (n_steps+1) x (9 n_wheelsets), row n = step n, column 9 w + channel (see
  // ExcitationChannel), total time derivatives.  rail_yaw: (n_steps+1) x n_wheelsets rail yaw angle
  // dy_rail/dx [rad], only for models with a wheelset yaw DOF; with 0 rows it is taken as
  // (dy/dt)/V, exact on a track that does not move laterally.
  VehicleResponse run(const Eigen::Ref<const RowMatrix>& excitation, const Eigen::Ref<const RowMatrix>& rail_yaw,
                      const PassOptions& options) const;
  VehicleResponse run(const Eigen::Ref<const RowMatrix>& excitation, const PassOptions& options = {}) const;
  // The same pass over the rail excitation excitation + deck (deck: same shape, added block by
  // block, so that the ISI hands the irregularity and the deck motion separately without forming
  // their sum), writing the wheel forces to forces_out ((n_steps+1) x 4 n_wheelsets) instead of
  // the response when it has rows.
  VehicleResponse run(const Eigen::Ref<const RowMatrix>& excitation, const Eigen::Ref<const RowMatrix>& rail_yaw,
                      const PassOptions& options, const Eigen::Ref<const RowMatrix>& deck,
                      Eigen::Ref<RowMatrix> forces_out) const;

 private:
  VehicleModel model_;
  VehicleStep step_;
  // The initial state: K^+ for the static equilibrium, the null space of K (modes held only by
  // creep damping, e.g. the lateral rigid-body mode of a car without wheelset yaw) and the LU of
  // N^T C N, for the quasi-static initial velocity.
  Eigen::CompleteOrthogonalDecomposition<Matrix> k_static_;
  Matrix null_;
  Eigen::PartialPivLU<Matrix> null_damping_;
};

// One vehicle of a train pass.  The maps view caller-owned arrays that outlive the call (strided:
// a vehicle's columns of whole-train arrays).  deck (0 rows: none) is added to the excitation;
// forces (0 rows: none) receives the wheel forces in place of VehicleResponse::forces.
struct TrainJob {
  const VehicleIntegrator* integrator = nullptr;
  ConstStridedMap excitation{nullptr, 0, 0, Eigen::OuterStride<>(0)};
  Eigen::Map<const RowMatrix> rail_yaw{nullptr, 0, 0};
  ConstStridedMap deck{nullptr, 0, 0, Eigen::OuterStride<>(0)};
  StridedMap forces{nullptr, 0, 0, Eigen::OuterStride<>(0)};
  PassOptions options;
};

// Runs every job; n_threads = 1 runs them in the calling thread (no thread is created),
// n_threads = 0 uses the hardware concurrency.  Each vehicle is integrated by exactly the same
// code whatever the thread count, so results are identical to the serial run.  The first
// failing vehicle (in job order) has its exception rethrown after all threads finished.
std::vector<VehicleResponse> run_train(const std::vector<TrainJob>& jobs, int n_threads);

}  // namespace trainbridge::vehicle
