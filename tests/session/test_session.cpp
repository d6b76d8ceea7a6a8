// TherapySession on the default scenario's stub PLC: the state machine, soft
// start from an off-gait posture, faults in the same period, the learned
// profile across two sessions, the log, and the real-time path.
#include "alloc_counter.hpp"
#include "session_fixture.hpp"

#include <fstream>
#include <sstream>
#include <thread>

namespace {

using namespace rlc;
using rlc::test::command;
using rlc::test::periods_to;
using rlc::test::Plc;
using rlc::test::quick_session;
using rlc::test::ScratchDir;
using rlc::test::start_training;
using rlc::test::step_until;
using K = OperatorCommandKind;

template <typename S>
bool all_ropes_at(const S& step, double t) {
  for (int i = 0; i < 6; ++i)
    if (step.loop.tension_n[i] != t) return false;
  return true;
}

// Every transition of the state machine, in order, with the preload wherever
// the session holds (idle, awaiting the echo, done).
TEST(Session, StateMachineRunsEveryTransitionInOrder) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  test::with_rlc_session(sc, plc, quick_session(1.0), [&](auto& s) {
    const double t_min = sc.tension_limits().min_n[0];
    EXPECT_EQ(s.state(), SessionState::kIdle);
    for (int k = 0; k < 5; ++k) {  // idle: preload, controller skipped
      const auto r = s.step();
      EXPECT_EQ(r.state, SessionState::kIdle);
      EXPECT_TRUE(all_ropes_at(r, t_min));
      EXPECT_FALSE(r.loop.controller_ran);
    }
    ASSERT_EQ(s.handle(command(K::kStart)), CommandStatus::kOk);
    EXPECT_EQ(s.state(), SessionState::kSoftStart);
    // The PLC has echoed (idle periods) and is ready: torque is asked for in
    // the next period, the PLC's feedback shows it executing torque in the one
    // after, and the ramp begins in the third (no torque before the PLC runs it).
    auto first = s.step();
    EXPECT_EQ(s.loop().command().mode, PlcMode::kTorque);
    EXPECT_FALSE(first.loop.controller_ran);
    EXPECT_FALSE(s.step().loop.controller_ran);
    first = s.step();
    EXPECT_TRUE(first.loop.controller_ran);
    EXPECT_EQ(s.transition().mode(), GaitMode::kStarting);
    // The reference starts at the measured posture (no step in θ_d).
    EXPECT_LE((first.loop.desired_position_rad - s.rest_position_rad()).cwiseAbs().maxCoeff(),
              1e-12);
    const long to_training = periods_to(s, SessionState::kTraining);
    // ramp_s = 1 s at dt = 1 ms: 1000 periods of ramp, counting the first.
    EXPECT_EQ(to_training + 1, 1000);
    EXPECT_EQ(s.handle(command(K::kSoftStop)), CommandStatus::kOk);
    EXPECT_EQ(s.state(), SessionState::kSoftStop);
    const long to_done = periods_to(s, SessionState::kDone);
    EXPECT_EQ(to_done, 1000);
    const auto after = s.step();
    EXPECT_TRUE(all_ropes_at(after, t_min));
    EXPECT_FALSE(after.loop.controller_ran);
    EXPECT_TRUE(s.finished());
    EXPECT_FALSE(s.supervisor().faulted());
  });
}

// Each command refused in each state where it makes no sense, with a status,
// and nothing changes.
TEST(Session, CommandsInTheWrongStateAreRefusedWithAStatus) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  test::with_rlc_session(sc, plc, quick_session(0.5), [&](auto& s) {
    (void)s.step();
    // idle
    EXPECT_EQ(s.handle(command(K::kSoftStop)), CommandStatus::kWrongState);
    EXPECT_EQ(s.handle(command(K::kResetFault)), CommandStatus::kWrongState);
    EXPECT_EQ(s.handle(command(K::kSetSpeed, std::nan(""))), CommandStatus::kInvalidValue);
    EXPECT_EQ(s.handle(command(K::kSetSpeed, -0.1)), CommandStatus::kInvalidValue);
    EXPECT_EQ(s.handle(command(K::kSetSpeed, sc.loop.max_speed_factor * 1.001)),
              CommandStatus::kInvalidValue);
    EXPECT_EQ(s.handle(command(K::kSetSpeed, sc.loop.max_speed_factor)), CommandStatus::kOk);
    EXPECT_EQ(s.handle(command(K::kSetSpeed, 1.0)), CommandStatus::kOk);
    EXPECT_EQ(s.handle(command(K::kSetGuidance, 1.0000001)), CommandStatus::kInvalidValue);
    EXPECT_EQ(s.handle(command(K::kSetGuidance, -1e-9)), CommandStatus::kInvalidValue);
    EXPECT_EQ(s.handle(command(K::kSetGuidance, 1.0)), CommandStatus::kOk);
    EXPECT_EQ(s.state(), SessionState::kIdle);
    // soft start, then training
    ASSERT_EQ(s.handle(command(K::kStart)), CommandStatus::kOk);
    EXPECT_EQ(s.handle(command(K::kStart)), CommandStatus::kWrongState);
    EXPECT_EQ(s.handle(command(K::kResetFault)), CommandStatus::kWrongState);
    ASSERT_GT(periods_to(s, SessionState::kTraining), 0);
    EXPECT_EQ(s.handle(command(K::kStart)), CommandStatus::kWrongState);
    EXPECT_EQ(s.handle(command(K::kResetFault)), CommandStatus::kWrongState);
    EXPECT_EQ(s.state(), SessionState::kTraining);
    // done
    ASSERT_EQ(s.handle(command(K::kSoftStop)), CommandStatus::kOk);
    EXPECT_EQ(s.handle(command(K::kSoftStop)), CommandStatus::kWrongState);
    ASSERT_GT(periods_to(s, SessionState::kDone), 0);
    for (auto k : {K::kStart, K::kSoftStop, K::kSetSpeed, K::kSetGuidance, K::kFreezeLearning,
                   K::kResumeLearning, K::kResetFault})
      EXPECT_EQ(s.handle(command(k, 0.5)), CommandStatus::kWrongState) << to_string(k);
    EXPECT_EQ(s.state(), SessionState::kDone);
    // The operator's answers reach the status snapshot with their id.
    ASSERT_EQ(s.post(command(K::kStart, 0, 77)), CommandStatus::kOk);
    (void)s.step();
    const SessionStatus st = s.status();
    EXPECT_EQ(st.last_command_id, 77u);
    EXPECT_EQ(st.last_command_status, CommandStatus::kWrongState);
  });
}

// Soft stop during a soft start turns back without a step in θ_d; start during
// the soft stop turns forward again; soft stop before the ramp began: idle.
TEST(Session, SoftStopAndStartReverseTheRampWithoutAStep) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  test::with_rlc_session(sc, plc, quick_session(1.0), [&](auto& s) {
    (void)s.step();
    ASSERT_EQ(s.handle(command(K::kStart)), CommandStatus::kOk);
    ASSERT_EQ(s.handle(command(K::kSoftStop)), CommandStatus::kOk);  // nothing moved yet
    EXPECT_EQ(s.state(), SessionState::kIdle);
    ASSERT_EQ(s.handle(command(K::kStart)), CommandStatus::kOk);
    Eigen::Vector2d last = s.step().loop.desired_position_rad;
    double max_jump = 0;
    for (int k = 0; k < 1500; ++k) {
      if (k == 400) {
        ASSERT_EQ(s.handle(command(K::kSoftStop)), CommandStatus::kOk);
      }
      if (k == 700) {
        ASSERT_EQ(s.handle(command(K::kStart)), CommandStatus::kOk);
      }
      const auto r = s.step();
      max_jump = std::max(max_jump, (r.loop.desired_position_rad - last).cwiseAbs().maxCoeff());
      last = r.loop.desired_position_rad;
      if (k == 500) {
        EXPECT_EQ(r.state, SessionState::kSoftStop);
      }
      if (k == 800) {
        EXPECT_EQ(r.state, SessionState::kSoftStart);
      }
    }
    // The gait's own speed bounds the change per period: |θ̇_d| ≤ 6 rad/s (the
    // supervisor's knee limit) × 1 ms; a step would be degrees.
    EXPECT_LT(max_jump, 6.0 * 1e-3);
    EXPECT_FALSE(s.supervisor().faulted());
  });
}

// From a posture 20° off the gait (both joints: beyond the 15° tracking-error
// limit, as a leg where the previous session left it) the soft start reaches
// training with no fault, below the torque and velocity limits throughout.
TEST(Session, SoftStartFromTwentyDegreesOffTheGaitReachesTrainingWithoutALimitFault) {
  const Scenario sc = test::session_scenario();
  const auto gait = sc.joint_trajectory();
  const Eigen::Vector2d off = Eigen::Vector2d(gait.at_phase(0.0, 1.0).position) +
                              Eigen::Vector2d::Constant(deg_to_rad(20.0));
  ASSERT_GT(deg_to_rad(20.0), sc.supervisor_config().max_tracking_error_rad.maxCoeff());
  Plc plc(simulated_plc_config(sc, off), sc.disturbance_model());
  const auto limits = sc.supervisor_config();
  test::with_rlc_session(sc, plc, SessionConfig{}, [&](auto& s) {
    (void)s.step();
    ASSERT_EQ(s.handle(command(K::kStart)), CommandStatus::kOk);
    double max_torque_ratio = 0, max_velocity_ratio = 0;
    long periods = 0;
    for (; periods < 200000 && s.state() != SessionState::kTraining; ++periods) {
      const auto r = s.step();
      ASSERT_NE(r.state, SessionState::kFault) << s.supervisor().fault().message();
      for (int j = 0; j < 2; ++j) {
        max_torque_ratio =
            std::max(max_torque_ratio, std::abs(r.loop.torque_nm[j]) / limits.max_torque_nm[j]);
        max_velocity_ratio = std::max(
            max_velocity_ratio, std::abs(r.loop.velocity_rad_s[j]) / limits.max_velocity_rad_s[j]);
      }
    }
    EXPECT_EQ(s.state(), SessionState::kTraining);
    // The ramp began at the measured posture, 20° off the gait.
    EXPECT_NEAR(s.rest_position_rad()[0], off[0], deg_to_rad(1.0));
    EXPECT_LT(max_torque_ratio, 1.0);
    EXPECT_LT(max_velocity_ratio, 1.0);
    // Two more gait cycles of training: still no fault.
    const long more = long(2 * gait.period_s() / sc.simulation.dt_s);
    for (long k = 0; k < more; ++k) ASSERT_NE(s.step().state, SessionState::kFault);
    std::printf(
        "soft start from 20 deg off: %ld periods, max |tau|/limit %.3f, max |dtheta|/limit %.3f\n",
        periods, max_torque_ratio, max_velocity_ratio);
  });
}

// The PLC's e-stop bit → the safe output in that very period, state fault,
// learning frozen (k̂ bit-identical), profile handed over; reset → idle.
TEST(Session, PlcEmergencyStopGivesTheSafeOutputInTheSamePeriod) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  ScratchDir dir("rlc_session_estop");
  SessionConfig cfg = quick_session(0.5);
  cfg.profile_path = dir.file("patient.rlcprof");
  test::with_rlc_session(sc, plc, cfg, [&](auto& s) {
    ASSERT_TRUE(start_training(s));
    for (int k = 0; k < 2000; ++k) ASSERT_TRUE(s.step().loop.controller_ran);
    const auto k_before = s.controller().disturbance_learner().coefficients().eval();
    plc.set_emergency_stop(true);
    const auto r = s.step();
    EXPECT_TRUE(r.loop.safe_output);
    EXPECT_FALSE(r.loop.controller_ran);
    EXPECT_TRUE(all_ropes_at(r, sc.tension_limits().min_n[0]));
    EXPECT_EQ(r.state, SessionState::kFault);
    EXPECT_EQ(s.supervisor().fault().reason, FaultReason::kPlcFault);
    for (int k = 0; k < 100; ++k) EXPECT_TRUE(all_ropes_at(s.step(), sc.tension_limits().min_n[0]));
    EXPECT_TRUE(s.controller().learning_frozen());
    EXPECT_TRUE(
        (s.controller().disturbance_learner().coefficients().array() == k_before.array()).all());
    // The learned state at the fault is saved and is what the controller holds.
    ASSERT_TRUE(s.save_profile_if_ready());
    const LearnedProfile p = load_profile(cfg.profile_path);
    for (Eigen::Index j = 0; j < k_before.cols(); ++j)
      for (Eigen::Index i = 0; i < 2; ++i)
        ASSERT_EQ(p.k_hat[std::size_t(j * 2 + i)], k_before(i, j));
    // While the chain is open a reset is accepted but the fault latches again
    // as soon as the PLC has taken the reset over (its echo, the next period).
    EXPECT_EQ(s.handle(command(K::kResetFault)), CommandStatus::kOk);
    EXPECT_EQ(s.step().state, SessionState::kIdle);
    EXPECT_EQ(s.loop().command().mode, PlcMode::kFaultReset);
    EXPECT_EQ(s.step().state, SessionState::kFault);
    plc.set_emergency_stop(false);
    EXPECT_EQ(s.handle(command(K::kResetFault)), CommandStatus::kOk);
    EXPECT_EQ(s.step().state, SessionState::kIdle);
    EXPECT_EQ(s.handle(command(K::kStart)), CommandStatus::kOk);
    EXPECT_GT(periods_to(s, SessionState::kTraining), 0);
  });
}

// The operator's emergency stop: preload in the period that handles it.
TEST(Session, OperatorEmergencyStopLatchesInThePeriodItIsHandled) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  test::with_rlc_session(sc, plc, quick_session(0.5), [&](auto& s) {
    ASSERT_TRUE(start_training(s));
    ASSERT_EQ(s.post(command(K::kEmergencyStop)), CommandStatus::kOk);
    const auto r = s.step();
    EXPECT_EQ(r.state, SessionState::kFault);
    EXPECT_TRUE(r.loop.safe_output);
    EXPECT_FALSE(r.loop.controller_ran);
    EXPECT_EQ(s.supervisor().fault().reason, FaultReason::kExternalStop);
    EXPECT_TRUE(s.finished());
  });
}

// A frozen PLC (feedback never changes): the session never leaves soft start,
// nothing but the preload goes out — the first command included — and the
// stale-feedback fault latches within the watchdog window.
TEST(Session, FrozenPlcGetsOnlyThePreloadAndLatchesWithinTheWatchdogWindow) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  plc.freeze_feedback(true);
  test::with_rlc_session(sc, plc, SessionConfig{}, [&](auto& s) {
    ASSERT_EQ(s.handle(command(K::kStart)), CommandStatus::kOk);
    const double t_min = sc.tension_limits().min_n[0];
    const int window = sc.supervisor_config().max_stale_periods;
    int latched_at = -1;
    for (int k = 0; k < 50; ++k) {
      const auto r = s.step();
      EXPECT_TRUE(all_ropes_at(r, t_min)) << "period " << k;
      EXPECT_FALSE(r.loop.controller_ran) << k;
      EXPECT_NE(r.state, SessionState::kTraining);
      if (r.state == SessionState::kFault && latched_at < 0) latched_at = k;
      if (latched_at < 0) {
        EXPECT_EQ(r.state, SessionState::kSoftStart) << k;
      }
    }
    // Period 0 cannot judge the echo; periods 1..window are bridged; the next latches.
    EXPECT_EQ(latched_at, window + 1);
    EXPECT_EQ(s.supervisor().fault().reason, FaultReason::kFeedbackStale);
    EXPECT_TRUE(s.status().awaiting_echo);
  });
}

struct TrainingRms {
  std::vector<Eigen::Vector2d> cycles;  ///< RMS of θ − θ_d over full training cycles
};

// Runs a session from idle: start, `cycles` full gait cycles of training, soft stop, done.
template <typename S>
TrainingRms train(S& s, int cycles) {
  TrainingRms out;
  EXPECT_TRUE(start_training(s));
  // Skip to the next cycle boundary, then accumulate whole cycles.
  auto r = s.step();
  const std::int64_t c0 = r.loop.cycle;
  while (r.loop.cycle == c0) r = s.step();
  Eigen::Vector2d sq = Eigen::Vector2d::Zero();
  long n = 0;
  std::int64_t c = r.loop.cycle;
  while (static_cast<int>(out.cycles.size()) < cycles) {
    if (r.loop.cycle != c) {
      out.cycles.push_back((sq / double(n)).cwiseSqrt());
      sq.setZero();
      n = 0;
      c = r.loop.cycle;
    }
    sq += (r.loop.position_rad - r.loop.desired_position_rad).cwiseAbs2();
    ++n;
    r = s.step();
    EXPECT_NE(r.state, SessionState::kFault) << s.supervisor().fault().message();
    if (r.state == SessionState::kFault) break;
  }
  EXPECT_EQ(s.handle(command(K::kSoftStop)), CommandStatus::kOk);
  EXPECT_GT(periods_to(s, SessionState::kDone), 0);
  return out;
}

// Session 2 loads what session 1 learned: its first training cycle is at most
// 10 % of session 1's first training cycle (per joint).
TEST(Session, SecondSessionStartsFromTheFirstSessionsProfile) {
  const Scenario sc = test::session_scenario();
  ScratchDir dir("rlc_session_profile");
  SessionConfig cfg = quick_session(1.0);
  cfg.profile_path = dir.file("patient.rlcprof");
  cfg.patient_id = "P-017";
  TrainingRms first, second;
  {
    Plc plc(simulated_plc_config(sc), sc.disturbance_model());
    test::with_rlc_session(sc, plc, cfg, [&](auto& s) {
      EXPECT_FALSE(s.profile_loaded());
      first = train(s, 15);
      EXPECT_TRUE(s.save_profile_if_ready(42.0));
    });
  }
  ASSERT_TRUE(std::filesystem::exists(cfg.profile_path));
  EXPECT_FALSE(std::filesystem::exists(cfg.profile_path + ".tmp"));
  {
    Plc plc(simulated_plc_config(sc), sc.disturbance_model());
    test::with_rlc_session(sc, plc, cfg, [&](auto& s) {
      EXPECT_TRUE(s.profile_loaded());
      second = train(s, 2);
    });
  }
  ASSERT_EQ(first.cycles.size(), 15u);
  ASSERT_EQ(second.cycles.size(), 2u);
  for (int j = 0; j < 2; ++j) {
    EXPECT_LE(second.cycles[0][j], 0.10 * first.cycles[0][j]) << "joint " << j;
    std::printf(
        "joint %d: session 1 cycle 1 RMS %.4f deg, cycle 15 %.4f deg; session 2 cycle 1 %.4f deg\n",
        j, rad_to_deg(first.cycles[0][j]), rad_to_deg(first.cycles[14][j]),
        rad_to_deg(second.cycles[0][j]));
  }
}

// A profile that does not match (another basis size, another patient) is
// refused whole; fresh_start ignores it.
TEST(Session, MismatchedProfileIsRefusedWholeAndFreshStartIgnoresIt) {
  const Scenario sc = test::session_scenario();
  ScratchDir dir("rlc_session_mismatch");
  SessionConfig cfg = quick_session(0.5);
  cfg.profile_path = dir.file("patient.rlcprof");
  cfg.patient_id = "P-1";
  Scenario other = sc;
  other.controller.rlc.basis_size = sc.controller.rlc.basis_size + 10;
  {
    Plc plc(simulated_plc_config(other), other.disturbance_model());
    test::with_rlc_session(other, plc, cfg, [&](auto& s) {
      (void)s.handle(command(K::kEmergencyStop));
      (void)s.step();
      ASSERT_TRUE(s.save_profile_if_ready());
    });
  }
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  try {
    test::with_rlc_session(sc, plc, cfg,
                           [&](auto&) { FAIL() << "a mismatched profile was accepted"; });
    FAIL() << "no ProfileError";
  } catch (const ProfileError& e) {
    EXPECT_EQ(e.code(), ProfileError::Code::kBasisSizeMismatch);
    EXPECT_NE(std::string(e.what()).find("basis size"), std::string::npos) << e.what();
  }
  SessionConfig wrong_patient = cfg;
  wrong_patient.patient_id = "P-2";
  Plc plc_other(simulated_plc_config(other), other.disturbance_model());
  try {
    test::with_rlc_session(other, plc_other, wrong_patient, [&](auto&) { FAIL(); });
    FAIL() << "no ProfileError";
  } catch (const ProfileError& e) {
    EXPECT_EQ(e.code(), ProfileError::Code::kPatientMismatch);
  }
  SessionConfig fresh = cfg;
  fresh.fresh_start = true;
  test::with_rlc_session(sc, plc, fresh, [&](auto& s) {
    EXPECT_FALSE(s.profile_loaded());
    EXPECT_TRUE((s.controller().disturbance_learner().coefficients().array() == 0).all());
  });
}

// The real-time path allocates nothing: 10 000 periods with logging on, through
// start, soft start and training (the log writer thread allocates on its own
// thread, which this counter does not see).
TEST(Session, RealTimeThreadAllocatesNothingOverTenThousandPeriodsWithLogging) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  ScratchDir dir("rlc_session_alloc");
  SessionConfig cfg = quick_session(2.0);
  cfg.log_path = dir.file("session.csv");
  cfg.log_capacity = std::size_t(1) << 15;
  test::with_rlc_session(sc, plc, cfg, [&](auto& s) {
    ASSERT_EQ(s.post(command(K::kStart)), CommandStatus::kOk);
    std::size_t allocations = 0;
    {
      test::AllocationCounter counter;
      for (int k = 0; k < 10000; ++k) {
        if (k == 5000) (void)s.post(command(K::kSetSpeed, 1.1));
        if (k == 7000) (void)s.post(command(K::kSetGuidance, 0.8));
        (void)s.step();
        (void)s.status();
      }
      allocations = counter.count();
    }
    EXPECT_EQ(allocations, 0u);
    EXPECT_EQ(s.state(), SessionState::kTraining);
    s.close();
    EXPECT_TRUE(std::filesystem::exists(cfg.log_path));
  });
}

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream f(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(f, l);) lines.push_back(l);
  return lines;
}

// A log ring too small for the writer: records are dropped and counted, the
// real-time side never blocks, and what is written is in period order.
TEST(Session, LogOverflowDropsAndCountsWithoutBlocking) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  ScratchDir dir("rlc_session_overflow");
  SessionConfig cfg = quick_session(0.5);
  cfg.log_path = dir.file("session.csv");
  cfg.log_capacity = 4;  // the writer drains once a millisecond; the stub runs far faster
  constexpr int kPeriods = 20000;
  test::with_rlc_session(sc, plc, cfg, [&](auto& s) {
    (void)s.handle(command(K::kStart));
    for (int k = 0; k < kPeriods; ++k) (void)s.step();
    const std::uint64_t dropped = s.log()->dropped();
    EXPECT_EQ(s.status().log_dropped, dropped);
    s.close();
    EXPECT_GT(dropped, 0u);
    const auto lines = read_lines(cfg.log_path);
    ASSERT_GE(lines.size(), 1u);
    EXPECT_EQ(lines[0].rfind("period,time_s,phase,state,", 0), 0u);
    EXPECT_EQ(lines.size() - 1 + dropped, std::size_t(kPeriods));
    long previous = -1;
    for (std::size_t i = 1; i < lines.size(); ++i) {
      const long period = std::stol(lines[i].substr(0, lines[i].find(',')));
      ASSERT_GT(period, previous) << lines[i];
      previous = period;
    }
  });
}

// The log is complete at a fault: every period up to the last is in the file
// (under its final name only after close), the last rows carry the fault.
TEST(Session, LogIsCompleteAndMarksTheFault) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  ScratchDir dir("rlc_session_logfault");
  SessionConfig cfg = quick_session(0.5);
  cfg.log_path = dir.file("session.csv");
  cfg.log_capacity = std::size_t(1) << 16;
  int periods = 0;
  test::with_rlc_session(sc, plc, cfg, [&](auto& s) {
    (void)s.handle(command(K::kStart));
    for (; periods < 3000; ++periods) {
      if (periods == 2500) plc.set_emergency_stop(true);
      (void)s.step();
    }
    EXPECT_FALSE(std::filesystem::exists(cfg.log_path)) << "complete-looking log before close";
    EXPECT_TRUE(std::filesystem::exists(cfg.log_path + ".partial"));
    s.close();
    EXPECT_EQ(s.log()->dropped(), 0u);
  });
  EXPECT_FALSE(std::filesystem::exists(cfg.log_path + ".partial"));
  const auto lines = read_lines(cfg.log_path);
  ASSERT_EQ(lines.size(), std::size_t(periods) + 1);
  EXPECT_NE(lines[2500].find(",training,"), std::string::npos) << lines[2500];
  EXPECT_NE(lines.back().find(",fault,"), std::string::npos) << lines.back();
  EXPECT_NE(lines.back().find("plc_fault"), std::string::npos) << lines.back();
}

// Paced for real by FixedRateRunner on its own thread, driven by an operator
// thread through the mailbox: start, then soft stop once training; the run
// ends at done. The operator reads a consistent snapshot meanwhile.
TEST(Session, OperatorThreadDrivesAPacedSessionThroughTheMailbox) {
  const Scenario sc = test::session_scenario();
  Plc plc(simulated_plc_config(sc), sc.disturbance_model());
  SessionConfig cfg = quick_session(0.3);
  // This test is about the threads, not the timing: a shared CI machine
  // without SCHED_FIFO wakes late now and then (DeadlineMisses* tests the budget).
  cfg.max_late_s = 1.0;  // 1000 periods
  test::with_rlc_session(sc, plc, cfg, [&](auto& s) {
    RunnerConfig runner;
    runner.period = std::chrono::milliseconds(1);
    std::atomic<bool> stop{false};
    typename std::remove_reference_t<decltype(s)>::RunResult result;
    std::thread rt([&] { result = s.run(runner, 20000, &stop); });
    ASSERT_EQ(s.post(command(K::kStart, 0, 1)), CommandStatus::kOk);
    bool stopped = false;
    SessionState seen_max = SessionState::kIdle;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(15);
    while (std::chrono::steady_clock::now() < give_up) {
      const SessionStatus st = s.status();
      if (st.state == SessionState::kTraining && !stopped)
        stopped = s.post(command(K::kSoftStop, 0, 2)) == CommandStatus::kOk;
      if (static_cast<int>(st.state) > static_cast<int>(seen_max)) seen_max = st.state;
      if (st.state == SessionState::kDone || st.state == SessionState::kFault) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    stop = true;
    rt.join();
    const SessionStatus st = s.status();
    EXPECT_EQ(st.state, SessionState::kDone) << st.fault().message();
    EXPECT_EQ(st.last_command_id, 2u);
    EXPECT_EQ(st.last_command_status, CommandStatus::kOk);
    EXPECT_TRUE(stopped);
    EXPECT_GE(result.timing.periods, 600);  // two ramps of 0.3 s at 1 kHz
    EXPECT_EQ(st.period, std::uint64_t(result.timing.periods));
    std::printf("paced session: %s; %s\n", result.timing.summary().c_str(),
                result.realtime.message.c_str());
  });
}

}  // namespace
