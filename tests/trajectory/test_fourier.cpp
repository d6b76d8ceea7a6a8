#include <gtest/gtest.h>

#include <rlc/trajectory/trajectory.hpp>

#include "alloc_counter.hpp"
#include "paper_equations.hpp"

#include <cmath>
#include <random>

namespace {

using rlc::test::paper_hip_deg;
using rlc::test::paper_knee_deg;

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

template <typename T>
class FourierTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(FourierTyped, Scalars);

TYPED_TEST(FourierTyped, PaperPresetEqualsEquationsOneAndTwo) {
  using S = TypeParam;
  const auto gait = rlc::presets::paper_gait<S>();
  // float: the recurrence over 8 harmonics and t up to 60 s costs a few ulps of ~1 rad.
  const double tol = std::is_same_v<S, float> ? 2e-5 : 1e-12;
  for (int k = 0; k <= 2000; ++k) {
    const double t = 0.03 * k;  // 60 s, 20 gait cycles, not commensurate with T
    const auto p = gait.evaluate(static_cast<S>(t));
    EXPECT_NEAR(p.position[0], paper_hip_deg(static_cast<S>(t)) * kDegToRad, tol) << "t=" << t;
    EXPECT_NEAR(p.position[1], paper_knee_deg(static_cast<S>(t)) * kDegToRad, tol) << "t=" << t;
  }
  EXPECT_NEAR(gait.omega_rad_s(), S(2.094), 1e-7);
  EXPECT_NEAR(gait.period_s(), 2 * 3.14159265358979323846 / 2.094, 1e-5);
}

TEST(Fourier, DerivativesMatchCentralFiniteDifferences) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> coef(-1.0, 1.0);
  std::array<rlc::FourierSeries<double, 5>, 2> series;
  for (auto& s : series) {
    s.a0 = coef(rng);
    for (int k = 0; k < 5; ++k) s.a[k] = coef(rng), s.b[k] = coef(rng);
  }
  const rlc::JointTrajectory<double, 2, 5> traj(series, 1.7);
  const double h = 1e-5;
  for (int k = 0; k < 200; ++k) {
    const double t = 0.037 * k;
    const auto p = traj.evaluate(t);
    const auto up = traj.evaluate(t + h);
    const auto dn = traj.evaluate(t - h);
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(p.velocity[i], (up.position[i] - dn.position[i]) / (2 * h), 1e-6);
      EXPECT_NEAR(p.acceleration[i], (up.velocity[i] - dn.velocity[i]) / (2 * h), 1e-5);
      EXPECT_NEAR(p.jerk[i], (up.acceleration[i] - dn.acceleration[i]) / (2 * h), 1e-4);
    }
  }
}

TEST(Fourier, FirstOrderSeriesIsPlainCosineAndSine) {
  rlc::FourierSeries<double, 1> s{0.5, {2.0}, {-3.0}};
  for (double x = -7.0; x < 7.0; x += 0.01) {
    const auto v = s.sample(x);
    EXPECT_NEAR(v.value, 0.5 + 2 * std::cos(x) - 3 * std::sin(x), 1e-14);
    EXPECT_NEAR(v.d1, -2 * std::sin(x) - 3 * std::cos(x), 1e-14);
    EXPECT_NEAR(v.d2, -2 * std::cos(x) + 3 * std::sin(x), 1e-14);
    EXPECT_NEAR(v.d3, 2 * std::sin(x) + 3 * std::cos(x), 1e-14);
  }
}

TEST(Fourier, AtPhaseIsTimeEvaluationWithScaledDerivatives) {
  const auto gait = rlc::presets::paper_gait<double>();
  const double period = gait.period_s();
  for (double speed : {0.5, 0.8, 1.0, 1.3}) {
    // At constant speed φ(t) = φ0 + speed·t/T, so θ(t) = θ_e(T·φ(t)): differentiate numerically.
    const double phi0 = 0.137;
    const double h = 1e-5;
    auto theta = [&](double t) { return gait.at_phase(phi0 + speed * t / period, speed).position; };
    const auto p = gait.at_phase(phi0, speed);
    EXPECT_TRUE(p.position.isApprox(gait.evaluate(phi0 * period).position, 1e-12));
    const Eigen::Vector2d fd_vel = (theta(h) - theta(-h)) / (2 * h);
    const Eigen::Vector2d fd_acc = (theta(h) - 2 * theta(0) + theta(-h)) / (h * h);
    EXPECT_LT((p.velocity - fd_vel).norm(), 1e-7) << speed;
    EXPECT_LT((p.acceleration - fd_acc).norm(), 1e-3) << speed;
    EXPECT_TRUE(p.velocity.isApprox(speed * gait.evaluate(phi0 * period).velocity, 1e-12));
  }
}

TEST(Fourier, PackedRoundTripAndScaling) {
  const auto hip = rlc::presets::paper_hip_deg<double>();
  const auto again = rlc::FourierSeries<double, 8>::from_packed(hip.packed());
  EXPECT_EQ(hip.packed(), again.packed());
  EXPECT_DOUBLE_EQ(hip.scaled(2.0).value(0.3), 2.0 * hip.value(0.3));
}

TEST(Fourier, BadConfigurationThrowsNamingTheField) {
  auto hip = rlc::presets::paper_hip_deg<double>();
  using Traj = rlc::JointTrajectory<double, 2, 8>;
  try {
    Traj bad({hip, hip}, -1.0);
    FAIL() << "negative omega accepted";
  } catch (const rlc::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("omega_rad_s = -1"), std::string::npos) << e.what();
  }
  hip.b[3] = std::nan("");
  try {
    Traj bad({hip, hip}, 2.0);
    FAIL() << "NaN coefficient accepted";
  } catch (const rlc::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("joint0.coefficients[8]"), std::string::npos) << e.what();
  }
}

TEST(Fourier, EvaluationAllocatesNothing) {
  const auto gait = rlc::presets::paper_gait<double>();
  double sink = 0;
  rlc::test::AllocationCounter counter;
  for (int k = 0; k < 1000; ++k) {
    sink += gait.evaluate(0.001 * k).acceleration.sum();
    sink += gait.at_phase(0.001 * k, 0.9).velocity.sum();
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
