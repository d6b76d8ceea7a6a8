// The therapy session as a user runs it on hardware — `plc_loop --plc HOST` —
// against the virtual robot (node-snap7 server + the leg plant process) over
// TCP: convergence like the in-process stub, a server killed mid-training, a
// frozen PLC. plc_loop is paced at 1 kHz in real time here.
#include "plc_loop_process.hpp"
#include "virtual_robot_process.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <rlc/learning/learned_profile.hpp>
#include <rlc/transport/s7/s7.hpp>

#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace {

using namespace std::chrono_literals;
using namespace rlc;
using nlohmann::json;
using test::lines_of;
using test::PlcLoopProcess;
using test::read_text;
using test::Scratch;
using test::training_rms;
using test::VirtualRobotRig;
namespace fs = std::filesystem;

/// Stale-feedback window of the TCP scenario (periods bridged before the fault).
constexpr int kStaleWindow = 50;

/// The default scenario for a virtual PLC on a shared machine: [loop]
/// max_sequence_lag = 1 (the robot answers each command within a period, but a
/// read may still see the previous echo) and [safety] max_stale_s = 0.1 (50 periods)
/// (the node server and the robot are not real-time processes; a real PLC's
/// window is the scenario's 2).
std::string tcp_scenario(const Scratch& s) {
  return test::edited_default_scenario(
      s, "tcp.toml",
      {{"max_sequence_lag = 0", "max_sequence_lag = 1"},
       {"dt_s = 0.001 ", "dt_s = 0.002 "},
       {"max_stale_s = 0.002 ", "max_stale_s = " + std::to_string(kStaleWindow * 0.002) + " "}});
}

// The node server's round trips sometimes exceed a 1 ms period on a shared
// CI machine: the transport deadlines get 20 periods, the read waits for the
// echo of the last command (the lockstep robot steps its plant once per
// command, so simulated time stays exact and the run is the stub's), and
// lateness is not judged here (the session tests cover the deadline budget).
// The sessions here run at a 2 ms period (tcp_scenario), the robot's plant
// with them: at 1 ms, three busy processes (plc_loop, the robot, the node
// server) on two cores made late periods and timed-out writes a matter of the
// machine's load (two fresh-clone CI runs failed that way).
constexpr int kPeriodsPerSecond = 500;
std::vector<std::string> robot_args(std::vector<std::string> extra) {
  extra.insert(extra.end(), {"--period-us", "2000"});
  return extra;
}

std::vector<std::string> plc_args(const VirtualRobotRig& rig, const std::string& scenario) {
  std::vector<std::string> a = {"--scenario", scenario, "--plc", "127.0.0.1"};
  a.insert(a.end(), {"--port", std::to_string(rig.port)});
  a.insert(a.end(), {"--db-command", std::to_string(VirtualRobotRig::kCommandDb)});
  a.insert(a.end(), {"--db-feedback", std::to_string(VirtualRobotRig::kFeedbackDb)});
  a.insert(a.end(), {"--io-periods", "20", "--max-late-s", "60", "--await-echo"});
  return a;
}

// Column `name` of a session log header line.
int column(const std::string& header, const std::string& name) {
  std::stringstream s(header);
  int k = 0;
  for (std::string f; std::getline(s, f, ','); ++k)
    if (f == name) return k;
  return -1;
}
std::string field(const std::string& line, int k) {
  std::stringstream s(line);
  std::string f;
  for (int i = 0; i <= k; ++i) std::getline(s, f, ',');
  return f;
}

// 1. 20 cycles of RLC through the session over TCP converge like the same
//    session on the in-process stub PLC: per-cycle RMS within 2× either way
//    (or 0.01° of it), cycle 20 at most 0.1° per joint.
TEST(SessionOverTcp, TwentyCyclesConvergeWithinTwiceTheInProcessStub) {
  Scratch s("rlc_session_tcp");
  const std::string scenario = tcp_scenario(s);
  ASSERT_FALSE(scenario.empty());
  json stub;
  {
    PlcLoopProcess p(s, {"--cycles", "20", "--json", "--scenario", scenario});
    ASSERT_EQ(p.wait(120s), 0) << read_text(p.err);
    stub = json::parse(read_text(p.out));
  }
  VirtualRobotRig rig(robot_args({"--at-rest"}));  // the leg at rest, as the stub PLC starts it
  ASSERT_TRUE(rig.start());
  auto args = plc_args(rig, scenario);
  for (const char* a : {"--cycles", "20", "--json"}) args.push_back(a);
  PlcLoopProcess p(s, args);
  const int code = p.wait(150s);
  ASSERT_EQ(code, 0) << read_text(p.err);
  const json tcp = json::parse(read_text(p.out));
  EXPECT_EQ(tcp.at("transport"), "s7");
  EXPECT_EQ(tcp.at("state"), "done");
  const auto a = training_rms(tcp), b = training_rms(stub);
  ASSERT_EQ(a.size(), 20u);
  ASSERT_EQ(b.size(), 20u);
  // Per cycle: within 2x of the stub, or within 0.01 deg of it. Under load a
  // late period skips the controller (the last command is held), so the
  // learned state drifts from the stub's by a few periods' worth: once both
  // are down at 0.001-0.002 deg that can double a cycle's RMS (measured with
  // both cores loaded: 3.9e-5 vs 1.8e-5 rad at cycle 18), while a real fault
  // of the session is degrees. Cycle 20 at most 0.1 deg per joint (PD: ~5).
  const double allowance_rad = deg_to_rad(0.01);
  double worst = 1;
  for (std::size_t c = 0; c < a.size(); ++c)
    for (int j = 0; j < 2; ++j) {
      const double ratio = std::max(a[c][j] / b[c][j], b[c][j] / a[c][j]);
      EXPECT_TRUE(ratio <= 2.0 || std::abs(a[c][j] - b[c][j]) <= allowance_rad)
          << "training cycle " << c + 1 << " joint " << j << ": tcp " << a[c][j] << " stub "
          << b[c][j];
      worst = std::max(worst, ratio);
    }
  for (int j = 0; j < 2; ++j) {
    EXPECT_LT(a.back()[j], 0.2 * a.front()[j]);  // it learned
    EXPECT_LE(a.back()[j], deg_to_rad(0.1)) << "joint " << j;
  }
  std::printf(
      "20 training cycles over TCP: worst per-cycle ratio to the stub %.4f; late periods "
      "%s, safe-output periods %s\n",
      worst, tcp["statistics"]["late_periods"].dump().c_str(),
      tcp["statistics"]["safe_output_periods"].dump().c_str());
}

// 2. The server dies mid-training: the fault latches within the watchdog
//    window, the log (complete, under its final name) and the profile are
//    saved, and plc_loop exits non-zero with one line naming the cause.
TEST(SessionOverTcp, ServerKilledMidTrainingLatchesSavesAndExitsNamingTheCause) {
  Scratch s("rlc_session_kill");
  const std::string scenario = tcp_scenario(s);
  ASSERT_FALSE(scenario.empty());
  VirtualRobotRig rig(robot_args({}));
  ASSERT_TRUE(rig.start());
  auto args = plc_args(rig, scenario);
  for (const char* a : {"--cycles", "50", "--ramp-s", "1"}) args.push_back(a);
  args.insert(args.end(), {"--out", s.dir.string(), "--profile", s.file("p.rlcprof")});
  PlcLoopProcess p(s, args);
  // Wait until the log shows training, then kill the server.
  const std::string partial = s.file("session_log.csv.partial");
  const auto give_up = std::chrono::steady_clock::now() + 60s;
  bool training = false;
  while (!training && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(200ms);
    training = read_text(partial).find(",training,") != std::string::npos;
  }
  ASSERT_TRUE(training) << "never reached training: " << read_text(p.err);
  std::this_thread::sleep_for(1s);  // a second of learning
  rig.server.kill_hard();
  const int code = p.wait(30s);
  EXPECT_EQ(code, 1);
  const auto err = lines_of(read_text(p.err));
  ASSERT_EQ(err.size(), 1u) << read_text(p.err);
  EXPECT_NE(err[0].find("plc_loop: fault"), std::string::npos) << err[0];
  // The link loss shows first as failing reads or as failing writes (the
  // command heartbeat), whichever call meets the dead link first.
  EXPECT_TRUE(err[0].find("feedback reads failing") != std::string::npos ||
              err[0].find("command heartbeat lost") != std::string::npos)
      << err[0];
  // The log: complete (renamed), the fault within the watchdog window of the
  // first failed call.
  ASSERT_TRUE(fs::exists(s.file("session_log.csv")));
  EXPECT_FALSE(fs::exists(partial));
  const auto rows = lines_of(read_text(s.file("session_log.csv")));
  ASSERT_GT(rows.size(), 2u);
  const int state = column(rows[0], "state"), read = column(rows[0], "read_status"),
            write = column(rows[0], "write_status");
  ASSERT_GE(state, 0);
  ASSERT_GE(read, 0);
  ASSERT_GE(write, 0);
  const auto failed = [&](long i) {
    return field(rows[std::size_t(i)], read) != "ok" || field(rows[std::size_t(i)], write) != "ok";
  };
  long first_fault = -1;
  for (std::size_t i = 1; i < rows.size() && first_fault < 0; ++i)
    if (field(rows[i], state) == "fault") first_fault = long(i);
  ASSERT_GT(first_fault, 0);
  // The link loss: the run of failed calls that ends in the fault. An earlier
  // transient timeout (a loaded machine, e.g. under ASan) that the watchdog
  // bridged and that recovered is not it.
  long first_failed = first_fault;
  while (first_failed > 1 && failed(first_failed - 1)) --first_failed;
  ASSERT_TRUE(failed(first_failed)) << rows[std::size_t(first_failed)];
  EXPECT_LE(first_fault - first_failed, kStaleWindow) << rows[std::size_t(first_fault)];
  EXPECT_EQ(field(rows.back(), state), "fault");
  // The profile saved at the fault loads and holds what was learned.
  const LearnedProfile prof = load_profile(s.file("p.rlcprof"));
  EXPECT_TRUE(std::any_of(prof.k_hat.begin(), prof.k_hat.end(), [](double v) { return v != 0; }));
  EXPECT_FALSE(fs::exists(s.file("p.rlcprof.tmp")));
}

// 3. A frozen PLC (its feedback DB never changes): the session never leaves
//    soft start, nothing but the T_min preload goes out (the first command
//    included), the stale-feedback fault latches within the watchdog window,
//    and plc_loop exits non-zero naming the cause.
TEST(SessionOverTcp, FrozenPlcGetsOnlyThePreloadAndTheSessionExitsNamingTheCause) {
  Scratch s("rlc_session_frozen");
  const std::string scenario = tcp_scenario(s);
  ASSERT_FALSE(scenario.empty());
  VirtualRobotRig rig(robot_args({"--freeze-feedback-after", "0"}));
  ASSERT_TRUE(rig.start());
  auto args = plc_args(rig, scenario);
  args.insert(args.end(), {"--out", s.dir.string()});
  PlcLoopProcess p(s, args);
  EXPECT_EQ(p.wait(30s), 1);
  const auto err = lines_of(read_text(p.err));
  ASSERT_EQ(err.size(), 1u) << read_text(p.err);
  EXPECT_NE(err[0].find("feedback stale"), std::string::npos) << err[0];
  const auto rows = lines_of(read_text(s.file("session_log.csv")));
  ASSERT_GT(rows.size(), 1u);
  const int state = column(rows[0], "state"), t0 = column(rows[0], "tension_0_n");
  ASSERT_GE(t0, 0);
  long first_fault = -1;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::string st = field(rows[i], state);
    // idle until plc_loop's operator has seen the first period and started.
    EXPECT_TRUE(st == "idle" || st == "soft_start" || st == "fault") << rows[i];
    for (int r = 0; r < 6; ++r) EXPECT_EQ(std::stod(field(rows[i], t0 + r)), 10.0) << rows[i];
    if (first_fault < 0 && st == "fault") first_fault = long(i);
  }
  // Row 1 is period 0 (no echo judged yet); from period 1 on the echo never
  // advances: periods 1 .. window are bridged, period window + 1 latches (row
  // window + 2).
  EXPECT_EQ(first_fault, kStaleWindow + 2);
  // What the server holds as the command: the preload.
  S7ClientConfig c;
  c.host = "127.0.0.1";
  c.port = rig.port;
  S7Client observer(c);
  ASSERT_EQ(observer.connect(TransportClock::now() + 3s), TransportStatus::kOk);
  CommandBuffer on_server{};
  ASSERT_EQ(observer.read_db(VirtualRobotRig::kCommandDb, 0, on_server, TransportClock::now() + 1s),
            TransportStatus::kOk);
  BasicCommandBlock<double> held;
  ASSERT_EQ(decode(on_server, held), CodecStatus::kOk);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(held.tension_n[0][i], 10.0) << i;
}

}  // namespace

namespace {

/// Rows of a session log that parse: every field of every line after the
/// header, as many as the header has; the index of the first that does not.
struct LogCheck {
  std::size_t rows{0};
  long last_period{-1};
  std::size_t bad_row{0};  ///< 0: none
};
LogCheck check_log(const std::string& text) {
  LogCheck c;
  const auto rows = lines_of(text);
  if (rows.empty()) return c;
  const auto columns = std::count(rows[0].begin(), rows[0].end(), ',');
  const int period = column(rows[0], "period");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (std::count(rows[i].begin(), rows[i].end(), ',') != columns) {
      c.bad_row = i;
      return c;
    }
    c.last_period = std::stol(field(rows[i], period));
    ++c.rows;
  }
  return c;
}

/// The watchdog line the virtual robot writes when its PLC latches: ms and plant period.
std::optional<std::pair<double, long>> watchdog_line(const std::string& err) {
  const auto at = err.find("watchdog: safe state after ");
  if (at == std::string::npos) return std::nullopt;
  double ms = 0;
  long period = 0;
  if (std::sscanf(err.c_str() + at,
                  "watchdog: safe state after %lf ms without a new command, plant period %ld", &ms,
                  &period) != 2)
    return std::nullopt;
  return std::make_pair(ms, period);
}

}  // namespace

// 4. Two sessions in a row on a PLC whose watchdog runs: the first ends with
//    mode idle (the watchdog disarmed), the second reaches training and done
//    with no operator action.
TEST(SessionOverTcp, TwoSessionsInARowTheSecondTrainsWithNoOperatorAction) {
  Scratch s("rlc_session_twice");
  const std::string scenario = tcp_scenario(s);
  ASSERT_FALSE(scenario.empty());
  VirtualRobotRig rig(robot_args({"--at-rest", "--watchdog"}));
  ASSERT_TRUE(rig.start());
  rlc::test::expect_two_sessions_in_a_row(s, plc_args(rig, scenario));
  EXPECT_EQ(rig.robot.stderr_text().find("watchdog"), std::string::npos) << rig.robot.stderr_text();
}

// 5. kill -9 of plc_loop mid-training: the PLC's watchdog reaches its safe
//    state within its time (measured by the robot on the wall clock), the log
//    parses to at most 1 s before the kill, the profile of the last completed
//    cycle loads; the next run refuses the latched watchdog naming it and
//    trains after --reset-plc-fault.
TEST(SessionOverTcp, KillNineMidTrainingLeavesASafePlcAParsableLogAndTheProfile) {
  Scratch s("rlc_session_kill9");
  const std::string scenario = tcp_scenario(s);
  ASSERT_FALSE(scenario.empty());
  VirtualRobotRig rig(robot_args({"--at-rest", "--watchdog"}));
  ASSERT_TRUE(rig.start());
  const std::string profile = s.file("p.rlcprof");
  {
    auto args = plc_args(rig, scenario);
    for (const char* a : {"--cycles", "100", "--ramp-s", "1", "--patient", "P-9"})
      args.push_back(a);
    args.insert(args.end(), {"--out", s.dir.string(), "--profile", profile});
    PlcLoopProcess p(s, args);
    // Two completed training cycles (the profile exists after the first).
    const auto give_up = std::chrono::steady_clock::now() + 60s;
    while (!std::filesystem::exists(profile) && std::chrono::steady_clock::now() < give_up)
      std::this_thread::sleep_for(50ms);
    ASSERT_TRUE(std::filesystem::exists(profile)) << read_text(p.err);
    std::this_thread::sleep_for(3500ms);  // past the second cycle's end
    ::kill(p.pid, SIGKILL);
    ASSERT_EQ(p.wait(5s), 128 + SIGKILL);
  }
  // The PLC side: safe state within the 100 ms written with every command
  // (the robot polls every ~0.3 ms: 5 ms allowance for the poll and the load;
  // in lockstep the plant period after the last command, 2 ms, counts too).
  std::optional<std::pair<double, long>> wd;
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (!(wd = watchdog_line(rig.robot.stderr_text())) && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(20ms);
  ASSERT_TRUE(wd.has_value()) << rig.robot.stderr_text();
  // Wall time from the last command: 100 ms less the plant period it already
  // stepped on, less 1 ms of clock granularity.
  EXPECT_GE(wd->first, 100.0 - 2.0 - 1.0);
  EXPECT_LE(wd->first, 105.0);
  std::printf("kill -9: PLC watchdog safe state %.1f ms after the last command\n", wd->first);
  // The log: the .partial file parses row by row, and its last period is at
  // most 1 s (kPeriodsPerSecond periods) before the plant's last period
  // (lockstep: one plant period per command period).
  const std::string partial = read_text(s.file("session_log.csv.partial"));
  const LogCheck log = check_log(partial);
  EXPECT_EQ(log.bad_row, 0u) << "row " << log.bad_row << " does not parse";
  ASSERT_GT(log.rows, std::size_t(kPeriodsPerSecond));
  EXPECT_GE(log.last_period, wd->second - kPeriodsPerSecond) << "plant period " << wd->second;
  EXPECT_LE(log.last_period, wd->second);
  // The profile of the last completed cycle: complete, for this patient.
  const LearnedProfile lp = load_profile(profile);
  EXPECT_EQ(lp.patient_id, "P-9");
  EXPECT_FALSE(std::filesystem::exists(profile + ".tmp"));
  EXPECT_TRUE(std::any_of(lp.k_hat.begin(), lp.k_hat.end(), [](double v) { return v != 0; }));
  // The next run: the latched watchdog is refused by name, then reset explicitly.
  {
    auto args = plc_args(rig, scenario);
    for (const char* a : {"--cycles", "1", "--ramp-s", "1"}) args.push_back(a);
    PlcLoopProcess p(s, args);
    EXPECT_EQ(p.wait(30s), 1);
    EXPECT_NE(read_text(p.err).find("command watchdog (bit 17)"), std::string::npos)
        << read_text(p.err);
  }
  {
    auto args = plc_args(rig, scenario);
    for (const char* a : {"--cycles", "1", "--ramp-s", "1", "--reset-plc-fault"}) args.push_back(a);
    PlcLoopProcess p(s, args);
    EXPECT_EQ(p.wait(60s), 0) << read_text(p.err);
  }
}

// 6. Drives not referenced: no command ever carries mode torque; Ctrl-C while
//    the session waits for the PLC ends plc_loop within a second.
TEST(SessionOverTcp, NotReferencedNoTorqueAndCtrlCEndsWithinOneSecond) {
  Scratch s("rlc_session_unreferenced");
  const std::string scenario = tcp_scenario(s);
  ASSERT_FALSE(scenario.empty());
  VirtualRobotRig rig(robot_args({"--at-rest", "--unreferenced"}));
  ASSERT_TRUE(rig.start());
  PlcLoopProcess p(s, plc_args(rig, scenario));
  S7ClientConfig c;
  c.host = "127.0.0.1";
  c.port = rig.port;
  S7Client observer(c);
  ASSERT_EQ(observer.connect(TransportClock::now() + 3s), TransportStatus::kOk);
  CommandBuffer cmd{};
  int reads = 0, torque = 0, sequences = 0;
  std::int32_t last = 0;
  const auto until = std::chrono::steady_clock::now() + 2s;
  while (std::chrono::steady_clock::now() < until) {
    if (observer.read_db(VirtualRobotRig::kCommandDb, 0, cmd, TransportClock::now() + 1s) !=
        TransportStatus::kOk)
      continue;
    ++reads;
    torque += be::get_i16(&cmd[command_layout::kMode]) == int(PlcMode::kTorque);
    const std::int32_t seq = be::get_i32(&cmd[command_layout::kSequence]);
    sequences += seq != last;
    last = seq;
  }
  EXPECT_GT(reads, 100);
  EXPECT_GT(sequences, 50);  // the session was running, writing its idle commands
  EXPECT_EQ(torque, 0);
  const auto t0 = std::chrono::steady_clock::now();
  ::kill(p.pid, SIGINT);
  const int code = p.wait(5s);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(code, 0) << read_text(p.err);
  EXPECT_LE(took, 1.0);
  EXPECT_NE(read_text(p.err).find("stopped before the session moved"), std::string::npos)
      << read_text(p.err);
  std::printf("not referenced: %d command reads, none in torque; Ctrl-C to exit %.3f s\n", reads,
              took);
}
