// Your own patient's gait: fits the 8th-order Fourier series of eqs. (1)–(2)
// to a motion-capture CSV (as the paper fitted its gait), reports the fit
// residual and the range-of-motion check, and writes the scenario's
// [trajectory] table — or, with --scenario, a whole scenario file.
//
//   fit_gait --csv FILE --out FILE [--omega-rad-s W] [--scenario BASE] [--max-rms-deg R]
//
// The CSV has a header row naming its columns: `time_s` or `phase` (cycles),
// `hip_deg`, `knee_deg` (knee flexion positive, docs/design.md §2); other
// columns are ignored. Exit 0 on success, 2 on any bad input or failed write.
#include <rlc/rlc.hpp>
#include <rlc/scenario/toml.hpp>

#include "common/cli.hpp"
#include "common/main.hpp"
#include "common/output.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace {

constexpr int kOrder = rlc::kScenarioHarmonics;  // eqs. (1)–(2): 8 harmonics

/// A refused input: one line on stderr, exit code 2 (examples::guarded_main).
struct Failure : rlc::ConfigError {
  using rlc::ConfigError::ConfigError;
};

struct Samples {
  bool phase_column = false;  // true: first column is the phase in cycles
  std::vector<double> x;      // time (s) or phase (cycles)
  std::vector<double> hip_deg, knee_deg;
};

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) {
    const auto b = field.find_first_not_of(" \t\r");
    const auto e = field.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? std::string() : field.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

double parse_number(const std::string& text, const std::string& where) {
  double v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (ec != std::errc() || ptr != end || !std::isfinite(v))
    throw Failure(where + ": '" + text + "' is not a finite number");
  return v;
}

Samples read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Failure("cannot open " + path + ": " + std::strerror(errno));
  std::string line;
  int line_no = 0;
  std::vector<std::string> header;
  while (header.empty() && std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") != std::string::npos) header = split_csv(line);
  }
  if (header.empty()) throw Failure(path + ": empty file (expected a header row)");
  const auto column = [&](const std::string& name) -> std::optional<std::size_t> {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) return std::nullopt;
    return static_cast<std::size_t>(it - header.begin());
  };
  Samples s;
  const auto time_col = column("time_s");
  const auto phase_col = column("phase");
  const auto hip_col = column("hip_deg");
  const auto knee_col = column("knee_deg");
  if (time_col && phase_col) throw Failure(path + ": give time_s or phase, not both");
  if (!time_col && !phase_col) throw Failure(path + ": header has no time_s or phase column");
  if (!hip_col || !knee_col) throw Failure(path + ": header needs hip_deg and knee_deg columns");
  s.phase_column = phase_col.has_value();
  const std::size_t xc = time_col ? *time_col : *phase_col;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto f = split_csv(line);
    const std::string where = path + ":" + std::to_string(line_no);
    if (f.size() != header.size())
      throw Failure(where + ": " + std::to_string(f.size()) + " fields, the header has " +
                    std::to_string(header.size()));
    s.x.push_back(parse_number(f[xc], where + " (" + header[xc] + ")"));
    s.hip_deg.push_back(parse_number(f[*hip_col], where + " (hip_deg)"));
    s.knee_deg.push_back(parse_number(f[*knee_col], where + " (knee_deg)"));
  }
  if (in.bad()) throw Failure("cannot read " + path + ": " + std::strerror(errno));
  return s;
}

/// Largest gap between neighbouring sample phases on the circle, in cycles.
double largest_phase_gap(const std::vector<double>& phase) {
  std::vector<double> p(phase.size());
  std::transform(phase.begin(), phase.end(), p.begin(), [](double x) { return x - std::floor(x); });
  std::sort(p.begin(), p.end());
  double gap = p.front() + 1.0 - p.back();
  for (std::size_t i = 1; i < p.size(); ++i) gap = std::max(gap, p[i] - p[i - 1]);
  return gap;
}

/// The [trajectory] table (with its sub-tables) of the loader's own writer.
std::string trajectory_table(const std::string& toml) {
  std::istringstream in(toml);
  std::string line, out;
  bool inside = false;
  while (std::getline(in, line)) {
    if (line.rfind('[', 0) == 0)
      inside = line.rfind("[trajectory]", 0) == 0 || line.rfind("[trajectory.", 0) == 0;
    if (inside) out += line + "\n";
  }
  return out;
}

int run(int argc, char** argv) {
  rlc::examples::Cli cli("fit_gait",
                         "Fits the 8th-order Fourier gait (paper eqs. 1-2) to a motion-capture "
                         "CSV and writes the scenario's [trajectory] table.");
  auto& app = cli.app();
  std::string csv_path, out_path, base_path;
  double omega_rad_s = rlc::presets::kPaperOmegaRadS<double>;
  double max_rms_deg = 2.0;
  app.add_option("--csv", csv_path,
                 "motion capture: header with time_s or phase, hip_deg, knee_deg")
      ->required();
  app.add_option("--out", out_path, "file to write (the [trajectory] table, or a scenario)")
      ->required();
  // The gait period is 0.5-10 s: slower or faster is not walking.
  app.add_option("--omega-rad-s", omega_rad_s, "gait frequency 2*pi/period")
      ->check(CLI::Range(2 * rlc::kPi<double> / 10.0, 2 * rlc::kPi<double> / 0.5))
      ->capture_default_str();
  app.add_option("--scenario", base_path,
                 "write a whole scenario: this file with its [trajectory] replaced")
      ->check(CLI::ExistingFile);
  app.add_option("--max-rms-deg", max_rms_deg, "refuse a fit whose RMS residual is larger")
      ->check(CLI::Range(0.0, 90.0))
      ->capture_default_str();
  if (const auto code = cli.parse(argc, argv)) return *code;
  rlc::examples::prepare_output_file(out_path);  // before the work, not after it

  const Samples s = read_csv(csv_path);
  const auto n = static_cast<Eigen::Index>(s.x.size());
  const double period_s = 2 * rlc::kPi<double> / omega_rad_s;
  Eigen::VectorXd t_s(n), hip(n), knee(n);
  std::vector<double> phase(s.x.size());
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    t_s[i] = s.phase_column ? s.x[k] * period_s : s.x[k];
    phase[k] = t_s[i] / period_s;
    hip[i] = s.hip_deg[k];
    knee[i] = s.knee_deg[k];
  }
  if (s.x.size() < 2 * kOrder + 1)
    throw Failure(csv_path + ": " + std::to_string(s.x.size()) + " samples, an order-" +
                  std::to_string(kOrder) + " fit needs at least " + std::to_string(2 * kOrder + 1));
  // Half a period of the 8th harmonic: a wider hole leaves it undetermined there.
  const double gap = largest_phase_gap(phase);
  if (gap > 1.0 / (2 * kOrder))
    throw Failure(csv_path + ": the samples leave " + std::to_string(gap) +
                  " of a cycle uncovered (at most 1/16 allowed; check --omega-rad-s)");

  const auto hip_fit = rlc::fit_fourier_series<kOrder, double>(t_s, hip, omega_rad_s);
  const auto knee_fit = rlc::fit_fourier_series<kOrder, double>(t_s, knee, omega_rad_s);
  double max_residual_deg[2] = {0, 0};
  for (Eigen::Index i = 0; i < n; ++i) {
    const double x = omega_rad_s * t_s[i];
    max_residual_deg[0] = std::max(max_residual_deg[0], std::abs(hip[i] - hip_fit.series.value(x)));
    max_residual_deg[1] =
        std::max(max_residual_deg[1], std::abs(knee[i] - knee_fit.series.value(x)));
  }
  std::printf("samples: %zu, omega %.6g rad/s (period %.6g s)\n", s.x.size(), omega_rad_s,
              period_s);
  std::printf("hip residual: rms %.6g deg, max %.6g deg\n", hip_fit.rms_residual,
              max_residual_deg[0]);
  std::printf("knee residual: rms %.6g deg, max %.6g deg\n", knee_fit.rms_residual,
              max_residual_deg[1]);
  for (const auto& [name, rms] :
       {std::pair{"hip", hip_fit.rms_residual}, std::pair{"knee", knee_fit.rms_residual}})
    if (rms > max_rms_deg)
      throw Failure(std::string(name) + " fit residual " + std::to_string(rms) +
                    " deg RMS exceeds --max-rms-deg " + std::to_string(max_rms_deg) +
                    " (wrong --omega-rad-s, or not one periodic gait?)");

  rlc::Scenario scenario =
      base_path.empty() ? rlc::Scenario::builtin_default() : rlc::load_scenario(base_path);
  scenario.trajectory.source = rlc::TrajectorySource::kCoefficients;
  scenario.trajectory.omega_rad_s = omega_rad_s;
  scenario.trajectory.hip_deg = hip_fit.series;
  scenario.trajectory.knee_deg = knee_fit.series;

  const auto rom =
      rlc::check_range_of_motion(scenario.joint_trajectory(), rlc::human_leg_limits<double>());
  const char* joint_name[2] = {"hip", "knee"};
  if (rom.within)
    std::printf("range of motion (hip -30..120 deg, knee 0..120 deg): inside, margin %.4g deg\n",
                rlc::rad_to_deg(rom.min_margin_rad));
  else
    std::printf(
        "range of motion (hip -30..120 deg, knee 0..120 deg): %s reaches %.4g deg at "
        "phase %.3f (limit %.4g deg)\n",
        joint_name[rom.worst.joint], rlc::rad_to_deg(rom.worst.value_rad), rom.worst.phase,
        rlc::rad_to_deg(rom.worst.limit_rad));
  // The scenario's own checks, including the supervisor's range of motion
  // with its tolerance: a file it would refuse is not written.
  try {
    scenario.validate();
  } catch (const rlc::ConfigError& e) {
    std::string why = e.what();  // one line: a scenario error may span several
    std::replace(why.begin(), why.end(), '\n', ' ');
    throw Failure("the fitted gait is refused by the scenario: " + why);
  }
  std::printf("supervisor range-of-motion check (safety.* limits): passed\n");

  const std::string full = rlc::to_toml(scenario);
  std::ostringstream text;
  text << "# Gait fitted by fit_gait from " << csv_path << " (" << s.x.size()
       << " samples): residual RMS hip " << hip_fit.rms_residual << " deg, knee "
       << knee_fit.rms_residual << " deg.\n";
  if (base_path.empty())
    text << "# Replace the [trajectory] table of a scenario file with the lines below.\n"
         << trajectory_table(full);
  else
    text << "# The scenario " << base_path << " with this [trajectory].\n" << full;
  rlc::examples::write_file(out_path, text.str());
  std::printf("wrote %s\n", out_path.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return rlc::examples::guarded_main("fit_gait", [&] { return run(argc, argv); });
}
