// Bounded tension distribution (docs/design.md §4; beyond the paper's eq. 22):
//
//   min ‖T − T_m‖²  s.t.  A′T = τ,  T_min ≤ T ≤ T_max,  T_m = (T_min + T_max)/2.
//
// With δ = T − T_m, h = (T_max − T_min)/2 and r = τ − A′T_m the KKT conditions
// read  δ = clamp(A′ᵀλ, −h, h),  A′δ = r  for a multiplier λ ∈ ℝ² of the
// equality. A rope is "free" when |a_iᵀλ| < h_i and "fixed" at a bound
// otherwise; a fixed rope's bound multiplier has the right sign exactly when
// its unconstrained tension T_m,i + a_iᵀλ lies beyond that bound.
//
// Active-set iteration (primal–dual active set = semismooth Newton on λ):
//   1. fix at their bounds the ropes whose unconstrained tension violates a
//      bound, release fixed ropes whose multiplier has the wrong sign;
//   2. re-solve the free ropes with the equality constraint, one 2×2 solve:
//      (Σ_free a_i a_iᵀ) Δλ = r − A′δ;
//   3. move λ along Δλ with an exact line search on the (concave, piecewise
//      quadratic) dual function: ropes are fixed/released in the order their
//      tension reaches a bound, so every step makes monotone progress and the
//      iteration cannot cycle (as one-at-a-time fix/release can). When the
//      active set is right the full step is taken and A′T = τ holds exactly.
// The dual is unbounded exactly when τ is outside the achievable torque
// polygon (torque_polygon.hpp); then the fallback returns in-bound tensions
// minimising ‖A′T − τ‖ (and ‖T − T_m‖ among those), status kInfeasible.
// Typical solves take 1–3 iterations; all of it is noexcept and allocation-free.
#pragma once

#include "rlc/cable/tension_result.hpp"
#include "rlc/cable/torque_polygon.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

namespace rlc {

template <typename Scalar, int Ropes = 6>
class BoundedTensionSolver {
 public:
  using Matrix = Eigen::Matrix<Scalar, 2, Ropes>;
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using VectorR = Eigen::Matrix<Scalar, Ropes, 1>;
  using Limits = TensionLimits<Scalar, Ropes>;
  using Result = TensionResult<Scalar, Ropes>;

  struct Options {
    int max_iterations{50};
    /// σ_min/σ_max of A′ below which the problem is treated as degenerate.
    Scalar rank_tolerance{default_rank_tolerance<Scalar>()};
  };

  /// Default: every rope in [10 N, 400 N] (preload, drive-unit limit).
  BoundedTensionSolver() : BoundedTensionSolver(Limits::common()) {}

  explicit BoundedTensionSolver(const Limits& limits, Options options = {})
      : limits_(limits), options_(options) {
    limits_.validate();
    if (options_.max_iterations < 1)
      detail::throw_config_error("bounded_tension_solver.max_iterations", options_.max_iterations,
                                 "must be >= 1");
    require_in_range("bounded_tension_solver.rank_tolerance", options_.rank_tolerance, Scalar(0),
                     Scalar(1));
    mid_ = limits_.mid_n();
    half_ = (limits_.max_n - limits_.min_n) / Scalar(2);
  }

  const Limits& limits() const noexcept { return limits_; }
  const Options& options() const noexcept { return options_; }

  /// Bounded tensions for joint torque τ (N·m) at structure matrix A′.
  /// kOk / kAtBound: A′T = τ to round-off, optimal. kInfeasible: fallback,
  /// within bounds, minimum ‖A′T − τ‖. kDegenerate: rank(A′) < 2, same
  /// fallback. kInvalidInput: NaN/Inf → every tension at T_min. The returned
  /// tensions always satisfy T_min ≤ T ≤ T_max.
  Result solve(const Matrix& a, const Vector2& tau_nm) const noexcept {
    Result res;
    if (!a.allFinite() || !tau_nm.allFinite()) {
      res.tensions_n = limits_.min_n;
      res.status = TensionStatus::kInvalidInput;
      res.residual_nm = std::numeric_limits<Scalar>::infinity();
      return res;
    }
    const Vector2 r = tau_nm - a * mid_;
    const detail::RowLq<Scalar, Ropes> lq(a, options_.rank_tolerance);
    VectorR delta;
    if (lq.rank < 2) {
      detail::zonotope_min_residual<Scalar, Ropes>(a, half_, r, delta);
      finish(a, tau_nm, delta, TensionStatus::kDegenerate, 1, res);
      return res;
    }

    const Scalar eps = Eigen::NumTraits<Scalar>::epsilon();
    Scalar scale = tau_nm.cwiseAbs().sum();
    for (int i = 0; i < Ropes; ++i) scale += a.col(i).cwiseAbs().sum() * limits_.max_n[i];
    const Scalar tol = Scalar(4 * Ropes) * eps * scale;

    Vector2 lambda = Vector2::Zero();
    VectorR b = VectorR::Zero();  // a_iᵀλ
    bool unbounded = false;
    int it = 0;
    Scalar gnorm = std::numeric_limits<Scalar>::infinity();
    for (; it < options_.max_iterations; ++it) {
      delta = b.cwiseMax(-half_).cwiseMin(half_);
      const Vector2 g = r - a * delta;  // −∇ of the dual objective
      gnorm = g.cwiseAbs().maxCoeff();
      if (gnorm <= tol) break;
      // Not done after two steps: the exact polygon test tells an infeasible
      // τ (the dual is unbounded, Newton would only wander) from a slow case.
      if (it == 2 && polygon_margin(a, r) < -tol) {
        unbounded = true;
        break;
      }
      // Newton matrix over the free ropes (step 2).
      Scalar h00 = 0, h01 = 0, h11 = 0;
      for (int i = 0; i < Ropes; ++i) {
        if (std::abs(b[i]) < half_[i]) {
          h00 += a(0, i) * a(0, i);
          h01 += a(0, i) * a(1, i);
          h11 += a(1, i) * a(1, i);
        }
      }
      const Scalar tr = h00 + h11;
      Scalar det = h00 * h11 - h01 * h01;
      // Only a numerically singular matrix is regularised: an ill-conditioned
      // but regular one still gives a good step (the next iterations refine it).
      if (!(det > Scalar(16) * eps * tr * tr)) {
        // Fewer than two independent free ropes: regularised step (still a
        // descent direction; the line search does the rest).
        Scalar mu = std::sqrt(eps) * tr;
        if (!(mu > Scalar(0))) mu = a.squaredNorm();
        h00 += mu;
        h11 += mu;
        det = h00 * h11 - h01 * h01;
      }
      const Vector2 d((h11 * g[0] - h01 * g[1]) / det, (h00 * g[1] - h01 * g[0]) / det);
      const VectorR c = a.transpose() * d;
      const Scalar alpha = line_search(b, c, d.dot(r));
      if (!(alpha >= Scalar(0))) {
        unbounded = true;
        break;
      }
      lambda += alpha * d;
      b = a.transpose() * lambda;
    }
    if (!unbounded && gnorm <= tol) {
      bool at_bound = false;
      for (int i = 0; i < Ropes; ++i) at_bound = at_bound || !(std::abs(b[i]) < half_[i]);
      finish(a, tau_nm, delta, at_bound ? TensionStatus::kAtBound : TensionStatus::kOk, it, res);
      return res;
    }
    // Fallback: τ outside (or on the edge of) the achievable polygon.
    VectorR fallback;
    const bool inside = detail::zonotope_min_residual<Scalar, Ropes>(a, half_, r, fallback);
    finish(a, tau_nm, fallback, TensionStatus::kInfeasible, it + 1, res);
    if (res.residual_nm <= tol) {
      res.status = TensionStatus::kAtBound;  // on the edge: the exact bounded optimum
    } else if (inside && !unbounded) {
      // Iteration cap strictly inside the polygon: keep the best bounded iterate.
      finish(a, tau_nm, delta, TensionStatus::kIterationLimit, it, res);
    }
    return res;
  }

 private:
  void finish(const Matrix& a, const Vector2& tau_nm, const VectorR& delta, TensionStatus status,
              int iterations, Result& res) const noexcept {
    res.tensions_n = (mid_ + delta).cwiseMax(limits_.min_n).cwiseMin(limits_.max_n);
    res.status = status;
    res.achieved_torque_nm = a * res.tensions_n;
    res.residual_nm = (res.achieved_torque_nm - tau_nm).norm();
    res.iterations = iterations;
  }

  /// torque_margin_nm for r = τ − A′T_m (mid/half precomputed).
  Scalar polygon_margin(const Matrix& a, const Vector2& r) const noexcept {
    Scalar margin = std::numeric_limits<Scalar>::infinity();
    for (int k = 0; k < Ropes; ++k) {
      const Scalar nk = a.col(k).norm();
      if (!(nk > Scalar(0))) continue;
      const Vector2 n(-a(1, k) / nk, a(0, k) / nk);
      Scalar support = 0;
      for (int j = 0; j < Ropes; ++j) support += half_[j] * std::abs(a.col(j).dot(n));
      margin = std::min(margin, support - std::abs(n.dot(r)));
    }
    return margin;
  }

  /// Exact line search: smallest α ≥ 0 with φ'(α) = 0,
  /// φ'(α) = Σ c_i clamp(b_i + α c_i, ±h_i) − dᵀr (continuous, non-decreasing,
  /// negative at 0). Returns −1 when φ' stays negative (dual unbounded).
  Scalar line_search(const VectorR& b, const VectorR& c, Scalar dr) const noexcept {
    struct Event {
      Scalar alpha;
      int rope;
      bool enters;  // becomes free (else: reaches a bound)
    };
    Event ev[2 * Ropes];
    int n = 0;
    Scalar value = -dr;  // φ'(0)
    Scalar slope = 0;
    int free_count = 0;
    for (int i = 0; i < Ropes; ++i) {
      const Scalar ci = c[i], bi = b[i], hi = half_[i];
      value += ci * std::clamp(bi, -hi, hi);
      if (ci > Scalar(0)) {
        if (bi < -hi)
          ev[n++] = {(-hi - bi) / ci, i, true};
        else if (bi < hi) {
          slope += ci * ci;
          ++free_count;
        }
        if (bi < hi) ev[n++] = {(hi - bi) / ci, i, false};
      } else if (ci < Scalar(0)) {
        if (bi > hi)
          ev[n++] = {(hi - bi) / ci, i, true};
        else if (bi > -hi) {
          slope += ci * ci;
          ++free_count;
        }
        if (bi > -hi) ev[n++] = {(-hi - bi) / ci, i, false};
      }
    }
    // Insertion sort by α (n ≤ 2·Ropes).
    for (int k = 1; k < n; ++k) {
      const Event key = ev[k];
      int m = k - 1;
      while (m >= 0 && ev[m].alpha > key.alpha) {
        ev[m + 1] = ev[m];
        --m;
      }
      ev[m + 1] = key;
    }
    Scalar at = 0;
    for (int k = 0; k < n; ++k) {
      if (slope > Scalar(0)) {
        const Scalar root = at - value / slope;
        if (root <= ev[k].alpha) return std::max(root, at);
      }
      value += slope * (ev[k].alpha - at);
      at = ev[k].alpha;
      const Scalar c2 = c[ev[k].rope] * c[ev[k].rope];
      if (ev[k].enters) {
        slope += c2;
        ++free_count;
      } else {
        slope = (--free_count == 0) ? Scalar(0) : slope - c2;
      }
      if (value >= Scalar(0)) return at;
    }
    if (slope > Scalar(0)) return at - value / slope;
    return value >= Scalar(0) ? at : Scalar(-1);
  }

  Limits limits_;
  Options options_;
  VectorR mid_, half_;
};

}  // namespace rlc
