// RLC on a MuJoCo plant: the controller's torque is distributed on the six
// ropes by the bounded tension solver, the tensions drive MuJoCo tendons, and
// the passive terms and the stance disturbance act as joint forces. The same
// controller on rlc's own plant (torque applied directly) is the reference.
// Prints the per-cycle RMS on both plants; --mjcf writes the model for
// MuJoCo's viewer (`simulate leg.xml`).
#include <rlc/cable/cable.hpp>
#include <rlc/mujoco/mujoco.hpp>
#include <rlc/rlc.hpp>

#include "common/cli.hpp"

#include <cstdio>
#include <fstream>

using namespace rlc;

int main(int argc, char** argv) try {
  const examples::Flags flags(argc, argv,
                              {{"--cycles", "gait cycles to simulate (default 20)"},
                               {"--height-m", "patient height, 1.0-2.5 m (default 1.75)"},
                               {"--mass-kg", "patient mass, 20-200 kg (default 70)"},
                               {"--mjcf", "write the MJCF model to this file"}});
  if (flags.help()) {
    flags.print_usage("mujoco_plant", "RLC through the ropes on a MuJoCo plant");
    return 0;
  }
  const int cycles = flags.integer("--cycles", 20, 1, 100000);
  const double height_m = flags.number("--height-m", 1.75, 1.0, 2.5);
  const double mass_kg = flags.number("--mass-kg", 70.0, 20.0, 200.0);

  const auto params = LegParameters<double>::from_anthropometry(height_m, mass_kg);
  // Hip at Winter's greater-trochanter height, 0.530 H.
  const auto ropes = RopeGeometry<double>::default_for(params.thigh.length_m, params.shank.length_m,
                                                       0.530 * height_m);
  if (flags.has("--mjcf")) {
    const std::string path = flags.text("--mjcf", "leg.xml");
    std::ofstream(path) << make_leg_mjcf(params, &ropes);
    std::printf("wrote %s\n", path.c_str());
  }
  const auto gait = presets::paper_gait<double>();
  const PeriodicStepDisturbance<double> disturbance;
  const BoundedTensionSolver<double> solver;  // [10, 400] N per rope
  SimulationSettings<double> settings;
  settings.cycles = cycles;

  using Gait = decltype(gait);
  RepetitiveLearningController<double, 2, Gait> on_rlc(gait, presets::tuned_default<double>());
  RepetitiveLearningController<double, 2, Gait> on_mujoco(gait, presets::tuned_default<double>());
  const auto ref = simulate(LegModel<double>(params), on_rlc, gait, disturbance, settings);
  MujocoLegPlant<> plant(params, ropes);
  double peak_tension_n = 0;
  const auto mj = simulate_on_mujoco(plant, on_mujoco, gait, disturbance, solver, settings,
                                     [&](const MujocoSimulationSample<6>& s) {
                                       peak_tension_n =
                                           std::max(peak_tension_n, s.tensions_n.maxCoeff());
                                     });

  std::printf("MuJoCo %s, RK4 at %.0f Hz, tuned_default RLC, bounded tensions\n",
              mj_versionString(), 1.0 / settings.dt_s);
  std::printf("cycle   position RMS (deg): rlc plant hip  knee | MuJoCo plant hip  knee\n");
  for (std::size_t c = 0; c < mj.cycles.size() && c < ref.cycles.size(); ++c) {
    const auto& r = ref.cycles[c].pos_rms_rad;
    const auto& m = mj.cycles[c].pos_rms_rad;
    std::printf("%5zu   %26.5f %6.5f | %16.5f %6.5f\n", c + 1, rad_to_deg(r[0]), rad_to_deg(r[1]),
                rad_to_deg(m[0]), rad_to_deg(m[1]));
  }
  std::printf(
      "peak tension %.1f N, periods with inexact tensions %lld, max |A'T - tau| %.2e N m, "
      "MuJoCo warnings %d\n",
      peak_tension_n, static_cast<long long>(mj.inexact_tension_periods), mj.max_torque_residual_nm,
      mj.mujoco_warnings);
  return (ref.diverged || mj.diverged) ? 1 : 0;
} catch (const rlc::examples::UsageError& e) {
  std::fprintf(stderr, "mujoco_plant: %s (see --help)\n", e.message.c_str());
  return 2;
} catch (const rlc::ConfigError& e) {
  std::fprintf(stderr, "mujoco_plant: %s\n", e.what());
  return 2;
}
