#include "trainbridge/bridge/track_kinematics.hpp"

#include <algorithm>

#include "trainbridge/bridge/contact_field.hpp"
#include "trainbridge/common/channels.hpp"
#include "trainbridge/common/errors.hpp"

namespace trainbridge::bridge {

namespace {
// A row over the element's 12 local DOFs to the global frame (row_local T), block by block.
void to_global(const ElementGeometry& el, const double local[12], double global[12]) {
  if (el.aligned) {
    std::copy(local, local + 12, global);
    return;
  }
  for (int b = 0; b < 4; ++b) {
    const Eigen::Map<const Eigen::RowVector3d> loc(&local[3 * b]);
    Eigen::Map<Eigen::RowVector3d> glob(&global[3 * b]);
    glob = loc * el.rotation;
  }
}
}  // namespace

void interpolate_contact(const BridgeModel& model, int line_index, double s, ContactInterpolation& out) {
  const TrackLine& line = model.track_lines()[static_cast<std::size_t>(line_index)];
  out.on_bridge = false;
  if (!(s >= line.s_begin() && s <= line.s_end())) return;  // rigid track outside the line
  // Last segment whose start is <= s.
  const auto& segs = line.segments;
  auto it = std::upper_bound(segs.begin(), segs.end(), s,
                             [](double value, const TrackSegment& seg) { return value < seg.s_start; });
  const TrackSegment& seg = *(it == segs.begin() ? it : it - 1);
  const ElementGeometry& el = model.elements()[static_cast<std::size_t>(seg.element)];
  const double l = el.length;
  const double sigma = seg.reversed ? -1.0 : 1.0;
  double xi = std::clamp((s - seg.s_start) / l, 0.0, 1.0);
  if (seg.reversed) xi = 1.0 - xi;

  // Bending shape functions of xi and their xi-derivatives, on (w1|v1, rot1, w2|v2, rot2): Hermite
  // cubics, or for the linear rule the chord (no rotation terms, zero curvature within the segment).
  // Roll is linear under both rules.
  const double x2 = xi * xi, x3 = x2 * xi;
  const double lin[3][2] = {{1 - xi, xi}, {-1.0, 1.0}, {0.0, 0.0}};
  double h[3][4];
  if (line.interpolation == TrackInterpolation::hermite) {
    const double hermite[3][4] = {{1 - 3 * x2 + 2 * x3, l * (xi - 2 * x2 + x3), 3 * x2 - 2 * x3, l * (x3 - x2)},
                                  {-6 * xi + 6 * x2, l * (1 - 4 * xi + 3 * x2), 6 * xi - 6 * x2, l * (3 * x2 - 2 * xi)},
                                  {-6 + 12 * xi, l * (-4 + 6 * xi), 6 - 12 * xi, l * (6 * xi - 2)}};
    std::copy(&hermite[0][0], &hermite[0][0] + 12, &h[0][0]);
  } else {
    for (int d = 0; d < 3; ++d) h[d][0] = lin[d][0], h[d][1] = 0.0, h[d][2] = lin[d][1], h[d][3] = 0.0;
  }
  const double e = line.eccentricity, height = line.height;

  for (int d = 0; d < 3; ++d) {
    // d/ds = (sigma / l) d/dxi
    const double scale = d == 0 ? 1.0 : (d == 1 ? sigma / l : 1.0 / (l * l));
    double v[12] = {0}, w[12] = {0}, rx[12] = {0};
    // local v = H1 v1 + H2 rz1 + H3 v2 + H4 rz2 ; w = H1 w1 - H2 ry1 + H3 w2 - H4 ry2
    v[1] = h[d][0], v[5] = h[d][1], v[7] = h[d][2], v[11] = h[d][3];
    w[2] = h[d][0], w[4] = -h[d][1], w[8] = h[d][2], w[10] = -h[d][3];
    rx[3] = lin[d][0], rx[9] = lin[d][1];
    double local[3][12];
    for (int k = 0; k < 12; ++k) {
      // Track-centre point at local offset (0, sigma*e, h): z = w + sigma e rx, y = sigma (v - h rx)
      local[deck_vertical][k] = scale * (w[k] + sigma * e * rx[k]);
      local[deck_roll][k] = scale * sigma * rx[k];
      local[deck_lateral][k] = scale * sigma * (v[k] - height * rx[k]);
    }
    // Row over global DOFs: (row_local T), block by block with the 3x3 rotation.
    for (int c = 0; c < 3; ++c) to_global(el, local[c], out.rows[c][d]);
  }
  {
    // Longitudinal displacement of the point (0, sigma e, h) along +s = sigma x_local:
    // sigma (u + h ry - sigma e rz), ry = -dw/dx and rz = dv/dx the bending slopes (d/dx = d/dxi / l).
    double local[12] = {0};
    local[0] = sigma * lin[0][0], local[6] = sigma * lin[0][1];
    const double w_slope[4] = {h[1][0] / l, -h[1][1] / l, h[1][2] / l, -h[1][3] / l};  // on w1, ry1, w2, ry2
    const double v_slope[4] = {h[1][0] / l, h[1][1] / l, h[1][2] / l, h[1][3] / l};    // on v1, rz1, v2, rz2
    const int w_dofs[4] = {2, 4, 8, 10}, v_dofs[4] = {1, 5, 7, 11};
    for (int k = 0; k < 4; ++k) {
      local[w_dofs[k]] += -sigma * height * w_slope[k];
      local[v_dofs[k]] += -e * v_slope[k];
    }
    to_global(el, local, out.longitudinal);
  }
  for (int k = 0; k < 6; ++k) {
    out.full_dofs[k] = dofs_per_node * el.node_i + k;
    out.full_dofs[6 + k] = dofs_per_node * el.node_j + k;
  }
  for (int k = 0; k < 12; ++k) out.free_dofs[k] = model.dof_map()[static_cast<std::size_t>(out.full_dofs[k])];
  out.element = seg.element;
  out.half_gauge = line.half_gauge;
  out.on_bridge = true;
}

void contact_nodal_loads(const ContactInterpolation& ci, const double* F, double loads[12]) {
  double q[load_channels];
  contact_channel_loads(ci, F, q);
  for (int j = 0; j < 12; ++j)
    loads[j] = ci.rows[deck_vertical][0][j] * q[load_vertical] + ci.rows[deck_roll][0][j] * q[load_roll] +
               ci.rows[deck_lateral][0][j] * q[load_lateral];
}

void contact_nodal_loads(const ContactInterpolation& ci, const double* F, double longitudinal, double loads[12]) {
  contact_nodal_loads(ci, F, loads);
  for (int j = 0; j < 12; ++j) loads[j] += ci.longitudinal[j] * longitudinal;
}

void contact_deck_motion(const ContactInterpolation& ci, const double u[12], const double v[12], const double a[12],
                         double V, double A, double motion[deck_channels]) {
  for (int ch = 0; ch < load_channels; ++ch) {
    double n0u = 0, n0v = 0, n0a = 0, n1u = 0, n1v = 0, n2u = 0;
    for (int j = 0; j < 12; ++j) {
      n0u += ci.rows[ch][0][j] * u[j];
      n0v += ci.rows[ch][0][j] * v[j];
      n0a += ci.rows[ch][0][j] * a[j];
      n1u += ci.rows[ch][1][j] * u[j];
      n1v += ci.rows[ch][1][j] * v[j];
      n2u += ci.rows[ch][2][j] * u[j];
    }
    convective_derivatives(n0u, n0v, n0a, n1u, n1v, n2u, V, A, motion + channel_derivatives * ch);
  }
}

void contact_motion_from_histories(const BridgeModel& model, Index n_samples, Index n_contacts, const int* track_line,
                                   const double* position, const double* speed, const double* acceleration,
                                   const double* u, const double* v, const double* a, double* motion) {
  ContactField field(model, n_contacts, track_line, "contact motion from histories: ");
  const Index per_sample = dofs_per_node * model.n_nodes();
  for (Index k = 0; k < n_samples; ++k) {
    const double* uk = u + k * per_sample;
    const double* vk = v + k * per_sample;
    const double* ak = a + k * per_sample;
    field.locate(position + k * n_contacts);
    // the histories hold every DOF of every node (the full numbering)
    const auto state = [&](int, int full, double& ue, double& ve, double& ae) {
      ue = uk[full];
      ve = vk[full];
      ae = ak[full];
    };
    field.deck_motion(speed + k * n_contacts, acceleration ? acceleration + k * n_contacts : nullptr, state,
                      motion + deck_channels * k * n_contacts);
  }
}

}  // namespace trainbridge::bridge
