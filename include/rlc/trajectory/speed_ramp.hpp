// Rate-limited gait speed changes through the phase clock.
//
// GaitPhaseClock::set_speed changes only dφ/dt, never φ: what the learner
// stored per phase stays aligned with the gait. That keeps the periodic
// disturbance D(φ) (foot contact, a function of the gait phase) compensated
// across a speed change. What it cannot carry over is the part of the learned
// k̂ that compensated speed-dependent dynamics — inertia and Coriolis terms
// ∝ speed², viscous friction ∝ speed (F of eq. 9 is learned together with D
// by eq. 18). An abrupt change therefore costs a cycle or two of larger error;
// a rate-limited one lets the learner follow (the bound is tested in
// tests/safety/test_closed_loop.cpp, figures in BENCHMARKS.md). A slow change
// is also what a patient on a treadmill needs.
//
// advance() once a period before the controller; noexcept, no allocation.
#pragma once

#include "rlc/core/validation.hpp"
#include "rlc/trajectory/phase_clock.hpp"

#include <cmath>

namespace rlc {

template <typename Scalar>
class GaitSpeedRamp {
 public:
  /// Default largest |d(speed)/dt|: 0.2 per 30 s.
  static constexpr Scalar kDefaultRatePerS = Scalar(0.2) / Scalar(30);

  /// `max_rate_per_s` > 0: largest change of the speed factor per second.
  /// Throws ConfigError naming the field.
  explicit GaitSpeedRamp(Scalar max_rate_per_s = kDefaultRatePerS,
                         Scalar initial_target = Scalar(1))
      : rate_(max_rate_per_s), target_(initial_target) {
    require_positive("speed_ramp.max_rate_per_s", max_rate_per_s);
    require_non_negative("speed_ramp.initial_target", initial_target);
  }

  /// New target speed factor (reached at the rate limit). kInvalidSpeed
  /// (target unchanged) for a non-finite or negative value.
  [[nodiscard]] ClockStatus set_target(Scalar speed_factor) noexcept {
    if (!(std::isfinite(speed_factor) && speed_factor >= Scalar(0)))
      return ClockStatus::kInvalidSpeed;
    target_ = speed_factor;
    return ClockStatus::kOk;
  }
  Scalar target() const noexcept { return target_; }
  Scalar max_rate_per_s() const noexcept { return rate_; }

  /// Moves the clock's speed towards the target by at most rate·dt.
  /// The clock refuses speeds above its own maximum (kInvalidSpeed).
  [[nodiscard]] ClockStatus advance(GaitPhaseClock<Scalar>& clock, Scalar dt_s) const noexcept {
    if (!(std::isfinite(dt_s) && dt_s > Scalar(0))) return ClockStatus::kInvalidStep;
    const Scalar now = clock.speed_factor();
    const Scalar step = rate_ * dt_s;
    const Scalar next = target_ > now ? (target_ - now <= step ? target_ : now + step)
                                      : (now - target_ <= step ? target_ : now - step);
    return next == now ? ClockStatus::kOk : clock.set_speed(next);
  }

  bool settled(const GaitPhaseClock<Scalar>& clock) const noexcept {
    return clock.speed_factor() == target_;
  }

 private:
  Scalar rate_;
  Scalar target_;
};

}  // namespace rlc
