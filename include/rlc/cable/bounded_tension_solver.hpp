// Bounded tension distribution (docs/design.md §4; beyond the paper's eq. 22):
//
//   min ½‖T − T_ref‖²  s.t.  A′T = τ,  T_min ≤ T ≤ T_max,
//
// T_ref the reference tension per rope (TensionLimits::reference(), default
// the midpoint). In δ = T − T_ref, lo = T_min − T_ref ≤ 0 ≤ hi = T_max − T_ref,
// r = τ − A′T_ref the KKT conditions read δ = clamp(A′ᵀλ, lo, hi), A′δ = r.
//
// Method: the dual active-set method of Goldfarb & Idnani (1983) specialised
// to bounds. The working set S holds ropes fixed at a bound (with the two
// torque equations they must be linearly independent: the free columns A′_F
// keep rank 2, so |S| ≤ R − 2). For a given S the free tensions are
// δ_F = A′_Fᵀλ with (A′_F A′_Fᵀ)λ = r − A′_S δ_S, solved through an LQ
// factorisation of A′_F, row-pivoted Gram–Schmidt kept unnormalised so that
// a step takes no square root (MaskedGs; never the normal equations: accurate
// to eps·‖A′‖‖T‖ even for nearly rank-1 A′). It starts at the pseudo-inverse
// solution about T_ref (S = ∅), then repeatedly picks the most violated free
// rope p (ties: the smaller index) and raises its bound multiplier t ≥ 0:
//   • full step: p reaches its bound and joins S;
//   • partial step: a multiplier in S reaches zero first (ties: the smaller
//     index); that rope is released and the same p continues;
//   • p is dependent on S (A′_{F∖p} rank < 2) and no multiplier can drop:
//     τ is outside the achievable torque polygon (infeasible).
// All multipliers stay ≥ 0 (dual feasible) throughout.
//
// Pre-check (once, before the first step; a τ that the S = ∅ solution
// already meets within bounds is feasible and needs none): τ clearly outside
// the achievable torque polygon goes straight to the minimum-residual
// fallback below, with 0 iterations. The polygon is the zonotope
// P = A′T_m + Σ_i [−h_i, h_i] a_i (torque_polygon.hpp), so for every
// direction n, τ ∈ P implies |nᵀr_m| ≤ Σ_i h_i|a_iᵀn| (r_m = τ − A′T_m), and
// the excess e(n) = |nᵀr_m| − Σ_i h_i|a_iᵀn| bounds the distance of τ from P
// below by e(n)/‖n‖₂. The check takes n = a_k⊥ for every rope k (these include all
// edge normals, so for full-rank A′ some e(a_k⊥) > 0 iff τ ∉ P) and takes the
// shortcut when e(a_k⊥) > 4·tol·‖a_k‖₁, tol = solve_tolerance()'s torque
// tolerance 8R·eps·s, s = ‖τ‖₁ + Σ_i ‖a_i‖₁T_max,i. Round-off: the terms of
// e(a_k⊥) (with those of r_m) sum in magnitude to at most ‖a_k‖₁·s (as
// T_m + h = T_max), each carries at most R+4 roundings, so the computed e is
// within (2R+8)·eps·‖a_k‖₁·s ≤ tol·‖a_k‖₁ of the exact one. A shortcut τ is
// therefore farther than 3·tol from P (‖a_k‖₂ ≤ ‖a_k‖₁): no in-bound T
// reaches it within tol, so the active-set method could only have ended at
// this same fallback (status kInfeasible; or, through round-off, at an
// in-bound T no closer to τ), and the result is unchanged except that
// `iterations` reads 0. Anything nearer P (inside, on an edge, or up to a few
// tol outside, the borderline cases) takes the exact path below. Cost:
// R(R−1)/2 cross products, no square root or division.
//
// Iteration bound. Each full step strictly increases ½‖δ‖² (the primal moves
// with t > 0 and zᵀn_p = 1 − a_pᵀ(A′_F A′_Fᵀ)⁻¹a_p > 0), partial steps never
// decrease it, and after a full step δ is the unique minimiser with S as
// equalities, so its value identifies S: no working set recurs after a full
// step. Hence full steps ≤ W(R) = Σ_{k=1}^{R−2} C(R,k)·2^k (sets of k ropes,
// each at one of two bounds; W(6) = 472), and since every partial step removes
// one rope that a full step added, partial steps ≤ full steps. Total
// iterations ≤ kIterationBound = 2·W(R) (944 for six ropes); the pre-check
// only ever skips iterations. The bound holds in exact arithmetic;
// kIterationLimit remains only as a defensive status should round-off ever
// break the strict increase.
//
// Degenerate A′ (the non-pinned columns of rank < 2 to 64·R·eps): the
// achievable torques form a segment; the exact bounded minimum-residual T is
// found on it directly (one 1-D clamp problem, share_along_line), status
// kDegenerate, and TensionResult::exact() is true when τ lies on the segment.
// Infeasible τ: the exact closest point of the torque polygon
// (zonotope_min_residual), in-bound tensions, status kInfeasible — or
// kAtBound when that residual is round-off (τ on the polygon's edge).
// Pinned ropes (T_min = T_max) are held at their tension throughout.
// Everything is noexcept and allocation-free.
#pragma once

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

/// LQ factor of the columns of A′ selected by `mask` (row-pivoted Gram–Schmidt
/// as RowLq): P·A′_F = L·Qᵀ. whiten(v) = L⁻¹Pv.
template <typename Scalar, int Ropes>
struct MaskedLq {
  bool swapped{false};
  bool full_rank{false};
  Scalar l11{0}, l21{0}, l22{0};
  Eigen::Matrix<Scalar, Ropes, 1> q1{Eigen::Matrix<Scalar, Ropes, 1>::Zero()};
  Eigen::Matrix<Scalar, Ropes, 1> q2{Eigen::Matrix<Scalar, Ropes, 1>::Zero()};

  MaskedLq() = default;
  MaskedLq(const Eigen::Matrix<Scalar, 2, Ropes>& a, const bool* free, Scalar rank_tol) noexcept {
    Eigen::Matrix<Scalar, Ropes, 1> r1, r2;
    for (int i = 0; i < Ropes; ++i) {
      r1[i] = free[i] ? a(0, i) : Scalar(0);
      r2[i] = free[i] ? a(1, i) : Scalar(0);
    }
    if (r2.squaredNorm() > r1.squaredNorm()) {
      swapped = true;
      r1.swap(r2);
    }
    l11 = r1.norm();
    if (!(l11 > Scalar(0))) return;
    q1 = r1 / l11;
    l21 = q1.dot(r2);
    Eigen::Matrix<Scalar, Ropes, 1> v = r2 - l21 * q1;
    const Scalar again = q1.dot(v);  // re-orthogonalise once (twice is enough)
    v -= again * q1;
    l21 += again;
    l22 = v.norm();
    full_rank = l22 > rank_tol * l11;
    if (full_rank) q2 = v / l22;
  }

  /// Row i of Q (= L⁻¹P a_i for a selected column, but orthonormal to round-off).
  Eigen::Matrix<Scalar, 2, 1> q_row(int i) const noexcept { return {q1[i], q2[i]}; }

  Eigen::Matrix<Scalar, 2, 1> whiten(Scalar v0, Scalar v1) const noexcept {
    const Scalar a = swapped ? v1 : v0, b = swapped ? v0 : v1;
    const Scalar w1 = a / l11;
    return {w1, (b - l21 * w1) / l22};
  }
};

/// MaskedLq without its square roots, for the bounded solver's steps: the same
/// row-pivoted Gram–Schmidt of the selected columns, unnormalised:
/// P·A′_F = [1 0; μ 1]·[u1ᵀ; u2ᵀ] with u1 ⟂ u2, n_k = ‖u_k‖², d_k = 1/n_k. In
/// MaskedLq's terms n1 = l11², n2 = l22², μ = l21/l11 and q_k = u_k/√n_k, so
/// whiten(v) = D^{-1/2}·lower(v) and q_row(i) = D^{-1/2}·row(i) (D = diag(n1, n2)):
/// every product of two of them is one with D⁻¹ in between, no square root.
template <typename Scalar, int Ropes>
struct MaskedGs {
  bool swapped{false};
  bool full_rank{false};
  Scalar mu{0}, n1{0}, n2{0}, d1{0}, d2{0};
  Eigen::Matrix<Scalar, Ropes, 1> u1, u2;

  MaskedGs(const Eigen::Matrix<Scalar, 2, Ropes>& a, const bool* free, Scalar rank_tol) noexcept {
    for (int i = 0; i < Ropes; ++i) {
      u1[i] = free[i] ? a(0, i) : Scalar(0);
      u2[i] = free[i] ? a(1, i) : Scalar(0);
    }
    Scalar s1 = u1.squaredNorm(), s2 = u2.squaredNorm();
    if (s2 > s1) {
      swapped = true;
      u1.swap(u2);
      std::swap(s1, s2);
    }
    n1 = s1;
    if (!(n1 > Scalar(0))) return;
    d1 = Scalar(1) / n1;
    mu = u1.dot(u2) * d1;
    u2 -= mu * u1;
    const Scalar again = u1.dot(u2) * d1;  // re-orthogonalise once (twice is enough)
    u2 -= again * u1;
    mu += again;
    n2 = u2.squaredNorm();
    full_rank = n2 > rank_tol * rank_tol * n1;  // l22 > rank_tol·l11
    if (full_rank) d2 = Scalar(1) / n2;
  }

  /// [1 0; −μ 1]·P·v.
  Eigen::Matrix<Scalar, 2, 1> lower(Scalar v0, Scalar v1) const noexcept {
    const Scalar a = swapped ? v1 : v0, b = swapped ? v0 : v1;
    return {a, b - mu * a};
  }
  /// D⁻¹·z.
  Eigen::Matrix<Scalar, 2, 1> weigh(const Eigen::Matrix<Scalar, 2, 1>& z) const noexcept {
    return {z[0] * d1, z[1] * d2};
  }
  Eigen::Matrix<Scalar, 2, 1> row(int i) const noexcept { return {u1[i], u2[i]}; }
};

}  // namespace detail

template <typename Scalar, int Ropes = 6>
class BoundedTensionSolver {
 public:
  using Matrix = Eigen::Matrix<Scalar, 2, Ropes>;
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using VectorR = Eigen::Matrix<Scalar, Ropes, 1>;
  using Limits = TensionLimits<Scalar, Ropes>;
  using Result = TensionResult<Scalar, Ropes>;

  /// Iteration bound of the active-set method (header comment): 2·W(R).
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
  /// active-set steps (≤ kIterationBound; 0 when the pre-check of the header
  /// finds τ clearly outside the torque polygon).
  [[nodiscard]] Result solve(const Matrix& a, const Vector2& tau_nm) const noexcept {
    if (!a.allFinite() || !tau_nm.allFinite()) return detail::invalid_input_result(limits_);
    Result res;
    const auto tolerance = detail::solve_tolerance(a, tau_nm, limits_.max_n);
    const Scalar tol = tolerance.torque_nm;
    const Scalar tol_n = tolerance.tension_n;
    const Vector2 r = tau_nm - a * ref_;

    bool is_free[Ropes];
    for (int i = 0; i < Ropes; ++i) is_free[i] = !pinned_[i];
    detail::MaskedGs<Scalar, Ropes> gs(a, is_free, options_.rank_tolerance);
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
        // Pre-check (header), once: only when the unconstrained solution leaves the bounds.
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
      const detail::MaskedGs<Scalar, Ropes> gs_without(a, is_free, options_.rank_tolerance);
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
        gs = detail::MaskedGs<Scalar, Ropes>(a, is_free, options_.rank_tolerance);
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
  /// The pre-check of the header: some edge normal n = a_k⊥ with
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
    Eigen::Matrix<Scalar, Ropes, 1> r1, r2;
    for (int i = 0; i < Ropes; ++i) {
      r1[i] = is_free[i] ? a(0, i) : Scalar(0);
      r2[i] = is_free[i] ? a(1, i) : Scalar(0);
    }
    const bool swapped = r2.squaredNorm() > r1.squaredNorm();
    if (swapped) r1.swap(r2);
    const Scalar l11 = r1.norm();
    if (!(l11 > Scalar(0))) return;  // nothing acts: T = T_ref
    const VectorR q = r1 / l11;
    const Scalar l21 = q.dot(r2);
    // A′δ ≈ w (qᵀδ), w = P(l11, l21).
    const Vector2 w = swapped ? Vector2(l21, l11) : Vector2(l11, l21);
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
