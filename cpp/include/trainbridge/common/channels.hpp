#pragma once
// The per-contact channels every part of the engine exchanges, in the order of docs/conventions.md.
// One definition: the vehicle's rail excitation, the bridge's deck motion at a contact, the
// wheel-rail forces and the generalised contact loads all use these counts and indices.  Python
// reads arrays in this order: add channels at the end, never renumber.
namespace trainbridge {

// Generalised contact load / deck motion components (one per deck-motion triplet).
enum LoadChannel : int {
  load_vertical = 0,  // z: track-centre vertical (+ up)
  load_roll = 1,      // theta: track roll (+ lifts the left rail)
  load_lateral = 2,   // y: track-centre lateral at the rail head (+ left)
};
inline constexpr int load_channels = 3;

// Derivatives stored per component in the deck-motion / rail-excitation channels.
inline constexpr int channel_derivatives = 3;  // value, first and second time derivative

// Deck motion at a contact (= the rail excitation of a wheelset): component-major triplets,
// deck channel = channel_derivatives * LoadChannel + derivative.
enum DeckMotionChannel : int {
  deck_z = 0, deck_dz = 1, deck_ddz = 2,              // [m, m/s, m/s^2]
  deck_theta = 3, deck_dtheta = 4, deck_ddtheta = 5,  // [rad, rad/s, rad/s^2]
  deck_y = 6, deck_dy = 7, deck_ddy = 8,              // [m, m/s, m/s^2]
};
inline constexpr int deck_channels = load_channels * channel_derivatives;
static_assert(deck_channels == 9, "deck channels are the z, theta, y triplets");

// The deck channel of one component's derivative (0 = value, 1 = rate, 2 = acceleration).
constexpr int deck_channel(int load_channel, int derivative) {
  return channel_derivatives * load_channel + derivative;
}
static_assert(deck_channel(load_lateral, 1) == deck_dy, "deck channels are component-major");

// Wheel-rail forces per wheelset: the forces the wheel exerts on the rail.
enum WheelForceChannel : int {
  force_P_left = 0, force_P_right = 1,  // vertical, + downward [N]
  force_H_left = 2, force_H_right = 3,  // lateral, + to the left (+Y) [N]
};
inline constexpr int force_channels = 4;

// The longitudinal wheel-rail force per wheelset (traction or braking): the force the wheelset
// exerts on the rails along the track abscissa (+ along +s) [N], at the rail head.  Prescribed by
// the train's motion (it does not depend on the deck motion), so it is a load of its own beside the
// four wheel forces (bridge::ContactLoads::longitudinal), not a fifth force channel.
inline constexpr int longitudinal_force_channels = 1;

}  // namespace trainbridge
