#include "bindings.hpp"
#include "trainbridge/common/errors.hpp"
#include "trainbridge/common/library_versions.hpp"

namespace py = pybind11;

namespace trainbridge::bindings {

namespace {
// The exception classes live in trainbridge.errors (one hierarchy for Python and C++ errors).
void raise_as(const char* name, const char* message) {
  py::object cls = py::module_::import("trainbridge.errors").attr(name);
  PyErr_SetString(cls.ptr(), message);
}

// A solver error of a pass, with its step and time in the error's context.
void raise_at_step(const SolverError& e) {
  py::object cls = py::module_::import("trainbridge.errors").attr("SolverError");
  py::object error = cls(e.what(), py::arg("step") = e.step(), py::arg("time") = e.time());
  PyErr_SetObject(cls.ptr(), error.ptr());
}
}  // namespace

void bind_common(py::module_& m) {
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      raise_as("InputError", e.what());
    } catch (const SolverError& e) {
      if (e.has_step())
        raise_at_step(e);
      else
        raise_as("SolverError", e.what());
    }
  });
  m.def(
      "cholmod_version",
      []() {
        const std::array<int, 3> v = cholmod_version();
        return py::make_tuple(v[0], v[1], v[2]);
      },
      "CHOLMOD version (major, minor, patch) the core is linked against.");
}

}  // namespace trainbridge::bindings
