// Test bench for the joint-space tests of the safety component: the 2-DOF leg
// (eq. 3) integrated by RK4 with the torque held over each 1 ms period, a gait
// phase clock whose speed the test may change at any period
// (GaitPhaseClock::set_speed: φ does not jump), a disturbance scale, and an
// encoder-like sensor. simulate() runs the whole run at one speed; the tests
// here need changes mid-run, so they drive this bench period by period.
#pragma once

#include <rlc/control/types.hpp>
#include <rlc/model/model.hpp>
#include <rlc/sim/rk4.hpp>
#include <rlc/trajectory/trajectory.hpp>

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <numbers>

namespace rlc::test {

/// Encoder-like measurement noise. θ: white, σ_θ per sample (0.1° in the
/// soak). θ̇: the noise a real velocity estimate has — the position noise
/// differentiated (backward difference) and low-pass filtered (first order,
/// cut-off f_c, y_k = α y_{k−1} + (1−α) d_k, α = e^{−2π f_c dt}). The true
/// velocity is passed through unfiltered (an ideal, lag-free estimator of the
/// signal), so only the noise is modelled. Its standard deviation is
///   σ_θ̇ = σ_θ (1−α)/dt · √(2/(1+α))   (≈ 2π f_c σ_θ for f_c ≪ 1/dt),
/// 0.108 rad/s (6.2°/s) for σ_θ = 0.1°, f_c = 10 Hz, dt = 1 ms — and it is
/// correlated over ~1/(2π f_c) = 16 ms, like a real filtered estimate, unlike
/// white noise of the same σ. (Plain differencing, σ_θ·√2/dt = 2.5 rad/s,
/// would be no velocity estimate at all.)
class EncoderSensor {
 public:
  using Vector2 = Eigen::Vector2d;
  EncoderSensor(double sigma_rad, double cutoff_hz, double dt_s, std::uint64_t seed = 1)
      : sigma_(sigma_rad), dt_(dt_s), alpha_(std::exp(-2 * std::numbers::pi * cutoff_hz * dt_s)) {
    typename MeasurementNoise<double>::Parameters p;
    p.seed = seed;
    rng_ = MeasurementNoise<double>(p);
  }
  static double velocity_sigma(double sigma_rad, double cutoff_hz, double dt_s) {
    const double a = std::exp(-2 * std::numbers::pi * cutoff_hz * dt_s);
    return sigma_rad * (1 - a) / dt_s * std::sqrt(2 / (1 + a));
  }
  void measure(const Vector2& q, const Vector2& dq, Vector2& q_m, Vector2& dq_m) noexcept {
    Vector2 n;
    n[0] = sigma_ * rng_.standard_normal();
    n[1] = sigma_ * rng_.standard_normal();
    const Vector2 d = (n - previous_) / dt_;
    filtered_ = alpha_ * filtered_ + (1 - alpha_) * d;
    previous_ = n;
    q_m = q + n;
    dq_m = dq + filtered_;
  }

 private:
  double sigma_, dt_, alpha_;
  MeasurementNoise<double> rng_;
  Vector2 previous_{Vector2::Zero()};
  Vector2 filtered_{Vector2::Zero()};
};

/// One period as the bench saw it (true state at the start of the period).
struct BenchSample {
  double phase{0};
  std::int64_t cycle{0};
  double time_s{0};
  Eigen::Vector2d q, dq;  ///< true state
  Eigen::Vector2d q_meas, dq_meas;
  Eigen::Vector2d torque_nm;
  ControlStatus status{ControlStatus::kOk};
};

/// The default scenario's leg (70 kg, 1.75 m) under the default periodic step
/// disturbance (+5 / −2.5 N·m over the first 60 % of each cycle), scaled.
class LegBench {
 public:
  using Vector2 = Eigen::Vector2d;
  using State = LegModel<double>::State;

  explicit LegBench(double omega_rad_s, double dt_s = 1e-3)
      : leg_(LegParameters<double>::default_scenario()), clock_(omega_rad_s, 1.0, 2.0), dt_(dt_s) {}

  void set_state(const Vector2& q, const Vector2& dq) { x_ << q, dq; }
  template <typename Trajectory>
  void start_on(const Trajectory& t) {
    const auto p = t.at_phase(0.0, clock_.speed_factor());
    x_ << p.position, p.velocity;
  }
  GaitPhaseClock<double>& clock() noexcept { return clock_; }
  const State& state() const noexcept { return x_; }
  double dt() const noexcept { return dt_; }
  /// Multiplies the plant's disturbance (1 = default scenario).
  void set_disturbance_scale(double s) noexcept { scale_ = s; }
  void set_sensor(EncoderSensor* s) noexcept { sensor_ = s; }

  /// One period: measure, controller (Scalar S), RK4 with τ held, clock.
  template <typename S, typename Controller>
  BenchSample step(Controller& c) {
    using V = Eigen::Matrix<S, 2, 1>;
    BenchSample b;
    b.phase = clock_.phase();
    b.cycle = clock_.cycle();
    b.time_s = clock_.elapsed_s();
    b.q = x_.head<2>();
    b.dq = x_.tail<2>();
    if (sensor_)
      sensor_->measure(b.q, b.dq, b.q_meas, b.dq_meas);
    else {
      b.q_meas = b.q;
      b.dq_meas = b.dq;
    }
    ControlInput<S, 2> in;
    in.phase = S(b.phase);
    in.speed_factor = S(clock_.speed_factor());
    in.time_s = S(b.time_s);
    in.dt_s = S(dt_);
    in.position_rad = b.q_meas.cast<S>();
    in.velocity_rad_s = b.dq_meas.cast<S>();
    const auto out = c.update(in);
    b.status = out.status;
    b.torque_nm = V(out.torque_nm).template cast<double>();
    const double phase = b.phase, rate = clock_.phase_rate_hz();
    const Vector2 tau = b.torque_nm;
    const auto f = [&](double s, const State& xs) noexcept {
      return leg_.state_derivative(xs, tau - scale_ * dist_(phase + rate * s));
    };
    x_ = rk4_step(f, x_, 0.0, dt_);
    EXPECT_EQ(clock_.advance(dt_), ClockStatus::kOk);
    return b;
  }

 private:
  LegModel<double> leg_;
  PeriodicStepDisturbance<double> dist_{};
  GaitPhaseClock<double> clock_;
  double dt_;
  State x_{State::Zero()};
  double scale_{1};
  EncoderSensor* sensor_{nullptr};
};

}  // namespace rlc::test
