// The paper's T = A′⁺τ (eq. 22) against Eigen's CompleteOrthogonalDecomposition.
#include <rlc/cable/cable.hpp>
#include <rlc/core/math.hpp>

#include <gtest/gtest.h>
#include <Eigen/QR>

#include <random>

namespace {

template <typename T>
class PinvTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(PinvTyped, Scalars);

static_assert(rlc::TensionSolver<rlc::PseudoInverseTensionSolver<double>, double, 6>);
static_assert(rlc::TensionSolver<rlc::PseudoInverseTensionSolver<float>, float, 6>);
static_assert(rlc::TensionSolver<rlc::PseudoInverseTensionSolver<double, 4>, double, 4>);

TYPED_TEST(PinvTyped, MatchesCompleteOrthogonalDecomposition) {
  using S = TypeParam;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1), hip(-30, 120), knee(0, 120);
  const auto g = rlc::RopeGeometry<double>::default_for(0.429, 0.431, 0.93);
  const rlc::PseudoInverseTensionSolver<S> solver;
  const double tol = std::is_same_v<S, float> ? 2e-3 : 1e-10;
  for (int k = 0; k < 2000; ++k) {
    Eigen::Matrix<double, 2, 6> ad;
    if (k % 2 == 0) {
      ad = rlc::structure_matrix(
          g, Eigen::Vector2d(rlc::deg_to_rad(hip(rng)), rlc::deg_to_rad(knee(rng))));
    } else {
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 6; ++j) ad(i, j) = u(rng);
    }
    const Eigen::Vector2d taud(100 * u(rng), 40 * u(rng));
    const Eigen::Matrix<S, 2, 6> a = ad.cast<S>();
    const Eigen::Matrix<S, 2, 1> tau = taud.cast<S>();
    // Reference in double from the same rounded data.
    const Eigen::Matrix<double, 2, 6> ar = a.template cast<double>();
    const Eigen::Vector2d tr = tau.template cast<double>();
    const Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix<double, 2, 6>> cod(ar);
    ASSERT_EQ(cod.rank(), 2);
    const Eigen::Matrix<double, 6, 1> ref = cod.solve(tr);
    const Eigen::Matrix<double, 6, 1> ref2 = cod.pseudoInverse() * tr;
    const auto res = solver.solve(a, tau);
    EXPECT_EQ(res.status, rlc::TensionStatus::kOk);
    const double scale = 1 + ref.norm();
    EXPECT_LE((res.tensions_n.template cast<double>() - ref).norm(), tol * scale) << k;
    EXPECT_LE((ref2 - ref).norm(), 1e-9 * scale);
    EXPECT_LE(res.residual_nm, S(tol * scale));
  }
}

TYPED_TEST(PinvTyped, RankDeficientMatchesCodAndFlagsDegenerate) {
  using S = TypeParam;
  using M = Eigen::Matrix<S, 2, 6>;
  const rlc::PseudoInverseTensionSolver<S> solver;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 300; ++k) {
    M a;
    Eigen::Matrix<S, 1, 6> row;
    for (int j = 0; j < 6; ++j) row[j] = S(u(rng));
    const int type = k % 3;
    if (type == 0) a << row, Eigen::Matrix<S, 1, 6>::Zero();  // all ropes on the thigh
    if (type == 1) a << row, S(-0.5) * row;                   // proportional rows
    if (type == 2) a << Eigen::Matrix<S, 1, 6>::Zero(), row;
    const Eigen::Matrix<S, 2, 1> tau(S(50 * u(rng)), S(20 * u(rng)));
    const auto res = solver.solve(a, tau);
    EXPECT_EQ(res.status, rlc::TensionStatus::kDegenerate);
    ASSERT_TRUE(res.tensions_n.allFinite());
    const Eigen::Matrix<double, 2, 6> ad = a.template cast<double>();
    Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix<double, 2, 6>> cod;
    cod.setThreshold(1e-6);
    cod.compute(ad);
    ASSERT_EQ(cod.rank(), 1);
    const Eigen::Matrix<double, 6, 1> ref = cod.pseudoInverse() * tau.template cast<double>();
    const double tol = std::is_same_v<S, float> ? 1e-3 : 1e-10;
    EXPECT_LE((res.tensions_n.template cast<double>() - ref).norm(), tol * (1 + ref.norm()));
  }
  // A′ = 0: zero tensions, residual = ‖τ‖.
  const auto zero = solver.solve(M::Zero(), Eigen::Matrix<S, 2, 1>(3, 4));
  EXPECT_EQ(zero.status, rlc::TensionStatus::kDegenerate);
  EXPECT_TRUE(zero.tensions_n.isZero(0));
  EXPECT_NEAR(zero.residual_nm, S(5), S(1e-5));
}

TYPED_TEST(PinvTyped, InvalidInputGivesSafeTensions) {
  using S = TypeParam;
  const rlc::PseudoInverseTensionSolver<S> solver(S(12));
  const auto a =
      rlc::structure_matrix(rlc::RopeGeometry<S>::default_for(S(0.429), S(0.431), S(0.93)),
                            Eigen::Matrix<S, 2, 1>::Zero());
  const auto r1 = solver.solve(a, Eigen::Matrix<S, 2, 1>(std::numeric_limits<S>::quiet_NaN(), 0));
  EXPECT_EQ(r1.status, rlc::TensionStatus::kInvalidInput);
  EXPECT_TRUE((r1.tensions_n.array() == S(12)).all());
  Eigen::Matrix<S, 2, 6> bad = a;
  bad(1, 3) = std::numeric_limits<S>::infinity();
  const auto r2 = solver.solve(bad, Eigen::Matrix<S, 2, 1>(10, 5));
  EXPECT_EQ(r2.status, rlc::TensionStatus::kInvalidInput);
  EXPECT_TRUE((r2.tensions_n.array() == S(12)).all());
}

// The paper's solution can ask a rope to push — why the bounded solver exists.
TEST(Pinv, CanReturnNegativeTensionsAtGaitTorques) {
  const auto g = rlc::RopeGeometry<double>::default_for(0.429, 0.431, 0.93);
  const auto a = rlc::structure_matrix(g, Eigen::Vector2d(0.1, 0.5));
  const auto res = rlc::PseudoInverseTensionSolver<double>().solve(a, Eigen::Vector2d(40, -10));
  EXPECT_EQ(res.status, rlc::TensionStatus::kOk);
  EXPECT_LT(res.tensions_n.minCoeff(), 0);
  EXPECT_LT(res.residual_nm, 1e-12);
}

}  // namespace
