// Thin bindings of the bridge area: arrays in, arrays out; validation and defaults live in
// trainbridge.bridge (Python).
#include <optional>
#include <type_traits>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "array_checks.hpp"
#include "bindings.hpp"
#include "trainbridge/bridge/bridge_model.hpp"
#include "trainbridge/bridge/modal_analysis.hpp"
#include "trainbridge/bridge/modal_integrator.hpp"
#include "trainbridge/bridge/newmark_integrator.hpp"
#include "trainbridge/bridge/sparse_solver.hpp"
#include "trainbridge/bridge/track_kinematics.hpp"
#include "trainbridge/common/errors.hpp"

namespace py = pybind11;

namespace trainbridge::bindings {

using namespace trainbridge::bridge;

namespace {

// Triplets of an imported global matrix (full DOF numbering); its shape must be (6 n_nodes)^2.
MatrixTriplets imported_triplets(const std::optional<SparseMatrix>& matrix, Index n_full, const char* what) {
  MatrixTriplets out;
  if (!matrix) return out;
  TB_CHECK_ARG(matrix->rows() == n_full && matrix->cols() == n_full, what, ": expected shape (", n_full, ", ", n_full,
               ") (6 DOFs per node), got (", matrix->rows(), ", ", matrix->cols(), ")");
  out.rows.reserve(static_cast<std::size_t>(matrix->nonZeros()));
  out.cols.reserve(out.rows.capacity());
  out.values.reserve(out.rows.capacity());
  for (Index c = 0; c < matrix->outerSize(); ++c)
    for (SparseMatrix::InnerIterator it(*matrix, c); it; ++it) {
      out.rows.push_back(static_cast<int>(it.row()));
      out.cols.push_back(static_cast<int>(it.col()));
      out.values.push_back(it.value());
    }
  return out;
}

TrackInterpolation interpolation_from_name(const std::string& name) {
  if (name == "hermite") return TrackInterpolation::hermite;
  if (name == "linear") return TrackInterpolation::linear;
  throw InputError(detail::concat("track line interpolation: expected 'hermite' or 'linear', got '", name, "'"));
}

std::shared_ptr<BridgeModel> build_model(DoubleArray nodes, std::vector<SectionProperties> sections, IntArray elements,
                                         DoubleArray element_up, std::vector<SpringSpec> springs,
                                         std::vector<PointMassSpec> masses, IntArray fixed,
                                         std::vector<TrackLineSpec> track_lines, double rayleigh_mass,
                                         double rayleigh_stiffness, bool lumped_mass,
                                         std::optional<SparseMatrix> imported_stiffness,
                                         std::optional<SparseMatrix> imported_mass,
                                         std::optional<SparseMatrix> imported_damping,
                                         std::optional<std::vector<long long>> node_labels) {
  require_shape(nodes, {-1, 3}, "nodes");
  require_shape(elements, {-1, 3}, "elements (node_i, node_j, section)");
  require_shape(element_up, {elements.shape(0), 3}, "element_up");
  require_shape(fixed, {-1, 2}, "fixed (node, component)");
  BridgeSpec spec;
  auto n = nodes.unchecked<2>();
  spec.nodes.resize(static_cast<std::size_t>(n.shape(0)));
  for (py::ssize_t i = 0; i < n.shape(0); ++i) spec.nodes[static_cast<std::size_t>(i)] = {n(i, 0), n(i, 1), n(i, 2)};
  auto e = elements.unchecked<2>();
  auto up = element_up.unchecked<2>();
  spec.elements.resize(static_cast<std::size_t>(e.shape(0)));
  for (py::ssize_t i = 0; i < e.shape(0); ++i)
    spec.elements[static_cast<std::size_t>(i)] = {e(i, 0), e(i, 1), e(i, 2), {up(i, 0), up(i, 1), up(i, 2)}};
  auto f = fixed.unchecked<2>();
  for (py::ssize_t i = 0; i < f.shape(0); ++i) spec.fixed.push_back({f(i, 0), f(i, 1)});
  spec.sections = std::move(sections);
  spec.springs = std::move(springs);
  spec.masses = std::move(masses);
  spec.track_lines = std::move(track_lines);
  spec.damping = {rayleigh_mass, rayleigh_stiffness};
  spec.lumped_mass = lumped_mass;
  const Index n_full = dofs_per_node * static_cast<Index>(spec.nodes.size());
  spec.imported_stiffness = imported_triplets(imported_stiffness, n_full, "imported_stiffness");
  spec.imported_mass = imported_triplets(imported_mass, n_full, "imported_mass");
  spec.imported_damping = imported_triplets(imported_damping, n_full, "imported_damping");
  if (node_labels) spec.node_labels = std::move(*node_labels);
  py::gil_scoped_release release;
  return std::make_shared<BridgeModel>(spec);
}

template <typename Integrator>
py::dict run_pass_impl(Integrator& self, IntArray track_line, DoubleArray position, DoubleArray speed,
                       std::optional<DoubleArray> acceleration, DoubleArray forces, std::vector<int> record_nodes,
                       bool record_velocity, std::vector<int> reaction_nodes,
                       std::optional<DoubleArray> moving_masses = std::nullopt) {
  ContactLoads loads = contact_loads(track_line, position, speed, acceleration, forces);
  const py::ssize_t ns = loads.n_samples, nc = loads.n_contacts;
  const auto nr = static_cast<py::ssize_t>(record_nodes.size());
  const auto nq = static_cast<py::ssize_t>(reaction_nodes.size());
  py::array_t<double> contact_motion({ns, nc, py::ssize_t(9)});
  py::array_t<double> displacement({ns, nr, py::ssize_t(6)});
  py::array_t<double> acceleration_out({ns, nr, py::ssize_t(6)});
  py::array_t<double> velocity_out({record_velocity ? ns : 0, nr, py::ssize_t(6)});
  py::array_t<double> reactions({ns, nq, py::ssize_t(6)});
  PassOutputs out;
  out.contact_motion = contact_motion.mutable_data();
  out.record_nodes = std::move(record_nodes);
  if (nr > 0) {
    out.node_displacement = displacement.mutable_data();
    out.node_acceleration = acceleration_out.mutable_data();
    if (record_velocity) out.node_velocity = velocity_out.mutable_data();
  }
  out.reaction_nodes = std::move(reaction_nodes);
  if (nq > 0) out.reactions = reactions.mutable_data();
  if constexpr (std::is_same_v<Integrator, ModalBridgeIntegrator>) {
    MovingMasses mm;
    if (moving_masses) {
      require_shape(*moving_masses, {nc, 3, 3}, "moving_masses (n_contacts, 3, 3)");
      mm.matrices = moving_masses->data();
    }
    TB_CHECK_ARG(out.reaction_nodes.empty(), "modal pass: support reactions are not available in modal form");
    py::gil_scoped_release release;
    self.run_pass(loads, out, mm);
  } else {
    py::gil_scoped_release release;
    self.run_pass(loads, out);
  }
  py::dict result;
  result["contact_motion"] = contact_motion;
  result["node_displacement"] = displacement;
  result["node_acceleration"] = acceleration_out;
  if (record_velocity) result["node_velocity"] = velocity_out;
  result["reactions"] = reactions;
  return result;
}

// Nodal loads of wheel forces at fixed positions, as triplets (free DOF, sample, value): the
// distribution a pass uses (interpolate_contact + contact_nodal_loads); loads on fixed DOFs and
// contacts off every track line are dropped (they load nothing). Duplicates are left to the caller
// to sum (a sparse matrix constructor does).
py::tuple contact_load_triplets(const BridgeModel& model, IntArray track_line, DoubleArray position,
                                DoubleArray forces) {
  require_shape(position, {-1, -1}, "position (n_samples, n_contacts)");
  const py::ssize_t ns = position.shape(0), nc = position.shape(1);
  require_shape(track_line, {nc}, "track_line (n_contacts,)");
  require_shape(forces, {ns, nc, 4}, "forces (n_samples, n_contacts, 4)");
  const auto n_lines = static_cast<int>(model.track_lines().size());
  for (py::ssize_t c = 0; c < nc; ++c)
    TB_CHECK_ARG(track_line.data()[c] >= 0 && track_line.data()[c] < n_lines, "track line index ",
                 track_line.data()[c], " of contact ", c, " out of range [0, ", n_lines, ")");
  std::vector<int> dofs, samples;
  std::vector<double> values;
  {
    py::gil_scoped_release release;
    dofs.reserve(static_cast<std::size_t>(12 * ns * nc));
    samples.reserve(dofs.capacity());
    values.reserve(dofs.capacity());
    ContactInterpolation ci;
    double nodal[12];
    for (py::ssize_t k = 0; k < ns; ++k)
      for (py::ssize_t c = 0; c < nc; ++c) {
        interpolate_contact(model, track_line.data()[c], position.data()[k * nc + c], ci);
        if (!ci.on_bridge) continue;
        contact_nodal_loads(ci, forces.data() + 4 * (k * nc + c), nodal);
        for (int j = 0; j < 12; ++j) {
          const int d = ci.free_dofs[static_cast<std::size_t>(j)];
          if (d < 0 || nodal[j] == 0.0) continue;
          dofs.push_back(d);
          samples.push_back(static_cast<int>(k));
          values.push_back(nodal[j]);
        }
      }
  }
  const auto n = static_cast<py::ssize_t>(values.size());
  return py::make_tuple(py::array_t<int>(n, dofs.data()), py::array_t<int>(n, samples.data()),
                        py::array_t<double>(n, values.data()));
}

py::array_t<double> contact_motion_from_histories_impl(const BridgeModel& model, IntArray track_line,
                                                       DoubleArray position, DoubleArray speed,
                                                       std::optional<DoubleArray> acceleration, DoubleArray u,
                                                       DoubleArray v, DoubleArray a) {
  require_shape(position, {-1, -1}, "position (n_samples, n_contacts)");
  const py::ssize_t ns = position.shape(0), nc = position.shape(1);
  require_shape(track_line, {nc}, "track_line (n_contacts,)");
  require_shape(speed, {ns, nc}, "speed (n_samples, n_contacts)");
  if (acceleration) require_shape(*acceleration, {ns, nc}, "acceleration (n_samples, n_contacts)");
  const py::ssize_t nn = static_cast<py::ssize_t>(model.n_nodes());
  require_shape(u, {ns, nn, 6}, "u (n_samples, n_nodes, 6)");
  require_shape(v, {ns, nn, 6}, "v (n_samples, n_nodes, 6)");
  require_shape(a, {ns, nn, 6}, "a (n_samples, n_nodes, 6)");
  py::array_t<double> motion({ns, nc, py::ssize_t(9)});
  double* out = motion.mutable_data();
  const double* acc = acceleration ? acceleration->data() : nullptr;
  {
    py::gil_scoped_release release;
    contact_motion_from_histories(model, ns, nc, track_line.data(), position.data(), speed.data(), acc, u.data(),
                                  v.data(), a.data(), out);
  }
  return motion;
}

}  // namespace

void bind_bridge(py::module_& m) {
  py::class_<SectionProperties>(m, "SectionProperties")
      .def(py::init<>())
      .def_readwrite("E", &SectionProperties::E)
      .def_readwrite("G", &SectionProperties::G)
      .def_readwrite("A", &SectionProperties::A)
      .def_readwrite("Iy", &SectionProperties::Iy)
      .def_readwrite("Iz", &SectionProperties::Iz)
      .def_readwrite("J", &SectionProperties::J)
      .def_readwrite("rho", &SectionProperties::rho)
      .def_readwrite("polar_inertia", &SectionProperties::polar_inertia)
      .def_readwrite("added_mass", &SectionProperties::added_mass)
      .def_readwrite("added_polar_inertia", &SectionProperties::added_polar_inertia)
      .def_readwrite("shear_area_y", &SectionProperties::shear_area_y)
      .def_readwrite("shear_area_z", &SectionProperties::shear_area_z)
      .def_readwrite("name", &SectionProperties::name);
  py::class_<SpringSpec>(m, "SpringSpec")
      .def(py::init<>())
      .def_readwrite("node_i", &SpringSpec::node_i)
      .def_readwrite("node_j", &SpringSpec::node_j)
      .def_readwrite("stiffness", &SpringSpec::stiffness)
      .def_readwrite("damping", &SpringSpec::damping)
      .def_readwrite("name", &SpringSpec::name);
  py::class_<PointMassSpec>(m, "PointMassSpec")
      .def(py::init<>())
      .def_readwrite("node", &PointMassSpec::node)
      .def_readwrite("mass", &PointMassSpec::mass)
      .def_readwrite("rotary_inertia", &PointMassSpec::rotary_inertia);
  py::class_<TrackLineSpec>(m, "TrackLineSpec")
      .def(py::init<>())
      .def_readwrite("nodes", &TrackLineSpec::nodes)
      .def_readwrite("start_abscissa", &TrackLineSpec::start_abscissa)
      .def_readwrite("eccentricity", &TrackLineSpec::eccentricity)
      .def_readwrite("height", &TrackLineSpec::height)
      .def_readwrite("half_gauge", &TrackLineSpec::half_gauge)
      .def_property(
          "interpolation",
          [](const TrackLineSpec& self) {
            return std::string(self.interpolation == TrackInterpolation::hermite ? "hermite" : "linear");
          },
          [](TrackLineSpec& self, const std::string& name) { self.interpolation = interpolation_from_name(name); },
          "'hermite' (beam shape functions, needs ry, rz at the nodes) or 'linear' (chord; no rotations needed)")
      .def_readwrite("name", &TrackLineSpec::name);

  py::class_<BridgeModel, std::shared_ptr<BridgeModel>>(m, "BridgeModel")
      .def(py::init(&build_model), py::arg("nodes"), py::arg("sections"), py::arg("elements"), py::arg("element_up"),
           py::arg("springs"), py::arg("masses"), py::arg("fixed"), py::arg("track_lines"), py::arg("rayleigh_mass"),
           py::arg("rayleigh_stiffness"), py::arg("lumped_mass"), py::arg("imported_stiffness") = py::none(),
           py::arg("imported_mass") = py::none(), py::arg("imported_damping") = py::none(),
           py::arg("node_labels") = py::none(),
           "Assemble from nodes (n,3), elements (e,3: node_i, node_j, section; section -1 is a deck segment: "
           "geometry only), element_up (e,3), fixed (f,2). imported_*: global matrices (6n, 6n) in the full DOF "
           "numbering 6*node+component, added before the fixed DOFs are eliminated (damping joins the dashpots); "
           "node_labels (n,): node numbers used in messages.")
      .def_property_readonly("node_labels", [](const BridgeModel& self) {
        std::vector<long long> labels(static_cast<std::size_t>(self.n_nodes()));
        for (Index k = 0; k < self.n_nodes(); ++k) labels[static_cast<std::size_t>(k)] = self.node_label(static_cast<int>(k));
        return labels;
      }, "label of every node (the indices where none were given)")
      .def_property_readonly("discrete_damping", [](const BridgeModel& self) { return self.discrete_damping(); },
                             "dashpots and imported damping over the free DOFs (without Rayleigh)")
      .def_property_readonly("n_nodes", &BridgeModel::n_nodes)
      .def_property_readonly("n_free", &BridgeModel::n_free)
      .def_property_readonly("total_mass", &BridgeModel::total_mass)
      .def_property_readonly("dof_map", [](const BridgeModel& self) {
        return py::array_t<int>(static_cast<py::ssize_t>(self.dof_map().size()), self.dof_map().data());
      }, "free DOF number of each full DOF 6*node+component, -1 where fixed")
      .def_property_readonly("stiffness", [](const BridgeModel& self) { return self.stiffness(); })
      .def_property_readonly("mass", [](const BridgeModel& self) { return self.mass(); })
      .def_property_readonly("damping", &BridgeModel::damping)
      .def("describe_free_dof", &BridgeModel::describe_free_dof, py::arg("free"))
      .def("track_line_extent", [](const BridgeModel& self, int line) {
        TB_CHECK_ARG(line >= 0 && line < static_cast<int>(self.track_lines().size()), "track line index ", line,
                     " out of range");
        return py::make_tuple(self.track_lines()[line].s_begin(), self.track_lines()[line].s_end());
      }, py::arg("line"))
      .def_property_readonly("n_track_lines", [](const BridgeModel& self) { return self.track_lines().size(); });

  m.def("check_supported", &check_supported, py::arg("model"), py::call_guard<py::gil_scoped_release>(),
        "Raise SolverError naming the free DOFs if the stiffness matrix is singular.");
  m.def(
      "compute_modes",
      [](const BridgeModel& model, int n_modes, double shift, double tolerance) {
        ModalResult r;
        {
          py::gil_scoped_release release;
          r = compute_modes(model, n_modes, shift, tolerance);
        }
        return py::make_tuple(r.omega_squared, r.shapes, r.component_energy);
      },
      py::arg("model"), py::arg("n_modes"), py::arg("shift") = 0.0, py::arg("tolerance") = 1e-10,
      "Lowest modes: (omega^2 (m,), shapes (n_free, m) mass-normalised, energy share per component (m, 6)).");

  py::class_<BridgeIntegrator>(m, "BridgeIntegrator")
      .def(py::init([](std::shared_ptr<BridgeModel> model, double dt, double beta, double gamma, double alpha,
                       const std::string& solver) {
             NewmarkParameters p{beta, gamma, alpha};
             py::gil_scoped_release release;
             return std::make_unique<BridgeIntegrator>(std::move(model), dt, p, solver);
           }),
           py::arg("model"), py::arg("dt"), py::arg("beta"), py::arg("gamma"), py::arg("alpha"), py::arg("solver"))
      .def_property_readonly("dt", &BridgeIntegrator::dt)
      .def_property_readonly("iteration_matrix", [](const BridgeIntegrator& self) { return self.iteration_matrix(); })
      .def("reset", &BridgeIntegrator::reset)
      .def("initialize", &BridgeIntegrator::initialize, py::arg("load"))
      .def("set_state", &BridgeIntegrator::set_state, py::arg("u"), py::arg("v"), py::arg("a"))
      .def("step", &BridgeIntegrator::step, py::arg("load_current"), py::arg("load_next"),
           "One step under nodal loads (n_free,) at t_n and t_{n+1}.")
      .def_property_readonly("u", [](const BridgeIntegrator& self) { return Vector(self.state().u); })
      .def_property_readonly("v", [](const BridgeIntegrator& self) { return Vector(self.state().v); })
      .def_property_readonly("a", [](const BridgeIntegrator& self) { return Vector(self.state().a); })
      .def_property_readonly("t", [](const BridgeIntegrator& self) { return self.state().t; })
      .def("solve", [](BridgeIntegrator& self, const Vector& b) {
             Vector x(b.size());
             self.solver().solve(b, x);
             return x;
           }, py::arg("rhs"), "x = S^{-1} rhs with the factorised iteration matrix.")
      .def("run_pass",
           [](BridgeIntegrator& self, IntArray track_line, DoubleArray position, DoubleArray speed,
              std::optional<DoubleArray> acceleration, DoubleArray forces, std::vector<int> record_nodes,
              bool record_velocity, std::vector<int> reaction_nodes) {
             return run_pass_impl(self, track_line, position, speed, acceleration, forces, std::move(record_nodes),
                                  record_velocity, std::move(reaction_nodes));
           },
           py::arg("track_line"), py::arg("position"), py::arg("speed"),
           py::arg("acceleration"), py::arg("forces"), py::arg("record_nodes"), py::arg("record_velocity"),
           py::arg("reaction_nodes"),
           "Whole run from rest. position/speed/acceleration (n_samples, n_contacts), forces (n_samples, "
           "n_contacts, 4). Returns contact_motion (n_samples, n_contacts, 9), node histories (n_samples, "
           "n_record, 6), reactions (n_samples, n_reaction, 6).");

  py::class_<ModalBridgeIntegrator>(m, "ModalBridgeIntegrator")
      .def(py::init([](std::shared_ptr<BridgeModel> model, const Vector& omega_squared, const Matrix& shapes,
                       const Vector& damping_ratio, double dt, double beta, double gamma, double alpha) {
             return std::make_unique<ModalBridgeIntegrator>(std::move(model), omega_squared, shapes, damping_ratio, dt,
                                                            NewmarkParameters{beta, gamma, alpha});
           }),
           py::arg("model"), py::arg("omega_squared"), py::arg("shapes"), py::arg("damping_ratio"), py::arg("dt"),
           py::arg("beta"), py::arg("gamma"), py::arg("alpha"))
      .def_property_readonly("n_modes", &ModalBridgeIntegrator::n_modes)
      .def("run_pass", &run_pass_impl<ModalBridgeIntegrator>, py::arg("track_line"), py::arg("position"),
           py::arg("speed"), py::arg("acceleration"), py::arg("forces"), py::arg("record_nodes"),
           py::arg("record_velocity"), py::arg("reaction_nodes"), py::arg("moving_masses") = py::none(),
           "As BridgeIntegrator.run_pass, by modal superposition; moving_masses (n_contacts, 3, 3) adds inertia "
           "moving with the deck on the channels (z, roll, lateral).");

  m.def("contact_motion_from_histories", &contact_motion_from_histories_impl, py::arg("model"), py::arg("track_line"),
        py::arg("position"), py::arg("speed"), py::arg("acceleration"), py::arg("u"), py::arg("v"), py::arg("a"),
        "Deck motion (n_samples, n_contacts, 9) under moving contacts from node histories u, v, a (n_samples, "
        "n_nodes, 6) of a bridge solved elsewhere, exactly as a pass reports it (total time derivatives); fixed "
        "DOFs read as zero.");
  m.def("contact_load_triplets", &contact_load_triplets, py::arg("model"), py::arg("track_line"), py::arg("position"),
        py::arg("forces"),
        "Nodal loads of wheel forces (n_samples, n_contacts, 4) at positions (n_samples, n_contacts) as triplets "
        "(free DOF, sample, value), distributed as in a pass.");
  py::class_<CholmodSolver>(m, "StiffnessSolver", "K of a model factorised once by CHOLMOD, for static solves.")
      .def(py::init([](const BridgeModel& model) {
             auto solver = std::make_unique<CholmodSolver>();
             py::gil_scoped_release release;
             solver->factorize(model.stiffness());
             return solver;
           }),
           py::arg("model"))
      .def("solve", [](CholmodSolver& self, const Matrix& rhs) {
             Matrix x = rhs;
             {
               py::gil_scoped_release release;
               Vector column(x.rows());
               for (Index k = 0; k < x.cols(); ++k) {
                 column = x.col(k);
                 self.solve_in_place(column);
                 x.col(k) = column;
               }
             }
             return x;
           }, py::arg("rhs"), "X = K^{-1} rhs for rhs (n_free, m), column by column.");
}

}  // namespace trainbridge::bindings
