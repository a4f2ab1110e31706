#pragma once
// Newmark-beta / HHT-alpha integration of the bridge in acceleration (residual) form:
//   S a_{n+1} = (1+alpha) f_{n+1} - alpha f_n - (1+alpha)(C v~ + K u~) + alpha (C v_n + K u_n),
//   S = M + (1+alpha)(gamma dt C + beta dt^2 K),
// with the predictors u~, v~.  S is factorised once per (model, dt, parameters); the solve
// error enters the displacements only through beta dt^2, which keeps fine meshes accurate where
// the textbook total form loses the low modes. The K product of the right-hand side applies K plus
// the model's assembly remainder (BridgeModel::stiffness_remainder()): at fine meshes the rounding
// of K's entries alone moves the low modes (docs/conventions.md, "The bridge step at fine meshes").
// With modal damping (BridgeModel::with_modal_damping) S = S_0 + U U^T, S_0 sparse and U the
// n x r scaled modal basis: S_0 is factorised once (CHOLMOD) and S solved by the Woodbury
// identity (LowRankUpdatedSolver), allocation-free, for every caller of solver() and step().
#include <memory>
#include <string>
#include <vector>

#include "trainbridge/bridge/bridge_model.hpp"
#include "trainbridge/bridge/sparse_solver.hpp"
#include "trainbridge/bridge/track_kinematics.hpp"
#include "trainbridge/common/newmark.hpp"

namespace trainbridge::bridge {

struct BridgeState {
  Vector u, v, a;
  double t = 0.0;
  Index step = 0;
};

// Moving wheelset loads for a whole pass.  Arrays are C-ordered, n_samples = n_steps + 1 rows.
struct ContactLoads {
  Index n_samples = 0;
  Index n_contacts = 0;
  const int* track_line = nullptr;     // [n_contacts]
  const double* position = nullptr;    // [n_samples][n_contacts] track abscissa s [m]
  const double* speed = nullptr;       // [n_samples][n_contacts] ds/dt [m/s]
  const double* acceleration = nullptr;  // [n_samples][n_contacts] d2s/dt2, may be null (zero)
  const double* forces = nullptr;      // [n_samples][n_contacts][4]: P_left, P_right, H_left, H_right [N]
  // [n_samples][n_contacts] the longitudinal force on the rails along +s [N] (channels.hpp), at the
  // rail head; null: none (the pass then makes exactly the operations it makes without one)
  const double* longitudinal = nullptr;
};

// Outputs of a pass; any pointer may be null (not recorded).  All C-ordered.
struct PassOutputs {
  double* contact_motion = nullptr;  // [n_samples][n_contacts][9]: z, z', z'', roll.., lateral..
  std::vector<int> record_nodes;
  double* node_displacement = nullptr;  // [n_samples][n_record][6]
  double* node_velocity = nullptr;
  double* node_acceleration = nullptr;
  std::vector<int> reaction_nodes;
  double* reactions = nullptr;  // [n_samples][n_reaction][6], force of the support on the structure
};

class BridgeIntegrator {
 public:
  BridgeIntegrator(std::shared_ptr<const BridgeModel> model, double dt, NewmarkParameters parameters,
                   const std::string& solver = "cholmod");

  const BridgeModel& model() const { return *model_; }
  double dt() const { return dt_; }
  const NewmarkParameters& parameters() const { return parameters_; }
  const SparseMatrix& iteration_matrix() const { return S_; }
  // Solves with S in the model's DOF numbering (the factor itself is of P S P^T, see below).
  SpdSolver& solver() { return *external_solver_; }
  // The solver of the permuted matrix P S P^T, factorised in its natural order (for benchmarks).
  SpdSolver& permuted_solver() { return *solver_; }
  // Number of modes in the low-rank (modal damping) part of S; 0 without modal damping.
  Index modal_damping_rank() const { return low_rank_ ? low_rank_->rank() : 0; }
  // Whether that part is held sparse (modes that each live on one part of the structure).
  bool modal_damping_sparse() const { return low_rank_ && low_rank_->is_sparse(); }
  // Entries of K (upper triangle) applied after the main sweep: the assembly's rounding remainder
  // and the small entries the sweep skips (see the constructor).
  Index stiffness_correction_entries() const {
    return static_cast<Index>(correction_diagonal_.size() + correction_value_.size());
  }
  // Off: the step applies the pruned assembled K alone, as before the correction existed (for
  // benchmarks and accuracy studies only; on by default).
  void set_stiffness_correction(bool on) { stiffness_correction_ = on; }

  // State access in the model's DOF numbering; reset() returns to rest. The corrector of a step is
  // applied lazily (fused into the next step's sweep), and the state is held in the factor's
  // ordering, so state() completes the step and translates; it costs O(n) when it has to.
  void reset();
  const BridgeState& state() const;
  // Start from a given state (e.g. a restart or an initial condition); a must be consistent.
  void set_state(const Vector& u, const Vector& v, const Vector& a);
  // Initial acceleration for a load f0 acting at t = 0 from rest (solves M a0 = f0).
  void initialize(const Vector& f0);
  // Advance one step under the load f_next at t_{n+1}; f_current is the load at t_n (HHT needs it).
  // Allocation-free.
  void step(const Vector& f_current, const Vector& f_next);

  // A whole run from rest; writes the requested outputs. Allocates its buffers once before the
  // time loop.
  void run_pass(const ContactLoads& loads, PassOutputs& outputs);

 private:
  // Internal (factor-ordered) kernels. The right-hand side is built in place in a_.
  template <bool hht, bool pending>
  void predict_and_residual();
  void sweep();
  void apply_stiffness_correction();
  void solve_step();
  void finalize() const;
  void corrected(Index internal_dof, double& u, double& v, double& a) const;
  void validate_loads(const ContactLoads& loads) const;

  std::shared_ptr<const BridgeModel> model_;
  double dt_;
  NewmarkParameters parameters_;
  SparseMatrix S_;        // model numbering
  // The state and every matrix of the step live in the ordering of the fill-reducing permutation
  // P of S (perm_[k] = model DOF of internal DOF k; iperm_ its inverse), and S_p = P S P^T is
  // factorised in its natural order: the solves then make no permutation passes.
  std::vector<int> perm_, iperm_;
  SparseMatrix K_upper_;  // upper triangle of P K P^T incl. the diagonal, for the symmetric sweep
  SparseMatrix C_discrete_;  // P C_d P^T
  // The rest of P K P^T's upper triangle (pruned small entries + assembly remainder): its diagonal
  // entries (DOF, value) and its strictly upper ones as triplets.
  std::vector<int> correction_diagonal_dof_;
  std::vector<double> correction_diagonal_;
  std::vector<int> correction_row_, correction_col_;
  std::vector<double> correction_value_;
  bool stiffness_correction_ = true;
  double shift_ = 0.0, back_ = 0.0;  // the M product folded into the solve (see step())
  std::unique_ptr<SpdSolver> solver_;            // of S_p (of its sparse part S_0 with modal damping)
  std::unique_ptr<LowRankUpdatedSolver> low_rank_;  // of S_p = S_0 + U U^T (modal damping only)
  SpdSolver* step_solver_ = nullptr;             // low_rank_ when there, else solver_
  double extra_damping_scale_ = 1.0;  // 1/s_m on the dashpot and modal terms (see solve_step())
  double modal_rhs_scale_ = 0.0;      // C_modal = U U^T / c_scale, times 1/s_m
  Vector modal_work_;                 // U^T x_v (r)
  Vector modal_reaction_scale_;       // sqrt(c_i / c_scale): C_modal rows from U^T v
  std::unique_ptr<PermutedSolver> external_solver_;  // of S, through the permutation
  std::unique_ptr<CholmodSolver> mass_solver_;       // of M, for a pass that starts under load
  mutable Vector u_, v_, a_;  // internal state; a_ holds the raw solve while pending_
  double t_ = 0.0;
  Index step_count_ = 0;
  mutable bool pending_ = false;
  mutable bool external_stale_ = true;
  mutable BridgeState external_;
  // workspace
  Vector x_stiff_, damping_product_, xv_, load_work_;
};

}  // namespace trainbridge::bridge
