// A periodic joint-space trajectory: one Fourier series per joint, sharing one
// fundamental frequency ω (paper eqs. 1–2). Positions in rad, time in s.
#pragma once

#include "rlc/core/math.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/trajectory/fourier_series.hpp"

#include <Eigen/Core>

#include <array>
#include <string>

namespace rlc {

/// Desired joint state at one instant (rad, rad/s, rad/s², rad/s³).
template <typename Scalar, int Dof>
struct TrajectoryPoint {
  using Vector = Eigen::Matrix<Scalar, Dof, 1>;
  Vector position = Vector::Zero();
  Vector velocity = Vector::Zero();
  Vector acceleration = Vector::Zero();
  Vector jerk = Vector::Zero();
};

template <typename Scalar, int Dof, int Order>
class JointTrajectory {
 public:
  static_assert(Dof >= 1, "JointTrajectory needs at least one joint");
  using Series = FourierSeries<Scalar, Order>;
  using Point = TrajectoryPoint<Scalar, Dof>;
  static constexpr int kDof = Dof;
  static constexpr int kOrder = Order;

  /// `series[i]` gives joint i in rad; `omega_rad_s` is the fundamental
  /// frequency. Throws ConfigError for ω ≤ 0 or non-finite coefficients.
  JointTrajectory(const std::array<Series, Dof>& series, Scalar omega_rad_s)
      : series_(series), omega_rad_s_(omega_rad_s) {
    require_positive("trajectory.omega_rad_s", omega_rad_s);
    for (int i = 0; i < Dof; ++i) {
      const auto v = series[i].packed();
      require_each("trajectory.joint" + std::to_string(i) + ".coefficients", v,
                   [](const std::string& f, Scalar x) { require_finite(f, x); });
    }
  }

  Scalar omega_rad_s() const noexcept { return omega_rad_s_; }
  Scalar period_s() const noexcept { return Scalar(2) * kPi<Scalar> / omega_rad_s_; }
  const Series& joint(int i) const noexcept { return series_[static_cast<std::size_t>(i)]; }

  /// Desired state at time t_s (s) at nominal speed.
  Point evaluate(Scalar t_s) const noexcept { return at_angle(omega_rad_s_ * t_s, omega_rad_s_); }

  /// Desired state at gait phase φ (any real; one period = 1) when the gait
  /// runs at `speed_factor` × nominal speed: dφ/dt = speed·ω/2π, so time
  /// derivatives are the phase derivatives times (speed·ω)^k. (A speed that
  /// changes adds a term in d(speed)/dt to the acceleration; the phase clock
  /// keeps speed changes slow enough to neglect it.)
  Point at_phase(Scalar phase, Scalar speed_factor = Scalar(1)) const noexcept {
    return at_angle(Scalar(2) * kPi<Scalar> * phase, speed_factor * omega_rad_s_);
  }

 private:
  Point at_angle(Scalar x, Scalar rate) const noexcept {
    Point p;
    const Scalar r2 = rate * rate;
    for (int i = 0; i < Dof; ++i) {
      const auto s = series_[static_cast<std::size_t>(i)].sample(x);
      p.position[i] = s.value;
      p.velocity[i] = s.d1 * rate;
      p.acceleration[i] = s.d2 * r2;
      p.jerk[i] = s.d3 * r2 * rate;
    }
    return p;
  }

  std::array<Series, Dof> series_;
  Scalar omega_rad_s_;
};

}  // namespace rlc
