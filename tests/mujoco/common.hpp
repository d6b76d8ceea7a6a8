// Shared helpers of the MuJoCo comparison tests: random postures in the range
// of motion and a relative comparison with an absolute floor.
#pragma once

#include <rlc/cable/rope_geometry.hpp>
#include <rlc/model/leg_parameters.hpp>

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace rlc::test {

constexpr double kDeg = std::numbers::pi / 180.0;
/// Relative tolerance of the MuJoCo comparisons.
constexpr double kRelTol = 1e-9;

struct Posture {
  Eigen::Vector2d q, dq;
};

/// `n` postures: hip in [−30°, 120°], knee flexion in [0°, 120°] (docs/design.md
/// §2), velocities uniform in ±6 rad/s; fixed seed.
inline std::vector<Posture> random_postures(int n, unsigned seed = 20230284u) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> hip(-30 * kDeg, 120 * kDeg), knee(0, 120 * kDeg),
      vel(-6, 6);
  std::vector<Posture> out;
  for (int i = 0; i < n; ++i) {
    Posture p;
    p.q << hip(rng), knee(rng);
    p.dq << vel(rng), vel(rng);
    out.push_back(p);
  }
  return out;
}

/// |a − b| ≤ rel · max(|a|, |b|, floor): relative, with an absolute floor for
/// entries that happen to be near zero (floor = the scale of the terms).
inline ::testing::AssertionResult near_rel(double a, double b, double rel, double floor) {
  const double scale = std::max({std::abs(a), std::abs(b), floor});
  if (std::abs(a - b) <= rel * scale) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << a << " vs " << b << ": |diff| = " << std::abs(a - b) << " > " << rel << " * " << scale;
}

/// The default patient (1.75 m, 70 kg) and the default six-rope geometry for
/// its segment lengths, hip at 0.530 H above the floor (Winter: greater
/// trochanter height).
inline LegParameters<double> default_leg() {
  return LegParameters<double>::default_scenario();
}
inline RopeGeometry<double> default_ropes(const LegParameters<double>& p = default_leg()) {
  return RopeGeometry<double>::default_for(p.thigh.length_m, p.shank.length_m, 0.530 * 1.75);
}

}  // namespace rlc::test
