#pragma once
// One bridge time step in which the wheel-rail forces depend on the deck motion at the contacts,
// solved implicitly on the ONE Newmark factor of the bridge by a low-rank (Woodbury / Schur
// complement) correction.
//
// Model of a step.  Contacts are grouped (a group = the wheelsets of one vehicle, or a single
// moving mass).  The forces of group g at t_{n+1} are affine in the deck excitation of its
// contacts:
//     F_g = F_known_g + G_g e_deck_g,          F_g: 4 m_g, e_deck_g: 9 m_g (docs/conventions.md)
// with G_g a constant dense map.  The deck excitation at contact i is linear in the bridge state
// (u, v, a)_{n+1} through the interpolation rows N0, N1, N2 of its element (convective terms
// included), and the Newmark relations u = u~ + b dt^2 a, v = v~ + g dt a make it affine in
// a_{n+1}.  The nodal load of contact i is E_i q_i with E_i = [N0_z, N0_roll, N0_lat]^T (n x 3) and
// q_i = Q F_i, Q = [[-1, -1, 0, 0], [-b0, b0, 0, 0], [0, 0, 1, 1]] (track_kinematics.hpp).
//
// Solution.  (1) a trial step of the unchanged BridgeIntegrator under F_known (deck part zero);
// (2) the correction load q (3 per contact on the bridge) solves the capacitance system
//     (I - H W Z) q = H e_trial,      H = blockdiag_g(Q G_g),  Z = (1+alpha) S^-1 E,
// where W maps a change of a_{n+1} to the deck excitation; (3) a += Z q (one solve) and u, v by
// Newmark.  The columns of S^-1 at the 6 DOFs of a track node (6 solves), restricted to the rows
// of the track nodes' DOFs (all the interface system reads), are cached as wheels reach the
// node's elements (ElementSolveCache: LRU, memory cap, reusable across runs); a contact whose
// element's nodes cannot be cached falls back to 3 solves per step.  Per step: the trial step,
// one correction solve and O((3 x contacts)^2) dense work.
// The result is the exact solution of the monolithic step (to rounding), not an iteration.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "trainbridge/bridge/contact_field.hpp"
#include "trainbridge/bridge/newmark_integrator.hpp"
#include "trainbridge/bridge/sparse_solver.hpp"
#include "trainbridge/bridge/track_kinematics.hpp"
#include "trainbridge/common/channels.hpp"
#include "trainbridge/common/types.hpp"

namespace trainbridge::coupling {

using trainbridge::deck_channels;   // z, z', z'', theta, .., y, .. per contact (common/channels.hpp)
using trainbridge::force_channels;  // P_left, P_right, H_left, H_right per contact
using trainbridge::load_channels;   // generalised contact loads: vertical, roll, lateral

// A set of consecutive contacts whose forces depend on each other's deck motion.
struct ContactGroup {
  Index first = 0;      // first contact
  Index count = 0;      // number of contacts
  // (4 count) x (9 count): force change per unit deck excitation, in a time step ...
  const Matrix* step_coupling = nullptr;
  // ... and at t = 0 (bridge at rest: only the acceleration channels of e_deck are non-zero).
  const Matrix* initial_coupling = nullptr;
  std::string label;    // how errors name the group, e.g. "vehicle 3 ('ice3_trailer')"
};

// Wall time of the bridge side, accumulated over a run [s].
struct BridgeTiming {
  double trial_step = 0.0;   // assembly + BridgeIntegrator::step
  double correction = 0.0;   // element solves, capacitance system, state update
  double outputs = 0.0;      // deck motion at the contacts, recorded nodes
};

// Columns of S^-1 at the 6 DOFs of the nodes of some track lines, restricted to the rows of those
// nodes' DOFs, for one integrator (one factor of S).  Kept per node (an element's two end nodes
// are shared with its neighbours: 6 solves per node visited, not 12 per element), and across
// runs, so that the bridge passes of an iteration fill it once.  Not thread-safe (nor is the
// integrator it belongs to).
class ElementSolveCache {
 public:
  // cache_bytes: memory cap (0: no slot; every contact then falls back to per-step solves).
  ElementSolveCache(const bridge::BridgeIntegrator& integrator, const std::vector<int>& track_lines,
                    std::size_t cache_bytes);
  const bridge::BridgeIntegrator* integrator() const { return integrator_; }
  bool covers(int track_line) const;
  std::size_t capacity() const { return slot_node.size(); }  // nodes it can hold
  std::size_t cached_nodes() const;
  std::size_t bytes() const { return sizeof(double) * values.size(); }

  // Layout, used by ContactCoupledBridge: slot s holds S^-1 e_j for the node's DOFs j = 0..5 at the
  // track rows, column-major n_track_rows x 6 (a zero column for a fixed DOF).
  std::vector<int> track_row;  // per free DOF: its row in a slot, or -1 (not on a covered node)
  Index n_track_rows = 0;
  std::vector<double> values;
  std::vector<int> slot_node;     // node held by each slot, -1 free
  std::vector<Index> slot_stamp;  // last use (LRU), a counter that runs on across runs
  std::vector<int> node_slot;     // per node: its slot or -1
  Index stamp = 0;

 private:
  const bridge::BridgeIntegrator* integrator_ = nullptr;
  std::vector<char> line_covered_;
};

class ContactCoupledBridge {
 public:
  // contact_track_line: per contact.  cache: an element-solve cache of this integrator covering
  // the contacts' track lines, kept by the caller across runs; null: a private one of at most
  // cache_bytes.
  ContactCoupledBridge(bridge::BridgeIntegrator& integrator, std::vector<int> contact_track_line,
                       std::vector<ContactGroup> groups, std::size_t cache_bytes,
                       std::shared_ptr<ElementSolveCache> cache = nullptr);

  Index n_contacts() const { return n_contacts_; }
  const bridge::BridgeIntegrator& integrator() const { return integrator_; }

  // Bridge at rest at t = 0 with contacts at `position` (n_contacts), speeds and accelerations
  // along the track; known_forces (4 n_contacts) as in the class comment.  Writes the deck motion
  // (9 n_contacts, zero off the bridge) and the total forces (4 n_contacts).  longitudinal
  // (n_contacts, may be null): the longitudinal forces on the rails (bridge::ContactLoads), a known
  // load that does not depend on the deck motion, so the capacitance system keeps its 3 channels.
  void initialize(const double* position, const double* speed, const double* acceleration,
                  const double* known_forces, double* deck_motion, double* total_forces,
                  const double* longitudinal = nullptr);
  // Advance from t_n to t_{n+1} = (step) dt; arguments as initialize() at t_{n+1}.
  // Allocation-free once every element on the path has been visited (or the cache is full).
  void advance(Index step, const double* position, const double* speed, const double* acceleration,
               const double* known_forces, double* deck_motion, double* total_forces,
               const double* longitudinal = nullptr);

  // Contacts currently on the bridge (after initialize / advance).
  Index contacts_on_bridge() const { return static_cast<Index>(active_.size()); }
  std::size_t cached_nodes() const;
  // Solves beyond the trial step, the correction and the cache fills (3 per uncached contact).
  std::size_t fallback_solves() const { return fallback_solves_; }
  const BridgeTiming& timing() const { return timing_; }

 private:
  enum class Phase { initial, step };
  void locate(const double* position);
  void assemble(const double* known_forces, const double* longitudinal, bridge::ContactLoadVector& f);
  void deck_motion_at(Index contact, const Vector& u, const Vector& v, const Vector& a, double V, double A,
                      double* out) const;
  // Solves the capacitance system and applies the correction; returns false if no coupling.
  bool correct(Phase phase, Index step, const double* speed, const double* acceleration);
  // The cached columns of the element's two nodes (true), or false when the cache has no room.
  bool element_columns(const bridge::ContactInterpolation& ci, Index stamp, const double*& node_i,
                       const double*& node_j);
  const double* node_columns(int node, Index stamp);  // cached 6-column block or nullptr
  void finish(Phase phase, const double* speed, const double* acceleration, const double* known_forces, double* deck_motion,
              double* total_forces);

  bridge::BridgeIntegrator& integrator_;
  const bridge::BridgeModel& model_;
  Index n_free_ = 0;
  Index n_contacts_ = 0;
  std::vector<int> track_line_;
  std::vector<ContactGroup> groups_;
  std::vector<int> group_of_;  // per contact
  bridge::ContactField field_;  // the contacts located on their track lines
  std::vector<Index> active_;  // coupled contacts on the bridge this step, in contact order
  // Connected component of every free DOF in the graph of S (K, M, dashpots): S^-1 is zero
  // between components (e.g. simply supported spans), so contacts on different ones do not couple.
  std::vector<int> component_;
  // per active contact: bit (component mod 64) set for each component its free DOFs lie on
  std::vector<std::uint64_t> active_components_;

  // Nodal loads of the current and the previous step (HHT needs f_n), kept sparse by touched lists.
  bridge::ContactLoadVector f_next_, f_current_;
  Vector u_, v_, a_;           // corrected state, handed back with set_state
  Vector solve_rhs_, solve_x_, correction_;

  std::shared_ptr<ElementSolveCache> cache_;
  std::size_t fallback_solves_ = 0;

  // Per active contact (capacity n_contacts): the 9 x 12 map W, the 3 x 12 load rows R, the
  // block rows of Z at the contact's element DOFs, the trial deck excitation.
  std::vector<double> W_, R_, e_trial_;
  std::vector<const double*> columns_i_, columns_j_;  // cached node blocks of the contact's element, or null
  std::vector<double> Zrows_;            // [i][j]: 12 x 3 rows of S^-1 E_j at element DOFs of i
  Matrix capacitance_, H_;
  Vector q_, rhs_small_;
  std::vector<Index> pivots_;
  std::vector<Index> group_begin_, group_end_;  // per active contact: its group's active range
  std::unique_ptr<bridge::CholmodSolver> mass_solver_;  // t = 0 only, when contacts start on the bridge

  BridgeTiming timing_;
};

// Small dense LU with partial pivoting in place (no allocation); returns the smallest |pivot|
// relative to the largest, 0 for an exactly singular matrix.
double lu_factor_in_place(Matrix& a, Index n, std::vector<Index>& pivots);
void lu_solve_in_place(const Matrix& lu, Index n, const std::vector<Index>& pivots, Vector& b);

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace trainbridge::coupling
