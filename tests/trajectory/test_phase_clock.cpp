#include <gtest/gtest.h>

#include <rlc/trajectory/phase_clock.hpp>

#include "alloc_counter.hpp"

#include <cmath>

namespace {

constexpr double kTwoPi = 2 * 3.14159265358979323846;

TEST(PhaseClock, AdvancesAtOmegaOverTwoPi) {
  rlc::GaitPhaseClock<double> clock(2.094);
  const double period = kTwoPi / 2.094;
  for (int k = 0; k < 10000; ++k) ASSERT_EQ(clock.advance(0.001), rlc::ClockStatus::kOk);
  // 10 s = 3 full cycles + a remainder.
  const double cycles = 10.0 / period;
  EXPECT_EQ(clock.cycle(), static_cast<long>(std::floor(cycles)));
  EXPECT_NEAR(clock.phase(), cycles - std::floor(cycles), 1e-10);
  EXPECT_NEAR(clock.elapsed_s(), 10.0, 1e-9);
}

TEST(PhaseClock, SpeedChangeKeepsPhaseContinuousAndChangesRate) {
  rlc::GaitPhaseClock<double> clock(2.094);
  for (int k = 0; k < 1234; ++k) ASSERT_EQ(clock.advance(0.001), rlc::ClockStatus::kOk);
  const double before = clock.phase();
  ASSERT_EQ(clock.set_speed(0.8), rlc::ClockStatus::kOk);
  EXPECT_EQ(clock.phase(), before);
  ASSERT_EQ(clock.advance(0.001), rlc::ClockStatus::kOk);
  EXPECT_NEAR(clock.phase() - before, 0.8 * 2.094 / kTwoPi * 0.001, 1e-15);
}

TEST(PhaseClock, BadInputLeavesClockUnchanged) {
  rlc::GaitPhaseClock<float> clock(2.0f, 1.0f, 1.5f);
  ASSERT_EQ(clock.advance(0.3f), rlc::ClockStatus::kOk);
  const float phase = clock.phase();
  EXPECT_EQ(clock.advance(0.0f), rlc::ClockStatus::kInvalidStep);
  EXPECT_EQ(clock.advance(-1.0f), rlc::ClockStatus::kInvalidStep);
  EXPECT_EQ(clock.advance(std::nanf("")), rlc::ClockStatus::kInvalidStep);
  EXPECT_EQ(clock.set_speed(2.0f), rlc::ClockStatus::kInvalidSpeed);
  EXPECT_EQ(clock.set_speed(-0.1f), rlc::ClockStatus::kInvalidSpeed);
  EXPECT_EQ(clock.set_speed(INFINITY), rlc::ClockStatus::kInvalidSpeed);
  EXPECT_EQ(clock.phase(), phase);
  EXPECT_EQ(clock.speed_factor(), 1.0f);
  EXPECT_THROW(rlc::GaitPhaseClock<double>(0.0), rlc::ConfigError);
  EXPECT_THROW(rlc::GaitPhaseClock<double>(2.0, 3.0, 2.0), rlc::ConfigError);
}

TEST(PhaseClock, HugeStepCountsCyclesWithoutLooping) {
  // 1e8 s at 2.094 rad/s is 3.33e7 cycles in one call: counted, not looped.
  rlc::GaitPhaseClock<float> clock(2.094f);
  ASSERT_EQ(clock.advance(1e8f), rlc::ClockStatus::kOk);
  EXPECT_NEAR(static_cast<double>(clock.cycle()), 1e8 * 2.094 / kTwoPi,
              1e8 * 2.094 / kTwoPi * 1e-6);
  EXPECT_GE(clock.phase(), 0.0f);
  EXPECT_LT(clock.phase(), 1.0f);
  // A step of more cycles than an int64 counts is refused, clock unchanged.
  rlc::GaitPhaseClock<double> big(2.094);
  EXPECT_EQ(big.advance(1e300), rlc::ClockStatus::kInvalidStep);
  EXPECT_EQ(big.cycle(), 0);
  EXPECT_EQ(big.elapsed_s(), 0.0);
}

TEST(PhaseClock, FloatPhaseStaysInUnitIntervalOverManyCycles) {
  rlc::GaitPhaseClock<float> clock(2.094f);
  rlc::test::AllocationCounter counter;
  for (int k = 0; k < 300000; ++k) {  // 100 cycles
    ASSERT_EQ(clock.advance(0.001f), rlc::ClockStatus::kOk);
    ASSERT_GE(clock.phase(), 0.0f);
    ASSERT_LT(clock.phase(), 1.0f);
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_NEAR(static_cast<double>(clock.cycle()) + clock.phase(), 300.0 * 2.094 / kTwoPi, 0.02);
}

}  // namespace
