// The session against the PLC's side of the contract (docs/s7-data-blocks.md,
// plc/README.md), in process: torn feedback, a latched PLC fault, drives not
// referenced, a slack rope, a PLC slower than the loop, the watchdog between
// two sessions, the command at a fault and at the end, the profile after every
// cycle, the log on disk. Each expectation comes from the contract's text.
#include "session_fixture.hpp"

#include <rlc/learning/learned_profile.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace rlc {
namespace {

using K = OperatorCommandKind;
using test::command;
using test::periods_to;
using test::Plc;
using test::quick_session;
using test::ScratchDir;
using test::start_training;

template <typename R>
bool all_at_preload(const R& r, double t_min) {
  return (r.loop.tension_n.array() == t_min).all();
}

// Torn blocks (the head of one PLC cycle, the tail of the next) are refused
// every time: counted, no controller runs on them, no fault inside the window.
TEST(SessionPlc, TornFeedbackIsDetectedEveryTimeAndNeverReachesTheController) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  with_session(sc, plc, quick_session(), [&](auto& s) {
    ASSERT_TRUE(start_training(s));
    const auto torn_before = s.status().torn_blocks;
    int injected = 0;
    for (int k = 0; k < 3000; ++k) {
      const bool tear = k % 10 == 3;
      if (tear) plc.tear_reads(1), ++injected;
      const auto r = s.step();
      ASSERT_EQ(r.state, SessionState::kTraining) << s.supervisor().fault().message();
      if (tear) {
        EXPECT_EQ(r.loop.read_status, TransportStatus::kTornBlock) << k;
        EXPECT_FALSE(r.loop.controller_ran) << k;
        EXPECT_TRUE(r.loop.held_last) << k;  // the last supervised command, not the preload
      } else {
        EXPECT_EQ(r.loop.read_status, TransportStatus::kOk) << k;
      }
    }
    EXPECT_EQ(s.status().torn_blocks - torn_before, std::uint64_t(injected));
    EXPECT_EQ(injected, 300);
  });
}

// Torn reads beyond the stale window are no fresh feedback: the fault names
// the failing reads, never corrupt data.
TEST(SessionPlc, TornFeedbackBeyondTheWindowLatchesFeedbackTimeout) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  with_session(sc, plc, quick_session(), [&](auto& s) {
    ASSERT_TRUE(start_training(s));
    plc.tear_reads(1000);
    const long n = periods_to(s, SessionState::kFault);
    EXPECT_EQ(n, sc.supervisor_config().max_stale_periods + 1);
    EXPECT_EQ(s.supervisor().fault().reason, FaultReason::kFeedbackTimeout);
    EXPECT_EQ(s.supervisor().fault().detail, int(TransportStatus::kTornBlock));
  });
}

// The PLC's watchdog latched (a previous PC stopped mid-torque): the session
// refuses to start, the message names the bit, nothing clears it by itself;
// the operator's fault reset writes mode 3 and then the session trains.
TEST(SessionPlc, LatchedPlcFaultIsRefusedNamingItAndClearedOnlyByTheReset) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  plc.enable_watchdog(true);
  BasicCommandBlock<double> torque;
  torque.mode = PlcMode::kTorque;
  torque.leg_enable_mask = 1;
  torque.watchdog_ms = 50;
  torque.tension_n[0].setConstant(20);
  ASSERT_EQ(plc.write_command(torque, Deadline{}), TransportStatus::kOk);
  plc.idle_for(0.049);  // 49 ms: within the watchdog time
  BasicFeedbackBlock<double> fb;
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);  // 50 ms
  EXPECT_EQ(fb.fault_bits & plc_fault::kWatchdog, 0u);
  plc.idle_for(0.001);  // 51 ms: longer than 50
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  ASSERT_NE(fb.fault_bits & plc_fault::kWatchdog, 0u);
  ASSERT_NE(fb.status_word & plc_status::kWatchdogExpired, 0u);

  with_session(sc, plc, quick_session(), [&](auto& s) {
    EXPECT_EQ(s.step().state, SessionState::kFault);
    EXPECT_EQ(s.supervisor().fault().reason, FaultReason::kPlcFault);
    const std::string why = s.status().fault().message();
    EXPECT_NE(why.find("command watchdog (bit 17)"), std::string::npos) << why;
    EXPECT_EQ(s.handle(command(K::kStart)), CommandStatus::kWrongState);
    for (int k = 0; k < 2000; ++k) {
      const auto r = s.step();
      ASSERT_EQ(r.state, SessionState::kFault);
      ASSERT_NE(s.loop().command().mode, PlcMode::kTorque);
      ASSERT_NE(s.loop().command().mode, PlcMode::kFaultReset);  // never by itself
    }
    ASSERT_EQ(s.handle(command(K::kResetFault)), CommandStatus::kOk);
    (void)s.step();
    EXPECT_EQ(s.loop().command().mode, PlcMode::kFaultReset);
    EXPECT_EQ(s.handle(command(K::kStart)), CommandStatus::kOk);
    EXPECT_GT(periods_to(s, SessionState::kTraining), 0) << s.supervisor().fault().message();
  });
}

// Not referenced: the session waits in soft start and never writes mode
// torque; once the PLC reports referenced, it trains.
TEST(SessionPlc, NotReferencedMeansNoTorqueCommandIsEverWritten) {
  const Scenario sc = test::session_scenario();
  for (const bool referenced_missing : {true, false}) {
    Plc plc(simulated_plc_config(sc), sc.disturbance_model());
    if (referenced_missing)
      plc.set_referenced(false);
    else
      plc.set_drives_enabled(false);
    with_session(sc, plc, quick_session(), [&](auto& s) {
      (void)s.step();
      ASSERT_EQ(s.handle(command(K::kStart)), CommandStatus::kOk);
      for (int k = 0; k < 1000; ++k) {  // 1 s: the leg settles under the preload meanwhile
        const auto r = s.step();
        ASSERT_EQ(r.state, SessionState::kSoftStart) << s.supervisor().fault().message();
        ASSERT_EQ(s.loop().command().mode, PlcMode::kIdle) << k;
        ASSERT_FALSE(r.loop.controller_ran);
        ASSERT_TRUE(s.status().awaiting_plc);
        ASSERT_FALSE(s.status().plc_ready);
      }
      plc.set_referenced(true);
      plc.set_drives_enabled(true);
      EXPECT_GT(periods_to(s, SessionState::kTraining), 0);
    });
  }
}

// A rope goes slack in training: its load cell reads 0 while the command asks
// for tens of newtons; the fault names that rope within the configured time.
TEST(SessionPlc, SlackRopeLatchesAFaultNamingTheRope) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  with_session(sc, plc, quick_session(), [&](auto& s) {
    ASSERT_TRUE(start_training(s));
    // The rope pulling hardest now (well above the 25 N tolerance).
    Eigen::Index rope = 0;
    const double t = s.loop().command().tension_n[0].maxCoeff(&rope);
    ASSERT_GT(t, sc.safety.rope_force_tolerance_n + 10);
    plc.set_rope_slack(int(rope), true);
    const long n = periods_to(s, SessionState::kFault);
    ASSERT_GT(n, 0);
    const auto& f = s.supervisor().fault();
    EXPECT_EQ(f.reason, FaultReason::kRopeForce);
    EXPECT_EQ(f.index, int(rope));
    EXPECT_EQ(f.value, 0.0);  // the load cell of a slack rope
    // Detected after rope_force_time_s (+ the echo and the measuring period),
    // long before the tracking error would notice.
    EXPECT_LE(double(n) * sc.simulation.dt_s, sc.safety.rope_force_time_s + 0.01);
    EXPECT_GE(double(n) * sc.simulation.dt_s, sc.safety.rope_force_time_s);
    EXPECT_NE(s.status().fault().message().find("rope " + std::to_string(rope)), std::string::npos);
    EXPECT_EQ(s.loop().command().fault_bits, controller_fault::kRopeForce);
  });
}

// A PLC that takes over every other command: with the hold window the ropes
// keep the last supervised tensions; with none they drop to the preload every
// other period (the square wave).
TEST(SessionPlc, PlcEchoingEveryOtherPeriodGetsNoPreloadSquareWave) {
  for (const double hold_s : {0.002, 0.0}) {
    Scenario sc = test::session_scenario();
    sc.loop.max_sequence_lag = 1;
    sc.safety.hold_last_command_s = hold_s;
    Plc plc(simulated_plc_config(sc), sc.disturbance_model());
    plc.echo_every(2);
    with_session(sc, plc, quick_session(), [&](auto& s) {
      ASSERT_TRUE(start_training(s)) << s.supervisor().fault().message();
      const double t_min = sc.tension_limits().min_n[0];
      int preload = 0, held = 0;
      for (int k = 0; k < 1000; ++k) {
        const auto r = s.step();
        ASSERT_EQ(r.state, SessionState::kTraining) << s.supervisor().fault().message();
        preload += all_at_preload(r, t_min);
        held += r.loop.held_last;
      }
      if (hold_s > 0) {
        EXPECT_EQ(preload, 0);
        EXPECT_NEAR(held, 500, 2);
      } else {
        EXPECT_NEAR(preload, 500, 2);  // what the hold window removes
      }
    });
  }
}

// Two sessions in a row on one PLC with its watchdog on: the first ends in
// mode idle (watchdog disarmed), time passes, the second trains with no reset.
TEST(SessionPlc, TwoSessionsInARowTheSecondTrainsWithNoOperatorAction) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  plc.enable_watchdog(true);
  for (int session = 0; session < 2; ++session) {
    with_session(sc, plc, quick_session(), [&](auto& s) {
      ASSERT_TRUE(start_training(s)) << session << ": " << s.supervisor().fault().message();
      for (int k = 0; k < 500; ++k) ASSERT_EQ(s.step().state, SessionState::kTraining);
      ASSERT_EQ(s.handle(command(K::kSoftStop)), CommandStatus::kOk);
      ASSERT_GT(periods_to(s, SessionState::kDone), 0);
      EXPECT_FALSE(s.finished());  // done, but no idle command written yet
      (void)s.step();
      EXPECT_TRUE(s.finished());
      EXPECT_EQ(s.loop().command().mode, PlcMode::kIdle);
    });
    plc.idle_for(2.0);  // the PC is gone for 2 s, far beyond the 100 ms watchdog
  }
  BasicFeedbackBlock<double> fb;
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  EXPECT_EQ(fb.fault_bits, 0u);
  // The same PLC, abandoned mid-torque: its watchdog trips within its time.
  with_session(sc, plc, quick_session(), [&](auto& s) { ASSERT_TRUE(start_training(s)); });
  plc.idle_for(0.12);  // longer than the 100 ms written with the last command
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  EXPECT_NE(fb.fault_bits & plc_fault::kWatchdog, 0u);
}

// At a fault the command carries the controller's fault bits (the PLC holds)
// and mode idle (its watchdog disarmed); the write goes out every period.
TEST(SessionPlc, FaultCommandCarriesTheDocumentedControllerFaultBits) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  with_session(sc, plc, quick_session(), [&](auto& s) {
    ASSERT_TRUE(start_training(s));
    EXPECT_EQ(s.loop().command().fault_bits, 0u);
    plc.inject_spike(0, 0.5);  // 29° in one period: a sensor jump
    ASSERT_GT(periods_to(s, SessionState::kFault), 0);
    EXPECT_EQ(s.supervisor().fault().reason, FaultReason::kSensorJump);
    (void)s.step();
    EXPECT_EQ(s.loop().command().fault_bits, controller_fault::kGeneric);
    EXPECT_EQ(s.loop().command().mode, PlcMode::kIdle);
    EXPECT_TRUE(s.finished());
    EXPECT_EQ(plc.received_command().fault_bits, controller_fault::kGeneric);
  });
}

// The profile is handed over after every completed training cycle: saved
// then, it equals the controller's state at that moment bit for bit.
TEST(SessionPlc, ProfileIsSavedAtEveryCompletedTrainingCycle) {
  const Scenario sc = test::session_scenario();
  ScratchDir dir("rlc_session_plc_profile");
  SessionConfig cfg = quick_session();
  cfg.profile_path = dir.file("p.rlcprof");
  cfg.patient_id = "P-1";
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  test::with_rlc_session(sc, plc, cfg, [&](auto& s) {
    ASSERT_TRUE(start_training(s));
    int saved = 0;
    std::int64_t seen = s.status().leg[0].cycles_completed;
    while (saved < 3) {
      ASSERT_EQ(s.step().state, SessionState::kTraining);
      const auto st = s.status();
      if (st.leg[0].cycles_completed == seen) {
        EXPECT_FALSE(s.save_profile_if_ready());
        continue;
      }
      seen = st.leg[0].cycles_completed;
      ASSERT_TRUE(s.save_profile_if_ready());
      const LearnedProfile p = load_profile(cfg.profile_path);
      const auto& k = s.controller().disturbance_learner().coefficients();
      for (Eigen::Index j = 0; j < k.cols(); ++j)
        for (Eigen::Index i = 0; i < 2; ++i) ASSERT_EQ(p.k_hat[std::size_t(j * 2 + i)], k(i, j));
      ++saved;
    }
  });
}

// The log reaches the disk at a fault at once (the fault's flush), and at
// least every kSyncInterval while it runs.
TEST(SessionPlc, LogIsFlushedAtAFaultAndPeriodically) {
  const Scenario sc = test::session_scenario();
  ScratchDir dir("rlc_session_plc_log");
  SessionConfig cfg = quick_session();
  cfg.log_path = dir.file("log.csv");
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  with_session(sc, plc, cfg, [&](auto& s) {
    ASSERT_TRUE(start_training(s));
    EXPECT_EQ(s.log()->flushes(), 0u);
    (void)s.handle(command(K::kEmergencyStop));
    (void)s.step();
    const auto t0 = std::chrono::steady_clock::now();
    while (s.log()->flushes() == 0 &&
           std::chrono::steady_clock::now() - t0 < std::chrono::seconds(2))
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    EXPECT_EQ(s.log()->flushes(), 1u);
    EXPECT_LT(std::chrono::steady_clock::now() - t0, SessionLog::kSyncInterval);
    const auto syncs = s.log()->syncs();
    std::this_thread::sleep_for(2 * SessionLog::kSyncInterval + std::chrono::milliseconds(50));
    EXPECT_GE(s.log()->syncs(), syncs + 1);
  });
}

}  // namespace
}  // namespace rlc
