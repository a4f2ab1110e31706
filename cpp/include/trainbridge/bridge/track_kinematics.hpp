#pragma once
// Interpolation of the deck motion at a point moving along a track line, and its transpose, the
// distribution of wheel-rail forces onto the nodes (virtual work, so the two are consistent).
#include <array>

#include "trainbridge/bridge/bridge_model.hpp"
#include "trainbridge/common/channels.hpp"

namespace trainbridge::bridge {

// Channels of deck motion at a contact point, as in docs/conventions.md.
enum DeckChannel { deck_vertical = load_vertical, deck_roll = load_roll, deck_lateral = load_lateral };

// Rows over the 12 global DOFs of one element (node i then node j), for the deck channels and
// their first and second derivatives along the track abscissa s.
struct ContactInterpolation {
  bool on_bridge = false;
  int element = -1;
  std::array<int, 12> free_dofs{};  // free DOF number of each element DOF, -1 if fixed
  std::array<int, 12> full_dofs{};  // full DOF number (6*node + component)
  // rows[channel][derivative][dof]
  double rows[3][3][12];
  // Row of the longitudinal displacement (along +s) of the track-centre point at rail-head height,
  // the rigid offset (0, e, h) of docs/conventions.md: axial u linear, plus h ry - e rz with the
  // section rotations of the bending interpolation (Hermite slopes, or the chord's for "linear").
  // Its transpose distributes a longitudinal wheel-rail force (virtual work): the axial force and
  // the moments h F (ry) and -e F (rz) of its eccentricity.
  double longitudinal[12];
  double half_gauge = 0.0;
};

// Fills `out` for abscissa s on track line `line` of `model` (no allocation).
void interpolate_contact(const BridgeModel& model, int line, double s, ContactInterpolation& out);

// The generalised channel loads q = Q F (vertical, roll, lateral; channels.hpp) of the wheel forces
// (P_left, P_right, H_left, H_right) at the contact: the vertical loads push the deck down, their
// difference rolls it over the half gauge.
inline void contact_channel_loads(const ContactInterpolation& ci, const double* F, double q[load_channels]) {
  q[load_vertical] = -(F[0] + F[1]);
  q[load_roll] = -ci.half_gauge * (F[0] - F[1]);
  q[load_lateral] = F[2] + F[3];
}

// Value, rate and acceleration of one deck channel at a contact moving with speed V and acceleration
// A, from the interpolation row products n0 (the channel), n1 (its slope along s), n2 (its curvature)
// with the element state u, v, a: the total time derivatives of N(s(t)) q(t).
inline void convective_derivatives(double n0u, double n0v, double n0a, double n1u, double n1v, double n2u, double V,
                                   double A, double out[channel_derivatives]) {
  out[0] = n0u;
  out[1] = n0v + V * n1u;
  out[2] = n0a + 2.0 * V * n1v + V * V * n2u + A * n1u;
}

// Nodal loads on the element's 12 DOFs of the wheel forces (P_left, P_right, H_left, H_right) at
// the contact: the transpose of the deck interpolation (virtual work).
void contact_nodal_loads(const ContactInterpolation& ci, const double* forces, double loads[12]);
// The same plus a longitudinal force (the wheelset on the rails along +s, at the rail head: traction
// or braking; channels.hpp, longitudinal_force_channels) through ContactInterpolation::longitudinal.
void contact_nodal_loads(const ContactInterpolation& ci, const double* forces, double longitudinal, double loads[12]);

// Deck motion (z, z', z'', roll.., lateral..) at a contact moving with speed V and acceleration A,
// from the element DOFs' displacement, velocity and acceleration (zero for fixed DOFs): total time
// derivatives of N(s(t)) q(t), convective terms included.
void contact_deck_motion(const ContactInterpolation& ci, const double u[12], const double v[12], const double a[12],
                         double V, double A, double motion[9]);

// The deck motion a bridge pass reports (contact_deck_motion at every sample and contact), from node
// histories of a bridge solved elsewhere. u, v, a: [n_samples][n_nodes][6] in the model's node order
// and DOF order ux..rz (C-ordered); fixed DOFs are read as zero, as in a pass. track_line
// [n_contacts]; position, speed [n_samples][n_contacts]; acceleration may be null (zero).
// motion: [n_samples][n_contacts][9]. Allocation-free; throws InputError on a bad track line.
void contact_motion_from_histories(const BridgeModel& model, Index n_samples, Index n_contacts, const int* track_line,
                                   const double* position, const double* speed, const double* acceleration,
                                   const double* u, const double* v, const double* a, double* motion);

}  // namespace trainbridge::bridge
