// Periodic-disturbance learner (eq. 18): exact integration against hand-computed
// hat integrals, projection bound, freeze, export/import, bad inputs.
#include <gtest/gtest.h>

#include <rlc/learning/learning.hpp>

#include "alloc_counter.hpp"
#include "config_error.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <type_traits>

namespace {

template <typename T>
class LearnerTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(LearnerTyped, Scalars);

template <typename S>
double rel_tol() {
  return std::is_same_v<S, float> ? 2e-3 : 1e-9;
}

template <typename S, int N>
using Fixed = rlc::PeriodicDisturbanceLearner<S, 2, rlc::PeriodicHatBasis<S, N>>;
template <typename S>
using Dynamic = rlc::PeriodicDisturbanceLearner<S, 2, rlc::PeriodicHatBasis<S>>;

template <typename Matrix>
bool bit_identical(const Matrix& a, const Matrix& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         std::memcmp(a.data(), b.data(),
                     sizeof(typename Matrix::Scalar) * static_cast<std::size_t>(a.size())) == 0;
}

// Constant e_s over exactly one gait period, as many 1-period control steps:
// over a full period every hat has area 1/N in phase, so ∫ξ_j dt = T/N and
// Δk̂_j = −Θ_j (N/2) e_s T/N = −Θ_j e_s T/2 for every j.
template <typename Learner>
void check_full_period(Learner& learner, double start_phase) {
  using S = typename Learner::Vector::Scalar;
  const int n = learner.size();
  const double omega = 2.094;
  const double period = 2 * M_PI / omega;
  const double rate = 1 / period;
  const int steps = 3000;
  const double dt = period / steps;
  typename Learner::Vector e_s;
  e_s << S(0.3), S(-0.2);
  for (int k = 0; k < steps; ++k) {
    const double phase = start_phase + static_cast<double>(k) / steps;
    ASSERT_EQ(learner.update(S(phase), S(rate), e_s, S(dt)), rlc::LearnerStatus::kOk);
  }
  for (int j = 0; j < n; ++j) {
    const double theta_j = learner.gains()[j];
    for (int i = 0; i < 2; ++i) {
      const double expected = -theta_j * (n / 2.0) * double(e_s[i]) * (period / n);
      EXPECT_NEAR(double(learner.coefficients()(i, j)), expected,
                  rel_tol<S>() * std::abs(expected) + 1e-12)
          << "j = " << j << ", joint " << i;
    }
  }
}

TYPED_TEST(LearnerTyped, ConstantErrorOverOnePeriodChangesEachCoefficientByThetaTimesPeriodOverN) {
  using S = TypeParam;
  rlc::DisturbanceLearnerConfig<S, 2> cfg;
  for (int j = 0; j < 20; ++j) cfg.gain_per_function.push_back(S(1 + 0.25 * j));
  Fixed<S, 20> fixed(rlc::PeriodicHatBasis<S, 20>(), cfg);
  check_full_period(fixed, 0.0);
  Dynamic<S> dynamic(rlc::PeriodicHatBasis<S>(20), cfg);
  check_full_period(dynamic, 0.37);  // any start phase covers every hat once
  rlc::DisturbanceLearnerConfig<S, 2> common;
  common.gain = S(5);
  Dynamic<S> coarse(rlc::PeriodicHatBasis<S>(7), common);
  check_full_period(coarse, 0.81);
}

// Interval φ ∈ [0.13, 0.27] with N = 10 crosses node 0.2. Hats there:
//   ξ_1 (node 0.1) falls 0.7 → 0 on [0.13, 0.2]:      area ½·0.07·0.7 = 0.0245
//   ξ_2 (node 0.2) rises 0.3 → 1, falls 1 → 0.3:      area 2·½(0.3+1)·0.07 = 0.091
//   ξ_3 (node 0.3) rises 0 → 0.7 on [0.2, 0.27]:      area 0.0245
// At phase rate 0.5 /s: ∫ξ_j dt = area / 0.5.
template <typename Learner>
void check_partial(Learner& learner, int steps) {
  using S = typename Learner::Vector::Scalar;
  const double rate = 0.5;
  const double span = 0.14;
  const double dt = span / rate / steps;
  typename Learner::Vector e_s;
  e_s << S(0.4), S(-1.5);
  for (int k = 0; k < steps; ++k) {
    const double phase = 0.13 + span * k / steps;
    ASSERT_EQ(learner.update(S(phase), S(rate), e_s, S(dt)), rlc::LearnerStatus::kOk);
  }
  const double theta = 3.0;
  const double half_n = 5.0;
  const double area[10] = {0, 0.0245, 0.091, 0.0245, 0, 0, 0, 0, 0, 0};
  for (int j = 0; j < 10; ++j)
    for (int i = 0; i < 2; ++i) {
      const double expected = -theta * half_n * double(e_s[i]) * area[j] / rate;
      if (area[j] == 0) {
        EXPECT_EQ(learner.coefficients()(i, j), S(0)) << "untouched j = " << j;
      } else {
        EXPECT_NEAR(double(learner.coefficients()(i, j)), expected,
                    rel_tol<S>() * std::abs(expected))
            << "j = " << j << ", joint " << i << ", steps " << steps;
      }
    }
}

TYPED_TEST(LearnerTyped, PartialIntervalAcrossANodeMatchesTriangleAreas) {
  using S = TypeParam;
  rlc::DisturbanceLearnerConfig<S, 2> cfg;
  cfg.gain = S(3);
  {
    Fixed<S, 10> l(rlc::PeriodicHatBasis<S, 10>(), cfg);
    check_partial(l, 140);  // Δφ = 0.001 per step: the exact O(1) path
  }
  {
    Dynamic<S> l(rlc::PeriodicHatBasis<S>(10), cfg);
    check_partial(l, 7);  // Δφ = 0.02 per step, several steps straddle the node
  }
  {
    Dynamic<S> l(rlc::PeriodicHatBasis<S>(10), cfg);
    check_partial(l, 1);  // Δφ = 0.14 > 1/N: split into sub-intervals
  }
}

TYPED_TEST(LearnerTyped, StoppedGaitIntegratesThePointValue) {
  using S = TypeParam;
  rlc::DisturbanceLearnerConfig<S, 2> cfg;
  cfg.gain = S(2);
  Dynamic<S> l(rlc::PeriodicHatBasis<S>(10), cfg);
  typename Dynamic<S>::Vector e_s(S(0.5), S(-0.25));
  const double dt = 0.004;
  ASSERT_EQ(l.update(S(0.234), S(0), e_s, S(dt)), rlc::LearnerStatus::kOk);
  // ξ_2(0.234) = 1 − 10·0.034 = 0.66, ξ_3 = 0.34; Δk̂_j = −Θ (N/2) e_s ξ_j dt.
  const double xi[2] = {0.66, 0.34};
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < 2; ++i)
      EXPECT_NEAR(double(l.coefficients()(i, 2 + k)), -2.0 * 5.0 * double(e_s[i]) * xi[k] * dt,
                  1e-6 * dt);
  EXPECT_EQ(l.coefficients().col(0).squaredNorm() + l.coefficients().col(4).squaredNorm(), S(0));
}

TYPED_TEST(LearnerTyped, ProjectionHoldsTheBoundAndBoundsTheEstimate) {
  using S = TypeParam;
  rlc::DisturbanceLearnerConfig<S, 2> cfg;
  cfg.gain = S(50);
  cfg.k_max_nm << S(0.5), S(0.2);
  Dynamic<S> l(rlc::PeriodicHatBasis<S>(13), cfg);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> phase(0, 1), es(-50, 50), rate(0, 2);
  bool reached[2] = {false, false};
  for (int k = 0; k < 5000; ++k) {
    typename Dynamic<S>::Vector e(S(es(rng)), S(es(rng)));
    ASSERT_EQ(l.update(S(phase(rng)), S(rate(rng)), e, S(1e-3)), rlc::LearnerStatus::kOk);
    for (int i = 0; i < 2; ++i) {
      const S bound = cfg.k_max_nm[i];
      ASSERT_LE(l.coefficients().row(i).cwiseAbs().maxCoeff(), bound);
      reached[i] = reached[i] || l.coefficients().row(i).cwiseAbs().maxCoeff() == bound;
    }
  }
  EXPECT_TRUE(reached[0] && reached[1]) << "the bound never acted";
  for (int k = 0; k < 2000; ++k) {
    const auto d = l.estimate(S(phase(rng)));
    for (int i = 0; i < 2; ++i)
      EXPECT_LE(std::abs(double(d[i])), double(cfg.k_max_nm[i]) * (1 + 1e-6));
  }
}

TYPED_TEST(LearnerTyped, EstimateEqualsTheDenseSum) {
  using S = TypeParam;
  Dynamic<S> l(rlc::PeriodicHatBasis<S>(9), {});
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-3, 3), phase(0, 1);
  Eigen::Matrix<S, 2, Eigen::Dynamic> k(2, 9);
  for (int j = 0; j < 9; ++j) k.col(j) << S(u(rng)), S(u(rng));
  ASSERT_EQ(l.import_coefficients(k), rlc::LearnerStatus::kOk);
  for (int t = 0; t < 500; ++t) {
    const double p = phase(rng);
    // Hats by the definition ξ_j = max(0, 1 − N·d(φ, j/N)), all N of them.
    double d_hat[2] = {0, 0};
    for (int j = 0; j < 9; ++j) {
      double d = std::abs(p - j / 9.0);
      d = std::min(d, 1 - d);
      const double xi = std::max(0.0, 1 - 9 * d);
      for (int i = 0; i < 2; ++i) d_hat[i] += double(k(i, j)) * xi;
    }
    const auto e = l.estimate(S(p));
    for (int i = 0; i < 2; ++i) EXPECT_NEAR(double(e[i]), d_hat[i], 1e-5);
  }
}

TYPED_TEST(LearnerTyped, FreezeKeepsCoefficientsAndResumeLearns) {
  using S = TypeParam;
  Fixed<S, 20> l(rlc::PeriodicHatBasis<S, 20>(), {});
  typename Fixed<S, 20>::Vector e(S(1), S(-1));
  ASSERT_EQ(l.update(S(0.1), S(0.33), e, S(1e-3)), rlc::LearnerStatus::kOk);
  const auto before = l.coefficients();
  l.freeze();
  EXPECT_TRUE(l.frozen());
  for (int k = 0; k < 100; ++k)
    EXPECT_EQ(l.update(S(0.01 * k), S(0.33), e, S(1e-3)), rlc::LearnerStatus::kFrozen);
  EXPECT_TRUE(bit_identical(before, l.coefficients()));
  l.resume();
  EXPECT_EQ(l.update(S(0.1), S(0.33), e, S(1e-3)), rlc::LearnerStatus::kOk);
  EXPECT_FALSE(bit_identical(before, l.coefficients()));
  l.reset();
  EXPECT_EQ(l.coefficients().cwiseAbs().maxCoeff(), S(0));
}

TYPED_TEST(LearnerTyped, ExportImportRoundTripsBitForBit) {
  using S = TypeParam;
  rlc::DisturbanceLearnerConfig<S, 2> cfg;
  cfg.gain = S(7);
  Dynamic<S> a(rlc::PeriodicHatBasis<S>(20), cfg);
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-2, 2), phase(0, 1);
  for (int k = 0; k < 3000; ++k)
    ASSERT_EQ(a.update(S(phase(rng)), S(0.33), typename Dynamic<S>::Vector(S(u(rng)), S(u(rng))),
                       S(1e-3)),
              rlc::LearnerStatus::kOk);

  Eigen::Matrix<S, 2, 20> saved;
  ASSERT_EQ(a.export_coefficients(saved), rlc::LearnerStatus::kOk);
  const auto profile = a.export_profile();
  EXPECT_EQ(profile.dof, 2);
  EXPECT_EQ(profile.size, 20);

  Dynamic<S> b(rlc::PeriodicHatBasis<S>(20), cfg);
  ASSERT_EQ(b.import_coefficients(saved), rlc::LearnerStatus::kOk);
  EXPECT_TRUE(bit_identical(a.coefficients(), b.coefficients()));
  Fixed<S, 20> c(rlc::PeriodicHatBasis<S, 20>(), cfg);
  ASSERT_EQ(c.import_profile(profile), rlc::LearnerStatus::kOk);
  Eigen::Matrix<S, 2, Eigen::Dynamic> c_out(2, 20);
  ASSERT_EQ(c.export_coefficients(c_out), rlc::LearnerStatus::kOk);
  EXPECT_TRUE(bit_identical(Eigen::Matrix<S, 2, Eigen::Dynamic>(a.coefficients()), c_out));
  for (int k = 0; k < 200; ++k) {
    const S p = S(phase(rng));
    EXPECT_EQ(a.estimate(p), b.estimate(p));
    EXPECT_EQ(a.estimate(p), c.estimate(p));
  }
}

TYPED_TEST(LearnerTyped, MismatchedOrInvalidImportIsRefusedAndChangesNothing) {
  using S = TypeParam;
  rlc::DisturbanceLearnerConfig<S, 2> cfg;
  cfg.k_max_nm << S(4), S(4);
  Dynamic<S> l(rlc::PeriodicHatBasis<S>(5), cfg);
  Eigen::Matrix<S, 2, 5> good;
  good << 1, 2, 3, -1, -2, 0.5, 0.25, -0.125, 3.5, -3.5;
  ASSERT_EQ(l.import_coefficients(good), rlc::LearnerStatus::kOk);
  const auto before = l.coefficients();

  Eigen::Matrix<S, 2, 6> wide = Eigen::Matrix<S, 2, 6>::Ones();
  EXPECT_EQ(l.import_coefficients(wide), rlc::LearnerStatus::kSizeMismatch);
  Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic> tall = Eigen::Matrix<S, -1, -1>::Ones(3, 5);
  EXPECT_EQ(l.import_coefficients(tall), rlc::LearnerStatus::kSizeMismatch);
  Eigen::Matrix<S, 2, 5> bad = good * S(0.5);
  bad(1, 4) = std::numeric_limits<S>::quiet_NaN();
  EXPECT_EQ(l.import_coefficients(bad), rlc::LearnerStatus::kOutOfBounds);
  bad(1, 4) = std::numeric_limits<S>::infinity();
  EXPECT_EQ(l.import_coefficients(bad), rlc::LearnerStatus::kOutOfBounds);
  bad(1, 4) = S(4.5);  // above k_max, last element: nothing half-applied
  EXPECT_EQ(l.import_coefficients(bad), rlc::LearnerStatus::kOutOfBounds);
  EXPECT_TRUE(bit_identical(before, l.coefficients()));

  rlc::DisturbanceProfile<S> p = l.export_profile();
  p.size = 6;
  EXPECT_EQ(l.import_profile(p), rlc::LearnerStatus::kSizeMismatch);
  p = l.export_profile();
  p.dof = 3;
  EXPECT_EQ(l.import_profile(p), rlc::LearnerStatus::kSizeMismatch);
  p = l.export_profile();
  p.coefficients.pop_back();
  EXPECT_EQ(l.import_profile(p), rlc::LearnerStatus::kSizeMismatch);
  EXPECT_TRUE(bit_identical(before, l.coefficients()));

  Eigen::Matrix<S, 2, 4> narrow_out = Eigen::Matrix<S, 2, 4>::Constant(S(9));
  EXPECT_EQ(l.export_coefficients(narrow_out), rlc::LearnerStatus::kSizeMismatch);
  EXPECT_EQ(narrow_out, (Eigen::Matrix<S, 2, 4>::Constant(S(9))));
}

TYPED_TEST(LearnerTyped, InvalidInputsChangeNothing) {
  using S = TypeParam;
  Dynamic<S> l(rlc::PeriodicHatBasis<S>(20), {});
  using V = typename Dynamic<S>::Vector;
  ASSERT_EQ(l.update(S(0.5), S(0.33), V(S(1), S(2)), S(1e-3)), rlc::LearnerStatus::kOk);
  const auto before = l.coefficients();
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const S inf = std::numeric_limits<S>::infinity();
  const V ok(S(1), S(2));
  EXPECT_EQ(l.update(nan, S(0.33), ok, S(1e-3)), rlc::LearnerStatus::kInvalidInput);
  EXPECT_EQ(l.update(inf, S(0.33), ok, S(1e-3)), rlc::LearnerStatus::kInvalidInput);
  EXPECT_EQ(l.update(S(0.5), nan, ok, S(1e-3)), rlc::LearnerStatus::kInvalidInput);
  EXPECT_EQ(l.update(S(0.5), inf, ok, S(1e-3)), rlc::LearnerStatus::kInvalidInput);
  EXPECT_EQ(l.update(S(0.5), S(-0.1), ok, S(1e-3)), rlc::LearnerStatus::kInvalidInput);
  EXPECT_EQ(l.update(S(0.5), S(0.33), V(nan, S(0)), S(1e-3)), rlc::LearnerStatus::kInvalidInput);
  EXPECT_EQ(l.update(S(0.5), S(0.33), V(S(0), -inf), S(1e-3)), rlc::LearnerStatus::kInvalidInput);
  EXPECT_EQ(l.update(S(0.5), S(0.33), ok, S(0)), rlc::LearnerStatus::kInvalidStep);
  EXPECT_EQ(l.update(S(0.5), S(0.33), ok, S(-1e-3)), rlc::LearnerStatus::kInvalidStep);
  EXPECT_EQ(l.update(S(0.5), S(0.33), ok, nan), rlc::LearnerStatus::kInvalidStep);
  EXPECT_EQ(l.update(S(0.5), S(0.33), ok, inf), rlc::LearnerStatus::kInvalidStep);
  EXPECT_EQ(l.update(S(0.5), S(0.33), ok, S(4)), rlc::LearnerStatus::kInvalidStep);  // > 1 cycle
  EXPECT_TRUE(bit_identical(before, l.coefficients()));
}

TEST(LearnerConfig, ErrorsNameFieldAndValue) {
  using L = Dynamic<double>;
  rlc::test::expect_config_error(
      [] {
        rlc::DisturbanceLearnerConfig<double, 2> c;
        c.gain = -1;
        L l(rlc::PeriodicHatBasis<double>(20), c);
      },
      "learner.gain", "-1");
  rlc::test::expect_config_error(
      [] {
        rlc::DisturbanceLearnerConfig<double, 2> c;
        c.gain_per_function.assign(19, 1.0);
        L l(rlc::PeriodicHatBasis<double>(20), c);
      },
      "learner.gain_per_function.size", "19");
  rlc::test::expect_config_error(
      [] {
        rlc::DisturbanceLearnerConfig<double, 2> c;
        c.gain_per_function.assign(3, 1.0);
        c.gain_per_function[2] = std::nan("");
        L l(rlc::PeriodicHatBasis<double>(3), c);
      },
      "learner.gain_per_function[2]", "nan");
  rlc::test::expect_config_error(
      [] {
        rlc::DisturbanceLearnerConfig<double, 2> c;
        c.k_max_nm[1] = 0;
        L l(rlc::PeriodicHatBasis<double>(20), c);
      },
      "learner.k_max_nm[1]", "0");
  rlc::test::expect_config_error([] { L l(rlc::PeriodicHatBasis<double>(0), {}); }, "basis.size",
                                 "0");
}

TYPED_TEST(LearnerTyped, UpdateAndEstimateAllocateNothing) {
  using S = TypeParam;
  Dynamic<S> dyn(rlc::PeriodicHatBasis<S>(1000), {});
  Fixed<S, 20> fixed(rlc::PeriodicHatBasis<S, 20>(), {});
  using V = typename Dynamic<S>::Vector;
  const V e0 = V::Zero();
  static_assert(noexcept(dyn.update(S(0), S(0), e0, S(0))));
  static_assert(noexcept(fixed.estimate(S(0))));
  Eigen::Matrix<S, 2, 20> out;
  rlc::test::AllocationCounter counter;
  S sink = 0;
  int not_ok = 0;
  for (int k = 0; k < 10000; ++k) {
    const S p = S(k % 3000) / S(3000);
    const V e(std::sin(S(k)), S(0.1));
    not_ok += dyn.update(p, S(0.33), e, S(1e-3)) != rlc::LearnerStatus::kOk;
    not_ok += fixed.update(p, S(0.33), e, S(0.05)) != rlc::LearnerStatus::kOk;  // split path
    sink += dyn.estimate(p)[0] + fixed.estimate(p)[1];
  }
  not_ok += fixed.export_coefficients(out) != rlc::LearnerStatus::kOk;
  not_ok += fixed.import_coefficients(out) != rlc::LearnerStatus::kOk;
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_EQ(not_ok, 0);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
