#include "trainbridge/vehicle/car_models.hpp"

#include <cmath>

#include "trainbridge/common/errors.hpp"

namespace trainbridge::vehicle {

namespace {

constexpr DofKind I = DofKind::independent;
constexpr DofKind R = DofKind::rail;
constexpr DofKind A = DofKind::absent;

// Parameter checks whose message names the vehicle, the parameter and the value.
struct Checker {
  const std::string& vehicle;
  void positive(const char* what, double v) const {
    TB_CHECK_ARG(std::isfinite(v) && v > 0.0, "vehicle '", vehicle, "': parameter ", what, " must be > 0, got ", v);
  }
  void nonneg(const char* what, double v) const {
    TB_CHECK_ARG(std::isfinite(v) && v >= 0.0, "vehicle '", vehicle, "': parameter ", what, " must be >= 0, got ",
                 v);
  }
  void finite(const char* what, double v) const {
    TB_CHECK_ARG(std::isfinite(v), "vehicle '", vehicle, "': parameter ", what, " must be finite, got ", v);
  }
};

SuspensionUnit unit(int a, int b, int direction, double offset, double y, double height, double k, double c) {
  SuspensionUnit u;
  u.body_a = a;
  u.body_b = b;
  u.direction = direction;
  u.offset = offset;
  u.y = y;
  u.height = height;
  u.stiffness = k;
  u.damping = c;
  return u;
}

RigidBody body(std::string name, double m, double jx, double jy, double jz, double offset, double height,
               std::array<DofKind, components_per_body> dofs, int wheelset = -1) {
  RigidBody b;
  b.name = std::move(name);
  b.mass = m;
  b.Jx = jx;
  b.Jy = jy;
  b.Jz = jz;
  b.offset = offset;
  b.height = height;
  b.dofs = dofs;
  b.wheelset = wheelset;
  return b;
}

void check_axle_list(const Checker& chk, const std::vector<double>& offsets, std::size_t n_other,
                     const char* other) {
  TB_CHECK_ARG(!offsets.empty(), "vehicle '", chk.vehicle, "': parameter offsets is empty (no axle)");
  TB_CHECK_ARG(n_other == offsets.size(), "vehicle '", chk.vehicle, "': parameter ", other, " has ", n_other,
               " entries for ", offsets.size(), " axles");
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    chk.nonneg("offsets", offsets[i]);
    TB_CHECK_ARG(i == 0 || offsets[i] > offsets[i - 1], "vehicle '", chk.vehicle,
                 "': parameter offsets must increase from the front, got ", offsets[i - (i > 0)], " then ",
                 offsets[i]);
  }
}

// A description with its name, the factory that built it, the contact geometry, the length and gravity.
VehicleDescription describe(const std::string& name, const char* kind, double b0, double r0, double length,
                            double gravity) {
  VehicleDescription d;
  d.name = name;
  d.kind = kind;
  d.half_contact_distance = b0;
  d.wheel_radius = r0;
  d.length = length;
  d.gravity = gravity;
  return d;
}

// The contact of a wheelset body (-1: none) at an offset, with a load not due to the bodies' weight.
WheelsetContact contact(int body, double offset, double extra_load = 0.0) {
  WheelsetContact c;
  c.body = body;
  c.offset = offset;
  c.extra_load = extra_load;
  return c;
}

double default_length(double length, const std::vector<double>& offsets) {
  // Unknown length: as much overhang behind the last axle as ahead of the first.
  return length > 0.0 ? length : offsets.back() + offsets.front();
}

VehicleModel build_car(const CarParameters& p, int axles_per_bogie, const char* kind) {
  const Checker chk{p.name};
  chk.positive("m_c", p.m_c);
  chk.positive("m_t", p.m_t);
  chk.positive("m_w", p.m_w);
  chk.positive("J_cy", p.J_cy);
  chk.positive("J_ty", p.J_ty);
  chk.positive("k1z", p.k1z);
  chk.positive("k2z", p.k2z);
  chk.nonneg("c1z", p.c1z);
  chk.nonneg("c2z", p.c2z);
  chk.positive("l_c", p.l_c);
  chk.positive("l_t", p.l_t);
  chk.positive("b0", p.b0);
  chk.positive("r0", p.r0);
  chk.positive("length", p.length);
  chk.positive("gravity", p.gravity);
  chk.finite("floor_height", p.floor_height);
  TB_CHECK_ARG(p.l_c > p.l_t, "vehicle '", p.name, "': the bogies overlap: l_c=", p.l_c, " must exceed l_t=", p.l_t);
  if (p.lateral) {
    chk.positive("J_cx", p.J_cx);
    chk.positive("J_cz", p.J_cz);
    chk.positive("J_tx", p.J_tx);
    chk.positive("J_tz", p.J_tz);
    chk.positive("J_wx", p.J_wx);
    chk.positive("k1y", p.k1y);
    chk.positive("k2y", p.k2y);
    chk.nonneg("k1x", p.k1x);
    chk.nonneg("k2x", p.k2x);
    chk.nonneg("c1x", p.c1x);
    chk.nonneg("c1y", p.c1y);
    chk.nonneg("c2x", p.c2x);
    chk.nonneg("c2y", p.c2y);
    chk.positive("b1", p.b1);
    chk.positive("b2", p.b2);
    chk.finite("h1", p.h1);
    chk.finite("h2", p.h2);
    chk.finite("h3", p.h3);
    chk.positive("f22", p.f22);
    chk.nonneg("k_gy", p.k_gy);
    if (p.wheelset_yaw) {
      chk.positive("J_wz", p.J_wz);
      chk.nonneg("f11", p.f11);
      chk.nonneg("conicity", p.conicity);
    }
  } else {
    TB_CHECK_ARG(!p.wheelset_yaw, "vehicle '", p.name, "': wheelset_yaw needs the lateral model (lateral=true)");
  }
  const double fo = p.front_overhang < 0.0 ? 0.5 * (p.length - 2.0 * p.l_c) : p.front_overhang;
  TB_CHECK_ARG(std::isfinite(fo) && fo >= p.l_t && fo + 2.0 * p.l_c + p.l_t <= p.length + 1e-12, "vehicle '",
               p.name, "': the axles do not fit in the car: front_overhang=", fo, ", l_c=", p.l_c, ", l_t=", p.l_t,
               ", length=", p.length);

  VehicleDescription d = describe(p.name, kind, p.b0, p.r0, p.length, p.gravity);
  d.car_body = 0;
  d.floor_height = p.floor_height;

  const bool lat = p.lateral;
  const double z_axle = p.r0, z_bogie = p.r0 + p.h3, z_sec = z_bogie + p.h2, z_car = z_sec + p.h1;
  const std::array<DofKind, 5> sprung = lat ? std::array<DofKind, 5>{I, I, I, I, I} : std::array<DofKind, 5>{A, I, A, I, A};
  const std::array<DofKind, 5> wheel =
      lat ? std::array<DofKind, 5>{I, R, R, A, p.wheelset_yaw ? I : A} : std::array<DofKind, 5>{A, R, A, A, A};
  d.bodies.push_back(body("car_body", p.m_c, p.J_cx, p.J_cy, p.J_cz, fo + p.l_c, z_car, sprung));
  std::vector<double> a_list = {p.l_t, -p.l_t};
  if (axles_per_bogie == 3) a_list = {p.l_t, 0.0, -p.l_t};
  // Bodies in the DOF order of docs/conventions.md: car body, bogies, then the wheelsets.
  for (int j = 0; j < 2; ++j)
    d.bodies.push_back(body("bogie_" + std::to_string(j + 1), p.m_t, p.J_tx, p.J_ty, p.J_tz,
                            fo + 2.0 * p.l_c * j, z_bogie, sprung));
  int ws = 0;
  for (int j = 0; j < 2; ++j) {
    const int tb = 1 + j;
    const double off_t = d.bodies[tb].offset;
    for (double s : {1.0, -1.0}) {
      if (lat) {
        d.units.push_back(unit(0, tb, 0, off_t, s * p.b2, z_sec, p.k2x, p.c2x));
        d.units.push_back(unit(0, tb, 1, off_t, s * p.b2, z_sec, p.k2y, p.c2y));
      }
      d.units.push_back(unit(0, tb, 2, off_t, s * p.b2, z_sec, p.k2z, p.c2z));
    }
    for (double a : a_list) {
      const double off_w = off_t - a;
      const int wb = static_cast<int>(d.bodies.size());
      d.bodies.push_back(body("wheelset_" + std::to_string(ws + 1), p.m_w, p.J_wx, 0.0, p.J_wz, off_w, z_axle,
                              wheel, ws));
      for (double s : {1.0, -1.0}) {
        if (lat) {
          d.units.push_back(unit(tb, wb, 0, off_w, s * p.b1, z_axle, p.k1x, p.c1x));
          d.units.push_back(unit(tb, wb, 1, off_w, s * p.b1, z_axle, p.k1y, p.c1y));
        }
        d.units.push_back(unit(tb, wb, 2, off_w, s * p.b1, z_axle, p.k1z, p.c1z));
      }
      WheelsetContact c = contact(wb, off_w);
      if (lat) {
        c.lateral_creep = p.f22;
        c.gravitational_stiffness = p.k_gy;
        if (p.wheelset_yaw) {
          c.longitudinal_creep = p.f11;
          c.conicity = p.conicity;
        }
      }
      d.wheelsets.push_back(c);
      ++ws;
    }
  }
  return VehicleModel(std::move(d));
}

}  // namespace

VehicleModel four_axle_car(const CarParameters& p) { return build_car(p, 2, "four_axle_car"); }
VehicleModel six_axle_car(const CarParameters& p) { return build_car(p, 3, "six_axle_car"); }

VehicleModel sprung_masses(const SprungMassParameters& p) {
  const Checker chk{p.name};
  const std::size_t n = p.offsets.size();
  check_axle_list(chk, p.offsets, p.sprung_mass.size(), "sprung_mass");
  check_axle_list(chk, p.offsets, p.stiffness.size(), "stiffness");
  check_axle_list(chk, p.offsets, p.damping.size(), "damping");
  check_axle_list(chk, p.offsets, p.unsprung_mass.size(), "unsprung_mass");
  chk.positive("b0", p.b0);
  chk.positive("r0", p.r0);
  chk.positive("gravity", p.gravity);
  VehicleDescription d = describe(p.name, "sprung_masses", p.b0, p.r0, default_length(p.length, p.offsets), p.gravity);
  for (std::size_t i = 0; i < n; ++i) {
    chk.positive("sprung_mass", p.sprung_mass[i]);
    chk.positive("stiffness", p.stiffness[i]);
    chk.nonneg("damping", p.damping[i]);
    chk.nonneg("unsprung_mass", p.unsprung_mass[i]);
    const int ws = static_cast<int>(i);
    const int m = static_cast<int>(d.bodies.size());
    d.bodies.push_back(body("mass_" + std::to_string(i + 1), p.sprung_mass[i], 0, 0, 0, p.offsets[i], p.r0,
                            {A, I, A, A, A}));
    d.bodies.push_back(body("wheelset_" + std::to_string(i + 1), p.unsprung_mass[i], 0, 0, 0, p.offsets[i], p.r0,
                            {A, R, A, A, A}, ws));
    d.units.push_back(unit(m, m + 1, 2, p.offsets[i], 0.0, p.r0, p.stiffness[i], p.damping[i]));
    d.wheelsets.push_back(contact(m + 1, p.offsets[i]));
  }
  return VehicleModel(std::move(d));
}

VehicleModel two_axle_car(const TwoAxleCarParameters& p) {
  const Checker chk{p.name};
  chk.positive("m_c", p.m_c);
  chk.positive("J_cy", p.J_cy);
  chk.positive("k", p.k);
  chk.nonneg("c", p.c);
  chk.nonneg("m_w", p.m_w);
  chk.positive("l", p.l);
  chk.positive("length", p.length);
  chk.positive("b0", p.b0);
  chk.positive("r0", p.r0);
  chk.positive("gravity", p.gravity);
  const double fo = p.front_overhang < 0.0 ? 0.5 * (p.length - 2.0 * p.l) : p.front_overhang;
  TB_CHECK_ARG(std::isfinite(fo) && fo >= 0.0 && fo + 2.0 * p.l <= p.length + 1e-12, "vehicle '", p.name,
               "': the axles do not fit in the car: front_overhang=", fo, ", l=", p.l, ", length=", p.length);
  VehicleDescription d = describe(p.name, "two_axle_car", p.b0, p.r0, p.length, p.gravity);
  d.car_body = 0;
  d.bodies.push_back(body("car_body", p.m_c, 0, p.J_cy, 0, fo + p.l, p.r0, {A, I, A, I, A}));
  for (int i = 0; i < 2; ++i) {
    const double off = fo + 2.0 * p.l * i;
    const int wb = static_cast<int>(d.bodies.size());
    d.bodies.push_back(body("wheelset_" + std::to_string(i + 1), p.m_w, 0, 0, 0, off, p.r0, {A, R, A, A, A}, i));
    d.units.push_back(unit(0, wb, 2, off, 0.0, p.r0, p.k, p.c));
    d.wheelsets.push_back(contact(wb, off));
  }
  return VehicleModel(std::move(d));
}

VehicleModel moving_forces(const MovingForceParameters& p) {
  const Checker chk{p.name};
  check_axle_list(chk, p.offsets, p.axle_loads.size(), "axle_loads");
  chk.positive("b0", p.b0);
  chk.positive("r0", p.r0);
  // No bodies: the default gravity, as the description has it.
  VehicleDescription d = describe(p.name, "moving_forces", p.b0, p.r0, default_length(p.length, p.offsets),
                                  VehicleDescription{}.gravity);
  for (std::size_t i = 0; i < p.offsets.size(); ++i) {
    chk.nonneg("axle_loads", p.axle_loads[i]);
    d.wheelsets.push_back(contact(-1, p.offsets[i], p.axle_loads[i]));
  }
  return VehicleModel(std::move(d));
}

VehicleModel single_wheelset(const WheelsetParameters& p) {
  const Checker chk{p.name};
  chk.positive("m_w", p.m_w);
  chk.positive("J_wx", p.J_wx);
  chk.nonneg("axle_load", p.axle_load);
  chk.nonneg("k_y", p.k_y);
  chk.nonneg("c_y", p.c_y);
  chk.nonneg("f22", p.f22);
  chk.nonneg("k_gy", p.k_gy);
  chk.positive("b0", p.b0);
  chk.positive("r0", p.r0);
  chk.positive("gravity", p.gravity);
  if (p.wheelset_yaw) {
    chk.positive("J_wz", p.J_wz);
    chk.nonneg("k_yaw", p.k_yaw);
    chk.nonneg("c_yaw", p.c_yaw);
    chk.nonneg("f11", p.f11);
    chk.nonneg("conicity", p.conicity);
  }
  VehicleDescription d = describe(p.name, "single_wheelset", p.b0, p.r0, 2.0 * p.r0, p.gravity);
  d.bodies.push_back(body("wheelset_1", p.m_w, p.J_wx, 0.0, p.J_wz, p.r0, p.r0,
                          {I, R, R, A, p.wheelset_yaw ? I : A}, 0));
  d.units.push_back(unit(0, -1, 1, p.r0, 0.0, p.r0, p.k_y, p.c_y));
  if (p.wheelset_yaw) d.units.push_back(unit(0, -1, 5, p.r0, 0.0, p.r0, p.k_yaw, p.c_yaw));
  WheelsetContact c = contact(0, p.r0, p.axle_load);
  c.lateral_creep = p.f22;
  c.gravitational_stiffness = p.k_gy;
  if (p.wheelset_yaw) {
    c.longitudinal_creep = p.f11;
    c.conicity = p.conicity;
  }
  d.wheelsets.push_back(c);
  return VehicleModel(std::move(d));
}

}  // namespace trainbridge::vehicle
