// Gait phase clock (docs/design.md §2): time-periodic quantities are indexed by the
// gait phase φ ∈ [0, 1), which advances at speed·ω/2π per second. Changing the
// speed changes only the rate, never φ itself, so what a learner stored per
// phase stays aligned with the gait.
#pragma once

#include "rlc/core/math.hpp"
#include "rlc/core/validation.hpp"

#include <cmath>
#include <cstdint>

namespace rlc {

enum class ClockStatus {
  kOk = 0,
  kInvalidStep,   ///< dt not finite or ≤ 0: clock unchanged
  kInvalidSpeed,  ///< speed factor not finite or outside [0, max]: speed unchanged
};

template <typename Scalar>
class GaitPhaseClock {
 public:
  /// `omega_rad_s`: nominal gait frequency (paper: 2.094 rad/s).
  /// `max_speed_factor`: largest speed factor set_speed() accepts.
  explicit GaitPhaseClock(Scalar omega_rad_s, Scalar speed_factor = Scalar(1),
                          Scalar max_speed_factor = Scalar(2))
      : omega_rad_s_(omega_rad_s), speed_(speed_factor), max_speed_(max_speed_factor) {
    require_positive("phase_clock.omega_rad_s", omega_rad_s);
    require_positive("phase_clock.max_speed_factor", max_speed_factor);
    require_in_range("phase_clock.speed_factor", speed_factor, Scalar(0), max_speed_factor);
  }

  /// Phase in [0, 1).
  Scalar phase() const noexcept { return phase_; }
  /// Completed gait cycles since start or reset.
  std::int64_t cycle() const noexcept { return cycle_; }
  /// Elapsed wall time since start or reset (s).
  Scalar elapsed_s() const noexcept { return elapsed_s_; }
  Scalar speed_factor() const noexcept { return speed_; }
  Scalar omega_rad_s() const noexcept { return omega_rad_s_; }
  /// dφ/dt (1/s).
  Scalar phase_rate_hz() const noexcept {
    return speed_ * omega_rad_s_ / (Scalar(2) * kPi<Scalar>);
  }

  /// Advances by dt_s seconds at the current speed.
  ClockStatus advance(Scalar dt_s) noexcept {
    if (!(std::isfinite(dt_s) && dt_s > Scalar(0))) return ClockStatus::kInvalidStep;
    const Scalar next = phase_ + dt_s * phase_rate_hz();
    // Beyond 2^53 cycles in one step the count cannot be represented: refuse.
    if (!(next < Scalar(9.0e15))) return ClockStatus::kInvalidStep;
    const Scalar whole = std::floor(next);  // completed cycles in this step (0 or 1 normally)
    cycle_ += static_cast<std::int64_t>(whole);
    phase_ = wrap_phase(next - whole);
    elapsed_s_ += dt_s;
    return ClockStatus::kOk;
  }

  /// New speed factor from now on; φ does not jump.
  ClockStatus set_speed(Scalar speed_factor) noexcept {
    if (!(std::isfinite(speed_factor) && speed_factor >= Scalar(0) && speed_factor <= max_speed_))
      return ClockStatus::kInvalidSpeed;
    speed_ = speed_factor;
    return ClockStatus::kOk;
  }

  /// Back to φ = 0, cycle 0, elapsed 0 (speed kept).
  void reset(Scalar phase = Scalar(0)) noexcept {
    phase_ = wrap_phase(phase);
    cycle_ = 0;
    elapsed_s_ = Scalar(0);
  }

 private:
  Scalar omega_rad_s_;
  Scalar speed_;
  Scalar max_speed_;
  Scalar phase_{0};
  Scalar elapsed_s_{0};
  std::int64_t cycle_{0};
};

}  // namespace rlc
