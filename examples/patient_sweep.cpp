// One set of gains, every patient the robot takes (paper Table 1: 1.6–1.9 m,
// 35–80 kg): final-cycle position RMS of RLC vs PD on each simulated leg.
// Everything but the patient's height and mass comes from one scenario
// (--scenario FILE, or the built-in default); the flags override the file.
#include <rlc/rlc.hpp>
#include <rlc/scenario/toml.hpp>

#include "common/cli.hpp"
#include "common/main.hpp"
#include "common/report.hpp"
#include "common/scenario_flags.hpp"

#include <cmath>
#include <cstdio>
#include <string>

using namespace rlc;

namespace {

// RLC/PD; "-" where PD tracked exactly (0/0 would print nan).
std::string ratio_text(double ratio) {
  if (!std::isfinite(ratio)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", ratio);
  return buf;
}

int run(int argc, char** argv) {
  examples::Cli cli("patient_sweep", "RLC vs PD over the robot's patient range");
  auto& app = cli.app();
  examples::ScenarioOptions scenario_options(app, /*with_preset=*/true);
  int cycles_flag = 0;
  bool as_json = false;
  const auto* cycles_opt =
      app.add_option("--cycles", cycles_flag,
                     "gait cycles per patient (default: the scenario's, built-in 20)")
          ->check(examples::in_range(1, 100000));
  app.add_flag("--json", as_json, "print one JSON object instead of the table");
  if (const auto code = cli.parse(argc, argv)) return *code;
  examples::ScenarioChoice choice = scenario_options.load();
  Scenario& scenario = choice.scenario;
  const std::string& preset = choice.preset;
  examples::override_from(cycles_opt, cycles_flag, scenario.simulation.cycles);
  if (scenario_options.validate_only()) return examples::print_resolved(scenario);
  scenario.validate();
  const int cycles = scenario.simulation.cycles;

  const auto gait = scenario.joint_trajectory();
  using Gait = decltype(gait);
  const auto disturbance = scenario.disturbance_model();
  const auto gains = scenario.rlc_gains();
  const auto pd_gains = scenario.pd_gains();
  const auto settings = scenario.simulation_settings();

  examples::json patients = examples::json::array();
  if (!as_json)
    std::printf("%8s %8s | %-21s | %-21s | %s\n", "height_m", "mass_kg", "PD final RMS [deg]",
                "RLC final RMS [deg]", "RLC/PD");
  for (double height_m : {1.6, 1.75, 1.9}) {
    for (double mass_kg : {35.0, 57.5, 80.0}) {
      Scenario patient = scenario;
      patient.patient.height_m = height_m;
      patient.patient.mass_kg = mass_kg;
      const LegModel<double> leg(patient.leg_parameters());
      RepetitiveLearningController<double, 2, Gait> rlc(gait, gains);
      PdController<double, 2, Gait> pd(gait, pd_gains);
      auto pd_noise = scenario.measurement_noise(), rlc_noise = scenario.measurement_noise();
      const bool noisy = pd_noise.enabled();
      examples::RunWatch pd_watch, rlc_watch;
      const auto pd_run =
          simulate(leg, pd, gait, disturbance, settings, noisy ? &pd_noise : nullptr, pd_watch);
      const auto rlc_run =
          simulate(leg, rlc, gait, disturbance, settings, noisy ? &rlc_noise : nullptr, rlc_watch);
      // A diverged or faulted run has no meaningful RMS: say where and stop.
      char who[64];
      std::snprintf(who, sizeof who, "(patient %.2f m, %.1f kg) PD", height_m, mass_kg);
      if (examples::report_run_problems("patient_sweep", who, pd_run, pd_watch)) return 1;
      std::snprintf(who, sizeof who, "(patient %.2f m, %.1f kg) RLC", height_m, mass_kg);
      if (examples::report_run_problems("patient_sweep", who, rlc_run, rlc_watch)) return 1;
      const auto p = pd_run.cycles.back().pos_rms_rad;
      const auto r = rlc_run.cycles.back().pos_rms_rad;
      const JointVector<double> ratio = r.cwiseQuotient(p);
      patients.push_back({{"height_m", height_m},
                          {"mass_kg", mass_kg},
                          {"pd_pos_rms_rad", examples::to_json_array(p)},
                          {"rlc_pos_rms_rad", examples::to_json_array(r)}});
      if (!as_json)
        std::printf("%8.2f %8.1f | %10.4f %10.4f | %10.5f %10.5f | %s %s\n", height_m, mass_kg,
                    rad_to_deg(p[0]), rad_to_deg(p[1]), rad_to_deg(r[0]), rad_to_deg(r[1]),
                    ratio_text(ratio[0]).c_str(), ratio_text(ratio[1]).c_str());
    }
  }
  if (as_json)
    std::printf("%s\n", examples::json{{"preset", preset},
                                       {"cycles", cycles},
                                       {"rlc", examples::to_json(gains)},
                                       {"patients", patients},
                                       {"scenario_toml", to_toml(scenario)}}
                            .dump(2)
                            .c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return examples::guarded_main("patient_sweep", [&] { return run(argc, argv); });
}
