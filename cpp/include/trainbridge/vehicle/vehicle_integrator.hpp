#pragma once
// Whole-run integration of a vehicle over a prescribed rail excitation (one ISI vehicle pass),
// and the parallel pass of a train of independent vehicles.
//
// For (model, speed, dt, Newmark parameters) the integrator builds the speed-dependent matrices
// and factorises the Newmark iteration matrix S = M + (1+a) g dt C + (1+a) b dt^2 K once; a run
// then costs one small dense mat-vec per step plus blocked matrix products for the forcing and
// the outputs.  run() is const and allocates only its outputs and one block workspace, so one
// integrator can serve many passes (ISI iterations) and several threads at once.
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "trainbridge/common/newmark.hpp"
#include "trainbridge/common/types.hpp"
#include "trainbridge/vehicle/vehicle_model.hpp"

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

// Sums over the exchanged histories that an inter-system iteration (ISI) needs after a vehicle
// pass, taken block by block while the histories are in cache (and in parallel over vehicles)
// instead of in separate sweeps over whole-train arrays.  Views of this vehicle's columns.
struct InterfaceSweep {
  bool deck_change = false;  // sum (deck - deck_before)^2 and deck^2 per channel
  ConstStridedMap deck_before{nullptr, 0, 0, Eigen::OuterStride<>(0)};  // 0 rows: the rigid bridge (zero)
  // residual = forces - force_input (written), sums of residual^2 and (forces - static_forces)^2;
  // 0 rows: none
  ConstStridedMap force_input{nullptr, 0, 0, Eigen::OuterStride<>(0)};
  StridedMap residual{nullptr, 0, 0, Eigen::OuterStride<>(0)};
  Vector static_forces;  // 4 n_wheelsets
};

struct InterfaceSums {
  double residual2 = 0.0, dynamic2 = 0.0;
  double deck_change2[excitation_channels] = {}, deck_norm2[excitation_channels] = {};
};

struct VehicleResponse {
  RowMatrix forces;        // (n_steps+1) x (4 n_wheelsets): [P_left, P_right, H_left, H_right] per wheelset [N]
                           // (0 rows when the pass wrote them to the caller's array)
  RowMatrix u, v, a;       // (n_steps+1) x n_dofs (0 x 0 without keep_dofs)
  RowMatrix floor_accel;   // (n_steps+1) x (2 n_points): [lateral, vertical] per point [m/s^2]
  InterfaceSums sums;      // of the InterfaceSweep asked for (zero otherwise)
};

class VehicleIntegrator {
 public:
  VehicleIntegrator(VehicleModel model, double speed, double dt, const NewmarkParameters& newmark);

  const VehicleModel& model() const { return model_; }
  double speed() const { return terms_.speed; }
  double dt() const { return dt_; }
  const NewmarkParameters& newmark() const { return newmark_; }
  const SpeedTerms& terms() const { return terms_; }
  // The pitch moments [N m per m/s^2] the longitudinal inertia puts on the DOFs (PassOptions::longitudinal_inertia).
  const Vector& pitch_inertia() const { return pitch_inertia_; }
  // Variable speed: A(V) = A0 + A1 / V with the default rail yaw (dy/dt)/V folded in (X1, Fe1) and
  // S0 = M + (1+a) g dt C0 + (1+a) b dt^2 K; for a solver that steps the vehicle itself.
  const Matrix& damping_0() const { return C0_; }
  const Matrix& damping_1() const { return C1_; }
  const Matrix& forcing_0() const { return X0_; }
  const Matrix& forcing_1() const { return X1_eff_; }
  const Matrix& velocity_forces_0() const { return Fv0_; }
  const Matrix& velocity_forces_1() const { return Fv1_; }
  const Matrix& excitation_forces_0() const { return Fe0_; }
  const Matrix& excitation_forces_1() const { return Fe1_eff_; }
  const Matrix& iteration_matrix_0() const { return S0_; }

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
                      Eigen::Ref<RowMatrix> forces_out, const InterfaceSweep* sweep = nullptr) const;

 private:
  VehicleModel model_;
  double dt_;
  NewmarkParameters newmark_;
  SpeedTerms terms_;
  Matrix X_eff_, F_e_eff_;  // with the default rail yaw (dy/dt)/V folded into the dy/dt columns
  // Each wheelset's forces read only its own rail excitation (F_e block diagonal): the per-step
  // product then costs 36 n_w instead of 36 n_w^2 (a 50-axle HSLM train of moving forces).
  bool fe_block_diagonal_ = false, fe_eff_block_diagonal_ = false;
  Matrix F_state_;          // 4 n_wheelsets x 3n: wheel forces from [u v a]
  Matrix P_;                // n x 3n: a_{n+1} = P [u; v; a]_n + (1+alpha) g_{n+1} - alpha g_n
  Matrix G_, G_eff_, G_yaw_;  // S^-1 X, S^-1 X_eff, S^-1 X_yaw
  Eigen::CompleteOrthogonalDecomposition<Matrix> k_static_;
  // Null space of K (modes held only by creep damping, e.g. the lateral rigid-body mode of a car
  // without wheelset yaw) and the LU of N^T C N, for the quasi-static initial velocity.
  Matrix null_;
  Eigen::PartialPivLU<Matrix> null_damping_;

  // Variable speed: every speed term split as A(V) = A0 + A1 / V (VehicleModel::speed_independent_terms);
  // S0 = M + (1+a) g dt C0 + (1+a) b dt^2 K, the iteration matrix without creep damping.
  Matrix S0_, F_state0_;
  Eigen::PartialPivLU<Matrix> lu0_;
  Matrix C0_, C1_, X0_, X1_, X1_eff_, Fv0_, Fv1_, Fe0_, Fe1_, Fe1_eff_;
  bool creep_damping_ = false, x1_ = false, fv1_ = false, fe1_ = false, fe1_eff_ = false, fe0_block_diagonal_ = false;
  Vector pitch_inertia_;  // n: -m h per independent pitch DOF (the moment per unit acceleration)
  // The creep damping C1 lives on k DOFs (the wheelsets' lateral and yaw): S(V) = S0 + s P D P^T,
  // solved per step by the Woodbury identity on the one factor of S0 (W = S0^-1 P, Q = P^T W).
  std::vector<Index> creep_dofs_;
  Matrix creep_D_, creep_W_, creep_Q_;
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
  InterfaceSweep sweep;
  bool with_sweep = false;
};

// Runs every job; n_threads = 1 runs them in the calling thread (no thread is created),
// n_threads = 0 uses the hardware concurrency.  Each vehicle is integrated by exactly the same
// code whatever the thread count, so results are identical to the serial run.  The first
// failing vehicle (in job order) has its exception rethrown after all threads finished.
std::vector<VehicleResponse> run_train(const std::vector<TrainJob>& jobs, int n_threads);

}  // namespace trainbridge::vehicle
