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
#include "trainbridge/bridge/load_triplets.hpp"
#include "trainbridge/bridge/modal_analysis.hpp"
#include "trainbridge/bridge/modal_integrator.hpp"
#include "trainbridge/bridge/modal_moving_force.hpp"
#include "trainbridge/bridge/newmark_integrator.hpp"
#include "trainbridge/bridge/sparse_solver.hpp"
#include "trainbridge/bridge/track_kinematics.hpp"
#include "trainbridge/common/channels.hpp"
#include "trainbridge/common/errors.hpp"

namespace py = pybind11;

namespace trainbridge::bindings {

using namespace trainbridge::bridge;

namespace {

// Triplets of an optional imported global matrix (full DOF numbering); its shape must be (6 n_nodes)^2.
MatrixTriplets imported_triplets(const std::optional<SparseMatrix>& matrix, Index n_full, const char* what) {
  return matrix ? imported_matrix_triplets(*matrix, n_full, what) : MatrixTriplets{};
}

// The modal moving-force kernel: every train at every speed, peaks and the modal histories of the
// cases asked for (trainbridge.moving_force validates and lays out the arguments).
py::dict moving_force_cases(std::shared_ptr<BridgeModel> model, int track_line, const Matrix& shapes,
                            const Vector& omega, const Vector& zeta, const RowMatrix& displacement_rows,
                            std::vector<int> displacement_group, int n_groups, const RowMatrix& acceleration_rows,
                            std::vector<int> acceleration_filter, std::vector<py::tuple> filters,
                            const RowMatrix& twist_rows, std::vector<Index> train_first,
                            std::vector<double> axle_offset, DoubleArray axle_channel, std::vector<double> speed,
                            std::vector<double> dt, std::vector<double> front_at_t0, std::vector<Index> n_samples,
                            std::vector<Index> history_cases, int threads,
                            std::optional<Matrix> displacement_residual, std::optional<Matrix> twist_residual,
                            std::vector<int> acceleration_group) {
  MovingForceModel mf;
  mf.acceleration_group = std::move(acceleration_group);
  if (displacement_residual) mf.displacement_residual = *displacement_residual;
  if (twist_residual) mf.twist_residual = *twist_residual;
  mf.model = std::move(model);
  mf.track_line = track_line;
  mf.shapes = shapes;
  mf.omega = omega;
  mf.zeta = zeta;
  mf.displacement_rows = displacement_rows;
  mf.displacement_group = std::move(displacement_group);
  mf.n_groups = n_groups;
  mf.acceleration_rows = acceleration_rows;
  mf.acceleration_filter = std::move(acceleration_filter);
  mf.twist_rows = twist_rows;
  for (const py::tuple& f : filters) {
    TB_CHECK_ARG(f.size() == 3, "filters: expected (sos, zi, padlen) tuples");
    ZeroPhaseFilter z;
    z.sos = f[0].cast<RowMatrix>();
    z.zi = f[1].cast<RowMatrix>();
    z.padlen = f[2].cast<Index>();
    mf.filters.push_back(std::move(z));
  }
  require_shape(axle_channel, {static_cast<py::ssize_t>(axle_offset.size()), load_channels}, "axle_channel (n_axles, 3)");
  MovingForceCases cases;
  cases.train_first = std::move(train_first);
  cases.axle_offset = std::move(axle_offset);
  cases.axle_channel.assign(axle_channel.data(), axle_channel.data() + axle_channel.size());
  cases.speed = std::move(speed);
  cases.dt = std::move(dt);
  cases.front_at_t0 = std::move(front_at_t0);
  cases.n_samples = std::move(n_samples);
  TB_CHECK_ARG(cases.train_first.size() >= 2, "train_first: expected n_trains + 1 >= 2 entries");
  const Index nt = cases.n_trains(), nv = cases.n_speeds(), m = omega.size(), ng = std::max(n_groups, 1);
  TB_CHECK_SIZE("n_samples (n_trains x n_speeds)", nt * nv, static_cast<Index>(cases.n_samples.size()));
  using IndexArray = py::array_t<Index>;
  py::array_t<double> disp({nt, nv, static_cast<Index>(ng)}), acc({nt, nv}), twist({nt, nv});
  IndexArray disp_row({nt, nv, static_cast<Index>(ng)}), disp_sample({nt, nv, static_cast<Index>(ng)});
  IndexArray acc_row({nt, nv}), acc_sample({nt, nv}), twist_row({nt, nv}), twist_sample({nt, nv});
  MovingForcePeaks peaks;
  peaks.displacement = disp.mutable_data();
  peaks.displacement_row = disp_row.mutable_data();
  peaks.displacement_sample = disp_sample.mutable_data();
  peaks.acceleration = acc.mutable_data();
  peaks.acceleration_row = acc_row.mutable_data();
  peaks.acceleration_sample = acc_sample.mutable_data();
  peaks.twist = twist.mutable_data();
  peaks.twist_row = twist_row.mutable_data();
  peaks.twist_sample = twist_sample.mutable_data();
  py::dict q_hist, a_hist;
  if (!history_cases.empty()) {
    peaks.modal_displacement.assign(static_cast<std::size_t>(nt * nv), nullptr);
    peaks.modal_acceleration.assign(static_cast<std::size_t>(nt * nv), nullptr);
    const Index nf = static_cast<Index>(mf.filters.size());
    for (Index c : history_cases) {
      TB_CHECK_ARG(c >= 0 && c < nt * nv, "history_cases: case ", c, " outside [0, ", nt * nv, ")");
      const Index n = cases.n_samples[static_cast<std::size_t>(c)];
      py::array_t<double> qh({n, m}), ah({nf, n, m});
      peaks.modal_displacement[static_cast<std::size_t>(c)] = qh.mutable_data();
      peaks.modal_acceleration[static_cast<std::size_t>(c)] = ah.mutable_data();
      q_hist[py::int_(c)] = qh;
      a_hist[py::int_(c)] = ah;
    }
  }
  {
    py::gil_scoped_release release;
    run_moving_force_cases(mf, cases, peaks, threads);
  }
  py::dict out;
  out["displacement"] = disp;
  out["displacement_row"] = disp_row;
  out["displacement_sample"] = disp_sample;
  out["acceleration"] = acc;
  out["acceleration_row"] = acc_row;
  out["acceleration_sample"] = acc_sample;
  out["twist"] = twist;
  out["twist_row"] = twist_row;
  out["twist_sample"] = twist_sample;
  out["modal_displacement"] = q_hist;
  out["modal_acceleration"] = a_hist;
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
                       std::optional<DoubleArray> moving_masses = std::nullopt,
                       std::optional<DoubleArray> longitudinal = std::nullopt) {
  ContactLoads loads = contact_loads(track_line, position, speed, acceleration, forces);
  const py::ssize_t ns = loads.n_samples, nc = loads.n_contacts;
  if (longitudinal) {
    require_shape(*longitudinal, {ns, nc}, "longitudinal (n_samples, n_contacts)");
    loads.longitudinal = longitudinal->data();
  }
  const auto nr = static_cast<py::ssize_t>(record_nodes.size());
  const auto nq = static_cast<py::ssize_t>(reaction_nodes.size());
  py::array_t<double> contact_motion({ns, nc, py::ssize_t(deck_channels)});
  NodeHistoryArrays nodes(ns, nr, record_velocity);
  py::array_t<double> reactions({ns, nq, py::ssize_t(6)});
  PassOutputs out;
  out.contact_motion = contact_motion.mutable_data();
  out.record_nodes = std::move(record_nodes);
  nodes.attach(out);
  out.reaction_nodes = std::move(reaction_nodes);
  if (nq > 0) out.reactions = reactions.mutable_data();
  if constexpr (std::is_same_v<Integrator, ModalBridgeIntegrator>) {
    MovingMasses mm;
    if (moving_masses) {
      require_shape(*moving_masses, {nc, load_channels, load_channels}, "moving_masses (n_contacts, 3, 3)");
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
  nodes.store(result);
  result["reactions"] = reactions;
  return result;
}

// Nodal loads of wheel forces at fixed positions as triplets (free DOF, sample, value), distributed
// as in a pass (bridge::contact_load_triplets).
py::tuple contact_load_triplets_impl(const BridgeModel& model, IntArray track_line, DoubleArray position,
                                     DoubleArray forces, std::optional<DoubleArray> longitudinal) {
  require_shape(position, {-1, -1}, "position (n_samples, n_contacts)");
  const py::ssize_t ns = position.shape(0), nc = position.shape(1);
  require_shape(track_line, {nc}, "track_line (n_contacts,)");
  require_shape(forces, {ns, nc, force_channels}, "forces (n_samples, n_contacts, 4)");
  if (longitudinal) require_shape(*longitudinal, {ns, nc}, "longitudinal (n_samples, n_contacts)");
  LoadTriplets t;
  {
    py::gil_scoped_release release;
    t = contact_load_triplets(model, ns, nc, track_line.data(), position.data(), forces.data(),
                              longitudinal ? longitudinal->data() : nullptr);
  }
  const auto n = static_cast<py::ssize_t>(t.values.size());
  return py::make_tuple(py::array_t<int>(n, t.dofs.data()), py::array_t<int>(n, t.samples.data()),
                        py::array_t<double>(n, t.values.data()));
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
  py::array_t<double> motion({ns, nc, py::ssize_t(deck_channels)});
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
           py::arg("rayleigh_stiffness"), py::arg("lumped_mass"), py::arg("imported_stiffness"),
           py::arg("imported_mass"), py::arg("imported_damping"), py::arg("node_labels"),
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
      .def("stiffness_residual", &BridgeModel::stiffness_residual, py::arg("b"), py::arg("x"),
           py::call_guard<py::gil_scoped_release>(),
           "b - (K + remainder) x for b, x (n_free, m): K with the rounding remainder of its assembly, every entry "
           "accumulated in about twice double precision (the residual of a refinement step at fine meshes).")
      .def_property_readonly("mass", [](const BridgeModel& self) { return self.mass(); })
      .def_property_readonly("damping", &BridgeModel::damping,
                             "sparse C = a_m M + a_k K + dashpots (without the modal damping part)")
      .def("with_modal_damping", &BridgeModel::with_modal_damping, py::arg("shapes"), py::arg("coefficients"),
           "A copy with modal damping (M Phi) diag(c) (M Phi)^T: shapes Phi (n_free, r) mass-normalised, "
           "coefficients c (r,) = 2 zeta omega.")
      .def_property_readonly("has_modal_damping", &BridgeModel::has_modal_damping)
      .def_property_readonly("modal_damping_shapes", [](const BridgeModel& self) { return Matrix(self.modal_damping_shapes()); })
      .def_property_readonly("modal_damping_coefficients",
                             [](const BridgeModel& self) { return Vector(self.modal_damping_coefficients()); })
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
      py::arg("model"), py::arg("n_modes"), py::arg("shift"), py::arg("tolerance"),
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
      .def_property_readonly("modal_damping_rank", &BridgeIntegrator::modal_damping_rank,
                             "modes in the low-rank (Woodbury) part of S; 0 without modal damping")
      .def_property_readonly("modal_damping_sparse", &BridgeIntegrator::modal_damping_sparse,
                             "whether the low-rank part is held sparse (modes each on one part of the structure)")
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
              bool record_velocity, std::vector<int> reaction_nodes, std::optional<DoubleArray> longitudinal) {
             return run_pass_impl(self, track_line, position, speed, acceleration, forces, std::move(record_nodes),
                                  record_velocity, std::move(reaction_nodes), std::nullopt, longitudinal);
           },
           py::arg("track_line"), py::arg("position"), py::arg("speed"),
           py::arg("acceleration"), py::arg("forces"), py::arg("record_nodes"), py::arg("record_velocity"),
           py::arg("reaction_nodes"), py::arg("longitudinal"),
           "Whole run from rest. position/speed/acceleration (n_samples, n_contacts), forces (n_samples, "
           "n_contacts, 4), longitudinal (n_samples, n_contacts) or None: the longitudinal force on the rails "
           "along +s at the rail head. Returns contact_motion (n_samples, n_contacts, 9), node histories (n_samples, "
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
           py::arg("record_velocity"), py::arg("reaction_nodes"), py::arg("moving_masses"),
           py::arg("longitudinal"),
           "As BridgeIntegrator.run_pass, by modal superposition; moving_masses (n_contacts, 3, 3) adds inertia "
           "moving with the deck on the channels (z, roll, lateral).");

  m.def("moving_force_cases", &moving_force_cases, py::arg("model"), py::arg("track_line"), py::arg("shapes"),
        py::arg("omega"), py::arg("zeta"), py::arg("displacement_rows"), py::arg("displacement_group"),
        py::arg("n_groups"), py::arg("acceleration_rows"), py::arg("acceleration_filter"), py::arg("filters"),
        py::arg("twist_rows"), py::arg("train_first"), py::arg("axle_offset"), py::arg("axle_channel"),
        py::arg("speed"), py::arg("dt"), py::arg("front_at_t0"), py::arg("n_samples"), py::arg("history_cases"),
        py::arg("threads"), py::arg("displacement_residual"), py::arg("twist_residual"),
        py::arg("acceleration_group"),
        "Modal moving-force response of every train at every speed by the exact per-mode propagator: peaks "
        "(displacement per group, filtered acceleration, twist) with their row and sample, and for "
        "history_cases the modal q (n_samples, m) and filtered q'' (n_filters, n_samples, m). "
        "displacement_residual (n_free, n_d) / twist_residual (n_free, n_t): residual influence vectors of the "
        "modes left out, added quasi-statically to those read-outs.");
  m.def("exact_step", [](double omega, double zeta, double dt) {
        const ExactStep e = exact_step(omega, zeta, dt);
        return py::make_tuple(e.a, e.b, e.c, e.d, e.ad, e.bd, e.cd, e.dd);
      }, py::arg("omega"), py::arg("zeta"), py::arg("dt"),
      "Coefficients (a, b, c, d, ad, bd, cd, dd) of the exact step of q'' + 2 zeta omega q' + omega^2 q = p, p "
      "linear over the step: q1 = a q0 + b v0 + c p0 + d p1, v1 = ad q0 + bd v0 + cd p0 + dd p1.");
  m.def("zero_phase_filter", [](DoubleArray x, const RowMatrix& sos, const RowMatrix& zi, Index padlen) {
        require_shape(x, {-1}, "x (n,)");
        TB_CHECK_ARG(sos.cols() == 6 && zi.rows() == sos.rows() && zi.cols() == 2 && sos.rows() <= 16,
                     "zero_phase_filter: sos (n, 6) and zi (n, 2), n <= 16");
        ZeroPhaseFilter f{sos, zi, padlen};
        py::array_t<double> y(x.size());
        std::copy(x.data(), x.data() + x.size(), y.mutable_data());
        std::vector<double> scratch(static_cast<std::size_t>(x.size() + 2 * std::max<Index>(padlen, 0)));
        zero_phase_filter(f, y.mutable_data(), x.size(), 1, scratch.data());
        return y;
      }, py::arg("x"), py::arg("sos"), py::arg("zi"), py::arg("padlen"),
      "The kernel's zero-phase filter on one signal (as scipy.signal.sosfiltfilt with padtype='odd').");
  m.def("static_influence_peaks",
        [](std::shared_ptr<BridgeModel> model, int track_line, const Matrix& influence, std::vector<int> group,
           int n_groups, std::vector<Index> train_first, std::vector<double> axle_offset, DoubleArray axle_channel,
           std::vector<double> front_start, std::vector<double> spacing, std::vector<Index> n_positions) {
          require_shape(axle_channel, {static_cast<py::ssize_t>(axle_offset.size()), load_channels}, "axle_channel (n_axles, 3)");
          TB_CHECK_ARG(train_first.size() >= 2, "train_first: expected n_trains + 1 >= 2 entries");
          MovingForceCases cases;
          cases.train_first = std::move(train_first);
          cases.axle_offset = std::move(axle_offset);
          cases.axle_channel.assign(axle_channel.data(), axle_channel.data() + axle_channel.size());
          const Index nt = cases.n_trains(), ng = std::max(n_groups, 1);
          py::array_t<double> peak({nt, ng});
          py::array_t<Index> row({nt, ng}), position({nt, ng});
          {
            py::gil_scoped_release release;
            static_influence_peaks(*model, track_line, influence, group, n_groups, cases, front_start, spacing,
                                   n_positions, peak.mutable_data(), row.mutable_data(), position.mutable_data());
          }
          return py::make_tuple(peak, row, position);
        },
        py::arg("model"), py::arg("track_line"), py::arg("influence"), py::arg("group"), py::arg("n_groups"),
        py::arg("train_first"), py::arg("axle_offset"), py::arg("axle_channel"), py::arg("front_start"),
        py::arg("spacing"), py::arg("n_positions"),
        "Quasi-static pass of the trains' axle loads: the largest influence read-out per group over the train "
        "front positions front_start + j spacing (j < n_positions), per train: (peak, row, position) (n_trains, "
        "n_groups).");
  m.def("contact_motion_from_histories", &contact_motion_from_histories_impl, py::arg("model"), py::arg("track_line"),
        py::arg("position"), py::arg("speed"), py::arg("acceleration"), py::arg("u"), py::arg("v"), py::arg("a"),
        "Deck motion (n_samples, n_contacts, 9) under moving contacts from node histories u, v, a (n_samples, "
        "n_nodes, 6) of a bridge solved elsewhere, exactly as a pass reports it (total time derivatives); fixed "
        "DOFs read as zero.");
  m.def("contact_load_triplets", &contact_load_triplets_impl, py::arg("model"), py::arg("track_line"), py::arg("position"),
        py::arg("forces"), py::arg("longitudinal"),
        "Nodal loads of wheel forces (n_samples, n_contacts, 4) (and longitudinal forces (n_samples, n_contacts) "
        "or None) at positions (n_samples, n_contacts) as triplets (free DOF, sample, value), distributed as in a "
        "pass.");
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
               solve_columns(self, x);
             }
             return x;
           }, py::arg("rhs"), "X = K^{-1} rhs for rhs (n_free, m), column by column.");
}

}  // namespace trainbridge::bindings
