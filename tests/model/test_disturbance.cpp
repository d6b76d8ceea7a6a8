#include <gtest/gtest.h>

#include <rlc/model/model.hpp>

#include "alloc_counter.hpp"

#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

namespace {

constexpr double kPi = 3.14159265358979323846;

template <typename T>
class DisturbanceTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(DisturbanceTyped, Scalars);

template <typename S>
using V2 = Eigen::Matrix<S, 2, 1>;

template <typename F>
std::string config_error_of(F&& f) {
  try {
    f();
  } catch (const rlc::ConfigError& e) {
    return e.what();
  } catch (...) {
    return "<other exception>";
  }
  return "<no exception>";
}

TYPED_TEST(DisturbanceTyped, StepIsOnInsideTheDutyWindowOnly) {
  using S = TypeParam;
  const rlc::PeriodicStepDisturbance<S> d;  // +5 hip, −2.5 knee on [0, 0.6)
  const V2<S> on(S(5), S(-2.5));
  for (double phase : {0.0, 0.01, 0.3, 0.59, 1.0, 1.25, -0.5, 7.1}) {
    EXPECT_EQ(d(S(phase)), on) << "phase=" << phase;
    EXPECT_TRUE(d.active(S(phase)));
  }
  for (double phase : {0.6, 0.61, 0.8, 0.999, -0.1, 2.75}) {
    EXPECT_EQ(d(S(phase)), V2<S>::Zero()) << "phase=" << phase;
    EXPECT_FALSE(d.active(S(phase)));
  }
  EXPECT_EQ(d.evaluate(S(0.2)), on);
  // Duty fraction of the cycle, by counting on a fine grid.
  int count = 0;
  const int n = 100000;
  for (int k = 0; k < n; ++k) count += d.active(S((k + 0.5) / n)) ? 1 : 0;
  EXPECT_NEAR(double(count) / n, 0.6, 1e-4);
}

TYPED_TEST(DisturbanceTyped, StepWindowWrapsAroundTheCycle) {
  using S = TypeParam;
  typename rlc::PeriodicStepDisturbance<S>::Parameters p;
  p.amplitude_nm = V2<S>(S(1), S(2));
  p.start_phase = S(0.8);
  p.duty_fraction = S(0.4);  // on [0.8, 1) ∪ [0, 0.2)
  const rlc::PeriodicStepDisturbance<S> d(p);
  for (double phase : {0.8, 0.9, 0.0, 0.1, 0.19}) EXPECT_TRUE(d.active(S(phase))) << phase;
  for (double phase : {0.21, 0.5, 0.79}) EXPECT_FALSE(d.active(S(phase))) << phase;
  p.duty_fraction = S(1);
  EXPECT_TRUE(rlc::PeriodicStepDisturbance<S>(p).active(S(0.5)));
  p.duty_fraction = S(0);
  EXPECT_FALSE(rlc::PeriodicStepDisturbance<S>(p).active(S(0.8)));
  EXPECT_EQ(rlc::NoDisturbance<S>{}(S(0.3)), V2<S>::Zero());
}

TYPED_TEST(DisturbanceTyped, BadDisturbanceParametersThrow) {
  using S = TypeParam;
  using P = typename rlc::PeriodicStepDisturbance<S>::Parameters;
  const auto make = [](P p) { return [p] { rlc::PeriodicStepDisturbance<S> d(p); }; };
  P p;
  p.duty_fraction = S(1.5);
  EXPECT_NE(config_error_of(make(p)).find("duty_fraction"), std::string::npos);
  p = P{};
  p.start_phase = S(1);
  EXPECT_NE(config_error_of(make(p)).find("start_phase"), std::string::npos);
  p = P{};
  p.amplitude_nm[1] = std::numeric_limits<S>::quiet_NaN();
  EXPECT_NE(config_error_of(make(p)).find("amplitude_nm[1]"), std::string::npos);
  typename rlc::SmoothPeriodicDisturbance<S, 2>::Parameters sp;
  sp.sin_nm(1, 1) = std::numeric_limits<S>::infinity();
  EXPECT_NE(config_error_of([&] {
              rlc::SmoothPeriodicDisturbance<S, 2> d(sp);
            }).find("smooth_disturbance.sin_nm(1,1)"),
            std::string::npos);
  typename rlc::MeasurementNoise<S>::Parameters np;
  np.velocity_sigma_rad_s[0] = S(-1);
  EXPECT_NE(
      config_error_of([&] { rlc::MeasurementNoise<S> n(np); }).find("velocity_sigma_rad_s[0]"),
      std::string::npos);
}

TYPED_TEST(DisturbanceTyped, SmoothDisturbanceIsFourierSeriesOfTheStep) {
  using S = TypeParam;
  constexpr int H = 5;
  typename rlc::PeriodicStepDisturbance<S>::Parameters sp;
  sp.amplitude_nm = V2<S>(S(5), S(-2.5));
  sp.start_phase = S(0.3);
  sp.duty_fraction = S(0.45);
  const rlc::PeriodicStepDisturbance<S> step(sp);
  const auto coeffs = rlc::SmoothPeriodicDisturbance<S, H>::from_step(step);
  // Oracle: Fourier integrals of the step by the midpoint rule.
  const int n = 200000;
  const double tol = std::is_same_v<S, float> ? 1e-4 : 1e-6;
  for (int j = 0; j < 2; ++j) {
    double a0 = 0;
    std::vector<double> an(H + 1, 0.0), bn(H + 1, 0.0);
    for (int k = 0; k < n; ++k) {
      const double phi = (k + 0.5) / n;
      const double v = double(step(S(phi))[j]);
      a0 += v / n;
      for (int h = 1; h <= H; ++h) {
        an[h] += 2 * v * std::cos(2 * kPi * h * phi) / n;
        bn[h] += 2 * v * std::sin(2 * kPi * h * phi) / n;
      }
    }
    EXPECT_NEAR(coeffs.offset_nm[j], a0, tol);
    for (int h = 1; h <= H; ++h) {
      EXPECT_NEAR(coeffs.cos_nm(j, h - 1), an[h], tol) << "joint " << j << " harmonic " << h;
      EXPECT_NEAR(coeffs.sin_nm(j, h - 1), bn[h], tol) << "joint " << j << " harmonic " << h;
    }
  }
  // Evaluation (recurrence) against a direct sum of cos/sin, and periodicity.
  typename rlc::SmoothPeriodicDisturbance<S, H>::Parameters p;
  p.offset_nm = V2<S>(S(0.5), S(-0.25));
  for (int h = 0; h < H; ++h) {
    p.cos_nm.col(h) = V2<S>(S(1.0 / (h + 1)), S(-0.3 * h));
    p.sin_nm.col(h) = V2<S>(S(0.2 * h), S(0.7 / (h + 1)));
  }
  const rlc::SmoothPeriodicDisturbance<S, H> d(p);
  for (int k = 0; k < 97; ++k) {
    const double phi = k / 97.0;
    for (int j = 0; j < 2; ++j) {
      double expected = double(p.offset_nm[j]);
      for (int h = 1; h <= H; ++h)
        expected += double(p.cos_nm(j, h - 1)) * std::cos(2 * kPi * h * phi) +
                    double(p.sin_nm(j, h - 1)) * std::sin(2 * kPi * h * phi);
      EXPECT_NEAR(double(d(S(phi))[j]), expected, 10 * tol);
      EXPECT_NEAR(double(d(S(phi + 3))[j]), expected, 10 * tol);
    }
  }
  // The default follows the default step: mean 0.6 × amplitude.
  const rlc::SmoothPeriodicDisturbance<S> def;
  EXPECT_NEAR(def.parameters().offset_nm[0], 3.0, 1e-5);
  EXPECT_NEAR(def.parameters().offset_nm[1], -1.5, 1e-5);
}

TYPED_TEST(DisturbanceTyped, MeasurementNoiseStatisticsAndReproducibility) {
  using S = TypeParam;
  typename rlc::MeasurementNoise<S>::Parameters p;
  p.position_sigma_rad = V2<S>(S(0.01), S(0.02));
  p.velocity_sigma_rad_s = V2<S>(S(0.1), S(0));
  p.seed = 2024;
  rlc::MeasurementNoise<S> noise(p);
  EXPECT_TRUE(noise.enabled());
  const V2<S> q(S(0.3), S(0.6)), dq(S(-1), S(2));
  const int n = 40000;
  double sum[4] = {0, 0, 0, 0}, sq[4] = {0, 0, 0, 0};
  V2<S> qm, dqm;
  std::vector<double> first;
  for (int k = 0; k < n; ++k) {
    noise.apply(q, dq, qm, dqm);
    const double e[4] = {double(qm[0] - q[0]), double(qm[1] - q[1]), double(dqm[0] - dq[0]),
                         double(dqm[1] - dq[1])};
    for (int i = 0; i < 4; ++i) {
      sum[i] += e[i];
      sq[i] += e[i] * e[i];
    }
    if (k < 10) first.push_back(e[0]);
  }
  const double sigma[4] = {0.01, 0.02, 0.1, 0.0};
  for (int i = 0; i < 4; ++i) {
    const double mean = sum[i] / n, sd = std::sqrt(sq[i] / n - mean * mean);
    // 5σ/√n bound on the mean, ~3 % on the standard deviation.
    EXPECT_LT(std::abs(mean), 5 * sigma[i] / std::sqrt(double(n)) + 1e-12) << i;
    EXPECT_NEAR(sd, sigma[i], 0.03 * sigma[i] + 1e-7) << i;
  }
  EXPECT_EQ(dqm[1], dq[1]);  // σ = 0 leaves the value exact
  // Same seed, same sequence.
  noise.reseed(2024);
  for (int k = 0; k < 10; ++k) {
    noise.apply(q, dq, qm, dqm);
    EXPECT_EQ(double(qm[0] - q[0]), first[static_cast<std::size_t>(k)]);
  }
  // Gaussian shape: fraction within ±1σ ≈ 68.27 %.
  rlc::MeasurementNoise<S> unit;
  EXPECT_FALSE(unit.enabled());
  int inside = 0;
  for (int k = 0; k < n; ++k) inside += std::abs(double(unit.standard_normal())) < 1.0 ? 1 : 0;
  EXPECT_NEAR(double(inside) / n, 0.6827, 0.01);
}

TYPED_TEST(DisturbanceTyped, EvaluationDoesNotAllocate) {
  using S = TypeParam;
  const rlc::PeriodicStepDisturbance<S> step;
  const rlc::SmoothPeriodicDisturbance<S, 6> smooth;
  const rlc::NoDisturbance<S> none;
  rlc::MeasurementNoise<S> noise({V2<S>(S(1e-3), S(1e-3)), V2<S>(S(1e-2), S(1e-2)), 1});
  V2<S> acc = V2<S>::Zero(), qm, dqm;
  rlc::test::AllocationCounter counter;
  for (int k = 0; k < 10000; ++k) {
    const S phase = S(k) * S(1e-4);
    acc += step(phase) + smooth.evaluate(phase) + none(phase);
    noise.apply(acc, acc, qm, dqm);
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(acc.allFinite() && qm.allFinite());
}

}  // namespace
