#pragma once
// Factories of the vehicle types from plain parameter structs.  Each factory validates its
// parameters (an InputError names the vehicle, the parameter and the value) and returns an
// immutable VehicleModel.  Symbols follow the railway literature (Zhang & Xia 2013):
// suspension values are PER UNIT, i.e. per axle box (primary) and per side of a bogie (secondary).
#include <string>
#include <vector>

#include "trainbridge/vehicle/vehicle_model.hpp"

namespace trainbridge::vehicle {

// A car body on two bogies (2 or 3 wheelsets each).
struct CarParameters {
  std::string name = "car";
  // masses [kg] and inertias about the CG [kg m^2]: roll (x), pitch (y), yaw (z)
  double m_c = 0.0, J_cx = 0.0, J_cy = 0.0, J_cz = 0.0;  // car body
  double m_t = 0.0, J_tx = 0.0, J_ty = 0.0, J_tz = 0.0;  // each bogie
  double m_w = 0.0, J_wx = 0.0, J_wz = 0.0;              // each wheelset
  // primary suspension per axle box [N/m], [N s/m]
  double k1x = 0.0, k1y = 0.0, k1z = 0.0, c1x = 0.0, c1y = 0.0, c1z = 0.0;
  // secondary suspension per side of a bogie
  double k2x = 0.0, k2y = 0.0, k2z = 0.0, c2x = 0.0, c2y = 0.0, c2z = 0.0;
  // geometry [m]
  double b1 = 1.0;   // half lateral span of the primary units
  double b2 = 1.0;   // half lateral span of the secondary units
  double l_c = 0.0;  // half distance between the bogie centres
  double l_t = 0.0;  // half wheelbase of a bogie (outer axles for 3-axle bogies)
  double h1 = 0.0;   // car-body CG above the secondary suspension plane
  double h2 = 0.0;   // secondary suspension plane above the bogie CG
  double h3 = 0.0;   // bogie CG above the wheelset axle (primary lateral units act at axle height)
  double b0 = 0.75;  // half distance between the wheel-rail contact points
  double r0 = 0.46;  // wheel rolling radius
  double length = 0.0;          // coupler to coupler
  double front_overhang = -1.0; // front end to the leading bogie centre; < 0: (length - 2 l_c) / 2
  double floor_height = 0.0;    // floor level relative to the car-body CG (+ up)
  // wheel-rail contact
  double f22 = 0.0;             // lateral Kalker creep coefficient per wheel [N]
  double f11 = 0.0;             // longitudinal creep coefficient per wheel [N] (yaw model only)
  double conicity = 0.0;        // effective conicity (yaw model only)
  double k_gy = 0.0;            // lateral gravitational stiffness per wheelset [N/m]
  // model options
  bool lateral = true;          // false: vertical-plane model (Z, V of car body and bogies only)
  bool wheelset_yaw = false;    // add a yaw DOF per wheelset (conicity + longitudinal creep)
  double gravity = 9.81;
};

// One rail-following unsprung mass per axle carrying a sprung mass on a spring-dashpot
// (a quarter car per axle; with one axle, the classical moving sprung mass).
struct SprungMassParameters {
  std::string name = "sprung_masses";
  std::vector<double> offsets;        // axle behind the leading reference point [m]
  std::vector<double> sprung_mass;    // [kg], one per axle
  std::vector<double> stiffness;      // [N/m]
  std::vector<double> damping;        // [N s/m]
  std::vector<double> unsprung_mass;  // [kg], follows the rail
  double length = 0.0;                // <= 0: last offset + first offset
  double b0 = 0.75, r0 = 0.46, gravity = 9.81;
};

// A two-axle vehicle in the vertical plane (half car): a body with bounce and pitch on one
// spring-dashpot per axle over rail-following unsprung masses.
struct TwoAxleCarParameters {
  std::string name = "two_axle_car";
  double m_c = 0.0, J_cy = 0.0;  // body mass and pitch inertia
  double k = 0.0, c = 0.0;       // suspension per axle (both sides together) [N/m], [N s/m]
  double m_w = 0.0;              // unsprung mass per axle
  double l = 0.0;                // half distance between the axles
  double length = 0.0;           // coupler to coupler; the body CG is midway between the axles
  double front_overhang = -1.0;  // front end to the leading axle; < 0: (length - 2 l) / 2
  double b0 = 0.75, r0 = 0.46, gravity = 9.81;
};

// Axle loads at fixed positions, no dynamics (zero DOFs).
struct MovingForceParameters {
  std::string name = "moving_forces";
  std::vector<double> offsets;     // [m] behind the leading reference point
  std::vector<double> axle_loads;  // [N], split equally between the wheels
  double length = 0.0;             // <= 0: last offset + first offset
  double b0 = 0.75, r0 = 0.46;
};

// A single wheelset with lateral and (optionally) yaw DOFs, held to a rigid frame moving with the
// vehicle by lateral and yaw spring-dashpots (zero for a free wheelset).  For stability and
// kinematic checks (Klingel hunting).
struct WheelsetParameters {
  std::string name = "wheelset";
  double m_w = 0.0, J_wx = 0.0, J_wz = 0.0;
  double axle_load = 0.0;  // vertical load on the axle in addition to the wheelset weight [N]
  double k_y = 0.0, c_y = 0.0;    // lateral to the frame, at axle height
  double k_yaw = 0.0, c_yaw = 0.0;  // yaw to the frame [N m/rad], [N m s/rad]
  double f11 = 0.0, f22 = 0.0, conicity = 0.0, k_gy = 0.0;
  bool wheelset_yaw = true;
  double b0 = 0.75, r0 = 0.46, gravity = 9.81;
};

VehicleModel four_axle_car(const CarParameters& p);
VehicleModel six_axle_car(const CarParameters& p);
VehicleModel sprung_masses(const SprungMassParameters& p);
VehicleModel two_axle_car(const TwoAxleCarParameters& p);
VehicleModel moving_forces(const MovingForceParameters& p);
VehicleModel single_wheelset(const WheelsetParameters& p);

}  // namespace trainbridge::vehicle
