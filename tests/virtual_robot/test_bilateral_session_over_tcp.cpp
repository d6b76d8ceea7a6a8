// Both legs in one therapy session as a user runs it on hardware —
// `plc_loop --scenario <bilateral> --plc HOST` — against the two-leg virtual
// robot (node-snap7 server + `rlc_virtual_robot --bilateral --at-rest`, the
// legs at rest at different postures) over TCP, in real time at a 2 ms period:
// each leg soft-starts from its own posture, a fault on one leg stops both in
// the same period, Ctrl-C soft-stops both, and each leg's profile carries over
// to the next session.
#include "plc_loop_process.hpp"
#include "virtual_robot_process.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <rlc/learning/learned_profile.hpp>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using namespace std::chrono_literals;
using namespace rlc;
using nlohmann::json;
using test::lines_of;
using test::PlcLoopProcess;
using test::read_text;
using test::Scratch;
using test::VirtualRobotRig;
namespace fs = std::filesystem;

/// The shipped bilateral scenario for the virtual robot, whose plant is the
/// default patient on both legs: [patient.left] without its own segments and
/// disturbance scale, and the TCP session's settings of
/// test_session_over_tcp.cpp (2 ms period, an echo lag of 1, a 0.1 s stale window).
std::string tcp_bilateral_scenario(const Scratch& s) {
  return test::edited_scenario("bilateral.toml", s, "bilateral_tcp.toml",
                               {{"height_m = 1.7\n", "\n"},
                                {"mass_kg = 65.0\n", "\n"},
                                {"disturbance_scale = 3.0 ", "disturbance_scale = 1.0 "},
                                {"max_sequence_lag = 0", "max_sequence_lag = 1"},
                                {"dt_s = 0.001 ", "dt_s = 0.002 "},
                                {"max_stale_s = 0.002 ", "max_stale_s = 0.1 "}});
}

constexpr int kPeriodsPerSecond = 500;  // the 2 ms period

std::vector<std::string> plc_args(const VirtualRobotRig& rig, const std::string& scenario) {
  std::vector<std::string> a = {"--scenario", scenario, "--plc", "127.0.0.1"};
  a.insert(a.end(), {"--port", std::to_string(rig.port)});
  a.insert(a.end(), {"--db-command", std::to_string(VirtualRobotRig::kCommandDb)});
  a.insert(a.end(), {"--db-feedback", std::to_string(VirtualRobotRig::kFeedbackDb)});
  a.insert(a.end(), {"--io-periods", "20", "--max-late-s", "60", "--await-echo"});
  return a;
}

/// The two-leg robot at rest, its plant at the session's period.
std::vector<std::string> robot_args(std::vector<std::string> extra = {}) {
  extra.insert(extra.begin(), {"--bilateral", "--at-rest", "--period-us", "2000"});
  return extra;
}

/// A session log as rows of fields, with its header's column indices.
struct Log {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(const std::string& name) const {
    for (std::size_t k = 0; k < header.size(); ++k)
      if (header[k] == name) return int(k);
    return -1;
  }
  const std::string& at(std::size_t row, const std::string& name) const {
    return rows[row][std::size_t(col(name))];
  }
  double num(std::size_t row, const std::string& name) const { return std::stod(at(row, name)); }
};
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream s(line);
  for (std::string x; std::getline(s, x, ',');) f.push_back(x);
  return f;
}
Log read_log(const std::string& path) {
  Log log;
  const auto lines = lines_of(read_text(path));
  if (lines.empty()) return log;
  log.header = split(lines[0]);
  for (std::size_t i = 1; i < lines.size(); ++i) log.rows.push_back(split(lines[i]));
  return log;
}

/// Waits until the partial log shows training (false after 60 s).
bool wait_for_training(const Scratch& s) {
  const auto give_up = std::chrono::steady_clock::now() + 60s;
  while (std::chrono::steady_clock::now() < give_up) {
    if (read_text(s.file("session_log.csv.partial")).find(",training,") != std::string::npos)
      return true;
    std::this_thread::sleep_for(100ms);
  }
  return false;
}

/// RMS (rad) of each training cycle of `side` in a --json report.
std::vector<std::array<double, 2>> training_rms(const json& j, const std::string& side) {
  std::vector<std::array<double, 2>> out;
  for (const auto& c : j.at("cycles"))
    if (c.at("state") == "training" && c.at("leg") == side)
      out.push_back({c["pos_rms_rad"][0].get<double>(), c["pos_rms_rad"][1].get<double>()});
  return out;
}

constexpr const char* kSides[] = {"left", "right"};

// 1. Two legs at rest at different postures (phase 0 and phase 0.5 of the
//    gait): in the first period of the ramp each leg's reference is its own
//    measured posture; both legs train their cycles and the session ends done.
TEST(BilateralSessionOverTcp, BothLegsSoftStartFromTheirOwnPosturesAndTrain) {
  Scratch s("rlc_bilateral_tcp_start");
  const std::string scenario = tcp_bilateral_scenario(s);
  ASSERT_FALSE(scenario.empty());
  VirtualRobotRig rig(robot_args());
  ASSERT_TRUE(rig.start());
  auto args = plc_args(rig, scenario);
  for (const char* a : {"--cycles", "2", "--ramp-s", "1", "--json"}) args.push_back(a);
  args.insert(args.end(), {"--out", s.dir.string()});
  PlcLoopProcess p(s, args);
  ASSERT_EQ(p.wait(90s), 0) << read_text(p.err);
  const json j = json::parse(read_text(p.out));
  EXPECT_EQ(j.at("state"), "done");
  EXPECT_EQ(j.at("legs"), 2);
  for (const char* side : kSides) EXPECT_EQ(training_rms(j, side).size(), 2u) << side;
  const Log log = read_log(s.file("session_log.csv"));
  ASSERT_GE(log.col("left_theta_d_hip_rad"), 0);
  ASSERT_GE(log.col("right_theta_d_hip_rad"), 0);
  // The ramp's first period: the first soft-start row whose controller ran (τ ≠ 0).
  std::size_t first = 0;
  while (first < log.rows.size() &&
         !(log.at(first, "state") == "soft_start" && log.num(first, "left_tau_hip_nm") != 0.0))
    ++first;
  ASSERT_LT(first, log.rows.size());
  double apart = 0;
  for (const char* joint : {"hip", "knee"}) {
    for (const char* side : kSides) {
      const std::string leg = side;
      const double desired = log.num(first, leg + "_theta_d_" + joint + "_rad");
      const double measured = log.num(first, leg + "_theta_" + joint + "_rad");
      EXPECT_NEAR(desired, measured, 1e-3) << leg << " " << joint;  // one period of motion
    }
    apart =
        std::max(apart, std::abs(log.num(first, std::string("left_theta_d_") + joint + "_rad") -
                                 log.num(first, std::string("right_theta_d_") + joint + "_rad")));
  }
  EXPECT_GT(apart, 0.1) << "the legs started at the same posture";
}

// 2. Every rope of the right leg goes slack mid-training: the right leg's
//    supervisor latches, and in that same period both legs write the preload
//    (every row of the log has both legs safe or neither); plc_loop exits 1
//    with one line naming the right leg.
TEST(BilateralSessionOverTcp, AFaultOnOneLegStopsBothLegsInTheSamePeriod) {
  Scratch s("rlc_bilateral_tcp_fault");
  const std::string scenario = tcp_bilateral_scenario(s);
  ASSERT_FALSE(scenario.empty());
  // Slack after 4 s of plant time: idle, a 1 s ramp, then training.
  VirtualRobotRig rig(robot_args({"--slack-right-after", std::to_string(4 * kPeriodsPerSecond)}));
  ASSERT_TRUE(rig.start());
  auto args = plc_args(rig, scenario);
  for (const char* a : {"--cycles", "50", "--ramp-s", "1"}) args.push_back(a);
  args.insert(args.end(), {"--out", s.dir.string()});
  PlcLoopProcess p(s, args);
  ASSERT_EQ(p.wait(90s), 1) << read_text(p.err);
  const auto err = lines_of(read_text(p.err));
  ASSERT_EQ(err.size(), 1u) << read_text(p.err);
  EXPECT_NE(err[0].find("right leg"), std::string::npos) << err[0];
  const Log log = read_log(s.file("session_log.csv"));
  ASSERT_GT(log.rows.size(), 2u);
  std::size_t fault = 0;
  while (fault < log.rows.size() && log.at(fault, "state") != "fault") ++fault;
  ASSERT_LT(fault, log.rows.size());
  ASSERT_GT(fault, 0u);
  EXPECT_EQ(log.at(fault - 1, "state"), "training");
  EXPECT_EQ(log.at(fault, "left_safe_output"), "1");
  EXPECT_EQ(log.at(fault, "right_safe_output"), "1");
  for (std::size_t i = 0; i < log.rows.size(); ++i)
    ASSERT_EQ(log.at(i, "left_safe_output"), log.at(i, "right_safe_output")) << "row " << i;
  EXPECT_NE(log.at(fault, "fault_reason"), "none");
  EXPECT_NE(log.at(fault, "fault_reason"), "other_leg_fault");
}

// 3. Ctrl-C mid-training: both legs ramp back to rest together (soft stop, a
//    1 s ramp) and the session ends done, exit 0, with both legs at the preload.
TEST(BilateralSessionOverTcp, CtrlCSoftStopsBothLegs) {
  Scratch s("rlc_bilateral_tcp_sigint");
  const std::string scenario = tcp_bilateral_scenario(s);
  ASSERT_FALSE(scenario.empty());
  VirtualRobotRig rig(robot_args());
  ASSERT_TRUE(rig.start());
  auto args = plc_args(rig, scenario);
  for (const char* a : {"--cycles", "50", "--ramp-s", "1", "--json"}) args.push_back(a);
  args.insert(args.end(), {"--out", s.dir.string()});
  PlcLoopProcess p(s, args);
  ASSERT_TRUE(wait_for_training(s)) << read_text(p.err);
  std::this_thread::sleep_for(1s);
  ASSERT_EQ(::kill(p.pid, SIGINT), 0);
  ASSERT_EQ(p.wait(30s), 0) << read_text(p.err);
  const json j = json::parse(read_text(p.out));
  EXPECT_EQ(j.at("state"), "done");
  const Log log = read_log(s.file("session_log.csv"));
  ASSERT_GT(log.rows.size(), 2u);
  long soft_stop = 0;
  for (std::size_t i = 0; i < log.rows.size(); ++i) soft_stop += log.at(i, "state") == "soft_stop";
  // One ramp of ramp_s for both legs: its last period reaches rest and is logged done.
  EXPECT_EQ(soft_stop, kPeriodsPerSecond - 1);
  const std::size_t last = log.rows.size() - 1;
  EXPECT_EQ(log.at(last, "state"), "done");
  EXPECT_EQ(log.at(last, "left_safe_output"), "1");
  EXPECT_EQ(log.at(last, "right_safe_output"), "1");
}

// 4. Each leg's profile is saved in its own file (its side in the patient id)
//    and reloaded by the next session; the second session's first whole
//    training cycle on each leg is at most 10 % of the first session's (per
//    joint; a training cycle's row is whole from the second on: the first
//    began in the ramp).
TEST(BilateralSessionOverTcp, PerLegProfilesCarryOverAndTheSecondSessionStartsFromThem) {
  Scratch s("rlc_bilateral_tcp_profile");
  const std::string scenario = tcp_bilateral_scenario(s);
  ASSERT_FALSE(scenario.empty());
  // A robot of its own for each session: the stand-in's disturbance runs on
  // its own gait clock, which a second session on the same process would
  // meet half-way through a cycle (the patient's own D(φ) follows the gait).
  const auto run = [&](const char* cycles) -> json {
    VirtualRobotRig rig(robot_args());
    if (!rig.start()) return json::object();
    auto a = plc_args(rig, scenario);
    for (const char* x : {"--ramp-s", "1", "--json", "--patient", "P-42", "--cycles", cycles})
      a.push_back(x);
    a.insert(a.end(), {"--profile", s.file("p.rlcprof")});
    PlcLoopProcess p(s, a);
    EXPECT_EQ(p.wait(120s), 0) << read_text(p.err);
    return json::parse(read_text(p.out));
  };
  const json first = run("9");
  ASSERT_TRUE(fs::exists(s.file("p.left.rlcprof")));
  ASSERT_TRUE(fs::exists(s.file("p.right.rlcprof")));
  EXPECT_EQ(load_profile(s.file("p.left.rlcprof")).patient_id, "P-42/left");
  EXPECT_EQ(load_profile(s.file("p.right.rlcprof")).patient_id, "P-42/right");
  std::this_thread::sleep_for(500ms);
  const json second = run("2");
  for (const char* side : kSides) {
    const auto a = training_rms(first, side), b = training_rms(second, side);
    ASSERT_GE(a.size(), 2u) << side;
    ASSERT_GE(b.size(), 2u) << side;
    for (int joint = 0; joint < 2; ++joint) {
      EXPECT_LE(b[1][std::size_t(joint)], 0.10 * a[1][std::size_t(joint)])
          << side << " joint " << joint;
      std::printf("%s leg joint %d: session 1 cycle 1 RMS %.4f deg, session 2 cycle 1 %.4f deg\n",
                  side, joint, a[1][std::size_t(joint)] * 180 / M_PI,
                  b[1][std::size_t(joint)] * 180 / M_PI);
    }
  }
}

}  // namespace
