// Python bindings of the vehicle subsystem (trainbridge._core.vehicle).  Thin: no defaults, no
// logic beyond array shapes; trainbridge.vehicle is the public layer.
#include <memory>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "trainbridge/common/errors.hpp"
#include "trainbridge/coupling/isi_interface.hpp"
#include "trainbridge/vehicle/car_models.hpp"
#include "trainbridge/vehicle/vehicle_integrator.hpp"
#include "trainbridge/vehicle/vehicle_step.hpp"

namespace py = pybind11;

namespace trainbridge::bindings {

namespace {

using namespace trainbridge::vehicle;
using CArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Hands a matrix to numpy without copying; the array owns it.
py::array_t<double> take(RowMatrix&& m, std::vector<py::ssize_t> shape) {
  auto* heap = new RowMatrix(std::move(m));
  py::capsule owner(heap, [](void* p) { delete static_cast<RowMatrix*>(p); });
  return py::array_t<double>(shape, heap->data(), owner);
}

py::array_t<double> copy_matrix(const Matrix& m) {
  RowMatrix r = m;
  return take(std::move(r), {static_cast<py::ssize_t>(m.rows()), static_cast<py::ssize_t>(m.cols())});
}

Eigen::Map<const RowMatrix> excitation_view(const CArray& e, const VehicleModel& model) {
  TB_CHECK_ARG(e.ndim() == 3, "vehicle '", model.name(), "': excitation must have shape (n_steps+1, ",
               model.n_wheelsets(), ", 9), got ", e.ndim(), " dimensions");
  TB_CHECK_ARG(e.shape(1) == model.n_wheelsets() && e.shape(2) == excitation_channels, "vehicle '", model.name(),
               "': excitation must have shape (n_steps+1, ", model.n_wheelsets(), ", 9), got (", e.shape(0), ", ",
               e.shape(1), ", ", e.shape(2), ")");
  return Eigen::Map<const RowMatrix>(e.data(), e.shape(0), excitation_channels * model.n_wheelsets());
}

Eigen::Map<const RowMatrix> yaw_view(const std::optional<CArray>& y, const VehicleModel& model) {
  if (!y) return Eigen::Map<const RowMatrix>(nullptr, 0, model.n_wheelsets());
  TB_CHECK_ARG(y->ndim() == 2, "vehicle '", model.name(), "': rail_yaw must have shape (n_steps+1, n_wheelsets)");
  return Eigen::Map<const RowMatrix>(y->data(), y->shape(0), y->shape(1));
}

InitialState parse_initial(const std::string& s) {
  if (s == "static") return InitialState::static_equilibrium;
  if (s == "rest") return InitialState::rest;
  if (s == "given") return InitialState::given;
  throw InputError("initial must be 'static', 'rest' or 'given', got '" + s + "'");
}

PassOptions make_options(const std::string& initial, const std::optional<Vector>& u0, const std::optional<Vector>& v0,
                         bool keep_dofs, const std::optional<RowMatrix>& floor_points, bool check_wheel_loads,
                         const std::string& label) {
  PassOptions o;
  o.initial = parse_initial(initial);
  if (o.initial == InitialState::given) {
    TB_CHECK_ARG(u0 && v0, "initial='given' needs u0 and v0");
    o.u0 = *u0;
    o.v0 = *v0;
  }
  o.keep_dofs = keep_dofs;
  if (floor_points) o.floor_points = *floor_points;
  o.check_wheel_loads = check_wheel_loads;
  o.label = label;
  return o;
}

// A speed history (variable speed): the same arrays for every vehicle of a train.
void set_motion(PassOptions& o, const std::optional<Vector>& speeds, const std::optional<Vector>& accelerations,
                bool longitudinal_inertia) {
  if (speeds) o.speeds = *speeds;
  if (accelerations) o.accelerations = *accelerations;
  o.longitudinal_inertia = longitudinal_inertia;
}

// n_samples: rows of the pass (the forces may have been written to the caller's array instead).
py::dict response_dict(VehicleResponse&& r, const VehicleModel& model, Index n_points, py::ssize_t n_samples) {
  const auto N1 = n_samples;
  const auto nws = static_cast<py::ssize_t>(model.n_wheelsets());
  const auto n = static_cast<py::ssize_t>(model.n_dofs());
  py::dict d;
  if (r.forces.rows() == N1) d["forces"] = take(std::move(r.forces), {N1, nws, force_channels});
  if (r.u.rows() == N1) {  // stored (keep_dofs)
    d["u"] = take(std::move(r.u), {N1, n});
    d["v"] = take(std::move(r.v), {N1, n});
    d["a"] = take(std::move(r.a), {N1, n});
  }
  if (n_points > 0) d["floor_accelerations"] = take(std::move(r.floor_accel), {N1, static_cast<py::ssize_t>(n_points), 2});
  return d;
}

py::dict speed_terms_dict(const SpeedTerms& t) {
  py::dict d;
  d["C"] = copy_matrix(t.C);
  d["K"] = copy_matrix(t.K);
  d["X"] = copy_matrix(t.X);
  d["X_yaw"] = copy_matrix(t.X_yaw);
  d["F_u"] = copy_matrix(t.F_u);
  d["F_v"] = copy_matrix(t.F_v);
  d["F_e"] = copy_matrix(t.F_e);
  d["F_yaw"] = copy_matrix(t.F_yaw);
  d["P0"] = Vector(t.P0);
  return d;
}

}  // namespace

void bind_vehicle(py::module_& m) {
  py::class_<CarParameters>(m, "CarParameters", "Parameters of a 4- or 6-axle car (see car_models.hpp).")
      .def(py::init<>())
      .def_readwrite("name", &CarParameters::name)
      .def_readwrite("m_c", &CarParameters::m_c).def_readwrite("J_cx", &CarParameters::J_cx)
      .def_readwrite("J_cy", &CarParameters::J_cy).def_readwrite("J_cz", &CarParameters::J_cz)
      .def_readwrite("m_t", &CarParameters::m_t).def_readwrite("J_tx", &CarParameters::J_tx)
      .def_readwrite("J_ty", &CarParameters::J_ty).def_readwrite("J_tz", &CarParameters::J_tz)
      .def_readwrite("m_w", &CarParameters::m_w).def_readwrite("J_wx", &CarParameters::J_wx)
      .def_readwrite("J_wz", &CarParameters::J_wz)
      .def_readwrite("k1x", &CarParameters::k1x).def_readwrite("k1y", &CarParameters::k1y)
      .def_readwrite("k1z", &CarParameters::k1z).def_readwrite("c1x", &CarParameters::c1x)
      .def_readwrite("c1y", &CarParameters::c1y).def_readwrite("c1z", &CarParameters::c1z)
      .def_readwrite("k2x", &CarParameters::k2x).def_readwrite("k2y", &CarParameters::k2y)
      .def_readwrite("k2z", &CarParameters::k2z).def_readwrite("c2x", &CarParameters::c2x)
      .def_readwrite("c2y", &CarParameters::c2y).def_readwrite("c2z", &CarParameters::c2z)
      .def_readwrite("b1", &CarParameters::b1).def_readwrite("b2", &CarParameters::b2)
      .def_readwrite("l_c", &CarParameters::l_c).def_readwrite("l_t", &CarParameters::l_t)
      .def_readwrite("h1", &CarParameters::h1).def_readwrite("h2", &CarParameters::h2)
      .def_readwrite("h3", &CarParameters::h3).def_readwrite("b0", &CarParameters::b0)
      .def_readwrite("r0", &CarParameters::r0).def_readwrite("length", &CarParameters::length)
      .def_readwrite("front_overhang", &CarParameters::front_overhang)
      .def_readwrite("floor_height", &CarParameters::floor_height)
      .def_readwrite("f22", &CarParameters::f22).def_readwrite("f11", &CarParameters::f11)
      .def_readwrite("conicity", &CarParameters::conicity).def_readwrite("k_gy", &CarParameters::k_gy)
      .def_readwrite("lateral", &CarParameters::lateral)
      .def_readwrite("wheelset_yaw", &CarParameters::wheelset_yaw)
      .def_readwrite("gravity", &CarParameters::gravity);

  py::class_<SprungMassParameters>(m, "SprungMassParameters", "One sprung mass per axle (lists, one entry per axle).")
      .def(py::init<>())
      .def_readwrite("name", &SprungMassParameters::name)
      .def_readwrite("offsets", &SprungMassParameters::offsets)
      .def_readwrite("sprung_mass", &SprungMassParameters::sprung_mass)
      .def_readwrite("stiffness", &SprungMassParameters::stiffness)
      .def_readwrite("damping", &SprungMassParameters::damping)
      .def_readwrite("unsprung_mass", &SprungMassParameters::unsprung_mass)
      .def_readwrite("length", &SprungMassParameters::length)
      .def_readwrite("b0", &SprungMassParameters::b0).def_readwrite("r0", &SprungMassParameters::r0)
      .def_readwrite("gravity", &SprungMassParameters::gravity);

  py::class_<TwoAxleCarParameters>(m, "TwoAxleCarParameters", "Two-axle car in the vertical plane (half car).")
      .def(py::init<>())
      .def_readwrite("name", &TwoAxleCarParameters::name)
      .def_readwrite("m_c", &TwoAxleCarParameters::m_c).def_readwrite("J_cy", &TwoAxleCarParameters::J_cy)
      .def_readwrite("k", &TwoAxleCarParameters::k).def_readwrite("c", &TwoAxleCarParameters::c)
      .def_readwrite("m_w", &TwoAxleCarParameters::m_w).def_readwrite("l", &TwoAxleCarParameters::l)
      .def_readwrite("length", &TwoAxleCarParameters::length)
      .def_readwrite("front_overhang", &TwoAxleCarParameters::front_overhang)
      .def_readwrite("b0", &TwoAxleCarParameters::b0).def_readwrite("r0", &TwoAxleCarParameters::r0)
      .def_readwrite("gravity", &TwoAxleCarParameters::gravity);

  py::class_<MovingForceParameters>(m, "MovingForceParameters", "Axle loads at fixed offsets (no DOFs).")
      .def(py::init<>())
      .def_readwrite("name", &MovingForceParameters::name)
      .def_readwrite("offsets", &MovingForceParameters::offsets)
      .def_readwrite("axle_loads", &MovingForceParameters::axle_loads)
      .def_readwrite("length", &MovingForceParameters::length)
      .def_readwrite("b0", &MovingForceParameters::b0).def_readwrite("r0", &MovingForceParameters::r0);

  py::class_<WheelsetParameters>(m, "WheelsetParameters", "A single wheelset held to a rigid moving frame.")
      .def(py::init<>())
      .def_readwrite("name", &WheelsetParameters::name)
      .def_readwrite("m_w", &WheelsetParameters::m_w).def_readwrite("J_wx", &WheelsetParameters::J_wx)
      .def_readwrite("J_wz", &WheelsetParameters::J_wz)
      .def_readwrite("axle_load", &WheelsetParameters::axle_load)
      .def_readwrite("k_y", &WheelsetParameters::k_y).def_readwrite("c_y", &WheelsetParameters::c_y)
      .def_readwrite("k_yaw", &WheelsetParameters::k_yaw).def_readwrite("c_yaw", &WheelsetParameters::c_yaw)
      .def_readwrite("f11", &WheelsetParameters::f11).def_readwrite("f22", &WheelsetParameters::f22)
      .def_readwrite("conicity", &WheelsetParameters::conicity).def_readwrite("k_gy", &WheelsetParameters::k_gy)
      .def_readwrite("wheelset_yaw", &WheelsetParameters::wheelset_yaw)
      .def_readwrite("b0", &WheelsetParameters::b0).def_readwrite("r0", &WheelsetParameters::r0)
      .def_readwrite("gravity", &WheelsetParameters::gravity);

  py::class_<VehicleModel>(m, "VehicleModel", "Immutable vehicle: constant matrices and wheel-rail maps.")
      .def_property_readonly("name", &VehicleModel::name)
      .def_property_readonly("kind", &VehicleModel::kind)
      .def_property_readonly("n_dofs", &VehicleModel::n_dofs)
      .def_property_readonly("n_wheelsets", &VehicleModel::n_wheelsets)
      .def_property_readonly("dof_labels", &VehicleModel::dof_labels)
      .def_property_readonly("M", [](const VehicleModel& v) { return copy_matrix(v.mass()); },
                             "(n_dofs, n_dofs) mass matrix [kg, kg m^2]")
      .def_property_readonly("C", [](const VehicleModel& v) { return copy_matrix(v.damping()); },
                             "(n_dofs, n_dofs) suspension damping matrix (no creep)")
      .def_property_readonly("K", [](const VehicleModel& v) { return copy_matrix(v.stiffness()); },
                             "(n_dofs, n_dofs) suspension stiffness matrix (no creep)")
      .def_property_readonly("wheelset_offsets", &VehicleModel::wheelset_offsets,
                             "(n_wheelsets,) axle offsets behind the leading reference point [m]")
      .def_property_readonly("static_wheel_loads", [](const VehicleModel& v) { return RowMatrix(v.static_wheel_loads()); },
                             "(n_wheelsets, 2) static [P_left, P_right] [N]")
      .def_property_readonly("half_contact_distance", &VehicleModel::half_contact_distance)
      .def_property_readonly("wheel_radius", &VehicleModel::wheel_radius)
      .def_property_readonly("length", &VehicleModel::length)
      .def_property_readonly("total_mass", &VehicleModel::total_mass)
      .def_property_readonly("has_creep", &VehicleModel::has_creep)
      .def_property_readonly("has_wheelset_yaw", &VehicleModel::has_wheelset_yaw)
      .def_property_readonly("floor_height", [](const VehicleModel& v) { return v.description().floor_height; })
      .def_property_readonly("has_car_body", &VehicleModel::has_car_body)
      .def(
          "floor_acceleration_map",
          [](const VehicleModel& v, const CArray& points) {
            TB_CHECK_ARG(points.ndim() == 2 && points.shape(1) == 2, "floor points: expected shape (k, 2), got ",
                         points.ndim(), " dimensions");
            return copy_matrix(v.floor_acceleration_map(
                Eigen::Map<const RowMatrix>(points.data(), points.shape(0), points.shape(1))));
          },
          py::arg("points"),
          "(2 k, n_dofs): rows [lateral, vertical] of each floor point (x, y) from the DOF accelerations, the map "
          "a pass applies for its floor accelerations")
      .def(
          "full_matrices",
          [](const VehicleModel& v, double speed) {
            const FullMatrices f = v.full_matrices(speed);
            py::dict d;
            d["speed"] = f.speed;
            d["M"] = copy_matrix(f.M);
            d["C"] = copy_matrix(f.C);
            d["K"] = copy_matrix(f.K);
            d["dof_labels"] = f.dof_labels;
            d["rail_dofs"] = f.rail_dofs;
            d["car_body"] = f.car_body;
            return d;
          },
          py::arg("speed"),
          "The matrices before the rail-following DOFs are eliminated, at a speed (the creep damping"
          " 2 f22 / V acts against a massless rail-lateral DOF per wheelset): a dict with M, C, K (n, n),"
          " dof_labels, rail_dofs (per wheelset [z, roll, y] indices, -1 absent) and car_body ([Y, Z, U,"
          " V, W] indices, -1 absent).")
      .def_property_readonly(
          "bodies",
          [](const VehicleModel& v) {
            py::list out;
            for (const RigidBody& b : v.description().bodies) {
              py::dict d;
              d["name"] = b.name;
              d["mass"] = b.mass;
              d["inertia"] = py::make_tuple(b.Jx, b.Jy, b.Jz);
              d["offset"] = b.offset;
              d["height"] = b.height;
              py::list kinds;
              for (DofKind k : b.dofs)
                kinds.append(k == DofKind::independent ? "independent" : k == DofKind::rail ? "rail" : "absent");
              d["dofs"] = kinds;
              d["wheelset"] = b.wheelset;
              out.append(d);
            }
            return out;
          },
          "bodies as dicts: name, mass, inertia (Jx, Jy, Jz), offset, height, dofs (Y,Z,U,V,W kinds), wheelset")
      .def("speed_terms", [](const VehicleModel& v, double speed) { return speed_terms_dict(v.speed_terms(speed)); },
           py::arg("speed"),
           "Speed-dependent terms as a dict: C, K (n, n) with creep; X (n, 9 n_wheelsets) and X_yaw (n, n_wheelsets)"
           " forcing maps; F_u, F_v (4 n_wheelsets, n), F_e (4 n_wheelsets, 9 n_wheelsets), F_yaw"
           " (4 n_wheelsets, n_wheelsets) wheel-force maps and P0 (4 n_wheelsets,) static forces.");

  m.def(
      "vehicle_from_matrices",
      [](const std::string& name, const RowMatrix& M, const RowMatrix& C, const RowMatrix& K,
         const std::vector<std::string>& dof_labels, const std::vector<double>& offsets, const std::vector<int>& z,
         const std::vector<int>& roll, const std::vector<int>& y, const std::optional<RowMatrix>& static_wheel_loads,
         double gravity, double half_contact_distance, double wheel_radius, double length,
         const std::array<int, components_per_body>& car_body, double floor_height) {
        const std::size_t nw = offsets.size();
        TB_CHECK_SIZE("vehicle_from_matrices: z", nw, z.size());
        TB_CHECK_SIZE("vehicle_from_matrices: roll", nw, roll.size());
        TB_CHECK_SIZE("vehicle_from_matrices: y", nw, y.size());
        LinearVehicleSpec spec;
        spec.name = name;
        spec.M = M;
        spec.C = C;
        spec.K = K;
        spec.dof_labels = dof_labels;
        for (std::size_t w = 0; w < nw; ++w) spec.wheelsets.push_back({offsets[w], z[w], roll[w], y[w]});
        if (static_wheel_loads) spec.static_wheel_loads = *static_wheel_loads;
        spec.gravity = gravity;
        spec.half_contact_distance = half_contact_distance;
        spec.wheel_radius = wheel_radius;
        spec.length = length;
        spec.car_body = car_body;
        spec.floor_height = floor_height;
        return VehicleModel::from_matrices(spec);
      },
      py::arg("name"), py::arg("M"), py::arg("C"), py::arg("K"), py::arg("dof_labels"), py::arg("offsets"),
      py::arg("z"), py::arg("roll"), py::arg("y"), py::arg("static_wheel_loads"), py::arg("gravity"),
      py::arg("half_contact_distance"), py::arg("wheel_radius"), py::arg("length"), py::arg("car_body"),
      py::arg("floor_height"),
      "A vehicle (kind 'matrices') from full M, C, K (n, n); per wheelset its offset and the 0-based DOF"
      " indices that follow the rail (z required; roll, y -1 when absent); static_wheel_loads (n_wheelsets,"
      " 2) or None (from gravity); car_body: [Y, Z, U, V, W] DOF indices (-1 absent).");
  m.def("four_axle_car", &four_axle_car, py::arg("p"), "4-axle car: 19 DOFs (+4 wheelset yaw, or 6 planar).");
  m.def("six_axle_car", &six_axle_car, py::arg("p"), "6-axle car: 21 DOFs (+6 wheelset yaw, or 6 planar).");
  m.def("sprung_masses", &sprung_masses, py::arg("p"), "One sprung mass per axle: one DOF per axle.");
  m.def("two_axle_car", &two_axle_car, py::arg("p"), "Two-axle half car: bounce and pitch.");
  m.def("moving_forces", &moving_forces, py::arg("p"), "Constant axle loads: no DOF.");
  m.def("single_wheelset", &single_wheelset, py::arg("p"), "One wheelset with lateral (and yaw) DOFs.");
  m.def("lift_off_message", &lift_off_message, py::arg("who"), py::arg("wheelset"), py::arg("side"), py::arg("load"),
        py::arg("time"), py::arg("step"),
        "The report of a wheel that lifts off, as the vehicle integrator and the coupled solver raise it: wheelset\n"
        "from 0 (reported from 1), side 0 left / 1 right, load P [N] at time [s] of step.");

  py::class_<VehicleIntegrator>(m, "VehicleIntegrator",
                                "Newmark/HHT integrator of one vehicle for a speed and time step (factorised once).")
      .def(py::init([](const VehicleModel& model, double speed, double dt, double beta, double gamma, double alpha) {
             NewmarkParameters p;
             p.beta = beta;
             p.gamma = gamma;
             p.alpha = alpha;
             return VehicleIntegrator(model, speed, dt, p);
           }),
           py::arg("model"), py::arg("speed"), py::arg("dt"), py::arg("beta"), py::arg("gamma"), py::arg("alpha"))
      .def_property_readonly("speed", &VehicleIntegrator::speed)
      .def_property_readonly("dt", &VehicleIntegrator::dt)
      .def_property_readonly("pitch_inertia", &VehicleIntegrator::pitch_inertia,
                             "(n_dofs,) pitch moment per unit train acceleration, -m h at each body's pitch DOF [N m s^2/m]")
      .def_property_readonly("model", &VehicleIntegrator::model, py::return_value_policy::reference_internal)
      .def(
          "run",
          [](const VehicleIntegrator& self, const CArray& excitation, const std::optional<CArray>& rail_yaw,
             const std::string& initial, const std::optional<Vector>& u0, const std::optional<Vector>& v0,
             bool keep_dofs, const std::optional<RowMatrix>& floor_points, bool check_wheel_loads,
             const std::string& label, const std::optional<Vector>& speeds, const std::optional<Vector>& accelerations,
             bool longitudinal_inertia) {
            const VehicleModel& model = self.model();
            const auto E = excitation_view(excitation, model);
            const auto Y = yaw_view(rail_yaw, model);
            PassOptions opt = make_options(initial, u0, v0, keep_dofs, floor_points, check_wheel_loads, label);
            set_motion(opt, speeds, accelerations, longitudinal_inertia);
            VehicleResponse r;
            {
              py::gil_scoped_release release;
              r = self.run(E, Y, opt);
            }
            const auto rows = static_cast<py::ssize_t>(r.forces.rows());
            return response_dict(std::move(r), model, opt.floor_points.rows(), rows);
          },
          py::arg("excitation"), py::arg("rail_yaw"), py::arg("initial"), py::arg("u0"), py::arg("v0"),
          py::arg("keep_dofs"), py::arg("floor_points"), py::arg("check_wheel_loads"), py::arg("label"),
          py::arg("speeds"), py::arg("accelerations"), py::arg("longitudinal_inertia"),
          "One whole-run pass.  speeds, accelerations: (n_steps+1,) a speed that changes [m/s, m/s^2]"
          " (None: the integrator's constant speed); longitudinal_inertia: the pitch moments -m h a.  excitation: (n_steps+1, n_wheelsets, 9) float64 [z, dz, ddz, theta, dtheta,"
          " ddtheta, y, dy, ddy]; rail_yaw: (n_steps+1, n_wheelsets) or None; floor_points: (k, 2) or None."
          " Returns a dict: forces (n_steps+1, n_wheelsets, 4) [P_left, P_right, H_left, H_right]; u, v, a"
          " (n_steps+1, n_dofs) when keep_dofs; floor_accelerations (n_steps+1, k, 2) [lateral, vertical].");

  m.def(
      "run_train",
      [](const std::vector<const VehicleIntegrator*>& integrators, const std::vector<CArray>& excitations,
         const std::vector<std::optional<CArray>>& rail_yaw, const std::vector<std::string>& labels,
         const std::string& initial, const std::vector<std::optional<Vector>>& u0,
         const std::vector<std::optional<Vector>>& v0, bool keep_dofs, const std::optional<RowMatrix>& floor_points,
         bool check_wheel_loads, int n_threads) {
        const std::size_t n = integrators.size();
        TB_CHECK_SIZE("run_train: excitations", n, excitations.size());
        TB_CHECK_SIZE("run_train: rail_yaw", n, rail_yaw.size());
        TB_CHECK_SIZE("run_train: labels", n, labels.size());
        TB_CHECK_SIZE("run_train: u0", n, u0.size());
        TB_CHECK_SIZE("run_train: v0", n, v0.size());
        std::vector<TrainJob> jobs(n);
        for (std::size_t k = 0; k < n; ++k) {
          TB_CHECK_ARG(integrators[k] != nullptr, "run_train: integrator ", k, " is None");
          const VehicleModel& model = integrators[k]->model();
          jobs[k].integrator = integrators[k];
          const auto view = excitation_view(excitations[k], model);
          new (&jobs[k].excitation) ConstStridedMap(view.data(), view.rows(), view.cols(), Eigen::OuterStride<>(view.cols()));
          new (&jobs[k].rail_yaw) Eigen::Map<const RowMatrix>(yaw_view(rail_yaw[k], model));
          const bool has_floor = floor_points && model.has_car_body();
          jobs[k].options = make_options(initial, u0[k], v0[k], keep_dofs,
                                         has_floor ? floor_points : std::nullopt, check_wheel_loads, labels[k]);
        }
        std::vector<VehicleResponse> results;
        {
          py::gil_scoped_release release;
          results = run_train(jobs, n_threads);
        }
        py::list out;
        for (std::size_t k = 0; k < n; ++k) {
          const auto rows = static_cast<py::ssize_t>(results[k].forces.rows());
          out.append(response_dict(std::move(results[k]), integrators[k]->model(), jobs[k].options.floor_points.rows(),
                                   rows));
        }
        return out;
      },
      py::arg("integrators"), py::arg("excitations"), py::arg("rail_yaw"), py::arg("labels"), py::arg("initial"),
      py::arg("u0"), py::arg("v0"), py::arg("keep_dofs"), py::arg("floor_points"), py::arg("check_wheel_loads"),
      py::arg("n_threads"),
      "Runs many vehicles (lists of equal length), in parallel over vehicles with the GIL released;"
      " n_threads 1 = serial in the calling thread, 0 = all cores.  Results (one dict per vehicle, as"
      " VehicleIntegrator.run) are identical whatever the thread count.  floor_points apply to every"
      " vehicle with a car body.");

  m.def(
      "run_train_on_track",
      [](const std::vector<const VehicleIntegrator*>& integrators, const std::vector<py::ssize_t>& first_wheelset,
         const CArray& irregularity, const std::optional<CArray>& deck, py::array forces,
         const std::vector<std::string>& labels, const std::string& initial, bool keep_dofs,
         const std::optional<RowMatrix>& floor_points, bool check_wheel_loads, int n_threads,
         const std::optional<Vector>& speeds, const std::optional<Vector>& accelerations, bool longitudinal_inertia) {
        const std::size_t n = integrators.size();
        TB_CHECK_SIZE("run_train_on_track: first_wheelset", n, first_wheelset.size());
        TB_CHECK_SIZE("run_train_on_track: labels", n, labels.size());
        TB_CHECK_ARG(irregularity.ndim() == 3 && irregularity.shape(2) == excitation_channels,
                     "run_train_on_track: irregularity must have shape (n_samples, n_wheelsets, 9)");
        const py::ssize_t ns = irregularity.shape(0), nw = irregularity.shape(1);
        if (deck)
          TB_CHECK_ARG(deck->ndim() == 3 && deck->shape(0) == ns && deck->shape(1) == nw &&
                           deck->shape(2) == excitation_channels,
                       "run_train_on_track: deck must have the shape of irregularity");
        // Written in place: a converted copy would silently drop the forces.
        TB_CHECK_ARG(forces.dtype().is(py::dtype::of<double>()) && (forces.flags() & py::array::c_style) &&
                         forces.writeable() && forces.ndim() == 3 && forces.shape(0) == ns && forces.shape(1) == nw &&
                         forces.shape(2) == force_channels,
                     "run_train_on_track: forces must be a writeable C-contiguous float64 array (n_samples, "
                     "n_wheelsets, 4)");
        coupling::TrainPassArrays arrays;
        arrays.n_samples = ns;
        arrays.n_wheelsets = nw;
        arrays.irregularity = irregularity.data();
        arrays.deck = deck ? deck->data() : nullptr;
        arrays.forces = static_cast<double*>(forces.mutable_data());
        std::vector<PassOptions> options(n);
        for (std::size_t k = 0; k < n; ++k) {
          TB_CHECK_ARG(integrators[k] != nullptr, "run_train_on_track: integrator ", k, " is None");
          const bool has_floor = floor_points && integrators[k]->model().has_car_body();
          options[k] = make_options(initial, std::nullopt, std::nullopt, keep_dofs,
                                    has_floor ? floor_points : std::nullopt, check_wheel_loads, labels[k]);
          set_motion(options[k], speeds, accelerations, longitudinal_inertia);
        }
        const std::vector<Index> first(first_wheelset.begin(), first_wheelset.end());
        std::vector<VehicleResponse> results;
        {
          py::gil_scoped_release release;
          results = coupling::run_train_pass(integrators, first, arrays, options, n_threads);
        }
        py::list out;
        for (std::size_t k = 0; k < n; ++k) {
          out.append(response_dict(std::move(results[k]), integrators[k]->model(), options[k].floor_points.rows(), ns));
        }
        return out;
      },
      py::arg("integrators"), py::arg("first_wheelset"), py::arg("irregularity"), py::arg("deck"), py::arg("forces"),
      py::arg("labels"), py::arg("initial"), py::arg("keep_dofs"), py::arg("floor_points"),
      py::arg("check_wheel_loads"), py::arg("n_threads"), py::arg("speeds"), py::arg("accelerations"),
      py::arg("longitudinal_inertia"),
      "A train pass over whole-train arrays, read and written in place: irregularity and deck (or None)"
      " (n_samples, n_wheelsets, 9), vehicle k on wheelsets first_wheelset[k] onwards, its excitation"
      " irregularity + deck added block by block; the wheel forces are written to forces (n_samples,"
      " n_wheelsets, 4).  Otherwise as run_train; the dicts carry u, v, a, floor_accelerations, no forces."
      "  speeds, accelerations (n_samples,): the train's speed history (every vehicle), as VehicleIntegrator.run.");
}

}  // namespace trainbridge::bindings
