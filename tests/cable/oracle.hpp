// Independent oracle for the bounded tension problem, written for the tests:
// brute-force enumeration of all 3^R active-set assignments (each rope free,
// at its lower bound or at its upper bound). For each assignment the free
// tensions are the minimum-norm least-squares solution of
//   A_F δ_F = r − A_X δ_X   (δ = T − T_ref),
// computed from an eigen-decomposition of A_F A_Fᵀ (not the solver's method).
// Among assignments whose free tensions respect the bounds it keeps the one
// with the smallest residual ‖Aδ − r‖ and, among those, the smallest ‖δ‖
// (δ = T − T_ref; T_ref the midpoint unless given).
// The exact optimum of the solver's problem is one of the candidates, so the
// best candidate is the optimum (docs/design.md §4; KKT argument in test_oracle.cpp).
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <limits>

namespace rlc::test {

/// Pseudo-inverse of a symmetric positive semi-definite 2×2 matrix from its
/// closed-form eigen-decomposition (eigenvalues below 1e-12·λ_max dropped).
template <typename L>
Eigen::Matrix<L, 2, 2> sym2_pinv(const Eigen::Matrix<L, 2, 2>& m) {
  const L p = m(0, 0), q = m(0, 1), s = m(1, 1);
  const L mean = (p + s) / L(2);
  const L rad = std::hypot((p - s) / L(2), q);
  const L ev[2] = {mean + rad, mean - rad};
  Eigen::Matrix<L, 2, 2> out = Eigen::Matrix<L, 2, 2>::Zero();
  if (!(ev[0] > L(0))) return out;
  for (int k = 0; k < 2; ++k) {
    if (!(ev[k] > L(1e-12) * ev[0])) continue;
    Eigen::Matrix<L, 2, 1> v1(q, ev[k] - p), v2(ev[k] - s, q);
    Eigen::Matrix<L, 2, 1> v = v1.squaredNorm() > v2.squaredNorm() ? v1 : v2;
    if (!(v.squaredNorm() > L(0)))
      v = k == 0 ? Eigen::Matrix<L, 2, 1>(1, 0) : Eigen::Matrix<L, 2, 1>(0, 1);
    v.normalize();
    out += v * v.transpose() / ev[k];
  }
  return out;
}

template <typename Scalar, int Ropes>
struct OracleResult {
  Eigen::Matrix<Scalar, Ropes, 1> tensions_n;
  Scalar residual_nm{std::numeric_limits<Scalar>::infinity()};
  Scalar distance_sq{std::numeric_limits<Scalar>::infinity()};  ///< ‖T − T_ref‖²
  int candidates{0};
};

/// Computes in `Internal` precision (double by default) regardless of Scalar.
template <typename Scalar, int Ropes, typename Internal = double>
OracleResult<Scalar, Ropes> enumerate_oracle(
    const Eigen::Matrix<Scalar, 2, Ropes>& a_in, const Eigen::Matrix<Scalar, 2, 1>& tau_in,
    const Eigen::Matrix<Scalar, Ropes, 1>& tmin_in, const Eigen::Matrix<Scalar, Ropes, 1>& tmax_in,
    double residual_tie = 1e-9, const Eigen::Matrix<Scalar, Ropes, 1>* ref_in = nullptr) {
  using L = Internal;
  const Eigen::Matrix<L, 2, Ropes> a = a_in.template cast<L>();
  const Eigen::Matrix<L, 2, 1> tau = tau_in.template cast<L>();
  const Eigen::Matrix<L, Ropes, 1> lo = tmin_in.template cast<L>(), hi = tmax_in.template cast<L>();
  // δ is measured from the reference (default: the midpoint).
  const Eigen::Matrix<L, Ropes, 1> mid =
      ref_in ? Eigen::Matrix<L, Ropes, 1>(ref_in->template cast<L>())
             : Eigen::Matrix<L, Ropes, 1>((lo + hi) / L(2));
  const Eigen::Matrix<L, 2, 1> r = tau - a * mid;

  OracleResult<Scalar, Ropes> best;
  L best_res = std::numeric_limits<L>::infinity(), best_dist = best_res;
  Eigen::Matrix<L, Ropes, 1> best_delta = Eigen::Matrix<L, Ropes, 1>::Zero();
  int total = 1;
  for (int i = 0; i < Ropes; ++i) total *= 3;
  const L scale = a.cwiseAbs().sum() * hi.maxCoeff() + tau.cwiseAbs().sum() + L(1);
  for (int code = 0; code < total; ++code) {
    int state[Ropes];
    int c = code;
    for (int i = 0; i < Ropes; ++i) {
      state[i] = c % 3;  // 0 free, 1 lower, 2 upper
      c /= 3;
    }
    Eigen::Matrix<L, Ropes, 1> delta = Eigen::Matrix<L, Ropes, 1>::Zero();
    Eigen::Matrix<L, 2, 1> rhs = r;
    Eigen::Matrix<L, 2, 2> m = Eigen::Matrix<L, 2, 2>::Zero();
    for (int i = 0; i < Ropes; ++i) {
      if (state[i] == 1) delta[i] = lo[i] - mid[i];
      if (state[i] == 2) delta[i] = hi[i] - mid[i];
      if (state[i] != 0)
        rhs -= a.col(i) * delta[i];
      else
        m += a.col(i) * a.col(i).transpose();
    }
    // (A_F A_Fᵀ)⁺ from its (closed-form) eigen-decomposition; δ_F = A_Fᵀ (A_F A_Fᵀ)⁺ rhs.
    const Eigen::Matrix<L, 2, 1> lam = sym2_pinv(m) * rhs;
    bool ok = true;
    for (int i = 0; i < Ropes && ok; ++i) {
      if (state[i] != 0) continue;
      delta[i] = a.col(i).dot(lam);
      const L slack = L(1e-9) * (hi[i] - lo[i]);
      if (mid[i] + delta[i] < lo[i] - slack || mid[i] + delta[i] > hi[i] + slack) ok = false;
    }
    if (!ok) continue;
    ++best.candidates;
    const L res = (a * delta - r).norm();
    const L dist = delta.squaredNorm();
    const L tie = L(residual_tie) * scale;
    if (res < best_res - tie) {
      best_res = res;
      best_dist = dist;
      best_delta = delta;
    } else if (res <= best_res + tie && dist < best_dist) {
      best_res = std::min(best_res, res);
      best_dist = dist;
      best_delta = delta;
    }
  }
  const Eigen::Matrix<L, Ropes, 1> t = (mid + best_delta).cwiseMax(lo).cwiseMin(hi);
  best.tensions_n = t.template cast<Scalar>();
  best.residual_nm = static_cast<Scalar>((a * t - tau).norm());
  best.distance_sq = static_cast<Scalar>((t - mid).squaredNorm());
  return best;
}

}  // namespace rlc::test
