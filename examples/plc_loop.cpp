// The control loop of the robot: RLC (eq. 19) + bounded tension solver at
// 1 kHz, talking to the PLC through the S7 data blocks (docs/s7-data-blocks.md).
// Default: against SimulatedPlc (the default patient's leg behind the same
// bytes) in simulated time, as fast as possible — timings are step() compute
// times. With --plc HOST: a real S7 PLC in real time (sleep_until pacing).
// Prints per-cycle tracking (RMS of measured θ − θ_e) and loop statistics.
// Exit code 0; 1 when some period needed the safe output (one line on stderr
// with the time, cycle and status of the first) or the connect failed; 2 for
// bad flags or a refused scenario. Patient, gait, controller (controller.type: rlc,
// pd or computed_torque — scenario/controllers.hpp), disturbance, ropes, tension bounds, transport
// and dt come from one scenario (--scenario FILE, or the built-in default); the flags override it
// (a scenario with transport.kind = "plc" runs the real PLC without --plc).
#include <rlc/cable/cable.hpp>
#include <rlc/loop/loop.hpp>
#include <rlc/rlc.hpp>
#include <rlc/scenario/toml.hpp>
#include <rlc/transport/s7/simulated_plc.hpp>

#include "common/cli.hpp"
#include "common/main.hpp"
#include "common/report.hpp"
#include "common/scenario_flags.hpp"

#include <thread>

using namespace rlc;
using rlc::examples::json;
using Micros = std::chrono::duration<double, std::micro>;

namespace {

json to_json(const SampleSummary& s) {
  return {
      {"count", s.count}, {"min", s.min}, {"median", s.median}, {"max", s.max}, {"mean", s.mean}};
}

struct RunResult {
  std::vector<Eigen::Vector2d> cycle_rms;
  double tension_min = 1e300, tension_max = -1e300;
  std::uint64_t periods = 0, not_ok = 0, safe = 0, misses = 0;
  double first_safe_time_s = 0;  ///< of the first period that needed the safe output
  std::int64_t first_safe_cycle = 0;
  LoopStatus first_safe_status = LoopStatus::kOk;
  SampleStatistics step_us, compute_us, round_trip_us, period_us, jitter_us;
  explicit RunResult(std::size_t n)
      : step_us(n), compute_us(n), round_trip_us(n), period_us(n), jitter_us(n) {}
};

// Runs `cycles` gait cycles; realtime: one step per dt on absolute deadlines.
template <typename Loop, typename Gait>
void run(Loop& loop, const Gait& gait, int cycles, bool realtime, RunResult& out) {
  const double dt = loop.config().dt_s;
  const auto period =
      std::chrono::duration_cast<TransportClock::duration>(std::chrono::duration<double>(dt));
  Eigen::Vector2d sq = Eigen::Vector2d::Zero();
  int n = 0;
  std::int64_t cycle = 0;
  auto next = TransportClock::now();
  auto last_start = next;
  while (loop.clock().cycle() < cycles) {
    LoopReport<double> r;
    if (realtime) {
      std::this_thread::sleep_until(next);
      const auto start = TransportClock::now();
      if (out.periods > 0) {
        const double p = Micros(start - last_start).count();
        out.period_us.add(p);
        out.jitter_us.add(std::abs(p - dt * 1e6));
      }
      last_start = start;
      r = loop.step(next + period / 2, next + period * 9 / 10);
      next += period;
      if (TransportClock::now() > next) {
        ++out.misses;
        next = TransportClock::now();  // re-anchor after an overrun
      }
    } else {
      r = loop.step();
    }
    ++out.periods;
    out.not_ok += r.status != LoopStatus::kOk;
    if (r.safe_output && out.safe == 0) {
      out.first_safe_time_s = static_cast<double>(out.periods - 1) * dt;
      out.first_safe_cycle = r.cycle;
      out.first_safe_status = r.status;
    }
    out.safe += r.safe_output;
    out.tension_min = std::min(out.tension_min, r.tension_n.minCoeff());
    out.tension_max = std::max(out.tension_max, r.tension_n.maxCoeff());
    out.step_us.add(Micros(r.step_time).count());
    out.compute_us.add(Micros(r.compute_time()).count());
    out.round_trip_us.add(Micros(r.round_trip()).count());
    if (r.cycle != cycle) {
      out.cycle_rms.push_back((sq / n).cwiseSqrt());
      sq.setZero();
      n = 0;
      cycle = r.cycle;
    }
    sq += (r.position_rad - gait.at_phase(r.phase, 1.0).position).cwiseAbs2();
    ++n;
  }
  if (n > 0) out.cycle_rms.push_back((sq / n).cwiseSqrt());
}

}  // namespace

int run_main(int argc, char** argv) {
  examples::Cli cli("plc_loop", "RLC + tension solver through the S7 data blocks");
  auto& app = cli.app();
  examples::ScenarioOptions scenario_options(app, /*with_preset=*/false);
  std::string host;
  int cycles_flag = 0, rack = 0, slot = 0;
  int port = 0, db_command = 0, db_feedback = 0;
  bool as_json = false;
  const auto* cycles_opt =
      app.add_option("--cycles", cycles_flag,
                     "gait cycles (default: the scenario's, built-in 20); memory does not grow "
                     "with it (medians over the first 10^6 periods)")
          ->check(examples::in_range(1, 100000));
  app.add_flag("--json", as_json, "print one JSON object instead of the text report");
  const auto* plc_opt = app.add_option(
      "--plc", host, "HOST: run against a real S7 PLC in real time (default: SimulatedPlc)");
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
  if (const auto code = cli.parse(argc, argv)) return *code;

  Scenario sc = scenario_options.load().scenario;
  examples::override_from(cycles_opt, cycles_flag, sc.simulation.cycles);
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
  const int cycles = sc.simulation.cycles;
  const bool real = sc.transport.kind == TransportKind::kPlc;
  const S7TransportConfig s7 = sc.s7_transport_config();

  // The scenario (default docs/design.md §5: 1.75 m / 70 kg, paper gait, tuned RLC).
  const auto gait = sc.joint_trajectory();
  const auto leg = sc.leg_parameters();
  const auto geometry = sc.rope_geometry();
  const BoundedTensionSolver<double> solver(sc.tension_limits());  // default [10, 400] N
  const auto loop_config = sc.control_loop_config();  // dt, speed, [loop], tension bounds
  // The medians keep at most 10^6 samples each, so memory does not grow with --cycles.
  const double periods =
      cycles * gait.period_s() / sc.simulation.dt_s / sc.trajectory.speed_factor + 16;
  RunResult result(static_cast<std::size_t>(std::min(periods, 1e6)));
  // Runs `controller` (any registered one) through the ropes against the PLC or the stub.
  const auto run_with = [&](auto& controller) -> bool {
    if (real) {
      S7Transport plc(s7);
      if (const auto st = plc.connect(TransportClock::now() + std::chrono::seconds(3));
          st != TransportStatus::kOk) {
        std::fprintf(stderr, "plc_loop: connect to %s:%u failed: %s\n", s7.client.host.c_str(),
                     unsigned(s7.client.port), std::string(to_string(st)).c_str());
        return false;
      }
      ControlLoop loop(controller, solver, plc, geometry, loop_config);
      run(loop, gait, cycles, true, result);
    } else {
      SimulatedPlcConfig<double> cfg;
      cfg.leg = leg;
      cfg.geometry = geometry;
      cfg.period_s = sc.simulation.dt_s;
      cfg.omega_rad_s = gait.omega_rad_s();
      cfg.speed_factor = sc.trajectory.speed_factor;
      cfg.preload_n = sc.tension_limits().min_n.minCoeff();
      cfg.max_tension_n = sc.tension_limits().max_n.maxCoeff();
      cfg.initial_position_rad = gait.at_phase(0.0, sc.trajectory.speed_factor).position;
      cfg.initial_velocity_rad_s = gait.at_phase(0.0, sc.trajectory.speed_factor).velocity;
      cfg.noise = sc.disturbance.noise;
      SimulatedPlc<double, ScenarioDisturbance> plc(cfg, sc.disturbance_model());
      ControlLoop loop(controller, solver, plc, geometry, loop_config);
      run(loop, gait, cycles, false, result);
    }
    return true;
  };
  if (!with_controller(sc, gait, run_with)) return 1;

  const auto step = result.step_us.summary(), compute = result.compute_us.summary();
  const auto rtt = result.round_trip_us.summary(), per = result.period_us.summary();
  const auto jit = result.jitter_us.summary();
  if (as_json) {
    json cyc = json::array();
    for (const auto& c : result.cycle_rms) cyc.push_back({{"pos_rms_rad", {c[0], c[1]}}});
    const json out = {
        {"transport", real ? "s7" : "simulated"},
        {"timing", real ? "real_time" : "simulated_time"},
        {"dt_s", sc.simulation.dt_s},
        {"controller", sc.controller.type},
        {"cycles", cyc},
        {"tension_n", {{"min", result.tension_min}, {"max", result.tension_max}}},
        {"limits_n", {{"min", solver.limits().min_n[0]}, {"max", solver.limits().max_n[0]}}},
        {"statistics",
         {{"periods", result.periods},
          {"not_ok_periods", result.not_ok},
          {"safe_output_periods", result.safe},
          {"deadline_misses", result.misses},
          {"step_us", to_json(step)},
          {"compute_us", to_json(compute)},
          {"round_trip_us", to_json(rtt)},
          {"period_us", real ? to_json(per) : json(nullptr)},
          {"jitter_us", real ? to_json(jit) : json(nullptr)}}}};
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf("plc_loop: %s, %s, %d gait cycles, %llu periods of %g ms\n\n",
                real ? "real S7 PLC, real time" : "SimulatedPlc, simulated time",
                std::string(controller_label(sc.controller.type)).c_str(), cycles,
                static_cast<unsigned long long>(result.periods), sc.simulation.dt_s * 1e3);
    std::printf("%5s | %11s %11s   pos RMS [deg]\n", "cycle", "hip", "knee");
    for (std::size_t c = 0; c < result.cycle_rms.size(); ++c)
      std::printf("%5zu | %11.5f %11.5f\n", c + 1, rad_to_deg(result.cycle_rms[c][0]),
                  rad_to_deg(result.cycle_rms[c][1]));
    std::printf("\ntensions [N]: %.2f .. %.2f (limits %.0f .. %.0f)\n", result.tension_min,
                result.tension_max, solver.limits().min_n[0], solver.limits().max_n[0]);
    std::printf("periods not ok: %llu, safe output: %llu, deadline misses: %llu\n",
                static_cast<unsigned long long>(result.not_ok),
                static_cast<unsigned long long>(result.safe),
                static_cast<unsigned long long>(result.misses));
    const auto line = [](const char* name, const SampleSummary& s) {
      std::printf("%-16s min %9.2f  median %9.2f  max %9.2f us\n", name, s.min, s.median, s.max);
    };
    line("step()", step);
    line("compute", compute);
    line("round trip", rtt);
    if (real) {
      line("period", per);
      line("jitter |p - dt|", jit);
    }
  }
  if (result.safe != 0) {
    std::fprintf(stderr,
                 "plc_loop: %llu periods needed the safe output, the first at t = %.4f s (gait "
                 "cycle %lld): %s\n",
                 static_cast<unsigned long long>(result.safe), result.first_safe_time_s,
                 static_cast<long long>(result.first_safe_cycle + 1),
                 std::string(to_string(result.first_safe_status)).c_str());
    return 1;
  }
  return 0;
}

int main(int argc, char** argv) {
  return examples::guarded_main("plc_loop", [&] { return run_main(argc, argv); });
}
