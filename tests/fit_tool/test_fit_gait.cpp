// fit_gait end to end: CSVs sampled from the paper's gait (eqs. 1–2, the
// known answer) with and without Gaussian noise; the recovered coefficients
// and residuals against that answer and against least-squares statistics; the
// written table loaded back by the scenario loader; every refusal → exit 2,
// one line on stderr, no file written.
#include <rlc/rlc.hpp>
#include <rlc/scenario/toml.hpp>

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
using rlc::FourierSeries;
constexpr int kOrder = 8;
using Series = FourierSeries<double, kOrder>;

struct ToolRun {
  int exit_code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path run_dir(const std::string& name) {
  const fs::path d = fs::path(RLC_FIT_RUNS) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

ToolRun run_fit(const fs::path& dir, const std::string& args) {
  const std::string cmd = std::string(RLC_FIT_GAIT) + " " + args + " >" +
                          (dir / "stdout").string() + " 2>" + (dir / "stderr").string();
  const int status = std::system(cmd.c_str());
  ToolRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(dir / "stdout");
  r.err = slurp(dir / "stderr");
  return r;
}

/// Samples gait (degrees) at x_i (time in s, or phase in cycles) with noise σ.
struct Csv {
  std::vector<double> t_s, hip_deg, knee_deg;
};

Csv sample(int n, double step, bool phase_column, double sigma_deg, const fs::path& path,
           const std::function<double(int, double)>& offset = {}) {
  const Series hip = rlc::presets::paper_hip_deg<double>();
  const Series knee = rlc::presets::paper_knee_deg<double>();
  const double omega = rlc::presets::kPaperOmegaRadS<double>;
  const double period = 2 * rlc::kPi<double> / omega;
  std::mt19937 rng(20231);
  std::normal_distribution<double> noise(0.0, sigma_deg > 0 ? sigma_deg : 1.0);
  Csv c;
  std::FILE* f = std::fopen(path.c_str(), "w");
  std::fprintf(f, phase_column ? "phase,knee_deg,hip_deg\n" : "time_s,hip_deg,knee_deg\n");
  for (int i = 0; i < n; ++i) {
    const double x = i * step;
    const double t = phase_column ? x * period : x;
    double h = hip.value(omega * t), k = knee.value(omega * t);
    if (sigma_deg > 0) {
      h += noise(rng);
      k += noise(rng);
    }
    if (offset) k += offset(1, x), h += offset(0, x);
    c.t_s.push_back(t);
    c.hip_deg.push_back(h);
    c.knee_deg.push_back(k);
    if (phase_column)
      std::fprintf(f, "%.17g, %.17g, %.17g\n", x, k, h);
    else
      std::fprintf(f, "%.17g,%.17g,%.17g\n", x, h, k);
  }
  std::fclose(f);
  return c;
}

/// "<joint> residual: rms R deg, max M deg" from fit_gait's stdout.
std::pair<double, double> residual(const std::string& out, const std::string& joint) {
  const auto at = out.find(joint + " residual: rms ");
  EXPECT_NE(at, std::string::npos) << out;
  if (at == std::string::npos) return {NAN, NAN};
  double rms = NAN, max = NAN;
  std::sscanf(out.c_str() + at + joint.size(), " residual: rms %lf deg, max %lf deg", &rms, &max);
  return {rms, max};
}

/// What the user does with the table: default.toml with its [trajectory]
/// table (and sub-tables) replaced by the written one, through the loader.
rlc::Scenario load_table(const fs::path& path) {
  std::istringstream in(slurp(fs::path(RLC_SCENARIO_DIR) / "default.toml"));
  std::string line, text;
  bool trajectory = false;
  while (std::getline(in, line)) {
    if (line.rfind('[', 0) == 0) trajectory = line.rfind("[trajectory", 0) == 0;
    if (!trajectory) text += line + "\n";
  }
  return rlc::parse_scenario(text + slurp(path), path.string());
}

void expect_coefficients_near(const Series& got, const Series& want, double tol_a0, double tol_ab,
                              const char* joint) {
  EXPECT_NEAR(got.a0, want.a0, tol_a0) << joint << " a0";
  for (int n = 0; n < kOrder; ++n) {
    const auto k = static_cast<std::size_t>(n);
    EXPECT_NEAR(got.a[k], want.a[k], tol_ab) << joint << " a" << n + 1;
    EXPECT_NEAR(got.b[k], want.b[k], tol_ab) << joint << " b" << n + 1;
  }
}

TEST(FitGait, NoisyTimeSeriesRecoversThePaperGaitWithinItsStatistics) {
  const auto dir = run_dir("noisy");
  // 3000 samples, 3 ms apart: 9 s, three gait cycles; σ = 0.2° sensor noise.
  constexpr int kN = 3000;
  constexpr double kSigma = 0.2;
  const Csv csv = sample(kN, 0.003, false, kSigma, dir / "gait.csv");
  const ToolRun r = run_fit(
      dir, "--csv " + (dir / "gait.csv").string() + " --out " + (dir / "trajectory.toml").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;

  // Least squares on near-uniform phases: a0 has std σ/√n, a_n and b_n σ√(2/n);
  // 5 std per coefficient. The RMS residual of n−17 free Gaussian residuals is
  // σ√((n−17)/n) with relative std 1/√(2n) ≈ 1.3 %: ±10 % is ~8 std. The
  // largest |noise| of 3000 samples is ~3.4σ; 5σ bounds it.
  const double n = kN;
  const auto table = load_table(dir / "trajectory.toml");
  ASSERT_EQ(table.trajectory.source, rlc::TrajectorySource::kCoefficients);
  EXPECT_EQ(table.trajectory.omega_rad_s, rlc::presets::kPaperOmegaRadS<double>);
  expect_coefficients_near(table.trajectory.hip_deg, rlc::presets::paper_hip_deg<double>(),
                           5 * kSigma / std::sqrt(n), 5 * kSigma * std::sqrt(2 / n), "hip");
  expect_coefficients_near(table.trajectory.knee_deg, rlc::presets::paper_knee_deg<double>(),
                           5 * kSigma / std::sqrt(n), 5 * kSigma * std::sqrt(2 / n), "knee");
  for (const char* joint : {"hip", "knee"}) {
    const auto [rms, max] = residual(r.out, joint);
    EXPECT_NEAR(rms, kSigma * std::sqrt((n - 17) / n), 0.1 * kSigma) << joint;
    EXPECT_GT(max, 2 * kSigma) << joint;  // 3000 Gaussian samples reach 2σ surely
    EXPECT_LT(max, 5 * kSigma) << joint;
  }

  // The table loads back to exactly the least-squares fit of the same samples.
  const Eigen::Map<const Eigen::VectorXd> t(csv.t_s.data(), kN);
  const Eigen::Map<const Eigen::VectorXd> hip(csv.hip_deg.data(), kN);
  const Eigen::Map<const Eigen::VectorXd> knee(csv.knee_deg.data(), kN);
  const double omega = rlc::presets::kPaperOmegaRadS<double>;
  const auto hip_fit = rlc::fit_fourier_series<kOrder, double>(t, hip, omega);
  const auto knee_fit = rlc::fit_fourier_series<kOrder, double>(t, knee, omega);
  expect_coefficients_near(table.trajectory.hip_deg, hip_fit.series, 1e-9, 1e-9, "hip");
  expect_coefficients_near(table.trajectory.knee_deg, knee_fit.series, 1e-9, 1e-9, "knee");
  const auto loaded = table.joint_trajectory();
  for (int k = 0; k < 50; ++k) {
    const double phase = k / 50.0;
    const auto q = loaded.at_phase(phase).position;
    const double x = 2 * rlc::kPi<double> * phase;
    EXPECT_NEAR(q[0], rlc::deg_to_rad(hip_fit.series.value(x)), 1e-10);
    EXPECT_NEAR(q[1], rlc::deg_to_rad(knee_fit.series.value(x)), 1e-10);
  }
  // The report names the knee's hyperextension at the fitted series' minimum,
  // found here by dense sampling of the least-squares fit.
  double knee_min = 1e9, knee_min_phase = 0;
  for (int k = 0; k < 100000; ++k) {
    const double phase = k / 100000.0;
    const double v = knee_fit.series.value(2 * rlc::kPi<double> * phase);
    if (v < knee_min) {
      knee_min = v;
      knee_min_phase = phase;
    }
  }
  ASSERT_LT(knee_min, 0.0) << "the paper's gait slightly hyperextends the knee";
  const std::string needle = "range of motion (hip -30..120 deg, knee 0..120 deg): knee reaches ";
  const auto at = r.out.find(needle);
  ASSERT_NE(at, std::string::npos) << r.out;
  double reported = 0, reported_phase = 0;
  ASSERT_EQ(std::sscanf(r.out.c_str() + at + needle.size(), "%lf deg at phase %lf", &reported,
                        &reported_phase),
            2)
      << r.out;
  EXPECT_NEAR(reported, knee_min, 1e-3 * std::abs(knee_min) + 1e-6);  // %.4g
  EXPECT_NEAR(reported_phase, knee_min_phase, 2e-3);
  EXPECT_NE(r.out.find("wrote "), std::string::npos);
}

TEST(FitGait, ExactPhaseSamplesGiveThePaperCoefficientsAndAWholeScenario) {
  const auto dir = run_dir("exact");
  // One cycle, 100 phases, columns in another order, no noise.
  sample(100, 0.01, true, 0.0, dir / "gait.csv");
  const fs::path base = fs::path(RLC_SCENARIO_DIR) / "paper_table2.toml";
  const ToolRun r =
      run_fit(dir, "--csv " + (dir / "gait.csv").string() + " --out " +
                       (dir / "scenario.toml").string() + " --scenario " + base.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = rlc::load_scenario(dir / "scenario.toml");
  expect_coefficients_near(s.trajectory.hip_deg, rlc::presets::paper_hip_deg<double>(), 1e-9, 1e-9,
                           "hip");
  expect_coefficients_near(s.trajectory.knee_deg, rlc::presets::paper_knee_deg<double>(), 1e-9,
                           1e-9, "knee");
  for (const char* joint : {"hip", "knee"}) {
    const auto [rms, max] = residual(r.out, joint);
    EXPECT_LT(rms, 1e-9) << joint;
    EXPECT_LT(max, 1e-9) << joint;
  }
  // Everything else is the base scenario's: the paper's N = 20, not the default 100.
  const auto paper = rlc::load_scenario(base);
  EXPECT_EQ(s.controller.rlc.basis_size, paper.controller.rlc.basis_size);
  EXPECT_EQ(s.controller.rlc.basis_size, 20);
  EXPECT_EQ(s.description, paper.description);
}

TEST(FitGait, HelpGoesToStdoutWithExitZero) {
  const auto dir = run_dir("help");
  const ToolRun r = run_fit(dir, "--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--csv"), std::string::npos);
  EXPECT_TRUE(r.err.empty()) << r.err;
}

/// Exit 2, exactly one line on stderr containing `needle`, no file written.
void expect_refused(const fs::path& dir, const std::string& args, const std::string& needle) {
  const ToolRun r = run_fit(dir, args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.out;
  EXPECT_NE(r.err.find(needle), std::string::npos) << args << ": " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  for (const auto& e : fs::directory_iterator(dir)) {
    const auto name = e.path().filename().string();
    EXPECT_TRUE(name == "stdout" || name == "stderr" || name == "gait.csv") << "left " << name;
  }
}

TEST(FitGait, RefusesBadInputAndFailedWritesLeavingNoFile) {
  const auto dir = run_dir("refused");
  const std::string csv = (dir / "gait.csv").string();
  const std::string out = " --out " + (dir / "t.toml").string();

  sample(3000, 0.003, false, 0.0, dir / "gait.csv");
  expect_refused(dir, "--csv " + csv + " --out /proc/rlc-no-such-dir/t.toml", "/proc/rlc-no-such");
  expect_refused(dir, "--csv " + csv, "--out");
  expect_refused(dir, "--csv " + (dir / "missing.csv").string() + out, "missing.csv");
  // The wrong gait frequency: the data are not periodic at it.
  expect_refused(dir, "--csv " + csv + out + " --omega-rad-s 2.2", "--max-rms-deg");
  expect_refused(dir, "--csv " + csv + out + " --omega-rad-s 100", "omega");
  expect_refused(dir, "--csv " + csv + out + " --omega-rad-s 2x", "omega");

  // Half a cycle only: phases 0–0.5 leave half the circle uncovered.
  sample(50, 0.01, true, 0.0, dir / "gait.csv");
  expect_refused(dir, "--csv " + csv + out, "uncovered");
  // 16 samples: fewer than the 17 coefficients.
  sample(16, 1.0 / 16, true, 0.0, dir / "gait.csv");
  expect_refused(dir, "--csv " + csv + out, "at least 17");
  // The knee 5° into hyperextension over part of the cycle: the scenario's
  // range-of-motion check refuses it, so no file the loader would refuse.
  sample(200, 0.005, true, 0.0, dir / "gait.csv",
         [](int joint, double) { return joint == 1 ? -5.0 : 0.0; });
  expect_refused(dir, "--csv " + csv + out, "trajectory");

  std::ofstream(dir / "gait.csv") << "time_s,hip_deg,knee_deg\n0,1,2\n0.1,1.5x,2\n";
  expect_refused(dir, "--csv " + csv + out, ":3 (hip_deg)");
  std::ofstream(dir / "gait.csv") << "time_s,hip_deg,knee_deg\n0,1\n";
  expect_refused(dir, "--csv " + csv + out, ":2: 2 fields");
  std::ofstream(dir / "gait.csv") << "time_s,hip_deg\n0,1\n";
  expect_refused(dir, "--csv " + csv + out, "knee_deg");
  std::ofstream(dir / "gait.csv") << "time_s,hip_deg,knee_deg\n0,nan,1\n";
  expect_refused(dir, "--csv " + csv + out, "finite");
  std::ofstream(dir / "gait.csv") << "";
  expect_refused(dir, "--csv " + csv + out, "empty");
}

}  // namespace
