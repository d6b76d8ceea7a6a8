// The paper's gait (eqs. 1–2): prints one cycle, checks it against the human
// range of motion and writes gait.csv for plotting.
//
//   gait_trajectory [--out DIR] [--samples N]
#include <rlc/rlc.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

int main(int argc, char** argv) {
  std::string out_dir = "out";
  int samples = 300;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--out" && i + 1 < argc) {
      out_dir = argv[++i];
    } else if (arg == "--samples" && i + 1 < argc) {
      samples = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: gait_trajectory [--out DIR] [--samples N]\n");
      return 2;
    }
  }
  if (samples < 2) {
    std::fprintf(stderr, "gait_trajectory: --samples must be >= 2\n");
    return 2;
  }

  const auto gait = rlc::presets::paper_gait<double>();
  std::printf("paper gait: omega = %.3f rad/s, period = %.4f s\n", gait.omega_rad_s(),
              gait.period_s());

  const auto rom = rlc::check_range_of_motion(gait, rlc::human_leg_limits<double>());
  if (rom.within) {
    std::printf("range of motion: inside, margin %.3f deg\n", rlc::rad_to_deg(rom.min_margin_rad));
  } else {
    std::printf("range of motion: joint %d reaches %.3f deg at phase %.3f (limit %.1f deg)\n",
                rom.worst.joint, rlc::rad_to_deg(rom.worst.value_rad), rom.worst.phase,
                rlc::rad_to_deg(rom.worst.limit_rad));
  }

  std::filesystem::create_directories(out_dir);
  std::ofstream csv(out_dir + "/gait.csv");
  csv << "phase,time_s,hip_deg,knee_deg,hip_vel_deg_s,knee_vel_deg_s\n";
  std::printf("%8s %10s %10s\n", "phase", "hip[deg]", "knee[deg]");
  for (int k = 0; k <= samples; ++k) {
    const double phase = static_cast<double>(k) / samples;
    const auto p = gait.at_phase(phase);
    csv << phase << ',' << phase * gait.period_s() << ',' << rlc::rad_to_deg(p.position[0]) << ','
        << rlc::rad_to_deg(p.position[1]) << ',' << rlc::rad_to_deg(p.velocity[0]) << ','
        << rlc::rad_to_deg(p.velocity[1]) << '\n';
    if (k % (samples / 10 > 0 ? samples / 10 : 1) == 0)
      std::printf("%8.3f %10.3f %10.3f\n", phase, rlc::rad_to_deg(p.position[0]),
                  rlc::rad_to_deg(p.position[1]));
  }
  std::printf("wrote %s/gait.csv\n", out_dir.c_str());
  return 0;
}
