// The gait of a scenario (default: the paper's, eqs. 1–2): prints one cycle,
// checks it against the human range of motion and writes gait.csv for
// plotting (columns: phase in [0, 1], time in s, hip and knee angles in deg,
// their velocities in deg/s).
#include <rlc/rlc.hpp>

#include "common/cli.hpp"
#include "common/main.hpp"
#include "common/output.hpp"
#include "common/scenario_flags.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace {

int run(int argc, char** argv) {
  rlc::examples::Cli cli("gait_trajectory", "one gait cycle of a scenario, written to gait.csv");
  auto& app = cli.app();
  rlc::examples::ScenarioOptions scenario_options(app, /*with_preset=*/false,
                                                  rlc::examples::ScenarioLegs::kEither);
  std::string out_flag;
  std::int64_t samples = 300;
  const auto* out_opt =
      app.add_option("--out", out_flag, "output folder (default: the scenario's, built-in out)");
  // 10^6 rows (~60 MB) is far more than any plot needs; the bound keeps a typo
  // from filling the disk.
  app.add_option("--samples", samples, "samples over one gait cycle (default 300)")
      ->check(rlc::examples::in_range<std::int64_t>(2, 1'000'000));
  if (const auto code = cli.parse(argc, argv)) return *code;

  rlc::Scenario sc = scenario_options.load().scenario;
  rlc::examples::override_from(out_opt, out_flag, sc.simulation.output_dir);
  if (scenario_options.validate_only()) return rlc::examples::print_resolved(sc);
  const std::string out_dir = sc.simulation.output_dir;
  rlc::examples::prepare_output_dir(out_dir);
  sc.validate();

  const auto gait = sc.joint_trajectory();
  std::printf("gait: omega = %.3f rad/s, period = %.4f s\n", gait.omega_rad_s(), gait.period_s());

  const auto rom = rlc::check_range_of_motion(gait, rlc::human_leg_limits<double>());
  if (rom.within) {
    std::printf("range of motion: inside, margin %.3f deg\n", rlc::rad_to_deg(rom.min_margin_rad));
  } else {
    std::printf("range of motion: joint %d reaches %.3f deg at phase %.3f (limit %.1f deg)\n",
                rom.worst.joint, rlc::rad_to_deg(rom.worst.value_rad), rom.worst.phase,
                rlc::rad_to_deg(rom.worst.limit_rad));
  }

  rlc::examples::AtomicFile file(std::filesystem::path(out_dir) / "gait.csv");
  auto& csv = file.stream();
  csv << "phase,time_s,hip_deg,knee_deg,hip_vel_deg_s,knee_vel_deg_s\n";
  std::printf("%8s %10s %10s\n", "phase", "hip[deg]", "knee[deg]");
  const std::int64_t every = samples / 10 > 0 ? samples / 10 : 1;
  for (std::int64_t k = 0; k <= samples; ++k) {
    const double phase = static_cast<double>(k) / static_cast<double>(samples);
    const auto p = gait.at_phase(phase);
    csv << phase << ',' << phase * gait.period_s() << ',' << rlc::rad_to_deg(p.position[0]) << ','
        << rlc::rad_to_deg(p.position[1]) << ',' << rlc::rad_to_deg(p.velocity[0]) << ','
        << rlc::rad_to_deg(p.velocity[1]) << '\n';
    if (k % every == 0)
      std::printf("%8.3f %10.3f %10.3f\n", phase, rlc::rad_to_deg(p.position[0]),
                  rlc::rad_to_deg(p.position[1]));
  }
  rlc::examples::publish_all({&file});
  std::printf("wrote %s\n", file.path().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return rlc::examples::guarded_main("gait_trajectory", [&] { return run(argc, argv); });
}
