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
#include "common/report.hpp"
#include "common/scenario_flags.hpp"

#include <filesystem>
#include <fstream>

using namespace rlc;
using rlc::examples::json;

int main(int argc, char** argv) try {
  const examples::Flags flags(
      argc, argv,
      {{"--scenario", "scenario file (TOML, e.g. examples/scenarios/default.toml)"},
       {"--cycles", "gait cycles to simulate (default: the scenario's, built-in 20)"},
       {"--out", "output folder (default: the scenario's, built-in out)"},
       {"--preset", "default | paper (Table 2 exactly): replaces the scenario's RLC gains"},
       {"--height-m", "patient height, 1.0-2.5 m (built-in 1.75)"},
       {"--mass-kg", "patient mass, 20-200 kg (built-in 70)"}});
  if (flags.help()) {
    flags.print_usage("paper_reproduction", "RLC vs PD on the simulated leg (paper Sec. 5)");
    return 0;
  }
  // The scenario, then the flags on top of it.
  examples::ScenarioChoice choice = examples::scenario_from_flags(flags);
  Scenario& scenario = choice.scenario;
  const std::string& scenario_source = choice.source;
  const std::string& preset = choice.preset;
  scenario.simulation.cycles = flags.integer("--cycles", scenario.simulation.cycles, 1, 100000);
  scenario.simulation.output_dir = flags.text("--out", scenario.simulation.output_dir);
  scenario.patient.height_m = flags.number("--height-m", scenario.patient.height_m, 1.0, 2.5);
  scenario.patient.mass_kg = flags.number("--mass-kg", scenario.patient.mass_kg, 20.0, 200.0);
  scenario.validate();
  const int cycles = scenario.simulation.cycles;
  const std::string out_dir = scenario.simulation.output_dir;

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
  const auto periods =
      static_cast<std::size_t>(cycles * gait.period_s() / settings.dt_s / settings.speed_factor) +
      2;
  // Sensor noise (off unless the scenario sets a σ): the same sequence for both runs.
  auto pd_noise = scenario.measurement_noise(), rlc_noise = scenario.measurement_noise();
  const bool noisy = pd_noise.enabled();
  examples::TraceRecorder pd_trace(periods), rlc_trace(periods);
  const auto pd_result =
      simulate(leg, pd, gait, disturbance, settings, noisy ? &pd_noise : nullptr, pd_trace);
  const auto rlc_result =
      simulate(leg, rlc, gait, disturbance, settings, noisy ? &rlc_noise : nullptr, rlc_trace);
  examples::print_cycle_table(pd_result, rlc_result);

  std::filesystem::create_directories(out_dir);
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
       {{"pd", examples::to_json(pd_result)}, {"rlc", examples::to_json(rlc_result)}}},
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
  std::ofstream(out_dir + "/summary.json") << summary.dump(2) << '\n';
  std::ofstream(out_dir + "/scenario.toml") << scenario_toml;

  std::ofstream trace(out_dir + "/trace.csv");
  trace.precision(10);
  trace << "time_s,hip_des_rad,knee_des_rad,hip_des_vel_rad_s,knee_des_vel_rad_s,"
           "pd_hip_rad,pd_knee_rad,pd_hip_vel_rad_s,pd_knee_vel_rad_s,pd_hip_nm,pd_knee_nm,"
           "rlc_hip_rad,rlc_knee_rad,rlc_hip_vel_rad_s,rlc_knee_vel_rad_s,rlc_hip_nm,rlc_knee_nm\n";
  const std::size_t rows = std::min(pd_trace.samples.size(), rlc_trace.samples.size());
  for (std::size_t k = 0; k < rows; ++k) {
    const auto& p = pd_trace.samples[k];
    const auto& r = rlc_trace.samples[k];
    trace << p.time_s << ',' << p.desired_position_rad[0] << ',' << p.desired_position_rad[1] << ','
          << p.desired_velocity_rad_s[0] << ',' << p.desired_velocity_rad_s[1];
    for (const auto* s : {&p, &r})
      trace << ',' << s->position_rad[0] << ',' << s->position_rad[1] << ',' << s->velocity_rad_s[0]
            << ',' << s->velocity_rad_s[1] << ',' << s->torque_nm[0] << ',' << s->torque_nm[1];
    trace << '\n';
  }

  std::ofstream table(out_dir + "/cycles.csv");
  table << "cycle,pd_hip_rms_deg,pd_knee_rms_deg,rlc_hip_rms_deg,rlc_knee_rms_deg\n";
  for (int c = 0; c < cycles; ++c) {
    const auto& p = pd_result.cycles[static_cast<std::size_t>(c)].pos_rms_rad;
    const auto& r = rlc_result.cycles[static_cast<std::size_t>(c)].pos_rms_rad;
    table << c + 1 << ',' << rad_to_deg(p[0]) << ',' << rad_to_deg(p[1]) << ',' << rad_to_deg(r[0])
          << ',' << rad_to_deg(r[1]) << '\n';
  }
  std::printf("wrote %s/summary.json, trace.csv, cycles.csv, scenario.toml\n", out_dir.c_str());
  return (pd_result.diverged || rlc_result.diverged) ? 1 : 0;
} catch (const rlc::examples::UsageError& e) {
  std::fprintf(stderr, "paper_reproduction: %s (see --help)\n", e.message.c_str());
  return 2;
} catch (const rlc::ConfigError& e) {
  std::fprintf(stderr, "paper_reproduction: %s\n", e.what());
  return 2;
}
