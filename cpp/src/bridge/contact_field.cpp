#include "trainbridge/bridge/contact_field.hpp"

#include "trainbridge/common/errors.hpp"

namespace trainbridge::bridge {

void check_track_lines(const BridgeModel& model, Index n_contacts, const int* track_line, const char* who) {
  const int n_lines = static_cast<int>(model.track_lines().size());
  for (Index c = 0; c < n_contacts; ++c)
    TB_CHECK_ARG(track_line[c] >= 0 && track_line[c] < n_lines, who, "contact ", c, " refers to track line ",
                 track_line[c], " but the model has ", n_lines, " (expected an index in [0, ", n_lines, "))");
}

ContactField::ContactField(const BridgeModel& model, Index n_contacts, const int* track_line, const char* who)
    : model_(&model) {
  check_track_lines(model, n_contacts, track_line, who);
  track_line_.assign(track_line, track_line + n_contacts);
  interp_.resize(static_cast<std::size_t>(n_contacts));
}

ModalContactField::ModalContactField(const BridgeModel& model, const Matrix& shapes, Index n_contacts,
                                     const int* track_line, bool longitudinal, const char* who)
    : field_(model, n_contacts, track_line, who),
      shapes_(shapes),
      rows_(deck_channels * std::max<Index>(n_contacts, 1), shapes.cols()),
      longitudinal_rows_(longitudinal ? n_contacts : 0, shapes.cols()) {}

void ModalContactField::locate(const double* position) {
  field_.locate(position);
  const bool longitudinal = longitudinal_rows_.rows() > 0;
  for (Index c = 0; c < n_contacts(); ++c) {
    if (!field_.on_bridge(c)) continue;
    const ContactInterpolation& ip = field_.interpolation(c);
    // R = N Phi over the free DOFs, summed in element-DOF order.
    for (int ch = 0; ch < load_channels; ++ch)
      for (int d = 0; d < channel_derivatives; ++d) {
        auto r = rows_.row(deck_channels * c + channel_derivatives * ch + d);
        r.setZero();
        for (int j = 0; j < element_dofs; ++j) {
          const int dof = ip.free_dofs[static_cast<std::size_t>(j)];
          if (dof >= 0) r += ip.rows[ch][d][j] * shapes_.row(dof);
        }
      }
    if (longitudinal) {
      auto r = longitudinal_rows_.row(c);
      r.setZero();
      for (int j = 0; j < element_dofs; ++j) {
        const int dof = ip.free_dofs[static_cast<std::size_t>(j)];
        if (dof >= 0) r += ip.longitudinal[j] * shapes_.row(dof);
      }
    }
  }
}

void ModalContactField::load(const double* forces, const double* longitudinal, Vector& p) const {
  p.setZero();
  for (Index c = 0; c < n_contacts(); ++c) {
    if (!field_.on_bridge(c)) continue;
    double q[load_channels];
    contact_channel_loads(field_.interpolation(c), forces + force_channels * c, q);
    for (int ch = 0; ch < load_channels; ++ch) p += q[ch] * row(c, ch, 0).transpose();
    if (longitudinal) p += longitudinal[c] * longitudinal_rows_.row(c).transpose();
  }
}

void ModalContactField::deck_motion(const double* speed, const double* acceleration, const Vector& q,
                                    const Vector& qd, const Vector& qdd, double* motion) const {
  for (Index c = 0; c < n_contacts(); ++c) {
    double* dst = motion + deck_channels * c;
    if (!field_.on_bridge(c)) {
      std::memset(dst, 0, deck_channels * sizeof(double));
      continue;
    }
    const double V = speed[c], A = acceleration ? acceleration[c] : 0.0;
    for (int ch = 0; ch < load_channels; ++ch) {
      const auto r0 = row(c, ch, 0), r1 = row(c, ch, 1), r2 = row(c, ch, 2);
      convective_derivatives(r0.dot(q), r0.dot(qd), r0.dot(qdd), r1.dot(q), r1.dot(qd), r2.dot(q), V, A,
                             dst + channel_derivatives * ch);
    }
  }
}

NodeRecorder::NodeRecorder(const BridgeModel& model, const std::vector<int>& nodes) {
  free_dofs_.reserve(dofs_per_node * nodes.size());
  for (int node : nodes) {
    TB_CHECK_ARG(node >= 0 && node < model.n_nodes(), "record_nodes: expected node indices in [0, ", model.n_nodes(),
                 "), got ", node);
    for (int c = 0; c < dofs_per_node; ++c) free_dofs_.push_back(model.free_dof(node, c));
  }
}

}  // namespace trainbridge::bridge
