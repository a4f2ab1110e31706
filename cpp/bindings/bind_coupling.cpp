// Bindings of the coupling area (trainbridge._core.coupling): the fully coupled train-bridge
// reference solver and the moving-mass bridge pass.  Thin: shapes are checked here, defaults and
// the user-facing API live in trainbridge.coupled (Python).
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "array_checks.hpp"
#include "bindings.hpp"
#include "trainbridge/common/channels.hpp"
#include "trainbridge/common/errors.hpp"
#include "trainbridge/coupling/coupled_solver.hpp"

namespace py = pybind11;

namespace trainbridge::bindings {

namespace {

using namespace trainbridge::coupling;

py::dict timing_dict(const CoupledTiming& t) {
  py::dict d;
  d["vehicles"] = t.vehicles;
  d["bridge_step"] = t.bridge_step;
  d["coupling"] = t.coupling;
  d["outputs"] = t.outputs;
  d["total"] = t.total;
  return d;
}

py::dict run_coupled_binding(bridge::BridgeIntegrator& bridge, const std::vector<const vehicle::VehicleIntegrator*>& vehicles,
                             const std::vector<std::string>& labels, DoubleArray position, IntArray track_line,
                             DoubleArray irregularity, const std::string& initial, std::vector<int> record_nodes,
                             bool record_velocity, bool keep_dofs, std::size_t cache_bytes,
                             std::shared_ptr<ElementSolveCache> cache, bool check_wheel_loads,
                             std::optional<DoubleArray> speed, std::optional<DoubleArray> acceleration,
                             bool longitudinal_inertia, std::optional<DoubleArray> longitudinal) {
  TB_CHECK_SIZE("labels (one per vehicle)", vehicles.size(), labels.size());
  py::ssize_t nw = 0;
  for (std::size_t k = 0; k < vehicles.size(); ++k) {
    TB_CHECK_ARG(vehicles[k] != nullptr, "vehicles[", k, "] is None");
    nw += vehicles[k]->model().n_wheelsets();
  }
  require_shape(irregularity, {-1, nw, deck_channels}, "irregularity (n_samples, n_wheelsets_total, 9)");
  const py::ssize_t ns = irregularity.shape(0);
  require_shape(position, {ns, nw}, "position (n_samples, n_wheelsets_total)");
  require_shape(track_line, {nw}, "track_line (n_wheelsets_total,)");
  CoupledInputs in;
  in.n_samples = ns;
  in.vehicles = vehicles;
  in.labels = labels;
  in.position = position.data();
  in.track_line.assign(track_line.data(), track_line.data() + nw);
  in.irregularity = irregularity.data();
  if (speed) {
    require_shape(*speed, {ns, nw}, "speed (n_samples, n_wheelsets_total)");
    in.speed = speed->data();
  }
  if (acceleration) {
    TB_CHECK_ARG(speed.has_value(), "run_coupled: acceleration needs speed");
    require_shape(*acceleration, {ns, nw}, "acceleration (n_samples, n_wheelsets_total)");
    in.acceleration = acceleration->data();
  }
  if (longitudinal) {
    require_shape(*longitudinal, {ns, nw}, "longitudinal (n_samples, n_wheelsets_total)");
    in.longitudinal = longitudinal->data();
  }
  CoupledOptions opt;
  opt.longitudinal_inertia = longitudinal_inertia;
  if (initial == "static")
    opt.initial = vehicle::InitialState::static_equilibrium;
  else if (initial == "rest")
    opt.initial = vehicle::InitialState::rest;
  else
    throw InputError("initial: expected 'static' or 'rest', got '" + initial + "'");
  opt.cache_bytes = cache_bytes;
  opt.cache = std::move(cache);
  opt.check_wheel_loads = check_wheel_loads;

  const auto nr = static_cast<py::ssize_t>(record_nodes.size());
  py::array_t<double> forces({ns, nw, py::ssize_t(force_channels)});
  py::array_t<double> contact_motion({ns, nw, py::ssize_t(deck_channels)});
  NodeHistoryArrays nodes(ns, nr, record_velocity);
  CoupledOutputs out;
  out.forces = forces.mutable_data();
  out.contact_motion = contact_motion.mutable_data();
  out.record_nodes = std::move(record_nodes);
  nodes.attach(out);
  py::list us, vs, as;
  if (keep_dofs) {
    for (const auto* vi : vehicles) {
      const auto n = static_cast<py::ssize_t>(vi->model().n_dofs());
      py::array_t<double> u({ns, n}), v({ns, n}), a({ns, n});
      out.vehicle_u.push_back(u.mutable_data());
      out.vehicle_v.push_back(v.mutable_data());
      out.vehicle_a.push_back(a.mutable_data());
      us.append(u);
      vs.append(v);
      as.append(a);
    }
  }
  {
    py::gil_scoped_release release;
    run_coupled(bridge, in, out, opt);
  }
  py::dict r;
  r["forces"] = forces;
  r["contact_motion"] = contact_motion;
  if (keep_dofs) {
    r["vehicle_u"] = us;
    r["vehicle_v"] = vs;
    r["vehicle_a"] = as;
  }
  nodes.store(r);
  r["timing"] = timing_dict(out.timing);
  r["cached_nodes"] = out.cached_nodes;
  r["fallback_solves"] = out.fallback_solves;
  return r;
}

py::dict moving_mass_binding(bridge::BridgeIntegrator& bridge, IntArray track_line, DoubleArray position,
                             DoubleArray speed, std::optional<DoubleArray> acceleration, DoubleArray forces,
                             std::optional<DoubleArray> contact_mass, std::optional<DoubleArray> contact_damping,
                             std::optional<DoubleArray> contact_stiffness, std::vector<int> record_nodes,
                             bool record_velocity, std::size_t cache_bytes, std::shared_ptr<ElementSolveCache> cache,
                             std::optional<DoubleArray> longitudinal) {
  bridge::ContactLoads loads = contact_loads(track_line, position, speed, acceleration, forces);
  const py::ssize_t ns = loads.n_samples, nc = loads.n_contacts;
  if (longitudinal) {
    require_shape(*longitudinal, {ns, nc}, "longitudinal (n_samples, n_contacts)");
    loads.longitudinal = longitudinal->data();
  }
  if (contact_mass) require_shape(*contact_mass, {nc, force_channels, load_channels}, "contact_mass (n_contacts, 4, 3)");
  if (contact_damping) require_shape(*contact_damping, {nc, force_channels, load_channels}, "contact_damping (n_contacts, 4, 3)");
  if (contact_stiffness) require_shape(*contact_stiffness, {nc, force_channels, load_channels}, "contact_stiffness (n_contacts, 4, 3)");
  ContactMatrices mats;
  mats.mass = contact_mass ? contact_mass->data() : nullptr;
  mats.damping = contact_damping ? contact_damping->data() : nullptr;
  mats.stiffness = contact_stiffness ? contact_stiffness->data() : nullptr;
  const auto nr = static_cast<py::ssize_t>(record_nodes.size());
  py::array_t<double> contact_motion({ns, nc, py::ssize_t(deck_channels)}), total({ns, nc, py::ssize_t(force_channels)});
  NodeHistoryArrays nodes(ns, nr, record_velocity);
  bridge::PassOutputs out;
  out.contact_motion = contact_motion.mutable_data();
  out.record_nodes = std::move(record_nodes);
  nodes.attach(out);
  BridgeTiming timing;
  {
    py::gil_scoped_release release;
    run_moving_mass_pass(bridge, loads, mats, out, total.mutable_data(), cache_bytes, &timing, std::move(cache));
  }
  py::dict r;
  r["contact_motion"] = contact_motion;
  r["total_forces"] = total;
  nodes.store(r);
  py::dict t;
  t["bridge_step"] = timing.trial_step;
  t["coupling"] = timing.correction;
  t["outputs"] = timing.outputs;
  r["timing"] = t;
  return r;
}

}  // namespace

void bind_coupling(py::module_& m) {
  m.attr("default_cache_bytes") = default_cache_bytes;
  py::class_<ElementSolveCache, std::shared_ptr<ElementSolveCache>>(
      m, "ElementSolveCache",
      "Solves S^-1 at the node DOFs of some track lines for one BridgeIntegrator, kept across runs.\n"
      "It refers to the integrator without keeping it alive: keep both together (trainbridge.coupled does).")
      .def(py::init([](const bridge::BridgeIntegrator& bridge, const std::vector<int>& track_lines,
                       std::size_t cache_bytes) {
             return std::make_shared<ElementSolveCache>(bridge, track_lines, cache_bytes);
           }),
           py::arg("bridge"), py::arg("track_lines"), py::arg("cache_bytes"),
           "bridge: the BridgeIntegrator whose factor is used; track_lines: the lines covered; cache_bytes: cap.")
      .def_property_readonly("capacity", &ElementSolveCache::capacity, "nodes it can hold")
      .def_property_readonly("cached_nodes", &ElementSolveCache::cached_nodes)
      .def_property_readonly("bytes", &ElementSolveCache::bytes);
  m.def("run_coupled", &run_coupled_binding, py::arg("bridge"), py::arg("vehicles"), py::arg("labels"),
        py::arg("position"), py::arg("track_line"), py::arg("irregularity"), py::arg("initial"),
        py::arg("record_nodes"), py::arg("record_velocity"), py::arg("keep_dofs"), py::arg("cache_bytes"),
        py::arg("cache"), py::arg("check_wheel_loads"), py::arg("speed"),
        py::arg("acceleration"), py::arg("longitudinal_inertia"), py::arg("longitudinal"),
        "Fully coupled train-bridge run (vehicles and bridge solved together every step, GIL released).\n"
        "bridge: BridgeIntegrator (its dt and Newmark parameters are used; its state is overwritten);\n"
        "vehicles: list of VehicleIntegrator (same dt, Newmark parameters and one speed) in train order;\n"
        "labels: one per vehicle, for errors; position: (n_samples, n_wheelsets_total) track abscissa of every\n"
        "wheelset [m], advancing by speed x dt per step; track_line: (n_wheelsets_total,) int;\n"
        "irregularity: (n_samples, n_wheelsets_total, 9) rail excitation of the track itself;\n"
        "initial: 'static' | 'rest' (vehicle initial state, as VehicleIntegrator.run); cache_bytes: cap of\n"
        "the element-solve cache, or cache: an ElementSolveCache of this integrator kept across runs (or None);\n"
        "speed, acceleration: (n_samples, n_wheelsets_total) a speed that changes (None: the vehicles' one speed),\n"
        "longitudinal_inertia: the pitch moments -m h a of the bodies; longitudinal: (n_samples, n_wheelsets_total)\n"
        "the longitudinal force of each wheelset on the rails along +s (a known bridge load) or None.  Returns a dict: forces (n_samples, n_wheelsets_total, 4) [P_left, P_right,\n"
        "H_left, H_right]; contact_motion (n_samples, n_wheelsets_total, 9) deck part of the excitation;\n"
        "vehicle_u/v/a: lists (per vehicle) of (n_samples, n_dofs) when keep_dofs; node_displacement,\n"
        "node_acceleration (and node_velocity) (n_samples, n_record, 6); timing dict [s]; cached_nodes;\n"
        "fallback_solves.");
  m.def("run_moving_mass_pass", &moving_mass_binding, py::arg("bridge"), py::arg("track_line"), py::arg("position"),
        py::arg("speed"), py::arg("acceleration"), py::arg("forces"), py::arg("contact_mass"),
        py::arg("contact_damping"), py::arg("contact_stiffness"), py::arg("record_nodes"), py::arg("record_velocity"),
        py::arg("cache_bytes"), py::arg("cache"), py::arg("longitudinal"),
        "Bridge pass from rest (as BridgeIntegrator.run_pass) with forces linear in the deck motion at each contact:\n"
        "F = forces + contact_mass d'' + contact_damping d' + contact_stiffness d, d = (z, theta, y) there.\n"
        "position, speed, acceleration (or None): (n_samples, n_contacts); forces: (n_samples, n_contacts, 4);\n"
        "contact_*: (n_contacts, 4, 3) or None (zero); cache: ElementSolveCache or None; longitudinal:\n"
        "(n_samples, n_contacts) the longitudinal forces on the rails or None.  Returns a dict: contact_motion (n_samples, n_contacts, 9),\n"
        "total_forces (n_samples, n_contacts, 4), node_displacement, node_acceleration (and node_velocity)\n"
        "(n_samples, n_record, 6), timing dict [s].  GIL released.");
  m.def(
      "wheelset_contact_mass",
      [](const vehicle::VehicleIntegrator& vi) {
        const std::vector<double> v = wheelset_contact_mass(vi);
        const auto nw = static_cast<py::ssize_t>(vi.model().n_wheelsets());
        py::array_t<double> out({nw, py::ssize_t(force_channels), py::ssize_t(load_channels)});
        std::copy(v.begin(), v.end(), out.mutable_data());
        return out;
      },
      py::arg("vehicle"),
      "(n_wheelsets, 4, 3): per wheelset the wheel-force change per unit deck acceleration (z'', theta'', y'')\n"
      "of its own contact, taken from the vehicle's force map F_e: the wheelset inertia that the moving-mass\n"
      "pass carries.");
}

}  // namespace trainbridge::bindings
