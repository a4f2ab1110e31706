#pragma once
// The contact field of a bridge pass: where the moving contacts stand on the deck, the nodal loads
// of their wheel-rail forces and the deck motion under them, and the recorded node histories - one
// component for every loop that steps a bridge under moving contacts (the FE pass, the modal pass,
// the contact-coupled step of the coupled solver and the moving-mass pass, the load triplets, the
// motion read from histories of a bridge solved elsewhere).
//
// One convention (track_kinematics.hpp): the deck motion at a contact is the interpolation rows N
// of its element times the element DOFs (convective terms included), and the nodal loads of its
// forces are N0^T q with q = Q F the generalised channel loads (virtual work).  The modal form
// (ModalContactField) uses the same rows times the mode shapes, N0 Phi: its modal load is
// (N0 Phi)^T q = Phi^T (N0^T q), the FE load projected on the modes, so the FE and modal paths
// exchange the same loads and the same motion.
//
// Allocation-free after construction; the per-element callbacks are templates (inlined into the
// step loops).
#include <algorithm>
#include <cstring>
#include <vector>

#include "trainbridge/bridge/bridge_model.hpp"
#include "trainbridge/bridge/track_kinematics.hpp"
#include "trainbridge/common/channels.hpp"
#include "trainbridge/common/types.hpp"

namespace trainbridge::bridge {

inline constexpr int element_dofs = 12;  // the two end nodes of a beam element, 6 DOFs each

// Throws InputError unless every contact's track line is one of the model's: "<who>contact c refers
// to track line X but the model has N (expected an index in [0, N))".
void check_track_lines(const BridgeModel& model, Index n_contacts, const int* track_line, const char* who);

// The contacts of one pass on their track lines, located at one time sample at a time.
class ContactField {
 public:
  // track_line: [n_contacts], checked once (check_track_lines, `who` names the caller in the error).
  ContactField(const BridgeModel& model, Index n_contacts, const int* track_line, const char* who);

  const BridgeModel& model() const { return *model_; }
  Index n_contacts() const { return static_cast<Index>(interp_.size()); }
  // Locates every contact at its abscissa position[c] (one sample's row, [n_contacts]).
  void locate(const double* position) {
    for (std::size_t c = 0; c < interp_.size(); ++c)
      interpolate_contact(*model_, track_line_[c], position[c], interp_[c]);
  }
  bool on_bridge(Index c) const { return interp_[static_cast<std::size_t>(c)].on_bridge; }
  const ContactInterpolation& interpolation(Index c) const { return interp_[static_cast<std::size_t>(c)]; }

  // The nodal loads of the wheel forces [n_contacts][4] (and of the longitudinal forces
  // [n_contacts], may be null) of the located contacts: sink(free_dof, full_dof, value) for each of
  // the 12 DOFs of the element of every contact on the bridge, in contact order (free_dof -1: a
  // fixed DOF, whose load the support takes).
  template <class Sink>
  void distribute(const double* forces, const double* longitudinal, Sink&& sink) const {
    for (std::size_t c = 0; c < interp_.size(); ++c) {
      const ContactInterpolation& ci = interp_[c];
      if (!ci.on_bridge) continue;
      double nodal[element_dofs];
      if (longitudinal)
        contact_nodal_loads(ci, forces + force_channels * c, longitudinal[c], nodal);
      else
        contact_nodal_loads(ci, forces + force_channels * c, nodal);
      for (std::size_t j = 0; j < element_dofs; ++j) sink(ci.free_dofs[j], ci.full_dofs[j], nodal[j]);
    }
  }

  // Deck motion (9 channels) of contact c moving with speed V and acceleration A, from the state of
  // its element: state_of_dof(free_dof, full_dof, u, v, a) gives it for a free DOF (fixed DOFs do
  // not move).  Zero off the bridge.
  template <class State>
  void deck_motion(Index c, double V, double A, State&& state_of_dof, double* motion) const {
    const ContactInterpolation& ci = interp_[static_cast<std::size_t>(c)];
    if (!ci.on_bridge) {
      std::memset(motion, 0, deck_channels * sizeof(double));
      return;
    }
    double ue[element_dofs], ve[element_dofs], ae[element_dofs];
    for (std::size_t j = 0; j < element_dofs; ++j) {
      const int d = ci.free_dofs[j];
      if (d < 0)
        ue[j] = ve[j] = ae[j] = 0.0;
      else
        state_of_dof(d, ci.full_dofs[j], ue[j], ve[j], ae[j]);
    }
    contact_deck_motion(ci, ue, ve, ae, V, A, motion);
  }
  // The same for every contact: speed [n_contacts], acceleration [n_contacts] or null (zero),
  // motion [n_contacts][9].
  template <class State>
  void deck_motion(const double* speed, const double* acceleration, State&& state_of_dof, double* motion) const {
    for (Index c = 0; c < n_contacts(); ++c)
      deck_motion(c, speed[c], acceleration ? acceleration[c] : 0.0, state_of_dof, motion + deck_channels * c);
  }

 private:
  const BridgeModel* model_;
  std::vector<int> track_line_;
  std::vector<ContactInterpolation> interp_;
};

// A nodal load vector kept sparse: the dense values in some DOF numbering (the model's, or a
// factor's permutation of it) and the list of the DOFs loaded, so that clearing it costs the loaded
// DOFs only.
class ContactLoadVector {
 public:
  ContactLoadVector() = default;
  // n DOFs; room for `touched_capacity` loaded DOFs before the list would allocate.
  ContactLoadVector(Index n, std::size_t touched_capacity) { resize(n, touched_capacity); }
  void resize(Index n, std::size_t touched_capacity) {
    values_.setZero(n);
    touched_.clear();
    touched_.reserve(touched_capacity);
  }
  void clear() {
    for (int d : touched_) values_[d] = 0.0;
    touched_.clear();
  }
  void add(int dof, double value) {
    if (values_[dof] == 0.0) touched_.push_back(dof);
    values_[dof] += value;
  }
  // Each loaded DOF once (a sum that passed through zero was listed twice), ascending; in place.
  void sort_touched() {
    std::sort(touched_.begin(), touched_.end());
    touched_.erase(std::unique(touched_.begin(), touched_.end()), touched_.end());
  }
  Vector& values() { return values_; }
  const Vector& values() const { return values_; }
  const std::vector<int>& touched() const { return touched_; }
  void swap(ContactLoadVector& other) {
    values_.swap(other.values_);
    touched_.swap(other.touched_);
  }

 private:
  Vector values_;
  std::vector<int> touched_;
};

// The contact field in modal coordinates: per contact on the bridge the rows of the interpolation
// times the mode shapes, R[channel][derivative] = N[channel][derivative] Phi (1 x m; only the free
// DOFs carry a shape row), and the row of the longitudinal displacement when the pass has
// longitudinal forces.  The modal load and deck motion are those of the FE path (see the top).
class ModalContactField {
 public:
  // shapes: n_free x m (kept by reference: it must outlive the field).
  ModalContactField(const BridgeModel& model, const Matrix& shapes, Index n_contacts, const int* track_line,
                    bool longitudinal, const char* who);

  const ContactField& field() const { return field_; }
  Index n_contacts() const { return field_.n_contacts(); }
  bool on_bridge(Index c) const { return field_.on_bridge(c); }
  // Locates the contacts (one sample's positions) and builds the modal rows of those on the bridge.
  void locate(const double* position);
  // Row (1 x m) of contact c on the bridge for a load channel and a derivative along the track.
  auto row(Index c, int channel, int derivative) const {
    return rows_.row(deck_channels * c + channel_derivatives * channel + derivative);
  }
  // Modal load p (m) of the wheel forces [n_contacts][4] and the longitudinal forces [n_contacts]
  // (null: none; needs a field built with longitudinal = true otherwise).
  void load(const double* forces, const double* longitudinal, Vector& p) const;
  // Deck motion [n_contacts][9] from the modal state (q, q', q''), as contact_deck_motion.
  void deck_motion(const double* speed, const double* acceleration, const Vector& q, const Vector& qd,
                   const Vector& qdd, double* motion) const;

 private:
  ContactField field_;
  const Matrix& shapes_;
  Matrix rows_;               // row deck_channels c + channel_derivatives channel + derivative
  Matrix longitudinal_rows_;  // n_contacts x m, or empty
};

// The node histories a pass records: the nodes checked once ("record_nodes: expected node indices
// in [0, N), got M"), and one writer of their six DOFs (zero for a fixed DOF).
class NodeRecorder {
 public:
  NodeRecorder(const BridgeModel& model, const std::vector<int>& nodes);
  Index size() const { return static_cast<Index>(free_dofs_.size() / dofs_per_node); }
  // Writes sample `sample` of [n_samples][n_nodes][6] into each non-null output, the state of a
  // free DOF from state_of_dof(free_dof, u, v, a).
  template <class State>
  void write(Index sample, State&& state_of_dof, double* displacement, double* velocity, double* acceleration) const {
    const Index n = static_cast<Index>(free_dofs_.size());
    for (Index i = 0; i < n; ++i) {
      const int d = free_dofs_[static_cast<std::size_t>(i)];
      const Index k = sample * n + i;
      double u = 0.0, v = 0.0, a = 0.0;
      if (d >= 0) state_of_dof(d, u, v, a);
      if (displacement) displacement[k] = u;
      if (velocity) velocity[k] = v;
      if (acceleration) acceleration[k] = a;
    }
  }

 private:
  std::vector<int> free_dofs_;  // [node][component]: free DOF or -1
};

}  // namespace trainbridge::bridge
