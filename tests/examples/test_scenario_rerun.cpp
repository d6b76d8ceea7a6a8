// Scenario files end to end: a run is repeated from the scenario its
// summary.json recorded, and the shipped default.toml gives exactly the
// built-in default's results. The reference runs are the ctest
// fixtures of CMakeLists.txt (examples.paper_reproduction.default / .paper,
// examples.patient_sweep); this test runs the examples again itself.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

using nlohmann::json;
const std::string kRuns = RLC_EXAMPLE_RUNS;
const std::string kPaperReproduction = RLC_PAPER_REPRODUCTION;
const std::string kPatientSweep = RLC_PATIENT_SWEEP;
const std::string kPlcLoop = RLC_PLC_LOOP;
const std::string kScenarios = RLC_SCENARIO_DIR;

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << "missing " << path;
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

json load(const std::string& path) {
  return json::parse(read_text(path));
}

/// Runs a command line through the shell; returns its exit status.
int run(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string quoted(const std::string& s) {
  return "'" + s + "'";
}

int reproduce(const std::string& args, const std::string& out) {
  return run(quoted(kPaperReproduction) + " " + args + " --out " + quoted(out) + " > /dev/null");
}

/// The per-cycle numbers of both controllers, and the trace, are identical.
void expect_same_run(const std::string& a, const std::string& b) {
  const json sa = load(a + "/summary.json"), sb = load(b + "/summary.json");
  ASSERT_EQ(sa["controllers"]["rlc"]["cycles"].size(), sb["controllers"]["rlc"]["cycles"].size());
  EXPECT_TRUE(sa["controllers"] == sb["controllers"]) << a << " vs " << b;
  EXPECT_TRUE(sa["parameters"]["rlc"] == sb["parameters"]["rlc"]);
  EXPECT_TRUE(sa["parameters"]["leg"] == sb["parameters"]["leg"]);
  EXPECT_EQ(read_text(a + "/trace.csv"), read_text(b + "/trace.csv"));
  EXPECT_EQ(read_text(a + "/cycles.csv"), read_text(b + "/cycles.csv"));
}

/// Re-runs `run_dir` from the scenario text in its summary.json (no flags).
void rerun_from_summary(const std::string& run_dir, const std::string& name) {
  const json s = load(run_dir + "/summary.json");
  ASSERT_TRUE(s.contains("scenario")) << run_dir;
  const std::string text = s["scenario"]["toml"].get<std::string>();
  EXPECT_EQ(text, read_text(run_dir + "/scenario.toml"));
  const std::string dir = kRuns + "/rerun_" + name;
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/from_summary.toml";
  std::ofstream(file) << text;
  ASSERT_EQ(reproduce("--scenario " + quoted(file), dir + "/out"), 0);
  expect_same_run(run_dir, dir + "/out");
  // The re-run records the same scenario except where it wrote to.
  const json again = load(dir + "/out/summary.json");
  EXPECT_EQ(again["scenario"]["source"], file);
}

TEST(ScenarioRerun, DefaultRunRepeatsExactlyFromItsSummary) {
  rerun_from_summary(kRuns + "/default", "default");
}

TEST(ScenarioRerun, PaperPresetRunRepeatsExactlyFromItsSummaryWithoutTheFlag) {
  // The original used --preset paper; the recorded scenario carries the gains.
  const json s = load(kRuns + "/paper/summary.json");
  EXPECT_NE(s["scenario"]["toml"].get<std::string>().find("robust = \"sgn\""), std::string::npos);
  rerun_from_summary(kRuns + "/paper", "paper");
}

TEST(ScenarioRerun, DefaultTomlGivesExactlyTheBuiltinDefaultResults) {
  const std::string dir = kRuns + "/scenario_default";
  ASSERT_EQ(reproduce("--scenario " + quoted(kScenarios + "/default.toml"), dir), 0);
  expect_same_run(kRuns + "/default", dir);
}

TEST(ScenarioRerun, FlagsOverrideTheFile) {
  // Table 2 from the file, 3 cycles from the flag: the first 3 cycles of the
  // 20-cycle --preset paper run (same start, deterministic).
  const std::string dir = kRuns + "/scenario_paper_3";
  ASSERT_EQ(
      reproduce("--scenario " + quoted(kScenarios + "/paper_table2.toml") + " --cycles 3", dir), 0);
  const json short_run = load(dir + "/summary.json"), full = load(kRuns + "/paper/summary.json");
  for (const char* c : {"pd", "rlc"}) {
    const auto& cycles = short_run["controllers"][c]["cycles"];
    ASSERT_EQ(cycles.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k)
      EXPECT_TRUE(cycles[k] == full["controllers"][c]["cycles"][k]) << c << " cycle " << k;
  }
  EXPECT_EQ(short_run["parameters"]["rlc"]["theta"].get<double>(), 5.0);
  EXPECT_NE(short_run["scenario"]["toml"].get<std::string>().find("cycles = 3"), std::string::npos);
}

TEST(ScenarioRerun, PatientSweepWithDefaultTomlMatchesTheBuiltin) {
  const std::string out = kRuns + "/sweep_scenario_default.json";
  ASSERT_EQ(run(quoted(kPatientSweep) + " --json --scenario " +
                quoted(kScenarios + "/default.toml") + " > " + quoted(out)),
            0);
  const json a = load(out), b = load(kRuns + "/sweep.json");
  EXPECT_TRUE(a["patients"] == b["patients"]);
  EXPECT_TRUE(a["rlc"] == b["rlc"]);
}

TEST(ScenarioRerun, PlcLoopWithDefaultTomlMatchesTheBuiltin) {
  const std::string a = kRuns + "/plc_loop_builtin.json", b = kRuns + "/plc_loop_scenario.json";
  ASSERT_EQ(run(quoted(kPlcLoop) + " --cycles 2 --json > " + quoted(a)), 0);
  ASSERT_EQ(run(quoted(kPlcLoop) + " --cycles 2 --json --scenario " +
                quoted(kScenarios + "/default.toml") + " > " + quoted(b)),
            0);
  const json ja = load(a), jb = load(b);
  EXPECT_TRUE(ja["cycles"] == jb["cycles"]);
  EXPECT_TRUE(ja["tension_n"] == jb["tension_n"]);
  EXPECT_EQ(ja["statistics"]["periods"], jb["statistics"]["periods"]);
  // The scenario's controller.type selects the controller: PD differs from RLC.
  const std::string pd_file = kRuns + "/plc_loop_pd.toml", c = kRuns + "/plc_loop_pd.json";
  std::string text = read_text(kScenarios + "/default.toml");
  const std::size_t at = text.find("type = \"rlc\"");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 12, "type = \"pd\" ");
  std::ofstream(pd_file) << text;
  // The PD baseline overshoots the knee's full extension by more than the
  // supervisor's 5° margin (paper: PD errors up to ~11°): the session stops it
  // with a position-limit fault, exit 1, the report still printed.
  ASSERT_EQ(run(quoted(kPlcLoop) + " --cycles 2 --json --scenario " + quoted(pd_file) + " > " +
                quoted(c) + " 2>/dev/null"),
            1);
  const json jc = load(c);
  EXPECT_EQ(jc["controller"], "pd");
  EXPECT_EQ(jc["state"], "fault");
  EXPECT_EQ(jc["fault"]["reason"], "position_limit");
  EXPECT_FALSE(jc["cycles"] == ja["cycles"]);
  // The registered computed-torque controller runs the same way (exit 0: no
  // safe output); it has the exact leg model but does not learn D, so it
  // tracks differently from both.
  const std::string ct_file = kRuns + "/plc_loop_ct.toml", d = kRuns + "/plc_loop_ct.json";
  text = read_text(kScenarios + "/default.toml");
  text.replace(text.find("type = \"rlc\""), 12, "type = \"computed_torque\"");
  std::ofstream(ct_file) << text;
  ASSERT_EQ(run(quoted(kPlcLoop) + " --cycles 2 --json --scenario " + quoted(ct_file) + " > " +
                quoted(d)),
            0);
  const json jd = load(d);
  EXPECT_EQ(jd["controller"], "computed_torque");
  EXPECT_EQ(jd["state"], "done");
  EXPECT_TRUE(jd["fault"].is_null());
  ASSERT_GE(jd["cycles"].size(), 2u);
  for (const auto& cyc : jd["cycles"])
    for (const auto& rms : cyc["pos_rms_rad"]) {
      EXPECT_GT(rms.get<double>(), 0.0);
      EXPECT_LT(rms.get<double>(), 0.1);  // well inside the 0.5 rad fault limit
    }
  EXPECT_FALSE(jd["cycles"] == ja["cycles"]);
  EXPECT_FALSE(jd["cycles"] == jc["cycles"]);
}

TEST(ScenarioRerun, BadScenarioFileIsRefusedWithItsLocation) {
  const std::string dir = kRuns + "/bad_scenario";
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/bad.toml";
  std::ofstream(file) << "format_version = 1\n[patient]\nheight_m = 1.75\nmass_kg = -70.0\n";
  const std::string err = dir + "/stderr.txt";
  EXPECT_EQ(run(quoted(kPaperReproduction) + " --scenario " + quoted(file) + " --out " +
                quoted(dir + "/out") + " > /dev/null 2> " + quoted(err)),
            2);
  const std::string message = read_text(err);
  EXPECT_NE(message.find(file + ":4:11: patient.mass_kg = -70: must lie in [20, 200]"),
            std::string::npos)
      << message;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out/summary.json"));
}

}  // namespace
