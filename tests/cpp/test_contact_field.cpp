// The contact field of a bridge pass (contact_field.hpp) against references of its own:
// - virtual work: the nodal loads of a contact are the transpose of its motion interpolation, so
//   for any virtual displacement du of the free DOFs, sum_j f_j du_j = q . e(du) with q = Q F the
//   channel loads and e(du) the deck displacement (z, roll, y) the field reads at the contact
//   (Zienkiewicz & Taylor, The Finite Element Method, vol. 1, consistent nodal loads);
// - statics: consistent nodal loads (free and fixed DOFs together) are statically equivalent to
//   the point forces: the resultants Fz = -(P_left + P_right), Fy = H_left + H_right, Fx = the
//   longitudinal force, and the moment about the beam axis Mx = -(e + b0) P_left - (e - b0)
//   P_right - h (H_left + H_right) (docs/conventions.md, "Wheel-rail forces");
// - modal rows: R = N Phi computed densely here (the interpolation rows scattered into a full row
//   over the free DOFs, times the shapes), and the modal load and motion equal to the FE ones
//   projected (Phi^T f) and expanded (u = Phi q);
// - the recorded-node and track-line checks' messages.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "trainbridge/bridge/bridge_model.hpp"
#include "trainbridge/bridge/contact_field.hpp"
#include "trainbridge/bridge/generators.hpp"
#include "trainbridge/common/channels.hpp"
#include "trainbridge/common/errors.hpp"

using namespace trainbridge;
using namespace trainbridge::bridge;

namespace {

constexpr double eccentricity = 1.3, height = 0.9;

// Two simply supported 10 m spans of 5 elements, the track line off the axis (e, h) so that every
// channel (vertical, roll, lateral, longitudinal) loads the deck.
BridgeModel two_spans() {
  BridgeSpec spec = make_girder(2, 10.0, 5, box_girder_section());
  for (TrackLineSpec& line : spec.track_lines) {
    line.eccentricity = eccentricity;
    line.height = height;
  }
  return BridgeModel(spec);
}

// Three contacts: inside span 1, on the pier node between the spans, inside span 2; all on line 0.
const std::vector<int> lines{0, 0, 0};
const std::vector<double> positions{3.7, 10.0, 16.2};

std::vector<double> random_values(std::size_t n, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> out(n);
  for (double& x : out) x = u(gen);
  return out;
}

// q = Q F (track_kinematics.hpp), written out here from docs/conventions.md.
void channel_loads(const double* F, double b0, double q[3]) {
  q[0] = -(F[force_P_left] + F[force_P_right]);
  q[1] = -b0 * (F[force_P_left] - F[force_P_right]);
  q[2] = F[force_H_left] + F[force_H_right];
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(ContactField, LoadsAreTheTransposeOfTheMotion) {
  const BridgeModel model = two_spans();
  ContactField field(model, 3, lines.data(), "test: ");
  field.locate(positions.data());
  const std::vector<double> F = random_values(3 * force_channels, 1);
  const std::vector<double> du = random_values(static_cast<std::size_t>(model.n_free()), 2);
  for (Index c = 0; c < 3; ++c) ASSERT_TRUE(field.on_bridge(c));
  // work of the nodal loads on du (free DOFs; a fixed DOF does not move)
  double work = 0.0;
  field.distribute(F.data(), nullptr, [&](int free, int, double value) {
    if (free >= 0) work += value * du[static_cast<std::size_t>(free)];
  });
  // work of the channel loads on the deck displacement the field reads under du
  std::vector<double> motion(3 * deck_channels);
  const std::vector<double> speed(3, 0.0);
  field.deck_motion(speed.data(), nullptr,
                    [&](int free, int, double& u, double& v, double& a) {
                      u = du[static_cast<std::size_t>(free)];
                      v = a = 0.0;
                    },
                    motion.data());
  double reference = 0.0;
  for (Index c = 0; c < 3; ++c) {
    double q[3];
    channel_loads(F.data() + force_channels * c, field.interpolation(c).half_gauge, q);
    for (int ch = 0; ch < load_channels; ++ch) reference += q[ch] * motion[static_cast<std::size_t>(deck_channels * c + deck_channel(ch, 0))];
  }
  // two sums of 36 products of O(1) terms in different orders: rounding ~ 1e-15
  EXPECT_NEAR(work, reference, 1e-12 * (1.0 + std::abs(reference)));
}

TEST(ContactField, LoadsAreStaticallyEquivalentToTheForces) {
  const BridgeModel model = two_spans();
  ContactField field(model, 3, lines.data(), "test: ");
  field.locate(positions.data());
  std::vector<double> F = random_values(3 * force_channels, 3);
  const std::vector<double> longitudinal = random_values(3, 4);
  for (Index c = 0; c < 3; ++c) {
    // resultants per contact, one contact at a time (the others off the bridge)
    std::vector<double> one(3 * force_channels, 0.0), one_l(3, 0.0);
    for (int f = 0; f < force_channels; ++f)
      one[static_cast<std::size_t>(force_channels * c + f)] = F[static_cast<std::size_t>(force_channels * c + f)];
    one_l[static_cast<std::size_t>(c)] = longitudinal[static_cast<std::size_t>(c)];
    double resultant[dofs_per_node] = {0, 0, 0, 0, 0, 0};  // Fx, Fy, Fz, Mx about the axis
    field.distribute(one.data(), one_l.data(), [&](int, int full, double value) {
      resultant[full % dofs_per_node] += value;  // all nodes on the beam axis (y = z = 0)
    });
    const double* f = F.data() + force_channels * c;
    const double b0 = field.interpolation(c).half_gauge;
    const double Fz = -(f[force_P_left] + f[force_P_right]);
    const double Fy = f[force_H_left] + f[force_H_right];
    const double Mx = -(eccentricity + b0) * f[force_P_left] - (eccentricity - b0) * f[force_P_right] -
                      height * (f[force_H_left] + f[force_H_right]);
    // sums of a few O(1) products: rounding ~ 1e-15
    EXPECT_NEAR(resultant[0], longitudinal[static_cast<std::size_t>(c)], 1e-12) << "contact " << c;
    EXPECT_NEAR(resultant[1], Fy, 1e-12) << "contact " << c;
    EXPECT_NEAR(resultant[2], Fz, 1e-12) << "contact " << c;
    EXPECT_NEAR(resultant[3], Mx, 1e-12) << "contact " << c;
  }
}

TEST(ContactField, ModalRowsAreTheInterpolationRowsTimesTheShapes) {
  const BridgeModel model = two_spans();
  const Index n = model.n_free(), m = 5;
  const std::vector<double> phi_values = random_values(static_cast<std::size_t>(n * m), 5);
  const Matrix shapes = Eigen::Map<const Matrix>(phi_values.data(), n, m);
  ModalContactField modal(model, shapes, 3, lines.data(), true, "test: ");
  modal.locate(positions.data());
  const ContactField& field = modal.field();
  for (Index c = 0; c < 3; ++c) {
    const ContactInterpolation& ci = field.interpolation(c);
    for (int ch = 0; ch < load_channels; ++ch)
      for (int d = 0; d < channel_derivatives; ++d) {
        Vector dense = Vector::Zero(n);  // the interpolation row over all free DOFs
        for (int j = 0; j < element_dofs; ++j)
          if (ci.free_dofs[static_cast<std::size_t>(j)] >= 0) dense[ci.free_dofs[static_cast<std::size_t>(j)]] += ci.rows[ch][d][j];
        const Vector reference = shapes.transpose() * dense;
        // sums of at most 12 O(1) products (O(1/l^2) for the curvature rows): rounding ~ 1e-14
        EXPECT_LT((modal.row(c, ch, d).transpose() - reference).cwiseAbs().maxCoeff(),
                  1e-12 * (1.0 + reference.cwiseAbs().maxCoeff()))
            << "contact " << c << ", channel " << ch << ", derivative " << d;
      }
  }
  // The modal load is the FE load projected on the shapes, p = Phi^T f ...
  const std::vector<double> F = random_values(3 * force_channels, 6);
  const std::vector<double> longitudinal = random_values(3, 7);
  Vector f = Vector::Zero(n);
  field.distribute(F.data(), longitudinal.data(), [&](int free, int, double value) {
    if (free >= 0) f[free] += value;
  });
  Vector p(m);
  modal.load(F.data(), longitudinal.data(), p);
  const Vector p_reference = shapes.transpose() * f;
  EXPECT_LT((p - p_reference).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + p_reference.cwiseAbs().maxCoeff()));
  // ... and the modal deck motion the FE motion of u = Phi q (convective terms included).
  const std::vector<double> qs = random_values(static_cast<std::size_t>(3 * m), 8);
  const Vector q = Eigen::Map<const Vector>(qs.data(), m), qd = Eigen::Map<const Vector>(qs.data() + m, m),
               qdd = Eigen::Map<const Vector>(qs.data() + 2 * m, m);
  const Vector u = shapes * q, v = shapes * qd, a = shapes * qdd;
  const std::vector<double> speed{40.0, 41.0, 42.0}, acceleration{-0.5, 0.3, 0.0};
  std::vector<double> modal_motion(3 * deck_channels), fe_motion(3 * deck_channels);
  modal.deck_motion(speed.data(), acceleration.data(), q, qd, qdd, modal_motion.data());
  field.deck_motion(speed.data(), acceleration.data(),
                    [&](int free, int, double& ue, double& ve, double& ae) {
                      ue = u[free];
                      ve = v[free];
                      ae = a[free];
                    },
                    fe_motion.data());
  for (std::size_t k = 0; k < fe_motion.size(); ++k)
    // V^2 times curvature rows (~ 1600 / l^2) times O(1) states: relative rounding ~ 1e-14
    EXPECT_NEAR(modal_motion[k], fe_motion[k], 1e-11 * (1.0 + std::abs(fe_motion[k]))) << "entry " << k;
}

TEST(ContactField, OffTheBridgeNoLoadAndNoMotion) {
  const BridgeModel model = two_spans();
  ContactField field(model, 1, lines.data(), "test: ");
  const double s = -1.0;
  field.locate(&s);
  EXPECT_FALSE(field.on_bridge(0));
  const double F[force_channels] = {1e5, 1e5, 1e3, 1e3};
  int calls = 0;
  field.distribute(F, nullptr, [&](int, int, double) { ++calls; });
  EXPECT_EQ(calls, 0);
  double motion[deck_channels];
  std::fill(motion, motion + deck_channels, 1.0);
  const double V = 10.0;
  field.deck_motion(&V, nullptr, [](int, int, double& u, double& v, double& a) { u = v = a = 1.0; }, motion);
  for (double x : motion) EXPECT_EQ(x, 0.0);
}

TEST(ContactLoadVector, ClearsTheLoadedDofsAndListsEachOnce) {
  ContactLoadVector f(6, 8);
  f.add(4, 1.0);
  f.add(1, 2.0);
  f.add(4, -1.0);  // the sum passes through zero: listed again on the next add
  f.add(4, 3.0);
  f.sort_touched();
  EXPECT_EQ(f.touched(), (std::vector<int>{1, 4}));
  EXPECT_EQ(f.values()[4], 3.0);
  f.clear();
  EXPECT_TRUE(f.touched().empty());
  EXPECT_EQ(f.values().cwiseAbs().maxCoeff(), 0.0);
}

TEST(ContactField, ChecksTrackLinesAndRecordedNodesWithOneMessageEach) {
  const BridgeModel model = two_spans();
  const std::vector<int> bad{0, 2};
  EXPECT_EQ(message_of([&] { const ContactField field(model, 2, bad.data(), "bridge pass: "); }),
            "bridge pass: contact 1 refers to track line 2 but the model has 1 (expected an index in [0, 1))");
  const Index n_nodes = model.n_nodes();
  EXPECT_EQ(message_of([&] { const NodeRecorder recorder(model, {0, static_cast<int>(n_nodes)}); }),
            "record_nodes: expected node indices in [0, " + std::to_string(n_nodes) + "), got " +
                std::to_string(n_nodes));
  EXPECT_EQ(message_of([&] { const NodeRecorder recorder(model, {-1}); }),
            "record_nodes: expected node indices in [0, " + std::to_string(n_nodes) + "), got -1");
  // the recorder writes the six DOFs of each node, zero where fixed (node 0 is supported)
  const NodeRecorder recorder(model, {0, 3});
  std::vector<double> u(2 * 2 * dofs_per_node, -1.0);
  recorder.write(1, [](int free, double& ud, double& vd, double& ad) { ud = vd = ad = 100.0 + free; }, u.data(),
                 nullptr, nullptr);
  for (int c = 0; c < dofs_per_node; ++c) {
    const int d0 = model.free_dof(0, c), d3 = model.free_dof(3, c);
    EXPECT_EQ(u[static_cast<std::size_t>(2 * dofs_per_node + c)], d0 >= 0 ? 100.0 + d0 : 0.0);
    EXPECT_EQ(u[static_cast<std::size_t>(3 * dofs_per_node + c)], d3 >= 0 ? 100.0 + d3 : 0.0);
    EXPECT_EQ(u[static_cast<std::size_t>(c)], -1.0);  // sample 0 untouched
  }
}
