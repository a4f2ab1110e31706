#pragma once
// Shape checks of numpy arguments and the moving-contact inputs shared by the binding areas.
#include <pybind11/numpy.h>

#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "trainbridge/bridge/newmark_integrator.hpp"
#include "trainbridge/common/channels.hpp"
#include "trainbridge/common/errors.hpp"

namespace trainbridge::bindings {

using DoubleArray = pybind11::array_t<double, pybind11::array::c_style | pybind11::array::forcecast>;
using IntArray = pybind11::array_t<int, pybind11::array::c_style | pybind11::array::forcecast>;

inline std::string shape_of(const pybind11::array& a) {
  std::ostringstream s;
  s << "(";
  for (pybind11::ssize_t k = 0; k < a.ndim(); ++k) s << (k ? ", " : "") << a.shape(k);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

// InputError "what: expected shape (.., ..), got (.., ..)"; a negative extent accepts any size.
inline void require_shape(const pybind11::array& a, std::vector<pybind11::ssize_t> want, const char* what) {
  bool ok = a.ndim() == static_cast<pybind11::ssize_t>(want.size());
  for (std::size_t k = 0; ok && k < want.size(); ++k)
    ok = want[k] < 0 || a.shape(static_cast<pybind11::ssize_t>(k)) == want[k];
  if (!ok) {
    std::ostringstream expected;
    expected << "(";
    for (std::size_t k = 0; k < want.size(); ++k)
      expected << (k ? ", " : "") << (want[k] < 0 ? std::string("any") : std::to_string(want[k]));
    expected << (want.size() == 1 ? ",)" : ")");
    throw InputError(detail::concat(what, ": expected shape ", expected.str(), ", got ", shape_of(a)));
  }
}

// The checked moving-contact inputs of a bridge pass, viewing the caller's arrays.
inline bridge::ContactLoads contact_loads(const IntArray& track_line, const DoubleArray& position,
                                          const DoubleArray& speed, const std::optional<DoubleArray>& acceleration,
                                          const DoubleArray& forces) {
  require_shape(position, {-1, -1}, "position (n_samples, n_contacts)");
  const pybind11::ssize_t ns = position.shape(0), nc = position.shape(1);
  require_shape(track_line, {nc}, "track_line (n_contacts,)");
  require_shape(speed, {ns, nc}, "speed (n_samples, n_contacts)");
  if (acceleration) require_shape(*acceleration, {ns, nc}, "acceleration (n_samples, n_contacts)");
  require_shape(forces, {ns, nc, force_channels}, "forces (n_samples, n_contacts, 4)");
  bridge::ContactLoads loads;
  loads.n_samples = ns;
  loads.n_contacts = nc;
  loads.track_line = track_line.data();
  loads.position = position.data();
  loads.speed = speed.data();
  loads.acceleration = acceleration ? acceleration->data() : nullptr;
  loads.forces = forces.data();
  return loads;
}

// The recorded-node histories of a pass, (n_samples, n_record, 6) each (velocity only when asked):
// allocated here, attached to any outputs struct with node_displacement / node_velocity /
// node_acceleration pointers (bridge::PassOutputs, coupling::CoupledOutputs), and stored in the
// result under those names.
struct NodeHistoryArrays {
  NodeHistoryArrays(pybind11::ssize_t n_samples, pybind11::ssize_t n_record, bool with_velocity)
      : displacement({n_samples, n_record, pybind11::ssize_t(bridge::dofs_per_node)}),
        velocity({with_velocity ? n_samples : 0, n_record, pybind11::ssize_t(bridge::dofs_per_node)}),
        acceleration({n_samples, n_record, pybind11::ssize_t(bridge::dofs_per_node)}),
        n_record(n_record),
        with_velocity(with_velocity) {}

  template <class Outputs>
  void attach(Outputs& out) {
    if (n_record == 0) return;
    out.node_displacement = displacement.mutable_data();
    out.node_acceleration = acceleration.mutable_data();
    if (with_velocity) out.node_velocity = velocity.mutable_data();
  }

  void store(pybind11::dict& result) const {
    result["node_displacement"] = displacement;
    result["node_acceleration"] = acceleration;
    if (with_velocity) result["node_velocity"] = velocity;
  }

  pybind11::array_t<double> displacement, velocity, acceleration;
  pybind11::ssize_t n_record;
  bool with_velocity;
};

}  // namespace trainbridge::bindings
