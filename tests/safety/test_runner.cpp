// Fixed-rate runner: statistics consistent with an independent clock and with
// each other; overruns counted; bounded runs; real-time requests reported
// (granted or not) and undone. Tolerances are generous: CI machines are noisy.
#include <gtest/gtest.h>

#include <rlc/runtime/fixed_rate_runner.hpp>

#include "alloc_counter.hpp"

#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#if defined(__SANITIZE_ADDRESS__)
#define RLC_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define RLC_TEST_ASAN 1
#endif
#endif

namespace {

using namespace std::chrono_literals;

TEST(FixedRateRunner, MeanPeriodMatchesTheRequestAt1kHz) {
  rlc::FixedRateRunner runner(rlc::RunnerConfig{});
  std::int64_t calls = 0;
  std::int64_t last_index = -1;
  bool indices_consecutive = true;
  const auto t0 = std::chrono::steady_clock::now();
  const auto st = runner.run(
      [&](const rlc::PeriodInfo& p) noexcept {
        indices_consecutive = indices_consecutive && p.index == last_index + 1;
        last_index = p.index;
        ++calls;
        return true;
      },
      200);
  const double wall_ns =
      double(std::chrono::nanoseconds(std::chrono::steady_clock::now() - t0).count());
  EXPECT_EQ(calls, 200);
  EXPECT_TRUE(indices_consecutive);
  EXPECT_EQ(st.periods, 200);
  EXPECT_EQ(st.requested_period_ns, 1e6);
  // 199 wake-to-wake intervals; absolute deadlines keep the mean on 1 ms
  // unless deadlines were skipped.
  // Skipped deadlines (a loaded machine) lengthen the run by whole periods.
  const double expected_mean = (199.0 + double(st.missed_deadlines)) / 199.0 * 1e6;
  EXPECT_NEAR(st.mean_period_ns, expected_mean, 0.25e6) << st.summary();
  EXPECT_LE(st.min_period_ns, st.mean_period_ns);
  EXPECT_GE(st.max_period_ns, st.mean_period_ns);
  EXPECT_GE(st.stddev_period_ns, 0.0);
  EXPECT_GE(st.mean_latency_ns, 0.0);
  EXPECT_LE(st.mean_latency_ns, st.max_latency_ns);
  EXPECT_LE(st.mean_step_ns, st.max_step_ns);
  // Internal consistency: elapsed = sum of the 199 periods (mean·199), and an
  // outside clock sees at least that and about 200 ms in total.
  EXPECT_NEAR(st.elapsed_ns, st.mean_period_ns * 199, 0.01 * st.elapsed_ns + st.max_step_ns);
  EXPECT_GE(wall_ns, st.elapsed_ns);
  EXPECT_GT(wall_ns, 0.199e9 * 0.95);
  EXPECT_GE(st.jitter_ns(), 0.0);
  EXPECT_NE(st.summary().find("200 periods"), std::string::npos) << st.summary();
}

TEST(FixedRateRunner, AbsoluteDeadlinesDoNotDriftWithStepTime) {
  // A step that takes ~0.4 ms of a 2 ms period: a relative sleep would give
  // 2.4 ms periods; absolute deadlines keep 2 ms.
  rlc::RunnerConfig c;
  c.period = 2ms;
  rlc::FixedRateRunner runner(c);
  const auto st = runner.run(
      [](const rlc::PeriodInfo&) noexcept {
        const auto until = std::chrono::steady_clock::now() + 400us;
        while (std::chrono::steady_clock::now() < until) {
        }
        return true;
      },
      100);
  EXPECT_GT(st.mean_step_ns, 0.35e6);
  if (st.missed_deadlines == 0) {
    EXPECT_NEAR(st.mean_period_ns, 2e6, 0.2e6) << st.summary();
  }
}

TEST(FixedRateRunner, OverrunsAreCountedAndMissedDeadlinesSkipped) {
  rlc::FixedRateRunner runner(rlc::RunnerConfig{});
  const auto st = runner.run(
      [](const rlc::PeriodInfo& p) noexcept {
        if (p.index == 10) std::this_thread::sleep_for(3500us);  // 3.5 periods late
        return true;
      },
      30);
  EXPECT_EQ(st.periods, 30);
  EXPECT_GE(st.overruns, 1);
  EXPECT_GE(st.missed_deadlines, 2) << st.summary();
  EXPECT_GE(st.max_step_ns, 3.5e6);
  EXPECT_GE(st.max_period_ns, 3.5e6);
}

TEST(FixedRateRunner, StopsOnTheFlagOrWhenStepSaysSo) {
  rlc::FixedRateRunner runner(rlc::RunnerConfig{});
  std::atomic<bool> stop{false};
  const auto a = runner.run(
      [&](const rlc::PeriodInfo& p) noexcept {
        if (p.index == 49) stop = true;
        return true;
      },
      1000, &stop);
  EXPECT_EQ(a.periods, 50);
  const auto b = runner.run([](const rlc::PeriodInfo& p) noexcept { return p.index < 9; }, 1000);
  EXPECT_EQ(b.periods, 10);
  // Flag already set: nothing runs.
  const auto c = runner.run([](const rlc::PeriodInfo&) noexcept { return true; }, 1000, &stop);
  EXPECT_EQ(c.periods, 0);
}

TEST(FixedRateRunner, AllocationsDoNotGrowWithThePeriods) {
  rlc::FixedRateRunner runner(rlc::RunnerConfig{});
  const auto count = [&](int n) {
    rlc::test::AllocationCounter counter;
    runner.run([](const rlc::PeriodInfo&) noexcept { return true; }, n);
    return counter.count();
  };
  const auto few = count(5);
  const auto many = count(100);
  EXPECT_EQ(few, many);  // set-up only (the status message), nothing per period
}

TEST(FixedRateRunner, RealtimeRequestsAreReportedAndUndone) {
  int policy_before = -1;
  sched_param param_before{};
  pthread_getschedparam(pthread_self(), &policy_before, &param_before);

  rlc::RunnerConfig c;
  c.realtime_priority = true;
  c.fifo_priority = 10;
#if !defined(RLC_TEST_ASAN)
  c.lock_memory = true;  // under ASan mlockall would try to lock the whole shadow memory
#endif
  rlc::FixedRateRunner runner(c);
  int policy_inside = -1;
  const auto st = runner.run(
      [&](const rlc::PeriodInfo&) noexcept {
        sched_param p{};
        pthread_getschedparam(pthread_self(), &policy_inside, &p);
        return true;
      },
      20);
  EXPECT_EQ(st.periods, 20);
  const auto& rt = runner.realtime_status();
  EXPECT_TRUE(rt.fifo_requested);
  if (rt.fifo_active) {
    EXPECT_EQ(policy_inside, SCHED_FIFO);
    EXPECT_NE(rt.message.find("SCHED_FIFO priority 10: active"), std::string::npos) << rt.message;
  } else {
    EXPECT_NE(rt.fifo_errno, 0);
    EXPECT_NE(rt.message.find("not permitted"), std::string::npos) << rt.message;
    EXPECT_NE(rt.message.find("default scheduler"), std::string::npos) << rt.message;
  }
  if (c.lock_memory) {
    EXPECT_TRUE(rt.lock_requested);
    EXPECT_NE(rt.message.find("mlockall"), std::string::npos) << rt.message;
    if (!rt.memory_locked) {
      EXPECT_NE(rt.lock_errno, 0);
    }
  }
  std::printf("realtime: %s\n", rt.message.c_str());
  // Restored afterwards.
  int policy_after = -1;
  sched_param param_after{};
  pthread_getschedparam(pthread_self(), &policy_after, &param_after);
  EXPECT_EQ(policy_after, policy_before);
  EXPECT_EQ(param_after.sched_priority, param_before.sched_priority);
}

TEST(FixedRateRunner, NotRequestedMeansNotTouched) {
  rlc::FixedRateRunner runner(rlc::RunnerConfig{});
  runner.run([](const rlc::PeriodInfo&) noexcept { return true; }, 2);
  const auto& rt = runner.realtime_status();
  EXPECT_FALSE(rt.fifo_active);
  EXPECT_FALSE(rt.memory_locked);
  EXPECT_NE(rt.message.find("SCHED_FIFO: not requested"), std::string::npos) << rt.message;
}

TEST(FixedRateRunner, ConfigurationIsValidated) {
  rlc::RunnerConfig c;
  c.period = 0ns;
  try {
    rlc::FixedRateRunner r(c);
    ADD_FAILURE();
  } catch (const rlc::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("runner.period_ns"), std::string::npos);
  }
  c.period = 1ms;
  c.realtime_priority = true;
  c.fifo_priority = 0;
  try {
    rlc::FixedRateRunner r(c);
    ADD_FAILURE();
  } catch (const rlc::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("runner.fifo_priority"), std::string::npos);
  }
}

}  // namespace
