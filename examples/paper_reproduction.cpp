// The paper's Section 5: RLC vs PD on the simulated 2-DOF leg under the
// periodic step disturbance (Figs. 10 and 11). Prints a per-cycle table and
// writes summary.json, trace.csv and cycles.csv to --out; the plots come from
// examples/plots/tracking_error.gp (scripts/reproduce.sh runs both).
#include <rlc/rlc.hpp>

#include "common/cli.hpp"
#include "common/report.hpp"

#include <filesystem>
#include <fstream>

using namespace rlc;
using rlc::examples::json;

int main(int argc, char** argv) try {
  const examples::Flags flags(argc, argv,
                              {{"--cycles", "gait cycles to simulate (default 20)"},
                               {"--out", "output folder (default out)"},
                               {"--preset", "default | paper (Table 2 exactly)"},
                               {"--height-m", "patient height, 1.0-2.5 m (default 1.75)"},
                               {"--mass-kg", "patient mass, 20-200 kg (default 70)"}});
  if (flags.help()) {
    flags.print_usage("paper_reproduction", "RLC vs PD on the simulated leg (paper Sec. 5)");
    return 0;
  }
  const int cycles = flags.integer("--cycles", 20, 1, 100000);
  const std::string out_dir = flags.text("--out", "out");
  const std::string preset = flags.text("--preset", "default");
  if (preset != "default" && preset != "paper")
    throw examples::UsageError{"--preset must be 'default' or 'paper', got '" + preset + "'"};
  const double height_m = flags.number("--height-m", 1.75, 1.0, 2.5);
  const double mass_kg = flags.number("--mass-kg", 70.0, 20.0, 200.0);

  // The plant, the gait and the disturbance of the default scenario (DESIGN.md §5).
  const auto leg_params = LegParameters<double>::from_anthropometry(height_m, mass_kg);
  const LegModel<double> leg(leg_params);
  const auto gait = presets::paper_gait<double>();
  const PeriodicStepDisturbance<double> disturbance;

  // RLC and the PD with exactly RLC's linear feedback (pd_gains_matching).
  const auto rlc_gains =
      preset == "paper" ? presets::paper_table2<double>() : presets::tuned_default<double>();
  using Gait = decltype(gait);
  RepetitiveLearningController<double, 2, Gait> rlc(gait, rlc_gains);
  PdController<double, 2, Gait> pd(gait, pd_gains_matching(rlc_gains));

  SimulationSettings<double> settings;
  settings.cycles = cycles;
  const auto periods = static_cast<std::size_t>(cycles * gait.period_s() / settings.dt_s) + 2;
  examples::TraceRecorder pd_trace(periods), rlc_trace(periods);
  const auto pd_result = simulate(leg, pd, gait, disturbance, settings, nullptr, pd_trace);
  const auto rlc_result = simulate(leg, rlc, gait, disturbance, settings, nullptr, rlc_trace);
  examples::print_cycle_table(pd_result, rlc_result);

  std::filesystem::create_directories(out_dir);
  const json summary = {
      {"period_s", gait.period_s()},
      {"controllers",
       {{"pd", examples::to_json(pd_result)}, {"rlc", examples::to_json(rlc_result)}}},
      {"parameters",
       {{"preset", preset},
        {"patient", {{"height_m", height_m}, {"mass_kg", mass_kg}}},
        {"leg", examples::to_json(leg_params)},
        {"trajectory", {{"name", "paper eqs. (1)-(2)"}, {"omega_rad_s", gait.omega_rad_s()}}},
        {"disturbance",
         {{"type", "periodic_step"},
          {"amplitude_nm", examples::to_json_array(disturbance.parameters().amplitude_nm)},
          {"duty_fraction", disturbance.parameters().duty_fraction},
          {"start_phase", disturbance.parameters().start_phase}}},
        {"rlc", examples::to_json(rlc_gains)},
        {"pd", examples::to_json(pd_gains_matching(rlc_gains))},
        {"simulation", {{"dt_s", settings.dt_s}, {"cycles", cycles}, {"integrator", "rk4"}}}}}};
  std::ofstream(out_dir + "/summary.json") << summary.dump(2) << '\n';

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
  std::printf("wrote %s/summary.json, trace.csv, cycles.csv\n", out_dir.c_str());
  return (pd_result.diverged || rlc_result.diverged) ? 1 : 0;
} catch (const rlc::examples::UsageError& e) {
  std::fprintf(stderr, "paper_reproduction: %s (see --help)\n", e.message.c_str());
  return 2;
} catch (const rlc::ConfigError& e) {
  std::fprintf(stderr, "paper_reproduction: %s\n", e.what());
  return 2;
}
