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
  // cos(n x), sin(n x) for n = 1..H by angle addition, shared by all joints;
  // value and all three derivatives as ONE matrix–vector product of the
  // harmonics [cos nx; sin nx] with a table built at construction (rows: θ,
  // θ̇/ω, −θ̈/ω², θ⃛/ω³ of every joint; columns scaled by n, n², n³), summed
  // column by column as the recurrence produces each harmonic.
  Point at_angle(Scalar x, Scalar rate) const noexcept {
    using std::cos;
    using std::sin;
    const Scalar c1 = cos(x);
    const Scalar s1 = sin(x);
    Scalar cos_n = c1, sin_n = s1;  // n = 1
    Stacked y = table_.col(0) * cos_n + table_.col(Order) * sin_n;
    for (int k = 1; k < Order; ++k) {  // n = k + 1
      const Scalar next_cos = cos_n * c1 - sin_n * s1;
      sin_n = sin_n * c1 + cos_n * s1;
      cos_n = next_cos;
      y += table_.col(k) * cos_n + table_.col(Order + k) * sin_n;
    }
    const Scalar r2 = rate * rate;
    Point p;
    p.position = a0_ + y.template segment<Dof>(0);
    p.velocity = rate * y.template segment<Dof>(Dof);
    p.acceleration = -r2 * y.template segment<Dof>(2 * Dof);
    p.jerk = (r2 * rate) * y.template segment<Dof>(3 * Dof);
    return p;
  }

  // With n = k + 1 and the joint's a_n, b_n (columns k: cos, Order + k: sin):
  //   θ:      [ a_n        b_n      ]     θ̇/ω:  [ n b_n     −n a_n  ]
  //   −θ̈/ω²:  [ n² a_n     n² b_n   ]     θ⃛/ω³: [ −n³ b_n   n³ a_n  ]
  void tabulate() noexcept {
    for (int i = 0; i < Dof; ++i) {
      const Series& f = series_[static_cast<std::size_t>(i)];
      a0_[i] = f.a0;
      for (int k = 0; k < Order; ++k) {
        const Scalar n(k + 1);
        const Scalar a = f.a[k], b = f.b[k];
        table_(i, k) = a;
        table_(i, Order + k) = b;
        table_(Dof + i, k) = n * b;
        table_(Dof + i, Order + k) = -n * a;
        table_(2 * Dof + i, k) = n * n * a;
        table_(2 * Dof + i, Order + k) = n * n * b;
        table_(3 * Dof + i, k) = -n * n * n * b;
        table_(3 * Dof + i, Order + k) = n * n * n * a;
      }
    }
  }

  using Stacked = Eigen::Matrix<Scalar, 4 * Dof, 1>;  // θ, θ̇/ω, −θ̈/ω², θ⃛/ω³
  using Table = Eigen::Matrix<Scalar, 4 * Dof, 2 * Order>;
  Eigen::Matrix<Scalar, Dof, 1> a0_;
  Table table_;
  std::array<Series, Dof> series_;
  Scalar omega_rad_s_;
};

}  // namespace rlc
