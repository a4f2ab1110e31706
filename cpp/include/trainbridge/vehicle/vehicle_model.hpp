#pragma once
// An immutable rail vehicle: rigid bodies linked by linear spring-dashpot units, wheelsets whose
// vertical and roll motion follow the rail (dependent DOFs), and the linear wheel-rail contact.
//
// Every vehicle type (4- and 6-axle cars, two-axle car, sprung masses, moving forces, a single
// wheelset) is one instance of this description, built by the factories in car_models.hpp.  The
// model assembles, once, the constant matrices of the independent DOFs and the maps from the rail
// excitation and the state to the wheel-rail forces; the speed-dependent creep terms are added by
// VehicleModel::speed_terms() for the integrator.
//
// Axes, signs and DOF order follow docs/conventions.md (X forward, Y left, Z up; per body
// Y, Z, U, V, W).  Positions along the vehicle are OFFSETS behind its leading reference point
// (+ rearwards), so wheelset w runs at track abscissa x_vehicle(t) - offset_w.
#include <array>
#include <string>
#include <vector>

#include <Eigen/Cholesky>

#include "trainbridge/common/channels.hpp"
#include "trainbridge/common/types.hpp"

namespace trainbridge::vehicle {

// Rigid-body DOF components in the order of docs/conventions.md.
enum Component : int { comp_Y = 0, comp_Z = 1, comp_U = 2, comp_V = 3, comp_W = 4 };
inline constexpr int components_per_body = 5;
const char* component_name(int component);  // "Y", "Z", "U", "V", "W"

// What a body DOF is: left out (held at zero), an independent DOF, or a DOF that follows the
// rail of the body's wheelset (Z follows the track-centre vertical z, U follows the track roll).
enum class DofKind : int { absent = 0, independent = 1, rail = 2 };

// Per wheelset, the rail-excitation channels of one time step (= the deck motion at a contact,
// trainbridge/common/channels.hpp), in this order.
enum ExcitationChannel : int {
  ch_z = deck_z, ch_dz = deck_dz, ch_ddz = deck_ddz,                  // track-centre vertical (+ up) [m, m/s, m/s^2]
  ch_theta = deck_theta, ch_dtheta = deck_dtheta, ch_ddtheta = deck_ddtheta,  // track roll (+ lifts the left rail) [rad ...]
  ch_y = deck_y, ch_dy = deck_dy, ch_ddy = deck_ddy                   // track-centre lateral at rail head (+ left) [m ...]
};
inline constexpr int excitation_channels = deck_channels;
// Per wheelset, the wheel-rail force channels (the wheel on the rail).
enum ForceChannel : int {
  f_P_left = force_P_left, f_P_right = force_P_right, f_H_left = force_H_left, f_H_right = force_H_right
};
using trainbridge::force_channels;

struct RigidBody {
  std::string name;          // "car_body", "bogie_1", "wheelset_3", ...
  double mass = 0.0;         // [kg]
  double Jx = 0.0;           // roll inertia about the CG [kg m^2]
  double Jy = 0.0;           // pitch inertia
  double Jz = 0.0;           // yaw inertia
  double offset = 0.0;       // CG behind the leading reference point [m]
  double height = 0.0;       // CG above the rail head [m]
  std::array<DofKind, components_per_body> dofs{};
  int wheelset = -1;         // for DofKind::rail: whose rail the body follows
};

// A linear spring-dashpot between two bodies (body_b = -1: a rigid frame that moves with the
// vehicle along the undisturbed track and has no DOFs).  Translational units (direction 0, 1, 2 =
// x, y, z) act at one point given in the vehicle frame; the deflection is the relative motion of
// that point of the two bodies along the direction.  Longitudinal (x) units act in the horizontal
// plane only: the bodies have no X DOF, so only the yaw lever (-W * y) is kept and the pitch lever
// through the unit's height is dropped (a longitudinal DOF would relieve it).  Rotational units
// (direction 3, 4, 5 = about x, y, z) act on the relative rotation.
struct SuspensionUnit {
  int body_a = -1;
  int body_b = -1;
  int direction = 2;
  double offset = 0.0;     // point behind the leading reference point [m]
  double y = 0.0;          // lateral position of the point (+ left) [m]
  double height = 0.0;     // height of the point above the rail head [m]
  double stiffness = 0.0;  // [N/m] or [N m/rad]
  double damping = 0.0;    // [N s/m] or [N m s/rad]
};

// The wheel-rail contact of one wheelset.  A wheelset without a body (body = -1) is a moving
// constant force: it has no DOF and carries only `extra_load`.
struct WheelsetContact {
  int body = -1;               // index of the wheelset body, or -1
  double offset = 0.0;         // axle behind the leading reference point [m]
  double extra_load = 0.0;     // vertical load on the axle not due to the bodies' weight [N]
  double lateral_creep = 0.0;       // Kalker f22 per wheel [N]
  double longitudinal_creep = 0.0;  // Kalker f11 per wheel [N] (used with a wheelset yaw DOF)
  double conicity = 0.0;            // effective conicity lambda_e [-] (with a yaw DOF)
  double gravitational_stiffness = 0.0;  // lateral gravitational stiffness per wheelset [N/m]
};

struct VehicleDescription {
  std::string name;
  std::string kind;  // factory that built it, e.g. "four_axle_car"
  std::vector<RigidBody> bodies;
  std::vector<SuspensionUnit> units;
  std::vector<WheelsetContact> wheelsets;  // numbered from the front
  double half_contact_distance = 0.75;     // b0 [m]
  double wheel_radius = 0.46;              // r0 [m]
  double length = 0.0;                     // coupler to coupler [m]
  double gravity = 9.81;                   // [m/s^2]
  int car_body = -1;                       // body whose floor accelerations can be requested
  double floor_height = 0.0;               // floor level relative to the car-body CG (+ up) [m]
};

// Terms that depend on the speed: the creep forces.  Forcing of the independent DOFs is
// F = X e + X_yaw psi_r, with e the 9*n_wheelsets excitation row of a step and psi_r the rail yaw
// angle (dy_rail/dx) at each wheelset, which only models with a wheelset yaw DOF use.
struct SpeedTerms {
  double speed = 0.0;
  Matrix C;      // n x n, suspension + creep damping
  Matrix K;      // n x n, suspension + creep stiffness (not symmetric with a wheelset yaw DOF)
  Matrix X;      // n x 9 n_wheelsets
  Matrix X_yaw;  // n x n_wheelsets
  // Wheel forces of a step = P0 + F_u u + F_v v + F_e e + F_yaw psi_r, rows 4 w + channel.
  Matrix F_u, F_v, F_e, F_yaw;
  Vector P0;     // 4 n_wheelsets, static wheel loads (H = 0)
};

// A vehicle given by the linear matrices a multibody program exports (docs/conventions.md,
// "Vehicles from matrices").  DOF indices are 0-based into the rows of M, C, K.
struct MatrixWheelset {
  double offset = 0.0;  // axle behind the vehicle's leading end [m]
  int z = -1;           // required: the wheelset's vertical DOF at the track centre, follows z
  int roll = -1;        // optional (-1): follows the track roll theta
  int y = -1;           // optional (-1): lateral DOF at the contact points, follows y
};

struct LinearVehicleSpec {
  std::string name = "vehicle";
  Matrix M, C, K;                        // n x n, all DOFs (rail-following ones included)
  std::vector<std::string> dof_labels;   // n labels, or empty: "dof_<i>"
  std::vector<MatrixWheelset> wheelsets; // numbered from the front
  RowMatrix static_wheel_loads;          // n_wheelsets x 2 [P_left, P_right] [N], or 0 rows: from gravity
  double gravity = 9.81;                 // [m/s^2]
  double half_contact_distance = 0.75;   // b0 [m]
  double wheel_radius = 0.46;            // r0 [m]
  double length = 0.0;                   // coupler to coupler [m]; every offset must lie in [0, length]
  std::array<int, components_per_body> car_body{-1, -1, -1, -1, -1};  // Y Z U V W of the car body, -1 absent
  double floor_height = 0.0;             // floor level relative to the car-body CG (+ up) [m]
};

// The matrices of a model BEFORE the rail-following DOFs are eliminated: what a multibody program
// would export.  DOFs: the independent ones (dof_labels() order), then the rail-following ones.
// With wheel-rail creep each wheelset gets a massless rail-lateral DOF "<wheelset>.rail_Y" that
// the contact-point creep damper 2 f22 / V (and k_gy) acts against, so C is speed-specific.
struct FullMatrices {
  double speed = 0.0;
  Matrix M, C, K;
  std::vector<std::string> dof_labels;
  std::vector<std::array<int, 3>> rail_dofs;  // per wheelset: z, roll, y indices (-1 absent)
  std::array<int, components_per_body> car_body{-1, -1, -1, -1, -1};
};

class VehicleModel {
 public:
  explicit VehicleModel(VehicleDescription description);
  // kind "matrices": the rail-following DOFs eliminated as for a description (see FullMatrices).
  static VehicleModel from_matrices(const LinearVehicleSpec& spec);

  const std::string& name() const { return d_.name; }
  const std::string& kind() const { return d_.kind; }
  const VehicleDescription& description() const { return d_; }

  Index n_dofs() const { return static_cast<Index>(labels_.size()); }
  Index n_wheelsets() const { return static_cast<Index>(d_.wheelsets.size()); }
  const std::vector<std::string>& dof_labels() const { return labels_; }

  // Constant matrices of the independent DOFs, suspension only (no creep), symmetric.
  const Matrix& mass() const { return M_; }
  const Matrix& damping() const { return C_; }
  const Matrix& stiffness() const { return K_; }

  Vector wheelset_offsets() const;
  // n_wheelsets x 2 [P_left, P_right], the wheel loads at rest [N] (positive pressing the rail).
  const RowMatrix& static_wheel_loads() const { return static_loads_; }
  double half_contact_distance() const { return d_.half_contact_distance; }
  double wheel_radius() const { return d_.wheel_radius; }
  double length() const { return d_.length; }
  double total_mass() const;
  bool has_car_body() const { return has_car_body_; }
  // M^-1 rhs on the independent DOFs (M is diagonal for a description, may be full from matrices).
  Vector solve_mass(const Vector& rhs) const;
  // The full matrices at a speed (> 0 with creep); creep with a wheelset yaw DOF is not representable.
  FullMatrices full_matrices(double speed) const;
  bool has_creep() const { return has_creep_; }
  bool has_wheelset_yaw() const { return has_yaw_; }

  // Independent DOF number of (body, component), or -1.
  int dof_index(int body, int component) const { return dof_of_[components_per_body * body + component]; }

  // Creep terms, excitation and force maps for a speed (> 0, or >= 0 for a model without creep).
  SpeedTerms speed_terms(double speed) const;
  // The terms without their 1/V part (the limit V -> inf): every speed-dependent term of the model
  // is a creep term proportional to 1/V, so terms(V) = terms_inf + (terms(1) - terms_inf) / V.
  SpeedTerms speed_independent_terms() const;

  // Rows (2 per point: lateral, vertical) mapping the acceleration of the independent DOFs to the
  // acceleration of car-body floor points; points are (x forward of the car-body CG, y left) [m].
  Matrix floor_acceleration_map(const Eigen::Ref<const RowMatrix>& points) const;

 private:
  VehicleModel() = default;
  void assemble();
  void check_support() const;
  void compute_static_loads();
  SpeedTerms build_speed_terms(double speed) const;  // speed unchecked (+inf allowed)

  VehicleDescription d_;
  std::vector<std::string> labels_;
  std::vector<int> dof_of_;     // per body and component: independent index or -1
  // per body and component: dependent index (3 w + {0: z, 1: theta, 2: y}) or -1
  std::vector<int> dep_of_;
  Matrix M_, C_, K_;            // independent
  Matrix K_id_, C_id_;          // independent x dependent (3 n_wheelsets)
  Matrix K_di_, C_di_;          // dependent x independent (the transposes for a description)
  Matrix K_dd_, C_dd_, M_dd_;   // dependent x dependent
  RowMatrix static_loads_;
  std::array<int, components_per_body> car_body_dofs_{-1, -1, -1, -1, -1};  // independent indices
  bool has_car_body_ = false;
  bool mass_diagonal_ = true;
  Eigen::LLT<Matrix> mass_llt_;  // for a full M
  double total_mass_ = 0.0;
  FullMatrices given_;           // kind "matrices": the spec's matrices, for full_matrices()
  bool has_creep_ = false;
  bool has_yaw_ = false;
};

}  // namespace trainbridge::vehicle
