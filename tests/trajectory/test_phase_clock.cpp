#include <gtest/gtest.h>

#include <rlc/trajectory/phase_clock.hpp>

#include "alloc_counter.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>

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

// 10 simulated hours at 1 kHz (3.6e7 advances of 1 ms) with a speed change
// half-way, against wall time: tick k is at exactly k ms. The exact phase is
// computed in long double from the Scalar values the clock was given
// (ω, speed as Scalar, converted exactly), the exact time in integers. The
// clock may be off by phase()'s one rounding to Scalar (≤ 2^-digits cycle)
// and nothing more: checked every simulated second, so drift growth would
// show long before the end.
template <typename S>
void run_ten_hours_at_1khz() {
  constexpr std::int64_t kSteps = 36'000'000;  // 10 h
  constexpr std::int64_t kSwitch = kSteps / 2;
  const S omega = S(2.094), speed0 = S(1), speed1 = S(0.8);
  const S dt = S(0.001);  // float: 1.0000000475 ms, which the clock rounds to 1 ms
  rlc::GaitPhaseClock<S> clock(omega, speed0);
  const long double two_pi = 2.0L * 3.141592653589793238462643383279502884L;
  const long double rate0 = static_cast<long double>(speed0) * omega / two_pi;  // cycles/s
  const long double rate1 = static_cast<long double>(speed1) * omega / two_pi;
  const long double eps = std::numeric_limits<S>::epsilon();  // 2^(1-digits)
  long double worst_phase = 0, worst_time = 0;
  for (std::int64_t k = 1; k <= kSteps; ++k) {
    if (k == kSwitch + 1) {
      const S before = clock.phase();
      ASSERT_EQ(clock.set_speed(speed1), rlc::ClockStatus::kOk);
      ASSERT_EQ(clock.phase(), before);  // φ continuous across the change
    }
    if (clock.advance(dt) != rlc::ClockStatus::kOk) FAIL() << "advance refused at step " << k;
    if (k % 1000 != 0) continue;
    const long double t_s = static_cast<long double>(k) / 1000;  // wall time, exact
    const long double cycles =
        k <= kSwitch
            ? t_s * rate0
            : (kSwitch / 1000.0L) * rate0 + (static_cast<long double>(k - kSwitch) / 1000) * rate1;
    const long double got = static_cast<long double>(clock.cycle()) + clock.phase();
    worst_phase = std::max(worst_phase, std::fabs(got - cycles));
    ASSERT_LT(clock.phase(), S(1));
    ASSERT_EQ(clock.elapsed_ns(), k * 1'000'000);
    // elapsed_s(): one rounding of t to Scalar, relative ε/2.
    worst_time =
        std::max(worst_time, std::fabs(static_cast<long double>(clock.elapsed_s()) - t_s) / t_s);
  }
  char worst[32];
  std::snprintf(worst, sizeof worst, "%.3e", static_cast<double>(worst_phase));
  ::testing::Test::RecordProperty("worst_phase_error_cycles", worst);
  // phase() rounds down to 2^-digits = ε/2; the fixed-point sum adds < 1e-11.
  EXPECT_LE(worst_phase, eps / 2 + 1e-11L) << "worst " << static_cast<double>(worst_phase);
  EXPECT_LE(worst_time, eps / 2) << "worst relative " << static_cast<double>(worst_time);
  // 10 h at 1× then 0.8×: 6 786 full cycles (2.094 rad/s ≈ 0.33327 Hz).
  EXPECT_EQ(clock.cycle(),
            static_cast<std::int64_t>(std::floor(18000.0L * rate0 + 18000.0L * rate1)));
}

TEST(PhaseClock, FloatTenHoursAt1kHzMatchesWallTime) {
  run_ten_hours_at_1khz<float>();
}
TEST(PhaseClock, DoubleTenHoursAt1kHzMatchesWallTime) {
  run_ten_hours_at_1khz<double>();
}

// Periods that are whole nanoseconds are kept exactly; the step is rounded to
// the nearest ns, and a step below 0.5 ns is refused (clock unchanged).
TEST(PhaseClock, TimeIsCountedInWholeNanoseconds) {
  rlc::GaitPhaseClock<double> clock(2.094);
  ASSERT_EQ(clock.advance(0.00025), rlc::ClockStatus::kOk);  // 4 kHz
  EXPECT_EQ(clock.elapsed_ns(), 250'000);
  ASSERT_EQ(clock.advance(1.4e-9), rlc::ClockStatus::kOk);  // rounds to 1 ns
  EXPECT_EQ(clock.elapsed_ns(), 250'001);
  const double phase = clock.phase();
  EXPECT_EQ(clock.advance(0.4e-9), rlc::ClockStatus::kInvalidStep);
  EXPECT_EQ(clock.elapsed_ns(), 250'001);
  EXPECT_EQ(clock.phase(), phase);
  rlc::GaitPhaseClock<float> f(2.094f);
  for (int k = 0; k < 1000; ++k) ASSERT_EQ(f.advance(0.001f), rlc::ClockStatus::kOk);
  EXPECT_EQ(f.elapsed_ns(), 1'000'000'000);  // 1000 × 0.001f is exactly 1 s
  EXPECT_EQ(f.elapsed_s(), 1.0f);
}

TEST(PhaseClock, ResetPhaseAndStatusNames) {
  rlc::GaitPhaseClock<float> clock(2.094f);
  clock.reset(0.75f);
  EXPECT_EQ(clock.phase(), 0.75f);
  clock.reset(1.25f);  // wrapped
  EXPECT_EQ(clock.phase(), 0.25f);
  clock.reset(-0.25f);
  EXPECT_EQ(clock.phase(), 0.75f);
  EXPECT_EQ(clock.cycle(), 0);
  EXPECT_EQ(rlc::to_string(rlc::ClockStatus::kOk), "ok");
  EXPECT_EQ(rlc::to_string(rlc::ClockStatus::kInvalidStep), "invalid_step");
  EXPECT_EQ(rlc::to_string(rlc::ClockStatus::kInvalidSpeed), "invalid_speed");
}

}  // namespace
