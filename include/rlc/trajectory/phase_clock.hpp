// Gait phase clock: time-periodic quantities (the gait θ_d(t) of eq. 3 and
// what the learning laws store per phase, eqs. 11–18) are indexed by the
// gait phase φ ∈ [0, 1), which advances at speed·ω/2π per second. Changing
// the speed changes only the rate, never φ itself, so what a learner stored
// per phase stays aligned with the gait.
//
// Exactness. φ and the elapsed time are NOT accumulated in Scalar: a float
// sum of 1 ms steps stalls after hours (36 000 s + 0.001 s rounds back to
// 36 000 s) and drifts long before. Instead, for any Scalar:
//  - time is an integer count of nanoseconds (int64: 292 years). Each dt_s is
//    rounded to whole nanoseconds, which every real control period is
//    (1 kHz = 1 000 000 ns); this also removes float's representation error
//    of the period (0.001f s = 1.0000000475 ms would put a float clock 1.7 ms
//    off wall time after 10 h);
//  - φ is a 64-bit fixed-point fraction of a cycle (resolution 2⁻⁶⁴ cycle)
//    plus an int64 cycle count. Each step adds dt·rate computed in double,
//    so the error per step is ~1e-20 cycle and 3.6e7 steps (10 h at 1 kHz)
//    stay below 1e-11 cycle. phase() rounds the fraction DOWN to Scalar's
//    precision (float: ≤ 2⁻²⁴ cycle), so the only error a float user sees is
//    that one rounding, and it does not grow.
#pragma once

#include "rlc/core/math.hpp"
#include "rlc/core/validation.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <string_view>

namespace rlc {

enum class ClockStatus : std::uint8_t {
  kOk = 0,
  kInvalidStep,   ///< dt not finite, below 0.5 ns, too large to count: clock unchanged
  kInvalidSpeed,  ///< speed factor not finite or outside [0, max]: speed unchanged
};

[[nodiscard]] constexpr std::string_view to_string(ClockStatus s) noexcept {
  switch (s) {
    case ClockStatus::kOk:
      return "ok";
    case ClockStatus::kInvalidStep:
      return "invalid_step";
    case ClockStatus::kInvalidSpeed:
      return "invalid_speed";
  }
  return "unknown";
}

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
    update_rate();
  }

  /// Phase in [0, 1), rounded down to Scalar's precision.
  Scalar phase() const noexcept {
    constexpr int digits =
        std::numeric_limits<Scalar>::digits < 64 ? std::numeric_limits<Scalar>::digits : 64;
    // The top `digits` bits are exact in Scalar and the result stays < 1.
    const std::uint64_t top = fraction_ >> (64 - digits);
    return std::ldexp(static_cast<Scalar>(top), -digits);
  }
  /// Completed gait cycles since start or reset.
  std::int64_t cycle() const noexcept { return cycle_; }

  /// Phase of a leg that runs `offset` cycles ahead (e.g. 0.5: the other leg
  /// half a cycle later in the gait), φ + offset wrapped into [0, 1). Added in
  /// the clock's fixed point, so a dyadic offset (0.5, 0.25) is exact:
  /// phase_at_offset(0.5) == φ + 0.5 or φ − 0.5 bit for bit. offset in [0, 1).
  Scalar phase_at_offset(Scalar offset) const noexcept {
    constexpr int digits =
        std::numeric_limits<Scalar>::digits < 64 ? std::numeric_limits<Scalar>::digits : 64;
    const std::uint64_t top = (fraction_ + offset_fraction(offset)) >> (64 - digits);
    return std::ldexp(static_cast<Scalar>(top), -digits);
  }
  /// Completed cycles of that leg: cycle(), plus one once φ + offset has wrapped.
  std::int64_t cycle_at_offset(Scalar offset) const noexcept {
    const std::uint64_t f = offset_fraction(offset);
    return cycle_ + (fraction_ + f < fraction_ ? 1 : 0);
  }
  /// Elapsed time since start or reset (s), one rounding from the exact count.
  Scalar elapsed_s() const noexcept {
    return static_cast<Scalar>(static_cast<double>(elapsed_ns_) / 1e9);
  }
  /// Elapsed time since start or reset (ns), exact.
  std::int64_t elapsed_ns() const noexcept { return elapsed_ns_; }
  Scalar speed_factor() const noexcept { return speed_; }
  Scalar omega_rad_s() const noexcept { return omega_rad_s_; }
  /// dφ/dt (1/s).
  Scalar phase_rate_hz() const noexcept {
    return speed_ * omega_rad_s_ / (Scalar(2) * kPi<Scalar>);
  }

  /// Advances by dt_s seconds (rounded to whole ns) at the current speed.
  [[nodiscard]] ClockStatus advance(Scalar dt_s) noexcept {
    if (!(std::isfinite(dt_s) && dt_s > Scalar(0))) return ClockStatus::kInvalidStep;
    const double dt_ns_real = std::round(static_cast<double>(dt_s) * 1e9);
    // Below the 1 ns resolution, or beyond what the int64 time can hold.
    if (!(dt_ns_real >= 1.0 && dt_ns_real < 9.0e18)) return ClockStatus::kInvalidStep;
    const auto dt_ns = static_cast<std::int64_t>(dt_ns_real);
    if (dt_ns > std::numeric_limits<std::int64_t>::max() - elapsed_ns_)
      return ClockStatus::kInvalidStep;
    const double inc = static_cast<double>(dt_ns) * rate_per_ns_;  // cycles in this step
    // Beyond 2^53 cycles in one step the count cannot be represented: refuse.
    if (!(inc < 9.0e15)) return ClockStatus::kInvalidStep;
    const double whole = std::floor(inc);
    // inc − whole < 1 exactly, so the fixed-point fraction is < 2^64.
    const auto frac = static_cast<std::uint64_t>(std::ldexp(inc - whole, 64));
    const std::uint64_t before = fraction_;
    fraction_ += frac;  // wraps modulo one cycle
    cycle_ += static_cast<std::int64_t>(whole) + (fraction_ < before ? 1 : 0);
    elapsed_ns_ += dt_ns;
    return ClockStatus::kOk;
  }

  /// New speed factor from now on; φ does not jump.
  [[nodiscard]] ClockStatus set_speed(Scalar speed_factor) noexcept {
    if (!(std::isfinite(speed_factor) && speed_factor >= Scalar(0) && speed_factor <= max_speed_))
      return ClockStatus::kInvalidSpeed;
    speed_ = speed_factor;
    update_rate();
    return ClockStatus::kOk;
  }

  /// Back to φ = phase (wrapped into [0, 1)), cycle 0, elapsed 0 (speed kept).
  void reset(Scalar phase = Scalar(0)) noexcept {
    const double p = static_cast<double>(wrap_phase(phase));
    fraction_ = static_cast<std::uint64_t>(std::ldexp(p, 64));
    cycle_ = 0;
    elapsed_ns_ = 0;
  }

 private:
  static std::uint64_t offset_fraction(Scalar offset) noexcept {
    return static_cast<std::uint64_t>(std::ldexp(static_cast<double>(wrap_phase(offset)), 64));
  }

  // The rate in double from the Scalar values as given (exact conversions),
  // so a float clock's phase is not limited by float's rounding of the rate.
  void update_rate() noexcept {
    rate_per_ns_ =
        static_cast<double>(speed_) * static_cast<double>(omega_rad_s_) / (2.0 * kPi<double>)*1e-9;
  }

  Scalar omega_rad_s_;
  Scalar speed_;
  Scalar max_speed_;
  double rate_per_ns_{0};      ///< dφ/dt in cycles per ns
  std::uint64_t fraction_{0};  ///< φ in units of 2^-64 cycle
  std::int64_t cycle_{0};
  std::int64_t elapsed_ns_{0};
};

}  // namespace rlc
