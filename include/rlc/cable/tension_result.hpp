// Tension limits, the result of a tension solve and the solver interface.
#pragma once

#include "rlc/core/validation.hpp"

#include <Eigen/Core>

#include <cmath>
#include <concepts>
#include <string>

namespace rlc {

enum class TensionStatus {
  kOk,             ///< A′T = τ exactly (to round-off), every tension strictly inside its bounds
  kAtBound,        ///< A′T = τ exactly, some tensions sit at T_min or T_max
  kInfeasible,     ///< no bounded T gives τ: fallback within bounds minimising ‖A′T − τ‖
  kDegenerate,     ///< rank(A′) < 2: bounded minimum-residual T (min ‖T − T_m‖ among those)
  kInvalidInput,   ///< NaN/Inf in A′ or τ: every tension at T_min (safe output)
  kIterationLimit  ///< active-set iteration cap hit (not seen in tests): best bounded iterate
};

constexpr const char* to_string(TensionStatus s) noexcept {
  switch (s) {
    case TensionStatus::kOk:
      return "ok";
    case TensionStatus::kAtBound:
      return "at_bound";
    case TensionStatus::kInfeasible:
      return "infeasible";
    case TensionStatus::kDegenerate:
      return "degenerate";
    case TensionStatus::kInvalidInput:
      return "invalid_input";
    case TensionStatus::kIterationLimit:
      return "iteration_limit";
  }
  return "unknown";
}

/// True when the returned tensions produce the requested torque (kOk, kAtBound).
constexpr bool exact(TensionStatus s) noexcept {
  return s == TensionStatus::kOk || s == TensionStatus::kAtBound;
}

/// Per-rope tension bounds (N). Drive unit of the paper: at most 400 N; a small
/// preload T_min keeps every rope taut.
template <typename Scalar, int Ropes = 6>
struct TensionLimits {
  using Vector = Eigen::Matrix<Scalar, Ropes, 1>;
  Vector min_n{Vector::Constant(Scalar(10))};
  Vector max_n{Vector::Constant(Scalar(400))};

  /// Same bounds for every rope.
  static TensionLimits common(Scalar min_n = Scalar(10), Scalar max_n = Scalar(400)) {
    TensionLimits l;
    l.min_n.setConstant(min_n);
    l.max_n.setConstant(max_n);
    l.validate();
    return l;
  }

  /// Throws ConfigError unless 0 ≤ min_n[i] < max_n[i] < ∞ for every rope.
  void validate() const {
    for (int i = 0; i < Ropes; ++i) {
      const std::string idx = detail::indexed("", i);
      require_non_negative("tension_limits.min_n" + idx, min_n[i]);
      require_finite("tension_limits.max_n" + idx, max_n[i]);
      if (!(max_n[i] > min_n[i]))
        detail::throw_config_error("tension_limits.max_n" + idx, max_n[i],
                                   "must be greater than tension_limits.min_n" + idx);
    }
  }

  /// T_m = (T_min + T_max)/2, the centre the bounded solver stays close to.
  Vector mid_n() const { return (min_n + max_n) / Scalar(2); }
};

/// Result of one tension solve.
template <typename Scalar, int Ropes = 6>
struct TensionResult {
  Eigen::Matrix<Scalar, Ropes, 1> tensions_n{Eigen::Matrix<Scalar, Ropes, 1>::Zero()};
  TensionStatus status{TensionStatus::kInvalidInput};
  Eigen::Matrix<Scalar, 2, 1> achieved_torque_nm{Eigen::Matrix<Scalar, 2, 1>::Zero()};  ///< A′T
  /// ‖A′T − τ‖ (N·m); +∞ for kInvalidInput (nothing was achieved reliably).
  Scalar residual_nm{0};
  int iterations{0};  ///< active-set iterations (0 for closed-form solves)

  bool exact() const noexcept { return rlc::exact(status); }
};

/// σ_min/σ_max of A′ below which it counts as rank-deficient: ∛eps
/// (6e-6 in double, 5e-3 in float).
template <typename Scalar>
Scalar default_rank_tolerance() noexcept {
  return std::cbrt(Eigen::NumTraits<Scalar>::epsilon());
}

/// The common interface of the tension solvers (eq. 22 and the bounded ones):
/// `solve(A′, τ)` is noexcept, allocation-free and returns a TensionResult.
template <typename Solver, typename Scalar, int Ropes>
concept TensionSolver = requires(const Solver& s, const Eigen::Matrix<Scalar, 2, Ropes>& a,
                                 const Eigen::Matrix<Scalar, 2, 1>& tau) {
  { s.solve(a, tau) }
  noexcept->std::same_as<TensionResult<Scalar, Ropes>>;
};

}  // namespace rlc
