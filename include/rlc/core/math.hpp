// Small numeric helpers shared by the components. All noexcept, no allocation.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>

namespace rlc {

/// Scalar-typed pi.
template <typename Scalar>
inline constexpr Scalar kPi = Scalar(3.141592653589793238462643383279502884L);

/// deg → rad. The paper's coefficients are in degrees; nothing else is.
template <typename Scalar>
constexpr Scalar deg_to_rad(Scalar deg) noexcept {
  return deg * (kPi<Scalar> / Scalar(180));
}

/// rad → deg, for printing only.
template <typename Scalar>
constexpr Scalar rad_to_deg(Scalar rad) noexcept {
  return rad * (Scalar(180) / kPi<Scalar>);
}

/// True when every coefficient of `m` is finite (no NaN, no Inf).
template <typename Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) noexcept {
  return m.allFinite();
}

/// Wraps a phase onto [0, 1). Returns 0 for a non-finite input.
template <typename Scalar>
Scalar wrap_phase(Scalar phase) noexcept {
  // Fast path: a phase from GaitPhaseClock is already wrapped (and std::floor
  // is a libm call on baseline x86-64).
  if (phase >= Scalar(0) && phase < Scalar(1)) return phase;
  if (!std::isfinite(phase)) return Scalar(0);
  Scalar wrapped = phase - std::floor(phase);
  // phase - floor(phase) can round up to exactly 1 for tiny negative inputs.
  return wrapped < Scalar(1) ? wrapped : Scalar(0);
}

/// sat(x) = clamp(x, -1, 1), the boundary-layer replacement of sgn.
template <typename Scalar>
constexpr Scalar saturate_unit(Scalar x) noexcept {
  return x > Scalar(1) ? Scalar(1) : (x < Scalar(-1) ? Scalar(-1) : x);
}

/// sgn(x) with sgn(0) = 0.
template <typename Scalar>
constexpr Scalar sign(Scalar x) noexcept {
  return Scalar((Scalar(0) < x) - (x < Scalar(0)));
}

/// a − b of two PLC cycle counters, wrapping as the DINT counters do (a
/// counter just past 2147483647 is still after one just before it).
constexpr std::int32_t cycles_after(std::int32_t a, std::int32_t b) noexcept {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(a) - static_cast<std::uint32_t>(b));
}
/// Counter `a` moved by `n` cycles, wrapping.
constexpr std::int32_t cycles_plus(std::int32_t a, std::int32_t n) noexcept {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(a) + static_cast<std::uint32_t>(n));
}

/// The whole periods of `period_s` within a time window of `window_s` (a
/// window set in seconds, counted in periods): 0 for a window shorter than a
/// period; the 1e-9 keeps 0.02 / 0.01 at 2 despite rounding.
inline int whole_periods(double window_s, double period_s) noexcept {
  const double periods = std::floor(window_s / period_s + 1e-9);
  return periods >= 0 && periods < 1e9 ? static_cast<int>(periods) : 0;
}

}  // namespace rlc
