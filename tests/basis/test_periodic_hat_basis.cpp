#include <gtest/gtest.h>

#include <rlc/basis/basis.hpp>

#include "alloc_counter.hpp"

#include <cmath>
#include <random>
#include <vector>

namespace {

// The paper's eqs. (15)–(17) written out literally, with T = 1 (time = phase):
// β_j = N t − j; ξ_0 = 1 − β_0 on [0,1), 1 + β_0 − N on [N−1, N); ξ_j = 1 − β_j on
// [0,1), 1 + β_j on [−1, 0). t must lie in [0, 1).
double paper_xi(int j, int n, double t) {
  const double beta = n * t - j;
  if (j == 0) {
    if (0 <= beta && beta < 1) return 1 - beta;
    if (n - 1 <= beta && beta < n) return 1 + beta - n;
    return 0;
  }
  if (0 <= beta && beta < 1) return 1 - beta;
  if (-1 <= beta && beta < 0) return 1 + beta;
  return 0;
}

template <typename T>
class HatTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(HatTyped, Scalars);

constexpr int kSizes[] = {1, 2, 3, 20, 1000};

TYPED_TEST(HatTyped, SparseDenseAndPaperEquationsAgree) {
  using S = TypeParam;
  const double tol = std::is_same_v<S, float> ? 2e-4 : 1e-12;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> phase(0.0, 1.0);
  for (int n : kSizes) {
    const rlc::PeriodicHatBasis<S> basis(n);
    for (int k = 0; k < 500; ++k) {
      const double phi = phase(rng);
      const auto dense = basis.dense(static_cast<S>(phi));
      const auto a = basis.active(static_cast<S>(phi));
      Eigen::Matrix<S, -1, 1> from_sparse = Eigen::Matrix<S, -1, 1>::Zero(n);
      from_sparse[a.index[0]] += a.weight[0];
      from_sparse[a.index[1]] += a.weight[1];
      EXPECT_EQ(dense, from_sparse);
      if (n >= 3) {  // the paper's cases assume distinct neighbours
        for (int j = 0; j < n; ++j)
          ASSERT_NEAR(dense[j], paper_xi(j, n, static_cast<S>(phi)), tol) << n << " " << j << " " << phi;
      }
    }
  }
}

TYPED_TEST(HatTyped, PartitionOfUnityNonNegativeAtMostTwoActive) {
  using S = TypeParam;
  const double tol = std::is_same_v<S, float> ? 1e-6 : 1e-14;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> phase(-3.0, 3.0);
  for (int n : kSizes) {
    const rlc::PeriodicHatBasis<S> basis(n);
    for (int k = 0; k < 1000; ++k) {
      const auto v = basis.dense(static_cast<S>(phase(rng)));
      EXPECT_NEAR(v.sum(), 1.0, tol);
      EXPECT_GE(v.minCoeff(), S(0));
      EXPECT_LE((v.array() > S(0)).count(), 2);
    }
  }
}

TEST(HatBasis, NodesPeriodicityAndContinuity) {
  for (int n : kSizes) {
    const rlc::PeriodicHatBasis<double> basis(n);
    const double h = 1.0 / n;
    for (int j = 0; j < n; ++j) {
      const double node = j * h;
      EXPECT_NEAR(basis.value(j, node), 1.0, 1e-12) << n << " " << j;
      if (n >= 2) {
        EXPECT_NEAR(basis.value((j + 1) % n, node), 0.0, 1e-12);
      }
      // Periodic: the same values one and several periods away.
      EXPECT_NEAR(basis.value(j, node + 1.0), 1.0, 1e-9);
      EXPECT_NEAR(basis.value(j, node - 3.0), 1.0, 1e-9);
      // Continuous at the node: both sides approach 1 with slope N.
      const double d = 1e-7 * h;
      if (n >= 2) {
        EXPECT_NEAR(basis.value(j, node + d), 1.0 - n * d, 1e-9);
        EXPECT_NEAR(basis.value(j, node - d), 1.0 - n * d, 1e-9);
      }
    }
  }
  // N = 1: ξ_0 ≡ 1. N = 2: ξ_0 = 1 − 2·d(φ, 0).
  const rlc::PeriodicHatBasis<double> one(1), two(2);
  for (double phi : {0.0, 0.1, 0.5, 0.77, 0.999}) {
    EXPECT_DOUBLE_EQ(one.value(0, phi), 1.0);
    const double dist = std::min(phi, 1.0 - phi);
    EXPECT_NEAR(two.value(0, phi), 1.0 - 2.0 * dist, 1e-14);
    EXPECT_NEAR(two.value(1, phi), 2.0 * dist, 1e-14);
  }
}

TEST(HatBasis, IntegralMatchesTriangleAreas) {
  const int n = 20;
  const rlc::PeriodicHatBasis<double, 20> basis;
  const double h = 1.0 / n;
  // Interval [0.3h, 0.8h] inside cell 0: ∫ξ_1 = ∫u h du = h(0.8²−0.3²)/2, ∫ξ_0 = 0.5h − that.
  auto in = basis.integrate(0.3 * h, 0.5 * h);
  ASSERT_TRUE(in.ok);
  ASSERT_EQ(in.count, 2);
  EXPECT_EQ(in.index[0], 0);
  EXPECT_EQ(in.index[1], 1);
  EXPECT_NEAR(in.weight[1], h * (0.64 - 0.09) / 2, 1e-15);
  EXPECT_NEAR(in.weight[0], 0.5 * h - h * (0.64 - 0.09) / 2, 1e-15);
  // Crossing node 0 from the last cell: [1 − 0.25h, 1 + 0.5h].
  in = basis.integrate(1.0 - 0.25 * h, 0.75 * h);
  ASSERT_TRUE(in.ok);
  ASSERT_EQ(in.count, 3);
  double w[20] = {};
  for (int k = 0; k < in.count; ++k) w[in.index[k]] = in.weight[k];
  // ξ_19 falls from 0.25 to 0 over 0.25h: area 0.25·0.25h/2.
  EXPECT_NEAR(w[19], 0.25 * 0.25 * h / 2, 1e-15);
  // ξ_0 rises 0.75→1 then falls 1→0.5: (0.75+1)/2·0.25h + (1+0.5)/2·0.5h.
  EXPECT_NEAR(w[0], 0.875 * 0.25 * h + 0.75 * 0.5 * h, 1e-15);
  // ξ_1 rises 0→0.5 over 0.5h.
  EXPECT_NEAR(w[1], 0.5 * 0.5 * h / 2, 1e-15);
}

TEST(HatBasis, IntegralMatchesQuadratureForAllSizes) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int n : kSizes) {
    const rlc::PeriodicHatBasis<double> basis(n);
    for (int trial = 0; trial < 50; ++trial) {
      const double start = unit(rng), len = unit(rng) / n;
      const auto in = basis.integrate(start, len);
      ASSERT_TRUE(in.ok);
      std::vector<double> exact(n, 0.0), quad(n, 0.0);
      for (int k = 0; k < in.count; ++k) exact[in.index[k]] += in.weight[k];
      const int m = 4000;  // midpoint rule; error ≤ N·len²/m² per kink
      for (int s = 0; s < m; ++s) {
        const auto v = basis.dense(start + (s + 0.5) * len / m);
        for (int j = 0; j < n; ++j) quad[j] += v[j] * len / m;
      }
      const double tol = n * len * len / (double(m) * m) + 1e-13;
      for (int j = 0; j < n; ++j) ASSERT_NEAR(exact[j], quad[j], tol) << n << " " << j;
    }
  }
}

TEST(HatBasis, BadInputsAreReportedNotCrashing) {
  const rlc::PeriodicHatBasis<double> basis(10);
  const auto a = basis.active(std::nan(""));
  EXPECT_EQ(a.weight[0] + a.weight[1], 0.0);
  EXPECT_FALSE(basis.integrate(0.1, -0.01).ok);
  EXPECT_FALSE(basis.integrate(0.1, 0.2).ok);  // longer than 1/N
  EXPECT_FALSE(basis.integrate(INFINITY, 0.01).ok);
  EXPECT_THROW(rlc::PeriodicHatBasis<double>(0), rlc::ConfigError);
  EXPECT_THROW(rlc::PeriodicHatBasis<double>(-4), rlc::ConfigError);
  EXPECT_THROW((rlc::PeriodicHatBasis<double, 20>(19)), rlc::ConfigError);
  // Phases that round up to 1 in float still land in the last cell.
  const rlc::PeriodicHatBasis<float, 1000> fb;
  const auto edge = fb.active(std::nextafter(1.0f, 0.0f));
  EXPECT_EQ(edge.index[0], 999);
  EXPECT_NEAR(edge.weight[0] + edge.weight[1], 1.0f, 1e-6f);
}

TEST(HatBasis, EvaluationAllocatesNothing) {
  const rlc::PeriodicHatBasis<double> dynamic_basis(1000);
  const rlc::PeriodicHatBasis<double, 20> fixed_basis;
  Eigen::Matrix<double, 20, 1> out;
  double sink = 0;
  rlc::test::AllocationCounter counter;
  for (int k = 0; k < 10000; ++k) {
    const double phi = k * 1e-4;
    sink += dynamic_basis.active(phi).weight[0] + fixed_basis.active(phi).weight[1];
    sink += dynamic_basis.integrate(phi, 5e-4).weight[0];
    fixed_basis.dense(phi, out);
    sink += out[3];
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
