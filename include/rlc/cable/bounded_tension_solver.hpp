// Bounded tension distribution (beyond the paper's eq. 22): min ½‖T − T_ref‖² s.t. A′T = τ,
// T_min ≤ T ≤ T_max, by a dual active-set method, so a rope is never asked to push or to exceed its
// drive unit. Method, pre-check, iteration bound and fallbacks: docs/design.md §4.1.
#pragma once

#include "rlc/cable/detail/row_lq.hpp"
#include "rlc/cable/tension_result.hpp"
#include "rlc/cable/torque_polygon.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

namespace rlc {
namespace detail {

/// W(R) = Σ_{k=1}^{R−2} C(R,k)·2^k: working sets of the bounded active-set method.
constexpr int bounded_working_sets(int ropes) noexcept {
  long long total = 0, binom = 1;
  for (int k = 1; k <= ropes - 2; ++k) {
    binom = binom * (ropes - k + 1) / k;
    total += binom << k;
  }
  return static_cast<int>(total);
}

}  // namespace detail

template <typename Scalar, int Ropes = 6>
class BoundedTensionSolver {
 public:
  using Matrix = Eigen::Matrix<Scalar, 2, Ropes>;
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using VectorR = Eigen::Matrix<Scalar, Ropes, 1>;
  using Limits = TensionLimits<Scalar, Ropes>;
  using Result = TensionResult<Scalar, Ropes>;

  /// Iteration bound of the active-set method (docs/design.md §4.1): 2·W(R).
  static constexpr int kIterationBound = 2 * detail::bounded_working_sets(Ropes);

  struct Options {
    /// l22/l11 of the LQ factor of A′ (≈ σ_min/σ_max) at or below which A′ is
    /// treated as rank 1. Default 64·R·eps: only what round-off cannot tell
    /// from rank 1, so nearly rank-1 A′ are still solved exactly.
    Scalar rank_tolerance{Scalar(64 * Ropes) * Eigen::NumTraits<Scalar>::epsilon()};
  };

  /// Default: every rope in [10 N, 400 N] (preload, drive-unit limit), T_ref the midpoint.
  BoundedTensionSolver() : BoundedTensionSolver(Limits::common()) {}

  explicit BoundedTensionSolver(const Limits& limits, Options options = {})
      : limits_(limits), options_(options) {
    limits_.validate();
    require_in_range("bounded_tension_solver.rank_tolerance", options_.rank_tolerance, Scalar(0),
                     Scalar(1));
    ref_ = limits_.reference();
    lo_ = limits_.min_n - ref_;
    hi_ = limits_.max_n - ref_;
    mid_ = limits_.mid_n();
    half_ = (limits_.max_n - limits_.min_n) / Scalar(2);
    for (int i = 0; i < Ropes; ++i) pinned_[i] = !(limits_.max_n[i] > limits_.min_n[i]);
  }

  const Limits& limits() const noexcept { return limits_; }
  const Options& options() const noexcept { return options_; }

  /// Bounded tensions for joint torque τ (N·m) at structure matrix A′ (m).
  /// kOk / kAtBound: A′T = τ to round-off, optimal. kInfeasible: within
  /// bounds, minimum ‖A′T − τ‖ (then minimum ‖T − T_ref‖). kDegenerate:
  /// rank(A′) < 2, the same fallback on the segment (exact() tells whether τ
  /// was reached). kInvalidInput: NaN/Inf → every tension at T_min. The
  /// returned tensions always satisfy T_min ≤ T ≤ T_max; `iterations` counts
  /// active-set steps (≤ kIterationBound; 0 when the pre-check, docs/design.md
  /// §4.1, finds τ clearly outside the torque polygon).
  [[nodiscard]] Result solve(const Matrix& a, const Vector2& tau_nm) const noexcept {
    if (!a.allFinite() || !tau_nm.allFinite()) return detail::invalid_input_result(limits_);
    Result res;
    const auto tolerance = detail::solve_tolerance(a, tau_nm, limits_.max_n);
    const Scalar tol = tolerance.torque_nm;
    const Scalar tol_n = tolerance.tension_n;
    const Vector2 r = tau_nm - a * ref_;

    bool is_free[Ropes];
    for (int i = 0; i < Ropes; ++i) is_free[i] = !pinned_[i];
    detail::SqrtFreeLq<Scalar, Ropes> gs(a, is_free, options_.rank_tolerance);
    VectorR delta = VectorR::Zero();
    if (!gs.full_rank) {
      degenerate(a, r, is_free, delta);
      finish(a, tau_nm, delta, TensionStatus::kDegenerate, 0, res);
      res.torque_exact = res.residual_nm <= tol;
      return res;
    }

    // side[i]: +1 fixed at hi, −1 fixed at lo, 0 free (pinned ropes: not free, δ = 0).
    int side[Ropes] = {};
    Vector2 rho = r;  // r − A′_S δ_S
    int p = -1;       // rope whose multiplier is being raised
    int sp = 0;       // +1: p violates hi, −1: p violates lo
    Scalar t = 0;     // multiplier of p
    int it = 0;
    bool infeasible = false;
    bool converged = false;
    while (it <= kIterationBound) {
      // w = D⁻¹·lower(ρ + s_p·t·a_p): the free ropes' δ_i = row(i)ᵀw (= q_row(i)ᵀwhiten(·)).
      const Vector2 w = gs.weigh(
          p >= 0 ? gs.lower(rho[0] + Scalar(sp) * t * a(0, p), rho[1] + Scalar(sp) * t * a(1, p))
                 : gs.lower(rho[0], rho[1]));
      if (p < 0) {
        // Most violated free rope (strict >: ties go to the smaller index).
        Scalar worst = tol_n;
        for (int i = 0; i < Ropes; ++i) {
          if (!is_free[i]) continue;
          const Scalar d = gs.row(i).dot(w);
          delta[i] = d;
          if (d - hi_[i] > worst) {
            worst = d - hi_[i];
            p = i;
            sp = 1;
          } else if (lo_[i] - d > worst) {
            worst = lo_[i] - d;
            p = i;
            sp = -1;
          }
        }
        if (p < 0) {
          converged = true;
          break;
        }
        // Pre-check (docs/design.md §4.1), once: only when the S = ∅ solution leaves the bounds.
        if (it == 0 && clearly_outside(a, tau_nm - a * mid_, tol)) {
          min_residual(a, tau_nm, tau_nm - a * mid_, tol, TensionStatus::kInfeasible, 0, res);
          return res;
        }
        t = 0;
      }
      ++it;
      const Vector2 gp = gs.weigh(gs.row(p));
      // Partial step: the first multiplier in S to reach zero (ties: smaller index).
      Scalar t1 = std::numeric_limits<Scalar>::infinity();
      int drop = -1;
      for (int i = 0; i < Ropes; ++i) {
        if (side[i] == 0) continue;
        const Vector2 zi = gs.lower(a(0, i), a(1, i));
        const Scalar rate = Scalar(side[i] * sp) * zi.dot(gp);  // du_i/dt
        if (!(rate < Scalar(0))) continue;
        const Scalar di = zi.dot(w);
        const Scalar u = side[i] > 0 ? di - hi_[i] : lo_[i] - di;
        const Scalar ti = std::max(u, Scalar(0)) / -rate;
        if (ti < t1) {
          t1 = ti;
          drop = i;
        }
      }
      // Full step: p reaches its bound, unless it depends on S (then κ = 0).
      is_free[p] = false;
      const detail::SqrtFreeLq<Scalar, Ropes> gs_without(a, is_free, options_.rank_tolerance);
      is_free[p] = true;
      Scalar t2 = std::numeric_limits<Scalar>::infinity();
      if (gs_without.full_rank) {
        // κ = 1 − a_pᵀ(A′_F A′_Fᵀ)⁻¹a_p as det(A′_{F∖p}A′_{F∖p}ᵀ)/det(A′_F A′_Fᵀ): no
        // cancellation when p nearly depends on S.
        const Scalar kappa = (gs_without.n1 * gs.d1) * (gs_without.n2 * gs.d2);
        const Scalar dp = gs.row(p).dot(w) - Scalar(sp) * t;
        const Scalar violation = sp > 0 ? dp - hi_[p] : lo_[p] - dp;
        t2 = std::max(violation, Scalar(0)) / kappa;
      }
      if (drop < 0 && !(t2 < std::numeric_limits<Scalar>::infinity())) {
        infeasible = true;
        break;
      }
      if (drop < 0 || t2 <= t1) {
        const Scalar bound = sp > 0 ? hi_[p] : lo_[p];
        side[p] = sp;
        is_free[p] = false;
        delta[p] = bound;
        rho -= a.col(p) * bound;
        gs = gs_without;
        p = -1;
      } else {
        t += t1;
        side[drop] = 0;
        is_free[drop] = true;
        rho += a.col(drop) * delta[drop];
        gs = detail::SqrtFreeLq<Scalar, Ropes>(a, is_free, options_.rank_tolerance);
      }
    }
    Result gi;
    if (converged) {
      for (int i = 0; i < Ropes; ++i)
        if (side[i] != 0) delta[i] = side[i] > 0 ? hi_[i] : lo_[i];
      bool at_bound = false;
      for (int i = 0; i < Ropes; ++i)
        at_bound = at_bound || !(delta[i] < hi_[i] && delta[i] > lo_[i]);
      finish(a, tau_nm, delta, at_bound ? TensionStatus::kAtBound : TensionStatus::kOk, it, gi);
      if (gi.residual_nm <= tol) {
        gi.torque_exact = true;
        return gi;
      }
    }
    // Infeasible (or, defensively, out of iterations): exact closest point of the polygon.
    min_residual(
        a, tau_nm, tau_nm - a * mid_, tol,
        infeasible || converged ? TensionStatus::kInfeasible : TensionStatus::kIterationLimit, it,
        res);
    if (converged && gi.residual_nm < res.residual_nm) {
      res = gi;  // round-off beyond tol in both: keep the better, flagged not exact
      res.status = TensionStatus::kInfeasible;  // (its residual is above tol)
    }
    return res;
  }

 private:
  /// The pre-check (docs/design.md §4.1): some edge normal n = a_k⊥ with
  /// |nᵀr_mid| − Σ_i h_i|a_iᵀn| > 4·tol·‖a_k‖₁ (τ farther than 3·tol from the polygon).
  bool clearly_outside(const Matrix& a, const Vector2& r_mid, Scalar tol) const noexcept {
    Scalar support[Ropes] = {};  // Σ_i h_i |a_i × a_k| = h_P(a_k⊥) − (a_k⊥)ᵀA′T_m
    for (int i = 0; i < Ropes; ++i)
      for (int k = i + 1; k < Ropes; ++k) {
        const Scalar c = std::abs(a(0, i) * a(1, k) - a(1, i) * a(0, k));
        support[k] += half_[i] * c;
        support[i] += half_[k] * c;
      }
    for (int k = 0; k < Ropes; ++k) {
      const Scalar excess = std::abs(a(0, k) * r_mid[1] - a(1, k) * r_mid[0]) - support[k];
      if (excess > Scalar(4) * tol * (std::abs(a(0, k)) + std::abs(a(1, k)))) return true;
    }
    return false;
  }

  /// Minimum-residual fallback: the exact closest point of the polygon to τ
  /// (zonotope_min_residual), in-bound tensions closest to T_ref among those;
  /// kAtBound and exact when that residual is round-off (τ on the polygon's edge).
  void min_residual(const Matrix& a, const Vector2& tau_nm, const Vector2& r_mid, Scalar tol,
                    TensionStatus status, int iterations, Result& res) const noexcept {
    VectorR fallback;
    const VectorR rho_mid = ref_ - mid_;
    detail::zonotope_min_residual<Scalar, Ropes>(a, half_, r_mid, fallback, &rho_mid);
    finish(a, tau_nm, mid_ - ref_ + fallback, status, iterations, res);
    if (res.residual_nm <= tol) {
      res.status = TensionStatus::kAtBound;  // on the edge: the exact bounded optimum
      res.torque_exact = true;
    }
  }

  /// Rank-1 A′ ≈ w qᵀ over the free ropes: q·δ = c with c the least-squares
  /// coordinate clamped to the reachable range, δ closest to 0 (T closest to T_ref).
  void degenerate(const Matrix& a, const Vector2& r, const bool* is_free,
                  VectorR& delta) const noexcept {
    delta.setZero();
    const detail::RowLq<Scalar, Ropes> lq(a, is_free, options_.rank_tolerance,
                                          detail::LqRows::kFirst);
    if (lq.rank == 0) return;  // nothing acts: T = T_ref
    const VectorR& q = lq.q1;
    // A′δ ≈ w (qᵀδ), w = P(l11, l21).
    const Vector2 w = lq.swapped ? Vector2(lq.l21, lq.l11) : Vector2(lq.l11, lq.l21);
    Scalar c = w.dot(r) / w.squaredNorm();
    Scalar c_lo = 0, c_hi = 0;
    Scalar s[Ropes], ref[Ropes], lo[Ropes], hi[Ropes], x[Ropes];
    for (int i = 0; i < Ropes; ++i) {
      s[i] = is_free[i] ? q[i] : Scalar(0);
      ref[i] = 0;
      lo[i] = lo_[i];
      hi[i] = hi_[i];
      c_lo += std::min(s[i] * lo[i], s[i] * hi[i]);
      c_hi += std::max(s[i] * lo[i], s[i] * hi[i]);
    }
    c = std::clamp(c, c_lo, c_hi);
    detail::share_along_line<Scalar, Ropes>(s, ref, lo, hi, Ropes, c, x);
    for (int i = 0; i < Ropes; ++i) delta[i] = is_free[i] ? x[i] : Scalar(0);
  }

  void finish(const Matrix& a, const Vector2& tau_nm, const VectorR& delta, TensionStatus status,
              int iterations, Result& res) const noexcept {
    res.tensions_n = (ref_ + delta).cwiseMax(limits_.min_n).cwiseMin(limits_.max_n);
    res.status = status;
    res.achieved_torque_nm = a * res.tensions_n;
    res.residual_nm = (res.achieved_torque_nm - tau_nm).norm();
    res.iterations = iterations;
    res.torque_exact = false;
  }

  Limits limits_;
  Options options_;
  VectorR ref_, lo_, hi_, mid_, half_;
  bool pinned_[Ropes] = {};
};

static_assert(TensionSolver<BoundedTensionSolver<double>, double, 6>);
static_assert(TensionSolver<BoundedTensionSolver<float>, float, 6>);

}  // namespace rlc
