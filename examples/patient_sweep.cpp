// One set of gains, every patient the robot takes (paper Table 1: 1.6–1.9 m,
// 35–80 kg): final-cycle position RMS of RLC vs PD on each simulated leg.
#include <rlc/rlc.hpp>

#include "common/cli.hpp"
#include "common/report.hpp"

using namespace rlc;

int main(int argc, char** argv) try {
  const examples::Flags flags(argc, argv,
                              {{"--cycles", "gait cycles per patient (default 20)"},
                               {"--preset", "default | paper"},
                               {"--json", "(switch) print one JSON object instead of the table"}});
  if (flags.help()) {
    flags.print_usage("patient_sweep", "RLC vs PD over the robot's patient range");
    return 0;
  }
  const int cycles = flags.integer("--cycles", 20, 1, 100000);
  const std::string preset = flags.text("--preset", "default");
  if (preset != "default" && preset != "paper")
    throw examples::UsageError{"--preset must be 'default' or 'paper', got '" + preset + "'"};
  const bool as_json = flags.has("--json");

  const auto gait = presets::paper_gait<double>();
  using Gait = decltype(gait);
  const PeriodicStepDisturbance<double> disturbance;
  const auto gains =
      preset == "paper" ? presets::paper_table2<double>() : presets::tuned_default<double>();
  SimulationSettings<double> settings;
  settings.cycles = cycles;

  examples::json patients = examples::json::array();
  if (!as_json)
    std::printf("%8s %8s | %-21s | %-21s | %s\n", "height_m", "mass_kg", "PD final RMS [deg]",
                "RLC final RMS [deg]", "RLC/PD");
  for (double height_m : {1.6, 1.75, 1.9}) {
    for (double mass_kg : {35.0, 57.5, 80.0}) {
      const LegModel<double> leg(LegParameters<double>::from_anthropometry(height_m, mass_kg));
      RepetitiveLearningController<double, 2, Gait> rlc(gait, gains);
      PdController<double, 2, Gait> pd(gait, pd_gains_matching(gains));
      const auto p = simulate(leg, pd, gait, disturbance, settings).cycles.back().pos_rms_rad;
      const auto r = simulate(leg, rlc, gait, disturbance, settings).cycles.back().pos_rms_rad;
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
                                       {"patients", patients}}
                            .dump(2)
                            .c_str());
  return 0;
} catch (const rlc::examples::UsageError& e) {
  std::fprintf(stderr, "patient_sweep: %s (see --help)\n", e.message.c_str());
  return 2;
}
