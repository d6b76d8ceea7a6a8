// The paper's Section 5: RLC vs PD on the simulated 2-DOF leg under the
// periodic step disturbance (Figs. 10 and 11). Prints a per-cycle table and
// writes summary.json, trace.csv, cycles.csv and scenario.toml to --out; the
// plots come from examples/plots/tracking_error.gp (scripts/reproduce.sh runs
// both). Everything it simulates comes from one scenario (--scenario FILE, or
// the built-in default); the flags override the file's values. summary.json
// records the resolved scenario as TOML text (key scenario.toml, the same
// text as the file scenario.toml), so `paper_reproduction --scenario out/scenario.toml`
// repeats a run exactly.
//
// Long runs: the outputs' size is estimated before simulating and a run that
// would not fit in the output folder is refused (exit 2, nothing written);
// --trace-every N keeps every N-th period in trace.csv, --no-trace writes none
// (summary.json then says so under "trace"; without either flag the outputs
// are exactly those of a plain run, with no "trace" key).
#include <rlc/rlc.hpp>
#include <rlc/scenario/toml.hpp>

#include "common/cli.hpp"
#include "common/main.hpp"
#include "common/output.hpp"
#include "common/report.hpp"
#include "common/scenario_flags.hpp"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <system_error>

using namespace rlc;
using rlc::examples::json;

namespace {

// What the trace needs of a PD period: written during the PD run, read back
// during the RLC run, so trace.csv is streamed and memory does not grow with
// --cycles.
struct PdRow {
  double time_s, desired[4], state[6];
};

// Upper bounds of the outputs' bytes, measured on the built-in scenario
// (20 and 40 cycles) with a margin: a trace.csv row (17 numbers at 10 digits)
// averages 219 bytes and is at most 233; a cycles.csv row is ~40 bytes (at
// most ~63 with six-digit cycle numbers and exponents); summary.json grows by
// ~895 bytes a cycle (both controllers' metrics) over a fixed part that is the
// scenario's TOML text, JSON-escaped, plus ~2.5 kB of parameters. The
// built-in gait (3.0006 s at 1 ms) has 3000.6 periods a cycle: trace.csv is
// ~0.66 MB a cycle, estimated 0.77 MB, plus 0.26 MB of PD scratch rows
// (sizeof(PdRow) each) that stay beside it until the run ends.
constexpr std::uintmax_t kTraceRowBytes = 256;
constexpr std::uintmax_t kTraceHeaderBytes = 512;
constexpr std::uintmax_t kCycleRowBytes = 64;
constexpr std::uintmax_t kSummaryCycleBytes = 1024;
constexpr std::uintmax_t kSummaryFixedBytes = 4096;  // plus 2 x the TOML text

/// What a run writes to its output folder at most, in bytes.
struct OutputEstimate {
  std::uintmax_t periods = 0;     ///< control periods simulated (per controller)
  std::uintmax_t trace_rows = 0;  ///< rows of trace.csv (0: --no-trace)
  std::uintmax_t trace = 0;       ///< trace.csv and, beside it until the end, the PD scratch rows
  std::uintmax_t rest = 0;        ///< summary.json, cycles.csv, scenario.toml
  std::uintmax_t total() const { return trace + rest; }
};

/// The periods simulated are cycles × gait period / (dt × speed factor),
/// rounded up by the phase clock (+1 for the rounding); trace.csv keeps one
/// row in `every` (0: none), each with a PD scratch row while the RLC run goes.
OutputEstimate estimate_outputs(int cycles, double period_s, double dt_s, double speed_factor,
                                std::int64_t every, std::size_t toml_bytes) {
  OutputEstimate e;
  e.periods = static_cast<std::uintmax_t>(
                  std::ceil(static_cast<double>(cycles) * period_s / (dt_s * speed_factor))) +
              1;
  if (every > 0) {
    const auto n = static_cast<std::uintmax_t>(every);
    e.trace_rows = (e.periods + n - 1) / n;
    e.trace = kTraceHeaderBytes + e.trace_rows * (kTraceRowBytes + sizeof(PdRow));
  }
  const auto c = static_cast<std::uintmax_t>(cycles);
  e.rest = kSummaryFixedBytes + 2 * toml_bytes + c * kSummaryCycleBytes  // summary.json
           + kCycleRowBytes * (c + 1)                                    // cycles.csv
           + toml_bytes;                                                 // scenario.toml
  return e;
}

/// Throws OutputError (exit 2, nothing written yet) when `e` does not fit in
/// the free space of `dir`; the message names both and a way out: the
/// smallest --trace-every that fits, else --no-trace, else fewer cycles.
void require_room(const std::string& dir, const OutputEstimate& e, int cycles, double period_s,
                  double dt_s, double speed_factor, std::size_t toml_bytes) {
  const std::uintmax_t available = examples::free_space(dir);
  if (e.total() <= available) return;
  std::string fix = "use fewer --cycles or free some space";
  const std::uintmax_t row_bytes = kTraceRowBytes + sizeof(PdRow);
  if (e.trace > 0 && e.rest + kTraceHeaderBytes + row_bytes <= available) {
    const std::uintmax_t rows_fit = (available - e.rest - kTraceHeaderBytes) / row_bytes;
    auto n = static_cast<std::int64_t>((e.periods + rows_fit - 1) / rows_fit);
    while (estimate_outputs(cycles, period_s, dt_s, speed_factor, n, toml_bytes).total() >
           available)
      ++n;  // the row count of the estimate rounds up
    fix = "use --trace-every " + std::to_string(n) + " or --no-trace";
  } else if (e.trace > 0 && e.rest <= available) {
    fix = "use --no-trace";
  }
  std::string need = examples::format_bytes(e.total(), true);
  if (e.trace > 0)
    need += " (trace.csv with its scratch rows: " + examples::format_bytes(e.trace, true) + ")";
  throw examples::OutputError{"not enough space in '" + dir + "': the outputs need about " + need +
                              ", " + examples::format_bytes(available, false) + " is available; " +
                              fix};
}

int run(int argc, char** argv) {
  examples::Cli cli("paper_reproduction", "RLC vs PD on the simulated leg (paper Sec. 5)");
  auto& app = cli.app();
  examples::ScenarioOptions scenario_options(app, /*with_preset=*/true);
  int cycles_flag = 0;
  std::string out_flag;
  const auto* cycles_opt =
      app.add_option("--cycles", cycles_flag,
                     "gait cycles to simulate (default: the scenario's, built-in 20); memory "
                     "grows only by the per-cycle metrics (~150 bytes a cycle): trace.csv is "
                     "streamed (~0.65 MB per cycle on disk, see --trace-every, --no-trace); a run "
                     "that would not fit in --out's free space is refused before it starts")
          ->check(examples::in_range(1, 100000));
  const auto* out_opt =
      app.add_option("--out", out_flag, "output folder (default: the scenario's, built-in out)");
  std::int64_t trace_every = 1;
  bool no_trace = false;
  auto* every_opt =
      app.add_option("--trace-every", trace_every,
                     "write every N-th control period to trace.csv, from the first (default 1: "
                     "all); for long runs")
          ->check(examples::in_range<std::int64_t>(1, 1000000000));
  app.add_flag("--no-trace", no_trace, "write no trace.csv (summary.json says so); for long runs")
      ->excludes(every_opt);
  const examples::PatientOptions patient_options(app);
  if (const auto code = cli.parse(argc, argv)) return *code;

  // The scenario, then the flags on top of it.
  examples::ScenarioChoice choice = scenario_options.load();
  Scenario& scenario = choice.scenario;
  const std::string& scenario_source = choice.source;
  const std::string& preset = choice.preset;
  examples::override_from(cycles_opt, cycles_flag, scenario.simulation.cycles);
  examples::override_from(out_opt, out_flag, scenario.simulation.output_dir);
  patient_options.apply(scenario);
  if (scenario_options.validate_only()) return examples::print_resolved(scenario);
  const int cycles = scenario.simulation.cycles;
  const std::string out_dir = scenario.simulation.output_dir;
  examples::prepare_output_dir(out_dir);  // before the simulation, not after it
  scenario.validate();
  // The trace's decimation: rows kept one period in `every` (0: no trace.csv).
  const std::int64_t every = no_trace ? 0 : trace_every;
  const bool decimated = no_trace || trace_every != 1;  // summary.json records it

  // The plant, the gait and the disturbance (default: docs/design.md §5).
  const auto leg_params = scenario.leg_parameters();
  const LegModel<double> leg(leg_params);
  const auto gait = scenario.joint_trajectory();
  const auto disturbance = scenario.disturbance_model();

  // RLC and the PD baseline (default: exactly RLC's linear feedback, pd_gains_matching).
  const auto rlc_gains = scenario.rlc_gains();
  const auto pd_gains = scenario.pd_gains();
  using Gait = decltype(gait);
  RepetitiveLearningController<double, 2, Gait> rlc(gait, rlc_gains);
  PdController<double, 2, Gait> pd(gait, pd_gains);

  const auto settings = scenario.simulation_settings();
  const std::string scenario_toml = to_toml(scenario);
  require_room(out_dir,
               estimate_outputs(cycles, gait.period_s(), settings.dt_s, settings.speed_factor,
                                every, scenario_toml.size()),
               cycles, gait.period_s(), settings.dt_s, settings.speed_factor, scenario_toml.size());
  // Sensor noise (off unless the scenario sets a σ): the same sequence for both runs.
  auto pd_noise = scenario.measurement_noise(), rlc_noise = scenario.measurement_noise();
  const bool noisy = pd_noise.enabled();
  // With a trace: trace.csv, and the PD rows it keeps in a scratch file until
  // the RLC run pairs them with its own.
  std::optional<examples::AtomicFile> trace_file;
  std::optional<examples::ScratchFile> pd_rows;
  if (every > 0) {
    trace_file.emplace(std::filesystem::path(out_dir) / "trace.csv");
    pd_rows.emplace(out_dir);
  }
  std::ostream* trace = trace_file ? &trace_file->stream() : nullptr;
  if (trace) {
    trace->precision(10);
    *trace << "time_s,hip_des_rad,knee_des_rad,hip_des_vel_rad_s,knee_des_vel_rad_s,"
              "pd_hip_rad,pd_knee_rad,pd_hip_vel_rad_s,pd_knee_vel_rad_s,pd_hip_nm,pd_knee_nm,"
              "rlc_hip_rad,rlc_knee_rad,rlc_hip_vel_rad_s,rlc_knee_vel_rad_s,rlc_hip_nm,"
              "rlc_knee_nm\n";
  }
  // Period k of a run is kept when k % every == 0 (the same periods in both runs).
  std::int64_t pd_period = 0, rlc_period = 0, trace_rows = 0;
  examples::RunWatch pd_watch, rlc_watch;
  const auto pd_result =
      simulate(leg, pd, gait, disturbance, settings, noisy ? &pd_noise : nullptr,
               [&](const SimulationSample<double>& p) {
                 pd_watch(p);
                 if (!pd_rows || pd_period++ % every != 0) return;
                 pd_rows->write(PdRow{p.time_s,
                                      {p.desired_position_rad[0], p.desired_position_rad[1],
                                       p.desired_velocity_rad_s[0], p.desired_velocity_rad_s[1]},
                                      {p.position_rad[0], p.position_rad[1], p.velocity_rad_s[0],
                                       p.velocity_rad_s[1], p.torque_nm[0], p.torque_nm[1]}});
               });
  if (pd_rows) pd_rows->rewind();
  const auto rlc_result = simulate(
      leg, rlc, gait, disturbance, settings, noisy ? &rlc_noise : nullptr,
      [&](const SimulationSample<double>& r) {
        rlc_watch(r);
        if (!pd_rows || rlc_period++ % every != 0) return;
        PdRow p{};
        if (!pd_rows->read(p)) return;  // as many rows as the shorter run
        ++trace_rows;
        std::ostream& out = *trace;
        out << p.time_s;
        for (double v : p.desired) out << ',' << v;
        for (double v : p.state) out << ',' << v;
        out << ',' << r.position_rad[0] << ',' << r.position_rad[1] << ',' << r.velocity_rad_s[0]
            << ',' << r.velocity_rad_s[1] << ',' << r.torque_nm[0] << ',' << r.torque_nm[1] << '\n';
      });
  // One line for the first run with a problem.
  const bool pd_bad =
      examples::report_run_problems("paper_reproduction", "PD", pd_result, pd_watch);
  const bool rlc_bad =
      !pd_bad && examples::report_run_problems("paper_reproduction", "RLC", rlc_result, rlc_watch);
  if (pd_bad || rlc_bad) return 1;
  examples::print_cycle_table(pd_result, rlc_result);

  json disturbance_json = {{"type", disturbance.type() == DisturbanceType::kStep ? "periodic_step"
                                    : disturbance.type() == DisturbanceType::kSmooth ? "smooth"
                                                                                     : "none"}};
  if (disturbance.type() == DisturbanceType::kStep) {
    const auto& p = disturbance.step().parameters();
    disturbance_json["amplitude_nm"] = examples::to_json_array(p.amplitude_nm);
    disturbance_json["duty_fraction"] = p.duty_fraction;
    disturbance_json["start_phase"] = p.start_phase;
  }
  json summary = {
      {"period_s", gait.period_s()},
      {"controllers",
       {{"pd", examples::to_json(pd_result, "@pd_cycles@")},
        {"rlc", examples::to_json(rlc_result, "@rlc_cycles@")}}},
      {"parameters",
       {{"preset", preset},
        {"patient",
         {{"height_m", scenario.patient.height_m}, {"mass_kg", scenario.patient.mass_kg}}},
        {"leg", examples::to_json(leg_params)},
        {"trajectory",
         {{"name", scenario.trajectory.source == TrajectorySource::kPaper ? "paper eqs. (1)-(2)"
                                                                          : "custom"},
          {"omega_rad_s", gait.omega_rad_s()},
          {"speed_factor", settings.speed_factor}}},
        {"disturbance", disturbance_json},
        {"measurement_noise", noisy},
        {"rlc", examples::to_json(rlc_gains)},
        {"pd", examples::to_json(pd_gains)},
        {"simulation", {{"dt_s", settings.dt_s}, {"cycles", cycles}, {"integrator", "rk4"}}}}},
      {"scenario", {{"source", scenario_source}, {"toml", scenario_toml}}}};
  // Only a decimated or skipped trace is recorded: a plain run's summary.json
  // is unchanged (no "trace" key: every period is in trace.csv).
  if (decimated)
    summary["trace"] =
        every > 0 ? json{{"file", "trace.csv"}, {"every_n_periods", every}, {"rows", trace_rows}}
                  : json{{"file", nullptr}, {"every_n_periods", nullptr}, {"rows", 0}};
  examples::AtomicFile summary_file(std::filesystem::path(out_dir) / "summary.json");
  examples::dump_with_cycles(
      summary_file.stream(), summary,
      {{"@pd_cycles@", &pd_result.cycles}, {"@rlc_cycles@", &rlc_result.cycles}});
  summary_file.stream() << '\n';
  examples::AtomicFile scenario_file(std::filesystem::path(out_dir) / "scenario.toml");
  scenario_file.stream() << scenario_toml;

  examples::AtomicFile table_file(std::filesystem::path(out_dir) / "cycles.csv");
  std::ostream& table = table_file.stream();
  table << "cycle,pd_hip_rms_deg,pd_knee_rms_deg,rlc_hip_rms_deg,rlc_knee_rms_deg\n";
  for (int c = 0; c < cycles; ++c) {
    const auto& p = pd_result.cycles[static_cast<std::size_t>(c)].pos_rms_rad;
    const auto& r = rlc_result.cycles[static_cast<std::size_t>(c)].pos_rms_rad;
    table << c + 1 << ',' << rad_to_deg(p[0]) << ',' << rad_to_deg(p[1]) << ',' << rad_to_deg(r[0])
          << ',' << rad_to_deg(r[1]) << '\n';
  }
  if (trace_file) {
    examples::publish_all({&summary_file, &scenario_file, &*trace_file, &table_file});
    std::printf("wrote %s/summary.json, trace.csv, cycles.csv, scenario.toml\n", out_dir.c_str());
  } else {
    examples::publish_all({&summary_file, &scenario_file, &table_file});
    // A previous run's trace.csv would not belong to this summary.json.
    const auto stale = std::filesystem::path(out_dir) / "trace.csv";
    std::error_code ec;
    const bool removed = std::filesystem::remove(stale, ec);
    if (ec)
      throw examples::OutputError{"cannot remove the previous run's '" + stale.string() +
                                  "': " + ec.message()};
    std::printf("wrote %s/summary.json, cycles.csv, scenario.toml (no trace.csv: --no-trace%s)\n",
                out_dir.c_str(), removed ? "; removed the previous run's" : "");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return examples::guarded_main("paper_reproduction", [&] { return run(argc, argv); });
}
