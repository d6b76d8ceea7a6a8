#include <gtest/gtest.h>

#include <rlc/trajectory/trajectory.hpp>

#include "paper_equations.hpp"

#include <cmath>
#include <numbers>

namespace {

// θ_0 = A cos(2πφ) (max A at φ = 0, min −A at φ = ½), θ_1 = B sin(2πφ).
rlc::JointTrajectory<double, 2, 1> cosine_sine(double a, double b) {
  rlc::FourierSeries<double, 1> c{0.0, {a}, {0.0}};
  rlc::FourierSeries<double, 1> s{0.0, {0.0}, {b}};
  return rlc::JointTrajectory<double, 2, 1>({c, s}, 1.0);
}

TEST(RangeOfMotion, InsideLimitsReportsMargin) {
  const auto traj = cosine_sine(0.5, 0.2);
  rlc::JointLimits<double, 2> lim{Eigen::Vector2d(-0.6, -0.5), Eigen::Vector2d(0.7, 0.3)};
  const auto r = rlc::check_range_of_motion(traj, lim);
  EXPECT_TRUE(r.within);
  EXPECT_NEAR(r.min_margin_rad, 0.1, 1e-9);  // joint 0 reaches −0.5 against −0.6; joint 1 0.2 vs 0.3
}

TEST(RangeOfMotion, ReportsWhereAndByHowMuch) {
  const auto traj = cosine_sine(0.5, 0.2);
  rlc::JointLimits<double, 2> lim{Eigen::Vector2d(-1.0, -1.0), Eigen::Vector2d(1.0, 0.15)};
  const auto r = rlc::check_range_of_motion(traj, lim, 3600);
  ASSERT_FALSE(r.within);
  // Joint 1 passes 0.15 first where sin(2πφ) = 0.75, φ = asin(0.75)/2π ≈ 0.1350.
  EXPECT_EQ(r.first.joint, 1);
  EXPECT_NEAR(r.first.phase, std::asin(0.75) / (2 * std::numbers::pi), 1.0 / 3600);
  EXPECT_EQ(r.worst.joint, 1);
  EXPECT_NEAR(r.worst.phase, 0.25, 1e-12);
  EXPECT_NEAR(r.worst.value_rad, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(r.worst.limit_rad, 0.15);
  EXPECT_NEAR(r.min_margin_rad, -0.05, 1e-9);
}

TEST(RangeOfMotion, PaperGaitAgainstHumanLimits) {
  // The paper's hip stays well inside −30°…120°; its knee touches −0.03° (a hair of
  // hyperextension) near φ ≈ 0.93, so the strict 0° knee limit flags it.
  // Oracle: the minimum of eq. (1) on a fine time grid.
  const double period = 2 * std::numbers::pi / 2.094;
  double knee_min_deg = 1e9, knee_min_phase = 0;
  for (int k = 0; k < 200000; ++k) {
    const double phase = k / 200000.0;
    const double v = rlc::test::paper_knee_deg(phase * period);
    if (v < knee_min_deg) knee_min_deg = v, knee_min_phase = phase;
  }
  ASSERT_LT(knee_min_deg, 0.0);
  const auto gait = rlc::presets::paper_gait<double>();
  auto limits = rlc::human_leg_limits<double>();
  const auto strict = rlc::check_range_of_motion(gait, limits);
  ASSERT_FALSE(strict.within);
  EXPECT_EQ(strict.worst.joint, 1);
  EXPECT_NEAR(strict.worst.phase, knee_min_phase, 1.0 / 3600);
  EXPECT_NEAR(strict.min_margin_rad, rlc::deg_to_rad(knee_min_deg), 1e-6);
  limits.lower_rad[1] = rlc::deg_to_rad(-1.0);
  EXPECT_TRUE(rlc::check_range_of_motion(gait, limits).within);
}

TEST(RangeOfMotion, ReversedLimitsThrow) {
  const auto traj = cosine_sine(0.5, 0.2);
  rlc::JointLimits<double, 2> lim{Eigen::Vector2d(1.0, -1.0), Eigen::Vector2d(-1.0, 1.0)};
  EXPECT_THROW(rlc::check_range_of_motion(traj, lim), rlc::ConfigError);
}

}  // namespace
