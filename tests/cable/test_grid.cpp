// The bounded solver near every edge and vertex of the torque polygon.
//
// Grid: 1 000 postures over the gait's range of motion (hip −25…20°, knee
// −2…60°: the paper gait's hip −20…13°, knee 0…51° with slack) for the default
// geometry, and 1 000 more with every anchor moved by a fresh uniform ±10 cm;
// at each posture τ on every vertex and every edge midpoint of the torque
// polygon and 1e-12, 1e-9, 1e-6, 1e-3, 1 N·m inside and outside each (along
// the edge normal, or the vertex's outer bisector). Then the same for nearly
// rank-1 A′ (knee moment arms scaled to 1e-3 … 1e-9 m).
//
// Oracle, not the solver: the polygon is the convex hull of the 2^R corner
// torques A′T (T_i ∈ {T_min,i, T_max,i}), by Andrew's monotone chain
// (torque_hull.hpp); the minimum residual of an infeasible τ is its distance to that hull.
// A sub-sample is also checked against the enumeration oracle (oracle.hpp)
// for the optimum ‖T − T_ref‖.
//
// Time budget: the executable is built with -O2 even in Debug (CMakeLists), so
// the full grid (≈ 0.5 M solves) runs in the Debug and ASan suites alike; no
// sub-sampling of postures is needed.
#include "oracle.hpp"
#include "torque_hull.hpp"

#include <rlc/cable/cable.hpp>
#include <rlc/core/math.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

namespace {

using rlc::BoundedTensionSolver;
using rlc::TensionStatus;
using Mat = Eigen::Matrix<double, 2, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using V2 = Eigen::Vector2d;

using rlc::test::cross;
using rlc::test::torque_hull;

/// Distance of τ to the hull (0 inside).
double hull_distance(const std::vector<V2>& h, const V2& tau) {
  const std::size_t n = h.size();
  bool inside = n >= 3;
  double best = 1e300;
  for (std::size_t i = 0; i < n; ++i) {
    const V2 p = h[i], q = h[(i + 1) % n];
    if (cross(p, q, tau) < 0) inside = false;
    const V2 e = q - p;
    const double s =
        e.squaredNorm() > 0 ? std::clamp((tau - p).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0;
    best = std::min(best, (tau - p - s * e).norm());
  }
  return inside ? 0.0 : best;
}

struct GridStats {
  long cases{0}, feasible{0}, infeasible{0}, borderline{0}, oracle_checked{0};
  int max_iterations{0};
  long iteration_limit{0};
  double worst_feasible_residual{0}, worst_residual_excess{0}, worst_objective_rel{0};
};

/// Every grid τ at structure matrix `a`; `label` names the case in failures.
void check_polygon(const BoundedTensionSolver<double>& solver, const Mat& a, GridStats& st,
                   long& failures, const char* label, bool oracle_sample,
                   bool compare_objective = true) {
  const Vec6 lo = solver.limits().min_n, hi = solver.limits().max_n;
  const Vec6 ref = solver.limits().reference();
  const auto hull = torque_hull(a, lo, hi);
  const std::size_t n = hull.size();
  ASSERT_GE(n, 2u);
  static constexpr std::array<double, 6> kOffsets{0, 1e-12, 1e-9, 1e-6, 1e-3, 1};
  for (std::size_t k = 0; k < n; ++k) {
    const V2 p = hull[k], q = hull[(k + 1) % n], prev = hull[(k + n - 1) % n];
    const V2 e = (q - p).normalized(), e_prev = (p - prev).normalized();
    const V2 normal(e.y(), -e.x()), normal_prev(e_prev.y(), -e_prev.x());  // outward (CCW)
    V2 bisector = normal + normal_prev;
    bisector = bisector.norm() > 1e-12 ? V2(bisector.normalized()) : normal;
    for (int where = 0; where < 2; ++where) {  // 0: vertex p, 1: midpoint of edge pq
      const V2 base = where == 0 ? p : V2((p + q) / 2);
      const V2 dir = where == 0 ? bisector : normal;
      for (double off : kOffsets) {
        for (int sgn = (off == 0 ? 1 : -1); sgn <= 1; sgn += 2) {
          const V2 tau = base + sgn * off * dir;
          const auto res = solver.solve(a, tau);
          ++st.cases;
          const double residual = (a * res.tensions_n - tau).norm();
          const double dist = hull_distance(hull, tau);
          bool ok = res.tensions_n.allFinite() && (res.tensions_n - lo).minCoeff() >= 0 &&
                    (hi - res.tensions_n).minCoeff() >= 0;
          ok &= res.iterations >= 0 &&
                res.iterations <= BoundedTensionSolver<double>::kIterationBound;
          ok &= res.status != TensionStatus::kIterationLimit;
          st.iteration_limit += res.status == TensionStatus::kIterationLimit;
          st.max_iterations = std::max(st.max_iterations, res.iterations);
          ok &= std::abs(residual - res.residual_nm) <= 1e-12 * (1 + residual);
          // The hull oracle's own round-off (corner torques of ~1e2 N·m).
          const double oracle_tol = 1e-11;
          if (dist <= oracle_tol) {
            ++st.feasible;
            ok &= res.exact() && rlc::exact(res.status) && residual <= 1e-9;
            st.worst_feasible_residual = std::max(st.worst_feasible_residual, residual);
          } else if (dist > 1e-9) {
            ++st.infeasible;
            ok &= res.status == TensionStatus::kInfeasible && !res.exact();
            ok &= residual <= dist + 1e-9 && residual >= dist - 1e-9;
            st.worst_residual_excess = std::max(st.worst_residual_excess, residual - dist);
          } else {
            ++st.borderline;  // 1e-11 … 1e-9 outside: exact to 1e-9 or flagged, never worse
            ok &= residual <= dist + 1e-9;
          }
          if (oracle_sample && (st.cases % 41 == 0)) {
            ++st.oracle_checked;
            const auto o =
                rlc::test::enumerate_oracle<double, 6, double>(a, tau, lo, hi, 1e-13, &ref);
            const double d2 = (res.tensions_n - ref).squaredNorm();
            ok &= residual <= o.residual_nm + 1e-9;
            if (compare_objective && dist <= oracle_tol && o.residual_nm <= 1e-9) {
              // One-sided: the solver's exact, in-bound T is never worse than the
              // best candidate the oracle finds (its normal-equation solves lose
              // candidates on ill-conditioned free sets, never invent better ones).
              const double rel = (d2 - o.distance_sq) / (1 + o.distance_sq);
              st.worst_objective_rel = std::max(st.worst_objective_rel, rel);
              ok &= rel <= 1e-9;
            }
          }
          if (!ok && ++failures <= 10) {
            ADD_FAILURE() << label << ": " << (where == 0 ? "vertex " : "edge ") << k << " offset "
                          << sgn * off << " status " << rlc::to_string(res.status) << " residual "
                          << residual << " hull distance " << dist << " iterations "
                          << res.iterations << "\nA =\n"
                          << a << "\ntau = " << tau.transpose()
                          << "\nT = " << res.tensions_n.transpose();
          }
        }
      }
    }
  }
}

rlc::RopeGeometry<double> default_geometry() {
  return rlc::RopeGeometry<double>::default_for(0.429, 0.431, 0.93);
}

V2 gait_posture(int k) {  // 40 × 25 grid over the gait's range of motion (with slack)
  return {rlc::deg_to_rad(-25.0 + 45.0 * (k % 40) / 39.0),
          rlc::deg_to_rad(-2.0 + 62.0 * (k / 40) / 24.0)};
}

void report(const GridStats& st) {
  std::printf(
      "cases %ld: feasible %ld, infeasible %ld, borderline %ld; worst feasible |A'T - tau| %.3g "
      "N·m, worst infeasible residual - distance %.3g N·m, max iterations %d (bound %d), "
      "iteration_limit %ld, oracle-checked %ld (worst objective excess over the oracle, relative "
      "%.3g)\n",
      st.cases, st.feasible, st.infeasible, st.borderline, st.worst_feasible_residual,
      st.worst_residual_excess, st.max_iterations, BoundedTensionSolver<double>::kIterationBound,
      st.iteration_limit, st.oracle_checked, st.worst_objective_rel);
}

void run_grid(const BoundedTensionSolver<double>& solver, bool move_anchors, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  GridStats st;
  long failures = 0;
  for (int k = 0; k < 1000; ++k) {
    auto g = default_geometry();
    if (move_anchors) {
      for (auto& r : g.ropes) r.anchor_m += V2(u(rng), u(rng));
      g.validate();
    }
    check_polygon(solver, rlc::structure_matrix(g, gait_posture(k)), st, failures,
                  move_anchors ? "moved anchors" : "default geometry", true);
  }
  report(st);
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(st.iteration_limit, 0);
  EXPECT_GT(st.feasible, 60000);
  EXPECT_GT(st.infeasible, 35000);
}

TEST(BoundedGrid, DefaultGeometryEveryEdgeAndVertex) {
  run_grid(BoundedTensionSolver<double>{}, false, 1);
}

TEST(BoundedGrid, MovedAnchorsEveryEdgeAndVertex) {
  run_grid(BoundedTensionSolver<double>{}, true, 2);
}

// The patient reference (50 N) and per-rope bounds: the same grid properties.
TEST(BoundedGrid, ReferenceTensionAndPerRopeBounds) {
  rlc::TensionLimits<double> lim;
  lim.min_n << 10, 15, 10, 20, 5, 10;
  lim.max_n << 400, 380, 350, 400, 300, 400;
  lim.reference_n = Vec6::Zero();
  *lim.reference_n << 50, 40, 60, 20, 5, 400;  // two ropes with T_ref on a bound
  run_grid(BoundedTensionSolver<double>(lim), true, 3);
}

// Nearly rank-1 A′: the knee row scaled to moment arms of 1e-3 … 1e-9 m.
TEST(BoundedGrid, NearlyRankOneGeometries) {
  const BoundedTensionSolver<double> solver;
  GridStats st;
  long failures = 0;
  const auto g = default_geometry();
  for (int k = 0; k < 1000; ++k) {
    Mat a = rlc::structure_matrix(g, gait_posture(k));
    const double arm = std::pow(10.0, -3.0 - 6.0 * (k % 7) / 6.0);  // 1e-3 … 1e-9 m
    a.row(1) *= arm / a.row(1).cwiseAbs().maxCoeff();
    // The oracle checks the minimum residual only: with knee moment arms of
    // 1e-9 m its 1e-10 N·m residual ties allow 0.1 N of tension, so its
    // objective is no reference here.
    check_polygon(solver, a, st, failures, "nearly rank 1", k % 5 == 0, false);
  }
  report(st);
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(st.iteration_limit, 0);
  // The grid really has both kinds here too (a thin polygon could make every
  // "inside" point borderline and the test vacuous).
  EXPECT_GT(st.feasible, st.cases / 10);
  EXPECT_GT(st.infeasible, st.cases / 10);
  EXPECT_GT(st.oracle_checked, 0);
}

}  // namespace
