// Tension limits, the result of a tension solve and the solver interface.
#pragma once

#include "rlc/core/validation.hpp"

#include <Eigen/Core>

#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

namespace rlc {

enum class TensionStatus : std::uint8_t {
  kOk = 0,          ///< A′T = τ exactly (to round-off), every tension strictly inside its bounds
  kAtBound,         ///< A′T = τ exactly, some tensions sit at T_min or T_max (pinned ropes too)
  kInfeasible,      ///< no bounded T gives τ: fallback within bounds minimising ‖A′T − τ‖
  kDegenerate,      ///< rank(A′) < 2: bounded minimum-residual T (min ‖T − T_ref‖ among
                    ///< those); TensionResult::exact() says whether τ was reached
  kInvalidInput,    ///< NaN/Inf in A′ or τ: every tension at T_min (safe output)
  kIterationLimit,  ///< defensive only: the solver's iteration bound (docs/design.md §4.1)
                    ///< was exceeded (round-off); best bounded iterate
  kRefused          ///< a closed-form method gave up (τ may still be feasible): in-bound
                    ///< tensions, residual reported
};

[[nodiscard]] constexpr std::string_view to_string(TensionStatus s) noexcept {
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
    case TensionStatus::kRefused:
      return "refused";
  }
  return "unknown";
}

/// True when the status alone guarantees that the tensions produce the
/// requested torque (kOk, kAtBound). A kDegenerate result may also be exact:
/// ask TensionResult::exact().
[[nodiscard]] constexpr bool exact(TensionStatus s) noexcept {
  return s == TensionStatus::kOk || s == TensionStatus::kAtBound;
}

/// Per-rope tension bounds and reference tension (N). Drive unit of the paper:
/// at most 400 N; a small preload T_min keeps every rope taut. A rope with
/// T_min = T_max is pinned at that tension.
template <typename Scalar, int Ropes = 6>
struct TensionLimits {
  using Vector = Eigen::Matrix<Scalar, Ropes, 1>;
  Vector min_n{Vector::Constant(Scalar(10))};
  Vector max_n{Vector::Constant(Scalar(400))};
  /// T_ref: the tension each rope keeps when the torque does not ask otherwise
  /// (the bounded solvers minimise ‖T − T_ref‖). Unset: the midpoint
  /// (T_min + T_max)/2, what the paper's method implies. Must lie in [T_min, T_max].
  std::optional<Vector> reference_n{};

  /// Same bounds for every rope (reference: the midpoint).
  static TensionLimits common(Scalar min_n = Scalar(10), Scalar max_n = Scalar(400)) {
    TensionLimits l;
    l.min_n.setConstant(min_n);
    l.max_n.setConstant(max_n);
    l.validate();
    return l;
  }

  /// Throws ConfigError unless 0 ≤ min_n[i] ≤ max_n[i] < ∞ for every rope and
  /// a set reference lies in [min_n[i], max_n[i]].
  void validate() const {
    for (int i = 0; i < Ropes; ++i) {
      const std::string idx = detail::indexed("", i);
      require_non_negative("tension_limits.min_n" + idx, min_n[i]);
      require_finite("tension_limits.max_n" + idx, max_n[i]);
      if (!(max_n[i] >= min_n[i]))
        detail::throw_config_error(
            "tension_limits.max_n" + idx, max_n[i],
            "must be greater than tension_limits.min_n" + idx + " (or equal to it: a pinned rope)");
      if (reference_n) {
        const Scalar t = (*reference_n)[i];
        require_finite("tension_limits.reference_n" + idx, t);
        if (!(t >= min_n[i] && t <= max_n[i]))
          detail::throw_config_error(
              "tension_limits.reference_n" + idx, t,
              "must lie in [tension_limits.min_n" + idx + ", tension_limits.max_n" + idx + "]");
      }
    }
  }

  /// T_m = (T_min + T_max)/2.
  Vector mid_n() const { return (min_n + max_n) / Scalar(2); }
  /// T_ref: reference_n if set, else the midpoint.
  Vector reference() const { return reference_n ? *reference_n : mid_n(); }
};

/// Result of one tension solve.
template <typename Scalar, int Ropes = 6>
struct TensionResult {
  Eigen::Matrix<Scalar, Ropes, 1> tensions_n{Eigen::Matrix<Scalar, Ropes, 1>::Zero()};
  TensionStatus status{TensionStatus::kInvalidInput};
  Eigen::Matrix<Scalar, 2, 1> achieved_torque_nm{Eigen::Matrix<Scalar, 2, 1>::Zero()};  ///< A′T
  /// ‖A′T − τ‖ (N·m); +∞ for kInvalidInput (nothing was achieved reliably).
  Scalar residual_nm{0};
  /// Active-set iterations (bounded solver), ropes fixed at a bound
  /// (closed-form solver), 0 for the pseudo-inverse.
  int iterations{0};
  /// A′T = τ to round-off. Always true for kOk/kAtBound; for kDegenerate true
  /// when τ lies on the (segment-shaped) achievable set.
  bool torque_exact{false};

  /// True when the tensions produce the requested torque.
  [[nodiscard]] bool exact() const noexcept {
    return rlc::exact(status) || (status == TensionStatus::kDegenerate && torque_exact);
  }
};

namespace detail {
/// What every solver answers to NaN/Inf in A′ or τ: every rope at T_min.
template <typename Scalar, int Ropes>
[[nodiscard]] TensionResult<Scalar, Ropes> invalid_input_result(
    const TensionLimits<Scalar, Ropes>& limits) noexcept {
  TensionResult<Scalar, Ropes> res;
  res.tensions_n = limits.min_n;
  res.status = TensionStatus::kInvalidInput;
  res.residual_nm = std::numeric_limits<Scalar>::infinity();
  return res;
}

/// Round-off tolerances of one solve, from the size of the problem's terms.
template <typename Scalar>
struct SolveTolerance {
  Scalar torque_nm;  ///< on ‖A′T − τ‖
  Scalar tension_n;  ///< on a tension against its bound
};

template <typename Scalar, int Ropes>
[[nodiscard]] SolveTolerance<Scalar> solve_tolerance(
    const Eigen::Matrix<Scalar, 2, Ropes>& a, const Eigen::Matrix<Scalar, 2, 1>& tau_nm,
    const Eigen::Matrix<Scalar, Ropes, 1>& max_n) noexcept {
  const Scalar eps = Eigen::NumTraits<Scalar>::epsilon();
  Scalar scale = tau_nm.cwiseAbs().sum();
  for (int i = 0; i < Ropes; ++i) scale += a.col(i).cwiseAbs().sum() * max_n[i];
  return {Scalar(8 * Ropes) * eps * scale, Scalar(8 * Ropes) * eps * max_n.maxCoeff()};
}
}  // namespace detail

/// σ_min/σ_max of A′ below which it counts as rank-deficient: ∛eps
/// (6e-6 in double, 5e-3 in float).
template <typename Scalar>
Scalar default_rank_tolerance() noexcept {
  return std::cbrt(Eigen::NumTraits<Scalar>::epsilon());
}

/// The seam between a joint-space controller and the ropes: a tension solver.
/// `solve(A′, τ)` is noexcept, allocation-free and returns a TensionResult
/// (status, tensions within the solver's bounds, achieved torque, residual).
/// Satisfied by PseudoInverseTensionSolver (eq. 22), BoundedTensionSolver (QP)
/// and ClosedFormTensionSolver (Pott's improved closed form); ControlLoop takes any.
template <typename Solver, typename Scalar, int Ropes>
concept TensionSolver = requires(const Solver& s, const Eigen::Matrix<Scalar, 2, Ropes>& a,
                                 const Eigen::Matrix<Scalar, 2, 1>& tau) {
  { s.solve(a, tau) }
  noexcept->std::same_as<TensionResult<Scalar, Ropes>>;
};

}  // namespace rlc
