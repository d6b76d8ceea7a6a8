// Pott's improved closed-form solver: whenever it answers it is exact and in
// bounds; where no rope reaches a bound it equals the QP optimum; it refuses
// only feasible-or-not problems and never claims infeasible torques; pinned
// ropes and per-rope references; invalid input; no allocation.
#include "oracle.hpp"
#include "problems.hpp"

#include <rlc/cable/cable.hpp>

#include "alloc_counter.hpp"

#include <gtest/gtest.h>

#include <random>

namespace {

using rlc::ClosedFormTensionSolver;
using rlc::TensionStatus;

static_assert(rlc::TensionSolver<ClosedFormTensionSolver<double>, double, 6>);
static_assert(rlc::TensionSolver<ClosedFormTensionSolver<float>, float, 6>);
static_assert(rlc::TensionSolver<ClosedFormTensionSolver<double, 8>, double, 8>);
static_assert(rlc::TensionSolver<rlc::PseudoInverseTensionSolver<double>, double, 6>);
static_assert(rlc::TensionSolver<rlc::BoundedTensionSolver<double>, double, 6>);

TEST(ClosedForm, ExactWhenItAnswersAndNeverBetterThanTheOracle) {
  rlc::test::ProblemGenerator gen(99);
  int answered = 0, refused = 0, feasible = 0, same_as_qp = 0;
  for (int k = 0; k < 3000; ++k) {
    const auto pd = gen.next();
    rlc::TensionLimits<double> lim;
    lim.min_n = pd.min_n;
    lim.max_n = pd.max_n;
    const ClosedFormTensionSolver<double> cf(lim);
    const rlc::BoundedTensionSolver<double> qp(lim);
    const auto res = cf.solve(pd.a, pd.tau_nm);
    const auto opt = qp.solve(pd.a, pd.tau_nm);
    ASSERT_GE((res.tensions_n - lim.min_n).minCoeff(), 0.0) << k;
    ASSERT_GE((lim.max_n - res.tensions_n).minCoeff(), 0.0) << k;
    EXPECT_LE(res.iterations, res.exact() ? 4 : 5) << k;  // ≤ R − 2 fixed; R − 1 on refusal
    // The reported residual is the one of the tensions returned.
    EXPECT_NEAR(res.residual_nm, (pd.a * res.tensions_n - pd.tau_nm).norm(), 1e-9) << k;
    const auto o = rlc::test::enumerate_oracle<double, 6>(pd.a, pd.tau_nm, lim.min_n, lim.max_n);
    const bool is_feasible = o.residual_nm < 1e-10;
    feasible += is_feasible;
    if (res.exact()) {
      ++answered;
      EXPECT_TRUE(is_feasible || o.residual_nm < 1e-8) << k;  // never "exact" when infeasible
      EXPECT_LE(res.residual_nm, 1e-9) << k;
      // Never better than the QP optimum; equal to it when nothing sits at a bound.
      const double d_cf = (res.tensions_n - lim.mid_n()).squaredNorm();
      EXPECT_GE(d_cf, o.distance_sq * (1 - 1e-9) - 1e-9) << k;
      if (res.status == TensionStatus::kOk) {
        EXPECT_NEAR(d_cf, o.distance_sq, 1e-8 * (1 + o.distance_sq)) << k;
        ++same_as_qp;
      }
    } else {
      EXPECT_EQ(res.status, TensionStatus::kRefused) << k;
      ++refused;
      // Infeasible problems are refused; a refusal says nothing about feasibility.
      EXPECT_GE(res.residual_nm, o.residual_nm - 1e-9) << k;
    }
    if (!is_feasible && o.residual_nm > 1e-8) {
      EXPECT_FALSE(res.exact()) << k;
    }
    if (res.exact()) {
      EXPECT_TRUE(opt.exact()) << k;  // the QP succeeds wherever it does
    }
  }
  EXPECT_GT(answered, 600);
  EXPECT_GT(refused, 300);
  EXPECT_GT(same_as_qp, 300);
  EXPECT_LT(answered, feasible + 1);
}

template <typename T>
class ClosedFormTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(ClosedFormTyped, Scalars);

// Per-rope references and a pinned rope: the reference torque gives T = T_ref,
// the pinned rope keeps its tension whatever τ.
TYPED_TEST(ClosedFormTyped, ReferenceAndPinnedRope) {
  using S = TypeParam;
  using V2 = Eigen::Matrix<S, 2, 1>;
  const auto g = rlc::RopeGeometry<S>::default_for(S(0.429), S(0.431), S(0.93));
  rlc::TensionLimits<S> lim;
  lim.min_n[2] = lim.max_n[2] = S(80);  // pinned
  lim.reference_n = Eigen::Matrix<S, 6, 1>::Zero();
  *lim.reference_n << S(40), S(50), S(80), S(60), S(30), S(35);
  const ClosedFormTensionSolver<S> cf(lim);
  const rlc::BoundedTensionSolver<S> qp(lim);
  const auto a = rlc::structure_matrix(g, V2(S(0.1), S(0.4)));
  const auto at_ref = cf.solve(a, a * *lim.reference_n);
  EXPECT_TRUE(at_ref.exact());
  EXPECT_LE((at_ref.tensions_n - *lim.reference_n).cwiseAbs().maxCoeff(), S(1e-3));
  const S tol = S(std::is_same_v<S, float> ? 1e-3 : 1e-9);
  int exact = 0;
  for (const V2& tau : {V2(S(20), S(5)), V2(S(-15), S(8)), V2(S(3), S(-10))}) {
    const auto res = cf.solve(a, tau);
    const auto opt = qp.solve(a, tau);
    EXPECT_EQ(res.tensions_n[2], S(80));
    EXPECT_EQ(opt.tensions_n[2], S(80));
    ASSERT_TRUE(opt.exact());
    if (res.exact()) {
      ++exact;
      EXPECT_LE(res.residual_nm, tol);
      // Never closer to T_ref than the QP optimum (the QP minimises exactly that).
      const S d_cf = (res.tensions_n - *lim.reference_n).squaredNorm();
      const S d_qp = (opt.tensions_n - *lim.reference_n).squaredNorm();
      EXPECT_GE(d_cf, d_qp * (S(1) - tol) - tol);
    }
  }
  EXPECT_GE(exact, 1) << "the closed form answered none of the three torques";
}

TYPED_TEST(ClosedFormTyped, InvalidInputAndNoAllocation) {
  using S = TypeParam;
  using V2 = Eigen::Matrix<S, 2, 1>;
  const ClosedFormTensionSolver<S> cf;
  const auto g = rlc::RopeGeometry<S>::default_for(S(0.429), S(0.431), S(0.93));
  const auto a = rlc::structure_matrix(g, V2::Zero());
  const auto bad = cf.solve(a, V2(std::numeric_limits<S>::quiet_NaN(), 0));
  EXPECT_EQ(bad.status, TensionStatus::kInvalidInput);
  EXPECT_EQ(bad.tensions_n, cf.limits().min_n);
  const auto zero = cf.solve(Eigen::Matrix<S, 2, 6>::Zero(), V2(1, 1));
  EXPECT_EQ(zero.status, TensionStatus::kDegenerate);
  EXPECT_FALSE(zero.exact());
  S sink = 0;
  rlc::test::AllocationCounter counter;
  for (int k = 0; k < 50; ++k)
    sink += cf.solve(a, V2(S(6 * k - 150), S(40 - 2 * k))).tensions_n.sum();
  EXPECT_EQ(counter.count(), 0u);
  volatile S keep = sink;
  (void)keep;
}

}  // namespace
