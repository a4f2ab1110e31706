// The exact propagator of the modal moving-force kernel against the closed-form response of a
// damped SDOF oscillator (unit mass) to step and ramp loads, and to a triangular pulse built from
// shifted ramps by superposition.
//
// References (derived from the equation of motion, checked here at t = 0 and by substitution):
//   step  p = F0:  u = F0/k [1 - e^{-z w t} (cos wd t + z/sqrt(1-z^2) sin wd t)]      (Chopra eq. 4.3.2)
//                  u' = F0/k e^{-z w t} (w^2/wd) sin wd t
//   ramp  p = r t: u = r/k [t - 2z/w + e^{-z w t} (2z/w cos wd t - (1-2z^2)/wd sin wd t)]
//                  u' = (step response with F0 = r)   (the ramp is the integral of the step)
// A load piecewise linear between the samples is reproduced exactly at the samples by the
// recursion, whatever dt: the tolerance is rounding (1e-10 of the peak), and dt is chosen coarse
// (a third of a period) so that any time-integration error would show.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "trainbridge/bridge/modal_moving_force.hpp"
#include "trainbridge/common/errors.hpp"

namespace {

using trainbridge::bridge::exact_step;
using trainbridge::bridge::ExactStep;

struct Sdof {
  double w, z;
  double wd() const { return w * std::sqrt(1.0 - z * z); }
  double k() const { return w * w; }
  // step of F0 = 1 from t = 0 (zero before)
  double step_u(double t) const {
    if (t < 0) return 0.0;
    return (1.0 - std::exp(-z * w * t) * (std::cos(wd() * t) + z / std::sqrt(1 - z * z) * std::sin(wd() * t))) / k();
  }
  double step_v(double t) const {
    if (t < 0) return 0.0;
    return std::exp(-z * w * t) * (w * w / wd()) * std::sin(wd() * t) / k();
  }
  // ramp of slope 1 from t = 0
  double ramp_u(double t) const {
    if (t < 0) return 0.0;
    return (t - 2 * z / w + std::exp(-z * w * t) * (2 * z / w * std::cos(wd() * t) - (1 - 2 * z * z) / wd() * std::sin(wd() * t))) / k();
  }
  double ramp_v(double t) const { return step_u(t); }
};

// Runs the recursion from rest under p(t_n) given at the samples.
void run(const ExactStep& e, const std::vector<double>& p, std::vector<double>& u, std::vector<double>& v) {
  u.assign(p.size(), 0.0);
  v.assign(p.size(), 0.0);
  for (std::size_t n = 1; n < p.size(); ++n) {
    u[n] = e.a * u[n - 1] + e.b * v[n - 1] + e.c * p[n - 1] + e.d * p[n];
    v[n] = e.ad * u[n - 1] + e.bd * v[n - 1] + e.cd * p[n - 1] + e.dd * p[n];
  }
}

TEST(ExactStep, StepLoadIsExactAtAnyStep) {
  for (double z : {0.0, 0.02, 0.3}) {
    const Sdof s{2 * M_PI * 5.0, z};
    const double dt = 1.0 / 5.0 / 3.0;  // a third of the period
    const ExactStep e = exact_step(s.w, s.z, dt);
    std::vector<double> p(200, 1.0), u, v;  // on from t = 0 (sample 0 already loaded)
    run(e, p, u, v);
    double peak = 0;
    for (double x : u) peak = std::max(peak, std::abs(x));
    for (std::size_t n = 0; n < p.size(); ++n) {
      const double t = n * dt;
      EXPECT_NEAR(u[n], s.step_u(t), 1e-10 * peak) << "zeta " << z << " n " << n;
      EXPECT_NEAR(v[n], s.step_v(t), 1e-10 * peak * s.w) << "zeta " << z << " n " << n;
    }
  }
}

TEST(ExactStep, RampLoadIsExactAtAnyStep) {
  for (double z : {0.0, 0.05, 0.6}) {
    const Sdof s{2 * M_PI * 3.0, z};
    const double dt = 1.0 / 3.0 / 3.0;  // a third of the period
    const ExactStep e = exact_step(s.w, s.z, dt);
    std::vector<double> p(60), u, v;
    for (std::size_t n = 0; n < p.size(); ++n) p[n] = n * dt;
    run(e, p, u, v);
    const double peak = s.ramp_u(p.size() * dt);
    for (std::size_t n = 0; n < p.size(); ++n) {
      const double t = n * dt;
      EXPECT_NEAR(u[n], s.ramp_u(t), 1e-10 * peak) << "zeta " << z << " n " << n;
      EXPECT_NEAR(v[n], s.ramp_v(t), 1e-10 * peak * s.w) << "zeta " << z << " n " << n;
    }
  }
}

TEST(ExactStep, TriangularPulseBySuperpositionOfRamps) {
  // p rises linearly to 1 at T, falls to 0 at 2T, then free vibration: ramps at 0 (+1/T), T
  // (-2/T), 2T (+1/T). Kinks on samples, dt = T / 4 with T a fifth of the period.
  const Sdof s{2 * M_PI * 7.0, 0.03};
  const double T = 1.0 / 7.0 / 5.0, dt = T / 4.0;
  const ExactStep e = exact_step(s.w, s.z, dt);
  std::vector<double> p(80, 0.0), u, v;
  for (std::size_t n = 0; n < p.size(); ++n) {
    const double t = n * dt;
    p[n] = t <= T ? t / T : (t <= 2 * T ? 2.0 - t / T : 0.0);
  }
  run(e, p, u, v);
  double peak = 0;
  for (double x : u) peak = std::max(peak, std::abs(x));
  for (std::size_t n = 0; n < p.size(); ++n) {
    const double t = n * dt;
    const double ref = (s.ramp_u(t) - 2 * s.ramp_u(t - T) + s.ramp_u(t - 2 * T)) / T;
    const double ref_v = (s.ramp_v(t) - 2 * s.ramp_v(t - T) + s.ramp_v(t - 2 * T)) / T;
    EXPECT_NEAR(u[n], ref, 1e-10 * peak) << "n " << n;
    EXPECT_NEAR(v[n], ref_v, 1e-10 * peak * s.w) << "n " << n;
  }
  EXPECT_GT(peak, 0.0);
}

TEST(ExactStep, RejectsWhatItCannotPropagate) {
  EXPECT_THROW(exact_step(0.0, 0.02, 1e-3), trainbridge::InputError);   // rigid-body mode
  EXPECT_THROW(exact_step(10.0, 1.0, 1e-3), trainbridge::InputError);   // critically damped
  EXPECT_THROW(exact_step(10.0, -0.1, 1e-3), trainbridge::InputError);
  EXPECT_THROW(exact_step(10.0, 0.02, 0.0), trainbridge::InputError);
}

}  // namespace
