// The paper's Section 5: RLC vs PD on the simulated 2-DOF leg under the
// periodic step disturbance (Figs. 10 and 11). Prints a per-cycle table and
// writes summary.json, trace.csv, cycles.csv and scenario.toml to --out; the
// plots come from examples/plots/tracking_error.gp (scripts/reproduce.sh runs
// both). Everything it simulates comes from one scenario (--scenario FILE, or
// the built-in default); the flags override the file's values. summary.json
// records the resolved scenario as TOML text (key scenario.toml, the same
// text as the file scenario.toml), so `paper_reproduction --scenario out/scenario.toml`
// repeats a run exactly.
#include <rlc/rlc.hpp>
#include <rlc/scenario/toml.hpp>

#include "common/cli.hpp"
#include "common/main.hpp"
#include "common/output.hpp"
#include "common/report.hpp"
#include "common/scenario_flags.hpp"

#include <filesystem>
#include <ostream>

using namespace rlc;
using rlc::examples::json;

namespace {

// What the trace needs of a PD period: written during the PD run, read back
// during the RLC run, so trace.csv is streamed and memory does not grow with
// --cycles.
struct PdRow {
  double time_s, desired[4], state[6];
};

int run(int argc, char** argv) {
  examples::Cli cli("paper_reproduction", "RLC vs PD on the simulated leg (paper Sec. 5)");
  auto& app = cli.app();
  examples::ScenarioOptions scenario_options(app, /*with_preset=*/true);
  int cycles_flag = 0;
  std::string out_flag;
  const auto* cycles_opt =
      app.add_option("--cycles", cycles_flag,
                     "gait cycles to simulate (default: the scenario's, built-in 20); memory "
                     "does not grow with it: trace.csv is streamed (~0.65 MB per cycle on disk)")
          ->check(examples::in_range(1, 100000));
  const auto* out_opt =
      app.add_option("--out", out_flag, "output folder (default: the scenario's, built-in out)");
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
  // Sensor noise (off unless the scenario sets a σ): the same sequence for both runs.
  auto pd_noise = scenario.measurement_noise(), rlc_noise = scenario.measurement_noise();
  const bool noisy = pd_noise.enabled();
  examples::AtomicFile trace_file(std::filesystem::path(out_dir) / "trace.csv");
  std::ostream& trace = trace_file.stream();
  trace.precision(10);
  trace << "time_s,hip_des_rad,knee_des_rad,hip_des_vel_rad_s,knee_des_vel_rad_s,"
           "pd_hip_rad,pd_knee_rad,pd_hip_vel_rad_s,pd_knee_vel_rad_s,pd_hip_nm,pd_knee_nm,"
           "rlc_hip_rad,rlc_knee_rad,rlc_hip_vel_rad_s,rlc_knee_vel_rad_s,rlc_hip_nm,rlc_knee_nm\n";
  examples::ScratchFile pd_rows(out_dir);
  examples::RunWatch pd_watch, rlc_watch;
  const auto pd_result =
      simulate(leg, pd, gait, disturbance, settings, noisy ? &pd_noise : nullptr,
               [&](const SimulationSample<double>& p) {
                 pd_watch(p);
                 pd_rows.write(PdRow{p.time_s,
                                     {p.desired_position_rad[0], p.desired_position_rad[1],
                                      p.desired_velocity_rad_s[0], p.desired_velocity_rad_s[1]},
                                     {p.position_rad[0], p.position_rad[1], p.velocity_rad_s[0],
                                      p.velocity_rad_s[1], p.torque_nm[0], p.torque_nm[1]}});
               });
  pd_rows.rewind();
  const auto rlc_result =
      simulate(leg, rlc, gait, disturbance, settings, noisy ? &rlc_noise : nullptr,
               [&](const SimulationSample<double>& r) {
                 rlc_watch(r);
                 PdRow p{};
                 if (!pd_rows.read(p)) return;  // as many rows as the shorter run
                 trace << p.time_s;
                 for (double v : p.desired) trace << ',' << v;
                 for (double v : p.state) trace << ',' << v;
                 trace << ',' << r.position_rad[0] << ',' << r.position_rad[1] << ','
                       << r.velocity_rad_s[0] << ',' << r.velocity_rad_s[1] << ',' << r.torque_nm[0]
                       << ',' << r.torque_nm[1] << '\n';
               });
  // One line for the first run with a problem.
  const bool pd_bad =
      examples::report_run_problems("paper_reproduction", "PD", pd_result, pd_watch);
  const bool rlc_bad =
      !pd_bad && examples::report_run_problems("paper_reproduction", "RLC", rlc_result, rlc_watch);
  if (pd_bad || rlc_bad) return 1;
  examples::print_cycle_table(pd_result, rlc_result);

  const std::string scenario_toml = to_toml(scenario);
  json disturbance_json = {{"type", disturbance.type() == DisturbanceType::kStep ? "periodic_step"
                                    : disturbance.type() == DisturbanceType::kSmooth ? "smooth"
                                                                                     : "none"}};
  if (disturbance.type() == DisturbanceType::kStep) {
    const auto& p = disturbance.step().parameters();
    disturbance_json["amplitude_nm"] = examples::to_json_array(p.amplitude_nm);
    disturbance_json["duty_fraction"] = p.duty_fraction;
    disturbance_json["start_phase"] = p.start_phase;
  }
  const json summary = {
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
  examples::publish_all({&summary_file, &scenario_file, &trace_file, &table_file});
  std::printf("wrote %s/summary.json, trace.csv, cycles.csv, scenario.toml\n", out_dir.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return examples::guarded_main("paper_reproduction", [&] { return run(argc, argv); });
}
