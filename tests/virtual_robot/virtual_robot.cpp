// rlc_virtual_robot: the leg plant of the stand-in PLC behind a real S7 server,
// reached over TCP exactly like the robot's PLC ("virtual robot").
//
//   rlc_virtual_robot --port P [--host 127.0.0.1] [--command-db 100] [--feedback-db 101]
//                     [--max-periods N] [--realtime] [--idle-timeout-s S]
//                     [--freeze-feedback-after N] [--at-rest] [--bilateral]
//                     [--watchdog] [--unreferenced] [--period-us US]
//                     [--slack-right-after N]
//
// Design (why two processes): the S7 server is the node-snap7 test server
// (tests/transport/snap7_server/server.js), i.e. real Snap7 server code, not a
// second server written for rlc; the plant is this separate C++ process, an S7
// *client* of the same server, using rlc's own S7Client. The controller under
// test (ControlLoop + S7Transport) is a third party on the same server and sees
// exactly what it would see against hardware: DB100 holds the command, DB101
// the feedback (docs/s7-data-blocks.md). Killing the server process is then a
// real link loss for both clients.
//
// The plant is SimulatedPlc itself (rlc/virtual_plc/simulated_plc.hpp): the
// command bytes read from the server are decoded and handed to write_command,
// read_feedback integrates one period (eq. 3, A′(θ)T minus D(φ)) and encodes
// the feedback block, whose bytes are written back. No second leg integration.
//
// Pacing:
// - lockstep (default): the plant steps once per command period, on each NEW
//   command sequence (a sequence that jumped by n — commands overwritten
//   before this process read them — steps n periods on the newest command).
//   A loop that waits for the echo of its last sequence before computing gets
//   exactly the in-process SimulatedPlc behaviour; one that does not sees a
//   sequence lag of at most 1, and plant time never drifts from its clock.
// - --realtime: free-running at 1 kHz (steady clock): every period the command
//   DB is read and applied (as a PLC acts on its DB each cycle) and the plant
//   steps, whether or not the controller kept up.
//
// Bounded: exits 0 after --max-periods plant periods or on SIGTERM/SIGINT;
// exits 1 with one line on stderr when the server goes away (a read or write
// fails); 3 when no new command arrives for --idle-timeout-s (lockstep);
// 2 on bad arguments. Only loopback hosts are accepted. Prints "ready" on
// stdout once the initial feedback block is on the server.
//
// --at-rest: the leg starts at the gait's phase-0 posture with zero velocity
// (a patient at rest before a session) instead of on the gait.
// --freeze-feedback-after N: after N plant periods the feedback bytes stop
// changing (SimulatedPlc::freeze_feedback: a frozen PLC; the plant still moves).
// --bilateral: both legs (BilateralSimulatedPlc): leg 0 left on the gait at
// phase 0, leg 1 right at phase 0.5, the default patient on both.
// --slack-right-after N (with --bilateral): after N plant periods every rope
// of the right leg goes slack (a fault of one leg: SimulatedPlc::set_rope_slack).
// --watchdog: the PLC's command watchdog runs (one leg): in lockstep, wall
// time passes for it while no new command comes; when it latches, one line
// "watchdog: safe state after X ms without a new command, plant period N" goes
// to stderr and the feedback shows fault bit 17 (the next session must reset).
// --unreferenced: the drives never report referenced (status bit 7 clear).
// --period-us US: plant time per command period, the controller's dt (default
// 1000; the session tests over TCP run at 2000, see test_session_over_tcp.cpp).
#include <rlc/control/presets.hpp>
#include <rlc/model/leg_model.hpp>
#include <rlc/trajectory/trajectory.hpp>
#include <rlc/transport/s7/big_endian.hpp>
#include <rlc/transport/s7/data_block_codec.hpp>
#include <rlc/transport/s7/s7_client.hpp>
#include <rlc/virtual_plc/simulated_plc.hpp>

#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>

namespace {

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_signal(int) {
  g_stop = 1;
}

struct Options {
  std::string host{"127.0.0.1"};
  int port{0};
  int command_db{100};
  int feedback_db{101};
  long long max_periods{3'600'000};  // one hour of plant time at 1 kHz
  long long period_us{1000};         // plant time per command period (the loop's dt)
  bool realtime{false};
  double idle_timeout_s{10.0};
  long long freeze_after{-1};
  long long slack_right_after{-1};
  bool at_rest{false};
  bool bilateral{false};
  bool watchdog{false};
  bool unreferenced{false};
};

[[noreturn]] void usage_error(const std::string& why) {
  std::fprintf(stderr, "rlc_virtual_robot: %s\n", why.c_str());
  std::exit(2);
}

long long parse_int(std::string_view flag, const char* v, long long lo, long long hi) {
  char* end = nullptr;
  const long long x = std::strtoll(v, &end, 10);
  if (end == v || *end != '\0' || x < lo || x > hi)
    usage_error(std::string(flag) + " '" + v + "' is not an integer in [" + std::to_string(lo) +
                ", " + std::to_string(hi) + "]");
  return x;
}

bool is_loopback(const std::string& h) {
  return h == "localhost" || h == "::1" || h.rfind("127.", 0) == 0;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    const auto value = [&]() -> const char* {
      if (i + 1 >= argc) usage_error(std::string(a) + " needs a value");
      return argv[++i];
    };
    if (a == "--port") {
      o.port = static_cast<int>(parse_int(a, value(), 1, 65535));
    } else if (a == "--host") {
      o.host = value();
      if (!is_loopback(o.host)) usage_error("--host '" + o.host + "' is not a loopback address");
    } else if (a == "--command-db") {
      o.command_db = static_cast<int>(parse_int(a, value(), 1, 65535));
    } else if (a == "--feedback-db") {
      o.feedback_db = static_cast<int>(parse_int(a, value(), 1, 65535));
    } else if (a == "--period-us") {
      o.period_us = parse_int(a, value(), 500, 20'000);
    } else if (a == "--max-periods") {
      o.max_periods = parse_int(a, value(), 1, 1'000'000'000);
    } else if (a == "--idle-timeout-s") {
      o.idle_timeout_s = static_cast<double>(parse_int(a, value(), 1, 3600));
    } else if (a == "--freeze-feedback-after") {
      o.freeze_after = parse_int(a, value(), 0, 1'000'000'000);
    } else if (a == "--realtime") {
      o.realtime = true;
    } else if (a == "--at-rest") {
      o.at_rest = true;
    } else if (a == "--slack-right-after") {
      o.slack_right_after = parse_int(a, value(), 0, 1'000'000'000);
    } else if (a == "--bilateral") {
      o.bilateral = true;
    } else if (a == "--watchdog") {
      o.watchdog = true;
    } else if (a == "--unreferenced") {
      o.unreferenced = true;
    } else {
      usage_error("unknown option '" + std::string(a) + "'");
    }
  }
  if (o.port == 0) usage_error("--port is required");
  if (o.bilateral && (o.watchdog || o.unreferenced))
    usage_error("--watchdog and --unreferenced are for one leg");
  if (!o.bilateral && o.slack_right_after >= 0)
    usage_error("--slack-right-after needs --bilateral");
  return o;
}

/// The default scenario's plant, started on the gait at phase 0 with its
/// velocity (as the in-process loop tests start it), or at rest (`at_rest`:
/// as a session's stub PLC starts it, rlc/scenario/session.hpp).
rlc::SimulatedPlcConfig<double> default_plant(const Options& o, double phase = 0.0) {
  const bool at_rest = o.at_rest;
  const auto gait = rlc::presets::paper_gait<double>();
  rlc::SimulatedPlcConfig<double> c;
  c.period_s = double(o.period_us) * 1e-6;
  c.omega_rad_s = gait.omega_rad_s();
  c.start_phase = phase;
  const auto start = gait.at_phase(phase, 1.0);
  c.initial_position_rad = start.position;
  c.initial_velocity_rad_s = at_rest ? Eigen::Vector2d::Zero() : Eigen::Vector2d(start.velocity);
  return c;
}

[[noreturn]] void gone(const Options& o, const char* what, int db, rlc::TransportStatus s) {
  std::fprintf(stderr, "rlc_virtual_robot: S7 server %s:%d went away (%s DB%d: %s)\n",
               o.host.c_str(), o.port, what, db, std::string(rlc::to_string(s)).c_str());
  std::exit(1);
}

// What the loop below needs of the one- and the two-leg stub PLC.
/// Every leg's plant state is finite.
template <class Plc>
bool finite(const Plc& p) {
  for (int k = 0; k < Plc::kLegs; ++k)
    if (!p.leg(k).state().allFinite()) return false;
  return true;
}

/// Serves `plc` through the server until the end of the run (the exit code).
template <class Plc>
int serve(const Options& o, rlc::S7Client& client, Plc& plc);

/// Lockstep without a new command: the PLC's watchdog sees the wall time
/// pass; reports the moment it latches (once) and publishes the feedback.
/// True while the run goes on idling (the idle timeout does not apply after a
/// latched watchdog: the PLC waits in its safe state for the next session).
bool watch_idle(const Options& o, rlc::S7Client& client, rlc::SimulatedPlc<double>& plc,
                long long periods, rlc::TransportClock::time_point last_command,
                rlc::TransportClock::time_point& idle_clock) {
  if (!o.watchdog) return false;
  using namespace std::chrono_literals;
  const auto now = rlc::TransportClock::now();
  const bool was = plc.watchdog_expired();
  plc.idle_for(std::chrono::duration<double>(now - idle_clock).count());
  idle_clock = now;
  if (plc.watchdog_expired() && !was) {
    std::fprintf(stderr,
                 "watchdog: safe state after %.1f ms without a new command, plant period %lld\n",
                 std::chrono::duration<double, std::milli>(now - last_command).count(), periods);
    (void)client.write_db(static_cast<std::uint16_t>(o.feedback_db), 0, plc.feedback_bytes(),
                          now + 1s);
  }
  std::this_thread::sleep_for(200us);
  return plc.watchdog_expired();
}
bool watch_idle(const Options&, rlc::S7Client&, rlc::BilateralSimulatedPlc<double>&, long long,
                rlc::TransportClock::time_point, rlc::TransportClock::time_point&) {
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  std::signal(SIGPIPE, SIG_IGN);

  using namespace std::chrono_literals;
  using Clock = rlc::TransportClock;
  rlc::S7ClientConfig cc;
  cc.host = o.host;
  cc.port = static_cast<std::uint16_t>(o.port);
  cc.auto_reconnect = false;  // a lost server ends the run
  rlc::S7Client client(cc);
  if (const auto s = client.connect(Clock::now() + 3s); s != rlc::TransportStatus::kOk) {
    std::fprintf(stderr, "rlc_virtual_robot: cannot connect to S7 server %s:%d (%s)\n",
                 o.host.c_str(), o.port, std::string(rlc::to_string(s)).c_str());
    return 1;
  }
  if (o.bilateral) {
    rlc::BilateralSimulatedPlc<double> plc({default_plant(o), default_plant(o, 0.5)}, {});
    return serve(o, client, plc);
  }
  rlc::SimulatedPlc<double> plc(default_plant(o));
  plc.enable_watchdog(o.watchdog);
  plc.set_referenced(!o.unreferenced);
  return serve(o, client, plc);
}

namespace {

template <class Plc>
int serve(const Options& o, rlc::S7Client& client, Plc& plc) {
  using namespace std::chrono_literals;
  using Clock = rlc::TransportClock;
  const auto cmd_db = static_cast<std::uint16_t>(o.command_db);
  const auto fb_db = static_cast<std::uint16_t>(o.feedback_db);
  if (const auto s = client.write_db(fb_db, 0, plc.feedback_bytes(), Clock::now() + 1s);
      s != rlc::TransportStatus::kOk)
    gone(o, "write", o.feedback_db, s);
  std::printf("ready\n");
  std::fflush(stdout);

  rlc::CommandBuffer cmd_bytes{};
  rlc::BasicFeedbackBlock<double> feedback;
  std::int32_t last_sequence = 0;      // the zero-filled DB's sequence
  std::int32_t previous_sequence = 0;  // the command the plant stepped on last
  long long periods = 0;
  auto last_command = Clock::now();
  auto idle_clock = last_command;  // wall time already given to the PLC's watchdog
  auto next_period = Clock::now();
  const auto idle_timeout = std::chrono::duration<double>(o.idle_timeout_s);

  while (periods < o.max_periods) {
    if (g_stop) return 0;
    if (o.realtime) {
      next_period += std::chrono::microseconds(o.period_us);
      std::this_thread::sleep_until(next_period);
    }
    if (const auto s = client.read_db(cmd_db, 0, cmd_bytes, Clock::now() + 1s);
        s != rlc::TransportStatus::kOk)
      gone(o, "read", o.command_db, s);
    const std::int32_t sequence = rlc::be::get_i32(&cmd_bytes[rlc::command_layout::kSequence]);
    rlc::BasicCommandBlock<double> command;
    const bool decodes = rlc::decode(cmd_bytes, command) == rlc::CodecStatus::kOk;
    if (!o.realtime) {
      // Lockstep: one plant period per new command sequence; an undecodable
      // block is not taken over (its sequence is then never echoed).
      if (sequence == last_sequence || !decodes) {
        if (watch_idle(o, client, plc, periods, last_command, idle_clock)) continue;
        if (Clock::now() - last_command > idle_timeout) {
          std::fprintf(stderr, "rlc_virtual_robot: no new command in DB%d for %g s\n", o.command_db,
                       o.idle_timeout_s);
          return 3;
        }
        continue;
      }
      last_command = idle_clock = Clock::now();
    }
    last_sequence = sequence;
    // SimulatedPlc never fails these with its fault injection off; the
    // statuses are checked all the same.
    if (decodes && plc.write_command(command, Clock::now()) != rlc::TransportStatus::kOk) {
      std::fprintf(stderr, "rlc_virtual_robot: plant refused command %d\n", sequence);
      return 1;
    }
    if (o.freeze_after >= 0 && periods >= o.freeze_after) plc.freeze_feedback(true);
    if constexpr (Plc::kLegs > 1)
      if (o.slack_right_after >= 0 && periods == o.slack_right_after)
        for (int rope = 0; rope < rlc::kRopesPerLeg; ++rope)
          plc.set_rope_slack(rope, true, rlc::kRightLeg);
    // Lockstep: one plant period per command period that passed. A command
    // overwritten before this process read it (a late period of a loaded
    // machine) still took its period of time: the plant integrates it with
    // the newest command, as a PLC keeps the latest setpoint, so plant time
    // and the loop's gait clock never drift apart.
    const std::uint32_t passed =
        static_cast<std::uint32_t>(sequence) - static_cast<std::uint32_t>(previous_sequence);
    const long long catch_up = o.realtime || passed == 0 || passed > 1000 ? 0 : passed - 1;
    previous_sequence = sequence;
    for (long long k = 0; k < catch_up && periods < o.max_periods; ++k, ++periods)
      if (plc.read_feedback(feedback, Clock::now()) != rlc::TransportStatus::kOk) break;
    // A diverged plant keeps its last good feedback bytes (read_feedback
    // still kOk), so divergence is checked on the state itself.
    const auto fs = plc.read_feedback(feedback, Clock::now());
    if (fs != rlc::TransportStatus::kOk || !finite(plc)) {
      std::fprintf(stderr, "rlc_virtual_robot: plant failed at period %lld (%s, state %s)\n",
                   periods, std::string(rlc::to_string(fs)).c_str(),
                   finite(plc) ? "finite" : "diverged");
      return 1;
    }
    if (const auto s = client.write_db(fb_db, 0, plc.feedback_bytes(), Clock::now() + 1s);
        s != rlc::TransportStatus::kOk)
      gone(o, "write", o.feedback_db, s);
    ++periods;
  }
  return 0;
}

}  // namespace
