#pragma once
// One wheelset-like contact on track line 0 for the pass tests: positions s0 + v t (held at s_end
// once reached), a vertical force shared by the two rails, the arrays a ContactLoads views.
#include <algorithm>
#include <cstddef>
#include <functional>
#include <vector>

#include "trainbridge/bridge/newmark_integrator.hpp"
#include "trainbridge/common/channels.hpp"

namespace trainbridge::testing_fixtures {

struct SingleContact {
  Index n_samples;
  std::vector<int> track_line{0};
  std::vector<double> position, speed, forces;

  SingleContact(Index n, double dt, double s0, double v, double s_end, const std::function<double(Index)>& vertical)
      : n_samples(n), position(static_cast<std::size_t>(n)), speed(position.size(), v),
        forces(position.size() * force_channels, 0.0) {
    for (Index k = 0; k < n; ++k) {
      const auto at = static_cast<std::size_t>(k);
      position[at] = std::min(s0 + v * dt * static_cast<double>(k), s_end);
      forces[force_channels * at + force_P_left] = 0.5 * vertical(k);
      forces[force_channels * at + force_P_right] = 0.5 * vertical(k);
    }
  }
  bridge::ContactLoads loads() const {
    bridge::ContactLoads l;
    l.n_samples = n_samples;
    l.n_contacts = 1;
    l.track_line = track_line.data();
    l.position = position.data();
    l.speed = speed.data();
    l.forces = forces.data();
    return l;
  }
};

}  // namespace trainbridge::testing_fixtures
