// The joint torques that bounded tensions can produce: the zonotope
// P = A′T_m + Σ_i [−h_i, h_i] a_i (N·m), a polygon with edges parallel to the columns a_i of A′
// (docs/design.md §4.2). Used by the bounded solver's fallback and the feasibility check.
#pragma once

#include "rlc/cable/tension_result.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

namespace rlc {
namespace detail {

template <typename Scalar>
Scalar cross2(const Eigen::Matrix<Scalar, 2, 1>& a, const Eigen::Matrix<Scalar, 2, 1>& b) noexcept {
  return a.x() * b.y() - a.y() * b.x();
}

/// Exact minimiser of Σ (x_i − ref_i)² subject to Σ s_i x_i = target and
/// lo_i ≤ x_i ≤ hi_i (i < n), with lo_i ≤ ref_i ≤ hi_i: x_i = clamp(ref_i + μ s_i),
/// μ from the sorted breakpoints of the non-decreasing piecewise-linear
/// g(μ) = Σ s_i x_i(μ). A target beyond the reachable range gives the nearest end.
template <typename Scalar, int MaxN>
void share_along_line(const Scalar* s, const Scalar* ref, const Scalar* lo, const Scalar* hi, int n,
                      Scalar target, Scalar* x) noexcept {
  Scalar g0 = 0;
  for (int i = 0; i < n; ++i) g0 += s[i] * ref[i];
  // Search μ ≥ 0 on the side of the target (σ flips the problem for μ ≤ 0).
  const Scalar sigma = target >= g0 ? Scalar(1) : Scalar(-1);
  const Scalar goal = sigma * (target - g0);
  Scalar brk[MaxN];
  int idx[MaxN];
  int m = 0;
  Scalar slope = 0;
  for (int i = 0; i < n; ++i) {
    const Scalar si = sigma * s[i];
    if (si == Scalar(0)) continue;
    const Scalar room = si > Scalar(0) ? hi[i] - ref[i] : lo[i] - ref[i];
    const Scalar b = room / si;  // ≥ 0: μ at which x_i stops moving
    if (!(b > Scalar(0))) continue;
    brk[m] = b;
    idx[m] = i;
    ++m;
    slope += si * si;
  }
  for (int c = 1; c < m; ++c)
    for (int d = c; d > 0 && brk[d] < brk[d - 1]; --d) {
      std::swap(brk[d], brk[d - 1]);
      std::swap(idx[d], idx[d - 1]);
    }
  Scalar f = 0, mu = 0;
  bool found = false;
  for (int c = 0; c < m; ++c) {
    const Scalar f_at = f + slope * (brk[c] - mu);
    if (f_at >= goal) {
      mu += (goal - f) / slope;
      found = true;
      break;
    }
    f = f_at;
    mu = brk[c];
    const Scalar si = s[idx[c]];
    slope = (c == m - 1) ? Scalar(0) : slope - si * si;
  }
  if (!found && m > 0) mu = brk[m - 1];
  for (int i = 0; i < n; ++i) x[i] = std::clamp(ref[i] + sigma * mu * s[i], lo[i], hi[i]);
}

/// Bounded minimum-residual tensions: δ with |δ_i| ≤ h_i minimising
/// ‖A′δ − r‖ and, among those, ‖δ − ρ‖ (ρ: the reference T_ref − T_m, zero if
/// not given; |ρ_i| ≤ h_i). Exact: the closest point of the zonotope
/// Σ[−h_i,h_i]a_i to r is found edge by edge (generators sorted by angle give the
/// vertex chain); the ropes whose columns are parallel to that edge then share
/// the edge coordinate with minimum norm (a 1-D clamp problem, solved exactly).
/// Returns whether r lies strictly inside a full-rank zonotope (then the
/// minimum residual is zero and the result is NOT the answer: use the
/// equality-constrained solver).
template <typename Scalar, int Ropes>
bool zonotope_min_residual(const Eigen::Matrix<Scalar, 2, Ropes>& a,
                           const Eigen::Matrix<Scalar, Ropes, 1>& h,
                           const Eigen::Matrix<Scalar, 2, 1>& r,
                           Eigen::Matrix<Scalar, Ropes, 1>& delta,
                           const Eigen::Matrix<Scalar, Ropes, 1>* rho = nullptr) noexcept {
  using Vec2 = Eigen::Matrix<Scalar, 2, 1>;
  const Scalar eps = Eigen::NumTraits<Scalar>::epsilon();
  delta.setZero();
  Scalar max_norm = 0;
  for (int i = 0; i < Ropes; ++i) max_norm = std::max(max_norm, a.col(i).norm());
  if (!(max_norm > Scalar(0))) return false;  // A′ = 0: δ = 0

  // Generators flipped into the half-plane of angles [0, π); sign_i records the flip.
  Eigen::Matrix<Scalar, 2, Ropes> g;
  Eigen::Matrix<Scalar, Ropes, 1> sign;
  int order[Ropes];
  int count = 0;
  for (int i = 0; i < Ropes; ++i) {
    Vec2 gi = a.col(i);
    sign[i] = Scalar(1);
    if (gi.y() < Scalar(0) || (gi.y() == Scalar(0) && gi.x() < Scalar(0))) {
      gi = -gi;
      sign[i] = Scalar(-1);
    }
    g.col(i) = gi;
    if (gi.norm() > eps * max_norm) order[count++] = i;  // tiny columns: δ_i = 0
  }
  // Insertion sort by angle: i before j when cross(g_i, g_j) > 0.
  for (int k = 1; k < count; ++k) {
    const int key = order[k];
    int m = k - 1;
    while (m >= 0 && cross2<Scalar>(g.col(key), g.col(order[m])) > Scalar(0)) {
      order[m + 1] = order[m];
      --m;
    }
    order[m + 1] = key;
  }

  // Walk the 2·count edges (counter-clockwise): lower chain adds 2h g in angle
  // order from −Σh g, the upper chain subtracts them from +Σh g.
  Vec2 v = Vec2::Zero();
  for (int k = 0; k < count; ++k) v -= h[order[k]] * g.col(order[k]);
  Scalar best_d2 = std::numeric_limits<Scalar>::infinity();
  int best_edge = 0;
  Scalar best_t = 0;
  bool inside = true;
  for (int e = 0; e < 2 * count; ++e) {
    const int i = order[e % count];
    const Vec2 w = (e < count ? Scalar(2) : Scalar(-2)) * h[i] * g.col(i);
    const Vec2 rv = r - v;
    const Scalar ww = w.squaredNorm();
    Scalar t = ww > Scalar(0) ? rv.dot(w) / ww : Scalar(0);
    t = std::clamp(t, Scalar(0), Scalar(1));
    const Scalar d2 = (rv - t * w).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best_edge = e;
      best_t = t;
    }
    if (ww > Scalar(0) && !(cross2<Scalar>(w, rv) > Scalar(0))) inside = false;
    v += w;
  }

  // Coefficients ε (δ_i = sign_i ε_i) of the closest point on the best edge.
  Eigen::Matrix<Scalar, Ropes, 1> coef = Eigen::Matrix<Scalar, Ropes, 1>::Zero();
  const int k_edge = best_edge % count;
  const bool lower = best_edge < count;
  for (int k = 0; k < count; ++k) {
    const int i = order[k];
    if (k < k_edge)
      coef[i] = lower ? h[i] : -h[i];
    else if (k > k_edge)
      coef[i] = lower ? -h[i] : h[i];
    else
      coef[i] = lower ? -h[i] + Scalar(2) * h[i] * best_t : h[i] - Scalar(2) * h[i] * best_t;
  }

  // Ropes parallel to the edge share its coordinate S closest to the
  // reference: min Σ(ε_i − sign_i ρ_i)², Σ s_i ε_i = S, |ε_i| ≤ h_i.
  const int ke = order[k_edge];
  const Vec2 dir = g.col(ke) / g.col(ke).norm();
  const Scalar par_tol = Scalar(1000) * eps;
  int cls[Ropes];
  Scalar s[Ropes], ref[Ropes], lo[Ropes], hi[Ropes], x[Ropes];
  int nc = 0;
  Scalar total = 0;
  for (int k = 0; k < count; ++k) {
    const int i = order[k];
    const Scalar gi_norm = g.col(i).norm();
    if (std::abs(cross2<Scalar>(g.col(i), dir)) <= par_tol * gi_norm) {
      cls[nc] = i;
      s[nc] = g.col(i).dot(dir);
      total += s[nc] * coef[i];
      lo[nc] = -h[i];
      hi[nc] = h[i];
      ref[nc] = rho ? std::clamp(sign[i] * (*rho)[i], -h[i], h[i]) : Scalar(0);
      ++nc;
    }
  }
  if (nc > 1) {
    share_along_line<Scalar, Ropes>(s, ref, lo, hi, nc, total, x);
    for (int c = 0; c < nc; ++c) coef[cls[c]] = x[c];
  }
  for (int i = 0; i < Ropes; ++i) delta[i] = sign[i] * coef[i];
  // Only a full-rank polygon has an interior.
  bool full_rank = false;
  for (int k = 0; k < count && !full_rank; ++k)
    if (std::abs(cross2<Scalar>(g.col(order[k]), dir)) > par_tol * g.col(order[k]).norm())
      full_rank = true;
  return inside && full_rank;
}

}  // namespace detail

/// Signed torque margin (N·m) of τ for the tension bounds at this A′: for τ
/// inside the achievable polygon, its exact distance to the polygon boundary
/// (> 0); outside, minus the largest violation of an edge half-plane (< 0, and
/// no larger in magnitude than the true distance). The bounded solver is exact
/// (kOk/kAtBound) iff the margin is ≥ 0 (up to round-off). For rank-deficient
/// A′ the polygon is a segment or a point and the margin is ≤ 0.
template <typename Scalar, int Ropes>
Scalar torque_margin_nm(const Eigen::Matrix<Scalar, 2, Ropes>& a,
                        const TensionLimits<Scalar, Ropes>& limits,
                        const std::type_identity_t<Eigen::Matrix<Scalar, 2, 1>>& tau_nm) noexcept {
  using Vec2 = Eigen::Matrix<Scalar, 2, 1>;
  if (!a.allFinite() || !tau_nm.allFinite()) return -std::numeric_limits<Scalar>::infinity();
  const Eigen::Matrix<Scalar, Ropes, 1> h = (limits.max_n - limits.min_n) / Scalar(2);
  const Vec2 r = tau_nm - a * ((limits.min_n + limits.max_n) / Scalar(2));
  Scalar max_norm = 0;
  for (int i = 0; i < Ropes; ++i) max_norm = std::max(max_norm, a.col(i).norm());
  if (!(max_norm > Scalar(0))) return -r.norm();
  const Scalar par_tol = Scalar(1000) * Eigen::NumTraits<Scalar>::epsilon();
  Scalar margin = std::numeric_limits<Scalar>::infinity();
  Vec2 first_dir = Vec2::Zero();
  bool parallel_only = true;
  auto slack = [&](const Vec2& n) {  // unit n: h_P(n) − nᵀτ for both ±n
    Scalar support = 0;
    for (int j = 0; j < Ropes; ++j) support += h[j] * std::abs(a.col(j).dot(n));
    return support - std::abs(n.dot(r));
  };
  for (int k = 0; k < Ropes; ++k) {
    const Scalar nk = a.col(k).norm();
    if (!(nk > Eigen::NumTraits<Scalar>::epsilon() * max_norm)) continue;
    const Vec2 dir = a.col(k) / nk;
    if (first_dir.isZero())
      first_dir = dir;
    else if (std::abs(detail::cross2<Scalar>(dir, first_dir)) > par_tol)
      parallel_only = false;
    margin = std::min(margin, slack(Vec2(-dir.y(), dir.x())));
  }
  if (parallel_only) {  // a segment: also its two ends, and no interior
    margin = std::min(margin, slack(first_dir));
    margin = std::min(margin, Scalar(0));
  }
  return margin;
}

}  // namespace rlc
