// One set of gains, every patient the robot takes (paper Table 1: 1.6–1.9 m,
// 35–80 kg): final-cycle position RMS of RLC vs PD on each simulated leg.
// Everything but the patient's height and mass comes from one scenario
// (--scenario FILE, or the built-in default); the flags override the file.
#include <rlc/rlc.hpp>
#include <rlc/scenario/toml.hpp>

#include "common/cli.hpp"
#include "common/report.hpp"
#include "common/scenario_flags.hpp"

using namespace rlc;

int main(int argc, char** argv) try {
  const examples::Flags flags(
      argc, argv,
      {{"--scenario", "scenario file (TOML); its patient height and mass are swept over"},
       {"--cycles", "gait cycles per patient (default: the scenario's, built-in 20)"},
       {"--preset", "default | paper: replaces the scenario's RLC gains"},
       {"--json", "(switch) print one JSON object instead of the table"}});
  if (flags.help()) {
    flags.print_usage("patient_sweep", "RLC vs PD over the robot's patient range");
    return 0;
  }
  examples::ScenarioChoice choice = examples::scenario_from_flags(flags);
  Scenario& scenario = choice.scenario;
  const std::string& preset = choice.preset;
  scenario.simulation.cycles = flags.integer("--cycles", scenario.simulation.cycles, 1, 100000);
  scenario.validate();
  const bool as_json = flags.has("--json");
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
      const auto p = simulate(leg, pd, gait, disturbance, settings, noisy ? &pd_noise : nullptr)
                         .cycles.back()
                         .pos_rms_rad;
      const auto r = simulate(leg, rlc, gait, disturbance, settings, noisy ? &rlc_noise : nullptr)
                         .cycles.back()
                         .pos_rms_rad;
      const Eigen::Vector2d ratio = r.cwiseQuotient(p);
      patients.push_back({{"height_m", height_m},
                          {"mass_kg", mass_kg},
                          {"pd_pos_rms_rad", examples::to_json_array(p)},
                          {"rlc_pos_rms_rad", examples::to_json_array(r)}});
      if (!as_json)
        std::printf("%8.2f %8.1f | %10.4f %10.4f | %10.5f %10.5f | %.4f %.4f\n", height_m, mass_kg,
                    rad_to_deg(p[0]), rad_to_deg(p[1]), rad_to_deg(r[0]), rad_to_deg(r[1]),
                    ratio[0], ratio[1]);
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
} catch (const rlc::examples::UsageError& e) {
  std::fprintf(stderr, "patient_sweep: %s (see --help)\n", e.message.c_str());
  return 2;
} catch (const rlc::ConfigError& e) {
  std::fprintf(stderr, "patient_sweep: %s\n", e.what());
  return 2;
}
