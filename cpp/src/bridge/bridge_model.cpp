#include "trainbridge/bridge/bridge_model.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "trainbridge/common/errors.hpp"

namespace trainbridge::bridge {

const char* dof_name(int component) {
  static const char* names[dofs_per_node] = {"ux", "uy", "uz", "rx", "ry", "rz"};
  return (component >= 0 && component < dofs_per_node) ? names[component] : "?";
}

namespace {

bool finite3(const std::array<double, 3>& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

std::string section_label(const SectionProperties& s, std::size_t index) {
  return s.name.empty() ? detail::concat("section ", index) : detail::concat("section '", s.name, "'");
}

void validate_section(const SectionProperties& s, std::size_t index) {
  const std::string label = section_label(s, index);
  const std::pair<const char*, double> positive[] = {{"E", s.E}, {"G", s.G},   {"A", s.A},
                                                     {"Iy", s.Iy}, {"Iz", s.Iz}, {"J", s.J}};
  for (const auto& [key, value] : positive)
    TB_CHECK_ARG(std::isfinite(value) && value > 0.0, label, ": ", key, " must be a positive finite number, got ",
                 value);
  const std::pair<const char*, double> non_negative[] = {{"rho", s.rho},
                                                         {"added_mass", s.added_mass},
                                                         {"added_polar_inertia", s.added_polar_inertia},
                                                         {"shear_area_y", s.shear_area_y},
                                                         {"shear_area_z", s.shear_area_z}};
  for (const auto& [key, value] : non_negative)
    TB_CHECK_ARG(std::isfinite(value) && value >= 0.0, label, ": ", key, " must be >= 0 and finite, got ", value);
  TB_CHECK_ARG(std::isfinite(s.polar_inertia), label, ": polar_inertia must be finite, got ", s.polar_inertia);
  TB_CHECK_ARG(mass_per_length(s) > 0.0, label, ": the mass per length (rho*A + added_mass) must be > 0, got ",
               mass_per_length(s));
  TB_CHECK_ARG(polar_inertia_per_length(s) > 0.0, label,
               ": the polar mass inertia per length must be > 0 (torsional inertia), got ",
               polar_inertia_per_length(s));
}

struct TripletSet {
  std::vector<Triplet> K, M, C;
};

void add_block(std::vector<Triplet>& out, const int* dofs, int n, const double* values, int ld) {
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      const double v = values[a + b * ld];
      if (v != 0.0) out.emplace_back(dofs[a], dofs[b], v);
    }
}

// The rounding remainder of assembled = sum of the triplets: each entry's sum formed exactly
// enough (Neumaier's compensated sum: high part s, error e), minus the assembled entry (s and it
// lie within a few ulps of each other, so s - assembled is exact). Entries without remainder are
// left out.
SparseMatrix assembly_remainder(std::vector<Triplet> parts, const SparseMatrix& assembled) {
  std::sort(parts.begin(), parts.end(), [](const Triplet& x, const Triplet& y) {
    return x.col() != y.col() ? x.col() < y.col() : x.row() < y.row();
  });
  std::vector<Triplet> remainder;
  for (std::size_t k = 0; k < parts.size();) {
    const int row = parts[k].row(), col = parts[k].col();
    double s = 0.0, e = 0.0;
    for (; k < parts.size() && parts[k].row() == row && parts[k].col() == col; ++k) {
      const double x = parts[k].value(), t = s + x;
      e += std::abs(s) >= std::abs(x) ? (s - t) + x : (x - t) + s;
      s = t;
    }
    const double r = (s - assembled.coeff(row, col)) + e;
    if (r != 0.0) remainder.emplace_back(row, col, r);
  }
  SparseMatrix out(assembled.rows(), assembled.cols());
  out.setFromTriplets(remainder.begin(), remainder.end());
  out.makeCompressed();
  return out;
}

}  // namespace

BridgeModel::BridgeModel(const BridgeSpec& spec) : rayleigh_(spec.damping) {
  n_nodes_ = static_cast<Index>(spec.nodes.size());
  TB_CHECK_ARG(n_nodes_ >= 2, "a bridge needs at least 2 nodes, got ", n_nodes_);
  TB_CHECK_ARG(!spec.elements.empty(),
               "a bridge needs at least one element (a beam element or a deck segment for the track), got none");
  TB_CHECK_ARG(std::isfinite(rayleigh_.mass_coefficient) && rayleigh_.mass_coefficient >= 0.0 &&
                   std::isfinite(rayleigh_.stiffness_coefficient) && rayleigh_.stiffness_coefficient >= 0.0,
               "Rayleigh coefficients must be >= 0 and finite, got a_m=", rayleigh_.mass_coefficient,
               " a_k=", rayleigh_.stiffness_coefficient);
  coordinates_.reserve(spec.nodes.size());
  for (std::size_t n = 0; n < spec.nodes.size(); ++n) {
    TB_CHECK_ARG(finite3(spec.nodes[n]), "node ", n, ": coordinates must be finite, got (", spec.nodes[n][0], ", ",
                 spec.nodes[n][1], ", ", spec.nodes[n][2], ")");
    coordinates_.emplace_back(spec.nodes[n][0], spec.nodes[n][1], spec.nodes[n][2]);
  }
  for (std::size_t s = 0; s < spec.sections.size(); ++s) validate_section(spec.sections[s], s);
  if (!spec.node_labels.empty()) {
    TB_CHECK_SIZE("node_labels (one per node)", spec.nodes.size(), spec.node_labels.size());
    node_labels_ = spec.node_labels;
  }

  const auto check_node = [&](int node, const char* what, std::size_t index) {
    TB_CHECK_ARG(node >= 0 && node < n_nodes_, what, " ", index, ": node index must be in [0, ", n_nodes_,
                 "), got ", node);
  };

  // --- DOF map: eliminate fixed DOFs.
  const Index n_full = dofs_per_node * n_nodes_;
  std::vector<int> fixed_flag(n_full, 0);
  for (std::size_t f = 0; f < spec.fixed.size(); ++f) {
    check_node(spec.fixed[f].node, "fixed DOF", f);
    TB_CHECK_ARG(spec.fixed[f].component >= 0 && spec.fixed[f].component < dofs_per_node, "fixed DOF ", f,
                 ": component must be in 0..5 (ux, uy, uz, rx, ry, rz), got ", spec.fixed[f].component);
    fixed_flag[dofs_per_node * spec.fixed[f].node + spec.fixed[f].component] = 1;
  }
  dof_map_.assign(n_full, -1);
  std::vector<int> fixed_row(n_full, -1);
  for (Index d = 0; d < n_full; ++d) {
    if (fixed_flag[d]) {
      fixed_row[d] = static_cast<int>(fixed_full_dofs_.size());
      fixed_full_dofs_.push_back(static_cast<int>(d));
    } else {
      dof_map_[d] = static_cast<int>(n_free_++);
    }
  }
  TB_CHECK_ARG(n_free_ > 0, "every DOF of the bridge is fixed: nothing can move");

  TripletSet full;
  // --- elements
  elements_.reserve(spec.elements.size());
  for (std::size_t e = 0; e < spec.elements.size(); ++e) {
    const BeamElementSpec& el = spec.elements[e];
    check_node(el.node_i, "element", e);
    check_node(el.node_j, "element", e);
    TB_CHECK_ARG(el.section == deck_segment || (el.section >= 0 && el.section < static_cast<int>(spec.sections.size())),
                 "element ", e, ": section index must be -1 (deck segment) or in [0, ", spec.sections.size(), "), got ",
                 el.section);
    TB_CHECK_ARG(finite3(el.up), "element ", e, ": up vector must be finite");
    const Vector3 xi = coordinates_[el.node_i], xj = coordinates_[el.node_j];
    const double length = (xj - xi).norm();
    TB_CHECK_ARG(length > 1e-9 * (1.0 + xi.norm()), "element ", e, ": zero length (nodes ", el.node_i, " and ",
                 el.node_j, " coincide)");
    Matrix3 r;
    try {
      r = element_rotation(xi, xj, Vector3(el.up[0], el.up[1], el.up[2]));
    } catch (const InputError& err) {
      throw InputError(detail::concat("element ", e, ": ", err.what()));
    }
    elements_.push_back({el.node_i, el.node_j, length, r, r.isIdentity(0.0), el.section == deck_segment});
    if (el.section == deck_segment) continue;  // geometry only
    const SectionProperties& s = spec.sections[el.section];
    const Matrix12 kg = to_global(local_stiffness(s, length), r);
    const Matrix12 mg = to_global(spec.lumped_mass ? local_lumped_mass(s, length) : local_consistent_mass(s, length), r);
    int dofs[12];
    for (int c = 0; c < 6; ++c) {
      dofs[c] = dofs_per_node * el.node_i + c;
      dofs[6 + c] = dofs_per_node * el.node_j + c;
    }
    add_block(full.K, dofs, 12, kg.data(), 12);
    add_block(full.M, dofs, 12, mg.data(), 12);
    total_mass_ += mass_per_length(s) * length;
  }
  // --- springs and dashpots
  for (std::size_t k = 0; k < spec.springs.size(); ++k) {
    const SpringSpec& sp = spec.springs[k];
    check_node(sp.node_i, "spring", k);
    if (sp.node_j >= 0) check_node(sp.node_j, "spring", k);
    TB_CHECK_ARG(sp.node_j != sp.node_i, "spring ", k, ": both ends on node ", sp.node_i);
    for (int c = 0; c < dofs_per_node; ++c) {
      TB_CHECK_ARG(std::isfinite(sp.stiffness[c]) && sp.stiffness[c] >= 0.0 && std::isfinite(sp.damping[c]) &&
                       sp.damping[c] >= 0.0,
                   "spring ", k, (sp.name.empty() ? "" : " '"), sp.name, (sp.name.empty() ? "" : "'"), ": ",
                   dof_name(c), " stiffness and damping must be >= 0 and finite, got ", sp.stiffness[c], " and ",
                   sp.damping[c]);
      const int a = dofs_per_node * sp.node_i + c;
      if (sp.node_j < 0) {
        if (sp.stiffness[c] != 0.0) full.K.emplace_back(a, a, sp.stiffness[c]);
        if (sp.damping[c] != 0.0) full.C.emplace_back(a, a, sp.damping[c]);
      } else {
        const int b = dofs_per_node * sp.node_j + c;
        const double kv = sp.stiffness[c], cv = sp.damping[c];
        if (kv != 0.0) {
          full.K.emplace_back(a, a, kv);
          full.K.emplace_back(b, b, kv);
          full.K.emplace_back(a, b, -kv);
          full.K.emplace_back(b, a, -kv);
        }
        if (cv != 0.0) {
          full.C.emplace_back(a, a, cv);
          full.C.emplace_back(b, b, cv);
          full.C.emplace_back(a, b, -cv);
          full.C.emplace_back(b, a, -cv);
        }
      }
    }
    if (sp.node_j < 0) ground_springs_.push_back(sp);
  }
  // --- point masses
  for (std::size_t p = 0; p < spec.masses.size(); ++p) {
    const PointMassSpec& pm = spec.masses[p];
    check_node(pm.node, "point mass", p);
    TB_CHECK_ARG(std::isfinite(pm.mass) && pm.mass >= 0.0 && finite3(pm.rotary_inertia) &&
                     pm.rotary_inertia[0] >= 0.0 && pm.rotary_inertia[1] >= 0.0 && pm.rotary_inertia[2] >= 0.0,
                 "point mass ", p, ": mass and rotary inertias must be >= 0 and finite");
    for (int c = 0; c < 3; ++c) {
      if (pm.mass != 0.0) full.M.emplace_back(dofs_per_node * pm.node + c, dofs_per_node * pm.node + c, pm.mass);
      const double j = pm.rotary_inertia[c];
      if (j != 0.0) full.M.emplace_back(dofs_per_node * pm.node + 3 + c, dofs_per_node * pm.node + 3 + c, j);
    }
    total_mass_ += pm.mass;
  }

  // --- matrices imported from another FE program, in the full DOF numbering
  const auto import = [&](const MatrixTriplets& in, const char* what, std::vector<Triplet>& out) {
    TB_CHECK_ARG(in.rows.size() == in.values.size() && in.cols.size() == in.values.size(), what,
                 ": rows, cols and values must have one entry per triplet, got ", in.rows.size(), ", ",
                 in.cols.size(), " and ", in.values.size());
    out.reserve(out.size() + in.values.size());
    for (std::size_t k = 0; k < in.values.size(); ++k) {
      const int r = in.rows[k], c = in.cols[k];
      TB_CHECK_ARG(r >= 0 && r < n_full && c >= 0 && c < n_full, what, ": entry ", k, " at (", r, ", ", c,
                   "): DOF index must be in [0, ", n_full, ") (6 per node, ", n_nodes_, " nodes)");
      TB_CHECK_ARG(std::isfinite(in.values[k]), what, ": entry ", k, " at (", r, ", ", c, ") (node ",
                   node_label(r / dofs_per_node), " ", dof_name(r % dofs_per_node), ", node ",
                   node_label(c / dofs_per_node), " ", dof_name(c % dofs_per_node), ") is not finite: ", in.values[k]);
      if (in.values[k] != 0.0) out.emplace_back(r, c, in.values[k]);
    }
  };
  import(spec.imported_stiffness, "imported stiffness", full.K);
  import(spec.imported_mass, "imported mass", full.M);
  import(spec.imported_damping, "imported damping", full.C);
  for (std::size_t k = 0; k < spec.imported_mass.values.size(); ++k) {
    const int r = spec.imported_mass.rows[k], c = spec.imported_mass.cols[k];
    if (r % dofs_per_node == 0 && c % dofs_per_node == 0 && dof_map_[r] >= 0 && dof_map_[c] >= 0)
      total_mass_ += spec.imported_mass.values[k];
  }

  // --- split into free-free and fixed-free blocks
  const Index n_fixed = static_cast<Index>(fixed_full_dofs_.size());
  const auto split = [&](const std::vector<Triplet>& in, SparseMatrix& ff, SparseMatrix& rf) {
    std::vector<Triplet> a, b;
    a.reserve(in.size());
    for (const Triplet& t : in) {
      const int r = dof_map_[t.row()], c = dof_map_[t.col()];
      if (r >= 0 && c >= 0)
        a.emplace_back(r, c, t.value());
      else if (r < 0 && c >= 0)
        b.emplace_back(fixed_row[t.row()], c, t.value());
    }
    ff.resize(n_free_, n_free_);
    ff.setFromTriplets(a.begin(), a.end());
    rf.resize(n_fixed, n_free_);
    rf.setFromTriplets(b.begin(), b.end());
  };
  SparseMatrix K, M;
  split(full.K, K, K_rf_);
  split(full.M, M, M_rf_);
  split(full.C, C_discrete_, C_rf_);
  C_discrete_.makeCompressed();

  // One pattern for K and M: adding an explicit-zero multiple keeps the union pattern.
  K_ = K + 0.0 * M;
  M_ = M + 0.0 * K;
  K_.makeCompressed();
  M_.makeCompressed();
  TB_CHECK_ARG(K_.nonZeros() == M_.nonZeros(), "internal: K and M patterns differ");
  {
    std::vector<Triplet> free_free;
    free_free.reserve(full.K.size());
    for (const Triplet& t : full.K) {
      const int r = dof_map_[t.row()], c = dof_map_[t.col()];
      if (r >= 0 && c >= 0) free_free.emplace_back(r, c, t.value());
    }
    K_remainder_ = assembly_remainder(std::move(free_free), K_);
  }

  // --- track lines
  std::map<std::pair<int, int>, int> element_of_pair;
  for (std::size_t e = 0; e < elements_.size(); ++e)
    element_of_pair.emplace(std::make_pair(elements_[e].node_i, elements_[e].node_j), static_cast<int>(e));
  for (std::size_t t = 0; t < spec.track_lines.size(); ++t) {
    const TrackLineSpec& ts = spec.track_lines[t];
    const std::string label = ts.name.empty() ? detail::concat("track line ", t) : detail::concat("track line '", ts.name, "'");
    TB_CHECK_ARG(ts.nodes.size() >= 2, label, ": needs at least 2 nodes, got ", ts.nodes.size());
    TB_CHECK_ARG(std::isfinite(ts.start_abscissa) && std::isfinite(ts.eccentricity) && std::isfinite(ts.height),
                 label, ": start abscissa, eccentricity and height must be finite");
    TB_CHECK_ARG(std::isfinite(ts.half_gauge) && ts.half_gauge > 0.0, label, ": half_gauge must be > 0, got ",
                 ts.half_gauge);
    TrackLine line;
    line.eccentricity = ts.eccentricity;
    line.height = ts.height;
    line.half_gauge = ts.half_gauge;
    line.interpolation = ts.interpolation;
    line.name = ts.name;
    double s = ts.start_abscissa;
    for (std::size_t k = 0; k + 1 < ts.nodes.size(); ++k) {
      const int a = ts.nodes[k], b = ts.nodes[k + 1];
      TB_CHECK_ARG(a >= 0 && a < n_nodes_ && b >= 0 && b < n_nodes_, label, ": node index out of range at position ",
                   k);
      TrackSegment seg;
      if (auto it = element_of_pair.find({a, b}); it != element_of_pair.end()) {
        seg.element = it->second;
      } else if (auto jt = element_of_pair.find({b, a}); jt != element_of_pair.end()) {
        seg.element = jt->second;
        seg.reversed = true;
      } else if ((coordinates_[a] - coordinates_[b]).norm() <= 1e-9 * (1.0 + coordinates_[a].norm())) {
        continue;  // coincident nodes: a joint between two decks (e.g. simply supported spans)
      } else {
        throw InputError(detail::concat(label, ": nodes ", a, " and ", b,
                                        " are not joined by a beam element or deck segment (the line leaves the mesh)"));
      }
      seg.s_start = s;
      seg.length = elements_[seg.element].length;
      s += seg.length;
      line.segments.push_back(seg);
    }
    TB_CHECK_ARG(!line.segments.empty(), label, ": has no element along it");
    track_lines_.push_back(std::move(line));
  }
}

std::string BridgeModel::describe_free_dof(Index free) const {
  for (std::size_t d = 0; d < dof_map_.size(); ++d)
    if (dof_map_[d] == free)
      return detail::concat("node ", node_label(static_cast<int>(d / dofs_per_node)), " ",
                            dof_name(static_cast<int>(d % dofs_per_node)));
  return detail::concat("free DOF ", free);
}

long long BridgeModel::node_label(int node) const {
  return node_labels_.empty() ? node : node_labels_[static_cast<std::size_t>(node)];
}

Matrix BridgeModel::stiffness_residual(const Matrix& b, const Matrix& x) const {
  TB_CHECK_SIZE("stiffness residual: rows of b (free DOFs)", n_free_, b.rows());
  TB_CHECK_SIZE("stiffness residual: rows of x (free DOFs)", n_free_, x.rows());
  TB_CHECK_SIZE("stiffness residual: columns of x (those of b)", b.cols(), x.cols());
  // Each entry as a high part r and a low part e: r + e = b - sum of the products, every product
  // split exactly by an FMA and every sum by Knuth's TwoSum (Ogita, Rump & Oishi, "Accurate sum
  // and dot product", SIAM J. Sci. Comput. 26, 2005: Dot2, as accurate as in twice the precision).
  Matrix r = b;
  Matrix e = Matrix::Zero(b.rows(), b.cols());
  const auto subtract = [&](const SparseMatrix& a) {
    for (Index m = 0; m < x.cols(); ++m)
      for (int c = 0; c < a.outerSize(); ++c) {
        const double xc = x(c, m);
        for (SparseMatrix::InnerIterator it(a, c); it; ++it) {
          const double p = -it.value() * xc, p_low = std::fma(-it.value(), xc, -p);
          double& hi = r(it.row(), m);
          const double s = hi + p, z = s - hi;
          e(it.row(), m) += ((hi - (s - z)) + (p - z)) + p_low;
          hi = s;
        }
      }
  };
  subtract(K_);
  subtract(K_remainder_);
  return r + e;
}

SparseMatrix BridgeModel::damping() const {
  SparseMatrix c = rayleigh_.mass_coefficient * M_ + rayleigh_.stiffness_coefficient * K_;
  if (C_discrete_.nonZeros() > 0) c += C_discrete_;
  return c;
}

std::shared_ptr<BridgeModel> BridgeModel::with_modal_damping(const Matrix& shapes, const Vector& coefficients) const {
  TB_CHECK_SIZE("modal damping: rows of the mode shapes (free DOFs)", n_free_, shapes.rows());
  TB_CHECK_SIZE("modal damping: coefficients (one per mode)", shapes.cols(), coefficients.size());
  TB_CHECK_ARG(shapes.allFinite(), "modal damping: the mode shapes are not finite");
  TB_CHECK_ARG(coefficients.allFinite() && (coefficients.array() >= 0.0).all(),
               "modal damping: the coefficients 2 zeta omega must be >= 0 and finite");
  auto out = std::make_shared<BridgeModel>(*this);
  out->modal_shapes_ = shapes;
  out->modal_coefficients_ = coefficients;
  out->modal_basis_ = M_ * shapes;
  out->modal_reaction_basis_ = M_rf_.rows() > 0 && M_rf_.cols() == n_free_ ? Matrix(M_rf_ * shapes)
                                                                           : Matrix::Zero(M_rf_.rows(), shapes.cols());
  return out;
}

}  // namespace trainbridge::bridge
