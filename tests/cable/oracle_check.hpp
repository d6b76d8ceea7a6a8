// Runs BoundedTensionSolver<Scalar> on random problems and checks each result
// against the enumeration oracle (oracle.hpp), computed in double from the
// same (Scalar-rounded) data.
#pragma once

#include "oracle.hpp"
#include "problems.hpp"

#include <rlc/cable/cable.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace rlc::test {

struct OracleStats {
  int feasible{0}, infeasible{0}, borderline{0}, at_bound{0};
  double worst_equality_nm{0};    ///< max ‖A′T − τ‖ over exact results
  double worst_objective_rel{0};  ///< max (‖T−T_m‖² − oracle)/(1 + oracle), exact results
  double worst_residual_excess{0};  ///< max residual − oracle residual, fallback results
  int max_iterations{0};
};

template <typename Scalar>
struct OracleTolerances;
template <>
struct OracleTolerances<double> {
  static constexpr double equality_nm = 1e-9;  // A′T = τ
  static constexpr double objective_rel = 1e-8;
  static constexpr double residual_nm = 1e-8;       // fallback vs oracle
  static constexpr double bound_n = 0;              // tensions never outside, exactly
  static constexpr double feasible_below = 1e-10;   // oracle residual: surely feasible
  static constexpr double infeasible_above = 1e-6;  // oracle residual: surely infeasible
};
template <>
struct OracleTolerances<float> {
  static constexpr double equality_nm = 2e-2;
  static constexpr double objective_rel = 2e-3;
  static constexpr double residual_nm = 2e-2;
  static constexpr double bound_n = 0;
  static constexpr double feasible_below = 1e-6;
  static constexpr double infeasible_above = 5e-2;
};

/// `m` rounded to Scalar one element at a time through a volatile: the
/// solver and the oracle must see the same Scalar data, and GCC 12 at -O2/-O3
/// was seen to forward the double source through an Eigen cast<float>() and
/// back (the rounding vanished). A volatile store/load cannot be elided.
template <typename Scalar, typename Derived>
Eigen::Matrix<Scalar, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime> round_to(
    const Eigen::MatrixBase<Derived>& m) {
  Eigen::Matrix<Scalar, Derived::RowsAtCompileTime, Derived::ColsAtCompileTime> out;
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) {
      volatile Scalar v = static_cast<Scalar>(m(i, j));
      out(i, j) = v;
    }
  return out;
}

/// Checks `count` random problems; returns statistics (EXPECTs inside).
template <typename Scalar>
OracleStats run_oracle_comparison(unsigned seed, int count) {
  using Tol = OracleTolerances<Scalar>;
  ProblemGenerator gen(seed);
  OracleStats st;
  int failures = 0;
  for (int k = 0; k < count && failures < 20; ++k) {
    const TensionProblem pd = gen.next();
    // Round the data to Scalar first so solver and oracle see the same problem.
    const Eigen::Matrix<Scalar, 2, 6> a = round_to<Scalar>(pd.a);
    const Eigen::Matrix<Scalar, 2, 1> tau = round_to<Scalar>(pd.tau_nm);
    TensionLimits<Scalar, 6> lim;
    lim.min_n = round_to<Scalar>(pd.min_n);
    lim.max_n = round_to<Scalar>(pd.max_n);
    const BoundedTensionSolver<Scalar, 6> solver(lim);
    const auto res = solver.solve(a, tau);
    const auto o = enumerate_oracle<Scalar, 6, double>(a, tau, lim.min_n, lim.max_n);

    const Eigen::Matrix<double, 6, 1> t = res.tensions_n.template cast<double>();
    const Eigen::Matrix<double, 6, 1> lo = lim.min_n.template cast<double>();
    const Eigen::Matrix<double, 6, 1> hi = lim.max_n.template cast<double>();
    const Eigen::Matrix<double, 2, 6> ad = a.template cast<double>();
    const Eigen::Vector2d taud = tau.template cast<double>();
    const double residual = (ad * t - taud).norm();  // recomputed, not taken from res
    const double dist = (t - (lo + hi) / 2).squaredNorm();
    bool ok = true;
    ok &= t.allFinite();
    ok &= (t - lo).minCoeff() >= -Tol::bound_n && (hi - t).minCoeff() >= -Tol::bound_n;
    st.max_iterations = std::max(st.max_iterations, res.iterations);
    ok &= res.status != TensionStatus::kIterationLimit && res.status != TensionStatus::kDegenerate;
    if (o.residual_nm <= Tol::feasible_below * (1 + taud.norm())) {
      // Feasible: must be exact and optimal.
      ++st.feasible;
      ok &= res.exact();
      ok &= residual <= Tol::equality_nm;
      ok &= std::abs(res.residual_nm - residual) <= Tol::equality_nm;
      const double rel = (dist - o.distance_sq) / (1 + o.distance_sq);
      ok &= std::abs(rel) <= Tol::objective_rel;
      st.worst_equality_nm = std::max(st.worst_equality_nm, residual);
      st.worst_objective_rel = std::max(st.worst_objective_rel, std::abs(rel));
      if (res.status == TensionStatus::kAtBound) ++st.at_bound;
    } else if (o.residual_nm > Tol::infeasible_above) {
      // Clearly infeasible: flagged fallback, residual no worse than the oracle's best.
      ++st.infeasible;
      ok &= res.status == TensionStatus::kInfeasible;
      ok &= residual <= o.residual_nm + Tol::residual_nm;
      st.worst_residual_excess = std::max(st.worst_residual_excess, residual - o.residual_nm);
    } else {
      ++st.borderline;  // on the polygon's edge within round-off: either answer is right
      ok &= residual <= o.residual_nm + Tol::residual_nm;
    }
    if (!ok) {
      ++failures;
      ADD_FAILURE() << "problem " << k << " (kind " << pd.kind << "): status "
                    << to_string(res.status) << ", residual " << residual << " (oracle "
                    << o.residual_nm << "), |T-Tm|^2 " << dist << " (oracle " << o.distance_sq
                    << ")\nT = " << t.transpose() << "\noracle T = " << o.tensions_n.transpose()
                    << "\nA =\n"
                    << ad << "\ntau = " << taud.transpose() << "\nmin = " << lo.transpose()
                    << "\nmax = " << hi.transpose();
    }
  }
  return st;
}

}  // namespace rlc::test
