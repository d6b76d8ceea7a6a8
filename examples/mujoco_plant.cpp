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
#include "common/main.hpp"
#include "common/output.hpp"
#include "common/report.hpp"
#include "common/scenario_flags.hpp"

#include <cstdio>

using namespace rlc;

namespace {

int run(int argc, char** argv) {
  examples::Cli cli("mujoco_plant", "RLC through the ropes on a MuJoCo plant");
  auto& app = cli.app();
  examples::ScenarioOptions scenario_options(app, /*with_preset=*/true);
  int cycles_flag = 0;
  std::string mjcf_path;
  const auto* cycles_opt =
      app.add_option("--cycles", cycles_flag,
                     "gait cycles to simulate (default: the scenario's, built-in 20)")
          ->check(examples::in_range(1, 100000));
  const examples::PatientOptions patient_options(app);
  const auto* mjcf_opt = app.add_option("--mjcf", mjcf_path, "write the MJCF model to this file");
  if (const auto code = cli.parse(argc, argv)) return *code;

  Scenario sc = scenario_options.load().scenario;
  examples::override_from(cycles_opt, cycles_flag, sc.simulation.cycles);
  patient_options.apply(sc);
  if (scenario_options.validate_only()) return examples::print_resolved(sc);
  if (*mjcf_opt) examples::prepare_output_file(mjcf_path);
  sc.validate();

  // The patient, the ropes, the gait, the disturbance and the gains of the scenario.
  const auto params = sc.leg_parameters();
  const auto ropes = sc.rope_geometry();
  if (*mjcf_opt) {
    examples::write_file(mjcf_path, make_leg_mjcf(params, &ropes));
    std::printf("wrote %s\n", mjcf_path.c_str());
  }
  const auto gait = sc.joint_trajectory();
  const auto disturbance = sc.disturbance_model();
  const BoundedTensionSolver<double> solver(sc.tension_limits());  // default [10, 400] N
  const auto settings = sc.simulation_settings();

  using Gait = decltype(gait);
  RepetitiveLearningController<double, 2, Gait> on_rlc(gait, sc.rlc_gains());
  RepetitiveLearningController<double, 2, Gait> on_mujoco(gait, sc.rlc_gains());
  examples::RunWatch watch;
  const auto ref =
      simulate(LegModel<double>(params), on_rlc, gait, disturbance, settings, nullptr, watch);
  MujocoLegPlant<> plant(params, ropes);
  double peak_tension_n = 0;
  const auto mj = simulate_on_mujoco(plant, on_mujoco, gait, disturbance, solver, settings,
                                     [&](const MujocoSimulationSample<kRopesPerLeg>& s) {
                                       peak_tension_n =
                                           std::max(peak_tension_n, s.tensions_n.maxCoeff());
                                     });

  if (examples::report_run_problems("mujoco_plant", "RLC (rlc plant)", ref, watch)) return 1;
  if (mj.diverged) {
    std::fprintf(stderr, "mujoco_plant: the MuJoCo run diverged (%d MuJoCo warnings)\n",
                 mj.mujoco_warnings);
    return 1;
  }

  std::printf("MuJoCo %s, RK4 at %.0f Hz, the scenario's RLC, bounded tensions\n",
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
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return examples::guarded_main("mujoco_plant", [&] { return run(argc, argv); });
}
