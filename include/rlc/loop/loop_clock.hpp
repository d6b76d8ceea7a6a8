// The gait clock of a loop with its speed ramp: a speed change reaches the
// clock at most max_speed_change_per_s per second, applied at the start of a
// period; time passes at the end of it. ControlLoop and BilateralControlLoop
// (both legs walk on one clock) share it.
#pragma once

#include "rlc/loop/loop_report.hpp"
#include "rlc/trajectory/phase_clock.hpp"
#include "rlc/trajectory/speed_ramp.hpp"

#include <cmath>

namespace rlc {

template <typename Scalar>
class LoopClock {
 public:
  /// Throws ConfigError (phase clock, speed ramp) naming the field.
  LoopClock(Scalar omega_rad_s, Scalar speed_factor, Scalar max_speed_factor,
            Scalar max_speed_change_per_s, Scalar start_phase)
      : clock_(omega_rad_s, speed_factor, max_speed_factor),
        ramp_(max_speed_change_per_s, speed_factor),
        max_speed_factor_(max_speed_factor) {
    clock_.reset(start_phase);
  }

  /// Start of a period: this period's speed from the ramp (kOk when settled).
  [[nodiscard]] ClockStatus begin_period(Scalar dt_s) noexcept {
    if (!ramping_) return ClockStatus::kOk;
    const ClockStatus s = ramp_.advance(clock_, dt_s);
    ramping_ = !ramp_.settled(clock_);
    return s;
  }

  /// End of a period: time passes by dt_s (whatever happened in the period).
  [[nodiscard]] ClockStatus end_period(Scalar dt_s) noexcept { return clock_.advance(dt_s); }

  /// New gait speed factor, reached at max_speed_change_per_s from the next
  /// period on. kInvalidSpeed (nothing changes) unless finite and in
  /// [0, max_speed_factor].
  [[nodiscard]] ClockStatus set_target_speed(Scalar speed_factor) noexcept {
    if (!(std::isfinite(speed_factor) && speed_factor >= Scalar(0) &&
          speed_factor <= max_speed_factor_))
      return ClockStatus::kInvalidSpeed;
    const ClockStatus st = ramp_.set_target(speed_factor);
    ramping_ = !ramp_.settled(clock_);
    return st;
  }
  Scalar target_speed() const noexcept { return ramp_.target(); }

  GaitPhaseClock<Scalar>& clock() noexcept { return clock_; }
  const GaitPhaseClock<Scalar>& clock() const noexcept { return clock_; }

 private:
  GaitPhaseClock<Scalar> clock_;
  GaitSpeedRamp<Scalar> ramp_;
  Scalar max_speed_factor_;
  bool ramping_{false};
};

/// Records in r the clock's refusal at the end of the period (`advanced`) or
/// the ramp's at its start (already in r.clock_status): kClockFault unless an
/// earlier failure of the period is recorded.
template <typename Scalar>
void record_clock(LoopReport<Scalar>& r, ClockStatus advanced) noexcept {
  if (advanced != ClockStatus::kOk) r.clock_status = advanced;
  if (r.clock_status != ClockStatus::kOk && r.status == LoopStatus::kOk)
    r.status = LoopStatus::kClockFault;
}

}  // namespace rlc
