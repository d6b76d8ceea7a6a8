// plc_loop --plc against the virtual S7-1200 executable (examples/
// virtual_s7_1200: the PLC program's C++ twin and the leg behind Snap7's own
// S7 server, PUT/GET jobs timed like a real S7-1200's) over TCP, in real time:
// the README's two-terminal walk-through as a test. Real time: these cases
// need a machine that other processes do not load (on two cores loaded by
// stress-ng the virtual PLC's 1 ms scan starves and the session's 4.5 ms read
// deadline is missed; SCHED_FIFO for both processes did not help on the test
// machine, a VM: the p99 of write + read grew from 6.7 to 10 ms).
#include "plc_loop_process.hpp"
#include "virtual_robot_process.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using rlc::test::PlcLoopProcess;
using rlc::test::read_text;
using rlc::test::Scratch;
using rlc::test::training_rms;
using rlc::test::VirtualRobotProcess;

constexpr double kRadToDeg = 57.29577951308232;

/// The virtual S7-1200 on a free loopback port: `link` are its timing flags.
struct VirtualPlc {
  std::uint16_t port{rlc::test::free_loopback_port()};
  VirtualRobotProcess process;
  explicit VirtualPlc(std::vector<std::string> link)
      : process(
            [&] {
              link.insert(link.begin(), {"--port", std::to_string(port), "--seed", "7"});
              return link;
            }(),
            RLC_VIRTUAL_S7_1200_EXE) {}
  /// plc_loop's arguments for `scenario` (slow_link_scenario: late periods in
  /// a row bridged for three of its 10 ms periods, as its stale window).
  std::vector<std::string> plc_args(const std::string& scenario) const {
    return {"--scenario",         scenario,       "--plc", "127.0.0.1", "--port",
            std::to_string(port), "--max-late-s", "0.03"};
  }
  /// The summary line printed at SIGTERM (job median and p99).
  std::string stop() {
    process.terminate();
    (void)process.wait_exit(5s);
    return process.stderr_text();
  }
};

/// The default scenario at a 10 ms period for a 2 ms link and a 1 ms PLC
/// cycle (README "On the robot": horizon = the write job's median, 2 ms),
/// D-hat read 0.8 periods ahead, missed echoes and failed writes bridged by the last
/// command for up to five periods (50 ms, half the PLC's watchdog time: the
/// stale window, the hold and the write failures; the default 2 ms window
/// bridges no 10 ms period). The test machine is a VM whose stalls reach a
/// few periods.
std::string slow_link_scenario(const Scratch& s) {
  return rlc::test::edited_default_scenario(
      s, "slow_link.toml",
      {{"dt_s = 0.001 ", "dt_s = 0.010 "},
       {"learning_lead_s = 0.0 ", "learning_lead_s = 0.008 "},
       {"prediction_horizon_s = 0.0 ", "prediction_horizon_s = 0.002 "},
       {"max_stale_s = 0.002 ", "max_stale_s = 0.05 "},
       {"hold_last_command_s = 0.002 ", "hold_last_command_s = 0.05 "},
       {"max_write_failure_s = 0.002 ", "max_write_failure_s = 0.04 "},
       {"max_late_s = 0.003 ", "max_late_s = 0.03 "}});
}

const std::vector<std::string> kTwoMillisecondLink = {"--job-median-ms", "2", "--scan-ms", "1"};

// 20 training cycles over a 2 ms link (with the default spread and 0.5 % of
// jobs 4× slower) at a 10 ms period: each joint's cycle-20 RMS within 0.1°
// (the PD baseline's is about 5°).
TEST(VirtualS71200OverTcp, TrainsTwentyCyclesOverATwoMillisecondLink) {
  Scratch s("rlc_vplc_train");
  const std::string scenario = slow_link_scenario(s);
  ASSERT_FALSE(scenario.empty());
  VirtualPlc plc(kTwoMillisecondLink);
  ASSERT_TRUE(plc.process.start());
  auto args = plc.plc_args(scenario);
  for (const char* a : {"--cycles", "20", "--ramp-s", "2", "--json"}) args.push_back(a);
  PlcLoopProcess p(s, args);
  ASSERT_EQ(p.wait(150s), 0) << read_text(p.err);
  const json j = json::parse(read_text(p.out));
  const auto rms = training_rms(j);
  ASSERT_EQ(rms.size(), 20u);
  std::printf(
      "2 ms link, 1 ms scan, dt 10 ms, 2 ms horizon: cycle 1 RMS %.3f / %.3f deg, cycle 20 %.4f / "
      "%.4f deg\nevery cycle (deg):",
      rms.front()[0] * kRadToDeg, rms.front()[1] * kRadToDeg, rms.back()[0] * kRadToDeg,
      rms.back()[1] * kRadToDeg);
  for (const auto& c : rms) std::printf(" %.3f/%.3f", c[0] * kRadToDeg, c[1] * kRadToDeg);
  std::printf("\nsession: %s\n", j.at("statistics").dump().c_str());
  EXPECT_LE(rms.back()[0] * kRadToDeg, 0.1);
  EXPECT_LE(rms.back()[1] * kRadToDeg, 0.1);
  std::printf("%s", plc.stop().c_str());
}

// Both legs of the shipped bilateral scenario (the affected left leg with 3x
// the disturbance) on the two-leg virtual S7-1200 over a link that answers
// within the period (0.1 ms jobs, a 0.5 ms scan: a two-leg session predicts
// nothing), at a 2 ms period with the TCP windows of the one-leg tests: the
// session ends done and learning shows on every leg and joint, cycle 4 at
// most half of cycle 1 (measured: 4 % to 20 %).
TEST(VirtualS71200OverTcp, BothLegsOfABilateralScenarioTrainOverAFastLink) {
  Scratch s("rlc_vplc_bilateral");
  const std::string scenario =
      rlc::test::edited_scenario("bilateral.toml", s, "bilateral_fast_link.toml",
                                 {{"max_sequence_lag = 0", "max_sequence_lag = 1"},
                                  {"dt_s = 0.001 ", "dt_s = 0.002 "},
                                  {"max_stale_s = 0.002 ", "max_stale_s = 0.05 "},
                                  {"hold_last_command_s = 0.002 ", "hold_last_command_s = 0.02 "},
                                  {"max_write_failure_s = 0.002 ", "max_write_failure_s = 0.02 "}});
  ASSERT_FALSE(scenario.empty());
  VirtualPlc plc({"--job-median-ms", "0.1", "--scan-ms", "0.5", "--scenario", scenario});
  ASSERT_TRUE(plc.process.start());
  auto args = plc.plc_args(scenario);
  // The scenario's own 2 s soft start: a 1 s one ends with the right knee
  // within 0.1 mrad of its range-of-motion limit (it crossed it once in a run).
  for (const char* a : {"--cycles", "4", "--json"}) args.push_back(a);
  PlcLoopProcess p(s, args);
  ASSERT_EQ(p.wait(90s), 0) << read_text(p.err);
  const json j = json::parse(read_text(p.out));
  EXPECT_EQ(j.at("state"), "done");
  for (const char* side : {"left", "right"}) {
    std::vector<std::array<double, 2>> rms;
    for (const auto& c : j.at("cycles"))
      if (c.at("state") == "training" && c.at("leg") == side)
        rms.push_back({c["pos_rms_rad"][0].get<double>(), c["pos_rms_rad"][1].get<double>()});
    ASSERT_GE(rms.size(), 4u) << side;
    for (std::size_t joint = 0; joint < 2; ++joint) {
      EXPECT_LE(rms[3][joint], 0.5 * rms[0][joint]) << side << " joint " << joint;
      std::printf("%s leg joint %zu: cycle 1 RMS %.3f deg, cycle 4 %.3f deg\n", side, joint,
                  rms[0][joint] * kRadToDeg, rms[3][joint] * kRadToDeg);
    }
  }
  std::printf("%s", plc.stop().c_str());
}

// plc_probe against the published S7-1200 figures (5 ms a job, a 4 ms cycle):
// the job medians are the configured 5 ms (plus loopback TCP), the PLC cycle
// read off the cycle counter is the configured scan, the horizon is the
// README's rule, and the period it needs is refused by the default gains.
TEST(VirtualS71200OverTcp, ProbeMeasuresTheJobsAndThePlcCycle) {
  Scratch s("rlc_vplc_probe");
  VirtualPlc plc({"--job-median-ms", "5", "--scan-ms", "4"});
  ASSERT_TRUE(plc.process.start());
  PlcLoopProcess p(
      s, {"--plc", "127.0.0.1", "--port", std::to_string(plc.port), "--exchanges", "100", "--json"},
      RLC_PLC_PROBE_EXE);
  ASSERT_EQ(p.wait(60s), 0) << read_text(p.err);
  const json j = json::parse(read_text(p.out));
  const double write_ms = j["measurements"]["write"]["median_ms"];
  const double read_ms = j["measurements"]["read"]["median_ms"];
  const double cycle_ms = j["plc_cycle_ms"];
  std::printf(
      "probe: write %.2f ms, read %.2f ms, PLC cycle %.3f ms, horizon %.2f ms, period %d ms\n",
      write_ms, read_ms, cycle_ms, double(j["recommended_prediction_horizon_ms"]),
      int(j["recommended_period_ms"]));
  EXPECT_GE(write_ms, 5.0);
  EXPECT_LE(write_ms, 5.6);
  EXPECT_GE(read_ms, 5.0);
  EXPECT_LE(read_ms, 5.6);
  EXPECT_NEAR(cycle_ms, 4.0, 0.04);
  // The write's median is above the 4 ms cycle: the horizon is that median.
  EXPECT_NEAR(double(j["recommended_prediction_horizon_ms"]), write_ms, 0.05);
  EXPECT_GT(int(j["recommended_period_ms"]), 10);
  EXPECT_NE(read_text(p.err).find("exceeds the controller's max_dt_s (10 ms)"), std::string::npos)
      << read_text(p.err);
  (void)plc.stop();
}

// A port another server holds: exit 1 and one line naming the address.
TEST(VirtualS71200OverTcp, APortInUseExitsOneNamingTheAddress) {
  Scratch s("rlc_vplc_port");
  VirtualPlc first({});
  ASSERT_TRUE(first.process.start());
  PlcLoopProcess second(s, {"--port", std::to_string(first.port)}, RLC_VIRTUAL_S7_1200_EXE);
  EXPECT_EQ(second.wait(5s), 1);
  const std::string err = read_text(second.err);
  EXPECT_NE(err.find("virtual_s7_1200: cannot listen on 127.0.0.1:" + std::to_string(first.port)),
            std::string::npos)
      << err;
  (void)first.stop();
}

/// "watchdog: safe state after X ms without a new command" from the virtual PLC.
std::optional<double> watchdog_ms(const std::string& err) {
  const auto at = err.find("watchdog: safe state after ");
  double ms = 0;
  if (at == std::string::npos ||
      std::sscanf(err.c_str() + at, "watchdog: safe state after %lf ms", &ms) != 1)
    return std::nullopt;
  return ms;
}

// kill -9 of plc_loop mid-training: the PLC program's command watchdog (the
// 100 ms every command carries) takes the drives to their safe state, on the
// PLC's own clock, within one 1 ms scan of that time.
TEST(VirtualS71200OverTcp, KillNineOfThePcLeavesThePlcSafeWithinItsWatchdogTime) {
  Scratch s("rlc_vplc_kill9");
  const std::string scenario = slow_link_scenario(s);
  ASSERT_FALSE(scenario.empty());
  VirtualPlc plc(kTwoMillisecondLink);
  ASSERT_TRUE(plc.process.start());
  auto args = plc.plc_args(scenario);
  for (const char* a : {"--cycles", "20", "--ramp-s", "1"}) args.push_back(a);
  PlcLoopProcess p(s, args);
  std::this_thread::sleep_for(4s);  // soft start done: training
  ASSERT_EQ(::kill(p.pid, SIGKILL), 0);
  const auto killed = std::chrono::steady_clock::now();
  std::optional<double> ms;
  while (!(ms = watchdog_ms(plc.process.stderr_text())) &&
         std::chrono::steady_clock::now() < killed + 5s)
    std::this_thread::sleep_for(5ms);
  const double wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - killed).count();
  ASSERT_TRUE(ms.has_value()) << plc.process.stderr_text();
  std::printf("kill -9: PLC safe %.0f ms after the last command (seen %.0f ms after the kill)\n",
              *ms, wall_ms);
  EXPECT_GE(*ms, 100.0 - 1.0);
  EXPECT_LE(*ms, 100.0 + 1.0);
  // The last command came at most one 10 ms period before the kill.
  EXPECT_LE(wall_ms, 100.0 + 1.0 + 50.0);
  (void)plc.stop();
}

// Two sessions in a row: the first ends by writing mode idle (the watchdog
// disarmed), so the second starts and trains with no operator action and the
// PLC's watchdog never fires.
TEST(VirtualS71200OverTcp, TwoSessionsInARowTheSecondTrainsWithNoOperatorAction) {
  Scratch s("rlc_vplc_twice");
  const std::string scenario = slow_link_scenario(s);
  ASSERT_FALSE(scenario.empty());
  VirtualPlc plc(kTwoMillisecondLink);
  ASSERT_TRUE(plc.process.start());
  rlc::test::expect_two_sessions_in_a_row(s, plc.plc_args(scenario));
  const std::string err = plc.stop();
  EXPECT_EQ(err.find("watchdog"), std::string::npos) << err;
}

}  // namespace
