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
    tabulate();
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
  // cos(n x), sin(n x) for n = 1..H once, by angle addition, shared by all
  // joints; then value and derivatives as small matrix–vector products with
  // coefficient tables scaled by n, n², n³ at construction.
  Point at_angle(Scalar x, Scalar rate) const noexcept {
    using std::cos;
    using std::sin;
    Harmonics c, s;
    c[0] = cos(x);
    s[0] = sin(x);
    for (int k = 1; k < Order; ++k) {
      c[k] = c[k - 1] * c[0] - s[k - 1] * s[0];
      s[k] = s[k - 1] * c[0] + c[k - 1] * s[0];
    }
    Point p;
    const Scalar r2 = rate * rate;
    p.position = a0_ + a_[0] * c + b_[0] * s;
    p.velocity = rate * (b_[1] * c - a_[1] * s);
    p.acceleration = -r2 * (a_[2] * c + b_[2] * s);
    p.jerk = (r2 * rate) * (a_[3] * s - b_[3] * c);
    return p;
  }

  // a_[m](i, k) = a_{k+1} of joint i times (k+1)^m; likewise b_.
  void tabulate() noexcept {
    for (int i = 0; i < Dof; ++i) {
      const Series& f = series_[static_cast<std::size_t>(i)];
      a0_[i] = f.a0;
      for (int k = 0; k < Order; ++k) {
        Scalar scale(1);
        for (int m = 0; m < 4; ++m) {
          a_[m](i, k) = f.a[k] * scale;
          b_[m](i, k) = f.b[k] * scale;
          scale *= Scalar(k + 1);
        }
      }
    }
  }

  using Harmonics = Eigen::Matrix<Scalar, Order, 1>;
  using Table = Eigen::Matrix<Scalar, Dof, Order>;
  Eigen::Matrix<Scalar, Dof, 1> a0_;
  std::array<Table, 4> a_, b_;
  std::array<Series, Dof> series_;
  Scalar omega_rad_s_;
};

}  // namespace rlc
