// Status of the learning laws' real-time calls, and small helpers shared by them.
#pragma once

#include "rlc/core/validation.hpp"

#include <cmath>
#include <cstdint>
#include <string_view>

namespace rlc {

enum class LearnerStatus : std::uint8_t {
  kOk = 0,
  kFrozen,        ///< learning frozen: nothing changed
  kInvalidInput,  ///< NaN/Inf (or negative rate / h) in the inputs: nothing changed
  kInvalidStep,   ///< dt not finite or ≤ 0, or more than one gait cycle per step: nothing changed
  kSizeMismatch,  ///< import/export with the wrong Dof or N: nothing changed
  kOutOfBounds,   ///< import value non-finite or outside the bound: nothing changed
};

[[nodiscard]] constexpr std::string_view to_string(LearnerStatus s) noexcept {
  switch (s) {
    case LearnerStatus::kOk:
      return "ok";
    case LearnerStatus::kFrozen:
      return "frozen";
    case LearnerStatus::kInvalidInput:
      return "invalid_input";
    case LearnerStatus::kInvalidStep:
      return "invalid_step";
    case LearnerStatus::kSizeMismatch:
      return "size_mismatch";
    case LearnerStatus::kOutOfBounds:
      return "out_of_bounds";
  }
  return "unknown";
}

namespace detail {

/// A bound: > 0, +Inf allowed (means "no bound"), NaN and −Inf rejected.
template <typename T>
void require_bound(std::string_view field, T value) {
  if (std::isnan(static_cast<double>(value)) || !(value > T(0)))
    throw_config_error(field, value, "must be > 0 (+inf: no bound)");
}

/// A non-negative bound: ≥ 0, +Inf allowed.
template <typename T>
void require_non_negative_bound(std::string_view field, T value) {
  if (std::isnan(static_cast<double>(value)) || !(value >= T(0)))
    throw_config_error(field, value, "must be >= 0 (+inf: no bound)");
}

template <typename Scalar>
constexpr Scalar clamp(Scalar x, Scalar lo, Scalar hi) noexcept {
  return x < lo ? lo : (x > hi ? hi : x);
}

}  // namespace detail
}  // namespace rlc
