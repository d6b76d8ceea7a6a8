// Independent oracles for the control tests: the paper gait evaluated term by
// term (cos/sin per harmonic, no recurrence) and the hats by their definition.
#pragma once

#include <rlc/trajectory/presets.hpp>

#include <algorithm>
#include <cmath>

namespace rlc::test {

struct HandPoint {
  double position[2];
  double velocity[2];
  double acceleration[2];
};

/// Paper eqs. (1)–(2) in rad at phase φ, speed factor s: x = 2πφ, dx/dt = s·ω.
inline HandPoint paper_gait_by_hand(double phase, double speed) {
  const auto hip = rlc::presets::paper_hip_deg<double>();
  const auto knee = rlc::presets::paper_knee_deg<double>();
  const double deg = M_PI / 180.0;
  const double x = 2 * M_PI * phase;
  const double rate = speed * 2.094;
  HandPoint p{};
  const rlc::FourierSeries<double, 8>* joints[2] = {&hip, &knee};
  for (int i = 0; i < 2; ++i) {
    const auto& s = *joints[i];
    double q = s.a0, dq = 0, ddq = 0;
    for (int n = 1; n <= 8; ++n) {
      const double a = s.a[n - 1], b = s.b[n - 1];
      q += a * std::cos(n * x) + b * std::sin(n * x);
      dq += n * rate * (-a * std::sin(n * x) + b * std::cos(n * x));
      ddq += -n * n * rate * rate * (a * std::cos(n * x) + b * std::sin(n * x));
    }
    p.position[i] = q * deg;
    p.velocity[i] = dq * deg;
    p.acceleration[i] = ddq * deg;
  }
  return p;
}

/// ξ_j(φ) = max(0, 1 − N·d(φ, j/N)), d the distance on the unit circle.
inline double hat_by_hand(int j, int n, double phase) {
  double d = std::abs(phase - static_cast<double>(j) / n);
  d = std::min(d, 1 - d);
  return std::max(0.0, 1 - n * d);
}

}  // namespace rlc::test
