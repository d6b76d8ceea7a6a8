// End-to-end: run `plc_loop --cycles 3 --json` as a user would and check its
// JSON against the bounds and against the direct simulation (simulate(), no
// PLC, no ropes, no bytes), computed here independently.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <rlc/control/control.hpp>
#include <rlc/model/model.hpp>
#include <rlc/sim/closed_loop.hpp>
#include <rlc/trajectory/trajectory.hpp>

#include <cmath>
#include <cstdio>
#include <string>

namespace {

using nlohmann::json;

std::string run(const std::string& args, int& exit_code) {
  const std::string cmd = std::string(RLC_PLC_LOOP_EXE) + " " + args;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return {};
  std::string out;
  char buf[4096];
  while (const std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = pclose(p);
  exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

TEST(PlcLoopExample, JsonOfThreeCyclesMatchesDirectSimulation) {
  int code = -1;
  const std::string text = run("--cycles 3 --json", code);
  ASSERT_EQ(code, 0) << text;
  const json j = json::parse(text);
  EXPECT_EQ(j.at("transport"), "simulated");
  const auto& cycles = j.at("cycles");
  ASSERT_EQ(cycles.size(), 3u);

  // The same controller and plant without PLC, ropes or bytes.
  const auto gait = rlc::presets::paper_gait<double>();
  rlc::RepetitiveLearningController<double, 2, decltype(gait)> rlc(
      gait, rlc::presets::tuned_default<double>());
  const rlc::LegModel<double> leg(rlc::LegParameters<double>::default_scenario());
  rlc::SimulationSettings<double> settings;
  settings.cycles = 3;
  const auto sim = rlc::simulate(leg, rlc, gait, rlc::PeriodicStepDisturbance<double>{}, settings);
  for (std::size_t c = 0; c < 3; ++c) {
    const auto& rms = cycles[c].at("pos_rms_rad");
    ASSERT_EQ(rms.size(), 2u);
    for (int k = 0; k < 2; ++k) {
      const double a = rms[static_cast<std::size_t>(k)].get<double>();
      const double b = sim.cycles[c].pos_rms_rad[k];
      ASSERT_TRUE(std::isfinite(a));
      // Measured (float32) θ instead of the true one: ≤ 1e-7 rad more.
      EXPECT_LE(std::abs(a - b), std::max(1e-3 * b, 1e-7)) << "cycle " << c + 1 << " joint " << k;
    }
  }
  // Learning shows already: cycle 3 below cycle 1 on both joints.
  for (std::size_t k = 0; k < 2; ++k)
    EXPECT_LT(cycles[2]["pos_rms_rad"][k].get<double>(), cycles[0]["pos_rms_rad"][k].get<double>());

  const double t_lo = j.at("limits_n").at("min"), t_hi = j.at("limits_n").at("max");
  EXPECT_EQ(t_lo, 10.0);
  EXPECT_EQ(t_hi, 400.0);
  EXPECT_GE(j.at("tension_n").at("min").get<double>(), t_lo);
  EXPECT_LE(j.at("tension_n").at("max").get<double>(), t_hi);
  EXPECT_GT(j.at("tension_n").at("max").get<double>(), j.at("tension_n").at("min").get<double>());

  const auto& st = j.at("statistics");
  // 3 cycles of 2π/2.094 s at 1 ms: ceil(3 · 3000.6) periods.
  const double expected_periods = std::ceil(3 * 2 * M_PI / gait.omega_rad_s() / 1e-3);
  EXPECT_NEAR(st.at("periods").get<double>(), expected_periods, 1.0);
  EXPECT_EQ(st.at("not_ok_periods"), 0);
  EXPECT_EQ(st.at("safe_output_periods"), 0);
  EXPECT_EQ(st.at("deadline_misses"), 0);
  for (const char* key : {"step_us", "compute_us", "round_trip_us"}) {
    const auto& s = st.at(key);
    EXPECT_EQ(s.at("count"), st.at("periods")) << key;
    EXPECT_LE(s.at("min").get<double>(), s.at("median").get<double>()) << key;
    EXPECT_LE(s.at("median").get<double>(), s.at("max").get<double>()) << key;
    EXPECT_GE(s.at("min").get<double>(), 0.0) << key;
  }
  EXPECT_TRUE(st.at("period_us").is_null());  // simulated time: no wall-clock period
}

TEST(PlcLoopExample, TextReportAndUnreachablePlc) {
  int code = -1;
  const std::string text = run("--cycles 1", code);
  EXPECT_EQ(code, 0);
  EXPECT_NE(text.find("pos RMS"), std::string::npos);
  EXPECT_NE(text.find("round trip"), std::string::npos);
  // Nothing listens on 127.0.0.1:1 → connect fails, exit 1 with a message.
  const std::string bad = run("--plc 127.0.0.1 --port 1 --cycles 1 2>&1", code);
  EXPECT_EQ(code, 1);
  EXPECT_NE(bad.find("connect"), std::string::npos);
}

}  // namespace
