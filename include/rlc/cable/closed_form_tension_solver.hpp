// Pott's improved closed-form tension distribution (Computational Kinematics 2014) about T_ref:
// fix the worst-violating rope at its bound and re-solve, never releasing one, so it may refuse
// where BoundedTensionSolver succeeds (docs/design.md §4.3).
#pragma once

#include "rlc/cable/detail/row_lq.hpp"
#include "rlc/cable/tension_result.hpp"

#include <Eigen/Core>

#include <cmath>
#include <limits>

namespace rlc {

template <typename Scalar, int Ropes = 6>
class ClosedFormTensionSolver {
 public:
  using Matrix = Eigen::Matrix<Scalar, 2, Ropes>;
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using VectorR = Eigen::Matrix<Scalar, Ropes, 1>;
  using Limits = TensionLimits<Scalar, Ropes>;
  using Result = TensionResult<Scalar, Ropes>;

  /// Default: every rope in [10 N, 400 N], T_ref the midpoint (Pott's choice).
  ClosedFormTensionSolver() : ClosedFormTensionSolver(Limits::common()) {}

  /// `rank_tolerance`: l22/l11 of the free columns' LQ factor below which
  /// they count as rank 1 (default 64·R·eps, as BoundedTensionSolver).
  explicit ClosedFormTensionSolver(const Limits& limits,
                                   Scalar rank_tolerance = Scalar(64 * Ropes) *
                                                           Eigen::NumTraits<Scalar>::epsilon())
      : limits_(limits), rank_tolerance_(rank_tolerance) {
    limits_.validate();
    require_in_range("closed_form_tension_solver.rank_tolerance", rank_tolerance, Scalar(0),
                     Scalar(1));
    ref_ = limits_.reference();
  }

  const Limits& limits() const noexcept { return limits_; }

  /// kOk / kAtBound: A′T = τ to round-off. kRefused: the method gave up (τ
  /// may still be feasible), tensions of the last step clamped into bounds.
  /// kDegenerate: rank(A′) < 2 from the start, T = T_ref. kInvalidInput:
  /// NaN/Inf → every tension at T_min. Tensions always within bounds.
  [[nodiscard]] Result solve(const Matrix& a, const Vector2& tau_nm) const noexcept {
    if (!a.allFinite() || !tau_nm.allFinite()) return detail::invalid_input_result(limits_);
    Result res;
    const auto tolerance = detail::solve_tolerance(a, tau_nm, limits_.max_n);
    const Scalar tol = tolerance.torque_nm;
    const Scalar tol_n = tolerance.tension_n;

    bool is_free[Ropes];
    int free_count = 0;
    VectorR t = ref_;
    for (int i = 0; i < Ropes; ++i) {
      is_free[i] = limits_.max_n[i] > limits_.min_n[i];  // pinned ropes stay at T_ref
      free_count += is_free[i];
    }
    Vector2 rhs = tau_nm - a * ref_;  // τ − A′T for the fixed ropes, about T_ref for the free
    int fixed = 0;
    bool first = true;
    while (true) {
      const detail::RowLq<Scalar, Ropes> lq(a, is_free, rank_tolerance_);
      if (free_count < 2 || !lq.full_rank()) {
        const TensionStatus s = first ? TensionStatus::kDegenerate : TensionStatus::kRefused;
        finish(a, tau_nm, t, s, fixed, res);
        res.torque_exact = s == TensionStatus::kDegenerate && res.residual_nm <= tol;
        return res;
      }
      first = false;
      const Vector2 y = lq.whiten(rhs[0], rhs[1]);
      int worst = -1;
      Scalar worst_excess = tol_n;
      Scalar worst_bound = 0;
      for (int i = 0; i < Ropes; ++i) {
        if (!is_free[i]) continue;
        t[i] = ref_[i] + lq.whiten(a(0, i), a(1, i)).dot(y);
        if (t[i] - limits_.max_n[i] > worst_excess) {
          worst_excess = t[i] - limits_.max_n[i];
          worst = i;
          worst_bound = limits_.max_n[i];
        } else if (limits_.min_n[i] - t[i] > worst_excess) {
          worst_excess = limits_.min_n[i] - t[i];
          worst = i;
          worst_bound = limits_.min_n[i];
        }
      }
      if (worst < 0) break;
      // Fix the worst rope at its bound; the others absorb its torque.
      t[worst] = worst_bound;
      is_free[worst] = false;
      --free_count;
      ++fixed;
      rhs -= a.col(worst) * (worst_bound - ref_[worst]);
    }
    finish(a, tau_nm, t, TensionStatus::kOk, fixed, res);
    bool at_bound = false;
    for (int i = 0; i < Ropes; ++i)
      at_bound = at_bound ||
                 !(res.tensions_n[i] > limits_.min_n[i] && res.tensions_n[i] < limits_.max_n[i]);
    if (at_bound) res.status = TensionStatus::kAtBound;
    res.torque_exact = true;
    if (!(res.residual_nm <= tol)) {  // defensive: round-off on a nearly singular step
      res.status = TensionStatus::kRefused;
      res.torque_exact = false;
    }
    return res;
  }

 private:
  void finish(const Matrix& a, const Vector2& tau_nm, const VectorR& t, TensionStatus status,
              int fixed, Result& res) const noexcept {
    res.tensions_n = t.cwiseMax(limits_.min_n).cwiseMin(limits_.max_n);
    res.status = status;
    res.achieved_torque_nm = a * res.tensions_n;
    res.residual_nm = (res.achieved_torque_nm - tau_nm).norm();
    res.iterations = fixed;
    res.torque_exact = false;
  }

  Limits limits_;
  Scalar rank_tolerance_;
  VectorR ref_;
};

static_assert(TensionSolver<ClosedFormTensionSolver<double>, double, 6>);
static_assert(TensionSolver<ClosedFormTensionSolver<float>, float, 6>);

}  // namespace rlc
