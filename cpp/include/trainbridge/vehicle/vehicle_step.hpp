#pragma once
// The Newmark/HHT-alpha step of one vehicle over a prescribed rail excitation: the one step operator
// that VehicleIntegrator::run (a whole pass, blocked) and the coupled solver (step by step, with
// the bridge) both advance the vehicle with.
//
// VehicleStep is immutable once built (model terms, dt and Newmark parameters folded into the
// step matrices) and holds no state; the state [u v a] (3n values) and the forcing of the last
// step belong to the caller, the scratch to a StepWorkspace.  Nothing here allocates after the
// workspace is built, so one VehicleStep serves many passes and threads at once.
//
// A step n -> n+1 (HHT-alpha, M a + (1+al)(C v + K u - f)_{n+1} - al (C v + K u - f)_n = 0):
//   constant speed: a_{n+1} = P [u v a]_n + (1+al) g_{n+1} - al g_n,  g = S^-1 f  (S factorised once)
//   variable speed: C = C0 + C1 / V(t), the creep terms ~ 1/V, solved on the factor of S0 with a
//                   Woodbury correction on the creep-damped DOFs.
// The wheel forces of a step are P0 + F_u u + F_v v + F_e e + F_yaw psi; they are affine in the
// excitation of that step through the step, with the slope step_coupling().
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "trainbridge/common/newmark.hpp"
#include "trainbridge/common/types.hpp"
#include "trainbridge/vehicle/vehicle_model.hpp"

namespace trainbridge::vehicle {

// How a pass drives the step.
struct StepMode {
  bool explicit_yaw = false;  // a rail yaw psi given per step; else psi = (dy/dt) / V folded in
  bool variable = false;      // speeds per step (the forcing is then not premultiplied by S^-1)
  bool longitudinal = false;  // with variable: the pitch moments -m h a of the train acceleration
};

class VehicleStep;

// Scratch of the step operator for up to block_rows steps at a time (all sizes fixed here).
struct StepWorkspace {
  StepWorkspace(const VehicleStep& step, Index block_rows);
  RowMatrix forcing_1, forces_1;  // block_rows x n, x 4 n_wheelsets: the 1/V parts (variable speed)
  Vector a_new, w, z, rhs, tmp;   // n
  Matrix small, coupling_k, coupling_rhs;  // k x k, k x 9 n_wheelsets (k creep-damped DOFs)
  Vector small_rhs, small_x;      // k
  Eigen::PartialPivLU<Matrix> small_lu;
  Matrix gain, force_gain;        // n x 9 n_wheelsets, 4 n_wheelsets x n: step_coupling at a speed
};

class VehicleStep {
 public:
  // Throws InputError on bad dt or Newmark parameters, SolverError on a singular iteration matrix.
  VehicleStep(const VehicleModel& model, double speed, double dt, const NewmarkParameters& newmark);

  Index n_dofs() const { return n_; }
  Index n_wheelsets() const { return n_ws_; }
  double dt() const { return dt_; }
  const NewmarkParameters& newmark() const { return newmark_; }
  const SpeedTerms& terms() const { return terms_; }
  const Vector& pitch_inertia() const { return pitch_inertia_; }
  // The default rail yaw (dy/dt) / V folded into the dy/dt columns (constant speed).
  const Matrix& forcing_eff() const { return X_eff_; }
  const Matrix& excitation_forces_eff() const { return F_e_eff_; }
  // Variable speed: A(V) = A0 + A1 / V with the default rail yaw folded in (X1, Fe1) and
  // S0 = M + (1+a) g dt C0 + (1+a) b dt^2 K.
  const Matrix& damping_0() const { return C0_; }
  const Matrix& damping_1() const { return C1_; }
  const Matrix& forcing_0() const { return X0_; }
  const Matrix& forcing_1(bool explicit_yaw = false) const { return explicit_yaw ? X1_ : X1_eff_; }
  const Matrix& velocity_forces_0() const { return Fv0_; }
  const Matrix& velocity_forces_1() const { return Fv1_; }
  const Matrix& excitation_forces_0() const { return Fe0_; }
  const Matrix& excitation_forces_1(bool explicit_yaw = false) const { return explicit_yaw ? Fe1_ : Fe1_eff_; }
  const Matrix& iteration_matrix_0() const { return S0_; }
  bool creep_damping() const { return creep_damping_; }
  Index n_creep_dofs() const { return static_cast<Index>(creep_dofs_.size()); }

  // The forcing of rows of steps into G (rows x n).  E: rows x 9 n_wheelsets rail excitation;
  // yaw: rows x n_wheelsets (explicit_yaw) or any (else unread); inv_speed, accel: per row 1/V and
  // the train acceleration (variable, longitudinal), else unread.
  //   constant speed: g = S^-1 (X e + X_yaw psi), premultiplied;
  //   variable:       f = X0 e + (1/V) X1 e + X_yaw psi - m h a.
  void forcing(const Eigen::Ref<const RowMatrix>& E, const Eigen::Ref<const RowMatrix>& yaw, const double* inv_speed,
               const double* accel, StepMode mode, Eigen::Ref<RowMatrix> G, StepWorkspace& ws) const;
  // The wheel forces of rows of steps into F (rows x 4 n_wheelsets) from their excitation and
  // states S (rows x 3n, [u v a]).
  void forces(const Eigen::Ref<const RowMatrix>& E, const Eigen::Ref<const RowMatrix>& yaw,
              const Eigen::Ref<const RowMatrix>& S, const double* inv_speed, StepMode mode, Eigen::Ref<RowMatrix> F,
              StepWorkspace& ws) const;
  // One step: s_new (3n) from s_old and the forcing (of forcing()) of steps n and n+1.
  void advance(const double* s_old, const double* g_old, const double* g_new, double* s_new, StepWorkspace& ws) const;
  // The same at a speed that changes: 1/V of steps n and n+1.
  void advance_variable(const double* s_old, const double* f_old, const double* f_new, double r_old, double r_new,
                        double* s_new, StepWorkspace& ws) const;
  // d forces_{n+1} / d e_{n+1} through the step (4 n_wheelsets x 9 n_wheelsets, default rail yaw):
  //   F_e + (1+al) (b dt^2 F_u + g dt F_v) S^-1 X.
  const Matrix& step_coupling() const { return step_coupling_; }
  // The same at 1/V = inv_speed (variable speed), into out (4 n_wheelsets x 9 n_wheelsets).
  void step_coupling(double inv_speed, Eigen::Ref<Matrix> out, StepWorkspace& ws) const;

 private:
  // S(r)^-1 applied in place to the k rows' correction: x -= W (I + s D Q)^-1 s D x[creep rows].
  void factor_creep(double inv_speed, StepWorkspace& ws) const;

  Index n_ = 0, n_ws_ = 0;
  double dt_ = 0.0;
  NewmarkParameters newmark_;
  SpeedTerms terms_;
  Matrix X_eff_, F_e_eff_;  // with the default rail yaw (dy/dt)/V folded into the dy/dt columns
  // Each wheelset's forces read only its own rail excitation (F_e block diagonal): the per-step
  // product then costs 36 n_w instead of 36 n_w^2 (a 50-axle HSLM train of moving forces).
  bool fe_block_diagonal_ = false, fe_eff_block_diagonal_ = false;
  Matrix F_state_;            // 4 n_wheelsets x 3n: wheel forces from [u v a]
  Matrix P_;                  // n x 3n: a_{n+1} = P [u; v; a]_n + (1+alpha) g_{n+1} - alpha g_n
  Matrix G_, G_eff_, G_yaw_;  // S^-1 X, S^-1 X_eff, S^-1 X_yaw
  Matrix step_coupling_;

  // Variable speed: every speed term split as A(V) = A0 + A1 / V (VehicleModel::speed_independent_terms);
  // S0 = M + (1+a) g dt C0 + (1+a) b dt^2 K, the iteration matrix without creep damping.
  Matrix S0_, F_state0_;
  Eigen::PartialPivLU<Matrix> lu0_;
  Matrix C0_, C1_, X0_, X1_, X1_eff_, Fv0_, Fv1_, Fe0_, Fe1_, Fe1_eff_;
  Matrix G0_, G1_;  // S0^-1 X0, S0^-1 X1_eff (the step coupling at a speed)
  bool creep_damping_ = false, x1_ = false, fv1_ = false, fe1_ = false, fe1_eff_ = false, fe0_block_diagonal_ = false;
  Vector pitch_inertia_;  // n: -m h per independent pitch DOF (the moment per unit acceleration)
  // The creep damping C1 lives on k DOFs (the wheelsets' lateral and yaw): S(V) = S0 + s P D P^T,
  // solved per step by the Woodbury identity on the one factor of S0 (W = S0^-1 P, Q = P^T W).
  std::vector<Index> creep_dofs_;
  Matrix creep_D_, creep_W_, creep_Q_;
};

// The one lift-off check: throws SolverError naming the first wheel of a row of wheel forces
// (4 n_wheelsets, [P_left, P_right, H_left, H_right] per wheelset) whose load P is negative, which
// the linear wheel-rail contact cannot represent.  who names the vehicle; step the row's step.
void check_wheel_loads(const std::string& who, const double* forces, Index n_wheelsets, Index step, double dt);
// Its report, the one text of a wheel that lifts off (also given to Python for the ISI driver's
// check of a converged run): wheelset counts from 0 (reported from 1), side 0 left / 1 right, the
// load P [N] at time [s] of step.
std::string lift_off_message(const std::string& who, Index wheelset, int side, double load, double time, Index step);

}  // namespace trainbridge::vehicle
