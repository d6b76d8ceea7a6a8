// Soft start / stop and speed ramp, unit level: the smoothstep against its
// closed form and finite differences, the blended reference's derivatives
// against finite differences in time, exact end points, the transition state
// machine, guidance and learning synchronisation, the speed ramp's rate limit.
#include <gtest/gtest.h>

#include <rlc/control/control.hpp>
#include <rlc/safety/safety.hpp>
#include <rlc/trajectory/trajectory.hpp>

#include <cmath>
#include <limits>
#include <numbers>
#include <type_traits>

namespace {

template <typename T>
class SoftStartTyped : public ::testing::Test {};
using Scalars = ::testing::Types<float, double>;
TYPED_TEST_SUITE(SoftStartTyped, Scalars);

template <typename S>
using Gait = rlc::JointTrajectory<S, 2, 8>;
template <typename S>
using Soft = rlc::SoftStartTrajectory<S, 2, Gait<S>>;

static_assert(rlc::PhaseTrajectory<Soft<double>, double, 2>);
static_assert(rlc::PhaseTrajectory<Soft<float>, float, 2>);
// The wrapper reads the posture and the transition through pointers: a
// temporary (which would dangle) does not compile.
static_assert(std::is_constructible_v<Soft<double>, const Gait<double>&, const Eigen::Vector2d&,
                                      const rlc::GaitTransition<double>&>);
static_assert(!std::is_constructible_v<Soft<double>, const Gait<double>&, Eigen::Vector2d&&,
                                       const rlc::GaitTransition<double>&>);
static_assert(!std::is_constructible_v<Soft<double>, const Gait<double>&, const Eigen::Vector2d&,
                                       rlc::GaitTransition<double>&&>);

TYPED_TEST(SoftStartTyped, SmoothStepClosedFormAndDerivatives) {
  using S = TypeParam;
  using B = rlc::SmoothStep<S>;
  EXPECT_EQ(B::at(S(0)).value, S(0));
  EXPECT_EQ(B::at(S(1)).value, S(1));
  for (S s : {S(0), S(1)}) {
    EXPECT_EQ(B::at(s).d1, S(0));
    EXPECT_EQ(B::at(s).d2, S(0));
  }
  EXPECT_EQ(B::at(S(-3)).value, S(0));  // clamped
  EXPECT_EQ(B::at(S(7)).value, S(1));
  const double h = std::is_same_v<S, float> ? 1e-2 : 1e-5;
  const double tol = std::is_same_v<S, float> ? 2e-2 : 1e-6;
  double max_slope = 0;
  for (int k = 1; k < 100; ++k) {
    const double s = k / 100.0;
    // Closed form of the quintic smoothstep, written here: 6s⁵ − 15s⁴ + 10s³.
    EXPECT_NEAR(B::at(S(s)).value, 6 * std::pow(s, 5) - 15 * std::pow(s, 4) + 10 * std::pow(s, 3),
                1e-5);
    const auto fd = [&](auto f) { return (double(f(S(s + h))) - double(f(S(s - h)))) / (2 * h); };
    EXPECT_NEAR(B::at(S(s)).d1, fd([](S x) { return B::at(x).value; }), tol * 10);
    EXPECT_NEAR(B::at(S(s)).d2, fd([](S x) { return B::at(x).d1; }), tol * 100);
    EXPECT_NEAR(B::at(S(s)).d3, fd([](S x) { return B::at(x).d2; }), tol * 1000);
    max_slope = std::max(max_slope, double(B::at(S(s)).d1));
  }
  EXPECT_NEAR(max_slope, 15.0 / 8.0, 1e-4);
  EXPECT_EQ(B::kMaxSlope, S(15) / S(8));
}

TYPED_TEST(SoftStartTyped, TransitionStateMachine) {
  using S = TypeParam;
  rlc::GaitTransition<S> tr(S(2));
  EXPECT_EQ(tr.mode(), rlc::GaitMode::kResting);
  EXPECT_FALSE(tr.stop());
  EXPECT_EQ(tr.rate_per_s(), S(0));
  EXPECT_TRUE(tr.start());
  EXPECT_FALSE(tr.start());
  EXPECT_EQ(tr.rate_per_s(), S(0.5));
  const S dt = S(0.001);
  int periods = 0;
  while (tr.mode() == rlc::GaitMode::kStarting && periods < 10000) {
    ASSERT_EQ(tr.advance(dt), rlc::ClockStatus::kOk);
    ++periods;
    if (periods == 500) {
      EXPECT_NEAR(tr.progress(), S(0.25), 1e-4);
    }
  }
  EXPECT_NEAR(periods, 2000, 2);
  EXPECT_EQ(tr.mode(), rlc::GaitMode::kWalking);
  EXPECT_EQ(tr.progress(), S(1));
  EXPECT_EQ(tr.blend(), S(1));
  EXPECT_EQ(tr.advance(dt), rlc::ClockStatus::kOk);  // walking: a valid step, no change
  EXPECT_EQ(tr.progress(), S(1));
  EXPECT_TRUE(tr.stop());
  for (int k = 0; k < 600; ++k) ASSERT_EQ(tr.advance(dt), rlc::ClockStatus::kOk);
  EXPECT_NEAR(tr.progress(), S(0.7), 1e-3);
  EXPECT_TRUE(tr.start());  // reversal mid-ramp continues from where it is
  EXPECT_NEAR(tr.progress(), S(0.7), 1e-3);
  EXPECT_GT(tr.rate_per_s(), S(0));
  tr.stop();
  for (int k = 0; k < 3000; ++k) ASSERT_EQ(tr.advance(dt), rlc::ClockStatus::kOk);
  EXPECT_EQ(tr.mode(), rlc::GaitMode::kResting);
  EXPECT_EQ(tr.progress(), S(0));
  EXPECT_EQ(tr.advance(std::numeric_limits<S>::quiet_NaN()), rlc::ClockStatus::kInvalidStep);
  EXPECT_EQ(tr.advance(S(0)), rlc::ClockStatus::kInvalidStep);
  EXPECT_EQ(tr.advance(-dt), rlc::ClockStatus::kInvalidStep);
  EXPECT_EQ(tr.progress(), S(0));  // refused steps leave the ramp where it was
  EXPECT_THROW(rlc::GaitTransition<S>(S(0)), rlc::ConfigError);
  EXPECT_THROW(rlc::GaitTransition<S>(S(1), S(1.5)), rlc::ConfigError);
  try {
    rlc::GaitTransition<S> bad(S(-1));
    ADD_FAILURE();
  } catch (const rlc::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("soft_start.ramp_s"), std::string::npos);
  }
}

// Central differences in time of the blended reference while the phase and
// the ramp advance together, against the analytic velocity/acceleration/jerk.
TYPED_TEST(SoftStartTyped, BlendedReferenceDerivativesMatchFiniteDifferences) {
  using S = TypeParam;
  const bool is_float = std::is_same_v<S, float>;
  const auto gait = rlc::presets::paper_gait<S>();
  const Eigen::Matrix<S, 2, 1> rest(S(0.05), S(0.1));
  for (bool stopping : {false, true}) {
    rlc::GaitTransition<S> tr(S(1.5));
    const Soft<S> ref(gait, rest, tr);
    const double h = is_float ? 2e-3 : 1e-4;
    const double speed = 0.9;
    const double rate = speed * double(gait.omega_rad_s()) / (2 * std::numbers::pi);
    if (stopping) {
      tr.set_walking();
      tr.stop();
    } else {
      tr.start();
    }
    double phase = 0.2;
    double max_err[3] = {0, 0, 0};
    double scale[3] = {0, 0, 0};
    // Walk through the ramp in steps of h; compare at interior points.
    auto prev2 = ref.at_phase(S(phase), S(speed));
    ASSERT_EQ(tr.advance(S(h)), rlc::ClockStatus::kOk);
    phase += rate * h;
    auto prev1 = ref.at_phase(S(phase), S(speed));
    const int steps = int(1.4 / h);
    for (int k = 0; k < steps; ++k) {
      ASSERT_EQ(tr.advance(S(h)), rlc::ClockStatus::kOk);
      phase += rate * h;
      const auto now = ref.at_phase(S(phase), S(speed));
      const auto d = [&](const auto& a, const auto& b) {
        return ((a.template cast<double>() - b.template cast<double>()) / (2 * h)).eval();
      };
      const Eigen::Vector2d fd[3] = {d(now.position, prev2.position),
                                     d(now.velocity, prev2.velocity),
                                     d(now.acceleration, prev2.acceleration)};
      const Eigen::Vector2d an[3] = {prev1.velocity.template cast<double>(),
                                     prev1.acceleration.template cast<double>(),
                                     prev1.jerk.template cast<double>()};
      for (int m = 0; m < 3; ++m) {
        max_err[m] = std::max(max_err[m], (fd[m] - an[m]).cwiseAbs().maxCoeff());
        scale[m] = std::max(scale[m], an[m].cwiseAbs().maxCoeff());
      }
      prev2 = prev1;
      prev1 = now;
    }
    for (int m = 0; m < 3; ++m) {
      EXPECT_GT(scale[m], 0.1) << m;
      EXPECT_LT(max_err[m], (is_float ? 2e-2 : 1e-5) * scale[m] + (is_float ? 2e-2 : 0))
          << "derivative " << m + 1 << " stopping " << stopping;
    }
  }
}

TYPED_TEST(SoftStartTyped, EndPointsAreTheRestPostureAndTheGaitExactly) {
  using S = TypeParam;
  const auto gait = rlc::presets::paper_gait<S>();
  const Eigen::Matrix<S, 2, 1> rest(S(0), S(0.087));
  rlc::GaitTransition<S> tr(S(3));
  const Soft<S> ref(gait, rest, tr);
  for (int k = 0; k < 50; ++k) {
    const S phase = S(k) / S(50);
    const auto p = ref.at_phase(phase, S(1));
    EXPECT_EQ(p.position, rest);
    EXPECT_TRUE(p.velocity.isZero(0));
    EXPECT_TRUE(p.acceleration.isZero(0));
  }
  tr.start();  // s = 0 still: no step at the start either
  EXPECT_EQ(ref.at_phase(S(0.3), S(1)).position, rest);
  EXPECT_TRUE(ref.at_phase(S(0.3), S(1)).velocity.isZero(0));
  tr.set_walking();
  for (int k = 0; k < 50; ++k) {
    const S phase = S(k) / S(50);
    const auto p = ref.at_phase(phase, S(0.8));
    const auto g = gait.at_phase(phase, S(0.8));
    const S eps = std::numeric_limits<S>::epsilon() * 8;
    EXPECT_TRUE(p.position.isApprox(g.position, eps) || (p.position - g.position).norm() < eps);
    EXPECT_TRUE((p.velocity - g.velocity).norm() <= eps * (1 + g.velocity.norm()));
    EXPECT_TRUE((p.acceleration - g.acceleration).norm() <= eps * (1 + g.acceleration.norm()));
  }
  EXPECT_EQ(ref.omega_rad_s(), gait.omega_rad_s());
  const Eigen::Matrix<S, 2, 1> nan_rest(std::numeric_limits<S>::quiet_NaN(), S(0));
  EXPECT_THROW(Soft<S>(gait, nan_rest, tr), rlc::ConfigError);
}

TYPED_TEST(SoftStartTyped, SyncRampsGuidanceAndFreezesLearningOffTheGait) {
  using S = TypeParam;
  const auto gait = rlc::presets::paper_gait<S>();
  rlc::GaitTransition<S> tr(S(1), S(0.8));
  const Eigen::Matrix<S, 2, 1> rest(S(0), S(0.1));
  const Soft<S> ref(gait, rest, tr);
  rlc::RepetitiveLearningController<S, 2, Soft<S>> c(ref, rlc::presets::tuned_default<S>());
  tr.sync(c);
  EXPECT_EQ(c.guidance(), S(0));
  EXPECT_TRUE(c.learning_frozen());
  tr.start();
  for (int k = 0; k < 500; ++k) ASSERT_EQ(tr.advance(S(0.001)), rlc::ClockStatus::kOk);
  tr.sync(c);
  EXPECT_NEAR(c.guidance(), S(0.8) * rlc::SmoothStep<S>::at(S(0.5)).value, 1e-4);
  EXPECT_NEAR(c.guidance(), S(0.4), 1e-3);  // β(1/2) = 1/2
  EXPECT_TRUE(c.learning_frozen());
  for (int k = 0; k < 600; ++k) ASSERT_EQ(tr.advance(S(0.001)), rlc::ClockStatus::kOk);
  ASSERT_EQ(tr.mode(), rlc::GaitMode::kWalking);
  tr.sync(c, /*learning_allowed=*/false);  // e.g. a latched fault
  EXPECT_TRUE(c.learning_frozen());
  EXPECT_NEAR(c.guidance(), S(0.8), 1e-6);
  tr.sync(c);
  EXPECT_FALSE(c.learning_frozen());
}

TYPED_TEST(SoftStartTyped, SpeedRampIsRateLimitedAndPhaseContinuous) {
  using S = TypeParam;
  rlc::GaitPhaseClock<S> clock(S(2.094));
  rlc::GaitSpeedRamp<S> ramp;  // 0.2 per 30 s
  EXPECT_NEAR(ramp.max_rate_per_s(), S(0.2 / 30), 1e-7);
  ASSERT_EQ(ramp.set_target(S(0.8)), rlc::ClockStatus::kOk);
  const S dt = S(0.001);
  S prev_speed = clock.speed_factor();
  double t = 0;
  while (!ramp.settled(clock) && t < 100) {
    const S phase_before = clock.phase();
    const S speed = clock.speed_factor();
    ASSERT_EQ(ramp.advance(clock, dt), rlc::ClockStatus::kOk);
    EXPECT_EQ(clock.phase(), phase_before);  // set_speed never moves φ
    // rate·dt plus the rounding of one subtraction near 1 in Scalar
    EXPECT_LE(std::abs(double(clock.speed_factor() - prev_speed)),
              double(ramp.max_rate_per_s() * dt) + 4 * double(std::numeric_limits<S>::epsilon()));
    (void)speed;
    prev_speed = clock.speed_factor();
    ASSERT_EQ(clock.advance(dt), rlc::ClockStatus::kOk);
    t += double(dt);
  }
  EXPECT_NEAR(t, 30.0, 0.05);
  EXPECT_EQ(clock.speed_factor(), S(0.8));
  EXPECT_EQ(ramp.set_target(std::numeric_limits<S>::quiet_NaN()), rlc::ClockStatus::kInvalidSpeed);
  EXPECT_EQ(ramp.set_target(S(-1)), rlc::ClockStatus::kInvalidSpeed);
  EXPECT_EQ(ramp.target(), S(0.8));
  EXPECT_EQ(ramp.advance(clock, S(0)), rlc::ClockStatus::kInvalidStep);
  // Above the clock's maximum (2): accepted by the ramp, the clock refuses at 2.
  ASSERT_EQ(ramp.set_target(S(5)), rlc::ClockStatus::kOk);
  int refused = 0;  // the last step may overshoot 2 and be refused from then on
  for (int k = 0; k < 200000 && clock.speed_factor() < S(2); ++k)
    refused += ramp.advance(clock, S(0.01)) != rlc::ClockStatus::kOk;
  EXPECT_LE(refused, 200000);
  EXPECT_EQ(ramp.advance(clock, S(0.01)), rlc::ClockStatus::kInvalidSpeed);
  EXPECT_LE(clock.speed_factor(), S(2));
  EXPECT_THROW(rlc::GaitSpeedRamp<S>(S(0)), rlc::ConfigError);
}

}  // namespace
