// Bounded tension distribution: optimality against the enumeration oracle
// (a smaller sample here; 100 000 problems in test_oracle.cpp), degenerate
// geometry, invalid input, allocation-free real-time calls.
#include "oracle_check.hpp"

#include <rlc/cable/cable.hpp>
#include <rlc/trajectory/trajectory.hpp>

#include "alloc_counter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace {

using rlc::BoundedTensionSolver;
using rlc::TensionStatus;

static_assert(rlc::TensionSolver<BoundedTensionSolver<double>, double, 6>);
static_assert(rlc::TensionSolver<BoundedTensionSolver<float>, float, 6>);
static_assert(rlc::TensionSolver<BoundedTensionSolver<double, 8>, double, 8>);

TEST(Bounded, MatchesEnumerationOracleDouble) {
  const auto st = rlc::test::run_oracle_comparison<double>(2024, 800);
  EXPECT_GT(st.feasible, 160);
  EXPECT_GT(st.infeasible, 100);
  EXPECT_GT(st.at_bound, 50);
  RecordProperty("worst_equality_nm", std::to_string(st.worst_equality_nm));
}

TEST(Bounded, MatchesEnumerationOracleFloat) {
  const auto st = rlc::test::run_oracle_comparison<float>(77, 500);
  EXPECT_GT(st.feasible, 100);
  EXPECT_GT(st.infeasible, 50);
}

// The solvers are generic in the rope count: 4 and 8 ropes against the oracle.
template <int R>
void check_rope_count(unsigned seed, int count) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const BoundedTensionSolver<double, R> solver(rlc::TensionLimits<double, R>::common(10, 400));
  int exact = 0, infeasible = 0;
  for (int k = 0; k < count; ++k) {
    Eigen::Matrix<double, 2, R> a;
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < R; ++j) a(i, j) = 0.6 * u(rng);
    const Eigen::Vector2d tau(150 * u(rng), 150 * u(rng));
    const auto res = solver.solve(a, tau);
    const auto o = rlc::test::enumerate_oracle<double, R>(a, tau, solver.limits().min_n,
                                                          solver.limits().max_n);
    ASSERT_GE((res.tensions_n - solver.limits().min_n).minCoeff(), 0.0);
    ASSERT_GE((solver.limits().max_n - res.tensions_n).minCoeff(), 0.0);
    if (o.residual_nm < 1e-10) {
      ++exact;
      EXPECT_TRUE(res.exact()) << k;
      EXPECT_LE(res.residual_nm, 1e-9);
      EXPECT_NEAR((res.tensions_n - solver.limits().mid_n()).squaredNorm(), o.distance_sq,
                  1e-8 * (1 + o.distance_sq));
    } else if (o.residual_nm > 1e-6) {
      ++infeasible;
      EXPECT_EQ(res.status, TensionStatus::kInfeasible) << k;
      EXPECT_LE(res.residual_nm, o.residual_nm + 1e-8);
    }
  }
  EXPECT_GT(exact, count / 10);
  EXPECT_GT(infeasible, count / 10);
}

TEST(Bounded, GenericInTheRopeCount) {
  check_rope_count<4>(3, 300);
  check_rope_count<8>(4, 40);
}

template <typename T>
class BoundedTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(BoundedTyped, Scalars);

// KKT: the torque of the mid tensions is reached with T = T_m exactly.
TYPED_TEST(BoundedTyped, TorqueOfMidTensionsGivesMidTensions) {
  using S = TypeParam;
  const auto g = rlc::RopeGeometry<S>::default_for(S(0.429), S(0.431), S(0.93));
  const BoundedTensionSolver<S> solver;
  const auto a = rlc::structure_matrix(g, Eigen::Matrix<S, 2, 1>(S(0.1), S(0.4)));
  const auto mid = solver.limits().mid_n();
  const auto res = solver.solve(a, a * mid);
  EXPECT_EQ(res.status, TensionStatus::kOk);
  EXPECT_LE((res.tensions_n - mid).cwiseAbs().maxCoeff(), S(1e-3));
}

// Degenerate geometry: rank-deficient A′ gives kDegenerate, bounded finite
// tensions, and the smallest residual the bounds allow (oracle).
TYPED_TEST(BoundedTyped, DegenerateGeometryGivesStatusNeverNaN) {
  using S = TypeParam;
  using V2 = Eigen::Matrix<S, 2, 1>;
  const BoundedTensionSolver<S> solver;
  const auto base = rlc::RopeGeometry<S>::default_for(S(0.429), S(0.431), S(0.93));

  // (1) All six ropes on the thigh: the knee row of A′ is zero.
  auto thigh_only = base;
  for (auto& r : thigh_only.ropes) {
    if (r.segment == rlc::LegSegment::kShank) {
      r.segment = rlc::LegSegment::kThigh;
      r.along_m = S(0.7) * base.thigh_length_m;
      r.anchor_m.y() = -r.along_m;
    }
  }
  thigh_only.validate();
  // (2) All ropes pull on one shank point along one horizontal line: every
  // column of A′ is ± the same vector at q = 0 (parallel ropes).
  auto parallel = base;
  for (auto& r : parallel.ropes) {
    r.segment = rlc::LegSegment::kShank;
    r.along_m = S(0.2);
    r.across_m = 0;
    r.anchor_m.y() = -base.thigh_length_m - S(0.2);
  }
  parallel.validate();

  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 200; ++k) {
    const bool first = k % 2 == 0;
    const V2 q = first ? V2(S(0.4 * u(rng)), S(0.5 + 0.5 * u(rng))) : V2::Zero();
    const auto a = rlc::structure_matrix(first ? thigh_only : parallel, q);
    const V2 tau(S(80 * u(rng)), S(30 * u(rng)));
    const auto res = solver.solve(a, tau);
    EXPECT_EQ(res.status, TensionStatus::kDegenerate);
    ASSERT_TRUE(res.tensions_n.allFinite());
    ASSERT_TRUE(std::isfinite(res.residual_nm));
    EXPECT_GE((res.tensions_n - solver.limits().min_n).minCoeff(), S(0));
    EXPECT_GE((solver.limits().max_n - res.tensions_n).minCoeff(), S(0));
    const auto o = rlc::test::enumerate_oracle<S, 6, double>(a, tau, solver.limits().min_n,
                                                             solver.limits().max_n);
    const double tol = std::is_same_v<S, float> ? 1e-2 : 1e-8;
    EXPECT_LE(static_cast<double>(res.residual_nm), o.residual_nm + tol) << k;
  }
  // A′ = 0: nothing can be done; mid tensions, residual ‖τ‖.
  const auto res0 = solver.solve(Eigen::Matrix<S, 2, 6>::Zero(), V2(3, 4));
  EXPECT_EQ(res0.status, TensionStatus::kDegenerate);
  EXPECT_TRUE(res0.tensions_n.isApprox(solver.limits().mid_n()));
  EXPECT_NEAR(res0.residual_nm, S(5), S(1e-5));
}

TYPED_TEST(BoundedTyped, InvalidInputGivesMinimumTensions) {
  using S = TypeParam;
  using V2 = Eigen::Matrix<S, 2, 1>;
  rlc::TensionLimits<S> lim = rlc::TensionLimits<S>::common(S(15), S(380));
  lim.min_n[2] = S(25);
  const BoundedTensionSolver<S> solver(lim);
  const auto a = rlc::structure_matrix(
      rlc::RopeGeometry<S>::default_for(S(0.429), S(0.431), S(0.93)), V2::Zero());
  const S nan = std::numeric_limits<S>::quiet_NaN(), inf = std::numeric_limits<S>::infinity();
  for (const auto& tau : {V2(nan, 0), V2(0, inf), V2(-inf, nan)}) {
    const auto res = solver.solve(a, tau);
    EXPECT_EQ(res.status, TensionStatus::kInvalidInput);
    EXPECT_EQ(res.tensions_n, lim.min_n);
  }
  Eigen::Matrix<S, 2, 6> bad = a;
  bad(0, 5) = nan;
  const auto res = solver.solve(bad, V2(10, 5));
  EXPECT_EQ(res.status, TensionStatus::kInvalidInput);
  EXPECT_EQ(res.tensions_n, lim.min_n);
  EXPECT_TRUE(res.achieved_torque_nm.allFinite());
}

// The design target: with the default patient and gait, every torque in the box
// |τ_hip| ≤ 60 N·m, |τ_knee| ≤ 25 N·m has exact bounded tensions, with margin.
TYPED_TEST(BoundedTyped, DefaultGeometryCoversTheGaitTorqueBox) {
  using S = TypeParam;
  using V2 = Eigen::Matrix<S, 2, 1>;
  const auto g = rlc::RopeGeometry<S>::default_for(S(0.429), S(0.431), S(0.530 * 1.75));
  const auto gait = rlc::presets::paper_gait<S>();
  const BoundedTensionSolver<S> solver;
  const rlc::PseudoInverseTensionSolver<S> pinv;
  S min_margin = 1e9, min_t = 1e9, max_t = 0, pinv_min = 1e9;
  int worst_cond_count = 0;
  for (int k = 0; k < 300; ++k) {
    const V2 q = gait.at_phase(S(k) / S(300), S(1)).position;
    const auto a = rlc::structure_matrix(g, q);
    // Conditioning: σ_max/σ_min of A′ from the 2×2 Gram matrix.
    const Eigen::Matrix<double, 2, 2> gram =
        (a.template cast<double>() * a.template cast<double>().transpose());
    const double tr = gram.trace(), det = gram.determinant();
    const double l1 = tr / 2 + std::sqrt(tr * tr / 4 - det), l2 = det / l1;
    worst_cond_count += std::sqrt(l1 / l2) > 6.5;
    for (int corner = 0; corner < 9; ++corner) {
      const V2 tau(S(60 * (corner % 3 - 1)), S(25 * (corner / 3 - 1)));
      const auto res = solver.solve(a, tau);
      ASSERT_TRUE(res.exact()) << "phase " << k / 300.0 << " tau " << tau.transpose();
      EXPECT_LE(res.residual_nm, S(std::is_same_v<S, float> ? 1e-2 : 1e-9));
      min_t = std::min(min_t, res.tensions_n.minCoeff());
      max_t = std::max(max_t, res.tensions_n.maxCoeff());
      min_margin = std::min(min_margin, rlc::torque_margin_nm(a, solver.limits(), tau));
      pinv_min = std::min(pinv_min, pinv.solve(a, tau).tensions_n.minCoeff());
    }
  }
  EXPECT_EQ(worst_cond_count, 0);
  EXPECT_GT(min_margin, S(30));  // the default_for documentation promises > 30 N·m
  EXPECT_GE(min_t, S(10));
  EXPECT_LE(max_t, S(400));
  EXPECT_LT(pinv_min, S(0));  // the paper's pseudo-inverse would push
}

// The real-time calls never allocate.
TYPED_TEST(BoundedTyped, RealTimeCallsDoNotAllocate) {
  using S = TypeParam;
  using V2 = Eigen::Matrix<S, 2, 1>;
  const auto g = rlc::RopeGeometry<S>::default_for(S(0.429), S(0.431), S(0.93));
  const BoundedTensionSolver<S> solver;
  const rlc::PseudoInverseTensionSolver<S> pinv;
  std::vector<rlc::FeasibilitySample<S>> samples(50);
  for (int k = 0; k < 50; ++k) {
    samples[k].q_rad = V2(S(0.01 * k - 0.3), S(0.02 * k));
    samples[k].tau_nm = V2(S(4 * k - 100), S(30 - k));
  }
  samples[7].tau_nm = V2(S(900), S(0));                           // infeasible: fallback path
  samples[8].q_rad = V2(std::numeric_limits<S>::quiet_NaN(), 0);  // invalid input path
  S sink = 0;
  rlc::RopeState<S, 6> st;
  rlc::test::AllocationCounter counter;
  for (const auto& s : samples) {
    const auto a = rlc::structure_matrix(g, s.q_rad);
    rlc::evaluate_ropes(g, s.q_rad, st);
    sink += rlc::rope_lengths(g, s.q_rad).sum() + rlc::rope_attachment_points(g, s.q_rad).sum();
    sink += solver.solve(a, s.tau_nm).residual_nm;
    sink += pinv.solve(a, s.tau_nm).tensions_n.sum();
    sink += solver.solve(Eigen::Matrix<S, 2, 6>::Zero(), s.tau_nm).tensions_n.sum();  // degenerate
    sink += rlc::torque_margin_nm(a, solver.limits(), s.tau_nm);
  }
  const auto rep = rlc::check_feasibility(
      g, solver, std::span<const rlc::FeasibilitySample<S>>(samples.data(), samples.size()));
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_FALSE(rep.feasible);
  volatile S keep = sink;  // keep the calls alive
  (void)keep;
}

}  // namespace

namespace {

// Per-rope reference tensions and a pinned rope (T_min = T_max): the optimum
// of min ‖T − T_ref‖ against the enumeration oracle (measured from the same
// T_ref); the pinned rope never moves; τ = A′T_ref gives T = T_ref.
TEST(Bounded, PerRopeReferenceAndPinnedRopeMatchTheOracle) {
  const auto g = rlc::RopeGeometry<double>::default_for(0.429, 0.431, 0.93);
  rlc::TensionLimits<double> lim;
  lim.min_n << 10, 10, 80, 10, 20, 10;
  lim.max_n << 400, 400, 80, 350, 400, 400;  // rope 2 pinned at 80 N
  lim.reference_n = Eigen::Matrix<double, 6, 1>::Zero();
  *lim.reference_n << 50, 30, 80, 45, 20, 60;  // rope 4: T_ref on its lower bound
  const BoundedTensionSolver<double> solver(lim);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(-1, 1);
  int exact = 0, infeasible = 0;
  for (int k = 0; k < 150; ++k) {
    const Eigen::Vector2d q(0.35 * u(rng), 0.5 + 0.5 * u(rng));
    const auto a = rlc::structure_matrix(g, q);
    const Eigen::Vector2d tau(130 * u(rng), 60 * u(rng));
    const auto res = solver.solve(a, tau);
    EXPECT_EQ(res.tensions_n[2], 80.0) << k;
    ASSERT_GE((res.tensions_n - lim.min_n).minCoeff(), 0.0);
    ASSERT_GE((lim.max_n - res.tensions_n).minCoeff(), 0.0);
    const auto ref = lim.reference();
    const auto o =
        rlc::test::enumerate_oracle<double, 6>(a, tau, lim.min_n, lim.max_n, 1e-13, &ref);
    if (o.residual_nm < 1e-10) {
      ++exact;
      EXPECT_TRUE(res.exact()) << k;
      EXPECT_EQ(res.status, TensionStatus::kAtBound) << k;  // the pinned rope sits on its bound
      EXPECT_LE(res.residual_nm, 1e-9) << k;
      EXPECT_LE((res.tensions_n - ref).squaredNorm(), o.distance_sq * (1 + 1e-9) + 1e-9) << k;
    } else if (o.residual_nm > 1e-6) {
      ++infeasible;
      EXPECT_EQ(res.status, TensionStatus::kInfeasible) << k;
      EXPECT_LE(res.residual_nm, o.residual_nm + 1e-8) << k;
    }
    // The reference torque is met by the reference tensions.
    const auto at_ref = solver.solve(a, a * ref);
    EXPECT_TRUE(at_ref.exact());
    EXPECT_LE((at_ref.tensions_n - ref).cwiseAbs().maxCoeff(), 1e-9) << k;
  }
  EXPECT_GT(exact, 50);
  EXPECT_GT(infeasible, 15);
}

// The pre-check of the header: τ clearly outside the torque polygon goes
// straight to the minimum-residual fallback (no active-set step, the exact
// distance); τ on the polygon's boundary, within round-off outside it or just
// inside stays exact. Vertex v of the polygon in direction n: T_i at its upper
// bound where a_iᵀn > 0, else at its lower; then dist(v + d·n, polygon) = d.
TEST(Bounded, ClearlyInfeasibleSkipsTheActiveSetSteps) {
  const auto g = rlc::RopeGeometry<double>::default_for(0.429, 0.431, 0.93);
  rlc::TensionLimits<double> pinned = rlc::TensionLimits<double>::common();
  pinned.min_n[3] = pinned.max_n[3] = 120;
  for (const auto& lim : {rlc::TensionLimits<double>::common(), pinned}) {
    const BoundedTensionSolver<double> solver(lim);
    for (const double hip : {-0.3, 0.0, 0.2}) {
      const auto a = rlc::structure_matrix(g, Eigen::Vector2d(hip, 0.4 - hip));
      for (int k = 0; k < 36; ++k) {
        const Eigen::Vector2d n(std::cos(0.1745 * k + 0.01), std::sin(0.1745 * k + 0.01));
        Eigen::Matrix<double, 6, 1> corner;
        for (int i = 0; i < 6; ++i) corner[i] = a.col(i).dot(n) > 0 ? lim.max_n[i] : lim.min_n[i];
        const Eigen::Vector2d vertex = a * corner;
        for (const double d : {1e-6, 1e-3, 1.0, 30.0}) {
          const auto res = solver.solve(a, vertex + d * n);
          EXPECT_EQ(res.status, TensionStatus::kInfeasible) << k << " " << d;
          EXPECT_EQ(res.iterations, 0) << k << " " << d;
          EXPECT_NEAR(res.residual_nm, d, 1e-9) << k << " " << d;
        }
        const Eigen::Vector2d inward = (a * lim.mid_n() - vertex).normalized();  // to the centre
        for (const Eigen::Vector2d& tau : {vertex, Eigen::Vector2d(vertex + 1e-13 * n),
                                           Eigen::Vector2d(vertex + 1e-9 * inward)}) {
          const auto res = solver.solve(a, tau);
          EXPECT_TRUE(res.exact()) << k;
          EXPECT_LE(res.residual_nm, 1e-9) << k;
        }
      }
    }
  }
}

// Nearly rank-1 A′ with τ reachable: exact (no preload fallback in the loop).
TEST(Bounded, DegenerateButReachableIsExact) {
  const BoundedTensionSolver<double> solver;
  Eigen::Matrix<double, 2, 6> a;
  a << 0.2, 0.4, -0.2, -0.4, 0.7, -0.7, 0, 0, 0, 0, 0, 0;  // knee row zero: rank 1
  const auto mid = solver.limits().mid_n();
  Eigen::Matrix<double, 6, 1> t = mid;
  t[1] = 300;
  const auto res = solver.solve(a, a * t);
  EXPECT_EQ(res.status, TensionStatus::kDegenerate);
  EXPECT_TRUE(res.exact());
  EXPECT_LE(res.residual_nm, 1e-12);
  const auto out = solver.solve(a, Eigen::Vector2d(0, 1));  // knee torque unreachable
  EXPECT_EQ(out.status, TensionStatus::kDegenerate);
  EXPECT_FALSE(out.exact());
  EXPECT_NEAR(out.residual_nm, 1.0, 1e-12);
}

}  // namespace
