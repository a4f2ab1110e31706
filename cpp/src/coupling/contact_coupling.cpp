#include "trainbridge/coupling/contact_coupling.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>

#include "trainbridge/bridge/sparse_solver.hpp"
#include "trainbridge/common/channels.hpp"
#include "trainbridge/common/errors.hpp"

namespace trainbridge::coupling {

using bridge::ContactInterpolation;
using bridge::deck_lateral;
using bridge::deck_roll;
using bridge::deck_vertical;

using bridge::element_dofs;

double lu_factor_in_place(Matrix& a, Index n, std::vector<Index>& pivots) {
  double largest = 0.0, smallest = std::numeric_limits<double>::infinity();
  for (Index k = 0; k < n; ++k) {
    Index p = k;
    double best = std::abs(a(k, k));
    for (Index i = k + 1; i < n; ++i)
      if (std::abs(a(i, k)) > best) best = std::abs(a(i, k)), p = i;
    pivots[static_cast<std::size_t>(k)] = p;
    if (!(best > 0.0) || !std::isfinite(best)) return 0.0;
    largest = std::max(largest, best);
    smallest = std::min(smallest, best);
    if (p != k)
      for (Index j = 0; j < n; ++j) std::swap(a(k, j), a(p, j));
    const double inv = 1.0 / a(k, k);
    for (Index i = k + 1; i < n; ++i) {
      const double l = a(i, k) * inv;
      a(i, k) = l;
      if (l != 0.0)
        for (Index j = k + 1; j < n; ++j) a(i, j) -= l * a(k, j);
    }
  }
  return n == 0 ? 1.0 : smallest / largest;
}

void lu_solve_in_place(const Matrix& lu, Index n, const std::vector<Index>& pivots, Vector& b) {
  for (Index k = 0; k < n; ++k) {
    const Index p = pivots[static_cast<std::size_t>(k)];
    if (p != k) std::swap(b[k], b[p]);
  }
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < i; ++j) b[i] -= lu(i, j) * b[j];
  for (Index i = n - 1; i >= 0; --i) {
    for (Index j = i + 1; j < n; ++j) b[i] -= lu(i, j) * b[j];
    b[i] /= lu(i, i);
  }
}

// Connected components of the free DOFs in the union of the graphs of K, M and the dashpots (the
// graph of the Newmark matrix S), by union-find: S is block diagonal over them, and so is S^-1.
static std::vector<int> free_dof_components(const bridge::BridgeModel& model) {
  const Index n = model.n_free();
  const auto over_free = [n](const SparseMatrix& m) { return m.rows() == n && m.cols() == n; };
  if (!over_free(model.stiffness()) || !over_free(model.mass()) || model.has_modal_damping())
    return std::vector<int>(static_cast<std::size_t>(n), 0);  // pattern unknown (modal damping: dense): one component
  std::vector<int> parent(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) parent[static_cast<std::size_t>(i)] = static_cast<int>(i);
  const auto root = [&](int i) {
    while (parent[static_cast<std::size_t>(i)] != i) {
      parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
      i = parent[static_cast<std::size_t>(i)];
    }
    return i;
  };
  for (const SparseMatrix* m : {&model.stiffness(), &model.mass(), &model.discrete_damping()}) {
    if (!over_free(*m)) continue;  // no dashpots (an empty matrix)
    for (Index col = 0; col < m->outerSize(); ++col)
      for (SparseMatrix::InnerIterator it(*m, static_cast<int>(col)); it; ++it) {
        const int a = root(static_cast<int>(it.row())), b = root(static_cast<int>(col));
        if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
      }
  }
  std::vector<int> component(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) component[static_cast<std::size_t>(i)] = root(static_cast<int>(i));
  return component;
}

ContactCoupledBridge::ContactCoupledBridge(bridge::BridgeIntegrator& integrator, std::vector<int> contact_track_line,
                                           std::vector<ContactGroup> groups, std::size_t cache_bytes,
                                           std::shared_ptr<ElementSolveCache> cache)
    : integrator_(integrator),
      model_(integrator.model()),
      n_free_(integrator.model().n_free()),
      n_contacts_(static_cast<Index>(contact_track_line.size())),
      track_line_(std::move(contact_track_line)),
      groups_(std::move(groups)),
      field_(model_, n_contacts_, track_line_.data(), "contact-coupled bridge: "),
      cache_(std::move(cache)) {
  group_of_.assign(static_cast<std::size_t>(n_contacts_), -1);
  for (std::size_t g = 0; g < groups_.size(); ++g) {
    const ContactGroup& grp = groups_[g];
    TB_CHECK_ARG(grp.first >= 0 && grp.count >= 0 && grp.first + grp.count <= n_contacts_, "contact group ", g, " (",
                 grp.label, "): contacts [", grp.first, ", ", grp.first + grp.count, ") outside [0, ", n_contacts_, ")");
    for (const Matrix* m : {grp.step_coupling, grp.initial_coupling})
      if (m) {
        TB_CHECK_SIZE("coupling rows of group '" + grp.label + "' (4 x contacts)", force_channels * grp.count, m->rows());
        TB_CHECK_SIZE("coupling columns of group '" + grp.label + "' (9 x contacts)", deck_channels * grp.count,
                      m->cols());
        TB_CHECK_ARG(m->allFinite(), "coupling of group '", grp.label, "' is not finite");
      }
    for (Index c = grp.first; c < grp.first + grp.count; ++c) {
      TB_CHECK_ARG(group_of_[static_cast<std::size_t>(c)] < 0, "contact ", c, " belongs to two groups");
      group_of_[static_cast<std::size_t>(c)] = static_cast<int>(g);
    }
  }
  component_ = free_dof_components(model_);
  active_components_.assign(static_cast<std::size_t>(n_contacts_), 0);
  for (Vector* w : {&u_, &v_, &a_, &solve_rhs_, &solve_x_, &correction_}) w->setZero(n_free_);
  // room for the contacts' loads and the correction loads on as many DOFs
  const auto loaded_dofs = static_cast<std::size_t>(element_dofs * n_contacts_ + 3 * element_dofs * n_contacts_);
  f_next_.resize(n_free_, loaded_dofs);
  f_current_.resize(n_free_, loaded_dofs);
  active_.reserve(static_cast<std::size_t>(n_contacts_));
  const std::size_t nc = static_cast<std::size_t>(n_contacts_);
  W_.assign(nc * deck_channels * element_dofs, 0.0);
  R_.assign(nc * load_channels * element_dofs, 0.0);
  e_trial_.assign(nc * deck_channels, 0.0);
  columns_i_.assign(nc, nullptr);
  columns_j_.assign(nc, nullptr);
  Zrows_.assign(nc * nc * element_dofs * load_channels, 0.0);
  capacitance_.setZero(load_channels * n_contacts_, load_channels * n_contacts_);
  H_.setZero(load_channels * n_contacts_, deck_channels * n_contacts_);
  q_.setZero(load_channels * n_contacts_);
  rhs_small_.setZero(load_channels * n_contacts_);
  pivots_.assign(static_cast<std::size_t>(load_channels * n_contacts_), 0);
  group_begin_.assign(nc, 0);
  group_end_.assign(nc, 0);

  if (!cache_) {
    std::vector<int> lines(track_line_.begin(), track_line_.end());
    std::sort(lines.begin(), lines.end());
    lines.erase(std::unique(lines.begin(), lines.end()), lines.end());
    cache_ = std::make_shared<ElementSolveCache>(integrator_, lines, cache_bytes);
  }
  TB_CHECK_ARG(cache_->integrator() == &integrator_,
               "element-solve cache: it belongs to another bridge integrator (another factor of S)");
  for (int line : track_line_)
    TB_CHECK_ARG(cache_->covers(line), "element-solve cache: it does not cover track line ", line);
}

ElementSolveCache::ElementSolveCache(const bridge::BridgeIntegrator& integrator, const std::vector<int>& track_lines,
                                     std::size_t cache_bytes)
    : integrator_(&integrator) {
  const bridge::BridgeModel& model = integrator.model();
  const int n_lines = static_cast<int>(model.track_lines().size());
  line_covered_.assign(static_cast<std::size_t>(n_lines), 0);
  // Slots: no more than the elements the contacts can ever visit.  A slot keeps the rows of S^-1 e_j
  // at the DOFs of those elements only (the only rows the interface system reads), so its size
  // follows the track, not the whole model.
  std::vector<char> on_path(static_cast<std::size_t>(model.n_nodes()), 0);
  track_row.assign(static_cast<std::size_t>(model.n_free()), -1);
  n_track_rows = 0;
  for (int line : track_lines) {
    TB_CHECK_ARG(line >= 0 && line < n_lines, "element-solve cache: track line: expected an index in [0, ", n_lines,
                 "), got ", line);
    line_covered_[static_cast<std::size_t>(line)] = 1;
    for (const auto& seg : model.track_lines()[static_cast<std::size_t>(line)].segments) {
      const bridge::ElementGeometry& el = model.elements()[static_cast<std::size_t>(seg.element)];
      for (int node : {el.node_i, el.node_j})
        on_path[static_cast<std::size_t>(node)] = 1;
      for (int node : {el.node_i, el.node_j})
        for (int comp = 0; comp < bridge::dofs_per_node; ++comp) {
          const int d = model.free_dof(node, comp);
          if (d >= 0 && track_row[static_cast<std::size_t>(d)] < 0)
            track_row[static_cast<std::size_t>(d)] = static_cast<int>(n_track_rows++);
        }
    }
  }
  const std::size_t path_nodes = static_cast<std::size_t>(std::count(on_path.begin(), on_path.end(), 1));
  const std::size_t slot_doubles = bridge::dofs_per_node * static_cast<std::size_t>(std::max<Index>(n_track_rows, 1));
  const std::size_t slots = std::min(path_nodes, cache_bytes / (sizeof(double) * slot_doubles));
  values.assign(slots * slot_doubles, 0.0);
  slot_node.assign(slots, -1);
  slot_stamp.assign(slots, -1);
  node_slot.assign(static_cast<std::size_t>(model.n_nodes()), -1);
}

bool ElementSolveCache::covers(int line) const {
  return line >= 0 && line < static_cast<int>(line_covered_.size()) && line_covered_[static_cast<std::size_t>(line)];
}

std::size_t ElementSolveCache::cached_nodes() const {
  return static_cast<std::size_t>(std::count_if(slot_node.begin(), slot_node.end(), [](int e) { return e >= 0; }));
}

std::size_t ContactCoupledBridge::cached_nodes() const { return cache_->cached_nodes(); }

void ContactCoupledBridge::locate(const double* position) { field_.locate(position); }

void ContactCoupledBridge::assemble(const double* F_all, const double* longitudinal, bridge::ContactLoadVector& f) {
  f.clear();
  // Same load distribution as BridgeIntegrator::run_pass (contact_field.hpp).
  field_.distribute(F_all, longitudinal, [&f](int d, int, double value) {
    if (d >= 0) f.add(d, value);
  });
}

void ContactCoupledBridge::deck_motion_at(Index contact, const Vector& u, const Vector& v, const Vector& a, double V,
                                          double A, double* dst) const {
  field_.deck_motion(contact, V, A,
                     [&](int d, int, double& ud, double& vd, double& ad) {
                       ud = u[d];
                       vd = v[d];
                       ad = a[d];
                     },
                     dst);
}

const double* ContactCoupledBridge::node_columns(int node, Index stamp) {
  ElementSolveCache& cache = *cache_;
  const std::size_t rows = static_cast<std::size_t>(cache.n_track_rows);
  const std::size_t block = bridge::dofs_per_node * rows;
  const int have = cache.node_slot[static_cast<std::size_t>(node)];
  if (have >= 0) {
    cache.slot_stamp[static_cast<std::size_t>(have)] = stamp;
    return cache.values.data() + static_cast<std::size_t>(have) * block;
  }
  // A free slot, else the least recently used slot not needed in this step.
  int slot = -1;
  for (std::size_t s = 0; s < cache.slot_node.size(); ++s) {
    if (cache.slot_node[s] < 0) {
      slot = static_cast<int>(s);
      break;
    }
    if (cache.slot_stamp[s] < stamp &&
        (slot < 0 || cache.slot_stamp[s] < cache.slot_stamp[static_cast<std::size_t>(slot)]))
      slot = static_cast<int>(s);
  }
  if (slot < 0) return nullptr;
  const std::size_t s = static_cast<std::size_t>(slot);
  if (cache.slot_node[s] >= 0) cache.node_slot[static_cast<std::size_t>(cache.slot_node[s])] = -1;
  double* out = cache.values.data() + s * block;
  bridge::SpdSolver& solver = integrator_.solver();
  for (int comp = 0; comp < bridge::dofs_per_node; ++comp) {
    double* column = out + static_cast<std::size_t>(comp) * rows;
    const int d = model_.free_dof(node, comp);
    if (d < 0) {
      std::fill(column, column + rows, 0.0);  // a fixed DOF carries no load
      continue;
    }
    solve_rhs_[d] = 1.0;
    solver.solve(solve_rhs_, solve_x_);
    solve_rhs_[d] = 0.0;
    for (Index f = 0; f < n_free_; ++f) {
      const int r = cache.track_row[static_cast<std::size_t>(f)];
      if (r >= 0) column[r] = solve_x_[f];
    }
  }
  cache.slot_node[s] = node;
  cache.slot_stamp[s] = stamp;
  cache.node_slot[static_cast<std::size_t>(node)] = slot;
  return out;
}

bool ContactCoupledBridge::element_columns(const ContactInterpolation& ci, Index stamp, const double*& node_i,
                                           const double*& node_j) {
  const bridge::ElementGeometry& el = model_.elements()[static_cast<std::size_t>(ci.element)];
  // The first node's slot is stamped with this step, so fetching the second cannot evict it.
  node_i = node_columns(el.node_i, stamp);
  node_j = node_i ? node_columns(el.node_j, stamp) : nullptr;
  return node_i && node_j;
}

bool ContactCoupledBridge::correct(Phase phase, Index step, const double* speed, const double* acceleration) {
  active_.clear();
  for (Index c = 0; c < n_contacts_; ++c) {
    const int g = group_of_[static_cast<std::size_t>(c)];
    if (g < 0 || !field_.on_bridge(c)) continue;
    const Matrix* coupling = phase == Phase::step ? groups_[static_cast<std::size_t>(g)].step_coupling
                                                  : groups_[static_cast<std::size_t>(g)].initial_coupling;
    if (coupling) active_.push_back(c);
  }
  const Index k = static_cast<Index>(active_.size());
  if (k == 0) return false;
  for (Index ii = 0; ii < k; ++ii) {
    std::uint64_t mask = 0;
    for (int d : field_.interpolation(active_[static_cast<std::size_t>(ii)]).free_dofs)
      if (d >= 0) mask |= std::uint64_t{1} << (component_[static_cast<std::size_t>(d)] % 64);
    active_components_[static_cast<std::size_t>(ii)] = mask;
  }
  // S^-1 E_j at the DOFs of contact i is exactly zero when no component holds DOFs of both (e.g.
  // contacts on two simply supported spans, or one without a free DOF): the pair adds nothing to
  // the capacitance and is skipped. Components sharing a bit are taken as shared (never skipped).
  const auto uncoupled = [&](Index ii, Index jj) {
    return (active_components_[static_cast<std::size_t>(ii)] & active_components_[static_cast<std::size_t>(jj)]) == 0;
  };
  const NewmarkParameters& nm = integrator_.parameters();
  const double dt = integrator_.dt();
  // Sensitivity of (u, v, a)_{n+1} to a_{n+1}; at t = 0 the bridge is at rest (u = v = 0 fixed).
  const double cu = phase == Phase::step ? nm.beta * dt * dt : 0.0;
  const double cv = phase == Phase::step ? nm.gamma * dt : 0.0;
  const double scale = phase == Phase::step ? 1.0 + nm.alpha : 1.0;  // HHT weight of f_{n+1}
  const bridge::BridgeState& trial = integrator_.state();
  bridge::SpdSolver& solver = phase == Phase::step ? integrator_.solver() : *mass_solver_;
  const Index stamp = ++cache_->stamp;

  // Per active contact: W (9 x 12), R (3 x 12), trial deck excitation, cached element block.
  for (Index ii = 0; ii < k; ++ii) {
    const Index c = active_[static_cast<std::size_t>(ii)];
    const ContactInterpolation& ci = field_.interpolation(c);
    const double V = speed[c], A = acceleration ? acceleration[c] : 0.0;
    double* W = W_.data() + static_cast<std::size_t>(ii) * deck_channels * element_dofs;
    double* R = R_.data() + static_cast<std::size_t>(ii) * load_channels * element_dofs;
    for (int j = 0; j < element_dofs; ++j) {
      const bool free = ci.free_dofs[static_cast<std::size_t>(j)] >= 0;
      for (int ch = 0; ch < load_channels; ++ch) {
        const double n0 = free ? ci.rows[ch][0][j] : 0.0, n1 = free ? ci.rows[ch][1][j] : 0.0,
                     n2 = free ? ci.rows[ch][2][j] : 0.0;
        R[ch * element_dofs + j] = n0;
        W[(channel_derivatives * ch + 0) * element_dofs + j] = cu * n0;
        W[(channel_derivatives * ch + 1) * element_dofs + j] = cv * n0 + V * cu * n1;
        W[(channel_derivatives * ch + 2) * element_dofs + j] = n0 + 2.0 * V * cv * n1 + cu * (V * V * n2 + A * n1);
      }
    }
    deck_motion_at(c, trial.u, trial.v, trial.a, V, A, e_trial_.data() + deck_channels * ii);
  }
  for (Index ii = 0; ii < k; ++ii) {
    const Index c = active_[static_cast<std::size_t>(ii)];
    const double*& ci_cols = columns_i_[static_cast<std::size_t>(ii)];
    const double*& cj_cols = columns_j_[static_cast<std::size_t>(ii)];
    if (phase != Phase::step || !element_columns(field_.interpolation(c), stamp, ci_cols, cj_cols))
      ci_cols = cj_cols = nullptr;
  }

  // Rows of S^-1 E_j at the element DOFs of every active contact i: Zrows[i][j] (12 x 3).
  const auto zrows = [&](Index ii, Index jj) {
    return Zrows_.data() + (static_cast<std::size_t>(ii) * static_cast<std::size_t>(n_contacts_) +
                            static_cast<std::size_t>(jj)) * element_dofs * load_channels;
  };
  for (Index jj = 0; jj < k; ++jj) {
    const double* Rj = R_.data() + static_cast<std::size_t>(jj) * load_channels * element_dofs;
    const double* Yi = columns_i_[static_cast<std::size_t>(jj)];
    const double* Yj = columns_j_[static_cast<std::size_t>(jj)];
    const ContactInterpolation& cj = field_.interpolation(active_[static_cast<std::size_t>(jj)]);
    if (Yi) {
      const std::size_t rows = static_cast<std::size_t>(cache_->n_track_rows);
      for (Index ii = 0; ii < k; ++ii) {
        if (uncoupled(ii, jj)) continue;  // not read below
        const ContactInterpolation& ci = field_.interpolation(active_[static_cast<std::size_t>(ii)]);
        double* Z = zrows(ii, jj);
        for (int r = 0; r < element_dofs; ++r) {
          const int d = ci.free_dofs[static_cast<std::size_t>(r)];
          for (int ch = 0; ch < load_channels; ++ch) {
            double sum = 0.0;
            if (d >= 0) {
              // element DOFs 0..5 belong to node i, 6..11 to node j (track_kinematics.hpp)
              const std::size_t row = static_cast<std::size_t>(cache_->track_row[static_cast<std::size_t>(d)]);
              for (int m = 0; m < bridge::dofs_per_node; ++m)
                sum += Yi[static_cast<std::size_t>(m) * rows + row] * Rj[ch * element_dofs + m] +
                       Yj[static_cast<std::size_t>(m) * rows + row] * Rj[ch * element_dofs + 6 + m];
            }
            Z[r * load_channels + ch] = sum;
          }
        }
      }
    } else {
      // Not cached (cap reached, or t = 0 with the mass matrix): 3 solves for this contact.
      for (int ch = 0; ch < load_channels; ++ch) {
        for (int m = 0; m < element_dofs; ++m) {
          const int d = cj.free_dofs[static_cast<std::size_t>(m)];
          if (d >= 0) solve_rhs_[d] += Rj[ch * element_dofs + m];
        }
        solver.solve(solve_rhs_, solve_x_);
        if (phase == Phase::step) ++fallback_solves_;  // t = 0 (mass matrix) always solves
        for (int m = 0; m < element_dofs; ++m) {
          const int d = cj.free_dofs[static_cast<std::size_t>(m)];
          if (d >= 0) solve_rhs_[d] = 0.0;
        }
        for (Index ii = 0; ii < k; ++ii) {
          const ContactInterpolation& ci = field_.interpolation(active_[static_cast<std::size_t>(ii)]);
          double* Z = zrows(ii, jj);
          for (int r = 0; r < element_dofs; ++r) {
            const int d = ci.free_dofs[static_cast<std::size_t>(r)];
            Z[r * load_channels + ch] = d >= 0 ? solve_x_[d] : 0.0;
          }
        }
      }
    }
  }

  // Forces couple only contacts of one group, and active_ lists contacts in order, so the active
  // contacts of a group form one range [group_begin_, group_end_).
  for (Index ii = 0; ii < k; ++ii) {
    const int g = group_of_[static_cast<std::size_t>(active_[static_cast<std::size_t>(ii)])];
    Index b = ii, e = ii + 1;
    while (b > 0 && group_of_[static_cast<std::size_t>(active_[static_cast<std::size_t>(b - 1)])] == g) --b;
    while (e < k && group_of_[static_cast<std::size_t>(active_[static_cast<std::size_t>(e)])] == g) ++e;
    group_begin_[static_cast<std::size_t>(ii)] = b;
    group_end_[static_cast<std::size_t>(ii)] = e;
  }
  // H = Q G: 3 x 9 blocks between active contacts of the same group (the others are zero and
  // never read).
  const Index n3 = load_channels * k;
  for (Index ii = 0; ii < k; ++ii) {
    const Index c = active_[static_cast<std::size_t>(ii)];
    const ContactGroup& grp = groups_[static_cast<std::size_t>(group_of_[static_cast<std::size_t>(c)])];
    const Matrix& G = *(phase == Phase::step ? grp.step_coupling : grp.initial_coupling);
    const double b0 = field_.interpolation(c).half_gauge;
    const Index li = c - grp.first;
    for (Index jj = group_begin_[static_cast<std::size_t>(ii)]; jj < group_end_[static_cast<std::size_t>(ii)]; ++jj) {
      const Index lj = active_[static_cast<std::size_t>(jj)] - grp.first;
      for (int x = 0; x < deck_channels; ++x) {
        const double gPL = G(force_channels * li + 0, deck_channels * lj + x);
        const double gPR = G(force_channels * li + 1, deck_channels * lj + x);
        const double gHL = G(force_channels * li + 2, deck_channels * lj + x);
        const double gHR = G(force_channels * li + 3, deck_channels * lj + x);
        // q = Q F with Q = [[-1, -1, 0, 0], [-b0, b0, 0, 0], [0, 0, 1, 1]] (track_kinematics.hpp)
        H_(load_channels * ii + 0, deck_channels * jj + x) = -(gPL + gPR);
        H_(load_channels * ii + 1, deck_channels * jj + x) = -b0 * (gPL - gPR);
        H_(load_channels * ii + 2, deck_channels * jj + x) = gHL + gHR;
      }
    }
  }
  // WZ (9 x 3 per pair) folded straight into the capacitance: C = I - H (scale W Z).  The deck
  // motion of contact ll enters the loads of its own group's contacts only.
  for (Index r = 0; r < n3; ++r)
    for (Index col = 0; col < n3; ++col) capacitance_(r, col) = r == col ? 1.0 : 0.0;
  for (Index ll = 0; ll < k; ++ll) {  // the contact whose deck motion is changed
    const double* W = W_.data() + static_cast<std::size_t>(ll) * deck_channels * element_dofs;
    const Index r_begin = load_channels * group_begin_[static_cast<std::size_t>(ll)];
    const Index r_end = load_channels * group_end_[static_cast<std::size_t>(ll)];
    for (Index jj = 0; jj < k; ++jj) {  // the contact whose correction load changes it
      if (uncoupled(ll, jj)) continue;
      const double* Z = zrows(ll, jj);
      double wz[deck_channels][load_channels];
      for (int x = 0; x < deck_channels; ++x)
        for (int ch = 0; ch < load_channels; ++ch) {
          double sum = 0.0;
          for (int m = 0; m < element_dofs; ++m) sum += W[x * element_dofs + m] * Z[m * load_channels + ch];
          wz[x][ch] = scale * sum;
        }
      for (Index r = r_begin; r < r_end; ++r) {
        for (int ch = 0; ch < load_channels; ++ch) {
          double sum = 0.0;
          for (int x = 0; x < deck_channels; ++x) sum += H_(r, deck_channels * ll + x) * wz[x][ch];
          capacitance_(r, load_channels * jj + ch) -= sum;
        }
      }
    }
  }
  for (Index ii = 0; ii < k; ++ii)
    for (Index r = load_channels * ii; r < load_channels * (ii + 1); ++r) {
      double sum = 0.0;
      for (Index x = deck_channels * group_begin_[static_cast<std::size_t>(ii)];
           x < deck_channels * group_end_[static_cast<std::size_t>(ii)]; ++x)
        sum += H_(r, x) * e_trial_[static_cast<std::size_t>(x)];
      rhs_small_[r] = sum;
    }
  const double pivot_ratio = lu_factor_in_place(capacitance_, n3, pivots_);
  const double t = phase == Phase::step ? static_cast<double>(step) * dt : 0.0;
  if (!(pivot_ratio > 1e-14))  // relative pivot below ~100 eps: the coupled step matrix is singular
    throw SolverError(detail::concat("coupled bridge step: the interface (capacitance) matrix of the ", k,
                                     " contacts on the bridge is singular (pivot ratio ", pivot_ratio, ") at step ",
                                     step, " (t = ", t, " s); contact masses making the step matrix indefinite?"));
  lu_solve_in_place(capacitance_, n3, pivots_, rhs_small_);
  for (Index r = 0; r < n3; ++r) q_[r] = rhs_small_[r];
  if (!q_.head(n3).allFinite())
    throw SolverError(detail::concat("coupled bridge step: non-finite interface load at step ", step, " (t = ", t, " s)"),
                      step, t);

  // Correction of the acceleration: scale S^-1 E q by one solve (as cheap as a product with the
  // full columns would be, and it lets the cache hold track rows only).
  for (Index jj = 0; jj < k; ++jj) {
    const Index c = active_[static_cast<std::size_t>(jj)];
    const ContactInterpolation& cj = field_.interpolation(c);
    const double* Rj = R_.data() + static_cast<std::size_t>(jj) * load_channels * element_dofs;
    for (int m = 0; m < element_dofs; ++m) {
      const int d = cj.free_dofs[static_cast<std::size_t>(m)];
      const double h = Rj[m] * q_[load_channels * jj] + Rj[element_dofs + m] * q_[load_channels * jj + 1] + Rj[2 * element_dofs + m] * q_[load_channels * jj + 2];
      if (d < 0 || h == 0.0) continue;
      solve_rhs_[d] += h;
      // The nodal load E q joins the load of this step (the next step's f_n under HHT).
      f_next_.add(d, h);
    }
  }
  solver.solve(solve_rhs_, correction_);
  for (Index jj = 0; jj < k; ++jj)
    for (int m = 0; m < element_dofs; ++m) {
      const int d = field_.interpolation(active_[static_cast<std::size_t>(jj)]).free_dofs[static_cast<std::size_t>(m)];
      if (d >= 0) solve_rhs_[d] = 0.0;
    }
  u_ = trial.u;
  v_ = trial.v;
  a_ = trial.a;
  if (phase == Phase::step) {
    u_ += (scale * cu) * correction_;
    v_ += (scale * cv) * correction_;
  }
  a_ += scale * correction_;
  integrator_.set_state(u_, v_, a_);
  return true;
}

void ContactCoupledBridge::finish(Phase phase, const double* speed, const double* acceleration,
                                  const double* known_forces, double* deck_motion, double* total_forces) {
  const bridge::BridgeState& s = integrator_.state();
  for (Index c = 0; c < n_contacts_; ++c)
    deck_motion_at(c, s.u, s.v, s.a, speed[c], acceleration ? acceleration[c] : 0.0, deck_motion + deck_channels * c);
  std::memcpy(total_forces, known_forces, sizeof(double) * static_cast<std::size_t>(force_channels * n_contacts_));
  for (const ContactGroup& grp : groups_) {
    const Matrix* G = phase == Phase::step ? grp.step_coupling : grp.initial_coupling;
    if (!G) continue;
    const Eigen::Map<const Vector> e(deck_motion + deck_channels * grp.first, deck_channels * grp.count);
    Eigen::Map<Vector> F(total_forces + force_channels * grp.first, force_channels * grp.count);
    for (Index r = 0; r < F.size(); ++r) F[r] += G->row(r).dot(e);
  }
}

void ContactCoupledBridge::initialize(const double* position, const double* speed, const double* acceleration,
                                      const double* known_forces, double* deck_motion, double* total_forces,
                                      const double* longitudinal) {
  auto t0 = Clock::now();
  f_current_.clear();
  locate(position);
  assemble(known_forces, longitudinal, f_next_);
  integrator_.initialize(f_next_.values());  // bridge at rest: M a0 = f0 (the ISI bridge pass does the same)
  timing_.trial_step += seconds_since(t0);
  t0 = Clock::now();
  bool coupled_now = false;
  for (Index c = 0; c < n_contacts_; ++c) {
    const int g = group_of_[static_cast<std::size_t>(c)];
    coupled_now |= g >= 0 && field_.on_bridge(c) &&
                   groups_[static_cast<std::size_t>(g)].initial_coupling != nullptr;
  }
  if (coupled_now) {
    // The deck acceleration at t = 0 is coupled through the mass matrix (wheelset inertia).
    mass_solver_ = std::make_unique<bridge::CholmodSolver>();
    try {
      mass_solver_->analyze(model_.mass());
      mass_solver_->factorize(model_.mass());
    } catch (const SolverError&) {
      throw SolverError("coupled bridge at t = 0: contacts with inertia stand on the bridge but the bridge mass "
                        "matrix is singular; start the run with the train off the bridge");
    }
    correct(Phase::initial, 0, speed, acceleration);
  }
  timing_.correction += seconds_since(t0);
  t0 = Clock::now();
  finish(Phase::initial, speed, acceleration, known_forces, deck_motion, total_forces);
  f_current_.swap(f_next_);
  timing_.outputs += seconds_since(t0);
}

void ContactCoupledBridge::advance(Index step, const double* position, const double* speed, const double* acceleration,
                                   const double* known_forces, double* deck_motion, double* total_forces,
                                   const double* longitudinal) {
  auto t0 = Clock::now();
  locate(position);
  assemble(known_forces, longitudinal, f_next_);
  if (integrator_.parameters().alpha == 0.0)
    integrator_.step(f_next_.values(), f_next_.values());  // plain Newmark does not use f_n (as run_pass)
  else
    integrator_.step(f_current_.values(), f_next_.values());
  timing_.trial_step += seconds_since(t0);
  t0 = Clock::now();
  correct(Phase::step, step, speed, acceleration);
  timing_.correction += seconds_since(t0);
  t0 = Clock::now();
  finish(Phase::step, speed, acceleration, known_forces, deck_motion, total_forces);
  bool finite = (step & 63) != 0 || std::isfinite(integrator_.state().u.squaredNorm());
  for (Index j = 0; j < deck_channels * n_contacts_; ++j) finite = finite && std::isfinite(deck_motion[j]);
  if (!finite)
      throw SolverError(detail::concat("coupled bridge step: the bridge response became non-finite at step ", step, " (t = ",
                                       static_cast<double>(step) * integrator_.dt(), " s)"),
                        step, static_cast<double>(step) * integrator_.dt());
  f_current_.swap(f_next_);
  timing_.outputs += seconds_since(t0);
}

}  // namespace trainbridge::coupling
