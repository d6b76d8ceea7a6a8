// The virtual S7-1200 (simulated time) against expectations worked out by
// hand: job times (log-normal quantiles), the communication point of a job,
// tearing exactly at the consistency size, the watchdog, referencing, the
// e-stop, a slack rope, no allocation; then whole sessions over it.
#include "rlc/scenario/session.hpp"
#include "rlc/virtual_plc/virtual_s7_1200.hpp"

#include "alloc_counter.hpp"
#include "config_error.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace {

namespace vp = rlc::virtual_plc;
using rlc::BasicCommandBlock;
using rlc::BasicFeedbackBlock;
using rlc::Deadline;
using rlc::PlcMode;
using rlc::TransportStatus;
using Plc = vp::VirtualS71200<>;

constexpr std::uint32_t bit(int k) {
  return 1u << k;
}

// A fixed-time link: every job exactly `job_s`, scans of `scan_s`.
Plc::Config fixed_link(double job_s, double scan_s) {
  Plc::Config c;
  c.link.scan_s = scan_s;
  c.link.job_median_s = job_s;
  c.link.job_sigma = 0;
  c.link.tail_probability = 0;
  c.control_period_s = 0.001;
  return c;
}

BasicCommandBlock<double> command(PlcMode mode, std::int32_t sequence, double tension_n = 20) {
  BasicCommandBlock<double> c;
  c.mode = mode;
  c.sequence = sequence;
  c.leg_enable_mask = 1u;
  c.watchdog_ms = 50;
  c.tension_n[0].setConstant(tension_n);
  return c;
}

std::vector<double> sorted_draws(const vp::LinkTiming& t, int n) {
  vp::JobTimeModel m(t);
  std::vector<double> v(static_cast<std::size_t>(n));
  for (double& x : v) x = m.draw_s();
  std::sort(v.begin(), v.end());
  return v;
}

// --- job times ------------------------------------------------------------

TEST(VirtualS71200Link, JobMedianAndP99AreTheLogNormalQuantiles) {
  vp::LinkTiming t;
  t.job_median_s = 0.005;
  t.job_sigma = 0.2;
  t.tail_probability = 0;
  const auto v = sorted_draws(t, 20001);
  // Quantiles of median·exp(σz): p50 = median, p99 = median·exp(2.3263 σ).
  EXPECT_NEAR(v[10000], 0.005, 0.005 * 0.01);
  EXPECT_NEAR(v[19800], 0.005 * std::exp(2.3263 * 0.2), 0.005 * 0.03);
}

TEST(VirtualS71200Link, TailShareIsTheConfiguredProbability) {
  vp::LinkTiming t;
  t.job_sigma = 0.2;
  t.tail_probability = 0.01;
  t.tail_factor = 4;
  const auto v = sorted_draws(t, 20000);
  // Above median·e^0.8: without the tail P(z > 4) ≈ 3e-5; with it ≈ 0.01 · P(z > -2.93).
  const auto above =
      std::count_if(v.begin(), v.end(), [](double x) { return x > 0.005 * std::exp(0.8); });
  EXPECT_NEAR(double(above) / 20000.0, 0.01 * 0.9983, 0.01 * 0.25);
}

TEST(VirtualS71200Link, NoSpreadNoTailGivesTheMedianEveryTime) {
  vp::LinkTiming t;
  t.job_sigma = 0;
  t.tail_probability = 0;
  const auto v = sorted_draws(t, 100);
  EXPECT_EQ(v.front(), 0.005);
  EXPECT_EQ(v.back(), 0.005);
}

TEST(VirtualS71200Link, RefusesBadTimingNamingTheField) {
  using rlc::test::expect_config_error;
  vp::LinkTiming t;
  t.scan_s = 0;
  expect_config_error([&] { vp::JobTimeModel m{t}; }, "link.scan_s", "0");
  t = {};
  t.tail_factor = 0.5;
  expect_config_error([&] { vp::JobTimeModel m{t}; }, "link.tail_factor", "0.5");
  t = {};
  t.tail_probability = 1.5;
  expect_config_error([&] { vp::JobTimeModel m{t}; }, "link.tail_probability", "1.5");
  Plc::Config c = fixed_link(0.005, 0.004);
  c.control_period_s = -1;
  expect_config_error([&] { Plc plc{c}; }, "virtual_plc.control_period_s", "-1");
}

// --- the communication point ---------------------------------------------

TEST(VirtualS71200Link, JobDataMoveAtTheLastScanEndBeforeTheReply) {
  Plc plc(fixed_link(0.005, 0.004));
  // Write at t = 0: lands at the end of scan 1 (4 ms), reply at 5 ms.
  ASSERT_EQ(plc.write_command(command(PlcMode::kIdle, 5), Deadline{}), TransportStatus::kOk);
  EXPECT_DOUBLE_EQ(plc.now_s(), 0.005);
  EXPECT_EQ(plc.scans(), 1u);
  EXPECT_NE(plc.program().command().sequence, 5);  // scan 1 ran before the data landed
  // Read at 5 ms: the block of scan 2 (8 ms, which took the command over), reply at 10 ms.
  BasicFeedbackBlock<double> fb;
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  EXPECT_DOUBLE_EQ(plc.now_s(), 0.010);
  EXPECT_EQ(fb.cycle_counter, 2);
  EXPECT_EQ(fb.sequence_echo, 5);
}

TEST(VirtualS71200Link, AJobShorterThanAScanWaitsForTheNextScanEnd) {
  Plc plc(fixed_link(0.001, 0.004));
  ASSERT_EQ(plc.write_command(command(PlcMode::kIdle, 1), Deadline{}), TransportStatus::kOk);
  EXPECT_DOUBLE_EQ(plc.now_s(), 0.004);  // no scan end within 1 ms of t = 0
}

TEST(VirtualS71200Link, ReadsWaitForThePeriodStartAndCountOverruns) {
  Plc::Config c = fixed_link(0.001, 0.001);
  c.control_period_s = 0.005;
  Plc plc(c);
  BasicFeedbackBlock<double> fb;
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);  // period 0 at t = 0
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);  // period 1 at 5 ms
  EXPECT_DOUBLE_EQ(plc.now_s(), 0.006);
  EXPECT_EQ(plc.late_periods(), 0u);
  plc.idle_for(0.010);  // the client stalls past the next start (10 ms)
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  EXPECT_EQ(plc.late_periods(), 1u);
}

TEST(VirtualS71200Link, AJobLongerThanTheTimeoutIsATimeout) {
  Plc::Config c = fixed_link(0.005, 0.001);
  c.job_timeout_s = 0.004;
  Plc plc(c);
  BasicFeedbackBlock<double> fb;
  EXPECT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kTimeout);
  c.job_timeout_s = 0.005;
  Plc on_time(c);
  EXPECT_EQ(on_time.read_feedback(fb, Deadline{}), TransportStatus::kOk);
}

// --- tearing at the consistency size ---------------------------------------

int torn_of_100(std::size_t consistency_bytes) {
  Plc::Config c = fixed_link(0.002, 0.001);
  c.link.consistency_bytes = consistency_bytes;
  Plc plc(c);
  int torn = 0;
  for (int i = 0; i < 100; ++i) {
    BasicFeedbackBlock<double> fb;
    fb.cycle_counter = -7;  // a torn block leaves the caller's block alone
    const TransportStatus s = plc.read_feedback(fb, Deadline{});
    if (s == TransportStatus::kTornBlock) {
      ++torn;
      EXPECT_EQ(fb.cycle_counter, -7);
    } else {
      EXPECT_EQ(s, TransportStatus::kOk);
    }
  }
  EXPECT_EQ(plc.torn_reads(), std::uint64_t(torn));
  return torn;
}

TEST(VirtualS71200Link, FeedbackTearsEveryTimeOneByteBelowTheBlockSize) {
  EXPECT_EQ(torn_of_100(152), 0);  // the whole block in one scan
  EXPECT_EQ(torn_of_100(151), 100);
  EXPECT_EQ(torn_of_100(64), 100);
  EXPECT_EQ(torn_of_100(0), 0);
}

// --- the program's world -----------------------------------------------------

TEST(VirtualS71200Program, WatchdogLatchesAfterTheCommandsTime) {
  Plc plc(fixed_link(0.001, 0.001));
  BasicFeedbackBlock<double> fb;
  ASSERT_EQ(plc.write_command(command(PlcMode::kTorque, 1), Deadline{}), TransportStatus::kOk);
  const double sent_s = plc.now_s();
  plc.idle_for(0.045);
  EXPECT_FALSE(plc.program().watchdog_expired()) << plc.now_s() - sent_s;
  plc.idle_for(0.010);  // 55 ms without a new sequence > 50 ms
  EXPECT_TRUE(plc.program().watchdog_expired());
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  EXPECT_NE(fb.fault_bits & bit(17), 0u);
  EXPECT_EQ(fb.mode, PlcMode::kHold);  // torque → hold on expiry (row 3)
}

TEST(VirtualS71200Program, NoTorqueBeforeReferenced) {
  Plc::Config c = fixed_link(0.001, 0.001);
  c.program.enable_time_ms = 100;
  c.program.homing_time_ms = 200;
  Plc plc(c);
  BasicFeedbackBlock<double> fb;
  std::int32_t seq = 0;
  double referenced_at = -1;
  while (plc.now_s() < 0.5) {
    ASSERT_EQ(plc.write_command(command(PlcMode::kTorque, ++seq, 80), Deadline{}),
              TransportStatus::kOk);
    ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
    const bool referenced = (fb.status_word & (1u << 7)) != 0;
    if (referenced && referenced_at < 0) referenced_at = plc.now_s();
    if (!referenced) {
      EXPECT_NE(fb.mode, PlcMode::kTorque);
      EXPECT_EQ(plc.plant().applied_tensions_n().maxCoeff(), c.program.pretension_n);
    }
  }
  // Enable 100 ms, then homing 200 ms; seen by the next read (≤ 3 ms later).
  EXPECT_GE(referenced_at, 0.300);
  EXPECT_LE(referenced_at, 0.304);
  EXPECT_EQ(fb.mode, PlcMode::kTorque);
  EXPECT_EQ(plc.plant().applied_tensions_n().minCoeff(), 80.0);
}

TEST(VirtualS71200Program, EmergencyStopOpensToSto) {
  Plc plc(fixed_link(0.001, 0.001));
  BasicFeedbackBlock<double> fb;
  ASSERT_EQ(plc.write_command(command(PlcMode::kTorque, 1, 60), Deadline{}), TransportStatus::kOk);
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  ASSERT_EQ(fb.mode, PlcMode::kTorque);
  plc.set_emergency_stop(true);
  ASSERT_EQ(plc.write_command(command(PlcMode::kTorque, 2, 60), Deadline{}), TransportStatus::kOk);
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  EXPECT_NE(fb.fault_bits & bit(16), 0u);
  EXPECT_NE(fb.status_word & (1u << 3), 0u);
  for (const auto& d : plc.outputs().drive[0]) EXPECT_EQ(d.mode, vp::DriveMode::kSto);
}

TEST(VirtualS71200Program, ASlackRopeReportsNoForce) {
  Plc plc(fixed_link(0.001, 0.001));
  BasicFeedbackBlock<double> fb;
  plc.set_rope_slack(3, true);
  ASSERT_EQ(plc.write_command(command(PlcMode::kTorque, 1, 60), Deadline{}), TransportStatus::kOk);
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  ASSERT_EQ(plc.read_feedback(fb, Deadline{}), TransportStatus::kOk);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(fb.leg[0].rope_force_n[i], i == 3 ? 0.0 : 60.0) << i;
}

TEST(VirtualS71200RealTime, JobsDoNotAllocate) {
  Plc::Config c;  // default timing: spread and tail
  c.link.consistency_bytes = 64;
  Plc plc(c);
  BasicFeedbackBlock<double> fb;
  std::size_t allocations = 0;
  {
    rlc::test::AllocationCounter counter;
    for (std::int32_t k = 1; k <= 2000; ++k) {
      (void)plc.read_feedback(fb, Deadline{});
      (void)plc.write_command(command(PlcMode::kTorque, k, 40), Deadline{});
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(plc.jobs(), 4000u);
}

// --- a whole session over the virtual S7-1200 --------------------------------

struct SessionRun {
  int trained{0};
  double rms_deg[2]{0, 0};                       ///< the last training cycle's
  std::vector<std::array<double, 2>> per_cycle;  ///< every training cycle's RMS (deg)
  bool faulted{false};
  bool plc_ever_torque{false};
  std::uint64_t torn_blocks{0}, plc_torn{0}, late{0}, periods{0};
};

// The built-in scenario at period dt_s over `link`, until `cycles` training
// cycles (or 20 s of simulated time without training, or a fault).
SessionRun run_session(double dt_s, const vp::LinkTiming& link, int cycles,
                       double prediction_horizon_s = 0) {
  using ScenarioPlc = vp::VirtualS71200<rlc::ScenarioDisturbance>;
  rlc::Scenario sc = rlc::Scenario::builtin_default();
  sc.simulation.dt_s = dt_s;
  sc.loop.prediction_horizon_s = prediction_horizon_s;
  sc.loop.plc_cycle_s = link.scan_s;
  // Above 5 ms, D-hat read 0.8 periods ahead (the scenario refuses less).
  if (dt_s > 0.005) sc.controller.rlc.learning_lead_s = 0.8 * dt_s;
  // No feedback gap bridged, two failed writes and three late periods in a
  // row tolerated (the 1 kHz defaults in seconds are under one period here).
  sc.safety.max_stale_s = 0;
  sc.safety.hold_last_command_s = 0;
  sc.safety.max_write_failure_s = 2 * dt_s;
  ScenarioPlc::Config c;
  c.leg = rlc::simulated_plc_config(sc);
  c.program = vp::stand_in_parameters(c.leg.preload_n, c.leg.max_tension_n);
  c.link = link;
  c.control_period_s = dt_s;
  ScenarioPlc plc(c, sc.disturbance_model());
  sc.session.ramp_s = 2.0;
  sc.session.max_late_s = 3 * dt_s;
  const rlc::SessionConfig cfg = sc.session_config();
  SessionRun out;
  rlc::with_session(sc, plc, cfg, [&](auto& s) {
    (void)s.handle({rlc::OperatorCommandKind::kStart, 0, 1});
    std::int64_t seen = 0;
    while (!s.finished() && out.trained < cycles) {
      (void)s.step();
      ++out.periods;
      out.plc_ever_torque = out.plc_ever_torque || plc.program().mode() == vp::PlcState::kTorque;
      const auto st = s.status();
      out.torn_blocks = st.torn_blocks;
      if (st.state == rlc::SessionState::kFault) {
        out.faulted = true;
        std::printf("fault: %s\n", st.fault().message().c_str());
        break;
      }
      if (st.leg[0].cycles_completed > seen) {
        seen = st.leg[0].cycles_completed;
        if (st.leg[0].last_cycle_state == rlc::SessionState::kTraining) {
          ++out.trained;
          out.rms_deg[0] = st.leg[0].last_cycle_rms_rad[0] * 180.0 / M_PI;
          out.rms_deg[1] = st.leg[0].last_cycle_rms_rad[1] * 180.0 / M_PI;
          out.per_cycle.push_back({out.rms_deg[0], out.rms_deg[1]});
        }
      }
      if (out.trained == 0 && plc.now_s() > 20.0) break;
    }
    return 0;
  });
  out.plc_torn = plc.torn_reads();
  out.late = plc.late_periods();
  std::printf(
      "dt %.1f ms, job median %.1f ms, scan %.1f ms, prediction %.1f ms: %d training cycles, "
      "last RMS %.4f / %.4f deg, %llu late periods, %llu torn\n",
      dt_s * 1e3, link.job_median_s * 1e3, link.scan_s * 1e3, prediction_horizon_s * 1e3,
      out.trained, out.rms_deg[0], out.rms_deg[1], static_cast<unsigned long long>(out.late),
      static_cast<unsigned long long>(out.plc_torn));
  return out;
}

vp::LinkTiming link_of(double job_median_s, double scan_s) {
  vp::LinkTiming link;
  link.job_median_s = job_median_s;
  link.scan_s = scan_s;
  return link;
}

// 20 training cycles, each joint's cycle-20 RMS within the 0.1°.
void expect_trains_to_a_tenth_of_a_degree(const SessionRun& r) {
  EXPECT_FALSE(r.faulted);
  ASSERT_EQ(r.trained, 20);
  EXPECT_LE(r.rms_deg[0], 0.1);
  EXPECT_LE(r.rms_deg[1], 0.1);
}

// A 1 ms link (the figure a fast PUT/GET path reaches, e.g. a dedicated CP)
// and a 1 ms PLC cycle at a 5 ms period: nothing to compensate.
TEST(VirtualS71200Session, TrainsTwentyCyclesOverAOneMillisecondLinkAtFiveMilliseconds) {
  expect_trains_to_a_tenth_of_a_degree(run_session(0.005, link_of(0.001, 0.001), 20));
}

// A 2 ms link and a 4 ms PLC cycle at a 10 ms period: a sample is a cycle old
// when the PLC copies it and its command acts the next cycle after the write
// lands; predicted over those 8 ms the session holds 0.1°.
TEST(VirtualS71200Session, TrainsTwentyCyclesOverATwoMillisecondLinkWithPrediction) {
  expect_trains_to_a_tenth_of_a_degree(run_session(0.010, link_of(0.002, 0.004), 20, 0.008));
}

/// The worst RMS (deg) of each joint over the training cycles from `first` (1-based) on.
std::array<double, 2> worst_from(const SessionRun& r, std::size_t first) {
  std::array<double, 2> w{0, 0};
  for (std::size_t c = first - 1; c < r.per_cycle.size(); ++c)
    for (int j = 0; j < 2; ++j) w[j] = std::max(w[j], r.per_cycle[c][j]);
  return w;
}

// Learning at a 10 ms period over a fast link (0.2 ms jobs, a 1 ms PLC cycle,
// its delay predicted over 2 ms), 200 gait cycles (10 min): with D-hat read
// 0.8 periods ahead the learned profile holds, cycles 100..200 within 0.03°
// (without the lead the hip drifted past 0.9° by cycle 200; with it but the
// delay not predicted, to 0.27°: ARCHITECTURE.md, "Learning at a long period").
TEST(VirtualS71200Session, LearningAtTenMillisecondsHoldsTwoHundredCycles) {
  const SessionRun r = run_session(0.010, link_of(0.0002, 0.001), 200, 0.002);
  EXPECT_FALSE(r.faulted);
  ASSERT_EQ(r.trained, 200);
  const auto worst = worst_from(r, 100);
  std::printf("worst RMS over cycles 100..200: %.4f / %.4f deg\n", worst[0], worst[1]);
  EXPECT_LE(worst[0], 0.03);
  EXPECT_LE(worst[1], 0.03);
}

// Every feedback block torn: none reaches the controller, so the session never
// sees the PLC's echo and never commands torque; each torn block is counted.
TEST(VirtualS71200Session, TornFeedbackNeverReachesTheController) {
  vp::LinkTiming link = link_of(0.001, 0.001);
  link.consistency_bytes = 64;
  const SessionRun r = run_session(0.005, link, 1);
  EXPECT_EQ(r.trained, 0);
  EXPECT_FALSE(r.plc_ever_torque);
  EXPECT_GT(r.plc_torn, 0u);
  EXPECT_EQ(r.torn_blocks, r.plc_torn);
}

// --- the prediction horizon at rest -----------------------------------------

/// Per-state mean of the knee torque's period-2 component,
/// |τ_k − (τ_{k−1} + τ_{k+1})/2| (N m), over the periods the controller ran.
struct RestOscillation {
  double soft_start_nm{0}, soft_stop_nm{0};
  std::string fault;
};

// A 10 ms session over 2 ms jobs on a 1 ms PLC cycle, the slow-link windows
// of the TCP tests, predicted over `horizon_s`: a 1 s soft start from the
// leg's initial posture, two training cycles, a 1 s soft stop to rest.
RestOscillation rest_oscillation(double horizon_s, std::uint64_t seed) {
  using ScenarioPlc = vp::VirtualS71200<rlc::ScenarioDisturbance>;
  rlc::Scenario sc = rlc::Scenario::builtin_default();
  sc.simulation.dt_s = 0.010;
  sc.loop.prediction_horizon_s = horizon_s;
  sc.loop.plc_cycle_s = 0.001;
  sc.controller.rlc.learning_lead_s = 0.008;
  sc.safety.max_stale_s = 0.05;
  sc.safety.hold_last_command_s = 0.05;
  sc.safety.max_write_failure_s = 0.04;
  ScenarioPlc::Config c;
  c.leg = rlc::simulated_plc_config(sc);
  c.program = vp::stand_in_parameters(c.leg.preload_n, c.leg.max_tension_n);
  c.link = link_of(0.002, 0.001);
  c.link.seed = seed;
  c.control_period_s = sc.simulation.dt_s;
  ScenarioPlc plc(c, sc.disturbance_model());
  sc.session.ramp_s = 1.0;
  sc.session.max_late_s = 0.03;
  const rlc::SessionConfig cfg = sc.session_config();
  RestOscillation out;
  rlc::with_session(sc, plc, cfg, [&](auto& s) {
    (void)s.handle({rlc::OperatorCommandKind::kStart, 0, 1});
    std::vector<std::pair<rlc::SessionState, double>> knee;  // controller periods only
    bool stopping = false;
    while (!s.finished()) {
      const auto step = s.step();
      const auto st = s.status();
      if (st.state == rlc::SessionState::kFault) {
        out.fault = st.fault().message();
        break;
      }
      if (!stopping && st.leg[0].cycles_completed >= 2) {
        (void)s.handle({rlc::OperatorCommandKind::kSoftStop, 0, 0});
        stopping = true;
      }
      if (step.loop.controller_ran) knee.emplace_back(step.state, step.loop.torque_nm[1]);
    }
    double sum[2] = {0, 0};
    int n[2] = {0, 0};
    for (std::size_t k = 1; k + 1 < knee.size(); ++k) {
      const int which = knee[k].first == rlc::SessionState::kSoftStart  ? 0
                        : knee[k].first == rlc::SessionState::kSoftStop ? 1
                                                                        : -1;
      if (which < 0) continue;
      sum[which] += std::abs(knee[k].second - 0.5 * (knee[k - 1].second + knee[k + 1].second));
      ++n[which];
    }
    out.soft_start_nm = n[0] ? sum[0] / n[0] : 0;
    out.soft_stop_nm = n[1] ? sum[1] / n[1] : 0;
    return 0;
  });
  std::printf(
      "horizon %.1f ms, seed %llu: knee period-2 torque %.2f N m (soft start), %.2f N m "
      "(soft stop) %s\n",
      horizon_s * 1e3, static_cast<unsigned long long>(seed), out.soft_start_nm, out.soft_stop_nm,
      out.fault.c_str());
  return out;
}

// With jobs longer than the PLC cycle the horizon is the write job's median
// (2 ms), not that plus a cycle (3 ms): near rest (guidance faded out, ropes
// near the preload) an over-predicted delay drives a period-2 torque
// oscillation that reaches the tension bounds (the cause of the 10 ms TCP
// sessions' velocity faults in the soft start and soft stop); an
// under-predicted one costs a little tracking and stays quiet. Three job-time
// seeds; 3 ms shows the oscillation, so the measure can fail.
TEST(VirtualS71200Session, TheWriteJobsHorizonHoldsTheLegNearRestWithoutAPeriodTwoOscillation) {
  double worst_over = 0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const RestOscillation at = rest_oscillation(0.002, seed);
    EXPECT_TRUE(at.fault.empty()) << at.fault;
    EXPECT_LE(at.soft_start_nm, 5.0) << seed;
    EXPECT_LE(at.soft_stop_nm, 5.0) << seed;
    const RestOscillation over = rest_oscillation(0.003, seed);
    worst_over = std::max({worst_over, over.soft_start_nm, over.soft_stop_nm});
  }
  EXPECT_GE(worst_over, 10.0);
}

}  // namespace

namespace {

// The two-leg CPU, each leg its own plant and drives: torque with the left leg
// enabled only drives the left leg's ropes at the commanded tensions and the
// right leg's at the pretension (docs/s7-data-blocks.md), and each leg's
// plant applies its own leg's setpoints; with the e-stop chain open (STO on
// every drive) both legs rest exactly where they are, scan after scan.
TEST(VirtualCpu, TwoLegsEachOnItsOwnDrivesAndAtRestWithoutTorque) {
  const rlc::Scenario sc = rlc::Scenario::builtin_bilateral();
  const double pretension = 10;
  vp::VirtualCpu<rlc::ScenarioDisturbance, 2> cpu(rlc::bilateral_simulated_plc_configs(sc),
                                                  vp::stand_in_parameters(pretension, 400), 0.001,
                                                  {sc.disturbance_model(), sc.disturbance_model()});
  BasicCommandBlock<double> c;
  c.mode = PlcMode::kTorque;
  c.watchdog_ms = 100;
  c.leg_enable_mask = 1u;  // the left leg only
  for (int i = 0; i < rlc::kRopesPerLeg; ++i) c.tension_n[0][i] = 20.0 + 15.0 * i;
  int k = 0;
  const auto send = [&] {
    c.sequence = ++k;
    rlc::CommandBuffer bytes{};
    ASSERT_EQ(rlc::encode(c, bytes), rlc::CodecStatus::kOk);
    std::copy(bytes.begin(), bytes.end(), cpu.command_db().begin());
    cpu.scan(0.001 * k);
  };
  int in_torque = 0;
  for (int n = 0; n < 300; ++n) {
    send();
    bool all = true;
    for (int leg = 0; leg < 2; ++leg)
      for (const auto& d : cpu.outputs().drive[std::size_t(leg)])
        all = all && d.mode == vp::DriveMode::kTorque;
    // Mode idle (every rope at the pretension) until the program has taken torque over.
    if (!all || cpu.outputs().drive[0][5].tension_setpoint_n == float(pretension)) continue;
    ++in_torque;
    for (int i = 0; i < rlc::kRopesPerLeg; ++i) {
      ASSERT_EQ(cpu.outputs().drive[0][std::size_t(i)].tension_setpoint_n,
                float(c.tension_n[0][i]));
      ASSERT_EQ(cpu.outputs().drive[1][std::size_t(i)].tension_setpoint_n, float(pretension));
      ASSERT_EQ(cpu.plant().leg(0).applied_tensions_n()[i], double(float(c.tension_n[0][i])));
      ASSERT_EQ(cpu.plant().leg(1).applied_tensions_n()[i], pretension);
    }
  }
  EXPECT_GT(in_torque, 250);
  cpu.set_emergency_stop(true);
  send();
  const std::array<rlc::JointVector<double>, 2> stopped{cpu.plant().leg(0).position_rad(),
                                                        cpu.plant().leg(1).position_rad()};
  for (int n = 0; n < 200; ++n) {
    send();
    for (int leg = 0; leg < 2; ++leg) {
      for (const auto& d : cpu.outputs().drive[std::size_t(leg)])
        ASSERT_EQ(d.mode, vp::DriveMode::kSto) << "scan " << k;
      ASSERT_EQ(cpu.plant().leg(leg).position_rad(), stopped[std::size_t(leg)]) << "scan " << k;
    }
  }
}

}  // namespace
