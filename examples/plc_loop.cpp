// The robot's loop, as it runs on a patient: one supervised TherapySession
// (include/rlc/session/) built from a scenario — soft start from the measured
// posture, `--cycles` gait cycles of training, soft stop, done — against the
// in-process stub PLC (default: the scenario's leg behind the same S7 bytes,
// simulated time, as fast as possible) or a real S7 PLC (--plc HOST: paced at
// dt by FixedRateRunner on a real-time thread, this thread is the operator).
// There is no other way to the PLC: the session cannot be built without the
// supervisor configured from the scenario's [safety] table.
//
// Prints the RMS of θ − θ_d per gait cycle with the state, and the session's
// statistics. --out DIR writes DIR/session_log.csv (every period) and
// DIR/session_cycles.csv (examples/plots/session.gp draws them). --profile FILE
// loads the patient's learned profile (refused if it does not match) and
// saves it at the end. Ctrl-C asks for a soft stop.
//
// The PLC handshake: commands carry mode idle until the PLC has echoed one and
// reports referenced, drives enabled and no latched fault; then torque, and
// the soft start begins when the PLC executes it. A latched PLC fault (e.g.
// its watchdog after a crashed PC) is refused naming its bits; it is reset
// only by --reset-plc-fault (after checking the robot), never by itself. Every
// run ends with a command in mode idle, so the PLC's watchdog never trips
// after a clean end. The profile is saved after every completed training
// cycle, the log is on disk at most a second behind.
//
// Exit code 0: the session ended in done (or, stopped before the PLC answered,
// at rest in idle). 1: a fault latched (one line on stderr naming the cause),
// the connect failed, or an output could not be written. 2: bad flags or a
// refused scenario or profile.
#include <rlc/rlc.hpp>
#include <rlc/scenario/session.hpp>
#include <rlc/scenario/toml.hpp>
#include <rlc/session/session.hpp>
#include <rlc/transport/s7/s7_transport.hpp>

#include "common/cli.hpp"
#include "common/main.hpp"
#include "common/output.hpp"
#include "common/report.hpp"
#include "common/scenario_flags.hpp"

#include <csignal>
#include <optional>
#include <sstream>
#include <thread>

using namespace rlc;
using K = OperatorCommandKind;
using rlc::examples::json;

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void on_signal(int) {
  g_interrupted.store(true);
}

struct CycleRow {
  int leg;  // 0 (left) or 1 (right); a one-leg session has leg 0 only
  std::int64_t cycle;
  SessionState state;
  std::array<double, kJointsPerLeg> rms_rad;
};

struct Options {
  int cycles{0};
  std::string out_dir, profile, patient;
  bool fresh{false}, realtime_priority{false}, lock_memory{false}, json{false}, await_echo{false},
      reset_plc_fault{false};
  // Given: override the scenario's [session] values.
  double ramp_s{0}, guidance{0}, speed{0}, max_late_s{0}, io_periods{0};
  int max_deadline_misses{0};  // the old flag, refused naming --max-late-s
};

// The operator's side, the same for the stub and the PLC: start at once (after
// one fault reset of the PLC when --reset-plc-fault), soft stop after `cycles`
// training cycles of every leg (or on Ctrl-C), record each leg's cycles, save
// the profiles.
class Operator {
 public:
  Operator(int cycles, bool reset_plc_fault, std::optional<double> speed)
      : cycles_(cycles), reset_allowed_(reset_plc_fault), speed_(speed) {}
  template <typename Session>
  void poll(Session& s) {
    const SessionStatus st = s.status();
    if (!started_ && st.state == SessionState::kFault && reset_allowed_ && !reset_sent_ &&
        st.fault_reason == FaultReason::kPlcFault) {
      std::fprintf(stderr, "plc_loop: resetting the latched PLC fault (--reset-plc-fault): %s\n",
                   st.fault().message().c_str());
      handled_before_reset_ = st.commands_handled;
      reset_sent_ = s.post({K::kResetFault, 0, 4}) == CommandStatus::kOk;
    }
    const bool reset_applied = reset_sent_ && st.commands_handled > handled_before_reset_;
    // Start once the first period has read the PLC (a latched PLC fault shows first).
    if (!started_ && st.state == SessionState::kIdle && st.period > 0 &&
        (!reset_sent_ || st.commands_handled > 0) && !g_interrupted.load()) {
      started_ = s.post({K::kStart, 0, 1}) == CommandStatus::kOk;
      if (started_ && speed_) (void)s.post({K::kSetSpeed, *speed_, 3});
    }
    (void)s.save_profile_if_ready();  // after every completed training cycle
    int trained = cycles_;
    for (int i = 0; i < st.legs; ++i) {
      const SessionLegStatus& l = st.leg[std::size_t(i)];
      auto& seen = seen_[std::size_t(i)];
      if (l.cycles_completed > seen) {
        seen = l.cycles_completed;
        rows_.push_back({i, l.cycles_completed, l.last_cycle_state, l.last_cycle_rms_rad});
        if (l.last_cycle_state == SessionState::kTraining) ++trained_[std::size_t(i)];
      }
      trained = std::min(trained, trained_[std::size_t(i)]);
    }
    const bool want_stop = trained >= cycles_ || g_interrupted.load();
    if (want_stop && !stop_sent_ &&
        (st.state == SessionState::kTraining || st.state == SessionState::kSoftStart))
      stop_sent_ = s.post({K::kSoftStop, 0, 2}) == CommandStatus::kOk;
    // Over: done (idle written); a fault that is not to be reset (idle and the
    // fault bits written); or stopped before anything moved, at rest in idle.
    const bool at_rest = st.state == SessionState::kIdle && st.idle_written &&
                         (stop_sent_ || (g_interrupted.load() && !started_));
    // A fault is final unless it is the PLC's latched fault and the one reset
    // allowed has not been applied yet.
    const bool fault_final =
        st.state == SessionState::kFault &&
        (!reset_allowed_ || started_ || reset_applied || st.fault_reason != FaultReason::kPlcFault);
    over_ = (st.state == SessionState::kDone || fault_final || at_rest) && st.idle_written;
  }
  bool over() const { return over_; }
  const std::vector<CycleRow>& rows() const { return rows_; }

 private:
  int cycles_;
  bool reset_allowed_;
  std::optional<double> speed_;
  bool started_{false}, reset_sent_{false}, over_{false};
  std::uint64_t handled_before_reset_{0};
  std::array<std::int64_t, kMaxLegs> seen_{};
  std::array<int, kMaxLegs> trained_{};
  bool stop_sent_{false};
  std::vector<CycleRow> rows_;
};

json to_json(const SessionStatus& st, const Operator& op, const Scenario& sc, bool real,
             const std::string& realtime) {
  json cycles = json::array();
  for (const auto& r : op.rows()) {
    json row = {{"cycle", r.cycle},
                {"state", to_string(r.state)},
                {"pos_rms_rad", {r.rms_rad[0], r.rms_rad[1]}}};
    if (st.legs > 1) row["leg"] = to_string(LegSide(r.leg));
    cycles.push_back(row);
  }
  json fault = nullptr;
  if (st.fault_reason != FaultReason::kNone)
    fault = {{"reason", to_string(st.fault_reason)},
             {"message", st.fault().message()},
             {"time_s", st.fault_time_s},
             {"leg", st.legs > 1 ? json(to_string(LegSide(st.fault_leg))) : json(nullptr)}};
  return {{"transport", real ? "s7" : "simulated"},
          {"timing", real ? "real_time" : "simulated_time"},
          {"dt_s", sc.simulation.dt_s},
          {"controller", sc.controller.type},
          {"legs", st.legs},
          {"state", to_string(st.state)},
          {"cycles", cycles},
          {"tension_n", {{"min", st.min_tension_n}, {"max", st.max_tension_n}}},
          {"limits_n",
           {{"min", sc.tension_limits().min_n.minCoeff()},
            {"max", sc.tension_limits().max_n.maxCoeff()}}},
          {"statistics",
           {{"periods", st.period},
            {"safe_output_periods", st.safe_output_periods},
            {"late_periods", st.late_periods},
            {"skipped_deadlines", st.skipped_deadlines},
            {"log_dropped", st.log_dropped}}},
          {"fault", fault},
          {"realtime", real ? json(realtime) : json(nullptr)}};
}

void print_text(const SessionStatus& st, const Operator& op, const Scenario& sc, const Options& o,
                bool real, const std::string& timing) {
  std::printf("plc_loop: %s, %s, session %s after %llu periods of %g ms\n\n",
              real ? "real S7 PLC, real time" : "stub PLC, simulated time",
              std::string(controller_label(sc.controller.type)).c_str(),
              std::string(to_string(st.state)).c_str(), static_cast<unsigned long long>(st.period),
              sc.simulation.dt_s * 1e3);
  const bool two = st.legs > 1;
  std::printf("%5s  %s%-10s | %9s %9s   RMS of theta - theta_d [deg]\n", "cycle",
              two ? "leg    " : "", "state", "hip", "knee");
  for (const auto& r : op.rows())
    std::printf("%5lld  %s%-10s | %9.5f %9.5f\n", static_cast<long long>(r.cycle),
                two ? (std::string(to_string(LegSide(r.leg))) +
                       std::string(7 - to_string(LegSide(r.leg)).size(), ' '))
                          .c_str()
                    : "",
                std::string(to_string(r.state)).c_str(), rad_to_deg(r.rms_rad[0]),
                rad_to_deg(r.rms_rad[1]));
  std::printf(
      "\nsafe-output periods %llu, late periods %llu (skipped deadlines %llu), log drops %llu\n",
      static_cast<unsigned long long>(st.safe_output_periods),
      static_cast<unsigned long long>(st.late_periods),
      static_cast<unsigned long long>(st.skipped_deadlines),
      static_cast<unsigned long long>(st.log_dropped));
  std::printf("tensions [N]: %.2f .. %.2f (limits %.0f .. %.0f)\n", st.min_tension_n,
              st.max_tension_n, sc.tension_limits().min_n.minCoeff(),
              sc.tension_limits().max_n.maxCoeff());
  if (!timing.empty()) std::printf("%s\n", timing.c_str());
  if (st.leg[0].profile_loaded)
    std::printf("profile: loaded %s%s\n", o.profile.c_str(),
                two ? " (one file per leg: .left, .right before the extension)" : "");
}

template <typename Session>
int report(Session& s, const Operator& op, const Scenario& sc, const Options& o, bool real,
           const std::string& timing, const std::string& realtime = {}) {
  const SessionStatus st = s.status();
  if (o.json) {
    std::printf("%s\n", to_json(st, op, sc, real, realtime).dump(2).c_str());
  } else {
    if (real) std::printf("%s\n", realtime.c_str());  // what SCHED_FIFO / mlockall got
    print_text(st, op, sc, o, real, timing);
  }
  s.close();  // saves the profile (atomically), completes and renames the log
  if (!o.out_dir.empty()) {
    std::ostringstream csv;
    const bool two = st.legs > 1;  // a leg column only when there are two
    csv << (two ? "cycle,leg,state,hip_rms_rad,knee_rms_rad\n"
                : "cycle,state,hip_rms_rad,knee_rms_rad\n");
    csv.precision(10);
    for (const auto& r : op.rows()) {
      csv << r.cycle << ',';
      if (two) csv << to_string(LegSide(r.leg)) << ',';
      csv << to_string(r.state) << ',' << r.rms_rad[0] << ',' << r.rms_rad[1] << '\n';
    }
    examples::write_file(std::filesystem::path(o.out_dir) / "session_cycles.csv", csv.str());
    if (!o.json) std::printf("wrote %s/session_log.csv, session_cycles.csv\n", o.out_dir.c_str());
  }
  if (!o.json && !o.profile.empty() && st.profiles_ready > 0)
    std::printf("saved profile %s\n", o.profile.c_str());
  if (st.state == SessionState::kFault) {
    const std::string leg = st.legs > 1 && st.fault_leg >= 0
                                ? ", " + std::string(to_string(LegSide(st.fault_leg))) + " leg"
                                : "";
    std::fprintf(stderr, "plc_loop: fault at t = %.4f s (period %lld%s): %s\n", st.fault_time_s,
                 static_cast<long long>(st.fault_period), leg.c_str(),
                 st.fault().message().c_str());
    return 1;
  }
  if (st.state == SessionState::kIdle && st.idle_written) {
    std::fprintf(stderr, "plc_loop: stopped before the session moved (idle, PLC in mode idle)\n");
    return 0;
  }
  if (st.state != SessionState::kDone) {
    std::fprintf(stderr, "plc_loop: the session stopped in state %s before done\n",
                 std::string(to_string(st.state)).c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int run_session(int argc, char** argv);

// A refused profile or an unwritable log is a refused input: exit 2.
int run_main(int argc, char** argv) {
  try {
    return run_session(argc, argv);
  } catch (const ProfileError& e) {
    std::fprintf(stderr, "plc_loop: %s\n", e.what());
    return 2;
  } catch (const SessionLogError& e) {
    std::fprintf(stderr, "plc_loop: %s\n", e.what());
    return 2;
  }
}

int run_session(int argc, char** argv) {
  examples::Cli cli("plc_loop",
                    "the supervised therapy session (soft start, training, soft stop) through "
                    "the S7 data blocks");
  auto& app = cli.app();
  examples::ScenarioOptions scenario_options(app, /*with_preset=*/false,
                                             examples::ScenarioLegs::kEither);
  Options o;
  std::string host;
  int port = 0, rack = 0, slot = 0, db_command = 0, db_feedback = 0;
  const auto* cycles_opt =
      app.add_option("--cycles", o.cycles,
                     "gait cycles of training before the soft stop (default: the scenario's, "
                     "built-in 20)")
          ->check(examples::in_range(1, 100000));
  app.add_flag("--json", o.json, "print one JSON object instead of the text report");
  app.add_option("--out", o.out_dir,
                 "DIR: write session_log.csv (every period) and session_cycles.csv");
  app.add_option("--profile", o.profile,
                 "FILE: the patient's learned profile, loaded when it exists (refused whole if it "
                 "does not match the scenario) and saved at the end (RLC only)");
  app.add_flag("--reset-plc-fault", o.reset_plc_fault,
               "reset a fault the PLC has latched (e.g. its watchdog after a crashed run) once, "
               "before starting: only after checking the patient and the robot");
  app.add_flag("--fresh-start", o.fresh,
               "ignore an existing --profile (it is replaced at the end)");
  app.add_option("--patient", o.patient, "patient id written into (and required of) the profile");
  const auto* ramp_opt =
      app.add_option("--ramp-s", o.ramp_s,
                     "soft start / soft stop duration in s (default: the scenario's "
                     "session.ramp_s, built-in 4)")
          ->check(examples::in_range(0.1, 60.0));
  const auto* guidance_opt = app.add_option("--guidance", o.guidance,
                                            "guidance on the gait, 0..1 (default: the scenario's "
                                            "session.guidance, built-in 1)")
                                 ->check(examples::in_range(0.0, 1.0));
  const auto* speed_opt =
      app.add_option("--speed", o.speed, "target gait speed factor, reached through the rate limit")
          ->check(examples::in_range(0.0, 2.0));
  app.add_flag("--realtime-priority", o.realtime_priority,
               "with --plc: request SCHED_FIFO for the loop thread (says so when refused)");
  app.add_flag("--lock-memory", o.lock_memory, "with --plc: request mlockall");
  const auto* late_opt =
      app.add_option("--max-late-s", o.max_late_s,
                     "with --plc: late periods in a row tolerated for up to this long before the "
                     "deadline fault (s, default: the scenario's session.max_late_s, built-in "
                     "0.003 = 3 periods at 1 kHz; a period is late when it starts more than dt/2 "
                     "after its deadline)")
          ->check(examples::in_range(0.0, 60.0));
  const auto* old_deadline_opt =  // the old count: refused below, naming its replacement
      app.add_option("--max-deadline-misses", o.max_deadline_misses)->group("");
  app.add_flag("--await-echo", o.await_echo,
               "with --plc: read the feedback again (until its deadline) until it echoes the "
               "last command, for a PLC that answers within the period but not always before "
               "the next read");
  const auto* io_opt =
      app.add_option("--io-periods", o.io_periods,
                     "with --plc: the command write must finish within this many control periods "
                     "of the period's deadline, the feedback read within half of it (default: the "
                     "scenario's session.io_periods, built-in 0.9; above 1 only for a test PLC "
                     "slower than the loop)")
          ->check(examples::in_range(0.01, 100.0));
  const auto* plc_opt =
      app.add_option("--plc", host, "HOST: run against a real S7 PLC in real time (default: stub)");
  const auto* port_opt = app.add_option("--port", port, "ISO-on-TCP port (default 102)")
                             ->check(examples::in_range(1, 65535));
  const auto* rack_opt =
      app.add_option("--rack", rack, "PLC rack (default 0)")->check(examples::in_range(0, 7));
  const auto* slot_opt = app.add_option("--slot", slot, "PLC slot (default 1: S7-1200/1500)")
                             ->check(examples::in_range(0, 31));
  const auto* dbc_opt =
      app.add_option("--db-command", db_command, "command DB number (default 100)")
          ->check(examples::in_range(1, 65535));
  const auto* dbf_opt =
      app.add_option("--db-feedback", db_feedback, "feedback DB number (default 101)")
          ->check(examples::in_range(1, 65535));
  app.footer(
      "The session: idle -> soft_start (waits for the PLC's echo, then blends from the measured "
      "posture onto the gait over --ramp-s) -> training -> soft_stop -> done. Every period is "
      "supervised by the scenario's [safety] limits (range of motion, velocity, tracking error, "
      "torque, rope tensions [ropes], stale or failing feedback, command heartbeat, PLC e-stop "
      "and fault bits, missed deadlines); a fault writes every rope at T_min in the same period, "
      "freezes learning and ends the run with exit code 1. Check the patient and the robot "
      "before running again.");
  if (const auto code = cli.parse(argc, argv)) return *code;
  if (old_deadline_opt->count() > 0)
    throw examples::UsageError{
        "--max-deadline-misses moved to --max-late-s (seconds, not periods: 3 periods at 1 kHz "
        "= 0.003)"};

  Scenario sc = scenario_options.load().scenario;
  // The session's rule, named by the flag when given (the scenario names its key).
  if (late_opt->count() > 0)
    require_zero_or_a_period("--max-late-s", o.max_late_s, "simulation.dt_s", sc.simulation.dt_s);
  examples::override_from(ramp_opt, o.ramp_s, sc.session.ramp_s);
  examples::override_from(guidance_opt, o.guidance, sc.session.guidance);
  examples::override_from(late_opt, o.max_late_s, sc.session.max_late_s);
  examples::override_from(io_opt, o.io_periods, sc.session.io_periods);
  examples::override_from(cycles_opt, o.cycles, sc.simulation.cycles);
  auto& s7c = sc.transport.s7;
  if (plc_opt->count() > 0) {
    sc.transport.kind = TransportKind::kPlc;
    s7c.client.host = host;
  }
  examples::override_from(port_opt, port, s7c.client.port);
  examples::override_from(rack_opt, rack, s7c.client.rack);
  examples::override_from(slot_opt, slot, s7c.client.slot);
  examples::override_from(dbc_opt, db_command, s7c.command_db);
  examples::override_from(dbf_opt, db_feedback, s7c.feedback_db);
  if (scenario_options.validate_only()) return examples::print_resolved(sc);
  sc.validate();
  o.cycles = sc.simulation.cycles;
  const bool real = sc.transport.kind == TransportKind::kPlc;

  SessionConfig cfg = sc.session_config();
  cfg.profile_path = o.profile;
  cfg.fresh_start = o.fresh;
  cfg.patient_id = o.patient;
  if (!o.out_dir.empty())
    cfg.log_path = (examples::prepare_output_dir(o.out_dir) / "session_log.csv").string();
  cfg.stop_on_fault = !o.reset_plc_fault;  // the operator ends the run (Operator::over)
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  Operator op(o.cycles, o.reset_plc_fault,
              speed_opt->count() > 0 ? std::optional<double>(o.speed) : std::nullopt);

  // One leg or both: the same session, operator and report.
  const auto with_any_session = [&](auto& transport, auto&& f) {
    return sc.is_bilateral() ? with_bilateral_session(sc, transport, cfg, f)
                             : with_session(sc, transport, cfg, f);
  };
  if (!real) {  // the stub: this thread steps the session and plays the operator
    const auto stub = [&](auto& plc) {
      return with_any_session(plc, [&](auto& s) {
        op.poll(s);
        while (!op.over()) {
          // Simulated time runs faster than the log's writer (two legs twice
          // as fast): wait for it rather than drop rows.
          while (s.log() && s.log()->queued() > s.log()->capacity() / 2)
            std::this_thread::sleep_for(std::chrono::microseconds(200));
          (void)s.step();
          op.poll(s);
        }
        return report(s, op, sc, o, false, "");
      });
    };
    if (sc.is_bilateral()) {
      auto plc = bilateral_simulated_plc(sc);
      return stub(plc);
    }
    SimulatedPlc<double, ScenarioDisturbance> plc(simulated_plc_config(sc), sc.disturbance_model());
    return stub(plc);
  }
  S7TransportConfig s7 = sc.s7_transport_config();
  s7.await_echo = o.await_echo;
  S7Transport plc(s7);
  if (const auto st = plc.connect(TransportClock::now() + std::chrono::seconds(3));
      st != TransportStatus::kOk) {
    std::fprintf(stderr, "plc_loop: connect to %s:%u failed: %s\n", s7c.client.host.c_str(),
                 unsigned(s7c.client.port), std::string(to_string(st)).c_str());
    return 1;
  }
  return with_any_session(plc, [&](auto& s) {
    op.poll(s);
    RunnerConfig runner;
    runner.period = std::chrono::nanoseconds(std::llround(sc.simulation.dt_s * 1e9));
    runner.realtime_priority = o.realtime_priority;
    runner.lock_memory = o.lock_memory;
    typename std::remove_reference_t<decltype(s)>::RunResult result;
    std::atomic<bool> rt_ended{false}, stop_rt{false};
    std::thread rt([&] {
      result = s.run(runner, 0, &stop_rt);  // ends when the operator says the run is over
      rt_ended = true;
    });
    while (!rt_ended.load()) {
      op.poll(s);
      if (op.over()) stop_rt = true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    rt.join();
    op.poll(s);
    return report(s, op, sc, o, true, result.timing.summary(), result.realtime.message);
  });
}

int main(int argc, char** argv) {
  return examples::guarded_main("plc_loop", [&] { return run_main(argc, argv); });
}
