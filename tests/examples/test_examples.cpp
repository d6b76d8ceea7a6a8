// Acceptance properties of the paper reproduction (the main job) on
// the files the examples wrote. The runs are ctest fixtures (CMakeLists.txt).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <numbers>
#include <string>

namespace {

using nlohmann::json;
const std::string kRuns = RLC_EXAMPLE_RUNS;
constexpr double kDeg = std::numbers::pi / 180.0;

json load(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "missing " << path;
  return json::parse(in);
}

double pos_rms(const json& summary, const char* controller, int cycle, int joint) {
  return summary["controllers"][controller]["cycles"][cycle - 1]["pos_rms_rad"][joint]
      .get<double>();
}

TEST(PaperReproduction, SummaryHasOneEntryPerCycleWithEveryMetric) {
  const json s = load(kRuns + "/default/summary.json");
  EXPECT_NEAR(s["period_s"].get<double>(), 2 * std::numbers::pi / 2.094, 1e-9);
  for (const char* c : {"pd", "rlc"}) {
    const auto& cycles = s["controllers"][c]["cycles"];
    ASSERT_EQ(cycles.size(), 20u) << c;
    for (const auto& m : cycles)
      for (const char* key : {"pos_rms_rad", "vel_rms_rad_s", "pos_max_rad", "torque_peak_nm"}) {
        ASSERT_EQ(m[key].size(), 2u) << c << " " << key;
        EXPECT_TRUE(std::isfinite(m[key][0].get<double>()) && m[key][0].get<double>() >= 0);
      }
  }
  // The parameters block records what was used.
  EXPECT_EQ(s["parameters"]["preset"], "default");
  EXPECT_DOUBLE_EQ(s["parameters"]["patient"]["mass_kg"].get<double>(), 70.0);
  EXPECT_DOUBLE_EQ(s["parameters"]["simulation"]["dt_s"].get<double>(), 0.001);
}

TEST(PaperReproduction, DefaultPresetPdIsFlatAndRlcLearns) {
  const json s = load(kRuns + "/default/summary.json");
  for (int j = 0; j < 2; ++j) {
    const double pd5 = pos_rms(s, "pd", 5, j), pd20 = pos_rms(s, "pd", 20, j);
    const double rlc20 = pos_rms(s, "rlc", 20, j);
    EXPECT_NEAR(pd20 / pd5, 1.0, 0.05) << "joint " << j;
    EXPECT_LE(rlc20, 0.05 * pd20) << "joint " << j;
    EXPECT_LT(rlc20, 0.1 * kDeg) << "joint " << j;
  }
}

TEST(PaperReproduction, PaperPresetFallsEveryCycleAfterTheThird) {
  const json s = load(kRuns + "/paper/summary.json");
  EXPECT_EQ(s["parameters"]["rlc"]["theta"].get<double>(), 5.0);
  EXPECT_EQ(s["parameters"]["rlc"]["basis_size"].get<int>(), 20);
  for (int j = 0; j < 2; ++j)
    for (int c = 3; c < 20; ++c)
      EXPECT_LT(pos_rms(s, "rlc", c + 1, j), pos_rms(s, "rlc", c, j))
          << "joint " << j << " cycle " << c;
}

TEST(PaperReproduction, TraceCoversEveryPeriodOfBothControllers) {
  std::ifstream in(kRuns + "/default/trace.csv");
  std::string header, line;
  ASSERT_TRUE(std::getline(in, header));
  EXPECT_EQ(header.rfind("time_s,hip_des_rad,knee_des_rad", 0), 0u);
  int rows = 0;
  double last_time = -1;
  while (std::getline(in, line)) {
    ++rows;
    last_time = std::stod(line.substr(0, line.find(',')));
  }
  // 20 cycles of T = 3.0006 s at 1 kHz.
  EXPECT_NEAR(rows, 20 * 3000.6, 2);
  EXPECT_NEAR(last_time, 20 * 2 * std::numbers::pi / 2.094, 2e-3);
}

TEST(PatientSweep, RlcBeatsPdTenfoldForEveryPatientWithOneSetOfGains) {
  const json s = load(kRuns + "/sweep.json");
  ASSERT_EQ(s["patients"].size(), 9u);
  for (const auto& p : s["patients"]) {
    const double h = p["height_m"], m = p["mass_kg"];
    EXPECT_GE(h, 1.6);
    EXPECT_LE(h, 1.9);
    EXPECT_GE(m, 35.0);
    EXPECT_LE(m, 80.0);
    for (int j = 0; j < 2; ++j)
      EXPECT_LE(p["rlc_pos_rms_rad"][j].get<double>(), 0.1 * p["pd_pos_rms_rad"][j].get<double>())
          << h << " m, " << m << " kg, joint " << j;
  }
}

TEST(RopeTensions, DefaultScenarioIsFeasibleWithinBoundsAndExact) {
  const json s = load(kRuns + "/ropes.json");
  ASSERT_EQ(s.size(), 12u) << s.dump();  // exactly the documented keys
  EXPECT_EQ(s["solver"].get<std::string>(), "bounded");
  EXPECT_EQ(s["other_solver"]["solver"].get<std::string>(), "closed_form");
  // The built-in default's reference tension (50 N, README "Ropes"), every rope.
  ASSERT_EQ(s["t_ref_n"].size(), 6u);
  for (const auto& t : s["t_ref_n"]) EXPECT_DOUBLE_EQ(t.get<double>(), 50.0);
  EXPECT_DOUBLE_EQ(s["not_exact_share"].get<double>(), 0.0);
  EXPECT_TRUE(s["feasible"].get<bool>());
  EXPECT_DOUBLE_EQ(s["t_min_n"].get<double>(), 10.0);
  EXPECT_DOUBLE_EQ(s["t_max_n"].get<double>(), 400.0);
  EXPECT_GE(s["min_tension_n"].get<double>(), s["t_min_n"].get<double>());
  EXPECT_LE(s["max_tension_n"].get<double>(), s["t_max_n"].get<double>());
  EXPECT_LE(s["residual_max_nm"].get<double>(), 1e-6);
  // The paper's pseudo-inverse asks some rope to push over the cycle.
  EXPECT_LT(s["pinv_min_n"].get<double>(), 0.0);
}

}  // namespace
