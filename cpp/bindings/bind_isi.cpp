// Bindings of the ISI convergence measure (trainbridge._core.isi): whole-history residual and deck
// sums computed in one pass without temporaries.  Used by trainbridge.isi and trainbridge.subsystems.
#include <optional>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "array_checks.hpp"
#include "bindings.hpp"
#include "trainbridge/common/errors.hpp"
#include "trainbridge/coupling/isi_interface.hpp"

namespace py = pybind11;

namespace trainbridge::bindings {

namespace {

// A float64 C-contiguous array used in place (no conversion copy, which would hide the result).
double* writable_in_place(py::array& a, const char* what) {
  const bool ok = a.dtype().is(py::dtype::of<double>()) && (a.flags() & py::array::c_style) && a.writeable();
  TB_CHECK_ARG(ok, what, ": expected a writeable C-contiguous float64 array (written in place)");
  return static_cast<double*>(a.mutable_data());
}

const double* readable_in_place(const py::array& a, const char* what) {
  const bool ok = a.dtype().is(py::dtype::of<double>()) && (a.flags() & py::array::c_style);
  TB_CHECK_ARG(ok, what, ": expected a C-contiguous float64 array");
  return static_cast<const double*>(a.data());
}

}  // namespace

void bind_isi(py::module_& m) {
  m.def(
      "force_residual",
      [](const py::array& target, const py::array& input, const py::array& forces, const py::array& static_forces,
         py::array residual) {
        require_shape(target, {-1, -1, -1}, "target (n_samples, n_wheelsets, channels)");
        const py::ssize_t ns = target.shape(0), nw = target.shape(1), nc = target.shape(2);
        require_shape(input, {ns, nw, nc}, "input");
        require_shape(forces, {ns, nw, nc}, "forces");
        require_shape(residual, {ns, nw, nc}, "residual");
        require_shape(static_forces, {nw, nc}, "static_forces (n_wheelsets, channels)");
        const double* t = readable_in_place(target, "target");
        const double* x = readable_in_place(input, "input");
        const double* f = readable_in_place(forces, "forces");
        const double* s = readable_in_place(static_forces, "static_forces");
        double* r = writable_in_place(residual, "residual");
        coupling::ForceResidualNorms out;
        {
          py::gil_scoped_release release;
          out = coupling::force_residual(t, x, f, s, r, ns, nw * nc);
        }
        return py::make_tuple(out.residual2, out.dynamic2);
      },
      py::arg("target"), py::arg("input"), py::arg("forces"), py::arg("static_forces"), py::arg("residual"),
      "residual = target - input (written in place; may be target or input) in one sweep; returns "
      "(sum residual^2, sum (forces - static_forces)^2), static_forces (n_wheelsets, channels) per row.");
  m.def(
      "deck_change",
      [](const py::array& deck, const std::optional<py::array>& before) {
        require_shape(deck, {-1, -1, deck_channels}, "deck (n_samples, n_contacts, 9)");
        const py::ssize_t ns = deck.shape(0), nc = deck.shape(1);
        if (before) require_shape(*before, {ns, nc, deck_channels}, "before");
        const double* d = readable_in_place(deck, "deck");
        const double* b = before ? readable_in_place(*before, "before") : nullptr;
        coupling::DeckChangeNorms out;
        {
          py::gil_scoped_release release;
          out = coupling::deck_change(d, b, ns, nc * deck_channels);
        }
        return py::make_tuple(Vector(Eigen::Map<const Vector>(out.change2, deck_channels)),
                              Vector(Eigen::Map<const Vector>(out.norm2, deck_channels)));
      },
      py::arg("deck"), py::arg("before"),
      "Per deck channel (sum (deck - before)^2, sum deck^2) over (n_samples, n_contacts, 9) C-contiguous "
      "float64 arrays, each (9,); before None: zero.");
  m.def(
      "combine_rows",
      [](const py::array& rows, const py::array& coefficients, py::ssize_t reference_row, py::array out) {
        require_shape(rows, {-1, -1}, "rows (n_rows, n)");
        const py::ssize_t nr = rows.shape(0), n = rows.shape(1);
        require_shape(coefficients, {nr}, "coefficients (n_rows,)");
        TB_CHECK_ARG(out.size() == n, "out: expected ", n, " values, got ", out.size());
        TB_CHECK_ARG(reference_row >= 0 && reference_row < nr, "reference_row: expected 0..", nr - 1, ", got ",
                     reference_row);
        const double* r = readable_in_place(rows, "rows");
        const double* c = readable_in_place(coefficients, "coefficients");
        double* o = writable_in_place(out, "out");
        double change2 = 0.0;
        {
          py::gil_scoped_release release;
          change2 = coupling::combine_rows(r, nr, n, c, reference_row, o);
        }
        return change2;
      },
      py::arg("rows"), py::arg("coefficients"), py::arg("reference_row"), py::arg("out"),
      "out = coefficients @ rows (written in place, any shape of n values) in one sweep; returns "
      "sum (out - rows[reference_row])^2.");
}

}  // namespace trainbridge::bindings
