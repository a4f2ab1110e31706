#include "trainbridge/bridge/modal_moving_force.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "trainbridge/bridge/track_kinematics.hpp"
#include "trainbridge/common/channels.hpp"
#include "trainbridge/common/errors.hpp"

namespace trainbridge::bridge {

ExactStep exact_step(double omega, double zeta, double dt) {
  TB_CHECK_ARG(std::isfinite(omega) && omega > 0.0, "exact step: omega must be > 0 rad/s, got ", omega);
  TB_CHECK_ARG(std::isfinite(zeta) && zeta >= 0.0 && zeta < 1.0, "exact step: damping ratio must lie in [0, 1), got ",
               zeta);
  TB_CHECK_ARG(std::isfinite(dt) && dt > 0.0, "exact step: dt must be > 0 s, got ", dt);
  // Chopra, Dynamics of Structures, Table 5.2.1 (underdamped), with k = omega^2 (unit modal mass).
  const double k = omega * omega, r = std::sqrt(1.0 - zeta * zeta), wd = omega * r;
  const double e = std::exp(-zeta * omega * dt), s = std::sin(wd * dt), c = std::cos(wd * dt);
  const double z_r = zeta / r, two_z_wdt = 2.0 * zeta / (omega * dt);
  ExactStep x;
  x.a = e * (z_r * s + c);
  x.b = e * s / wd;
  x.c = (two_z_wdt + e * (((1.0 - 2.0 * zeta * zeta) / (wd * dt) - z_r) * s - (1.0 + two_z_wdt) * c)) / k;
  x.d = (1.0 - two_z_wdt + e * ((2.0 * zeta * zeta - 1.0) / (wd * dt) * s + two_z_wdt * c)) / k;
  x.ad = -e * (omega / r) * s;
  x.bd = e * (c - z_r * s);
  x.cd = (-1.0 / dt + e * ((omega / r + zeta / (dt * r)) * s + c / dt)) / k;
  x.dd = (1.0 - e * (z_r * s + c)) / (k * dt);
  return x;
}

namespace {

// v[i] for an Eigen-style signed index
template <class V>
inline auto& at(V& v, Index i) {
  return v[static_cast<std::size_t>(i)];
}

// One direct-form-II-transposed pass of the cascade over y[0..n) (contiguous), from the initial
// conditions zi * y0 as sosfilt(sos, y, zi=zi*y0) does.
void sos_pass(const ZeroPhaseFilter& f, double* y, Index n, double y0, double* z) {
  const Index ns = f.sos.rows();
  for (Index k = 0; k < ns; ++k) z[2 * k] = f.zi(k, 0) * y0, z[2 * k + 1] = f.zi(k, 1) * y0;
  for (Index t = 0; t < n; ++t) {
    double x = y[t];
    for (Index k = 0; k < ns; ++k) {
      const double* c = f.sos.data() + 6 * k;
      const double out = c[0] * x + z[2 * k];
      z[2 * k] = c[1] * x - c[4] * out + z[2 * k + 1];
      z[2 * k + 1] = c[2] * x - c[5] * out;
      x = out;
    }
    y[t] = x;
  }
}

}  // namespace

void zero_phase_filter(const ZeroPhaseFilter& f, double* x, Index n, Index stride, double* scratch) {
  const Index ns = f.sos.rows();
  const Index pad = std::min<Index>(f.padlen, n - 1);
  if (ns == 0 || n < 2 || pad < 1) return;  // nothing to remove / a record too short to pad (as zero_phase_lowpass)
  // odd extension: 2 x0 - x[pad..1], x, 2 x_{n-1} - x[n-2..n-1-pad]
  double* y = scratch;
  const Index m = n + 2 * pad;
  const double x0 = x[0], xn = x[(n - 1) * stride];
  for (Index i = 0; i < pad; ++i) y[i] = 2.0 * x0 - x[(pad - i) * stride];
  for (Index i = 0; i < n; ++i) y[pad + i] = x[i * stride];
  for (Index i = 0; i < pad; ++i) y[pad + n + i] = 2.0 * xn - x[(n - 2 - i) * stride];
  double z[2 * 16];
  TB_CHECK_ARG(ns <= 16, "zero-phase filter: at most 16 sections, got ", ns);
  sos_pass(f, y, m, y[0], z);
  std::reverse(y, y + m);
  sos_pass(f, y, m, y[0], z);
  std::reverse(y, y + m);
  for (Index i = 0; i < n; ++i) x[i * stride] = y[pad + i];
}

namespace {

// Per track segment the cubic (in xi = (s - s_start) / length) of every mode's deck motion on the
// three channels: coefficient k of channel ch and mode i at [((seg * load_channels + ch) * 4 + k) * m + i].
struct SegmentTable {
  std::vector<double> s_start, length, coef;
  double s_begin = 0, s_end = 0;
  Index m = 0;
};

SegmentTable tabulate(const BridgeModel& model, int track_line, const Matrix& shapes) {
  const TrackLine& line = model.track_lines()[static_cast<std::size_t>(track_line)];
  const Index m = shapes.cols(), ns = static_cast<Index>(line.segments.size());
  SegmentTable t;
  t.m = m;
  t.s_begin = line.s_begin();
  t.s_end = line.s_end();
  t.s_start.resize(ns);
  t.length.resize(ns);
  t.coef.assign(static_cast<std::size_t>(ns * 12 * m), 0.0);
  // Cubic through the values at xi = 0, 1/4, 1/2, 3/4 (inside the segment, so that interpolate_contact
  // picks this segment), checked at xi = 0.9.
  const double nodes[5] = {0.0, 0.25, 0.5, 0.75, 0.9};
  Eigen::Matrix4d vandermonde;
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) vandermonde(r, k) = std::pow(nodes[r], k);
  const Eigen::Matrix4d inverse = vandermonde.inverse();
  ContactInterpolation ip;
  Matrix values(5, load_channels * m);  // row: node, column: channel * m + mode
  for (Index g = 0; g < ns; ++g) {
    const TrackSegment& seg = line.segments[static_cast<std::size_t>(g)];
    const double l = model.elements()[static_cast<std::size_t>(seg.element)].length;
    t.s_start[g] = seg.s_start;
    t.length[g] = l;
    for (int r = 0; r < 5; ++r) {
      interpolate_contact(model, track_line, seg.s_start + nodes[r] * l, ip);
      values.row(r).setZero();
      if (!ip.on_bridge) continue;
      for (int ch = 0; ch < load_channels; ++ch)
        for (int j = 0; j < 12; ++j) {
          const int dof = ip.free_dofs[static_cast<std::size_t>(j)];
          if (dof >= 0 && ip.rows[ch][0][j] != 0.0)
            values.row(r).segment(ch * m, m) += ip.rows[ch][0][j] * shapes.row(dof);
        }
    }
    const Matrix c = inverse * values.topRows(4);  // 4 x (load_channels m)
    const Eigen::RowVectorXd check = c.row(0) + 0.9 * (c.row(1) + 0.9 * (c.row(2) + 0.9 * c.row(3)));
    const double scale = std::max(values.cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
    if (!((check - values.row(4)).cwiseAbs().maxCoeff() <= 1e-9 * scale))
      throw SolverError(detail::concat("moving-force kernel: the deck motion along track segment ", g,
                                       " is not a cubic of the abscissa (interpolation rule unknown to the kernel)"));
    for (int ch = 0; ch < load_channels; ++ch)
      for (int k = 0; k < 4; ++k)
        for (Index i = 0; i < m; ++i) t.coef[static_cast<std::size_t>(((g * load_channels + ch) * 4 + k) * m + i)] = c(k, ch * m + i);
  }
  return t;
}

// The load of a train's axles (offsets non-decreasing, front to rear) on the tabulated shapes,
// for a train front that only moves forward: the axles on the line form a window [lo, hi) that
// slides along the train, and each axle keeps the segment it was last on.
struct AxleLoads {
  const SegmentTable& table;
  const double* offset;
  const double* channel;  // load_channels per axle
  Index na;
  Index* cursor;          // na
  Index lo = 0, hi = 0;

  AxleLoads(const SegmentTable& t, const double* o, const double* c, Index n, Index* cur)
      : table(t), offset(o), channel(c), na(n), cursor(cur) {
    std::fill(cursor, cursor + na, 0);
  }

  // p (m) = sum over the axles on the line of channel loads x deck motion of each shape; returns
  // the sum of |channel loads| on the line (for the bounds of the residual read-outs).
  double add(double front, double* p) {
    double l1 = 0.0;
    const Index m = table.m, nseg = static_cast<Index>(table.s_start.size());
    std::fill(p, p + m, 0.0);
    while (hi < na && front - offset[hi] >= table.s_begin) ++hi;  // has reached the line's start
    while (lo < hi && front - offset[lo] > table.s_end) ++lo;     // has left the line's end
    for (Index a = lo; a < hi; ++a) {
      const double s = front - offset[a];
      Index& g = cursor[a];
      while (g + 1 < nseg && table.s_start[static_cast<std::size_t>(g + 1)] <= s) ++g;
      const double xi = std::clamp((s - at(table.s_start, g)) / at(table.length, g), 0.0, 1.0);
      for (int ch = 0; ch < load_channels; ++ch) {
        const double f = channel[load_channels * a + ch];
        if (f == 0.0) continue;
        l1 += std::abs(f);
        const double* c = table.coef.data() + ((g * load_channels + ch) * 4) * m;
        for (Index i = 0; i < m; ++i) p[i] += f * (c[i] + xi * (c[m + i] + xi * (c[2 * m + i] + xi * c[3 * m + i])));
      }
    }
    return l1;
  }
};

// The loads of all the axles at train front `front`, with a fresh segment search per axle (for
// read-outs evaluated at samples out of order). Returns false when no axle is on the line.
bool add_loads_at(const SegmentTable& table, const double* offset, const double* channel, Index na, double front,
                  double* p) {
  const Index m = table.m;
  std::fill(p, p + m, 0.0);
  bool any = false;
  // the axles on the line have offsets in [front - s_end, front - s_begin] (offsets sorted); one
  // more on each side against rounding, the test below decides
  const Index below = static_cast<Index>(std::lower_bound(offset, offset + na, front - table.s_end) - offset);
  const Index above = static_cast<Index>(std::upper_bound(offset, offset + na, front - table.s_begin) - offset);
  const Index first = std::max<Index>(0, below - 1), last = std::min<Index>(na, above + 1);
  for (Index a = first; a < last; ++a) {
    const double s = front - offset[a];
    if (!(s >= table.s_begin && s <= table.s_end)) continue;
    any = true;
    const auto it = std::upper_bound(table.s_start.begin(), table.s_start.end(), s);
    const Index g = std::max<Index>(0, static_cast<Index>(it - table.s_start.begin()) - 1);
    const double xi = std::clamp((s - at(table.s_start, g)) / at(table.length, g), 0.0, 1.0);
    for (int ch = 0; ch < load_channels; ++ch) {
      const double f = channel[load_channels * a + ch];
      if (f == 0.0) continue;
      const double* c = table.coef.data() + ((g * load_channels + ch) * 4) * m;
      for (Index i = 0; i < m; ++i) p[i] += f * (c[i] + xi * (c[m + i] + xi * (c[2 * m + i] + xi * c[3 * m + i])));
    }
  }
  return any;
}

// The largest |deck motion| of any shape on any channel along the line (sum_k |c_k| bounds a cubic
// on a segment, |xi^k| <= 1): |p_i(t)| <= this x the sum of |channel loads| on the line.
double shape_bound(const SegmentTable& table) {
  double bound = 0.0;
  const Index m = table.m, nseg = static_cast<Index>(table.s_start.size());
  for (Index g = 0; g < nseg; ++g)
    for (int ch = 0; ch < load_channels; ++ch)
      for (Index i = 0; i < m; ++i) {
        const double* c = table.coef.data() + ((g * load_channels + ch) * 4) * m + i;
        bound = std::max(bound, std::abs(c[0]) + std::abs(c[m]) + std::abs(c[2 * m]) + std::abs(c[3 * m]));
      }
  return bound;
}

struct Workspace {
  std::vector<double> q_hist, qdd_hist, filtered, projected, norm, load_l1, filter_scratch;
  std::vector<double> p0, p1, q, v, disp_extra, twist_extra;
  std::vector<Index> cursor;
  Workspace(Index max_samples, Index m, Index max_axles, Index max_pad, Index n_disp = 0, Index n_twist = 0)
      : q_hist(static_cast<std::size_t>(max_samples * m)), qdd_hist(static_cast<std::size_t>(max_samples * m)),
        filtered(static_cast<std::size_t>(max_samples * m)), projected(static_cast<std::size_t>(max_samples * m)),
        norm(static_cast<std::size_t>(max_samples)),
        load_l1(static_cast<std::size_t>(max_samples)),
        filter_scratch(static_cast<std::size_t>(max_samples + 2 * max_pad)), p0(static_cast<std::size_t>(m)),
        p1(static_cast<std::size_t>(m)), q(static_cast<std::size_t>(m)), v(static_cast<std::size_t>(m)),
        disp_extra(static_cast<std::size_t>(n_disp)), twist_extra(static_cast<std::size_t>(n_twist)),
        cursor(static_cast<std::size_t>(std::max<Index>(max_axles, 1))) {}
};

// A set of read-out rows with an orthonormal basis of their row space (m x k): rows = reduced x
// basis^T. The peak search works on y = basis^T x, whose norm bounds the rows far more tightly than
// |x| does (a span's rows do not see the other span's modes).
struct Subset {
  std::vector<Index> rows;
  Matrix basis;       // m x k
  RowMatrix reduced;  // |rows| x k
  double rmax = 0.0;  // largest row norm
};

Subset make_subset(const RowMatrix& all, std::vector<Index> rows) {
  Subset s;
  s.rows = std::move(rows);
  const Index m = all.cols(), nr = static_cast<Index>(s.rows.size());
  if (nr == 0) return s;
  Matrix a(nr, m);
  for (Index j = 0; j < nr; ++j) a.row(j) = all.row(s.rows[static_cast<std::size_t>(j)]);
  for (Index j = 0; j < nr; ++j) s.rmax = std::max(s.rmax, a.row(j).norm());
  if (s.rmax == 0.0) return s;  // k = 0: the rows read nothing
  Eigen::JacobiSVD<Matrix> svd(a, Eigen::ComputeThinV);
  const auto& sigma = svd.singularValues();
  Index k = 0;
  while (k < sigma.size() && sigma[k] > 1e-13 * sigma[0]) ++k;  // rank: directions below 1e-13 are rounding
  s.basis = svd.matrixV().leftCols(k);
  s.reduced = a * s.basis;
  return s;
}

// Largest value (or magnitude) of row . X[t] (+ extra(t)[row]) over the subset's rows and all
// samples t, pruned by |row . X[t] + extra| <= |row| |y_t| + load_l1[t] extra_scale: samples whose
// bound cannot beat the best are skipped. `extra(t)` returns the residual read-outs at sample t
// (indexed by row) or null for none. Y (n x k) and ynorm (n) are scratch.
template <class Extra>
void row_peak(const Subset& set, const double* X, Index n, Index m, bool magnitude, Extra&& extra,
              const double* load_l1, double extra_scale, double* Y, double* ynorm, double& best, Index& best_row,
              Index& best_sample) {
  if (set.rows.empty() || n == 0) return;
  const Index k = set.basis.cols();
  if (k == 0 && extra_scale == 0.0) {  // rows that read nothing (e.g. the twist of modes without roll)
    if (best_row < 0 || 0.0 > best) best = 0.0, best_row = set.rows.front(), best_sample = 0;
    return;
  }
  for (Index t = 0; t < n; ++t) {
    const double* x = X + t * m;
    double* y = Y + t * k;
    double sq = 0.0;
    for (Index j = 0; j < k; ++j) {
      double v = 0.0;
      for (Index i = 0; i < m; ++i) v += set.basis(i, j) * x[i];
      y[j] = v;
      sq += v * v;
    }
    ynorm[t] = std::sqrt(sq);
  }
  const Index nr = static_cast<Index>(set.rows.size());
  const auto eval = [&](Index t) {
    const double* y = Y + t * k;
    const double* e = extra(t);
    for (Index j = 0; j < nr; ++j) {
      const Index r = set.rows[static_cast<std::size_t>(j)];
      const double* c = set.reduced.data() + j * k;
      double v = e ? e[r] : 0.0;
      for (Index i = 0; i < k; ++i) v += c[i] * y[i];
      if (magnitude) v = std::abs(v);
      if (v > best || best_row < 0) best = v, best_row = r, best_sample = t;
    }
  };
  const Index first = static_cast<Index>(std::max_element(ynorm, ynorm + n) - ynorm);
  eval(first);
  for (Index t = 0; t < n; ++t)
    if (ynorm[t] * set.rmax + load_l1[t] * extra_scale > best && t != first) eval(t);
}

void run_case(const MovingForceModel& mf, const SegmentTable& table, const SegmentTable* disp_residual,
              const SegmentTable* twist_residual, const std::vector<ExactStep>& steps_all,
              const MovingForceCases& cases, Index train, Index speed, const std::vector<Subset>& groups,
              const std::vector<std::vector<Subset>>& by_filter, const Subset& twist_all,
              MovingForcePeaks& out, Workspace& w) {
  const Index m = mf.omega.size();
  const Index cs = train * cases.n_speeds() + speed;
  const Index n = cases.n_samples[static_cast<std::size_t>(cs)];
  const ExactStep* st = steps_all.data() + speed * m;
  const double V = cases.speed[static_cast<std::size_t>(speed)], dt = cases.dt[static_cast<std::size_t>(speed)];
  const double front0 = cases.front_at_t0[static_cast<std::size_t>(speed)];
  const Index a0 = cases.train_first[static_cast<std::size_t>(train)];
  const Index na = cases.train_first[static_cast<std::size_t>(train + 1)] - a0;
  const double* offset = cases.axle_offset.data() + a0;
  const double* channel = cases.axle_channel.data() + load_channels * a0;

  AxleLoads axles{table, offset, channel, na, w.cursor.data()};
  double* load_l1 = w.load_l1.data();
  const auto load = [&](Index t, double* p) {
    load_l1[t] = axles.add(front0 + V * (static_cast<double>(t) * dt), p);
  };

  double* q = w.q.data();
  double* v = w.v.data();
  double* p0 = w.p0.data();
  double* p1 = w.p1.data();
  std::fill(q, q + m, 0.0);
  std::fill(v, v + m, 0.0);
  load(0, p0);
  double* Q = w.q_hist.data();
  double* A = w.qdd_hist.data();
  for (Index i = 0; i < m; ++i) {
    Q[i] = 0.0;
    A[i] = p0[i];  // at rest: q'' = p
  }
  for (Index t = 1; t < n; ++t) {
    load(t, p1);
    double* Qt = Q + t * m;
    double* At = A + t * m;
    for (Index i = 0; i < m; ++i) {
      const ExactStep& e = st[i];
      const double qn = e.a * q[i] + e.b * v[i] + e.c * p0[i] + e.d * p1[i];
      const double vn = e.ad * q[i] + e.bd * v[i] + e.cd * p0[i] + e.dd * p1[i];
      q[i] = qn;
      v[i] = vn;
      Qt[i] = qn;
      const double w0 = mf.omega[i];
      At[i] = p1[i] - 2.0 * mf.zeta[i] * w0 * vn - w0 * w0 * qn;
    }
    std::swap(p0, p1);
  }

  // residual (quasi-static) read-outs of the modes left out, evaluated only where a peak may be
  const auto no_extra = [](Index) -> const double* { return nullptr; };
  const auto residual_at = [&](const SegmentTable* table_r, std::vector<double>& buffer) {
    return [&, table_r](Index t) -> const double* {
      if (table_r == nullptr) return nullptr;
      add_loads_at(*table_r, offset, channel, na, front0 + V * (static_cast<double>(t) * dt), buffer.data());
      return buffer.data();
    };
  };
  const auto disp_extra = residual_at(disp_residual, w.disp_extra);
  const auto twist_extra = residual_at(twist_residual, w.twist_extra);
  const double disp_scale = disp_residual ? shape_bound(*disp_residual) : 0.0;
  const double twist_scale = twist_residual ? shape_bound(*twist_residual) : 0.0;
  const double* l1 = w.load_l1.data();

  // peaks on q: displacement per group, twist
  double* Y = w.projected.data();
  double* ynorm = w.norm.data();
  for (int g = 0; g < mf.n_groups; ++g) {
    double best = -std::numeric_limits<double>::infinity();
    Index row = -1, sample = -1;
    row_peak(groups[static_cast<std::size_t>(g)], Q, n, m, false, disp_extra, l1, disp_scale, Y, ynorm, best, row,
             sample);
    out.displacement[cs * mf.n_groups + g] = row >= 0 ? best : std::numeric_limits<double>::quiet_NaN();
    out.displacement_row[cs * mf.n_groups + g] = row;
    out.displacement_sample[cs * mf.n_groups + g] = sample;
  }
  {
    double best = 0.0;
    Index row = -1, sample = -1;
    row_peak(twist_all, Q, n, m, true, twist_extra, l1, twist_scale, Y, ynorm, best, row, sample);
    out.twist[cs] = row >= 0 ? best : std::numeric_limits<double>::quiet_NaN();
    out.twist_row[cs] = row;
    out.twist_sample[cs] = sample;
  }
  const bool keep = !out.modal_displacement.empty() && out.modal_displacement[static_cast<std::size_t>(cs)] != nullptr;
  if (keep) std::memcpy(out.modal_displacement[static_cast<std::size_t>(cs)], Q, sizeof(double) * n * m);
  const bool keep_acc =
      !out.modal_acceleration.empty() && out.modal_acceleration[static_cast<std::size_t>(cs)] != nullptr;

  // filtered accelerations, per filter
  double best = 0.0;
  Index row = -1, sample = -1;
  double* F = w.filtered.data();
  for (std::size_t f = 0; f < mf.filters.size(); ++f) {
    if (by_filter[f].empty() && !keep_acc) continue;  // (a filter with no rows: none of its subsets)
    std::memcpy(F, A, sizeof(double) * n * m);
    for (Index i = 0; i < m; ++i) zero_phase_filter(mf.filters[f], F + i, n, m, w.filter_scratch.data());
    if (keep_acc)
      std::memcpy(out.modal_acceleration[static_cast<std::size_t>(cs)] + static_cast<Index>(f) * n * m, F,
                  sizeof(double) * n * m);
    for (const Subset& set : by_filter[f])
      row_peak(set, F, n, m, true, no_extra, l1, 0.0, Y, ynorm, best, row, sample);
  }
  out.acceleration[cs] = row >= 0 ? best : std::numeric_limits<double>::quiet_NaN();
  out.acceleration_row[cs] = row;
  out.acceleration_sample[cs] = sample;
}

}  // namespace

void run_moving_force_cases(const MovingForceModel& mf, const MovingForceCases& cases, MovingForcePeaks& out,
                            int threads) {
  TB_CHECK_ARG(mf.model != nullptr, "moving-force kernel: no model");
  const BridgeModel& model = *mf.model;
  const Index m = mf.omega.size();
  TB_CHECK_ARG(m >= 1, "moving-force kernel: need at least one mode");
  TB_CHECK_ARG(mf.track_line >= 0 && mf.track_line < static_cast<int>(model.track_lines().size()),
               "moving-force kernel: track line ", mf.track_line, " does not exist");
  TB_CHECK_SIZE("mode shapes rows (free DOFs)", model.n_free(), mf.shapes.rows());
  TB_CHECK_SIZE("mode shapes columns (modes)", m, mf.shapes.cols());
  TB_CHECK_SIZE("damping ratios", m, mf.zeta.size());
  TB_CHECK_SIZE("displacement rows columns", m, mf.displacement_rows.cols());
  TB_CHECK_SIZE("displacement groups", mf.displacement_rows.rows(), static_cast<Index>(mf.displacement_group.size()));
  TB_CHECK_SIZE("acceleration rows columns", m, mf.acceleration_rows.cols());
  TB_CHECK_SIZE("acceleration filters", mf.acceleration_rows.rows(), static_cast<Index>(mf.acceleration_filter.size()));
  TB_CHECK_SIZE("twist rows columns", m, mf.twist_rows.cols());
  TB_CHECK_ARG(mf.n_groups >= 1, "moving-force kernel: need at least one displacement group");
  for (int g : mf.displacement_group)
    TB_CHECK_ARG(g >= 0 && g < mf.n_groups, "moving-force kernel: displacement group ", g, " outside [0, ", mf.n_groups,
                 ")");
  TB_CHECK_ARG(mf.acceleration_group.empty() || mf.acceleration_group.size() == mf.acceleration_filter.size(),
               "moving-force kernel: acceleration groups: expected one per acceleration row");
  for (int g : mf.acceleration_group) TB_CHECK_ARG(g >= 0, "moving-force kernel: acceleration group must be >= 0");
  for (int f : mf.acceleration_filter)
    TB_CHECK_ARG(f >= 0 && f < static_cast<int>(mf.filters.size()), "moving-force kernel: acceleration filter ", f,
                 " does not exist");
  Index max_pad = 0;
  for (const auto& f : mf.filters) {
    TB_CHECK_ARG(f.sos.cols() == 6 && f.zi.rows() == f.sos.rows() && f.zi.cols() == 2 && f.sos.rows() <= 16,
                 "moving-force kernel: a filter needs sos (n, 6) and zi (n, 2), n <= 16");
    TB_CHECK_ARG(f.padlen >= 0, "moving-force kernel: filter padlen must be >= 0");
    max_pad = std::max(max_pad, f.padlen);
  }
  const Index nt = cases.n_trains(), nv = cases.n_speeds();
  TB_CHECK_ARG(nt >= 1 && cases.train_first.front() == 0, "moving-force kernel: need at least one train");
  const Index n_axles = cases.train_first.back();
  TB_CHECK_SIZE("axle offsets", n_axles, static_cast<Index>(cases.axle_offset.size()));
  TB_CHECK_SIZE("axle channel loads", load_channels * n_axles, static_cast<Index>(cases.axle_channel.size()));
  Index max_axles = 0;
  for (Index k = 0; k < nt; ++k) {
    const Index count = cases.train_first[static_cast<std::size_t>(k + 1)] - cases.train_first[static_cast<std::size_t>(k)];
    TB_CHECK_ARG(count >= 0, "moving-force kernel: train_first must not decrease");
    max_axles = std::max(max_axles, count);
  }
  TB_CHECK_SIZE("time steps", nv, static_cast<Index>(cases.dt.size()));
  TB_CHECK_SIZE("front positions", nv, static_cast<Index>(cases.front_at_t0.size()));
  TB_CHECK_SIZE("sample counts (trains x speeds)", nt * nv, static_cast<Index>(cases.n_samples.size()));
  for (Index n : cases.n_samples) TB_CHECK_ARG(n >= 1, "moving-force kernel: need at least one sample per case");
  const Index max_samples = std::max<Index>(1, *std::max_element(cases.n_samples.begin(), cases.n_samples.end()));
  std::vector<ExactStep> steps(static_cast<std::size_t>(nv * m));
  for (Index j = 0; j < nv; ++j) {
    TB_CHECK_ARG(std::isfinite(cases.speed[static_cast<std::size_t>(j)]) && cases.speed[static_cast<std::size_t>(j)] > 0,
                 "moving-force kernel: speeds must be > 0");
    for (Index i = 0; i < m; ++i)
      at(steps, j * m + i) = exact_step(mf.omega[i], mf.zeta[i], at(cases.dt, j));
  }
  const Index n_cases = nt * nv;
  TB_CHECK_ARG(out.displacement && out.displacement_row && out.displacement_sample && out.acceleration &&
                   out.acceleration_row && out.acceleration_sample && out.twist && out.twist_row && out.twist_sample,
               "moving-force kernel: peak outputs missing");
  TB_CHECK_ARG(out.modal_displacement.empty() || static_cast<Index>(out.modal_displacement.size()) == n_cases,
               "moving-force kernel: one modal displacement history pointer per case");
  TB_CHECK_ARG(out.modal_acceleration.empty() || static_cast<Index>(out.modal_acceleration.size()) == n_cases,
               "moving-force kernel: one modal acceleration history pointer per case");

  const SegmentTable table = tabulate(model, mf.track_line, mf.shapes);
  const bool has_disp_res = mf.displacement_residual.cols() > 0, has_twist_res = mf.twist_residual.cols() > 0;
  if (has_disp_res) {
    TB_CHECK_SIZE("displacement residual rows (free DOFs)", model.n_free(), mf.displacement_residual.rows());
    TB_CHECK_SIZE("displacement residual columns (rows)", mf.displacement_rows.rows(), mf.displacement_residual.cols());
  }
  if (has_twist_res) {
    TB_CHECK_SIZE("twist residual rows (free DOFs)", model.n_free(), mf.twist_residual.rows());
    TB_CHECK_SIZE("twist residual columns (rows)", mf.twist_rows.rows(), mf.twist_residual.cols());
  }
  const SegmentTable disp_table = has_disp_res ? tabulate(model, mf.track_line, mf.displacement_residual) : SegmentTable{};
  const SegmentTable twist_table = has_twist_res ? tabulate(model, mf.track_line, mf.twist_residual) : SegmentTable{};
  const SegmentTable* disp_res = has_disp_res ? &disp_table : nullptr;
  const SegmentTable* twist_res = has_twist_res ? &twist_table : nullptr;
  std::vector<std::vector<Index>> group_rows(static_cast<std::size_t>(mf.n_groups));
  for (Index r = 0; r < mf.displacement_rows.rows(); ++r)
    group_rows[static_cast<std::size_t>(mf.displacement_group[static_cast<std::size_t>(r)])].push_back(r);
  std::vector<Subset> groups;
  for (auto& rows : group_rows) groups.push_back(make_subset(mf.displacement_rows, std::move(rows)));
  // acceleration rows by filter, and within a filter by group (span): each span's rows see mostly
  // its own modes, which keeps the bound of the peak search tight
  int n_acc_groups = 1;
  for (int g : mf.acceleration_group) n_acc_groups = std::max(n_acc_groups, g + 1);
  std::vector<std::vector<Subset>> by_filter(mf.filters.size());
  for (std::size_t f = 0; f < mf.filters.size(); ++f) {
    std::vector<std::vector<Index>> rows(static_cast<std::size_t>(n_acc_groups));
    for (Index r = 0; r < mf.acceleration_rows.rows(); ++r)
      if (mf.acceleration_filter[static_cast<std::size_t>(r)] == static_cast<int>(f))
        at(rows, mf.acceleration_group.empty() ? 0 : at(mf.acceleration_group, r)).push_back(r);
    for (auto& list : rows)
      if (!list.empty()) by_filter[f].push_back(make_subset(mf.acceleration_rows, std::move(list)));
  }

  for (Index k = 0; k < nt; ++k)
    for (Index a = at(cases.train_first, k) + 1; a < at(cases.train_first, k + 1); ++a)
      TB_CHECK_ARG(cases.axle_offset[static_cast<std::size_t>(a)] >= cases.axle_offset[static_cast<std::size_t>(a - 1)],
                   "moving-force kernel: the axle offsets of train ", k, " must not decrease (front to rear)");
  std::vector<Index> every(static_cast<std::size_t>(mf.twist_rows.rows()));
  for (Index r = 0; r < mf.twist_rows.rows(); ++r) every[static_cast<std::size_t>(r)] = r;
  const Subset twist_all = make_subset(mf.twist_rows, std::move(every));

  const int workers = std::max(1, std::min<int>(threads, static_cast<int>(n_cases)));
  if (workers == 1) {
    Workspace w(max_samples, m, max_axles, max_pad, mf.displacement_rows.rows(), mf.twist_rows.rows());
    for (Index c = 0; c < n_cases; ++c)
      run_case(mf, table, disp_res, twist_res, steps, cases, c / nv, c % nv, groups, by_filter, twist_all, out, w);
    return;
  }
  // Cases are independent; each worker has its own scratch. The inputs were validated above, so
  // nothing inside the parallel region throws.
#pragma omp parallel num_threads(workers)
  {
    Workspace w(max_samples, m, max_axles, max_pad, mf.displacement_rows.rows(), mf.twist_rows.rows());
#pragma omp for schedule(dynamic, 1)
    for (Index c = 0; c < n_cases; ++c)
      run_case(mf, table, disp_res, twist_res, steps, cases, c / nv, c % nv, groups, by_filter, twist_all, out, w);
  }
}

void static_influence_peaks(const BridgeModel& model, int track_line, const Matrix& influence,
                            const std::vector<int>& group, int n_groups, const MovingForceCases& cases,
                            const std::vector<double>& front_start, const std::vector<double>& spacing,
                            const std::vector<Index>& n_positions, double* peak, Index* row, Index* position) {
  TB_CHECK_ARG(track_line >= 0 && track_line < static_cast<int>(model.track_lines().size()),
               "static pass: track line ", track_line, " does not exist");
  TB_CHECK_SIZE("influence rows (free DOFs)", model.n_free(), influence.rows());
  const Index nr = influence.cols(), nt = cases.n_trains();
  TB_CHECK_SIZE("read-out groups", nr, static_cast<Index>(group.size()));
  TB_CHECK_ARG(n_groups >= 1, "static pass: need at least one group");
  for (int g : group) TB_CHECK_ARG(g >= 0 && g < n_groups, "static pass: group ", g, " outside [0, ", n_groups, ")");
  TB_CHECK_ARG(nt >= 1, "static pass: need at least one train");
  TB_CHECK_SIZE("front_start", nt, static_cast<Index>(front_start.size()));
  TB_CHECK_SIZE("spacing", nt, static_cast<Index>(spacing.size()));
  TB_CHECK_SIZE("n_positions", nt, static_cast<Index>(n_positions.size()));
  TB_CHECK_SIZE("axle channel loads", load_channels * cases.train_first.back(), static_cast<Index>(cases.axle_channel.size()));
  for (Index k = 0; k < nt; ++k) {
    TB_CHECK_ARG(std::isfinite(spacing[static_cast<std::size_t>(k)]) && spacing[static_cast<std::size_t>(k)] > 0,
                 "static pass: spacing must be > 0");
    for (Index a = at(cases.train_first, k) + 1; a < at(cases.train_first, k + 1); ++a)
      TB_CHECK_ARG(cases.axle_offset[static_cast<std::size_t>(a)] >= cases.axle_offset[static_cast<std::size_t>(a - 1)],
                   "static pass: the axle offsets of train ", k, " must not decrease (front to rear)");
  }
  const SegmentTable table = tabulate(model, track_line, influence);
  std::vector<double> values(static_cast<std::size_t>(nr));
  Index max_axles = 0;
  for (Index k = 0; k < nt; ++k)
    max_axles = std::max(max_axles, at(cases.train_first, k + 1) - at(cases.train_first, k));
  std::vector<Index> cursor(static_cast<std::size_t>(std::max<Index>(max_axles, 1)));
  for (Index k = 0; k < nt; ++k) {
    const Index a0 = cases.train_first[static_cast<std::size_t>(k)];
    AxleLoads axles{table, cases.axle_offset.data() + a0, cases.axle_channel.data() + load_channels * a0,
                    cases.train_first[static_cast<std::size_t>(k + 1)] - a0, cursor.data()};
    for (int g = 0; g < n_groups; ++g) {
      peak[k * n_groups + g] = std::numeric_limits<double>::quiet_NaN();
      row[k * n_groups + g] = -1;
      position[k * n_groups + g] = -1;
    }
    for (Index j = 0; j < n_positions[static_cast<std::size_t>(k)]; ++j) {
      axles.add(front_start[static_cast<std::size_t>(k)] + static_cast<double>(j) * spacing[static_cast<std::size_t>(k)],
                values.data());
      if (axles.hi == axles.lo) continue;  // nothing on the line
      for (Index r = 0; r < nr; ++r) {
        const Index slot = k * n_groups + group[static_cast<std::size_t>(r)];
        if (row[slot] < 0 || values[static_cast<std::size_t>(r)] > peak[slot])
          peak[slot] = values[static_cast<std::size_t>(r)], row[slot] = r, position[slot] = j;
      }
    }
  }
}

}  // namespace trainbridge::bridge
