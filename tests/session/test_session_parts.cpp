// The session's parts: the SPSC ring, the seqlock snapshot, configuration
// errors, the deadline accounting that latches kDeadlineMiss, and the
// per-cycle metrics.
#include "session_fixture.hpp"

#include <rlc/session/cycle_metrics.hpp>

#include <cmath>
#include <limits>
#include <thread>

namespace {

using namespace rlc;
using rlc::test::command;
using rlc::test::Plc;
using rlc::test::quick_session;
using K = OperatorCommandKind;

TEST(SessionParts, SpscRingIsFifoAcrossThreadsAndRefusesWhenFull) {
  EXPECT_THROW(SpscRing<int>(0), ConfigError);
  EXPECT_THROW(SpscRing<int>(1), ConfigError);
  EXPECT_THROW(SpscRing<int>(48), ConfigError);
  SpscRing<int> small(2);
  EXPECT_TRUE(small.try_push(1));
  EXPECT_TRUE(small.try_push(2));
  EXPECT_FALSE(small.try_push(3));  // full: refused, not overwritten
  int v = 0;
  ASSERT_TRUE(small.try_pop(v));
  EXPECT_EQ(v, 1);
  ASSERT_TRUE(small.try_pop(v));
  EXPECT_EQ(v, 2);
  EXPECT_FALSE(small.try_pop(v));

  constexpr std::uint64_t kCount = 200'000;
  SpscRing<std::uint64_t> ring(64);
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kCount;)
      if (ring.try_push(i)) ++i;
  });
  std::uint64_t expected = 0, got = 0;
  bool in_order = true;
  while (expected < kCount)
    if (ring.try_pop(got)) in_order = in_order && got == expected++;
  producer.join();
  EXPECT_TRUE(in_order);
  EXPECT_EQ(ring.size(), 0u);
}

struct Pattern {
  std::uint64_t a{0};
  std::array<std::uint64_t, 37> copies{};  // every word must equal a: a torn read would not
};

TEST(SessionParts, SeqlockReadsAreNeverTorn) {
  Seqlock<Pattern> lock;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    Pattern p;
    for (std::uint64_t i = 1; i <= 500'000; ++i) {
      p.a = i;
      p.copies.fill(i);
      lock.publish(p);
    }
    done = true;
  });
  std::uint64_t reads = 0, torn = 0, last = 0, backwards = 0;
  while (!done.load()) {
    const Pattern p = lock.read();
    for (auto c : p.copies) torn += c != p.a;
    backwards += p.a < last;
    last = p.a;
    ++reads;
  }
  writer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_EQ(lock.read().a, 500'000u);
  EXPECT_GT(reads, 0u);
}

TEST(SessionParts, BadSessionSettingsNameTheField) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  const auto expect_field = [&](SessionConfig cfg, const std::string& field) {
    try {
      with_session(sc, plc, cfg, [](auto&) {});
      ADD_FAILURE() << field << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  SessionConfig c;
  c.ramp_s = 0;
  expect_field(c, "session.ramp_s");
  c = {};
  c.guidance = 1.0 + 1e-12;
  expect_field(c, "session.guidance");
  c = {};
  for (const double bad : {-0.001, 60.001, std::nan("")}) {
    c.max_late_s = bad;
    expect_field(c, "session.max_late_s");
    c = {};
  }
  c.late_fraction = 0;
  expect_field(c, "session.late_fraction");
  c = {};
  c.mailbox_capacity = 100;
  expect_field(c, "session.mailbox_capacity");
  c = {};
  c.log_path = "/proc/no/such/dir/log.csv";
  try {
    with_session(sc, plc, c, [](auto&) {});
    ADD_FAILURE() << "unwritable log accepted";
  } catch (const SessionLogError& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/no/such/dir/log.csv.partial"), std::string::npos)
        << e.what();
  }
  // The PD controller learns nothing: a profile path is refused at configuration.
  Scenario pd = sc;
  pd.controller.type = "pd";
  c = {};
  c.profile_path = "/tmp/x.rlcprof";
  try {
    with_session(pd, plc, c, [](auto&) {});
    ADD_FAILURE() << "profile for PD accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("session.profile_path"), std::string::npos) << e.what();
  }
  // The runner must pace at the control period.
  with_session(sc, plc, SessionConfig{}, [](auto& s) {
    RunnerConfig r;
    r.period = std::chrono::microseconds(999);
    EXPECT_THROW((void)s.run(r, 1), ConfigError);
  });
}

// The supervisor judges the bounds the loop writes within, and its period is
// the loop's: a session whose supervisor disagrees with the solver or the loop
// is refused at configuration, naming the field.
TEST(SessionParts, SupervisorMustAgreeWithTheSolverAndTheLoop) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  using Trajectory = SoftStartTrajectory<double, 2, ScenarioGait>;
  using Controller = RepetitiveLearningController<double, 2, Trajectory>;
  using Session = TherapySession<ScenarioGait, Controller, BoundedTensionSolver<double>, Plc>;
  const auto build = [&](const SupervisorConfig<double, 2, 6>& sup) {
    Session s(
        sc.joint_trajectory(), [&](const Trajectory& t) { return Controller(t, sc.rlc_gains()); },
        BoundedTensionSolver<double>(sc.tension_limits()), plc, sc.rope_geometry(),
        sc.control_loop_config(), sup, SessionConfig{});
  };
  EXPECT_NO_THROW(build(sc.supervisor_config()));
  const auto expect_field = [&](SupervisorConfig<double, 2, 6> sup, const std::string& field) {
    try {
      build(sup);
      ADD_FAILURE() << field << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  auto sup = sc.supervisor_config();
  sup.tension.min_n[3] += 1.0;
  expect_field(sup, "supervisor.tension.min_n[3]");
  sup = sc.supervisor_config();
  sup.tension.max_n[5] -= 1.0;
  expect_field(sup, "supervisor.tension.max_n[5]");
  sup = sc.supervisor_config();
  sup.period_s *= 2;
  expect_field(sup, "supervisor.period_s");
}

// A period is late when it starts more than late_fraction × dt after its
// deadline, or when deadlines were skipped; late periods in a row for longer
// than max_late_s (3 periods at 1 ms) latch kDeadlineMiss (the safe output in
// that period).
TEST(SessionParts, DeadlineMissesPastTheBudgetLatchAFault) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  SessionConfig cfg = quick_session(0.5);
  cfg.max_late_s = 0.003;
  with_session(sc, plc, cfg, [&](auto& s) {
    const std::int64_t dt = 1'000'000;
    std::int64_t deadline = 1'000'000'000;
    const auto period = [&](std::int64_t latency_ns, std::int64_t advance = 1) {
      deadline += advance * dt;
      PeriodInfo p{0, std::chrono::nanoseconds(latency_ns), deadline};
      return s.step(&p);
    };
    (void)period(0);
    ASSERT_EQ(s.handle(command(K::kStart)), CommandStatus::kOk);
    for (int k = 0; k < 100; ++k) ASSERT_FALSE(period(10'000).late);
    // Exactly on the threshold is not late; just above it is.
    EXPECT_FALSE(period(dt / 2).late);
    EXPECT_TRUE(period(dt / 2 + 1).late);
    // Three late periods in a row are tolerated, an on-time one resets the count.
    EXPECT_TRUE(period(dt).late);
    EXPECT_TRUE(period(dt).late);
    EXPECT_FALSE(period(0).late);
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(period(dt).late);
    EXPECT_FALSE(s.supervisor().faulted());
    EXPECT_EQ(s.status().consecutive_late, 3);
    // The fourth latches, and its own output is the preload.
    const auto r = period(dt);
    EXPECT_TRUE(s.supervisor().faulted());
    EXPECT_EQ(s.supervisor().fault().reason, FaultReason::kDeadlineMiss);
    EXPECT_TRUE(r.loop.safe_output);
    EXPECT_EQ(r.state, SessionState::kFault);
  });
  // Skipped deadlines (an overrun lost whole periods) count as late periods.
  Plc plc2(simulated_plc_config(sc), sc.disturbance_model());
  with_session(sc, plc2, cfg, [&](auto& s) {
    std::int64_t deadline = 0;
    PeriodInfo p{0, std::chrono::nanoseconds(0), deadline};
    (void)s.step(&p);
    p.deadline_ns += 4 * 1'000'000;  // three deadlines skipped
    EXPECT_TRUE(s.step(&p).late);
    EXPECT_FALSE(s.supervisor().faulted());
    EXPECT_EQ(s.status().skipped_deadlines, 3u);
    p.deadline_ns += 5 * 1'000'000;  // four more: past the budget of 3
    (void)s.step(&p);
    EXPECT_EQ(s.supervisor().fault().reason, FaultReason::kDeadlineMiss);
  });
  // The window is the whole periods within max_late_s: just under 3 ms
  // tolerates 2 late periods in a row, 0 none.
  for (const auto& [window_s, tolerated] : {std::pair{0.0029999, 2}, {0.0, 0}}) {
    Plc plc3(simulated_plc_config(sc), sc.disturbance_model());
    cfg.max_late_s = window_s;
    with_session(sc, plc3, cfg, [&](auto& s) {
      std::int64_t deadline = 0;
      for (int k = 0; k <= tolerated + 1; ++k) {
        EXPECT_FALSE(s.supervisor().faulted()) << window_s << " late period " << k;
        deadline += 1'000'000;
        PeriodInfo p{0, std::chrono::nanoseconds(k == 0 ? 0 : 1'000'000), deadline};
        (void)s.step(&p);
      }
      EXPECT_EQ(s.supervisor().fault().reason, FaultReason::kDeadlineMiss) << window_s;
    });
  }
}

// Per-cycle RMS against the sum written out by hand: a cycle's RMS appears
// when the next cycle's first report arrives, a report without feedback (NaN
// θ) adds no sample, and the tension range covers every rope of every report.
TEST(SessionParts, CycleMetricsAreTheRmsOfEachCompletedCycle) {
  SessionCycleMetrics m;
  LoopReport<double> r;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Cycle 0: errors (0.1, -0.2), (0.3, 0.0), and one period without feedback.
  r.cycle = 0;
  r.desired_position_rad << 1.0, 2.0;
  r.tension_n.setConstant(20.0);
  r.position_rad << 1.1, 1.8;
  EXPECT_FALSE(m.add(r));
  r.position_rad << 1.3, 2.0;
  r.tension_n[4] = 95.5;
  EXPECT_FALSE(m.add(r));
  r.position_rad << nan, nan;
  r.tension_n[2] = 10.25;
  EXPECT_FALSE(m.add(r));
  EXPECT_EQ(m.cycles_completed(), 0);
  // Cycle 1 begins: cycle 0 is complete.
  r.cycle = 1;
  r.position_rad << 1.0, 2.5;
  r.tension_n.setConstant(30.0);
  EXPECT_TRUE(m.add(r));
  EXPECT_EQ(m.cycles_completed(), 1);
  EXPECT_NEAR(m.last_rms_rad()[0], std::sqrt((0.01 + 0.09) / 2), 1e-15);
  EXPECT_NEAR(m.last_rms_rad()[1], std::sqrt((0.04 + 0.0) / 2), 1e-15);
  EXPECT_EQ(m.min_tension_n(), 10.25);
  EXPECT_EQ(m.max_tension_n(), 95.5);
  // Cycle 2 begins: cycle 1 had the one sample (0, 0.5).
  r.cycle = 2;
  EXPECT_TRUE(m.add(r));
  EXPECT_EQ(m.last_rms_rad()[0], 0.0);
  EXPECT_NEAR(m.last_rms_rad()[1], 0.5, 1e-15);
  // A cycle without any sample completes nothing.
  r.cycle = 3;
  r.position_rad << nan, nan;
  EXPECT_TRUE(m.add(r));  // cycle 2 had one
  r.cycle = 4;
  EXPECT_FALSE(m.add(r));
  EXPECT_EQ(m.cycles_completed(), 3);
}

}  // namespace
